//! `ruch bench`: the step loop timed on the benchmark chain.

use std::io::{IsTerminal, Write};

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use super::Error;
use super::error::divergence;
use super::values::{self, MethodChoice, TableFormat};
use crate::bench::{Measurement, Rope, Settings, measure};
use crate::core::{Integrator, Simd, VerletStart};
use crate::units::{round_trip, short};

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// The chain: soft (every method at dt = 1 ms), or the stiff rope of the `stiff-rope` lesson
    /// (the stiff methods at 1/60 s, each explicit one at the dt it needs to be stable).
    #[arg(long, value_enum, value_parser = values::choice::<SceneArg>(), default_value_t = SceneArg::Chain)]
    pub scene: SceneArg,
    /// Bodies in the chain (at least 3: two fixed ends and something between).
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = values::body_count)]
    pub bodies: usize,
    /// Steps to run.
    #[arg(long, value_name = "S", default_value_t = 10_000, value_parser = values::bench_steps)]
    pub steps: u64,
    /// Which integrators to run, comma-separated; `all` runs the three one after another.
    #[arg(long, value_delimiter = ',', default_value = Integrator::THREE_NAME, value_parser = values::method_choice())]
    pub integrator: Vec<MethodChoice>,
    #[command(flatten)]
    pub substeps: values::Substeps,
    /// Damping of each spring, along the spring.
    #[arg(long, value_name = "C", default_value_t = 0.5, allow_negative_numbers = true, value_parser = values::non_negative)]
    pub damping: f64,
    /// Timed runs of each method; the fastest and the median are printed.
    #[arg(long, value_name = "R", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub runs: u32,
    /// Threads to cut the chain over (each segment needs at least 1024 bodies).
    #[arg(long, value_name = "T", default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub threads: u16,
    /// Vector instructions: the widest this CPU has, or the baseline ones (SSE2 on x86-64), for comparison.
    #[arg(long, value_enum, value_parser = values::choice::<SimdArg>(), default_value_t = SimdArg::Auto)]
    pub simd: SimdArg,
    /// Sum the work of the dampers as the app and `ruch run` step, instead of timing the method alone.
    #[arg(long)]
    pub bookkeeping: bool,
    /// Output format.
    #[arg(long, value_enum, value_parser = values::choice::<TableFormat>(), default_value_t = TableFormat::Text)]
    pub format: TableFormat,
}

/// Which chain `bench` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SceneArg {
    Chain,
    StiffRope,
}

/// Which vector instructions `bench` runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SimdArg {
    Auto,
    Baseline,
}

#[derive(Serialize)]
struct Report {
    scene: &'static str,
    bodies: usize,
    steps: u64,
    runs: u32,
    threads: usize,
    simd: &'static str,
    bookkeeping: bool,
    results: Vec<Timing>,
    diverged: Vec<Divergence>,
    /// Methods stable at no dt on the scene, not run.
    never_stable: Vec<Integrator>,
}

#[derive(Serialize)]
struct Timing {
    integrator: Integrator,
    dt: f64,
    /// Steps of this method in a frame of 1/60 s (stiff rope) or 1 (chain).
    steps_per_frame: u64,
    /// The fastest run.
    ns_per_body_step: f64,
    median_ns_per_body_step: f64,
    /// The fastest run's time per body over a frame's steps.
    ns_per_body_frame: f64,
    checksum: f64,
}

#[derive(Serialize)]
struct Divergence {
    integrator: Integrator,
    step: u64,
    t: f64,
}

pub(super) fn bench(args: &BenchArgs, out: &mut impl Write) -> Result<(), Error> {
    let rope = match args.scene {
        SceneArg::Chain => Rope::Chain,
        SceneArg::StiffRope => Rope::Stiff,
    };
    let settings = Settings {
        rope,
        bodies: args.bodies,
        steps: args.steps,
        damping: args.damping,
        runs: args.runs,
        threads: args.threads.into(),
        simd: match args.simd {
            SimdArg::Auto => Simd::best(),
            SimdArg::Baseline => Simd::Baseline,
        },
        bookkeeping: args.bookkeeping,
    };
    let integrators =
        MethodChoice::integrators(&args.integrator, VerletStart::Taylor, args.substeps);
    // A progress bar only for a person watching; pipes and CI get silence.
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(integrators.len() as u64 * u64::from(args.runs) * args.steps)
    } else {
        ProgressBar::hidden()
    };
    if let Ok(style) =
        ProgressStyle::with_template("{prefix:>14} [{bar:30}] {percent:>3}%, {elapsed}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    let mut results = Vec::new();
    let mut diverged = Vec::new();
    let mut never = Vec::new();
    for integrator in integrators {
        bar.set_prefix(integrator.name());
        let (dt, steps_per_frame) = rope
            .step(integrator, args.bodies, args.damping)
            .unwrap_or((0.0, 0));
        match measure(&settings, integrator, &mut |steps| bar.inc(steps)) {
            Measurement::Timed {
                fastest,
                median,
                checksum,
            } => results.push(Timing {
                integrator,
                dt,
                steps_per_frame,
                ns_per_body_step: fastest,
                median_ns_per_body_step: median,
                ns_per_body_frame: fastest * steps_per_frame as f64,
                checksum,
            }),
            Measurement::Diverged { step } => diverged.push(Divergence {
                integrator,
                step,
                t: step as f64 * dt,
            }),
            Measurement::NeverStable => {
                bar.inc(u64::from(args.runs) * args.steps);
                never.push(integrator);
            }
        }
    }
    bar.finish_and_clear();
    let said: Vec<String> = diverged
        .iter()
        .map(|d| divergence(d.integrator, d.step, d.t))
        .collect();
    match args.format {
        TableFormat::Json => {
            let report = Report {
                scene: match rope {
                    Rope::Chain => "chain",
                    Rope::Stiff => "stiff-rope",
                },
                never_stable: never.clone(),
                bodies: args.bodies,
                steps: args.steps,
                runs: args.runs,
                threads: settings.segments(),
                simd: settings.simd.name(),
                bookkeeping: settings.bookkeeping,
                results,
                diverged,
            };
            writeln!(
                out,
                "{}",
                serde_json::to_string(&report).map_err(std::io::Error::from)?
            )?;
        }
        TableFormat::Text => {
            match rope {
                Rope::Chain => writeln!(
                    out,
                    "chain of {} bodies, {} steps of dt = {} s, damping {}",
                    args.bodies,
                    args.steps,
                    crate::bench::DT,
                    round_trip(args.damping)
                )?,
                Rope::Stiff => writeln!(
                    out,
                    "stiff rope of {} bodies (10 g on 10⁴ N/m, 10 cm), {} steps of each method, \
                     damping {}\nthe stiff methods at dt = 1/60 s, each explicit one at 1/60 s cut \
                     into the fewest steps within 0.9 of its limit",
                    args.bodies,
                    args.steps,
                    round_trip(args.damping)
                )?,
            }
            if let Some(line) = values::substeps_line(
                results
                    .iter()
                    .map(|r| r.integrator)
                    .chain(diverged.iter().map(|d| d.integrator)),
            ) {
                writeln!(out, "{line}")?;
            }
            let threads = settings.segments();
            writeln!(
                out,
                "{} on {threads} thread{}, {} instructions{}",
                runs(args.runs),
                if threads == 1 { "" } else { "s" },
                settings.simd.name(),
                if settings.bookkeeping {
                    ", the dampers' work summed"
                } else {
                    ""
                }
            )?;
            let width = values::method_column(
                results
                    .iter()
                    .map(|r| r.integrator)
                    .chain(diverged.iter().map(|d| d.integrator))
                    .chain(never.iter().copied()),
            );
            // On the stiff rope, each method's dt and what a frame of it costs.
            let frames = rope == Rope::Stiff;
            let (frame_head, frame_rule) = if frames {
                (
                    format!("{:>12}{:>8}", "dt (s)", "steps"),
                    format!("{:>12}{:>8}", "", "a frame"),
                )
            } else {
                (String::new(), String::new())
            };
            let per_frame = if frames { "  ns per body-frame" } else { "" };
            writeln!(
                out,
                "{:<width$}{frame_head}{:>24}{per_frame}  checksum Σ(x + y)",
                "integrator", "ns per body-step"
            )?;
            writeln!(
                out,
                "{:<width$}{frame_rule}{:>12}{:>12}",
                "", "fastest", "median"
            )?;
            for r in &results {
                let (step, frame) = if frames {
                    (
                        format!("{:>12}{:>8}", short(r.dt), r.steps_per_frame),
                        format!("{:>19.1}", r.ns_per_body_frame),
                    )
                } else {
                    (String::new(), String::new())
                };
                writeln!(
                    out,
                    "{:<width$}{step}{:>12.3}{:>12.3}{frame}  {}",
                    r.integrator.name(),
                    r.ns_per_body_step,
                    r.median_ns_per_body_step,
                    round_trip(r.checksum)
                )?;
            }
            let blank = if frames {
                " ".repeat(20)
            } else {
                String::new()
            };
            for d in &diverged {
                writeln!(
                    out,
                    "{:<width$}{blank}{:>24}  (step {} of {}: not timed)",
                    d.integrator.name(),
                    "diverged",
                    d.step,
                    args.steps
                )?;
            }
            for m in &never {
                writeln!(
                    out,
                    "{:<width$}{blank}{:>24}  (stable at no dt: its swings are undamped; not run)",
                    m.name(),
                    "never stable",
                )?;
            }
        }
    }
    if said.is_empty() {
        Ok(())
    } else {
        Err(Error::Diverged(said))
    }
}

/// "1 run", "3 runs".
fn runs(n: u32) -> String {
    if n == 1 {
        "1 run".into()
    } else {
        format!("{n} runs")
    }
}

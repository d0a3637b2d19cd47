//! `ruch bench`: the step loop timed on the benchmark chain.

use std::io::{IsTerminal, Write};

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use super::Error;
use super::error::divergence;
use super::values::{self, MethodChoice, TableFormat};
use crate::bench::{Measurement, Settings, measure};
use crate::core::{Integrator, Simd, VerletStart};
use crate::units::round_trip;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Bodies in the chain (at least 3: two fixed ends and something between).
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = values::body_count)]
    pub bodies: usize,
    /// Steps to run.
    #[arg(long, value_name = "S", default_value_t = 10_000, value_parser = values::bench_steps)]
    pub steps: u64,
    /// Which integrators to run, comma-separated; `all` runs the three one after another.
    #[arg(long, value_delimiter = ',', default_value = Integrator::THREE_NAME, value_parser = values::method_choice())]
    pub integrator: Vec<MethodChoice>,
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

/// Which vector instructions `bench` runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SimdArg {
    Auto,
    Baseline,
}

#[derive(Serialize)]
struct Report {
    bodies: usize,
    steps: u64,
    runs: u32,
    threads: usize,
    simd: &'static str,
    bookkeeping: bool,
    results: Vec<Timing>,
    diverged: Vec<Divergence>,
}

#[derive(Serialize)]
struct Timing {
    integrator: Integrator,
    /// The fastest run.
    ns_per_body_step: f64,
    median_ns_per_body_step: f64,
    checksum: f64,
}

#[derive(Serialize)]
struct Divergence {
    integrator: Integrator,
    step: u64,
    t: f64,
}

pub(super) fn bench(args: &BenchArgs, out: &mut impl Write) -> Result<(), Error> {
    let settings = Settings {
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
    let integrators = MethodChoice::integrators(&args.integrator, VerletStart::Taylor);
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
    for integrator in integrators {
        bar.set_prefix(integrator.name());
        match measure(&settings, integrator, &mut |steps| bar.inc(steps)) {
            Measurement::Timed {
                fastest,
                median,
                checksum,
            } => results.push(Timing {
                integrator,
                ns_per_body_step: fastest,
                median_ns_per_body_step: median,
                checksum,
            }),
            Measurement::Diverged { step } => diverged.push(Divergence {
                integrator,
                step,
                t: step as f64 * crate::bench::DT,
            }),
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
            writeln!(
                out,
                "chain of {} bodies, {} steps of dt = {} s, damping {}",
                args.bodies,
                args.steps,
                crate::bench::DT,
                round_trip(args.damping)
            )?;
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
                    .chain(diverged.iter().map(|d| d.integrator)),
            );
            writeln!(
                out,
                "{:<width$}{:>24}  checksum Σ(x + y)",
                "integrator", "ns per body-step"
            )?;
            writeln!(out, "{:<width$}{:>12}{:>12}", "", "fastest", "median")?;
            for r in &results {
                writeln!(
                    out,
                    "{:<width$}{:>12.3}{:>12.3}  {}",
                    r.integrator.name(),
                    r.ns_per_body_step,
                    r.median_ns_per_body_step,
                    round_trip(r.checksum)
                )?;
            }
            for d in &diverged {
                writeln!(
                    out,
                    "{:<width$}{:>24}  (step {} of {}: not timed)",
                    d.integrator.name(),
                    "diverged",
                    d.step,
                    args.steps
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

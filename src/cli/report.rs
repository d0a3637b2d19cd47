//! `ruch report`: speed against error for each lesson.

use std::fs::{File, OpenOptions};
use std::io::{IsTerminal, Write};
use std::path::Path;

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

use super::Error;
use super::values::{self, MethodChoice};
use crate::core::{ContactModel, VerletStart};
use crate::lesson::{BUILTIN, SceneOverride, escape_path, irregular};
use crate::report::{self, format};

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Lessons to measure (built-in ids or paths; default: every built-in lesson).
    pub lessons: Vec<String>,
    /// Output format.
    #[arg(long, value_enum, value_parser = values::choice::<ReportFormat>(), default_value_t = ReportFormat::Md)]
    pub format: ReportFormat,
    /// Also write the work-precision diagram to this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<std::path::PathBuf>,
    /// Simulated seconds per run (default: each lesson's duration).
    #[arg(long, value_name = "S", value_parser = values::positive_seconds)]
    pub duration: Option<f64>,
    /// Which integrators to sweep, comma-separated; `all` is the three (default: the five
    /// explicit methods).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = values::EXPLICIT_METHODS.as_str(),
        value_parser = values::method_choice()
    )]
    pub integrator: Vec<MethodChoice>,
    #[command(flatten)]
    pub substeps: values::Substeps,
    /// Instead of the sweep: each method at the lesson's dt from 10² up to `--periods` periods of
    /// its fastest mode (default lessons: oscillator, elastic-pendulum), the energy and phase
    /// error against t and the numerical frequency.
    #[arg(long, conflicts_with_all = ["compensated", "duration"])]
    pub long: bool,
    /// Instead of the sweep: the steady amplitude of a driven damped oscillator against the
    /// drive's angular frequency, each method's runs beside the exact curve, and each method's
    /// peak against the peak its step predicts (default lesson: resonance). The lesson needs
    /// exactly one [[drive]] on a harmonic scene.
    #[arg(long, conflicts_with_all = ["compensated", "long"])]
    pub resonance: bool,
    /// How many periods `--long` runs (at least 100).
    #[arg(long, value_name = "N", default_value_t = 1e6, requires = "long", value_parser = values::long_periods)]
    pub periods: f64,
    /// Add a tiny-dt sweep (1e-3 … 1e-7 s over 1 s) of Verlet with and without compensated
    /// summation, for lessons with an exact solution: where roundoff takes over.
    #[arg(long)]
    pub compensated: bool,
    /// The contact model of a lesson with collisions (default: its `[sim] contact`).
    #[arg(long, value_name = "MODEL", value_parser = values::contact_model())]
    pub contact: Option<ContactModel>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ReportFormat {
    Md,
    Csv,
    Json,
}

/// The lessons `--long` runs when none are named: the linear oscillator, and a nonlinear one.
const LONG_LESSONS: [&str; 2] = ["oscillator", "elastic-pendulum"];

/// The lesson `--resonance` sweeps when none is named.
const RESONANCE_LESSON: &str = "resonance";

pub(super) fn report<W: Write>(args: &ReportArgs, out: &mut W) -> Result<(), Error> {
    let names: Vec<String> = match (args.lessons.is_empty(), args.long, args.resonance) {
        (false, _, _) => args.lessons.clone(),
        (true, true, _) => LONG_LESSONS.map(String::from).to_vec(),
        (true, _, true) => vec![RESONANCE_LESSON.to_owned()],
        (true, false, false) => BUILTIN.iter().map(|(id, _)| id.to_string()).collect(),
    };
    let lessons = names
        .iter()
        .map(|name| super::find_lesson(name))
        .collect::<Result<Vec<_>, _>>()?;
    for lesson in &lessons {
        crate::report::small_enough(lesson).map_err(Error::Invalid)?;
    }
    if let Some(path) = &args.plot
        && path.extension().is_none_or(|e| e != "svg")
    {
        return Err(Error::Invalid(format!(
            "--plot {}: the plot is an SVG file; name it *.svg",
            escape_path(path)
        )));
    }
    // The destination is opened before the sweep, which can take minutes, not after it.
    let plot = args
        .plot
        .as_ref()
        .map(|path| Plot::open(path))
        .transpose()?;
    let methods = MethodChoice::integrators(&args.integrator, VerletStart::Taylor, args.substeps);
    if args.resonance {
        let measured = lessons
            .iter()
            .map(|lesson| report::resonance(lesson, &methods, args.duration))
            .collect::<Result<Vec<_>, _>>();
        let print = |reports: &[_], out: &mut W| match args.format {
            ReportFormat::Md => format::resonance_markdown(reports, out),
            ReportFormat::Csv => format::resonance_csv(reports, out),
            ReportFormat::Json => format::resonance_json(reports, out),
        };
        return deliver(measured, plot, out, print, report::plot::resonance_svg);
    }
    if args.long {
        // A spinner naming the lesson being run, for a person watching; pipes get silence.
        let spinner = if std::io::stderr().is_terminal() {
            ProgressBar::new_spinner()
        } else {
            ProgressBar::hidden()
        };
        spinner.enable_steady_tick(std::time::Duration::from_millis(100));
        let measured = lessons
            .iter()
            .map(|lesson| {
                spinner.set_message(format!(
                    "{}: {} periods of every method",
                    lesson.id,
                    crate::units::number(args.periods)
                ));
                report::long_run(lesson, &methods, args.periods)
            })
            .collect::<Result<Vec<_>, _>>();
        spinner.finish_and_clear();
        let print = |reports: &[_], out: &mut W| match args.format {
            ReportFormat::Md => format::long_markdown(reports, out),
            ReportFormat::Csv => format::long_csv(reports, out),
            ReportFormat::Json => format::long_json(reports, out),
        };
        return deliver(measured, plot, out, print, report::plot::long_svg);
    }
    // A progress bar only for a person watching; pipes and CI get silence.
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(0)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{prefix:>14} [{bar:30}] {pos}/{len} runs, {elapsed}")
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    let mut show = |p: report::Progress| {
        bar.set_length(p.total as u64);
        bar.set_position(p.done as u64);
        true
    };
    bar.set_prefix(match &lessons[..] {
        [one] => one.id.clone(),
        all => format!("{} lessons", all.len()),
    });
    if args.contact.is_some() && lessons.iter().all(|l| l.contacts.is_none()) {
        return Err(Error::Invalid(
            "--contact: no lesson of the report declares collisions ([[wall]], [[collide]], radius)"
                .into(),
        ));
    }
    let changed: Vec<_> = lessons
        .iter()
        .map(|lesson| {
            let contact = args.contact.filter(|_| lesson.contacts.is_some());
            (
                lesson,
                SceneOverride {
                    contact,
                    ..SceneOverride::default()
                },
            )
        })
        .collect();
    let measured = report::sweeps(
        &changed,
        &methods,
        args.duration,
        report::Timing::default(),
        &mut show,
    )
    .and_then(|mut reports| {
        if args.compensated {
            for (report, lesson) in reports.iter_mut().zip(&lessons) {
                bar.set_prefix(format!("{} tiny dt", lesson.id));
                report.roundoff = report::roundoff(lesson, report.timing, &mut show)?;
            }
        }
        Ok(reports)
    });
    bar.finish_and_clear();
    let print = |reports: &[_], out: &mut W| match args.format {
        ReportFormat::Md => format::markdown(reports, out),
        ReportFormat::Csv => format::csv(reports, out),
        ReportFormat::Json => format::json(reports, out),
    };
    deliver(measured, plot, out, print, report::plot::svg)
}

/// Prints what was measured in the chosen format and draws its plot; a failed measurement
/// removes the plot file made for it.
fn deliver<R, E: std::fmt::Display, W: Write>(
    measured: Result<Vec<R>, E>,
    plot: Option<Plot>,
    out: &mut W,
    print: impl FnOnce(&[R], &mut W) -> std::io::Result<()>,
    draw: impl FnOnce(&[R]) -> Result<String, Box<dyn std::error::Error>>,
) -> Result<(), Error> {
    let reports = measured.map_err(|e| {
        if let Some(plot) = &plot {
            plot.abandon();
        }
        Error::Invalid(e.to_string())
    })?;
    print(&reports, out)?;
    if let Some(plot) = plot {
        let svg =
            draw(&reports).map_err(|e| Error::Invalid(format!("cannot draw the plot: {e}")))?;
        plot.write(svg.as_bytes())?;
    }
    Ok(())
}

/// The plot's file, opened (created if need be) before the sweep.
struct Plot<'a> {
    path: &'a Path,
    file: File,
    created: bool,
}

impl<'a> Plot<'a> {
    /// Only a regular file, or a new one: opening a FIFO for writing waits for a reader, and
    /// a device is no plot.
    fn open(path: &'a Path) -> Result<Self, Error> {
        let existing = std::fs::metadata(path).ok();
        if let Some(kind) = existing.as_ref().and_then(irregular) {
            return Err(Error::Invalid(format!(
                "--plot {}: it is {kind}; the plot is written to a file",
                escape_path(path)
            )));
        }
        let created = existing.is_none();
        let file = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(|e| {
                Error::Invalid(format!("--plot {}: cannot write: {e}", escape_path(path)))
            })?;
        Ok(Self {
            path,
            file,
            created,
        })
    }

    /// The sweep failed: a file made for the plot goes again.
    fn abandon(&self) {
        if self.created {
            let _ = std::fs::remove_file(self.path);
        }
    }

    fn write(mut self, svg: &[u8]) -> Result<(), Error> {
        let fail = |e: std::io::Error| {
            Error::Invalid(format!("cannot write {}: {e}", escape_path(self.path)))
        };
        self.file.set_len(0).map_err(fail)?;
        self.file.write_all(svg).map_err(fail)
    }
}

//! `ruch report`: speed against error for each lesson.

use std::fs::{File, OpenOptions};
use std::io::{IsTerminal, Write};
use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};

use super::{Error, MethodChoice, ReportArgs, ReportFormat};
use crate::core::VerletStart;
use crate::lesson::{BUILTIN, SceneOverride};
use crate::report::{self, format};

/// The lessons `--long` runs when none are named: the linear oscillator, and a nonlinear one.
const LONG_LESSONS: [&str; 2] = ["oscillator", "elastic-pendulum"];

pub(super) fn report(args: &ReportArgs, out: &mut impl Write) -> Result<(), Error> {
    let names: Vec<String> = match (args.lessons.is_empty(), args.long) {
        (false, _) => args.lessons.clone(),
        (true, true) => LONG_LESSONS.map(String::from).to_vec(),
        (true, false) => BUILTIN.iter().map(|(id, _)| id.to_string()).collect(),
    };
    let lessons = names
        .iter()
        .map(|name| super::find_lesson(name))
        .collect::<Result<Vec<_>, _>>()?;
    for lesson in &lessons {
        super::small_enough(
            lesson,
            "a report",
            "two dozen timed runs over the lesson's duration, and a reference run",
        )?;
    }
    if let Some(path) = &args.plot
        && path.extension().is_none_or(|e| e != "svg")
    {
        return Err(Error::Invalid(format!(
            "--plot {}: the plot is an SVG file; name it *.svg",
            path.display()
        )));
    }
    // The destination is opened before the sweep, which can take minutes, not after it.
    let plot = args
        .plot
        .as_ref()
        .map(|path| Plot::open(path))
        .transpose()?;
    let methods = MethodChoice::integrators(&args.integrator, VerletStart::Taylor);
    if args.long {
        let reports = lessons
            .iter()
            .map(|lesson| report::long_run(lesson, &methods, args.periods))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| {
                if let Some(plot) = &plot {
                    plot.abandon();
                }
                Error::Invalid(e.to_string())
            })?;
        match args.format {
            ReportFormat::Md => format::long_markdown(&reports, out)?,
            ReportFormat::Csv => format::long_csv(&reports, out)?,
            ReportFormat::Json => format::long_json(&reports, out)?,
        }
        if let Some(plot) = plot {
            let svg = report::plot::long_svg(&reports)
                .map_err(|e| Error::Invalid(format!("cannot draw the plot: {e}")))?;
            plot.write(svg.as_bytes())?;
        }
        return Ok(());
    }
    // A progress bar only for a person watching; pipes and CI get silence. It counts the rows of
    // every lesson, planned before any is measured, so that its first frame shows all the work.
    let planned: Vec<usize> = lessons
        .iter()
        .map(|lesson| report::planned_rows(lesson, &methods))
        .collect();
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(planned.iter().sum::<usize>() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{prefix:>14} [{bar:30}] {pos}/{len} rows, {elapsed}")
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    let mut measured = 0; // rows of the lessons before this one
    let reports = lessons
        .iter()
        .zip(&planned)
        .enumerate()
        .map(|(i, (lesson, &rows))| {
            bar.set_prefix(lesson.id.clone());
            let later: usize = planned[i + 1..].iter().sum();
            let mut total = rows; // as the sweep counts them
            let mut report = report::sweep(
                lesson,
                SceneOverride::default(),
                &methods,
                args.duration,
                report::Timing::default(),
                &mut |p| {
                    total = p.total;
                    bar.set_length((measured + total + later) as u64);
                    bar.set_position((measured + p.done) as u64);
                    true
                },
            )?;
            measured += total;
            if args.compensated {
                bar.set_prefix(format!("{} tiny dt", lesson.id));
                report.roundoff = report::roundoff(lesson, report::Timing::default());
            }
            Ok(report)
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e: report::SweepError| {
            if let Some(plot) = &plot {
                plot.abandon();
            }
            Error::Invalid(e.to_string())
        })?;
    bar.finish_and_clear();
    match args.format {
        ReportFormat::Md => format::markdown(&reports, out)?,
        ReportFormat::Csv => format::csv(&reports, out)?,
        ReportFormat::Json => format::json(&reports, out)?,
    }
    if let Some(plot) = plot {
        let svg = report::plot::svg(&reports)
            .map_err(|e| Error::Invalid(format!("cannot draw the plot: {e}")))?;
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
    fn open(path: &'a Path) -> Result<Self, Error> {
        let created = !path.exists();
        let file = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(|e| Error::Invalid(format!("--plot {}: cannot write: {e}", path.display())))?;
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
            Error::Invalid(format!("cannot write {}: {e}", self.path.display()))
        };
        self.file.set_len(0).map_err(fail)?;
        self.file.write_all(svg).map_err(fail)
    }
}

//! `ruch report`: speed against error for each lesson.

use std::io::{IsTerminal, Write};

use indicatif::{ProgressBar, ProgressStyle};

use super::{Error, ReportArgs, ReportFormat};
use crate::lesson::{BUILTIN, Lesson, SceneOverride};
use crate::report::{self, format};

pub(super) fn report(args: &ReportArgs, out: &mut impl Write) -> Result<(), Error> {
    let names: Vec<String> = if args.lessons.is_empty() {
        BUILTIN.iter().map(|(id, _)| id.to_string()).collect()
    } else {
        args.lessons.clone()
    };
    let lessons = names
        .iter()
        .map(|name| Lesson::find(name))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(path) = &args.plot
        && path.extension().is_none_or(|e| e != "svg")
    {
        return Err(Error::Invalid(format!(
            "--plot {}: the plot is an SVG file; name it *.svg",
            path.display()
        )));
    }
    // A progress bar only for a person watching; pipes and CI get silence.
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(0)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{prefix:>14} [{bar:30}] {pos}/{len} rows, {elapsed}")
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    let reports = lessons
        .iter()
        .map(|lesson| {
            bar.set_prefix(lesson.id.clone());
            let mut report = report::sweep(
                lesson,
                SceneOverride::default(),
                args.duration,
                report::Timing::default(),
                &mut |p| {
                    bar.set_length(p.total as u64);
                    bar.set_position(p.done as u64);
                    true
                },
            )?;
            if args.compensated {
                bar.set_prefix(format!("{} tiny dt", lesson.id));
                report.roundoff = report::roundoff(lesson, report::Timing::default());
            }
            Ok(report)
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e: report::SweepError| Error::Invalid(e.to_string()))?;
    bar.finish_and_clear();
    match args.format {
        ReportFormat::Md => format::markdown(&reports, out)?,
        ReportFormat::Csv => format::csv(&reports, out)?,
        ReportFormat::Json => format::json(&reports, out)?,
    }
    if let Some(path) = &args.plot {
        let svg = report::plot::svg(&reports)
            .map_err(|e| Error::Invalid(format!("cannot draw the plot: {e}")))?;
        std::fs::write(path, svg)
            .map_err(|e| Error::Invalid(format!("cannot write {}: {e}", path.display())))?;
    }
    Ok(())
}

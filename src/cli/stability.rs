//! `ruch stability`: the largest stable dt of each integrator, measured and in theory.

use std::io::Write;

use clap::Args;
use serde::Serialize;

use super::Error;
use super::values::{self, MethodChoice, TableFormat};
use crate::core::{Integrator, VerletStart};
use crate::stability::{Criterion, Theory, limits};
use crate::units::significant;

#[derive(Debug, Args)]
pub struct StabilityArgs {
    /// A built-in lesson id or a path to a lesson file.
    pub lesson: String,
    /// Which integrators, comma-separated; `all` measures the three.
    #[arg(long, value_delimiter = ',', default_value = Integrator::THREE_NAME, value_parser = values::method_choice())]
    pub integrator: Vec<MethodChoice>,
    #[command(flatten)]
    pub substeps: values::Substeps,
    /// Output format.
    #[arg(long, value_enum, value_parser = values::choice::<TableFormat>(), default_value_t = TableFormat::Text)]
    pub format: TableFormat,
}

#[derive(Serialize)]
struct Document<'a> {
    lesson: &'a str,
    criterion: String,
    results: Vec<LimitRow>,
}

#[derive(Serialize)]
struct LimitRow {
    integrator: Integrator,
    max_stable_dt: Option<f64>,
    theory_dt: Option<f64>,
    /// What the theory is, or why there is none.
    theory: String,
    /// Why the measured limit is more than 1 % from theory, where it is.
    note: Option<String>,
}

pub(super) fn stability(args: &StabilityArgs, out: &mut impl Write) -> Result<(), Error> {
    let lesson = super::find_lesson(&args.lesson)?;
    crate::stability::searchable(&lesson).map_err(Error::Invalid)?;
    let criterion = Criterion::for_lesson(&lesson);
    let found = limits(
        &lesson,
        &MethodChoice::integrators(&args.integrator, VerletStart::Taylor, args.substeps),
        criterion,
    );
    match args.format {
        TableFormat::Json => {
            let document = Document {
                lesson: &lesson.id,
                criterion: criterion.describe(),
                results: found
                    .iter()
                    .map(|l| LimitRow {
                        integrator: l.integrator,
                        max_stable_dt: l.max_stable_dt,
                        theory_dt: l.theory_dt(),
                        theory: l.theory.explain(),
                        note: l.disagreement(criterion),
                    })
                    .collect(),
            };
            writeln!(
                out,
                "{}",
                serde_json::to_string_pretty(&document).map_err(std::io::Error::from)?
            )?;
        }
        TableFormat::Text => {
            // Theory's limit first: it is the largest stable dt. A run can only show that it
            // stayed bounded for so many steps, which an instability too slow for them (Euler's
            // on an undamped mode) passes.
            writeln!(
                out,
                "{}: the largest stable dt of linear theory (spectral radius of the integrator's own \
                 step, linearised about the static equilibrium, at most 1), and the largest dt at \
                 which a measured run stays bounded for {} steps",
                lesson.id, criterion.steps
            )?;
            writeln!(out, "criterion: {}", criterion.describe())?;
            if let Some(left_out) = crate::stability::forces_of_time_left_out(&lesson) {
                writeln!(out, "{left_out}")?;
            }
            if let Some(left_out) = crate::stability::contacts_left_out(&lesson) {
                writeln!(out, "{left_out}")?;
            }
            if let Some(line) = values::substeps_line(found.iter().map(|l| l.integrator)) {
                writeln!(out, "{line}")?;
            }
            writeln!(out)?;
            let bounded = format!("bounded {} steps", criterion.steps);
            let name_width = values::method_column(found.iter().map(|l| l.integrator));
            writeln!(
                out,
                "{:<name_width$}{:>18}{bounded:>28}{:>12}",
                "integrator", "largest stable dt", "ratio"
            )?;
            for l in &found {
                let theory = crate::report::format::stable_dt_words(l.theory.limit(), |dt| {
                    format!("{} s", significant(dt, 6))
                });
                let measured = match (l.max_stable_dt, l.theory) {
                    (_, Theory::NoEquilibrium | Theory::Gravitation) => "—".to_owned(),
                    (None, _) => "every dt tried".to_owned(),
                    (Some(dt), _) => format!("{} s", significant(dt, 6)),
                };
                let ratio = match (l.max_stable_dt, l.theory_dt()) {
                    (Some(m), Some(t)) if t > 0.0 => format!("{:.5}", m / t),
                    _ => String::new(),
                };
                writeln!(
                    out,
                    "{:<name_width$}{theory:>18}{measured:>28}{ratio:>12}",
                    l.integrator.name()
                )?;
            }
            for l in &found {
                if !matches!(l.theory, Theory::Stable { .. }) {
                    writeln!(
                        out,
                        "{}: theory: {}",
                        l.integrator.name(),
                        l.theory.explain()
                    )?;
                }
                if l.theory == Theory::Unconditional && l.max_stable_dt.is_none() {
                    writeln!(
                        out,
                        "{}: measured: bounded for {} steps at {} × the lesson's dt",
                        l.integrator.name(),
                        criterion
                            .steps
                            .min(crate::stability::UNCONDITIONAL_TRIAL_STEPS),
                        crate::stability::trial_factors()
                    )?;
                }
                if let Some(note) = l.disagreement(criterion) {
                    writeln!(out, "{}: measured ≠ theory: {note}", l.integrator.name())?;
                }
            }
        }
    }
    Ok(())
}

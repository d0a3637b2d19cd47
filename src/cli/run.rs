//! `ruch run`: a lesson integrated headless, its rows streamed to the output.

use std::io::Write;
use std::time::{Duration, Instant};

use clap::{Args, ValueEnum};

use super::Error;
use super::error::divergence;
use super::interrupt::Interrupt;
use super::values::{self, MethodChoice};
use crate::core::{ContactModel, Integrator, VerletStart};
use crate::export::{Exporter, Format, Header};
use crate::run::Run;
use crate::units::precise;
use crate::with_dimension;

#[derive(Debug, Args)]
pub struct RunArgs {
    /// A built-in lesson id or a path to a lesson file.
    pub lesson: String,
    /// Which integrators to run, comma-separated; `all` runs the three in lockstep.
    #[arg(long, value_delimiter = ',', default_value = Integrator::THREE_NAME, value_parser = values::method_choice())]
    pub integrator: Vec<MethodChoice>,
    #[command(flatten)]
    pub substeps: values::Substeps,
    /// Time step in seconds (default: the lesson's).
    #[arg(long, value_name = "S", value_parser = values::positive_seconds)]
    pub dt: Option<f64>,
    /// Number of steps to run.
    #[arg(long, value_name = "N", conflicts_with = "duration", value_parser = values::step_count)]
    pub steps: Option<u64>,
    /// Simulated seconds to run (default: the lesson's duration).
    #[arg(long, value_name = "S", value_parser = values::positive_seconds)]
    pub duration: Option<f64>,
    /// Print every K-th step (the last step is always printed).
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = values::sampling_interval)]
    pub every: u64,
    /// How Verlet takes its first step.
    #[arg(long, default_value = VerletStart::default().name(), value_parser = values::verlet_start())]
    pub verlet_start: VerletStart,
    /// Compensated (Kahan) summation of Verlet's velocity and position updates.
    #[arg(long)]
    pub compensated: bool,
    /// The contact model of a lesson with collisions (default: its `[sim] contact`).
    #[arg(long, value_name = "MODEL", value_parser = values::contact_model())]
    pub contact: Option<ContactModel>,
    /// Output format.
    #[arg(long, value_enum, value_parser = values::choice::<FormatArg>(), default_value_t = FormatArg::Csv)]
    pub format: FormatArg,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    Csv,
    Json,
}

impl From<FormatArg> for Format {
    fn from(arg: FormatArg) -> Self {
        match arg {
            FormatArg::Csv => Format::Csv,
            FormatArg::Json => Format::Json,
        }
    }
}

pub(super) fn run(args: &RunArgs, out: &mut impl Write) -> Result<(), Error> {
    let lesson = super::find_lesson(&args.lesson)?;
    let changes = super::contact_override(&lesson, args.contact)?;
    let dt = args.dt.unwrap_or(lesson.dt);
    let steps = match (args.steps, args.duration) {
        (Some(steps), _) => steps,
        (None, duration) => {
            let duration = duration.unwrap_or(lesson.duration);
            match crate::scene::steps_for(duration, dt) {
                Ok(0) => {
                    return Err(Error::Invalid(format!(
                        "a duration of {} s at dt = {} s is 0 steps: the run would take no step",
                        precise(duration),
                        precise(dt)
                    )));
                }
                Ok(steps) => steps,
                Err(e) => return Err(Error::Invalid(e.to_string())),
            }
        }
    };
    let start = args.verlet_start;
    let integrators: Vec<Integrator> =
        MethodChoice::integrators(&args.integrator, start, args.substeps)
            .into_iter()
            .map(|i| if args.compensated { i.compensated() } else { i })
            .collect();
    let header = Header {
        lesson: &lesson.id,
        dimensions: lesson.dimensions,
        dt,
        steps,
        every: args.every,
        verlet_start: start.name(),
        integrators: integrators.clone(),
        contact: lesson
            .contacts
            .as_ref()
            .map(|c| args.contact.unwrap_or(c.model).name()),
    };
    let interrupt = Interrupt::listen()?;
    let (diverged, interrupted) = with_dimension!(lesson.dimensions, D => {
        let mut run = Run::new(lesson.scene_with::<D>(changes), &integrators, dt);
        let mut exporter = Exporter::begin(out, args.format.into(), &header)?;
        let mut flushed = Instant::now();
        let mut interrupted = None;
        let batch = (BATCH_WORK / (run.scene.len() * integrators.len()).max(1) as u64).max(1);
        let mut n = 0;
        'rows: loop {
            run.stop_overflowing();
            exporter.write_step(&run)?;
            // Sparse samples and slow runs reach the reader as they are written.
            if args.every > 1 || flushed.elapsed() > FLUSH_AFTER {
                exporter.flush()?;
                flushed = Instant::now();
            }
            if n == steps || run.all_diverged() {
                break;
            }
            let row = steps.min(n.saturating_add(args.every));
            while n < row {
                // Between batches, so the output ends on a whole row and the document is closed.
                if let Some(signal) = interrupt.received() {
                    interrupted = Some((signal, n));
                    break 'rows;
                }
                let batch = (row - n).min(batch);
                run.advance(batch);
                n += batch;
                if run.all_diverged() {
                    break 'rows; // as before batches: the run ends at once, with no further row
                }
            }
        }
        exporter.finish(&run)?;
        for lane in &run.lanes {
            let spent = lane.state.impact_budget_spent();
            if spent > 0 {
                let steps = if spent == 1 { "step" } else { "steps" };
                super::warn(&format!(
                    "{}: {spent} {steps} met more than {} impacts; past that each was finished \
                     without looking for more, and what was then inside was put to rest (a \
                     smaller dt takes fewer impacts a step)",
                    lane.integrator.name(),
                    crate::core::contact::IMPACTS_PER_STEP
                ));
            }
        }
        let diverged = run
            .lanes
            .iter()
            .filter_map(|lane| lane.diverged_at.map(|step| divergence(lane.integrator, step, run.time(step))))
            .collect::<Vec<_>>();
        (diverged, interrupted)
    });
    if let Some((signal, step)) = interrupted {
        Err(Error::Interrupted { signal, step })
    } else if diverged.is_empty() {
        Ok(())
    } else {
        Err(Error::Diverged(diverged))
    }
}

/// The longest a written row waits in the buffer when samples are dense.
const FLUSH_AFTER: Duration = Duration::from_millis(100);

/// The most body-steps (steps × bodies × methods) taken between two looks for a signal:
/// [`Run::advance`] dispatches once a batch, and a batch ends within about 10 ms.
const BATCH_WORK: u64 = 1 << 20;

//! `ruch run`: a lesson integrated headless, its rows streamed to the output.

use std::io::Write;

use super::{Error, RunArgs};
use crate::core::{Integrator, VerletStart};
use crate::export::{Exporter, Header};
use crate::lesson::Lesson;
use crate::run::Run;
use crate::with_dimension;

pub(super) fn run(args: &RunArgs, out: &mut impl Write) -> Result<(), Error> {
    let lesson = Lesson::find(&args.lesson)?;
    let dt = args.dt.unwrap_or(lesson.dt);
    let steps = match (args.steps, args.duration) {
        (Some(steps), _) => steps,
        (None, duration) => crate::run::steps_for(duration.unwrap_or(lesson.duration), dt)
            .map_err(|e| Error::Invalid(e.to_string()))?,
    };
    let start = VerletStart::from(args.verlet_start);
    let integrators: Vec<Integrator> = args
        .integrator
        .integrators(start)
        .into_iter()
        .map(|i| if args.compensated { i.compensated() } else { i })
        .collect();
    let header = Header {
        lesson: &lesson.id,
        dimensions: lesson.dimensions,
        dt,
        steps,
        every: args.every,
        verlet_start: match start {
            VerletStart::Taylor => "taylor",
            VerletStart::Euler => "euler",
        },
        integrators: integrators.clone(),
    };
    let diverged = with_dimension!(lesson.dimensions, D => {
        let mut run = Run::new(lesson.scene::<D>(), &integrators, dt);
        let mut exporter = Exporter::begin(out, args.format.into(), &header)?;
        for n in 0..=steps {
            if n % args.every == 0 || n == steps {
                exporter.write_step(&run)?;
            }
            if n == steps || run.all_diverged() {
                break;
            }
            run.step();
        }
        exporter.finish(&run)?;
        run.lanes
            .iter()
            .filter_map(|lane| {
                lane.diverged_at.map(|step| {
                    format!("{} overflowed at t = {} (step {step})", lane.integrator.name(), run.time(step))
                })
            })
            .collect::<Vec<_>>()
    });
    if diverged.is_empty() {
        Ok(())
    } else {
        Err(Error::Diverged(diverged))
    }
}

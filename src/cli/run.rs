//! `ruch run`: a lesson integrated headless, its rows streamed to the output.

use std::io::Write;

use super::{Error, RunArgs};
use crate::core::VerletStart;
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
            .map_err(Error::Invalid)?,
    };
    let start = VerletStart::from(args.verlet_start);
    let integrators = args.integrator.integrators(start);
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
        integrators: integrators.iter().map(|i| i.name()).collect(),
    };
    let diverged = with_dimension!(lesson.dimensions, D => {
        let mut run = Run::new(lesson.scene::<D>(), &integrators, dt);
        if args.compensated {
            run = run.compensated();
        }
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
                    format!("{} diverged at t = {} (step {step})", lane.integrator.name(), run.time(step))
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

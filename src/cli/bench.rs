//! `ruch bench`: the step loop timed on the benchmark chain.

use std::io::Write;

use serde::Serialize;

use super::{BenchArgs, Error, MethodChoice, TableFormat};
use crate::bench::{Measurement, measure};
use crate::core::{Integrator, VerletStart};
use crate::units::round_trip;

#[derive(Serialize)]
struct Report {
    bodies: usize,
    steps: u64,
    results: Vec<Timing>,
    diverged: Vec<Divergence>,
}

#[derive(Serialize)]
struct Timing {
    integrator: Integrator,
    ns_per_body_step: f64,
    checksum: f64,
}

#[derive(Serialize)]
struct Divergence {
    integrator: Integrator,
    step: u64,
    t: f64,
}

pub(super) fn bench(args: &BenchArgs, out: &mut impl Write) -> Result<(), Error> {
    let mut results = Vec::new();
    let mut diverged = Vec::new();
    for integrator in MethodChoice::integrators(&args.integrator, VerletStart::Taylor) {
        match measure(args.bodies, args.steps, args.damping, integrator) {
            Measurement::Timed {
                ns_per_body_step,
                checksum,
            } => results.push(Timing {
                integrator,
                ns_per_body_step,
                checksum,
            }),
            Measurement::Diverged { step } => diverged.push(Divergence {
                integrator,
                step,
                t: step as f64 * crate::bench::DT,
            }),
        }
    }
    let said: Vec<String> = diverged
        .iter()
        .map(|d| super::divergence(d.integrator, d.step, d.t))
        .collect();
    match args.format {
        TableFormat::Json => {
            let report = Report {
                bodies: args.bodies,
                steps: args.steps,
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
            writeln!(
                out,
                "{:<14}{:>18}  checksum Σ(x + y)",
                "integrator", "ns per body-step"
            )?;
            for r in &results {
                writeln!(
                    out,
                    "{:<14}{:>18.3}  {}",
                    r.integrator.name(),
                    r.ns_per_body_step,
                    round_trip(r.checksum)
                )?;
            }
            for d in &diverged {
                writeln!(
                    out,
                    "{:<14}{:>18}  (step {} of {}: not timed)",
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

//! `ruch bench`: the step loop timed on the benchmark chain.

use std::io::Write;

use serde::Serialize;

use super::{BenchArgs, Error, TableFormat};
use crate::bench::measure;
use crate::core::{Integrator, VerletStart};

#[derive(Serialize)]
struct Report {
    bodies: usize,
    steps: u64,
    results: Vec<Timing>,
}

#[derive(Serialize)]
struct Timing {
    integrator: Integrator,
    ns_per_body_step: f64,
    checksum: f64,
}

pub(super) fn bench(args: &BenchArgs, out: &mut impl Write) -> Result<(), Error> {
    let results: Vec<Timing> = args
        .integrator
        .integrators(VerletStart::Taylor)
        .into_iter()
        .map(|integrator| {
            let m = measure(args.bodies, args.steps, args.damping, integrator);
            Timing {
                integrator,
                ns_per_body_step: m.ns_per_body_step,
                checksum: m.checksum,
            }
        })
        .collect();
    match args.format {
        TableFormat::Json => {
            let report = Report {
                bodies: args.bodies,
                steps: args.steps,
                results,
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
                args.damping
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
                    r.checksum
                )?;
            }
        }
    }
    Ok(())
}

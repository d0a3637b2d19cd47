//! `ruch bench`: the step loop timed on the benchmark chain.

use std::io::Write;

use serde::Serialize;

use super::{BenchArgs, BenchFormat, Error};
use crate::bench::measure;
use crate::core::VerletStart;

#[derive(Serialize)]
struct Report {
    bodies: usize,
    steps: u64,
    results: Vec<Result>,
}

#[derive(Serialize)]
struct Result {
    integrator: &'static str,
    ns_per_body_step: f64,
    checksum: f64,
}

pub(super) fn bench(args: &BenchArgs, out: &mut impl Write) -> std::result::Result<(), Error> {
    let results: Vec<Result> = args
        .integrator
        .integrators(VerletStart::Taylor)
        .into_iter()
        .map(|integrator| {
            let m = measure(args.bodies, args.steps, args.damping, integrator);
            Result {
                integrator: integrator.name(),
                ns_per_body_step: m.ns_per_body_step,
                checksum: m.checksum,
            }
        })
        .collect();
    match args.format {
        BenchFormat::Json => {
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
        BenchFormat::Text => {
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
                    r.integrator, r.ns_per_body_step, r.checksum
                )?;
            }
        }
    }
    Ok(())
}

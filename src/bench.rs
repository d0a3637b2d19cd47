//! The benchmark scene: a long chain of equal masses between two fixed ends, run through the same
//! core as everything else.

use std::time::Instant;

use crate::core::{Bodies, ForceTerm, Forces, Integrator, Spring, SpringLaw, Vector};
use crate::run::Run;
use crate::scene::Scene;

/// N bodies at (i, 0), mass 1, bodies 0 and N−1 fixed, neighbours joined by springs k = 100,
/// rest length 1 and damping `damping` along the spring, under gravity (0, −9.81).
pub fn chain(bodies: usize, damping: f64) -> Scene<2> {
    let fixed = |i: usize| i == 0 || i + 1 == bodies;
    let springs = (1..bodies)
        .map(|i| Spring {
            a: i - 1,
            b: i,
            law: SpringLaw {
                stiffness: 100.0,
                rest_length: 1.0,
                damping,
            },
        })
        .collect();
    Scene {
        names: vec![String::new(); bodies],
        bodies: Bodies::new((0..bodies).map(|i| (!fixed(i)).then_some(1.0))),
        position: (0..bodies)
            .map(|i| Vector::<2>::new(i as f64, 0.0))
            .collect(),
        velocity: vec![Vector::zeros(); bodies],
        forces: Forces::new([
            ForceTerm::Gravity(Vector::<2>::new(0.0, -9.81)),
            ForceTerm::Springs(springs),
        ]),
        exact: None,
    }
}

/// The time step of the benchmark.
pub const DT: f64 = 0.001;

/// One integrator's result.
#[derive(Clone, Debug, PartialEq)]
pub enum Measurement {
    /// Every step ran: the time per body-step, and Σ(x + y) over all bodies after the run (the
    /// same number on every machine for the same build).
    Timed {
        ns_per_body_step: f64,
        checksum: f64,
    },
    /// The chain diverged at this step (heavy damping makes the explicit methods unstable);
    /// nothing after it ran, so nothing is timed.
    Diverged { step: u64 },
}

/// Runs the chain for `steps` steps under one integrator and times the step loop alone.
pub fn measure(bodies: usize, steps: u64, damping: f64, integrator: Integrator) -> Measurement {
    let mut run = Run::new(chain(bodies, damping), &[integrator], DT).without_bookkeeping();
    let start = Instant::now();
    for _ in 0..steps {
        run.step();
        // A diverged lane stops stepping: the loop would go on timing nothing.
        if run.all_diverged() {
            break;
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    run.stop_overflowing();
    if let Some(step) = run.lanes[0].diverged_at {
        return Measurement::Diverged { step };
    }
    Measurement::Timed {
        ns_per_body_step: seconds * 1e9 / (steps as f64 * bodies as f64),
        checksum: run.lanes[0].state.position.iter().map(|r| r.x + r.y).sum(),
    }
}

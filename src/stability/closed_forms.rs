//! Closed forms of the oscillator's limits: what linear theory from the step must reproduce.

use crate::core::{Integrator, VelocityPrediction, Verlet};

/// The largest stable dt for ÿ + 2ζω·ẏ + ω²·y = 0, in closed form where one is known (always
/// for the three, undamped only for the fourth-order methods): what linear theory from the step
/// must reproduce (see the tests of `theory`).
pub fn oscillator_limit(integrator: Integrator, omega: f64, zeta: f64) -> Option<f64> {
    let limit = match integrator {
        // |1 + h·μ| ≤ 1 for the roots μ = ω(−ζ ± √(ζ² − 1)).
        Integrator::Euler if zeta < 1.0 => 2.0 * zeta,
        Integrator::Euler => 2.0 / (zeta + (zeta * zeta - 1.0).sqrt()),
        // Jury's conditions on λ² − (2 − 2ζωh − ω²h²)·λ + (1 − 2ζωh); Verlet's two-point
        // prediction has the same limit (its characteristic cubic has a root 0 at the limit).
        Integrator::EulerCromer
        | Integrator::Verlet(Verlet {
            prediction: VelocityPrediction::TwoPoint,
            ..
        }) => 2.0 * ((1.0 + zeta * zeta).sqrt() - zeta),
        // The one-point prediction: Euler-Cromer's limit at twice the damping ratio.
        Integrator::Verlet(_) => 2.0 * ((1.0 + 4.0 * zeta * zeta).sqrt() - 2.0 * zeta),
        // |1 + z + z²/2 + z³/6 + z⁴/24| ≤ 1 on the imaginary axis z = i·ω·h up to ω·h = 2√2.
        Integrator::RungeKutta4 if zeta == 0.0 => 2.0 * 2f64.sqrt(),
        Integrator::Yoshida4 if zeta == 0.0 => yoshida_undamped_limit(),
        Integrator::RungeKutta4 | Integrator::Yoshida4 => return None,
        // Backward Euler's |λ| = 1/√(1 + (ω·h)²) and the midpoint's |λ| = 1 (undamped; below 1
        // with damping) hold at every h; so does XPBD's 1/√(1 + (ω·h/n)²) a substep on a
        // spring to a fixed point.
        Integrator::ImplicitEuler | Integrator::ImplicitMidpoint | Integrator::Xpbd { .. } => {
            f64::INFINITY
        }
    };
    Some(limit / omega)
}

/// The largest ω·h for which the triple jump of velocity Verlet on ẍ = −ω²x is stable: the
/// product of its three substep matrices has |trace| ≤ 2 (a 2 × 2 map of determinant 1), found
/// by bisection from the matrices written out, not from the code that steps.
fn yoshida_undamped_limit() -> f64 {
    // Kick-drift-kick over h on (x, v), ω = 1.
    let substep = |h: f64| {
        nalgebra::Matrix2::new(
            1.0 - h * h / 2.0,
            h,
            -h * (1.0 - h * h / 4.0),
            1.0 - h * h / 2.0,
        )
    };
    let w1 = 1.0 / (2.0 - 2f64.cbrt());
    let stable = |y: f64| {
        let step = substep(w1 * y) * substep((1.0 - 2.0 * w1) * y) * substep(w1 * y);
        step.trace().abs() <= 2.0
    };
    let (mut lo, mut hi) = (1.0, 2.0);
    while hi - lo > 1e-15 {
        let mid = (lo + hi) / 2.0;
        if stable(mid) { lo = mid } else { hi = mid }
    }
    lo
}

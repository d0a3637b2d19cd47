//! The fastest normal mode of a spring network: its ω_max·dt decides whether the symplectic
//! methods are stable (ω_max·dt < 2).

use super::random::Lcg;
use super::{Bodies, Spring, Vector};

/// ω_max of the springs linearised about `position`, by power iteration on M^{−1/2}·K·M^{−1/2}.
///
/// `None` when no spring holds a movable body. The Rayleigh quotient converges from below, to
/// about 1e-4 relative for a chain of twenty beads.
pub fn highest_frequency<const D: usize>(
    bodies: &Bodies<D>,
    springs: &[Spring],
    position: &[Vector<D>],
) -> Option<f64> {
    let scale: Vec<f64> = bodies.inverse_mass().iter().map(|w| w.sqrt()).collect();
    // Deterministic, irregular start so no mode is missed by symmetry.
    let mut random = Lcg::new(0x2545_f491_4f6c_dd1d);
    let mut z: Vec<Vector<D>> = (0..bodies.len())
        .map(|i| {
            Vector::from_fn(|_, _| {
                let unit = random.centred();
                if scale[i] > 0.0 { unit } else { 0.0 }
            })
        })
        .collect();
    let mut w = vec![Vector::<D>::zeros(); z.len()];
    let mut lambda = 0.0;
    for _ in 0..400 {
        let mut norm = z.iter().map(|v| v.norm_squared()).sum::<f64>().sqrt();
        if norm.is_infinite() {
            // Stiffness beyond 1e154 makes the squares overflow: scaled down first (only then, so
            // that every other scene keeps its bits).
            let largest = z.iter().map(|v| v.amax()).fold(0.0, f64::max);
            z.iter_mut().for_each(|v| *v /= largest);
            norm = z.iter().map(|v| v.norm_squared()).sum::<f64>().sqrt();
        }
        if norm == 0.0 {
            return None;
        }
        z.iter_mut().for_each(|v| *v /= norm);
        w.fill(Vector::zeros());
        for s in springs {
            let (xa, xb) = (z[s.a] * scale[s.a], z[s.b] * scale[s.b]);
            let k = stiffness_block(s, position[s.b] - position[s.a]);
            let f = k * (xb - xa);
            w[s.a] += f * scale[s.a];
            w[s.b] -= f * scale[s.b];
        }
        // w is −A·z here (spring forces pull displacements back); the Rayleigh quotient is zᵀAz.
        let next = -z.iter().zip(&w).map(|(a, b)| a.dot(b)).sum::<f64>();
        std::mem::swap(&mut z, &mut w);
        z.iter_mut().for_each(|v| *v = -*v);
        if (next - lambda).abs() <= 1e-12 * next.abs() {
            lambda = next;
            break;
        }
        lambda = next;
    }
    (lambda > 0.0).then(|| lambda.sqrt())
}

/// ∂F_a/∂(r_b − r_a) of one spring: k along the spring, the tension k(ℓ − L)/ℓ across it.
fn stiffness_block<const D: usize>(s: &Spring, d: Vector<D>) -> nalgebra::SMatrix<f64, D, D> {
    let identity = nalgebra::SMatrix::<f64, D, D>::identity();
    let length = d.norm();
    let law = &s.law;
    if law.rest_length == 0.0 || length == 0.0 {
        return identity * law.stiffness;
    }
    let u = d / length;
    let along = u * u.transpose();
    // A compressed spring's negative cross term would send the power iteration after a negative
    // eigenvalue (a buckling mode, not an oscillation): it is left out.
    let tension = (law.stiffness * (length - law.rest_length) / length).max(0.0);
    along * law.stiffness + (identity - along) * tension
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::SpringLaw;

    #[test]
    fn a_mass_on_a_spring_has_omega_root_k_over_m() {
        let bodies = Bodies::new([None, Some(4.0)]);
        let spring = Spring {
            a: 0,
            b: 1,
            law: SpringLaw {
                stiffness: 9.0,
                rest_length: 0.0,
                damping: 0.0,
            },
        };
        let omega = highest_frequency(
            &bodies,
            &[spring],
            &[Vector::<2>::zeros(), Vector::<2>::x()],
        )
        .unwrap();
        assert!((omega - 1.5).abs() < 1e-12);
    }

    #[test]
    fn a_stiffness_whose_square_overflows_still_has_its_frequency() {
        let bodies = Bodies::new([None, Some(1.0)]);
        let spring = Spring {
            a: 0,
            b: 1,
            law: SpringLaw {
                stiffness: 1e200,
                rest_length: 0.0,
                damping: 0.0,
            },
        };
        let omega = highest_frequency(
            &bodies,
            &[spring],
            &[Vector::<1>::zeros(), Vector::<1>::x()],
        );
        assert_eq!(omega, Some(1e100));
    }

    #[test]
    fn a_fixed_fixed_chain_matches_the_closed_form() {
        let n = 10;
        let (k, m) = (50.0, 0.2);
        let bodies = Bodies::new((0..n + 2).map(|i| (i > 0 && i <= n).then_some(m)));
        let position: Vec<Vector<1>> = (0..n + 2).map(|i| Vector::<1>::new(i as f64)).collect();
        let springs: Vec<Spring> = (0..=n)
            .map(|i| Spring {
                a: i,
                b: i + 1,
                law: SpringLaw {
                    stiffness: k,
                    rest_length: 1.0,
                    damping: 0.0,
                },
            })
            .collect();
        let omega = highest_frequency(&bodies, &springs, &position).unwrap();
        let theory =
            2.0 * (k / m).sqrt() * (n as f64 * std::f64::consts::PI / (2.0 * (n + 1) as f64)).sin();
        assert!((omega / theory - 1.0).abs() < 1e-6, "{omega} vs {theory}");
    }

    #[test]
    fn no_springs_no_frequency() {
        assert_eq!(
            highest_frequency::<2>(&Bodies::new([Some(1.0)]), &[], &[Vector::zeros()]),
            None
        );
    }
}

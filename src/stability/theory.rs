//! Linear theory from the step itself: the Jacobian of an integrator's own one-step map about
//! the equilibrium (by finite differences of [`Integrator::step`]), and the largest dt at which
//! that map's spectral radius is at most 1; for explicit Euler, whose map is I + dt·A, from the
//! eigenvalues of the linearised equation of motion A itself.
//!
//! Nothing here knows a closed form: the oscillator's ω·dt = 2, Euler's 2ζ/ω and the chain's
//! 2/ω_max come out of the eigenvalues (the tests check them against [`super::closed_forms`] to
//! 10⁻⁶, Euler's to 10⁻⁹).

use std::sync::OnceLock;

use nalgebra::{DMatrix, DVector};

use super::bisection::bisect;
use super::spectrum::{eigenvalues, spectral_radius};
use super::{Equilibrium, UNCONDITIONAL_TRIALS};
use crate::core::{Carried, Integrator, Simd, Vector, Verlet};
use crate::scene::Scene;

/// The most degrees of freedom (movable bodies × dimension) a dense eigenproblem is built for:
/// the search for a limit takes some forty eigendecompositions of the step's map (Verlet's has
/// 3 × 200 rows), each n³, which took 27 s for Verlet on a 2-D rope of 100 beads
/// (docs/performance.md, "Stability").
pub const MAX_DEGREES_OF_FREEDOM: usize = 200;

/// How far above 1 a spectral radius may be and still count as 1: roundoff in the finite
/// differences. Undamped symplectic maps have |λ| = 1 exactly below their limit.
const ROUNDOFF_RADIUS: f64 = 1e-9;

/// [`UNCONDITIONAL_TRIALS`] in words: "1, 10, 100 and 1000".
pub fn trial_factors() -> String {
    let factors: Vec<String> = UNCONDITIONAL_TRIALS.map(|f| f.to_string()).into();
    let (last, rest) = factors.split_last().expect("trials");
    format!("{} and {last}", rest.join(", "))
}

/// What linear theory says about one integrator on one scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Theory {
    /// The spectral radius of the step is at most 1 for every dt up to `max_dt` (to 10⁻⁹ relative).
    Stable { max_dt: f64 },
    /// The linearised step grows at every dt > 0: some mode is undamped (explicit Euler).
    Never,
    /// The spectral radius is at most 1 at each of [`UNCONDITIONAL_TRIALS`] × the lesson's dt:
    /// an implicit method (or XPBD) on springs, meant to be stable whatever the dt.
    Unconditional,
    /// No static equilibrium to linearise about: free fall, a free body, a scene that never rests.
    NoEquilibrium,
    /// Gravitation between bodies: an orbit never rests, and its hard part, the close encounter,
    /// is as nonlinear as motion gets.
    Gravitation,
    /// Too many degrees of freedom for a dense eigenproblem.
    TooLarge { degrees_of_freedom: usize },
    /// The eigenvalues of the step at `dt` could not be found (the QR iteration did not
    /// converge, or the linearised step is not finite: a force too large to difference); the
    /// search stops there.
    Unconverged { dt: f64 },
}

impl Theory {
    /// The largest stable dt as a number: 0 for [`Theory::Never`], `None` where there is no theory.
    /// [`dt`](Self::dt), with ∞ for a method stable at every dt: the limit as the tables print it.
    pub fn limit(self) -> Option<f64> {
        match self {
            Self::Unconditional => Some(f64::INFINITY),
            theory => theory.dt(),
        }
    }

    pub fn dt(self) -> Option<f64> {
        match self {
            Self::Stable { max_dt } => Some(max_dt),
            Self::Never => Some(0.0),
            Self::NoEquilibrium
            | Self::Unconditional
            | Self::Gravitation
            | Self::TooLarge { .. }
            | Self::Unconverged { .. } => None,
        }
    }

    /// Why there is no number, or what the number means, in words.
    pub fn explain(self) -> String {
        match self {
            Self::Stable { .. } => "spectral radius of the linearised step ≤ 1".into(),
            Self::Never => "never stable: the linearised step grows at every dt".into(),
            Self::Unconditional => format!(
                "stable at every dt tried: the spectral radius of the linearised step is ≤ 1 at \
                 {} × the lesson's dt",
                trial_factors()
            ),
            Self::NoEquilibrium => "no static equilibrium to linearise about".into(),
            Self::Gravitation => "gravitation between bodies: no static equilibrium, and a close \
                                  encounter is nonlinear; linear theory does not apply"
                .into(),
            Self::TooLarge { degrees_of_freedom } => format!(
                "{degrees_of_freedom} degrees of freedom; linear theory is computed for at most \
                 {MAX_DEGREES_OF_FREEDOM}"
            ),
            Self::Unconverged { dt } => {
                format!(
                    "the eigenvalues of the linearised step at dt = {dt:e} s did not converge, or \
                     the step overflowed"
                )
            }
        }
    }
}

impl<const D: usize> Equilibrium<D> {
    /// The Jacobian of one step of `integrator` at `dt` about the equilibrium at rest, over the
    /// quantities the step carries from one step to the next (see [`Integrator::carries`]): the
    /// matrix of the method's own one-step map.
    pub fn step_jacobian(&self, scene: &Scene<D>, integrator: Integrator, dt: f64) -> DMatrix<f64> {
        // Compensated sums are the same map up to roundoff, and roundoff is what they track.
        let integrator = match integrator {
            Integrator::Verlet(options) => Integrator::Verlet(Verlet {
                compensated: false,
                ..options
            }),
            other => other,
        };
        let rest = vec![Vector::<D>::zeros(); scene.len()];
        let base = integrator.start(
            &scene.bodies,
            &scene.forces,
            self.position.clone(),
            rest,
            dt,
        );
        // Perturbations that move a position by about h in one step, whatever the quantity.
        let h = 1e-4 * scene.size().max(1.0);
        let carried: Vec<(Carried, usize, usize, f64)> = integrator
            .carries()
            .iter()
            .flat_map(|&field| {
                self.coordinates.iter().map(move |&(b, k)| {
                    let scale = match field {
                        Carried::Position => h,
                        Carried::Velocity | Carried::HalfStepVelocity => h / dt,
                        Carried::Force | Carried::PreviousForce => {
                            h * scene.bodies.mass()[b] / (dt * dt)
                        }
                    };
                    (field, b, k, scale)
                })
            })
            .collect();
        let n = carried.len();
        let after = |shift: usize, by: f64| -> DVector<f64> {
            let mut state = base.clone();
            let (field, b, k, scale) = carried[shift];
            state.carried_mut(field)[b][k] += by * scale;
            if integrator.carries() == [Carried::Position, Carried::Velocity] {
                // The forces of a method that carries only r and v are F(r, v) of its state.
                state.evaluate_forces(&scene.bodies, &scene.forces, 0.0);
            }
            integrator.step::<D, false>(
                Simd::Baseline,
                &scene.bodies,
                &scene.forces,
                &mut state,
                dt,
            );
            DVector::from_iterator(
                n,
                carried
                    .iter()
                    .map(|&(field, b, k, scale)| state.carried(field)[b][k] / scale),
            )
        };
        // Central differences at h and h/2, extrapolated (Richardson): the error is O(h⁴).
        let mut jacobian = DMatrix::zeros(n, n);
        for j in 0..n {
            let wide = (after(j, 1.0) - after(j, -1.0)) / 2.0;
            let narrow = after(j, 0.5) - after(j, -0.5);
            jacobian.set_column(j, &((narrow * 4.0 - wide) / 3.0));
        }
        jacobian
    }

    /// The spectral radius of one step of `integrator` at `dt`, without the free directions;
    /// `None` if the eigenvalues do not converge.
    pub fn spectral_radius(
        &self,
        scene: &Scene<D>,
        integrator: Integrator,
        dt: f64,
    ) -> Option<f64> {
        let jacobian = self.step_jacobian(scene, integrator, dt);
        spectral_radius(self.without_free(scene, integrator, jacobian))
    }

    /// Linear theory for `integrator`, searched from the lesson's dt `start`.
    pub fn theory(&self, scene: &Scene<D>, integrator: Integrator, start: f64) -> Theory {
        if self.degrees_of_freedom() > MAX_DEGREES_OF_FREEDOM {
            return Theory::TooLarge {
                degrees_of_freedom: self.degrees_of_freedom(),
            };
        }
        if integrator == Integrator::Euler {
            return self.euler_theory(scene, start);
        }
        if integrator.is_unconditionally_stable() {
            return self.unconditional_theory(scene, integrator, start);
        }
        // The first dt whose eigenvalues do not converge ends the search: every further
        // question is answered at once, and the answer is that dt.
        let unconverged = OnceLock::new();
        let stable = |dt: f64, _: &dyn Fn() -> bool| {
            if unconverged.get().is_some() {
                return Some(false);
            }
            let radius = self.spectral_radius(scene, integrator, dt);
            if radius.is_none() {
                let _ = unconverged.set(dt);
            }
            Some(radius.is_some_and(|radius| radius <= 1.0 + ROUNDOFF_RADIUS))
        };
        // 10⁻⁹: an eigendecomposition is cheap, and the closed forms are checked to 10⁻⁶.
        let found = bisect(stable, start, 1e-9);
        if let Some(&dt) = unconverged.get() {
            return Theory::Unconverged { dt };
        }
        match found {
            Some(0.0) => Theory::Never,
            Some(max_dt) => Theory::Stable { max_dt },
            None => Theory::NoEquilibrium, // stable at every dt: nothing restores, nothing limits
        }
    }

    /// A method meant to be stable at every dt, asked at [`UNCONDITIONAL_TRIALS`] × `start` (its
    /// Newton iterations end at a tolerance, which makes the finite differences of its map, and
    /// so its radius, uncertain to about 10⁻⁸ at the largest dts a bisection would reach); where
    /// the radius passes 1, the search for the limit below.
    fn unconditional_theory(&self, scene: &Scene<D>, integrator: Integrator, start: f64) -> Theory {
        for factor in UNCONDITIONAL_TRIALS {
            let dt = start * factor;
            match self.spectral_radius(scene, integrator, dt) {
                None => return Theory::Unconverged { dt },
                Some(radius) if radius > 1.0 + ROUNDOFF_RADIUS => {
                    let stable = |dt: f64, _: &dyn Fn() -> bool| {
                        Some(
                            self.spectral_radius(scene, integrator, dt)
                                .is_some_and(|radius| radius <= 1.0 + ROUNDOFF_RADIUS),
                        )
                    };
                    return match bisect(stable, dt, 1e-9) {
                        Some(0.0) => Theory::Never,
                        Some(max_dt) => Theory::Stable { max_dt },
                        None => Theory::Unconditional,
                    };
                }
                Some(_) => {}
            }
        }
        Theory::Unconditional
    }

    /// Explicit Euler's map is exactly I + dt·A, A the linearised equation of motion (see
    /// [`Equilibrium::linearised_motion`]), so its eigenvalues are 1 + dt·μ for the eigenvalues μ
    /// of A. |1 + dt·μ| ≤ 1 gives dt ≤ −2·Re μ/|μ|²; an undamped mode (Re μ = 0, up to roundoff)
    /// grows at every dt, however small — which a tolerance on the radius itself could not tell
    /// apart from roundoff, since the growth 1 + (|μ|·dt)²/2 tends to 1. A comes from the
    /// stiffness and damping, which hold no dt, not from the step's own Jacobian J as (J − I)/dt:
    /// that division multiplied J's roundoff by 1/dt, and jelly-cube's limit, 3.001426·10⁻⁷ s
    /// with J taken at its dt, became 3.001541·10⁻⁷ s with J at 100 × it. Against an independent
    /// computation (docs/checks/limits.py: analytic K and C, numpy) the limits agree to 2·10⁻⁷
    /// on jelly-cube (3.001542·10⁻⁷ s), whose barely damped swing (ζ = 2.8·10⁻⁷) sets it, and
    /// to 3·10⁻⁸ on spring-chain.
    fn euler_theory(&self, scene: &Scene<D>, start: f64) -> Theory {
        // A free direction's double μ = 0 (a Jordan block) would split by roundoff into a pair
        // ±√ε·s, which may have Re μ ≥ 0.
        let motion = self.without_free(scene, Integrator::Euler, self.linearised_motion(scene));
        let Some(mu) = eigenvalues(motion) else {
            return Theory::Unconverged { dt: start };
        };
        let fastest = mu.iter().map(|m| m.norm()).fold(0.0, f64::max);
        let mut limit = f64::INFINITY;
        for m in mu.iter().filter(|m| m.norm() > 1e-9 * fastest) {
            if m.re >= -ROUNDOFF_RADIUS * m.norm() {
                return Theory::Never;
            }
            limit = limit.min(-2.0 * m.re / m.norm_sqr());
        }
        if limit.is_finite() {
            Theory::Stable { max_dt: limit }
        } else {
            Theory::NoEquilibrium
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::OnceLock;

    use super::*;
    use crate::core::{Bodies, ForceTerm, Forces, Spring, SpringLaw, VelocityPrediction};
    use crate::stability::closed_forms::oscillator_limit;

    /// N equal masses m on N + 1 equal springs (k, rest length `rest`, damper c) between two
    /// fixed ends one apart, in 1-D, under gravity g along the line.
    fn chain(n: usize, k: f64, m: f64, c: f64, rest: f64, g: f64) -> Scene<1> {
        let bodies = Bodies::new((0..n + 2).map(|i| (i > 0 && i <= n).then_some(m)));
        let position = (0..n + 2).map(|i| Vector::<1>::new(i as f64)).collect();
        let law = SpringLaw {
            stiffness: k,
            rest_length: rest,
            damping: c,
        };
        let springs = (0..=n).map(|a| Spring { a, b: a + 1, law }).collect();
        Scene {
            names: (0..n + 2).map(|i| i.to_string()).collect(),
            bodies,
            position,
            velocity: vec![Vector::zeros(); n + 2],
            forces: Forces::new([
                ForceTerm::Gravity(Vector::<1>::new(g)),
                ForceTerm::Springs(springs),
            ]),
            contacts: None,
            exact: None,
        }
    }

    fn theory(scene: &Scene<1>, integrator: Integrator) -> Theory {
        Equilibrium::of(scene)
            .unwrap()
            .theory(scene, integrator, 0.01)
    }

    fn two_point() -> Integrator {
        Integrator::VERLET.predicting(VelocityPrediction::TwoPoint)
    }

    #[test]
    fn the_oscillator_limits_come_out_of_the_step() {
        let omega: f64 = 2.0;
        for zeta in [0.0, 0.05, 0.5, 1.0, 3.0] {
            // One mass between a fixed end and nothing: the chain of one with one spring cut.
            let mut scene = chain(1, omega * omega, 1.0, 2.0 * zeta * omega, 0.0, -1.0);
            let spring = scene.forces.springs()[0];
            scene.forces = Forces::new([
                ForceTerm::Gravity(Vector::<1>::new(-1.0)),
                ForceTerm::Springs(vec![spring]),
            ]);
            for integrator in [
                Integrator::Euler,
                Integrator::EulerCromer,
                Integrator::VERLET,
                two_point(),
                Integrator::RungeKutta4,
                Integrator::Yoshida4,
            ] {
                let found = theory(&scene, integrator);
                if zeta == 0.0 && integrator == Integrator::Euler {
                    assert_eq!(found, Theory::Never);
                    continue;
                }
                let Some(closed) = oscillator_limit(integrator, omega, zeta) else {
                    continue; // the fourth-order methods with damping: see the next test
                };
                let dt = found.dt().unwrap();
                // Euler's from the equation of motion, the others' bisected to 10⁻⁹. Critically
                // damped, Euler's μ is a double root, which the stiffness's roundoff (10⁻¹⁰ of
                // it) splits by its square root: 1.00004·10⁻⁶ here.
                let within = match integrator {
                    Integrator::Euler if zeta == 1.0 => 1e-5,
                    Integrator::Euler => 1e-9,
                    _ => 1e-6,
                };
                assert!(
                    (dt / closed - 1.0).abs() < within,
                    "ζ = {zeta}, {integrator:?}: {dt} vs {closed}"
                );
            }
        }
    }

    /// Euler's limit comes from the stiffness and damping, which hold no dt: searched from the
    /// lesson's dt or from 100 × it, it is the same number. From the step's Jacobian as (J − I)/dt
    /// it was not: jelly-cube's 3.001426·10⁻⁷ s became 3.001541·10⁻⁷ s.
    #[test]
    fn eulers_limit_does_not_depend_on_the_dt_it_is_searched_from() {
        for id in [
            "jelly-cube",
            "spring-chain",
            "goo-bridge",
            "damped-oscillator",
        ] {
            let lesson = crate::lesson::builtin(id).unwrap();
            crate::with_dimension!(lesson.dimensions, D => {
                let scene = lesson.scene::<D>();
                let equilibrium = Equilibrium::of(&scene).unwrap();
                let at = |dt: f64| equilibrium.theory(&scene, Integrator::Euler, dt);
                assert!(at(lesson.dt).dt().unwrap() > 0.0, "{id}: {:?}", at(lesson.dt));
                assert_eq!(at(lesson.dt), at(100.0 * lesson.dt), "{id}");
            });
        }
    }

    /// Euler's limits where a barely damped mode sets them agree with an independent computation
    /// to 10⁻⁶: `python3 docs/checks/limits.py` (analytic K and C, numpy's eigenvalues) gives
    /// 3.001543·10⁻⁷ s on jelly-cube (its swing, ζ = 2.8·10⁻⁷) and 5.982364·10⁻⁸ s on
    /// spring-chain (ζ = 9.9·10⁻⁷). The damping taken at 10⁻⁶ of the scene's speed was 7·10⁻⁶
    /// low on jelly-cube, (J − I)/dt 4·10⁻⁵.
    #[test]
    fn eulers_barely_damped_limits_agree_with_an_independent_computation() {
        for (id, independent) in [("jelly-cube", 3.001543e-7), ("spring-chain", 5.982364e-8)] {
            let lesson = crate::lesson::builtin(id).unwrap();
            crate::with_dimension!(lesson.dimensions, D => {
                let scene = lesson.scene::<D>();
                let equilibrium = Equilibrium::of(&scene).unwrap();
                let dt = equilibrium.theory(&scene, Integrator::Euler, lesson.dt).dt().unwrap();
                assert!((dt / independent - 1.0).abs() < 1e-6, "{id}: {dt} vs {independent}");
            });
        }
    }

    /// Two equal masses on one damped spring at its rest length, floating in the plane: they
    /// move apart and together (ω² = 2k/m, ζ = c/(m·ω)), and move and turn freely.
    #[test]
    fn free_motion_is_neither_stable_nor_unstable() {
        let (k, m, c) = (8.0, 1.0, 0.4);
        let law = SpringLaw {
            stiffness: k,
            rest_length: 1.0,
            damping: c,
        };
        let scene = Scene {
            names: vec!["a".into(), "b".into()],
            bodies: Bodies::new([Some(m), Some(m)]),
            position: vec![Vector::<2>::new(0.0, 0.0), Vector::<2>::new(1.0, 0.0)],
            velocity: vec![Vector::zeros(); 2],
            forces: Forces::new([ForceTerm::Springs(vec![Spring { a: 0, b: 1, law }])]),
            contacts: None,
            exact: None,
        };
        let equilibrium = Equilibrium::of(&scene).unwrap();
        // Two translations and the turn; the stretch is stiff and damped.
        assert_eq!(equilibrium.free_directions(&scene).ncols(), 3);
        let omega = (2.0 * k / m).sqrt();
        let zeta = c / (m * omega);
        for integrator in [
            Integrator::Euler,
            Integrator::EulerCromer,
            Integrator::VERLET,
            two_point(),
        ] {
            let dt = equilibrium.theory(&scene, integrator, 0.01).dt().unwrap();
            let closed = oscillator_limit(integrator, omega, zeta).unwrap();
            let within = if integrator == Integrator::Euler {
                1e-9
            } else {
                1e-6
            };
            assert!(
                (dt / closed - 1.0).abs() < within,
                "{integrator:?}: {dt} vs {closed}"
            );
        }
    }

    /// The damped limits of the fourth-order methods have no closed form; these ω·dt come from
    /// an independent Python computation (its own integrators, the spectral radius of their
    /// one-step matrices on (x, v) for RK4 and (x, v, a) for Yoshida, bisected to 10⁻¹⁰).
    #[test]
    fn the_damped_fourth_order_limits_agree_with_an_independent_computation() {
        let omega: f64 = 2.0;
        for (zeta, rk4, yoshida) in [
            (0.05, 2.9097996855, 1.6365943783),
            (0.2, 2.9400876652, 1.4673897902),
            (1.0, 2.7852935634, 0.4869836730),
        ] {
            let mut scene = chain(1, omega * omega, 1.0, 2.0 * zeta * omega, 0.0, -1.0);
            let spring = scene.forces.springs()[0];
            scene.forces = Forces::new([
                ForceTerm::Gravity(Vector::<1>::new(-1.0)),
                ForceTerm::Springs(vec![spring]),
            ]);
            for (integrator, expected) in [
                (Integrator::RungeKutta4, rk4),
                (Integrator::Yoshida4, yoshida),
            ] {
                let dt = theory(&scene, integrator).dt().unwrap();
                assert!(
                    (dt * omega / expected - 1.0).abs() < 1e-6,
                    "ζ = {zeta}, {integrator:?}: ω·dt = {} vs {expected}",
                    dt * omega
                );
            }
        }
    }

    #[test]
    fn a_linear_chain_breaks_at_two_over_omega_max() {
        let (n, k, m): (usize, f64, f64) = (10, 50.0, 0.2);
        let omega_max =
            2.0 * (k / m).sqrt() * (n as f64 * std::f64::consts::PI / (2.0 * (n + 1) as f64)).sin();
        // With gravity along the line the equilibrium is no longer evenly spaced.
        let scene = chain(n, k, m, 0.0, 0.0, -9.81);
        for integrator in [Integrator::EulerCromer, Integrator::VERLET, two_point()] {
            let dt = theory(&scene, integrator).dt().unwrap();
            assert!(
                (dt * omega_max / 2.0 - 1.0).abs() < 1e-6,
                "{integrator:?}: {dt}"
            );
        }
        assert_eq!(theory(&scene, Integrator::Euler), Theory::Never);
    }

    #[test]
    fn the_equilibrium_of_a_hanging_chain_balances_its_weight() {
        let scene = chain(3, 100.0, 0.5, 0.0, 0.25, -9.81);
        let equilibrium = Equilibrium::of(&scene).unwrap();
        // Gravity pulls towards the first end: each mass makes the link above it stretch by m·g/k
        // more than the one below, so the last link is 3·m·g/k longer than the first.
        let r: Vec<f64> = equilibrium.position.iter().map(|p| p.x).collect();
        let (first, last) = (r[1] - r[0], r[4] - r[3]);
        assert!((last - first - 3.0 * 0.5 * 9.81 / 100.0).abs() < 1e-9);
    }

    #[test]
    fn free_fall_has_no_equilibrium_and_big_scenes_are_refused() {
        let mut scene = chain(2, 1.0, 1.0, 0.0, 0.0, -9.81);
        scene.forces = Forces::new([ForceTerm::Gravity(Vector::<1>::new(-9.81))]);
        assert!(Equilibrium::of(&scene).is_none());
        let big = chain(MAX_DEGREES_OF_FREEDOM + 1, 1.0, 1.0, 0.0, 0.0, 0.0);
        let equilibrium = Equilibrium {
            position: big.position.clone(),
            coordinates: (1..=MAX_DEGREES_OF_FREEDOM + 1).map(|b| (b, 0)).collect(),
            free: OnceLock::new(),
        };
        assert!(matches!(
            equilibrium.theory(&big, Integrator::EulerCromer, 0.01),
            Theory::TooLarge { .. }
        ));
    }
}

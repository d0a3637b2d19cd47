//! Where each method breaks: linear theory from the integrator's own linearised step, and the
//! largest dt at which a measured run stays bounded, found by bisection beside it.
//!
//! One entry point serves `ruch stability`, the report's stability column, the long runs'
//! numerical frequencies and a lesson's `theory_dt` / `stable_dt` claims: [`Analysis`] of a
//! scene (its equilibrium found once), and [`limits`] of a lesson's methods.
//!
//! - [`equilibrium`]: the static equilibrium and its free directions;
//! - [`theory`]: the step's Jacobian, its spectral radius, the largest dt where it is ≤ 1;
//! - [`trial`]: a measured run from the nudged equilibrium and the criterion that judges it;
//! - [`bisection`]: the search both share, asking ahead on an idle core;
//! - [`closed_forms`]: the oscillator's limits in closed form, which the theory must reproduce;
//! - `spectrum`: the dense eigenvalue and singular value decompositions, bounded.

mod bisection;
mod closed_forms;
mod equilibrium;
mod spectrum;
mod theory;
mod trial;

use std::borrow::Cow;

use nalgebra::Complex;
use rayon::prelude::*;

use crate::core::Integrator;
use crate::lesson::Lesson;
use crate::scene::Scene;
use crate::with_dimension;

use bisection::bisect;
pub use closed_forms::oscillator_limit;
pub use equilibrium::{Equilibrium, degrees_of_freedom};
pub use theory::{Theory, trial_factors};
pub use trial::{Criterion, Trial};

/// The most force terms (bodies plus springs) a lesson may have for a stability search or a
/// report: beyond, some forty trials (or two dozen timed runs) of thousands of steps each would
/// take hours.
pub const MAX_FORCE_TERMS: usize = 100_000;

/// Refuses, before any work, a lesson too big for `what` (the many runs `why` describes) to end
/// in reasonable time: beyond [`MAX_FORCE_TERMS`] force terms (see [`Lesson::force_terms`]).
pub fn small_enough(lesson: &Lesson, what: &str, why: &str) -> Result<(), String> {
    let terms = lesson.force_terms();
    if terms > MAX_FORCE_TERMS {
        return Err(format!(
            "{}: {terms} force terms (bodies, springs, drives, attracting pairs); {what} takes at \
             most {MAX_FORCE_TERMS} ({why})",
            lesson.origin
        ));
    }
    Ok(())
}

/// Refuses, before any work, a lesson too big for a stability search: [`small_enough`], and at
/// most [`equilibrium::MAX_DEGREES_OF_FREEDOM`], the size of the dense systems the search for
/// the equilibrium every trial starts from solves.
pub fn searchable(lesson: &Lesson) -> Result<(), String> {
    small_enough(
        lesson,
        "a stability search",
        "some forty runs of thousands of steps each",
    )?;
    let movable = lesson.bodies.iter().filter(|b| b.mass.is_some()).count();
    let degrees_of_freedom = movable * lesson.dimensions;
    let most = equilibrium::MAX_DEGREES_OF_FREEDOM;
    if degrees_of_freedom > most {
        return Err(format!(
            "{}: {degrees_of_freedom} degrees of freedom (movable bodies × dimensions); a \
             stability search takes at most {most} (the equilibrium it starts from is found with \
             dense {most} × {most} systems)",
            lesson.origin
        ));
    }
    Ok(())
}

/// What a stability analysis of `lesson` leaves out, where it has collisions, in a sentence.
pub fn contacts_left_out(lesson: &Lesson) -> Option<&'static str> {
    lesson.contacts.as_ref().map(|_| {
        "left out: the collisions; theory and trials are of the scene without its walls and \
         spheres. The reflect and event models change velocities at instants, which no linear \
         step describes: a scene resting on a wall is analysed as if the wall were not there"
    })
}

/// What a stability analysis of `lesson` leaves out, where it has forces of time, in a sentence.
pub fn forces_of_time_left_out(lesson: &Lesson) -> Option<String> {
    let (drives, shakes) = (lesson.drives.len(), lesson.shakes.len());
    if drives + shakes == 0 {
        return None;
    }
    let plural =
        |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    let what = match (drives, shakes) {
        (_, 0) => plural(drives, "drive", "drives"),
        (0, _) => plural(shakes, "shaken anchor", "shaken anchors"),
        _ => format!(
            "{} and {}",
            plural(drives, "drive", "drives"),
            plural(shakes, "shaken anchor", "shaken anchors")
        ),
    };
    Some(format!(
        "left out: the {what}; theory and trials are of the scene without its forces of time. A \
         drive on springs without rest length leaves the limits as they are; a shaken anchor, or \
         a drive on a nonlinear scene, can move them (parametric resonance), which this does not \
         measure"
    ))
}

/// What stability can say about one scene: its equilibrium, found once, and the questions every
/// caller asks of it.
#[derive(Clone, Debug)]
pub struct Analysis<'s, const D: usize> {
    /// The scene without its forces of time (see [`Forces::autonomous`]).
    ///
    /// [`Forces::autonomous`]: crate::core::Forces::autonomous
    scene: Cow<'s, Scene<D>>,
    equilibrium: Option<Equilibrium<D>>,
}

impl<'s, const D: usize> Analysis<'s, D> {
    /// The analysis of `scene`'s autonomous part, its forces of time left out (a linear scene's
    /// stability does not depend on them; a nonlinear one's or a shaken anchor's can, which this
    /// does not measure: see [`forces_of_time_left_out`]).
    ///
    /// Its collisions are left out too (see [`contacts_left_out`]).
    pub fn of(scene: &'s Scene<D>) -> Self {
        let scene = if scene.forces.is_autonomous() && scene.contacts.is_none() {
            Cow::Borrowed(scene)
        } else {
            Cow::Owned(Scene {
                forces: scene.forces.autonomous(),
                contacts: None,
                ..scene.clone()
            })
        };
        let equilibrium = Equilibrium::of(&scene);
        Self { scene, equilibrium }
    }

    /// What theory says without an equilibrium: the scene is too big to search for one, or it
    /// has none.
    fn without_equilibrium(&self) -> Theory {
        match degrees_of_freedom(&self.scene) {
            n if n > equilibrium::MAX_DEGREES_OF_FREEDOM => Theory::TooLarge {
                degrees_of_freedom: n,
            },
            _ if self.scene.forces.has_gravitation() => Theory::Gravitation,
            _ => Theory::NoEquilibrium,
        }
    }

    /// The static equilibrium, where the scene has one.
    pub fn equilibrium(&self) -> Option<&Equilibrium<D>> {
        self.equilibrium.as_ref()
    }

    /// Linear theory for `integrator`, searched from the dt `start`.
    pub fn theory(&self, integrator: Integrator, start: f64) -> Theory {
        self.equilibrium.as_ref().map_or_else(
            || self.without_equilibrium(),
            |e| e.theory(&self.scene, integrator, start),
        )
    }

    /// The eigenvalues of one step of `integrator` at `dt` about the equilibrium; `None` without
    /// one, or if they do not converge.
    pub fn step_eigenvalues(&self, integrator: Integrator, dt: f64) -> Option<Vec<Complex<f64>>> {
        let jacobian = self
            .equilibrium()?
            .step_jacobian(&self.scene, integrator, dt);
        spectrum::eigenvalues(jacobian)
    }

    /// The eigenvalue of the motion among those of [`Analysis::step_eigenvalues`]: the one of
    /// largest argument within a factor two of the spectral radius. That leaves out the
    /// eigenvalues of the forces Verlet and Yoshida carry, which are roundoff-sized without
    /// damping (any argument) and about a tenth with it, far from the unit circle.
    pub fn motion_eigenvalue(&self, integrator: Integrator, dt: f64) -> Option<Complex<f64>> {
        let lambda = self.step_eigenvalues(integrator, dt)?;
        let radius = lambda.iter().map(|l| l.norm()).fold(0.0, f64::max);
        lambda
            .into_iter()
            .filter(|l| l.norm() >= 0.5 * radius)
            .max_by(|a, b| a.arg().abs().total_cmp(&b.arg().abs()))
    }

    /// Theory and the measured search for `integrator`, the search started at theory's limit (or
    /// at `start` where theory has none).
    pub fn limit(&self, integrator: Integrator, start: f64, criterion: Criterion) -> Limit {
        let Some(equilibrium) = &self.equilibrium else {
            return Limit {
                integrator,
                max_stable_dt: None,
                theory: self.without_equilibrium(),
                growth_at_measured: None,
            };
        };
        let trial = Trial::new(&self.scene, equilibrium);
        let theory = equilibrium.theory(&self.scene, integrator, start);
        let from = theory.dt().filter(|&dt| dt > 0.0).unwrap_or(start);
        let bounded = |dt, abandoned: &dyn Fn() -> bool| {
            trial.is_bounded_unless(integrator, dt, criterion, abandoned)
        };
        let max_stable_dt = if theory == Theory::Unconditional {
            // Trials at a few dts up to 1000 × the lesson's, not a search to 2⁴⁰ × it; from the
            // first that grows, if one does, the search for its limit.
            let short = Criterion {
                steps: criterion.steps.min(UNCONDITIONAL_TRIAL_STEPS),
                ..criterion
            };
            let bounded = |dt, abandoned: &dyn Fn() -> bool| {
                trial.is_bounded_unless(integrator, dt, short, abandoned)
            };
            UNCONDITIONAL_TRIALS
                .iter()
                .map(|&factor| start * factor)
                .find(|&dt| bounded(dt, &|| false) == Some(false))
                .and_then(|dt| bisect(bounded, dt, 1e-6))
        } else {
            bisect(bounded, from, 1e-6)
        };
        let small = !matches!(theory, Theory::TooLarge { .. });
        let growth_at_measured = max_stable_dt
            .filter(|&dt| dt > 0.0 && small)
            .and_then(|dt| equilibrium.spectral_radius(&self.scene, integrator, dt));
        Limit {
            integrator,
            max_stable_dt,
            theory,
            growth_at_measured,
        }
    }
}

/// The dts, as multiples of the lesson's, at which a method theory calls unconditionally stable
/// is tried.
pub const UNCONDITIONAL_TRIALS: [f64; 4] = [1.0, 10.0, 100.0, 1000.0];

/// The steps of each trial of a method theory calls unconditionally stable: past the 22,215 steps
/// in which a bounded swing comes back (see [`Criterion`]), and short enough for an implicit step
/// of a few hundred unknowns (some 80 µs on spring-chain) to end in seconds.
pub const UNCONDITIONAL_TRIAL_STEPS: u64 = 25_000;

/// One integrator's limit, measured and in theory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    pub integrator: Integrator,
    /// The largest dt the criterion calls stable; `None` if stable at every dt tried (up to
    /// 2⁴⁰ times the lesson's; for an unconditionally stable method, at each of
    /// [`UNCONDITIONAL_TRIALS`]) or when there is no equilibrium to be stable about.
    pub max_stable_dt: Option<f64>,
    pub theory: Theory,
    /// The growth per step the linear theory predicts at `max_stable_dt`, where both exist.
    pub growth_at_measured: Option<f64>,
}

impl Limit {
    /// The theoretical limit as a number (0: never stable), where there is one.
    pub fn theory_dt(&self) -> Option<f64> {
        self.theory.dt()
    }

    /// Why the measured limit differs from theory by more than 1 %, where it does.
    pub fn disagreement(&self, criterion: Criterion) -> Option<String> {
        let measured = self.max_stable_dt?;
        let grows = self.growth_at_measured.is_some_and(|growth| growth > 1.0);
        // Under a load, XPBD comes to rest where one projection a substep leaves its springs:
        // stretched more than the forces ask, by O(h²). A trial from the scene's equilibrium
        // swings about that rest and reads the offset as a deviation (without a load the two
        // rests are one, and the limits agree).
        if matches!(self.integrator, Integrator::Xpbd { .. }) && !grows {
            let radius = self
                .growth_at_measured
                .map_or_else(String::new, |g| format!(" (spectral radius {g:.9})"));
            return Some(format!(
                "at {measured:.6} s the linearised step does not grow{radius}: XPBD rests where \
                 its projections leave the springs, not at the scene's equilibrium, and the trial \
                 reads that offset as a deviation; this is not XPBD's limit"
            ));
        }
        let Some(theory) = self.theory_dt() else {
            return (self.theory == Theory::Unconditional).then(|| {
                format!(
                    "theory finds no dt unstable, but the run from the equilibrium grows at \
                     {measured:.6} s: it leaves the linear range about the equilibrium"
                )
            });
        };
        if theory > 0.0 && (measured / theory - 1.0).abs() <= 0.01 {
            return None;
        }
        let steps = criterion.steps as f64;
        Some(match self.growth_at_measured {
            Some(growth) if growth <= 1.0 => format!(
                "at {measured:.6} s the linearised step does not grow (spectral radius \
                 {growth:.9}): the run leaves the linear range about the equilibrium"
            ),
            // Energy ∝ amplitude²; a mode the nudge barely excites must grow by far more than the
            // bound before the deviation's energy shows it.
            Some(growth) if growth.powf(2.0 * steps) < criterion.bound * criterion.bound => {
                format!(
                    "at {measured:.6} s the linearised step grows by {growth:.9} per step, ×{:.1e} in energy \
                 over the {} steps of a trial: too slow to show from the share of the nudge its mode gets",
                    growth.powf(2.0 * steps),
                    criterion.steps
                )
            }
            _ => "the run leaves the linear range about the equilibrium: the limit is nonlinear"
                .into(),
        })
    }
}

/// The limits of `integrators` on `lesson`: linear theory first, then the measured search from it.
/// The methods' searches share every core; each is a bisection whose next trial may start early on
/// an idle core (see [`bisect`]).
pub fn limits(lesson: &Lesson, integrators: &[Integrator], criterion: Criterion) -> Vec<Limit> {
    with_dimension!(lesson.dimensions, D => {
        let scene = lesson.scene::<D>();
        let analysis = Analysis::of(&scene);
        integrators
            .par_iter()
            .map(|&integrator| analysis.limit(integrator, lesson.dt, criterion))
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::VelocityPrediction;
    use crate::lesson::builtin;

    #[test]
    fn trials_that_stop_at_a_repeated_state_find_the_limits_full_trials_found() {
        let lesson = builtin("damped-oscillator").unwrap();
        // Verlet with the two-point prediction, the default when the limits were pinned.
        let two_point = Integrator::VERLET.predicting(VelocityPrediction::TwoPoint);
        let found = limits(
            &lesson,
            &[Integrator::Euler, Integrator::EulerCromer, two_point],
            Criterion::for_lesson(&lesson),
        );
        // Pinned from `ruch stability damped-oscillator --format json` before trials stopped
        // early (and before the methods ran in parallel); two-point Verlet's again, with the
        // repeat check switched off, when the search first asked just below theory's limit
        // (0.9512483122952277 before, from twenty questions); Euler's again when its theory came
        // from the equation of motion, 0.05 where the step's Jacobian gave 0.05000000000000003
        // (0.05004572868347171 before).
        let measured: Vec<_> = found.iter().map(|l| l.max_stable_dt).collect();
        assert_eq!(
            measured,
            [
                Some(0.05004572868347168),
                Some(0.9512492194771768),
                Some(0.9512487438525671)
            ]
        );
    }
}

//! Where each method breaks: the largest dt at which a run stays bounded, found by bisection,
//! beside the theoretical limit where the lesson has one.
//!
//! Near a limit the growth can be as slow as 1.0001 per step, so "bounded" is judged from the
//! growth of the kinetic-energy envelope over many steps, not from overflow.

use crate::core::random::Lcg;
use crate::core::{Integrator, Vector};
use crate::lesson::{ExactFit, Lesson};
use crate::run::Run;
use crate::scene::Scene;
use crate::with_dimension;

/// How a run is judged bounded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criterion {
    pub steps: u64,
    /// The largest allowed ratio of the late kinetic-energy envelope to the early one.
    pub ratio: f64,
}

impl Criterion {
    /// Up to 10⁶ steps, fewer for big scenes: about 2·10⁷ force terms (bodies plus springs) a
    /// trial, and at least 5,000 steps.
    pub fn for_lesson(lesson: &Lesson) -> Self {
        let work = (lesson.bodies.len() + lesson.springs.len()).max(1) as u64;
        Self {
            steps: (20_000_000 / work).clamp(5_000, 1_000_000),
            ratio: 10.0,
        }
    }

    /// The slowest growth per step the criterion still sees.
    pub fn detectable_growth(&self) -> f64 {
        // Kinetic energy ∝ amplitude²; the windows are 0.4·steps apart.
        self.ratio.powf(1.0 / (2.0 * 0.4 * self.steps as f64))
    }

    pub fn describe(&self) -> String {
        format!(
            "bounded = the largest kinetic energy over the last 10% of {} steps is at most {}× the largest \
             over steps 50–60%, after a 1e-4 perturbation that excites every mode; exponential growth of the \
             amplitude by {:.6} per step or more is caught, while growth as slow as t² (a falling body) is not \
             taken for instability",
            self.steps,
            self.ratio,
            self.detectable_growth()
        )
    }
}

/// One integrator's limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    pub integrator: Integrator,
    /// `None` if bounded at every dt tried (up to 2⁴⁰ times the lesson's).
    pub max_stable_dt: Option<f64>,
    pub theory_dt: Option<f64>,
}

/// The most force terms (bodies plus springs) a lesson may have for a stability search: beyond,
/// some forty trials of thousands of steps each would take hours.
pub const MAX_FORCE_TERMS: usize = 100_000;

/// The limits of `integrators` on `lesson`.
pub fn limits(lesson: &Lesson, integrators: &[Integrator], criterion: Criterion) -> Vec<Limit> {
    with_dimension!(lesson.dimensions, D => {
        let scene = perturbed(lesson.scene::<D>());
        integrators
            .iter()
            .map(|&integrator| Limit {
                integrator,
                max_stable_dt: largest_bounded_dt(&scene, integrator, lesson.dt, criterion),
                theory_dt: theory(lesson, integrator),
            })
            .collect()
    })
}

/// The scene with every movable body nudged by 1e-4 of the scene's size in a fixed pseudo-random
/// direction, so that no mode, the unstable one least of all, starts at zero.
pub fn perturbed<const D: usize>(mut scene: Scene<D>) -> Scene<D> {
    let size = scene.size().max(1.0);
    let mut random = Lcg::new(0x9e37_79b9_7f4a_7c15);
    for (i, r) in scene.position.iter_mut().enumerate() {
        let nudge = Vector::<D>::from_fn(|_, _| random.centred());
        if !scene.bodies.is_fixed(i) {
            *r += nudge * (1e-4 * size);
        }
    }
    scene
}

/// Whether a run stays bounded by the criterion.
pub fn is_bounded<const D: usize>(
    scene: &Scene<D>,
    integrator: Integrator,
    dt: f64,
    criterion: Criterion,
) -> bool {
    let mut run = Run::new(scene.clone(), &[integrator], dt).without_bookkeeping();
    let n = criterion.steps;
    // Exponential growth multiplies the envelope by the same factor over any equal interval;
    // polynomial growth (free fall) by less and less: so compare the middle with the end.
    let (early, late) = (n / 2..n / 2 + n / 10, n - n / 10..n);
    let (mut early_max, mut late_max) = (0.0_f64, 0.0_f64);
    for step in 0..n {
        run.step();
        if !run.lanes[0].is_running() {
            return false;
        }
        if early.contains(&step) || late.contains(&step) {
            let kinetic = run.energy(&run.lanes[0]).kinetic;
            if !kinetic.is_finite() {
                return false; // the speeds are past 1e154: no envelope to compare
            }
            if early.contains(&step) {
                early_max = early_max.max(kinetic);
            } else {
                late_max = late_max.max(kinetic);
            }
        }
    }
    late_max <= criterion.ratio * early_max
}

/// Doubles or halves dt from `start` to bracket the limit, then bisects to 1e-6 relative.
fn largest_bounded_dt<const D: usize>(
    scene: &Scene<D>,
    integrator: Integrator,
    start: f64,
    criterion: Criterion,
) -> Option<f64> {
    let bounded = |dt: f64| is_bounded(scene, integrator, dt, criterion);
    let (mut lo, mut hi) = if bounded(start) {
        let mut lo = start;
        loop {
            if lo > start * 2f64.powi(40) {
                return None;
            }
            if !bounded(2.0 * lo) {
                break (lo, 2.0 * lo);
            }
            lo *= 2.0;
        }
    } else {
        let mut hi = start;
        loop {
            if hi < start * 2f64.powi(-40) || hi / 2.0 == 0.0 {
                return Some(0.0);
            }
            if bounded(hi / 2.0) {
                break (hi / 2.0, hi);
            }
            hi /= 2.0;
        }
    };
    while (hi - lo) > 1e-6 * hi {
        let mid = (lo + hi) / 2.0;
        if mid <= lo || mid >= hi {
            break; // no double between them
        }
        if bounded(mid) { lo = mid } else { hi = mid }
    }
    Some(lo)
}

/// The theoretical limit, where the lesson is one of the cases linear stability analysis solves:
/// a (damped) harmonic oscillator, or an undamped fixed–fixed chain of equal masses and springs.
pub fn theory(lesson: &Lesson, integrator: Integrator) -> Option<f64> {
    match lesson.exact {
        Some(ExactFit::Harmonic { body, spring }) => {
            let s = &lesson.springs[spring];
            let m = lesson.bodies[body].mass?;
            let omega = (s.stiffness / m).sqrt();
            let zeta = (s.damping + lesson.drag) / m / (2.0 * omega);
            Some(oscillator_limit(integrator, omega, zeta))
        }
        _ => match (integrator, chain_frequency(lesson)) {
            (Integrator::Euler, _) if is_undamped_network(lesson) => Some(0.0),
            (Integrator::Euler, _) => None,
            (_, omega) => omega.map(|omega| 2.0 / omega),
        },
    }
}

/// The largest stable ω·dt/ω for ÿ + 2ζω·ẏ + ω²·y = 0.
pub fn oscillator_limit(integrator: Integrator, omega: f64, zeta: f64) -> f64 {
    let limit = match integrator {
        // |1 + h·μ| ≤ 1 for the roots μ = ω(−ζ ± √(ζ² − 1)).
        Integrator::Euler if zeta < 1.0 => 2.0 * zeta,
        Integrator::Euler => 2.0 / (zeta + (zeta * zeta - 1.0).sqrt()),
        // Jury's conditions on λ² − (2 − 2ζωh − ω²h²)·λ + (1 − 2ζωh).
        Integrator::EulerCromer => 2.0 * ((1.0 + zeta * zeta).sqrt() - zeta),
        // With the velocity prediction the forces see (see Integrator::Verlet).
        Integrator::Verlet(_) => 2.0 * ((1.0 + 4.0 * zeta * zeta).sqrt() - 2.0 * zeta),
    };
    limit / omega
}

/// Springs and no dissipation at all: every oscillating mode grows under explicit Euler.
fn is_undamped_network(lesson: &Lesson) -> bool {
    !lesson.springs.is_empty()
        && lesson.drag == 0.0
        && lesson.springs.iter().all(|s| s.damping == 0.0)
}

/// ω_max = 2√(k/m)·sin(Nπ/(2(N+1))) if the lesson is an undamped line of N equal masses joined by
/// N + 1 equal linear springs between two fixed ends, with no drag.
fn chain_frequency(lesson: &Lesson) -> Option<f64> {
    let movable: Vec<usize> = (0..lesson.bodies.len())
        .filter(|&b| lesson.bodies[b].mass.is_some())
        .collect();
    let n = movable.len();
    let first = lesson.springs.first()?;
    let (k, m) = (first.stiffness, lesson.bodies[movable[0]].mass?);
    let equal = lesson.springs.len() == n + 1
        && lesson.drag == 0.0
        && lesson
            .springs
            .iter()
            .all(|s| s.stiffness == k && s.damping == 0.0 && s.rest_length == 0.0)
        && movable.iter().all(|&b| lesson.bodies[b].mass == Some(m));
    if !equal || k <= 0.0 {
        return None;
    }
    // A path: every movable body on exactly two springs, every fixed body on at most one.
    let mut degree = vec![0usize; lesson.bodies.len()];
    for s in &lesson.springs {
        degree[s.a] += 1;
        degree[s.b] += 1;
    }
    let path = (0..lesson.bodies.len()).all(|b| {
        if lesson.bodies[b].mass.is_some() {
            degree[b] == 2
        } else {
            degree[b] <= 1
        }
    }) && lesson
        .springs
        .iter()
        .all(|s| lesson.bodies[s.a].mass.is_some() || lesson.bodies[s.b].mass.is_some());
    // …and one path, not a path plus rings: walking from a fixed end visits every movable body.
    let fixed = |b: usize| lesson.bodies[b].mass.is_none();
    let mut visited = 0;
    if let Some(first) = lesson.springs.iter().find(|s| fixed(s.a) || fixed(s.b)) {
        let (mut previous, mut at) = if fixed(first.a) {
            (first.a, first.b)
        } else {
            (first.b, first.a)
        };
        while !fixed(at) && visited <= n {
            visited += 1;
            let next = lesson.springs.iter().find_map(|s| match (s.a, s.b) {
                (a, b) if a == at && b != previous => Some(b),
                (a, b) if b == at && a != previous => Some(a),
                _ => None,
            });
            match next {
                Some(next) => (previous, at) = (at, next),
                None => break,
            }
        }
    }
    (path && visited == n).then(|| {
        2.0 * (k / m).sqrt() * (n as f64 * std::f64::consts::PI / (2.0 * (n + 1) as f64)).sin()
    })
}

//! How far a lesson's motion reaches: the box every pane maps the same way, so that panes stay
//! comparable and a method that leaves the box is seen to leave.

use crate::core::Integrator;
use crate::lesson::{Lesson, SceneOverride};
use crate::simulation::simulate;

/// Work allowed for the reference run.
const BODY_STEPS: u64 = 2_000_000;

/// The extent of a lesson's motion, from a Verlet run at the lesson's dt over its duration (and
/// the exact solution).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Extent {
    pub min: [f64; 3],
    pub max: [f64; 3],
    /// Range of v_x, for the phase view.
    pub velocity: (f64, f64),
    /// Length of the time window of the x-t view.
    pub window: f64,
}

impl Extent {
    /// Measures the lesson's extent: at most [`BODY_STEPS`] body-steps, and the reference run
    /// stops early if a body runs off a hundred times the scene's size.
    pub fn of(lesson: &Lesson) -> Self {
        let mut sim = simulate(
            lesson,
            SceneOverride::default(),
            &[Integrator::VERLET],
            lesson.dt,
        );
        let mut extent = Self {
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
            velocity: (f64::INFINITY, f64::NEG_INFINITY),
            // A few periods of the fastest mode, so the x-t view shows waves rather than a smear.
            window: sim.highest_frequency().map_or(lesson.duration, |w| {
                lesson.duration.min(8.0 * std::f64::consts::PI / w)
            }),
        };
        let bodies = sim.body_count();
        for body in 0..bodies {
            let (r, v) = sim.body(0, body);
            extent.include(r, v);
        }
        let limit = 100.0 * (extent.radius() + 1.0);
        let steps = lesson.steps().min(BODY_STEPS / bodies as u64);
        let stride = (bodies / 64).max(1);
        for n in 1..=steps {
            sim.step();
            if sim.diverged_at(0).is_some() {
                break;
            }
            let t = n as f64 * lesson.dt;
            let mut wild = false;
            for body in (0..bodies).step_by(stride) {
                let (r, v) = sim.body(0, body);
                wild |= r.iter().any(|x| x.abs() > limit);
                if !wild {
                    extent.include(r, v);
                }
                if let Some((r, v)) = sim.exact(body, t) {
                    extent.include(r, v);
                }
            }
            if wild {
                break;
            }
        }
        extent
    }

    /// The box around states (position, velocity), with the time window of `window`; `None`
    /// when no state is finite.
    pub fn around(states: impl Iterator<Item = ([f64; 3], [f64; 3])>, window: f64) -> Option<Self> {
        let mut extent = Self {
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
            velocity: (f64::INFINITY, f64::NEG_INFINITY),
            window,
        };
        for (r, v) in states.filter(|(r, v)| r.iter().chain(v).all(|c| c.is_finite())) {
            extent.include(r, v);
        }
        extent.min[0].is_finite().then_some(extent)
    }

    fn include(&mut self, r: [f64; 3], v: [f64; 3]) {
        for ((lo, hi), x) in self.min.iter_mut().zip(&mut self.max).zip(r) {
            *lo = lo.min(x);
            *hi = hi.max(x);
        }
        self.velocity = (self.velocity.0.min(v[0]), self.velocity.1.max(v[0]));
    }

    pub fn center(&self) -> [f64; 3] {
        std::array::from_fn(|k| (self.min[k] + self.max[k]) / 2.0)
    }

    /// Half the diagonal of the box.
    pub fn radius(&self) -> f64 {
        (0..3)
            .map(|k| (self.max[k] - self.min[k]).powi(2))
            .sum::<f64>()
            .sqrt()
            / 2.0
    }
}

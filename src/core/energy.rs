//! The energy of a state, computed from a position and a velocity of the same instant.

use super::{Bodies, Forces, State};

/// The energy of the whole system at one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergySample {
    pub t: f64,
    /// Σ ½·m·v² over movable bodies.
    pub kinetic: f64,
    /// Gravity plus spring energy.
    pub potential: f64,
    /// Work done so far by drag and spring dampers.
    pub dissipated: f64,
    /// Work done on the system so far from outside (the mouse's tether).
    pub external: f64,
    /// Work done on the system so far by the forces of time (drives, shaken anchors).
    pub driven: f64,
    /// Kinetic energy taken out so far by impacts (see [`contact`](super::contact)).
    pub impacts: f64,
}

impl EnergySample {
    pub fn of<const D: usize>(
        bodies: &Bodies<D>,
        forces: &Forces<D>,
        state: &State<D>,
        t: f64,
    ) -> Self {
        let kinetic = state
            .velocity
            .iter()
            .zip(bodies.mass())
            .enumerate()
            .filter(|&(i, _)| !bodies.is_fixed(i))
            .map(|(_, (v, m))| 0.5 * m * v.norm_squared())
            .sum();
        Self {
            t,
            kinetic,
            potential: forces.potential(bodies, &state.position),
            dissipated: state.dissipated,
            external: state.external_work,
            driven: state.driven,
            impacts: state.impacts,
        }
    }

    /// Kinetic plus potential energy.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential
    }

    /// Total plus the dissipated work and the impacts' losses, less the work done from outside
    /// and by the forces of time: the quantity the physics conserves, damped, driven, bouncing or
    /// dragged by the mouse or not.
    pub fn conserved(&self) -> f64 {
        self.total() + self.dissipated + self.impacts - self.external - self.driven
    }
}

/// A bounded history of energy samples, kept as (t, value) series ready to plot, plus the worst
/// energy error of every step pushed (not only the kept ones).
///
/// When the history is full every other point is dropped and the stride doubles, so memory stays
/// fixed and the kept points stay evenly spaced however long the run.
#[derive(Clone, Debug)]
pub struct EnergyTrace {
    pub kinetic: Vec<(f64, f64)>,
    pub potential: Vec<(f64, f64)>,
    pub total: Vec<(f64, f64)>,
    /// Total + dissipated work.
    pub conserved: Vec<(f64, f64)>,
    capacity: usize,
    stride: u64,
    pushed: u64,
    initial: EnergySample,
    /// What errors are divided by: |E₀|, or the scene's energy scale when E₀ is about zero.
    reference: f64,
    latest: EnergySample,
    worst_error: f64,
}

impl EnergyTrace {
    /// An empty trace holding at most `capacity` points per series (at least 2). `scale` is an
    /// energy typical of the scene (see `Scene::energy_scale`):
    /// errors are relative to E₀ unless E₀ is below a millionth of it, then relative to `scale`.
    pub fn new(initial: EnergySample, scale: f64, capacity: usize) -> Self {
        let e0 = initial.conserved().abs();
        let reference = if e0 >= 1e-6 * scale && e0 > 0.0 {
            e0
        } else if scale > 0.0 {
            scale
        } else {
            1.0
        };
        let capacity = capacity.max(2);
        let series = || Vec::with_capacity(capacity);
        let mut trace = Self {
            kinetic: series(),
            potential: series(),
            total: series(),
            conserved: series(),
            capacity,
            stride: 1,
            pushed: 0,
            initial,
            reference,
            latest: initial,
            worst_error: 0.0,
        };
        trace.push(initial);
        trace
    }

    pub fn push(&mut self, sample: EnergySample) {
        self.latest = sample;
        // NaN (an infinite kinetic against an infinite potential energy) is the worst error.
        let error = self.error(&sample);
        self.worst_error = if error.is_nan() {
            f64::INFINITY
        } else {
            self.worst_error.max(error)
        };
        if self.pushed.is_multiple_of(self.stride) {
            if self.total.len() == self.capacity {
                for series in [
                    &mut self.kinetic,
                    &mut self.potential,
                    &mut self.total,
                    &mut self.conserved,
                ] {
                    let mut i = 0;
                    series.retain(|_| {
                        i += 1;
                        i % 2 == 1
                    });
                }
                self.stride *= 2;
            }
            if self.pushed.is_multiple_of(self.stride) {
                let t = sample.t;
                self.kinetic.push((t, sample.kinetic));
                self.potential.push((t, sample.potential));
                self.total.push((t, sample.total()));
                self.conserved.push((t, sample.conserved()));
            }
        }
        self.pushed += 1;
    }

    pub fn initial(&self) -> &EnergySample {
        &self.initial
    }

    pub fn latest(&self) -> &EnergySample {
        &self.latest
    }

    /// |E − E₀| of total + dissipated, relative to |E₀| (or to the scene's scale, see `new`).
    pub fn error(&self, sample: &EnergySample) -> f64 {
        self.error_of(sample.conserved())
    }

    /// The error of a value of total + dissipated, as [`EnergyTrace::error`] measures it.
    pub fn error_of(&self, conserved: f64) -> f64 {
        self.drift_of(conserved).abs()
    }

    /// (E − E₀) of total + dissipated with its sign, relative as [`EnergyTrace::error`]: positive
    /// when the method gained energy, negative when it lost some.
    pub fn drift(&self, sample: &EnergySample) -> f64 {
        self.drift_of(sample.conserved())
    }

    fn drift_of(&self, conserved: f64) -> f64 {
        (conserved - self.initial.conserved()) / self.reference
    }

    /// Whether [`EnergyTrace::error`] is relative to E₀ (rather than to the scene's scale).
    pub fn is_relative(&self) -> bool {
        self.reference == self.initial.conserved().abs()
    }

    /// The largest error of any step pushed so far.
    pub fn worst_error(&self) -> f64 {
        self.worst_error
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64) -> EnergySample {
        EnergySample {
            t,
            kinetic: t,
            potential: 1.0,
            dissipated: 0.0,
            external: 0.0,
            driven: 0.0,
            impacts: 0.0,
        }
    }

    #[test]
    fn a_full_trace_halves_and_stays_evenly_spaced() {
        let mut trace = EnergyTrace::new(sample(0.0), 1.0, 8);
        for n in 1..=100 {
            trace.push(sample(n as f64));
        }
        assert!(trace.total.len() <= 8);
        let times: Vec<f64> = trace.total.iter().map(|p| p.0).collect();
        let steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(steps.iter().all(|s| *s == steps[0]), "{times:?}");
        assert_eq!(trace.worst_error(), 100.0);
        assert_eq!(trace.latest().t, 100.0);
    }
}

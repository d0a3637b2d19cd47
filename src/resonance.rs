//! The resonance of a driven damped oscillator: its steady amplitude against the drive's angular
//! frequency Ω, measured by runs of each method, beside the exact |H(Ω)|·F₀/m; and each method's
//! peak, searched for over Ω, against the peak its own step predicts.
//!
//! The prediction: a method's step on the undriven oscillator is linear, and its eigenvalue of the
//! motion, λ = e^{(−γ̃/2 + iω̃)·dt}, is that of an exact oscillator of damping rate γ̃ and damped
//! frequency ω̃ (Verlet's ω̃ = (2/dt)·asin(ω·dt/2) without damping). That oscillator's steady
//! amplitude peaks at √(ω̃² − γ̃²/4), as the exact one's does at √(ω² − γ²/2) (its ω̃² = ω² − γ²/4).
//! The prediction leaves out how a method samples the drive within a step; the measured peak
//! includes it, and the tests measure how far apart the two are.

use std::ops::ControlFlow;

use crate::core::motion::Swing;
use crate::core::{Integrator, Vector, steady_gain};
use crate::lesson::{ExactFit, Lesson};
use crate::run::Run;
use crate::scene::Scene;
use crate::stability::Analysis;
use crate::with_dimension;

/// Drive frequencies of the sweep's grid, evenly spaced.
pub const GRID_POINTS: u64 = 49;

/// Runs of the golden-section search for a method's peak, after the grid.
pub const SEARCH_RUNS: u64 = 24;

/// The runs one method's peak takes: the grid, then the search.
pub const PEAK_RUNS: u64 = GRID_POINTS + SEARCH_RUNS;

/// The most work a sweep may take, in force-term evaluations (runs × steps × the method's force
/// evaluations a step × bodies and springs), as `ruch check` allows a lesson's claims
/// ([`MAX_CHECK_WORK`](crate::expect::MAX_CHECK_WORK) is the same number).
pub const MAX_WORK: u128 = 1_000_000_000;

/// The steady amplitude a run of `steps` steps of `integrator` at `dt` measures on `scene`: half of
/// max − min, over the steps from `steps`/2 on, of the first driven body's position along its drive
/// (without a drive: the first movable body's first coordinate). The `amplitude` claim and the
/// sweep both measure this.
pub fn steady_amplitude<const D: usize>(
    scene: Scene<D>,
    integrator: Integrator,
    dt: f64,
    steps: u64,
) -> Result<f64, String> {
    let axis = Vector::<D>::from_fn(|i, _| if i == 0 { 1.0 } else { 0.0 });
    let (body, direction) = match scene.forces.first_drive() {
        Some(d) => (d.body, d.amplitude.try_normalize(0.0).unwrap_or(axis)),
        None => (
            (0..scene.len())
                .find(|&b| !scene.bodies.is_fixed(b))
                .unwrap_or(0),
            axis,
        ),
    };
    let from = steps / 2;
    let mut swing = Swing::default();
    // The ledger plays no part in the motion.
    let mut run = Run::new(scene, &[integrator], dt).without_bookkeeping();
    run.advance_inspecting(steps, |run| {
        let lane = &run.lanes[0];
        if !lane.is_running() {
            return ControlFlow::Break(());
        }
        if lane.state.step() >= from {
            swing.push(lane.state.position()[body].dot(&direction));
        }
        ControlFlow::Continue(())
    });
    if let Some(step) = run.lanes[0].diverged_at {
        return Err(format!("overflowed at t = {} s", run.time(step)));
    }
    swing
        .amplitude()
        .ok_or_else(|| "the run took no step".into())
}

/// A lesson with exactly one drive on a harmonic scene (`exact = "harmonic"`), ready to be swept:
/// ÿ + γ·ẏ + ω²·y = (F₀/m)·cos(Ω·t + φ) with Ω free.
#[derive(Clone, Debug)]
pub struct Resonator {
    lesson: Lesson,
    pub dt: f64,
    /// The steps of every run; the amplitude is measured over the second half.
    pub steps: u64,
    /// ω = √(k/m), rad/s.
    pub natural_frequency: f64,
    /// γ = (c + drag)/m, 1/s.
    pub damping_rate: f64,
    /// |F₀|/m, m/s².
    pub force_per_mass: f64,
}

/// A method's peak, as the search found it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    /// Ω of the largest steady amplitude, rad/s.
    pub frequency: f64,
    /// That amplitude, m.
    pub amplitude: f64,
}

/// The peak a method's step predicts (see the module's text).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction {
    /// ω̃ = arg λ/dt, rad/s.
    pub frequency: f64,
    /// γ̃ = −2·ln|λ|/dt, 1/s (negative: the step grows, and there is no steady state).
    pub damping_rate: f64,
    /// √(ω̃² − γ̃²/4), where the step decays and ω̃ > γ̃/2.
    pub peak: Option<f64>,
}

impl Resonator {
    /// Refuses a lesson without exactly one `[[drive]]` on a harmonic scene, and a sweep of more
    /// than [`MAX_WORK`] for `methods`. `duration` (default: the lesson's) sets the steps of every
    /// run at the lesson's dt.
    pub fn of(
        lesson: &Lesson,
        duration: Option<f64>,
        methods: &[Integrator],
    ) -> Result<Self, String> {
        let steps = crate::scene::steps_for(duration.unwrap_or(lesson.duration), lesson.dt)
            .map_err(|e| format!("{}: {e}", lesson.id))?;
        Self::with_steps(lesson, lesson.dt, steps, methods)
    }

    /// As [`Resonator::of`], with the dt and steps of a claim.
    pub fn with_steps(
        lesson: &Lesson,
        dt: f64,
        steps: u64,
        methods: &[Integrator],
    ) -> Result<Self, String> {
        let refuse = |why: &str| {
            Err(format!(
                "{}: a resonance sweep needs exactly one [[drive]] on a harmonic scene (exact = \
                 \"harmonic\"): {why}",
                lesson.id
            ))
        };
        if steps < 2 {
            return Err(format!(
                "{}: a resonance sweep needs runs of at least 2 steps ({steps} at dt = {} s)",
                lesson.id,
                crate::units::precise(dt)
            ));
        }
        let Some(ExactFit::Harmonic { body, spring }) = lesson.exact else {
            return refuse("the lesson has no harmonic exact solution");
        };
        let [drive] = &lesson.drives[..] else {
            return refuse(&format!("it has {} drives", lesson.drives.len()));
        };
        let mass = lesson.bodies[body].mass.unwrap_or(1.0);
        let s = &lesson.springs[spring];
        let force = drive.amplitude.iter().map(|f| f * f).sum::<f64>().sqrt();
        if force == 0.0 {
            return refuse("its drive has no amplitude");
        }
        let resonator = Self {
            lesson: lesson.clone(),
            dt,
            steps,
            natural_frequency: (s.stiffness / mass).sqrt(),
            damping_rate: (s.damping + lesson.drag) / mass,
            force_per_mass: force / mass,
        };
        let work = resonator.work(methods);
        if work > MAX_WORK {
            return Err(format!(
                "{}: the sweep asks for {work} force-term evaluations ({PEAK_RUNS} runs of {} \
                 steps for each method); it takes at most {MAX_WORK}",
                lesson.id, steps
            ));
        }
        Ok(resonator)
    }

    /// The force-term evaluations of the peaks of `methods`: [`PEAK_RUNS`] runs each.
    pub fn work(&self, methods: &[Integrator]) -> u128 {
        let terms = (self.lesson.bodies.len() + self.lesson.springs.len()) as u128;
        let evaluations = u128::from(Integrator::force_evaluations_of(methods.iter().copied()));
        u128::from(PEAK_RUNS) * u128::from(self.steps) * evaluations * terms
    }

    /// The lesson's own drive frequency Ω, rad/s.
    pub fn drive_frequency(&self) -> f64 {
        self.lesson.drives[0].angular_frequency
    }

    /// The exact steady amplitude at Ω: |H(Ω)|·F₀/m.
    pub fn exact_amplitude(&self, drive_frequency: f64) -> f64 {
        self.force_per_mass
            * steady_gain(self.natural_frequency, self.damping_rate, drive_frequency)
    }

    /// The exact curve's peak √(ω² − γ²/2), where γ² < 2ω² (else it falls from Ω = 0).
    pub fn exact_peak(&self) -> Option<f64> {
        let (omega, gamma) = (self.natural_frequency, self.damping_rate);
        let square = omega * omega - gamma * gamma / 2.0;
        (square > 0.0).then(|| square.sqrt())
    }

    /// The drive frequencies of the grid: [`GRID_POINTS`] about the exact peak (ω if there is
    /// none), ± (5γ + ω·(ω·dt)²/12): five widths of the exact peak, and twice Verlet's shift of it
    /// (ω·(ω·dt)²/24) to spare; never below a twentieth of the centre.
    pub fn grid(&self) -> Vec<f64> {
        let omega = self.natural_frequency;
        let centre = self.exact_peak().unwrap_or(omega);
        let half = 5.0 * self.damping_rate + omega * (omega * self.dt).powi(2) / 12.0;
        let (low, high) = ((centre - half).max(centre / 20.0), centre + half);
        let last = (GRID_POINTS - 1) as f64;
        (0..GRID_POINTS)
            .map(|k| low + (high - low) * k as f64 / last)
            .collect()
    }

    /// The steady amplitude `integrator` measures with the drive at `drive_frequency`.
    pub fn amplitude(&self, integrator: Integrator, drive_frequency: f64) -> Result<f64, String> {
        let mut lesson = self.lesson.clone();
        lesson.drives[0].angular_frequency = drive_frequency;
        with_dimension!(lesson.dimensions, D => {
            steady_amplitude(lesson.scene::<D>(), integrator, self.dt, self.steps)
        })
    }

    /// The amplitudes of `integrator` over [`Resonator::grid`], each `Err` where the run
    /// overflowed.
    pub fn curve(&self, integrator: Integrator) -> Vec<(f64, Result<f64, String>)> {
        self.grid()
            .into_iter()
            .map(|w| (w, self.amplitude(integrator, w)))
            .collect()
    }

    /// `integrator`'s peak: the grid's largest amplitude, then a golden-section search of
    /// [`SEARCH_RUNS`] runs between its two neighbours. An overflowed run, or a largest amplitude
    /// at an end of the grid, has no peak.
    pub fn peak(&self, integrator: Integrator) -> Result<Peak, String> {
        self.peak_of(integrator, &self.curve(integrator))
    }

    /// As [`Resonator::peak`], from the grid's amplitudes already measured.
    pub fn peak_of(
        &self,
        integrator: Integrator,
        curve: &[(f64, Result<f64, String>)],
    ) -> Result<Peak, String> {
        let mut measured = Vec::with_capacity(curve.len());
        for (w, amplitude) in curve {
            measured.push((*w, amplitude.clone()?));
        }
        let best = (0..measured.len())
            .max_by(|&a, &b| measured[a].1.total_cmp(&measured[b].1))
            .ok_or("no drive frequency to sweep")?;
        if best == 0 || best == measured.len() - 1 {
            return Err(format!(
                "no peak within the sweep: its largest amplitude is at its end, Ω = {} rad/s",
                crate::units::precise(measured[best].0)
            ));
        }
        let at = |w: f64| self.amplitude(integrator, w).map(|a| (w, a));
        // The golden section keeps a bracket (a, b) with two interior points whose amplitudes
        // are known, and drops the side of the smaller one.
        let ratio = (5f64.sqrt() - 1.0) / 2.0;
        let (mut a, mut b) = (measured[best - 1].0, measured[best + 1].0);
        let mut left = at(b - ratio * (b - a))?;
        let mut right = at(a + ratio * (b - a))?;
        let mut peak = measured[best];
        for _ in 2..SEARCH_RUNS {
            for p in [left, right] {
                if p.1 > peak.1 {
                    peak = p;
                }
            }
            if left.1 >= right.1 {
                b = right.0;
                right = left;
                left = at(b - ratio * (b - a))?;
            } else {
                a = left.0;
                left = right;
                right = at(a + ratio * (b - a))?;
            }
        }
        for p in [left, right] {
            if p.1 > peak.1 {
                peak = p;
            }
        }
        Ok(Peak {
            frequency: peak.0,
            amplitude: peak.1,
        })
    }

    /// The peak `integrator`'s step predicts at the sweep's dt; `None` without an eigenvalue of
    /// the motion, or with a positive real one (an overdamped step does not oscillate: its two
    /// decay rates are no ω̃ and γ̃).
    pub fn prediction(&self, integrator: Integrator) -> Option<Prediction> {
        let lambda = with_dimension!(self.lesson.dimensions, D => {
            let scene = self.lesson.scene::<D>();
            Analysis::of(&scene).motion_eigenvalue(integrator, self.dt)
        })
        .filter(|l| l.arg() != 0.0)?;
        let frequency = lambda.arg().abs() / self.dt;
        let damping_rate = -2.0 * lambda.norm().ln() / self.dt;
        let square = frequency * frequency - damping_rate * damping_rate / 4.0;
        Some(Prediction {
            frequency,
            damping_rate,
            peak: (damping_rate > 0.0 && square > 0.0).then(|| square.sqrt()),
        })
    }
}

//! The resonance section (`ruch report --resonance`): for each method the steady amplitude over a
//! grid of drive frequencies, the exact curve beside it, and the method's peak against the peak its
//! step predicts (see [`resonance`](crate::resonance)).

use serde::Serialize;

use crate::core::Integrator;
use crate::lesson::Lesson;
use crate::resonance::{PEAK_RUNS, Resonator};

/// One method's steady amplitude at one drive frequency.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResonancePoint {
    pub lesson: String,
    pub integrator: Integrator,
    /// Ω, rad/s.
    pub drive_frequency: f64,
    /// Half of max − min of the driven body's position along the drive over the run's second
    /// half, m; `None` where the run overflowed.
    pub amplitude: Option<f64>,
    /// |H(Ω)|·F₀/m, m.
    pub exact_amplitude: f64,
    pub overflowed: bool,
}

/// One method's peak, measured and predicted.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResonancePeak {
    pub lesson: String,
    pub integrator: Integrator,
    /// Ω of the largest measured steady amplitude, rad/s; `None` without one (see `why`).
    pub peak_frequency: Option<f64>,
    /// That amplitude, m.
    pub peak_amplitude: Option<f64>,
    /// Why there is no measured peak: the runs overflowed, or the largest amplitude is at an end
    /// of the grid.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub why: Option<String>,
    /// ω̃ = arg λ/dt of the step's eigenvalue of the motion, rad/s.
    pub numerical_frequency: Option<f64>,
    /// γ̃ = −2·ln|λ|/dt, 1/s (negative: the step grows).
    pub numerical_damping_rate: Option<f64>,
    /// √(ω̃² − γ̃²/4): the peak the step predicts, rad/s; `None` where the step grows.
    pub predicted_frequency: Option<f64>,
}

/// The sweep of one lesson.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResonanceReport {
    pub lesson: String,
    pub dt: f64,
    /// The steps of every run; the amplitude is measured over the second half.
    pub steps: u64,
    /// How many runs the sweep took.
    pub runs: u64,
    /// ω = √(k/m), rad/s.
    pub natural_frequency: f64,
    /// γ = (c + drag)/m, 1/s.
    pub damping_rate: f64,
    /// |F₀|/m, m/s².
    pub force_per_mass: f64,
    /// √(ω² − γ²/2), rad/s; `None` where γ² ≥ 2ω².
    pub exact_peak: Option<f64>,
    pub points: Vec<ResonancePoint>,
    pub peaks: Vec<ResonancePeak>,
}

impl ResonanceReport {
    /// The exact steady amplitude at Ω, from the report's own numbers (for drawing the curve
    /// between the grid's points).
    pub fn exact_amplitude(&self, drive_frequency: f64) -> f64 {
        self.force_per_mass
            * crate::core::steady_gain(self.natural_frequency, self.damping_rate, drive_frequency)
    }
}

/// The sweep of `lesson` for `methods` (one thread each), every run `duration` seconds (default:
/// the lesson's) at the lesson's dt.
pub fn resonance(
    lesson: &Lesson,
    methods: &[Integrator],
    duration: Option<f64>,
) -> Result<ResonanceReport, String> {
    let resonator = Resonator::of(lesson, duration, methods)?;
    let measured: Vec<(Vec<ResonancePoint>, ResonancePeak)> = std::thread::scope(|threads| {
        let handles: Vec<_> = methods
            .iter()
            .map(|&integrator| {
                let resonator = &resonator;
                threads.spawn(move || sweep(&lesson.id, resonator, integrator))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a resonance sweep does not panic"))
            .collect()
    });
    let (points, peaks): (Vec<Vec<ResonancePoint>>, Vec<ResonancePeak>) =
        measured.into_iter().unzip();
    Ok(ResonanceReport {
        lesson: lesson.id.clone(),
        dt: resonator.dt,
        steps: resonator.steps,
        runs: PEAK_RUNS * methods.len() as u64,
        natural_frequency: resonator.natural_frequency,
        damping_rate: resonator.damping_rate,
        force_per_mass: resonator.force_per_mass,
        exact_peak: resonator.exact_peak(),
        points: points.into_iter().flatten().collect(),
        peaks,
    })
}

fn sweep(
    lesson: &str,
    resonator: &Resonator,
    integrator: Integrator,
) -> (Vec<ResonancePoint>, ResonancePeak) {
    let curve = resonator.curve(integrator);
    let points = curve
        .iter()
        .map(|(w, amplitude)| ResonancePoint {
            lesson: lesson.to_owned(),
            integrator,
            drive_frequency: *w,
            amplitude: amplitude.as_ref().ok().copied(),
            exact_amplitude: resonator.exact_amplitude(*w),
            overflowed: amplitude.is_err(),
        })
        .collect();
    let peak = resonator.peak_of(integrator, &curve);
    let prediction = resonator.prediction(integrator);
    let peak = ResonancePeak {
        lesson: lesson.to_owned(),
        integrator,
        peak_frequency: peak.as_ref().ok().map(|p| p.frequency),
        peak_amplitude: peak.as_ref().ok().map(|p| p.amplitude),
        why: peak.err(),
        numerical_frequency: prediction.map(|p| p.frequency),
        numerical_damping_rate: prediction.map(|p| p.damping_rate),
        predicted_frequency: prediction.and_then(|p| p.peak),
    };
    (points, peak)
}

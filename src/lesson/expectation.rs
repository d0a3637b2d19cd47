//! `[[expect]]`'s types: a claim about a quantity measured on the lesson's scene, and its bound.

use std::fmt;

use serde::Deserialize;

use crate::core::Integrator;

/// One `[[expect]]`: a claim about a measured quantity of the lesson's scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Expectation {
    /// The methods it holds for (`all`: every method, each checked alone).
    pub integrators: Vec<Integrator>,
    /// The method whose trajectory `distance` is measured from.
    pub versus: Option<Integrator>,
    /// The lesson's dt unless given.
    pub dt: f64,
    /// The steps run (from `at` seconds, `steps`, or the lesson's duration).
    pub steps: u64,
    pub quantity: Quantity,
    /// Which bounce `bounce_height` measures (0: the drop).
    pub bounce: usize,
    pub bound: Bound,
    /// 1-based line and column of its `quantity`.
    pub location: (usize, usize),
}

/// What an expectation measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// E/E₀ of the total energy at the end.
    EnergyRatio,
    /// max over the run of |E − E₀|/|E₀| of total + dissipated (the report's energy error).
    EnergyError,
    /// Largest distance of a body from the exact solution at the end.
    PositionError,
    /// Largest distance of a body from the same body under `versus`, over the whole run.
    Distance,
    /// Largest distance of a body from the same body in a twin run of the same method whose
    /// movable bodies start 10⁻⁹ m further along the first axis, over
    /// the whole run: how a tiny difference of the start grows (exponentially where the motion
    /// is chaotic).
    NudgedDistance,
    /// Kinetic energy at the end, in joules.
    KineticEnergy,
    /// Whether the state overflowed (the run stopped).
    Overflowed,
    /// The largest stable dt of linear theory (0: never stable), as `ruch stability` prints it.
    TheoryDt,
    /// The largest stable dt the stability search measures, as `ruch stability` prints it.
    StableDt,
    /// max over the run of |L − L₀|/|L₀|, L = Σ m·(r − c) × v over the movable bodies about c,
    /// the first fixed body of the first `[[gravitation]]` (a sun), else the origin (2-D and 3-D
    /// lessons).
    AngularMomentumError,
    /// The mean angle, in radians, by which the pericentre of the first `[[gravitation]]`'s
    /// second body about its first turns from one pericentre to the next (positive in the
    /// orbit's sense).
    Precession,
    /// The mean time, in seconds, between successive pericentres of that orbit.
    Period,
    /// Half the range (max − min) over the second half of the run of the first driven body's
    /// position along its drive (without a drive: the first movable body's first coordinate), in
    /// metres: a driven oscillator's steady amplitude once the start has died away.
    Amplitude,
    /// The drive angular frequency Ω, in rad/s, at which [`Amplitude`](Self::Amplitude) peaks,
    /// found by the resonance sweep's search (`ruch report --resonance`): a grid of runs over Ω,
    /// then a golden-section search between the largest one's neighbours. Needs exactly one
    /// `[[drive]]` on a harmonic scene.
    ResonancePeak,
    /// The height, in metres, the first movable body reaches above the first `[[wall]]` (the
    /// gap from its surface to the wall) after its `bounce`-th impact, 0 the drop (see
    /// [`Bounces`](crate::core::motion::Bounces)). Needs gravity toward that wall.
    BounceHeight,
    /// The kinetic energy the impacts took out by the end, in joules (see
    /// [`contact`](crate::core::contact)).
    ImpactLosses,
}

impl Quantity {
    pub fn name(self) -> &'static str {
        match self {
            Self::EnergyRatio => "energy_ratio",
            Self::EnergyError => "energy_error",
            Self::PositionError => "position_error",
            Self::Distance => "distance",
            Self::NudgedDistance => "nudged_distance",
            Self::KineticEnergy => "kinetic_energy",
            Self::Overflowed => "overflowed",
            Self::TheoryDt => "theory_dt",
            Self::StableDt => "stable_dt",
            Self::AngularMomentumError => "angular_momentum_error",
            Self::Precession => "precession",
            Self::Period => "period",
            Self::Amplitude => "amplitude",
            Self::ResonancePeak => "resonance_peak",
            Self::BounceHeight => "bounce_height",
            Self::ImpactLosses => "impact_losses",
        }
    }
}

/// What the measured value must satisfy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// |measured / value − 1| ≤ tolerance (|measured| ≤ tolerance when value is 0).
    Near { value: f64, tolerance: f64 },
    /// Within (above, below); either end may be open.
    Between {
        above: Option<f64>,
        below: Option<f64>,
    },
    /// A yes / no.
    Is(bool),
}

impl Bound {
    pub fn holds(self, measured: f64) -> bool {
        match self {
            Self::Near {
                value: 0.0,
                tolerance,
            } => measured.abs() <= tolerance,
            Self::Near { value, tolerance } => (measured / value - 1.0).abs() <= tolerance,
            Self::Between { above, below } => {
                above.is_none_or(|a| measured > a) && below.is_none_or(|b| measured < b)
            }
            Self::Is(flag) => (measured != 0.0) == flag,
        }
    }
}

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Near { value, tolerance } => write!(f, "{value:e} within {tolerance:e} relative"),
            Self::Between {
                above: Some(a),
                below: Some(b),
            } => write!(f, "between {a:e} and {b:e}"),
            Self::Between {
                above: Some(a),
                below: None,
            } => write!(f, "above {a:e}"),
            Self::Between {
                above: None,
                below: Some(b),
            } => write!(f, "below {b:e}"),
            Self::Between {
                above: None,
                below: None,
            } => f.write_str("anything"),
            Self::Is(flag) => write!(f, "{flag}"),
        }
    }
}

//! Lesson files: the TOML schema, its validation (every error names file, line and column), the
//! built-in lessons, and the step from a lesson to a [`Scene`].

mod builtin;
mod schema;
mod source;
mod validate;
mod wording;

use std::fmt;
use std::path::Path;

use serde::Deserialize;

use crate::core::{
    Bodies, Exact, ForceTerm, Forces, Integrator, Oscillator, Spring, SpringLaw, Vector,
};
use crate::run::Run;
use crate::scene::Scene;
use crate::simulation::{Simulated, Simulation};

pub use builtin::{BUILTIN, builtin};
pub use source::escape_controls;

/// Lesson files larger than this are refused: parsing takes about 75 bytes of memory per byte of
/// a file of dense arrays (see the README's limits).
pub const MAX_FILE_BYTES: u64 = 4 * 1024 * 1024;
/// The smallest dt, duration or mass ruch computes with, in a file or on the command line: below
/// it an inverse overflows or a step count loses its meaning.
pub const SMALLEST_POSITIVE: f64 = 1e-300;
/// The most bodies a lesson may have, counting those its chains generate.
pub const MAX_BODIES: usize = 1_000_000;

/// A validated lesson, its vectors padded to three components whatever its dimension.
#[derive(Clone, Debug, PartialEq)]
pub struct Lesson {
    pub id: String,
    pub title: String,
    pub summary: String,
    pub text: String,
    /// The file it came from, or `builtin:ID`.
    pub origin: String,
    pub dimensions: usize,
    pub dt: f64,
    pub duration: f64,
    pub gravity: [f64; 3],
    pub drag: f64,
    pub view: View,
    pub exact: Option<ExactFit>,
    pub bodies: Vec<BodyDef>,
    pub springs: Vec<SpringDef>,
    /// The claims the lesson's text makes, checked by `ruch check` (see [`crate::expect`]).
    pub expectations: Vec<Expectation>,
}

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
    /// Kinetic energy at the end, in joules.
    KineticEnergy,
    /// Whether the state overflowed (the run stopped).
    Overflowed,
    /// The largest stable dt of linear theory (0: never stable), as `ruch stability` prints it.
    TheoryDt,
    /// The largest stable dt the stability search measures, as `ruch stability` prints it.
    StableDt,
}

impl Quantity {
    pub fn name(self) -> &'static str {
        match self {
            Self::EnergyRatio => "energy_ratio",
            Self::EnergyError => "energy_error",
            Self::PositionError => "position_error",
            Self::Distance => "distance",
            Self::KineticEnergy => "kinetic_energy",
            Self::Overflowed => "overflowed",
            Self::TheoryDt => "theory_dt",
            Self::StableDt => "stable_dt",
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

#[derive(Clone, Debug, PartialEq)]
pub struct BodyDef {
    pub name: String,
    /// `None` for a fixed body.
    pub mass: Option<f64>,
    pub position: [f64; 3],
    pub velocity: [f64; 3],
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringDef {
    pub a: usize,
    pub b: usize,
    pub stiffness: f64,
    pub rest_length: f64,
    pub damping: f64,
}

/// What the trajectory canvas plots.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum View {
    /// y against x.
    Xy,
    /// v against x.
    Phase,
    /// x against t.
    Xt,
}

/// The closed-form solution a lesson asks to be compared against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExactKind {
    FreeFall,
    Harmonic,
}

/// An exact solution that validation found to fit the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ExactFit {
    FreeFall,
    /// `body` hangs on spring `spring` from a fixed anchor.
    Harmonic {
        body: usize,
        spring: usize,
    },
}

/// What the app changes in a lesson's scene without changing the lesson: it is applied where the
/// lesson becomes a scene, so the lesson itself stays as written.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SceneOverride {
    /// A damper value for one spring: (spring index, damping in N·s/m).
    pub spring_damping: Option<(usize, f64)>,
}

/// Why a lesson has no critical damping to switch to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoCriticalDamping {
    /// Critical damping is defined here for a single oscillator only.
    NotAnOscillator,
    /// The drag alone already damps the oscillator critically or more.
    DragSuffices,
}

/// What is wrong with a lesson, and where.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LessonError {
    pub origin: String,
    /// 1-based line and column, where the error has a place in the file.
    pub location: Option<(usize, usize)>,
    pub message: String,
}

impl LessonError {
    /// An error whose text can be printed safely: every control character of the origin and the
    /// message (which may quote keys, variants or names from the file) is escaped.
    pub fn new(origin: &str, location: Option<(usize, usize)>, message: impl AsRef<str>) -> Self {
        Self {
            origin: escape_controls(origin),
            location,
            message: escape_controls(message.as_ref()),
        }
    }
}

impl fmt::Display for LessonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.location {
            Some((line, column)) => write!(f, "{}:{line}:{column}: {}", self.origin, self.message),
            None => write!(f, "{}: {}", self.origin, self.message),
        }
    }
}

impl std::error::Error for LessonError {}

impl Lesson {
    /// Parses and validates lesson text; `origin` names it in errors.
    pub fn parse(source: &str, origin: &str) -> Result<Self, LessonError> {
        validate::lesson(source, origin)
    }

    /// Reads and validates a lesson file: a regular file (a FIFO or a device could block or
    /// never end) of at most [`MAX_FILE_BYTES`], in UTF-8.
    pub fn from_file(path: &Path) -> Result<Self, LessonError> {
        let origin = path.display().to_string();
        let bytes = source::read_bounded(path, MAX_FILE_BYTES)
            .map_err(|message| LessonError::new(&origin, None, message))?;
        let text = source::utf8(&bytes, &origin)?;
        Self::parse(text, &origin)
    }

    /// A built-in lesson by id, or else a lesson file by path. The id wins when a file of the same
    /// name exists (see [`Lesson::shadowed`]); `./NAME` names the file.
    pub fn find(name: &str) -> Result<Self, LessonError> {
        if let Some(lesson) = builtin(name) {
            return Ok(lesson);
        }
        let path = Path::new(name);
        if path.exists() || name.ends_with(".toml") || name.contains(std::path::MAIN_SEPARATOR) {
            return Self::from_file(path);
        }
        let ids: Vec<&str> = BUILTIN.iter().map(|(id, _)| *id).collect();
        Err(LessonError::new(
            name,
            None,
            format!(
                "no built-in lesson has this id and no file has this name; built-in lessons: {}",
                ids.join(", ")
            ),
        ))
    }

    /// The note to give when `name` is both a built-in id and a file: [`Lesson::find`] takes the
    /// built-in one.
    pub fn shadowed(name: &str) -> Option<String> {
        (builtin(name).is_some() && Path::new(name).exists()).then(|| {
            format!(
                "note: {} is the built-in lesson; for the file of that name write ./{}",
                escape_controls(name),
                escape_controls(name)
            )
        })
    }

    pub fn steps(&self) -> u64 {
        // Validation keeps duration/dt within MAX_STEPS.
        crate::run::steps_for(self.duration, self.dt).unwrap_or(crate::run::MAX_STEPS)
    }

    /// ζ = (c + drag)/(2√(k·m)) of a single oscillator, with `changes` applied; `None` for other
    /// scenes.
    pub fn damping_ratio(&self, changes: SceneOverride) -> Option<f64> {
        let Some(ExactFit::Harmonic { body, spring }) = self.exact else {
            return None;
        };
        let s = &self.springs[spring];
        let damping = match changes.spring_damping {
            Some((changed, c)) if changed == spring => c,
            _ => s.damping,
        };
        let mass = self.bodies[body].mass?;
        Some((damping + self.drag) / (2.0 * (s.stiffness * mass).sqrt()))
    }

    /// The override that damps a single oscillator critically (ζ = 1): its spring's damper set to
    /// c = 2√(k·m) − drag.
    pub fn critical_damping(&self) -> Result<SceneOverride, NoCriticalDamping> {
        let Some(ExactFit::Harmonic { body, spring }) = self.exact else {
            return Err(NoCriticalDamping::NotAnOscillator);
        };
        let mass = self.bodies[body].mass.unwrap_or(1.0);
        let critical = 2.0 * (self.springs[spring].stiffness * mass).sqrt();
        if self.drag >= critical {
            return Err(NoCriticalDamping::DragSuffices);
        }
        Ok(SceneOverride {
            spring_damping: Some((spring, critical - self.drag)),
        })
    }

    /// Whether any force dissipates energy (drag or a spring damper).
    pub fn is_damped(&self) -> bool {
        self.drag > 0.0 || self.springs.iter().any(|s| s.damping > 0.0)
    }

    pub fn movable_bodies(&self) -> usize {
        self.bodies.iter().filter(|b| b.mass.is_some()).count()
    }

    /// The scene in `D` dimensions; `D` must be [`Lesson::dimensions`].
    pub fn scene<const D: usize>(&self) -> Scene<D> {
        self.scene_with(SceneOverride::default())
    }

    /// The scene in `D` dimensions with `changes` applied.
    pub fn scene_with<const D: usize>(&self, changes: SceneOverride) -> Scene<D> {
        assert_eq!(
            D, self.dimensions,
            "a lesson becomes a scene in its own dimension"
        );
        let mut spring_defs = self.springs.clone();
        if let Some((spring, damping)) = changes.spring_damping {
            spring_defs[spring].damping = damping;
        }
        let vector = |v: &[f64; 3]| Vector::<D>::from_fn(|i, _| v[i]);
        let bodies = Bodies::new(self.bodies.iter().map(|b| b.mass));
        let position: Vec<_> = self.bodies.iter().map(|b| vector(&b.position)).collect();
        let velocity: Vec<_> = self.bodies.iter().map(|b| vector(&b.velocity)).collect();
        let springs = spring_defs
            .iter()
            .map(|s| Spring {
                a: s.a,
                b: s.b,
                law: SpringLaw {
                    stiffness: s.stiffness,
                    rest_length: s.rest_length,
                    damping: s.damping,
                },
            })
            .collect();
        let gravity = vector(&self.gravity);
        let forces = Forces::new([
            ForceTerm::Gravity(gravity),
            ForceTerm::Drag(self.drag),
            ForceTerm::Springs(springs),
        ]);
        let exact = self.exact.map(|fit| match fit {
            ExactFit::FreeFall => Exact::FreeFall {
                gravity,
                position: position.clone(),
                velocity: velocity.clone(),
                fixed: (0..bodies.len()).map(|i| bodies.is_fixed(i)).collect(),
            },
            ExactFit::Harmonic { body, spring } => {
                let s = &spring_defs[spring];
                let anchor = if s.a == body { s.b } else { s.a };
                let mass = bodies.mass()[body];
                let equilibrium = position[anchor] + gravity * (mass / s.stiffness);
                Exact::Harmonic {
                    oscillator: Oscillator {
                        body,
                        equilibrium,
                        omega: (s.stiffness / mass).sqrt(),
                        gamma: (s.damping + self.drag) / mass,
                        displacement: position[body] - equilibrium,
                        velocity: velocity[body],
                    },
                    position: position.clone(),
                }
            }
        });
        Scene {
            names: self.bodies.iter().map(|b| b.name.clone()).collect(),
            bodies,
            position,
            velocity,
            forces,
            exact,
        }
    }
}

/// Runs `$body` with `const $d: usize` bound to the lesson's dimension: where the dimension stops
/// being data and becomes a type (each caller that needs a typed scene says so here).
#[macro_export]
macro_rules! with_dimension {
    ($dimensions:expr, $d:ident => $body:expr) => {
        match $dimensions {
            1 => {
                const $d: usize = 1;
                $body
            }
            2 => {
                const $d: usize = 2;
                $body
            }
            _ => {
                const $d: usize = 3;
                $body
            }
        }
    };
}

/// The lesson's scene, with `changes`, under `integrators` at `dt`, its dimension hidden behind
/// [`Simulation`].
pub fn simulate(
    lesson: &Lesson,
    changes: SceneOverride,
    integrators: &[Integrator],
    dt: f64,
) -> Box<dyn Simulation> {
    with_dimension!(lesson.dimensions, D => Box::new(Simulated::new(Run::new(
        lesson.scene_with::<D>(changes),
        integrators,
        dt
    ))))
}

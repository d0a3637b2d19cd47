//! Lesson files: the TOML schema, its validation (every error names file, line and column), the
//! built-in lessons, and the step from a lesson to a [`Scene`].

mod budget;
mod builtin;
mod expectation;
mod printable;
mod scene;
mod schema;
mod source;
mod validate;
mod wording;

use std::fmt;
use std::path::Path;

use serde::Deserialize;

use crate::core::{ContactModel, Integrator};

pub use builtin::{BUILTIN, builtin};
pub use expectation::{Bound, Expectation, Quantity};
pub use printable::{escape_controls, escape_path};
pub use scene::{NoCriticalDamping, SceneOverride};
pub use source::irregular;

/// Lesson files larger than this are refused: parsing takes up to about 83 bytes of memory per byte of
/// a file of dense arrays (see docs/lessons.md, "Limits").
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
    /// The file it came from, its control and format characters escaped (as in every message
    /// that names it: see [`escape_controls`]), or `builtin:ID`.
    pub origin: String,
    pub dimensions: usize,
    pub dt: f64,
    pub duration: f64,
    pub gravity: [f64; 3],
    pub drag: f64,
    pub view: View,
    /// `[sim] panes`: the methods whose panes the app opens the lesson with, in pane order;
    /// empty for the three.
    pub panes: Vec<Integrator>,
    pub exact: Option<ExactFit>,
    pub bodies: Vec<BodyDef>,
    pub springs: Vec<SpringDef>,
    /// `[[drive]]`: periodic forces on movable bodies.
    pub drives: Vec<PeriodicDef>,
    /// `[[shake]]`: fixed bodies moved on periodic paths.
    pub shakes: Vec<PeriodicDef>,
    /// `[[gravitation]]`: groups of bodies that attract each other.
    pub gravitation: Vec<GravitationDef>,
    /// `[[wall]]`, the bodies' radii and `[[collide]]`; `None` where the lesson declares no
    /// collisions.
    pub contacts: Option<ContactsDef>,
    /// The claims the lesson's text makes, checked by `ruch check` (see [`crate::expect`]).
    pub expectations: Vec<Expectation>,
}

/// The collisions a lesson declares: walls (every movable body meets them, as a point unless it
/// has a radius), the bodies' radii and the pairs that collide as spheres.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactsDef {
    /// `[sim] contact`.
    pub model: ContactModel,
    pub walls: Vec<WallDef>,
    /// Each body's radius, 0 for a point.
    pub radius: Vec<f64>,
    /// Each body's `[[collide]]` (its index), `None` for a body in none.
    pub group: Vec<Option<usize>>,
    /// Each `[[collide]]`'s restitution.
    pub restitution: Vec<f64>,
}

/// A `[[wall]]`: a point of its boundary, its outward unit normal, its restitution e ∈ [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallDef {
    pub point: [f64; 3],
    pub normal: [f64; 3],
    pub restitution: f64,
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

/// A force F(t) = A·cos(Ω·t + φ) on a body (`[[drive]]`, A in N), or a fixed body's path
/// r(t) = r₀ + A·cos(Ω·t + φ) about its position r₀ (`[[shake]]`, A in m); A is the amplitude
/// times the unit direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodicDef {
    pub body: usize,
    pub amplitude: [f64; 3],
    pub angular_frequency: f64,
    pub phase: f64,
}

/// Bodies that attract each other by Newton's law, with constant G and softening length ε.
#[derive(Clone, Debug, PartialEq)]
pub struct GravitationDef {
    pub bodies: Vec<usize>,
    /// Each listed body's mass, a fixed body's included.
    pub masses: Vec<f64>,
    pub constant: f64,
    pub softening: f64,
}

/// G in SI units (CODATA 2018), the constant of `[[gravitation]]` unless a lesson gives its own.
pub const GRAVITATIONAL_CONSTANT: f64 = 6.674_30e-11;

/// The most bodies one `[[gravitation]]` may list: its forces are a loop over every pair, and
/// 1,000 bodies are already 499,500 pairs a force evaluation.
pub const MAX_GRAVITATING: usize = 1000;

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

/// What is wrong with a lesson, and where.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LessonError {
    pub origin: String,
    /// 1-based line and column, where the error has a place in the file.
    pub location: Option<(usize, usize)>,
    pub message: String,
}

impl Lesson {
    /// The force terms one force evaluation computes: a term a body (its weight and drag), a
    /// spring, a drive, a shaken anchor and a pair of attracting bodies, and the contacts a step
    /// checks (a body against a wall, a colliding pair). What the budgets of
    /// `ruch check` and the stability trials count.
    pub fn force_terms(&self) -> usize {
        let pairs: usize = self
            .gravitation
            .iter()
            .map(|g| g.bodies.len() * (g.bodies.len() - 1) / 2)
            .sum();
        let contacts = self.contacts.as_ref().map_or(0, |c| {
            c.walls.len() * self.bodies.len() + c.group.iter().flatten().count()
        });
        self.bodies.len()
            + self.springs.len()
            + self.drives.len()
            + self.shakes.len()
            + pairs
            + contacts
    }
}

impl LessonError {
    /// An error whose text can be printed safely: every control and format character of the
    /// origin and the message (which may quote keys, variants or names from the file) is escaped.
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
        crate::scene::steps_for(self.duration, self.dt).unwrap_or(crate::scene::MAX_STEPS)
    }

    /// Whether any force dissipates energy (drag or a spring damper).
    pub fn is_damped(&self) -> bool {
        self.drag > 0.0 || self.springs.iter().any(|s| s.damping > 0.0)
    }

    pub fn movable_bodies(&self) -> usize {
        self.bodies.iter().filter(|b| b.mass.is_some()).count()
    }
}

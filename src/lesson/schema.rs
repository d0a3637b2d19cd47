//! The lesson file as written: TOML tables mapped one to one, with the span of every value that
//! validation may have to point at.

use serde::Deserialize;
use toml::Spanned;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LessonFile {
    pub lesson: Meta,
    pub sim: Spanned<Sim>,
    #[serde(default)]
    pub body: Vec<Spanned<Body>>,
    #[serde(default)]
    pub spring: Vec<Spanned<Spring>>,
    #[serde(default)]
    pub chain: Vec<Spanned<Chain>>,
    #[serde(default)]
    pub drive: Vec<Spanned<Periodic>>,
    #[serde(default)]
    pub shake: Vec<Spanned<Periodic>>,
    #[serde(default)]
    pub gravitation: Vec<Spanned<Gravitation>>,
    #[serde(default)]
    pub wall: Vec<Spanned<Wall>>,
    #[serde(default)]
    pub collide: Vec<Spanned<Collide>>,
    #[serde(default)]
    pub expect: Vec<Spanned<Expect>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Meta {
    pub id: Spanned<String>,
    pub title: Spanned<String>,
    pub summary: Spanned<String>,
    pub text: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Sim {
    pub dimensions: Spanned<i64>,
    pub dt: Spanned<f64>,
    pub duration: Option<Spanned<f64>>,
    pub gravity: Option<Spanned<Vec<f64>>>,
    pub drag: Option<Spanned<f64>>,
    pub view: Option<Spanned<super::View>>,
    pub exact: Option<Spanned<super::ExactKind>>,
    pub panes: Option<Spanned<Vec<Spanned<String>>>>,
    pub contact: Option<Spanned<crate::core::ContactModel>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Body {
    pub name: Spanned<String>,
    pub mass: Option<Spanned<f64>>,
    pub position: Spanned<Vec<f64>>,
    pub velocity: Option<Spanned<Vec<f64>>>,
    #[serde(default)]
    pub fixed: bool,
    pub radius: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Spring {
    pub between: Spanned<Vec<Spanned<String>>>,
    pub stiffness: Spanned<f64>,
    pub rest_length: Option<Spanned<f64>>,
    pub damping: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Chain {
    pub from: Spanned<String>,
    pub to: Spanned<String>,
    pub count: Spanned<i64>,
    pub mass: Spanned<f64>,
    pub stiffness: Spanned<f64>,
    pub damping: Option<Spanned<f64>>,
    pub radius: Option<Spanned<f64>>,
}

/// `[[drive]]` (a force A·cos(Ω·t + φ) on a movable body) and `[[shake]]` (a fixed body moved by
/// A·cos(Ω·t + φ) about its position): the same keys, A in newtons or in metres.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Periodic {
    pub body: Spanned<String>,
    pub amplitude: Spanned<f64>,
    pub direction: Option<Spanned<Vec<f64>>>,
    pub angular_frequency: Spanned<f64>,
    pub phase: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Gravitation {
    pub bodies: Spanned<Vec<Spanned<String>>>,
    pub constant: Option<Spanned<f64>>,
    pub softening: Option<Spanned<f64>>,
}

/// `[[wall]]`: the boundary of a half-space, bodies kept on the side its normal points to.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Wall {
    pub point: Spanned<Vec<f64>>,
    pub normal: Spanned<Vec<f64>>,
    pub restitution: Option<Spanned<f64>>,
}

/// `[[collide]]`: bodies with a radius that collide with each other, pair by pair.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Collide {
    pub bodies: Spanned<Vec<Spanned<String>>>,
    pub restitution: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Expect {
    pub integrator: Spanned<String>,
    pub versus: Option<Spanned<String>>,
    pub dt: Option<Spanned<f64>>,
    pub at: Option<Spanned<f64>>,
    pub steps: Option<Spanned<i64>>,
    pub quantity: Spanned<super::Quantity>,
    pub bounce: Option<Spanned<i64>>,
    pub value: Option<Spanned<ExpectValue>>,
    pub tolerance: Option<Spanned<f64>>,
    pub below: Option<Spanned<f64>>,
    pub above: Option<Spanned<f64>>,
}

/// A number, or a yes / no for `overflowed`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(super) enum ExpectValue {
    Flag(bool),
    Number(f64),
}

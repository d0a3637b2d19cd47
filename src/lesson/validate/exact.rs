//! `exact` of `[sim]`: the closed form a lesson asks to be compared against, fitted to the
//! finished scene.

use toml::Spanned;

use super::{BodyDef, ExactFit, ExactKind, LessonError, Source, SpringDef};
use crate::lesson::{GravitationDef, PeriodicDef};

/// The finished scene, as the closed forms need to see it.
pub(super) struct Scene<'a> {
    pub bodies: &'a [BodyDef],
    pub springs: &'a [SpringDef],
    pub drives: &'a [PeriodicDef],
    pub shakes: &'a [PeriodicDef],
    pub gravitation: &'a [GravitationDef],
    pub drag: f64,
}

/// `exact` of `[sim]`: the closed form asked for, if any, fitted to the finished scene.
pub(super) fn exact(
    src: &Source,
    kind: Option<&Spanned<ExactKind>>,
    scene: Scene,
) -> Result<Option<ExactFit>, LessonError> {
    let Some(kind) = kind else {
        return Ok(None);
    };
    fit(kind.get_ref(), scene).map(Some).map_err(|why| {
        src.at(
            kind,
            format!(
                "exact = {:?} does not fit this scene: {why}",
                kind_name(kind.get_ref())
            ),
        )
    })
}

fn kind_name(kind: &ExactKind) -> &'static str {
    match kind {
        ExactKind::FreeFall => "free-fall",
        ExactKind::Harmonic => "harmonic",
    }
}

/// Whether the closed form of `kind` describes this scene, and how.
fn fit(kind: &ExactKind, scene: Scene) -> Result<ExactFit, &'static str> {
    let Scene {
        bodies,
        springs,
        drives,
        shakes,
        gravitation,
        drag,
    } = scene;
    if !shakes.is_empty() {
        return Err("a shaken anchor has no closed form here");
    }
    if !gravitation.is_empty() {
        return Err("gravitation between bodies has no closed form here");
    }
    match kind {
        ExactKind::FreeFall if !springs.is_empty() => Err("free fall has no springs"),
        ExactKind::FreeFall if drag > 0.0 => Err("free fall has no drag"),
        ExactKind::FreeFall if !drives.is_empty() => Err("free fall has no drive"),
        ExactKind::FreeFall => Ok(ExactFit::FreeFall),
        ExactKind::Harmonic if drives.len() > 1 => {
            Err("the harmonic solution takes at most one drive")
        }
        ExactKind::Harmonic => {
            let mut movable = bodies
                .iter()
                .enumerate()
                .filter(|(_, b)| b.mass.is_some())
                .map(|(i, _)| i);
            let (Some(body), None) = (movable.next(), movable.next()) else {
                return Err("the harmonic solution needs exactly one movable body");
            };
            let [s] = springs else {
                return Err("the harmonic solution needs exactly one spring");
            };
            if s.a != body && s.b != body {
                return Err("the spring must hold the movable body");
            }
            if s.rest_length != 0.0 {
                return Err("the spring must be linear (rest_length = 0)");
            }
            if s.stiffness <= 0.0 {
                return Err("the spring needs a stiffness > 0");
            }
            Ok(ExactFit::Harmonic { body, spring: 0 })
        }
    }
}

//! The lessons shipped inside the binary, so that ruch runs from any directory.

use super::Lesson;

/// Id and source of every built-in lesson, in the order they are listed.
pub const BUILTIN: &[(&str, &str)] = &[
    ("free-fall", include_str!("../../lessons/free-fall.toml")),
    ("oscillator", include_str!("../../lessons/oscillator.toml")),
    (
        "spring-chain",
        include_str!("../../lessons/spring-chain.toml"),
    ),
    (
        "damped-oscillator",
        include_str!("../../lessons/damped-oscillator.toml"),
    ),
    (
        "stability-limit",
        include_str!("../../lessons/stability-limit.toml"),
    ),
    (
        "elastic-pendulum",
        include_str!("../../lessons/elastic-pendulum.toml"),
    ),
    ("braid", include_str!("../../lessons/braid.toml")),
    ("goo-bridge", include_str!("../../lessons/goo-bridge.toml")),
    ("jelly-cube", include_str!("../../lessons/jelly-cube.toml")),
    ("kepler", include_str!("../../lessons/kepler.toml")),
    ("resonance", include_str!("../../lessons/resonance.toml")),
    ("stiff-rope", include_str!("../../lessons/stiff-rope.toml")),
    (
        "bouncing-ball",
        include_str!("../../lessons/bouncing-ball.toml"),
    ),
    (
        "newtons-cradle",
        include_str!("../../lessons/newtons-cradle.toml"),
    ),
    ("goo-drop", include_str!("../../lessons/goo-drop.toml")),
];

/// The built-in lesson with this id.
pub fn builtin(id: &str) -> Option<Lesson> {
    let (id, source) = BUILTIN.iter().find(|(known, _)| *known == id)?;
    // The built-ins are validated by the tests; a broken one is a bug in ruch, not in the input.
    Some(Lesson::parse(source, &format!("builtin:{id}")).expect("built-in lessons are valid"))
}

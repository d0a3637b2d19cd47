//! Scenes built from lesson text, shared by the integration tests.

use ruch::core::Integrator;
use ruch::lesson::Lesson;
use ruch::run::Run;

pub fn lesson(text: &str) -> Lesson {
    Lesson::parse(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

/// A 1-D mass m on a linear spring (stiffness k, damping c) to an anchor at 0.
pub fn oscillator(mass: f64, stiffness: f64, damping: f64, x0: f64, v0: f64) -> Lesson {
    lesson(&oscillator_text(mass, stiffness, damping, x0, v0))
}

/// The lesson text of [`oscillator`], for tests that change a key or two.
pub fn oscillator_text(mass: f64, stiffness: f64, damping: f64, x0: f64, v0: f64) -> String {
    format!(
        r#"
[lesson]
id = "osc"
title = "oscillator"
summary = "test"
[sim]
dimensions = 1
dt = 0.01
exact = "harmonic"
[[body]]
name = "anchor"
fixed = true
position = [0.0]
[[body]]
name = "bob"
mass = {mass:?}
position = [{x0:?}]
velocity = [{v0:?}]
[[spring]]
between = ["anchor", "bob"]
stiffness = {stiffness:?}
rest_length = 0.0
damping = {damping:?}
"#
    )
}

/// Runs a 1-D lesson for `steps` steps and returns the run.
pub fn run_1d(lesson: &Lesson, integrators: &[Integrator], dt: f64, steps: u64) -> Run<1> {
    let mut run = Run::new(lesson.scene::<1>(), integrators, dt);
    for _ in 0..steps {
        run.step();
    }
    run
}

/// The largest distance of body 1 from the exact solution after `seconds` of a 1-D lesson at `dt`.
pub fn exact_error_after(lesson: &Lesson, integrator: Integrator, dt: f64, seconds: f64) -> f64 {
    let steps = (seconds / dt).round() as u64;
    let run = run_1d(lesson, &[integrator], dt, steps);
    let exact = run.scene.exact.as_ref().expect("an exact solution");
    (run.lanes[0].state.position()[1] - exact.state(1, run.time(steps)).0).norm()
}

/// A few seconds into each built-in lesson: long enough for the methods to differ.
pub const A_FEW_SECONDS: [(&str, f64); 15] = [
    ("free-fall", 1.2),
    ("oscillator", 5.0),
    ("spring-chain", 2.0),
    ("damped-oscillator", 10.0),
    ("stability-limit", 5.0),
    ("elastic-pendulum", 5.0),
    ("braid", 3.0),
    ("goo-bridge", 3.0),
    ("jelly-cube", 2.0),
    ("kepler", 5.0),
    ("resonance", 10.0),
    ("stiff-rope", 2.0),
    ("bouncing-ball", 3.0),
    ("newtons-cradle", 1.0),
    ("goo-drop", 1.0),
];

/// The observed order of the position error at t = 5 on the oscillator of [`oscillator`] (m = 1,
/// k = 4, from x = 1, v = 0.5) against the exact solution, for `rows` dts halving from `coarsest`.
pub fn order_from(integrator: Integrator, damping: f64, coarsest: f64, rows: i32) -> f64 {
    let lesson = oscillator(1.0, 4.0, damping, 1.0, 0.5);
    let points: Vec<(f64, f64)> = (0..rows)
        .map(|k| {
            let dt = coarsest / f64::powi(2.0, k);
            (dt, exact_error_after(&lesson, integrator, dt, 5.0))
        })
        .collect();
    ruch::report::observed_order(&points).unwrap()
}

//! Forces of time and of distance: each method evaluates a drive at its own times (the orders
//! against the exact driven solution), the ledger books a drive's and a shaken anchor's work, and
//! gravitation conserves what it must.

use crate::common::{lesson, oscillator_text, run_1d};
use ruch::core::{EnergySample, Integrator};
use ruch::run::Run;

/// The oscillator of `common::oscillator` (m = 1, k = 4, from x = 1, v = 0.5) with `extra`
/// tables appended, and the exact solution asked for.
fn oscillator_with(damping: f64, extra: &str) -> ruch::lesson::Lesson {
    lesson(&(oscillator_text(1.0, 4.0, damping, 1.0, 0.5) + extra))
}

/// [`oscillator_with`] without the exact solution.
fn inexact_oscillator_with(damping: f64, extra: &str) -> ruch::lesson::Lesson {
    let text = oscillator_text(1.0, 4.0, damping, 1.0, 0.5) + extra;
    lesson(&text.replace("exact = \"harmonic\"\n", ""))
}

const DRIVE: &str = r#"
[[drive]]
body = "bob"
amplitude = 0.7
angular_frequency = 1.3
phase = 0.4
"#;

/// The position error at t = 5 against the exact driven solution.
fn driven_error(integrator: Integrator, dt: f64) -> f64 {
    let lesson = oscillator_with(0.0, DRIVE);
    let steps = (5.0 / dt).round() as u64;
    let run = run_1d(&lesson, &[integrator], dt, steps);
    let exact = run
        .scene
        .exact
        .as_ref()
        .unwrap()
        .state(1, run.time(steps))
        .0;
    (run.lanes[0].state.position()[1] - exact).norm()
}

/// The order log₂(e(dt)/e(dt/2)) of a pair of errors.
fn pairwise(error: impl Fn(f64) -> f64, dt: f64) -> f64 {
    (error(dt) / error(dt / 2.0)).log2()
}

/// A drive evaluated at the wrong time costs a method its order: Verlet's second kick must see
/// F(t_{n+1}), RK4's stages F(t + h/2) and F(t + h), Yoshida's substeps the times of their ends
/// (each evaluated at t_n instead falls to first order). Each pair is where the method is
/// asymptotic and its errors (10⁻⁴ … 10⁻¹²) are far above roundoff.
#[test]
fn a_drive_keeps_every_method_at_its_order() {
    for (integrator, expected, dt) in [
        (Integrator::Euler, 1.0, 0.002),
        (Integrator::EulerCromer, 1.0, 0.002),
        (Integrator::VERLET, 2.0, 0.002),
        (Integrator::RungeKutta4, 4.0, 0.0025),
        (Integrator::Yoshida4, 4.0, 0.01),
    ] {
        let p = pairwise(|dt| driven_error(integrator, dt), dt);
        assert!((p - expected).abs() <= 0.05, "{integrator:?}: order {p}");
    }
}

/// The largest |E − E₀ + dissipated − driven| / |E₀| over `steps` steps: the ledger's error.
fn worst_ledger_error<const D: usize>(run: &mut Run<D>, steps: u64) -> f64 {
    let start = run.energy(&run.lanes[0]).conserved();
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        run.step();
        let e: EnergySample = run.energy(&run.lanes[0]);
        worst = worst.max((e.conserved() - start).abs() / start.abs());
    }
    worst
}

/// What the drive puts in is booked as driven work, so total + dissipated − driven is conserved
/// up to the method's own error, which falls at its order: 2 for Verlet, 4 for RK4 and for
/// Yoshida 4 undamped (its ledger's quadrature keeps the method's symmetry). A drive booked
/// wrongly, or not at all, leaves an error that does not fall with dt.
#[test]
fn the_ledger_books_the_drives_work() {
    for (integrator, damping, order, dt) in [
        (Integrator::VERLET, 0.3, 2.0, 0.005),
        (Integrator::RungeKutta4, 0.3, 4.0, 0.005),
        (Integrator::Yoshida4, 0.0, 4.0, 0.01),
    ] {
        let lesson = oscillator_with(damping, DRIVE);
        let error = |dt: f64| {
            let mut run = Run::new(lesson.scene::<1>(), &[integrator], dt);
            worst_ledger_error(&mut run, (10.0 / dt).round() as u64)
        };
        let p = pairwise(error, dt);
        assert!((p - order).abs() <= 0.1, "{integrator:?}: order {p}");
        let mut run = Run::new(lesson.scene::<1>(), &[integrator], dt);
        run.advance((10.0 / dt).round() as u64);
        let driven = run.energy(&run.lanes[0]).driven;
        assert!(driven.abs() > 0.01, "the drive did work: {driven}");
    }
}

/// A bob on a linear spring to an anchor shaken by A·cos(Ω·t + φ) feels k·A·cos(Ω·t + φ) more
/// than on a still anchor: the same motion as the drive of that amplitude, to roundoff, for
/// every method; and its ledger (the anchor's mover doing the work) closes as the drive's does.
#[test]
fn a_shaken_anchor_moves_the_bob_as_the_equivalent_drive() {
    let shaken = inexact_oscillator_with(
        0.0,
        r#"
[[shake]]
body = "anchor"
amplitude = 0.175
angular_frequency = 1.3
phase = 0.4
"#,
    );
    let driven = inexact_oscillator_with(0.0, DRIVE);
    for integrator in Integrator::EVERY {
        let (a, b) = (
            run_1d(&shaken, &[integrator], 0.01, 1000),
            run_1d(&driven, &[integrator], 0.01, 1000),
        );
        let (x, y) = (
            a.lanes[0].state.position()[1].x,
            b.lanes[0].state.position()[1].x,
        );
        assert!((x - y).abs() < 1e-12, "{integrator:?}: {x} against {y}");
        // The anchor is where its path says at the last evaluation, t = 10 s.
        let anchor = a.lanes[0].state.position()[0].x;
        let path = 0.175 * (1.3_f64 * 10.0 + 0.4).cos();
        assert!(
            (anchor - path).abs() < 1e-12,
            "{integrator:?}: anchor at {anchor}"
        );
    }
    let error = |dt: f64| {
        let mut run = Run::new(shaken.scene::<1>(), &[Integrator::VERLET], dt);
        worst_ledger_error(&mut run, (10.0 / dt).round() as u64)
    };
    let p = pairwise(error, 0.005);
    assert!((p - 2.0).abs() <= 0.1, "order {p}");
}

/// HLW's Kepler orbit: e = 0.6, G·M = 1, a fixed sun at the origin.
pub const KEPLER: &str = r#"
[lesson]
id = "k"
title = "t"
summary = "s"
[sim]
dimensions = 2
dt = 0.01
duration = 20.0
[[body]]
name = "sun"
fixed = true
mass = 1.0
position = [0.0, 0.0]
[[body]]
name = "planet"
mass = 1.0
position = [0.4, 0.0]
velocity = [0.0, 2.0]
[[gravitation]]
bodies = ["sun", "planet"]
constant = 1.0
"#;

/// The planet's energy is ½v² − 1/r = −½ at the start, and the symplectic methods keep it there
/// within a band; r × v, 0.8, is kept to roundoff by Euler-Cromer, Verlet and Yoshida 4 (every
/// kick is along r), not by Euler or RK4.
#[test]
fn gravitation_keeps_energy_in_a_band_and_the_symplectic_methods_keep_angular_momentum() {
    let lesson = lesson(KEPLER);
    let mut run = Run::new(lesson.scene::<2>(), &Integrator::EVERY, 0.01);
    let e0 = run.energy(&run.lanes[0]).total();
    assert!((e0 + 0.5).abs() < 1e-15, "{e0}");
    let momentum = |run: &Run<2>, lane: usize| {
        let s = &run.lanes[lane].state;
        let (r, v) = (s.position()[1], s.velocity()[1]);
        r.x * v.y - r.y * v.x
    };
    run.advance(2_000);
    for (lane, integrator) in Integrator::EVERY.into_iter().enumerate() {
        let drift = (momentum(&run, lane) - 0.8).abs() / 0.8;
        let conserved = !matches!(integrator, Integrator::Euler | Integrator::RungeKutta4);
        assert_eq!(drift < 1e-12, conserved, "{integrator:?}: {drift:e}");
    }
}

//! Forces of time and of distance: each method evaluates a drive at its own times (the orders
//! against the exact driven solution), the ledger books a drive's and a shaken anchor's work, and
//! gravitation conserves what it must.

use crate::common::{exact_error_after, lesson, oscillator_text, run_1d};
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
    exact_error_after(&oscillator_with(0.0, DRIVE), integrator, dt, 5.0)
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
    // Backward Euler's one linearised step sees the anchor's move through the spring's
    // derivative, a drive at t_n; XPBD's constraint sees the anchor at its substep's end, a drive
    // at its start: for those two the scenes differ by O(dt), as first-order methods may.
    let same_times = Integrator::EVERY
        .into_iter()
        .filter(|m| !matches!(m, Integrator::ImplicitEuler | Integrator::Xpbd { .. }));
    for integrator in same_times {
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

/// The planet's energy is ½v² − 1/r = −½ at the start, and the symplectic methods keep it there
/// within a band; r × v, 0.8, is kept to roundoff by Euler-Cromer, Verlet, Yoshida 4 and XPBD
/// (every kick is along r) and by the implicit midpoint rule (it keeps every quadratic invariant),
/// not by Euler, RK4 or backward Euler.
#[test]
fn gravitation_keeps_energy_in_a_band_and_the_symplectic_methods_keep_angular_momentum() {
    let lesson = ruch::lesson::builtin("kepler").unwrap();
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
        let conserved = !matches!(
            integrator,
            Integrator::Euler | Integrator::RungeKutta4 | Integrator::ImplicitEuler
        );
        // XPBD's velocity is a difference of positions over h = dt/20: 10⁻¹³ of roundoff a substep.
        let roundoff = if let Integrator::Xpbd { .. } = integrator {
            1e-10
        } else {
            1e-12
        };
        assert_eq!(drift < roundoff, conserved, "{integrator:?}: {drift:e}");
    }
}

/// Every wrong force of time or of distance is refused at its place, saying what is wrong.
#[test]
fn wrong_drives_shakes_and_gravitation_are_located_errors() {
    let base = crate::common::oscillator_text(1.0, 4.0, 0.0, 1.0, 0.5)
        .replace("exact = \"harmonic\"\n", "");
    let cases: [(&str, &str); 9] = [
        (
            "[[drive]]\nbody = \"anchor\"\namplitude = 1.0\nangular_frequency = 1.0\n",
            "drive on \"anchor\": \"anchor\" is fixed",
        ),
        (
            "[[shake]]\nbody = \"bob\"\namplitude = 1.0\nangular_frequency = 1.0\n",
            "shake on \"bob\": \"bob\" moves under its forces",
        ),
        (
            "[[drive]]\nbody = \"bob\"\namplitude = 1.0\ndirection = [0.0]\nangular_frequency = 1.0\n",
            "drive on \"bob\": direction must not be zero",
        ),
        (
            "[[drive]]\nbody = \"bob\"\namplitude = -1.0\nangular_frequency = 1.0\n",
            "drive on \"bob\": amplitude must be a finite number >= 0",
        ),
        (
            "[[shake]]\nbody = \"anchor\"\namplitude = 1.0\nangular_frequency = 1.0\n\
             [[shake]]\nbody = \"anchor\"\namplitude = 1.0\nangular_frequency = 2.0\n",
            "is shaken by an earlier [[shake]] already",
        ),
        (
            "[[gravitation]]\nbodies = [\"bob\"]\n",
            "gravitation needs at least 2 bodies",
        ),
        (
            "[[gravitation]]\nbodies = [\"anchor\", \"bob\"]\n",
            "the fixed body \"anchor\" needs a mass to attract with",
        ),
        (
            "[[gravitation]]\nbodies = [\"bob\", \"nobody\"]\n",
            "no body is named \"nobody\"",
        ),
        (
            "[[expect]]\nintegrator = \"verlet\"\nquantity = \"precession\"\nbelow = 1.0\n",
            "precession is of an orbit: it needs a [[gravitation]]",
        ),
    ];
    for (table, said) in cases {
        let text = format!("{base}{table}");
        let error = ruch::lesson::Lesson::parse(&text, "t.toml").unwrap_err();
        let message = error.to_string();
        assert!(message.contains(said), "{message}");
        let (line, _) = error.location.expect("located");
        assert!(
            line > base.lines().count(),
            "{message} points into the table"
        );
    }
    // Two attracting bodies at one place pull infinitely hard, unless softened.
    let coincident = format!(
        "{}\n[[body]]\nname = \"twin\"\nmass = 1.0\nposition = [1.0]\n[[gravitation]]\nbodies = [\"bob\", \"twin\"]\n",
        base
    );
    let error = ruch::lesson::Lesson::parse(&coincident, "t.toml").unwrap_err();
    assert!(
        error.to_string().contains("start at the same place"),
        "{error}"
    );
    let softened = coincident + "softening = 0.1\n";
    assert!(ruch::lesson::Lesson::parse(&softened, "t.toml").is_ok());
}

/// Euler and Euler-Cromer see the drive at t_n: on a free body the first two kicks are exactly
/// dt·F(0)/m and dt·F(dt)/m, bit for bit (at another time each would stay first order, so the
/// orders cannot tell).
#[test]
fn the_euler_pair_kick_with_the_drive_at_the_start_of_the_step() {
    let lesson = lesson(
        r#"
[lesson]
id = "push"
title = "t"
summary = "s"
[sim]
dimensions = 1
dt = 0.1
[[body]]
name = "ball"
mass = 2.0
position = [0.0]
[[drive]]
body = "ball"
amplitude = 3.0
angular_frequency = 1.7
phase = 0.4
"#,
    );
    let force = |t: f64| 3.0 * (1.7 * t + 0.4).cos();
    for integrator in [Integrator::Euler, Integrator::EulerCromer] {
        let mut run = run_1d(&lesson, &[integrator], 0.1, 1);
        let v1 = 0.0 + force(0.0) * (1.0 / 2.0 * 0.1);
        assert_eq!(run.lanes[0].state.velocity()[0].x, v1, "{integrator:?}");
        run.step();
        let v2 = v1 + force(0.1) * (1.0 / 2.0 * 0.1);
        assert_eq!(run.lanes[0].state.velocity()[0].x, v2, "{integrator:?}");
    }
}

/// A shaken anchor on a damped spring under drag: the damper pulls on the anchor and drag acts on
/// it, and neither is the system's loss or gain but its mover's; the ledger still closes at
/// Verlet's order.
#[test]
fn a_shaken_anchor_under_drag_and_damping_keeps_the_ledger() {
    let source = crate::common::oscillator_text(1.0, 4.0, 0.3, 1.0, 0.5)
        .replace("exact = \"harmonic\"\n", "drag = 0.1\n")
        + "[[shake]]\nbody = \"anchor\"\namplitude = 0.2\nangular_frequency = 1.3\n";
    let shaken = lesson(&source);
    let error = |dt: f64| {
        let mut run = Run::new(shaken.scene::<1>(), &[Integrator::VERLET], dt);
        worst_ledger_error(&mut run, (10.0 / dt).round() as u64)
    };
    let p = pairwise(error, 0.005);
    assert!((p - 2.0).abs() <= 0.1, "order {p}");
}

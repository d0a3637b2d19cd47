//! Exact numerical facts about the three integrators, true on any machine.

use crate::common::{lesson, order_from, oscillator, run_1d};
use ruch::core::{EnergySample, Integrator, Vector, VelocityPrediction, Verlet, VerletStart};
use ruch::run::Run;

const EULER: Integrator = Integrator::Euler;
const CROMER: Integrator = Integrator::EulerCromer;
const VERLET: Integrator = Integrator::VERLET;
const VERLET_EULER_START: Integrator = Integrator::Verlet(Verlet {
    start: VerletStart::Euler,
    compensated: false,
    prediction: VelocityPrediction::OnePoint,
});

/// A ball of 3 kg thrown from (1, 2) m at `velocity` under g = (0.3, −9.81) m/s².
fn free_fall(velocity: [f64; 2]) -> ruch::lesson::Lesson {
    lesson(&format!(
        r#"
[lesson]
id = "ff"
title = "t"
summary = "s"
[sim]
dimensions = 2
dt = 0.01
gravity = [0.3, -9.81]
exact = "free-fall"
[[body]]
name = "ball"
mass = 3.0
position = [1.0, 2.0]
velocity = [{:e}, {:e}]
"#,
        velocity[0], velocity[1]
    ))
}

fn free_fall_run(integrators: &[Integrator], dt: f64, steps: u64) -> Run<2> {
    let mut run = Run::new(free_fall([4.0, 7.0]).scene::<2>(), integrators, dt);
    for _ in 0..steps {
        run.step();
    }
    run
}

fn relative(a: Vector<2>, b: Vector<2>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn verlet_reproduces_free_fall() {
    let dt = 0.01;
    let mut run = free_fall_run(&[VERLET], dt, 0);
    for n in 1..=1000 {
        run.step();
        let (exact_r, exact_v) = run.scene.exact.as_ref().unwrap().state(0, run.time(n));
        let state = &run.lanes[0].state;
        assert!(
            relative(state.position()[0], exact_r) <= 1e-12,
            "position at step {n}"
        );
        assert!(
            relative(state.velocity()[0], exact_v) <= 1e-12,
            "velocity at step {n}"
        );
    }
}

/// Euler lags the parabola by g·dt·t/2; Euler-Cromer and the article's Verlet start lead it by as much.
#[test]
fn first_order_methods_miss_free_fall_by_half_g_dt_t() {
    let (dt, steps) = (0.01, 1000);
    let run = free_fall_run(&[EULER, CROMER, VERLET_EULER_START], dt, steps);
    let t = run.time(steps);
    let exact = run.scene.exact.as_ref().unwrap().state(0, t).0;
    let shift = Vector::<2>::new(0.3, -9.81) * (dt * t / 2.0);
    for (lane, sign) in run.lanes.iter().zip([-1.0, 1.0, 1.0]) {
        let error = lane.state.position()[0] - exact;
        assert!(
            relative(error, shift * sign) < 1e-9,
            "{}: error {error:?}",
            lane.integrator.name()
        );
    }
}

/// Position error at t = 5 against the exact solution, for dt halving six times from 0.004 s.
fn order(integrator: Integrator, damping: f64) -> f64 {
    order_from(integrator, damping, 0.004, 6)
}

#[test]
fn observed_orders_on_the_oscillator() {
    for (integrator, expected) in [
        (EULER, 1.0),
        (CROMER, 1.0),
        (VERLET, 2.0),
        (VERLET_EULER_START, 1.0),
    ] {
        let p = order(integrator, 0.0);
        assert!((p - expected).abs() <= 0.1, "{integrator:?}: order {p}");
    }
}

/// Damping makes the force depend on velocity; Verlet's predicted velocity, either of them, keeps
/// it second order.
#[test]
fn damped_oscillator_keeps_the_orders() {
    let two_point = VERLET.predicting(VelocityPrediction::TwoPoint);
    for (integrator, expected) in [(EULER, 1.0), (CROMER, 1.0), (VERLET, 2.0), (two_point, 2.0)] {
        let p = order(integrator, 0.8);
        assert!((p - expected).abs() <= 0.1, "{integrator:?}: order {p}");
    }
}

/// What chose the one-point prediction as the default: on the damped-oscillator lesson at its dt
/// its worst error of total + dissipated energy is half the two-point's (0.0100 against 0.0198),
/// and both errors fall as dt² (at dt/2 and dt/4 by 4.0 ± 0.1 each time).
#[test]
fn the_one_point_prediction_halves_the_damped_energy_error() {
    let lesson = ruch::lesson::builtin("damped-oscillator").unwrap();
    let worst = |integrator: Integrator, dt: f64| {
        let steps = (lesson.duration / dt).round() as u64;
        let mut run = run_1d(&lesson, &[integrator], dt, 0);
        let start = run.energy(&run.lanes[0]).conserved();
        let mut worst: f64 = 0.0;
        for _ in 0..steps {
            run.step();
            worst = worst.max((run.energy(&run.lanes[0]).conserved() - start).abs() / start);
        }
        worst
    };
    let two_point = VERLET.predicting(VelocityPrediction::TwoPoint);
    let (one, two) = (worst(VERLET, lesson.dt), worst(two_point, lesson.dt));
    assert!(
        (one - 0.0100).abs() < 5e-5 && (two - 0.0198).abs() < 5e-5,
        "{one} {two}"
    );
    for integrator in [VERLET, two_point] {
        let errors: Vec<f64> = (0..3)
            .map(|k| worst(integrator, lesson.dt / f64::powi(2.0, k)))
            .collect();
        for pair in errors.windows(2) {
            assert!(
                (pair[0] / pair[1] - 4.0).abs() < 0.1,
                "{integrator:?}: {errors:?}"
            );
        }
    }
}

/// The reference methods from ω·dt = 0.05 (dt = 0.025 s) down to ω·dt = 0.05/16, where their
/// errors (10⁻⁶ … 10⁻¹¹) are still far above roundoff; at ω·dt = 0.1 RK4 is not yet asymptotic
/// (pairwise order 3.8).
#[test]
fn fourth_order_methods_are_fourth_order() {
    for integrator in [Integrator::RungeKutta4, Integrator::Yoshida4] {
        let p = order_from(integrator, 0.0, 0.025, 5);
        assert!((p - 4.0).abs() <= 0.1, "{integrator:?}: order {p}");
    }
}

/// With damping RK4 stays fourth order: every stage has its own velocity. Yoshida's substeps see
/// a predicted velocity, which breaks the time symmetry its composition relies on: second order.
#[test]
fn damping_keeps_rk4_fourth_order_and_makes_yoshida_second_order() {
    for (integrator, expected) in [(Integrator::RungeKutta4, 4.0), (Integrator::Yoshida4, 2.0)] {
        let p = order_from(integrator, 0.8, 0.025, 5);
        assert!((p - expected).abs() <= 0.1, "{integrator:?}: order {p}");
    }
}

/// On the undamped oscillator RK4's step is a normal matrix whose eigenvalues R(±iω·dt) have
/// |R|² = 1 − y⁶/72 + y⁸/576 (y = ω·dt): the energy falls by exactly that factor at every step.
#[test]
fn rk4_energy_falls_by_its_amplification_factor_every_step() {
    let (omega, dt): (f64, f64) = (2.0, 0.05);
    let y = omega * dt;
    let factor = 1.0 - y.powi(6) / 72.0 + y.powi(8) / 576.0;
    let mut run = run_1d(
        &oscillator(1.0, omega * omega, 0.0, 1.0, 0.5),
        &[Integrator::RungeKutta4],
        dt,
        0,
    );
    let e0 = run.energy(&run.lanes[0]).total();
    let mut previous = e0;
    for n in 1..=1_000_000 {
        run.step();
        let e = run.energy(&run.lanes[0]).total();
        assert!(e < previous, "step {n}: the energy rose, {previous} → {e}");
        previous = e;
        if n % 100_000 == 0 {
            let expected = factor.powi(n);
            assert!(
                (e / e0 / expected - 1.0).abs() < 1e-9,
                "step {n}: E/E0 = {} against (1 − y⁶/72 + y⁸/576)^n = {expected}",
                e / e0
            );
        }
    }
}

/// Yoshida's method is symplectic: over 10⁶ steps its energy error stays in the band it reaches
/// in the first thousand.
#[test]
fn yoshida_energy_error_stays_bounded() {
    let (omega, dt) = (2.0, 0.05);
    let mut run = run_1d(
        &oscillator(1.0, omega * omega, 0.0, 1.0, 0.5),
        &[Integrator::Yoshida4],
        dt,
        0,
    );
    let e0 = run.energy(&run.lanes[0]).total();
    let (mut early, mut worst): (f64, f64) = (0.0, 0.0);
    for n in 1..=1_000_000 {
        run.step();
        let error = (run.energy(&run.lanes[0]).total() / e0 - 1.0).abs();
        worst = worst.max(error);
        if n == 1000 {
            early = worst;
        }
    }
    assert!(early > 1e-7, "the band is visible: {early}");
    assert!(
        worst < early * 1.001 + 1e-12,
        "the error grew from {early} to {worst}"
    );
}

#[test]
fn euler_energy_grows_by_one_plus_omega_dt_squared_per_step() {
    let (omega, dt) = (2.0, 0.05);
    let mut run = run_1d(
        &oscillator(1.0, omega * omega, 0.0, 1.0, 0.3),
        &[EULER],
        dt,
        0,
    );
    let mut previous = run.energy(&run.lanes[0]).total();
    for _ in 0..1000 {
        run.step();
        let energy = run.energy(&run.lanes[0]).total();
        let ratio = energy / previous;
        assert!(
            (ratio / (1.0 + (omega * dt) * (omega * dt)) - 1.0).abs() < 1e-12,
            "ratio {ratio}"
        );
        previous = energy;
    }
}

#[test]
fn symplectic_methods_are_stable_exactly_up_to_omega_dt_2() {
    let omega = 3.0;
    let lesson = oscillator(1.0, omega * omega, 0.0, 1.0, 0.0);
    for integrator in [CROMER, VERLET] {
        let stable = run_1d(&lesson, &[integrator], 1.99 / omega, 100_000);
        let largest = stable.lanes[0].state.position()[1].x.abs();
        assert!(
            stable.lanes[0].is_running() && largest < 100.0,
            "{integrator:?} at ω·dt = 1.99: |x| = {largest}"
        );
        let unstable = run_1d(&lesson, &[integrator], 2.01 / omega, 100_000);
        assert!(
            !unstable.lanes[0].is_running(),
            "{integrator:?} at ω·dt = 2.01 stayed finite"
        );
    }
}

#[test]
fn verlet_conserves_its_modified_energy() {
    let (omega, dt) = (2.0, 0.1);
    let q = (omega * dt) * (omega * dt) / 4.0;
    let mut run = run_1d(
        &oscillator(1.0, omega * omega, 0.0, 1.0, 0.0),
        &[VERLET],
        dt,
        0,
    );
    let invariant = |run: &Run<1>| {
        let s = &run.lanes[0].state;
        let (x, v) = (s.position()[1].x, s.velocity()[1].x);
        v * v + omega * omega * (1.0 - q) * x * x
    };
    let (c0, e0) = (invariant(&run), run.energy(&run.lanes[0]).total());
    let mut worst_energy_error: f64 = 0.0;
    for _ in 0..1_000_000 {
        run.step();
        assert!((invariant(&run) / c0 - 1.0).abs() < 1e-10);
        worst_energy_error =
            worst_energy_error.max((run.energy(&run.lanes[0]).total() / e0 - 1.0).abs());
    }
    assert!(
        worst_energy_error <= q,
        "energy error {worst_energy_error} > (ω·dt)²/4 = {q}"
    );
    assert!(
        worst_energy_error > 0.99 * q,
        "the bound is reached: {worst_energy_error}"
    );
}

/// At dt = 1e-7 the literal r_{n+1} = 2r_n − r_{n−1} + a·dt² loses digits to cancellation; the
/// velocity form ruch uses does not.
#[test]
fn verlet_keeps_its_digits_at_tiny_dt() {
    let (omega, dt, steps) = (2.0_f64, 1e-7, 10_000_000_u64);
    let lesson = oscillator(1.0, omega * omega, 0.0, 1.0, 0.0);
    let run = run_1d(&lesson, &[VERLET], dt, steps);
    let exact = (omega * run.time(steps)).cos();
    let ruch_error = (run.lanes[0].state.position()[1].x - exact).abs();

    let (mut previous, mut x) = (1.0_f64, 1.0 - omega * omega * dt * dt / 2.0);
    for _ in 1..steps {
        (previous, x) = (x, 2.0 * x - previous - omega * omega * x * dt * dt);
    }
    let literal_error = (x - exact).abs();
    assert!(ruch_error < 1e-12, "ruch's Verlet is off by {ruch_error:e}");
    assert!(
        literal_error > 100.0 * ruch_error,
        "literal {literal_error:e} vs ruch {ruch_error:e}"
    );
}

/// Total + dissipated work is what a damped scene conserves; the trapezoidal bookkeeping keeps it
/// to O(dt²) for Verlet.
#[test]
fn damped_energy_plus_dissipated_work_is_conserved() {
    let lesson = oscillator(1.0, 4.0, 0.6, 1.0, 0.0);
    let drift = |dt: f64| {
        let mut run = run_1d(&lesson, &[VERLET], dt, 0);
        let e0 = run.energy(&run.lanes[0]).conserved();
        let mut worst: f64 = 0.0;
        for _ in 0..(5.0 / dt) as u64 {
            run.step();
            let e: EnergySample = run.energy(&run.lanes[0]);
            worst = worst.max((e.conserved() - e0).abs() / e0);
        }
        worst
    };
    let (coarse, fine) = (drift(0.01), drift(0.005));
    assert!(coarse < 1e-3, "drift {coarse}");
    assert!(
        (coarse / fine - 4.0).abs() < 0.5,
        "halving dt divides the drift by {}",
        coarse / fine
    );
}

/// Whether the damped oscillator stays bounded at `dt`: still running, and within its start
/// |x| ≤ 1, after 20,000 steps.
fn damped_is_bounded(integrator: Integrator, omega: f64, zeta: f64, dt: f64) -> bool {
    let lesson = oscillator(1.0, omega * omega, 2.0 * zeta * omega, 1.0, 0.0);
    let run = run_1d(&lesson, &[integrator], dt, 20_000);
    let lane = &run.lanes[0];
    lane.is_running() && lane.state.position()[1].x.abs() <= 1.0
}

/// The largest stable dt agrees with theory to 1 %: bounded at 0.99× it, not at 1.01×.
#[test]
fn damped_stability_limits() {
    let (omega, zeta) = (2.0, 0.2_f64);
    let cases = [
        (EULER, 2.0 * zeta / omega),
        (CROMER, 2.0 * ((1.0 + zeta * zeta).sqrt() - zeta) / omega),
        // The one-point velocity prediction costs Verlet some of Euler-Cromer's limit: it is
        // Euler-Cromer's at twice the damping ratio…
        (
            VERLET,
            2.0 * ((1.0 + 4.0 * zeta * zeta).sqrt() - 2.0 * zeta) / omega,
        ),
        // …the two-point prediction keeps Euler-Cromer's limit.
        (
            VERLET.predicting(VelocityPrediction::TwoPoint),
            2.0 * ((1.0 + zeta * zeta).sqrt() - zeta) / omega,
        ),
    ];
    for (integrator, theory) in cases {
        assert!(
            damped_is_bounded(integrator, omega, zeta, 0.99 * theory),
            "{integrator:?}: unbounded at 0.99 × {theory}"
        );
        assert!(
            !damped_is_bounded(integrator, omega, zeta, 1.01 * theory),
            "{integrator:?}: bounded at 1.01 × {theory}"
        );
    }
}

#[test]
fn a_diverged_lane_stops_and_the_others_go_on() {
    // ω·dt = 1.5: Euler's amplitude grows by √(1 + (ω·dt)²) ≈ 1.8 per step, while Euler-Cromer
    // and Verlet are stable below ω·dt = 2.
    let lesson = oscillator(1.0, 1.0, 0.0, 1.0, 0.0);
    let run = run_1d(&lesson, &[EULER, CROMER, VERLET], 1.5, 5000);
    let [euler, cromer, verlet] = &run.lanes[..] else {
        unreachable!()
    };
    let diverged = euler
        .diverged_at
        .expect("Euler grows by 1.8 per step and overflows");
    assert!(euler.state.step() == diverged && diverged < 5000);
    assert!(cromer.is_running() && verlet.is_running());
    assert_eq!((cromer.state.step(), verlet.state.step()), (5000, 5000));
}

/// A run whose position leaves the tame range while its velocity stays in it stops at that very
/// step under every method: the check is on the positions as well (Verlet and Yoshida check them
/// in their first pass, where they write them). 1e148 m/s at dt = 10 s crosses 1e150 m at step 10.
#[test]
fn a_position_that_diverges_first_stops_the_run_at_that_step() {
    let methods = [
        EULER,
        CROMER,
        VERLET,
        VERLET.predicting(VelocityPrediction::TwoPoint),
        VERLET.compensated(),
        VERLET_EULER_START,
        Integrator::RungeKutta4,
        Integrator::Yoshida4,
    ];
    let mut run = Run::new(free_fall([1e148, 3e147]).scene::<2>(), &methods, 10.0);
    run.advance(100);
    for lane in &run.lanes {
        let stone = &lane.state;
        assert_eq!(lane.diverged_at, Some(10), "{}", lane.integrator);
        assert!(stone.velocity()[0].x.abs() < 1e150, "{}", lane.integrator);
    }
}

/// Kahan's compensated sums carry the dt² line down to dt = 1e-7, where plain sums leave it.
#[test]
fn compensated_verlet_keeps_the_order_at_tiny_dt() {
    let (omega, dt, steps) = (2.0_f64, 1e-7, 10_000_000_u64);
    let lesson = oscillator(1.0, omega * omega, 0.0, 1.0, 0.0);
    let error = |compensated: bool| {
        let verlet = if compensated {
            VERLET.compensated()
        } else {
            VERLET
        };
        let mut run = Run::new(lesson.scene::<1>(), &[verlet], dt);
        for _ in 0..steps {
            run.step();
        }
        (run.lanes[0].state.position()[1].x - (omega * run.time(steps)).cos()).abs()
    };
    let (plain, compensated) = (error(false), error(true));
    // The truncation error of Verlet here is ω³·dt²·t/24·… ≈ 3e-15.
    assert!(compensated < 1e-14, "compensated {compensated:e}");
    assert!(
        plain > 10.0 * compensated,
        "plain {plain:e} vs compensated {compensated:e}"
    );
}

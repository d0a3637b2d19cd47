//! The methods for stiff scenes: backward Euler's damping factor, the midpoint rule's kept
//! energy and closed ledger, the orders, and stability at any dt where explicit methods break.

use crate::common::{exact_error_after, lesson, order_from, oscillator, oscillator_text, run_1d};
use ruch::core::{Integrator, Work};

const IMPLICIT_EULER: Integrator = Integrator::ImplicitEuler;
const MIDPOINT: Integrator = Integrator::ImplicitMidpoint;
const XPBD: Integrator = Integrator::XPBD;

/// The oscillator of `common::oscillator` with ω = 2 (m = 1, k = 4) from x = 1, v = 0.5.
fn undamped() -> ruch::lesson::Lesson {
    oscillator(1.0, 4.0, 0.0, 1.0, 0.5)
}

/// Backward Euler's step on an undamped oscillator is a rotation scaled by 1/√(1 + (ω·dt)²) in
/// the coordinates (ω·x, v): the energy falls by exactly 1/(1 + (ω·dt)²) every step, at a small dt
/// and far beyond every explicit limit.
#[test]
fn implicit_euler_damps_an_oscillator_by_its_factor() {
    let lesson = undamped();
    for omega_dt in [0.1, 1.0, 10.0] {
        let dt = omega_dt / 2.0;
        let steps = 30;
        let run = run_1d(&lesson, &[IMPLICIT_EULER], dt, steps);
        let start = run_1d(&lesson, &[IMPLICIT_EULER], dt, 0);
        let ratio = run.energy(&run.lanes[0]).total() / start.energy(&start.lanes[0]).total();
        let factor = (1.0 + omega_dt * omega_dt).powi(-(steps as i32));
        assert!(
            (ratio / factor - 1.0).abs() < 1e-9,
            "ω·dt = {omega_dt}: {ratio:e} against {factor:e}"
        );
    }
}

/// The midpoint rule keeps a linear oscillator's energy (a quadratic invariant) at any dt: over
/// 10⁶ steps at ω·dt = 10 it moves by roundoff only.
#[test]
fn implicit_midpoint_keeps_a_linear_oscillators_energy_at_any_dt() {
    let lesson = undamped();
    let mut run = run_1d(&lesson, &[MIDPOINT], 5.0, 0);
    let start = run.energy(&run.lanes[0]).total();
    let mut worst: f64 = 0.0;
    for _ in 0..1_000_000 {
        run.step();
        let e = run.energy(&run.lanes[0]).total();
        worst = worst.max((e / start - 1.0).abs());
    }
    assert!(run.lanes[0].diverged_at.is_none());
    assert!(worst < 1e-9, "energy moved by {worst:e}");
}

/// With damping, the midpoint rule's own quadrature of the dissipated power (at the midpoint)
/// closes the ledger to roundoff: E_{n+1} − E_n = −dt·c·v*² exactly on a linear oscillator.
#[test]
fn the_midpoint_ledger_closes_to_roundoff() {
    let lesson = oscillator(1.0, 4.0, 0.6, 1.0, 0.5);
    let mut run = run_1d(&lesson, &[MIDPOINT], 0.3, 0);
    let start = run.energy(&run.lanes[0]).conserved();
    for _ in 0..1000 {
        run.step();
        let e = run.energy(&run.lanes[0]);
        assert!(((e.conserved() - start) / start).abs() < 1e-12, "{e:?}");
    }
    assert!(run.energy(&run.lanes[0]).dissipated > 0.99 * start);
}

/// Backward Euler is first order and the midpoint rule second, with damping too; XPBD at a fixed
/// number of substeps is first order in dt (its substep tends to semi-implicit Euler's).
#[test]
fn the_orders_of_the_stiff_methods() {
    for (integrator, expected) in [(IMPLICIT_EULER, 1.0), (MIDPOINT, 2.0), (XPBD, 1.0)] {
        for damping in [0.0, 0.8] {
            let p = order_from(integrator, damping, 0.02, 5);
            assert!(
                (p - expected).abs() <= 0.05,
                "{integrator:?}, damping {damping}: order {p}"
            );
        }
    }
}

/// A drive at its own time: the midpoint rule sees F(t_n + dt/2) and stays second order.
#[test]
fn a_drive_keeps_the_midpoint_second_order() {
    let text = oscillator_text(1.0, 4.0, 0.0, 1.0, 0.5)
        + "[[drive]]\nbody = \"bob\"\namplitude = 0.7\nangular_frequency = 1.3\nphase = 0.4\n";
    let lesson = lesson(&text);
    let error = |dt| exact_error_after(&lesson, MIDPOINT, dt, 5.0);
    let p = (error(0.004) / error(0.002)).log2();
    assert!((p - 2.0).abs() <= 0.05, "order {p}");
}

/// A stiff chain at a game's dt (ω·dt ≈ 17 for one bead on one spring): every explicit method
/// overflows, the stiff ones run on (the midpoint's Newton iterations converge at every step), and
/// backward Euler's energy falls.
#[test]
fn a_stiff_chain_at_a_sixtieth_of_a_second() {
    let mut text = String::from(
        "[lesson]\nid = \"stiff\"\ntitle = \"stiff\"\nsummary = \"test\"\n[sim]\ndimensions = 2\n\
         dt = 0.0166666\ngravity = [0.0, -9.81]\n[[body]]\nname = \"b0\"\nfixed = true\n\
         position = [0.0, 0.0]\n",
    );
    for i in 1..=20 {
        text += &format!(
            "[[body]]\nname = \"b{i}\"\nmass = 0.01\nposition = [{:?}, 0.0]\n\
             [[spring]]\nbetween = [\"b{}\", \"b{i}\"]\nstiffness = 10000.0\nrest_length = 0.1\n",
            0.1 * f64::from(i),
            i - 1
        );
    }
    let lesson = lesson(&text);
    let methods = Integrator::EVERY;
    let steps = 120; // two seconds
    let mut run = ruch::run::Run::new(lesson.scene::<2>(), &methods, lesson.dt);
    let start: Vec<f64> = run.lanes.iter().map(|l| run.energy(l).total()).collect();
    for _ in 0..steps {
        run.step();
    }
    for (lane, e0) in run.lanes.iter().zip(&start) {
        let stiff = Integrator::STIFF.contains(&lane.integrator);
        assert_eq!(
            lane.diverged_at.is_none(),
            stiff,
            "{:?} at {:?}",
            lane.integrator,
            lane.diverged_at
        );
        if lane.integrator == IMPLICIT_EULER {
            let e = run.energy(lane).conserved();
            assert!(e < e0 - 1.0, "{:?}: {e} from {e0}", lane.integrator);
        }
    }
}

/// What a step costs is counted by the step: one assembly and one solve per backward Euler step,
/// one more of each per midpoint iteration, XPBD's substeps.
#[test]
fn the_work_of_a_step_is_counted() {
    let lesson = undamped();
    let run = run_1d(&lesson, &[IMPLICIT_EULER, MIDPOINT, XPBD], 0.01, 10);
    let work: Vec<Work> = run
        .lanes
        .iter()
        .map(|l| l.integrator.work(&l.state))
        .collect();
    assert_eq!(
        work[0],
        Work {
            force_evaluations: 10, // one a step, at its end
            assemblies: 10,
            solves: 10,
            sweeps: 0
        }
    );
    // The linear oscillator's first linearised solve is exact: the first iteration confirms it.
    assert_eq!((work[1].assemblies, work[1].solves), (20, 20));
    assert_eq!(work[1].force_evaluations, 20);
    assert_eq!(work[2].sweeps, 200);
    assert_eq!(work[2].force_evaluations, 210);
}

/// Under gravity XPBD rests where its projections leave the springs, stretched more than the
/// weight asks, so a trial from the scene's equilibrium stops where the linearised step does not
/// grow, and `ruch stability` says why that is no limit; without the load the two rests are one
/// and every dt tried is bounded.
#[test]
fn xpbd_measured_from_the_scenes_equilibrium_says_it_is_no_limit() {
    use ruch::stability::{Criterion, limits};
    let text = |gravity: f64| {
        format!(
            "[lesson]\nid = \"hang\"\ntitle = \"t\"\nsummary = \"s\"\n[sim]\ndimensions = 2\n\
             dt = 0.016666666666666666\ngravity = [0.0, {gravity:?}]\n\
             [[body]]\nname = \"hook\"\nfixed = true\nposition = [0.0, 0.0]\n\
             [[body]]\nname = \"tip\"\nmass = 0.01\nposition = [0.0, -0.3]\n\
             [[chain]]\nfrom = \"hook\"\nto = \"tip\"\ncount = 2\nmass = 0.01\nstiffness = 10000.0\n"
        )
    };
    let loaded = lesson(&text(-9.81));
    let [limit] = limits(&loaded, &[XPBD], Criterion::for_lesson(&loaded))[..] else {
        panic!("one limit")
    };
    assert!(limit.max_stable_dt.is_some());
    assert!(
        limit.growth_at_measured.is_some_and(|g| g <= 1.0),
        "{limit:?}"
    );
    let why = limit.disagreement(Criterion::for_lesson(&loaded)).unwrap();
    assert!(why.ends_with("this is not XPBD's limit"), "{why}");
    let free = lesson(&text(0.0));
    let [limit] = limits(&free, &[XPBD], Criterion::for_lesson(&free))[..] else {
        panic!("one limit")
    };
    assert_eq!(limit.max_stable_dt, None, "{limit:?}");
}

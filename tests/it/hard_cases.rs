//! Where each method breaks, found exactly, and scenes at the edge that must neither panic nor
//! produce NaN.

use crate::common::{lesson, oscillator, run_1d};
use ruch::core::VelocityPrediction;
use ruch::core::integrator::DIVERGED_BEYOND;
use ruch::core::{Integrator, VerletStart};
use ruch::lesson::Lesson;
use ruch::run::Run;
use ruch::scene::Scene;
use ruch::stability::{Criterion, Equilibrium, Theory, Trial, limits, oscillator_limit};

const EULER: Integrator = Integrator::Euler;
const CROMER: Integrator = Integrator::EulerCromer;
const VERLET: Integrator = Integrator::VERLET;

/// N equal masses on N + 1 springs between two fixed ends, in 1-D, springs of rest length `rest`
/// (0: linear; the spacing: an L > 0 chain at its rest state, nonlinear once a link flips).
fn chain_text(n: usize, rest: f64) -> Lesson {
    unequal_chain_text(&vec![0.2; n], &vec![50.0; n + 1], rest)
}

/// Masses `mass` on springs of stiffness `stiffness` (one more) between two fixed ends, in 1-D,
/// springs of rest length `rest`, as [`chain_text`].
fn unequal_chain_text(mass: &[f64], stiffness: &[f64], rest: f64) -> Lesson {
    let n = mass.len();
    assert_eq!(stiffness.len(), n + 1);
    let mut text = String::from(
        "[lesson]\nid = \"c\"\ntitle = \"t\"\nsummary = \"s\"\n[sim]\ndimensions = 1\ndt = 0.01\n",
    );
    for i in 0..n + 2 {
        let kind = if i == 0 || i == n + 1 {
            "fixed = true".to_owned()
        } else {
            format!("mass = {:?}", mass[i - 1])
        };
        text += &format!("[[body]]\nname = \"b{i}\"\n{kind}\nposition = [{i}.0]\n");
    }
    for (i, k) in stiffness.iter().enumerate() {
        text += &format!(
            "[[spring]]\nbetween = [\"b{i}\", \"b{}\"]\nstiffness = {k:?}\nrest_length = {rest:?}\n",
            i + 1
        );
    }
    lesson(&text)
}

/// The fastest angular frequency of a fixed–fixed 1-D chain: the largest ω² of K·x = ω²·M·x,
/// from the symmetric M^−½·K·M^−½.
fn fastest_omega(mass: &[f64], stiffness: &[f64]) -> f64 {
    let n = mass.len();
    let scaled = nalgebra::DMatrix::from_fn(n, n, |i, j| {
        let k = match i.abs_diff(j) {
            0 => stiffness[i] + stiffness[i + 1],
            1 => -stiffness[i.max(j)],
            _ => 0.0,
        };
        k / (mass[i] * mass[j]).sqrt()
    });
    scaled.symmetric_eigenvalues().max().sqrt()
}

/// How long the run at 0.99× a limit lasts, in trials of the lesson's criterion: one in every
/// `cargo test`, ten in the long tier (`long_tier`, which `.ci/run` runs).
const QUICK: u64 = 1;
const LONG: u64 = 10;

/// Linear theory's limit for `integrator` on `scene`, searched from the lesson's `dt` as
/// [`limits`] does, and the measured limit agrees with it to 1 %: the trial [`limits`] runs
/// stays bounded at 0.99× it over `trials` times the criterion's steps, and does not at 1.01× it
/// — unless, for Euler, the linearised step grows there by so little that the deviation's
/// energy could not pass the bound within a trial even from a nudge all in the growing mode
/// (jelly-cube's swing at ζ = 2.8·10⁻⁷: `ruch stability`'s note says so, and its measured column
/// is named for what it is, bounded N steps). Two trials where a search would run some thirty,
/// to the same end.
fn assert_breaks_at_theory<const D: usize>(
    what: &str,
    scene: &Scene<D>,
    dt: f64,
    integrator: Integrator,
    criterion: Criterion,
    trials: u64,
) -> f64 {
    let equilibrium = Equilibrium::of(scene).unwrap_or_else(|| panic!("{what}: no equilibrium"));
    let theory = equilibrium.theory(scene, integrator, dt);
    let limit = theory
        .dt()
        .filter(|&dt| dt > 0.0)
        .unwrap_or_else(|| panic!("{what}, {integrator:?}: {theory:?}"));
    let trial = Trial::new(scene, &equilibrium);
    let long = Criterion {
        steps: trials * criterion.steps,
        ..criterion
    };
    assert!(
        trial.is_bounded(integrator, 0.99 * limit, long),
        "{what}, {integrator:?}: unbounded at 0.99 × {limit} over {trials} trials"
    );
    if trial.is_bounded(integrator, 1.01 * limit, criterion) {
        let growth = equilibrium
            .spectral_radius(scene, integrator, 1.01 * limit)
            .unwrap();
        let energy = growth.powf(2.0 * criterion.steps as f64);
        assert!(
            integrator == EULER && growth > 1.0 && energy < criterion.bound,
            "{what}, {integrator:?}: bounded at 1.01 × {limit}, growing by {growth} per step"
        );
    }
    limit
}

/// Every method on `scene` against linear theory (see [`assert_breaks_at_theory`]); Euler where a
/// mode is undamped is never stable, and no measured run can agree with that.
fn assert_every_method_breaks_at_theory<const D: usize>(
    what: &str,
    scene: &Scene<D>,
    dt: f64,
    criterion: Criterion,
    trials: u64,
) {
    let equilibrium = Equilibrium::of(scene).unwrap_or_else(|| panic!("{what}: no equilibrium"));
    for integrator in Integrator::EXPLICIT {
        if equilibrium.theory(scene, integrator, dt) == Theory::Never {
            assert_eq!(integrator, EULER, "{what}: only Euler is never stable");
            continue;
        }
        assert_breaks_at_theory(what, scene, dt, integrator, criterion, trials);
    }
}

/// [`assert_breaks_at_theory`] on a 1-D lesson under its own criterion.
fn assert_limit_holds(lesson: &Lesson, integrator: Integrator, trials: u64) -> f64 {
    let criterion = Criterion::for_lesson(lesson);
    let scene = lesson.scene::<1>();
    assert_breaks_at_theory(&lesson.id, &scene, lesson.dt, integrator, criterion, trials)
}

fn the_fixed_fixed_chain_breaks_exactly_at_two_over_omega_max(trials: u64) {
    let omega_max = 2.0 * (50.0_f64 / 0.2).sqrt() * (10.0 * std::f64::consts::PI / 22.0).sin();
    let dt_c = 2.0 / omega_max;
    for rest in [0.0, 1.0] {
        let chain = chain_text(10, rest);
        for integrator in [CROMER, VERLET] {
            let theory = assert_limit_holds(&chain, integrator, trials);
            assert!(
                (theory / dt_c - 1.0).abs() < 1e-6,
                "L = {rest}, {integrator:?}: {theory} vs {dt_c}"
            );
        }
        let scene = chain.scene::<1>();
        let euler = Equilibrium::of(&scene)
            .unwrap()
            .theory(&scene, EULER, chain.dt);
        assert_eq!(euler, Theory::Never, "undamped, Euler has no stable dt");
    }
}

fn damped_limits_are_found_within_one_percent(trials: u64) {
    let lesson = ruch::lesson::builtin("damped-oscillator").unwrap();
    let (omega, zeta): (f64, f64) = (2.0, 0.05);
    for integrator in [
        EULER,
        CROMER,
        VERLET,
        VERLET.predicting(VelocityPrediction::TwoPoint),
    ] {
        let theory = assert_limit_holds(&lesson, integrator, trials);
        let closed = oscillator_limit(integrator, omega, zeta).unwrap();
        assert!(
            (theory / closed - 1.0).abs() < 1e-6,
            "{integrator:?}: {theory} vs {closed}"
        );
    }
}

/// The fourth-order methods' limits on the damped oscillator (ζ = 0.05), measured, agree with
/// linear theory, and theory with an independent Python computation: ω·dt = 2.9097996855 (RK4)
/// and 1.6365943783 (Yoshida). The undamped ones are the unit tests of `stability::theory`.
fn fourth_order_limits_are_found_within_one_percent(trials: u64) {
    let omega = 2.0;
    let lesson = ruch::lesson::builtin("damped-oscillator").unwrap();
    for (integrator, expected) in [
        (Integrator::RungeKutta4, 2.9097996855),
        (Integrator::Yoshida4, 1.6365943783),
    ] {
        let theory = assert_limit_holds(&lesson, integrator, trials);
        assert!(
            (theory * omega / expected - 1.0).abs() < 1e-6,
            "{integrator:?}: ω·dt = {}",
            theory * omega
        );
    }
}

/// Critical and heavy damping: Euler's limit leaves 2ζ/ω for 2/(ω(ζ + √(ζ² − 1))), and the
/// measured limits follow every branch.
fn critically_and_over_damped_limits_are_measured_too(trials: u64) {
    let omega: f64 = 2.0;
    for zeta in [1.0, 3.0] {
        let lesson = oscillator(1.0, omega * omega, 2.0 * zeta * omega, 1.0, 0.0);
        let euler = 2.0 / (omega * (zeta + (zeta * zeta - 1.0).sqrt()));
        assert!((oscillator_limit(EULER, omega, zeta).unwrap() / euler - 1.0).abs() < 1e-12);
        for integrator in [EULER, CROMER, VERLET] {
            let theory = assert_limit_holds(&lesson, integrator, trials);
            let closed = oscillator_limit(integrator, omega, zeta).unwrap();
            assert!(
                (theory / closed - 1.0).abs() < 1e-6,
                "ζ = {zeta}, {integrator:?}: {theory} vs {closed}"
            );
        }
    }
}

/// A built-in lesson: the measured limits of every method agree with linear theory to 1 % (see
/// [`assert_every_method_breaks_at_theory`]); free fall and an orbit have no equilibrium to be
/// stable about. A drive is left out, as `stability` leaves it out.
fn breaks_where_its_linearised_step_says(id: &str, trials: u64) {
    let lesson = ruch::lesson::builtin(id).unwrap();
    let criterion = Criterion::for_lesson(&lesson);
    ruch::with_dimension!(lesson.dimensions, D => {
        let scene = lesson.scene::<D>();
        let scene = ruch::scene::Scene {
            forces: scene.forces.autonomous(),
            ..scene
        };
        if Equilibrium::of(&scene).is_none() {
            // Free fall has nothing to rest on; an orbit never rests, and theory says why.
            let theory = ruch::stability::Analysis::of(&scene).theory(VERLET, lesson.dt);
            match id {
                // A ball on a floor falls freely to linear theory, which leaves the floor out;
                // balls that only collide feel no force at all.
                // A falling goo square likewise.
                "free-fall" | "bouncing-ball" | "newtons-cradle" | "goo-drop" => {
                    assert_eq!(theory, ruch::stability::Theory::NoEquilibrium)
                }
                "kepler" => assert_eq!(theory, ruch::stability::Theory::Gravitation),
                _ => panic!("{id} has no equilibrium"),
            }
            return;
        }
        assert_every_method_breaks_at_theory(id, &scene, lesson.dt, criterion, trials);
    });
}

/// A 2-D net of beads of unequal masses, three wide and two deep under a middle bead, hanging from
/// two corners: springs along its rows and columns and across its squares, at their rest lengths
/// before gravity, lightly damped (every mode stretches a spring, so Euler has a limit).
fn net() -> Lesson {
    let mut text = String::from(
        "[lesson]\nid = \"net\"\ntitle = \"t\"\nsummary = \"s\"\n[sim]\ndimensions = 2\n\
         dt = 0.005\ngravity = [0.0, -9.81]\n",
    );
    let mut at = vec![];
    for row in 0..3 {
        for column in 0..3 {
            let name = format!("n{row}{column}");
            let kind = match (row, column) {
                (0, 0) | (0, 2) => "fixed = true".to_owned(),
                _ => format!("mass = {:?}", 0.05 + 0.01 * (row * 3 + column) as f64),
            };
            let position = [column as f64, -(row as f64)];
            text += &format!("[[body]]\nname = \"{name}\"\n{kind}\nposition = {position:?}\n");
            at.push((name, position));
        }
    }
    let index = |row: usize, column: usize| row * 3 + column;
    for row in 0..3 {
        for column in 0..3 {
            let neighbours = [(0, 1), (1, 0), (1, 1), (1, -1)];
            for (dr, dc) in neighbours {
                let (r, c) = (row + dr, column as i64 + dc);
                if r > 2 || !(0..3).contains(&c) {
                    continue;
                }
                let (a, b) = (&at[index(row, column)], &at[index(r, c as usize)]);
                let length = ((a.1[0] - b.1[0]).powi(2) + (a.1[1] - b.1[1]).powi(2)).sqrt();
                text += &format!(
                    "[[spring]]\nbetween = [\"{}\", \"{}\"]\nstiffness = 80.0\n\
                     rest_length = {length:?}\ndamping = 0.02\n",
                    a.0, b.0
                );
            }
        }
    }
    lesson(&text)
}

/// The scenes of issue #21 beside the built-in lessons: an undamped oscillator, a 1-D chain of
/// unequal masses and stiffnesses, a 2-D hanging net (Euler's limit 0.237 ms, Euler-Cromer's
/// 28.5 ms); every method against linear theory.
fn written_scenes_break_where_their_linearised_step_says(trials: u64) {
    let mass = [0.3, 0.1, 0.25, 0.15, 0.2, 0.05, 0.4];
    let stiffness = [50.0, 30.0, 80.0, 40.0, 60.0, 20.0, 70.0, 45.0];
    for (what, lesson) in [
        ("undamped oscillator", oscillator(1.0, 4.0, 0.0, 1.0, 0.0)),
        ("unequal chain", unequal_chain_text(&mass, &stiffness, 1.0)),
        ("net", net()),
    ] {
        let criterion = Criterion::for_lesson(&lesson);
        ruch::with_dimension!(lesson.dimensions, D => {
            let scene = lesson.scene::<D>();
            assert_every_method_breaks_at_theory(what, &scene, lesson.dt, criterion, trials);
        });
    }
}

/// Each test of a limit twice: in every `cargo test` with the run at 0.99× the limit one trial
/// long, and in `long_tier` (ignored; `.ci/run` runs it) ten trials long. After the `;`, one test
/// per built-in lesson, so that the harness spreads them over the cores.
macro_rules! limit_tests {
    ($($name:ident => $test:expr,)* ; $($lesson:ident => $id:literal,)*) => {
        limit_tests!(@tiers
            $($name => $test,)*
            $($lesson => |trials| breaks_where_its_linearised_step_says($id, trials),)*
        );
        #[test]
        fn every_builtin_lesson_has_its_limit_test() {
            let tested = [$($id),*];
            for (id, _) in ruch::lesson::BUILTIN {
                assert!(tested.contains(id), "{id} has no limit test");
            }
        }
    };
    (@tiers $($name:ident => $test:expr,)*) => {
        $(#[test]
        fn $name() {
            ($test)(QUICK);
        })*
        mod long_tier {
            use super::*;
            $(#[test]
            #[ignore = "long tier: .ci/run runs it"]
            fn $name() {
                ($test)(LONG);
            })*
        }
    };
}

limit_tests! {
    fixed_fixed_chain => the_fixed_fixed_chain_breaks_exactly_at_two_over_omega_max,
    damped_limits => damped_limits_are_found_within_one_percent,
    fourth_order_limits => fourth_order_limits_are_found_within_one_percent,
    critically_and_over_damped_limits => critically_and_over_damped_limits_are_measured_too,
    written_scenes_limits => written_scenes_break_where_their_linearised_step_says,
    ;
    free_fall_limits => "free-fall",
    oscillator_limits => "oscillator",
    spring_chain_limits => "spring-chain",
    damped_oscillator_limits => "damped-oscillator",
    stability_limit_limits => "stability-limit",
    elastic_pendulum_limits => "elastic-pendulum",
    braid_limits => "braid",
    goo_bridge_limits => "goo-bridge",
    jelly_cube_limits => "jelly-cube",
    kepler_limits => "kepler",
    resonance_limits => "resonance",
    stiff_rope_limits => "stiff-rope",
    bouncing_ball_limits => "bouncing-ball",
    newtons_cradle_limits => "newtons-cradle",
    goo_drop_limits => "goo-drop",
}

/// Undamped, a symplectic method's energy δ below its limit swings up to about 1/δ times its start
/// and back, every beat: the trial tells that from growth, so the measured limits of Euler-Cromer,
/// Verlet and Yoshida 4 are the closed form's to the search's resolution (10⁻⁶ relative, below it)
/// on an oscillator and on a 1-D chain of unequal masses and stiffnesses. A bound alone (10⁴ × the
/// start at any step) found Euler-Cromer's 10⁻⁴ and Yoshida's 3·10⁻⁵ low.
#[test]
fn undamped_symplectic_limits_are_measured_to_the_search_resolution() {
    let mass = [0.3, 0.1, 0.25, 0.15, 0.2, 0.05, 0.4];
    let stiffness = [50.0, 30.0, 80.0, 40.0, 60.0, 20.0, 70.0, 45.0];
    let scenes = [
        ("oscillator", oscillator(1.0, 4.0, 0.0, 1.0, 0.0), 2.0),
        (
            "unequal chain",
            unequal_chain_text(&mass, &stiffness, 1.0),
            fastest_omega(&mass, &stiffness),
        ),
    ];
    for (what, lesson, omega_max) in &scenes {
        let methods = [CROMER, VERLET, Integrator::Yoshida4];
        for limit in limits(lesson, &methods, Criterion::for_lesson(lesson)) {
            let closed = oscillator_limit(limit.integrator, *omega_max, 0.0).unwrap();
            let below = 1.0 - limit.max_stable_dt.unwrap() / closed;
            assert!(
                (-1e-9..=1.000_001e-6).contains(&below),
                "{what}, {:?}: measured {:?}, closed form {closed}",
                limit.integrator,
                limit.max_stable_dt
            );
        }
    }
}

/// At ω·dt = 2 exactly the amplification matrix is a Jordan block (linear growth); 2 itself
/// rounds, so test on either side: bounded by x₀ at 1.999, growing at exactly |λ| per step at 2.001.
#[test]
fn verlet_on_either_side_of_omega_dt_2() {
    let omega: f64 = 3.0;
    let lesson = oscillator(1.0, omega * omega, 0.0, 1.0, 0.0);
    let mut run = run_1d(&lesson, &[VERLET], 1.999 / omega, 0);
    let mut largest: f64 = 0.0;
    for _ in 0..100_000 {
        run.step();
        largest = largest.max(run.lanes[0].state.position()[1].x.abs());
    }
    assert!(
        largest <= 1.0 + 1e-9,
        "from rest Verlet never passes x₀: {largest}"
    );

    let p: f64 = 2.001;
    let half_trace = (2.0 - p * p) / 2.0;
    let growth = -half_trace + (half_trace * half_trace - 1.0).sqrt(); // |λ| of the growing root
    let mut run = run_1d(&lesson, &[VERLET], p / omega, 0);
    let log_x = |run: &Run<1>| run.lanes[0].state.position()[1].x.abs().ln();
    for _ in 0..2_000 {
        run.step();
    }
    let early = log_x(&run);
    for _ in 0..2_000 {
        run.step();
    }
    let rate = (log_x(&run) - early) / 2_000.0;
    assert!(
        (rate / growth.ln() - 1.0).abs() < 1e-3,
        "growth per step e^{rate} vs {growth}"
    );
}

#[test]
fn ten_million_verlet_steps_keep_the_energy_bound_without_drift() {
    let (omega, dt) = (2.0, 0.05);
    let q = (omega * dt) * (omega * dt) / 4.0;
    let mut run = run_1d(
        &oscillator(1.0, omega * omega, 0.0, 1.0, 0.0),
        &[VERLET],
        dt,
        0,
    );
    let e0 = run.energy(&run.lanes[0]).total();
    // The worst error of the first and of the last million steps: equal if nothing drifts.
    let (mut first, mut last) = (0.0_f64, 0.0_f64);
    let window = 1_000_000;
    for n in 0..10_000_000 {
        run.step();
        let error = (run.energy(&run.lanes[0]).total() / e0 - 1.0).abs();
        if n < window {
            first = first.max(error);
        } else if n >= 10_000_000 - window {
            last = last.max(error);
        }
    }
    assert!(
        first.max(last) <= q * (1.0 + 1e-9),
        "worst {} vs (ω·dt)²/4 = {q}",
        first.max(last)
    );
    assert!(
        (last - first).abs() < 1e-9 * q,
        "the envelope drifted from {first} to {last}"
    );
}

#[test]
fn euler_cromer_stays_inside_its_modified_energy_bound() {
    let (omega, dt) = (2.0, 0.3);
    let p: f64 = omega * dt;
    let (low, high) = (-(p / 2.0) / (1.0 + p / 2.0), (p / 2.0) / (1.0 - p / 2.0));
    let mut run = run_1d(
        &oscillator(1.0, omega * omega, 0.0, 1.0, 0.0),
        &[CROMER],
        dt,
        0,
    );
    let e0 = run.energy(&run.lanes[0]).total();
    let (mut lowest, mut highest) = (0.0_f64, 0.0_f64);
    for _ in 0..1_000_000 {
        run.step();
        let error = run.energy(&run.lanes[0]).total() / e0 - 1.0;
        (lowest, highest) = (lowest.min(error), highest.max(error));
    }
    let roundoff = 1e-10;
    assert!(
        lowest >= low - roundoff && highest <= high + roundoff,
        "[{lowest}, {highest}] vs [{low}, {high}]"
    );
    assert!(
        highest > 0.9 * high,
        "the bound is nearly reached: {highest} of {high}"
    );
}

/// After `steps` steps of `run`: a running lane has taken them all, its state is finite and below
/// [`DIVERGED_BEYOND`] and its energy finite; a diverged lane stopped at the step it diverged.
fn finite_or_diverged<const D: usize>(run: &Run<D>, steps: u64) {
    for lane in &run.lanes {
        let (name, state) = (lane.integrator.name(), &lane.state);
        match lane.diverged_at {
            None => {
                assert_eq!(state.step(), steps, "{name} took every step");
                assert!(
                    state
                        .position()
                        .iter()
                        .chain(state.velocity())
                        .all(|x| x.iter().all(|c| c.is_finite() && c.abs() < DIVERGED_BEYOND)),
                    "{name} is running, so its state is tame"
                );
                let energy = run.energy(lane).total();
                assert!(energy.is_finite(), "{name}: energy {energy}");
            }
            Some(at) => {
                assert_eq!(at, state.step(), "{name} stops at the step it diverged");
                assert!(
                    (1..=steps).contains(&at),
                    "{name} diverged at {at} of {steps}"
                );
            }
        }
    }
}

const HEADER: &str =
    "[lesson]\nid = \"e\"\ntitle = \"t\"\nsummary = \"s\"\n[sim]\ndimensions = 2\n";

#[test]
fn a_mass_ratio_of_a_million_between_neighbours() {
    let mut text = format!("{HEADER}dt = 1e-4\ngravity = [0.0, -9.81]\n");
    text += "[[body]]\nname = \"top\"\nfixed = true\nposition = [0, 0]\n";
    for i in 1..=6 {
        let m = if i % 2 == 0 { 1e-6 } else { 1.0 };
        text += &format!("[[body]]\nname = \"b{i}\"\nmass = {m:e}\nposition = [0, -{i}]\n");
    }
    for i in 1..=6 {
        let a = if i == 1 {
            "top".to_owned()
        } else {
            format!("b{}", i - 1)
        };
        text += &format!("[[spring]]\nbetween = [\"{a}\", \"b{i}\"]\nstiffness = 100\n");
    }
    let lesson = lesson(&text);
    let mut run = Run::new(
        lesson.scene::<2>(),
        &Integrator::all(VerletStart::Taylor),
        lesson.dt,
    );
    for _ in 0..20_000 {
        run.step();
    }
    finite_or_diverged(&run, 20_000);
    // ω of a 1e-6 kg bead between 100 N/m springs is 1.4e4 rad/s: ω·dt = 1.4 < 2, so the symplectic
    // pair survive and undamped Euler does not.
    assert!(run.lanes[1].is_running() && run.lanes[2].is_running());
    assert!(run.lanes[0].diverged_at.is_some());
}

#[test]
fn zero_length_springs_between_coincident_bodies() {
    let text = format!(
        "{HEADER}dt = 0.01\n[[body]]\nname = \"a\"\nmass = 1\nposition = [0, 0]\n[[body]]\nname = \"b\"\nmass = 1\n\
         position = [0, 0]\nvelocity = [1, 0]\n[[spring]]\nbetween = [\"a\", \"b\"]\nstiffness = 10\nrest_length = 0.5\n\
         damping = 1\n[[spring]]\nbetween = [\"a\", \"b\"]\nstiffness = 10\ndamping = 1\n"
    );
    let lesson = lesson(&text);
    let mut run = Run::new(
        lesson.scene::<2>(),
        &Integrator::all(VerletStart::Taylor),
        lesson.dt,
    );
    for _ in 0..1000 {
        run.step();
    }
    finite_or_diverged(&run, 1000);
    assert!(run.lanes.iter().all(|l| l.is_running()));
}

#[test]
fn very_heavy_damping_is_reported_as_divergence_where_it_diverges() {
    // c/m = 1e6 at dt = 1e-3: explicit damping is stable only for dt ≤ 2m/c = 2e-6.
    let lesson = oscillator(1.0, 4.0, 1e6, 1.0, 0.0);
    let run = run_1d(&lesson, &Integrator::all(VerletStart::Taylor), 1e-3, 2000);
    finite_or_diverged(&run, 2000);
    assert!(
        run.lanes.iter().all(|l| l.diverged_at.is_some()),
        "every explicit method diverges"
    );
    let run = run_1d(&lesson, &Integrator::all(VerletStart::Taylor), 1e-7, 2000);
    assert!(
        run.lanes.iter().all(|l| l.is_running()),
        "and none does at dt = 1e-7"
    );
    finite_or_diverged(&run, 2000);
}

#[test]
fn a_million_bodies_and_a_nanosecond_step() {
    let text = format!(
        "{HEADER}dt = 1e-9\ngravity = [0.0, -9.81]\n[[body]]\nname = \"l\"\nfixed = true\nposition = [0, 0]\n\
         [[body]]\nname = \"r\"\nfixed = true\nposition = [1000, 0]\n[[chain]]\nfrom = \"l\"\nto = \"r\"\ncount = 999998\n\
         mass = 0.001\nstiffness = 100\ndamping = 0.1\n"
    );
    let lesson = lesson(&text);
    assert_eq!(lesson.bodies.len(), 1_000_000);
    let mut run = Run::new(
        lesson.scene::<2>(),
        &Integrator::all(VerletStart::Taylor),
        lesson.dt,
    );
    for _ in 0..3 {
        run.step();
    }
    finite_or_diverged(&run, 3);
    assert!(run.lanes.iter().all(|l| l.is_running()));
}

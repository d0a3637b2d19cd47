//! The report's numbers: orders, stable limits and formats, from sweeps measured without the
//! timing repeats (time is measured in reports, never asserted in tests).

use ruch::core::{Integrator, VerletStart};
use ruch::lesson::{SceneOverride, builtin};
use ruch::report::{
    self, LessonReport, Progress, ROUNDOFF, Reference, Timing, VERDICT_TARGETS, format,
};

fn sweep(id: &str, duration: Option<f64>) -> LessonReport {
    report::sweep(
        &builtin(id).unwrap(),
        SceneOverride::default(),
        &Integrator::with_references(VerletStart::Taylor),
        duration,
        Timing { min_seconds: 0.0 },
        &mut |_| true,
    )
    .unwrap()
}

fn order(report: &LessonReport, integrator: &str) -> Option<f64> {
    report
        .orders
        .iter()
        .find(|o| o.integrator.name() == integrator)
        .unwrap()
        .order
}

#[test]
fn oscillator_orders_and_energy_bound() {
    let r = sweep("oscillator", None);
    assert_eq!(r.reference, Reference::Exact);
    // Eight rows from dt = 0.1 s, then halvings for the verdict while the energy error is above
    // the tightest target: Verlet's is (ω·dt)²/4 = dt², below 1e-9 from dt = 2.44e-5 s (13 rows).
    let verlet: Vec<_> = r
        .rows
        .iter()
        .filter(|row| row.integrator.name() == "verlet")
        .collect();
    assert_eq!(verlet.len(), 13);
    assert!(verlet[11].energy_error.unwrap() > 1e-9 && verlet[12].energy_error.unwrap() <= 1e-9);
    for (integrator, expected) in [
        ("euler", 1.0),
        ("euler-cromer", 1.0),
        ("verlet", 2.0),
        ("rk4", 4.0),
        ("yoshida4", 4.0),
    ] {
        let p = order(&r, integrator).unwrap();
        assert!((p - expected).abs() < 0.15, "{integrator}: {p}");
    }
    // Verlet from rest never loses more than (ω·dt)²/4 of its energy, and reaches that bound.
    let top = r
        .rows
        .iter()
        .find(|row| row.integrator.name() == "verlet")
        .unwrap();
    let bound = (2.0 * top.dt).powi(2) / 4.0;
    let e = top.energy_error.unwrap();
    assert!(e <= bound && e > 0.99 * bound, "{e} vs {bound}");
    // Euler's energy grows at every dt but stays representable: a large error, no overflow, and
    // the stability column (linear theory) says never stable.
    let euler: Vec<_> = r
        .rows
        .iter()
        .filter(|row| row.integrator.name() == "euler")
        .collect();
    assert!(euler.iter().all(|row| !row.overflowed));
    let orders = |name: &str| {
        r.orders
            .iter()
            .find(|o| o.integrator.name() == name)
            .unwrap()
    };
    assert_eq!(orders("euler").max_stable_dt, Some(0.0));
    // Every method reaches 1e-3, Euler by halvings beyond the sweep (its error is about 80·dt);
    // at 1e-9 RK4 is cheapest, and the first-order methods run out of budget.
    let [loose, _, tight] = &r.verdicts[..] else {
        panic!("{:?}", r.verdicts)
    };
    assert_eq!(r.verdicts.len(), VERDICT_TARGETS.len());
    assert!(loose.contains("Euler 1,638,400 (dt = 1.22e-5 s"), "{loose}");
    assert!(
        tight.starts_with("energy error ≤ 1e-9 over 20 s: cheapest RK4 12,800 force evaluations"),
        "{tight}"
    );
    assert!(
        tight.contains(
            "Euler, Euler-Cromer: not reached down to dt = 6.10e-6 s (the budget: 10,000,000 \
             body-steps)"
        ),
        "{tight}"
    );
}

#[test]
fn verlet_is_exact_on_free_fall() {
    let r = sweep("free-fall", None);
    assert_eq!(order(&r, "verlet"), None);
    assert!(
        r.rows
            .iter()
            .filter(|row| row.integrator.name() == "verlet")
            .all(|row| row.position_error.unwrap() <= ROUNDOFF)
    );
    assert!((order(&r, "euler").unwrap() - 1.0).abs() < 0.02);
}

#[test]
fn the_chain_is_measured_against_a_fine_rk4_run() {
    let r = sweep("spring-chain", None);
    let coarsest = r.rows.iter().map(|row| row.dt).fold(0.0, f64::max);
    assert_eq!(
        r.reference,
        Reference::RungeKutta4 {
            dt: coarsest / 128.0 / 8.0
        }
    );
    // The rope's least damped mode (ζ ≈ 1e-6) leaves explicit Euler stable only below 6e-8 s.
    let euler = r
        .orders
        .iter()
        .find(|o| o.integrator.name() == "euler")
        .unwrap();
    assert!(
        euler.max_stable_dt.unwrap() < 5e-4,
        "{:?}",
        euler.max_stable_dt
    );
    let verlet = r
        .orders
        .iter()
        .find(|o| o.integrator.name() == "verlet")
        .unwrap();
    // Linear theory about the hanging rope: 14.9 ms (15.4 ms under Euler-Cromer).
    assert!((verlet.max_stable_dt.unwrap() / 0.0148958 - 1.0).abs() < 1e-4);
    assert!(
        (verlet.order.unwrap() - 2.0).abs() < 0.15,
        "{:?}",
        verlet.order
    );
}

/// A progress bar shows the whole of the work from its first frame: the first call already
/// counts every planned row, the reference run of a lesson without an exact solution included;
/// the halvings a verdict asks for later only add to it.
#[test]
fn the_progress_counts_the_planned_rows_from_the_first_call() {
    let methods = Integrator::all(VerletStart::Taylor);
    for (id, reference) in [("oscillator", 0), ("elastic-pendulum", 1)] {
        let lesson = builtin(id).unwrap();
        let rows = methods.len() * 8 + reference;
        assert_eq!(report::planned_rows(&lesson, &methods), rows, "{id}");
        let mut heard = Vec::new();
        report::sweep(
            &lesson,
            SceneOverride::default(),
            &methods,
            Some(1.0),
            Timing { min_seconds: 0.0 },
            &mut |p| {
                heard.push(p);
                true
            },
        )
        .unwrap();
        assert_eq!(
            heard.first(),
            Some(&Progress {
                done: 0,
                total: rows
            }),
            "{id}"
        );
        let last = heard.last().unwrap();
        assert!(
            last.done == last.total && last.total >= rows,
            "{id}: {last:?}"
        );
        assert!(heard.windows(2).all(|w| w[1].total >= w[0].total), "{id}");
    }
}

#[test]
fn csv_and_json_carry_the_rows_exactly() {
    let reports = [sweep("free-fall", None)];
    let mut csv = Vec::new();
    format::csv(&reports, &mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "lesson,integrator,dt,steps,seconds,ns_per_step,position_error,energy_error,overflowed,median_seconds,timed_runs,force_evaluations"
        )
    );
    assert_eq!(lines.count(), reports[0].rows.len());
    let mut json = Vec::new();
    format::json(&reports, &mut json).unwrap();
    let doc: serde_json::Value = serde_json::from_slice(&json).unwrap();
    let row = &doc["rows"][0];
    let keys = |v: &serde_json::Value| {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    let mut expected: Vec<&str> = format::CSV_HEADER.split(',').collect();
    expected.sort();
    assert_eq!(keys(row), expected);
    assert_eq!(
        keys(&doc["orders"][0]),
        ["integrator", "lesson", "max_stable_dt", "order", "pairwise"]
    );
    assert_eq!(
        doc["verdicts"].as_array().unwrap().len(),
        VERDICT_TARGETS.len()
    );
    assert_eq!(doc["references"][0]["against"], "exact");
}

#[test]
fn the_plot_is_an_svg_with_a_line_per_integrator() {
    let svg = report::plot::svg(&[sweep("oscillator", Some(2.0))]).unwrap();
    assert!(svg.starts_with("<svg"));
    for label in [
        "Euler (order",
        "Euler-Cromer (order",
        "Verlet (order",
        "RK4 (order",
        "Yoshida 4 (order",
    ] {
        assert!(svg.contains(label), "{label}");
    }
}

#[test]
fn the_tiny_dt_sweep_shows_what_compensation_buys() {
    let rows = report::roundoff(&builtin("oscillator").unwrap(), Timing { min_seconds: 0.0 });
    assert_eq!(rows.len(), 10);
    let finest: Vec<_> = rows.iter().filter(|r| r.dt < 2e-7).collect();
    let (plain, compensated) = (finest[0], finest[1]);
    assert_eq!(
        (plain.integrator.name(), compensated.integrator.name()),
        ("verlet", "verlet-compensated")
    );
    let (p, c) = (
        plain.position_error.unwrap(),
        compensated.position_error.unwrap(),
    );
    assert!(c < 1e-14 && p > 10.0 * c, "plain {p:e}, compensated {c:e}");
    assert!(
        report::roundoff(
            &builtin("spring-chain").unwrap(),
            Timing { min_seconds: 0.0 }
        )
        .is_empty()
    );
}

/// The long run at ω·dt = 0.1 over 10³ periods against an independent Python computation (own
/// integrators, own one-step matrices): the numerical frequencies, RK4's phase lag and energy
/// loss, Yoshida's bounded energy band.
#[test]
fn the_long_run_measures_what_theory_says() {
    let lesson = builtin("oscillator").unwrap();
    let methods = Integrator::with_references(VerletStart::Taylor);
    let long = report::long_run(&lesson, &methods, 1e3).unwrap();
    let (omega, dt) = (long.omega, long.dt);
    let y = omega * dt;
    assert_eq!(y, 0.1);
    let frequency = |name: &str| {
        long.frequencies
            .iter()
            .find(|f| f.integrator.name() == name)
            .unwrap()
    };
    let symplectic = (2.0 / dt) * (y / 2.0).asin();
    let rk4 = (y - y.powi(3) / 6.0).atan2(1.0 - y * y / 2.0 + y.powi(4) / 24.0) / dt;
    for (name, expected) in [
        ("euler", y.atan() / dt),
        ("euler-cromer", symplectic),
        ("verlet", symplectic),
        ("rk4", rk4),
        ("yoshida4", omega * (1.0 - 6.6253425963e-6)),
    ] {
        let f = frequency(name);
        let theory = f.theory.unwrap();
        assert!(
            (theory / expected - 1.0).abs() < 1e-9,
            "{name}: {theory} vs {expected}"
        );
        let measured = f.measured.unwrap();
        assert!(
            (measured / theory - 1.0).abs() < 2e-6,
            "{name}: measured {measured}"
        );
    }
    let at = |name: &str, periods: f64| {
        long.samples
            .iter()
            .find(|s| s.integrator.name() == name && (s.periods / periods - 1.0).abs() < 1e-3)
            .unwrap()
    };
    // RK4 lags by 5.2173e-6 rad a period and loses 1 − (1 − y⁶/72 + y⁸/576)^n of its energy.
    let rk4 = at("rk4", 1e3);
    assert!((rk4.phase_error.unwrap() / -5.21729995e-3 - 1.0).abs() < 1e-3);
    let steps = (rk4.t / dt).round() as i32;
    let loss = 1.0 - (1.0 - y.powi(6) / 72.0 + y.powi(8) / 576.0).powi(steps);
    assert!((rk4.energy_error.unwrap() / loss - 1.0).abs() < 1e-6);
    // Yoshida's band is reached within the first hundred periods and never left: 7.6639e-6.
    for periods in [1e2, 1e3] {
        let band = at("yoshida4", periods).energy_error.unwrap();
        assert!((band / 7.663932e-6 - 1.0).abs() < 1e-4, "{periods}: {band}");
    }
    // Euler's energy grows by 1 + y² every step: 1.42·10²⁷-fold in a hundred periods.
    let euler = at("euler", 1e2);
    let growth = (1.0 + y * y).powi((euler.t / dt).round() as i32) - 1.0;
    assert!((euler.energy_error.unwrap() / growth - 1.0).abs() < 1e-9);
}

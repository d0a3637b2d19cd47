//! The report's numbers: orders, stable limits and formats, from sweeps measured without the
//! timing repeats (time is measured in reports, never asserted in tests).

use ruch::lesson::{SceneOverride, builtin};
use ruch::report::{self, LessonReport, Progress, ROUNDOFF, Reference, Timing, format};

fn sweep(id: &str, duration: Option<f64>) -> LessonReport {
    report::sweep(
        &builtin(id).unwrap(),
        SceneOverride::default(),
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
    assert_eq!(
        r.rows
            .iter()
            .filter(|row| row.integrator.name() == "verlet")
            .count(),
        8
    );
    for (integrator, expected) in [("euler", 1.0), ("euler-cromer", 1.0), ("verlet", 2.0)] {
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
    assert!(
        r.verdict
            .starts_with("for energy error ≤ 1e-3 over 20 s, Verlet needs"),
        "{}",
        r.verdict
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
fn the_chain_is_measured_against_a_fine_verlet_run() {
    let r = sweep("spring-chain", None);
    let finest = r
        .rows
        .iter()
        .map(|row| row.dt)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(r.reference, Reference::Verlet { dt: finest / 64.0 });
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
/// counts every row, the reference run of a lesson without an exact solution included.
#[test]
fn the_progress_counts_the_planned_rows_from_the_first_call() {
    for (id, rows) in [("oscillator", 24), ("elastic-pendulum", 25)] {
        let lesson = builtin(id).unwrap();
        assert_eq!(report::planned_rows(&lesson), rows, "{id}");
        let mut heard = Vec::new();
        report::sweep(
            &lesson,
            SceneOverride::default(),
            Some(1.0),
            Timing { min_seconds: 0.0 },
            &mut |p| {
                heard.push(p);
                true
            },
        )
        .unwrap();
        let all = |done| Progress { done, total: rows };
        assert_eq!(heard.first(), Some(&all(0)), "{id}");
        assert_eq!(heard.last(), Some(&all(rows)), "{id}");
        assert!(heard.iter().all(|p| p.total == rows), "{id}");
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
            "lesson,integrator,dt,steps,seconds,ns_per_step,position_error,energy_error,overflowed,median_seconds,timed_runs"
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
    assert_eq!(doc["verdicts"].as_array().unwrap().len(), 1);
    assert_eq!(doc["references"][0]["against"], "exact");
}

#[test]
fn the_plot_is_an_svg_with_a_line_per_integrator() {
    let svg = report::plot::svg(&[sweep("oscillator", Some(2.0))]).unwrap();
    assert!(svg.starts_with("<svg"));
    for label in ["Euler (order", "Euler-Cromer (order", "Verlet (order"] {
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

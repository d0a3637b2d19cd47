//! The report's numbers: orders, stable limits and formats, from sweeps measured without the
//! timing repeats (time is measured in reports, never asserted in tests).

use ruch::lesson::{SceneOverride, builtin};
use ruch::report::{self, LessonReport, ROUNDOFF, Reference, Timing, format};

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
    // Linear theory about the hanging rope: 15.4 ms.
    assert!((verlet.max_stable_dt.unwrap() / 0.015372 - 1.0).abs() < 1e-4);
    assert!(
        (verlet.order.unwrap() - 2.0).abs() < 0.15,
        "{:?}",
        verlet.order
    );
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
    let rows = report::roundoff(
        &builtin("oscillator").unwrap(),
        Timing { min_seconds: 0.0 },
        &mut |_| true,
    )
    .unwrap();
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
            Timing { min_seconds: 0.0 },
            &mut |_| true
        )
        .unwrap()
        .is_empty()
    );
}

/// The rows' errors, bit for bit, without the timing columns.
fn errors(report: &LessonReport) -> Vec<String> {
    report
        .rows
        .iter()
        .map(|row| {
            format!(
                "{} {:x} {} {:x?} {:x?} {}",
                row.integrator.name(),
                row.dt.to_bits(),
                row.steps,
                row.position_error.map(f64::to_bits),
                row.energy_error.map(f64::to_bits),
                row.overflowed
            )
        })
        .collect()
}

#[test]
fn the_rows_are_the_same_bits_on_one_thread_or_many_as_before_the_sweep_went_parallel() {
    let lesson = builtin("spring-chain").unwrap();
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                report::sweep(
                    &lesson,
                    SceneOverride::default(),
                    Some(1.0),
                    Timing { min_seconds: 0.0 },
                    &mut |_| true,
                )
                .unwrap()
            })
    };
    let (one, three) = (on(1), on(3));
    assert_eq!(errors(&one), errors(&three));
    assert_eq!(one.orders, three.orders);
    assert_eq!(one.reference, three.reference);
    // Pinned from `ruch report spring-chain --duration 1 --format csv` of the sequential sweep:
    // the finest and the coarsest row of each method.
    let pinned = [
        ("euler", 0.005, 156487.8867163947, 3075101091149.452),
        (
            "euler",
            0.0000390625,
            0.000282141739175727,
            0.00028123866623453434,
        ),
        (
            "euler-cromer",
            0.005,
            0.01441486377760237,
            0.0025409805047933156,
        ),
        (
            "euler-cromer",
            0.0000390625,
            0.00010770639639671159,
            0.000019541631914030357,
        ),
        (
            "verlet",
            0.005,
            0.0005167568933380701,
            0.00003360103020154976,
        ),
        (
            "verlet",
            0.0000390625,
            0.00000003154426524589978,
            0.000000002036276124498477,
        ),
    ];
    assert_eq!(one.rows.len(), 24);
    for (integrator, dt, position, energy) in pinned {
        let row = one
            .rows
            .iter()
            .find(|r| r.integrator.name() == integrator && r.dt == dt)
            .unwrap();
        assert_eq!(
            (row.position_error, row.energy_error),
            (Some(position), Some(energy)),
            "{integrator} at {dt}"
        );
    }
}

//! The report's numbers: orders, stable limits and formats, from sweeps measured without the
//! timing repeats (time is measured in reports, never asserted in tests).

use ruch::core::{Integrator, VelocityPrediction, VerletStart};
use ruch::lesson::{SceneOverride, builtin};
use ruch::report::{
    self, LessonReport, Progress, ROUNDOFF, Reference, Timing, VERDICT_TARGETS, format,
};

fn sweep(id: &str, duration: Option<f64>) -> LessonReport {
    report::sweep(
        &builtin(id).unwrap(),
        SceneOverride::default(),
        &Integrator::EXPLICIT,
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
    let [loose, middle, tight] = &r.verdicts[..] else {
        panic!("{:?}", r.verdicts)
    };
    assert_eq!(r.verdicts.len(), VERDICT_TARGETS.len());
    // At 1e-3 and 1e-6 Yoshida's three evaluations a step at dt = 0.1 s and 0.025 s beat both
    // Verlet and RK4.
    assert!(
        loose.starts_with("energy error ≤ 1e-3 over 20 s: cheapest Yoshida 4: 600 force"),
        "{loose}"
    );
    assert!(
        middle.starts_with("energy error ≤ 1e-6 over 20 s: cheapest Yoshida 4: 2,400 force"),
        "{middle}"
    );
    assert!(
        loose.contains("Euler: 1,638,400 (dt = 1.22e-5 s"),
        "{loose}"
    );
    assert!(
        tight.starts_with("energy error ≤ 1e-9 over 20 s: cheapest RK4: 12,800 force evaluations"),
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
    // Euler's coarse rows blow up without overflowing (up to 2·10¹³² m): the
    // charts leave them out, say so, and draw every other row.
    let scene = builtin("spring-chain").unwrap().scene::<2>();
    assert_eq!(r.charted_error, 1e3 * scene.size());
    let far: Vec<_> = r
        .rows
        .iter()
        .filter(|row| !row.overflowed && row.position_error.unwrap() > r.charted_error)
        .collect();
    assert!(!far.is_empty() && far.iter().all(|row| row.integrator.name() == "euler"));
    let farthest = far
        .iter()
        .filter_map(|row| row.position_error)
        .fold(0.0, f64::max);
    assert!((2e132..3e132).contains(&farthest), "{farthest:e}");
    assert!(far.iter().all(|row| r.charted(row).is_none()));
    let note = format!(
        "not drawn: Euler's {} rows ending beyond {:.1e} m",
        far.len(),
        r.charted_error
    );
    assert_eq!(r.off_chart(), Some(note.clone()));
    let svg = report::plot::svg(std::slice::from_ref(&r)).unwrap();
    assert!(svg.contains(&note.replace('\'', "&apos;")), "{note}");
    let near = |e: f64| e > ROUNDOFF && e <= r.charted_error;
    for row in r.rows.iter().filter(|row| !row.overflowed) {
        let charted = row.position_error.filter(|&e| near(e));
        assert_eq!(r.charted(row), charted, "{row:?}");
    }
}

/// A progress bar shows the whole of the work from its first frame: the first call already
/// counts every planned run (a checked and a timed one per row, and the reference); the halvings
/// a verdict asks for later only add to it.
#[test]
fn the_progress_counts_the_planned_runs_from_the_first_call() {
    let methods = Integrator::all(VerletStart::Taylor);
    for id in ["oscillator", "elastic-pendulum"] {
        let lesson = builtin(id).unwrap();
        let rows = 1 + 2 * methods.len() * 8;
        assert_eq!(report::planned_runs(&methods), rows, "{id}");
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
            "lesson,integrator,dt,steps,seconds,ns_per_step,position_error,energy_error,overflowed,median_seconds,timed_runs,force_evaluations,assemblies,solves,sweeps"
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
    // Every row is within the chart: no note.
    assert!(!svg.contains("not drawn"));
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

/// The long run at ω·dt = 0.1 over 10⁴ periods against an independent Python computation (own
/// integrators, own one-step matrices): the numerical frequencies, RK4's phase lag and energy
/// loss, the symplectic methods' bounded energy bands (the table of docs/numerics.md, "Long-time behaviour").
#[test]
fn the_long_run_measures_what_theory_says() {
    let lesson = builtin("oscillator").unwrap();
    let methods = Integrator::EXPLICIT;
    let long = report::long_run(&lesson, &methods, 1e4).unwrap();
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
        // The tilt of the symplectic orbits adds a bounded angle: 7·10⁻⁷ after 10⁴ periods.
        let measured = f.measured.unwrap();
        assert!(
            (measured / theory - 1.0).abs() < 1e-6,
            "{name}: measured {measured}"
        );
    }
    let at = |name: &str, periods: f64| {
        long.samples
            .iter()
            .find(|s| s.integrator.name() == name && (s.periods / periods - 1.0).abs() < 1e-3)
            .unwrap()
    };
    // RK4 lags by 5.2173e-6 rad a period and loses 1 − (1 − y⁶/72 + y⁸/576)^n of its energy:
    // 0.868 % after 10⁴ periods, 58 % after 10⁶.
    let rk4 = at("rk4", 1e4);
    assert!((rk4.phase_error.unwrap() / -5.21729995e-2 - 1.0).abs() < 1e-3);
    let steps = (rk4.t / dt).round() as i32;
    let loss = 1.0 - (1.0 - y.powi(6) / 72.0 + y.powi(8) / 576.0).powi(steps);
    assert!((rk4.energy_error.unwrap() / loss - 1.0).abs() < 1e-6);
    assert!((rk4.energy_error.unwrap() / 0.00868 - 1.0).abs() < 1e-3);
    // So RK4's loss passes Verlet's band (ω·dt)²/4 after 2,872 periods and Yoshida's after 8.8,
    // as docs/numerics.md says.
    let factor = 1.0 - y.powi(6) / 72.0 + y.powi(8) / 576.0;
    let periods_to =
        |band: f64| (1.0 - band).ln() / factor.ln() * dt * omega / std::f64::consts::TAU;
    assert!((periods_to(y * y / 4.0) - 2872.0).abs() < 1.0);
    assert!((periods_to(7.663932e-6) - 8.8).abs() < 0.05);
    assert!(at("rk4", 1e3).energy_error.unwrap() < y * y / 4.0);
    // The symplectic methods' bands are reached within the first hundred periods and never left:
    // Yoshida 7.6639e-6 (Python), Verlet (ω·dt)²/4, Euler-Cromer 0.0526.
    for periods in [1e2, 1e3, 1e4] {
        for (name, band) in [
            ("yoshida4", 7.663932e-6),
            ("verlet", y * y / 4.0),
            ("euler-cromer", 0.0526),
        ] {
            let e = at(name, periods).energy_error.unwrap();
            assert!((e / band - 1.0).abs() < 1e-3, "{name}, {periods}: {e}");
        }
    }
    // Euler's energy grows by 1 + y² every step: 1.42·10²⁷-fold in a hundred periods.
    let euler = at("euler", 1e2);
    let growth = (1.0 + y * y).powi((euler.t / dt).round() as i32) - 1.0;
    assert!((euler.energy_error.unwrap() / growth - 1.0).abs() < 1e-9);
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
    // Verlet with the two-point prediction, the default when the rows were pinned.
    let methods = Integrator::EXPLICIT.map(|m| m.predicting(VelocityPrediction::TwoPoint));
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                report::sweep(
                    &lesson,
                    SceneOverride::default(),
                    &methods,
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
    // From `ruch report spring-chain --duration 1 --format csv` of the sequential sweep, the
    // coarsest and the finest row of each method (the finest from the verdicts' halvings). The
    // positions are the same bits; the energy errors the same to roundoff, since the damper
    // power of the chain's links is now summed lane by lane (see `forces.rs`).
    let pinned = [
        ("euler", 0.005, 156487.8867163947, 3075101091149.452),
        (
            "euler",
            0.00000244140625,
            0.00001757665270009787,
            0.00001750036954422238,
        ),
        (
            "euler-cromer",
            0.005,
            0.014414863784628832,
            0.0025409805047933156,
        ),
        (
            "euler-cromer",
            0.00000244140625,
            0.000006729544521237456,
            0.0000012212166631708095,
        ),
        (
            "verlet-two-point",
            0.005,
            0.0005167569019077511,
            0.00003360103020154976,
        ),
        (
            "verlet-two-point",
            0.00001953125,
            0.000000007888415647970776,
            0.0000000005090722180645146,
        ),
        (
            "rk4",
            0.005,
            0.0000037897577402771434,
            0.00000013256119938519358,
        ),
        (
            "rk4",
            0.0000390625,
            0.0000000000003795246095823049,
            0.000000000000004056105321362447,
        ),
        (
            "yoshida4",
            0.005,
            0.000019905178241416174,
            0.000007375618378282745,
        ),
        (
            "yoshida4",
            0.0000390625,
            0.000000000944611980678186,
            0.00000000040017940711094036,
        ),
    ];
    assert_eq!(one.rows.len(), 49);
    for (integrator, dt, position, energy) in pinned {
        let row = one
            .rows
            .iter()
            .find(|r| r.integrator.name() == integrator && r.dt == dt)
            .unwrap();
        assert_eq!(row.position_error, Some(position), "{integrator} at {dt}");
        let e = row.energy_error.unwrap();
        assert!(
            (e / energy - 1.0).abs() < 1e-12,
            "{integrator} at {dt}: {e} vs {energy}"
        );
    }
}

/// The nonlinear elastic pendulum over 10³ periods of its fastest mode: RK4's energy drifts
/// (3.4·10⁻⁵ per thousand periods), the symplectic methods' stay in their bands.
#[test]
fn on_a_nonlinear_scene_the_symplectic_bands_hold_and_rk4_drifts() {
    let lesson = builtin("elastic-pendulum").unwrap();
    let methods = [
        Integrator::VERLET,
        Integrator::RungeKutta4,
        Integrator::Yoshida4,
    ];
    let long = report::long_run(&lesson, &methods, 1e3).unwrap();
    let error = |name: &str, periods: f64| {
        long.samples
            .iter()
            .find(|s| s.integrator.name() == name && (s.periods / periods - 1.0).abs() < 1e-3)
            .and_then(|s| s.energy_error)
            .unwrap()
    };
    for (name, expected) in [("verlet", 6.69e-4), ("yoshida4", 1.25e-6), ("rk4", 3.42e-5)] {
        let e = error(name, 1e3);
        assert!((e / expected - 1.0).abs() < 0.01, "{name}: {e}");
    }
    assert!(error("verlet", 1e3) < 1.01 * error("verlet", 1e2));
    assert!(error("rk4", 1e3) > 9.0 * error("rk4", 1e2));
    assert!(long.samples.iter().all(|s| s.phase_error.is_none()));
}

/// The stiff methods' rows count their work as the checked run took it: backward Euler one
/// assembly and one solve a step, the midpoint rule one of each a Newton iteration (at least one
/// a step, a force evaluation each), XPBD a sweep a substep; the explicit methods none. The
/// Markdown table has the column only when some row has such work.
#[test]
fn the_stiff_rows_count_their_assemblies_solves_and_sweeps() {
    let lesson = builtin("oscillator").unwrap();
    let mut methods = vec![Integrator::VERLET];
    methods.extend(Integrator::STIFF);
    let report = report::sweep(
        &lesson,
        SceneOverride::default(),
        &methods,
        Some(0.1),
        Timing { min_seconds: 0.0 },
        &mut |_| true,
    )
    .unwrap();
    for row in &report.rows {
        let work = (row.assemblies, row.solves, row.sweeps);
        match row.integrator {
            Integrator::ImplicitEuler => assert_eq!(work, (row.steps, row.steps, 0)),
            Integrator::ImplicitMidpoint => {
                assert_eq!(row.assemblies, row.solves);
                assert!(row.solves >= row.steps, "{row:?}");
                assert_eq!(row.force_evaluations, row.solves, "{row:?}");
            }
            Integrator::Xpbd { substeps } => {
                assert_eq!(work, (0, 0, row.steps * u64::from(substeps)))
            }
            _ => assert_eq!(work, (0, 0, 0), "{row:?}"),
        }
    }
    let markdown = |reports: &[LessonReport]| {
        let mut out = Vec::new();
        format::markdown(reports, &mut out).unwrap();
        String::from_utf8(out).unwrap()
    };
    assert!(markdown(std::slice::from_ref(&report)).contains("| assemblies / solves / sweeps |"));
    assert!(!markdown(&[sweep("free-fall", None)]).contains("assemblies"));
}

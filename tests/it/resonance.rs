//! The resonance sweep: its runs against the exact curve, each method's peak against the peak its
//! step predicts, the claim and the sweep measuring with one function, and what it refuses.

use std::process::{Command, Output};

use ruch::core::Integrator;
use ruch::lesson::{Bound, Expectation, Quantity, builtin};
use ruch::report::{self, format};
use ruch::resonance::{GRID_POINTS, PEAK_RUNS, Resonator};

fn ruch(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ruch"))
        .args(args)
        .output()
        .expect("ruch runs")
}

const VERLET: Integrator = Integrator::VERLET;

/// At ω·dt = 0.02 RK4's steady amplitude is the exact |H(Ω)|·F₀/m to 10⁻⁷ relative across the
/// grid (measured: 5.0·10⁻⁸; the start has decayed as e^(−γ·t/2) to 2·10⁻⁹ of its size at half
/// the run, which far from the peak is a larger share of the small steady amplitude), and its peak
/// is the exact √(ω² − γ²/2) to 10⁻⁶ rad/s.
#[test]
fn rk4_at_a_small_dt_measures_the_exact_curve() {
    let mut lesson = builtin("resonance").unwrap();
    lesson.dt = 0.01;
    let rk4 = Integrator::RungeKutta4;
    let resonator = Resonator::of(&lesson, None, &[rk4]).unwrap();
    let grid = resonator.grid();
    assert_eq!(grid.len() as u64, GRID_POINTS);
    let mut worst = 0.0_f64;
    for &w in grid.iter().step_by(6) {
        let measured = resonator.amplitude(rk4, w).unwrap();
        worst = worst.max((measured / resonator.exact_amplitude(w) - 1.0).abs());
    }
    println!("RK4 at dt = 0.01: largest relative amplitude error {worst:e}");
    assert!(worst < 1e-7, "{worst:e}");
    let peak = resonator.peak(rk4).unwrap();
    let exact = resonator.exact_peak().unwrap();
    println!("RK4 peak {} against exact {exact}", peak.frequency);
    assert!((peak.frequency - exact).abs() < 1e-6, "{}", peak.frequency);
}

/// On the lesson (ω·dt = 0.5, ζ = 0.01) each stable method's peak moves from the exact one by its
/// step's prediction √(ω̃² − γ̃²/4), to 2·10⁻⁵ rad/s: within 1 % of the shift for Euler-Cromer,
/// Verlet and Yoshida 4 (shifts of 0.027, 0.022 and −0.0064 rad/s), 2 % for RK4's −0.0010.
/// Verlet's ω̃ is its closed form (2/dt)·asin(ω·dt/2) when undamped, and its measured peak
/// lies within 3·10⁻⁴ of that with the lesson's damping.
#[test]
fn each_peak_moves_by_its_numerical_frequency() {
    let lesson = builtin("resonance").unwrap();
    let methods = [
        Integrator::EulerCromer,
        VERLET,
        Integrator::RungeKutta4,
        Integrator::Yoshida4,
    ];
    let resonator = Resonator::of(&lesson, None, &methods).unwrap();
    let exact = resonator.exact_peak().unwrap();
    for (integrator, share) in methods.into_iter().zip([0.01, 0.01, 0.02, 0.01]) {
        let measured = resonator.peak(integrator).unwrap().frequency;
        let predicted = resonator.prediction(integrator).unwrap().peak.unwrap();
        let (miss, shift) = (measured - predicted, predicted - exact);
        println!(
            "{}: peak {measured}, predicted {predicted}, miss {miss:e}, shift {shift:e}",
            integrator.name()
        );
        assert!(miss.abs() < 2e-5, "{}: {miss:e}", integrator.name());
        assert!(miss.abs() < share * shift.abs(), "{}", integrator.name());
    }
    let (omega, dt) = (resonator.natural_frequency, resonator.dt);
    let closed_form = 2.0 / dt * (omega * dt / 2.0).asin();
    let verlet = resonator.peak(VERLET).unwrap().frequency;
    assert!((verlet / closed_form - 1.0).abs() < 3e-4, "{verlet}");
    let mut undamped = lesson.clone();
    undamped.springs[0].damping = 0.0;
    let prediction = Resonator::of(&undamped, None, &[VERLET])
        .unwrap()
        .prediction(VERLET)
        .unwrap();
    // Undamped, the step neither grows nor decays (to roundoff): no steady state at the peak.
    assert!((prediction.frequency - closed_form).abs() < 1e-12);
    assert!(prediction.damping_rate.abs() < 1e-12);
}

/// The `amplitude` claim and the sweep are one measurement: the claim at the lesson's drive
/// frequency is the sweep's run there, bit for bit.
#[test]
fn the_claim_and_the_sweep_measure_alike() {
    let lesson = builtin("resonance").unwrap();
    let resonator = Resonator::of(&lesson, None, &[VERLET]).unwrap();
    let claim = Expectation {
        integrators: vec![VERLET],
        versus: None,
        dt: lesson.dt,
        steps: resonator.steps,
        quantity: Quantity::Amplitude,
        bounce: 0,
        bound: Bound::Between {
            above: None,
            below: None,
        },
        location: (1, 1),
    };
    let measured = ruch::expect::measure(&lesson, &claim, VERLET).unwrap();
    let swept = resonator
        .amplitude(VERLET, resonator.drive_frequency())
        .unwrap();
    assert_eq!(measured.to_bits(), swept.to_bits());
    let peak = Expectation {
        quantity: Quantity::ResonancePeak,
        ..claim
    };
    let measured = ruch::expect::measure(&lesson, &peak, VERLET).unwrap();
    assert_eq!(measured, resonator.peak(VERLET).unwrap().frequency);
}

/// The report: one point per method and grid point, Euler's runs overflowed and no peak for it,
/// the CSV's exact header, the JSON's keys, an SVG with the curves.
#[test]
fn the_report_names_every_column() {
    let lesson = builtin("resonance").unwrap();
    let methods = [Integrator::Euler, VERLET];
    let sweep = report::resonance(&lesson, &methods, None).unwrap();
    assert_eq!(sweep.points.len() as u64, 2 * GRID_POINTS);
    assert_eq!(sweep.runs, 2 * PEAK_RUNS);
    let euler = &sweep.peaks[0];
    assert!(
        euler
            .why
            .as_ref()
            .unwrap()
            .starts_with("overflowed at t = ")
    );
    assert!(euler.numerical_damping_rate.unwrap() < 0.0);
    assert_eq!(euler.predicted_frequency, None);
    assert!(
        sweep.points[..GRID_POINTS as usize]
            .iter()
            .all(|p| p.overflowed)
    );
    let mut csv = Vec::new();
    format::resonance_csv(std::slice::from_ref(&sweep), &mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    assert_eq!(csv.lines().next(), Some(format::RESONANCE_CSV_HEADER));
    assert_eq!(csv.lines().count() as u64, 1 + 2 * GRID_POINTS);
    let mut json = Vec::new();
    format::resonance_json(std::slice::from_ref(&sweep), &mut json).unwrap();
    let json: serde_json::Value = serde_json::from_slice(&json).unwrap();
    let first = &json["sweeps"][0];
    for key in [
        "lesson",
        "dt",
        "steps",
        "runs",
        "natural_frequency",
        "damping_rate",
        "force_per_mass",
        "exact_peak",
    ] {
        assert!(!first[key].is_null(), "{key}");
    }
    let header: Vec<&str> = format::RESONANCE_CSV_HEADER.split(',').collect();
    let point = first["points"][GRID_POINTS as usize].as_object().unwrap();
    assert_eq!(point.keys().count(), header.len());
    assert!(header.iter().all(|k| point.contains_key(*k)));
    let verlet = first["peaks"][1].as_object().unwrap();
    assert!(!verlet.contains_key("why"));
    for key in [
        "peak_frequency",
        "peak_amplitude",
        "numerical_frequency",
        "numerical_damping_rate",
        "predicted_frequency",
    ] {
        assert!(verlet[key].is_number(), "{key}");
    }
    let svg = report::plot::resonance_svg(&[sweep]).unwrap();
    assert!(svg.contains("exact |H(Ω)|·F₀/m"));
    assert!(svg.contains("Verlet: peak 2.02180 rad/s (predicted 2.02179)"));
}

/// What a sweep refuses, with exit 1, before any run: a lesson without a drive, with one but no
/// harmonic exact solution, a sweep beyond its work; a claim of the peak without a drive.
#[test]
fn a_sweep_refuses_what_it_cannot_measure() {
    let refused = |args: &[&str], words: &str| {
        let o = ruch(args);
        let err = String::from_utf8(o.stderr).unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(words), "{args:?}: {err}");
    };
    refused(
        &["report", "--resonance", "oscillator"],
        "oscillator: a resonance sweep needs exactly one [[drive]] on a harmonic scene (exact = \
         \"harmonic\"): it has 0 drives",
    );
    let dir = std::env::temp_dir().join(format!("ruch-resonance-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let source = ruch::lesson::BUILTIN
        .iter()
        .find(|(id, _)| *id == "resonance")
        .unwrap()
        .1;
    let without_exact = dir.join("no-exact.toml");
    std::fs::write(&without_exact, source.replace("exact = \"harmonic\"\n", "")).unwrap();
    let path = without_exact.to_str().unwrap();
    let o = ruch(&["check", path]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8(o.stdout).unwrap() + &String::from_utf8(o.stderr).unwrap();
    assert!(
        err.contains("resonance_peak needs exactly one [[drive]] on a harmonic scene"),
        "{err}"
    );
    let no_claims = dir.join("no-claims.toml");
    let cut = source.find("[[expect]]").unwrap();
    std::fs::write(
        &no_claims,
        source[..cut].replace("exact = \"harmonic\"\n", ""),
    )
    .unwrap();
    refused(
        &["report", "--resonance", no_claims.to_str().unwrap()],
        "the lesson has no harmonic exact solution",
    );
    refused(
        &["report", "--resonance", "--duration", "1e6"],
        "resonance: the sweep asks for 8760000000 force-term evaluations (73 runs of 4000000 \
         steps for each method); it takes at most 1000000000",
    );
    let o = ruch(&["report", "--resonance", "--long"]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Overdamped (ζ = 1.25) the curve falls from Ω = 0: the largest amplitude is at the grid's low
/// end, so there is no peak, and the step's real eigenvalue predicts none.
#[test]
fn an_overdamped_oscillator_has_no_peak() {
    let mut lesson = builtin("resonance").unwrap();
    lesson.springs[0].damping = 5.0;
    lesson.dt = 0.01;
    let resonator = Resonator::of(&lesson, Some(200.0), &[VERLET]).unwrap();
    assert_eq!(resonator.exact_peak(), None);
    let why = resonator.peak(VERLET).unwrap_err();
    assert!(
        why.starts_with("no peak within the sweep: its largest amplitude is at its end"),
        "{why}"
    );
    assert_eq!(resonator.prediction(VERLET), None);
}

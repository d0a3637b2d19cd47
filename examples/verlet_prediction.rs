//! Verlet's two velocity predictions side by side, on every damped built-in lesson and on a damped
//! oscillator over ζ: observed orders of the position and of the energy error, the energy error
//! and its drift, the stability limit in theory and measured. The table in docs/numerics.md
//! ("Velocity-dependent forces under Verlet") comes from it:
//!
//! `cargo run --release --example verlet_prediction` (a few minutes), and for the cost per step
//! `target/release/examples/verlet_prediction cost LESSON|chain:N one-point|two-point STEPS` (under
//! `valgrind --tool=callgrind` at two step counts, the difference over the steps between them is
//! the instructions of a step).

use ruch::core::{EnergyTrace, Integrator, Vector, VelocityPrediction};
use ruch::lesson::{Lesson, builtin};
use ruch::run::Run;
use ruch::scene::Scene;
use ruch::stability::Equilibrium;
use ruch::stability::{Criterion, limits};

/// Rows of each dt sweep: dt, dt/2, … dt/128, as the report.
const ROWS: i32 = 8;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [cost, scene, prediction, steps] if cost == "cost" => {
            let integrator = verlet(match prediction.as_str() {
                "one-point" => VelocityPrediction::OnePoint,
                _ => VelocityPrediction::TwoPoint,
            });
            let steps: u64 = steps.parse().expect("a number of steps");
            // `chain:N` is ruch bench's chain of N bodies; anything else a built-in lesson.
            if let Some(bodies) = scene.strip_prefix("chain:") {
                let chain = ruch::bench::chain(bodies.parse().expect("a number of bodies"), 0.5);
                timed(Run::new(chain, &[integrator], ruch::bench::DT), steps);
            } else {
                let lesson = builtin(scene).expect("a built-in lesson");
                ruch::with_dimension!(lesson.dimensions, D => {
                    timed(Run::new(lesson.scene::<D>(), &[integrator], lesson.dt), steps);
                });
            }
        }
        _ => {
            println!(
                "case | prediction | order (position) | order (energy error) | position error | max ΔE/E₀ | final ΔE/E₀ | limit: theory / measured | steps for max ΔE/E₀ ≤ 1e-3 / 1e-2"
            );
            for id in [
                "damped-oscillator",
                "spring-chain",
                "braid",
                "goo-bridge",
                "jelly-cube",
            ] {
                compare(id, &builtin(id).unwrap());
            }
            let source = ruch::lesson::BUILTIN
                .iter()
                .find(|(id, _)| *id == "damped-oscillator")
                .unwrap()
                .1;
            for zeta in [0.01, 0.1, 0.5, 1.0] {
                // m = 1, k = 4: c = 2ζ·√(k·m) = 4ζ; the lesson's ω·dt = 0.2 and 40 s.
                let text = source
                    .replace("damping = 0.2", &format!("damping = {}", 4.0 * zeta))
                    .split("[[expect]]")
                    .next()
                    .unwrap()
                    .to_owned();
                let lesson = Lesson::parse(&text, "oscillator").unwrap();
                compare(&format!("oscillator ζ = {zeta}"), &lesson);
            }
        }
    }
}

/// Runs `steps` steps without the energy bookkeeping, as `ruch bench` times them, and prints
/// the time per step and a checksum (so that the loop is not optimised away).
fn timed<const D: usize>(run: Run<D>, steps: u64) {
    let mut run = run.without_bookkeeping();
    let start = std::time::Instant::now();
    for _ in 0..steps {
        run.step();
    }
    let seconds = start.elapsed().as_secs_f64();
    let checksum: f64 = run.lanes[0].state.position().iter().map(|r| r.sum()).sum();
    println!(
        "{:.3e} s per step, checksum {checksum:e}",
        seconds / steps as f64
    );
}

fn verlet(prediction: VelocityPrediction) -> Integrator {
    Integrator::VERLET.predicting(prediction)
}

fn compare(case: &str, lesson: &Lesson) {
    let predictions = [VelocityPrediction::TwoPoint, VelocityPrediction::OnePoint];
    let integrators = predictions.map(verlet);
    let found = limits(lesson, &integrators, Criterion::for_lesson(lesson));
    ruch::with_dimension!(lesson.dimensions, D => {
        let scene = lesson.scene::<D>();
        let reference = reference(&scene, lesson);
        for (integrator, limit) in integrators.iter().zip(&found) {
            let rows: Vec<(f64, f64, f64)> = (0..ROWS)
                .map(|k| measure(&scene, *integrator, lesson.dt / f64::powi(2.0, k), lesson, &reference))
                .collect();
            let orders = |pick: fn(&(f64, f64, f64)) -> f64| {
                rows.windows(2)
                    .map(|w| format!("{:.3}", (pick(&w[0]) / pick(&w[1])).log2()))
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            let theory = Equilibrium::of(&scene)
                .and_then(|e| e.theory(&scene, *integrator, lesson.dt).dt());
            let limit_dt = limit.max_stable_dt.unwrap_or(f64::NAN);
            let steps_for = |tolerance: f64| {
                let dt = largest_dt_within(tolerance, lesson.dt / 1024.0, limit_dt, |dt| {
                    measure(&scene, *integrator, dt, lesson, &reference).1
                });
                (lesson.steps() as f64 * lesson.dt / dt).round()
            };
            println!(
                "{case} | {} | {} | {} | {:.3e} | {:.3e} | {:+.3e} | {:.6} / {:.6} s | {} / {}",
                integrator.name(),
                orders(|r| r.0),
                orders(|r| r.1),
                rows[0].0,
                rows[0].1,
                rows[0].2,
                theory.unwrap_or(f64::NAN),
                limit_dt,
                steps_for(1e-3),
                steps_for(1e-2),
            );
        }
    });
}

/// The largest dt in [lo, hi) whose energy error is at most `tolerance`, to 10⁻³ relative, by
/// bisection (the error grows with dt); `lo` if even that is too coarse.
fn largest_dt_within(tolerance: f64, lo: f64, hi: f64, error: impl Fn(f64) -> f64) -> f64 {
    let (mut lo, mut hi) = (lo, hi * 0.999);
    if error(hi) <= tolerance {
        return hi;
    }
    while hi / lo > 1.001 {
        let mid = (lo * hi).sqrt();
        if error(mid) <= tolerance {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo
}

/// The positions at the end of the lesson: exact where the lesson has a solution, otherwise a
/// two-point Verlet run 16 times finer than the finest row.
fn reference<const D: usize>(scene: &Scene<D>, lesson: &Lesson) -> Vec<Vector<D>> {
    let steps = lesson.steps();
    let t = steps as f64 * lesson.dt;
    if let Some(exact) = &scene.exact {
        return (0..scene.len()).map(|b| exact.state(b, t).0).collect();
    }
    let fine = 16 << (ROWS - 1);
    let mut run = Run::new(
        scene.clone(),
        &[Integrator::VERLET],
        lesson.dt / fine as f64,
    );
    for _ in 0..steps * fine {
        run.step();
    }
    run.lanes[0].state.position().to_vec()
}

/// (position error at the end, max |ΔE|/E₀ over the run, ΔE/E₀ at the end) at `dt`.
fn measure<const D: usize>(
    scene: &Scene<D>,
    integrator: Integrator,
    dt: f64,
    lesson: &Lesson,
    reference: &[Vector<D>],
) -> (f64, f64, f64) {
    let steps = (lesson.steps() as f64 * lesson.dt / dt).round() as u64;
    let mut run = Run::new(scene.clone(), &[integrator], dt);
    let trace = EnergyTrace::new(run.energy(&run.lanes[0]), scene.energy_scale(), 2);
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        run.step();
        worst = worst.max(trace.error(&run.energy(&run.lanes[0])));
    }
    let last = run.energy(&run.lanes[0]);
    let drift = trace
        .error(&last)
        .copysign(last.conserved() - trace.initial().conserved());
    let position = run.lanes[0].state.largest_distance(reference);
    (position, worst, drift)
}

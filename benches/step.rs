//! The step loop: the benchmark chain and the oscillator, through the same core as everything else.
//! `cargo bench --bench step`

use divan::Bencher;
use ruch::core::Integrator;
use ruch::run::Run;

fn main() {
    divan::main();
}

const INTEGRATORS: [Integrator; 3] = [
    Integrator::Euler,
    Integrator::EulerCromer,
    Integrator::VERLET,
];

/// 100 steps of the damped benchmark chain; divan reports time per 100 steps, so divide by
/// 100·N for the time per body-step (`ruch bench` prints that directly).
#[divan::bench(args = INTEGRATORS, consts = [1_000, 100_000])]
fn chain_100_steps<const N: usize>(bencher: Bencher, integrator: Integrator) {
    chain(bencher, N, integrator, false);
}

/// The same with the dampers' work summed, as the app and `ruch run` step.
#[divan::bench(args = INTEGRATORS, consts = [1_000, 100_000])]
fn chain_100_steps_with_bookkeeping<const N: usize>(bencher: Bencher, integrator: Integrator) {
    chain(bencher, N, integrator, true);
}

fn chain(bencher: Bencher, bodies: usize, integrator: Integrator, bookkeeping: bool) {
    let run = Run::new(
        ruch::bench::chain(bodies, 0.5),
        &[integrator],
        ruch::bench::DT,
    );
    let mut run = if bookkeeping {
        run
    } else {
        run.without_bookkeeping()
    };
    bencher
        .counter(divan::counter::ItemsCount::new(100 * bodies))
        .bench_local(|| {
            for _ in 0..100 {
                run.step();
            }
        });
}

/// The oscillator (ω = 2 rad/s) over 1000 periods at dt = 0.01: 314,159 Verlet steps.
#[divan::bench(sample_count = 20)]
fn oscillator_1000_periods(bencher: Bencher) {
    let lesson = ruch::lesson::builtin("oscillator").unwrap();
    let steps = (1000.0 * std::f64::consts::TAU / 2.0 / 0.01).round() as u64;
    bencher
        .counter(divan::counter::ItemsCount::new(steps))
        .bench_local(|| {
            let mut run =
                Run::new(lesson.scene::<1>(), &[Integrator::VERLET], 0.01).without_bookkeeping();
            for _ in 0..steps {
                run.step();
            }
            run.lanes[0].state.position()[1].x
        });
}

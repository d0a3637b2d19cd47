//! The vector paths give the bits of the baseline path, and the benchmark's threads those of one
//! thread: exact equalities, never timings.

use crate::common;

use ruch::bench::{Measurement, Settings, measure};
use ruch::core::{Integrator, Simd, VelocityPrediction, VerletStart};
use ruch::lesson::Lesson;
use ruch::run::Run;

/// Every method and option: each has its own loops.
fn methods() -> Vec<Integrator> {
    let all = Integrator::EVERY;
    let mut methods = all.to_vec();
    methods.push(Integrator::VERLET.compensated());
    methods.push(Integrator::VERLET.predicting(VelocityPrediction::TwoPoint));
    methods.extend(Integrator::all(VerletStart::Euler));
    methods
}

/// A hanging chain in `dimensions` dimensions of springs of rest length `rest_length`: 39 bodies,
/// the ends fixed, so 38 links, four blocks of eight and a tail of six.
fn chain(dimensions: usize, rest_length: f64) -> Lesson {
    let at = |x: f64| {
        let mut c = vec![format!("{x:?}")];
        c.extend((1..dimensions).map(|i| format!("{:?}", 0.1 * i as f64)));
        c.join(", ")
    };
    let mut text = format!(
        "[lesson]\nid = \"chain\"\ntitle = \"t\"\nsummary = \"s\"\n\
         [sim]\ndimensions = {dimensions}\ndt = 0.002\ngravity = [{}]\n",
        at(-1.0)
    );
    for i in 0..39 {
        let fixed = i == 0 || i == 38;
        let mass = if fixed {
            "fixed = true".into()
        } else {
            format!("mass = {:?}", 0.1 + 0.01 * i as f64)
        };
        text += &format!(
            "[[body]]\nname = \"b{i}\"\n{mass}\nposition = [{}]\n",
            at(0.3 * i as f64)
        );
    }
    for i in 1..39 {
        text += &format!(
            "[[spring]]\nbetween = [\"b{}\", \"b{i}\"]\nstiffness = 300.0\nrest_length = {rest_length:?}\ndamping = 0.2\n",
            i - 1
        );
    }
    common::lesson(&text)
}

/// Steps the lesson on both instruction sets and compares every lane bit for bit.
fn assert_same_bits(lesson: &Lesson, steps: usize) {
    let Some(avx2) = Simd::avx2() else {
        eprintln!("this CPU has no AVX2: only the baseline path runs here");
        return;
    };
    ruch::with_dimension!(lesson.dimensions, D => {
        let new = |simd| Run::new(lesson.scene::<D>(), &methods(), lesson.dt).on(simd);
        let (mut baseline, mut vector) = (new(Simd::Baseline), new(avx2));
        assert_eq!((baseline.simd(), vector.simd()), (Simd::Baseline, avx2));
        for _ in 0..steps {
            baseline.step();
            vector.step();
        }
        for (b, v) in baseline.lanes.iter().zip(&vector.lanes) {
            let what = format!("{} under {}", lesson.id, b.integrator.name());
            assert_eq!(b.state.position(), v.state.position(), "{what}");
            assert_eq!(b.state.velocity(), v.state.velocity(), "{what}");
            assert_eq!(b.state.dissipated().to_bits(), v.state.dissipated().to_bits(), "{what}");
            assert_eq!(b.diverged_at, v.diverged_at, "{what}");
        }
    });
}

#[test]
fn the_vector_path_gives_the_bits_of_the_baseline_path() {
    for (id, _) in ruch::lesson::BUILTIN {
        assert_same_bits(&ruch::lesson::builtin(id).unwrap(), 2000);
    }
    for dimensions in 1..=3 {
        for rest_length in [0.0, 1.5] {
            assert_same_bits(&chain(dimensions, rest_length), 2000);
        }
    }
}

fn bench(settings: Settings, integrator: Integrator) -> f64 {
    match measure(&settings, integrator, &mut |_| {}) {
        Measurement::Timed { checksum, .. } => checksum,
        Measurement::Diverged { step } => panic!("diverged at step {step}"),
        Measurement::NeverStable => panic!("{integrator} is stable at some dt on the chain"),
    }
}

/// The checksums of `ruch bench` (N = 1000, 10⁴ steps) as the step loop gave them before it was
/// vectorised: the physics has not changed by a bit. Verlet was then run with the two-point
/// prediction; its default, the one-point one, gives 38615.3906007076 on every path. Summing the
/// dampers' work (`--bookkeeping`) changes no position.
#[test]
fn the_bench_checksums_are_those_of_the_scalar_loop() {
    let paths = [Simd::best(), Simd::Baseline].map(|simd| [(simd, false), (simd, true)]);
    for (simd, bookkeeping) in paths.into_iter().flatten() {
        let settings = Settings {
            rope: ruch::bench::Rope::Chain,
            bodies: 1000,
            steps: 10_000,
            damping: 0.5,
            runs: 1,
            threads: 1,
            simd,
            bookkeeping,
        };
        let sums: Vec<f64> = Integrator::all(VerletStart::Taylor)
            .into_iter()
            .chain([Integrator::VERLET.predicting(VelocityPrediction::TwoPoint)])
            .map(|i| bench(settings, i))
            .collect();
        assert_eq!(
            sums,
            [
                38657.44868442614,
                38570.91175283652,
                38615.3906007076,
                38615.39059017962
            ],
            "{simd:?}, bookkeeping {bookkeeping}"
        );
    }
}

#[test]
fn threads_and_instruction_sets_give_the_checksum_of_one_thread() {
    // 300 steps: two refreshes of the copies at the cuts, and a part epoch.
    let one = Settings {
        rope: ruch::bench::Rope::Chain,
        bodies: 5000,
        steps: 300,
        damping: 0.5,
        runs: 1,
        threads: 1,
        simd: Simd::Baseline,
        bookkeeping: false,
    };
    for integrator in methods() {
        let expected = bench(one, integrator);
        for threads in 2..=4 {
            for simd in [Simd::Baseline, Simd::best()] {
                let settings = Settings {
                    rope: ruch::bench::Rope::Chain,
                    threads,
                    simd,
                    ..one
                };
                assert_eq!(settings.segments(), threads);
                let sum = bench(settings, integrator);
                assert_eq!(
                    sum.to_bits(),
                    expected.to_bits(),
                    "{integrator} on {threads} threads"
                );
            }
        }
    }
}

//! Fuzzing the lesson parser, the validator, the core and the app on hostile lessons.
//!
//! `corpus` runs every file of `tests/fuzz-corpus/` (inputs that once broke something, kept so
//! they never do again). `structured` builds random lessons from extreme values and is ignored in
//! a plain `cargo test`; CI runs it with a bounded number of cases:
//! `PROPTEST_CASES=20000 cargo test --locked --test it -- --ignored --exact fuzz::structured`.

use proptest::prelude::*;
use ruch::core::{Integrator, VerletStart};
use ruch::lesson::Lesson;
use ruch::lesson::SceneOverride;
use ruch::simulation::simulate;
use ruch::tui::{App, Options, lessons_with, render_text};

/// Whatever the lesson, nothing panics: it is refused with a located error, or it runs and draws.
fn survives(text: &str, origin: &str) {
    let lesson = match Lesson::parse(text, origin) {
        Ok(lesson) => lesson,
        Err(e) => {
            let shown = e.to_string();
            assert!(shown.starts_with(origin), "{shown}");
            assert!(!shown.chars().any(char::is_control), "{shown:?}");
            return;
        }
    };
    if lesson.bodies.len() > 2_000 {
        return; // big but valid: the hard-case tests run a million bodies
    }
    let mut sim = simulate(
        &lesson,
        SceneOverride::default(),
        &Integrator::all(VerletStart::Taylor),
        lesson.dt,
    );
    for _ in 0..50 {
        sim.step();
    }
    for lane in 0..3 {
        let _ = sim.energy(lane);
    }
    // The stability search, linear theory included, costs a dense eigenproblem per trial dt:
    // the smallest lessons only, so that the long run of 20,000 cases stays within minutes.
    if lesson.bodies.len() <= 4 {
        let quick = ruch::stability::Criterion {
            steps: 200,
            bound: 1e4,
        };
        for limit in ruch::stability::limits(&lesson, &[Integrator::VERLET], quick) {
            assert!(limit.max_stable_dt.is_none_or(|dt| dt >= 0.0));
        }
    }
    let (lessons, current) = lessons_with(Some(lesson));
    let mut app = App::new(lessons, current, Options::default(), (80, 24));
    for _ in 0..20 {
        app.step();
    }
    assert_eq!(render_text(&app, 80, 24).lines().count(), 24);
}

#[test]
fn corpus() {
    let mut files: Vec<_> = std::fs::read_dir("tests/fuzz-corpus")
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(!files.is_empty());
    for path in files {
        let text = String::from_utf8_lossy(&std::fs::read(&path).unwrap()).into_owned();
        survives(&text, &path.display().to_string());
    }
}

/// Mostly ordinary values, so that many lessons get past validation into the core; sometimes
/// the extremes.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        40 => (0.001f64..100.0).prop_map(|x| format!("{x:?}")),
        1 => proptest::sample::select(vec![
            "0", "-0.0", "1", "-1", "0.01", "1e-320", "5e-324", "1e308", "-1e308", "1.7976931348623157e308",
            "nan", "inf", "-inf", "9223372036854775807", "-9223372036854775808", "1e12", "\"1\"", "[]", "true",
        ])
        .prop_map(str::to_owned),
        1 => (-1e6f64..1e6).prop_map(|x| format!("{x:?}")),
        1 => (1e-9f64..1e-3).prop_map(|x| format!("{x:?}")),
    ]
}

fn vector(dimensions: usize) -> impl Strategy<Value = String> {
    let length =
        prop_oneof![40 => Just(dimensions), 1 => dimensions.saturating_sub(1)..=dimensions + 1];
    length
        .prop_flat_map(|n| proptest::collection::vec(number(), n))
        .prop_map(|v| format!("[{}]", v.join(", ")))
}

fn lesson_text() -> impl Strategy<Value = String> {
    (1usize..=3).prop_flat_map(|d| {
        let mass = prop_oneof![19 => number().prop_map(Some), 1 => Just(None)];
        let body = (mass, vector(d), proptest::option::weighted(0.15, vector(d)), proptest::bool::weighted(0.2));
        let spring = (0usize..3, 0usize..3, number(), proptest::option::of(number()), proptest::option::of(number()));
        let count = prop_oneof![
            9 => (1i64..30).prop_map(|n| n.to_string()),
            1 => proptest::sample::select(vec!["0", "-3", "1000001", "9223372036854775807", "1e12", "2.5"]).prop_map(str::to_owned),
        ];
        let chain = (0usize..3, 0usize..3, count, number(), number());
        (
            prop_oneof![9 => Just(d.to_string()), 1 => proptest::sample::select(vec!["0", "4", "-1", "2.5"]).prop_map(str::to_owned)],
            number(),
            proptest::option::of(number()),
            proptest::option::of(vector(d)),
            proptest::option::weighted(0.3, number()),
            proptest::sample::select(vec!["", "", "", "view = \"xy\"", "view = \"phase\"", "view = \"xt\"", "exact = \"harmonic\"", "exact = \"free-fall\"", "bogus = 1"]),
            proptest::collection::vec(body, 3..6),
            proptest::collection::vec(spring, 0..6),
            proptest::collection::vec(chain, 0..2),
        )
            .prop_map(move |(dims, dt, duration, gravity, drag, extra, bodies, springs, chains)| {
                let _ = d;
                let mut t = format!("[lesson]\nid = \"f\"\ntitle = \"t\"\nsummary = \"s\"\n[sim]\ndimensions = {dims}\ndt = {dt}\n{extra}\n");
                if let Some(x) = duration {
                    t += &format!("duration = {x}\n");
                }
                if let Some(g) = gravity {
                    t += &format!("gravity = {g}\n");
                }
                if let Some(x) = drag {
                    t += &format!("drag = {x}\n");
                }
                for (i, (mass, position, velocity, fixed)) in bodies.iter().enumerate() {
                    t += &format!("[[body]]\nname = \"b{i}\"\nposition = {position}\nfixed = {fixed}\n");
                    if let Some(m) = mass {
                        t += &format!("mass = {m}\n");
                    }
                    if let Some(v) = velocity {
                        t += &format!("velocity = {v}\n");
                    }
                }
                for (a, b, k, l, c) in springs {
                    t += &format!("[[spring]]\nbetween = [\"b{a}\", \"b{b}\"]\nstiffness = {k}\n");
                    if let Some(l) = l {
                        t += &format!("rest_length = {l}\n");
                    }
                    if let Some(c) = c {
                        t += &format!("damping = {c}\n");
                    }
                }
                for (a, b, count, mass, k) in chains {
                    t += &format!("[[chain]]\nfrom = \"b{a}\"\nto = \"b{b}\"\ncount = {count}\nmass = {mass}\nstiffness = {k}\n");
                }
                t
            })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// A few cases in every `cargo test`; CI runs the ignored long version below.
    #[test]
    fn structured_quick(text in lesson_text()) {
        survives(&text, "fuzz.toml");
    }
}

proptest! {
    #[test]
    #[ignore = "long: CI runs it with PROPTEST_CASES set"]
    fn structured(text in lesson_text()) {
        survives(&text, "fuzz.toml");
    }
}

/// The generator reaches the core: a good share of its lessons are valid.
#[test]
fn the_generator_makes_valid_lessons_too() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let results: Vec<_> = (0..400)
        .map(|_| Lesson::parse(&lesson_text().new_tree(&mut runner).unwrap().current(), "f"))
        .collect();
    let valid = results.iter().filter(|r| r.is_ok()).count();
    assert!(
        valid >= 20,
        "only {valid} of 400 generated lessons are valid"
    );
}

//! The built-in lessons, the lesson parser's robustness, and physical invariants on random scenes.

use crate::common;

use proptest::prelude::*;
use ruch::core::{Integrator, Vector, VerletStart};
use ruch::lesson::{BUILTIN, ExactFit, Lesson, View, builtin};
use ruch::run::Run;

#[test]
fn every_builtin_lesson_is_valid_and_matches_its_file() {
    let mut ids: Vec<&str> = BUILTIN.iter().map(|(id, _)| *id).collect();
    for (id, source) in BUILTIN {
        let lesson = builtin(id).unwrap();
        assert_eq!(lesson.id, *id);
        assert!(lesson.text.lines().count() >= 10, "{id} has a lesson text");
        let on_disk = std::fs::read_to_string(format!("lessons/{id}.toml")).unwrap();
        assert_eq!(on_disk, *source, "{id} is embedded from lessons/{id}.toml");
    }
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), BUILTIN.len(), "ids are unique");
}

#[test]
fn the_three_seed_lessons() {
    let free_fall = builtin("free-fall").unwrap();
    assert_eq!(
        (free_fall.dimensions, free_fall.exact),
        (2, Some(ExactFit::FreeFall))
    );
    assert_eq!(free_fall.gravity[1], -9.81);
    let oscillator = builtin("oscillator").unwrap();
    assert_eq!((oscillator.dimensions, oscillator.view), (1, View::Phase));
    assert!(matches!(oscillator.exact, Some(ExactFit::Harmonic { .. })));
    let chain = builtin("spring-chain").unwrap();
    assert_eq!((chain.bodies.len(), chain.springs.len()), (22, 21));
}

#[test]
fn every_lesson_file_in_the_folder_is_built_in() {
    let mut files: Vec<String> = std::fs::read_dir("lessons")
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let mut ids: Vec<String> = BUILTIN.iter().map(|(id, _)| format!("{id}.toml")).collect();
    ids.sort();
    assert_eq!(files, ids);
}

#[test]
fn a_fixed_body_never_moves() {
    let lesson = builtin("spring-chain").unwrap();
    let mut run = Run::new(
        lesson.scene::<2>(),
        &Integrator::all(VerletStart::Taylor),
        lesson.dt,
    );
    for _ in 0..2000 {
        run.step();
    }
    for lane in &run.lanes {
        assert_eq!(
            lane.state.position()[0],
            Vector::<2>::new(-5.0, 5.0),
            "{}",
            lane.integrator.name()
        );
        assert_eq!(lane.state.position()[1], Vector::<2>::new(5.0, 5.0));
        assert_eq!(lane.state.velocity()[0], Vector::<2>::zeros());
    }
}

fn valid_sources() -> Vec<String> {
    BUILTIN.iter().map(|(_, s)| s.to_string()).collect()
}

/// What `Lesson::parse(text, origin)` promises either way: a lesson that keeps validation's
/// invariants, or an error that names `origin` and, where it has a place, points inside `text`.
fn check_parse(text: &str, origin: &str) -> Result<(), TestCaseError> {
    match Lesson::parse(text, origin) {
        Ok(l) => {
            let d = l.dimensions;
            prop_assert!((1..=3).contains(&d), "dimensions {d}");
            prop_assert!(l.dt.is_finite() && l.dt > 0.0, "dt {}", l.dt);
            prop_assert!(l.duration.is_finite() && l.duration > 0.0);
            prop_assert!(l.drag.is_finite() && l.drag >= 0.0);
            prop_assert!(l.bodies.iter().any(|b| b.mass.is_some()), "a movable body");
            // Finite, and padded with zeros beyond the lesson's dimension.
            let tame = |v: &[f64; 3]| v.iter().all(|x| x.is_finite()) && v[d..] == [0.0; 3][d..];
            prop_assert!(tame(&l.gravity));
            for b in &l.bodies {
                prop_assert!(tame(&b.position) && tame(&b.velocity), "{b:?}");
                prop_assert!(b.mass.is_none_or(|m| m.is_finite() && m > 0.0), "{b:?}");
            }
            for s in &l.springs {
                prop_assert!(s.a < l.bodies.len() && s.b < l.bodies.len() && s.a != s.b);
                // A rest length taken from far-apart bodies may overflow to ∞, but is never NaN.
                let finite = s.stiffness.is_finite() && s.damping.is_finite();
                prop_assert!(
                    finite && s.stiffness.min(s.damping).min(s.rest_length) >= 0.0,
                    "{s:?}"
                );
            }
            if let Some(ExactFit::Harmonic { body, spring }) = l.exact {
                prop_assert!(body < l.bodies.len() && spring < l.springs.len());
            }
        }
        Err(e) => {
            let shown = e.to_string();
            prop_assert_eq!(&e.origin, origin);
            match e.location {
                Some((line, column)) => {
                    let prefix = format!("{origin}:{line}:{column}: ");
                    prop_assert!(shown.starts_with(&prefix), "{shown}");
                    let Some(at) = text.split('\n').nth(line.wrapping_sub(1)) else {
                        return Err(TestCaseError::fail(format!("{shown}: no line {line}")));
                    };
                    let width = at.chars().count() + 1;
                    prop_assert!(
                        (1..=width).contains(&column),
                        "{shown}: line {line} is {at:?}"
                    );
                }
                None => prop_assert!(shown.starts_with(&format!("{origin}: ")), "{shown}"),
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Arbitrary text: never a panic, and whatever comes back keeps [`check_parse`]'s promises.
    #[test]
    fn the_parser_keeps_its_promises_on_arbitrary_text(text in "\\PC{0,400}") {
        check_parse(&text, "random.toml")?;
    }

    /// Valid files with a slice cut out, a slice repeated or a byte replaced: never a panic, every
    /// error names the file and points inside it, and every lesson that parses keeps the invariants.
    #[test]
    fn the_parser_keeps_its_promises_on_mutated_lessons(
        which in 0usize..3, at in 0.0f64..1.0, len in 0usize..40,
        mutation in 0u8..3, byte in proptest::sample::select(b"=[]{}\"',.-0123456789e \nabcxyz".to_vec()),
    ) {
        let source = &valid_sources()[which];
        let mut bytes = source.as_bytes().to_vec();
        let start = (at * bytes.len() as f64) as usize;
        let end = (start + len).min(bytes.len());
        match mutation {
            0 => { bytes.drain(start..end); }
            1 => { let copy = bytes[start..end].to_vec(); bytes.splice(start..start, copy); }
            _ => { if start < bytes.len() { bytes[start] = byte; } }
        }
        check_parse(&String::from_utf8_lossy(&bytes), "mutated.toml")?;
    }

    /// Springs only exchange momentum: a free chain without gravity keeps Σ m·v to roundoff.
    #[test]
    fn springs_conserve_momentum(
        bodies in proptest::collection::vec((0.1f64..5.0, -3.0f64..3.0, -3.0f64..3.0, -1.0f64..1.0, -1.0f64..1.0), 2..8),
        stiffness in 0.5f64..50.0, damping in 0.0f64..2.0, linear in any::<bool>(),
    ) {
        let mut text = String::from("[lesson]\nid = \"p\"\ntitle = \"p\"\nsummary = \"p\"\n[sim]\ndimensions = 2\ndt = 0.001\n");
        for (i, (m, x, y, vx, vy)) in bodies.iter().enumerate() {
            text += &format!("[[body]]\nname = \"b{i}\"\nmass = {m:?}\nposition = [{x:?}, {y:?}]\nvelocity = [{vx:?}, {vy:?}]\n");
        }
        for i in 1..bodies.len() {
            let rest = if linear { "rest_length = 0.0\n" } else { "" };
            text += &format!("[[spring]]\nbetween = [\"b{}\", \"b{i}\"]\nstiffness = {stiffness:?}\ndamping = {damping:?}\n{rest}", i - 1);
        }
        let lesson = common::lesson(&text);
        let mut run = Run::new(lesson.scene::<2>(), &Integrator::all(VerletStart::Taylor), 0.001);
        let momentum = |run: &Run<2>, lane: usize| -> Vector<2> {
            run.lanes[lane].state.velocity().iter().zip(run.scene.bodies.mass()).map(|(v, m)| v * *m).sum()
        };
        let p0 = momentum(&run, 0);
        for _ in 0..500 {
            run.step();
        }
        let scale = bodies.iter().map(|b| b.0 * (b.3.abs() + b.4.abs())).sum::<f64>() + 1.0;
        for lane in 0..3 {
            prop_assert!((momentum(&run, lane) - p0).norm() < 1e-10 * scale * (1.0 + stiffness));
        }
    }
}

/// Every claim a built-in lesson's text makes holds, measured by the code `run`, `report` and
/// `stability` use.
#[test]
fn every_builtin_expectation_holds() {
    for (id, _) in ruch::lesson::BUILTIN {
        let lesson = ruch::lesson::builtin(id).unwrap();
        assert!(
            !lesson.expectations.is_empty(),
            "{id} makes no checked claim"
        );
        let failures = ruch::expect::check(&lesson).unwrap();
        assert!(
            failures.is_empty(),
            "{}",
            failures
                .iter()
                .map(|f| f.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        );
    }
}

/// braid's text gives Euler-Cromer's limit as the header shows it there (issue #21: it said
/// "ω_max·dt ≈ 2" where the header shows 1.60): 23.6 ms, ω_max·dt = 1.60, the fastest mode's
/// damping ratio 0.23.
#[test]
fn braids_text_gives_euler_cromers_limit_as_the_header_shows_it() {
    let lesson = builtin("braid").unwrap();
    ruch::with_dimension!(lesson.dimensions, D => {
        let scene = lesson.scene::<D>();
        let limit = ruch::stability::Analysis::of(&scene)
            .theory(Integrator::EulerCromer, lesson.dt)
            .dt()
            .unwrap();
        let omega_dt = scene.highest_frequency().unwrap() * limit;
        // Euler-Cromer's limit is ω·dt = 2(√(1 + ζ²) − ζ) for the fastest mode's ζ.
        let zeta = (4.0 - omega_dt * omega_dt) / (4.0 * omega_dt);
        for said in [
            format!("up to {:.1} ms", limit * 1e3),
            format!("ω_max·dt = {omega_dt:.2} in the header"),
            format!("ζ = {zeta:.2}"),
        ] {
            assert!(lesson.text.contains(&said), "{said:?} is not in braid's text");
        }
    });
}

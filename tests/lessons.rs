//! The built-in lessons, the lesson parser's robustness, and physical invariants on random scenes.

mod common;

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
            lane.state.position[0],
            Vector::<2>::new(-5.0, 5.0),
            "{}",
            lane.integrator.name()
        );
        assert_eq!(lane.state.position[1], Vector::<2>::new(5.0, 5.0));
        assert_eq!(lane.state.velocity[0], Vector::<2>::zeros());
    }
}

fn valid_sources() -> Vec<String> {
    BUILTIN.iter().map(|(_, s)| s.to_string()).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn the_parser_never_panics_on_arbitrary_text(text in "\\PC{0,400}") {
        let _ = Lesson::parse(&text, "random.toml");
    }

    /// Valid files with a slice cut out, a slice repeated or a byte replaced: errors, never panics,
    /// and every error names the file.
    #[test]
    fn the_parser_never_panics_on_mutated_lessons(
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
        let text = String::from_utf8_lossy(&bytes);
        if let Err(e) = Lesson::parse(&text, "mutated.toml") {
            prop_assert!(e.to_string().starts_with("mutated.toml"));
        }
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
            run.lanes[lane].state.velocity.iter().zip(&run.scene.bodies.mass).map(|(v, m)| v * *m).sum()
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

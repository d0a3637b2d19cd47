//! A claim whose quantity has no value says why, in the words `ruch check` prints, instead of
//! "measured NaN": each case where a measurement would be NaN or infinite.

use crate::common;

/// What `ruch check` prints of `text`'s failed claims, a line each.
fn failures(text: &str) -> Vec<String> {
    let lesson = common::lesson(text);
    let failures = ruch::expect::check(&lesson).unwrap();
    failures.iter().map(ToString::to_string).collect()
}

/// A 1-D lesson of `bodies` (TOML tables), run for `duration` s at `dt`, and one claim.
fn lesson(dt: f64, duration: f64, bodies: &str, claim: &str) -> String {
    format!(
        "[lesson]\nid = \"t\"\ntitle = \"t\"\nsummary = \"t\"\n[sim]\ndimensions = 1\ndt = {dt:?}\n\
         duration = {duration:?}\n{bodies}\n[[expect]]\n{claim}\n"
    )
}

/// A bob on a spring without rest_length: the spring rests at the length it starts at, so the
/// scene is static and its energy 0 J from start to end.
const STATIC: &str = "[[body]]\nname = \"anchor\"\nfixed = true\nposition = [0.0]\n\
    [[body]]\nname = \"bob\"\nmass = 1.0\nposition = [1.0]\n\
    [[spring]]\nbetween = [\"anchor\", \"bob\"]\nstiffness = 4.0";

#[test]
fn energy_ratio_of_a_static_scene_is_0_over_0() {
    let text = lesson(
        0.05,
        2.0,
        STATIC,
        "integrator = \"verlet\"\nquantity = \"energy_ratio\"\nabove = 2",
    );
    assert_eq!(
        failures(&text),
        [
            "test.toml:22:12: expectation failed: verlet energy_ratio after 40 steps at dt = \
             0.05 s: no E/E₀: E₀ = 0 J and E = 0 J at the end, and 0/0 is undefined (a scene \
             that starts at rest with its forces in balance stays so, and a spring without \
             rest_length rests at the length it starts at); claim energy_error, which is \
             measured against the scene's energy scale when E₀ = 0, or kinetic_energy, expected \
             above 2e0"
        ]
    );
}

/// A ball at rest at the height of zero potential: E₀ = 0 J, and Euler's energy is not 0 J
/// after a fall (E = m·g·h_error = 4.811805 J after 10 steps of 0.1 s).
#[test]
fn energy_ratio_from_no_energy_is_e_over_0() {
    let ball = "[[body]]\nname = \"ball\"\nmass = 1.0\nposition = [0.0]";
    let text = lesson(
        0.1,
        1.0,
        ball,
        "integrator = \"euler\"\nquantity = \"energy_ratio\"\nabove = 2",
    )
    .replace("duration", "gravity = [-9.81]\nduration");
    assert_eq!(
        failures(&text),
        [
            "test.toml:16:12: expectation failed: euler energy_ratio after 10 steps at dt = \
             0.1 s: no E/E₀: E₀ = 0 J and E = 4.811805e0 J at the end, and E/0 is undefined; \
             claim energy_error, which is measured against the scene's energy scale when E₀ = \
             0, or kinetic_energy, expected above 2e0"
        ]
    );
}

/// A mass and a stiffness of 10²⁹⁰ (ω = 2 rad/s) under Euler at ω·dt = 10: the speed grows
/// tenfold a step, and m·v² leaves a float's range near v = 10¹⁰, long before a position or
/// a velocity reaches 10¹⁵⁰ (or the force k·x overflows), so the run goes on.
#[test]
fn an_energy_beyond_a_floats_range_is_no_measurement() {
    let heavy = "[[body]]\nname = \"anchor\"\nfixed = true\nposition = [0.0]\n\
        [[body]]\nname = \"bob\"\nmass = 1e290\nposition = [1.0]\n\
        [[spring]]\nbetween = [\"anchor\", \"bob\"]\nstiffness = 4e290\nrest_length = 0.0";
    for quantity in ["energy_ratio", "energy_error", "kinetic_energy"] {
        let claim = format!("integrator = \"euler\"\nquantity = \"{quantity}\"\nbelow = 2");
        assert_eq!(
            failures(&lesson(5.0, 50.0, heavy, &claim)),
            [format!(
                "test.toml:23:12: expectation failed: euler {quantity} after 10 steps at dt = \
                 5 s: no energy to measure: it left a float's range during the run (E = inf J at \
                 the end) while every position and velocity stayed below 1e150, as a large mass \
                 or stiffness times a square does, expected below 2e0"
            )]
        );
    }
}

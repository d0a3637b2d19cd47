use super::*;

const VALID: &str = r#"
[lesson]
id = "t"
title = "T"
summary = "s"
[sim]
dimensions = 2
dt = 0.1
[[body]]
name = "a"
fixed = true
position = [0, 0]
[[body]]
name = "b"
mass = 1
position = [1, 0]
"#;

fn error(text: &str) -> String {
    lesson(text, "t.toml").unwrap_err().to_string()
}

#[test]
fn a_valid_lesson_parses() {
    let l = lesson(VALID, "t.toml").unwrap();
    assert_eq!((l.dimensions, l.view, l.duration), (2, View::Xy, 10.0));
    assert_eq!(l.bodies[0].mass, None);
}

#[test]
fn errors_point_at_line_and_column() {
    assert_eq!(
        error(&VALID.replace("mass = 1", "mass = -1")),
        "t.toml:15:8: body \"b\": mass must be a finite number > 0 (it is -1)"
    );
    assert_eq!(
        error(&VALID.replace("position = [1, 0]", "position = [1]")),
        "t.toml:16:12: body \"b\": position needs 2 numbers (the lesson is 2-D), it has 1"
    );
    assert!(
        error(&VALID.replace("dt = 0.1", "dt = nan"))
            .starts_with("t.toml:8:6: dt must be a finite")
    );
}

#[test]
fn unknown_keys_are_rejected() {
    let e = error(&VALID.replace("mass = 1", "mas = 1"));
    assert!(e.starts_with("t.toml:15:1: unknown field `mas`"), "{e}");
}

#[test]
fn springs_must_name_known_bodies() {
    let e = error(&format!(
        "{VALID}[[spring]]\nbetween = [\"a\", \"c\"]\nstiffness = 1\n"
    ));
    assert_eq!(e, "t.toml:18:17: no body is named \"c\"");
}

#[test]
fn duplicate_names_are_rejected() {
    let e = error(&VALID.replace("name = \"b\"", "name = \"a\""));
    assert_eq!(e, "t.toml:14:8: two bodies are named \"a\"");
}

#[test]
fn huge_chains_are_refused_before_allocation() {
    let e = error(&format!(
        "{VALID}[[chain]]\nfrom = \"a\"\nto = \"b\"\ncount = 1000000000000\nmass = 1\nstiffness = 1\n"
    ));
    assert!(e.contains("at most 1000000 are allowed"), "{e}");
}

#[test]
fn chains_join_their_ends() {
    let l = lesson(
        &format!(
            "{VALID}[[chain]]\nfrom = \"a\"\nto = \"b\"\ncount = 3\nmass = 0.5\nstiffness = 2\n"
        ),
        "t",
    )
    .unwrap();
    assert_eq!(l.bodies.len(), 5);
    assert_eq!(l.bodies[2].name, "a-b.1");
    assert_eq!(l.bodies[3].position, [0.5, 0.0, 0.0]);
    let ends: Vec<_> = l.springs.iter().map(|s| (s.a, s.b)).collect();
    assert_eq!(ends, [(0, 2), (2, 3), (3, 4), (4, 1)]);
    assert!(l.springs.iter().all(|s| s.rest_length == 0.25));
}

#[test]
fn expectations_are_validated_where_they_stand() {
    let claim = |body: &str| format!("{VALID}[[expect]]\n{body}");
    let l = lesson(
        &claim("integrator = \"all\"\nquantity = \"energy_error\"\nbelow = 0.1\n"),
        "t",
    )
    .unwrap();
    assert_eq!(l.expectations[0].integrators.len(), 3);
    assert_eq!(l.expectations[0].steps, 100);
    assert_eq!(l.expectations[0].location, (19, 12));
    assert_eq!(
        error(&claim(
            "integrator = \"rk5\"\nquantity = \"energy_error\"\nbelow = 0.1\n"
        )),
        "t.toml:18:14: expectation: integrator \"rk5\" must be euler, euler-cromer, verlet, rk4, yoshida4, implicit-euler, implicit-midpoint, xpbd or all"
    );
    assert!(
        error(&claim(
            "integrator = \"euler\"\nquantity = \"energy_error\"\nvalue = 1.0\n"
        ))
        .contains("a `value` needs a `tolerance`")
    );
    assert!(
        error(&claim(
            "integrator = \"euler\"\nquantity = \"distance\"\nbelow = 1.0\n"
        ))
        .contains("`versus`")
    );
    assert!(
        error(&claim(
            "integrator = \"euler\"\nquantity = \"position_error\"\nbelow = 1.0\n"
        ))
        .contains("exact solution")
    );
    assert!(
        error(&claim(
            "integrator = \"euler\"\nquantity = \"overflowed\"\nvalue = 1.0\n"
        ))
        .contains("true or false")
    );
}

#[test]
fn exact_solutions_must_fit() {
    let e = error(&VALID.replace("dt = 0.1", "dt = 0.1\nexact = \"harmonic\""));
    assert!(e.contains("needs exactly one spring"), "{e}");
    let e = error(&VALID.replace("dt = 0.1", "dt = 0.1\nexact = \"nonsense\""));
    assert!(
        e.starts_with("t.toml:9:9: unknown variant `nonsense`"),
        "{e}"
    );
}

#[test]
fn panes_name_methods_once() {
    let with = |panes: &str| VALID.replace("dt = 0.1", &format!("dt = 0.1\npanes = {panes}"));
    let l = lesson(&with(r#"["xpbd", "verlet"]"#), "t.toml").unwrap();
    assert_eq!(l.panes, [Integrator::XPBD, Integrator::VERLET]);
    assert!(lesson(VALID, "t.toml").unwrap().panes.is_empty());
    assert_eq!(
        error(&with("[]")),
        "t.toml:9:9: panes must name at least one method"
    );
    let e = error(&with(r#"["verlet", "leapfrog"]"#));
    assert!(
        e.starts_with("t.toml:9:20: panes: \"leapfrog\" is not a method; one of euler, "),
        "{e}"
    );
    assert_eq!(
        error(&with(r#"["rk4", "rk4"]"#)),
        "t.toml:9:17: panes: \"rk4\" is named twice"
    );
}

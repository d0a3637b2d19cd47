//! Work bounded by what it costs: every search and every check refuses, before any work, what
//! it could not finish in its stated budget, and what it takes on ends.

use crate::hostile::{ruch, temp_lesson};

/// A 2-D rope of `beads` between two anchors, with `claims` after it.
fn rope(beads: usize, claims: &str) -> String {
    format!(
        "[lesson]\nid = \"rope\"\ntitle = \"t\"\nsummary = \"s\"\n\
         [sim]\ndimensions = 2\ndt = 0.001\nduration = 1.0\ngravity = [0.0, -9.81]\n\
         [[body]]\nname = \"left\"\nfixed = true\nposition = [-5.0, 5.0]\n\
         [[body]]\nname = \"right\"\nfixed = true\nposition = [5.0, 5.0]\n\
         [[chain]]\nfrom = \"left\"\nto = \"right\"\ncount = {beads}\nmass = 0.05\n\
         stiffness = 200.0\ndamping = 0.1\n{claims}"
    )
}

/// The equilibrium's dense systems would take 12.8 GB for 20,000 beads (the process aborted):
/// the search is refused by its degrees of freedom, before anything is allocated.
#[test]
fn stability_refuses_a_scene_too_big_for_its_equilibrium() {
    let path = temp_lesson("rope-20000.toml", &rope(20_000, ""));
    let o = ruch(&["stability", &path]);
    assert_eq!(o.status.code(), Some(1), "{}{}", o.stdout, o.stderr);
    assert!(
        o.stderr
            .contains("40000 degrees of freedom (movable bodies × dimensions); a stability search takes at most 1500"),
        "{}",
        o.stderr
    );
}

/// A `theory_dt` claim on such a scene fails with the reason, where the search aborted.
#[test]
fn a_theory_claim_on_a_big_scene_fails_with_the_reason() {
    let claim = "[[expect]]\nintegrator = \"verlet\"\nquantity = \"theory_dt\"\nvalue = 0.01\ntolerance = 0.01\n";
    let path = temp_lesson("rope-theory.toml", &rope(20_000, claim));
    let o = ruch(&["check", &path]);
    assert_eq!(o.status.code(), Some(1), "{}{}", o.stdout, o.stderr);
    assert!(
        o.stdout.contains(
            "40000 degrees of freedom; linear theory is computed for at most 200, expected"
        ),
        "{}",
        o.stdout
    );
}

/// The oscillator: one body, an anchor and a spring, three force terms.
const OSCILLATOR: &str = "[lesson]\nid = \"o\"\ntitle = \"t\"\nsummary = \"s\"\n\
    [sim]\ndimensions = 1\ndt = 0.05\nduration = 20.0\n\
    [[body]]\nname = \"anchor\"\nfixed = true\nposition = [0.0]\n\
    [[body]]\nname = \"bob\"\nmass = 1.0\nposition = [1.0]\n\
    [[spring]]\nbetween = [\"anchor\", \"bob\"]\nstiffness = 4.0\nrest_length = 0.0\n";

fn claim(integrator: &str, quantity: &str, steps: u64) -> String {
    format!(
        "[[expect]]\nintegrator = \"{integrator}\"\nquantity = \"{quantity}\"\nsteps = {steps}\nbelow = 1.0\n"
    )
}

/// 10¹² steps were accepted (about 37 hours): the claims' work is counted first, and a lesson
/// beyond the budget is refused with its sum and its costliest claim.
#[test]
fn check_refuses_claims_beyond_its_work_budget_before_any_work() {
    // 3 force terms × 1 evaluation a step: 333,333,334 steps are 2 evaluations over 10⁹.
    let text = format!(
        "{OSCILLATOR}{}{}",
        claim("euler", "energy_error", 1000),
        claim("euler-cromer", "energy_error", 333_333_334)
    );
    let path = temp_lesson("over-budget.toml", &text);
    let o = ruch(&["check", &path]);
    assert_eq!(o.status.code(), Some(1), "{}{}", o.stdout, o.stderr);
    assert!(
        o.stdout.contains(&format!(
            "{path}: the claims ask for 1000003002 force-term evaluations; `ruch check` takes at most 1000000000 a lesson"
        )) && o.stdout.contains("energy_error over 333333334 steps"),
        "{}",
        o.stdout
    );
    let path = temp_lesson(
        "trillion.toml",
        &format!(
            "{OSCILLATOR}{}",
            claim("rk4", "energy_error", 1_000_000_000_000)
        ),
    );
    let o = ruch(&["check", &path]);
    assert_eq!(o.status.code(), Some(1), "{}{}", o.stdout, o.stderr);
    assert!(
        o.stdout.contains("12000000000000 force-term evaluations"),
        "{}",
        o.stdout
    );
}

/// Many claims on the same limit measure it once: 2,000 `stable_dt` claims took a search each.
#[test]
fn a_limit_many_claims_name_is_measured_once() {
    let claim = "[[expect]]\nintegrator = \"euler-cromer\"\nquantity = \"stable_dt\"\nvalue = 1.0\ntolerance = 0.01\n\
                 [[expect]]\nintegrator = \"euler-cromer\"\nquantity = \"theory_dt\"\nvalue = 1.0\ntolerance = 0.01\n";
    let path = temp_lesson(
        "repeated.toml",
        &format!("{OSCILLATOR}{}", claim.repeat(1000)),
    );
    // A search takes about a second: 2,000 of them would overrun `ruch`'s deadline of a minute.
    let o = ruch(&["check", &path]);
    assert_eq!(o.status.code(), Some(0), "{}{}", o.stdout, o.stderr);
    assert!(o.stdout.contains("2000 expectations"), "{}", o.stdout);
}

/// A damper of 1.79·10³⁰⁸ N·s/m: the step's eigenvalues do not converge, and every bisection
/// step tried 1,000·n QR iterations again (over 900 s). The first failure ends the search.
#[test]
fn an_eigenproblem_that_does_not_converge_says_so_at_once() {
    let text = ruch::lesson::BUILTIN
        .iter()
        .find(|(id, _)| *id == "jelly-cube")
        .unwrap()
        .1;
    let damped = text.replacen("damping = 0.5", "damping = 1.79e308", 1);
    assert_ne!(damped, text);
    let claims = damped.find("[[expect]]").unwrap();
    let lesson = format!(
        "{}[[expect]]\nintegrator = \"euler-cromer\"\nquantity = \"theory_dt\"\nvalue = 0.01\ntolerance = 0.01\n",
        &damped[..claims]
    );
    let path = temp_lesson("stiff-damper.toml", &lesson);
    let o = ruch(&["check", &path]);
    assert_eq!(o.status.code(), Some(1), "{}{}", o.stdout, o.stderr);
    assert!(
        o.stdout
            .contains("the eigenvalues of the linearised step at dt = ")
            && o.stdout.contains(" s did not converge"),
        "{}",
        o.stdout
    );
}

/// A damper of 10³⁰⁸ N·s/m overflows the linearised step: theory says it could not find its
/// eigenvalues, and nothing panics (nalgebra's SVD did, sorting NaN singular values).
#[test]
fn a_linearised_step_that_overflows_is_no_panic() {
    let o = ruch(&[
        "stability",
        "tests/fuzz-corpus/damping-overflows-the-linearisation.toml",
    ]);
    assert!(o.status.success(), "{}", o.stderr);
    assert!(
        o.stdout
            .contains("did not converge, or the step overflowed"),
        "{}",
        o.stdout
    );
}

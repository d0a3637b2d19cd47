//! From the file as written to a [`Lesson`]: every check, each error pointing at its value.

use std::collections::HashMap;

use toml::Spanned;

use super::schema::{self, LessonFile};
use super::source::Source;
use super::wording;
use super::{
    BodyDef, Bound, ExactFit, ExactKind, Expectation, Lesson, LessonError, MAX_BODIES, Quantity,
    SpringDef, View,
};
use crate::core::{Integrator, VerletStart};
use crate::units;

/// The body names, each with its index in the lesson's bodies.
type Index = HashMap<String, usize>;

/// What `[sim]` settles for the rest of the file and for the [`Lesson`].
struct Sim {
    dimensions: usize,
    dt: f64,
    duration: f64,
    gravity: [f64; 3],
    drag: f64,
    view: View,
}

/// Validates lesson text table by table, in the order its errors are reported.
pub(super) fn lesson(text: &str, origin: &str) -> Result<Lesson, LessonError> {
    let src = Source { text, origin };
    let file = parse(&src)?;
    meta(&src, &file.lesson)?;
    let sim = sim(&src, file.sim.get_ref())?;
    let capacity = body_count(&src, &file)?;
    let (mut bodies, mut index) = bodies(&src, &file.body, sim.dimensions, capacity)?;
    let mut springs = springs(&src, &file.spring, &index, &bodies)?;
    for c in &file.chain {
        chain(&src, c, &mut index, &mut bodies, &mut springs)?;
    }
    any_movable(&src, &bodies, &file.sim)?;
    finite_energy(&src, &file, &bodies, &springs, &sim.gravity)?;
    let exact = exact(
        &src,
        file.sim.get_ref().exact.as_ref(),
        &bodies,
        &springs,
        sim.drag,
    )?;
    let expectations = file
        .expect
        .iter()
        .map(|e| expectation(&src, e, &sim, exact.is_some()))
        .collect::<Result<_, _>>()?;
    let meta = file.lesson;
    Ok(Lesson {
        id: meta.id.into_inner(),
        title: meta.title.into_inner(),
        summary: meta.summary.into_inner(),
        text: meta.text.map(Spanned::into_inner).unwrap_or_default(),
        origin: origin.to_owned(),
        dimensions: sim.dimensions,
        dt: sim.dt,
        duration: sim.duration,
        gravity: sim.gravity,
        drag: sim.drag,
        view: sim.view,
        exact,
        bodies,
        springs,
        expectations,
    })
}

/// The TOML text as the schema's tables: bad syntax, unknown keys and wrong types end here, a
/// wrong type said in the lesson's words (see [`wording`]).
fn parse(src: &Source) -> Result<LessonFile, LessonError> {
    toml::from_str(src.text).map_err(|e| {
        let message = e.message().trim_end();
        match e.span() {
            Some(span) => {
                let message = wording::wrong_type(src.text, &span, message)
                    .unwrap_or_else(|| message.to_owned());
                src.error(span, message)
            }
            None => LessonError::new(src.origin, None, message),
        }
    })
}

/// `[lesson]`: an id of a-z, 0-9 and '-', a title and summary that are not blank, and no
/// control characters in the text people read.
fn meta(src: &Source, meta: &schema::Meta) -> Result<(), LessonError> {
    let id = meta.id.get_ref();
    if id.is_empty()
        || !id
            .bytes()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == b'-')
    {
        return Err(src.at(
            &meta.id,
            format!("lesson id {id:?} may use only a-z, 0-9 and '-'"),
        ));
    }
    for (field, name) in [(&meta.title, "title"), (&meta.summary, "summary")] {
        if field.get_ref().trim().is_empty() {
            return Err(src.at(field, format!("the lesson {name} must not be empty")));
        }
        src.printable(field, &format!("the lesson {name}"), false)?;
    }
    match &meta.text {
        Some(text) => src.printable(text, "the lesson text", true),
        None => Ok(()),
    }
}

/// `[sim]` but for `exact`, which needs the bodies and springs: see [`exact`].
fn sim(src: &Source, sim: &schema::Sim) -> Result<Sim, LessonError> {
    let dimensions = match *sim.dimensions.get_ref() {
        d @ 1..=3 => d as usize,
        d => {
            return Err(src.at(
                &sim.dimensions,
                format!("dimensions must be 1, 2 or 3 (it is {d})"),
            ));
        }
    };
    let dt = src.positive(&sim.dt, "dt")?;
    let duration = match &sim.duration {
        Some(d) => src.positive(d, "duration")?,
        None => 10.0,
    };
    match crate::run::steps_for(duration, dt) {
        Err(_) => {
            return Err(src.at(
                &sim.dt,
                format!(
                    "duration / dt is {:.3e} steps; at most 1e12 are allowed",
                    duration / dt
                ),
            ));
        }
        Ok(0) => {
            return Err(src.at(
                &sim.dt,
                format!(
                    "duration / dt rounds to 0 steps (duration {} s, dt {} s): a run would take no step",
                    units::precise(duration),
                    units::precise(dt)
                ),
            ));
        }
        Ok(_) => {}
    }
    let gravity = match &sim.gravity {
        Some(g) => src.vector(g, "gravity", dimensions)?,
        None => [0.0; 3],
    };
    let drag = src.non_negative(sim.drag.as_ref(), "drag")?;
    let view = match &sim.view {
        Some(v) if *v.get_ref() == View::Xy && dimensions == 1 => {
            return Err(src.at(
                v,
                "view \"xy\" needs at least 2 dimensions; use \"xt\" or \"phase\" in 1-D",
            ));
        }
        Some(v) => *v.get_ref(),
        None if dimensions == 1 => View::Xt,
        None => View::Xy,
    };
    Ok(Sim {
        dimensions,
        dt,
        duration,
        gravity,
        drag,
        view,
    })
}

/// The bodies the lesson will have, `[[body]]` and those its `[[chain]]`s generate, refused
/// beyond [`MAX_BODIES`] before anything is allocated.
fn body_count(src: &Source, file: &LessonFile) -> Result<usize, LessonError> {
    // Counted in u64 with saturation: `count = 9223372036854775807` is an error, not an overflow.
    let generated = file
        .chain
        .iter()
        .map(|c| u64::try_from(*c.get_ref().count.get_ref()).unwrap_or(0))
        .fold(0u64, u64::saturating_add);
    let total = generated.saturating_add(file.body.len() as u64);
    if total > MAX_BODIES as u64 {
        let span = file.chain.first().map_or(0..0, |c| c.span());
        return Err(src.error(
            span,
            format!("the lesson would have {total} bodies; at most {MAX_BODIES} are allowed"),
        ));
    }
    Ok(total as usize)
}

/// `[[body]]`, in a vector with room for `capacity` bodies, and the index of their names.
fn bodies(
    src: &Source,
    file: &[Spanned<schema::Body>],
    dimensions: usize,
    capacity: usize,
) -> Result<(Vec<BodyDef>, Index), LessonError> {
    let mut bodies = Vec::with_capacity(capacity);
    let mut index = Index::new();
    for spanned in file {
        let body = body(src, spanned, dimensions)?;
        let name = &spanned.get_ref().name;
        if index.insert(body.name.clone(), bodies.len()).is_some() {
            return Err(src.at(name, format!("two bodies are named {:?}", name.get_ref())));
        }
        bodies.push(body);
    }
    Ok((bodies, index))
}

/// One `[[body]]`: its name, a mass unless fixed, and vectors of the lesson's dimension.
fn body(
    src: &Source,
    spanned: &Spanned<schema::Body>,
    dimensions: usize,
) -> Result<BodyDef, LessonError> {
    let b = spanned.get_ref();
    let name = b.name.get_ref();
    check_name(src, &b.name)?;
    let at = |what: &str| format!("body {name:?}: {what}");
    let mass = match (&b.mass, b.fixed) {
        (Some(m), false) => Some(src.positive(m, &at("mass"))?),
        // A fixed body's mass is unused, but a wrong one is still an error.
        (Some(m), true) => {
            src.positive(m, &at("mass"))?;
            None
        }
        (None, true) => None,
        (None, false) => return Err(src.at(spanned, at("needs a mass (or fixed = true)"))),
    };
    let position = src.state_vector(&b.position, &at("position"), dimensions)?;
    let velocity = match &b.velocity {
        Some(v) => src.state_vector(v, &at("velocity"), dimensions)?,
        None => [0.0; 3],
    };
    if b.fixed && velocity != [0.0; 3] {
        return Err(src.at(
            b.velocity.as_ref().unwrap_or(&b.position),
            at("a fixed body cannot have a velocity"),
        ));
    }
    Ok(BodyDef {
        name: name.clone(),
        mass,
        position,
        velocity,
    })
}

/// `[[spring]]`: each between two different named bodies, its rest length by default their
/// distance.
fn springs(
    src: &Source,
    file: &[Spanned<schema::Spring>],
    index: &Index,
    bodies: &[BodyDef],
) -> Result<Vec<SpringDef>, LessonError> {
    let mut springs = Vec::new();
    for spanned in file {
        let s = spanned.get_ref();
        let ends = s.between.get_ref();
        let [a, b] = ends.as_slice() else {
            return Err(src.at(
                &s.between,
                format!(
                    "a spring is between exactly 2 bodies (this names {})",
                    ends.len()
                ),
            ));
        };
        let (ia, ib) = (lookup(src, index, a)?, lookup(src, index, b)?);
        if ia == ib {
            return Err(src.at(
                &s.between,
                format!(
                    "a spring needs two different bodies (both ends are {:?})",
                    a.get_ref()
                ),
            ));
        }
        let label = format!("spring {:?}–{:?}", a.get_ref(), b.get_ref());
        let stiffness = src.non_negative(Some(&s.stiffness), &format!("{label}: stiffness"))?;
        let rest_length = match &s.rest_length {
            Some(l) => src.length(l, &format!("{label}: rest_length"))?,
            None => distance(&bodies[ia].position, &bodies[ib].position),
        };
        let damping = src.non_negative(s.damping.as_ref(), &format!("{label}: damping"))?;
        springs.push(SpringDef {
            a: ia,
            b: ib,
            stiffness,
            rest_length,
            damping,
        });
    }
    Ok(springs)
}

/// One `[[chain]]`: `count` equal bodies evenly spaced from `from` to `to`, added to `bodies` and
/// `index`, and the `count + 1` equal springs that join them, added to `springs`.
fn chain(
    src: &Source,
    spanned: &Spanned<schema::Chain>,
    index: &mut Index,
    bodies: &mut Vec<BodyDef>,
    springs: &mut Vec<SpringDef>,
) -> Result<(), LessonError> {
    let c = spanned.get_ref();
    let (from, to) = (lookup(src, index, &c.from)?, lookup(src, index, &c.to)?);
    let label = format!("chain {:?}–{:?}", c.from.get_ref(), c.to.get_ref());
    let count = match *c.count.get_ref() {
        n @ 1.. => n as usize,
        n => {
            return Err(src.at(
                &c.count,
                format!("{label}: count must be at least 1 (it is {n})"),
            ));
        }
    };
    let mass = src.positive(&c.mass, &format!("{label}: mass"))?;
    let stiffness = src.non_negative(Some(&c.stiffness), &format!("{label}: stiffness"))?;
    let damping = src.non_negative(c.damping.as_ref(), &format!("{label}: damping"))?;
    let (start, end) = (bodies[from].position, bodies[to].position);
    let rest_length = distance(&start, &end) / (count + 1) as f64;
    let spring = |a, b| SpringDef {
        a,
        b,
        stiffness,
        rest_length,
        damping,
    };
    let mut previous = from;
    for i in 1..=count {
        let name = format!("{}-{}.{i}", c.from.get_ref(), c.to.get_ref());
        let f = i as f64 / (count + 1) as f64;
        let position = std::array::from_fn(|k| start[k] + (end[k] - start[k]) * f);
        if index.insert(name.clone(), bodies.len()).is_some() {
            return Err(src.at(
                spanned,
                format!("{label}: generated body {name:?} clashes with a body of that name"),
            ));
        }
        bodies.push(BodyDef {
            name,
            mass: Some(mass),
            position,
            velocity: [0.0; 3],
        });
        springs.push(spring(previous, bodies.len() - 1));
        previous = bodies.len() - 1;
    }
    springs.push(spring(previous, to));
    Ok(())
}

/// At least one body, declared or generated, that can move; checked once the chains are in.
fn any_movable(
    src: &Source,
    bodies: &[BodyDef],
    sim: &Spanned<schema::Sim>,
) -> Result<(), LessonError> {
    if bodies.iter().any(|b| b.mass.is_some()) {
        Ok(())
    } else {
        Err(src.at(
            sim,
            "the lesson needs at least one movable body (one with a mass and not fixed)",
        ))
    }
}

/// The initial energy, term by term and in total, must be a number: a mass of 1e308 moving at
/// 1e100 m/s has an infinite kinetic energy, and a run would print `inf` from step 0. The error
/// points at the body or spring whose term overflows (at its `[[chain]]` for generated ones).
fn finite_energy(
    src: &Source,
    file: &LessonFile,
    bodies: &[BodyDef],
    springs: &[SpringDef],
    gravity: &[f64; 3],
) -> Result<(), LessonError> {
    let dot = |a: &[f64; 3], b: &[f64; 3]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let kinetic = |b: &BodyDef| {
        b.mass
            .map_or(0.0, |m| 0.5 * m * dot(&b.velocity, &b.velocity))
    };
    let weight = |b: &BodyDef| b.mass.map_or(0.0, |m| -m * dot(gravity, &b.position));
    let stored = |s: &SpringDef| {
        let (a, b) = (&bodies[s.a].position, &bodies[s.b].position);
        let law = crate::core::SpringLaw {
            stiffness: s.stiffness,
            rest_length: s.rest_length,
            damping: s.damping,
        };
        law.potential(crate::core::Vector::<3>::from_fn(|i, _| b[i] - a[i]))
    };
    // Where generated bodies and springs come from: chain k made `count` of each, plus a spring.
    let chain_of = |mut i: usize, extra: usize| {
        file.chain.iter().find(|c| {
            let made = *c.get_ref().count.get_ref() as usize + extra;
            let here = i < made;
            i = i.saturating_sub(made);
            here
        })
    };
    let place = |declared: Option<std::ops::Range<usize>>,
                 generated: Option<&Spanned<schema::Chain>>| {
        declared
            .or_else(|| generated.map(Spanned::span))
            .unwrap_or(0..0)
    };
    let overflow = "its initial energy overflows (it is not a finite number)";
    if let Some((i, b)) = bodies
        .iter()
        .enumerate()
        .find(|(_, b)| !(kinetic(b) + weight(b)).is_finite())
    {
        let declared = file.body.get(i).map(Spanned::span);
        let generated = chain_of(i.saturating_sub(file.body.len()), 0);
        return Err(src.error(
            place(declared, generated),
            format!(
                "body {:?}: {overflow}: mass, velocity or height too large",
                b.name
            ),
        ));
    }
    if let Some((i, s)) = springs
        .iter()
        .enumerate()
        .find(|(_, s)| !stored(s).is_finite())
    {
        let declared = file.spring.get(i).map(Spanned::span);
        let generated = chain_of(i.saturating_sub(file.spring.len()), 1);
        return Err(src.error(
            place(declared, generated),
            format!(
                "spring {:?}–{:?}: {overflow}: stiffness or stretch too large",
                bodies[s.a].name, bodies[s.b].name
            ),
        ));
    }
    let kinetic: f64 = bodies.iter().map(kinetic).sum();
    let potential =
        bodies.iter().map(weight).sum::<f64>() + springs.iter().map(stored).sum::<f64>();
    if (kinetic + potential).is_finite() {
        Ok(())
    } else {
        Err(LessonError::new(
            src.origin,
            None,
            "the scene's initial energy overflows (its terms are finite, their sum is not)",
        ))
    }
}

/// `exact` of `[sim]`: the closed form asked for, if any, fitted to the finished scene.
fn exact(
    src: &Source,
    kind: Option<&Spanned<ExactKind>>,
    bodies: &[BodyDef],
    springs: &[SpringDef],
    drag: f64,
) -> Result<Option<ExactFit>, LessonError> {
    let Some(kind) = kind else {
        return Ok(None);
    };
    fit(kind.get_ref(), bodies, springs, drag)
        .map(Some)
        .map_err(|why| {
            src.at(
                kind,
                format!(
                    "exact = {:?} does not fit this scene: {why}",
                    kind_name(kind.get_ref())
                ),
            )
        })
}

/// One `[[expect]]`: known methods, a dt > 0, one of `at` and `steps`, a bound that fits the
/// quantity, and what the quantity needs (an exact solution, a second method).
fn expectation(
    src: &Source,
    spanned: &Spanned<schema::Expect>,
    sim: &Sim,
    has_exact: bool,
) -> Result<Expectation, LessonError> {
    use schema::ExpectValue;
    let e = spanned.get_ref();
    let fail = |message: String| src.at(spanned, format!("expectation: {message}"));
    let method = |name: &Spanned<String>| {
        Integrator::from_name(name.get_ref()).ok_or_else(|| {
            src.at(
                name,
                format!(
                    "expectation: integrator {:?} must be {} or all",
                    name.get_ref(),
                    Integrator::with_references(VerletStart::Taylor)
                        .map(Integrator::name)
                        .join(", ")
                ),
            )
        })
    };
    let integrators = match e.integrator.get_ref().as_str() {
        "all" => Integrator::all(VerletStart::Taylor).to_vec(),
        _ => vec![method(&e.integrator)?],
    };
    let quantity = *e.quantity.get_ref();
    let versus = e.versus.as_ref().map(method).transpose()?;
    if (quantity == Quantity::Distance) != versus.is_some() {
        return Err(fail(
            "`versus` (a second method) goes with quantity \"distance\" and only with it".into(),
        ));
    }
    if quantity == Quantity::PositionError && !has_exact {
        return Err(fail(
            "position_error needs a lesson with an exact solution".into(),
        ));
    }
    let dt = match &e.dt {
        Some(dt) => src.positive(dt, "expectation: dt")?,
        None => sim.dt,
    };
    let steps = match (&e.at, &e.steps) {
        (Some(_), Some(steps)) => {
            return Err(src.at(steps, "expectation: give `at` or `steps`, not both"));
        }
        (Some(at), None) => {
            let at = src.number(at, "expectation: at", ">= 0", |x| x >= 0.0)?;
            crate::run::steps_for(at, dt).map_err(|why| fail(why.to_string()))?
        }
        (None, Some(steps)) => u64::try_from(*steps.get_ref())
            .ok()
            .filter(|&n| n <= crate::run::MAX_STEPS)
            .ok_or_else(|| src.at(steps, "expectation: steps must be between 0 and 1e12"))?,
        (None, None) => {
            crate::run::steps_for(sim.duration, dt).map_err(|why| fail(why.to_string()))?
        }
    };
    let positive = |x: &Option<Spanned<f64>>, what: &str| {
        x.as_ref()
            .map(|x| {
                src.number(
                    x,
                    &format!("expectation: {what}"),
                    "(finite)",
                    f64::is_finite,
                )
            })
            .transpose()
    };
    let (tolerance, above, below) = (
        positive(&e.tolerance, "tolerance")?,
        positive(&e.above, "above")?,
        positive(&e.below, "below")?,
    );
    let bound = match (&e.value, tolerance, above, below) {
        (Some(v), tolerance, None, None) => match v.get_ref() {
            ExpectValue::Flag(flag) if quantity == Quantity::Overflowed && tolerance.is_none() => {
                Bound::Is(*flag)
            }
            ExpectValue::Number(value) if quantity != Quantity::Overflowed && value.is_finite() => {
                Bound::Near {
                    value: *value,
                    tolerance: tolerance.filter(|t| *t >= 0.0).ok_or_else(|| {
                        fail("a `value` needs a `tolerance` >= 0 (relative)".into())
                    })?,
                }
            }
            _ if quantity == Quantity::Overflowed => {
                return Err(src.at(v, "expectation: overflowed takes value = true or false"));
            }
            _ => return Err(src.at(v, "expectation: value must be a finite number")),
        },
        (None, None, above, below)
            if quantity != Quantity::Overflowed && (above.is_some() || below.is_some()) =>
        {
            Bound::Between { above, below }
        }
        _ => {
            return Err(fail(format!(
                "{} needs {}",
                quantity.name(),
                if quantity == Quantity::Overflowed {
                    "value = true or false"
                } else {
                    "value and tolerance, or below and/or above"
                }
            )));
        }
    };
    // The claim is named by its quantity, where the reader's eye goes.
    let span = src.at(&e.quantity, "");
    Ok(Expectation {
        integrators,
        versus,
        dt,
        steps,
        quantity,
        bound,
        location: span.location.unwrap_or((0, 0)),
    })
}

fn check_name(src: &Source, name: &Spanned<String>) -> Result<(), LessonError> {
    let n = name.get_ref();
    if n.trim().is_empty() || n.chars().any(char::is_control) {
        return Err(src.at(
            name,
            format!("body name {n:?} must be non-empty and printable"),
        ));
    }
    Ok(())
}

fn lookup(
    src: &Source,
    index: &HashMap<String, usize>,
    name: &Spanned<String>,
) -> Result<usize, LessonError> {
    index
        .get(name.get_ref())
        .copied()
        .ok_or_else(|| src.at(name, format!("no body is named {:?}", name.get_ref())))
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

fn kind_name(kind: &ExactKind) -> &'static str {
    match kind {
        ExactKind::FreeFall => "free-fall",
        ExactKind::Harmonic => "harmonic",
    }
}

/// Whether the closed form of `kind` describes this scene, and how.
fn fit(
    kind: &ExactKind,
    bodies: &[BodyDef],
    springs: &[SpringDef],
    drag: f64,
) -> Result<ExactFit, &'static str> {
    match kind {
        ExactKind::FreeFall if !springs.is_empty() => Err("free fall has no springs"),
        ExactKind::FreeFall if drag > 0.0 => Err("free fall has no drag"),
        ExactKind::FreeFall => Ok(ExactFit::FreeFall),
        ExactKind::Harmonic => {
            let mut movable = bodies
                .iter()
                .enumerate()
                .filter(|(_, b)| b.mass.is_some())
                .map(|(i, _)| i);
            let (Some(body), None) = (movable.next(), movable.next()) else {
                return Err("the harmonic solution needs exactly one movable body");
            };
            let [s] = springs else {
                return Err("the harmonic solution needs exactly one spring");
            };
            if s.a != body && s.b != body {
                return Err("the spring must hold the movable body");
            }
            if s.rest_length != 0.0 {
                return Err("the spring must be linear (rest_length = 0)");
            }
            if s.stiffness <= 0.0 {
                return Err("the spring needs a stiffness > 0");
            }
            Ok(ExactFit::Harmonic { body, spring: 0 })
        }
    }
}

#[cfg(test)]
mod tests {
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
            "t.toml:18:14: expectation: integrator \"rk5\" must be euler, euler-cromer, verlet, rk4, yoshida4 or all"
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
}

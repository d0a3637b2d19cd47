//! From the file as written to a [`Lesson`]: every check, each error pointing at its value.

use std::collections::HashMap;

use toml::Spanned;

use super::budget;
use super::printable::first_unprintable;
use super::schema::{self, LessonFile};
use super::source::Source;
use super::wording;
use super::{
    BodyDef, Bound, ExactFit, ExactKind, Expectation, Lesson, LessonError, MAX_BODIES, Quantity,
    SpringDef, View, escape_controls,
};
use crate::core::Integrator;
use crate::units;

mod contact;
mod energy;
mod exact;
mod expect;
mod gravitation;
mod time;

use energy::finite_energy;
use exact::exact;
use expect::expectation;
use gravitation::gravitation;
use time::{Table, periodic};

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
    panes: Vec<Integrator>,
}

/// Validates lesson text table by table, in the order its errors are reported.
pub(super) fn lesson(text: &str, origin: &str) -> Result<Lesson, LessonError> {
    let src = Source::new(text, origin);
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
    let d = sim.dimensions;
    let drives = periodic(&src, &file.drive, Table::Drive, &index, &bodies, d)?;
    let shakes = periodic(&src, &file.shake, Table::Shake, &index, &bodies, d)?;
    let gravitation = gravitation(&src, &file, &index, &bodies)?;
    let radii = contact::radii(&src, &file)?;
    let contacts = contact::contacts(&src, &file, &radii, &index, &bodies, d)?;
    let bounces = contacts.as_ref().is_some_and(|c| {
        c.walls
            .first()
            .is_some_and(|w| (0..3).map(|k| w.normal[k] * sim.gravity[k]).sum::<f64>() < 0.0)
    });
    let allows = expect::Contacts {
        declared: contacts.is_some(),
        bounces,
    };
    let exact = exact(
        &src,
        file.sim.get_ref().exact.as_ref(),
        exact::Scene {
            bodies: &bodies,
            springs: &springs,
            drives: &drives,
            shakes: &shakes,
            gravitation: &gravitation,
            drag: sim.drag,
        },
    )?;
    let expectations = file
        .expect
        .iter()
        .map(|e| {
            let resonant = matches!(exact, Some(ExactFit::Harmonic { .. })) && drives.len() == 1;
            expectation(
                &src,
                e,
                &sim,
                exact.is_some(),
                !gravitation.is_empty(),
                resonant,
                allows,
            )
        })
        .collect::<Result<_, _>>()?;
    let meta = file.lesson;
    Ok(Lesson {
        id: meta.id.into_inner(),
        title: meta.title.into_inner(),
        summary: meta.summary.into_inner(),
        text: meta.text.map(Spanned::into_inner).unwrap_or_default(),
        origin: escape_controls(origin),
        dimensions: sim.dimensions,
        dt: sim.dt,
        duration: sim.duration,
        gravity: sim.gravity,
        drag: sim.drag,
        view: sim.view,
        panes: sim.panes,
        exact,
        bodies,
        springs,
        drives,
        shakes,
        gravitation,
        contacts,
        expectations,
    })
}

/// The TOML text as the schema's tables, refused beyond [`budget::PARSE_BUDGET`] before toml
/// builds them: bad syntax, unknown keys and wrong types end here, a wrong type said in the
/// lesson's words (see [`wording`]).
fn parse(src: &Source) -> Result<LessonFile, LessonError> {
    budget::within(src)?;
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
    match crate::scene::steps_for(duration, dt) {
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
    let panes = match &sim.panes {
        Some(names) => panes(src, names)?,
        None => Vec::new(),
    };
    Ok(Sim {
        dimensions,
        dt,
        duration,
        gravity,
        drag,
        view,
        panes,
    })
}

/// `[sim] panes`: one or more methods, each named once.
fn panes(
    src: &Source,
    names: &Spanned<Vec<Spanned<String>>>,
) -> Result<Vec<Integrator>, LessonError> {
    if names.get_ref().is_empty() {
        return Err(src.at(names, "panes must name at least one method"));
    }
    let mut panes = Vec::new();
    for name in names.get_ref() {
        let Some(method) = Integrator::from_name(name.get_ref()) else {
            let known = Integrator::EVERY.map(Integrator::name).join(", ");
            return Err(src.at(
                name,
                format!(
                    "panes: {:?} is not a method; one of {known}",
                    name.get_ref()
                ),
            ));
        };
        if panes.contains(&method) {
            return Err(src.at(name, format!("panes: {:?} is named twice", name.get_ref())));
        }
        panes.push(method);
    }
    Ok(panes)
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

fn check_name(src: &Source, name: &Spanned<String>) -> Result<(), LessonError> {
    let n = name.get_ref();
    if n.trim().is_empty() || first_unprintable(n, false).is_some() {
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

#[cfg(test)]
mod tests;

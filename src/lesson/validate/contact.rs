//! `[[wall]]`, the bodies' `radius` and `[[collide]]`: the collisions a lesson declares.

use toml::Spanned;

use super::{BodyDef, Index, LessonError, Source, lookup, schema};
use crate::lesson::{ContactsDef, WallDef};

/// The most bodies one `[[collide]]` may list: a step finds its colliding pairs by a broad phase,
/// but validation checks every pair once for an overlap at the start (5·10⁷ at the limit).
pub const MAX_COLLIDING: usize = 10_000;

/// The collisions of the lesson, `None` where it declares none: every wall's normal is not zero
/// (it is made of length 1) and its restitution in [0, 1]; every radius is > 0; every body
/// `[[collide]]` lists has a radius and is in no other `[[collide]]`; no movable body starts inside a wall nor two colliding bodies
/// overlapping. Forces of time and exact solutions are refused beside collisions: an impact
/// restarts the step at its own clock, and no closed form here knows of impacts.
pub(super) fn contacts(
    src: &Source,
    file: &schema::LessonFile,
    radius: &[Option<f64>],
    index: &Index,
    bodies: &[BodyDef],
    dimensions: usize,
) -> Result<Option<ContactsDef>, LessonError> {
    let has_radius = radius.iter().any(Option::is_some);
    if file.wall.is_empty() && file.collide.is_empty() && !has_radius {
        if let Some(model) = &file.sim.get_ref().contact {
            return Err(src.at(
                model,
                "contact names a contact model, but the lesson declares no [[wall]], \
                 [[collide]] or radius",
            ));
        }
        return Ok(None);
    }
    let sim = file.sim.get_ref();
    if let Some(exact) = &sim.exact {
        return Err(src.at(
            exact,
            "exact: no closed-form solution here knows of impacts; leave exact out of a lesson \
             with collisions",
        ));
    }
    if let Some(table) = file.drive.first().or(file.shake.first()) {
        return Err(src.at(
            table,
            "forces of time ([[drive]], [[shake]]) cannot be combined with collisions yet: an \
             impact restarts a step on its own clock",
        ));
    }
    let radius: Vec<f64> = radius.iter().map(|r| r.unwrap_or(0.0)).collect();
    let mut walls = Vec::with_capacity(file.wall.len());
    for spanned in &file.wall {
        let wall = wall(src, spanned, dimensions)?;
        for (b, body) in bodies.iter().enumerate() {
            let gap = (0..3)
                .map(|k| wall.normal[k] * (body.position[k] - wall.point[k]))
                .sum::<f64>()
                - radius[b];
            if body.mass.is_some() && gap < 0.0 {
                return Err(src.at(
                    spanned,
                    format!(
                        "body {:?} starts inside this wall ({} m behind its surface)",
                        body.name,
                        crate::units::precise(-gap)
                    ),
                ));
            }
        }
        walls.push(wall);
    }
    let mut group = vec![None; bodies.len()];
    let mut restitutions = Vec::with_capacity(file.collide.len());
    for (table, spanned) in file.collide.iter().enumerate() {
        let c = spanned.get_ref();
        let names = c.bodies.get_ref();
        if names.len() < 2 {
            return Err(src.at(
                &c.bodies,
                format!(
                    "collide needs at least 2 bodies to collide with each other (this names {})",
                    names.len()
                ),
            ));
        }
        if names.len() > MAX_COLLIDING {
            return Err(src.at(
                &c.bodies,
                format!(
                    "collide lists {} bodies; at most {MAX_COLLIDING} may collide with each \
                     other (every pair is checked for an overlap at the start)",
                    names.len()
                ),
            ));
        }
        let restitution = restitution(src, c.restitution.as_ref(), "collide: restitution")?;
        let mut listed: Vec<usize> = Vec::with_capacity(names.len());
        for name in names {
            let body = lookup(src, index, name)?;
            if listed.contains(&body) {
                return Err(src.at(name, format!("collide names {:?} twice", name.get_ref())));
            }
            if group[body].is_some() {
                return Err(src.at(
                    name,
                    format!(
                        "collide: body {:?} is in another [[collide]] already (a body collides \
                         with one group)",
                        name.get_ref()
                    ),
                ));
            }
            if radius[body] == 0.0 {
                return Err(src.at(
                    name,
                    format!(
                        "collide: body {:?} needs a radius to collide as a sphere",
                        name.get_ref()
                    ),
                ));
            }
            for &other in &listed {
                let (p, q) = (bodies[other].position, bodies[body].position);
                let distance = (0..3).map(|k| (q[k] - p[k]).powi(2)).sum::<f64>().sqrt();
                if distance < radius[body] + radius[other] {
                    return Err(src.at(
                        name,
                        format!(
                            "collide: {:?} and {:?} start overlapping ({} m apart, radii {} + {} m)",
                            bodies[other].name,
                            bodies[body].name,
                            crate::units::precise(distance),
                            crate::units::precise(radius[other]),
                            crate::units::precise(radius[body])
                        ),
                    ));
                }
            }
            listed.push(body);
        }
        for &body in &listed {
            group[body] = Some(table);
        }
        restitutions.push(restitution);
    }
    Ok(Some(ContactsDef {
        model: sim
            .contact
            .as_ref()
            .map(|m| *m.get_ref())
            .unwrap_or_default(),
        walls,
        radius,
        group,
        restitution: restitutions,
    }))
}

/// One `[[wall]]`: a point, a normal that is not zero (made of length 1), a restitution.
fn wall(
    src: &Source,
    spanned: &Spanned<schema::Wall>,
    dimensions: usize,
) -> Result<WallDef, LessonError> {
    let w = spanned.get_ref();
    let point = src.state_vector(&w.point, "wall: point", dimensions)?;
    let normal = src.state_vector(&w.normal, "wall: normal", dimensions)?;
    // Scaled by its largest component first, so that a normal of 1e200 has a length.
    let largest = normal.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let normal = normal.map(|x| if largest > 0.0 { x / largest } else { x });
    let length = normal.iter().map(|x| x * x).sum::<f64>().sqrt();
    if length == 0.0 {
        return Err(src.at(
            &w.normal,
            "wall: normal must not be zero (it points out of the wall, to where bodies stay)",
        ));
    }
    Ok(WallDef {
        point,
        normal: normal.map(|x| x / length),
        restitution: restitution(src, w.restitution.as_ref(), "wall: restitution")?,
    })
}

/// A restitution e ∈ [0, 1], 1 (elastic) by default.
fn restitution(src: &Source, value: Option<&Spanned<f64>>, what: &str) -> Result<f64, LessonError> {
    value.map_or(Ok(1.0), |e| {
        src.number(e, what, "in [0, 1]", |x| (0.0..=1.0).contains(&x))
    })
}

/// Each body's radius, `None` for a point: `[[body]]`'s own, then each `[[chain]]`'s for the
/// bodies it generates, in the order validation added them.
pub(super) fn radii(
    src: &Source,
    file: &schema::LessonFile,
) -> Result<Vec<Option<f64>>, LessonError> {
    let mut radii = Vec::new();
    for b in &file.body {
        let b = b.get_ref();
        let what = format!("body {:?}: radius", b.name.get_ref());
        radii.push(radius(src, b.radius.as_ref(), &what)?);
    }
    for c in &file.chain {
        let c = c.get_ref();
        let what = format!("chain {:?}–{:?}: radius", c.from.get_ref(), c.to.get_ref());
        let r = radius(src, c.radius.as_ref(), &what)?;
        let count = usize::try_from(*c.count.get_ref()).unwrap_or(0);
        radii.extend(std::iter::repeat_n(r, count));
    }
    Ok(radii)
}

/// A `radius`: a finite number > 0 below the largest distance a state may hold.
fn radius(
    src: &Source,
    value: Option<&Spanned<f64>>,
    what: &str,
) -> Result<Option<f64>, LessonError> {
    value
        .map(|r| {
            src.number(r, what, "> 0", |x| {
                x > 0.0 && x < crate::core::DIVERGED_BEYOND
            })
        })
        .transpose()
}

//! `[[gravitation]]`: bodies that attract each other by Newton's law.

use toml::Spanned;

use super::{BodyDef, Index, LessonError, Source, lookup, schema};
use crate::lesson::{GRAVITATIONAL_CONSTANT, GravitationDef, MAX_GRAVITATING};

/// The most attracting pairs of all `[[gravitation]]` tables together: one table of
/// [`MAX_GRAVITATING`] bodies.
const MAX_PAIRS: usize = MAX_GRAVITATING * (MAX_GRAVITATING - 1) / 2;

/// Every `[[gravitation]]`: at least two different bodies, each with a mass (a fixed body keeps
/// the one it was given for this), a constant G > 0 (SI's by default) and a softening ε ≥ 0; with
/// ε = 0, no two of them may start at the same place, where the attraction is infinite.
pub(super) fn gravitation(
    src: &Source,
    file: &schema::LessonFile,
    index: &Index,
    bodies: &[BodyDef],
) -> Result<Vec<GravitationDef>, LessonError> {
    let mut pairs = 0;
    let mut groups = Vec::with_capacity(file.gravitation.len());
    for spanned in &file.gravitation {
        let group = group(src, spanned, file, index, bodies)?;
        pairs += group.bodies.len() * (group.bodies.len() - 1) / 2;
        if pairs > MAX_PAIRS {
            return Err(src.at(
                spanned,
                format!(
                    "the [[gravitation]] tables so far have {pairs} attracting pairs; at most \
                     {MAX_PAIRS} are allowed (every pair is a term of every force evaluation)"
                ),
            ));
        }
        groups.push(group);
    }
    Ok(groups)
}

fn group(
    src: &Source,
    spanned: &Spanned<schema::Gravitation>,
    file: &schema::LessonFile,
    index: &Index,
    bodies: &[BodyDef],
) -> Result<GravitationDef, LessonError> {
    let g = spanned.get_ref();
    let names = g.bodies.get_ref();
    if names.len() < 2 {
        return Err(src.at(
            &g.bodies,
            format!(
                "gravitation needs at least 2 bodies to attract each other (this names {})",
                names.len()
            ),
        ));
    }
    if names.len() > MAX_GRAVITATING {
        return Err(src.at(
            &g.bodies,
            format!(
                "gravitation lists {} bodies; at most {MAX_GRAVITATING} may attract each other \
                 (every pair is a term of every force evaluation)",
                names.len()
            ),
        ));
    }
    let mut listed: Vec<usize> = Vec::with_capacity(names.len());
    let mut masses = Vec::with_capacity(names.len());
    for name in names {
        let body = lookup(src, index, name)?;
        if listed.contains(&body) {
            return Err(src.at(
                name,
                format!("gravitation names {:?} twice", name.get_ref()),
            ));
        }
        // A fixed body's mass is not in its BodyDef: it is read from the file, where it was
        // checked to be positive.
        let mass = bodies[body].mass.or_else(|| {
            file.body
                .get(body)
                .and_then(|b| b.get_ref().mass.as_ref().map(|m| *m.get_ref()))
        });
        let Some(mass) = mass else {
            return Err(src.at(
                name,
                format!(
                    "gravitation: the fixed body {:?} needs a mass to attract with",
                    name.get_ref()
                ),
            ));
        };
        listed.push(body);
        masses.push(mass);
    }
    let constant = match &g.constant {
        Some(c) => src.positive(c, "gravitation: constant")?,
        None => GRAVITATIONAL_CONSTANT,
    };
    let softening = src.non_negative(g.softening.as_ref(), "gravitation: softening")?;
    // The pull and the potential at the start must be numbers: two bodies at one place without
    // softening, or masses so large that G·m_a·m_b/r² overflows, give none.
    for (i, &a) in listed.iter().enumerate() {
        for (j, &b) in listed.iter().enumerate().skip(i + 1) {
            let (p, q) = (bodies[a].position, bodies[b].position);
            let r2 =
                (0..3).map(|k| (q[k] - p[k]) * (q[k] - p[k])).sum::<f64>() + softening * softening;
            let pull = constant * masses[i] * masses[j] / r2;
            if r2 == 0.0 {
                return Err(src.at(
                    &g.bodies,
                    format!(
                        "gravitation: {:?} and {:?} start at the same place, where their \
                         attraction is infinite (give a softening > 0, or move one)",
                        bodies[a].name, bodies[b].name
                    ),
                ));
            }
            if !pull.is_finite() {
                return Err(src.at(
                    &g.bodies,
                    format!(
                        "gravitation: the pull between {:?} and {:?} at the start, \
                         G·m_a·m_b/r², is beyond a float's range",
                        bodies[a].name, bodies[b].name
                    ),
                ));
            }
        }
    }
    Ok(GravitationDef {
        bodies: listed,
        masses,
        constant,
        softening,
    })
}

//! `[[gravitation]]`: bodies that attract each other by Newton's law.

use toml::Spanned;

use super::{BodyDef, Index, LessonError, Source, lookup, schema};
use crate::lesson::{GRAVITATIONAL_CONSTANT, GravitationDef, MAX_GRAVITATING};

/// Every `[[gravitation]]`: at least two different bodies, each with a mass (a fixed body keeps
/// the one it was given for this), a constant G > 0 (SI's by default) and a softening ε ≥ 0; with
/// ε = 0, no two of them may start at the same place, where the attraction is infinite.
pub(super) fn gravitation(
    src: &Source,
    file: &schema::LessonFile,
    index: &Index,
    bodies: &[BodyDef],
) -> Result<Vec<GravitationDef>, LessonError> {
    file.gravitation
        .iter()
        .map(|spanned| group(src, spanned, file, index, bodies))
        .collect()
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
    if softening == 0.0 {
        for (i, &a) in listed.iter().enumerate() {
            if let Some(&b) = listed[i + 1..]
                .iter()
                .find(|&&b| bodies[b].position == bodies[a].position)
            {
                return Err(src.at(
                    &g.bodies,
                    format!(
                        "gravitation: {:?} and {:?} start at the same place, where their \
                         attraction is infinite (give a softening > 0, or move one)",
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

//! The initial energy must be a number, term by term: the error points at the body or spring
//! whose term overflows.

use toml::Spanned;

use super::schema::{self, LessonFile};
use super::{BodyDef, LessonError, Source, SpringDef};

/// The initial energy, term by term and in total, must be a number: a mass of 1e308 moving at
/// 1e100 m/s has an infinite kinetic energy, and a run would print `inf` from step 0. The error
/// points at the body or spring whose term overflows (at its `[[chain]]` for generated ones).
pub(super) fn finite_energy(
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

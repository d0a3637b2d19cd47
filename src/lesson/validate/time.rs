//! `[[drive]]` and `[[shake]]`: the forces of time, a periodic force on a movable body and a
//! periodic path for a fixed one, which share their keys.

use toml::Spanned;

use super::{BodyDef, Index, LessonError, Source, lookup, schema};
use crate::lesson::PeriodicDef;

/// Which of the two tables a [`schema::Periodic`] is.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Table {
    /// `[[drive]]`: a force on a movable body, its amplitude in newtons.
    Drive,
    /// `[[shake]]`: a fixed body's path, its amplitude in metres.
    Shake,
}

impl Table {
    fn name(self) -> &'static str {
        match self {
            Self::Drive => "drive",
            Self::Shake => "shake",
        }
    }
}

/// Every table of `table`'s kind, each on a body of the right kind, with a finite amplitude, a
/// direction that is not zero (the first axis unless given) and a finite Ω and φ; a body is
/// shaken by one table at most (two paths for one body cannot both be followed).
pub(super) fn periodic(
    src: &Source,
    file: &[Spanned<schema::Periodic>],
    table: Table,
    index: &Index,
    bodies: &[BodyDef],
    dimensions: usize,
) -> Result<Vec<PeriodicDef>, LessonError> {
    let mut defs: Vec<PeriodicDef> = Vec::with_capacity(file.len());
    for spanned in file {
        let p = spanned.get_ref();
        let body = lookup(src, index, &p.body)?;
        let name = p.body.get_ref();
        let label = format!("{} on {name:?}", table.name());
        let fixed = bodies[body].mass.is_none();
        match (table, fixed) {
            (Table::Drive, true) => {
                return Err(src.at(
                    &p.body,
                    format!(
                        "{label}: {name:?} is fixed, and no force moves a fixed body; move it on \
                         a path with [[shake]]"
                    ),
                ));
            }
            (Table::Shake, false) => {
                return Err(src.at(
                    &p.body,
                    format!(
                        "{label}: {name:?} moves under its forces; only a fixed body follows a \
                         path (push a movable one with [[drive]])"
                    ),
                ));
            }
            (Table::Shake, true) if defs.iter().any(|d| d.body == body) => {
                return Err(src.at(
                    &p.body,
                    format!("{label}: {name:?} is shaken by an earlier [[shake]] already"),
                ));
            }
            _ => {}
        }
        let amplitude = src.non_negative(Some(&p.amplitude), &format!("{label}: amplitude"))?;
        let direction = match &p.direction {
            Some(d) => {
                let v = src.vector(d, &format!("{label}: direction"), dimensions)?;
                let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                if !(norm > 0.0 && norm.is_finite()) {
                    return Err(src.at(
                        d,
                        format!("{label}: direction must not be zero (or too long to normalise)"),
                    ));
                }
                v.map(|x| x / norm)
            }
            None => [1.0, 0.0, 0.0],
        };
        let angular_frequency = src.non_negative(
            Some(&p.angular_frequency),
            &format!("{label}: angular_frequency"),
        )?;
        let phase = match &p.phase {
            Some(phase) => src.number(phase, &format!("{label}: phase"), "", |_| true)?,
            None => 0.0,
        };
        defs.push(PeriodicDef {
            body,
            amplitude: direction.map(|x| x * amplitude),
            angular_frequency,
            phase,
        });
    }
    Ok(defs)
}

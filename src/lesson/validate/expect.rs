//! `[[expect]]`: known methods, a dt, a step count, a bound that fits the quantity.

use toml::Spanned;

use super::schema;
use super::{Bound, Expectation, LessonError, Quantity, Sim, Source};
use crate::core::Integrator;

/// The highest bounce a claim may name: the heights before it are kept while the claim runs.
pub(super) const MAX_BOUNCE: usize = 1_000_000;

/// What a lesson's collisions allow claims about.
#[derive(Clone, Copy, Debug)]
pub(super) struct Contacts {
    /// The lesson declares collisions.
    pub declared: bool,
    /// It has a first wall with gravity toward it.
    pub bounces: bool,
}

/// One `[[expect]]`: known methods, a dt > 0, one of `at` and `steps`, a bound that fits the
/// quantity, and what the quantity needs (an exact solution, a second method, an orbit, one drive
/// on a harmonic scene).
pub(super) fn expectation(
    src: &Source,
    spanned: &Spanned<schema::Expect>,
    sim: &Sim,
    has_exact: bool,
    has_gravitation: bool,
    resonant: bool,
    contacts: Contacts,
) -> Result<Expectation, LessonError> {
    use schema::ExpectValue;
    let e = spanned.get_ref();
    let fail = |message: String| src.at(spanned, format!("expectation: {message}"));
    let names = Integrator::EVERY.map(Integrator::name).join(", ");
    // `integrator` names a method or `all`; `versus` one method, never `all`.
    let method = |name: &Spanned<String>, rule: &str| {
        Integrator::from_name(name.get_ref())
            .ok_or_else(|| src.at(name, format!("expectation: {rule}")))
    };
    let integrators = match e.integrator.get_ref().as_str() {
        name if name == Integrator::THREE_NAME => Integrator::THREE.to_vec(),
        name => vec![method(
            &e.integrator,
            &format!("integrator {name:?} must be {names} or all"),
        )?],
    };
    let quantity = *e.quantity.get_ref();
    let versus = e
        .versus
        .as_ref()
        .map(|v| {
            let rule = format!("versus {:?} must be one method: {names}", v.get_ref());
            method(v, &rule)
        })
        .transpose()?;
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
    if quantity == Quantity::AngularMomentumError && sim.dimensions == 1 {
        return Err(fail(
            "angular_momentum_error needs 2 or 3 dimensions (in 1-D nothing turns)".into(),
        ));
    }
    if matches!(quantity, Quantity::Precession | Quantity::Period)
        && !(has_gravitation && sim.dimensions >= 2)
    {
        return Err(fail(format!(
            "{} is of an orbit: it needs a [[gravitation]] and 2 or 3 dimensions",
            quantity.name()
        )));
    }
    if quantity == Quantity::ResonancePeak && !resonant {
        return Err(fail(
            "resonance_peak needs exactly one [[drive]] on a harmonic scene (exact = \"harmonic\")"
                .into(),
        ));
    }
    if quantity == Quantity::BounceHeight && !contacts.bounces {
        return Err(fail(
            "bounce_height needs a [[wall]] with gravity toward it (the first wall)".into(),
        ));
    }
    if quantity == Quantity::ImpactLosses && !contacts.declared {
        return Err(fail(
            "impact_losses needs collisions ([[wall]] or [[collide]])".into(),
        ));
    }
    let bounce = match (&e.bounce, quantity) {
        (None, _) => 0,
        (Some(n), Quantity::BounceHeight) => usize::try_from(*n.get_ref())
            .ok()
            .filter(|&n| n <= MAX_BOUNCE)
            .ok_or_else(|| {
                src.at(
                    n,
                    format!("expectation: bounce must be between 0 and {MAX_BOUNCE}"),
                )
            })?,
        (Some(n), _) => {
            return Err(src.at(
                n,
                "expectation: `bounce` goes with quantity \"bounce_height\" and only with it",
            ));
        }
    };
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
            crate::scene::steps_for(at, dt).map_err(|why| fail(why.to_string()))?
        }
        (None, Some(steps)) => u64::try_from(*steps.get_ref())
            .ok()
            .filter(|&n| n <= crate::scene::MAX_STEPS)
            .ok_or_else(|| src.at(steps, "expectation: steps must be between 0 and 1e12"))?,
        (None, None) => {
            crate::scene::steps_for(sim.duration, dt).map_err(|why| fail(why.to_string()))?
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
    Ok(Expectation {
        integrators,
        versus,
        dt,
        steps,
        quantity,
        bounce,
        bound,
        // The claim is named by its quantity, where the reader's eye goes.
        location: src.locate(e.quantity.span().start),
    })
}

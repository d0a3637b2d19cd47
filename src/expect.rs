//! A lesson's `[[expect]]` claims, measured with the code `run`, `report` and `stability` use.

use std::fmt;
use std::ops::ControlFlow;

use crate::core::motion::{Bounces, Pericentres, angular_momentum};
use crate::core::{EnergySample, EnergyTrace, Integrator, Vector};
use crate::lesson::{Bound, Expectation, Lesson, Quantity};
use crate::resonance::{PEAK_RUNS, Resonator, steady_amplitude};
use crate::run::Run;
use crate::scene::Scene;
use crate::stability::{Analysis, Criterion, Theory, limits};
use crate::with_dimension;

/// An expectation that did not hold, for one of its methods.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    pub origin: String,
    pub expectation: Expectation,
    pub integrator: Integrator,
    /// What was measured, or why nothing could be.
    pub measured: Result<f64, String>,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = &self.expectation;
        let (line, column) = e.location;
        let versus = e
            .versus
            .map_or(String::new(), |v| format!(" from {}", v.name()));
        write!(
            f,
            "{}:{line}:{column}: expectation failed: {} {}{versus} after {} steps at dt = {} s: ",
            self.origin,
            self.integrator.name(),
            e.quantity.name(),
            e.steps,
            e.dt
        )?;
        match &self.measured {
            Ok(value) if e.bound.holds(*value) => write!(
                f,
                "measured {value:e}, expected {}: it holds by less than {ROUNDOFF_MARGIN:e} of \
                 the bound, which is roundoff, not a claim (state a value with a tolerance, or a \
                 bound with a margin)",
                e.bound
            ),
            Ok(value) => write!(f, "measured {value:e}, expected {}", e.bound),
            Err(why) => write!(f, "{why}, expected {}", e.bound),
        }
    }
}

/// The most work the claims of one lesson may ask of `ruch check`, in force-term evaluations:
/// the steps of every run a claim makes times the force terms (bodies plus springs) times the
/// force evaluations of a step of each method it runs. Stability claims are not counted here:
/// a lesson's `theory_dt` and `stable_dt` are found once per method, however many claims ask,
/// each search bounded by its own [`Criterion`].
pub const MAX_CHECK_WORK: u128 = 1_000_000_000;

/// A lesson whose claims ask for more than [`MAX_CHECK_WORK`]: refused before any is measured.
#[derive(Clone, Debug, PartialEq)]
pub struct TooMuchWork {
    pub origin: String,
    /// The work all the claims ask for.
    pub work: u128,
    /// The claim that asks for the most.
    pub costliest: Box<Expectation>,
}

impl fmt::Display for TooMuchWork {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = &self.costliest;
        let (line, column) = e.location;
        write!(
            f,
            "{}: the claims ask for {} force-term evaluations; `ruch check` takes at most \
             {MAX_CHECK_WORK} a lesson, about 20 s (the costliest claim, at {line}:{column}: {} \
             over {} steps at dt = {} s)",
            self.origin,
            self.work,
            e.quantity.name(),
            e.steps,
            e.dt
        )
    }
}

impl std::error::Error for TooMuchWork {}

/// How far `nudged_distance`'s twin starts from the run: every movable body 10⁻⁹ m further along
/// the first axis.
pub const NUDGE: f64 = 1e-9;

/// The work of `e`'s runs (0 for a stability claim): see [`MAX_CHECK_WORK`].
pub fn work(lesson: &Lesson, e: &Expectation) -> u128 {
    if matches!(e.quantity, Quantity::StableDt | Quantity::TheoryDt) {
        return 0;
    }
    let terms = lesson.force_terms() as u128;
    let versus = e.versus.map_or(0, |v| v.force_evaluations());
    let twins = match e.quantity {
        Quantity::NudgedDistance => 2,
        Quantity::ResonancePeak => PEAK_RUNS as u32,
        _ => 1,
    };
    e.integrators
        .iter()
        .map(|i| u128::from(twins * i.force_evaluations() + versus))
        .sum::<u128>()
        * terms
        * u128::from(e.steps)
}

/// Every expectation of `lesson`, each method on its own; the ones that fail. Refused, before any
/// is measured, when they ask for more than [`MAX_CHECK_WORK`].
pub fn check(lesson: &Lesson) -> Result<Vec<Failure>, TooMuchWork> {
    let total: u128 = lesson.expectations.iter().map(|e| work(lesson, e)).sum();
    if let Some(costliest) = lesson
        .expectations
        .iter()
        .max_by_key(|e| work(lesson, e))
        .filter(|_| total > MAX_CHECK_WORK)
    {
        return Err(TooMuchWork {
            origin: lesson.origin.clone(),
            work: total,
            costliest: Box::new(costliest.clone()),
        });
    }
    let mut stability = Stability::default();
    Ok(lesson
        .expectations
        .iter()
        .flat_map(|e| e.integrators.iter().map(move |&i| (e, i)))
        .filter_map(|(e, integrator)| {
            let measured = stability.measure(lesson, e, integrator);
            let holds = measured
                .as_ref()
                .is_ok_and(|&value| e.bound.holds(value) && !within_roundoff(e.bound, value));
            (!holds).then(|| Failure {
                origin: lesson.origin.clone(),
                expectation: e.clone(),
                integrator,
                measured,
            })
        })
        .collect())
}

/// How close to an `above` or `below` bound, relative to it, a measured value may not be: the
/// roundoff of the millions of steps a claim runs (the oscillator's Verlet reaches its exact
/// maximum error of 0.0025 to 10⁻¹⁴ after 31,416 s).
pub const ROUNDOFF_MARGIN: f64 = 1e-9;

/// Whether `measured` lies within [`ROUNDOFF_MARGIN`] of one of the bound's ends (a `value`
/// states its own tolerance, a flag has none).
fn within_roundoff(bound: Bound, measured: f64) -> bool {
    match bound {
        Bound::Between { above, below } => above
            .into_iter()
            .chain(below)
            .any(|end| (measured - end).abs() <= ROUNDOFF_MARGIN * end.abs()),
        Bound::Near { .. } | Bound::Is(_) => false,
    }
}

/// The stability quantities of one lesson measured so far, by quantity and method: each is asked
/// for once, however many claims name it.
#[derive(Default)]
struct Stability(Vec<((Quantity, Integrator), Result<f64, String>)>);

impl Stability {
    fn measure(
        &mut self,
        lesson: &Lesson,
        e: &Expectation,
        integrator: Integrator,
    ) -> Result<f64, String> {
        if !matches!(e.quantity, Quantity::StableDt | Quantity::TheoryDt) {
            return measure(lesson, e, integrator);
        }
        let key = (e.quantity, integrator);
        if let Some((_, known)) = self.0.iter().find(|(k, _)| *k == key) {
            return known.clone();
        }
        let measured = measure(lesson, e, integrator);
        self.0.push((key, measured.clone()));
        measured
    }
}

/// The quantity of `e` under `integrator`.
pub fn measure(lesson: &Lesson, e: &Expectation, integrator: Integrator) -> Result<f64, String> {
    let criterion = Criterion::for_lesson(lesson);
    match e.quantity {
        Quantity::StableDt => {
            crate::stability::searchable(lesson)?;
            let limit = limits(lesson, &[integrator], criterion)[0];
            limit.max_stable_dt.ok_or_else(|| match limit.theory {
                Theory::TooLarge { .. } => limit.theory.explain(),
                _ => "no largest stable dt (bounded at every dt tried, or no equilibrium)".into(),
            })
        }
        Quantity::TheoryDt => with_dimension!(lesson.dimensions, D => {
            let scene = lesson.scene::<D>();
            let theory = Analysis::of(&scene).theory(integrator, lesson.dt);
            theory.dt().ok_or_else(|| theory.explain())
        }),
        Quantity::Amplitude => with_dimension!(lesson.dimensions, D => {
            steady_amplitude(lesson.scene::<D>(), integrator, e.dt, e.steps)
        }),
        Quantity::ResonancePeak => Resonator::with_steps(lesson, e.dt, e.steps, &[integrator])?
            .peak(integrator)
            .map(|peak| peak.frequency),
        _ => {
            with_dimension!(lesson.dimensions, D => run_measure(lesson.scene::<D>(), e, integrator))
        }
    }
}

/// The quantities a run measures.
fn run_measure<const D: usize>(
    scene: Scene<D>,
    e: &Expectation,
    integrator: Integrator,
) -> Result<f64, String> {
    let methods: Vec<Integrator> = [integrator].into_iter().chain(e.versus).collect();
    let mut twin = (e.quantity == Quantity::NudgedDistance).then(|| {
        let mut nudged = scene.clone();
        for (b, r) in nudged.position.iter_mut().enumerate() {
            if !nudged.bodies.is_fixed(b) {
                r[0] += NUDGE;
            }
        }
        Run::new(nudged, &[integrator], e.dt)
    });
    let mut run = Run::new(scene, &methods, e.dt);
    let initial = run.energy(&run.lanes[0]);
    let mut trace = EnergyTrace::new(initial, run.scene.energy_scale(), 2);
    let mut distance = 0.0_f64;
    let mut motion = Motion::new(&run, e);
    let other_overflowed = run.advance_inspecting(e.steps, |run| {
        if !run.lanes[0].is_running() {
            return ControlFlow::Break(None);
        }
        trace.push(run.energy(&run.lanes[0]));
        motion.push(run);
        if let [lane, other] = &run.lanes[..] {
            if !other.is_running() {
                return ControlFlow::Break(Some(format!("{} overflowed", other.integrator.name())));
            }
            distance = distance.max(lane.state.largest_distance(other.state.position()));
        }
        if let Some(twin) = &mut twin {
            twin.step();
            let other = &twin.lanes[0];
            if !other.is_running() {
                return ControlFlow::Break(Some("the nudged twin overflowed".into()));
            }
            distance = distance.max(run.lanes[0].state.largest_distance(other.state.position()));
        }
        ControlFlow::Continue(())
    });
    if let Some(Some(why)) = other_overflowed {
        return Err(why);
    }
    let lane = &run.lanes[0];
    if e.quantity == Quantity::Overflowed {
        return Ok(if lane.is_running() { 0.0 } else { 1.0 });
    }
    if let Some(step) = lane.diverged_at {
        return Err(format!("overflowed at t = {} s", run.time(step)));
    }
    let end = run.energy(lane);
    let energy = |value: f64| finite_energy(value, &end);
    Ok(match e.quantity {
        Quantity::EnergyRatio => energy_ratio(&initial, &end)?,
        Quantity::EnergyError => energy(trace.worst_error())?,
        Quantity::KineticEnergy => energy(end.kinetic)?,
        Quantity::Distance | Quantity::NudgedDistance => distance,
        Quantity::PositionError => {
            let exact = run.scene.exact.as_ref().ok_or("no exact solution")?;
            let t = run.time(lane.state.step());
            lane.state
                .position()
                .iter()
                .enumerate()
                .map(|(b, r)| (r - exact.state(b, t).0).norm())
                .fold(0.0, f64::max)
        }
        Quantity::AngularMomentumError => motion.angular_momentum_error()?,
        Quantity::Precession => motion.pericentres.precession()?,
        Quantity::BounceHeight => motion.bounce_height(e.bounce)?,
        Quantity::ImpactLosses => energy(end.impacts)?,
        Quantity::Period => motion.pericentres.period()?,
        Quantity::Overflowed
        | Quantity::TheoryDt
        | Quantity::StableDt
        | Quantity::Amplitude
        | Quantity::ResonancePeak => {
            unreachable!("measured above")
        }
    })
}

/// What a claim on the motion follows step by step: the angular momentum's largest change and the
/// first orbit's pericentres.
struct Motion<const D: usize> {
    quantity: Quantity,
    /// The point the angular momentum is taken about: the first fixed body of the first
    /// `[[gravitation]]` (a sun), else the origin.
    centre: Vector<D>,
    start_momentum: nalgebra::Vector3<f64>,
    largest_change: f64,
    /// The two bodies of the orbit, d = r_b − r_a.
    orbit: Option<(usize, usize)>,
    pericentres: Pericentres,
    /// The first movable body's bounces on the first wall, for `bounce_height`.
    bounces: Option<(usize, Bounces)>,
}

impl<const D: usize> Motion<D> {
    fn new(run: &Run<D>, e: &Expectation) -> Self {
        let scene = &run.scene;
        let state = &run.lanes[0].state;
        let gravitation = scene.forces.gravitation();
        let mu = gravitation.map_or(1.0, |g| g.relative_mu(|b| scene.bodies.is_fixed(b)));
        let centre = gravitation
            .and_then(|g| g.bodies.iter().find(|&&b| scene.bodies.is_fixed(b)))
            .map_or_else(Vector::zeros, |&sun| scene.position[sun]);
        Self {
            quantity: e.quantity,
            centre,
            start_momentum: angular_momentum(
                &scene.bodies,
                centre,
                state.position(),
                state.velocity(),
            ),
            largest_change: 0.0,
            orbit: gravitation.map(|g| (g.bodies[0], g.bodies[1])),
            pericentres: Pericentres::new(mu),
            bounces: (e.quantity == Quantity::BounceHeight)
                .then(|| {
                    let wall = scene.contacts.as_ref()?.walls.first()?;
                    let body = (0..scene.len()).find(|&b| !scene.bodies.is_fixed(b))?;
                    let gravity = -scene.forces.gravity().dot(&wall.normal);
                    let mut bounces = Bounces::new(gravity, e.bounce + 1);
                    // The start, which the steps do not push: a ball dropped at rest tops there.
                    let (gap, vn) = scene.contacts.as_ref()?.wall_gap(
                        body,
                        0,
                        &state.position()[body],
                        &state.velocity()[body],
                    );
                    bounces.push(gap, vn);
                    Some((body, bounces))
                })
                .flatten(),
        }
    }

    fn push(&mut self, run: &Run<D>) {
        let state = &run.lanes[0].state;
        let (r, v) = (state.position(), state.velocity());
        match self.quantity {
            Quantity::AngularMomentumError => {
                let l = angular_momentum(&run.scene.bodies, self.centre, r, v);
                self.largest_change = self.largest_change.max((l - self.start_momentum).norm());
            }
            Quantity::Precession | Quantity::Period => {
                if let Some((a, b)) = self.orbit {
                    let t = run.time(state.step());
                    self.pericentres.push(t, r[b] - r[a], v[b] - v[a]);
                }
            }
            Quantity::BounceHeight => {
                if let (Some((body, bounces)), Some(contacts)) =
                    (&mut self.bounces, &run.scene.contacts)
                {
                    let (gap, vn) = contacts.wall_gap(*body, 0, &r[*body], &v[*body]);
                    bounces.push(gap, vn);
                }
            }
            _ => {}
        }
    }

    fn bounce_height(&self, bounce: usize) -> Result<f64, String> {
        let heights = self.bounces.as_ref().map_or(&[][..], |(_, b)| b.heights());
        heights.get(bounce).copied().ok_or_else(|| {
            format!(
                "the body reached {} tops in the run, not the one after bounce {bounce}",
                heights.len()
            )
        })
    }

    fn angular_momentum_error(&self) -> Result<f64, String> {
        let l0 = self.start_momentum.norm();
        if l0 == 0.0 {
            return Err(
                "the angular momentum is 0 at the start: a relative change of it is \
                        undefined"
                    .into(),
            );
        }
        Ok(self.largest_change / l0)
    }
}

/// E/E₀ at the end of the run, or why it has no value: E₀ = 0 J (a scene at rest in balance,
/// or a body at rest at the height of zero potential), or an energy beyond a float's range.
fn energy_ratio(initial: &EnergySample, end: &EnergySample) -> Result<f64, String> {
    let (e0, e) = (initial.total(), finite_energy(end.total(), end)?);
    if e0 != 0.0 {
        return Ok(e / e0);
    }
    let instead = "claim energy_error, which is measured against the scene's energy scale when \
                   E₀ = 0, or kinetic_energy";
    Err(if e == 0.0 {
        format!(
            "no E/E₀: E₀ = 0 J and E = 0 J at the end, and 0/0 is undefined (a scene that starts \
             at rest with its forces in balance stays so, and a spring without rest_length rests \
             at the length it starts at); {instead}"
        )
    } else {
        format!("no E/E₀: E₀ = 0 J and E = {e:e} J at the end, and E/0 is undefined; {instead}")
    })
}

/// `value`, an energy measured at the end of the run (or the error of one), if every energy of
/// the run was a finite number: else why there is none.
fn finite_energy(value: f64, end: &EnergySample) -> Result<f64, String> {
    if value.is_finite() {
        return Ok(value);
    }
    Err(format!(
        "no energy to measure: it left a float's range during the run (E = {} J at the end) \
         while every position and velocity stayed below {:e}, as a large mass or stiffness \
         times a square does",
        end.total(),
        crate::core::DIVERGED_BEYOND
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bound_met_within_roundoff_is_no_claim() {
        let below = Bound::Between {
            above: None,
            below: Some(0.0025),
        };
        // The oscillator's Verlet after 31,416 s.
        assert!(within_roundoff(below, 0.0024999999999896216));
        assert!(!within_roundoff(below, 0.00249));
        let value = Bound::Near {
            value: 0.0025,
            tolerance: 1e-9,
        };
        assert!(!within_roundoff(value, 0.0025));
    }
}

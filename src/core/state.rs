//! Bodies (what a scene fixes) and the state one integrator advances, stored as structures of arrays.

use std::ops::Range;

use super::Vector;
use super::contact::BroadPhase;
use super::integrator::{Slices, evaluate, power_of};
use super::integrator::{Stages, Workspace};
use super::{Carried, Forces, Power, Simd};

/// The bodies' constant properties: masses, and the inverse masses the step loop multiplies by.
///
/// A fixed body has inverse mass 0, so no force ever moves it: fixity costs no branch in the loop.
#[derive(Clone, Debug, PartialEq)]
pub struct Bodies<const D: usize> {
    mass: Vec<f64>,
    inverse_mass: Vec<f64>,
    /// The inverse masses again, once per axis: the step loops multiply them into arrays of
    /// coordinates number by number, with no shuffle to spread a body's one number over its
    /// components.
    pub(super) inverse_mass_per_axis: Vec<Vector<D>>,
}

impl<const D: usize> Bodies<D> {
    /// `mass[i]` for movable bodies, finite and positive (lessons check it: the forces start
    /// from 0·m, which is +0 only so); `None` marks a fixed one.
    pub fn new(mass: impl IntoIterator<Item = Option<f64>>) -> Self {
        let (mass, inverse_mass): (Vec<f64>, Vec<f64>) = mass
            .into_iter()
            .map(|m| {
                m.map_or((0.0, 0.0), |m| {
                    debug_assert!(m.is_finite() && m > 0.0, "a mass of {m}");
                    (m, 1.0 / m)
                })
            })
            .unzip();
        Self {
            inverse_mass_per_axis: inverse_mass.iter().map(|&w| Vector::repeat(w)).collect(),
            mass,
            inverse_mass,
        }
    }

    /// Each body's mass (0 for a fixed one).
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }

    /// Each body's inverse mass (0 for a fixed one).
    pub fn inverse_mass(&self) -> &[f64] {
        &self.inverse_mass
    }

    pub fn len(&self) -> usize {
        self.mass.len()
    }

    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }

    pub fn is_fixed(&self, body: usize) -> bool {
        self.inverse_mass[body] == 0.0
    }
}

/// What the steps of a state have cost so far, counted by the steps themselves: the
/// machine-independent part of a method's price.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Work {
    /// Evaluations of the forces (XPBD's of the forces besides its springs, one a substep).
    pub force_evaluations: u64,
    /// Assemblies of the implicit methods' matrix (each one factorised).
    pub assemblies: u64,
    /// Linear solves.
    pub solves: u64,
    /// XPBD's passes over its constraints.
    pub sweeps: u64,
}

/// What one integrator carries from step to step.
#[derive(Clone, Debug)]
pub struct State<const D: usize> {
    /// r_n.
    pub(super) position: Vec<Vector<D>>,
    /// v_n, at the same instant as the position (for Verlet, the central difference).
    pub(super) velocity: Vec<Vector<D>>,
    /// Verlet's u_{n−1/2} = (r_n − r_{n−1})/dt, Yoshida's velocity between a substep's kicks;
    /// empty for the other integrators.
    pub(super) half_step_velocity: Vec<Vector<D>>,
    /// RK4's start of the step and sums of slopes, per body; empty for the other integrators.
    pub(super) stages: Stages<D>,
    /// Kahan's compensation terms of Verlet's two sums (u and r), when it runs compensated
    /// (see [`Verlet::compensated`](super::integrator::Verlet)); empty otherwise.
    pub(super) carry: Vec<(Vector<D>, Vector<D>)>,
    /// The implicit methods' linear system and Newton iterates; `None` for the other methods.
    pub(super) implicit: Option<Box<Workspace<D>>>,
    /// XPBD's positions at the start of a substep; empty for the other methods.
    pub(super) previous_position: Vec<Vector<D>>,
    /// What the steps so far cost, counted by the methods whose cost varies (see
    /// [`Integrator::work`](super::Integrator::work)).
    pub(super) work: Work,
    /// F(r_n, v_n): evaluated once per step, at the end of the previous one.
    pub(super) force: Vec<Vector<D>>,
    /// F_{n−1}, for Verlet's two-point velocity prediction; empty otherwise.
    pub(super) previous_force: Vec<Vector<D>>,
    /// n.
    pub(super) step: u64,
    /// Work done so far by the dissipative forces (trapezoidal rule on their power).
    pub(super) dissipated: f64,
    /// Work done so far on the system by the forces of time (drives, shaken anchors), by the
    /// same rule.
    pub(super) driven: f64,
    /// The power of the dissipative forces and of the forces of time at step n, kept for the
    /// trapezoidal rule.
    pub(super) power: Power,
    /// Work done on the system so far from outside: the energy the mouse's tether gained or lost
    /// when it was tied, moved or let go (see `Run::set_tether`).
    pub(super) external_work: f64,
    /// Kinetic energy the impacts took out so far (see [`contact`](super::contact)).
    pub(super) impacts: f64,
    /// Steps in which the event model met more impacts than
    /// [`IMPACTS_PER_STEP`](super::contact::IMPACTS_PER_STEP).
    pub(super) budget_spent: u64,
    /// The event model's copy of r_n and v_n, kept while a step is taken to start it again
    /// from; empty without contacts.
    pub(super) step_start: (Vec<Vector<D>>, Vec<Vector<D>>),
    /// The broad phase's arrays, reused from step to step; empty without colliding groups.
    pub(super) broad: BroadPhase,
}

impl<const D: usize> State<D> {
    pub(super) fn new(position: Vec<Vector<D>>, velocity: Vec<Vector<D>>) -> Self {
        let force = vec![Vector::zeros(); position.len()];
        Self {
            position,
            velocity,
            half_step_velocity: Vec::new(),
            stages: Stages::default(),
            carry: Vec::new(),
            implicit: None,
            previous_position: Vec::new(),
            work: Work::default(),
            force,
            previous_force: Vec::new(),
            step: 0,
            dissipated: 0.0,
            driven: 0.0,
            power: Power::default(),
            external_work: 0.0,
            impacts: 0.0,
            budget_spent: 0,
            step_start: (Vec::new(), Vec::new()),
            broad: BroadPhase::default(),
        }
    }
}

/// What the rest of ruch reads of a state: the layout of the arrays stays the core's own.
impl<const D: usize> State<D> {
    /// r_n, body by body.
    pub fn position(&self) -> &[Vector<D>] {
        &self.position
    }

    /// v_n, body by body, at the same instant as the position.
    pub fn velocity(&self) -> &[Vector<D>] {
        &self.velocity
    }

    /// n, the steps taken.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// Work done so far by the dissipative forces.
    pub fn dissipated(&self) -> f64 {
        self.dissipated
    }

    /// Work done so far on the system by the forces of time.
    pub fn driven(&self) -> f64 {
        self.driven
    }

    /// Kinetic energy taken out so far by impacts, ½·μ·(1 − e²)·v_n² each.
    pub fn impact_losses(&self) -> f64 {
        self.impacts
    }

    /// Steps in which the event model met more impacts than it handles in one step.
    pub fn impact_budget_spent(&self) -> u64 {
        self.budget_spent
    }

    /// Books `work` done on the system from outside.
    pub fn add_external_work(&mut self, work: f64) {
        self.external_work += work;
    }

    /// One of the arrays a step carries (see [`Integrator::carries`](super::Integrator::carries)).
    pub fn carried(&self, array: Carried) -> &[Vector<D>] {
        match array {
            Carried::Position => &self.position,
            Carried::Velocity => &self.velocity,
            Carried::HalfStepVelocity => &self.half_step_velocity,
            Carried::Force => &self.force,
            Carried::PreviousForce => &self.previous_force,
        }
    }

    /// One of the arrays a step carries, to be changed (linear theory perturbs them one by one).
    pub fn carried_mut(&mut self, array: Carried) -> &mut [Vector<D>] {
        match array {
            Carried::Position => &mut self.position,
            Carried::Velocity => &mut self.velocity,
            Carried::HalfStepVelocity => &mut self.half_step_velocity,
            Carried::Force => &mut self.force,
            Carried::PreviousForce => &mut self.previous_force,
        }
    }

    /// The largest distance between a body's position here and in `other`.
    pub fn largest_distance(&self, other: &[Vector<D>]) -> f64 {
        largest_distance(&self.position, other)
    }

    /// Whether this state and `b`, of one run without bookkeeping, carry the same bits into the
    /// next step: then the run goes on from both alike, step for step.
    pub fn has_the_future_of(&self, b: &State<D>) -> bool {
        // Every field is named, so that one added to the state has to be placed on one side or the
        // other.
        let State {
            position,
            velocity,
            half_step_velocity,
            carry,
            force,
            previous_force,
            // RK4's stages, the implicit methods' iterates and XPBD's substep starts, written
            // afresh before they are read in every step.
            stages: _,
            implicit: _,
            previous_position: _,
            work: _,
            // Counters and bookkeeping, which no step without bookkeeping reads; the step count
            // is read as the time t = n·dt, but only by forces of time, which no repeating run
            // has (stability trials analyse the scene without them).
            step: _,
            dissipated: _,
            driven: _,
            power: _,
            external_work: _,
            impacts: _,
            budget_spent: _,
            // The event model's scratch, written afresh at the start of every step.
            step_start: _,
            broad: _,
        } = self;
        let same = |x: &Vector<D>, y: &Vector<D>| {
            x.iter()
                .zip(y.iter())
                .all(|(p, q)| p.to_bits() == q.to_bits())
        };
        let all_same = |x: &[Vector<D>], y: &[Vector<D>]| {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same(p, q))
        };
        all_same(position, &b.position)
            && all_same(velocity, &b.velocity)
            && all_same(half_step_velocity, &b.half_step_velocity)
            && all_same(force, &b.force)
            && all_same(previous_force, &b.previous_force)
            && carry.len() == b.carry.len()
            && carry
                .iter()
                .zip(&b.carry)
                .all(|((u, r), (v, s))| same(u, v) && same(r, s))
    }

    /// F(r_n, v_n, t_n) into the forces the next step starts from (the shaken anchors moved to
    /// their places at t_n first), and the power there, outside the step loop (at the start,
    /// after the forces changed, after a perturbation of linear theory): one evaluation is not
    /// worth the vector path, and every path gives the same bits.
    pub fn evaluate_forces(&mut self, bodies: &Bodies<D>, forces: &Forces<D>, t: f64) {
        let slices = Slices {
            position: &mut self.position,
            velocity: &mut self.velocity,
            half_step: &mut self.half_step_velocity,
            force: &mut self.force,
        };
        let dissipated = evaluate::<D, true>(Simd::Baseline, bodies, forces, t, slices);
        self.power = power_of::<D, true>(forces, t, dissipated, &self.velocity, &self.force);
    }

    /// Each per-body array this state carries or reports (r, v, u, F, F_{n−1}), beside the same
    /// array of `other`.
    fn arrays_beside<'a>(
        &'a mut self,
        other: &'a State<D>,
    ) -> [(&'a mut Vec<Vector<D>>, &'a Vec<Vector<D>>); 5] {
        [
            (&mut self.position, &other.position),
            (&mut self.velocity, &other.velocity),
            (&mut self.half_step_velocity, &other.half_step_velocity),
            (&mut self.force, &other.force),
            (&mut self.previous_force, &other.previous_force),
        ]
    }

    /// Brings the state `factor` times closer to `rest`, a state of the same integrator, in every
    /// array a step carries or reports (r, v, u, F, F_{n−1}), and drops the compensation terms of
    /// the sums (they were the roundoff of the sums before): about an equilibrium, where the step is
    /// linear, the run goes on as before, scaled down (a stability trial keeps its deviation in the
    /// linear range so).
    pub fn shrink_toward(&mut self, rest: &State<D>, factor: f64) {
        for (mine, rest) in self.arrays_beside(rest) {
            for (x, r) in mine.iter_mut().zip(rest) {
                *x = r + (*x - r) / factor;
            }
        }
        self.carry
            .iter_mut()
            .for_each(|c| *c = (Vector::zeros(), Vector::zeros()));
    }

    /// Copies bodies `bodies` of `other` over this state's bodies from `at` on: every array that
    /// carries from one step to the next (a scene cut into segments refreshes the copies of its
    /// neighbours' bodies so; see `bench::Segments`).
    pub(crate) fn copy_bodies(&mut self, at: usize, other: &State<D>, bodies: Range<usize>) {
        let to = at..at + bodies.len();
        for (mine, theirs) in self.arrays_beside(other) {
            if !theirs.is_empty() {
                mine[to.clone()].copy_from_slice(&theirs[bodies.clone()]);
            }
        }
        if !other.carry.is_empty() {
            self.carry[to].copy_from_slice(&other.carry[bodies]);
        }
    }
}

/// The largest distance between the same body's positions in `a` and in `b`: 0 for no bodies.
pub fn largest_distance<const D: usize>(a: &[Vector<D>], b: &[Vector<D>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max)
}

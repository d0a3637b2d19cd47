//! The running scene under every method, one lane each, with what each pane remembers of its
//! lane and the body the mouse holds.

use crate::core::Integrator;
use crate::extent::Extent;
use crate::lesson::{Lesson, SceneOverride};
use crate::simulation::simulate;
use crate::simulation::{Hold, Simulation};

use crate::tui::history::LaneHistory;

/// The most force evaluations of one body one tick may take (a step of RK4 takes four), so that
/// a tiny dt slows the simulation, not the screen.
const MAX_BODY_EVALUATIONS_PER_TICK: u64 = 3_000_000;

/// A body held by the mouse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grab {
    pub body: usize,
    pub lane: usize,
    pub target: [f64; 3],
}

/// The lanes of one run: a fresh one holds nothing.
pub struct Lanes {
    sim: Box<dyn Simulation>,
    histories: Vec<LaneHistory>,
    /// Held in every lane by the simulation's hold, set with it.
    grab: Option<Grab>,
}

impl Lanes {
    /// The lesson's scene with `changes` at `dt` under `methods`, with empty histories that span
    /// `steps_per_run`.
    pub fn new(
        lesson: &Lesson,
        changes: SceneOverride,
        dt: f64,
        steps_per_run: u64,
        methods: &[Integrator],
    ) -> Self {
        // One lane a method of the set, in pane order; hidden panes run all the same, so that
        // showing one shows it at the same step as the others.
        let sim = simulate(lesson, changes, methods, dt);
        let histories = (0..sim.lane_count())
            .map(|lane| LaneHistory::new(sim.as_ref(), lane, steps_per_run))
            .collect();
        Self {
            sim,
            histories,
            grab: None,
        }
    }

    pub fn sim(&self) -> &dyn Simulation {
        self.sim.as_ref()
    }

    pub fn histories(&self) -> &[LaneHistory] {
        &self.histories
    }

    pub fn grab(&self) -> Option<Grab> {
        self.grab
    }

    /// One step of every lane; the histories of the lanes still running record it as `step`.
    pub fn step(&mut self, step: u64) {
        self.sim.step();
        for (lane, history) in self.histories.iter_mut().enumerate() {
            if self.sim.diverged_at(lane).is_none() {
                history.record(self.sim.as_ref(), lane, step);
            }
        }
    }

    /// The most steps one tick may take.
    pub fn steps_per_tick(&self) -> u64 {
        self.steps_of(MAX_BODY_EVALUATIONS_PER_TICK)
    }

    /// How many steps of every lane take about `evaluations` force evaluations of one body (at
    /// least one step).
    pub fn steps_of(&self, evaluations: u64) -> u64 {
        let methods = (0..self.sim.lane_count()).map(|lane| self.sim.method(lane));
        let per_step = Integrator::force_evaluations_of(methods) * self.sim.body_count() as u64;
        (evaluations / per_step.max(1)).max(1)
    }

    /// Ties the grabbed body to its target in every lane, or lets go.
    pub fn hold(&mut self, grab: Option<Grab>) {
        self.grab = grab;
        self.sim.set_hold(grab.map(|g| Hold {
            body: g.body,
            target: g.target,
        }));
    }

    /// The box around where the bodies of `lanes` are now and where their trails have been,
    /// fixed bodies only in a `spatial` view; `None` when no position is finite.
    pub fn extent_around(&self, lanes: &[usize], spatial: bool, window: f64) -> Option<Extent> {
        let sim = self.sim.as_ref();
        let now = lanes.iter().flat_map(|&lane| {
            (0..sim.body_count())
                .filter(move |&b| !sim.is_fixed(b) || spatial)
                .map(move |b| sim.body(lane, b))
        });
        let trails = lanes.iter().flat_map(|&lane| {
            let trail = &self.histories[lane].trail;
            (0..trail.bodies.len()).flat_map(move |k| trail.of(k).map(|p| (p.position, p.velocity)))
        });
        Extent::around(now.chain(trails), window)
    }
}

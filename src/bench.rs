//! The benchmark scenes: a long chain of equal masses between two fixed ends, soft or as stiff as
//! a game's rope, run through the same core as everything else, on one thread or cut into
//! segments over several.

use std::ops::Range;
use std::time::Instant;

use crate::core::{Bodies, ForceTerm, Forces, Integrator, Simd, Spring, SpringLaw, Vector};
use crate::run::Run;
use crate::scene::Scene;
use crate::stability::oscillator_limit;

/// N bodies at (i, 0), mass 1, bodies 0 and N−1 fixed, neighbours joined by springs k = 100,
/// rest length 1 and damping `damping` along the spring, under gravity (0, −9.81).
pub fn chain(bodies: usize, damping: f64) -> Scene<2> {
    Rope::Chain.part(bodies, 0..bodies, damping)
}

/// The time step of the benchmark chain.
pub const DT: f64 = 0.001;

/// A game's frame, the step of the stiff rope's implicit methods.
pub const FRAME: f64 = 1.0 / 60.0;

/// A fraction of an explicit method's limit it is run at on the stiff rope: the margin a game
/// would keep, and room for the sag's tension, which the limit on the straight chain leaves out.
const MARGIN: f64 = 0.9;

/// Which chain the benchmark runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rope {
    /// Mass 1, k = 100, rest length 1, every method at [`DT`].
    Chain,
    /// The beads of the `stiff-rope` lesson: 10 g on springs of 10⁴ N/m and 10 cm. The stiff
    /// methods step a [`FRAME`]; each explicit method the frame cut into as few steps as keep it
    /// within [`MARGIN`] of its limit, so that the two are compared at the dt each needs.
    Stiff,
}

impl Rope {
    /// (mass, stiffness, rest length and spacing).
    fn beads(self) -> (f64, f64, f64) {
        match self {
            Self::Chain => (1.0, 100.0, 1.0),
            Self::Stiff => (0.01, 1e4, 0.1),
        }
    }

    /// The dt `integrator` runs at on a rope of `bodies` bodies with `damping`, and how many of its
    /// steps make a frame; `None` for a method stable at no dt (Euler, undamped swings).
    pub fn step(self, integrator: Integrator, bodies: usize, damping: f64) -> Option<(f64, u64)> {
        if self == Self::Chain {
            return Some((DT, 1));
        }
        if integrator.is_unconditionally_stable() {
            return Some((FRAME, 1));
        }
        let (mass, stiffness, _) = self.beads();
        // The fastest mode of a straight chain of n equal beads between fixed ends, and its
        // damping ratio from the dampers along the springs.
        let n = bodies.saturating_sub(2).max(1) as f64;
        let omega =
            2.0 * (stiffness / mass).sqrt() * (n * std::f64::consts::PI / (2.0 * (n + 1.0))).sin();
        let zeta = damping * omega / (2.0 * stiffness);
        // Euler's limit is its slowest mode's, undamped: none. RK4's and Yoshida's are known
        // undamped; damping this light moves them by less than the margin.
        let limit = match integrator {
            Integrator::Euler => 0.0,
            Integrator::RungeKutta4 | Integrator::Yoshida4 => {
                oscillator_limit(integrator, omega, 0.0)?
            }
            _ => oscillator_limit(integrator, omega, zeta)?,
        };
        if limit <= 0.0 {
            return None;
        }
        let steps = (FRAME / (MARGIN * limit)).ceil().max(1.0);
        Some((FRAME / steps, steps as u64))
    }

    /// Bodies `part` of the rope of `bodies` bodies, with the springs between them: the whole
    /// rope for `0..bodies`.
    fn part(self, bodies: usize, part: Range<usize>, damping: f64) -> Scene<2> {
        let (mass, stiffness, rest_length) = self.beads();
        let fixed = |i: usize| i == 0 || i + 1 == bodies;
        let springs = (1..part.len())
            .map(|i| Spring {
                a: i - 1,
                b: i,
                law: SpringLaw {
                    stiffness,
                    rest_length,
                    damping,
                },
            })
            .collect();
        Scene {
            names: vec![String::new(); part.len()],
            bodies: Bodies::new(part.clone().map(|i| (!fixed(i)).then_some(mass))),
            position: part
                .clone()
                .map(|i| Vector::<2>::new(i as f64 * rest_length, 0.0))
                .collect(),
            velocity: vec![Vector::zeros(); part.len()],
            forces: Forces::new([
                ForceTerm::Gravity(Vector::<2>::new(0.0, -9.81)),
                ForceTerm::Springs(springs),
            ]),
            contacts: None,
            exact: None,
        }
    }
}

/// How the benchmark runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    pub rope: Rope,
    pub bodies: usize,
    pub steps: u64,
    pub damping: f64,
    /// Timed runs of each method, each from the start; their fastest and median are reported.
    pub runs: u32,
    /// Threads the chain is cut over (see [`Segments`]).
    pub threads: usize,
    pub simd: Simd,
    /// Whether the dampers' work is summed, as the app and `ruch run` step (see
    /// [`Run::without_bookkeeping`]).
    pub bookkeeping: bool,
}

impl Settings {
    /// The segments the chain is cut into: `threads`, unless that would leave segments much
    /// shorter than their copies of their neighbours (see [`GHOSTS`]), which would spend their
    /// time on the copies.
    pub fn segments(&self) -> usize {
        self.threads.clamp(1, (self.bodies / (4 * GHOSTS)).max(1))
    }
}

/// One integrator's result.
#[derive(Clone, Debug, PartialEq)]
pub enum Measurement {
    /// Every step ran, in every run: the fastest and the median time per body-step, and Σ(x + y)
    /// over all bodies after the run (the same number on every machine, every instruction set and
    /// every number of threads).
    Timed {
        fastest: f64,
        median: f64,
        checksum: f64,
    },
    /// The chain diverged at this step (heavy damping makes the explicit methods unstable);
    /// nothing after it ran, so nothing is timed.
    Diverged { step: u64 },
    /// The method is stable at no dt on this rope, so it is not run.
    NeverStable,
}

/// Runs the chain `settings.runs` times for `settings.steps` steps under one integrator and times
/// the step loops alone; `progress` hears of the steps done, a few times a second.
pub fn measure(
    settings: &Settings,
    integrator: Integrator,
    progress: &mut impl FnMut(u64),
) -> Measurement {
    let Some((dt, _)) = settings
        .rope
        .step(integrator, settings.bodies, settings.damping)
    else {
        return Measurement::NeverStable;
    };
    let mut times = Vec::new();
    let mut checksum = 0.0;
    for _ in 0..settings.runs.max(1) {
        let mut segments = Segments::new(settings, integrator, dt);
        let start = Instant::now();
        let mut done = 0;
        while done < settings.steps {
            let epoch = (settings.steps - done).min(EPOCH);
            // A diverged lane stops stepping: the loop would go on timing nothing.
            if let Some(step) = segments.advance(epoch) {
                return Measurement::Diverged { step };
            }
            done += epoch;
            progress(epoch);
        }
        times.push(
            start.elapsed().as_secs_f64() * 1e9 / (settings.steps as f64 * settings.bodies as f64),
        );
        if let Some(step) = segments.stop_overflowing() {
            return Measurement::Diverged { step };
        }
        checksum = segments.checksum();
    }
    times.sort_by(f64::total_cmp);
    Measurement::Timed {
        fastest: times[0],
        median: median(&times),
        checksum,
    }
}

/// The median of sorted values.
fn median(sorted: &[f64]) -> f64 {
    let middle = sorted.len() / 2;
    if sorted.len() % 2 == 1 {
        sorted[middle]
    } else {
        (sorted[middle - 1] + sorted[middle]) / 2.0
    }
}

/// Bodies a segment copies from each neighbour. A cut end feels one spring too few, and that
/// error travels one body per step, so a segment is exact on its own bodies for [`EPOCH`] steps
/// as long as EPOCH < GHOSTS; then the copies are refreshed from their owners.
const GHOSTS: usize = 256;

/// Steps between refreshes of the copies (and between reports of progress).
const EPOCH: u64 = GHOSTS as u64 / 2;

/// The chain cut into segments of consecutive bodies, one per thread, each stepped as a run of its
/// own: every segment carries up to [`GHOSTS`] copies of its neighbours' bodies at each cut, so
/// that the threads need to meet only every [`EPOCH`] steps. Each body's own segment computes it
/// with the same operations on the same numbers as an uncut chain: the results are bit for bit
/// those of one thread.
struct Segments {
    parts: Vec<Segment>,
}

struct Segment {
    run: Run<2>,
    /// The segment's first body in the whole chain.
    first: usize,
    /// The bodies the segment owns, in the whole chain.
    owned: Range<usize>,
}

impl Segments {
    fn new(settings: &Settings, integrator: Integrator, dt: f64) -> Self {
        let (n, threads) = (settings.bodies, settings.segments());
        let parts = (0..threads)
            .map(|t| {
                let owned = n * t / threads..n * (t + 1) / threads;
                let range = owned.start.saturating_sub(GHOSTS)..(owned.end + GHOSTS).min(n);
                let scene = settings.rope.part(n, range.clone(), settings.damping);
                let run = Run::new(scene, &[integrator], dt).on(settings.simd);
                Segment {
                    run: if settings.bookkeeping {
                        run
                    } else {
                        run.without_bookkeeping()
                    },
                    first: range.start,
                    owned,
                }
            })
            .collect();
        Self { parts }
    }

    /// `steps` steps of every segment, in parallel, then the copies refreshed; the step at which
    /// the chain diverged, if it did.
    fn advance(&mut self, steps: u64) -> Option<u64> {
        let step_all = |segment: &mut Segment| segment.run.advance(steps);
        match self.parts.as_mut_slice() {
            [] => {}
            [one] => step_all(one),
            [first, others @ ..] => std::thread::scope(|scope| {
                for part in others {
                    scope.spawn(move || step_all(part));
                }
                step_all(first);
            }),
        }
        if let Some(step) = self.diverged_at() {
            return Some(step);
        }
        for i in 1..self.parts.len() {
            let (left, right) = self.parts.split_at_mut(i);
            if let (Some(a), Some(b)) = (left.last_mut(), right.first_mut()) {
                // b's copies of a's last bodies, and a's copies of b's first ones.
                b.copy_from(a, b.first..b.owned.start);
                a.copy_from(b, a.owned.end..a.first + a.run.scene.len());
            }
        }
        None
    }

    fn diverged_at(&self) -> Option<u64> {
        self.parts
            .iter()
            .filter_map(|p| p.run.lanes[0].diverged_at)
            .min()
    }

    fn stop_overflowing(&mut self) -> Option<u64> {
        for part in &mut self.parts {
            part.run.stop_overflowing();
        }
        self.diverged_at()
    }

    /// Σ(x + y) over the bodies in order, each from its own segment.
    fn checksum(&self) -> f64 {
        let mut sum = 0.0;
        for part in &self.parts {
            let position = &part.run.lanes[0].state.position();
            for r in &position[part.owned.start - part.first..part.owned.end - part.first] {
                sum += r.x + r.y;
            }
        }
        sum
    }
}

impl Segment {
    /// Copies bodies `bodies` (of the whole chain) from the segment that owns them.
    fn copy_from(&mut self, owner: &Segment, bodies: Range<usize>) {
        let at = bodies.start - self.first;
        let from = bodies.start - owner.first..bodies.end - owner.first;
        self.run.lanes[0]
            .state
            .copy_bodies(at, &owner.run.lanes[0].state, from);
    }
}

//! Collisions of point masses and spheres with walls and with each other, applied around a
//! method's step by the contact model a lesson or the command line picks, and the energy each
//! impact takes out, booked apart from the method's error.
//!
//! A contact's gap is its distance to touching: n·(r − p) − R for a body of radius R and a wall
//! through p with outward unit normal n, |r_b − r_a| − (R_a + R_b) for two spheres. An impact is
//! the impulse j = −(1 + e)·μ·v_n along the contact's normal, v_n the normal velocity of approach
//! and μ the reduced mass (the body's mass against a wall); it takes ½·μ·(1 − e²)·v_n² out of the
//! kinetic energy, which the state books as its impact losses.

use serde::Deserialize;

use super::{Bodies, Forces, Integrator, Simd, State, Vector, Work};

/// The boundary of a half-space: bodies stay on the side its normal points to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wall<const D: usize> {
    /// A point of the boundary.
    pub point: Vector<D>,
    /// The outward normal, of length 1.
    pub normal: Vector<D>,
    /// e ∈ [0, 1]: the share of the normal velocity an impact gives back.
    pub restitution: f64,
}

/// Two bodies that collide as spheres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    pub a: usize,
    pub b: usize,
    pub restitution: f64,
}

/// What happens when a body reaches a wall or another body.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ContactModel {
    /// What people write first: after the step, a body found inside is mirrored out and its
    /// normal velocity reversed (×e).
    Reflect,
    /// The impact time located inside the step, the impulse applied there and the rest of the
    /// step finished by the same method: no tunnelling at any speed.
    #[default]
    Event,
    /// Jakobsen's: after the step, a body found inside is moved out to touching, and its normal
    /// velocity becomes the one its move over the step implies, (r_{n+1} − r_n)·n/dt, as position
    /// Verlet's velocity would: restitution 0, whatever e.
    Projection,
}

impl ContactModel {
    /// Every model, the default first.
    pub const ALL: [Self; 3] = [Self::Event, Self::Reflect, Self::Projection];

    /// The name used in lesson files, on the command line (`--contact`) and in exported files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Reflect => "reflect",
            Self::Event => "event",
            Self::Projection => "projection",
        }
    }

    /// The model a name names.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|model| model.name() == name)
    }

    /// What the model does, in one line for people.
    pub fn summary(self) -> &'static str {
        match self {
            Self::Reflect => "after the step, a body inside is mirrored out, v_n reversed ×e",
            Self::Event => "the impact located inside the step, the step finished after it",
            Self::Projection => {
                "after the step, a body inside is moved out, v_n from its move (e = 0)"
            }
        }
    }

    /// The next model, for the app's key.
    pub fn next(self) -> Self {
        let i = Self::ALL.iter().position(|&m| m == self).unwrap_or(0);
        Self::ALL[(i + 1) % Self::ALL.len()]
    }
}

/// The most impacts the event model handles in one step; past it the rest of the step is
/// finished without looking for more, and whatever is then inside is put to rest (see
/// [`Contacts::rest`]). A ball of e < 1 bouncing ever lower (Zeno's bounces) reaches it.
pub const IMPACTS_PER_STEP: u32 = 64;

/// The walls, the bodies' radii and the groups of bodies that collide, and the model that
/// handles them: what a scene that declares collisions carries beside its forces.
#[derive(Clone, Debug, PartialEq)]
pub struct Contacts<const D: usize> {
    pub model: ContactModel,
    pub walls: Vec<Wall<D>>,
    /// Each body's radius, 0 for a point.
    pub radius: Vec<f64>,
    /// Each body's group: the bodies of one group collide with each other, pair by pair; `None`
    /// for a body that meets the walls only.
    pub group: Vec<Option<usize>>,
    /// Each group's restitution.
    pub restitution: Vec<f64>,
}

/// The broad phase's arrays, kept by each state so that a step allocates nothing: each colliding
/// body's interval along the first axis, and the pairs found whose boxes overlap.
#[derive(Clone, Debug, Default)]
pub struct BroadPhase {
    intervals: Vec<(f64, f64, usize)>,
    pairs: Vec<Pair>,
}

/// A contact's two ends, a (none against a wall) and b, with their inverse masses.
type Ends = [Option<(usize, f64)>; 2];

/// One contact: a body against a wall, or a pair.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Touch {
    Wall { wall: usize, body: usize },
    Pair(Pair),
}

/// Where on a step's chord (the straight line from each body's start to its end) a contact
/// begins, as a fraction s of the step, and a fraction where it is surely in contact.
#[derive(Clone, Copy, Debug)]
struct OnChord {
    touch: Touch,
    s: f64,
    inside: f64,
}

/// The bookkeeping a step carries past its sub-steps: counters and the work booked before it.
#[derive(Clone, Copy, Debug)]
struct Books {
    step: u64,
    dissipated: f64,
    driven: f64,
    external_work: f64,
    impacts: f64,
    work: Work,
    budget_spent: u64,
}

impl Books {
    fn of<const D: usize>(state: &State<D>) -> Self {
        Self {
            step: state.step,
            dissipated: state.dissipated,
            driven: state.driven,
            external_work: state.external_work,
            impacts: state.impacts,
            work: state.work,
            budget_spent: state.budget_spent,
        }
    }

    /// Adds the work a sub-step (a state started from rest of bookkeeping) booked.
    fn add<const D: usize>(&mut self, sub: &State<D>) {
        self.dissipated += sub.dissipated;
        self.driven += sub.driven;
        self.work.force_evaluations += sub.work.force_evaluations;
        self.work.assemblies += sub.work.assemblies;
        self.work.solves += sub.work.solves;
        self.work.sweeps += sub.work.sweeps;
    }
}

impl<const D: usize> Contacts<D> {
    /// Advances `state` by one step of `integrator` with the contacts handled by the model;
    /// returns whether the state is tame (see [`Integrator::step`]).
    pub fn step<const DISSIPATION: bool>(
        &self,
        integrator: Integrator,
        simd: Simd,
        bodies: &Bodies<D>,
        forces: &Forces<D>,
        state: &mut State<D>,
        dt: f64,
    ) -> bool {
        match self.model {
            ContactModel::Reflect => {
                let tame = integrator.step::<D, DISSIPATION>(simd, bodies, forces, state, dt);
                if !tame {
                    return false;
                }
                let mut books = Books::of(state);
                let mut broad = std::mem::take(&mut state.broad);
                let mut r = std::mem::take(&mut state.position);
                let mut v = std::mem::take(&mut state.velocity);
                let pairs = broad.find(self, bodies, &r, &r);
                match self.reflect(bodies, pairs, &mut r, &mut v) {
                    None => (state.position, state.velocity) = (r, v),
                    Some(loss) => {
                        books.impacts += loss;
                        restart(integrator, bodies, forces, state, (r, v), dt, books);
                    }
                }
                state.broad = broad;
                true
            }
            ContactModel::Event => {
                self.event_step::<DISSIPATION>(integrator, simd, bodies, forces, state, dt)
            }
            ContactModel::Projection => {
                let mut start = std::mem::take(&mut state.step_start);
                start.0.clone_from(&state.position);
                let tame = integrator.step::<D, DISSIPATION>(simd, bodies, forces, state, dt);
                let mut books = Books::of(state);
                let mut broad = std::mem::take(&mut state.broad);
                let mut r = std::mem::take(&mut state.position);
                let mut v = std::mem::take(&mut state.velocity);
                let pairs = broad.find(self, bodies, &r, &r);
                match self.project(bodies, pairs, &start.0, &mut r, &mut v, dt) {
                    Some(loss) if tame => {
                        books.impacts += loss;
                        restart(integrator, bodies, forces, state, (r, v), dt, books);
                    }
                    _ => (state.position, state.velocity) = (r, v),
                }
                state.step_start = start;
                state.broad = broad;
                tame
            }
        }
    }

    /// The event model's step: the method's own step, kept unless a contact begins on its chord;
    /// then the step again from its start, cut at each impact (see [`Contacts::locate`]).
    fn event_step<const DISSIPATION: bool>(
        &self,
        integrator: Integrator,
        simd: Simd,
        bodies: &Bodies<D>,
        forces: &Forces<D>,
        state: &mut State<D>,
        dt: f64,
    ) -> bool {
        let mut start = std::mem::take(&mut state.step_start);
        start.0.clone_from(&state.position);
        start.1.clone_from(&state.velocity);
        let mut books = Books::of(state);
        let mut broad = std::mem::take(&mut state.broad);
        let tame = integrator.step::<D, DISSIPATION>(simd, bodies, forces, state, dt);
        let pairs = broad.find(self, bodies, &start.0, &state.position);
        if !tame
            || self
                .first_on_chord(bodies, pairs, &start.0, &start.1, &state.position)
                .is_none()
        {
            state.step_start = start;
            state.broad = broad;
            return tame;
        }
        books.step += 1;
        let (mut r, mut v) = (start.0.clone(), start.1.clone());
        let mut remaining = dt;
        let sub = |r: &[Vector<D>], v: &[Vector<D>], h: f64| {
            substep::<D, DISSIPATION>(integrator, simd, bodies, forces, r, v, h)
        };
        let mut end = None;
        for _ in 0..IMPACTS_PER_STEP {
            let trial = sub(&r, &v, remaining);
            let pairs = broad.find(self, bodies, &r, &trial.position);
            let Some(first) = self.first_on_chord(bodies, pairs, &r, &v, &trial.position) else {
                end = Some(trial);
                break;
            };
            let h = self.locate(first, &r, remaining, |h| sub(&r, &v, h).position);
            let at = (h > 0.0).then(|| sub(&r, &v, h));
            if let Some(at) = &at {
                books.add(at);
            }
            let (mut r_at, mut v_at) = match at {
                Some(at) => (at.position, at.velocity),
                None => (r.clone(), v.clone()),
            };
            let Some(loss) = self.impulses(first.touch, bodies, pairs, &r_at, &mut v_at) else {
                // Touching without approaching (a body resting on a wall): no impulse; the rest
                // of the step is finished and what then lies inside is put to rest.
                end = Some(sub(&r_at, &v_at, remaining - h));
                break;
            };
            books.impacts += loss;
            std::mem::swap(&mut r, &mut r_at);
            std::mem::swap(&mut v, &mut v_at);
            remaining -= h;
        }
        let end = end.unwrap_or_else(|| {
            books.budget_spent += 1;
            sub(&r, &v, remaining)
        });
        books.add(&end);
        let tame = end
            .position
            .iter()
            .chain(&end.velocity)
            .all(|x| x.iter().all(|&c| super::integrator::is_tame(c)));
        let (mut r, mut v) = (end.position, end.velocity);
        let pairs = broad.find(self, bodies, &r, &r);
        books.impacts += self.rest(bodies, forces, pairs, &mut r, &mut v);
        restart(integrator, bodies, forces, state, (r, v), dt, books);
        state.step_start = start;
        state.broad = broad;
        tame
    }

    /// Body `body`'s gap to wall `wall` at position `r`, and its normal velocity there (positive
    /// away from the wall).
    pub fn wall_gap(&self, body: usize, wall: usize, r: &Vector<D>, v: &Vector<D>) -> (f64, f64) {
        let w = &self.walls[wall];
        (
            w.normal.dot(&(r - w.point)) - self.radius[body],
            w.normal.dot(v),
        )
    }

    /// The gap of a contact at positions `r`.
    fn gap(&self, touch: Touch, r: &[Vector<D>]) -> f64 {
        match touch {
            Touch::Wall { wall, body } => {
                let w = &self.walls[wall];
                w.normal.dot(&(r[body] - w.point)) - self.radius[body]
            }
            Touch::Pair(Pair { a, b, .. }) => {
                (r[b] - r[a]).norm() - (self.radius[a] + self.radius[b])
            }
        }
    }

    /// A contact's unit normal at positions `r`: the wall's, or from a to b for a pair.
    fn normal(&self, touch: Touch, r: &[Vector<D>]) -> Vector<D> {
        match touch {
            Touch::Wall { wall, .. } => self.walls[wall].normal,
            Touch::Pair(Pair { a, b, .. }) => (r[b] - r[a]).normalize(),
        }
    }

    /// A contact's normal velocity along `n`, negative when approaching.
    fn normal_velocity(&self, touch: Touch, n: &Vector<D>, v: &[Vector<D>]) -> f64 {
        match touch {
            Touch::Wall { body, .. } => n.dot(&v[body]),
            Touch::Pair(Pair { a, b, .. }) => n.dot(&(v[b] - v[a])),
        }
    }

    /// A contact's two ends with their inverse masses, a (none for a wall) and b, and its e.
    fn ends(&self, touch: Touch, bodies: &Bodies<D>) -> (Ends, f64) {
        let w = bodies.inverse_mass();
        match touch {
            Touch::Wall { wall, body } => {
                ([None, Some((body, w[body]))], self.walls[wall].restitution)
            }
            Touch::Pair(Pair { a, b, restitution }) => {
                ([Some((a, w[a])), Some((b, w[b]))], restitution)
            }
        }
    }

    /// The projection model after a step from `r0`: every contact found inside moved out to
    /// touching (the two of a pair in inverse proportion to their masses), and its normal
    /// velocity of approach replaced by the one the move from `r0` implies; the kinetic energy
    /// that took out, or `None` when nothing was inside.
    fn project(
        &self,
        bodies: &Bodies<D>,
        pairs: &[Pair],
        r0: &[Vector<D>],
        r: &mut [Vector<D>],
        v: &mut [Vector<D>],
        dt: f64,
    ) -> Option<f64> {
        let mut loss = None;
        for touch in self.touches(bodies, pairs) {
            let gap = self.gap(touch, r);
            if gap >= 0.0 {
                continue;
            }
            let n = self.normal(touch, r);
            self.separate(touch, bodies, n, -gap, r);
            let moved: Vec<Vector<D>> = r.iter().zip(r0).map(|(r, r0)| (r - r0) / dt).collect();
            let implied = self.normal_velocity(touch, &n, &moved).min(0.0);
            let vn = self.normal_velocity(touch, &n, v);
            let (ends, _) = self.ends(touch, bodies);
            let w: f64 = ends.iter().flatten().map(|(_, w)| w).sum();
            let mut taken = 0.0;
            if vn < implied && w > 0.0 {
                self.separate(touch, bodies, n, implied - vn, v);
                taken = 0.5 / w * (vn * vn - implied * implied);
            }
            loss = Some(loss.unwrap_or(0.0) + taken);
        }
        loss
    }

    /// Moves the ends of a contact `by` apart along `n` in `x` (positions, or velocities), shared
    /// in inverse proportion to their masses.
    fn separate(
        &self,
        touch: Touch,
        bodies: &Bodies<D>,
        n: Vector<D>,
        by: f64,
        x: &mut [Vector<D>],
    ) {
        let (ends, _) = self.ends(touch, bodies);
        let w: f64 = ends.iter().flatten().map(|(_, w)| w).sum();
        if w == 0.0 {
            return;
        }
        let [a, b] = ends;
        if let Some((a, wa)) = a {
            x[a] -= n * (by * wa / w);
        }
        if let Some((b, wb)) = b {
            x[b] += n * (by * wb / w);
        }
    }

    /// Every contact a scene checks: each movable body against each wall, then the pairs the
    /// broad phase found (see [`BroadPhase::find`]).
    fn touches<'a>(
        &'a self,
        bodies: &'a Bodies<D>,
        pairs: &'a [Pair],
    ) -> impl Iterator<Item = Touch> + 'a {
        let walls = (0..self.walls.len()).flat_map(move |wall| {
            (0..bodies.len())
                .filter(move |&body| !bodies.is_fixed(body))
                .map(move |body| Touch::Wall { wall, body })
        });
        walls.chain(pairs.iter().map(|&pair| Touch::Pair(pair)))
    }

    /// The contact that begins first on the chord from `r0` to `r1` (the earliest fraction s of
    /// the step), continuous so that nothing passes through in one step: a wall is reached when
    /// the end is behind it; two spheres when their distance on the chord, a quadratic in s, falls
    /// to the sum of their radii, even if they have passed each other by the end. A contact that
    /// touches at the start counts only when approaching (`v0`).
    fn first_on_chord(
        &self,
        bodies: &Bodies<D>,
        pairs: &[Pair],
        r0: &[Vector<D>],
        v0: &[Vector<D>],
        r1: &[Vector<D>],
    ) -> Option<OnChord> {
        let mut first: Option<OnChord> = None;
        for touch in self.touches(bodies, pairs) {
            let Some(on) = self.on_chord(touch, r0, v0, r1) else {
                continue;
            };
            if first.is_none_or(|f| on.s < f.s) {
                first = Some(on);
            }
        }
        first
    }

    fn on_chord(
        &self,
        touch: Touch,
        r0: &[Vector<D>],
        v0: &[Vector<D>],
        r1: &[Vector<D>],
    ) -> Option<OnChord> {
        let (g0, g1) = (self.gap(touch, r0), self.gap(touch, r1));
        let approaching = || self.normal_velocity(touch, &self.normal(touch, r0), v0) < 0.0;
        match touch {
            Touch::Wall { .. } => {
                if g1 >= 0.0 {
                    None
                } else if g0 > 0.0 {
                    Some(OnChord {
                        touch,
                        s: g0 / (g0 - g1),
                        inside: 1.0,
                    })
                } else if approaching() || g1 < g0 {
                    Some(OnChord {
                        touch,
                        s: 0.0,
                        inside: 1.0,
                    })
                } else {
                    None
                }
            }
            Touch::Pair(Pair { a, b, .. }) => {
                let reach = self.radius[a] + self.radius[b];
                let d0 = r0[b] - r0[a];
                let delta = (r1[b] - r1[a]) - d0;
                // |d0 + s·Δ|² = R²: A·s² + B·s + C = 0.
                let (qa, qb, qc) = (
                    delta.norm_squared(),
                    2.0 * d0.dot(&delta),
                    d0.norm_squared() - reach * reach,
                );
                if g0 <= 0.0 {
                    return (approaching() || g1 < g0).then_some(OnChord {
                        touch,
                        s: 0.0,
                        inside: 0.0,
                    });
                }
                let discriminant = qb * qb - 4.0 * qa * qc;
                if qa == 0.0 || discriminant <= 0.0 {
                    return None;
                }
                let root = discriminant.sqrt();
                let (s_in, s_out) = ((-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa));
                (0.0..=1.0).contains(&s_in).then(|| OnChord {
                    touch,
                    s: s_in,
                    inside: (s_in + s_out.min(1.0)) / 2.0,
                })
            }
        }
    }

    /// The time h within `remaining` at which the contact `first` begins on the method's own path:
    /// `path(h)` is where a sub-step of length h from the step's start ends, and h the root of the
    /// contact's gap along it, bracketed between the start (not inside) and a point inside and
    /// found by the Illinois variant of regula falsi to a few units of roundoff of the step. The
    /// returned time is the bracket's end not inside, so that the impact happens out of contact.
    /// Where the path does not reach inside where the chord does (two spheres grazing), the
    /// chord's time is taken.
    fn locate(
        &self,
        first: OnChord,
        r: &[Vector<D>],
        remaining: f64,
        path: impl Fn(f64) -> Vec<Vector<D>>,
    ) -> f64 {
        let gap = |h: f64| self.gap(first.touch, &path(h));
        let (mut lo, mut g_lo) = (0.0, self.gap(first.touch, r));
        if g_lo <= 0.0 {
            return 0.0;
        }
        let (mut hi, mut g_hi) = (first.inside * remaining, 0.0);
        g_hi = if hi > 0.0 { gap(hi) } else { g_hi };
        if g_hi >= 0.0 {
            return first.s * remaining;
        }
        let mut side = 0;
        for _ in 0..200 {
            if hi - lo <= 4.0 * f64::EPSILON * remaining {
                break;
            }
            let mid = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
            let mid = if mid > lo && mid < hi {
                mid
            } else {
                (lo + hi) / 2.0
            };
            let g = gap(mid);
            if g == 0.0 {
                return mid;
            }
            if g > 0.0 {
                (lo, g_lo) = (mid, g);
                if side == 1 {
                    g_hi /= 2.0;
                }
                side = 1;
            } else {
                (hi, g_hi) = (mid, g);
                if side == -1 {
                    g_lo /= 2.0;
                }
                side = -1;
            }
        }
        lo
    }

    /// The impulses at an impact: `first`, the contact located, and every other contact touching
    /// then (its gap within roundoff of 0) and approaching, one after the other in the order
    /// [`Contacts::touches`] lists them (serial handling); returns the kinetic energy they took
    /// out, or `None` when `first` is not approaching (no impulse at all).
    fn impulses(
        &self,
        first: Touch,
        bodies: &Bodies<D>,
        pairs: &[Pair],
        r: &[Vector<D>],
        v: &mut [Vector<D>],
    ) -> Option<f64> {
        let mut loss = self.impulse(first, bodies, r, v)?;
        for touch in self.touches(bodies, pairs).filter(|&t| t != first) {
            if self.gap(touch, r) <= touching(touch, r, self) {
                loss += self.impulse(touch, bodies, r, v).unwrap_or(0.0);
            }
        }
        Some(loss)
    }

    /// j = −(1 + e)·μ·v_n on one approaching contact; the kinetic energy it takes out,
    /// ½·μ·(1 − e²)·v_n², or `None` when the contact is not approaching.
    fn impulse(
        &self,
        touch: Touch,
        bodies: &Bodies<D>,
        r: &[Vector<D>],
        v: &mut [Vector<D>],
    ) -> Option<f64> {
        let n = self.normal(touch, r);
        let vn = self.normal_velocity(touch, &n, v);
        let (ends, e) = self.ends(touch, bodies);
        let w: f64 = ends.iter().flatten().map(|(_, w)| w).sum();
        if vn >= 0.0 || w == 0.0 {
            return None;
        }
        // j = −(1 + e)·μ·v_n, shared as velocity changes j·w_a and j·w_b: Δv_rel = −(1 + e)·v_n.
        self.separate(touch, bodies, n, -(1.0 + e) * vn, v);
        Some(0.5 / w * (1.0 - e * e) * vn * vn)
    }

    /// The reflect model after a step: every body found inside a wall or another body mirrored
    /// out (the two of a pair moved apart in inverse proportion to their masses) and its normal
    /// velocity reversed ×e; the kinetic energy the reversals took out, or `None` when nothing
    /// was inside.
    fn reflect(
        &self,
        bodies: &Bodies<D>,
        pairs: &[Pair],
        r: &mut [Vector<D>],
        v: &mut [Vector<D>],
    ) -> Option<f64> {
        let mut loss = None;
        for touch in self.touches(bodies, pairs) {
            let gap = self.gap(touch, r);
            if gap >= 0.0 {
                continue;
            }
            self.separate(touch, bodies, self.normal(touch, r), -2.0 * gap, r);
            let taken = self.impulse(touch, bodies, r, v).unwrap_or(0.0);
            loss = Some(loss.unwrap_or(0.0) + taken);
        }
        loss
    }

    /// What the event model does with contacts still inside at the end of a step (a body
    /// resting on a wall, which sinks a little in every step, or the impacts past
    /// [`IMPACTS_PER_STEP`]): each is moved out to touching and its approach stopped (e = 0);
    /// returns the energy that took out of kinetic plus potential energy (negative when lifting
    /// the body out put more in).
    fn rest(
        &self,
        bodies: &Bodies<D>,
        forces: &Forces<D>,
        pairs: &[Pair],
        r: &mut [Vector<D>],
        v: &mut [Vector<D>],
    ) -> f64 {
        let inside: Vec<Touch> = self
            .touches(bodies, pairs)
            .filter(|&t| self.gap(t, r) < 0.0)
            .collect();
        if inside.is_empty() {
            return 0.0;
        }
        let energy =
            |r: &[Vector<D>], v: &[Vector<D>]| kinetic(bodies, v) + forces.potential(bodies, r);
        let before = energy(r, v);
        for touch in inside {
            let n = self.normal(touch, r);
            let gap = self.gap(touch, r);
            if gap < 0.0 {
                self.separate(touch, bodies, n, -gap, r);
            }
            let vn = self.normal_velocity(touch, &n, v);
            if vn < 0.0 {
                self.separate(touch, bodies, n, -vn, v);
            }
        }
        before - energy(r, v)
    }
}

impl BroadPhase {
    /// The pairs of one group whose boxes overlap, each box a body's from `from` to `to` widened
    /// by its radius (so that a contact anywhere on a step's chord is among them), in the order
    /// of their bodies: sort-and-sweep along the first axis, O(N·log N) and the pairs found,
    /// with no loop over every pair.
    fn find<const D: usize>(
        &mut self,
        contacts: &Contacts<D>,
        bodies: &Bodies<D>,
        from: &[Vector<D>],
        to: &[Vector<D>],
    ) -> &[Pair] {
        let Self { intervals, pairs } = self;
        intervals.clear();
        pairs.clear();
        let reach = |b: usize, k: usize| {
            let r = contacts.radius[b];
            (from[b][k].min(to[b][k]) - r, from[b][k].max(to[b][k]) + r)
        };
        for (b, group) in contacts.group.iter().enumerate() {
            if group.is_some() {
                let (lo, hi) = reach(b, 0);
                intervals.push((lo, hi, b));
            }
        }
        intervals.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
        for (i, &(_, hi, a)) in intervals.iter().enumerate() {
            for &(lo, _, b) in &intervals[i + 1..] {
                if lo > hi {
                    break;
                }
                let group = contacts.group[a];
                let apart = (1..D).any(|k| {
                    let ((lo_a, hi_a), (lo_b, hi_b)) = (reach(a, k), reach(b, k));
                    lo_b > hi_a || lo_a > hi_b
                });
                if group != contacts.group[b] || apart || bodies.is_fixed(a) && bodies.is_fixed(b) {
                    continue;
                }
                let restitution = group.map_or(1.0, |g| contacts.restitution[g]);
                let (a, b) = (a.min(b), a.max(b));
                pairs.push(Pair { a, b, restitution });
            }
        }
        pairs.sort_unstable_by_key(|p| (p.a, p.b));
        pairs
    }
}

/// The gap within which a contact counts as touching at an impact: roundoff of the positions
/// involved.
fn touching<const D: usize>(touch: Touch, r: &[Vector<D>], contacts: &Contacts<D>) -> f64 {
    let scale = match touch {
        Touch::Wall { body, .. } => r[body].norm() + contacts.radius[body],
        Touch::Pair(Pair { a, b, .. }) => {
            r[a].norm() + r[b].norm() + contacts.radius[a] + contacts.radius[b]
        }
    };
    1e-10 * (1.0 + scale)
}

fn kinetic<const D: usize>(bodies: &Bodies<D>, v: &[Vector<D>]) -> f64 {
    v.iter()
        .zip(bodies.mass())
        .map(|(v, m)| 0.5 * m * v.norm_squared())
        .sum()
}

/// A step of length `h` of `integrator` from positions `r` and velocities `v` (a two-step
/// method restarted there, Verlet by its Taylor start): the method's path through the step, on
/// which the event model locates an impact. Forces of time are not allowed beside contacts, so
/// the sub-step's own clock, starting at 0, gives the same forces.
fn substep<const D: usize, const DISSIPATION: bool>(
    integrator: Integrator,
    simd: Simd,
    bodies: &Bodies<D>,
    forces: &Forces<D>,
    r: &[Vector<D>],
    v: &[Vector<D>],
    h: f64,
) -> State<D> {
    let mut sub = integrator.starting(super::VerletStart::Taylor).start(
        bodies,
        forces,
        r.to_vec(),
        v.to_vec(),
        h,
    );
    integrator
        .starting(super::VerletStart::Taylor)
        .step::<D, DISSIPATION>(simd, bodies, forces, &mut sub, h);
    sub
}

/// Starts `integrator` afresh at `(position, velocity)` with the bookkeeping `books`: after an
/// impact, a method that carries a history (Verlet's r_{n−1}, kept as u_{n−1/2}) gets one
/// consistent with the new velocities, by its Taylor start; the implicit methods keep their
/// system's layout.
fn restart<const D: usize>(
    integrator: Integrator,
    bodies: &Bodies<D>,
    forces: &Forces<D>,
    state: &mut State<D>,
    (position, velocity): (Vec<Vector<D>>, Vec<Vector<D>>),
    dt: f64,
    books: Books,
) {
    let mut fresh = integrator
        .starting(super::VerletStart::Taylor)
        .start(bodies, forces, position, velocity, dt);
    fresh.implicit = state.implicit.take().or(fresh.implicit);
    fresh.step_start = std::mem::take(&mut state.step_start);
    fresh.step = books.step;
    fresh.dissipated = books.dissipated;
    fresh.driven = books.driven;
    fresh.external_work = books.external_work;
    fresh.impacts = books.impacts;
    fresh.work = books.work;
    fresh.budget_spent = books.budget_spent;
    *state = fresh;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::random::Lcg;

    /// The broad phase finds exactly the pairs of one group whose swept boxes overlap, as the
    /// loop over every pair does, on 300 bodies scattered in 3-D in two groups and none.
    #[test]
    fn the_broad_phase_finds_what_the_pair_loop_finds() {
        let mut random = Lcg::new(7);
        let n = 300;
        let mut point = || Vector::<3>::from_fn(|_, _| random.centred() * 4.0);
        let from: Vec<Vector<3>> = (0..n).map(|_| point()).collect();
        let to: Vec<Vector<3>> = from.iter().map(|r| r + point() * 0.1).collect();
        let contacts = Contacts {
            model: ContactModel::Event,
            walls: Vec::new(),
            radius: (0..n).map(|i| 0.05 + 0.01 * (i % 7) as f64).collect(),
            group: (0..n).map(|i| [Some(0), Some(1), None][i % 3]).collect(),
            restitution: vec![1.0, 0.5],
        };
        let bodies = Bodies::<3>::new((0..n).map(|i| (i % 11 != 0).then_some(1.0)));
        let mut broad = BroadPhase::default();
        let found = broad.find(&contacts, &bodies, &from, &to).to_vec();
        let boxed = |b: usize, k: usize| {
            let r = contacts.radius[b];
            (from[b][k].min(to[b][k]) - r, from[b][k].max(to[b][k]) + r)
        };
        let mut expected = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                let overlap = (0..3).all(|k| {
                    let ((la, ha), (lb, hb)) = (boxed(a, k), boxed(b, k));
                    la <= hb && lb <= ha
                });
                let same = contacts.group[a].is_some() && contacts.group[a] == contacts.group[b];
                if overlap && same && !(bodies.is_fixed(a) && bodies.is_fixed(b)) {
                    let restitution = contacts.restitution[contacts.group[a].unwrap()];
                    expected.push(Pair { a, b, restitution });
                }
            }
        }
        assert!(expected.len() > 20, "{}", expected.len());
        assert_eq!(found, expected);
    }
}

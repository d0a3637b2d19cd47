//! What a run's motion measures beyond its energy: the angular momentum of the movable bodies,
//! the pericentres of one body about another (an orbit's period and precession), the swing
//! of a coordinate (a driven oscillator's amplitude), and the heights of a body's bounces.

use nalgebra::Vector3;

use super::{Bodies, Vector};

/// A vector of the scene's dimension as a 3-vector (zeros beyond D).
fn three<const D: usize>(x: &Vector<D>) -> Vector3<f64> {
    Vector3::from_fn(|i, _| if i < D { x[i] } else { 0.0 })
}

/// Σ m·(r − c) × v over the movable bodies, about the point `centre`, as a 3-vector (in 2-D along
/// z; in 1-D always zero). Conserved when every force is central about c or acts between pairs
/// along their line: a Kepler orbit about a fixed sun at c, free bodies that attract each other.
pub fn angular_momentum<const D: usize>(
    bodies: &Bodies<D>,
    centre: Vector<D>,
    position: &[Vector<D>],
    velocity: &[Vector<D>],
) -> Vector3<f64> {
    position
        .iter()
        .zip(velocity)
        .zip(bodies.mass())
        .map(|((r, v), m)| three(&(r - centre)).cross(&three(v)) * *m)
        .sum()
}

/// The pericentres of one body about another: every step at which their distance passed a
/// minimum, with the time of the minimum (the vertex of the parabola through the three
/// distances around it) and the eccentricity (Laplace–Runge–Lenz) vector
/// e = w × (d × w)/μ − d/|d| there, which points at the pericentre of the osculating orbit
/// (d the separation, w the relative velocity, μ = G·(the masses that pull)). Its turn from one
/// pericentre to the next is the orbit's precession: the numerical orbit's e oscillates within an
/// orbit, nearly alike at every pericentre (each falls at another point of a step), so the mean
/// turn from the first to the last is the secular part.
#[derive(Clone, Debug)]
pub struct Pericentres {
    mu: f64,
    /// The last three (t, |d|, e) seen.
    recent: [(f64, f64, Vector3<f64>); 3],
    seen: usize,
    /// The time of the first pericentre and of the last, the count, and the sum of the signed
    /// turns of e between successive ones (about the orbit's normal).
    first: Option<f64>,
    last: Option<(f64, Vector3<f64>)>,
    passages: usize,
    turned: f64,
    /// The smallest |e| at a pericentre.
    least_eccentricity: f64,
}

/// The smallest eccentricity at which [`Pericentres::precession`] measures a turn.
pub const LEAST_ECCENTRICITY: f64 = 0.01;

const TOO_FEW_PERICENTRES: &str = "fewer than two pericentres in the run: no orbit to measure";

impl Pericentres {
    /// A tracker for a relative orbit under d̈ = −μ·d/|d|³.
    pub fn new(mu: f64) -> Self {
        Self {
            mu,
            recent: [(0.0, 0.0, Vector3::zeros()); 3],
            seen: 0,
            first: None,
            last: None,
            passages: 0,
            turned: 0.0,
            least_eccentricity: f64::INFINITY,
        }
    }

    /// Records the separation d and the relative velocity w at time `t`.
    pub fn push<const D: usize>(&mut self, t: f64, d: Vector<D>, w: Vector<D>) {
        let (d, w) = (three(&d), three(&w));
        let r = d.norm();
        let e = w.cross(&d.cross(&w)) / self.mu - d / r.max(f64::MIN_POSITIVE);
        self.recent.rotate_left(1);
        self.recent[2] = (t, r, e);
        self.seen += 1;
        let [(t0, r0, _), (t1, r1, e1), (_, r2, _)] = self.recent;
        if self.seen < 3 || !(r1 < r0 && r1 <= r2) {
            return;
        }
        let curvature = r0 - 2.0 * r1 + r2;
        let shift = if curvature > 0.0 {
            0.5 * (r0 - r2) / curvature
        } else {
            0.0
        };
        let at = t1 + shift * (t1 - t0);
        self.least_eccentricity = self.least_eccentricity.min(e1.norm());
        if let Some((_, previous)) = self.last {
            // The orbit's normal orients the turn; a radial fall has none, and no turn.
            let normal = d
                .cross(&w)
                .try_normalize(0.0)
                .unwrap_or_else(Vector3::zeros);
            self.turned += previous.cross(&e1).dot(&normal).atan2(previous.dot(&e1));
        } else {
            self.first = Some(at);
        }
        self.last = Some((at, e1));
        self.passages += 1;
    }

    /// The mean time between successive pericentres, or why there is none.
    pub fn period(&self) -> Result<f64, &'static str> {
        match (self.first, self.last) {
            (Some(first), Some((last, _))) if self.passages > 1 => {
                Ok((last - first) / (self.passages - 1) as f64)
            }
            _ => Err(TOO_FEW_PERICENTRES),
        }
    }

    /// The mean angle, in radians, by which the pericentre turns from one to the next (positive
    /// in the orbit's own sense), or why there is none: fewer than two pericentres, or an orbit
    /// so nearly circular (e < [`LEAST_ECCENTRICITY`] at a pericentre) that its pericentre is
    /// where the method's wobble within an orbit puts it.
    pub fn precession(&self) -> Result<f64, &'static str> {
        if self.passages < 2 {
            return Err(TOO_FEW_PERICENTRES);
        }
        if self.least_eccentricity < LEAST_ECCENTRICITY {
            return Err(
                "the orbit is nearly circular (e < 0.01 at a pericentre): its pericentre \
                        is where the method's wobble puts it, and its turn is no precession",
            );
        }
        Ok(self.turned / (self.passages - 1) as f64)
    }
}

/// The range a coordinate swings over: half of max − min of the values pushed.
#[derive(Clone, Copy, Debug)]
pub struct Swing {
    low: f64,
    high: f64,
}

impl Default for Swing {
    fn default() -> Self {
        Self {
            low: f64::INFINITY,
            high: f64::NEG_INFINITY,
        }
    }
}

impl Swing {
    pub fn push(&mut self, x: f64) {
        self.low = self.low.min(x);
        self.high = self.high.max(x);
    }

    /// (max − min)/2, where anything was pushed.
    pub fn amplitude(&self) -> Option<f64> {
        (self.high >= self.low).then(|| (self.high - self.low) / 2.0)
    }
}

/// The heights a body bounces to above a wall under uniform gravity: at each apex (the normal
/// velocity turning from ≥ 0 to < 0 between two steps), the top of the free flight through the
/// state before it, gap + v_n²/(2·g_n), g_n the gravity toward the wall: exact for a method that
/// is exact in free flight (Verlet, RK4, Yoshida 4), and within O(g_n·dt²) of the highest step
/// for the others. Height 0 is the drop, height n the top after the n-th impact.
#[derive(Clone, Debug)]
pub struct Bounces {
    gravity: f64,
    previous: Option<(f64, f64)>,
    heights: Vec<f64>,
    keep: usize,
}

impl Bounces {
    /// A tracker of the first `keep` heights, under gravity `gravity` (> 0) toward the wall.
    pub fn new(gravity: f64, keep: usize) -> Self {
        Self {
            gravity,
            previous: None,
            heights: Vec::new(),
            keep,
        }
    }

    /// The body's gap to the wall and its normal velocity (positive away from it) at one step.
    pub fn push(&mut self, gap: f64, normal_velocity: f64) {
        if let Some((gap, vn)) = self.previous
            && vn >= 0.0
            && normal_velocity < 0.0
            && self.heights.len() < self.keep
        {
            self.heights.push(gap + vn * vn / (2.0 * self.gravity));
        }
        self.previous = Some((gap, normal_velocity));
    }

    /// The heights so far, the drop's first.
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }
}

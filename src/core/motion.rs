//! What a run's motion measures beyond its energy: the angular momentum of the movable bodies,
//! the pericentres of one body about another (an orbit's period and precession), and the swing
//! of a coordinate (a driven oscillator's amplitude).

use nalgebra::Vector3;

use super::{Bodies, Vector};

/// A vector of the scene's dimension as a 3-vector (zeros beyond D).
fn three<const D: usize>(x: &Vector<D>) -> Vector3<f64> {
    Vector3::from_fn(|i, _| if i < D { x[i] } else { 0.0 })
}

/// Σ m·r × v over the movable bodies, about the origin, as a 3-vector (in 2-D along z; in 1-D
/// always zero). Conserved when every force is central about the origin or acts between pairs
/// along their line: a Kepler orbit about a fixed sun at the origin, free bodies that attract
/// each other.
pub fn angular_momentum<const D: usize>(
    bodies: &Bodies<D>,
    position: &[Vector<D>],
    velocity: &[Vector<D>],
) -> Vector3<f64> {
    position
        .iter()
        .zip(velocity)
        .zip(bodies.mass())
        .map(|((r, v), m)| three(r).cross(&three(v)) * *m)
        .sum()
}

/// The pericentres of one body about another: every step at which their distance passed a
/// minimum, with the time of the minimum (the vertex of the parabola through the three
/// distances around it) and the eccentricity (Laplace–Runge–Lenz) vector
/// e = w × (d × w)/μ − d/|d| there, which points at the pericentre of the osculating orbit
/// (d the separation, w the relative velocity, μ = G·(the masses that pull)). Its turn from one
/// pericentre to the next is the orbit's precession: the numerical orbit's e oscillates within an
/// orbit, but alike at every pericentre, so the turn between pericentres is the secular part.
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
}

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
        if let Some((_, previous)) = self.last {
            let normal = d.cross(&w);
            let turn = previous
                .cross(&e1)
                .dot(&normal.normalize())
                .atan2(previous.dot(&e1));
            self.turned += turn;
        } else {
            self.first = Some(at);
        }
        self.last = Some((at, e1));
        self.passages += 1;
    }

    /// The mean time between successive pericentres, where there were at least two.
    pub fn period(&self) -> Option<f64> {
        let (first, (last, _)) = (self.first?, self.last?);
        (self.passages > 1).then(|| (last - first) / (self.passages - 1) as f64)
    }

    /// The mean angle, in radians, by which the pericentre turns from one to the next (positive
    /// in the orbit's own sense), where there were at least two.
    pub fn precession(&self) -> Option<f64> {
        (self.passages > 1).then(|| self.turned / (self.passages - 1) as f64)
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

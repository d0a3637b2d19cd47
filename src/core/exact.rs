//! Closed-form solutions for the scenes that have one.

use super::Vector;

/// The exact motion of a scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Exact<const D: usize> {
    /// Every movable body follows r(t) = r_0 + v_0·t + g·t²/2.
    FreeFall {
        gravity: Vector<D>,
        position: Vec<Vector<D>>,
        velocity: Vec<Vector<D>>,
        fixed: Vec<bool>,
    },
    /// One body on a linear spring to a fixed anchor; every other body stays where it is.
    Harmonic {
        oscillator: Oscillator<D>,
        position: Vec<Vector<D>>,
    },
}

impl<const D: usize> Exact<D> {
    /// Position and velocity of `body` at time `t`.
    pub fn state(&self, body: usize, t: f64) -> (Vector<D>, Vector<D>) {
        match self {
            Self::FreeFall {
                gravity,
                position,
                velocity,
                fixed,
            } => {
                if fixed[body] {
                    (position[body], Vector::zeros())
                } else {
                    let (r0, v0) = (position[body], velocity[body]);
                    (r0 + v0 * t + gravity * (t * t / 2.0), v0 + gravity * t)
                }
            }
            Self::Harmonic {
                oscillator,
                position,
            } => {
                if body == oscillator.body {
                    oscillator.state(t)
                } else {
                    (position[body], Vector::zeros())
                }
            }
        }
    }
}

/// m·ÿ = −k·y − c·ẏ + F(t) for the displacement y = r − r_eq from the equilibrium, written as
/// ÿ + γ·ẏ + ω²·y = f(t) with ω² = k/m, γ = c/m and f = F/m; every regime of damping, with or
/// without a periodic drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oscillator<const D: usize> {
    pub body: usize,
    pub equilibrium: Vector<D>,
    pub omega: f64,
    pub gamma: f64,
    pub displacement: Vector<D>,
    pub velocity: Vector<D>,
    pub drive: Option<Forcing<D>>,
}

/// f(t) = a·cos(Ω·t + φ): a periodic drive divided by the mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Forcing<const D: usize> {
    pub acceleration: Vector<D>,
    pub angular_frequency: f64,
    pub phase: f64,
}

impl<const D: usize> Forcing<D> {
    /// The steady (particular) solution of ÿ + γ·ẏ + ω²·y = a·cos(Ω·t + φ) and its velocity:
    /// y_p = a·|H|·cos(Ω·t + φ − δ) with H = 1/(ω² − Ω² + iγΩ) = |H|·e^{−iδ}; at resonance
    /// without damping (Ω = ω, γ = 0), the growing y_p = a·t·sin(ω·t + φ)/(2ω).
    pub fn particular(&self, omega: f64, gamma: f64, t: f64) -> (Vector<D>, Vector<D>) {
        let big_omega = self.angular_frequency;
        let detuning = omega * omega - big_omega * big_omega;
        let a = self.acceleration;
        if gamma == 0.0 && detuning == 0.0 {
            let (sin, cos) = (omega * t + self.phase).sin_cos();
            let k = 1.0 / (2.0 * omega);
            return (a * (k * t * sin), a * (k * (sin + omega * t * cos)));
        }
        let gain = steady_gain(omega, gamma, big_omega);
        let lag = (gamma * big_omega).atan2(detuning);
        let (sin, cos) = (big_omega * t + self.phase - lag).sin_cos();
        (a * (gain * cos), a * (-gain * big_omega * sin))
    }
}

/// |H(Ω)| = 1/|ω² − Ω² + iγΩ|: the steady amplitude of ÿ + γ·ẏ + ω²·y = a·cos(Ω·t + φ) per unit
/// of a (infinite at Ω = ω without damping). It peaks at Ω = √(ω² − γ²/2) where γ² < 2ω².
pub fn steady_gain(omega: f64, gamma: f64, drive_frequency: f64) -> f64 {
    1.0 / (omega * omega - drive_frequency * drive_frequency).hypot(gamma * drive_frequency)
}

impl<const D: usize> Oscillator<D> {
    /// Position and velocity at time `t`: the free motion from the start less the drive's steady
    /// solution there, plus the steady solution.
    pub fn state(&self, t: f64) -> (Vector<D>, Vector<D>) {
        let Some(drive) = self.drive else {
            return self.free(t);
        };
        let (y0, v0) = drive.particular(self.omega, self.gamma, 0.0);
        let free = Self {
            displacement: self.displacement - y0,
            velocity: self.velocity - v0,
            drive: None,
            ..*self
        };
        let (r, v) = free.free(t);
        let (y, dy) = drive.particular(self.omega, self.gamma, t);
        (r + y, v + dy)
    }

    /// The motion without the drive.
    fn free(&self, t: f64) -> (Vector<D>, Vector<D>) {
        // y(t) = e^{−βt}·(y₀·C(t) + (ẏ₀ + β·y₀)·S(t)), β = γ/2, with C and S the cos/sin,
        // 1/t or cosh/sinh pair of the under-, critically or over-damped case.
        // All four come multiplied by e^{−βt} already, so that nothing overflows.
        let beta = self.gamma / 2.0;
        let discriminant = self.omega * self.omega - beta * beta;
        let (c, s, dc, ds) = if discriminant >= 0.0 {
            let decay = (-beta * t).exp();
            let (c, s, dc, ds) = if discriminant > 0.0 {
                let w = discriminant.sqrt();
                let (sin, cos) = (w * t).sin_cos();
                (cos, sin / w, -w * sin, cos)
            } else {
                (1.0, t, 0.0, 1.0)
            };
            (c * decay, s * decay, dc * decay, ds * decay)
        } else {
            // e^{−βt}·cosh(wt) = (e^{(w−β)t} + e^{−(w+β)t})/2 with w < β: both exponents ≤ 0.
            let w = (-discriminant).sqrt();
            // w − β = −ω²/(w + β), without the cancellation when ζ ≫ 1.
            let slow_rate = -self.omega * self.omega / (w + beta);
            let (slow, fast) = ((slow_rate * t).exp(), (-(w + beta) * t).exp());
            let (cosh, sinh) = ((slow + fast) / 2.0, (slow - fast) / 2.0);
            (cosh, sinh / w, w * sinh, cosh)
        };
        let y0 = self.displacement;
        let b = self.velocity + y0 * beta;
        let y = y0 * c + b * s;
        let dy = y0 * dc + b * ds - y * beta;
        (self.equilibrium + y, dy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oscillator(omega: f64, gamma: f64) -> Oscillator<1> {
        Oscillator {
            body: 0,
            equilibrium: nalgebra::Vector1::new(0.5),
            omega,
            gamma,
            displacement: nalgebra::Vector1::new(1.0),
            velocity: nalgebra::Vector1::new(-0.3),
            drive: None,
        }
    }

    /// Heavy damping (ζ = 25) evaluates cosh and sinh without overflow: the state stays finite out
    /// to t = 1e4, and at 20 s the displacement has decayed at the slow rate ≈ ω²/γ only.
    #[test]
    fn heavy_damping_stays_finite() {
        let o = oscillator(2.0, 100.0);
        for t in [14.5, 16.0, 20.0, 1e4] {
            let (r, v) = o.state(t);
            assert!(r.x.is_finite() && v.x.is_finite(), "t = {t}");
        }
        // The slow root ≈ −ω²/γ = −0.04: after 20 s the displacement is ~e^{−0.8} of its start.
        let y = o.state(20.0).0.x - 0.5;
        assert!((0.3..0.6).contains(&y), "{y}");
    }

    /// Every regime, driven (off resonance, at it, at it undamped) or not, satisfies the initial
    /// conditions and ÿ + γẏ + ω²y = f(t) (by central differences).
    #[test]
    fn every_damping_regime_solves_the_equation() {
        let drives = [None, Some(1.3), Some(2.0)].map(|frequency| {
            frequency.map(|angular_frequency| Forcing {
                acceleration: nalgebra::Vector1::new(0.7),
                angular_frequency,
                phase: 0.4,
            })
        });
        let regimes = [(2.0, 0.0), (2.0, 0.4), (2.0, 4.0), (2.0, 9.0)];
        for ((omega, gamma), drive) in regimes
            .into_iter()
            .flat_map(|regime| drives.map(|drive| (regime, drive)))
        {
            let o = Oscillator {
                drive,
                ..oscillator(omega, gamma)
            };
            let f = |t: f64| {
                drive.map_or(0.0, |d| {
                    d.acceleration.x * (d.angular_frequency * t + d.phase).cos()
                })
            };
            let (r0, v0) = o.state(0.0);
            assert!((r0.x - 1.5).abs() < 1e-14 && (v0.x + 0.3).abs() < 1e-14);
            let h = 1e-4;
            for t in [0.3, 1.0, 2.7] {
                let y = |t| o.state(t).0.x - 0.5;
                let (_, v) = o.state(t);
                let acc = (y(t + h) - 2.0 * y(t) + y(t - h)) / (h * h);
                let speed = (y(t + h) - y(t - h)) / (2.0 * h);
                assert!((speed - v.x).abs() < 1e-7, "ẏ at ω={omega} γ={gamma}");
                let residual = acc + gamma * v.x + omega * omega * y(t) - f(t);
                assert!(
                    residual.abs() < 1e-5,
                    "residual {residual} at ω={omega} γ={gamma}"
                );
            }
        }
    }
}

//! The force terms a scene may declare. A scene holds only the terms it needs, so free fall runs
//! no spring loop and a chain runs no pair search.

use super::{Bodies, Vector};

/// A spring between bodies `a` and `b`.
///
/// With d = r_b − r_a and u = d/|d|: for rest length L > 0 the force on `a` is
/// F_a = [k(|d| − L) + c·(v_b − v_a)·u]·u; for L = 0 (the linear, harmonic spring)
/// F_a = k·d + c·(v_b − v_a). Always F_b = −F_a, so springs conserve momentum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    pub a: usize,
    pub b: usize,
    pub stiffness: f64,
    pub rest_length: f64,
    pub damping: f64,
}

impl Spring {
    /// The force on `a` and the power its damper dissipates.
    #[inline]
    fn force<const D: usize>(&self, d: Vector<D>, dv: Vector<D>) -> (Vector<D>, f64) {
        if self.rest_length == 0.0 {
            return (
                d * self.stiffness + dv * self.damping,
                self.damping * dv.norm_squared(),
            );
        }
        let length = d.norm();
        if length == 0.0 {
            // Coincident ends: the direction is undefined, so the spring pushes nowhere.
            return (Vector::zeros(), 0.0);
        }
        let u = d / length;
        let closing = dv.dot(&u);
        let magnitude = self.stiffness * (length - self.rest_length) + self.damping * closing;
        (u * magnitude, self.damping * closing * closing)
    }

    fn potential<const D: usize>(&self, d: Vector<D>) -> f64 {
        let stretch = d.norm() - self.rest_length;
        0.5 * self.stiffness * stretch * stretch
    }
}

/// A stiff damped spring from one body to a point that is not a body (the mouse cursor): an
/// external force, so it takes no part in the energy bookkeeping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tether<const D: usize> {
    pub body: usize,
    pub target: Vector<D>,
    pub stiffness: f64,
    pub damping: f64,
}

/// One term of the total force.
#[derive(Clone, Debug, PartialEq)]
pub enum ForceTerm<const D: usize> {
    /// Uniform gravity: F = m·g.
    Gravity(Vector<D>),
    /// Linear drag: F = −drag·v.
    Drag(f64),
    /// Springs between pairs of bodies.
    Springs(Vec<Spring>),
}

/// The force terms of a scene, and an optional tether.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Forces<const D: usize> {
    terms: Vec<ForceTerm<D>>,
    pub tether: Option<Tether<D>>,
}

impl<const D: usize> Forces<D> {
    /// Keeps only the terms that do something: zero gravity, zero drag and no springs are dropped.
    pub fn new(terms: impl IntoIterator<Item = ForceTerm<D>>) -> Self {
        let terms = terms
            .into_iter()
            .filter(|term| match term {
                ForceTerm::Gravity(g) => *g != Vector::<D>::zeros(),
                ForceTerm::Drag(drag) => *drag != 0.0,
                ForceTerm::Springs(springs) => !springs.is_empty(),
            })
            .collect();
        Self {
            terms,
            tether: None,
        }
    }

    pub fn terms(&self) -> &[ForceTerm<D>] {
        &self.terms
    }

    /// Whether any term depends on velocity (what Verlet's prediction is for).
    pub fn depend_on_velocity(&self) -> bool {
        self.tether.is_some_and(|t| t.damping > 0.0)
            || self.terms.iter().any(|term| match term {
                ForceTerm::Gravity(_) => false,
                ForceTerm::Drag(_) => true,
                ForceTerm::Springs(springs) => springs.iter().any(|s| s.damping > 0.0),
            })
    }

    /// Writes F(r, v) into `force` and returns the power the dissipative terms take out.
    pub fn accumulate(
        &self,
        bodies: &Bodies,
        position: &[Vector<D>],
        velocity: &[Vector<D>],
        force: &mut [Vector<D>],
    ) -> f64 {
        force.fill(Vector::zeros());
        let mut power = 0.0;
        for term in &self.terms {
            match term {
                ForceTerm::Gravity(g) => {
                    for (f, m) in force.iter_mut().zip(&bodies.mass) {
                        *f += g * *m;
                    }
                }
                ForceTerm::Drag(drag) => {
                    for (f, v) in force.iter_mut().zip(velocity) {
                        *f -= v * *drag;
                        power += drag * v.norm_squared();
                    }
                }
                ForceTerm::Springs(springs) => {
                    for s in springs {
                        let d = position[s.b] - position[s.a];
                        let dv = velocity[s.b] - velocity[s.a];
                        let (on_a, dissipated) = s.force(d, dv);
                        force[s.a] += on_a;
                        force[s.b] -= on_a;
                        power += dissipated;
                    }
                }
            }
        }
        if let Some(t) = &self.tether {
            force[t.body] +=
                (t.target - position[t.body]) * t.stiffness - velocity[t.body] * t.damping;
        }
        power
    }

    /// The potential energy: −Σ m·g·r over movable bodies plus Σ ½k(|d| − L)² over springs.
    pub fn potential(&self, bodies: &Bodies, position: &[Vector<D>]) -> f64 {
        self.terms
            .iter()
            .map(|term| match term {
                ForceTerm::Gravity(g) => -position
                    .iter()
                    .enumerate()
                    .filter(|&(i, _)| !bodies.is_fixed(i))
                    .map(|(i, r)| bodies.mass[i] * g.dot(r))
                    .sum::<f64>(),
                ForceTerm::Drag(_) => 0.0,
                ForceTerm::Springs(springs) => springs
                    .iter()
                    .map(|s| s.potential(position[s.b] - position[s.a]))
                    .sum(),
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector1, Vector2};

    fn spring(rest_length: f64, damping: f64) -> Spring {
        Spring {
            a: 0,
            b: 1,
            stiffness: 3.0,
            rest_length,
            damping,
        }
    }

    #[test]
    fn linear_spring_pulls_with_k_times_d() {
        let (f, p) = spring(0.0, 0.5).force(Vector2::new(1.0, 2.0), Vector2::new(0.0, 2.0));
        assert_eq!(f, Vector2::new(3.0, 7.0));
        assert_eq!(p, 2.0);
    }

    #[test]
    fn spring_damping_acts_only_along_the_spring() {
        // Sliding sideways neither stretches nor damps a spring of positive rest length.
        let (f, p) = spring(1.0, 0.5).force(Vector2::new(2.0, 0.0), Vector2::new(0.0, 5.0));
        assert_eq!(f, Vector2::new(3.0, 0.0));
        assert_eq!(p, 0.0);
    }

    #[test]
    fn coincident_ends_give_no_nan() {
        for rest_length in [0.0, 1.0] {
            let (f, p) = spring(rest_length, 1.0)
                .force(Vector::<3>::zeros(), nalgebra::Vector3::new(1.0, 0.0, 0.0));
            assert!(f.iter().all(|c| c.is_finite()) && p.is_finite());
            assert!(
                spring(rest_length, 1.0)
                    .potential(Vector::<3>::zeros())
                    .is_finite()
            );
        }
    }

    #[test]
    fn drag_takes_out_drag_times_speed_squared() {
        let forces = Forces::<1>::new([ForceTerm::Drag(0.5)]);
        let bodies = Bodies::new([Some(2.0)]);
        let mut f = [Vector::zeros()];
        let power = forces.accumulate(&bodies, &[Vector::zeros()], &[Vector1::new(4.0)], &mut f);
        assert_eq!((f[0].x, power), (-2.0, 8.0));
    }

    #[test]
    fn fixed_bodies_carry_no_gravitational_energy() {
        let forces = Forces::<1>::new([ForceTerm::Gravity(Vector1::new(-10.0))]);
        let bodies = Bodies::new([None, Some(2.0)]);
        let e = forces.potential(&bodies, &[Vector1::new(5.0), Vector1::new(3.0)]);
        assert_eq!(e, 60.0);
    }

    #[test]
    fn inert_terms_are_dropped() {
        let forces = Forces::<2>::new([
            ForceTerm::Gravity(Vector::zeros()),
            ForceTerm::Drag(0.0),
            ForceTerm::Springs(vec![]),
        ]);
        assert!(forces.terms().is_empty());
    }
}

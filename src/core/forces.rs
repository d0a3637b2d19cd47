//! The force terms a scene may declare. A scene holds only the terms it needs, so free fall runs
//! no spring loop and a chain runs no pair search.

mod chain;
mod drive;
mod gravitation;
mod linearise;
mod spring;
mod tether;

use std::ops::{Add, Mul};

use super::{Bodies, Simd, Vector};

pub use chain::Chain;
use chain::find_chains;
pub use drive::{Drive, Shake};
pub use gravitation::Gravitation;
pub use linearise::{Block, Coupling, Part};
pub use spring::{Spring, SpringLaw};
pub use tether::Tether;

/// One term of the total force.
#[derive(Clone, Debug, PartialEq)]
pub enum ForceTerm<const D: usize> {
    /// Uniform gravity: F = m·g.
    Gravity(Vector<D>),
    /// Linear drag: F = −drag·v.
    Drag(f64),
    /// Springs between any pairs of bodies.
    Springs(Vec<Spring>),
    /// Springs between consecutive bodies.
    Chain(Chain),
    /// Periodic forces on bodies: F(t) = F₀·cos(Ω·t + φ).
    Drives(Vec<Drive<D>>),
    /// Newton's gravitation between listed bodies.
    Gravitation(Gravitation),
}

/// The power of the forces that are not conservative, at one instant: what the dissipative terms
/// take out (see [`Forces::accumulate`]), and what the forces of time put in (see
/// [`Forces::driven_power`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Power {
    pub dissipated: f64,
    pub driven: f64,
}

impl Add for Power {
    type Output = Self;
    fn add(self, other: Self) -> Self {
        Self {
            dissipated: self.dissipated + other.dissipated,
            driven: self.driven + other.driven,
        }
    }
}

impl Mul<f64> for Power {
    type Output = Self;
    fn mul(self, h: f64) -> Self {
        Self {
            dissipated: self.dissipated * h,
            driven: self.driven * h,
        }
    }
}

/// The force terms of a scene, the fixed bodies it moves on prescribed paths, and an optional
/// tether.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Forces<const D: usize> {
    terms: Vec<ForceTerm<D>>,
    shakes: Vec<Shake<D>>,
    pub tether: Option<Tether<D>>,
}

impl<const D: usize> Forces<D> {
    /// Keeps only the terms that do something (zero gravity, zero drag, no springs, no drives and
    /// gravitation of fewer than two bodies are dropped), turns runs of consecutive springs into
    /// [`Chain`]s, and puts gravity first: it initialises the forces, saving a pass that zeroes
    /// them.
    pub fn new(terms: impl IntoIterator<Item = ForceTerm<D>>) -> Self {
        let mut terms: Vec<ForceTerm<D>> = terms
            .into_iter()
            .flat_map(|term| match term {
                ForceTerm::Springs(springs) => {
                    let (chains, rest) = find_chains(springs);
                    chains
                        .into_iter()
                        .map(ForceTerm::Chain)
                        .chain([ForceTerm::Springs(rest)])
                        .collect()
                }
                term => vec![term],
            })
            .filter(|term| match term {
                ForceTerm::Gravity(g) => *g != Vector::<D>::zeros(),
                ForceTerm::Drag(drag) => *drag != 0.0,
                ForceTerm::Springs(springs) => !springs.is_empty(),
                ForceTerm::Chain(_) => true,
                ForceTerm::Drives(drives) => !drives.is_empty(),
                ForceTerm::Gravitation(g) => g.bodies.len() >= 2,
            })
            .collect();
        terms.sort_by_key(|term| !matches!(term, ForceTerm::Gravity(_)));
        Self {
            terms,
            shakes: Vec::new(),
            tether: None,
        }
    }

    /// The same forces with fixed bodies moved on `shakes`.
    pub fn shaking(mut self, shakes: Vec<Shake<D>>) -> Self {
        self.shakes = shakes;
        self
    }

    pub fn terms(&self) -> &[ForceTerm<D>] {
        &self.terms
    }

    /// The fixed bodies moved on prescribed paths.
    pub fn shakes(&self) -> &[Shake<D>] {
        &self.shakes
    }

    /// Whether no force depends on time (no drive, no shaken anchor).
    pub fn is_autonomous(&self) -> bool {
        self.shakes.is_empty() && !self.terms.iter().any(|t| matches!(t, ForceTerm::Drives(_)))
    }

    /// The forces without their dependence on time: the drives left out and the shaken anchors
    /// held at their paths' centres, the part linear theory and the stability trials analyse (on
    /// springs without rest length a drive only adds to the motion; on a nonlinear scene, or
    /// through a shaken anchor, a force of time can change how a perturbation grows).
    pub fn autonomous(&self) -> Self {
        Self {
            terms: self
                .terms
                .iter()
                .filter(|t| !matches!(t, ForceTerm::Drives(_)))
                .cloned()
                .collect(),
            shakes: Vec::new(),
            tether: self.tether,
        }
    }

    /// Whether the scene has gravitation between bodies.
    pub fn has_gravitation(&self) -> bool {
        self.gravitation().is_some()
    }

    /// The first group of bodies that attract each other, where there is one.
    pub fn gravitation(&self) -> Option<&Gravitation> {
        self.terms.iter().find_map(|t| match t {
            ForceTerm::Gravitation(g) => Some(g),
            _ => None,
        })
    }

    /// The first drive, where there is one.
    pub fn first_drive(&self) -> Option<&Drive<D>> {
        self.terms.iter().find_map(|t| match t {
            ForceTerm::Drives(drives) => drives.first(),
            _ => None,
        })
    }

    /// The linear drag coefficient, zero where the scene declared none.
    pub fn drag(&self) -> f64 {
        self.terms
            .iter()
            .find_map(|term| match term {
                ForceTerm::Drag(drag) => Some(*drag),
                _ => None,
            })
            .unwrap_or(0.0)
    }

    /// Moves every shaken anchor to its place at time `t`: its position and its velocity, and its
    /// half-step velocity where the method carries one (`half_step` empty otherwise), so that a
    /// method's own update of a fixed body never lags its path. Called before every force
    /// evaluation.
    #[inline(always)]
    pub fn place(
        &self,
        t: f64,
        position: &mut [Vector<D>],
        velocity: &mut [Vector<D>],
        half_step: &mut [Vector<D>],
    ) {
        for shake in &self.shakes {
            let (r, v) = shake.state(t);
            position[shake.body] = r;
            velocity[shake.body] = v;
            if let Some(u) = half_step.get_mut(shake.body) {
                *u = v;
            }
        }
    }

    /// The uniform gravity g, zero where the scene declared none.
    pub fn gravity(&self) -> Vector<D> {
        self.terms
            .iter()
            .find_map(|term| match term {
                ForceTerm::Gravity(g) => Some(*g),
                _ => None,
            })
            .unwrap_or_else(Vector::zeros)
    }

    /// Every spring, chains unrolled.
    pub fn springs(&self) -> Vec<Spring> {
        self.terms
            .iter()
            .flat_map(|term| match term {
                ForceTerm::Springs(springs) => springs.clone(),
                ForceTerm::Chain(chain) => chain.springs().collect(),
                _ => Vec::new(),
            })
            .collect()
    }

    /// Writes F(r, v, t) into `force` (the shaken anchors must be in their places at `t`: see
    /// [`Forces::place`]) and returns the power the dissipative terms take out.
    ///
    /// With `DISSIPATION = false` the power is not summed (0 is returned): timing runs measure
    /// the method alone, as a game would run it, without the bookkeeping that checks it.
    ///
    /// Always inlined, so that it is compiled for the instruction set of the step that calls it
    /// (see [`Simd::run`]); `simd` names that instruction set, for the loops written for one.
    #[inline(always)]
    pub fn accumulate<const DISSIPATION: bool>(
        &self,
        simd: Simd,
        bodies: &Bodies<D>,
        position: &[Vector<D>],
        velocity: &[Vector<D>],
        t: f64,
        force: &mut [Vector<D>],
    ) -> f64 {
        self.sum::<DISSIPATION, true>(simd, bodies, position, velocity, t, force)
    }

    /// [`Forces::accumulate`] without the springs: the forces XPBD applies as forces, its springs
    /// being constraints.
    #[inline(always)]
    pub fn accumulate_besides_springs<const DISSIPATION: bool>(
        &self,
        simd: Simd,
        bodies: &Bodies<D>,
        position: &[Vector<D>],
        velocity: &[Vector<D>],
        t: f64,
        force: &mut [Vector<D>],
    ) -> f64 {
        self.sum::<DISSIPATION, false>(simd, bodies, position, velocity, t, force)
    }

    /// The sum of the terms, the springs and chains only with `SPRINGS`.
    #[inline(always)]
    fn sum<const DISSIPATION: bool, const SPRINGS: bool>(
        &self,
        simd: Simd,
        bodies: &Bodies<D>,
        position: &[Vector<D>],
        velocity: &[Vector<D>],
        t: f64,
        force: &mut [Vector<D>],
    ) -> f64 {
        // The forces start as m·g, with g = 0 when the scene has no gravity (0·m is +0, masses
        // being finite and not negative). Zeros written by a fill would be a call to memset,
        // whose masked stores (AVX-512 machines) the loads that follow cannot take their value
        // from until it has reached the cache: 4 ns a step, a fifth of the oscillator's.
        let (g, rest) = match self.terms.split_first() {
            Some((ForceTerm::Gravity(g), rest)) => (*g, rest),
            _ => (Vector::zeros(), &self.terms[..]),
        };
        for (f, m) in force.iter_mut().zip(bodies.mass()) {
            *f = g * *m;
        }
        let mut power = 0.0;
        for term in rest {
            match term {
                ForceTerm::Gravity(g) => {
                    for (f, m) in force.iter_mut().zip(bodies.mass()) {
                        *f += g * *m;
                    }
                }
                ForceTerm::Drag(drag) => {
                    for (f, v) in force.iter_mut().zip(velocity) {
                        *f -= v * *drag;
                        if DISSIPATION {
                            power += drag * v.norm_squared();
                        }
                    }
                }
                ForceTerm::Springs(_) | ForceTerm::Chain(_) if !SPRINGS => {}
                ForceTerm::Springs(springs) => {
                    for s in springs {
                        let d = position[s.b] - position[s.a];
                        let dv = velocity[s.b] - velocity[s.a];
                        let (on_a, dissipated) = s.law.force(d, dv);
                        force[s.a] += on_a;
                        force[s.b] -= on_a;
                        if DISSIPATION {
                            power += dissipated;
                        }
                    }
                }
                ForceTerm::Chain(c) => {
                    power += c.accumulate::<D, DISSIPATION>(simd, position, velocity, force);
                }
                ForceTerm::Drives(drives) => {
                    for d in drives {
                        force[d.body] += d.force(t);
                    }
                }
                ForceTerm::Gravitation(g) => g.accumulate(position, force),
            }
        }
        if let Some(tether) = &self.tether {
            force[tether.body] += tether.force(position, velocity);
            if DISSIPATION {
                power += tether.damping * velocity[tether.body].norm_squared();
            }
        }
        if DISSIPATION && !self.shakes.is_empty() {
            // The drag on a shaken anchor is the mover's own affair, not the system's loss.
            let drag = self.drag();
            for s in &self.shakes {
                power -= drag * velocity[s.body].norm_squared();
            }
        }
        power
    }

    /// The power the forces of time put in at time `t`, for the velocities of that instant and
    /// the forces [`Forces::accumulate`] wrote: F(t)·v of every drive, and for every shaken anchor
    /// the work of its mover, −(the pull of its springs)·v. Asked for once a method's velocity at
    /// `t` is final (after Verlet's and Yoshida's closing kick), so that the ledger's quadrature
    /// keeps each method's symmetry, and with it its order.
    #[inline(always)]
    pub fn driven_power(&self, t: f64, velocity: &[Vector<D>], force: &[Vector<D>]) -> f64 {
        let drives: f64 = self
            .terms
            .iter()
            .map(|term| match term {
                ForceTerm::Drives(drives) => drives
                    .iter()
                    .map(|d| d.force(t).dot(&velocity[d.body]))
                    .sum(),
                _ => 0.0,
            })
            .sum();
        let drag = if self.shakes.is_empty() {
            0.0
        } else {
            self.drag()
        };
        let movers: f64 = self
            .shakes
            .iter()
            .map(|s| {
                let v = velocity[s.body];
                // The force on the anchor less the drag on it (its mover's own affair).
                -(force[s.body] + v * drag).dot(&v)
            })
            .sum();
        drives + movers
    }

    /// The potential energy: −Σ m·g·r over movable bodies plus Σ ½k(|d| − L)² over springs,
    /// gravitation's −Σ G·m_a·m_b/|d|, and the tether's spring while the mouse holds a body (a
    /// drive has none: its work is booked as such).
    pub fn potential(&self, bodies: &Bodies<D>, position: &[Vector<D>]) -> f64 {
        let tether = self.tether.as_ref().map_or(0.0, |t| t.potential(position));
        let terms: f64 = self
            .terms
            .iter()
            .map(|term| match term {
                ForceTerm::Gravity(g) => -position
                    .iter()
                    .enumerate()
                    .filter(|&(i, _)| !bodies.is_fixed(i))
                    .map(|(i, r)| bodies.mass()[i] * g.dot(r))
                    .sum::<f64>(),
                ForceTerm::Drag(_) => 0.0,
                ForceTerm::Springs(springs) => springs
                    .iter()
                    .map(|s| s.law.potential(position[s.b] - position[s.a]))
                    .sum::<f64>(),
                ForceTerm::Chain(c) => position[c.first..=c.first + c.links]
                    .windows(2)
                    .map(|pair| c.law.potential(pair[1] - pair[0]))
                    .sum(),
                ForceTerm::Drives(_) => 0.0,
                ForceTerm::Gravitation(g) => g.potential(position, |b| {
                    bodies.is_fixed(b) && !self.shakes.iter().any(|s| s.body == b)
                }),
            })
            .sum();
        terms + tether
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector1, Vector2};

    fn spring(rest_length: f64, damping: f64) -> SpringLaw {
        SpringLaw {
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
        let power = forces.accumulate::<true>(
            Simd::Baseline,
            &bodies,
            &[Vector::zeros()],
            &[Vector1::new(4.0)],
            0.0,
            &mut f,
        );
        assert_eq!((f[0].x, power), (-2.0, 8.0));
    }

    #[test]
    fn fixed_bodies_carry_no_gravitational_energy() {
        let forces = Forces::<1>::new([ForceTerm::Gravity(Vector1::new(-10.0))]);
        let bodies = Bodies::new([None, Some(2.0)]);
        let e = forces.potential(&bodies, &[Vector1::new(5.0), Vector1::new(3.0)]);
        assert_eq!(e, 60.0);
    }

    /// Without gravity the forces start from 0·m, which must be +0 exactly (as a fill with zeros
    /// was), for fixed and movable bodies alike, whatever was in the array before.
    #[test]
    fn without_gravity_the_forces_start_from_positive_zero() {
        let forces = Forces::<2>::new([]);
        let bodies = Bodies::new([None, Some(3.0)]);
        let mut f = [Vector2::new(-1.0, f64::NAN); 2];
        let zero = [Vector::zeros(); 2];
        forces.accumulate::<true>(Simd::Baseline, &bodies, &zero, &zero, 0.0, &mut f);
        assert!(f.iter().flatten().all(|x| x.to_bits() == 0), "{f:?}");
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

    /// A chain pulls exactly as the same springs listed one by one.
    #[test]
    fn a_chain_is_the_sum_of_its_springs() {
        let law = SpringLaw {
            stiffness: 40.0,
            rest_length: 0.5,
            damping: 0.3,
        };
        let springs: Vec<Spring> = (0..5).map(|a| Spring { a, b: a + 1, law }).collect();
        let chained = Forces::<2>::new([ForceTerm::Springs(springs.clone())]);
        assert!(matches!(chained.terms(), [ForceTerm::Chain(_)]));
        let listed = Forces::<2> {
            terms: vec![ForceTerm::Springs(springs)],
            shakes: Vec::new(),
            tether: None,
        };
        let bodies = Bodies::new([None, Some(1.0), Some(2.0), Some(1.0), Some(3.0), None]);
        let r: Vec<Vector<2>> = (0..6)
            .map(|i| Vector::<2>::new(i as f64 * 1.3, (i * i) as f64 * 0.1))
            .collect();
        let v: Vec<Vector<2>> = (0..6)
            .map(|i| Vector::<2>::new(0.2 * i as f64, -0.1))
            .collect();
        let (mut f1, mut f2) = (vec![Vector::zeros(); 6], vec![Vector::zeros(); 6]);
        let p1 = chained.accumulate::<true>(Simd::Baseline, &bodies, &r, &v, 0.0, &mut f1);
        let p2 = listed.accumulate::<true>(Simd::Baseline, &bodies, &r, &v, 0.0, &mut f2);
        assert_eq!((f1, p1), (f2, p2));
        assert_eq!(
            chained.potential(&bodies, &r),
            listed.potential(&bodies, &r)
        );
        assert_eq!(chained.springs(), listed.springs());
    }
}

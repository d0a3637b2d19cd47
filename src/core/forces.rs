//! The force terms a scene may declare. A scene holds only the terms it needs, so free fall runs
//! no spring loop and a chain runs no pair search.

#[cfg(target_arch = "x86_64")]
mod avx2;

use super::{Bodies, Simd, Vector};

/// How a spring pulls: stiffness k, rest length L, damping c.
///
/// With d = r_b − r_a and u = d/|d|: for L > 0 the force on `a` is
/// F_a = [k(|d| − L) + c·(v_b − v_a)·u]·u (the damper acts along the spring only); for L = 0 (the
/// linear, harmonic spring) F_a = k·d + c·(v_b − v_a). Always F_b = −F_a, so springs conserve
/// momentum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringLaw {
    pub stiffness: f64,
    pub rest_length: f64,
    pub damping: f64,
}

impl SpringLaw {
    /// The force on `a` and the power the damper dissipates, for d = r_b − r_a and dv = v_b − v_a.
    #[inline]
    fn force<const D: usize>(&self, d: Vector<D>, dv: Vector<D>) -> (Vector<D>, f64) {
        if self.rest_length == 0.0 {
            self.linear_force(d, dv)
        } else {
            self.elastic_force(d, dv)
        }
    }

    /// L = 0: F_a = k·d + c·(v_b − v_a).
    #[inline]
    fn linear_force<const D: usize>(&self, d: Vector<D>, dv: Vector<D>) -> (Vector<D>, f64) {
        (
            d * self.stiffness + dv * self.damping,
            self.damping * dv.norm_squared(),
        )
    }

    /// L > 0: F_a = [k(|d| − L) + c·(v_b − v_a)·u]·u.
    #[inline]
    fn elastic_force<const D: usize>(&self, d: Vector<D>, dv: Vector<D>) -> (Vector<D>, f64) {
        let length = d.norm();
        // Coincident ends leave the direction undefined: u = 0, so the spring pushes nowhere.
        let u = d / length.max(f64::MIN_POSITIVE);
        let closing = dv.dot(&u);
        let damper = self.damping * closing;
        (
            u * (self.stiffness * (length - self.rest_length) + damper),
            damper * closing,
        )
    }

    /// ½k(|d| − L)², the energy stored at stretch d = r_b − r_a.
    pub fn potential<const D: usize>(&self, d: Vector<D>) -> f64 {
        let stretch = d.norm() - self.rest_length;
        0.5 * self.stiffness * stretch * stretch
    }
}

/// A spring between bodies `a` and `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    pub a: usize,
    pub b: usize,
    pub law: SpringLaw,
}

/// `links` springs of one law joining bodies `first`, `first + 1`, …, `first + links` in a line:
/// a rope stored without indices and looped over without bounds checks. [`Forces::new`] finds
/// such runs among the springs by itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chain {
    pub first: usize,
    pub links: usize,
    pub law: SpringLaw,
}

impl Chain {
    pub fn springs(&self) -> impl Iterator<Item = Spring> + '_ {
        (self.first..self.first + self.links).map(|a| Spring {
            a,
            b: a + 1,
            law: self.law,
        })
    }
}

/// Links computed together as one block. Each link's force is the scalar formula, applied to
/// several links per vector instruction (see [`lane_by_lane`] and, for plane chains on AVX2,
/// [`avx2`]); the operations and their order per link are the scalar ones, so every force has
/// the same bits on every path.
const LANES: usize = 8;

/// One block's links: the force of each on its body `a`, and the power each one's damper dissipates.
type Block<const D: usize> = ([Vector<D>; LANES], [f64; LANES]);

/// Adds the forces of the links of a chain (bodies `r[i]` and `r[i + 1]`) into `f`; returns the
/// power their dampers dissipate.
///
/// Body i feels link i minus link i − 1, so each force is read and written once. A block of
/// [`LANES`] links is computed first by `block`, then added into its bodies; the links after the
/// last whole block one by one by `force`. The power is summed in one running sum per lane, added
/// up at the end: a single sum would chain every link's addition to the one before and stall the
/// loop. Its rounding differs from the link-by-link sum, in the last bits only.
#[inline(always)]
fn links<const D: usize, const DISSIPATION: bool>(
    r: &[Vector<D>],
    v: &[Vector<D>],
    f: &mut [Vector<D>],
    force: impl Fn(Vector<D>, Vector<D>) -> (Vector<D>, f64),
    block: impl Fn(&[Vector<D>; LANES + 1], &[Vector<D>; LANES + 1]) -> Block<D>,
) -> f64 {
    let (mut lane_power, mut previous) = ([0.0; LANES], Vector::zeros());
    let mut start = 0;
    while let (Some(r), Some(v), Some(f)) = (
        r[start..].first_chunk::<{ LANES + 1 }>(),
        v[start..].first_chunk::<{ LANES + 1 }>(),
        f[start..].first_chunk_mut::<LANES>(),
    ) {
        let (on_a, dissipated) = block(r, v);
        for (f, link) in f.iter_mut().zip(on_a) {
            *f += link - previous;
            previous = link;
        }
        if DISSIPATION {
            for (sum, p) in lane_power.iter_mut().zip(dissipated) {
                *sum += p;
            }
        }
        start += LANES;
    }
    let mut power = 0.0;
    let pairs = r[start..].iter().zip(&r[start + 1..]);
    let pairs = pairs.zip(v[start..].iter().zip(&v[start + 1..]));
    for (f, ((ra, rb), (va, vb))) in f[start..].iter_mut().zip(pairs) {
        let (link, dissipated) = force(rb - ra, vb - va);
        *f += link - previous;
        previous = link;
        if DISSIPATION {
            power += dissipated;
        }
    }
    if let Some(last) = f.last_mut() {
        *last -= previous;
    }
    lane_power.iter().sum::<f64>() + power
}

/// A block of links by the scalar law `force`, applied lane by lane to arrays of the block's
/// components (stretches transposed to one array per component, on the stack), which the
/// compiler turns into vector instructions.
#[inline(always)]
fn lane_by_lane<const D: usize>(
    r: &[Vector<D>; LANES + 1],
    v: &[Vector<D>; LANES + 1],
    force: impl Fn(Vector<D>, Vector<D>) -> (Vector<D>, f64),
) -> Block<D> {
    let mut d = [[0.0; LANES]; D];
    let mut dv = [[0.0; LANES]; D];
    for j in 0..LANES {
        for k in 0..D {
            d[k][j] = r[j + 1][k] - r[j][k];
            dv[k][j] = v[j + 1][k] - v[j][k];
        }
    }
    let mut block: Block<D> = ([Vector::zeros(); LANES], [0.0; LANES]);
    for j in 0..LANES {
        (block.0[j], block.1[j]) = force(
            Vector::from_fn(|k, _| d[k][j]),
            Vector::from_fn(|k, _| dv[k][j]),
        );
    }
    block
}

/// Splits springs into chains (runs of at least two consecutive links of one law) and the rest.
fn find_chains(springs: Vec<Spring>) -> (Vec<Chain>, Vec<Spring>) {
    let flush = |run: Chain, chains: &mut Vec<Chain>, rest: &mut Vec<Spring>| {
        if run.links >= 2 {
            chains.push(run)
        } else {
            rest.extend(run.springs())
        }
    };
    let (mut chains, mut rest) = (Vec::new(), Vec::new());
    let mut run: Option<Chain> = None;
    for s in springs {
        match &mut run {
            Some(c) if s.law == c.law && s.a == c.first + c.links && s.b == s.a + 1 => c.links += 1,
            _ => {
                if let Some(done) = run.take() {
                    flush(done, &mut chains, &mut rest);
                }
                if s.b == s.a + 1 {
                    run = Some(Chain {
                        first: s.a,
                        links: 1,
                        law: s.law,
                    });
                } else {
                    rest.push(s);
                }
            }
        }
    }
    if let Some(done) = run {
        flush(done, &mut chains, &mut rest);
    }
    (chains, rest)
}

/// A stiff damped spring from one body to a point that is not a body (the mouse cursor). Its spring
/// energy counts as potential energy and its damper as dissipation, so that the integrators are
/// judged on the scene with the tether as on any other; the mouse's work is the energy the tether
/// gains or loses when it is tied, moved or let go (see `Run::set_tether`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tether<const D: usize> {
    pub body: usize,
    pub target: Vector<D>,
    pub stiffness: f64,
    pub damping: f64,
}

impl<const D: usize> Tether<D> {
    /// A tether that holds `body` (of mass `mass`) firmly without destabilising any method at
    /// `dt`: ω·dt = 0.2 and damping ratio 0.7 for the held body alone, well inside every
    /// integrator's stability limit.
    pub fn holding(body: usize, target: Vector<D>, mass: f64, dt: f64) -> Self {
        let omega = 0.2 / dt;
        Self {
            body,
            target,
            stiffness: mass * omega * omega,
            damping: 2.0 * 0.7 * mass * omega,
        }
    }

    /// The pull on the held body: k·(target − r) − c·v.
    fn force(&self, position: &[Vector<D>], velocity: &[Vector<D>]) -> Vector<D> {
        (self.target - position[self.body]) * self.stiffness - velocity[self.body] * self.damping
    }

    /// ½k·|target − r|²: the energy in the tether's spring.
    pub fn potential(&self, position: &[Vector<D>]) -> f64 {
        0.5 * self.stiffness * (self.target - position[self.body]).norm_squared()
    }
}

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
}

/// The force terms of a scene, and an optional tether.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Forces<const D: usize> {
    terms: Vec<ForceTerm<D>>,
    pub tether: Option<Tether<D>>,
}

impl<const D: usize> Forces<D> {
    /// Keeps only the terms that do something (zero gravity, zero drag and no springs are
    /// dropped), turns runs of consecutive springs into [`Chain`]s, and puts gravity first: it
    /// initialises the forces, saving a pass that zeroes them.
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
            })
            .collect();
        terms.sort_by_key(|term| !matches!(term, ForceTerm::Gravity(_)));
        Self {
            terms,
            tether: None,
        }
    }

    pub fn terms(&self) -> &[ForceTerm<D>] {
        &self.terms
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

    /// Writes F(r, v) into `force` and returns the power the dissipative terms take out.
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
                    let bodies = c.first..=c.first + c.links;
                    let (r, v) = (&position[bodies.clone()], &velocity[bodies.clone()]);
                    let f = &mut force[bodies];
                    let law = c.law; // a local, so the loop keeps k, L and c in registers
                    let linear = |d, dv| law.linear_force(d, dv);
                    let elastic = |d, dv| law.elastic_force(d, dv);
                    // The kind of spring is decided once per chain, not once per link.
                    power += match simd {
                        _ if law.rest_length == 0.0 => {
                            links::<D, DISSIPATION>(r, v, f, linear, |r, v| {
                                lane_by_lane(r, v, linear)
                            })
                        }
                        #[cfg(target_arch = "x86_64")]
                        Simd::Avx2(proof) if D == 2 => {
                            links::<D, DISSIPATION>(r, v, f, elastic, |r, v| {
                                avx2::elastic_block(proof, &law, r, v)
                            })
                        }
                        _ => links::<D, DISSIPATION>(r, v, f, elastic, |r, v| {
                            lane_by_lane(r, v, elastic)
                        }),
                    };
                }
            }
        }
        if let Some(t) = &self.tether {
            force[t.body] += t.force(position, velocity);
            if DISSIPATION {
                power += t.damping * velocity[t.body].norm_squared();
            }
        }
        power
    }

    /// The potential energy: −Σ m·g·r over movable bodies plus Σ ½k(|d| − L)² over springs,
    /// and the tether's spring while the mouse holds a body.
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
        forces.accumulate::<true>(Simd::Baseline, &bodies, &zero, &zero, &mut f);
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
}

#[cfg(test)]
mod chain_tests {
    use super::*;
    use nalgebra::Vector2;

    /// The AVX2 block gives the lane-by-lane block's bits, also where the law has to be careful:
    /// coincident bodies (no direction), a NaN and an infinity.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_block_gives_the_bits_of_the_scalar_law() {
        let Some(Simd::Avx2(proof)) = Simd::avx2() else {
            eprintln!("this CPU has no AVX2: only the baseline path runs here");
            return;
        };
        let law = LAW;
        let mut r: [Vector<2>; LANES + 1] = std::array::from_fn(|i| match i {
            6 => Vector2::new(f64::NAN, 1.0),
            8 => Vector2::new(f64::INFINITY, 0.0),
            _ => Vector2::new(0.7 * i as f64, 0.3 * (i * i) as f64 - 1.0),
        });
        r[3] = r[2]; // link 2 has no direction
        let v: [Vector<2>; LANES + 1] =
            std::array::from_fn(|i| Vector2::new(0.1 * i as f64 - 0.3, 0.05 * (i % 3) as f64));
        // Bits, but any NaN as any other: which of two NaN operands an instruction passes on is
        // not the law's business.
        let bits = |x: f64| (!x.is_nan()).then_some(x.to_bits());
        let bits = |(forces, power): Block<2>| {
            let forces: Vec<[Option<u64>; 2]> =
                forces.iter().map(|f| [bits(f.x), bits(f.y)]).collect();
            (forces, power.map(bits))
        };
        assert_eq!(
            bits(avx2::elastic_block(proof, &law, &r, &v)),
            bits(lane_by_lane(&r, &v, |d, dv| law.elastic_force(d, dv)))
        );
    }

    const LAW: SpringLaw = SpringLaw {
        stiffness: 2.0,
        rest_length: 1.0,
        damping: 0.5,
    };

    fn link(a: usize, b: usize) -> Spring {
        Spring { a, b, law: LAW }
    }

    #[test]
    fn consecutive_links_become_one_chain() {
        let other = Spring {
            law: SpringLaw {
                stiffness: 9.0,
                ..LAW
            },
            ..link(5, 6)
        };
        let (chains, rest) = find_chains(vec![
            link(7, 2),
            link(2, 3),
            link(3, 4),
            link(4, 5),
            other,
            link(0, 1),
        ]);
        assert_eq!(
            chains,
            [Chain {
                first: 2,
                links: 3,
                law: LAW
            }]
        );
        assert_eq!(rest, [link(7, 2), other, link(0, 1)]);
    }

    /// A chain pulls exactly as the same springs listed one by one.
    #[test]
    fn a_chain_is_the_sum_of_its_springs() {
        let springs: Vec<Spring> = (0..5).map(|i| link(i, i + 1)).collect();
        let chained = Forces::<2>::new([ForceTerm::Springs(springs.clone())]);
        assert!(matches!(chained.terms(), [ForceTerm::Chain(_)]));
        let listed = Forces::<2> {
            terms: vec![ForceTerm::Springs(springs)],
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
        let p1 = chained.accumulate::<true>(Simd::Baseline, &bodies, &r, &v, &mut f1);
        let p2 = listed.accumulate::<true>(Simd::Baseline, &bodies, &r, &v, &mut f2);
        assert_eq!((f1, p1), (f2, p2));
        assert_eq!(
            chained.potential(&bodies, &r),
            listed.potential(&bodies, &r)
        );
        assert_eq!(chained.springs(), listed.springs());
    }
}

//! Chains: runs of consecutive springs of one law, stored without indices and computed a block
//! of links at a time, with the scalar law's bits on every instruction set.

#[cfg(target_arch = "x86_64")]
mod avx2;

use super::{Spring, SpringLaw};
use crate::core::{Simd, Vector};

/// `links` springs of one law joining bodies `first`, `first + 1`, …, `first + links` in a line:
/// a rope stored without indices and looped over without bounds checks. [`Forces::new`](super::Forces::new) finds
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

    /// Adds the chain's forces on its bodies into `force`; returns the power its dampers
    /// dissipate (0 without `DISSIPATION`). Always inlined, as
    /// [`Forces::accumulate`](super::Forces::accumulate) is.
    #[inline(always)]
    pub(super) fn accumulate<const D: usize, const DISSIPATION: bool>(
        &self,
        simd: Simd,
        position: &[Vector<D>],
        velocity: &[Vector<D>],
        force: &mut [Vector<D>],
    ) -> f64 {
        let bodies = self.first..=self.first + self.links;
        let (r, v) = (&position[bodies.clone()], &velocity[bodies.clone()]);
        let f = &mut force[bodies];
        let law = self.law; // a local, so the loop keeps k, L and c in registers
        let linear = |d, dv| law.linear_force(d, dv);
        let elastic = |d, dv| law.elastic_force(d, dv);
        // The kind of spring is decided once per chain, not once per link.
        match simd {
            _ if law.rest_length == 0.0 => {
                links::<D, DISSIPATION>(r, v, f, linear, |r, v| lane_by_lane(r, v, linear))
            }
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2(proof) if D == 2 => links::<D, DISSIPATION>(r, v, f, elastic, |r, v| {
                avx2::elastic_block(proof, &law, r, v)
            }),
            _ => links::<D, DISSIPATION>(r, v, f, elastic, |r, v| lane_by_lane(r, v, elastic)),
        }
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
pub(super) fn find_chains(springs: Vec<Spring>) -> (Vec<Chain>, Vec<Spring>) {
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

#[cfg(test)]
mod tests {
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
}

//! The elastic law on a block of links of a plane chain, written for AVX2.
//!
//! The state keeps each body's (x, y) together, so a 4-wide register holds two bodies, and a
//! load one body on gives their stretches, two links to a register, with no transposition. The
//! per-link scalars (length, closing speed, magnitude) of four links come together in one
//! register by a horizontal add, and go back to two links a register by unpacking. Every
//! operation is the scalar law's, in its order (x² + y² as the scalar norm adds them), so the
//! bits are those of [`SpringLaw::elastic_force`](super::SpringLaw).

use std::arch::x86_64::*;

use super::{Block, LANES, SpringLaw, Vector};
use crate::core::simd::Avx2;

/// [`SpringLaw::elastic_force`] on the links of a block: `r` and `v` are the block's bodies, of
/// the plane (`D` = 2).
#[inline(always)]
pub(super) fn elastic_block<const D: usize>(
    _: Avx2,
    law: &SpringLaw,
    r: &[Vector<D>; LANES + 1],
    v: &[Vector<D>; LANES + 1],
) -> Block<D> {
    assert!(D == 2, "the block is written for the plane");
    let mut block: Block<D> = ([Vector::zeros(); LANES], [0.0; LANES]);
    // SAFETY: an `Avx2` exists only where the CPU has AVX2. With D = 2 each array is
    // 2·(LANES + 1) contiguous f64 (a `Vector<2>` is two f64), as many as are read, and the
    // forces 2·LANES, as many as are written.
    unsafe {
        elastic_links(
            law,
            r.as_ptr().cast(),
            v.as_ptr().cast(),
            block.0.as_mut_ptr().cast::<f64>(),
            block.1.as_mut_ptr(),
        )
    };
    block
}

/// Writes the forces of links 0..LANES on their bodies `a` to `force` (x, y per link) and their
/// dampers' power to `power`, from `LANES + 1` bodies' (x, y) at `r` and `v`.
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn elastic_links(
    law: &SpringLaw,
    r: *const f64,
    v: *const f64,
    force: *mut f64,
    power: *mut f64,
) {
    let stiffness = _mm256_set1_pd(law.stiffness);
    let rest_length = _mm256_set1_pd(law.rest_length);
    let damping = _mm256_set1_pd(law.damping);
    let tiny = _mm256_set1_pd(f64::MIN_POSITIVE);
    for quad in 0..LANES / 4 {
        // Links 4q..4q + 4 join bodies 4q..4q + 5: [r_i, r_{i+1}] at f64 offset 2i.
        let at = 8 * quad;
        // SAFETY (all loads and stores): at + 10 ≤ 2·(LANES + 1) and at + 8 ≤ 2·LANES.
        let pair = |p: *const f64, i: usize| unsafe { _mm256_loadu_pd(p.add(at + i)) };
        // Two links a register: [d_4q, d_4q+1] and [d_4q+2, d_4q+3], each an (x, y).
        let d01 = _mm256_sub_pd(pair(r, 2), pair(r, 0));
        let d23 = _mm256_sub_pd(pair(r, 6), pair(r, 4));
        let dv01 = _mm256_sub_pd(pair(v, 2), pair(v, 0));
        let dv23 = _mm256_sub_pd(pair(v, 6), pair(v, 4));
        // Four links a register, in the order (0, 2, 1, 3) that the horizontal add leaves.
        let length = _mm256_sqrt_pd(_mm256_hadd_pd(
            _mm256_mul_pd(d01, d01),
            _mm256_mul_pd(d23, d23),
        ));
        // max(length, tiny) returns tiny for a NaN length, as f64::max does.
        let safe = _mm256_max_pd(length, tiny);
        let u01 = _mm256_div_pd(d01, _mm256_unpacklo_pd(safe, safe));
        let u23 = _mm256_div_pd(d23, _mm256_unpackhi_pd(safe, safe));
        let closing = _mm256_hadd_pd(_mm256_mul_pd(dv01, u01), _mm256_mul_pd(dv23, u23));
        let damper = _mm256_mul_pd(damping, closing);
        let magnitude = _mm256_add_pd(
            _mm256_mul_pd(stiffness, _mm256_sub_pd(length, rest_length)),
            damper,
        );
        let f01 = _mm256_mul_pd(u01, _mm256_unpacklo_pd(magnitude, magnitude));
        let f23 = _mm256_mul_pd(u23, _mm256_unpackhi_pd(magnitude, magnitude));
        // Back to the links' order 0, 1, 2, 3.
        let dissipated = _mm256_permute4x64_pd::<0b11_01_10_00>(_mm256_mul_pd(damper, closing));
        unsafe {
            _mm256_storeu_pd(force.add(at), f01);
            _mm256_storeu_pd(force.add(at + 4), f23);
            _mm256_storeu_pd(power.add(4 * quad), dissipated);
        }
    }
}

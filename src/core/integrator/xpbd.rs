//! XPBD with small steps (Macklin et al., "Small Steps in Physics Simulation", 2019): each spring
//! a compliant constraint, the step cut into n substeps of h = dt/n with one Gauss-Seidel pass
//! over the constraints each.
//!
//! A substep kicks with every force but the springs, v += h·a(r, v, t); drifts, r += h·v (p the
//! positions before); then projects each spring in turn with compliance α = 1/k and damping c
//! (the extended position-based update, λ starting at 0 as one iteration has it):
//! Δλ = −(C + γ·∇C·(r − p)) / ((1 + γ)·(w_a + w_b) + α̃), α̃ = α/h², γ = α̃·c·h, multiplied
//! through by k·h² so that a spring of no stiffness is a pure damper; and takes v = (r − p)/h.
//! C = |d| − L along u = d/|d| for a spring of rest length L > 0; C = d, one constraint per axis,
//! for a spring of rest length 0. As n grows, a substep tends to a semi-implicit Euler step of
//! the same springs: the method is first order in h.

use super::coordinates;
use crate::core::{Bodies, ForceTerm, Forces, Simd, SpringLaw, State, Vector};

/// The substeps a step of XPBD is cut into unless a lesson or the command line says otherwise
/// (the number Macklin et al. ran their cloth with).
pub const DEFAULT_SUBSTEPS: u32 = 20;

/// Advances `state` from t_n = `t` by one step of `substeps` substeps; the forces at t_{n+1} are
/// the caller's to evaluate. Returns whether the new state is tame.
pub(super) fn step<const D: usize>(
    simd: Simd,
    bodies: &Bodies<D>,
    forces: &Forces<D>,
    state: &mut State<D>,
    (t, dt): (f64, f64),
    substeps: u32,
) -> bool {
    let State {
        position: r,
        velocity: v,
        force: f,
        previous_position: p,
        work,
        ..
    } = state;
    let h = dt / f64::from(substeps);
    let mut tame = true;
    for k in 0..substeps {
        let start = t + f64::from(k) * h;
        forces.place(start, r, v, &mut []);
        forces.accumulate_besides_springs::<false>(simd, bodies, r, v, start, f);
        p.copy_from_slice(r);
        for (r, v, f, w) in coordinates(r, v, f, &bodies.inverse_mass_per_axis) {
            *v += f * (w * h);
            *r += *v * h;
        }
        forces.place(t + f64::from(k + 1) * h, r, v, &mut []);
        project(forces, bodies.inverse_mass(), r, p, h);
        for (i, ((v, r), p)) in v.iter_mut().zip(r.iter()).zip(p.iter()).enumerate() {
            if !bodies.is_fixed(i) {
                *v = (r - p) / h;
                tame &= r.iter().chain(v.iter()).all(|x| super::is_tame(*x));
            }
        }
    }
    work.force_evaluations += u64::from(substeps) + 1; // and the step's end, by the caller
    work.sweeps += u64::from(substeps);
    tame
}

/// One Gauss-Seidel pass over the springs, in the order the scene holds them.
fn project<const D: usize>(
    forces: &Forces<D>,
    w: &[f64],
    r: &mut [Vector<D>],
    p: &[Vector<D>],
    h: f64,
) {
    for term in forces.terms() {
        match term {
            ForceTerm::Springs(springs) => {
                for s in springs {
                    constrain(&s.law, s.a, s.b, w, r, p, h);
                }
            }
            ForceTerm::Chain(c) => {
                for a in c.first..c.first + c.links {
                    constrain(&c.law, a, a + 1, w, r, p, h);
                }
            }
            _ => {}
        }
    }
}

/// Projects one spring between `a` and `b`.
#[inline]
fn constrain<const D: usize>(
    law: &SpringLaw,
    a: usize,
    b: usize,
    w: &[f64],
    r: &mut [Vector<D>],
    p: &[Vector<D>],
    h: f64,
) {
    let weight = w[a] + w[b];
    if weight == 0.0 {
        return;
    }
    let (stiff, damp) = (law.stiffness * h * h, law.damping * h);
    let d = r[b] - r[a];
    let moved = (r[b] - p[b]) - (r[a] - p[a]);
    let scale = 1.0 / ((stiff + damp) * weight + 1.0);
    // −Δλ·∇C_b: the correction a moves by, times w_a (b by its opposite, times w_b).
    let correction = if law.rest_length == 0.0 {
        (d * stiff + moved * damp) * scale
    } else {
        let length = d.norm();
        if length == 0.0 {
            return; // coincident ends: no direction to pull along
        }
        let u = d / length;
        u * (((length - law.rest_length) * stiff + u.dot(&moved) * damp) * scale)
    };
    r[a] += correction * w[a];
    r[b] -= correction * w[b];
}

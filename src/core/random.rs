//! A small deterministic pseudo-random sequence, for start vectors and perturbations that must be
//! irregular (so no mode is missed by symmetry) yet the same on every run and machine.

/// Knuth's 64-bit linear congruential generator (MMIX constants).
#[derive(Clone, Debug)]
pub struct Lcg(u64);

impl Lcg {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next number, uniform in [−0.5, 0.5).
    pub fn centred(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

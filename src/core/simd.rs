//! Which vector instructions the step loop is compiled for, chosen at run time, so that one
//! portable binary runs the widest this CPU has.

/// An instruction set the step loop can run on. The loops are the same source compiled for each
/// (and a plane chain's links have an AVX2 block of their own, with the scalar law's operations in
/// its order); no fused multiply-add is ever formed (Rust does not contract `a * b + c`), so every
/// path gives the same bits; only the width of the vector instructions differs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Simd {
    /// What the target guarantees (SSE2 on x86-64): two f64 per instruction.
    Baseline,
    /// AVX2: four f64 per instruction. Only [`Simd::avx2`] makes one, on a CPU that has it.
    Avx2(Avx2),
}

/// Proof that this CPU has AVX2; its field is private, so only [`Simd::avx2`] constructs it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Avx2(());

impl Simd {
    /// The widest instruction set this CPU runs.
    pub fn best() -> Self {
        Self::avx2().unwrap_or(Self::Baseline)
    }

    /// AVX2, if this CPU has it.
    pub fn avx2() -> Option<Self> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            return Some(Self::Avx2(Avx2(())));
        }
        None
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Baseline => "baseline",
            Self::Avx2(_) => "avx2",
        }
    }

    /// Runs `work` compiled for this instruction set. The code `work` inlines (the step loop is
    /// `#[inline(always)]` down to the force laws) is compiled once per instruction set.
    #[inline(always)]
    pub fn run<R>(self, work: impl FnOnce() -> R) -> R {
        match self {
            Self::Baseline => work(),
            #[cfg(target_arch = "x86_64")]
            // SAFETY: an `Avx2` exists only where the CPU was found to have AVX2.
            Self::Avx2(_) => unsafe { on_avx2(work) },
            #[cfg(not(target_arch = "x86_64"))]
            Self::Avx2(_) => work(),
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn on_avx2<R>(work: impl FnOnce() -> R) -> R {
    work()
}

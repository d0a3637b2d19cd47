//! The integrator core: bodies, force terms, the eight methods and the energy bookkeeping.
//!
//! No I/O and no UI live here, and nothing in the step loop allocates. Everything is generic over
//! the dimension `D` (1, 2 or 3), fixed once where a lesson becomes a [`Scene`](crate::scene::Scene).

pub mod contact;
pub mod energy;
pub mod exact;
pub mod forces;
pub mod integrator;
pub mod linear_system;
pub mod modes;
pub mod motion;
pub mod random;
pub mod simd;
pub mod state;

pub use contact::{ContactModel, Contacts, Pair, Wall};
pub use energy::{EnergySample, EnergyTrace};
pub use exact::{Exact, Forcing, Oscillator, steady_gain};
pub use forces::{
    Chain, Drive, ForceTerm, Forces, Gravitation, Power, Shake, Spring, SpringLaw, Tether,
};
pub use integrator::{
    Carried, DIVERGED_BEYOND, Integrator, VelocityPrediction, Verlet, VerletStart,
};
pub use simd::Simd;
pub use state::{Bodies, State, Work, largest_distance};

/// A position, velocity or force in `D` dimensions.
pub type Vector<const D: usize> = nalgebra::SVector<f64, D>;

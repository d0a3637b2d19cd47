//! ruch: Newton's equation of motion integrated by explicit Euler, Euler-Cromer and Störmer-Verlet
//! side by side.
//!
//! Data flows one way: a [`lesson`] file becomes a [`scene`] (the problem), each
//! [`core::Integrator`] (the algorithm) advances its own state of it in a [`run`] (the solve), and
//! the samples go to [`export`], the [`report`] or, through [`simulation`], to the screen.

pub mod bench;
pub mod cli;
pub mod core;
pub mod expect;
pub mod export;
pub mod extent;
pub mod lesson;
pub mod palette;
pub mod report;
pub mod resonance;
pub mod run;
pub mod scene;
pub mod simulation;
pub mod stability;
pub mod tui;
pub mod units;
pub mod watch;

//! The integration tests, one module per subject, in one test binary: one link instead of a
//! dozen, and the harness spreads every test over the cores at once.
//!
//! `alloc` installs a counting global allocator for the whole binary; it counts per thread, and
//! each test runs on its own thread, so the other tests' allocations never reach its count.

mod common;

mod alloc;
mod architecture;
mod claims;
mod cli;
mod contact;
mod digits;
mod docs;
mod fuzz;
mod hard_cases;
mod hostile;
mod lessons;
mod limits;
mod numerics;
mod record;
mod reload;

mod report;
mod resonance;
mod shown;
mod simd;
mod stiff;
mod terminal;
mod time;
mod ui;
mod work;

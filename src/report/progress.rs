//! Where a sweep is and whether it was asked to stop, shared by the runs on every core; why a
//! sweep ended without a report.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, PoisonError};

use crate::scene::TooManySteps;

/// Why a sweep produced no report.
#[derive(Clone, Debug, PartialEq)]
pub enum SweepError {
    /// The progress callback asked it to stop.
    Cancelled,
    /// The lesson is too big for a report (see [`super::small_enough`]).
    TooBig(String),
    /// The rows themselves would take too many steps.
    TooManySteps(TooManySteps),
    /// The reference run, 2^(rows − 1) · [`REFERENCE_REFINEMENT`] times finer than the coarsest
    /// row, would.
    ReferenceTooLong {
        lesson: String,
        duration: f64,
        finest_dt: f64,
    },
}

impl std::fmt::Display for SweepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Cancelled => f.write_str("cancelled"),
            Self::TooBig(why) => f.write_str(why),
            Self::TooManySteps(e) => e.fmt(f),
            Self::ReferenceTooLong {
                lesson,
                duration,
                finest_dt,
            } => write!(
                f,
                "{lesson}: {duration} s is too long for a sweep down to dt = {finest_dt} s"
            ),
        }
    }
}

impl std::error::Error for SweepError {}

impl From<TooManySteps> for SweepError {
    fn from(e: TooManySteps) -> Self {
        Self::TooManySteps(e)
    }
}

/// Where a sweep is: runs done out of all known so far (per row a checked and a timed run, per
/// lesson a reference; the verdicts' further halvings add to the total as they are decided on).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    pub done: usize,
    pub total: usize,
}

/// How often a long run looks for a request to stop: every 2¹⁶ steps.
pub(super) const POLL_EVERY: u64 = 1 << 16;

/// The caller's progress callback, shared by the runs on every core, and whether it asked to stop.
pub(super) struct Tracker<'a> {
    progress: Mutex<(Progress, &'a mut (dyn FnMut(Progress) -> bool + Send))>,
    cancelled: AtomicBool,
}

impl<'a> Tracker<'a> {
    pub(super) fn new(
        total: usize,
        progress: &'a mut (dyn FnMut(Progress) -> bool + Send),
    ) -> Result<Self, SweepError> {
        let tracker = Self {
            progress: Mutex::new((Progress { done: 0, total }, progress)),
            cancelled: AtomicBool::new(false),
        };
        tracker.advance(0)?;
        Ok(tracker)
    }

    /// `runs` more runs are done (0: only asks whether to go on); `Cancelled` once the callback
    /// has said stop.
    pub(super) fn advance(&self, runs: usize) -> Result<(), SweepError> {
        self.update(|p| p.done += runs)
    }

    /// `runs` more runs to do than planned.
    pub(super) fn plan(&self, runs: usize) -> Result<(), SweepError> {
        self.update(|p| p.total += runs)
    }

    fn update(&self, change: impl FnOnce(&mut Progress)) -> Result<(), SweepError> {
        let mut guard = self.progress.lock().unwrap_or_else(PoisonError::into_inner);
        let (where_, progress) = &mut *guard;
        change(where_);
        if !progress(*where_) {
            self.cancelled.store(true, Ordering::Relaxed);
        }
        drop(guard);
        self.check()
    }

    /// Whether the callback has said stop, without asking it again.
    pub(super) fn check(&self) -> Result<(), SweepError> {
        if self.cancelled.load(Ordering::Relaxed) {
            Err(SweepError::Cancelled)
        } else {
            Ok(())
        }
    }
}

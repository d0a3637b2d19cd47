//! SIGINT, SIGTERM, SIGHUP (the terminal closed) and SIGQUIT during a long headless run: the
//! first asks the run to stop at a row boundary and close its document; a second one, if that
//! takes too long, ends the process.

use std::io;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use signal_hook::consts::{SIGHUP, SIGINT, SIGQUIT, SIGTERM};

/// Whether, and by which signal, the run was asked to stop.
pub(super) struct Interrupt {
    asked: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

impl Interrupt {
    /// Listens to SIGINT, SIGTERM, SIGHUP and SIGQUIT from now on.
    pub(super) fn listen() -> io::Result<Self> {
        let asked = Arc::new(AtomicBool::new(false));
        let signal = Arc::new(AtomicUsize::new(0));
        for s in [SIGINT, SIGTERM, SIGHUP, SIGQUIT] {
            // Registered first, so it sees the flag as the previous signal left it.
            signal_hook::flag::register_conditional_shutdown(s, 128 + s, Arc::clone(&asked))?;
            signal_hook::flag::register_usize(s, Arc::clone(&signal), s as usize)?;
            signal_hook::flag::register(s, Arc::clone(&asked))?;
        }
        Ok(Self { asked, signal })
    }

    /// The signal received, if any: one relaxed load, cheap enough for every step.
    pub(super) fn received(&self) -> Option<i32> {
        if self.asked.load(Ordering::Relaxed) {
            Some(self.signal.load(Ordering::Relaxed) as i32)
        } else {
            None
        }
    }
}

/// "SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT".
pub(super) fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        SIGHUP => "SIGHUP",
        SIGQUIT => "SIGQUIT",
        _ => "a signal",
    }
}

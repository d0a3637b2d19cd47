//! Why a command failed, said once for people and once as an exit code.

use std::fmt;
use std::io;

use super::interrupt;
use crate::core::Integrator;

/// Why a command failed; each kind has its exit code.
#[derive(Debug)]
pub enum Error {
    /// Bad input: a lesson file or a value (exit 1).
    Invalid(String),
    /// Some integrators diverged (exit 3); the run itself completed.
    Diverged(Vec<String>),
    /// Writing the output failed.
    Io(io::Error),
    /// SIGINT, SIGTERM, SIGHUP or SIGQUIT stopped a run after `step` (exit 128 + the signal);
    /// its output was closed on a whole row.
    Interrupted { signal: i32, step: u64 },
}

impl Error {
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Invalid(_) | Self::Io(_) => 1,
            Self::Diverged(_) => 3,
            Self::Interrupted { signal, .. } => (128 + signal).clamp(0, 255) as u8,
        }
    }
}

/// "euler overflowed at t = 52.26 (step 1045)": t to 10 digits for people, exact in the output;
/// a line of [`Error::Diverged`].
pub(super) fn divergence(integrator: Integrator, step: u64, t: f64) -> String {
    format!(
        "{} overflowed at t = {} (step {step})",
        integrator.name(),
        crate::units::precise(t)
    )
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Invalid(message) => f.write_str(message),
            Self::Diverged(lines) => f.write_str(&lines.join("; ")),
            Self::Io(e) => write!(f, "cannot write the output: {e}"),
            Self::Interrupted { signal, step } => write!(
                f,
                "stopped by {} after step {step}; the output ends on a whole row",
                interrupt::name(*signal)
            ),
        }
    }
}

impl From<io::Error> for Error {
    fn from(e: io::Error) -> Self {
        Self::Io(e)
    }
}

impl From<crate::lesson::LessonError> for Error {
    fn from(e: crate::lesson::LessonError) -> Self {
        Self::Invalid(e.to_string())
    }
}

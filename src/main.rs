use std::io::{self, IsTerminal, Write};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::error::ErrorKind;
use ruch::cli::{self, Cli};

fn main() -> ExitCode {
    let cli = match Cli::parse_with_lesson(std::env::args_os().collect()) {
        Ok(cli) => cli,
        Err(e) => return command_line(&e),
    };
    let command = cli.into_command();
    let mut out = io::BufWriter::new(Stdout::new());
    let result =
        cli::execute(command, &mut out).and_then(|()| out.flush().map_err(cli::Error::from));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that stops early (`ruch run … | head`) is not an error.
        Err(cli::Error::Io(e)) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            drop(out);
            cli::warn(&e.to_string());
            ExitCode::from(e.exit_code())
        }
    }
}

/// What clap found: help and the version are written to stdout, and a failed write (a full disk,
/// a closed stdout) is an error (clap's own `print` ignores it); usage errors go to stderr.
fn command_line(e: &clap::Error) -> ExitCode {
    let code = match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => 0,
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => 2,
        // A flag given without its value is a malformed command line, not a bad value.
        ErrorKind::InvalidValue if is_missing_value(e) => 2,
        ErrorKind::InvalidValue | ErrorKind::ValueValidation => 1,
        _ => 2,
    };
    if e.use_stderr() {
        let _ = e.print(); // nowhere to report a closed stderr: the exit code still tells
        return ExitCode::from(code);
    }
    let text = if io::stdout().is_terminal() {
        e.render().ansi().to_string()
    } else {
        e.render().to_string()
    };
    let mut out = Stdout::new();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => ExitCode::from(code),
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::from(code),
        Err(e) => {
            cli::warn(&cli::Error::Io(e).to_string());
            ExitCode::FAILURE
        }
    }
}

/// Whether clap's `InvalidValue` is really "a value is required … but none was supplied".
fn is_missing_value(e: &clap::Error) -> bool {
    use clap::error::{ContextKind, ContextValue};
    matches!(e.get(ContextKind::InvalidValue), Some(ContextValue::String(v)) if v.is_empty())
}

/// The standard output, or, when it was closed at start (`ruch run >&-`), an error on every
/// write: output nobody can read must not pass for success.
enum Stdout {
    Open(io::StdoutLock<'static>),
    Closed,
}

impl Stdout {
    fn new() -> Self {
        if STDOUT_CLOSED.load(Ordering::Relaxed) {
            Self::Closed
        } else {
            Self::Open(io::stdout().lock())
        }
    }

    fn closed() -> io::Error {
        io::Error::other("stdout is closed")
    }
}

impl Write for Stdout {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Self::Open(out) => out.write(buf),
            Self::Closed => Err(Self::closed()),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match self {
            Self::Open(out) => out.flush(),
            Self::Closed => Err(Self::closed()),
        }
    }
}

/// Whether stdout was closed when the process started. Rust's runtime opens /dev/null on a
/// closed standard descriptor before `main` runs, after which every write would vanish unseen, so
/// the descriptor is looked at earlier, by an ELF initialiser.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

#[cfg(target_os = "linux")]
#[used]
#[unsafe(link_section = ".init_array")]
static LOOK_AT_STDOUT: extern "C" fn() = {
    extern "C" fn look() {
        // SAFETY: descriptor 1 is only duplicated (fcntl F_DUPFD_CLOEXEC), which fails with
        // EBADF and touches nothing when it is not open; the duplicate is closed at once.
        let stdout = unsafe { std::os::fd::BorrowedFd::borrow_raw(1) };
        if stdout.try_clone_to_owned().is_err() {
            STDOUT_CLOSED.store(true, Ordering::Relaxed);
        }
    }
    look
};

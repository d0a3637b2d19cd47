use std::io::{self, Write};
use std::process::ExitCode;

use clap::Parser;
use clap::error::ErrorKind;
use ruch::cli::{self, Cli};

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(match e.kind() {
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => 0,
                ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => 2,
                // A flag given without its value is a malformed command line, not a bad value.
                ErrorKind::InvalidValue if is_missing_value(&e) => 2,
                ErrorKind::InvalidValue | ErrorKind::ValueValidation => 1,
                _ => 2,
            });
        }
    };
    let command = cli.into_command();
    let stdout = io::stdout();
    let mut out = io::BufWriter::new(stdout.lock());
    let result =
        cli::execute(command, &mut out).and_then(|()| out.flush().map_err(cli::Error::from));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A reader that stops early (`ruch run … | head`) is not an error.
        Err(cli::Error::Io(e)) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        // Ended by a signal: the shell knows why from the status alone.
        Err(e @ cli::Error::Signal(_)) => ExitCode::from(e.exit_code()),
        Err(e) => {
            drop(out);
            eprintln!("ruch: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// Whether clap's `InvalidValue` is really "a value is required … but none was supplied".
fn is_missing_value(e: &clap::Error) -> bool {
    use clap::error::{ContextKind, ContextValue};
    matches!(e.get(ContextKind::InvalidValue), Some(ContextValue::String(v)) if v.is_empty())
}

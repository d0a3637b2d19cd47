//! The command line: the subcommands and their dispatch. Each `cli/<command>.rs` owns its
//! arguments and what the command does; [`values`] has the value parsers they share and
//! [`error`] the error type.

mod bench;
mod check;
mod error;
mod interrupt;
mod record;
mod report;
mod run;
mod screen;
mod stability;
mod values;

use std::io::{self, Write};

use clap::{Parser, Subcommand};

pub use bench::BenchArgs;
pub use check::CheckArgs;
pub use error::Error;
pub use record::RecordArgs;
pub use report::ReportArgs;
pub use run::RunArgs;
pub use screen::{SnapshotArgs, TuiArgs};
pub use stability::StabilityArgs;

#[derive(Debug, Parser)]
#[command(
    name = "ruch",
    version,
    about = "Watch Euler, Euler-Cromer and Störmer-Verlet integrate Newton's equation side by side",
    after_help = "Without a subcommand ruch opens the terminal app on the oscillator lesson, and\n\
                  `ruch LESSON` on another one, as `ruch tui LESSON` does.\n\
                  Lessons are named by a built-in id (see `ruch lessons`) or by a path to a .toml file."
)]
pub struct Cli {
    /// With no subcommand: open the app with plain ASCII markers.
    #[arg(long)]
    pub ascii: bool,
    /// With no subcommand: the terminal's background, dark or light.
    #[arg(long, value_name = "THEME", default_value = "dark", value_parser = values::theme())]
    pub theme: crate::palette::Theme,
    #[command(subcommand)]
    pub command: Option<Command>,
}

impl Cli {
    /// Parses `args` (the program's name first) as [`Parser::try_parse_from`] does, and takes
    /// `ruch LESSON` for `ruch tui LESSON` where LESSON is no subcommand but a built-in lesson's
    /// id or a file: a mistyped subcommand still gets clap's error and its suggestion.
    pub fn parse_with_lesson(args: Vec<std::ffi::OsString>) -> Result<Self, clap::Error> {
        Self::try_parse_from(&args).or_else(|e| {
            use clap::error::{ContextKind, ContextValue};
            let lesson = match e.get(ContextKind::InvalidSubcommand) {
                Some(ContextValue::String(name)) => name,
                _ => return Err(e),
            };
            if crate::lesson::builtin(lesson).is_none() && !std::path::Path::new(lesson).is_file() {
                let mut e = e;
                let tip = "`ruch LESSON` opens the app on a built-in lesson (see `ruch lessons`) or a lesson file";
                e.insert(
                    ContextKind::Suggested,
                    ContextValue::StyledStrs(vec![tip.into()]),
                );
                return Err(e);
            }
            let mut app = args.clone();
            app.insert(1.min(app.len()), "tui".into());
            Self::try_parse_from(app)
        })
    }

    /// The subcommand to carry out: the app when none is given (`ruch --ascii` included).
    pub fn into_command(self) -> Command {
        self.command.unwrap_or(Command::Tui(TuiArgs {
            lesson: None,
            ascii: self.ascii,
            theme: self.theme,
            contact: None,
        }))
    }
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Open the terminal app (what `ruch` alone does).
    Tui(TuiArgs),
    /// Print, as plain text, the frame the app shows after some simulated time.
    #[command(allow_negative_numbers = true)]
    Snapshot(SnapshotArgs),
    /// Record the app's frames as an asciicast v2 file (for slides and READMEs), with keys at times.
    #[command(allow_negative_numbers = true)]
    Record(RecordArgs),
    /// List the built-in lessons: id, title and summary.
    Lessons,
    /// Validate lesson files and check their `[[expect]]` claims, one line per file; exit 1 if
    /// any is invalid or any claim fails.
    Check(CheckArgs),
    /// Run a lesson without a screen and print its trajectory and energy to stdout.
    #[command(allow_negative_numbers = true)]
    Run(RunArgs),
    /// Speed against error: a dt sweep of every integrator on each lesson, timed and checked.
    #[command(allow_negative_numbers = true)]
    Report(ReportArgs),
    /// Find by bisection the largest dt at which each integrator's run stays bounded.
    Stability(StabilityArgs),
    /// Time the step loop on a long damped chain: ns per body-step and a checksum.
    Bench(BenchArgs),
    /// Print a completion script for a shell.
    Completions {
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
}

/// A lesson by id or path, as [`Lesson::find`](crate::lesson::Lesson::find) takes it, with a note
/// on stderr when a file has the name of a built-in id (the built-in lesson is used).
fn find_lesson(name: &str) -> Result<crate::lesson::Lesson, crate::lesson::LessonError> {
    if let Some(note) = crate::lesson::Lesson::shadowed(name) {
        warn(&note);
    }
    crate::lesson::Lesson::find(name)
}

/// What `--contact` changes in `lesson`'s scene: an error for a lesson without collisions,
/// where it would change nothing.
fn contact_override(
    lesson: &crate::lesson::Lesson,
    contact: Option<crate::core::ContactModel>,
) -> Result<crate::lesson::SceneOverride, Error> {
    if contact.is_some() && lesson.contacts.is_none() {
        return Err(Error::Invalid(format!(
            "--contact: lesson {} declares no collisions ([[wall]], [[collide]], radius)",
            lesson.id
        )));
    }
    Ok(crate::lesson::SceneOverride {
        contact,
        ..Default::default()
    })
}

/// One line on stderr, `ruch: ` first. A closed or full stderr has nowhere to say so: the
/// error is dropped (the exit code still tells).
pub fn warn(message: &str) {
    let _ = writeln!(io::stderr(), "ruch: {message}");
}

/// Carries out a subcommand, writing its output to `out`.
pub fn execute(command: Command, out: &mut impl io::Write) -> Result<(), Error> {
    match command {
        Command::Lessons => check::list(out),
        Command::Check(args) => check::check(&args, out),
        Command::Tui(args) => screen::tui(&args),
        Command::Snapshot(args) => screen::snapshot(&args, out),
        Command::Record(args) => record::record(&args, out),
        Command::Run(args) => run::run(&args, out),
        Command::Bench(args) => bench::bench(&args, out),
        Command::Report(args) => report::report(&args, out),
        Command::Stability(args) => stability::stability(&args, out),
        Command::Completions { shell } => {
            use clap::CommandFactory;
            // clap_complete panics on a failed write: the script is made first, then written.
            let mut script = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "ruch", &mut script);
            out.write_all(&script)?;
            Ok(())
        }
    }
}

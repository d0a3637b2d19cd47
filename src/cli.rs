//! The command line: clap types for every subcommand, and what each one does.

mod bench;
mod check;
mod interrupt;
mod record;
mod report;
mod run;
mod screen;
mod stability;

use std::fmt;
use std::io::{self, Write};

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::core::{Integrator, VerletStart};
use crate::export::Format;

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
    Check {
        /// Lesson files (or built-in ids) to check.
        #[arg(required = true, value_name = "FILE")]
        files: Vec<String>,
        /// Validate only: skip the `[[expect]]` claims.
        #[arg(long)]
        no_expect: bool,
    },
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

#[derive(Debug, Args)]
pub struct RunArgs {
    /// A built-in lesson id or a path to a lesson file.
    pub lesson: String,
    /// Which integrators to run, comma-separated; `all` runs the three in lockstep.
    #[arg(long, value_delimiter = ',', default_value = "all", value_parser = method_choice())]
    pub integrator: Vec<MethodChoice>,
    /// Time step in seconds (default: the lesson's).
    #[arg(long, value_name = "S", value_parser = positive_seconds)]
    pub dt: Option<f64>,
    /// Number of steps to run.
    #[arg(long, value_name = "N", conflicts_with = "duration", value_parser = step_count)]
    pub steps: Option<u64>,
    /// Simulated seconds to run (default: the lesson's duration).
    #[arg(long, value_name = "S", value_parser = positive_seconds)]
    pub duration: Option<f64>,
    /// Print every K-th step (the last step is always printed).
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = sampling_interval)]
    pub every: u64,
    /// How Verlet takes its first step.
    #[arg(long, value_enum, default_value_t = VerletStartArg::Taylor)]
    pub verlet_start: VerletStartArg,
    /// Compensated (Kahan) summation of Verlet's velocity and position updates.
    #[arg(long)]
    pub compensated: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FormatArg::Csv)]
    pub format: FormatArg,
}

#[derive(Debug, Default, Args)]
pub struct TuiArgs {
    /// A built-in lesson id or a path to a lesson file (default: the oscillator lesson).
    pub lesson: Option<String>,
    /// Draw with plain ASCII markers, for terminals without Braille.
    #[arg(long)]
    pub ascii: bool,
}

#[derive(Debug, Args)]
pub struct SnapshotArgs {
    /// A built-in lesson id or a path to a lesson file.
    pub lesson: String,
    /// Simulated seconds before the frame is taken.
    #[arg(long, value_name = "S", conflicts_with = "steps", value_parser = non_negative)]
    pub time: Option<f64>,
    /// Steps before the frame is taken.
    #[arg(long, value_name = "N", value_parser = step_count)]
    pub steps: Option<u64>,
    /// Terminal size, columns × rows.
    #[arg(long, value_name = "WxH", default_value = "120x40", value_parser = terminal_size)]
    pub size: (u16, u16),
    /// Panes to show, comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "euler,euler-cromer,verlet",
        value_parser = method()
    )]
    pub integrators: Vec<Integrator>,
    /// Draw with plain ASCII markers.
    #[arg(long)]
    pub ascii: bool,
}

#[derive(Debug, Args)]
pub struct RecordArgs {
    /// A built-in lesson id or a path to a lesson file.
    pub lesson: String,
    /// Seconds to record (of the app's own time, at speed ×1 unless a key changes it).
    #[arg(long, value_name = "S", default_value_t = 10.0, value_parser = recording_seconds)]
    pub time: f64,
    /// Frames per second.
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=60))]
    pub fps: u32,
    /// Terminal size, columns × rows.
    #[arg(long, value_name = "WxH", default_value = "120x40", value_parser = terminal_size)]
    pub size: (u16, u16),
    /// Keys pressed during the recording, as SECONDS:KEY, e.g. "2:+ 4.5:c 6:space"; a key is one
    /// character or space, tab, backtab, enter, esc, up, down, left, right, pgup, pgdn.
    #[arg(long, value_name = "KEYS", default_value = "", value_parser = record::parse_keys)]
    pub keys: record::Keys,
    /// Draw with plain ASCII markers.
    #[arg(long)]
    pub ascii: bool,
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Lessons to measure (built-in ids or paths; default: every built-in lesson).
    pub lessons: Vec<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = ReportFormat::Md)]
    pub format: ReportFormat,
    /// Also write the work-precision diagram to this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<std::path::PathBuf>,
    /// Simulated seconds per run (default: each lesson's duration).
    #[arg(long, value_name = "S", value_parser = positive_seconds)]
    pub duration: Option<f64>,
    /// Which integrators to sweep, comma-separated; `all` is the three.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "euler,euler-cromer,verlet,rk4,yoshida4",
        value_parser = method_choice()
    )]
    pub integrator: Vec<MethodChoice>,
    /// Instead of the sweep: each method at the lesson's dt from 10² up to `--periods` periods of
    /// its fastest mode (default lessons: oscillator, elastic-pendulum), the energy and phase
    /// error against t and the numerical frequency.
    #[arg(long, conflicts_with_all = ["compensated", "duration"])]
    pub long: bool,
    /// How many periods `--long` runs (at least 100).
    #[arg(long, value_name = "N", default_value_t = 1e6, requires = "long", value_parser = long_periods)]
    pub periods: f64,
    /// Add a tiny-dt sweep (1e-3 … 1e-7 s over 1 s) of Verlet with and without compensated
    /// summation, for lessons with an exact solution: where roundoff takes over.
    #[arg(long)]
    pub compensated: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ReportFormat {
    Md,
    Csv,
    Json,
}

#[derive(Debug, Args)]
pub struct StabilityArgs {
    /// A built-in lesson id or a path to a lesson file.
    pub lesson: String,
    /// Which integrators, comma-separated; `all` measures the three.
    #[arg(long, value_delimiter = ',', default_value = "all", value_parser = method_choice())]
    pub integrator: Vec<MethodChoice>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableFormat::Text)]
    pub format: TableFormat,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Bodies in the chain (at least 3: two fixed ends and something between).
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = body_count)]
    pub bodies: usize,
    /// Steps to run.
    #[arg(long, value_name = "S", default_value_t = 10_000, value_parser = bench_steps)]
    pub steps: u64,
    /// Which integrators to run, comma-separated; `all` runs the three one after another.
    #[arg(long, value_delimiter = ',', default_value = "all", value_parser = method_choice())]
    pub integrator: Vec<MethodChoice>,
    /// Damping of each spring, along the spring.
    #[arg(long, value_name = "C", default_value_t = 0.5, allow_negative_numbers = true, value_parser = non_negative)]
    pub damping: f64,
    /// Timed runs of each method; the fastest and the median are printed.
    #[arg(long, value_name = "R", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub runs: u32,
    /// Threads to cut the chain over (each segment needs at least 1024 bodies).
    #[arg(long, value_name = "T", default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub threads: u16,
    /// Vector instructions: the widest this CPU has, or the baseline ones (SSE2 on x86-64), for comparison.
    #[arg(long, value_enum, default_value_t = SimdArg::Auto)]
    pub simd: SimdArg,
    /// Sum the work of the dampers as the app and `ruch run` step, instead of timing the method alone.
    #[arg(long)]
    pub bookkeeping: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableFormat::Text)]
    pub format: TableFormat,
}

/// Which vector instructions `bench` runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SimdArg {
    Auto,
    Baseline,
}

/// A table for people, or the same numbers as JSON (`bench` and `stability`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    Text,
    Json,
}

pub use crate::scene::MAX_STEPS;
/// The most steps before a snapshot: the app records every step, so this bounds its time.
pub const MAX_SNAPSHOT_STEPS: u64 = 100_000_000;

/// One method named on the command line, or `all` (the three).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodChoice {
    One(Integrator),
    All,
}

impl MethodChoice {
    /// The methods a comma-separated list names, each once, in the order first named; Verlet
    /// started by `start`.
    pub fn integrators(choices: &[Self], start: VerletStart) -> Vec<Integrator> {
        let mut methods: Vec<Integrator> = Vec::new();
        for choice in choices {
            let named = match *choice {
                Self::One(integrator) => vec![integrator.starting(start)],
                Self::All => Integrator::all(start).to_vec(),
            };
            for method in named {
                if !methods.contains(&method) {
                    methods.push(method);
                }
            }
        }
        methods
    }
}

/// The methods by their contract names: the list of methods is the list of names.
fn method() -> impl TypedValueParser<Value = Integrator> {
    let methods = Integrator::with_references(VerletStart::Taylor);
    PossibleValuesParser::new(methods.map(Integrator::name)).map(move |name| {
        *methods
            .iter()
            .find(|m| m.name() == name)
            .expect("the parser admits only listed names")
    })
}

/// A method by name, or `all` (the three).
fn method_choice() -> impl TypedValueParser<Value = MethodChoice> {
    let methods = Integrator::with_references(VerletStart::Taylor);
    let names = methods.map(Integrator::name).into_iter().chain(["all"]);
    PossibleValuesParser::new(names).map(move |name| {
        methods
            .iter()
            .find(|m| m.name() == name)
            .map_or(MethodChoice::All, |&m| MethodChoice::One(m))
    })
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum VerletStartArg {
    /// r₁ = r₀ + v₀·dt + a₀·dt²/2 (second order).
    Taylor,
    /// r₁ from one Euler-Cromer step, as in the source article (first order).
    Euler,
}

impl From<VerletStartArg> for VerletStart {
    fn from(arg: VerletStartArg) -> Self {
        match arg {
            VerletStartArg::Taylor => VerletStart::Taylor,
            VerletStartArg::Euler => VerletStart::Euler,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    Csv,
    Json,
}

impl From<FormatArg> for Format {
    fn from(arg: FormatArg) -> Self {
        match arg {
            FormatArg::Csv => Format::Csv,
            FormatArg::Json => Format::Json,
        }
    }
}

fn step_count(text: &str) -> Result<u64, String> {
    match text.parse::<u64>() {
        Ok(n) if n <= MAX_STEPS => Ok(n),
        _ => Err(format!(
            "expected a whole number of steps from 0 to {MAX_STEPS}"
        )),
    }
}

fn sampling_interval(text: &str) -> Result<u64, String> {
    match text.parse::<u64>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err("expected a whole number of steps >= 1".into()),
    }
}

/// Bodies of the benchmark chain: as many as a lesson may have (about 140 bytes each).
fn body_count(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if (3..=crate::lesson::MAX_BODIES).contains(&n) => Ok(n),
        _ => Err(format!(
            "expected a whole number of bodies from 3 to {}",
            crate::lesson::MAX_BODIES
        )),
    }
}

fn bench_steps(text: &str) -> Result<u64, String> {
    match text.parse::<u64>() {
        Ok(n) if (1..=MAX_STEPS).contains(&n) => Ok(n),
        _ => Err(format!(
            "expected a whole number of steps from 1 to {MAX_STEPS}"
        )),
    }
}

fn non_negative(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err("expected a finite number >= 0".into()),
    }
}

fn terminal_size(text: &str) -> Result<(u16, u16), String> {
    let parsed = text
        .split_once(['x', 'X'])
        .and_then(|(w, h)| Some((w.parse::<u16>().ok()?, h.parse::<u16>().ok()?)));
    match parsed {
        Some((w, h)) if (1..=1000).contains(&w) && (1..=1000).contains(&h) => Ok((w, h)),
        _ => Err("expected WIDTHxHEIGHT, each from 1 to 1000, e.g. 120x40".into()),
    }
}

/// At most an hour: a recording is for slides, and its size grows with every frame.
fn recording_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && (0.0..=3600.0).contains(&x) => Ok(x),
        _ => Err("expected seconds from 0 to 3600".into()),
    }
}

/// A long run of at least 10² periods and at most 10⁹.
fn long_periods(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if (100.0..=1e9).contains(&x) => Ok(x),
        _ => Err("expected a number of periods from 100 to 1e9".into()),
    }
}

/// dt or a duration: the rule of a lesson file's (finite, at least
/// [`SMALLEST_POSITIVE`](crate::lesson::SMALLEST_POSITIVE)).
fn positive_seconds(text: &str) -> Result<f64, String> {
    use crate::lesson::SMALLEST_POSITIVE;
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= SMALLEST_POSITIVE => Ok(x),
        _ => Err(format!(
            "expected a finite number of seconds, at least {SMALLEST_POSITIVE:e}"
        )),
    }
}

/// Why a command failed; each kind has its exit code.
#[derive(Debug)]
pub enum Error {
    /// Bad input: a lesson file or a value (exit 1).
    Invalid(String),
    /// Some integrators diverged (exit 3); the run itself completed.
    Diverged(Vec<String>),
    /// Writing the output failed.
    Io(io::Error),
    /// SIGINT or SIGTERM stopped a run after `step` (exit 128 + the signal); its output was
    /// closed on a whole row.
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

/// "euler overflowed at t = 52.26 (step 1045)": t to 10 digits for people, exact in the output.
fn divergence(integrator: Integrator, step: u64, t: f64) -> String {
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

/// A lesson by id or path, as [`Lesson::find`](crate::lesson::Lesson::find) takes it, with a note
/// on stderr when a file has the name of a built-in id (the built-in lesson is used).
fn find_lesson(name: &str) -> Result<crate::lesson::Lesson, crate::lesson::LessonError> {
    if let Some(note) = crate::lesson::Lesson::shadowed(name) {
        warn(&note);
    }
    crate::lesson::Lesson::find(name)
}

/// Refuses, before any work, a lesson too big for `what` (the many runs `why` describes) to end
/// in reasonable time: beyond [`MAX_FORCE_TERMS`](crate::stability::MAX_FORCE_TERMS) bodies and
/// springs.
fn small_enough(lesson: &crate::lesson::Lesson, what: &str, why: &str) -> Result<(), Error> {
    let terms = lesson.bodies.len() + lesson.springs.len();
    let most = crate::stability::MAX_FORCE_TERMS;
    if terms > most {
        return Err(Error::Invalid(format!(
            "{}: {terms} bodies and springs; {what} takes at most {most} ({why})",
            lesson.origin
        )));
    }
    Ok(())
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
        Command::Check { files, no_expect } => check::check(&files, !no_expect, out),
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

//! `ruch tui` (and `ruch` alone) and `ruch snapshot`: the app live, or one of its frames as text.

use std::io::Write;

use clap::Args;

use super::Error;
use super::values;
use crate::core::{ContactModel, Integrator};
use crate::lesson::Lesson;
use crate::palette::Theme;
use crate::tui::app::MethodSet;
use crate::tui::{self, App, Options};

#[derive(Debug, Default, Args)]
pub struct TuiArgs {
    /// A built-in lesson id or a path to a lesson file (default: the oscillator lesson).
    pub lesson: Option<String>,
    /// Draw with plain ASCII markers, for terminals without Braille.
    #[arg(long)]
    pub ascii: bool,
    /// The terminal's background, dark or light: the colours are chosen to read on it.
    #[arg(long, value_name = "THEME", default_value = "dark", value_parser = values::theme())]
    pub theme: Theme,
    /// The contact model of a lesson with collisions (default: its `[sim] contact`).
    #[arg(long, value_name = "MODEL", value_parser = values::contact_model())]
    pub contact: Option<ContactModel>,
}

#[derive(Debug, Args)]
pub struct SnapshotArgs {
    /// A built-in lesson id or a path to a lesson file.
    pub lesson: String,
    /// Simulated seconds before the frame is taken.
    #[arg(long, value_name = "S", conflicts_with = "steps", value_parser = values::non_negative)]
    pub time: Option<f64>,
    /// Steps before the frame is taken.
    #[arg(long, value_name = "N", value_parser = values::step_count)]
    pub steps: Option<u64>,
    /// Terminal size, columns × rows.
    #[arg(long, value_name = "WxH", default_value = "120x40", value_parser = values::terminal_size)]
    pub size: (u16, u16),
    /// Panes to show, comma-separated (default: the lesson's `[sim] panes`, or the three).
    #[arg(
        long,
        visible_alias = "integrators",
        value_delimiter = ',',
        value_parser = values::method()
    )]
    pub integrator: Vec<Integrator>,
    /// Draw with plain ASCII markers.
    #[arg(long)]
    pub ascii: bool,
    /// The contact model of a lesson with collisions (default: its `[sim] contact`).
    #[arg(long, value_name = "MODEL", value_parser = values::contact_model())]
    pub contact: Option<ContactModel>,
}

/// The most steps before a snapshot: the app records every step, so this bounds its time.
const MAX_SNAPSHOT_STEPS: u64 = 100_000_000;

/// The most body evaluations (steps × bodies × the force evaluations of a step of every
/// method the app runs) that `snapshot` and `record` ask of the app: the work of 10⁸ steps of
/// the oscillator (63 s on the machine of docs/performance.md, its bookkeeping a step the most
/// of it), or of 2,000 steps of a 10⁵-bead rope (28 s; see docs/cli.md).
const MAX_APP_WORK: u64 = 2_000_000_000;

/// Refuses `steps` of `lesson` in the app beyond [`MAX_APP_WORK`], before the app is made (its
/// first look at a big lesson takes seconds); `asked` names the flag that asks for them and
/// `what` the command.
pub(super) fn within_work(
    lesson: &Lesson,
    steps: u64,
    asked: &str,
    what: &str,
    panes: &[Integrator],
) -> Result<(), Error> {
    // The app runs every method of the set that holds the panes, a lane each.
    let set = MethodSet::holding(if panes.is_empty() {
        &lesson.panes
    } else {
        panes
    });
    let evaluations = Integrator::force_evaluations_of(set.methods().iter().copied());
    let bodies = lesson.bodies.len() as u64;
    let work = u128::from(steps) * u128::from(evaluations * bodies);
    if work <= u128::from(MAX_APP_WORK) {
        return Ok(());
    }
    Err(Error::Invalid(format!(
        "{asked}: {steps} steps of {bodies} bodies, {evaluations} force evaluations a step (one \
         lane a method), are {} body evaluations; {what} takes at most {MAX_APP_WORK:e}",
        crate::units::significant(work as f64, 3)
    )))
}

fn lessons(name: Option<&str>) -> Result<(Vec<Lesson>, usize), Error> {
    let extra = name.map(super::find_lesson).transpose()?;
    Ok(tui::lessons_with(extra))
}

pub(super) fn tui(args: &TuiArgs) -> Result<(), Error> {
    use std::io::IsTerminal;
    if !std::io::stdout().is_terminal() || !std::io::stdin().is_terminal() {
        return Err(Error::Invalid(
            "the app needs a terminal; for output to a file or a pipe use `ruch run` or `ruch snapshot`".into(),
        ));
    }
    // A terminal that cannot move the cursor or switch screens would be left in pieces.
    let term = std::env::var("TERM").unwrap_or_default();
    if term.is_empty() || term == "dumb" {
        return Err(Error::Invalid(format!(
            "the app needs a terminal that can draw full screens (TERM={}); \
             `ruch run` prints a run as CSV or JSON and `ruch snapshot` prints a frame as text",
            if term.is_empty() { "<unset>" } else { &term }
        )));
    }
    // A lesson from a file is watched for saves (a built-in one is no file), from before its
    // first read: a save between the read and the watch would go unheard.
    let file = args
        .lesson
        .as_deref()
        .filter(|name| crate::lesson::builtin(name).is_none())
        .map(|name| tui::LessonFile::watch(name.into()));
    let (lessons, current) = lessons(args.lesson.as_deref())?;
    if args.lesson.is_some() {
        super::contact_override(&lessons[current], args.contact)?;
    }
    let options = Options {
        ascii: args.ascii,
        theme: args.theme,
        contact: args.contact,
        ..Options::default()
    };
    let file = file.map(|(file, unwatched)| {
        if let Some(why) = unwatched {
            super::warn(&format!("{why}; r reads the lesson file again"));
        }
        file
    });
    tui::run(lessons, current, options, file)?;
    Ok(())
}

pub(super) fn snapshot(args: &SnapshotArgs, out: &mut impl Write) -> Result<(), Error> {
    let lesson = super::find_lesson(&args.lesson)?;
    // The app starts at the lesson's dt.
    let steps = match (args.steps, args.time) {
        (Some(steps), _) => steps,
        (None, time) => crate::scene::steps_for(time.unwrap_or(0.0), lesson.dt)
            .map_err(|e| Error::Invalid(e.to_string()))?,
    };
    if steps > MAX_SNAPSHOT_STEPS {
        return Err(Error::Invalid(format!(
            "a snapshot may be taken after at most {} steps; this asks for {steps}",
            MAX_SNAPSHOT_STEPS
        )));
    }
    let asked = match args.steps {
        Some(steps) => format!("--steps {steps}"),
        None => format!("--time {}", crate::units::short(args.time.unwrap_or(0.0))),
    };
    within_work(&lesson, steps, &asked, "a snapshot", &args.integrator)?;
    super::contact_override(&lesson, args.contact)?;
    let (lessons, current) = tui::lessons_with(Some(lesson));
    let mut app = App::new(
        lessons,
        current,
        Options {
            ascii: args.ascii,
            panes: args.integrator.clone(),
            contact: args.contact,
            ..Options::default()
        },
        args.size,
    );
    for _ in 0..steps {
        app.step();
    }
    out.write_all(tui::render_text(&app, args.size.0, args.size.1).as_bytes())?;
    Ok(())
}

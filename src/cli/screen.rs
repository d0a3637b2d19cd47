//! `ruch tui` (and `ruch` alone) and `ruch snapshot`: the app live, or one of its frames as text.

use std::io::Write;

use super::{Error, SnapshotArgs, TuiArgs};
use crate::lesson::Lesson;
use crate::tui::{self, App, Options};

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
    let (lessons, current) = lessons(args.lesson.as_deref())?;
    let options = Options {
        ascii: args.ascii,
        ..Options::default()
    };
    tui::run(lessons, current, options)?;
    Ok(())
}

pub(super) fn snapshot(args: &SnapshotArgs, out: &mut impl Write) -> Result<(), Error> {
    let (lessons, current) = lessons(Some(&args.lesson))?;
    let mut app = App::new(
        lessons,
        current,
        Options {
            ascii: args.ascii,
            panes: args.integrators.clone(),
        },
        args.size,
    );
    let steps = match (args.steps, args.time) {
        (Some(steps), _) => steps,
        (None, time) => crate::scene::steps_for(time.unwrap_or(0.0), app.dt())
            .map_err(|e| Error::Invalid(e.to_string()))?,
    };
    if steps > super::MAX_SNAPSHOT_STEPS {
        return Err(Error::Invalid(format!(
            "a snapshot may be taken after at most {} steps; this asks for {steps}",
            super::MAX_SNAPSHOT_STEPS
        )));
    }
    for _ in 0..steps {
        app.step();
    }
    out.write_all(tui::render_text(&app, args.size.0, args.size.1).as_bytes())?;
    Ok(())
}

//! Terminal events mapped to actions. One table per mode lists every key binding; the help
//! overlay is printed from the same tables, so a key and its help cannot drift apart.

use ratatui::crossterm::event::{
    Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers, MouseButton, MouseEventKind,
};

/// Everything the user can ask for, and what the frame loop brings in from outside.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    Quit,
    /// Close the open overlay, or quit if there is none.
    Escape,
    /// Show or hide the pane of one lane (keys 1, 2, 3, … in the order of the set's methods).
    TogglePane(usize),
    /// The next set of methods: explicit, stiff, every method (restarts the run).
    NextMethodSet,
    NextLesson,
    PreviousLesson,
    OpenPicker,
    /// Open the speed-against-error report of the current lesson.
    OpenReport,
    /// Switch a damped oscillator between its own damping and critical damping.
    ToggleCriticalDamping,
    /// Switch a lesson with collisions to the next contact model.
    NextContactModel,
    PickerMove(i64),
    PickerChoose,
    TogglePause,
    StepOnce,
    /// Double (+1) or halve (−1) dt.
    ScaleDt(i32),
    /// Double (+1) or halve (−1) the speed.
    ScaleSpeed(i32),
    Reset,
    ToggleTrails,
    ToggleExact,
    ToggleText,
    ScrollText(i64),
    CycleMarkers,
    ToggleHelp,
    /// Turn the 3-D view by (yaw, pitch) radians.
    Rotate(f64, f64),
    /// The energy plots: energies, or log₁₀ of the energy error.
    ToggleLogEnergy,
    /// Fit the view to where every pane's bodies are now, or back to the lesson's extent.
    ToggleFit,
    /// Draw the next pane large (and, after the last, none).
    CycleFocus,
    /// Scroll the open window of text by lines.
    ScrollWindow(i64),
    /// The left mouse button went down on a cell.
    Press {
        column: u16,
        row: u16,
    },
    /// The mouse moved to a cell with the left button held.
    Drag {
        column: u16,
        row: u16,
    },
    /// The left mouse button went up.
    Release,
    /// The terminal has a new size.
    Resize {
        width: u16,
        height: u16,
    },
    /// Ctrl-Z: give the shell the terminal back until `fg` (the frame loop does it, not the app).
    Suspend,
    /// A lesson file read again, because it was saved or `r` was pressed: the lesson it holds
    /// now, or why it holds none. The frame loop reads the file; the app takes in what it read.
    LessonFile(Box<Result<Lesson, LessonError>>),
}

/// What the keys act on: the bindings depend only on which window is open.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The panes.
    Panes,
    Picker,
    Report,
    /// A window of text: the help or the lesson text.
    Window,
}

/// One row of bindings: the keys, what each means, and how the help overlay names them.
struct Binding {
    keys: &'static str,
    help: &'static str,
    map: &'static [(KeyCode, Action)],
}

const TURN: f64 = std::f64::consts::PI / 12.0;

const fn bind(
    keys: &'static str,
    help: &'static str,
    map: &'static [(KeyCode, Action)],
) -> Binding {
    Binding { keys, help, map }
}

use crate::core::Integrator;
use crate::lesson::{Lesson, LessonError};
use crate::tui::cells;
use KeyCode::{BackTab, Char, Down, Enter, Esc, Left, PageDown, PageUp, Right, Tab, Up};

/// The panes' keys, in the order the help lists them, after the pane keys 1, 2, 3 (named from
/// the list of methods, see [`help`]). The mouse row maps no key: [`action_for`] maps its events.
#[rustfmt::skip]
const PANES: &[Binding] = &[
    bind("s", "methods: explicit (5), stiff (3), every (8); restarts the run", &[(Char('s'), Action::NextMethodSet)]),
    bind("space", "pause / run", &[(Char(' '), Action::TogglePause)]),
    bind(".", "one step (pauses)", &[(Char('.'), Action::StepOnce)]),
    bind("+ -", "double / halve dt (restarts the run)", &[
        (Char('+'), Action::ScaleDt(1)), (Char('='), Action::ScaleDt(1)),
        (Char('-'), Action::ScaleDt(-1)), (Char('_'), Action::ScaleDt(-1)),
    ]),
    bind("] [", "faster / slower", &[(Char(']'), Action::ScaleSpeed(1)), (Char('['), Action::ScaleSpeed(-1))]),
    bind("r", "reset the run (a lesson file is read again)", &[(Char('r'), Action::Reset)]),
    bind("Tab S-Tab", "next / previous lesson", &[(Tab, Action::NextLesson), (BackTab, Action::PreviousLesson)]),
    bind("l", "lesson picker", &[(Char('l'), Action::OpenPicker)]),
    bind("b", "speed against error: the report of this lesson", &[(Char('b'), Action::OpenReport)]),
    bind("c", "critical damping on / off (a damped oscillator)", &[(Char('c'), Action::ToggleCriticalDamping)]),
    bind("k", "contact model: event, reflect, projection (a lesson with collisions)", &[(Char('k'), Action::NextContactModel)]),
    bind("t", "trails on / off", &[(Char('t'), Action::ToggleTrails)]),
    bind("x", "exact solution on / off", &[(Char('x'), Action::ToggleExact)]),
    bind("i", "lesson text on / off (a window when the terminal is narrow)", &[(Char('i'), Action::ToggleText)]),
    bind("e", "energy plot: energies, or log₁₀ of the energy error", &[(Char('e'), Action::ToggleLogEnergy)]),
    bind("z", "fit the view to every pane's bodies, and back", &[(Char('z'), Action::ToggleFit)]),
    bind("f", "one pane large: the next, then none", &[(Char('f'), Action::CycleFocus)]),
    bind("PgUp PgDn", "scroll the lesson text (or the mouse wheel)", &[
        (PageUp, Action::ScrollText(-10)), (PageDown, Action::ScrollText(10)),
    ]),
    bind("m", "markers: Braille, half-block, ASCII", &[(Char('m'), Action::CycleMarkers)]),
    bind("← → ↑ ↓", "turn a 3-D view", &[
        (Left, Action::Rotate(-TURN, 0.0)), (Right, Action::Rotate(TURN, 0.0)),
        (Up, Action::Rotate(0.0, TURN)), (Down, Action::Rotate(0.0, -TURN)),
    ]),
    bind("mouse", "press on a body and drag: a spring ties it to the cursor", &[]),
    bind("?", "this help", &[(Char('?'), Action::ToggleHelp)]),
    bind("Esc", "close a window, or quit", &[(Esc, Action::Escape)]),
    bind("q", "quit", &[(Char('q'), Action::Quit)]),
];

/// The keys held with Ctrl, in every mode.
#[rustfmt::skip]
const CONTROL: &[Binding] = &[
    bind("C-c", "quit", &[(Char('c'), Action::Quit)]),
    bind("C-z", "suspend to the shell (fg comes back)", &[(Char('z'), Action::Suspend)]),
];

#[rustfmt::skip]
const PICKER: &[Binding] = &[
    bind("↑↓", "choose", &[
        (Up, Action::PickerMove(-1)), (Char('k'), Action::PickerMove(-1)), (BackTab, Action::PickerMove(-1)),
        (Down, Action::PickerMove(1)), (Char('j'), Action::PickerMove(1)), (Tab, Action::PickerMove(1)),
    ]),
    bind("Enter", "open", &[(Enter, Action::PickerChoose), (Char(' '), Action::PickerChoose)]),
    bind("Esc", "close", &[(Esc, Action::Escape), (Char('l'), Action::Escape), (Char('q'), Action::Quit)]),
];

#[rustfmt::skip]
const WINDOW: &[Binding] = &[
    bind("↑↓ PgUp PgDn", "scroll", &[
        (Up, Action::ScrollWindow(-1)), (Char('k'), Action::ScrollWindow(-1)),
        (Down, Action::ScrollWindow(1)), (Char('j'), Action::ScrollWindow(1)),
        (PageUp, Action::ScrollWindow(-10)), (PageDown, Action::ScrollWindow(10)),
    ]),
    bind("Esc", "closes", &[
        (Esc, Action::Escape), (Char('?'), Action::Escape), (Char('i'), Action::Escape),
        (Char('q'), Action::Quit),
    ]),
];

#[rustfmt::skip]
const REPORT: &[Binding] = &[
    bind("Esc or b", "closes", &[(Esc, Action::Escape), (Char('b'), Action::Escape), (Char('q'), Action::Quit)]),
];

/// Lines the mouse wheel scrolls.
const WHEEL_LINES: i64 = 3;

/// The action an event asks for in `mode`, if any; `lanes` is the number of panes keys 1, 2, …
/// can toggle.
pub fn action_for(event: &Event, mode: Mode, lanes: usize) -> Option<Action> {
    match event {
        Event::Resize(width, height) => Some(Action::Resize {
            width: *width,
            height: *height,
        }),
        Event::Mouse(mouse) => {
            let (column, row) = (mouse.column, mouse.row);
            match mouse.kind {
                MouseEventKind::Down(MouseButton::Left) => Some(Action::Press { column, row }),
                MouseEventKind::Drag(MouseButton::Left) => Some(Action::Drag { column, row }),
                MouseEventKind::Up(MouseButton::Left) => Some(Action::Release),
                MouseEventKind::ScrollDown if mode == Mode::Window => {
                    Some(Action::ScrollWindow(WHEEL_LINES))
                }
                MouseEventKind::ScrollUp if mode == Mode::Window => {
                    Some(Action::ScrollWindow(-WHEEL_LINES))
                }
                MouseEventKind::ScrollDown => Some(Action::ScrollText(WHEEL_LINES)),
                MouseEventKind::ScrollUp => Some(Action::ScrollText(-WHEEL_LINES)),
                _ => None,
            }
        }
        Event::Key(key) => key_action(key, mode, lanes),
        _ => None,
    }
}

fn key_action(key: &KeyEvent, mode: Mode, lanes: usize) -> Option<Action> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    if key.modifiers.contains(KeyModifiers::CONTROL) {
        return mapped(CONTROL, key.code);
    }
    if mode == Mode::Panes
        && let Char(digit @ '1'..='9') = key.code
    {
        let lane = digit as usize - '1' as usize;
        return (lane < lanes).then_some(Action::TogglePane(lane));
    }
    mapped(table(mode), key.code)
}

fn mapped(table: &[Binding], code: KeyCode) -> Option<Action> {
    table
        .iter()
        .flat_map(|b| b.map)
        .find(|(key, _)| *key == code)
        .map(|(_, action)| action.clone())
}

fn table(mode: Mode) -> &'static [Binding] {
    match mode {
        Mode::Panes => PANES,
        Mode::Picker => PICKER,
        Mode::Report => REPORT,
        Mode::Window => WINDOW,
    }
}

/// What the help says after the keys: the symbols of the screen.
pub const HELP_NOTES: &[&str] = &[
    "",
    "● a body (■ fixed), ○ the exact solution, ▲▼◀▶ a body off the view (z fits it in).",
    "Energy plot: * total, k kinetic, p potential, + total + dissipated, - E₀;",
    "E [J]! a pane with a scale of its own. ΔE/E* is against the scene's energy scale when E₀ ≈ 0.",
    "ΔE/E₀ > 0: the method gained energy, < 0: it lost some; |max| the largest |ΔE/E₀| so far.",
    "off view: n bodies, k× edge distance: the farthest is k times as far out as the view's edge.",
    "The mouse's work is counted apart: ΔE is measured against E₀ + that work.",
];

/// The help window is at most this wide, borders included.
pub const HELP_WIDTH: u16 = 100;
/// The keys' column of the help: `{keys:>10}` between a space and two.
const KEYS_COLUMN: usize = 13;

/// One row of the help window.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum HelpRow {
    /// Keys (empty on the rows a long explanation wraps to) and what they do.
    Keys(String, String),
    Note(String),
}

/// The help window's rows on a terminal `width` columns wide, wrapped to the window: the pane
/// keys named after the `methods` that run, every other binding of the panes, the Ctrl keys,
/// then the notes.
pub fn help(width: u16, methods: &[Integrator]) -> Vec<HelpRow> {
    let inner = usize::from(width.min(HELP_WIDTH).saturating_sub(2));
    let methods: Vec<&str> = methods.iter().map(|m| m.label()).collect();
    let panes = (
        format!("1-{}", methods.len()),
        format!("show / hide the {} pane", methods.join(", ")),
    );
    let bindings = PANES
        .iter()
        .chain(CONTROL)
        .map(|b| (b.keys.to_owned(), b.help.to_owned()));
    let keys = std::iter::once(panes)
        .chain(bindings)
        .flat_map(|(keys, what)| {
            wrapped(&what, inner.saturating_sub(KEYS_COLUMN))
                .into_iter()
                .enumerate()
                .map(move |(i, part)| {
                    HelpRow::Keys(if i == 0 { keys.clone() } else { String::new() }, part)
                })
        });
    let notes = HELP_NOTES.iter().flat_map(|note| {
        let mut parts = wrapped(note, inner.saturating_sub(1));
        if parts.is_empty() {
            parts.push(String::new());
        }
        parts.into_iter().map(HelpRow::Note)
    });
    keys.chain(notes).collect()
}

/// `text` in lines of at most `width` columns, broken between words (inside a word wider than
/// a line).
fn wrapped(text: &str, width: usize) -> Vec<String> {
    let width = width.max(1);
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace().flat_map(|w| pieces(w, width)) {
        if !line.is_empty() && cells(&line) + 1 + cells(&word) > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(&word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// `word` in pieces of at most `width` columns.
fn pieces(word: &str, width: usize) -> Vec<String> {
    let mut pieces = vec![String::new()];
    for c in word.chars() {
        let piece = pieces.last_mut().expect("never empty");
        if !piece.is_empty() && cells(&format!("{piece}{c}")) > width {
            pieces.push(String::new());
        }
        pieces.last_mut().expect("never empty").push(c);
    }
    pieces
}

/// A window's keys for its bottom border, e.g. "↑↓ choose · Enter open · Esc close".
pub fn hints(mode: Mode) -> String {
    table(mode)
        .iter()
        .map(|b| format!("{} {}", b.keys, b.help))
        .collect::<Vec<_>>()
        .join(" · ")
}

//! Keys mapped to actions; the mapping depends only on which overlay is open.

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::app::Overlay;

/// Everything a key can ask for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    Quit,
    /// Close the open overlay, or quit if there is none.
    Escape,
    /// Show or hide the pane of lane 0, 1 or 2.
    TogglePane(usize),
    NextLesson,
    PreviousLesson,
    OpenPicker,
    /// Open the speed-against-error report of the current lesson.
    OpenReport,
    /// Switch a damped oscillator between its own damping and critical damping.
    ToggleCriticalDamping,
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
}

/// Every key and what it does, as the help overlay lists them.
pub const KEYS: &[(&str, &str)] = &[
    ("1 2 3", "show / hide the Euler, Euler-Cromer, Verlet pane"),
    ("space", "pause / run"),
    (".", "one step (pauses)"),
    ("+ -", "double / halve dt (restarts the run)"),
    ("] [", "faster / slower"),
    ("r", "reset the run"),
    ("Tab S-Tab", "next / previous lesson"),
    ("l", "lesson picker"),
    ("b", "speed against error: the report of this lesson"),
    ("c", "critical damping on / off (a damped oscillator)"),
    ("t", "trails on / off"),
    ("x", "exact solution on / off"),
    ("i", "lesson text on / off"),
    ("PgUp PgDn", "scroll the lesson text (or the mouse wheel)"),
    ("m", "markers: Braille, half-block, ASCII"),
    ("← → ↑ ↓", "turn a 3-D view"),
    (
        "mouse",
        "press on a body and drag: a spring ties it to the cursor",
    ),
    ("?", "this help"),
    ("Esc", "close a window, or quit"),
    ("q C-c", "quit"),
];

const TURN: f64 = std::f64::consts::PI / 12.0;

pub fn action_for(key: &KeyEvent, overlay: Option<Overlay>) -> Option<Action> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    if key.modifiers.contains(KeyModifiers::CONTROL) {
        return matches!(key.code, KeyCode::Char('c')).then_some(Action::Quit);
    }
    if overlay == Some(Overlay::Report) {
        return match key.code {
            KeyCode::Esc | KeyCode::Char('b') => Some(Action::Escape),
            KeyCode::Char('q') => Some(Action::Quit),
            _ => None,
        };
    }
    if let Some(Overlay::Picker { .. }) = overlay {
        return match key.code {
            KeyCode::Up | KeyCode::Char('k') => Some(Action::PickerMove(-1)),
            KeyCode::Down | KeyCode::Char('j') | KeyCode::Tab => Some(Action::PickerMove(1)),
            KeyCode::BackTab => Some(Action::PickerMove(-1)),
            KeyCode::Enter | KeyCode::Char(' ') => Some(Action::PickerChoose),
            KeyCode::Esc | KeyCode::Char('l') => Some(Action::Escape),
            KeyCode::Char('q') => Some(Action::Quit),
            _ => None,
        };
    }
    Some(match key.code {
        KeyCode::Char('q') => Action::Quit,
        KeyCode::Esc => Action::Escape,
        KeyCode::Char(c @ '1'..='3') => Action::TogglePane(c as usize - '1' as usize),
        KeyCode::Tab => Action::NextLesson,
        KeyCode::BackTab => Action::PreviousLesson,
        KeyCode::Char('l') => Action::OpenPicker,
        KeyCode::Char('b') => Action::OpenReport,
        KeyCode::Char('c') => Action::ToggleCriticalDamping,
        KeyCode::Char(' ') => Action::TogglePause,
        KeyCode::Char('.') => Action::StepOnce,
        KeyCode::Char('+' | '=') => Action::ScaleDt(1),
        KeyCode::Char('-' | '_') => Action::ScaleDt(-1),
        KeyCode::Char(']') => Action::ScaleSpeed(1),
        KeyCode::Char('[') => Action::ScaleSpeed(-1),
        KeyCode::Char('r') => Action::Reset,
        KeyCode::Char('t') => Action::ToggleTrails,
        KeyCode::Char('x') => Action::ToggleExact,
        KeyCode::Char('i') => Action::ToggleText,
        KeyCode::PageDown => Action::ScrollText(10),
        KeyCode::PageUp => Action::ScrollText(-10),
        KeyCode::Char('m') => Action::CycleMarkers,
        KeyCode::Char('?') => Action::ToggleHelp,
        KeyCode::Left => Action::Rotate(-TURN, 0.0),
        KeyCode::Right => Action::Rotate(TURN, 0.0),
        KeyCode::Up => Action::Rotate(0.0, TURN),
        KeyCode::Down => Action::Rotate(0.0, -TURN),
        _ => return None,
    })
}

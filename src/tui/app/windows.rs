//! The text around the panes: the lesson-text panel beside them, the window open over them, and
//! the footer's message.

use crate::core::Integrator;
use crate::tui::input::{Mode, help};

/// A window over the panes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Overlay {
    /// The keys, scrolled by `scroll` lines.
    Help {
        scroll: u16,
    },
    /// The lesson text, when the terminal is too narrow to show it beside the panes.
    Text,
    Picker {
        selected: usize,
    },
    /// Speed against error for the current lesson.
    Report,
}

/// The lesson-text panel, the window open over the panes, and the message.
pub struct Windows {
    /// Whether the lesson text is wanted beside the panes (it shows where there is room).
    text: bool,
    /// How far the lesson-text panel is scrolled.
    text_scroll: u16,
    overlay: Option<Overlay>,
    /// How far the lesson-text window is scrolled.
    window_scroll: u16,
    /// What the last action said, until the next key.
    message: Option<String>,
}

impl Windows {
    /// The lesson text beside the panes, no window, nothing said.
    pub fn new() -> Self {
        Self {
            text: true,
            text_scroll: 0,
            overlay: None,
            window_scroll: 0,
            message: None,
        }
    }

    /// Whether the lesson text is wanted beside the panes.
    pub fn text(&self) -> bool {
        self.text
    }

    /// How far the lesson-text panel is scrolled.
    pub fn text_scroll(&self) -> u16 {
        self.text_scroll
    }

    pub fn overlay(&self) -> Option<Overlay> {
        self.overlay
    }

    /// How far the lesson-text window is scrolled.
    pub fn window_scroll(&self) -> u16 {
        self.window_scroll
    }

    pub fn message(&self) -> Option<&str> {
        self.message.as_deref()
    }

    /// Which keys apply now.
    pub fn mode(&self) -> Mode {
        match self.overlay {
            Some(Overlay::Picker { .. }) => Mode::Picker,
            Some(Overlay::Report) => Mode::Report,
            Some(Overlay::Help { .. } | Overlay::Text) => Mode::Window,
            None => Mode::Panes,
        }
    }

    pub fn say(&mut self, message: impl Into<String>) {
        self.message = Some(message.into());
    }

    pub fn clear_message(&mut self) {
        self.message = None;
    }

    pub fn open(&mut self, overlay: Overlay) {
        self.overlay = Some(overlay);
    }

    /// Closes the open window; whether there was one.
    pub fn close(&mut self) -> bool {
        self.overlay.take().is_some()
    }

    pub fn toggle_help(&mut self) {
        self.overlay = match self.overlay {
            Some(Overlay::Help { .. }) => None,
            _ => Some(Overlay::Help { scroll: 0 }),
        }
    }

    /// The lesson text beside the panes on or off.
    pub fn toggle_text(&mut self) {
        self.text = !self.text;
    }

    /// The lesson text in a window, from its top.
    pub fn open_text_window(&mut self) {
        self.window_scroll = 0;
        self.overlay = Some(Overlay::Text);
    }

    /// Moves the picker's choice by `delta` among `lessons`, round the list.
    pub fn picker_move(&mut self, delta: i64, lessons: usize) {
        if let Some(Overlay::Picker { selected }) = &mut self.overlay {
            *selected = (*selected as i64 + delta).rem_euclid(lessons as i64) as usize;
        }
    }

    /// Closes the picker and gives the lesson chosen; nothing if the picker is not open.
    pub fn picker_choose(&mut self) -> Option<usize> {
        let Some(Overlay::Picker { selected }) = self.overlay else {
            return None;
        };
        self.overlay = None;
        Some(selected)
    }

    /// Scrolls the open window of text by `lines` on a terminal of `(width, height)`, the help
    /// naming the panes of `methods`.
    pub fn scroll_window(
        &mut self,
        lines: i64,
        (width, height): (u16, u16),
        methods: &[Integrator],
    ) {
        let last = match self.overlay {
            Some(Overlay::Help { .. }) => {
                // The help window is as tall as its lines and borders allow.
                let rows = help(width, methods).len() as i64;
                rows - (rows + 2).min(height as i64) + 2
            }
            Some(Overlay::Text) => u16::MAX as i64,
            _ => return,
        };
        let scroll = match &mut self.overlay {
            Some(Overlay::Help { scroll }) => scroll,
            _ => &mut self.window_scroll,
        };
        *scroll = (*scroll as i64 + lines).clamp(0, last.max(0)) as u16;
    }

    /// Scrolls the lesson-text panel by `lines`, no further than `last`.
    pub fn scroll_text(&mut self, lines: i64, last: u16) {
        self.text_scroll = (self.text_scroll as i64 + lines).clamp(0, last as i64) as u16;
    }

    /// The lesson-text panel back at its top (another lesson).
    pub fn rewind_text(&mut self) {
        self.text_scroll = 0;
    }
}

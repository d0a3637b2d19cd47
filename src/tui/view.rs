//! Drawing: widgets that render from a shared reference to the [`App`] and change nothing.
//! The geometry comes from [`layout`](super::layout) and [`camera`](super::camera).

mod overlay;
mod pane;

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget, Wrap};

use super::app::{App, Overlay};
use super::layout::{MIN_SIZE, Screen, text_paragraph};
use crate::core::Integrator;
use crate::units::short;

pub use pane::Pane;

/// A method's colour in the terminal: the ANSI colour its swatch names, so the theme picks the
/// shade.
pub fn color(integrator: Integrator) -> Color {
    ansi(integrator.swatch().ansi)
}

/// The older half of a method's trail.
fn dim(integrator: Integrator) -> Color {
    let [r, g, b] = integrator.swatch().dim;
    Color::Rgb(r, g, b)
}

fn ansi(number: u8) -> Color {
    match number {
        0 => Color::Black,
        1 => Color::Red,
        2 => Color::Green,
        3 => Color::Yellow,
        4 => Color::Blue,
        5 => Color::Magenta,
        6 => Color::Cyan,
        7 => Color::Gray,
        n => Color::Indexed(n),
    }
}

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let screen = Screen::new(area, self.text, &self.shown_lanes());
        if screen.too_small {
            let need = format!("terminal too small — need {}×{}", MIN_SIZE.0, MIN_SIZE.1);
            Paragraph::new(need)
                .wrap(Wrap { trim: true })
                .centered()
                .render(area, buf);
            return;
        }
        header(self, screen.header, buf);
        footer(self).render(screen.footer, buf);
        let range = pane::energy_range(self);
        for &(lane, rect) in &screen.panes {
            Pane {
                app: self,
                lane,
                energy_range: range,
            }
            .render(rect, buf);
        }
        if let Some(rect) = screen.text {
            lesson_text(self, rect, buf);
        }
        match self.overlay {
            Some(Overlay::Help) => overlay::help(self, area, buf),
            Some(Overlay::Picker { selected }) => overlay::picker(self, selected, area, buf),
            Some(Overlay::Report) => overlay::report(self, screen.body, buf),
            None => {}
        }
    }
}

/// The header: what runs on the left, how it runs on the right (kept whole when space is short).
fn header(app: &App, area: Rect, buf: &mut Buffer) {
    let speed = match app.speed_doublings {
        d if d >= 0 => format!("×{}", 1u32 << d),
        d => format!("×1/{}", 1u32 << -d),
    };
    let state = if app.paused {
        Span::from(" ⏸ paused ").yellow()
    } else {
        Span::from(" ▶ running ").green()
    };
    let right = Line::from(vec![
        Span::from(format!(
            "│ speed {speed}{} ",
            if app.throttled { " (max)" } else { "" }
        )),
        Span::from("│"),
        state,
        Span::from("│ ? help ").dark_gray(),
    ]);
    let left = Line::from(vec![
        Span::from(" ruch ").bold().reversed(),
        Span::from(format!(" {} ", app.lesson().title)).bold(),
        Span::from(format!("│ t = {:.2} s ", app.time())),
        Span::from(format!(
            "│ dt = {} s{} ",
            short(app.dt()),
            app.omega_dt_text()
        )),
    ]);
    let [left_area, right_area] =
        Layout::horizontal([Constraint::Min(0), Constraint::Length(right.width() as u16)])
            .areas(area);
    left.render(left_area, buf);
    right.render(right_area, buf);
}

fn footer(app: &App) -> Line<'_> {
    match &app.message {
        Some(message) => Line::from(format!(" {message}")).cyan(),
        None => {
            let digits: Vec<String> = (1..=app.panes.len()).map(|d| d.to_string()).collect();
            Line::from(format!(
                " space pause · . step · +/- dt · ]/[ speed · {} panes · Tab lesson · l lessons · i text · m markers · q quit",
                digits.join(" ")
            ))
            .dark_gray()
        }
    }
}

fn lesson_text(app: &App, area: Rect, buf: &mut Buffer) {
    // The limit wraps the whole text once more: only worth it once the text is scrolled (and a
    // resize may have lowered the limit since).
    let scroll = match app.text_scroll {
        0 => 0,
        n => n.min(app.text_scroll_limit()),
    };
    text_paragraph(app.lesson_text())
        .block(
            Block::bordered()
                .title(format!(" {} ", app.lesson().id))
                .title_bottom(Line::from(" i hide · PgUp/PgDn ").right_aligned())
                .border_style(Style::new().fg(Color::DarkGray)),
        )
        .scroll((scroll, 0))
        .render(area, buf);
}

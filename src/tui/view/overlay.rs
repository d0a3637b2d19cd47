//! Windows over the panes: the key help and the lesson picker.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph, Widget};

use crate::tui::app::App;
use crate::tui::input::KEYS;

fn centered(area: Rect, width: u16, height: u16) -> Rect {
    area.centered(
        Constraint::Length(width.min(area.width)),
        Constraint::Length(height.min(area.height)),
    )
}

pub fn help(area: Rect, buf: &mut Buffer) {
    let mut lines: Vec<Line> = KEYS
        .iter()
        .map(|(keys, what)| {
            Line::from(vec![
                Span::from(format!(" {keys:>10}  ")).bold().cyan(),
                Span::from(*what),
            ])
        })
        .collect();
    lines.push(Line::default());
    lines.push(
        Line::from(
            " Energy: total in the pane's colour, kinetic blue, potential magenta, E₀ grey.",
        )
        .dark_gray(),
    );
    lines.push(
        Line::from(" While the mouse holds a body, energy is not conserved: the cursor does work.")
            .dark_gray(),
    );
    let rect = centered(area, 84, lines.len() as u16 + 2);
    Clear.render(rect, buf);
    Paragraph::new(lines)
        .block(
            Block::bordered()
                .title(" keys ")
                .title_bottom(" Esc or ? closes "),
        )
        .render(rect, buf);
}

pub fn picker(app: &App, selected: usize, area: Rect, buf: &mut Buffer) {
    let lines: Vec<Line> = app
        .lessons
        .iter()
        .enumerate()
        .map(|(i, lesson)| {
            let line = Line::from(format!(" {:<16} {} ", lesson.id, lesson.title));
            if i == selected { line.reversed() } else { line }
        })
        .collect();
    let width = lines.iter().map(Line::width).max().unwrap_or(0) as u16 + 2;
    let rect = centered(area, width.max(40), lines.len() as u16 + 2);
    Clear.render(rect, buf);
    Paragraph::new(lines)
        .block(
            Block::bordered()
                .title(" lessons ")
                .title_bottom(" ↑↓ choose · Enter open · Esc close "),
        )
        .style(Style::new())
        .render(rect, buf);
}

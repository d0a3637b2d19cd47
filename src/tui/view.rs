//! Drawing: widgets that render from a shared reference to the [`App`] and change nothing.
//! The geometry comes from [`layout`](super::layout) and [`camera`](super::camera).

mod energy;
mod overlay;
mod pane;
pub mod plot;
pub mod reading;
mod trajectory;

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget, Wrap};

use super::app::{App, Overlay};
use super::layout::{MIN_SIZE, text_paragraph};
use crate::core::Integrator;
use crate::palette::{self, Role, Theme};
use crate::units::{decimals_within, ratio_within};
use reading::{Reading, fit};

pub use pane::{Pane, ReadoutLine, readout};

/// A method's colour on the app's theme.
pub fn color(theme: Theme, integrator: Integrator) -> Color {
    rgb(palette::swatch(integrator).on(theme))
}

/// The older half of a method's trail.
fn dim(theme: Theme, integrator: Integrator) -> Color {
    rgb(palette::swatch(integrator).faded(theme))
}

/// What `role` is drawn in on the app's theme.
pub fn ink(theme: Theme, role: Role) -> Color {
    rgb(palette::role(theme, role))
}

fn rgb([r, g, b]: [u8; 3]) -> Color {
    Color::Rgb(r, g, b)
}

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let screen = self.screen_in(area);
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
        let ranges = energy::energy_ranges(self);
        for &(lane, rect) in &screen.panes {
            let (energy_range, own_scale) = ranges[lane];
            Pane {
                app: self,
                lane,
                energy_range,
                own_scale,
            }
            .render(rect, buf);
        }
        if let Some(rect) = screen.text {
            lesson_text(self, rect, buf);
        }
        if let Some(error) = self.failed_read() {
            overlay::failed_read(self, error, screen.body, buf);
        }
        match self.overlay() {
            Some(Overlay::Help { scroll }) => overlay::help(self, scroll, area, buf),
            Some(Overlay::Text) => overlay::text(self, self.window_scroll(), screen.body, buf),
            Some(Overlay::Picker { selected }) => overlay::picker(self, selected, area, buf),
            Some(Overlay::Report) => overlay::report(self, screen.body, buf),
            None => {}
        }
    }
}

/// The header: what runs on the left, how it runs on the right. When the row is short how many
/// panes show gives way first, then the title, the help hint, the speed, the run state and the
/// badge: t, dt and ω·dt always stay, with fewer digits if they must (then ω·dt, then dt,
/// give way whole).
fn header(app: &App, area: Rect, buf: &mut Buffer) {
    let width = usize::from(area.width);
    let speed = match app.speed_doublings() {
        d if d >= 0 => format!("×{}", 1u32 << d),
        d => format!("×1/{}", 1u32 << -d),
    };
    let state = if app.paused() {
        // As wide as "running", so the header does not shift when the run pauses.
        Span::from(" ⏸ paused  ").fg(ink(app.theme(), Role::Paused))
    } else {
        Span::from(" ▶ running ").fg(ink(app.theme(), Role::Running))
    };
    let mut clock = vec![
        Reading {
            number: |t, width| decimals_within(t, 2, width),
            ..Reading::new("│ t = ", app.time(), " s ")
        },
        Reading::new("│ dt = ", app.dt(), " s"),
    ];
    if let Some((name, omega_dt)) = app.omega_dt() {
        clock.push(Reading {
            number: ratio_within,
            ..Reading::new(format!(" ({name} = "), omega_dt, ")")
        });
    }
    let clock = Span::from(format!("{} ", fit(&clock, width.saturating_sub(1))));
    let damping = app.critical_damping().map(|c| {
        let room = width.saturating_sub(clock.width());
        let reading = Reading::new("│ critical damping, c = ", c, " N·s/m ");
        Span::from(fit(&[reading], room)).fg(ink(app.theme(), Role::Accent))
    });
    let speed = Span::from(format!(
        "│ speed {speed}{} ",
        if app.throttled() { " (max)" } else { "" }
    ));
    let help = Span::from("│ ? help ").fg(ink(app.theme(), Role::Muted));
    let badge = Span::from(" ruch ").bold().reversed();
    let panes = app.method_set().shown(app.shown_lanes().len());
    let methods = Span::from(format!("│ {panes} "));
    // What may go, in the order it goes.
    let mut optional = [
        Some(badge),
        Some(state),
        Some(speed),
        Some(help),
        Some(methods),
    ];
    let kept = |optional: &[Option<Span<'static>>]| -> usize {
        optional.iter().flatten().map(Span::width).sum::<usize>()
            + usize::from(optional[1].is_some()) // the "│" before the state
            + clock.width()
            + damping.as_ref().map_or(0, Span::width)
    };
    let title = format!(" {} ", app.lesson().title);
    // The count of panes goes before the title would be cut.
    if kept(&optional) + Span::raw(&title).width() > width {
        optional[4] = None;
    }
    let mut drop = optional.len();
    while kept(&optional) > width && drop > 0 {
        drop -= 1;
        optional[drop] = None;
    }
    let room = width.saturating_sub(kept(&optional));
    let [badge, state, speed, help, methods] = optional;
    let title = truncated(&title, room);
    let left: Vec<Span> = [badge, Some(Span::from(title).bold()), Some(clock), damping]
        .into_iter()
        .flatten()
        .collect();
    let right: Vec<Span> = [
        methods,
        speed,
        Some(Span::from("│")).filter(|_| state.is_some()),
        state,
        help,
    ]
    .into_iter()
    .flatten()
    .collect();
    let (left, right) = (Line::from(left), Line::from(right));
    let [left_area, right_area] =
        Layout::horizontal([Constraint::Min(0), Constraint::Length(right.width() as u16)])
            .areas(area);
    left.render(left_area, buf);
    right.render(right_area, buf);
}

/// `text` cut to `width` cells, with an ellipsis where it was cut; empty if even that is too wide.
fn truncated(text: &str, width: usize) -> String {
    if Span::raw(text).width() <= width {
        return text.to_owned();
    }
    let mut cut = String::new();
    for c in text.chars() {
        if Span::raw(format!("{cut}{c}…")).width() > width {
            break;
        }
        cut.push(c);
    }
    if cut.is_empty() {
        cut
    } else {
        format!("{cut}…")
    }
}

/// The message of the last action, or the main keys: as many as fit, always ending with the help
/// and quit keys.
fn footer(app: &App) -> Line<'_> {
    if let Some(message) = app.message() {
        return Line::from(format!(" {message}")).fg(ink(app.theme(), Role::Accent));
    }
    let panes = format!("1-{} panes", app.panes().len());
    let turn = app.camera().is_rotated().then_some("←→↑↓ turn");
    let keys = turn.into_iter().chain([
        "space pause",
        ". step",
        "+/- dt",
        "]/[ speed",
        &panes,
        "s methods",
        "e log energy",
        "z fit",
        "f focus",
        "Tab lesson",
        "l lessons",
        "i text",
        "m markers",
    ]);
    let last = " · ? help · q quit";
    let room = (app.size().0 as usize).saturating_sub(last.chars().count() + 1);
    let mut text = String::new();
    for key in keys {
        let next = if text.is_empty() {
            key.to_owned()
        } else {
            format!("{text} · {key}")
        };
        if next.chars().count() > room {
            break;
        }
        text = next;
    }
    Line::from(format!(" {text}{last}")).fg(ink(app.theme(), Role::Muted))
}

fn lesson_text(app: &App, area: Rect, buf: &mut Buffer) {
    // The limit wraps the whole text once more: only worth it once the text is scrolled (and a
    // resize may have lowered the limit since).
    let scroll = match app.text_scroll() {
        0 => 0,
        n => n.min(app.text_scroll_limit()),
    };
    text_paragraph(&app.lesson_text())
        .block(
            Block::bordered()
                .title(format!(" {} ", app.lesson().id))
                .title_bottom(Line::from(" i hide · PgUp/PgDn ").right_aligned())
                .border_style(Style::new().fg(ink(app.theme(), Role::Muted))),
        )
        .scroll((scroll, 0))
        .render(area, buf);
}

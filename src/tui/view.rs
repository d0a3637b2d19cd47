//! Drawing: the screen's layout, the mapping between scene and canvas, and the widgets.
//! Everything renders from a shared reference to the [`App`].

mod overlay;
mod pane;

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Direction, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget, Wrap};

use super::app::{App, Overlay};
use crate::core::{Integrator, VerletStart};
use crate::lesson::{Lesson, View};
use crate::run::simulate;

pub use pane::{Pane, PaneRects};

/// Below this the screen shows only a request for more room.
pub const MIN_SIZE: (u16, u16) = (40, 12);
/// Lesson text is shown beside the panes from this width on.
const TEXT_MIN_WIDTH: u16 = 100;
/// Panes sit side by side while each gets at least this many columns.
const PANE_MIN_WIDTH: u16 = 28;
/// Work allowed for the reference run that fixes the canvas bounds.
const BOUNDS_BODY_STEPS: u64 = 2_000_000;

/// The colour of an integrator, the same in every pane and chart.
pub fn color(integrator: Integrator) -> Color {
    match integrator {
        Integrator::Euler => Color::Red,
        Integrator::EulerCromer => Color::Yellow,
        Integrator::Verlet(_) => Color::Green,
    }
}

/// A compact number for narrow readouts: 3 significant digits, 2 when scientific.
pub fn short(x: f64) -> String {
    let digits = if (1e-3..1e5).contains(&x.abs()) { 3 } else { 2 };
    crate::report::format::significant(x, digits)
}

/// The extent of a lesson's motion, from a Verlet run at the lesson's dt over its duration (and
/// the exact solution), so that every pane maps the scene the same way and Euler visibly leaves.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Bounds {
    pub min: [f64; 3],
    pub max: [f64; 3],
    /// Range of v_x, for the phase view.
    pub velocity: (f64, f64),
    /// Length of the time window of the x-t view.
    pub window: f64,
}

impl Bounds {
    fn include(&mut self, r: [f64; 3], v: [f64; 3]) {
        for ((lo, hi), x) in self.min.iter_mut().zip(&mut self.max).zip(r) {
            *lo = lo.min(x);
            *hi = hi.max(x);
        }
        self.velocity = (self.velocity.0.min(v[0]), self.velocity.1.max(v[0]));
    }

    fn center(&self) -> [f64; 3] {
        std::array::from_fn(|k| (self.min[k] + self.max[k]) / 2.0)
    }

    fn radius(&self) -> f64 {
        (0..3)
            .map(|k| (self.max[k] - self.min[k]).powi(2))
            .sum::<f64>()
            .sqrt()
            / 2.0
    }
}

pub fn bounds(lesson: &Lesson) -> Bounds {
    let mut sim = simulate(
        lesson,
        &[Integrator::Verlet(VerletStart::Taylor)],
        lesson.dt,
    );
    let mut b = Bounds {
        min: [f64::INFINITY; 3],
        max: [f64::NEG_INFINITY; 3],
        velocity: (f64::INFINITY, f64::NEG_INFINITY),
        // A few periods of the fastest mode, so the x-t view shows waves rather than a smear.
        window: sim.highest_frequency().map_or(lesson.duration, |w| {
            lesson.duration.min(8.0 * std::f64::consts::PI / w)
        }),
    };
    let bodies = sim.body_count();
    for body in 0..bodies {
        let (r, v) = sim.body(0, body);
        b.include(r, v);
    }
    let limit = 100.0 * (b.radius() + 1.0);
    let steps = lesson.steps().min(BOUNDS_BODY_STEPS / bodies as u64);
    let stride = (bodies / 64).max(1);
    for n in 1..=steps {
        sim.step();
        if sim.diverged_at(0).is_some() {
            break;
        }
        let t = n as f64 * lesson.dt;
        let mut wild = false;
        for body in (0..bodies).step_by(stride) {
            let (r, v) = sim.body(0, body);
            wild |= r.iter().any(|x| x.abs() > limit);
            if !wild {
                b.include(r, v);
            }
            if let Some((r, v)) = sim.exact(body, t) {
                b.include(r, v);
            }
        }
        if wild {
            break;
        }
    }
    b
}

/// A range widened by `pad` of its length on each side, and never empty.
fn padded((lo, hi): (f64, f64), pad: f64) -> [f64; 2] {
    let span = hi - lo;
    if span > 1e-12 * (lo.abs() + hi.abs()) && span > 0.0 {
        [lo - pad * span, hi + pad * span]
    } else {
        let half = 0.5 * lo.abs().max(1.0);
        [lo - half, hi + half]
    }
}

/// Widens one range so that a unit in x and a unit in y look the same length on a canvas of
/// `area` cells (a cell is about twice as tall as wide).
fn equal_aspect(x: [f64; 2], y: [f64; 2], area: Rect) -> ([f64; 2], [f64; 2]) {
    let (w, h) = (area.width.max(1) as f64, 2.0 * area.height.max(1) as f64);
    let (sx, sy) = ((x[1] - x[0]) / w, (y[1] - y[0]) / h);
    let widen = |r: [f64; 2], factor: f64| {
        let (c, half) = ((r[0] + r[1]) / 2.0, (r[1] - r[0]) / 2.0 * factor);
        [c - half, c + half]
    };
    if sx > sy {
        (x, widen(y, sx / sy))
    } else {
        (widen(x, sy / sx), y)
    }
}

/// Rotates a 3-D offset by yaw (about the vertical axis) and then pitch; returns screen x,
/// screen y and depth.
fn rotate(d: [f64; 3], (yaw, pitch): (f64, f64)) -> [f64; 3] {
    let (sy, cy) = yaw.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (x1, z1) = (d[0] * cy + d[2] * sy, -d[0] * sy + d[2] * cy);
    [x1, d[1] * cp - z1 * sp, d[1] * sp + z1 * cp]
}

fn rotate_back(s: [f64; 3], (yaw, pitch): (f64, f64)) -> [f64; 3] {
    let (sy, cy) = yaw.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (y, z1) = (s[1] * cp + s[2] * sp, -s[1] * sp + s[2] * cp);
    [s[0] * cy - z1 * sy, y, s[0] * sy + z1 * cy]
}

/// Where a state appears on the canvas, in the view's coordinates.
pub fn project(app: &App, r: [f64; 3], v: [f64; 3], t: f64) -> (f64, f64) {
    match app.lesson().view {
        View::Xy if app.lesson().dimensions == 3 => {
            let c = app.bounds.center();
            let s = rotate([r[0] - c[0], r[1] - c[1], r[2] - c[2]], app.rotation);
            (s[0], s[1])
        }
        View::Xy => (r[0], r[1]),
        View::Phase => (r[0], v[0]),
        View::Xt => (t, r[0]),
    }
}

/// The scene position under a canvas point, keeping what the view does not show from `body`.
pub fn unproject(app: &App, (x, y): (f64, f64), body: [f64; 3]) -> [f64; 3] {
    match app.lesson().view {
        View::Xy if app.lesson().dimensions == 3 => {
            let c = app.bounds.center();
            let depth = rotate(
                [body[0] - c[0], body[1] - c[1], body[2] - c[2]],
                app.rotation,
            )[2];
            let d = rotate_back([x, y, depth], app.rotation);
            [c[0] + d[0], c[1] + d[1], c[2] + d[2]]
        }
        View::Xy => [x, y, body[2]],
        View::Phase => [x, body[1], body[2]],
        View::Xt => [y, body[1], body[2]],
    }
}

/// The x and y bounds of a canvas of `area` cells.
pub fn canvas_bounds(app: &App, area: Rect) -> ([f64; 2], [f64; 2]) {
    let b = &app.bounds;
    match app.lesson().view {
        View::Xy if app.lesson().dimensions == 3 => {
            let r = b.radius().max(1e-9) * 1.1;
            equal_aspect([-r, r], [-r, r], area)
        }
        View::Xy => equal_aspect(
            padded((b.min[0], b.max[0]), 0.08),
            padded((b.min[1], b.max[1]), 0.08),
            area,
        ),
        View::Phase => (padded((b.min[0], b.max[0]), 0.08), padded(b.velocity, 0.08)),
        View::Xt => {
            let start = (app.time() - b.window).max(0.0);
            (
                [start, start + b.window],
                padded((b.min[0], b.max[0]), 0.08),
            )
        }
    }
}

/// Where everything goes on a screen of the app's size.
pub struct Screen {
    pub header: Rect,
    /// Everything between the header and the footer.
    pub body: Rect,
    pub footer: Rect,
    pub text: Option<Rect>,
    pub panes: Vec<(usize, Rect)>,
    pub too_small: bool,
}

impl Screen {
    pub fn layout(app: &App) -> Self {
        Self::of(app, Rect::new(0, 0, app.size.0, app.size.1))
    }

    pub fn of(app: &App, area: Rect) -> Self {
        let too_small = area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1;
        let [header, body, footer] = Layout::vertical([
            Constraint::Length(1),
            Constraint::Min(0),
            Constraint::Length(1),
        ])
        .areas(area);
        let (main, text) = if app.text && area.width >= TEXT_MIN_WIDTH {
            let width = (area.width / 4).clamp(32, 50);
            let [main, text] =
                Layout::horizontal([Constraint::Min(0), Constraint::Length(width)]).areas(body);
            (main, Some(text))
        } else {
            (body, None)
        };
        let lanes: Vec<usize> = (0..3).filter(|&lane| app.panes[lane]).collect();
        let direction = if main.width / lanes.len() as u16 >= PANE_MIN_WIDTH {
            Direction::Horizontal
        } else {
            Direction::Vertical
        };
        let rects = Layout::default()
            .direction(direction)
            .constraints(
                lanes
                    .iter()
                    .map(|_| Constraint::Ratio(1, lanes.len() as u32)),
            )
            .split(main);
        Self {
            header,
            body,
            footer,
            text,
            panes: lanes.into_iter().zip(rects.iter().copied()).collect(),
            too_small,
        }
    }

    /// The pane and the canvas point under a cell.
    pub fn canvas_point(&self, app: &App, column: u16, row: u16) -> Option<(usize, (f64, f64))> {
        self.panes
            .iter()
            .find_map(|&(lane, _)| Some((lane, self.canvas_point_in(app, lane, column, row)?)))
    }

    /// The canvas point under a cell of one lane's canvas.
    pub fn canvas_point_in(
        &self,
        app: &App,
        lane: usize,
        column: u16,
        row: u16,
    ) -> Option<(f64, f64)> {
        if self.too_small {
            return None;
        }
        let &(_, outer) = self.panes.iter().find(|(l, _)| *l == lane)?;
        let canvas = PaneRects::new(outer).canvas;
        if !canvas.contains(ratatui::layout::Position::new(column, row)) {
            return None;
        }
        let (x, y) = canvas_bounds(app, canvas);
        let fx = (column - canvas.x) as f64 + 0.5;
        let fy = (row - canvas.y) as f64 + 0.5;
        Some((
            x[0] + fx / canvas.width as f64 * (x[1] - x[0]),
            y[1] - fy / canvas.height as f64 * (y[1] - y[0]),
        ))
    }
}

/// The movable body drawn nearest to a cell of a lane's canvas, if one is within three cells.
pub fn nearest_body(
    app: &App,
    screen: &Screen,
    lane: usize,
    column: u16,
    row: u16,
) -> Option<usize> {
    let &(_, outer) = screen.panes.iter().find(|(l, _)| *l == lane)?;
    let canvas = PaneRects::new(outer).canvas;
    let (xb, yb) = canvas_bounds(app, canvas);
    let t = app.time();
    (0..app.sim.body_count())
        .filter(|&b| !app.sim.is_fixed(b))
        .map(|b| {
            let (r, v) = app.sim.body(lane, b);
            let (x, y) = project(app, r, v, t);
            let cx = (x - xb[0]) / (xb[1] - xb[0]) * canvas.width as f64 + canvas.x as f64;
            let cy = (yb[1] - y) / (yb[1] - yb[0]) * canvas.height as f64 + canvas.y as f64;
            let (dx, dy) = (cx - (column as f64 + 0.5), 2.0 * (cy - (row as f64 + 0.5)));
            (b, dx * dx + dy * dy)
        })
        .filter(|(_, d)| d.is_finite() && *d <= 36.0)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(b, _)| b)
}

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let screen = Screen::of(self, area);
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
            Some(Overlay::Help) => overlay::help(area, buf),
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
        None => Line::from(
            " space pause · . step · +/- dt · ]/[ speed · 1 2 3 panes · Tab lesson · l lessons · i text · m markers · q quit",
        )
        .dark_gray(),
    }
}

/// The lesson text panel, not yet scrolled.
fn lesson_paragraph(app: &App) -> Paragraph<'_> {
    let lesson = app.lesson();
    let text = reflow(if lesson.text.is_empty() {
        &lesson.summary
    } else {
        &lesson.text
    });
    Paragraph::new(text).wrap(Wrap { trim: false }).block(
        Block::bordered()
            .title(format!(" {} ", lesson.id))
            .title_bottom(Line::from(" i hide · PgUp/PgDn ").right_aligned())
            .border_style(Style::new().fg(Color::DarkGray)),
    )
}

/// How far the lesson text can scroll: its wrapped lines less the panel's height.
pub fn text_scroll_limit(app: &App) -> u16 {
    let Some(area) = Screen::layout(app).text else {
        return 0;
    };
    let inner = Block::bordered().inner(area);
    // line_count wraps at the width it is given and adds the block's borders.
    let lines = lesson_paragraph(app)
        .line_count(inner.width)
        .saturating_sub(2);
    lines
        .saturating_sub(inner.height as usize)
        .min(u16::MAX as usize) as u16
}

fn lesson_text(app: &App, area: Rect, buf: &mut Buffer) {
    // The limit wraps the whole text once more: only worth it once the text is scrolled (and a
    // resize may have lowered the limit since).
    let scroll = match app.text_scroll {
        0 => 0,
        n => n.min(text_scroll_limit(app)),
    };
    lesson_paragraph(app).scroll((scroll, 0)).render(area, buf);
}

/// Lesson text as written in TOML, with its soft line breaks joined so the panel can wrap it:
/// a blank line ends a paragraph, `•` starts a bullet, and a line indented by four spaces (an
/// equation) stays as it is.
fn reflow(text: &str) -> Vec<Line<'_>> {
    let mut lines: Vec<String> = Vec::new();
    let mut open = false;
    for raw in text.trim().lines() {
        let line = raw.trim_end();
        if line.is_empty() {
            lines.push(String::new());
            open = false;
        } else if line.starts_with("    ") {
            lines.push(line.to_owned());
            open = false;
        } else if open && !line.starts_with('•') {
            let last = lines.last_mut().expect("an open paragraph has a line");
            last.push(' ');
            last.push_str(line.trim_start());
        } else {
            lines.push(line.to_owned());
            open = true;
        }
    }
    lines.into_iter().map(Line::from).collect()
}

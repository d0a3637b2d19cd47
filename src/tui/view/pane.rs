//! One integrator's pane: the trajectory canvas, the energy chart and the readout.

use ratatui::buffer::Buffer;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::canvas::{Canvas, Context, Line as Segment, Points};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph, Widget};

use super::{color, dim};
use crate::tui::app::{App, Markers};
use crate::tui::history::LaneHistory;
use crate::tui::layout::PaneRects;
use crate::units::short;

/// Springs and bodies drawn at most, so that one frame stays cheap whatever the lesson.
const MAX_DRAWN: usize = 4096;
/// Trail segments drawn at most per pane: many trailed bodies get coarser trails.
const TRAIL_SEGMENTS: usize = 1024;
/// Points of the exact solution's curve.
const EXACT_POINTS: usize = 240;

/// One lane drawn from the app's state.
pub struct Pane<'a> {
    pub app: &'a App,
    pub lane: usize,
    /// The energy chart's y range, shared by every pane.
    pub energy_range: [f64; 2],
}

impl Widget for Pane<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        (&self).render(area, buf);
    }
}

impl Widget for &Pane<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let integrator = self.app.sim.method(self.lane);
        let tint = color(integrator);
        Block::bordered()
            .title(
                Line::from(format!(" {} ", integrator.label()))
                    .bold()
                    .fg(tint),
            )
            .border_style(Style::new().fg(tint))
            .render(area, buf);
        let rects = PaneRects::new(area);
        let history = &self.app.histories[self.lane];
        match self.app.sim.diverged_at(self.lane) {
            Some(step) => {
                let text = format!(
                    "overflowed at t = {} s",
                    short(self.app.sim.dt() * step as f64)
                );
                let [_, middle, _] = Layout::vertical([
                    Constraint::Fill(1),
                    Constraint::Length(1),
                    Constraint::Fill(1),
                ])
                .areas(rects.canvas.union(rects.chart));
                Paragraph::new(text)
                    .alignment(Alignment::Center)
                    .red()
                    .bold()
                    .render(middle, buf);
            }
            None => {
                self.canvas(rects.canvas, buf);
                if rects.chart.height > 0 {
                    self.chart(history, rects.chart, buf);
                }
            }
        }
        self.readout(history, rects.readout, buf);
    }
}

impl Pane<'_> {
    fn marker(&self) -> Marker {
        match self.app.markers {
            Markers::Braille => Marker::Braille,
            Markers::HalfBlock => Marker::HalfBlock,
            Markers::Ascii => Marker::Custom('.'),
        }
    }

    fn canvas(&self, area: Rect, buf: &mut Buffer) {
        let app = self.app;
        let camera = &app.camera;
        let (xb, yb) = camera.bounds(area, app.time());
        let integrator = app.sim.method(self.lane);
        let t = app.time();
        let ascii = app.markers == Markers::Ascii;
        Canvas::default()
            .marker(self.marker())
            .x_bounds(xb)
            .y_bounds(yb)
            .paint(|ctx| {
                if camera.is_spatial() {
                    self.springs(ctx);
                }
                if app.exact {
                    self.exact_curve(ctx, xb);
                }
                if app.trails {
                    self.trails(ctx, integrator);
                }
                if app.exact {
                    for body in self.exact_bodies() {
                        if let Some((r, v)) = app.sim.exact(body, t) {
                            let (x, y) = camera.project(r, v, t);
                            ctx.print(x, y, Span::from(if ascii { "o" } else { "○" }).white());
                        }
                    }
                }
                let (movable, fixed) = if ascii { ("*", "#") } else { ("●", "■") };
                for body in (0..app.sim.body_count()).take(MAX_DRAWN) {
                    let is_fixed = app.sim.is_fixed(body);
                    if is_fixed && !camera.is_spatial() {
                        continue;
                    }
                    let (r, v) = app.sim.body(self.lane, body);
                    let (x, y) = camera.project(r, v, t);
                    let (symbol, style) = if is_fixed {
                        (fixed, Style::new().white())
                    } else {
                        (movable, Style::new().fg(color(integrator)).bold())
                    };
                    ctx.print(x, y, Span::styled(symbol, style));
                }
                if let Some(grab) = app.grab {
                    let (x, y) = camera.project(grab.target, [0.0; 3], t);
                    ctx.print(x, y, Span::from("+").white().bold());
                }
            })
            .render(area, buf);
    }

    fn springs(&self, ctx: &mut Context) {
        let app = self.app;
        let t = app.time();
        let at = |body| {
            let (r, v) = app.sim.body(self.lane, body);
            app.camera.project(r, v, t)
        };
        for &(a, b) in app.sim.springs().iter().take(MAX_DRAWN) {
            let ((x1, y1), (x2, y2)) = (at(a), at(b));
            ctx.draw(&Segment {
                x1,
                y1,
                x2,
                y2,
                color: Color::DarkGray,
            });
        }
    }

    /// Movable bodies that have an exact path to draw (a handful at most).
    fn exact_bodies(&self) -> impl Iterator<Item = usize> + '_ {
        let sim = &self.app.sim;
        (0..sim.body_count()).filter(|&b| !sim.is_fixed(b)).take(8)
    }

    fn exact_curve(&self, ctx: &mut Context, xb: [f64; 2]) {
        let app = self.app;
        let (start, end) = match app.lesson().view {
            crate::lesson::View::Xt => (xb[0], xb[1]),
            _ => (0.0, app.lesson().duration.max(app.time())),
        };
        for body in self.exact_bodies() {
            let coords: Vec<(f64, f64)> = (0..=EXACT_POINTS)
                .filter_map(|k| {
                    let t = start + (end - start) * k as f64 / EXACT_POINTS as f64;
                    let (r, v) = app.sim.exact(body, t)?;
                    Some(app.camera.project(r, v, t))
                })
                .collect();
            ctx.draw(&Points {
                coords: &coords,
                color: Color::Gray,
            });
        }
    }

    /// Older points dim, recent points in full colour.
    fn trails(&self, ctx: &mut Context, integrator: crate::core::Integrator) {
        let app = self.app;
        let trail = &app.histories[self.lane].trail;
        let (tint, dim) = (color(integrator), dim(integrator));
        let half = trail.len() / 2;
        let stride = (trail.bodies.len() * trail.len())
            .div_ceil(TRAIL_SEGMENTS)
            .max(1);
        for k in 0..trail.bodies.len() {
            let points: Vec<(f64, f64)> = trail
                .of(k)
                .step_by(stride)
                .map(|p| app.camera.project(p.position, p.velocity, p.t))
                .collect();
            for (i, (&(x1, y1), &(x2, y2))) in points.iter().zip(&points[1..]).enumerate() {
                ctx.draw(&Segment {
                    x1,
                    y1,
                    x2,
                    y2,
                    color: if i * stride < half { dim } else { tint },
                });
            }
        }
    }

    fn chart(&self, history: &LaneHistory, area: Rect, buf: &mut Buffer) {
        let energy = &history.energy;
        let tint = color(self.app.sim.method(self.lane));
        let (t0, t1) = (energy.total.first().map_or(0.0, |p| p.0), energy.latest().t);
        let t1 = if t1 > t0 { t1 } else { t0 + self.app.sim.dt() };
        let e0 = energy.initial().conserved();
        let reference = [(t0, e0), (t1, e0)];
        let marker = self.marker();
        let line = |name: &'static str, data, color| {
            Dataset::default()
                .name(name)
                .marker(marker)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(color))
                .data(data)
        };
        let mut datasets = vec![
            line("E₀", &reference[..], Color::DarkGray),
            line("kinetic", &energy.kinetic, Color::Blue),
            line("potential", &energy.potential, Color::Magenta),
            line("total", &energy.total, tint),
        ];
        if self.app.is_damped() {
            datasets.push(line("total+dissipated", &energy.conserved, Color::White));
        }
        let [lo, hi] = self.energy_range;
        Chart::new(datasets)
            .x_axis(
                Axis::default()
                    .bounds([t0, t1])
                    .labels([short(t0), format!("{} s", short(t1))])
                    .dark_gray(),
            )
            .y_axis(
                Axis::default()
                    .bounds([lo, hi])
                    .labels([short(lo), short(hi)])
                    .dark_gray(),
            )
            .render(area, buf);
    }

    fn readout(&self, history: &LaneHistory, area: Rect, buf: &mut Buffer) {
        let energy = &history.energy;
        let label = if energy.is_relative() {
            "ΔE/E₀"
        } else {
            "ΔE/E*"
        };
        let diverged = self.app.sim.diverged_at(self.lane);
        let lines = match diverged {
            Some(step) => vec![
                Line::from(format!(
                    "overflowed at t = {} s",
                    short(self.app.sim.dt() * step as f64)
                ))
                .red()
                .bold(),
                Line::from(format!(
                    "worst {label} before: {}",
                    short(energy.worst_error())
                )),
            ],
            None => vec![
                Line::from(format!(
                    "{label} {} (max {})",
                    short(energy.error(energy.latest())),
                    short(energy.worst_error())
                )),
                match self.position_error() {
                    Some(error) => Line::from(format!("|r − r_exact| {}", short(error))),
                    None => Line::from(format!("E = {} J", short(energy.latest().conserved()))),
                },
            ],
        };
        Paragraph::new(lines).render(area, buf);
    }

    /// The largest distance of a body from its exact position now.
    fn position_error(&self) -> Option<f64> {
        let app = self.app;
        let t = app.time();
        self.exact_bodies()
            .map(|b| {
                let (exact, _) = app.sim.exact(b, t)?;
                let (r, _) = app.sim.body(self.lane, b);
                Some(
                    (0..3)
                        .map(|k| (r[k] - exact[k]).powi(2))
                        .sum::<f64>()
                        .sqrt(),
                )
            })
            .try_fold(None, |worst: Option<f64>, e| {
                e.map(|e| Some(worst.map_or(e, |w| w.max(e))))
            })
            .flatten()
    }
}

/// One y range for every energy chart, so drift compares at a glance; clipped to a few times the
/// scale of the initial energies so one exploding method does not flatten the others.
pub fn energy_range(app: &App) -> [f64; 2] {
    let initial = app.histories[0].energy.initial();
    let scale = [initial.kinetic, initial.potential, initial.total()]
        .iter()
        .fold(0.0_f64, |m, e| m.max(e.abs()));
    let scale = if scale > 0.0 { scale } else { 1.0 };
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for lane in app.shown_lanes() {
        let e = &app.histories[lane].energy;
        for series in [&e.kinetic, &e.potential, &e.total, &e.conserved] {
            for &(_, value) in series.iter() {
                lo = lo.min(value);
                hi = hi.max(value);
            }
        }
    }
    let e0 = initial.conserved();
    let [lo, hi] =
        crate::tui::camera::padded((lo.max(e0 - 4.0 * scale), hi.min(e0 + 4.0 * scale)), 0.05);
    [lo, hi]
}

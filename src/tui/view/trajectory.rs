//! One lane's trajectory canvas: the walls, the exact path, the springs, the trails and the
//! bodies (an arrow on the edge for a body off the view), with its axes named above and below.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::Span;
use ratatui::widgets::Widget;
use ratatui::widgets::canvas::{Canvas, Context, Line as Segment, Points};

use super::plot::{clip, label};
use super::{color, dim, ink};
use crate::core::Integrator;
use crate::lesson::View;
use crate::palette::Role;
use crate::simulation::Simulation;
use crate::tui::app::{App, Markers};
use crate::tui::camera::Bounds;
use crate::tui::layout::PaneRects;

/// Springs and bodies drawn at most, so that one frame stays cheap whatever the lesson.
const MAX_DRAWN: usize = 4096;
/// Trail segments drawn at most per pane: many trailed bodies get coarser trails.
const TRAIL_SEGMENTS: usize = 1024;
/// Points of the exact solution's curve.
const EXACT_POINTS: usize = 240;

/// One lane's canvas and its axis rows, drawn into the pane's [`PaneRects`].
pub struct Trajectory<'a> {
    pub app: &'a App,
    pub lane: usize,
}

/// Where a body that is off the canvas is drawn: on the edge, in its direction.
struct OffView {
    x: f64,
    y: f64,
    arrow: &'static str,
}

impl Trajectory<'_> {
    fn integrator(&self) -> Integrator {
        self.app.sim().method(self.lane)
    }

    fn marker(&self) -> Marker {
        match self.app.markers() {
            Markers::Braille => Marker::Braille,
            Markers::HalfBlock => Marker::HalfBlock,
            Markers::Ascii => Marker::Custom('.'),
        }
    }

    /// The trajectory; above it what is up and its range, below it the same for what is across.
    pub fn render(&self, rects: PaneRects, buf: &mut Buffer) {
        let drawing = rects.canvas;
        let app = self.app;
        let camera = app.camera();
        let t = app.time();
        let bounds = camera.bounds(drawing, t);
        let (xb, yb) = bounds;
        let integrator = self.integrator();
        let ascii = app.markers() == Markers::Ascii;
        // The exact path under everything, on a canvas of its own so that in ASCII it has its
        // own symbol (':'), apart from the trails ('.').
        if app.exact() {
            let marker = if ascii {
                Marker::Custom(':')
            } else {
                self.marker()
            };
            Canvas::default()
                .marker(marker)
                .x_bounds(xb)
                .y_bounds(yb)
                .paint(|ctx| self.exact_curve(ctx, xb))
                .render(drawing, buf);
        }
        Canvas::default()
            .marker(self.marker())
            .x_bounds(xb)
            .y_bounds(yb)
            .paint(|ctx| {
                self.walls(ctx, bounds);
                if camera.is_spatial() {
                    self.springs(ctx, bounds);
                }
                if app.trails() {
                    self.trails(ctx, integrator, bounds);
                }
                if app.exact() {
                    for body in exact_bodies(app.sim()) {
                        if let Some((r, v)) = app.sim().exact(body, t) {
                            let (x, y) = camera.project(r, v, t);
                            ctx.print(x, y, Span::from(if ascii { "o" } else { "○" }).reset());
                        }
                    }
                }
                let (movable, fixed) = if ascii { ("*", "#") } else { ("●", "■") };
                for body in (0..app.sim().body_count()).take(MAX_DRAWN) {
                    let is_fixed = app.sim().is_fixed(body);
                    if is_fixed && !camera.is_spatial() {
                        continue;
                    }
                    let (r, v) = app.sim().body(self.lane, body);
                    let (x, y) = camera.project(r, v, t);
                    let style = if is_fixed {
                        Style::new().fg(Color::Reset)
                    } else {
                        Style::new().fg(color(app.theme(), integrator)).bold()
                    };
                    match off_view((x, y), bounds, ascii) {
                        Some(edge) if !is_fixed => {
                            ctx.print(edge.x, edge.y, Span::styled(edge.arrow, style))
                        }
                        Some(_) => {}
                        None => ctx.print(
                            x,
                            y,
                            Span::styled(if is_fixed { fixed } else { movable }, style),
                        ),
                    }
                }
                if let Some(grab) = app.grab() {
                    let (x, y) = camera.project(grab.target, [0.0; 3], t);
                    ctx.print(x, y, Span::from("+").reset().bold());
                }
            })
            .render(drawing, buf);
        if rects.axis.height > 0 {
            self.axes(rects.label, rects.axis, bounds, buf);
        }
    }

    /// What is across and what is up on the canvas.
    fn axis_names(&self) -> (String, String) {
        let camera = self.app.camera();
        match camera.view() {
            View::Xy if camera.is_rotated() => {
                let (yaw, pitch) = camera.rotation();
                // Yaw turns x about the vertical y, then pitch tilts y towards the viewer.
                (
                    format!("x turned {:.0}° [m]", yaw.to_degrees()),
                    format!("y tilted {:.0}° [m]", pitch.to_degrees()),
                )
            }
            View::Xy => ("x [m]".to_owned(), "y [m]".to_owned()),
            View::Phase => ("x [m]".to_owned(), "v [m/s]".to_owned()),
            View::Xt => ("t [s]".to_owned(), "x [m]".to_owned()),
        }
    }

    /// Over the canvas, what is up and from where to where; under it, the ends of what is across
    /// with its name in the middle.
    fn axes(&self, over: Rect, row: Rect, (xb, yb): Bounds, buf: &mut Buffer) {
        let style = Style::new().fg(ink(self.app.theme(), Role::Muted));
        let (across, up) = self.axis_names();
        // Whole or not at all, so that no number is cut at the border: the range, then the name.
        let (low, high) = (label(yb[0]), label(yb[1]));
        let up = [
            format!("{up} {low} … {high}"),
            format!("{up} {low}…{high}"),
            up,
        ];
        buf.set_string(over.x, over.y, fitting(&up, over.width), style);
        let (left, right) = (label(xb[0]), label(xb[1]));
        let width = |s: &str| s.chars().count();
        let room = row.width as usize;
        if room > width(&left) + width(&right) + width(&across) + 2 {
            let middle = room.saturating_sub(width(&across)) / 2;
            buf.set_stringn(row.x, row.y, &left, room, style);
            buf.set_stringn(row.x + middle as u16, row.y, &across, room - middle, style);
            buf.set_stringn(
                row.right() - width(&right) as u16,
                row.y,
                &right,
                width(&right),
                style,
            );
        } else {
            let across = [format!("{left} {across}"), across];
            buf.set_string(row.x, row.y, fitting(&across, row.width), style);
        }
    }

    /// Each wall as the view sees it: in space the square of its plane about the point nearest
    /// the extent's centre, twice the extent wide (a line seen edge-on, as in 2-D); in the x-t
    /// and phase views, a wall across the first axis as a line at its position.
    fn walls(&self, ctx: &mut Context, (xb, yb): Bounds) {
        let app = self.app;
        let camera = app.camera();
        let t = app.time();
        let color = ink(app.theme(), Role::Muted);
        let mut line = |a, b| {
            if let Some(((x1, y1), (x2, y2))) = clip(a, b, xb, yb) {
                ctx.draw(&Segment {
                    x1,
                    y1,
                    x2,
                    y2,
                    color,
                });
            }
        };
        let extent = camera.extent();
        let centre = extent.center();
        let size = (0..3)
            .map(|k| (extent.max[k] - extent.min[k]).powi(2))
            .sum::<f64>()
            .sqrt()
            .max(1.0);
        for &(p, n) in app.sim().walls() {
            let across_x = n[1] == 0.0 && n[2] == 0.0;
            match camera.view() {
                View::Xt if across_x => line((xb[0], p[0]), (xb[1], p[0])),
                View::Phase if across_x => line((p[0], yb[0]), (p[0], yb[1])),
                View::Xt | View::Phase => {}
                View::Xy => {
                    let height: f64 = (0..3).map(|k| n[k] * (centre[k] - p[k])).sum();
                    let foot: [f64; 3] = std::array::from_fn(|k| centre[k] - n[k] * height);
                    let (u, w) = in_plane(n);
                    let corner = |a: f64, b: f64| {
                        let r = std::array::from_fn(|k| foot[k] + size * (a * u[k] + b * w[k]));
                        camera.project(r, [0.0; 3], t)
                    };
                    let corners = [
                        corner(-1.0, -1.0),
                        corner(1.0, -1.0),
                        corner(1.0, 1.0),
                        corner(-1.0, 1.0),
                    ];
                    for (i, &a) in corners.iter().enumerate() {
                        line(a, corners[(i + 1) % 4]);
                    }
                }
            }
        }
    }

    fn springs(&self, ctx: &mut Context, (xb, yb): Bounds) {
        let app = self.app;
        let t = app.time();
        let at = |body| {
            let (r, v) = app.sim().body(self.lane, body);
            app.camera().project(r, v, t)
        };
        for &(a, b) in app.sim().springs().iter().take(MAX_DRAWN) {
            if let Some(((x1, y1), (x2, y2))) = clip(at(a), at(b), xb, yb) {
                ctx.draw(&Segment {
                    x1,
                    y1,
                    x2,
                    y2,
                    color: ink(app.theme(), Role::Muted),
                });
            }
        }
    }

    fn exact_curve(&self, ctx: &mut Context, xb: [f64; 2]) {
        let app = self.app;
        let (start, end) = match app.camera().view() {
            View::Xt => (xb[0], xb[1]),
            _ => (0.0, app.lesson().duration.max(app.time())),
        };
        for body in exact_bodies(app.sim()) {
            let coords: Vec<(f64, f64)> = (0..=EXACT_POINTS)
                .filter_map(|k| {
                    let t = start + (end - start) * k as f64 / EXACT_POINTS as f64;
                    let (r, v) = app.sim().exact(body, t)?;
                    Some(app.camera().project(r, v, t))
                })
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            ctx.draw(&Points {
                coords: &coords,
                color: ink(app.theme(), Role::Muted),
            });
        }
    }

    /// Older points dim, recent points in full colour.
    fn trails(&self, ctx: &mut Context, integrator: Integrator, (xb, yb): Bounds) {
        let app = self.app;
        let trail = &app.histories()[self.lane].trail;
        let theme = self.app.theme();
        let (tint, dim) = (color(theme, integrator), dim(theme, integrator));
        let half = trail.len() / 2;
        let stride = (trail.bodies.len() * trail.len())
            .div_ceil(TRAIL_SEGMENTS)
            .max(1);
        for k in 0..trail.bodies.len() {
            let points: Vec<(f64, f64)> = trail
                .of(k)
                .step_by(stride)
                .map(|p| app.camera().project(p.position, p.velocity, p.t))
                .collect();
            for (i, (&a, &b)) in points.iter().zip(&points[1..]).enumerate() {
                if let Some(((x1, y1), (x2, y2))) = clip(a, b, xb, yb) {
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
    }

    /// The movable bodies outside the view, and how far out the farthest is, in half-widths of
    /// the view from its centre.
    pub fn off_view(&self) -> Option<(usize, f64)> {
        let app = self.app;
        let canvas = app.screen().pane(self.lane)?.canvas;
        let (xb, yb) = app.camera().bounds(canvas, app.time());
        let (cx, cy) = ((xb[0] + xb[1]) / 2.0, (yb[0] + yb[1]) / 2.0);
        let (hx, hy) = ((xb[1] - xb[0]) / 2.0, (yb[1] - yb[0]) / 2.0);
        let t = app.time();
        let (count, farthest) = (0..app.sim().body_count())
            .filter(|&b| !app.sim().is_fixed(b))
            .map(|b| {
                let (r, v) = app.sim().body(self.lane, b);
                let (x, y) = app.camera().project(r, v, t);
                ((x - cx).abs() / hx).max((y - cy).abs() / hy)
            })
            // NaN (a body beyond any number) counts as out.
            .filter(|out| out.is_nan() || *out > 1.0)
            .fold((0, 0.0_f64), |(n, far), out| (n + 1, far.max(out)));
        (count > 0).then_some((count, farthest))
    }
}

/// Two unit directions in the plane of unit normal `n`, at right angles: the first across the
/// axis `n` leans on least, the second n × the first.
fn in_plane(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let least = (0..3)
        .min_by(|&i, &j| n[i].abs().total_cmp(&n[j].abs()))
        .unwrap_or(2);
    let mut axis = [0.0; 3];
    axis[least] = 1.0;
    let u = cross(n, axis);
    let length = u.iter().map(|x| x * x).sum::<f64>().sqrt();
    let u = u.map(|x| x / length);
    (u, cross(n, u))
}

/// The first of `texts` that fits in `width` cells, or nothing.
fn fitting(texts: &[String], width: u16) -> &str {
    texts
        .iter()
        .find(|text| Span::raw(text.as_str()).width() <= usize::from(width))
        .map_or("", String::as_str)
}

/// Movable bodies that have an exact path to draw (a handful at most).
pub fn exact_bodies(sim: &dyn Simulation) -> impl Iterator<Item = usize> + '_ {
    (0..sim.body_count()).filter(|&b| !sim.is_fixed(b)).take(8)
}

/// A point outside `bounds` moved onto the edge, towards it from the centre, with an arrow
/// that points where it went; `None` for a point inside.
fn off_view((x, y): (f64, f64), (xb, yb): Bounds, ascii: bool) -> Option<OffView> {
    let inside = (xb[0]..=xb[1]).contains(&x) && (yb[0]..=yb[1]).contains(&y);
    if inside {
        return None;
    }
    let (cx, cy) = ((xb[0] + xb[1]) / 2.0, (yb[0] + yb[1]) / 2.0);
    let (hx, hy) = ((xb[1] - xb[0]) / 2.0, (yb[1] - yb[0]) / 2.0);
    // NaN goes nowhere in particular: straight up.
    let (dx, dy) = if x.is_nan() || y.is_nan() {
        (0.0, 1.0)
    } else {
        (
            ((x - cx) / hx).clamp(-1e300, 1e300),
            ((y - cy) / hy).clamp(-1e300, 1e300),
        )
    };
    let scale = dx.abs().max(dy.abs()).max(1.0);
    let (ex, ey) = (dx / scale, dy / scale);
    let arrow = match (ex.abs() >= ey.abs(), ex > 0.0, ey > 0.0, ascii) {
        (true, true, _, false) => "▶",
        (true, false, _, false) => "◀",
        (false, _, true, false) => "▲",
        (false, _, false, false) => "▼",
        (true, true, _, true) => ">",
        (true, false, _, true) => "<",
        (false, _, true, true) => "^",
        (false, _, false, true) => "v",
    };
    // Just inside the edge, so that the canvas prints it.
    let inset = 0.999;
    Some(OffView {
        x: cx + ex * hx * inset,
        y: cy + ey * hy * inset,
        arrow,
    })
}

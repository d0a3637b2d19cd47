//! A plot with its axes: tick labels that sit on their values, axis titles with units, and a
//! legend that names every series by colour and by symbol, so that it reads without colour.
//!
//! Whatever the data (NaN, ±∞, 10³⁰⁸), the plot hands the canvas only finite segments already
//! clipped to its bounds: a frame costs work in proportion to its cells, never to its values.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;
use ratatui::widgets::canvas::{Canvas, Context, Line as Segment, Points};

use crate::palette::{Role, Theme};
use crate::tui::app::Markers;

/// Values beyond this are treated as this: the canvas's arithmetic stays finite.
const LARGEST: f64 = 1e300;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// A line through the points.
    Solid,
    /// A line of short dashes, for references such as E₀.
    Dashed,
    /// A line of dots.
    Dotted,
}

/// One curve.
pub struct Series<'a> {
    pub name: &'a str,
    /// The name where the legend is short of room.
    pub short: &'a str,
    /// Its symbol: the marker in ASCII mode, and its tag in the legend.
    pub symbol: char,
    pub color: Color,
    pub stroke: Stroke,
    pub points: &'a [(f64, f64)],
}

/// One axis: its range, its title (with the unit) and its labelled ticks.
pub struct Axis {
    pub title: String,
    pub bounds: [f64; 2],
    pub ticks: Vec<(f64, String)>,
}

impl Axis {
    /// An axis over `bounds` labelled at its two ends with `label`.
    pub fn ends(title: impl Into<String>, bounds: [f64; 2], label: impl Fn(f64) -> String) -> Self {
        let bounds = sane_bounds(bounds);
        Self {
            title: title.into(),
            ticks: bounds.iter().map(|&v| (v, label(v))).collect(),
            bounds,
        }
    }

    /// A log₁₀ axis over `bounds` (in decades), a tick labelled 1eK at every decade.
    pub fn decades(title: impl Into<String>, bounds: [f64; 2]) -> Self {
        let bounds = sane_bounds(bounds);
        let (lo, hi) = (bounds[0].ceil() as i64, bounds[1].floor() as i64);
        Self {
            title: title.into(),
            ticks: (lo..=hi.min(lo + 400))
                .map(|e| (e as f64, format!("1e{e}")))
                .collect(),
            bounds,
        }
    }
}

/// The plot.
pub struct Plot<'a> {
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series<'a>>,
    pub markers: Markers,
    /// The background the axes' colour is chosen for.
    pub theme: Theme,
}

impl Widget for Plot<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        if area.width < 8 || area.height < 4 {
            return;
        }
        let style = Style::new().fg(super::ink(self.theme, Role::Muted));
        let y_labels = self.y.ticks.iter().map(|(_, l)| width(l));
        let gutter = y_labels.chain([width(&self.y.title)]).max().unwrap_or(0) as u16 + 1;
        let gutter = gutter.min(area.width / 3);
        // Rows: the legend, the data, the x labels.
        let legend = Rect::new(area.x, area.y, area.width, 1);
        let data = Rect::new(
            area.x + gutter,
            area.y + 1,
            area.width - gutter,
            area.height - 2,
        );
        let labels_row = area.bottom() - 1;
        self.legend(legend, buf);
        // The y axis: its line, its title at the top, labels on their rows.
        for row in data.top()..data.bottom() {
            buf[(data.x - 1, row)].set_symbol("│").set_style(style);
        }
        buf[(data.x - 1, labels_row)]
            .set_symbol("└")
            .set_style(style);
        // A label on every row it has to itself, from the top down: with more decades than rows
        // some are skipped, never the top one (the largest value, the one a reader looks for).
        let mut rows: Vec<(u16, f64, &str)> = self
            .y
            .ticks
            .iter()
            .map(|(value, label)| {
                let row = data.y + cell(*value, self.y.bounds, data.height, true);
                (row, *value, label.as_str())
            })
            .collect();
        // Of the ticks that round to one row, the largest first.
        rows.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)));
        let mut last_row = None;
        for (row, _, label) in rows {
            if last_row.is_none_or(|last: u16| row - last >= 2) {
                put(buf, area.x, row, gutter - 1, label, style);
                last_row = Some(row);
            }
        }
        // The y title under the y labels, on the row of the x labels.
        put(buf, area.x, labels_row, gutter - 1, &self.y.title, style);
        // The x axis: its title in the middle, where it fits, then the labels centred on their
        // columns wherever they leave it room: an axis without its name cannot be read, one
        // without every label can.
        let mut taken: Vec<(u16, u16)> = Vec::new();
        let w = width(&self.x.title) as u16;
        let start = data.x + data.width.saturating_sub(w) / 2;
        if start + w <= data.right() {
            put(buf, start, labels_row, w, &self.x.title, style);
            taken.push((start, start + w));
        }
        for (value, label) in &self.x.ticks {
            let column = data.x + cell(*value, self.x.bounds, data.width, false);
            let w = width(label) as u16;
            let start = column
                .saturating_sub(w / 2)
                .clamp(data.x, data.right().saturating_sub(w));
            if taken.iter().all(|&(a, b)| start > b || start + w < a) {
                put(buf, start, labels_row, area.right() - start, label, style);
                taken.push((start, start + w));
            }
        }
        self.curves(data, buf);
    }
}

impl Plot<'_> {
    /// "* total  k kinetic  - E₀": each series' symbol in its colour, a space, then its name (its
    /// short name, or the symbol alone, where the row is narrow).
    fn legend(&self, area: Rect, buf: &mut Buffer) {
        let line = |name: for<'s> fn(&Series<'s>) -> &'s str, gap: &str| {
            Line::from(
                self.series
                    .iter()
                    .flat_map(|s| {
                        let name = name(s);
                        [
                            Span::styled(s.symbol.to_string(), Style::new().fg(s.color).bold()),
                            Span::from(if name.is_empty() {
                                gap.to_owned()
                            } else {
                                format!(" {name}{gap}")
                            }),
                        ]
                    })
                    .collect::<Vec<_>>(),
            )
        };
        let fits = |line: &Line| line.width() <= usize::from(area.width);
        let line = [
            line(|s| s.name, "  "),
            line(|s| s.short, " "),
            line(|_| "", " "),
        ]
        .into_iter()
        .find(fits)
        .unwrap_or_else(|| line(|_| "", ""));
        line.render(area, buf);
    }

    fn curves(&self, data: Rect, buf: &mut Buffer) {
        let (xb, yb) = (self.x.bounds, self.y.bounds);
        // One canvas per series: in ASCII mode each draws with its own symbol.
        for series in &self.series {
            let marker = match self.markers {
                Markers::Braille => Marker::Braille,
                Markers::HalfBlock => Marker::HalfBlock,
                Markers::Ascii => Marker::Custom(series.symbol),
            };
            Canvas::default()
                .marker(marker)
                .x_bounds(xb)
                .y_bounds(yb)
                .paint(|ctx| draw(ctx, series, xb, yb, (data.width, data.height)))
                .render(data, buf);
        }
        // Each series' symbol at its last point ties the curve to the legend without colour;
        // over every curve, and the first the legend names over the others where they meet (the
        // total's * over E₀'s -).
        Canvas::default()
            .x_bounds(xb)
            .y_bounds(yb)
            .paint(|ctx| {
                for series in self.series.iter().rev() {
                    let last = series
                        .points
                        .iter()
                        .rev()
                        .find(|p| p.0.is_finite() && p.1.is_finite());
                    if let Some(&(x, y)) = last
                        && (xb[0]..=xb[1]).contains(&x)
                        && (yb[0]..=yb[1]).contains(&y)
                    {
                        let symbol = series.symbol.to_string();
                        ctx.print(x, y, Span::styled(symbol, Style::new().fg(series.color)));
                    }
                }
            })
            .render(data, buf);
    }
}

fn draw(ctx: &mut Context, series: &Series, xb: [f64; 2], yb: [f64; 2], cells: (u16, u16)) {
    let finite: Vec<(f64, f64)> = series
        .points
        .iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|&(x, y)| (x.clamp(-LARGEST, LARGEST), y.clamp(-LARGEST, LARGEST)))
        .collect();
    // Screen lengths in dots of a Braille cell (2 across, 4 down), to space dashes and dots.
    let per_dot = (
        (xb[1] - xb[0]) / (2.0 * f64::from(cells.0.max(1))),
        (yb[1] - yb[0]) / (4.0 * f64::from(cells.1.max(1))),
    );
    let columns = 2 * usize::from(cells.0.max(1));
    let turns = turns(&finite);
    if turns > columns / 4 {
        // An oscillation faster than eight columns of dots a period would zigzag into noise;
        // its lowest and highest value over about a period at a time draw it as the band it is.
        let (lower, upper) = envelope(&finite, xb, (turns / 2).min(columns));
        polyline(ctx, series, &lower, per_dot, xb, yb);
        polyline(ctx, series, &upper, per_dot, xb, yb);
    } else {
        polyline(ctx, series, &finite, per_dot, xb, yb);
    }
}

/// The segments through `points` in the series' stroke, clipped to the bounds.
fn polyline(
    ctx: &mut Context,
    series: &Series,
    points: &[(f64, f64)],
    per_dot: (f64, f64),
    xb: [f64; 2],
    yb: [f64; 2],
) {
    for pair in points.windows(2) {
        let Some((a, b)) = clip(pair[0], pair[1], xb, yb) else {
            continue;
        };
        let dots = ((b.0 - a.0) / per_dot.0)
            .abs()
            .max(((b.1 - a.1) / per_dot.1).abs());
        let at = |f: f64| (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f);
        match series.stroke {
            Stroke::Solid => ctx.draw(&Segment::new(a.0, a.1, b.0, b.1, series.color)),
            Stroke::Dashed => {
                // Dashes of four dots with gaps of four.
                let pieces = ((dots / 4.0).ceil() as usize).clamp(1, 1024);
                for k in (0..pieces).step_by(2) {
                    let (p, q) = (
                        at(k as f64 / pieces as f64),
                        at((k + 1) as f64 / pieces as f64),
                    );
                    ctx.draw(&Segment::new(p.0, p.1, q.0, q.1, series.color));
                }
            }
            Stroke::Dotted => {
                // A dot every third dot.
                let count = ((dots / 3.0).ceil() as usize).clamp(1, 1024);
                let coords: Vec<(f64, f64)> =
                    (0..count).map(|k| at(k as f64 / count as f64)).collect();
                ctx.draw(&Points {
                    coords: &coords,
                    color: series.color,
                });
            }
        }
    }
}

/// How many times the curve through `points` turns from rising to falling or back.
fn turns(points: &[(f64, f64)]) -> usize {
    let slopes: Vec<f64> = points
        .windows(2)
        .map(|w| w[1].1 - w[0].1)
        .filter(|&dy| dy != 0.0)
        .collect();
    slopes
        .windows(2)
        .filter(|s| s[0].signum() != s[1].signum())
        .count()
}

/// Points of a curve, (x, y).
type Curve = Vec<(f64, f64)>;

/// The lowest and the highest value of `points` in each of `columns` equal columns of `xb`, at
/// the column's middle (columns without a point are skipped).
fn envelope(points: &[(f64, f64)], xb: [f64; 2], columns: usize) -> (Curve, Curve) {
    let width = (xb[1] - xb[0]) / columns as f64;
    let mut bands: Vec<Option<(f64, f64)>> = vec![None; columns];
    for &(x, y) in points {
        let column = ((x - xb[0]) / width).floor();
        if !(0.0..columns as f64).contains(&column) {
            continue;
        }
        let band = &mut bands[column as usize];
        *band = Some(band.map_or((y, y), |(lo, hi)| (lo.min(y), hi.max(y))));
    }
    bands
        .iter()
        .enumerate()
        .filter_map(|(column, band)| {
            let x = xb[0] + (column as f64 + 0.5) * width;
            band.map(|(lo, hi)| ((x, lo), (x, hi)))
        })
        .unzip()
}

/// The part of the segment a–b inside the box (Liang–Barsky), if any; finite inputs only.
pub fn clip(
    a: (f64, f64),
    b: (f64, f64),
    xb: [f64; 2],
    yb: [f64; 2],
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    if !(dx.is_finite() && dy.is_finite()) {
        return None;
    }
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - xb[0]),
        (dx, xb[1] - a.0),
        (-dy, a.1 - yb[0]),
        (dy, yb[1] - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 <= t1).then_some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Finite bounds, low below high, with a span that itself is finite.
pub fn sane_bounds([lo, hi]: [f64; 2]) -> [f64; 2] {
    let (lo, hi) = (lo.clamp(-LARGEST, LARGEST), hi.clamp(-LARGEST, LARGEST));
    match (lo.is_finite() && hi.is_finite(), lo < hi) {
        (true, true) => [lo, hi],
        (true, false) => [lo - 0.5 * lo.abs().max(1.0), lo + 0.5 * lo.abs().max(1.0)],
        (false, _) => [0.0, 1.0],
    }
}

/// A tick label: three significant digits, or a one-digit mantissa where that would be long.
pub fn label(x: f64) -> String {
    let text = crate::units::short(x);
    if text.chars().count() > 6 {
        format!("{x:.0e}")
    } else {
        text
    }
}

/// The cell offset of `value` along an axis of `cells` cells (rows count from the top).
pub fn cell(value: f64, [lo, hi]: [f64; 2], cells: u16, from_top: bool) -> u16 {
    let fraction = ((value - lo) / (hi - lo)).clamp(0.0, 1.0);
    let fraction = if from_top { 1.0 - fraction } else { fraction };
    let last = f64::from(cells.saturating_sub(1));
    (fraction * last).round() as u16
}

fn width(text: &str) -> usize {
    Span::raw(text).width()
}

/// Writes `text` from (x, y), at most `max` cells of it.
fn put(buf: &mut Buffer, x: u16, y: u16, max: u16, text: &str, style: Style) {
    buf.set_stringn(x, y, text, max as usize, style);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_what_is_inside() {
        let b = [0.0, 1.0];
        assert_eq!(
            clip((0.2, 0.2), (0.8, 0.8), b, b),
            Some(((0.2, 0.2), (0.8, 0.8)))
        );
        let ((x1, y1), (x2, y2)) = clip((-1.0, 0.5), (2.0, 0.5), b, b).unwrap();
        assert_eq!((x1, y1, x2, y2), (0.0, 0.5, 1.0, 0.5));
        assert_eq!(clip((2.0, 2.0), (3.0, 3.0), b, b), None);
        assert_eq!(
            clip((0.0, 0.0), (1e308, -1e308), b, b).map(|s| s.0),
            Some((0.0, 0.0))
        );
    }

    /// A fast oscillation between 0 and 1, many points a column: its band's edges are drawn,
    /// in every column, and nothing between them (zigzags there read as noise).
    #[test]
    fn a_dense_oscillation_draws_as_a_band() {
        let points: Vec<(f64, f64)> = (0..256).map(|i| (i as f64, (i % 2) as f64)).collect();
        let plot = Plot {
            x: Axis::ends("t", [0.0, 255.0], label),
            y: Axis::ends("E", [-0.1, 1.1], label),
            series: vec![Series {
                name: "kinetic",
                short: "kin",
                symbol: 'k',
                color: Color::Reset,
                stroke: Stroke::Dotted,
                points: &points,
            }],
            markers: Markers::Braille,
            theme: Theme::Dark,
        };
        let area = Rect::new(0, 0, 30, 10);
        let mut buf = Buffer::empty(area);
        plot.render(area, &mut buf);
        let blank = |x: u16, y: u16| buf[(x, y)].symbol() == " ";
        // The data rows are 1..=8, right of the gutter's axis line.
        let gutter = (0..area.width)
            .find(|&x| buf[(x, 4)].symbol() == "│")
            .unwrap();
        for x in gutter + 1..area.width - 1 {
            assert!(!blank(x, 1) && !blank(x, 8), "edges at column {x}");
            for y in 3..7 {
                assert!(blank(x, y), "nothing inside the band at ({x}, {y})");
            }
        }
    }

    #[test]
    fn bounds_are_always_usable() {
        for bounds in [
            [f64::NAN, 1.0],
            [0.0, f64::INFINITY],
            [1.0, 1.0],
            [2.0, -2.0],
            [-1e308, 1e308],
        ] {
            let [lo, hi] = sane_bounds(bounds);
            assert!(lo.is_finite() && hi.is_finite() && lo < hi && (hi - lo).is_finite());
        }
    }
}

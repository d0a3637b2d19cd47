//! Where everything goes on the screen, for a given terminal size: rectangles, hit tests and the
//! lesson text's wrapping. Pure geometry: nothing here knows the app.

use ratatui::layout::{Constraint, Direction, Layout, Position, Rect};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph, Wrap};

/// Below this the screen shows only a request for more room.
pub const MIN_SIZE: (u16, u16) = (40, 12);
/// Lesson text is shown beside the panes from this width on.
const TEXT_MIN_WIDTH: u16 = 100;
/// Panes sit side by side while each gets at least this many columns.
const PANE_MIN_WIDTH: u16 = 24;

/// The screen's rectangles.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Screen {
    pub header: Rect,
    /// Everything between the header and the footer.
    pub body: Rect,
    pub footer: Rect,
    pub text: Option<Rect>,
    /// The visible lanes and their panes, in lane order.
    pub panes: Vec<(usize, Rect)>,
    pub too_small: bool,
}

impl Screen {
    /// The layout of `area` with the lesson text wanted or not, panes for `lanes`, and the pane
    /// of `focus` large if one is focused.
    pub fn new(area: Rect, text: bool, lanes: &[usize], focus: Option<usize>) -> Self {
        let too_small = area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1;
        let [header, body, footer] = Layout::vertical([
            Constraint::Length(1),
            Constraint::Min(0),
            Constraint::Length(1),
        ])
        .areas(area);
        let (main, text) = if text && has_room_for_text(area.width, lanes.len()) {
            let width = text_width(area.width);
            let [main, text] =
                Layout::horizontal([Constraint::Min(0), Constraint::Length(width)]).areas(body);
            (main, Some(text))
        } else {
            (body, None)
        };
        let panes = match focus.filter(|f| lanes.contains(f) && lanes.len() > 1) {
            Some(focused) => {
                // The focused pane takes two thirds; the others share the rest, one above another.
                let [large, small] =
                    Layout::horizontal([Constraint::Ratio(2, 3), Constraint::Ratio(1, 3)])
                        .areas(main);
                let others: Vec<usize> = lanes.iter().copied().filter(|&l| l != focused).collect();
                let mut panes: Vec<(usize, Rect)> = others
                    .iter()
                    .copied()
                    .zip(
                        split(small, others.len(), Direction::Vertical)
                            .iter()
                            .copied(),
                    )
                    .collect();
                panes.push((focused, large));
                panes.sort_by_key(|(lane, _)| *lane);
                panes
            }
            None => lanes.iter().copied().zip(grid(main, lanes.len())).collect(),
        };
        Self {
            header,
            body,
            footer,
            text,
            panes,
            too_small,
        }
    }

    /// The parts of a lane's pane, if it is shown.
    pub fn pane(&self, lane: usize) -> Option<PaneRects> {
        let &(_, outer) = self.panes.iter().find(|(l, _)| *l == lane)?;
        Some(PaneRects::new(outer))
    }

    /// The lane whose canvas holds a cell, and that canvas; nothing on a screen too small to draw.
    pub fn canvas_at(&self, column: u16, row: u16) -> Option<(usize, Rect)> {
        self.panes
            .iter()
            .map(|&(lane, _)| (lane, self.pane(lane)))
            .find_map(|(lane, pane)| {
                let canvas = self.canvas_holding(pane?.canvas, column, row)?;
                Some((lane, canvas))
            })
    }

    /// A lane's canvas, if it holds the cell.
    pub fn canvas_of(&self, lane: usize, column: u16, row: u16) -> Option<Rect> {
        self.canvas_holding(self.pane(lane)?.canvas, column, row)
    }

    fn canvas_holding(&self, canvas: Rect, column: u16, row: u16) -> Option<Rect> {
        (!self.too_small && canvas.contains(Position::new(column, row))).then_some(canvas)
    }
}

/// Whether a terminal this wide shows the lesson text beside `lanes` panes (else in a window):
/// only where the panes keep room to sit side by side.
pub fn has_room_for_text(width: u16, lanes: usize) -> bool {
    width >= TEXT_MIN_WIDTH
        && width.saturating_sub(text_width(width)) >= lanes as u16 * PANE_MIN_WIDTH
}

fn text_width(width: u16) -> u16 {
    (width / 4).clamp(32, 50)
}

/// `count` panes in as few rows as keep [`PANE_MIN_WIDTH`] columns each, as evenly filled as
/// they can be (four panes at 80 columns: two above two, not three above one; five: three above
/// two), the rows of equal height: side by side when they fit, stacked on the narrowest
/// terminals, a grid between.
fn grid(area: Rect, count: usize) -> Vec<Rect> {
    let count = count.max(1);
    let fit = usize::from(area.width / PANE_MIN_WIDTH).clamp(1, count);
    let rows = count.div_ceil(fit);
    let across = count.div_ceil(rows);
    split(area, rows, Direction::Vertical)
        .iter()
        .enumerate()
        .flat_map(|(row, &strip)| {
            let here = across.min(count - row * across);
            split(strip, here, Direction::Horizontal).to_vec()
        })
        .collect()
}

/// `count` equal parts of `area` along `direction`.
fn split(area: Rect, count: usize, direction: Direction) -> std::rc::Rc<[Rect]> {
    Layout::default()
        .direction(direction)
        .constraints((0..count).map(|_| Constraint::Ratio(1, count.max(1) as u32)))
        .split(area)
}

/// The areas inside a pane's border.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PaneRects {
    /// The row above the canvas that names what is up and its range (empty when there is no room).
    pub label: Rect,
    /// Where the trajectory is drawn.
    pub canvas: Rect,
    /// The row under the canvas that names its axes (empty when there is no room).
    pub axis: Rect,
    pub chart: Rect,
    pub readout: Rect,
}

/// A pane shows its energy plot from this inner height on (an 80×24 terminal has 20): the plot
/// takes two fifths, and draws nothing in fewer than four rows.
const CHART_MIN_HEIGHT: u16 = 10;

impl PaneRects {
    /// Whether the pane has room for its energy plot.
    pub fn has_chart(&self) -> bool {
        self.chart.height > 0
    }

    pub fn new(outer: Rect) -> Self {
        let inner = Block::bordered().inner(outer);
        let chart_height = if inner.height >= CHART_MIN_HEIGHT {
            inner.height * 2 / 5
        } else {
            0
        };
        let axis_height = u16::from(inner.height.saturating_sub(chart_height + 2) >= 5);
        let [label, canvas, axis, chart, readout] = Layout::vertical([
            Constraint::Length(axis_height),
            Constraint::Min(1),
            Constraint::Length(axis_height),
            Constraint::Length(chart_height),
            Constraint::Length(2),
        ])
        .areas(inner);
        Self {
            label,
            canvas,
            axis,
            chart,
            readout,
        }
    }
}

/// Lesson text as written in TOML, with its soft line breaks joined so the panel can wrap it:
/// a blank line ends a paragraph, `•` starts a bullet, and a line indented by four spaces (an
/// equation) stays as it is.
pub fn reflow(text: &str) -> Vec<Line<'_>> {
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

/// The lesson text as the panel wraps it; the view adds the panel's border and title.
pub fn text_paragraph(text: &str) -> Paragraph<'_> {
    Paragraph::new(reflow(text)).wrap(Wrap { trim: false })
}

/// How far a text can scroll in a bordered panel of `area`: its wrapped lines less the panel's
/// inner height.
pub fn scroll_limit(text: &str, area: Rect) -> u16 {
    let inner = Block::bordered().inner(area);
    let lines = text_paragraph(text).line_count(inner.width);
    lines
        .saturating_sub(inner.height as usize)
        .min(u16::MAX as usize) as u16
}

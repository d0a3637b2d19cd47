//! One integrator's pane: its border, the trajectory, the energy plot and the readout.

use ratatui::buffer::Buffer;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::{Style, Stylize};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph, Widget};

use super::energy::EnergyPlot;
use super::reading::{Reading, fit};
use super::trajectory::{Trajectory, exact_bodies};
use super::{color, ink};
use crate::palette::Role;
use crate::tui::app::App;
use crate::tui::layout::PaneRects;

/// One lane drawn from the app's state.
pub struct Pane<'a> {
    pub app: &'a App,
    pub lane: usize,
    /// The energy plot's y range: shared with the other panes unless `own_scale`.
    pub energy_range: [f64; 2],
    /// This pane's energies left the shared range: it has a scale of its own.
    pub own_scale: bool,
}

impl Widget for Pane<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let integrator = self.app.sim().method(self.lane);
        let tint = color(self.app.theme(), integrator);
        let rects = PaneRects::new(area);
        Block::bordered()
            .title(
                Line::from(format!(" {} ", integrator.label()))
                    .bold()
                    .fg(tint),
            )
            .border_style(Style::new().fg(tint))
            .render(area, buf);
        let history = &self.app.histories()[self.lane];
        match self.app.sim().diverged_at(self.lane) {
            Some(step) => {
                let [_, middle, _] = Layout::vertical([
                    Constraint::Fill(1),
                    Constraint::Length(1),
                    Constraint::Fill(1),
                ])
                .areas(rects.canvas.union(rects.chart));
                let text = fit(&[overflow(self.app, step)], middle.width.into());
                Paragraph::new(text)
                    .alignment(Alignment::Center)
                    .fg(ink(self.app.theme(), Role::Alarm))
                    .bold()
                    .render(middle, buf);
            }
            None => {
                self.trajectory().render(rects, buf);
                if rects.has_chart() {
                    EnergyPlot {
                        app: self.app,
                        lane: self.lane,
                        history,
                        range: self.energy_range,
                        own_scale: self.own_scale,
                    }
                    .render(rects.chart, buf);
                }
            }
        }
        let width = rects.readout.width.into();
        let lines: Vec<Line> = readout(self.app, self.lane)
            .into_iter()
            .map(|line| Line::from(fit(&line.readings, width)).style(line.style))
            .collect();
        Paragraph::new(lines).render(rects.readout, buf);
    }
}

impl Pane<'_> {
    fn trajectory(&self) -> Trajectory<'_> {
        Trajectory {
            app: self.app,
            lane: self.lane,
        }
    }
}

/// One row of a pane's readout: its readings, in the order they give way, and its style.
#[derive(Clone, Debug)]
pub struct ReadoutLine {
    pub readings: Vec<Reading>,
    pub style: Style,
}

fn overflow(app: &App, step: u64) -> Reading {
    Reading::new("overflowed at t = ", app.sim().dt() * step as f64, " s")
}

/// The two rows under a lane's pane: its energy drift and its largest, then what else there is
/// to say (the mouse's work, the impacts' losses, bodies off the view, the distance from the
/// exact path, or E).
pub fn readout(app: &App, lane: usize) -> [ReadoutLine; 2] {
    let energy = &app.histories()[lane].energy;
    let (label, largest) = if energy.is_relative() {
        ("ΔE/E₀ ", "max |ΔE/E₀| ")
    } else {
        ("ΔE/E* ", "max |ΔE/E*| ")
    };
    let plain = |readings| ReadoutLine {
        readings,
        style: Style::new(),
    };
    if let Some(step) = app.sim().diverged_at(lane) {
        return [
            ReadoutLine {
                readings: vec![overflow(app, step)],
                style: Style::new().fg(ink(app.theme(), Role::Alarm)).bold(),
            },
            plain(vec![Reading::new(largest, energy.worst_error(), "")]),
        ];
    }
    let first = plain(vec![
        Reading::signed(label, energy.drift(energy.latest()), ""),
        Reading::new(" |max| ", energy.worst_error(), ""),
    ]);
    let trajectory = Trajectory { app, lane };
    let second = match (trajectory.off_view(), position_error(app, lane)) {
        _ if energy.latest().external != 0.0 => plain(vec![Reading::new(
            "work by mouse ",
            energy.latest().external,
            " J",
        )]),
        // The impacts' share of the ledger, so that ΔE/E₀ above is the method's error alone.
        _ if energy.latest().impacts != 0.0 => plain(vec![Reading::new(
            "lost in impacts ",
            energy.latest().impacts,
            " J",
        )]),
        (Some((count, how_far)), _) => ReadoutLine {
            readings: vec![
                Reading::count(
                    "off view: ",
                    count,
                    if count == 1 { " body" } else { " bodies" },
                ),
                Reading::new(", ", how_far, "× edge distance"),
            ],
            style: Style::new().fg(color(app.theme(), app.sim().method(lane))),
        },
        (None, Some(error)) => plain(vec![Reading::new("|r − r_exact| ", error, " m")]),
        (None, None) => plain(vec![Reading::new(
            "E = ",
            energy.latest().conserved(),
            " J",
        )]),
    };
    [first, second]
}

/// The largest distance of a body of `lane` from its exact position now.
fn position_error(app: &App, lane: usize) -> Option<f64> {
    let t = app.time();
    exact_bodies(app.sim())
        .map(|b| {
            let (exact, _) = app.sim().exact(b, t)?;
            let (r, _) = app.sim().body(lane, b);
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

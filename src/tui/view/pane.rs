//! One integrator's pane: its border, the trajectory, the energy plot and the readout.

use ratatui::buffer::Buffer;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::{Style, Stylize};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph, Widget};

use super::color;
use super::energy::EnergyPlot;
use super::trajectory::{Trajectory, exact_bodies};
use crate::core::Integrator;
use crate::tui::app::App;
use crate::tui::history::LaneHistory;
use crate::tui::layout::PaneRects;
use crate::units::short;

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
        let tint = color(integrator);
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
                let text = format!(
                    "overflowed at t = {} s",
                    short(self.app.sim().dt() * step as f64)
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
        self.readout(history, rects.readout, buf);
    }
}

impl Pane<'_> {
    fn integrator(&self) -> Integrator {
        self.app.sim().method(self.lane)
    }

    fn trajectory(&self) -> Trajectory<'_> {
        Trajectory {
            app: self.app,
            lane: self.lane,
        }
    }

    fn readout(&self, history: &LaneHistory, area: Rect, buf: &mut Buffer) {
        let energy = &history.energy;
        let label = if energy.is_relative() {
            "ΔE/E₀"
        } else {
            "ΔE/E*"
        };
        let diverged = self.app.sim().diverged_at(self.lane);
        let lines = match diverged {
            Some(step) => vec![
                Line::from(format!(
                    "overflowed at t = {} s",
                    short(self.app.sim().dt() * step as f64)
                ))
                .red()
                .bold(),
                // Short, so that a narrow pane does not cut the number (1.1e298 into 1.1e2).
                Line::from(format!("max {label} {}", short(energy.worst_error()))),
            ],
            None => vec![
                Line::from(format!(
                    "{label} {} max {}",
                    short(energy.error(energy.latest())),
                    short(energy.worst_error())
                )),
                match (self.trajectory().off_view(), self.position_error()) {
                    _ if energy.latest().external != 0.0 => Line::from(format!(
                        "work by mouse {} J",
                        short(energy.latest().external)
                    )),
                    (Some((count, how_far)), _) => {
                        Line::from(format!("off view: {count}, ×{}", short(how_far)))
                            .fg(color(self.integrator()))
                    }
                    (None, Some(error)) => Line::from(format!("|r − r_exact| {}", short(error))),
                    (None, None) => {
                        Line::from(format!("E = {} J", short(energy.latest().conserved())))
                    }
                },
            ],
        };
        Paragraph::new(lines).render(area, buf);
    }

    /// The largest distance of a body from its exact position now.
    fn position_error(&self) -> Option<f64> {
        let app = self.app;
        let t = app.time();
        exact_bodies(app.sim())
            .map(|b| {
                let (exact, _) = app.sim().exact(b, t)?;
                let (r, _) = app.sim().body(self.lane, b);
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

//! A pane's energy plot: the energies against t, or with `e` the energy error on a log scale,
//! and the y ranges the panes share or keep to themselves.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::widgets::Widget;

use super::plot::{Axis, Plot, Series, Stroke, label};
use super::{color, ink};
use crate::palette::{
    CONSERVED_ENERGY, INITIAL_ENERGY, Ink, KINETIC_ENERGY, Mark, POTENTIAL_ENERGY, TOTAL_ENERGY,
};
use crate::tui::app::App;
use crate::tui::history::LaneHistory;

/// The smallest energy error the log plot shows: roundoff of a double.
const ERROR_FLOOR: f64 = 1e-16;

/// One lane's energy plot.
pub struct EnergyPlot<'a> {
    pub app: &'a App,
    pub lane: usize,
    pub history: &'a LaneHistory,
    /// The y range: shared with the other panes unless `own_scale`.
    pub range: [f64; 2],
    pub own_scale: bool,
}

impl Widget for EnergyPlot<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let energy = &self.history.energy;
        let theme = self.app.theme();
        let tint = color(theme, self.app.sim().method(self.lane));
        let paint = |mark: Mark| match mark.ink {
            Ink::Method => tint,
            Ink::Role(role) => ink(theme, role),
            Ink::Foreground => Color::Reset,
        };
        let (t0, t1) = (energy.total.first().map_or(0.0, |p| p.0), energy.latest().t);
        let t1 = if t1 > t0 {
            t1
        } else {
            t0 + self.app.sim().dt()
        };
        let x = Axis::ends("t [s]", [t0, t1], label);
        if self.app.log_energy() {
            let errors: Vec<(f64, f64)> = energy
                .conserved
                .iter()
                .map(|&(t, e)| (t, energy.error_of(e).max(ERROR_FLOOR).log10()))
                .collect();
            let label = if energy.is_relative() {
                "ΔE/E₀"
            } else {
                "ΔE/E*"
            };
            let name = format!("log₁₀|{label}|");
            Plot {
                x,
                y: Axis::decades("log₁₀", self.range),
                series: vec![Series {
                    name: &name,
                    short: &name,
                    symbol: TOTAL_ENERGY.symbol,
                    color: paint(TOTAL_ENERGY),
                    stroke: Stroke::Solid,
                    points: &errors,
                }],
                markers: self.app.markers(),
                theme,
            }
            .render(area, buf);
            return;
        }
        let e0 = energy.initial().conserved();
        let reference = [(t0, e0), (t1, e0)];
        let mut series = vec![
            Series {
                name: "total",
                short: "tot",
                symbol: TOTAL_ENERGY.symbol,
                color: paint(TOTAL_ENERGY),
                stroke: Stroke::Solid,
                points: &energy.total,
            },
            Series {
                name: "kinetic",
                short: "kin",
                symbol: KINETIC_ENERGY.symbol,
                color: paint(KINETIC_ENERGY),
                stroke: Stroke::Dotted,
                points: &energy.kinetic,
            },
            Series {
                name: "potential",
                short: "pot",
                symbol: POTENTIAL_ENERGY.symbol,
                color: paint(POTENTIAL_ENERGY),
                stroke: Stroke::Dotted,
                points: &energy.potential,
            },
        ];
        if self.app.is_damped() {
            series.push(Series {
                name: "total+dissipated",
                short: "diss",
                symbol: CONSERVED_ENERGY.symbol,
                color: paint(CONSERVED_ENERGY),
                stroke: Stroke::Solid,
                points: &energy.conserved,
            });
        }
        // E₀ last, dashed, so that total + dissipated shows through its gaps where they agree.
        series.push(Series {
            name: "E₀",
            short: "E₀",
            symbol: INITIAL_ENERGY.symbol,
            color: paint(INITIAL_ENERGY),
            stroke: Stroke::Dashed,
            points: &reference,
        });
        // A scale of its own is marked on the axis, so it is not read against the others.
        let title = if self.own_scale { "E [J]!" } else { "E [J]" };
        Plot {
            x,
            y: Axis::ends(title, self.range, label),
            series,
            markers: self.app.markers(),
            theme,
        }
        .render(area, buf);
    }
}

/// The energy plots' y ranges, by lane: panes whose energies span about the same range share
/// one, so drift compares at a glance; a pane whose energies run far beyond (Euler's growth) gets
/// a range of its own instead of flattening the others, and says so. In the log view every pane
/// shares one range of decades.
pub fn energy_ranges(app: &App) -> Vec<([f64; 2], bool)> {
    let lanes = app.shown_lanes();
    let mut ranges = vec![([0.0, 1.0], false); app.histories().len()];
    if app.log_energy() {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for &lane in &lanes {
            let e = &app.histories()[lane].energy;
            for &(_, c) in &e.conserved {
                let error = e.error_of(c).max(ERROR_FLOOR).log10();
                if error.is_finite() {
                    lo = lo.min(error);
                    hi = hi.max(error);
                }
            }
        }
        let decades = if lo.is_finite() {
            [lo.floor(), hi.ceil().max(lo.floor() + 1.0)]
        } else {
            [-16.0, 0.0]
        };
        for lane in lanes {
            ranges[lane] = (decades, false);
        }
        return ranges;
    }
    let own: Vec<(usize, [f64; 2])> = lanes
        .iter()
        .map(|&lane| (lane, data_range(app, lane)))
        .collect();
    let span = |r: &[f64; 2]| r[1] - r[0];
    let narrowest = own
        .iter()
        .map(|(_, r)| span(r))
        .filter(|s| *s > 0.0)
        .fold(f64::INFINITY, f64::min);
    // Within twice the narrowest span, panes share one range.
    let shares = |r: &[f64; 2]| span(r) <= 2.0 * narrowest || !narrowest.is_finite();
    let shared = own
        .iter()
        .filter(|(_, r)| shares(r))
        .fold(None, |acc: Option<[f64; 2]>, (_, r)| {
            Some(acc.map_or(*r, |a| [a[0].min(r[0]), a[1].max(r[1])]))
        });
    for (lane, r) in own {
        ranges[lane] = match shared {
            Some(s) if shares(&r) => (s, false),
            _ => (r, true),
        };
    }
    ranges
}

/// The range of every energy series of one lane, and E₀, padded a little.
fn data_range(app: &App, lane: usize) -> [f64; 2] {
    let e = &app.histories()[lane].energy;
    let e0 = e.initial().conserved();
    let (mut lo, mut hi) = (e0, e0);
    let damped = app.is_damped();
    for series in [&e.kinetic, &e.potential, &e.total]
        .into_iter()
        .chain(damped.then_some(&e.conserved))
    {
        for &(_, value) in series.iter().filter(|(_, v)| v.is_finite()) {
            lo = lo.min(value);
            hi = hi.max(value);
        }
    }
    crate::tui::camera::padded((lo, hi), 0.05)
}

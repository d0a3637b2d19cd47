//! The work-precision diagram as SVG: per lesson, time and force evaluations against error, and
//! error against dt, one line per integrator in the app's colours, the fitted orders in the legend;
//! the long runs' errors against t; the resonance curves.

use plotters::prelude::*;

use super::{LessonReport, LongReport, ResonanceReport, Row};
use crate::core::Integrator;

/// The legend of a chart's labelled series, in `corner`, on a white box.
fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    corner: SeriesLabelPosition,
) -> Result<(), Failure>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(corner)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// The method's print colour: the app's hue, dark enough for white paper.
fn colour(integrator: Integrator) -> RGBColor {
    let [r, g, b] = crate::palette::swatch(integrator).print;
    RGBColor(r, g, b)
}

type Failure = Box<dyn std::error::Error>;

/// A white SVG document `width` wide, a row `row_height` high for each report, drawn by `draw`.
fn document<R>(
    reports: &[R],
    (width, row_height): (u32, u32),
    mut draw: impl FnMut(
        &R,
        &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    ) -> Result<(), Failure>,
) -> Result<String, Failure> {
    let mut svg = String::new();
    {
        let height = row_height * reports.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        for (report, row) in reports.iter().zip(root.split_evenly((reports.len(), 1))) {
            draw(report, &row)?;
        }
        root.present()?;
    }
    Ok(svg)
}

/// The SVG document of the reports.
pub fn svg(reports: &[LessonReport]) -> Result<String, Failure> {
    document(reports, (1650, 380), |report, row| {
        let panels = row.split_evenly((1, 3));
        for (area, axes) in
            panels
                .iter()
                .zip([Axes::WorkPrecision, Axes::Evaluations, Axes::Convergence])
        {
            panel(area, report, axes)?;
        }
        Ok(())
    })
}

#[derive(Clone, Copy, PartialEq)]
enum Axes {
    /// x: position error, y: time.
    WorkPrecision,
    /// x: position error, y: force evaluations, the cost on any machine.
    Evaluations,
    /// x: dt, y: position error.
    Convergence,
}

fn point(report: &LessonReport, axes: Axes, row: &Row) -> Option<(f64, f64)> {
    let error = report.charted(row)?;
    Some(match axes {
        Axes::WorkPrecision => (error, row.seconds),
        Axes::Evaluations => (error, row.force_evaluations as f64),
        Axes::Convergence => (row.dt, error),
    })
}

/// A logarithmic range around values, at least one decade wide.
fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        return 1e-3..1.0;
    }
    let (lo, hi) = (lo / 2.0, hi * 2.0);
    if hi / lo < 10.0 {
        lo / 3.0..hi * 3.0
    } else {
        lo..hi
    }
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    report: &LessonReport,
    axes: Axes,
) -> Result<(), Failure>
where
    DB::ErrorType: 'static,
{
    let points: Vec<(&Row, (f64, f64))> = report
        .rows
        .iter()
        .filter_map(|r| Some((r, point(report, axes, r)?)))
        .collect();
    let x = range(points.iter().map(|(_, p)| p.0));
    let y = range(points.iter().map(|(_, p)| p.1));
    let exact: Vec<&str> = report
        .orders
        .iter()
        .filter(|o| o.exact_to_roundoff)
        .map(|o| o.integrator.label())
        .collect();
    let exact = if exact.is_empty() {
        String::new()
    } else {
        format!(" ({} exact to roundoff)", exact.join(", "))
    };
    let caption = match axes {
        Axes::WorkPrecision => format!("{}: time against position error{exact}", report.lesson),
        Axes::Evaluations => format!("{}: force evaluations against error", report.lesson),
        Axes::Convergence => format!("{}: position error against dt{exact}", report.lesson),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x.log_scale(), y.log_scale())?;
    let (x_desc, y_desc) = match axes {
        Axes::WorkPrecision => ("position error at the end", "time of the run (s)"),
        Axes::Evaluations => ("position error at the end", "force evaluations"),
        Axes::Convergence => ("dt (s)", "position error at the end"),
    };
    // Under the x axis, which has the room, whichever axis the errors are on.
    let x_desc = match report.off_chart() {
        Some(note) => format!("{x_desc}; {note}"),
        None => x_desc.to_owned(),
    };
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()?;
    for order in &report.orders {
        let integrator = order.integrator;
        let line: Vec<(f64, f64)> = points
            .iter()
            .filter(|(r, _)| r.integrator == integrator)
            .map(|(_, p)| *p)
            .collect();
        if line.is_empty() {
            continue;
        }
        let c = colour(integrator);
        let label = match (axes, order.order) {
            (Axes::Convergence, Some(p)) => format!("{} (order {p:.2})", integrator.label()),
            _ => integrator.label().to_owned(),
        };
        chart
            .draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart.draw_series(line.into_iter().map(|p| Circle::new(p, 3, c.filled())))?;
    }
    // The empty corner of each kind of plot: fast and inaccurate cannot both be small, and
    // neither can coarse and accurate.
    let corner = match axes {
        Axes::WorkPrecision | Axes::Evaluations => SeriesLabelPosition::LowerLeft,
        Axes::Convergence => SeriesLabelPosition::LowerRight,
    };
    legend(&mut chart, corner)
}

/// The long runs as SVG: per lesson, the energy error and the size of the phase error against t,
/// log-log, one line per method.
pub fn long_svg(reports: &[LongReport]) -> Result<String, Failure> {
    document(reports, (1100, 380), |report, row| {
        let energy = |s: &super::long::LongSample| s.energy_error;
        let phase = |s: &super::long::LongSample| s.phase_error.map(f64::abs);
        let what = "energy error, max |ΔE|/E₀ so far";
        // Without an exact solution there is no phase to plot: the energy takes the row.
        if report.samples.iter().any(|s| s.phase_error.is_some()) {
            let (left, right) = row.split_horizontally(550);
            long_panel(&left, report, what, &energy)?;
            long_panel(&right, report, "|phase error| (rad)", &phase)
        } else {
            long_panel(row, report, what, &energy)
        }
    })
}

fn long_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    report: &LongReport,
    what: &str,
    value: &dyn Fn(&super::long::LongSample) -> Option<f64>,
) -> Result<(), Failure>
where
    DB::ErrorType: 'static,
{
    let points = |integrator: Integrator| -> Vec<(f64, f64)> {
        report
            .samples
            .iter()
            .filter(|s| s.integrator == integrator && !s.overflowed)
            .filter_map(|s| Some((s.t, value(s).filter(|v| *v > 0.0)?)))
            .collect()
    };
    let all: Vec<(f64, f64)> = report
        .frequencies
        .iter()
        .flat_map(|f| points(f.integrator))
        .collect();
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{}: {what}", report.lesson), ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(
            range(all.iter().map(|p| p.0)).log_scale(),
            range(all.iter().map(|p| p.1)).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(what)
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()?;
    for f in &report.frequencies {
        let line = points(f.integrator);
        if line.is_empty() {
            continue;
        }
        let c = colour(f.integrator);
        chart
            .draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))?
            .label(f.integrator.label())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart.draw_series(line.into_iter().map(|p| Circle::new(p, 3, c.filled())))?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)
}

/// The resonance sweeps as SVG: per lesson, the steady amplitude against Ω, linear axes, the exact
/// curve in black and each method's runs in its colour, a cross at each measured peak and the
/// peaks, measured and predicted, in the legend.
pub fn resonance_svg(reports: &[ResonanceReport]) -> Result<String, Failure> {
    document(reports, (1100, 500), |report, row| {
        resonance_panel(row, report)
    })
}

fn resonance_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    report: &ResonanceReport,
) -> Result<(), Failure>
where
    DB::ErrorType: 'static,
{
    let (low, high) = report
        .points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            (l.min(p.drive_frequency), h.max(p.drive_frequency))
        });
    if !low.is_finite() || low >= high {
        return Err("no drive frequencies to draw".into());
    }
    let exact: Vec<(f64, f64)> = (0..=400)
        .map(|k| low + (high - low) * f64::from(k) / 400.0)
        .map(|w| (w, report.exact_amplitude(w)))
        .collect();
    let top = report
        .points
        .iter()
        .filter_map(|p| p.amplitude)
        .chain(exact.iter().map(|p| p.1))
        .fold(0.0, f64::max);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "{}: steady amplitude against the drive's angular frequency, dt = {} s",
                report.lesson,
                crate::units::number(report.dt)
            ),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(low..high, 0.0..top * 1.05)?;
    chart
        .configure_mesh()
        .x_desc("Ω (rad/s)")
        .y_desc("steady amplitude (m)")
        .draw()?;
    let peak = report
        .exact_peak
        .map_or_else(String::new, |w| format!(", peak {w:.5} rad/s"));
    chart
        .draw_series(LineSeries::new(exact, BLACK.stroke_width(2)))?
        .label(format!("exact |H(Ω)|·F₀/m{peak}"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    for p in &report.peaks {
        let line: Vec<(f64, f64)> = report
            .points
            .iter()
            .filter(|q| q.integrator == p.integrator)
            .filter_map(|q| Some((q.drive_frequency, q.amplitude?)))
            .collect();
        if line.is_empty() {
            continue;
        }
        let c = colour(p.integrator);
        let label = match (p.peak_frequency, p.predicted_frequency) {
            (Some(m), Some(t)) => format!(
                "{}: peak {m:.5} rad/s (predicted {t:.5})",
                p.integrator.label()
            ),
            (Some(m), None) => format!("{}: peak {m:.5} rad/s", p.integrator.label()),
            _ => format!("{}: no peak", p.integrator.label()),
        };
        chart
            .draw_series(LineSeries::new(line.clone(), c.stroke_width(2)))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart.draw_series(line.into_iter().map(|q| Circle::new(q, 2, c.filled())))?;
        if let (Some(w), Some(a)) = (p.peak_frequency, p.peak_amplitude) {
            chart.draw_series([Cross::new((w, a), 6, c.stroke_width(2))])?;
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)
}

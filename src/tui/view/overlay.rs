//! Windows over the panes: the key help, the lesson picker, the report, and a lesson file's
//! failed read.

use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Gauge, Paragraph, Widget, Wrap};

use super::plot::{Axis, Plot, Series, Stroke};

use super::ink;
use crate::lesson::LessonError;
use crate::palette::Role;
use crate::report::format::stable_dt_words;
use crate::tui::app::App;
use crate::tui::input::{self, HelpRow, Mode};
use crate::tui::layout::{scroll_limit, text_paragraph};
use crate::units::short;

fn centered(area: Rect, width: u16, height: u16) -> Rect {
    area.centered(
        Constraint::Length(width.min(area.width)),
        Constraint::Length(height.min(area.height)),
    )
}

/// The keys, from the bindings table, wrapped to the window; scrolled when the terminal is too
/// short for all of them.
pub fn help(app: &App, scroll: u16, area: Rect, buf: &mut Buffer) {
    let (accent, muted) = (
        ink(app.theme(), Role::Accent),
        ink(app.theme(), Role::Muted),
    );
    let lines: Vec<Line> = input::help(area.width, app.method_set().methods())
        .into_iter()
        .map(|row| match row {
            HelpRow::Keys(keys, what) => Line::from(vec![
                Span::from(format!(" {keys:>10}  ")).bold().fg(accent),
                Span::from(what),
            ]),
            HelpRow::Note(note) => Line::from(format!(" {note}")).fg(muted),
        })
        .collect();
    let rect = centered(area, input::HELP_WIDTH, lines.len() as u16 + 2);
    let inner_height = rect.height.saturating_sub(2);
    let last = (lines.len() as u16).saturating_sub(inner_height);
    let scroll = scroll.min(last);
    let hint = if last > 0 {
        format!(
            " {} · line {}/{} ",
            input::hints(Mode::Window),
            scroll + 1,
            last + 1
        )
    } else {
        " Esc or ? closes ".to_owned()
    };
    Clear.render(rect, buf);
    Paragraph::new(lines)
        .scroll((scroll, 0))
        .block(Block::bordered().title(" keys ").title_bottom(hint))
        .render(rect, buf);
}

/// Why the lesson file, saved, did not read well: the error as `ruch check` prints it, over the
/// panes, which run on with the last good lesson. No keys of its own: they go to the panes.
pub fn failed_read(app: &App, error: &LessonError, area: Rect, buf: &mut Buffer) {
    let lines = vec![
        Line::from(error.to_string()),
        Line::from(""),
        Line::from("The last good lesson runs on; the next good save reloads the file.")
            .fg(ink(app.theme(), Role::Muted)),
    ];
    let width = area.width.saturating_sub(4).min(input::HELP_WIDTH);
    let paragraph = Paragraph::new(lines).wrap(Wrap { trim: false });
    let height = paragraph.line_count(width.saturating_sub(2)) as u16 + 2;
    let rect = centered(area, width, height);
    Clear.render(rect, buf);
    paragraph
        .block(
            Block::bordered()
                .title(" the lesson file does not read ")
                .title_bottom(" Esc hides this ")
                .border_style(Style::new().fg(ink(app.theme(), Role::Alarm))),
        )
        .render(rect, buf);
}

/// The lesson text in a window, for terminals too narrow to show it beside the panes.
pub fn text(app: &App, scroll: u16, area: Rect, buf: &mut Buffer) {
    let rect = centered(area, 72, area.height);
    let text = app.lesson_text();
    let scroll = scroll.min(scroll_limit(&text, rect));
    Clear.render(rect, buf);
    text_paragraph(&text)
        .scroll((scroll, 0))
        .block(
            Block::bordered()
                .title(format!(" {} ", app.lesson().id))
                .title_bottom(format!(" {} ", input::hints(Mode::Window))),
        )
        .render(rect, buf);
}

pub fn picker(app: &App, selected: usize, area: Rect, buf: &mut Buffer) {
    let lines: Vec<Line> = app
        .lessons()
        .iter()
        .enumerate()
        .map(|(i, lesson)| {
            let line = Line::from(vec![
                Span::from(format!(" {:<18}", lesson.id)).fg(ink(app.theme(), Role::Muted)),
                Span::from("│ "),
                Span::from(format!("{} ", lesson.title)).bold(),
            ]);
            if i == selected { line.reversed() } else { line }
        })
        .collect();
    let width = lines.iter().map(Line::width).max().unwrap_or(0) as u16 + 2;
    let rect = centered(area, width.max(40), lines.len() as u16 + 2);
    Clear.render(rect, buf);
    Paragraph::new(lines)
        .block(
            Block::bordered()
                .title(" lessons ")
                .title_bottom(format!(" {} ", input::hints(Mode::Picker))),
        )
        .style(Style::new())
        .render(rect, buf);
}

/// The speed-against-error window: progress while measuring, then the work-precision chart.
pub fn report(app: &App, area: Rect, buf: &mut Buffer) {
    let Some(job) = app.report() else { return };
    let lesson = &app.lessons()[job.lesson];
    let block = Block::bordered()
        .title(format!(" speed against error: {} ", lesson.title))
        .title_bottom(format!(
            " {}; measured in the background, the panes go on ",
            input::hints(Mode::Report)
        ));
    let inner = block.inner(area);
    Clear.render(area, buf);
    block.render(area, buf);
    let report = match &job.result {
        Some(Ok(report)) => report,
        Some(Err(why)) => {
            Paragraph::new(format!("the report could not be measured: {why}"))
                .centered()
                .render(inner, buf);
            return;
        }
        None => {
            let [_, line, gauge, _] = Layout::vertical([
                Constraint::Fill(1),
                Constraint::Length(1),
                Constraint::Length(1),
                Constraint::Fill(1),
            ])
            .areas(inner);
            let (done, total) = (job.progress.done, job.progress.total.max(1));
            Paragraph::new(format!(
            "measuring {} integrators × {} time steps, each timed for ≥ {} s: {done}/{total} runs",
            job.methods.len(),
            crate::report::sweep::SWEEP_ROWS,
            job.timing.min_seconds
        ))
        .centered()
        .render(line, buf);
            Gauge::default()
                .ratio(done as f64 / total as f64)
                .gauge_style(Style::new().fg(ink(app.theme(), Role::Accent)))
                .render(gauge.inner(ratatui::layout::Margin::new(4, 0)), buf);
            return;
        }
    };
    let stable: Vec<String> = report
        .orders
        .iter()
        .map(|o| {
            format!(
                "{} {}",
                o.integrator.name(),
                stable_dt_words(o.max_stable_dt, |dt| format!("{} s", short(dt)))
            )
        })
        .collect();
    let off_chart = report.off_chart().map(|note| format!(" · {note}"));
    let head = Line::from(format!(
        "largest stable dt: {} · errors against {}{}",
        stable.join(", "),
        report.reference,
        off_chart.unwrap_or_default()
    ));
    let verdicts = report
        .verdicts
        .iter()
        .map(|v| Line::from(format!("{v}.")).bold());
    let text = Paragraph::new(std::iter::once(head).chain(verdicts).collect::<Vec<_>>())
        .wrap(ratatui::widgets::Wrap { trim: true });
    // The text takes the rows it wraps to, leaving the chart its four rows at least; what does
    // not fit is said to be elsewhere.
    let needed = text.line_count(inner.width) as u16;
    let rows = needed.min(inner.height.saturating_sub(4));
    let [chart_area, text_area] =
        Layout::vertical([Constraint::Min(4), Constraint::Length(rows)]).areas(inner);
    work_precision(app, job, report, chart_area, buf);
    if needed > rows && rows > 0 {
        let [shown, more] =
            Layout::vertical([Constraint::Min(0), Constraint::Length(1)]).areas(text_area);
        text.render(shown, buf);
        Line::from(format!(
            "… more: `ruch report {}` prints every verdict",
            app.lesson().id
        ))
        .fg(ink(app.theme(), Role::Muted))
        .render(more, buf);
    } else {
        text.render(text_area, buf);
    }
}

/// Time against position error, both in decades, one line per method named with its order.
fn work_precision(
    app: &App,
    job: &crate::tui::report::ReportJob,
    report: &crate::report::LessonReport,
    area: Rect,
    buf: &mut Buffer,
) {
    let (mut x, mut y) = (
        [f64::INFINITY, f64::NEG_INFINITY],
        [f64::INFINITY, f64::NEG_INFINITY],
    );
    for (_, points) in &job.series {
        for &(px, py) in points {
            x = [x[0].min(px), x[1].max(px)];
            y = [y[0].min(py), y[1].max(py)];
        }
    }
    let widen = |r: [f64; 2]| {
        if r[0].is_finite() {
            [r[0].floor(), r[1].ceil().max(r[0].floor() + 1.0)]
        } else {
            [-6.0, 0.0]
        }
    };
    let names: Vec<String> = job
        .series
        .iter()
        .map(|(integrator, _)| {
            let order = report
                .orders
                .iter()
                .find(|o| o.integrator == *integrator)
                .and_then(|o| o.order);
            match order {
                Some(p) => format!("{} (order {p:.2})", integrator.label()),
                None => integrator.label().to_owned(),
            }
        })
        .collect();
    let series = job
        .series
        .iter()
        .zip(&names)
        .map(|((integrator, points), name)| Series {
            name,
            short: integrator.name(),
            symbol: crate::palette::swatch(*integrator).symbol,
            color: super::color(app.theme(), *integrator),
            stroke: Stroke::Solid,
            points,
        })
        .collect();
    Plot {
        x: Axis::decades("position error [m]", widen(x)),
        y: Axis::decades("time [s]", widen(y)),
        series,
        markers: app.markers(),
        theme: app.theme(),
    }
    .render(area, buf);
}

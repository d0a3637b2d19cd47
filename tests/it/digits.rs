//! Every number on the screen is whole: a readout or a header number is shown with all its
//! digits, with fewer, or not at all — never cut at a border, where 4.1e-16 would read 4.1e-1.
//! Each number in a rendered row must be, rounded, one of the values the app computed for it.

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ruch::core::Integrator;
use ruch::tui::view::readout;
use ruch::tui::{App, Options, lessons_with};

use crate::common;

fn app_with(lesson: ruch::lesson::Lesson, panes: usize) -> App {
    let options = Options {
        panes: Integrator::EXPLICIT[..panes].to_vec(),
        ..Options::default()
    };
    let (lessons, current) = lessons_with(Some(lesson));
    App::new(lessons, current, options, (120, 40))
}

fn advance(app: &mut App, seconds: f64) {
    for _ in 0..(seconds / app.dt()).round() as u64 {
        app.step();
    }
}

fn render(app: &App) -> Buffer {
    let (width, height) = app.size();
    let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
    terminal.draw(|f| f.render_widget(app, f.area())).unwrap();
    terminal.backend().buffer().clone()
}

/// The cells of row `y` from `x`, `width` of them, as text.
fn row(buf: &Buffer, x: u16, y: u16, width: u16) -> String {
    (x..x + width).map(|x| buf[(x, y)].symbol()).collect()
}

/// Whether `shown` is `value` rounded to the digits `shown` has.
fn rounds_to(shown: &str, value: f64) -> bool {
    let Ok(number) = shown.parse::<f64>() else {
        return false;
    };
    if !value.is_finite() || !number.is_finite() {
        return number == value || (number.is_nan() && value.is_nan());
    }
    let (mantissa, exponent) = match shown.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap()),
        None => (shown, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    let half_unit = 0.5 * 10f64.powi(exponent - decimals);
    (number - value).abs() <= half_unit * (1.0 + 1e-9)
}

/// The tokens of `text` that are numbers, or the start of one: a digit after an optional sign.
fn numbers(text: &str) -> impl Iterator<Item = &str> {
    text.split(|c: char| c.is_whitespace() || c == ',' || c == '(' || c == ')')
        .map(|token| token.trim_end_matches('×'))
        .filter(|token| {
            let unsigned = token.trim_start_matches(['+', '-']);
            unsigned.starts_with(|c: char| c.is_ascii_digit()) || unsigned == "inf"
        })
}

/// Every number in each pane's readout rows is one of that pane's readings, rounded; every number
/// after `t = `, `dt = ` and `ω·dt = ` in the header is the app's, rounded.
fn assert_whole(app: &App, context: &str) {
    let buf = render(app);
    let screen = app.screen();
    for &(lane, _) in &screen.panes {
        let rects = screen.pane(lane).unwrap();
        let values: Vec<f64> = readout(app, lane)
            .iter()
            .flat_map(|line| line.readings.iter().map(|r| r.value))
            .collect();
        for y in rects.readout.top()..rects.readout.bottom() {
            let text = row(&buf, rects.readout.x, y, rects.readout.width);
            for number in numbers(&text) {
                assert!(
                    values.iter().any(|&v| rounds_to(number, v)),
                    "{context}, pane {lane}: {number:?} in {text:?} is none of {values:?}"
                );
            }
        }
    }
    let header = row(&buf, 0, 0, app.size().0);
    let mut expected = vec![("t = ", app.time()), ("dt = ", app.dt())];
    expected.extend(app.omega_dt().map(|(_, x)| ("·dt = ", x)));
    for (before, value) in expected {
        let Some((_, after)) = header.split_once(before) else {
            continue;
        };
        let shown = numbers(after).next().unwrap_or("");
        assert!(
            rounds_to(shown, value),
            "{context}: {before}{shown:?} is not {value} in {header:?}"
        );
    }
}

/// Every width from 60 to 200 at 24 rows, and taller screens at a few widths (the among
/// them): a readout's room depends on the width, the height only moves bodies off the view.
fn assert_whole_at_every_width(app: &mut App, context: &str) {
    let taller = [40, 60]
        .into_iter()
        .flat_map(|height| [60, 80, 110, 120, 155, 200].map(|width| (width, height)));
    for (width, height) in (60..=200).map(|width| (width, 24)).chain(taller) {
        app.update(&Event::Resize(width, height));
        assert_whole(app, &format!("{context} at {width}×{height}"));
    }
}

/// A few seconds into each built-in lesson, and free fall at 3 s (Verlet's 4·10⁻¹⁶ beside
/// Euler's 0.1), at every pane count: the drifts of every sign and size the methods reach.
#[test]
fn readouts_and_the_header_are_never_cut() {
    let states = common::A_FEW_SECONDS
        .into_iter()
        .chain([("free-fall", 3.0)]);
    for (id, seconds) in states {
        let mut app = app_with(ruch::lesson::Lesson::find(id).unwrap(), 1);
        advance(&mut app, seconds);
        for panes in 1..=Integrator::EXPLICIT.len() {
            if panes > 1 {
                let key = char::from_digit(panes as u32, 10).unwrap();
                app.update(&Event::Key(KeyEvent::new(
                    KeyCode::Char(key),
                    KeyModifiers::NONE,
                )));
            }
            assert_eq!(app.shown_lanes().len(), panes);
            let context = format!("{id} after {seconds} s, {panes} panes");
            assert_whole_at_every_width(&mut app, &context);
        }
    }
}

/// A method that overflowed says when, and the largest error it had, in whole numbers; and huge
/// ω·dt (10¹⁴⁷) stays whole in the header.
#[test]
fn overflowed_panes_and_huge_header_values_are_never_cut() {
    let stiff = common::oscillator_text(1.0, 361.0, 0.0, 1.0, 0.0)
        .replace("dt = 0.01", "dt = 0.1\nduration = 200\nview = \"xt\"");
    let mut app = app_with(common::lesson(&stiff), 5);
    advance(&mut app, 100.0);
    assert!(app.sim().diverged_at(0).is_some());
    assert_whole_at_every_width(&mut app, "a stiff oscillator after 100 s");
    let huge = common::oscillator_text(1.0, 1e300, 0.0, 1.0, 0.0).replace("dt = 0.01", "dt = 1e-3");
    let mut app = app_with(common::lesson(&huge), 3);
    app.step();
    assert_whole_at_every_width(&mut app, "ω·dt of 10¹⁴⁷");
}

/// A lesson at the end of the doubles: t with 301 digits in full would push the title, dt and
/// ω·dt out of the header; each is a short whole number instead.
#[test]
fn header_numbers_near_the_largest_double_stay_short() {
    let text = common::oscillator_text(1.0, 1.0, 0.0, 1.0, 0.0)
        .replace("dt = 0.01", "dt = 1e300\nduration = 1e301");
    let mut app = app_with(common::lesson(&text), 3);
    advance(&mut app, 3e300);
    app.update(&Event::Resize(100, 24));
    let buf = render(&app);
    let header = row(&buf, 0, 0, 100);
    for part in [
        "oscillator",
        "t = 3.0e300 s",
        "dt = 1.0e300 s",
        "(ω·dt = 1.0e300)",
    ] {
        assert!(header.contains(part), "{part} in {header:?}");
    }
    assert_whole(&app, "dt = 1e300");
}

/// `+` on a dt of 10³⁰⁸ would make it infinite (and t NaN): it is refused, and says why.
#[test]
fn plus_refuses_an_infinite_dt() {
    let text = common::oscillator_text(1.0, 1.0, 0.0, 1.0, 0.0)
        .replace("dt = 0.01", "dt = 1e308\nduration = 1.5e308");
    let mut app = app_with(common::lesson(&text), 3);
    app.update(&Event::Key(KeyEvent::new(
        KeyCode::Char('+'),
        KeyModifiers::NONE,
    )));
    assert_eq!(app.dt(), 1e308);
    let message = app.message().unwrap_or_default();
    assert!(message.contains("would be inf s"), "{message}");
    app.step();
    assert!(app.time().is_finite(), "t = {}", app.time());
    assert_whole(&app, "dt = 1e308 after +");
}

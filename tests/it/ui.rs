//! The app as a user sees it: frames rendered through ratatui's TestBackend (insta snapshots,
//! reviewed by eye), and the event handling driven directly.

use crate::common::{self, A_FEW_SECONDS};

use proptest::prelude::*;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{
    Event, KeyCode, KeyEvent, KeyModifiers, MouseButton, MouseEvent, MouseEventKind,
};
use ruch::tui::{App, Options, buffer_text, lessons_with};

fn app_for(lesson: &str, options: Options, size: (u16, u16)) -> App {
    let extra = ruch::lesson::Lesson::find(lesson).unwrap();
    let (lessons, current) = lessons_with(Some(extra));
    App::new(lessons, current, options, size)
}

fn app(lesson: &str) -> App {
    app_for(lesson, Options::default(), (120, 40))
}

/// The frame as the terminal would show it.
fn frame(app: &App) -> String {
    let mut terminal = Terminal::new(TestBackend::new(app.size().0, app.size().1)).unwrap();
    terminal.draw(|f| f.render_widget(app, f.area())).unwrap();
    buffer_text(terminal.backend().buffer())
}

fn advance(app: &mut App, seconds: f64) {
    for _ in 0..(seconds / app.dt()).round() as u64 {
        app.step();
    }
}

fn key(code: KeyCode) -> Event {
    Event::Key(KeyEvent::new(code, KeyModifiers::NONE))
}

fn press(app: &mut App, keys: &str) {
    for c in keys.chars() {
        app.update(&key(KeyCode::Char(c)));
    }
}

fn mouse(kind: MouseEventKind, column: u16, row: u16) -> Event {
    Event::Mouse(MouseEvent {
        kind,
        column,
        row,
        modifiers: KeyModifiers::NONE,
    })
}

#[test]
fn builtin_lessons_at_the_start() {
    for (id, _) in ruch::lesson::BUILTIN {
        insta::assert_snapshot!(format!("{id}_start"), frame(&app(id)));
    }
}

#[test]
fn builtin_lessons_after_a_few_seconds() {
    for (id, seconds) in A_FEW_SECONDS {
        let mut app = app(id);
        advance(&mut app, seconds);
        insta::assert_snapshot!(format!("{id}_after_{seconds}s"), frame(&app));
    }
}

/// The classic terminal and a large one: every pane keeps its trajectory, its axes and its energy
/// plot with a legend.
#[test]
fn builtin_lessons_at_80x24_and_200x60() {
    for size in [(80, 24), (200, 60)] {
        for (id, seconds) in A_FEW_SECONDS {
            let mut app = app_for(id, Options::default(), size);
            advance(&mut app, seconds);
            let text = frame(&app);
            let panes = app.shown_lanes().len();
            // Four panes at 80×24 sit two above two, without room for a plot (`e` says so); an
            // overflowed pane says so in the plot's place.
            let overflowed = app
                .shown_lanes()
                .into_iter()
                .filter(|&lane| app.sim().diverged_at(lane).is_some())
                .count();
            let plotted = if size == (80, 24) && panes > 3 {
                0
            } else {
                panes - overflowed
            };
            assert_eq!(
                text.matches("E [J]").count(),
                plotted,
                "{id} at {size:?}: {text}"
            );
            assert!(text.matches("t [s]").count() >= plotted, "{id} at {size:?}");
            assert!(
                plotted == 0
                    || text.contains("* tot")
                    || text.contains("* total")
                    || text.contains("* k p"),
                "{id} at {size:?}: a legend"
            );
            let header = text.lines().next().unwrap();
            assert!(
                header.contains("t = ") && header.contains("dt = "),
                "{header}"
            );
            insta::assert_snapshot!(format!("{id}_{}x{}", size.0, size.1), text);
        }
    }
}

/// `k` switches a lesson with collisions to the next contact model and restarts the run; on a
/// lesson without collisions it says where it applies.
#[test]
fn the_contact_model_with_k() {
    use ruch::core::ContactModel;
    let mut app = app("bouncing-ball");
    assert_eq!(app.contact(), Some(ContactModel::Event));
    advance(&mut app, 1.0);
    press(&mut app, "k");
    assert_eq!(app.contact(), Some(ContactModel::Reflect));
    assert_eq!(app.time(), 0.0);
    assert_eq!(
        app.message(),
        Some(
            "contact model: reflect (after the step, a body inside is mirrored out, v_n reversed \
             ×e); the run restarted"
        )
    );
    press(&mut app, "kk");
    assert_eq!(app.contact(), Some(ContactModel::Event));
    let mut other = app_for("oscillator", Options::default(), (120, 40));
    press(&mut other, "k");
    assert_eq!(other.contact(), None);
    assert!(
        other
            .message()
            .unwrap()
            .starts_with("k switches the contact model")
    );
}

#[test]
fn critical_damping_with_c() {
    let mut app = app("damped-oscillator");
    press(&mut app, "c");
    assert_eq!(
        app.critical_damping(),
        Some(4.0),
        "c = 2√(k·m) for k = 4, m = 1"
    );
    assert_eq!(
        app.lesson().springs[0].damping,
        0.2,
        "the lesson itself is not changed"
    );
    assert!(app.message().unwrap().starts_with("critical damping"));
    advance(&mut app, 10.0);
    insta::assert_snapshot!(frame(&app));
    press(&mut app, "c");
    assert_eq!(
        app.critical_damping(),
        None,
        "c again restores the lesson's damping"
    );
    assert_eq!(
        app.message(),
        Some("the lesson's damping: c = 0.2 N·s/m; the run restarted")
    );
    let mut other = app_for("spring-chain", Options::default(), (120, 40));
    press(&mut other, "c");
    assert!(other.message().unwrap().contains("single oscillator"));
}

#[test]
fn help_overlay() {
    let mut app = app("oscillator");
    press(&mut app, "?");
    insta::assert_snapshot!(frame(&app));
    app.update(&key(KeyCode::Esc));
    assert!(
        app.overlay().is_none() && !app.quit(),
        "Esc closes the overlay first"
    );
}

#[test]
fn lesson_picker() {
    let mut app = app("oscillator");
    press(&mut app, "l");
    app.update(&key(KeyCode::Down));
    insta::assert_snapshot!(frame(&app));
    app.update(&key(KeyCode::Enter));
    assert_eq!(app.lesson().id, "spring-chain");
}

#[test]
fn a_tiny_terminal_asks_for_room() {
    let app = app_for("oscillator", Options::default(), (20, 6));
    insta::assert_snapshot!(frame(&app));
    for size in [(1, 1), (2, 1), (1, 30)] {
        assert_eq!(
            frame(&app_for("spring-chain", Options::default(), size))
                .lines()
                .count(),
            size.1 as usize
        );
    }
    for size in [(39, 12), (40, 11)] {
        assert!(
            frame(&app_for("spring-chain", Options::default(), size))
                .contains("terminal too small")
        );
    }
    assert!(
        !frame(&app_for("spring-chain", Options::default(), (40, 12)))
            .contains("terminal too small")
    );
}

/// A stiff spring at ω·dt = 1.9: Euler overflows, the symplectic pair survive.
fn stiff_app() -> App {
    let text = common::oscillator_text(1.0, 361.0, 0.0, 1.0, 0.0)
        .replace("id = \"osc\"", "id = \"stiff\"")
        .replace(
            "title = \"oscillator\"",
            "title = \"A stiff spring at ω·dt = 1.9\"",
        )
        .replace(
            "summary = \"test\"",
            "summary = \"Euler overflows; the symplectic pair survive\"",
        )
        .replace("dt = 0.01", "dt = 0.1\nduration = 200\nview = \"xt\"");
    let lesson = common::lesson(&text);
    let (lessons, current) = lessons_with(Some(lesson));
    App::new(lessons, current, Options::default(), (120, 40))
}

#[test]
fn euler_diverges_and_the_other_panes_go_on() {
    let mut app = stiff_app();
    advance(&mut app, 100.0);
    assert!(app.sim().diverged_at(0).is_some());
    assert!(app.sim().diverged_at(1).is_none() && app.sim().diverged_at(2).is_none());
    insta::assert_snapshot!(frame(&app));
}

#[test]
fn ascii_markers() {
    let mut app = app_for(
        "oscillator",
        Options {
            ascii: true,
            ..Options::default()
        },
        (120, 40),
    );
    advance(&mut app, 3.0);
    let text = frame(&app);
    assert!(
        !text.chars().any(|c| ('\u{2800}'..='\u{28ff}').contains(&c)),
        "no Braille in ASCII mode"
    );
    insta::assert_snapshot!(text);
}

#[test]
fn a_key_sequence_pause_step_toggle_and_dt() {
    let mut app = app("oscillator");
    advance(&mut app, 1.0);
    press(&mut app, " ");
    assert!(app.paused());
    press(&mut app, "...");
    assert_eq!(app.steps(), 23);
    press(&mut app, "1");
    assert_eq!(app.panes(), [false, true, true, false, false]);
    press(&mut app, "+");
    assert_eq!(
        (app.dt(), app.steps()),
        (0.1, 0),
        "doubling dt restarts the run"
    );
    press(&mut app, ".");
    insta::assert_snapshot!(frame(&app));
}

/// `4` and `5` show the fourth-order references beside the three, at the same step: their
/// lanes ran all along.
#[test]
fn five_panes_at_200x60_and_80x24() {
    for (id, seconds, size) in [
        ("oscillator", 3.0, (200, 60)),
        ("spring-chain", 2.0, (200, 60)),
        ("oscillator", 3.0, (80, 24)),
    ] {
        let mut app = app_for(id, Options::default(), size);
        assert_eq!(app.panes(), [true, true, true, false, false]);
        advance(&mut app, seconds);
        press(&mut app, "45");
        assert_eq!(app.shown_lanes(), [0, 1, 2, 3, 4]);
        let text = frame(&app);
        // Every pane keeps its readout; at 80×24 (three above two) there is no room for the
        // energy plots.
        assert_eq!(text.matches("ΔE/E₀").count(), 5, "{text}");
        let plots = if size == (200, 60) { 5 } else { 0 };
        assert_eq!(text.matches("E [J]").count(), plots, "{text}");
        for label in ["RK4", "Yoshida 4"] {
            assert!(text.contains(label), "{label}: {text}");
        }
        insta::assert_snapshot!(format!("{id}_five_panes_{}x{}", size.0, size.1), text);
    }
}

/// `e` where no pane has room for an energy plot (five panes at 80×24) says so; where the plots
/// show, it switches them without a word.
#[test]
fn e_without_room_for_energy_plots_says_so() {
    let mut app = app_for("oscillator", Options::default(), (80, 24));
    press(&mut app, "e");
    assert_eq!(app.message(), None);
    press(&mut app, "45e");
    assert_eq!(
        app.message(),
        Some("energy plots: energies; no pane has room for one (fewer panes, or taller)")
    );
    let text = frame(&app);
    assert!(text.contains("no pane has room for one"), "{text}");
}

#[test]
fn at_least_one_pane_stays_on() {
    let mut app = app("oscillator");
    press(&mut app, "123");
    assert_eq!(app.panes(), [false, false, true, false, false]);
    assert_eq!(app.message(), Some("at least one pane stays on"));
}

#[test]
fn narrow_terminals_lay_the_panes_out_in_a_grid() {
    let mut app = app_for("spring-chain", Options::default(), (60, 45));
    advance(&mut app, 1.0);
    insta::assert_snapshot!(frame(&app));
}

/// A spring tetrahedron in 3-D: three free corners, one fixed, a spring on every edge.
fn tetrahedron() -> String {
    let mut text = String::from(
        r#"
[lesson]
id = "tetra"
title = "A spring tetrahedron"
summary = "3-D"
[sim]
dimensions = 3
dt = 0.01
[[body]]
name = "a"
mass = 1
position = [0, 0, 0]
[[body]]
name = "b"
mass = 1
position = [1, 0, 0]
velocity = [0, 0.5, 0]
[[body]]
name = "c"
mass = 1
position = [0, 1, 0]
[[body]]
name = "d"
fixed = true
position = [0, 0, 1]
"#,
    );
    let corners = ["a", "b", "c", "d"];
    for (i, a) in corners.iter().enumerate() {
        for b in &corners[i + 1..] {
            text += &format!("[[spring]]\nbetween = [\"{a}\", \"{b}\"]\nstiffness = 10\n");
        }
    }
    text
}

#[test]
fn a_three_dimensional_scene_turns_with_the_arrows() {
    let (lessons, current) = lessons_with(Some(common::lesson(&tetrahedron())));
    let mut app = App::new(lessons, current, Options::default(), (120, 40));
    let before = frame(&app);
    app.update(&key(KeyCode::Left));
    app.update(&key(KeyCode::Up));
    let after = frame(&app);
    assert_ne!(before, after, "the projection turned");
    insta::assert_snapshot!(after);
}

/// A cell of a lane's canvas where the rendered frame shows a movable body (●), the one nearest
/// the canvas's middle column: found on the screen, not by the app's own projection.
fn drawn_body(app: &App, lane: usize) -> (u16, u16) {
    let canvas = app.screen().pane(lane).unwrap().canvas;
    let middle = canvas.x + canvas.width / 2;
    let text = frame(app);
    let rows: Vec<Vec<char>> = text.lines().map(|l| l.chars().collect()).collect();
    (canvas.y..canvas.bottom())
        .flat_map(|row| (canvas.x..canvas.right()).map(move |column| (column, row)))
        .filter(|&(column, row)| rows[row as usize][column as usize] == '●')
        .min_by_key(|&(column, _)| column.abs_diff(middle))
        .expect("the canvas shows the beads")
}

#[test]
fn the_mouse_drags_a_body_in_every_pane() {
    let mut app = app("spring-chain");
    let (column, row) = drawn_body(&app, 2);
    app.update(&mouse(MouseEventKind::Down(MouseButton::Left), column, row));
    let grab = app.grab().expect("pressing on a bead grabs it");
    assert_eq!(grab.lane, 2);
    assert!(!app.sim().is_fixed(grab.body), "a bead, not an anchor");
    app.update(&mouse(
        MouseEventKind::Drag(MouseButton::Left),
        column,
        row.saturating_sub(6),
    ));
    let target = app.grab().unwrap().target;
    assert!(
        target[1] > grab.target[1] + 1.0,
        "dragging up moves the target up"
    );
    advance(&mut app, 1.0);
    for lane in 1..3 {
        let (r, _) = app.sim().body(lane, grab.body);
        assert!(
            (r[1] - target[1]).abs() < 0.5,
            "lane {lane}: the bead follows the cursor ({r:?} vs {target:?})"
        );
    }
    app.update(&mouse(MouseEventKind::Up(MouseButton::Left), column, row));
    assert!(app.grab().is_none());
}

#[test]
fn pressing_on_empty_space_grabs_nothing() {
    let mut app = app("spring-chain");
    app.update(&mouse(MouseEventKind::Down(MouseButton::Left), 0, 0));
    assert!(app.grab().is_none());
}

#[test]
fn time_only_advances_while_running() {
    let mut app = app("oscillator");
    app.tick(std::time::Duration::from_millis(50));
    assert_eq!(app.steps(), 1);
    press(&mut app, " ");
    app.tick(std::time::Duration::from_secs(10));
    assert_eq!(app.steps(), 1, "paused, time stands still");
    press(&mut app, " ");
    app.tick(std::time::Duration::from_secs(10));
    assert_eq!(app.steps(), 3, "a stall of 10 s simulates at most 0.1 s");
}

#[test]
fn the_run_pauses_at_the_end_of_the_lesson() {
    let mut app = app("free-fall");
    for _ in 0..100 {
        app.tick(std::time::Duration::from_millis(100));
    }
    assert!(app.paused());
    assert_eq!(app.steps(), 24);
}

#[test]
fn quitting_keys() {
    for event in [
        key(KeyCode::Char('q')),
        key(KeyCode::Esc),
        Event::Key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)),
    ] {
        let mut app = app("oscillator");
        app.update(&event);
        assert!(app.quit(), "{event:?}");
    }
}

fn event() -> impl Strategy<Value = Event> {
    let keys = prop_oneof![
        proptest::sample::select(" .+-[]123rtximl?q\tqjk=_".chars().collect::<Vec<_>>())
            .prop_map(KeyCode::Char),
        proptest::sample::select(vec![
            KeyCode::Tab,
            KeyCode::BackTab,
            KeyCode::Esc,
            KeyCode::Enter,
            KeyCode::Up,
            KeyCode::Down,
            KeyCode::Left,
            KeyCode::Right,
            KeyCode::PageUp,
            KeyCode::PageDown,
            KeyCode::F(5),
        ]),
    ];
    let mouse_kind = proptest::sample::select(vec![
        MouseEventKind::Down(MouseButton::Left),
        MouseEventKind::Drag(MouseButton::Left),
        MouseEventKind::Up(MouseButton::Left),
        MouseEventKind::ScrollUp,
        MouseEventKind::ScrollDown,
        MouseEventKind::Moved,
    ]);
    prop_oneof![
        4 => keys.prop_map(key),
        3 => (mouse_kind, 0u16..200, 0u16..70).prop_map(|(k, c, r)| mouse(k, c, r)),
        1 => (1u16..220, 1u16..70).prop_map(|(w, h)| Event::Resize(w, h)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Any storm of keys, mouse events, resizes and ticks: no panic, and the invariants hold.
    #[test]
    fn random_event_storms_keep_the_invariants(
        lesson in 0usize..3,
        events in proptest::collection::vec((event(), 0u64..30), 1..40),
    ) {
        let id = ["free-fall", "oscillator", "spring-chain"][lesson];
        let mut app = app(id);
        for (event, millis) in events {
            let (time, generation) = (app.time(), app.generation());
            app.update(&event);
            app.tick(std::time::Duration::from_millis(millis));
            prop_assert!(app.panes().contains(&true));
            prop_assert!(app.dt() > 0.0 && app.dt().is_finite());
            prop_assert!(app.time() >= time || app.generation() > generation, "t went back without a reset");
            let text = frame(&app);
            prop_assert_eq!(text.lines().count(), app.size().1 as usize);
            if app.quit() {
                break;
            }
        }
    }
}

#[test]
fn b_opens_the_report_and_the_app_goes_on() {
    let mut app = app("free-fall");
    press(&mut app, "b");
    assert_eq!(app.overlay(), Some(ruch::tui::app::Overlay::Report));
    let job = app.report().expect("a report is being measured");
    assert_eq!(job.lesson, app.current());
    let text = frame(&app);
    assert!(text.contains("speed against error: Free fall"), "{text}");
    app.update(&key(KeyCode::Esc));
    assert!(app.overlay().is_none() && !app.quit());
    press(&mut app, " ");
    assert!(
        app.paused() && !app.is_idle(),
        "paused, the app still wakes for the report's progress"
    );
    // The first row takes a fraction of a second; a minute means the thread is stuck.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while app.report().unwrap().progress.done == 0 {
        assert!(
            std::time::Instant::now() < deadline,
            "no report row within a minute"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
        app.tick(std::time::Duration::ZERO);
    }
    press(&mut app, "b");
    app.tick(std::time::Duration::ZERO);
    assert!(
        app.report().unwrap().progress.done > 0,
        "the same report goes on, not a new one"
    );
}

#[test]
fn switching_lessons_restores_the_damping_c_changed() {
    let mut app = app("damped-oscillator");
    press(&mut app, "c");
    app.update(&key(KeyCode::Tab));
    assert_eq!(app.critical_damping(), None);
    app.update(&key(KeyCode::BackTab));
    assert_eq!(
        (app.lesson().id.as_str(), app.critical_damping()),
        ("damped-oscillator", None),
        "back on the lesson, its own damping runs"
    );
}

#[test]
fn ascii_tells_the_energy_series_apart_by_symbol() {
    let mut app = app_for(
        "damped-oscillator",
        Options {
            ascii: true,
            ..Options::default()
        },
        (120, 40),
    );
    advance(&mut app, 4.0);
    let screen = app.screen();
    let chart = screen.pane(2).unwrap().chart;
    let text = frame(&app);
    let rows: Vec<Vec<char>> = text.lines().map(|l| l.chars().collect()).collect();
    // Inside the plot (below its legend row, right of the y labels), every series leaves its own
    // symbol: total *, kinetic k, potential p, E₀ -, total + dissipated +.
    let drawn: String = (chart.y + 1..chart.bottom() - 1)
        .flat_map(|y| rows[y as usize][(chart.x + 7) as usize..chart.right() as usize].to_vec())
        .collect();
    for symbol in ['*', 'k', 'p', '-', '+'] {
        assert!(
            drawn.contains(symbol),
            "{symbol:?} missing from the plot:\n{text}"
        );
    }
}

#[test]
fn tick_labels_sit_on_their_values() {
    use ratatui::buffer::Buffer;
    use ratatui::layout::Rect;
    use ratatui::widgets::Widget;
    use ruch::tui::view::plot::{Axis, Plot, Series, Stroke};
    // One point per decade of x; each must be drawn in the column of its own label.
    let points: Vec<(f64, f64)> = (-6..=0).map(|e| (e as f64, -3.0)).collect();
    for width in [40u16, 57, 80, 123] {
        let area = Rect::new(0, 0, width, 12);
        let mut buf = Buffer::empty(area);
        Plot {
            x: Axis::decades("position error [m]", [-6.0, 0.0]),
            y: Axis::decades("time [s]", [-6.0, 0.0]),
            series: vec![Series {
                name: "dots",
                short: "dots",
                symbol: 'o',
                color: ratatui::style::Color::Reset,
                stroke: Stroke::Dotted,
                points: &points,
            }],
            markers: ruch::tui::app::Markers::Ascii,
            theme: ruch::palette::Theme::Dark,
        }
        .render(area, &mut buf);
        let text = buffer_text(&buf);
        let rows: Vec<Vec<char>> = text.lines().map(|l| l.chars().collect()).collect();
        let labels = &rows[11];
        let label_row: String = labels.iter().collect();
        let plotted: Vec<usize> = (0..width as usize)
            .filter(|&c| (1..11).any(|r| rows[r][c] == 'o'))
            .collect();
        for e in -6..=0 {
            let label = format!("1e{e}");
            let Some(start) = label_row.find(&label) else {
                continue; // a label that did not fit between its neighbours
            };
            let start = label_row[..start].chars().count();
            let centre = start as f64 + (label.len() as f64 - 1.0) / 2.0;
            let nearest = plotted
                .iter()
                .map(|&c| (c as f64 - centre).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest <= 1.0,
                "width {width}: {label} at {centre}, points at {plotted:?}\n{text}"
            );
        }
        assert!(
            label_row.contains("1e-6") && label_row.contains("1e0"),
            "{label_row}"
        );
    }
}

/// More decades than rows: the labels are thinned, but the top decade keeps its label, on the
/// top row of the data.
#[test]
fn the_top_decade_keeps_its_label() {
    use ratatui::buffer::Buffer;
    use ratatui::layout::Rect;
    use ratatui::widgets::Widget;
    use ruch::tui::view::plot::{Axis, Plot};
    // 6 data rows for decades 1e-17 … 1e0, and for 1e-16 … 1e0 (an even and an odd count).
    for lo in [-17.0, -16.0] {
        let area = Rect::new(0, 0, 30, 8);
        let mut buf = Buffer::empty(area);
        Plot {
            x: Axis::ends("t [s]", [0.0, 1.0], |v| format!("{v}")),
            y: Axis::decades("ΔE", [lo, 0.0]),
            series: Vec::new(),
            markers: ruch::tui::app::Markers::Ascii,
            theme: ruch::palette::Theme::Dark,
        }
        .render(area, &mut buf);
        let text = buffer_text(&buf);
        let top = text.lines().nth(1).unwrap();
        assert!(top.starts_with("1e0"), "from 1e{lo}:\n{text}");
    }
}

#[test]
fn e_shows_the_energy_error_on_a_log_scale() {
    let mut app = app("oscillator");
    advance(&mut app, 20.0);
    press(&mut app, "e");
    assert!(app.log_energy());
    let text = frame(&app);
    assert_eq!(text.matches("log₁₀|ΔE/E₀|").count(), 3, "{text}");
    insta::assert_snapshot!(text);
    press(&mut app, "e");
    assert!(!frame(&app).contains("log₁₀|ΔE/E₀|"));
}

#[test]
fn z_fits_the_view_to_the_bodies_and_back() {
    let mut app = app("oscillator");
    advance(&mut app, 20.0);
    let off = |app: &App| frame(app).contains("off view");
    assert!(off(&app), "Euler's orbit has left the lesson's extent");
    press(&mut app, "z");
    assert!(!off(&app), "fitted, every body is in view");
    press(&mut app, "z");
    assert!(off(&app), "and back to the lesson's extent");
}

#[test]
fn f_draws_one_pane_large() {
    let mut app = app("spring-chain");
    let width = |app: &App, lane| app.screen().pane(lane).unwrap().canvas.width;
    let before = width(&app, 1);
    press(&mut app, "ff");
    assert_eq!(app.focus(), Some(1));
    assert!(
        width(&app, 1) > 2 * width(&app, 0),
        "the focused pane is the large one"
    );
    assert!(width(&app, 1) > before);
    press(&mut app, "ff");
    assert_eq!(app.focus(), None, "after the last pane, none");
}

#[test]
fn the_mouse_work_is_not_counted_as_error() {
    let mut app = app("oscillator");
    let (column, row) = drawn_body(&app, 2);
    app.update(&mouse(MouseEventKind::Down(MouseButton::Left), column, row));
    assert!(app.grab().is_some());
    for dy in 1..6 {
        app.update(&mouse(
            MouseEventKind::Drag(MouseButton::Left),
            column + dy,
            row,
        ));
        advance(&mut app, 0.3);
    }
    app.update(&mouse(MouseEventKind::Up(MouseButton::Left), column, row));
    advance(&mut app, 2.0);
    back_in_their_bands(&app);
    assert!(frame(&app).contains("work by mouse"));
}

/// The cursor can jump several cells between two steps (a slow run, a fast hand): the energy the
/// tether gains at each jump is the mouse's, not the integrators'.
#[test]
fn a_jumpy_drag_between_steps_is_still_the_mouses_work() {
    let mut app = app("oscillator");
    let (column, row) = drawn_body(&app, 2);
    app.update(&mouse(MouseEventKind::Down(MouseButton::Left), column, row));
    for i in 0..60u16 {
        app.update(&mouse(
            MouseEventKind::Drag(MouseButton::Left),
            column + i % 7,
            row,
        ));
        if i % 4 == 0 {
            app.step();
        }
    }
    app.update(&mouse(MouseEventKind::Up(MouseButton::Left), column, row));
    advance(&mut app, 2.0);
    back_in_their_bands(&app);
}

/// Once the mouse has let go, the symplectic pair's energy error is their own again, within the
/// bands they keep without a mouse (Euler-Cromer ω·dt/2 = 5 %, Verlet (ω·dt)²/4 = 0.25 %, from
/// where they stood at the grab), though the mouse put a tenth of E₀ or more in or out.
fn back_in_their_bands(app: &App) {
    for (lane, band) in [(1, 0.055), (2, 0.005)] {
        let energy = &app.histories()[lane].energy;
        let error = energy.error(energy.latest());
        assert!(
            energy.latest().external.abs() > 0.1,
            "lane {lane}: the mouse did work"
        );
        assert!(error < band, "lane {lane}: ΔE/E₀ = {error} after the drag");
    }
}

/// ΔE/E₀ of every lane of `app`.
fn drifts(app: &App) -> Vec<f64> {
    let histories = app.histories();
    histories
        .iter()
        .map(|h| h.energy.drift(h.energy.latest()))
        .collect()
}

/// The spread (largest less smallest) of every lane's ΔE/E₀ over `steps` steps from `app`'s state,
/// and its ΔE/E₀ at each.
fn spreads(app: &mut App, steps: u64) -> Vec<(f64, f64)> {
    let mut range = vec![(f64::INFINITY, f64::NEG_INFINITY); app.histories().len()];
    for _ in 0..steps {
        app.step();
        for ((low, high), drift) in range.iter_mut().zip(drifts(app)) {
            (*low, *high) = (low.min(drift), high.max(drift));
        }
    }
    range
}

/// The path of the audit (issue #21): paused, a press on Verlet's bob, the cursor 4 rows and 5
/// columns away, space, and the release six steps later. The tether (ω·dt = 0.2, ζ = 0.7) then
/// threw the bob with the energy of that stretch, about E₀, and each method's error on that stiff
/// damped motion stayed in the balance: ΔE/E₀ went from −0.00014 to +0.022 for Verlet, from
/// 4·10⁻⁷ to 0.060 for Yoshida 4, from 0.023 to −0.055 for Euler-Cromer (their bands 0.0025,
/// 8·10⁻⁶ and 0.1). Every change of the energy while a body is held is the mouse's:
/// ΔE/E₀ after the release is where it stood at the press, and then moves within the method's
/// own band, the spread it has without a mouse, scaled to the energy the mouse left.
#[test]
fn a_drag_while_paused_leaves_each_method_its_own_band() {
    let steps = 400; // 20 s at dt = 0.05 s: a few periods of the oscillator
    let alone = spreads(&mut app("oscillator"), steps);
    let mut app = app("oscillator");
    advance(&mut app, 1.45);
    press(&mut app, " ");
    let (column, row) = drawn_body(&app, 2);
    let at_grab = drifts(&app);
    let e0: Vec<f64> = app
        .histories()
        .iter()
        .map(|h| h.energy.initial().total())
        .collect();
    app.update(&mouse(MouseEventKind::Down(MouseButton::Left), column, row));
    assert!(app.grab().is_some());
    app.update(&mouse(
        MouseEventKind::Drag(MouseButton::Left),
        column + 5,
        row + 4,
    ));
    press(&mut app, " ");
    for _ in 0..6 {
        app.tick(std::time::Duration::from_millis(50));
    }
    app.update(&mouse(
        MouseEventKind::Up(MouseButton::Left),
        column + 5,
        row + 4,
    ));
    assert!(app.grab().is_none());
    let at_release = drifts(&app);
    let left: Vec<f64> = app
        .histories()
        .iter()
        .map(|h| h.energy.latest().total())
        .collect();
    let after = spreads(&mut app, steps);
    // Euler has no band: it grows.
    for lane in 1..5 {
        let external = app.histories()[lane].energy.latest().external;
        assert!(
            external.abs() > 0.1 * e0[lane],
            "lane {lane}: the mouse did work"
        );
        assert!(
            (at_release[lane] - at_grab[lane]).abs() < 1e-12,
            "lane {lane}: ΔE/E₀ {} at the press, {} after the release",
            at_grab[lane],
            at_release[lane]
        );
        let band = (alone[lane].1 - alone[lane].0) * left[lane] / e0[lane];
        let (low, high) = after[lane];
        let moved = (high - at_release[lane]).max(at_release[lane] - low);
        assert!(
            moved <= band * 1.01 + 1e-12,
            "lane {lane}: ΔE/E₀ moved by {moved} after the release, its band {band}"
        );
    }
}

#[test]
fn a_builtin_lesson_says_its_live_dt_after_plus() {
    let mut app = app("oscillator");
    assert!(app.lesson_text().contains("(now: dt = 0.05 s, ω·dt = 0.1)"));
    press(&mut app, "+");
    assert!(app.lesson_text().contains("(now: dt = 0.1 s, ω·dt = 0.2)"));
    let mut damped = app_for("damped-oscillator", Options::default(), (120, 40));
    press(&mut damped, "c");
    assert!(
        damped.lesson_text().contains("ζ = 1)"),
        "{}",
        damped.lesson_text()
    );
}

#[test]
fn lesson_text_says_live_values() {
    let text = common::oscillator_text(1.0, 4.0, 0.2, 1.0, 0.0).replace(
        "summary = \"test\"",
        "summary = \"test\"\ntext = \"dt = {dt} s, ω·dt = {omega_dt}, ζ = {zeta}, {unknown}\"",
    );
    let (lessons, current) = lessons_with(Some(common::lesson(&text)));
    let mut app = App::new(lessons, current, Options::default(), (120, 40));
    assert_eq!(
        app.lesson_text(),
        "dt = 0.01 s, ω·dt = 0.02, ζ = 0.05, {unknown}"
    );
    press(&mut app, "+c");
    assert_eq!(
        app.lesson_text(),
        "dt = 0.02 s, ω·dt = 0.04, ζ = 1, {unknown}"
    );
    assert!(
        frame(&app)
            .lines()
            .next()
            .unwrap()
            .contains("critical damping")
    );
}

#[test]
fn the_header_keeps_t_dt_and_omega_dt_at_any_width() {
    for width in [40, 60, 80, 100, 120] {
        let app = app_for("oscillator", Options::default(), (width, 24));
        let header = frame(&app).lines().next().unwrap().to_owned();
        for part in ["t = 0.00 s", "dt = 0.05 s", "ω·dt"] {
            assert!(header.contains(part), "{width}: {header}");
        }
    }
}

/// Ten halvings of dt: ω·dt is small, not zero.
#[test]
fn a_small_omega_dt_keeps_its_digits() {
    let mut app = app("oscillator");
    press(&mut app, "----------");
    let header = frame(&app).lines().next().unwrap().to_owned();
    assert!(header.contains("(ω·dt = 9.77e-5)"), "{header}");
}

#[test]
fn the_help_fits_80x24_and_scrolls() {
    let mut app = app_for("jelly-cube", Options::default(), (80, 24));
    press(&mut app, "?");
    let text = frame(&app);
    assert!(
        text.contains(" keys ") && text.contains("line 1/"),
        "{text}"
    );
    assert!(text.contains("turn a 3-D view"), "{text}");
    for _ in 0..30 {
        app.update(&key(KeyCode::Down));
    }
    let scrolled = frame(&app);
    assert!(
        scrolled.contains("quit") && scrolled.contains("drag") && !scrolled.contains("line 1/"),
        "{scrolled}"
    );
    insta::assert_snapshot!(scrolled);
    press(&mut app, "?");
    assert!(app.overlay().is_none());
}

/// Scrolled from top to bottom at 80×24 and at the narrowest terminal, the help shows every row
/// of the key table whole, Ctrl-Z among them, and every note to its last word; the pane keys
/// name the methods of each set.
#[test]
fn the_help_shows_every_key_and_note_whole() {
    use ruch::tui::input::{HelpRow, help};
    for size in [(80, 24), (40, 12)] {
        for set in 0..3 {
            let mut app = app_for("oscillator", Options::default(), size);
            for _ in 0..set {
                press(&mut app, "s");
            }
            let methods = app.method_set().methods();
            press(&mut app, "?");
            let mut seen = String::new();
            for _ in 0..help(size.0, methods).len() {
                seen.push_str(&frame(&app));
                app.update(&key(KeyCode::Down));
            }
            let keys = format!("1-{}", methods.len());
            assert!(seen.contains(&keys), "{size:?}: {keys}");
            for row in help(size.0, methods) {
                let (HelpRow::Keys(_, text) | HelpRow::Note(text)) = row;
                assert!(
                    seen.contains(&text),
                    "{size:?}: {text:?} is not shown whole"
                );
            }
            for words in ["C-z", "suspend"] {
                assert!(seen.contains(words), "{size:?}: {words}");
            }
            // Wrapping loses no word of a note and adds none: the rows say what the notes say.
            let words = |texts: &[String]| {
                texts
                    .iter()
                    .flat_map(|t| t.split_whitespace().map(str::to_owned))
                    .collect::<Vec<_>>()
            };
            let notes: Vec<String> = help(size.0, methods)
                .into_iter()
                .filter_map(|row| match row {
                    HelpRow::Note(text) => Some(text),
                    HelpRow::Keys(..) => None,
                })
                .collect();
            let written: Vec<String> = ruch::tui::input::HELP_NOTES
                .iter()
                .map(|note| note.to_string())
                .collect();
            assert_eq!(words(&notes), words(&written), "{size:?}");
        }
    }
}

#[test]
fn a_narrow_terminal_opens_the_lesson_text_in_a_window() {
    let mut app = app_for("oscillator", Options::default(), (80, 24));
    press(&mut app, "i");
    assert_eq!(app.overlay(), Some(ruch::tui::app::Overlay::Text));
    let text = frame(&app);
    assert!(text.contains("A mass m = 1 kg"), "{text}");
    app.update(&key(KeyCode::Esc));
    assert!(app.overlay().is_none() && !app.quit());
}

/// A lesson ruch accepts whose numbers are extreme must draw in bounded time, in every marker.
#[test]
fn extreme_values_draw_a_frame_in_every_marker_mode() {
    for (dt, stiffness) in [("1e308\nduration = 1e308", "4.0"), ("0.05", "1e300")] {
        let text = common::oscillator_text(1.0, 4.0, 0.0, 1.0, 0.0)
            .replace("dt = 0.01", &format!("dt = {dt}"))
            .replace("stiffness = 4.0", &format!("stiffness = {stiffness}"));
        let (lessons, current) = lessons_with(Some(common::lesson(&text)));
        let mut app = App::new(lessons, current, Options::default(), (120, 40));
        let start = std::time::Instant::now();
        for _ in 0..3 {
            app.step();
            for _ in 0..3 {
                press(&mut app, "m");
                assert_eq!(frame(&app).lines().count(), 40);
                press(&mut app, "e");
                assert_eq!(frame(&app).lines().count(), 40);
            }
        }
        assert!(
            start.elapsed() < std::time::Duration::from_secs(20),
            "dt = {dt}, k = {stiffness}"
        );
    }
}

/// `s` goes through the sets of methods, each run from t = 0 with a lane a method: the five
/// explicit (the three shown), the three stiff (all shown), every method (Verlet beside the stiff
/// ones); the header says how many of the set show, and the number keys reach every pane of it.
#[test]
fn s_switches_the_set_of_methods_and_restarts_the_run() {
    use ruch::core::Integrator;
    use ruch::tui::app::MethodSet;
    let mut app = app_for("oscillator", Options::default(), (200, 60));
    advance(&mut app, 1.0);
    let lanes = |app: &App| {
        (0..app.sim().lane_count())
            .map(|l| app.sim().method(l))
            .collect::<Vec<_>>()
    };
    assert_eq!(lanes(&app), Integrator::EXPLICIT);
    assert_eq!(app.shown_methods(), Integrator::THREE);
    assert!(frame(&app).contains("│ 3 of 5 explicit │"));
    press(&mut app, "s");
    assert_eq!(app.method_set(), MethodSet::Stiff);
    assert_eq!(app.time(), 0.0);
    assert_eq!(lanes(&app), Integrator::STIFF);
    assert_eq!(app.shown_methods(), Integrator::STIFF);
    let text = frame(&app);
    assert!(text.contains("│ 3 of 3 stiff │"), "{text}");
    assert!(
        text.contains("methods: stiff (keys 1-3); the run restarted"),
        "{text}"
    );
    for method in Integrator::STIFF {
        assert!(text.contains(&format!(" {} ", method.label())), "{method}");
    }
    press(&mut app, "s");
    assert_eq!(lanes(&app), Integrator::EVERY);
    assert_eq!(
        app.shown_methods(),
        [
            Integrator::VERLET,
            Integrator::ImplicitEuler,
            Integrator::ImplicitMidpoint,
            Integrator::XPBD
        ]
    );
    assert!(frame(&app).contains("│ 4 of all 8 │"));
    press(&mut app, "81");
    assert_eq!(
        app.shown_methods(),
        [
            Integrator::Euler,
            Integrator::VERLET,
            Integrator::ImplicitEuler,
            Integrator::ImplicitMidpoint
        ]
    );
    advance(&mut app, 1.0);
    assert!((app.time() - 1.0).abs() < 1e-9);
    press(&mut app, "s");
    assert_eq!(app.method_set(), MethodSet::Explicit);
    assert_eq!(app.shown_methods(), Integrator::THREE);
    // At the lesson's end the run pauses; a new set runs from the start, a pause stays a pause.
    let duration = app.lesson().duration;
    advance(&mut app, duration);
    assert!(app.paused());
    press(&mut app, "s");
    assert!(!app.paused());
    press(&mut app, " s");
    assert!(app.paused());
}

/// A lesson opens with the panes its `[sim] panes` names, in the set that holds them, whichever
/// lesson ran before; the others open with the three.
#[test]
fn a_lesson_opens_with_the_panes_it_names() {
    use ruch::core::Integrator;
    use ruch::tui::app::MethodSet;
    let text = common::oscillator_text(1.0, 1.0, 0.0, 1.0, 0.0)
        .replace("[sim]\n", "[sim]\npanes = [\"xpbd\", \"verlet\"]\n");
    let lesson = ruch::lesson::Lesson::parse(&text, "panes.toml").unwrap();
    assert_eq!(lesson.panes, [Integrator::XPBD, Integrator::VERLET]);
    let (lessons, current) = lessons_with(Some(lesson));
    let mut app = App::new(lessons, current, Options::default(), (120, 40));
    assert_eq!(app.method_set(), MethodSet::Every);
    // Pane order is the set's, not the list's.
    assert_eq!(app.shown_methods(), [Integrator::VERLET, Integrator::XPBD]);
    app.update(&key(KeyCode::Tab));
    assert_eq!(app.method_set(), MethodSet::Explicit);
    assert_eq!(app.shown_methods(), Integrator::THREE);
    app.update(&key(KeyCode::BackTab));
    assert_eq!(app.shown_methods(), [Integrator::VERLET, Integrator::XPBD]);
    // Panes asked for on the command line win over the lesson's.
    let (lessons, current) = lessons_with(Some(
        ruch::lesson::Lesson::parse(&text, "panes.toml").unwrap(),
    ));
    let options = Options {
        panes: vec![Integrator::RungeKutta4],
        ..Options::default()
    };
    let app = App::new(lessons, current, options, (120, 40));
    assert_eq!(app.method_set(), MethodSet::Explicit);
    assert_eq!(app.shown_methods(), [Integrator::RungeKutta4]);
}

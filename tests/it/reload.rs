//! The lesson author's loop: the app takes in its lesson file read again (a save, or `r`) and
//! keeps the keys' state where it can; a failed read is drawn as `ruch check` prints it while the
//! last good lesson runs on; `ruch check --watch` checks a file again when it is saved.

use std::io::Read;
use std::process::{Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use ratatui::crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ruch::lesson::Lesson;
use ruch::tui::input::Action;
use ruch::tui::{App, Options, lessons_with, render_text};

/// The lesson file of these tests: a bob on a spring, `title` and `stiffness` and `dt` as given.
fn text(title: &str, stiffness: f64, dt: f64) -> String {
    format!(
        "[lesson]\nid = \"author\"\ntitle = \"{title}\"\nsummary = \"an author's lesson\"\n\n\
         [sim]\ndimensions = 1\ndt = {dt:?}\nduration = 20.0\nview = \"phase\"\n\n\
         [[body]]\nname = \"anchor\"\nfixed = true\nposition = [0.0]\n\n\
         [[body]]\nname = \"bob\"\nmass = 1.0\nposition = [1.0]\n\n\
         [[spring]]\nbetween = [\"anchor\", \"bob\"]\nstiffness = {stiffness:?}\nrest_length = 0.0\n"
    )
}

/// The same file with dt's value unquoted text: the error `ruch check` gives at 8:6.
fn broken() -> String {
    text("A mass on a spring", 4.0, 0.05).replace("dt = 0.05", "dt = oops")
}

/// What reading the file named `lesson.toml` finds when it holds `source`.
fn read(source: &str) -> Action {
    Action::LessonFile(Box::new(Lesson::parse(source, "lesson.toml")))
}

fn app(size: (u16, u16)) -> App {
    let lesson = Lesson::parse(&text("A mass on a spring", 4.0, 0.05), "lesson.toml").unwrap();
    let (lessons, current) = lessons_with(Some(lesson));
    App::new(lessons, current, Options::default(), size)
}

fn press(app: &mut App, keys: &str) {
    for c in keys.chars() {
        app.update(&Event::Key(KeyEvent::new(
            KeyCode::Char(c),
            KeyModifiers::NONE,
        )));
    }
}

fn steps(app: &mut App, n: u64) {
    for _ in 0..n {
        app.step();
    }
}

#[test]
fn a_save_replaces_the_scene_and_keeps_the_keys_state() {
    let mut app = app((120, 40));
    // dt halved, the speed doubled, Euler's pane hidden, paused, after some steps.
    press(&mut app, "-]1 ");
    steps(&mut app, 30);
    let (generation, speed) = (app.generation(), app.speed());
    assert_eq!(app.dt(), 0.025);
    assert!(app.paused());
    app.apply(read(&text("A stiffer spring", 16.0, 0.05)));
    assert_eq!(app.lesson().title, "A stiffer spring");
    assert_eq!(app.lesson().springs[0].stiffness, 16.0);
    assert_eq!(app.time(), 0.0, "the run restarted");
    assert_eq!(app.generation(), generation + 1);
    assert_eq!(
        app.dt(),
        0.025,
        "the file's dt is as it was: dt stays halved"
    );
    assert_eq!(app.speed(), speed);
    assert!(app.paused(), "a pause stays");
    assert_eq!(app.panes(), [false, true, true, false, false]);
    assert_eq!(app.omega_dt(), Some(("ω·dt", 0.1)), "ω = 4 rad/s now");
    assert_eq!(
        app.message(),
        Some("lesson.toml reloaded: the run restarted")
    );
    // The file's own dt changed: the halving gives way.
    app.apply(read(&text("A stiffer spring", 16.0, 0.01)));
    assert_eq!(app.dt(), 0.01);
    assert_eq!(
        app.message(),
        Some("lesson.toml reloaded: the run restarted; dt is the file's new 0.01 s")
    );
    // The same text again (an editor's save of nothing new) leaves the run alone.
    steps(&mut app, 5);
    app.apply(read(&text("A stiffer spring", 16.0, 0.01)));
    assert_eq!(app.steps(), 5);
}

#[test]
fn a_run_over_starts_again_on_a_save() {
    let mut app = app((120, 40));
    let per_run = app.steps_per_run();
    steps(&mut app, per_run);
    assert!(app.paused(), "the run pauses at its end");
    app.apply(read(&text("A mass on a spring", 9.0, 0.05)));
    assert!(!app.paused(), "the new run goes, not waiting for space");
}

#[test]
fn an_invalid_save_is_shown_located_and_the_last_good_scene_runs_on() {
    let mut app = app((120, 40));
    steps(&mut app, 10);
    let error = Lesson::parse(&broken(), "lesson.toml").unwrap_err();
    assert_eq!(
        error.to_string(),
        "lesson.toml:8:6: string values must be quoted, expected literal string"
    );
    app.apply(read(&broken()));
    assert_eq!(app.failed_read(), Some(&error));
    assert_eq!(app.lesson().title, "A mass on a spring");
    assert_eq!(app.steps(), 10, "the scene was not restarted");
    steps(&mut app, 10);
    assert_eq!(app.steps(), 20, "and runs on");
    let frame = render_text(&app, 120, 40);
    assert!(frame.contains(&error.to_string()), "{frame}");
    // Keys still reach the panes while the error shows.
    press(&mut app, " ");
    assert!(app.paused());
    // The next good save clears it.
    app.apply(read(&text("A mass on a spring", 4.0, 0.05)));
    assert_eq!(app.failed_read(), None);
    assert_eq!(app.steps(), 20, "the lesson is as it was: nothing restarts");
    assert_eq!(
        app.message(),
        Some("lesson.toml reads well again: the lesson is as it was")
    );
    // Esc hides an error before it quits.
    app.apply(read(&broken()));
    app.update(&Event::Key(KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE)));
    assert_eq!((app.failed_read(), app.quit()), (None, false));
}

#[test]
fn the_failed_read_at_80x24_and_200x60() {
    for (width, height) in [(80, 24), (200, 60)] {
        let mut app = app((width, height));
        steps(&mut app, 40);
        app.apply(read(&broken()));
        insta::assert_snapshot!(
            format!("failed_read_{width}x{height}"),
            render_text(&app, width, height)
        );
    }
}

/// A folder of its own for one test, under the test target's.
fn folder(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("reload-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Saves `text` as an editor does: written beside the file, then renamed over it.
fn save(path: &std::path::Path, text: &str) {
    let swap = path.with_extension("toml.swp");
    std::fs::write(&swap, text).unwrap();
    std::fs::rename(&swap, path).unwrap();
}

/// Waits until `what` holds, or fails the test after `limit` with `why`.
fn wait_for(limit: Duration, why: &str, mut what: impl FnMut() -> bool) {
    let start = Instant::now();
    while !what() {
        assert!(start.elapsed() < limit, "{why} within {limit:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn check_watch_checks_again_on_a_save_and_ends_on_sigint_with_the_last_status() {
    let dir = folder("check-watch");
    let path = dir.join("lesson.toml");
    std::fs::write(&path, text("A mass on a spring", 4.0, 0.05)).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_ruch"))
        .args(["check", "--watch", path.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let output = Arc::new(Mutex::new(String::new()));
    let mut stdout = child.stdout.take().unwrap();
    let sink = Arc::clone(&output);
    std::thread::spawn(move || {
        let mut buf = [0u8; 4096];
        while let Ok(n) = stdout.read(&mut buf) {
            if n == 0 {
                break;
            }
            sink.lock()
                .unwrap()
                .push_str(&String::from_utf8_lossy(&buf[..n]));
        }
    });
    let shows = |text: &str, times: usize| {
        let text = text.to_owned();
        let output = Arc::clone(&output);
        move || output.lock().unwrap().matches(&text).count() >= times
    };
    let ok = format!("{}: ok: lesson \"author\"", path.display());
    let limit = Duration::from_secs(30);
    wait_for(limit, "the first round", shows(&ok, 1));
    save(&path, &broken());
    let located = format!("{}:8:6: string values must be quoted", path.display());
    wait_for(limit, "a round on the save", shows(&located, 1));
    save(&path, &text("A mass on a spring", 4.0, 0.05));
    wait_for(limit, "a round on the good save", shows(&ok, 2));
    save(&path, &broken());
    wait_for(limit, "a round on the last save", shows(&located, 2));
    let pid = rustix::process::Pid::from_child(&child);
    rustix::process::kill_process(pid, rustix::process::Signal::INT).unwrap();
    let mut status = None;
    wait_for(limit, "SIGINT ends the watch", || {
        status = child.try_wait().unwrap();
        status.is_some()
    });
    assert_eq!(status.unwrap().code(), Some(1), "the last round's status");
    let out = output.lock().unwrap().clone();
    let rounds: Vec<&str> = out.lines().filter(|l| l.starts_with("── ")).collect();
    assert_eq!(rounds.len(), 4, "{out}");
    assert!(
        rounds[0].ends_with("1 file watched; each is checked again when saved; Ctrl-C ends ──")
    );
    let saved = format!(" UTC · saved: {} ──", path.display());
    assert!(rounds[1..].iter().all(|r| r.ends_with(&saved)), "{out}");
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    assert_eq!(
        stderr,
        "ruch: 1 of 1 lesson files are invalid or make claims that do not hold\n"
    );
}

/// A save keeps the set of methods `s` chose and the panes shown, unless the file's `panes`
/// changed: then the app takes the file's.
#[test]
fn a_save_keeps_the_set_of_methods_unless_the_files_panes_changed() {
    use ruch::core::Integrator;
    let mut app = app((120, 40));
    press(&mut app, "s");
    assert_eq!(app.shown_methods(), Integrator::STIFF);
    app.apply(read(&text("A stiffer spring", 16.0, 0.05)));
    assert_eq!(app.shown_methods(), Integrator::STIFF, "kept");
    let panes = text("A stiffer spring", 16.0, 0.05)
        .replace("[sim]\n", "[sim]\npanes = [\"verlet\", \"rk4\"]\n");
    app.apply(read(&panes));
    assert_eq!(
        app.shown_methods(),
        [Integrator::VERLET, Integrator::RungeKutta4]
    );
    assert_eq!(app.sim().lane_count(), 5, "the explicit set runs");
    let frame = render_text(&app, 120, 40);
    assert!(
        frame.contains("the run restarted; the panes are the file's new ones"),
        "{frame}"
    );
}

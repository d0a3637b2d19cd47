//! The terminal app: one lesson under the three integrators, side by side, live.
//!
//! Data flows one way: [`input`] maps a terminal event to an [`Action`](input::Action),
//! [`App::apply`] applies it to the [`app`] state (and [`App::tick`] advances time), and [`view`]
//! draws the state, with [`layout`] and [`camera`] as pure geometry. This module owns the terminal and the frame
//! loop, and with it the I/O: the lesson file the app opened is watched here, and what a read of
//! it finds reaches the app as an action like a key's.

pub mod app;
pub mod camera;
pub mod history;
pub mod input;
pub mod layout;
pub mod report;
pub mod view;

use std::io::{self, Stdout};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;
use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{self, EnableMouseCapture, Event};
use ratatui::crossterm::execute;
use ratatui::crossterm::terminal::{EnterAlternateScreen, disable_raw_mode, enable_raw_mode};
use ratatui::layout::Rect;
use ratatui::widgets::Widget;

pub use app::{App, Options};
use input::{Action, Mode, action_for};
use signal_hook::consts::{SIGABRT, SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGTSTP};

use crate::lesson::{BUILTIN, Lesson, builtin, escape_controls};
use crate::watch::Watch;

/// The frame rate cap.
const FRAME: Duration = Duration::from_micros(16_667);
/// The longest a tick steps the simulation: half a frame, the rest left for drawing.
const TICK_WORK: Duration = Duration::from_micros(8_333);

/// The lesson the app opens with when none is named.
pub const DEFAULT_LESSON: &str = "oscillator";

/// The built-in lessons, with `extra` (a lesson from a file) first if given; and the index of
/// the lesson to open.
pub fn lessons_with(extra: Option<Lesson>) -> (Vec<Lesson>, usize) {
    let mut lessons: Vec<Lesson> = BUILTIN.iter().filter_map(|(id, _)| builtin(id)).collect();
    let default = lessons
        .iter()
        .position(|l| l.id == DEFAULT_LESSON)
        .unwrap_or(0);
    match extra {
        Some(lesson) => match lessons
            .iter()
            .position(|l| l.id == lesson.id && l.origin == lesson.origin)
        {
            Some(index) => (lessons, index),
            None => {
                lessons.insert(0, lesson);
                (lessons, 0)
            }
        },
        None => (lessons, default),
    }
}

/// The lesson file the app opened: read again when it is saved, and on `r`.
pub struct LessonFile {
    path: PathBuf,
    /// The origin of the lessons read from it, as [`Lesson::from_file`] names them.
    origin: String,
    watch: Option<Watch>,
}

impl LessonFile {
    /// `path`, watched for saves; when its directory cannot be watched, only `r` reads it again,
    /// and the second value says why.
    pub fn watch(path: PathBuf) -> (Self, Option<String>) {
        let (watch, why) = match Watch::new(std::slice::from_ref(&path)) {
            Ok(watch) => (Some(watch), None),
            Err(why) => (None, Some(why)),
        };
        let origin = escape_controls(&path.display().to_string());
        (
            Self {
                path,
                origin,
                watch,
            },
            why,
        )
    }

    /// Whether the file was saved since the last look (which does not wait).
    fn saved(&mut self) -> bool {
        self.watch
            .as_mut()
            .is_some_and(|watch| !watch.saved(Duration::ZERO).is_empty())
    }

    /// The file read again, as the action that brings it to the app.
    fn read(&self) -> Action {
        Action::LessonFile(Box::new(Lesson::from_file(&self.path)))
    }
}

/// Draws the app into a plain-text frame of `width` × `height`: what `ruch snapshot` prints.
pub fn render_text(app: &App, width: u16, height: u16) -> String {
    let area = Rect::new(0, 0, width, height);
    let mut buf = Buffer::empty(area);
    app.render(area, &mut buf);
    buffer_text(&buf)
}

/// The symbols of a buffer, one line per row.
pub fn buffer_text(buf: &Buffer) -> String {
    let area = buf.area;
    let mut text = String::with_capacity((area.width as usize + 1) * area.height as usize);
    for y in area.top()..area.bottom() {
        let mut skip = 0;
        for x in area.left()..area.right() {
            if skip > 0 {
                skip -= 1;
                continue;
            }
            let symbol = buf[(x, y)].symbol();
            text.push_str(symbol);
            skip = cells(symbol).saturating_sub(1);
        }
        text.push('\n');
    }
    text
}

/// The terminal cells `text` takes (a wide character two), as ratatui lays it out.
pub fn cells(text: &str) -> usize {
    ratatui::text::Span::raw(text).width()
}

/// Puts the terminal back: raw mode off, main screen, no mouse capture, cursor shown.
fn restore_terminal() {
    let _ = disable_raw_mode();
    // Straight to the descriptor, not through std's stdout: the signal thread restores while the
    // main thread may hold stdout's lock for good.
    let _ = rustix::io::write(rustix::stdio::stdout(), RESTORE);
}

/// What [`restore_terminal`] writes, as bytes: mouse capture off (every mode crossterm turns on),
/// the main screen, the cursor shown.
const RESTORE: &[u8] =
    b"\x1b[?1006l\x1b[?1015l\x1b[?1003l\x1b[?1002l\x1b[?1000l\x1b[?1049l\x1b[?25h";

/// The terminal's modes before raw mode, for [`restore_on_abort`].
static COOKED: OnceLock<rustix::termios::Termios> = OnceLock::new();

/// An abort (a failed allocation ends the process so, with no unwinding and no panic hook) still
/// puts the terminal back, from the handler of SIGABRT, which then ends the process by the
/// signal's default action (as an `abort()` would once the handler returned; a SIGABRT sent by
/// `kill` would not end it otherwise). A signal handler may only make system calls: the bytes of
/// [`RESTORE`] are written, and the modes read before raw mode set again.
fn restore_on_abort() -> io::Result<()> {
    if let Ok(modes) = rustix::termios::tcgetattr(rustix::stdio::stdin()) {
        let _ = COOKED.set(modes);
    }
    let restore = || {
        let _ = rustix::io::write(rustix::stdio::stdout(), RESTORE);
        if let Some(modes) = COOKED.get() {
            let now = rustix::termios::OptionalActions::Now;
            let _ = rustix::termios::tcsetattr(rustix::stdio::stdin(), now, modes);
        }
        let _ = signal_hook::low_level::emulate_default_handler(SIGABRT);
    };
    // SAFETY: the action makes system calls, reads a static that is set before it is registered
    // and calls signal-hook's async-signal-safe emulation of the default action: nothing that
    // may not run in a signal handler.
    unsafe { signal_hook::low_level::register(SIGABRT, restore) }?;
    Ok(())
}

/// Raw mode, the alternate screen and mouse capture.
fn enter_terminal() -> io::Result<()> {
    enable_raw_mode()?;
    execute!(io::stdout(), EnterAlternateScreen, EnableMouseCapture)
}

/// The signals that end the app: the terminal is restored first, then the process exits with
/// 128 + the signal, as the shell expects.
const ENDING: [i32; 4] = [SIGTERM, SIGINT, SIGHUP, SIGQUIT];

/// Takes the ending signals on a thread of their own, which restores the terminal and ends the
/// process: the frame loop may be stuck inside crossterm, whose poll spins on a terminal that has
/// gone (a closed tab), and the app must end all the same.
fn end_on_signals() -> io::Result<()> {
    let mut signals = signal_hook::iterator::Signals::new(ENDING)?;
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            restore_terminal();
            std::process::exit(128 + signal);
        }
    });
    Ok(())
}

/// SIGTSTP, noted by a handler and taken by the frame loop, which looks at least every
/// [`SIGNAL_POLL`].
struct Suspend(Arc<AtomicBool>);

impl Suspend {
    fn register() -> io::Result<Self> {
        let flag = Arc::new(AtomicBool::new(false));
        signal_hook::flag::register(SIGTSTP, Arc::clone(&flag))?;
        Ok(Self(flag))
    }

    fn take(&self) -> bool {
        self.0.swap(false, Ordering::Relaxed)
    }
}

/// The longest the loop waits for input before it looks at the signals again.
const SIGNAL_POLL: Duration = Duration::from_millis(100);

/// The terminal in raw mode on the alternate screen with mouse capture, restored when dropped,
/// on panic, on an ending signal and while suspended.
struct Session {
    terminal: Terminal<CrosstermBackend<Stdout>>,
    suspend: Suspend,
}

impl Session {
    fn start() -> io::Result<Self> {
        end_on_signals()?;
        restore_on_abort()?;
        let suspend = Suspend::register()?;
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            restore_terminal();
            previous(info);
        }));
        let started =
            enter_terminal().and_then(|()| Terminal::new(CrosstermBackend::new(io::stdout())));
        match started {
            Ok(terminal) => Ok(Self { terminal, suspend }),
            Err(e) => {
                restore_terminal();
                Err(e)
            }
        }
    }

    /// Ctrl-Z or SIGTSTP: the shell gets its terminal back while ruch is stopped; on `fg` the
    /// app takes the screen again and redraws it whole.
    fn suspend(&mut self) -> io::Result<()> {
        restore_terminal();
        signal_hook::low_level::emulate_default_handler(SIGTSTP)?;
        enter_terminal()?;
        self.terminal.clear()
    }

    /// Waits up to `timeout` for an event, minding a suspension.
    fn wait(&mut self, timeout: Duration) -> io::Result<Wake> {
        if self.suspend.take() {
            self.suspend()?;
            return Ok(Wake::Resumed);
        }
        if event::poll(timeout.min(SIGNAL_POLL))? {
            event::read().map(Wake::Event)
        } else {
            Ok(Wake::Nothing)
        }
    }
}

/// Why [`Session::wait`] returned.
enum Wake {
    Event(Event),
    /// Back from a suspension: the screen must be drawn again.
    Resumed,
    Nothing,
}

impl Drop for Session {
    fn drop(&mut self) {
        restore_terminal();
    }
}

/// What the screen shows while a lesson's scene is prepared (a big lesson takes seconds).
fn loading(lesson: &Lesson, frame: &mut ratatui::Frame) {
    let text = format!(
        "preparing {} ({} bodies, {} springs) — q quits",
        lesson.title,
        lesson.bodies.len(),
        lesson.springs.len()
    );
    let area = frame.area();
    let [_, middle, _] = ratatui::layout::Layout::vertical([
        ratatui::layout::Constraint::Fill(1),
        ratatui::layout::Constraint::Length(2),
        ratatui::layout::Constraint::Fill(1),
    ])
    .areas(area);
    frame.render_widget(
        ratatui::widgets::Paragraph::new(text)
            .centered()
            .wrap(ratatui::widgets::Wrap { trim: true }),
        middle,
    );
}

/// Runs the app until the user quits (an ending signal ends the process, see
/// [`end_on_signals`]), reading `file` again when it is saved and on `r` while its lesson runs.
pub fn run(
    lessons: Vec<Lesson>,
    current: usize,
    options: Options,
    mut file: Option<LessonFile>,
) -> io::Result<()> {
    let mut session = Session::start()?;
    let size = session.terminal.size()?;
    let first = lessons[current].clone();
    // The scene is prepared off the loop, so that keys and signals are heard meanwhile.
    let (sender, prepared) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = sender.send(App::new(
            lessons,
            current,
            options,
            (size.width, size.height),
        ));
    });
    let mut app = loop {
        session.terminal.draw(|frame| loading(&first, frame))?;
        match prepared.try_recv() {
            Ok(app) => break app,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                return Err(io::Error::other("the lesson could not be prepared"));
            }
            Err(std::sync::mpsc::TryRecvError::Empty) => {}
        }
        if let Wake::Event(event) = session.wait(FRAME)?
            && matches!(
                action_for(&event, Mode::Panes, 0),
                Some(Action::Quit | Action::Escape)
            )
        {
            return Ok(());
        }
    };
    let mut last = Instant::now();
    loop {
        if app.quit() {
            return Ok(());
        }
        session
            .terminal
            .draw(|frame| frame.render_widget(&app, frame.area()))?;
        // Running, events are taken until the next frame is due, and every event already waiting
        // even when the frame is late (a slow step or a slow draw must not deafen the app to
        // `q`); paused, the app waits for one (looking at the signals every SIGNAL_POLL) and
        // takes no CPU.
        let deadline = last + FRAME;
        loop {
            let wait = if app.is_idle() {
                SIGNAL_POLL
            } else {
                deadline.saturating_duration_since(Instant::now())
            };
            let done = match session.wait(wait)? {
                Wake::Event(event) => match action_for(&event, app.mode(), app.panes().len()) {
                    Some(Action::Suspend) => {
                        session.suspend()?;
                        true
                    }
                    Some(action) => {
                        let reset = action == Action::Reset;
                        app.apply(action);
                        // `r` reads the file again too: where no save is heard (a network file
                        // system, a directory that could not be watched) it is the way.
                        if let Some(file) = &file
                            && reset
                            && app.lesson().origin == file.origin
                        {
                            app.apply(file.read());
                        }
                        app.quit() || app.is_idle()
                    }
                    None => app.quit() || app.is_idle(),
                },
                Wake::Resumed => true,
                Wake::Nothing => !app.is_idle(),
            };
            if let Some(file) = &mut file
                && file.saved()
            {
                app.apply(file.read());
                break;
            }
            if done {
                break;
            }
        }
        let now = Instant::now();
        app.tick_until(now - last, Some(now + TICK_WORK));
        last = now;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `r` knows the lesson of the file by its origin: a file whose name has control and format
    /// characters names the lessons read from it as their origin does, escaped both.
    #[test]
    fn a_lesson_files_origin_is_its_lessons_whatever_its_name() {
        let dir = std::env::temp_dir().join(format!("ruch-tui-origin-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a\u{1b}[31m\u{202e}\n.toml");
        std::fs::copy("docs/examples/my-oscillator.toml", &path).unwrap();
        let (file, _) = LessonFile::watch(path.clone());
        let lesson = Lesson::from_file(&path).unwrap();
        assert_eq!(file.origin, lesson.origin);
        assert!(file.origin.ends_with("a\\u{1b}[31m\\u{202e}\\n.toml"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

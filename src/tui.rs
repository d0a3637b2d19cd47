//! The terminal app: one lesson under the three integrators, side by side, live.
//!
//! Data flows one way: [`input`] maps a terminal event to an [`Action`](input::Action),
//! [`update`] applies it to the [`app`] state (and advances time), and [`view`] draws the state,
//! with [`layout`] and [`camera`] as pure geometry. This module owns the terminal and the frame
//! loop.

pub mod app;
pub mod camera;
pub mod history;
pub mod input;
pub mod layout;
pub mod report;
pub mod update;
pub mod view;

use std::io::{self, Stdout};
use std::time::{Duration, Instant};

use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;
use ratatui::buffer::Buffer;
use ratatui::crossterm::event::{self, DisableMouseCapture, EnableMouseCapture};
use ratatui::crossterm::execute;
use ratatui::crossterm::terminal::{
    EnterAlternateScreen, LeaveAlternateScreen, disable_raw_mode, enable_raw_mode,
};
use ratatui::layout::Rect;
use ratatui::widgets::Widget;

pub use app::{App, Options};

use crate::lesson::{BUILTIN, Lesson, builtin};

/// The frame rate cap.
const FRAME: Duration = Duration::from_micros(16_667);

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
            skip = unicode_width(symbol).saturating_sub(1);
        }
        text.push('\n');
    }
    text
}

fn unicode_width(symbol: &str) -> usize {
    ratatui::text::Span::raw(symbol).width()
}

/// Puts the terminal back: raw mode off, main screen, no mouse capture, cursor shown.
fn restore_terminal() {
    let _ = disable_raw_mode();
    let _ = execute!(
        io::stdout(),
        DisableMouseCapture,
        LeaveAlternateScreen,
        ratatui::crossterm::cursor::Show
    );
}

/// The terminal in raw mode on the alternate screen with mouse capture, restored when dropped
/// and on panic.
struct Session {
    terminal: Terminal<CrosstermBackend<Stdout>>,
}

impl Session {
    fn start() -> io::Result<Self> {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            restore_terminal();
            previous(info);
        }));
        enable_raw_mode()?;
        let started = execute!(io::stdout(), EnterAlternateScreen, EnableMouseCapture)
            .and_then(|()| Terminal::new(CrosstermBackend::new(io::stdout())));
        match started {
            Ok(terminal) => Ok(Self { terminal }),
            Err(e) => {
                restore_terminal();
                Err(e)
            }
        }
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        restore_terminal();
    }
}

/// Runs the app until the user quits.
pub fn run(lessons: Vec<Lesson>, current: usize, options: Options) -> io::Result<()> {
    let mut session = Session::start()?;
    let size = session.terminal.size()?;
    let mut app = App::new(lessons, current, options, (size.width, size.height));
    let mut last = Instant::now();
    while !app.quit {
        session
            .terminal
            .draw(|frame| frame.render_widget(&app, frame.area()))?;
        let deadline = last + FRAME;
        // Paused, the app sleeps in `read` until something happens: no CPU.
        if app.is_idle() {
            app.update(&event::read()?);
            last = Instant::now();
        } else {
            while let Some(wait) = deadline.checked_duration_since(Instant::now()) {
                if !event::poll(wait)? {
                    break;
                }
                app.update(&event::read()?);
                if app.quit || app.is_idle() {
                    break;
                }
            }
        }
        while event::poll(Duration::ZERO)? {
            app.update(&event::read()?);
        }
        let now = Instant::now();
        app.tick(now - last);
        last = now;
    }
    Ok(())
}

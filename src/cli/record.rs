//! `ruch record`: the app's frames as an asciicast v2 recording, drawn by the same code as the app
//! and `ruch snapshot`, with key presses at given times, so that a lesson's run can go into slides
//! or a README without a screen capture.

use std::cell::RefCell;
use std::io::Write;
use std::rc::Rc;
use std::time::Duration;

use clap::Args;
use ratatui::Terminal;
use ratatui::TerminalOptions;
use ratatui::Viewport;
use ratatui::backend::CrosstermBackend;
use ratatui::crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use ratatui::layout::Rect;
use serde::Serialize;

use super::Error;
use super::values;
use crate::core::ContactModel;
use crate::tui::{App, Options, lessons_with};
use crate::units::short;

#[derive(Debug, Args)]
pub struct RecordArgs {
    /// A built-in lesson id or a path to a lesson file.
    pub lesson: String,
    /// Seconds to record (of the app's own time, at speed ×1 unless a key changes it).
    #[arg(long, value_name = "S", default_value_t = 10.0, value_parser = values::recording_seconds)]
    pub time: f64,
    /// Frames per second.
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=60))]
    pub fps: u32,
    /// Terminal size, columns × rows.
    #[arg(long, value_name = "WxH", default_value = "120x40", value_parser = values::terminal_size)]
    pub size: (u16, u16),
    /// Keys pressed during the recording, as SECONDS:KEY, e.g. "2:+ 4.5:c 6:space"; a key is one
    /// character or space, tab, backtab, enter, esc, up, down, left, right, pgup, pgdn.
    #[arg(long, value_name = "KEYS", default_value = "", value_parser = parse_keys)]
    pub keys: Keys,
    /// Draw with plain ASCII markers.
    #[arg(long)]
    pub ascii: bool,
    /// The contact model of a lesson with collisions (default: its `[sim] contact`).
    #[arg(long, value_name = "MODEL", value_parser = values::contact_model())]
    pub contact: Option<ContactModel>,
}

/// The longest slice of time the app is advanced by at once, within its own catch-up limit.
const TICK: f64 = 0.05;

/// The most cells (frames × columns × rows) a recording draws: each costs the drawing and
/// the diff of a cell, and at most a few bytes of output (docs/cli.md gives the time and the
/// size at the limit).
const MAX_RECORDED_CELLS: u64 = 100_000_000;

/// The first line of an asciicast v2 file.
#[derive(Serialize)]
struct Header<'a> {
    version: u8,
    width: u16,
    height: u16,
    title: String,
    env: Env<'a>,
}

#[derive(Serialize)]
struct Env<'a> {
    #[serde(rename = "TERM")]
    term: &'a str,
}

/// What the terminal was sent since the last frame.
#[derive(Clone, Default)]
struct Screen(Rc<RefCell<Vec<u8>>>);

impl Screen {
    fn take(&self) -> Vec<u8> {
        std::mem::take(&mut self.0.borrow_mut())
    }
}

impl Write for Screen {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.0.borrow_mut().extend_from_slice(bytes);
        Ok(bytes.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// One key pressed at a time of the recording.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeyAt {
    pub seconds: f64,
    pub code: KeyCode,
}

/// The keys of a recording, in time order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Keys(pub Vec<KeyAt>);

/// `--keys "1.5:+ 3:space 4:c"`: seconds, a colon, then a key — one character, or `space`,
/// `tab`, `backtab`, `enter`, `esc`, `up`, `down`, `left`, `right`, `pgup`, `pgdn`.
pub fn parse_keys(text: &str) -> Result<Keys, String> {
    let mut keys: Vec<KeyAt> = text
        .split([' ', ','])
        .filter(|entry| !entry.is_empty())
        .map(|entry| {
            let (time, key) = entry
                .split_once(':')
                .ok_or_else(|| format!("{entry:?}: expected SECONDS:KEY, e.g. 2.5:+"))?;
            let seconds = time
                .parse::<f64>()
                .ok()
                .filter(|s| s.is_finite() && *s >= 0.0)
                .ok_or_else(|| format!("{entry:?}: {time:?} is not a time in seconds >= 0"))?;
            let code = match key {
                "space" => KeyCode::Char(' '),
                "tab" => KeyCode::Tab,
                "backtab" => KeyCode::BackTab,
                "enter" => KeyCode::Enter,
                "esc" => KeyCode::Esc,
                "up" => KeyCode::Up,
                "down" => KeyCode::Down,
                "left" => KeyCode::Left,
                "right" => KeyCode::Right,
                "pgup" => KeyCode::PageUp,
                "pgdn" => KeyCode::PageDown,
                _ => {
                    let mut chars = key.chars();
                    match (chars.next(), chars.next()) {
                        (Some(c), None) => KeyCode::Char(c),
                        _ => return Err(format!("{entry:?}: unknown key {key:?}")),
                    }
                }
            };
            Ok(KeyAt { seconds, code })
        })
        .collect::<Result<_, String>>()?;
    keys.sort_by(|a, b| a.seconds.total_cmp(&b.seconds));
    Ok(Keys(keys))
}

/// The frames of a recording after the first, refused before any work when there are none
/// (for a time > 0) or when all of them hold more than [`MAX_RECORDED_CELLS`].
fn frames(args: &RecordArgs) -> Result<u64, Error> {
    let frames = (args.time * f64::from(args.fps)).round() as u64;
    if args.time > 0.0 && frames == 0 {
        return Err(Error::Invalid(format!(
            "--time {} s at {} frames per second records no frame after the first",
            short(args.time),
            args.fps
        )));
    }
    let (width, height) = args.size;
    let cells = (frames + 1) * u64::from(width) * u64::from(height);
    if cells > MAX_RECORDED_CELLS {
        return Err(Error::Invalid(format!(
            "--time {} --fps {} --size {width}x{height}: {} frames of {} cells are {} cells; a \
             recording draws at most {MAX_RECORDED_CELLS:e} (a shorter time, fewer frames per \
             second or a smaller size)",
            short(args.time),
            args.fps,
            frames + 1,
            u32::from(width) * u32::from(height),
            crate::units::significant(cells as f64, 3)
        )));
    }
    Ok(frames)
}

pub(super) fn record(args: &RecordArgs, out: &mut impl Write) -> Result<(), Error> {
    let frames = frames(args)?;
    let lesson = crate::lesson::Lesson::find(&args.lesson)?;
    // At speed ×1 and the lesson's dt, as the recording starts; keys that speed the run up are
    // held to the app's own budget of work a tick.
    let steps =
        crate::scene::steps_for(args.time, lesson.dt).map_err(|e| Error::Invalid(e.to_string()))?;
    let asked = format!("--time {}", short(args.time));
    super::screen::within_work(&lesson, steps, &asked, "a recording", &[])?;
    super::contact_override(&lesson, args.contact)?;
    let (lessons, current) = lessons_with(Some(lesson));
    let (width, height) = args.size;
    let mut app = App::new(
        lessons,
        current,
        Options {
            ascii: args.ascii,
            contact: args.contact,
            ..Options::default()
        },
        args.size,
    );
    let header = Header {
        version: 2,
        width,
        height,
        title: format!("ruch: {}", app.lesson().title),
        env: Env {
            term: "xterm-256color",
        },
    };
    writeln!(
        out,
        "{}",
        serde_json::to_string(&header).map_err(std::io::Error::from)?
    )?;
    // The app draws through crossterm into memory, exactly the bytes a terminal would get.
    let screen = Screen::default();
    let mut terminal = Terminal::with_options(
        CrosstermBackend::new(screen.clone()),
        TerminalOptions {
            viewport: Viewport::Fixed(Rect::new(0, 0, width, height)),
        },
    )?;
    // A clean screen first (written directly: ratatui's clear would ask the terminal where its
    // cursor is, and there is no terminal).
    terminal.hide_cursor()?;
    terminal.backend_mut().write_all(b"\x1b[2J\x1b[H")?;
    let mut keys = args.keys.0.iter().peekable();
    let mut t = 0.0;
    for frame in 0..=frames {
        t = frame as f64 / f64::from(args.fps);
        if frame > 0 {
            let mut owed = 1.0 / f64::from(args.fps);
            while owed > 1e-12 {
                let slice = owed.min(TICK);
                app.tick(Duration::from_secs_f64(slice));
                owed -= slice;
            }
        }
        while let Some(key) = keys.next_if(|k| k.seconds <= t + 1e-9) {
            app.update(&Event::Key(KeyEvent::new(key.code, KeyModifiers::NONE)));
        }
        terminal.draw(|f| f.render_widget(&app, f.area()))?;
        write_event(out, t, &screen.take())?;
        if app.quit() {
            break;
        }
    }
    // The player's terminal is left as it was found: attributes reset, the cursor shown.
    terminal.show_cursor()?;
    terminal.backend_mut().write_all(b"\x1b[0m")?;
    terminal.backend_mut().flush()?;
    write_event(out, t, &screen.take())?;
    Ok(())
}

/// One output event of the cast: `bytes` written at `t` seconds.
fn write_event(out: &mut impl Write, t: f64, bytes: &[u8]) -> Result<(), Error> {
    let event = ((t * 1e6).round() / 1e6, "o", String::from_utf8_lossy(bytes));
    writeln!(
        out,
        "{}",
        serde_json::to_string(&event).map_err(std::io::Error::from)?
    )?;
    Ok(())
}

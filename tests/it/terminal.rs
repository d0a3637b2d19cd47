//! The app in a real pseudo-terminal: a signal that ends it leaves the terminal as it found it
//! (cooked mode, main screen, no mouse capture, cursor shown), and the exit status says which
//! signal it was; `q` ends it whatever a frame costs.

use std::io::{Read, Write};
use std::os::fd::AsFd;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rustix::pty::{OpenptFlags, grantpt, openpt, ptsname, unlockpt};
use rustix::termios::{LocalModes, Winsize, tcgetattr, tcsetwinsize};

/// Waits until `what` holds or `limit` passes.
fn eventually(limit: Duration, mut what: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < limit {
        if what() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    what()
}

fn count(haystack: &[u8], needle: &[u8]) -> usize {
    haystack
        .windows(needle.len())
        .filter(|w| *w == needle)
        .count()
}

/// The app in a pseudo-terminal of 100×30, and everything it has written.
struct Pty {
    slave: std::fs::File,
    keyboard: std::fs::File,
    output: Arc<Mutex<Vec<u8>>>,
    child: Child,
}

impl Pty {
    /// Starts `ruch args…` and waits for its first frame.
    fn start(args: &[&str]) -> Self {
        Self::start_in(Path::new("."), args)
    }

    /// Starts `ruch args…` in the folder `cwd` and waits for its first frame.
    fn start_in(cwd: &Path, args: &[&str]) -> Self {
        // Close-on-exec: the other tests of this binary start processes at the same time, which
        // must not inherit the terminal.
        let master =
            openpt(OpenptFlags::RDWR | OpenptFlags::NOCTTY | OpenptFlags::CLOEXEC).unwrap();
        grantpt(&master).unwrap();
        unlockpt(&master).unwrap();
        let name = ptsname(&master, Vec::new()).unwrap();
        let slave = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(name.to_str().unwrap())
            .unwrap();
        let size = Winsize {
            ws_row: 30,
            ws_col: 100,
            ws_xpixel: 0,
            ws_ypixel: 0,
        };
        tcsetwinsize(&slave, size).unwrap();
        assert!(cooked(&slave), "a new pseudo-terminal starts cooked");
        let child = Command::new(env!("CARGO_BIN_EXE_ruch"))
            .args(args)
            .current_dir(cwd)
            .env("TERM", "xterm-256color")
            .stdin(Stdio::from(slave.try_clone().unwrap()))
            .stdout(Stdio::from(slave.try_clone().unwrap()))
            .stderr(Stdio::from(slave.try_clone().unwrap()))
            .spawn()
            .unwrap();
        // Read everything the app writes, or it blocks on a full pseudo-terminal.
        let output = Arc::new(Mutex::new(Vec::new()));
        let keyboard = std::fs::File::from(master);
        let mut reader = keyboard.try_clone().unwrap();
        let sink = Arc::clone(&output);
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = reader.read(&mut buf) {
                if n == 0 {
                    break;
                }
                sink.lock().unwrap().extend_from_slice(&buf[..n]);
            }
        });
        let mut pty = Self {
            slave,
            keyboard,
            output,
            child,
        };
        if !pty.shows(Duration::from_secs(20), "Verlet") {
            let _ = pty.child.kill();
            panic!("the app never drew a frame");
        }
        assert!(!cooked(&pty.slave), "the app runs the terminal in raw mode");
        pty
    }

    /// Whether the app has written `text` (after entering the alternate screen) within `limit`.
    fn shows(&self, limit: Duration, text: &str) -> bool {
        eventually(limit, || {
            let out = self.output.lock().unwrap();
            count(&out, b"\x1b[?1049h") > 0 && count(&out, text.as_bytes()) > 0
        })
    }

    /// Whether the screen, as a terminal draws what the app wrote, holds `text` within `limit`:
    /// the app writes only the cells that changed, so a new text is seldom in its bytes whole.
    fn screen_shows(&self, limit: Duration, text: &str) -> bool {
        eventually(limit, || {
            let size = |n: u16| std::num::NonZero::new(n).unwrap();
            let mut screen = vt100::Parser::new(size(30), size(100), 0);
            screen.process(&self.output.lock().unwrap());
            screen.screen().contents().contains(text)
        })
    }

    fn type_keys(&mut self, keys: &str) {
        for key in keys.bytes() {
            self.keyboard.write_all(&[key]).unwrap();
            std::thread::sleep(Duration::from_millis(30));
        }
    }

    /// The exit status within `limit`; the app is killed and the test fails after it.
    fn ended_within(&mut self, limit: Duration, why: &str) -> ExitStatus {
        let mut status = None;
        let ended = eventually(limit, || {
            status = self.child.try_wait().unwrap();
            status.is_some()
        });
        if !ended {
            let _ = self.child.kill();
            panic!("{why} did not end the app within {limit:?}");
        }
        status.unwrap()
    }

    /// What the app wrote last puts the screen back: main screen, mouse off, cursor on.
    fn screen_restored(&self) -> bool {
        eventually(Duration::from_secs(2), || {
            let out = self.output.lock().unwrap();
            let last_enter = out
                .windows(8)
                .rposition(|w| w == b"\x1b[?1049h")
                .unwrap_or(0);
            let tail = &out[last_enter..];
            count(tail, b"\x1b[?1049l") == 1
                && count(tail, b"\x1b[?1000l") == 1
                && count(tail, b"\x1b[?25h") >= 1
        })
    }
}

fn cooked(fd: &std::fs::File) -> bool {
    let modes = tcgetattr(fd.as_fd()).unwrap().local_modes;
    modes.contains(LocalModes::ICANON) && modes.contains(LocalModes::ECHO)
}

#[test]
fn sigterm_restores_the_terminal_and_exits_143() {
    let mut pty = Pty::start(&[]);
    let pid = rustix::process::Pid::from_child(&pty.child);
    rustix::process::kill_process(pid, rustix::process::Signal::TERM).unwrap();
    let status = pty.ended_within(Duration::from_secs(10), "SIGTERM");
    assert_eq!(status.code(), Some(128 + 15), "exit status 128 + SIGTERM");
    assert!(cooked(&pty.slave), "cooked mode again after SIGTERM");
    assert!(pty.screen_restored());
}

/// dt halved eight times and the speed doubled nine: a tick owes far more steps than a frame
/// has time for, and `q` must still be read within a frame or two.
#[test]
fn q_quits_while_every_frame_is_late() {
    let mut pty = Pty::start(&["tui", "oscillator"]);
    pty.type_keys("--------]]]]]]]]]");
    assert!(
        pty.shows(Duration::from_secs(60), "are over"),
        "the run never reached its end"
    );
    pty.type_keys(" ");
    std::thread::sleep(Duration::from_millis(500));
    pty.type_keys("q");
    let status = pty.ended_within(Duration::from_secs(5), "q");
    assert_eq!(status.code(), Some(0));
    assert!(cooked(&pty.slave), "cooked mode again after q");
    assert!(pty.screen_restored());
}

/// An abort ends the process without unwinding (a failed allocation aborts so): the terminal is
/// put back all the same, and the status is the abort's.
#[test]
fn an_abort_restores_the_terminal() {
    let mut pty = Pty::start(&[]);
    let pid = rustix::process::Pid::from_child(&pty.child);
    rustix::process::kill_process(pid, rustix::process::Signal::ABORT).unwrap();
    let status = pty.ended_within(Duration::from_secs(10), "SIGABRT");
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(status.signal(), Some(6), "ended by SIGABRT");
    assert!(cooked(&pty.slave), "cooked mode again after SIGABRT");
    assert!(pty.screen_restored());
}

/// The lesson author's loop in a real terminal: a save of the lesson file the app opened shows
/// the new lesson, an invalid one its located error over the panes, and `r` reads the file where
/// no save is heard.
#[test]
fn a_saved_lesson_file_is_read_again_under_the_running_app() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("terminal-reload");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("lesson.toml");
    let lesson = std::fs::read_to_string("docs/examples/my-oscillator.toml").unwrap();
    std::fs::write(&path, &lesson).unwrap();
    // Named from its folder, so that its errors name it in a few columns whatever the folder's
    // path.
    let mut pty = Pty::start_in(&dir, &["lesson.toml"]);
    // Saved as an editor does: written beside the file, then renamed over it.
    let save = |text: &str| {
        let swap = dir.join(".lesson.toml.swp");
        std::fs::write(&swap, text).unwrap();
        std::fs::rename(&swap, &path).unwrap();
    };
    // The first save after the lesson is shown, so that it is heard by the watch and not read
    // with the first look.
    assert!(
        pty.screen_shows(Duration::from_secs(20), "A mass on a spring"),
        "the lesson's title"
    );
    save(&lesson.replace("A mass on a spring", "A saved spring"));
    assert!(
        pty.screen_shows(Duration::from_secs(20), "A saved spring"),
        "the saved lesson's title"
    );
    save(&lesson.replace("dt = 0.05", "dt = oops"));
    assert!(
        pty.screen_shows(Duration::from_secs(20), "lesson.toml:9:6: "),
        "the located error"
    );
    // Written in place through a hard link in another folder, whose events do not reach the
    // watch on the file's folder: `r` reads the file all the same.
    let elsewhere = dir.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let alias = elsewhere.join("alias.toml");
    std::fs::hard_link(&path, &alias).unwrap();
    std::fs::write(&alias, lesson.replace("A mass on a spring", "Read on r")).unwrap();
    assert!(
        !pty.screen_shows(Duration::from_secs(1), "Read on r"),
        "no save was heard"
    );
    pty.type_keys("r");
    assert!(pty.screen_shows(Duration::from_secs(20), "Read on r"));
    pty.type_keys("q");
    let status = pty.ended_within(Duration::from_secs(5), "q");
    assert_eq!(status.code(), Some(0));
    assert!(pty.screen_restored());
}

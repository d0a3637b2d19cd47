//! The app in a real pseudo-terminal: a signal that ends it leaves the terminal as it found it
//! (cooked mode, main screen, no mouse capture, cursor shown), and the exit status says which
//! signal it was.

use std::io::Read;
use std::os::fd::AsFd;
use std::process::{Command, Stdio};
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

#[test]
fn sigterm_restores_the_terminal_and_exits_143() {
    // Close-on-exec: the other tests of this binary start processes at the same time, which must
    // not inherit the terminal.
    let master = openpt(OpenptFlags::RDWR | OpenptFlags::NOCTTY | OpenptFlags::CLOEXEC).unwrap();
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
    let cooked = |fd: &std::fs::File| {
        let modes = tcgetattr(fd.as_fd()).unwrap().local_modes;
        modes.contains(LocalModes::ICANON) && modes.contains(LocalModes::ECHO)
    };
    assert!(cooked(&slave), "a new pseudo-terminal starts cooked");

    let mut child = Command::new(env!("CARGO_BIN_EXE_ruch"))
        .env("TERM", "xterm-256color")
        .stdin(Stdio::from(slave.try_clone().unwrap()))
        .stdout(Stdio::from(slave.try_clone().unwrap()))
        .stderr(Stdio::from(slave.try_clone().unwrap()))
        .spawn()
        .unwrap();
    // Read everything the app writes, or it blocks on a full pseudo-terminal.
    let output = Arc::new(Mutex::new(Vec::new()));
    let mut reader = std::fs::File::from(master);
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
    let drawn = eventually(Duration::from_secs(20), || {
        let out = output.lock().unwrap();
        count(&out, b"\x1b[?1049h") > 0 && count(&out, "Verlet".as_bytes()) > 0
    });
    if !drawn {
        let _ = child.kill();
        panic!("the app never drew a frame");
    }
    assert!(!cooked(&slave), "the app runs the terminal in raw mode");

    let pid = rustix::process::Pid::from_child(&child);
    rustix::process::kill_process(pid, rustix::process::Signal::TERM).unwrap();
    let mut status = None;
    let ended = eventually(Duration::from_secs(10), || {
        status = child.try_wait().unwrap();
        status.is_some()
    });
    if !ended {
        let _ = child.kill();
        panic!("SIGTERM did not end the app within 10 s");
    }
    assert_eq!(
        status.unwrap().code(),
        Some(128 + 15),
        "exit status 128 + SIGTERM"
    );
    assert!(cooked(&slave), "cooked mode again after SIGTERM");
    // What the app wrote last puts the screen back: main screen, mouse off, cursor on.
    assert!(eventually(Duration::from_secs(2), || {
        let out = output.lock().unwrap();
        let last_enter = out
            .windows(8)
            .rposition(|w| w == b"\x1b[?1049h")
            .unwrap_or(0);
        let tail = &out[last_enter..];
        count(tail, b"\x1b[?1049l") == 1
            && count(tail, b"\x1b[?1000l") == 1
            && count(tail, b"\x1b[?25h") >= 1
    }));
}

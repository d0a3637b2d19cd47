//! Hostile input and faults (issue #10): special files, overflowing states, control characters,
//! wrong types, full disks, closed pipes and descriptors, signals. Every command that could hang
//! runs under a deadline and fails instead.

use std::io::Read;
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

const RUCH: &str = env!("CARGO_BIN_EXE_ruch");

/// What a finished command left.
pub(super) struct Finished {
    pub status: ExitStatus,
    pub stdout: String,
    pub stderr: String,
}

/// Waits for `child` at most `seconds`; kills it (by its PID) and fails the test on timeout.
pub(super) fn within(mut child: Child, seconds: u64, what: &str) -> Finished {
    let deadline = Instant::now() + Duration::from_secs(seconds);
    // Read both pipes on threads so that a full pipe cannot stall the child.
    let read = |pipe: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut text = Vec::new();
            if let Some(mut pipe) = pipe {
                pipe.read_to_end(&mut text).unwrap();
            }
            String::from_utf8_lossy(&text).into_owned()
        })
    };
    let out = read(child.stdout.take().map(|p| Box::new(p) as _));
    let err = read(child.stderr.take().map(|p| Box::new(p) as _));
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: still running after {seconds} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Finished {
        status,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
    }
}

pub(super) fn ruch(args: &[&str]) -> Finished {
    let child = Command::new(RUCH)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    within(child, 60, &format!("ruch {}", args.join(" ")))
}

pub(super) fn temp_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ruch-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub(super) fn temp_lesson(name: &str, text: &str) -> String {
    let path = temp_dir().join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

pub(super) const HEAD: &str =
    "[lesson]\nid = \"x\"\ntitle = \"t\"\nsummary = \"s\"\n[sim]\ndimensions = 1\ndt = 0.01\n";

/// One movable body "bob" at `position` with `velocity` and `mass`, after [`HEAD`] and `sim`.
pub(super) fn bob(sim: &str, mass: &str, position: &str, velocity: &str) -> String {
    format!(
        "{HEAD}{sim}[[body]]\nname = \"bob\"\nmass = {mass}\nposition = [{position}]\nvelocity = [{velocity}]\n"
    )
}

/// `ruch check` on `text`: its one line of output, which must say the file is invalid.
pub(super) fn refused(name: &str, text: &str) -> String {
    let path = temp_lesson(name, text);
    let o = ruch(&["check", &path]);
    assert_eq!(o.status.code(), Some(1), "{}{}", o.stdout, o.stderr);
    let line = o.stdout.trim_end().to_owned();
    assert!(line.starts_with(&path), "{line}");
    line[path.len()..].to_owned()
}

#[test]
fn fifos_devices_and_directories_are_refused_not_read() {
    let fifo = temp_dir().join("lesson.fifo");
    let _ = std::fs::remove_file(&fifo);
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let fifo = fifo.display().to_string();
    for path in [fifo.as_str(), "/dev/zero", "/dev/urandom", "/tmp"] {
        for command in ["check", "run"] {
            let o = ruch(&[command, path]);
            assert_eq!(o.status.code(), Some(1), "{command} {path}");
            let said = format!("{}{}", o.stdout, o.stderr);
            assert!(
                said.contains(&format!("{path}: cannot read: it is ")),
                "{said}"
            );
        }
    }
}

#[test]
fn files_beyond_the_limit_are_refused_by_size() {
    let big = " ".repeat(ruch::lesson::MAX_FILE_BYTES as usize + 1);
    let said = refused("big.toml", &big);
    assert!(
        said.contains("lesson files may be at most 4194304 bytes (4 MiB)"),
        "{said}"
    );
}

#[test]
fn invalid_utf8_is_located() {
    let mut bytes = HEAD.as_bytes().to_vec();
    bytes.extend(b"# caf\xc3\xa9 \xff\n");
    let path = temp_dir().join("latin1.toml");
    std::fs::write(&path, bytes).unwrap();
    let o = ruch(&["check", path.to_str().unwrap()]);
    assert_eq!(
        o.stdout.trim_end(),
        format!(
            "{}:8:8: the file is not UTF-8 text: invalid byte 0xFF at byte offset {}",
            path.display(),
            HEAD.len() + 8
        )
    );
}

#[test]
fn initial_states_that_overflow_the_energy_are_refused() {
    for (name, text, said) in [
        (
            "far.toml",
            bob("", "1", "1e308", "0"),
            ":11:12: body \"bob\": position must hold numbers below 1e150 in magnitude (it holds 1e308)",
        ),
        (
            "fast.toml",
            bob("", "1", "0", "1e160"),
            ":12:12: body \"bob\": velocity must hold numbers below 1e150 in magnitude (it holds 1e160)",
        ),
        (
            "heavy.toml",
            bob("", "1e308", "0", "1e100"),
            ":8:1: body \"bob\": its initial energy overflows (it is not a finite number): mass, velocity or height too large",
        ),
        (
            "long.toml",
            format!(
                "{}[[body]]\nname = \"a\"\nfixed = true\nposition = [0]\n[[spring]]\nbetween = [\"a\", \"bob\"]\nstiffness = 1\nrest_length = 1e200\n",
                bob("", "1", "0", "0")
            ),
            ":20:15: spring \"a\"–\"bob\": rest_length must be a finite number >= 0 and below 1e150 (it is 1e200)",
        ),
        (
            "stiff.toml",
            format!(
                "{}[[body]]\nname = \"a\"\nfixed = true\nposition = [0]\n[[spring]]\nbetween = [\"a\", \"bob\"]\nstiffness = 1e300\nrest_length = 0\n",
                bob("", "1", "1e100", "0")
            ),
            ":17:1: spring \"a\"–\"bob\": its initial energy overflows (it is not a finite number): stiffness or stretch too large",
        ),
    ] {
        assert_eq!(refused(name, &text), said, "{name}");
    }
}

#[test]
fn a_run_of_no_steps_is_refused_with_the_reason() {
    assert_eq!(
        refused(
            "coarse.toml",
            &bob("duration = 1\ndt = 100\n", "1", "0", "0").replace("dt = 0.01\n", "")
        ),
        ":8:6: duration / dt rounds to 0 steps (duration 1 s, dt 100 s): a run would take no step"
    );
    let o = ruch(&["run", "oscillator", "--duration", "1e-300"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(o.stdout.is_empty());
    assert!(
        o.stderr
            .contains("a duration of 1e-300 s at dt = 0.05 s is 0 steps"),
        "{}",
        o.stderr
    );
}

#[test]
fn a_dt_too_small_is_refused_on_the_command_line_as_in_a_file() {
    let o = ruch(&["run", "oscillator", "--dt", "1e-320"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(o.stderr.contains("--dt"), "{}", o.stderr);
    assert!(o.stderr.contains("at least 1e-300"), "{}", o.stderr);
    let said = refused(
        "tiny.toml",
        &bob("", "1", "0", "0").replace("dt = 0.01", "dt = 1e-320"),
    );
    assert!(
        said.contains("too small to compute with: at least 1e-300"),
        "{said}"
    );
    // An extreme value is echoed in exponent form, never as hundreds of digits.
    let o = ruch(&["run", "oscillator", "--dt", "1e-290"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        o.stderr
            .contains("20 s at dt = 1e-290 s would take 2e291 steps"),
        "{}",
        o.stderr
    );
}

#[test]
fn control_characters_never_reach_the_terminal() {
    let title = HEAD.replace("title = \"t\"", "title = \"t\\u001b[2J\"");
    assert_eq!(
        refused(
            "title.toml",
            &format!("{title}[[body]]\nname = \"b\"\nmass = 1\nposition = [0]\n")
        ),
        ":3:9: the lesson title holds the control character U+001B at character 2; only printable text is allowed"
    );
    let text = HEAD.replace(
        "summary = \"s\"",
        "summary = \"s\"\ntext = \"line\\nnext\\u0007\"",
    );
    let said = refused(
        "text.toml",
        &format!("{text}[[body]]\nname = \"b\"\nmass = 1\nposition = [0]\n"),
    );
    assert!(said.contains("U+0007 at character 10"), "{said}");
    // toml's own messages quote keys and variants from the file: escaped.
    for (name, line) in [
        ("key.toml", "\"\\u001b]0;PWNED\\u0007\" = 1"),
        ("variant.toml", "view = \"\\u009b2J\""),
    ] {
        let said = refused(
            name,
            &format!("{HEAD}{line}\n[[body]]\nname = \"b\"\nmass = 1\nposition = [0]\n"),
        );
        assert!(
            !said.chars().any(char::is_control) && said.contains("\\u{"),
            "{said}"
        );
    }
    // A file's name is lesson content too when a glob finds it.
    let path = temp_lesson("\u{1b}]0;PWNED\u{7}.toml", &bob("", "1", "0", "0"));
    let o = ruch(&["check", &path]);
    assert!(o.status.success(), "{}", o.stdout);
    assert!(
        !o.stdout.trim_end().chars().any(char::is_control),
        "{:?}",
        o.stdout
    );
    // Newlines and tabs (and a CRLF file's CR) are welcome in the text.
    let path = temp_lesson(
        "crlf.toml",
        &format!(
            "{}[[body]]\r\nname = \"b\"\r\nmass = 1\r\nposition = [0]\r\n",
            HEAD.replace(
                "summary = \"s\"\n",
                "summary = \"s\"\ntext = \"\"\"a\r\n\tb\"\"\"\n"
            )
        ),
    );
    assert_eq!(ruch(&["check", &path]).status.code(), Some(0));
}

#[test]
fn type_errors_name_the_key_in_the_lessons_words() {
    let body = |line: &str| format!("{HEAD}[[body]]\nname = \"bob\"\n{line}\nposition = [0]\n");
    for (name, text, said) in [
        (
            "string-mass.toml",
            body("mass = \"heavy\""),
            ":10:8: body \"bob\": mass must be a number (it is the string \"heavy\")",
        ),
        (
            "date.toml",
            body("mass = 1979-05-27T07:32:00Z"),
            ":10:8: body \"bob\": mass must be a number (it is the date-time 1979-05-27T07:32:00Z)",
        ),
        (
            "item.toml",
            format!("{HEAD}[[body]]\nname = \"bob\"\nmass = 1\nposition = [\"x\"]\n"),
            ":11:13: body \"bob\": position must be a list of numbers (item 1 is the string \"x\")",
        ),
        (
            "view.toml",
            format!(
                "{HEAD}view = 1000000\n{}",
                body("mass = 1").trim_start_matches(HEAD)
            ),
            ":8:8: view must be one of \"xy\", \"phase\" and \"xt\" (it is the whole number 1000000)",
        ),
        (
            "tables.toml",
            body("mass = 1").replace("[lesson]", "[[lesson]]"),
            ":1:1: lesson must be one table ([lesson], [sim]) (it is an array of tables)",
        ),
    ] {
        assert_eq!(refused(name, &text), said, "{name}");
    }
}

#[test]
fn a_file_named_like_a_builtin_gets_a_note() {
    let dir = temp_dir().join("shadow");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("oscillator"), "not a lesson").unwrap();
    let run = |name: &str| {
        let child = Command::new(RUCH)
            .args(["check", name])
            .current_dir(&dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        within(child, 60, name)
    };
    let o = run("oscillator");
    assert!(o.status.success(), "the built-in lesson is used");
    assert_eq!(
        o.stderr,
        "ruch: note: oscillator is the built-in lesson; for the file of that name write ./oscillator\n"
    );
    let o = run("./oscillator");
    assert_eq!(o.status.code(), Some(1), "the file is used");
    assert!(
        o.stderr.lines().all(|l| !l.contains("note:")),
        "{}",
        o.stderr
    );
}

/// `ruch ARGS` with stdout redirected by the shell (`>&-`, `> /dev/full`), stderr captured.
fn redirected(args: &str, redirect: &str) -> Finished {
    let child = Command::new("sh")
        .args(["-c", &format!("exec \"$0\" {args} {redirect}"), RUCH])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    within(child, 60, &format!("ruch {args} {redirect}"))
}

#[test]
fn lost_output_is_an_error() {
    for args in [
        "completions bash",
        "--help",
        "--version",
        "run oscillator --steps 2",
        "lessons",
    ] {
        for (redirect, reason) in [
            (">&-", "stdout is closed"),
            ("> /dev/full", "No space left on device"),
        ] {
            let o = redirected(args, redirect);
            assert_eq!(
                o.status.code(),
                Some(1),
                "ruch {args} {redirect}: {}",
                o.stderr
            );
            assert!(
                o.stderr.starts_with("ruch: cannot write the output: ")
                    && o.stderr.contains(reason),
                "ruch {args} {redirect}: {}",
                o.stderr
            );
        }
    }
}

#[test]
fn a_closed_pipe_is_not_an_error_and_never_a_panic() {
    for args in [
        &["completions", "bash"][..],
        &["--help"],
        &["run", "oscillator"],
    ] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader); // no reader at all: every write fails with EPIPE
        let child = Command::new(RUCH)
            .args(args)
            .stdout(writer)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let o = within(child, 60, &args.join(" "));
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", o.stderr);
        assert!(o.stderr.is_empty(), "{}", o.stderr);
    }
    // An error with nowhere to be said: exit 1, no panic (101).
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let child = Command::new(RUCH)
        .args(["run", "no-such-lesson"])
        .stdout(Stdio::null())
        .stderr(writer)
        .spawn()
        .unwrap();
    assert_eq!(within(child, 60, "closed stderr").status.code(), Some(1));
}

#[test]
fn an_energy_that_overflows_during_a_run_is_a_divergence() {
    // Tame positions and speeds, but ½·m·v² with m = 1e300 at v = 1e8 (one step of g = 1e10)
    // is beyond f64: every lane diverges at step 1, and no `inf` is printed.
    let path = temp_lesson(
        "overflowing.toml",
        &bob("gravity = [1e10]\n", "1e300", "0", "0"),
    );
    for format in ["csv", "json"] {
        let o = ruch(&["run", &path, "--steps", "10", "--format", format]);
        assert_eq!(o.status.code(), Some(3), "{format}: {}", o.stderr);
        assert!(
            o.stderr.contains("euler overflowed at t = 0.01 (step 1)"),
            "{}",
            o.stderr
        );
        assert!(
            !o.stdout.contains("inf") && !o.stdout.contains("null"),
            "{}",
            o.stdout
        );
    }
}

#[test]
fn divergence_times_are_printed_for_people() {
    let o = ruch(&[
        "run",
        "oscillator",
        "--dt",
        "0.7",
        "--integrator",
        "euler",
        "--steps",
        "10000",
        "--every",
        "10000",
    ]);
    assert_eq!(o.status.code(), Some(3));
    let said = o.stderr.trim_end();
    let (t, step) = said
        .strip_prefix("ruch: euler overflowed at t = ")
        .and_then(|rest| rest.strip_suffix(')')?.split_once(" (step "))
        .unwrap_or_else(|| panic!("{said}"));
    let step: u64 = step.parse().unwrap();
    assert_eq!(t, ruch::units::precise(step as f64 * 0.7));
    assert!(t.chars().filter(char::is_ascii_digit).count() <= 10, "{t}");
}

#[test]
fn rows_have_no_negative_zero_and_huge_values_in_exponent_form() {
    let path = temp_lesson("signs.toml", &bob("", "1", "-0.0", "-0.0"));
    let o = ruch(&["run", &path, "--steps", "1", "--format", "json"]);
    assert!(o.status.success(), "{}", o.stderr);
    assert!(!o.stdout.contains("-0.0"), "{}", o.stdout);
    let o = ruch(&["run", &path, "--steps", "1"]);
    assert!(!o.stdout.contains("-0"), "{}", o.stdout);
    let path = temp_lesson("exponents.toml", &bob("", "1", "1e100", "-1e-7"));
    let o = ruch(&["run", &path, "--steps", "0", "--integrator", "verlet"]);
    let row: Vec<&str> = o.stdout.lines().nth(1).unwrap().split(',').collect();
    assert_eq!((row[4], row[7]), ("1e100", "-1e-7"), "{}", o.stdout);
}

/// Starts `ruch ARGS` and sends it SIGTERM, by PID, once its first output has arrived (so the
/// run loop, not the start-up, hears it); returns what it wrote and how it ended. Fails, killing
/// it, if no output arrives within 30 s.
fn terminated(args: &[&str]) -> Finished {
    signalled(args, "TERM")
}

/// [`terminated`] by `signal` ("HUP", "QUIT").
fn signalled(args: &[&str], signal: &str) -> Finished {
    let mut child = Command::new(RUCH)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let (arrived, first) = std::sync::mpsc::channel();
    let reader = std::thread::spawn(move || {
        let (mut all, mut chunk) = (Vec::new(), [0u8; 8192]);
        while let Ok(n @ 1..) = stdout.read(&mut chunk) {
            all.extend_from_slice(&chunk[..n]);
            let _ = arrived.send(());
        }
        String::from_utf8(all).unwrap()
    });
    if first.recv_timeout(Duration::from_secs(30)).is_err() {
        let _ = child.kill();
        let _ = child.wait();
        panic!("ruch {}: no output within 30 s", args.join(" "));
    }
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let mut o = within(child, 60, &args.join(" "));
    o.stdout = reader.join().unwrap();
    o
}

#[test]
fn sparse_samples_arrive_as_written_and_a_signal_ends_on_a_row() {
    // The second sample is 1e11 steps away: only a flush after each sample shows the first.
    let o = terminated(&[
        "run",
        "oscillator",
        "--steps",
        "1000000000000",
        "--every",
        "100000000000",
    ]);
    assert_eq!(o.status.code(), Some(143), "{}", o.stderr);
    assert!(
        o.stderr.contains("stopped by SIGTERM after step"),
        "{}",
        o.stderr
    );
    let lines: Vec<&str> = o.stdout.lines().collect();
    assert_eq!(lines.len(), 1 + 3 * 2, "{}", o.stdout);
    assert!(lines[1..].iter().all(|l| l.split(',').nth(1) == Some("0")));
}

#[test]
fn a_signal_leaves_whole_rows_and_a_closed_document() {
    let o = terminated(&["run", "oscillator", "--steps", "1000000000000"]);
    assert_eq!(o.status.code(), Some(143), "{}", o.stderr);
    assert!(o.stdout.ends_with('\n'));
    assert!(o.stdout.lines().skip(1).all(|l| l.split(',').count() == 13));
    // SIGHUP comes when the terminal of `ruch run … > out.json` closes, SIGQUIT from Ctrl-\:
    // each ends the run as SIGTERM does.
    for (signal, code) in [("TERM", 143), ("HUP", 129), ("QUIT", 131)] {
        let args = [
            "run",
            "oscillator",
            "--steps",
            "1000000000000",
            "--format",
            "json",
        ];
        let o = signalled(&args, signal);
        assert_eq!(o.status.code(), Some(code), "{signal}: {}", o.stderr);
        assert!(
            o.stderr
                .contains(&format!("stopped by SIG{signal} after step")),
            "{}",
            o.stderr
        );
        let doc: serde_json::Value = serde_json::from_str(&o.stdout).expect("a valid document");
        assert!(!doc["rows"].as_array().unwrap().is_empty());
    }
}

#[test]
fn bench_reports_a_divergence_and_times_nothing_that_did_not_run() {
    for args in [
        &["bench", "--damping", "1e5", "--format", "json"][..],
        &[
            "bench",
            "--damping",
            "1e3",
            "--integrator",
            "euler",
            "--format",
            "json",
        ],
    ] {
        let o = ruch(args);
        assert_eq!(o.status.code(), Some(3), "{args:?}");
        let doc: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
        assert_eq!(doc["results"], serde_json::json!([]), "{args:?}");
        let diverged = doc["diverged"].as_array().unwrap();
        assert!(!diverged.is_empty() && diverged.iter().all(|d| d["step"].as_u64() < Some(10_000)));
        assert!(o.stderr.contains("overflowed at t = "), "{}", o.stderr);
    }
    let o = ruch(&[
        "bench",
        "--bodies",
        "3",
        "--steps",
        "1",
        "--damping",
        "1e300",
    ]);
    assert!(
        o.stdout
            .starts_with("chain of 3 bodies, 1 steps of dt = 0.001 s, damping 1e300\n"),
        "{}",
        o.stdout
    );
    let o = ruch(&["bench", "--bodies", "1000001"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(o.stderr.contains("from 3 to 1000000"), "{}", o.stderr);
}

#[test]
fn report_refuses_big_lessons_and_bad_destinations_before_any_work() {
    let chain = format!(
        "{}[[body]]\nname = \"a\"\nfixed = true\nposition = [0]\n[[chain]]\nfrom = \"a\"\nto = \"bob\"\ncount = 100000\nmass = 1\nstiffness = 1\n",
        bob("", "1", "1", "0")
    );
    let path = temp_lesson("big-chain.toml", &chain);
    let o = ruch(&["report", &path]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        o.stderr
            .contains("200003 force terms (bodies, springs, drives, attracting pairs); a report takes at most 100000"),
        "{}",
        o.stderr
    );
    // Every built-in lesson would take minutes: the missing directory is found first.
    let o = ruch(&["report", "--plot", "/nonexistent/dir/x.svg"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(o.stdout.is_empty());
    assert!(
        o.stderr
            .contains("--plot /nonexistent/dir/x.svg: cannot write"),
        "{}",
        o.stderr
    );
}

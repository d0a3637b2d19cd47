//! The command line, run as a user runs it: every subcommand and every error path.

use std::process::{Command, Output};

fn ruch(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ruch"))
        .args(args)
        .output()
        .expect("ruch runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

fn temp_lesson(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("ruch-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn lessons_lists_the_builtins() {
    let o = ruch(&["lessons"]);
    assert!(o.status.success());
    let out = stdout(&o);
    let ids: Vec<&str> = out
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(
        ids,
        [
            "free-fall",
            "oscillator",
            "spring-chain",
            "damped-oscillator",
            "stability-limit",
            "elastic-pendulum",
            "braid",
            "goo-bridge",
            "jelly-cube",
            "kepler",
            "resonance",
            "stiff-rope",
            "bouncing-ball",
            "newtons-cradle",
            "goo-drop"
        ]
    );
    assert!(out.contains("Harmonic oscillator"));
}

#[test]
fn check_reports_one_line_per_file() {
    let bad = temp_lesson(
        "bad.toml",
        "[lesson]\nid = \"x\"\ntitle = \"t\"\nsummary = \"s\"\n[sim]\ndimensions = 4\ndt = 1\n",
    );
    let o = ruch(&["check", "lessons/oscillator.toml", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let out = stdout(&o);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2, "{out}");
    assert!(lines[0].starts_with("lessons/oscillator.toml: ok: lesson \"oscillator\""));
    assert_eq!(
        lines[1],
        format!(
            "{}:6:14: dimensions must be 1, 2 or 3 (it is 4)",
            bad.display()
        )
    );
    assert!(
        ruch(&["check", "lessons/free-fall.toml", "spring-chain"])
            .status
            .success()
    );
}

#[test]
fn check_names_a_missing_file() {
    let o = ruch(&["check", "no/such/lesson.toml"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).starts_with("no/such/lesson.toml: cannot read"));
}

#[test]
fn run_prints_the_csv_contract() {
    let o = ruch(&["run", "oscillator", "--steps", "10", "--every", "4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let mut lines = out.lines();
    assert_eq!(
        lines.next(),
        Some("integrator,step,t,body,x,y,z,vx,vy,vz,kinetic,potential,total")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // Steps 0, 4, 8 and the last, 10; three integrators; two bodies (the anchor too).
    assert_eq!(rows.len(), 4 * 3 * 2);
    let steps: Vec<&str> = rows.iter().step_by(6).map(|r| r[1]).collect();
    assert_eq!(steps, ["0", "4", "8", "10"]);
    assert_eq!(
        rows[0],
        [
            "euler", "0", "0", "anchor", "0", "0", "0", "0", "0", "0", "0", "2", "2"
        ]
    );
    assert_eq!(&rows[2][..4], ["euler-cromer", "0", "0", "anchor"]);
    // Euler's first step: x stays 1, v = −ω²·x·dt = −0.2.
    assert_eq!(
        &rows[7][..8],
        [
            "euler",
            "4",
            "0.2",
            "bob",
            "0.9400999999999999",
            "0",
            "0",
            "-0.792"
        ]
    );
    let last = rows.last().unwrap();
    assert_eq!(&last[..4], ["verlet", "10", "0.5", "bob"]);
    for row in &rows {
        assert_eq!(row.len(), 13);
        assert!(
            row[4..]
                .iter()
                .all(|x| x.parse::<f64>().is_ok_and(f64::is_finite))
        );
    }
}

/// A lesson with collisions: the `impacts` column after the others, the model in the JSON
/// document, `--contact` taking the other model; `--contact` on a lesson without collisions is an
/// invalid input on every command that takes it.
#[test]
fn contact_models_on_the_command_line() {
    let csv = ruch(&["run", "bouncing-ball", "--steps", "100", "--every", "100"]);
    assert!(csv.status.success());
    let out = stdout(&csv);
    let header = format!("{},{}", ruch::export::CSV_HEADER, ruch::export::CSV_IMPACTS);
    assert_eq!(out.lines().next(), Some(header.as_str()));
    // By step 100 (1 s) the ball has hit the floor once: ½·m·(1 − e²)·2·g·h = 1.8639 J taken.
    let last = out.lines().last().unwrap();
    let impacts: f64 = last.rsplit(',').next().unwrap().parse().unwrap();
    assert!((impacts - 0.5 * 0.5 * (1.0 - 0.81) * 2.0 * 9.81 * 2.0).abs() < 1e-12);
    let json = ruch(&[
        "run",
        "bouncing-ball",
        "--steps",
        "1",
        "--contact",
        "reflect",
        "--format",
        "json",
    ]);
    let doc: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(doc["contact"], "reflect");
    assert_eq!(doc["rows"][0]["impacts"], 0.0);
    for command in [
        &["run", "oscillator", "--contact", "event"][..],
        &["snapshot", "oscillator", "--contact", "event"],
        &[
            "record",
            "oscillator",
            "--time",
            "0.1",
            "--contact",
            "event",
        ],
        &["report", "oscillator", "--contact", "event"],
    ] {
        let o = ruch(command);
        assert_eq!(o.status.code(), Some(1), "{command:?}");
        assert!(
            stderr(&o).contains("declares"),
            "{command:?}: {}",
            stderr(&o)
        );
    }
    let o = ruch(&["run", "bouncing-ball", "--contact", "penalty"]);
    assert_eq!(o.status.code(), Some(1));
    // A point between two walls 1 mm apart at 100 m/s crosses 1,000 times a step of 10 ms.
    let narrow = temp_lesson(
        "narrow.toml",
        "[lesson]\nid = \"narrow\"\ntitle = \"t\"\nsummary = \"s\"\n[sim]\ndimensions = 1\n\
         dt = 0.01\n[[body]]\nname = \"a\"\nmass = 1.0\nposition = [0.0005]\n\
         velocity = [100.0]\n[[wall]]\npoint = [0.0]\nnormal = [1.0]\n[[wall]]\n\
         point = [0.001]\nnormal = [-1.0]\n",
    );
    let o = ruch(&[
        "run",
        narrow.to_str().unwrap(),
        "--steps",
        "3",
        "--integrator",
        "verlet",
    ]);
    assert!(o.status.success());
    assert_eq!(
        stderr(&o),
        "ruch: verlet: 1 step met more than 64 impacts; past that each was finished without \
         looking for more, and what was then inside was put to rest (a smaller dt takes fewer \
         impacts a step)\n"
    );
}

#[test]
fn run_json_carries_the_same_rows() {
    let csv = ruch(&["run", "free-fall", "--steps", "3", "--integrator", "verlet"]);
    let json = ruch(&[
        "run",
        "free-fall",
        "--steps",
        "3",
        "--integrator",
        "verlet",
        "--format",
        "json",
    ]);
    assert!(json.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(doc["lesson"], "free-fall");
    assert_eq!(doc["integrators"], serde_json::json!(["verlet"]));
    assert_eq!(doc["diverged"], serde_json::json!([]));
    let rows = doc["rows"].as_array().unwrap();
    let csv_out = stdout(&csv);
    let csv_rows: Vec<&str> = csv_out.lines().skip(1).collect();
    assert_eq!(rows.len(), csv_rows.len());
    let columns: Vec<&str> = ruch::export::CSV_HEADER.split(',').collect();
    for (row, line) in rows.iter().zip(csv_rows) {
        for (column, field) in columns.iter().zip(line.split(',')) {
            match &row[column] {
                serde_json::Value::String(s) => assert_eq!(s, field),
                n => assert_eq!(
                    n.as_f64().unwrap(),
                    field.parse::<f64>().unwrap(),
                    "{column}"
                ),
            }
        }
    }
}

#[test]
fn run_takes_dt_duration_and_the_verlet_start() {
    let o = ruch(&[
        "run",
        "free-fall",
        "--dt",
        "0.5",
        "--duration",
        "2",
        "--integrator",
        "verlet",
        "--verlet-start",
        "euler",
    ]);
    let out = stdout(&o);
    let last: Vec<&str> = out.lines().last().unwrap().split(',').collect();
    assert_eq!(&last[..3], ["verlet", "4", "2"]);
    // Started with an Euler-Cromer step, Verlet leads the parabola by g·dt·t/2 = −4.905 · 0.5.
    let exact_y = 12.0 * 2.0 - 9.81 * 2.0 * 2.0 / 2.0;
    let y: f64 = last[5].parse().unwrap();
    assert!(
        (y - exact_y + 9.81 * 0.5 * 2.0 / 2.0).abs() < 1e-12,
        "y = {y}"
    );
}

#[test]
fn run_accepts_a_lesson_file_by_path() {
    let o = ruch(&["run", "lessons/oscillator.toml", "--steps", "1"]);
    assert!(o.status.success());
    assert_eq!(stdout(&o).lines().count(), 1 + 2 * 3 * 2);
}

#[test]
fn a_diverged_run_says_so_and_exits_3() {
    // ω·dt = 1.5: Euler grows by 1.8 a step and overflows; the symplectic pair stay bounded.
    let o = ruch(&[
        "run",
        "oscillator",
        "--dt",
        "0.75",
        "--steps",
        "4000",
        "--every",
        "500",
    ]);
    assert_eq!(o.status.code(), Some(3));
    let err = stderr(&o);
    assert!(err.contains("euler overflowed at t = "), "{err}");
    assert!(
        !err.contains("verlet overflowed") && !err.contains("euler-cromer overflowed"),
        "{err}"
    );
    let out = stdout(&o);
    let rows: Vec<Vec<&str>> = out
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let euler_steps: Vec<&str> = rows
        .iter()
        .filter(|r| r[0] == "euler")
        .map(|r| r[1])
        .collect();
    assert!(
        !euler_steps.contains(&"4000") && euler_steps.contains(&"0"),
        "Euler's rows end where it diverged"
    );
    for survivor in ["euler-cromer", "verlet"] {
        assert!(
            rows.iter().any(|r| r[0] == survivor && r[1] == "4000"),
            "{survivor} runs to the end"
        );
    }
    assert!(
        rows.iter()
            .flatten()
            .all(|x| !x.contains("NaN") && !x.contains("inf"))
    );
}

#[test]
fn bad_values_name_the_flag_and_exit_1() {
    for (args, flag) in [
        (&["run", "oscillator", "--dt", "-1"][..], "--dt"),
        (&["run", "oscillator", "--dt", "nan"], "--dt"),
        (&["run", "oscillator", "--dt", "inf"], "--dt"),
        (&["run", "oscillator", "--duration", "0"], "--duration"),
        (&["run", "oscillator", "--every", "0"], "--every"),
        (&["run", "oscillator", "--steps", "-3"], "--steps"),
        (
            &["run", "oscillator", "--integrator", "rk5"],
            "--integrator",
        ),
        (&["run", "oscillator", "--format", "xml"], "--format"),
        // An empty name in a list is a bad value like an unknown one (it was a usage error).
        (
            &["run", "oscillator", "--integrator", "verlet,"],
            "--integrator",
        ),
        (
            &["snapshot", "oscillator", "--integrator", "verlet,,euler"],
            "--integrator",
        ),
        (&["run", "oscillator", "--verlet-start="], "--verlet-start"),
        (&["stability", "oscillator", "--format="], "--format"),
        // It said "a value is required … but none was supplied" (exit 2) for a value given empty.
        (&["tui", "--theme=", "oscillator"], "--theme"),
        (&["--theme=", "oscillator"], "--theme"),
    ] {
        let o = ruch(args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(stderr(&o).contains(flag), "{args:?}: {}", stderr(&o));
    }
    let o = ruch(&["run", "oscillator", "--dt", "1e-300"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("steps; at most"), "{}", stderr(&o));
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        &["frobnicate"][..],
        &["run"],
        &["run", "oscillator", "--steps", "3", "--duration", "1"],
        &["check"],
        &["run", "oscillator", "--dt"],
        &["run", "oscillator", "--integrator"],
    ] {
        assert_eq!(ruch(args).status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn an_unknown_lesson_lists_the_builtins() {
    let o = ruch(&["run", "pendulum"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o)
            .contains("built-in lessons: free-fall, oscillator, spring-chain, damped-oscillator")
    );
}

#[test]
fn an_invalid_lesson_file_is_reported_with_its_place() {
    let path = temp_lesson(
        "typo.toml",
        &std::fs::read_to_string("lessons/oscillator.toml")
            .unwrap()
            .replace("stiffness", "stifness"),
    );
    let o = ruch(&["run", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains(&format!("{}:", path.display()))
            && stderr(&o).contains("unknown field `stifness`"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn completions_and_version() {
    let o = ruch(&["completions", "bash"]);
    assert!(o.status.success() && stdout(&o).contains("ruch"));
    let o = ruch(&["--version"]);
    assert_eq!(
        stdout(&o).trim(),
        format!("ruch {}", env!("CARGO_PKG_VERSION"))
    );
    assert_eq!(ruch(&["completions", "tcsh"]).status.code(), Some(1));
}

#[test]
fn snapshot_prints_the_frame_deterministically() {
    let args = [
        "snapshot",
        "oscillator",
        "--time",
        "2",
        "--size",
        "90x30",
        "--integrator",
        "euler,verlet",
    ];
    let (a, b) = (ruch(&args), ruch(&args));
    assert!(a.status.success(), "{}", stderr(&a));
    assert_eq!(a.stdout, b.stdout, "byte for byte");
    let out = stdout(&a);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 30);
    assert!(lines.iter().all(|l| l.chars().count() == 90));
    assert!(
        lines[0].contains("t = 2.00 s")
            && lines[1].contains("Euler")
            && lines[1].contains("Verlet")
    );
    assert!(!lines[1].contains("Euler-Cromer"));
}

#[test]
fn snapshot_defaults_and_ascii() {
    let o = ruch(&["snapshot", "spring-chain", "--ascii", "--steps", "10"]);
    let out = stdout(&o);
    assert_eq!(out.lines().count(), 40);
    assert!(out.lines().all(|l| l.chars().count() == 120));
    assert!(!out.chars().any(|c| ('\u{2800}'..='\u{28ff}').contains(&c)));
}

#[test]
fn snapshot_rejects_bad_sizes_and_times() {
    for (args, flag) in [
        (&["snapshot", "oscillator", "--size", "0x10"][..], "--size"),
        (&["snapshot", "oscillator", "--size", "big"], "--size"),
        (&["snapshot", "oscillator", "--time", "-1"], "--time"),
        (
            // The old spelling, an alias now: the message names the flag by its name.
            &["snapshot", "oscillator", "--integrators", "rk5"],
            "--integrator <INTEGRATOR>",
        ),
    ] {
        let o = ruch(args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(stderr(&o).contains(flag), "{}", stderr(&o));
    }
    let o = ruch(&["snapshot", "oscillator", "--steps", "1000000000"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("at most"));
}

#[test]
fn the_app_needs_a_terminal() {
    let o = ruch(&[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("needs a terminal"));
}

#[test]
fn bench_reports_time_and_checksum_per_integrator() {
    let args = [
        "bench", "--bodies", "50", "--steps", "200", "--format", "json",
    ];
    let (a, b) = (ruch(&args), ruch(&args));
    assert!(a.status.success(), "{}", stderr(&a));
    let (a, b): (serde_json::Value, serde_json::Value) = (
        serde_json::from_slice(&a.stdout).unwrap(),
        serde_json::from_slice(&b.stdout).unwrap(),
    );
    assert_eq!(
        (a["bodies"].as_u64(), a["steps"].as_u64()),
        (Some(50), Some(200))
    );
    let results = a["results"].as_array().unwrap();
    let names: Vec<&str> = results
        .iter()
        .map(|r| r["integrator"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["euler", "euler-cromer", "verlet"]);
    for (x, y) in results.iter().zip(b["results"].as_array().unwrap()) {
        assert!(x["ns_per_body_step"].as_f64().unwrap() > 0.0);
        assert_eq!(
            x["checksum"], y["checksum"],
            "the checksum is deterministic"
        );
    }
    let text = ruch(&[
        "bench",
        "--bodies",
        "10",
        "--steps",
        "5",
        "--integrator",
        "verlet",
    ]);
    assert!(stdout(&text).lines().any(|l| l.starts_with("verlet")));
}

/// On the stiff rope each stiff method steps a frame of 1/60 s and each explicit one the frame cut
/// into the fewest steps within 0.9 of its limit at the rope's ω_max; Euler, stable at no dt
/// there, is named and not run; a frame's cost is its steps' cost.
#[test]
fn bench_times_the_stiff_rope_at_the_dt_each_method_needs() {
    let o = ruch(&[
        "bench",
        "--scene",
        "stiff-rope",
        "--bodies",
        "40",
        "--steps",
        "30",
        "--runs",
        "1",
        "--integrator",
        "euler,euler-cromer,rk4,implicit-euler,xpbd",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["scene"], "stiff-rope");
    assert_eq!(doc["never_stable"], serde_json::json!(["euler"]));
    // ω_max of 38 beads of 10 g on 10⁴ N/m between fixed ends; ζ there from c = 0.5 N·s/m.
    let n = 38.0;
    let omega: f64 = 2.0 * 1e6f64.sqrt() * (n * std::f64::consts::PI / (2.0 * (n + 1.0))).sin();
    let zeta = 0.5 * omega / 2e4;
    let cromer_limit = 2.0 * ((1.0 + zeta * zeta).sqrt() - zeta) / omega;
    let frame = 1.0 / 60.0;
    for row in doc["results"].as_array().unwrap() {
        let (dt, steps) = (
            row["dt"].as_f64().unwrap(),
            row["steps_per_frame"].as_u64().unwrap(),
        );
        assert!((dt * steps as f64 - frame).abs() < 1e-15, "{row}");
        let ns = row["ns_per_body_step"].as_f64().unwrap();
        assert_eq!(
            row["ns_per_body_frame"].as_f64().unwrap(),
            ns * steps as f64
        );
        match row["integrator"].as_str().unwrap() {
            "implicit-euler" | "xpbd" => assert_eq!(steps, 1),
            "euler-cromer" => {
                assert_eq!(steps, (frame / (0.9 * cromer_limit)).ceil() as u64);
                assert!(dt <= 0.9 * cromer_limit);
            }
            "rk4" => assert_eq!(steps, (frame * omega / (0.9 * 8f64.sqrt())).ceil() as u64),
            other => panic!("{other}"),
        }
    }
}

/// `--substeps` sets XPBD's substeps a step (and no other method's), and the tables say it.
#[test]
fn substeps_set_xpbds_substeps() {
    let run = |substeps: &str| {
        stdout(&ruch(&[
            "run",
            "oscillator",
            "--integrator",
            "xpbd,verlet",
            "--steps",
            "3",
            "--substeps",
            substeps,
        ]))
    };
    let (few, many) = (run("2"), run("20"));
    let rows = |out: &str, method: &str| {
        out.lines()
            .filter(|l| l.starts_with(&format!("{method},")))
            .map(str::to_owned)
            .collect::<Vec<_>>()
    };
    assert_ne!(rows(&few, "xpbd"), rows(&many, "xpbd"));
    assert_eq!(rows(&few, "verlet"), rows(&many, "verlet"));
    assert_eq!(
        many,
        stdout(&ruch(&[
            "run",
            "oscillator",
            "--integrator",
            "xpbd,verlet",
            "--steps",
            "3"
        ]))
    );
    let o = ruch(&[
        "stability",
        "oscillator",
        "--integrator",
        "xpbd",
        "--substeps",
        "5",
    ]);
    assert!(
        stdout(&o).lines().any(|l| l == "xpbd: 5 substeps a step"),
        "{}",
        stdout(&o)
    );
    let o = ruch(&["stability", "oscillator", "--integrator", "verlet"]);
    assert!(!stdout(&o).contains("substeps"));
}

#[test]
fn bench_and_report_reject_bad_values() {
    for (args, flag) in [
        (&["bench", "--bodies", "2"][..], "--bodies"),
        (&["bench", "--steps", "0"], "--steps"),
        (&["bench", "--damping", "-1"], "--damping"),
        (&["bench", "--damping", "nan"], "--damping"),
        (&["report", "--duration", "0"], "--duration"),
        (&["report", "oscillator", "--plot", "out.png"], "--plot"),
        (
            &["stability", "oscillator", "--substeps", "0"],
            "--substeps",
        ),
        (&["run", "oscillator", "--substeps", "10001"], "--substeps"),
    ] {
        let o = ruch(args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(stderr(&o).contains(flag), "{args:?}: {}", stderr(&o));
    }
    assert_eq!(ruch(&["report", "no-such-lesson"]).status.code(), Some(1));
}

#[test]
fn ruch_alone_opens_the_app_and_ascii_reaches_it() {
    use clap::Parser;
    use ruch::cli::{Cli, Command};
    let command = Cli::try_parse_from(["ruch", "--ascii"])
        .unwrap()
        .into_command();
    assert!(matches!(command, Command::Tui(args) if args.ascii && args.lesson.is_none()));
    let command = Cli::try_parse_from(["ruch"]).unwrap().into_command();
    assert!(matches!(command, Command::Tui(args) if !args.ascii));
}

#[test]
fn ruch_lesson_opens_the_app_on_it_and_a_mistyped_command_is_still_one() {
    use ruch::cli::{Cli, Command};
    let parse = |args: &[&str]| Cli::parse_with_lesson(args.iter().map(Into::into).collect());
    let opened = |args: &[&str]| match parse(args).map(Cli::into_command) {
        Ok(Command::Tui(tui)) => Some((tui.lesson, tui.ascii)),
        _ => None,
    };
    let braid = Some("braid".to_owned());
    assert_eq!(opened(&["ruch", "braid"]), Some((braid.clone(), false)));
    assert_eq!(
        opened(&["ruch", "--ascii", "braid"]),
        Some((braid.clone(), true))
    );
    assert_eq!(opened(&["ruch", "braid", "--ascii"]), Some((braid, true)));
    let file = format!("{}/lessons/jelly-cube.toml", env!("CARGO_MANIFEST_DIR"));
    assert_eq!(opened(&["ruch", &file]), Some((Some(file.clone()), false)));
    // Subcommands are still subcommands, and a word that is neither stays clap's error.
    assert!(matches!(
        parse(&["ruch", "lessons"]).map(Cli::into_command),
        Ok(Command::Lessons)
    ));
    let mistyped = parse(&["ruch", "stabilty", "jelly-cube"]).unwrap_err();
    assert_eq!(mistyped.kind(), clap::error::ErrorKind::InvalidSubcommand);
    assert!(mistyped.to_string().contains("stability"), "{mistyped}");
    let o = ruch(&["no-such-lesson"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unrecognized subcommand 'no-such-lesson'"),
        "{}",
        stderr(&o)
    );
    assert!(
        stderr(&o).contains("`ruch LESSON` opens the app"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn stability_finds_the_limits_beside_theory() {
    let o = ruch(&["stability", "stability-limit", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["lesson"], "stability-limit");
    assert!(
        doc["criterion"]
            .as_str()
            .unwrap()
            .contains("energy of the deviation")
    );
    let results = doc["results"].as_array().unwrap();
    assert_eq!(
        results[0]["theory_dt"], 0.0,
        "undamped Euler is never stable"
    );
    for r in &results[1..] {
        let (found, theory) = (
            r["max_stable_dt"].as_f64().unwrap(),
            r["theory_dt"].as_f64().unwrap(),
        );
        // An orbit at 0.9999 of the limit swings its energy by 1/(1 − (ω·dt/2)²) ≈ 5000, near
        // the criterion's bound of 10⁴.
        assert!((found / theory - 1.0).abs() < 2e-4, "{r}");
    }
    let text = ruch(&["stability", "free-fall", "--integrator", "verlet"]);
    assert!(
        stdout(&text).contains("no static equilibrium"),
        "a falling body has no equilibrium to be stable about"
    );
    assert_eq!(ruch(&["stability", "nope"]).status.code(), Some(1));
}

#[test]
fn run_compensated_changes_only_verlet() {
    let args = |extra: &'static str| {
        let mut a = vec![
            "run",
            "oscillator",
            "--dt",
            "1e-6",
            "--steps",
            "200000",
            "--every",
            "200000",
        ];
        if !extra.is_empty() {
            a.push(extra);
        }
        stdout(&ruch(&a))
    };
    let (plain, compensated) = (args(""), args("--compensated"));
    let last = |out: &str, who: &str| {
        out.lines()
            .rfind(|l| l.starts_with(&format!("{who},")))
            .unwrap()
            .to_owned()
    };
    assert_eq!(last(&plain, "euler"), last(&compensated, "euler"));
    assert!(
        !compensated.lines().any(|l| l.starts_with("verlet,")),
        "the compensated method has its own name"
    );
    let (plain, compensated) = (
        last(&plain, "verlet"),
        last(&compensated, "verlet-compensated"),
    );
    assert_ne!(
        plain.split_once(',').unwrap().1,
        compensated.split_once(',').unwrap().1,
        "the compensated sums round differently"
    );
}

#[test]
fn check_evaluates_expectations_and_no_expect_skips_them() {
    let dir = std::env::temp_dir().join(format!("ruch-expect-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("false-claim.toml");
    let text = ruch::lesson::BUILTIN
        .iter()
        .find(|(id, _)| *id == "oscillator")
        .unwrap()
        .1
        .to_owned()
        + "\n[[expect]]\nintegrator = \"euler\"\nat = 20.0\nquantity = \"energy_ratio\"\nvalue = 5.0\ntolerance = 0.01\n";
    std::fs::write(&file, &text).unwrap();
    let path = file.to_str().unwrap();
    let o = ruch(&["check", path]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    // The false claim's `quantity`, 1-based.
    let lines: Vec<&str> = text.lines().collect();
    let quantity = lines
        .iter()
        .rposition(|l| l.starts_with("quantity"))
        .unwrap()
        + 1;
    let message = stdout(&o);
    assert!(
        message.contains(&format!(
            "{path}:{quantity}:12: expectation failed: euler energy_ratio"
        )) && message.contains("measured 5.35")
            && message.contains("expected 5e0 within 1e-2 relative"),
        "{message}"
    );
    assert!(ruch(&["check", "--no-expect", path]).status.success());
    std::fs::remove_dir_all(&dir).unwrap();
}

//! Work and output bounded before any is done (issue #22): the app's work for `snapshot` and
//! `record`, a recording's size, a lesson file's parse, its claims' locations, a plot's
//! destination. A command that would run for hours fails its deadline instead.

use std::process::Command;

use super::hostile::{HEAD, refused, ruch, temp_dir, temp_lesson};

/// A 2-D rope of `beads` bodies between two fixed ends.
fn rope(beads: usize) -> String {
    format!(
        "[lesson]\nid = \"rope\"\ntitle = \"t\"\nsummary = \"s\"\n[sim]\ndimensions = 2\ndt = 0.001\n\
         [[body]]\nname = \"a\"\nfixed = true\nposition = [0, 0]\n\
         [[body]]\nname = \"b\"\nfixed = true\nposition = [10, 0]\n\
         [[chain]]\nfrom = \"a\"\nto = \"b\"\ncount = {beads}\nmass = 0.01\nstiffness = 1000\n"
    )
}

#[test]
fn snapshot_and_record_refuse_work_beyond_the_budget_before_any() {
    let rope = temp_lesson("rope.toml", &rope(100_000));
    // 10⁴ steps of 10⁵ bodies under five methods (10 force evaluations a step): 10¹⁰.
    let o = ruch(&["snapshot", &rope, "--steps", "10000"]);
    assert_eq!(o.status.code(), Some(1), "{}", o.stderr);
    assert!(o.stdout.is_empty());
    assert!(
        o.stderr.contains(
            "--steps 10000: 10000 steps of 100002 bodies, 10 force evaluations a step (one lane \
             a method), are 1.00e10 body evaluations; a snapshot takes at most 2e9"
        ),
        "{}",
        o.stderr
    );
    let o = ruch(&["snapshot", &rope, "--time", "10"]);
    assert!(
        o.stderr.contains("--time 10: 10000 steps of"),
        "{}",
        o.stderr
    );
    // A recording's steps are counted at speed ×1: 10 s are 10⁴ steps of the rope too.
    let o = ruch(&["record", &rope, "--time", "10"]);
    assert_eq!(o.status.code(), Some(1), "{}", o.stderr);
    assert!(o.stdout.is_empty(), "nothing is written before the refusal");
    assert!(
        o.stderr
            .contains("are 1.00e10 body evaluations; a recording takes at most 2e9"),
        "{}",
        o.stderr
    );
}

#[test]
fn a_recording_is_bounded_by_its_cells_and_refused_before_its_first_line() {
    // The issue's ≈ 24 GB recording: 216,001 frames of 10⁶ cells.
    let o = ruch(&[
        "record",
        "oscillator",
        "--time",
        "3600",
        "--fps",
        "60",
        "--size",
        "1000x1000",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", o.stderr);
    assert!(o.stdout.is_empty());
    assert!(
        o.stderr.contains(
            "--time 3600 --fps 60 --size 1000x1000: 216001 frames of 1000000 cells are 2.16e11 \
             cells; a recording draws at most 1e8"
        ),
        "{}",
        o.stderr
    );
    // A time too short for a second frame is refused first too, not after the recording.
    let o = ruch(&["record", "oscillator", "--time", "0.01"]);
    assert_eq!(o.status.code(), Some(1), "{}", o.stderr);
    assert!(o.stdout.is_empty(), "{}", o.stdout);
    assert!(
        o.stderr.contains("records no frame after the first"),
        "{}",
        o.stderr
    );
}

#[test]
fn every_builtin_lesson_and_documented_example_is_within_the_bounds() {
    for (id, _) in ruch::lesson::BUILTIN {
        let lesson = ruch::lesson::builtin(id).unwrap();
        let duration = lesson.duration.to_string();
        let o = ruch(&["snapshot", id, "--time", &duration, "--size", "80x24"]);
        assert_eq!(o.status.code(), Some(0), "{id}: {}", o.stderr);
        let o = ruch(&["record", id, "--time", "2", "--fps", "60"]);
        assert_eq!(o.status.code(), Some(0), "{id}: {}", o.stderr);
    }
    // The largest of docs/cli.md, README.md and docs/guide.md, and the former step limit.
    for args in [
        &["snapshot", "oscillator", "--time", "10", "--size", "80x24"][..],
        &[
            "snapshot",
            "damped-oscillator",
            "--time",
            "8",
            "--size",
            "104x28",
        ],
        &[
            "record",
            "oscillator",
            "--time",
            "0.2",
            "--fps",
            "5",
            "--size",
            "40x12",
        ],
    ] {
        assert_eq!(ruch(args).status.code(), Some(0), "{args:?}");
    }
}

/// `HEAD` and a body, then `x = [ITEM, ITEM, …]` to 4 MiB.
pub(super) fn filled(item: &str) -> String {
    let mut text = format!("{HEAD}[[body]]\nname = \"b\"\nmass = 1\nposition = [0]\nx = [");
    let room = ruch::lesson::MAX_FILE_BYTES as usize - text.len() - 2;
    text.push_str(&item.repeat(room / item.len()));
    text.push_str("]\n");
    text
}

#[test]
fn a_file_of_dotted_tables_is_refused_before_toml_builds_them() {
    // 174,757 inline tables of ten tables each once peaked at 2 GB (tests/it/alloc.rs counts
    // the parse's memory); refused at the first table beyond the budget.
    let said = refused("dotted.toml", &filled("{a.b.c.d.e.f.g.h.i.j=1},"));
    assert!(
        said.starts_with(":12:")
            && said.ends_with(
                ": the file holds more than a lesson file may: 2097152 numbers, a list counting \
                 as 3 and a table as 9 (a [header], an inline table, each dot of a dotted key); \
                 this is the first beyond"
            ),
        "{said}"
    );
    // The densest array of values is within the budget: toml's own error, the unknown key.
    let said = refused("dense.toml", &filled("1,"));
    assert!(said.contains("unknown field `x`"), "{said}");
}

#[test]
fn many_claims_are_located_in_one_pass() {
    // 59,000 claims; counting each one's line from the start of the file took minutes.
    let claim = "[[expect]]\nintegrator = \"euler\"\nquantity = \"overflowed\"\nvalue = false\n";
    let text = format!(
        "{HEAD}[[body]]\nname = \"b\"\nmass = 1\nposition = [0]\n{}",
        claim.repeat(59_000)
    );
    let path = temp_lesson("claims.toml", &text);
    let o = ruch(&["check", "--no-expect", &path]);
    assert_eq!(o.status.code(), Some(0), "{}{}", o.stdout, o.stderr);
    // The place of an error after them all is still right: the claim after them begins on
    // line 12 + 4 × 59,000.
    let wrong = format!(
        "{text}[[expect]]\nintegrator = \"euler\"\nquantity = \"position_error\"\nbelow = 1\n"
    );
    let said = refused("claims-wrong.toml", &wrong);
    assert!(
        said.starts_with(&format!(":{}:", 12 + 4 * 59_000)),
        "{said}"
    );
}

#[test]
fn a_plot_is_written_only_to_a_regular_file() {
    let fifo = temp_dir().join("plot.svg");
    let _ = std::fs::remove_file(&fifo);
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let fifo = fifo.display().to_string();
    // Opening a FIFO to write waits for a reader: it must be refused, not opened.
    let o = ruch(&["report", "free-fall", "--plot", &fifo]);
    assert_eq!(o.status.code(), Some(1), "{}", o.stderr);
    assert!(
        o.stderr.contains(&format!(
            "--plot {fifo}: it is not a regular file (a FIFO, a socket or a device); the plot is \
             written to a file"
        )),
        "{}",
        o.stderr
    );
    let dir = temp_dir().join("plot-dir.svg");
    std::fs::create_dir_all(&dir).unwrap();
    let o = ruch(&["report", "free-fall", "--plot", dir.to_str().unwrap()]);
    assert!(o.stderr.contains(": it is a directory;"), "{}", o.stderr);
}

//! `ruch record`: an asciicast v2 file whose frames, replayed in a terminal emulator, are the app's
//! own frames, with the keys pressed when asked.

use std::process::Command;

fn record(args: &[&str]) -> (String, String, Option<i32>) {
    let out = Command::new(env!("CARGO_BIN_EXE_ruch"))
        .arg("record")
        .args(args)
        .output()
        .unwrap();
    (
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
        out.status.code(),
    )
}

/// The asciicast v2 format: a header object, then one `[time, "o", data]` array per line, times
/// in seconds never going back.
fn parse(cast: &str) -> (serde_json::Value, Vec<(f64, String)>) {
    let mut lines = cast.lines();
    let header: serde_json::Value = serde_json::from_str(lines.next().unwrap()).unwrap();
    assert_eq!(header["version"], 2);
    assert!(header["width"].is_u64() && header["height"].is_u64());
    let events: Vec<(f64, String)> = lines
        .map(|line| {
            let event: serde_json::Value = serde_json::from_str(line).unwrap();
            let array = event.as_array().expect("an event is an array");
            assert_eq!(array.len(), 3, "{line}");
            assert_eq!(array[1], "o", "only output events");
            (
                array[0].as_f64().unwrap(),
                array[2].as_str().unwrap().to_owned(),
            )
        })
        .collect();
    assert!(
        events.windows(2).all(|w| w[0].0 <= w[1].0),
        "times never go back"
    );
    (header, events)
}

#[test]
fn a_recording_replays_to_the_apps_frames_with_its_keys() {
    let (cast, err, code) = record(&[
        "oscillator",
        "--time",
        "2",
        "--fps",
        "10",
        "--size",
        "120x40",
        "--keys",
        "0.5:e 1:space",
    ]);
    assert_eq!(code, Some(0), "{err}");
    let (header, events) = parse(&cast);
    assert_eq!(
        (header["width"].as_u64(), header["height"].as_u64()),
        (Some(120), Some(40))
    );
    assert_eq!(
        events.len(),
        22,
        "frames at 0, 0.1, … 2 s, then the restoring event"
    );
    assert_eq!(events.last().unwrap().0, 2.0);
    let size = |n| std::num::NonZeroU16::new(n).unwrap();
    let mut screen = vt100::Parser::new(size(40), size(120), 0);
    for (_, data) in &events {
        screen.process(data.as_bytes());
    }
    let text = screen.screen().contents();
    // Paused at 1 s by the space: the clock stopped there, and `e` had switched the plots.
    assert!(
        text.contains("t = 1.00 s") && text.contains("paused"),
        "{text}"
    );
    assert_eq!(text.matches("log₁₀|ΔE/E₀|").count(), 3, "{text}");
    // A player's terminal is left as it was: the cursor shown, the attributes reset.
    assert!(
        !screen.screen().hide_cursor(),
        "the cast ends with the cursor shown"
    );
    assert!(events.last().unwrap().1.ends_with("\x1b[?25h\x1b[0m"));
}

#[test]
fn bad_keys_and_times_are_refused_with_the_reason() {
    for (args, wanted) in [
        (&["oscillator", "--keys", "2+"][..], "expected SECONDS:KEY"),
        (
            &["oscillator", "--keys", "x:+"][..],
            "not a time in seconds",
        ),
        (&["oscillator", "--keys", "1:nokey"][..], "unknown key"),
        (
            &["oscillator", "--time", "-1"][..],
            "seconds from 0 to 3600",
        ),
        (&["oscillator", "--fps", "0"][..], "1..=60"),
    ] {
        let (out, err, code) = record(args);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        assert!(out.is_empty() && err.contains(wanted), "{args:?}: {err}");
    }
}

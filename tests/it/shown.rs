//! What reaches the terminal (issue #22): file names escaped in every message that prints
//! them, invisible format characters refused in a lesson's text like the controls, and
//! `[[expect]]`'s type errors in the lesson's words.

use super::hostile::{HEAD, bob, refused, ruch, temp_dir, temp_lesson};

/// A file name that sets the window title and hides the rest of the line, as a glob may find.
const HOSTILE_NAME: &str = "esc-\u{1b}]0;PWNED\u{7}-\u{202e}txt.toml";

fn unprintable(text: &str) -> bool {
    text.chars()
        .any(|c| c.is_control() && c != '\n' || ('\u{2028}'..='\u{202e}').contains(&c))
}

#[test]
fn file_names_are_escaped_in_every_message() {
    let escaped = "esc-\\u{1b}]0;PWNED\\u{7}-\\u{202e}txt.toml";
    // `check`'s "expectation failed" line.
    let claim = "[[expect]]\nintegrator = \"euler\"\nquantity = \"overflowed\"\nvalue = true\n";
    let path = temp_lesson(HOSTILE_NAME, &(bob("", "1", "0", "0") + claim));
    let o = ruch(&["check", &path]);
    assert_eq!(o.status.code(), Some(1), "{}", o.stderr);
    assert!(
        o.stdout.contains(": expectation failed: euler overflowed"),
        "{}",
        o.stdout
    );
    // The size refusals of `stability` and `report`.
    let big = format!(
        "{}[[body]]\nname = \"a\"\nfixed = true\nposition = [0]\n[[chain]]\nfrom = \"a\"\nto = \
         \"bob\"\ncount = 100000\nmass = 1\nstiffness = 1\n",
        bob("", "1", "1", "0")
    );
    let dir = temp_dir().join("big");
    std::fs::create_dir_all(&dir).unwrap();
    let big_path = dir.join(HOSTILE_NAME);
    std::fs::write(&big_path, big).unwrap();
    let big_path = big_path.to_str().unwrap();
    let refusals = [ruch(&["stability", big_path]), ruch(&["report", big_path])];
    // `--plot`'s errors: a name that is not *.svg, a directory that does not exist.
    let plots = [
        ruch(&["report", "free-fall", "--plot", HOSTILE_NAME]),
        ruch(&[
            "report",
            "free-fall",
            "--plot",
            &format!("/nonexistent/{HOSTILE_NAME}.svg"),
        ]),
    ];
    assert!(!unprintable(&o.stderr), "{:?}", o.stderr);
    for said in [&o.stdout]
        .into_iter()
        .chain(refusals.iter().chain(&plots).map(|o| &o.stderr))
    {
        assert!(!unprintable(said), "{said:?}");
        assert!(said.contains(escaped), "{said:?}");
    }
    assert!(
        refusals
            .iter()
            .all(|o| o.stderr.contains("force terms (bodies, springs"))
    );
    assert!(plots.iter().all(|o| o.stderr.contains("--plot ")));
}

#[test]
fn format_characters_are_refused_as_controls_are() {
    let body = "[[body]]\nname = \"b\"\nmass = 1\nposition = [0]\n";
    for (name, lesson, said) in [
        (
            "rlo.toml",
            HEAD.replace("title = \"t\"", "title = \"a\\u202Eb\"") + body,
            ":3:9: the lesson title holds the invisible format character U+202E at character 2; \
             only printable text is allowed",
        ),
        (
            "isolate.toml",
            HEAD.replace("summary = \"s\"", "summary = \"\\u2066s\"") + body,
            ":4:11: the lesson summary holds the invisible format character U+2066 at character \
             1; only printable text is allowed",
        ),
        (
            "separator.toml",
            HEAD.replace("summary = \"s\"", "summary = \"s\"\ntext = \"a\\u2029b\"") + body,
            ":5:8: the lesson text holds the invisible format character U+2029 at character 2; \
             only printable text, newlines and tabs are allowed",
        ),
        (
            "name.toml",
            HEAD.to_owned() + &body.replace("name = \"b\"", "name = \"b\\uFEFF\""),
            ":9:8: body name \"b\\u{feff}\" must be non-empty and printable",
        ),
        (
            "joiner.toml",
            HEAD.replace("title = \"t\"", "title = \"a\\u200Db\"") + body,
            ":3:9: the lesson title holds the invisible format character U+200D at character 2; \
             only printable text is allowed",
        ),
    ] {
        assert_eq!(refused(name, &lesson), said, "{name}");
    }
    // A joiner inside an emoji sequence is one emoji, not a hidden character.
    let path = temp_lesson(
        "emoji.toml",
        &(HEAD.replace("title = \"t\"", "title = \"a 👩‍💻 and a 👨‍👩‍👧\"") + body),
    );
    let o = ruch(&["check", &path]);
    assert_eq!(o.status.code(), Some(0), "{}", o.stdout);
}

#[test]
fn claims_with_a_wrong_type_are_told_in_the_lessons_words() {
    let claim = |lines: &str| {
        format!(
            "{HEAD}[[body]]\nname = \"b\"\nmass = 1\nposition = [0]\n[[expect]]\n\
             integrator = \"euler\"\n{lines}\n"
        )
    };
    for (name, text, said) in [
        (
            "value.toml",
            claim("quantity = \"energy_ratio\"\nvalue = \"x\"\ntolerance = 0.1"),
            ":15:9: expectation: value must be a number, or true or false for quantity \
             \"overflowed\" (it is the string \"x\")",
        ),
        (
            "list.toml",
            claim("quantity = \"energy_ratio\"\nvalue = [1]\ntolerance = 0.1"),
            ":15:9: expectation: value must be a number, or true or false for quantity \
             \"overflowed\" (it is a list)",
        ),
        (
            "quantity.toml",
            claim("quantity = 1"),
            ":14:12: expectation: quantity must be a quantity's name, a string (it is the whole \
             number 1)",
        ),
        (
            "dt.toml",
            claim("quantity = \"energy_ratio\"\ndt = \"x\"\nbelow = 1"),
            ":15:6: expectation: dt must be a number (it is the string \"x\")",
        ),
        (
            "steps.toml",
            claim("quantity = \"energy_ratio\"\nsteps = 1.5\nbelow = 1"),
            ":15:9: expectation: steps must be a whole number (it is the number 1.5)",
        ),
        (
            "below.toml",
            claim("quantity = \"energy_ratio\"\nbelow = true"),
            ":15:9: expectation: below must be a number (it is true)",
        ),
        (
            "integrator.toml",
            claim("quantity = \"energy_ratio\"\nbelow = 1")
                .replace("integrator = \"euler\"", "integrator = 1"),
            ":13:14: expectation: integrator must be a method's name or \"all\", a string (it is \
             the whole number 1)",
        ),
        (
            "versus.toml",
            claim("quantity = \"distance\"\nversus = \"all\"\nbelow = 1"),
            ":15:10: expectation: versus \"all\" must be one method: euler, euler-cromer, verlet, \
             rk4, yoshida4, implicit-euler, implicit-midpoint, xpbd",
        ),
        (
            "table.toml",
            claim("quantity = \"energy_ratio\"\nbelow = 1").replace("[[expect]]", "[expect]"),
            ":12:1: expect must be an array of tables (it is a table)",
        ),
    ] {
        assert_eq!(refused(name, &text), said, "{name}");
    }
}

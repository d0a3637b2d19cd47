//! The shell examples of README.md and docs/*.md, run against the binary: every `$ ruch …` line of
//! a ```console block, its output checked against the lines under it (`...` skips lines, `[..]`
//! part of a line, `? N` after the command is its exit code), so that the docs cannot drift from
//! what ruch does.

use std::path::PathBuf;

#[test]
fn the_docs_examples_print_what_they_show() {
    trycmd::TestCases::new()
        .register_bin("ruch", PathBuf::from(env!("CARGO_BIN_EXE_ruch")))
        .timeout(std::time::Duration::from_secs(60))
        .case("README.md")
        .case("docs/*.md");
}

/// A `ruch` command in a shell block would never run: those hold the cargo, gcc and python
/// recipes, and `ruch` examples go into console blocks (a ```text block is a synopsis or a
/// format). And the README's lesson is the file its example checks.
#[test]
fn every_ruch_example_is_run() {
    let mut files: Vec<PathBuf> = std::fs::read_dir("docs")
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.retain(|path| path.extension().is_some_and(|ext| ext == "md"));
    files.push("README.md".into());
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let mut language: Option<&str> = None;
        for (number, line) in text.lines().enumerate() {
            if let Some(info) = line.strip_prefix("```") {
                language = match language {
                    None => Some(info.split([' ', ',']).next().unwrap_or_default()),
                    Some(_) => None,
                };
            } else if language.is_some_and(|lang| matches!(lang, "sh" | "bash" | "shell" | "zsh"))
                && line.trim_start_matches("$ ").starts_with("ruch ")
            {
                panic!(
                    "{}:{}: `{line}` is not in a console block",
                    file.display(),
                    number + 1
                );
            }
        }
    }
    let readme = std::fs::read_to_string("README.md").unwrap();
    let lesson = std::fs::read_to_string("docs/examples/my-oscillator.toml").unwrap();
    assert!(
        readme.contains(&format!("```toml\n{lesson}```")),
        "README.md shows another lesson"
    );
}

//! `ruch lessons` and `ruch check`.

use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, SystemTime};

use clap::Args;

use super::Error;
use crate::lesson::{BUILTIN, Lesson, builtin, escape_controls};
use crate::watch::Watch;

pub(super) fn list(out: &mut impl Write) -> Result<(), Error> {
    let lessons: Vec<Lesson> = BUILTIN.iter().filter_map(|(id, _)| builtin(id)).collect();
    let id_width = lessons
        .iter()
        .map(|l| l.id.chars().count())
        .max()
        .unwrap_or(0);
    let title_width = lessons
        .iter()
        .map(|l| l.title.chars().count())
        .max()
        .unwrap_or(0);
    for l in &lessons {
        writeln!(
            out,
            "{:id_width$}  {:title_width$}  {}",
            l.id, l.title, l.summary
        )?;
    }
    Ok(())
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Lesson files (or built-in ids) to check.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<String>,
    /// Validate only: skip the `[[expect]]` claims.
    #[arg(long)]
    pub no_expect: bool,
    /// Check the files, then each file again whenever it is saved, until Ctrl-C; the exit status
    /// is then that of every file's last check.
    #[arg(long)]
    pub watch: bool,
}

pub(super) fn check(args: &CheckArgs, out: &mut impl Write) -> Result<(), Error> {
    if args.watch {
        return watch(args, out);
    }
    let passed = args
        .files
        .iter()
        .map(|file| check_file(file, !args.no_expect, out))
        .collect::<Result<Vec<bool>, Error>>()?;
    verdict(&passed)
}

/// Checks one lesson file (or built-in id), writing its line (or its errors); whether it passed.
fn check_file(file: &str, expectations: bool, out: &mut impl Write) -> Result<bool, Error> {
    let l = match super::find_lesson(file) {
        Ok(l) => l,
        Err(e) => {
            writeln!(out, "{e}")?;
            return Ok(false);
        }
    };
    let failures = if expectations {
        match crate::expect::check(&l) {
            Ok(failures) => failures,
            Err(refused) => {
                writeln!(out, "{refused}")?;
                return Ok(false);
            }
        }
    } else {
        Vec::new()
    };
    for failure in &failures {
        writeln!(out, "{failure}")?;
    }
    if !failures.is_empty() {
        return Ok(false);
    }
    let claims = if expectations {
        format!(
            ", {}",
            count(l.expectations.len(), "expectation", "expectations")
        )
    } else {
        String::new()
    };
    writeln!(
        out,
        "{}: ok: lesson {:?}, {}-D, {}, {}{claims}",
        escape_controls(file),
        l.id,
        l.dimensions,
        count(l.bodies.len(), "body", "bodies"),
        count(l.springs.len(), "spring", "springs")
    )?;
    Ok(true)
}

/// The exit status of files whose checks `passed` or not.
fn verdict(passed: &[bool]) -> Result<(), Error> {
    match passed.iter().filter(|&&ok| !ok).count() {
        0 => Ok(()),
        n => Err(Error::Invalid(format!(
            "{n} of {} lesson files are invalid or make claims that do not hold",
            passed.len()
        ))),
    }
}

/// `--watch`: every file checked, then each file again when it is saved, each round under a line
/// with the time; Ctrl-C (or SIGTERM, SIGHUP, SIGQUIT) ends the watch once the round under way
/// is over (a second one at once), with the status of every file's last check. A built-in
/// lesson is no file: it is checked once.
fn watch(args: &CheckArgs, out: &mut impl Write) -> Result<(), Error> {
    let expectations = !args.no_expect;
    let files: Vec<(usize, &String)> = args
        .files
        .iter()
        .enumerate()
        .filter(|(_, file)| builtin(file).is_none())
        .collect();
    if files.is_empty() {
        return Err(Error::Invalid(
            "--watch: every lesson named is a built-in one, which is no file to watch".into(),
        ));
    }
    for file in args.files.iter().filter(|file| builtin(file).is_some()) {
        super::warn(&format!(
            "note: {} is a built-in lesson: checked once, not watched",
            escape_controls(file)
        ));
    }
    let interrupt = super::interrupt::Interrupt::listen()?;
    let paths: Vec<PathBuf> = files.iter().map(|(_, file)| PathBuf::from(file)).collect();
    let mut watch = Watch::new(&paths).map_err(|why| Error::Invalid(format!("--watch: {why}")))?;
    writeln!(
        out,
        "── {} · {}; each is checked again when saved; Ctrl-C ends ──",
        time_of_day(),
        count(files.len(), "file watched", "files watched"),
    )?;
    let mut passed = Vec::with_capacity(args.files.len());
    for file in &args.files {
        passed.push(check_file(file, expectations, out)?);
    }
    out.flush()?;
    while interrupt.received().is_none() {
        let saved = watch.saved(LOOK_FOR_SIGNALS);
        if saved.is_empty() {
            continue;
        }
        let names: Vec<String> = saved.iter().map(|&i| escape_controls(files[i].1)).collect();
        writeln!(out, "── {} · saved: {} ──", time_of_day(), names.join(", "))?;
        for i in saved {
            let (index, file) = files[i];
            passed[index] = check_file(file, expectations, out)?;
        }
        out.flush()?;
    }
    verdict(&passed)
}

/// How long `--watch` waits for a save before it looks whether a signal came.
const LOOK_FOR_SIGNALS: Duration = Duration::from_millis(100);

/// The time of day in UTC, as `14:03:27 UTC`: when a round of `--watch` began.
fn time_of_day() -> String {
    let seconds = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |since| since.as_secs())
        % 86_400;
    format!(
        "{:02}:{:02}:{:02} UTC",
        seconds / 3600,
        seconds / 60 % 60,
        seconds % 60
    )
}

/// "1 body", "22 bodies".
fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

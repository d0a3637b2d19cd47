//! `ruch lessons` and `ruch check`.

use std::io::Write;

use clap::Args;

use super::Error;
use crate::lesson::{BUILTIN, Lesson, builtin, escape_controls};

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
}

pub(super) fn check(args: &CheckArgs, out: &mut impl Write) -> Result<(), Error> {
    let (files, expectations) = (&args.files, !args.no_expect);
    let mut invalid = 0;
    for file in files {
        match super::find_lesson(file) {
            Ok(l) => {
                let failures = if expectations {
                    match crate::expect::check(&l) {
                        Ok(failures) => failures,
                        Err(refused) => {
                            invalid += 1;
                            writeln!(out, "{refused}")?;
                            continue;
                        }
                    }
                } else {
                    Vec::new()
                };
                for failure in &failures {
                    writeln!(out, "{failure}")?;
                }
                let claims = if expectations {
                    format!(
                        ", {}",
                        count(l.expectations.len(), "expectation", "expectations")
                    )
                } else {
                    String::new()
                };
                if !failures.is_empty() {
                    invalid += 1;
                    continue;
                }
                writeln!(
                    out,
                    "{}: ok: lesson {:?}, {}-D, {}, {}{claims}",
                    escape_controls(file),
                    l.id,
                    l.dimensions,
                    count(l.bodies.len(), "body", "bodies"),
                    count(l.springs.len(), "spring", "springs")
                )?;
            }
            Err(e) => {
                invalid += 1;
                writeln!(out, "{e}")?;
            }
        }
    }
    match invalid {
        0 => Ok(()),
        n => Err(Error::Invalid(format!(
            "{n} of {} lesson files are invalid or make claims that do not hold",
            files.len()
        ))),
    }
}

/// "1 body", "22 bodies".
fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

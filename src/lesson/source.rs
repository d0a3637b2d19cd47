//! A lesson's source text, and the checks of single values that point an error at the value.

use std::io::Read;
use std::ops::Range;
use std::path::Path;

use toml::Spanned;

use super::{LessonError, SMALLEST_POSITIVE};
use crate::core::DIVERGED_BEYOND;

/// Builds errors that point into one source text.
pub(super) struct Source<'a> {
    pub text: &'a str,
    pub origin: &'a str,
}

impl Source<'_> {
    pub(super) fn error(&self, span: Range<usize>, message: impl AsRef<str>) -> LessonError {
        let offset = span.start.min(self.text.len());
        let before = &self.text[..self.text.floor_char_boundary(offset)];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        LessonError::new(self.origin, Some((line, column)), message)
    }

    pub(super) fn at<T>(&self, value: &Spanned<T>, message: impl AsRef<str>) -> LessonError {
        self.error(value.span(), message)
    }

    /// Text shown to people (title, summary, text): no control character, which could steer the
    /// terminal (ESC, BEL), but the newlines and tabs of `multiline` text.
    pub(super) fn printable(
        &self,
        value: &Spanned<String>,
        what: &str,
        multiline: bool,
    ) -> Result<(), LessonError> {
        let text = value.get_ref();
        // A CRLF file keeps its "\r\n" in multi-line strings: that CR is part of a newline.
        let allowed = |i: usize, c: char| {
            multiline && (c == '\n' || c == '\t' || (c == '\r' && text[i + 1..].starts_with('\n')))
        };
        match text
            .char_indices()
            .find(|&(i, c)| c.is_control() && !allowed(i, c))
        {
            None => Ok(()),
            Some((i, c)) => Err(self.at(
                value,
                format!(
                    "{what} holds the control character U+{:04X} at character {}; {}",
                    c as u32,
                    text[..i].chars().count() + 1,
                    if multiline {
                        "only printable text, newlines and tabs are allowed"
                    } else {
                        "only printable text is allowed"
                    }
                ),
            )),
        }
    }

    /// A finite number that satisfies `ok`, which `rule` describes ("> 0", ">= 0").
    pub(super) fn number(
        &self,
        value: &Spanned<f64>,
        what: &str,
        rule: &str,
        ok: impl Fn(f64) -> bool,
    ) -> Result<f64, LessonError> {
        let x = *value.get_ref();
        if x.is_finite() && ok(x) {
            Ok(x)
        } else {
            Err(self.at(
                value,
                format!(
                    "{what} must be a finite number {rule} (it is {})",
                    crate::units::round_trip(x)
                ),
            ))
        }
    }

    /// A finite number > 0, and not so small that its inverse overflows (dt, masses).
    pub(super) fn positive(&self, value: &Spanned<f64>, what: &str) -> Result<f64, LessonError> {
        let x = self.number(value, what, "> 0", |x| x > 0.0)?;
        if x < SMALLEST_POSITIVE {
            return Err(self.at(
                value,
                format!(
                    "{what} is {}, too small to compute with: at least {SMALLEST_POSITIVE:e}",
                    crate::units::round_trip(x)
                ),
            ));
        }
        Ok(x)
    }

    pub(super) fn non_negative(
        &self,
        value: Option<&Spanned<f64>>,
        what: &str,
    ) -> Result<f64, LessonError> {
        value.map_or(Ok(0.0), |v| self.number(v, what, ">= 0", |x| x >= 0.0))
    }

    /// A position or velocity: a [`vector`](Self::vector) whose components are below
    /// [`DIVERGED_BEYOND`] in magnitude, so that a run does not start diverged.
    pub(super) fn state_vector(
        &self,
        value: &Spanned<Vec<f64>>,
        what: &str,
        dimensions: usize,
    ) -> Result<[f64; 3], LessonError> {
        let v = self.vector(value, what, dimensions)?;
        match v.iter().find(|x| x.abs() >= DIVERGED_BEYOND) {
            Some(x) => Err(self.at(
                value,
                format!(
                    "{what} must hold numbers below {DIVERGED_BEYOND:e} in magnitude (it holds {})",
                    crate::units::round_trip(*x)
                ),
            )),
            None => Ok(v),
        }
    }

    /// A rest length: a number >= 0 below [`DIVERGED_BEYOND`], like the distances it stands for.
    pub(super) fn length(&self, value: &Spanned<f64>, what: &str) -> Result<f64, LessonError> {
        self.number(
            value,
            what,
            &format!(">= 0 and below {DIVERGED_BEYOND:e}"),
            |x| (0.0..DIVERGED_BEYOND).contains(&x),
        )
    }

    /// A vector of exactly `dimensions` finite numbers, padded to three.
    pub(super) fn vector(
        &self,
        value: &Spanned<Vec<f64>>,
        what: &str,
        dimensions: usize,
    ) -> Result<[f64; 3], LessonError> {
        let v = value.get_ref();
        if v.len() != dimensions {
            let s = if dimensions == 1 { "" } else { "s" };
            return Err(self.at(
                value,
                format!(
                    "{what} needs {dimensions} number{s} (the lesson is {dimensions}-D), it has {}",
                    v.len()
                ),
            ));
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(self.at(
                value,
                format!(
                    "{what} must hold finite numbers (it holds {})",
                    crate::units::round_trip(*x)
                ),
            ));
        }
        let mut padded = [0.0; 3];
        padded[..dimensions].copy_from_slice(v);
        Ok(padded)
    }
}

/// The bytes of the regular file at `path`, at most `limit` of them. Only a regular file is
/// opened (opening a FIFO waits for a writer); the read itself is bounded, so a file that grows,
/// or a path that turns into a device, still cannot exceed the limit.
pub(super) fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, String> {
    let cannot = |e: std::io::Error| format!("cannot read: {e}");
    let metadata = std::fs::metadata(path).map_err(cannot)?;
    if !metadata.is_file() {
        let kind = if metadata.is_dir() {
            "a directory"
        } else {
            "not a regular file (a FIFO, a socket or a device)"
        };
        return Err(format!(
            "cannot read: it is {kind}; lessons are read from files"
        ));
    }
    let too_big = |size: String| {
        format!(
            "the file is {size} bytes; lesson files may be at most {limit} bytes ({} MiB)",
            limit >> 20
        )
    };
    if metadata.len() > limit {
        return Err(too_big(metadata.len().to_string()));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|file| file.take(limit + 1).read_to_end(&mut bytes))
        .map_err(cannot)?;
    if bytes.len() as u64 > limit {
        return Err(too_big(format!("more than {limit}")));
    }
    Ok(bytes)
}

/// The file's bytes as text, or an error at the first byte that is not UTF-8.
pub(super) fn utf8<'a>(bytes: &'a [u8], origin: &str) -> Result<&'a str, LessonError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let offset = e.valid_up_to();
        let valid = std::str::from_utf8(&bytes[..offset]).expect("valid up to the offset");
        Source {
            text: valid,
            origin,
        }
        .error(
            offset..offset,
            format!(
                "the file is not UTF-8 text: invalid byte 0x{:02X} at byte offset {offset}",
                bytes[offset]
            ),
        )
    })
}

/// `text` with every control character escaped (`\u{1b}`, `\n`): lesson content quoted in a
/// message (a key, a variant, a name) can then never steer the terminal it is printed on.
pub fn escape_controls(text: &str) -> String {
    let mut escaped = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() {
            escaped.extend(c.escape_debug());
        } else {
            escaped.push(c);
        }
    }
    escaped
}

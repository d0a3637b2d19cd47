//! A lesson's source text, and the checks of single values that point an error at the value.

use std::cell::Cell;
use std::io::Read;
use std::ops::Range;
use std::path::Path;

use toml::Spanned;

use super::{LessonError, SMALLEST_POSITIVE, printable};
use crate::core::DIVERGED_BEYOND;

/// Builds errors that point into one source text.
pub(super) struct Source<'a> {
    pub text: &'a str,
    pub origin: &'a str,
    /// The last place located, from which the next one is counted when it lies further on:
    /// the claims of a file are located in file order, each counted from the one before, so
    /// locating all of them reads the file once (counting from the start each time was
    /// quadratic: 59,040 `[[expect]]` tables took minutes).
    last: Cell<Place>,
}

/// A byte offset with its 1-based line and column (in characters).
#[derive(Clone, Copy)]
struct Place {
    offset: usize,
    line: usize,
    column: usize,
}

impl Place {
    const START: Self = Self {
        offset: 0,
        line: 1,
        column: 1,
    };
}

impl<'a> Source<'a> {
    pub(super) fn new(text: &'a str, origin: &'a str) -> Self {
        Self {
            text,
            origin,
            last: Cell::new(Place::START),
        }
    }

    /// The line and column of byte `offset` (clamped to the text, and to a character
    /// boundary), counted on from the last place located unless that lies beyond `offset`.
    pub(super) fn locate(&self, offset: usize) -> (usize, usize) {
        let offset = self.text.floor_char_boundary(offset.min(self.text.len()));
        let mut place = self.last.get();
        if place.offset > offset {
            place = Place::START;
        }
        for c in self.text[place.offset..offset].chars() {
            if c == '\n' {
                place.line += 1;
                place.column = 1;
            } else {
                place.column += 1;
            }
        }
        place.offset = offset;
        self.last.set(place);
        (place.line, place.column)
    }

    pub(super) fn error(&self, span: Range<usize>, message: impl AsRef<str>) -> LessonError {
        LessonError::new(self.origin, Some(self.locate(span.start)), message)
    }

    pub(super) fn at<T>(&self, value: &Spanned<T>, message: impl AsRef<str>) -> LessonError {
        self.error(value.span(), message)
    }

    /// Text shown to people (title, summary, text): no control or format character, which could
    /// steer the terminal (ESC, BEL) or reorder and hide text (U+202E), but the newlines and tabs
    /// of `multiline` text and the joiners of emoji (see [`printable`]).
    pub(super) fn printable(
        &self,
        value: &Spanned<String>,
        what: &str,
        multiline: bool,
    ) -> Result<(), LessonError> {
        let text = value.get_ref();
        match printable::first_unprintable(text, multiline) {
            None => Ok(()),
            Some((i, c)) => Err(self.at(
                value,
                format!(
                    "{what} holds the {} U+{:04X} at character {}; {}",
                    printable::kind(c),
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
    if let Some(kind) = irregular(&metadata) {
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

/// What a path that is no regular file is ("a directory", "not a regular file (a FIFO, …)"),
/// or `None` for a regular file: lessons are read, and plots written, only to regular files.
pub fn irregular(metadata: &std::fs::Metadata) -> Option<&'static str> {
    if metadata.is_file() {
        None
    } else if metadata.is_dir() {
        Some("a directory")
    } else {
        Some("not a regular file (a FIFO, a socket or a device)")
    }
}

/// The file's bytes as text, or an error at the first byte that is not UTF-8.
pub(super) fn utf8<'a>(bytes: &'a [u8], origin: &str) -> Result<&'a str, LessonError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let offset = e.valid_up_to();
        let valid = std::str::from_utf8(&bytes[..offset]).expect("valid up to the offset");
        Source::new(valid, origin).error(
            offset..offset,
            format!(
                "the file is not UTF-8 text: invalid byte 0x{:02X} at byte offset {offset}",
                bytes[offset]
            ),
        )
    })
}

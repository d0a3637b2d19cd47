//! A lesson's source text, and the checks of single values that point an error at the value.

use std::ops::Range;

use toml::Spanned;

use super::LessonError;

/// Builds errors that point into one source text.
pub(super) struct Source<'a> {
    pub text: &'a str,
    pub origin: &'a str,
}

impl Source<'_> {
    pub(super) fn error(&self, span: Range<usize>, message: impl Into<String>) -> LessonError {
        let offset = span.start.min(self.text.len());
        let before = &self.text[..self.text.floor_char_boundary(offset)];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        LessonError {
            origin: self.origin.to_owned(),
            location: Some((line, column)),
            message: message.into(),
        }
    }

    pub(super) fn at<T>(&self, value: &Spanned<T>, message: impl Into<String>) -> LessonError {
        self.error(value.span(), message)
    }

    /// A finite number that satisfies `ok`, which `rule` describes ("> 0", ">= 0").
    pub(super) fn number(
        &self,
        value: &Spanned<f64>,
        what: &str,
        rule: &str,
        ok: fn(f64) -> bool,
    ) -> Result<f64, LessonError> {
        let x = *value.get_ref();
        if x.is_finite() && ok(x) {
            Ok(x)
        } else {
            Err(self.at(
                value,
                format!("{what} must be a finite number {rule} (it is {x})"),
            ))
        }
    }

    /// A finite number > 0, and not so small that its inverse overflows (dt, masses).
    pub(super) fn positive(&self, value: &Spanned<f64>, what: &str) -> Result<f64, LessonError> {
        let x = self.number(value, what, "> 0", |x| x > 0.0)?;
        if x < 1e-300 {
            return Err(self.at(
                value,
                format!("{what} is {x:e}, too small to compute with: at least 1e-300"),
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
                format!("{what} must hold finite numbers (it holds {x})"),
            ));
        }
        let mut padded = [0.0; 3];
        padded[..dimensions].copy_from_slice(v);
        Ok(padded)
    }
}

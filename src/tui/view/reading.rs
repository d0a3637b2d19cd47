//! A number on the screen with the words around it, and a row of them fitted to a width: each
//! number whole, with fewer digits, or left out with what follows it, never cut at a border.

use std::borrow::Cow;

use crate::tui::cells;
use crate::units::{short_within, signed_within};

/// `before`, a number, `after`; the number written by `number` in at most the cells it is given.
#[derive(Clone, Debug)]
pub struct Reading {
    pub before: Cow<'static, str>,
    pub value: f64,
    pub after: Cow<'static, str>,
    pub number: fn(f64, usize) -> Option<String>,
}

impl Reading {
    /// The value in [`short_within`]'s form.
    pub fn new(
        before: impl Into<Cow<'static, str>>,
        value: f64,
        after: impl Into<Cow<'static, str>>,
    ) -> Self {
        Self {
            before: before.into(),
            value,
            after: after.into(),
            number: short_within,
        }
    }

    /// A count, whole (an integer is never shortened to a rounding of it).
    pub fn count(
        before: impl Into<Cow<'static, str>>,
        value: usize,
        after: impl Into<Cow<'static, str>>,
    ) -> Self {
        Self {
            number: whole_within,
            ..Self::new(before, value as f64, after)
        }
    }

    /// The value with its sign always shown (a drift).
    pub fn signed(
        before: impl Into<Cow<'static, str>>,
        value: f64,
        after: impl Into<Cow<'static, str>>,
    ) -> Self {
        Self {
            number: signed_within,
            ..Self::new(before, value, after)
        }
    }
}

/// `readings` in `width` cells, in order: each number with as many of its digits as fit; the
/// first reading that does not fit even with one digit is left out with all after it.
pub fn fit(readings: &[Reading], width: usize) -> String {
    let mut line = String::new();
    for reading in readings {
        let words = cells(&reading.before) + cells(&reading.after);
        let room = width.saturating_sub(cells(&line) + words);
        let Some(number) = (reading.number)(reading.value, room) else {
            break;
        };
        line = format!("{line}{}{number}{}", reading.before, reading.after);
    }
    line
}

/// An integer in full, if it fits.
fn whole_within(x: f64, width: usize) -> Option<String> {
    Some(format!("{x:.0}")).filter(|s| s.len() <= width)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readings_give_way_whole() {
        let row = [
            Reading::signed("ΔE/E₀ ", 4.1e-16, ""),
            Reading::new(" |max| ", 4.1e-16, ""),
        ];
        assert_eq!(fit(&row, 28), "ΔE/E₀ +4.1e-16 |max| 4.1e-16");
        assert_eq!(fit(&row, 27), "ΔE/E₀ +4.1e-16 |max| 4e-16");
        assert_eq!(fit(&row, 25), "ΔE/E₀ +4.1e-16");
        assert_eq!(fit(&row, 13), "ΔE/E₀ +4e-16");
        assert_eq!(fit(&row, 5), "");
    }
}

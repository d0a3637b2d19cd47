//! Numbers for people: one formatter for the report, the command line and the app, so that a
//! value reads the same wherever it is shown.

/// A number to 3 significant digits, scientific when very large or small.
pub fn number(x: f64) -> String {
    significant(x, 3)
}

/// A compact number for narrow readouts: 3 significant digits, 2 when scientific.
pub fn short(x: f64) -> String {
    significant(x, short_digits(x))
}

/// [`short`] in at most `width` characters: with fewer digits when it is too wide, `None` when
/// not even one digit fits.
pub fn short_within(x: f64, width: usize) -> Option<String> {
    fitted(x, short_digits(x), width)
}

/// [`short_within`] with the sign always shown, `+` for a positive `x`: for a drift, whose
/// direction is the lesson.
pub fn signed_within(x: f64, width: usize) -> Option<String> {
    if x > 0.0 {
        short_within(x, width.checked_sub(1)?).map(|n| format!("+{n}"))
    } else {
        short_within(x, width)
    }
}

/// `x` to `decimals` decimals in at most `width` characters, so that a running value keeps its
/// width; from 1e5 on, or where that is too wide, as [`short_within`].
pub fn decimals_within(x: f64, decimals: usize, width: usize) -> Option<String> {
    let fixed = format!("{x:.decimals$}");
    if x.abs() < 1e5 && fixed.chars().count() <= width {
        Some(fixed)
    } else {
        short_within(x, width)
    }
}

/// A ratio such as ω·dt in at most `width` characters: three decimals from 0.1 on (so that the
/// header keeps its width as dt changes), three significant digits below, so that a small ratio
/// never reads 0.000.
pub fn ratio_within(x: f64, width: usize) -> Option<String> {
    if x != 0.0 && x.abs() < 0.1 {
        fitted(x, 3, width)
    } else {
        decimals_within(x, 3, width)
    }
}

fn short_digits(x: f64) -> usize {
    if (1e-3..1e5).contains(&x.abs()) { 3 } else { 2 }
}

/// `x` in at most `width` characters: to `digits` significant digits (at least 2, as
/// [`significant`]) if they fit, else to fewer, in exponent form where that is narrower; `None`
/// when not even one digit fits. A number is shown whole, with fewer digits, or not at all:
/// never cut, since a cut number reads as another number (4.1e-16 cut is 4.1e-1).
pub fn fitted(x: f64, digits: usize, width: usize) -> Option<String> {
    let fits = |s: &String| s.chars().count() <= width;
    (1..=digits.max(2))
        .rev()
        .flat_map(|d| [to_digits(x, d), exponent_form(x, d)])
        .find(fits)
}

/// `x` to `digits` significant digits (at least 2), scientific below 1e-3 and from 1e5 on.
pub fn significant(x: f64, digits: usize) -> String {
    to_digits(x, digits.max(2))
}

/// `x` in exponent form to `digits` significant digits (at least 1).
fn exponent_form(x: f64, digits: usize) -> String {
    let decimals = digits.max(1) - 1;
    format!("{x:.decimals$e}")
}

/// `x` to `digits` significant digits (at least 1), scientific below 1e-3 and from 1e5 on.
fn to_digits(x: f64, digits: usize) -> String {
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        exponent_form(x, digits)
    } else {
        let decimals = (digits as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s
        }
    }
}

/// A count with thousands separated: "25,600".
pub fn count(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, d) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(d);
    }
    out
}

/// Seconds in the unit that reads best: "0.8 ms", "12.5 µs", "1.2 s".
pub fn duration(seconds: f64) -> String {
    match seconds {
        s if s >= 1.0 => format!("{} s", number(s)),
        s if s >= 1e-3 => format!("{} ms", number(s * 1e3)),
        s if s >= 1e-6 => format!("{} µs", number(s * 1e6)),
        s => format!("{} ns", number(s * 1e9)),
    }
}

/// `x` for a message: at most 10 significant digits, trailing zeros dropped ("52.26" for
/// 52.260000000000005, "1e-320", "2.5e12"). Exact values belong in the CSV and JSON.
pub fn precise(x: f64) -> String {
    let s = significant(x, 10);
    match s.split_once('e') {
        Some((mantissa, exponent)) if mantissa.contains('.') => {
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            format!("{mantissa}e{exponent}")
        }
        _ => s,
    }
}

/// `x` exactly (shortest round-trip), in exponent form when very large or small: `{}` would
/// print 1e100 as 101 digits. The form of the CSV, and of a value quoted back to its author.
pub fn round_trip(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-5..1e16).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_grouped_by_thousands() {
        assert_eq!(count(0), "0");
        assert_eq!(count(999), "999");
        assert_eq!(count(25_600), "25,600");
        assert_eq!(count(10_000_000), "10,000,000");
    }

    #[test]
    fn a_fitted_number_is_whole_or_absent() {
        assert_eq!(short_within(4.1e-16, 7).as_deref(), Some("4.1e-16"));
        assert_eq!(short_within(4.1e-16, 6).as_deref(), Some("4e-16"));
        assert_eq!(short_within(4.1e-16, 4), None);
        assert_eq!(short_within(0.111, 5).as_deref(), Some("0.111"));
        assert_eq!(short_within(-0.111, 5).as_deref(), Some("-0.11"));
        assert_eq!(short_within(12345.0, 4).as_deref(), Some("1e4"));
        assert_eq!(short_within(6.2e67, 4).as_deref(), Some("6e67"));
        assert_eq!(short_within(f64::INFINITY, 3).as_deref(), Some("inf"));
        assert_eq!(fitted(1.0 / 3.0, 4, 10).as_deref(), Some("0.3333"));
        assert_eq!(signed_within(0.111, 6).as_deref(), Some("+0.111"));
        assert_eq!(signed_within(-0.111, 6).as_deref(), Some("-0.111"));
        assert_eq!(signed_within(0.0, 6).as_deref(), Some("0"));
        assert_eq!(decimals_within(3.0, 2, 8).as_deref(), Some("3.00"));
        assert_eq!(decimals_within(1e308, 2, 8).as_deref(), Some("1.0e308"));
        assert_eq!(ratio_within(0.1, 9).as_deref(), Some("0.100"));
        assert_eq!(ratio_within(0.1 / 1024.0, 9).as_deref(), Some("9.77e-5"));
        assert_eq!(ratio_within(1e150, 9).as_deref(), Some("1.0e150"));
        for width in 0..12 {
            for x in [4.1e-16, -6.2e67, 0.111, 12345.0, 1e308, f64::NAN] {
                if let Some(s) = short_within(x, width) {
                    assert!(s.chars().count() <= width, "{s} in {width}");
                    let shown: f64 = s.parse().unwrap();
                    assert!(
                        shown == x || (shown - x).abs() <= 0.5 * x.abs() || x.is_nan(),
                        "{s} for {x}"
                    );
                }
            }
        }
    }

    #[test]
    fn precise_drops_roundoff_and_zeros() {
        assert_eq!(precise(52.260000000000005), "52.26");
        assert_eq!(precise(-1.0), "-1");
        assert_eq!(precise(1e-300), "1e-300");
        assert_eq!(precise(2.5e12), "2.5e12");
        assert_eq!(precise(0.0), "0");
    }

    #[test]
    fn round_trip_is_exact_and_short() {
        for x in [
            1e100,
            -1e16,
            1e-6,
            0.1,
            52.260000000000005,
            1e15,
            12345.0,
            f64::MAX,
        ] {
            assert_eq!(round_trip(x).parse::<f64>().unwrap(), x);
        }
        assert_eq!(round_trip(1e100), "1e100");
        assert_eq!(round_trip(123.5), "123.5");
        assert_eq!(round_trip(1e-6), "1e-6");
        assert_eq!(round_trip(0.0), "0");
        assert_eq!(round_trip(f64::NAN), "NaN");
    }
}

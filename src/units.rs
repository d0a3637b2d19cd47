//! Numbers for people: one formatter for the report, the command line and the app, so that a
//! value reads the same wherever it is shown.

/// A number to 3 significant digits, scientific when very large or small.
pub fn number(x: f64) -> String {
    significant(x, 3)
}

/// A compact number for narrow readouts: 3 significant digits, 2 when scientific.
pub fn short(x: f64) -> String {
    let digits = if (1e-3..1e5).contains(&x.abs()) { 3 } else { 2 };
    significant(x, digits)
}

/// `x` to `digits` significant digits (at least 2), scientific below 1e-3 and from 1e5 on.
pub fn significant(x: f64, digits: usize) -> String {
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        let decimals = digits.max(2) - 1;
        format!("{x:.decimals$e}")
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

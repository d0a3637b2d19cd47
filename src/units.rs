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

/// Seconds in the unit that reads best: "0.8 ms", "12.5 µs", "1.2 s".
pub fn duration(seconds: f64) -> String {
    match seconds {
        s if s >= 1.0 => format!("{} s", number(s)),
        s if s >= 1e-3 => format!("{} ms", number(s * 1e3)),
        s if s >= 1e-6 => format!("{} µs", number(s * 1e6)),
        s => format!("{} ns", number(s * 1e9)),
    }
}

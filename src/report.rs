//! Measurements that compare integrators: the observed order of convergence.

/// The least-squares slope of log(error) against log(dt): the observed order of a method.
///
/// Points with a non-positive or non-finite error are skipped; `None` if fewer than two remain.
pub fn observed_order(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(dt, e)| *dt > 0.0 && *e > 0.0 && e.is_finite())
        .map(|(dt, e)| (dt.ln(), e.ln()))
        .collect();
    if logs.len() < 2 {
        return None;
    }
    let n = logs.len() as f64;
    let (mx, my) = logs
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (sxy, sxx) = logs.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    Some(sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_power_law_has_its_exponent_as_order() {
        let points: Vec<_> = (0..6)
            .map(|k| 0.1 / f64::powi(2.0, k))
            .map(|dt| (dt, 3.0 * dt * dt))
            .collect();
        assert!((observed_order(&points).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(observed_order(&points[..1]), None);
    }
}

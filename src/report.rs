//! Speed against error: dt sweeps of every integrator on a lesson, timed and checked, with the
//! observed orders, the largest stable dt and a verdict; the long-time behaviour and the resonance
//! sweep as sections of their own; as tables, CSV, JSON or an SVG plot.

pub mod format;
pub mod long;
pub mod plot;
mod progress;
pub mod resonance;
pub mod sweep;
mod timing;

use serde::Serialize;

use crate::core::Integrator;
use crate::units;

pub use long::{LongError, LongReport, long_run};
pub use progress::{Progress, SweepError};
pub use resonance::{ResonancePeak, ResonancePoint, ResonanceReport, resonance};
pub use sweep::{planned_runs, roundoff, sweep, sweeps};
pub use timing::{MIN_TIMED_RUNS, Timing};

/// Position errors below this are roundoff: a method that exact has no order to fit.
pub const ROUNDOFF: f64 = 1e-11;

/// Refuses, before any work, a lesson too big for a report (see
/// [`stability::small_enough`](crate::stability::small_enough)).
pub fn small_enough(lesson: &crate::lesson::Lesson) -> Result<(), String> {
    crate::stability::small_enough(
        lesson,
        "a report",
        "two dozen timed runs over the lesson's duration, and a reference run",
    )
}

/// How many times the scene's size (at least 1 m) a position error may be and still be drawn: a
/// run that ends farther from the reference has not solved the lesson at all (Euler's blown-up
/// rows on spring-chain end up to 2·10¹³² m off, which would squeeze every other method into a
/// corner of the charts).
pub const CHARTED_SIZES: f64 = 1e3;

/// The energy errors the verdicts name the cheapest method for, loose to tight.
pub const VERDICT_TARGETS: [f64; 3] = [1e-3, 1e-6, 1e-9];

/// A method that has not reached the tightest target by the end of the sweep gets further
/// halvings of dt while a run takes at most this many body-steps (steps × bodies).
pub const VERDICT_BUDGET: u64 = 10_000_000;

/// Whether a run of `steps` steps of `bodies` bodies fits [`VERDICT_BUDGET`]: the one rule by which
/// the sweep halves dt on and the verdict says the budget stopped it.
pub fn within_budget(steps: u64, bodies: usize) -> bool {
    steps.saturating_mul(bodies as u64) <= VERDICT_BUDGET
}

/// One integrator at one dt.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub lesson: String,
    pub integrator: Integrator,
    pub dt: f64,
    pub steps: u64,
    /// Evaluations of the scene's forces the checked run took, counted (see
    /// [`Integrator::work`]): the cost of a run on any machine. An overflowed run's stop where it
    /// overflowed.
    pub force_evaluations: u64,
    /// The implicit methods' assemblies (and factorisations) of their matrix, counted the same
    /// way; 0 for the other methods.
    pub assemblies: u64,
    /// The implicit methods' linear solves; 0 for the other methods.
    pub solves: u64,
    /// XPBD's passes over its constraints (one a substep); 0 for the other methods.
    pub sweeps: u64,
    /// The fastest of several timed runs, without energy bookkeeping.
    pub seconds: f64,
    /// The median of the same runs.
    pub median_seconds: f64,
    /// How many runs were timed (after one warm-up).
    pub timed_runs: u32,
    pub ns_per_step: f64,
    /// Largest distance of a body from the reference at the end; `None` once overflowed.
    pub position_error: Option<f64>,
    /// max over the run of |E − E₀| / |E₀|, E = total + dissipated; `None` once overflowed.
    pub energy_error: Option<f64>,
    /// The state overflowed (see [`DIVERGED_BEYOND`](crate::core::DIVERGED_BEYOND)) and the run
    /// stopped. A large but bounded energy error is just a large error.
    pub overflowed: bool,
}

/// What the position error is measured against.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "against")]
pub enum Reference {
    Exact,
    /// A run of RK4, fourth order with or without damping, at [`REFERENCE_REFINEMENT`]⁻¹ of the
    /// sweep's finest step: its error is 8⁴ = 4096 times below RK4's own finest row.
    /// Tagged by the method's contract name, `Integrator::RungeKutta4.name()` (a test checks).
    #[serde(rename = "rk4")]
    RungeKutta4 {
        dt: f64,
    },
}

/// How much finer than the sweep's finest step the reference run is.
pub const REFERENCE_REFINEMENT: u32 = 8;

impl std::fmt::Display for Reference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Exact => f.write_str("the exact solution"),
            Self::RungeKutta4 { dt } => write!(
                f,
                "an RK4 run at dt = {} s (1/{REFERENCE_REFINEMENT} of the finest step)",
                units::number(*dt)
            ),
        }
    }
}

/// Per integrator: how fast the error falls with dt, and how large dt may be.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Order {
    pub lesson: String,
    pub integrator: Integrator,
    /// Least-squares slope of log(position error) against log(dt) over the asymptotic rows: the
    /// finest consecutive pairs whose pairwise orders agree to ±0.1 (at least two pairs);
    /// `None` when none do (not yet asymptotic) or when there is nothing to fit.
    pub order: Option<f64>,
    /// The order between each pair of consecutive rows, coarsest pair first.
    pub pairwise: Vec<f64>,
    /// The largest stable dt of linear theory (see [`stability`](crate::stability); 0: never stable,
    /// ∞: stable at every dt, null in JSON), as `ruch stability` prints it; `None` without an
    /// equilibrium.
    pub max_stable_dt: Option<f64>,
    /// Every stable row's error is at roundoff level (Verlet on free fall): no order to fit.
    #[serde(skip)]
    pub exact_to_roundoff: bool,
}

/// The report of one lesson.
#[derive(Clone, Debug, PartialEq)]
pub struct LessonReport {
    pub lesson: String,
    pub title: String,
    pub duration: f64,
    pub reference: Reference,
    /// How the rows were timed.
    pub timing: Timing,
    /// The largest position error the charts draw: [`CHARTED_SIZES`] times the scene's size,
    /// and at least 1 km.
    pub charted_error: f64,
    pub rows: Vec<Row>,
    pub orders: Vec<Order>,
    /// One sentence per energy-error target of [`VERDICT_TARGETS`].
    pub verdicts: Vec<String>,
    /// The tiny-dt sweep of Verlet with and without compensated sums, when asked for.
    pub roundoff: Vec<Row>,
}

impl LessonReport {
    /// The row's position error, where the charts draw it: measured (not overflowed), above
    /// roundoff and at most [`LessonReport::charted_error`].
    pub fn charted(&self, row: &Row) -> Option<f64> {
        row.position_error
            .filter(|&e| e > ROUNDOFF && !self.beyond_chart(row))
    }

    /// Whether a measured row ends farther off than the charts draw.
    fn beyond_chart(&self, row: &Row) -> bool {
        !row.overflowed && row.position_error.is_some_and(|e| e > self.charted_error)
    }

    /// Which rows end farther off than the charts draw, where any do: "not drawn: Euler's 3
    /// rows ending beyond 1.0e4 m".
    pub fn off_chart(&self) -> Option<String> {
        let counts: Vec<String> = self
            .orders
            .iter()
            .filter_map(|o| {
                let n = self
                    .rows
                    .iter()
                    .filter(|r| r.integrator == o.integrator && self.beyond_chart(r))
                    .count();
                let rows = if n == 1 { "row" } else { "rows" };
                (n > 0).then(|| format!("{}'s {n} {rows}", o.integrator.label()))
            })
            .collect();
        (!counts.is_empty()).then(|| {
            format!(
                "not drawn: {} ending beyond {:.1e} m",
                counts.join(", "),
                self.charted_error
            )
        })
    }
}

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

/// Where the asymptotic range starts: the first of the finest consecutive pairwise orders that all
/// lie within a band 0.1 wide, if at least three do. Two pairs, or pairs that still climb past
/// the band (RK4 on the oscillator at ω·dt = 0.1: 3.86, 3.93, 3.99, which ±0.1 about their mean
/// took in), are not yet asymptotic: a fit over them would report an order the method only tends
/// to.
pub fn asymptotic_pairs(pairwise: &[f64]) -> Option<usize> {
    let settled = |run: &[f64]| {
        let (low, high) = run
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &p| {
                (l.min(p), h.max(p))
            });
        high - low <= 0.1
    };
    (0..pairwise.len().saturating_sub(2)).find(|&first| settled(&pairwise[first..]))
}

/// The methods that have rows, in the order their rows come.
fn methods(rows: &[Row]) -> Vec<Integrator> {
    let mut methods: Vec<Integrator> = rows.iter().map(|r| r.integrator).collect();
    methods.dedup();
    methods
}

/// Orders and stable limits of each integrator that has rows.
pub fn orders(
    lesson: &str,
    rows: &[Row],
    theory: impl Fn(Integrator) -> Option<f64>,
) -> Vec<Order> {
    methods(rows)
        .into_iter()
        .map(|integrator| {
            let stable: Vec<&Row> = rows
                .iter()
                .filter(|r| r.integrator == integrator && !r.overflowed)
                .collect();
            // Errors at roundoff level (Verlet on free fall) say nothing about the order.
            let mut points: Vec<(f64, f64)> = stable
                .iter()
                .filter_map(|r| Some((r.dt, r.position_error?)))
                .filter(|(_, e)| *e > ROUNDOFF)
                .collect();
            points.sort_by(|a, b| b.0.total_cmp(&a.0));
            let pairwise: Vec<f64> = points
                .windows(2)
                .map(|w| (w[0].1 / w[1].1).ln() / (w[0].0 / w[1].0).ln())
                .collect();
            Order {
                lesson: lesson.to_owned(),
                integrator,
                order: asymptotic_pairs(&pairwise)
                    .and_then(|first| observed_order(&points[first..])),
                pairwise,
                max_stable_dt: theory(integrator),
                exact_to_roundoff: !stable.is_empty()
                    && stable
                        .iter()
                        .all(|r| r.position_error.is_some_and(|e| e <= ROUNDOFF)),
            }
        })
        .collect()
}

/// Per target of [`VERDICT_TARGETS`], e.g. "energy error ≤ 1e-3 over 20 s: cheapest Verlet, 800
/// force evaluations (dt = 0.025 s, 9 µs); RK4 880 (…); Euler: not reached within 10⁷ body-steps
/// (down to dt = …)": for each method its coarsest row within the target, cheapest first by
/// force evaluations — the cost on any machine — then the methods that did not get there.
pub fn verdicts(duration: f64, bodies: usize, rows: &[Row]) -> Vec<String> {
    VERDICT_TARGETS
        .iter()
        .map(|&target| verdict(duration, bodies, rows, target))
        .collect()
}

fn verdict(duration: f64, bodies: usize, rows: &[Row], target: f64) -> String {
    let mut reached: Vec<&Row> = Vec::new();
    // Why the others did not get there, each reason once with the methods it holds for.
    let mut missed: Vec<(String, Vec<&str>)> = Vec::new();
    for integrator in methods(rows) {
        let own: Vec<&Row> = rows.iter().filter(|r| r.integrator == integrator).collect();
        let cheapest = own
            .iter()
            .filter(|r| !r.overflowed && r.energy_error.is_some_and(|e| e <= target))
            .min_by_key(|r| r.force_evaluations);
        if let Some(row) = cheapest {
            reached.push(row);
            continue;
        }
        let finest = units::number(own.iter().map(|r| r.dt).fold(f64::INFINITY, f64::min));
        let most_steps = own.iter().map(|r| r.steps).max().unwrap_or(0);
        // The sweep halves dt on while the next run fits the budget.
        let budget = if !within_budget(most_steps.saturating_mul(2), bodies) {
            format!(" (the budget: {} body-steps)", units::count(VERDICT_BUDGET))
        } else {
            String::new()
        };
        let why = if own.iter().all(|r| r.overflowed) {
            format!("overflowed at every dt down to {finest} s{budget}")
        } else {
            format!("not reached down to dt = {finest} s{budget}")
        };
        match missed.iter_mut().find(|(reason, _)| *reason == why) {
            Some((_, labels)) => labels.push(integrator.label()),
            None => missed.push((why, vec![integrator.label()])),
        }
    }
    reached.sort_by(|a, b| {
        (a.force_evaluations.cmp(&b.force_evaluations)).then(a.seconds.total_cmp(&b.seconds))
    });
    // "RK4: 3,200 (dt = 0.025 s, 52.7 µs)"; the first says what is counted. The colon keeps a
    // label ending in a digit (Yoshida 4) apart from the count.
    let cost = |r: &Row, unit: &str| {
        format!(
            "{}: {}{unit} (dt = {} s, {})",
            r.integrator.label(),
            units::count(r.force_evaluations),
            units::number(r.dt),
            units::duration(r.seconds)
        )
    };
    let mut parts: Vec<String> = Vec::new();
    if let Some((first, rest)) = reached.split_first() {
        parts.push(format!("cheapest {}", cost(first, " force evaluations")));
        parts.extend(rest.iter().map(|r| cost(r, "")));
    }
    parts.extend(
        missed
            .into_iter()
            .map(|(why, labels)| format!("{}: {why}", labels.join(", "))),
    );
    // The rows' own end (14.98 s for a 15 s lesson at dt = 0.02 doubled), not a rounding of it.
    format!(
        "energy error ≤ {target:e} over {} s: {}",
        units::precise(duration),
        parts.join("; ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_verdict_names_the_time_its_rows_end_at() {
        assert_eq!(
            verdict(14.98, 1, &[], 1e-3),
            "energy error ≤ 1e-3 over 14.98 s: "
        );
    }

    /// The reference's tag in JSON is the method's contract name, as every row's method is.
    #[test]
    fn the_reference_is_tagged_by_the_method_name() {
        let json = serde_json::to_value(Reference::RungeKutta4 { dt: 0.5 }).unwrap();
        assert_eq!(json["against"], Integrator::RungeKutta4.name());
    }

    #[test]
    fn a_power_law_has_its_exponent_as_order() {
        let points: Vec<_> = (0..6)
            .map(|k| 0.1 / f64::powi(2.0, k))
            .map(|dt| (dt, 3.0 * dt * dt))
            .collect();
        assert!((observed_order(&points).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(observed_order(&points[..1]), None);
    }

    #[test]
    fn orders_are_fitted_over_the_asymptotic_pairs_only() {
        assert_eq!(asymptotic_pairs(&[0.3, 1.5, 1.95, 2.0, 2.02]), Some(2));
        assert_eq!(asymptotic_pairs(&[0.1, 0.6, 1.2]), None);
        assert_eq!(asymptotic_pairs(&[1.0]), None);
        // Two pairs are no range; pairs that still climb are not settled.
        assert_eq!(asymptotic_pairs(&[0.5, 1.19, 1.13]), None);
        assert_eq!(asymptotic_pairs(&[3.2, 3.86, 3.93, 3.99]), None);
    }

    fn row(
        integrator: Integrator,
        dt: f64,
        seconds: f64,
        energy_error: f64,
        overflowed: bool,
    ) -> Row {
        Row {
            lesson: "l".into(),
            integrator,
            dt,
            steps: 1,
            force_evaluations: (0.1 / dt) as u64 * u64::from(integrator.force_evaluations()),
            assemblies: 0,
            solves: 0,
            sweeps: 0,
            seconds,
            median_seconds: seconds,
            timed_runs: 3,
            ns_per_step: 1.0,
            position_error: Some(dt),
            energy_error: Some(energy_error),
            overflowed,
        }
    }

    #[test]
    fn the_verdict_is_computed_from_the_rows() {
        let rows = [
            row(Integrator::Euler, 0.1, 0.001, 2.0, true),
            row(Integrator::Euler, 0.05, 0.002, 0.5, false),
            row(Integrator::EulerCromer, 0.05, 0.0029, 9e-4, false),
            row(Integrator::VERLET, 0.1, 0.0008, 1e-4, false),
            row(Integrator::VERLET, 0.2, 0.0004, 5e-3, false),
            row(Integrator::RungeKutta4, 0.1, 0.0009, 1e-7, false),
            row(Integrator::Yoshida4, 0.1, 0.0009, 1e-7, true),
        ];
        assert_eq!(
            verdicts(20.0, 2, &rows),
            [
                "energy error ≤ 1e-3 over 20 s: cheapest Verlet: 1 force evaluations (dt = 0.1 s, \
                 800 µs); Euler-Cromer: 2 (dt = 0.05 s, 2.9 ms); RK4: 4 (dt = 0.1 s, 900 µs); \
                 Euler: not reached down to dt = 0.05 s; Yoshida 4: overflowed at every dt down \
                 to 0.1 s",
                "energy error ≤ 1e-6 over 20 s: cheapest RK4: 4 force evaluations (dt = 0.1 s, \
                 900 µs); Euler, Euler-Cromer: not reached down to dt = 0.05 s; Verlet: not \
                 reached down to dt = 0.1 s; Yoshida 4: overflowed at every dt down to 0.1 s",
                "energy error ≤ 1e-9 over 20 s: Euler, Euler-Cromer: not reached down to dt = \
                 0.05 s; Verlet, RK4: not reached down to dt = 0.1 s; Yoshida 4: overflowed at \
                 every dt down to 0.1 s",
            ]
        );
        let orders = orders("l", &rows, |i| (i == Integrator::Euler).then_some(0.0));
        assert_eq!(orders[2].max_stable_dt, None);
        assert_eq!(orders[0].max_stable_dt, Some(0.0));
    }
}

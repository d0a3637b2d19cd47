//! The report as Markdown tables, CSV or JSON. The CSV and JSON rows are a public contract.

use std::io::{self, Write};

use serde::Serialize;

use super::{LessonReport, LongReport, ResonanceReport, Row};
use crate::core::Integrator;
use crate::units::{duration, number};

/// The exact CSV header of the report's rows.
pub const CSV_HEADER: &str = "lesson,integrator,dt,steps,seconds,ns_per_step,position_error,energy_error,overflowed,median_seconds,timed_runs,force_evaluations,assemblies,solves,sweeps";

fn optional(x: Option<f64>) -> String {
    x.map_or_else(|| "—".into(), number)
}

/// A largest stable dt of linear theory in the words of `ruch stability`: "never stable" for 0,
/// "every dt" for ∞, "—" without an equilibrium, else `seconds` of it.
pub fn stable_dt_words(dt: Option<f64>, seconds: impl Fn(f64) -> String) -> String {
    match dt {
        Some(0.0) => "never stable".into(),
        Some(f64::INFINITY) => "every dt".into(),
        dt => dt.map_or_else(|| "—".into(), seconds),
    }
}

pub fn markdown(reports: &[LessonReport], out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "# Speed against error\n")?;
    for report in reports {
        // Validation keeps control characters out of titles; escaped again, as any lesson content.
        let title = crate::lesson::escape_controls(&report.title);
        writeln!(out, "## {} — {title}\n", report.lesson)?;
        writeln!(
            out,
            "{} s simulated; position error at the end against {}; energy error = max |E − E₀|/|E₀| of \
             total + dissipated; time = minimum and median of the timed runs (after one warm-up, at least \
             {} runs and {} s in all, one timing run at a time, each on a core of its own) without energy \
             bookkeeping.\n",
            number(report.duration),
            report.reference,
            crate::report::MIN_TIMED_RUNS,
            number(report.timing.min_seconds),
        )?;
        if let Some(xpbd) = report
            .rows
            .iter()
            .map(|r| r.integrator)
            .find(|m| matches!(m, Integrator::Xpbd { .. }))
        {
            writeln!(out, "{xpbd}: `xpbd` in the tables.\n")?;
        }
        // The stiff methods' other work, in a column of its own where a row has some.
        let solving = report
            .rows
            .iter()
            .any(|r| r.assemblies + r.solves + r.sweeps > 0);
        let (head, rule) = if solving {
            (" assemblies / solves / sweeps |", " ---: |")
        } else {
            ("", "")
        };
        writeln!(
            out,
            "| integrator | dt (s) | steps | force evaluations |{head} time (min) | median | runs | ns/step | position error | energy error | |"
        )?;
        writeln!(
            out,
            "| --- | ---: | ---: | ---: |{rule} ---: | ---: | ---: | ---: | ---: | ---: | --- |"
        )?;
        for row in &report.rows {
            let work = if solving {
                format!(" {} / {} / {} |", row.assemblies, row.solves, row.sweeps)
            } else {
                String::new()
            };
            writeln!(
                out,
                "| {} | {} | {} | {} |{work} {} | {} | {} | {} | {} | {} | {} |",
                row.integrator.name(),
                number(row.dt),
                row.steps,
                row.force_evaluations,
                duration(row.seconds),
                duration(row.median_seconds),
                row.timed_runs,
                number(row.ns_per_step),
                optional(row.position_error),
                optional(row.energy_error),
                if row.overflowed { "overflowed" } else { "" }
            )?;
        }
        writeln!(
            out,
            "\n| integrator | observed order | pairwise orders, coarse to fine | largest stable dt (s), linear theory |"
        )?;
        writeln!(out, "| --- | ---: | --- | ---: |")?;
        for order in &report.orders {
            let fitted = match order.order {
                Some(p) => format!("{p:.2}"),
                None if order.exact_to_roundoff => "exact to roundoff".into(),
                None if order.pairwise.is_empty() => "—".into(),
                None => "not yet asymptotic".into(),
            };
            let pairwise: Vec<String> = order.pairwise.iter().map(|p| format!("{p:.2}")).collect();
            writeln!(
                out,
                "| {} | {fitted} | {} | {} |",
                order.integrator.name(),
                pairwise.join(" "),
                stable_dt_words(order.max_stable_dt, number)
            )?;
        }
        writeln!(
            out,
            "\n**Verdicts** (the cheapest method first, by force evaluations):\n"
        )?;
        for verdict in &report.verdicts {
            writeln!(out, "- {verdict}.")?;
        }
        writeln!(out)?;
        if !report.roundoff.is_empty() {
            writeln!(
                out,
                "Roundoff at tiny dt: Verlet over 1 s against the exact solution, with plain and with \
                 compensated (Kahan) sums of its velocity and position updates.\n"
            )?;
            writeln!(
                out,
                "| dt (s) | steps | plain error | compensated error | plain time | compensated time |"
            )?;
            writeln!(out, "| ---: | ---: | ---: | ---: | ---: | ---: |")?;
            for pair in report.roundoff.chunks(2) {
                if let [plain, compensated] = pair {
                    writeln!(
                        out,
                        "| {} | {} | {} | {} | {} | {} |",
                        number(plain.dt),
                        plain.steps,
                        optional(plain.position_error),
                        optional(compensated.position_error),
                        duration(plain.seconds),
                        duration(compensated.seconds)
                    )?;
                }
            }
            writeln!(out)?;
        }
    }
    Ok(())
}

fn csv_number(x: Option<f64>) -> String {
    x.map_or_else(String::new, |x| x.to_string())
}

pub fn csv(reports: &[LessonReport], out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "{CSV_HEADER}")?;
    for row in reports
        .iter()
        .flat_map(|r| r.rows.iter().chain(&r.roundoff))
    {
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            row.lesson,
            row.integrator.name(),
            row.dt,
            row.steps,
            row.seconds,
            row.ns_per_step,
            csv_number(row.position_error),
            csv_number(row.energy_error),
            row.overflowed,
            row.median_seconds,
            row.timed_runs,
            row.force_evaluations,
            row.assemblies,
            row.solves,
            row.sweeps
        )?;
    }
    Ok(())
}

#[derive(Serialize)]
struct Document<'a> {
    rows: Vec<&'a Row>,
    orders: Vec<&'a super::Order>,
    verdicts: Vec<&'a str>,
    references: Vec<ReferenceOf<'a>>,
}

#[derive(Serialize)]
struct ReferenceOf<'a> {
    lesson: &'a str,
    #[serde(flatten)]
    reference: super::Reference,
}

pub fn json(reports: &[LessonReport], out: &mut impl Write) -> io::Result<()> {
    let document = Document {
        rows: reports
            .iter()
            .flat_map(|r| r.rows.iter().chain(&r.roundoff))
            .collect(),
        orders: reports.iter().flat_map(|r| &r.orders).collect(),
        verdicts: reports
            .iter()
            .flat_map(|r| r.verdicts.iter().map(String::as_str))
            .collect(),
        references: reports
            .iter()
            .map(|r| ReferenceOf {
                lesson: &r.lesson,
                reference: r.reference,
            })
            .collect(),
    };
    serde_json::to_writer_pretty(&mut *out, &document)?;
    writeln!(out)
}

/// The exact CSV header of the long runs' samples.
pub const LONG_CSV_HEADER: &str =
    "lesson,integrator,dt,periods,t,energy_error,phase_error,overflowed";

/// The long runs as tables: energy error and phase error against periods, one column per
/// method, then the numerical frequencies.
pub fn long_markdown(reports: &[LongReport], out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "# Long-time behaviour\n")?;
    for report in reports {
        let methods: Vec<Integrator> = report.frequencies.iter().map(|f| f.integrator).collect();
        writeln!(
            out,
            "## {} — dt = {} s, ω_max·dt = {}\n",
            report.lesson,
            number(report.dt),
            number(report.omega * report.dt)
        )?;
        let names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
        let columns = format!("| periods | t (s) | {} |", names.join(" | "));
        let rule = format!("| ---: | ---: |{}", " ---: |".repeat(methods.len()));
        for (what, value) in [
            (
                "Energy error, max |E − E₀|/|E₀| so far:",
                (|s: &super::long::LongSample| s.energy_error) as fn(&_) -> Option<f64>,
            ),
            (
                "Phase error θ − θ_exact (rad; positive: ahead of the exact motion):",
                |s: &super::long::LongSample| s.phase_error,
            ),
        ] {
            if report.samples.iter().all(|s| value(s).is_none()) {
                continue;
            }
            writeln!(out, "{what}\n\n{columns}\n{rule}")?;
            let first = methods.first().copied();
            for sample in report
                .samples
                .iter()
                .filter(|s| Some(s.integrator) == first)
            {
                let cells: Vec<String> = methods
                    .iter()
                    .map(|&m| {
                        report
                            .samples
                            .iter()
                            .find(|s| s.integrator == m && s.periods == sample.periods)
                            .map_or_else(String::new, |s| {
                                if s.overflowed {
                                    "overflowed".into()
                                } else {
                                    optional(value(s))
                                }
                            })
                    })
                    .collect();
                writeln!(
                    out,
                    "| {} | {} | {} |",
                    number(sample.periods),
                    number(sample.t),
                    cells.join(" | ")
                )?;
            }
            writeln!(out)?;
        }
        writeln!(
            out,
            "Numerical frequency ω̃ (rad/s) against ω = {}: measured from the run's turns, and \
             arg λ/dt of the step's linearised map.\n",
            number(report.omega)
        )?;
        writeln!(
            out,
            "| integrator | measured ω̃ | theory ω̃ | ω̃/ω − 1 (theory) |"
        )?;
        writeln!(out, "| --- | ---: | ---: | ---: |")?;
        for f in &report.frequencies {
            let precise = |x: Option<f64>| x.map_or_else(|| "—".into(), crate::units::precise);
            writeln!(
                out,
                "| {} | {} | {} | {} |",
                f.integrator.name(),
                precise(f.measured),
                precise(f.theory),
                optional(f.theory.map(|w| w / report.omega - 1.0))
            )?;
        }
        writeln!(out)?;
    }
    Ok(())
}

pub fn long_csv(reports: &[LongReport], out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "{LONG_CSV_HEADER}")?;
    for s in reports.iter().flat_map(|r| &r.samples) {
        writeln!(
            out,
            "{},{},{},{},{},{},{},{}",
            s.lesson,
            s.integrator.name(),
            s.dt,
            s.periods,
            s.t,
            csv_number(s.energy_error),
            csv_number(s.phase_error),
            s.overflowed
        )?;
    }
    Ok(())
}

pub fn long_json(reports: &[LongReport], out: &mut impl Write) -> io::Result<()> {
    #[derive(Serialize)]
    struct Long<'a> {
        samples: Vec<&'a super::long::LongSample>,
        frequencies: Vec<&'a super::long::Frequency>,
    }
    let document = Long {
        samples: reports.iter().flat_map(|r| &r.samples).collect(),
        frequencies: reports.iter().flat_map(|r| &r.frequencies).collect(),
    };
    serde_json::to_writer_pretty(&mut *out, &document)?;
    writeln!(out)
}

/// The exact CSV header of the resonance sweep's points.
pub const RESONANCE_CSV_HEADER: &str =
    "lesson,integrator,drive_frequency,amplitude,exact_amplitude,overflowed";

/// Frequencies to 6 significant digits: a peak moves by less than 3 digits show.
fn frequency(x: Option<f64>) -> String {
    x.map_or_else(|| "—".into(), |x| crate::units::significant(x, 6))
}

/// The resonance sweeps as tables: the amplitude against Ω, one column per method beside the
/// exact one, then each method's peak against its prediction.
pub fn resonance_markdown(reports: &[ResonanceReport], out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "# Resonance\n")?;
    for report in reports {
        let methods: Vec<Integrator> = report.peaks.iter().map(|p| p.integrator).collect();
        writeln!(
            out,
            "## {} — dt = {} s, ω = {} rad/s, γ = {} 1/s, F₀/m = {} m/s²\n",
            report.lesson,
            number(report.dt),
            number(report.natural_frequency),
            number(report.damping_rate),
            number(report.force_per_mass),
        )?;
        writeln!(
            out,
            "Steady amplitude (m) against the drive's angular frequency Ω: half of max − min of the \
             driven body's position along its drive over the second half of a run of {} steps \
             ({} s); exact: |H(Ω)|·F₀/m. {} runs.\n",
            crate::units::count(report.steps),
            number(report.steps as f64 * report.dt),
            crate::units::count(report.runs),
        )?;
        let names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
        writeln!(out, "| Ω (rad/s) | exact | {} |", names.join(" | "))?;
        writeln!(out, "| ---: | ---: |{}", " ---: |".repeat(methods.len()))?;
        let first = methods.first().copied();
        for point in report.points.iter().filter(|p| Some(p.integrator) == first) {
            let cells: Vec<String> = methods
                .iter()
                .map(|&m| {
                    report
                        .points
                        .iter()
                        .find(|p| p.integrator == m && p.drive_frequency == point.drive_frequency)
                        .map_or_else(String::new, |p| {
                            p.amplitude.map_or_else(|| "overflowed".into(), number)
                        })
                })
                .collect();
            writeln!(
                out,
                "| {} | {} | {} |",
                frequency(Some(point.drive_frequency)),
                number(point.exact_amplitude),
                cells.join(" | ")
            )?;
        }
        writeln!(
            out,
            "\nPeaks: Ω of the largest steady amplitude, by a golden-section search between the \
             grid's best point's neighbours; predicted: √(ω̃² − γ̃²/4) of the step's eigenvalue of \
             the motion λ = e^((−γ̃/2 ± iω̃)·dt). The exact peak √(ω² − γ²/2) is at {} rad/s.\n",
            frequency(report.exact_peak)
        )?;
        writeln!(
            out,
            "| integrator | peak Ω (rad/s) | peak amplitude (m) | ω̃ (rad/s) | γ̃ (1/s) | predicted Ω | measured − predicted |"
        )?;
        writeln!(out, "| --- | ---: | ---: | ---: | ---: | ---: | ---: |")?;
        for p in &report.peaks {
            let difference = p
                .peak_frequency
                .zip(p.predicted_frequency)
                .map(|(m, t)| m - t);
            let peak = match &p.why {
                Some(why) => crate::lesson::escape_controls(why),
                None => frequency(p.peak_frequency),
            };
            writeln!(
                out,
                "| {} | {peak} | {} | {} | {} | {} | {} |",
                p.integrator.name(),
                optional(p.peak_amplitude),
                frequency(p.numerical_frequency),
                optional(p.numerical_damping_rate),
                frequency(p.predicted_frequency),
                optional(difference),
            )?;
        }
        writeln!(out)?;
    }
    Ok(())
}

pub fn resonance_csv(reports: &[ResonanceReport], out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "{RESONANCE_CSV_HEADER}")?;
    for p in reports.iter().flat_map(|r| &r.points) {
        writeln!(
            out,
            "{},{},{},{},{},{}",
            p.lesson,
            p.integrator.name(),
            p.drive_frequency,
            csv_number(p.amplitude),
            p.exact_amplitude,
            p.overflowed
        )?;
    }
    Ok(())
}

pub fn resonance_json(reports: &[ResonanceReport], out: &mut impl Write) -> io::Result<()> {
    #[derive(Serialize)]
    struct Resonance<'a> {
        sweeps: &'a [ResonanceReport],
    }
    serde_json::to_writer_pretty(&mut *out, &Resonance { sweeps: reports })?;
    writeln!(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_zero_stable_dt_is_never_stable() {
        let seconds = |dt: f64| format!("{} s", number(dt));
        assert_eq!(stable_dt_words(Some(0.0), seconds), "never stable");
        assert_eq!(stable_dt_words(None, seconds), "—");
        assert_eq!(stable_dt_words(Some(f64::INFINITY), seconds), "every dt");
        assert_eq!(stable_dt_words(Some(0.02), seconds), "0.02 s");
    }
}

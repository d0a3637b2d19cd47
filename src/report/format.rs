//! The report as Markdown tables, CSV or JSON. The CSV and JSON rows are a public contract.

use std::io::{self, Write};

use serde::Serialize;

use super::{LessonReport, Row};
use crate::units::{duration, number};

/// The exact CSV header of the report's rows.
pub const CSV_HEADER: &str = "lesson,integrator,dt,steps,seconds,ns_per_step,position_error,energy_error,overflowed,median_seconds,timed_runs";

fn optional(x: Option<f64>) -> String {
    x.map_or_else(|| "—".into(), number)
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
             three, at least 0.02 s in all, one run at a time) without energy bookkeeping.\n",
            number(report.duration),
            report.reference
        )?;
        writeln!(
            out,
            "| integrator | dt (s) | steps | time (min) | median | runs | ns/step | position error | energy error | |"
        )?;
        writeln!(
            out,
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |"
        )?;
        for row in &report.rows {
            writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                row.integrator.name(),
                number(row.dt),
                row.steps,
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
                match order.max_stable_dt {
                    Some(0.0) => "never stable".into(),
                    dt => optional(dt),
                }
            )?;
        }
        writeln!(out, "\n**Verdict:** {}.\n", report.verdict)?;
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
            "{},{},{},{},{},{},{},{},{},{},{}",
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
            row.timed_runs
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
        verdicts: reports.iter().map(|r| r.verdict.as_str()).collect(),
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

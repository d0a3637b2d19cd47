//! Writers for headless runs: one row per body per sampled step, as CSV or as JSON.

use std::io::{self, Write};

use serde::Serialize;

use crate::core::Integrator;
use crate::run::Run;
use crate::units::round_trip;

/// The exact CSV header; the column order is a public contract.
pub const CSV_HEADER: &str = "integrator,step,t,body,x,y,z,vx,vy,vz,kinetic,potential,total";

/// The column a lesson with collisions adds after [`CSV_HEADER`]'s: the kinetic energy its
/// impacts took out so far (a lesson without collisions has none, and no such column).
pub const CSV_IMPACTS: &str = "impacts";

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Csv,
    Json,
}

/// One body of one integrator's state at one step; the energies are the whole system's.
#[derive(Debug, Serialize)]
struct Row<'a> {
    integrator: Integrator,
    step: u64,
    t: f64,
    body: &'a str,
    x: f64,
    y: f64,
    z: f64,
    vx: f64,
    vy: f64,
    vz: f64,
    kinetic: f64,
    potential: f64,
    total: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    impacts: Option<f64>,
}

/// What a JSON document says about the run before its rows.
#[derive(Debug, Serialize)]
pub struct Header<'a> {
    pub lesson: &'a str,
    pub dimensions: usize,
    pub dt: f64,
    pub steps: u64,
    pub every: u64,
    pub verlet_start: &'a str,
    pub integrators: Vec<Integrator>,
    /// The contact model of a lesson with collisions (none without: no key then).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact: Option<&'a str>,
}

#[derive(Debug, Serialize)]
struct Divergence {
    integrator: Integrator,
    step: u64,
    t: f64,
}

/// Streams the rows of a run as they are produced, so memory stays flat however long it is.
pub struct Exporter<W: Write> {
    out: W,
    format: Format,
    rows_written: u64,
}

impl<W: Write> Exporter<W> {
    /// Writes the CSV header, or the opening of the JSON document.
    pub fn begin(mut out: W, format: Format, header: &Header) -> io::Result<Self> {
        match format {
            Format::Csv if header.contact.is_some() => writeln!(out, "{CSV_HEADER},{CSV_IMPACTS}")?,
            Format::Csv => writeln!(out, "{CSV_HEADER}")?,
            Format::Json => {
                let head = serde_json::to_string(header)?;
                write!(out, "{},\"rows\":[", head.trim_end_matches('}'))?;
            }
        }
        Ok(Self {
            out,
            format,
            rows_written: 0,
        })
    }

    /// Writes every body of every running lane at its current step.
    pub fn write_step<const D: usize>(&mut self, run: &Run<D>) -> io::Result<()> {
        // −0 + 0 = +0: a row never says "-0.0", which reads as a sign where there is none.
        let component = |v: &crate::core::Vector<D>, i: usize| if i < D { v[i] + 0.0 } else { 0.0 };
        for lane in run.lanes.iter().filter(|lane| lane.is_running()) {
            let energy = run.energy(lane);
            let state = &lane.state;
            for (i, body) in run.scene.names.iter().enumerate() {
                let (r, v) = (&state.position()[i], &state.velocity()[i]);
                self.row(&Row {
                    integrator: lane.integrator,
                    step: state.step(),
                    t: energy.t,
                    body,
                    x: component(r, 0),
                    y: component(r, 1),
                    z: component(r, 2),
                    vx: component(v, 0),
                    vy: component(v, 1),
                    vz: component(v, 2),
                    kinetic: energy.kinetic + 0.0,
                    potential: energy.potential + 0.0,
                    total: energy.total() + 0.0,
                    impacts: run.scene.contacts.as_ref().map(|_| energy.impacts + 0.0),
                })?;
            }
        }
        Ok(())
    }

    fn row(&mut self, row: &Row) -> io::Result<()> {
        match self.format {
            Format::Csv => write!(
                self.out,
                "{},{},{},{},{},{},{},{},{},{},{},{},{}",
                row.integrator.name(),
                row.step,
                round_trip(row.t),
                csv_field(row.body),
                round_trip(row.x),
                round_trip(row.y),
                round_trip(row.z),
                round_trip(row.vx),
                round_trip(row.vy),
                round_trip(row.vz),
                round_trip(row.kinetic),
                round_trip(row.potential),
                round_trip(row.total)
            )
            .and_then(|()| match row.impacts {
                Some(impacts) => writeln!(self.out, ",{}", round_trip(impacts)),
                None => writeln!(self.out),
            })?,
            Format::Json => {
                if self.rows_written > 0 {
                    self.out.write_all(b",")?;
                }
                serde_json::to_writer(&mut self.out, row)?;
            }
        }
        self.rows_written += 1;
        Ok(())
    }

    /// Hands what is written so far to the output, so that a reader sees sparse samples as they
    /// come, not when a buffer fills.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    /// Closes the document; JSON lists the lanes that diverged.
    pub fn finish<const D: usize>(mut self, run: &Run<D>) -> io::Result<()> {
        if self.format == Format::Json {
            let diverged: Vec<_> = run
                .lanes
                .iter()
                .filter_map(|lane| {
                    lane.diverged_at.map(|step| Divergence {
                        integrator: lane.integrator,
                        step,
                        t: run.time(step),
                    })
                })
                .collect();
            writeln!(
                self.out,
                "],\"diverged\":{}}}",
                serde_json::to_string(&diverged)?
            )?;
        }
        self.out.flush()
    }
}

/// Quotes a CSV field when it holds a comma or a quote.
fn csv_field(text: &str) -> std::borrow::Cow<'_, str> {
    if text.contains([',', '"']) {
        format!("\"{}\"", text.replace('"', "\"\"")).into()
    } else {
        text.into()
    }
}

//! Result files: `DIR/NAME.csv` (header `t [s],<column> [<unit>],…`, full precision),
//! `DIR/NAME.json` (status, counters, settings) and, for a run with events,
//! `DIR/NAME_events.csv` (one line per firing). Each file is written to a temporary name and
//! renamed, so a reader never sees half a file.

pub mod campbell;
pub mod files;
pub mod floquet;
pub mod linear;
pub mod mode_plot;
pub mod modes;
pub mod number;
pub mod performance;
pub mod plot;
pub mod report;
pub mod spectra;

use crate::solve::{Status, Trajectory};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The run summary written as JSON.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Summary {
    pub analysis: String,
    pub model: String,
    pub file: String,
    pub status: Status,
    /// The run stopped before its end time: the samples cover `0 … t_end` only.
    pub partial: bool,
    /// Why the run stopped early, and where.
    pub message: Option<String>,
    /// Time reached \[s\] and the requested end time \[s\].
    pub t_end: f64,
    pub duration: f64,
    pub steps: u64,
    pub rejected_steps: u64,
    pub function_evaluations: u64,
    pub wall_time_s: f64,
    pub backend: &'static str,
    pub solver: SolverSummary,
    pub samples: usize,
    pub columns: Vec<crate::formulate::Column>,
    /// The model's parameters as run: value \[SI\] and its unit (of the declared dimension).
    pub params: Vec<Quantity>,
    pub energy: Option<EnergySummary>,
    /// Loop-closure and drive constraints, when the model has any.
    pub constraints: Option<ConstraintSummary>,
    /// Impacts at rigid stops and touch-downs (time, element, impulse, approach and rebound
    /// rates, the held constraints' impulses), in time order.
    pub impacts: Vec<crate::solve::rk::Impact>,
    /// Every firing of the events (`when … { … }`), in time order: the event's name, time,
    /// how many times it had fired, and with `record` the recorded columns' values (in the
    /// order of `columns`, display units).
    pub events: Vec<crate::solve::events::Firing>,
    /// How many times each event fired, in the analysis' order.
    pub event_counts: Vec<EventCount>,
    /// The firing whose `stop` ended the run at `t_end` (a success: `status` is `ok`).
    pub stopped_by: Option<crate::solve::events::Firing>,
    pub csv: String,
    /// The events file (`NAME_events.csv`), for a run with events (`when … { … }`).
    pub events_csv: Option<String>,
    /// Seconds by stage: parsing, checking and building the file, compiling its equations,
    /// and this run's solve (the writing of this file is not in it).
    pub timings: crate::timings::Timings,
}

/// How many times an event fired.
#[derive(Clone, Debug, serde::Serialize)]
pub struct EventCount {
    pub event: String,
    pub count: u64,
}

/// How the constraints were held.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ConstraintSummary {
    /// Constraint rows, and the rows dropped as redundant (named `joint (row)`).
    pub rows: usize,
    pub redundant: Vec<String>,
    /// Newton iterations of the initial assembly.
    pub assembly_iterations: usize,
    /// Largest |Φ| \[m or 1\] and |Φ̇| \[m/s or 1/s\] found after a step, before projection.
    pub max_position_drift: f64,
    pub max_velocity_drift: f64,
    /// Tolerances above which a step is projected.
    pub position_tolerance: f64,
    pub velocity_tolerance: f64,
    /// Steps projected back onto the constraints.
    pub projections: u64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct SolverSummary {
    pub method: crate::kinds::Method,
    pub rtol: f64,
    pub atol: f64,
}

/// Total mechanical energy E = T + V (kinetic, and potential of gravity and springs) \[J\].
#[derive(Clone, Debug, serde::Serialize)]
pub struct EnergySummary {
    pub initial: f64,
    pub r#final: f64,
    /// Largest |E(t) − E(0)|: the change of T + V, which includes the work of dampers,
    /// applied loads and drives.
    pub max_drift: f64,
    /// W_nc, the work of the non-conservative loads (dampers, applied loads, drives) up to
    /// the end (∫ dE/dt dt, trapezoidal rule on the samples).
    pub nonconservative_work: Option<f64>,
    /// Largest |E(t) − E(0) − W_nc(t)|: the energy balance's error (integration error plus
    /// the quadrature of W_nc on the samples).
    pub balance_error: Option<f64>,
}

/// The energy line of a run's summary: E = T + V at the start, the work of the
/// non-conservative loads and the error of the balance E(t) − E(0) = W_nc(t).
pub fn energy_line(e: &EnergySummary) -> String {
    match (e.nonconservative_work, e.balance_error) {
        (Some(w), Some(b)) => format!(
            "T + V = {:.9e} J at start; work of dampers, loads and drives {:.3e} J; balance T + V − W = const within {:.3e} J",
            e.initial, w, b
        ),
        _ => format!("T + V = {:.9e} J at start, largest change {:.3e} J", e.initial, e.max_drift),
    }
}

/// A number in the shortest form that reads back to the same bits.
/// `0` for ±0, the positional form for 1e-4 ≤ |v| < 1e15, otherwise the exponent form
/// (`1.5e-7`), written by [`number::push_f64`].
pub fn fmt_f64(v: f64) -> String {
    let mut s = String::with_capacity(24);
    number::push_f64(&mut s, v);
    s
}

/// Writes the CSV form of a trajectory.
pub fn write_csv(w: &mut impl Write, tr: &Trajectory) -> std::io::Result<()> {
    w.write_all(b"t [s]")?;
    for c in &tr.columns {
        write!(w, ",{} [{}]", c.name, c.unit)?;
    }
    w.write_all(b"\n")?;
    let n = tr.columns.len();
    for (i, t) in tr.times.iter().enumerate() {
        w.write_all(fmt_f64(*t).as_bytes())?;
        for v in &tr.values[i * n..(i + 1) * n] {
            w.write_all(b",")?;
            w.write_all(fmt_f64(*v).as_bytes())?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// The CSV text of a trajectory.
pub fn csv_text(tr: &Trajectory) -> String {
    let mut out = Vec::new();
    write_csv(&mut out, tr).expect("writing to memory");
    String::from_utf8(out).expect("CSV text is UTF-8")
}

/// Writes the events file of a run: one line per firing, in time order, with the event's
/// time, name and count and, for a firing with `record`, the recorded columns' values (the
/// columns of `NAME.csv`, display units; empty fields for a firing without `record`).
pub fn write_events_csv(w: &mut impl Write, tr: &Trajectory) -> std::io::Result<()> {
    w.write_all(b"t [s],event,count")?;
    for c in &tr.columns {
        write!(w, ",{} [{}]", c.name, c.unit)?;
    }
    w.write_all(b"\n")?;
    for f in &tr.events {
        write!(w, "{},{},{}", fmt_f64(f.time), f.event, f.count)?;
        match &f.values {
            Some(vs) => vs.iter().try_for_each(|v| write!(w, ",{}", fmt_f64(*v)))?,
            None => tr.columns.iter().try_for_each(|_| w.write_all(b","))?,
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// The name of a run's events file.
pub fn events_csv_name(name: &str) -> String {
    format!("{name}_events.csv")
}

/// The files of a run: `DIR/NAME.csv` (streamed), `DIR/NAME.json` and, when the run watched
/// events (`summary.events_csv`), `DIR/NAME_events.csv`, added to `batch`.
pub struct ResultFiles {
    pub csv: PathBuf,
    pub json: PathBuf,
    pub events: Option<PathBuf>,
}

/// Adds a run's result files to `batch` (see [`ResultFiles`]); returns their paths.
pub fn write_results(batch: &mut files::Batch, name: &str, tr: &Trajectory, summary: &Summary) -> std::io::Result<ResultFiles> {
    let csv = batch.stream(&batch.dir().join(format!("{name}.csv")), |w| write_csv(w, tr))?;
    let events = match &summary.events_csv {
        Some(file) => Some(batch.stream(&batch.dir().join(file), |w| write_events_csv(w, tr))?),
        None => None,
    };
    let text = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    let json = batch.write(&batch.dir().join(format!("{name}.json")), (text + "\n").as_bytes())?;
    Ok(ResultFiles { csv, json, events })
}

/// The file names of a simulation's results (`with_events`: the run watches events), for
/// the check before the run.
pub fn result_names(name: &str, with_events: bool) -> Vec<String> {
    let mut names = vec![format!("{name}.csv"), format!("{name}.json")];
    if with_events {
        names.push(events_csv_name(name));
    }
    names
}

/// A named value with its unit, for result files.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Quantity {
    pub name: String,
    pub value: f64,
    pub unit: String,
}

/// The parameters of a model with their values `p` \[SI\], each with the SI unit of its
/// declared dimension (`N/m`, `rad/s`, `1` for a number).
pub fn param_quantities(params: &[crate::sema::hir::Param], p: &[f64]) -> Vec<Quantity> {
    params.iter().zip(p).map(|(d, v)| Quantity { name: d.name.clone(), value: *v, unit: d.dim.si_unit() }).collect()
}

/// The result of an equilibrium analysis (`DIR/NAME.json`; `DIR/NAME.csv` lists the same
/// quantities as `group,name,value,unit`).
#[derive(Clone, Debug, serde::Serialize)]
pub struct EquilibriumReport {
    pub analysis: String,
    pub model: String,
    pub file: String,
    pub status: Status,
    pub iterations: usize,
    /// Largest unbalanced generalized force \[N or N·m\] and constraint residual at the solution.
    pub residual: f64,
    pub constraint_residual: f64,
    /// Positive definite stiffness on the motions the constraints allow.
    pub stable: bool,
    /// Time at which loads and drives were evaluated \[s\].
    pub time: f64,
    /// The model's parameters as solved: value \[SI\] and its unit (of the declared dimension).
    pub params: Vec<Quantity>,
    pub coordinates: Vec<Quantity>,
    /// Multipliers of the constraint rows, as forces (m rows) or moments (rotation rows).
    pub constraint_forces: Vec<Quantity>,
    /// Spring-damper forces (tension positive) and lengths.
    pub spring_forces: Vec<Quantity>,
    pub outputs: Vec<Quantity>,
    pub wall_time_s: f64,
}

/// Writes an equilibrium report whole (JSON and CSV).
pub fn write_equilibrium(dir: &Path, name: &str, r: &EquilibriumReport) -> std::io::Result<(PathBuf, PathBuf)> {
    let mut batch = files::Batch::new(dir)?;
    let csv = dir.join(format!("{name}.csv"));
    let json = dir.join(format!("{name}.json"));
    let mut text = String::from("group,name,value,unit\n");
    for (group, list) in
        [("coordinate", &r.coordinates), ("constraint_force", &r.constraint_forces), ("spring", &r.spring_forces), ("output", &r.outputs)]
    {
        for q in list {
            text.push_str(&format!("{group},{},{},{}\n", q.name, fmt_f64(q.value), q.unit));
        }
    }
    batch.write(&csv, text.as_bytes())?;
    let j = serde_json::to_string_pretty(r).map_err(std::io::Error::other)?;
    batch.write(&json, (j + "\n").as_bytes())?;
    batch.commit()?;
    Ok((csv, json))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip() {
        for v in [0.1, 1e-20, -3.25, 1e300, 12345.678, 0.0] {
            assert_eq!(fmt_f64(v).parse::<f64>().unwrap(), v);
        }
    }
}

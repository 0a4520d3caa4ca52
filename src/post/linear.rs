//! The linearization report: named, unit-tagged states, M, C, K and A, the eigenvalue table;
//! written as `DIR/NAME.json`, `DIR/NAME_A.csv` and a MATLAB/Octave script `DIR/NAME.m`
//! that rebuilds the model (full precision: every number round-trips).

use super::{fmt_f64, write_atomic};
use crate::solve::linear::{EigenMode, Linear};
use std::path::{Path, PathBuf};

/// A state of the linear model.
#[derive(Clone, Debug, serde::Serialize)]
pub struct State {
    pub name: String,
    pub unit: String,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct LinearReport {
    pub analysis: String,
    pub model: String,
    /// Time of the operating point \[s\] and its coordinates and speeds (all of them).
    pub time: f64,
    pub operating_point: Vec<(String, f64)>,
    /// Largest unbalanced generalized force at the operating point \[N or N·m\].
    pub residual: f64,
    /// Independent coordinates (second-order form: δx), then the states [δx; δu].
    pub coordinates: Vec<State>,
    pub dependent: Vec<String>,
    pub states: Vec<State>,
    /// Row-major n × n and 2n × 2n.
    pub mass: Vec<Vec<f64>>,
    pub damping: Vec<Vec<f64>>,
    pub stiffness: Vec<Vec<f64>>,
    pub a: Vec<Vec<f64>>,
    /// The model's outputs (display units) and y = C x (outputs × states; no inputs yet, so
    /// no B and D).
    pub outputs: Vec<State>,
    pub c: Vec<Vec<f64>>,
    pub modes: Vec<EigenMode>,
}

fn rows(v: &[f64], n: usize) -> Vec<Vec<f64>> {
    if n == 0 {
        return Vec::new();
    }
    v.chunks(n).map(|r| r.to_vec()).collect()
}

/// The position state's name and unit for a speed: `pivot.rate` → `pivot`, `ball.wx` →
/// `ball.rx` (rotation increment), `beam.eta1.rate` → `beam.eta1`.
fn position_state(speed: &str, unit: &str) -> (String, String) {
    let name = if let Some(s) = speed.strip_suffix(".rate") {
        s.to_string()
    } else {
        match speed.rsplit_once('.') {
            Some((head, last)) if last.starts_with('w') => format!("{head}.r{}", &last[1..]),
            Some((head, last)) if last.starts_with('v') => format!("{head}.{}", &last[1..]),
            _ => format!("{speed}.position"),
        }
    };
    let unit =
        unit.strip_suffix("/s").map(|u| if u.is_empty() { "1".to_string() } else { u.to_string() }).unwrap_or_else(|| format!("{unit}*s"));
    (name, unit)
}

pub fn report(
    analysis: &str,
    model: &crate::model::Model,
    sys: &crate::formulate::System,
    time: f64,
    y: &[f64],
    lin: &Linear,
) -> LinearReport {
    let n = lin.independent.len();
    let coordinates: Vec<State> = lin
        .independent
        .iter()
        .map(|&i| {
            let s = &model.speeds[i];
            let (name, unit) = position_state(&s.name, &s.unit);
            State { name, unit }
        })
        .collect();
    let mut states = coordinates.clone();
    states.extend(lin.independent.iter().map(|&i| State { name: model.speeds[i].name.clone(), unit: model.speeds[i].unit.clone() }));
    let mut op: Vec<(String, f64)> = model.coordinates.iter().map(|c| c.name.clone()).zip(y.iter().copied()).collect();
    op.extend(model.speeds.iter().map(|s| s.name.clone()).zip(y[model.nq()..].iter().copied()));
    LinearReport {
        analysis: analysis.into(),
        model: model.name.clone(),
        time,
        operating_point: op,
        residual: lin.residual,
        coordinates,
        dependent: lin.dependent.iter().map(|&i| model.speeds[i].name.clone()).collect(),
        states,
        mass: rows(&lin.m, n),
        damping: rows(&lin.c, n),
        stiffness: rows(&lin.k, n),
        a: rows(&lin.a, 2 * n),
        outputs: sys.columns.iter().map(|c| State { name: c.name.clone(), unit: c.unit.clone() }).collect(),
        c: rows(&lin.c_out, 2 * n),
        modes: lin.eigen.clone(),
    }
}

/// The table printed on stdout: one line per mode.
pub fn table(r: &LinearReport) -> String {
    let mut s = format!("{}: linear model of `{}` with {} states ({})\n", r.analysis, r.model, r.states.len(), {
        let names: Vec<&str> = r.coordinates.iter().map(|c| c.name.as_str()).collect();
        names.join(", ")
    });
    s.push_str(&format!("{:>5} {:>14} {:>14} {:>10}  {}\n", "mode", "f_n [Hz]", "f_d [Hz]", "ζ", "dominant coordinates"));
    for (k, m) in r.modes.iter().enumerate() {
        let dom: Vec<String> = m
            .shape
            .iter()
            .zip(&r.coordinates)
            .filter(|((a, b), _)| (a * a + b * b).sqrt() > 0.3)
            .map(|((a, b), c)| format!("{} {:.2}", c.name, (a * a + b * b).sqrt()))
            .collect();
        s.push_str(&format!(
            "{:>5} {:>14.6} {:>14.6} {:>10.5}  {}\n",
            k + 1,
            m.natural_frequency_hz,
            m.damped_frequency_hz,
            m.damping_ratio,
            dom.join(", ")
        ));
    }
    s
}

/// Writes `NAME.json`, `NAME_A.csv` and `NAME.m`.
pub fn write(dir: &Path, r: &LinearReport) -> std::io::Result<(PathBuf, PathBuf, PathBuf)> {
    std::fs::create_dir_all(dir)?;
    let json = dir.join(format!("{}.json", r.analysis));
    let csv = dir.join(format!("{}_A.csv", r.analysis));
    let m = dir.join(format!("{}.m", r.analysis));
    let j = serde_json::to_string_pretty(r).map_err(std::io::Error::other)?;
    write_atomic(&json, &(j + "\n"))?;
    let mut text = String::from("state");
    for s in &r.states {
        text.push_str(&format!(",{} [{}]", s.name, s.unit));
    }
    text.push('\n');
    for (s, row) in r.states.iter().zip(&r.a) {
        text.push_str(&s.name);
        for v in row {
            text.push(',');
            text.push_str(&fmt_f64(*v));
        }
        text.push('\n');
    }
    write_atomic(&csv, &text)?;
    let mat = |name: &str, rows: &[Vec<f64>]| {
        let body: Vec<String> = rows.iter().map(|r| r.iter().map(|v| fmt_f64(*v)).collect::<Vec<_>>().join(" ")).collect();
        format!("{name} = [{}];\n", body.join("; "))
    };
    let names = |v: &[State]| v.iter().map(|s| format!("'{}'", s.name)).collect::<Vec<_>>().join(", ");
    let mut script = format!("% Linear model `{}` of `{}` written by mbdc (full precision).\n", r.analysis, r.model);
    script.push_str("% Second-order form M x'' + C x' + K x = 0 in the coordinates `coordinates`;\n");
    script.push_str("% first-order form x' = A x with the states `states` = [coordinates; their rates].\n");
    script.push_str(&mat("M", &r.mass));
    script.push_str(&mat("C", &r.damping));
    script.push_str(&mat("K", &r.stiffness));
    script.push_str(&mat("A", &r.a));
    script.push_str(&mat("Cy", &r.c));
    script.push_str(&format!("coordinates = {{{}}};\n", names(&r.coordinates)));
    script.push_str(&format!("states = {{{}}};\n", names(&r.states)));
    script.push_str(&format!("outputs = {{{}}};\n", names(&r.outputs)));
    script.push_str("% With the Control System Toolbox / control package:\n");
    script.push_str("% sys = ss(A, zeros(size(A, 1), 0), Cy, zeros(size(Cy, 1), 0), 'StateName', states, 'OutputName', outputs);\n");
    write_atomic(&m, &script)?;
    Ok((json, csv, m))
}

//! The linearization report: named, unit-tagged states, M, C, K and A, the eigenvalue table;
//! written as `DIR/NAME.json`, `DIR/NAME_A.csv` and a MATLAB/Octave script `DIR/NAME.m`
//! that rebuilds the model (full precision: every number round-trips).

use super::{files::Batch, fmt_f64};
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
    /// The model's inputs (`input` declarations: increments of their loads, N or N·m), the
    /// generalized input matrix F of M δẍ + C δẋ + K δx = F w (coordinates × inputs) and
    /// B of ẋ = A x + B w (states × inputs).
    pub inputs: Vec<State>,
    pub input_forces: Vec<Vec<f64>>,
    pub b: Vec<Vec<f64>>,
    /// The model's outputs (display units) and y = C x + D w (outputs × states, outputs ×
    /// inputs).
    pub outputs: Vec<State>,
    pub c: Vec<Vec<f64>>,
    pub d: Vec<Vec<f64>>,
    pub modes: Vec<EigenMode>,
    /// Per mode, the share of its kinetic energy φᴴ M φ carried by each body's own
    /// coordinates (the coordinates of the joint that carries it and its modal coordinates;
    /// the rows and columns of M of those coordinates, cross terms split evenly), largest
    /// first, shares above 5 %. A joint's coordinate moves the whole subtree, so this is the
    /// energy by coordinate group named after the body, not the body's own kinetic energy.
    pub mode_bodies: Vec<Vec<(String, f64)>>,
}

/// Kinetic-energy shares by body of each mode's shape (positions part, n per mode) with the
/// reduced mass matrix `m` (n × n row-major) and the body of each coordinate.
fn energy_by_body(modes: &[EigenMode], m: &[f64], body_of: &[String]) -> Vec<Vec<(String, f64)>> {
    let n = body_of.len();
    modes
        .iter()
        .map(|md| {
            let phi = &md.shape;
            // (M φ)_i for the complex φ, then Re(φ_i* (M φ)_i) summed per body.
            let mut per: Vec<(String, f64)> = Vec::new();
            let mut total = 0.0;
            for i in 0..n {
                let (mut ar, mut ai) = (0.0, 0.0);
                for j in 0..n {
                    ar += m[i * n + j] * phi[j].0;
                    ai += m[i * n + j] * phi[j].1;
                }
                let e = phi[i].0 * ar + phi[i].1 * ai;
                total += e;
                match per.iter_mut().find(|(b, _)| *b == body_of[i]) {
                    Some(x) => x.1 += e,
                    None => per.push((body_of[i].clone(), e)),
                }
            }
            if total <= 0.0 {
                return Vec::new();
            }
            let mut per: Vec<(String, f64)> = per.into_iter().map(|(b, e)| (b, e / total)).filter(|(_, f)| *f > 0.05).collect();
            per.sort_by(|a, b| b.1.total_cmp(&a.1));
            per
        })
        .collect()
}

/// Row-major `v` with `n` columns as rows; `nrows` rows of nothing when n = 0.
pub(crate) fn rows(v: &[f64], n: usize, nrows: usize) -> Vec<Vec<f64>> {
    if n == 0 {
        return vec![Vec::new(); nrows];
    }
    v.chunks(n).map(|r| r.to_vec()).collect()
}

/// The position state's name and unit for a speed: `pivot.rate` → `pivot`, `ball.wx` →
/// `ball.rx` (rotation increment), `beam.eta1.rate` → `beam.eta1`.
pub(crate) fn position_state(speed: &str, unit: &str) -> (String, String) {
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

/// The coordinates (position increments) and states [coordinates; rates] of a linear model
/// over the independent speeds, named and unit-tagged.
pub(crate) fn named_states(model: &crate::model::Model, independent: &[usize]) -> (Vec<State>, Vec<State>) {
    let coordinates: Vec<State> = independent
        .iter()
        .map(|&i| {
            let s = &model.speeds[i];
            let (name, unit) = position_state(&s.name, &s.unit);
            State { name, unit }
        })
        .collect();
    let mut states = coordinates.clone();
    states.extend(independent.iter().map(|&i| State { name: model.speeds[i].name.clone(), unit: model.speeds[i].unit.clone() }));
    (coordinates, states)
}

/// Every coordinate and speed of the model with its value in y = [q; u].
pub(crate) fn named_state_values(model: &crate::model::Model, y: &[f64]) -> Vec<(String, f64)> {
    let mut op: Vec<(String, f64)> = model.coordinates.iter().map(|c| c.name.clone()).zip(y.iter().copied()).collect();
    op.extend(model.speeds.iter().map(|s| s.name.clone()).zip(y[model.nq()..].iter().copied()));
    op.extend(model.states.iter().map(|s| s.name.clone()).zip(y[model.nq() + model.nu()..].iter().copied()));
    op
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
    // The states: 2n mechanical ones, then the controller states.
    let ns = 2 * n + lin.nz;
    let nw = lin.b.len() / ns.max(1);
    let ny = sys.columns.len();
    let (coordinates, mut states) = named_states(model, &lin.independent);
    states.extend(model.states.iter().map(|s| State { name: s.name.clone(), unit: s.dim.si_unit() }));
    let op = named_state_values(model, y);
    LinearReport {
        analysis: analysis.into(),
        model: model.name.clone(),
        time,
        operating_point: op,
        residual: lin.residual,
        coordinates,
        dependent: lin.dependent.iter().map(|&i| model.speeds[i].name.clone()).collect(),
        states,
        mass: rows(&lin.m, n, n),
        damping: rows(&lin.c, n, n),
        stiffness: rows(&lin.k, n, n),
        a: rows(&lin.a, ns, ns),
        inputs: model
            .inputs
            .iter()
            .flat_map(|i| match i.load {
                crate::model::inputs::InputLoad::Motion(_) => vec![
                    State { name: i.name.clone(), unit: i.unit.clone() },
                    State { name: format!("{}.rate", i.name), unit: format!("{}/s", i.unit) },
                    State { name: format!("{}.acceleration", i.name), unit: format!("{}/s^2", i.unit) },
                ],
                _ => vec![State { name: i.name.clone(), unit: i.unit.clone() }],
            })
            .collect(),
        input_forces: rows(&lin.f, nw, n),
        b: rows(&lin.b, nw, ns),
        outputs: sys.columns.iter().map(|c| State { name: c.name.clone(), unit: c.unit.clone() }).collect(),
        c: rows(&lin.c_out, ns, ny),
        d: rows(&lin.d, nw, ny),
        modes: lin.eigen.clone(),
        mode_bodies: energy_by_body(
            &lin.eigen,
            &lin.m,
            &lin.independent.iter().map(|&i| model.bodies[model.speeds[i].joint].name.clone()).collect::<Vec<_>>(),
        ),
    }
}

/// The coordinates whose entries in a (unit) shape exceed 0.3 in modulus, with the modulus:
/// `pivot 1.00, beam.eta1 0.42`.
pub(crate) fn dominant(shape: &[(f64, f64)], coordinates: &[State]) -> String {
    let dom: Vec<String> = shape
        .iter()
        .zip(coordinates)
        .filter(|((a, b), _)| (a * a + b * b).sqrt() > 0.3)
        .map(|((a, b), c)| format!("{} {:.2}", c.name, (a * a + b * b).sqrt()))
        .collect();
    dom.join(", ")
}

/// The ζ column of a mode: its damping ratio, or `rigid` for a rigid-body mode (λ = 0 to
/// round-off: a free motion, neither stable nor unstable).
pub(crate) fn zeta_column(m: &EigenMode) -> String {
    match m.damping_ratio {
        Some(z) if !m.rigid => format!("{z:>10.5}"),
        _ => format!("{:>10}", "rigid"),
    }
}

/// The table printed on stdout: one line per mode.
pub fn table(r: &LinearReport) -> String {
    let mut s = format!("{}: linear model of `{}` with {} states ({})\n", r.analysis, r.model, r.states.len(), {
        let names: Vec<&str> = r.coordinates.iter().map(|c| c.name.as_str()).collect();
        names.join(", ")
    });
    s.push_str(&format!(
        "{:>5} {:>14} {:>14} {:>10}  {}\n",
        "mode", "f_n [Hz]", "f_d [Hz]", "ζ", "dominant coordinates [kinetic energy by the bodies' own coordinates]"
    ));
    for (k, m) in r.modes.iter().enumerate() {
        let bodies: Vec<String> =
            r.mode_bodies.get(k).map_or(Vec::new(), |b| b.iter().map(|(n, f)| format!("{n} {:.0} %", 100.0 * f)).collect());
        let dom = dominant(&m.shape, &r.coordinates);
        s.push_str(&format!(
            "{:>5} {:>14.6} {:>14.6} {}  {} [{}]\n",
            k + 1,
            m.natural_frequency_hz,
            m.damped_frequency_hz,
            zeta_column(m),
            dom,
            bodies.join(", ")
        ));
    }
    s
}

/// A matrix file: suffix, corner label, row and column states, the rows.
type MatrixFile<'r> = (&'static str, &'static str, &'r [State], &'r [State], &'r [Vec<f64>]);

/// A matrix as CSV: a header of column names with units, one line per row named in the
/// first field; every number round-trips.
fn matrix_csv(corner: &str, rows: &[State], cols: &[State], m: &[Vec<f64>]) -> String {
    let mut text = String::from(corner);
    for s in cols {
        text.push_str(&format!(",{} [{}]", s.name, s.unit));
    }
    text.push('\n');
    for (s, row) in rows.iter().zip(m) {
        text.push_str(&s.name);
        for v in row {
            text.push(',');
            text.push_str(&fmt_f64(*v));
        }
        text.push('\n');
    }
    text
}

/// Writes `NAME.json`, the matrices as CSV (`NAME_A.csv`, `_B`, `_C`, `_D`, `_mass`,
/// `_damping`, `_stiffness`, `_F`) and `NAME.m`; returns the paths.
pub fn write(dir: &Path, r: &LinearReport) -> std::io::Result<Vec<PathBuf>> {
    let mut batch = Batch::new(dir)?;
    let json = dir.join(format!("{}.json", r.analysis));
    let m = dir.join(format!("{}.m", r.analysis));
    let j = serde_json::to_string_pretty(r).map_err(std::io::Error::other)?;
    let mut written = Vec::new();
    batch.write(&json, (j + "\n").as_bytes())?;
    written.push(json);
    let csvs: [MatrixFile; 8] = [
        ("A", "state", &r.states, &r.states, &r.a),
        ("B", "state", &r.states, &r.inputs, &r.b),
        ("C", "output", &r.outputs, &r.states, &r.c),
        ("D", "output", &r.outputs, &r.inputs, &r.d),
        ("mass", "coordinate", &r.coordinates, &r.coordinates, &r.mass),
        ("damping", "coordinate", &r.coordinates, &r.coordinates, &r.damping),
        ("stiffness", "coordinate", &r.coordinates, &r.coordinates, &r.stiffness),
        ("F", "coordinate", &r.coordinates, &r.inputs, &r.input_forces),
    ];
    for (suffix, corner, rows, cols, mat) in csvs {
        if suffix == "A" || (!rows.is_empty() && !cols.is_empty()) {
            let p = dir.join(format!("{}_{suffix}.csv", r.analysis));
            batch.write(&p, matrix_csv(corner, rows, cols, mat).as_bytes())?;
            written.push(p);
        }
    }
    let mat = |name: &str, rows: &[Vec<f64>], ncols: usize| {
        if rows.is_empty() || ncols == 0 {
            return format!("{name} = zeros({}, {ncols});\n", rows.len());
        }
        let body: Vec<String> = rows.iter().map(|r| r.iter().map(|v| fmt_f64(*v)).collect::<Vec<_>>().join(" ")).collect();
        format!("{name} = [{}];\n", body.join("; "))
    };
    let names = |v: &[State]| v.iter().map(|s| format!("'{}'", s.name)).collect::<Vec<_>>().join(", ");
    let units = |v: &[State]| v.iter().map(|s| format!("'{}'", s.unit)).collect::<Vec<_>>().join(", ");
    let (n, ns, nw) = (r.coordinates.len(), r.states.len(), r.inputs.len());
    let mut script = format!("% Linear model `{}` of `{}` written by mbdc (full precision).\n", r.analysis, r.model);
    script.push_str("% Second-order form M x'' + C x' + K x = F w in the coordinates `coordinates`;\n");
    script.push_str("% first-order form x' = A x + B w, y = Cy x + D w with the states `states` =\n");
    script.push_str("% [coordinates; their rates], the inputs `inputs` and the outputs `outputs`.\n");
    script.push_str(&mat("M", &r.mass, n));
    script.push_str(&mat("C", &r.damping, n));
    script.push_str(&mat("K", &r.stiffness, n));
    script.push_str(&mat("F", &r.input_forces, nw));
    script.push_str(&mat("A", &r.a, ns));
    script.push_str(&mat("B", &r.b, nw));
    script.push_str(&mat("Cy", &r.c, ns));
    script.push_str(&mat("D", &r.d, nw));
    script.push_str(&format!("coordinates = {{{}}};\n", names(&r.coordinates)));
    script.push_str(&format!("states = {{{}}};\n", names(&r.states)));
    script.push_str(&format!("state_units = {{{}}};\n", units(&r.states)));
    script.push_str(&format!("inputs = {{{}}};\n", names(&r.inputs)));
    script.push_str(&format!("input_units = {{{}}};\n", units(&r.inputs)));
    script.push_str(&format!("outputs = {{{}}};\n", names(&r.outputs)));
    script.push_str(&format!("output_units = {{{}}};\n", units(&r.outputs)));
    script.push_str("% With the Control System Toolbox / control package:\n");
    script.push_str(
        "% sys = ss(A, B, Cy, D, 'StateName', states, 'StateUnit', state_units, 'InputName', inputs, 'InputUnit', input_units, 'OutputName', outputs, 'OutputUnit', output_units);\n",
    );
    batch.write(&m, script.as_bytes())?;
    written.push(m);
    batch.commit()?;
    Ok(written)
}

//! The modes report: frequencies, damping, modal kinetic energy by region (seed 001, Table 2),
//! written as `DIR/NAME.json` and the mode shapes as `DIR/NAME_shapes.csv`.

use super::{files::Batch, number::push_f64};
use crate::fem::modal::{self, ModalBasis, ModalSpec, Rotation};
use crate::fem::symmetry::{self, Parity};
use crate::fem::Mesh;
use crate::sema::hir::Flexible;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// One mode.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Mode {
    /// 1-based.
    pub mode: usize,
    pub frequency_hz: f64,
    pub omega_rad_s: f64,
    /// Modal damping ratio of the body's mode set (absent for rotating modes).
    pub damping_ratio: Option<f64>,
    /// Share of the mode's kinetic energy per region, then `rest` (the elements in no region).
    pub kinetic_energy: Vec<(String, f64)>,
    /// The set of a half model's mode (symmetric or antisymmetric about its plane).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub set: Option<Parity>,
}

/// What `mbdc modes` reports for one analysis.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ModesReport {
    pub analysis: String,
    pub model: String,
    pub body: String,
    pub nodes: usize,
    pub elements: usize,
    pub dofs_per_node: usize,
    /// Rotation speed \[rad/s\] and axis of a rotating-structure analysis.
    pub rotation: Option<(f64, [f64; 3])>,
    /// Node numbers (GRID ids of an imported deck, else indices).
    pub clamped: Vec<u64>,
    pub interface: Vec<u64>,
    pub rigid_body_fields_removed: usize,
    /// A half model's rigid-body motions by set: [symmetric, antisymmetric].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rigid_by_set: Option<[usize; 2]>,
    pub modes: Vec<Mode>,
    #[serde(skip)]
    pub basis: ModalBasis,
    #[serde(skip)]
    pub node_positions: Vec<[f64; 3]>,
    /// The number of each node (GRID id of an imported deck, else its index).
    #[serde(skip)]
    pub node_numbers: Vec<u64>,
}

/// Computes the report of a flexible body.
pub fn report(
    analysis: &str,
    model: &str,
    body: &str,
    flex: &Flexible,
    count: Option<usize>,
    rotation: Option<&Rotation>,
) -> Result<ModesReport, String> {
    let mesh = &flex.mesh;
    let (basis, damped) = match (rotation, count) {
        (Some(r), _) => {
            let n = count.unwrap_or(flex.basis.frequencies.len());
            let mut held = flex.spec.clamped.clone();
            held.extend(flex.spec.interface.iter().copied());
            (modal::normal_modes(mesh, &held, n, Some(r)).map_err(|e| format!("the rotating modes cannot be computed: {e:?}"))?, false)
        }
        (None, Some(n)) if n <= flex.basis.frequencies.len() => {
            let mut b = flex.basis.clone();
            b.frequencies.truncate(n);
            b.shapes.truncate(n);
            (b, true)
        }
        (None, Some(n)) => match &flex.symmetry {
            // More modes of a half model than the body keeps: the n lowest of both sets.
            Some(sym) => {
                let spec = modal::ModalSpec { count: Some(n), cutoff: None, ..sym.spec.clone() };
                let m = symmetry::reduce(&sym.half, &spec, symmetry::Selection::Both)
                    .map_err(|e| format!("the modes cannot be computed: {e:?}"))?;
                let r = of_basis(analysis, model, body, mesh, &flex.spec, m.basis, None, rotation);
                return Ok(with_sets(r, &m.sets, m.rigid));
            }
            None => {
                let spec = modal::ModalSpec { count: Some(n), cutoff: None, ..flex.spec.clone() };
                (modal::reduce(mesh, &spec).map_err(|e| format!("the modes cannot be computed: {e:?}"))?, false)
            }
        },
        _ => (flex.basis.clone(), true),
    };
    let damping = damped.then_some(flex.damping.as_slice());
    let r = of_basis(analysis, model, body, mesh, &flex.spec, basis, damping, rotation);
    // Rotating modes are the full structure's own (not split into sets).
    Ok(match (&flex.symmetry, rotation) {
        (Some(sym), None) => with_sets(r, &sym.sets, sym.rigid),
        _ => r,
    })
}

/// The report with the set of each of its modes (a half model's).
fn with_sets(mut r: ModesReport, sets: &[Parity], rigid: [usize; 2]) -> ModesReport {
    r.rigid_by_set = Some(rigid);
    for (m, s) in r.modes.iter_mut().zip(sets) {
        m.set = Some(*s);
    }
    r
}

/// The report of a mode set already computed (`damping`: the modal damping ratios of the
/// body's own mode set, if these are its modes).
#[allow(clippy::too_many_arguments)]
pub fn of_basis(
    analysis: &str,
    model: &str,
    body: &str,
    mesh: &Mesh,
    spec: &ModalSpec,
    basis: ModalBasis,
    damping: Option<&[f64]>,
    rotation: Option<&Rotation>,
) -> ModesReport {
    let ke = modal::kinetic_energy_by_region(mesh, &basis);
    let mut names: Vec<String> = mesh.regions.clone();
    names.push("rest".into());
    let modes = basis
        .frequencies
        .iter()
        .enumerate()
        .map(|(i, w)| Mode {
            mode: i + 1,
            frequency_hz: w / (2.0 * std::f64::consts::PI),
            omega_rad_s: *w,
            damping_ratio: damping.and_then(|d| d.get(i).copied()),
            kinetic_energy: names.iter().cloned().zip(ke[i].iter().copied()).collect(),
            set: None,
        })
        .collect();
    ModesReport {
        analysis: analysis.into(),
        model: model.into(),
        body: body.into(),
        nodes: mesh.nodes.len(),
        elements: mesh.elements.len() + mesh.rods.len() + mesh.shells.len() + mesh.springs.len(),
        dofs_per_node: mesh.per_node(),
        rotation: rotation.map(|r| (r.speed, r.axis)),
        clamped: spec.clamped.iter().map(|&n| mesh.node_number(n)).collect(),
        interface: spec.interface.iter().map(|&n| mesh.node_number(n)).collect(),
        rigid_body_fields_removed: basis.rigid_removed,
        rigid_by_set: None,
        modes,
        basis,
        node_positions: mesh.nodes.clone(),
        node_numbers: (0..mesh.nodes.len()).map(|n| mesh.node_number(n)).collect(),
    }
}

/// The table printed on stdout.
pub fn table(r: &ModesReport) -> String {
    let mut s = format!("{}: modes of `{}` ({} nodes, {} elements)", r.analysis, r.body, r.nodes, r.elements);
    if let Some((w, a)) = r.rotation {
        s.push_str(&format!(", rotating at {w} rad/s about [{}, {}, {}]", a[0], a[1], a[2]));
    }
    s.push('\n');
    if r.rigid_body_fields_removed > 0 {
        s.push_str(&format!(
            "{} rigid-body modes (0 Hz: the structure is free in them){} are not in the table\n",
            r.rigid_body_fields_removed,
            r.rigid_by_set.map_or(String::new(), |[s, a]| format!(", {s} symmetric and {a} antisymmetric,"))
        ));
    }
    let regions: Vec<&str> = r.modes.first().map(|m| m.kinetic_energy.iter().map(|(n, _)| n.as_str()).collect()).unwrap_or_default();
    s.push_str(&format!("{:>5} {:>14} {:>14} {:>8}", "mode", "f [Hz]", "ω [rad/s]", "ζ"));
    let show_set = r.modes.iter().any(|m| m.set.is_some());
    if show_set {
        s.push_str(&format!(" {:>13}", "set"));
    }
    let show_ke = regions.len() > 1;
    if show_ke {
        for n in &regions {
            s.push_str(&format!(" {:>9}", format!("KE {n}")));
        }
    }
    s.push('\n');
    for m in &r.modes {
        let z = m.damping_ratio.map_or("-".to_string(), |z| format!("{z:.4}"));
        s.push_str(&format!("{:>5} {:>14.6} {:>14.6} {:>8}", m.mode, m.frequency_hz, m.omega_rad_s, z));
        if show_set {
            s.push_str(&format!(" {:>13}", m.set.map_or("-", Parity::name)));
        }
        if show_ke {
            for (_, e) in &m.kinetic_energy {
                s.push_str(&format!(" {:>8.1}%", 100.0 * e));
            }
        }
        s.push('\n');
    }
    s
}

/// Writes `DIR/NAME.json` and `DIR/NAME_shapes.csv` (one row per node: its position, then
/// each mode's nodal displacements and rotations, mass-normalised).
pub fn write(dir: &Path, r: &ModesReport) -> std::io::Result<(PathBuf, PathBuf)> {
    let mut batch = Batch::new(dir)?;
    let json = dir.join(format!("{}.json", r.analysis));
    let csv = dir.join(format!("{}_shapes.csv", r.analysis));
    let comps: &[&str] = if r.dofs_per_node == 3 {
        &["ux [m]", "uy [m]", "rz [rad]"]
    } else {
        &["ux [m]", "uy [m]", "uz [m]", "rx [rad]", "ry [rad]", "rz [rad]"]
    };
    let mut text = String::from("node,x [m],y [m],z [m]");
    for m in 1..=r.modes.len() {
        for c in comps {
            text.push_str(&format!(",mode{m} {c}"));
        }
    }
    text.push('\n');
    let p = r.dofs_per_node;
    // One text of about 22 bytes per number, formatted in place (no string per number).
    text.reserve(r.node_positions.len() * (4 + r.basis.shapes.len() * p) * 22);
    for (i, x) in r.node_positions.iter().enumerate() {
        let id = r.node_numbers.get(i).copied().unwrap_or(i as u64);
        let _ = write!(text, "{id}");
        for v in x {
            text.push(',');
            push_f64(&mut text, *v);
        }
        for shape in &r.basis.shapes {
            for c in 0..p {
                text.push(',');
                push_f64(&mut text, shape[i * p + c]);
            }
        }
        text.push('\n');
    }
    batch.write(&csv, text.as_bytes())?;
    let j = serde_json::to_string_pretty(r).map_err(std::io::Error::other)?;
    batch.write(&json, (j + "\n").as_bytes())?;
    batch.commit()?;
    Ok((json, csv))
}

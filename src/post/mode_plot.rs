//! Mode-shape plots of `mbdc modes`: per mode a panel with the deformed mesh over the
//! undeformed one (dashed), titled with the mode's frequency, written as `DIR/NAME_shapes.svg`
//! and `DIR/NAME_shapes.png` beside the shapes' CSV.
//!
//! Each panel is a projection on a plane of body axes: the axis along which the undeformed
//! mesh extends most, and the one of the other two along which the mode moves most (a beam
//! along x: its flap modes in x–z, its lag modes in x–y; a plate in x–y: seen edge-on, its
//! bending in z). The shapes are mass-normalised, so their size means nothing by itself:
//! each is scaled so that its largest nodal displacement is a sixth of the mesh's extent,
//! and the factor is in the panel's title.

use super::files::Batch;
use super::modes::ModesReport;
use super::plot::{Chart, Panel, Series, Style};
use crate::fem::Mesh;
use std::path::{Path, PathBuf};

/// Panels drawn at most: the first modes (the CSV holds them all).
pub const MAX_PANELS: usize = 12;
/// Edges drawn at most per curve; a larger mesh is drawn as a cloud of at most
/// [`MAX_POINTS`] nodes, so that a deck of 10⁵ nodes stays a small, quick file.
const MAX_EDGES: usize = 4000;
const MAX_POINTS: usize = 3000;
/// The largest displacement drawn, as a fraction of the mesh's largest extent.
const DEFLECTION: f64 = 1.0 / 6.0;

/// The lines of a mesh between its nodes: beams and rods, and each shell's sides.
pub fn edges(mesh: &Mesh) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = mesh.elements.iter().map(|e| (e.nodes[0], e.nodes[1])).collect();
    out.extend(mesh.rods.iter().map(|r| (r.nodes[0], r.nodes[1])));
    for s in &mesh.shells {
        // The corner nodes go round the element first (a quadratic shell lists its corners
        // before its mid-side nodes): its outline through the corners.
        let corners = if s.nodes.len() >= 6 { &s.nodes[..s.nodes.len() / 2] } else { &s.nodes[..] };
        for k in 0..corners.len() {
            let (a, b) = (corners[k], corners[(k + 1) % corners.len()]);
            out.push((a.min(b), a.max(b)));
        }
    }
    // Shells share their sides: each once.
    let beams = mesh.elements.len() + mesh.rods.len();
    let mut sides = out.split_off(beams);
    sides.sort_unstable();
    sides.dedup();
    out.extend(sides);
    out
}

/// The lines of a report whose mesh is not at hand: its nodes in their order as one line
/// when consecutive nodes are evenly spaced (a beam mesh, numbered along it), else none.
pub fn chain(positions: &[[f64; 3]]) -> Vec<(usize, usize)> {
    let gaps: Vec<f64> = positions.windows(2).map(|w| dist(&w[0], &w[1])).collect();
    let mut sorted = gaps.clone();
    sorted.sort_by(f64::total_cmp);
    let Some(&median) = sorted.get(sorted.len() / 2) else { return Vec::new() };
    if median > 0.0 && gaps.iter().all(|g| *g > 0.5 * median && *g < 1.5 * median) {
        (0..gaps.len()).map(|i| (i, i + 1)).collect()
    } else {
        Vec::new()
    }
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// `v` rounded to `n` significant digits (a plot's scale factor: 313.265486 → 313).
fn significant(v: f64, n: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let e = 10f64.powi(v.abs().log10().floor() as i32 - n + 1);
    (v / e).round() * e
}

/// The mode-shape figure of a report: a panel per mode (the first [`MAX_PANELS`]), the
/// deformed mesh over the undeformed one, drawn along `edges` (node pairs), or as nodes
/// without edges or past [`MAX_EDGES`] of them.
pub fn chart(r: &ModesReport, edges: &[(usize, usize)]) -> Chart {
    let pos = &r.node_positions;
    let p = r.dofs_per_node;
    let extent: Vec<f64> = (0..3)
        .map(|c| {
            let (lo, hi) = pos.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x[c]), b.max(x[c])));
            if hi >= lo {
                hi - lo
            } else {
                0.0
            }
        })
        .collect();
    let along = (0..3).max_by(|&a, &b| extent[a].total_cmp(&extent[b])).unwrap_or(0);
    let size = extent[along].max(1e-300);
    let lines = !edges.is_empty() && edges.len() <= MAX_EDGES;
    // Nodes drawn as a cloud: every k-th.
    let every = pos.len().div_ceil(MAX_POINTS).max(1);
    let mut panels = Vec::new();
    for (k, (mode, shape)) in r.modes.iter().zip(&r.basis.shapes).take(MAX_PANELS).enumerate() {
        // Translations of node i: components 0..3 (0..2 of a planar mesh: ux, uy, rz).
        let moves = if p == 3 { 2 } else { 3 };
        let u = |i: usize, c: usize| if c < moves { shape.get(i * p + c).copied().unwrap_or(0.0) } else { 0.0 };
        let largest: Vec<f64> = (0..3).map(|c| (0..pos.len()).map(|i| u(i, c).abs()).fold(0.0, f64::max)).collect();
        let across = (0..3)
            .filter(|c| *c != along)
            .max_by(|&a, &b| largest[a].total_cmp(&largest[b]).then(extent[a].total_cmp(&extent[b])))
            .unwrap_or(1);
        let peak = (0..pos.len()).map(|i| (u(i, 0).powi(2) + u(i, 1).powi(2) + u(i, 2).powi(2)).sqrt()).fold(0.0, f64::max);
        // Rotations [rad] times the mesh's size against translations [m]: translations at the
        // round-off of the rotations are a mode of rotations only (a beam's torsion).
        let rotations = (0..pos.len())
            .flat_map(|i| (moves..p).map(move |c| (i, c)))
            .map(|(i, c)| shape.get(i * p + c).copied().unwrap_or(0.0).abs())
            .fold(0.0, f64::max);
        let peak = if peak < 1e-9 * rotations * size { 0.0 } else { peak };
        let scale = if peak > 0.0 { DEFLECTION * size / peak } else { 0.0 };
        // A mode that moves along the mesh only (a beam's axial mode) would not show in the
        // plane: its displacement along the axis is drawn across it instead.
        let axial = peak > 0.0 && largest[across] < 1e-3 * peak;
        let view = |i: usize, deformed: bool| {
            let s = if deformed { scale } else { 0.0 };
            if axial {
                (pos[i][along], s * u(i, along))
            } else {
                (pos[i][along] + s * u(i, along), pos[i][across] + s * u(i, across))
            }
        };
        let curve = |deformed: bool| -> (Vec<f64>, Vec<f64>) {
            let (mut x, mut y) = (Vec::new(), Vec::new());
            if lines {
                // Edges joined into polylines where one starts at the last one's end; NaN
                // between polylines breaks the line.
                let mut last = None;
                for &(a, b) in edges {
                    if last != Some(a) {
                        if last.is_some() {
                            x.push(f64::NAN);
                            y.push(f64::NAN);
                        }
                        let (px, py) = view(a, deformed);
                        x.push(px);
                        y.push(py);
                    }
                    let (px, py) = view(b, deformed);
                    x.push(px);
                    y.push(py);
                    last = Some(b);
                }
            } else {
                for i in (0..pos.len()).step_by(every) {
                    let (px, py) = view(i, deformed);
                    x.push(px);
                    y.push(py);
                }
            }
            (x, y)
        };
        let (ux, uy) = curve(false);
        let (dx, dy) = curve(true);
        let deformed_style = if lines { Style::Line } else { Style::Markers };
        let factor = super::plot::axis::tick(significant(scale, 3));
        let title = if axial {
            format!("mode {}: {:.4} Hz (u{a} × {factor} against {a}, along the mesh)", mode.mode, mode.frequency_hz, a = AXES[along])
        } else if scale > 0.0 {
            format!("mode {}: {:.4} Hz (displacements × {factor})", mode.mode, mode.frequency_hz)
        } else {
            format!("mode {}: {:.4} Hz (rotations only)", mode.mode, mode.frequency_hz)
        };
        panels.push(Panel {
            title,
            x_label: format!("{} [m]", AXES[along]),
            y_label: if axial { format!("u{} × {factor} [m]", AXES[along]) } else { format!("{} [m]", AXES[across]) },
            series: vec![
                Series { name: "undeformed".into(), x: ux, y: uy, style: if lines { Style::Reference } else { Style::Markers } },
                Series { name: format!("mode {}", k + 1), x: dx, y: dy, style: deformed_style },
            ],
            ..Default::default()
        });
    }
    let shown = if r.modes.len() > MAX_PANELS { format!(", the first {MAX_PANELS} of {}", r.modes.len()) } else { String::new() };
    Chart { title: format!("{}: mode shapes of `{}`{shown}", r.analysis, r.body), panels, columns: if r.modes.len() > 1 { 2 } else { 1 } }
}

/// Writes `DIR/NAME_shapes.svg` and `DIR/NAME_shapes.png`, each whole or not at all; returns
/// their paths (none for a report without modes).
pub fn write(dir: &Path, r: &ModesReport, edges: &[(usize, usize)]) -> std::io::Result<Vec<PathBuf>> {
    if r.modes.is_empty() {
        return Ok(Vec::new());
    }
    let mut batch = Batch::new(dir)?;
    let files = chart(r, edges).write(&mut batch, &dir.join(format!("{}_shapes", r.analysis)))?;
    batch.commit()?;
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::modal::ModalBasis;
    use crate::post::modes::Mode;

    /// A cantilever along x of 5 nodes (6 DOFs each) with two modes: the first bends in z,
    /// the second in y.
    fn report() -> ModesReport {
        let nodes: Vec<[f64; 3]> = (0..5).map(|i| [i as f64, 0.0, 0.0]).collect();
        let shape = |c: usize| {
            let mut s = vec![0.0; 30];
            for i in 0..5 {
                s[i * 6 + c] = (i as f64 / 4.0).powi(2);
            }
            s
        };
        let mode = |k: usize, f: f64| Mode {
            mode: k,
            frequency_hz: f,
            omega_rad_s: 2.0 * std::f64::consts::PI * f,
            damping_ratio: None,
            kinetic_energy: vec![],
            set: None,
        };
        ModesReport {
            analysis: "beam_modes".into(),
            model: "M".into(),
            body: "beam".into(),
            nodes: 5,
            elements: 4,
            dofs_per_node: 6,
            rotation: None,
            clamped: vec![0],
            interface: vec![],
            rigid_body_fields_removed: 0,
            rigid_by_set: None,
            modes: vec![mode(1, 1.5), mode(2, 2.25)],
            basis: ModalBasis { frequencies: vec![1.5, 2.25], shapes: vec![shape(2), shape(1)], rigid_removed: 0, iterations: 0 },
            node_positions: nodes.clone(),
            node_numbers: (0..5).collect(),
        }
    }

    #[test]
    fn a_panel_per_mode_in_its_plane() {
        let r = report();
        let e = chain(&r.node_positions);
        assert_eq!(e, [(0, 1), (1, 2), (2, 3), (3, 4)]);
        let c = chart(&r, &e);
        assert_eq!(c.panels.len(), 2);
        // Flap in x–z, lag in x–y; the tip moves by a sixth of the length (4 m / 6).
        assert_eq!((c.panels[0].x_label.as_str(), c.panels[0].y_label.as_str()), ("x [m]", "z [m]"));
        assert_eq!(c.panels[1].y_label, "y [m]");
        let tip = *c.panels[0].series[1].y.last().unwrap();
        assert!((tip - 4.0 / 6.0).abs() < 1e-12, "{tip}");
        assert!(c.panels[0].title.starts_with("mode 1: 1.5000 Hz"), "{}", c.panels[0].title);
        let svg = c.svg().unwrap();
        let legends = svg.split("</text>").filter(|t| t.rsplit('>').next().is_some_and(|c| c.trim() == "undeformed")).count();
        assert_eq!(legends, 2, "a legend per panel");
        assert!(svg.contains("mode 2: 2.2500 Hz"), "the second panel's title");
    }

    #[test]
    fn unevenly_numbered_nodes_are_not_a_line() {
        // A plate's nodes numbered row by row jump back at each row's end.
        let plate: Vec<[f64; 3]> = (0..9).map(|i| [(i % 3) as f64, (i / 3) as f64, 0.0]).collect();
        assert!(chain(&plate).is_empty());
    }
}

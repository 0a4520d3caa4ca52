//! Half models (Changizi, Khulief and Shabana 1986, Part II §3): a structure symmetric about
//! a plane analysed as one side with symmetric and antisymmetric conditions on the plane.
//! The truth is the whole structure written out: the airframe-like frame of
//! `tests/data/half_model/make_decks.py` (fuselage and fin on the plane, swept wings with
//! dihedral, a strut, engines on RBE2s with offset CONM2s, tails) as its whole deck and as
//! its starboard half. The two must have the same frequencies (the union of both sets is
//! the whole spectrum: the reflection commutes with K and M) and the same response of a
//! simulation under a load on one side (the mode sets span the same space).

use crate::common;
use mbdc::fem::modal::{self, ModalSpec};
use mbdc::fem::nastran::{self, to_mesh, Units};
use mbdc::fem::symmetry::{self, Half, Parity, Plane, Selection};
use mbdc::fem::Mesh;
use std::path::PathBuf;

fn deck(name: &str) -> Mesh {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/half_model").join(name);
    let bulk = nastran::read(&path).unwrap_or_else(|e| panic!("{name}: {e:?}"));
    to_mesh(&bulk, &Units::SI, None).unwrap_or_else(|e| panic!("{name}: {e:?}"))
}

fn spec(count: Option<usize>, clamped: Vec<usize>) -> ModalSpec {
    ModalSpec { count, cutoff: None, clamped, interface: vec![], pinned: vec![] }
}

const Y: Plane = Plane { axis: 1, offset: 0.0 };

fn node(mesh: &Mesh, id: u64) -> usize {
    mesh.node_index(id as f64).unwrap_or_else(|| panic!("no GRID {id}"))
}

/// xᵀ M y over mass triplets.
fn m_product(mt: &[(usize, usize, f64)], x: &[f64], y: &[f64]) -> f64 {
    mt.iter().map(|&(i, j, v)| x[i] * v * y[j]).sum()
}

/// The mirrored half is the whole deck: the same nodes (by position), the same mass, the same
/// rigid-body inertia (the mirror of every offset mass and product of inertia done right).
#[test]
fn the_mirrored_half_is_the_whole_structure() {
    let full = deck("airframe_full.bdf");
    let half = Half::new(&deck("airframe_half.bdf"), Y).unwrap();
    let mine = &half.full;
    assert_eq!(mine.nodes.len(), full.nodes.len());
    for (n, x) in mine.nodes.iter().enumerate() {
        let id = mine.node_number(n);
        // The deck numbers mirror GRIDs id + 1000; the half model id + 1000 too (the first
        // power of ten above the largest id, 303).
        let k = node(&full, id);
        assert!((0..3).all(|c| (full.nodes[k][c] - x[c]).abs() < 1e-12), "GRID {id}");
    }
    assert!((mine.mass() - full.mass()).abs() < 1e-9 * full.mass());
    // Rigid-body mass matrices Rᵀ M R (6 × 6: mass, first moments, inertia about the origin).
    let rigid = |m: &Mesh| {
        let (_, mt) = m.assemble();
        let r = m.rigid_modes();
        (0..36).map(|ij| m_product(&mt, &r[ij / 6], &r[ij % 6])).collect::<Vec<f64>>()
    };
    let (a, b) = (rigid(mine), rigid(&full));
    let scale = b.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-11 * scale, "{a:?}\n{b:?}");
    }
}

/// Free-free: the whole deck's 20 lowest elastic frequencies are those of the half's two
/// sets merged, to 1e-8 relative (both come from energy Rayleigh quotients of converged
/// vectors, ~1e-10). The whole structure has 6 rigid-body motions; the symmetric half keeps
/// 3 (x, z, pitch about y), the antisymmetric 3 (y, roll, yaw), and every reflected elastic
/// mode is M-orthogonal to all six rigid fields of the whole structure (the mean-axis
/// condition), mass-normalised on it and of the parity its set says.
#[test]
fn free_free_half_has_the_whole_spectrum_and_counts_rigid_modes_per_set() {
    let full = deck("airframe_full.bdf");
    let whole = modal::reduce(&full, &spec(Some(20), vec![])).unwrap();
    assert_eq!(whole.rigid_removed, 6);
    let half = Half::new(&deck("airframe_half.bdf"), Y).unwrap();
    let modes = symmetry::reduce(&half, &spec(Some(20), vec![]), Selection::Both).unwrap();
    assert_eq!(modes.rigid, [3, 3], "symmetric: x, z, pitch; antisymmetric: y, roll, yaw");
    assert_eq!(modes.basis.rigid_removed, 6);
    let mut worst = 0.0f64;
    for (k, (a, b)) in modes.basis.frequencies.iter().zip(&whole.frequencies).enumerate() {
        assert!((a - b).abs() < 1e-8 * b, "mode {}: half {a} vs whole {b}", k + 1);
        worst = worst.max((a - b).abs() / b);
    }
    eprintln!("free-free: largest relative frequency difference {worst:.1e}");
    let ns = modes.sets.iter().filter(|s| **s == Parity::Symmetric).count();
    assert!(ns > 3 && ns < 17, "both sets among the lowest 20: {ns} symmetric");
    let (_, mt) = half.full.assemble();
    let rigid = half.full.rigid_modes();
    let mirror_of = |id: u64| node(&half.full, id + 1000);
    for (k, x) in modes.basis.shapes.iter().enumerate() {
        assert!((m_product(&mt, x, x) - 1.0).abs() < 1e-10, "mode {} mass-normalised", k + 1);
        let norm = rigid.iter().map(|r| m_product(&mt, r, r).sqrt()).collect::<Vec<_>>();
        for (r, n) in rigid.iter().zip(&norm) {
            assert!(m_product(&mt, x, r).abs() < 1e-8 * n, "mode {} not orthogonal to a rigid field", k + 1);
        }
        // The wing tip and its mirror: vertical deflection even in a symmetric mode, odd in
        // an antisymmetric one.
        let (t, tm) = (node(&half.full, 108), mirror_of(108));
        let s = if modes.sets[k] == Parity::Symmetric { 1.0 } else { -1.0 };
        assert!((x[6 * tm + 2] - s * x[6 * t + 2]).abs() < 1e-12, "mode {} parity", k + 1);
        assert!((x[6 * tm + 1] + s * x[6 * t + 1]).abs() < 1e-12, "mode {} parity (y)", k + 1);
        // Rotations are pseudo-vectors: roll θx is odd in a symmetric mode, pitch θy even.
        assert!((x[6 * tm + 3] + s * x[6 * t + 3]).abs() < 1e-12, "mode {} parity (θx)", k + 1);
        assert!((x[6 * tm + 4] - s * x[6 * t + 4]).abs() < 1e-12, "mode {} parity (θy)", k + 1);
    }
}

/// Clamped at a fuselage node on the plane, with counts per set: the union of 6 symmetric
/// and 6 antisymmetric modes is, frequency by frequency, the whole structure's own modes of
/// each parity (found by the parity of the whole deck's shapes), to 1e-8.
#[test]
fn clamped_half_per_set_counts_match_the_whole_by_parity() {
    let full = deck("airframe_full.bdf");
    let root = node(&full, 5);
    let whole = modal::reduce(&full, &spec(Some(24), vec![root])).unwrap();
    let half_mesh = deck("airframe_half.bdf");
    let half = Half::new(&half_mesh, Y).unwrap();
    let modes =
        symmetry::reduce(&half, &spec(None, vec![node(&half_mesh, 5)]), Selection::Each { symmetric: 6, antisymmetric: 6 }).unwrap();
    assert_eq!(modes.rigid, [0, 0]);
    // The parity of a whole-deck mode: ‖x − S x‖ against ‖x + S x‖ over the node pairs (GRID
    // id and id + 1000), S reflecting translations (u_y turned) and rotations as
    // pseudo-vectors (θx, θz turned).
    let pairs: Vec<(usize, usize)> =
        (0..full.nodes.len()).filter_map(|n| full.node_index((full.node_number(n) + 1000) as f64).map(|m| (n, m))).collect();
    let parity = |x: &[f64]| {
        let sign = [1.0, -1.0, 1.0, -1.0, 1.0, -1.0];
        let (mut even, mut odd) = (0.0, 0.0);
        for &(n, m) in &pairs {
            for c in 0..6 {
                let (a, b) = (x[6 * m + c], sign[c] * x[6 * n + c]);
                even += (a - b) * (a - b);
                odd += (a + b) * (a + b);
            }
        }
        if even < odd {
            Parity::Symmetric
        } else {
            Parity::Antisymmetric
        }
    };
    for set in [Parity::Symmetric, Parity::Antisymmetric] {
        let mine: Vec<f64> = modes.basis.frequencies.iter().zip(&modes.sets).filter(|(_, s)| **s == set).map(|(w, _)| *w).collect();
        let theirs: Vec<f64> =
            whole.frequencies.iter().zip(&whole.shapes).filter(|(_, x)| parity(x) == set).map(|(w, _)| *w).take(6).collect();
        assert_eq!(mine.len(), 6);
        for (a, b) in mine.iter().zip(&theirs) {
            assert!((a - b).abs() < 1e-8 * b, "{set:?}: {mine:?} vs {theirs:?}");
        }
    }
}

/// The same simulation on the whole deck and on the half model (tests/data/half_model/
/// airframe.mbd): clamped at the wing root, every mode below 14 Hz, gravity and a spring
/// pulling the starboard wing tip down. Both tips and the port engine (a mirror node of the
/// half) follow the whole structure's to 1e-8 of the deflection: the equations are the same up
/// to the modes' signs and the eigensolver's round-off; rtol 1e-11 keeps the integrator's
/// error below that.
#[test]
fn half_model_simulation_matches_the_whole_structure() {
    let path = common::root().join("tests/data/half_model/airframe.mbd");
    let c = common::compile(&path, &[]);
    let tr = common::run_session(&c, mbdc::backend::Backend::Interp);
    let (mut largest, mut worst) = (0.0f64, 0.0f64);
    for (w, h) in [("whole_right", "half_right"), ("whole_left", "half_left"), ("whole_engine", "half_engine")] {
        for (c, shift) in [("x", 0.0), ("y", 40.0), ("z", 0.0)] {
            let a = common::col(&tr, &format!("{w}.{c}"));
            let b = common::col(&tr, &format!("{h}.{c}"));
            let a0 = a[0];
            for (x, y) in a.iter().zip(&b) {
                largest = largest.max((x - a0).abs());
                worst = worst.max((x - (y - shift)).abs());
                assert!((x - (y - shift)).abs() < 1e-8 * 0.2f64.max((x - a0).abs()), "{w}.{c}: {x} vs {}", y - shift);
            }
        }
    }
    // The starboard tip moved by centimetres at least, the port tip less: the load is one-sided.
    let right = common::col(&tr, "whole_right.z");
    let left = common::col(&tr, "whole_left.z");
    let dr = right.iter().map(|z| (z - right[0]).abs()).fold(0.0, f64::max);
    let dl = left.iter().map(|z| (z - left[0]).abs()).fold(0.0, f64::max);
    assert!(dr > 0.02 && dl < 0.8 * dr, "tips moved {dr} and {dl}");
    assert!(largest > 0.02);
    eprintln!("simulation: largest deflection {largest:.3} m, largest difference {worst:.1e} m");
}

/// The modes analysis of the half model says which set each mode belongs to, and its
/// frequencies are the whole body's.
#[test]
fn modes_report_names_the_set_of_each_mode() {
    let path = common::root().join("tests/data/half_model/airframe.mbd");
    let c = common::compile(&path, &[]);
    let model = &c.program.models[0];
    let flex = |name: &str| model.bodies.iter().find(|b| b.name == name).and_then(|b| b.flexible.as_deref()).unwrap();
    let (whole, half) = (flex("whole"), flex("half"));
    let r = mbdc::post::modes::report("sets", "Airframe", "half", half, None, None).unwrap();
    assert_eq!(r.modes.len(), whole.basis.frequencies.len());
    for (m, w) in r.modes.iter().zip(&whole.basis.frequencies) {
        assert!((m.omega_rad_s - w).abs() < 1e-8 * w);
        assert!(m.set.is_some());
    }
    let table = mbdc::post::modes::table(&r);
    assert!(table.contains("antisymmetric") && table.contains(" symmetric"), "{table}");
}

/// A report region named by a SET1 of the deck (`node_set(1)`: the wing's nodes and root) is
/// the region of the elements all of whose nodes are in it — here the wing's eight CBARs, the
/// same region as the element range [13, 21): the modal kinetic energy by region is the same
/// to round-off, on both wings of the full structure (the mirror elements keep their region).
/// The lowest modes are wing bending: most of their kinetic energy is in the wings.
#[test]
fn node_set_regions_are_the_elements_of_the_set() {
    let path = common::root().join("tests/data/half_model/regions.mbd");
    let c = common::compile(&path, &[]);
    let model = &c.program.models[0];
    let flex = |name: &str| model.bodies.iter().find(|b| b.name == name).and_then(|b| b.flexible.as_deref()).unwrap();
    let report = |name: &str| mbdc::post::modes::report("m", "Regions", name, flex(name), None, None).unwrap();
    let (a, b) = (report("by_set"), report("by_range"));
    let wing = |m: &mbdc::post::modes::Mode| m.kinetic_energy.iter().find(|(n, _)| n == "wing").map(|(_, e)| *e).unwrap();
    assert_eq!(flex("by_set").mesh.elements.iter().filter(|e| e.region == Some(0)).count(), 16, "both wings");
    for (x, y) in a.modes.iter().zip(&b.modes) {
        assert!((wing(x) - wing(y)).abs() < 1e-14, "{} vs {}", wing(x), wing(y));
    }
    assert!(wing(&a.modes[0]) > 0.5, "first mode: {} of its kinetic energy in the wings", wing(&a.modes[0]));
}

/// A free-free beam cut at its middle, planar and spatial, with the elastic axis and the
/// centre of mass off the nodes' line: the half about the plane x = 0 (normal to the beam)
/// has the whole beam's frequencies (the mirror elements point the other way, their frames
/// kept right-handed and their offsets turned with them), to 1e-8, and the rigid modes split
/// 1 + 2 in the plane (symmetric: u_y; antisymmetric: u_x and the rotation), 3 + 3 in space.
#[test]
fn beam_cut_at_its_middle_planar_and_spatial() {
    use mbdc::fem::SectionProps;
    let section = SectionProps { ea: 2.0e8, ei_y: 3.0e5, ei_z: 5.0e5, gj: 2.0e5, ga: None, mass: 9.0, inertia: [0.03, 0.01, 0.02] };
    for planar in [true, false] {
        let offset = |m: &mut Mesh| {
            for e in &mut m.elements {
                e.elastic_offset = if planar { [0.02, 0.0] } else { [0.02, -0.03] };
                e.mass_offset = if planar { [-0.01, 0.0] } else { [-0.01, 0.015] };
            }
        };
        let mut whole = Mesh::straight(planar, [-3.0, 0.0, 0.0], [3.0, 0.0, 0.0], 24, section, [0.0, 0.0, 1.0]);
        offset(&mut whole);
        let mut half = Mesh::straight(planar, [0.0, 0.0, 0.0], [3.0, 0.0, 0.0], 12, section, [0.0, 0.0, 1.0]);
        offset(&mut half);
        let full = modal::reduce(&whole, &spec(Some(10), vec![])).unwrap();
        let half = Half::new(&half, Plane { axis: 0, offset: 0.0 }).unwrap();
        let modes = symmetry::reduce(&half, &spec(Some(10), vec![]), Selection::Both).unwrap();
        assert_eq!(modes.rigid, if planar { [1, 2] } else { [3, 3] }, "planar: {planar}");
        for (a, b) in modes.basis.frequencies.iter().zip(&full.frequencies) {
            assert!((a - b).abs() < 1e-8 * b, "planar {planar}: {:?} vs {:?}", modes.basis.frequencies, full.frequencies);
        }
        // The mirror elements are the whole beam's other half: every reflected mode is an
        // eigenvector of the full structure's own K and M: the residual ‖Kφ − ω²Mφ‖/‖Kφ‖ is
        // below 1e-6 (the eigensolver's vectors); a mirror element with a wrong frame or
        // offset would leave a residual of the order of its share of the energy.
        let (kt, mt) = half.full.assemble();
        let apply = |t: &[(usize, usize, f64)], x: &[f64]| {
            let mut y = vec![0.0; x.len()];
            t.iter().for_each(|&(i, j, v)| y[i] += v * x[j]);
            y
        };
        for (w, x) in modes.basis.frequencies.iter().zip(&modes.basis.shapes) {
            let (kx, mx) = (apply(&kt, x), apply(&mt, x));
            let r: f64 = kx.iter().zip(&mx).map(|(k, m)| (k - w * w * m).powi(2)).sum::<f64>().sqrt();
            let n: f64 = kx.iter().map(|k| k * k).sum::<f64>().sqrt();
            assert!(r < 1e-6 * n, "planar {planar}: residual {:.1e} at {w} rad/s", r / n);
        }
    }
}

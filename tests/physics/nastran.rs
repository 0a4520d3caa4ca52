//! NASTRAN bulk-data import: the decks of `tests/data/nastran/` (written by its
//! `gen_decks.py`) read in every field format, converted to meshes, and their modes against
//! the exact free-free Euler–Bernoulli beam; coordinate systems, masses and sections against
//! hand-computed values; errors located at the card to blame.

use mbdc::fem::modal;
use mbdc::fem::nastran::{self, sections, to_mesh, BulkData, ErrorKind, NastranError, Units};
use mbdc::fem::{Dofs, Mesh};
use rand::{Rng, SeedableRng};
use std::path::{Path, PathBuf};

fn deck(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/nastran").join(name)
}

fn read(name: &str) -> BulkData {
    nastran::read(&deck(name)).unwrap_or_else(|e| panic!("{name}: {e:?}"))
}

fn mesh(name: &str, units: &Units) -> Mesh {
    to_mesh(&read(name), units, None).unwrap_or_else(|e| panic!("{name}: {e:?}"))
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= tol)
}

/// Small-, large- and free-field decks (case control, tabs, comments, explicit and blank
/// continuations, an INCLUDE split over two lines, text after ENDDATA) hold the same cards.
#[test]
fn the_three_field_formats_read_the_same() {
    let small = read("beam_small.bdf");
    let large = read("beam_large.bdf");
    let free = read("beam_free.bdf");
    assert_eq!(small.grids.len(), 21, "the GRID after ENDDATA is not read");
    assert_eq!((large.files.len(), free.files.len()), (2, 2), "the material comes from the included file");
    assert_eq!(small.bars.len(), 20);
    let m = &small.materials[&3];
    assert_eq!((m.e, m.nu, m.rho), (2.1e11, 0.3, 7850.0));
    assert!((m.g - 2.1e11 / 2.6).abs() < 1e-3, "G = E/(2(1+ν))");
    assert_eq!(small.unsupported.len(), 0);
    let mesh_small = to_mesh(&small, &Units::SI, None).unwrap();
    assert_eq!(mesh_small, to_mesh(&large, &Units::SI, None).unwrap());
    assert_eq!(mesh_small, to_mesh(&free, &Units::SI, None).unwrap());
    let content = small.content();
    assert_eq!(content, large.content());
    assert_eq!(content, free.content());
}

/// Exact free-free roots βL (Blevins 1979, *Formulas for Natural Frequency and Mode Shape*,
/// Table 8-1, free-free beam).
const FREE_FREE_BETA_L: [f64; 3] = [4.730040744862704, 7.853204624095838, 10.99560783800167];

fn beam_frequencies(name: &str, units: &Units) -> (Vec<f64>, Mesh, modal::ModalBasis) {
    let mesh = mesh(name, units);
    let basis = modal::normal_modes(&mesh, &[], 6, None).unwrap();
    (basis.frequencies.clone(), mesh, basis)
}

/// The free-free CBAR beam (L = 10 m, 20 elements, PBARL BAR b = 0.05 m along z,
/// h = 0.06 m along y, steel) against ω = (βL)²/L²·√(EI/ρA) in both planes: EI_z = E b h³/12
/// (plane 1) and EI_y = E h b³/12 (plane 2), so the six lowest elastic modes are the first
/// three of each plane (torsion at ~900 rad/s and extension at ~1600 rad/s are far above).
/// Hermite elements with consistent mass overestimate λ = ω² by about (βh)⁴/720 (h the
/// element length; the leading term of the h⁴ error), i.e. ω by (βh)⁴/1440: 6e-5 for the
/// third mode (βh = 0.55). The bound is 0 ≤ error ≤ (βh)⁴/720, twice the leading term.
#[test]
fn free_free_cbar_beam_matches_the_exact_bending_frequencies() {
    let (omega, mesh, basis) = beam_frequencies("beam_small.bdf", &Units::SI);
    let (e, rho, b, h, l): (f64, f64, f64, f64, f64) = (2.1e11, 7850.0, 0.05, 0.06, 10.0);
    let a = b * h;
    let ei_z = e * b * h.powi(3) / 12.0;
    let ei_y = e * h * b.powi(3) / 12.0;
    let mut exact: Vec<(f64, f64)> = Vec::new();
    for bl in FREE_FREE_BETA_L {
        for ei in [ei_y, ei_z] {
            exact.push((bl * bl / (l * l) * (ei / (rho * a)).sqrt(), bl / 20.0));
        }
    }
    exact.sort_by(|x, y| x.0.total_cmp(&y.0));
    assert_eq!(basis.rigid_removed, 6);
    for (k, (&w, &(we, beta_h))) in omega.iter().zip(&exact).enumerate() {
        let err = (w - we) / we;
        assert!(err >= -1e-9 && err <= beta_h.powi(4) / 720.0, "mode {k}: ω = {w}, exact {we}, relative error {err:e}");
    }
    // The lowest mode bends about element y, so it moves along element z = x × y with
    // y ∥ (0, 1, 1) from the orientation vector: z = (0, −1, 1)/√2.
    let axes = mesh.elements[0].axes;
    let s = std::f64::consts::FRAC_1_SQRT_2;
    assert!(close(axes[1], [0.0, s, s], 1e-15) && close(axes[2], [0.0, -s, s], 1e-15), "{axes:?}");
    let shape = &basis.shapes[0];
    let (mut along_y, mut along_z) = (0.0_f64, 0.0_f64);
    for n in 0..mesh.nodes.len() {
        let u = [shape[6 * n], shape[6 * n + 1], shape[6 * n + 2]];
        along_y = along_y.max((u[1] * s + u[2] * s).abs());
        along_z = along_z.max((-u[1] * s + u[2] * s).abs());
    }
    assert!(along_y < 1e-8 * along_z, "first mode along y {along_y}, along z {along_z}");
}

/// The same beam written in mm–t–s (coordinates ×1000, E in MPa, ρ in t/mm³): the units
/// table converts it to the same SI mesh up to rounding, so the same frequencies (1e-10).
#[test]
fn mm_tonne_second_deck_gives_the_same_frequencies() {
    let (si, ..) = beam_frequencies("beam_small.bdf", &Units::SI);
    let (mm, ..) = beam_frequencies("beam_mm.bdf", &Units { length: 1e-3, mass: 1e3, time: 1.0 });
    for (a, b) in si.iter().zip(&mm) {
        assert!((a - b).abs() <= 1e-10 * a, "{a} vs {b}");
    }
}

/// SPC1 123456 at the root comes through to `Mesh::spc` (the only set, or chosen by id).
#[test]
fn cantilever_spc1_reaches_the_mesh() {
    let bulk = read("cantilever.bdf");
    for set in [None, Some(1)] {
        let m = to_mesh(&bulk, &Units::SI, set).unwrap();
        assert_eq!(m.spc, vec![(0, Dofs::ALL)]);
        assert_eq!(m.ids[0], 1);
    }
    let e = to_mesh(&bulk, &Units::SI, Some(2)).unwrap_err();
    assert_eq!(e[0].kind, ErrorKind::SpcSet);
    assert!(e[0].message.contains("SPC set 2") && e[0].message.contains('1'), "{}", e[0].message);
}

/// Coordinate systems (CORD2R, CORD2C defined in it, a rotated CORD2R), GRID CP and CD,
/// CONM2 in CID 0, 1 and −1, CBAR orientation in GA's CD system and in basic, a PBAR with
/// I12 ≠ 0 rotated to principal axes: against values worked by hand in the comments.
#[test]
fn coordinate_systems_masses_and_bar_axes() {
    let m = mesh("coords.bdf", &Units::SI);
    // Nodes sorted by GRID id: 10, 11, 12, 13, 14.
    assert_eq!(m.ids, vec![10, 11, 12, 13, 14]);
    // System 1: origin (1, 2, 3); axes x = basic y, y = basic z, z = basic x.
    // System 2 (cylindrical, in system 1): origin (1, 2, 3), x = basic z, y = −basic y,
    // z = basic x. GRID 10 at (r, θ, z) = (2, 90°, 0.5): 2·y₂ + 0.5·z₂ = (0.5, −2, 0).
    assert!(close(m.nodes[0], [1.5, 0.0, 3.0], 1e-14), "{:?}", m.nodes[0]);
    // GRID 11 at (1, 1, 1) in system 1: (1, 2, 3) + (0, 1, 0) + (0, 0, 1) + (1, 0, 0).
    assert!(close(m.nodes[1], [2.0, 3.0, 4.0], 1e-14), "{:?}", m.nodes[1]);
    // GRID 13 at (2, 0, 0) in system 3, rotated 45° about z: (√2, √2, 0).
    let r2 = 2f64.sqrt();
    assert!(close(m.nodes[3], [r2, r2, 0.0], 1e-14), "{:?}", m.nodes[3]);
    // CD: GRID 10 in system 2 at θ = 90°: e_r = y₂ = (0, −1, 0), e_θ = −x₂ = (0, 0, −1),
    // e_z = (1, 0, 0). GRID 11 in system 1.
    assert_eq!(m.dof_axes.len(), 2);
    let (n, ax) = m.dof_axes[0];
    assert_eq!(n, 0);
    for (row, want) in ax.iter().zip([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]]) {
        assert!(close(*row, want, 1e-14), "{ax:?}");
    }
    assert_eq!(m.dof_axes[1], (1, [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]));
    // CONM2 100 (CID 0): offset as given; the tensor's products are minus the card's.
    let l = &m.lumped;
    assert_eq!((l[0].node, l[0].mass, l[0].offset), (2, 2.0, [0.1, 0.2, 0.3]));
    assert_eq!(l[0].inertia, [[1.0, -0.1, -0.2], [-0.1, 2.0, -0.3], [-0.2, -0.3, 3.0]]);
    // CONM2 101 (CID 1): X = (1, 0, 0) is basic y; I11 (about x₁ = basic y) = 4,
    // I22 (about basic z) = 5, I33 (about basic x) = 6, I21 couples basic y and z: −0.5.
    assert!(close(l[1].offset, [0.0, 1.0, 0.0], 1e-15));
    let want = [[6.0, 0.0, 0.0], [0.0, 4.0, -0.5], [0.0, -0.5, 5.0]];
    for (row, w) in l[1].inertia.iter().zip(want) {
        assert!(close(*row, w, 1e-14), "{:?}", l[1].inertia);
    }
    // CONM2 102 (CID −1): X = (4, 1, 0) is absolute; GRID 12 is at (3, 0, 0).
    assert!(close(l[2].offset, [1.0, 1.0, 0.0], 1e-15));
    // CBAR 20: X = (1, 0, 0) in GRID 11's CD system 1 is basic y. CBAR 21: OFFT B, basic z.
    // PBAR I1 = 2, I2 = 1, I12 = 0.5: principal I = 1.5 ± √0.5 at α = ½·atan2(1, 1) = 22.5°
    // from (y, z); E = 1000.
    let (c, s) = (22.5f64.to_radians().cos(), 22.5f64.to_radians().sin());
    for (e, y) in m.elements.iter().zip([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]) {
        let z = [0.0, -y[2], y[1]];
        let yp = [0, 1, 2].map(|k| c * y[k] + s * z[k]);
        assert!(close(e.axes[0], [1.0, 0.0, 0.0], 1e-15) && close(e.axes[1], yp, 1e-14), "{:?}", e.axes);
        assert!((e.section.ei_z - 1000.0 * (1.5 + 0.5f64.sqrt())).abs() < 1e-10);
        assert!((e.section.ei_y - 1000.0 * (1.5 - 0.5f64.sqrt())).abs() < 1e-10);
        assert_eq!(e.section.ga, None);
    }
}

/// PBARL A, I1, I2, I12, J against textbook forms written independently of the code's sum of
/// rectangles (Roark, Table 10.7 for J).
#[test]
fn pbarl_sections_against_hand_formulas() {
    let pi = std::f64::consts::PI;
    let rel = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
    let s = sections::properties("ROD", &[0.1]).unwrap();
    assert!(rel(s.a, pi * 0.01) && rel(s.i1, pi * 1e-4 / 4.0) && rel(s.j, pi * 1e-4 / 2.0));
    let s = sections::properties("TUBE", &[0.1, 0.08]).unwrap();
    assert!(rel(s.a, pi * (0.01 - 0.0064)) && rel(s.i2, pi * (1e-4 - 0.08f64.powi(4)) / 4.0));
    // BAR 0.05 wide (z) × 0.06 high (y): I1 = b h³/12.
    let s = sections::properties("BAR", &[0.05, 0.06]).unwrap();
    assert!(rel(s.i1, 0.05 * 0.06f64.powi(3) / 12.0) && rel(s.i2, 0.06 * 0.05f64.powi(3) / 12.0) && s.i12 == 0.0);
    let q: f64 = 0.05 / 0.06;
    assert!(rel(s.j, 0.06 * 0.05f64.powi(3) * (1.0 / 3.0 - 0.21 * q * (1.0 - q.powi(4) / 12.0))));
    // BOX 0.2 wide, 0.3 high, walls 0.01 (top/bottom) and 0.02 (sides): outer minus hole.
    let s = sections::properties("BOX", &[0.2, 0.3, 0.01, 0.02]).unwrap();
    assert!(rel(s.a, 0.2 * 0.3 - 0.16 * 0.28) && rel(s.i1, (0.2 * 0.027 - 0.16 * 0.28f64.powi(3)) / 12.0));
    assert!(rel(s.i2, (0.3 * 0.008 - 0.28 * 0.16f64.powi(3)) / 12.0));
    // Bredt: 4 A_m² / ∮ds/t with the mid-line rectangle 0.18 × 0.29.
    assert!(rel(s.j, 4.0 * (0.18f64 * 0.29).powi(2) / (2.0 * 0.29 / 0.02 + 2.0 * 0.18 / 0.01)));
    // I with equal flanges: h = 0.3, flanges 0.2 × 0.02, web 0.01: outer minus two voids.
    let s = sections::properties("I", &[0.3, 0.2, 0.2, 0.01, 0.02, 0.02]).unwrap();
    assert!(rel(s.i1, (0.2 * 0.027 - 0.19 * 0.26f64.powi(3)) / 12.0) && rel(s.i12.abs() + 1.0, 1.0));
    assert!(rel(s.i2, (2.0 * 0.02 * 0.008 + 0.26 * 1e-6) / 12.0));
    // CHAN: flanges 0.1 wide (web included) × 0.01, height 0.2, web 0.008; I1 outer minus void.
    let s = sections::properties("CHAN", &[0.1, 0.2, 0.008, 0.01]).unwrap();
    assert!(rel(s.a, 0.1 * 0.2 - 0.092 * 0.18) && rel(s.i1, (0.1 * 0.008 - 0.092 * 0.18f64.powi(3)) / 12.0));
    // T: flange 0.1 × 0.01 on a 0.19 web 0.008 thick; I1 about the base minus A·ȳ².
    let s = sections::properties("T", &[0.1, 0.2, 0.01, 0.008]).unwrap();
    let (af, aw) = (0.1 * 0.01, 0.19 * 0.008);
    let yb = (af * 0.195 + aw * 0.095) / (af + aw);
    let base = 0.1 * 0.01f64.powi(3) / 12.0 + af * 0.195f64.powi(2) + 0.008 * 0.19f64.powi(3) / 3.0;
    assert!(rel(s.i1, base - (af + aw) * yb * yb));
    // L 0.1 × 0.1 × 0.01 (equal legs): I12 about the centroid, A·(ȳ z̄) subtracted from the
    // product about the corner; equal legs give I1 = I2, principal at 45°.
    let s = sections::properties("L", &[0.1, 0.1, 0.01, 0.01]).unwrap();
    let (a1, a2) = (0.1 * 0.01, 0.09 * 0.01);
    let c = (a1 * 0.005 + a2 * 0.055) / (a1 + a2);
    let corner = a1 * 0.05 * 0.005 + a2 * 0.005 * 0.055;
    assert!(rel(s.i12, corner - (a1 + a2) * c * c) && rel(s.i1, s.i2) && s.i12 < 0.0);
    assert!(sections::properties("BOX", &[0.1, 0.1, 0.06, 0.01]).is_err());
}

/// NASTRAN's real forms (QRG "Bulk Data Entry Format": 1.5+3 is 1.5E3, D exponents).
#[test]
fn nastran_real_and_integer_fields() {
    use nastran::fields::{is_real, parse_int, parse_real};
    for (s, v) in
        [("1.5", 1.5), ("1.5+3", 1500.0), ("1.5-3", 1.5e-3), ("1.5D3", 1500.0), (".5", 0.5), ("1.", 1.0), ("-.5+1", -5.0), ("7", 7.0)]
    {
        assert_eq!(parse_real(s), Some(v), "{s}");
    }
    for s in ["", "inf", "NAN", "1.5X", "E3", "1..2", "1.0E999", "+"] {
        assert_eq!(parse_real(s), None, "{s}");
    }
    assert!(is_real("1.") && !is_real("1") && !is_real("ABC"));
    assert_eq!((parse_int("-12"), parse_int("1.0")), (Some(-12), None));
}

fn errors(text: &str) -> Vec<NastranError> {
    let path = Path::new("inline.bdf");
    match nastran::parse(path, text) {
        Err(e) => e,
        Ok(bulk) => to_mesh(&bulk, &Units::SI, None).expect_err("the deck must fail"),
    }
}

const BEAM: &str = "GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nPBAR,1,1,1.,1.,1.,1.\nMAT1,1,1.,,.3,1.\n";

#[test]
fn an_element_to_a_missing_grid_names_it_at_its_line() {
    let text = format!("{BEAM}CBAR,7,1,1,99,0.,1.,0.\n");
    let e = errors(&text);
    assert_eq!(e.len(), 1);
    assert_eq!((e[0].kind, e[0].line), (ErrorKind::MissingReference, 5));
    assert!(e[0].message.contains("CBAR 7") && e[0].message.contains("GRID 99"), "{}", e[0].message);
    assert!(text[e[0].span.clone()].starts_with("CBAR,7"));
}

#[test]
fn unknown_property_and_missing_material_are_errors() {
    let e = errors(&format!("{BEAM}CBAR,7,5,1,2,0.,1.,0.\n"));
    assert!(e[0].kind == ErrorKind::MissingReference && e[0].message.contains("property 5"), "{:?}", e[0]);
    let e = errors("GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nPBAR,1,4,1.,1.,1.,1.\nCBAR,7,1,1,2,0.,1.,0.\n");
    assert!(e[0].message.contains("PBAR 1") && e[0].message.contains("material 4") && e[0].line == 3, "{:?}", e[0]);
}

#[test]
fn unsupported_cards_are_counted() {
    let bulk = nastran::parse(Path::new("inline.bdf"), &format!("{BEAM}EIGRL,1,,,6\nPLOTEL,1,1,2\nPLOTEL,2,1,2\n")).unwrap();
    let counts: Vec<(&str, usize)> = bulk.unsupported.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    assert_eq!(counts, vec![("EIGRL", 1), ("PLOTEL", 2)]);
}

#[test]
fn spc_errors_enforced_value_and_several_sets() {
    let e = errors(&format!("{BEAM}SPC,1,1,123,0.1\n"));
    assert!(e[0].kind == ErrorKind::Unsupported && e[0].message.contains("enforced"), "{:?}", e[0]);
    let e = errors(&format!("{BEAM}SPC,1,1,123\nSPC1,2,456,1\n"));
    assert_eq!(e[0].kind, ErrorKind::SpcSet);
    assert!(e[0].message.contains("1, 2") && e[0].hint.contains("spc = N"), "{:?}", e[0]);
}

#[test]
fn bad_lines_duplicates_and_field_errors() {
    let e = errors("GRID,1,,0.,0.,0.\nGRID,1,,1.,0.,0.\n");
    assert!(e[0].kind == ErrorKind::Duplicate && e[0].line == 2, "{:?}", e[0]);
    let e = errors("GRID    1               1.5+x   0.      0.\n");
    assert!(e[0].kind == ErrorKind::Field && e[0].message.contains("field 4"), "{:?}", e[0]);
    let e = errors("+A      1\n");
    assert_eq!(e[0].kind, ErrorKind::Syntax);
    let e = errors("CORD2R  1       2       0.      0.      0.      0.      0.      1.\n+       1.      0.      0.\nCORD2R  2       1       0.      0.      0.      0.      0.      1.\n+       1.      0.      0.\nGRID    1       1       0.      0.      0.\n");
    assert!(e.iter().any(|e| e.kind == ErrorKind::Coordinates), "{e:?}");
    // A continuation whose marker does not match the line before.
    let e = errors(&format!("{:<72}+A\n+B      1.\n", "GRID    1               0.      0.      0."));
    assert_eq!(e[0].kind, ErrorKind::Syntax);
}

/// A scratch directory of this test process.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbdc-nastran-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn missing_and_cyclic_includes_are_errors() {
    let e = errors("GRID,1,,0.,0.,0.\nINCLUDE 'no-such-file.bdf'\n");
    assert!(e[0].kind == ErrorKind::Include && e[0].line == 2 && e[0].message.contains("no-such-file.bdf"), "{:?}", e[0]);
    let d = scratch("cycle");
    std::fs::write(d.join("a.bdf"), "GRID,1,,0.,0.,0.\nINCLUDE 'b.bdf'\n").unwrap();
    std::fs::write(d.join("b.bdf"), "GRID,2,,1.,0.,0.\nINCLUDE 'a.bdf'\n").unwrap();
    let e = nastran::read(&d.join("a.bdf")).unwrap_err();
    assert!(e[0].kind == ErrorKind::Include && e[0].message.contains("cycle") && e[0].file == 1, "{:?}", e[0]);
    std::fs::remove_dir_all(&d).ok();
}

/// Random bytes, truncated and corrupted decks: errors or meshes, never a panic, and no NaN
/// in a mesh.
#[test]
fn hostile_decks_give_errors_not_panics() {
    let good = std::fs::read_to_string(deck("coords.bdf")).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let check = |text: &str| {
        if let Ok(bulk) = nastran::parse(Path::new("fuzz.bdf"), text) {
            if let Ok(m) = to_mesh(&bulk, &Units::SI, None) {
                assert!(m.nodes.iter().flatten().all(|x| x.is_finite()));
                assert!(m.elements.iter().all(|e| e.section.ea.is_finite() && e.axes.iter().flatten().all(|x| x.is_finite())));
            }
        }
    };
    for cut in (0..good.len()).step_by(7) {
        check(&good[..cut]);
    }
    let alphabet = b" ,+-*.$\t\n0123456789EDGRIDCBAPTHRU'";
    for _ in 0..300 {
        let mut bytes = good.clone().into_bytes();
        for _ in 0..rng.random_range(1..8) {
            let i = rng.random_range(0..bytes.len());
            bytes[i] = alphabet[rng.random_range(0..alphabet.len())];
        }
        check(&String::from_utf8_lossy(&bytes));
        let noise: Vec<u8> = (0..rng.random_range(0..400)).map(|_| rng.random()).collect();
        check(&String::from_utf8_lossy(&noise));
    }
}

/// Rods, springs, shells, rigid and interpolation elements, a PBEAM (default shear factors
/// K = 1) and a SET1 with THRU: values worked by hand; the springs' and the shell's
/// non-structural mass also in mm–t–s (N/mm → ×1e3, N·mm/rad → ×1e-3, t/mm² → ×1e9).
#[test]
fn rods_springs_shells_rbes_and_sets() {
    let text = "GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,1.,1.,0.\nGRID,4,,0.,1.,0.\nGRID,5,,.5,.5,1.\n\
        MAT1,1,2.e11,,.3,8000.\nPROD,10,1,2.e-4,3.e-8,,0.5\nCROD,100,10,1,2\nCONROD,101,2,3,1,1.e-4\n\
        CELAS1,102,11,1,3,2,3\nPELAS,11,5.e3,,,12,7.e2\nCELAS2,103,40.,4,5\nPSHELL,20,1,.01,1,,,,2.\n\
        CQUAD4,104,20,1,2,3,4\nCTRIA3,105,20,1,2,5\nRBE2,106,5,123,3,4\nRBE3,107,,5,123456,1.,123,1,2\n\
        ,2.5,123,3\nPBEAM,30,1,1.e-3,2.e-6,3.e-6,,4.e-6\nCBEAM,108,30,1,3,0.,0.,1.\nSET1,7,1,THRU,3,5\n";
    let bulk = nastran::parse(Path::new("inline.bdf"), text).unwrap();
    let m = to_mesh(&bulk, &Units::SI, None).unwrap();
    let (e, g) = (2e11, 2e11 / 2.6);
    let rel = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    let r = &m.rods;
    assert!(r[0].nodes == [0, 1] && rel(r[0].ea, e * 2e-4) && rel(r[0].gj, g * 3e-8) && rel(r[0].mass, 8000.0 * 2e-4 + 0.5));
    assert!(r[1].nodes == [1, 2] && rel(r[1].ea, e * 1e-4) && r[1].gj == 0.0 && rel(r[1].mass, 0.8));
    assert_eq!((m.springs[0].a, m.springs[0].b, m.springs[0].k), ((0, 2), Some((1, 2)), 5e3));
    assert_eq!((m.springs[1].a, m.springs[1].b, m.springs[1].k), ((3, 4), None, 40.0));
    assert_eq!((m.shells[0].nodes.clone(), m.shells[1].nodes.clone()), (vec![0, 1, 2, 3], vec![0, 1, 4]));
    let s = m.shells[0].section;
    assert_eq!((s.thickness, s.e, s.nu, s.rho, s.nsm), (0.01, e, 0.3, 8000.0, 2.0));
    assert_eq!((m.rigid[0].independent, m.rigid[0].dependent.clone(), m.rigid[0].dofs), (4, vec![2, 3], Dofs::TRANSLATIONS));
    let i = &m.interpolation[0];
    assert_eq!((i.reference, i.dofs), (4, Dofs::ALL));
    assert_eq!(i.sources, vec![(0, 1.0, Dofs::TRANSLATIONS), (1, 1.0, Dofs::TRANSLATIONS), (2, 2.5, Dofs::TRANSLATIONS)]);
    // Sources with components other than 123 are refused at their card.
    let partial = text.replace(",2.5,123,3", ",2.5,12,3");
    let refused = to_mesh(&nastran::parse(Path::new("inline.bdf"), &partial).unwrap(), &Units::SI, None).unwrap_err();
    assert!(refused.iter().any(|x| x.kind == ErrorKind::Unsupported && x.message.contains("RBE3 107")), "{refused:?}");
    assert_eq!((m.sets[0].name.as_str(), m.sets[0].nodes.clone()), ("7", vec![0, 1, 2, 4]));
    // CBEAM along (1, 1, 0)/√2 with v = (0, 0, 1): y = (0, 0, 1), z = x × y = (1, −1, 0)/√2.
    let b = &m.elements[0];
    let s2 = std::f64::consts::FRAC_1_SQRT_2;
    assert!(close(b.axes[1], [0.0, 0.0, 1.0], 1e-15) && close(b.axes[2], [s2, -s2, 0.0], 1e-15), "{:?}", b.axes);
    assert!(rel(b.section.ei_z, e * 2e-6) && rel(b.section.ei_y, e * 3e-6) && rel(b.section.gj, g * 4e-6));
    let ga = b.section.ga.expect("PBEAM's default K1 = K2 = 1");
    assert!(rel(ga[0], g * 1e-3) && rel(ga[1], g * 1e-3));
    let mm = to_mesh(&bulk, &Units { length: 1e-3, mass: 1e3, time: 1.0 }, None).unwrap();
    assert!(rel(mm.springs[0].k, 5e6) && rel(mm.springs[1].k, 0.04) && rel(mm.shells[0].section.nsm, 2e9));
}

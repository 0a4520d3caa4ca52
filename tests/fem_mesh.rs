//! Finite-element meshes written in the language (`mesh { … }`, docs/language.md §9.3
//! "Meshes written in the language"), against the same structures written another way and
//! against exact and published results.

mod common;

use mbdc::fem::Mesh;
use mbdc::sema::hir::Flexible;
use std::f64::consts::PI;

/// The flexible bodies of the first model of a compiled text, by name.
fn bodies(c: &mbdc::analysis::Compiled) -> Vec<(String, Flexible)> {
    c.program.models[0].bodies.iter().filter_map(|b| b.flexible.as_deref().map(|f| (b.name.clone(), f.clone()))).collect()
}

fn body<'f>(b: &'f [(String, Flexible)], name: &str) -> &'f Flexible {
    &b.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no flexible body {name}")).1
}

/// The branched frame of `tests/data/mesh_lang/`: beams of two materials and sections with
/// orientation vectors, a branch, a brace rod closing a cell, a scalar spring to ground, a
/// mass on a rigid element with an offset and inertia, an SPC — written once as a
/// `mesh { … }` block and once as a hand-written bulk-data deck. Both lower to the same FE
/// data, so the ten frequencies agree to round-off (1e-12: the two paths differ only in
/// G = E/(2(1 + ν)) computed once from ν by the deck and once by `material`), and so do
/// the mesh's mass and node count.
#[test]
fn written_mesh_equals_the_same_bulk_data_deck() {
    let c = common::compile(&common::root().join("tests/data/mesh_lang/branched_frame.mbd"), &[]);
    let b = bodies(&c);
    let (w, d) = (body(&b, "written"), body(&b, "imported"));
    assert_eq!(w.mesh.nodes.len(), d.mesh.nodes.len());
    assert_eq!((w.mesh.elements.len(), w.mesh.rods.len(), w.mesh.springs.len(), w.mesh.rigid.len()), (4, 1, 1, 1));
    assert!((w.mesh.mass() - d.mesh.mass()).abs() < 1e-12 * d.mesh.mass());
    assert_eq!(w.basis.frequencies.len(), 10);
    for (x, y) in w.basis.frequencies.iter().zip(&d.basis.frequencies) {
        assert!((x - y).abs() < 1e-12 * y, "{:?} vs {:?}", w.basis.frequencies, d.basis.frequencies);
    }
    // The set `girders` is a report region: the four beams all of whose nodes are in it.
    assert_eq!(w.mesh.regions, vec!["beams".to_string()]);
    assert_eq!(w.mesh.elements.iter().filter(|e| e.region == Some(0)).count(), 3);
}

/// A steel cantilever 1 m long, 20 elements: section 20 mm × 10 mm-like (Iz ≠ Iy, so the two
/// bending planes are apart).
const CANTILEVER: &str = r#"
const steel = material(E = 210 GPa, nu = 0.3, rho = 7850 kg/m^3)
const bar = section(material = steel, A = 2e-4 m^2, Iy = 1.6667e-9 m^4, Iz = 6.6667e-9 m^4, J = 4.5e-9 m^4)
const written = mesh {
    node root = [0, 0, 0] m
    for i in 1..21 {
        node n[i] = [i / 20, 0, 0] m
    }
    beam3d(root, n[1], section = bar)
    for i in 1..20 {
        beam3d(n[i], n[i + 1], section = bar)
    }
}
model Cantilever {
    gravity = [0, 0, 0] m/s^2
    body by_nodes: flexible {
        mesh = written
        modes = component(6, clamped = node(root))
        damping = 0
        point tip = node(n[20])
    }
    body polyline: flexible {
        at = [0, 1, 0] m
        mesh = beam3d(from = [0, 0, 0] m, to = [1, 0, 0] m, elements = 20, section = bar)
        modes = component(6, clamped = node(0))
        damping = 0
    }
    joint a: fixed(ground, by_nodes)
    joint b: fixed(ground, polyline, at = [0, 1, 0] m)
}
"#;

/// The cantilever written node by node is the `beam3d(…)` polyline: the same nodes,
/// elements and axes (the default section axes are the polyline's), so the same frequencies
/// bit for bit. Its first bending frequencies in both planes match Euler–Bernoulli,
/// ω_n = (β_n L)² √(EI/(ρA L⁴)) with β₁L = 1.8751041, β₂L = 4.6940911 (Blevins, *Formulas
/// for Natural Frequency and Mode Shape*, 1979, Table 8-1), to the cubic Hermite element's
/// error: the frequency error of consistent-mass Hermite elements falls as h⁴, about
/// 2e-6 (β_n L/π)⁴ for 20 elements (the same bound as tests/physics/flexible_mechanisms.rs;
/// 5e-8 and 1.6e-6 here).
#[test]
fn cantilever_node_by_node_is_the_polyline_and_euler_bernoulli() {
    let c = common::compile_text(CANTILEVER);
    let b = bodies(&c);
    let (w, p) = (body(&b, "by_nodes"), body(&b, "polyline"));
    assert_eq!(w.mesh.nodes, p.mesh.nodes);
    assert_eq!(w.mesh.elements, p.mesh.elements);
    assert_eq!(w.basis.frequencies, p.basis.frequencies, "bit for bit");
    let (e, rho, a) = (210e9, 7850.0, 2e-4);
    let omega = |bl: f64, i: f64| bl * bl * (e * i / (rho * a)).sqrt();
    // Bending about z (in the x–y plane, Iz) and about y (Iy = Iz/4: half the frequency).
    let f = &w.basis.frequencies;
    let want = [omega(1.8751041, 1.6667e-9), omega(1.8751041, 6.6667e-9), omega(4.6940911, 1.6667e-9), omega(4.6940911, 6.6667e-9)];
    for (k, (&got, &exact)) in f.iter().zip(&want).enumerate() {
        let bl = if k < 2 { 1.8751041 } else { 4.6940911 };
        let tol = 2e-6 * (bl / PI).powi(4);
        assert!((got - exact).abs() < tol * exact, "mode {}: {got} rad/s, Euler–Bernoulli {exact} rad/s", k + 1);
    }
}

/// The lowest frequency [rad/s] of a portal frame: two columns h = 3 m (EI_c), clamped feet,
/// a girder L = 6 m (EI_b), the storey mass at the two knees, members of `mu` kg/m, axially
/// stiff (EA h²/EI ≈ 1e8).
fn portal_sway(mu: f64) -> f64 {
    let text = format!(
        r#"
const column = section(EA = 1e14 N, EIy = 8e7 N*m^2, EIz = 8e6 N*m^2, GJ = 1e7 N*m^2, mass = {mu} kg/m)
const girder = section(EA = 1e14 N, EIy = 1e8 N*m^2, EIz = 1.6e7 N*m^2, GJ = 1e7 N*m^2, mass = {mu} kg/m)
const portal = mesh {{
    node foot_l = [0, 0, 0] m
    node knee_l = [0, 0, 3] m
    node knee_r = [6, 0, 3] m
    node foot_r = [6, 0, 0] m
    // Column y axes along x: bending in the frame's plane is about the section's z (EIz).
    beam3d(foot_l, knee_l, section = column, orient = [1, 0, 0])
    beam3d(foot_r, knee_r, section = column, orient = [1, 0, 0])
    beam3d(knee_l, knee_r, section = girder, orient = [0, 0, 1])
    mass(knee_l, m = 1000 kg)
    mass(knee_r, m = 1000 kg)
    fix([foot_l, foot_r])
}}
model Portal {{
    gravity = [0, 0, 0] m/s^2
    body frame: flexible {{
        mesh = portal
        modes = component(1, clamped = node(foot_l))
        damping = 0
    }}
    joint base: fixed(ground, frame)
}}
"#
    );
    let c = common::compile_text(&text);
    body(&bodies(&c), "frame").basis.frequencies[0]
}

/// A portal frame's sway frequency is ω² = k/M with the lateral stiffness of the frame by
/// slope deflection (Chopra, *Dynamics of Structures*, 4th ed., 2012, §1.3, eq. 1.3.5, there
/// for L = 2h): k = (24 EI_c/h³)(12ρ + 1)/(12ρ + 4), ρ = I_b/(4 I_c), for massless members.
/// Hermite beams are exact for end-loaded members; the members' own mass lowers ω linearly
/// in their mass per length μ to first order, so the massless frame is the extrapolation
/// 2ω(μ) − ω(2μ) from μ = 0.1 kg/m (its second-order remainder, like the axial flexibility,
/// is ~1e-8 of ω; 1e-6 is ample). (Members lighter than about 0.1 kg/m against the 2000 kg
/// storey leave the subspace iteration's projected mass matrix singular, E0415.)
#[test]
fn portal_frame_sway_matches_slope_deflection() {
    let (ei_c, ei_b, h, m): (f64, f64, f64, f64) = (8e6, 1.6e7, 3.0, 2000.0);
    let rho = ei_b / (4.0 * ei_c);
    let k = 24.0 * ei_c / (h * h * h) * (12.0 * rho + 1.0) / (12.0 * rho + 4.0);
    let want = (k / m).sqrt();
    let (w1, w2) = (portal_sway(0.1), portal_sway(0.2));
    let got = 2.0 * w1 - w2;
    assert!(w1 < want && (want - w1) < 1e-3 * want, "the members' mass lowers ω a little: {w1} vs {want}");
    assert!((got - want).abs() < 1e-6 * want, "sway {got} rad/s, slope deflection {want} rad/s");
}

/// An N × N plate of shells written with two `for` loops, simply supported (w held on the
/// edges by `fix(…, dofs = "3")`).
fn plate_text(n: usize) -> String {
    format!(
        r#"
const steel = material(E = 2.1e11 Pa, nu = 0.3, rho = 7850 kg/m^3)
const square = mesh {{
    for j in 0..{n1} {{
        for i in 0..{n1} {{
            node p[j * {n1} + i] = [i / {n}, j / {n}, 0] m
            if i == 0 || j == 0 || i == {n} || j == {n} {{
                fix(p[j * {n1} + i], dofs = "3")
            }}
        }}
    }}
    for j in 0..{n} {{
        for i in 0..{n} {{
            shell(p[j * {n1} + i], p[j * {n1} + i + 1], p[(j + 1) * {n1} + i + 1], p[(j + 1) * {n1} + i], thickness = 1 cm, material = steel)
        }}
    }}
}}
model Plate {{
    gravity = [0, 0, 0] m/s^2
    body plate: flexible {{
        mesh = square
        modes = component(4)
        damping = 0
    }}
    joint fly: free(ground, plate)
}}
"#,
        n1 = n + 1
    )
}

fn plate_modes(n: usize) -> Flexible {
    let c = common::compile_text(&plate_text(n));
    body(&bodies(&c), "plate").clone()
}

/// The simply supported square steel plate, 1 m × 1 m × 1 cm, written as a mesh block, is
/// the bulk-data plate of `tests/data/nastran_plate/` (the same shells, nodes and SPCs: the
/// same frequencies to round-off, 1e-10 covering the iteration's tolerance), and so meets
/// Leissa's values (*Vibration of Plates*, NASA SP-160, 1969, Table 4.24 / eq. 4.20:
/// ω_mn = π²(m² + n²)/a² √(D/ρh), λ² = 19.739 for (1,1), 49.348 for (1,2)) with the
/// element's h² convergence: below 0.5 % for (1,1) and 2 % for the others at N = 16, and a
/// quarter of the N = 8 errors.
#[test]
fn plate_of_shells_matches_the_deck_and_leissa() {
    let path = common::root().join("tests/data/nastran_plate/plate_8.bdf");
    let bulk = mbdc::fem::nastran::read(&path).unwrap();
    let deck: Mesh = mbdc::fem::nastran::to_mesh(&bulk, &mbdc::fem::nastran::Units::SI, None).unwrap();
    let spec = mbdc::fem::modal::ModalSpec { count: Some(4), cutoff: None, clamped: vec![], interface: vec![], pinned: vec![] };
    let from_deck = mbdc::fem::modal::reduce(&deck, &spec).unwrap().frequencies;
    let p8 = plate_modes(8);
    assert_eq!(p8.mesh.shells.len(), 64);
    for (x, y) in p8.basis.frequencies.iter().zip(&from_deck) {
        assert!((x - y).abs() < 1e-10 * y, "{:?} vs deck {from_deck:?}", p8.basis.frequencies);
    }
    let (e, nu, rho, h): (f64, f64, f64, f64) = (2.1e11, 0.3, 7850.0, 0.01);
    let d = e * h.powi(3) / (12.0 * (1.0 - nu * nu));
    let c = (d / (rho * h)).sqrt();
    // Leissa's λ² = ω a² √(ρh/D) for the SSSS square: 2π² and 5π².
    let want = [19.739 * c, 49.348 * c, 49.348 * c];
    let p16 = plate_modes(16);
    let err = |p: &Flexible| -> Vec<f64> { p.basis.frequencies.iter().zip(&want).map(|(a, b)| (a - b) / b).collect() };
    let (e8, e16) = (err(&p8), err(&p16));
    assert!(e16[0] > 0.0 && e16[0] < 5e-3 && e16[1] < 2e-2 && e16[2] < 2e-2, "N = 16 errors {e16:?}");
    // Leissa's λ² carry five digits (2e-5 relative): the convergence rate is read from the
    // exact π² values.
    for k in 0..3 {
        let exact = if k == 0 { 2.0 } else { 5.0 } * PI * PI * c;
        let (a, b) = ((p8.basis.frequencies[k] - exact) / exact, (p16.basis.frequencies[k] - exact) / exact);
        let rate = (a / b).log2();
        assert!((1.8..2.2).contains(&rate), "mode {k}: rate {rate} ({e8:?}, {e16:?})");
    }
}

/// A free-free triangular frame (a closed cell of three beams, a rod across one corner and
/// a mass on a rigid element), written as a mesh block, flies on a free joint: spinning and
/// vibrating from an initial deformation, with no gravity and no damping, its total energy
/// is conserved to 1e-9 of its value by DOP853 at tolerance 1e-11 (the energy of an
/// undamped free body is a first integral of the equations).
#[test]
fn free_free_frame_in_a_simulation_conserves_energy() {
    let text = r#"
const tube = section(EA = 2e7 N, EIy = 2e4 N*m^2, EIz = 2e4 N*m^2, GJ = 1.5e4 N*m^2, mass = 2 kg/m)
const steel = material(E = 210 GPa, nu = 0.3, rho = 7850 kg/m^3)
const triangle = mesh {
    node a = [0, 0, 0] m
    node b = [2, 0, 0] m
    node c = [1, 1.5, 0] m
    node ab = [1, 0, 0] m
    node bc = [1.5, 0.75, 0] m
    node ca = [0.5, 0.75, 0] m
    node hub = [1, 0.5, 0.2] m
    beam3d(a, ab, section = tube)
    beam3d(ab, b, section = tube)
    beam3d(b, bc, section = tube)
    beam3d(bc, c, section = tube)
    beam3d(c, ca, section = tube)
    beam3d(ca, a, section = tube)
    rod(ab, ca, material = steel, A = 1 cm^2)
    rigid(ab, [hub])
    mass(hub, m = 3 kg, inertia = [0.01, 0.01, 0.01] kg*m^2)
}
model Fly {
    gravity = [0, 0, 0] m/s^2
    body frame: flexible {
        mesh = triangle
        modes = component(3)
        damping = 0
        initial = [0.01, 0.005, 0]
    }
    joint fly: free(ground, frame) {
        rate = [0.5, -0.3, 2] rad/s
    }
    output e = energy()
}
simulate spin on Fly {
    duration = 0.5 s
    rtol = 1e-11
    atol = 1e-13
    record every 0.01 s { e }
}
"#;
    let c = common::compile_text(text);
    let tr = common::run_session(&c, mbdc::backend::Backend::Cranelift);
    let e = common::col(&tr, "e");
    assert!(e[0] > 0.0);
    let drift = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-9 * e[0], "energy drift {drift} J of {} J", e[0]);
}

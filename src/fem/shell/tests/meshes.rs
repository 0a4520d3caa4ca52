//! Meshes of shell elements against exact solutions: the MacNeal–Harder patch tests, the
//! simply supported square plate, a slender cantilever strip and a plate turned in space.

use super::*;
use crate::fem::eigen;
use crate::fem::skyline::Skyline;
use crate::fem::Triplets;
use std::f64::consts::PI;

/// Nodes and elements of a shell mesh (6 DOFs per node, body axes).
struct Shells {
    nodes: Vec<[f64; 3]>,
    quads: Vec<[usize; 4]>,
    trias: Vec<[usize; 3]>,
}

impl Shells {
    /// An nx × ny grid on [0, a] × [0, b] in the x–y plane; the cells (i, j) that `split`
    /// picks are cut into two triangles along alternating diagonals.
    fn grid(nx: usize, ny: usize, a: f64, b: f64, split: impl Fn(usize, usize) -> bool) -> Shells {
        let id = |i: usize, j: usize| j * (nx + 1) + i;
        let mut nodes = Vec::new();
        for j in 0..=ny {
            for i in 0..=nx {
                nodes.push([a * i as f64 / nx as f64, b * j as f64 / ny as f64, 0.0]);
            }
        }
        let mut s = Shells { nodes, quads: vec![], trias: vec![] };
        for j in 0..ny {
            for i in 0..nx {
                let q = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
                s.add(q, (i + j) % 2 == 0, split(i, j));
            }
        }
        s
    }

    fn add(&mut self, q: [usize; 4], other_diagonal: bool, split: bool) {
        match (split, other_diagonal) {
            (false, _) => self.quads.push(q),
            (true, false) => self.trias.extend([[q[0], q[1], q[2]], [q[0], q[2], q[3]]]),
            (true, true) => self.trias.extend([[q[0], q[1], q[3]], [q[1], q[2], q[3]]]),
        }
    }

    fn moved(&self, f: impl Fn([f64; 3]) -> [f64; 3]) -> Shells {
        Shells { nodes: self.nodes.iter().map(|&p| f(p)).collect(), quads: self.quads.clone(), trias: self.trias.clone() }
    }

    fn ndof(&self) -> usize {
        6 * self.nodes.len()
    }

    fn assemble(&self, p: &ShellProps) -> (Triplets, Triplets) {
        let (mut k, mut m) = (Vec::new(), Vec::new());
        let mut put = |ids: &[usize], ke: &[f64], me: &[f64]| {
            let nd = 6 * ids.len();
            for a in 0..nd {
                for b in 0..nd {
                    let (i, j) = (6 * ids[a / 6] + a % 6, 6 * ids[b / 6] + b % 6);
                    k.push((i, j, ke[a * nd + b]));
                    m.push((i, j, me[a * nd + b]));
                }
            }
        };
        for q in &self.quads {
            let (ke, me) = quad_matrices(&q.map(|i| self.nodes[i]), p).unwrap();
            put(q, &ke, &me);
        }
        for t in &self.trias {
            let (ke, me) = tria_matrices(&t.map(|i| self.nodes[i]), p).unwrap();
            put(t, &ke, &me);
        }
        (k, m)
    }
}

/// Kept-DOF numbering: `map[g]` for the DOFs not fixed.
fn keep(fixed: &[bool]) -> (Vec<Option<usize>>, usize) {
    let mut n = 0;
    let map = fixed
        .iter()
        .map(|&f| {
            (!f).then(|| {
                n += 1;
                n - 1
            })
        })
        .collect();
    (map, n)
}

/// The displacements with the prescribed DOFs given and loads `f` on the others.
fn solve(k: &Triplets, prescribed: &[Option<f64>], f: &[f64]) -> Vec<f64> {
    let fixed: Vec<bool> = prescribed.iter().map(Option::is_some).collect();
    let (map, n) = keep(&fixed);
    let mut rhs = vec![0.0; n];
    for (g, &fg) in f.iter().enumerate() {
        if let Some(i) = map[g] {
            rhs[i] += fg;
        }
    }
    for &(i, j, v) in k {
        if let (Some(r), Some(u)) = (map[i], prescribed[j]) {
            rhs[r] -= v * u;
        }
    }
    let factor = Skyline::from_mapped(n, k, &map).cholesky().expect("held structure");
    factor.solve_block(&mut rhs, 1);
    (0..prescribed.len()).map(|g| prescribed[g].unwrap_or_else(|| rhs[map[g].unwrap()])).collect()
}

/// The MacNeal–Harder patch (MacNeal & Harder, *A proposed standard set of problems to test
/// finite element accuracy*, Finite Elements in Analysis and Design 1 (1985) 3–20, fig. 2):
/// a 0.24 × 0.12 rectangle, four irregular interior nodes, five quadrilaterals; `split`: ten
/// triangles. Corners are nodes 4–7.
fn patch(split: bool) -> Shells {
    let nodes = vec![
        [0.04, 0.02, 0.0],
        [0.18, 0.03, 0.0],
        [0.16, 0.08, 0.0],
        [0.08, 0.08, 0.0],
        [0.0, 0.0, 0.0],
        [0.24, 0.0, 0.0],
        [0.24, 0.12, 0.0],
        [0.0, 0.12, 0.0],
    ];
    let mut s = Shells { nodes, quads: vec![], trias: vec![] };
    for q in [[4, 5, 1, 0], [5, 6, 2, 1], [6, 7, 3, 2], [7, 4, 0, 3], [0, 1, 2, 3]] {
        s.add(q, false, split);
    }
    s
}

/// Prescribes the exact field (translations and rotations in the patch's own axes, given as
/// functions of the in-plane position) on the corners of a patch turned by `r` and checks
/// the interior nodes reproduce it.
fn patch_test(split: bool, field: impl Fn(f64, f64) -> [f64; 6]) {
    let r = rotation([0.4, 1.0, -0.3], 0.9);
    let flat = patch(split);
    let mesh = flat.moved(|p| {
        let q = apply(&r, p);
        [q[0] + 0.5, q[1], q[2] - 0.2]
    });
    let p = ShellProps { thickness: 0.001, e: 1e6, nu: 0.25, rho: 0.0, nsm: 0.0 };
    let (k, _) = mesh.assemble(&p);
    let exact: Vec<f64> = flat
        .nodes
        .iter()
        .flat_map(|&[x, y, _]| {
            let d = field(x, y);
            let (u, th) = (apply(&r, [d[0], d[1], d[2]]), apply(&r, [d[3], d[4], d[5]]));
            [u[0], u[1], u[2], th[0], th[1], th[2]]
        })
        .collect();
    let prescribed: Vec<Option<f64>> = (0..mesh.ndof()).map(|g| (g >= 24).then_some(exact[g])).collect();
    let u = solve(&k, &prescribed, &vec![0.0; mesh.ndof()]);
    let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for g in 0..24 {
        assert!((u[g] - exact[g]).abs() < 1e-10 * scale, "DOF {g}: {} vs exact {}", u[g], exact[g]);
    }
}

/// Membrane: u = 10⁻³(x + y/2), v = 10⁻³(y + x/2) (constant stress; ω = 0, so θz = 0).
#[test]
fn membrane_patch_test_is_exact() {
    let field = |x: f64, y: f64| [1e-3 * (x + 0.5 * y), 1e-3 * (y + 0.5 * x), 0.0, 0.0, 0.0, 0.0];
    patch_test(false, field);
    patch_test(true, field);
}

/// Bending: w = 10⁻³(x² + xy + y²)/2 (constant moments), θx = ∂w/∂y, θy = −∂w/∂x.
#[test]
fn bending_patch_test_is_exact() {
    let field = |x: f64, y: f64| [0.0, 0.0, 0.5e-3 * (x * x + x * y + y * y), 1e-3 * (0.5 * x + y), -1e-3 * (x + 0.5 * y), 0.0];
    patch_test(false, field);
    patch_test(true, field);
}

/// The four lowest frequencies \[rad/s\] of the simply supported unit square (w = 0 and the
/// rotation about the edge normal free; in-plane translations held on the edges).
fn ss_square(n: usize, split: bool, p: &ShellProps) -> Vec<f64> {
    let mesh = Shells::grid(n, n, 1.0, 1.0, |_, _| split);
    let (k, m) = mesh.assemble(p);
    let mut fixed = vec![false; mesh.ndof()];
    for (i, &[x, y, _]) in mesh.nodes.iter().enumerate() {
        let on = |c: f64| c.abs() < 1e-12 || (c - 1.0).abs() < 1e-12;
        if on(x) || on(y) {
            // w along the edge is zero, so is its slope along the edge: θx on x = const
            // edges (∂w/∂y = θx), θy on y = const edges (∂w/∂x = −θy).
            for c in [0, 1, 2] {
                fixed[6 * i + c] = true;
            }
            fixed[6 * i + 3] |= on(x);
            fixed[6 * i + 4] |= on(y);
        }
    }
    let (map, nk) = keep(&fixed);
    let (ks, ms) = (Skyline::from_mapped(nk, &k, &map), Skyline::from_mapped(nk, &m, &map));
    let e = eigen::lowest(&ks, &ms, 4, 0.0, &[], 1e-12).unwrap();
    e.values.iter().map(|l| l.sqrt()).collect()
}

/// Relative errors of the four lowest frequencies against Kirchhoff's ω_mn = π²(m² + n²)·
/// √(D/(ρh)) (Leissa, *Vibration of Plates*, NASA SP-160, 1969, ch. 4) at N = 4, 8, 16,
/// printed with the observed rates log₂(e_N/e_2N). A second-order element's frequency error is
/// C·(k h_e)², k = π√(m² + n²) the mode's wave number and h_e = 1/N the element size: each
/// halving of the mesh divides the error by 4. We accept rates 1.7–2.5 from N = 8 to 16 (the
/// rates are asymptotic) and |e| < 0.1·(k h_e)² at N = 16 — about twice the constant 1/24 of
/// the consistent-mass bar element, ω_h/ω = 1 + (kh)²/24 + … (a good element is in that
/// range; a locking or non-convergent one is not). The rotary inertia ρh³/12 (not in the
/// formula) lowers the frequencies by at most h²k²/24 = 3·10⁻⁴ here: well inside.
fn converges(split: bool) {
    let p = steel(0.01);
    let d = p.e * p.thickness.powi(3) / (12.0 * (1.0 - p.nu * p.nu));
    let base = PI * PI * (d / (p.rho * p.thickness)).sqrt();
    let exact = [2.0, 5.0, 5.0, 8.0].map(|f| f * base);
    let errors: Vec<Vec<f64>> =
        [4, 8, 16].iter().map(|&n| ss_square(n, split, &p).iter().zip(exact).map(|(w, e)| (w - e) / e).collect()).collect();
    println!("{} mesh: ω_exact = {exact:.3?} rad/s", if split { "triangle" } else { "quadrilateral" });
    for (i, n) in [4, 8, 16].iter().enumerate() {
        let row: Vec<String> = errors[i].iter().map(|e| format!("{e:+.3e}")).collect();
        println!("N = {n:2}: relative errors {}", row.join(", "));
    }
    let wave = [2.0, 5.0, 5.0, 8.0].map(|k2: f64| PI * k2.sqrt() / 16.0);
    for mode in 0..4 {
        let rates: Vec<f64> = (0..2).map(|i| (errors[i][mode] / errors[i + 1][mode]).abs().log2()).collect();
        println!("mode {}: rates {rates:.2?}", mode + 1);
        let tol = 0.1 * wave[mode] * wave[mode];
        assert!(errors[2][mode].abs() < tol, "mode {}: error {:.3e} at N = 16 (tolerance {tol:.3e})", mode + 1, errors[2][mode]);
        assert!(rates[1] > 1.7 && rates[1] < 2.5, "mode {}: rate {:.2}", mode + 1, rates[1]);
    }
}

#[test]
fn simply_supported_plate_converges_quads() {
    converges(false);
}

#[test]
fn simply_supported_plate_converges_trias() {
    converges(true);
}

/// Tip deflection (work-conjugate mean) of a strip 1 × 0.1 clamped at x = 0 under a tip
/// force of 1 N spread along the free edge.
fn strip_tip(p: &ShellProps, split: bool) -> f64 {
    let (nx, ny) = (40, 4);
    let mesh = Shells::grid(nx, ny, 1.0, 0.1, |_, _| split);
    let (k, _) = mesh.assemble(p);
    let mut prescribed = vec![None; mesh.ndof()];
    let mut f = vec![0.0; mesh.ndof()];
    for (i, &[x, y, _]) in mesh.nodes.iter().enumerate() {
        if x == 0.0 {
            (0..6).for_each(|c| prescribed[6 * i + c] = Some(0.0));
        }
        if (x - 1.0).abs() < 1e-12 {
            let end = y == 0.0 || (y - 0.1).abs() < 1e-12;
            f[6 * i + 2] = if end { 0.5 } else { 1.0 } / ny as f64;
        }
    }
    let u = solve(&k, &prescribed, &f);
    u.iter().zip(&f).map(|(a, b)| a * b).sum()
}

/// Locking check: a thin strip (h = 1 mm and 0.1 mm, span/h = 10³ and 10⁴) bends as a beam,
/// δ = PL³/(3EI), I = bh³/12. With ν = 0 the plate solution is exactly the beam's (the
/// cylindrical bending w(x) satisfies the plate equations and the free-edge conditions), so
/// the 1 % tolerance is the mesh error only; a locking element would be off by orders of
/// magnitude. With ν = 0.3 the clamp restrains the anticlastic curvature, and the exact plate
/// deflection lies between the plane-strain (1 − ν²)δ and the beam's δ.
#[test]
fn thin_cantilever_strip_does_not_lock() {
    for h in [1e-3, 1e-4] {
        for split in [false, true] {
            let p = ShellProps { nu: 0.0, ..steel(h) };
            let beam = 1.0 / (3.0 * p.e * 0.1 * h.powi(3) / 12.0);
            let tip = strip_tip(&p, split);
            println!("h = {h:e}, triangles {split}: δ/δ_beam − 1 = {:+.3e}", tip / beam - 1.0);
            assert!((tip / beam - 1.0).abs() < 0.01);
            let p = steel(h);
            let tip = strip_tip(&p, split);
            println!("  ν = 0.3: δ/δ_beam = {:.4}", tip / beam);
            assert!(tip / beam > (1.0 - p.nu * p.nu) * 0.99 && tip / beam < 1.01);
        }
    }
}

/// The free–free frequencies of a plate do not depend on where it is in space: a 1 × 0.7
/// plate (quadrilaterals, and triangles in its last quarter) turned about an oblique axis and
/// moved. The rigid motions are deflated (their Ritz values only carry round-off). h = 5 cm
/// keeps the spread λ_max/λ₁ of the spectrum, and so the round-off of the turned matrices
/// (ε·λ_max/λ₁ relative), well below the 10⁻¹⁰ compared.
#[test]
fn turned_plate_has_the_same_frequencies() {
    let flat = Shells::grid(8, 4, 1.0, 0.7, |i, _| i >= 6);
    let p = steel(0.05);
    let freq = |s: &Shells| {
        let (k, m) = s.assemble(&p);
        let n = s.ndof();
        let (k, m) = (Skyline::from_triplets(n, &k), Skyline::from_triplets(n, &m));
        eigen::lowest(&k, &m, 4, -10.0, &rigid(&s.nodes), 1e-12).unwrap().values
    };
    let reference = freq(&flat);
    let r = rotation([0.7, -0.2, 0.5], 2.3);
    let turned = flat.moved(|x| {
        let q = apply(&r, x);
        [q[0] - 3.0, q[1] + 1.0, q[2] + 2.0]
    });
    let other = freq(&turned);
    println!("λ = {reference:?}\n    {other:?}");
    assert!(reference[0] > 10.0, "the first elastic mode is not a rigid one");
    for (a, b) in reference.iter().zip(&other) {
        println!("relative difference {:.2e}", (a - b).abs() / a);
        assert!((a - b).abs() < 1e-10 * a, "{a} vs {b}");
    }
}

/// In-plane shear locking check: a slender cantilever (1 × 0.1 in its plane, h = 1 cm,
/// ν = 0) under an in-plane tip force, two elements through the depth. The incompatible modes
/// make the quadrilateral exact in pure in-plane bending; plain bilinear elements, whose
/// bending comes with parasitic shear, are markedly too stiff on such a mesh. Beam truth with shear: δ = PL³/(3EI)·(1 + 3EI/(κGAL²)),
/// κ = 5/6; the 2 % tolerance covers the two-dimensional end effects at the clamp and the
/// load, of order (depth/length)² = 1 %.
#[test]
fn in_plane_bending_does_not_lock() {
    let (nx, ny, c) = (20, 2, 0.1);
    let mesh = Shells::grid(nx, ny, 1.0, c, |_, _| false);
    let p = ShellProps { nu: 0.0, ..steel(0.01) };
    let (k, _) = mesh.assemble(&p);
    let mut prescribed = vec![None; mesh.ndof()];
    let mut f = vec![0.0; mesh.ndof()];
    for (i, &[x, y, _]) in mesh.nodes.iter().enumerate() {
        if x == 0.0 {
            (0..6).for_each(|d| prescribed[6 * i + d] = Some(0.0));
        }
        if (x - 1.0).abs() < 1e-12 {
            let end = y == 0.0 || (y - c).abs() < 1e-12;
            f[6 * i + 1] = if end { 0.5 } else { 1.0 } / ny as f64;
        }
    }
    let u = solve(&k, &prescribed, &f);
    let tip: f64 = u.iter().zip(&f).map(|(a, b)| a * b).sum();
    let ei = p.e * p.thickness * c.powi(3) / 12.0;
    let g = p.e / (2.0 * (1.0 + p.nu));
    let beam = 1.0 / (3.0 * ei) * (1.0 + 3.0 * ei / (5.0 / 6.0 * g * p.thickness * c));
    println!("in-plane tip: δ/δ_beam − 1 = {:+.3e}", tip / beam - 1.0);
    assert!((tip / beam - 1.0).abs() < 0.02);
}

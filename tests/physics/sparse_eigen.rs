//! The sparse shift-invert block Lanczos solver (`fem::sparse_eigen`) against exact beam
//! frequencies, the skyline subspace iteration (`fem::eigen::lowest`) and a dense solve; its
//! rigid-mode handling and its diagnosis of a mechanism.
//!
//! Exact values: Euler–Bernoulli beam roots βL of cos βL cosh βL = −1 (clamped–free) and
//! = +1 (free–free) (Blevins, *Formulas for Natural Frequency and Mode Shape*, 1979,
//! Table 8-1, to 16 digits), f = (βL)²/(2πL²)·√(EI/ρA).

use mbdc::fem::eigen::{self, EigenError};
use mbdc::fem::sparse_eigen::{lowest_sparse, sym_from_triplets, ShiftedFactor, SymMatrix, TripletError};
use mbdc::fem::{element_axes, Element, Mesh, SectionProps, Triplets};
use nalgebra::DMatrix;

const L: f64 = 10.0;
const CLAMPED_BETA_L: [f64; 6] =
    [1.875104068711961, 4.694091132974175, 7.854757438237613, 10.99554073487547, 14.13716839104647, 17.27875953208824];
const FREE_BETA_L: [f64; 4] = [4.730040744862704, 7.853204624095838, 10.99560783800167, 14.13716549125746];

/// Case 3a of the peers: E = 70 GPa, A = 4e-4 m², I = 2e-7 m⁴, ρ = 2700 kg/m³ (EI = 1.4e4
/// N·m², ρA = 1.08 kg/m); torsion GJ with G = E/2.6, J = 4e-7 m⁴ and its inertia ρJ.
fn section() -> SectionProps {
    let (e, a, i, rho, j) = (70e9, 4e-4, 2e-7, 2700.0, 4e-7);
    SectionProps { ea: e * a, ei_y: e * i, ei_z: e * i, gj: e / 2.6 * j, ga: None, mass: rho * a, inertia: [rho * j, 0.0, 0.0] }
}

/// Exact frequency \[Hz\] of root βL.
fn hz(beta_l: f64) -> f64 {
    let s = section();
    beta_l * beta_l / (2.0 * std::f64::consts::PI * L * L) * (s.ei_z / s.mass).sqrt()
}

fn to_hz(lambda: f64) -> f64 {
    lambda.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
}

/// K, M triplets restricted to the DOFs not in `fixed`, and the size.
fn restrict(kt: &Triplets, mt: &Triplets, ndof: usize, fixed: &[usize]) -> (Triplets, Triplets, usize, Vec<Option<usize>>) {
    let mut map = vec![None; ndof];
    let mut n = 0;
    for (g, slot) in map.iter_mut().enumerate() {
        if !fixed.contains(&g) {
            *slot = Some(n);
            n += 1;
        }
    }
    let keep = |t: &Triplets| t.iter().filter_map(|&(i, j, v)| Some((map[i]?, map[j]?, v))).collect::<Triplets>();
    (keep(kt), keep(mt), n, map)
}

fn sparse(t: &Triplets, n: usize) -> SymMatrix {
    sym_from_triplets(n, t).expect("valid triplets")
}

/// A planar cantilever of `elements` equal elements, clamped at x = 0 (u, v, θ of node 0).
fn cantilever(elements: usize) -> (Triplets, Triplets, usize, Vec<Option<usize>>) {
    let mesh = Mesh::straight(true, [0.0; 3], [L, 0.0, 0.0], elements, section(), [0.0, 0.0, 1.0]);
    let (kt, mt) = mesh.assemble();
    restrict(&kt, &mt, mesh.ndof(), &[0, 1, 2])
}

/// ‖Kx − λMx‖ / ‖Kx‖ from the triplets (independent of the solver's own check), and the
/// round-off of evaluating it on the same scale, γ‖|K||x| + |λ||M||x|‖ / ‖Kx‖ with γ = mε/(1 − mε),
/// m = 64 (more than the entries of a row plus two; Higham, *Accuracy and Stability of
/// Numerical Algorithms*, 2002, §3.5): on a fine beam mesh Kx is a difference of terms
/// λ_max/λ times larger than itself, and no residual below that can be seen.
fn residual(kt: &Triplets, mt: &Triplets, x: &[f64], lambda: f64) -> (f64, f64) {
    let n = x.len();
    let (mut kx, mut mx, mut abs) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for &(i, j, v) in kt {
        kx[i] += v * x[j];
        abs[i] += (v * x[j]).abs();
    }
    for &(i, j, v) in mt {
        mx[i] += v * x[j];
        abs[i] += (lambda * v * x[j]).abs();
    }
    let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
    let r: Vec<f64> = kx.iter().zip(&mx).map(|(a, b)| a - lambda * b).collect();
    let gamma = 64.0 * f64::EPSILON / (1.0 - 64.0 * f64::EPSILON);
    (norm(&r) / norm(&kx), gamma * norm(&abs) / norm(&kx))
}

/// The residual is below `tol` or below what round-off lets one see.
fn assert_converged(kt: &Triplets, mt: &Triplets, x: &[f64], lambda: f64, tol: f64, what: &str) {
    let (r, floor) = residual(kt, mt, x, lambda);
    assert!(r < tol || r <= floor, "{what}: residual {r:e}, round-off floor {floor:e}");
}

/// ε Σ|Kᵢⱼ||xᵢ||xⱼ| for an M-normalised x: how far λ moves when every entry of K is rounded
/// once (a first-order perturbation xᵀδKx), the accuracy to which the eigenvalue of the
/// stored K is defined at all.
fn representation_bound(kt: &Triplets, x: &[f64]) -> f64 {
    f64::EPSILON * kt.iter().map(|&(i, j, v)| (v * x[i] * x[j]).abs()).sum::<f64>()
}

/// xᵢᵀ M xⱼ = δᵢⱼ for the returned vectors (to 1e-10: M-orthonormalised in the solver's final
/// Rayleigh–Ritz step, so round-off of M-products is all that is left).
fn assert_m_orthonormal(mt: &Triplets, vectors: &[Vec<f64>]) {
    for (a, xa) in vectors.iter().enumerate() {
        let mut mx = vec![0.0; xa.len()];
        for &(i, j, v) in mt {
            mx[i] += v * xa[j];
        }
        for (b, xb) in vectors.iter().enumerate() {
            let d: f64 = mx.iter().zip(xb).map(|(p, q)| p * q).sum();
            let want = if a == b { 1.0 } else { 0.0 };
            assert!((d - want).abs() < 1e-10, "x{a}ᵀ M x{b} = {d}");
        }
    }
}

/// 100 planar elements: the first 6 frequencies against the exact roots, and the same
/// eigenvalues as the skyline subspace iteration on the same matrices.
///
/// Tolerances: the Hermite element's eigenvalue error grows like (βh)⁴ — 1e-9 on f₁ and
/// 1.2e-6 on f₆ at h = L/100 (tests/physics/beams.rs measures the order) — so 2e-6 on the
/// frequencies; both solvers compute the same discrete eigenvalues, to 1e-9 or within the
/// round-off of the stored K (see `cantilever_1000_elements`).
#[test]
fn cantilever_100_elements() {
    let (kt, mt, n, _) = cantilever(100);
    let (k, m) = (sparse(&kt, n), sparse(&mt, n));
    let eig = lowest_sparse(&k, &m, 6, Some(0.0), &[], 1e-10).expect("cantilever modes");
    for (i, &beta) in CLAMPED_BETA_L.iter().enumerate() {
        let (f, exact) = (to_hz(eig.values[i]), hz(beta));
        assert!((f - exact).abs() < 2e-6 * exact, "mode {}: {f} Hz vs {exact} Hz", i + 1);
        assert_converged(&kt, &mt, &eig.vectors[i], eig.values[i], 1e-9, &format!("mode {}", i + 1));
    }
    assert_m_orthonormal(&mt, &eig.vectors);
    let (ks, ms) = (
        mbdc::fem::restrict(&kt, &(0..n).map(Some).collect::<Vec<_>>(), n),
        mbdc::fem::restrict(&mt, &(0..n).map(Some).collect::<Vec<_>>(), n),
    );
    let sky = eigen::lowest(&ks, &ms, 6, 0.0, &[], 1e-12).expect("skyline modes");
    // 1e-9, or within the round-off of the stored K (see `cantilever_1000_elements`): f₁ is
    // at 1.9e-9 here, with a bound of 9e-7.
    for i in 0..6 {
        let diff = (eig.values[i] - sky.values[i]).abs();
        let bound = representation_bound(&kt, &eig.vectors[i]);
        assert!(
            diff < 1e-9 * sky.values[i] || diff < bound,
            "mode {}: {} vs skyline {} (bound {bound:e})",
            i + 1,
            eig.values[i],
            sky.values[i]
        );
    }
}

/// 1000 planar elements (3000 DOFs, λ_max/λ₁ ≈ 10¹⁴): shift-invert keeps the lowest modes
/// the dominant ones of (K − σM)⁻¹M. The discretisation error is below 1e-12 here ((βh)⁴/720
/// at h = L/1000), so what limits the agreement with the exact roots is round-off: rounding
/// every entry of K once moves λ by up to ε Σ|Kᵢⱼ||xᵢ||xⱼ| (3e-5 relative on λ₁ here, far
/// less on the higher modes), and the Cholesky factorisation's backward error is of that
/// kind too; both solvers must lie within it of the exact value (the skyline one within
/// twice it of this one).
#[test]
fn cantilever_1000_elements() {
    let (kt, mt, n, _) = cantilever(1000);
    let (k, m) = (sparse(&kt, n), sparse(&mt, n));
    let eig = lowest_sparse(&k, &m, 6, Some(0.0), &[], 1e-10).expect("cantilever modes");
    let id: Vec<Option<usize>> = (0..n).map(Some).collect();
    let sky = eigen::lowest(&mbdc::fem::restrict(&kt, &id, n), &mbdc::fem::restrict(&mt, &id, n), 6, 0.0, &[], 1e-12).expect("skyline");
    for (i, &beta) in CLAMPED_BETA_L.iter().enumerate() {
        let (lambda, x) = (eig.values[i], &eig.vectors[i]);
        let exact = (2.0 * std::f64::consts::PI * hz(beta)).powi(2);
        let bound = representation_bound(&kt, x);
        eprintln!(
            "mode {}: λ {lambda}, exact {exact} ({:.1e}); skyline {:.1e}; bound {:.1e}",
            i + 1,
            (lambda - exact) / exact,
            (lambda - sky.values[i]) / exact,
            bound / exact
        );
        assert!((lambda - exact).abs() < bound, "mode {}: {lambda} vs exact {exact} (bound {bound:e})", i + 1);
        assert!((lambda - sky.values[i]).abs() < 2.0 * bound, "mode {}: {lambda} vs skyline {} (bound {bound:e})", i + 1, sky.values[i]);
        assert_converged(&kt, &mt, x, lambda, 1e-9, &format!("mode {}", i + 1));
    }
    assert_m_orthonormal(&mt, &eig.vectors);
}

/// A mesh on a grid of nx × ny × nz nodes (spacing 1 m, z fastest), a beam3d element on
/// every grid edge along x, y and z (the peers' case 3b at any size).
fn frame(nx: usize, ny: usize, nz: usize) -> Mesh {
    let id = |x: usize, y: usize, z: usize| (x * ny + y) * nz + z;
    let mut nodes = Vec::new();
    for x in 0..nx {
        for y in 0..ny {
            for z in 0..nz {
                nodes.push([x as f64, y as f64, z as f64]);
            }
        }
    }
    let dirs = [([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]), ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0]), ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0])];
    let mut elements = Vec::new();
    for (axis, (dir, normal)) in dirs.iter().enumerate() {
        let axes = element_axes(*dir, *normal, 0.0);
        for x in 0..nx {
            for y in 0..ny {
                for z in 0..nz {
                    let to = [(x + 1, y, z), (x, y + 1, z), (x, y, z + 1)][axis];
                    if to.0 < nx && to.1 < ny && to.2 < nz {
                        let nodes = [id(x, y, z), id(to.0, to.1, to.2)];
                        elements.push(Element {
                            nodes,
                            section: section(),
                            axes,
                            region: None,
                            elastic_offset: [0.0; 2],
                            mass_offset: [0.0; 2],
                        });
                    }
                }
            }
        }
    }
    Mesh { planar: false, nodes, elements, ..Mesh::default() }
}

/// The lowest `count` eigenvalues of the dense pencil (Cholesky of M, symmetric eigen of
/// L⁻¹KL⁻ᵀ; nalgebra) and the largest, for the dense solve's own round-off bound.
fn dense_eigenvalues(kt: &Triplets, mt: &Triplets, n: usize) -> Vec<f64> {
    let mut k = DMatrix::<f64>::zeros(n, n);
    let mut m = DMatrix::<f64>::zeros(n, n);
    for &(i, j, v) in kt {
        k[(i, j)] += v;
    }
    for &(i, j, v) in mt {
        m[(i, j)] += v;
    }
    let l = m.cholesky().expect("M positive definite").l();
    let linv = l.try_inverse().expect("invertible");
    let c = &linv * k * linv.transpose();
    let mut values: Vec<f64> = ((&c + c.transpose()) * 0.5).symmetric_eigenvalues().iter().copied().collect();
    values.sort_by(f64::total_cmp);
    values
}

/// The peers' frame at 4 × 3 × 15 nodes (1008 free DOFs): bending about x and y and torsion
/// come in close triplets. Every pair has residual < 1e-9 against K and M, the vectors are
/// M-orthonormal, and the 20 eigenvalues are the dense solve's lowest 20 — none skipped, none
/// doubled — within the dense solve's round-off, ε·λ_max (the Cholesky reduction's backward
/// error, Golub & Van Loan §8.7), times 100 for the accumulation over n.
#[test]
fn frame_finds_every_mode_of_the_dense_solve() {
    let mesh = frame(4, 3, 15);
    let (kt, mt) = mesh.assemble();
    let fixed: Vec<usize> =
        (0..mesh.nodes.len()).filter(|&i| mesh.nodes[i][2] == 0.0).flat_map(|i| (0..6).map(move |c| 6 * i + c)).collect();
    let (kt, mt, n, _) = restrict(&kt, &mt, mesh.ndof(), &fixed);
    assert_eq!(n, 6 * 4 * 3 * 14);
    let eig = lowest_sparse(&sparse(&kt, n), &sparse(&mt, n), 20, None, &[], 1e-10).expect("frame modes");
    let dense = dense_eigenvalues(&kt, &mt, n);
    let bound = 100.0 * f64::EPSILON * dense[n - 1];
    assert_eq!(eig.values.len(), 20);
    for (i, &d) in dense.iter().enumerate().take(20) {
        assert!((eig.values[i] - d).abs() < bound, "mode {}: {} vs dense {d} (bound {bound:e})", i + 1, eig.values[i]);
        let (r, _) = residual(&kt, &mt, &eig.vectors[i], eig.values[i]);
        assert!(r < 1e-9, "mode {}: residual {r:e}", i + 1);
    }
    // Close triplets: the first three frequencies within 25 % of each other, as in the
    // full-size frame (0.465, 0.518, 0.571 Hz).
    assert!(eig.values[2] < 1.25f64.powi(2) * eig.values[0], "{:?}", &eig.values[..3]);
    assert_m_orthonormal(&mt, &eig.vectors);
}

/// A spatial free–free beam (100 elements): with its 6 rigid modes deflated the first 8
/// frequencies are the free–free roots in pairs (equal stiffness in both planes; torsion at
/// 158 Hz and axial at 255 Hz lie above the 4th pair's 36 Hz). Without deflation and with
/// the shift left to the solver, 6 eigenvalues ≈ 0 come first, then the same 8 (residual
/// tolerance 1e-6 there, see below).
/// Tolerance on f: the discretisation error, (βh)⁴/720 ≈ 5e-7 on λ at the 4th root.
#[test]
fn free_free_beam_rigid_modes_deflated_or_found() {
    let mesh = Mesh::straight(false, [0.0; 3], [L, 0.0, 0.0], 100, section(), [0.0, 0.0, 1.0]);
    let (kt, mt) = mesh.assemble();
    let n = mesh.ndof();
    let (k, m) = (sparse(&kt, n), sparse(&mt, n));
    let deflated = lowest_sparse(&k, &m, 8, None, &mesh.rigid_modes(), 1e-10).expect("elastic modes");
    for (i, &beta) in FREE_BETA_L.iter().enumerate() {
        for p in 0..2 {
            let (f, exact) = (to_hz(deflated.values[2 * i + p]), hz(beta));
            assert!((f - exact).abs() < 1e-6 * exact, "pair {} ({p}): {f} vs {exact}", i + 1);
            assert_converged(&kt, &mt, &deflated.vectors[2 * i + p], deflated.values[2 * i + p], 1e-9, "free-free");
        }
    }
    // Without deflation the residual tolerance is 1e-6: the solves at σ < 0 are accurate to
    // ε λ̂/|σ| only on the rigid modes, and 1e-10 is not reached on them (a known limit).
    let all = lowest_sparse(&k, &m, 14, None, &[], 1e-6).expect("rigid and elastic modes");
    let first = deflated.values[0];
    for i in 0..6 {
        assert!(all.values[i].abs() < 1e-8 * first, "rigid mode {}: λ = {}", i + 1, all.values[i]);
    }
    for i in 0..8 {
        let rel = (all.values[6 + i] - deflated.values[i]).abs() / deflated.values[i];
        assert!(rel < 1e-9, "mode {}: {} vs deflated {} ({rel:e})", i + 7, all.values[6 + i], deflated.values[i]);
    }
}

/// A cantilever without torsional stiffness (GJ = 0) is a mechanism: with σ = 0 the
/// factorisation meets a zero pivot, which is `NotPositive`, at a torsion DOF (θx: the 4th
/// of a node's 6).
#[test]
fn mechanism_is_not_positive() {
    let s = SectionProps { gj: 0.0, ..section() };
    let mesh = Mesh::straight(false, [0.0; 3], [L, 0.0, 0.0], 20, s, [0.0, 0.0, 1.0]);
    let (kt, mt) = mesh.assemble();
    let (kt, mt, n, _) = restrict(&kt, &mt, mesh.ndof(), &[0, 1, 2, 3, 4, 5]);
    let (k, m) = (sparse(&kt, n), sparse(&mt, n));
    assert_eq!(lowest_sparse(&k, &m, 4, Some(0.0), &[], 1e-10).unwrap_err(), EigenError::NotPositive);
    let dof = ShiftedFactor::new(&k, &m, 0.0).err().expect("not definite").dof;
    assert_eq!(dof % 6, 3, "torsion DOF, got {dof}");
}

/// Bad input is an error, never a panic or NaN.
#[test]
fn bad_input_is_an_error() {
    assert_eq!(sym_from_triplets(2, &[(0, 0, 1.0), (2, 0, 1.0)]).unwrap_err(), TripletError::OutOfRange { entry: 1, row: 2, col: 0, n: 2 });
    assert_eq!(sym_from_triplets(2, &[(1, 0, f64::NAN)]).unwrap_err(), TripletError::NotFinite { entry: 0, row: 1, col: 0 });
    let k = sparse(&vec![(0, 0, 2.0), (1, 1, 3.0)], 2);
    let m3 = sparse(&vec![(0, 0, 1.0), (1, 1, 1.0), (2, 2, 1.0)], 3);
    assert_eq!(lowest_sparse(&k, &m3, 1, None, &[], 1e-10).unwrap_err(), EigenError::NotConverged { iterations: 0 });
    let m = sparse(&vec![(0, 0, 1.0), (1, 1, 1.0)], 2);
    assert_eq!(lowest_sparse(&k, &m, 1, None, &[vec![1.0]], 1e-10).unwrap_err(), EigenError::NotConverged { iterations: 0 });
    assert_eq!(lowest_sparse(&k, &m, 1, Some(f64::NAN), &[], 1e-10).unwrap_err(), EigenError::NotConverged { iterations: 0 });
    // A tiny problem is solved exactly: λ = 2, 3.
    let eig = lowest_sparse(&k, &m, 2, None, &[], 1e-12).expect("2 × 2");
    assert!((eig.values[0] - 2.0).abs() < 1e-14 && (eig.values[1] - 3.0).abs() < 1e-14, "{:?}", eig.values);
}

//! Element checks (rigid motions, rank, mass points, degenerate input) and the small meshes
//! of the patch, plate and strip tests (`meshes`).

use super::*;
use nalgebra::DMatrix;

mod meshes;

pub(super) fn steel(h: f64) -> ShellProps {
    ShellProps { thickness: h, e: 210e9, nu: 0.3, rho: 7850.0, nsm: 0.0 }
}

/// Rotation matrix of angle `a` about the unit axis `u` (Rodrigues).
pub(super) fn rotation(u: [f64; 3], a: f64) -> [[f64; 3]; 3] {
    let n = norm(&u);
    let u = u.map(|c| c / n);
    let (s, c) = a.sin_cos();
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = (1.0 - c) * u[i] * u[j] + if i == j { c } else { 0.0 };
        }
    }
    r[0][1] -= s * u[2];
    r[0][2] += s * u[1];
    r[1][0] += s * u[2];
    r[1][2] -= s * u[0];
    r[2][0] -= s * u[1];
    r[2][1] += s * u[0];
    r
}

pub(super) fn apply(r: &[[f64; 3]; 3], x: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| dot(&r[i], &x))
}

/// The six rigid motions of nodes `x`: translations, then rotations about the origin.
pub(super) fn rigid(x: &[[f64; 3]]) -> Vec<Vec<f64>> {
    (0..6)
        .map(|m| {
            let mut v = vec![0.0; 6 * x.len()];
            for (i, p) in x.iter().enumerate() {
                if m < 3 {
                    v[6 * i + m] = 1.0;
                } else {
                    let mut th = [0.0; 3];
                    th[m - 3] = 1.0;
                    let u = cross(&th, p);
                    v[6 * i..6 * i + 3].copy_from_slice(&u);
                    v[6 * i + m] = 1.0;
                }
            }
            v
        })
        .collect()
}

/// Eigenvalues (ascending) of K scaled to unit diagonal, D^{-1/2} K D^{-1/2}: mixed units
/// (N/m, N·m/rad) made comparable.
fn scaled_eigenvalues(k: &[f64], nd: usize) -> Vec<f64> {
    let d: Vec<f64> = (0..nd).map(|i| 1.0 / k[i * nd + i].sqrt()).collect();
    let a = DMatrix::from_fn(nd, nd, |i, j| d[i] * k[i * nd + j] * d[j]);
    let mut e: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
    e.sort_by(f64::total_cmp);
    e
}

/// A skewed, slightly warped quadrilateral (warp ≈ 0.01) turned arbitrarily in space.
fn skew_quad() -> [[f64; 3]; 4] {
    let r = rotation([0.3, -0.5, 0.8], 1.1);
    let local = [[0.0, 0.0, 0.004], [1.1, 0.1, -0.004], [1.3, 0.9, 0.004], [0.2, 0.7, -0.004]];
    local.map(|p| {
        let q = apply(&r, p);
        [q[0] + 2.0, q[1] - 1.0, q[2] + 0.5]
    })
}

fn skew_tria() -> [[f64; 3]; 3] {
    let r = rotation([-0.2, 0.9, 0.4], 0.7);
    [[0.0, 0.0, 0.0], [0.8, 0.15, 0.0], [0.3, 0.6, 0.0]].map(|p| {
        let q = apply(&r, p);
        [q[0] + 1.0, q[1] + 0.3, q[2] - 2.0]
    })
}

/// K r = 0 for the rigid motions, K symmetric, exactly six zero eigenvalues.
fn check_rigid(k: &[f64], x: &[[f64; 3]]) {
    let nd = 6 * x.len();
    let kmax = k.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for i in 0..nd {
        for j in 0..nd {
            assert!((k[i * nd + j] - k[j * nd + i]).abs() <= 1e-14 * kmax);
        }
    }
    for r in rigid(x) {
        let rmax = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..nd {
            let f: f64 = (0..nd).map(|j| k[i * nd + j] * r[j]).sum();
            assert!(f.abs() <= 1e-12 * kmax * rmax, "K r = {f} at {i}");
        }
    }
    let e = scaled_eigenvalues(k, nd);
    println!("scaled eigenvalues: {:?}", &e[..8]);
    let top = e[nd - 1];
    assert!(e[..6].iter().all(|v| v.abs() < 1e-11 * top), "six zero eigenvalues: {:?}", &e[..7]);
    // The seventh is an elastic mode: well separated from round-off.
    assert!(e[6] > 1e-7 * top, "spurious zero-energy mode: {:?}", &e[..8]);
}

#[test]
fn rigid_motions_are_strain_free_quad() {
    let x = skew_quad();
    let (k, _) = quad_matrices(&x, &steel(0.01)).unwrap();
    check_rigid(&k, &x);
}

#[test]
fn rigid_motions_are_strain_free_tria() {
    let x = skew_tria();
    let (k, _) = tria_matrices(&x, &steel(0.01)).unwrap();
    check_rigid(&k, &x);
}

/// Σ m NᵀN over the mass points is the translational mass; the total is (ρh + nsm)·A; the
/// rotary part sums to ρh³/12·A·(1 − n nᵀ) per node pair total.
fn check_mass(m: &[f64], points: &[MassPoint], x: &[[f64; 3]], area: f64, p: &ShellProps) {
    let nd = 6 * x.len();
    let mut sum = vec![0.0; nd * nd];
    let mut total = 0.0;
    for mp in points {
        total += mp.mass;
        for i in 0..nd {
            for j in 0..nd {
                sum[i * nd + j] += mp.mass * (0..3).map(|r| mp.interpolation[r * nd + i] * mp.interpolation[r * nd + j]).sum::<f64>();
            }
        }
    }
    let per_area = p.rho * p.thickness + p.nsm;
    assert!((total - per_area * area).abs() < 1e-13 * total, "{total} vs {}", per_area * area);
    let mmax = m.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let translation = |i: usize| i % 6 < 3;
    for i in 0..nd {
        for j in 0..nd {
            if translation(i) && translation(j) {
                assert!((m[i * nd + j] - sum[i * nd + j]).abs() < 1e-14 * mmax);
            } else {
                assert_eq!(sum[i * nd + j], 0.0);
                // No coupling between translations and rotations in the consistent mass.
                if translation(i) != translation(j) {
                    assert_eq!(m[i * nd + j], 0.0);
                }
            }
        }
    }
    // Rotary inertia: Σ over node pairs of the rotation block = ρh³/12·A·(1 − n nᵀ), whose
    // trace is 2ρh³A/12.
    let trace: f64 = (0..x.len())
        .flat_map(|a| (0..x.len()).map(move |b| (a, b)))
        .map(|(a, b)| (3..6).map(|c| m[(6 * a + c) * nd + 6 * b + c]).sum::<f64>())
        .sum();
    let expect = 2.0 * p.rho * p.thickness.powi(3) / 12.0 * area;
    assert!((trace - expect).abs() < 1e-12 * expect, "{trace} vs {expect}");
}

#[test]
fn mass_points_reproduce_the_translational_mass() {
    let p = ShellProps { nsm: 3.5, ..steel(0.01) };
    let x = skew_quad();
    let (_, m) = quad_matrices(&x, &p).unwrap();
    let pts = quad_mass_points(&x, &p).unwrap();
    assert_eq!(pts.len(), 4);
    // Area of the projection on the mean plane: ½|d₁ × d₂|.
    let area = 0.5 * norm(&cross(&sub(&x[2], &x[0]), &sub(&x[3], &x[1])));
    check_mass(&m, &pts, &x, area, &p);
    let x = skew_tria();
    let (_, m) = tria_matrices(&x, &p).unwrap();
    let pts = tria_mass_points(&x, &p).unwrap();
    let area = 0.5 * norm(&cross(&sub(&x[1], &x[0]), &sub(&x[2], &x[0])));
    check_mass(&m, &pts, &x, area, &p);
    // A unit square's consistent mass: ρhA/36·[4 2 1 2; …] (bilinear, exact).
    let sq = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let (_, m) = quad_matrices(&sq, &p).unwrap();
    let mass = p.rho * p.thickness + p.nsm;
    for (j, f) in [4.0, 2.0, 1.0, 2.0].into_iter().enumerate() {
        assert!((m[2 * QUAD_DOFS + 6 * j + 2] - mass * f / 36.0).abs() < 1e-14 * mass);
    }
}

#[test]
fn degenerate_elements_are_errors() {
    let p = steel(0.01);
    let q = |x: [[f64; 3]; 4]| quad_matrices(&x, &p).err();
    let t = |x: [[f64; 3]; 3]| tria_matrices(&x, &p).err();
    let sq = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    assert_eq!(q([sq[0], sq[1], sq[1], sq[3]]), Some(ShellError::CoincidentNodes { a: 1, b: 2 }));
    assert_eq!(q([[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 0.0, 0.0]]), Some(ShellError::ZeroArea));
    // Concave at node 2 (pushed inside), and nodes out of order (a bow tie).
    assert_eq!(q([sq[0], sq[1], [0.3, 0.3, 0.0], sq[3]]), Some(ShellError::NotConvex { node: 2 }));
    assert!(matches!(q([sq[0], sq[2], sq[1], sq[3]]), Some(ShellError::NotConvex { .. } | ShellError::ZeroArea)));
    // Warp: corners ±0.2 off a plane, diagonal √2: ratio 0.2/√2 ≈ 0.14.
    let w = [[0.0, 0.0, 0.2], [1.0, 0.0, -0.2], [1.0, 1.0, 0.2], [0.0, 1.0, -0.2]];
    assert!(matches!(q(w), Some(ShellError::Warped { ratio }) if (ratio - 0.2 / 2f64.sqrt()).abs() < 1e-12));
    assert_eq!(q([sq[0], sq[1], [f64::NAN, 1.0, 0.0], sq[3]]), Some(ShellError::NonFinite { node: 2 }));
    assert_eq!(t([[0.0; 3], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]]), Some(ShellError::ZeroArea));
    assert_eq!(t([[0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]]), Some(ShellError::CoincidentNodes { a: 0, b: 1 }));
    let bad = |p: ShellProps| tria_matrices(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &p).err();
    assert!(matches!(bad(ShellProps { thickness: 0.0, ..p }), Some(ShellError::Property { name: "thickness", .. })));
    assert!(matches!(bad(ShellProps { nu: 0.5, ..p }), Some(ShellError::Property { name: "nu", .. })));
    assert!(matches!(bad(ShellProps { e: f64::INFINITY, ..p }), Some(ShellError::Property { name: "E", .. })));
    assert!(matches!(bad(ShellProps { nsm: -1.0, ..p }), Some(ShellError::Property { name: "nsm", .. })));
    assert_eq!(bad(ShellProps { e: 1e308, thickness: 100.0, ..p }), Some(ShellError::Overflow));
    // A slightly warped quadrilateral is accepted, its matrices finite.
    let (k, m) = quad_matrices(&skew_quad(), &p).unwrap();
    assert!(k.iter().chain(&m).all(|v| v.is_finite()));
}

/// The drilling penalty is the fictitious small stiffness the module documents: on a flat
/// unit square its θz diagonal is between 10⁻⁵ and 10⁻³ of the bending rotational diagonal.
#[test]
fn drilling_stiffness_is_small() {
    let sq = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let (k, _) = quad_matrices(&sq, &steel(0.01)).unwrap();
    let nd = QUAD_DOFS;
    for node in 0..4 {
        let (bend, drill) = (k[(6 * node + 3) * (nd + 1)], k[(6 * node + 5) * (nd + 1)]);
        println!("θz/θx diagonal: {:.2e}", drill / bend);
        assert!(drill / bend > 1e-5 && drill / bend < 1e-3);
    }
}

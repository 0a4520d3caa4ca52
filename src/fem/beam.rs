//! Beam element matrices in element axes: x along the element, y and z the principal axes of
//! the section (Przemieniecki, *Theory of Matrix Structural Analysis*, 1968, §5.6 and §11.3;
//! shear-deformable bending after Friedman & Kosmatka, *An improved two-node Timoshenko beam
//! finite element*, Computers & Structures 47 (1993) 473–481).
//!
//! Degrees of freedom per node, in this order:
//! - planar (`beam2d`): u (axial), v (transverse, element y), θ (about z);
//! - spatial (`beam3d`): u, v, w, θx (torsion), θy, θz.
//!
//! Bending in the x–y plane uses (v, θz) with θz = v′; in the x–z plane (w, θy) with θy = −w′,
//! so its coupling terms change sign. Axial and torsional fields are linear, bending fields
//! cubic (Hermite; with shear, the interdependent interpolation of Friedman & Kosmatka, exact
//! for a uniform Timoshenko beam under end loads).

/// Section properties of one element (SI, element axes). The section's principal axes are the
/// element's y and z; values are those at the element's midpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionProps {
    /// Axial stiffness EA \[N\].
    pub ea: f64,
    /// Bending stiffness about element y (deflection w along z) \[N·m²\].
    pub ei_y: f64,
    /// Bending stiffness about element z (deflection v along y) \[N·m²\].
    pub ei_z: f64,
    /// Torsional stiffness GJ \[N·m²\].
    pub gj: f64,
    /// Shear stiffnesses κGA along y and z \[N\]; `None`: Euler–Bernoulli (no shear strain).
    pub ga: Option<[f64; 2]>,
    /// Mass per length ρA \[kg/m\].
    pub mass: f64,
    /// Mass moments of inertia per length of the section \[kg·m\]: about x (polar, torsion),
    /// about y and about z (rotary inertia of bending; used by the shear-deformable element).
    pub inertia: [f64; 3],
}

/// A 4×4 bending block on (deflection, rotation, deflection, rotation) with θ = +deflection′.
type Block4 = [[f64; 4]; 4];

/// Bending stiffness of a Hermite (or shear-deformable) element: EI/((1+Φ)L³)·[…].
pub fn bending_stiffness(ei: f64, l: f64, phi: f64) -> Block4 {
    let c = ei / ((1.0 + phi) * l * l * l);
    let (a, b) = ((4.0 + phi) * l * l, (2.0 - phi) * l * l);
    let m = [[12.0, 6.0 * l, -12.0, 6.0 * l], [6.0 * l, a, -6.0 * l, b], [-12.0, -6.0 * l, 12.0, -6.0 * l], [6.0 * l, b, -6.0 * l, a]];
    m.map(|r| r.map(|x| c * x))
}

/// Consistent bending mass: translational ρA and rotary ρI parts (Friedman & Kosmatka 1993,
/// eqs 24–25; Φ = 0 gives the classical Hermite matrix ρAL/420·[156, 22L, 54, −13L; …] and
/// the Rayleigh rotary matrix ρI/(30L)·[36, 3L, −36, 3L; …]).
pub fn bending_mass(rho_a: f64, rho_i: f64, l: f64, phi: f64) -> Block4 {
    let p = phi;
    let d = (1.0 + p) * (1.0 + p);
    let ct = rho_a * l / (210.0 * d);
    let a11 = 70.0 * p * p + 147.0 * p + 78.0;
    let a12 = (35.0 * p * p + 77.0 * p + 44.0) * l / 4.0;
    let a13 = 35.0 * p * p + 63.0 * p + 27.0;
    let a14 = -(35.0 * p * p + 63.0 * p + 26.0) * l / 4.0;
    let a22 = (7.0 * p * p + 14.0 * p + 8.0) * l * l / 4.0;
    let a24 = -(7.0 * p * p + 14.0 * p + 6.0) * l * l / 4.0;
    let t = [[a11, a12, a13, a14], [a12, a22, -a14, a24], [a13, -a14, a11, -a12], [a14, a24, -a12, a22]];
    let cr = rho_i / (30.0 * d * l);
    let b12 = -(15.0 * p - 3.0) * l;
    let b22 = (10.0 * p * p + 5.0 * p + 4.0) * l * l;
    let b24 = (5.0 * p * p - 5.0 * p - 1.0) * l * l;
    let r = [[36.0, b12, -36.0, b12], [b12, b22, -b12, b24], [-36.0, -b12, 36.0, -b12], [b12, b24, -b12, b22]];
    let mut m = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            m[i][j] = ct * t[i][j] + cr * r[i][j];
        }
    }
    m
}

/// Geometric stiffness of bending under a tensile axial force N \[N\] (Przemieniecki §15.3,
/// cubic shape functions): N/(30L)·[36, 3L, −36, 3L; 3L, 4L², −3L, −L²; …].
pub fn bending_geometric(n: f64, l: f64) -> Block4 {
    let c = n / (30.0 * l);
    let m = [
        [36.0, 3.0 * l, -36.0, 3.0 * l],
        [3.0 * l, 4.0 * l * l, -3.0 * l, -l * l],
        [-36.0, -3.0 * l, 36.0, -3.0 * l],
        [3.0 * l, -l * l, -3.0 * l, 4.0 * l * l],
    ];
    m.map(|r| r.map(|x| c * x))
}

fn shear_factor(ei: f64, ga: Option<f64>, l: f64) -> f64 {
    match ga {
        Some(ga) if ga > 0.0 => 12.0 * ei / (ga * l * l),
        _ => 0.0,
    }
}

/// Element matrices (stiffness, mass) in element axes, `n`×`n` row-major with n = 6 (planar)
/// or 12 (spatial).
pub fn element_matrices(s: &SectionProps, l: f64, planar: bool) -> (Vec<f64>, Vec<f64>) {
    let nd = if planar { 6 } else { 12 };
    let per = nd / 2;
    let mut k = vec![0.0; nd * nd];
    let mut m = vec![0.0; nd * nd];
    let add = |mat: &mut Vec<f64>, idx: &[usize], blk: &[[f64; 4]; 4], sign: &[f64; 4]| {
        for a in 0..idx.len() {
            for b in 0..idx.len() {
                mat[idx[a] * nd + idx[b]] += sign[a] * sign[b] * blk[a][b];
            }
        }
    };
    // Axial (and torsion): linear fields.
    let bar_k = |c: f64| [[c, -c], [-c, c]];
    let bar_m = |c: f64| [[c / 3.0, c / 6.0], [c / 6.0, c / 3.0]];
    let add2 = |k: &mut Vec<f64>, m: &mut Vec<f64>, d: usize, kc: f64, mc: f64| {
        let (kb, mb) = (bar_k(kc), bar_m(mc));
        let idx = [d, d + per];
        for a in 0..2 {
            for b in 0..2 {
                k[idx[a] * nd + idx[b]] += kb[a][b];
                m[idx[a] * nd + idx[b]] += mb[a][b];
            }
        }
    };
    add2(&mut k, &mut m, 0, s.ea / l, s.mass * l);
    let plus = [1.0; 4];
    let flip = [1.0, -1.0, 1.0, -1.0];
    if planar {
        let phi = shear_factor(s.ei_z, s.ga.map(|g| g[0]), l);
        let idx = [1, 2, 4, 5];
        add(&mut k, &idx, &bending_stiffness(s.ei_z, l, phi), &plus);
        add(&mut m, &idx, &bending_mass(s.mass, if phi > 0.0 { s.inertia[2] } else { 0.0 }, l, phi), &plus);
    } else {
        add2(&mut k, &mut m, 3, s.gj / l, s.inertia[0] * l);
        // x–y plane: (v, θz).
        let phi = shear_factor(s.ei_z, s.ga.map(|g| g[0]), l);
        let idx = [1, 5, 7, 11];
        add(&mut k, &idx, &bending_stiffness(s.ei_z, l, phi), &plus);
        add(&mut m, &idx, &bending_mass(s.mass, if phi > 0.0 { s.inertia[2] } else { 0.0 }, l, phi), &plus);
        // x–z plane: (w, θy), θy = −w′.
        let phi = shear_factor(s.ei_y, s.ga.map(|g| g[1]), l);
        let idx = [2, 4, 8, 10];
        add(&mut k, &idx, &bending_stiffness(s.ei_y, l, phi), &flip);
        add(&mut m, &idx, &bending_mass(s.mass, if phi > 0.0 { s.inertia[1] } else { 0.0 }, l, phi), &flip);
    }
    (k, m)
}

/// Geometric stiffness in element axes for an axial force N (tension positive).
pub fn element_geometric(n: f64, l: f64, planar: bool) -> Vec<f64> {
    let nd = if planar { 6 } else { 12 };
    let mut k = vec![0.0; nd * nd];
    let g = bending_geometric(n, l);
    let planes: &[([usize; 4], [f64; 4])] =
        if planar { &[([1, 2, 4, 5], [1.0; 4])] } else { &[([1, 5, 7, 11], [1.0; 4]), ([2, 4, 8, 10], [1.0, -1.0, 1.0, -1.0])] };
    for (idx, sign) in planes {
        for a in 0..4 {
            for b in 0..4 {
                k[idx[a] * nd + idx[b]] += sign[a] * sign[b] * g[a][b];
            }
        }
    }
    k
}

/// Strain energy ½ dᵀ K d of an element in element axes, written from the strains at Gauss
/// points rather than from K: for a smooth deformation K d is a difference of large terms and
/// loses digits like L⁻⁴ with refinement, while the curvature loses them only like L⁻².
/// (The Rayleigh quotients of the lowest modes of fine meshes are computed with this.)
pub fn strain_energy(s: &SectionProps, l: f64, planar: bool, d: &[f64]) -> f64 {
    let per = if planar { 3 } else { 6 };
    let axial = s.ea / l * (d[per] - d[0]).powi(2);
    let mut e = axial;
    let bend = |ei: f64, ga: Option<f64>, w1: f64, t1: f64, w2: f64, t2: f64| -> f64 {
        let phi = shear_factor(ei, ga, l);
        if phi > 0.0 {
            // Shear-deformable: energy from the element stiffness (no cancellation issue at
            // the element sizes where shear matters).
            let k = bending_stiffness(ei, l, phi);
            let x = [w1, t1, w2, t2];
            let mut s = 0.0;
            for a in 0..4 {
                for b in 0..4 {
                    s += x[a] * k[a][b] * x[b];
                }
            }
            return s;
        }
        // Curvature w″(ξ) of the cubic, ξ ∈ [0, 1]: exact energy by 2-point Gauss (w″ linear).
        let g = 0.5 / 3f64.sqrt();
        let mut s = 0.0;
        for xi in [0.5 - g, 0.5 + g] {
            let c = ((12.0 * xi - 6.0) * (w1 - w2) + (6.0 * xi - 4.0) * l * t1 + (6.0 * xi - 2.0) * l * t2) / (l * l);
            s += 0.5 * ei * c * c * l;
        }
        s
    };
    if planar {
        e += bend(s.ei_z, s.ga.map(|g| g[0]), d[1], d[2], d[4], d[5]);
    } else {
        e += s.gj / l * (d[9] - d[3]).powi(2);
        e += bend(s.ei_z, s.ga.map(|g| g[0]), d[1], d[5], d[7], d[11]);
        e += bend(s.ei_y, s.ga.map(|g| g[1]), d[2], -d[4], d[8], -d[10]);
    }
    0.5 * e
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section() -> SectionProps {
        SectionProps { ea: 2.0e7, ei_y: 3.0e4, ei_z: 1.4e4, gj: 5.0e3, ga: None, mass: 1.2, inertia: [0.01, 0.0, 0.0] }
    }

    /// The Gauss-point strain energy equals ½ dᵀ K d (same element, arbitrary d).
    #[test]
    fn strain_energy_matches_stiffness() {
        for planar in [true, false] {
            let s = section();
            let l = 0.7;
            let (k, _) = element_matrices(&s, l, planar);
            let nd = if planar { 6 } else { 12 };
            let d: Vec<f64> = (0..nd).map(|i| ((i * 7 + 3) % 5) as f64 * 0.1 - 0.2).collect();
            let mut e = 0.0;
            for i in 0..nd {
                for j in 0..nd {
                    e += 0.5 * d[i] * k[i * nd + j] * d[j];
                }
            }
            assert!((strain_energy(&s, l, planar, &d) - e).abs() < 1e-9 * e.abs(), "planar {planar}");
        }
    }

    /// Rigid motions carry no strain energy and the mass matrix gives the element's mass.
    #[test]
    fn rigid_motions() {
        let s = section();
        let l = 2.0;
        let (k, m) = element_matrices(&s, l, false);
        // Rotation about z by a small angle: v = θ x, θz = θ.
        let mut d = [0.0; 12];
        d[5] = 1.0;
        d[11] = 1.0;
        d[7] = l;
        let kd: f64 = (0..12).map(|i| (0..12).map(|j| k[i * 12 + j] * d[j]).sum::<f64>().abs()).sum();
        assert!(kd < 1e-9);
        // Translation along y: kinetic mass = ρA L.
        let mut t = [0.0; 12];
        t[1] = 1.0;
        t[7] = 1.0;
        let mass: f64 = (0..12).map(|i| (0..12).map(|j| t[i] * m[i * 12 + j] * t[j]).sum::<f64>()).sum();
        assert!((mass - s.mass * l).abs() < 1e-12);
    }

    /// Rigid rotation about node 1 of a shear-deformable element (v = θx, rotation θ):
    /// kinetic mass ρA L³/3 + ρI L, the exact values of the interdependent interpolation,
    /// which reproduces rigid motions exactly.
    #[test]
    fn shear_deformable_mass_of_a_rigid_rotation() {
        let s = SectionProps { ga: Some([3.0e5, 3.0e5]), inertia: [0.0, 0.02, 0.03], ..section() };
        let l = 1.5;
        let (k, m) = element_matrices(&s, l, true);
        let d = [0.0, 0.0, 1.0, 0.0, l, 1.0];
        let quad = |a: &[f64]| (0..6).map(|i| (0..6).map(|j| d[i] * a[i * 6 + j] * d[j]).sum::<f64>()).sum::<f64>();
        assert!(quad(&k).abs() < 1e-9, "no strain in a rigid rotation");
        let exact = s.mass * l.powi(3) / 3.0 + s.inertia[2] * l;
        assert!((quad(&m) - exact).abs() < 1e-12 * exact, "{} vs {exact}", quad(&m));
    }
}

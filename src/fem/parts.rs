//! The parts of a general finite-element mesh besides beams: rods, scalar springs, shells,
//! rigid and interpolation elements (multi-point constraints), single-point constraints,
//! displacement axes and named node sets. Plain data in the body frame, SI units; node
//! indices are positions in [`super::Mesh::nodes`], DOF components 0..6 are
//! ux, uy, uz, θx, θy, θz in the node's displacement axes (the body axes unless the node has
//! its own, see [`super::Mesh::dof_axes`]).

/// A set of a node's six DOF components (bit k: component k), as NASTRAN's component codes
/// (`123456` = all).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Dofs(pub u8);

impl Dofs {
    pub const ALL: Dofs = Dofs(0b11_1111);
    pub const TRANSLATIONS: Dofs = Dofs(0b00_0111);
    pub fn has(self, c: usize) -> bool {
        self.0 & (1 << c) != 0
    }
    pub fn iter(self) -> impl Iterator<Item = usize> {
        (0..6).filter(move |&c| self.has(c))
    }
    /// From NASTRAN's component digits (`"123"`, `"456"`, `"0"` = none); None for a bad digit.
    pub fn from_digits(s: &str) -> Option<Dofs> {
        let mut bits = 0u8;
        for ch in s.chars() {
            match ch {
                '0' => {}
                '1'..='6' => bits |= 1 << (ch as u8 - b'1'),
                _ => return None,
            }
        }
        Some(Dofs(bits))
    }
}

/// A two-node rod (truss) element: axial force and torsion only (NASTRAN CROD/CONROD).
/// Consistent mass with linear interpolation of the three translations.
#[derive(Clone, Debug, PartialEq)]
pub struct Rod {
    pub nodes: [usize; 2],
    /// Axial stiffness EA \[N\].
    pub ea: f64,
    /// Torsional stiffness GJ \[N·m²\] (0: no torsion).
    pub gj: f64,
    /// Mass per length \[kg/m\] (structural plus non-structural).
    pub mass: f64,
    pub region: Option<usize>,
}

/// A scalar spring between two DOFs, or one DOF and ground (NASTRAN CELAS1/CELAS2).
#[derive(Clone, Debug, PartialEq)]
pub struct Spring {
    /// (node, component 0..6).
    pub a: (usize, usize),
    pub b: Option<(usize, usize)>,
    /// \[N/m\] between translations, \[N·m/rad\] between rotations (a mixed pair: the product
    /// of the units as given).
    pub k: f64,
}

/// Material and thickness of a shell element (NASTRAN PSHELL with MAT1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShellSection {
    /// \[m\]
    pub thickness: f64,
    /// Young's modulus \[Pa\].
    pub e: f64,
    /// Poisson's ratio.
    pub nu: f64,
    /// \[kg/m³\]
    pub rho: f64,
    /// Non-structural mass per area \[kg/m²\].
    pub nsm: f64,
}

/// A flat shell element on 3 (triangle) or 4 (quadrilateral) nodes, numbered around it.
#[derive(Clone, Debug, PartialEq)]
pub struct Shell {
    pub nodes: Vec<usize>,
    pub section: ShellSection,
    pub region: Option<usize>,
}

/// A rigid element (NASTRAN RBE2): the `dofs` components of every dependent node follow the
/// independent node as a rigid body (u_d = u_i + θ_i × (x_d − x_i), θ_d = θ_i).
#[derive(Clone, Debug, PartialEq)]
pub struct Rigid {
    pub independent: usize,
    pub dependent: Vec<usize>,
    pub dofs: Dofs,
}

/// An interpolation element (NASTRAN RBE3): the `dofs` components of the reference node are
/// the weighted least-squares rigid motion of the source nodes' translations; it adds no
/// stiffness. The sources' components are those of the deck (only 123 is imported).
#[derive(Clone, Debug, PartialEq)]
pub struct Interpolation {
    pub reference: usize,
    pub dofs: Dofs,
    /// (node, weight, components used).
    pub sources: Vec<(usize, f64, Dofs)>,
}

/// A named set of nodes (attachment points, regions of a report).
#[derive(Clone, Debug, PartialEq)]
pub struct NodeSet {
    pub name: String,
    pub nodes: Vec<usize>,
}

/// Stiffness and consistent mass of a rod in body axes on its 12 DOFs (two nodes × ux, uy,
/// uz, θx, θy, θz): EA/L on the axial relative displacement, GJ/L on the axial relative
/// rotation; mass ρAL/6·[2 1; 1 2] on each translation (linear interpolation, isotropic so
/// independent of the axes). Row-major 12 × 12.
pub fn rod_matrices(rod: &Rod, xa: [f64; 3], xb: [f64; 3]) -> (Vec<f64>, Vec<f64>) {
    let d = [0, 1, 2].map(|c| xb[c] - xa[c]);
    let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let e = d.map(|x| x / l);
    let mut k = vec![0.0; 144];
    let mut m = vec![0.0; 144];
    for (o, s) in [(0, rod.ea / l), (3, rod.gj / l)] {
        if s == 0.0 {
            continue;
        }
        for a in 0..2 {
            for b in 0..2 {
                let sign = if a == b { 1.0 } else { -1.0 };
                for p in 0..3 {
                    for q in 0..3 {
                        k[(6 * a + o + p) * 12 + 6 * b + o + q] += sign * s * e[p] * e[q];
                    }
                }
            }
        }
    }
    let ml = rod.mass * l / 6.0;
    for a in 0..2 {
        for b in 0..2 {
            let w = if a == b { 2.0 * ml } else { ml };
            for p in 0..3 {
                m[(6 * a + p) * 12 + 6 * b + p] = w;
            }
        }
    }
    (k, m)
}

/// Mass matrix of a lumped mass on its node's DOFs in body axes (6 × 6 row-major, or 3 × 3
/// planar: ux, uy, θz). A mass m at offset r with inertia J about its centre moves with
/// v = u̇ + θ̇ × r, so M = [m I, −m [r]ₓ; m [r]ₓ, m [r]ₓᵀ[r]ₓ + J].
pub fn lumped_matrix(mass: f64, inertia: &[[f64; 3]; 3], r: [f64; 3], planar: bool) -> Vec<f64> {
    if planar {
        // v = (u̇x − θ̇ r_y, u̇y + θ̇ r_x).
        let (rx, ry) = (r[0], r[1]);
        return vec![mass, 0.0, -mass * ry, 0.0, mass, mass * rx, -mass * ry, mass * rx, inertia[2][2] + mass * (rx * rx + ry * ry)];
    }
    let skew = [[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]];
    let rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    let mut m = vec![0.0; 36];
    for p in 0..3 {
        m[p * 6 + p] = mass;
        for q in 0..3 {
            m[p * 6 + 3 + q] = -mass * skew[p][q];
            m[(3 + q) * 6 + p] = -mass * skew[p][q];
            m[(3 + p) * 6 + 3 + q] = inertia[p][q] + mass * (if p == q { rr } else { 0.0 } - r[p] * r[q]);
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_mass_moves_with_the_node() {
        // A point mass 2 kg at r = (1, 2, 3) from the node: its kinetic energy for a node
        // velocity u̇ and rotation rate θ̇ is ½ m |u̇ + θ̇ × r|².
        let (m, r) = (2.0, [1.0, 2.0, 3.0]);
        let mm = lumped_matrix(m, &[[0.0; 3]; 3], r, false);
        let (u, w) = ([0.3, -0.2, 0.5], [0.7, 0.1, -0.4]);
        let v = [u[0] + w[1] * r[2] - w[2] * r[1], u[1] + w[2] * r[0] - w[0] * r[2], u[2] + w[0] * r[1] - w[1] * r[0]];
        let x = [u[0], u[1], u[2], w[0], w[1], w[2]];
        let quad: f64 = (0..6).map(|i| (0..6).map(|j| x[i] * mm[i * 6 + j] * x[j]).sum::<f64>()).sum();
        let exact = m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        assert!((quad - exact).abs() < 1e-12 * exact, "{quad} vs {exact}");
    }

    #[test]
    fn rod_has_axial_stiffness_and_total_mass() {
        let rod = Rod { nodes: [0, 1], ea: 1e6, gj: 0.0, mass: 3.0, region: None };
        let (k, m) = rod_matrices(&rod, [0.0; 3], [1.0, 1.0, 0.0]);
        let l = 2f64.sqrt();
        // Stretching along the rod by δ stores ½ EA/L δ².
        let e = [1.0 / l, 1.0 / l, 0.0];
        let mut x = [0.0; 12];
        x[6..9].copy_from_slice(&e);
        let quad: f64 = (0..12).map(|i| (0..12).map(|j| x[i] * k[i * 12 + j] * x[j]).sum::<f64>()).sum();
        assert!((quad - 1e6 / l).abs() < 1e-6);
        // A rigid translation along x carries the whole mass ρAL.
        let mut t = [0.0; 12];
        t[0] = 1.0;
        t[6] = 1.0;
        let mt: f64 = (0..12).map(|i| (0..12).map(|j| t[i] * m[i * 12 + j] * t[j]).sum::<f64>()).sum();
        assert!((mt - 3.0 * l).abs() < 1e-12);
    }
}

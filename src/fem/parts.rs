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
/// the weighted least-squares rigid motion of the source nodes' translations (and rotations
/// where a source lists them); it adds no stiffness.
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

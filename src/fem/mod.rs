//! Finite-element beam models of flexible bodies: meshes, assembly, boundary conditions and
//! the static and eigen solutions that the modal reduction needs.
//!
//! A [`Mesh`] is plain data in the body frame (SI): nodes, two-node beam elements with their
//! section properties and axes, lumped masses. Global degrees of freedom are numbered node by
//! node: 3 per node in a planar mesh (ux, uy, θz), 6 in a spatial one (ux, uy, uz, θx, θy, θz).
//! System matrices are symmetric skyline matrices ([`skyline`]): beam meshes are banded.

pub mod beam;
pub mod eigen;
pub mod ffrf;
pub mod modal;
pub mod skyline;
pub mod sparse_eigen;

use crate::kinds::num::{cross, dot, normalize};
pub use beam::SectionProps;
use skyline::Skyline;

/// Matrix entries (row, column, value); repeated entries add up.
pub type Triplets = Vec<(usize, usize, f64)>;

/// One beam element.
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    pub nodes: [usize; 2],
    pub section: SectionProps,
    /// Element axes in the body frame, rows: x (node 0 → node 1), y, z (principal axes of the
    /// section, structural twist included). Orthonormal.
    pub axes: [[f64; 3]; 3],
    /// Index of the region the element belongs to (for per-region reports), if any.
    pub region: Option<usize>,
    /// Offsets from the reference line (the nodes) in the element's y, z axes \[m\]: of the
    /// elastic axis (where the stiffness acts) and of the centre of mass of the section.
    pub elastic_offset: [f64; 2],
    pub mass_offset: [f64; 2],
}

impl Element {
    /// The rigid offset link from the reference line to a point at `off` (element y, z), on
    /// the element's local DOFs: u' = u + θ × c, θ' = θ (nd × nd, row-major).
    pub fn offset_link(planar: bool, off: [f64; 2]) -> Option<Vec<f64>> {
        if off == [0.0, 0.0] {
            return None;
        }
        let per = if planar { 3 } else { 6 };
        let nd = 2 * per;
        let mut t = vec![0.0; nd * nd];
        for i in 0..nd {
            t[i * nd + i] = 1.0;
        }
        let (cy, cz) = (off[0], off[1]);
        for n in 0..2 {
            let o = n * per;
            if planar {
                // θz × (0, c_y, 0) = (−c_y θz, 0).
                t[o * nd + o + 2] = -cy;
            } else {
                // θ × c with c = (0, c_y, c_z): (θy c_z − θz c_y, −θx c_z, θx c_y).
                t[o * nd + o + 4] = cz;
                t[o * nd + o + 5] = -cy;
                t[(o + 1) * nd + o + 3] = -cz;
                t[(o + 2) * nd + o + 3] = cy;
            }
        }
        Some(t)
    }
}

/// Tᵀ A T (nd × nd, row-major).
fn congruence(a: &[f64], t: &[f64], nd: usize) -> Vec<f64> {
    let mut at = vec![0.0; nd * nd];
    for i in 0..nd {
        for k in 0..nd {
            let v = a[i * nd + k];
            if v != 0.0 {
                for j in 0..nd {
                    at[i * nd + j] += v * t[k * nd + j];
                }
            }
        }
    }
    let mut out = vec![0.0; nd * nd];
    for k in 0..nd {
        for i in 0..nd {
            let v = t[k * nd + i];
            if v != 0.0 {
                for j in 0..nd {
                    out[i * nd + j] += v * at[k * nd + j];
                }
            }
        }
    }
    out
}

fn apply(t: &Option<Vec<f64>>, d: Vec<f64>) -> Vec<f64> {
    match t {
        None => d,
        Some(t) => {
            let nd = d.len();
            (0..nd).map(|i| (0..nd).map(|j| t[i * nd + j] * d[j]).sum()).collect()
        }
    }
}

/// A lumped mass at a node.
#[derive(Clone, Debug, PartialEq)]
pub struct Lumped {
    pub node: usize,
    /// \[kg\]
    pub mass: f64,
    /// Inertia tensor about the node, body axes \[kg·m²\].
    pub inertia: [[f64; 3]; 3],
}

/// A beam mesh in its body frame.
///
/// Invariants: every element joins two distinct existing nodes with positive length; axes
/// orthonormal; stiffnesses and masses per length positive (checked when the mesh is built
/// from the model).
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    pub planar: bool,
    /// Node positions in the body frame \[m\].
    pub nodes: Vec<[f64; 3]>,
    pub elements: Vec<Element>,
    pub lumped: Vec<Lumped>,
    /// Names of the regions of `Element::region`.
    pub regions: Vec<String>,
}

impl Mesh {
    /// Degrees of freedom per node.
    pub fn per_node(&self) -> usize {
        if self.planar {
            3
        } else {
            6
        }
    }

    pub fn ndof(&self) -> usize {
        self.per_node() * self.nodes.len()
    }

    pub fn length(&self, e: &Element) -> f64 {
        let [a, b] = e.nodes;
        let d = [0, 1, 2].map(|c| self.nodes[b][c] - self.nodes[a][c]);
        dot(&d, &d).sqrt()
    }

    /// The element's global DOF indices (both nodes).
    pub fn element_dofs(&self, e: &Element) -> Vec<usize> {
        let p = self.per_node();
        e.nodes.iter().flat_map(|&n| (0..p).map(move |k| n * p + k)).collect()
    }

    /// Rotation blocks global → element axes per 3-DOF group (d_local = R d_global): the
    /// element axes for translations and rotations (spatial), or the in-plane rotation with θz
    /// unchanged (planar).
    fn block(&self, e: &Element) -> [[f64; 3]; 3] {
        if self.planar {
            let (x, y) = (e.axes[0], e.axes[1]);
            [[x[0], x[1], 0.0], [y[0], y[1], 0.0], [0.0, 0.0, 1.0]]
        } else {
            e.axes
        }
    }

    /// Element matrix in global DOFs: Tᵀ A T with T block-diagonal in 3 × 3 rotations
    /// (no allocation: these run per element and per mode).
    fn to_global(&self, e: &Element, a: &[f64]) -> Vec<f64> {
        let nd = 2 * self.per_node();
        let r = self.block(e);
        let nb = nd / 3;
        let mut g = vec![0.0; nd * nd];
        for bi in 0..nb {
            for bj in 0..nb {
                // G_ij = Rᵀ A_ij R.
                let mut ar = [[0.0; 3]; 3];
                for p in 0..3 {
                    for q in 0..3 {
                        ar[p][q] = (0..3).map(|k| a[(3 * bi + p) * nd + 3 * bj + k] * r[k][q]).sum();
                    }
                }
                for p in 0..3 {
                    for q in 0..3 {
                        g[(3 * bi + p) * nd + 3 * bj + q] = (0..3).map(|k| r[k][p] * ar[k][q]).sum();
                    }
                }
            }
        }
        g
    }

    /// Element stiffness and mass in global DOFs.
    pub fn element_global(&self, e: &Element) -> (Vec<f64>, Vec<f64>) {
        let (mut k, mut m) = beam::element_matrices(&e.section, self.length(e), self.planar);
        let nd = 2 * self.per_node();
        // Offset axes: the stiffness acts on the elastic axis, the mass at the centre of mass.
        if let Some(t) = Element::offset_link(self.planar, e.elastic_offset) {
            k = congruence(&k, &t, nd);
        }
        if let Some(t) = Element::offset_link(self.planar, e.mass_offset) {
            m = congruence(&m, &t, nd);
        }
        (self.to_global(e, &k), self.to_global(e, &m))
    }

    /// Element DOFs of a global vector moved to the elastic axis (element axes).
    pub fn local_elastic(&self, e: &Element, x: &[f64]) -> Vec<f64> {
        apply(&Element::offset_link(self.planar, e.elastic_offset), self.local(e, x))
    }

    /// Element DOFs of a global vector moved to the section's centre of mass (element axes).
    pub fn local_mass(&self, e: &Element, x: &[f64]) -> Vec<f64> {
        apply(&Element::offset_link(self.planar, e.mass_offset), self.local(e, x))
    }

    /// Calls `f(element, its DOFs, stiffness, mass)` with each element's matrices in global
    /// DOFs; consecutive equal elements (uniform meshes) share their matrices.
    fn each_element_global(&self, mut f: impl FnMut(&Element, &[usize], &[f64], &[f64])) {
        let mut last: Option<(&Element, f64, Vec<f64>, Vec<f64>)> = None;
        for e in &self.elements {
            let l = self.length(e);
            let same = last.as_ref().is_some_and(|(p, pl, _, _)| {
                p.section == e.section
                    && p.axes == e.axes
                    && p.elastic_offset == e.elastic_offset
                    && p.mass_offset == e.mass_offset
                    && *pl == l
            });
            if !same {
                let (k, m) = self.element_global(e);
                last = Some((e, l, k, m));
            }
            let (_, _, k, m) = last.as_ref().expect("set above");
            f(e, &self.element_dofs(e), k, m);
        }
    }

    /// Global stiffness and mass as triplets (lumped masses included), upper and lower parts.
    pub fn assemble(&self) -> (Triplets, Triplets) {
        let nd = 2 * self.per_node();
        let mut kt = Vec::with_capacity(self.elements.len() * nd * nd);
        let mut mt = Vec::with_capacity(self.elements.len() * nd * nd + 36 * self.lumped.len());
        self.each_element_global(|_, dofs, k, m| {
            for i in 0..nd {
                for j in 0..nd {
                    if k[i * nd + j] != 0.0 {
                        kt.push((dofs[i], dofs[j], k[i * nd + j]));
                    }
                    if m[i * nd + j] != 0.0 {
                        mt.push((dofs[i], dofs[j], m[i * nd + j]));
                    }
                }
            }
        });
        self.lumped_triplets(&mut mt, None);
        (kt, mt)
    }

    /// Stiffness and mass on the kept DOFs (`map[g]` = kept index, increasing with g), as
    /// skyline matrices assembled directly from the elements (no triplet stage: this is the
    /// modal analysis's set-up cost).
    pub fn assemble_kept(&self, map: &[Option<usize>], n: usize) -> (Skyline, Skyline) {
        let mut first: Vec<usize> = (0..n).collect();
        for e in &self.elements {
            let dofs: Vec<usize> = self.element_dofs(e).into_iter().filter_map(|g| map[g]).collect();
            let lo = dofs.iter().copied().min().unwrap_or(0);
            for &d in &dofs {
                first[d] = first[d].min(lo);
            }
        }
        // Lumped inertias couple the rotations of one node only: inside the node's block,
        // which the profile already holds when the node has an element; otherwise add it.
        for l in &self.lumped {
            let p = self.per_node();
            let dofs: Vec<usize> = (0..p).filter_map(|c| map[l.node * p + c]).collect();
            let lo = dofs.iter().copied().min().unwrap_or(0);
            for &d in &dofs {
                first[d] = first[d].min(lo);
            }
        }
        let mut k = Skyline::with_profile(first.clone());
        let mut m = Skyline::with_profile(first);
        let nd = 2 * self.per_node();
        self.each_element_global(|_, dofs, ke, me| {
            for a in 0..nd {
                let Some(i) = map[dofs[a]] else { continue };
                for b in 0..nd {
                    let Some(j) = map[dofs[b]] else { continue };
                    if j <= i {
                        k.add(i, j, ke[a * nd + b]);
                        m.add(i, j, me[a * nd + b]);
                    }
                }
            }
        });
        let mut lt = Vec::new();
        self.lumped_triplets(&mut lt, None);
        for (i, j, v) in lt {
            if let (Some(i), Some(j)) = (map[i], map[j]) {
                if j <= i {
                    m.add(i, j, v);
                }
            }
        }
        (k, m)
    }

    /// Lumped masses and inertias as mass-matrix triplets (all, or those of one region).
    fn lumped_triplets(&self, mt: &mut Vec<(usize, usize, f64)>, only: Option<&[bool]>) {
        let p = self.per_node();
        for l in &self.lumped {
            if only.is_some_and(|o| !o[l.node]) {
                continue;
            }
            let o = l.node * p;
            let nt = if self.planar { 2 } else { 3 };
            for c in 0..nt {
                mt.push((o + c, o + c, l.mass));
            }
            if self.planar {
                mt.push((o + 2, o + 2, l.inertia[2][2]));
            } else {
                for r in 0..3 {
                    for c in 0..3 {
                        if l.inertia[r][c] != 0.0 {
                            mt.push((o + 3 + r, o + 3 + c, l.inertia[r][c]));
                        }
                    }
                }
            }
        }
    }

    /// Mass triplets of the elements of one region (and the lumped masses at its nodes).
    pub fn region_mass(&self, region: usize) -> Vec<(usize, usize, f64)> {
        let nd = 2 * self.per_node();
        let mut mt = Vec::new();
        let mut in_region = vec![false; self.nodes.len()];
        for e in self.elements.iter().filter(|e| e.region == Some(region)) {
            let dofs = self.element_dofs(e);
            let (_, m) = self.element_global(e);
            for i in 0..nd {
                for j in 0..nd {
                    mt.push((dofs[i], dofs[j], m[i * nd + j]));
                }
            }
            for &n in &e.nodes {
                in_region[n] = true;
            }
        }
        // A lumped mass belongs to the first region that has its node.
        let first_region_of = |n: usize| self.elements.iter().find(|e| e.nodes.contains(&n)).and_then(|e| e.region);
        let owned: Vec<bool> = (0..self.nodes.len()).map(|n| in_region[n] && first_region_of(n) == Some(region)).collect();
        self.lumped_triplets(&mut mt, Some(&owned));
        mt
    }

    /// Geometric stiffness triplets for element axial forces `n` \[N\] (tension positive).
    pub fn geometric(&self, n: &[f64]) -> Vec<(usize, usize, f64)> {
        let nd = 2 * self.per_node();
        let mut kt = Vec::new();
        for (e, &ne) in self.elements.iter().zip(n) {
            if ne == 0.0 {
                continue;
            }
            let mut gl = beam::element_geometric(ne, self.length(e), self.planar);
            if let Some(t) = Element::offset_link(self.planar, e.elastic_offset) {
                gl = congruence(&gl, &t, nd);
            }
            let g = self.to_global(e, &gl);
            let dofs = self.element_dofs(e);
            for i in 0..nd {
                for j in 0..nd {
                    if g[i * nd + j] != 0.0 {
                        kt.push((dofs[i], dofs[j], g[i * nd + j]));
                    }
                }
            }
        }
        kt
    }

    /// Element DOFs of a global vector, in element axes.
    pub fn local(&self, e: &Element, x: &[f64]) -> Vec<f64> {
        let p = self.per_node();
        let r = self.block(e);
        let mut d = Vec::with_capacity(2 * p);
        for &node in &e.nodes {
            for b in 0..p / 3 {
                let o = node * p + 3 * b;
                for row in &r {
                    d.push(row[0] * x[o] + row[1] * x[o + 1] + row[2] * x[o + 2]);
                }
            }
        }
        d
    }

    /// Axial force of every element \[N\] for global displacements `x`.
    pub fn axial_forces(&self, x: &[f64]) -> Vec<f64> {
        let per = self.per_node();
        self.elements
            .iter()
            .map(|e| {
                e.section.ea / self.length(e) * {
                    let d = self.local_elastic(e, x);
                    d[per] - d[0]
                }
            })
            .collect()
    }

    /// Strain energy ½ xᵀ K x, summed element by element from the strains (see
    /// [`beam::strain_energy`]).
    pub fn strain_energy(&self, x: &[f64]) -> f64 {
        self.elements.iter().map(|e| beam::strain_energy(&e.section, self.length(e), self.planar, &self.local_elastic(e, x))).sum()
    }

    /// Total mass \[kg\].
    pub fn mass(&self) -> f64 {
        self.elements.iter().map(|e| e.section.mass * self.length(e)).sum::<f64>() + self.lumped.iter().map(|l| l.mass).sum::<f64>()
    }

    /// The rigid-body displacement fields (columns): translations along the body axes and
    /// small rotations about the body origin. 3 in a planar mesh, 6 in a spatial one.
    pub fn rigid_modes(&self) -> Vec<Vec<f64>> {
        let p = self.per_node();
        let n = self.ndof();
        let mut modes = Vec::new();
        let dims = if self.planar { 2 } else { 3 };
        for a in 0..dims {
            let mut v = vec![0.0; n];
            for k in 0..self.nodes.len() {
                v[k * p + a] = 1.0;
            }
            modes.push(v);
        }
        let axes: &[usize] = if self.planar { &[2] } else { &[0, 1, 2] };
        for &a in axes {
            let mut v = vec![0.0; n];
            let mut w = [0.0; 3];
            w[a] = 1.0;
            for (k, x) in self.nodes.iter().enumerate() {
                let d = [w[1] * x[2] - w[2] * x[1], w[2] * x[0] - w[0] * x[2], w[0] * x[1] - w[1] * x[0]];
                for c in 0..dims {
                    v[k * p + c] = d[c];
                }
                if self.planar {
                    v[k * p + 2] = 1.0;
                } else {
                    v[k * p + 3 + a] = 1.0;
                }
            }
            modes.push(v);
        }
        modes
    }
}

/// A symmetric matrix from triplets restricted to the kept DOFs (`map[g]` = reduced index,
/// increasing with g so that the band structure of the node numbering is kept).
pub fn restrict(triplets: &[(usize, usize, f64)], map: &[Option<usize>], n: usize) -> Skyline {
    Skyline::from_mapped(n, triplets, map)
}

/// Element axes for an element along `x` (unit), with the section's z axis as close to
/// `normal` as the element allows and a structural twist about x \[rad\].
pub fn element_axes(x: [f64; 3], normal: [f64; 3], twist: f64) -> [[f64; 3]; 3] {
    let d = dot(&normal, &x);
    let z0 = normalize([normal[0] - d * x[0], normal[1] - d * x[1], normal[2] - d * x[2]]);
    let y0 = cross(&z0, &x);
    let (c, s) = (twist.cos(), twist.sin());
    let y = [0, 1, 2].map(|k| c * y0[k] + s * z0[k]);
    let z = [0, 1, 2].map(|k| -s * y0[k] + c * z0[k]);
    [x, y, z]
}

impl Mesh {
    /// A straight mesh of `elements` equal elements from `a` to `b` with one section (a
    /// planar mesh lies in the x–y plane; its section z axis is the plane's normal).
    pub fn straight(planar: bool, a: [f64; 3], b: [f64; 3], elements: usize, section: SectionProps, normal: [f64; 3]) -> Mesh {
        let nodes: Vec<[f64; 3]> = (0..=elements).map(|i| [0, 1, 2].map(|c| a[c] + (b[c] - a[c]) * i as f64 / elements as f64)).collect();
        let x = normalize([0, 1, 2].map(|c| b[c] - a[c]));
        let normal = if planar { [0.0, 0.0, 1.0] } else { normal };
        let axes = element_axes(x, normal, 0.0);
        let elements = (0..elements)
            .map(|i| Element { nodes: [i, i + 1], section, axes, region: None, elastic_offset: [0.0; 2], mass_offset: [0.0; 2] })
            .collect();
        Mesh { planar, nodes, elements, lumped: vec![], regions: vec![] }
    }
}

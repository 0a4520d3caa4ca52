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
pub mod nastran;
pub mod parts;
pub mod reduction;
pub mod shell;
pub mod skyline;
pub mod sparse_eigen;
pub mod symmetry;

use crate::kinds::num::{cross, dot, normalize};
pub use beam::SectionProps;
pub use parts::{Dofs, Interpolation, NodeSet, Rigid, Rod, Shell, ShellSection, Spring};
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
pub(crate) fn congruence(a: &[f64], t: &[f64], nd: usize) -> Vec<f64> {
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

/// A lumped mass at a node, or rigidly attached to it at an offset (NASTRAN CONM2).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Lumped {
    pub node: usize,
    /// \[kg\]
    pub mass: f64,
    /// Inertia tensor about the mass's own centre, body axes \[kg·m²\].
    pub inertia: [[f64; 3]; 3],
    /// Position of the mass relative to the node, body axes \[m\].
    pub offset: [f64; 3],
}

/// A finite-element mesh in its body frame: beams, and in a spatial mesh also rods, shells,
/// scalar springs, lumped masses, rigid and interpolation elements, single-point constraints.
///
/// Invariants: every element joins distinct existing nodes with positive length (area);
/// axes orthonormal; stiffnesses and masses positive (checked when the mesh is built from the
/// model or a bulk-data deck); `ids`, when not empty, has one distinct external number per
/// node; `dof_axes` rows orthonormal.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub planar: bool,
    /// Node positions in the body frame \[m\].
    pub nodes: Vec<[f64; 3]>,
    /// External node numbers (NASTRAN GRID ids) by index; empty: the index is the number.
    pub ids: Vec<u64>,
    /// Node names by index, of a mesh written in the language (`node a = …`); empty
    /// otherwise. For messages only: nodes are still referred to by number.
    pub names: Vec<String>,
    /// Beam elements.
    pub elements: Vec<Element>,
    pub rods: Vec<Rod>,
    pub shells: Vec<Shell>,
    pub springs: Vec<Spring>,
    pub lumped: Vec<Lumped>,
    pub rigid: Vec<Rigid>,
    pub interpolation: Vec<Interpolation>,
    /// Single-point constraints: components held at zero (node, components, in the node's
    /// displacement axes).
    pub spc: Vec<(usize, Dofs)>,
    /// Nodes whose DOFs are in their own displacement axes (NASTRAN CD): (node, rows = the
    /// axes in body coordinates). Other nodes use the body axes.
    pub dof_axes: Vec<(usize, [[f64; 3]; 3])>,
    /// Names of the regions of `Element::region` (and of rods' and shells').
    pub regions: Vec<String>,
    /// Named node sets.
    pub sets: Vec<NodeSet>,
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

    /// The number the user knows node `n` by (its GRID id, or its index).
    pub fn node_number(&self, n: usize) -> u64 {
        self.ids.get(n).copied().unwrap_or(n as u64)
    }

    /// How a message names node `n`: `node a` (a named node), or `node 12` (its number).
    pub fn node_label(&self, n: usize) -> String {
        match self.names.get(n) {
            Some(name) => format!("node `{name}`"),
            None => format!("node {}", self.node_number(n)),
        }
    }

    /// The index of the node numbered `k` (a GRID id, or an index without ids).
    pub fn node_index(&self, k: f64) -> Option<usize> {
        if k < 0.0 || k.fract() != 0.0 || !k.is_finite() {
            return None;
        }
        if self.ids.is_empty() {
            return ((k as usize) < self.nodes.len()).then_some(k as usize);
        }
        self.ids.binary_search(&(k as u64)).ok().or_else(|| self.ids.iter().position(|&i| i == k as u64))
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

    /// The mesh DOFs of node `n`'s translations (block 0) or rotations (block 1) in body
    /// axes (planar: ux, uy then θz).
    fn block_dofs(&self, n: usize, block: usize) -> Vec<usize> {
        let p = self.per_node();
        if self.planar {
            if block == 0 {
                vec![n * p, n * p + 1]
            } else {
                vec![n * p + 2]
            }
        } else {
            (0..3).map(|c| n * p + 3 * block + c).collect()
        }
    }

    /// A scalar spring as a small element on the body-axis DOFs of its nodes: k e eᵀ with
    /// e the component's axis (node a) and minus that of node b.
    pub(crate) fn spring_element(&self, s: &Spring) -> (Vec<usize>, Vec<f64>) {
        let mut dofs = Vec::new();
        let mut e = Vec::new();
        for (sign, (n, c)) in [(1.0, Some(s.a)), (-1.0, s.b)].into_iter().filter_map(|(w, x)| x.map(|x| (w, x))) {
            let d = self.block_dofs(n, if self.planar { usize::from(c == 2) } else { c / 3 });
            if self.planar {
                dofs.push(d[if c == 2 { 0 } else { c }]);
                e.push(sign);
            } else {
                let row = self.node_axes(n)[c % 3];
                dofs.extend(d);
                e.extend(row.map(|x| sign * x));
            }
        }
        let nd = dofs.len();
        let k = (0..nd * nd).map(|ij| s.k * e[ij / nd] * e[ij % nd]).collect();
        (dofs, k)
    }

    /// A shell element's DOFs, stiffness and mass in body axes (`None` for a degenerate
    /// element, which [`Mesh::shell_errors`] reports before any analysis).
    fn shell_element(&self, sh: &Shell) -> Option<(Vec<usize>, Vec<f64>, Vec<f64>)> {
        let p = shell_props(&sh.section);
        let x: Vec<[f64; 3]> = sh.nodes.iter().map(|&n| self.nodes[n]).collect();
        let (k, m) = match x.len() {
            4 => shell::quad_matrices(&[x[0], x[1], x[2], x[3]], &p).ok()?,
            3 => shell::tria_matrices(&[x[0], x[1], x[2]], &p).ok()?,
            _ => return None,
        };
        let dofs = sh.nodes.iter().flat_map(|&n| (0..6).map(move |c| 6 * n + c)).collect();
        Some((dofs, k, m))
    }

    /// The shell elements whose matrices cannot be formed, with why (a degenerate, concave or
    /// warped element, a property out of range).
    pub fn shell_errors(&self) -> Vec<(usize, shell::ShellError)> {
        let mut out = Vec::new();
        for (i, sh) in self.shells.iter().enumerate() {
            let p = shell_props(&sh.section);
            let x: Vec<[f64; 3]> = sh.nodes.iter().map(|&n| self.nodes[n]).collect();
            let r = match x.len() {
                4 => shell::quad_matrices(&[x[0], x[1], x[2], x[3]], &p).map(|_| ()),
                3 => shell::tria_matrices(&[x[0], x[1], x[2]], &p).map(|_| ()),
                _ => Err(shell::ShellError::ZeroArea),
            };
            if let Err(e) = r {
                out.push((i, e));
            }
        }
        out
    }

    /// The mass points of a shell element (for the inertia invariants: translation only).
    pub fn shell_mass_points(&self, sh: &Shell) -> Vec<shell::MassPoint> {
        let p = shell_props(&sh.section);
        let x: Vec<[f64; 3]> = sh.nodes.iter().map(|&n| self.nodes[n]).collect();
        match x.len() {
            4 => shell::quad_mass_points(&[x[0], x[1], x[2], x[3]], &p).unwrap_or_default(),
            3 => shell::tria_mass_points(&[x[0], x[1], x[2]], &p).unwrap_or_default(),
            _ => vec![],
        }
    }

    /// Calls `f(dofs)` with the mesh DOFs of every part, in the order of
    /// [`Mesh::each_part_global`] (without forming the matrices).
    fn each_part_dofs(&self, mut f: impl FnMut(&[usize])) {
        let six = |nodes: &[usize]| -> Vec<usize> { nodes.iter().flat_map(|&n| (0..6).map(move |c| 6 * n + c)).collect() };
        for e in &self.elements {
            f(&self.element_dofs(e));
        }
        for r in &self.rods {
            f(&six(&r.nodes));
        }
        for sh in &self.shells {
            f(&six(&sh.nodes));
        }
        for s in &self.springs {
            f(&self.spring_element(s).0);
        }
        let p = self.per_node();
        for l in &self.lumped {
            f(&(0..p).map(|c| l.node * p + c).collect::<Vec<_>>());
        }
    }

    /// Calls `f(dofs, stiffness, mass)` for every part of the mesh, matrices in body axes on
    /// the part's mesh DOFs (row-major): beams (consecutive equal ones share their matrices),
    /// rods, scalar springs, then lumped masses (stiffness or mass may be all zero).
    fn each_part_global(&self, mut f: impl FnMut(&[usize], &[f64], &[f64])) {
        self.each_element_global(|_, dofs, k, m| f(dofs, k, m));
        for r in &self.rods {
            let (k, m) = parts::rod_matrices(r, self.nodes[r.nodes[0]], self.nodes[r.nodes[1]]);
            let dofs: Vec<usize> = r.nodes.iter().flat_map(|&n| (0..6).map(move |c| 6 * n + c)).collect();
            f(&dofs, &k, &m);
        }
        for sh in &self.shells {
            if let Some((dofs, k, m)) = self.shell_element(sh) {
                f(&dofs, &k, &m);
            }
        }
        for s in &self.springs {
            let (dofs, k) = self.spring_element(s);
            f(&dofs, &k, &vec![0.0; k.len()]);
        }
        let p = self.per_node();
        for l in &self.lumped {
            let m = parts::lumped_matrix(l.mass, &l.inertia, l.offset, self.planar);
            let dofs: Vec<usize> = (0..p).map(|c| l.node * p + c).collect();
            f(&dofs, &vec![0.0; m.len()], &m);
        }
    }

    /// Global stiffness and mass as triplets in body axes (every part), upper and lower parts.
    pub fn assemble(&self) -> (Triplets, Triplets) {
        let nd = 2 * self.per_node();
        let mut kt = Vec::with_capacity(self.elements.len() * nd * nd);
        let mut mt = Vec::with_capacity(self.elements.len() * nd * nd + 36 * self.lumped.len());
        self.each_part_global(|dofs, k, m| {
            let nd = dofs.len();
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
        (kt, mt)
    }

    /// Calls `f(i, j, k, m)` with the contributions of every part to entry (i, j), i ≥ j, of
    /// Cᵀ K C and Cᵀ M C (the stiffness and mass on the independent coordinates).
    pub fn each_reduced_entry(&self, red: &reduction::Reduction, mut f: impl FnMut(usize, usize, f64, f64)) {
        self.each_part_global(|dofs, k, m| {
            let nd = dofs.len();
            for a in 0..nd {
                for &(i, ca) in &red.rows[dofs[a]] {
                    for b in 0..nd {
                        let (kv, mv) = (k[a * nd + b], m[a * nd + b]);
                        if kv == 0.0 && mv == 0.0 {
                            continue;
                        }
                        for &(j, cb) in &red.rows[dofs[b]] {
                            if j <= i {
                                if ca == 1.0 && cb == 1.0 {
                                    f(i, j, kv, mv);
                                } else {
                                    f(i, j, ca * cb * kv, ca * cb * mv);
                                }
                            }
                        }
                    }
                }
            }
        });
    }

    /// Stiffness and mass on the independent coordinates of `red`, as skyline matrices
    /// assembled directly from the parts (no triplet stage: this is the modal analysis's
    /// set-up cost).
    pub fn assemble_reduced(&self, red: &reduction::Reduction) -> (Skyline, Skyline) {
        let first = self.reduced_profile(red);
        let mut k = Skyline::with_profile(first.clone());
        let mut m = Skyline::with_profile(first);
        self.each_reduced_entry(red, |i, j, kv, mv| {
            k.add(i, j, kv);
            m.add(i, j, mv);
        });
        (k, m)
    }

    /// The skyline profile of Cᵀ K C: for each row the first column any part couples it to.
    pub fn reduced_profile(&self, red: &reduction::Reduction) -> Vec<usize> {
        let mut first: Vec<usize> = (0..red.n).collect();
        self.each_part_dofs(|dofs| {
            let lo = dofs.iter().flat_map(|&g| red.rows[g].iter().map(|e| e.0)).min().unwrap_or(0);
            for &g in dofs {
                for &(d, _) in &red.rows[g] {
                    first[d] = first[d].min(lo);
                }
            }
        });
        first
    }

    /// The lower triangles (i ≥ j) of Cᵀ K C and Cᵀ M C as triplets (for sparse solvers).
    pub fn reduced_triplets(&self, red: &reduction::Reduction) -> (Triplets, Triplets) {
        let (mut kt, mut mt) = (Vec::new(), Vec::new());
        self.each_reduced_entry(red, |i, j, kv, mv| {
            if kv != 0.0 {
                kt.push((i, j, kv));
            }
            if mv != 0.0 {
                mt.push((i, j, mv));
            }
        });
        (kt, mt)
    }

    /// The independent coordinates of `red` that no stiffness reaches (a zero diagonal of
    /// Cᵀ K C: the rotations of nodes only rods touch), as (node, component) — held like
    /// NASTRAN's AUTOSPC, so that they neither make the stiffness singular nor carry mass.
    pub fn unstiffened(&self, red: &reduction::Reduction) -> Vec<(usize, usize)> {
        let mut diag = vec![0.0f64; red.n];
        self.each_reduced_entry(red, |i, j, kv, _| {
            if i == j {
                diag[i] += kv;
            }
        });
        diag.iter().enumerate().filter(|(_, d)| **d == 0.0).map(|(i, _)| red.owner[i]).collect()
    }

    /// Lumped masses and inertias as mass-matrix triplets (all, or those at nodes `only`).
    fn lumped_triplets(&self, mt: &mut Vec<(usize, usize, f64)>, only: Option<&[bool]>) {
        let p = self.per_node();
        for l in &self.lumped {
            if only.is_some_and(|o| !o[l.node]) {
                continue;
            }
            let m = parts::lumped_matrix(l.mass, &l.inertia, l.offset, self.planar);
            for i in 0..p {
                for j in 0..p {
                    if m[i * p + j] != 0.0 {
                        mt.push((l.node * p + i, l.node * p + j, m[i * p + j]));
                    }
                }
            }
        }
    }

    /// Mass triplets of the elements (beams, rods) of one region and the lumped masses at its
    /// nodes.
    pub fn region_mass(&self, region: usize) -> Vec<(usize, usize, f64)> {
        let mut mt = Vec::new();
        let mut in_region = vec![false; self.nodes.len()];
        let mut push = |dofs: &[usize], m: &[f64], nodes: &[usize]| {
            let nd = dofs.len();
            for i in 0..nd {
                for j in 0..nd {
                    mt.push((dofs[i], dofs[j], m[i * nd + j]));
                }
            }
            for &n in nodes {
                in_region[n] = true;
            }
        };
        for e in self.elements.iter().filter(|e| e.region == Some(region)) {
            push(&self.element_dofs(e), &self.element_global(e).1, &e.nodes);
        }
        for r in self.rods.iter().filter(|r| r.region == Some(region)) {
            let (_, m) = parts::rod_matrices(r, self.nodes[r.nodes[0]], self.nodes[r.nodes[1]]);
            let dofs: Vec<usize> = r.nodes.iter().flat_map(|&n| (0..6).map(move |c| 6 * n + c)).collect();
            push(&dofs, &m, &r.nodes);
        }
        for sh in self.shells.iter().filter(|s| s.region == Some(region)) {
            if let Some((dofs, _, m)) = self.shell_element(sh) {
                push(&dofs, &m, &sh.nodes);
            }
        }
        // A lumped mass belongs to the first region that has its node.
        let first_region_of = |n: usize| {
            let beam = self.elements.iter().find(|e| e.nodes.contains(&n)).map(|e| e.region);
            let rod = || self.rods.iter().find(|r| r.nodes.contains(&n)).map(|r| r.region);
            let shell = || self.shells.iter().find(|s| s.nodes.contains(&n)).map(|s| s.region);
            beam.or_else(rod).or_else(shell).flatten()
        };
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

    /// Strain energy ½ xᵀ K x: of the beams from their strains (see [`beam::strain_energy`]:
    /// accurate where the element matrices' round-off is not), of the other parts from their
    /// matrices.
    pub fn strain_energy(&self, x: &[f64]) -> f64 {
        let beams: f64 =
            self.elements.iter().map(|e| beam::strain_energy(&e.section, self.length(e), self.planar, &self.local_elastic(e, x))).sum();
        let quad = |dofs: &[usize], k: &[f64]| {
            let nd = dofs.len();
            0.5 * (0..nd).map(|i| (0..nd).map(|j| x[dofs[i]] * k[i * nd + j] * x[dofs[j]]).sum::<f64>()).sum::<f64>()
        };
        let rods: f64 = self
            .rods
            .iter()
            .map(|r| {
                let (k, _) = parts::rod_matrices(r, self.nodes[r.nodes[0]], self.nodes[r.nodes[1]]);
                let dofs: Vec<usize> = r.nodes.iter().flat_map(|&n| (0..6).map(move |c| 6 * n + c)).collect();
                quad(&dofs, &k)
            })
            .sum();
        let springs: f64 = self
            .springs
            .iter()
            .map(|s| {
                let (dofs, k) = self.spring_element(s);
                quad(&dofs, &k)
            })
            .sum();
        let shells: f64 = self.shells.iter().filter_map(|s| self.shell_element(s)).map(|(dofs, k, _)| quad(&dofs, &k)).sum();
        beams + rods + springs + shells
    }

    /// Total mass \[kg\].
    pub fn mass(&self) -> f64 {
        let rod_length = |r: &Rod| {
            let [a, b] = r.nodes;
            let d = [0, 1, 2].map(|c| self.nodes[b][c] - self.nodes[a][c]);
            dot(&d, &d).sqrt()
        };
        self.elements.iter().map(|e| e.section.mass * self.length(e)).sum::<f64>()
            + self.rods.iter().map(|r| r.mass * rod_length(r)).sum::<f64>()
            + self.shells.iter().flat_map(|s| self.shell_mass_points(s)).map(|p| p.mass).sum::<f64>()
            + self.lumped.iter().map(|l| l.mass).sum::<f64>()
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

/// The shell element's input from a mesh's shell section.
fn shell_props(s: &ShellSection) -> shell::ShellProps {
    shell::ShellProps { thickness: s.thickness, e: s.e, nu: s.nu, rho: s.rho, nsm: s.nsm }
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
        Mesh { planar, nodes, elements, ..Mesh::default() }
    }
}

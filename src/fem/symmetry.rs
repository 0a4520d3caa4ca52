//! Half models of structures symmetric about a plane (Changizi, Khulief and Shabana 1986,
//! Part II §3: the airframe analysed as a half with symmetric and antisymmetric boundary
//! conditions on its plane of symmetry).
//!
//! The user gives one side of the structure, the parts on the plane with their whole
//! properties (the whole fuselage beam, the whole centreline mass), and the plane. The full
//! structure is the half and its mirror image, the nodes on the plane shared and the parts
//! on the plane taken once ([`Half::full`]). Its reflection S (a node to its mirror;
//! translations reflected as vectors, u' = R u, rotations as pseudo-vectors, θ' = −R θ, with
//! R = I − 2 n nᵀ) maps K and M to themselves, so every mode is either symmetric (S x = x) or
//! antisymmetric (S x = −x). For such a field the strain and kinetic energies of the full
//! structure are twice those of one side with the plane's parts counted half:
//! xᵀ K x = 2 x_hᵀ (K_side + ½ K_plane) x_h, and the same for M. The modes of the full
//! structure are therefore exactly the modes of the half ([`Half::half`]: plane parts with
//! half their stiffness and mass) under the symmetric conditions (on the plane: the normal
//! translation and the two in-plane rotations held, which S x = x demands) and under the
//! antisymmetric ones (the two in-plane translations and the normal rotation held), the same
//! frequencies, each shape reflected evenly or oddly to the other side and divided by √2 to
//! stay mass-normalised on the full structure.

use super::modal::{self, ModalBasis, ModalError, ModalSpec};
use super::parts::{Dofs, Interpolation, NodeSet, Rigid, Spring};
use super::{Element, Lumped, Mesh};

/// A plane normal to a body axis: x[axis] = offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// 0, 1, 2: the plane's normal is the body's x, y or z axis.
    pub axis: usize,
    /// \[m\]
    pub offset: f64,
}

impl Plane {
    /// The mirror image of a point.
    pub fn reflect_point(&self, x: [f64; 3]) -> [f64; 3] {
        let mut y = x;
        y[self.axis] = 2.0 * self.offset - x[self.axis];
        y
    }

    /// R v: the mirror image of a vector (a translation, an axis).
    pub fn reflect(&self, v: [f64; 3]) -> [f64; 3] {
        let mut y = v;
        y[self.axis] = -v[self.axis];
        y
    }

    /// The name of the plane as written (`y = 0 m`).
    pub fn describe(&self) -> String {
        format!("{} = {} m", ["x", "y", "z"][self.axis], crate::diag::num(self.offset))
    }
}

/// Which set a mode belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Parity {
    /// S x = x: the other side moves as the mirror image.
    Symmetric,
    /// S x = −x.
    Antisymmetric,
}

impl Parity {
    pub fn name(self) -> &'static str {
        match self {
            Parity::Symmetric => "symmetric",
            Parity::Antisymmetric => "antisymmetric",
        }
    }
}

/// Why a mesh is not a half of a symmetric structure.
#[derive(Clone, Debug, PartialEq)]
pub enum SymmetryError {
    /// No node lies on the plane: the half and its mirror would not be joined.
    NoNodeOnPlane { nearest: usize, distance: f64 },
    /// Nodes on both sides of the plane (the first on each side).
    Across { this_side: usize, other_side: usize },
    /// A part on the plane that is not its own mirror image (`what`: the part; `node`: one of
    /// its nodes).
    AsymmetricPart { what: String, node: usize },
    /// A node on the plane whose displacement axes are neither along nor across the normal.
    ObliqueAxes { node: usize },
    /// An element off the plane makes components of a node on the plane dependent: its mirror
    /// would constrain them a second time.
    PlaneDependent { what: String, node: usize },
}

/// A half structure, its plane and its full (mirrored) structure.
///
/// Invariants: `full.nodes[..half.nodes.len()]` are the half's nodes (those on the plane
/// exactly on it); `mirror[n]` is node n's mirror in `full` (n itself on the plane);
/// `full` is symmetric: SᵀK S = K, SᵀM S = M.
#[derive(Clone, Debug, PartialEq)]
pub struct Half {
    pub plane: Plane,
    /// The half as given, with its nodes on the plane moved exactly onto it.
    pub mesh: Mesh,
    pub on_plane: Vec<bool>,
    pub mirror: Vec<usize>,
    pub full: Mesh,
}

/// The nodes within this distance of the plane (relative to the mesh's size, at least 1 m)
/// are on it: a deck's centreline GRIDs, written with round-off.
const ON_PLANE: f64 = 1e-9;

/// The sign of component c of a node's mirror, relative to the node's (S x on the
/// components in the nodes' displacement axes). Nodes in body axes: translations along the
/// normal and rotations about in-plane axes change sign. Nodes in their own axes A (the
/// mirror in R A): translations keep their sign, rotations change it.
fn component_sign(mesh: &Mesh, plane: &Plane, node: usize, c: usize) -> f64 {
    if mesh.planar {
        // ux, uy, θz (θz is about an in-plane axis of the plane x = … or y = …).
        return if c == 2 || c == plane.axis { -1.0 } else { 1.0 };
    }
    let own = mesh.dof_axes.iter().any(|(n, _)| *n == node);
    match (own, c < 3) {
        (true, true) => 1.0,
        (true, false) => -1.0,
        (false, true) => {
            if c == plane.axis {
                -1.0
            } else {
                1.0
            }
        }
        (false, false) => {
            if c - 3 == plane.axis {
                1.0
            } else {
                -1.0
            }
        }
    }
}

/// S applied to one node's body-axis DOFs (translations R u, rotations −R θ).
fn reflect_dofs(planar: bool, axis: usize, d: &[f64]) -> Vec<f64> {
    let mut out = d.to_vec();
    if planar {
        out[axis] = -out[axis];
        out[2] = -out[2];
    } else {
        out[axis] = -out[axis];
        for (c, r) in out[3..6].iter_mut().enumerate() {
            if c != axis {
                *r = -*r;
            }
        }
    }
    out
}

/// Whether a part's matrix (body axes on `dofs`) is its own mirror image: S A S = A, with
/// the part on plane nodes only (S is then a sign per DOF).
fn self_symmetric(planar: bool, axis: usize, dofs: &[usize], a: &[f64]) -> bool {
    let p = if planar { 3 } else { 6 };
    let sign: Vec<f64> = dofs
        .iter()
        .map(|&g| {
            let mut unit = vec![0.0; p];
            unit[g % p] = 1.0;
            reflect_dofs(planar, axis, &unit)[g % p]
        })
        .collect();
    let nd = dofs.len();
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    (0..nd).all(|i| (0..nd).all(|j| (sign[i] * sign[j] * a[i * nd + j] - a[i * nd + j]).abs() <= 1e-12 * scale))
}

impl Half {
    /// The half of `mesh` about `plane`, and its full structure.
    pub fn new(mesh: &Mesh, plane: Plane) -> Result<Half, SymmetryError> {
        let mut mesh = mesh.clone();
        let size = mesh.nodes.iter().flat_map(|x| x.iter().map(|c| c.abs())).fold(0.0f64, f64::max).max(1.0);
        let dist: Vec<f64> = mesh.nodes.iter().map(|x| x[plane.axis] - plane.offset).collect();
        let on_plane: Vec<bool> = dist.iter().map(|d| d.abs() <= ON_PLANE * size).collect();
        if !on_plane.iter().any(|&b| b) {
            let nearest = (0..dist.len()).min_by(|&a, &b| dist[a].abs().total_cmp(&dist[b].abs())).unwrap_or(0);
            return Err(SymmetryError::NoNodeOnPlane { nearest, distance: dist.get(nearest).map_or(0.0, |d| d.abs()) });
        }
        let first = |pos: bool| (0..dist.len()).find(|&n| !on_plane[n] && (dist[n] > 0.0) == pos);
        if let (Some(a), Some(b)) = (first(true), first(false)) {
            let (this_side, other_side) = if a < b { (a, b) } else { (b, a) };
            return Err(SymmetryError::Across { this_side, other_side });
        }
        for (n, x) in mesh.nodes.iter_mut().enumerate() {
            if on_plane[n] {
                x[plane.axis] = plane.offset;
            }
        }
        let mut full = Mesh { planar: mesh.planar, regions: mesh.regions.clone(), ..Mesh::default() };
        full.nodes = mesh.nodes.clone();
        let mut mirror: Vec<usize> = (0..mesh.nodes.len()).collect();
        for ((m, x), on) in mirror.iter_mut().zip(&mesh.nodes).zip(&on_plane) {
            if !on {
                *m = full.nodes.len();
                full.nodes.push(plane.reflect_point(*x));
            }
        }
        if !mesh.ids.is_empty() {
            // Mirror nodes are numbered id + 10^k, 10^k the first power of ten above the
            // largest id (GRID 1001 of a deck up to 9999 has its mirror 11001).
            let top = mesh.ids.iter().copied().max().unwrap_or(0);
            let mut step = 10u64;
            while step <= top {
                step = step.saturating_mul(10);
            }
            full.ids = mesh.ids.clone();
            full.ids.extend((0..mesh.nodes.len()).filter(|&n| !on_plane[n]).map(|n| mesh.ids[n].saturating_add(step)));
        }
        let h = Builder { mesh: &mesh, plane, on_plane: &on_plane, mirror: &mirror };
        h.parts(&mut full)?;
        Ok(Half { plane, mesh, on_plane, mirror, full })
    }

    /// The half's own mesh for the modes of one set: the parts on the plane with half their
    /// stiffness and mass, and the set's conditions on the plane's nodes as single-point
    /// constraints (components an element already makes dependent follow their independent
    /// node, which the conditions hold).
    pub fn half(&self, parity: Parity) -> Mesh {
        let mut m = self.mesh.clone();
        let on = &self.on_plane;
        for e in m.elements.iter_mut().filter(|e| e.nodes.iter().all(|&n| on[n])) {
            let s = &mut e.section;
            s.ea *= 0.5;
            s.ei_y *= 0.5;
            s.ei_z *= 0.5;
            s.gj *= 0.5;
            s.mass *= 0.5;
            s.inertia = s.inertia.map(|x| 0.5 * x);
            s.ga = s.ga.map(|g| g.map(|x| 0.5 * x));
        }
        for r in m.rods.iter_mut().filter(|r| r.nodes.iter().all(|&n| on[n])) {
            r.ea *= 0.5;
            r.gj *= 0.5;
            r.mass *= 0.5;
        }
        for s in m.shells.iter_mut().filter(|s| s.nodes.iter().all(|&n| on[n])) {
            // Stiffness ∝ E (membrane E t, bending E t³), mass ∝ ρ t + nsm.
            s.section.e *= 0.5;
            s.section.rho *= 0.5;
            s.section.nsm *= 0.5;
        }
        for s in m.springs.iter_mut().filter(|s| on[s.a.0] && s.b.is_none_or(|b| on[b.0])) {
            s.k *= 0.5;
        }
        for l in m.lumped.iter_mut().filter(|l| on[l.node]) {
            l.mass *= 0.5;
            l.inertia = l.inertia.map(|r| r.map(|x| 0.5 * x));
        }
        let p = m.per_node();
        let mut dependent = vec![Dofs(0); m.nodes.len()];
        for r in &m.rigid {
            for &d in &r.dependent {
                dependent[d].0 |= r.dofs.0;
            }
        }
        for r in &m.interpolation {
            dependent[r.reference].0 |= r.dofs.0;
        }
        for n in (0..m.nodes.len()).filter(|&n| on[n]) {
            let mut held = Dofs(0);
            for c in (0..p).filter(|&c| !dependent[n].has(c)) {
                // A component the reflection turns round must vanish in a symmetric field, one it
                // keeps in an antisymmetric one.
                let flips = component_sign_on_plane(&m, &self.plane, n, c) < 0.0;
                if flips == (parity == Parity::Symmetric) {
                    held.0 |= 1 << c;
                }
            }
            if held.0 != 0 {
                m.spc.push((n, held));
            }
        }
        m
    }

    /// A shape of the half (body-axis DOFs of its nodes) as a shape of the full structure:
    /// the half's nodes as they are, their mirrors reflected (evenly or oddly), divided by √2
    /// so that a mass-normalised half shape stays mass-normalised.
    pub fn expand(&self, parity: Parity, shape: &[f64]) -> Vec<f64> {
        let p = self.mesh.per_node();
        let w = std::f64::consts::FRAC_1_SQRT_2;
        let sign = if parity == Parity::Symmetric { w } else { -w };
        let mut out = vec![0.0; self.full.ndof()];
        for (n, d) in shape.chunks(p).enumerate().take(self.mesh.nodes.len()) {
            out[n * p..(n + 1) * p].iter_mut().zip(d).for_each(|(o, x)| *o = w * x);
            if !self.on_plane[n] {
                let r = reflect_dofs(self.mesh.planar, self.plane.axis, d);
                let m = self.mirror[n];
                out[m * p..(m + 1) * p].iter_mut().zip(&r).for_each(|(o, x)| *o = sign * x);
            }
        }
        out
    }

    /// A mode set of the half's nodes as one of the full structure: every node named with its
    /// mirror.
    pub fn full_spec(&self, spec: &ModalSpec) -> ModalSpec {
        let both = |list: &[usize]| -> Vec<usize> {
            let mut out = list.to_vec();
            out.extend(list.iter().filter(|&&n| !self.on_plane[n]).map(|&n| self.mirror[n]));
            out
        };
        ModalSpec { clamped: both(&spec.clamped), interface: both(&spec.interface), pinned: both(&spec.pinned), ..spec.clone() }
    }
}

/// As [`component_sign`] for a node on the plane: its own axes must be along or across the
/// normal (checked when the half is built), each component then keeps or changes sign.
fn component_sign_on_plane(mesh: &Mesh, plane: &Plane, node: usize, c: usize) -> f64 {
    if mesh.planar {
        return component_sign(mesh, plane, node, c);
    }
    let row = mesh.node_axes(node)[c % 3];
    let along = row[plane.axis].abs() > 0.5;
    // Translations along the normal flip; rotations (pseudo-vectors) about in-plane axes flip.
    if (c < 3) == along {
        -1.0
    } else {
        1.0
    }
}

/// Which modes a half model keeps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Selection {
    /// The lowest n of both sets together (`component(n)`), or every mode of both below the
    /// cutoff (`component(cutoff = …)`): the spec's count or cutoff.
    Both,
    /// Counts per set (`component(symmetric = a, antisymmetric = b)`); 0 leaves a set out.
    Each { symmetric: usize, antisymmetric: usize },
}

/// The modes of a half model as modes of its full structure.
#[derive(Clone, Debug)]
pub struct HalfModes {
    /// Over the full structure's DOFs, mass-normalised on it, ascending frequency.
    pub basis: ModalBasis,
    /// The set of each mode.
    pub sets: Vec<Parity>,
    /// The rigid-body motions each set leaves (removed from its modes).
    pub rigid: [usize; 2],
}

/// The modes of one set with `count` (or the spec's cutoff) normal modes.
fn one_set(half: &Half, parity: Parity, spec: &ModalSpec, count: Option<usize>) -> Result<ModalBasis, ModalError> {
    let mesh = half.half(parity);
    let spec = ModalSpec { count, cutoff: if count.is_some() { None } else { spec.cutoff }, ..spec.clone() };
    modal::reduce(&mesh, &spec)
}

/// As [`one_set`], taking as many of `count` modes as the set has.
fn up_to(half: &Half, parity: Parity, spec: &ModalSpec, count: usize) -> Result<(ModalBasis, usize), ModalError> {
    match one_set(half, parity, spec, Some(count)) {
        Err(ModalError::TooManyModes { available, .. }) => Ok((one_set(half, parity, spec, Some(available))?, available)),
        Ok(b) => Ok((b, count)),
        Err(e) => Err(e),
    }
}

/// The modes of the full structure from its half: each set's modes of the half (the spec's
/// nodes are half nodes), reflected, merged by frequency.
pub fn reduce(half: &Half, spec: &ModalSpec, selection: Selection) -> Result<HalfModes, ModalError> {
    let (s, a) = match selection {
        Selection::Each { symmetric, antisymmetric } => {
            let s = if symmetric > 0 { Some(one_set(half, Parity::Symmetric, spec, Some(symmetric))?) } else { None };
            let a = if antisymmetric > 0 { Some(one_set(half, Parity::Antisymmetric, spec, Some(antisymmetric))?) } else { None };
            (s, a)
        }
        Selection::Both => match spec.count {
            Some(n) => {
                let (s, ns) = up_to(half, Parity::Symmetric, spec, n)?;
                let (a, na) = up_to(half, Parity::Antisymmetric, spec, n)?;
                if ns + na < n {
                    return Err(ModalError::TooManyModes { requested: n, available: ns + na });
                }
                (Some(s), Some(a))
            }
            None => (Some(one_set(half, Parity::Symmetric, spec, None)?), Some(one_set(half, Parity::Antisymmetric, spec, None)?)),
        },
    };
    let rigid = [s.as_ref().map_or(0, |b| b.rigid_removed), a.as_ref().map_or(0, |b| b.rigid_removed)];
    let mut modes: Vec<(f64, Parity, Vec<f64>)> = Vec::new();
    let mut iterations = 0;
    for (b, parity) in [(s, Parity::Symmetric), (a, Parity::Antisymmetric)] {
        let Some(b) = b else { continue };
        iterations = iterations.max(b.iterations);
        for (w, x) in b.frequencies.into_iter().zip(b.shapes) {
            modes.push((w, parity, half.expand(parity, &x)));
        }
    }
    modes.sort_by(|x, y| x.0.total_cmp(&y.0));
    if let (Selection::Both, Some(n)) = (selection, spec.count) {
        modes.truncate(n);
    }
    let sets = modes.iter().map(|m| m.1).collect();
    let (frequencies, shapes) = modes.into_iter().map(|(w, _, x)| (w, x)).unzip();
    let basis = ModalBasis { frequencies, shapes, rigid_removed: rigid[0] + rigid[1], iterations };
    Ok(HalfModes { basis, sets, rigid })
}

/// Builds the full structure's parts.
struct Builder<'m> {
    mesh: &'m Mesh,
    plane: Plane,
    on_plane: &'m [bool],
    mirror: &'m [usize],
}

impl Builder<'_> {
    fn all_on(&self, nodes: &[usize]) -> bool {
        nodes.iter().all(|&n| self.on_plane[n])
    }

    fn check(&self, dofs: &[usize], k: &[f64], m: &[f64], what: String, node: usize) -> Result<(), SymmetryError> {
        let (planar, axis) = (self.mesh.planar, self.plane.axis);
        if self_symmetric(planar, axis, dofs, k) && self_symmetric(planar, axis, dofs, m) {
            Ok(())
        } else {
            Err(SymmetryError::AsymmetricPart { what, node })
        }
    }

    fn parts(&self, full: &mut Mesh) -> Result<(), SymmetryError> {
        let mesh = self.mesh;
        let (mi, pl) = (self.mirror, self.plane);
        let number = |n: usize| mesh.node_number(n);
        // Displacement axes first: the spring and constraint checks read them.
        for &(n, rows) in &mesh.dof_axes {
            if self.on_plane[n] {
                if rows.iter().any(|r| r[pl.axis].abs() > 1e-12 && (r[pl.axis].abs() - 1.0).abs() > 1e-12) {
                    return Err(SymmetryError::ObliqueAxes { node: n });
                }
                full.dof_axes.push((n, rows));
            } else {
                full.dof_axes.push((n, rows));
                full.dof_axes.push((mi[n], rows.map(|r| pl.reflect(r))));
            }
        }
        for e in &mesh.elements {
            if self.all_on(&e.nodes) {
                let (k, m) = mesh.element_global(e);
                self.check(
                    &mesh.element_dofs(e),
                    &k,
                    &m,
                    format!("the beam from node {} to {}", number(e.nodes[0]), number(e.nodes[1])),
                    e.nodes[0],
                )?;
                full.elements.push(e.clone());
                continue;
            }
            full.elements.push(e.clone());
            full.elements.push(self.mirror_element(e));
        }
        for r in &mesh.rods {
            full.rods.push(r.clone());
            if !self.all_on(&r.nodes) {
                let mut m = r.clone();
                m.nodes = r.nodes.map(|n| mi[n]);
                full.rods.push(m);
            }
        }
        for s in &mesh.shells {
            full.shells.push(s.clone());
            if !self.all_on(&s.nodes) {
                let mut m = s.clone();
                m.nodes = s.nodes.iter().map(|&n| mi[n]).collect();
                full.shells.push(m);
            }
        }
        for s in &mesh.springs {
            let nodes: Vec<usize> = std::iter::once(s.a.0).chain(s.b.map(|b| b.0)).collect();
            full.springs.push(s.clone());
            if self.all_on(&nodes) {
                let (dofs, k) = mesh.spring_element(s);
                self.check(&dofs, &k, &vec![0.0; k.len()], format!("the spring at node {}", number(s.a.0)), s.a.0)?;
                continue;
            }
            if let Some(b) = s.b {
                // The mirror spring stores the energy of this one in a symmetric or antisymmetric
                // field only if the reflection turns both its components alike.
                let sign = |n: usize, c: usize| {
                    if self.on_plane[n] {
                        component_sign_on_plane(mesh, &pl, n, c)
                    } else {
                        component_sign(mesh, &pl, n, c)
                    }
                };
                if sign(s.a.0, s.a.1) != sign(b.0, b.1) {
                    return Err(SymmetryError::AsymmetricPart {
                        what: format!(
                            "the spring between node {} and node {} (the reflection turns its two components differently)",
                            number(s.a.0),
                            number(b.0)
                        ),
                        node: s.a.0,
                    });
                }
            }
            full.springs.push(Spring { a: (mi[s.a.0], s.a.1), b: s.b.map(|(n, c)| (mi[n], c)), k: s.k });
        }
        for l in &mesh.lumped {
            full.lumped.push(l.clone());
            if self.on_plane[l.node] {
                let m = super::parts::lumped_matrix(l.mass, &l.inertia, l.offset, mesh.planar);
                let p = mesh.per_node();
                let dofs: Vec<usize> = (0..p).map(|c| l.node * p + c).collect();
                self.check(&dofs, &vec![0.0; m.len()], &m, format!("the mass at node {}", number(l.node)), l.node)?;
                continue;
            }
            let ax = pl.axis;
            let mut inertia = l.inertia;
            for (a, row) in inertia.iter_mut().enumerate() {
                for (b, v) in row.iter_mut().enumerate() {
                    if (a == ax) != (b == ax) {
                        *v = -*v;
                    }
                }
            }
            full.lumped.push(Lumped { node: mi[l.node], mass: l.mass, inertia, offset: pl.reflect(l.offset) });
        }
        for (i, r) in mesh.rigid.iter().enumerate() {
            full.rigid.push(r.clone());
            let mut nodes = vec![r.independent];
            nodes.extend(&r.dependent);
            if self.all_on(&nodes) {
                continue;
            }
            if let Some(&d) = r.dependent.iter().find(|&&d| self.on_plane[d]) {
                return Err(SymmetryError::PlaneDependent { what: format!("rigid element {}", i + 1), node: d });
            }
            full.rigid.push(Rigid {
                independent: mi[r.independent],
                dependent: r.dependent.iter().map(|&d| mi[d]).collect(),
                dofs: r.dofs,
            });
        }
        for (i, r) in mesh.interpolation.iter().enumerate() {
            full.interpolation.push(r.clone());
            let mut nodes = vec![r.reference];
            nodes.extend(r.sources.iter().map(|s| s.0));
            if self.all_on(&nodes) {
                continue;
            }
            if self.on_plane[r.reference] {
                return Err(SymmetryError::PlaneDependent { what: format!("interpolation element {}", i + 1), node: r.reference });
            }
            full.interpolation.push(Interpolation {
                reference: mi[r.reference],
                dofs: r.dofs,
                sources: r.sources.iter().map(|&(n, w, d)| (mi[n], w, d)).collect(),
            });
        }
        for &(n, d) in &mesh.spc {
            full.spc.push((n, d));
            if !self.on_plane[n] {
                full.spc.push((mi[n], d));
            }
        }
        for s in &mesh.sets {
            let mut nodes = s.nodes.clone();
            nodes.extend(s.nodes.iter().filter(|&&n| !self.on_plane[n]).map(|&n| mi[n]));
            full.sets.push(NodeSet { name: s.name.clone(), nodes });
        }
        Ok(())
    }

    /// The mirror image of a beam off the plane: nodes mirrored, axes reflected with one
    /// of the section's axes turned round so that they stay right-handed (the beam
    /// element's bending couplings assume it): z in a spatial mesh, y in a planar one (whose
    /// z is the model's normal); the offsets' component along that axis changes sign.
    fn mirror_element(&self, e: &Element) -> Element {
        let pl = self.plane;
        let [x, y, z] = e.axes.map(|r| pl.reflect(r));
        let neg = |v: [f64; 3]| v.map(|c| -c);
        let (axes, flip) = if self.mesh.planar { ([x, neg(y), z], [-1.0, 1.0]) } else { ([x, y, neg(z)], [1.0, -1.0]) };
        Element {
            nodes: e.nodes.map(|n| self.mirror[n]),
            section: e.section,
            axes,
            region: e.region,
            elastic_offset: [flip[0] * e.elastic_offset[0], flip[1] * e.elastic_offset[1]],
            mass_offset: [flip[0] * e.mass_offset[0], flip[1] * e.mass_offset[1]],
        }
    }
}

/// A flexible body given as a half: the half, its mode set as written (on the half's nodes),
/// and the set of each of the body's modes (`hir::Flexible` holds the full structure).
#[derive(Clone, Debug)]
pub struct Symmetric {
    pub half: Half,
    pub spec: ModalSpec,
    pub selection: Selection,
    /// Per mode of the body's basis.
    pub sets: Vec<Parity>,
    /// The rigid-body motions the symmetric and the antisymmetric conditions leave.
    pub rigid: [usize; 2],
}

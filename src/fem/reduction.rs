//! The constraint transformation of a mesh: its DOFs (body axes) as linear combinations of
//! the independent coordinates a modal analysis solves for, x = C x_r.
//!
//! Each node's six components are taken in its displacement axes (`Mesh::dof_axes`, NASTRAN
//! CD). A component is held (a clamped or interface node, a single-point constraint, or no
//! stiffness at all: NASTRAN's AUTOSPC), dependent (the rigid motion of an RBE2's independent
//! node; the least-squares rigid motion of an RBE3's sources, MSC Nastran Quick Reference
//! Guide, RBE3), or independent. The stiffness and mass the eigensolver sees are Cᵀ K C and
//! Cᵀ M C; mode shapes come back as C x_r, so every consumer keeps seeing body-axis DOFs.

use super::Mesh;

/// x_body = C x_r.
///
/// Invariants: `rows.len() == mesh.ndof()`; every index in `rows` is below `n`;
/// `owner.len() == n`; `selection` is true exactly when every row is empty or one entry
/// `(i, 1.0)` and the indices grow with the row (then C keeps DOFs in the mesh's order).
#[derive(Clone, Debug)]
pub struct Reduction {
    /// Per mesh DOF: (independent coordinate, coefficient).
    pub rows: Vec<Vec<(usize, f64)>>,
    /// Number of independent coordinates.
    pub n: usize,
    /// Per independent coordinate: its node and component (in the node's displacement axes).
    pub owner: Vec<(usize, usize)>,
    pub selection: bool,
}

/// Why the constraints cannot be applied.
#[derive(Clone, Debug, PartialEq)]
pub enum ReductionError {
    /// A component made dependent by two rigid/interpolation elements, or by one of them and
    /// a single-point constraint. `what`: the two elements as the user knows them.
    Overconstrained { node: usize, component: usize, what: String },
    /// Rigid elements depend on each other in a cycle through this node.
    Cycle { node: usize },
    /// An RBE3 whose sources cannot give its reference node's rotations (all on a line, or
    /// fewer than needed).
    Undetermined { element: usize },
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum State {
    Free,
    Held,
    Rigid(usize),
    Interp(usize),
}

type Combo = Vec<(usize, f64)>;

fn add_to(acc: &mut Combo, w: f64, x: &Combo) {
    if w == 0.0 {
        return;
    }
    for &(i, c) in x {
        match acc.iter_mut().find(|(j, _)| *j == i) {
            Some(e) => e.1 += w * c,
            None => acc.push((i, w * c)),
        }
    }
}

impl Mesh {
    /// The rows of a node's displacement axes in body coordinates (identity without its own).
    pub fn node_axes(&self, node: usize) -> [[f64; 3]; 3] {
        self.dof_axes.iter().find(|(n, _)| *n == node).map_or([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], |(_, r)| *r)
    }

    /// Whether the mesh is only beams and lumped masses on body-axis DOFs, held at whole nodes
    /// (the classical beam path: C is a selection).
    pub fn is_plain(&self) -> bool {
        self.rods.is_empty()
            && self.shells.is_empty()
            && self.springs.is_empty()
            && self.rigid.is_empty()
            && self.interpolation.is_empty()
            && self.spc.is_empty()
            && self.dof_axes.is_empty()
    }
}

/// Builds C for the mesh with the nodes `held` clamped (all components), its single-point
/// constraints and its rigid and interpolation elements; `unstiff` lists components to hold
/// besides (node, component: those without stiffness, see [`super::Mesh::unstiffened`]).
pub fn build(mesh: &Mesh, held: &[usize], unstiff: &[(usize, usize)]) -> Result<Reduction, ReductionError> {
    let p = mesh.per_node();
    let nn = mesh.nodes.len();
    let mut state = vec![State::Free; nn * p];
    let mut cause: Vec<String> = vec![String::new(); nn * p];
    let mut set = |state: &mut Vec<State>, node: usize, c: usize, s: State, why: String| -> Result<(), ReductionError> {
        let k = node * p + c;
        match (state[k], s) {
            (State::Free, _) => {
                state[k] = s;
                cause[k] = why;
                Ok(())
            }
            (State::Held, State::Held) => Ok(()),
            _ => Err(ReductionError::Overconstrained { node, component: c, what: format!("{} and {why}", cause[k]) }),
        }
    };
    for &n in held {
        for c in 0..p {
            set(&mut state, n, c, State::Held, "a held node".into())?;
        }
    }
    for &(n, d) in &mesh.spc {
        for c in d.iter().filter(|&c| c < p) {
            set(&mut state, n, c, State::Held, "a single-point constraint".into())?;
        }
    }
    for (e, r) in mesh.rigid.iter().enumerate() {
        for &d in &r.dependent {
            for c in r.dofs.iter().filter(|&c| c < p) {
                set(&mut state, d, c, State::Rigid(e), format!("rigid element {}", e + 1))?;
            }
        }
    }
    for (e, r) in mesh.interpolation.iter().enumerate() {
        for c in r.dofs.iter().filter(|&c| c < p) {
            set(&mut state, r.reference, c, State::Interp(e), format!("interpolation element {}", e + 1))?;
        }
    }
    for &(n, c) in unstiff {
        if state[n * p + c] == State::Free {
            state[n * p + c] = State::Held;
        }
    }
    // Number the independent components node by node.
    let mut index = vec![usize::MAX; nn * p];
    let mut owner = Vec::new();
    for (k, s) in state.iter().enumerate() {
        if *s == State::Free {
            index[k] = owner.len();
            owner.push((k / p, k % p));
        }
    }
    let mut r = Resolver { mesh, p, state: &state, index: &index, memo: vec![None; nn * p], visiting: vec![false; nn] };
    let mut rows = Vec::with_capacity(nn * p);
    for node in 0..nn {
        let local: Vec<Combo> = (0..p).map(|c| r.local(node, c)).collect::<Result<_, _>>()?;
        if p == 3 {
            rows.extend(local);
            continue;
        }
        let a = mesh.node_axes(node);
        for block in 0..2 {
            for body in 0..3 {
                let mut acc = Combo::new();
                for (c, row) in a.iter().enumerate() {
                    add_to(&mut acc, row[body], &local[3 * block + c]);
                }
                acc.retain(|&(_, v)| v != 0.0);
                rows.push(acc);
            }
        }
    }
    let mut last = None;
    let selection = rows.iter().all(|row| match row.as_slice() {
        [] => true,
        [(i, c)] if *c == 1.0 && last.is_none_or(|l| *i > l) => {
            last = Some(*i);
            true
        }
        _ => false,
    });
    Ok(Reduction { rows, n: owner.len(), owner, selection })
}

/// u + θ × r on combinations: θ × r = (θy rz − θz ry, θz rx − θx rz, θx ry − θy rx).
fn rigid_link(u: [Combo; 3], th: &[Combo; 3], r: [f64; 3]) -> [Combo; 3] {
    let mut v = u;
    add_to(&mut v[0], r[2], &th[1]);
    add_to(&mut v[0], -r[1], &th[2]);
    add_to(&mut v[1], r[0], &th[2]);
    add_to(&mut v[1], -r[2], &th[0]);
    add_to(&mut v[2], r[1], &th[0]);
    add_to(&mut v[2], -r[0], &th[1]);
    v
}

struct Resolver<'m> {
    mesh: &'m Mesh,
    p: usize,
    state: &'m [State],
    index: &'m [usize],
    memo: Vec<Option<Combo>>,
    visiting: Vec<bool>,
}

impl Resolver<'_> {
    /// Component c of a node, in its displacement axes, over the independent coordinates.
    fn local(&mut self, node: usize, c: usize) -> Result<Combo, ReductionError> {
        let k = node * self.p + c;
        if let Some(x) = &self.memo[k] {
            return Ok(x.clone());
        }
        let x = match self.state[k] {
            State::Free => vec![(self.index[k], 1.0)],
            State::Held => vec![],
            State::Rigid(e) => {
                if self.visiting[node] {
                    return Err(ReductionError::Cycle { node });
                }
                self.visiting[node] = true;
                let x = self.rigid(e, node, c)?;
                self.visiting[node] = false;
                x
            }
            State::Interp(e) => {
                if self.visiting[node] {
                    return Err(ReductionError::Cycle { node });
                }
                self.visiting[node] = true;
                let x = self.interp(e, node, c)?;
                self.visiting[node] = false;
                x
            }
        };
        self.memo[k] = Some(x.clone());
        Ok(x)
    }

    /// A node's translation (block 0) or rotation (block 1) in body axes.
    fn body(&mut self, node: usize, block: usize) -> Result<[Combo; 3], ReductionError> {
        let a = self.mesh.node_axes(node);
        let local: Vec<Combo> = (0..3).map(|c| self.local(node, 3 * block + c)).collect::<Result<_, _>>()?;
        Ok([0, 1, 2].map(|b| {
            let mut acc = Combo::new();
            for c in 0..3 {
                add_to(&mut acc, a[c][b], &local[c]);
            }
            acc
        }))
    }

    /// Projects body-axis combinations onto component c of the node's displacement axes.
    fn to_local(&self, node: usize, c: usize, v: &[Combo; 3]) -> Combo {
        let row = self.mesh.node_axes(node)[c % 3];
        let mut acc = Combo::new();
        for b in 0..3 {
            add_to(&mut acc, row[b], &v[b]);
        }
        acc
    }

    /// u_d = u_i + θ_i × (x_d − x_i), θ_d = θ_i.
    fn rigid(&mut self, e: usize, node: usize, c: usize) -> Result<Combo, ReductionError> {
        let i = self.mesh.rigid[e].independent;
        let th = self.body(i, 1)?;
        if c >= 3 {
            return Ok(self.to_local(node, c, &th));
        }
        let u = self.body(i, 0)?;
        let r = [0, 1, 2].map(|a| self.mesh.nodes[node][a] - self.mesh.nodes[i][a]);
        Ok(self.to_local(node, c, &rigid_link(u, &th, r)))
    }

    /// The weighted least-squares rigid motion (ū, θ) of the sources' translations about their
    /// weighted centroid c: u_i ≈ ū + θ × (x_i − c); the reference node moves with it.
    fn interp(&mut self, e: usize, node: usize, comp: usize) -> Result<Combo, ReductionError> {
        let el = &self.mesh.interpolation[e];
        let sources: Vec<(usize, f64)> = el.sources.iter().map(|&(n, w, _)| (n, w)).collect();
        let wsum: f64 = sources.iter().map(|s| s.1).sum();
        if wsum <= 0.0 {
            return Err(ReductionError::Undetermined { element: e });
        }
        let x = &self.mesh.nodes;
        let c = [0, 1, 2].map(|a| sources.iter().map(|&(n, w)| w * x[n][a]).sum::<f64>() / wsum);
        let mut ubar: [Combo; 3] = Default::default();
        let mut us = Vec::new();
        for &(n, w) in &sources {
            let u = self.body(n, 0)?;
            for a in 0..3 {
                add_to(&mut ubar[a], w / wsum, &u[a]);
            }
            us.push(u);
        }
        // Normal equations for θ: (Σ w [r]ₓᵀ[r]ₓ) θ = Σ w r × (u_i − ū), with
        // [r]ₓᵀ[r]ₓ = |r|² I − r rᵀ.
        let mut a = nalgebra::Matrix3::<f64>::zeros();
        let mut rhs: [Combo; 3] = Default::default();
        for (&(n, w), u) in sources.iter().zip(&us) {
            let r = [0, 1, 2].map(|k| x[n][k] - c[k]);
            let rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
            for p in 0..3 {
                for q in 0..3 {
                    a[(p, q)] += w * (if p == q { rr } else { 0.0 } - r[p] * r[q]);
                }
            }
            // r × u: (ry uz − rz uy, rz ux − rx uz, rx uy − ry ux); the ū part sums to zero
            // about the weighted centroid.
            add_to(&mut rhs[0], w * r[1], &u[2]);
            add_to(&mut rhs[0], -w * r[2], &u[1]);
            add_to(&mut rhs[1], w * r[2], &u[0]);
            add_to(&mut rhs[1], -w * r[0], &u[2]);
            add_to(&mut rhs[2], w * r[0], &u[1]);
            add_to(&mut rhs[2], -w * r[1], &u[0]);
        }
        let needs_rotation = comp >= 3 || (0..3).any(|k| (x[node][k] - c[k]).abs() > 0.0);
        let mut th: [Combo; 3] = Default::default();
        if needs_rotation {
            let scale = a.diagonal().max().max(f64::MIN_POSITIVE);
            let sv = a.symmetric_eigenvalues();
            if sv.min() <= 1e-10 * scale {
                return Err(ReductionError::Undetermined { element: e });
            }
            let inv = a.try_inverse().ok_or(ReductionError::Undetermined { element: e })?;
            for p in 0..3 {
                for q in 0..3 {
                    add_to(&mut th[p], inv[(p, q)], &rhs[q]);
                }
            }
        }
        if comp >= 3 {
            return Ok(self.to_local(node, comp, &th));
        }
        let r = [0, 1, 2].map(|k| x[node][k] - c[k]);
        Ok(self.to_local(node, comp, &rigid_link(ubar, &th, r)))
    }
}

impl Reduction {
    /// C x_r: the mesh DOFs of independent coordinates.
    pub fn expand(&self, x: &[f64]) -> Vec<f64> {
        self.rows.iter().map(|row| row.iter().map(|&(i, c)| c * x[i]).sum()).collect()
    }

    /// The independent coordinates of a mesh vector that satisfies the constraints (a
    /// rigid-body field, a mode): each coordinate's component read at its node.
    pub fn gather(&self, mesh: &Mesh, x: &[f64]) -> Vec<f64> {
        let p = mesh.per_node();
        self.owner
            .iter()
            .map(|&(node, c)| {
                if p == 3 {
                    return x[node * p + c];
                }
                let row = mesh.node_axes(node)[c % 3];
                let o = node * p + 3 * (c / 3);
                row[0] * x[o] + row[1] * x[o + 1] + row[2] * x[o + 2]
            })
            .collect()
    }
}

//! Modal reduction of a beam mesh: boundary conditions, normal modes (optionally of a
//! structure rotating at constant speed, with centrifugal stiffening and softening),
//! Craig–Bampton interface modes, and the modal kinetic energy by region.
//!
//! Component modes (Craig & Bampton 1968; seed 000 §3; Shabana, *Dynamics of Multibody
//! Systems*, 2013, ch. 5): with nodes clamped, the fixed-interface normal modes; with interface
//! nodes besides, the static constraint modes of those nodes as well, the whole basis then
//! re-orthogonalised by the reduced eigenproblem so that the modal mass is I and the modal
//! stiffness diag(ω²). Without a clamped node (free-free), the elastic modes, M-orthogonal to
//! the rigid-body fields (so the body frame is a mean-axis frame to first order).

use super::eigen::{self, EigenError};
use super::skyline::Skyline;
use super::{restrict, Mesh};
use nalgebra::DMatrix;

/// What the reduction keeps.
#[derive(Clone, Debug, PartialEq)]
pub struct ModalSpec {
    /// Number of normal modes (the lowest), or all below `cutoff`.
    pub count: Option<usize>,
    /// Frequency cutoff \[rad/s\].
    pub cutoff: Option<f64>,
    /// Clamped nodes (all their DOFs held). Empty: free-free.
    pub clamped: Vec<usize>,
    /// Craig–Bampton interface nodes (held for the normal modes; one static mode per DOF).
    pub interface: Vec<usize>,
}

/// Constant rotation of the structure about an axis through the body origin, for the modes
/// of a rotating beam (the centrifugal stiffening of the axial load field and the centrifugal
/// softening of the displacements normal to the axis; Coriolis coupling is not in a real
/// eigenproblem — the linearization of the multibody model has it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rotation {
    /// \[rad/s\]
    pub speed: f64,
    /// Unit axis in the body frame.
    pub axis: [f64; 3],
}

/// The modal basis of a body.
///
/// Invariants: `shapes[k]` has `mesh.ndof()` entries (zero at clamped DOFs), Φᵀ M Φ = I and
/// Φᵀ K Φ = diag(ω²) (Φᵀ (K + K_G − Ω² M⊥) Φ under rotation); `frequencies` ascending.
#[derive(Clone, Debug)]
pub struct ModalBasis {
    /// ω \[rad/s\] per mode.
    pub frequencies: Vec<f64>,
    /// Mass-normalised shapes over all mesh DOFs.
    pub shapes: Vec<Vec<f64>>,
    /// Rigid-body fields removed (free-free).
    pub rigid_removed: usize,
    /// Subspace iterations used.
    pub iterations: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ModalError {
    /// More modes requested than the held mesh has DOFs.
    TooManyModes {
        requested: usize,
        available: usize,
    },
    /// The stiffness matrix is singular on the held DOFs (a mesh in pieces).
    NotHeld,
    NotConverged {
        iterations: usize,
    },
    /// Under rotation the structure lost stiffness (a mode with ω² ≤ 0: it buckles).
    Unstable {
        mode: usize,
    },
}

/// DOF map keeping the DOFs of nodes not in `held`: (kept index per global DOF, count).
pub fn keep_map(mesh: &Mesh, held: &[usize]) -> (Vec<Option<usize>>, usize) {
    let p = mesh.per_node();
    let mut map = vec![None; mesh.ndof()];
    let mut n = 0;
    for node in 0..mesh.nodes.len() {
        if held.contains(&node) {
            continue;
        }
        for k in 0..p {
            map[node * p + k] = Some(n);
            n += 1;
        }
    }
    (map, n)
}

/// A global vector's kept entries.
fn gather(map: &[Option<usize>], n: usize, x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; n];
    for (g, m) in map.iter().enumerate() {
        if let Some(i) = m {
            out[*i] = x[g];
        }
    }
    out
}

fn expand(map: &[Option<usize>], x: &[f64]) -> Vec<f64> {
    map.iter().map(|m| m.map_or(0.0, |i| x[i])).collect()
}

/// Axial forces of the elements under a centrifugal field (Ω² × distance from the axis, with
/// the consistent loads M a), from the static solution with the held nodes fixed.
pub fn centrifugal_axial_forces(mesh: &Mesh, held: &[usize], rot: &Rotation) -> Result<Vec<f64>, ModalError> {
    let (w2, e) = (rot.speed * rot.speed, rot.axis);
    // Ω² (x − (x·e)e).
    Ok(HeldStatics::new(mesh, held)?.axial_forces(&|x| {
        let d = x[0] * e[0] + x[1] * e[1] + x[2] * e[2];
        [0, 1, 2].map(|c| w2 * (x[c] - d * e[c]))
    }))
}

/// Static solutions of a mesh with nodes held, under body-force fields: the factor of the
/// held stiffness, kept for several load cases.
pub struct HeldStatics<'m> {
    mesh: &'m Mesh,
    map: Vec<Option<usize>>,
    m: Skyline,
    factor: Skyline,
}

impl<'m> HeldStatics<'m> {
    pub fn new(mesh: &'m Mesh, held: &[usize]) -> Result<HeldStatics<'m>, ModalError> {
        let (map, n) = keep_map(mesh, held);
        let (k, m) = mesh.assemble_kept(&map, n);
        let factor = k.cholesky().ok_or(ModalError::NotHeld)?;
        Ok(HeldStatics { mesh, map, m, factor })
    }

    /// Element axial forces \[N\] under the acceleration field `field(x)` \[m/s²\] (a body
    /// force per unit mass), from the consistent loads M a.
    pub fn axial_forces(&self, field: &dyn Fn(&[f64; 3]) -> [f64; 3]) -> Vec<f64> {
        let mesh = self.mesh;
        let (p, dims) = (mesh.per_node(), if mesh.planar { 2 } else { 3 });
        let mut a = vec![0.0; mesh.ndof()];
        for (node, x) in mesh.nodes.iter().enumerate() {
            let f = field(x);
            a[node * p..node * p + dims].copy_from_slice(&f[..dims]);
        }
        let ar = gather(&self.map, self.m.n, &a);
        let mut u = vec![0.0; self.m.n];
        self.m.mul_block(&ar, 1, &mut u);
        self.factor.solve_block(&mut u, 1);
        mesh.axial_forces(&expand(&self.map, &u))
    }
}

/// Centrifugal softening −Ω² M⊥: the mass matrix on the translations normal to the axis.
fn softening(mesh: &Mesh, mt: &[(usize, usize, f64)], rot: &Rotation) -> Vec<(usize, usize, f64)> {
    let p = mesh.per_node();
    let dims = if mesh.planar { 2 } else { 3 };
    let e = rot.axis;
    // P = I − e eᵀ on each node's translations; M⊥ = Pᵀ M P restricted to translations.
    let proj = |c: usize, d: usize| -> f64 { (if c == d { 1.0 } else { 0.0 }) - e[c] * e[d] };
    let mut out = Vec::new();
    let w2 = rot.speed * rot.speed;
    for &(i, j, v) in mt {
        let (ci, cj) = (i % p, j % p);
        if ci >= dims || cj >= dims {
            continue;
        }
        let (ni, nj) = (i - ci, j - cj);
        for a in 0..dims {
            for b in 0..dims {
                let w = proj(a, ci) * proj(cj, b);
                if w != 0.0 {
                    out.push((ni + a, nj + b, -w2 * w * v));
                }
            }
        }
    }
    out
}

/// Rayleigh quotient of a shape (`full`: all DOFs; `kept`: the same on the kept DOFs), with
/// the strain energy from the element strains (see [`super::beam::strain_energy`]) plus the
/// geometric and softening terms.
fn rayleigh(mesh: &Mesh, full: &[f64], kept: &[f64], extra: &[(usize, usize, f64)], m: &Skyline) -> f64 {
    let quad: f64 = extra.iter().map(|&(i, j, v)| full[i] * v * full[j]).sum();
    (2.0 * mesh.strain_energy(full) + quad) / m.quadratic(kept)
}

/// Normal modes of the mesh held at `held` (all DOFs of those nodes), optionally rotating.
pub fn normal_modes(mesh: &Mesh, held: &[usize], count: usize, rotation: Option<&Rotation>) -> Result<ModalBasis, ModalError> {
    let (map, n) = keep_map(mesh, held);
    let (mut k, m) = mesh.assemble_kept(&map, n);
    let rigid = if held.is_empty() { mesh.rigid_modes() } else { vec![] };
    let available = n.saturating_sub(rigid.len());
    if count > available {
        return Err(ModalError::TooManyModes { requested: count, available });
    }
    let mut extra = Vec::new();
    if let Some(r) = rotation.filter(|r| r.speed != 0.0) {
        let forces = centrifugal_axial_forces(mesh, held, r)?;
        let (_, mt) = mesh.assemble();
        extra = mesh.geometric(&forces);
        extra.extend(softening(mesh, &mt, r));
        for &(i, j, v) in &extra {
            if let (Some(i), Some(j)) = (map[i], map[j]) {
                if j <= i {
                    k.add(i, j, v);
                }
            }
        }
    }
    // Shift: 0 for a held structure (K positive definite); for a free one, below the first
    // elastic eigenvalue, estimated from the same mesh clamped at its first node (a free-free
    // uniform beam's first frequency is 6.4 times the cantilever's); under rotation by Ω²
    // (the softening is at most −Ω² M).
    let w2 = rotation.map_or(0.0, |r| r.speed * r.speed);
    let shift = if held.is_empty() {
        let c = normal_modes(mesh, &[0], 1, None)?;
        -0.5 * c.frequencies[0].powi(2) - w2
    } else {
        -w2
    };
    let deflate: Vec<Vec<f64>> = rigid.iter().map(|r| gather(&map, n, r)).collect();
    // 1e-10 on the eigenvalues leaves ~1e-5 in the vectors, and the energy Rayleigh quotient
    // below turns that into ~1e-10 in the frequencies; the round-off floor of the iteration
    // itself can be 1e-12 (axially stiff beams), so a tighter test might not terminate.
    let e = eigen::lowest(&k, &m, count, shift, &deflate, 1e-10).map_err(|e| match e {
        EigenError::NotPositive => ModalError::NotHeld,
        EigenError::NotConverged { iterations } => ModalError::NotConverged { iterations },
    })?;
    let mut frequencies = Vec::with_capacity(count);
    let mut shapes = Vec::with_capacity(count);
    for (i, v) in e.vectors.iter().enumerate() {
        let full = expand(&map, v);
        let lam = rayleigh(mesh, &full, v, &extra, &m);
        if lam <= 0.0 {
            return Err(ModalError::Unstable { mode: i });
        }
        frequencies.push(lam.sqrt());
        shapes.push(clean_shape(full));
    }
    Ok(ModalBasis { frequencies, shapes, rigid_removed: rigid.len(), iterations: e.iterations })
}

/// Entries below 1e-13 of a shape's largest are round-off of the eigensolver (the axial part
/// of a straight beam's bending mode): exact zeros keep the equations free of noise terms.
fn clean_shape(mut x: Vec<f64>) -> Vec<f64> {
    let m = x.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    x.iter_mut().filter(|v| v.abs() < 1e-13 * m).for_each(|v| *v = 0.0);
    x
}

/// The modal basis of a flexible body by its specification: normal modes (count or cutoff)
/// and, with interface nodes, Craig–Bampton constraint modes, re-orthogonalised.
pub fn reduce(mesh: &Mesh, spec: &ModalSpec) -> Result<ModalBasis, ModalError> {
    let mut held: Vec<usize> = spec.clamped.clone();
    held.extend(spec.interface.iter().copied().filter(|i| !spec.clamped.contains(i)));
    let (_, n) = keep_map(mesh, &held);
    // Rigid-body fields of a free mesh: 3 planar, 6 spatial (= DOFs per node).
    let rigid = if held.is_empty() { mesh.per_node() } else { 0 };
    let available = n.saturating_sub(rigid);
    let mut basis = match (spec.count, spec.cutoff) {
        (Some(c), _) => normal_modes(mesh, &held, c, None)?,
        (None, Some(w)) => {
            // Double the count until the last mode found is above the cutoff.
            let mut c = 4.min(available);
            loop {
                let b = normal_modes(mesh, &held, c, None)?;
                if b.frequencies.last().is_some_and(|&f| f > w) || c >= available {
                    let keep = b.frequencies.iter().take_while(|&&f| f <= w).count();
                    let mut b = b;
                    b.frequencies.truncate(keep);
                    b.shapes.truncate(keep);
                    break b;
                }
                c = (2 * c).min(available);
            }
        }
        (None, None) => normal_modes(mesh, &held, 0, None)?,
    };
    let interface: Vec<usize> = spec.interface.iter().copied().filter(|i| !spec.clamped.contains(i)).collect();
    if interface.is_empty() {
        return Ok(basis);
    }
    // Static constraint modes: unit displacement of each interface DOF, the other interface
    // DOFs held, the clamped nodes fixed, the rest relaxed: x_i = −K_ii⁻¹ K_ib e_b.
    let p = mesh.per_node();
    let (map, ni) = keep_map(mesh, &held);
    let (kt, mt) = mesh.assemble();
    let kii = restrict(&kt, &map, ni);
    let factor = kii.cholesky().ok_or(ModalError::NotHeld)?;
    let mut columns: Vec<Vec<f64>> = basis.shapes.clone();
    for &node in &interface {
        for d in 0..p {
            let b = node * p + d;
            let mut rhs = vec![0.0; ni];
            for &(i, j, v) in &kt {
                if j == b {
                    if let Some(r) = map[i] {
                        rhs[r] -= v;
                    }
                }
            }
            factor.solve_block(&mut rhs, 1);
            let mut full = expand(&map, &rhs);
            full[b] = 1.0;
            columns.push(full);
        }
    }
    // Reduced eigenproblem on span(columns): Kr z = λ Mr z.
    let nc = columns.len();
    let quad = |t: &[(usize, usize, f64)], a: &[f64], b: &[f64]| t.iter().map(|&(i, j, v)| a[i] * v * b[j]).sum::<f64>();
    let kr = DMatrix::from_fn(nc, nc, |i, j| quad(&kt, &columns[i], &columns[j]));
    let mr = DMatrix::from_fn(nc, nc, |i, j| quad(&mt, &columns[i], &columns[j]));
    let kr = (&kr + kr.transpose()) * 0.5;
    let mr = (&mr + mr.transpose()) * 0.5;
    let chol = mr.cholesky().ok_or(ModalError::NotHeld)?;
    let linv = chol.l().try_inverse().ok_or(ModalError::NotHeld)?;
    let c = &linv * kr * linv.transpose();
    let eig = ((&c + c.transpose()) * 0.5).symmetric_eigen();
    let z = linv.transpose() * &eig.eigenvectors;
    let mut order: Vec<usize> = (0..nc).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    basis.frequencies = order.iter().map(|&o| eig.eigenvalues[o].max(0.0).sqrt()).collect();
    basis.shapes = order
        .iter()
        .map(|&o| {
            let mut v = vec![0.0; mesh.ndof()];
            for (src, col) in columns.iter().enumerate() {
                let w = z[(src, o)];
                v.iter_mut().zip(col).for_each(|(a, b)| *a += w * b);
            }
            clean_shape(v)
        })
        .collect();
    Ok(basis)
}

/// Modal kinetic energy by region (seed 001, Table 2): for each mode, the share φᵀ M_r φ of
/// each region (mass-normalised shapes, so the shares of a mode sum to 1 with the rest).
/// Rows: modes; columns: regions, then the part in no region.
pub fn kinetic_energy_by_region(mesh: &Mesh, basis: &ModalBasis) -> Vec<Vec<f64>> {
    let (_, mt) = mesh.assemble();
    let regions: Vec<Vec<(usize, usize, f64)>> = (0..mesh.regions.len()).map(|r| mesh.region_mass(r)).collect();
    basis
        .shapes
        .iter()
        .map(|x| {
            let quad = |t: &[(usize, usize, f64)]| t.iter().map(|&(i, j, v)| x[i] * v * x[j]).sum::<f64>();
            let total = quad(&mt);
            let mut row: Vec<f64> = regions.iter().map(|t| quad(t) / total).collect();
            let rest = 1.0 - row.iter().sum::<f64>();
            row.push(if rest.abs() < 1e-12 { 0.0 } else { rest });
            row
        })
        .collect()
}

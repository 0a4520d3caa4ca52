//! Forward dynamics by the articulated-body algorithm, in body coordinates.
//!
//! u̇ = M⁻¹ (Q − C) without forming M: velocities outwards, articulated inertias and bias
//! forces inwards, accelerations outwards (Featherstone, *Rigid Body Dynamics Algorithms*,
//! §7.3, Table 7.1). Every quantity of body i is in its own frame about its origin, and the
//! transforms between neighbours carry only rotations and link-sized offsets, so the error of
//! u̇ follows the local conditioning of each joint rather than the global condition number of
//! M — which grows like N⁴ for an N-link chain in joint angles (the composite-rigid-body mass
//! matrix plus Cholesky loses about eight digits at N = 64; this algorithm keeps them).
//! It is also O(N): its tape grows linearly with the number of bodies.
//!
//! Gravity enters as an acceleration −g of the ground. Spatial vectors are \[angular; linear\];
//! inertias are symmetric 6×6 \[\[A, B\], \[Bᵀ, C\]\].

use super::dynamics::dot6;
use super::kinematics::{JointMotion, Spatial};
use crate::eqn::{Dag, NodeId};
use crate::kinds::sym::{add3, cross3, mat_vec, scale3, sub3, transpose};
use crate::kinds::{Mat3, Vec3};
use crate::model::Model;

type M6 = [[NodeId; 6]; 6];

fn ang(v: &Spatial) -> Vec3 {
    [v[0], v[1], v[2]]
}

fn lin(v: &Spatial) -> Vec3 {
    [v[3], v[4], v[5]]
}

fn join(a: Vec3, b: Vec3) -> Spatial {
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

/// Motion vector from the parent's frame to the child's: \[E ω; E (v − t × ω)\], E = R_relᵀ.
fn motion_to_child(dag: &mut Dag, m: &JointMotion, v: &Spatial) -> Spatial {
    let e = transpose(&m.rel_rot);
    let w = ang(v);
    let tw = cross3(dag, &m.rel_pos, &w);
    let vo = sub3(dag, &lin(v), &tw);
    join(mat_vec(dag, &e, &w), mat_vec(dag, &e, &vo))
}

/// Force vector from the child's frame to the parent's: \[R n + t × R f; R f\].
fn force_to_parent(dag: &mut Dag, m: &JointMotion, f: &Spatial) -> Spatial {
    let n = mat_vec(dag, &m.rel_rot, &ang(f));
    let ff = mat_vec(dag, &m.rel_rot, &lin(f));
    let tf = cross3(dag, &m.rel_pos, &ff);
    join(add3(dag, &n, &tf), ff)
}

fn mat3(dag: &mut Dag, a: &Mat3, b: &Mat3) -> Mat3 {
    crate::kinds::sym::mat_mul(dag, a, b)
}

/// t× · M (each column crossed with t).
fn skew_left(dag: &mut Dag, t: &Vec3, m: &Mat3) -> Mat3 {
    let mut out = [[Dag::ZERO; 3]; 3];
    for c in 0..3 {
        let col = [m[0][c], m[1][c], m[2][c]];
        let x = cross3(dag, t, &col);
        for r in 0..3 {
            out[r][c] = x[r];
        }
    }
    out
}

fn blocks(i: &M6) -> (Mat3, Mat3, Mat3) {
    let b = |r0: usize, c0: usize| std::array::from_fn(|r| std::array::from_fn(|c| i[r0 + r][c0 + c]));
    (b(0, 0), b(0, 3), b(3, 3))
}

fn from_blocks(a: &Mat3, b: &Mat3, c: &Mat3) -> M6 {
    std::array::from_fn(|r| {
        std::array::from_fn(|col| match (r < 3, col < 3) {
            (true, true) => a[r][col],
            (true, false) => b[r][col - 3],
            (false, true) => b[col][r - 3],
            (false, false) => c[r - 3][col - 3],
        })
    })
}

fn madd(dag: &mut Dag, a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|r| std::array::from_fn(|c| dag.add(a[r][c], b[r][c])))
}

/// Inertia from the child's frame to the parent's, Xᵀ I X: rotate the blocks, then shift by t:
/// A' + t× B'ᵀ − B' t× − t× C' t×, B' + t× C', C'. A and C are symmetric, so only their upper
/// triangles are computed (and t× B'ᵀ − B' t× = P + Pᵀ with P = t× B'ᵀ).
fn inertia_to_parent(dag: &mut Dag, m: &JointMotion, i: &M6) -> M6 {
    let (a, b, c) = blocks(i);
    let r = m.rel_rot;
    let rt = transpose(&r);
    let rot_sym = |dag: &mut Dag, x: &Mat3| {
        let y = mat3(dag, &r, x);
        symmetric(|i, j| dot3_rows(dag, &y[i], &r[j]))
    };
    let (a, c) = (rot_sym(dag, &a), rot_sym(dag, &c));
    let b = {
        let y = mat3(dag, &r, &b);
        mat3(dag, &y, &rt)
    };
    let t = m.rel_pos;
    let p = skew_left(dag, &t, &transpose(&b));
    let tc = skew_left(dag, &t, &c);
    // Row i of (t× C') t× is (row i of t× C') × t.
    let tct: Vec<Vec3> = tc.iter().map(|row| cross3(dag, row, &t)).collect();
    let a2 = symmetric(|i, j| {
        let pp = dag.add(p[i][j], p[j][i]);
        let x = dag.add(a[i][j], pp);
        dag.sub(x, tct[i][j])
    });
    let b2 = madd(dag, &b, &tc);
    from_blocks(&a2, &b2, &c)
}

/// A symmetric 3×3 matrix from its upper triangle, computed row by row.
#[allow(clippy::needless_range_loop)] // (i, j) and (j, i) are both written
fn symmetric(mut f: impl FnMut(usize, usize) -> NodeId) -> Mat3 {
    let mut m = [[Dag::ZERO; 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            m[i][j] = f(i, j);
            m[j][i] = m[i][j];
        }
    }
    m
}

fn dot3_rows(dag: &mut Dag, a: &Vec3, b: &Vec3) -> NodeId {
    crate::kinds::sym::dot3(dag, a, b)
}

/// M v, one row at a time (no temporaries: this runs for every body and column).
fn m6v(dag: &mut Dag, m: &M6, v: &Spatial) -> Spatial {
    std::array::from_fn(|r| {
        let mut acc = Dag::ZERO;
        for c in 0..6 {
            let t = dag.mul(m[r][c], v[c]);
            acc = dag.add(acc, t);
        }
        acc
    })
}

/// v ×m m = \[ω × m_ω; ω × m_v + v × m_ω\].
fn cross_motion(dag: &mut Dag, v: &Spatial, m: &Spatial) -> Spatial {
    let a = cross3(dag, &ang(v), &ang(m));
    let b1 = cross3(dag, &ang(v), &lin(m));
    let b2 = cross3(dag, &lin(v), &ang(m));
    join(a, add3(dag, &b1, &b2))
}

/// v ×* f = \[ω × n + v × f; ω × f\].
fn cross_force(dag: &mut Dag, v: &Spatial, f: &Spatial) -> Spatial {
    let a1 = cross3(dag, &ang(v), &ang(f));
    let a2 = cross3(dag, &lin(v), &lin(f));
    let b = cross3(dag, &ang(v), &lin(f));
    join(add3(dag, &a1, &a2), b)
}

/// Rigid-body inertia about the body origin from mass, centre of mass c and inertia about it
/// (body axes): \[\[Ī + m(|c|² − c cᵀ), m c×\], \[−m c×, m 1\]\].
fn rigid_inertia(dag: &mut Dag, m: NodeId, c: &Vec3, ic: &Mat3) -> M6 {
    let cc = crate::kinds::sym::dot3(dag, c, c);
    let a: Mat3 = std::array::from_fn(|r| {
        std::array::from_fn(|k| {
            let crk = dag.mul(c[r], c[k]);
            let t = if r == k { dag.sub(cc, crk) } else { dag.neg(crk) };
            let mt = dag.mul(m, t);
            dag.add(ic[r][k], mt)
        })
    });
    let mc = scale3(dag, m, c);
    let b: Mat3 = [[Dag::ZERO, dag.neg(mc[2]), mc[1]], [mc[2], Dag::ZERO, dag.neg(mc[0])], [dag.neg(mc[1]), mc[0], Dag::ZERO]];
    let cm: Mat3 = std::array::from_fn(|r| std::array::from_fn(|k| if r == k { m } else { Dag::ZERO }));
    from_blocks(&a, &b, &cm)
}

/// Cholesky of a small symmetric matrix, as expressions: L and the pivots (before the root).
/// A 1×1 matrix is kept as it is (no root), so single-axis joints divide by D directly.
fn chol(dag: &mut Dag, d: &[Vec<NodeId>]) -> (Vec<Vec<NodeId>>, Vec<NodeId>) {
    let n = d.len();
    if n == 1 {
        return (vec![vec![d[0][0]]], vec![d[0][0]]);
    }
    let mut l = vec![vec![Dag::ZERO; n]; n];
    let mut piv = vec![Dag::ZERO; n];
    for j in 0..n {
        let t: Vec<NodeId> = (0..j).map(|k| dag.square(l[j][k])).collect();
        let s = dag.sum(t);
        let p = dag.sub(d[j][j], s);
        piv[j] = p;
        l[j][j] = dag.sqrt(p);
        for i in j + 1..n {
            let t: Vec<NodeId> = (0..j).map(|k| dag.mul(l[i][k], l[j][k])).collect();
            let s = dag.sum(t);
            let x = dag.sub(d[i][j], s);
            l[i][j] = dag.div(x, l[j][j]);
        }
    }
    (l, piv)
}

/// Solves L Lᵀ x = b (for a 1×1 "factor" D: x = b / D).
fn chol_solve(dag: &mut Dag, l: &[Vec<NodeId>], b: &[NodeId]) -> Vec<NodeId> {
    let n = b.len();
    if n == 1 {
        return vec![dag.div(b[0], l[0][0])];
    }
    let mut y = vec![Dag::ZERO; n];
    for i in 0..n {
        let t: Vec<NodeId> = (0..i).map(|k| dag.mul(l[i][k], y[k])).collect();
        let s = dag.sum(t);
        let x = dag.sub(b[i], s);
        y[i] = dag.div(x, l[i][i]);
    }
    let mut x = vec![Dag::ZERO; n];
    for i in (0..n).rev() {
        let t: Vec<NodeId> = (i + 1..n).map(|k| dag.mul(l[k][i], x[k])).collect();
        let s = dag.sum(t);
        let d = dag.sub(y[i], s);
        x[i] = dag.div(d, l[i][i]);
    }
    x
}

/// The accelerations and, per speed, the pivots of the joint-space articulated inertias
/// D_i = S_iᵀ I^A_i S_i (for a single-axis joint, D_i itself; else the pivots of its
/// Cholesky factorisation). D_i ≤ M_kk (articulated inertia never exceeds the composite one),
/// and M is singular where a pivot vanishes: the solver compares it with M_kk.
pub struct Solved {
    pub udot: Vec<NodeId>,
    pub pivots: Vec<NodeId>,
}

/// The articulated-body algorithm. `motions` are the joints' relative motions (tree order);
/// `ext` the external force on each body in its own frame about its origin; `tau` the
/// generalized joint forces (springs, dampers) per speed.
pub fn solve(model: &Model, dag: &mut Dag, motions: &[JointMotion], ext: &[Spatial], tau: &[NodeId], qdot: &[NodeId]) -> Solved {
    let nb = model.bodies.len();
    let nu = model.nu();
    let Rigid { cbias, mut ia, mut pa } = rigid_pass(model, dag, motions, ext, qdot);
    // Pass 2: articulated inertias and bias forces, from the leaves.
    let mut us: Vec<Vec<Spatial>> = vec![Vec::new(); nb];
    let mut dl: Vec<Vec<Vec<NodeId>>> = vec![Vec::new(); nb];
    let mut uu: Vec<Vec<NodeId>> = vec![Vec::new(); nb];
    let mut pivots = vec![Dag::ONE; nu];
    for i in (0..nb).rev() {
        let m = &motions[i];
        let cols: Vec<Spatial> = m.columns.iter().map(|(_, s)| *s).collect();
        let u_i: Vec<Spatial> = cols.iter().map(|s| m6v(dag, &ia[i], s)).collect();
        let d: Vec<Vec<NodeId>> = cols.iter().map(|s| u_i.iter().map(|u| dot6(dag, s, u)).collect()).collect();
        let small: Vec<NodeId> = m
            .columns
            .iter()
            .zip(&cols)
            .map(|((k, _), s)| {
                let sp = dot6(dag, s, &pa[i]);
                dag.sub(tau[*k], sp)
            })
            .collect();
        let (l, piv) = chol(dag, &d);
        for (n, (k, _)) in m.columns.iter().enumerate() {
            pivots[*k] = piv[n];
        }
        if let Some(p) = model.joints[i].parent {
            let body = Articulated { inertia: &ia[i], bias: &pa[i], cbias: &cbias[i], u: &u_i, l: &l, small: &small };
            let (ip, fp) = to_parent(dag, m, &body);
            ia[p] = std::array::from_fn(|r| std::array::from_fn(|c| dag.add(ia[p][r][c], ip[r][c])));
            pa[p] = std::array::from_fn(|c| dag.add(pa[p][c], fp[c]));
        }
        us[i] = u_i;
        dl[i] = l;
        uu[i] = small;
    }
    let udot = accelerations(model, dag, motions, &cbias, &us, &uu, &dl);
    Solved { udot, pivots }
}

/// Pass 1's results per body: velocity-product accelerations, rigid inertias and bias forces.
struct Rigid {
    cbias: Vec<Spatial>,
    ia: Vec<M6>,
    pa: Vec<Spatial>,
}

/// Pass 1, from the root: velocities, velocity-product accelerations, rigid inertias, bias
/// forces.
fn rigid_pass(model: &Model, dag: &mut Dag, motions: &[JointMotion], ext: &[Spatial], qdot: &[NodeId]) -> Rigid {
    let nb = model.bodies.len();
    let uvar = |dag: &mut Dag, k: usize| dag.var(crate::eqn::Var::U(k as u32));
    let mut vel: Vec<Spatial> = Vec::with_capacity(nb);
    let mut cbias: Vec<Spatial> = Vec::with_capacity(nb);
    let mut ia: Vec<M6> = Vec::with_capacity(nb);
    let mut pa: Vec<Spatial> = Vec::with_capacity(nb);
    for (i, j) in model.joints.iter().enumerate() {
        let m = &motions[i];
        let vp = match j.parent {
            Some(p) => motion_to_child(dag, m, &vel[p]),
            None => [Dag::ZERO; 6],
        };
        let mut vj = [Dag::ZERO; 6];
        for (k, s) in &m.columns {
            let u = uvar(dag, *k);
            vj = std::array::from_fn(|c| {
                let t = dag.mul(s[c], u);
                dag.add(vj[c], t)
            });
        }
        let v: Spatial = std::array::from_fn(|c| dag.add(vp[c], vj[c]));
        // For columns constant in the child frame c = v ×m (S u); columns that turn with the
        // joint's coordinates (universal, planar) add Ṡ u, their rate of change at fixed u.
        let mut c = cross_motion(dag, &v, &vj);
        let moving = m.columns.iter().any(|(_, s)| dag.depends_on(s, |x| matches!(x, crate::eqn::Var::Q(_))));
        if moving {
            let sdu = crate::eqn::deriv::time_derivative(dag, &vj, qdot, false);
            c = std::array::from_fn(|k| dag.add(c[k], sdu[k]));
        }
        cbias.push(c);
        let b = &model.bodies[i];
        let inertia = rigid_inertia(dag, b.mass, &b.com, &b.inertia);
        let iv = m6v(dag, &inertia, &v);
        let gyro = cross_force(dag, &v, &iv);
        pa.push(std::array::from_fn(|c| dag.sub(gyro[c], ext[i][c])));
        ia.push(inertia);
        vel.push(v);
    }
    Rigid { cbias, ia, pa }
}

/// A body's articulated quantities in pass 2: inertia and bias force, velocity-product
/// acceleration, U = I S, the Cholesky factor of D = Sᵀ U and u = τ − Sᵀ p.
struct Articulated<'a> {
    inertia: &'a M6,
    bias: &'a Spatial,
    cbias: &'a Spatial,
    u: &'a [Spatial],
    l: &'a [Vec<NodeId>],
    small: &'a [NodeId],
}

/// The articulated inertia and bias force a body passes to its parent, in the parent's frame.
fn to_parent(dag: &mut Dag, m: &JointMotion, b: &Articulated) -> (M6, Spatial) {
    let (u_i, l, small) = (b.u, b.l, b.small);
    // W = D⁻¹ Uᵀ (one solve per spatial component), Ia = I − U W, pa = p + Ia c + Wᵀ u.
    let nj = u_i.len();
    let mut w = vec![[Dag::ZERO; 6]; nj];
    for comp in 0..6 {
        let rhs: Vec<NodeId> = u_i.iter().map(|u| u[comp]).collect();
        let x = chol_solve(dag, l, &rhs);
        for n in 0..nj {
            w[n][comp] = x[n];
        }
    }
    // I − U D⁻¹ Uᵀ is symmetric: the upper triangle, mirrored.
    let mut iam: M6 = [[Dag::ZERO; 6]; 6];
    for r in 0..6 {
        for c in r..6 {
            let mut s = Dag::ZERO;
            for n in 0..nj {
                let t = dag.mul(u_i[n][r], w[n][c]);
                s = dag.add(s, t);
            }
            iam[r][c] = dag.sub(b.inertia[r][c], s);
            iam[c][r] = iam[r][c];
        }
    }
    let iac = m6v(dag, &iam, b.cbias);
    let wu: Spatial = std::array::from_fn(|c| {
        let t: Vec<NodeId> = (0..nj).map(|n| dag.mul(w[n][c], small[n])).collect();
        dag.sum(t)
    });
    let pam: Spatial = std::array::from_fn(|c| {
        let s = dag.add(b.bias[c], iac[c]);
        dag.add(s, wu[c])
    });
    (inertia_to_parent(dag, m, &iam), force_to_parent(dag, m, &pam))
}

/// Pass 3: accelerations outwards; the ground accelerates at −g. The speeds' rates.
fn accelerations(
    model: &Model,
    dag: &mut Dag,
    motions: &[JointMotion],
    cbias: &[Spatial],
    us: &[Vec<Spatial>],
    uu: &[Vec<NodeId>],
    dl: &[Vec<Vec<NodeId>>],
) -> Vec<NodeId> {
    let nb = model.bodies.len();
    let nu = model.nu();
    let g = model.gravity;
    let base = join([Dag::ZERO; 3], g.map(|x| dag.neg(x)));
    let mut acc: Vec<Spatial> = Vec::with_capacity(nb);
    let mut udot = vec![Dag::ZERO; nu];
    for (i, j) in model.joints.iter().enumerate() {
        let m = &motions[i];
        let ap = match j.parent {
            Some(p) => acc[p],
            None => base,
        };
        let at = motion_to_child(dag, m, &ap);
        let a1: Spatial = std::array::from_fn(|c| dag.add(at[c], cbias[i][c]));
        let rhs: Vec<NodeId> = us[i]
            .iter()
            .zip(&uu[i])
            .map(|(u, small)| {
                let ua = dot6(dag, u, &a1);
                dag.sub(*small, ua)
            })
            .collect();
        let qdd = if rhs.is_empty() { Vec::new() } else { chol_solve(dag, &dl[i], &rhs) };
        let mut a = a1;
        for ((k, s), x) in m.columns.iter().zip(&qdd) {
            udot[*k] = *x;
            a = std::array::from_fn(|c| {
                let t = dag.mul(s[c], *x);
                dag.add(a[c], t)
            });
        }
        acc.push(a);
    }
    udot
}

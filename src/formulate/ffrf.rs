//! Flexible bodies in the floating frame of reference (Shabana, *Dynamics of Multibody
//! Systems*, ch. 5; seed 000 eqs 1–9): the inertial loads of a body whose material points are
//! at p = x + Φ(x) η in a frame moving with the body's tree joint, on the DAG.
//!
//! With body-axis frame quantities a₀ (origin acceleration less gravity), ω, α and the
//! invariants of [`crate::fem::ffrf::Invariants`] (c = ∫ρp, J = ∫ρ(p·p 1 − p pᵀ), R_k = ∫ρ p φ_kᵀ,
//! N_kl = ∫ρ φ_k φ_lᵀ), Newton–Euler over the body's mass points gives
//!
//!   F = m a₀ + α × c + ω × (ω × c) + 2 ω × Σ s_k η̇_k + Σ s_k η̈_k
//!   N_O = c × a₀ + J α + ω × J ω + 2 (ω tr Q − Qᵀ ω) + Σ (∫ρ p × φ_k) η̈_k      (Q = Σ η̇_k R_k)
//!   r_k = s_k·a₀ + (∫ρ p × φ_k)·α + ωᵀ R_k ω − |ω|² tr R_k + 2 Σ_l η̇_l ω·(∫ρ φ_l × φ_k)
//!         + Σ_l tr(N_kl) η̈_l + ω_k² η_k + 2ζ_k ω_k η̇_k + (K_G η)_k
//!
//! plus the section rotary inertia (∫ I (ω + Ψη̇)): J gains Σ I, N_O gains Σ C_rot η̈ + ω ×
//! Σ C_rot η̇, r_k gains C_rot,k·α + Σ M_rot,kl η̈_l. Gravity enters as the uniform field in a₀.
//! K_G = Σ_j g_j K_G,j + Σ_ab W_ab K_G,ab is the modal geometric stiffness of the gravity and
//! centrifugal load fields (W = ωωᵀ − |ω|²1): the frame's own translational and angular
//! acceleration are left out of the stiffening load, which keeps the mass matrix symmetric.

// Index loops follow the formulas' indices (k, l over modes, c over components).
#![allow(clippy::needless_range_loop)]

use super::kinematics::{BodyKin, Spatial};
use super::newton_euler::Motion;
use crate::eqn::{Dag, NodeId, Var};
use crate::fem::ffrf::PAIRS;
use crate::kinds::sym::{add3, cross3, dot3, mat_vec, mat_vec_t, scale3, sub3};
use crate::kinds::{Mat3, Vec3};
use crate::model::flexible::FlexBody;

fn c3(dag: &mut Dag, v: &[f64; 3]) -> Vec3 {
    v.map(|x| dag.constant(x))
}

fn lin_comb(dag: &mut Dag, terms: &[(NodeId, Vec3)]) -> Vec3 {
    std::array::from_fn(|c| {
        let t: Vec<NodeId> = terms.iter().map(|(s, v)| dag.mul(*s, v[c])).collect();
        dag.sum(t)
    })
}

/// vee(A) = ∫ p × φ for A = ∫ p φᵀ: (A₁₂ − A₂₁, A₂₀ − A₀₂, A₀₁ − A₁₀).
fn vee(a: &[[f64; 3]; 3]) -> [f64; 3] {
    [a[1][2] - a[2][1], a[2][0] - a[0][2], a[0][1] - a[1][0]]
}

fn vee_node(dag: &mut Dag, a: &Mat3) -> Vec3 {
    [dag.sub(a[1][2], a[2][1]), dag.sub(a[2][0], a[0][2]), dag.sub(a[0][1], a[1][0])]
}

/// η and η̇ of a flexible body.
pub fn coordinates(dag: &mut Dag, f: &FlexBody) -> (Vec<NodeId>, Vec<NodeId>) {
    let eta = (0..f.n).map(|k| dag.var(Var::Q((f.q_offset + k) as u32))).collect();
    let rate = (0..f.n).map(|k| dag.var(Var::U((f.u_offset + k) as u32))).collect();
    (eta, rate)
}

/// The first moment c(η) = ∫ρ p \[kg·m\], body axes.
pub fn first_moment(dag: &mut Dag, f: &FlexBody, eta: &[NodeId]) -> Vec3 {
    let mut terms: Vec<(NodeId, Vec3)> = vec![(Dag::ONE, c3(dag, &f.inv.first))];
    terms.extend((0..f.n).map(|k| (eta[k], c3(dag, &f.inv.s[k]))));
    lin_comb(dag, &terms)
}

/// R_k(η) = ∫ρ p φ_kᵀ = R0_k + Σ_l η_l N_lk.
fn r_k(dag: &mut Dag, f: &FlexBody, k: usize, eta: &[NodeId]) -> Mat3 {
    std::array::from_fn(|r| {
        std::array::from_fn(|c| {
            let mut t = vec![dag.constant(f.inv.r0[k][r][c])];
            for (l, &e) in eta.iter().enumerate() {
                let v = f.inv.n[l][k][r][c];
                if v != 0.0 {
                    let cv = dag.constant(v);
                    t.push(dag.mul(cv, e));
                }
            }
            dag.sum(t)
        })
    })
}

/// J(η) = tr(P) 1 − P + Σ I_rot with P = P0 + Σ η_k (R0_k + R0_kᵀ) + Σ η_k η_l N_kl.
fn inertia(dag: &mut Dag, f: &FlexBody, eta: &[NodeId]) -> Mat3 {
    let p: Mat3 = std::array::from_fn(|r| {
        std::array::from_fn(|c| {
            let mut t = vec![dag.constant(f.inv.p0[r][c])];
            for k in 0..f.n {
                let v = f.inv.r0[k][r][c] + f.inv.r0[k][c][r];
                if v != 0.0 {
                    let cv = dag.constant(v);
                    t.push(dag.mul(cv, eta[k]));
                }
                for l in 0..f.n {
                    let v = f.inv.n[k][l][r][c];
                    if v != 0.0 {
                        let cv = dag.constant(v);
                        let ee = dag.mul(eta[k], eta[l]);
                        t.push(dag.mul(cv, ee));
                    }
                }
            }
            dag.sum(t)
        })
    });
    let tr = dag.sum([p[0][0], p[1][1], p[2][2]]);
    std::array::from_fn(|r| {
        std::array::from_fn(|c| {
            let d = if r == c { dag.sub(tr, p[r][c]) } else { dag.neg(p[r][c]) };
            let j = dag.constant(f.inv.j_rot[r][c]);
            dag.add(d, j)
        })
    })
}

/// The inertial wrench a flexible body requires from its joint, about the joint point P in
/// world axes \[N·m; N\], and its modal residuals (inertia, elastic, damping and geometric
/// stiffness) \[N·m per unit η\]. `a0` and `alpha` are the frame origin's acceleration and
/// the angular acceleration (world), `gravity` the world gravity.
#[allow(clippy::too_many_arguments)]
pub fn inertial_loads(
    dag: &mut Dag,
    f: &FlexBody,
    k: &BodyKin,
    a0: &Vec3,
    alpha: &Vec3,
    gravity: &Vec3,
    motion: Motion,
) -> (Spatial, Vec<NodeId>) {
    let n = f.n;
    let (eta, rate) = coordinates(dag, f);
    let dynamic = motion == Motion::Dynamic;
    let zero = [Dag::ZERO; 3];
    let acc: Vec<NodeId> = (0..n).map(|i| if dynamic { dag.var(Var::Ud((f.u_offset + i) as u32)) } else { Dag::ZERO }).collect();
    let rate: Vec<NodeId> = if dynamic { rate } else { vec![Dag::ZERO; n] };
    let rot = k.rot;
    let w = if dynamic { mat_vec_t(dag, &rot, &k.omega()) } else { zero };
    let al = if dynamic { mat_vec_t(dag, &rot, alpha) } else { zero };
    let a_rel = sub3(dag, a0, gravity);
    let a_rel = if dynamic { a_rel } else { sub3(dag, &zero, gravity) };
    let a = mat_vec_t(dag, &rot, &a_rel);
    let g_b = mat_vec_t(dag, &rot, gravity);
    let m = dag.constant(f.inv.mass);
    let c = first_moment(dag, f, &eta);
    let s: Vec<Vec3> = (0..n).map(|i| c3(dag, &f.inv.s[i])).collect();
    let sum_s = |dag: &mut Dag, x: &[NodeId]| {
        let t: Vec<(NodeId, Vec3)> = (0..n).map(|i| (x[i], s[i])).collect();
        lin_comb(dag, &t)
    };
    // Force, body axes.
    let ma = scale3(dag, m, &a);
    let axc = cross3(dag, &al, &c);
    let wc = cross3(dag, &w, &c);
    let wwc = cross3(dag, &w, &wc);
    let s_rate = sum_s(dag, &rate);
    let cor = cross3(dag, &w, &s_rate);
    let two = dag.constant(2.0);
    let cor2 = scale3(dag, two, &cor);
    let s_acc = sum_s(dag, &acc);
    let force = {
        let t1 = add3(dag, &ma, &axc);
        let t2 = add3(dag, &t1, &wwc);
        let t3 = add3(dag, &t2, &cor2);
        add3(dag, &t3, &s_acc)
    };
    let st = FlexState { eta: &eta, rate: &rate, acc: &acc, w, al, a, two };
    // Moment about the frame origin, body axes.
    let j = inertia(dag, f, &eta);
    let rk: Vec<Mat3> = (0..n).map(|i| r_k(dag, f, i, &eta)).collect();
    let cr: Vec<Vec3> = rk.iter().map(|r| vee_node(dag, r)).collect();
    let (moment, crot) = frame_moment(dag, f, &st, &c, &j, &rk, &cr);
    // Modal residuals.
    let ww = dot3(dag, &w, &w);
    let kg = geometric_stiffness(dag, f, &w, ww, &g_b);
    let modal = modal_residuals(dag, f, &st, &Shapes { s: &s, rk: &rk, cr: &cr, crot: &crot }, ww, kg.as_deref());
    // World axes, about P: N_P = R N_O + (O − P) × R F.
    let fw = mat_vec(dag, &rot, &force);
    let nw = mat_vec(dag, &rot, &moment);
    let op = sub3(dag, &k.pos, &k.point);
    let arm = cross3(dag, &op, &fw);
    let np = add3(dag, &nw, &arm);
    ([np[0], np[1], np[2], fw[0], fw[1], fw[2]], modal)
}

/// The modal coordinates and the frame's motion of a flexible body, body axes: η, η̇, η̈, ω,
/// α and the frame's acceleration less gravity a (η̇, η̈, ω, α zero for a static state).
struct FlexState<'a> {
    eta: &'a [NodeId],
    rate: &'a [NodeId],
    acc: &'a [NodeId],
    w: Vec3,
    al: Vec3,
    a: Vec3,
    two: NodeId,
}

/// The shape integrals of the modes: S_k, R_k(η), their vees and the rotational coupling.
struct Shapes<'a> {
    s: &'a [Vec3],
    rk: &'a [Mat3],
    cr: &'a [Vec3],
    crot: &'a [Vec3],
}

/// The inertial moment about the frame origin (body axes) and the modes' rotational
/// couplings.
fn frame_moment(dag: &mut Dag, f: &FlexBody, st: &FlexState, c: &Vec3, j: &Mat3, rk: &[Mat3], cr: &[Vec3]) -> (Vec3, Vec<Vec3>) {
    let n = f.n;
    let (w, al, a, two, rate, acc) = (&st.w, &st.al, &st.a, st.two, st.rate, st.acc);
    let cxa = cross3(dag, c, a);
    let ja = mat_vec(dag, j, al);
    let jw = mat_vec(dag, j, w);
    let wjw = cross3(dag, w, &jw);
    // Q = Σ η̇_k R_k; 2 (ω tr Q − Qᵀ ω).
    let q: Mat3 = std::array::from_fn(|r| {
        std::array::from_fn(|cc| {
            let t: Vec<NodeId> = (0..n).map(|i| dag.mul(rate[i], rk[i][r][cc])).collect();
            dag.sum(t)
        })
    });
    let trq = dag.sum([q[0][0], q[1][1], q[2][2]]);
    let wtr = scale3(dag, trq, w);
    let qtw = mat_vec_t(dag, &q, w);
    let qterm = sub3(dag, &wtr, &qtw);
    let qterm = scale3(dag, two, &qterm);
    let cr_acc = {
        let t: Vec<(NodeId, Vec3)> = (0..n).map(|i| (acc[i], cr[i])).collect();
        lin_comb(dag, &t)
    };
    let crot: Vec<Vec3> = (0..n).map(|i| c3(dag, &f.inv.c_rot[i])).collect();
    let rot_acc = {
        let t: Vec<(NodeId, Vec3)> = (0..n).map(|i| (acc[i], crot[i])).collect();
        lin_comb(dag, &t)
    };
    let rot_rate = {
        let t: Vec<(NodeId, Vec3)> = (0..n).map(|i| (rate[i], crot[i])).collect();
        lin_comb(dag, &t)
    };
    let w_rot = cross3(dag, w, &rot_rate);
    let moment = {
        let parts = [cxa, ja, wjw, qterm, cr_acc, rot_acc, w_rot];
        std::array::from_fn(|cc| {
            let t: Vec<NodeId> = parts.iter().map(|p| p[cc]).collect();
            dag.sum(t)
        })
    };
    (moment, crot)
}

/// The geometric stiffness matrix of this state, Σ g_j K_G,j + Σ W_ab K_G,ab (row-major;
/// `None` without stiffening); `ww` = ω·ω, `g_b` gravity in body axes.
fn geometric_stiffness(dag: &mut Dag, f: &FlexBody, w: &Vec3, ww: NodeId, g_b: &Vec3) -> Option<Vec<NodeId>> {
    let n = f.n;
    f.stiffening.as_ref().map(|st| {
        let wab: Vec<NodeId> = PAIRS
            .iter()
            .map(|&(p, r)| {
                let x = dag.mul(w[p], w[r]);
                if p == r {
                    dag.sub(x, ww)
                } else {
                    x
                }
            })
            .collect();
        (0..n * n)
            .map(|e| {
                let mut t = Vec::new();
                for jx in 0..3 {
                    let v = st.gravity[jx][e];
                    if v != 0.0 {
                        let cv = dag.constant(v);
                        t.push(dag.mul(cv, g_b[jx]));
                    }
                }
                for (pi, wv) in wab.iter().enumerate() {
                    let v = st.centrifugal[pi][e];
                    if v != 0.0 {
                        let cv = dag.constant(v);
                        t.push(dag.mul(cv, *wv));
                    }
                }
                dag.sum(t)
            })
            .collect()
    })
}

/// The residual of each mode's equation: inertial coupling to the frame, gyroscopic and
/// centrifugal terms, modal mass, geometric stiffness `kg`, stiffness and damping.
fn modal_residuals(dag: &mut Dag, f: &FlexBody, st: &FlexState, sh: &Shapes, ww: NodeId, kg: Option<&[NodeId]>) -> Vec<NodeId> {
    let n = f.n;
    let (w, al, a, two, eta, rate, acc) = (&st.w, &st.al, &st.a, st.two, st.eta, st.rate, st.acc);
    let mut modal = Vec::with_capacity(n);
    for i in 0..n {
        let mut t = Vec::new();
        t.push(dot3(dag, &sh.s[i], a));
        let ca = dot3(dag, &sh.cr[i], al);
        t.push(ca);
        let rw = mat_vec(dag, &sh.rk[i], w);
        let wrw = dot3(dag, w, &rw);
        let trr = dag.sum([sh.rk[i][0][0], sh.rk[i][1][1], sh.rk[i][2][2]]);
        let cen = dag.mul(ww, trr);
        t.push(dag.sub(wrw, cen));
        for l in 0..n {
            let g = vee(&f.inv.n[l][i]);
            if g.iter().any(|v| *v != 0.0) {
                let gv = c3(dag, &g);
                let wg = dot3(dag, w, &gv);
                let x = dag.mul(wg, rate[l]);
                t.push(dag.mul(two, x));
            }
            let mkl = f.inv.n[i][l][0][0] + f.inv.n[i][l][1][1] + f.inv.n[i][l][2][2] + f.inv.m_rot[i][l];
            if mkl != 0.0 {
                let cv = dag.constant(mkl);
                t.push(dag.mul(cv, acc[l]));
            }
            if let Some(kg) = kg {
                t.push(dag.mul(kg[i * n + l], eta[l]));
            }
        }
        let cra = dot3(dag, &sh.crot[i], al);
        t.push(cra);
        let kk = dag.constant(f.stiffness[i]);
        t.push(dag.mul(kk, eta[i]));
        let dd = dag.constant(f.damping[i]);
        t.push(dag.mul(dd, rate[i]));
        modal.push(dag.sum(t));
    }
    modal
}

/// Gravity potential and strain energy of a flexible body beyond its undeformed rigid part:
/// −g·R Σ s_k η_k + ½ Σ ω_k² η_k² \[J\].
pub fn potential_correction(dag: &mut Dag, f: &FlexBody, k: &BodyKin, gravity: &Vec3) -> NodeId {
    let (eta, _) = coordinates(dag, f);
    let terms: Vec<(NodeId, Vec3)> = (0..f.n).map(|i| (eta[i], c3(dag, &f.inv.s[i]))).collect();
    let se = lin_comb(dag, &terms);
    let rse = mat_vec(dag, &k.rot, &se);
    let gp = dot3(dag, gravity, &rse);
    let mut t = vec![dag.neg(gp)];
    let half = dag.constant(0.5);
    for i in 0..f.n {
        let kk = dag.constant(f.stiffness[i]);
        let e2 = dag.square(eta[i]);
        let x = dag.mul(kk, e2);
        t.push(dag.mul(half, x));
    }
    dag.sum(t)
}

/// Linear momentum and angular momentum about the world origin of a flexible body, world
/// axes \[angular; linear\]: p = R (m v₀ + ω × c + Σ s_k η̇_k),
/// L = O × p + R (c × v₀ + J ω + Σ (∫ρ p × φ_k + C_rot,k) η̇_k).
pub fn momentum(dag: &mut Dag, f: &FlexBody, k: &BodyKin) -> Spatial {
    let (eta, rate) = coordinates(dag, f);
    let v0w = k.point_velocity(dag, &k.pos);
    let v0 = mat_vec_t(dag, &k.rot, &v0w);
    let w = mat_vec_t(dag, &k.rot, &k.omega());
    let c = first_moment(dag, f, &eta);
    let m = dag.constant(f.inv.mass);
    let mv = scale3(dag, m, &v0);
    let wc = cross3(dag, &w, &c);
    let mut terms: Vec<(NodeId, Vec3)> = vec![(Dag::ONE, mv), (Dag::ONE, wc)];
    for i in 0..f.n {
        terms.push((rate[i], c3(dag, &f.inv.s[i])));
    }
    let p_b = lin_comb(dag, &terms);
    let p = mat_vec(dag, &k.rot, &p_b);
    let j = inertia(dag, f, &eta);
    let jw = mat_vec(dag, &j, &w);
    let cv = cross3(dag, &c, &v0);
    let mut terms: Vec<(NodeId, Vec3)> = vec![(Dag::ONE, jw), (Dag::ONE, cv)];
    for i in 0..f.n {
        let r = r_k(dag, f, i, &eta);
        let cr = vee_node(dag, &r);
        let cr2 = c3(dag, &f.inv.c_rot[i]);
        let sum = add3(dag, &cr, &cr2);
        terms.push((rate[i], sum));
    }
    let l_b = lin_comb(dag, &terms);
    let l = mat_vec(dag, &k.rot, &l_b);
    let op = cross3(dag, &k.pos, &p);
    let lo = add3(dag, &op, &l);
    [lo[0], lo[1], lo[2], p[0], p[1], p[2]]
}

/// Solves M x = b symbolically by LDLᵀ (M given by its lower triangle, entry (i, j) at
/// i(i+1)/2 + j). Returns x and the pivots D (M is singular where D_i is not above 1e-14 of
/// M_ii, the same test as the articulated-body pivots). For the small dense mass matrices of
/// models with flexible bodies, whose coupled inertia the articulated-body algorithm does not
/// cover; constant zeros fold away, so the sparsity of M is kept.
pub fn ldl_solve(dag: &mut Dag, m: &[NodeId], b: &[NodeId]) -> (Vec<NodeId>, Vec<NodeId>) {
    let n = b.len();
    let idx = |i: usize, j: usize| i * (i + 1) / 2 + j;
    let mut l = vec![Dag::ZERO; n * n];
    let mut d = vec![Dag::ZERO; n];
    for j in 0..n {
        let mut t = vec![m[idx(j, j)]];
        for k in 0..j {
            let lk2 = dag.square(l[j * n + k]);
            let x = dag.mul(lk2, d[k]);
            t.push(dag.neg(x));
        }
        d[j] = dag.sum(t);
        for i in j + 1..n {
            let mut t = vec![m[idx(i, j)]];
            for k in 0..j {
                let x = dag.mul(l[i * n + k], l[j * n + k]);
                let x = dag.mul(x, d[k]);
                t.push(dag.neg(x));
            }
            let s = dag.sum(t);
            l[i * n + j] = dag.div(s, d[j]);
        }
    }
    // L y = b, then z = y / D, then Lᵀ x = z.
    let mut y = vec![Dag::ZERO; n];
    for i in 0..n {
        let mut t = vec![b[i]];
        for k in 0..i {
            let x = dag.mul(l[i * n + k], y[k]);
            t.push(dag.neg(x));
        }
        y[i] = dag.sum(t);
    }
    let z: Vec<NodeId> = (0..n).map(|i| dag.div(y[i], d[i])).collect();
    let mut x = vec![Dag::ZERO; n];
    for i in (0..n).rev() {
        let mut t = vec![z[i]];
        for k in i + 1..n {
            let p = dag.mul(l[k * n + i], x[k]);
            t.push(dag.neg(p));
        }
        x[i] = dag.sum(t);
    }
    (x, d)
}

//! Recursive joint-coordinate kinematics of the tree, in world coordinates.
//!
//! For each body: its rotation R (columns = body axes in world), origin position r, and its
//! spatial velocity V = \[ω; v_O\] in Plücker coordinates at the world origin (v_O is the
//! velocity of the body-fixed point that is momentarily at the origin). V is linear in the
//! speeds: V_i = V_parent + Σ_k S_k u_k, where the motion columns S_k come from the joint
//! (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 3–4; seed 002 eqs 8–21).

use crate::eqn::{Dag, NodeId, Var};
use crate::model::{add3, cross3, mat_mul, Model};
use crate::sema::builtins::{mat_vec, rot_axis, rot_z};
use crate::sema::hir::{JointKind, Mat3, Space, Vec3};

/// A spatial vector \[angular; linear\].
pub type Spatial = [NodeId; 6];

/// Kinematics of one body.
#[derive(Clone, Debug)]
pub struct BodyKin {
    /// Rotation body → world.
    pub rot: Mat3,
    /// Origin of the body frame, world \[m\].
    pub pos: Vec3,
    /// Spatial velocity \[ω (rad/s); v_O (m/s)\], world.
    pub vel: Spatial,
    /// Motion columns of the body's joint: (speed index, S).
    pub columns: Vec<(usize, Spatial)>,
}

#[derive(Clone, Debug)]
pub struct Kinematics {
    pub bodies: Vec<BodyKin>,
    /// q̇ = N(q) u.
    pub qdot: Vec<NodeId>,
}

fn identity() -> Mat3 {
    crate::sema::model::identity()
}

/// Rotation matrix of a quaternion (w, x, y, z), divided by |q|² so that it is orthogonal for
/// any non-zero q (the integrator's drift off the unit sphere then does not distort bodies).
pub fn quaternion_matrix(dag: &mut Dag, q: [NodeId; 4]) -> Mat3 {
    let [w, x, y, z] = q;
    let sq = |dag: &mut Dag, a| dag.square(a);
    let (ww, xx, yy, zz) = (sq(dag, w), sq(dag, x), sq(dag, y), sq(dag, z));
    let n = dag.sum([ww, xx, yy, zz]);
    let two = dag.constant(2.0);
    let pr = |dag: &mut Dag, a, b| {
        let m = dag.mul(a, b);
        dag.mul(two, m)
    };
    let (xy, wz, xz, wy, yz, wx) = (pr(dag, x, y), pr(dag, w, z), pr(dag, x, z), pr(dag, w, y), pr(dag, y, z), pr(dag, w, x));
    let d0 = {
        let a = dag.add(ww, xx);
        let b = dag.add(yy, zz);
        dag.sub(a, b)
    };
    let d1 = {
        let a = dag.add(ww, yy);
        let b = dag.add(xx, zz);
        dag.sub(a, b)
    };
    let d2 = {
        let a = dag.add(ww, zz);
        let b = dag.add(xx, yy);
        dag.sub(a, b)
    };
    let raw = [[d0, dag.sub(xy, wz), dag.add(xz, wy)], [dag.add(xy, wz), d1, dag.sub(yz, wx)], [dag.sub(xz, wy), dag.add(yz, wx), d2]];
    raw.map(|r| r.map(|e| dag.div(e, n)))
}

/// q̇ of a quaternion for a body-frame angular velocity ω: q̇ = ½ q ⊗ (0, ω).
fn quaternion_rate(dag: &mut Dag, q: [NodeId; 4], w: [NodeId; 3]) -> [NodeId; 4] {
    let half = dag.constant(0.5);
    let [qw, qx, qy, qz] = q;
    let [a, b, c] = w;
    let mut t = |terms: &[(f64, NodeId, NodeId)]| {
        let parts: Vec<NodeId> = terms
            .iter()
            .map(|(s, p, r)| {
                let m = dag.mul(*p, *r);
                if *s < 0.0 {
                    dag.neg(m)
                } else {
                    m
                }
            })
            .collect();
        let s = dag.sum(parts);
        dag.mul(half, s)
    };
    [
        t(&[(-1.0, qx, a), (-1.0, qy, b), (-1.0, qz, c)]),
        t(&[(1.0, qw, a), (1.0, qy, c), (-1.0, qz, b)]),
        t(&[(1.0, qw, b), (1.0, qz, a), (-1.0, qx, c)]),
        t(&[(1.0, qw, c), (1.0, qx, b), (-1.0, qy, a)]),
    ]
}

fn column(dag: &mut Dag, w: Vec3, d: Vec3, point: &Vec3) -> Spatial {
    let pw = cross3(dag, point, &w);
    let lin = add3(dag, &d, &pw);
    [w[0], w[1], w[2], lin[0], lin[1], lin[2]]
}

fn axis_col(m: &Mat3, k: usize) -> Vec3 {
    [m[0][k], m[1][k], m[2][k]]
}

pub fn kinematics(model: &Model, dag: &mut Dag) -> Kinematics {
    let mut bodies: Vec<BodyKin> = Vec::with_capacity(model.bodies.len());
    let mut qdot = vec![Dag::ZERO; model.nq()];
    let zero3 = [Dag::ZERO; 3];
    for j in &model.joints {
        let (rp, pp, vp) = match j.parent {
            None => (identity(), zero3, [Dag::ZERO; 6]),
            Some(p) => (bodies[p].rot, bodies[p].pos, bodies[p].vel),
        };
        let q = |k: usize| Var::Q((j.q_offset + k) as u32);
        let u = |k: usize| Var::U((j.u_offset + k) as u32);
        let qv: Vec<NodeId> = (0..j.nq).map(|k| dag.var(q(k))).collect();
        let uv: Vec<NodeId> = (0..j.nu).map(|k| dag.var(u(k))).collect();
        let zero = [Dag::ZERO; 3];
        let (rot, pos, columns): (Mat3, Vec3, Vec<(usize, Spatial)>) = match (j.kind, model.space) {
            (JointKind::Fixed, _) => {
                let rot = mat_mul(dag, &rp, &j.c0);
                let sp = mat_vec(dag, &rp, &j.s_parent);
                let p = add3(dag, &pp, &sp);
                let sc = mat_vec(dag, &rot, &j.s_child);
                (rot, crate::model::sub3(dag, &p, &sc), vec![])
            }
            (JointKind::Revolute, _) => {
                let rel = rot_axis(dag, j.axis, qv[0]);
                let relc = mat_mul(dag, &rel, &j.c0);
                let rot = mat_mul(dag, &rp, &relc);
                let sp = mat_vec(dag, &rp, &j.s_parent);
                let p = add3(dag, &pp, &sp);
                let sc = mat_vec(dag, &rot, &j.s_child);
                let w = mat_vec(dag, &rp, &j.axis);
                qdot[j.q_offset] = uv[0];
                (rot, crate::model::sub3(dag, &p, &sc), vec![(j.u_offset, column(dag, w, zero, &p))])
            }
            (JointKind::Prismatic, _) => {
                let rot = mat_mul(dag, &rp, &j.c0);
                let slide = crate::model::scale3(dag, qv[0], &j.axis);
                let local = add3(dag, &j.s_parent, &slide);
                let sp = mat_vec(dag, &rp, &local);
                let p = add3(dag, &pp, &sp);
                let sc = mat_vec(dag, &rot, &j.s_child);
                let d = mat_vec(dag, &rp, &j.axis);
                qdot[j.q_offset] = uv[0];
                (rot, crate::model::sub3(dag, &p, &sc), vec![(j.u_offset, column(dag, zero, d, &p))])
            }
            (JointKind::Spherical, _) => {
                let quat = [qv[0], qv[1], qv[2], qv[3]];
                let e = quaternion_matrix(dag, quat);
                let rot = mat_mul(dag, &rp, &e);
                let sp = mat_vec(dag, &rp, &j.s_parent);
                let p = add3(dag, &pp, &sp);
                let sc = mat_vec(dag, &rot, &j.s_child);
                let qd = quaternion_rate(dag, quat, [uv[0], uv[1], uv[2]]);
                qdot[j.q_offset..j.q_offset + 4].copy_from_slice(&qd);
                let cols = (0..3).map(|k| (j.u_offset + k, column(dag, axis_col(&rot, k), zero, &p))).collect();
                (rot, crate::model::sub3(dag, &p, &sc), cols)
            }
            (JointKind::Free, Space::Spatial) => {
                let quat = [qv[3], qv[4], qv[5], qv[6]];
                let e = quaternion_matrix(dag, quat);
                let rot = mat_mul(dag, &rp, &e);
                let x = [qv[0], qv[1], qv[2]];
                let local = add3(dag, &j.s_parent, &x);
                let sp = mat_vec(dag, &rp, &local);
                let p = add3(dag, &pp, &sp);
                for k in 0..3 {
                    qdot[j.q_offset + k] = uv[k];
                }
                let qd = quaternion_rate(dag, quat, [uv[3], uv[4], uv[5]]);
                qdot[j.q_offset + 3..j.q_offset + 7].copy_from_slice(&qd);
                let mut cols: Vec<(usize, Spatial)> = (0..3).map(|k| (j.u_offset + k, column(dag, zero, axis_col(&rp, k), &p))).collect();
                cols.extend((0..3).map(|k| (j.u_offset + 3 + k, column(dag, axis_col(&rot, k), zero, &p))));
                (rot, p, cols)
            }
            (JointKind::Free, Space::Planar) => {
                let rz = rot_z(dag, qv[2]);
                let relc = mat_mul(dag, &rz, &j.c0);
                let rot = mat_mul(dag, &rp, &relc);
                let x = [qv[0], qv[1], Dag::ZERO];
                let local = add3(dag, &j.s_parent, &x);
                let sp = mat_vec(dag, &rp, &local);
                let p = add3(dag, &pp, &sp);
                for k in 0..3 {
                    qdot[j.q_offset + k] = uv[k];
                }
                let cols = vec![
                    (j.u_offset, column(dag, zero, axis_col(&rp, 0), &p)),
                    (j.u_offset + 1, column(dag, zero, axis_col(&rp, 1), &p)),
                    (j.u_offset + 2, column(dag, axis_col(&rp, 2), zero, &p)),
                ];
                (rot, p, cols)
            }
        };
        let mut vel = vp;
        for (k, s) in &columns {
            let uk = dag.var(Var::U(*k as u32));
            for c in 0..6 {
                let t = dag.mul(s[c], uk);
                vel[c] = dag.add(vel[c], t);
            }
        }
        bodies.push(BodyKin { rot, pos, vel, columns });
    }
    Kinematics { bodies, qdot }
}

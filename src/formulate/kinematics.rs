//! Recursive joint-coordinate kinematics of the tree, with world axes.
//!
//! For each body: its rotation R (columns = body axes in world), origin position r, its joint
//! point P (where its joint sits; the child origin for free joints), and its spatial velocity
//! about that point, V = \[ω; v_P\] (v_P: velocity of the body point at P). V is linear in the
//! speeds: V_i = shift(V_parent, P_parent → P_i) + Σ_k S_k u_k, with the motion columns S_k of
//! the joint about P_i: \[a; 0\] for a revolute, \[0; a\] for a prismatic (Featherstone,
//! *Rigid Body Dynamics Algorithms*, ch. 3–4; seed 002 eqs 8–21).
//!
//! Velocities are taken about each body's own joint point rather than the world origin so
//! that no lever arm is larger than the mechanism: about the world origin, a body 30 m away
//! carries terms of 900 m² that cancel to O(1) in the mass matrix and lose three digits.

use crate::eqn::{Dag, NodeId, Var};
use crate::kinds::sym::{add3, cross3, mat_mul, mat_vec, rot_axis, rot_z};
use crate::kinds::{JointKind, Mat3, Space, Vec3};
use crate::model::Model;

/// A spatial vector \[angular; linear\].
pub type Spatial = [NodeId; 6];

/// Kinematics of one body.
#[derive(Clone, Debug)]
pub struct BodyKin {
    /// Rotation body → world.
    pub rot: Mat3,
    /// Origin of the body frame, world \[m\].
    pub pos: Vec3,
    /// The joint point P, world \[m\]: the reference point of `vel` and `columns`.
    pub point: Vec3,
    /// Spatial velocity about P: \[ω (rad/s); v_P (m/s)\], world axes.
    pub vel: Spatial,
    /// Motion columns of the body's joint about P: (speed index, S).
    pub columns: Vec<(usize, Spatial)>,
}

impl BodyKin {
    pub fn omega(&self) -> Vec3 {
        [self.vel[0], self.vel[1], self.vel[2]]
    }

    /// Velocity of the body point at world position `x`: v_P + ω × (x − P).
    pub fn point_velocity(&self, dag: &mut Dag, x: &Vec3) -> Vec3 {
        let r = crate::kinds::sym::sub3(dag, x, &self.point);
        let w = self.omega();
        let wr = cross3(dag, &w, &r);
        let vp = [self.vel[3], self.vel[4], self.vel[5]];
        add3(dag, &vp, &wr)
    }
}

#[derive(Clone, Debug)]
pub struct Kinematics {
    pub bodies: Vec<BodyKin>,
    /// q̇ = N(q) u.
    pub qdot: Vec<NodeId>,
    /// Per body: the elastic motion of a flexible body's nodes.
    pub flex: Vec<Option<NodeMotion>>,
}

/// Modal coordinates and node shapes of a flexible body, for points on its nodes.
#[derive(Clone, Debug)]
pub struct NodeMotion {
    pub eta: Vec<NodeId>,
    pub rate: Vec<NodeId>,
    /// Per node and mode: translation and rotation (body axes, per unit η).
    pub translation: Vec<Vec<[f64; 3]>>,
    pub rotation: Vec<Vec<[f64; 3]>>,
}

impl NodeMotion {
    fn combine(dag: &mut Dag, shapes: &[[f64; 3]], x: &[NodeId]) -> Vec3 {
        std::array::from_fn(|c| {
            let t: Vec<NodeId> = shapes
                .iter()
                .zip(x)
                .filter(|(s, _)| s[c] != 0.0)
                .map(|(s, e)| {
                    let k = dag.constant(s[c]);
                    dag.mul(k, *e)
                })
                .collect();
            dag.sum(t)
        })
    }

    /// Elastic displacement of a node and its rate, body axes.
    pub fn displacement(&self, dag: &mut Dag, node: usize) -> (Vec3, Vec3) {
        (Self::combine(dag, &self.translation[node], &self.eta), Self::combine(dag, &self.translation[node], &self.rate))
    }

    /// Elastic rotation vector θ of a node and its rate, body axes.
    pub fn rotation(&self, dag: &mut Dag, node: usize) -> (Vec3, Vec3) {
        (Self::combine(dag, &self.rotation[node], &self.eta), Self::combine(dag, &self.rotation[node], &self.rate))
    }
}

/// g̃, the cross-product matrix (g̃ x = g × x).
fn skew(dag: &mut Dag, g: &Vec3) -> Mat3 {
    let n = |dag: &mut Dag, x: NodeId| dag.neg(x);
    [[Dag::ZERO, n(dag, g[2]), g[1]], [g[2], Dag::ZERO, n(dag, g[0])], [n(dag, g[1]), g[0], Dag::ZERO]]
}

/// The rotation of a node by the rotation vector θ, parametrised by g = θ/2 (Gibbs–Rodrigues):
/// R = 1 + 2/(1 + g·g) (g̃ + g̃²), exact for any θ and rational, with the angular velocity
/// (in the axes R acts from) ω = 2/(1 + g·g) (ġ + g × ġ) — consistent with R to all orders, so
/// that positions and velocities of what rides on the node agree exactly.
pub fn node_rotation(dag: &mut Dag, theta: &Vec3, rate: &Vec3) -> (Mat3, Vec3) {
    let half = dag.constant(0.5);
    let g = crate::kinds::sym::scale3(dag, half, theta);
    let gd = crate::kinds::sym::scale3(dag, half, rate);
    let gg = crate::kinds::sym::dot3(dag, &g, &g);
    let one_gg = dag.add(Dag::ONE, gg);
    let two = dag.constant(2.0);
    let f = dag.div(two, one_gg);
    let gt = skew(dag, &g);
    let gt2 = mat_mul(dag, &gt, &gt);
    let r = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let s = dag.add(gt[i][j], gt2[i][j]);
            let fs = dag.mul(f, s);
            if i == j {
                dag.add(Dag::ONE, fs)
            } else {
                fs
            }
        })
    });
    let gxgd = cross3(dag, &g, &gd);
    let sum = add3(dag, &gd, &gxgd);
    let w = crate::kinds::sym::scale3(dag, f, &sum);
    (r, w)
}

fn identity() -> Mat3 {
    crate::kinds::sym::identity()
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

/// How a joint moves its child relative to its parent.
#[derive(Clone, Debug)]
pub struct JointMotion {
    /// Rotation child axes → parent axes (R_child = R_parent · rel_rot).
    pub rel_rot: Mat3,
    /// The child origin in the parent's frame \[m\].
    pub rel_pos: Vec3,
    /// Motion columns in the child's frame, about the child's origin: (speed index, S). They
    /// are constant in that frame for most joint kinds (free joints use body-axis speeds);
    /// those of universal and planar joints turn with the joint's own coordinates, and the
    /// articulated-body algorithm adds Ṡ u for them.
    pub columns: Vec<(usize, Spatial)>,
}

fn unit(k: usize) -> Vec3 {
    let mut e = [Dag::ZERO; 3];
    e[k] = Dag::ONE;
    e
}

/// The relative motion of joint `j`; writes its part of q̇ = N(q) u.
pub fn joint_motion(model: &Model, j: &crate::model::Joint, dag: &mut Dag, qdot: &mut [NodeId]) -> JointMotion {
    let qv: Vec<NodeId> = (0..j.nq).map(|k| dag.var(Var::Q((j.q_offset + k) as u32))).collect();
    let uv: Vec<NodeId> = (0..j.nu).map(|k| dag.var(Var::U((j.u_offset + k) as u32))).collect();
    match (j.kind, model.space) {
        (JointKind::Fixed, _) => JointMotion { rel_rot: j.c0, rel_pos: joint_origin(dag, j, &j.c0, &j.s_parent), columns: vec![] },
        (JointKind::Revolute, _) => {
            let rel = rot_axis(dag, j.axis, qv[0]);
            let rel_rot = mat_mul(dag, &rel, &j.c0);
            // The axis in the child frame: rotating about it leaves it fixed, so Cᵀ a.
            let a = mat_vec(dag, &crate::kinds::sym::transpose(&j.c0), &j.axis);
            qdot[j.q_offset] = uv[0];
            JointMotion {
                rel_rot,
                rel_pos: joint_origin(dag, j, &rel_rot, &j.s_parent),
                columns: vec![(j.u_offset, rotation_column(dag, j, a))],
            }
        }
        (JointKind::Screw, _) => {
            let rel = rot_axis(dag, j.axis, qv[0]);
            let rel_rot = mat_mul(dag, &rel, &j.c0);
            let lq = dag.mul(j.lead, qv[0]);
            let slide = crate::kinds::sym::scale3(dag, lq, &j.axis);
            let at = add3(dag, &j.s_parent, &slide);
            let a = mat_vec(dag, &crate::kinds::sym::transpose(&j.c0), &j.axis);
            qdot[j.q_offset] = uv[0];
            // Turning by dθ slides by lead·dθ along the axis.
            let mut col = rotation_column(dag, j, a);
            for c in 0..3 {
                let t = dag.mul(j.lead, a[c]);
                col[3 + c] = dag.add(col[3 + c], t);
            }
            JointMotion { rel_rot, rel_pos: joint_origin(dag, j, &rel_rot, &at), columns: vec![(j.u_offset, col)] }
        }
        (JointKind::Cylindrical, _) => {
            let rel = rot_axis(dag, j.axis, qv[0]);
            let rel_rot = mat_mul(dag, &rel, &j.c0);
            let slide = crate::kinds::sym::scale3(dag, qv[1], &j.axis);
            let at = add3(dag, &j.s_parent, &slide);
            let a = mat_vec(dag, &crate::kinds::sym::transpose(&j.c0), &j.axis);
            qdot[j.q_offset] = uv[0];
            qdot[j.q_offset + 1] = uv[1];
            let columns = vec![(j.u_offset, rotation_column(dag, j, a)), (j.u_offset + 1, sliding_column(a))];
            JointMotion { rel_rot, rel_pos: joint_origin(dag, j, &rel_rot, &at), columns }
        }
        (JointKind::Universal, _) => universal_motion(dag, j, &qv, &uv, qdot),
        (JointKind::Planar, _) => planar_motion(dag, j, &qv, &uv, qdot),
        (JointKind::Prismatic, _) => {
            let slide = crate::kinds::sym::scale3(dag, qv[0], &j.axis);
            let at = add3(dag, &j.s_parent, &slide);
            let a = mat_vec(dag, &crate::kinds::sym::transpose(&j.c0), &j.axis);
            qdot[j.q_offset] = uv[0];
            JointMotion { rel_rot: j.c0, rel_pos: joint_origin(dag, j, &j.c0, &at), columns: vec![(j.u_offset, sliding_column(a))] }
        }
        (JointKind::Spherical, _) => {
            let quat = [qv[0], qv[1], qv[2], qv[3]];
            let rel_rot = quaternion_matrix(dag, quat);
            let qd = quaternion_rate(dag, quat, [uv[0], uv[1], uv[2]]);
            qdot[j.q_offset..j.q_offset + 4].copy_from_slice(&qd);
            let columns = (0..3).map(|k| (j.u_offset + k, rotation_column(dag, j, unit(k)))).collect();
            JointMotion { rel_rot, rel_pos: joint_origin(dag, j, &rel_rot, &j.s_parent), columns }
        }
        (JointKind::Free, Space::Spatial) => free_motion(dag, j, &qv, &uv, qdot),
        (JointKind::Free, Space::Planar) => planar_free_motion(dag, j, &qv, &uv, qdot),
    }
}

/// The child's origin in the parent frame when the joint point is s_p (parent) = s_c (child).
fn joint_origin(dag: &mut Dag, j: &crate::model::Joint, rel: &Mat3, at_parent: &Vec3) -> Vec3 {
    let sc = mat_vec(dag, rel, &j.s_child);
    crate::kinds::sym::sub3(dag, at_parent, &sc)
}

/// A rotation column about the joint point (child frame): \[a; s_c × a\].
fn rotation_column(dag: &mut Dag, j: &crate::model::Joint, a: Vec3) -> Spatial {
    let l = cross3(dag, &j.s_child, &a);
    [a[0], a[1], a[2], l[0], l[1], l[2]]
}

/// A sliding column along d (child frame): \[0; d\].
fn sliding_column(d: Vec3) -> Spatial {
    [Dag::ZERO, Dag::ZERO, Dag::ZERO, d[0], d[1], d[2]]
}

/// A universal joint's motion: two turns, about a1 (with the parent) and a2 (with the child).
fn universal_motion(dag: &mut Dag, j: &crate::model::Joint, qv: &[NodeId], uv: &[NodeId], qdot: &mut [NodeId]) -> JointMotion {
    // R_rel = R(a1, θ1) R(a2, θ2) C0: a1 turns with the parent, a2 with the child.
    let r1 = rot_axis(dag, j.axis, qv[0]);
    let r2 = rot_axis(dag, j.axis2, qv[1]);
    let r12 = mat_mul(dag, &r1, &r2);
    let rel_rot = mat_mul(dag, &r12, &j.c0);
    qdot[j.q_offset] = uv[0];
    qdot[j.q_offset + 1] = uv[1];
    // In the child frame: ω = C0ᵀ R(a2, θ2)ᵀ a1 θ̇1 + C0ᵀ a2 θ̇2 (the first column turns
    // with θ2; the articulated-body algorithm adds its rate of change).
    let c0t = crate::kinds::sym::transpose(&j.c0);
    let r2t = crate::kinds::sym::transpose(&r2);
    let a1r = mat_vec(dag, &r2t, &j.axis);
    let a1 = mat_vec(dag, &c0t, &a1r);
    let a2 = mat_vec(dag, &c0t, &j.axis2);
    let columns = vec![(j.u_offset, rotation_column(dag, j, a1)), (j.u_offset + 1, rotation_column(dag, j, a2))];
    JointMotion { rel_rot, rel_pos: joint_origin(dag, j, &rel_rot, &j.s_parent), columns }
}

/// A planar joint's motion: x, y along the in-plane axes e1, e2 (parent frame), θ about the
/// normal n.
fn planar_motion(dag: &mut Dag, j: &crate::model::Joint, qv: &[NodeId], uv: &[NodeId], qdot: &mut [NodeId]) -> JointMotion {
    let n = j.axis;
    let e1 = j.axis2;
    let e2 = cross3(dag, &n, &e1);
    let rel = rot_axis(dag, n, qv[2]);
    let rel_rot = mat_mul(dag, &rel, &j.c0);
    let dx = crate::kinds::sym::scale3(dag, qv[0], &e1);
    let dy = crate::kinds::sym::scale3(dag, qv[1], &e2);
    let d = add3(dag, &dx, &dy);
    let at = add3(dag, &j.s_parent, &d);
    qdot[j.q_offset..j.q_offset + 3].copy_from_slice(&uv[..3]);
    let rt = crate::kinds::sym::transpose(&rel_rot);
    let s1 = mat_vec(dag, &rt, &e1);
    let s2 = mat_vec(dag, &rt, &e2);
    let a = mat_vec(dag, &crate::kinds::sym::transpose(&j.c0), &n);
    let columns =
        vec![(j.u_offset, sliding_column(s1)), (j.u_offset + 1, sliding_column(s2)), (j.u_offset + 2, rotation_column(dag, j, a))];
    JointMotion { rel_rot, rel_pos: joint_origin(dag, j, &rel_rot, &at), columns }
}

/// A free joint's motion in space: the child origin's displacement and a quaternion.
fn free_motion(dag: &mut Dag, j: &crate::model::Joint, qv: &[NodeId], uv: &[NodeId], qdot: &mut [NodeId]) -> JointMotion {
    let quat = [qv[3], qv[4], qv[5], qv[6]];
    let rel_rot = quaternion_matrix(dag, quat);
    // Speeds: the child origin's velocity and the angular velocity, both in child axes;
    // the displacement (parent axes) moves with R_rel times the former.
    let v = mat_vec(dag, &rel_rot, &[uv[0], uv[1], uv[2]]);
    qdot[j.q_offset..j.q_offset + 3].copy_from_slice(&v);
    let qd = quaternion_rate(dag, quat, [uv[3], uv[4], uv[5]]);
    qdot[j.q_offset + 3..j.q_offset + 7].copy_from_slice(&qd);
    let x = [qv[0], qv[1], qv[2]];
    let rel_pos = add3(dag, &j.s_parent, &x);
    let mut columns: Vec<(usize, Spatial)> = (0..3).map(|k| (j.u_offset + k, sliding_column(unit(k)))).collect();
    columns.extend((0..3).map(|k| (j.u_offset + 3 + k, [unit(k)[0], unit(k)[1], unit(k)[2], Dag::ZERO, Dag::ZERO, Dag::ZERO])));
    JointMotion { rel_rot, rel_pos, columns }
}

/// A free joint's motion in the plane: x, y and the turn about z.
fn planar_free_motion(dag: &mut Dag, j: &crate::model::Joint, qv: &[NodeId], uv: &[NodeId], qdot: &mut [NodeId]) -> JointMotion {
    let rz = rot_z(dag, qv[2]);
    let rel_rot = mat_mul(dag, &rz, &j.c0);
    let v = mat_vec(dag, &rel_rot, &[uv[0], uv[1], Dag::ZERO]);
    qdot[j.q_offset] = v[0];
    qdot[j.q_offset + 1] = v[1];
    qdot[j.q_offset + 2] = uv[2];
    let x = [qv[0], qv[1], Dag::ZERO];
    let rel_pos = add3(dag, &j.s_parent, &x);
    let columns = vec![
        (j.u_offset, sliding_column(unit(0))),
        (j.u_offset + 1, sliding_column(unit(1))),
        (j.u_offset + 2, [Dag::ZERO, Dag::ZERO, Dag::ONE, Dag::ZERO, Dag::ZERO, Dag::ZERO]),
    ];
    JointMotion { rel_rot, rel_pos, columns }
}

/// World kinematics of the tree.
pub fn kinematics(model: &Model, dag: &mut Dag) -> (Kinematics, Vec<JointMotion>) {
    let mut bodies: Vec<BodyKin> = Vec::with_capacity(model.bodies.len());
    let mut motions = Vec::with_capacity(model.joints.len());
    let mut qdot = vec![Dag::ZERO; model.nq()];
    let flex: Vec<Option<NodeMotion>> = model
        .bodies
        .iter()
        .map(|b| {
            b.flex.map(|fi| {
                let f = &model.flexible[fi];
                NodeMotion {
                    eta: (0..f.n).map(|k| dag.var(Var::Q((f.q_offset + k) as u32))).collect(),
                    rate: (0..f.n).map(|k| dag.var(Var::U((f.u_offset + k) as u32))).collect(),
                    translation: f.node_shapes.clone(),
                    rotation: f.node_rotations.clone(),
                }
            })
        })
        .collect();
    for j in &model.joints {
        let (rp, pp) = match j.parent {
            None => (identity(), [Dag::ZERO; 3]),
            Some(p) => (bodies[p].rot, bodies[p].pos),
        };
        let mut jm = joint_motion(model, j, dag, &mut qdot);
        // A joint on a node of a flexible parent rides on the node: its frame is displaced by
        // d and turned by R(θ) about the node (the joint's geometry is in the parent frame at
        // rest, where the node is at s_parent).
        let mut elastic: Option<(Vec3, Vec3, Vec3)> = None; // (node point world, ω_e, v_e of the node) world
        if let (Some(p), Some(node)) = (j.parent, j.parent_node) {
            let nm = flex[p].as_ref().expect("a node joint has a flexible parent");
            let (d, dd) = nm.displacement(dag, node);
            let (th, thd) = nm.rotation(dag, node);
            let (rn, wn) = node_rotation(dag, &th, &thd);
            let local = crate::kinds::sym::sub3(dag, &jm.rel_pos, &j.s_parent);
            let turned = mat_vec(dag, &rn, &local);
            let moved = add3(dag, &j.s_parent, &d);
            jm.rel_pos = add3(dag, &moved, &turned);
            jm.rel_rot = mat_mul(dag, &rn, &jm.rel_rot);
            let xw = mat_vec(dag, &rp, &moved);
            let node_world = add3(dag, &pp, &xw);
            elastic = Some((node_world, mat_vec(dag, &rp, &wn), mat_vec(dag, &rp, &dd)));
        }
        let rot = mat_mul(dag, &rp, &jm.rel_rot);
        let off = mat_vec(dag, &rp, &jm.rel_pos);
        let pos = add3(dag, &pp, &off);
        let sc = mat_vec(dag, &rot, &j.s_child);
        let point = add3(dag, &pos, &sc);
        // Columns in world axes about the joint point: [R s_ω; R (s_v + s_ω × s_c)].
        let columns: Vec<(usize, Spatial)> = jm
            .columns
            .iter()
            .map(|(k, s)| {
                let sw = [s[0], s[1], s[2]];
                let sv = [s[3], s[4], s[5]];
                let wc = cross3(dag, &sw, &j.s_child);
                let vp = add3(dag, &sv, &wc);
                let w = mat_vec(dag, &rot, &sw);
                let d = mat_vec(dag, &rot, &vp);
                (*k, [w[0], w[1], w[2], d[0], d[1], d[2]])
            })
            .collect();
        // The parent's motion carried to this joint point: [ω_p; v_Pp + ω_p × (P − P_p)].
        let mut vel = match j.parent {
            None => [Dag::ZERO; 6],
            Some(pi) => {
                let v = bodies[pi].point_velocity(dag, &point);
                let w = bodies[pi].omega();
                [w[0], w[1], w[2], v[0], v[1], v[2]]
            }
        };
        // The node's elastic motion: ω_e, and v_e + ω_e × (P − node) at the joint point.
        if let Some((node_world, we, ve)) = elastic {
            let r = crate::kinds::sym::sub3(dag, &point, &node_world);
            let wr = cross3(dag, &we, &r);
            let v = add3(dag, &ve, &wr);
            for c in 0..3 {
                vel[c] = dag.add(vel[c], we[c]);
                vel[3 + c] = dag.add(vel[3 + c], v[c]);
            }
        }
        for (k, s) in &columns {
            let uk = dag.var(Var::U(*k as u32));
            for c in 0..6 {
                let t = dag.mul(s[c], uk);
                vel[c] = dag.add(vel[c], t);
            }
        }
        bodies.push(BodyKin { rot, pos, point, vel, columns });
        motions.push(jm);
    }
    // Modal coordinates of flexible bodies: η̇ = u.
    for f in &model.flexible {
        for k in 0..f.n {
            qdot[f.q_offset + k] = dag.var(Var::U((f.u_offset + k) as u32));
        }
    }
    (Kinematics { bodies, qdot, flex }, motions)
}

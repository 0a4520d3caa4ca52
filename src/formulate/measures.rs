//! The values on the tree of the orientation, acceleration, energy-by-body and runway measures
//! of outputs (the others are in `formulate::measure`).

use super::dynamics::{self, Dynamics};
use super::kinematics::Kinematics;
use crate::eqn::{deriv, BinOp, Dag, NodeId, Var};
use crate::kinds::sym::{dot3, mat_vec, mat_vec_t, scale3, sub3};
use crate::kinds::Vec3;
use crate::model::{Model, TreePoint};

/// The components in the axes of body `frame` of a vector given in world axes (world axes
/// for the ground).
pub(super) fn in_frame(dag: &mut Dag, kin: &Kinematics, frame: Option<usize>, v: &Vec3) -> Vec3 {
    match frame {
        None => *v,
        Some(f) => mat_vec_t(dag, &kin.bodies[f].rot, v),
    }
}

/// Angular velocity of a body (zero for the ground) \[rad/s\], world axes.
fn omega(kin: &Kinematics, b: Option<usize>) -> Vec3 {
    match b {
        None => [Dag::ZERO; 3],
        Some(b) => kin.bodies[b].omega(),
    }
}

/// Component `comp` of the angular acceleration of `body` relative to `rel` \[rad/s²\]: the
/// relative angular velocity in the axes of `rel`, differentiated in time there (with the
/// accelerations u̇), then turned into the axes of `frame`. Relative to the ground this is
/// dω/dt, world axes.
pub(super) fn angular_acceleration(
    dag: &mut Dag,
    kin: &Kinematics,
    body: Option<usize>,
    rel: Option<usize>,
    frame: Option<usize>,
    comp: u8,
) -> NodeId {
    let (wb, wr) = (omega(kin, body), omega(kin, rel));
    let d = sub3(dag, &wb, &wr);
    let w_rel = in_frame(dag, kin, rel, &d);
    let a = deriv::time_derivative(dag, &w_rel, &kin.qdot, true);
    let a_rel: Vec3 = [a[0], a[1], a[2]];
    if frame == rel {
        return a_rel[comp as usize];
    }
    let world = match rel {
        None => a_rel,
        Some(r) => mat_vec(dag, &kin.bodies[r].rot, &a_rel),
    };
    in_frame(dag, kin, frame, &world)[comp as usize]
}

/// Entry (`row`, `col`) of the rotation `rel` ← `body`: Rᵣᵀ R_b \[1\].
pub(super) fn rotation(kin: &Kinematics, dag: &mut Dag, body: Option<usize>, rel: Option<usize>, row: u8, col: u8) -> NodeId {
    let (row, col) = (row as usize, col as usize);
    let column: Vec3 = match body {
        None => [0, 1, 2].map(|k| if k == col { Dag::ONE } else { Dag::ZERO }),
        Some(b) => [0, 1, 2].map(|k| kin.bodies[b].rot[k][col]),
    };
    match rel {
        None => column[row],
        Some(r) => {
            let axis: Vec3 = [0, 1, 2].map(|k| kin.bodies[r].rot[k][row]);
            dot3(dag, &axis, &column)
        }
    }
}

/// The absolute angle of a body about z in a planar model \[rad\], not wrapped: its angle at
/// zero coordinates, atan2(R₁₀, R₀₀) in (−π, π] (over the parameters), plus the angular
/// coordinates on the way from the ground, each with the sign (±1) of its rotation about z.
/// The angle is then as continuous as the coordinates.
pub(super) fn planar_angle(dag: &mut Dag, kin: &Kinematics, defaults: &[f64], body: Option<usize>) -> NodeId {
    let Some(b) = body else { return Dag::ZERO };
    let r = kin.bodies[b].rot;
    let wrapped = dag.bin(BinOp::Atan2, r[1][0], r[0][0]);
    let reference = dag.substitute(&[wrapped], |v| matches!(v, Var::Q(_)).then_some(Dag::ZERO))[0];
    let mut coords: Vec<u32> = dag
        .cone(&[wrapped])
        .iter()
        .filter_map(|&id| match dag.node(id) {
            crate::eqn::Node::Var(Var::Q(i)) => Some(i),
            _ => None,
        })
        .collect();
    coords.sort_unstable();
    let mut terms = vec![reference];
    for i in coords {
        // The rotation of a planar tree is about z, so ∂θ/∂qᵢ is 0 or ±1 everywhere; its
        // value at zero coordinates and the parameters' defaults tells which.
        let d = deriv::partial(dag, &[wrapped], Var::Q(i))[0];
        let s = dag.eval(&[d], |v| match v {
            Var::P(k) => defaults[k as usize],
            _ => 0.0,
        })[0]
            .round();
        let q = dag.var(Var::Q(i));
        if s > 0.5 {
            terms.push(q);
        } else if s < -0.5 {
            terms.push(dag.neg(q));
        }
    }
    dag.sum(terms)
}

/// Component `comp` of the specific force a − g at a point \[m/s²\] (what an accelerometer
/// there reads: +g up at rest), in the axes of `frame`.
pub(super) fn specific_force(model: &Model, dag: &mut Dag, kin: &Kinematics, point: &TreePoint, frame: Option<usize>, comp: u8) -> NodeId {
    let (_, vel) = dynamics::point_motion(dag, kin, point);
    let a = deriv::time_derivative(dag, &vel, &kin.qdot, true);
    let f = sub3(dag, &[a[0], a[1], a[2]], &model.gravity);
    in_frame(dag, kin, frame, &f)[comp as usize]
}

/// The kinetic energy ½ m v_c·v_c + ½ ω·I_c ω or the gravitational potential −m g·c \[J\] of
/// rigid body `b` (the model's totals add the springs' and the flexible bodies' energies).
pub(super) fn body_energy(model: &Model, dag: &mut Dag, kin: &Kinematics, dy: &Dynamics, b: usize, kinetic: bool) -> NodeId {
    let body = &model.bodies[b];
    let c = dy.com[b];
    if !kinetic {
        let mc = scale3(dag, body.mass, &c);
        let gh = dot3(dag, &model.gravity, &mc);
        return dag.neg(gh);
    }
    let v = kin.bodies[b].point_velocity(dag, &c);
    let w = kin.bodies[b].omega();
    let l = mat_vec(dag, &dy.inertia_c[b], &w);
    let mv = scale3(dag, body.mass, &v);
    let t_lin = dot3(dag, &mv, &v);
    let t_rot = dot3(dag, &w, &l);
    let t = dag.add(t_lin, t_rot);
    let half = dag.constant(0.5);
    dag.mul(half, t)
}

/// Height \[m\] of a point above the surface of runway `runway` under it, along the runway's
/// up: up·(p − o) − h(s) at the station s = S(t) + d·(p − o) (the profile, roughness and
/// features, as the contacts see them); with `rate`, its time derivative \[m/s\].
pub(super) fn runway_height(model: &Model, dag: &mut Dag, kin: &Kinematics, point: &TreePoint, runway: usize, rate: bool) -> NodeId {
    let r = &model.runways[runway];
    let (pos, _) = dynamics::point_motion(dag, kin, point);
    let origin = r.origin.map(|x| dag.constant(x));
    let rel = sub3(dag, &pos, &origin);
    let up = r.up.map(|x| dag.constant(x));
    let along = r.direction.map(|x| dag.constant(x));
    let z = dot3(dag, &up, &rel);
    let d = dot3(dag, &along, &rel);
    let s = dag.add(r.station, d);
    let mut h = crate::model::ground::elevation(dag, r, s);
    if r.cross_slope != Dag::ZERO {
        // The transverse slope's rise c·y, y the distance to the left of the track.
        let lat = crate::kinds::num::cross(&r.up, &r.direction).map(|x| dag.constant(x));
        let y = dot3(dag, &lat, &rel);
        let rise = dag.mul(r.cross_slope, y);
        h = dag.add(h, rise);
    }
    let height = dag.sub(z, h);
    if rate {
        deriv::time_derivative(dag, &[height], &kin.qdot, false)[0]
    } else {
        height
    }
}

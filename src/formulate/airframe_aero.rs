//! Airframe aerodynamics from coefficient laws: lift, drag and pitching moment at a reference
//! point of a rigid body (`aerodynamics` elements, `model::airframe_aero`).
//!
//! The airspeed is the reference point's velocity through the air,
//! V = v_P + Ṡ d − w (world axes): v_P the point's velocity in the model's frame, Ṡ d the
//! ground speed along the runway's direction when the air is still over a runway that moves
//! under the model at −Ṡ d (`runway = …`; none otherwise), w the wind over the ground. With the
//! airframe's forward axis f and up axis n (body axes turned to world) and the nose-up pitch
//! axis e = f × n, the angle of attack is α = atan2(−V·n, V·f) (the relative wind from below
//! the reference line is positive α) and the dynamic pressure q = ½ ρ |V|². The loads are the
//! textbook ones (J. D. Anderson, *Fundamentals of Aerodynamics*, 6th ed. 2017, §1.5):
//! lift L = q S C_L(α) along e_L = (e × V)/|e × V| (perpendicular to the airspeed, up for a
//! forward airspeed), drag D = q S C_D(α) against V, and the pitching moment
//! M = q S c C_m(α) about e (nose-up positive), all at the reference point.
//!
//! Written without a division by |V| and without its square root where the derivative would
//! be 0/0 at rest (a parked aircraft's equilibrium and linearization see finite Jacobians):
//! the lift vector is ½ρS C_L (|V|²/|e × V|_ε)(e × V) and the drag −½ρS C_D |V|_ε V with
//! |x|_ε = √(x² + ε²), ε = 1e-9 m/s (below round-off of any airspeed above 1e-1 m/s), and α is
//! 0 where the airspeed in the plane of f and n is below ε.

use super::dynamics::{point_motion, Loads};
use super::kinematics::Kinematics;
use crate::eqn::{BinOp, Dag, NodeId, Var};
use crate::kinds::sym::{add3, cross3, dot3, mat_vec, scale3, sub3};
use crate::model::{Model, TreeMeasure};

/// The regularizing speed ε \[m/s\] of |·|_ε.
const EPSILON: f64 = 1e-9;

/// The fields of one element, as nodes over t, q, u, z, p.
#[derive(Clone, Copy, Debug)]
pub struct AirframeNodes {
    /// Lift and drag \[N\], pitching moment about the reference point \[N·m\] (nose-up).
    pub lift: NodeId,
    pub drag: NodeId,
    pub moment: NodeId,
    /// Angle of attack \[rad\], dynamic pressure \[Pa\], airspeed \[m/s\].
    pub alpha: NodeId,
    pub q: NodeId,
    pub airspeed: NodeId,
    /// Lift plus drag \[N\], world axes.
    pub force: crate::kinds::Vec3,
}

impl AirframeNodes {
    pub fn field(&self, f: crate::sema::hir::AirframeField) -> NodeId {
        use crate::sema::hir::AirframeField as F;
        match f {
            F::Lift => self.lift,
            F::Drag => self.drag,
            F::Moment => self.moment,
            F::Alpha => self.alpha,
            F::DynamicPressure => self.q,
            F::Airspeed => self.airspeed,
            F::Force(c) => self.force[c as usize],
        }
    }
}

/// The loads of every `aerodynamics` element into `loads`, and their fields.
pub(super) fn airframe_loads(model: &Model, dag: &mut Dag, kin: &Kinematics, loads: &mut Loads) -> Vec<AirframeNodes> {
    let eps2 = dag.constant(EPSILON * EPSILON);
    let half = dag.constant(0.5);
    // Kinematics first: the laws of one element may read only its own α, but all α are known
    // before any law is substituted.
    struct Flow {
        pos: crate::kinds::Vec3,
        v: crate::kinds::Vec3,
        pitch: crate::kinds::Vec3,
        alpha: NodeId,
    }
    let mut flows = Vec::with_capacity(model.airframes.len());
    for a in &model.airframes {
        let b = a.at.body.expect("lowering puts the element on a body");
        let rot = kin.bodies[b].rot;
        let (pos, vp) = point_motion(dag, kin, &a.at);
        let mut v = sub3(dag, &vp, &a.wind);
        if let Some(r) = a.runway {
            let runway = &model.runways[r];
            let s_dot = crate::eqn::deriv::partial(dag, &[runway.station], Var::Time)[0];
            let d = runway.direction.map(|x| dag.constant(x));
            let ground = scale3(dag, s_dot, &d);
            v = add3(dag, &v, &ground);
        }
        let f = a.forward.map(|x| dag.constant(x));
        let n = a.up.map(|x| dag.constant(x));
        let f = mat_vec(dag, &rot, &f);
        let n = mat_vec(dag, &rot, &n);
        let pitch = cross3(dag, &f, &n);
        let u = dot3(dag, &v, &f);
        let w = dot3(dag, &v, &n);
        let neg_w = dag.neg(w);
        let atan = dag.bin(BinOp::Atan2, neg_w, u);
        let uu = dag.mul(u, u);
        let ww = dag.mul(w, w);
        let in_plane = dag.add(uu, ww);
        let moving = dag.bin(BinOp::Lt, eps2, in_plane);
        let alpha = dag.select(moving, atan, Dag::ZERO);
        flows.push(Flow { pos, v, pitch, alpha });
    }
    let mut out = Vec::with_capacity(model.airframes.len());
    for (a, fl) in model.airframes.iter().zip(&flows) {
        let laws = dag.substitute(&[a.cl, a.cd, a.cm], |v| match v {
            Var::Measure(k) => match model.measures.get(k as usize) {
                Some(TreeMeasure::Airframe { element, field: crate::sema::hir::AirframeField::Alpha }) => Some(flows[*element].alpha),
                _ => None,
            },
            _ => None,
        });
        let (cl, cd, cm) = (laws[0], laws[1], laws[2]);
        let vv = dot3(dag, &fl.v, &fl.v);
        let rho_half = dag.mul(half, a.density);
        let q = dag.mul(rho_half, vv);
        let qs = dag.mul(q, a.area);
        let lift = dag.mul(qs, cl);
        let drag = dag.mul(qs, cd);
        let qsc = dag.mul(qs, a.chord);
        let moment = dag.mul(qsc, cm);
        // Lift along e × V: ½ρS C_L |V|² / |e × V|_ε (e × V).
        let ev = cross3(dag, &fl.pitch, &fl.v);
        let ev2 = dot3(dag, &ev, &ev);
        let ev2e = dag.add(ev2, eps2);
        let ev_len = dag.sqrt(ev2e);
        let lift_scale = dag.div(lift, ev_len);
        let lift_vec = scale3(dag, lift_scale, &ev);
        // Drag against V: ½ρS C_D |V|_ε V.
        let vve = dag.add(vv, eps2);
        let speed = dag.sqrt(vve);
        let rho_s = dag.mul(rho_half, a.area);
        let rho_s_cd = dag.mul(rho_s, cd);
        let drag_scale = dag.mul(rho_s_cd, speed);
        let drag_scale = dag.neg(drag_scale);
        let drag_vec = scale3(dag, drag_scale, &fl.v);
        let force = add3(dag, &lift_vec, &drag_vec);
        loads.point_force(dag, &a.at, &fl.pos, &force);
        let torque = scale3(dag, moment, &fl.pitch);
        loads.point_torque(dag, &a.at, &torque);
        out.push(AirframeNodes { lift, drag, moment, alpha: fl.alpha, q, airspeed: speed, force });
    }
    out
}

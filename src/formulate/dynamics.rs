//! The mass matrix, the applied forces and the energies of the tree.
//!
//! - M(q) by the composite-rigid-body algorithm: M_kl = S_kᵀ I^c_b S_l, where b is the deeper
//!   of the two joints' bodies and I^c_b the composite spatial inertia of b's subtree
//!   (Featherstone 2008, §6.2). Spatial quantities of body i are taken about its joint point
//!   P_i (see [`super::kinematics`]) and shifted point by point, so no lever arm exceeds the
//!   distance between neighbouring joints and M keeps its digits wherever the mechanism is.
//!   (The accelerations come from the articulated-body algorithm, [`super::aba`], which does
//!   not need M; M serves diagnostics and the analyses that need it.)
//! - spring-damper forces (point-to-point: on the bodies; on joints: generalized forces);
//! - kinetic and potential energy, linear and angular momentum.

use super::kinematics::{Kinematics, Spatial};
use crate::eqn::{Dag, NodeId, Var};
use crate::kinds::sym::{add3, cross3, dot3, mat_mul, mat_vec, norm, scale3, sub3, transpose};
use crate::kinds::{Mat3, Vec3};
use crate::model::inputs::InputLoad;
use crate::model::{Model, SpringKind, TreeMeasure, TreePoint};

/// Spatial inertia about a point P: mass \[kg\], first moment h = m (c − P) \[kg·m\],
/// rotational inertia J_P about P \[kg·m²\], world axes.
#[derive(Clone, Copy, Debug)]
pub struct SpatialInertia {
    pub m: NodeId,
    pub h: Vec3,
    pub j: Mat3,
}

impl SpatialInertia {
    /// Momentum I·V about the same point = \[J ω + h × v; m v − h × ω\].
    pub fn apply(&self, dag: &mut Dag, v: &Spatial) -> Spatial {
        let w = [v[0], v[1], v[2]];
        let lin = [v[3], v[4], v[5]];
        let jw = mat_vec(dag, &self.j, &w);
        let hv = cross3(dag, &self.h, &lin);
        let ang = add3(dag, &jw, &hv);
        let mv = scale3(dag, self.m, &lin);
        let hw = cross3(dag, &self.h, &w);
        let l = sub3(dag, &mv, &hw);
        [ang[0], ang[1], ang[2], l[0], l[1], l[2]]
    }

    /// The same inertia about a point B, with d = P − B (P: the current reference point):
    /// h_B = h + m d, J_B = J + 2 (h·d) 1 − h dᵀ − d hᵀ + m (|d|² 1 − d dᵀ).
    pub fn shifted(&self, dag: &mut Dag, d: &Vec3) -> SpatialInertia {
        let md = scale3(dag, self.m, d);
        let h = add3(dag, &self.h, &md);
        let hd = dot3(dag, &self.h, d);
        let dd = dot3(dag, d, d);
        let two = dag.constant(2.0);
        let diag = {
            let a = dag.mul(two, hd);
            let b = dag.mul(self.m, dd);
            dag.add(a, b)
        };
        let j = std::array::from_fn(|r| {
            std::array::from_fn(|c| {
                let hr_dc = dag.mul(self.h[r], d[c]);
                let dr_hc = dag.mul(d[r], self.h[c]);
                let drdc = dag.mul(d[r], d[c]);
                let mdd = dag.mul(self.m, drdc);
                let off = dag.add(hr_dc, dr_hc);
                let off = dag.add(off, mdd);
                let e = dag.sub(self.j[r][c], off);
                if r == c {
                    dag.add(e, diag)
                } else {
                    e
                }
            })
        });
        SpatialInertia { m: self.m, h, j }
    }

    pub fn add(&self, dag: &mut Dag, o: &SpatialInertia) -> SpatialInertia {
        let m = dag.add(self.m, o.m);
        let h = add3(dag, &self.h, &o.h);
        let j = [0, 1, 2].map(|r| [0, 1, 2].map(|c| dag.add(self.j[r][c], o.j[r][c])));
        SpatialInertia { m, h, j }
    }
}

/// aᵀb of two spatial vectors (a motion and a force: the power, or a joint's generalized
/// force), summed in one node.
pub fn dot6(dag: &mut Dag, a: &Spatial, b: &Spatial) -> NodeId {
    let t: Vec<NodeId> = (0..6).map(|i| dag.mul(a[i], b[i])).collect();
    dag.sum(t)
}

/// A wrench \[moment; force\] about P moved to the point B, with d = P − B: the moment grows
/// by d × f.
pub fn shift_wrench(dag: &mut Dag, w: &Spatial, d: &Vec3) -> Spatial {
    let f = [w[3], w[4], w[5]];
    let df = cross3(dag, d, &f);
    [dag.add(w[0], df[0]), dag.add(w[1], df[1]), dag.add(w[2], df[2]), w[3], w[4], w[5]]
}

/// Everything the formulation derives from the kinematics.
pub struct Dynamics {
    /// Lower triangle of M, row-major.
    pub mass: Vec<NodeId>,
    /// Kinetic and potential energy \[J\].
    pub kinetic: NodeId,
    pub potential: NodeId,
    /// \[angular momentum about the world origin; linear momentum\], world axes.
    pub momentum: Spatial,
    /// Per spring: (length or coordinate, force) nodes.
    pub spring_state: Vec<(NodeId, NodeId)>,
    /// Point-to-point spring lengths that must stay positive, with the spring index.
    pub guards: Vec<(NodeId, usize)>,
    /// Forces of the spring-dampers on each body (world axes) and their moment about the
    /// body's centre of mass; gravity is not included.
    pub applied_force: Vec<Vec3>,
    pub applied_moment: Vec<Vec3>,
    /// Generalized forces of joint spring-dampers, per speed.
    pub joint_force: Vec<NodeId>,
    /// Centre of mass of each body, world \[m\].
    pub com: Vec<Vec3>,
    /// Per contact (model order): penetration δ \[m\], its rate \[m/s\] and the normal force
    /// \[N\] (≥ 0, zero off the runway).
    pub contact_state: Vec<ContactState>,
    /// Rotational inertia of each body about its centre of mass, world axes \[kg·m²\].
    pub inertia_c: Vec<Mat3>,
    /// Per aero element (model order): rotor quantities and inflow-state derivatives.
    pub aero: Vec<super::aero::AeroNodes>,
    /// Per aerodynamics element (model order): lift, drag, moment, α, q, airspeed.
    pub airframes: Vec<super::airframe_aero::AirframeNodes>,
}

/// The state of one wheel contact, as nodes.
#[derive(Clone, Copy, Debug)]
pub struct ContactState {
    pub deflection: NodeId,
    pub rate: NodeId,
    pub force: NodeId,
    /// Unit runway normal at the wheel, world.
    pub normal: Vec3,
    /// Unit runway tangent along the track at the wheel, world.
    pub tangent: Vec3,
    /// Station \[m\] and runway elevation \[m\] under the wheel.
    pub station: NodeId,
    pub elevation: NodeId,
    /// Longitudinal slip ratio κ \[1\] (zero without friction) and the drag load \[N\] (the
    /// friction force against the direction of travel).
    pub slip: NodeId,
    pub drag: NodeId,
    /// Slip angle α \[rad\] and side force \[N\] (positive to the wheel's left; zero without
    /// side friction).
    pub slip_angle: NodeId,
    pub side_force: NodeId,
}

/// World position and velocity of a point on a body.
pub fn point_motion(dag: &mut Dag, kin: &Kinematics, p: &TreePoint) -> (Vec3, Vec3) {
    match p.body {
        None => (p.offset, [Dag::ZERO; 3]),
        Some(b) => {
            let k = &kin.bodies[b];
            // A node of a flexible body moves with the modes: x + d, and v gains R ḋ.
            let (x, elastic_rate) = match (p.node, &kin.flex[b]) {
                (Some(node), Some(nm)) => {
                    let (d, dd) = nm.displacement(dag, node);
                    (add3(dag, &p.offset, &d), Some(dd))
                }
                _ => (p.offset, None),
            };
            let r = mat_vec(dag, &k.rot, &x);
            let pos = add3(dag, &k.pos, &r);
            let mut v = k.point_velocity(dag, &pos);
            if let Some(dd) = elastic_rate {
                let rd = mat_vec(dag, &k.rot, &dd);
                v = add3(dag, &v, &rd);
            }
            (pos, v)
        }
    }
}

/// The applied loads being gathered: per body force (world) and moment about the centre of
/// mass, and generalized forces per speed.
pub(super) struct Loads<'m> {
    model: &'m Model,
    kin: &'m Kinematics,
    com: &'m [Vec3],
    force: &'m mut Vec<Vec3>,
    moment: &'m mut Vec<Vec3>,
    generalized: &'m mut Vec<NodeId>,
}

impl Loads<'_> {
    /// A force `f` (world) at point `p`, now at world position `pos`.
    pub(super) fn point_force(&mut self, dag: &mut Dag, p: &TreePoint, pos: &Vec3, f: &Vec3) {
        let Some(bi) = p.body else { return };
        let arm = sub3(dag, pos, &self.com[bi]);
        let n = cross3(dag, &arm, f);
        self.force[bi] = add3(dag, &self.force[bi], f);
        self.moment[bi] = add3(dag, &self.moment[bi], &n);
        // At a node of a flexible body the force also loads the modes:
        // Q_k = (R φ_k)·F (seed 000, eqs 13–22).
        if let (Some(node), Some(fi)) = (p.node, self.model.bodies[bi].flex) {
            let fl = &self.model.flexible[fi];
            let fb = crate::kinds::sym::mat_vec_t(dag, &self.kin.bodies[bi].rot, f);
            for k in 0..fl.n {
                let phi = fl.node_shapes[node][k].map(|x| dag.constant(x));
                let q = dot3(dag, &phi, &fb);
                self.generalized[fl.u_offset + k] = dag.add(self.generalized[fl.u_offset + k], q);
            }
        }
    }

    /// A torque `n` (world) on the body of point `p` (at a node of a flexible body it also loads
    /// the modes through the node's rotation shapes: Q_k = (R ψ_k)·N).
    pub(super) fn point_torque(&mut self, dag: &mut Dag, p: &TreePoint, n: &Vec3) {
        let Some(bi) = p.body else { return };
        self.moment[bi] = add3(dag, &self.moment[bi], n);
        if let (Some(node), Some(fi)) = (p.node, self.model.bodies[bi].flex) {
            let fl = &self.model.flexible[fi];
            let nb = crate::kinds::sym::mat_vec_t(dag, &self.kin.bodies[bi].rot, n);
            for k in 0..fl.n {
                let psi = fl.node_rotations[node][k].map(|x| dag.constant(x));
                let q = dot3(dag, &psi, &nb);
                self.generalized[fl.u_offset + k] = dag.add(self.generalized[fl.u_offset + k], q);
            }
        }
    }
}

/// The mass matrix, the applied loads and the energies of the tree.
pub fn dynamics(model: &Model, dag: &mut Dag, kin: &Kinematics) -> Dynamics {
    let nb = model.bodies.len();
    let nu = model.nu();
    let BodyInertias { com, inertia_c, inertia } = body_inertias(model, dag, kin);
    let mass = mass_matrix(model, dag, kin, &inertia);
    let vcom: Vec<Vec3> = (0..nb).map(|b| kin.bodies[b].point_velocity(dag, &com[b])).collect();
    // External forces per body: force and moment about the centre of mass.
    let g = model.gravity;
    let mut ext_f: Vec<Vec3> = vec![[Dag::ZERO; 3]; nb];
    let mut ext_n: Vec<Vec3> = vec![[Dag::ZERO; 3]; nb];
    let mut gen_force = vec![Dag::ZERO; nu];
    let mut potential = Dag::ZERO;
    for (b, c) in model.bodies.iter().zip(&com) {
        let mc = scale3(dag, b.mass, c);
        let gh = dot3(dag, &g, &mc);
        potential = dag.sub(potential, gh);
    }
    // Flexible bodies: the deformation's gravity potential and strain energy.
    for f in &model.flexible {
        let e = super::ffrf::potential_correction(dag, f, &kin.bodies[f.body], &g);
        potential = dag.add(potential, e);
    }
    let half = dag.constant(0.5);
    let mut loads = Loads { model, kin, com: &com, force: &mut ext_f, moment: &mut ext_n, generalized: &mut gen_force };
    let (spring_state, guards) = spring_loads(dag, &mut loads, half, &mut potential);
    input_loads(dag, &mut loads);
    let aero = super::aero::aero_loads(model, dag, kin, &mut loads);
    let airframes = super::airframe_aero::airframe_loads(model, dag, kin, &mut loads);
    // Wheel contacts: the tire force along the runway normal at the wheel centre.
    let contact_state = contacts(model, dag, kin, &mut loads);
    let (kinetic, momentum) = energy_momentum(model, dag, kin, &com, &vcom, &inertia_c, half);
    Dynamics {
        mass,
        kinetic,
        potential,
        momentum,
        spring_state,
        guards,
        applied_force: ext_f,
        applied_moment: ext_n,
        joint_force: gen_force,
        com,
        inertia_c,
        contact_state,
        aero,
        airframes,
    }
}

/// Per body: centre of mass (world), rotational inertia about it (world axes) and the
/// spatial inertia about the joint point P.
struct BodyInertias {
    com: Vec<Vec3>,
    inertia_c: Vec<Mat3>,
    inertia: Vec<SpatialInertia>,
}

/// The bodies' centres of mass and inertias in world axes.
fn body_inertias(model: &Model, dag: &mut Dag, kin: &Kinematics) -> BodyInertias {
    let nb = model.bodies.len();
    let mut com = Vec::with_capacity(nb);
    let mut inertia_c = Vec::with_capacity(nb);
    let mut inertia = Vec::with_capacity(nb);
    for (b, k) in model.bodies.iter().zip(&kin.bodies) {
        let rc = mat_vec(dag, &k.rot, &b.com);
        let c = add3(dag, &k.pos, &rc);
        // The lever ρ = c − P.
        let rho = sub3(dag, &c, &k.point);
        let ri = mat_mul(dag, &k.rot, &b.inertia);
        let rt = transpose(&k.rot);
        let iw = mat_mul(dag, &ri, &rt);
        let about_com = SpatialInertia { m: b.mass, h: [Dag::ZERO; 3], j: iw };
        inertia.push(about_com.shifted(dag, &rho));
        com.push(c);
        inertia_c.push(iw);
    }
    BodyInertias { com, inertia_c, inertia }
}

/// M, lower triangle row-major, by the composite-rigid-body algorithm.
fn mass_matrix(model: &Model, dag: &mut Dag, kin: &Kinematics, inertia: &[SpatialInertia]) -> Vec<NodeId> {
    let nb = model.bodies.len();
    let nu = model.nu();
    // Composite inertias about each joint point, leaves first (children have larger indices).
    let mut composite = inertia.to_vec();
    for i in (0..nb).rev() {
        if let Some(p) = model.joints[i].parent {
            let d = sub3(dag, &kin.bodies[i].point, &kin.bodies[p].point);
            let moved = composite[i].shifted(dag, &d);
            composite[p] = composite[p].add(dag, &moved);
        }
    }
    let mut mass = vec![Dag::ZERO; nu * (nu + 1) / 2];
    for (b, comp) in composite.iter().enumerate() {
        for &(l, sl) in &kin.bodies[b].columns {
            // F = I^c_b S_l about P_b, carried up the ancestors' joint points.
            let mut f = comp.apply(dag, &sl);
            let mut a = b;
            loop {
                for &(k, sk) in &kin.bodies[a].columns {
                    if a == b && k > l {
                        continue;
                    }
                    let (r, c) = if k > l { (k, l) } else { (l, k) };
                    mass[r * (r + 1) / 2 + c] = dot6(dag, &sk, &f);
                }
                let Some(p) = model.joints[a].parent else { break };
                let d = sub3(dag, &kin.bodies[a].point, &kin.bodies[p].point);
                f = shift_wrench(dag, &f, &d);
                a = p;
            }
        }
    }
    mass
}

/// Per spring its (length or coordinate, force) nodes, and the point-to-point lengths that
/// must stay positive with their spring.
type SpringNodes = (Vec<(NodeId, NodeId)>, Vec<(NodeId, usize)>);

/// The spring-dampers' loads into `loads` and their energy into `potential`.
fn spring_loads(dag: &mut Dag, loads: &mut Loads, half: NodeId, potential: &mut NodeId) -> SpringNodes {
    let (model, kin) = (loads.model, loads.kin);
    let mut spring_state = Vec::new();
    let mut guards = Vec::new();
    for (si, s) in model.springs.iter().enumerate() {
        match &s.kind {
            SpringKind::PointToPoint { a, b, free_length } => {
                let (ra, va) = point_motion(dag, kin, a);
                let (rb, vb) = point_motion(dag, kin, b);
                let d = sub3(dag, &rb, &ra);
                let dv = sub3(dag, &vb, &va);
                let len = norm(dag, &d);
                let ddv = dot3(dag, &d, &dv);
                let rate = dag.div(ddv, len);
                let stretch = dag.sub(len, *free_length);
                let ks = dag.mul(s.stiffness, stretch);
                let cr = dag.mul(s.damping, rate);
                let tension = dag.add(ks, cr);
                let per_len = dag.div(tension, len);
                // Tension pulls each end towards the other.
                let fa = scale3(dag, per_len, &d);
                loads.point_force(dag, a, &ra, &fa);
                let fb = fa.map(|x| dag.neg(x));
                loads.point_force(dag, b, &rb, &fb);
                let s2 = dag.square(stretch);
                let ks2 = dag.mul(s.stiffness, s2);
                let e = dag.mul(half, ks2);
                *potential = dag.add(*potential, e);
                spring_state.push((len, tension));
                guards.push((len, si));
            }
            SpringKind::Joint { joint, offset } => {
                let j = &model.joints[*joint];
                let q = dag.var(Var::Q(j.q_offset as u32));
                let u = dag.var(Var::U(j.u_offset as u32));
                let stretch = dag.sub(q, *offset);
                let ks = dag.mul(s.stiffness, stretch);
                let cu = dag.mul(s.damping, u);
                let torque = dag.add(ks, cu);
                let torque = match s.law {
                    Some(l) => dag.add(torque, l),
                    None => torque,
                };
                loads.generalized[j.u_offset] = dag.sub(loads.generalized[j.u_offset], torque);
                let s2 = dag.square(stretch);
                let ks2 = dag.mul(s.stiffness, s2);
                let e = dag.mul(half, ks2);
                *potential = dag.add(*potential, e);
                spring_state.push((q, torque));
            }
        }
    }
    (spring_state, guards)
}

/// The input loads into `loads`: their value plus the parameter that carries the increment
/// (`model::inputs`).
fn input_loads(dag: &mut Dag, loads: &mut Loads) {
    let (model, kin) = (loads.model, loads.kin);
    for inp in &model.inputs {
        let p = dag.var(Var::P(inp.param as u32));
        let w = dag.add(inp.value, p);
        let world = |dag: &mut Dag, frame: Option<usize>, d: &Vec3| match frame {
            None => *d,
            Some(f) => mat_vec(dag, &kin.bodies[f].rot, d),
        };
        match &inp.load {
            // (A motion input acts through its joint's drive row, an elevation input through
            // its contact's geometry.)
            InputLoad::Motion(_) | InputLoad::Elevation(_) | InputLoad::Wind(_) => {}
            InputLoad::Joint(j) => {
                let k = model.joints[*j].u_offset;
                loads.generalized[k] = dag.add(loads.generalized[k], w);
            }
            InputLoad::Force { point, direction, frame } => {
                let d = world(dag, *frame, direction);
                let f = scale3(dag, w, &d);
                let (pos, _) = point_motion(dag, kin, point);
                loads.point_force(dag, point, &pos, &f);
            }
            InputLoad::Torque { point, axis, frame } => {
                let d = world(dag, *frame, axis);
                let n = scale3(dag, w, &d);
                loads.point_torque(dag, point, &n);
            }
        }
    }
}

/// Energy and momentum: T = ½ Σ (m v_c² + ω·Ī ω), p = Σ m v_c, L_O = Σ (Ī ω + c × m v_c);
/// \[angular; linear\] momentum.
fn energy_momentum(
    model: &Model,
    dag: &mut Dag,
    kin: &Kinematics,
    com: &[Vec3],
    vcom: &[Vec3],
    inertia_c: &[Mat3],
    half: NodeId,
) -> (NodeId, Spatial) {
    let mut kinetic = Dag::ZERO;
    let mut lin_mom = [Dag::ZERO; 3];
    let mut ang_mom = [Dag::ZERO; 3];
    for (b, body) in model.bodies.iter().enumerate() {
        if let Some(fi) = body.flex {
            // Kinetic energy of models with flexible bodies is ½ uᵀ M u (`formulate`).
            let mom = super::ffrf::momentum(dag, &model.flexible[fi], &kin.bodies[b]);
            lin_mom = add3(dag, &lin_mom, &[mom[3], mom[4], mom[5]]);
            ang_mom = add3(dag, &ang_mom, &[mom[0], mom[1], mom[2]]);
            continue;
        }
        let w = kin.bodies[b].omega();
        let l = mat_vec(dag, &inertia_c[b], &w);
        let mv = scale3(dag, body.mass, &vcom[b]);
        let t_lin = dot3(dag, &mv, &vcom[b]);
        let t_rot = dot3(dag, &w, &l);
        let t = dag.add(t_lin, t_rot);
        kinetic = dag.add(kinetic, t);
        lin_mom = add3(dag, &lin_mom, &mv);
        let cm = cross3(dag, &com[b], &mv);
        let lb = add3(dag, &l, &cm);
        ang_mom = add3(dag, &ang_mom, &lb);
    }
    kinetic = dag.mul(half, kinetic);
    (kinetic, [ang_mom[0], ang_mom[1], ang_mom[2], lin_mom[0], lin_mom[1], lin_mom[2]])
}

/// Half-width \[m\] of the band about the runway surface where a tire law is followed
/// without clipping (see [`contacts`]).
pub const CONTACT_BAND: f64 = 1e-9;

/// Deflection, rate and force of every contact, the forces added to `loads`.
///
/// δ and n come from [`crate::model::ground::contact_geometry`] at a placeholder wheel
/// position X; δ̇ = ∇_X δ · v + ∂δ/∂t exactly (the explicit time is the runway's motion S(t)).
/// The force f(δ, δ̇) acts only in contact and never pulls: F = max(f, 0) for δ ≥ 0, else 0
/// (but for a band of ±1 nm, below).
fn contacts(model: &Model, dag: &mut Dag, kin: &Kinematics, loads: &mut Loads) -> Vec<ContactState> {
    const X: u32 = crate::model::ground::STATION_PLACEHOLDER + 1;
    let mut states = Vec::new();
    let mut wheels = Vec::new();
    for (ci, c) in model.contacts.iter().enumerate() {
        let (pos, vel) = point_motion(dag, kin, &c.wheel);
        wheels.push(pos);
        let xs: Vec3 = [0, 1, 2].map(|i| dag.var(Var::Measure(X + i)));
        // Elevation inputs on this contact raise the runway under it.
        let rises: Vec<NodeId> = model
            .inputs
            .iter()
            .filter(|i| matches!(i.load, crate::model::inputs::InputLoad::Elevation(k) if k == ci))
            .map(|i| {
                let p = dag.var(Var::P(i.param as u32));
                dag.add(i.value, p)
            })
            .collect();
        let rise = dag.sum(rises);
        let geo = crate::model::ground::contact_geometry(dag, &model.runways[c.runway], c.radius, rise, c.vertical, &xs);
        let (delta_x, n_x) = (geo.deflection, geo.normal);
        let mut rate_terms = Vec::new();
        for (i, v) in vel.iter().enumerate() {
            let d = crate::eqn::deriv::partial(dag, &[delta_x], Var::Measure(X + i as u32))[0];
            rate_terms.push(dag.mul(d, *v));
        }
        rate_terms.push(crate::eqn::deriv::partial(dag, &[delta_x], Var::Time)[0]);
        let rate_x = dag.sum(rate_terms);
        let mut roots = vec![delta_x, rate_x];
        roots.extend(n_x);
        roots.extend([geo.station, geo.elevation]);
        roots.extend(geo.tangent);
        let put = dag.substitute(&roots, |v| match v {
            Var::Measure(k) if (X..X + 3).contains(&k) => Some(pos[(k - X) as usize]),
            _ => None,
        });
        let (delta, rate, n) = (put[0], put[1], [put[2], put[3], put[4]]);
        states.push(ContactState {
            deflection: delta,
            rate,
            force: Dag::ZERO,
            normal: n,
            tangent: [put[7], put[8], put[9]],
            station: put[5],
            elevation: put[6],
            slip: Dag::ZERO,
            drag: Dag::ZERO,
            slip_angle: Dag::ZERO,
            side_force: Dag::ZERO,
        });
    }
    // The laws may read any contact's deflection (placeholders of the model's measurements).
    for (ci, c) in model.contacts.iter().enumerate() {
        let Some(law) = c.law else { continue };
        let f = dag.substitute(&[law], |v| match v {
            Var::Measure(k) => match model.measures.get(k as usize) {
                Some(TreeMeasure::ContactDeflection { contact }) => Some(states[*contact].deflection),
                Some(TreeMeasure::ContactDeflectionRate { contact }) => Some(states[*contact].rate),
                _ => None,
            },
            _ => None,
        })[0];
        // Within 1 nm of the surface the law is followed unclipped (its value there is at most
        // k·1 nm): a wheel drawn on the runway sits at δ = 0 only to round-off (0.8 − 0.5 ≠
        // 0.3), and a static solve must see the tire's stiffness there, not zero. Elsewhere
        // F = max(f, 0) in contact (δ ≥ 0) and 0 in the air. (`max` is written as a select:
        // hash-consing may swap the operands of the commutative `max`, and its derivative at a
        // tie would then pick the zero side.)
        let band = dag.constant(CONTACT_BAND);
        let neg_band = dag.constant(-CONTACT_BAND);
        let d = states[ci].deflection;
        let positive = dag.bin(crate::eqn::BinOp::Le, Dag::ZERO, f);
        let near = dag.bin(crate::eqn::BinOp::Lt, d, band);
        let follow = dag.bin(crate::eqn::BinOp::Or, positive, near);
        let pushing = dag.select(follow, f, Dag::ZERO);
        let touching = dag.bin(crate::eqn::BinOp::Le, neg_band, d);
        let force = dag.select(touching, pushing, Dag::ZERO);
        states[ci].force = force;
        let n = states[ci].normal;
        let fv = [0, 1, 2].map(|i| dag.mul(force, n[i]));
        loads.point_force(dag, &c.wheel, &wheels[ci], &fv);
    }
    friction(model, dag, kin, loads, &wheels, &mut states);
    states
}

/// The tire's friction and rolling resistance, from the normal forces in `states`.
///
/// The patch P = c − r_l n lies below the wheel centre c at the loaded radius r_l = r − δ.
/// The wheel's material point there slides over the runway at v_s = v_c + ω × (P − c) + Ṡ d
/// (the runway moves at −Ṡ d under the model). The wheel heads along h: the runway's track t,
/// or with an `axle` a (body axes) h = (R a) × n normalised, turned to point along the track
/// (a wheel yawed past 90° runs backwards). Along h the slip velocity is v_sx = v_s·h and the
/// wheel's forward speed over the runway V_x = (v_c + Ṡ d)·h; the slip ratio is
/// κ = −v_sx / max(|V_x|, v_low) (SAE: −1 locked, 0 rolling freely) and the friction force
/// μ(κ)·F_n along h acts at P. Sideways, l = n × h, the slip angle is
/// α = atan(v_s·l / max(|V_x|, v_low)) and the side force −μ_y(α)·F_n along l. Rolling
/// resistance is the moment (P − c) × (f_r F_n s h) on the wheel, s = w / max(|w|, v_low) the
/// sign of its rolling speed w = −(ω × (P − c))·h.
fn friction(model: &Model, dag: &mut Dag, kin: &Kinematics, loads: &mut Loads, wheels: &[Vec3], states: &mut [ContactState]) {
    let over_floor = |dag: &mut Dag, x: NodeId, den: NodeId, floor: NodeId| {
        let ad = dag.un(crate::eqn::UnOp::Abs, den);
        let above = dag.bin(crate::eqn::BinOp::Le, floor, ad);
        let d = dag.select(above, ad, floor);
        dag.div(x, d)
    };
    let n_c = model.contacts.len();
    let (mut arms, mut headings, mut laterals) = (vec![[Dag::ZERO; 3]; n_c], vec![[Dag::ZERO; 3]; n_c], vec![[Dag::ZERO; 3]; n_c]);
    for (ci, c) in model.contacts.iter().enumerate() {
        let Some(b) = c.wheel.body else { continue };
        if c.friction.is_none() && c.side_friction.is_none() {
            continue;
        }
        let st = states[ci];
        let (_, vc) = point_motion(dag, kin, &c.wheel);
        let r_l = dag.sub(c.radius, st.deflection);
        let neg_r = dag.neg(r_l);
        let arm = scale3(dag, neg_r, &st.normal);
        let spin = cross3(dag, &kin.bodies[b].omega(), &arm);
        let runway = &model.runways[c.runway];
        let s_dot = crate::eqn::deriv::partial(dag, &[runway.station], Var::Time)[0];
        let d = runway.direction.map(|x| dag.constant(x));
        let ground = scale3(dag, s_dot, &d);
        let heading = match c.axle {
            None => st.tangent,
            Some(a) => {
                let a = a.map(|x| dag.constant(x));
                let aw = mat_vec(dag, &kin.bodies[b].rot, &a);
                let h = cross3(dag, &aw, &st.normal);
                let hh = dot3(dag, &h, &h);
                let len = dag.sqrt(hh);
                let along = dot3(dag, &h, &d);
                let ahead = dag.bin(crate::eqn::BinOp::Le, Dag::ZERO, along);
                let neg_len = dag.neg(len);
                let signed = dag.select(ahead, len, neg_len);
                h.map(|x| dag.div(x, signed))
            }
        };
        let lateral = cross3(dag, &st.normal, &heading);
        let v_over = add3(dag, &vc, &ground);
        let forward = dot3(dag, &v_over, &heading);
        let spin_h = dot3(dag, &spin, &heading);
        let v_sx = dag.add(forward, spin_h);
        let neg_v_sx = dag.neg(v_sx);
        states[ci].slip = over_floor(dag, neg_v_sx, forward, c.low_speed);
        let v_s = add3(dag, &v_over, &spin);
        let v_sy = dot3(dag, &v_s, &lateral);
        let tan_alpha = over_floor(dag, v_sy, forward, c.low_speed);
        states[ci].slip_angle = dag.un(crate::eqn::UnOp::Atan, tan_alpha);
        (arms[ci], headings[ci], laterals[ci]) = (arm, heading, lateral);
        // Rolling resistance: a moment on the wheel against its rolling.
        let w = dag.neg(spin_h);
        let s = over_floor(dag, w, w, c.low_speed);
        let frs = dag.mul(c.rolling_resistance, st.force);
        let f_rr = dag.mul(frs, s);
        let t_rr = scale3(dag, f_rr, &heading);
        let m_rr = cross3(dag, &arm, &t_rr);
        loads.point_torque(dag, &c.wheel, &m_rr);
    }
    // The friction laws may read any contact's slips (placeholders of the model's measurements).
    for (ci, c) in model.contacts.iter().enumerate() {
        let laws: Vec<NodeId> = [c.friction, c.side_friction].into_iter().flatten().collect();
        if laws.is_empty() {
            continue;
        }
        let mus = dag.substitute(&laws, |v| match v {
            Var::Measure(k) => match model.measures.get(k as usize) {
                Some(TreeMeasure::ContactSlip { contact }) => Some(states[*contact].slip),
                Some(TreeMeasure::ContactSlipAngle { contact }) => Some(states[*contact].slip_angle),
                _ => None,
            },
            _ => None,
        });
        let mut mus = mus.into_iter();
        let mut f = [Dag::ZERO; 3];
        if c.friction.is_some() {
            let fx = dag.mul(mus.next().expect("one per law"), states[ci].force);
            states[ci].drag = dag.neg(fx);
            let fh = scale3(dag, fx, &headings[ci]);
            f = add3(dag, &f, &fh);
        }
        if c.side_friction.is_some() {
            let mu_y = mus.next().expect("one per law");
            let fy = dag.mul(mu_y, states[ci].force);
            let fy = dag.neg(fy);
            states[ci].side_force = fy;
            let fl = scale3(dag, fy, &laterals[ci]);
            f = add3(dag, &f, &fl);
        }
        loads.point_force(dag, &c.wheel, &wheels[ci], &f);
        let m = cross3(dag, &arms[ci], &f);
        loads.point_torque(dag, &c.wheel, &m);
    }
}

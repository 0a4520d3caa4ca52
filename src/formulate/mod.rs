//! From the compiled model to equations: [`formulate`] builds the [`System`].

pub mod aba;
mod aero;
mod airframe_aero;
pub mod constraints;
pub mod dynamics;
pub mod ffrf;
pub mod implicit;
pub mod kinematics;
mod measures;
pub mod newton_euler;

use crate::eqn::{deriv, Dag, NodeId, Var};
use crate::kinds::sym::{mat_vec_t, sub3};
use crate::kinds::Vec3;
use crate::model::{JointRef, Model, TreeMeasure};
use kinematics::Kinematics;

/// One column of the results.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Column {
    pub name: String,
    pub unit: String,
}

/// A point-to-point spring-damper's length, which must stay away from zero: there its
/// direction is undefined and, with a free length or damping, its force jumps. The solver
/// stops with E0605 at zero length, or below 1e-6 of the start length when the free length or
/// damping is not zero.
#[derive(Clone, Debug)]
pub struct Guard {
    /// The length ℓ \[m\].
    pub node: NodeId,
    /// ℓ₀ + c: when this is not zero the force jumps at zero length, so the guard stops earlier.
    pub active: NodeId,
    pub element: String,
    pub span: crate::source::Span,
}

/// The equations of motion of one model.
///
/// Invariants: every node depends only on `Var::Time`, `Var::Q`, `Var::U`, `Var::P` — and
/// `Var::Ud` in `outputs` only (accelerations); no `Var::Measure` is left. `mass` holds the
/// lower triangle of the symmetric positive (semi-)definite M(q, p) row by row (entry (i, j),
/// j ≤ i, at i(i+1)/2 + j); `qdot` is q̇ = N(q) u; `udot` is u̇ = M⁻¹ Q(t, q, u, p). Units:
/// SI, per coordinate (kg, kg·m or kg·m² in `mass`; m/s² or rad/s² in `udot`).
#[derive(Clone, Debug)]
pub struct System {
    pub dag: Dag,
    pub nq: usize,
    pub nu: usize,
    pub np: usize,
    pub mass: Vec<NodeId>,
    pub qdot: Vec<NodeId>,
    /// u̇ = M⁻¹ Q by the articulated-body algorithm (see [`aba`]).
    pub udot: Vec<NodeId>,
    /// Controller states (`Var::Z`), after q and u in the state vector.
    pub nz: usize,
    /// ż of the controller states, their limits applied (over t, q, u, z, p).
    pub zdot: Vec<NodeId>,
    /// Pivots of the joint-space articulated inertias, per speed (see [`aba::Solved`]): M is
    /// singular to working precision where a pivot is not above 1e-14 of M's diagonal entry.
    pub pivots: Vec<NodeId>,
    /// One node per result column, in display units.
    pub outputs: Vec<NodeId>,
    pub columns: Vec<Column>,
    /// For each output (in model order), its first column.
    pub output_first_column: Vec<usize>,
    pub outputs_need_udot: bool,
    pub kinetic: NodeId,
    pub potential: NodeId,
    pub quaternions: Vec<usize>,
    pub guards: Vec<Guard>,
    /// Loop-closure and drive constraint rows (empty for an unconstrained tree).
    pub constraints: constraints::Constraints,
    /// Outputs read the multipliers `Var::Lambda` (reactions, drive forces).
    pub outputs_need_lambda: bool,
    /// Per spring-damper (model order): its name, length or coordinate \[m or rad\] and force
    /// \[N or N·m\], for result files.
    pub springs: Vec<(String, NodeId, NodeId)>,
}

impl System {
    /// Index of the lower-triangle entry (i, j) of M.
    pub fn mass_index(i: usize, j: usize) -> usize {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        r * (r + 1) / 2 + c
    }
}

/// Builds the equations of motion and the outputs of a model.
pub fn formulate(model: &Model) -> System {
    let mut dag = model.dag.clone();
    // About 400 nodes per body in a chain (measured: 2014 at 8 links, 26906 at 64), so that
    // the node table is not rehashed a dozen times on the way.
    dag.reserve(400 * model.bodies.len() + 256);
    let (kin, motions) = kinematics::kinematics(model, &mut dag);
    let mut dy = dynamics::dynamics(model, &mut dag, &kin);
    let cons = constraints::constraints(model, &mut dag, &kin, &dy.contact_state);
    let ext = body_frame_loads(model, &mut dag, &kin, &dy);
    let flexible_solved = if model.flexible.is_empty() { None } else { Some(flexible_accelerations(model, &mut dag, &kin, &mut dy)) };
    // Measurements used by outputs.
    let mut meas_nodes = Vec::with_capacity(model.measures.len());
    let mut lazy = Lazy { reactions: None, defaults: None };
    for m in &model.measures {
        meas_nodes.push(measure(model, &mut dag, &kin, &dy, &cons, &mut lazy, m));
    }
    let (outputs, columns, first) = output_nodes(model, &mut dag, &meas_nodes);
    let outputs_need_udot = dag.depends_on(&outputs, |v| matches!(v, Var::Ud(_)));
    let outputs_need_lambda = dag.depends_on(&outputs, |v| matches!(v, Var::Lambda(_)));
    let solved = match flexible_solved {
        None => aba::solve(model, &mut dag, &motions, &ext, &dy.joint_force, &kin.qdot),
        Some(sv) => sv,
    };
    let guards = spring_guards(model, &mut dag, &dy);
    let mut zdot = state_derivatives(model, &mut dag, &meas_nodes);
    // The inflow states of the aero elements: their derivatives come from the kinematics.
    for (a, nodes) in model.aeros.iter().zip(&dy.aero) {
        zdot[a.z_offset..a.z_offset + nodes.zdot.len()].copy_from_slice(&nodes.zdot);
    }
    System {
        nz: zdot.len(),
        zdot,
        nq: model.nq(),
        nu: model.nu(),
        np: model.params.len(),
        mass: dy.mass.clone(),
        qdot: kin.qdot.clone(),
        udot: solved.udot,
        pivots: solved.pivots,
        outputs,
        columns,
        output_first_column: first,
        outputs_need_udot,
        kinetic: dy.kinetic,
        potential: dy.potential,
        quaternions: model.quaternions.clone(),
        guards,
        constraints: cons,
        outputs_need_lambda,
        springs: model.springs.iter().zip(&dy.spring_state).map(|(s, (l, f))| (s.name.clone(), *l, *f)).collect(),
        dag,
    }
}

/// Spring-damper forces in each body's frame, about its origin, for the articulated-body
/// algorithm: f = Rᵀ F, n = Rᵀ N_c + c × f (c: centre of mass in the body frame).
fn body_frame_loads(model: &Model, dag: &mut Dag, kin: &kinematics::Kinematics, dy: &dynamics::Dynamics) -> Vec<kinematics::Spatial> {
    (0..model.bodies.len())
        .map(|b| {
            let rt = crate::kinds::sym::transpose(&kin.bodies[b].rot);
            let f = crate::kinds::sym::mat_vec(dag, &rt, &dy.applied_force[b]);
            let nc = crate::kinds::sym::mat_vec(dag, &rt, &dy.applied_moment[b]);
            let cf = crate::kinds::sym::cross3(dag, &model.bodies[b].com, &f);
            let n = crate::kinds::sym::add3(dag, &nc, &cf);
            [n[0], n[1], n[2], f[0], f[1], f[2]]
        })
        .collect()
}

/// Flexible bodies: M = ∂r/∂u̇ of the Newton–Euler residual (without the constraint
/// reactions), h = r at u̇ = 0, u̇ = −M⁻¹h by a symbolic LDLᵀ (the articulated-body algorithm
/// covers rigid bodies only), and T = ½ uᵀ M u (M and T into `dy`).
fn flexible_accelerations(model: &Model, dag: &mut Dag, kin: &kinematics::Kinematics, dy: &mut dynamics::Dynamics) -> aba::Solved {
    let id = newton_euler::inverse_dynamics(model, dag, kin, dy, &constraints::Constraints::default(), newton_euler::Motion::Dynamic);
    let nu = model.nu();
    let mut mass = vec![Dag::ZERO; nu * (nu + 1) / 2];
    for j in 0..nu {
        let col = deriv::partial(dag, &id.residual, Var::Ud(j as u32));
        for i in j..nu {
            mass[System::mass_index(i, j)] = col[i];
        }
    }
    let h = dag.substitute(&id.residual, |v| match v {
        Var::Ud(_) => Some(Dag::ZERO),
        _ => None,
    });
    let rhs: Vec<NodeId> = h.iter().map(|x| dag.neg(*x)).collect();
    let (udot, pivots) = ffrf::ldl_solve(dag, &mass, &rhs);
    let u: Vec<NodeId> = (0..nu).map(|i| dag.var(Var::U(i as u32))).collect();
    let mut t = Vec::new();
    for i in 0..nu {
        for j in 0..nu {
            let x = dag.mul(u[i], mass[System::mass_index(i, j)]);
            t.push(dag.mul(x, u[j]));
        }
    }
    let s = dag.sum(t);
    let half = dag.constant(0.5);
    dy.kinetic = dag.mul(half, s);
    dy.mass = mass;
    aba::Solved { udot, pivots }
}

/// The output nodes (measurements substituted, scaled to the output's unit), their columns
/// and each output's first column.
fn output_nodes(model: &Model, dag: &mut Dag, meas_nodes: &[NodeId]) -> (Vec<NodeId>, Vec<Column>, Vec<usize>) {
    let mut outputs = Vec::new();
    let mut columns = Vec::new();
    let mut first = Vec::new();
    for o in &model.outputs {
        first.push(columns.len());
        let subst = dag.substitute(&o.components, |v| match v {
            Var::Measure(k) => Some(meas_nodes[k as usize]),
            _ => None,
        });
        for (n, name) in subst.into_iter().zip(o.columns()) {
            let n = if o.scale != 1.0 {
                let s = dag.constant(o.scale);
                dag.mul(n, s)
            } else {
                n
            };
            outputs.push(n);
            columns.push(Column { name, unit: o.unit.clone() });
        }
    }
    (outputs, columns, first)
}

/// ż of each controller state: its derivative with the measurements substituted, held at a
/// limit while it would push the state past it (anti-windup), and bounded by its rate limit.
fn state_derivatives(model: &Model, dag: &mut Dag, meas_nodes: &[NodeId]) -> Vec<NodeId> {
    use crate::eqn::BinOp;
    let mut zdot = Vec::with_capacity(model.states.len());
    for (i, s) in model.states.iter().enumerate() {
        let mut f = dag.substitute(&[s.derivative], |v| match v {
            Var::Measure(k) => Some(meas_nodes[k as usize]),
            _ => None,
        })[0];
        let z = dag.var(Var::Z(i as u32));
        if let Some(r) = s.rate_limit {
            let lo = dag.neg(r);
            let upper = dag.bin(BinOp::Min, f, r);
            f = dag.bin(BinOp::Max, upper, lo);
        }
        // At a limit and pushing outward: ż = 0 (the integrator holds; it leaves the limit
        // as soon as the derivative turns back).
        if let Some(hi) = s.max {
            let at = dag.bin(BinOp::Le, hi, z);
            let out = dag.bin(BinOp::Lt, Dag::ZERO, f);
            let hold = dag.bin(BinOp::And, at, out);
            f = dag.select(hold, Dag::ZERO, f);
        }
        if let Some(lo) = s.min {
            let at = dag.bin(BinOp::Le, z, lo);
            let out = dag.bin(BinOp::Lt, f, Dag::ZERO);
            let hold = dag.bin(BinOp::And, at, out);
            f = dag.select(hold, Dag::ZERO, f);
        }
        zdot.push(f);
    }
    zdot
}

/// The spring lengths that must stay positive, with the node that says when they count.
fn spring_guards(model: &Model, dag: &mut Dag, dy: &dynamics::Dynamics) -> Vec<Guard> {
    dy.guards
        .iter()
        .map(|(n, s)| {
            let sp = &model.springs[*s];
            let active = match &sp.kind {
                crate::model::SpringKind::PointToPoint { free_length, .. } => dag.add(*free_length, sp.damping),
                crate::model::SpringKind::Joint { .. } => Dag::ONE,
            };
            Guard { node: *n, active, element: sp.name.clone(), span: sp.span }
        })
        .collect()
}

/// Position of a point relative to a body, in that body's frame (world frame for the ground).
fn relative_position(dag: &mut Dag, kin: &Kinematics, p: &crate::model::TreePoint, rel: Option<usize>) -> Vec3 {
    // (A node of a flexible body moves with the modes: `point_motion` adds its displacement.)
    let (pos, _) = dynamics::point_motion(dag, kin, p);
    match rel {
        None => pos,
        Some(b) => {
            let k = &kin.bodies[b];
            let d = sub3(dag, &pos, &k.pos);
            mat_vec_t(dag, &k.rot, &d)
        }
    }
}

/// What measurements share, built on first use.
struct Lazy {
    /// Newton–Euler joint wrenches of the tree joints.
    reactions: Option<Vec<kinematics::Spatial>>,
    /// Parameter defaults.
    defaults: Option<Vec<f64>>,
}

impl Lazy {
    fn defaults(&mut self, model: &Model, dag: &Dag) -> Vec<f64> {
        self.defaults
            .get_or_insert_with(|| {
                let nodes: Vec<NodeId> = model.params.iter().map(|p| p.default).collect();
                dag.eval(&nodes, |_| 0.0)
            })
            .clone()
    }
}

fn measure(
    model: &Model,
    dag: &mut Dag,
    kin: &Kinematics,
    dy: &dynamics::Dynamics,
    cons: &constraints::Constraints,
    lazy: &mut Lazy,
    m: &TreeMeasure,
) -> NodeId {
    match *m {
        TreeMeasure::Coordinate { joint: JointRef::Tree(j) } => dag.var(Var::Q(model.joints[j].q_offset as u32)),
        TreeMeasure::Rate { joint: JointRef::Tree(j) } => dag.var(Var::U(model.joints[j].u_offset as u32)),
        TreeMeasure::Coordinate { joint: JointRef::Loop(l) } => {
            let d = lazy.defaults(model, dag);
            constraints::loop_coordinate(dag, kin, &model.loops[l], &d)
        }
        TreeMeasure::Rate { joint: JointRef::Loop(l) } => {
            let d = lazy.defaults(model, dag);
            let c = constraints::loop_coordinate(dag, kin, &model.loops[l], &d);
            deriv::time_derivative(dag, &[c], &kin.qdot, false)[0]
        }
        TreeMeasure::Reaction { joint, frame, comp } | TreeMeasure::ReactionTorque { joint, frame, comp } => {
            let force = matches!(m, TreeMeasure::Reaction { .. });
            let world: Vec3 = match joint {
                JointRef::Loop(l) => {
                    let (f, n) = constraints::loop_reaction(dag, cons, l);
                    if force {
                        f
                    } else {
                        n
                    }
                }
                JointRef::Tree(j) => {
                    let w = lazy.reactions.get_or_insert_with(|| {
                        newton_euler::inverse_dynamics(model, dag, kin, dy, cons, newton_euler::Motion::Dynamic).joint_wrench
                    });
                    let o = if force { 3 } else { 0 };
                    [w[j][o], w[j][o + 1], w[j][o + 2]]
                }
            };
            measures::in_frame(dag, kin, frame, &world)[comp as usize]
        }
        TreeMeasure::AngularAcceleration { body, relative_to, frame, comp } => {
            measures::angular_acceleration(dag, kin, body, relative_to, frame, comp)
        }
        TreeMeasure::PlanarAngle { body } => {
            let d = lazy.defaults(model, dag);
            measures::planar_angle(dag, kin, &d, body)
        }
        TreeMeasure::Rotation { body, relative_to, row, col } => measures::rotation(kin, dag, body, relative_to, row, col),
        TreeMeasure::SpecificForce { point, frame, comp } => measures::specific_force(model, dag, kin, &point, frame, comp),
        TreeMeasure::BodyEnergy { body, kinetic } => measures::body_energy(model, dag, kin, dy, body, kinetic),
        TreeMeasure::RunwayHeight { point, runway, rate } => measures::runway_height(model, dag, kin, &point, runway, rate),
        TreeMeasure::Drive { joint } => {
            let r = cons.rows.iter().position(|r| r.owner == constraints::RowOwner::Drive(joint)).expect("a driven joint has a drive row");
            let lam = dag.var(Var::Lambda(r as u32));
            dag.neg(lam)
        }
        TreeMeasure::Aero { aero, quantity } => {
            let a = &dy.aero[aero];
            match quantity {
                crate::sema::hir::AeroQuantity::Thrust => a.thrust,
                crate::sema::hir::AeroQuantity::Torque => a.torque,
                crate::sema::hir::AeroQuantity::Power => a.power,
                crate::sema::hir::AeroQuantity::WindSpeed => a.wind_speed,
            }
        }
        TreeMeasure::Airframe { element, field } => dy.airframes[element].field(field),
        TreeMeasure::CouplerLoad { coupler } => {
            let r = cons.rows.iter().position(|r| r.owner == constraints::RowOwner::Coupler(coupler)).expect("a coupler has a row");
            let lam = dag.var(Var::Lambda(r as u32));
            dag.neg(lam)
        }
        TreeMeasure::Position { point, relative_to, comp } => relative_position(dag, kin, &point, relative_to)[comp as usize],
        TreeMeasure::Velocity { point, relative_to, comp } => {
            let p = relative_position(dag, kin, &point, relative_to)[comp as usize];
            deriv::time_derivative(dag, &[p], &kin.qdot, false)[0]
        }
        TreeMeasure::Acceleration { point, relative_to, comp } => {
            let p = relative_position(dag, kin, &point, relative_to)[comp as usize];
            let v = deriv::time_derivative(dag, &[p], &kin.qdot, false)[0];
            deriv::time_derivative(dag, &[v], &kin.qdot, true)[0]
        }
        TreeMeasure::AngularVelocity { body, relative_to, frame, comp } => {
            let w = |b: Option<usize>| match b {
                None => [Dag::ZERO; 3],
                Some(b) => {
                    let v = kin.bodies[b].vel;
                    [v[0], v[1], v[2]]
                }
            };
            let (wb, wr) = (w(body), w(relative_to));
            let d = sub3(dag, &wb, &wr);
            match frame {
                None => d[comp as usize],
                Some(f) => mat_vec_t(dag, &kin.bodies[f].rot, &d)[comp as usize],
            }
        }
        TreeMeasure::SpringForce { spring } => dy.spring_state[spring].1,
        TreeMeasure::SpringLength { spring } => dy.spring_state[spring].0,
        TreeMeasure::KineticEnergy => dy.kinetic,
        TreeMeasure::PotentialEnergy => dy.potential,
        TreeMeasure::LinearMomentum { comp } => dy.momentum[3 + comp as usize],
        TreeMeasure::AngularMomentum { comp } => dy.momentum[comp as usize],
        TreeMeasure::ContactDeflection { contact } => dy.contact_state[contact].deflection,
        TreeMeasure::ContactDeflectionRate { contact } => dy.contact_state[contact].rate,
        TreeMeasure::ContactForce { contact } => dy.contact_state[contact].force,
        TreeMeasure::ContactStation { contact } => dy.contact_state[contact].station,
        TreeMeasure::ContactElevation { contact } => dy.contact_state[contact].elevation,
        TreeMeasure::ContactSlip { contact } => dy.contact_state[contact].slip,
        TreeMeasure::ContactDrag { contact } => dy.contact_state[contact].drag,
        TreeMeasure::ContactSlipAngle { contact } => dy.contact_state[contact].slip_angle,
        TreeMeasure::ContactSideForce { contact } => dy.contact_state[contact].side_force,
        TreeMeasure::ModalCoordinate { flex, mode } => dag.var(Var::Q((model.flexible[flex].q_offset + mode) as u32)),
        TreeMeasure::ElasticRotation { point, comp } | TreeMeasure::SectionLoad { point, comp, .. } => {
            let b = point.body.expect("on a flexible body");
            let f = &model.flexible[model.bodies[b].flex.expect("on a flexible body")];
            let node = point.node.expect("matched to a node");
            let coef: Vec<f64> = match m {
                TreeMeasure::ElasticRotation { .. } => f.node_rotations[node].iter().map(|r| r[comp as usize]).collect(),
                TreeMeasure::SectionLoad { moment, .. } => {
                    f.section_loads[node].iter().map(|l| l[comp as usize + if *moment { 3 } else { 0 }]).collect()
                }
                _ => unreachable!(),
            };
            let (eta, _) = ffrf::coordinates(dag, f);
            let t: Vec<NodeId> = coef
                .iter()
                .zip(&eta)
                .filter(|(c, _)| **c != 0.0)
                .map(|(c, e)| {
                    let c = dag.constant(*c);
                    dag.mul(c, *e)
                })
                .collect();
            dag.sum(t)
        }
    }
}

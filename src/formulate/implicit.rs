//! The equations of motion in residual form, for the implicit integrator and static
//! equilibrium:
//!
//!   r(t, q, u, u̇, λ) = M(q) u̇ + c(q, u) − Q(t, q, u) + Gᵀ λ = 0,   Φ(q, t) = 0,
//!
//! with r from the Newton–Euler algorithm ([`super::newton_euler`]) and its exact Jacobians
//! by symbolic differentiation on the DAG (no finite differences):
//!
//! - K = ∂r/∂q · N(q) — the tangent stiffness per increment of the speeds' coordinates
//!   (a directional derivative along q̇ = N(q) e_k, so rotations parametrised by quaternions
//!   are differentiated along their body-axis increments; for q̇ = u it is ∂r/∂q);
//! - C = ∂r/∂u — the tangent damping (gyroscopic, velocity-product and damper terms);
//! - ∂r/∂u̇ = M and ∂r/∂λ = Gᵀ come from the mass and constraint tapes.
//!
//! At u = 0, u̇ = 0 the same tape gives the static residual −Q + Gᵀλ and its stiffness.
//! These equations are derived only for the analyses that need them, from a fresh
//! formulation, so that plain simulation pays nothing for them; the builder of the compiled
//! model (`analysis::compiled`) schedules them into tapes.

use super::{constraints, dynamics, kinematics, newton_euler};
use crate::eqn::{deriv, Dag, NodeId, Var};
use crate::model::Model;

/// Equations to schedule as one tape: roots on the DAG they were derived on (the system's,
/// extended), over the system's inputs t, q, u, u̇, p, λ.
pub struct Roots {
    /// The tape's name in emitted code.
    pub name: &'static str,
    pub dag: Dag,
    pub roots: Vec<NodeId>,
}

/// The residual and its Jacobians, on one DAG.
pub struct Residual {
    pub dag: Dag,
    /// \[r (nu)\].
    pub residual: Vec<NodeId>,
    /// \[r (nu) | K (nu × nu, row-major) | C (nu × nu)\].
    pub jacobian: Vec<NodeId>,
}

/// The residual of a model and its exact Jacobians K and C (same inputs as the model's other
/// equations): \[r (nu)\] and \[r (nu) | K (nu × nu, row-major) | C (nu × nu)\] over
/// t, q, u, u̇, p, λ.
pub fn residual_jacobian(model: &Model) -> Residual {
    let (mut dag, r, qdot) = residual(model);
    let nu = model.nu();
    let mut k = vec![Dag::ZERO; nu * nu];
    let mut c = vec![Dag::ZERO; nu * nu];
    for j in 0..nu {
        // Tangent of q along the j-th speed: ∂q̇/∂u_j (q̇ is linear in u).
        let dir: Vec<NodeId> = deriv::partial(&mut dag, &qdot, Var::U(j as u32));
        let dk = deriv::directional(&mut dag, &r, |v| match v {
            Var::Q(i) => Some(dir[i as usize]),
            _ => None,
        });
        let dc = deriv::partial(&mut dag, &r, Var::U(j as u32));
        for i in 0..nu {
            k[i * nu + j] = dk[i];
            c[i * nu + j] = dc[i];
        }
    }
    let mut jacobian = r.clone();
    jacobian.extend(k);
    jacobian.extend(c);
    Residual { dag, residual: r, jacobian }
}

/// The residual r of the Newton–Euler equations with constraint reactions, and q̇ = N(q) u.
fn residual(model: &Model) -> (Dag, Vec<NodeId>, Vec<NodeId>) {
    let mut dag: Dag = model.dag.clone();
    let (kin, _) = kinematics::kinematics(model, &mut dag);
    let dy = dynamics::dynamics(model, &mut dag, &kin);
    let cons = constraints::constraints(model, &mut dag, &kin, &dy.contact_state);
    let id = newton_euler::inverse_dynamics(model, &mut dag, &kin, &dy, &cons, newton_euler::Motion::Dynamic);
    (dag, id.residual, kin.qdot)
}

/// The input matrix of the residual, ∂r/∂w (nu × loads, row-major): the derivatives with
/// respect to the parameters that carry the load inputs' increments (`model::inputs`).
pub fn input_jacobian(model: &Model, load_params: &[usize]) -> Roots {
    let (mut dag, r, _) = residual(model);
    let nu = model.nu();
    let nw = load_params.len();
    let mut b = vec![Dag::ZERO; nu * nw];
    for (k, p) in load_params.iter().enumerate() {
        let col = deriv::partial(&mut dag, &r, Var::P(*p as u32));
        for i in 0..nu {
            b[i * nw + k] = col[i];
        }
    }
    Roots { name: "input_jacobian", dag, roots: b }
}

/// The kinematic terms of the increments along the speeds, for linear models at moving states
/// of joints whose q̇ = N(q) u has N depending on q (ball and free joints): with
/// δq = N δx, δq̇ = δ(N u) gives N δẋ = N δu + (D − Ṅ) δx, D e_j = ∂(N u)/∂q · N e_j and
/// Ṅ e_j = ∂(N e_j)/∂q · N u. Roots: \[N | D | Ṅ\], each nq × nu row-major.
pub fn kinematic_terms(sys: &crate::formulate::System) -> Roots {
    let mut dag: Dag = sys.dag.clone();
    let (nq, nu) = (sys.nq, sys.nu);
    let cols: Vec<Vec<NodeId>> = (0..nu).map(|j| deriv::partial(&mut dag, &sys.qdot, Var::U(j as u32))).collect();
    let mut n = vec![Dag::ZERO; nq * nu];
    let mut d = vec![Dag::ZERO; nq * nu];
    let mut nd = vec![Dag::ZERO; nq * nu];
    for j in 0..nu {
        let dj = deriv::directional(&mut dag, &sys.qdot, |v| match v {
            Var::Q(i) => Some(cols[j][i as usize]),
            _ => None,
        });
        let qd = sys.qdot.clone();
        let ndj = deriv::directional(&mut dag, &cols[j], |v| match v {
            Var::Q(i) => Some(qd[i as usize]),
            _ => None,
        });
        for i in 0..nq {
            n[i * nu + j] = cols[j][i];
            d[i * nu + j] = dj[i];
            nd[i * nu + j] = ndj[i];
        }
    }
    let mut roots = n;
    roots.extend(d);
    roots.extend(nd);
    Roots { name: "kinematics", dag, roots }
}

/// The curvature of the constraint rows for linearizing a moving constrained model:
/// A_q = ∂(G u̇ − γ)/∂q and A_u = ∂(G u̇ − γ)/∂u (the acceleration-level rows, at the u̇ of the
/// input), and H_q = ∂(G u + Φ_t)/∂q (the velocity-level rows). Roots: \[A_q | A_u | H_q\],
/// nc × nq, nc × nu, nc × nq, row-major.
pub fn curvature(sys: &crate::formulate::System) -> Roots {
    let mut dag: Dag = sys.dag.clone();
    let (nq, nu) = (sys.nq, sys.nu);
    let c = &sys.constraints;
    let nc = c.len();
    let mut acc = Vec::with_capacity(nc);
    let mut vel = Vec::with_capacity(nc);
    for r in 0..nc {
        let mut ta = Vec::with_capacity(nu + 1);
        let mut tv = Vec::with_capacity(nu + 1);
        for k in 0..nu {
            let g = c.jac_u[r * nu + k];
            if g != Dag::ZERO {
                let ud = dag.var(Var::Ud(k as u32));
                let u = dag.var(Var::U(k as u32));
                ta.push(dag.mul(g, ud));
                tv.push(dag.mul(g, u));
            }
        }
        let gud = dag.sum(ta);
        acc.push(dag.sub(gud, c.gamma[r]));
        let gu = dag.sum(tv);
        vel.push(dag.add(gu, c.phi_t[r]));
    }
    let mut aq = vec![Dag::ZERO; nc * nq];
    let mut hq = vec![Dag::ZERO; nc * nq];
    for k in 0..nq {
        let da = deriv::partial(&mut dag, &acc, Var::Q(k as u32));
        let dh = deriv::partial(&mut dag, &vel, Var::Q(k as u32));
        for r in 0..nc {
            aq[r * nq + k] = da[r];
            hq[r * nq + k] = dh[r];
        }
    }
    let mut au = vec![Dag::ZERO; nc * nu];
    for k in 0..nu {
        let da = deriv::partial(&mut dag, &acc, Var::U(k as u32));
        for r in 0..nc {
            au[r * nu + k] = da[r];
        }
    }
    let mut roots = aq;
    roots.extend(au);
    roots.extend(hq);
    Roots { name: "curvature", dag, roots }
}

/// The Jacobians of the controller states for a linear model (`nz` > 0): \[F_x | F_u\]
/// (nz × nu each: ż along the increments of the speeds, as K, and along the speeds), F_z
/// (nz × nz), U_z = ∂u̇/∂z of the unconstrained accelerations (nu × nz: M U_z is the
/// generalized load of a state increment), Y_z (outputs × nz) and F_w = ∂ż/∂w (nz × loads:
/// an input that the states' rates read directly, such as the wind of an `aero` element's
/// inflow states), row-major.
pub fn state_jacobian(sys: &crate::formulate::System, load_params: &[usize]) -> Roots {
    let mut dag: Dag = sys.dag.clone();
    let (nz, nu, ny) = (sys.nz, sys.nu, sys.outputs.len());
    let mut fx = vec![Dag::ZERO; nz * nu];
    let mut fu = vec![Dag::ZERO; nz * nu];
    for j in 0..nu {
        let dir: Vec<NodeId> = deriv::partial(&mut dag, &sys.qdot, Var::U(j as u32));
        let dx = deriv::directional(&mut dag, &sys.zdot, |v| match v {
            Var::Q(i) => Some(dir[i as usize]),
            _ => None,
        });
        let du = deriv::partial(&mut dag, &sys.zdot, Var::U(j as u32));
        for i in 0..nz {
            fx[i * nu + j] = dx[i];
            fu[i * nu + j] = du[i];
        }
    }
    let mut fz = vec![Dag::ZERO; nz * nz];
    let mut uz = vec![Dag::ZERO; nu * nz];
    let mut yz = vec![Dag::ZERO; ny * nz];
    for k in 0..nz {
        let v = Var::Z(k as u32);
        let df = deriv::partial(&mut dag, &sys.zdot, v);
        let du = deriv::partial(&mut dag, &sys.udot, v);
        let dy = deriv::partial(&mut dag, &sys.outputs, v);
        for i in 0..nz {
            fz[i * nz + k] = df[i];
        }
        for i in 0..nu {
            uz[i * nz + k] = du[i];
        }
        for i in 0..ny {
            yz[i * nz + k] = dy[i];
        }
    }
    let nw = load_params.len();
    let mut fw = vec![Dag::ZERO; nz * nw];
    for (k, p) in load_params.iter().enumerate() {
        let col = deriv::partial(&mut dag, &sys.zdot, Var::P(*p as u32));
        for i in 0..nz {
            fw[i * nw + k] = col[i];
        }
    }
    let mut roots = fx;
    roots.extend(fu);
    roots.extend(fz);
    roots.extend(uz);
    roots.extend(yz);
    roots.extend(fw);
    Roots { name: "state_jacobian", dag, roots }
}

/// The Jacobians of the outputs for a linear model: \[Y_x | Y_u | Y_u̇\], each (outputs × nu)
/// row-major, then Y_w (outputs × inputs, the derivatives with respect to the inputs'
/// parameters `input_params`), with Y_x = ∂y/∂q·N (per increment along the speeds, as K) — over the same inputs
/// as the other tapes. Outputs that read the multipliers are differentiated with λ held.
pub fn output_jacobian(sys: &crate::formulate::System, input_params: &[usize]) -> Roots {
    let mut dag: Dag = sys.dag.clone();
    let (ny, nu) = (sys.outputs.len(), sys.nu);
    let mut yx = vec![Dag::ZERO; ny * nu];
    let mut yu = vec![Dag::ZERO; ny * nu];
    let mut yud = vec![Dag::ZERO; ny * nu];
    for j in 0..nu {
        let dir: Vec<NodeId> = deriv::partial(&mut dag, &sys.qdot, Var::U(j as u32));
        let dx = deriv::directional(&mut dag, &sys.outputs, |v| match v {
            Var::Q(i) => Some(dir[i as usize]),
            _ => None,
        });
        let du = deriv::partial(&mut dag, &sys.outputs, Var::U(j as u32));
        let dud = deriv::partial(&mut dag, &sys.outputs, Var::Ud(j as u32));
        for i in 0..ny {
            yx[i * nu + j] = dx[i];
            yu[i * nu + j] = du[i];
            yud[i * nu + j] = dud[i];
        }
    }
    let nw = input_params.len();
    let mut yw = vec![Dag::ZERO; ny * nw];
    for (k, p) in input_params.iter().enumerate() {
        let col = deriv::partial(&mut dag, &sys.outputs, Var::P(*p as u32));
        for i in 0..ny {
            yw[i * nw + k] = col[i];
        }
    }
    let mut roots = yx;
    roots.extend(yu);
    roots.extend(yud);
    roots.extend(yw);
    Roots { name: "output_jacobian", dag, roots }
}

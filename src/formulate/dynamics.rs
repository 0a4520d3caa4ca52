//! Equations of motion M(q) u̇ = Q(t, q, u) of the tree.
//!
//! - M by the composite-rigid-body algorithm: M_kl = S_kᵀ I^c_b S_l, where b is the deeper of
//!   the two joints' bodies and I^c_b the composite spatial inertia of b's subtree
//!   (Featherstone 2008, §6.2).
//! - Q = −τ(u̇ = 0) + joint forces, τ by the recursive Newton–Euler algorithm in world
//!   coordinates: f_i = I_i A_i + V_i ×* I_i V_i − f_ext,i, accumulated from the leaves,
//!   τ_k = S_kᵀ f^c (Featherstone §5.3). The bias accelerations A_i = (∂V_i/∂q) q̇ come from
//!   symbolic differentiation of the velocities on the DAG, so every joint type is handled by
//!   the same code.

use super::kinematics::{Kinematics, Spatial};
use crate::eqn::{deriv, Dag, NodeId, Var};
use crate::model::{add3, cross3, dot3, mat_mul, norm, scale3, sub3, transpose, Model, SpringKind, TreePoint};
use crate::sema::builtins::mat_vec;
use crate::sema::hir::{Mat3, Vec3};

/// Spatial inertia about the world origin: mass, first moment h = m c \[kg·m\], rotational
/// inertia J_O about the origin \[kg·m²\].
#[derive(Clone, Copy, Debug)]
pub struct SpatialInertia {
    pub m: NodeId,
    pub h: Vec3,
    pub j: Mat3,
}

impl SpatialInertia {
    /// Momentum I·V = \[J ω + h × v; m v − h × ω\].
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

    pub fn add(&self, dag: &mut Dag, o: &SpatialInertia) -> SpatialInertia {
        let m = dag.add(self.m, o.m);
        let h = add3(dag, &self.h, &o.h);
        let j = [0, 1, 2].map(|r| [0, 1, 2].map(|c| dag.add(self.j[r][c], o.j[r][c])));
        SpatialInertia { m, h, j }
    }
}

pub fn dot6(dag: &mut Dag, a: &Spatial, b: &Spatial) -> NodeId {
    let t: Vec<NodeId> = (0..6).map(|i| dag.mul(a[i], b[i])).collect();
    dag.sum(t)
}

/// V ×* F = \[ω × n + v × f; ω × f\].
fn cross_force(dag: &mut Dag, v: &Spatial, f: &Spatial) -> Spatial {
    let w = [v[0], v[1], v[2]];
    let lv = [v[3], v[4], v[5]];
    let n = [f[0], f[1], f[2]];
    let lf = [f[3], f[4], f[5]];
    let a = cross3(dag, &w, &n);
    let b = cross3(dag, &lv, &lf);
    let ang = add3(dag, &a, &b);
    let lin = cross3(dag, &w, &lf);
    [ang[0], ang[1], ang[2], lin[0], lin[1], lin[2]]
}

/// Spatial force of a point force F (world) applied at world point P: \[P × F; F\].
fn point_force(dag: &mut Dag, p: &Vec3, f: &Vec3) -> Spatial {
    let m = cross3(dag, p, f);
    [m[0], m[1], m[2], f[0], f[1], f[2]]
}

/// Everything the formulation derives from the kinematics.
pub struct Dynamics {
    /// Lower triangle of M, row-major.
    pub mass: Vec<NodeId>,
    pub force: Vec<NodeId>,
    pub inertia: Vec<SpatialInertia>,
    /// Kinetic and potential energy \[J\].
    pub kinetic: NodeId,
    pub potential: NodeId,
    /// Σ I_i V_i: \[angular momentum about the origin; linear momentum\].
    pub momentum: Spatial,
    /// Per spring: (length or coordinate, force) nodes.
    pub spring_state: Vec<(NodeId, NodeId)>,
    /// Point-to-point spring lengths that must stay positive, with the spring index.
    pub guards: Vec<(NodeId, usize)>,
}

/// World position and velocity of a point on a body.
pub fn point_motion(dag: &mut Dag, kin: &Kinematics, p: &TreePoint) -> (Vec3, Vec3) {
    match p.body {
        None => (p.offset, [Dag::ZERO; 3]),
        Some(b) => {
            let k = &kin.bodies[b];
            let r = mat_vec(dag, &k.rot, &p.offset);
            let pos = add3(dag, &k.pos, &r);
            let w = [k.vel[0], k.vel[1], k.vel[2]];
            let vo = [k.vel[3], k.vel[4], k.vel[5]];
            let wr = cross3(dag, &w, &pos);
            (pos, add3(dag, &vo, &wr))
        }
    }
}

pub fn dynamics(model: &Model, dag: &mut Dag, kin: &Kinematics) -> Dynamics {
    let nb = model.bodies.len();
    let nu = model.nu();
    // Spatial inertia of each body about the world origin.
    let mut inertia = Vec::with_capacity(nb);
    for (b, k) in model.bodies.iter().zip(&kin.bodies) {
        let rc = mat_vec(dag, &k.rot, &b.com);
        let c = add3(dag, &k.pos, &rc);
        let h = scale3(dag, b.mass, &c);
        let ri = mat_mul(dag, &k.rot, &b.inertia);
        let rt = transpose(&k.rot);
        let iw = mat_mul(dag, &ri, &rt);
        let cc = dot3(dag, &c, &c);
        let mut j = iw;
        for r in 0..3 {
            for s in 0..3 {
                // m (|c|² δ_rs − c_r c_s)
                let crs = dag.mul(c[r], c[s]);
                let term = if r == s { dag.sub(cc, crs) } else { dag.neg(crs) };
                let mt = dag.mul(b.mass, term);
                j[r][s] = dag.add(j[r][s], mt);
            }
        }
        inertia.push(SpatialInertia { m: b.mass, h, j });
    }
    // Composite inertias, leaves first (children have larger tree indices).
    let mut composite = inertia.clone();
    for i in (0..nb).rev() {
        if let Some(p) = model.joints[i].parent {
            let sum = composite[p].add(dag, &composite[i]);
            composite[p] = sum;
        }
    }
    let mut mass = vec![Dag::ZERO; nu * (nu + 1) / 2];
    for (b, comp) in composite.iter().enumerate() {
        for &(l, sl) in &kin.bodies[b].columns {
            let f = comp.apply(dag, &sl);
            let mut a = Some(b);
            while let Some(ai) = a {
                for &(k, sk) in &kin.bodies[ai].columns {
                    if ai == b && k > l {
                        continue;
                    }
                    let (r, c) = if k > l { (k, l) } else { (l, k) };
                    mass[r * (r + 1) / 2 + c] = dot6(dag, &sk, &f);
                }
                a = model.joints[ai].parent;
            }
        }
    }
    // Bias accelerations (u̇ = 0).
    let vel_nodes: Vec<NodeId> = kin.bodies.iter().flat_map(|k| k.vel).collect();
    let acc_nodes = deriv::time_derivative(dag, &vel_nodes, &kin.qdot, false);
    let g = model.gravity;
    let mut ext: Vec<Spatial> = inertia
        .iter()
        .map(|i| {
            let mg = scale3(dag, i.m, &g);
            let hg = cross3(dag, &i.h, &g);
            [hg[0], hg[1], hg[2], mg[0], mg[1], mg[2]]
        })
        .collect();
    let mut gen_force = vec![Dag::ZERO; nu];
    let mut potential = Dag::ZERO;
    for i in &inertia {
        let gh = dot3(dag, &g, &i.h);
        potential = dag.sub(potential, gh);
    }
    let mut spring_state = Vec::new();
    let mut guards = Vec::new();
    let half = dag.constant(0.5);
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
                let fa = scale3(dag, per_len, &d);
                if let Some(ba) = a.body {
                    let sf = point_force(dag, &ra, &fa);
                    ext[ba] = [0, 1, 2, 3, 4, 5].map(|c| dag.add(ext[ba][c], sf[c]));
                }
                if let Some(bb) = b.body {
                    let fb = fa.map(|x| dag.neg(x));
                    let sf = point_force(dag, &rb, &fb);
                    ext[bb] = [0, 1, 2, 3, 4, 5].map(|c| dag.add(ext[bb][c], sf[c]));
                }
                let s2 = dag.square(stretch);
                let ks2 = dag.mul(s.stiffness, s2);
                let e = dag.mul(half, ks2);
                potential = dag.add(potential, e);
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
                gen_force[j.u_offset] = dag.sub(gen_force[j.u_offset], torque);
                let s2 = dag.square(stretch);
                let ks2 = dag.mul(s.stiffness, s2);
                let e = dag.mul(half, ks2);
                potential = dag.add(potential, e);
                spring_state.push((q, torque));
            }
        }
    }
    // Newton–Euler: body forces, accumulated from the leaves.
    let mut momentum = [Dag::ZERO; 6];
    let mut kinetic = Dag::ZERO;
    let mut fc: Vec<Spatial> = Vec::with_capacity(nb);
    for b in 0..nb {
        let v = kin.bodies[b].vel;
        let a: Spatial = std::array::from_fn(|c| acc_nodes[6 * b + c]);
        let iv = inertia[b].apply(dag, &v);
        let ia = inertia[b].apply(dag, &a);
        let vx = cross_force(dag, &v, &iv);
        let f: Spatial = std::array::from_fn(|c| {
            let s = dag.add(ia[c], vx[c]);
            dag.sub(s, ext[b][c])
        });
        fc.push(f);
        momentum = std::array::from_fn(|c| dag.add(momentum[c], iv[c]));
        let e = dot6(dag, &v, &iv);
        kinetic = dag.add(kinetic, e);
    }
    kinetic = dag.mul(half, kinetic);
    for b in (0..nb).rev() {
        if let Some(p) = model.joints[b].parent {
            let s: Spatial = std::array::from_fn(|c| dag.add(fc[p][c], fc[b][c]));
            fc[p] = s;
        }
    }
    for (b, f) in fc.iter().enumerate() {
        for &(k, sk) in &kin.bodies[b].columns {
            let tau = dot6(dag, &sk, f);
            gen_force[k] = dag.sub(gen_force[k], tau);
        }
    }
    Dynamics { mass, force: gen_force, inertia, kinetic, potential, momentum, spring_state, guards }
}

//! Blade-element momentum loads in the time domain, with dynamic inflow as states.
//!
//! At each blade station (`model::aero`) the flow is resolved in the plane normal to the
//! section's span axis x (the blade body's x turned by the elastic rotation of the section):
//! z normal to the span in the plane of the span and the shaft (downwind), y = z × x the
//! direction the section moves. The free stream relative to the moving section,
//! V_f = V_wind(p) − v_section, has the normal and in-plane components
//! V_x = V_f·z and V_y = −V_f·y; the induced velocities W_a (axial) and W_t (tangential),
//! states of the equations, give the flow V_z = V_x − W_a, V_t = V_y + W_t at the blade, the
//! inflow angle φ = atan2(V_z, V_t), the angle of attack α = φ − twist − β (β the angle by
//! which the pitch and the elastic torsion turn the section's chord axis, the body's y, from
//! y) and the lift, drag and moment of the airfoil.
//!
//! The quasi-steady induction is S. A. Ning's explicit function of φ (the same equations as
//! the steady solution, `aero::bem`: Prandtl's tip and hub losses, Buhl's high-induction
//! correction, the propeller-brake branch): W_a,qs = a(φ) V_x, W_t,qs = a′(φ) V_y. A fixed
//! point W = W_qs is therefore exactly a root of Ning's residual: the steady state of a rigid
//! rotor in uniform wind is the steady BEM solution.
//!
//! The induced velocities follow the quasi-steady ones through S. Øye's dynamic inflow model
//! (two first-order filters; H. Snel & J. G. Schepers, *Joint investigation of dynamic inflow
//! effects and implementation of an engineering method*, ECN-C--94-107, 1995; as in
//! OpenFAST's DBEMT): W_int + τ₁ Ẇ_int = W_qs + k τ₁ Ẇ_qs, W + τ₂ Ẇ = W_int with k = 0.6,
//! τ₁ = 1.1 / (1 − 1.3 min(ā, 0.5)) · R / V̄ (ā the disc-averaged axial induction, V̄ the
//! free-stream speed) and τ₂ = (0.39 − 0.26 (r/R)²) τ₁. Written in the state
//! X = W_int − k W_qs, which needs no derivative of W_qs (τ₁ taken as constant over a step):
//! τ₁ Ẋ = (1 − k) W_qs − X and τ₂ Ẇ = X + k W_qs − W.

use super::dynamics::{point_motion, Loads};
use super::kinematics::Kinematics;
use crate::aero::{Interpolation, Polar, Tower};
use crate::eqn::table::PPoly;
use crate::eqn::{BinOp, Dag, NodeId, UnOp, Var};
use crate::kinds::sym::{add3, cross3, dot3, mat_vec, scale3, sub3};
use crate::kinds::Vec3;
use crate::model::aero::{StationAttach, STATES_PER_STATION};
use crate::model::{Model, TreePoint};
use std::f64::consts::PI;
use std::sync::Arc;

/// Øye's constant k of the intermediate filter.
const OYE_K: f64 = 0.6;

/// Rotor-level quantities and the inflow-state derivatives of one aero element.
#[derive(Clone, Debug)]
pub struct AeroNodes {
    /// Thrust along the hub's x axis \[N\], torque about it \[N·m\], power \[W\], free-stream
    /// wind along world x at the reference height \[m/s\].
    pub thrust: NodeId,
    pub torque: NodeId,
    pub power: NodeId,
    pub wind_speed: NodeId,
    /// ż of the element's inflow states, in `model::aero::Aero`'s order.
    pub zdot: Vec<NodeId>,
}

/// An airfoil's coefficient tables and the range of angles they span \[rad\].
struct PolarTables {
    cl: u32,
    cd: u32,
    cm: u32,
    lo: f64,
    hi: f64,
}

fn polar_tables(dag: &mut Dag, p: &Polar) -> PolarTables {
    let table = |dag: &mut Dag, ys: &[f64]| {
        let pp = match p.interpolation {
            Interpolation::Cubic => PPoly::natural_spline(&p.alpha, ys),
            Interpolation::Linear => linear(&p.alpha, ys),
        };
        dag.table(Arc::new(pp))
    };
    PolarTables { cl: table(dag, &p.cl), cd: table(dag, &p.cd), cm: table(dag, &p.cm), lo: p.alpha[0], hi: p.alpha[p.alpha.len() - 1] }
}

/// Straight lines through (xs, ys), held at the end values beyond them.
fn linear(xs: &[f64], ys: &[f64]) -> PPoly {
    let n = xs.len();
    let mut coefs = vec![[ys[0], 0.0, 0.0, 0.0]];
    for i in 0..n - 1 {
        coefs.push([ys[i], (ys[i + 1] - ys[i]) / (xs[i + 1] - xs[i]), 0.0, 0.0]);
    }
    coefs.push([ys[n - 1], 0.0, 0.0, 0.0]);
    PPoly { breaks: xs.to_vec(), coefs, period: 0.0 }
}

fn c(dag: &mut Dag, v: f64) -> NodeId {
    dag.constant(v)
}

fn max(dag: &mut Dag, a: NodeId, b: NodeId) -> NodeId {
    dag.bin(BinOp::Max, a, b)
}

fn min(dag: &mut Dag, a: NodeId, b: NodeId) -> NodeId {
    dag.bin(BinOp::Min, a, b)
}

fn maxc(dag: &mut Dag, a: NodeId, v: f64) -> NodeId {
    let b = dag.constant(v);
    max(dag, a, b)
}

fn minc(dag: &mut Dag, a: NodeId, v: f64) -> NodeId {
    let b = dag.constant(v);
    min(dag, a, b)
}

/// `x` kept at least `eps` away from zero, with its sign (0 counts as positive).
fn away_from_zero(dag: &mut Dag, x: NodeId, eps: f64) -> NodeId {
    let e = c(dag, eps);
    let ne = c(dag, -eps);
    let pos = dag.bin(BinOp::Le, Dag::ZERO, x);
    let up = max(dag, x, e);
    let down = min(dag, x, ne);
    dag.select(pos, up, down)
}

/// Prandtl's loss factor (2/π) acos(exp(−f)).
fn prandtl(dag: &mut Dag, f: NodeId) -> NodeId {
    let nf = dag.neg(f);
    let e = dag.un(UnOp::Exp, nf);
    let one = Dag::ONE;
    let e = min(dag, e, one);
    let ac = dag.un(UnOp::Acos, e);
    let k = c(dag, 2.0 / PI);
    dag.mul(k, ac)
}

/// Ning's axial induction a(k, F) for φ > 0 (momentum and Buhl's region) and φ ≤ 0 (the
/// propeller brake), as `aero::bem::residual`.
fn axial_induction(dag: &mut Dag, k: NodeId, f: NodeId, phi_positive: NodeId) -> NodeId {
    let one = Dag::ONE;
    let two = c(dag, 2.0);
    // Momentum region.
    let den = dag.add(one, k);
    let den = away_from_zero(dag, den, 1e-12);
    let a_mom = dag.div(k, den);
    // Buhl's region.
    let fk = dag.mul(f, k);
    let tfk = dag.mul(two, fk);
    let c109 = c(dag, 10.0 / 9.0);
    let t1 = dag.sub(c109, f);
    let g1 = dag.sub(tfk, t1);
    let c43 = c(dag, 4.0 / 3.0);
    let t2 = dag.sub(c43, f);
    let t2 = dag.mul(f, t2);
    let g2 = dag.sub(tfk, t2);
    let g2 = max(dag, g2, Dag::ZERO);
    let c259 = c(dag, 25.0 / 9.0);
    let tf = dag.mul(two, f);
    let t3 = dag.sub(c259, tf);
    let g3 = dag.sub(tfk, t3);
    let sg2 = dag.sqrt(g2);
    let num = dag.sub(g1, sg2);
    let g3s = away_from_zero(dag, g3, 1e-6);
    let a_buhl = dag.div(num, g3s);
    let sg2s = maxc(dag, sg2, 1e-12);
    let tsg2 = dag.mul(two, sg2s);
    let inv = dag.div(one, tsg2);
    let a_sing = dag.sub(one, inv);
    let ag3 = dag.un(UnOp::Abs, g3);
    let small = c(dag, 1e-6);
    let near = dag.bin(BinOp::Lt, ag3, small);
    let a_buhl = dag.select(near, a_sing, a_buhl);
    let c23 = c(dag, 2.0 / 3.0);
    let in_momentum = dag.bin(BinOp::Le, k, c23);
    let a_wind = dag.select(in_momentum, a_mom, a_buhl);
    // Propeller brake: k/(k − 1) for k > 1, else 0.
    let km1 = dag.sub(k, one);
    let km1 = away_from_zero(dag, km1, 1e-12);
    let a_pb = dag.div(k, km1);
    let big = dag.bin(BinOp::Lt, one, k);
    let a_brake = dag.select(big, a_pb, Dag::ZERO);
    dag.select(phi_positive, a_wind, a_brake)
}

/// (c_l, c_d, c_m) at the inflow angle `phi` of a section whose chord is turned by `turned`
/// (twist plus the pitch and torsion angle): α = φ − turned, brought into (−π, π] and onto
/// the table.
fn coefficients(dag: &mut Dag, pt: &PolarTables, phi: NodeId, turned: NodeId) -> (NodeId, NodeId, NodeId) {
    let mut alpha = dag.sub(phi, turned);
    let pi = c(dag, PI);
    let npi = c(dag, -PI);
    let tau = c(dag, 2.0 * PI);
    let over = dag.bin(BinOp::Lt, pi, alpha);
    let down = dag.sub(alpha, tau);
    alpha = dag.select(over, down, alpha);
    let under = dag.bin(BinOp::Lt, alpha, npi);
    let up = dag.add(alpha, tau);
    alpha = dag.select(under, up, alpha);
    let (lo, hi) = (c(dag, pt.lo), c(dag, pt.hi));
    alpha = max(dag, alpha, lo);
    alpha = min(dag, alpha, hi);
    (dag.lookup(pt.cl, alpha), dag.lookup(pt.cd, alpha), dag.lookup(pt.cm, alpha))
}

/// The tower's potential flow as DAG nodes: its axis and its diameter against height.
pub(crate) struct TowerNodes {
    base: [f64; 3],
    /// Unit axis, base to top \[-\].
    axis: [f64; 3],
    length: f64,
    /// The diameter \[m\] over the height along the axis: a table, or one number.
    diameter: Result<u32, f64>,
}

impl TowerNodes {
    pub(crate) fn new(dag: &mut Dag, t: &Tower) -> TowerNodes {
        let diameter = if t.diameters.len() == 1 { Err(t.diameters[0]) } else { Ok(dag.table(Arc::new(linear(&t.heights, &t.diameters)))) };
        TowerNodes { base: t.base, axis: t.axis(), length: t.length(), diameter }
    }

    /// The velocity the tower adds to the undisturbed wind `v` \[m/s, world\] at `pos`
    /// \[m, world\]: the doublet of the cylinder of the local radius a in the component of `v`
    /// normal to the axis, v_n = v − (v·e) e, of speed W. With x along v_n and y = e × x in
    /// the plane normal to the axis through `pos` (ζ = x + iy from the axis), the complex
    /// potential W (ζ + a²/ζ) adds −W a² (x² − y², 2xy)/(x² + y²)² (module `aero::tower`);
    /// written as −a²/r⁴ [(x² − y²) v_n + 2xy (e × v_n)] with x, y = (l·v_n, l·(e × v_n))/W.
    /// Zero above the top and below the base.
    pub(crate) fn disturbance(&self, dag: &mut Dag, pos: &Vec3, v: &Vec3) -> Vec3 {
        let e: Vec3 = self.axis.map(|x| dag.constant(x));
        let b: Vec3 = self.base.map(|x| dag.constant(x));
        let d = sub3(dag, pos, &b);
        let h = dot3(dag, &d, &e);
        let he = scale3(dag, h, &e);
        let l = sub3(dag, &d, &he);
        let ve = dot3(dag, v, &e);
        let vee = scale3(dag, ve, &e);
        let vn = sub3(dag, v, &vee);
        let en = cross3(dag, &e, &vn);
        let w2 = dot3(dag, &vn, &vn);
        let w2 = maxc(dag, w2, 1e-24);
        let x = dot3(dag, &l, &vn);
        let y = dot3(dag, &l, &en);
        // x̄² etc. carry 1/W²; r⁴ = (x² + y²)² carries 1/W⁴, so the W's cancel but one.
        let (x2, y2) = (dag.mul(x, x), dag.mul(y, y));
        let r2 = dag.add(x2, y2);
        let radius = match self.diameter {
            Err(dia) => c(dag, 0.5 * dia),
            Ok(table) => {
                let dia = dag.lookup(table, h);
                let half = c(dag, 0.5);
                dag.mul(half, dia)
            }
        };
        let a2 = dag.mul(radius, radius);
        // A point inside the cylinder (never met by a blade clearing the tower) is held on
        // its surface, where the flow stays finite.
        let a2w2 = dag.mul(a2, w2);
        let r2 = max(dag, r2, a2w2);
        let r4 = dag.mul(r2, r2);
        // −a² W² / r⁴ (in the scaled x, y): the common factor.
        let k = dag.div(a2w2, r4);
        let k = dag.neg(k);
        let dxy = dag.sub(x2, y2);
        let two = c(dag, 2.0);
        let xy = dag.mul(x, y);
        let xy2 = dag.mul(two, xy);
        let t1 = scale3(dag, dxy, &vn);
        let t2 = scale3(dag, xy2, &en);
        let sum = add3(dag, &t1, &t2);
        let out = scale3(dag, k, &sum);
        let above = dag.bin(BinOp::Le, Dag::ZERO, h);
        let len = c(dag, self.length);
        let below = dag.bin(BinOp::Le, h, len);
        let on = dag.bin(BinOp::And, above, below);
        out.map(|o| dag.select(on, o, Dag::ZERO))
    }
}

/// The skewed-wake correction of yawed inflow (Pitt and Peters' form, as AeroDyn's BEMT,
/// `SkewMod = 2`: P. J. Moriarty and A. C. Hansen, *AeroDyn Theory Manual*, NREL/TP-500-36881,
/// 2005, "Skewed-wake correction"; D. M. Pitt and D. A. Peters, *Vertica* 5 (1981) 21–34):
/// a_skew = a [1 + 15π/32 (r/R) tan(χ/2) cos ψ], χ = (0.6 a + 1) γ the wake skew angle from
/// the yaw angle γ between the shaft and the mean wind, ψ the section's azimuth from the most
/// downwind position of the disc (where the wind's component in the rotor plane points).
/// As in AeroDyn, it corrects the solved induction for the loads (a = W_a/V_x of the states),
/// not the momentum balance: fed back into the fixed point W_a = a(φ) V_x f, a factor above 1
/// gives a tip station (a near 1 where Prandtl's factor is small) several roots or none.
pub(crate) struct Skew {
    /// γ \[rad\].
    yaw: NodeId,
    /// The mean wind's component in the rotor plane \[m/s, world\] and its speed.
    in_plane: Vec3,
    in_plane_speed: NodeId,
}

/// Pitt and Peters' constant 15π/32.
const PITT_PETERS: f64 = 15.0 * PI / 32.0;

impl Skew {
    pub(crate) fn new(dag: &mut Dag, mean_wind: &Vec3, shaft: &Vec3) -> Skew {
        let along = dot3(dag, mean_wind, shaft);
        let axial = scale3(dag, along, shaft);
        let in_plane = sub3(dag, mean_wind, &axial);
        let s2 = dot3(dag, &in_plane, &in_plane);
        let in_plane_speed = dag.sqrt(s2);
        // atan2 keeps γ exactly 0 for a wind along the shaft (so the factor is exactly 1).
        let yaw = dag.bin(BinOp::Atan2, in_plane_speed, along);
        Skew { yaw, in_plane, in_plane_speed }
    }

    /// The factor of the axial induction at a section of radius ratio `r_over_r` at `pos`,
    /// with the local axial induction `a`.
    pub(crate) fn factor(&self, dag: &mut Dag, a: NodeId, r_over_r: f64, pos: &Vec3, apex: &Vec3, shaft: &Vec3) -> NodeId {
        let arm = sub3(dag, pos, apex);
        let ax = dot3(dag, &arm, shaft);
        let axs = scale3(dag, ax, shaft);
        let radial = sub3(dag, &arm, &axs);
        let rn = dot3(dag, &radial, &radial);
        let rn = dag.sqrt(rn);
        let den = dag.mul(rn, self.in_plane_speed);
        let den = maxc(dag, den, 1e-12);
        let num = dot3(dag, &radial, &self.in_plane);
        let cos_psi = dag.div(num, den);
        let k06 = c(dag, 0.6);
        let a6 = dag.mul(k06, a);
        let a6 = dag.add(a6, Dag::ONE);
        let chi = dag.mul(a6, self.yaw);
        // Beyond a skew of 90° the wake runs in the rotor plane: the correction stops growing.
        let chi = minc(dag, chi, 0.5 * PI);
        let half = c(dag, 0.5);
        let half_chi = dag.mul(half, chi);
        let tan = dag.un(UnOp::Tan, half_chi);
        let k = c(dag, PITT_PETERS * r_over_r);
        let kt = dag.mul(k, tan);
        let term = dag.mul(kt, cos_psi);
        dag.add(Dag::ONE, term)
    }
}

/// The aerodynamic loads of every aero element into `loads`, with their rotor quantities and
/// inflow-state derivatives.
pub(super) fn aero_loads(model: &Model, dag: &mut Dag, kin: &Kinematics, loads: &mut Loads) -> Vec<AeroNodes> {
    let mut out = Vec::new();
    for a in &model.aeros {
        let rotor = &a.rotor;
        let tables: Vec<PolarTables> = rotor.polars.iter().map(|p| polar_tables(dag, p)).collect();
        let hub = &kin.bodies[a.hub];
        let shaft: Vec3 = [hub.rot[0][0], hub.rot[1][0], hub.rot[2][0]];
        let hub_omega = hub.omega();
        let spin = dot3(dag, &hub_omega, &shaft);
        let apex = hub.pos;
        let mut wind = a.wind;
        if let Some(p) = a.wind_input {
            let pv = dag.var(Var::P(p as u32));
            wind[0] = dag.add(wind[0], pv);
        }
        let shear = (!dag.is_zero(a.shear)).then_some(a.shear);
        // The mean free stream: `wind` plus a turbulent field's mean speed along x.
        let mean_wind = {
            let mean = a.turbulence.as_ref().map_or(0.0, |f| f.mean_speed);
            let m = c(dag, mean);
            let wx = dag.add(wind[0], m);
            [wx, wind[1], wind[2]]
        };
        let skew = a.skewed_wake.then(|| Skew::new(dag, &mean_wind, &shaft));
        let tower = a.tower.as_ref().map(|t| TowerNodes::new(dag, t));
        let rho_half = c(dag, 0.5 * rotor.air_density);
        let blades = rotor.blades as f64;
        let n_per = a.stations_per_blade();
        // Per station: (W_qs axial, W_qs tangential, V_x) and the states, for the filters below
        // once the disc-averaged induction is known.
        let mut filters: Vec<(NodeId, NodeId, f64)> = Vec::new();
        let mut sum_wa = Dag::ZERO;
        let mut sum_vx = Dag::ZERO;
        let (mut thrust, mut torque) = (Dag::ZERO, Dag::ZERO);
        for (k, bl) in a.blades.iter().enumerate() {
            let bk = &kin.bodies[bl.body];
            let flex = model.bodies[bl.body].flex.map(|fi| &model.flexible[fi]);
            for (j, st) in bl.stations.iter().enumerate() {
                let z0 = a.z_offset + STATES_PER_STATION * (k * n_per + j);
                let zv = |dag: &mut Dag, i: usize| dag.var(Var::Z((z0 + i) as u32));
                let (wa, wt) = (zv(dag, 0), zv(dag, 2));
                // The section's position, velocity and elastic rotation (body axes).
                let node_point = |dag: &mut Dag, n: usize| -> TreePoint {
                    let x = flex.expect("a station between nodes is on a flexible blade").nodes[n];
                    TreePoint { body: Some(bl.body), offset: x.map(|v| dag.constant(v)), node: Some(n) }
                };
                let (points, pos, vel, theta) = match st.attach {
                    StationAttach::Rigid { offset } => {
                        let tp = TreePoint { body: Some(bl.body), offset: offset.map(|v| dag.constant(v)), node: None };
                        let (p, v) = point_motion(dag, kin, &tp);
                        (vec![(tp, p, Dag::ONE)], p, v, [Dag::ZERO; 3])
                    }
                    StationAttach::Nodes { a: na, b: nb, w } => {
                        let (ta, tb) = (node_point(dag, na), node_point(dag, nb));
                        let (pa, va) = point_motion(dag, kin, &ta);
                        let (pb, vb) = point_motion(dag, kin, &tb);
                        let nm = kin.flex[bl.body].as_ref().expect("a flexible blade has node motion");
                        let (ra, _) = nm.rotation(dag, na);
                        let (rb, _) = nm.rotation(dag, nb);
                        let (wa_, wb_) = (c(dag, 1.0 - w), c(dag, w));
                        let mix = |dag: &mut Dag, x: &Vec3, y: &Vec3| {
                            let xs = scale3(dag, wa_, x);
                            let ys = scale3(dag, wb_, y);
                            add3(dag, &xs, &ys)
                        };
                        let p = mix(dag, &pa, &pb);
                        let v = mix(dag, &va, &vb);
                        let th = mix(dag, &ra, &rb);
                        (vec![(ta, pa, wa_), (tb, pb, wb_)], p, v, th)
                    }
                };
                // Section axes, world: R (e + θ × e) for the small elastic rotation θ.
                let n = |dag: &mut Dag, x: NodeId| dag.neg(x);
                let xs_b = [Dag::ONE, theta[2], n(dag, theta[1])];
                let ys_b = [n(dag, theta[2]), Dag::ONE, theta[0]];
                let xs = mat_vec(dag, &bk.rot, &xs_b);
                let ys_sec = mat_vec(dag, &bk.rot, &ys_b);
                // The inflow axes: z normal to the span in the plane of the span and the shaft
                // (so that a coned blade sees V cos(cone), as in Ning's equations), y = z × x
                // the direction the section moves. The induction acts along them, whatever
                // the pitch; the pitch and the elastic torsion turn the chord away from y by
                // β = atan2(−y_sec·z, y_sec·y), so that α = φ − twist − β.
                let ndx = dot3(dag, &shaft, &xs);
                let along = scale3(dag, ndx, &xs);
                let zr = sub3(dag, &shaft, &along);
                let zn = dot3(dag, &zr, &zr);
                let zn = dag.sqrt(zn);
                let zn = maxc(dag, zn, 1e-9);
                let inv = dag.div(Dag::ONE, zn);
                let zs = scale3(dag, inv, &zr);
                let ys = cross3(dag, &zs, &xs);
                let yn = dot3(dag, &ys, &ys);
                let yn = dag.sqrt(yn);
                let inv = dag.div(Dag::ONE, yn);
                let ys = scale3(dag, inv, &ys);
                let beta = {
                    let yz = dot3(dag, &ys_sec, &zs);
                    let yz = dag.neg(yz);
                    let yy = dot3(dag, &ys_sec, &ys);
                    dag.bin(BinOp::Atan2, yz, yy)
                };
                // The free stream at the section, sheared with height.
                let v_wind = match shear {
                    None => wind,
                    Some(alpha) => {
                        let floor = c(dag, 1e-3);
                        let h = max(dag, pos[2], floor);
                        let ratio = dag.div(h, a.reference_height);
                        let factor = dag.bin(BinOp::Pow, ratio, alpha);
                        scale3(dag, factor, &wind)
                    }
                };
                // Full-field turbulence at the section (Taylor's frozen turbulence), on top.
                let v_wind = match &a.turbulence {
                    None => v_wind,
                    Some(field) => {
                        let t = dag.var(Var::Time);
                        let v = crate::wind::velocity_nodes(dag, field, t, pos);
                        add3(dag, &v, &v_wind)
                    }
                };
                // The tower's potential flow disturbs the wind the section meets.
                let v_wind = match &tower {
                    None => v_wind,
                    Some(tw) => {
                        let d = tw.disturbance(dag, &pos, &v_wind);
                        add3(dag, &v_wind, &d)
                    }
                };
                let vf = sub3(dag, &v_wind, &vel);
                let vx = dot3(dag, &vf, &zs);
                let vy_neg = dot3(dag, &vf, &ys);
                let vy = dag.neg(vy_neg);
                let vz = dag.sub(vx, wa);
                let vt = dag.add(vy, wt);
                let phi = dag.bin(BinOp::Atan2, vz, vt);
                let w2 = {
                    let a2 = dag.mul(vz, vz);
                    let b2 = dag.mul(vt, vt);
                    dag.add(a2, b2)
                };
                let wrel = dag.sqrt(w2);
                let station = rotor.stations[st.station];
                let pt = &tables[station.airfoil];
                let twist = c(dag, station.twist);
                let turned = dag.add(twist, beta);
                let (cl, cd, cm) = coefficients(dag, pt, phi, turned);
                let sphi = dag.sin(phi);
                let cphi = dag.cos(phi);
                // Losses.
                let r = st.radius;
                let asphi = dag.un(UnOp::Abs, sphi);
                let asphi = maxc(dag, asphi, 1e-9);
                let mut loss = Dag::ONE;
                if rotor.options.tip_loss {
                    let k = c(dag, blades / 2.0 * (rotor.tip_radius - r) / r);
                    let f = dag.div(k, asphi);
                    let p = prandtl(dag, f);
                    loss = dag.mul(loss, p);
                }
                if rotor.options.hub_loss {
                    let k = c(dag, blades / 2.0 * (r - rotor.hub_radius) / rotor.hub_radius);
                    let f = dag.div(k, asphi);
                    let p = prandtl(dag, f);
                    loss = dag.mul(loss, p);
                }
                let loss_safe = maxc(dag, loss, 1e-6);
                // Force coefficients normal and tangential to the rotor plane, for the induction.
                let (cn, ct) = {
                    let lc = dag.mul(cl, cphi);
                    let ls = dag.mul(cl, sphi);
                    if rotor.options.drag_in_induction {
                        let ds = dag.mul(cd, sphi);
                        let dc = dag.mul(cd, cphi);
                        (dag.add(lc, ds), dag.sub(ls, dc))
                    } else {
                        (lc, ls)
                    }
                };
                let sigma = blades * station.chord / (2.0 * PI * r);
                let s4 = c(dag, sigma / 4.0);
                let s2 = dag.mul(sphi, sphi);
                let s2 = maxc(dag, s2, 1e-12);
                let den = dag.mul(loss_safe, s2);
                let num = dag.mul(s4, cn);
                let kk = dag.div(num, den);
                let phi_pos = dag.bin(BinOp::Lt, Dag::ZERO, phi);
                let a_qs = axial_induction(dag, kk, loss_safe, phi_pos);
                let (wa_qs, wt_qs) = {
                    let wa_qs = dag.mul(a_qs, vx);
                    if rotor.options.tangential_induction {
                        let sc = dag.mul(sphi, cphi);
                        let sc = away_from_zero(dag, sc, 1e-12);
                        let den = dag.mul(loss_safe, sc);
                        let num = dag.mul(s4, ct);
                        let kp = dag.div(num, den);
                        let one_m = dag.sub(Dag::ONE, kp);
                        let one_m = away_from_zero(dag, one_m, 1e-9);
                        let ap = dag.div(kp, one_m);
                        (wa_qs, dag.mul(ap, vy))
                    } else {
                        (wa_qs, Dag::ZERO)
                    }
                };
                // Where the section hardly moves in its plane (a parked or idling rotor, the
                // local speed ratio |V_y|/|V_x| below 0.1) the momentum balance has no wake to
                // act on and a′ is singular at φ = 90°: the quasi-steady induction fades to
                // zero between ratios 0.1 and 0.05 (a C¹ smoothstep). An operating rotor's
                // stations are far above (the 5-MW root station at 25 m/s: 0.15).
                let fade = {
                    let avx = dag.un(UnOp::Abs, vx);
                    let avx = maxc(dag, avx, 1e-6);
                    let avy = dag.un(UnOp::Abs, vy);
                    let ratio = dag.div(avy, avx);
                    let lo = c(dag, 0.05);
                    let span = c(dag, 20.0);
                    let x = dag.sub(ratio, lo);
                    let x = dag.mul(x, span);
                    let x = max(dag, x, Dag::ZERO);
                    let x = min(dag, x, Dag::ONE);
                    // 3x² − 2x³
                    let x2 = dag.mul(x, x);
                    let three = c(dag, 3.0);
                    let two = c(dag, 2.0);
                    let t1 = dag.mul(three, x2);
                    let x3 = dag.mul(x2, x);
                    let t2 = dag.mul(two, x3);
                    dag.sub(t1, t2)
                };
                let wa_qs = dag.mul(fade, wa_qs);
                let wt_qs = dag.mul(fade, wt_qs);
                filters.push((wa_qs, wt_qs, r));
                sum_wa = dag.add(sum_wa, wa);
                sum_vx = dag.add(sum_vx, vx);
                // The skewed-wake correction acts on the flow the loads see, as AeroDyn applies it
                // to the solved induction: the states (and their fixed point, the unskewed BEM
                // solution) are unchanged; the section meets V_z = V_x − f W_a with f from the
                // induction a = W_a/V_x.
                let (vz, w2, wrel, cl, cd, cm) = match &skew {
                    None => (vz, w2, wrel, cl, cd, cm),
                    Some(sk) => {
                        let vxs = away_from_zero(dag, vx, 1e-6);
                        let a_state = dag.div(wa, vxs);
                        let f = sk.factor(dag, a_state, st.radius / rotor.tip_radius, &pos, &apex, &shaft);
                        let fw = dag.mul(f, wa);
                        let vz = dag.sub(vx, fw);
                        let phi = dag.bin(BinOp::Atan2, vz, vt);
                        let a2 = dag.mul(vz, vz);
                        let b2 = dag.mul(vt, vt);
                        let w2 = dag.add(a2, b2);
                        let wrel = dag.sqrt(w2);
                        let (cl, cd, cm) = coefficients(dag, pt, phi, turned);
                        (vz, w2, wrel, cl, cd, cm)
                    }
                };
                // Loads per length: ½ρcW [c_l (V_z y + V_t z) + c_d (−V_t y + V_z z)]
                // (lift normal to the relative flow, drag along it), and the moment ½ρc²W² c_m
                // about the section's x axis (nose up); times the station's share of length.
                let qw = {
                    let k = c(dag, station.chord * st.length);
                    let r1 = dag.mul(rho_half, k);
                    dag.mul(r1, wrel)
                };
                let lift_dir = {
                    let a1 = scale3(dag, vz, &ys);
                    let a2 = scale3(dag, vt, &zs);
                    add3(dag, &a1, &a2)
                };
                let drag_dir = {
                    let a1 = scale3(dag, vt, &ys);
                    let a1 = a1.map(|x| dag.neg(x));
                    let a2 = scale3(dag, vz, &zs);
                    add3(dag, &a1, &a2)
                };
                let fl = scale3(dag, cl, &lift_dir);
                let fd = scale3(dag, cd, &drag_dir);
                let fsum = add3(dag, &fl, &fd);
                let force = scale3(dag, qw, &fsum);
                let mcoef = {
                    let k = c(dag, 0.5 * rotor.air_density * station.chord * station.chord * st.length);
                    let kw = dag.mul(k, w2);
                    dag.mul(kw, cm)
                };
                let moment = scale3(dag, mcoef, &xs);
                for (tp, p, share) in &points {
                    let f = scale3(dag, *share, &force);
                    let m = scale3(dag, *share, &moment);
                    loads.point_force(dag, tp, p, &f);
                    loads.point_torque(dag, tp, &m);
                }
                // Rotor quantities about the hub's x axis.
                let t = dot3(dag, &force, &shaft);
                thrust = dag.add(thrust, t);
                let arm = sub3(dag, &pos, &apex);
                let mo = cross3(dag, &arm, &force);
                let mo = add3(dag, &mo, &moment);
                let q = dot3(dag, &mo, &shaft);
                torque = dag.add(torque, q);
            }
        }
        // Øye's time constants from the disc-averaged induction and the free-stream speed.
        let vmag = {
            let w2 = dot3(dag, &mean_wind, &mean_wind);
            let s = dag.sqrt(w2);
            maxc(dag, s, 1.0)
        };
        let sum_vx = away_from_zero(dag, sum_vx, 1e-9);
        let abar = dag.div(sum_wa, sum_vx);
        let abar = max(dag, abar, Dag::ZERO);
        let abar = minc(dag, abar, 0.5);
        let tau1 = {
            let k13 = c(dag, 1.3);
            let s = dag.mul(k13, abar);
            let d = dag.sub(Dag::ONE, s);
            let k = c(dag, 1.1 * rotor.tip_radius);
            let kd = dag.div(k, d);
            dag.div(kd, vmag)
        };
        let mut zdot = Vec::with_capacity(a.state_count());
        for (i, &(wa_qs, wt_qs, r)) in filters.iter().enumerate() {
            let z0 = a.z_offset + STATES_PER_STATION * i;
            let f2 = c(dag, 0.39 - 0.26 * (r / rotor.tip_radius).powi(2));
            let tau2 = dag.mul(f2, tau1);
            for (o, qs) in [(0, wa_qs), (2, wt_qs)] {
                let w = dag.var(Var::Z((z0 + o) as u32));
                let x = dag.var(Var::Z((z0 + o + 1) as u32));
                let k1 = c(dag, 1.0 - OYE_K);
                let k2 = c(dag, OYE_K);
                let t1 = dag.mul(k1, qs);
                let t1 = dag.sub(t1, x);
                let xdot = dag.div(t1, tau1);
                let t2 = dag.mul(k2, qs);
                let t2 = dag.add(x, t2);
                let t2 = dag.sub(t2, w);
                let wdot = dag.div(t2, tau2);
                zdot.push(wdot);
                zdot.push(xdot);
            }
        }
        let power = dag.mul(torque, spin);
        let wind_speed = match &a.turbulence {
            None => wind[0],
            Some(field) => {
                let t = dag.var(Var::Time);
                let v = crate::wind::velocity_nodes(dag, field, t, apex);
                dag.add(v[0], wind[0])
            }
        };
        out.push(AeroNodes { thrust, torque, power, wind_speed, zdot });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }
    fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }
    fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    }
    fn scale(k: f64, a: [f64; 3]) -> [f64; 3] {
        a.map(|x| k * x)
    }

    /// The velocity of the potential flow around a circular cylinder from its complex
    /// potential w(ζ) = W (ζ + a²/ζ) (L. M. Milne-Thomson, *Theoretical Hydrodynamics*, §6.22):
    /// u − iv = dw/dζ = W (1 − a²/ζ²), in complex arithmetic, minus the free stream.
    fn closed_form(t: &Tower, p: [f64; 3], v: [f64; 3]) -> [f64; 3] {
        let e = t.axis();
        let d = sub(p, t.base);
        let h = dot(d, e);
        if h < 0.0 || h > t.length() {
            return [0.0; 3];
        }
        let l = sub(d, scale(h, e));
        let k = t.heights.partition_point(|&x| x <= h).clamp(1, t.heights.len() - 1);
        let s = (h - t.heights[k - 1]) / (t.heights[k] - t.heights[k - 1]);
        let a = 0.5 * (t.diameters[k - 1] + s * (t.diameters[k] - t.diameters[k - 1]));
        let vn = sub(v, scale(dot(v, e), e));
        let w = dot(vn, vn).sqrt();
        let ex = scale(1.0 / w, vn);
        let ey = cross(e, ex);
        let (zr, zi) = (dot(l, ex), dot(l, ey));
        // ζ² and a²/ζ² as complex numbers.
        let (sr, si) = (zr * zr - zi * zi, 2.0 * zr * zi);
        let m = sr * sr + si * si;
        let (qr, qi) = (a * a * sr / m, -a * a * si / m);
        let (u, minus_v) = (w * (1.0 - qr), -w * qi);
        let (du, dv) = (u - w, -minus_v);
        [du * ex[0] + dv * ey[0], du * ex[1] + dv * ey[1], du * ex[2] + dv * ey[2]]
    }

    /// The tower's disturbance on the DAG equals the closed-form potential flow to 1e-12 of
    /// the wind speed, at points all around a leaning, tapered tower, for a wind with a
    /// component along the axis (which the cylinder does not turn), and is zero off its ends.
    #[test]
    fn the_tower_disturbance_is_the_potential_flow_around_a_cylinder() {
        let base = [1.0, 2.0, -3.0];
        let top = [1.5, 2.2, 60.0];
        let len = Tower::axis_length(base, top);
        let t = Tower::new(base, top, Some(vec![0.0, 0.4 * len, len]), vec![6.0, 5.0, 3.5]).unwrap();
        let wind = [11.0, 2.5, -0.7];
        let mut dag = Dag::new();
        let tn = TowerNodes::new(&mut dag, &t);
        let wn = wind.map(|x| dag.constant(x));
        let mut checked = 0;
        for (h, r, ang) in [
            (5.0f64, 3.5f64, 0.3f64),
            (20.0, 4.0, 3.0),
            (30.0, 9.0, -2.0),
            (50.0, 2.6, 1.2),
            (62.0, 2.5, 0.0),
            (-4.0, 5.0, 1.0),
            (70.0, 5.0, 2.0),
        ] {
            let e = t.axis();
            let n1 = {
                let c = cross(e, [0.0, 1.0, 0.0]);
                scale(1.0 / dot(c, c).sqrt(), c)
            };
            let n2 = cross(e, n1);
            let p = [0, 1, 2].map(|i| base[i] + h * e[i] + r * (ang.cos() * n1[i] + ang.sin() * n2[i]));
            let pn = p.map(|x| dag.constant(x));
            let d = tn.disturbance(&mut dag, &pn, &wn);
            let got = dag.eval(&d, |_| 0.0);
            let want = closed_form(&t, p, wind);
            for i in 0..3 {
                assert!((got[i] - want[i]).abs() <= 1e-12 * 11.0, "h {h}, r {r}: {got:?} against {want:?}");
            }
            if want != [0.0; 3] {
                checked += 1;
            }
        }
        assert_eq!(checked, 5);
        // Straight upstream on the axis of the flow, the deficit is W a²/x² (1 − a²/x² of the
        // speed): 4 m upstream of a 4 m tower, a quarter.
        let t = Tower::new([0.0; 3], [0.0, 0.0, 10.0], None, vec![4.0]).unwrap();
        let tn = TowerNodes::new(&mut dag, &t);
        let p = [-4.0, 0.0, 5.0].map(|x| dag.constant(x));
        let w = [8.0, 0.0, 0.0].map(|x| dag.constant(x));
        let d = tn.disturbance(&mut dag, &p, &w);
        let got = dag.eval(&d, |_| 0.0);
        assert!((got[0] + 8.0 * 0.25).abs() < 1e-14 && got[1].abs() < 1e-14 && got[2].abs() < 1e-14, "{got:?}");
    }
}

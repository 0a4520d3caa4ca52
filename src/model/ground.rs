//! Runways and contacts of the compiled model, and the runway geometry in the equations.
//!
//! A runway moves under the model along its `direction` at the ground speed: the wheel at
//! world position p sees the station s = S(t) + d·(p − o) and the elevation h(s) above the
//! datum through o, measured along `up`. The profile (a table) and the roughness (sampled
//! from its harmonic sum) are [`PPoly`] tables of the DAG; features are expressions.

use super::{flexible, Body, Importer, Joint, TreePoint};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::eqn::{Dag, NodeId, PPoly, Var};
use crate::ground::roughness::Roughness;
use crate::kinds::{JointKind, Vec3};
use crate::sema::hir::{self, BodyRef, FeatureKind, GroundSpeed, Profile};
use crate::source::Span;
use std::sync::Arc;

/// A runway in the model's DAG.
#[derive(Clone, Debug)]
pub struct Runway {
    pub name: String,
    pub span: Span,
    /// Along-track and up unit vectors, world axes (perpendicular).
    pub direction: [f64; 3],
    pub up: [f64; 3],
    /// Station 0, elevation 0 \[m\], world.
    pub origin: [f64; 3],
    /// Table of the elevation profile \[m\] over station \[m\] (`Dag::tables` index).
    pub profile: Option<u32>,
    /// Table of the roughness \[m\] over station \[m\].
    pub roughness: Option<u32>,
    /// (kind, start \[m\], length \[m\], height \[m\]).
    pub features: Vec<(FeatureKind, NodeId, NodeId, NodeId)>,
    /// S(t) \[m\]: the distance the runway has moved, over `Var::Time` and parameters.
    pub station: NodeId,
    /// Transverse slope \[1\] (rise per unit distance to the left, up × direction) over
    /// parameters; `Dag::ZERO` for a level cross-section.
    pub cross_slope: NodeId,
}

/// A wheel contact: the program's contact with the wheel on a tree body and its nodes in the
/// model's DAG; `law` is over the deflection placeholders (`Var::Measure` of
/// `TreeMeasure::ContactDeflection`/`ContactDeflectionRate`), q, u, t, p.
pub type Contact = hir::Contact<TreePoint>;

/// Spacing of the roughness samples: 16 per shortest wavelength (the cubic spline's error is
/// then below 1e-4 of the shortest harmonic's amplitude, (π/16)⁴/24·5).
const ROUGHNESS_SAMPLES_PER_WAVELENGTH: f64 = 16.0;

pub(super) fn lower_runways(h: &hir::Model, imp: &mut Importer, dag: &mut Dag) -> Vec<Runway> {
    h.runways
        .iter()
        .map(|r| {
            let profile = match &r.profile {
                Profile::Flat => None,
                Profile::Table { distance, elevation, periodic } => Some(dag.table(Arc::new(if *periodic {
                    PPoly::periodic_spline(distance, elevation)
                } else {
                    PPoly::clamped_spline(distance, elevation)
                }))),
            };
            let roughness = r.roughness.map(|spec| {
                let rough = Roughness::new(spec).expect("checked by sema");
                let dx = 1.0 / (ROUGHNESS_SAMPLES_PER_WAVELENGTH * spec.n_max);
                let n = (spec.length / dx).ceil() as usize + 1;
                let xs: Vec<f64> = (0..n).map(|i| i as f64 * dx).collect();
                let zs = rough.sample(dx, n).expect("checked by sema");
                dag.table(Arc::new(PPoly::clamped_spline(&xs, &zs)))
            });
            let features =
                r.features.iter().map(|f| (f.kind, imp.node(dag, f.start), imp.node(dag, f.length), imp.node(dag, f.height))).collect();
            let t = dag.var(Var::Time);
            let station = match &r.speed {
                GroundSpeed::Constant(v) => {
                    let v = imp.node(dag, *v);
                    dag.mul(v, t)
                }
                GroundSpeed::Profile { time, speed } => {
                    let k = dag.table(Arc::new(PPoly::integral_of_linear(time, speed)));
                    dag.lookup(k, t)
                }
            };
            Runway {
                name: r.name.clone(),
                span: r.span,
                direction: r.direction,
                up: r.up,
                origin: r.origin,
                profile,
                roughness,
                features,
                station,
                cross_slope: if r.cross_slope == Dag::ZERO { Dag::ZERO } else { imp.node(dag, r.cross_slope) },
            }
        })
        .collect()
}

#[allow(clippy::too_many_arguments)]
pub(super) fn lower_contacts(
    h: &hir::Model,
    imp: &mut Importer,
    dag: &mut Dag,
    joint_of_hir: &[usize],
    body_of_hir: &[usize],
    joints: &[Joint],
    bodies: &[Body],
    flex: &[flexible::FlexBody],
    diags: &mut Diagnostics,
) -> Vec<Contact> {
    let mut out = Vec::new();
    for c in &h.contacts {
        let BodyRef::Body(hb) = c.wheel.body else { continue };
        let b = body_of_hir[hb];
        // The wheel must be able to move: some joint between it and the ground is free.
        let mut a = Some(b);
        let mut free = false;
        while let Some(k) = a {
            let j = &joints[k];
            if j.kind != JointKind::Fixed && j.driven.is_none() {
                free = true;
            }
            a = j.parent;
        }
        if !free {
            diags.push(
                Diagnostic::error(
                    Code::ContactUnreachable,
                    format!("contact `{}` cannot reach the runway: body `{}` cannot move", c.name, bodies[b].name),
                )
                .at(c.span, "this contact")
                .also(bodies[b].span, "fixed or driven all the way to the ground")
                .hint("carry the wheel on a body that is free to move (e.g. on the gear's strut)"),
            );
            continue;
        }
        let mut wheel = TreePoint { body: Some(b), offset: imp.vec(dag, &c.wheel.offset), node: None };
        match flexible::point_node(dag, bodies, flex, &wheel) {
            Ok(n) => wheel.node = n,
            Err(flexible::NotANode) => {
                diags.push(
                    Diagnostic::error(
                        Code::NoSuchNode,
                        format!("contact `{}` is on flexible body `{}` away from its nodes", c.name, bodies[b].name),
                    )
                    .at(c.span, "this contact")
                    .hint("put the wheel at a node: `point axle = node(10)` in the body, then `wheel(body.axle, runway)`"),
                );
                continue;
            }
        }
        // The force and friction laws read joint states of tree joints only.
        let mut state_law = |dag: &mut Dag, law: Option<NodeId>, what: &str| -> Result<Option<NodeId>, ()> {
            let Some(n) = law else { return Ok(None) };
            let n = imp.node(dag, n);
            super::joint_state_law(dag, n, h, joint_of_hir, joints).map(Some).map_err(|j| {
                diags.push(
                    Diagnostic::error(
                        Code::UnsupportedJointForce,
                        format!("the {what} of contact `{}` uses joint `{}`, which closes a kinematic loop", c.name, h.joints[j].name),
                    )
                    .at(c.span, "this contact")
                    .hint("write it with coordinates of tree joints"),
                )
            })
        };
        let (Ok(law), Ok(friction), Ok(side_friction)) =
            (state_law(dag, c.law, "force"), state_law(dag, c.friction, "friction"), state_law(dag, c.side_friction, "side friction"))
        else {
            continue;
        };
        out.push(Contact {
            name: c.name.clone(),
            span: c.span,
            wheel,
            runway: c.runway,
            radius: imp.node(dag, c.radius),
            law,
            restitution: c.restitution,
            vertical: c.vertical,
            friction,
            rolling_resistance: imp.node(dag, c.rolling_resistance),
            low_speed: imp.node(dag, c.low_speed),
            axle: c.axle,
            side_friction,
        });
    }
    out
}

/// The elevation h(s) \[m\] of a runway at station `s`.
pub fn elevation(dag: &mut Dag, r: &Runway, s: NodeId) -> NodeId {
    let mut terms = Vec::new();
    if let Some(k) = r.profile {
        terms.push(dag.lookup(k, s));
    }
    if let Some(k) = r.roughness {
        terms.push(dag.lookup(k, s));
    }
    let two_pi = dag.constant(std::f64::consts::TAU);
    for &(kind, start, length, height) in &r.features {
        let d = dag.sub(s, start);
        let xi = dag.div(d, length);
        let clamp01 = |dag: &mut Dag, x: NodeId| {
            let lo = dag.bin(crate::eqn::BinOp::Max, x, Dag::ZERO);
            dag.bin(crate::eqn::BinOp::Min, lo, Dag::ONE)
        };
        // The cycloid c(η) = η − sin(2πη)/(2π) on [0, 1]: slope and curvature 0 at both ends.
        let cycloid = |dag: &mut Dag, eta: NodeId| {
            let a = dag.mul(two_pi, eta);
            let sn = dag.sin(a);
            let q = dag.div(sn, two_pi);
            dag.sub(eta, q)
        };
        let shape = match kind {
            FeatureKind::Step => dag.bin(crate::eqn::BinOp::Le, start, s),
            FeatureKind::Ramp => clamp01(dag, xi),
            FeatureKind::CycloidRamp => {
                let e = clamp01(dag, xi);
                cycloid(dag, e)
            }
            FeatureKind::CycloidBump => {
                // η = 1 − |2ξ − 1| rises 0 → 1 → 0 over the length.
                let two = dag.constant(2.0);
                let x2 = dag.mul(two, xi);
                let x2m = dag.sub(x2, Dag::ONE);
                let ab = dag.un(crate::eqn::UnOp::Abs, x2m);
                let eta = dag.sub(Dag::ONE, ab);
                let e = dag.bin(crate::eqn::BinOp::Max, eta, Dag::ZERO);
                cycloid(dag, e)
            }
            FeatureKind::OneCosine => {
                let e = clamp01(dag, xi);
                let a = dag.mul(two_pi, e);
                let c = dag.cos(a);
                let one_minus = dag.sub(Dag::ONE, c);
                let half = dag.constant(0.5);
                dag.mul(half, one_minus)
            }
        };
        terms.push(dag.mul(height, shape));
    }
    dag.sum(terms)
}

/// The geometry of a contact at one wheel position.
pub struct ContactGeometry {
    /// Penetration δ \[m\] (positive in contact).
    pub deflection: NodeId,
    /// Unit runway normal, world.
    pub normal: Vec3,
    /// Unit runway tangent along the track, world: the direction of travel over the runway.
    pub tangent: Vec3,
    /// Station s \[m\] and elevation h(s) \[m\] under the wheel.
    pub station: NodeId,
    pub elevation: NodeId,
}

/// The geometry of a contact at wheel position `x` (world, m), with the runway raised by
/// `rise` \[m\] under it (elevation inputs).
///
/// With z = up·(x − o) the height above the datum, s = S(t) + d·(x − o), h = h(s), h' = dh/ds
/// and cos α = 1/√(1 + h'²): n = (up − h' d) cos α and δ = r − (z − h) cos α, the distance of
/// the wheel centre from the runway's tangent line less the radius. With `vertical` (seeds
/// 000 and 001: the vertical through the wheel centre) n = up and δ = r − (z − h); on level
/// ground the two agree.
pub fn contact_geometry(dag: &mut Dag, r: &Runway, radius: NodeId, rise: NodeId, vertical: bool, x: &Vec3) -> ContactGeometry {
    let c = |dag: &mut Dag, v: f64| dag.constant(v);
    let rel: Vec<NodeId> = (0..3)
        .map(|i| {
            let o = c(dag, r.origin[i]);
            dag.sub(x[i], o)
        })
        .collect();
    let dot = |dag: &mut Dag, u: &[f64; 3]| {
        let t: Vec<NodeId> = (0..3)
            .filter(|&i| u[i] != 0.0)
            .map(|i| {
                let k = dag.constant(u[i]);
                dag.mul(k, rel[i])
            })
            .collect();
        dag.sum(t)
    };
    let z = dot(dag, &r.up);
    let along = dot(dag, &r.direction);
    let s = dag.add(r.station, along);
    // h and h' through a placeholder station, so that h' is the exact derivative.
    let ps = dag.var(Var::Measure(STATION_PLACEHOLDER));
    let hs = elevation(dag, r, ps);
    let dhs = crate::eqn::deriv::partial(dag, &[hs], Var::Measure(STATION_PLACEHOLDER))[0];
    let put = |dag: &mut Dag, n: NodeId| dag.substitute(&[n], |v| (v == Var::Measure(STATION_PLACEHOLDER)).then_some(s))[0];
    let h0 = put(dag, hs);
    let h = dag.add(h0, rise);
    let hp = put(dag, dhs);
    // Along the vertical (seeds 000, 001): cos α = 1 in both the penetration and the force.
    let cos = if vertical {
        Dag::ONE
    } else {
        let hp2 = dag.square(hp);
        let one_plus = dag.add(Dag::ONE, hp2);
        let sq = dag.sqrt(one_plus);
        dag.div(Dag::ONE, sq)
    };
    let hp = if vertical { Dag::ZERO } else { hp };
    if r.cross_slope != Dag::ZERO {
        let y = dot(dag, &crate::kinds::num::cross(&r.up, &r.direction));
        return cross_sloped(dag, r, radius, vertical, y, z, s, h, hp);
    }
    let gap = dag.sub(z, h);
    let gc = dag.mul(gap, cos);
    let delta = dag.sub(radius, gc);
    let n: Vec3 = [0, 1, 2].map(|i| {
        let u = c(dag, r.up[i]);
        let d = c(dag, r.direction[i]);
        let hd = dag.mul(hp, d);
        let v = dag.sub(u, hd);
        dag.mul(v, cos)
    });
    let tangent = track_tangent(dag, r, hp, cos);
    ContactGeometry { deflection: delta, normal: n, tangent, station: s, elevation: h }
}

/// The track's tangent t = (d + h′ up) cos α, cos α = 1/√(1 + h′²) (`cos`): perpendicular to
/// the track's normal, in the plane of the track and the vertical.
fn track_tangent(dag: &mut Dag, r: &Runway, hp: NodeId, cos: NodeId) -> Vec3 {
    [0, 1, 2].map(|i| {
        let u = dag.constant(r.up[i]);
        let d = dag.constant(r.direction[i]);
        let hu = dag.mul(hp, u);
        let v = dag.add(d, hu);
        dag.mul(v, cos)
    })
}

/// [`contact_geometry`] on a runway with a transverse slope c: the surface is
/// h(s) + c·y, y = l·(x − o) the distance to the left of the track (l = up × d, `y` here), its gradient
/// h′ d + c l; the normal n = (up − h′ d − c l)/√(1 + h′² + c²) (up along the vertical), the
/// penetration δ = r − (z − h − c y)/√(1 + h′² + c²) (r − (z − h − c y) along the vertical),
/// and the track's tangent t = (d + h′ up)/√(1 + h′²), perpendicular to n, in the plane of
/// the track and the vertical.
#[allow(clippy::too_many_arguments)]
fn cross_sloped(
    dag: &mut Dag,
    r: &Runway,
    radius: NodeId,
    vertical: bool,
    y: NodeId,
    z: NodeId,
    s: NodeId,
    h: NodeId,
    hp: NodeId,
) -> ContactGeometry {
    let c = |dag: &mut Dag, v: f64| dag.constant(v);
    let lat = crate::kinds::num::cross(&r.up, &r.direction);
    let rise = dag.mul(r.cross_slope, y);
    let h = dag.add(h, rise);
    let hp2 = dag.square(hp);
    let one_plus = dag.add(Dag::ONE, hp2);
    let sq = dag.sqrt(one_plus);
    let cos_track = dag.div(Dag::ONE, sq);
    let c2 = dag.square(r.cross_slope);
    let all = dag.add(one_plus, c2);
    let sq_all = dag.sqrt(all);
    let cos = if vertical { Dag::ONE } else { dag.div(Dag::ONE, sq_all) };
    let gap = dag.sub(z, h);
    let gc = dag.mul(gap, cos);
    let delta = dag.sub(radius, gc);
    let n: Vec3 = [0, 1, 2].map(|i| {
        let u = c(dag, r.up[i]);
        if vertical {
            return u;
        }
        let d = c(dag, r.direction[i]);
        let l = c(dag, lat[i]);
        let hd = dag.mul(hp, d);
        let cl = dag.mul(r.cross_slope, l);
        let v = dag.sub(u, hd);
        let v = dag.sub(v, cl);
        dag.mul(v, cos)
    });
    let tangent = track_tangent(dag, r, hp, cos_track);
    ContactGeometry { deflection: delta, normal: n, tangent, station: s, elevation: h }
}

/// A placeholder variable index no model measurement reaches (measurements are numbered from
/// 0 and far fewer).
pub const STATION_PLACEHOLDER: u32 = u32::MAX - 7;

//! Rotor aerodynamics on the tree: each `aero` element's blade stations placed on the blade
//! bodies (a body point of a rigid blade, or between two mesh nodes of a flexible one), their
//! share of the blade's length, and their inflow states.
//!
//! The stations are the rotor's own (AeroDyn's blade nodes): those strictly between the hub
//! and the tip radius carry load. Each stands for the length of blade the trapezoid rule gives
//! it over the stations with a zero load added at the hub and at the tip radius — the rule of
//! the steady solution (`aero::Rotor::loads`), so that the time-domain loads sum to the same
//! thrust and torque.

use super::{Body, Importer};
use crate::aero;
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::eqn::{Dag, NodeId};
use crate::kinds::{Mat3, Vec3};
use crate::sema::hir::{self, BodyRef};
use crate::sema::units::Dim;

/// Inflow states per station: the axial induced velocity and its intermediate state, then
/// the tangential ones (Øye's two first-order filters on each).
pub const STATES_PER_STATION: usize = 4;

/// Where a blade station sits on its blade.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StationAttach {
    /// On a rigid blade: the body point \[m, body axes\].
    Rigid { offset: [f64; 3] },
    /// On a flexible blade, between mesh nodes `a` and `b`: the station moves as
    /// (1 − w) × node a + w × node b, and its loads go to the nodes in the same shares
    /// (the work of the loads is that of the interpolated motion).
    Nodes { a: usize, b: usize, w: f64 },
}

/// One loaded blade station.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AeroStation {
    /// Index into the rotor's stations.
    pub station: usize,
    /// Radius along the blade from the rotor apex \[m\] (hub radius + span).
    pub radius: f64,
    /// Length of blade the station's loads per length stand for \[m\].
    pub length: f64,
    pub attach: StationAttach,
}

#[derive(Clone, Debug)]
pub struct AeroBlade {
    /// Tree index of the blade body.
    pub body: usize,
    pub stations: Vec<AeroStation>,
}

/// An `aero` element on the tree. Invariant: `blades.len() == rotor.blades`; the inflow states
/// of blade k, station j are `Model::states[z_offset + STATES_PER_STATION * (k * n + j)..]`
/// with n stations per blade, in the order axial, axial intermediate, tangential, tangential
/// intermediate \[m/s\].
#[derive(Clone, Debug)]
pub struct Aero {
    pub name: String,
    pub span: crate::source::Span,
    pub rotor: aero::Rotor,
    pub blades: Vec<AeroBlade>,
    /// Tree index of the hub (origin at the apex, x along the shaft downwind).
    pub hub: usize,
    /// Free-stream wind at the reference height \[m/s, world\], over t and p.
    pub wind: Vec3,
    /// Power-law shear exponent \[-\], over p.
    pub shear: NodeId,
    /// Reference height of the wind \[m, world z\], over p.
    pub reference_height: NodeId,
    /// Full-field turbulence added to `wind` (then `shear` is zero).
    pub turbulence: Option<std::sync::Arc<crate::wind::TurbSimField>>,
    /// Index of the parameter carrying the wind-speed input (`NAME.wind`), if any.
    pub wind_input: Option<usize>,
    pub steady_start: bool,
    /// The tower disturbing the wind by its potential flow, if any.
    pub tower: Option<aero::Tower>,
    /// Whether the axial induction takes the skewed-wake correction.
    pub skewed_wake: bool,
    pub z_offset: usize,
}

impl Aero {
    pub fn stations_per_blade(&self) -> usize {
        self.blades.first().map_or(0, |b| b.stations.len())
    }

    pub fn state_count(&self) -> usize {
        STATES_PER_STATION * self.blades.len() * self.stations_per_blade()
    }
}

/// The loaded stations of a rotor: (index, radius, trapezoid length).
fn loaded_stations(rotor: &aero::Rotor) -> Vec<(usize, f64, f64)> {
    let edge = 1e-12 * rotor.tip_radius;
    let inner: Vec<(usize, f64)> = (0..rotor.stations.len())
        .map(|i| (i, rotor.radius(i)))
        .filter(|&(_, r)| r > rotor.hub_radius + edge && r < rotor.tip_radius - edge)
        .collect();
    let mut out = Vec::new();
    for (k, &(i, r)) in inner.iter().enumerate() {
        let before = if k == 0 { rotor.hub_radius } else { inner[k - 1].1 };
        let after = if k + 1 == inner.len() { rotor.tip_radius } else { inner[k + 1].1 };
        out.push((i, r, 0.5 * (after - before)));
    }
    out
}

/// What lowering knows of the tree for the aero elements.
pub(super) struct Tree<'t> {
    pub bodies: &'t [Body],
    pub flexible: &'t [super::flexible::FlexBody],
    pub body_of_hir: &'t [usize],
    pub ref_pos: &'t [Vec3],
    pub ref_rot: &'t [Mat3],
}

/// Lowers the aero elements: appends their inflow states to `states` and the wind inputs'
/// parameters to `params` (and the inputs to `inputs`).
#[allow(clippy::too_many_arguments)]
pub(super) fn lower(
    program: &hir::Program,
    h: &hir::Model,
    imp: &mut Importer,
    dag: &mut Dag,
    tree: &Tree,
    states: &mut Vec<hir::State>,
    params: &mut Vec<hir::Param>,
    inputs: &mut Vec<super::inputs::Input>,
    diags: &mut Diagnostics,
) -> Vec<Aero> {
    let mut out = Vec::new();
    for a in &h.aeros {
        let rotor = program.rotors[a.rotor].rotor.clone();
        let stations = loaded_stations(&rotor);
        let tree_of = |b: BodyRef| match b {
            BodyRef::Body(i) => tree.body_of_hir[i],
            BodyRef::Ground => usize::MAX,
        };
        let hub = tree_of(a.hub.0);
        let mut blades = Vec::new();
        for &(b, span) in &a.blades {
            let body = tree_of(b);
            match place_stations(dag, &rotor, &stations, body, hub, tree) {
                Ok(st) => blades.push(AeroBlade { body, stations: st }),
                Err(msg) => diags.push(
                    Diagnostic::error(Code::AeroBlades, format!("blade `{}` of aero element `{}`: {msg}", tree.bodies[body].name, a.name))
                        .at(span, "this blade")
                        .also(a.span, "the aero element")
                        .hint(
                            "a blade's body frame has its origin at the blade root, at the rotor's hub radius from the hub's origin, \
                             and x along the blade to the tip; a flexible blade's mesh runs along that x axis",
                        ),
                ),
            }
        }
        if blades.len() != a.blades.len() {
            continue;
        }
        let wind = imp.vec(dag, &a.wind);
        let shear = imp.node(dag, a.shear);
        let reference_height = match a.reference_height {
            Some(n) => imp.node(dag, n),
            None => tree.ref_pos[hub][2],
        };
        let wind_input = a.wind_input.then(|| {
            let param = params.len();
            let name = format!("{}.wind", a.name);
            params.push(hir::Param { name: format!("input {name}"), dim: Dim::VELOCITY, default: Dag::ZERO, span: a.span });
            inputs.push(super::inputs::Input {
                name,
                span: a.span,
                load: super::inputs::InputLoad::Wind(out.len()),
                value: wind[0],
                param,
                unit: "m/s".into(),
            });
            param
        });
        let z_offset = states.len();
        let names = ["axial", "axial_int", "tangential", "tangential_int"];
        for (k, bl) in blades.iter().enumerate() {
            for st in &bl.stations {
                for n in names {
                    states.push(hir::State {
                        name: format!("{}.blade{k}.station{}.{n}", a.name, st.station + 1),
                        span: a.span,
                        dim: Dim::VELOCITY,
                        initial: Dag::ZERO,
                        // Built by `formulate::aero` from the kinematics.
                        derivative: Dag::ZERO,
                        min: None,
                        max: None,
                        rate_limit: None,
                    });
                }
            }
        }
        out.push(Aero {
            name: a.name.clone(),
            span: a.span,
            rotor,
            blades,
            hub,
            wind,
            shear,
            reference_height,
            turbulence: a.turbulence.clone(),
            wind_input,
            steady_start: a.steady_start,
            tower: a.tower.clone(),
            skewed_wake: a.skewed_wake,
            z_offset,
        });
    }
    out
}

/// The stations on blade `body`, checked against the geometry of the reference configuration
/// where it is known when the model is compiled (it may depend on parameters).
fn place_stations(
    dag: &Dag,
    rotor: &aero::Rotor,
    stations: &[(usize, f64, f64)],
    body: usize,
    hub: usize,
    tree: &Tree,
) -> Result<Vec<AeroStation>, String> {
    let c = |n: NodeId| dag.as_const(n);
    let dag_const = |v: &Vec3| -> Option<[f64; 3]> { Some([c(v[0])?, c(v[1])?, c(v[2])?]) };
    let mat_const = |m: &Mat3| -> Option<[[f64; 3]; 3]> { Some([dag_const(&m[0])?, dag_const(&m[1])?, dag_const(&m[2])?]) };
    // The root's distance from the apex is the hub radius; the blade's x axis points away.
    if let (Some(root), Some(apex), Some(rot)) =
        (dag_const(&tree.ref_pos[body]), dag_const(&tree.ref_pos[hub]), mat_const(&tree.ref_rot[body]))
    {
        let d = [root[0] - apex[0], root[1] - apex[1], root[2] - apex[2]];
        let dist = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if (dist - rotor.hub_radius).abs() > 1e-3 * rotor.tip_radius {
            return Err(format!(
                "its root is {} m from the hub's origin, the rotor's hub radius is {} m",
                crate::diag::num(dist),
                crate::diag::num(rotor.hub_radius)
            ));
        }
        let x = [rot[0][0], rot[1][0], rot[2][0]];
        if dist > 0.0 && (x[0] * d[0] + x[1] * d[1] + x[2] * d[2]) / dist < 0.5 {
            return Err("its x axis does not point from the hub toward the tip".into());
        }
        if let Some(hr) = mat_const(&tree.ref_rot[hub]) {
            let n = [hr[0][0], hr[1][0], hr[2][0]];
            let y = [rot[0][1], rot[1][1], rot[2][1]];
            let motion = [n[1] * x[2] - n[2] * x[1], n[2] * x[0] - n[0] * x[2], n[0] * x[1] - n[1] * x[0]];
            if y[0] * motion[0] + y[1] * motion[1] + y[2] * motion[2] <= 0.0 {
                return Err("its y axis does not point the way the blade moves as the rotor turns positively about the hub's x axis \
                            (the leading edge)"
                    .into());
            }
        }
    }
    let mut out = Vec::new();
    match tree.bodies[body].flex {
        None => {
            for &(station, radius, length) in stations {
                let span = radius - rotor.hub_radius;
                out.push(AeroStation { station, radius, length, attach: StationAttach::Rigid { offset: [span, 0.0, 0.0] } });
            }
        }
        Some(fi) => {
            let f = &tree.flexible[fi];
            // The mesh nodes on the body's x axis, in order of x.
            let tol = 1e-6 * f.size.max(1.0);
            let mut axis: Vec<(f64, usize)> =
                f.nodes.iter().enumerate().filter(|(_, p)| p[1].abs() <= tol && p[2].abs() <= tol).map(|(i, p)| (p[0], i)).collect();
            axis.sort_by(|a, b| a.0.total_cmp(&b.0));
            if axis.len() < 2 {
                return Err("its mesh has fewer than two nodes on the body's x axis".into());
            }
            for &(station, radius, length) in stations {
                let span = radius - rotor.hub_radius;
                let (lo, hi) = (axis[0].0, axis[axis.len() - 1].0);
                if span < lo - tol || span > hi + tol {
                    return Err(format!(
                        "station {} at span {} m is off its mesh, which runs from x = {} m to {} m",
                        station + 1,
                        crate::diag::num(span),
                        crate::diag::num(lo),
                        crate::diag::num(hi)
                    ));
                }
                let k = axis.partition_point(|&(x, _)| x <= span).clamp(1, axis.len() - 1);
                let ((xa, a), (xb, b)) = (axis[k - 1], axis[k]);
                let w = ((span - xa) / (xb - xa)).clamp(0.0, 1.0);
                out.push(AeroStation { station, radius, length, attach: StationAttach::Nodes { a, b, w } });
            }
        }
    }
    Ok(out)
}

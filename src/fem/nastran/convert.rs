//! Bulk data to a [`Mesh`]: grids in the basic system (the body frame), their displacement
//! systems (CD) as [`Mesh::dof_axes`], elements with SI section properties.
//!
//! A deck's units are consistent: given the SI values of its length L, mass M and time T
//! units ([`Units`]), every quantity converts by its dimension:
//!
//! | quantity | dimension | cards |
//! |---|---|---|
//! | coordinates, offsets, thickness, section dimensions | L | GRID, CORD2*, CONM2, PSHELL, PBARL |
//! | area | L² | PBAR, PBEAM, PROD, CONROD |
//! | area moments I1, I2, I12, torsion constant J | L⁴ | PBAR, PBEAM, PROD, CONROD |
//! | mass | M | CONM2 |
//! | mass moment of inertia | M L² | CONM2 |
//! | modulus E, G (force/area) | M L⁻¹ T⁻² | MAT1 |
//! | density | M L⁻³ | MAT1 |
//! | non-structural mass of a line element | M L⁻¹ | PBAR, PBARL, PBEAM, PROD, CONROD |
//! | non-structural mass of a shell | M L⁻² | PSHELL |
//! | non-structural inertia per length | M L | PBEAM (NSI) |
//! | spring, translation–translation (force/length) | M T⁻² | PELAS, CELAS2 |
//! | spring, rotation–rotation (moment/radian) | M L² T⁻² | PELAS, CELAS2 |
//! | spring, translation–rotation (force/radian) | M L T⁻² | PELAS, CELAS2 |
//!
//! E.g. mm–t–s: L = 1e-3 m, M = 1e3 kg, T = 1 s, so E in MPa and ρ in t/mm³.

use super::cards::{Bar, BarProperty, BulkData, Mat1, Orientation, RodProperty, Stiffness};
use super::coords::{self, Frame};
use super::{ErrorKind, Loc, NastranError};
use crate::fem::{Dofs, Element, Mesh, Rod, SectionProps, Spring};
use crate::kinds::num::{cross, dot};
use std::collections::{BTreeMap, HashMap};

/// The SI values of a deck's units of length \[m\], mass \[kg\] and time \[s\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Units {
    pub length: f64,
    pub mass: f64,
    pub time: f64,
}

impl Units {
    pub const SI: Units = Units { length: 1.0, mass: 1.0, time: 1.0 };

    /// The SI value of the unit M^m L^l T^t.
    fn of(&self, m: i32, l: i32, t: i32) -> f64 {
        self.mass.powi(m) * self.length.powi(l) * self.time.powi(t)
    }
}

/// The mesh of a deck in SI units; `spc_set` chooses the SPC/SPC1 set (needed when the deck
/// has several). GRID's PS constraints always apply.
pub fn to_mesh(bulk: &BulkData, units: &Units, spc_set: Option<u32>) -> Result<Mesh, Vec<NastranError>> {
    let u = [units.length, units.mass, units.time];
    if !u.iter().all(|v| v.is_finite() && *v > 0.0) {
        let msg = format!("the deck's units must be positive (length {}, mass {}, time {})", u[0], u[1], u[2]);
        return Err(vec![NastranError::at(
            &deck_loc(),
            ErrorKind::Value,
            msg,
            "give the SI values of the deck's units, e.g. 1e-3, 1e3, 1 for mm, t, s",
        )]);
    }
    let (frames, errors) = coords::resolve(&bulk.coords);
    let mut cx = Cx { bulk, u: *units, frames, node: HashMap::new(), xb: Vec::new(), errors, spc: BTreeMap::new() };
    let mut mesh = Mesh { planar: false, ..Mesh::default() };
    cx.grids(&mut mesh);
    if cx.errors.is_empty() {
        cx.bars(&mut mesh);
        cx.rods(&mut mesh);
        cx.springs(&mut mesh);
        cx.masses(&mut mesh);
        cx.shells(&mut mesh);
        cx.rigid(&mut mesh);
        cx.constraints(spc_set);
        cx.sets(&mut mesh);
        mesh.spc = cx.spc.iter().map(|(&n, &d)| (n, d)).collect();
    }
    if cx.errors.is_empty() {
        Ok(mesh)
    } else {
        Err(cx.errors)
    }
}

/// The location of a problem of the deck as a whole (line 0).
fn deck_loc() -> Loc {
    Loc { file: 0, line: 0, span: 0..0 }
}

struct Cx<'a> {
    bulk: &'a BulkData,
    u: Units,
    frames: HashMap<u32, Frame>,
    /// GRID id → node index.
    node: HashMap<u32, usize>,
    /// Node positions in the basic system, deck units.
    xb: Vec<[f64; 3]>,
    errors: Vec<NastranError>,
    /// Held components by node (PS and the chosen SPC set).
    spc: BTreeMap<usize, Dofs>,
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(v: [f64; 3]) -> f64 {
    dot(&v, &v).sqrt()
}

impl Cx<'_> {
    fn error(&mut self, loc: &Loc, kind: ErrorKind, message: String, hint: &str) {
        self.errors.push(NastranError::at(loc, kind, message, hint));
    }

    fn frame(&mut self, cid: u32, who: &str, loc: &Loc) -> Option<Frame> {
        let f = self.frames.get(&cid).copied();
        if f.is_none() {
            let msg = format!("{who} refers to coordinate system {cid}, which is not defined (or not valid)");
            self.error(loc, ErrorKind::MissingReference, msg, "define it with CORD2R, CORD2C or CORD2S (CORD1R/C/S are not supported)");
        }
        f
    }

    fn grids(&mut self, mesh: &mut Mesh) {
        for (&id, g) in &self.bulk.grids {
            let who = format!("GRID {id}");
            let x = match self.frame(g.cp, &who, &g.loc) {
                Some(f) => f.to_basic(g.x),
                None => [0.0; 3],
            };
            let si = x.map(|c| c * self.u.length);
            if !si.iter().all(|c| c.is_finite()) {
                self.error(
                    &g.loc,
                    ErrorKind::Value,
                    format!("{who}: its position is out of range"),
                    "check the coordinates and the deck's units",
                );
            }
            let n = self.xb.len();
            self.node.insert(id, n);
            self.xb.push(x);
            mesh.nodes.push(si);
            mesh.ids.push(u64::from(id));
            if g.cd != 0 {
                if let Some(f) = self.frame(g.cd, &who, &g.loc) {
                    mesh.dof_axes.push((n, f.axes_at(x)));
                }
            }
            if g.ps.0 != 0 {
                self.spc.insert(n, g.ps);
            }
        }
    }

    /// The node of a grid an element refers to.
    fn node(&mut self, grid: u32, who: &str, loc: &Loc) -> Option<usize> {
        let n = self.node.get(&grid).copied();
        if n.is_none() {
            let msg = format!("{who} refers to GRID {grid}, which is not defined");
            self.error(loc, ErrorKind::MissingReference, msg, "add the GRID or correct the grid id");
        }
        n
    }

    fn nodes(&mut self, grids: &[u32], who: &str, loc: &Loc) -> Option<Vec<usize>> {
        let n: Vec<Option<usize>> = grids.iter().map(|&g| self.node(g, who, loc)).collect();
        n.into_iter().collect()
    }

    fn material(&mut self, mid: u32, who: &str, loc: &Loc) -> Option<&'_ Mat1> {
        let m = self.bulk.materials.get(&mid);
        if m.is_none() {
            let msg = format!("{who} refers to material {mid}, which is not defined");
            self.error(loc, ErrorKind::MissingReference, msg, "add a MAT1 with that id (other material cards are not supported)");
        }
        m
    }

    fn missing_property(&mut self, who: &str, pid: u32, cards: &str, loc: &Loc) {
        let msg = format!("{who} refers to property {pid}, which is not defined");
        self.error(loc, ErrorKind::MissingReference, msg, &format!("add a {cards} with that id"));
    }

    /// Checks a converted value: finite and at least `min` (`strict`: above it).
    fn check(&mut self, v: f64, what: &str, who: &str, loc: &Loc, strict: bool) -> bool {
        let ok = v.is_finite() && if strict { v > 0.0 } else { v >= 0.0 };
        if !ok {
            let sign = if strict { "positive" } else { "zero or positive" };
            self.error(
                loc,
                ErrorKind::Value,
                format!("{who}: {what} must be {sign} and finite, it is {v}"),
                "check the card's values and the deck's units",
            );
        }
        ok
    }

    fn bars(&mut self, mesh: &mut Mesh) {
        for (&eid, b) in &self.bulk.bars {
            let who = format!("{} {eid}", if b.beam { "CBEAM" } else { "CBAR" });
            if let Some(e) = self.bar(b, &who) {
                mesh.elements.push(e);
            }
        }
    }

    fn bar(&mut self, b: &Bar, who: &str) -> Option<Element> {
        let (na, nb) = (self.node(b.ga, who, &b.loc), self.node(b.gb, who, &b.loc));
        let Some(p) = self.bulk.bar_properties.get(&b.pid) else {
            let cards = if b.beam { "PBEAM" } else { "PBAR or PBARL" };
            self.missing_property(who, b.pid, cards, &b.loc);
            return None;
        };
        if b.beam != (p.card == "PBEAM") {
            let msg = format!("{who} refers to {} {}", p.card, b.pid);
            self.error(&b.loc, ErrorKind::MissingReference, msg, "a CBAR takes a PBAR or PBARL, a CBEAM a PBEAM");
            return None;
        }
        let pwho = format!("{} {}", p.card, b.pid);
        let m = self.material(p.mid, &pwho, &p.loc)?.clone();
        let (na, nb) = (na?, nb?);
        let d = sub(self.xb[nb], self.xb[na]);
        let l = norm(d);
        if na == nb || l == 0.0 || !l.is_finite() {
            self.error(&b.loc, ErrorKind::Value, format!("{who} has zero length"), "GA and GB must be distinct points");
            return None;
        }
        let x = d.map(|c| c / l);
        let v = match b.orientation {
            Orientation::Vector { v, basic: true } => v,
            Orientation::Vector { v, basic: false } => {
                self.displacement_axes(b.ga, na).map_or(v, |f| Frame { axes: f, ..Frame::BASIC }.rotate(v))
            }
            Orientation::Grid(g0) => {
                let n0 = self.node(g0, who, &b.loc)?;
                sub(self.xb[n0], self.xb[na])
            }
        };
        let vx = dot(&v, &x);
        let yv = [0, 1, 2].map(|k| v[k] - vx * x[k]);
        if norm(yv) <= 1e-9 * norm(v) || norm(v) == 0.0 {
            let hint = "the orientation vector (or G0) must not lie along the element";
            self.error(&b.loc, ErrorKind::Value, format!("{who}: the orientation vector is parallel to the element's axis"), hint);
            return None;
        }
        let y = yv.map(|c| c / norm(yv));
        let z = cross(&x, &y);
        let (section, angle) = self.bar_section(p, &m, &pwho)?;
        // Principal axes: y' = cos α y + sin α z, z' = x × y'.
        let (c, s) = (angle.cos(), angle.sin());
        let yp = [0, 1, 2].map(|k| c * y[k] + s * z[k]);
        let zp = cross(&x, &yp);
        Some(Element { nodes: [na, nb], section, axes: [x, yp, zp], region: None, elastic_offset: [0.0; 2], mass_offset: [0.0; 2] })
    }

    /// A node's displacement axes (rows in basic), if it has its own.
    fn displacement_axes(&self, grid: u32, node: usize) -> Option<[[f64; 3]; 3]> {
        let g = &self.bulk.grids[&grid];
        (g.cd != 0).then(|| self.frames.get(&g.cd).map(|f| f.axes_at(self.xb[node]))).flatten()
    }

    /// SI section properties on the principal axes, and the angle α \[rad\] from the element's
    /// (y, z) to them.
    fn bar_section(&mut self, p: &BarProperty, m: &Mat1, who: &str) -> Option<(SectionProps, f64)> {
        let u = self.u;
        let (e, g, rho) = (m.e * u.of(1, -1, -2), m.g * u.of(1, -1, -2), m.rho * u.of(1, -3, 0));
        let (a, l4) = (p.a * u.of(0, 2, 0), u.of(0, 4, 0));
        let (i1, i2, i12, j) = (p.i1 * l4, p.i2 * l4, p.i12 * l4, p.j * l4);
        let (nsm, nsi) = (p.nsm * u.of(1, -1, 0), p.nsi * u.of(1, 1, 0));
        let loc = &p.loc;
        let ok = [(e, "E"), (g, "G"), (a, "A"), (i1, "I1"), (i2, "I2"), (j, "J")].iter().all(|&(v, w)| self.check(v, w, who, loc, true))
            && [(rho, "RHO"), (nsm, "NSM"), (nsi, "NSI")].iter().all(|&(v, w)| self.check(v, w, who, loc, false))
            && self.check(i1 * i2 - i12 * i12, "I1·I2 − I12²", who, loc, true);
        if !ok {
            return None;
        }
        let angle = if i12 == 0.0 { 0.0 } else { 0.5 * (2.0 * i12).atan2(i1 - i2) };
        let (c, s) = (angle.cos(), angle.sin());
        let iz = c * c * i1 + 2.0 * c * s * i12 + s * s * i2;
        let iy = s * s * i1 - 2.0 * c * s * i12 + c * c * i2;
        let ga = match p.k {
            Some([k1, k2]) if i12 != 0.0 && k1 != k2 => {
                let hint = "give K1 = K2 for a section with I12 ≠ 0, or leave them blank";
                self.error(loc, ErrorKind::Unsupported, format!("{who}: unequal shear factors on a section with I12 ≠ 0"), hint);
                return None;
            }
            Some([k1, k2]) => Some([k1 * a * g, k2 * a * g]),
            None => None,
        };
        let section = SectionProps {
            ea: e * a,
            ei_y: e * iy,
            ei_z: e * iz,
            gj: g * j,
            ga,
            mass: rho * a + nsm,
            inertia: [rho * (i1 + i2) + nsi, rho * iy, rho * iz],
        };
        Some((section, angle))
    }

    fn rods(&mut self, mesh: &mut Mesh) {
        for (&eid, r) in &self.bulk.rods {
            let who = format!("{} {eid}", if matches!(r.property, RodProperty::Pid(_)) { "CROD" } else { "CONROD" });
            let (s, ploc, pwho) = match &r.property {
                RodProperty::Inline(s) => (s.clone(), r.loc.clone(), who.clone()),
                RodProperty::Pid(pid) => match self.bulk.rod_properties.get(pid) {
                    Some((s, loc)) => (s.clone(), loc.clone(), format!("PROD {pid}")),
                    None => {
                        self.missing_property(&who, *pid, "PROD", &r.loc);
                        continue;
                    }
                },
            };
            let nodes = self.nodes(&r.g, &who, &r.loc);
            let Some(m) = self.material(s.mid, &pwho, &ploc).cloned() else { continue };
            let Some(n) = nodes else { continue };
            let u = self.u;
            let (ea, gj) = (m.e * s.a * u.of(1, 1, -2), m.g * s.j * u.of(1, 3, -2));
            let mass = m.rho * s.a * u.of(1, -1, 0) + s.nsm * u.of(1, -1, 0);
            let ok = self.check(ea, "E·A", &pwho, &ploc, true)
                & self.check(gj, "G·J", &pwho, &ploc, false)
                & self.check(mass, "mass per length", &pwho, &ploc, false);
            if ok && self.distinct(&n, &who, &r.loc) {
                mesh.rods.push(Rod { nodes: [n[0], n[1]], ea, gj, mass, region: None });
            }
        }
    }

    /// Distinct nodes at distinct points.
    fn distinct(&mut self, n: &[usize], who: &str, loc: &Loc) -> bool {
        for i in 0..n.len() {
            for j in 0..i {
                if norm(sub(self.xb[n[i]], self.xb[n[j]])) == 0.0 {
                    self.error(
                        loc,
                        ErrorKind::Value,
                        format!("{who}: two of its grids are at the same point"),
                        "an element needs distinct points",
                    );
                    return false;
                }
            }
        }
        true
    }

    fn springs(&mut self, mesh: &mut Mesh) {
        for (&eid, s) in &self.bulk.springs {
            let who = format!("CELAS {eid}");
            let k = match s.k {
                Stiffness::Value(k) => k,
                Stiffness::Pid(pid) => match self.bulk.spring_properties.get(&pid) {
                    Some(p) => p.k,
                    None => {
                        self.missing_property(&who, pid, "PELAS", &s.loc);
                        continue;
                    }
                },
            };
            let a = self.node(s.a.0, &who, &s.loc);
            let b = s.b.map(|(g, c)| self.node(g, &who, &s.loc).map(|n| (n, c)));
            let (Some(a), Some(b)) = (a, b.map_or(Some(None), |x| x.map(Some))) else { continue };
            // Rotations are components 4–6: each end adds a length to the unit of k.
            let rotations = i32::from(s.a.1 > 3) + s.b.map_or(i32::from(s.a.1 > 3), |(_, c)| i32::from(c > 3));
            let k = k * self.u.of(1, rotations, -2);
            if b == Some((a, s.a.1)) {
                self.error(&s.loc, ErrorKind::Value, format!("{who} joins a component to itself"), "give two different components");
                continue;
            }
            if self.check(k, "the stiffness", &who, &s.loc, true) {
                mesh.springs.push(Spring { a: (a, usize::from(s.a.1) - 1), b: b.map(|(n, c)| (n, usize::from(c) - 1)), k });
            }
        }
    }
}

mod parts;

//! Conversion of the cards besides bars, rods and springs: masses (CONM2), shells, rigid and
//! interpolation elements, single-point constraints and node sets.

use super::{deck_loc, norm, sub, Cx};
use crate::fem::nastran::cards::IdItem;
use crate::fem::nastran::{ErrorKind, Loc};
use crate::fem::{Dofs, Interpolation, Lumped, Mesh, NodeSet, Rigid, Shell, ShellSection};
use crate::kinds::num::cross;

impl Cx<'_> {
    /// CONM2: offset and inertia in system CID at the grid (CID = −1: X is the position of
    /// the centre of mass in the basic system, the inertia in basic axes). The card's I21,
    /// I31, I32 are products ∫xy dm, so the tensor's off-diagonal terms are their negatives.
    pub(super) fn masses(&mut self, mesh: &mut Mesh) {
        for (&eid, c) in &self.bulk.masses {
            let who = format!("CONM2 {eid}");
            let Some(n) = self.node(c.grid, &who, &c.loc) else { continue };
            let [i11, i21, i22, i31, i32, i33] = c.i;
            let local = [[i11, -i21, -i31], [-i21, i22, -i32], [-i31, -i32, i33]];
            let (offset, r) = if c.cid == -1 {
                (sub(c.x, self.xb[n]), crate::fem::nastran::coords::Frame::BASIC.axes)
            } else {
                let Some(f) = self.frame(c.cid as u32, &who, &c.loc) else { continue };
                let r = f.axes_at(self.xb[n]);
                ([0, 1, 2].map(|k| r[0][k] * c.x[0] + r[1][k] * c.x[1] + r[2][k] * c.x[2]), r)
            };
            // I_basic = Rᵀ I R (R rows: the system's axes in basic).
            let mut inertia = [[0.0; 3]; 3];
            for (p, row) in inertia.iter_mut().enumerate() {
                for (q, v) in row.iter_mut().enumerate() {
                    let s: f64 = (0..3).flat_map(|a| (0..3).map(move |b| (a, b))).map(|(a, b)| r[a][p] * local[a][b] * r[b][q]).sum();
                    *v = s * self.u.of(1, 2, 0);
                }
            }
            let mass = c.mass * self.u.mass;
            let offset = offset.map(|x| x * self.u.length);
            let finite = offset.iter().chain(inertia.iter().flatten()).all(|v| v.is_finite());
            let ok = self.check(mass, "M", &who, &c.loc, false)
                & (0..3).all(|k| self.check(inertia[k][k], "the moments of inertia", &who, &c.loc, false))
                & (finite || self.check(f64::INFINITY, "the offset and inertia", &who, &c.loc, false));
            if ok {
                mesh.lumped.push(Lumped { node: n, mass, inertia, offset });
            }
        }
    }

    pub(super) fn shells(&mut self, mesh: &mut Mesh) {
        for (&eid, s) in &self.bulk.shells {
            let who = format!("{} {eid}", if s.grids.len() == 4 { "CQUAD4" } else { "CTRIA3" });
            let nodes = self.nodes(&s.grids, &who, &s.loc);
            let Some(p) = self.bulk.shell_properties.get(&s.pid) else {
                self.missing_property(&who, s.pid, "PSHELL", &s.loc);
                continue;
            };
            let pwho = format!("PSHELL {}", s.pid);
            let Some(m) = self.material(p.mid, &pwho, &p.loc).cloned() else { continue };
            let Some(nodes) = nodes else { continue };
            let u = self.u;
            let section = ShellSection {
                thickness: p.t * u.length,
                e: m.e * u.of(1, -1, -2),
                nu: m.nu,
                rho: m.rho * u.of(1, -3, 0),
                nsm: p.nsm * u.of(1, -2, 0),
            };
            let ok = self.check(section.thickness, "T", &pwho, &p.loc, true)
                & self.check(section.e, "E", &pwho, &p.loc, true)
                & self.check(section.rho, "RHO", &pwho, &p.loc, false)
                & self.check(section.nsm, "NSM", &pwho, &p.loc, false);
            if !(-1.0 < m.nu && m.nu < 0.5) {
                let msg = format!("{pwho}: Poisson's ratio {} of material {} is outside (−1, 0.5)", m.nu, p.mid);
                self.error(&p.loc, ErrorKind::Value, msg, "check E, G and NU on the MAT1");
                continue;
            }
            // Area: the cross product of the diagonals (a triangle: of two edges).
            let x = |k: usize| self.xb[nodes[k]];
            let area2 = if nodes.len() == 4 {
                norm(cross(&sub(x(2), x(0)), &sub(x(3), x(1))))
            } else {
                norm(cross(&sub(x(1), x(0)), &sub(x(2), x(0))))
            };
            if area2 == 0.0 || !self.distinct(&nodes, &who, &s.loc) {
                self.error(&s.loc, ErrorKind::Value, format!("{who} has no area"), "its grids must not be collinear or coincident");
                continue;
            }
            if ok {
                mesh.shells.push(Shell { nodes, section, region: None });
            }
        }
    }

    pub(super) fn rigid(&mut self, mesh: &mut Mesh) {
        for (&eid, r) in &self.bulk.rbe2 {
            let who = format!("RBE2 {eid}");
            let independent = self.node(r.gn, &who, &r.loc);
            let dependent = self.nodes(&r.gm, &who, &r.loc);
            let (Some(independent), Some(dependent)) = (independent, dependent) else { continue };
            if dependent.is_empty() || dependent.contains(&independent) || r.cm.0 == 0 {
                let hint = "list the dependent grids GM (not GN) and their components CM";
                self.error(&r.loc, ErrorKind::Value, format!("{who} needs dependent grids other than GN and components"), hint);
                continue;
            }
            mesh.rigid.push(Rigid { independent, dependent, dofs: r.cm });
        }
        for (&eid, r) in &self.bulk.rbe3 {
            let who = format!("RBE3 {eid}");
            let Some(reference) = self.node(r.refgrid, &who, &r.loc) else { continue };
            let mut sources = Vec::new();
            for (w, c, grids) in &r.groups {
                for &g in grids {
                    if let Some(n) = self.node(g, &who, &r.loc) {
                        sources.push((n, *w, *c));
                    }
                }
            }
            let weights_ok = r.groups.iter().all(|(w, c, _)| *w > 0.0 && c.0 != 0);
            if sources.is_empty() || !weights_ok || r.refc.0 == 0 {
                let hint = "give REFC, and groups of a positive weight, components and grids";
                self.error(&r.loc, ErrorKind::Value, format!("{who} needs source grids with positive weights"), hint);
                continue;
            }
            // The interpolation fits the sources' translations (the common use, C = 123);
            // other component sets would weigh rotations or single directions.
            if r.groups.iter().any(|(_, c, _)| *c != Dofs::TRANSLATIONS) {
                let hint = "give the sources the components 123 (their translations)";
                self.error(&r.loc, ErrorKind::Unsupported, format!("{who}: only source components 123 are supported"), hint);
                continue;
            }
            mesh.interpolation.push(Interpolation { reference, dofs: r.refc, sources });
        }
    }

    /// The grids of an id list: listed ids must be grids, a THRU range takes those it holds.
    fn grid_list(&mut self, items: &[IdItem], who: &str, loc: &Loc) -> Vec<usize> {
        let mut out = Vec::new();
        for item in items {
            match *item {
                IdItem::One(g) => out.extend(self.node(g, who, loc)),
                IdItem::Thru(a, b) => out.extend(self.bulk.grids.range(a..=b).map(|(id, _)| self.node[id])),
            }
        }
        out
    }

    /// The chosen SPC set (or the only one) onto the held components.
    pub(super) fn constraints(&mut self, chosen: Option<u32>) {
        let ids: Vec<u32> = self.bulk.spcs.keys().copied().collect();
        let list = ids.iter().map(u32::to_string).collect::<Vec<_>>().join(", ");
        let set = match chosen {
            Some(s) if self.bulk.spcs.contains_key(&s) => s,
            Some(s) => {
                let msg = format!("SPC set {s} is not in the deck (its sets: {})", if list.is_empty() { "none" } else { &list });
                self.error(&deck_loc(), ErrorKind::SpcSet, msg, "choose one of the deck's SPC set ids");
                return;
            }
            None if ids.is_empty() => return,
            None if ids.len() == 1 => ids[0],
            None => {
                let loc = self.bulk.spcs[&ids[1]][0].loc.clone();
                let msg = format!("the deck has several SPC sets ({list}) and none is chosen");
                self.error(&loc, ErrorKind::SpcSet, msg, "choose one with spc = N");
                return;
            }
        };
        for entry in &self.bulk.spcs[&set] {
            let who = format!("SPC set {set}");
            for n in self.grid_list(&entry.grids, &who, &entry.loc) {
                let d = self.spc.entry(n).or_insert(Dofs(0));
                d.0 |= entry.dofs.0;
            }
        }
    }

    pub(super) fn sets(&mut self, mesh: &mut Mesh) {
        for (&sid, s) in &self.bulk.sets {
            let who = format!("SET1 {sid} (only sets of grids are supported)");
            let nodes = self.grid_list(&s.ids, &who, &s.loc);
            mesh.sets.push(NodeSet { name: sid.to_string(), nodes });
        }
    }
}

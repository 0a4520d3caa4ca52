//! Report regions of a flexible body, for the modal kinetic energy by region (seed 001,
//! Table 2): element ranges `[first, end)`, or node sets, `node_set(10)` (a NASTRAN SET1 of
//! the body's deck) or `node_set([101, 102, …])` (node numbers), whose region is the elements
//! (beams, rods, shells) all of whose nodes are in the set.

use super::eval::{Cx, Elaborator, R};
use super::flexible::{field, record_kind};
use super::model::Props;
use super::value::Value;
use crate::diag::{Code, Diagnostic};
use crate::fem::Mesh;
use crate::source::Span;

impl<'a> Elaborator<'a> {
    /// `regions = { name = [first, end] | node_set(…), … }`: named parts of the mesh.
    pub(super) fn mesh_regions(&mut self, props: &Props<'a>, mesh: &mut Mesh, cx: &Cx) -> R<()> {
        if let Some((_, e)) = props.get("regions") {
            let v = self.eval(e, cx)?;
            let Value::Record(rf) = v else {
                return Err(self.structure_error(
                    e.span,
                    "`regions` is a record of element ranges or node sets",
                    "e.g. `{ root = [0, 4], tip = [4, 10] }` or `{ wing = node_set(10) }`",
                ));
            };
            for (name, r) in rf {
                let idx = mesh.regions.len();
                if let Some(("node_set", f)) = record_kind(&r) {
                    self.node_set_region(&name, f, idx, mesh, e.span)?;
                    mesh.regions.push(name);
                    continue;
                }
                let c = self.consts(&r).filter(|c| c.len() == 2 && c[0] < c[1] && c[1] as usize <= mesh.elements.len() && c[0] >= 0.0);
                let Some(c) = c else {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::BadIndex,
                            format!("region `{name}` is not a range [first, end) of the {} elements", mesh.elements.len()),
                        )
                        .at(e.span, "here"),
                    ));
                };
                for el in &mut mesh.elements[c[0] as usize..c[1] as usize] {
                    if el.region.is_some() {
                        return Err(self.error(
                            Diagnostic::error(Code::BadIndex, format!("region `{name}` overlaps another region"))
                                .at(e.span, "element ranges must not overlap"),
                        ));
                    }
                    el.region = Some(idx);
                }
                mesh.regions.push(name);
            }
        }
        Ok(())
    }

    /// Puts region `idx` on the elements whose nodes are all in the node set `f`.
    pub(super) fn node_set_region(&mut self, name: &str, f: &[(String, Value)], idx: usize, mesh: &mut Mesh, span: Span) -> R<()> {
        let nodes: Vec<usize> = if let Some(id) = field(f, "id").and_then(|v| self.consts(v)).map(|c| c[0]) {
            let key = if id >= 0.0 && id.fract() == 0.0 { format!("{id}") } else { String::new() };
            let Some(set) = mesh.sets.iter().find(|s| s.name == key) else {
                let known: Vec<&str> = mesh.sets.iter().map(|s| s.name.as_str()).collect();
                return Err(self.error(
                    Diagnostic::error(Code::BadIndex, format!("region `{name}`: the mesh has no node set {}", crate::diag::num(id)))
                        .at(
                            span,
                            if known.is_empty() {
                                "the mesh has no SET1 cards".to_string()
                            } else {
                                format!("its SET1 ids: {}", known.join(", "))
                            },
                        )
                        .hint("`node_set(ID)` names a SET1 of the body's bulk-data deck; `node_set([k, …])` lists the nodes"),
                ));
            };
            set.nodes.clone()
        } else {
            let list = field(f, "nodes").and_then(|v| self.consts(v)).unwrap_or_default();
            let mut out = Vec::new();
            for k in list {
                let Some(i) = mesh.node_index(k) else {
                    return Err(self.error(
                        Diagnostic::error(Code::NoSuchNode, format!("region `{name}`: the mesh has no node {}", crate::diag::num(k)))
                            .at(span, "in this node set"),
                    ));
                };
                out.push(i);
            }
            out
        };
        let mut member = vec![false; mesh.nodes.len()];
        nodes.iter().for_each(|&n| member[n] = true);
        let inside = |ns: &[usize]| ns.iter().all(|&n| member[n]);
        let mut regions: Vec<&mut Option<usize>> = Vec::new();
        regions.extend(mesh.elements.iter_mut().filter(|e| inside(&e.nodes)).map(|e| &mut e.region));
        regions.extend(mesh.rods.iter_mut().filter(|r| inside(&r.nodes)).map(|r| &mut r.region));
        regions.extend(mesh.shells.iter_mut().filter(|s| inside(&s.nodes)).map(|s| &mut s.region));
        if regions.is_empty() {
            return Err(self.error(
                Diagnostic::error(Code::BadIndex, format!("region `{name}` has no element: no element has all its nodes in the set"))
                    .at(span, "an empty region")
                    .hint("a node-set region holds the elements whose nodes are all in the set: include both ends of its beams"),
            ));
        }
        if regions.iter().any(|r| r.is_some()) {
            return Err(self.error(
                Diagnostic::error(Code::BadIndex, format!("region `{name}` overlaps another region"))
                    .at(span, "an element of this set is in an earlier region"),
            ));
        }
        regions.into_iter().for_each(|r| *r = Some(idx));
        Ok(())
    }
}

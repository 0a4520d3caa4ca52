//! Elaboration of flexible bodies: the beam mesh (from `beam2d`/`beam3d` records), its nodes
//! and lumped masses, the mode set, modal damping; the modal reduction runs here, so that
//! `mbdc check` reports a mode set the mesh cannot give.

use super::eval::{Cx, Elaborator, Reported, R};
use super::hir::{self, Mat3, Space, Vec3};
pub use super::mesh_errors::{component_name, constraint_error, modal_error};
use super::model::{Decl, Props};
use super::units::Dim;
use super::value::Value;
use crate::diag::{Code, Diagnostic};
use crate::eqn::{Dag, NodeId};
use crate::fem::modal::{self, ModalBasis, ModalError, ModalSpec};
use crate::fem::symmetry::{Half, Symmetric};
use crate::fem::{element_axes, Element, Lumped, Mesh, SectionProps};
use crate::kinds::num::normalize;
use crate::kinds::sym::identity;
use crate::source::Span;
use crate::syntax::ast::{Stmt, StmtKind};

/// Positive and finite (false for NaN).
fn positive(x: f64) -> bool {
    x > 0.0 && x.is_finite()
}

pub(super) fn field<'v>(fields: &'v [(String, Value)], k: &str) -> Option<&'v Value> {
    fields.iter().find(|(n, _)| n == k).map(|(_, v)| v)
}

/// A record built by one of the structural built-ins, with its kind.
pub(super) fn record_kind(v: &Value) -> Option<(&str, &[(String, Value)])> {
    match v {
        Value::Record(f) => match field(f, "kind") {
            Some(Value::Str(k)) => Some((k.as_str(), f.as_slice())),
            _ => None,
        },
        _ => None,
    }
}

/// Distributed properties along the span (all SI, one entry per station).
struct Distributed {
    span: Vec<f64>,
    columns: Vec<(String, Vec<f64>)>,
}

impl Distributed {
    fn at(&self, k: &str, s: f64) -> Option<f64> {
        let (_, v) = self.columns.iter().find(|(n, _)| n == k)?;
        let i = self.span.partition_point(|&x| x <= s).clamp(1, self.span.len() - 1);
        let (x0, x1) = (self.span[i - 1], self.span[i]);
        let t = ((s - x0) / (x1 - x0)).clamp(0.0, 1.0);
        Some(v[i - 1] + t * (v[i] - v[i - 1]))
    }
}

impl<'a> Elaborator<'a> {
    pub(super) fn consts(&mut self, v: &Value) -> Option<Vec<f64>> {
        let nodes: Vec<NodeId> = match v {
            Value::Num(n, _) => vec![*n],
            Value::Vector(v, _) => v.clone(),
            _ => return None,
        };
        nodes.iter().map(|n| self.dag.as_const(*n)).collect()
    }

    pub(super) fn structure_error(&mut self, span: Span, msg: impl Into<String>, label: &str) -> Reported {
        self.error(Diagnostic::error(Code::TypeMismatch, msg).at(span, label.to_string()))
    }

    /// A section record as element properties for a planar or spatial beam.
    pub(super) fn section_props(&mut self, f: &[(String, Value)], span: Span, planar: bool, timoshenko: bool) -> R<SectionProps> {
        let get = |el: &mut Self, k: &str| field(f, k).and_then(|v| el.consts(v)).map_or(0.0, |v| v[0]);
        let s = SectionProps {
            ea: get(self, "EA"),
            ei_y: get(self, "EIy"),
            ei_z: get(self, "EIz"),
            gj: get(self, "GJ"),
            ga: timoshenko.then(|| [get(self, "GAy"), get(self, "GAz")]),
            mass: get(self, "mass"),
            inertia: [get(self, "Jx"), get(self, "Jy"), get(self, "Jz")],
        };
        self.check_section(&s, span, planar)?;
        Ok(s)
    }

    fn check_section(&mut self, s: &SectionProps, span: Span, planar: bool) -> R<()> {
        let mut need: Vec<(&str, f64)> =
            vec![("EA (axial stiffness)", s.ea), ("EIz (in-plane bending stiffness)", s.ei_z), ("the mass per length", s.mass)];
        if !planar {
            need.push(("EIy (bending stiffness about y)", s.ei_y));
            need.push(("GJ (torsional stiffness)", s.gj));
        }
        if let Some(g) = s.ga {
            need.push(("GAy (shear stiffness along y)", g[0]));
            if !planar {
                need.push(("GAz (shear stiffness along z)", g[1]));
            }
        }
        for (what, v) in need {
            if !positive(v) {
                return Err(self.error(
                    Diagnostic::error(Code::NonPositiveStructure, format!("the beam's {what} is not positive"))
                        .at(span, format!("{what} = {v}"))
                        .hint(if planar {
                            "a `beam2d` section needs A and Iz (with a material) or EA, EIz and mass"
                        } else {
                            "a `beam3d` section needs A, Iy, Iz, J (with a material) or EA, EIy, EIz, GJ and mass"
                        }),
                ));
            }
        }
        Ok(())
    }

    /// Builds the mesh of `mesh = beam2d(…)` / `beam3d(…)` / `nastran(…)` (nodes in the
    /// body frame).
    fn build_mesh(&mut self, v: Value, span: Span, planar: bool) -> R<Mesh> {
        if let Some(("mesh", f)) = record_kind(&v) {
            if planar {
                return Err(self.error(
                    Diagnostic::error(Code::NotPlanar, "a `mesh { … }` block is a spatial mesh")
                        .at(span, "in a planar model")
                        .hint("remove `space = planar`, or write the planar beam as `beam2d(…)`"),
                ));
            }
            let f = f.to_vec();
            return match self.lang_mesh(&f) {
                Some(m) => Ok(m.mesh),
                None => Err(self.structure_error(span, "`mesh` is a finite-element mesh", "not a mesh")),
            };
        }
        if let Some(("nastran", f)) = record_kind(&v) {
            if planar {
                return Err(self.error(
                    Diagnostic::error(Code::NotPlanar, "a bulk-data deck is a spatial mesh")
                        .at(span, "in a planar model")
                        .hint("remove `space = planar`: imported structures are three-dimensional"),
                ));
            }
            let f = f.to_vec();
            let file = match field(&f, "file") {
                Some(Value::Str(s)) => s.clone(),
                _ => return Err(self.structure_error(span, "`nastran` needs the deck's file", "here")),
            };
            let mut get = |k: &str| field(&f, k).and_then(|x| self.consts(x)).map(|c| c[0]);
            let units = crate::fem::nastran::Units {
                length: get("length").unwrap_or(1.0),
                mass: get("mass").unwrap_or(1.0),
                time: get("time").unwrap_or(1.0),
            };
            let spc = get("spc").map(|n| n as u32);
            return self.nastran_mesh(&file, units, spc, span);
        }
        let f = self.mesh_fields(&v, span, planar)?;
        let timoshenko = match field(&f, "timoshenko") {
            Some(Value::Bool(n)) => self.dag.as_const(*n) == Some(1.0),
            None => false,
            Some(_) => return Err(self.structure_error(span, "`timoshenko` is `true` or `false`", "here")),
        };
        let nodes = self.mesh_nodes(&f, span, planar)?;
        if nodes.len() < 2 {
            return Err(self.error(Diagnostic::error(Code::BadMesh, "a mesh needs at least two nodes").at(span, "here")));
        }
        let normal = match field(&f, "normal") {
            Some(v) => {
                let n = self.expect_vec3(v.clone(), Dim::NONE, span, None)?;
                let c = self.expect_constant(&n, span, "the section normal of a mesh")?;
                [c[0], c[1], c[2]]
            }
            None => [0.0, 0.0, 1.0],
        };
        // Arc length along the mesh (for distributed properties).
        let seg: Vec<f64> = nodes.windows(2).map(|w| (0..3).map(|c| (w[1][c] - w[0][c]).powi(2)).sum::<f64>().sqrt()).collect();
        if let Some(i) = seg.iter().position(|l| !positive(*l)) {
            return Err(
                self.error(Diagnostic::error(Code::BadMesh, format!("nodes {i} and {} of the mesh coincide", i + 1)).at(span, "here"))
            );
        }
        let total: f64 = seg.iter().sum();
        let sections = self.mesh_sections(&f, span, planar, timoshenko)?;
        let mut elements = Vec::with_capacity(nodes.len() - 1);
        let mut s0 = 0.0;
        for (i, w) in nodes.windows(2).enumerate() {
            let x = normalize([0, 1, 2].map(|c| w[1][c] - w[0][c]));
            let mid = (s0 + seg[i] / 2.0) / total;
            s0 += seg[i];
            let (props, twist, elastic_offset, mass_offset) = self.element_section(&sections, mid, span, planar, timoshenko)?;
            if planar && (elastic_offset[1] != 0.0 || mass_offset[1] != 0.0) {
                return Err(self.error(
                    Diagnostic::error(
                        Code::NotPlanar,
                        "a `beam2d` section's offsets lie in the model's plane: their z component must be 0",
                    )
                    .at(span, "offset out of the plane"),
                ));
            }
            let n = section_normal(x, normal, planar);
            elements.push(Element {
                nodes: [i, i + 1],
                section: props,
                axes: element_axes(x, n, twist),
                region: None,
                elastic_offset,
                mass_offset,
            });
        }
        Ok(Mesh { planar, nodes, elements, ..Mesh::default() })
    }

    /// The fields of a `mesh` value: a `beam2d` (planar models) or `beam3d` record.
    fn mesh_fields(&mut self, v: &Value, span: Span, planar: bool) -> R<Vec<(String, Value)>> {
        let Some((kind, f)) = record_kind(v) else {
            return Err(self.structure_error(span, "`mesh` is a finite-element mesh", "expected `beam2d(…)`, `beam3d(…)` or `nastran(…)`"));
        };
        let f = f.to_vec();
        let want = if planar { "beam2d" } else { "beam3d" };
        if kind != "beam2d" && kind != "beam3d" {
            return Err(self.structure_error(span, "`mesh` is a finite-element mesh", "expected `beam2d(…)`, `beam3d(…)` or `nastran(…)`"));
        }
        if kind != want {
            return Err(self.error(
                Diagnostic::error(Code::NotPlanar, format!("a {} model takes `{want}` meshes", if planar { "planar" } else { "spatial" }))
                    .at(span, format!("`{kind}` here"))
                    .hint(if planar {
                        "use `beam2d` (in-plane bending and axial)"
                    } else {
                        "use `beam3d`, or `space = planar` for a planar model"
                    }),
            ));
        }
        Ok(f)
    }

    /// The node positions of a mesh: `from`, `to` and `elements`, or the list of `nodes`.
    fn mesh_nodes(&mut self, f: &[(String, Value)], span: Span, planar: bool) -> R<Vec<[f64; 3]>> {
        Ok(match (field(f, "nodes"), field(f, "from"), field(f, "to")) {
            (Some(Value::Matrix(rows, d)), None, None)
                if d.compatible(Dim::LENGTH) || rows.iter().flatten().all(|n| self.dag.as_const(*n) == Some(0.0)) =>
            {
                let mut out = Vec::new();
                for r in rows.clone() {
                    let c: Option<Vec<f64>> = r.iter().map(|n| self.dag.as_const(*n)).collect();
                    let Some(c) = c.filter(|c| c.len() == if planar { 2 } else { 3 }) else {
                        return Err(self.structure_error(span, "`nodes` are constant points of the body frame", "here"));
                    };
                    out.push([c[0], c[1], c.get(2).copied().unwrap_or(0.0)]);
                }
                out
            }
            (None, Some(a), Some(b)) => {
                let pa = self.expect_vec3(a.clone(), Dim::LENGTH, span, None)?;
                let pb = self.expect_vec3(b.clone(), Dim::LENGTH, span, None)?;
                let ca = self.expect_constant(&pa, span, "the ends of a mesh")?;
                let cb = self.expect_constant(&pb, span, "the ends of a mesh")?;
                let Some(n) = field(f, "elements").and_then(|v| self.consts(v)).map(|v| v[0]) else {
                    return Err(self.error(
                        Diagnostic::error(Code::MissingProperty, "a mesh from `from` to `to` needs its number of `elements`")
                            .at(span, "e.g. `elements = 10`"),
                    ));
                };
                if !(n >= 1.0 && n.fract() == 0.0) {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::BadMesh,
                            format!("`elements` is a whole number of at least 1, not {}", crate::diag::num(n)),
                        )
                        .at(span, "not an element count"),
                    ));
                }
                let limit = self.limits.mesh_elements;
                if n > limit as f64 {
                    return Err(self.over_limit(
                        "mesh_elements",
                        limit,
                        format!("a mesh of {} elements is larger than the limit of {limit}", crate::diag::num(n)),
                        span,
                        "too many elements",
                    ));
                }
                let n = n as usize;
                (0..=n).map(|i| [0, 1, 2].map(|c| ca[c] + (cb[c] - ca[c]) * i as f64 / n as f64)).collect()
            }
            _ => {
                return Err(self.error(
                    Diagnostic::error(Code::MissingProperty, "a mesh needs `from`, `to` and `elements`, or the list of `nodes`")
                        .at(span, "here")
                        .hint("e.g. `beam2d(from = [0, 0] m, to = [10, 0] m, elements = 10, section = s)`"),
                ))
            }
        })
    }

    /// The sections of a mesh: one uniform `section` (with its offsets), or the `span` table
    /// of distributed properties.
    fn mesh_sections(&mut self, f: &[(String, Value)], span: Span, planar: bool, timoshenko: bool) -> R<Sections> {
        let section = field(f, "section").cloned();
        let dist = field(f, "span").cloned();
        let offsets_of = |el: &mut Self, sf: &[(String, Value)]| -> ([f64; 2], [f64; 2]) {
            let get = |el: &mut Self, k: &str| field(sf, k).and_then(|v| el.consts(v)).map_or([0.0; 2], |c| [c[0], c[1]]);
            (get(el, "elastic_offset"), get(el, "mass_offset"))
        };
        let mut uniform_offsets = ([0.0; 2], [0.0; 2]);
        let uniform = match (&section, &dist) {
            (Some(s), None) => match record_kind(s) {
                Some(("section", sf)) => {
                    uniform_offsets = offsets_of(self, sf);
                    Some(self.section_props(sf, span, planar, timoshenko)?)
                }
                _ => return Err(self.structure_error(span, "`section` of a mesh is a section", "expected `section(…)`")),
            },
            (None, Some(d)) => {
                if !matches!(record_kind(d), Some(("distributed", _))) {
                    return Err(self.structure_error(
                        span,
                        "`span` of a mesh is a distributed-property table",
                        "expected `distributed(…)`",
                    ));
                }
                None
            }
            (Some(_), Some(_)) => {
                return Err(self.error(
                    Diagnostic::error(Code::BadArguments, "a mesh takes either one `section` or distributed properties `span`, not both")
                        .at(span, "here"),
                ))
            }
            (None, None) => {
                return Err(self.error(
                    Diagnostic::error(Code::MissingProperty, "a mesh needs a `section` or distributed properties `span`").at(span, "here"),
                ))
            }
        };
        let table = match &dist {
            Some(Value::Record(df)) => {
                let mut cols = Vec::new();
                let mut sp = Vec::new();
                for (k, v) in df {
                    if let Some(c) = self.consts(v) {
                        if k == "span" {
                            sp = c;
                        } else {
                            cols.push((k.clone(), c));
                        }
                    }
                }
                Some(Distributed { span: sp, columns: cols })
            }
            _ => None,
        };
        Ok(Sections { uniform, uniform_offsets, table })
    }

    /// The section of the element whose middle is at fraction `mid` of the mesh's length: its
    /// properties, structural twist, and elastic and mass offsets.
    fn element_section(&mut self, sections: &Sections, mid: f64, span: Span, planar: bool, timoshenko: bool) -> R<ElementSection> {
        let Sections { uniform, uniform_offsets, table } = sections;
        Ok(match (uniform, table) {
            (Some(p), _) => (*p, 0.0, uniform_offsets.0, uniform_offsets.1),
            (None, Some(t)) => {
                let g = |k: &str| t.at(k, mid).unwrap_or(0.0);
                let (ei_in, ei_out) = (g("EI_flap"), g("EI_edge"));
                let p = SectionProps {
                    ea: g("EA"),
                    // Planar: the model's plane is the flap plane (deflection in y).
                    ei_y: if planar { 0.0 } else { ei_in },
                    ei_z: if planar { ei_in } else { ei_out },
                    gj: g("GJ"),
                    ga: None,
                    mass: g("mass"),
                    inertia: [g("inertia"), 0.0, 0.0],
                };
                if timoshenko {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::BadArguments,
                            "the Timoshenko option needs shear stiffnesses: give a `section` with GAy, GAz",
                        )
                        .at(span, "distributed properties have no shear stiffness"),
                    ));
                }
                self.check_section(&p, span, planar)?;
                (p, g("twist"), [g("elastic_offset_y"), g("elastic_offset_z")], [g("mass_offset_y"), g("mass_offset_z")])
            }
            _ => unreachable!("checked above"),
        })
    }

    /// Node indices from `node(k)`, a number, or a list of numbers.
    fn node_list(&mut self, v: &Value, span: Span, mesh: &Mesh, what: &str) -> R<Vec<usize>> {
        let list: Vec<f64> = match record_kind(v) {
            Some(("node", f)) => field(f, "index").and_then(|x| self.consts(x)).unwrap_or_default(),
            _ => match self.consts(v) {
                Some(c) => c,
                None => return Err(self.structure_error(span, format!("{what} are nodes: `node(k)` or a list of node indices"), "here")),
            },
        };
        let mut out = Vec::new();
        for k in list {
            let Some(i) = mesh.node_index(k) else {
                return Err(self.no_such_node(k, span, mesh));
            };
            out.push(i);
        }
        Ok(out)
    }

    fn no_such_node(&mut self, k: f64, span: Span, mesh: &Mesh) -> Reported {
        let d = Diagnostic::error(Code::NoSuchNode, format!("the mesh has no node {k}"));
        self.error(if mesh.ids.is_empty() {
            d.at(span, format!("nodes are numbered 0 to {}", mesh.nodes.len() - 1)).hint("a mesh of n elements has nodes 0 … n along it")
        } else {
            let (lo, hi) = (mesh.ids.iter().min().copied().unwrap_or(0), mesh.ids.iter().max().copied().unwrap_or(0));
            d.at(span, format!("its GRID ids run from {lo} to {hi}")).hint("a node of an imported deck is `node(GRID id)`")
        })
    }

    /// The elaborated flexible body of declaration `decl`.
    pub fn flexible_body(&mut self, m: usize, decl: &Decl<'a>, stmts: &'a [Stmt]) -> R<hir::Body> {
        let planar = self.models[m].space == Space::Planar;
        let cx = self.cx_decl(m, decl);
        let props = self.props_in(
            "a flexible body",
            stmts,
            &[],
            &["at", "orientation", "mesh", "modes", "damping", "stiffening", "regions", "initial", "rate", "symmetry"],
            &cx,
        );
        let (at, orientation, orientation_span) = self.flexible_frame(planar, &props, &cx)?;
        let Some((_, mesh_e)) = props.get("mesh") else {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, format!("flexible body `{}` has no `mesh`", decl.name))
                    .at(decl.name_span, "needs a mesh")
                    .hint("add `mesh = beam2d(from = …, to = …, elements = 10, section = …)`"),
            ));
        };
        let mesh_span = mesh_e.span;
        let mv = self.eval(mesh_e, &cx)?;
        // The names of a mesh written in the language: its nodes and sets, seen by the body's
        // other properties (`clamped = node(a)`, `point tip = node(n[3])`).
        let mut cx = cx;
        if let Some(("mesh", f)) = record_kind(&mv) {
            if let Some(lm) = self.lang_mesh(f) {
                let names = lm.names(self);
                cx.env.extend(names);
            }
        }
        let mut mesh = self.build_mesh(mv, mesh_span, planar)?;
        let (mut points, mirrored) = self.node_points(m, stmts, planar, &mut mesh, &cx)?;
        self.mesh_regions(&props, &mut mesh, &cx)?;
        let half = self.symmetry_plane(&props, &mesh, mesh_span, planar, &cx)?;
        self.place_mirrored_points(&mut points, &mirrored, half.as_ref().map(|h| &h.0))?;
        let (spec, basis, modes_span, symmetry) = self.mode_set(decl, &props, &mesh, half, mesh_span, &cx)?;
        // A half model's body is its full structure.
        let mesh = symmetry.as_ref().map_or(mesh, |s| s.half.full.clone());
        let damping = self.modal_damping(decl, &props, &basis, &cx)?;
        // Geometric stiffness is that of beams under axial load: a mesh with rods or shells
        // has none for them, so stiffening is off by default there and refused when asked.
        let can_stiffen = mesh.rods.is_empty() && mesh.shells.is_empty();
        let stiffening = match props.get("stiffening") {
            Some((_, e)) => match self.eval(e, &cx)? {
                Value::Bool(n) => {
                    let on = self.dag.as_const(n) == Some(1.0);
                    if on && spec.clamped.is_empty() && spec.interface.is_empty() && spec.pinned.is_empty() {
                        return Err(self.error(
                            Diagnostic::error(Code::BadMesh, "geometric stiffening needs a clamped node")
                                .at(e.span, "asked for here")
                                .also(modes_span, "free-free modes: no node is held")
                                .note("the axial loads of the stiffening come from static load cases with the clamped nodes held; a free-free body would need inertia relief, which this version does not compute")
                                .hint("clamp the node the body's joint carries (`modes = component(n, clamped = node(k))`), or write `stiffening = false` (the default for free-free bodies)"),
                        ));
                    }
                    if on && !can_stiffen {
                        return Err(self.error(
                            Diagnostic::error(Code::BadMesh, "geometric stiffening is not available for meshes with rods or shells")
                                .at(e.span, "asked for here")
                                .also(mesh_span, "this mesh has rods or shells")
                                .hint("write `stiffening = false` (the default for such meshes), or model the loaded members as beams"),
                        ));
                    }
                    on
                }
                _ => return Err(self.structure_error(e.span, "`stiffening` is `true` or `false`", "here")),
            },
            // Off for free-free bodies: there is no held node for the static load cases.
            None => can_stiffen && !(spec.clamped.is_empty() && spec.interface.is_empty() && spec.pinned.is_empty()),
        };
        let nm = basis.shapes.len();
        let initial = self.modal_start(&props, "initial", Dim::NONE, nm, &cx)?;
        let rate = self.modal_start(&props, "rate", Dim::FREQUENCY, nm, &cx)?;
        let (mass, com, inertia) = rigid_properties(&mesh, planar);
        let k = |x: f64| if x.abs() < 1e-12 * mass.max(1.0) { 0.0 } else { x };
        Ok(hir::Body {
            name: decl.name.clone(),
            span: decl.name_span,
            mass: self.dag.constant(mass),
            mass_span: mesh_span,
            inertia: inertia.map(|row| row.map(|x| self.dag.constant(k(x)))),
            inertia_span: Some(mesh_span),
            com: com.map(|x| self.dag.constant(k(x))),
            position: at,
            orientation,
            orientation_span,
            points,
            flexible: Some(Box::new(hir::Flexible {
                mesh,
                spec,
                basis,
                damping,
                stiffening,
                mesh_span,
                modes_span,
                initial,
                rate,
                symmetry,
            })),
        })
    }

    /// Start values of the modal coordinates (`initial`, dimensionless) or their rates (`rate`,
    /// 1/s): one per mode, a number or a list; they may use parameters, not the motion.
    fn modal_start(&mut self, props: &Props<'a>, key: &str, dim: Dim, modes: usize, cx: &Cx) -> R<Option<(Vec<NodeId>, Span)>> {
        let Some((k, e)) = props.get(key) else { return Ok(None) };
        let v = self.eval(e, cx)?;
        let nodes = match &v {
            Value::Num(n, d) if d.compatible(dim) => vec![*n],
            Value::Vector(n, d) if d.compatible(dim) => n.clone(),
            Value::Num(_, d) | Value::Vector(_, d) => return Err(self.dim_error(dim, *d, e.span, Some(k.span))),
            _ => return Err(self.structure_error(e.span, format!("`{key}` is a list of one value per mode"), "here")),
        };
        if nodes.len() != modes {
            return Err(self.error(
                Diagnostic::error(Code::LengthMismatch, format!("{} start values for {modes} modes", nodes.len()))
                    .at(e.span, "one value per mode")
                    .hint("the modes are numbered as in the results (`NAME.eta1`, …) and `mbdc modes`; give 0 for the others"),
            ));
        }
        self.expect_static(&nodes, e.span, "a modal start value")?;
        Ok(Some((nodes, e.span)))
    }

    /// The reference position and orientation of a flexible body's frame (and where the
    /// orientation is written).
    fn flexible_frame(&mut self, planar: bool, props: &Props<'a>, cx: &Cx) -> R<(Vec3, Mat3, Option<Span>)> {
        let at = match props.get("at") {
            Some((k, e)) => {
                let v = self.eval(e, cx)?;
                let p = self.expect_vec3(v, Dim::LENGTH, e.span, Some(k.span))?;
                self.expect_static(&p, e.span, "the position of a body")?;
                p
            }
            None => [Dag::ZERO; 3],
        };
        let (orientation, orientation_span) = match props.get("orientation") {
            Some((k, e)) => {
                let v = self.eval(e, cx)?;
                let r = self.rotation_value(v, planar, e.span, k.span)?;
                self.expect_static(&r.iter().flatten().copied().collect::<Vec<_>>(), e.span, "the orientation of a body")?;
                (r, Some(e.span))
            }
            None => (identity(), None),
        };
        Ok((at, orientation, orientation_span))
    }

    /// The points of a flexible body: mesh nodes, each with its lumped mass and inertia.
    fn node_points(&mut self, m: usize, stmts: &'a [Stmt], planar: bool, mesh: &mut Mesh, cx: &Cx) -> R<NodePoints> {
        let mut points = Vec::new();
        let mut mirrored = Vec::new();
        let mut failed = false;
        for s in stmts {
            let StmtKind::Point { name, value, body } = &s.kind else {
                if !matches!(s.kind, StmtKind::Property { .. } | StmtKind::If { .. }) {
                    self.error(
                        Diagnostic::error(Code::NotAllowedHere, "only properties and `point` declarations belong in a body block")
                            .at(s.span, "not allowed in a body"),
                    );
                    failed = true;
                }
                continue;
            };
            let Ok(pname) = self.point_name(m, name, cx) else {
                failed = true;
                continue;
            };
            if ["com", "origin"].contains(&pname.as_str()) || points.iter().any(|p: &hir::NamedPoint| p.name == pname) {
                self.error(
                    Diagnostic::error(Code::DuplicateName, format!("point `{pname}` is declared twice or reserved")).at(name.span, "here"),
                );
                failed = true;
                continue;
            }
            let mut v = self.eval(value, cx)?;
            if let Some(("mirror", f)) = record_kind(&v) {
                // A node of the other side: the node of the half here, moved to its mirror when
                // the full structure is built (`place_mirrored_points`).
                if body.is_some() {
                    self.error(
                        Diagnostic::error(Code::AsymmetricPlanePart, "a mirror node carries no mass of its own")
                            .at(value.span, "a node of the other side")
                            .hint("put the mass on the node of the half: it is mirrored with the rest of the half"),
                    );
                    failed = true;
                    continue;
                }
                mirrored.push((points.len(), value.span));
                v = field(f, "node").cloned().unwrap_or(Value::Bool(Dag::ZERO));
            }
            let node = match record_kind(&v) {
                Some(("node", f)) => {
                    let k = field(f, "index").and_then(|x| self.consts(x)).map_or(0.0, |c| c[0]);
                    let Some(i) = mesh.node_index(k) else {
                        self.no_such_node(k, value.span, mesh);
                        failed = true;
                        continue;
                    };
                    i
                }
                _ => {
                    self.error(
                        Diagnostic::error(Code::TypeMismatch, "a point on a flexible body is one of its mesh nodes")
                            .at(value.span, "not a node")
                            .hint("write `point tip = node(10)`; the nodes of `elements = n` are 0 … n"),
                    );
                    failed = true;
                    continue;
                }
            };
            if let Some(b) = body {
                let pp = self.props_in("a node point", &b.stmts, &[], &["mass", "inertia"], cx);
                let mut lm = Lumped { node, ..Lumped::default() };
                if let Some((k, e)) = pp.get("mass") {
                    let v = self.eval(e, cx)?;
                    let n = self.expect_scalar(v, Dim::MASS, e.span, Some(k.span))?;
                    lm.mass = self.expect_constant(&[n], e.span, "a lumped mass")?[0];
                    if lm.mass.is_nan() || lm.mass < 0.0 {
                        self.error(Diagnostic::error(Code::NonPositiveMass, "a lumped mass must not be negative").at(e.span, "here"));
                        failed = true;
                    }
                }
                if let Some((k, e)) = pp.get("inertia") {
                    let v = self.eval(e, cx)?;
                    let i = self.inertia_value(v, planar, e.span, k.span)?;
                    let c = self.expect_constant(&i.iter().flatten().copied().collect::<Vec<_>>(), e.span, "a lumped inertia")?;
                    lm.inertia = [[c[0], c[1], c[2]], [c[3], c[4], c[5]], [c[6], c[7], c[8]]];
                }
                mesh.lumped.push(lm);
            }
            let x = mesh.nodes[node];
            let offset = x.map(|c| self.dag.constant(c));
            points.push(hir::NamedPoint { name: pname, offset, span: name.span, node: Some(node) });
        }
        if failed {
            return Err(Reported);
        }
        Ok((points, mirrored))
    }

    /// The mode set (`modes = component(…)`) and the modal basis it reduces the mesh to, and
    /// where the set is written.
    #[allow(clippy::type_complexity)]
    fn mode_set(
        &mut self,
        decl: &Decl<'a>,
        props: &Props<'a>,
        mesh: &Mesh,
        half: Option<(Half, Span)>,
        mesh_span: Span,
        cx: &Cx,
    ) -> R<(ModalSpec, ModalBasis, Span, Option<Box<Symmetric>>)> {
        let Some((_, modes_e)) = props.get("modes") else {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, format!("flexible body `{}` has no `modes`", decl.name))
                    .at(decl.name_span, "needs a mode set")
                    .hint("add `modes = component(6, clamped = node(0))`"),
            ));
        };
        let modes_span = modes_e.span;
        let v = self.eval(modes_e, cx)?;
        let Some(("component", cf)) = record_kind(&v) else {
            return Err(self.structure_error(modes_span, "`modes` is a mode set", "expected `component(count, clamped = node(k))`"));
        };
        let cf = cf.to_vec();
        let count = field(&cf, "count").and_then(|x| self.consts(x)).map(|c| c[0] as usize);
        let cutoff = field(&cf, "cutoff").and_then(|x| self.consts(x)).map(|c| c[0]);
        let per_set = [field(&cf, "symmetric"), field(&cf, "antisymmetric")].map(|v| v.and_then(|x| self.consts(x)).map(|c| c[0] as usize));
        if count.is_none() && cutoff.is_none() && per_set.iter().all(Option::is_none) {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, "a mode set needs the number of modes or a `cutoff` frequency")
                    .at(modes_span, "e.g. `component(6, clamped = node(0))`"),
            ));
        }
        let clamped = match field(&cf, "clamped") {
            Some(v) => self.node_list(&v.clone(), modes_span, mesh, "`clamped`")?,
            None => Vec::new(),
        };
        let interface = match field(&cf, "interface") {
            Some(v) => self.node_list(&v.clone(), modes_span, mesh, "`interface`")?,
            None => Vec::new(),
        };
        let pinned = match field(&cf, "pinned") {
            Some(v) => self.node_list(&v.clone(), modes_span, mesh, "`pinned`")?,
            None => Vec::new(),
        };
        let spec = ModalSpec { count, cutoff, clamped, interface, pinned };
        if half.is_some() || per_set.iter().any(Option::is_some) {
            let (spec, basis, sym) = self.half_modes(mesh, half, spec, per_set, modes_span, mesh_span)?;
            return Ok((spec, basis, modes_span, Some(sym)));
        }
        let basis = match modal::reduce(mesh, &spec) {
            Ok(b) => b,
            Err(e) => {
                let too_many = matches!(e, ModalError::TooManyModes { .. });
                let (d, label) = modal_error(mesh, e);
                return Err(self.error(d.at(if too_many { modes_span } else { mesh_span }, label)));
            }
        };
        Ok((spec, basis, modes_span, None))
    }

    /// The modal damping ratio of every mode: one for all, one per mode, or Rayleigh's.
    fn modal_damping(&mut self, decl: &Decl<'a>, props: &Props<'a>, basis: &ModalBasis, cx: &Cx) -> R<Vec<f64>> {
        let nm = basis.frequencies.len();
        Ok(match props.get("damping") {
            None => {
                self.error(
                    Diagnostic::warning(Code::NoDamping, format!("flexible body `{}` has no structural damping", decl.name))
                        .at(decl.name_span, "undamped modes")
                        .hint("add `damping = 0.01` (1 % of critical on every mode), a list per mode, or `rayleigh(alpha = …, beta = …)`; `damping = 0` says undamped on purpose"),
                );
                vec![0.0; nm]
            }
            Some((_, e)) => {
                let v = self.eval(e, cx)?;
                match (&v, record_kind(&v)) {
                    (_, Some(("rayleigh", rf))) => {
                        let a = field(rf, "alpha").and_then(|x| self.consts(x)).map_or(0.0, |c| c[0]);
                        let b = field(rf, "beta").and_then(|x| self.consts(x)).map_or(0.0, |c| c[0]);
                        basis.frequencies.iter().map(|w| a / (2.0 * w) + b * w / 2.0).collect()
                    }
                    (Value::Num(..), _) | (Value::Vector(..), _) if v.dim().is_some_and(|d| d.is_dimensionless()) => {
                        let c = self.consts(&v).ok_or_else(|| self.structure_error(e.span, "damping ratios are constants", "here"))?;
                        let z = if c.len() == 1 && matches!(v, Value::Num(..)) { vec![c[0]; nm] } else { c };
                        if z.len() != nm {
                            return Err(self.error(
                                Diagnostic::error(Code::LengthMismatch, format!("{} damping ratios for {nm} modes", z.len()))
                                    .at(e.span, "one ratio per mode"),
                            ));
                        }
                        if z.iter().any(|x| x.is_nan() || *x < 0.0) {
                            return Err(self.error(
                                Diagnostic::error(Code::NegativeCoefficient, "damping ratios must not be negative").at(e.span, "here"),
                            ));
                        }
                        z
                    }
                    _ => {
                        return Err(self.structure_error(e.span, "`damping` is a ratio, a list of ratios or `rayleigh(…)`", "here"));
                    }
                }
            }
        })
    }
}

/// Rigid properties of the undeformed mesh, from its mass matrix: Rᵀ M R over the rigid-body
/// fields gives the mass, first moment and inertia about the frame origin; returns the mass,
/// the centre of mass and the inertia about it.
fn rigid_properties(mesh: &Mesh, planar: bool) -> (f64, [f64; 3], [[f64; 3]; 3]) {
    let (_, mt) = mesh.assemble();
    let r = mesh.rigid_modes();
    let rr = |a: usize, b: usize| mt.iter().map(|&(i, j, v)| r[a][i] * v * r[b][j]).sum::<f64>();
    let mass = rr(0, 0);
    let (com, inertia) = if planar {
        // (t_x, r_z) = −m c_y, (t_y, r_z) = m c_x.
        let c = [rr(1, 2) / mass, -rr(0, 2) / mass];
        let jo = rr(2, 2);
        let jc = jo - mass * (c[0] * c[0] + c[1] * c[1]);
        ([c[0], c[1], 0.0], [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, jc]])
    } else {
        // (t_a, r_b) = (e_b × m c)_a.
        let s = [rr(1, 5), rr(2, 3), rr(0, 4)];
        let c = s.map(|x| x / mass);
        let mut j = [[0.0; 3]; 3];
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        for a in 0..3 {
            for b in 0..3 {
                j[a][b] = rr(3 + a, 3 + b) - mass * ((if a == b { cc } else { 0.0 }) - c[a] * c[b]);
            }
        }
        (c, j)
    };
    (mass, com, inertia)
}

/// The direction the section's z axis of an element along `x` (unit) is laid out from: the
/// mesh's `normal`, except for an element along it, where the body's x axis (or y) is taken.
pub(super) fn section_normal(x: [f64; 3], normal: [f64; 3], planar: bool) -> [f64; 3] {
    if planar {
        [0.0, 0.0, 1.0]
    } else if (x[0] * normal[0] + x[1] * normal[1] + x[2] * normal[2]).abs() > 1.0 - 1e-9 {
        // Along the normal: take the body x axis (or y) as the section's z.
        if x[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        }
    } else {
        normal
    }
}

/// The sections of a mesh: a uniform section and its (elastic, mass) offsets, or a table of
/// distributed properties.
struct Sections {
    uniform: Option<SectionProps>,
    uniform_offsets: ([f64; 2], [f64; 2]),
    table: Option<Distributed>,
}

/// The points of a flexible body, and those written `mirror(node(k))` (index into the
/// points, where written): they stand on node k until the full structure is built.
type NodePoints = (Vec<hir::NamedPoint>, Vec<(usize, Span)>);

/// An element's section properties, structural twist \[rad\], and elastic and mass offsets \[m\].
type ElementSection = (SectionProps, f64, [f64; 2], [f64; 2]);

//! `mesh { … }`: a finite-element mesh written in the language. Its block declares named
//! nodes (`node a = [0, 0, 3] m`, `node n[i] = …` in a `for`), elements on them by
//! connectivity (`beam3d`, `rod`, `shell`, `spring`, `mass`, `rigid`), single-point
//! constraints (`fix`) and named node sets (`set tip = [n[3], c]`), and is elaborated into
//! the same [`Mesh`] a bulk-data deck gives (`fem::nastran::convert`): beams with their
//! element axes and SI section properties, rods, shells, scalar springs, lumped masses,
//! RBE2-style rigid elements and SPCs. Everything downstream (assembly, constraints,
//! modes, regions, symmetry) is the deck's path.
//!
//! A node's name is its number in the mesh (its index, in declaration order), so inside the
//! block and in the flexible body that uses the mesh `node(a)`, `clamped = node(a)` and
//! `node_set(tip)` name nodes as `node(3)` does. Names are declared before they are used.

use super::eval::{Args, CallArg, Cx, Elaborator, R};
use super::flexible::{field, record_kind};
use super::units::Dim;
use super::value::Value;
use crate::diag::{Code, Diagnostic};
use crate::fem::{element_axes, Dofs, Element, Lumped, Mesh, NodeSet, Rigid, Rod, Shell, ShellSection, Spring};
use crate::kinds::num::{cross, dot, normalize};
use crate::source::Span;
use crate::syntax::ast::{Arg, Block, Expr, ExprKind, Stmt, StmtKind};

/// A mesh written in the language, elaborated: the mesh and the names of its nodes and sets.
#[derive(Clone, Debug)]
pub struct LangMesh {
    pub mesh: Mesh,
    /// Node names by index (`a`, `n[3]`).
    pub node_names: Vec<String>,
}

impl LangMesh {
    /// The names a flexible body's properties see: every node as its number, every set as
    /// the list of its nodes' numbers.
    pub fn names(&self, el: &mut Elaborator) -> Vec<(String, Value)> {
        let mut out: Vec<(String, Value)> =
            self.node_names.iter().enumerate().map(|(i, n)| (n.clone(), Value::Num(el.dag.constant(i as f64), Dim::NONE))).collect();
        for s in &self.mesh.sets {
            out.push((s.name.clone(), Value::Vector(s.nodes.iter().map(|&i| el.dag.constant(i as f64)).collect(), Dim::NONE)));
        }
        out
    }
}

/// The element kinds of a mesh block and their parameters (positional first).
pub const ELEMENTS: &[(&str, &[&str])] = &[
    ("beam3d", &["a", "b", "section", "orient", "timoshenko"]),
    ("rod", &["a", "b", "material", "A", "J", "mass"]),
    ("shell", &["p", "q", "r", "s", "thickness", "material"]),
    ("spring", &["a", "b", "k", "dofs"]),
    ("mass", &["node", "m", "offset", "inertia"]),
    ("rigid", &["independent", "dependent", "dofs"]),
    ("fix", &["nodes", "dofs"]),
];

/// N·m/rad (the angle is not counted by `Dim::compatible`).
const ROTATIONAL_STIFFNESS: Dim = Dim::TORQUE;

/// The mesh being built.
struct Builder {
    mesh: Mesh,
    names: Vec<String>,
    spans: Vec<Span>,
    sets: Vec<(String, Span)>,
    /// Held components by node.
    spc: Vec<Dofs>,
    /// Names of nodes whose declaration failed (reported there, not again where used).
    failed: Vec<String>,
}

impl<'a> Elaborator<'a> {
    /// Elaborates `mesh { … }` into a [`LangMesh`] (kept in `lang_meshes`) and returns the
    /// record that stands for it: `{ kind = "mesh", id = k }`.
    pub(super) fn mesh_block(&mut self, block: &Block, span: Span, cx: &Cx) -> R<Value> {
        let mut b = Builder {
            mesh: Mesh { planar: false, ..Mesh::default() },
            names: Vec::new(),
            spans: Vec::new(),
            sets: Vec::new(),
            spc: Vec::new(),
            failed: Vec::new(),
        };
        let mut mcx = cx.clone();
        let ok = self.mesh_stmts(&block.stmts, &mut b, &mut mcx);
        if !ok {
            return Err(super::eval::Reported);
        }
        if b.mesh.nodes.is_empty() {
            return Err(self.error(
                Diagnostic::error(Code::ElementNodes, "the mesh has no nodes")
                    .at(span, "an empty mesh")
                    .hint("declare nodes `node a = [0, 0, 0] m` and elements on them `beam3d(a, b, section = …)`"),
            ));
        }
        let n = b.mesh.elements.len() + b.mesh.rods.len() + b.mesh.shells.len() + b.mesh.springs.len();
        if n == 0 {
            return Err(self.error(
                Diagnostic::error(Code::ElementNodes, "the mesh has no elements")
                    .at(span, "nodes only")
                    .hint("add elements on the nodes: `beam3d(a, b, section = …)`, `rod(…)`, `shell(…)`, `spring(…)`"),
            ));
        }
        let limit = self.limits.mesh_elements;
        if n as u64 > limit {
            return Err(self.over_limit(
                "mesh_elements",
                limit,
                format!("the mesh has {n} elements, more than the limit of {limit}"),
                span,
                "too many elements",
            ));
        }
        b.mesh.spc = b.spc.iter().enumerate().filter(|(_, d)| d.0 != 0).map(|(i, &d)| (i, d)).collect();
        let bad = b.mesh.shell_errors();
        if let Some((i, e)) = bad.first() {
            let nodes: Vec<&str> = b.mesh.shells[*i].nodes.iter().map(|&k| b.names[k].as_str()).collect();
            return Err(self.error(
                Diagnostic::error(Code::ElementNodes, format!("the shell on nodes {}: {e}", nodes.join(", ")))
                    .at(span, "in this mesh")
                    .hint("number a quadrilateral's nodes around it, keep it convex and nearly flat"),
            ));
        }
        b.mesh.names = b.names.clone();
        let id = self.lang_meshes.len();
        self.lang_meshes.push(LangMesh { mesh: b.mesh, node_names: b.names });
        let idv = self.dag.constant(id as f64);
        Ok(Value::Record(vec![("kind".into(), Value::Str("mesh".into())), ("id".into(), Value::Num(idv, Dim::NONE))]))
    }

    /// The statements of a mesh block (or of a `for` or `if` in it); false after an error.
    fn mesh_stmts(&mut self, stmts: &[Stmt], b: &mut Builder, cx: &mut Cx) -> bool {
        let mut ok = true;
        for s in stmts {
            if self.over_limit {
                return false;
            }
            ok &= self.mesh_stmt(s, b, cx).is_ok();
        }
        ok
    }

    fn mesh_stmt(&mut self, s: &Stmt, b: &mut Builder, cx: &mut Cx) -> R<()> {
        match &s.kind {
            StmtKind::Node { name, value } => {
                let full = match &name.index {
                    Some(ix) => format!("{}[{}]", name.ident.name, self.const_index(ix, cx)?),
                    None => name.ident.name.clone(),
                };
                if let Some(k) = b.names.iter().position(|n| *n == full) {
                    return Err(self.error(
                        Diagnostic::error(Code::DuplicateMeshNode, format!("node `{full}` is declared twice"))
                            .at(name.span, "declared again here")
                            .also(b.spans[k], "first declared here")
                            .hint("give every node of a mesh its own name (inside a `for`, index it: `node n[i] = …`)"),
                    ));
                }
                let x = self.eval(value, cx).and_then(|v| {
                    let p = self.expect_vec3(v, Dim::LENGTH, value.span, Some(name.span))?;
                    self.expect_constant(&p, value.span, "a node's position")
                });
                let Ok(x) = x else {
                    b.failed.push(full);
                    return Err(super::eval::Reported);
                };
                b.mesh.nodes.push([x[0], x[1], x[2]]);
                b.names.push(full.clone());
                b.spans.push(name.span);
                b.spc.push(Dofs(0));
                let n = self.dag.constant((b.mesh.nodes.len() - 1) as f64);
                cx.env.push((full, Value::Num(n, Dim::NONE)));
                Ok(())
            }
            StmtKind::MeshElement { kind, args, .. } => self.mesh_element(&kind.name, kind.span, args, s.span, b, cx),
            StmtKind::Set { name, value } => {
                if b.names.contains(&name.name) || b.sets.iter().any(|(n, _)| *n == name.name) {
                    return Err(self.error(
                        Diagnostic::error(Code::DuplicateName, format!("`{}` is already a node or a set of this mesh", name.name))
                            .at(name.span, "declared again here"),
                    ));
                }
                self.check_node_names(value, b, cx)?;
                let v = self.eval(value, cx)?;
                let nodes = self.node_values(&v, value.span, b)?;
                let idx = nodes.iter().map(|&i| self.dag.constant(i as f64)).collect();
                b.mesh.sets.push(NodeSet { name: name.name.clone(), nodes });
                b.sets.push((name.name.clone(), name.span));
                cx.env.push((name.name.clone(), Value::Vector(idx, Dim::NONE)));
                Ok(())
            }
            StmtKind::For { var, start, end, body } => {
                let (a, e) = (self.const_index(start, cx)?, self.const_index(end, cx)?);
                let count = (e.saturating_sub(a).max(0) as u64).saturating_mul(body.stmts.len().max(1) as u64);
                let limit = self.limits.loop_expansion;
                if self.loop_expansion.saturating_add(count) > limit {
                    return Err(self.over_limit(
                        "loop_expansion",
                        limit,
                        format!("the `for` loops of this compilation expand to more than {limit} statements"),
                        start.span.to(end.span),
                        "this loop passes the limit",
                    ));
                }
                self.loop_expansion += count;
                let mut ok = true;
                for i in a..e {
                    let depth = cx.env.len();
                    let n = self.dag.constant(i as f64);
                    cx.env.push((var.name.clone(), Value::Num(n, Dim::NONE)));
                    ok &= self.mesh_stmts(&body.stmts, b, cx);
                    // The loop variable goes out of scope; the names declared in the body stay.
                    cx.env.remove(depth);
                }
                if ok {
                    Ok(())
                } else {
                    Err(super::eval::Reported)
                }
            }
            StmtKind::If { cond, then, otherwise } => {
                let taken = self.static_condition(cond, cx)?;
                let block = if taken { Some(then) } else { otherwise.as_ref() };
                match block {
                    Some(blk) if !self.mesh_stmts(&blk.stmts, b, cx) => Err(super::eval::Reported),
                    _ => Ok(()),
                }
            }
            _ => Err(self.error(
                Diagnostic::error(Code::NotAllowedHere, "a mesh block holds nodes, elements, sets, `for` and `if`")
                    .at(s.span, "not allowed in a mesh")
                    .hint("write `node a = [x, y, z] m`, elements such as `beam3d(a, b, section = …)`, `fix(a)` and `set tip = [a, b]`"),
            )),
        }
    }

    /// Reports a node argument written as a name the mesh does not have (before it is
    /// evaluated, which would look it up among the model's names).
    fn check_node_names(&mut self, e: &Expr, b: &Builder, cx: &Cx) -> R<()> {
        match &e.kind {
            ExprKind::Path(segs) if segs.len() == 1 => {
                let name = &segs[0].name;
                if cx.env.iter().any(|(n, _)| n == name) {
                    return Ok(());
                }
                if b.failed.contains(name) {
                    return Err(super::eval::Reported);
                }
                let hint = crate::diag::did_you_mean(name, b.names.iter().chain(b.sets.iter().map(|s| &s.0)).map(String::as_str))
                    .map(|s| format!("did you mean `{s}`?"))
                    .unwrap_or_else(|| {
                        "declare it first: `node NAME = [x, y, z] m` (nodes are declared before the elements on them)".into()
                    });
                Err(self.error(
                    Diagnostic::error(Code::UnknownMeshNode, format!("the mesh has no node `{name}`"))
                        .at(e.span, "not a node of this mesh")
                        .hint(hint),
                ))
            }
            ExprKind::Index { base, .. } => match &base.kind {
                ExprKind::Path(segs) if segs.len() == 1 && !cx.env.iter().any(|(n, _)| *n == segs[0].name) => {
                    let prefix = format!("{}[", segs[0].name);
                    if cx.env.iter().any(|(n, _)| n.starts_with(&prefix)) {
                        Ok(())
                    } else {
                        Err(self.error(
                            Diagnostic::error(Code::UnknownMeshNode, format!("the mesh has no nodes `{}[…]`", segs[0].name))
                                .at(e.span, "not a node of this mesh")
                                .hint("declare indexed nodes in a loop first: `for i in 0..4 { node n[i] = … }`"),
                        ))
                    }
                }
                _ => Ok(()),
            },
            ExprKind::Vector { elems, .. } => elems.iter().try_for_each(|x| self.check_node_names(x, b, cx)),
            _ => Ok(()),
        }
    }

    /// Node indices of a value: one node number or a list of them.
    fn node_values(&mut self, v: &Value, span: Span, b: &Builder) -> R<Vec<usize>> {
        let list = match v {
            Value::Num(_, d) | Value::Vector(_, d) if d.is_dimensionless() => self.consts(v),
            _ => None,
        };
        let Some(list) = list else {
            return Err(self.error(
                Diagnostic::error(Code::UnknownMeshNode, "expected nodes of the mesh")
                    .at(span, format!("this is {}", v.describe()))
                    .hint("name nodes declared with `node NAME = …`, or list them: `[a, b, n[2]]`"),
            ));
        };
        let mut out = Vec::new();
        for k in list {
            if k < 0.0 || k.fract() != 0.0 || k as usize >= b.mesh.nodes.len() {
                return Err(self.error(
                    Diagnostic::error(Code::UnknownMeshNode, format!("the mesh has no node {}", crate::diag::num(k)))
                        .at(span, format!("its nodes are numbered 0 to {}", b.mesh.nodes.len().saturating_sub(1)))
                        .hint("name the node: `node a = …` then `a`"),
                ));
            }
            out.push(k as usize);
        }
        Ok(out)
    }

    /// One node argument.
    fn node_arg(&mut self, x: &CallArg, b: &Builder) -> R<usize> {
        let n = self.node_values(&x.value, x.span, b)?;
        match n[..] {
            [k] => Ok(k),
            _ => Err(self.error(Diagnostic::error(Code::UnknownMeshNode, "expected one node").at(x.span, "a list of nodes here"))),
        }
    }

    /// `dofs = "123"` (NASTRAN component digits), or `default`.
    fn dofs_arg(&mut self, a: &mut Args, default: Dofs) -> R<Dofs> {
        let Some(x) = a.take("dofs", 99) else { return Ok(default) };
        let d = match &x.value {
            Value::Str(s) if !s.is_empty() => Dofs::from_digits(s).filter(|d| d.0 != 0),
            _ => None,
        };
        d.ok_or_else(|| {
            self.error(
                Diagnostic::error(Code::BadMeshDofs, "`dofs` are a node's components as NASTRAN digits")
                    .at(x.span, "not digits 1 to 6")
                    .hint("1, 2, 3: translations along the body's x, y, z; 4, 5, 6: rotations about them; e.g. `dofs = \"123\"`"),
            )
        })
    }

    fn required(&mut self, a: &mut Args, name: &str, pos: usize, what: &str) -> R<CallArg> {
        let span = a.span;
        let f = a.fname.clone();
        a.take(name, pos).ok_or_else(|| {
            self.error(Diagnostic::error(Code::BadArguments, format!("`{f}` needs {what}")).at(span, format!("no `{name}`")))
        })
    }

    fn const_scalar(&mut self, x: &CallArg, dim: Dim, what: &str) -> R<f64> {
        let n = self.expect_scalar(x.value.clone(), dim, x.span, x.name.as_ref().map(|n| n.span))?;
        Ok(self.expect_constant(&[n], x.span, what)?[0])
    }

    fn positive_value(&mut self, v: f64, span: Span, what: &str) -> R<f64> {
        if v > 0.0 && v.is_finite() {
            return Ok(v);
        }
        Err(self.error(Diagnostic::error(Code::NonPositiveStructure, format!("{what} must be positive")).at(span, format!("this is {v}"))))
    }

    /// A material record's (E, G, ρ).
    fn material_of(&mut self, x: &CallArg) -> R<(f64, f64, f64)> {
        if let Some(("material", f)) = record_kind(&x.value) {
            let f = f.to_vec();
            let mut get = |k: &str| field(&f, k).and_then(|v| self.consts(v)).map(|c| c[0]);
            if let (Some(e), Some(g), Some(r)) = (get("E"), get("G"), get("rho")) {
                return Ok((e, g, r));
            }
        }
        Err(self.error(
            Diagnostic::error(Code::TypeMismatch, "`material` is a material")
                .at(x.span, "not a material")
                .hint("write `material(E = …, nu = …, rho = …)` or a `const` holding one"),
        ))
    }

    /// Distinct nodes at distinct points.
    fn distinct_nodes(&mut self, nodes: &[usize], b: &Builder, span: Span, what: &str) -> R<()> {
        for i in 0..nodes.len() {
            for j in 0..i {
                let (p, q) = (b.mesh.nodes[nodes[i]], b.mesh.nodes[nodes[j]]);
                let same = nodes[i] == nodes[j];
                if same || (0..3).all(|c| p[c] == q[c]) {
                    let (ni, nj) = (&b.names[nodes[i]], &b.names[nodes[j]]);
                    let msg = if same {
                        format!("{what} joins node `{ni}` to itself")
                    } else {
                        format!("{what}: nodes `{nj}` and `{ni}` are at the same point")
                    };
                    return Err(self.error(
                        Diagnostic::error(Code::ElementNodes, msg)
                            .at(span, "here")
                            .also(b.spans[nodes[i]], "this node")
                            .hint("an element needs distinct nodes at distinct points; to tie two coincident nodes use `rigid(a, [b])` or `spring(a, b, …)`"),
                    ));
                }
            }
        }
        Ok(())
    }

    fn mesh_element(&mut self, kind: &str, kind_span: Span, args: &[Arg], span: Span, b: &mut Builder, cx: &Cx) -> R<()> {
        let Some(&(_, params)) = ELEMENTS.iter().find(|(k, _)| *k == kind) else {
            let hint = crate::diag::did_you_mean(kind, ELEMENTS.iter().map(|(k, _)| *k)).map(|s| format!("did you mean `{s}`?"));
            let kinds: Vec<&str> = ELEMENTS.iter().map(|(k, _)| *k).collect();
            return Err(self.error(
                Diagnostic::error(Code::UnknownMeshElement, format!("`{kind}` is not an element of a mesh"))
                    .at(kind_span, "unknown element")
                    .note(format!("elements: {}", kinds.join(", ")))
                    .maybe_hint(hint),
            ));
        };
        // Node names first, so that a misspelt one is reported as a node of the mesh: the
        // leading positional arguments and the named node parameters.
        let positional_nodes = match kind {
            "shell" => 4,
            "mass" | "fix" => 1,
            _ => 2,
        };
        let node_params = &params[..positional_nodes];
        let mut failed = false;
        for (i, a) in args.iter().enumerate() {
            let is_node = match &a.name {
                None => args[..i].iter().filter(|x| x.name.is_none()).count() < positional_nodes,
                Some(n) => node_params.contains(&n.name.as_str()),
            };
            if is_node {
                failed |= self.check_node_names(&a.value, b, cx).is_err();
            }
        }
        if failed {
            return Err(super::eval::Reported);
        }
        let mut vals = Vec::new();
        for a in args {
            let v = self.eval(&a.value, cx);
            if let Ok(v) = v {
                vals.push(CallArg { name: a.name.clone(), value: v, span: a.value.span });
            } else {
                failed = true;
            }
        }
        if failed {
            return Err(super::eval::Reported);
        }
        let mut a = Args::new(vals, kind.to_string(), span);
        match kind {
            "beam3d" => self.mesh_beam(&mut a, b)?,
            "rod" => self.mesh_rod(&mut a, b)?,
            "shell" => self.mesh_shell(&mut a, b)?,
            "spring" => self.mesh_spring(&mut a, b)?,
            "mass" => self.mesh_mass(&mut a, b)?,
            "rigid" => {
                let i = self.required(&mut a, "independent", 0, "the independent node")?;
                let d = self.required(&mut a, "dependent", 1, "the dependent nodes")?;
                let ni = self.node_arg(&i, b)?;
                let nd = self.node_values(&d.value, d.span, b)?;
                if let Some(&k) = nd.iter().find(|&&k| k == ni) {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::ElementNodes,
                            format!("node `{}` is both the independent and a dependent node", b.names[k]),
                        )
                        .at(d.span, "here"),
                    ));
                }
                let dofs = self.dofs_arg(&mut a, Dofs::ALL)?;
                b.mesh.rigid.push(Rigid { independent: ni, dependent: nd, dofs });
            }
            "fix" => {
                let n = self.required(&mut a, "nodes", 0, "the nodes to hold")?;
                let nodes = self.node_values(&n.value, n.span, b)?;
                let dofs = self.dofs_arg(&mut a, Dofs::ALL)?;
                for k in nodes {
                    b.spc[k].0 |= dofs.0;
                }
            }
            _ => unreachable!("listed in ELEMENTS"),
        }
        let params: Vec<String> = params.iter().map(|s| s.to_string()).collect();
        a.finish(self, &params)
    }

    /// `beam3d(a, b, section = S, orient = [vx, vy, vz], timoshenko = false)`: the section's y
    /// axis lies in the plane of the beam and `orient` (NASTRAN's CBAR v); without it the
    /// section's z axis is as close to the body's z as the beam allows, as in a polyline.
    fn mesh_beam(&mut self, a: &mut Args, b: &mut Builder) -> R<()> {
        let (xa, xb) = (self.required(a, "a", 0, "two nodes")?, self.required(a, "b", 1, "two nodes")?);
        let (na, nb) = (self.node_arg(&xa, b)?, self.node_arg(&xb, b)?);
        self.distinct_nodes(&[na, nb], b, a.span, "the beam")?;
        let timoshenko = match a.take("timoshenko", 99) {
            Some(CallArg { value: Value::Bool(n), .. }) => self.dag.as_const(n) == Some(1.0),
            Some(x) => return Err(self.structure_error(x.span, "`timoshenko` is `true` or `false`", "here")),
            None => false,
        };
        let s = self.required(a, "section", 99, "a `section`")?;
        let Some(("section", sf)) = record_kind(&s.value) else {
            return Err(self.structure_error(s.span, "`section` of a beam is a section", "expected `section(…)`"));
        };
        let sf = sf.to_vec();
        let props = self.section_props(&sf, s.span, false, timoshenko)?;
        let mut off = |k: &str| field(&sf, k).and_then(|v| self.consts(v)).map_or([0.0; 2], |c| [c[0], c[1]]);
        let (elastic_offset, mass_offset) = (off("elastic_offset"), off("mass_offset"));
        let d = [0, 1, 2].map(|c| b.mesh.nodes[nb][c] - b.mesh.nodes[na][c]);
        let x = normalize(d);
        let axes = match a.take("orient", 99) {
            Some(o) => {
                let v = self.expect_vec3(o.value.clone(), Dim::NONE, o.span, o.name.as_ref().map(|n| n.span))?;
                let v = self.expect_constant(&v, o.span, "a beam's orientation vector")?;
                let v = [v[0], v[1], v[2]];
                let vx = dot(&v, &x);
                let yv = [0, 1, 2].map(|k| v[k] - vx * x[k]);
                let ny = dot(&yv, &yv).sqrt();
                let nv = dot(&v, &v).sqrt();
                if nv.is_nan() || nv <= 0.0 || ny <= 1e-9 * nv {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::BeamOrientation,
                            format!(
                                "the beam from `{}` to `{}`: its orientation vector {}",
                                b.names[na],
                                b.names[nb],
                                if nv > 0.0 { "is along the beam" } else { "is zero" }
                            ),
                        )
                        .at(o.span, "this vector")
                        .also(a.span, "this beam")
                        .hint("`orient` gives the direction of the section's y axis (NASTRAN's v): any vector not along the beam"),
                    ));
                }
                let y = yv.map(|c| c / ny);
                [x, y, cross(&x, &y)]
            }
            None => element_axes(x, super::flexible::section_normal(x, [0.0, 0.0, 1.0], false), 0.0),
        };
        b.mesh.elements.push(Element { nodes: [na, nb], section: props, axes, region: None, elastic_offset, mass_offset });
        Ok(())
    }

    /// `rod(a, b, material = M, A = …, J = …)` or `rod(a, b, A = …, material = M, mass = …)`:
    /// axial (and torsional, with J) stiffness, mass ρA plus `mass` per length.
    fn mesh_rod(&mut self, a: &mut Args, b: &mut Builder) -> R<()> {
        let (xa, xb) = (self.required(a, "a", 0, "two nodes")?, self.required(a, "b", 1, "two nodes")?);
        let (na, nb) = (self.node_arg(&xa, b)?, self.node_arg(&xb, b)?);
        self.distinct_nodes(&[na, nb], b, a.span, "the rod")?;
        let m = self.required(a, "material", 99, "a `material`")?;
        let (e, g, rho) = self.material_of(&m)?;
        let ax = self.required(a, "A", 99, "the cross-section area `A`")?;
        let area = self.const_scalar(&ax, super::structure::AREA, "a rod's area")?;
        let area = self.positive_value(area, ax.span, "the rod's area")?;
        let j = match a.take("J", 99) {
            Some(x) => {
                let j = self.const_scalar(&x, super::structure::AREA_MOMENT, "a rod's torsion constant")?;
                if !(j >= 0.0 && j.is_finite()) {
                    return Err(self.error(
                        Diagnostic::error(Code::NonPositiveStructure, "the rod's torsion constant must not be negative")
                            .at(x.span, format!("this is {j}")),
                    ));
                }
                j
            }
            None => 0.0,
        };
        let nsm = match a.take("mass", 99) {
            Some(x) => self.const_scalar(&x, super::structure::LINE_MASS, "a rod's added mass per length")?.max(0.0),
            None => 0.0,
        };
        b.mesh.rods.push(Rod { nodes: [na, nb], ea: e * area, gj: g * j, mass: rho * area + nsm, region: None });
        Ok(())
    }

    /// `shell(p, q, r, s, thickness = …, material = M)`: a quadrilateral on four nodes
    /// numbered around it, a triangle on three.
    fn mesh_shell(&mut self, a: &mut Args, b: &mut Builder) -> R<()> {
        let mut nodes = Vec::new();
        for (i, k) in ["p", "q", "r", "s"].into_iter().enumerate() {
            if let Some(x) = a.take(k, i) {
                nodes.push(self.node_arg(&x, b)?);
            }
        }
        if nodes.len() < 3 {
            return Err(self.error(
                Diagnostic::error(Code::ElementNodes, format!("a shell has 3 or 4 nodes, this one {}", nodes.len()))
                    .at(a.span, "too few nodes")
                    .hint("`shell(p, q, r, s, …)` is a quadrilateral (nodes around it), `shell(p, q, r, …)` a triangle"),
            ));
        }
        self.distinct_nodes(&nodes, b, a.span, "the shell")?;
        let t = self.required(a, "thickness", 99, "a `thickness`")?;
        let h = self.const_scalar(&t, Dim::LENGTH, "a shell's thickness")?;
        let h = self.positive_value(h, t.span, "the shell's thickness")?;
        let m = self.required(a, "material", 99, "a `material`")?;
        let (e, g, rho) = self.material_of(&m)?;
        let nu = e / (2.0 * g) - 1.0;
        b.mesh.shells.push(Shell { nodes, section: ShellSection { thickness: h, e, nu, rho, nsm: 0.0 }, region: None });
        Ok(())
    }

    /// `spring(a, b, k = …, dofs = "1")` between the same component of two nodes, or
    /// `spring(a, k = …, dofs = "3")` from a node to the ground; N/m on translations, N·m/rad
    /// on rotations. Several digits: one spring per component.
    fn mesh_spring(&mut self, a: &mut Args, b: &mut Builder) -> R<()> {
        let xa = self.required(a, "a", 0, "a node")?;
        let na = self.node_arg(&xa, b)?;
        let nb = match a.take("b", 1) {
            Some(x) => Some(self.node_arg(&x, b)?),
            None => None,
        };
        if nb == Some(na) {
            return Err(self.error(
                Diagnostic::error(Code::ElementNodes, format!("the spring joins node `{}` to itself", b.names[na]))
                    .at(a.span, "here")
                    .hint("a spring to the ground has one node: `spring(a, k = …, dofs = \"3\")`"),
            ));
        }
        let dofs = self.dofs_arg(a, Dofs::TRANSLATIONS)?;
        let kx = self.required(a, "k", 2, "its stiffness `k`")?;
        let rot = dofs.iter().any(|c| c >= 3);
        let tr = dofs.iter().any(|c| c < 3);
        if rot && tr {
            return Err(self.error(
                Diagnostic::error(Code::BadMeshDofs, "a spring's components are all translations or all rotations")
                    .at(a.span, "mixed components")
                    .hint("write one spring for the translations (N/m) and one for the rotations (N·m/rad)"),
            ));
        }
        let k = self.const_scalar(&kx, if rot { ROTATIONAL_STIFFNESS } else { Dim::STIFFNESS }, "a spring's stiffness")?;
        let k = self.positive_value(k, kx.span, "the spring's stiffness")?;
        for c in dofs.iter() {
            b.mesh.springs.push(Spring { a: (na, c), b: nb.map(|n| (n, c)), k });
        }
        Ok(())
    }

    /// `mass(c, m = … kg, offset = [x, y, z] m, inertia = [Ixx, Iyy, Izz] kg*m^2)`: a lumped
    /// mass rigidly at an offset from its node (NASTRAN CONM2), inertia about its own centre.
    fn mesh_mass(&mut self, a: &mut Args, b: &mut Builder) -> R<()> {
        let x = self.required(a, "node", 0, "a node")?;
        let node = self.node_arg(&x, b)?;
        let mx = self.required(a, "m", 1, "the mass `m`")?;
        let mass = self.const_scalar(&mx, Dim::MASS, "a lumped mass")?;
        if !(mass >= 0.0 && mass.is_finite()) {
            return Err(self.error(
                Diagnostic::error(Code::NonPositiveMass, "a lumped mass must not be negative").at(mx.span, format!("this is {mass}")),
            ));
        }
        let offset = match a.take("offset", 99) {
            Some(o) => {
                let v = self.expect_vec3(o.value.clone(), Dim::LENGTH, o.span, o.name.as_ref().map(|n| n.span))?;
                let v = self.expect_constant(&v, o.span, "a mass's offset")?;
                [v[0], v[1], v[2]]
            }
            None => [0.0; 3],
        };
        let inertia = match a.take("inertia", 99) {
            Some(i) => {
                let key = i.name.as_ref().map_or(i.span, |n| n.span);
                let t = self.inertia_value(i.value.clone(), false, i.span, key)?;
                let c = self.expect_constant(&t.iter().flatten().copied().collect::<Vec<_>>(), i.span, "a lumped inertia")?;
                [[c[0], c[1], c[2]], [c[3], c[4], c[5]], [c[6], c[7], c[8]]]
            }
            None => [[0.0; 3]; 3],
        };
        b.mesh.lumped.push(Lumped { node, mass, inertia, offset });
        Ok(())
    }

    /// The mesh of a `mesh { … }` record, and the names of its nodes and sets.
    pub(super) fn lang_mesh(&mut self, fields: &[(String, Value)]) -> Option<LangMesh> {
        let id = field(fields, "id").and_then(|v| self.consts(v))?[0] as usize;
        self.lang_meshes.get(id).cloned()
    }
}

//! Built-in functions: mathematics, vectors and rotations, and the measurements outputs use.

use super::eval::{Args, CallArg, Cx, Elaborator, Reported, R};
use super::hir::{BodyRef, JointKind, Measure, PointRef, Space};
use super::units::Dim;
use super::value::{unify, Entity, Value};
use crate::diag::{Code, Diagnostic};
use crate::eqn::{BinOp, Dag, NodeId, UnOp};
use crate::kinds::sym::{cross3, rot_axis};
use crate::source::Span;

/// Names of the built-in functions.
pub const BUILTIN_FUNCTIONS: &[&str] = &[
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "atan2",
    "sqrt",
    "abs",
    "sign",
    "exp",
    "ln",
    "min",
    "max",
    "clamp",
    "norm",
    "dot",
    "cross",
    "diag",
    "transpose",
    "rotate_x",
    "rotate_y",
    "rotate_z",
    "rotate",
    "coordinate",
    "rate",
    "position",
    "velocity",
    "acceleration",
    "angular_velocity",
    "angular_acceleration",
    "planar_angle",
    "rotation_matrix",
    "quaternion",
    "euler_angles",
    "specific_force",
    "load_factor",
    "runway_height",
    "runway_height_rate",
    "kinetic_energy",
    "potential_energy",
    "energy",
    "linear_momentum",
    "angular_momentum",
    "reaction",
    "reaction_torque",
    "drive",
    "interpolate",
    "spline",
    "material",
    "section",
    "distributed",
    "csv_column",
    "beam2d",
    "beam3d",
    "nastran",
    "component",
    "node",
    "mirror",
    "plane",
    "node_set",
    "rayleigh",
    "modal_coordinate",
    "elastic_rotation",
    "section_force",
    "section_moment",
];

/// The `'static` spelling of a built-in function name.
pub fn builtin_name(name: &str) -> &'static str {
    BUILTIN_FUNCTIONS.iter().find(|n| **n == name).copied().unwrap_or("?")
}

impl Elaborator<'_> {
    pub fn call_builtin(&mut self, name: &'static str, args: Vec<CallArg>, cx: &Cx, span: Span, fspan: Span) -> R<Value> {
        let mut a = Args::new(args, name.to_string(), span);
        if let Some(r) = self.structural_builtin(name, &mut a, cx, span) {
            let v = r?;
            let params = super::structure::params(name).unwrap_or(&[]);
            a.finish(self, &params.iter().map(|s| s.to_string()).collect::<Vec<_>>())?;
            return Ok(v);
        }
        let v = self.builtin_body(name, &mut a, cx, span, fspan)?;
        let params = builtin_params(name);
        a.finish(self, &params.iter().map(|s| s.to_string()).collect::<Vec<_>>())?;
        Ok(v)
    }

    pub(super) fn need(&mut self, a: &mut Args, name: &str, pos: usize) -> R<CallArg> {
        match a.take(name, pos) {
            Some(x) => Ok(x),
            None => Err(self.error(
                Diagnostic::error(Code::BadArguments, format!("missing argument `{name}` of `{}`", a.fname))
                    .at(a.span, "in this call")
                    .note(format!("`{}` takes ({})", a.fname, builtin_params(builtin_name(&a.fname)).join(", "))),
            )),
        }
    }

    pub(super) fn num(&mut self, x: &CallArg, fname: &str) -> R<(NodeId, Dim)> {
        match &x.value {
            Value::Num(n, d) => Ok((*n, *d)),
            other => Err(self.error(
                Diagnostic::error(Code::TypeMismatch, format!("`{fname}` takes a number, found {}", other.describe()))
                    .at(x.span, "not a number"),
            )),
        }
    }

    fn dimensionless(&mut self, x: &CallArg, fname: &str) -> R<NodeId> {
        let (n, d) = self.num(x, fname)?;
        if !d.is_dimensionless() {
            return Err(self.error(
                Diagnostic::error(
                    Code::BadFunctionArgument,
                    format!("`{fname}` takes a dimensionless number or an angle, found {}", d.describe()),
                )
                .at(x.span, "has a unit")
                .hint("divide by a reference value to make it dimensionless"),
            ));
        }
        Ok(n)
    }

    fn vector(&mut self, x: &CallArg, fname: &str) -> R<(Vec<NodeId>, Dim)> {
        match &x.value {
            Value::Vector(e, d) => Ok((e.clone(), *d)),
            other => Err(self.error(
                Diagnostic::error(Code::TypeMismatch, format!("`{fname}` takes a vector, found {}", other.describe()))
                    .at(x.span, "not a vector"),
            )),
        }
    }

    pub(super) fn body_arg(&mut self, x: &CallArg, fname: &str) -> R<BodyRef> {
        match &x.value {
            Value::Entity(Entity::Body(b)) => Ok(*b),
            other => Err(self.error(
                Diagnostic::error(Code::WrongKind, format!("`{fname}` takes a body, found {}", other.describe())).at(x.span, "not a body"),
            )),
        }
    }

    pub(super) fn point_arg(&mut self, x: &CallArg, fname: &str) -> R<PointRef> {
        match &x.value {
            Value::Point(p) => Ok(*p),
            Value::Entity(Entity::Body(b)) => Ok(PointRef { body: *b, offset: [Dag::ZERO; 3] }),
            other => Err(self.error(
                Diagnostic::error(Code::WrongKind, format!("`{fname}` takes a point or a body, found {}", other.describe()))
                    .at(x.span, "not a point")
                    .hint("name a point such as `arm.tip`, `arm.com`, or a body (its origin)"),
            )),
        }
    }

    pub(super) fn relative_to(&mut self, a: &mut Args, fname: &str) -> R<BodyRef> {
        match a.take("relative_to", usize::MAX) {
            Some(x) => self.body_arg(&x, fname),
            None => Ok(BodyRef::Ground),
        }
    }

    /// A vector measurement: one placeholder per component (2 in planar models, 3 otherwise).
    pub(super) fn measure_vector(&mut self, cx: &Cx, span: Span, dim: Dim, planar_scalar: bool, make: impl Fn(u8) -> Measure) -> R<Value> {
        let Some(m) = cx.measure_model else {
            return Err(self.error(
                Diagnostic::error(Code::StateDependent, "measurements of the motion are only available in outputs")
                    .at(span, "measures the motion")
                    .hint("use it in `output NAME = …`"),
            ));
        };
        let planar = self.models[m].space == Space::Planar;
        if planar && planar_scalar {
            return Ok(Value::Num(self.measure_var(m, make(2)), dim));
        }
        let n = if planar { 2 } else { 3 };
        let comps = (0..n).map(|c| self.measure_var(m, make(c))).collect();
        Ok(Value::Vector(comps, dim))
    }

    fn builtin_body(&mut self, name: &'static str, a: &mut Args, cx: &Cx, span: Span, fspan: Span) -> R<Value> {
        let _ = fspan;
        match name {
            "sin" | "cos" | "tan" | "exp" | "ln" | "asin" | "acos" | "atan" | "atan2" | "sqrt" | "abs" | "sign" | "min" | "max"
            | "clamp" => self.math_builtin(name, a),
            "spline" | "interpolate" => self.table_builtin(name, a),
            "norm" | "dot" | "cross" => self.vector_builtin(name, a, span),
            "diag" | "transpose" | "rotate_x" | "rotate_y" | "rotate_z" | "rotate" => self.matrix_builtin(name, a),
            "modal_coordinate" | "elastic_rotation" | "section_force" | "section_moment" => self.flexible_measure(name, a, cx, span),
            "reaction" | "reaction_torque" | "drive" => self.joint_load_measure(name, a, cx, span),
            "planar_angle"
            | "rotation_matrix"
            | "quaternion"
            | "euler_angles"
            | "angular_acceleration"
            | "specific_force"
            | "load_factor"
            | "runway_height"
            | "runway_height_rate" => self.output_measure(name, a, cx, span),
            "kinetic_energy" | "potential_energy" if a.has_remaining() => self.output_measure(name, a, cx, span),
            _ => self.measure_builtin(name, a, cx, span),
        }
    }

    /// Elementary functions of numbers: trigonometry, roots, exponentials, min, max, clamp.
    fn math_builtin(&mut self, name: &'static str, a: &mut Args) -> R<Value> {
        match name {
            "sin" | "cos" | "tan" | "exp" | "ln" => {
                let x = self.need(a, "x", 0)?;
                let n = self.dimensionless(&x, name)?;
                let op = match name {
                    "sin" => UnOp::Sin,
                    "cos" => UnOp::Cos,
                    "tan" => UnOp::Tan,
                    "exp" => UnOp::Exp,
                    _ => UnOp::Ln,
                };
                if op == UnOp::Ln && self.dag.as_const(n).is_some_and(|v| v <= 0.0) {
                    return Err(
                        self.error(Diagnostic::error(Code::BadFunctionArgument, "`ln` of a number that is not positive").at(x.span, "≤ 0"))
                    );
                }
                Ok(Value::Num(self.dag.un(op, n), Dim::NONE))
            }
            "asin" | "acos" | "atan" => {
                let x = self.need(a, "x", 0)?;
                let n = self.dimensionless(&x, name)?;
                if name != "atan" && self.dag.as_const(n).is_some_and(|v| v.abs() > 1.0) {
                    return Err(self.error(
                        Diagnostic::error(Code::BadFunctionArgument, format!("`{name}` of a number outside [-1, 1]"))
                            .at(x.span, "out of range"),
                    ));
                }
                let op = match name {
                    "asin" => UnOp::Asin,
                    "acos" => UnOp::Acos,
                    _ => UnOp::Atan,
                };
                Ok(Value::Num(self.dag.un(op, n), Dim::ANGLE))
            }
            "atan2" => {
                let y = self.need(a, "y", 0)?;
                let x = self.need(a, "x", 1)?;
                let (yn, _) = self.num(&y, name)?;
                let (xn, _) = self.num(&x, name)?;
                if unify(&self.dag, &y.value, &x.value).is_none() {
                    return Err(self.dim_pair(name, &y, &x));
                }
                Ok(Value::Num(self.dag.bin(BinOp::Atan2, yn, xn), Dim::ANGLE))
            }
            "sqrt" => {
                let x = self.need(a, "x", 0)?;
                let (n, d) = self.num(&x, name)?;
                let Some(rd) = d.root(2) else {
                    return Err(self.error(
                        Diagnostic::error(Code::BadPower, format!("the square root of {} has fractional units", d.describe()))
                            .at(x.span, "odd powers in the unit"),
                    ));
                };
                if self.dag.as_const(n).is_some_and(|v| v < 0.0) {
                    return Err(
                        self.error(Diagnostic::error(Code::BadFunctionArgument, "square root of a negative number").at(x.span, "negative"))
                    );
                }
                Ok(Value::Num(self.dag.sqrt(n), rd))
            }
            "abs" | "sign" => {
                let x = self.need(a, "x", 0)?;
                let (n, d) = self.num(&x, name)?;
                if name == "abs" {
                    Ok(Value::Num(self.dag.un(UnOp::Abs, n), d))
                } else {
                    Ok(Value::Num(self.dag.un(UnOp::Sign, n), Dim::NONE))
                }
            }
            "min" | "max" => {
                let x = self.need(a, "a", 0)?;
                let y = self.need(a, "b", 1)?;
                let (xn, _) = self.num(&x, name)?;
                let (yn, _) = self.num(&y, name)?;
                let Some(d) = unify(&self.dag, &x.value, &y.value) else { return Err(self.dim_pair(name, &x, &y)) };
                let op = if name == "min" { BinOp::Min } else { BinOp::Max };
                Ok(Value::Num(self.dag.bin(op, xn, yn), d))
            }
            "clamp" => {
                let x = self.need(a, "x", 0)?;
                let lo = self.need(a, "lo", 1)?;
                let hi = self.need(a, "hi", 2)?;
                let (xn, _) = self.num(&x, name)?;
                let (ln, _) = self.num(&lo, name)?;
                let (hn, _) = self.num(&hi, name)?;
                let Some(d) = unify(&self.dag, &x.value, &lo.value) else { return Err(self.dim_pair(name, &x, &lo)) };
                if unify(&self.dag, &x.value, &hi.value).is_none() {
                    return Err(self.dim_pair(name, &x, &hi));
                }
                let m = self.dag.bin(BinOp::Max, xn, ln);
                Ok(Value::Num(self.dag.bin(BinOp::Min, m, hn), d))
            }
            _ => unreachable!("dispatched by `builtin_body`"),
        }
    }

    /// Functions of a table: `spline` and `interpolate`.
    fn table_builtin(&mut self, name: &'static str, a: &mut Args) -> R<Value> {
        match name {
            "spline" => {
                // The natural cubic spline through (xs, ys), linear beyond its ends (C² everywhere):
                // one table operation (`eqn::table`), O(log n) per evaluation.
                let (xn, xc, yv, yd, ys_span) = self.table_args(a, name, "a spline table")?;
                let yc = self.expect_constant(&yv, ys_span, "a spline table")?;
                let k = self.dag.table(std::sync::Arc::new(crate::eqn::PPoly::natural_spline(&xc, &yc)));
                Ok(Value::Num(self.dag.lookup(k, xn), yd))
            }
            "interpolate" => {
                // Piecewise-linear through the table (xs, ys), linear beyond its ends.
                let (xn, xc, yv, yd, ys_span) = self.table_args(a, name, "an interpolation table")?;
                self.expect_static(&yv, ys_span, "an interpolation table")?;
                // Segment k covers [x_k, x_{k+1}]; the first and last extend outwards.
                let n = xc.len();
                let seg = |el: &mut Self, k: usize| {
                    let x0 = el.dag.constant(xc[k]);
                    let slope_den = el.dag.constant(xc[k + 1] - xc[k]);
                    let dy = el.dag.sub(yv[k + 1], yv[k]);
                    let slope = el.dag.div(dy, slope_den);
                    let dx = el.dag.sub(xn, x0);
                    let t = el.dag.mul(slope, dx);
                    el.dag.add(yv[k], t)
                };
                let mut out = seg(self, n - 2);
                for k in (0..n - 2).rev() {
                    let xk1 = self.dag.constant(xc[k + 1]);
                    let below = self.dag.bin(BinOp::Lt, xn, xk1);
                    let here = seg(self, k);
                    out = self.dag.select(below, here, out);
                }
                Ok(Value::Num(out, yd))
            }
            _ => unreachable!("dispatched by `builtin_body`"),
        }
    }

    /// Vectors: the norm, and the dot and cross products.
    fn vector_builtin(&mut self, name: &'static str, a: &mut Args, span: Span) -> R<Value> {
        match name {
            "norm" => {
                let v = self.need(a, "v", 0)?;
                let (e, d) = self.vector(&v, name)?;
                let sq: Vec<NodeId> = e.iter().map(|n| self.dag.square(*n)).collect();
                let s = self.dag.sum(sq);
                Ok(Value::Num(self.dag.sqrt(s), d))
            }
            "dot" | "cross" => {
                let x = self.need(a, "a", 0)?;
                let y = self.need(a, "b", 1)?;
                let (u, du) = self.vector(&x, name)?;
                let (v, dv) = self.vector(&y, name)?;
                let d = du.times(dv).unwrap_or(Dim::NONE);
                if name == "dot" {
                    if u.len() != v.len() {
                        return Err(
                            self.error(Diagnostic::error(Code::LengthMismatch, "`dot` of vectors of different lengths").at(span, "here"))
                        );
                    }
                    let t: Vec<NodeId> = u.iter().zip(&v).map(|(p, q)| self.dag.mul(*p, *q)).collect();
                    return Ok(Value::Num(self.dag.sum(t), d));
                }
                let pad = |mut w: Vec<NodeId>| {
                    w.resize(3, Dag::ZERO);
                    w
                };
                if u.len() > 3 || v.len() > 3 || u.len() < 2 || v.len() < 2 {
                    return Err(self
                        .error(Diagnostic::error(Code::LengthMismatch, "`cross` takes 3-vectors (or planar 2-vectors)").at(span, "here")));
                }
                let (u, v) = (pad(u), pad(v));
                let c = cross3(&mut self.dag, &[u[0], u[1], u[2]], &[v[0], v[1], v[2]]);
                Ok(Value::Vector(c.to_vec(), d))
            }
            _ => unreachable!("dispatched by `builtin_body`"),
        }
    }

    /// Matrices: `diag`, `transpose` and rotations.
    fn matrix_builtin(&mut self, name: &'static str, a: &mut Args) -> R<Value> {
        match name {
            "diag" => {
                let first = self.need(a, "a", 0)?;
                let (elems, d) = match &first.value {
                    Value::Vector(e, d) => (e.clone(), *d),
                    Value::Num(..) => {
                        let b = self.need(a, "b", 1)?;
                        let c = self.need(a, "c", 2)?;
                        let mut elems = Vec::new();
                        let mut dim = None;
                        for x in [&first, &b, &c] {
                            let (n, _) = self.num(x, name)?;
                            elems.push(n);
                            if !super::value::is_bare_zero(&self.dag, &x.value) {
                                let xd = x.value.dim().unwrap();
                                match dim {
                                    None => dim = Some(xd),
                                    Some(d0) if !Dim::compatible(d0, xd) => return Err(self.dim_pair(name, &first, x)),
                                    _ => {}
                                }
                            }
                        }
                        (elems, dim.unwrap_or(Dim::NONE))
                    }
                    other => {
                        return Err(self.error(
                            Diagnostic::error(
                                Code::TypeMismatch,
                                format!("`diag` takes three numbers or a vector, found {}", other.describe()),
                            )
                            .at(first.span, "here"),
                        ));
                    }
                };
                let n = elems.len();
                let rows = (0..n).map(|i| (0..n).map(|j| if i == j { elems[i] } else { Dag::ZERO }).collect()).collect();
                Ok(Value::Matrix(rows, d))
            }
            "transpose" => {
                let x = self.need(a, "m", 0)?;
                let Value::Matrix(m, d) = &x.value else {
                    return Err(self.error(
                        Diagnostic::error(Code::TypeMismatch, format!("`transpose` takes a matrix, found {}", x.value.describe()))
                            .at(x.span, "here"),
                    ));
                };
                let rows = (0..m[0].len()).map(|j| m.iter().map(|r| r[j]).collect()).collect();
                Ok(Value::Matrix(rows, *d))
            }
            "rotate_x" | "rotate_y" | "rotate_z" => {
                let x = self.need(a, "angle", 0)?;
                let n = self.dimensionless(&x, name)?;
                let axis = match name {
                    "rotate_x" => [Dag::ONE, Dag::ZERO, Dag::ZERO],
                    "rotate_y" => [Dag::ZERO, Dag::ONE, Dag::ZERO],
                    _ => [Dag::ZERO, Dag::ZERO, Dag::ONE],
                };
                let r = rot_axis(&mut self.dag, axis, n);
                Ok(Value::Matrix(r.iter().map(|r| r.to_vec()).collect(), Dim::NONE))
            }
            "rotate" => {
                let ax = self.need(a, "axis", 0)?;
                let an = self.need(a, "angle", 1)?;
                let v = self.expect_vec3(ax.value.clone(), Dim::NONE, ax.span, None)?;
                let n = self.dimensionless(&an, name)?;
                let sq: Vec<NodeId> = v.iter().map(|x| self.dag.square(*x)).collect();
                let s = self.dag.sum(sq);
                let len = self.dag.sqrt(s);
                if self.dag.as_const(len) == Some(0.0) {
                    return Err(
                        self.error(Diagnostic::error(Code::ZeroAxis, "rotation about a zero-length axis").at(ax.span, "zero vector"))
                    );
                }
                let unit = v.map(|x| self.dag.div(x, len));
                let r = rot_axis(&mut self.dag, unit, n);
                Ok(Value::Matrix(r.iter().map(|r| r.to_vec()).collect(), Dim::NONE))
            }
            _ => unreachable!("dispatched by `builtin_body`"),
        }
    }

    /// Measurements of a flexible body: modal coordinates, elastic rotations, section loads.
    fn flexible_measure(&mut self, name: &'static str, a: &mut Args, cx: &Cx, span: Span) -> R<Value> {
        let Some(m) = cx.measure_model else {
            return Err(self.error(
                Diagnostic::error(Code::StateDependent, format!("`{name}` is only available in outputs")).at(span, "measures the motion"),
            ));
        };
        // The body must be flexible.
        let (x, body) = if name == "modal_coordinate" {
            let x = self.need(a, "body", 0)?;
            let b = self.body_arg(&x, name)?;
            (x, b)
        } else {
            let x = self.need(a, "point", 0)?;
            let p = self.point_arg(&x, name)?;
            (x, p.body)
        };
        let flex = match body {
            BodyRef::Body(b) => self.body(m, b)?.flexible.map(|f| (b, f.basis.shapes.len())),
            BodyRef::Ground => None,
        };
        let Some((b, nmodes)) = flex else {
            return Err(self.error(
                Diagnostic::error(Code::WrongKind, format!("`{name}` measures a flexible body"))
                    .at(x.span, "not on a flexible body")
                    .hint("flexible bodies are `body NAME: flexible { … }`"),
            ));
        };
        match name {
            "modal_coordinate" => {
                let k = self.need(a, "mode", 1)?;
                let kn = self.expect_scalar(k.value.clone(), Dim::NONE, k.span, None)?;
                let kv = self.expect_constant(&[kn], k.span, "a mode number")?[0];
                if kv < 1.0 || kv.fract() != 0.0 || kv as usize > nmodes {
                    return Err(self.error(
                        Diagnostic::error(Code::BadIndex, format!("the body has modes 1 to {nmodes}")).at(k.span, format!("mode {kv}")),
                    ));
                }
                Ok(Value::Num(self.measure_var(m, Measure::ModalCoordinate { body: b, mode: kv as u32 - 1 }), Dim::NONE))
            }
            "elastic_rotation" => {
                let point = self.point_arg(&x, name)?;
                self.measure_vector(cx, span, Dim::ANGLE, true, |comp| Measure::ElasticRotation { point, comp })
            }
            _ => {
                let point = self.point_arg(&x, name)?;
                // Section loads are those of the beam element at the node; rods and shells
                // have other internal loads (stresses), which this measure does not give.
                let beams = self.body(m, b)?.flexible.is_none_or(|f| f.mesh.rods.is_empty() && f.mesh.shells.is_empty());
                if !beams {
                    return Err(self.error(
                        Diagnostic::error(Code::WrongKind, format!("`{name}` measures the section loads of a beam mesh"))
                            .at(x.span, "on a mesh with rods or shells")
                            .hint("measure a point's motion instead (`position`, `elastic_rotation`), or model the member as beams"),
                    ));
                }
                let moment = name == "section_moment";
                let dim = if moment { Dim::TORQUE } else { Dim::FORCE };
                // Planar: the force has axial and shear components, the moment is the
                // bending moment about z.
                self.measure_vector(cx, span, dim, moment, |comp| Measure::SectionLoad { point, moment, comp })
            }
        }
    }

    /// The loads of a joint: its reaction force and torque, and its drive.
    fn joint_load_measure(&mut self, name: &'static str, a: &mut Args, cx: &Cx, span: Span) -> R<Value> {
        let j = self.need(a, "joint", 0)?;
        let Value::Entity(Entity::Joint(ji)) = j.value else {
            return Err(self.error(
                Diagnostic::error(Code::WrongKind, format!("`{name}` takes a joint, found {}", j.value.describe()))
                    .at(j.span, "not a joint"),
            ));
        };
        match name {
            "reaction" => {
                let frame = self.frame_arg(a, name, BodyRef::Ground)?;
                self.measure_vector(cx, span, Dim::FORCE, false, |comp| Measure::Reaction { joint: ji, frame, comp })
            }
            "reaction_torque" => {
                let frame = self.frame_arg(a, name, BodyRef::Ground)?;
                self.measure_vector(cx, span, Dim::TORQUE, true, |comp| Measure::ReactionTorque { joint: ji, frame, comp })
            }
            _ => {
                let Some(m) = cx.measure_model else {
                    return self.measure_value(Measure::Drive { joint: ji }, span, cx);
                };
                let hj = self.joint(m, ji)?;
                if hj.driven.is_none() {
                    return Err(self.error(
                        Diagnostic::error(Code::NoReaction, format!("joint `{}` is not driven", hj.name))
                            .at(j.span, "has no drive")
                            .also(hj.span, "declared here without `driven` or `speed`")
                            .hint("`drive(J)` is the force or torque of a drive; for the load a joint carries use `reaction(J)` and `reaction_torque(J)`"),
                    ));
                }
                let dim = if hj.kind == JointKind::Prismatic { Dim::FORCE } else { Dim::TORQUE };
                Ok(Value::Num(self.measure_var(m, Measure::Drive { joint: ji }), dim))
            }
        }
    }

    /// Measurements of the motion: joint states, point kinematics, energies and momenta.
    fn measure_builtin(&mut self, name: &'static str, a: &mut Args, cx: &Cx, span: Span) -> R<Value> {
        match name {
            "coordinate" | "rate" => {
                let j = self.need(a, "joint", 0)?;
                let Value::Entity(Entity::Joint(ji)) = j.value else {
                    return Err(self.error(
                        Diagnostic::error(Code::WrongKind, format!("`{name}` takes a joint, found {}", j.value.describe()))
                            .at(j.span, "not a joint"),
                    ));
                };
                let meas = if name == "rate" { Measure::Rate { joint: ji } } else { Measure::Coordinate { joint: ji } };
                self.measure_value(meas, span, cx)
            }
            "position" | "velocity" | "acceleration" => {
                let p = self.need(a, "point", 0)?;
                let point = self.point_arg(&p, name)?;
                let rel = self.relative_to(a, name)?;
                let dim = match name {
                    "position" => Dim::LENGTH,
                    "velocity" => Dim::VELOCITY,
                    _ => Dim::ACCELERATION,
                };
                self.measure_vector(cx, span, dim, false, |comp| match name {
                    "position" => Measure::Position { point, relative_to: rel, comp },
                    "velocity" => Measure::Velocity { point, relative_to: rel, comp },
                    _ => Measure::Acceleration { point, relative_to: rel, comp },
                })
            }
            "angular_velocity" => {
                let b = self.need(a, "body", 0)?;
                let body = self.body_arg(&b, name)?;
                let rel = self.relative_to(a, name)?;
                let frame = match a.take("frame", usize::MAX) {
                    Some(x) => self.body_arg(&x, name)?,
                    None => rel,
                };
                self.measure_vector(cx, span, Dim::ANGULAR_VELOCITY, true, |comp| Measure::AngularVelocity {
                    body,
                    relative_to: rel,
                    frame,
                    comp,
                })
            }
            "kinetic_energy" | "potential_energy" | "energy" => {
                let Some(m) = cx.measure_model else {
                    return Err(self.error(
                        Diagnostic::error(Code::StateDependent, "energies are only available in outputs").at(span, "measures the motion"),
                    ));
                };
                let k = self.measure_var(m, Measure::KineticEnergy);
                let p = self.measure_var(m, Measure::PotentialEnergy);
                let n = match name {
                    "kinetic_energy" => k,
                    "potential_energy" => p,
                    _ => self.dag.add(k, p),
                };
                Ok(Value::Num(n, Dim::ENERGY))
            }
            "linear_momentum" => self.measure_vector(cx, span, Dim::MOMENTUM, false, |comp| Measure::LinearMomentum { comp }),
            "angular_momentum" => self.measure_vector(cx, span, Dim::ANGULAR_MOMENTUM, true, |comp| Measure::AngularMomentum { comp }),
            _ => Err(Reported),
        }
    }

    /// The arguments `(x, xs, ys)` of a table function (`interpolate`, `spline`): x, the
    /// abscissae as constants (the dimension of x, strictly increasing, at least 2, as many as
    /// the values: E0307), the values with their dimension and span.
    #[allow(clippy::type_complexity)]
    fn table_args(&mut self, a: &mut Args, name: &str, what: &str) -> R<(NodeId, Vec<f64>, Vec<NodeId>, Dim, Span)> {
        let x = self.need(a, "x", 0)?;
        let xs = self.need(a, "xs", 1)?;
        let ys = self.need(a, "ys", 2)?;
        let (xn, xd) = self.num(&x, name)?;
        let (xv, xsd) = self.vector(&xs, name)?;
        let (yv, yd) = self.vector(&ys, name)?;
        if !xd.compatible(xsd) {
            return Err(self.dim_pair(name, &x, &xs));
        }
        let xc = self.expect_constant(&xv, xs.span, what)?;
        if xc.len() != yv.len() || xc.len() < 2 {
            return Err(self.error(
                Diagnostic::error(
                    Code::BadFunctionArgument,
                    format!("`{name}` needs two tables of the same length, at least 2 points (found {} and {})", xc.len(), yv.len()),
                )
                .at(ys.span, "values")
                .also(xs.span, "abscissae"),
            ));
        }
        if let Some(i) = (1..xc.len()).find(|&i| xc[i] <= xc[i - 1]) {
            return Err(self.error(
                Diagnostic::error(Code::BadFunctionArgument, format!("the abscissae of {what} must increase"))
                    .at(xs.span, format!("entry {} is not above entry {}", i + 1, i))
                    .hint("sort the table by its first column; repeated abscissae are not allowed"),
            ));
        }
        Ok((xn, xc, yv, yd, ys.span))
    }

    fn dim_pair(&mut self, fname: &str, x: &CallArg, y: &CallArg) -> Reported {
        let (dx, dy) = (x.value.dim().unwrap_or(Dim::NONE), y.value.dim().unwrap_or(Dim::NONE));
        self.error(
            Diagnostic::error(Code::DimensionMismatch, format!("the arguments of `{fname}` must have the same dimension"))
                .at(y.span, format!("this is {}", dy.describe()))
                .also(x.span, format!("this is {}", dx.describe())),
        )
    }
}

/// Parameter names of a builtin, for messages and argument matching.
fn builtin_params(name: &str) -> &'static [&'static str] {
    match name {
        "atan2" => &["y", "x"],
        "min" | "max" | "dot" | "cross" => &["a", "b"],
        "clamp" => &["x", "lo", "hi"],
        "interpolate" | "spline" => &["x", "xs", "ys"],
        "norm" => &["v"],
        "diag" => &["a", "b", "c"],
        "transpose" => &["m"],
        "rotate_x" | "rotate_y" | "rotate_z" => &["angle"],
        "rotate" => &["axis", "angle"],
        "coordinate" | "rate" | "drive" => &["joint"],
        "reaction" | "reaction_torque" => &["joint", "frame"],
        "planar_angle" | "rotation_matrix" | "quaternion" => &["body", "relative_to"],
        "euler_angles" => &["body", "sequence", "relative_to"],
        "angular_acceleration" => &["body", "relative_to", "frame"],
        "specific_force" | "load_factor" => &["point", "frame"],
        "runway_height" | "runway_height_rate" => &["point", "runway"],
        "position" | "velocity" | "acceleration" => &["point", "relative_to"],
        "angular_velocity" => &["body", "relative_to", "frame"],
        "modal_coordinate" => &["body", "mode"],
        "elastic_rotation" | "section_force" | "section_moment" => &["point"],
        "kinetic_energy" | "potential_energy" => &["body"],
        "energy" | "linear_momentum" | "angular_momentum" => &[],
        _ => &["x"],
    }
}

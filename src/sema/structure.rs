//! Structural data for flexible bodies: the built-in functions that describe materials,
//! sections, distributed properties, meshes and mode sets (`material`, `section`,
//! `distributed`, `csv_column`, `beam2d`, `beam3d`, `component`, `node`, `rayleigh`).
//!
//! They check dimensions and signs where the user wrote them (so a wrong unit points at the
//! argument) and return records of SI constants: finite-element data must be known when the
//! model is compiled, since the modal reduction runs then.

use super::eval::{Args, CallArg, Cx, Elaborator, R};
use super::units::Dim;
use super::value::Value;
use crate::diag::{Code, Diagnostic};
use crate::source::Span;

/// Dimensions of structural quantities.
pub const PRESSURE: Dim = Dim { length: -1, mass: 1, time: -2, ..Dim::NONE };
pub const DENSITY: Dim = Dim { length: -3, mass: 1, ..Dim::NONE };
pub const AREA: Dim = Dim { length: 2, ..Dim::NONE };
pub const AREA_MOMENT: Dim = Dim { length: 4, ..Dim::NONE };
/// N·m² (bending and torsional stiffness).
pub const FLEXURAL: Dim = Dim { length: 3, mass: 1, time: -2, ..Dim::NONE };
/// kg/m.
pub const LINE_MASS: Dim = Dim { length: -1, mass: 1, ..Dim::NONE };
/// kg·m (mass moment of inertia per length).
pub const LINE_INERTIA: Dim = Dim { length: 1, mass: 1, ..Dim::NONE };

/// Parameter names of the structural built-ins.
pub fn params(name: &str) -> Option<&'static [&'static str]> {
    Some(match name {
        "material" => &["E", "G", "nu", "rho"],
        "section" => &[
            "material",
            "A",
            "Iy",
            "Iz",
            "J",
            "Ay",
            "Az",
            "EA",
            "EIy",
            "EIz",
            "GJ",
            "GAy",
            "GAz",
            "mass",
            "inertia",
            "elastic_offset",
            "mass_offset",
        ],
        "distributed" => &[
            "span",
            "mass",
            "EI_flap",
            "EI_edge",
            "GJ",
            "EA",
            "twist",
            "inertia",
            "elastic_offset_y",
            "elastic_offset_z",
            "mass_offset_y",
            "mass_offset_z",
        ],
        "csv_column" => &["file", "column"],
        "beam2d" | "beam3d" => &["from", "to", "elements", "section", "span", "nodes", "normal", "timoshenko"],
        "component" => &["count", "clamped", "interface", "pinned", "cutoff", "symmetric", "antisymmetric"],
        "node" => &["index"],
        "mirror" => &["node"],
        "node_set" => &["set"],
        "plane" => &["x", "y", "z"],
        "nastran" => &["file", "length", "mass", "time", "spc"],
        "rayleigh" => &["alpha", "beta"],
        _ => return None,
    })
}

fn rec(kind: &str, fields: Vec<(&str, Value)>) -> Value {
    let mut v = vec![("kind".to_string(), Value::Str(kind.to_string()))];
    v.extend(fields.into_iter().map(|(k, x)| (k.to_string(), x)));
    Value::Record(v)
}

impl<'a> Elaborator<'a> {
    fn num_const(&mut self, v: f64, dim: Dim) -> Value {
        Value::Num(self.dag.constant(v), dim)
    }

    /// An optional constant scalar argument of dimension `dim`.
    fn const_arg(&mut self, a: &mut Args, name: &str, pos: usize, dim: Dim) -> R<Option<(f64, Span)>> {
        let Some(x) = a.take(name, pos) else { return Ok(None) };
        let n = self.expect_scalar(x.value, dim, x.span, x.name.as_ref().map(|n| n.span))?;
        let v = self.expect_constant(&[n], x.span, &format!("`{name}` of `{}`", a.fname))?[0];
        Ok(Some((v, x.span)))
    }

    /// An optional constant vector argument of dimension `dim`.
    fn const_vec_arg(&mut self, a: &mut Args, name: &str, pos: usize, dim: Dim) -> R<Option<(Vec<f64>, Span)>> {
        let Some(x) = a.take(name, pos) else { return Ok(None) };
        let (nodes, d) = match &x.value {
            Value::Vector(v, d) => (v.clone(), *d),
            other => {
                let got = other.describe();
                return Err(self.error(
                    Diagnostic::error(Code::TypeMismatch, format!("`{name}` of `{}` is a list of values", a.fname))
                        .at(x.span, format!("this is {got}")),
                ));
            }
        };
        if !d.compatible(dim) && !nodes.iter().all(|n| self.dag.as_const(*n) == Some(0.0)) {
            return Err(self.dim_error(dim, d, x.span, x.name.as_ref().map(|n| n.span)));
        }
        let v = self.expect_constant(&nodes, x.span, &format!("`{name}` of `{}`", a.fname))?;
        Ok(Some((v, x.span)))
    }

    /// A constant frequency in Hz (cycles per second) or an angular speed (rad/s, rpm), as ω
    /// \[rad/s\].
    pub fn angular_frequency(&mut self, x: &CallArg) -> R<(f64, Span)> {
        let (n, d) = match &x.value {
            Value::Num(n, d) => (*n, *d),
            other => {
                let got = other.describe();
                return Err(self.error(Diagnostic::error(Code::TypeMismatch, "expected a frequency").at(x.span, format!("this is {got}"))));
            }
        };
        // Angles are a dimension of their own here, so 1/s (Hz: cycles) and rad/s differ.
        let factor = if d == Dim::ANGULAR_VELOCITY {
            1.0
        } else if d == Dim::FREQUENCY {
            2.0 * std::f64::consts::PI
        } else {
            return Err(self.error(
                Diagnostic::error(Code::DimensionMismatch, "expected a frequency (Hz) or an angular speed (rad/s, rpm)")
                    .at(x.span, format!("this is {}", d.describe())),
            ));
        };
        let v = self.expect_constant(&[n], x.span, "a frequency")?[0];
        Ok((v * factor, x.span))
    }

    fn positive(&mut self, v: f64, span: Span, what: &str) -> R<()> {
        if v > 0.0 && v.is_finite() {
            Ok(())
        } else {
            Err(self.error(
                Diagnostic::error(Code::NonPositiveStructure, format!("{what} must be positive"))
                    .at(span, format!("this is {v}"))
                    .hint("stiffness, density and section properties of a beam are positive"),
            ))
        }
    }

    /// The structural built-ins; `None` when `name` is not one of them.
    pub fn structural_builtin(&mut self, name: &str, a: &mut Args, cx: &Cx, span: Span) -> Option<R<Value>> {
        Some(match name {
            "material" => self.material(a, span),
            "section" => self.section(a, span),
            "distributed" => self.distributed(a, span),
            "csv_column" => self.csv_column(a, cx, span),
            "beam2d" | "beam3d" => self.mesh_builtin(name, a),
            "nastran" => self.nastran_builtin(a, cx, span),
            "component" => self.component(a),
            "mirror" => (|| {
                let x = a.take("node", 0).ok_or_else(|| {
                    self.error(Diagnostic::error(Code::BadArguments, "`mirror` needs a node").at(span, "e.g. `mirror(node(12))`"))
                })?;
                if !matches!(&x.value, Value::Record(f) if f.iter().any(|(k, v)| k == "kind" && matches!(v, Value::Str(s) if s == "node")))
                {
                    return Err(self.error(
                        Diagnostic::error(Code::BadFunctionArgument, "`mirror` takes a node of the half: `mirror(node(k))`")
                            .at(x.span, "not a node"),
                    ));
                }
                Ok(rec("mirror", vec![("node", x.value)]))
            })(),
            "plane" => self.plane(a, span),
            "node_set" => (|| {
                let x = a.take("set", 0).ok_or_else(|| {
                    self.error(
                        Diagnostic::error(Code::BadArguments, "`node_set` needs a SET1 id or a list of nodes")
                            .at(span, "e.g. `node_set(10)` or `node_set([101, 102, 103])`"),
                    )
                })?;
                let v = match &x.value {
                    Value::Num(..) => "id",
                    Value::Vector(..) => "nodes",
                    other => {
                        let got = other.describe();
                        return Err(self.error(
                            Diagnostic::error(Code::BadFunctionArgument, "`node_set` takes a SET1 id or a list of node numbers")
                                .at(x.span, format!("this is {got}")),
                        ));
                    }
                };
                Ok(rec("node_set", vec![(v, x.value)]))
            })(),
            "node" => (|| {
                let x = a.take("index", 0).ok_or_else(|| {
                    self.error(Diagnostic::error(Code::BadArguments, "`node` needs the node's index").at(span, "e.g. `node(10)`"))
                })?;
                let k = self.node_index(&x)?;
                Ok(rec("node", vec![("index", self.num_const(k as f64, Dim::NONE))]))
            })(),
            "rayleigh" => (|| {
                let alpha = self.const_arg(a, "alpha", 0, Dim::FREQUENCY)?.map_or(0.0, |v| v.0);
                let beta = self.const_arg(a, "beta", 1, Dim::TIME)?.map_or(0.0, |v| v.0);
                if alpha < 0.0 || beta < 0.0 {
                    return Err(self.error(
                        Diagnostic::error(Code::NegativeCoefficient, "Rayleigh damping coefficients must not be negative").at(span, "here"),
                    ));
                }
                let (va, vb) = (self.num_const(alpha, Dim::FREQUENCY), self.num_const(beta, Dim::TIME));
                Ok(rec("rayleigh", vec![("alpha", va), ("beta", vb)]))
            })(),
            _ => return None,
        })
    }

    fn node_index(&mut self, x: &CallArg) -> R<usize> {
        let n = self.expect_scalar(x.value.clone(), Dim::NONE, x.span, None)?;
        let v = self.expect_constant(&[n], x.span, "a node index")?[0];
        if v < 0.0 || v.fract() != 0.0 {
            return Err(self.error(
                Diagnostic::error(Code::BadFunctionArgument, "a node index is a whole number from 0").at(x.span, format!("this is {v}")),
            ));
        }
        Ok(v as usize)
    }

    fn material(&mut self, a: &mut Args, span: Span) -> R<Value> {
        let e = self.const_arg(a, "E", 0, PRESSURE)?;
        let g = self.const_arg(a, "G", 99, PRESSURE)?;
        let nu = self.const_arg(a, "nu", 99, Dim::NONE)?;
        let rho = self.const_arg(a, "rho", 99, DENSITY)?;
        let Some((e, es)) = e else {
            return Err(
                self.error(Diagnostic::error(Code::BadArguments, "`material` needs Young's modulus `E`").at(span, "e.g. `E = 70 GPa`"))
            );
        };
        self.positive(e, es, "Young's modulus")?;
        let g = match (g, nu) {
            (Some((g, gs)), None) => {
                self.positive(g, gs, "the shear modulus")?;
                g
            }
            (None, Some((nu, ns))) => {
                if !(-1.0 < nu && nu < 0.5) {
                    return Err(self.error(
                        Diagnostic::error(Code::NonPositiveStructure, "Poisson's ratio must lie between −1 and 0.5")
                            .at(ns, format!("this is {nu}")),
                    ));
                }
                e / (2.0 * (1.0 + nu))
            }
            (Some((_, gs)), Some((_, ns))) => {
                return Err(self.error(
                    Diagnostic::error(Code::BadArguments, "give either the shear modulus `G` or Poisson's ratio `nu`, not both")
                        .at(gs, "`G`")
                        .also(ns, "`nu`"),
                ))
            }
            (None, None) => {
                return Err(self.error(
                    Diagnostic::error(Code::BadArguments, "`material` needs the shear modulus `G` or Poisson's ratio `nu`")
                        .at(span, "e.g. `nu = 0.33`"),
                ))
            }
        };
        let Some((rho, rs)) = rho else {
            return Err(self
                .error(Diagnostic::error(Code::BadArguments, "`material` needs the density `rho`").at(span, "e.g. `rho = 2700 kg/m^3`")));
        };
        self.positive(rho, rs, "the density")?;
        let (ve, vg, vr) = (self.num_const(e, PRESSURE), self.num_const(g, PRESSURE), self.num_const(rho, DENSITY));
        Ok(rec("material", vec![("E", ve), ("G", vg), ("rho", vr)]))
    }

    /// A material record's (E, G, ρ).
    fn material_values(&mut self, x: &CallArg) -> R<(f64, f64, f64)> {
        let get = |fields: &[(String, Value)], k: &str| {
            fields.iter().find(|(n, _)| n == k).and_then(|(_, v)| match v {
                Value::Num(n, _) => Some(*n),
                _ => None,
            })
        };
        if let Value::Record(f) = &x.value {
            if let (Some(e), Some(g), Some(r)) = (get(f, "E"), get(f, "G"), get(f, "rho")) {
                if let (Some(e), Some(g), Some(r)) = (self.dag.as_const(e), self.dag.as_const(g), self.dag.as_const(r)) {
                    return Ok((e, g, r));
                }
            }
        }
        Err(self.error(
            Diagnostic::error(Code::TypeMismatch, "`material` of a section is a material")
                .at(x.span, "not a material")
                .hint("write `material(E = …, nu = …, rho = …)` or a `const` holding one"),
        ))
    }

    /// The named constant arguments among `keys` that are given, each checked positive.
    fn positive_args(&mut self, a: &mut Args, keys: [(&'static str, Dim); 6]) -> R<std::collections::HashMap<&'static str, (f64, Span)>> {
        let mut given = std::collections::HashMap::new();
        for (k, d) in keys {
            if let Some((v, s)) = self.const_arg(a, k, 99, d)? {
                self.positive(v, s, &format!("`{k}`"))?;
                given.insert(k, (v, s));
            }
        }
        Ok(given)
    }

    fn section(&mut self, a: &mut Args, span: Span) -> R<Value> {
        let material = match a.take("material", 0) {
            Some(x) => Some(self.material_values(&x)?),
            None => None,
        };
        let mut out: Vec<(&str, f64, Dim)> = Vec::new();
        let props = [("A", AREA), ("Iy", AREA_MOMENT), ("Iz", AREA_MOMENT), ("J", AREA_MOMENT), ("Ay", AREA), ("Az", AREA)];
        let stiff = [("EA", Dim::FORCE), ("EIy", FLEXURAL), ("EIz", FLEXURAL), ("GJ", FLEXURAL), ("GAy", Dim::FORCE), ("GAz", Dim::FORCE)];
        let geo = self.positive_args(a, props)?;
        let direct = self.positive_args(a, stiff)?;
        let mass = self.const_arg(a, "mass", 99, LINE_MASS)?;
        let inertia = self.const_vec_arg(a, "inertia", 99, LINE_INERTIA)?;
        // Offsets of the elastic axis and the centre of mass from the reference line, in the
        // section's y, z axes.
        let mut offsets = Vec::new();
        for k in ["elastic_offset", "mass_offset"] {
            if let Some((v, s)) = self.const_vec_arg(a, k, 99, Dim::LENGTH)? {
                if v.len() != 2 {
                    return Err(self.error(
                        Diagnostic::error(Code::LengthMismatch, format!("`{k}` is [y, z] in the section's axes")).at(s, "two values"),
                    ));
                }
                offsets.push((k, v));
            }
        }
        match material {
            Some((e, g, rho)) => {
                if let Some((k, (_, s))) = direct.iter().next() {
                    return Err(self.error(
                        Diagnostic::error(
                            Code::BadArguments,
                            format!("`{k}` is computed from the material; give the geometry (A, Iy, Iz, J)"),
                        )
                        .at(*s, "not with `material`")
                        .hint("either `material` with A, Iy, Iz, J, Ay, Az, or EA, EIy, EIz, GJ, GAy, GAz with `mass`"),
                    ));
                }
                let Some(&(area, _)) = geo.get("A") else {
                    return Err(
                        self.error(Diagnostic::error(Code::BadArguments, "a section needs its area `A`").at(span, "e.g. `A = 4e-4 m^2`"))
                    );
                };
                let gv = |k: &str| geo.get(k).map_or(0.0, |v| v.0);
                out.push(("EA", e * area, Dim::FORCE));
                out.push(("EIy", e * gv("Iy"), FLEXURAL));
                out.push(("EIz", e * gv("Iz"), FLEXURAL));
                out.push(("GJ", g * gv("J"), FLEXURAL));
                out.push(("GAy", g * gv("Ay"), Dim::FORCE));
                out.push(("GAz", g * gv("Az"), Dim::FORCE));
                out.push(("mass", mass.map_or(rho * area, |m| m.0), LINE_MASS));
                let j = inertia.map(|v| v.0).unwrap_or_else(|| vec![rho * (gv("Iy") + gv("Iz")), rho * gv("Iy"), rho * gv("Iz")]);
                if j.len() != 3 {
                    return Err(self.error(
                        Diagnostic::error(Code::BadArguments, "`inertia` of a section is [about x, about y, about z] per length")
                            .at(span, "three values"),
                    ));
                }
                out.push(("Jx", j[0], LINE_INERTIA));
                out.push(("Jy", j[1], LINE_INERTIA));
                out.push(("Jz", j[2], LINE_INERTIA));
            }
            None => {
                if let Some((k, (_, s))) = geo.iter().next() {
                    return Err(self.error(
                        Diagnostic::error(Code::BadArguments, format!("`{k}` needs a `material` to turn it into a stiffness"))
                            .at(*s, "geometry without a material")
                            .hint("add `material = …`, or give EA, EIy, EIz, GJ and `mass` directly"),
                    ));
                }
                let Some((mv, _)) = mass else {
                    return Err(self.error(
                        Diagnostic::error(Code::BadArguments, "a section given by stiffnesses needs its `mass` per length")
                            .at(span, "e.g. `mass = 1.2 kg/m`"),
                    ));
                };
                self.positive(mv, span, "the mass per length")?;
                for k in ["EA", "EIy", "EIz", "GJ", "GAy", "GAz"] {
                    let d = if k.starts_with("EI") || k == "GJ" { FLEXURAL } else { Dim::FORCE };
                    out.push((k, direct.get(k).map_or(0.0, |v| v.0), d));
                }
                out.push(("mass", mv, LINE_MASS));
                let j = inertia.map(|v| v.0).unwrap_or_else(|| vec![0.0; 3]);
                out.push(("Jx", j.first().copied().unwrap_or(0.0), LINE_INERTIA));
                out.push(("Jy", j.get(1).copied().unwrap_or(0.0), LINE_INERTIA));
                out.push(("Jz", j.get(2).copied().unwrap_or(0.0), LINE_INERTIA));
            }
        }
        let mut fields: Vec<(&str, Value)> = out.into_iter().map(|(k, v, d)| (k, self.num_const(v, d))).collect();
        for (k, v) in offsets {
            fields.push((k, Value::Vector(v.iter().map(|x| self.dag.constant(*x)).collect(), Dim::LENGTH)));
        }
        Ok(rec("section", fields))
    }

    fn distributed(&mut self, a: &mut Args, span: Span) -> R<Value> {
        let Some((sp, sps)) = self.const_vec_arg(a, "span", 0, Dim::NONE)? else {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, "`distributed` needs the stations `span` (fractions of the beam length, 0 to 1)")
                    .at(span, "here"),
            ));
        };
        if sp.len() < 2 || sp[0] != 0.0 || *sp.last().unwrap() != 1.0 {
            return Err(self.error(
                Diagnostic::error(Code::SpanNotIncreasing, "the stations of a distributed table run from 0 to 1 (fractions of the length)")
                    .at(sps, format!("{} stations, from {} to {}", sp.len(), sp[0], sp.last().unwrap())),
            ));
        }
        if let Some(i) = (1..sp.len()).find(|&i| sp[i] <= sp[i - 1]) {
            return Err(self.error(
                Diagnostic::error(Code::SpanNotIncreasing, "the stations of a distributed table must increase")
                    .at(sps, format!("station {} ({}) is not above station {} ({})", i + 1, sp[i], i, sp[i - 1]))
                    .hint("sort the table by span; repeated stations are not allowed"),
            ));
        }
        let mut fields = vec![("span", Value::Vector(sp.iter().map(|v| self.dag.constant(*v)).collect(), Dim::NONE))];
        let cols = [
            ("mass", LINE_MASS, true),
            ("EI_flap", FLEXURAL, true),
            ("EI_edge", FLEXURAL, true),
            ("GJ", FLEXURAL, false),
            ("EA", Dim::FORCE, false),
            ("twist", Dim::ANGLE, false),
            ("inertia", LINE_INERTIA, false),
            ("elastic_offset_y", Dim::LENGTH, false),
            ("elastic_offset_z", Dim::LENGTH, false),
            ("mass_offset_y", Dim::LENGTH, false),
            ("mass_offset_z", Dim::LENGTH, false),
        ];
        for (k, d, required) in cols {
            match self.const_vec_arg(a, k, 99, d)? {
                Some((v, s)) => {
                    if v.len() != sp.len() {
                        return Err(self.error(
                            Diagnostic::error(Code::BadArguments, format!("`{k}` has {} values for {} stations", v.len(), sp.len()))
                                .at(s, "one value per station")
                                .also(sps, "the stations"),
                        ));
                    }
                    if !(k == "twist" || k == "inertia" || k.contains("offset")) {
                        if let Some(i) = v.iter().position(|x| !(*x > 0.0 && x.is_finite())) {
                            return Err(self.error(
                                Diagnostic::error(Code::NonPositiveStructure, format!("`{k}` must be positive at every station"))
                                    .at(s, format!("station {} is {}", i + 1, v[i])),
                            ));
                        }
                    }
                    fields.push((k, Value::Vector(v.iter().map(|x| self.dag.constant(*x)).collect(), d)));
                }
                None if required => {
                    return Err(self.error(Diagnostic::error(Code::BadArguments, format!("`distributed` needs `{k}`")).at(span, "here")));
                }
                None => {}
            }
        }
        Ok(rec("distributed", fields))
    }

    fn csv_column(&mut self, a: &mut Args, cx: &Cx, span: Span) -> R<Value> {
        let (Some(f), Some(c)) = (a.take("file", 0), a.take("column", 1)) else {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, "`csv_column` needs a file and a column name")
                    .at(span, "e.g. `csv_column(\"blade.csv\", \"BMassDen\")`"),
            ));
        };
        let (Value::Str(file), Value::Str(col)) = (&f.value, &c.value) else {
            return Err(
                self.error(Diagnostic::error(Code::TypeMismatch, "`csv_column` takes two strings").at(span, "file and column name"))
            );
        };
        let here = &self.sources.get(self.modules[cx.module].file).name;
        let path = std::path::Path::new(here).parent().unwrap_or(std::path::Path::new(".")).join(file);
        let text = match crate::source::read_input_file(&path).and_then(|b| String::from_utf8(b).map_err(std::io::Error::other)) {
            Ok(t) => t,
            Err(e) => {
                return Err(self.error(
                    Diagnostic::error(Code::FileNotFound, format!("cannot read `{}`: {e}", path.display())).at(f.span, "this file"),
                ))
            }
        };
        // `#` lines are comments; the first other line is the header.
        let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#'));
        let header: Vec<&str> = lines.next().unwrap_or("").split(',').map(str::trim).collect();
        let Some(k) = header.iter().position(|h| h == col) else {
            let hint = crate::diag::did_you_mean(col, header.iter().copied()).map(|s| format!("did you mean `{s}`?"));
            return Err(self.error(
                Diagnostic::error(Code::BadFunctionArgument, format!("`{}` has no column `{col}`", path.display()))
                    .at(c.span, "not a column")
                    .note(format!("columns: {}", header.join(", ")))
                    .maybe_hint(hint),
            ));
        };
        let mut values = Vec::new();
        for (i, l) in lines.enumerate() {
            let cell = l.split(',').nth(k).map(str::trim).unwrap_or("");
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => values.push(self.dag.constant(v)),
                _ => {
                    return Err(self.error(
                        Diagnostic::error(Code::BadFunctionArgument, format!("row {} of column `{col}` is not a number: `{cell}`", i + 1))
                            .at(f.span, format!("in {}", path.display())),
                    ))
                }
            }
        }
        Ok(Value::Vector(values, Dim::NONE))
    }

    /// `nastran("deck.bdf", length = 1 mm, mass = 1 t, time = 1 s, spc = 1)`: a mesh from a
    /// bulk-data deck (path relative to the model's file) in the consistent units given.
    fn nastran_builtin(&mut self, a: &mut Args, cx: &Cx, span: Span) -> R<Value> {
        let Some(f) = a.take("file", 0) else {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, "`nastran` needs the bulk-data file")
                    .at(span, "e.g. `nastran(\"wing.bdf\", length = 1 mm, mass = 1 t, time = 1 s)`"),
            ));
        };
        let Value::Str(file) = &f.value else {
            return Err(self.error(Diagnostic::error(Code::TypeMismatch, "the deck is a file name in quotes").at(f.span, "not a string")));
        };
        let here = &self.sources.get(self.modules[cx.module].file).name;
        let path = std::path::Path::new(here).parent().unwrap_or(std::path::Path::new(".")).join(file);
        let mut fields = vec![("file", Value::Str(path.display().to_string()))];
        let mut missing = Vec::new();
        for (k, dim) in [("length", Dim::LENGTH), ("mass", Dim::MASS), ("time", Dim::TIME)] {
            match self.const_arg(a, k, 99, dim)? {
                Some((v, _)) if v > 0.0 && v.is_finite() => fields.push((k, self.num_const(v, dim))),
                Some((v, s)) => {
                    return Err(self.error(
                        Diagnostic::error(Code::BadFunctionArgument, format!("the deck's unit of {k} must be positive"))
                            .at(s, format!("this is {v}")),
                    ))
                }
                None => missing.push(k),
            }
        }
        if !missing.is_empty() {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, format!("the deck's unit system is not given: no {}", missing.join(", ")))
                    .at(span, "NASTRAN data have no units")
                    .hint("give the deck's consistent units, e.g. `length = 1 mm, mass = 1 t, time = 1 s` (N, MPa) or `length = 1 m, mass = 1 kg, time = 1 s` (SI)"),
            ));
        }
        if let Some((n, s)) = self.const_arg(a, "spc", 99, Dim::NONE)? {
            if n < 1.0 || n.fract() != 0.0 {
                return Err(self.error(
                    Diagnostic::error(Code::BadFunctionArgument, "`spc` is the id of an SPC set, a whole number from 1")
                        .at(s, format!("this is {n}")),
                ));
            }
            fields.push(("spc", self.num_const(n, Dim::NONE)));
        }
        Ok(rec("nastran", fields))
    }

    fn mesh_builtin(&mut self, name: &str, a: &mut Args) -> R<Value> {
        let mut fields: Vec<(&str, Value)> = Vec::new();
        for k in ["from", "to", "nodes", "normal"] {
            if let Some(x) = a.take(
                k,
                match k {
                    "from" => 0,
                    "to" => 1,
                    _ => 99,
                },
            ) {
                fields.push((k, x.value));
            }
        }
        if let Some((n, s)) = self.const_arg(a, "elements", 2, Dim::NONE)? {
            if n < 1.0 || n.fract() != 0.0 {
                return Err(self.error(
                    Diagnostic::error(Code::BadFunctionArgument, "`elements` is a whole number, at least 1").at(s, format!("this is {n}")),
                ));
            }
            fields.push(("elements", self.num_const(n, Dim::NONE)));
        }
        for k in ["section", "span", "timoshenko"] {
            if let Some(x) = a.take(k, 99) {
                fields.push((k, x.value));
            }
        }
        Ok(rec(name, fields))
    }

    fn component(&mut self, a: &mut Args) -> R<Value> {
        let mut fields: Vec<(&str, Value)> = Vec::new();
        if let Some((n, s)) = self.const_arg(a, "count", 0, Dim::NONE)? {
            if n < 0.0 || n.fract() != 0.0 {
                return Err(self.error(
                    Diagnostic::error(Code::BadFunctionArgument, "the number of modes is a whole number").at(s, format!("this is {n}")),
                ));
            }
            fields.push(("count", self.num_const(n, Dim::NONE)));
        }
        if let Some(x) = a.take("cutoff", 99) {
            let (w, s) = self.angular_frequency(&x)?;
            self.positive(w, s, "the cutoff frequency")?;
            fields.push(("cutoff", self.num_const(w, Dim::ANGULAR_VELOCITY)));
        }
        for k in ["symmetric", "antisymmetric"] {
            if let Some((n, s)) = self.const_arg(a, k, 99, Dim::NONE)? {
                if n < 0.0 || n.fract() != 0.0 {
                    return Err(self.error(
                        Diagnostic::error(Code::BadFunctionArgument, format!("the number of {k} modes is a whole number"))
                            .at(s, format!("this is {n}")),
                    ));
                }
                fields.push((k, self.num_const(n, Dim::NONE)));
            }
        }
        for k in ["clamped", "interface", "pinned"] {
            if let Some(x) = a.take(k, 99) {
                fields.push((k, x.value));
            }
        }
        Ok(rec("component", fields))
    }

    /// `plane(y = 0 m)`: a plane of symmetry normal to a body axis, as a record of the axis
    /// (0, 1, 2) and its offset \[m\].
    fn plane(&mut self, a: &mut Args, span: Span) -> R<Value> {
        let mut found = Vec::new();
        for (i, k) in ["x", "y", "z"].into_iter().enumerate() {
            if let Some((v, _)) = self.const_arg(a, k, 99, Dim::LENGTH)? {
                found.push((i, v));
            }
        }
        let [(axis, offset)] = found[..] else {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, "a plane of symmetry is normal to one body axis")
                    .at(span, if found.is_empty() { "no axis given" } else { "more than one axis" })
                    .hint("write `plane(y = 0 m)` for the plane through the body origin normal to its y axis"),
            ));
        };
        let (ax, off) = (self.num_const(axis as f64, Dim::NONE), self.num_const(offset, Dim::LENGTH));
        Ok(rec("plane", vec![("axis", ax), ("offset", off)]))
    }
}

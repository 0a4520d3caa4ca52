//! `sweep NAME on ANALYSIS { grid = { … }, results = { … } }`: the design's cases, computed
//! and checked here (so `mbdc check` sees an empty range or a bad distribution), and the
//! quantities of the result table, resolved against the base analysis' model.

use crate::diag::{did_you_mean, Code, Diagnostic};
use crate::sema::eval::CallArg;
use crate::sema::eval::{Cx, Elaborator, Reported, R};
use crate::sema::hir::{self, AnalysisKind, SweepCase};
use crate::sema::units::Dim;
use crate::sema::value::Value;
use crate::source::Span;
use crate::sweep::design::{self, Dist};
use crate::syntax::ast::{self, ExprKind, StmtKind};

/// The properties of a sweep: one design, the results, and whether to keep histories.
const DESIGNS: &[&str] = &["grid", "list", "file", "latin_hypercube", "monte_carlo"];
const PROPERTIES: &[&str] = &["grid", "list", "file", "latin_hypercube", "monte_carlo", "results", "histories", "plot"];

/// The quantities a sweep's `results` may name, by the base analysis' kind.
pub(super) const SIM_RESULTS: &[&str] = &["max", "min", "time_of_max", "time_of_min", "final", "at"];

/// The most cases a design may make (a grid's product grows fast): a typo like
/// `linspace(…, 1000)` on four axes is caught before it runs for a week.
const MAX_CASES: usize = 10_000_000;

impl<'a> Elaborator<'a> {
    /// Elaborates a sweep and records it as an analysis on its base analysis' model.
    pub(super) fn elaborate_sweep(&mut self, module: usize, a: &'a ast::AnalysisDecl) {
        if self.analyses.iter().any(|x| x.name == a.name.name) {
            return;
        }
        let Ok((base, m)) = self.sweep_base(module, a) else { return };
        let saved = self.planar;
        self.planar = self.models[m].space == hir::Space::Planar;
        let r = self.sweep(m, module, a, base);
        self.planar = saved;
        if let Ok(s) = r {
            self.analyses.push(hir::Analysis { name: a.name.name.clone(), span: a.name.span, model: m, kind: AnalysisKind::Sweep(s) });
        }
    }

    /// The analysis a sweep runs (its index) and that analysis' model: E0222 unless it is a
    /// `simulate` or `equilibrium` analysis of the file.
    fn sweep_base(&mut self, module: usize, a: &'a ast::AnalysisDecl) -> R<(usize, usize)> {
        let span = a.model[0].span.to(a.model[a.model.len() - 1].span);
        let written: Vec<&str> = a.model.iter().map(|i| i.name.as_str()).collect();
        let written = written.join("::");
        if a.model_args.is_some() {
            return Err(self.error(
                Diagnostic::error(Code::SweepBase, "a sweep runs an analysis, which takes no arguments")
                    .at(span, "an analysis")
                    .hint("give the model's compile-time arguments in the analysis: `simulate drop on Aircraft(modes = 2) { … }`"),
            ));
        }
        if let Some(i) = self.analyses.iter().position(|x| x.name == written) {
            let x = &self.analyses[i];
            return match &x.kind {
                AnalysisKind::Simulate(_)
                | AnalysisKind::Equilibrium(_)
                | AnalysisKind::Modes(_)
                | AnalysisKind::Linearize(_)
                | AnalysisKind::Campbell(_) => Ok((i, x.model)),
                other => {
                    let kind = if matches!(other, AnalysisKind::Floquet(_)) { "floquet" } else { "sweep" };
                    Err(self.error(
                        Diagnostic::error(Code::SweepBase, format!("`{written}` is a `{kind}` analysis, which this version cannot sweep"))
                            .at(span, "not an analysis a sweep runs")
                            .also(x.span, "declared here")
                            .note("a sweep runs a `simulate`, `equilibrium`, `linearize`, `campbell` or `modes` analysis once per case"),
                    ))
                }
            };
        }
        // An analysis of that name that failed to elaborate has had its errors.
        let declared = self.modules[module].ast.items.iter().any(|it| matches!(it, ast::Item::Analysis(x) if x.name.name == written));
        if declared {
            return Err(Reported);
        }
        let names: Vec<String> =
            self.analyses.iter().filter(|x| !matches!(x.kind, AnalysisKind::Sweep(_))).map(|x| x.name.clone()).collect();
        let is_model = self.find_model(module, &a.model).is_some();
        let mut d = Diagnostic::error(Code::SweepBase, format!("no analysis named `{written}` to sweep")).at(span, "not an analysis");
        d = if is_model {
            d.note(format!("`{written}` is a model; a sweep runs an analysis of a model once per case")).hint(format!(
                "declare the run, then sweep it: `simulate drop on {written} {{ duration = 1 s }}` and `sweep {} on drop {{ … }}`",
                a.name.name
            ))
        } else {
            d.maybe_hint(did_you_mean(&written, names.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?")))
        };
        if !names.is_empty() {
            d = d.note(format!("analyses: {}", names.join(", ")));
        }
        Err(self.error(d))
    }

    fn sweep(&mut self, m: usize, module: usize, a: &'a ast::AnalysisDecl, base: usize) -> R<hir::Sweep> {
        let cx = Cx::model(module, m);
        let props = self.props("a sweep", &a.body.stmts, &[], PROPERTIES);
        let mut failed = false;
        for s in &a.body.stmts {
            if !matches!(s.kind, StmtKind::Property { .. }) {
                self.error(
                    Diagnostic::error(Code::NotAllowedHere, "a sweep holds properties: a design, `results` and `histories`")
                        .at(s.span, "not allowed in a sweep")
                        .hint("give fixed values with `set` in the analysis the sweep runs"),
                );
                failed = true;
            }
        }
        let given: Vec<(&ast::Ident, &ast::Expr)> = DESIGNS.iter().filter_map(|k| props.get(k)).collect();
        let (key, e) = match given.as_slice() {
            [one] => *one,
            [] => {
                return Err(self.error(
                    Diagnostic::error(Code::MissingProperty, "a sweep needs a design: which cases to run")
                        .at(a.name.span, "no design")
                        .note("designs: grid, list, file, latin_hypercube, monte_carlo")
                        .hint("e.g. `grid = { sink_rate = [2, 2.5, 3] m/s, mass = linspace(60000 kg, 70000 kg, 3) }`"),
                ))
            }
            [first, second, ..] => {
                return Err(self.error(
                    Diagnostic::error(Code::DuplicateProperty, "a sweep has one design")
                        .at(second.0.span, "a second design")
                        .also(first.0.span, "first design")
                        .hint("combine the parameters in one design, or declare a second sweep"),
                ))
            }
        };
        let design = DESIGNS.iter().copied().find(|d| *d == key.name).unwrap_or("grid");
        let cases = match design {
            "file" => self.case_file(m, module, e).map(|(p, c)| (p, Vec::new(), c)),
            "latin_hypercube" | "monte_carlo" => self.sampled(m, e, &cx, design == "latin_hypercube").map(|(p, c)| (p, Vec::new(), c)),
            _ => self.listed(m, e, &cx, design == "grid"),
        };
        let results = match props.get("results") {
            Some((_, r)) => self.sweep_results(m, r, &cx, base),
            None => Err(self.error(
                Diagnostic::error(Code::MissingProperty, "a sweep needs `results`: the quantities of each case's row")
                    .at(a.name.span, "no results")
                    .hint("e.g. `results = { peak = max(strut_force), t_peak = time_of_max(strut_force), rest = final(z) }`"),
            )),
        };
        let mut flag =
            |key: &str| match props.get(key) {
                None => Ok(false),
                Some((_, h)) => match &h.kind {
                    ExprKind::Bool(b) => Ok(*b),
                    _ => Err(self
                        .error(Diagnostic::error(Code::TypeMismatch, format!("`{key}` is `true` or `false`")).at(h.span, "not a boolean"))),
                },
            };
        let histories = flag("histories");
        let plot = flag("plot");
        if histories == Ok(true) && !matches!(self.analyses[base].kind, AnalysisKind::Simulate(_)) {
            self.error(
                Diagnostic::error(Code::SweepBase, "only a sweep of a simulation has time histories")
                    .at(props.get("histories").map_or(a.name.span, |p| p.0.span), "this analysis has none"),
            );
            failed = true;
        }
        let (Ok((params, swept_arguments, cases)), Ok(results), Ok(histories), Ok(plot), false) = (cases, results, histories, plot, failed)
        else {
            return Err(Reported);
        };
        self.eigen_design_check(m, base, &params, e)?;
        let variants =
            if swept_arguments.is_empty() { Vec::new() } else { self.sweep_variants(m, base, &params, &swept_arguments, &cases)? };
        let arguments = swept_arguments.into_iter().map(|a| a.argument).collect();
        let base_kind = Box::new(self.analyses[base].kind.clone());
        Ok(hir::Sweep { base, base_kind, params, design, cases, results, histories, plot, arguments, variants })
    }

    /// The parameter a design field names, and its dimension: E0309 for anything else (a
    /// compile-time argument of the model said to be one).
    pub(super) fn swept_param(&mut self, m: usize, name: &ast::Ident) -> R<(usize, Dim)> {
        if self.is_model_argument(m, &name.name) {
            let model = self.models[m].decl.name.name.clone();
            return Err(self.error(
                Diagnostic::error(Code::BadSetValue, format!("`{}` is a compile-time argument of model `{model}`, which only a `grid` or a `list` can vary", name.name))
                    .at(name.span, "compile-time argument")
                    .note("each value of a compile-time argument (a mesh size, a mode count) is a build of the model: a sweep takes the values listed, and builds the model once per distinct value")
                    .hint(format!("give its values in a `grid` or a `list`: `grid = {{ {} = [2, 4, 6] }}`", name.name)),
            ));
        }
        let ps = self.param_set_target(m, &name.name, name.span)?;
        let (dim, _) = self.param(m, ps)?;
        Ok((ps, dim))
    }

    /// The constant values (SI, of dimension `dim`) a grid or list gives a parameter: a
    /// vector, one number, or `linspace(first, last, count)`.
    fn sweep_values(&mut self, e: &ast::Expr, dim: Dim, key: Span, cx: &Cx) -> R<Vec<f64>> {
        if let ExprKind::Call { callee, args } = &e.kind {
            if matches!(&callee.kind, ExprKind::Path(p) if p.len() == 1 && p[0].name == "linspace") {
                let [a, b, n] = args.as_slice() else {
                    return Err(self.error(
                        Diagnostic::error(Code::BadArguments, "`linspace` takes the first value, the last value and the count")
                            .at(e.span, "e.g. `linspace(2 m/s, 3 m/s, 5)`"),
                    ));
                };
                let lo = self.constant_of(&a.value, dim, key, cx)?;
                let hi = self.constant_of(&b.value, dim, key, cx)?;
                let count = self.const_index(&n.value, cx)?;
                if count < 1 {
                    return Err(self.error(
                        Diagnostic::error(Code::EmptySweep, format!("`linspace` with {count} values gives no case"))
                            .at(n.value.span, "no values")
                            .hint("give at least one value (two for a range)"),
                    ));
                }
                return Ok(design::linspace(lo, hi, count as usize));
            }
        }
        if matches!(&e.kind, ExprKind::Vector { elems, .. } if elems.is_empty()) {
            return Err(self.error(
                Diagnostic::error(Code::EmptySweep, "an empty list of values gives no case")
                    .at(e.span, "no values")
                    .hint("give the values to run, e.g. `[2, 2.5, 3] m/s`"),
            ));
        }
        let v = self.eval(e, cx)?;
        let nodes = match v {
            Value::Vector(n, d) => {
                if !d.compatible(dim) && !n.is_empty() {
                    return Err(self.dim_error(dim, d, e.span, Some(key)));
                }
                n
            }
            other => vec![self.expect_scalar(other, dim, e.span, Some(key))?],
        };
        if nodes.is_empty() {
            return Err(self.error(
                Diagnostic::error(Code::EmptySweep, "an empty list of values gives no case")
                    .at(e.span, "no values")
                    .hint("give the values to run, e.g. `[2, 2.5, 3] m/s`"),
            ));
        }
        let values = self.expect_constant(&nodes, e.span, "a swept value")?;
        self.finite(&values, e.span)?;
        Ok(values)
    }

    /// A constant scalar of dimension `dim` (SI).
    fn constant_of(&mut self, e: &ast::Expr, dim: Dim, key: Span, cx: &Cx) -> R<f64> {
        let v = self.eval(e, cx)?;
        let n = self.expect_scalar(v, dim, e.span, Some(key))?;
        let x = self.expect_constant(&[n], e.span, "a swept value")?[0];
        self.finite(&[x], e.span)?;
        Ok(x)
    }

    fn finite(&mut self, values: &[f64], span: Span) -> R<()> {
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(self.error(Diagnostic::error(Code::NonFinite, format!("a swept value is {v}")).at(span, "not a finite number")));
        }
        Ok(())
    }

    /// The fields of a design's record (`{ name = …, … }`), or E0302.
    fn design_fields(&mut self, e: &'a ast::Expr, what: &str, example: &str) -> R<&'a [(ast::Ident, ast::Expr)]> {
        match &e.kind {
            ExprKind::Record(fields) if !fields.is_empty() => Ok(fields),
            ExprKind::Record(_) => Err(self.error(
                Diagnostic::error(Code::EmptySweep, format!("{what} names no parameter"))
                    .at(e.span, "no cases")
                    .hint(format!("e.g. `{example}`")),
            )),
            _ => Err(self.error(
                Diagnostic::error(Code::TypeMismatch, format!("{what} is a record of parameters: `{{ NAME = …, … }}`"))
                    .at(e.span, "not a record")
                    .hint(format!("e.g. `{example}`")),
            )),
        }
    }

    /// A `grid` (every combination, first parameter slowest) or a `list` (the i-th values of
    /// every parameter together).
    fn listed(&mut self, m: usize, e: &'a ast::Expr, cx: &Cx, grid: bool) -> R<(Vec<usize>, Vec<SweptArgument>, Vec<SweepCase>)> {
        let what = if grid { "a grid" } else { "a list" };
        let fields = self.design_fields(e, what, "grid = { k = [1, 2, 4] kN/m, m = linspace(1 kg, 2 kg, 3) }")?;
        let mut params = Vec::new();
        let mut axes: Vec<Vec<f64>> = Vec::new();
        // Each field's place: a parameter (its position in `params`) or an argument.
        let mut place: Vec<Result<usize, usize>> = Vec::new();
        let mut arguments: Vec<SweptArgument> = Vec::new();
        let mut arg_axes: Vec<Vec<f64>> = Vec::new();
        let mut failed = false;
        for (name, value) in fields {
            if self.is_model_argument(m, &name.name) {
                match self.argument_values(m, name, value, cx) {
                    Ok((a, v)) => {
                        if arguments.iter().any(|x| x.argument.name == name.name) {
                            self.error(
                                Diagnostic::error(Code::DuplicateProperty, format!("`{}` is swept twice", name.name))
                                    .at(name.span, "again here"),
                            );
                            failed = true;
                        }
                        place.push(Err(arguments.len()));
                        arguments.push(a);
                        arg_axes.push(v);
                    }
                    Err(_) => failed = true,
                }
                continue;
            }
            let r = self.swept_param(m, name).and_then(|(p, dim)| Ok((p, self.sweep_values(value, dim, name.span, cx)?)));
            match r {
                Ok((p, v)) => {
                    if params.contains(&p) {
                        self.error(
                            Diagnostic::error(Code::DuplicateProperty, format!("`{}` is swept twice", name.name))
                                .at(name.span, "again here"),
                        );
                        failed = true;
                    }
                    place.push(Ok(params.len()));
                    params.push(p);
                    axes.push(v);
                }
                Err(_) => failed = true,
            }
        }
        if failed {
            return Err(Reported);
        }
        // The design runs over the fields in their written order; each case's values are then
        // the parameters' followed by the arguments'.
        let written: Vec<Vec<f64>> = place
            .iter()
            .map(|p| match *p {
                Ok(i) => axes[i].clone(),
                Err(i) => arg_axes[i].clone(),
            })
            .collect();
        let order = |values: Vec<f64>| -> Vec<f64> {
            let mut out = vec![0.0; values.len()];
            let np = params.len();
            for (v, p) in values.into_iter().zip(&place) {
                match *p {
                    Ok(i) => out[i] = v,
                    Err(i) => out[np + i] = v,
                }
            }
            out
        };
        let axes = written;
        if grid {
            let total = axes.iter().try_fold(1usize, |n, a| n.checked_mul(a.len()).filter(|&n| n <= MAX_CASES));
            if total.is_none() {
                return Err(self.error(
                    Diagnostic::error(Code::SizeLimit, format!("the grid has more than {MAX_CASES} cases"))
                        .at(e.span, "too many combinations")
                        .hint("use fewer values per parameter, or a `latin_hypercube` of the space"),
                ));
            }
            let cases = design::grid(&axes)
                .into_iter()
                .map(|(idx, values)| SweepCase {
                    name: idx.iter().map(|i| (i + 1).to_string()).collect::<Vec<_>>().join("."),
                    values: order(values),
                })
                .collect();
            return Ok((params, arguments, cases));
        }
        let n = axes[0].len();
        if let Some(k) = axes.iter().position(|a| a.len() != n) {
            return Err(self.error(
                Diagnostic::error(
                    Code::LengthMismatch,
                    format!("a list gives every parameter the same number of values: {} and {}", n, axes[k].len()),
                )
                .at(fields[k].1.span, format!("{} values", axes[k].len()))
                .also(fields[0].1.span, format!("{n} values"))
                .hint("case i takes the i-th value of every parameter; for every combination write `grid`"),
            ));
        }
        let cases = (0..n).map(|i| SweepCase { name: (i + 1).to_string(), values: order(axes.iter().map(|a| a[i]).collect()) }).collect();
        Ok((params, arguments, cases))
    }

    /// A `latin_hypercube` or `monte_carlo` design: `samples`, `seed` and a distribution per
    /// parameter.
    fn sampled(&mut self, m: usize, e: &'a ast::Expr, cx: &Cx, lhs: bool) -> R<(Vec<usize>, Vec<SweepCase>)> {
        let what = if lhs { "a Latin hypercube" } else { "a Monte-Carlo design" };
        let fields = self.design_fields(e, what, "monte_carlo = { samples = 500, seed = 1, k = normal(2 kN/m, 0.1 kN/m) }")?;
        let (mut samples, mut seed) = (None, 0u64);
        let (mut params, mut dists) = (Vec::new(), Vec::new());
        let mut failed = false;
        for (name, value) in fields {
            match name.name.as_str() {
                "samples" => match self.const_index(value, cx) {
                    Ok(n) if n >= 1 && n as usize <= MAX_CASES => samples = Some(n as usize),
                    Ok(n) => {
                        self.error(
                            Diagnostic::error(Code::EmptySweep, format!("{what} of {n} samples"))
                                .at(value.span, if n < 1 { "no cases" } else { "too many cases" })
                                .hint(format!("give between 1 and {MAX_CASES} samples")),
                        );
                        failed = true;
                    }
                    Err(_) => failed = true,
                },
                "seed" => match self.const_index(value, cx) {
                    Ok(s) if s >= 0 => seed = s as u64,
                    Ok(_) => {
                        self.error(Diagnostic::error(Code::BadDistribution, "a seed is a whole number from 0").at(value.span, "negative"));
                        failed = true;
                    }
                    Err(_) => failed = true,
                },
                _ => match self.swept_param(m, name).and_then(|(p, dim)| Ok((p, self.distribution(value, dim, name.span, cx)?))) {
                    Ok((p, d)) => {
                        params.push(p);
                        dists.push(d);
                    }
                    Err(_) => failed = true,
                },
            }
        }
        if failed {
            return Err(Reported);
        }
        let Some(n) = samples else {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, format!("{what} needs `samples`: how many cases to draw"))
                    .at(e.span, "no sample count")
                    .hint("add `samples = 100`"),
            ));
        };
        if params.is_empty() {
            return Err(
                self.error(Diagnostic::error(Code::EmptySweep, format!("{what} names no parameter")).at(e.span, "nothing to sample"))
            );
        }
        let values = if lhs { design::latin_hypercube(&dists, n, seed) } else { design::monte_carlo(&dists, n, seed) };
        Ok((params, values.into_iter().enumerate().map(|(i, v)| SweepCase { name: (i + 1).to_string(), values: v }).collect()))
    }

    /// `uniform(lo, hi)`, `normal(mean, sd)` or `truncated_normal(mean, sd, lo, hi)` in the
    /// parameter's dimension; E0315 when it cannot be sampled.
    fn distribution(&mut self, e: &ast::Expr, dim: Dim, key: Span, cx: &Cx) -> R<Dist> {
        let example = "`uniform(lo, hi)`, `normal(mean, sd)` or `truncated_normal(mean, sd, lo, hi)`";
        let (name, args) = match &e.kind {
            ExprKind::Call { callee, args } => match &callee.kind {
                ExprKind::Path(p) if p.len() == 1 => (p[0].name.as_str(), args),
                _ => ("", args),
            },
            _ => ("", &Vec::new()),
        };
        let arity = match name {
            "uniform" | "normal" => 2,
            "truncated_normal" => 4,
            _ => {
                return Err(self.error(
                    Diagnostic::error(Code::BadDistribution, "a sampled parameter takes a distribution")
                        .at(e.span, "not a distribution")
                        .hint(format!("write {example}")),
                ))
            }
        };
        if args.len() != arity {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, format!("`{name}` takes {arity} values, found {}", args.len()))
                    .at(e.span, "wrong count")
                    .hint(format!("write {example}")),
            ));
        }
        let mut v = Vec::new();
        for a in args {
            v.push(self.constant_of(&a.value, dim, key, cx)?);
        }
        let d = match name {
            "uniform" => Dist::Uniform { lo: v[0], hi: v[1] },
            "normal" => Dist::Normal { mean: v[0], sd: v[1] },
            _ => Dist::TruncatedNormal { mean: v[0], sd: v[1], lo: v[2], hi: v[3] },
        };
        d.check().map_err(|msg| {
            self.error(
                Diagnostic::error(Code::BadDistribution, msg)
                    .at(e.span, "cannot be sampled")
                    .hint(format!("write {example} with a range and a spread that hold values")),
            )
        })?;
        Ok(d)
    }
}

/// A compile-time argument a design sweeps, and how its values are written to the model.
pub(super) struct SweptArgument {
    pub argument: hir::SweepArgument,
    /// A boolean (`true`/`false`, kept as 1 and 0) or a number of this dimension.
    boolean: bool,
    dim: Dim,
    span: Span,
}

impl<'a> Elaborator<'a> {
    /// Is `name` a compile-time argument of model `m` (`model Wing(modes = 4)`)?
    fn is_model_argument(&self, m: usize, name: &str) -> bool {
        self.models[m].decl.params.iter().any(|p| p.name.name == name)
    }

    /// The values a grid or list gives compile-time argument `name`: booleans for a boolean
    /// argument, constants of the default's dimension for a number; E0712 for another type.
    fn argument_values(&mut self, m: usize, name: &ast::Ident, value: &ast::Expr, cx: &Cx) -> R<(SweptArgument, Vec<f64>)> {
        let current = self.models[m].args.iter().find(|(n, _)| *n == name.name).map(|(_, v)| v.clone());
        let model = self.models[m].decl.name.name.clone();
        let literals: Vec<Option<bool>> = match &value.kind {
            ExprKind::Bool(b) => vec![Some(*b)],
            ExprKind::Vector { elems, .. } => elems.iter().map(|e| if let ExprKind::Bool(b) = e.kind { Some(b) } else { None }).collect(),
            _ => vec![None],
        };
        let any_bool = literals.iter().any(Option::is_some);
        let wrong = |el: &mut Self, what: &str, want: &str, example: &str| {
            el.error(
                Diagnostic::error(
                    Code::SweepArgumentType,
                    format!("argument `{}` of model `{model}` is {what}; these values are not", name.name),
                )
                .at(value.span, format!("not {want}"))
                .note("each value of a compile-time argument is a build of the model, with the value in place of the default")
                .hint(format!("give {want}: `{} = {example}`", name.name)),
            )
        };
        match current {
            Some(Value::Bool(_)) => {
                if literals.is_empty() || literals.iter().any(Option::is_none) {
                    return Err(wrong(self, "a boolean", "booleans", "[false, true]"));
                }
                let values = literals.into_iter().map(|b| if b == Some(true) { 1.0 } else { 0.0 }).collect();
                Ok((
                    SweptArgument {
                        argument: hir::SweepArgument { name: name.name.clone(), unit: String::new() },
                        boolean: true,
                        dim: Dim::NONE,
                        span: name.span,
                    },
                    values,
                ))
            }
            Some(Value::Num(_, dim)) => {
                if any_bool {
                    let example = if dim == Dim::NONE { "[2, 4, 6]".to_string() } else { format!("[1, 2] {}", dim.si_unit()) };
                    return Err(wrong(self, &dim.describe(), "numbers", &example));
                }
                let values = self.sweep_values(value, dim, name.span, cx)?;
                let unit = if dim == Dim::NONE { String::new() } else { dim.si_unit() };
                Ok((
                    SweptArgument { argument: hir::SweepArgument { name: name.name.clone(), unit }, boolean: false, dim, span: name.span },
                    values,
                ))
            }
            other => {
                let what = other.map_or("not known".to_string(), |v| v.describe());
                Err(self.error(
                    Diagnostic::error(
                        Code::SweepArgumentType,
                        format!("argument `{}` of model `{model}` is {what}, which a sweep cannot vary", name.name),
                    )
                    .at(name.span, "not a number or a boolean")
                    .note("a sweep varies compile-time arguments that are numbers (mesh sizes, mode counts) or booleans")
                    .hint(format!("declare one analysis per value: `simulate s2 on {model}({} = …)`", name.name)),
                ))
            }
        }
    }

    /// The model variants of a sweep over compile-time arguments: for each distinct set of
    /// the arguments' values (in the order the cases meet them) the model built with them —
    /// the base analysis' own arguments kept for the others — and the base analysis
    /// elaborated on it. Only a simulation's or a modes analysis' arguments are swept (E0222
    /// otherwise).
    fn sweep_variants(
        &mut self,
        m: usize,
        base: usize,
        params: &[usize],
        arguments: &[SweptArgument],
        cases: &[SweepCase],
    ) -> R<Vec<hir::SweepVariant>> {
        let base_name = self.analyses[base].name.clone();
        let base_span = self.analyses[base].span;
        let modes = matches!(self.analyses[base].kind, AnalysisKind::Modes(_));
        if !matches!(self.analyses[base].kind, AnalysisKind::Simulate(_)) && !modes {
            return Err(self.error(
                Diagnostic::error(
                    Code::SweepBase,
                    format!(
                        "`{base_name}` is not a simulation or a modes analysis: this version sweeps compile-time arguments of those only"
                    ),
                )
                .at(arguments[0].span, "a compile-time argument")
                .also(base_span, "the analysis the sweep runs")
                .hint("declare one analysis per value of the argument and sweep each"),
            ));
        }
        let modules = self.modules;
        let (mmod, decl) = (self.models[m].module, self.models[m].decl);
        let Some(item) = modules[mmod].ast.items.iter().position(|it| matches!(it, ast::Item::Model(d) if d.name.span == decl.name.span))
        else {
            return Err(Reported);
        };
        let found = modules.iter().enumerate().find_map(|(i, md)| {
            md.ast.items.iter().find_map(|it| match it {
                ast::Item::Analysis(x) if x.name.name == base_name && x.name.span == base_span => Some((i, x)),
                _ => None,
            })
        });
        let Some((amod, base_ast)) = found else { return Err(Reported) };
        let np = params.len();
        let mut variants: Vec<hir::SweepVariant> = Vec::new();
        for case in cases {
            let values = &case.values[np..];
            if variants.iter().any(|v| v.values.iter().zip(values).all(|(a, b)| a.to_bits() == b.to_bits())) {
                continue;
            }
            let mut vals = self.evaluated_arguments(decl, base_ast.model_args.as_deref(), amod)?;
            for (a, &x) in arguments.iter().zip(values) {
                vals.retain(|(c, _)| c.name.as_ref().is_none_or(|n| n.name != a.argument.name));
                let node = self.dag.constant(x);
                let (value, text) = if a.boolean {
                    (Value::Bool(node), (x != 0.0).to_string())
                } else {
                    let unit = if a.argument.unit.is_empty() { String::new() } else { format!(" {}", a.argument.unit) };
                    (Value::Num(node, a.dim), format!("{}{unit}", crate::post::fmt_f64(x)))
                };
                vals.push((CallArg { name: Some(ast::Ident { name: a.argument.name.clone(), span: a.span }), value, span: a.span }, text));
            }
            let bound = self.bound_arguments(decl, mmod, vals, arguments[0].span, true)?;
            let vm = self.model_variant_bound(mmod, item, bound)?;
            let saved = self.planar;
            self.planar = self.models[vm].space == hir::Space::Planar;
            let kind = if modes {
                self.modes_analysis(vm, amod, base_ast).map(AnalysisKind::Modes)
            } else {
                self.simulate(vm, amod, base_ast).map(AnalysisKind::Simulate)
            };
            self.planar = saved;
            let kind = kind?;
            let mut in_variant = Vec::new();
            for &p in params {
                let name = self.models[m].params[p].decl.name.clone();
                in_variant.push(self.param_set_target(vm, &name, arguments[0].span)?);
            }
            let display = self.models[vm].display.clone();
            variants.push(hir::SweepVariant { values: values.to_vec(), model: vm, display, kind, params: in_variant });
        }
        Ok(variants)
    }
}

impl<'a> Elaborator<'a> {
    /// The checks of a design that only an eigenvalue sweep needs: a `modes` analysis reads
    /// no parameter (E0713: its finite-element model is built from constants), and a
    /// Campbell diagram sets its speed parameter itself (E0716).
    fn eigen_design_check(&mut self, m: usize, base: usize, params: &[usize], design: &ast::Expr) -> R<()> {
        let field = |name: &str| match &design.kind {
            ExprKind::Record(fields) => fields.iter().find(|(n, _)| n.name == name).map_or(design.span, |(n, _)| n.span),
            _ => design.span,
        };
        let base_span = self.analyses[base].span;
        match &self.analyses[base].kind {
            AnalysisKind::Modes(_) if !params.is_empty() => {
                let name = self.models[m].params[params[0]].decl.name.clone();
                let model = self.models[m].decl.name.name.clone();
                Err(self.error(
                    Diagnostic::error(Code::SweepParamUnused, format!("a modes analysis does not read parameter `{name}`: every case would be the same"))
                        .at(field(&name), "a parameter")
                        .also(base_span, "a modes analysis")
                        .note("the mode set of a flexible body is computed from its mesh when the model is compiled, from constants (a `param` stays symbolic and cannot enter the mesh, E0305)")
                        .hint(format!("make the property a compile-time argument of the model, `model {model}({name} = …)`, and sweep that: the sweep builds the mode set once per value")),
                ))
            }
            AnalysisKind::Campbell(ca) if params.contains(&ca.param) => {
                let name = ca.param_name.clone();
                Err(self.error(
                    Diagnostic::error(Code::SweepCampbellSpeed, format!("`{name}` is the speed of the Campbell diagram the sweep runs"))
                        .at(field(&name), "the diagram's speed")
                        .also(base_span, "this campbell analysis sets it to each of its `speeds`")
                        .note("every case runs the whole diagram over its speeds; a case's value would replace every one of them")
                        .hint("sweep the other parameters (a pitch, a stiffness) and read each speed from the results (`f1 = frequency(1)`: a column per speed), or sweep a `linearize` analysis over the speed"),
                ))
            }
            _ => Ok(()),
        }
    }
}

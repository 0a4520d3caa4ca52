//! The `results` of a sweep (the quantities of each case's row, resolved against the base
//! analysis' outputs) and its `file` design (cases read from a CSV file).

use super::sweep::SIM_RESULTS;
use crate::diag::{did_you_mean, Code, Diagnostic};
use crate::sema::eval::{Cx, Elaborator, Reported, R};
use crate::sema::hir::{AnalysisKind, ReportFigure, SweepCase, SweepQuantity, SweepResult};
use crate::sema::units::Dim;
use crate::source::Span;
use crate::syntax::ast::{self, ExprKind};

const EQ_RESULTS: &[&str] = &["value"];

/// The results of eigenvalue sweeps (`sweep_eigen`), named in the notes of other sweeps.
const EIGEN_NAMES: &[&str] = &["frequency", "damped_frequency", "damping", "unstable", "max_real"];

/// The figures of a simulation's report a sweep's row may hold (`report.NAME(…)`), with
/// their arguments.
const REPORT_FIGURES: &[(&str, &str)] = &[
    ("rms", "report.rms(SIGNAL)"),
    ("mean", "report.mean(SIGNAL)"),
    ("band_rms", "report.band_rms(SIGNAL, FREQUENCY)"),
    ("a_w", "report.a_w(z)"),
    ("vibration_total", "report.vibration_total"),
    ("comfort", "report.comfort"),
];

impl<'a> Elaborator<'a> {
    /// `results = { peak = max(force), t_peak = time_of_max(force), rest = final(z) }`.
    pub(super) fn sweep_results(&mut self, m: usize, e: &'a ast::Expr, cx: &Cx, base: usize) -> R<Vec<SweepResult>> {
        let ExprKind::Record(fields) = &e.kind else {
            return Err(self.error(
                Diagnostic::error(Code::TypeMismatch, "`results` is a record of named quantities: `{ NAME = max(OUTPUT), … }`")
                    .at(e.span, "not a record")
                    .hint("e.g. `results = { peak = max(strut_force), t_peak = time_of_max(strut_force) }`"),
            ));
        };
        if fields.is_empty() {
            return Err(self.error(
                Diagnostic::error(Code::MissingProperty, "`results` names no quantity")
                    .at(e.span, "empty")
                    .hint("e.g. `results = { peak = max(strut_force) }`"),
            ));
        }
        let simulation = matches!(self.analyses[base].kind, AnalysisKind::Simulate(_));
        let eigen = self.is_eigen_base(base);
        let columns = if eigen { Vec::new() } else { self.output_columns(m)? };
        let mut out = Vec::new();
        let mut failed = false;
        for (name, q) in fields {
            let r = if eigen {
                self.eigen_results(m, name, q, base, cx)
            } else {
                match report_figure(q) {
                    Some((figure, args)) => self.report_figure(q, figure, args, base, cx).map(SweepQuantity::Report),
                    None => self.sweep_quantity(q, simulation, &columns, cx),
                }
                .map(|quantity| vec![SweepResult { name: name.name.clone(), quantity, span: q.span }])
            };
            match r {
                Ok(results) => {
                    if out.iter().any(|r: &SweepResult| r.name == name.name || results.iter().any(|x| x.name == r.name)) {
                        self.error(
                            Diagnostic::error(Code::DuplicateProperty, format!("result `{}` is named twice", name.name))
                                .at(name.span, "again here"),
                        );
                        failed = true;
                    }
                    out.extend(results);
                }
                Err(_) => failed = true,
            }
        }
        if failed {
            Err(Reported)
        } else {
            Ok(out)
        }
    }

    /// The result columns of model `m`'s outputs (`z`, `force.x`, …).
    fn output_columns(&mut self, m: usize) -> R<Vec<String>> {
        let mut columns = Vec::new();
        for i in 0..self.models[m].outputs.len() {
            columns.extend(self.output(m, i)?.columns());
        }
        Ok(columns)
    }

    /// One quantity: a function the base analysis' kind gives, of an output column.
    fn sweep_quantity(&mut self, q: &ast::Expr, simulation: bool, columns: &[String], cx: &Cx) -> R<SweepQuantity> {
        let allowed = if simulation { SIM_RESULTS } else { EQ_RESULTS };
        let kind = if simulation { "a simulation" } else { "an equilibrium" };
        let list = allowed.iter().map(|f| format!("{f}(OUTPUT)")).collect::<Vec<_>>().join(", ").replace("at(OUTPUT)", "at(OUTPUT, TIME)");
        let ExprKind::Call { callee, args } = &q.kind else {
            return Err(self.error(
                Diagnostic::error(Code::UnknownSweepResult, format!("a result of {kind} is one of {list}"))
                    .at(q.span, "not a result quantity")
                    .hint(if simulation { "e.g. `max(strut_force)`" } else { "e.g. `value(deflection)`" }),
            ));
        };
        let f = match &callee.kind {
            ExprKind::Path(p) if p.len() == 1 => p[0].name.as_str(),
            _ => "",
        };
        if !allowed.contains(&f) {
            let other = if simulation { EQ_RESULTS } else { SIM_RESULTS };
            let mut d = Diagnostic::error(Code::UnknownSweepResult, format!("`{f}` is not a result of {kind}"))
                .at(callee.span, "unknown quantity")
                .note(format!("results of {kind}: {list}"));
            d = if other.contains(&f) {
                d.note(format!("`{f}` is a result of {}", if simulation { "an equilibrium" } else { "a simulation" }))
            } else if EIGEN_NAMES.contains(&f) {
                d.note(format!("`{f}` is a figure of eigenvalues: sweep a `linearize`, `campbell` or `modes` analysis for it"))
            } else {
                d.maybe_hint(did_you_mean(f, allowed.iter().copied()).map(|s| format!("did you mean `{s}`?")))
            };
            return Err(self.error(d));
        }
        let arity = if f == "at" { 2 } else { 1 };
        if args.len() != arity || args.iter().any(|a| a.name.is_some()) {
            let form = if f == "at" { "`at(OUTPUT, TIME)`" } else { "one output" };
            return Err(self.error(Diagnostic::error(Code::BadArguments, format!("`{f}` takes {form}")).at(q.span, "wrong arguments")));
        }
        let column = self.result_column(&args[0].value, columns)?;
        Ok(match f {
            "max" => SweepQuantity::Max(column),
            "min" => SweepQuantity::Min(column),
            "time_of_max" => SweepQuantity::TimeOfMax(column),
            "time_of_min" => SweepQuantity::TimeOfMin(column),
            "final" => SweepQuantity::Final(column),
            "at" => {
                let v = self.eval(&args[1].value, cx)?;
                let n = self.expect_scalar(v, Dim::TIME, args[1].value.span, None)?;
                let t = self.expect_constant(&[n], args[1].value.span, "the time of a result")?[0];
                SweepQuantity::At(column, t)
            }
            _ => SweepQuantity::Value(column),
        })
    }

    /// A figure of the base analysis' report: `report.rms(az)`, `report.band_rms(az, 8 Hz)`,
    /// `report.a_w(z)`, `report.vibration_total`, `report.comfort`. E0711 when the analysis
    /// has no report, the signal is not one of its signals or the axis not one of its
    /// comfort axes; E0223 for a name that is not a figure.
    fn report_figure(&mut self, q: &ast::Expr, figure: &ast::Ident, args: Option<&[ast::Arg]>, base: usize, cx: &Cx) -> R<ReportFigure> {
        let Some(&(_, form)) = REPORT_FIGURES.iter().find(|(f, _)| *f == figure.name) else {
            let forms: Vec<&str> = REPORT_FIGURES.iter().map(|(_, f)| *f).collect();
            return Err(self.error(
                Diagnostic::error(Code::UnknownSweepResult, format!("`report.{}` is not a figure of a report", figure.name))
                    .at(figure.span, "unknown figure")
                    .note(format!("figures of a report: {}", forms.join(", ")))
                    .maybe_hint(
                        did_you_mean(&figure.name, REPORT_FIGURES.iter().map(|(f, _)| *f)).map(|s| format!("did you mean `report.{s}`?")),
                    ),
            ));
        };
        let base_span = self.analyses[base].span;
        let base_name = self.analyses[base].name.clone();
        let report = match &self.analyses[base].kind {
            AnalysisKind::Simulate(sim) => sim.report.clone(),
            _ => None,
        };
        let Some(report) = report else {
            let kind = if matches!(self.analyses[base].kind, AnalysisKind::Simulate(_)) { "simulation" } else { "analysis" };
            return Err(self.error(
                Diagnostic::error(Code::SweepReportFigure, format!("`{}` reads the report of `{base_name}`, which has none", self.sources.snippet(q.span)))
                    .at(q.span, "a report figure")
                    .also(base_span, format!("this {kind} has no `report {{ … }}`"))
                    .hint("add the report to the simulation: `report { signals = [SIGNAL], comfort = { z = SIGNAL } }`; the sweep computes it for every case as `mbdc sim` does"),
            ));
        };
        let takes = match figure.name.as_str() {
            "rms" | "mean" | "a_w" => 1,
            "band_rms" => 2,
            _ => 0,
        };
        let given = args.map_or(0, <[ast::Arg]>::len);
        if given != takes || args.is_some_and(|a| a.iter().any(|a| a.name.is_some())) || (takes == 0 && args.is_some()) {
            return Err(self.error(
                Diagnostic::error(Code::BadArguments, format!("`report.{}` is written `{form}`", figure.name))
                    .at(q.span, "wrong arguments"),
            ));
        }
        let args = args.unwrap_or(&[]);
        let comfort = [('x', &report.comfort_x), ('y', &report.comfort_y), ('z', &report.comfort_z)];
        let given_axes: String = comfort.iter().filter(|(_, c)| c.is_some()).map(|(a, _)| a.to_string()).collect::<Vec<_>>().join(", ");
        let no_comfort = |el: &mut Self, span: Span, what: String| {
            el.error(
                Diagnostic::error(Code::SweepReportFigure, what)
                    .at(span, "not a comfort axis of the report")
                    .also(report.span, "this report")
                    .note(if given_axes.is_empty() {
                        "the report has no `comfort` axes".to_string()
                    } else {
                        format!("its comfort axes: {given_axes}")
                    })
                    .hint("name the accelerations ISO 2631-1 weights in the report: `comfort = { z = seat_az }`"),
            )
        };
        match figure.name.as_str() {
            "a_w" => {
                let e = &args[0].value;
                let axis = match &e.kind {
                    ExprKind::Path(p) if p.len() == 1 && ["x", "y", "z"].contains(&p[0].name.as_str()) => {
                        p[0].name.chars().next().unwrap_or('z')
                    }
                    _ => {
                        return Err(self.error(
                            Diagnostic::error(Code::BadArguments, "`report.a_w` takes a comfort axis: `x`, `y` or `z`")
                                .at(e.span, "not an axis"),
                        ))
                    }
                };
                match comfort.iter().find(|(a, _)| *a == axis).and_then(|(_, c)| (*c).clone()) {
                    Some(column) => Ok(ReportFigure::Aw(axis, column)),
                    None => Err(no_comfort(self, e.span, format!("the report of `{base_name}` has no comfort axis `{axis}`"))),
                }
            }
            "vibration_total" | "comfort" => {
                if given_axes.is_empty() {
                    return Err(no_comfort(
                        self,
                        q.span,
                        format!("`report.{}` needs the report's comfort axes; the report of `{base_name}` has none", figure.name),
                    ));
                }
                Ok(if figure.name == "comfort" { ReportFigure::Comfort } else { ReportFigure::VibrationTotal })
            }
            _ => {
                let e = &args[0].value;
                let written: String = self.sources.snippet(e.span).chars().filter(|c| !c.is_whitespace()).collect();
                if !report.signals.contains(&written) {
                    let mut d =
                        Diagnostic::error(Code::SweepReportFigure, format!("`{written}` is not a signal of the report of `{base_name}`"))
                            .at(e.span, "not analysed by the report")
                            .also(report.span, "this report")
                            .note(format!("the report's signals: {}", report.signals.join(", ")));
                    d = match did_you_mean(&written, report.signals.iter().map(|s| s.as_str())) {
                        Some(s) => d.hint(format!("did you mean `{s}`? or add `{written}` to the report's `signals`")),
                        None => d.hint(format!("add `{written}` to the report's `signals`")),
                    };
                    return Err(self.error(d));
                }
                Ok(match figure.name.as_str() {
                    "rms" => ReportFigure::Rms(written),
                    "mean" => ReportFigure::Mean(written),
                    _ => {
                        let f = &args[1].value;
                        let v = self.eval(f, cx)?;
                        let n = self.expect_scalar(v, Dim::FREQUENCY, f.span, None)?;
                        let hz = self.expect_constant(&[n], f.span, "a band's frequency")?[0];
                        if !(hz.is_finite() && hz > 0.0) {
                            return Err(self.error(
                                Diagnostic::error(Code::BadArguments, format!("a band's frequency is positive, not {hz} Hz"))
                                    .at(f.span, "not a frequency"),
                            ));
                        }
                        ReportFigure::BandRms(written, hz)
                    }
                })
            }
        }
    }

    /// The output column an argument names (`force.z`, `gear[0].stroke`), or E0211.
    fn result_column(&mut self, e: &ast::Expr, columns: &[String]) -> R<String> {
        let written: String = self.sources.snippet(e.span).chars().filter(|c| !c.is_whitespace()).collect();
        if columns.contains(&written) {
            return Ok(written);
        }
        let vector = columns.iter().any(|c| c.starts_with(&format!("{written}.")));
        let mut d =
            Diagnostic::error(Code::UnknownOutput, format!("the model has no output column `{written}`")).at(e.span, "unknown output");
        d = if vector {
            d.note(format!("`{written}` is a vector output; a result is of one component")).hint(format!("e.g. `{written}.z`"))
        } else {
            d.maybe_hint(did_you_mean(&written, columns.iter().map(|s| s.as_str())).map(|s| format!("did you mean `{s}`?")))
        };
        if !columns.is_empty() {
            let shown: Vec<&str> = columns.iter().take(40).map(|s| s.as_str()).collect();
            d = d.note(format!("output columns: {}{}", shown.join(", "), if columns.len() > 40 { ", …" } else { "" }));
        } else {
            d = d.hint("declare it in the model: `output NAME = …`");
        }
        Err(self.error(d))
    }

    /// A `file = "cases.csv"` design: a header naming parameters (optionally with their SI
    /// unit, `sink_rate [m/s]`) and an optional `case` column of names, then one case a line.
    pub(super) fn case_file(&mut self, m: usize, module: usize, e: &'a ast::Expr) -> R<(Vec<usize>, Vec<SweepCase>)> {
        let ExprKind::Str(file) = &e.kind else {
            return Err(self.error(Diagnostic::error(Code::TypeMismatch, "`file` is a file name in quotes").at(e.span, "not a string")));
        };
        let here = &self.sources.get(self.modules[module].file).name;
        let path = std::path::Path::new(here).parent().unwrap_or(std::path::Path::new(".")).join(file);
        let text = match crate::source::read_input_file(&path).and_then(|b| String::from_utf8(b).map_err(std::io::Error::other)) {
            Ok(t) => t,
            Err(err) => {
                return Err(self.error(
                    Diagnostic::error(Code::FileNotFound, format!("cannot read `{}`: {err}", path.display())).at(e.span, "this file"),
                ))
            }
        };
        let bad = |el: &mut Self, line: usize, msg: String| {
            el.error(
                Diagnostic::error(Code::BadCaseFile, format!("{}, line {line}: {msg}", path.display()))
                    .at(e.span, "in this case file")
                    .note("a case file has a header of parameter names (optionally `name [SI unit]`, and a `case` column of names), then one case per line, values in SI units"),
            )
        };
        // `#` lines are comments; the first other line is the header.
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let Some((hline, header)) = lines.next() else {
            return Err(
                self.error(Diagnostic::error(Code::EmptySweep, format!("`{}` holds no cases", path.display())).at(e.span, "empty file"))
            );
        };
        let mut params = Vec::new();
        let mut name_col = None;
        for (k, h) in header.split(',').map(str::trim).enumerate() {
            let (name, unit) = match h.split_once('[') {
                Some((n, u)) => (n.trim(), Some(u.trim_end_matches(']').trim())),
                None => (h, None),
            };
            if name == "case" {
                name_col = Some(k);
                continue;
            }
            let ident = ast::Ident { name: name.to_string(), span: e.span };
            let (p, dim) = self.swept_param(m, &ident)?;
            if let Some(u) = unit.filter(|u| *u != dim.si_unit()) {
                return Err(bad(
                    self,
                    hline,
                    format!("column `{name}` is in `{u}`; the values of a case file are in SI units, `{}`", dim.si_unit()),
                ));
            }
            params.push((k, p));
        }
        let width = params.len() + usize::from(name_col.is_some());
        let mut cases = Vec::new();
        for (line, l) in lines {
            let cells: Vec<&str> = l.split(',').map(str::trim).collect();
            if cells.len() != width {
                return Err(bad(self, line, format!("{} values for {width} columns", cells.len())));
            }
            let mut values = Vec::new();
            for &(k, _) in &params {
                match cells[k].parse::<f64>() {
                    Ok(v) if v.is_finite() => values.push(v),
                    _ => return Err(bad(self, line, format!("`{}` is not a finite number", cells[k]))),
                }
            }
            let name = name_col.map_or_else(|| (cases.len() + 1).to_string(), |k| cells[k].to_string());
            if name.is_empty() || name.contains('"') {
                return Err(bad(self, line, "a case name is a word without quotes".to_string()));
            }
            cases.push(SweepCase { name, values });
        }
        if cases.is_empty() {
            return Err(
                self.error(Diagnostic::error(Code::EmptySweep, format!("`{}` holds no cases", path.display())).at(e.span, "a header only"))
            );
        }
        Ok((params.into_iter().map(|(_, p)| p).collect(), cases))
    }
}

/// `report.NAME(ARGS)` or `report.NAME`: the figure's name and its arguments (`None` without
/// parentheses).
fn report_figure(q: &ast::Expr) -> Option<(&ast::Ident, Option<&[ast::Arg]>)> {
    let is_report = |e: &ast::Expr| matches!(&e.kind, ExprKind::Path(p) if p.len() == 1 && p[0].name == "report");
    match &q.kind {
        ExprKind::Field { base, field } if is_report(base) => Some((field, None)),
        ExprKind::Call { callee, args } => match &callee.kind {
            ExprKind::Field { base, field } if is_report(base) => Some((field, Some(args.as_slice()))),
            _ => None,
        },
        _ => None,
    }
}

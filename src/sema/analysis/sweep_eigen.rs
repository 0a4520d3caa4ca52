//! The eigenvalue results of a sweep over a `linearize`, `campbell` or `modes` analysis:
//! `frequency(k)`, `damped_frequency(k)`, `damping(k)` of mode k, and of a linear model
//! `unstable` and `max_real`; a Campbell diagram's figures at one of its speeds
//! (`frequency(k, 12.1 rpm)`) or at every speed (one column per speed, `f1@12.1rpm`).

use super::sweep::SIM_RESULTS;
use crate::diag::{did_you_mean, Code, Diagnostic};
use crate::sema::eval::{Cx, Elaborator, Reported, R};
use crate::sema::hir::{AnalysisKind, EigenFigure, SweepQuantity, SweepResult};
use crate::syntax::ast::{self, ExprKind};

/// The figures of a linear model (`linearize`, `campbell`).
const LINEAR_RESULTS: &[&str] = &["frequency", "damped_frequency", "damping", "unstable", "max_real"];
/// The figures of a mode set (`modes`): it has no eigenvalues' real parts.
const MODES_RESULTS: &[&str] = &["frequency", "damping"];

/// The base analysis of an eigenvalue sweep, as far as its results depend on it.
enum Base {
    Linear,
    /// The speeds of the diagram (SI), their display unit and its factor from SI, and the
    /// speed parameter's name.
    Campbell {
        speeds: Vec<f64>,
        unit: String,
        factor: f64,
    },
    /// The number of modes the mode set reports.
    Modes {
        count: usize,
    },
}

impl<'a> Elaborator<'a> {
    /// Is analysis `base` one whose sweep's results are eigenvalue figures?
    pub(super) fn is_eigen_base(&self, base: usize) -> bool {
        matches!(self.analyses[base].kind, AnalysisKind::Linearize(_) | AnalysisKind::Campbell(_) | AnalysisKind::Modes(_))
    }

    fn eigen_base(&mut self, m: usize, base: usize) -> R<Base> {
        match &self.analyses[base].kind {
            AnalysisKind::Campbell(ca) => {
                let speeds = ca.speeds.iter().map(|&n| self.dag.as_const(n).unwrap_or(f64::NAN)).collect();
                Ok(Base::Campbell { speeds, unit: ca.speed_unit.0.clone(), factor: ca.speed_unit.1 })
            }
            AnalysisKind::Modes(ma) => {
                let (body, count) = (ma.body, ma.count);
                let own = self.body(m, body)?.flexible.as_ref().map_or(0, |f| f.basis.frequencies.len());
                Ok(Base::Modes { count: count.unwrap_or(own) })
            }
            _ => Ok(Base::Linear),
        }
    }

    /// The result columns one entry `name = q` of an eigenvalue sweep's `results` gives: one,
    /// or for a Campbell figure without a speed one per speed of the diagram.
    pub(super) fn eigen_results(&mut self, m: usize, name: &ast::Ident, q: &ast::Expr, base: usize, cx: &Cx) -> R<Vec<SweepResult>> {
        let b = self.eigen_base(m, base)?;
        let (allowed, kind) = match b {
            Base::Linear => (LINEAR_RESULTS, "a linear model"),
            Base::Campbell { .. } => (LINEAR_RESULTS, "a Campbell diagram"),
            Base::Modes { .. } => (MODES_RESULTS, "a mode set"),
        };
        let list = allowed
            .iter()
            .map(|f| if matches!(*f, "unstable" | "max_real") { f.to_string() } else { format!("{f}(MODE)") })
            .collect::<Vec<_>>()
            .join(", ");
        let (f, callee_span, args): (&str, _, &[ast::Arg]) = match &q.kind {
            ExprKind::Call { callee, args } => match &callee.kind {
                ExprKind::Path(p) if p.len() == 1 => (p[0].name.as_str(), callee.span, args.as_slice()),
                _ => ("", callee.span, args.as_slice()),
            },
            ExprKind::Path(p) if p.len() == 1 => (p[0].name.as_str(), q.span, &[]),
            _ => ("", q.span, &[]),
        };
        if !allowed.contains(&f) {
            let mut d = Diagnostic::error(
                Code::UnknownSweepResult,
                if f.is_empty() { format!("a result of {kind} is one of {list}") } else { format!("`{f}` is not a result of {kind}") },
            )
            .at(if f.is_empty() { q.span } else { callee_span }, "unknown quantity")
            .note(format!("results of {kind}: {list}"));
            d = if LINEAR_RESULTS.contains(&f) {
                d.note(format!("`{f}` is a figure of a linear model's eigenvalues: sweep a `linearize` or a `campbell` analysis"))
            } else if SIM_RESULTS.contains(&f) || f == "value" {
                d.note(format!("`{f}` is a result of {}", if f == "value" { "an equilibrium" } else { "a simulation" }))
            } else {
                d.maybe_hint(did_you_mean(f, allowed.iter().copied()).map(|s| format!("did you mean `{s}`?")))
            };
            return Err(self.error(d));
        }
        let one = |quantity| Ok(vec![SweepResult { name: name.name.clone(), quantity: SweepQuantity::Eigen(quantity), span: q.span }]);
        if matches!(f, "unstable" | "max_real") {
            if !args.is_empty() {
                return Err(self.error(
                    Diagnostic::error(Code::BadArguments, format!("`{f}` takes no arguments"))
                        .at(q.span, "wrong arguments")
                        .hint(format!("write `{} = {f}`", name.name)),
                ));
            }
            return one(if f == "unstable" { EigenFigure::Unstable } else { EigenFigure::MaxReal });
        }
        let campbell = matches!(b, Base::Campbell { .. });
        let takes = if campbell { "`(MODE)` or `(MODE, SPEED)`" } else { "`(MODE)`" };
        if args.is_empty() || args.len() > 1 + usize::from(campbell) || args.iter().any(|a| a.name.is_some()) {
            let mut d = Diagnostic::error(Code::BadArguments, format!("`{f}` of {kind} takes {takes}")).at(q.span, "wrong arguments");
            if !campbell && args.len() == 2 {
                d = d.note("a speed is given to the figures of a `campbell` analysis, which has several");
            }
            return Err(self.error(d.hint(format!("e.g. `{} = {f}(1)`: mode 1, in the order the analysis reports its modes", name.name))));
        }
        let mode = self.const_index(&args[0].value, cx)?;
        let count = if let Base::Modes { count } = b { Some(count) } else { None };
        if mode < 1 || count.is_some_and(|n| mode as usize > n) {
            let mut d = Diagnostic::error(Code::SweepMode, format!("{kind} has no mode {mode}"))
                .at(args[0].value.span, "not a mode")
                .note("modes count from 1, in the order the analysis reports them");
            if let Some(n) = count {
                d = d
                    .also(self.analyses[base].span, format!("this modes analysis reports {n} modes"))
                    .hint("raise the analysis' `count`, or the body's mode set, to report more modes");
            }
            return Err(self.error(d));
        }
        let mode = mode as usize;
        let figure = |speed: Option<usize>| match f {
            "frequency" => EigenFigure::Frequency { mode, speed },
            "damped_frequency" => EigenFigure::DampedFrequency { mode, speed },
            _ => EigenFigure::Damping { mode, speed },
        };
        let Base::Campbell { speeds, unit, factor } = b else { return one(figure(None)) };
        let column = |k: usize| format!("{}@{}{}", name.name, short(speeds[k] * factor), unit.replace('/', "_").replace(['^', '*'], ""));
        if args.len() == 1 {
            return Ok((0..speeds.len())
                .map(|k| SweepResult { name: column(k), quantity: SweepQuantity::Eigen(figure(Some(k))), span: q.span })
                .collect());
        }
        // The speed: one of the diagram's, in the speed parameter's dimension.
        let e = &args[1].value;
        let AnalysisKind::Campbell(ca) = &self.analyses[base].kind else { return Err(Reported) };
        let (dim, _) = self.param(m, ca.param)?;
        let v = self.eval(e, cx)?;
        let n = self.expect_scalar(v, dim, e.span, None)?;
        let x = self.expect_constant(&[n], e.span, "the speed of a result")?[0];
        let near = |s: f64| (s - x).abs() <= 1e-9 * s.abs().max(x.abs()).max(1e-300);
        let Some(k) = speeds.iter().position(|&s| near(s)) else {
            let shown: Vec<String> = speeds.iter().map(|s| short(s * factor)).collect();
            return Err(self.error(
                Diagnostic::error(Code::SweepSpeed, format!("the Campbell diagram has no speed {} {unit}", short(x * factor)))
                    .at(e.span, "not one of the diagram's speeds")
                    .also(self.analyses[base].span, "this campbell analysis")
                    .note(format!("its speeds: {} {unit}", shown.join(", ")))
                    .hint(format!("name one of them, or leave the speed out for a column per speed: `{} = {f}({mode})`", name.name)),
            ));
        };
        Ok(vec![SweepResult { name: name.name.clone(), quantity: SweepQuantity::Eigen(figure(Some(k))), span: q.span }])
    }
}

/// A speed as a column name shows it: at most 9 significant digits, so that 12.1 rpm
/// converted to rad/s and back reads `12.1`.
fn short(x: f64) -> String {
    let rounded: f64 = format!("{x:.8e}").parse().unwrap_or(x);
    crate::post::fmt_f64(rounded)
}

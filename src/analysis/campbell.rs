//! `campbell`: the linear model at each rotor speed, its modes tracked from speed to speed by
//! the modal assurance criterion; results in NAME.csv, NAME.json, NAME.svg and NAME.png.

use super::compiled::{Compiled, Needs};
use super::linearize::{linear_model, Mode};
use super::{one, written, Analysis, Command, Outcome, RunOptions};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::post::campbell::{self as report, CampbellReport};
use crate::sema::hir::{self, AnalysisKind};

/// The `campbell` kind.
pub struct Campbell;

impl Analysis for Campbell {
    fn keyword(&self) -> &'static str {
        "campbell"
    }

    fn commands(&self) -> &'static [Command] {
        &[Command::Sim, Command::Linearize]
    }

    fn needs(&self, _a: &hir::Analysis) -> Needs {
        Needs { residual: true, linear: true, ..Needs::EQUATIONS }
    }

    /// The linear model at the first speed only: the set-up errors are the same at every
    /// speed, and the check stays bounded in time.
    fn check(&self, c: &Compiled, analysis: usize) -> Vec<Diagnostic> {
        let a = &c.program.analyses[analysis];
        let AnalysisKind::Campbell(ca) = &a.kind else { return Vec::new() };
        let Some(&v) = ca.speeds.first() else { return Vec::new() };
        let set = hir::ParamSet { param: ca.param, value: v, span: a.span };
        linear_model(c, a, &ca.linearize, &[set], Mode::Check).err().map(|d| d.list).unwrap_or_default()
    }

    fn run(&self, c: &Compiled, analysis: usize, opts: &RunOptions) -> Result<Box<dyn Outcome>, Diagnostics> {
        let a = &c.program.analyses[analysis];
        written(
            a,
            &opts.output,
            || campbell(c, analysis),
            |r| format!("{}: {} speeds", r.analysis, r.speeds.len()),
            report::table,
            report::write,
        )
    }
}

/// Runs a campbell analysis in memory: the linear model at every speed, modes tracked by MAC.
pub fn campbell(c: &Compiled, analysis: usize) -> Result<CampbellReport, Diagnostics> {
    let program = &c.program;
    let a = &program.analyses[analysis];
    let AnalysisKind::Campbell(ca) = &a.kind else {
        return Err(one(
            Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a Campbell diagram", a.name)).at(a.span, "here")
        ));
    };
    let mut points = Vec::new();
    for &v in &ca.speeds {
        let set = hir::ParamSet { param: ca.param, value: v, span: a.span };
        let r = linear_model(c, a, &ca.linearize, &[set], Mode::Run)?;
        points.push((program.dag.as_const(v).unwrap_or(f64::NAN), r));
    }
    Ok(report::track(&a.name, &program.models[a.model].name, &ca.param_name, ca.speed_unit.clone(), points))
}

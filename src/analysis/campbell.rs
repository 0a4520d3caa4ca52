//! `campbell`: the linear model at each rotor speed, its modes tracked from speed to speed by
//! the modal assurance criterion; results in NAME.csv, NAME.json, NAME.svg and NAME.png.

use super::compiled::{Compiled, Needs};
use super::linearize::{linear_model, linear_model_with, Mode};
use super::progress::Steps;
use super::start::built;
use super::{one, written, Analysis, Command, Outcome, RunOptions};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::post::campbell::{self as report, CampbellReport};
use crate::post::linear::position_state;
use crate::sema::hir::{self, AnalysisKind};
use rayon::prelude::*;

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
            || campbell_with(c, analysis, opts.progress),
            |r| format!("{}: {} speeds", r.analysis, r.speeds.len()),
            report::table,
            report::write,
        )
    }
}

/// Runs a campbell analysis in memory: the linear model at every speed, modes tracked by MAC.
pub fn campbell(c: &Compiled, analysis: usize) -> Result<CampbellReport, Diagnostics> {
    campbell_with(c, analysis, false)
}

/// [`campbell`], with a progress bar over the speeds on a terminal when `progress`.
fn campbell_with(c: &Compiled, analysis: usize, progress: bool) -> Result<CampbellReport, Diagnostics> {
    campbell_fixed(c, analysis, &[], progress)
}

/// [`campbell_with`] with parameters fixed to numbers (a sweep's case: `(parameter, value)`,
/// SI; never the speed parameter).
pub(super) fn campbell_fixed(c: &Compiled, analysis: usize, fixed: &[(usize, f64)], progress: bool) -> Result<CampbellReport, Diagnostics> {
    let program = &c.program;
    let a = &program.analyses[analysis];
    let AnalysisKind::Campbell(ca) = &a.kind else {
        return Err(one(
            Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not a Campbell diagram", a.name)).at(a.span, "here")
        ));
    };
    let bar = std::sync::Mutex::new(Steps::new(progress, ca.speeds.len(), &format!("{}: linear models", a.name)));
    // The speeds' linear models are independent (each its own operating point and its own
    // evaluator), so they run in parallel; tracking the modes from speed to speed comes after,
    // in speed order, so the diagram is the same bits as one built speed by speed.
    let points = ca
        .speeds
        .par_iter()
        .map(|&v| {
            let set = hir::ParamSet { param: ca.param, value: v, span: a.span };
            let r = linear_model_with(c, a, &ca.linearize, &[set], fixed, Mode::Run)?;
            if let Ok(mut b) = bar.lock() {
                b.step();
            }
            Ok((program.dag.as_const(v).unwrap_or(f64::NAN), r))
        })
        .collect::<Vec<Result<_, Diagnostics>>>()
        // The first failing speed in speed order, as a serial run reports it.
        .into_iter()
        .collect::<Result<Vec<_>, Diagnostics>>()?;
    if let Ok(mut b) = bar.into_inner() {
        b.finish();
    }
    // The body each coordinate of the linear model belongs to (a joint's coordinates to the
    // body it carries, a flexible body's modal coordinates to it), for the modes' labels.
    let model = &built(c, a)?.model;
    let group_of: Vec<String> = points[0]
        .1
        .coordinates
        .iter()
        .map(|coordinate| {
            model
                .speeds
                .iter()
                .find(|s| position_state(&s.name, &s.unit).0 == coordinate.name)
                .map(|s| model.bodies[s.joint].name.clone())
                .unwrap_or_default()
        })
        .collect();
    let dim = program.models[a.model].params[ca.param].dim;
    let rotation = dim.time == -1 && dim.length == 0 && dim.mass == 0 && dim.temperature == 0;
    Ok(report::track(&a.name, &program.models[a.model].name, &ca.param_name, ca.speed_unit.clone(), rotation, &group_of, points))
}

//! `equilibrium`: the static (or, with rotors driven at constant speed, steady) equilibrium of
//! a model, its constraint and spring forces and outputs; results in NAME.csv and NAME.json.

use super::compiled::{Compiled, Needs};
use super::start::{self, built, drive_speeds};
use super::{cannot_write, in_analysis, one, Analysis, Command, Outcome, RunOptions};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::eqn::Var;
use crate::formulate::constraints::RowOwner;
use crate::post::{EquilibriumReport, Quantity};
use crate::sema::hir::{self, AnalysisKind};
use crate::timings::Timings;
use std::path::PathBuf;

/// The `equilibrium` kind.
pub struct Equilibrium;

impl Analysis for Equilibrium {
    fn keyword(&self) -> &'static str {
        "equilibrium"
    }

    fn commands(&self) -> &'static [Command] {
        &[Command::Sim]
    }

    fn needs(&self, _a: &hir::Analysis) -> Needs {
        Needs { residual: true, ..Needs::EQUATIONS }
    }

    fn check(&self, c: &Compiled, analysis: usize) -> Vec<Diagnostic> {
        match equilibrium(c, analysis) {
            Ok(_) => Vec::new(),
            Err(d) => d.list,
        }
    }

    fn run(&self, c: &Compiled, analysis: usize, opts: &RunOptions) -> Result<Box<dyn Outcome>, Diagnostics> {
        let a = &c.program.analyses[analysis];
        let start = std::time::Instant::now();
        let report = equilibrium(c, analysis)?;
        let solve = crate::timings::since(start);
        let start = std::time::Instant::now();
        let (csv, _) = crate::post::write_equilibrium(&opts.output, &a.name, &report).map_err(|e| cannot_write(a, &opts.output, e))?;
        let timings = Timings { solve, write: crate::timings::since(start), ..Default::default() };
        Ok(Box::new(EquilibriumOutcome { report, csv, timings }))
    }
}

/// A solved equilibrium and where it was written.
struct EquilibriumOutcome {
    report: EquilibriumReport,
    csv: PathBuf,
    timings: Timings,
}

impl Outcome for EquilibriumOutcome {
    fn timings(&self) -> Timings {
        self.timings
    }

    fn summary(&self) -> Vec<String> {
        let r = &self.report;
        vec![format!(
            "{}: equilibrium in {} iterations ({}), largest unbalanced load {:.1e} -> {}",
            r.analysis,
            r.iterations,
            if r.stable { "stable" } else { "unstable" },
            r.residual,
            self.csv.display()
        )]
    }
}

/// Solves an equilibrium analysis in memory.
pub fn equilibrium(c: &Compiled, analysis: usize) -> Result<EquilibriumReport, Diagnostics> {
    equilibrium_with(c, analysis, &[])
}

/// [`equilibrium`] with parameters fixed to numbers (a sweep's case: `(parameter, value)`, SI).
pub(super) fn equilibrium_with(c: &Compiled, analysis: usize, fixed: &[(usize, f64)]) -> Result<EquilibriumReport, Diagnostics> {
    let program = &c.program;
    let a = &program.analyses[analysis];
    let AnalysisKind::Equilibrium(eqa) = &a.kind else {
        return Err(one(Diagnostic::error(Code::NothingToRun, format!("analysis `{}` is not an equilibrium", a.name)).at(a.span, "here")));
    };
    let hm = &program.models[a.model];
    let b = built(c, a)?;
    let clock = std::time::Instant::now();
    let settings = crate::solve::equilibrium::Settings { time: eqa.time, tolerance: eqa.tolerance, max_iterations: eqa.max_iterations };
    let (pr, mut dy, eq) = start::solve_equilibrium(
        program,
        hm,
        b,
        start::RunStart { sets: &eqa.sets, initial: &eqa.initial, fixed, turning: &[] },
        &settings,
    )
    .map_err(|ds| in_analysis(a, ds))?;
    let (sys, model) = (&b.system, &b.model);
    let mut y = eq.q.clone();
    // The speeds of the steady state (driven joints at their rate).
    y.extend(drive_speeds(b, &pr.y0));
    // Controller states are held at their start values.
    let z0 = pr.y0[sys.nq + sys.nu..].to_vec();
    y.extend(&z0);
    let zeros = vec![0.0; sys.nu];
    let mut outs = vec![0.0; sys.columns.len()];
    dy.outputs_with(eqa.time, &y, &zeros, &eq.lambda, &mut outs);
    let var = |v: Var| match v {
        Var::Q(i) => eq.q[i as usize],
        Var::P(i) => pr.p.get(i as usize).copied().unwrap_or(0.0),
        Var::Time => eqa.time,
        Var::Lambda(i) => eq.lambda[i as usize],
        Var::Z(i) => z0[i as usize],
        _ => 0.0,
    };
    let coordinates =
        model.coordinates.iter().zip(&eq.q).map(|(c, v)| Quantity { name: c.name.clone(), value: *v, unit: c.unit.clone() }).collect();
    let constraint_forces = sys
        .constraints
        .rows
        .iter()
        .zip(&eq.lambda)
        .map(|(r, l)| {
            // Rows of a length carry a force, rows of an angle or a direction a moment.
            let unit = if r.unit == "m" { "N" } else { "N*m" };
            // Drives and couplers report the force they apply (−λ); loop rows their
            // multiplier; stops their contact force (≥ 0).
            let value = if matches!(r.owner, RowOwner::Drive(_) | RowOwner::Coupler(_)) { -l } else { *l };
            Quantity { name: format!("{} ({})", r.element, r.what), value, unit: unit.into() }
        })
        .collect();
    let mut spring_forces = Vec::new();
    for (i, (name, len, force)) in sys.springs.iter().enumerate() {
        let v = sys.dag.eval(&[*len, *force], var);
        let rot =
            matches!(&model.springs[i].kind, crate::model::SpringKind::Joint { joint, .. } if model.joints[*joint].kind.is_rotational());
        spring_forces.push(Quantity { name: format!("{name}.force"), value: v[1], unit: if rot { "N*m" } else { "N" }.into() });
        spring_forces.push(Quantity { name: format!("{name}.length"), value: v[0], unit: if rot { "rad" } else { "m" }.into() });
    }
    let outputs = sys.columns.iter().zip(&outs).map(|(c, v)| Quantity { name: c.name.clone(), value: *v, unit: c.unit.clone() }).collect();
    Ok(EquilibriumReport {
        analysis: a.name.clone(),
        model: hm.name.clone(),
        file: c.file_name(),
        status: crate::solve::Status::Ok,
        iterations: eq.iterations,
        residual: eq.residual,
        constraint_residual: eq.constraint_residual,
        stable: eq.stable,
        time: eqa.time,
        params: crate::post::param_quantities(&hm.params, &pr.p),
        coordinates,
        constraint_forces,
        spring_forces,
        outputs,
        wall_time_s: clock.elapsed().as_secs_f64(),
    })
}

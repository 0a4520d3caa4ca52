//! A `simulate` analysis run as a co-simulation slave: parameters and inputs set from outside,
//! the start state of the analysis (`given` or `equilibrium`), then one integration per
//! communication step with the analysis' integrator and tolerances, the inputs held over the
//! step. This is what the FMU's binary (`fmi/`) drives through the FMI 3.0 C API.
//!
//! Each communication step restarts the integrator at the communication point from the state
//! reached (the inputs may jump there): the explicit methods choose their first step again,
//! the implicit ones start from a consistent acceleration. The equations are the compiled
//! ones of the analysis, with the parameters and inputs as numbers in their input vector: no
//! recompilation when they change.

use super::variables::{self, Role, Variable};
use crate::analysis::compiled::Built;
use crate::analysis::{simulate as sim_kind, start, Compiled};
use crate::backend::Backend;
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::sema::hir::{self, AnalysisKind};
use crate::solve::dynamics::{Dynamics, Equations};
use crate::solve::{events::Watch, rk, Implicit};

/// A co-simulation of one `simulate` analysis of a compiled file.
pub struct CoSim {
    ex: Exported,
    run: Option<Run>,
}

/// The part of a co-simulation made before it runs: the compiled analysis and the values
/// set. It can be made on another thread (the compiler's passes want a large stack) and
/// handed over ([`CoSim::from`]); the run's evaluator stays on the importer's thread.
pub struct Exported {
    compiled: Compiled,
    analysis: usize,
    /// The model the analysis runs when it is not the compiled one (its `ground_speed`).
    variant: Option<Built>,
    code: Equations,
    /// The FMI variables, by value reference.
    variables: Vec<Variable>,
    /// Parameter values \[SI\] given before initialization (index into the model's parameters).
    fixed: Vec<(usize, f64)>,
    /// The value of each input \[SI\], by `model::Model::inputs` index: the load's increment
    /// added to its `value = …` expression.
    inputs: Vec<f64>,
    /// The importer's relative tolerance, when it gave one, in place of the analysis' `rtol`.
    rtol: Option<f64>,
}

/// The state of an initialized co-simulation.
struct Run {
    dy: Dynamics,
    /// Parameter values \[SI\]: the model's, then one per input.
    p: Vec<f64>,
    /// \[q; u\] at `t`.
    y: Vec<f64>,
    /// Time reached \[s\].
    t: f64,
    /// Every output column of the system at `t` (SI × the output's scale, as in the CSV).
    outs: Vec<f64>,
}

impl Exported {
    /// Prepares analysis `analysis` of `c` (a `simulate` analysis the FMU can run, see
    /// [`super::exportable`]) with the back end `backend`: its equations compiled once.
    pub fn new(compiled: Compiled, analysis: usize, backend: Backend) -> Result<Exported, Diagnostics> {
        let (a, sim) = simulation(&compiled, analysis)?;
        if let Some(d) = super::exportable(&compiled, analysis) {
            return Err(crate::analysis::one(d));
        }
        let variant = sim_kind::variant(&compiled, a, sim)?;
        let b = match &variant {
            Some(v) => v,
            None => start::built(&compiled, a)?,
        };
        let code = sim_kind::case_code(a, sim, b, backend)?;
        let variables = variables::of(&compiled, analysis, b)?;
        let n_inputs = b.model.inputs.len();
        Ok(Exported { compiled, analysis, variant, code, variables, fixed: Vec::new(), inputs: vec![0.0; n_inputs], rtol: None })
    }

    fn built(&self) -> &Built {
        let a = &self.compiled.program.analyses[self.analysis];
        match &self.variant {
            Some(v) => v,
            // `new` found it built.
            None => self.compiled.model(a.model).unwrap_or_else(|| unreachable!("checked in Exported::new")),
        }
    }
}

impl From<Exported> for CoSim {
    fn from(ex: Exported) -> CoSim {
        CoSim { ex, run: None }
    }
}

impl CoSim {
    /// Prepares analysis `analysis` of `c` with the back end `backend` ([`Exported::new`]).
    pub fn new(compiled: Compiled, analysis: usize, backend: Backend) -> Result<CoSim, Diagnostics> {
        Exported::new(compiled, analysis, backend).map(CoSim::from)
    }

    /// Integrates with relative tolerance `rtol` instead of the analysis' (the importer's
    /// `tolerance`); a fixed-step integrator takes its steps regardless.
    pub fn set_tolerance(&mut self, rtol: f64) -> Result<(), String> {
        if !(rtol.is_finite() && rtol > 0.0) {
            return Err(format!("a relative tolerance of {rtol} cannot be used: it must be a positive number"));
        }
        self.ex.rtol = Some(rtol);
        Ok(())
    }

    /// The FMI variables, value reference = index.
    pub fn variables(&self) -> &[Variable] {
        &self.ex.variables
    }

    /// The time reached \[s\] (0 before initialization).
    pub fn time(&self) -> f64 {
        self.run.as_ref().map_or(0.0, |r| r.t)
    }

    /// Sets variable `vr` to `value`: a parameter before [`CoSim::initialize`], an input at
    /// any time (it acts from the next step on). `Err`: why it cannot be set.
    pub fn set(&mut self, vr: usize, value: f64) -> Result<(), String> {
        let Some(v) = self.ex.variables.get(vr) else { return Err(format!("no variable has value reference {vr}")) };
        if !value.is_finite() {
            return Err(format!("`{}` cannot be set to {value}: not a finite number", v.name));
        }
        match v.role {
            Role::Parameter(i) if v.settable => {
                if self.run.is_some() {
                    return Err(format!("parameter `{}` is fixed: it can be set only before initialization ends", v.name));
                }
                self.ex.fixed.retain(|&(j, _)| j != i);
                self.ex.fixed.push((i, value / v.scale));
                Ok(())
            }
            Role::Input(k) => {
                let si = value / v.scale;
                self.ex.inputs[k] = si;
                let param = self.ex.built().model.inputs[k].param;
                if let Some(r) = self.run.as_mut() {
                    r.p[param] = si;
                    r.dy.set_param(param, si);
                }
                Ok(())
            }
            _ => Err(format!("`{}` is {} and cannot be set", v.name, v.role.describe())),
        }
    }

    /// The value of variable `vr` (in its FMI unit: the output's display unit, SI for the
    /// rest). Outputs are known once initialized.
    pub fn get(&self, vr: usize) -> Result<f64, String> {
        let Some(v) = self.ex.variables.get(vr) else { return Err(format!("no variable has value reference {vr}")) };
        match (v.role, &self.run) {
            (Role::Time, r) => Ok(r.as_ref().map_or(0.0, |r| r.t)),
            (Role::Parameter(i), Some(r)) => Ok(r.p[i] * v.scale),
            (Role::Parameter(i), None) => Ok(self.ex.fixed.iter().find(|f| f.0 == i).map_or(v.start.unwrap_or(0.0), |f| f.1 * v.scale)),
            (Role::Input(k), _) => Ok(self.ex.inputs[k] * v.scale),
            (Role::Output(col), Some(r)) => Ok(r.outs[col]),
            (Role::Output(_), None) => Err(format!("output `{}` is known only after initialization", v.name)),
        }
    }

    /// The start of the run with the parameters and inputs set: the parameter values checked,
    /// the initial state assembled (and the static equilibrium solved for `start =
    /// equilibrium`), the outputs at t = 0.
    pub fn initialize(&mut self) -> Result<(), Diagnostics> {
        let (a, sim) = simulation(&self.ex.compiled, self.ex.analysis)?;
        let program = &self.ex.compiled.program;
        let hm = &program.models[a.model];
        let b = self.ex.built();
        let pr = start::prepare_with(program, hm, b, &sim.sets, &self.ex.fixed, &sim.initial)?;
        let implicit_method = sim.solver.method.is_implicit();
        if let Some(d) = start::initial_check(b, &pr, implicit_method) {
            return Err(crate::analysis::one(d));
        }
        let residual = sim.solver.method.is_implicit() || sim.start == hir::Start::Equilibrium;
        let tapes = if residual { start::residual_tapes(b)? } else { &b.tapes };
        let mut dy = Dynamics::with_code(&b.system, tapes, &self.ex.code, &pr.p).map_err(|e| sim_kind::jit_diagnostic(a, e))?;
        pr.configure(&mut dy);
        let mut p = pr.p.clone();
        p.resize(b.system.np, 0.0);
        for (k, input) in b.model.inputs.iter().enumerate() {
            p[input.param] = self.ex.inputs[k];
            dy.set_param(input.param, self.ex.inputs[k]);
        }
        let mut y = pr.y0.clone();
        if sim.start == hir::Start::Equilibrium {
            sim_kind::equilibrium_start(&mut dy, b, &mut y, &sim.turning, sim.steady)?;
        }
        let outs = vec![0.0; b.system.columns.len()];
        let mut run = Run { dy, p, y, t: 0.0, outs };
        advance(&mut run, b, sim, self.ex.rtol, 0.0).map_err(crate::analysis::one)?;
        self.run = Some(run);
        Ok(())
    }

    /// Integrates from the time reached over `h` seconds with the inputs held. `Err`: the
    /// run stopped (the state stays at the last communication point).
    pub fn step(&mut self, h: f64) -> Result<(), Diagnostic> {
        let (a, sim) = simulation(&self.ex.compiled, self.ex.analysis).map_err(first)?;
        if !(h.is_finite() && h > 0.0) {
            return Err(Diagnostic::error(Code::InternalError, format!("a communication step of {h} s cannot be taken"))
                .at(a.span, "in this analysis"));
        }
        let Some(mut run) = self.run.take() else {
            return Err(Diagnostic::error(Code::InternalError, "a step was asked before initialization").at(a.span, "in this analysis"));
        };
        let b = self.ex.built();
        let saved = (run.y.clone(), run.outs.clone());
        let result = advance(&mut run, b, sim, self.ex.rtol, h);
        if result.is_err() {
            (run.y, run.outs) = saved;
        }
        self.run = Some(run);
        result
    }
}

/// The `simulate` settings of analysis `i`.
fn simulation(c: &Compiled, i: usize) -> Result<(&hir::Analysis, &hir::Simulate), Diagnostics> {
    let a = &c.program.analyses[i];
    match &a.kind {
        AnalysisKind::Simulate(sim) => Ok((a, sim)),
        _ => Err(crate::analysis::one(super::not_a_simulation(c, i))),
    }
}

/// The first diagnostic of a list.
fn first(mut d: Diagnostics) -> Diagnostic {
    d.list.remove(0)
}

/// Integrates `run` over `h` seconds (`h = 0`: only the outputs at the state), as the
/// analysis' integrator would over that stretch of its run; the outputs at the end, checked
/// finite.
fn advance(run: &mut Run, b: &Built, sim: &hir::Simulate, rtol: Option<f64>, h: f64) -> Result<(), Diagnostic> {
    let (settings, implicit) = sim_kind::integrator(sim);
    let mut control = settings.control;
    control.rtol = rtol.unwrap_or(control.rtol);
    control.t_end = h;
    control.max_step = control.max_step.min(h.max(f64::MIN_POSITIVE));
    control.first_step = control.first_step.map(|f| f.min(h));
    let (sys, nq) = (&b.system, b.system.nq);
    run.dy.time_offset = run.t;
    run.dy.arm_guards(sys, &run.p, &run.y);
    let mut end: Option<Vec<f64>> = None;
    let outs = &mut run.outs;
    let failure = match implicit {
        Some(method) => {
            let mut sample = |dy: &mut Dynamics, s: crate::solve::gen_alpha::Sample| {
                dy.outputs_with(s.t, s.y, s.udot, s.lambda, outs);
                end = Some(s.y.to_vec());
            };
            let mut watch = Watch::none();
            let (_, result) = match method {
                Implicit::GenAlpha(mut g) => {
                    g.control = control;
                    crate::solve::gen_alpha::integrate(&mut run.dy, sys, &run.y, &g, &[h], &mut watch, &mut sample)
                }
                Implicit::Bdf(mut s) => {
                    s.control = control;
                    crate::solve::bdf::integrate(&mut run.dy, sys, &run.y, &s, &[h], &mut watch, &mut sample)
                }
            };
            result.err().map(|(reason, _)| reason)
        }
        None => {
            let mut ydot = vec![0.0; run.y.len()];
            let s = rk::Settings { method: settings.method, control };
            let (_, result) = rk::integrate(&mut run.dy, &run.y, &s, &[h], |dy, t, y| {
                if dy.rhs(t, y, &mut ydot).is_err() {
                    ydot.iter_mut().for_each(|v| *v = f64::NAN);
                }
                dy.outputs(t, y, &ydot[nq..nq + sys.nu], outs);
                end = Some(y.to_vec());
            });
            result.err()
        }
    };
    run.dy.time_offset = 0.0;
    if let Some(reason) = failure {
        let mut d = crate::solve::stop_diagnostic(sys, &b.model, &reason);
        d.message = format!("{} (in the communication step from t = {} s)", d.message, run.t);
        return Err(d);
    }
    let Some(y) = end else {
        return Err(Diagnostic::error(Code::InternalError, format!("the integrator delivered no state at t = {} s", run.t + h)));
    };
    run.y = y;
    run.t += h;
    if let Some(c) = run.outs.iter().position(|v| !v.is_finite()) {
        return Err(Diagnostic::error(
            Code::NonFiniteOutput,
            format!("output `{}` is not a finite number at t = {} s", sys.columns[c].name, run.t),
        )
        .hint("check the output's expression for values outside a function's domain"));
    }
    Ok(())
}

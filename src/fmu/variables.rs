//! The variables an FMU of a `simulate` analysis exposes, in value-reference order: `time`,
//! the model's parameters, its inputs and the outputs the analysis records.

use crate::analysis::compiled::Built;
use crate::analysis::{simulate::record_columns, Compiled};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::eqn::{Node, Var};
use crate::sema::hir::AnalysisKind;
use crate::sema::units::{self, Dim};

/// What a variable is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The independent variable, t \[s\].
    Time,
    /// Parameter `i` of the model (`hir::Model::params`).
    Parameter(usize),
    /// Input `k` of the model (`model::Model::inputs`).
    Input(usize),
    /// Result column `i` of the system (`formulate::System::columns`).
    Output(usize),
}

impl Role {
    /// For messages: "an output".
    pub fn describe(self) -> &'static str {
        match self {
            Role::Time => "the time",
            Role::Parameter(_) => "a parameter computed from other parameters",
            Role::Input(_) => "an input",
            Role::Output(_) => "an output",
        }
    }
}

/// One FMI variable (a `Float64`).
#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub role: Role,
    /// Its unit as mbdc prints it (`m/s^2`, `g`, `deg/s`); empty for a pure number.
    pub unit: String,
    /// Its start value (parameters: the model's value in the analysis; inputs: 0).
    pub start: Option<f64>,
    /// A parameter an importer may set (`causality = parameter`); false for one whose value
    /// is computed from others (`calculatedParameter`).
    pub settable: bool,
    /// FMI value = SI value × scale (1 but for outputs shown `as UNIT`; outputs are computed
    /// in their unit already).
    pub scale: f64,
    pub description: String,
}

/// The variables of analysis `i` (a `simulate` analysis) running on `b`; E0708 when two would
/// share a name.
pub fn of(c: &Compiled, i: usize, b: &Built) -> Result<Vec<Variable>, Diagnostics> {
    let a = &c.program.analyses[i];
    let AnalysisKind::Simulate(sim) = &a.kind else { return Err(crate::analysis::one(super::not_a_simulation(c, i))) };
    let hm = &c.program.models[a.model];
    let dag = &c.program.dag;
    let values = crate::model::param_values_with(dag, &hm.params, &sim.sets, &[]).map_err(crate::analysis::one)?;
    let mut vars = vec![Variable {
        name: "time".into(),
        role: Role::Time,
        unit: "s".into(),
        start: None,
        settable: false,
        scale: 1.0,
        description: "simulation time".into(),
    }];
    for (k, p) in hm.params.iter().enumerate() {
        let expr = sim.sets.iter().rev().find(|s| s.param == k).map_or(p.default, |s| s.value);
        let derived = dag.cone(&[expr]).iter().any(|id| matches!(dag.node(*id), Node::Var(Var::P(_))));
        vars.push(Variable {
            name: p.name.clone(),
            role: Role::Parameter(k),
            unit: unit_of(p.dim),
            start: Some(values[k]),
            settable: !derived,
            scale: 1.0,
            description: if derived {
                format!("parameter `{}` (computed from other parameters)", p.name)
            } else {
                format!("parameter `{}`", p.name)
            },
        });
    }
    for (k, input) in b.model.inputs.iter().enumerate() {
        vars.push(Variable {
            name: input.name.clone(),
            role: Role::Input(k),
            unit: input.unit.clone(),
            start: Some(0.0),
            settable: false,
            scale: 1.0,
            description: format!("input `{}`: added to its `value` expression", input.name),
        });
    }
    for col in record_columns(b, hm, sim) {
        let column = &b.system.columns[col];
        vars.push(Variable {
            name: column.name.clone(),
            role: Role::Output(col),
            unit: if column.unit == "1" { String::new() } else { column.unit.clone() },
            start: None,
            settable: false,
            scale: 1.0,
            description: format!("output `{}`", column.name),
        });
    }
    let mut seen = std::collections::HashMap::new();
    for v in &vars {
        if let Some(other) = seen.insert(v.name.as_str(), v.role) {
            let d = Diagnostic::error(
                Code::FmuUnsupported,
                format!(
                    "the FMU of `{}` would have two variables named `{}` ({} and {})",
                    a.name,
                    v.name,
                    other.describe(),
                    v.role.describe()
                ),
            )
            .at(a.span, "this analysis")
            .hint("rename the parameter, input or output so that every name is unique (FMI names one variable per name)");
            return Err(crate::analysis::one(d));
        }
    }
    Ok(vars)
}

/// The SI unit of a dimension as mbdc prints it; empty for a pure number.
fn unit_of(dim: Dim) -> String {
    let u = dim.si_unit();
    if u == "1" {
        String::new()
    } else {
        u
    }
}

/// A unit as FMI defines it: the exponents of the SI base units (kg, m, s, K, rad) and the
/// factor to them (value in SI = factor × value in the unit). `None` for a text that is not a
/// product of known units (`N*m/rad`, `m/s^2`, `kg*m^2`, `g`, `deg/s`, `m/(s*rad)` are).
pub fn base_units(unit: &str) -> Option<(f64, Dim)> {
    let (num, den) = match unit.split_once('/') {
        Some((n, d)) => (n, d.trim_start_matches('(').trim_end_matches(')')),
        None => (unit, ""),
    };
    let mut factors = Vec::new();
    for (part, sign) in [(num, 1), (den, -1)] {
        for f in part.split('*').filter(|f| !f.is_empty() && *f != "1") {
            let (name, exp) = match f.split_once('^') {
                Some((n, e)) => (n, e.parse::<i32>().ok()?),
                None => (f, 1),
            };
            factors.push((name, sign * exp));
        }
    }
    units::evaluate(&factors).ok().map(|u| (u.factor, u.dim))
}

//! `modelDescription.xml` of an FMU (FMI 3.0, co-simulation): the variables of
//! [`super::variables`] as `Float64`, their units by SI base-unit exponents, the default
//! experiment of the analysis.

use super::variables::{base_units, Role, Variable};
use crate::sema::hir;
use std::fmt::Write;

/// What the description says besides the variables.
pub struct Header<'a> {
    pub model_name: &'a str,
    pub model_identifier: &'a str,
    pub token: &'a str,
    pub description: &'a str,
    pub sim: &'a hir::Simulate,
}

/// XML text with `&`, `<`, `>` and `"` escaped, for attribute values.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            c if (c as u32) < 0x20 => o.push(' '),
            c => o.push(c),
        }
    }
    o
}

/// A number as XML Schema's `xs:double` reads it, to the last bit.
fn num(v: f64) -> String {
    format!("{v:?}").replace("inf", "INF")
}

/// The `<Unit>` definitions of every unit the variables use.
fn unit_definitions(vars: &[Variable]) -> String {
    let mut names: Vec<&str> = vars.iter().map(|v| v.unit.as_str()).filter(|u| !u.is_empty()).collect();
    names.sort_unstable();
    names.dedup();
    let mut s = String::new();
    for name in names {
        let Some((factor, dim)) = base_units(name) else { continue };
        let mut attrs = String::new();
        for (key, e) in [("kg", dim.mass), ("m", dim.length), ("s", dim.time), ("K", dim.temperature), ("rad", dim.angle)] {
            if e != 0 {
                let _ = write!(attrs, " {key}=\"{e}\"");
            }
        }
        if factor != 1.0 {
            let _ = write!(attrs, " factor=\"{}\"", num(factor));
        }
        let _ = writeln!(s, "    <Unit name=\"{}\">\n      <BaseUnit{attrs}/>\n    </Unit>", esc(name));
    }
    s
}

/// One `<Float64 …/>` variable at value reference `vr`.
fn variable(vr: usize, v: &Variable) -> String {
    let (causality, variability) = match v.role {
        Role::Time => ("independent", "continuous"),
        Role::Parameter(_) if v.settable => ("parameter", "fixed"),
        Role::Parameter(_) => ("calculatedParameter", "fixed"),
        Role::Input(_) => ("input", "continuous"),
        Role::Output(_) => ("output", "continuous"),
    };
    let mut s = format!(
        "    <Float64 name=\"{}\" valueReference=\"{vr}\" description=\"{}\" causality=\"{causality}\" variability=\"{variability}\"",
        esc(&v.name),
        esc(&v.description)
    );
    if matches!(v.role, Role::Parameter(_)) && !v.settable {
        s.push_str(" initial=\"calculated\"");
    }
    if !v.unit.is_empty() && base_units(&v.unit).is_some() {
        let _ = write!(s, " unit=\"{}\"", esc(&v.unit));
    }
    if let (Some(start), true) = (v.start, !matches!(v.role, Role::Parameter(_)) || v.settable) {
        let _ = write!(s, " start=\"{}\"", num(start));
    }
    s.push_str("/>\n");
    s
}

/// The text of `modelDescription.xml`.
pub fn xml(h: &Header, vars: &[Variable]) -> String {
    let sim = h.sim;
    let step = sim.record_every.unwrap_or(sim.duration / 1000.0);
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        s,
        "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"{}\" instantiationToken=\"{}\" description=\"{}\" generationTool=\"mbdc {}\" variableNamingConvention=\"flat\">",
        esc(h.model_name),
        esc(h.token),
        esc(h.description),
        env!("CARGO_PKG_VERSION")
    );
    // A fixed-step implicit integrator says its step; the step-size controlled ones have none.
    let fixed = match sim.solver.step.filter(|_| sim.solver.method.is_implicit()) {
        Some(h) => format!(" fixedInternalStepSize=\"{}\"", num(h)),
        None => String::new(),
    };
    let _ = writeln!(
        s,
        "  <CoSimulation modelIdentifier=\"{}\" canHandleVariableCommunicationStepSize=\"true\"{fixed} canReturnEarlyAfterIntermediateUpdate=\"false\" canGetAndSetFMUState=\"false\" canSerializeFMUState=\"false\" providesIntermediateUpdate=\"false\" hasEventMode=\"false\"/>",
        esc(h.model_identifier),
    );
    let units = unit_definitions(vars);
    if !units.is_empty() {
        let _ = write!(s, "  <UnitDefinitions>\n{units}  </UnitDefinitions>\n");
    }
    let _ = writeln!(
        s,
        "  <DefaultExperiment startTime=\"0.0\" stopTime=\"{}\" tolerance=\"{}\" stepSize=\"{}\"/>",
        num(sim.duration),
        num(sim.solver.rtol),
        num(step)
    );
    s.push_str("  <ModelVariables>\n");
    for (vr, v) in vars.iter().enumerate() {
        s.push_str(&variable(vr, v));
    }
    s.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    for (vr, v) in vars.iter().enumerate() {
        if matches!(v.role, Role::Output(_)) {
            let _ = writeln!(s, "    <Output valueReference=\"{vr}\"/>");
        }
    }
    for (vr, v) in vars.iter().enumerate() {
        if matches!(v.role, Role::Output(_)) || (matches!(v.role, Role::Parameter(_)) && !v.settable) {
            let _ = writeln!(s, "    <InitialUnknown valueReference=\"{vr}\"/>");
        }
    }
    s.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    s
}

//! `DIR/NAME.json`: what a sweep ran — its analysis and design, the table's columns, the
//! cases that gave results and the codes of those that failed, and the builds of the model
//! (one per distinct set of swept compile-time arguments) with the cases each ran.

use super::Runner;
use crate::analysis::Compiled;
use crate::sema::hir::{self, AnalysisKind};
use crate::sweep::table::{Rows, OK};

/// One build of the model a sweep's cases ran on.
#[derive(Clone, Debug, serde::Serialize)]
pub(super) struct Build {
    /// The model as written with its arguments: `Wing(modes = 6)`, or the model's name.
    pub model: String,
    /// The swept arguments' values (SI; a boolean as 0 or 1), in the table's order.
    pub arguments: Vec<f64>,
    /// How many of the sweep's cases (all shards) run on it.
    pub cases: usize,
    /// Seconds the sweep took to build and compile it; absent where the compiler built it
    /// with the file (one model) or the elaborator did (a mode set).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub build_s: Option<f64>,
}

impl Runner {
    /// The builds the cases run on: one per model variant, or the one compiled model.
    pub(super) fn builds(&self, c: &Compiled, s: &hir::Sweep) -> Vec<Build> {
        let base = &c.program.analyses[s.base];
        if s.variants.is_empty() {
            return vec![Build {
                model: c.program.models[base.model].name.clone(),
                arguments: Vec::new(),
                cases: s.cases.len(),
                build_s: None,
            }];
        }
        let np = s.params.len();
        s.variants
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let cases =
                    s.cases.iter().filter(|k| k.values[np..].iter().zip(&v.values).all(|(a, b)| a.to_bits() == b.to_bits())).count();
                let build_s = match self {
                    Runner::Simulate(runs) => runs.get(i).map(|r| r.build_s),
                    _ => None,
                };
                Build { model: v.display.clone(), arguments: v.values.clone(), cases, build_s }
            })
            .collect()
    }
}

/// The sweep's record as JSON text.
pub(super) fn json(c: &Compiled, a: &hir::Analysis, s: &hir::Sweep, rows: &Rows, builds: &[Build]) -> String {
    let base = &c.program.analyses[s.base];
    let kind = match &base.kind {
        AnalysisKind::Simulate(_) => "simulate",
        AnalysisKind::Equilibrium(_) => "equilibrium",
        AnalysisKind::Modes(_) => "modes",
        AnalysisKind::Linearize(_) => "linearize",
        AnalysisKind::Campbell(_) => "campbell",
        AnalysisKind::Floquet(_) => "floquet",
        AnalysisKind::Sweep(_) => "sweep",
    };
    let hm = &c.program.models[a.model];
    let named = |name: &str, unit: &str| serde_json::json!({ "name": name, "unit": unit });
    let parameters: Vec<_> = s.params.iter().map(|&p| named(&hm.params[p].name, &hm.params[p].dim.si_unit())).collect();
    let arguments: Vec<_> = s.arguments.iter().map(|g| named(&g.name, &g.unit)).collect();
    let layout = &rows.layout;
    let first = 2 + layout.params;
    let results: Vec<_> = layout.header[first..first + layout.results]
        .iter()
        .map(|cell| {
            let (n, u) = cell.split_once(" [").map_or((cell.as_str(), ""), |(n, u)| (n, u.trim_end_matches(']')));
            named(n, u)
        })
        .collect();
    // The codes of the failed cases, in code order, with how many cases failed with each.
    let mut failures = std::collections::BTreeMap::<String, usize>::new();
    for r in &rows.rows {
        if let Some(status) = r.last().filter(|st| *st != OK) {
            *failures.entry(status.clone()).or_default() += 1;
        }
    }
    let failed: usize = failures.values().sum();
    let v = serde_json::json!({
        "sweep": a.name,
        "analysis": base.name,
        "kind": kind,
        "design": s.design,
        "cases": rows.rows.len(),
        "ok": rows.rows.len() - failed,
        "failed": failed,
        "failures": failures,
        "parameters": parameters,
        "arguments": arguments,
        "results": results,
        "builds": builds,
    });
    let mut text = serde_json::to_string_pretty(&v).unwrap_or_default();
    text.push('\n');
    text
}

//! The cases of a sweep over an eigenvalue analysis: a `linearize` analysis' linear model, a
//! `campbell` diagram or a `modes` analysis' mode set per case, and the row's figures from
//! its modes — natural and damped frequencies, damping ratios, the count of growing modes
//! and the largest real part.
//!
//! A linear model's parameters are symbolic, so every case evaluates the one compiled
//! model; a mode set is computed from constants when the model is elaborated, so its cases
//! are the model variants of the swept compile-time arguments, one per distinct value.

use super::Cell;
use crate::analysis::campbell::campbell_fixed;
use crate::analysis::linearize::{linear_model_with, Mode};
use crate::analysis::modes::modes_of;
use crate::analysis::{one, Compiled};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::post::campbell::CampbellReport;
use crate::post::modes::ModesReport;
use crate::sema::hir::{self, AnalysisKind, EigenFigure, SweepQuantity};
use crate::solve::linear::EigenMode;
use std::f64::consts::TAU;

/// How an eigenvalue sweep runs its cases.
pub(super) enum EigenRun {
    Linearize,
    Campbell,
    /// The modes analysis on each model variant, in `Sweep::variants` order.
    Modes(Vec<hir::Analysis>),
}

impl EigenRun {
    /// The runner of sweep `s`, if its base analysis is an eigenvalue analysis.
    pub(super) fn new(c: &Compiled, s: &hir::Sweep) -> Option<EigenRun> {
        let base = &c.program.analyses[s.base];
        match &base.kind {
            AnalysisKind::Linearize(_) => Some(EigenRun::Linearize),
            AnalysisKind::Campbell(_) => Some(EigenRun::Campbell),
            AnalysisKind::Modes(_) => Some(EigenRun::Modes(
                s.variants
                    .iter()
                    .map(|v| hir::Analysis { name: base.name.clone(), span: base.span, model: v.model, kind: v.kind.clone() })
                    .collect(),
            )),
            _ => None,
        }
    }

    /// Case `k`'s results, its swept parameters `fixed` (parameter, SI value).
    pub(super) fn case(&self, c: &Compiled, s: &hir::Sweep, k: usize, fixed: &[(usize, f64)]) -> Result<Vec<Cell>, Diagnostics> {
        let base = &c.program.analyses[s.base];
        match (self, &base.kind) {
            (EigenRun::Linearize, AnalysisKind::Linearize(la)) => {
                let r = linear_model_with(c, base, la, &[], fixed, Mode::Run)?;
                Ok(linear_cells(s, &r.modes))
            }
            (EigenRun::Campbell, _) => Ok(campbell_cells(s, &campbell_fixed(c, s.base, fixed, false)?)),
            (EigenRun::Modes(variants), _) => {
                // The variant of the case's argument values (every value is a variant's).
                let values = &s.cases[k].values[s.params.len()..];
                let which = s.variants.iter().position(|v| v.values.iter().zip(values).all(|(a, b)| a.to_bits() == b.to_bits()));
                match which.and_then(|i| variants.get(i)) {
                    Some(a) => Ok(modes_cells(s, &modes_of(c, a)?)),
                    None => Ok(modes_cells(s, &modes_of(c, base)?)),
                }
            }
            _ => Err(one(Diagnostic::error(Code::InternalError, "a sweep's linear model is not a linearization").at(base.span, "here"))),
        }
    }
}

/// Re λ above which a mode grows, for a spectrum whose largest |λ| is `scale` \[1/s\]: the
/// eigensolver's round-off is a few ε‖A‖, so an undamped mode's Re λ is ±1e-13·|λ| rather
/// than 0; 1e-9 of the spectrum's scale (at least 1e-9 1/s) lies far above that and far below
/// any growth that matters (a doubling in 22 years at 1e-9 1/s).
fn growth_floor(scale: f64) -> f64 {
    1e-9 * scale.max(1.0)
}

/// The figure of mode `mode` (from 1) given its frequency |λ|/2π and damping ratio; NaN
/// (an empty cell) when the analysis has no such mode or it has no damping ratio.
fn mode_figure(f: &EigenFigure, hz: Option<f64>, zeta: Option<f64>) -> f64 {
    match f {
        EigenFigure::Frequency { .. } => hz.unwrap_or(f64::NAN),
        EigenFigure::Damping { .. } => zeta.unwrap_or(f64::NAN),
        // Im λ/2π = ω_n √(1 − ζ²)/2π; an overdamped (real) λ has none.
        EigenFigure::DampedFrequency { .. } => match (hz, zeta) {
            (Some(h), Some(z)) => h * (1.0 - z * z).max(0.0).sqrt(),
            (Some(h), None) => h,
            _ => f64::NAN,
        },
        EigenFigure::Unstable | EigenFigure::MaxReal => f64::NAN,
    }
}

/// The mode (from 1) and speed of a per-mode figure.
fn which(f: &EigenFigure) -> Option<(usize, Option<usize>)> {
    match f {
        EigenFigure::Frequency { mode, speed } | EigenFigure::DampedFrequency { mode, speed } | EigenFigure::Damping { mode, speed } => {
            Some((*mode, *speed))
        }
        EigenFigure::Unstable | EigenFigure::MaxReal => None,
    }
}

/// The row's cells for each result of `s` from `cell` of its eigenvalue figure.
fn cells(s: &hir::Sweep, mut cell: impl FnMut(&EigenFigure) -> f64) -> Vec<Cell> {
    s.results.iter().map(|r| Cell::Number(if let SweepQuantity::Eigen(f) = &r.quantity { cell(f) } else { f64::NAN })).collect()
}

/// A linear model's figures: mode k of its eigenvalue table (rigid modes first, then by
/// natural frequency), the exact damped frequency Im λ/2π.
fn linear_cells(s: &hir::Sweep, modes: &[EigenMode]) -> Vec<Cell> {
    let scale = modes.iter().map(|m| m.natural_frequency_hz * TAU).fold(0.0, f64::max);
    let floor = growth_floor(scale);
    let elastic = || modes.iter().filter(|m| !m.rigid);
    cells(s, |f| match f {
        EigenFigure::Unstable => elastic().filter(|m| m.real > floor).count() as f64,
        EigenFigure::MaxReal => elastic().map(|m| m.real).fold(f64::NAN, f64::max),
        EigenFigure::DampedFrequency { mode, .. } => modes.get(mode - 1).map_or(f64::NAN, |m| m.damped_frequency_hz),
        _ => {
            let m = which(f).and_then(|(k, _)| modes.get(k - 1));
            mode_figure(f, m.map(|m| m.natural_frequency_hz), m.and_then(|m| m.damping_ratio))
        }
    })
}

/// A Campbell diagram's figures: track k at a speed; growth over every speed (Re λ = −ζ ω_n).
fn campbell_cells(s: &hir::Sweep, r: &CampbellReport) -> Vec<Cell> {
    let point = |t: usize, i: usize| {
        let tr = r.modes.get(t)?;
        let hz = tr.frequency_hz.get(i).copied().filter(|h| h.is_finite())?;
        Some((hz, tr.damping_ratio.get(i).copied().filter(|z| z.is_finite())))
    };
    // Re λ of every tracked mode at every speed where it has a damping ratio (not rigid).
    let reals: Vec<(usize, f64)> = (0..r.modes.len())
        .flat_map(|t| (0..r.speeds.len()).filter_map(move |i| point(t, i).and_then(|(hz, z)| Some((t, -z? * hz * TAU)))))
        .collect();
    let scale = r.modes.iter().flat_map(|t| t.frequency_hz.iter()).filter(|h| h.is_finite()).fold(0.0, |m: f64, h| m.max(h * TAU));
    let floor = growth_floor(scale);
    cells(s, |f| match f {
        EigenFigure::Unstable => {
            let mut growing: Vec<usize> = reals.iter().filter(|(_, re)| *re > floor).map(|(t, _)| *t).collect();
            growing.dedup();
            growing.len() as f64
        }
        EigenFigure::MaxReal => reals.iter().map(|(_, re)| *re).fold(f64::NAN, f64::max),
        _ => match which(f) {
            Some((k, Some(i))) => {
                let p = point(k - 1, i);
                mode_figure(f, p.map(|p| p.0), p.and_then(|p| p.1))
            }
            _ => f64::NAN,
        },
    })
}

/// A mode set's figures: mode k's frequency and modal damping ratio.
fn modes_cells(s: &hir::Sweep, r: &ModesReport) -> Vec<Cell> {
    cells(s, |f| {
        let m = which(f).and_then(|(k, _)| r.modes.get(k - 1));
        mode_figure(f, m.map(|m| m.frequency_hz), m.and_then(|m| m.damping_ratio))
    })
}

//! The axes of the plots: a linear or logarithmic range with its tick positions and labels.
//!
//! One coordinate type serves both scales, so that the drawing code is written once. A
//! logarithmic axis spans whole decades, is labelled at the decades (`10⁻²`, `10³`) and has
//! minor ticks at 2…9 × 10ᵏ; a linear axis has ticks at 1, 2 or 5 × 10ᵏ steps.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use std::ops::Range;

/// Decades shown at most below the largest value on a logarithmic axis: a spectrum's bins
/// near zero (the mean removed, round-off) would otherwise stretch it over 30 decades.
pub const MAX_DECADES: f64 = 12.0;

/// An axis: its range in data units and its scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    /// Ends of the axis in data units (both > 0 on a logarithmic axis).
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

impl Axis {
    /// The axis over the finite values (positive only on a log axis), padded by 5 % on a
    /// linear axis, widened when flat, and extended to whole decades on a log axis.
    pub fn over(values: impl Iterator<Item = f64>, log: bool) -> Axis {
        let (lo, hi) = values
            .filter(|v| v.is_finite() && (!log || *v > 0.0))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        if lo > hi {
            return if log { Axis { lo: 1.0, hi: 10.0, log } } else { Axis { lo: 0.0, hi: 1.0, log } };
        }
        if log {
            let top = hi.log10().ceil();
            let bottom = lo.log10().floor().max(top - MAX_DECADES).min(top - 1.0);
            Axis { lo: 10f64.powf(bottom), hi: 10f64.powf(top), log }
        } else if hi - lo <= 1e-300 + 1e-12 * hi.abs() {
            let d = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
            Axis { lo: lo - d, hi: hi + d, log }
        } else {
            let pad = 0.05 * (hi - lo);
            Axis { lo: lo - pad, hi: hi + pad, log }
        }
    }

    /// A value in the axis' drawing space: log₁₀ on a logarithmic axis, itself otherwise
    /// (NaN for a value a log axis cannot show).
    pub fn to_view(&self, v: f64) -> f64 {
        if self.log {
            if v > 0.0 {
                v.log10()
            } else {
                f64::NAN
            }
        } else {
            v
        }
    }

    /// The inverse of [`Axis::to_view`].
    pub fn from_view(&self, s: f64) -> f64 {
        if self.log {
            10f64.powf(s)
        } else {
            s
        }
    }

    /// The axis' ends in drawing space.
    pub fn view(&self) -> (f64, f64) {
        (self.to_view(self.lo), self.to_view(self.hi))
    }

    /// The labelled (major) tick positions, at most about `max` of them.
    pub fn major(&self, max: usize) -> Vec<f64> {
        if self.log {
            let (a, b) = self.view();
            let (first, last) = (a.ceil() as i32, b.floor() as i32);
            let n = (last - first + 1).max(1) as usize;
            let every = n.div_ceil(max.max(1)).max(1) as i32;
            (first..=last).filter(|k| (k - first) % every == 0).map(|k| 10f64.powi(k)).collect()
        } else {
            let step = nice_step((self.hi - self.lo) / max.max(1) as f64);
            multiples(self.lo, self.hi, step)
        }
    }

    /// The minor tick positions (grid lines without labels): 2…9 × 10ᵏ on a log axis of up to
    /// six decades, a fifth (or half) of the major step on a linear one.
    pub fn minor(&self, max: usize) -> Vec<f64> {
        if self.log {
            let (a, b) = self.view();
            if b - a > 6.0 {
                return Vec::new();
            }
            let mut out = Vec::new();
            for k in a.floor() as i32..=b.ceil() as i32 {
                for m in 2..=9 {
                    let v = m as f64 * 10f64.powi(k);
                    if v >= self.lo * (1.0 - 1e-12) && v <= self.hi * (1.0 + 1e-12) {
                        out.push(v);
                    }
                }
            }
            out
        } else {
            let step = nice_step((self.hi - self.lo) / max.max(1) as f64);
            let mantissa = step / 10f64.powf(step.log10().floor());
            let minor = if (mantissa - 2.0).abs() < 1e-9 { step / 4.0 } else { step / 5.0 };
            multiples(self.lo, self.hi, minor)
        }
    }

    /// A tick's label: a decade as `10ⁿ` on a log axis, a short decimal otherwise.
    pub fn label(&self, v: f64) -> String {
        if self.log {
            decade(v.log10().round() as i32)
        } else {
            tick(v)
        }
    }
}

/// The smallest of 1, 2, 5 × 10ᵏ at least `raw`.
fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let e = 10f64.powf(raw.log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * e >= raw * (1.0 - 1e-9) {
            return m * e;
        }
    }
    10.0 * e
}

/// The multiples of `step` in [lo, hi] (snapped to zero near it).
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    if last < first || last - first > 10_000 {
        return Vec::new();
    }
    (first..=last).map(|k| if k == 0 { 0.0 } else { k as f64 * step }).collect()
}

/// `10ⁿ` with the exponent in superscript digits (DejaVu Sans has them).
pub fn decade(n: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(SUP[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// A linear axis' label: plain decimals between 1e-3 and 1e4, else `2.5e6` style.
pub fn tick(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || a < 1e-300 {
        "0".into()
    } else if (1e-3..1e4).contains(&a) {
        let s = format!("{v:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        // Mantissa to three decimals, renormalised when rounding reaches 10 (9.99999e-5).
        let mut e = a.log10().floor() as i32;
        let mut m = v / 10f64.powi(e);
        m = (m * 1000.0).round() / 1000.0;
        if m.abs() >= 10.0 {
            m /= 10.0;
            e += 1;
        }
        let m = format!("{m:.3}");
        let m = m.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{e}")
    }
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let (a, b) = self.view();
        let s = self.to_view(*value);
        let f = if s.is_finite() && b > a { (s - a) / (b - a) } else { 0.0 };
        (limit.0 as f64 + f * (limit.1 - limit.0) as f64).round() as i32
    }

    /// Major ticks for the labels and bold lines, major and minor ticks for the light grid.
    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        let n = hint.bold_points().clamp(2, 10);
        let mut points = self.major(n);
        if hint.weight().allow_light_points() {
            points.extend(self.minor(n));
        }
        points
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_are_decades() {
        let a = Axis::over([3e-4, 0.02, 7.5].into_iter(), true);
        assert_eq!((a.lo, a.hi), (1e-4, 10.0));
        let labels: Vec<String> = a.major(10).iter().map(|v| a.label(*v)).collect();
        assert_eq!(labels, ["10⁻⁴", "10⁻³", "10⁻²", "10⁻¹", "10⁰", "10¹"]);
        // Minor ticks 2…9 in each of the five decades.
        assert_eq!(a.minor(10).len(), 5 * 8);
        // Within one decade the axis still holds two labelled decades.
        let b = Axis::over([2.0, 3.0].into_iter(), true);
        assert_eq!((b.lo, b.hi), (1.0, 10.0));
        assert_eq!(b.major(10).len(), 2);
    }

    #[test]
    fn log_axes_are_bounded_and_thinned() {
        // A density of 1e-40 next to 1e2 is cut at 12 decades below the top.
        let a = Axis::over([1e-40, 1e2].into_iter(), true);
        assert_eq!((a.lo, a.hi), (1e-10, 1e2));
        let major = a.major(6);
        assert!(major.len() <= 7, "{major:?}");
        assert!(major.iter().all(|v| (v.log10() - v.log10().round()).abs() < 1e-12));
        assert!(a.minor(6).is_empty(), "no minor ticks over 12 decades");
    }

    #[test]
    fn decades_are_superscripts() {
        assert_eq!(decade(-2), "10⁻²");
        assert_eq!(decade(0), "10⁰");
        assert_eq!(decade(15), "10¹⁵");
    }

    #[test]
    fn linear_ticks_are_round() {
        let a = Axis { lo: -0.13, hi: 1.07, log: false };
        let labels: Vec<String> = a.major(6).iter().map(|v| a.label(*v)).collect();
        assert_eq!(labels, ["0", "0.2", "0.4", "0.6", "0.8", "1"]);
        assert_eq!(nice_step(0.3), 0.5);
        assert_eq!(nice_step(7.0), 10.0);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick(0.0), "0");
        assert_eq!(tick(0.001), "0.001");
        assert_eq!(tick(2.5), "2.5");
        assert_eq!(tick(100.0), "100");
        assert_eq!(tick(1e-7), "1e-7");
        assert_eq!(tick(1e-11), "1e-11");
        assert_eq!(tick(2.5e6), "2.5e6");
        assert_eq!(tick(-3e-5), "-3e-5");
        assert_eq!(tick(9.9999999e-6), "1e-5");
    }
}

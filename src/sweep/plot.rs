//! A sweep's plots (`plot = true`): each numeric result against each swept parameter, one
//! panel per parameter, as `DIR/NAME_RESULT.svg` and `.png` (drawn by `post::plot`).
//!
//! Over a grid the cases that share the other parameters' values are joined by a line (a
//! curve per combination of the others, named by their values, while there are few enough to
//! tell apart); any other design (a list, a case file, sampled cases) is a scatter of points.
//! Failed cases and empty cells are left out.

use crate::post::fmt_f64;
use crate::post::plot::{Chart, Panel, Series, Style};

/// A swept parameter or a result: its name and SI unit (empty: none).
#[derive(Clone, Debug)]
pub struct Quantity {
    pub name: String,
    pub unit: String,
}

/// Above this many curves in a panel the points are drawn as one scatter: a legend of
/// dozens of combinations is not read.
const MAX_CURVES: usize = 8;

/// The figure of result `result` (values per case, NaN where a case gave none) against the
/// swept parameters `params` (case `k`'s values `cases[k]`, in `params` order); `grid`: the
/// cases are a full grid, so lines join the cases that differ in one parameter.
pub fn chart(sweep: &str, params: &[Quantity], result: &Quantity, cases: &[Vec<f64>], values: &[f64], grid: bool) -> Chart {
    let mut panels = Vec::new();
    for (j, p) in params.iter().enumerate() {
        let ok: Vec<usize> = (0..cases.len()).filter(|&k| values.get(k).is_some_and(|v| v.is_finite())).collect();
        let mut series = Vec::new();
        if grid {
            // Cases with equal values of every other parameter form one curve, in case order.
            let mut groups: Vec<(Vec<u64>, Vec<usize>)> = Vec::new();
            for &k in &ok {
                let key: Vec<u64> = cases[k].iter().enumerate().filter(|&(i, _)| i != j).map(|(_, v)| v.to_bits()).collect();
                match groups.iter_mut().find(|(g, _)| *g == key) {
                    Some((_, members)) => members.push(k),
                    None => groups.push((key, vec![k])),
                }
            }
            if groups.len() <= MAX_CURVES {
                for (_, mut members) in groups {
                    members.sort_by(|&a, &b| cases[a][j].total_cmp(&cases[b][j]));
                    let name = curve_name(params, j, &cases[members[0]], &result.name);
                    let style = if members.len() == 1 { Style::Markers } else { Style::LineMarkers };
                    series.push(Series {
                        name,
                        x: members.iter().map(|&k| cases[k][j]).collect(),
                        y: members.iter().map(|&k| values[k]).collect(),
                        style,
                    });
                }
            }
        }
        if series.is_empty() {
            series.push(Series {
                name: result.name.clone(),
                x: ok.iter().map(|&k| cases[k][j]).collect(),
                y: ok.iter().map(|&k| values[k]).collect(),
                style: Style::Markers,
            });
        }
        panels.push(Panel {
            title: String::new(),
            x_label: label(p),
            y_label: label(result),
            legend_outside: series.len() > 1,
            series,
            ..Default::default()
        });
    }
    // One panel above the other: each is as wide as a lone panel, its legend beside it.
    Chart { title: format!("{sweep}: {} against the swept parameters", result.name), panels, columns: 1 }
}

/// The figure of a Campbell figure `result` of a sweep over the diagram's speeds `speeds`
/// (in the unit of `speed`): one curve per case (`values[k]`: case k's value at each speed,
/// NaN where it has none), named by its swept values `cases[k]` of `params`.
pub fn over_speeds(
    sweep: &str,
    params: &[Quantity],
    cases: &[Vec<f64>],
    speed: &Quantity,
    speeds: &[f64],
    result: &Quantity,
    values: &[Vec<f64>],
) -> Chart {
    let mut series = Vec::new();
    for (k, v) in values.iter().enumerate() {
        let ok: Vec<usize> = (0..speeds.len()).filter(|&i| v.get(i).is_some_and(|x| x.is_finite())).collect();
        if ok.is_empty() {
            continue;
        }
        let name = cases.get(k).map_or_else(|| format!("case {}", k + 1), |c| curve_name(params, usize::MAX, c, &result.name));
        series.push(Series {
            name,
            x: ok.iter().map(|&i| speeds[i]).collect(),
            y: ok.iter().map(|&i| v[i]).collect(),
            style: if ok.len() == 1 { Style::Markers } else { Style::LineMarkers },
        });
    }
    let panel = Panel {
        title: String::new(),
        x_label: label(speed),
        y_label: label(result),
        legend_outside: series.len() > 1,
        series,
        ..Default::default()
    };
    Chart { title: format!("{sweep}: {} over {}, one curve per case", result.name, speed.name), panels: vec![panel], columns: 1 }
}

/// A swept value in a legend: at most 6 significant digits (`0.0872665 rad` for 5°), which
/// tell the curves apart; the table has every digit.
fn legend_number(x: f64) -> String {
    fmt_f64(format!("{x:.5e}").parse().unwrap_or(x))
}

/// `name [unit]`, or the name alone without a unit.
fn label(q: &Quantity) -> String {
    if q.unit.is_empty() || q.unit == "1" {
        q.name.clone()
    } else {
        format!("{} [{}]", q.name, q.unit)
    }
}

/// A curve's legend: the other parameters' values (`m = 2 kg`), or the result's name when
/// only one parameter is swept.
fn curve_name(params: &[Quantity], j: usize, case: &[f64], result: &str) -> String {
    let others: Vec<String> = params
        .iter()
        .zip(case)
        .enumerate()
        .filter(|&(i, _)| i != j)
        .map(|(_, (p, v))| {
            if p.unit.is_empty() || p.unit == "1" {
                format!("{} = {}", p.name, legend_number(*v))
            } else {
                format!("{} = {} {}", p.name, legend_number(*v), p.unit)
            }
        })
        .collect();
    if others.is_empty() {
        result.to_string()
    } else {
        others.join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(name: &str, unit: &str) -> Quantity {
        Quantity { name: name.into(), unit: unit.into() }
    }

    /// A 3 × 2 grid: the panel of `k` has one curve per mass through the three stiffnesses
    /// (sorted by k), the panel of `m` one per stiffness; a failed case (NaN) is left out.
    #[test]
    fn a_grid_is_drawn_as_curves_over_each_parameter() {
        let cases: Vec<Vec<f64>> =
            [(100.0, 1.0), (100.0, 2.0), (200.0, 1.0), (200.0, 2.0), (400.0, 1.0), (400.0, 2.0)].iter().map(|&(k, m)| vec![k, m]).collect();
        let values = [1.0, 2.0, 3.0, f64::NAN, 5.0, 6.0];
        let c = chart("stiff", &[q("k", "N/m"), q("m", "kg")], &q("peak", "m"), &cases, &values, true);
        assert_eq!(c.panels.len(), 2);
        let k = &c.panels[0];
        assert_eq!((k.x_label.as_str(), k.y_label.as_str()), ("k [N/m]", "peak [m]"));
        assert_eq!(k.series.len(), 2);
        assert_eq!(k.series[0].name, "m = 1 kg");
        assert_eq!((k.series[0].x.clone(), k.series[0].y.clone()), (vec![100.0, 200.0, 400.0], vec![1.0, 3.0, 5.0]));
        assert_eq!((k.series[1].x.clone(), k.series[1].y.clone()), (vec![100.0, 400.0], vec![2.0, 6.0]));
        let m = &c.panels[1];
        assert_eq!(m.series.len(), 3);
        assert_eq!(m.series[1].name, "k = 200 N/m");
        assert_eq!((m.series[1].x.clone(), m.series[1].style), (vec![1.0], Style::Markers));
    }

    /// Sampled cases are a scatter of every case that gave a value.
    #[test]
    fn sampled_cases_are_a_scatter() {
        let cases = vec![vec![0.3], vec![0.1], vec![0.2]];
        let c = chart("mc", &[q("x0", "m")], &q("ratio", ""), &cases, &[3.0, 1.0, 2.0], false);
        let p = &c.panels[0];
        assert_eq!(p.y_label, "ratio");
        assert_eq!(p.series.len(), 1);
        assert_eq!(
            (p.series[0].x.clone(), p.series[0].y.clone(), p.series[0].style),
            (vec![0.3, 0.1, 0.2], vec![3.0, 1.0, 2.0], Style::Markers)
        );
    }
}

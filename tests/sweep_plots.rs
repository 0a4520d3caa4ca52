//! A sweep's plots (`plot = true`): each result against each swept parameter, the axes
//! labelled with names and units, the points where the table's values put them (read back
//! from the SVG through its own tick labels), lines over a grid and a scatter of sampled cases.

mod common;

use std::path::{Path, PathBuf};

fn mbdc(args: &[&str]) -> std::process::Output {
    common::mbdc(args)
}

fn tmpdir(name: &str) -> PathBuf {
    common::tmpdir("sweep-plots", name)
}

/// A mass m on a spring k released from 10 cm at rest: x(t) = x0 cos(√(k/m) t), so the first
/// minimum is at half the period, π√(m/k).
const OSCILLATOR: &str = "model Oscillator {
    gravity = [0, 0, 0] m/s^2
    param k = 100 N/m
    param m = 1 kg
    body bob: rigid { mass = m, inertia = [1, 1, 1] kg*m^2 }
    joint slide: prismatic(ground, bob, axis = x)
    spring_damper spring on slide { k = k }
    output travel = coordinate(slide)
}
simulate ring on Oscillator { duration = 0.5 s, record every 0.1 ms, rtol = 1e-11, atol = 1e-13, initial slide = 0.1 m }
";

fn sweep(dir: &Path, text: &str) -> PathBuf {
    let f = dir.join("osc.mbd");
    std::fs::write(&f, format!("{OSCILLATOR}{text}\n")).unwrap();
    let out = dir.join("out");
    let o = mbdc(&["sweep", f.to_str().unwrap(), "-o", out.to_str().unwrap(), "--backend", "interp"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// The SVG's text elements: (x, y, anchor, text).
fn texts(svg: &str) -> Vec<(f64, f64, String, String)> {
    svg.split("<text ")
        .skip(1)
        .filter_map(|t| {
            let attr = |name: &str| t.split(&format!("{name}=\"")).nth(1)?.split('"').next().map(str::to_string);
            let body = t.split_once('>')?.1.split("</text>").next()?.trim().to_string();
            Some((attr("x")?.parse().ok()?, attr("y")?.parse().ok()?, attr("text-anchor")?, body))
        })
        .collect()
}

/// The SVG's circles (markers): their centres in pixels.
fn circles(svg: &str) -> Vec<(f64, f64)> {
    svg.split("<circle ")
        .skip(1)
        .filter_map(|t| {
            let attr = |name: &str| t.split(&format!("{name}=\"")).nth(1)?.split('"').next()?.parse::<f64>().ok();
            Some((attr("cx")?, attr("cy")?))
        })
        .collect()
}

/// The polylines drawn in the first series' colour (plotters' #1F77B4) with two points or
/// more: the curves of the data (axes and ticks are black, a legend's swatch is one segment
/// away from the axes).
fn curves(svg: &str) -> Vec<Vec<(f64, f64)>> {
    svg.split("<polyline ")
        .skip(1)
        .filter(|t| t.split('>').next().is_some_and(|a| a.contains("stroke=\"#1F77B4\"")))
        .filter_map(|t| {
            let pts = t.split("points=\"").nth(1)?.split('"').next()?;
            let v: Vec<(f64, f64)> = pts
                .split_whitespace()
                .filter_map(|p| p.split_once(','))
                .filter_map(|(x, y)| Some((x.parse().ok()?, y.parse().ok()?)))
                .collect();
            (v.len() >= 2).then_some(v)
        })
        .collect()
}

/// The linear map pixel → value of one axis, from two of its tick labels (pixel, value).
fn axis(ticks: &[(f64, f64)]) -> impl Fn(f64) -> f64 {
    let (a, b) = (ticks[0], ticks[ticks.len() - 1]);
    move |px| a.1 + (px - a.0) * (b.1 - a.1) / (b.0 - a.0)
}

/// An axis' tick labels: (pixel, value).
type Ticks = Vec<(f64, f64)>;

/// The ticks of a lone panel: x labels (centred, on the lowest row of numbers) and y labels
/// (right-aligned), as (pixel, value).
fn ticks(svg: &str) -> (Ticks, Ticks) {
    let t = texts(svg);
    let numbers: Vec<(f64, f64, String, f64)> =
        t.iter().filter_map(|(x, y, a, s)| Some((*x, *y, a.clone(), s.parse::<f64>().ok()?))).collect();
    let bottom = numbers.iter().filter(|n| n.2 == "middle").map(|n| n.1).fold(f64::MIN, f64::max);
    let xs = numbers.iter().filter(|n| n.2 == "middle" && n.1 == bottom).map(|n| (n.0, n.3)).collect();
    let ys = numbers.iter().filter(|n| n.2 == "end").map(|n| (n.1, n.3)).collect();
    (xs, ys)
}

/// A grid over one parameter: `DIR/stiff_half_period.svg` and `.png` written, the axes
/// labelled `k [N/m]` and `half_period [s]`, and each marker, read back through the tick
/// labels, at (k, π√(m/k)) of its case — to 1.5 pixels of either axis (the SVG's whole
/// pixels), far finer than the curve's spread — joined by one line.
#[test]
fn a_grid_over_one_parameter_is_a_line_at_the_closed_form() {
    let d = tmpdir("grid");
    let out = sweep(
        &d,
        "sweep stiff on ring {
    grid = { k = [100, 150, 200, 300, 400] N/m }
    results = { half_period = time_of_min(travel) }
    plot = true
}",
    );
    assert!(out.join("stiff_half_period.png").is_file());
    let svg = std::fs::read_to_string(out.join("stiff_half_period.svg")).unwrap();
    let t = texts(&svg);
    for label in ["k [N/m]", "half_period [s]", "stiff: half_period against the swept parameters"] {
        assert_eq!(t.iter().filter(|x| x.3 == label).count(), 1, "{label}");
    }
    let (xs, ys) = ticks(&svg);
    let (fx, fy) = (axis(&xs), axis(&ys));
    let px_x = (xs[1].1 - xs[0].1) / (xs[1].0 - xs[0].0);
    let px_y = ((ys[1].1 - ys[0].1) / (ys[1].0 - ys[0].0)).abs();
    let points = circles(&svg);
    assert_eq!(points.len(), 5, "{points:?}");
    for ((cx, cy), k) in points.iter().zip([100.0, 150.0, 200.0, 300.0, 400.0]) {
        let half = std::f64::consts::PI / f64::sqrt(k);
        assert!((fx(*cx) - k).abs() <= 1.5 * px_x, "x {} for k = {k}", fx(*cx));
        assert!((fy(*cy) - half).abs() <= 1.5 * px_y, "y {} for half period {half}", fy(*cy));
    }
    // One curve through the points: a polyline of the grid's line, through every marker.
    let lines = curves(&svg);
    assert!(
        lines.iter().any(|l| points.iter().all(|p| l.iter().any(|q| (q.0 - p.0).abs() <= 1.0 && (q.1 - p.1).abs() <= 1.0))),
        "{lines:?}"
    );
}

/// Sampled cases (Monte Carlo over k and m) are a scatter in one panel per parameter: every
/// case is a marker of both panels, at its swept value and its result.
#[test]
fn sampled_cases_are_a_scatter_per_parameter() {
    let d = tmpdir("scatter");
    let out = sweep(
        &d,
        "sweep spread on ring {
    monte_carlo = { samples = 12, seed = 3, k = uniform(100 N/m, 400 N/m), m = uniform(1 kg, 2 kg) }
    results = { half_period = time_of_min(travel) }
    plot = true
}",
    );
    let table: Vec<Vec<f64>> = std::fs::read_to_string(out.join("spread.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').skip(2).take(3).map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(table.len(), 12);
    let svg = std::fs::read_to_string(out.join("spread_half_period.svg")).unwrap();
    let t = texts(&svg);
    for label in ["k [N/m]", "m [kg]"] {
        assert_eq!(t.iter().filter(|x| x.3 == label).count(), 1, "{label}");
    }
    assert_eq!(t.iter().filter(|x| x.3 == "half_period [s]").count(), 2, "one y axis per panel");
    assert!(curves(&svg).iter().all(|l| l.len() <= 2 && (l[0].1 - l[1].1).abs() < 1.0), "no line joins sampled cases: {:?}", curves(&svg));
    // The panels are stacked: the k panel above, the m panel below, each with its row of x
    // tick labels; the markers of a panel lie above its row.
    let numbers: Vec<(f64, f64, String, f64)> =
        t.iter().filter_map(|(x, y, a, s)| Some((*x, *y, a.clone(), s.parse::<f64>().ok()?))).collect();
    let mut rows: Vec<f64> = numbers.iter().filter(|n| n.2 == "middle").map(|n| n.1).collect();
    rows.sort_by(f64::total_cmp);
    rows.dedup();
    assert_eq!(rows.len(), 2, "{rows:?}");
    let points = circles(&svg);
    for (panel, (top, bottom)) in [(f64::MIN, rows[0]), (rows[0], rows[1])].into_iter().enumerate() {
        let xs: Vec<(f64, f64)> = numbers.iter().filter(|n| n.2 == "middle" && n.1 == bottom).map(|n| (n.0, n.3)).collect();
        let ys: Vec<(f64, f64)> = numbers.iter().filter(|n| n.2 == "end" && n.1 > top && n.1 < bottom).map(|n| (n.1, n.3)).collect();
        let (fx, fy) = (axis(&xs), axis(&ys));
        let px_x = (xs[1].1 - xs[0].1) / (xs[1].0 - xs[0].0);
        let px_y = ((ys[1].1 - ys[0].1) / (ys[1].0 - ys[0].0)).abs();
        let mine: Vec<(f64, f64)> = points.iter().copied().filter(|p| p.1 > top && p.1 < bottom).collect();
        // The cases' markers, in case order, then the legend's.
        assert_eq!(mine.len(), 13, "panel {panel}: {mine:?}");
        for (case, (cx, cy)) in table.iter().zip(&mine) {
            // The swept value of this panel (k, then m) and the closed-form half period.
            let half = std::f64::consts::PI * (case[1] / case[0]).sqrt();
            assert!((fx(*cx) - case[panel]).abs() <= 1.5 * px_x, "panel {panel}: x {} for {case:?}", fx(*cx));
            assert!((fy(*cy) - half).abs() <= 1.5 * px_y, "panel {panel}: y {} for {half}", fy(*cy));
            assert!((case[2] - half).abs() <= 0.5e-4 + 1e-12, "{case:?}: the table's value is the closed form to the 0.1 ms sampling");
        }
    }
}

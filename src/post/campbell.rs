//! The Campbell diagram: the linear model's natural frequencies over a range of rotor speeds,
//! each mode followed from one speed to the next by the modal assurance criterion (MAC) of
//! its shape, so that crossing frequencies keep their identity. Written as `DIR/NAME.csv`
//! (one row per speed), `DIR/NAME.json` and the plot `DIR/NAME.svg`.

use super::linear::LinearReport;
use super::{fmt_f64, write_atomic};
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, serde::Serialize)]
pub struct CampbellReport {
    pub analysis: String,
    pub model: String,
    /// The speed parameter and the unit the speeds are shown in (with its factor from SI).
    pub param: String,
    pub unit: String,
    pub speeds: Vec<f64>,
    /// Per tracked mode: natural frequency \[Hz\] and damping ratio at every speed, and its
    /// dominant coordinate at the first speed.
    pub modes: Vec<Track>,
    #[serde(skip)]
    pub factor: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct Track {
    pub label: String,
    pub frequency_hz: Vec<f64>,
    pub damping_ratio: Vec<f64>,
}

/// |φ₁ᴴ φ₂|² / ((φ₁ᴴ φ₁)(φ₂ᴴ φ₂)) of two complex shapes.
fn mac(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    let (mut re, mut im, mut na, mut nb) = (0.0, 0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        // conj(x) y
        re += x.0 * y.0 + x.1 * y.1;
        im += x.0 * y.1 - x.1 * y.0;
        na += x.0 * x.0 + x.1 * x.1;
        nb += y.0 * y.0 + y.1 * y.1;
    }
    if na == 0.0 || nb == 0.0 {
        0.0
    } else {
        (re * re + im * im) / (na * nb)
    }
}

/// Tracks the modes over the speeds: at each speed, each track takes the unused mode of
/// highest MAC with its shape at the previous speed (greedy, best pairs first).
pub fn track(analysis: &str, model: &str, param: &str, unit: (String, f64), points: Vec<(f64, LinearReport)>) -> CampbellReport {
    let speeds: Vec<f64> = points.iter().map(|(s, _)| *s * unit.1).collect();
    let first = &points[0].1;
    let n = first.modes.len();
    let mut tracks: Vec<Track> = first
        .modes
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let dom = (0..m.shape.len())
                .max_by(|&a, &b| m.shape[a].0.hypot(m.shape[a].1).total_cmp(&m.shape[b].0.hypot(m.shape[b].1)))
                .map(|i| first.coordinates[i].name.clone())
                .unwrap_or_default();
            Track {
                label: format!("mode {} ({dom})", k + 1),
                frequency_hz: vec![m.natural_frequency_hz],
                damping_ratio: vec![m.damping_ratio],
            }
        })
        .collect();
    let mut shapes: Vec<Vec<(f64, f64)>> = first.modes.iter().map(|m| m.shape.clone()).collect();
    for (_, r) in points.iter().skip(1) {
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (t, s) in shapes.iter().enumerate() {
            for (k, m) in r.modes.iter().enumerate() {
                pairs.push((mac(s, &m.shape), t, k));
            }
        }
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut taken_t = vec![false; n];
        let mut taken_k = vec![false; r.modes.len()];
        let mut assign = vec![None; n];
        for (_, t, k) in pairs {
            if !taken_t[t] && !taken_k[k] {
                taken_t[t] = true;
                taken_k[k] = true;
                assign[t] = Some(k);
            }
        }
        for t in 0..n {
            match assign[t] {
                Some(k) => {
                    tracks[t].frequency_hz.push(r.modes[k].natural_frequency_hz);
                    tracks[t].damping_ratio.push(r.modes[k].damping_ratio);
                    shapes[t] = r.modes[k].shape.clone();
                }
                None => {
                    tracks[t].frequency_hz.push(f64::NAN);
                    tracks[t].damping_ratio.push(f64::NAN);
                }
            }
        }
    }
    CampbellReport {
        analysis: analysis.into(),
        model: model.into(),
        param: param.into(),
        unit: unit.0,
        speeds,
        modes: tracks,
        factor: unit.1,
    }
}

/// The table printed on stdout: one row per speed.
pub fn table(r: &CampbellReport) -> String {
    let mut s = format!("{}: Campbell diagram of `{}` over `{}` [{}], natural frequencies [Hz]\n", r.analysis, r.model, r.param, r.unit);
    s.push_str(&format!("{:>10}", r.param));
    for k in 0..r.modes.len() {
        s.push_str(&format!(" {:>11}", format!("mode {}", k + 1)));
    }
    s.push('\n');
    for (i, v) in r.speeds.iter().enumerate() {
        s.push_str(&format!("{v:>10.4}"));
        for m in &r.modes {
            s.push_str(&format!(" {:>11.5}", m.frequency_hz[i]));
        }
        s.push('\n');
    }
    s
}

/// A line plot of the tracked frequencies against speed (SVG written here: a few polylines
/// need no plotting library).
fn svg(r: &CampbellReport) -> String {
    let (w, h, ml, mb, mt, mr) = (720.0, 480.0, 70.0, 50.0, 30.0, 20.0);
    let xmax = r.speeds.iter().cloned().fold(f64::MIN, f64::max);
    let xmin = r.speeds.iter().cloned().fold(f64::MAX, f64::min);
    let ymax = r.modes.iter().flat_map(|m| m.frequency_hz.iter()).filter(|v| v.is_finite()).cloned().fold(0.0, f64::max) * 1.05;
    let sx = |x: f64| ml + (x - xmin) / (xmax - xmin).max(1e-300) * (w - ml - mr);
    let sy = |y: f64| h - mb - y / ymax.max(1e-300) * (h - mb - mt);
    let mut s = format!(r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">"#);
    s.push_str(&format!(r#"<rect width="{w}" height="{h}" fill="white"/>"#));
    s.push_str(&format!(r#"<text x="{}" y="20" text-anchor="middle">Campbell diagram: {}</text>"#, w / 2.0, r.model));
    s.push_str(&format!(r#"<line x1="{ml}" y1="{}" x2="{}" y2="{}" stroke="black"/>"#, h - mb, w - mr, h - mb));
    s.push_str(&format!(r#"<line x1="{ml}" y1="{mt}" x2="{ml}" y2="{}" stroke="black"/>"#, h - mb));
    for k in 0..=5 {
        let x = xmin + (xmax - xmin) * k as f64 / 5.0;
        let y = ymax * k as f64 / 5.0;
        s.push_str(&format!(r#"<text x="{:.1}" y="{}" text-anchor="middle">{:.3}</text>"#, sx(x), h - mb + 18.0, x));
        s.push_str(&format!(r#"<text x="{}" y="{:.1}" text-anchor="end">{:.3}</text>"#, ml - 6.0, sy(y) + 4.0, y));
    }
    s.push_str(&format!(r#"<text x="{}" y="{}" text-anchor="middle">{} [{}]</text>"#, w / 2.0, h - 10.0, r.param, r.unit));
    s.push_str(&format!(
        r#"<text x="16" y="{}" transform="rotate(-90 16 {})" text-anchor="middle">frequency [Hz]</text>"#,
        h / 2.0,
        h / 2.0
    ));
    const COLORS: [&str; 8] = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"];
    for (k, m) in r.modes.iter().enumerate() {
        let pts: Vec<String> = r
            .speeds
            .iter()
            .zip(&m.frequency_hz)
            .filter(|(_, f)| f.is_finite())
            .map(|(x, f)| format!("{:.2},{:.2}", sx(*x), sy(*f)))
            .collect();
        s.push_str(&format!(
            r#"<polyline fill="none" stroke="{}" stroke-width="1.5" points="{}"><title>{}</title></polyline>"#,
            COLORS[k % 8],
            pts.join(" "),
            m.label
        ));
    }
    s.push_str("</svg>\n");
    s
}

/// Writes `NAME.csv`, `NAME.json` and `NAME.svg`.
pub fn write(dir: &Path, r: &CampbellReport) -> std::io::Result<(PathBuf, PathBuf, PathBuf)> {
    std::fs::create_dir_all(dir)?;
    let (csv, json, plot) =
        (dir.join(format!("{}.csv", r.analysis)), dir.join(format!("{}.json", r.analysis)), dir.join(format!("{}.svg", r.analysis)));
    let mut text = format!("{} [{}]", r.param, r.unit);
    for k in 0..r.modes.len() {
        text.push_str(&format!(",mode{} f [Hz],mode{} zeta [1]", k + 1, k + 1));
    }
    text.push('\n');
    for (i, v) in r.speeds.iter().enumerate() {
        text.push_str(&fmt_f64(*v));
        for m in &r.modes {
            text.push_str(&format!(",{},{}", fmt_f64(m.frequency_hz[i]), fmt_f64(m.damping_ratio[i])));
        }
        text.push('\n');
    }
    write_atomic(&csv, &text)?;
    let j = serde_json::to_string_pretty(r).map_err(std::io::Error::other)?;
    write_atomic(&json, &(j + "\n"))?;
    write_atomic(&plot, &svg(r))?;
    Ok((csv, json, plot))
}

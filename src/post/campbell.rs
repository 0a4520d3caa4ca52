//! The Campbell diagram: the linear model's natural frequencies over a range of rotor speeds,
//! each mode followed from one speed to the next by the modal assurance criterion (MAC) of
//! its shape, so that crossing frequencies keep their identity. Written as `DIR/NAME.csv`
//! (one row per speed), `DIR/NAME.json` and the plot `DIR/NAME.svg` and `DIR/NAME.png`:
//! frequencies in Hz over the rotor speed in rpm, each mode labelled by its dominant
//! coordinate group, the excitation lines nP drawn and labelled.

use super::linear::LinearReport;
use super::{files::Batch, fmt_f64};
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, serde::Serialize)]
pub struct CampbellReport {
    pub analysis: String,
    pub model: String,
    /// The speed parameter and the unit the speeds are shown in (with its factor from SI).
    pub param: String,
    pub unit: String,
    pub speeds: Vec<f64>,
    /// The speeds as rotor speeds \[rpm\] when the parameter is a rotation rate (the x axis
    /// of the plot and its excitation lines), else absent.
    pub speeds_rpm: Option<Vec<f64>>,
    /// Per tracked mode: natural frequency \[Hz\] and damping ratio at every speed, and its
    /// dominant coordinates at the first speed.
    pub modes: Vec<Track>,
    /// The number of blades: the largest family of bodies `NAME[0]` … `NAME[B−1]` with
    /// coordinates of their own in the linear model (the excitation lines are multiples of it).
    pub blades: Option<usize>,
    #[serde(skip)]
    pub factor: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct Track {
    /// What the plot's legend calls it: `tower eta1 (92 %)`, `blade[*] eta2 collective (88 %)`.
    pub label: String,
    /// The coordinate group (the body whose own coordinates carry the largest share of the
    /// mode's kinetic energy; `NAME[*]` for blades `NAME[0]`, `NAME[1]`, … sharing it), its
    /// coordinate of largest amplitude, and the group's share of the kinetic energy \[1\].
    pub group: String,
    pub coordinate: String,
    pub energy_share: f64,
    /// For a mode shared by the blades of a rotor: `collective` (the blades in phase, equal
    /// amplitudes) or `cyclic` (their amplitudes sum to nothing: the whirling, non-rotating
    /// frame's cosine and sine modes), else absent.
    pub blades: Option<String>,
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

/// `blade[2]` → (`blade[*]`, 2): a member of a family of bodies made by a `for` loop; the
/// last index names the member, so the bodies of indexed component instances form one too
/// (`blade[2].beam` → (`blade[*].beam`, 2)).
fn family(body: &str) -> Option<(String, &str)> {
    let close = body.rfind(']')?;
    let open = body[..close].rfind('[')?;
    let index = &body[open + 1..close];
    (!index.is_empty() && index.chars().all(|c| c.is_ascii_digit())).then(|| (format!("{}[*]{}", &body[..open], &body[close + 1..]), index))
}

/// A coordinate's name without its body's prefix: `blade[0].eta2` → `eta2`.
fn within<'a>(coordinate: &'a str, body: &str) -> &'a str {
    coordinate.strip_prefix(body).and_then(|c| c.strip_prefix('.')).unwrap_or(coordinate)
}

/// The label of a mode of the linear model `r` (index `k`): its dominant coordinate group by
/// kinetic energy, the coordinate of largest amplitude in it and, when the group is one of a
/// family of blades that share the mode, whether the blades move collectively or cyclically.
/// `group_of[i]`: the body of coordinate `i`.
fn label(r: &LinearReport, k: usize, group_of: &[String]) -> Track {
    let m = &r.modes[k];
    let amp = |i: usize| m.shape.get(i).map_or(0.0, |(a, b)| a.hypot(*b));
    let shares = r.mode_bodies.get(k).cloned().unwrap_or_default();
    // The group: the largest energy share; without shares (a massless mode), the body of the
    // coordinate of largest amplitude.
    let biggest = (0..r.coordinates.len()).max_by(|&a, &b| amp(a).total_cmp(&amp(b)));
    let (group, share) = match shares.first() {
        Some((g, f)) => (g.clone(), *f),
        None => (biggest.and_then(|i| group_of.get(i).cloned()).unwrap_or_default(), f64::NAN),
    };
    let coordinate = (0..r.coordinates.len())
        .filter(|i| group_of.get(*i).is_some_and(|b| *b == group))
        .max_by(|&a, &b| amp(a).total_cmp(&amp(b)))
        .or(biggest)
        .map(|i| r.coordinates[i].name.clone())
        .unwrap_or_default();
    let own = within(&coordinate, &group).to_string();
    // Blades sharing the mode: two or more members of the family above 5 % of the energy.
    if let Some((fam, _)) = family(&group) {
        let members: Vec<&(String, f64)> = shares.iter().filter(|(g, _)| family(g).is_some_and(|(f, _)| f == fam)).collect();
        if members.len() >= 2 {
            // The same coordinate of every blade of the family (all of them, not only those
            // above 5 %: a cyclic mode can leave one blade still).
            let mut sum = (0.0, 0.0);
            let mut total = 0.0;
            let mut count = 0;
            for (i, c) in r.coordinates.iter().enumerate() {
                let Some(body) = group_of.get(i) else { continue };
                if family(body).is_some_and(|(f, _)| f == fam) && within(&c.name, body) == own {
                    let (a, b) = m.shape[i];
                    sum = (sum.0 + a, sum.1 + b);
                    total += a.hypot(b);
                    count += 1;
                }
            }
            let coherence = if total > 0.0 { sum.0.hypot(sum.1) / total } else { f64::NAN };
            let pattern = if count >= 2 && coherence > 0.9 {
                Some("collective")
            } else if count >= 2 && coherence < 0.1 {
                Some("cyclic")
            } else {
                None
            };
            let share: f64 = members.iter().map(|(_, f)| f).sum();
            let group = fam;
            let what = pattern.map_or(String::new(), |p| format!(" {p}"));
            return Track {
                label: format!("{group} {own}{what} ({:.0} %)", 100.0 * share),
                group,
                coordinate: own,
                energy_share: share,
                blades: pattern.map(str::to_string),
                frequency_hz: Vec::new(),
                damping_ratio: Vec::new(),
            };
        }
    }
    let label = if share.is_finite() { format!("{group} {own} ({:.0} %)", 100.0 * share) } else { format!("{group} {own}") };
    Track { label, group, coordinate: own, energy_share: share, blades: None, frequency_hz: Vec::new(), damping_ratio: Vec::new() }
}

/// Tracks the modes over the speeds: at each speed, each track takes the unused mode of
/// highest MAC with its shape at the previous speed (greedy, best pairs first). `unit` is the
/// speeds' display unit and its factor from SI; `rotation`: the speed is a rotation rate
/// \[rad/s in SI\]; `group_of[i]`: the body whose own coordinate the linear model's
/// coordinate `i` is (for the labels).
pub fn track(
    analysis: &str,
    model: &str,
    param: &str,
    unit: (String, f64),
    rotation: bool,
    group_of: &[String],
    points: Vec<(f64, LinearReport)>,
) -> CampbellReport {
    let speeds: Vec<f64> = points.iter().map(|(s, _)| *s * unit.1).collect();
    let speeds_rpm = rotation.then(|| points.iter().map(|(s, _)| *s * 60.0 / (2.0 * std::f64::consts::PI)).collect());
    let first = &points[0].1;
    let n = first.modes.len();
    let mut families: Vec<(String, Vec<&str>)> = Vec::new();
    for (f, i) in group_of.iter().filter_map(|g| family(g)) {
        match families.iter_mut().find(|(x, _)| *x == f) {
            Some((_, members)) if !members.contains(&i) => members.push(i),
            Some(_) => {}
            None => families.push((f, vec![i])),
        }
    }
    let blades = families.iter().map(|(_, m)| m.len()).max().filter(|b| *b >= 2);
    let mut tracks: Vec<Track> = first
        .modes
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let mut t = label(first, k, group_of);
            t.frequency_hz.push(m.natural_frequency_hz);
            t.damping_ratio.push(m.damping_ratio.unwrap_or(f64::NAN));
            t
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
                    tracks[t].damping_ratio.push(r.modes[k].damping_ratio.unwrap_or(f64::NAN));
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
        speeds_rpm,
        modes: tracks,
        blades,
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
    for (k, m) in r.modes.iter().enumerate() {
        s.push_str(&format!("mode {}: {}\n", k + 1, m.label));
    }
    s
}

/// The blade counts a Campbell diagram's excitation lines are multiples of: the family of
/// blades (bodies `NAME[0]` … `NAME[B−1]`) gives B, so 1P, 2P, then B·P, 2B·P, 3B·P, 4B·P;
/// without one,
/// 1P … 6P.
fn excitation_orders(r: &CampbellReport) -> Vec<u32> {
    match r.blades {
        Some(b) if b >= 2 => {
            let b = b as u32;
            let mut n: Vec<u32> = vec![1, 2];
            n.extend((1..=4).map(|k| k * b));
            n.sort_unstable();
            n.dedup();
            n
        }
        _ => (1..=6).collect(),
    }
}

/// The diagram as a chart: the tracked frequencies \[Hz\] against the rotor speed \[rpm\]
/// (or the speed parameter in its unit when it is not a rotation rate), each mode labelled by
/// its dominant coordinates, and the excitation lines nP (f = n Ω / 60) labelled where they
/// leave the plot — those that leave it past a fifth of the speed range, so that the steep
/// ones do not crowd the origin.
pub fn chart(r: &CampbellReport) -> super::plot::Chart {
    use super::plot::{Chart, Guide, Panel, Series, Style};
    let (x, x_label) = match &r.speeds_rpm {
        Some(rpm) => (rpm.clone(), "rotor speed [rpm]".to_string()),
        None => (r.speeds.clone(), format!("{} [{}]", r.param, r.unit)),
    };
    let series: Vec<Series> = r
        .modes
        .iter()
        .map(|m| Series { name: m.label.clone(), x: x.clone(), y: m.frequency_hz.clone(), style: Style::LineMarkers })
        .collect();
    let mut guides = Vec::new();
    if let Some(rpm) = &r.speeds_rpm {
        let top = r.modes.iter().flat_map(|m| m.frequency_hz.iter().copied()).filter(|f| f.is_finite()).fold(0.0, f64::max);
        let fastest = rpm.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max);
        let slowest = rpm.iter().copied().filter(|v| v.is_finite()).fold(f64::INFINITY, f64::min);
        for n in excitation_orders(r) {
            // Where nP reaches the top frequency, as a fraction of the speed range.
            let leaves = 60.0 * top / n as f64;
            if fastest > 0.0 && top > 0.0 && leaves >= slowest + 0.2 * (fastest - slowest) {
                let y = [slowest, fastest].iter().map(|v| n as f64 * v / 60.0).collect();
                guides.push(Guide { label: format!("{n}P"), x: vec![slowest, fastest], y });
            }
        }
    }
    let panel = Panel { x_label, y_label: "frequency [Hz]".into(), legend_outside: true, series, guides, ..Default::default() };
    Chart::single(format!("Campbell diagram: {} ({})", r.model, r.analysis), panel)
}

/// Writes `NAME.csv`, `NAME.json`, and the plot `NAME.svg` and `NAME.png`.
pub fn write(dir: &Path, r: &CampbellReport) -> std::io::Result<Vec<PathBuf>> {
    let mut batch = Batch::new(dir)?;
    let (csv, json) = (dir.join(format!("{}.csv", r.analysis)), dir.join(format!("{}.json", r.analysis)));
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
    batch.write(&csv, text.as_bytes())?;
    let j = serde_json::to_string_pretty(r).map_err(std::io::Error::other)?;
    batch.write(&json, (j + "\n").as_bytes())?;
    let mut out = vec![csv, json];
    out.extend(chart(r).write(&mut batch, &dir.join(&r.analysis))?);
    batch.commit()?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::post::linear::State;
    use crate::solve::linear::EigenMode;

    /// A linear model of three blades with one modal coordinate each and a tower coordinate,
    /// with the given mode shapes and kinetic-energy shares.
    fn three_blades(shapes: Vec<Vec<(f64, f64)>>, shares: Vec<Vec<(String, f64)>>) -> LinearReport {
        let names = ["tower.eta1", "blade[0].eta1", "blade[1].eta1", "blade[2].eta1"];
        let state = |n: &str| State { name: n.into(), unit: "1".into() };
        let mode = |shape: Vec<(f64, f64)>| EigenMode {
            real: 0.0,
            imag: 1.0,
            natural_frequency_hz: 1.0,
            damped_frequency_hz: 1.0,
            damping_ratio: Some(0.0),
            rigid: false,
            shape,
        };
        LinearReport {
            analysis: "c".into(),
            model: "m".into(),
            time: 0.0,
            operating_point: vec![],
            residual: 0.0,
            coordinates: names.iter().map(|n| state(n)).collect(),
            dependent: vec![],
            states: vec![],
            mass: vec![],
            damping: vec![],
            stiffness: vec![],
            a: vec![],
            inputs: vec![],
            input_forces: vec![],
            b: vec![],
            outputs: vec![],
            c: vec![],
            d: vec![],
            modes: shapes.into_iter().map(mode).collect(),
            mode_bodies: shares,
        }
    }

    fn groups() -> Vec<String> {
        ["tower", "blade[0]", "blade[1]", "blade[2]"].map(String::from).to_vec()
    }

    /// Blades in phase with equal amplitudes: collective; amplitudes (1, −½, −½) or (0, 1, −1),
    /// which sum to nothing: cyclic; one blade alone: that blade; the tower: itself.
    #[test]
    fn modes_are_labelled_by_group_and_blade_pattern() {
        let third = |t: f64| vec![("blade[0]".to_string(), t), ("blade[1]".to_string(), t), ("blade[2]".to_string(), t)];
        let r = three_blades(
            vec![
                vec![(0.1, 0.0), (1.0, 0.0), (1.0, 0.0), (1.0, 0.0)],
                vec![(0.0, 0.0), (1.0, 0.0), (-0.5, 0.0), (-0.5, 0.0)],
                vec![(0.0, 0.0), (0.0, 0.0), (1.0, 0.0), (-1.0, 0.0)],
                vec![(1.0, 0.0), (0.01, 0.0), (0.0, 0.0), (0.0, 0.0)],
                vec![(0.0, 0.0), (0.0, 0.0), (1.0, 0.0), (0.0, 0.0)],
            ],
            vec![
                third(0.32),
                vec![("blade[0]".into(), 0.66), ("blade[1]".into(), 0.17), ("blade[2]".into(), 0.17)],
                vec![("blade[1]".into(), 0.5), ("blade[2]".into(), 0.5)],
                vec![("tower".into(), 0.99)],
                vec![("blade[1]".into(), 1.0)],
            ],
        );
        let labels: Vec<Track> = (0..5).map(|k| label(&r, k, &groups())).collect();
        assert_eq!(labels[0].label, "blade[*] eta1 collective (96 %)");
        assert_eq!(labels[0].blades.as_deref(), Some("collective"));
        assert_eq!(labels[1].label, "blade[*] eta1 cyclic (100 %)");
        assert_eq!(labels[2].label, "blade[*] eta1 cyclic (100 %)");
        assert_eq!(labels[3].label, "tower eta1 (99 %)");
        assert_eq!(labels[4].label, "blade[1] eta1 (100 %)");
        assert_eq!((labels[4].group.as_str(), labels[4].coordinate.as_str()), ("blade[1]", "eta1"));
    }

    /// With a family of B blades the excitation lines are 1P, 2P and the multiples of B.
    #[test]
    fn excitation_orders_follow_the_blade_count() {
        let r = three_blades(vec![], vec![]);
        let mut c = track("c", "m", "W", ("rpm".into(), 1.0), true, &groups(), vec![(1.0, r)]);
        assert_eq!(c.blades, Some(3));
        assert_eq!(excitation_orders(&c), [1, 2, 3, 6, 9, 12]);
        c.blades = None;
        assert_eq!(excitation_orders(&c), [1, 2, 3, 4, 5, 6]);
    }

    #[test]
    fn blade_families() {
        assert_eq!(family("blade[12]"), Some(("blade[*]".to_string(), "12")));
        assert_eq!(family("blade[2].beam"), Some(("blade[*].beam".to_string(), "2")));
        assert_eq!(family("rotor[1].blade[2]"), Some(("rotor[1].blade[*]".to_string(), "2")));
        assert_eq!(family("blade"), None);
        assert_eq!(family("blade[i]"), None);
        assert_eq!(family("blade[0]x]"), None);
        assert_eq!(within("blade[0].eta2", "blade[0]"), "eta2");
        assert_eq!(within("pitch[0]", "blade[0]"), "pitch[0]");
    }
}

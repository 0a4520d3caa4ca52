//! The report of a simulation (`report { … }` in `simulate`): for each analysed result
//! column the peak table, the Welch PSD and the RMS by octave or third-octave band; the
//! ISO 2631-1 frequency-weighted accelerations (Wk vertical, Wd horizontal), their vibration
//! total value and the comfort reaction; plots of the time histories and spectra.
//!
//! Written as `DIR/NAME_report.json`, `DIR/NAME_psd.csv`, `DIR/NAME_bands.csv` and, with
//! `plot = true`, `DIR/NAME_time.{svg,png}` and `DIR/NAME_psd.{svg,png}` (one panel per
//! unit: signals of one unit share an axis, different units never do).

use super::plot::{unit_factor, Chart, Trace};
use super::spectra::{self, iso2631, BandFraction, BandRms, PeakTable, Window};
use super::{files::Batch, fmt_f64};
use crate::sema::hir;
use crate::solve::Trajectory;
use std::path::PathBuf;

/// One analysed column.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Signal {
    pub name: String,
    /// The column's unit (its output's display unit): the PSD is in unit²/Hz, the bands'
    /// RMS in the unit.
    pub unit: String,
    pub peaks: PeakTable,
    /// One-sided PSD (Welch, Hann window, mean removed per segment): frequency \[Hz\] and
    /// density \[unit²/Hz\].
    pub frequency_hz: Vec<f64>,
    pub density: Vec<f64>,
    pub segments: usize,
    pub bands: Vec<BandRms>,
    /// RMS below the first and above the last band, and in total (√(Σ band²) = RMS about the
    /// mean, Parseval).
    pub below_rms: f64,
    pub above_rms: f64,
    pub total_rms: f64,
}

/// ISO 2631-1 comfort of one axis.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ComfortAxis {
    pub axis: String,
    pub column: String,
    pub weighting: String,
    /// Frequency-weighted RMS acceleration a_w \[m/s²\] (ISO 2631-1 eq. 1 from the PSD).
    pub a_w: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct SimReport {
    pub analysis: String,
    /// The analysed window \[s\], the sampling interval \[s\] and the Welch segment \[s\].
    pub from: f64,
    pub to: f64,
    pub dt: f64,
    pub segment: f64,
    pub overlap: f64,
    pub bands: hir::Bands,
    pub signals: Vec<Signal>,
    pub comfort: Vec<ComfortAxis>,
    /// Vibration total value a_v = √(Σ k² a_w²) with k = 1 (seated comfort, ISO 2631-1 §8.2)
    /// \[m/s²\] and the comfort reaction of its Annex C.
    pub vibration_total: Option<f64>,
    pub comfort_reaction: Option<String>,
}

/// Computes the report over the trajectory; `si(column)` is the factor from the column's
/// display unit to SI (for the comfort axes, which must be accelerations in m/s²).
pub fn compute(name: &str, r: &hir::Report, tr: &Trajectory, si: impl Fn(&str) -> f64) -> Result<SimReport, String> {
    let times = &tr.times;
    let first = times.iter().position(|t| *t >= r.from - 1e-12).ok_or("no samples in the report's window")?;
    let n = times.len() - first;
    if n < 16 {
        return Err(format!("the report's window holds {n} samples: record more often (at least 16 samples)"));
    }
    let dt = (times[times.len() - 1] - times[first]) / (n - 1) as f64;
    let window_len = times[times.len() - 1] - times[first];
    let segment = r.segment.unwrap_or(window_len / 8.0).min(window_len);
    let nseg = ((segment / dt).round() as usize).clamp(8, n);
    let fraction = match r.bands {
        hir::Bands::Octave => BandFraction::Octave,
        hir::Bands::ThirdOctave => BandFraction::ThirdOctave,
    };
    let column = |c: &str| -> Result<(Vec<f64>, String), String> {
        let k = tr.columns.iter().position(|x| x.name == c).ok_or(format!("`{c}` was not recorded"))?;
        let v = tr.column(c).expect("a recorded column");
        Ok((v[first..].to_vec(), tr.columns[k].unit.clone()))
    };
    let err = |e: spectra::SpectraError| e.to_string();
    let mut signals = Vec::new();
    for c in &r.signals {
        let (v, unit) = column(c)?;
        let peaks = spectra::peak_table(&v, dt, times[first]).map_err(err)?;
        let psd = spectra::welch(&v, dt, nseg, r.overlap, Window::Hann).map_err(err)?;
        let b = spectra::band_rms(&psd, fraction).map_err(err)?;
        signals.push(Signal {
            name: c.clone(),
            unit,
            peaks,
            frequency_hz: psd.frequency().to_vec(),
            density: psd.density().to_vec(),
            segments: psd.segments_averaged(),
            bands: b.bands,
            below_rms: b.below_rms,
            above_rms: b.above_rms,
            total_rms: b.total_rms,
        });
    }
    let mut comfort = Vec::new();
    let mut aw = [0.0; 3];
    for (i, (axis, col, w)) in [
        ("x", &r.comfort_x, iso2631::Weighting::Wd),
        ("y", &r.comfort_y, iso2631::Weighting::Wd),
        ("z", &r.comfort_z, iso2631::Weighting::Wk),
    ]
    .into_iter()
    .enumerate()
    {
        let Some(c) = col else { continue };
        let (v, _) = column(c)?;
        let f = si(c);
        let v: Vec<f64> = v.iter().map(|x| x * f).collect();
        let psd = spectra::welch(&v, dt, nseg, r.overlap, Window::Hann).map_err(err)?;
        aw[i] = iso2631::weighted_rms(&psd, w).map_err(err)?;
        comfort.push(ComfortAxis { axis: axis.into(), column: c.clone(), weighting: format!("{w:?}"), a_w: aw[i] });
    }
    let (vibration_total, comfort_reaction) = if comfort.is_empty() {
        (None, None)
    } else {
        let av = iso2631::vibration_total_value(aw[0], aw[1], aw[2], iso2631::AxisFactors::SEAT_SURFACE_COMFORT).map_err(err)?;
        (Some(av), Some(iso2631::comfort_reaction(av).map_err(err)?.to_string()))
    };
    Ok(SimReport {
        analysis: name.into(),
        from: times[first],
        to: times[times.len() - 1],
        dt,
        segment: nseg as f64 * dt,
        overlap: r.overlap,
        bands: r.bands,
        signals,
        comfort,
        vibration_total,
        comfort_reaction,
    })
}

/// The summary printed on stdout.
pub fn table(r: &SimReport) -> String {
    let mut s = format!(
        "{}: report over t = {} … {} s (Welch segments of {} s, {} % overlap)\n",
        r.analysis,
        fmt_f64(r.from),
        fmt_f64(r.to),
        fmt_f64(r.segment),
        (100.0 * r.overlap).round()
    );
    s.push_str(&format!("{:>24} {:>13} {:>10} {:>13} {:>10} {:>13}  {}\n", "signal", "max", "at [s]", "min", "at [s]", "rms", "unit"));
    for g in &r.signals {
        let p = &g.peaks;
        s.push_str(&format!(
            "{:>24} {:>13.6e} {:>10.4} {:>13.6e} {:>10.4} {:>13.6e}  {}\n",
            g.name, p.max, p.time_of_max, p.min, p.time_of_min, p.rms, g.unit
        ));
    }
    for c in &r.comfort {
        s.push_str(&format!("ISO 2631-1 {} ({}, {}): a_w = {:.4} m/s^2\n", c.axis, c.column, c.weighting, c.a_w));
    }
    if let (Some(av), Some(v)) = (r.vibration_total, &r.comfort_reaction) {
        s.push_str(&format!("vibration total value a_v = {av:.4} m/s^2: {v}\n"));
    }
    s
}

/// Adds the report's files (and its plots with `plot`) to a run's files; returns their paths.
pub fn write(batch: &mut Batch, r: &SimReport, tr: &Trajectory, plot: bool) -> std::io::Result<Vec<PathBuf>> {
    let dir = &batch.dir().to_path_buf();
    let mut out = Vec::new();
    let json = dir.join(format!("{}_report.json", r.analysis));
    batch.write(&json, (serde_json::to_string_pretty(r).map_err(std::io::Error::other)? + "\n").as_bytes())?;
    out.push(json);
    if let Some(first) = r.signals.first() {
        let mut text = String::from("f [Hz]");
        for g in &r.signals {
            text.push_str(&format!(",{} [{}^2/Hz]", g.name, g.unit));
        }
        text.push('\n');
        for (i, f) in first.frequency_hz.iter().enumerate() {
            text.push_str(&fmt_f64(*f));
            for g in &r.signals {
                text.push(',');
                text.push_str(&fmt_f64(g.density[i]));
            }
            text.push('\n');
        }
        let p = dir.join(format!("{}_psd.csv", r.analysis));
        batch.write(&p, text.as_bytes())?;
        out.push(p);
        let mut text = String::from("signal,centre [Hz],lower [Hz],upper [Hz],rms,unit\n");
        for g in &r.signals {
            for b in &g.bands {
                text.push_str(&format!(
                    "{},{},{},{},{},{}\n",
                    g.name,
                    fmt_f64(b.centre_hz),
                    fmt_f64(b.lower_hz),
                    fmt_f64(b.upper_hz),
                    fmt_f64(b.rms),
                    g.unit
                ));
            }
        }
        let p = dir.join(format!("{}_bands.csv", r.analysis));
        batch.write(&p, text.as_bytes())?;
        out.push(p);
    }
    if plot {
        out.extend(time_chart(r, tr).write(batch, &dir.join(format!("{}_time", r.analysis)))?);
        out.extend(psd_chart(r).write(batch, &dir.join(format!("{}_psd", r.analysis)))?);
    }
    Ok(out)
}

/// The time histories of the analysed signals: one panel per unit.
pub fn time_chart(r: &SimReport, tr: &Trajectory) -> Chart {
    let signals = r
        .signals
        .iter()
        .map(|g| Trace { name: g.name.clone(), unit: g.unit.clone(), x: tr.times.clone(), y: tr.column(&g.name).unwrap_or_default() })
        .collect();
    Chart::by_unit(format!("{}: time histories", r.analysis), "t [s]", signals, (false, false), |u| format!("[{u}]"))
}

/// The Welch PSDs of the analysed signals on log–log axes: one panel per unit, the density
/// in unit²/Hz.
pub fn psd_chart(r: &SimReport) -> Chart {
    let signals = r
        .signals
        .iter()
        .map(|g| Trace { name: g.name.clone(), unit: g.unit.clone(), x: g.frequency_hz.clone(), y: g.density.clone() })
        .collect();
    Chart::by_unit(format!("{}: power spectral density (Welch)", r.analysis), "f [Hz]", signals, (true, true), |u| {
        format!("PSD [{}^2/Hz]", unit_factor(u))
    })
}

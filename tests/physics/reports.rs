//! Simulation reports against known signals: a slide driven at z = A sin 2πft has the
//! acceleration −A(2πf)² sin 2πft exactly, whose RMS a₀/√2 must appear in the third-octave
//! band that holds f, and whose ISO 2631-1 Wk-weighted RMS is |Wk(f)| a₀/√2.

use crate::common;

fn report(extra_output: &str, report: &str) -> (mbdc::solve::Trajectory, mbdc::post::report::SimReport) {
    let text = format!(
        r#"
        model Shaker {{
            gravity = [0, 0, 0] m/s^2
            body seat: rigid {{ mass = 80 kg, inertia = [1, 1, 1] kg*m^2 }}
            joint lift: prismatic(ground, seat, axis = z) {{ driven = 2 mm * sin(2 * pi * 4 / 1 s * t) }}
            output az = acceleration(seat).z
            {extra_output}
        }}
        simulate ride on Shaker {{
            duration = 40 s
            record every 2 ms
            {report}
        }}"#
    );
    let s = common::compile_text(&text);
    let tr = common::run_session(&s, mbdc::backend::Backend::Interp);
    let r = mbdc::analysis::sim_report(&s, 0, &tr)
        .unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)))
        .expect("a report");
    (tr, r)
}

/// Peak, band RMS and the weighted RMS of a 4 Hz sine of amplitude a₀ = 0.002 (8π)² m/s².
/// ISO 2631-1:1997 Table 3 gives Wk = 0.967 at 4 Hz (three digits: tolerance 0.1 %, plus the
/// Hann window's leakage, which stays inside the band: 0.2 %). The band RMS is a₀/√2 to 0.5 %
/// (Welch with 4 s segments: 0.25 Hz bins, the 4 Hz band is 3.55–4.47 Hz wide); the peak is
/// a₀ to the sampling (2 ms: cos(2π·4·1 ms) = 0.9997).
#[test]
fn sine_peaks_bands_and_weighted_rms() {
    let (_, r) = report("", "report { signals = [az], segment = 4 s, comfort = { z = az } }");
    let a0 = 0.002 * (8.0 * std::f64::consts::PI).powi(2);
    let s = &r.signals[0];
    assert!((s.peaks.max - a0).abs() < 5e-4 * a0 && (s.peaks.min + a0).abs() < 5e-4 * a0, "{:?}", s.peaks);
    let band = s.bands.iter().find(|b| b.lower_hz < 4.0 && 4.0 < b.upper_hz).expect("the 4 Hz band");
    assert!((band.rms - a0 / 2f64.sqrt()).abs() < 5e-3 * a0, "band rms {} vs {}", band.rms, a0 / 2f64.sqrt());
    // Parseval: the bands (with the remainders) add up to the signal's RMS.
    let sum2: f64 = s.bands.iter().map(|b| b.rms * b.rms).sum::<f64>() + s.below_rms.powi(2) + s.above_rms.powi(2);
    assert!((sum2.sqrt() - s.peaks.rms).abs() < 1e-3 * s.peaks.rms, "{} vs {}", sum2.sqrt(), s.peaks.rms);
    let aw = r.comfort[0].a_w;
    assert!((aw - 0.967 * a0 / 2f64.sqrt()).abs() < 4e-3 * aw, "a_w = {aw}");
    assert_eq!(r.vibration_total, Some(aw));
    assert!(r.comfort_reaction.is_some());
}

/// The comfort axes are weighted in SI whatever the output's display unit: the same signal
/// shown in g gives the same a_w, while its PSD is in g²/Hz.
#[test]
fn comfort_uses_si_for_outputs_in_g() {
    let (_, r1) = report("", "report { signals = [az], segment = 4 s, comfort = { z = az } }");
    let (_, r2) = report("output az_g = acceleration(seat).z as g", "report { signals = [az_g], segment = 4 s, comfort = { z = az_g } }");
    assert!((r1.comfort[0].a_w - r2.comfort[0].a_w).abs() < 1e-9 * r1.comfort[0].a_w);
    assert_eq!(r2.signals[0].unit, "g");
    let g0 = 9.80665;
    assert!((r2.signals[0].peaks.max * g0 - r1.signals[0].peaks.max).abs() < 1e-9);
}

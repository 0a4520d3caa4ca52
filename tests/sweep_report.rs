//! A sweep's results that are figures of its simulation's `report { … }` (RMS, band RMS,
//! ISO 2631-1 a_w, a_v and comfort reaction): equal to the figures of a plain `mbdc sim` of
//! the same case, and to closed forms for a sine of known amplitude.

mod common;
use common::{num, rows};

use std::path::{Path, PathBuf};

fn mbdc(args: &[&str]) -> std::process::Output {
    common::mbdc(args)
}

fn tmpdir(name: &str) -> PathBuf {
    common::tmpdir("sweep-report", name)
}

fn run(args: &[&str]) -> String {
    let o = mbdc(args);
    let msg = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "mbdc {args:?}:\n{msg}");
    msg
}

/// Equal to the JSON's number up to serde_json's reading of it: its default float parser is
/// not correctly rounded and may land one unit in the last place away from the written digits
/// (which are the shortest that read back to the bits), so 1 ulp.
fn same(cell: &str, json: &serde_json::Value) -> bool {
    let (a, b) = (num(cell), json.as_f64().unwrap());
    (a - b).abs() <= f64::EPSILON * a.abs().max(f64::MIN_POSITIVE)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A seat shaken vertically at 8 Hz with amplitude `amp`: `az = amp sin(2π 8 Hz t)` as an
/// output of time (exact at every sample), beside a mass on a spring released from 0.1 m.
const SEAT: &str = "model Seat {
    gravity = [0, 0, 0] m/s^2
    param k = 100 N/m
    param amp = 1 m/s^2
    body bob: rigid { mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }
    joint slide: prismatic(ground, bob, axis = x)
    spring_damper spring on slide { k = k }
    output travel = coordinate(slide)
    output az = amp * sin(2 * pi * 8 Hz * t)
}
simulate ride on Seat {
    duration = 4 s
    record every 1 ms
    rtol = 1e-10
    atol = 1e-12
    initial slide = 0.1 m
    report { signals = [travel, az], segment = 2 s, bands = octave, comfort = { z = az } }
}
sweep shake on ride {
    grid = { amp = [0.3, 1, 2] m/s^2, k = [100, 400] N/m }
    results = {
        rms_z = report.rms(az), mean_z = report.mean(az), band_8 = report.band_rms(az, 8 Hz),
        rms_travel = report.rms(travel), a_w = report.a_w(z), a_v = report.vibration_total,
        verdict = report.comfort, peak = max(az)
    }
}
";

fn seat(dir: &Path) -> PathBuf {
    let f = dir.join("seat.mbd");
    std::fs::write(&f, SEAT).unwrap();
    f
}

/// Every case's report figures equal those `mbdc sim --set` writes in `ride_report.json` for
/// the same parameter values (one computation on the same samples: to the bit, read here to
/// serde_json's 1 ulp), and its band RMS the line of `ride_bands.csv` to the bit.
#[test]
fn a_case_figure_equals_the_plain_simulations_report() {
    let d = tmpdir("plain");
    let f = seat(&d);
    let out = d.join("sweep");
    run(&["sweep", f.to_str().unwrap(), "-o", out.to_str().unwrap(), "--backend", "interp"]);
    let t = rows(&out.join("shake.csv"));
    assert_eq!(
        t[0],
        [
            "case",
            "name",
            "amp [m/s^2]",
            "k [N/m]",
            "rms_z [m/s^2]",
            "mean_z [m/s^2]",
            "band_8 [m/s^2]",
            "rms_travel [m]",
            "a_w [m/s^2]",
            "a_v [m/s^2]",
            "verdict",
            "peak [m/s^2]",
            "status"
        ]
    );
    assert_eq!(t.len(), 7);
    for row in &t[1..] {
        assert_eq!(row[12], "ok", "{row:?}");
        let plain = d.join(format!("plain-{}", row[0]));
        let amp = format!("amp={} m/s^2", row[2]);
        let k = format!("k={} N/m", row[3]);
        run(&[
            "sim",
            f.to_str().unwrap(),
            "--analysis",
            "ride",
            "-o",
            plain.to_str().unwrap(),
            "--backend",
            "interp",
            "--set",
            &amp,
            "--set",
            &k,
        ]);
        let r = json(&plain.join("ride_report.json"));
        let signal = |name: &str| r["signals"].as_array().unwrap().iter().find(|s| s["name"] == name).unwrap().clone();
        let az = signal("az");
        assert!(same(&row[4], &az["peaks"]["rms"]), "{row:?}");
        assert!(same(&row[5], &az["peaks"]["mean"]), "{row:?}");
        let band = az["bands"]
            .as_array()
            .unwrap()
            .iter()
            .find(|b| b["lower_hz"].as_f64().unwrap() <= 8.0 && 8.0 < b["upper_hz"].as_f64().unwrap())
            .unwrap()
            .clone();
        assert!(same(&row[6], &band["rms"]), "{row:?}");
        let bands = std::fs::read_to_string(plain.join("ride_bands.csv")).unwrap();
        let line = bands
            .lines()
            .map(|l| l.split(',').collect::<Vec<_>>())
            .find(|c| c[0] == "az" && c[2].parse::<f64>().is_ok_and(|lo| lo <= 8.0) && c[3].parse::<f64>().is_ok_and(|hi| 8.0 < hi))
            .unwrap();
        assert_eq!(row[6], line[4], "{row:?}");
        assert!(same(&row[7], &signal("travel")["peaks"]["rms"]), "{row:?}");
        assert!(same(&row[8], &r["comfort"][0]["a_w"]), "{row:?}");
        assert!(same(&row[9], &r["vibration_total"]), "{row:?}");
        assert_eq!(row[10], r["comfort_reaction"].as_str().unwrap(), "{row:?}");
    }
    // The comfort reaction is text: no envelope line; a string column in the Arrow file.
    let env = std::fs::read_to_string(out.join("shake_envelope.csv")).unwrap();
    assert!(!env.contains("verdict"), "{env}");
    assert!(env.contains("a_w [m/s^2],"), "{env}");
}

/// Against closed forms. The report's window holds the N + 1 = 4001 samples t = kΔ,
/// Δ = 1 ms, over 32 whole periods of the 8 Hz sine, so Σ sin² = N/2 exactly and the RMS about
/// zero is A·√(N / (2(N + 1))) — A/√2 (the RMS of a sine of amplitude A) up to the one extra
/// zero sample; to 1e-12 relative (rounding only). Its mean is 0 to 1e-12·A. The octave band
/// 5.6–11.2 Hz holds the Hann window's main lobe (8 ± 1 Hz with 2 s segments), so its RMS is
/// A/√2 to 1 % (side lobes and the window's end effects). ISO 2631-1:1997 Table 3 gives the
/// Wk weighting at 8 Hz as 1.036 (×1000: 1036): a_w = 1.036·A/√2 to 0.5 % (the table's
/// rounding to 4 digits, the realisable filter of Annex A between the table's bands and the
/// spectral estimate); a_v of one axis is a_w (k = 1), and the comfort reaction is Annex C's
/// class of a_v: 0.220 m/s² "not uncomfortable" (< 0.315), 0.733 "fairly uncomfortable"
/// (0.63–0.8), 1.465 "uncomfortable to very uncomfortable" (1.25–1.6).
#[test]
fn a_sine_of_known_amplitude_has_rms_a_over_root_two() {
    let d = tmpdir("sine");
    let f = seat(&d);
    let out = d.join("sweep");
    run(&["sweep", f.to_str().unwrap(), "-o", out.to_str().unwrap(), "--backend", "interp", "--jobs", "1"]);
    let t = rows(&out.join("shake.csv"));
    let n: f64 = 4000.0;
    let verdicts = ["not uncomfortable", "fairly uncomfortable", "uncomfortable to very uncomfortable"];
    for (i, row) in t[1..].iter().enumerate() {
        let a = num(&row[2]);
        let rms = a * (n / (2.0 * (n + 1.0))).sqrt();
        assert!((num(&row[4]) - rms).abs() <= 1e-12 * a, "{row:?}: rms {rms}");
        assert!(num(&row[5]).abs() <= 1e-12 * a, "{row:?}");
        let sine = a / 2f64.sqrt();
        assert!((num(&row[6]) / sine - 1.0).abs() < 0.01, "{row:?}: band {sine}");
        assert!((num(&row[8]) / (1.036 * sine) - 1.0).abs() < 0.005, "{row:?}: a_w {}", 1.036 * sine);
        assert_eq!(num(&row[9]), num(&row[8]), "{row:?}");
        assert_eq!(row[10], verdicts[i / 2], "{row:?}");
    }
}

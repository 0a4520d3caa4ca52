//! `mbdc view`: the page is written, opens without a network (nothing outside it is loaded),
//! and the data it embeds holds the frames recorded and the poses of the motion — checked
//! against the pendulum's exact kinematics from its joint angle in the results' CSV and
//! against the flexible pendulum's own measured tip deflection. The page in a browser
//! (pixels, console, requests) is tests/viewer/viewer.test.mjs, run by .ci/run.

#[path = "common/mod.rs"]
mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn mbdc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mbdc")).args(args).current_dir(common::root()).output().expect("run mbdc")
}

/// A fresh directory for one test's files.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbdc-view-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch directory");
    d
}

fn ok(out: &std::process::Output) {
    assert!(out.status.success(), "mbdc failed: {}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
}

/// The page's text and its embedded data.
fn page(path: &Path) -> (String, serde_json::Value) {
    let html = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let start = r#"<script type="application/json" id="mbdc-data">"#;
    let from = html.find(start).expect("the page embeds its data") + start.len();
    let len = html[from..].find("</script>").expect("the data's script ends");
    let data = serde_json::from_str(&html[from..from + len]).expect("the embedded data is JSON");
    (html, data)
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().expect("an array").iter().map(|x| x.as_f64().expect("a number")).collect()
}

/// The CSV's column `name`, by time.
fn csv_column(path: &Path, name: &str) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(path).expect("results CSV");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let k = header.iter().position(|h| h.split(' ').next() == Some(name)).unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("number")).collect();
            (v[0], v[k])
        })
        .collect()
}

#[test]
fn the_page_is_self_contained() {
    let d = scratch("offline");
    ok(&mbdc(&["view", "models/benchmarks/pendulum.mbd", "-o", d.to_str().unwrap(), "--quiet"]));
    let (html, _) = page(&d.join("swing_view.html"));
    // Nothing is fetched: no element names a source or a style sheet, no script imports.
    for bad in ["src=", "href=", "<link", "@import", "url(", "import(", "fetch(", "XMLHttpRequest", "<iframe"] {
        assert!(!html.contains(bad), "the page contains `{bad}`");
    }
    // The one web address in the page is the XHTML namespace, a name three.js passes to
    // createElementNS (never loaded).
    let addresses: Vec<&str> = html.match_indices("http").map(|(i, _)| &html[i..(i + 28).min(html.len())]).collect();
    assert!(addresses.iter().all(|a| *a == "http://www.w3.org/1999/xhtml"), "{addresses:?}");
    assert!(html.contains("OrbitControls") || html.contains("orbit"), "three.js's camera controls are inlined");
    assert!(html.len() > 300_000, "three.js is inlined ({} bytes)", html.len());
}

/// The pendulum (models/benchmarks/pendulum.mbd: L = 1 m, the bob a point mass below the
/// pivot at angle 0, θ(0) = 90°): the bob's frame is at (L sin θ, −L cos θ) and turned by θ
/// about z, which is the exact kinematics of a pin at the origin. θ is read from the CSV of
/// `mbdc sim`, a different run of the same analysis; both sample at the same times, and the
/// integrator is deterministic, so the two agree to rounding (1e-12 m; the poses are
/// evaluated from q by the viewer's columns, θ by the model's outputs).
#[test]
fn pendulum_poses_follow_the_joint_angle() {
    let d = scratch("pendulum");
    let dir = d.to_str().unwrap();
    ok(&mbdc(&["view", "models/benchmarks/pendulum.mbd", "-o", dir, "--quiet"]));
    ok(&mbdc(&["sim", "models/benchmarks/pendulum.mbd", "-o", dir, "--quiet"]));
    let (_, v) = page(&d.join("swing_view.html"));
    let times = numbers(&v["times"]);
    // 10 s every 10 ms: 1001 samples, all shown.
    assert_eq!(times.len(), 1001);
    assert_eq!(v["recorded"].as_u64(), Some(1001));
    assert_eq!(v["planar"].as_bool(), Some(true));
    let bob = &v["bodies"][0];
    assert_eq!(bob["name"].as_str(), Some("bob"));
    let (pos, quat) = (numbers(&bob["position"]), numbers(&bob["orientation"]));
    assert_eq!((pos.len(), quat.len()), (3 * 1001, 4 * 1001));
    // t = 0: θ = 90°, the bob level with the pivot at x = L.
    for (got, want) in pos[..3].iter().zip([1.0, 0.0, 0.0]) {
        assert!((got - want).abs() < 1e-12, "bob at t = 0: {:?}", &pos[..3]);
    }
    let theta = csv_column(&d.join("swing.csv"), "theta");
    assert_eq!(theta.len(), times.len());
    for k in [137, 500, 1000] {
        let (t, th) = theta[k];
        assert!((times[k] - t).abs() < 1e-12, "frame {k} at {} s, CSV row at {t} s", times[k]);
        let want = [th.sin(), -th.cos(), 0.0];
        for c in 0..3 {
            assert!((pos[3 * k + c] - want[c]).abs() < 1e-12, "bob at t = {t}: {:?}, want {want:?}", &pos[3 * k..3 * k + 3]);
        }
        // Turned by θ about z: q = ±(0, 0, sin θ/2, cos θ/2).
        let q = &quat[4 * k..4 * k + 4];
        let (s, c) = ((0.5 * th).sin(), (0.5 * th).cos());
        let dot = q[2] * s + q[3] * c;
        assert!((dot.abs() - 1.0).abs() < 1e-12 && q[0].abs() < 1e-12 && q[1].abs() < 1e-12, "orientation {q:?} at θ = {th}");
    }
    // The pivot is drawn at the origin, its axis along z (a planar model's revolute).
    let pivot = &v["joints"][0];
    assert_eq!(pivot["kind"].as_str(), Some("revolute"));
    assert!(pivot["at"]["body"].is_null());
    assert_eq!(numbers(&pivot["axis"]), vec![0.0, 0.0, 1.0]);
}

/// Long runs are cut to 2000 frames spread evenly, the first and the last sample kept.
#[test]
fn long_runs_are_subsampled() {
    let d = scratch("long");
    let text =
        std::fs::read_to_string(common::model("benchmarks/pendulum.mbd")).unwrap().replace("record every 10 ms", "record every 1 ms");
    let file = d.join("long.mbd");
    std::fs::write(&file, text).unwrap();
    let out = mbdc(&["view", file.to_str().unwrap(), "-o", d.to_str().unwrap()]);
    ok(&out);
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(said.contains("2000 frames (subsampled from 10001 recorded samples)"), "{said}");
    let (_, v) = page(&d.join("swing_view.html"));
    let times = numbers(&v["times"]);
    assert_eq!((times.len(), v["recorded"].as_u64()), (2000, Some(10001)));
    assert_eq!((times[0], times[1999]), (0.0, 10.0));
    assert!(times.windows(2).all(|w| w[1] > w[0]));
}

/// The flexible pendulum (models/benchmarks/flexible_pendulum.mbd: 10 beam elements, 3
/// modes, tip at node 10): the page's mesh deformed by its modal coordinates, Σₖ Φ_tip,k ηₖ,
/// is the tip deflection the model's own output `tip_v` measures (position of the tip in the
/// beam's frame, y), at every frame (1e-12 m: the same modes and η, summed in another order).
#[test]
fn flexible_mesh_deforms_with_the_modes() {
    let d = scratch("flexible");
    let dir = d.to_str().unwrap();
    ok(&mbdc(&["view", "models/benchmarks/flexible_pendulum.mbd", "-o", dir, "--quiet"]));
    ok(&mbdc(&["sim", "models/benchmarks/flexible_pendulum.mbd", "-o", dir, "--quiet"]));
    let (_, v) = page(&d.join("swing_view.html"));
    let f = &v["flexible"][0];
    let (nodes, modes) = (f["nodes"].as_array().unwrap().len(), f["modes"].as_u64().unwrap() as usize);
    assert_eq!((nodes, modes, f["edges"].as_array().unwrap().len()), (11, 3, 10));
    let (shapes, eta) = (numbers(&f["shapes"]), numbers(&f["eta"]));
    let frames = numbers(&v["times"]).len();
    assert_eq!((shapes.len(), eta.len()), (nodes * modes * 3, frames * modes));
    let tip = csv_column(&d.join("swing.csv"), "tip_v");
    assert_eq!(tip.len(), frames);
    let mut largest = 0.0f64;
    for (k, &(t, want)) in tip.iter().enumerate() {
        let got: f64 = (0..modes).map(|m| shapes[3 * (10 * modes + m) + 1] * eta[k * modes + m]).sum();
        assert!((got - want).abs() < 1e-12, "tip deflection at t = {t}: page {got}, output {want}");
        largest = largest.max(want.abs());
    }
    // The beam does bend (so the comparison is not of zeros).
    assert!(largest > 1e-3, "largest tip deflection {largest} m");
}

/// A file without a simulation has nothing to view (E0504); a non-simulation named with
/// `--analysis` is a usage error like `mbdc sim`'s.
#[test]
fn nothing_to_view() {
    let d = scratch("nothing");
    let file = d.join("static.mbd");
    std::fs::write(
        &file,
        "model M {\n    gravity = [0, 0, 0] m/s^2\n    body bob: rigid { mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }\n    joint slide: prismatic(ground, bob, axis = x)\n    spring_damper spring on slide { k = 100 N/m }\n}\nequilibrium rest on M { }\n",
    )
    .unwrap();
    let out = mbdc(&["view", file.to_str().unwrap(), "-o", d.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("E0504"), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(!d.join("rest_view.html").exists());
}

/// A model with errors stops `mbdc view` before any run, with its diagnostics (as JSON lines
/// with `--message-format json`, as every command), and writes no page.
#[test]
fn errors_in_the_model_are_reported_as_by_every_command() {
    let d = scratch("bad");
    let bad = d.join("bad.mbd");
    std::fs::write(
        &bad,
        "model M {\n    body b: rigid { mass = 1 kg, inertia = [1, 1, 1] kg*m^2, colour = 2 }\n}\nsimulate run on M { duration = 1 s }\n",
    )
    .unwrap();
    let out = mbdc(&["view", bad.to_str().unwrap(), "-o", d.to_str().unwrap(), "--message-format", "json"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<serde_json::Value> = err.lines().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}"))).collect();
    assert!(lines.iter().any(|v| v["code"] == "E0206" && v["severity"] == "error"), "{err}");
    assert!(!d.join("run_view.html").exists());
}

/// `mbdc sim --view` writes the simulation's results and, beside them, the page `mbdc view`
/// writes: the results' CSV byte for byte that of `mbdc sim`, the page byte for byte that of
/// `mbdc view` (both runs are deterministic), its path printed; `--analysis` picks the one.
#[test]
fn sim_view_writes_the_page_beside_the_results() {
    let (d, plain, viewed) = (scratch("sim-view"), scratch("sim-plain"), scratch("sim-page"));
    let out = mbdc(&["sim", "models/benchmarks/pendulum.mbd", "--view", "-o", d.to_str().unwrap()]);
    ok(&out);
    let said = String::from_utf8_lossy(&out.stderr);
    let page_path = d.join("swing_view.html");
    assert!(said.contains(&format!("swing: 3-D view of 1001 frames -> {}", page_path.display())), "{said}");
    ok(&mbdc(&["sim", "models/benchmarks/pendulum.mbd", "-o", plain.to_str().unwrap(), "--quiet"]));
    ok(&mbdc(&["view", "models/benchmarks/pendulum.mbd", "-o", viewed.to_str().unwrap(), "--quiet"]));
    let bytes = |p: PathBuf| std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    assert!(bytes(d.join("swing.csv")) == bytes(plain.join("swing.csv")), "the results differ from `mbdc sim`'s");
    assert!(bytes(page_path) == bytes(viewed.join("swing_view.html")), "the page differs from `mbdc view`'s");
    // A file of a simulation and an equilibrium: every analysis runs, the simulation gets
    // its page; with `--analysis` only the one named runs.
    let two = scratch("sim-view-two");
    let file = two.join("two.mbd");
    std::fs::write(&file, format!("{SLIDE}simulate bounce on M {{ duration = 1 s }}\nequilibrium rest on M {{ }}\n")).unwrap();
    let listing = |dir: &Path| {
        let mut files: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        files.sort();
        files
    };
    let (all, named) = (two.join("all"), two.join("named"));
    ok(&mbdc(&["sim", file.to_str().unwrap(), "--view", "-o", all.to_str().unwrap(), "--quiet"]));
    assert_eq!(listing(&all), ["bounce.csv", "bounce.json", "bounce_view.html", "rest.csv", "rest.json"]);
    ok(&mbdc(&["sim", file.to_str().unwrap(), "--view", "--analysis", "bounce", "-o", named.to_str().unwrap(), "--quiet"]));
    assert_eq!(listing(&named), ["bounce.csv", "bounce.json", "bounce_view.html"]);
}

/// A mass on a spring along x, started 0.1 m out.
const SLIDE: &str = "model M {\n    gravity = [0, 0, 0] m/s^2\n    body bob: rigid { mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }\n    joint slide: prismatic(ground, bob, axis = x) { initial = 0.1 m }\n    spring_damper spring on slide { k = 100 N/m }\n}\n";

/// `--view` of an analysis that is not a simulation is E0504 before anything runs (no result
/// file is written), naming its kind; so is `--view` on a file without a simulation.
#[test]
fn sim_view_of_a_non_simulation_is_refused() {
    let d = scratch("sim-view-static");
    let file = d.join("static.mbd");
    std::fs::write(&file, format!("{SLIDE}equilibrium rest on M {{ }}\n")).unwrap();
    let out = mbdc(&["sim", file.to_str().unwrap(), "--view", "--analysis", "rest", "-o", d.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("E0504") && err.contains("`rest` is not a simulation") && err.contains("`equilibrium` analysis"), "{err}");
    assert!(err.contains("`--view` draws a `simulate` analysis"), "{err}");
    assert!(!d.join("rest.json").exists() && !d.join("rest_view.html").exists());
    let out = mbdc(&["sim", file.to_str().unwrap(), "--view", "-o", d.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("E0504") && err.contains("has no simulation to view"), "{err}");
    assert!(!d.join("rest.json").exists());
}

//! Plots that engineers read (issue 20, items 4 and 5): the Campbell diagram of a rotor with
//! known frequencies, labelled by dominant coordinates and with its excitation lines; the
//! mode-shape plots of `mbdc modes`; progress kept off a non-terminal; parameters with units
//! in the results' JSON.

mod common;

use std::process::Command;

fn mbdc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mbdc")).args(args).current_dir(common::root()).output().expect("run mbdc")
}

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("mbdc-plots-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// How many SVG `<text>` elements hold exactly `text`.
fn texts(svg: &str, text: &str) -> usize {
    svg.split("</text>").filter(|t| t.rsplit('>').next().is_some_and(|c| c.trim() == text)).count()
}

// A hub driven at Ω = W with two rigid blades on flap hinges at e = 0.5 m from the shaft,
// each a slender body of m = 10 kg with its centre of mass d = 2 m beyond the hinge
// (inertia about it Ix = 0.1, Iy = Iz = 40/3 kg·m²), held by flap springs K₀ = 2000 and
// K₁ = 4000 N·m/rad. The hub is driven, so the blades do not couple: each flaps at
//   ω² = (K + Ω² (m d (e + d) + Iz − Ix)) / (Iy + m d²)
// (Lagrange's equation of a rigid body flapping about a hinge on a turning hub, linearized
// about β = 0; for a slender blade the centrifugal term is Ω² (I_hinge + e m d), the
// Southwell form of Bramwell, Done & Balmford, "Bramwell's Helicopter Dynamics", 2nd ed.,
// 2001, §5.2). Exact to round-off in the linear model.
const M: f64 = 10.0;
const D: f64 = 2.0;
const E: f64 = 0.5;
const IX: f64 = 0.1;
const IYZ: f64 = 40.0 / 3.0;
const K: [f64; 2] = [2000.0, 4000.0];

fn two_blade_rotor() -> String {
    format!(
        "model Rotor {{
    gravity = [0, 0, 0] m/s^2
    param W = 0 rad/s
    body hub: rigid {{ mass = 20 kg, inertia = [2, 2, 2] kg*m^2 }}
    joint spin: revolute(ground, hub, axis = z) {{ driven = W * t }}
    for i in 0..2 {{
        body blade[i]: rigid {{
            mass = {M} kg, inertia = [{IX}, {IYZ}, {IYZ}] kg*m^2
            at = [(1 - 2 * i) * {cg}, 0, 0] m
        }}
        joint flap[i]: revolute(hub, blade[i], at = [(1 - 2 * i) * {E}, 0, 0] m, axis = y) {{
            spring = ({k0} + {dk} * i) * 1 N*m/rad
        }}
    }}
}}

campbell rotor on Rotor {{
    about = given
    rotor_speed = W
    speeds = [0, 15, 30, 45, 60] rpm
}}
",
        cg = E + D,
        k0 = K[0],
        dk = K[1] - K[0],
    )
}

/// ω of blade `b`'s flap mode at rotor speed Ω \[rad/s\].
fn flap(b: usize, omega: f64) -> f64 {
    ((K[b] + omega * omega * (M * D * (E + D) + IYZ - IX)) / (IYZ + M * D * D)).sqrt()
}

/// The Campbell diagram of the two-blade rotor: frequencies in Hz against the analytic flap
/// frequencies (relative 1e-9: the linear model is exact, the rest is the eigensolver's
/// round-off), the speed axis in rpm, each mode labelled by its blade and hinge with all of
/// its kinetic energy, and the excitation lines of a two-bladed rotor: 1P, 2P and 2P … 8P
/// (B to 4B), each reaching the highest frequency (1.757 Hz) past a fifth of the speed
/// range (8P at 13.2 rpm, 22 % of 60 rpm); no 3P, which is not a multiple of two blades.
#[test]
fn campbell_of_a_two_blade_rotor() {
    let s = common::compile_text(&two_blade_rotor());
    let r = mbdc::analysis::campbell(&s, 0).unwrap();
    let rpm = [0.0, 15.0, 30.0, 45.0, 60.0];
    let got_rpm = r.speeds_rpm.as_ref().expect("a rotation rate");
    for (a, b) in got_rpm.iter().zip(rpm) {
        assert!((a - b).abs() < 1e-9, "{got_rpm:?}");
    }
    assert_eq!(r.blades, Some(2));
    assert_eq!(r.modes.len(), 2);
    for (k, m) in r.modes.iter().enumerate() {
        assert_eq!(m.group, format!("blade[{k}]"));
        assert_eq!(m.coordinate, format!("flap[{k}]"));
        assert!((m.energy_share - 1.0).abs() < 1e-12, "{}", m.energy_share);
        assert_eq!(m.label, format!("blade[{k}] flap[{k}] (100 %)"));
        for (i, n) in rpm.iter().enumerate() {
            let want = flap(k, n * 2.0 * std::f64::consts::PI / 60.0) / (2.0 * std::f64::consts::PI);
            let f = m.frequency_hz[i];
            assert!((f - want).abs() / want < 1e-9, "blade {k} at {n} rpm: {f} Hz vs {want} Hz");
        }
    }
    let svg = mbdc::post::campbell::chart(&r).svg().unwrap();
    assert_eq!(texts(&svg, "rotor speed [rpm]"), 1);
    assert_eq!(texts(&svg, "frequency [Hz]"), 1);
    for line in ["1P", "2P", "4P", "6P", "8P"] {
        assert_eq!(texts(&svg, line), 1, "{line} drawn and labelled");
    }
    for line in ["3P", "5P", "10P"] {
        assert_eq!(texts(&svg, line), 0, "{line} is not drawn");
    }
    for k in 0..2 {
        assert_eq!(texts(&svg, &format!("blade[{k}] flap[{k}] (100 %)")), 1, "legend entry of blade {k}");
    }
}

/// `mbdc linearize` writes the Campbell plot beside its table, and (stderr not a terminal)
/// draws no progress bar; the table names the modes.
#[test]
fn campbell_files_and_no_progress_off_a_terminal() {
    let dir = tmpdir("campbell");
    let file = dir.join("rotor.mbd");
    std::fs::write(&file, two_blade_rotor()).unwrap();
    for command in ["linearize", "sim"] {
        let out = mbdc(&[command, file.to_str().unwrap(), "-o", dir.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{err}");
        assert!(!err.contains("ETA") && !err.contains("[=") && !err.contains('\u{1b}'), "no progress bar: {err}");
        assert!(String::from_utf8_lossy(&out.stdout).contains("mode 1: blade[0] flap[0] (100 %)"));
        for f in ["rotor.csv", "rotor.json", "rotor.svg", "rotor.png"] {
            assert!(dir.join(f).is_file(), "{f}");
        }
    }
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("rotor.json")).unwrap()).unwrap();
    assert_eq!(json["modes"][1]["group"], "blade[1]");
    assert!((json["speeds_rpm"][4].as_f64().unwrap() - 60.0).abs() < 1e-9);
}

/// A Floquet analysis run by `mbdc linearize` and `mbdc sim` with stderr a pipe: its result
/// and no progress bar (the bar of its shooting passes is for terminals; the stages it is
/// told are checked in tests/physics/floquet.rs, its fractions in analysis::progress).
#[test]
fn floquet_draws_no_progress_off_a_terminal() {
    let dir = tmpdir("floquet");
    let file = dir.join("forced.mbd");
    std::fs::write(
        &file,
        "model Forced {
    gravity = [0, 0, 0] m/s^2
    body m: rigid { mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }
    joint s: prismatic(ground, m, axis = x) { force = 4 N/m * coordinate(s) + 0.3 N*s/m * rate(s) - 2 N * cos(1.5 * t / 1 s) }
}
floquet forced on Forced { period = 2 * pi / 1.5 * 1 s, steps = 16 }
",
    )
    .unwrap();
    for command in ["linearize", "sim"] {
        let out = mbdc(&[command, file.to_str().unwrap(), "-o", dir.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{err}");
        assert!(
            !err.contains("ETA") && !err.contains("[=") && !err.contains("shooting pass") && !err.contains('\u{1b}'),
            "no progress bar: {err}"
        );
        assert!(dir.join("forced.json").is_file());
    }
}

// A steel cantilever along x, 2 m, 20 elements: EI = 2.1e11 Pa × (0.05⁴/12 m⁴), ρA =
// 7850 kg/m³ × 0.05² m²; its first bending frequency is f₁ = (1.8751²/2π) √(EI/(ρA L⁴))
// (Euler–Bernoulli, e.g. Blevins, "Formulas for Natural Frequency and Mode Shape", 1979,
// table 8-1): 10.44 Hz. The square section bends alike in y and z, so modes 1 and 2 share it.
const BEAM: &str = "model Beam {
    gravity = [0, 0, 0] m/s^2
    const s = section(EA = 5.25e8 N, EIy = 1.09375e5 N*m^2, EIz = 1.09375e5 N*m^2, GJ = 1e5 N*m^2, mass = 19.625 kg/m)
    body beam: flexible {
        mesh = beam3d(from = [0, 0, 0] m, to = [2, 0, 0] m, elements = 20, section = s)
        modes = component(4, clamped = node(0))
        damping = 0
    }
    joint root: fixed(ground, beam)
}

modes bending on Beam { body = beam }
";

/// `mbdc modes` writes the mode-shape plots beside the JSON and CSV: SVG and PNG, a panel
/// per mode titled with its frequency (the Euler–Bernoulli value within 0.5 %: 20 cubic
/// elements are good to 1e-4 on the first mode), the deformed line over the undeformed one.
/// A file without a `modes` analysis gets the plots of every flexible body too.
#[test]
fn modes_writes_shape_plots() {
    let dir = tmpdir("modes");
    let file = dir.join("beam.mbd");
    std::fs::write(&file, BEAM).unwrap();
    let out = mbdc(&["modes", file.to_str().unwrap(), "-o", dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("bending_shapes.svg") && err.contains("bending_shapes.png"), "{err}");
    let png = std::fs::read(dir.join("bending_shapes.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(dir.join("bending_shapes.svg")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("bending.json")).unwrap()).unwrap();
    let f1 = json["modes"][0]["frequency_hz"].as_f64().unwrap();
    let (ei, rho_a, l): (f64, f64, f64) = (1.09375e5, 19.625, 2.0);
    let exact = 1.8751f64.powi(2) / (2.0 * std::f64::consts::PI) * (ei / (rho_a * l.powi(4))).sqrt();
    assert!((f1 - exact).abs() / exact < 5e-3, "{f1} Hz vs {exact} Hz");
    let modes = json["modes"].as_array().unwrap();
    assert_eq!(texts(&svg, "undeformed"), modes.len(), "a panel per mode, each with its legend");
    for m in modes {
        let title = format!("mode {}: {:.4} Hz (", m["mode"], m["frequency_hz"].as_f64().unwrap());
        assert!(svg.contains(&title), "{title}");
    }
    // Without the analysis: the body's own mode set, plotted as well.
    let bare = dir.join("bare.mbd");
    std::fs::write(&bare, BEAM.replace("modes bending on Beam { body = beam }", "")).unwrap();
    let out = mbdc(&["modes", bare.to_str().unwrap(), "-o", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let svg = std::fs::read_to_string(dir.join("beam_modes_shapes.svg")).unwrap();
    assert_eq!(texts(&svg, "undeformed"), 4);
}

/// The results' JSON gives every parameter with its unit (the SI unit of its declared
/// dimension; the equilibrium report lists them the same way); a `set` on the command line
/// shows in SI.
#[test]
fn parameters_with_units_in_json() {
    let dir = tmpdir("params");
    let d = dir.to_str().unwrap();
    let out = mbdc(&["sim", "models/benchmarks/pendulum.mbd", "-o", d, "--set", "length=400 cm", "-q"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("swing.json")).unwrap()).unwrap();
    let params = json["params"].as_array().unwrap();
    let length = params.iter().find(|p| p["name"] == "length").unwrap();
    assert_eq!(length["value"], 4.0);
    assert_eq!(length["unit"], "m");
    let mass = params.iter().find(|p| p["name"] == "bob_mass").unwrap();
    assert_eq!(mass["unit"], "kg");
}

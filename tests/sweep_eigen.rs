//! Sweeps of eigenvalue analyses: a `linearize` analysis' modes per case against the
//! closed forms of a damped oscillator and an inverted pendulum, a `modes` analysis of a
//! cantilever swept over its bending stiffness (a compile-time argument: one mode set per
//! value) against Euler–Bernoulli, a `campbell` diagram of a two-blade rotor swept over its
//! flap stiffness against the flap frequency's closed form, failed cases, the sweep's JSON
//! record and the plot over the diagram's speeds.

mod common;
use common::{num, rows};

use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

fn tmpdir(name: &str) -> PathBuf {
    common::tmpdir("sweep-eigen", name)
}

/// Runs `mbdc sweep FILE -o OUT --backend interp EXTRA…`; its stdout and stderr.
fn sweep(file: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["sweep", file.to_str().unwrap(), "-o", out.to_str().unwrap(), "--backend", "interp"];
    args.extend(extra);
    let o = common::mbdc(&args);
    let msg = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "mbdc {args:?}:\n{msg}");
    msg
}

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!((got - want).abs() <= rel * want.abs(), "{what}: {got} against {want} (relative {:e})", (got - want).abs() / want.abs());
}

/// A mass on a spring and a damper along a slide, no gravity: m ẍ + c ẋ + k x = 0.
const OSCILLATOR: &str = "model Oscillator {
    gravity = [0, 0, 0] m/s^2
    param k = 100 N/m
    param m = 2 kg
    param c = 4 N*s/m
    body bob: rigid { mass = m, inertia = [1, 1, 1] kg*m^2 }
    joint slide: prismatic(ground, bob, axis = x)
    spring_damper spring on slide { k = k, c = c }
    output travel = coordinate(slide)
}
linearize lin on Oscillator { }
sweep stiff on lin {
    grid = { k = [100, 200, 400, 1000] N/m, c = [0, 1, 4, 10] N*s/m }
    results = { f = frequency(1), fd = damped_frequency(1), zeta = damping(1), n = unstable, re = max_real, f2 = frequency(2) }
    plot = true
}
";

/// A sweep of the mass–spring–damper over k × c: every case's single mode has the closed
/// forms of m ẍ + c ẋ + k x = 0 (any vibrations text, e.g. Meirovitch, Elements of
/// Vibration Analysis, 2nd ed., 1986, §1.5): natural frequency √(k/m)/2π, damped frequency
/// √(k/m − c²/4m²)/2π, damping ratio c/(2√(km)), Re λ = −c/2m, no growing mode, and no
/// second mode (an empty cell). The linear model is exact (a linear spring and damper), so
/// the only error is the eigensolver's round-off: 1e-9 relative (1e-12 absolute for ζ = 0).
/// The parallel run's table is the serial run's byte for byte.
#[test]
fn a_linearize_sweep_gives_the_damped_oscillator_closed_forms() {
    let d = tmpdir("msd");
    let f = d.join("msd.mbd");
    std::fs::write(&f, OSCILLATOR).unwrap();
    sweep(&f, &d.join("one"), &["--jobs", "1"]);
    let msg = sweep(&f, &d.join("two"), &["--jobs", "2"]);
    assert!(msg.contains("16 cases, 16 run"), "{msg}");
    let t = rows(&d.join("two/stiff.csv"));
    assert_eq!(t[0], ["case", "name", "k [N/m]", "c [N*s/m]", "f [Hz]", "fd [Hz]", "zeta [1]", "n [1]", "re [1/s]", "f2 [Hz]", "status"]);
    assert_eq!(t.len(), 17);
    let m = 2.0;
    for r in &t[1..] {
        let (k, c) = (num(&r[2]), num(&r[3]));
        assert_eq!(r[10], "ok", "{r:?}");
        close(num(&r[4]), (k / m).sqrt() / TAU, 1e-9, "natural frequency");
        close(num(&r[5]), (k / m - c * c / (4.0 * m * m)).sqrt() / TAU, 1e-9, "damped frequency");
        let zeta = c / (2.0 * (k * m).sqrt());
        assert!((num(&r[6]) - zeta).abs() <= 1e-9 * zeta + 1e-12, "{r:?}: ζ {zeta}");
        assert_eq!(r[7], "0", "{r:?}");
        assert!((num(&r[8]) + c / (2.0 * m)).abs() <= 1e-9 * c / (2.0 * m) + 1e-12, "{r:?}: Re λ {}", -c / (2.0 * m));
        assert_eq!(r[9], "", "one mode only");
    }
    for file in ["stiff.csv", "stiff_envelope.csv", "stiff.arrow", "stiff.json"] {
        assert_eq!(std::fs::read(d.join("one").join(file)).unwrap(), std::fs::read(d.join("two").join(file)).unwrap(), "{file}");
    }
    // The plots against the swept parameters, one per numeric result.
    assert!(d.join("two/stiff_zeta.svg").is_file());
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("two/stiff.json")).unwrap()).unwrap();
    assert_eq!(json["kind"], "linearize");
    assert_eq!(json["builds"].as_array().unwrap().len(), 1);
    assert_eq!(json["builds"][0]["cases"], 16);
}

/// An inverted pendulum on a torsional spring: a point mass m at height L over a pivot,
/// I θ̈ = (m g L − k) θ with I = m L² (plus the body's own 0.01 kg·m²). Below k = m g L
/// the upright position is unstable: one growing mode, λ = √((m g L − k)/I); above it the
/// mode oscillates at √((k − m g L)/I)/2π without damping (Re λ at round-off, counted as
/// not growing). Exact linear model: 1e-9.
#[test]
fn growing_modes_are_counted_with_their_rate() {
    let d = tmpdir("pendulum");
    let f = d.join("pendulum.mbd");
    std::fs::write(
        &f,
        "model Pendulum {
    gravity = [0, 0, -9.81] m/s^2
    param k = 10 N*m/rad
    body bob: rigid { mass = 2 kg, inertia = [0.01, 0.01, 0.01] kg*m^2, at = [0, 0, 0.5] m }
    joint pivot: revolute(ground, bob, at = [0, 0, 0] m, axis = y) { spring = k }
    output angle = coordinate(pivot)
}
linearize upright on Pendulum { about = given }
sweep springs on upright {
    list = { k = [2, 5, 9, 20, 40] N*m/rad }
    results = { n = unstable, re = max_real, f = frequency(1), zeta = damping(1) }
}
",
    )
    .unwrap();
    sweep(&f, &d.join("out"), &[]);
    let t = rows(&d.join("out/springs.csv"));
    let (m, g, l) = (2.0, 9.81, 0.5);
    let i = 0.01 + m * l * l;
    for r in &t[1..] {
        let k = num(&r[2]);
        let net = k - m * g * l;
        if net < 0.0 {
            assert_eq!(r[3], "1", "{r:?}");
            close(num(&r[4]), (-net / i).sqrt(), 1e-9, "growth rate");
        } else {
            assert_eq!(r[3], "0", "{r:?}");
            close(num(&r[5]), (net / i).sqrt() / TAU, 1e-9, "frequency");
            assert!(num(&r[6]).abs() < 1e-9, "{r:?}");
        }
    }
}

/// A steel cantilever, 2 m, 20 cubic elements, its bending stiffness EI a compile-time
/// argument (a mesh property: the mode set is computed from constants). Swept over four
/// values, one of them twice: three mode sets. Euler–Bernoulli: f_n = (β_n L)² √(EI/(ρA L⁴))/2π
/// with β₁L = 1.875104, β₂L = 4.694091 (Blevins, Formulas for Natural Frequency and Mode
/// Shape, 1979, table 8-1); the square section bends alike in y and z, so modes 1, 2 are the
/// first bending pair and 3, 4 the second. The stiffness matrix of a bending mode is linear in
/// EI and the mass matrix does not depend on it, so every frequency scales exactly as √EI:
/// the ratio to the first case's within 1e-10 (the eigensolver's convergence), and the
/// frequencies within the 20-element mesh's discretization error of the continuum (1e-4 on
/// the first mode, 1e-3 on the second).
#[test]
fn a_modes_sweep_over_the_bending_stiffness_scales_as_its_root() {
    let d = tmpdir("beam");
    let f = d.join("beam.mbd");
    std::fs::write(
        &f,
        "model Beam(EI = 1.09375e5 N*m^2) {
    gravity = [0, 0, 0] m/s^2
    body beam: flexible {
        mesh = beam3d(from = [0, 0, 0] m, to = [2, 0, 0] m, elements = 20,
            section = section(EA = 5.25e8 N, EIy = EI, EIz = EI, GJ = 1e5 N*m^2, mass = 19.625 kg/m))
        modes = component(4, clamped = node(0))
        damping = 0.02
    }
    joint root: fixed(ground, beam)
}
modes bending on Beam { body = beam }
sweep stiffness on bending {
    list = { EI = [1.09375e5, 2.1875e5, 4.375e5, 2.1875e5, 1e6] N*m^2 }
    results = { f1 = frequency(1), f2 = frequency(2), f3 = frequency(3), zeta = damping(1) }
}
",
    )
    .unwrap();
    let msg = sweep(&f, &d.join("out"), &[]);
    assert!(msg.contains("4 builds of the mode set"), "{msg}");
    let t = rows(&d.join("out/stiffness.csv"));
    assert_eq!(t[0], ["case", "name", "EI [kg*m^3/s^2]", "f1 [Hz]", "f2 [Hz]", "f3 [Hz]", "zeta [1]", "status"]);
    let (ei0, f0) = (num(&t[1][2]), [num(&t[1][3]), num(&t[1][4]), num(&t[1][5])]);
    let (rho_a, l) = (19.625, 2.0f64);
    for r in &t[1..] {
        assert_eq!(r[7], "ok");
        let ei = num(&r[2]);
        for (j, f0j) in f0.iter().enumerate() {
            close(num(&r[3 + j]) / f0j, (ei / ei0).sqrt(), 1e-10, &format!("mode {} at EI = {ei}", j + 1));
        }
        let eb = |bl: f64| bl * bl * (ei / (rho_a * l.powi(4))).sqrt() / TAU;
        close(num(&r[3]), eb(1.875104), 1e-4, "first bending");
        close(num(&r[4]), eb(1.875104), 1e-4, "first bending, other plane");
        close(num(&r[5]), eb(4.694091), 1e-3, "second bending");
        assert_eq!(num(&r[6]), 0.02);
    }
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("out/stiffness.json")).unwrap()).unwrap();
    let builds = json["builds"].as_array().unwrap();
    assert_eq!(builds.len(), 4);
    assert_eq!(builds[1]["cases"], 2, "the repeated value shares its build: {builds:?}");
    assert_eq!(builds[1]["arguments"][0], 2.1875e5);
}

// The two-blade rotor of tests/plots.rs: a hub driven at Ω with two rigid blades on flap
// hinges at e = 0.5 m, each m = 10 kg with its centre of mass d = 2 m beyond the hinge
// (Ix = 0.1, Iy = Iz = 40/3 kg·m²), flap springs K0 and K0 + 2000 N·m/rad. Each blade flaps at
//   ω² = (K + Ω² (m d (e + d) + Iz − Ix)) / (Iy + m d²)
// (Bramwell, Done & Balmford, "Bramwell's Helicopter Dynamics", 2nd ed., 2001, §5.2).
const ROTOR: &str = "model Rotor {
    gravity = [0, 0, 0] m/s^2
    param W = 0 rad/s
    param K0 = 2000 N*m/rad
    body hub: rigid { mass = 20 kg, inertia = [2, 2, 2] kg*m^2 }
    joint spin: revolute(ground, hub, axis = z) { driven = W * t }
    for i in 0..2 {
        body blade[i]: rigid {
            mass = 10 kg, inertia = [0.1, 40 / 3, 40 / 3] kg*m^2
            at = [(1 - 2 * i) * 2.5, 0, 0] m
        }
        joint flap[i]: revolute(hub, blade[i], at = [(1 - 2 * i) * 0.5, 0, 0] m, axis = y) {
            spring = K0 + 2000 N*m/rad * i
        }
    }
    output flap0 = coordinate(flap[0])
}
campbell rotor on Rotor {
    about = given
    rotor_speed = W
    speeds = [0, 15, 30, 45, 60] rpm
}
sweep springs on rotor {
    grid = { K0 = [1000, 2000, 3000] N*m/rad }
    results = { f1 = frequency(1), f2 = frequency(2, 30 rpm), zeta = damping(1, 60 rpm), n = unstable }
    plot = true
}
";

fn flap(k: f64, omega: f64) -> f64 {
    let (m, d, e, ix, iyz) = (10.0, 2.0, 0.5, 0.1, 40.0 / 3.0);
    ((k + omega * omega * (m * d * (e + d) + iyz - ix)) / (iyz + m * d * d)).sqrt() / TAU
}

/// The Campbell sweep: `frequency(1)` is a column per speed (`f1@15rpm`), each the closed
/// form of blade 0's flap at that speed for the case's K0 (1e-9: exact linear model);
/// `frequency(2, 30 rpm)` blade 1's (K0 + 2000) at 30 rpm; no damping, nothing grows. The
/// plot `springs_f1.svg` is f1 over the rotor speed in rpm, one curve per case.
#[test]
fn a_campbell_sweep_gives_the_flap_frequencies_at_every_speed() {
    let d = tmpdir("rotor");
    let f = d.join("rotor.mbd");
    std::fs::write(&f, ROTOR).unwrap();
    sweep(&f, &d.join("out"), &[]);
    let t = rows(&d.join("out/springs.csv"));
    let rpm = [0.0, 15.0, 30.0, 45.0, 60.0];
    let mut header = vec!["case".to_string(), "name".into(), "K0 [N*m/rad]".into()];
    header.extend(rpm.iter().map(|n| format!("f1@{n}rpm [Hz]")));
    header.extend(["f2 [Hz]".to_string(), "zeta [1]".into(), "n [1]".into(), "status".into()]);
    assert_eq!(t[0], header);
    for r in &t[1..] {
        let k0 = num(&r[2]);
        for (j, n) in rpm.iter().enumerate() {
            close(num(&r[3 + j]), flap(k0, n * PI / 30.0), 1e-9, &format!("blade 0 at {n} rpm, K0 = {k0}"));
        }
        close(num(&r[8]), flap(k0 + 2000.0, PI), 1e-9, "blade 1 at 30 rpm");
        assert!(num(&r[9]).abs() < 1e-9, "{r:?}");
        assert_eq!((r[10].as_str(), r[11].as_str()), ("0", "ok"));
    }
    let svg = std::fs::read_to_string(d.join("out/springs_f1.svg")).unwrap();
    for text in ["W [rpm]", "f1 [Hz]", "K0 = 1000 N*m/rad", "K0 = 3000 N*m/rad"] {
        assert!(svg.contains(&format!(">{text}<")) || svg.contains(text), "{text} in the plot");
    }
    assert!(!d.join("out/springs_f1@15rpm.svg").exists(), "a column per speed is not plotted on its own");
}

/// A case whose operating point cannot be found (no spring: nothing holds the mass against
/// gravity, E0607) or whose model is refused (a negative mass, E0401) keeps its code in the
/// table; the other cases have their results, and the JSON counts the failures by code.
#[test]
fn failed_linearizations_are_recorded_with_their_code() {
    let d = tmpdir("fail");
    let f = d.join("fail.mbd");
    std::fs::write(
        &f,
        OSCILLATOR.replace("gravity = [0, 0, 0] m/s^2", "gravity = [-9.81, 0, 0] m/s^2").replace(
            "grid = { k = [100, 200, 400, 1000] N/m, c = [0, 1, 4, 10] N*s/m }",
            "list = { k = [100, 0, 200] N/m, m = [2, 2, -1] kg }",
        ),
    )
    .unwrap();
    let msg = sweep(&f, &d.join("out"), &[]);
    assert!(msg.contains("W0601"), "{msg}");
    let t = rows(&d.join("out/stiff.csv"));
    let status: Vec<&str> = t[1..].iter().map(|r| r.last().unwrap().as_str()).collect();
    assert_eq!(status, ["ok", "E0607", "E0401"]);
    close(num(&t[1][4]), (100.0f64 / 2.0).sqrt() / TAU, 1e-9, "the case that ran");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("out/stiff.json")).unwrap()).unwrap();
    assert_eq!((json["ok"].clone(), json["failed"].clone()), (1.into(), 2.into()));
    assert_eq!(json["failures"]["E0607"], 1);
}

/// The NREL 5-MW stability map (models/nrel5mw/nrel5mw.mbd, `stability_map`): the operating
/// Campbell diagram at four pitch angles. Its pitch-0 case is the base analysis itself, so
/// each of its columns `fK@SPEED` holds the bits of mode K's frequency at that speed in
/// `mbdc linearize --analysis operating`'s table; the structure has positive structural
/// damping on every mode and no aerodynamics, so no mode grows at any speed or pitch.
#[test]
fn the_nrel_5mw_stability_map_is_its_campbell_diagram_per_pitch() {
    let d = tmpdir("nrel5mw");
    let file = common::model("nrel5mw/nrel5mw.mbd");
    let file = file.to_str().unwrap();
    let out = d.to_str().unwrap();
    let o = common::mbdc(&["linearize", file, "-o", out, "--analysis", "operating"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = common::mbdc(&["sweep", file, "-o", out, "--analysis", "stability_map"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let campbell = rows(&d.join("operating.csv"));
    let map = rows(&d.join("stability_map.csv"));
    assert_eq!(map.len(), 5);
    let header = &map[0];
    let zero = &map[1];
    assert_eq!(zero[2], "0");
    for k in 1..=8 {
        // The columns of mode k, in speed order (12.1 rpm is `f1@12.1rpm`: the speed shown
        // to 9 digits, where the diagram's own table has 12.100000000000001).
        let cols: Vec<usize> = (0..header.len()).filter(|&i| header[i].starts_with(&format!("f{k}@"))).collect();
        assert_eq!(cols.len(), campbell.len() - 1);
        for (speed, &col) in campbell[1..].iter().zip(&cols) {
            let shown: f64 = header[col][format!("f{k}@").len()..].split("rpm").next().unwrap().parse().unwrap();
            assert!((shown - num(&speed[0])).abs() < 1e-9, "{} at {}", header[col], speed[0]);
            assert_eq!(zero[col], speed[2 * k - 1], "mode {k} at {} rpm", speed[0]);
        }
    }
    let (n, growth) = (header.iter().position(|h| h == "unstable [1]").unwrap(), header.iter().position(|h| h == "growth [1/s]").unwrap());
    for r in &map[1..] {
        assert_eq!((r[n].as_str(), r.last().unwrap().as_str()), ("0", "ok"));
        assert!(num(&r[growth]) < 0.0, "{r:?}");
    }
    assert!(d.join("stability_map_f6.svg").is_file());
}

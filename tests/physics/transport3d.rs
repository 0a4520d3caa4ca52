//! The three-dimensional transport (models/transport/transport3d.mbd) and its CS-25 one-gear
//! and lateral-drift landings (landing_cases3d.mbd), against the planar model, statics, the
//! bicycle model of a turn, symmetry, and Newton–Euler on the whole aircraft.

use crate::common;
use crate::common::{num, rows};
use mbdc::backend::Backend;

/// The M05 (taxi) and M14 (landing) masses of the transport [kg] (README).
const M05: f64 = 293_227.0;
const M14: f64 = 176_259.0;
const G: f64 = 9.81;

/// transport3d.mbd's model with `extra` outputs and states before its closing brace and
/// `analysis` in place of its own analyses; `use "./transport.mbd"` made absolute at run time.
fn text3d(extra: &str, analysis: &str) -> String {
    let model = std::fs::read_to_string(common::model("transport/transport3d.mbd")).unwrap();
    let planar = common::model("transport/transport.mbd");
    let model = model.replace("\"./transport.mbd\"", &format!("{:?}", planar.to_str().unwrap()));
    let anchor = "    output lift = wing.lift\n}";
    assert!(model.contains(anchor), "transport3d.mbd changed: update the test's anchor");
    let model = model.replacen(anchor, &format!("    output lift = wing.lift\n{extra}}}"), 1);
    let cut = model.find("\nsimulate ").expect("the first analysis");
    format!("{}\n{analysis}\n", &model[..cut])
}

fn max(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::MIN, f64::max)
}

fn min(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::MAX, f64::min)
}

/// The landing analysis of landing_cases3d.mbd, tightened to rtol 1e-8 (the comparisons
/// below are of two models' solutions, so the integrators' errors must be far below them).
const LANDING3D: &str = "simulate landing on Transport3d(spin_up = true) {
    ground_speed = 120 kn
    duration = 1 s
    rtol = 1e-8
    atol = 1e-8
    record every 1 ms
    set centre_mass = 6923.6 kg
    set sink_rate = 3.05 m/s
    set lift_ratio = 1
    set pitch0 = 0.5 deg
    set drop = 0.02 m + 0.1 m + 5.5 m * sin(pitch0) + (3 m * abs(sin(roll0)) + 3.5 m * cos(roll0)) * cos(pitch0) - 3.5 m
}";

/// The symmetric landing of the 3-D model (level attitude, main wheels first: pitch 0.5°,
/// 3.05 m/s, lift = weight, spin-up) against the planar model's case 2 of landing_cases.mbd.
/// The two models have the same bodies, masses, inertias, gear curves and runway profile
/// (every 3-D track carries the planar runway's seeded roughness); each planar main gear is
/// one side's gear, as each 3-D main gear is; the 3-D nose fork's steering drive holds 0 and
/// the side forces have no slip angle to act on. In the symmetric motion the 3-D model's
/// roll, yaw and side slip stay at round-off, so the two solutions are one, to the
/// integrators' error (rtol 1e-8 on different state vectors: a quaternion and body-axis
/// speeds against a plane's coordinates). Both start from the same state: the 3-D run is
/// given the planar case's `drop` expression, 0.12 m + 5.5 m sin θ − 3.5 m (1 − cos θ): the
/// wheel 5.5 m aft of and 3.5 m below the pitch axis falls by 5.5 m sin θ and rises by
/// 3.5 m (1 − cos θ) as the airframe pitches (landing_cases3d.mbd writes the 2 cm exactly
/// from the wheel's own position).
/// Tolerances: peak loads and strokes to 1e-6 (measured 1.5e-9–5e-9), every sample of the
/// vertical loads to 1e-6 of the peak (1.7e-7), of the pitch rate to 1e-5 of its peak
/// (1.3e-6); the drag's sharp fall at the end of the spin-up moves by a fraction of a step
/// between the two runs (3e-4 of the peak at a sample), so it is compared by its peak.
#[test]
fn the_symmetric_landing_equals_the_planar_models() {
    let planar_text = std::fs::read_to_string(common::model("transport/landing_cases.mbd")).unwrap();
    let planar_text = planar_text
        .replace("\"./transport.mbd\"", &format!("{:?}", common::model("transport/transport.mbd").to_str().unwrap()))
        .replace("    rtol = 1e-7\n", "    rtol = 1e-8\n")
        .replace("    set lift_ratio = 1\n", "    set lift_ratio = 1\n    set pitch0 = 0.5 deg\n");
    assert!(planar_text.contains("    rtol = 1e-8\n"), "landing_cases.mbd changed: update the test's tolerance");
    let planar_drop = "    set drop = 0.12 m + 5.5 m * sin(pitch0) - 3.5 m * (1 - cos(pitch0))\n";
    assert!(planar_text.contains(planar_drop), "landing_cases.mbd changed: update the test's drop");
    let s2 = common::compile_text(&planar_text);
    let t2 = common::run_session(&s2, Backend::Cranelift);
    let drop3 = LANDING3D.lines().find(|l| l.trim_start().starts_with("set drop")).unwrap();
    let s3 = common::compile_text(&text3d("", &LANDING3D.replace(drop3, planar_drop.trim_end())));
    let t3 = common::run_session(&s3, Backend::Cranelift);
    assert_eq!(t2.times, t3.times);
    for (name, samples) in [
        ("main_l.load", true),
        ("main_r.load", true),
        ("nose.load", true),
        ("main_l.stroke", true),
        ("nose.stroke", true),
        ("main_l.drag", false),
        ("nose.drag", false),
    ] {
        let (a, b) = (common::col(&t2, name), common::col(&t3, name));
        let (pa, pb) = (max(&a), max(&b));
        assert!((pa - pb).abs() < 1e-6 * pa, "{name}: planar peak {pa}, 3-D {pb}");
        if samples {
            for k in 0..a.len() {
                assert!((a[k] - b[k]).abs() < 1e-6 * pa, "{name} at {} s: planar {} 3-D {}", t2.times[k], a[k], b[k]);
            }
        }
    }
    let (q2, q3) = (common::col(&t2, "pitch_rate"), common::col(&t3, "rates.y"));
    let qmax = q2.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for k in 0..q2.len() {
        assert!((q2[k] - q3[k]).abs() < 1e-5 * qmax, "pitch rate at {} s: planar {} 3-D {}", t2.times[k], q2[k], q3[k]);
    }
    // Symmetry: left and right alike, no roll or yaw beyond round-off.
    let (l, r) = (common::col(&t3, "main_l.load"), common::col(&t3, "main_r.load"));
    for k in 0..l.len() {
        assert!((l[k] - r[k]).abs() < 1e-6 * max(&l), "left {} right {} at {} s", l[k], r[k], t3.times[k]);
    }
    for c in ["attitude.x", "attitude.z"] {
        assert!(common::col(&t3, c).iter().all(|a| a.abs() < 1e-6), "{c} (deg)");
    }
}

/// The aircraft let down onto its gears from 6.3 mm above the runway and settled for 20 s with
/// its airframe modes damped at 50 % (`sets`: more `set` lines), recording the wheels', the
/// airframe origin's positions and its rotation matrix.
fn settled(sets: &str) -> mbdc::solve::Trajectory {
    let extra = "    output wheel_n = position(nose.fork)\n    output wheel_l = position(main_l.fork)\n    output wheel_r = position(main_r.fork)\n    output origin = position(centre)\n    output turn = rotation_matrix(centre)\n";
    let analysis = format!(
        "simulate settle on Transport3d(modal_damping = 0.5) {{\n    set drop = 6.3 mm\n{sets}    duration = 20 s\n    rtol = 1e-9\n    atol = 1e-9\n    record every 100 ms\n}}"
    );
    let s = common::compile_text(&text3d(extra, &analysis));
    common::run_session(&s, Backend::Cranelift)
}

/// The aircraft at rest on its three gears (M05), settled from its drawn position with the
/// airframe modes damped at 50 %: the tire loads carry the weight and the moments about the
/// centre of gravity balance. Statics of three supports in a line of two (the mains at
/// y = ±3 m) and one (the nose at y = 0) is determinate: F_nose = W (x_cg − x_m)/(x_n − x_m)
/// and F_l = F_r = (W − F_nose)/2 for a centre of gravity on the centre line, with x the
/// wheel centres' and the centre of gravity's positions along the runway at rest. The centre
/// of gravity at rest is the drawn one, turned and moved with the centre section: from the
/// README's masses, x_cg = −2.675 m, z_cg = 3.961 m in the drawing (the flexible bodies' sag
/// moves their masses along the body's z, which the pitch of 0.33° turns by 6·10⁻³ of itself
/// into x: under 1 mm, 3·10⁻⁵ of the wheelbase). Tolerances: the weight to 1e-6 W (the
/// motion left after 20 s: its momentum rate), the split to 1e-4 W.
#[test]
fn the_aircraft_at_rest_carries_its_weight_with_the_static_split() {
    let tr = settled("");
    let last = |c: &str| *common::col(&tr, c).last().unwrap();
    let w = M05 * G;
    let (fn_, fl, fr) = (last("nose.load"), last("main_l.load"), last("main_r.load"));
    assert!((fn_ + fl + fr - w).abs() < 1e-6 * w, "loads {fn_} + {fl} + {fr} vs W {w}");
    // The centre of gravity of the drawing (README masses, all at z = 4 m but the gears at
    // 0.5 m): centre section 123 891.6 kg at x = −5; forward fuselage 59 985 kg at 22.5 and
    // its cockpit 2 000 kg at 42; aft fuselage 50 000 kg at −20 and the tail 5 000 kg at −40;
    // the wings 2 × 25 002 kg at −8; nose gear 372.4 kg at 33; main gears 2 × 987 kg at −5.5.
    let parts = [
        (123_891.6, -5.0, 4.0),
        (59_985.0, 22.5, 4.0),
        (2_000.0, 42.0, 4.0),
        (50_000.0, -20.0, 4.0),
        (5_000.0, -40.0, 4.0),
        (50_004.0, -8.0, 4.0),
        (372.4, 33.0, 0.5),
        (1_974.0, -5.5, 0.5),
    ];
    let m: f64 = parts.iter().map(|p| p.0).sum();
    assert!((m - M05).abs() < 1e-6, "{m}");
    let (xc, zc) = (parts.iter().map(|p| p.0 * p.1).sum::<f64>() / m, parts.iter().map(|p| p.0 * p.2).sum::<f64>() / m);
    // Turned with the centre section (its origin drawn at [0, 0, 4] m).
    let rot = |i: usize, j: usize| last(&format!("turn.{}{}", i + 1, j + 1));
    let x_cg = last("origin.x") + rot(0, 0) * xc + rot(0, 2) * (zc - 4.0);
    let (x_n, x_m) = (last("wheel_n.x"), 0.5 * (last("wheel_l.x") + last("wheel_r.x")));
    let expect_n = w * (x_cg - x_m) / (x_n - x_m);
    assert!((fn_ - expect_n).abs() < 1e-4 * w, "nose {fn_} N vs statics {expect_n} N");
    assert!((fl - fr).abs() < 1e-6 * w, "left {fl} right {fr}");
    assert!((fl - 0.5 * (w - expect_n)).abs() < 1e-4 * w, "main {fl} N vs statics {} N", 0.5 * (w - expect_n));
}

/// A steady turn on a still runway (M05, 10 m/s, the nose wheel steered δ = 3° left). The
/// tires' side force is proportional to the load in the linear range (μ_y = 0.8 α / 0.15,
/// per unit load), so the aircraft is neutral-steer (Gillespie, *Fundamentals of Vehicle
/// Dynamics*, SAE 1992, §6: understeer gradient W_f/C_f − W_r/C_r = 0 when each axle's
/// cornering stiffness is proportional to its load) and its steady yaw rate is the
/// kinematic (zero-slip bicycle-model) one, r = V tan δ / L, at any speed, with V the speed of
/// the main-gear axle midpoint and L = 38.5 m the wheelbase. What is left: second-order terms
/// in the slip angles (about 2·10⁻³ rad here: a_y/(g · 5.3/rad)) and the steering angle, and
/// the inner and outer mains' different slip angles (±3r/V, 0.8 %, of opposite signs: second
/// order in the sum): 0.5 %. And Newton in the turn: the side forces sum to M V²/R with R the
/// radius of the circle through three points of the axle's path and V the centre of gravity's
/// speed (the momentum over M), to 0.5 % (the axle's and the centre of gravity's radii differ by
/// b²/2R, 10⁻⁵; the nose wheel's drag-free side force has a longitudinal part sin δ = 5 % of
/// it, which the sum leaves out; the wing modes and heave are settled to well under that).
#[test]
fn a_steady_turn_follows_the_bicycle_model() {
    let extra = "    output r = angular_velocity(centre).z\n    output axle = position(centre.main_axle)\n    output v_axle = velocity(centre.main_axle)\n    output p = linear_momentum()\n";
    let analysis = "simulate turn on Transport3d {
    set drop = 6.3 mm
    set forward0 = 10 m/s
    set steer_angle = 3 deg
    set steer_start = 0.5 s
    duration = 20 s
    rtol = 1e-8
    atol = 1e-8
    record every 20 ms
}";
    let s = common::compile_text(&text3d(extra, analysis));
    let tr = common::run_session(&s, Backend::Cranelift);
    let n = tr.times.len();
    let c = |name: &str| common::col(&tr, name);
    let (r, vx, vy) = (c("r"), c("v_axle.x"), c("v_axle.y"));
    let (ax, ay) = (c("axle.x"), c("axle.y"));
    let (sl, sr, sn) = (c("main_l.side"), c("main_r.side"), c("nose.side"));
    let (px, py) = (c("p.x"), c("p.y"));
    let delta = 3f64.to_radians();
    let l = 38.5;
    // Steady from 14 s on: the path's curvature r/V varies by less than 3e-3 of itself (the
    // speed itself falls slowly: nothing drives the aircraft, and the steered nose wheel's
    // side force has a part sin δ against the motion; a lightly damped sway of the flexible
    // airframe, 2 % modal damping, is left at about 2e-3).
    let k0 = tr.times.iter().position(|t| *t >= 14.0).unwrap();
    let curvature = |k: usize| r[k] / vx[k].hypot(vy[k]);
    assert!(
        (curvature(k0) - curvature(n - 1)).abs() < 3e-3 * curvature(n - 1),
        "not steady: r/V {} .. {}",
        curvature(k0),
        curvature(n - 1)
    );
    for k in [k0, (k0 + n) / 2, n - 1] {
        let v = vx[k].hypot(vy[k]);
        let kinematic = v * delta.tan() / l;
        assert!((r[k] / kinematic - 1.0).abs() < 5e-3, "yaw rate {} rad/s vs V tan δ / L = {} at {} s", r[k], kinematic, tr.times[k]);
    }
    // The circle through three points of the axle's path.
    let pts = [k0, (k0 + n) / 2, n - 1].map(|k| (ax[k], ay[k]));
    let side = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1);
    let (a, b, cc) = (side(pts[0], pts[1]), side(pts[1], pts[2]), side(pts[2], pts[0]));
    let area2 = ((pts[1].0 - pts[0].0) * (pts[2].1 - pts[0].1) - (pts[2].0 - pts[0].0) * (pts[1].1 - pts[0].1)).abs();
    let radius = a * b * cc / (2.0 * area2);
    // Averaged over the window (the sway of the flexible airframe moves the side forces
    // about their mean; Newton holds at every instant, the centripetal part on average).
    let w = (n - k0) as f64;
    let lateral = (k0..n).map(|k| sl[k] + sr[k] + sn[k] * delta.cos()).sum::<f64>() / w;
    let v2 = (k0..n).map(|k| (px[k].hypot(py[k]) / M05).powi(2)).sum::<f64>() / w;
    let centripetal = M05 * v2 / radius;
    assert!((lateral / centripetal - 1.0).abs() < 5e-3, "side forces {lateral} N vs M V²/R = {centripetal} N (R = {radius} m)");
    assert!((radius - l / delta.tan()).abs() < 5e-3 * radius, "R = {radius} m vs L / tan δ");
}

/// A bump under one main gear only (the left track: a one-cosine bump 10 m long and 5 cm
/// high at 30 kn) rolls the aircraft: the roll reaches a tenth of a degree and the right
/// gear's load changes as the airframe rolls over it, though its track is level; the same bump
/// under both mains leaves the roll at round-off (the model is symmetric to the last bit:
/// left and right are the same equations mirrored, on the same roughness).
#[test]
fn a_one_sided_bump_rolls_the_aircraft_and_a_symmetric_one_does_not() {
    let run = |left: &str, right: &str| {
        let analysis = format!(
            "simulate bump on Transport3d(modal_damping = 0.5) {{
    set drop = 6.3 mm
    ground_speed = 30 kn
    set bump_start = 100 m
    set bump_height_left = {left}
    set bump_height_right = {right}
    duration = 10 s
    rtol = 1e-8
    atol = 1e-8
    record every 10 ms
}}"
        );
        let s = common::compile_text(&text3d("", &analysis));
        common::run_session(&s, Backend::Cranelift)
    };
    let one = run("5 cm", "0 m");
    let both = run("5 cm", "5 cm");
    // The mains reach station 100 m at (100 + 5.5) m / 15.43 m/s = 6.84 s; before, the settle
    // from the drawn position is symmetric.
    let t_bump = 105.5 / (30.0 * 1852.0 / 3600.0);
    let before = one.times.iter().position(|t| *t >= t_bump - 0.1).unwrap();
    let roll = common::col(&one, "attitude.z");
    assert!(roll[..before].iter().all(|a| a.abs() < 1e-6), "roll before the bump");
    let peak = roll[before..].iter().fold(0.0f64, |m, a| m.max(a.abs()));
    assert!(peak > 0.05, "the one-sided bump rolls the aircraft: {peak}°");
    let right = common::col(&one, "main_r.load");
    let r0 = right[before];
    let change = right[before..].iter().fold(0.0f64, |m, f| m.max((f - r0).abs()));
    assert!(change > 0.01 * r0, "the right gear's load follows the roll: {change} N of {r0} N");
    let roll_both = common::col(&both, "attitude.z");
    assert!(roll_both.iter().all(|a| a.abs() < 1e-6), "a symmetric bump: roll {}°", max(&roll_both).max(-min(&roll_both)));
    let (l, r) = (common::col(&both, "main_l.load"), common::col(&both, "main_r.load"));
    assert!(l.iter().zip(&r).all(|(a, b)| (a - b).abs() < 1e-6 * a.abs().max(1.0)));
}

/// The centre of gravity of the drawing [m] for a centre-section mass `centre` [kg] (README:
/// every body at z = 4 m but the gears at 0.5 m; the beams' mass centres at their middles).
fn drawn_cg(centre: f64) -> (f64, f64, f64) {
    let parts = [
        (centre, -5.0, 4.0),
        (59_985.0, 22.5, 4.0),
        (2_000.0, 42.0, 4.0),
        (50_000.0, -20.0, 4.0),
        (5_000.0, -40.0, 4.0),
        (50_004.0, -8.0, 4.0),
        (372.4, 33.0, 0.5),
        (1_974.0, -5.5, 0.5),
    ];
    let m: f64 = parts.iter().map(|p| p.0).sum();
    (m, parts.iter().map(|p| p.0 * p.1).sum::<f64>() / m, parts.iter().map(|p| p.0 * p.2).sum::<f64>() / m)
}

/// The CS 25.483 one-gear landing (landing_cases3d.mbd case 2: rolled 3°, the right main gear
/// first), instrumented for Newton–Euler on the whole aircraft: states integrate the external
/// forces — each tire's vertical load, drag and side force (along the wheel's heading h and
/// lateral axis l from its fork's axle), the aerodynamic force and the weight — into the
/// impulse J(t), and their moments about the world origin (each tire's at its contact patch
/// P = c − (r − δ) z, the aerodynamic force at the reference point, the weight at the centre
/// of gravity, itself integrated from the momentum: r_cg(t) = r_cg(0) + ∫ p/M dt, r_cg(0) the
/// drawing's turned by the start attitude) into the angular impulse K(t). The outputs give the
/// momentum p and the angular momentum H about the origin of all bodies, rigid and flexible.
/// So p(t) − p(0) = J(t) and H(t) − H(0) = K(t) at every sample, to the integrator's error
/// (rtol 1e-9): held to 1e-6 of M g · 1 s and of M g · 1 s · 10 m.
#[test]
fn the_one_gear_landing_reactions_sum_to_the_inertial_loads_at_every_sample() {
    let (m, xc, zc) = drawn_cg(6_923.6);
    assert!((m - M14).abs() < 1e-6);
    let (phi, theta) = (3f64.to_radians(), 0.5f64.to_radians());
    // R0 = R_y(−θ) R_x(φ) about the centre section's origin [0, 0, 4] m: the drawn centre of
    // gravity (xc, 0, zc) relative to it is (xc, 0, zc − 4).
    let (dx, dz) = (xc, zc - 4.0);
    let (y1, z1) = (-dz * phi.sin(), dz * phi.cos()); // after R_x(φ)
    let (x2, z2) = (dx * theta.cos() - z1 * theta.sin(), dx * theta.sin() + z1 * theta.cos()); // after R_y(−θ)
    let cg0 = [x2, y1, 4.0 + z2];
    let mut force = [String::new(), String::new(), String::new()];
    let mut moment = [String::new(), String::new(), String::new()];
    for g in ["nose", "main_l", "main_r"] {
        let ax = format!("(position({g}.fork @ [0, 1, 0] m).x - position({g}.fork).x)");
        let ay = format!("(position({g}.fork @ [0, 1, 0] m).y - position({g}.fork).y)");
        let nrm = format!("sqrt({ax}^2 + {ay}^2)");
        let f = [
            format!("({g}.tire.side_force * {ax} - {g}.tire.drag * {ay}) / {nrm}"),
            format!("({g}.tire.side_force * {ay} + {g}.tire.drag * {ax}) / {nrm}"),
            format!("{g}.tire.force"),
        ];
        let p = [
            format!("position({g}.fork).x"),
            format!("position({g}.fork).y"),
            format!("(position({g}.fork).z - 0.6 m + {g}.tire.deflection)"),
        ];
        for i in 0..3 {
            force[i] += &format!(" + {}", f[i]);
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            moment[i] += &format!(" + {} * {} - {} * {}", p[j], f[k], p[k], f[j]);
        }
    }
    let weight = "(centre_mass + 169335.4 kg) * 9.81 m/s^2";
    let mass = "(centre_mass + 169335.4 kg)";
    let aero_p = ["position(centre.cg).x", "position(centre.cg).y", "position(centre.cg).z"];
    let aero_f = ["wing.force.x", "wing.force.y", "wing.force.z"];
    for i in 0..3 {
        force[i] += &format!(" + {}", aero_f[i]);
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        moment[i] += &format!(" + {} * {} - {} * {}", aero_p[j], aero_f[k], aero_p[k], aero_f[j]);
    }
    force[2] += &format!(" - {weight}");
    moment[0] += &format!(" - cg_y * {weight}");
    moment[1] += &format!(" + cg_x * {weight}");
    let mut extra = String::new();
    for (i, c) in ["x", "y", "z"].iter().enumerate() {
        extra += &format!("    state impulse_{c} {{\n        initial = 0 N*s\n        derivative = 0 N{}\n    }}\n", force[i]);
        extra += &format!("    state angular_{c} {{\n        initial = 0 N*m*s\n        derivative = 0 N*m{}\n    }}\n", moment[i]);
        extra +=
            &format!("    state cg_{c} {{\n        initial = {} m\n        derivative = linear_momentum().{c} / {mass}\n    }}\n", cg0[i]);
        extra += &format!("    output j_{c} = impulse_{c}\n    output k_{c} = angular_{c}\n");
    }
    extra += "    output p = linear_momentum()\n    output h = angular_momentum()\n";
    let analysis = LANDING3D
        .replace("rtol = 1e-8\n    atol = 1e-8", "rtol = 1e-9\n    atol = 1e-9")
        .replace("    set pitch0 = 0.5 deg\n", "    set pitch0 = 0.5 deg\n    set roll0 = 3 deg\n");
    let s = common::compile_text(&text3d(&extra, &analysis));
    let tr = common::run_session(&s, Backend::Cranelift);
    let scale = M14 * G * 1.0;
    for c in ["x", "y", "z"] {
        let (j, p) = (common::col(&tr, &format!("j_{c}")), common::col(&tr, &format!("p.{c}")));
        let (k, h) = (common::col(&tr, &format!("k_{c}")), common::col(&tr, &format!("h.{c}")));
        for i in 0..tr.times.len() {
            assert!((p[i] - p[0] - j[i]).abs() < 1e-6 * scale, "{c} at {} s: Δp {} vs J {}", tr.times[i], p[i] - p[0], j[i]);
            assert!((h[i] - h[0] - k[i]).abs() < 1e-6 * scale * 10.0, "{c} at {} s: ΔH {} vs K {}", tr.times[i], h[i] - h[0], k[i]);
        }
    }
    // The case is what it says: the right gear alone first, then the left; the roll angle
    // taken out by the gear; side loads from the roll's sideways motion of the patches.
    let (l, r) = (common::col(&tr, "main_l.load"), common::col(&tr, "main_r.load"));
    let first = |v: &[f64]| v.iter().position(|f| *f > 0.0).unwrap();
    assert!(first(&r) < first(&l), "the right main first");
    assert!(max(&r) > 1.5 * max(&l), "the right main takes the impact: {} vs {}", max(&r), max(&l));
    assert!(common::col(&tr, "k_x").iter().any(|k| k.abs() > 1e5), "a rolling moment");
}

/// A block on a frictionless runway with a transverse slope c (`cross_slope`), its contact's
/// force along the surface normal, started at rest at its static deflection along that normal:
/// it slides down across the track with the acceleration g sin θ along the slope, tan θ = c,
/// so y(t) = −½ g sin θ cos θ t² (downhill is to the right: the left is higher) and
/// z(t) = z₀ − ½ g sin²θ t², while the normal force stays m g cos θ (the deflection does not
/// change as it slides along the plane). The elevation under the block is c·y. Tolerances:
/// 1e-10 m (rtol 1e-10), and 1e-7 of the weight for the normal force: k = 1e6 N/m times the
/// same 1e-10 m of the deflection.
#[test]
fn a_block_slides_down_a_cross_sloped_runway() {
    let text = "model Slide {
    gravity = [0, 0, -9.81] m/s^2
    body block: rigid { mass = 100 kg, inertia = [1, 1, 1] kg*m^2, at = [0, 0, 0 m - 100 kg * 9.81 m/s^^2 / 1e6 N/m] }
    joint fly: free(ground, block)
    runway tilted { cross_slope = 0.02 }
    contact pad: wheel(block, tilted) { radius = 0 m, stiffness = 1e6 N/m }
    output p = position(block)
    output n = pad.force
    output e = pad.elevation
}
simulate slide on Slide { duration = 2 s, rtol = 1e-10, atol = 1e-12, record every 0.1 s }
"
    .replace("^^", "^");
    let s = common::compile_text(&text);
    let tr = common::run_session(&s, Backend::Interp);
    let (c, g, m, k) = (0.02f64, 9.81, 100.0, 1e6);
    let th = c.atan();
    let z0 = -m * g / k;
    let (y, z, n, e) = (common::col(&tr, "p.y"), common::col(&tr, "p.z"), common::col(&tr, "n"), common::col(&tr, "e"));
    for (i, t) in tr.times.iter().enumerate() {
        let yy = -0.5 * g * th.sin() * th.cos() * t * t;
        let zz = z0 - 0.5 * g * th.sin().powi(2) * t * t;
        assert!((y[i] - yy).abs() < 1e-10, "y at {t} s: {} vs {yy}", y[i]);
        assert!((z[i] - zz).abs() < 1e-10, "z at {t} s: {} vs {zz}", z[i]);
        assert!((n[i] - m * g * th.cos()).abs() < 1e-7 * m * g, "normal force at {t} s: {}", n[i]);
        assert!((e[i] - c * y[i]).abs() < 1e-12, "elevation at {t} s");
    }
}

/// The aircraft at rest on a runway with a 1.5 % cross slope (left side higher): its tires
/// push vertically (`along = vertical`), so it does not slide, and statics about the roll
/// axis gives the left/right split: with the three vertical loads at the wheel centres' y and
/// the weight at the centre of gravity's, F_l y_l + F_r y_r + F_n y_n = W y_cg, and their sum
/// is W. The airframe rolls with the slope, so the centre of gravity 3.5 m above the wheels
/// moves downhill and the lower (right) gear carries more. Tolerances as at rest on the level:
/// 1e-6 W for the sum, 1e-4 W for the moments' balance over the 3 m arm.
#[test]
fn on_a_cross_slope_the_lower_gear_carries_the_roll_moment() {
    let tr = settled("    set cross_slope = 0.015\n");
    let last = |c: &str| *common::col(&tr, c).last().unwrap();
    let w = M05 * G;
    let (fn_, fl, fr) = (last("nose.load"), last("main_l.load"), last("main_r.load"));
    assert!((fn_ + fl + fr - w).abs() < 1e-6 * w, "loads {fn_} + {fl} + {fr} vs W {w}");
    let (_, xc, zc) = drawn_cg(123_891.6);
    let rot = |i: usize, j: usize| last(&format!("turn.{}{}", i + 1, j + 1));
    let y_cg = last("origin.y") + rot(1, 0) * xc + rot(1, 2) * (zc - 4.0);
    let moment = fl * last("wheel_l.y") + fr * last("wheel_r.y") + fn_ * last("wheel_n.y");
    assert!((moment - w * y_cg).abs() < 1e-4 * w * 3.0, "roll moment {moment} N·m vs W y_cg = {} N·m", w * y_cg);
    assert!(fr > fl * 1.01, "the lower gear carries more: right {fr} N, left {fl} N");
    assert!(last("attitude.z") > 0.5, "the airframe rolls with the slope (left up): {}°", last("attitude.z"));
}

/// `mbdc sweep models/transport/landing_cases3d.mbd`: the four cases run; the envelope's
/// extremes are the table's, with their cases; and the loads are what the cases are: the
/// symmetric landing's mains alike and without side load, the one-gear landing's right gear
/// first and loaded above the level landing's, the drift to the left loading both mains to
/// the right (negative side force) and the crab to the left (positive: the tires' slip angle
/// is the yaw's opposite), every side load within the tire's μ_y = 0.8 of the largest vertical
/// load and every drag within μ = 0.8 of it.
#[test]
fn the_one_gear_and_drift_envelope_holds_each_cases_extremes() {
    let d = common::tmpdir("transport3d", "cs25_3d");
    let o = common::mbdc(&["sweep", "models/transport/landing_cases3d.mbd", "-o", d.to_str().unwrap(), "--backend", "cranelift"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = rows(&d.join("cs25_3d.csv"));
    assert_eq!(t.len(), 5, "four cases");
    assert!(t[1..].iter().all(|r| r.last().unwrap() == "ok"), "{t:?}");
    let col = |name: &str| t[0].iter().position(|h| h.split(' ').next() == Some(name)).unwrap_or_else(|| panic!("{name}"));
    let env = rows(&d.join("cs25_3d_envelope.csv"));
    common::assert_envelope_holds(&t, &env);
    let v = |case: usize, q: &str| num(&t[case][col(q)]);
    let level = v(1, "left_vertical_max");
    assert!((v(1, "right_vertical_max") - level).abs() < 1e-6 * level, "level: mains alike");
    assert!(v(1, "left_side_max").abs() < 1e-3 * level && v(1, "left_side_min").abs() < 1e-3 * level, "level: no side load");
    assert!(v(2, "right_vertical_max") > 1.1 * level, "one-gear: the right gear above the level landing's");
    assert!(v(2, "right_vertical_max_time") < v(2, "left_vertical_max_time"), "one-gear: right first");
    for side in ["left", "right"] {
        assert!(v(3, &format!("{side}_side_min")) < -0.1 * level, "drift to the left: side load to the right");
        assert!(v(4, &format!("{side}_side_max")) > 0.2 * level, "crab to the left: side load to the left");
    }
    for case in 1..=4 {
        for g in ["nose", "left", "right"] {
            let vert = v(case, &format!("{g}_vertical_max"));
            if g != "nose" {
                let side = v(case, &format!("{g}_side_max")).max(-v(case, &format!("{g}_side_min")));
                assert!(side <= 0.8 * vert + 1e-6, "case {case} {g}: side {side} N over μ_y × {vert} N");
                assert!(v(case, &format!("{g}_drag_max")) <= 0.8 * vert + 1e-6, "case {case} {g}: drag over μ F_z");
            }
        }
    }
}

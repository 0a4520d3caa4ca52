//! The transport's CS-25 landing cases (models/transport/landing_cases.mbd): lift equal to
//! the weight, spin-up drag, and the load envelope. Newton on the whole aircraft: the gear
//! reactions, the aerodynamic force and the weight sum to the rate of change of its momentum
//! at every sample; and the envelope's values are the cases' maxima of their time histories.

use crate::common;
use crate::common::{num, rows};
use mbdc::backend::Backend;

/// The transport instrumented for Newton's second law on the whole aircraft: two states
/// integrate the external forces — the three tires' vertical loads and friction (−drag, along
/// x), the aerodynamic force and the weight −M g — into the impulse J(t), and the outputs give
/// the linear momentum p(t) of all bodies, rigid and flexible (the modal momentum included).
/// The strut loads, stops and joint reactions are internal. So p(t) − p(0) = J(t) at every
/// sample, to the integrator's error (rtol 1e-9 here: held to 1e-6 of the impulse of the
/// weight over the run, M g · 1 s).
fn instrumented(pitch_deg: f64) -> String {
    let model = std::fs::read_to_string(common::model("transport/transport.mbd")).unwrap();
    let anchor = "    output lift = wing.lift\n}";
    assert!(model.contains(anchor), "transport.mbd changed: update the test's anchor");
    let states = r#"    output lift = wing.lift
    state impulse_x {
        initial = 0 N*s
        derivative = wing.force.x - nose.tire.drag - main_l.tire.drag - main_r.tire.drag
    }
    state impulse_z {
        initial = 0 N*s
        derivative = wing.force.z + nose.tire.force + main_l.tire.force + main_r.tire.force - (centre_mass + 169335.4 kg) * 9.81 m/s^2
    }
    output j_x = impulse_x
    output j_z = impulse_z
    output p = linear_momentum()
    output lift_z = wing.force.z
}"#;
    let model = model.replacen(anchor, states, 1);
    // The study's runs (gen_alpha: not for models with states) are left out.
    let cut = model.find("/// Taxi at 30 kn").expect("the first analysis");
    format!(
        "{}\nsimulate level on Transport(spin_up = true) {{\n    ground_speed = 120 kn\n    duration = 1 s\n    rtol = 1e-9\n    atol = 1e-9\n    record every 2 ms\n    set centre_mass = 6923.6 kg\n    set sink_rate = 3.05 m/s\n    set lift_ratio = 1\n    set pitch0 = {pitch_deg} deg\n    set drop = 0.12 m + 5.5 m * sin(pitch0) - 3.5 m * (1 - cos(pitch0))\n}}\n",
        &model[..cut]
    )
}

#[test]
fn the_level_landing_reactions_sum_to_the_inertial_loads_at_every_sample() {
    let s = common::compile_text(&instrumented(0.0));
    let tr = common::run_session(&s, Backend::Cranelift);
    let (jx, jz, px, pz) = (common::col(&tr, "j_x"), common::col(&tr, "j_z"), common::col(&tr, "p.x"), common::col(&tr, "p.z"));
    let weight = 176259.0 * 9.81;
    let scale = weight * 1.0;
    for k in 0..tr.times.len() {
        assert!((pz[k] - pz[0] - jz[k]).abs() < 1e-6 * scale, "z at {} s: Δp {} vs J {}", tr.times[k], pz[k] - pz[0], jz[k]);
        assert!((px[k] - px[0] - jx[k]).abs() < 1e-6 * scale, "x at {} s: Δp {} vs J {}", tr.times[k], px[k] - px[0], jx[k]);
    }
    // The loads did something: the gear took the sink (p_z from −M v to about 0 and beyond)
    // and the spin-up drag pushed the aircraft back.
    assert!(pz[0] < -0.99 * 176259.0 * 3.05, "p_z(0) = {}", pz[0]);
    assert!(jz.iter().cloned().fold(f64::MIN, f64::max) > 0.9 * 176259.0 * 3.05);
    assert!(jx.iter().cloned().fold(f64::MAX, f64::min) < -1e4, "a spin-up drag impulse");
    // Lift = weight within v²/V² = 0.24 % (a constant C_L set for the touch-down airspeed
    // √(V² + v²): q falls by that factor as the sink stops; transport.mbd), and 2Δu/V more
    // where the spin-up drag has slowed the aircraft by Δu = |J_x|/M against the air.
    let speed = 120.0 * 1852.0 / 3600.0;
    let du = jx.iter().fold(0.0f64, |a, j| a.max(j.abs())) / 176259.0;
    let bound = 3.05f64.powi(2) / (speed * speed) + 2.0 * du / speed;
    for l in common::col(&tr, "lift_z") {
        assert!((l / weight - 1.0).abs() < 1.05 * bound, "lift {l} N vs weight {weight} N");
    }
}

/// The envelope of `mbdc sweep models/transport/landing_cases.mbd`: every case runs; each
/// quantity's envelope maximum and minimum are the table's, with their cases; each table
/// value is the maximum (or minimum) of that case's time history run alone; and the loads are
/// physically bounded: the friction drag never exceeds μ = 0.8 times the vertical load, the
/// stroke stays within the strut's travel, and in the tail-down case the nose gear carries
/// nothing.
#[test]
fn the_landing_envelope_holds_each_cases_extremes() {
    let d = common::tmpdir("lift", "cs25");
    let o = common::mbdc(&["sweep", "models/transport/landing_cases.mbd", "-o", d.to_str().unwrap(), "--backend", "cranelift"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = rows(&d.join("cs25.csv"));
    assert_eq!(t.len(), 4, "three cases");
    assert!(t[1..].iter().all(|r| r.last().unwrap() == "ok"), "{t:?}");
    let col = |name: &str| t[0].iter().position(|h| h.split(' ').next() == Some(name)).unwrap_or_else(|| panic!("{name}"));
    let env = rows(&d.join("cs25_envelope.csv"));
    common::assert_envelope_holds(&t, &env);
    // Case 3 (tail down, 6.5°) run alone: the table's extremes are its time history's.
    let path = common::model("transport/landing_cases.mbd");
    let s = common::compile(&path, &[("pitch0", "6.5 deg")]);
    let tr = common::run_session(&s, Backend::Cranelift);
    let hist = |name: &str| common::col(&tr, name);
    let max = |v: &[f64]| v.iter().cloned().fold(f64::MIN, f64::max);
    let min = |v: &[f64]| v.iter().cloned().fold(f64::MAX, f64::min);
    let case = &t[3];
    for (q, h, f) in [
        ("main_vertical_max", "main_l.load", true),
        ("main_drag_max", "main_l.drag", true),
        ("main_drag_min", "main_l.drag", false),
        ("main_stroke_max", "main_l.stroke", true),
        ("nose_vertical_max", "nose.load", true),
    ] {
        let v = hist(h);
        let x = if f { max(&v) } else { min(&v) };
        // The same equations, parameters and integrator on the same back end: the same bits.
        assert_eq!(num(&case[col(q)]), x, "{q}");
    }
    assert_eq!(num(&case[col("nose_vertical_max")]), 0.0, "tail down: the nose gear stays off the runway");
    // Coulomb's bound at every sample of the case, and the travel.
    for (fz, fx) in hist("main_l.load").iter().zip(hist("main_l.drag")) {
        assert!(fx.abs() <= 0.8 * fz + 1e-6, "drag {fx} N over μ × {fz} N");
    }
    for r in &t[1..] {
        assert!(num(&r[col("main_stroke_max")]) < 0.5, "{r:?}");
        assert!(num(&r[col("main_drag_max")]) <= 0.8 * num(&r[col("main_vertical_max")]) + 1e-6, "{r:?}");
        assert!(num(&r[col("main_drag_max")]) > 0.5 * 0.8 * num(&r[col("main_vertical_max")]), "a spin-up drag near μ F_z: {r:?}");
    }
}

//! The components of `std` (`std::wheel`, `std::rotor`): each instantiated equals the model
//! written out by hand, bit for bit, and moves as its closed form says — a wheel spun up and
//! braked by a constant axle torque (α = T/J), a blade on a locked pitch bearing flapping at
//! the Euler–Bernoulli cantilever frequency.

use crate::common;
use mbdc::backend::Backend;
use mbdc::driver;

/// The names of the instances' elements as the hand-flattened text writes them: each
/// `(prefix, flat)` replaced in order (`main.` → `main_`).
fn flat_names(s: &str, prefixes: &[(&str, &str)]) -> String {
    prefixes.iter().fold(s.to_string(), |s, (p, f)| s.replace(p, f))
}

/// The equations and the motion of a model with components equal those of the same model
/// written by hand, to the last bit (the names aside).
fn assert_same_as_flattened(with: &str, flat: &str, prefixes: &[(&str, &str)]) {
    let (with, flat) = (common::compile_text(with), common::compile_text(flat));
    let (bw, bf) = (with.model(0).expect("built"), flat.model(0).expect("built"));
    let (ew, ef) = (driver::equations_text(bw, false), driver::equations_text(bf, false));
    assert_eq!(flat_names(&ew, prefixes), ef);
    let (tw, tf) = (common::run_session(&with, Backend::Interp), common::run_session(&flat, Backend::Interp));
    let cw: Vec<String> = tw.columns.iter().map(|c| flat_names(&c.name, prefixes)).collect();
    let cf: Vec<String> = tf.columns.iter().map(|c| c.name.clone()).collect();
    assert_eq!(cw, cf);
    assert_eq!(tw.times, tf.times);
    assert!(tw.values.len() > 100);
    assert!(tw.values.iter().zip(&tf.values).all(|(a, b)| a.to_bits() == b.to_bits()), "trajectories differ");
}

const WHEELS: &str = r#"
use std::wheel::{Wheel, WheelWithTire}
model Cart {
    space   = planar
    gravity = [0, -9.81] m/s^2
    param motor = 40 N*m
    body frame: rigid { mass = 100 kg, inertia = 20 kg*m^2, at = [0, 0.5] m }
    joint slide: prismatic(ground, frame, axis = y) { initial = 0.01 m }
    runway road { }
    instance front = Wheel(mount = frame, at = [1, 0.5] m, mass = 15 kg, inertia = 0.6 kg*m^2, torque = motor,
                           bearing_damping = 0.05 N*m*s/rad)
    instance rear = WheelWithTire(mount = frame, at = [-1, 0.5] m, track = road, mass = 20 kg, inertia = 0.9 kg*m^2,
                                  radius = 0.5 m, tire_stiffness = 2e5 N/m, tire_damping = 2e3 N*s/m, spin = 3 rad/s)
}
simulate roll on Cart { duration = 0.5 s, record every 5 ms }
"#;

const WHEELS_FLAT: &str = r#"
model Cart {
    space   = planar
    gravity = [0, -9.81] m/s^2
    param motor = 40 N*m
    body frame: rigid { mass = 100 kg, inertia = 20 kg*m^2, at = [0, 0.5] m }
    joint slide: prismatic(ground, frame, axis = y) { initial = 0.01 m }
    runway road { }
    body front_hub: rigid { mass = 15 kg, inertia = 0.6 kg*m^2, at = [1, 0.5] m }
    joint front_axle: revolute(frame, front_hub, at = [1, 0.5] m, axis = z) {
        torque = -motor
        damper = 0.05 N*m*s/rad
        rate = 0 rad/s
    }
    output front_angle = coordinate(front_axle)
    output front_spin_rate = rate(front_axle)
    body rear_wheel_hub: rigid { mass = 20 kg, inertia = 0.9 kg*m^2, at = [-1, 0.5] m }
    joint rear_wheel_axle: revolute(frame, rear_wheel_hub, at = [-1, 0.5] m, axis = z) {
        torque = -(0 N*m)
        damper = 0 N*m*s/rad
        rate = 3 rad/s
    }
    output rear_wheel_angle = coordinate(rear_wheel_axle)
    output rear_wheel_spin_rate = rate(rear_wheel_axle)
    contact rear_tire: wheel(rear_wheel_hub, road) {
        radius = 0.5 m
        stiffness = 2e5 N/m
        damping = 2e3 N*s/m
        along = vertical
    }
    output rear_tire_force = rear_tire.force
    output rear_tire_drag = rear_tire.drag
    output rear_tire_slip = rear_tire.slip
}
simulate roll on Cart { duration = 0.5 s, record every 5 ms }
"#;

/// `std::wheel`'s `Wheel` and `WheelWithTire` (a nested instance) are the elements written
/// out by hand: the same equations and the same trajectory to the bit.
#[test]
fn std_wheels_are_the_hand_flattened_model_bit_for_bit() {
    assert_same_as_flattened(WHEELS, WHEELS_FLAT, &[("front.", "front_"), ("rear.", "rear_"), ("rear_wheel.", "rear_wheel_")]);
}

/// A wheel of polar moment J on a fixed axle under a constant axle torque T turns with
/// α = T/J: spun up from rest, ω(t) = T t/J and θ = T t²/(2J); braked from ω₀ by a torque
/// −T (a `param` switched by an event), it stops at t = J ω₀/T, where an event on the axle's
/// rate (a measurement in the condition) ends the run. Gravity acts at the axle, so it adds
/// no moment. Tolerances 1e-10: the motion is polynomial in t, which the 7th-order method
/// integrates exactly to round-off.
#[test]
fn a_wheel_spins_up_and_down_at_torque_over_inertia() {
    let (j, t_axle, w0) = (0.8, 12.0, 30.0);
    let text = format!(
        r#"
        use std::wheel::Wheel
        model Rig {{
            space   = planar
            gravity = [0, -9.81] m/s^2
            param torque = {t_axle} N*m
            instance w = Wheel(mount = ground, at = [0, 1] m, mass = 25 kg, inertia = {j} kg*m^2, torque = torque)
        }}
        simulate spin_up on Rig {{ duration = 2 s, record every 10 ms }}
        simulate brake on Rig {{
            duration = 5 s
            record every 10 ms
            initial w.axle.rate = {w0} rad/s
            set torque = -{t_axle} N*m
            when stopped: rate(w.axle) < 0 rad/s {{ stop }}
        }}"#
    );
    let s = common::compile_text(&text);
    let (up, _) = mbdc::analysis::simulate(&s, 0, Backend::Interp).unwrap();
    assert!(up.error.is_none(), "{:?}", up.error);
    let (w, theta) = (common::col(&up, "w.spin_rate"), common::col(&up, "w.angle"));
    for (k, t) in up.times.iter().enumerate() {
        let alpha = t_axle / j;
        assert!((w[k] - alpha * t).abs() < 1e-10 * (1.0 + alpha * t), "ω({t}) = {} vs {}", w[k], alpha * t);
        assert!((theta[k] - 0.5 * alpha * t * t).abs() < 1e-10 * (1.0 + alpha * t * t), "θ({t})");
    }
    let (down, _) = mbdc::analysis::simulate(&s, 1, Backend::Interp).unwrap();
    assert!(down.error.is_none(), "{:?}", down.error);
    let stop = down.stopped_by.as_ref().expect("the wheel stops").time;
    let want = j * w0 / t_axle;
    assert!((stop - want).abs() < 1e-10 * want, "stopped at {stop} s, expected {want} s");
}

/// A uniform blade: flap stiffness EI_y (bending along the sections' z, `normal`) a hundred
/// times below the edgewise EI_z, so that the first mode is the first flap mode; a polar mass
/// moment (about the blade axis) and no rotary inertia of the sections, which the
/// Euler–Bernoulli frequency leaves out.
const BLADE_SECTION: &str =
    "section(EA = 1e9 N, EIy = 2e5 N*m^2, EIz = 2e7 N*m^2, GJ = 1e5 N*m^2, mass = 10 kg/m, inertia = [0.5, 0, 0] kg*m)";

fn blades(pitch: &str) -> String {
    format!(
        r#"
        use std::rotor::PitchedBlade
        model Rotor {{
            gravity = [0, 0, -9.81] m/s^2
            param pitch = {pitch}
            const s = {BLADE_SECTION}
            body hub: rigid {{ mass = 50 kg, inertia = diag(4, 4, 4) * 1 kg*m^2 }}
            joint shaft: revolute(ground, hub, axis = x) {{ rate = 1 rad/s }}
            for i in 0..2 {{
                instance blade[i] = PitchedBlade(hub = hub, at = [0, 0, 0.5] m, orientation = rotate_x(i * 180 deg) * rotate_y(-90 deg),
                                                 length = 10 m, section = s, elements = 8, mode_count = 3, pitch = pitch)
            }}
            output hub_rate = rate(shaft)
        }}
        simulate swing on Rotor {{ duration = 0.4 s, record every 2 ms }}
        "#
    )
}

fn blades_flat(pitch: &str) -> String {
    let blade = |i: usize| {
        format!(
            r#"
            body blade_{i}_blade: flexible {{
                at          = [0, 0, 0.5] m
                orientation = rotate_x({i} * 180 deg) * rotate_y(-90 deg)
                mesh        = beam3d(from = [0, 0, 0] m, to = [10 m, 0 m, 0 m], elements = 8, section = s, normal = z)
                modes       = component(3, clamped = node(0))
                damping     = 0.01
                point tip   = node(8)
            }}
            joint blade_{i}_bearing: revolute(hub, blade_{i}_blade, at = [0, 0, 0.5] m,
                                              axis = rotate_x({i} * 180 deg) * rotate_y(-90 deg) * x) {{ driven = pitch }}
            output blade_{i}_pitch_angle = coordinate(blade_{i}_bearing)
            output blade_{i}_pitch_moment = drive(blade_{i}_bearing)
            output blade_{i}_tip = position(blade_{i}_blade.tip, relative_to = blade_{i}_blade)
            "#
        )
    };
    format!(
        r#"
        model Rotor {{
            gravity = [0, 0, -9.81] m/s^2
            param pitch = {pitch}
            const s = {BLADE_SECTION}
            body hub: rigid {{ mass = 50 kg, inertia = diag(4, 4, 4) * 1 kg*m^2 }}
            joint shaft: revolute(ground, hub, axis = x) {{ rate = 1 rad/s }}
            {}
            {}
            output hub_rate = rate(shaft)
        }}
        simulate swing on Rotor {{ duration = 0.4 s, record every 2 ms }}
        "#,
        blade(0),
        blade(1)
    )
}

/// Two `std::rotor::PitchedBlade`s on a turning hub are the flexible bodies and driven pitch
/// bearings written out by hand: the same equations and trajectory to the bit.
#[test]
fn std_pitched_blades_are_the_hand_flattened_model_bit_for_bit() {
    assert_same_as_flattened(&blades("3 deg"), &blades_flat("3 deg"), &[("blade[0].", "blade_0_"), ("blade[1].", "blade_1_")]);
}

/// A `PitchedBlade` on a locked bearing (`pitch` constant) on the ground is a cantilever: its
/// first flap frequency is the Euler–Bernoulli root's, f₁ = (β₁L)² √(EI/(m L⁴))/(2π), β₁L =
/// 1.875104068711961 (the first root of cos βL cosh βL = −1; Blevins, *Formulas for Natural
/// Frequency and Mode Shape*, 1979, table 8-1). The linearization about the state at rest
/// gives it from the blade's modes; 20 Hermite elements with consistent mass leave a
/// discretization error below 1e-7 (one element is 0.5 % high and the error falls as h⁴),
/// so 1e-6 relative is the tolerance. The pitch schedule drives the bearing: in a run with
/// `pitch = 5 deg/s * t`, the bearing's angle follows it to the constraint tolerance.
#[test]
fn a_pitched_blade_on_a_locked_bearing_flaps_at_the_cantilever_frequency() {
    let (ei, m, l) = (2e5_f64, 10.0_f64, 10.0_f64);
    let text = format!(
        r#"
        use std::rotor::PitchedBlade
        model Blade {{
            gravity = [0, 0, 0] m/s^2
            instance b = PitchedBlade(hub = ground, at = [0, 0, 0] m, length = {l} m, section = {BLADE_SECTION},
                                      elements = 20, mode_count = 4, damping = 0, pitch = 2 deg)
        }}
        linearize locked on Blade {{ about = given }}
        model Scheduled {{
            gravity = [0, 0, 0] m/s^2
            instance b = PitchedBlade(hub = ground, at = [0, 0, 0] m, length = {l} m, section = {BLADE_SECTION},
                                      elements = 4, mode_count = 2, pitch = 5 deg/s * t)
        }}
        simulate pitching on Scheduled {{ duration = 1 s, record every 10 ms {{ b.pitch_angle }} }}
        "#
    );
    let s = common::compile_text(&text);
    let r = match mbdc::analysis::linearize(&s, 0) {
        Ok(r) => r,
        Err(d) => panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)),
    };
    let lowest = r.modes.iter().map(|m| m.natural_frequency_hz).fold(f64::INFINITY, f64::min);
    let beta_l = 1.875104068711961_f64;
    let want = beta_l.powi(2) * (ei / (m * l.powi(4))).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((lowest - want).abs() < 1e-6 * want, "first flap {lowest} Hz vs {want} Hz");
    let (tr, _) = mbdc::analysis::simulate(&s, 1, Backend::Interp).unwrap();
    assert!(tr.error.is_none(), "{:?}", tr.error);
    let angle = common::col(&tr, "b.pitch_angle");
    for (k, t) in tr.times.iter().enumerate() {
        let want = (5.0 * t).to_radians();
        assert!((angle[k] - want).abs() < 1e-9, "pitch at {t} s: {} vs {want}", angle[k]);
    }
}

/// A `PitchedBlade` with `actuator = true` is a position servo on its bearing: with the
/// blade's flap modes only (the torsion modes, 11 Hz here, left out; the flap modes of a beam
/// along its pitch axis do not couple with the turn about it), the pitch angle θ obeys
/// J θ̈ + c θ̇ + k (θ − θ_c) = 0 with J the blade's polar mass moment ∫ Jx dx = 0.5 kg·m ×
/// 10 m = 5 kg·m² (consistent beam mass matrices integrate it exactly). A step command θ_c =
/// 0.1 rad from rest at ω = 2π·5 rad/s, ζ = 0.4 is the underdamped step response
/// θ_c [1 − e^(−ζωt) (cos ω_d t + ζ/√(1−ζ²) sin ω_d t)], ω_d = ω √(1−ζ²), and the servo's
/// moment (`pitch_moment`) is J θ̈. DOP853 at rtol 1e-10 holds the angle to 1e-8 of θ_c.
#[test]
fn a_pitched_blade_on_an_actuator_follows_a_step_as_a_second_order_servo() {
    let (j, w, zeta, cmd) = (5.0_f64, 2.0 * std::f64::consts::PI * 5.0, 0.4_f64, 0.1_f64);
    let (k, c) = (j * w * w, 2.0 * zeta * j * w);
    let text = format!(
        r#"
        use std::rotor::PitchedBlade
        model Servo {{
            gravity = [0, 0, 0] m/s^2
            param command = {cmd} rad
            instance b = PitchedBlade(hub = ground, at = [0, 0, 0] m, length = 10 m, section = {BLADE_SECTION},
                                      elements = 6, mode_count = 2, damping = 0, pitch = command, actuator = true,
                                      actuator_stiffness = {k} N*m/rad, actuator_damping = {c} N*m*s/rad,
                                      initial_pitch = 0 rad)
        }}
        simulate step on Servo {{ duration = 0.5 s, rtol = 1e-10, atol = 1e-12, record every 5 ms {{ b.pitch_angle, b.pitch_moment }} }}
        "#
    );
    let s = common::compile_text(&text);
    let (tr, _) = mbdc::analysis::simulate(&s, 0, Backend::Interp).unwrap();
    assert!(tr.error.is_none(), "{:?}", tr.error);
    let (angle, moment) = (common::col(&tr, "b.pitch_angle"), common::col(&tr, "b.pitch_moment"));
    let wd = w * (1.0 - zeta * zeta).sqrt();
    for (n, t) in tr.times.iter().enumerate() {
        let decay = (-zeta * w * t).exp();
        let theta = cmd * (1.0 - decay * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin()));
        let rate = cmd * w / (1.0 - zeta * zeta).sqrt() * decay * (wd * t).sin();
        let accel = (k * (cmd - theta) - c * rate) / j;
        assert!((angle[n] - theta).abs() < 1e-8 * cmd, "θ at {t} s: {} vs {theta}", angle[n]);
        assert!((moment[n] - j * accel).abs() < 1e-6 * k * cmd, "moment at {t} s: {} vs {}", moment[n], j * accel);
    }
    assert!(angle.iter().any(|a| *a > 1.2 * cmd), "the step overshoots (ζ = 0.4: 25 %)");
}

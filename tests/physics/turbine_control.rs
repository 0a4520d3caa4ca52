//! The NREL baseline wind-turbine controller (`std::turbine::BaselineController`) against its
//! definition in Jonkman, Butterfield, Musial & Scott 2009, *Definition of a 5-MW Reference
//! Wind Turbine for Offshore System Development*, NREL/TP-500-38060, chapter 7 (Table 7-1):
//! the generator-torque law region by region and the gain-scheduled pitch PI law on a
//! generator held at a constant speed, and the controlled, flexible 5-MW turbine holding its
//! rated speed and power in region 3.

use crate::common;
use mbdc::backend::Backend;

/// The report's numbers (§7.2), in its own units: the torque law's corners in generator rpm,
/// the optimal-mode gain in N·m/rpm², rated power (mechanical, 5 MW / 94.4 %) and the
/// generator slip of region 2½.
const CUT_IN_RPM: f64 = 670.0;
const REGION2_RPM: f64 = 871.0;
const K_RPM2: f64 = 0.0255764;
const RATED_RPM: f64 = 1173.7;
const REGION25_END_RPM: f64 = 1161.963; // 99 % of rated: where region 3's constant power begins
const RATED_POWER: f64 = 5_296_610.0; // W
const SLIP: f64 = 0.10;
const RPM: f64 = std::f64::consts::PI / 30.0;

/// The generator torque of the report's law at a generator speed (rpm), below rated pitch.
fn torque_law(rpm: f64) -> f64 {
    let sync = REGION25_END_RPM / (1.0 + SLIP);
    // Region 2½: the line through the synchronous speed to rated torque at 1161.963 rpm.
    let slope25 = (RATED_POWER / (REGION25_END_RPM * RPM)) / (REGION25_END_RPM - sync);
    let region25 = slope25 * (rpm - sync);
    let region2 = K_RPM2 * rpm * rpm;
    if rpm >= REGION25_END_RPM {
        RATED_POWER / (rpm * RPM)
    } else if rpm <= CUT_IN_RPM {
        0.0
    } else if rpm < REGION2_RPM {
        K_RPM2 * REGION2_RPM * REGION2_RPM * (rpm - CUT_IN_RPM) / (REGION2_RPM - CUT_IN_RPM)
    } else {
        // Region 2 until its parabola meets region 2½'s line, which is above it from there.
        region2.max(region25)
    }
}

/// A generator rotor driven at a constant speed (`speed = …`), the controller reading it: the
/// filtered speed equals the speed from the start (initial_speed = the speed), so the torque
/// state follows the law at that speed through its 1 ms lag.
fn held_speed(rpm: f64, pitch_deg: f64, duration: f64) -> String {
    format!(
        r#"
use std::turbine::BaselineController
model Held {{
    gravity = [0, 0, 0] m/s^2
    body generator: rigid {{ mass = 10 kg, inertia = [534.116, 534.116, 534.116] kg*m^2 }}
    joint hss: revolute(ground, generator, axis = x) {{ speed = {rpm} rpm }}
    instance control = BaselineController(generator_speed = rate(hss), initial_speed = {rpm} rpm,
        initial_pitch = {pitch_deg} deg, lag = 1 ms)
    output torque = control.generator_torque
    output pitch = control.pitch_command
    output power = control.power
}}
simulate run on Held {{
    duration = {duration} s
    rtol = 1e-10
    atol = 1e-12
    record every 0.5 s
}}
"#
    )
}

/// At each generator speed the torque settles on the report's law: zero below cut-in (670
/// rpm), the ramp of region 1½ to the optimal curve at 871 rpm, K ω² with K = 0.0255764
/// N·m/rpm² (region 2), the 10 %-slip line of region 2½ and rated torque at 1161.963 rpm and
/// above (constant power 5296.61 kW, region 3). The torque rate limit (15 kN·m/s) is not
/// reached: the state starts on the law. Tolerance 1e-5 relative: the law is evaluated here
/// with the report's rpm figures and in the component with DISCON's rad/s constants, which
/// agree to 6 or 7 digits (670 rpm = 70.162235 rad/s against 70.16224).
#[test]
fn the_torque_law_follows_the_report_region_by_region() {
    for rpm in [500.0, 700.0, 800.0, 900.0, 1000.0, 1100.0, 1150.0, 1165.0, 1173.7, 1200.0] {
        let s = common::compile_text(&held_speed(rpm, 0.0, 1.0));
        let tr = common::run_session(&s, Backend::Interp);
        let got = *common::col(&tr, "torque").last().unwrap();
        let want = torque_law(rpm);
        assert!((got - want).abs() <= 1e-5 * want.max(1.0) + 1e-3, "{rpm} rpm: torque {got} N·m, the report's law {want}");
        if rpm == 1173.7 {
            // Rated torque (Table 1-1): 43,093.55 N·m.
            assert!((got - 43_093.55).abs() < 0.05, "rated torque {got}");
            let p = *common::col(&tr, "power").last().unwrap();
            assert!((p - 0.944 * RATED_POWER).abs() < 1.0, "electrical power {p} W: 5 MW");
        }
    }
}

/// Above rated speed the pitch PI law with its gain schedule: at a constant speed error e the
/// integral is e t, and the command θ solves θ = GK(θ) (K_P e + K_I e t) with
/// GK = 1/(1 + θ/θ_K): θ (1 + θ/θ_K) = X, θ = θ_K (√(1 + 4X/θ_K) − 1)/2 (K_P = 0.01882681 s,
/// K_I = 0.008068634, θ_K = 0.1099965 rad, Table 7-1). A speed 1 % above the reference moves
/// the pitch at under 0.01 rad/s, far from the 8°/s limit; the 1 ms lag delays it by 1e-5
/// rad at most, the tolerance.
#[test]
fn the_pitch_law_is_the_gain_scheduled_pi_of_the_report() {
    let (kp, ki, kk) = (0.01882681, 0.008068634, 0.1099965);
    let reference = 122.9096; // rad/s, 1173.7 rpm
    let rpm = 1.01 * 1173.7;
    let e = rpm * RPM - reference;
    let s = common::compile_text(&held_speed(rpm, 0.0, 20.0));
    let tr = common::run_session(&s, Backend::Interp);
    let pitch = common::col(&tr, "pitch");
    for (k, t) in tr.times.iter().enumerate().filter(|(_, t)| **t >= 1.0) {
        let x = kp * e + ki * e * t;
        let want = kk * ((1.0 + 4.0 * x / kk).sqrt() - 1.0) / 2.0;
        assert!((pitch[k] - want).abs() < 1e-5, "t = {t}: pitch {} rad, the PI law {want}", pitch[k]);
    }
    // In region 3 the torque holds the rated power at the speed: P/ω.
    let torque = *common::col(&tr, "torque").last().unwrap();
    assert!((torque - RATED_POWER / (rpm * RPM)).abs() < 1e-3, "region-3 torque {torque}");
}

/// A speed far above the reference asks for a pitch rate beyond the limit: the command moves
/// at 8°/s (0.1396263 rad/s), the rate limit of Table 7-1, once off the start.
#[test]
fn the_pitch_rate_is_limited_to_eight_degrees_per_second() {
    let s = common::compile_text(&held_speed(1.5 * 1173.7, 0.0, 2.0));
    let tr = common::run_session(&s, Backend::Interp);
    let pitch = common::col(&tr, "pitch");
    let k1 = tr.times.iter().position(|t| *t == 1.0).unwrap();
    let k2 = tr.times.iter().position(|t| *t == 2.0).unwrap();
    let rate = (pitch[k2] - pitch[k1]) / 1.0;
    assert!((rate - 0.1396263).abs() < 1e-6, "pitch rate {rate} rad/s");
}

/// The flexible 5-MW turbine with aerodynamics and the controller in a steady 18 m/s wind
/// (`region3` in models/nrel5mw/nrel5mw.mbd), from the steady state with the rotor turning at
/// rated speed: the pitch controller brings the generator speed to its reference, 1173.7 rpm,
/// and the torque law holds the electrical power at 5 MW (Table 1-1) and the rotor's
/// aerodynamic power at the mechanical 5.297 MW (nothing in the drivetrain dissipates in a
/// steady state). Means over the last 6 s of 20: the speed within 0.3 % and the powers within
/// 0.5 % (the rotor's 3P load from gravity and the tilted shaft leaves a ripple of about
/// ±0.2 %, and the pitch loop has a time constant of a few seconds).
#[test]
fn the_controlled_turbine_holds_rated_speed_and_power_in_region_three() {
    let path = common::model("nrel5mw/nrel5mw.mbd");
    let s = common::compile(&path, &[]);
    let a = s.program.analyses.iter().position(|a| a.name == "region3").expect("simulate `region3`");
    let (tr, _) = mbdc::analysis::simulate(&s, a, Backend::Cranelift).unwrap_or_else(|d| panic!("{:?}", d.list));
    assert!(tr.error.is_none(), "the run stopped: {:?}", tr.error);
    let from = tr.times.iter().position(|t| *t >= 14.0).unwrap();
    let mean = |name: &str| {
        let c = common::col(&tr, name);
        c[from..].iter().sum::<f64>() / (c.len() - from) as f64
    };
    let speed = mean("generator_speed"); // the column is in its display unit, rpm
    assert!((speed / RATED_RPM - 1.0).abs() < 3e-3, "generator speed {speed} rpm, rated 1173.7");
    let power = mean("electrical_power");
    assert!((power / 5.0e6 - 1.0).abs() < 5e-3, "electrical power {power} W, rated 5 MW");
    let aero = mean("aero_power");
    assert!((aero / RATED_POWER - 1.0).abs() < 5e-3, "aerodynamic power {aero} W, mechanical rated 5.297 MW");
    // The pitch settles (no drift over the window) in region 3, above 1° (a column in deg).
    let pitch = common::col(&tr, "pitch_command");
    let (p1, p2) = (pitch[from], *pitch.last().unwrap());
    assert!(p1 > 1.0 && (p2 - p1).abs() < 0.1, "pitch {p1} → {p2} deg");
}

/// `start = equilibrium(turning = shaft)` on a free rotor: a hub turning at Ω = 3 rad/s about
/// the vertical with a blade on a flap hinge at e = 0.5 m, a mass m = 10 kg at L = 2 m and a
/// hinge spring k = 500 N·m/rad; gravity droops it by δ, the centrifugal load lifts it:
/// k δ + m Ω² (e + L cos δ) L sin δ = m g L cos δ, solved here by bisection. The steady solve
/// keeps the rotor at its start rate (at rest, δ would be the gravity droop alone), and from
/// that start the rotor keeps turning with the blade still: a steady state. Tolerance 1e-8
/// rad: Newton's converged solve and DOP853 at rtol 1e-10 over 2 s.
#[test]
fn a_free_rotor_starts_on_its_steady_state_at_its_start_rate() {
    let (omega, e, l, m, k, g) = (3.0_f64, 0.5_f64, 2.0_f64, 10.0_f64, 500.0_f64, 9.81_f64);
    // The root of an increasing function on [0, 1.5] rad, by bisection.
    let bisect = |f: &dyn Fn(f64) -> f64| {
        let (mut lo, mut hi) = (0.0_f64, 1.5_f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                hi = mid
            } else {
                lo = mid
            }
        }
        0.5 * (lo + hi)
    };
    let droop = bisect(&|d: f64| k * d + m * omega * omega * (e + l * d.cos()) * l * d.sin() - m * g * l * d.cos());
    let at_rest = bisect(&|d: f64| k * d - m * g * l * d.cos());
    let text = r#"
model Rotor {
    gravity = [0, 0, -9.81] m/s^2
    body hub: rigid { mass = 100 kg, inertia = [10, 10, 10] kg*m^2 }
    body blade: rigid { mass = 10 kg, inertia = [0.01, 0.01, 0.01] kg*m^2, at = [0.5, 0, 0] m, com = [2, 0, 0] m }
    joint shaft: revolute(ground, hub, axis = z) { rate = 3 rad/s }
    joint flap: revolute(hub, blade, at = [0.5, 0, 0] m, axis = y) { spring = 500 N*m/rad }
    output droop = coordinate(flap)
    output spin = rate(shaft)
}
simulate steady on Rotor {
    start = equilibrium(turning = shaft)
    duration = 2 s
    rtol = 1e-10
    atol = 1e-12
    record every 0.5 s
}
simulate rest on Rotor {
    start = equilibrium
    duration = 0.5 s
    record every 0.5 s
}
"#;
    let s = common::compile_text(text);
    let (tr, _) = mbdc::analysis::simulate(&s, 0, Backend::Interp).unwrap_or_else(|d| panic!("{:?}", d.list));
    for (d, w) in common::col(&tr, "droop").iter().zip(common::col(&tr, "spin")) {
        assert!((d - droop).abs() < 1e-8, "droop {d} rad, steady {droop}");
        assert!((w - omega).abs() < 1e-8, "spin {w} rad/s");
    }
    // `start = equilibrium` alone is the state at rest: the droop under gravity alone.
    let (tr, _) = mbdc::analysis::simulate(&s, 1, Backend::Interp).unwrap_or_else(|d| panic!("{:?}", d.list));
    let d0 = common::col(&tr, "droop")[0];
    assert!((d0 - at_rest).abs() < 1e-8 && (at_rest - droop).abs() > 0.05, "at rest {d0}, want {at_rest} (turning {droop})");
}

/// The 5-MW rotor on rigid blades (the rig of `aero_loads.rs`: no cone, no tilt, the wind
/// along the shaft), its rotor free on `spin` with the generator's inertia reflected through
/// the 97:1 gearbox (97² GenIner) and loaded by 97 times the generator torque, the blades on
/// pitch servos (10 Hz, ζ 0.7) that follow the baseline controller, which reads the generator
/// speed 97 Ω. `start = steady(turning = spin)` solves for the rotor speed and the
/// controller's states, from the start values `W` and `pitch`.
fn controlled_rig(wind: f64, rpm: f64, pitch_deg: f64, duration: f64) -> String {
    let rotor = common::model("nrel5mw/rotor.mbd");
    format!(
        r#"
use "{}" as nrel
use std::turbine::BaselineController

fn radial(psi) = [0, -sin(psi), cos(psi)]
const servo = 2 * pi * 10 Hz
const pitch_inertia = 2000 kg*m^2

model Turbine {{
    gravity = [0, 0, 0] m/s^2
    param U = {wind} m/s
    param W = {rpm} rpm
    param pitch = {pitch_deg} deg
    body hub: rigid {{ mass = 56780 kg, inertia = [115926 + 97^2 * 534.116, 3e6, 3e6] kg*m^2 }}
    joint spin: revolute(ground, hub, axis = x) {{
        rate = W
        torque = 97 * control.torque
    }}
    for i in 0..3 {{
        body blade[i]: rigid {{
            mass = 17740 kg
            com = [20, 0, 0] m
            inertia = [2000, 1.1e7, 1.1e7] kg*m^2
            at = 1.5 m * radial(i * 120 deg)
            orientation = rotate_x(i * 120 deg) * rotate_y(-90 deg) * rotate_x(180 deg)
        }}
        // About the blade's −x: the bearing's angle is the pitch toward feather.
        joint bearing[i]: revolute(hub, blade[i], at = 1.5 m * radial(i * 120 deg), axis = -radial(i * 120 deg)) {{
            initial = pitch
            torque = pitch_inertia * servo^2 * (coordinate(bearing[i]) - control.pitch) + 2 * 0.7 * pitch_inertia * servo * rate(bearing[i])
        }}
        output blade_pitch[i] = coordinate(bearing[i])
    }}
    instance control = BaselineController(generator_speed = 97 * rate(spin), initial_speed = 97 * W, initial_pitch = pitch)
    aero air(blade[0], blade[1], blade[2]) {{
        rotor = nrel::NREL5MW
        hub = hub
        wind = [U, 0, 0]
    }}
    output rotor_speed = rate(spin)
    output generator_torque = control.generator_torque
    output aero_torque = air.torque
}}

simulate trimmed on Turbine {{
    start = steady(turning = spin)
    duration = {duration} s
    rtol = 1e-10
    atol = 1e-10
    record every 0.5 s
}}
"#,
        rotor.display()
    )
}

/// The rig of [`controlled_rig`] with the wind speed an input of its linear model
/// (`wind_input`), a step of `step` m/s in the wind at t = 1 s, and two analyses: a
/// simulation from the trimmed steady state (recorded every 0.05 s) and the linear model about
/// that same steady state.
fn rig_with_wind_step(wind: f64, rpm: f64, pitch_deg: f64, step: f64, duration: f64) -> String {
    controlled_rig(wind, rpm, pitch_deg, duration)
        .replace("wind = [U, 0, 0]", &format!("wind = [U + if t > 1 s {{ {step} m/s }} else {{ 0 m/s }}, 0, 0]\n        wind_input = true"))
        .replace("record every 0.5 s", "record every 0.05 s")
        + "\nlinearize about_trim on Turbine {\n    about = steady(turning = spin)\n}\n"
}

/// Above rated wind (18 m/s) the steady state of the controlled rotor, trimmed from a start
/// 5 % fast and 3° off the pitch, is what the controller's equations say it must be:
/// - the generator at the pitch controller's reference speed, PC_RefSpd = 122.9096 rad/s
///   (1173.7 rpm), to 1e-8 (the speed-error integral is constant only there);
/// - the generator torque at constant power, VS_RtPwr / ω = 5 296 610 W / 122.9096 rad/s =
///   43 093.5 N·m, to 1e-8;
/// - the rotor torque balanced: the steady BEM torque at the trimmed speed and pitch
///   (`Rotor::loads`, an independent solution of the momentum equations, Ning's residual,
///   checked against CCBlade) equals 97 times the generator torque to 1e-6 (the dynamic
///   inflow's fixed point is Ning's root; the servo's steady error is in the blade angle
///   used);
/// - the pitch near Table 7-2 of Jonkman et al. 2009 (14.92° at 18 m/s): within 1°, since the
///   report's power at its pitches differs from this BEM's by up to 10 % (`aero.rs`) and the
///   power falls by about 0.45 MW per degree here.
///
/// From that start a simulation stays put: 5 s later the speed and the pitch have moved by
/// less than 1e-7 of their values.
#[test]
fn the_steady_state_of_the_controlled_rotor_above_rated_is_the_controllers_trim() {
    let s = common::compile_text(&controlled_rig(18.0, 1.05 * 12.1, 12.0, 5.0));
    let tr = common::run_session(&s, Backend::Interp);
    let (speed, torque) = (common::col(&tr, "rotor_speed"), common::col(&tr, "generator_torque"));
    let pitch = common::col(&tr, "blade_pitch[0]");
    let rpm = std::f64::consts::PI / 30.0;
    let omega = speed[0];
    // PC_RefSpd = 122.9096 rad/s (DISCON; the report's 1173.7 rpm to its digits).
    assert!((97.0 * omega - 122.9096).abs() < 1e-8 * 122.9096, "generator speed {} rpm", 97.0 * omega / rpm);
    let want_torque = 5_296_610.0 / 122.9096;
    assert!((torque[0] - want_torque).abs() < 1e-8 * want_torque, "generator torque {} N·m vs {want_torque}", torque[0]);
    let bem =
        crate::aero_loads::nrel_rotor().loads(mbdc::aero::OperatingPoint { wind: 18.0, rotor_speed: omega, pitch: pitch[0] }).unwrap();
    assert!((bem.torque - 97.0 * torque[0]).abs() < 1e-6 * bem.torque, "BEM torque {} vs 97 T_gen {}", bem.torque, 97.0 * torque[0]);
    assert!((pitch[0].to_degrees() - 14.92).abs() < 1.0, "pitch {}° vs Table 7-2's 14.92°", pitch[0].to_degrees());
    let (w1, p1) = (*speed.last().unwrap(), *pitch.last().unwrap());
    assert!(
        (w1 - omega).abs() < 1e-7 * omega && (p1 - pitch[0]).abs() < 1e-7 * pitch[0],
        "drift: {omega} → {w1} rad/s, {} → {p1} rad",
        pitch[0]
    );
}

/// Below rated wind (8 m/s) the trim finds region 2: the pitch command at its lower limit 0 (the
/// speed-error integral held at 0 by its anti-windup), the generator torque on the optimal
/// curve K ω² (K = 0.0255764 N·m/rpm², the report's Table 7-1; DISCON's 2.332287 N·m·s² to the
/// digits the check needs), and the rotor speed where the
/// steady BEM torque at zero pitch (independent, as above) equals 97 K ω²: checked to 1e-6.
#[test]
fn below_rated_the_steady_state_is_on_the_optimal_torque_curve() {
    let s = common::compile_text(&controlled_rig(8.0, 9.0, 0.0, 2.0));
    let tr = common::run_session(&s, Backend::Interp);
    let (speed, torque) = (common::col(&tr, "rotor_speed"), common::col(&tr, "generator_torque"));
    let pitch = common::col(&tr, "blade_pitch[0]");
    let rpm = std::f64::consts::PI / 30.0;
    let omega = speed[0];
    let gen_rpm = 97.0 * omega / rpm;
    assert!(gen_rpm > 871.0 && gen_rpm < 1161.963, "region 2: {gen_rpm} rpm");
    let k = 2.332287; // N·m/(rad/s)², DISCON's VS_Rgn2K (the report's 0.0255764 N·m/rpm², unrounded)
    assert!((torque[0] - k * (97.0 * omega).powi(2)).abs() < 1e-8 * torque[0], "torque {} vs K ω²", torque[0]);
    // The command at its lower limit; the blade is off it by the servo's steady error under the
    // blade's aerodynamic pitching moment, and the BEM below takes the blade's angle.
    let command = common::col(&tr, "control.pitch_command");
    assert!(command[0].abs() < 1e-12, "pitch command {} rad", command[0]);
    let bem = crate::aero_loads::nrel_rotor().loads(mbdc::aero::OperatingPoint { wind: 8.0, rotor_speed: omega, pitch: pitch[0] }).unwrap();
    assert!((bem.torque - 97.0 * torque[0]).abs() < 1e-6 * bem.torque, "BEM torque {} vs 97 T_gen {}", bem.torque, 97.0 * torque[0]);
}

/// The closed loop's linear model against its own step response. (This test found the wind
/// input's B missing its rows for the inflow states, whose rates read the wind directly: the
/// linear response was then 12 % too large.) Linearized about the trimmed
/// steady state at 18 m/s (region 3: the gain-scheduled pitch PI and the constant-power torque
/// law), the model's poles are the rotor speed regulation's, the pitch servos' and the
/// inflow's; driving that linear model ẋ = A x + B w, y = C x + D w with the wind step w(t)
/// (integrated here by classical Runge–Kutta, 1 ms steps, an error far below the tolerances)
/// must give the nonlinear simulation's rotor-speed response to first order in the step:
/// - every pole but the azimuth's (the rotor's angle, on which nothing depends) is stable;
/// - for a 0.05 m/s step the difference from the simulation is below 1 % of the response's
///   peak over the 15 s after the step (about 0.2 % here: the remainder of the gain schedule,
///   the constant-power torque law and the BEM's curvature in the wind);
/// - that difference is the linearization's second-order remainder: doubling the step
///   multiplies it by 3 to 5 (4 for a pure quadratic, the integrators' errors of order 1e-9
///   of the response aside).
#[test]
fn the_closed_loop_poles_give_the_step_response_of_the_controlled_rotor() {
    let (wind, rpm, pitch) = (18.0, 12.1, 14.9);
    let mut errors = Vec::new();
    for step in [0.05, 0.1] {
        let s = common::compile_text(&rig_with_wind_step(wind, rpm, pitch, step, 16.0));
        let tr = common::run_session(&s, Backend::Interp);
        let lin = match mbdc::analysis::linearize(&s, 1) {
            Ok(r) => r,
            Err(d) => panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)),
        };
        let n = lin.states.len();
        let k = lin.inputs.iter().position(|i| i.name == "air.wind").unwrap_or_else(|| panic!("inputs {:?}", lin.inputs));
        let y = lin.outputs.iter().position(|o| o.name == "rotor_speed").unwrap_or_else(|| panic!("outputs {:?}", lin.outputs));
        if step == 0.05 {
            let scale = lin.modes.iter().map(|m| m.real.hypot(m.imag)).fold(1.0_f64, f64::max);
            let growing: Vec<_> = lin.modes.iter().filter(|m| !m.rigid && m.real > 1e-9 * scale).map(|m| (m.real, m.imag)).collect();
            assert!(growing.is_empty(), "growing closed-loop poles: {growing:?}");
        }
        // The simulation's rotor speed (rad/s, the output's display unit) about its trim.
        let speed = common::col(&tr, "rotor_speed");
        let omega0 = speed[0];
        let w = |t: f64| if t > 1.0 { step } else { 0.0 };
        let f = |t: f64, x: &[f64]| -> Vec<f64> {
            (0..n).map(|i| (0..n).map(|j| lin.a[i][j] * x[j]).sum::<f64>() + lin.b[i][k] * w(t)).collect()
        };
        let (h, mut t, mut x) = (1e-3_f64, 0.0_f64, vec![0.0; n]);
        let (mut peak, mut worst) = (0.0_f64, 0.0_f64);
        for (i, &ti) in tr.times.iter().enumerate() {
            while t < ti - 1e-12 {
                let hh = h.min(ti - t);
                // The step at t = 1 s falls on a sample time (every 0.05 s): no RK stage straddles it.
                let k1 = f(t, &x);
                let x2: Vec<f64> = (0..n).map(|j| x[j] + 0.5 * hh * k1[j]).collect();
                let k2 = f(t + 0.5 * hh, &x2);
                let x3: Vec<f64> = (0..n).map(|j| x[j] + 0.5 * hh * k2[j]).collect();
                let k3 = f(t + 0.5 * hh, &x3);
                let x4: Vec<f64> = (0..n).map(|j| x[j] + hh * k3[j]).collect();
                let k4 = f(t + hh, &x4);
                for j in 0..n {
                    x[j] += hh / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
                }
                t += hh;
            }
            let linear = (0..n).map(|j| lin.c[y][j] * x[j]).sum::<f64>() + lin.d[y][k] * w(ti);
            let simulated = speed[i] - omega0;
            peak = peak.max(simulated.abs());
            worst = worst.max((simulated - linear).abs());
        }
        assert!(peak > 1e-4, "the step moved the rotor speed by only {peak} rad/s");
        assert!(worst < 0.01 * peak, "step {step} m/s: linear vs simulated rotor speed differ by {worst} rad/s, peak {peak} rad/s");
        errors.push(worst);
    }
    let ratio = errors[1] / errors[0];
    assert!((3.0..5.0).contains(&ratio), "the remainder grows {ratio}× when the step doubles (errors {errors:?})");
}

/// A `sweep` of the trimmed rig over the wind speed is the controller's power curve: each case
/// starts from its own steady state (`start = steady(turning = spin)`, the start values the
/// report's speed and pitch of Table 7-2 for that wind), and each row holds the trimmed rotor
/// speed, blade pitch and generator torque at t = 0. Every row is checked as the single trims
/// above are: in region 2 (7 and 9 m/s) the generator on the optimal curve K ω² and the steady
/// BEM torque at the row's speed and blade angle equal to 97 times it (1e-6); in region 3 (14
/// and 18 m/s) the generator at the pitch controller's reference speed 122.9096 rad/s (1e-8),
/// at the rated power (1e-8), and the BEM torque again balanced (1e-6).
#[test]
fn a_sweep_of_trimmed_starts_is_the_controllers_power_curve() {
    let dir = common::tmpdir("turbine", "power-curve");
    let file = dir.join("rig.mbd");
    let sweep = "
sweep curve on trimmed {
    list = { U = [8, 9, 14, 18] m/s, W = [9.1, 10.2, 12.1, 12.1] rpm, pitch = [0, 0, 8.70, 14.92] deg }
    results = { speed = at(rotor_speed, 0 s), torque = at(generator_torque, 0 s), blade = at(blade_pitch[0], 0 s) }
}
";
    std::fs::write(&file, controlled_rig(8.0, 9.0, 0.0, 0.5) + sweep).unwrap();
    let out = common::mbdc(&["sweep", file.to_str().unwrap(), "-o", dir.to_str().unwrap(), "--backend", "interp"]);
    assert!(out.status.success(), "{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    let table = common::rows(&dir.join("curve.csv"));
    let header = &table[0];
    let col = |name: &str| header.iter().position(|h| h.split(" [").next() == Some(name)).unwrap_or_else(|| panic!("{header:?}"));
    let (u, speed, torque, blade, status) = (col("U"), col("speed"), col("torque"), col("blade"), col("status"));
    assert_eq!(table.len(), 5, "four cases");
    let rotor = crate::aero_loads::nrel_rotor();
    for r in &table[1..] {
        assert_eq!(r[status], "ok", "{r:?}");
        let (wind, omega, t_gen, beta) = (common::num(&r[u]), common::num(&r[speed]), common::num(&r[torque]), common::num(&r[blade]));
        let bem = rotor.loads(mbdc::aero::OperatingPoint { wind, rotor_speed: omega, pitch: beta }).unwrap();
        assert!(
            (bem.torque - 97.0 * t_gen).abs() < 1e-6 * bem.torque,
            "{wind} m/s: BEM torque {} vs 97 T_gen {}",
            bem.torque,
            97.0 * t_gen
        );
        if wind < 11.0 {
            let k = 2.332287; // N·m/(rad/s)², DISCON's VS_Rgn2K
            assert!((t_gen - k * (97.0 * omega).powi(2)).abs() < 1e-8 * t_gen, "{wind} m/s: torque {t_gen} vs K ω²");
        } else {
            assert!((97.0 * omega - 122.9096).abs() < 1e-8 * 122.9096, "{wind} m/s: generator speed {} rad/s", 97.0 * omega);
            assert!((t_gen * 97.0 * omega - RATED_POWER).abs() < 1e-8 * RATED_POWER, "{wind} m/s: power {} W", t_gen * 97.0 * omega);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

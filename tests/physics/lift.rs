//! Airframe aerodynamics from coefficient laws (`aerodynamics NAME(POINT) { … }`): the loads
//! against ½ρV²S·C, the moment's transfer to the centre of mass, steady level flight and a
//! steady glide against their closed forms, the linear model's lift-curve and pitch-stiffness
//! derivatives, and a landing with lift equal to weight against the energy balance.
//!
//! The loads are the textbook ones (J. D. Anderson, *Fundamentals of Aerodynamics*, 6th ed.,
//! 2017, §1.5): L = q S C_L perpendicular to the airspeed, D = q S C_D against it,
//! M = q S c C_m about the pitch axis, q = ½ρV².

use crate::common;
use mbdc::backend::Backend;

/// The first sample of a column.
fn first(tr: &mbdc::solve::Trajectory, name: &str) -> f64 {
    common::col(tr, name)[0]
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

/// A plate flying at V (planar, x forward, y up) with constant coefficients, the reference
/// point 2 m ahead of the centre of mass; the air either still (the plate moves at V) or
/// moving aft at V past a plate at rest (a wind). At t = 0: q = ½ρV² = 1500 Pa,
/// L = q S C_L = 15 000 N, D = q S C_D = 1 200 N, M = q S c C_m = −6 000 N·m (nose down), and
/// the accelerations a_x = −D/m, a_y = L/m − g, ω̇ = (M + r × F)/I with r × F = 2 m · L (the
/// moment about the reference point carried to the centre of mass).
fn plate(moving: bool) -> String {
    let (velocity, wind) = if moving { ("[50, 0] m/s", "[0, 0] m/s") } else { ("[0, 0] m/s", "[-50, 0] m/s") };
    format!(
        r#"
model Plate {{
    space = planar
    gravity = [0, -9.81] m/s^2
    body plate: rigid {{
        mass = 1000 kg
        inertia = 500 kg*m^2
        point reference = [2, 0] m
    }}
    joint flight: free(ground, plate) {{ velocity = {velocity} }}
    aerodynamics wing(plate.reference) {{
        area = 20 m^2
        chord = 2 m
        density = 1.2 kg/m^3
        cl = 0.5
        cd = 0.04
        cm = -0.1
        wind = {wind}
    }}
    output lift = wing.lift
    output drag = wing.drag
    output moment = wing.moment
    output q = wing.q
    output alpha = wing.alpha
    output airspeed = wing.airspeed
    output force = wing.force
    output ax = acceleration(plate).x
    output ay = acceleration(plate).y
    output spin = angular_acceleration(plate)
}}
simulate start on Plate {{ duration = 0.01 s, record every 0.01 s }}
"#
    )
}

#[test]
fn constant_coefficients_give_half_rho_v_squared_s_c_and_the_moment_transfer() {
    for moving in [true, false] {
        let s = common::compile_text(&plate(moving));
        for backend in [Backend::Interp, Backend::Cranelift] {
            let tr = common::run_session(&s, backend);
            let (rho, v, area, chord, m, inertia, g) = (1.2, 50.0, 20.0, 2.0, 1000.0, 500.0, 9.81);
            let q = 0.5 * rho * v * v;
            let (lift, drag, moment) = (q * area * 0.5, q * area * 0.04, q * area * chord * -0.1);
            // The same few operations in another order: round-off only.
            let tol = 1e-12;
            assert!(close(first(&tr, "q"), q, tol), "q = {}", first(&tr, "q"));
            assert!(close(first(&tr, "lift"), lift, tol), "lift = {}", first(&tr, "lift"));
            assert!(close(first(&tr, "drag"), drag, tol), "drag = {}", first(&tr, "drag"));
            assert!(close(first(&tr, "moment"), moment, tol), "moment = {}", first(&tr, "moment"));
            assert!(close(first(&tr, "airspeed"), v, tol));
            assert_eq!(first(&tr, "alpha"), 0.0);
            // Lift up, drag aft, in world axes.
            assert!(close(first(&tr, "force.x"), -drag, tol) && close(first(&tr, "force.y"), lift, tol));
            assert!(close(first(&tr, "ax"), -drag / m, tol), "ax = {}", first(&tr, "ax"));
            assert!(close(first(&tr, "ay"), lift / m - g, tol), "ay = {}", first(&tr, "ay"));
            let spin = (moment + 2.0 * lift) / inertia;
            assert!(close(first(&tr, "spin"), spin, tol), "ω̇ = {}, expected {spin}", first(&tr, "spin"));
        }
    }
}

/// A glider (spatial, x forward, z up) held level, its reference point at the centre of mass
/// and C_m = 0 so that it does not pitch, with C_L = 0.3 + 2π α and C_D = c_d0 + 0.04 α².
/// Flying down a path at γ below the horizon the angle of attack is α = γ, and the flight is
/// steady where L = W cos γ and D = W sin γ: tan γ = C_D(γ)/C_L(γ) (solved here by
/// bisection) and V = √(2 W cos γ / (ρ S C_L(γ))). With c_d0 = 0 this is level flight at
/// V = √(2W/(ρ S C_L)). Started on that path at that speed the glider keeps its velocity:
/// the integrator's error (rtol 1e-11) over 5 s bounds the drift, held to 1e-8.
fn glider(cd0: f64) -> (String, f64, f64) {
    let (m, g, rho, area) = (500.0, 9.81, 1.225, 15.0);
    let cl = |a: f64| 0.3 + 2.0 * std::f64::consts::PI * a;
    let cd = |a: f64| cd0 + 0.04 * a * a;
    let (mut lo, mut hi) = (0.0f64, 0.5f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid.tan() * cl(mid) < cd(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    // (Without drag the path is level: α = 0, where C_D = 0.)
    let gamma = if cd0 == 0.0 { 0.0 } else { 0.5 * (lo + hi) };
    let v = (2.0 * m * g * gamma.cos() / (rho * area * cl(gamma))).sqrt();
    let text = format!(
        r#"
model Glider {{
    gravity = [0, 0, -9.81] m/s^2
    body glider: rigid {{ mass = 500 kg, inertia = [400, 600, 900] kg*m^2 }}
    joint flight: free(ground, glider) {{ velocity = [{vx:e}, 0, {vz:e}] m/s }}
    aerodynamics wing(glider) {{
        area = 15 m^2
        density = 1.225 kg/m^3
        cl = 0.3 + 2 * pi * alpha / 1 rad
        cd = {cd0:e} + 0.04 * (alpha / 1 rad)^2
    }}
    output z = position(glider).z
    output vx = velocity(glider).x
    output vz = velocity(glider).z
    output alpha = wing.alpha
    output lift = wing.lift
}}
simulate glide on Glider {{ duration = 5 s, rtol = 1e-11, atol = 1e-12, record every 0.5 s }}
"#,
        vx = v * gamma.cos(),
        vz = -v * gamma.sin(),
    );
    (text, gamma, v)
}

#[test]
fn a_glider_flies_level_at_the_closed_form_speed_and_glides_down_tan_gamma_cd_over_cl() {
    for cd0 in [0.0, 0.025] {
        let (text, gamma, v) = glider(cd0);
        let s = common::compile_text(&text);
        let tr = common::run_session(&s, Backend::Interp);
        let (vx, vz, z, alpha) = (common::col(&tr, "vx"), common::col(&tr, "vz"), common::col(&tr, "z"), common::col(&tr, "alpha"));
        if cd0 == 0.0 {
            // Level flight: L = W at V = √(2W/(ρ S C_L(0))).
            assert_eq!(gamma, 0.0);
            assert!(close(v, (2.0f64 * 500.0 * 9.81 / (1.225 * 15.0 * 0.3)).sqrt(), 1e-15));
            assert!(close(first(&tr, "lift"), 500.0 * 9.81, 1e-12), "L = {} N", first(&tr, "lift"));
        }
        for k in 0..tr.times.len() {
            let t = tr.times[k];
            assert!((vx[k] - v * gamma.cos()).abs() < 1e-8 * v, "vx = {} at {t} s", vx[k]);
            assert!((vz[k] + v * gamma.sin()).abs() < 1e-8 * v, "vz = {} at {t} s", vz[k]);
            assert!((z[k] + v * gamma.sin() * t).abs() < 1e-8 * v * 5.0, "z = {} at {t} s", z[k]);
            assert!((alpha[k] - gamma).abs() < 1e-8, "α = {} at {t} s, γ = {gamma}", alpha[k]);
        }
        if cd0 > 0.0 {
            assert!(gamma > 0.04, "a real glide: γ = {gamma}");
        }
    }
}

/// A vane on a pitch pivot at its reference point (planar), in a 30 m/s flow from ahead
/// (`wind`), with a torsion spring k: its pitch θ is the angle of attack, so the lift-curve
/// derivative of the linear model's output is ∂L/∂θ = q S C_Lα and the pitch stiffness is
/// K = k − q S c C_mα (C_mα < 0 stiffens, the weathercock). The equilibrium balances the spring
/// against the moment at zero lift-independent moment C_m0: k θ = q S c (C_m0 + C_mα θ).
/// Planar (pitch about z) and spatial (x forward, z up: nose-up is about −y).
fn vane(planar: bool) -> String {
    let (space, gravity, inertia, axis, wind) = if planar {
        ("planar", "[0, -9.81]", "2 kg*m^2", "", "[-speed, 0 m/s]")
    } else {
        ("spatial", "[0, 0, -9.81]", "[2, 2, 2] kg*m^2", ", axis = [0, -1, 0]", "[-speed, 0 m/s, 0 m/s]")
    };
    format!(
        r#"
model Vane {{
    space = {space}
    gravity = {gravity} m/s^2
    param speed = 30 m/s
    body vane: rigid {{ mass = 10 kg, inertia = {inertia} }}
    joint pitch: revolute(ground, vane{axis}) {{ spring = 50 N*m/rad }}
    aerodynamics wing(vane) {{
        area = 0.5 m^2
        chord = 0.4 m
        cl = 0.2 + 5.7 * alpha / 1 rad
        cd = 0.01
        cm = 0.05 - 0.8 * alpha / 1 rad
        wind = {wind}
    }}
    output lift = wing.lift
    output alpha = wing.alpha
}}
equilibrium trim on Vane {{}}
linearize lin on Vane {{ about = equilibrium }}
"#
    )
}

#[test]
fn the_linear_model_has_the_lift_curve_slope_and_the_aerodynamic_pitch_stiffness() {
    for planar in [true, false] {
        vane_against_the_closed_form(planar);
    }
}

fn vane_against_the_closed_form(planar: bool) {
    let s = common::compile_text(&vane(planar));
    let (rho, v, area, chord, k, inertia) = (1.225, 30.0, 0.5, 0.4, 50.0, 2.0);
    let q = 0.5 * rho * v * v;
    let theta = q * area * chord * 0.05 / (k + q * area * chord * 0.8);
    let r = mbdc::analysis::equilibrium(&s, 0).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)));
    let out = |n: &str| r.outputs.iter().find(|o| o.name == n).unwrap_or_else(|| panic!("{n}")).value;
    // Newton's method to the solver's tolerance (residual below 1e-10 of the loads).
    assert!((out("alpha") - theta).abs() < 1e-9, "θ = {}, statics {theta}", out("alpha"));
    assert!(close(out("lift"), q * area * (0.2 + 5.7 * theta), 1e-9));
    let lin = mbdc::analysis::linearize(&s, 1).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)));
    // States [θ, θ̇]; exact derivatives of the DAG: round-off only.
    let row = lin.outputs.iter().position(|o| o.name == "lift").unwrap();
    let cl_alpha = q * area * 5.7;
    assert!(close(lin.c[row][0], cl_alpha, 1e-12), "∂L/∂θ = {}, q S C_Lα = {cl_alpha}", lin.c[row][0]);
    assert!(lin.c[row][1].abs() < 1e-12 * cl_alpha, "the pivot does not move: no rate term");
    let stiffness = k + q * area * chord * 0.8;
    assert!(close(lin.stiffness[0][0], stiffness, 1e-12), "K = {:?}, expected {stiffness}", lin.stiffness);
    let omega = (stiffness / inertia).sqrt();
    let m = &lin.modes[0];
    assert!(m.real.abs() < 1e-9 && close(m.imag, omega, 1e-12), "λ = {} + {} i, ω = {omega}", m.real, m.imag);
}

/// A landing with lift equal to weight (CS 25.473(a)(2): "the landing gear ... with lift
/// not exceeding the airplane weight acting throughout the landing impact"): an airframe of
/// mass M on a vertical slide, its weight carried by an aerodynamics element in the flow of the
/// ground speed V (`runway = …`), lands at sink rate v on a gear (strut spring and damper, a
/// wheel of mass m on a tire). C_L = C_L0 cos α keeps the vertical lift ½ρV²S C_L0 for any
/// sink: with V_x = V, |V| = V / cos α and L_z = q S C_L cos α = ½ρ V² S C_L0, set to M g.
/// The gear then absorbs the airframe's whole vertical kinetic energy by the time the
/// airframe stops sinking (t*, the event `stopped`): from the touch-down (tire just touching,
/// both bodies at v) the work of strut and tire is, by the work–energy theorem (lift and the
/// airframe's weight cancel), ½ (M + m) v² − ½ m v_w(t*)² + m g d_w(t*), d_w how far the wheel
/// has sunk into the tire — ½ M v² but for the wheel's share, of order m/M. The same balance
/// holds at every instant with T(t) for ½ (M + m) v² − …; it is checked at the end of the run
/// too. The strut's and the tire's energies are states integrating F·ṡ (the integrator's
/// error, rtol 1e-11: held to 1e-7).
const LANDING: &str = r#"
model Drop {
    space = planar
    gravity = [0, -9.81] m/s^2
    param sink = 3.05 m/s
    const airframe_mass = 20000 kg
    const wheel_mass = 200 kg
    const ground_speed = 70 m/s
    const k_strut = 1.5e6 N/m
    const c_strut = 1.2e5 N*s/m
    const k_tire = 4e6 N/m
    body airframe: rigid { mass = airframe_mass, inertia = 1e5 kg*m^2, at = [0, 2.5] m }
    body wheel: rigid { mass = wheel_mass, inertia = 10 kg*m^2, at = [0, 0.5] m }
    joint heave: prismatic(ground, airframe, axis = y) { rate = -sink }
    joint strut: prismatic(airframe, wheel, axis = y) {
        force = k_strut * coordinate(strut) + c_strut * rate(strut)
    }
    runway rwy { speed = ground_speed }
    contact tire: wheel(wheel, rwy) {
        radius = 0.5 m
        stiffness = k_tire
    }
    aerodynamics wing(airframe) {
        area = 100 m^2
        density = 1.225 kg/m^3
        cl = airframe_mass * 9.81 m/s^2 / (0.5 * 1.225 kg/m^3 * ground_speed^2 * 100 m^2) * cos(alpha)
        runway = rwy
    }
    state strut_energy { initial = 0 J, derivative = (k_strut * coordinate(strut) + c_strut * rate(strut)) * rate(strut) }
    state tire_energy { initial = 0 J, derivative = -tire.force * velocity(wheel).y }
    output lift_z = wing.force.y
    output e_strut = strut_energy
    output e_tire = tire_energy
    output stroke = coordinate(strut)
    output deflection = tire.deflection
    output kinetic = kinetic_energy()
    output airframe_rate = rate(heave)
    output wheel_rate = velocity(wheel).y
}
simulate landing on Drop {
    duration = 4 s
    rtol = 1e-11
    atol = 1e-12
    record every 2 ms
    when stopped: rate(heave) > 0 m/s { record }
}
"#;

#[test]
fn a_landing_with_lift_equal_to_weight_absorbs_the_vertical_kinetic_energy_in_the_gear() {
    let s = common::compile_text(LANDING);
    let tr = common::run_session(&s, Backend::Interp);
    let (m_a, m_w, v, g) = (20000.0, 200.0, 3.05, 9.81);
    // Lift = weight at every sample: ½ρV²S C_L0 = M g exactly (round-off of the law).
    for (k, l) in common::col(&tr, "lift_z").iter().enumerate() {
        assert!(close(*l, m_a * g, 1e-12), "L_z = {l} N at {} s", tr.times[k]);
    }
    let n = tr.times.len() - 1;
    let absorbed = common::col(&tr, "e_strut")[n] + common::col(&tr, "e_tire")[n];
    let delta_end = common::col(&tr, "deflection")[n];
    let kinetic_end = common::col(&tr, "kinetic")[n];
    let exact = 0.5 * (m_a + m_w) * v * v + m_w * g * delta_end - kinetic_end;
    assert!(close(absorbed, exact, 1e-7), "gear absorbed {absorbed} J, energy balance {exact} J");
    // At t*, when the airframe stops sinking.
    let stop = tr.events.iter().find(|e| e.event == "stopped").expect("the airframe stops sinking");
    let (t_star, values) = (stop.time, stop.values.as_ref().expect("recorded"));
    let at = |name: &str| values[tr.columns.iter().position(|c| c.name == name).unwrap_or_else(|| panic!("{name}"))];
    assert!(at("airframe_rate").abs() < 1e-9);
    let absorbed = at("e_strut") + at("e_tire");
    let v_w = at("wheel_rate");
    let d_w = at("deflection");
    let exact = 0.5 * (m_a + m_w) * v * v - 0.5 * m_w * v_w * v_w + m_w * g * d_w;
    assert!(close(absorbed, exact, 1e-7), "gear absorbed {absorbed} J by t* = {t_star} s, balance {exact} J");
    // The wheel's share is small: the airframe's ½Mv² is what the gear takes, to m/M.
    assert!(close(absorbed, 0.5 * m_a * v * v, 2.0 * m_w / m_a), "{absorbed} J vs ½Mv² {} J", 0.5 * m_a * v * v);
    assert!(at("stroke") > 0.05, "the strut strokes {} m", at("stroke"));
}

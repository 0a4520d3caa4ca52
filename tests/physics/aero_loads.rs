//! Blade-element momentum loads in the time domain (`aero`): the NREL 5-MW rotor's blades and
//! airfoils (`models/nrel5mw/rotor.mbd`, AeroDyn v15 data of the OpenFAST 5-MW model) on
//! rigid blades of a rotor driven at a constant speed in uniform wind.
//!
//! The truth is the steady blade-element momentum solution of `mbdc performance` (S. A. Ning,
//! Wind Energy 17 (2014) 1327–1345; checked against CCBlade in tests/aero/ and against the
//! report's rated power and peak Cp in tests/physics/aero.rs): the time-domain inflow states'
//! fixed point W = W_qs(φ) is algebraically the root of Ning's residual (docs/physics.md,
//! "Rotor aerodynamics in the equations"), so a rotor whose inflow has settled carries the
//! steady thrust and torque. The geometry here has no cone, so the comparison is with the
//! rotor's data at zero precone.

use crate::common;
use mbdc::aero::{OperatingPoint, Rotor};
use mbdc::backend::Backend;
use std::f64::consts::PI;

const RPM: f64 = PI / 30.0;

pub(crate) fn nrel_rotor() -> Rotor {
    let path = common::model("nrel5mw/rotor.mbd");
    let s = mbdc::driver::load(&path, &[]).unwrap_or_else(|f| panic!("{}", mbdc::diag::render::to_string(&f.sources, &f.diags.list)));
    let mut r = s.program.rotors.iter().find(|r| r.name == "NREL5MW").expect("rotor NREL5MW").rotor.clone();
    r.precone = 0.0;
    r
}

/// A three-bladed rotor of rigid blades on pitch bearings, driven at `W` about world x
/// (downwind), the wind `U` along x.
fn rotor_text(start: &str, duration: f64) -> String {
    let rotor = common::model("nrel5mw/rotor.mbd");
    format!(
        r#"
use "{}" as nrel

fn radial(psi) = [0, -sin(psi), cos(psi)]

model Rotor {{
    gravity = [0, 0, 0] m/s^2
    param U = 11.4 m/s
    param W = 12.1 rpm
    param pitch = 0 deg
    body hub: rigid {{ mass = 56780 kg, inertia = [115926, 60000, 60000] kg*m^2 }}
    joint spin: revolute(ground, hub, axis = x) {{ driven = W * t }}
    for i in 0..3 {{
        body blade[i]: rigid {{
            mass = 17740 kg
            com = [20, 0, 0] m
            inertia = [2000, 1.1e7, 1.1e7] kg*m^2
            at = 1.5 m * radial(i * 120 deg)
            orientation = rotate_x(i * 120 deg) * rotate_y(-90 deg) * rotate_x(180 deg)
        }}
        // Feather is a turn about the blade's −x: the bearing's coordinate is −pitch.
        joint bearing[i]: revolute(hub, blade[i], at = 1.5 m * radial(i * 120 deg), axis = radial(i * 120 deg)) {{
            driven = -pitch
        }}
    }}
    aero air(blade[0], blade[1], blade[2]) {{
        rotor = nrel::NREL5MW
        hub = hub
        wind = [U, 0, 0]
        start = {start}
    }}
    output thrust = air.thrust
    output torque = air.torque
    output power = air.power
}}

simulate run on Rotor {{
    duration = {duration} s
    rtol = 1e-9
    atol = 1e-9
}}
"#,
        rotor.display()
    )
}

fn run(text: &str, sets: &[(&str, &str)], backend: Backend) -> mbdc::solve::Trajectory {
    let sets: Vec<(String, String)> = sets.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    let c = mbdc::driver::compile_text("rotor.mbd", text, &sets)
        .unwrap_or_else(|f| panic!("{}", mbdc::diag::render::to_string(&f.sources, &f.diags.list)));
    common::run_session(&c, backend)
}

/// Operating points of the report's steady power curve (Jonkman et al. 2009, Table 7-2 pitch
/// above rated; rotor speeds of the torque law below): below rated, at rated, above.
const POINTS: [(f64, f64, f64); 3] = [(8.0, 9.1, 0.0), (11.4, 12.1, 0.0), (18.0, 12.1, 14.92)];

/// Started on its steady inflow (`start = steady`, Newton on ż = 0), the rotor carries the
/// steady BEM thrust, torque and power at once and keeps them. The states are solved to
/// |ż| ≤ 1e-10 R per second, an induced-velocity error below 1e-8 m/s: the loads agree to
/// 1e-6 (the steady solution's own tolerance on φ is 1e-13).
#[test]
fn a_rotor_started_on_its_steady_inflow_carries_the_steady_bem_loads() {
    let r = nrel_rotor();
    let text = rotor_text("steady", 2.0);
    for (u, w, pitch) in POINTS {
        let want = r.loads(OperatingPoint { wind: u, rotor_speed: w * RPM, pitch: pitch.to_radians() }).unwrap();
        let (us, ws, ps) = (format!("{u} m/s"), format!("{w} rpm"), format!("{pitch} deg"));
        for backend in [Backend::Interp, Backend::Cranelift] {
            let tr = run(&text, &[("U", &us), ("W", &ws), ("pitch", &ps)], backend);
            for (name, v) in [("thrust", want.thrust), ("torque", want.torque), ("power", want.power)] {
                let col = common::col(&tr, name);
                for (k, got) in [(0, col[0]), (col.len() - 1, col[col.len() - 1])] {
                    assert!(
                        (got - v).abs() <= 1e-6 * v.abs(),
                        "{backend:?} at {u} m/s, sample {k}: {name} {got}, steady BEM {v} (rel. {:e})",
                        (got - v) / v
                    );
                }
            }
        }
    }
}

/// Started with no induction (`start = zero`), the loads at t = 0 are those of the free
/// stream: at each station φ = atan2(U, Ωr), α = φ − twist − pitch, and the load per length
/// ½ρcW (c_l V_t + c_d V_z) along the shaft, integrated as the steady solution integrates
/// (trapezoids with zero load at hub and tip). Then the inflow settles by Øye's filters
/// (τ₁ = 1.1 R/U/(1 − 1.3 ā) ≈ 10 s at rated) to the steady BEM solution: after 15 τ₁
/// (e^−15 ≈ 3e-7) the loads agree to 1e-5.
#[test]
fn the_inflow_settles_from_the_free_stream_to_the_steady_bem_solution() {
    let r = nrel_rotor();
    let (u, w): (f64, f64) = (11.4, 12.1 * RPM);
    let tr = run(&rotor_text("zero", 150.0), &[], Backend::Cranelift);
    let thrust = common::col(&tr, "thrust");
    let torque = common::col(&tr, "torque");
    // Free-stream loads, from the polars directly.
    let (mut t0, mut q0) = (0.0, 0.0);
    let inner: Vec<(usize, f64)> =
        (0..r.stations.len()).map(|i| (i, r.radius(i))).filter(|&(_, x)| x > r.hub_radius + 1e-9 && x < r.tip_radius - 1e-9).collect();
    for (k, &(i, rad)) in inner.iter().enumerate() {
        let before = if k == 0 { r.hub_radius } else { inner[k - 1].1 };
        let after = if k + 1 == inner.len() { r.tip_radius } else { inner[k + 1].1 };
        let len = 0.5 * (after - before);
        let st = r.stations[i];
        let (vz, vt) = (u, w * rad);
        let phi = vz.atan2(vt);
        let (cl, cd, _) = r.polars[st.airfoil].coefficients(phi - st.twist);
        let wrel = (vz * vz + vt * vt).sqrt();
        let q = 0.5 * r.air_density * st.chord * wrel;
        t0 += r.blades as f64 * q * (cl * vt + cd * vz) * len;
        q0 += r.blades as f64 * q * (cl * vz - cd * vt) * rad * len;
    }
    assert!((thrust[0] - t0).abs() <= 1e-9 * t0, "free-stream thrust {} want {t0}", thrust[0]);
    assert!((torque[0] - q0).abs() <= 1e-9 * q0.abs(), "free-stream torque {} want {q0}", torque[0]);
    let want = r.loads(OperatingPoint { wind: u, rotor_speed: w, pitch: 0.0 }).unwrap();
    let (te, qe) = (thrust[thrust.len() - 1], torque[torque.len() - 1]);
    assert!((te - want.thrust).abs() <= 1e-5 * want.thrust, "settled thrust {te}, steady {}", want.thrust);
    assert!((qe - want.torque).abs() <= 1e-5 * want.torque, "settled torque {qe}, steady {}", want.torque);
    // The induction lowers the thrust from its free-stream value.
    assert!(te < t0);
}

/// The rotor of `rotor_text` on a fore-aft slide (a stiff tower's first mode, k = 2e6 N/m),
/// linearized at its steady operating point: the damping the aerodynamics add to the slide is
/// the thrust's derivative with respect to the fore-aft speed with the induced velocities
/// held (they are states of their own: a column of A, not of C). Moving downwind at ẋ lowers
/// the free stream to U − ẋ, so C = ∂T/∂U at frozen induction. The truth is computed here
/// from the polars and the steady solution's a and a′ (W_a = aU, W_t = a′Ωr) by a central
/// difference (step 1e-4 m/s; the error, of order h² T‴, is far below the 1e-6 allowed).
/// The wind speed's input column is the same derivative.
#[test]
fn aerodynamic_damping_of_the_fore_aft_motion_is_the_frozen_wake_thrust_derivative() {
    let r = nrel_rotor();
    let (u, w): (f64, f64) = (11.4, 12.1 * RPM);
    let text = rotor_text("steady", 1.0)
        .replace(
            "    body hub: rigid {",
            "    body nacelle: rigid { mass = 240000 kg, inertia = [1e6, 1e6, 1e6] kg*m^2 }\n    joint tower: prismatic(ground, nacelle, axis = x) { spring = 2e6 N/m }\n    body hub: rigid {",
        )
        .replace("revolute(ground, hub, axis = x)", "revolute(nacelle, hub, axis = x)")
        .replace("start = steady", "start = steady\n        wind_input = true")
        + "linearize fore_aft on Rotor {}\n";
    let c = mbdc::driver::compile_text("rotor.mbd", &text, &[])
        .unwrap_or_else(|f| panic!("{}", mbdc::diag::render::to_string(&f.sources, &f.diags.list)));
    let lin = mbdc::analysis::linearize(&c, 1).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&c.sources, &d.list)));
    assert_eq!(lin.coordinates.len(), 1, "{:?}", lin.coordinates.iter().map(|s| &s.name).collect::<Vec<_>>());
    let steady = r.loads(OperatingPoint { wind: u, rotor_speed: w, pitch: 0.0 }).unwrap();
    let frozen_thrust = |wind: f64| -> f64 {
        let mut t = 0.0;
        let inner = &steady.stations;
        for (k, (i, rad, sol)) in inner.iter().enumerate() {
            let before = if k == 0 { r.hub_radius } else { inner[k - 1].1 };
            let after = if k + 1 == inner.len() { r.tip_radius } else { inner[k + 1].1 };
            let st = r.stations[*i];
            let (vz, vt) = (wind - sol.a * u, w * rad * (1.0 + sol.ap));
            let (cl, cd, _) = r.polars[st.airfoil].coefficients(vz.atan2(vt) - st.twist);
            let q = 0.5 * r.air_density * st.chord * (vz * vz + vt * vt).sqrt();
            t += r.blades as f64 * q * (cl * vt + cd * vz) * 0.5 * (after - before);
        }
        t
    };
    assert!((frozen_thrust(u) - steady.thrust).abs() < 1e-6 * steady.thrust);
    let h = 1e-4;
    let want = (frozen_thrust(u + h) - frozen_thrust(u - h)) / (2.0 * h);
    let got = lin.damping[0][0];
    assert!((got - want).abs() <= 1e-6 * want, "aerodynamic damping {got} N·s/m, frozen-wake dT/dU {want}");
    // The wind speed as an input (`wind_input = true`): its column of F is the same
    // derivative, pushing downwind.
    let k = lin
        .inputs
        .iter()
        .position(|i| i.name == "air.wind")
        .unwrap_or_else(|| panic!("{:?}", lin.inputs.iter().map(|i| &i.name).collect::<Vec<_>>()));
    assert_eq!(lin.inputs[k].unit, "m/s");
    let f = lin.input_forces[0][k];
    assert!((f - want).abs() <= 1e-6 * want, "input force per wind speed {f} N/(m/s), frozen-wake dT/dU {want}");
}

/// Full-field turbulence (`turbulence = "FILE.bts"`): a TurbSim file of uniform, steady wind
/// U = 11.4 m/s (written by mbdc's TurbSim writer; its reading is checked against openfast_io
/// in tests/physics/wind.rs) carries the rotor exactly as `wind = [U, 0, 0]` does: the steady
/// BEM loads, within the file's 16-bit samples (a step of 1.5e-5 m/s here, 1.3e-6 of the
/// wind; the thrust grows about as U²): 1e-5.
#[test]
fn a_uniform_turbsim_field_carries_the_rotor_as_uniform_wind_does() {
    let dir = std::env::temp_dir().join(format!("mbdc-aero-bts-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (ny, nz, nt) = (7, 7, 40);
    let mut velocity = Vec::new();
    for _ in 0..nt * nz * ny {
        velocity.extend([11.4f32, 0.0, 0.0]);
    }
    // One sample far outside the rotor (the corner cell, beyond 80 m from the hub) 1 m/s
    // faster, so that the file's 16-bit scaling spans 1 m/s: a step of 1.5e-5 m/s.
    velocity[0] = 12.4;
    let field = mbdc::wind::TurbSimField {
        dt: 0.1,
        dy: 40.0,
        dz: 40.0,
        y0: -120.0,
        z0: -120.0,
        ny,
        nz,
        nt,
        mean_speed: 11.4,
        hub_height: 0.0,
        periodic: true,
        velocity,
        n_tower: 0,
        tower: Vec::new(),
        description: "uniform wind for mbdc's aero tests".into(),
    };
    let path = dir.join("uniform.bts");
    mbdc::wind::write(&field, &path).unwrap();
    let text = rotor_text("steady", 2.0).replace("wind = [U, 0, 0]", &format!("turbulence = \"{}\"", path.display()));
    let tr = run(&text, &[], Backend::Interp);
    let r = nrel_rotor();
    let want = r.loads(OperatingPoint { wind: 11.4, rotor_speed: 12.1 * RPM, pitch: 0.0 }).unwrap();
    for (name, v) in [("thrust", want.thrust), ("torque", want.torque)] {
        let col = common::col(&tr, name);
        for got in [col[0], col[col.len() - 1]] {
            assert!((got - v).abs() <= 1e-5 * v.abs(), "{name} {got} in the uniform field, steady BEM {v}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

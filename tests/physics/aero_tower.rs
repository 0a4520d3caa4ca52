//! Tower influence and the skewed-wake correction of an `aero` element, on the rig of
//! `aero_loads`: the NREL 5-MW rotor's blades (AeroDyn v15 data) rigid on pitch bearings of a
//! hub driven at 12.1 rpm, no gravity and no cone.
//!
//! The rigid blades' centres of mass lie on their x axes and the rotor turns about a principal
//! axis of each (its z), so in steady rotation the pitch bearing's moment about the blade's y
//! axis is exactly the aerodynamic flap moment about the root, Σ s N L (span s from the root,
//! normal load per length N, station length L by the trapezoid rule of `model::aero`).
//!
//! The truth is the steady blade-element momentum solution of one station (`aero::bem`,
//! S. A. Ning, Wind Energy 17 (2014) 1327–1345; checked against CCBlade in tests/aero/) fed
//! with the wind the closed forms give at the station: the potential flow around the tower's
//! cylinder (AeroDyn's TwrPotent = 1), and Pitt and Peters' skewed-wake factor (AeroDyn's
//! SkewMod = 2; P. J. Moriarty and A. C. Hansen, AeroDyn Theory Manual, NREL/TP-500-36881,
//! 2005). A rotor started on its steady inflow (`start = steady`) has every station on the
//! fixed point W = W_qs, which is that steady solution at the station's own wind, to the start
//! solve's tolerance (induced velocities to 1e-8 m/s): the moments agree to 1e-6.

use crate::aero_loads::nrel_rotor;
use crate::common;
use mbdc::aero::bem::{self, StationFlow};
use mbdc::aero::Rotor;
use mbdc::backend::Backend;
use std::f64::consts::PI;

const RPM: f64 = PI / 30.0;
const U: f64 = 11.4;
const OMEGA: f64 = 12.1 * RPM;
/// The tower: its axis 6 m downwind of the rotor plane, from 90 m below the hub to 2 m below
/// it, 6 m across at the base and 4 m at the top (linear between).
const TOWER_X: f64 = 6.0;
const TOWER_BASE_Z: f64 = -90.0;
const TOWER_TOP_Z: f64 = -2.0;

fn tower_diameter(h: f64) -> f64 {
    6.0 + (4.0 - 6.0) * h / (TOWER_TOP_Z - TOWER_BASE_Z)
}

/// The rig: blade i at azimuth `psi0 + i·120°` at t = 0 (0 up, turning positively about the
/// downwind x axis), `extra` lines in the aero block, `wind` its wind.
fn rig(psi0_deg: f64, wind: &str, extra: &str, duration: f64, every: &str) -> String {
    let rotor = common::model("nrel5mw/rotor.mbd");
    format!(
        r#"
use "{}" as nrel

fn radial(psi) = [0, -sin(psi), cos(psi)]

model Rotor {{
    gravity = [0, 0, 0] m/s^2
    body hub: rigid {{ mass = 56780 kg, inertia = [115926, 60000, 60000] kg*m^2 }}
    joint spin: revolute(ground, hub, axis = x) {{ driven = 12.1 rpm * t + {psi0_deg} deg }}
    for i in 0..3 {{
        body blade[i]: rigid {{
            mass = 17740 kg
            com = [20, 0, 0] m
            inertia = [2000, 1.1e7, 1.1e7] kg*m^2
            at = 1.5 m * radial(i * 120 deg)
            orientation = rotate_x(i * 120 deg) * rotate_y(-90 deg) * rotate_x(180 deg)
        }}
        joint bearing[i]: revolute(hub, blade[i], at = 1.5 m * radial(i * 120 deg), axis = radial(i * 120 deg)) {{
            driven = 0 deg
        }}
    }}
    aero air(blade[0], blade[1], blade[2]) {{
        rotor = nrel::NREL5MW
        hub = hub
        wind = {wind}
        {extra}
    }}
    output flap = reaction_torque(bearing[0], frame = blade[0])
    output thrust = air.thrust
}}

simulate run on Rotor {{
    duration = {duration} s
    rtol = 1e-9
    atol = 1e-9
    record every {every}
}}
"#,
        rotor.display()
    )
}

const TOWER: &str =
    "tower_base = [6, 0, -90] m\n        tower_top = [6, 0, -2] m\n        tower_heights = [0, 88] m\n        tower_diameter = [6, 4] m";

fn run(text: &str, backend: Backend) -> mbdc::solve::Trajectory {
    let c = mbdc::driver::compile_text("rotor.mbd", text, &[])
        .unwrap_or_else(|f| panic!("{}", mbdc::diag::render::to_string(&f.sources, &f.diags.list)));
    common::run_session(&c, backend)
}

/// The loaded stations (index, radius, trapezoid length), as `model::aero` takes them.
fn stations(r: &Rotor) -> Vec<(usize, f64, f64)> {
    let inner: Vec<(usize, f64)> =
        (0..r.stations.len()).map(|i| (i, r.radius(i))).filter(|&(_, x)| x > r.hub_radius + 1e-9 && x < r.tip_radius - 1e-9).collect();
    let mut out = Vec::new();
    for (k, &(i, rad)) in inner.iter().enumerate() {
        let before = if k == 0 { r.hub_radius } else { inner[k - 1].1 };
        let after = if k + 1 == inner.len() { r.tip_radius } else { inner[k + 1].1 };
        out.push((i, rad, 0.5 * (after - before)));
    }
    out
}

fn flow(r: &Rotor, i: usize, rad: f64, vx: f64, vy: f64) -> StationFlow<'_> {
    let st = r.stations[i];
    StationFlow {
        blades: r.blades,
        hub_radius: r.hub_radius,
        tip_radius: r.tip_radius,
        r: rad,
        chord: st.chord,
        theta: st.twist,
        polar: &r.polars[st.airfoil],
        vx,
        vy,
        options: r.options,
    }
}

/// The steady flap moment of a blade whose station at radius r meets the axial wind
/// `wind(r)` and moves at Ω r in the rotor plane.
fn steady_flap(r: &Rotor, wind: impl Fn(f64) -> f64) -> f64 {
    stations(r)
        .iter()
        .map(|&(i, rad, len)| {
            let sol = bem::solve(&flow(r, i, rad, wind(rad), OMEGA * rad)).expect("a steady solution");
            // `bem::solve` gives the loads per unit air density.
            (rad - r.hub_radius) * r.air_density * sol.normal * len
        })
        .sum()
}

/// The wind a section of the downward blade meets at radius r: 6 m upstream of the axis
/// (x̄ = −6/a), the potential flow's u = U (1 − a²/x²) on the flow's axis (y = 0).
fn shadowed(rad: f64) -> f64 {
    let h = (-rad) - TOWER_BASE_Z;
    let a = 0.5 * tower_diameter(h);
    U * (1.0 - a * a / (TOWER_X * TOWER_X))
}

fn sample(tr: &mbdc::solve::Trajectory, name: &str, k: usize) -> f64 {
    common::col(tr, name)[k]
}

/// Blade 0 pointing down, in front of the tower, starts on the steady inflow of its disturbed
/// wind: its flap moment is the steady BEM moment of the stations at U (1 − a²/x²), a with the
/// local diameter, to 1e-6; pointing up (above the tower's top) it is the undisturbed one.
/// The deficit lowers the moment by 20–40 % per station here, so the check is far from
/// trivially passed by the undisturbed value.
#[test]
fn the_flap_moment_in_front_of_the_tower_is_the_steady_moment_in_the_potential_flow() {
    let r = nrel_rotor();
    let free = steady_flap(&r, |_| U);
    let shadow = steady_flap(&r, shadowed);
    assert!(shadow < 0.85 * free, "the tower's deficit should show: {shadow} against {free}");
    for backend in [Backend::Interp, Backend::Cranelift] {
        for (psi0, want) in [(180.0, shadow), (0.0, free)] {
            let tr = run(&rig(psi0, "[11.4, 0, 0] m/s", TOWER, 0.01, "10 ms"), backend);
            let got = sample(&tr, "flap.y", 0);
            assert!((got - want).abs() <= 1e-6 * want, "{backend:?}, blade at {psi0}°: flap moment {got} N·m, steady BEM {want}");
        }
    }
}

/// Turning past the tower, blade 0's flap moment dips once per revolution, at the tower
/// (azimuth 180°; the bottom is 0.3° after it, the induction's response lagging; 3°
/// allowed). The dip's bottom lies between two closed-form limits: the steady moment in the
/// disturbed wind (the induction fully adapted, the test above) and the frozen-wake moment
/// (the undisturbed induced velocities a U and a′ Ω r kept, only the free stream lowered).
/// Øye's filters (τ₂ ≥ 0.22 τ₁ ≈ 2 s here) move the induction only part of the way in the
/// 0.1 s the blade spends in front of the tower, so the moment is neither limit but between
/// them (0.3 % apart here; 2e-4 allowed beyond them for the 2 ms sampling, whose nearest
/// sample to the bottom is within 0.07° of it, where the moment is within 1e-4 of its
/// minimum, and for the other blades' passages, which reach blade 0 only through the
/// disc-averaged time constant).
#[test]
fn the_flap_moment_dips_once_per_revolution_at_the_tower() {
    let r = nrel_rotor();
    let period = 2.0 * PI / OMEGA;
    let tr = run(&rig(0.0, "[11.4, 0, 0] m/s", TOWER, 2.2 * period, "2 ms"), Backend::Cranelift);
    let flap = common::col(&tr, "flap.y");
    let times = &tr.times;
    let free = steady_flap(&r, |_| U);
    // The minimum in each revolution after the first half.
    for rev in 0..2 {
        let (lo, hi) = ((rev as f64) * period, (rev as f64 + 1.0) * period);
        let (k, m) =
            (0..times.len()).filter(|&k| times[k] >= lo && times[k] < hi).map(|k| (k, flap[k])).min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        let azimuth = (OMEGA * times[k]).to_degrees() - 360.0 * rev as f64;
        assert!((azimuth - 180.0).abs() < 3.0, "revolution {rev}: the dip is at {azimuth}°, the tower at 180°");
        // Away from the tower (blade up, at the revolution's start) the moment is the
        // undisturbed one, within the small swing the passages leave in the inflow (1e-4
        // measured; 1e-3 allowed). Beside the tower the potential flow speeds the wind up
        // (|ȳ| > |x̄|), so the moment rises just before and after the dip.
        let up = (0..times.len()).min_by(|&a, &b| (times[a] - lo).abs().total_cmp(&(times[b] - lo).abs())).unwrap();
        assert!((flap[up] - free).abs() < 1e-3 * free, "revolution {rev}: the moment away from the tower {}, undisturbed {free}", flap[up]);
        let steady = steady_flap(&r, shadowed);
        let frozen = {
            let steady0 = r.loads(mbdc::aero::OperatingPoint { wind: U, rotor_speed: OMEGA, pitch: 0.0 }).unwrap();
            let lens = stations(&r);
            steady0
                .stations
                .iter()
                .zip(&lens)
                .map(|((i, rad, sol), &(_, _, len))| {
                    let st = r.stations[*i];
                    let (vz, vt) = (shadowed(*rad) - sol.a * U, OMEGA * rad * (1.0 + sol.ap));
                    let (cl, cd, _) = r.polars[st.airfoil].coefficients(vz.atan2(vt) - st.twist);
                    let n = 0.5 * r.air_density * st.chord * (vz * vz + vt * vt).sqrt() * (cl * vt + cd * vz);
                    (rad - r.hub_radius) * n * len
                })
                .sum::<f64>()
        };
        let (lo_bound, hi_bound) = (steady.min(frozen), steady.max(frozen));
        assert!(
            m > lo_bound * (1.0 - 2e-4) && m < hi_bound * (1.0 + 2e-4),
            "revolution {rev}: the dip's bottom {m} N·m, adapted {steady}, frozen wake {frozen}"
        );
        // The dip is the tower's: about a fifth of the moment here.
        assert!(m < 0.85 * free, "revolution {rev}: the dip's bottom {m} N·m against {free}");
    }
}

/// Pitt and Peters' factor f = 1 + 15π/32 (r/R) tan(χ/2) cos ψ, χ = (0.6 a + 1) γ, on the axial
/// induction of the station at radius r with the wind yawed by γ, applied as AeroDyn does to
/// the solved (unskewed) induction: the steady BEM solution at V_x = U cos γ, V_y = Ω r gives
/// a and a′, and the section's loads follow from V_z = V_x (1 − f a), V_t = V_y (1 + a′).
fn skewed_flap(r: &Rotor, gamma: f64, cos_psi: f64) -> f64 {
    let vx = U * gamma.cos();
    stations(r)
        .iter()
        .map(|&(i, rad, len)| {
            let s = flow(r, i, rad, vx, OMEGA * rad);
            let sol = bem::solve(&s).expect("a steady solution");
            let chi = ((0.6 * sol.a + 1.0) * gamma).min(0.5 * PI);
            let f = 1.0 + 15.0 * PI / 32.0 * rad / r.tip_radius * (0.5 * chi).tan() * cos_psi;
            let (vz, vt) = (vx * (1.0 - f * sol.a), s.vy * (1.0 + sol.ap));
            let st = r.stations[i];
            let (cl, cd, _) = r.polars[st.airfoil].coefficients(vz.atan2(vt) - st.twist);
            let n = 0.5 * r.air_density * st.chord * (vz * vz + vt * vt).sqrt() * (cl * vt + cd * vz);
            (rad - r.hub_radius) * n * len
        })
        .sum()
}

/// Yawed by γ = ±25° (wind [U cos γ, U sin γ, 0]), blade 0 horizontal (azimuth 90°, pointing
/// to −y, or 270°, to +y) meets the in-plane wind along its span, so V_x = U cos γ and
/// V_y = Ω r; the disc's most downwind position is where the in-plane wind points (ψ = 0
/// there). Started on the steady inflow (the unskewed solution: the correction leaves the
/// states alone), its flap moment is the closed form's to 1e-6. On the downwind side (cos ψ = +1) the correction raises the induction and lowers
/// the moment; on the upwind side it raises it; turning the yaw's sign swaps the sides (the
/// 1P variation changes sign).
#[test]
fn the_skewed_wake_factor_raises_the_induction_on_the_downwind_side() {
    let r = nrel_rotor();
    let plain = |g: f64| steady_flap(&r, |_| U * g.cos());
    for (gdeg, psi0, cos_psi) in [(25.0, 270.0, 1.0), (25.0, 90.0, -1.0), (-25.0, 90.0, 1.0), (-25.0, 270.0, -1.0)] {
        let g: f64 = f64::to_radians(gdeg);
        let wind = format!("[{}, {}, 0] m/s", U * g.cos(), U * g.sin());
        let want = skewed_flap(&r, g.abs(), cos_psi);
        let base = plain(g);
        let tr = run(&rig(psi0, &wind, "skewed_wake = pitt_peters", 0.01, "10 ms"), Backend::Cranelift);
        let got = sample(&tr, "flap.y", 0);
        assert!((got - want).abs() <= 1e-6 * want, "yaw {gdeg}°, blade at {psi0}°: flap moment {got}, closed form {want}");
        // Without the correction the moment is the plain steady one at U cos γ.
        let tr = run(&rig(psi0, &wind, "", 0.01, "10 ms"), Backend::Cranelift);
        let off = sample(&tr, "flap.y", 0);
        assert!((off - base).abs() <= 1e-6 * base, "yaw {gdeg}°, no correction: {off}, steady BEM {base}");
        if cos_psi > 0.0 {
            assert!(got < off - 1e-3 * off, "downwind side: {got} should be below {off}");
        } else {
            assert!(got > off + 1e-3 * off, "upwind side: {got} should be above {off}");
        }
    }
}

/// In axial wind (no yaw) the correction is exactly 1 (γ = atan2(0, U) = 0, tan 0 = 0): the
/// run with `skewed_wake = pitt_peters` is bit for bit the run without, through a revolution's
/// part with the inflow settling from `start = zero`.
#[test]
fn without_yaw_the_skewed_wake_correction_changes_no_bit() {
    let with = run(&rig(0.0, "[11.4, 0, 0] m/s", "skewed_wake = pitt_peters\n        start = zero", 1.0, "50 ms"), Backend::Interp);
    let without = run(&rig(0.0, "[11.4, 0, 0] m/s", "start = zero", 1.0, "50 ms"), Backend::Interp);
    assert_eq!(with.times, without.times);
    for (a, b) in with.values.iter().zip(&without.values) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
}

//! Floquet analysis against the Mathieu equation's stability chart, and the multiblade
//! transform of an isotropic rotor.

use crate::common;

/// The Mathieu equation ẍ + c ẋ + (a − 2q cos 2t) x = 0 (period π) as a unit mass on a slide.
fn mathieu(a: f64, q: f64, c: f64, steps: usize) -> mbdc::post::floquet::FloquetReport {
    let text = format!(
        r#"
        model Mathieu {{
            gravity = [0, 0, 0] m/s^2
            body m: rigid {{ mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }}
            joint s: prismatic(ground, m, axis = x) {{
                force = ({a} - 2 * {q} * cos(2 * t / 1 s)) * 1 N/m * coordinate(s) + {c} * 1 N*s/m * rate(s)
            }}
            output pos = coordinate(s)
        }}
        floquet chart on Mathieu {{ period = pi * 1 s, steps = {steps} }}"#
    );
    let s = common::compile_text(&text);
    mbdc::analysis::floquet(&s, 0).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)))
}

fn trace_det(r: &mbdc::post::floquet::FloquetReport) -> (f64, f64) {
    let m = &r.monodromy;
    (m[0][0] + m[1][1], m[0][0] * m[1][1] - m[0][1] * m[1][0])
}

/// Points on the transition curves of the classical stability chart (Ince–Strutt) at q = 0.2
/// from the power series of the characteristic values, Abramowitz & Stegun (1964) 20.2.25:
/// a₀ = −q²/2 + 7q⁴/128 − 29q⁶/2304 + 68687q⁸/18874368, b₁, a₁ = 1 ∓ q − q²/8 ± q³/64 − q⁴/1536
/// ∓ 11q⁵/36864 + 49q⁶/589824 ± 55q⁷/9437184, b₂ = 4 − q²/12 + 5q⁴/13824 − 289q⁶/79626240,
/// a₂ = 4 + 5q²/12 − 763q⁴/13824 + 1002401q⁶/79626240 (truncation below 1e-9 at q = 0.2). On a
/// transition curve the monodromy matrix of the undamped equation has trace ±2 (a multiplier
/// ±1: a solution of period π or 2π) and determinant 1 (Liouville). Tolerance 1e-7: the series'
/// truncation times ∂tr/∂a (≈ 10) plus the Magnus-4 error at 256 steps (≈ 1e-9).
#[test]
fn mathieu_transition_curves() {
    let q: f64 = 0.2;
    let a0 = -q.powi(2) / 2.0 + 7.0 * q.powi(4) / 128.0 - 29.0 * q.powi(6) / 2304.0 + 68687.0 * q.powi(8) / 18874368.0;
    let odd = |s: f64| {
        1.0 - s * q - q.powi(2) / 8.0 + s * q.powi(3) / 64.0 - q.powi(4) / 1536.0 - s * 11.0 * q.powi(5) / 36864.0
            + 49.0 * q.powi(6) / 589824.0
            + s * 55.0 * q.powi(7) / 9437184.0
    };
    let b2 = 4.0 - q.powi(2) / 12.0 + 5.0 * q.powi(4) / 13824.0 - 289.0 * q.powi(6) / 79626240.0;
    let a2 = 4.0 + 5.0 * q.powi(2) / 12.0 - 763.0 * q.powi(4) / 13824.0 + 1002401.0 * q.powi(6) / 79626240.0;
    for (a, tr) in [(a0, 2.0), (odd(1.0), -2.0), (odd(-1.0), -2.0), (b2, 2.0), (a2, 2.0)] {
        let r = mathieu(a, q, 0.0, 256);
        let (t, d) = trace_det(&r);
        assert!((t - tr).abs() < 1e-7, "a = {a}: trace {t}, want {tr}");
        assert!((d - 1.0).abs() < 1e-9, "a = {a}: det {d}");
    }
    // Inside the first tongue (b₁ < a < a₁) a multiplier leaves the unit circle; between the
    // tongues both stay on it.
    let inside = mathieu(1.0, q, 0.0, 256);
    assert!(inside.modes.iter().any(|m| m.modulus > 1.05), "{:?}", inside.modes);
    let outside = mathieu(2.5, q, 0.0, 256);
    assert!(outside.modes.iter().all(|m| (m.modulus - 1.0).abs() < 1e-8), "{:?}", outside.modes);
    // The resolved frequency is the one that carries the motion, ν ≈ √a (q small), not the
    // principal value arg μ / T, which is defined only up to multiples of 2 rad/s.
    let w = outside.modes[0].frequency_hz * 2.0 * std::f64::consts::PI;
    assert!((w - 2.5f64.sqrt()).abs() < 0.05, "resolved ω = {w}");
}

/// Damping: x = e^{−ct/2} y turns ẍ + c ẋ + (a − 2q cos 2t) x = 0 into the undamped equation
/// with a − c²/4, so the multipliers are e^{−cπ/2} times the undamped ones (exact). At
/// a = a₁(q) + c²/4 the damped boundary of the chart's first tongue is shifted: trace
/// −2 e^{−cπ/2}, determinant e^{−cπ}.
#[test]
fn damped_mathieu_multipliers() {
    let (q, c): (f64, f64) = (0.2, 0.1);
    let a1 = 1.0 + q - q.powi(2) / 8.0 - q.powi(3) / 64.0 - q.powi(4) / 1536.0 + 11.0 * q.powi(5) / 36864.0 + 49.0 * q.powi(6) / 589824.0
        - 55.0 * q.powi(7) / 9437184.0;
    let r = mathieu(a1 + c * c / 4.0, q, c, 256);
    let (t, d) = trace_det(&r);
    let decay = (-c * std::f64::consts::PI / 2.0).exp();
    assert!((t + 2.0 * decay).abs() < 1e-7, "trace {t}, want {}", -2.0 * decay);
    assert!((d - decay * decay).abs() < 1e-9, "det {d}");
}

/// A three-bladed rotor with lag hinges on a hub that moves in the plane on isotropic springs
/// (the ground-resonance model of Coleman & Feingold, NACA TR-1351, 1958), the rotor driven at
/// constant speed Ω. The system is periodic in the coordinates of the support (fixed) and the
/// blades (rotating); in multiblade coordinates an isotropic rotor is time-invariant (Bir 2008,
/// NREL/CP-500-42553): A_NR must not vary over the azimuth beyond round-off (1e-10). The
/// Floquet exponents of the periodic system and the eigenvalues of A_NR describe the same
/// motion: equal growth rates, frequencies equal modulo Ω (Floquet frequencies are defined
/// only up to multiples of Ω); tolerance 1e-6 on growth rates and 1e-5 Ω on frequencies
/// (Magnus-4 at 64 steps per period: 1.3e-6 Ω seen).
#[test]
fn multiblade_transform_of_isotropic_rotor() {
    let r = rotor_report(5.0);
    let mbc = r.mbc.as_ref().expect("multiblade model");
    assert!(mbc.variation < 1e-10, "A_NR varies over the azimuth by {}", mbc.variation);
    let names: Vec<&str> = mbc.coordinates.iter().map(|c| c.name.as_str()).collect();
    assert!(names.contains(&"lag1.collective") && names.contains(&"lag1.cos1") && names.contains(&"lag1.sin1"), "{names:?}");
    let omega_hz = 4.0 / (2.0 * std::f64::consts::PI);
    for m in mbc.modes.iter().filter(|m| m.natural_frequency_hz > 0.05) {
        let sigma = m.real;
        let f = m.damped_frequency_hz;
        let found = r.modes.iter().any(|fm| {
            let d = (fm.frequency_hz - f) / omega_hz;
            let d2 = (fm.frequency_hz + f) / omega_hz;
            (fm.growth_rate - sigma).abs() < 1e-6 && ((d - d.round()).abs() < 1e-5 || (d2 - d2.round()).abs() < 1e-5)
        });
        assert!(found, "MBC mode {f} Hz, σ = {sigma} has no Floquet counterpart in {:?}", r.modes);
    }
}

/// Blades that differ (a heavier third blade) cannot be transformed: E0614 names the blade.
#[test]
fn multiblade_transform_refuses_different_blades() {
    let text = rotor_text(5.0).replace("body b3: rigid { mass = 5 kg", "body b3: rigid { mass = 6 kg");
    let s = common::compile_text(&text);
    let e = mbdc::analysis::floquet(&s, 0).expect_err("different blades");
    assert_eq!(e.list[0].code, mbdc::Code::BladesDiffer);
    assert!(e.list[0].message.contains("`b3`"), "{}", e.list[0].message);
}

fn rotor_text(lag_damping: f64) -> String {
    let blade = |i: usize, deg: f64| {
        format!(
            "body b{i}: rigid {{ mass = 5 kg, inertia = [0.01, 0.01, 0.01] kg*m^2, at = [1.5 * cos({deg} deg), 1.5 * sin({deg} deg), 0] m }}
             joint lag{i}: revolute(rotor, b{i}, at = [0.5 * cos({deg} deg), 0.5 * sin({deg} deg), 0] m, axis = z) {{
                 spring = 300 N*m/rad, damper = {lag_damping} N*m*s/rad
             }}"
        )
    };
    format!(
        r#"
        model Rotor {{
            gravity = [0, 0, 0] m/s^2
            body hub: rigid {{ mass = 100 kg, inertia = [10, 10, 10] kg*m^2 }}
            joint support: planar(ground, hub, axis = z)
            spring_damper kxp(ground @ [-2, 0, 0] m, hub.origin) {{ k = 20000 N/m, c = 50 N*s/m, length = 2 m }}
            spring_damper kxn(ground @ [2, 0, 0] m, hub.origin) {{ k = 20000 N/m, c = 50 N*s/m, length = 2 m }}
            spring_damper kyp(ground @ [0, -2, 0] m, hub.origin) {{ k = 20000 N/m, c = 50 N*s/m, length = 2 m }}
            spring_damper kyn(ground @ [0, 2, 0] m, hub.origin) {{ k = 20000 N/m, c = 50 N*s/m, length = 2 m }}
            body rotor: rigid {{ mass = 10 kg, inertia = [2, 2, 4] kg*m^2 }}
            joint shaft: revolute(hub, rotor, axis = z) {{ speed = 4 rad/s }}
            {}
            {}
            {}
            output hub_x = position(hub).x
        }}
        floquet gr on Rotor {{ rotor = shaft, steps = 64, blades = [b1, b2, b3] }}"#,
        blade(1, 0.0),
        blade(2, 120.0),
        blade(3, 240.0)
    )
}

fn rotor_report(lag_damping: f64) -> mbdc::post::floquet::FloquetReport {
    let s = common::compile_text(&rotor_text(lag_damping));
    mbdc::analysis::floquet(&s, 0).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)))
}

/// A forced, damped oscillator ẍ + c ẋ + k x = F cos ωt (unit mass) started at rest, off its
/// periodic orbit: the shooting corrects the start (the equation is linear, so one Newton step
/// lands on the orbit and a second pass confirms it). What the run tells a progress display:
/// every pass goes through the period's steps in order, first the integration (steps 0 … N),
/// then the monodromy matrix (1 … N), with the residual of the pass before it; then the
/// azimuth steps 0 … N; one pass more than the shooting's corrections. The orbit's start is the
/// steady response x(0) = X cos φ, ẋ(0) = ω X sin φ with X = F / √((k − ω²)² + (cω)²) and
/// tan φ = cω / (k − ω²) (any vibrations text, e.g. Thomson & Dahleh, Theory of Vibration with
/// Applications, 5th ed., §3.1), to 1e-8 (the shooting's 1e-9 tolerance on x(T) − x(0) in SI).
#[test]
fn shooting_reports_each_pass_in_order() {
    use mbdc::solve::floquet::{Phase, Stage};
    let (k, c, f, w): (f64, f64, f64, f64) = (4.0, 0.3, 2.0, 1.5);
    let text = format!(
        r#"
        model Forced {{
            gravity = [0, 0, 0] m/s^2
            body m: rigid {{ mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }}
            joint s: prismatic(ground, m, axis = x) {{
                force = {k} N/m * coordinate(s) + {c} N*s/m * rate(s) - {f} N * cos({w} * t / 1 s)
            }}
            output pos = coordinate(s)
        }}
        floquet forced on Forced {{ period = 2 * pi / {w} * 1 s, steps = 32 }}"#
    );
    let s = common::compile_text(&text);
    let mut stages = Vec::new();
    let r = mbdc::analysis::floquet::floquet_reporting(&s, 0, &mut |st| stages.push(st))
        .unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)));
    assert!(r.iterations >= 1, "started at rest, the shooting must correct the start");
    let n = 32;
    let mut expected = Vec::new();
    let mut residual = None;
    for pass in 0..=r.iterations {
        expected.extend((0..=n).map(|step| (pass, Some(Phase::Orbit), step, residual.is_some())));
        expected.extend((1..=n).map(|step| (pass, Some(Phase::Monodromy), step, residual.is_some())));
        residual = Some(());
    }
    expected.extend((0..=n).map(|step| (usize::MAX, None, step, false)));
    let seen: Vec<(usize, Option<Phase>, usize, bool)> = stages
        .iter()
        .map(|st| match *st {
            Stage::Pass { pass, phase, step, steps, residual } => {
                assert_eq!(steps, n);
                (pass, Some(phase), step, residual.is_some())
            }
            Stage::Azimuth { step, steps } => {
                assert_eq!(steps, n);
                (usize::MAX, None, step, false)
            }
        })
        .collect();
    assert_eq!(seen, expected);
    // The residual a pass reports is the one the pass before it ended with, falling.
    let residuals: Vec<f64> = stages
        .iter()
        .filter_map(|st| match *st {
            Stage::Pass { step: 0, phase: Phase::Orbit, residual, .. } => residual,
            _ => None,
        })
        .collect();
    assert!(residuals.windows(2).all(|p| p[1] < p[0]), "{residuals:?}");
    let amplitude = f / ((k - w * w).powi(2) + (c * w).powi(2)).sqrt();
    let phase = (c * w).atan2(k - w * w);
    let start = |name: &str| r.orbit_start.iter().find(|(n, _)| n == name).map(|(_, v)| *v).expect(name);
    assert!((start("s") - amplitude * phase.cos()).abs() < 1e-8, "x(0) = {}", start("s"));
    assert!((start("s.rate") - w * amplitude * phase.sin()).abs() < 1e-8, "ẋ(0) = {}", start("s.rate"));
}

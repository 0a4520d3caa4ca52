//! Linearization and eigenanalysis against hand-derived matrices, exact pendulum frequencies
//! and the rotating-beam table (the proof that the centrifugal terms linearize correctly).

// Index loops follow the matrices' indices.
#![allow(clippy::needless_range_loop)]

use crate::common;

fn linear(text: &str, analysis: usize) -> mbdc::post::linear::LinearReport {
    let s = common::compile_text(text);
    match mbdc::analysis::linearize(&s, analysis) {
        Ok(r) => r,
        Err(d) => panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)),
    }
}

/// Two masses in series on prismatic joints with springs and dampers on the joints (relative
/// coordinates q₁ = x₁, q₂ = x₂ − x₁). By hand, T = ½ m₁ q̇₁² + ½ m₂ (q̇₁ + q̇₂)²:
/// M = [[m₁ + m₂, m₂], [m₂, m₂]], K = diag(k₁, k₂), C = diag(c₁, c₂), A = [[0, 1], [−M⁻¹K,
/// −M⁻¹C]]; the undamped eigenvalues solve det(K − ω² M) = 0. Exact to round-off (1e-12).
#[test]
fn two_masses_against_hand_matrices() {
    let (m1, m2, k1, k2, c1, c2) = (2.0, 1.0, 300.0, 200.0, 3.0, 1.0);
    let text = format!(
        r#"
        model Two {{
            gravity = [0, 0, 0] m/s^2
            body a: rigid {{ mass = {m1} kg, inertia = [1, 1, 1] kg*m^2 }}
            body b: rigid {{ mass = {m2} kg, inertia = [1, 1, 1] kg*m^2 }}
            joint s1: prismatic(ground, a, axis = x)
            joint s2: prismatic(a, b, axis = x)
            spring_damper k1 on s1 {{ k = {k1} N/m, c = {c1} N*s/m }}
            spring_damper k2 on s2 {{ k = {k2} N/m, c = {c2} N*s/m }}
        }}
        linearize rest on Two {{ }}"#
    );
    let r = linear(&text, 0);
    let mass = [[m1 + m2, m2], [m2, m2]];
    for i in 0..2 {
        for j in 0..2 {
            assert!((r.mass[i][j] - mass[i][j]).abs() < 1e-12, "M {:?}", r.mass);
            let kk = if i == j { [k1, k2][i] } else { 0.0 };
            assert!((r.stiffness[i][j] - kk).abs() < 1e-12 * k1, "K {:?}", r.stiffness);
            let cc = if i == j { [c1, c2][i] } else { 0.0 };
            assert!((r.damping[i][j] - cc).abs() < 1e-12 * c1, "C {:?}", r.damping);
        }
    }
    // A's lower blocks: −M⁻¹K and −M⁻¹C with M⁻¹ = [[1, −1], [−1, (m₁+m₂)/m₂]] / m₁.
    let minv = [[1.0 / m1, -1.0 / m1], [-1.0 / m1, (m1 + m2) / (m1 * m2)]];
    for i in 0..2 {
        for j in 0..2 {
            let want_k = -minv[i][j] * [k1, k2][j];
            let want_c = -minv[i][j] * [c1, c2][j];
            assert!((r.a[2 + i][j] - want_k).abs() < 1e-10, "A {:?}", r.a);
            assert!((r.a[2 + i][2 + j] - want_c).abs() < 1e-12, "A {:?}", r.a);
            assert_eq!(r.a[i][2 + j], if i == j { 1.0 } else { 0.0 });
        }
    }
    assert_eq!(r.states.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(), ["s1", "s2", "s1.rate", "s2.rate"]);
    // Undamped check: det(K − ω²M) = 0 → m₁m₂ ω⁴ − (k₁m₂ + k₂(m₁+m₂)) ω² + k₁k₂ = 0; the damped
    // eigenvalues satisfy det(λ²M + λC + K) = 0, checked on each computed one.
    for m in &r.modes {
        let (re, im) = (m.real, m.imag);
        // λ² = (re² − im²) + 2 re im i.
        let (l2r, l2i) = (re * re - im * im, 2.0 * re * im);
        let entry = |i: usize, j: usize| {
            let (kk, cc) = if i == j { ([k1, k2][i], [c1, c2][i]) } else { (0.0, 0.0) };
            (l2r * mass[i][j] + re * cc + kk, l2i * mass[i][j] + im * cc)
        };
        let (a, b, c, d) = (entry(0, 0), entry(0, 1), entry(1, 0), entry(1, 1));
        let det = (a.0 * d.0 - a.1 * d.1 - (b.0 * c.0 - b.1 * c.1), a.0 * d.1 + a.1 * d.0 - (b.0 * c.1 + b.1 * c.0));
        assert!((det.0.powi(2) + det.1.powi(2)).sqrt() < 1e-8 * k1 * k2, "det {det:?} at {re} + {im}i");
    }
}

/// The pendulum about its stable and inverted equilibria: ±i√(g/L) and ±√(g/L) exactly (the
/// inverted pair real, one unstable: damping ratio −1). The output matrix about the hanging
/// position: θ → [1, 0]; x = L sin θ → [L, 0]; the acceleration a_x = L θ̈ = −g θ → [−g, 0]
/// (an acceleration output goes through A's lower rows).
#[test]
fn pendulum_stable_and_inverted() {
    let text = r#"
        model Pend {
            space = planar
            gravity = [0, -9.81] m/s^2
            body bob: rigid { mass = 1 kg, at = [0, -2 m] }
            joint pivot: revolute(ground, bob, at = [0, 0] m) { initial = 0.1 rad }
            output theta = coordinate(pivot)
            output x = position(bob).x
            output ax = acceleration(bob).x
        }
        linearize hanging on Pend { }
        linearize inverted on Pend { initial pivot = 3.1 rad }"#;
    let w = (9.81_f64 / 2.0).sqrt();
    let r = linear(text, 0);
    assert_eq!(r.modes.len(), 1);
    let want = [[1.0, 0.0], [2.0, 0.0], [-9.81, 0.0]];
    for (row, w) in r.c.iter().zip(want) {
        assert!((row[0] - w[0]).abs() < 1e-12 && (row[1] - w[1]).abs() < 1e-12, "C = {:?}", r.c);
    }
    assert!((r.modes[0].imag - w).abs() < 1e-12 && r.modes[0].real.abs() < 1e-12, "{:?}", r.modes[0]);
    // The one body carries all of the mode's kinetic energy.
    assert_eq!(r.mode_bodies[0].len(), 1);
    assert_eq!(r.mode_bodies[0][0].0, "bob");
    assert!((r.mode_bodies[0][0].1 - 1.0).abs() < 1e-12);
    let r = linear(text, 1);
    assert_eq!(r.modes.len(), 2);
    let mut re: Vec<f64> = r.modes.iter().map(|m| m.real).collect();
    re.sort_by(f64::total_cmp);
    assert!((re[0] + w).abs() < 1e-12 && (re[1] - w).abs() < 1e-12, "{re:?}");
    assert!(r.modes.iter().any(|m| m.damping_ratio == Some(-1.0)), "one unstable root");
}

/// The rotating uniform cantilever through the multibody model: a hub driven at constant
/// speed (`driven = W t`, a constraint row) carries the flexible blade (12 cantilever modes
/// of 40 `beam3d` elements; flap along the spin axis), and the linear model about the
/// constant-speed state (`about = given`) has the flap frequencies of Wright et al. (1982) as
/// tabulated by Bir (2009), Table 3a (`rotating-uniform-beam-flap-wright1982.csv`), for
/// λ = 0 … 12, within 0.5 % (the issue's tolerance; measured ≤ 0.1 %): the centrifugal
/// stiffening and softening and the Coriolis coupling all come from the exact Jacobians of
/// the floating-frame residual. Flap modes are picked by their dominant modal coordinate
/// being a flap (z) mode of the blade.
#[test]
fn rotating_cantilever_by_linearization_matches_wright() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/rotating-uniform-beam-flap-wright1982.csv");
    let table: Vec<Vec<f64>> = std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    for row in table.iter().step_by(3) {
        let text = format!(
            r#"
            model Rotor {{
                gravity = [0, 0, 0] m/s^2
                const s = section(EA = 1e13 N, EIy = 1e8 N*m^2, EIz = 1e9 N*m^2, GJ = 1e5 N*m^2, mass = 100 kg/m)
                body blade: flexible {{
                    mesh = beam3d(from = [0, 0, 0] m, to = [31.623, 0, 0] m, elements = 40, section = s)
                    modes = component(12, clamped = node(0))
                    damping = 0
                }}
                joint hub: revolute(ground, blade, axis = z) {{ driven = {w} rad/s * t }}
            }}
            linearize spinning on Rotor {{ about = given }}"#,
            w = row[0]
        );
        let s = common::compile_text(&text);
        let basis = s.program.models[0].bodies[0].flexible.as_ref().unwrap().basis.clone();
        let is_flap = |k: usize| {
            let x = &basis.shapes[k];
            let w: f64 = x.iter().skip(2).step_by(6).map(|v| v * v).sum();
            let v: f64 = x.iter().skip(1).step_by(6).map(|v| v * v).sum();
            w > v
        };
        let r = mbdc::analysis::linearize(&s, 0).unwrap();
        let flap: Vec<f64> = r
            .modes
            .iter()
            .filter(|m| {
                let k = (0..m.shape.len())
                    .max_by(|&a, &b| m.shape[a].0.hypot(m.shape[a].1).total_cmp(&m.shape[b].0.hypot(m.shape[b].1)))
                    .unwrap();
                is_flap(k)
            })
            .map(|m| m.natural_frequency_hz * 2.0 * std::f64::consts::PI)
            .collect();
        for k in 0..3 {
            let rel = (flap[k] - row[1 + k]).abs() / row[1 + k];
            assert!(rel < 5e-3, "Ω = {}: flap {} = {} vs {} ({rel:e})", row[0], k + 1, flap[k], row[1 + k]);
        }
    }
}

/// The Campbell diagram of the rotating cantilever over λ = 0, 2, …, 12: the tracked first
/// flap mode follows Wright et al. (1982)'s flap-1 column within 0.5 % at every speed, through
/// its crossing with the first lag mode between λ = 10 and 12 (lag 1.90 → 1.95 Hz, flap
/// 1.78 → 2.10 Hz): the modal assurance criterion keeps the identity where a sort by
/// frequency would swap them.
#[test]
fn campbell_tracks_flap_through_a_crossing() {
    let text = r#"
        model Rotor {
            gravity = [0, 0, 0] m/s^2
            param W = 0 rad/s
            const s = section(EA = 1e13 N, EIy = 1e8 N*m^2, EIz = 1e9 N*m^2, GJ = 1e5 N*m^2, mass = 100 kg/m)
            body blade: flexible {
                mesh = beam3d(from = [0, 0, 0] m, to = [31.623, 0, 0] m, elements = 40, section = s)
                modes = component(6, clamped = node(0))
                damping = 0
            }
            joint hub: revolute(ground, blade, axis = z) { driven = W * t }
        }
        campbell diagram on Rotor { about = given, rotor_speed = W, speeds = [0, 2, 4, 6, 8, 10, 12] rad/s }"#;
    let s = common::compile_text(text);
    let r = mbdc::analysis::campbell(&s, 0).unwrap();
    let wright = [3.516, 4.137, 5.585, 7.360, 9.257, 11.202, 13.170];
    let flap1 = &r.modes[0];
    for (i, w) in wright.iter().enumerate() {
        let f = flap1.frequency_hz[i] * 2.0 * std::f64::consts::PI;
        assert!((f - w).abs() / w < 5e-3, "λ = {}: {f} vs {w}", r.speeds[i]);
    }
    // The crossing: at λ = 12 the tracked flap mode is above the tracked lag mode.
    let lag1 = &r.modes[1];
    assert!(flap1.frequency_hz[5] < lag1.frequency_hz[5] && flap1.frequency_hz[6] > lag1.frequency_hz[6]);
}

/// Inputs on the two masses of `two_masses_against_hand_matrices`: a force along x on `b`
/// (virtual power F (q̇₁ + q̇₂): generalized column [1, 1]), a joint force on `s2` (column
/// [0, 1]: it pushes `b` and reacts on `a`) and a torque on `a`, which cannot rotate (column 0).
/// By hand B = [0; M⁻¹F] with M⁻¹[1, 1] = [0, 1/m₂] and M⁻¹[0, 1] = [−1/m₁, (m₁+m₂)/(m₁m₂)];
/// the acceleration outputs respond at once: D = [1, 1]·M⁻¹F for b (1/m₂ for both forces) and
/// [1, 0]·M⁻¹F for a (0 and −1/m₁). An input whose value feeds back a coordinate adds to K: a
/// value −k₃ q₁ on the force on b adds k₃ to K₁₁ and K₂₁. Exact to round-off.
#[test]
fn inputs_give_b_and_d_by_hand() {
    let (m1, m2, k1, k2, k3) = (2.0, 1.0, 300.0, 200.0, 50.0);
    let text = format!(
        r#"
        model Two {{
            gravity = [0, 0, 0] m/s^2
            body a: rigid {{ mass = {m1} kg, inertia = [1, 1, 1] kg*m^2 }}
            body b: rigid {{ mass = {m2} kg, inertia = [1, 1, 1] kg*m^2 }}
            joint s1: prismatic(ground, a, axis = x)
            joint s2: prismatic(a, b, axis = x)
            spring_damper k1 on s1 {{ k = {k1} N/m }}
            spring_damper k2 on s2 {{ k = {k2} N/m }}
            input push = force(b, [2, 0, 0]) {{ value = -{k3} N/m * coordinate(s1) }}
            input act = force(s2)
            input spin = torque(a, [0, 0, 1])
            output gap = coordinate(s2)
            output acc_b = acceleration(b).x
            output acc_a = acceleration(a).x
        }}
        linearize rest on Two {{ }}"#
    );
    let r = linear(&text, 0);
    assert_eq!(
        r.inputs.iter().map(|s| (s.name.as_str(), s.unit.as_str())).collect::<Vec<_>>(),
        [("push", "N"), ("act", "N"), ("spin", "N*m")]
    );
    let kk = [[k1 + k3, 0.0], [k3, k2]];
    for i in 0..2 {
        for j in 0..2 {
            assert!((r.stiffness[i][j] - kk[i][j]).abs() < 1e-12 * k1, "K {:?}", r.stiffness);
        }
    }
    let f = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]];
    let minv = [[1.0 / m1, -1.0 / m1], [-1.0 / m1, (m1 + m2) / (m1 * m2)]];
    for i in 0..2 {
        for k in 0..3 {
            assert!((r.input_forces[i][k] - f[i][k]).abs() < 1e-14, "F {:?}", r.input_forces);
            let want = minv[i][0] * f[0][k] + minv[i][1] * f[1][k];
            assert_eq!(r.b[i][k], 0.0);
            assert!((r.b[2 + i][k] - want).abs() < 1e-14, "B {:?}", r.b);
        }
    }
    let d = [[0.0, 0.0, 0.0], [1.0 / m2, 1.0 / m2, 0.0], [0.0, -1.0 / m1, 0.0]];
    for i in 0..3 {
        for k in 0..3 {
            assert!((r.d[i][k] - d[i][k]).abs() < 1e-14, "D {:?}", r.d);
        }
    }
    // C of the gap output is [0, 1, 0, 0].
    assert_eq!(r.c[0], [0.0, 1.0, 0.0, 0.0]);
}

/// An input's value is a load in simulations and equilibria too: 10 N along x on `b` stretches
/// both springs by F/k (static equilibrium by hand: k₁q₁ = F, k₂q₂ = F).
#[test]
fn input_value_loads_the_equilibrium() {
    let text = r#"
        model Two {
            gravity = [0, 0, 0] m/s^2
            body a: rigid { mass = 2 kg, inertia = [1, 1, 1] kg*m^2 }
            body b: rigid { mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }
            joint s1: prismatic(ground, a, axis = x)
            joint s2: prismatic(a, b, axis = x)
            spring_damper k1 on s1 { k = 300 N/m }
            spring_damper k2 on s2 { k = 200 N/m }
            input push = force(b.origin, [1, 0, 0], frame = b) { value = 10 N }
            output x1 = coordinate(s1)
            output x2 = coordinate(s2)
        }
        equilibrium loaded on Two { }"#;
    let s = common::compile_text(text);
    let r = mbdc::analysis::equilibrium(&s, 0).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)));
    let x: Vec<f64> = r.coordinates.iter().map(|q| q.value).collect();
    assert!((x[0] - 10.0 / 300.0).abs() < 1e-10 && (x[1] - 10.0 / 200.0).abs() < 1e-10, "{x:?}");
}

/// About a point of a trajectory: the pendulum released at 1 rad, linearized at t = 0.7 s.
/// By hand, θ̈ = −(g/L) sin θ gives A = [[0, 1], [−(g/L) cos θ(t), 0]] at the instant's θ; the
/// instant itself is checked by the energy integral ½ L² θ̇² − g L cos θ = −g L cos θ₀
/// (DOP853 at rtol 1e-10: 1e-8 relative).
#[test]
fn linearization_about_a_trajectory_point() {
    let text = r#"
        model Pend {
            space = planar
            gravity = [0, -9.81] m/s^2
            body bob: rigid { mass = 1 kg, at = [0, -2 m] }
            joint pivot: revolute(ground, bob, at = [0, 0] m) { initial = 1 rad }
            output theta = coordinate(pivot)
        }
        linearize swinging on Pend { about = trajectory, time = 0.7 s }"#;
    let r = linear(text, 0);
    let (g, l) = (9.81_f64, 2.0_f64);
    let theta = r.operating_point.iter().find(|(n, _)| n == "pivot").unwrap().1;
    let rate = r.operating_point.iter().find(|(n, _)| n == "pivot.rate").unwrap().1;
    let e = 0.5 * l * l * rate * rate - g * l * theta.cos();
    assert!((e + g * l * 1f64.cos()).abs() < 1e-8 * g * l, "energy {e}");
    assert!(theta.abs() < 0.9 && rate.abs() > 0.5, "the pendulum has moved: θ = {theta}, θ̇ = {rate}");
    assert!((r.a[1][0] + g / l * theta.cos()).abs() < 1e-10, "A = {:?}", r.a);
    assert_eq!((r.a[0][0], r.a[0][1]), (0.0, 1.0));
    assert!(r.a[1][1].abs() < 1e-14, "no damping: {}", r.a[1][1]);
}

/// A motion input on a driven joint (the way blade pitch enters a turbine model): mass a on a
/// spring k₁ along x, mass b on a slide from a whose position p is prescribed (`driven`), and
/// a spring k₃ from the ground to b. With q₁ independent and q₂ = p, T = ½m₁q̇₁² + ½m₂(q̇₁ + ṗ)²
/// and V = ½k₁q₁² + ½k₃(q₁ + p)², so (m₁ + m₂) q̈₁ + k₁q₁ + k₃q₁ = −k₃ p − m₂ p̈: the columns of
/// F for p, ṗ, p̈ are [−k₃, 0, −m₂] and B = [0; F/(m₁ + m₂)]. b's acceleration q̈₁ + p̈ gives
/// D = [B₂ₚ, 0, 1 + B₂ₚ̈] and the slide's coordinate D = [1, 0, 0]. Exact to round-off.
#[test]
fn motion_input_on_a_driven_joint() {
    let (m1, m2, k1, k3) = (2.0, 1.0, 300.0, 100.0);
    let text = format!(
        r#"
        model Drive {{
            gravity = [0, 0, 0] m/s^2
            body a: rigid {{ mass = {m1} kg, inertia = [1, 1, 1] kg*m^2 }}
            body b: rigid {{ mass = {m2} kg, inertia = [1, 1, 1] kg*m^2 }}
            joint s1: prismatic(ground, a, axis = x) {{ spring = {k1} N/m }}
            joint s2: prismatic(a, b, axis = x) {{ driven = 0 m }}
            spring_damper tie(ground @ [-1, 0, 0] m, b.origin) {{ k = {k3} N/m, length = 1 m }}
            input stroke = motion(s2)
            output slide = coordinate(s2)
            output acc_b = acceleration(b).x
        }}
        linearize rest on Drive {{ }}"#
    );
    let r = linear(&text, 0);
    let names: Vec<&str> = r.inputs.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["stroke", "stroke.rate", "stroke.acceleration"]);
    assert_eq!(r.inputs[2].unit, "m/s^2");
    let mt = m1 + m2;
    assert!((r.stiffness[0][0] - (k1 + k3)).abs() < 1e-10, "K {:?}", r.stiffness);
    let f = [-k3, 0.0, -m2];
    for k in 0..3 {
        assert!((r.input_forces[0][k] - f[k]).abs() < 1e-10, "F {:?}", r.input_forces);
        assert!((r.b[1][k] - f[k] / mt).abs() < 1e-12, "B {:?}", r.b);
    }
    let d = [[1.0, 0.0, 0.0], [-k3 / mt, 0.0, 1.0 - m2 / mt]];
    for i in 0..2 {
        for k in 0..3 {
            assert!((r.d[i][k] - d[i][k]).abs() < 1e-10, "D {:?}", r.d);
        }
    }
}

/// A motion input's value moves the drive: 5 mm of stroke shifts the equilibrium of a by
/// −k₃·p/(k₁ + k₃) (the tie spring pulls b back).
#[test]
fn motion_input_value_moves_the_drive() {
    let text = r#"
        model Drive {
            gravity = [0, 0, 0] m/s^2
            body a: rigid { mass = 2 kg, inertia = [1, 1, 1] kg*m^2 }
            body b: rigid { mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }
            joint s1: prismatic(ground, a, axis = x) { spring = 300 N/m }
            joint s2: prismatic(a, b, axis = x) { driven = 0 m }
            spring_damper tie(ground @ [-1, 0, 0] m, b.origin) { k = 100 N/m, length = 1 m }
            input stroke = motion(s2) { value = 5 mm }
            output slide = coordinate(s2)
        }
        equilibrium held on Drive { }"#;
    let s = common::compile_text(text);
    let r = mbdc::analysis::equilibrium(&s, 0).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)));
    let x: Vec<f64> = r.coordinates.iter().map(|q| q.value).collect();
    assert!((x[1] - 0.005).abs() < 1e-12, "{x:?}");
    assert!((x[0] + 100.0 * 0.005 / 400.0).abs() < 1e-9, "{x:?}");
}

/// A moving free joint: a torque-free rigid body spinning at ω₀ about its principal axis 3
/// (I = diag(1, 1.5, 2) kg·m², the axis of largest inertia: stable). Its speeds are child-axes
/// velocities, so the increments obey δθ̇ = δω − ω × δθ and δẋ = δv − ω × δx (the kinematic
/// term). By hand the linear model is block triangular: ω × gives ±iω₀ and 0 for the position,
/// the velocity and the attitude increments, and Euler's equations linearized about the spin
/// give ±iλ and 0 with λ = ω₀ √((I₃ − I₁)(I₃ − I₂)/(I₁ I₂)) (e.g. Goldstein, Classical
/// Mechanics, §5.6). So the frequencies are 0 (four times), λ once and ω₀ three times, all
/// undamped; tolerance 1e-6 ω₀ (repeated eigenvalues of defective blocks are found to about
/// √ε).
#[test]
fn spinning_free_body_by_hand() {
    let w0 = 10.0_f64;
    let text = format!(
        r#"
        model Spin {{
            gravity = [0, 0, 0] m/s^2
            body rotor: rigid {{ mass = 10 kg, inertia = [1, 1.5, 2] kg*m^2 }}
            joint fly: free(ground, rotor) {{ rate = [0, 0, {w0}] rad/s }}
            output spin = angular_velocity(rotor).z
        }}
        linearize spinning on Spin {{ about = given }}"#
    );
    let r = linear(&text, 0);
    assert_spinning_body_frequencies(&r, w0);
}

/// The frequencies of the torque-free body of I = diag(1, 1.5, 2) kg·m² spinning at ω₀ about
/// axis 3: 0 (four times), λ = ω₀ √((I₃ − I₁)(I₃ − I₂)/(I₁ I₂)) and ω₀ (three times), undamped.
fn assert_spinning_body_frequencies(r: &mbdc::post::linear::LinearReport, w0: f64) {
    let lambda = w0 * ((2.0 - 1.0) * (2.0 - 1.5) / (1.0 * 1.5_f64)).sqrt();
    let mut im: Vec<f64> = r.modes.iter().map(|m| m.imag).collect();
    im.sort_by(f64::total_cmp);
    let want = [0.0, 0.0, 0.0, 0.0, lambda, w0, w0, w0];
    assert_eq!(im.len(), want.len(), "{:?}", r.modes);
    for (x, y) in im.iter().zip(want) {
        assert!((x - y).abs() < 1e-6 * w0, "frequencies {im:?}, want {want:?}");
    }
    assert!(r.modes.iter().all(|m| m.real.abs() < 1e-6 * w0), "undamped: {:?}", r.modes);
}

/// The same spinning body in a model with a constraint row (a cart on a slide driven at
/// 1 m/s, no coordinate of its own in the linear model): the kinematic term and the KKT
/// reduction together give the free body's frequencies unchanged — 0 (four times), λ and ω₀
/// (three times), as in `spinning_free_body_by_hand` — and the cart adds no state.
#[test]
fn spinning_free_body_beside_a_driven_slide() {
    let w0 = 10.0_f64;
    let text = format!(
        r#"
        model Spin {{
            gravity = [0, 0, 0] m/s^2
            body rotor: rigid {{ mass = 10 kg, inertia = [1, 1.5, 2] kg*m^2 }}
            joint fly: free(ground, rotor) {{ rate = [0, 0, {w0}] rad/s }}
            body cart: rigid {{ mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }}
            joint track: prismatic(ground, cart, axis = x) {{ speed = 1 m/s }}
            output spin = angular_velocity(rotor).z
        }}
        linearize spinning on Spin {{ about = given }}"#
    );
    let r = linear(&text, 0);
    assert_eq!(r.states.len(), 12, "the rotor's six increments and their rates");
    assert_spinning_body_frequencies(&r, w0);
}

/// Runway elevation under a tire as an input (seed 001's excitation): a quarter car on a
/// compliant tire, linearized about its static equilibrium on the runway. Only the tire
/// force k_t (r − y_wheel) depends on the rise r; it acts on both coordinates (heave q₁ moves
/// the wheel too, strut q₂ relative), so the input forces are F = [k_t, k_t] and with
/// M = [[m_s + m_u, m_u], [m_u, m_u]] the B column is [0, 0, 0, k_t/m_u]. K gains the tire's
/// k_t in every entry. The output `ys` (sprung height) has static gain −C A⁻¹ B = 1: raising
/// the runway raises the car. Exact to round-off.
#[test]
fn runway_elevation_input_by_hand() {
    let (ms, mu, ks, kt) = (400.0, 40.0, 2.0e4, 2.0e5);
    let text = format!(
        r#"
        model QuarterCar {{
            space = planar
            gravity = [0, -9.81] m/s^2
            body sprung: rigid {{ mass = {ms} kg, inertia = 1 kg*m^2, at = [0, 0.8] m }}
            body wheel: rigid {{ mass = {mu} kg, inertia = 1 kg*m^2, at = [0, 0.3] m }}
            joint heave: prismatic(ground, sprung, axis = y)
            joint strut: prismatic(sprung, wheel, axis = y) {{ spring = {ks} N/m, damper = 1500 N*s/m }}
            runway road {{ }}
            contact tire: wheel(wheel, road) {{ radius = 0.3 m, stiffness = {kt} N/m }}
            input rise = elevation(tire)
            output ys = position(sprung).y
        }}
        linearize ride on QuarterCar {{ }}"#
    );
    let r = linear(&text, 0);
    assert_eq!((r.inputs[0].name.as_str(), r.inputs[0].unit.as_str()), ("rise", "m"));
    for i in 0..2 {
        assert!((r.input_forces[i][0] - kt).abs() < 1e-9 * kt, "F {:?}", r.input_forces);
    }
    let want_b = [0.0, 0.0, 0.0, kt / mu];
    for i in 0..4 {
        assert!((r.b[i][0] - want_b[i]).abs() < 1e-12 * kt / mu, "B {:?}", r.b);
    }
    let kk = [[kt, kt], [kt, kt + ks]];
    for i in 0..2 {
        for j in 0..2 {
            assert!((r.stiffness[i][j] - kk[i][j]).abs() < 1e-9 * kt, "K {:?}", r.stiffness);
        }
    }
    // Static gain −C A⁻¹ B: solve A x = B (4×4, Gaussian elimination), gain = −C x.
    let n = 4;
    let mut a: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let mut row = r.a[i].clone();
            row.push(r.b[i][0]);
            row
        })
        .collect();
    for k in 0..n {
        let p = (k..n).max_by(|&x, &y| a[x][k].abs().total_cmp(&a[y][k].abs())).unwrap();
        a.swap(k, p);
        for i in k + 1..n {
            let f = a[i][k] / a[k][k];
            for j in k..=n {
                a[i][j] -= f * a[k][j];
            }
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        x[i] = (a[i][n] - (i + 1..n).map(|j| a[i][j] * x[j]).sum::<f64>()) / a[i][i];
    }
    let gain = -(0..n).map(|j| r.c[0][j] * x[j]).sum::<f64>();
    assert!((gain - 1.0).abs() < 1e-9, "static gain {gain}");
}

/// A closed loop linearized while it moves (the constraints' curvature in the linear model): a
/// pendulum b (angle θ about the origin) whose tip carries a pin into a block d that slides
/// vertically in a carriage c sliding horizontally (a Scotch yoke). With θ independent,
/// T = ½ J(θ) θ̇², J = I_b + (m_b + m_d) L² + m_c L² cos²θ, V = −(m_b + m_d) g L cos θ, so
/// θ̈ = f(θ, θ̇) = [m_c L² cos θ sin θ θ̇² − (m_b + m_d) g L sin θ] / J(θ) by Lagrange's
/// equations. At a point of the swing A₂₁ = ∂f/∂θ (central difference of the closed form,
/// step 1e-5: error ~1e-10) and A₂₂ = ∂f/∂θ̇ = 2 m_c L² cos θ sin θ θ̇ / J, against the
/// linearization through the loop's KKT system (tolerance 1e-7 relative), at the operating
/// point the report gives. The energy integral checks that point is on the trajectory (to the
/// integration's 1e-5: rtol 1e-8 with projections onto the loop).
#[test]
fn moving_closed_loop_by_lagrange() {
    let (mb, ib, mc, md, l, g) = (1.0_f64, 0.02_f64, 2.0_f64, 0.5_f64, 0.5_f64, 9.81_f64);
    let text = format!(
        r#"
        model Yoke {{
            space = planar
            gravity = [0, -9.81] m/s^2
            body b: rigid {{ mass = {mb} kg, inertia = {ib} kg*m^2, at = [0, -{l}] m }}
            body c: rigid {{ mass = {mc} kg, inertia = 0.01 kg*m^2, at = [0, -{l}] m }}
            body d: rigid {{ mass = {md} kg, inertia = 0.01 kg*m^2, at = [0, -{l}] m }}
            joint pivot: revolute(ground, b, at = [0, 0] m) {{ initial = 60 deg }}
            joint slide: prismatic(ground, c, axis = x)
            joint slot: prismatic(c, d, axis = y)
            joint pin: revolute(d, b, at = [0, -{l}] m)
            output theta = coordinate(pivot)
        }}
        linearize swinging on Yoke {{ about = trajectory, time = 0.25 s }}"#
    );
    let r = linear(&text, 0);
    assert_eq!(r.states.len(), 2, "θ is the independent coordinate: {:?}", r.states.iter().map(|s| &s.name).collect::<Vec<_>>());
    assert_eq!(r.states[0].name, "pivot");
    let theta = r.operating_point.iter().find(|(n, _)| n == "pivot").unwrap().1;
    let rate = r.operating_point.iter().find(|(n, _)| n == "pivot.rate").unwrap().1;
    let j = |th: f64| ib + (mb + md) * l * l + mc * l * l * th.cos().powi(2);
    let e = 0.5 * j(theta) * rate * rate - (mb + md) * g * l * theta.cos();
    let e0 = -(mb + md) * g * l * (60f64).to_radians().cos();
    assert!((e - e0).abs() < 1e-5 * e0.abs(), "energy {e} vs {e0}");
    assert!(rate.abs() > 0.5, "the loop moves: θ̇ = {rate}");
    let f = |th: f64, w: f64| (mc * l * l * th.cos() * th.sin() * w * w - (mb + md) * g * l * th.sin()) / j(th);
    let h = 1e-5;
    let a21 = (f(theta + h, rate) - f(theta - h, rate)) / (2.0 * h);
    let a22 = 2.0 * mc * l * l * theta.cos() * theta.sin() * rate / j(theta);
    assert_eq!((r.a[0][0], r.a[0][1]), (0.0, 1.0));
    assert!((r.a[1][0] - a21).abs() < 1e-7 * a21.abs(), "A₂₁ {} vs {a21}", r.a[1][0]);
    assert!((r.a[1][1] - a22).abs() < 1e-7 * a22.abs().max(1e-3), "A₂₂ {} vs {a22}", r.a[1][1]);
}

/// A moving closed loop through a free joint (child-axes speeds: the kinematic term of its
/// increments together with the loop's curvature): link a on a revolute to the ground, link b
/// flying free and pinned to a at a's centre of mass — a double pendulum. In the absolute
/// angles φ₁ (a) and φ₂ (b), with c the pin's offset from the pivot and d b's centre of mass
/// from the pin (both turned by their link's angle), Lagrange's equations are
/// [I₁ + (m₁ + m₂)|c|², m₂ c·d; m₂ c·d, I₂ + m₂|d|²] φ̈ = [m₂ (c × d) φ̇₂²; −m₂ (c × d) φ̇₁²]
/// − g [(m₁ + m₂) c_x; m₂ d_x] (c × d the scalar cross product; with c, d hanging from the
/// vertical at θ₁, θ₂ the first row is the classic m₂ l₁ l₂ θ̇₂² sin(θ₁ − θ₂) term). A₂₁ and
/// A₂₂ by central differences of that closed form (step 1e-5) against the linearization
/// (1e-7 relative).
#[test]
fn moving_loop_with_a_free_joint_by_lagrange() {
    let (m1, i1, m2, i2, g) = (1.0_f64, 0.05_f64, 1.5_f64, 0.08_f64, 9.81_f64);
    let text = r#"
        model Loop {
            space = planar
            gravity = [0, -9.81] m/s^2
            body a: rigid { mass = 1 kg, inertia = 0.05 kg*m^2, at = [0.7, -0.7] m }
            joint j1: revolute(ground, a, at = [0, 0] m)
            body b: rigid { mass = 1.5 kg, inertia = 0.08 kg*m^2, at = [1.6, -1.2] m }
            joint fly: free(ground, b)
            joint pin: revolute(a, b, at = [0.7, -0.7] m)
            output swing = coordinate(j1)
        }
        linearize swinging on Loop { about = trajectory, time = 0.4 s }"#;
    let r = linear(text, 0);
    let names: Vec<&str> = r.states.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names.len(), 4, "{names:?}");
    let op = |n: &str| r.operating_point.iter().find(|(k, _)| k == n).unwrap_or_else(|| panic!("{n} in {:?}", r.operating_point)).1;
    // The independent coordinates: j1's angle and the free joint's angle (its slides depend).
    assert_eq!(names, ["j1", "fly", "j1.rate", "fly.rate"]);
    let (p1, p2) = (op("j1"), op("fly.angle"));
    let (w1, w2) = (op("j1.rate"), op("fly.rate"));
    let (c0, d0) = ([0.7_f64, -0.7_f64], [0.9_f64, -0.5_f64]);
    let rot = |v: [f64; 2], a: f64| [a.cos() * v[0] - a.sin() * v[1], a.sin() * v[0] + a.cos() * v[1]];
    let f = |p1: f64, p2: f64, w1: f64, w2: f64| {
        let (c, d) = (rot(c0, p1), rot(d0, p2));
        let cd = c[0] * d[0] + c[1] * d[1];
        let cx = c[0] * d[1] - c[1] * d[0];
        let m11 = i1 + (m1 + m2) * (c0[0] * c0[0] + c0[1] * c0[1]);
        let m22 = i2 + m2 * (d0[0] * d0[0] + d0[1] * d0[1]);
        let m12 = m2 * cd;
        let r1 = m2 * cx * w2 * w2 - g * (m1 + m2) * c[0];
        let r2 = -m2 * cx * w1 * w1 - g * m2 * d[0];
        let det = m11 * m22 - m12 * m12;
        [(m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det]
    };
    let h = 1e-5;
    let x = [p1, p2, w1, w2];
    for col in 0..4 {
        let (mut xp, mut xm) = (x, x);
        xp[col] += h;
        xm[col] -= h;
        let (fp, fm) = (f(xp[0], xp[1], xp[2], xp[3]), f(xm[0], xm[1], xm[2], xm[3]));
        for row in 0..2 {
            let want = (fp[row] - fm[row]) / (2.0 * h);
            let got = r.a[2 + row][col];
            assert!((got - want).abs() < 1e-7 * want.abs().max(1.0), "A[{}][{col}] = {got} vs {want}", 2 + row);
        }
    }
    // The top block row: the angles' rates are the speeds.
    for i in 0..2 {
        for j in 0..4 {
            assert!((r.a[i][j] - if j == i + 2 { 1.0 } else { 0.0 }).abs() < 1e-12, "A[{i}][{j}] = {}", r.a[i][j]);
        }
    }
}

/// A slide with a free mass and a second mass on a spring behind it: the pair can translate
/// freely (a rigid-body mode, λ = 0 twice) and vibrates at ω² = k (m₁ + m₂)/(m₁ m₂). The
/// rigid mode is reported as rigid — frequency 0, no damping ratio, not ζ = −1 from a
/// round-off λ ≈ +1e-9 — and exactly one is (one unrestrained motion).
#[test]
fn rigid_body_modes_are_reported_as_rigid() {
    let (m1, m2, k): (f64, f64, f64) = (2.0, 3.0, 600.0);
    let r = linear(
        &format!(
            r#"
            model Pair {{
                gravity = [0, 0, 0] m/s^2
                body a: rigid {{ mass = {m1} kg, inertia = [1, 1, 1] kg*m^2 }}
                body b: rigid {{ mass = {m2} kg, inertia = [1, 1, 1] kg*m^2 }}
                joint s1: prismatic(ground, a, axis = x)
                joint s2: prismatic(a, b, axis = x) {{ spring = {k} N/m }}
            }}
            linearize about_rest on Pair {{ }}"#
        ),
        0,
    );
    let rigid: Vec<_> = r.modes.iter().filter(|m| m.rigid).collect();
    assert_eq!(rigid.len(), 1, "{:?}", r.modes);
    assert_eq!(rigid[0].natural_frequency_hz, 0.0);
    assert_eq!(rigid[0].damping_ratio, None);
    let w = (k * (m1 + m2) / (m1 * m2)).sqrt();
    let elastic: Vec<_> = r.modes.iter().filter(|m| !m.rigid).collect();
    assert_eq!(elastic.len(), 1);
    assert!((elastic[0].natural_frequency_hz * 2.0 * std::f64::consts::PI - w).abs() < 1e-9 * w);
    assert_eq!(elastic[0].damping_ratio, Some(0.0));
    let text = mbdc::post::linear::table(&r);
    assert!(text.contains("rigid"), "{text}");
    assert!(!text.contains("-1.00000"), "{text}");
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["modes"][0]["rigid"], serde_json::Value::Bool(true));
    assert!(json["modes"][0]["damping_ratio"].is_null());
}

/// The rotating cantilever of `rotating_cantilever_by_linearization_matches_wright` under
/// gravity along the spin axis (flap), its hub driven at 30 rpm (λ = π: √(EI/mL⁴) = 1 rad/s).
/// `equilibrium` and `start = equilibrium` must find the steady state in the rotating frame —
/// the relative equilibrium whose linearization `linearize` (`about = equilibrium`) reports
/// and that test validates against Wright et al. (1982) — not the sag at rest: centrifugal
/// stiffening makes the flap deflection smaller than the static q L⁴/(8 EI) = 1.226 m (the
/// non-rotating check, within 1 % for 4 modes), and the same coordinates as linearize's.
/// A simulation started there stays there: the tip moves less than 1e-6 m over 2 s (it swung
/// ±0.21 m about the wrong start).
#[test]
fn equilibrium_of_a_driven_rotor_is_its_steady_state() {
    let model = |rpm: f64| {
        format!(
            r#"
            model Rotor {{
                gravity = [0, 0, -9.81] m/s^2
                const s = section(EA = 1e13 N, EIy = 1e8 N*m^2, EIz = 1e9 N*m^2, GJ = 1e5 N*m^2, mass = 100 kg/m)
                body blade: flexible {{
                    mesh = beam3d(from = [0, 0, 0] m, to = [31.623, 0, 0] m, elements = 20, section = s)
                    modes = component(4, clamped = node(0))
                    damping = 0
                    point tip = node(20)
                }}
                joint hub: revolute(ground, blade, axis = z) {{ driven = {rpm} rpm * t }}
                output w = position(blade.tip, relative_to = blade).z
            }}
            equilibrium rest on Rotor {{ }}
            linearize spinning on Rotor {{ about = equilibrium }}
            simulate hold on Rotor {{ duration = 2 s, start = equilibrium, record every 10 ms }}"#
        )
    };
    let eq_of = |rpm: f64| {
        let s = common::compile_text(&model(rpm));
        let eq = mbdc::analysis::equilibrium(&s, 0).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)));
        (s, eq)
    };
    let out = |eq: &mbdc::post::EquilibriumReport, n: &str| eq.outputs.iter().find(|o| o.name == n).unwrap().value;
    let (_, rest) = eq_of(0.0);
    let sag = out(&rest, "w");
    let static_sag = -100.0 * 9.81 * 31.623f64.powi(4) / (8.0 * 1e8);
    assert!((sag - static_sag).abs() < 1e-2 * static_sag.abs(), "at rest {sag} vs {static_sag}");
    let (s, spin) = eq_of(30.0);
    let w = out(&spin, "w");
    assert!(w.abs() < 0.9 * sag.abs(), "centrifugal stiffening: {w} at 30 rpm vs {sag} at rest");
    let lin = mbdc::analysis::linearize(&s, 1).unwrap();
    for c in &spin.coordinates {
        if c.name == "hub" {
            continue;
        }
        let l = lin.operating_point.iter().find(|(n, _)| *n == c.name).unwrap().1;
        assert!((c.value - l).abs() <= 1e-9 * (1.0 + l.abs()), "{}: equilibrium {} vs linearize {l}", c.name, c.value);
    }
    let (tr, _) = mbdc::analysis::simulate(&s, 2, mbdc::backend::Backend::Interp).unwrap();
    assert!(tr.error.is_none());
    let tip = common::col(&tr, "w");
    let swing = tip.iter().map(|v| (v - w).abs()).fold(0.0, f64::max);
    assert!(swing < 1e-6, "the run stays at the steady state: {swing} m");
}

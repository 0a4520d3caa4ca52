//! The output measures of orientation, angular acceleration, specific force, energy by body,
//! height above a runway and reactions in body axes, against closed forms.

// Index loops follow the matrices' indices.
#![allow(clippy::needless_range_loop)]

use super::common::{col, compile_text, run_session};
use mbdc::backend::Backend;

/// Standard gravity \[m/s²\], the unit of a load factor (3rd CGPM, 1901).
const G0: f64 = 9.80665;

fn run(text: &str) -> mbdc::solve::Trajectory {
    run_session(&compile_text(text), Backend::Interp)
}

fn worst(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// A pendulum bob (2 kg) hanging at rest below its pivot, its body frame turned 30° about z
/// from the world's: its acceleration is zero, so an accelerometer on it reads a − g = +g0
/// up, which in its own axes is g0 (sin 30°, cos 30°) = Rᵀ (0, g0); the load factor in world
/// axes is (0, 1). The reaction of the pivot on the bob balances the weight: (0, m g0) in
/// world axes, m g0 (sin 30°, cos 30°) in the bob's. At rest these are exact (1e-12: the
/// round-off of the rotation).
#[test]
fn accelerometer_and_reaction_of_a_body_at_rest() {
    let tr = run(&format!(
        "model Hang {{
            space = planar
            gravity = [0, -{G0}] m/s^2
            body bob: rigid {{ mass = 2 kg, inertia = 0.01 kg*m^2, at = [0, -1] m, orientation = rotate_z(30 deg) }}
            joint pivot: revolute(ground, bob, at = [0, 0] m)
            output f_body = specific_force(bob.com)
            output n_world = load_factor(bob.com, frame = ground)
            output r_world = reaction(pivot)
            output r_body = reaction(pivot, frame = bob)
        }}
        simulate s on Hang {{ duration = 0.5 s, record every 0.1 s }}"
    ));
    let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
    let w = 2.0 * G0;
    for (name, want) in [
        ("f_body.x", G0 * s),
        ("f_body.y", G0 * c),
        ("n_world.x", 0.0),
        ("n_world.y", 1.0),
        ("r_world.x", 0.0),
        ("r_world.y", w),
        ("r_body.x", w * s),
        ("r_body.y", w * c),
    ] {
        let v = col(&tr, name);
        let e = v.iter().map(|x| (x - want).abs()).fold(0.0, f64::max);
        assert!(e < 1e-12 * want.abs().max(1.0), "{name}: {v:?} vs {want}");
    }
}

/// A free body in space falling from rest (and a spinning one) reads no specific force
/// anywhere on it: a = g at the centre of mass, and off the centre the spin's centripetal
/// term is what the accelerometer reads. Here at the centre of mass: 0 to round-off (1e-12
/// of g).
#[test]
fn accelerometer_in_free_fall_reads_zero() {
    let tr = run(&format!(
        "model Drop {{
            gravity = [0, 0, -{G0}] m/s^2
            body b: rigid {{ mass = 3 kg, inertia = [0.1, 0.2, 0.3] kg*m^2 }}
            joint j: free(ground, b)
            output f = specific_force(b.com)
            output n = load_factor(b.com)
        }}
        simulate s on Drop {{ duration = 1 s, record every 0.1 s }}"
    ));
    for name in ["f.x", "f.y", "f.z"] {
        let v = col(&tr, name);
        assert!(v.iter().all(|x| x.abs() < 1e-12 * G0), "{name}: {v:?}");
    }
    assert!(col(&tr, "n.z").iter().all(|x| x.abs() < 1e-12), "load factor in free fall");
}

/// Three revolute joints in series about the axes of an intrinsic sequence (i, j, k), at the
/// angles (α, β, γ), turn the last body by R = Rᵢ(α) Rⱼ(β) Rₖ(γ) (each joint's axis is fixed
/// in the body before it). `euler_angles(last, seq)` returns (α, β, γ) to round-off (1e-12
/// rad) for all six Tait–Bryan sequences; `rotation_matrix` is that product and `quaternion`
/// the product of the three half-angle quaternions (scalar first, w > 0 here).
#[test]
fn euler_angles_quaternion_and_matrix_of_a_known_rotation() {
    let angles = [0.7_f64, -0.4, 2.1];
    for seq in ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"] {
        let ax: Vec<usize> = seq.bytes().map(|b| (b - b'x') as usize).collect();
        let text = chain(seq, angles);
        let tr = run(&text);
        for (k, c) in ["x", "y", "z"].iter().enumerate() {
            let v = col(&tr, &format!("e.{c}"))[0];
            assert!((v - angles[k]).abs() < 1e-12, "{seq}: angle {k} is {v}, not {}", angles[k]);
        }
        let r = (0..3).fold(identity(), |r, k| matmul(&r, &rot(ax[k], angles[k])));
        for i in 0..3 {
            for j in 0..3 {
                let v = col(&tr, &format!("r.{}{}", i + 1, j + 1))[0];
                assert!((v - r[i][j]).abs() < 1e-12, "{seq}: R{i}{j} = {v} vs {}", r[i][j]);
            }
        }
        let mut q = [1.0, 0.0, 0.0, 0.0];
        for k in 0..3 {
            let mut h = [(angles[k] / 2.0).cos(), 0.0, 0.0, 0.0];
            h[1 + ax[k]] = (angles[k] / 2.0).sin();
            q = qmul(q, h);
        }
        if q[0] < 0.0 {
            q = q.map(|x| -x);
        }
        for (k, c) in ["w", "x", "y", "z"].iter().enumerate() {
            let v = col(&tr, &format!("q.{c}"))[0];
            assert!((v - q[k]).abs() < 1e-12, "{seq}: q.{c} = {v} vs {}", q[k]);
        }
    }
}

/// At gimbal lock (β = 90° in "zyx") the first and third angles are not separately defined:
/// the third is reported as 0 and the first carries the turn, and the angles rebuild the
/// rotation (to 1e-9: the middle angle's cosine is below the lock limit, 1e-10).
#[test]
fn euler_angles_at_gimbal_lock_rebuild_the_rotation() {
    let angles = [0.3_f64, std::f64::consts::FRAC_PI_2, 0.5];
    let tr = run(&chain("zyx", angles));
    let e: Vec<f64> = ["x", "y", "z"].iter().map(|c| col(&tr, &format!("e.{c}"))[0]).collect();
    assert_eq!(e[2], 0.0, "the third angle at gimbal lock");
    let want = (0..3).fold(identity(), |r, k| matmul(&r, &rot(2 - k, angles[k])));
    let got = (0..3).fold(identity(), |r, k| matmul(&r, &rot(2 - k, e[k])));
    for i in 0..3 {
        for j in 0..3 {
            assert!((want[i][j] - got[i][j]).abs() < 1e-9, "{e:?}: {got:?} vs {want:?}");
        }
    }
}

/// A model turning a small body by the sequence `seq` at `angles` (no gravity, at rest).
fn chain(seq: &str, angles: [f64; 3]) -> String {
    let axes: Vec<char> = seq.chars().collect();
    format!(
        "model Chain {{
            gravity = [0, 0, -9.81] m/s^2
            body a: rigid {{ mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }}
            body b: rigid {{ mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }}
            body c: rigid {{ mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }}
            joint j1: revolute(ground, a, axis = {}) {{ driven = {} rad }}
            joint j2: revolute(a, b, axis = {}) {{ driven = {} rad }}
            joint j3: revolute(b, c, axis = {}) {{ driven = {} rad }}
            output e = euler_angles(c, \"{seq}\")
            output r = rotation_matrix(c)
            output q = quaternion(c)
        }}
        simulate s on Chain {{ duration = 0.1 s, record every 0.1 s }}",
        axes[0], angles[0], axes[1], angles[1], axes[2], angles[2]
    )
}

fn identity() -> [[f64; 3]; 3] {
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
}

/// The rotation by `a` about axis `k` (0: x, 1: y, 2: z).
fn rot(k: usize, a: f64) -> [[f64; 3]; 3] {
    let (s, c) = a.sin_cos();
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let mut r = identity();
    r[i][i] = c;
    r[j][j] = c;
    r[i][j] = -s;
    r[j][i] = s;
    r
}

fn matmul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn qmul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// A revolute driven with θ(t) = A sin ωt (A = 0.5 rad, ω = 3 rad/s) turns its body with
/// angular acceleration θ̈ = −A ω² sin ωt about the axis: planar (the scalar z) and in space
/// about the unit axis (0, 0.6, 0.8). The drive is a constraint at the acceleration level,
/// so θ̈ is exact on the solution; the state follows the drive to the integrator's
/// tolerance (rtol 1e-10), hence 1e-8 rad/s² of Aω² = 4.5 rad/s².
#[test]
fn angular_acceleration_of_a_driven_joint() {
    let (a, w) = (0.5, 3.0);
    let planar = run("model P {
            space = planar
            gravity = [0, -9.81] m/s^2
            body b: rigid { mass = 1 kg, inertia = 0.1 kg*m^2, com = [0.5, 0] m }
            joint j: revolute(ground, b) { driven = 0.5 rad * sin(3 rad/s * t) }
            output alpha = angular_acceleration(b)
            output alpha_self = angular_acceleration(b, frame = b)
        }
        simulate s on P { duration = 2 s, solver = dop853(rtol = 1e-10, atol = 1e-12), record every 0.05 s }");
    let t = planar.times.clone();
    let want: Vec<f64> = t.iter().map(|t| -a * w * w * (w * t).sin()).collect();
    assert!(worst(&col(&planar, "alpha"), &want) < 1e-8, "planar");
    assert!(worst(&col(&planar, "alpha_self"), &want) < 1e-8, "planar, body axes");
    let spatial = run("model S {
            gravity = [0, 0, -9.81] m/s^2
            body b: rigid { mass = 1 kg, inertia = [0.1, 0.2, 0.3] kg*m^2, com = [0.5, 0, 0] m }
            joint j: revolute(ground, b, axis = [0, 0.6, 0.8]) { driven = 0.5 rad * sin(3 rad/s * t) }
            output alpha = angular_acceleration(b)
        }
        simulate s on S { duration = 2 s, solver = dop853(rtol = 1e-10, atol = 1e-12), record every 0.05 s }");
    for (c, k) in [("x", 0.0), ("y", 0.6), ("z", 0.8)] {
        let want: Vec<f64> = t.iter().map(|t| -k * a * w * w * (w * t).sin()).collect();
        assert!(worst(&col(&spatial, &format!("alpha.{c}")), &want) < 1e-8, "spatial {c}");
    }
}

const DOUBLE_PENDULUM: &str = "model Dp {
    space = planar
    gravity = [0, -9.81] m/s^2
    body a: rigid { mass = 1 kg, inertia = 0.1 kg*m^2, com = [0, -1] m }
    body b: rigid { mass = 2 kg, inertia = 0.2 kg*m^2, at = [0, -1] m, com = [0, -1] m }
    joint p1: revolute(ground, a) { initial = 30 deg, rate = 12 rad/s }
    joint p2: revolute(a, b, at = [0, -1] m) { initial = 40 deg }
    output th2 = planar_angle(b)
    output th1 = coordinate(p1)
    output q2 = coordinate(p2)
    output rel = planar_angle(b, relative_to = a)
    output ka = kinetic_energy(a)
    output kb = kinetic_energy(b)
    output k = kinetic_energy()
    output va = potential_energy(a)
    output vb = potential_energy(b)
    output v = potential_energy()
}
simulate s on Dp { duration = 3 s, solver = dop853(rtol = 1e-10, atol = 1e-12), record every 0.01 s }";

/// The absolute angle of the second link of a double pendulum is θ₁ + θ₂ (both bodies start
/// unrotated), the relative one θ₂, at every sample to round-off — and not wrapped: thrown at
/// 12 rad/s the pendulum goes over the top, and the angle passes 2π.
#[test]
fn planar_angle_of_a_double_pendulum_is_the_sum() {
    let tr = run(DOUBLE_PENDULUM);
    let (th1, q2, th2) = (col(&tr, "th1"), col(&tr, "q2"), col(&tr, "th2"));
    let sum: Vec<f64> = th1.iter().zip(&q2).map(|(a, b)| a + b).collect();
    assert!(worst(&th2, &sum) < 1e-12, "θ₁ + θ₂");
    assert!(worst(&col(&tr, "rel"), &q2) < 1e-12, "relative to the first link");
    assert!(th2.iter().any(|x| x.abs() > std::f64::consts::TAU), "the angle is not wrapped: {:?}", th2.last());
}

/// The energies of the two links add up to the model's totals (no springs): the kinetic
/// energy ½ m v_c² + ½ I ω² and the potential −m g·c of each body, to round-off (1e-12 of
/// the totals' scale, ~100 J).
#[test]
fn energy_by_body_sums_to_the_total() {
    let tr = run(DOUBLE_PENDULUM);
    let k: Vec<f64> = col(&tr, "ka").iter().zip(col(&tr, "kb")).map(|(a, b)| a + b).collect();
    let v: Vec<f64> = col(&tr, "va").iter().zip(col(&tr, "vb")).map(|(a, b)| a + b).collect();
    assert!(worst(&k, &col(&tr, "k")) < 1e-10, "kinetic");
    assert!(worst(&v, &col(&tr, "v")) < 1e-10, "potential");
    assert!(col(&tr, "ka").iter().all(|x| *x >= 0.0) && col(&tr, "ka").iter().any(|x| *x > 1.0));
}

/// A body slides along x at 2 m/s (from x = 1 m) at y = 3 m over a runway with a linear ramp
/// (rising 1 m over 10 m from station 0) that moves under it at 5 m/s: the station under the
/// point is s = 5 t + x = 1 + 7 t, the surface there 0.1 s, so the height is 3 − 0.1 (1 + 7 t)
/// and its rate −0.7 m/s, to round-off.
#[test]
fn height_above_a_runway_profile() {
    let tr = run("model Slide {
            space = planar
            gravity = [0, -9.81] m/s^2
            body b: rigid { mass = 1 kg, inertia = 0.1 kg*m^2, at = [1, 3] m }
            joint slide: prismatic(ground, b, axis = x) { rate = 2 m/s }
            runway r { features = [ramp(0 m, 10 m, 1 m)], speed = 5 m/s }
            output h = runway_height(b, r)
            output hd = runway_height_rate(b, r)
        }
        simulate s on Slide { duration = 1 s, record every 0.1 s }");
    let t = tr.times.clone();
    let want: Vec<f64> = t.iter().map(|t| 3.0 - 0.1 * (1.0 + 7.0 * t)).collect();
    assert!(worst(&col(&tr, "h"), &want) < 1e-12, "{:?}", col(&tr, "h"));
    assert!(col(&tr, "hd").iter().all(|v| (v + 0.7).abs() < 1e-12), "{:?}", col(&tr, "hd"));
}

/// The new measures are rows of C in a linear model like the others. A pendulum (point bob
/// of 1 kg at L = 2 m) about hanging: θ̈ = −(g/L) θ, so the angle's row is [1, 0], the
/// angular acceleration's [−g/L, 0], the accelerometer's along world x (L θ̈) [−g, 0], the
/// first Euler angle's [1, 0] and the quaternion's z component (sin θ/2) [½, 0] (exact
/// Jacobians, 1e-12).
#[test]
fn new_measures_linearize() {
    let text = r#"
        model Pend {
            space = planar
            gravity = [0, -9.81] m/s^2
            body bob: rigid { mass = 1 kg, at = [0, -2 m] }
            joint pivot: revolute(ground, bob, at = [0, 0] m) { initial = 0.1 rad }
            output theta = planar_angle(bob)
            output alpha = angular_acceleration(bob)
            output f = specific_force(bob, frame = ground)
            output e = euler_angles(bob, "zyx")
            output q = quaternion(bob)
        }
        linearize hanging on Pend { }"#;
    let s = compile_text(text);
    let r = mbdc::analysis::linearize(&s, 0).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)));
    let row = |name: &str| r.outputs.iter().position(|o| o.name == name).unwrap_or_else(|| panic!("no output {name}"));
    for (name, want) in [("theta", 1.0), ("alpha", -9.81 / 2.0), ("f.x", -9.81), ("e.x", 1.0), ("q.z", 0.5)] {
        let c = &r.c[row(name)];
        assert!((c[0] - want).abs() < 1e-12 && c[1].abs() < 1e-12, "{name}: C row {c:?}, want [{want}, 0]");
    }
}

//! Joint kinds, spring-dampers and measurements against closed-form solutions.

use super::common::{col, compile_text, run_session};
use mbdc::backend::Backend;

fn run_text(src: &str) -> mbdc::solve::Trajectory {
    let s = compile_text(src);
    run_session(&s, Backend::Interp)
}

fn max_err(a: &[f64], b: impl Fn(usize) -> f64) -> f64 {
    a.iter().enumerate().map(|(i, v)| (v - b(i)).abs()).fold(0.0, f64::max)
}

/// Mass on a prismatic joint with a joint spring (undamped): x(t) = x0 cos ωt, ω = √(k/m),
/// and the acceleration output ẍ = −ω² x. Validates prismatic kinematics, joint springs and
/// acceleration outputs (which need u̇). Exact solution; rtol 1e-11 ⇒ errors ≪ 1e-8.
#[test]
fn prismatic_joint_spring_oscillates_harmonically() {
    let tr = run_text(
        "model Osc {
            space = planar
            body cart: rigid { mass = 2 kg }
            joint slide: prismatic(ground, cart, axis = [1, 0]) {
                initial = 0.1 m
                spring = 800 N/m
            }
            output x = coordinate(slide)
            output a = acceleration(cart).x
            output f = slide.spring.force
        }
        simulate run on Osc { duration = 2 s, rtol = 1e-11, atol = 1e-13, record every 5 ms }",
    );
    let w = (800.0f64 / 2.0).sqrt();
    let x = col(&tr, "x");
    let e = max_err(&x, |i| 0.1 * (w * tr.times[i]).cos());
    assert!(e < 1e-8, "position error {e:e}");
    let a = col(&tr, "a");
    let e = max_err(&a, |i| -w * w * 0.1 * (w * tr.times[i]).cos());
    assert!(e < 1e-6 * w * w * 0.1, "acceleration error {e:e}");
    let f = col(&tr, "f");
    let e = max_err(&f, |i| 800.0 * x[i]);
    assert!(e < 1e-9, "spring force is k x: {e:e}");
}

/// Mass hanging from a ground point on a damped point-to-point spring, moving vertically on a
/// prismatic joint: y(t) about the static deflection decays as e^{−ζωt} cos(ω_d t + φ)
/// (underdamped oscillator, any vibrations text). Validates point-to-point spring forces,
/// damping through ℓ̇, free length and gravity.
#[test]
fn damped_point_to_point_spring_matches_the_damped_oscillator() {
    let (m, k, c, g, l0) = (1.5f64, 600.0f64, 3.0f64, 9.81f64, 0.5f64);
    let src = format!(
        "model Hang {{
            space = planar
            gravity = [0, -{g}] m/s^2
            body bob: rigid {{ mass = {m} kg, at = [0, -1] m }}
            joint guide: prismatic(ground, bob, axis = [0, 1])
            spring_damper s(ground @ [0, 0] m, bob) {{ k = {k} N/m, c = {c} N*s/m, length = {l0} m }}
            output y = position(bob).y
            output len = s.length
        }}
        simulate run on Hang {{ duration = 3 s, rtol = 1e-11, atol = 1e-13, record every 5 ms }}"
    );
    let tr = run_text(&src);
    // Below the anchor the spring length is −y; equilibrium: k(ℓ − ℓ0) = m g.
    let y_eq = -(l0 + m * g / k);
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let a0 = -1.0 - y_eq; // released at rest at y = −1
    let exact = |t: f64| y_eq + a0 * (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin());
    let y = col(&tr, "y");
    let e = max_err(&y, |i| exact(tr.times[i]));
    assert!(e < 1e-8, "error {e:e}");
    let len = col(&tr, "len");
    assert!(max_err(&len, |i| -y[i]) < 1e-12);
}

/// A compound pendulum built from two bodies welded by a fixed joint swings like the single
/// rigid body they form: T = 4 K(sin(θ0/2)) √(I_O / (m g d)) with I_O the moment of inertia about
/// the pivot and d the distance of the combined centre of mass (physical pendulum). Validates
/// fixed joints and the composite inertia.
#[test]
fn welded_bodies_swing_as_one_physical_pendulum() {
    let tr = run_text(
        "model Welded {
            space = planar
            gravity = [0, -9.81] m/s^2
            body rod: rigid { mass = 2 kg, inertia = 2 kg * (1 m)^2 / 12, com = [0, -0.5] m }
            body disc: rigid { mass = 1 kg, inertia = 0.02 kg*m^2, at = [0, -1] m }
            joint pivot: revolute(ground, rod) { initial = 120 deg }
            joint weld: fixed(rod, disc, at = [0, -1] m)
            output theta = coordinate(pivot)
        }
        simulate run on Welded { duration = 6 s, rtol = 1e-12, atol = 1e-12, record every 1 ms }",
    );
    let theta = col(&tr, "theta");
    let mut ups = Vec::new();
    for i in 1..theta.len() {
        if theta[i - 1] < 0.0 && theta[i] >= 0.0 {
            let f = -theta[i - 1] / (theta[i] - theta[i - 1]);
            ups.push(tr.times[i - 1] + f * (tr.times[i] - tr.times[i - 1]));
        }
    }
    let (m, io): (f64, f64) = (3.0, 2.0 / 12.0 + 2.0 * 0.25 + 0.02 + 1.0);
    let d = (2.0 * 0.5 + 1.0 * 1.0) / m;
    let k = (120f64.to_radians() / 2.0).sin();
    let (mut a, mut b) = (1.0f64, (1.0 - k * k).sqrt());
    for _ in 0..40 {
        let (an, bn) = ((a + b) / 2.0, (a * b).sqrt());
        a = an;
        b = bn;
    }
    let exact = 4.0 * std::f64::consts::PI / (2.0 * a) * (io / (m * 9.81 * d)).sqrt();
    assert!(ups.len() >= 2);
    let period = ups[1] - ups[0];
    assert!((period - exact).abs() < 1e-6 * exact, "period {period} vs {exact}");
}

/// A planar free body under gravity flies a parabola and keeps its spin (projectile motion).
#[test]
fn planar_free_body_flies_a_parabola() {
    let tr = run_text(
        "model Toss {
            space = planar
            gravity = [0, -9.81] m/s^2
            body stone: rigid { mass = 0.3 kg, inertia = 1e-3 kg*m^2, at = [1, 2] m }
            joint flight: free(ground, stone) { velocity = [3, 4] m/s, rate = 5 rad/s }
            output p = position(stone)
            output w = angular_velocity(stone)
        }
        simulate run on Toss { duration = 1 s, rtol = 1e-11, atol = 1e-12, record every 10 ms }",
    );
    let (x, y, w) = (col(&tr, "p.x"), col(&tr, "p.y"), col(&tr, "w"));
    assert!(max_err(&x, |i| 1.0 + 3.0 * tr.times[i]) < 1e-9);
    assert!(max_err(&y, |i| 2.0 + 4.0 * tr.times[i] - 0.5 * 9.81 * tr.times[i].powi(2)) < 1e-9);
    // The spin is exactly constant; the integrator (rtol 1e-8) leaves round-off-level drift.
    assert!(max_err(&w, |_| 5.0) < 1e-9);
}

/// Relative measurements: in a double pendulum the tip seen from the upper link's frame sits
/// at (l1 + l2 cos q2, l2 sin q2), and its velocity relative to that frame is the time
/// derivative of that, q̇2 l2 (−sin q2, cos q2) — pure kinematics, exact to round-off.
#[test]
fn positions_and_velocities_relative_to_a_body() {
    let tr = run_text(
        "model Two {
            space = planar
            gravity = [0, -9.81] m/s^2
            body upper: rigid { mass = 1 kg, inertia = 0.1 kg*m^2, com = [0.5, 0] m }
            body lower: rigid { mass = 1 kg, inertia = 0.1 kg*m^2, com = [0.4, 0] m, at = [1, 0] m, point tip = [0.8, 0] m }
            joint a: revolute(ground, upper) { initial = 30 deg }
            joint b: revolute(upper, lower) { initial = 45 deg, rate = 2 rad/s }
            output q2 = coordinate(b)
            output w2 = rate(b)
            output rel = position(lower.tip, relative_to = upper)
            output vrel = velocity(lower.tip, relative_to = upper)
        }
        simulate run on Two { duration = 2 s, record every 10 ms }",
    );
    let (q, w) = (col(&tr, "q2"), col(&tr, "w2"));
    let (rx, ry) = (col(&tr, "rel.x"), col(&tr, "rel.y"));
    let (vx, vy) = (col(&tr, "vrel.x"), col(&tr, "vrel.y"));
    assert!(max_err(&rx, |i| 1.0 + 0.8 * q[i].cos()) < 1e-13);
    assert!(max_err(&ry, |i| 0.8 * q[i].sin()) < 1e-13);
    assert!(max_err(&vx, |i| -0.8 * w[i] * q[i].sin()) < 1e-12);
    assert!(max_err(&vy, |i| 0.8 * w[i] * q[i].cos()) < 1e-12);
}

/// A spatial pendulum about a tilted axis with an offset centre of mass behaves like the planar
/// pendulum with gravity's component normal to the axis: θ̈ = −(m g⊥ d / I_O) sin θ. Here the
/// axis is x (horizontal), so g⊥ = g; compare with the same pendulum built planar.
#[test]
fn spatial_revolute_about_x_matches_the_planar_pendulum() {
    let spatial = run_text(
        "model S {
            gravity = [0, 0, -9.81] m/s^2
            body arm: rigid { mass = 2 kg, inertia = [0.05, 0.07, 0.03] kg*m^2, com = [0, 0.3, 0] m, at = [0, 0, 0] m }
            joint hinge: revolute(ground, arm, axis = x) { initial = 40 deg }
            output theta = coordinate(hinge)
        }
        simulate run on S { duration = 3 s, rtol = 1e-12, atol = 1e-12, record every 10 ms }",
    );
    // Planar equivalent: arm along -y from the pivot at the reference (θ measured from the
    // arm along +y of the spatial model, which lies horizontal there: rotate the picture).
    let planar = run_text(
        "model P {
            space = planar
            gravity = [9.81, 0] m/s^2
            body arm: rigid { mass = 2 kg, inertia = 0.05 kg*m^2, com = [0, 0.3] m }
            joint hinge: revolute(ground, arm, axis = z) { initial = 40 deg }
            output theta = coordinate(hinge)
        }
        simulate run on P { duration = 3 s, rtol = 1e-12, atol = 1e-12, record every 10 ms }",
    );
    // Spatial: rotating about +x by θ moves +y towards +z; gravity −z. Planar: rotating about
    // +z moves +y towards −x; gravity +x. Same equation θ̈ = −(m g d / I_O) cos θ.
    let (a, b) = (col(&spatial, "theta"), col(&planar, "theta"));
    let e = max_err(&a, |i| b[i]);
    assert!(e < 1e-9, "difference {e:e}");
    assert!(a.iter().cloned().fold(f64::MAX, f64::min) < 0.0, "it swings");
}

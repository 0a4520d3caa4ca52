//! Nonlinear joint loads: tabulated springs and stops.

use super::common::{col, compile_text, run_session};
use mbdc::backend::Backend;

fn slider(load: &str, analysis: &str) -> String {
    format!(
        "model Slider {{
            space = planar
            gravity = [0, -9.81] m/s^2
            body m: rigid {{ mass = 2 kg, inertia = 0.1 kg*m^2 }}
            joint slide: prismatic(ground, m, axis = [0, 1]) {{ {load} }}
            output height = coordinate(slide)
            output e = energy()
        }}
        {analysis}"
    )
}

/// A table that is a straight line through the origin is a linear spring: the tabulated
/// force 400 N/m · q reproduces the run with `spring = 400 N/m` to round-off (both evaluate
/// k q, once by interpolation).
#[test]
fn a_linear_table_is_a_linear_spring() {
    let run = "simulate bounce on Slider { duration = 2 s, solver = dop853(rtol = 1e-10, atol = 1e-12), record every 10 ms }";
    let s = compile_text(&slider("force = interpolate(coordinate(slide), [-1, 0, 1] m, [-400, 0, 400] N)", run));
    let a = run_session(&s, Backend::Interp);
    let s = compile_text(&slider("spring = 400 N/m", run));
    let l = run_session(&s, Backend::Interp);
    let (x, y) = (col(&a, "height"), col(&l, "height"));
    let worst = x.iter().zip(&y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "largest difference {worst} m");
}

/// A hardening spring given as a table (0 N at 0, 10 N at −1 cm, 30 N at −2 cm, 70 N at
/// −3 cm of compression) holds 2 kg (19.62 N) where the table reaches 19.62 N: on the segment
/// from (−1 cm, 10 N) to (−2 cm, 30 N), at q = −(1 + 9.62/20) cm = −1.481 cm. The equilibrium
/// analysis solves the piecewise-linear balance exactly (to 1e-12 m).
#[test]
fn a_tabulated_spring_holds_the_weight_where_the_table_says() {
    let r = {
        let s = compile_text(&slider(
            "force = interpolate(coordinate(slide), [-3, -2, -1, 0] cm, [-70, -30, -10, 0] N)",
            "equilibrium rest on Slider { initial slide = -0.5 cm }",
        ));
        mbdc::analysis::equilibrium(&s, 0).unwrap_or_else(|d| panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)))
    };
    let q = r.coordinates.iter().find(|c| c.name == "slide").unwrap().value;
    let expected = -(1.0 + (2.0 * 9.81 - 10.0) / 20.0) * 0.01;
    assert!((q - expected).abs() < 1e-12, "{q} vs {expected}");
}

/// A pendulum (1 kg point-like bob at 1 m, released at rest from −10°… thrown at 3 rad/s)
/// swings into elastic stops at ±30° (k = 1e5 N·m/rad, no damping). Away from the stops the
/// mechanical energy (kinetic + gravity) is that of the start: an elastic stop gives back
/// what it took (to 1e-6 J of 4.7 J at rtol 1e-11). The deepest penetration matches the
/// energy balance ½ k δ² = ½ J ω² − m g L (cos 30° − cos(30° + δ)) at contact (solved here,
/// 2 % for the sampling at 0.1 ms).
#[test]
fn elastic_stops_return_the_energy_and_penetrate_as_the_energy_balance_says() {
    let text = "model Swing {
            space = planar
            gravity = [0, -9.81] m/s^2
            body bob: rigid { mass = 1 kg, inertia = 1e-6 kg*m^2, com = [0, -1] m }
            joint pivot: revolute(ground, bob) { rate = 3 rad/s, limits = [-30, 30] deg, stop_stiffness = 1e5 N*m/rad }
            output angle = coordinate(pivot)
            output e = energy()
        }
        simulate hit on Swing { duration = 1.5 s, solver = dop853(rtol = 1e-11, atol = 1e-12), record every 0.1 ms }";
    let s = compile_text(text);
    let tr = run_session(&s, Backend::Interp);
    let (q, e) = (col(&tr, "angle"), col(&tr, "e"));
    let lim = 30f64.to_radians();
    let mut worst: f64 = 0.0;
    for (qi, ei) in q.iter().zip(&e) {
        if qi.abs() < lim {
            worst = worst.max((ei - e[0]).abs());
        }
    }
    assert!(worst < 1e-6, "energy away from the stops changes by {worst} J");
    let deepest = q.iter().fold(0.0f64, |m, v| m.max(v.abs())) - lim;
    // Energy at contact: ½ J ω0² − m g L (1 − cos 30°) with J = m L² (+1e-6).
    let (j, m, g, l) = (1.0 + 1e-6, 1.0, 9.81, 1.0);
    let ke = 0.5 * j * 9.0 - m * g * l * (1.0 - lim.cos());
    assert!(ke > 0.0);
    let f = |d: f64| 0.5 * 1e5 * d * d + m * g * l * (lim.cos() - (lim + d).cos()) - ke;
    let (mut a, mut bb) = (0.0, 0.1);
    for _ in 0..100 {
        let c = 0.5 * (a + bb);
        if f(c) > 0.0 {
            bb = c
        } else {
            a = c
        }
    }
    let expected = 0.5 * (a + bb);
    assert!((deepest - expected).abs() < 0.02 * expected, "penetration {deepest} vs {expected}");
    assert!(q.iter().any(|v| *v < -lim), "the bob reaches both stops");
}

fn swing(gravity: &str, stop: &str) -> mbdc::solve::Trajectory {
    let text = format!(
        "model Swing {{
            space = planar
            gravity = {gravity}
            body bob: rigid {{ mass = 1 kg, inertia = 1e-6 kg*m^2, com = [0, -1] m }}
            joint pivot: revolute(ground, bob) {{ rate = 3 rad/s, limits = [-30, 30] deg, {stop} }}
            output angle = coordinate(pivot)
            output w = rate(pivot)
            output e = energy()
            output torque = reaction_torque(pivot)
        }}
        simulate hit on Swing {{ duration = 1.5 s, solver = dop853(rtol = 1e-11, atol = 1e-12), record every 1 ms }}"
    );
    let s = compile_text(&text);
    run_session(&s, Backend::Interp)
}

/// Rigid stops with restitution (`stop = constraint`): the impact is located on the dense
/// output and Newton's law reverses the rate at the stop times e. For the pendulum (1 kg at
/// 1 m) thrown at 3 rad/s into stops at ±30°, each impact therefore leaves e² of the kinetic
/// energy at the stop: E_after = V(30°) + e² (E_before − V(30°)), to 1e-8 J; the joint never
/// passes its limits.
#[test]
fn rigid_stops_bounce_by_the_coefficient_of_restitution() {
    let tr = swing("[0, -9.81] m/s^2", "stop = constraint, restitution = 0.5");
    let (q, e) = (col(&tr, "angle"), col(&tr, "e"));
    let lim = 30f64.to_radians();
    assert!(q.iter().all(|v| v.abs() <= lim + 1e-12), "the joint passes its limits");
    let v_stop = -9.81 * lim.cos();
    let mut impacts = 0;
    for i in 1..e.len() {
        if (e[i] - e[i - 1]).abs() > 1e-3 {
            let expected = v_stop + 0.25 * (e[i - 1] - v_stop);
            assert!((e[i] - expected).abs() < 1e-8, "impact {impacts}: E {} → {} (expected {expected})", e[i - 1], e[i]);
            impacts += 1;
        }
    }
    assert_eq!(impacts, 2, "two impacts in 1.5 s");
}

/// With e = 0 and gravity pulling the bob into the upper stop (gravity along +x), the joint
/// arrives, stays at 30° at rest, and the stop carries the gravity moment about the pivot:
/// the joint's reaction torque is −m g L cos 30° (the stop's multiplier is part of the load
/// the joint transmits), to 1e-9.
#[test]
fn a_plastic_stop_holds_the_joint_and_carries_the_load() {
    let tr = swing("[9.81, 0] m/s^2", "stop = constraint");
    let (q, w, tq) = (col(&tr, "angle"), col(&tr, "w"), col(&tr, "torque"));
    let lim = 30f64.to_radians();
    let last = q.len() - 1;
    assert!((q[last] - lim).abs() < 1e-9, "angle {}", q[last]);
    assert!(w[last].abs() < 1e-9, "rate {}", w[last]);
    assert!((tq[last] + 9.81 * lim.cos()).abs() < 1e-9, "torque {} vs {}", tq[last], -9.81 * lim.cos());
}

//! The joint library beyond revolute and prismatic, against exact solutions.

use super::common::{col, compile_text, run_session};
use mbdc::backend::Backend;

fn run(text: &str) -> mbdc::solve::Trajectory {
    let s = compile_text(text);
    run_session(&s, Backend::Interp)
}

/// A nut (2 kg, 0.01 kg·m² about the axis) on a vertical screw of 10 mm pitch falls under
/// gravity turning: with ℓ = p/2π the slide per radian, (J + m ℓ²) θ̈ = −m g ℓ, so
/// θ(t) = −½ m g ℓ t²/(J + m ℓ²) and the height is ℓ θ. Exact quadratic: 1e-9 rad over 1 s at
/// rtol 1e-12.
#[test]
fn screw_turns_as_it_falls() {
    let tr = run("model Nut {
            gravity = [0, 0, -9.81] m/s^2
            body nut: rigid { mass = 2 kg, inertia = [0.005, 0.005, 0.01] kg*m^2 }
            joint thread: screw(ground, nut, axis = z, pitch = 10 mm)
            output angle = coordinate(thread)
            output height = position(nut).z
        }
        simulate fall on Nut { duration = 1 s, solver = dop853(rtol = 1e-12, atol = 1e-12), record every 10 ms }");
    let (m, j, g) = (2.0, 0.01, 9.81);
    let l = 0.01 / std::f64::consts::TAU;
    let (th, z) = (col(&tr, "angle"), col(&tr, "height"));
    for (i, &t) in tr.times.iter().enumerate() {
        let exact = -0.5 * m * g * l * t * t / (j + m * l * l);
        assert!((th[i] - exact).abs() < 1e-9, "t = {t}: θ = {} vs {exact}", th[i]);
        assert!((z[i] - l * th[i]).abs() < 1e-12);
    }
}

/// A body on a vertical cylindrical joint: the slide falls freely (z = −½ g t²) while the
/// spin set at the start (2 rad/s) stays constant — the two motions are uncoupled for a body
/// symmetric about the axis (1e-9 at rtol 1e-12).
#[test]
fn cylindrical_joint_slides_and_spins_independently() {
    let tr = run("model Sleeve {
            gravity = [0, 0, -9.81] m/s^2
            body sleeve: rigid { mass = 1 kg, inertia = [0.02, 0.02, 0.01] kg*m^2 }
            joint guide: cylindrical(ground, sleeve, axis = z) { rate = 2 rad/s }
            output height = position(sleeve).z
            output spin = angular_velocity(sleeve).z
        }
        simulate drop on Sleeve { duration = 1 s, solver = dop853(rtol = 1e-12, atol = 1e-12), record every 10 ms }");
    let (z, w) = (col(&tr, "height"), col(&tr, "spin"));
    for (i, &t) in tr.times.iter().enumerate() {
        assert!((z[i] + 0.5 * 9.81 * t * t).abs() < 1e-9, "t = {t}: z = {}", z[i]);
        assert!((w[i] - 2.0).abs() < 1e-9);
    }
}

/// A plate on a planar joint (plane x–y, normal z) thrown sideways and spinning, with gravity
/// along −y: its centre follows the parabola x = 1 m/s · t, y = 2 m/s · t − ½ g t², and the
/// spin (3 rad/s) stays constant — the sliding directions turn with the plate, so this also
/// checks the rate-of-change term of the joint's motion columns.
#[test]
fn planar_joint_throws_a_spinning_plate_on_a_parabola() {
    let tr = run("model Plate {
            gravity = [0, -9.81, 0] m/s^2
            body plate: rigid { mass = 1 kg, inertia = [0.1, 0.2, 0.3] kg*m^2, com = [0.2, 0.1, 0] m }
            joint slide: planar(ground, plate, axis = z, at = [0.2, 0.1, 0] m) { rate = 3 rad/s, slide_rate = [1, 2] m/s }
            output c = position(plate @ [0.2, 0.1, 0] m)
            output spin = angular_velocity(plate).z
            output e = energy()
        }
        simulate throw on Plate { duration = 1 s, solver = dop853(rtol = 1e-12, atol = 1e-12), record every 10 ms }");
    let (x, y, w) = (col(&tr, "c.x"), col(&tr, "c.y"), col(&tr, "spin"));
    for (i, &t) in tr.times.iter().enumerate() {
        assert!((x[i] - (0.2 + t)).abs() < 1e-9, "t = {t}: x = {}", x[i]);
        assert!((y[i] - (0.1 + 2.0 * t - 0.5 * 9.81 * t * t)).abs() < 1e-9, "t = {t}: y = {}", y[i]);
        assert!((w[i] - 3.0).abs() < 1e-9);
    }
    assert!(tr.energy_drift < 1e-9);
}

/// A rod hung from a universal joint (axes x on the ground, y on the rod) swinging in both
/// directions: energy is conserved (1e-9 J at rtol 1e-12) — the first axis's motion column
/// turns with the second angle, and an error in its rate-of-change term would show as energy
/// drift — and a swing started about the second axis alone stays a plane pendulum whose
/// period matches the same rod on a revolute joint about that axis (1e-9 s).
#[test]
fn universal_joint_conserves_energy_and_reduces_to_a_pendulum() {
    let model = |joint: &str, start: &str| {
        format!(
            "use std::shapes::rod
            model Hang {{
                gravity = [0, 0, -9.81] m/s^2
                body rod: rigid {{ mass = 1 kg, inertia = [0.0833, 0.0833, 0.001] kg*m^2, com = [0, 0, -0.5] m }}
                joint hinge: {joint}(ground, rod, axis = x{extra}) {{ {start} }}
                output tip = position(rod @ [0, 0, -1] m)
                output e = energy()
            }}
            simulate swing on Hang {{ duration = 3 s, solver = dop853(rtol = 1e-12, atol = 1e-12), record every 1 ms }}",
            extra = if joint == "universal" { ", axis2 = y" } else { "" }
        )
    };
    let both = run(&model("universal", "initial = [40, 25] deg, rate = [0.5, -1] rad/s"));
    assert!(both.energy_drift < 1e-9, "energy drift {}", both.energy_drift);
    let one = run(&model("universal", "initial = [0, 30] deg"));
    let text = model("revolute", "initial = 30 deg").replace("axis = x", "axis = y");
    let rev = run(&text);
    let (a, b) = (col(&one, "tip.x"), col(&rev, "tip.x"));
    let worst = a.iter().zip(&b).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "universal vs revolute: {worst}");
}

/// Every joint kind as a loop-closing constraint gives the motion of the same joint in the
/// tree: a body hung from the ground by joint K (tree), against the same body with a free
/// joint to the ground (six coordinates) and K closing the loop (K's constraint rows). From
/// rest under gravity with the centre of mass off every axis, the tracked point must agree
/// to 1e-7 m over 1 s (both at rtol 1e-11; the loop version's drift is projected to 1e-10).
#[test]
fn loop_closing_joints_move_like_tree_joints() {
    let cases = [
        ("revolute", "axis = [1, 0, 0]"),
        ("prismatic", "axis = [1, 0, 1]"),
        ("spherical", ""),
        ("cylindrical", "axis = [0, 1, 0]"),
        ("universal", "axis = [1, 0, 0], axis2 = [0, 1, 0]"),
        ("planar", "axis = [0, 1, 1]"),
    ];
    for (kind, props) in cases {
        let sep = if props.is_empty() { "" } else { ", " };
        let model = |joints: &str| {
            format!(
                "model Hang {{
                    gravity = [0, 0, -9.81] m/s^2
                    body b: rigid {{ mass = 2 kg, inertia = [0.05, 0.07, 0.09] kg*m^2, com = [0.3, 0.2, -0.5] m, at = [0, 0, 1] m }}
                    {joints}
                    output p = position(b @ [0.1, -0.2, 0.3] m)
                }}
                simulate fall on Hang {{ duration = 1 s, solver = dop853(rtol = 1e-11, atol = 1e-12), record every 10 ms }}"
            )
        };
        let tree = model(&format!("joint k: {kind}(ground, b, at = [0, 0, 1] m{sep}{props})"));
        let looped =
            model(&format!("joint f: free(ground, b)\n                    joint k: {kind}(ground, b, at = [0, 0, 1] m{sep}{props})"));
        let a = run(&tree);
        let b = run(&looped);
        let mut worst: f64 = 0.0;
        for c in ["p.x", "p.y", "p.z"] {
            let (x, y) = (col(&a, c), col(&b, c));
            worst = worst.max(x.iter().zip(&y).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max));
        }
        let moved = {
            let z = col(&a, "p.z");
            (z[z.len() - 1] - z[0]).abs()
        };
        assert!(moved > 1e-3, "{kind}: the body hardly moves ({moved} m)");
        assert!(worst < 1e-7, "{kind}: tree and loop versions differ by {worst} m");
    }
}

//! Flexible bodies in the multibody equations (floating frame of reference with component
//! modes): conservation, statics against beam theory, and the spin-up benchmark against the
//! geometrically nonlinear peers.

use crate::common;
use mbdc::backend::Backend;

fn spin_up(stiffening: bool) -> String {
    std::fs::read_to_string(common::model("benchmarks/spin_up_beam.mbd"))
        .unwrap()
        .replace("stiffening = true", &format!("stiffening = {stiffening}"))
}

/// The spin-up beam (tests/data/spin-up-beam.md: L = 10 m, EI = 1.4e4 N·m², ρA = 1.2 kg/m,
/// EA = 2.8e7 N, hub angle prescribed to 6 rad/s over 15 s). With geometric stiffening the
/// in-plane tip deflection in the hub frame reaches its minimum −0.5738 m at 6.76 s in the
/// converged geometrically nonlinear peers (Exudyn ANCF 16/32 elements −0.57379 m, geometrically
/// exact beam −0.573793 m; benches/peers/RESULTS.md §4): within 1 % (the issue's tolerance; the
/// gap of a linear-elastic modal model to the nonlinear beams is 0.1 %, from the axial–Coriolis
/// coupling it leaves out), at the same time to a sample (10 ms). After the spin-up the beam
/// returns nearly straight: the peers' largest |v| after 15 s is 3.64–3.67 mm, here within 5 %.
#[test]
fn spin_up_beam_matches_nonlinear_peers() {
    let s = common::compile_text(&spin_up(true));
    let tr = common::run_session(&s, Backend::Interp);
    let t = tr.times.clone();
    let v = common::col(&tr, "v");
    let (i, vmin) = v.iter().enumerate().fold((0, f64::INFINITY), |a, (i, x)| if *x < a.1 { (i, *x) } else { a });
    let reference = -0.57379;
    assert!((vmin - reference).abs() < 0.01 * reference.abs(), "min v = {vmin} m");
    assert!((t[i] - 6.76).abs() < 0.011, "at t = {}", t[i]);
    let after = v.iter().zip(&t).filter(|(_, t)| **t >= 15.0).map(|(v, _)| v.abs()).fold(0.0, f64::max);
    assert!((after - 3.64e-3).abs() < 0.05 * 3.64e-3, "max |v| after the spin-up {after} m");
}

/// Without geometric stiffening the same model diverges: Ω = 6 rad/s exceeds the first bending
/// frequency 3.80 rad/s, and the centrifugal softening −Ω²M of the floating frame is then not
/// compensated (benches/peers: the linear modal model reaches −8e10 m at 15 s). The deflection
/// must pass 10 m — the beam's own length — or the run must stop on the blow-up.
#[test]
fn spin_up_beam_diverges_without_stiffening() {
    let s = common::compile_text(&spin_up(false));
    let (tr, _) = mbdc::analysis::simulate(&s, 0, Backend::Interp).unwrap();
    let v = tr.column("v").unwrap();
    let worst = v.iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(worst > 10.0 || tr.error.is_some(), "largest |v| {worst} m");
}

/// A flexible pendulum (a 2 m beam of 10 elements, 3 modes, on a pin, released horizontal)
/// without damping conserves energy: the floating-frame inertia (mass points of the consistent
/// mass matrix), the gravity field and the strain energy come from one Lagrangian, so the drift
/// is the integrator's (DOP853, rtol 1e-10: below 1e-8 of the energy exchanged, which is
/// m g L/2 = 23.5 J). Geometric stiffening is off here: its load-dependent stiffness is a
/// linearization about the current inertial load and has no potential. The same model under
/// generalized-α with ρ∞ = 1 conserves it to second order in the step and tracks the DOP853
/// tip deflection.
#[test]
fn flexible_pendulum_conserves_energy() {
    let text = std::fs::read_to_string(common::model("benchmarks/flexible_pendulum.mbd")).unwrap();
    let s = common::compile_text(&text);
    let tr = common::run_session(&s, Backend::Interp);
    let e = common::col(&tr, "e");
    let drift = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-8 * 23.5, "energy drift {drift} J");
    let v = common::col(&tr, "tip_v");
    let swing = v.iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(swing > 1e-3, "the beam bends as it swings ({swing} m)");
    // Generalized-α, ρ∞ = 1 (no numerical dissipation), 0.05 ms: the implicit path with the
    // exact Jacobians of the flexible residual. Its energy error is second order in the step
    // (measured 5.8e-7, 1.4e-7, 3.6e-8 J at 0.2, 0.1, 0.05 ms), so below 1e-7 J here, and the
    // tip deflection stays within 3 % of its swing of the DOP853 reference.
    let s2 = common::compile_text(&text.replace("rtol = 1e-10", "rtol = 1e-10\n    solver = gen_alpha(rho_inf = 1, step = 0.05 ms)"));
    let tr2 = common::run_session(&s2, Backend::Interp);
    let v2 = common::col(&tr2, "tip_v");
    let dev = v.iter().zip(&v2).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(dev < 0.03 * swing, "generalized-α deviates by {dev} m (swing {swing} m)");
    let e2 = common::col(&tr2, "e");
    let drift2 = e2.iter().map(|x| (x - e2[0]).abs()).fold(0.0, f64::max);
    assert!(drift2 < 1e-7, "generalized-α energy drift {drift2} J");
}

/// Statics through the multibody model: the seed-000 wing's equilibrium sag under its own
/// weight against Euler–Bernoulli theory, δ = q L⁴/(8 EI) with q = ρA g. With 6 cantilever
/// modes the modal static solution is within 1e-4 of the exact deflection (the first mode alone
/// carries 97 % of it; the truncation error falls like the 4th power of the mode number).
/// The other outputs of a flexible body, against the same theory: the tip slope
/// −q L³/(6 EI) (within 1e-3), and the root bending moment −q L²/2 from the modes (the
/// mode-displacement method: moments converge slower than deflections, 0.5 % with 6 modes,
/// so within 1 %; the shear, slower still, is 8.5 % off and only its sign is checked).
#[test]
fn wing_sags_as_beam_theory_says() {
    let s = common::compile(&common::model("changizi1986/wing.mbd"), &[]);
    let program = &s.program;
    let a = program.analyses.iter().position(|a| a.name == "sag").expect("equilibrium `sag`");
    let rep = mbdc::analysis::equilibrium(&s, a).unwrap();
    let tip = rep.outputs.iter().find(|o| o.name == "tip_dy").unwrap().value;
    let (q, l, ei) = (1348.0 * 9.81, 21.886_f64, 9.463e9);
    let exact = -q * l.powi(4) / (8.0 * ei);
    assert!((tip - exact).abs() < 1e-4 * exact.abs(), "{tip} vs {exact}");
    let out = |n: &str| rep.outputs.iter().find(|o| o.name == n).unwrap().value;
    let slope = -q * l.powi(3) / (6.0 * ei);
    assert!((out("tip_rotation") - slope).abs() < 1e-3 * slope.abs(), "{} vs {slope}", out("tip_rotation"));
    let m0 = -q * l * l / 2.0;
    assert!((out("root_moment") - m0).abs() < 1e-2 * m0.abs(), "{} vs {m0}", out("root_moment"));
    // The outboard part pulls the inboard one down at the cut (dM/dx = −V).
    assert!(out("root_shear") < 0.0);
    // The modal coordinates are outputs too (the first carries most of the sag).
    assert!(out("eta1") != 0.0);
}

/// Attachments at a node the modes move (seed 000 eqs 13–22): a rigid body fixed on the tip
/// of a cantilever and a vertical spring from the tip to the ground. At rest the tip deflection
/// is beam theory's superposition with the spring in series, δ = (q L⁴/8EI + P L³/3EI) /
/// (1 + k L³/3EI), P the body's weight. 8 cantilever modes of 40 elements: the modal static
/// solution is within 2e-5 of it (measured 1.1e-5: tip loads converge slower in modes than
/// distributed ones).
#[test]
fn body_and_spring_on_a_deforming_node() {
    let text = r#"
        model TipBody {
            space = planar
            gravity = [0, -9.81] m/s^2
            const s = section(EA = 2.8e7 N, EIz = 1.4e4 N*m^2, mass = 1.2 kg/m)
            body beam: flexible {
                mesh = beam2d(from = [0, 0] m, to = [10, 0] m, elements = 40, section = s)
                modes = component(8, clamped = node(0))
                damping = 0.05
                point tip = node(40)
            }
            joint root: fixed(ground, beam)
            body weight: rigid { mass = 3 kg, inertia = 0.5 kg*m^2, at = [10, 0] m }
            joint glue: fixed(beam.tip, weight)
            spring_damper prop(beam.tip, ground @ [10, -2] m) { k = 50 N/m }
            output v = position(beam.tip).y
            output w = position(weight).y
        }
        equilibrium rest on TipBody { }"#;
    let s = common::compile_text(text);
    let rep = mbdc::analysis::equilibrium(&s, 0).unwrap();
    let out = |n: &str| rep.outputs.iter().find(|o| o.name == n).unwrap().value;
    let (ei, l, q, p, k) = (1.4e4, 10.0_f64, 1.2 * 9.81, 3.0 * 9.81, 50.0);
    let exact = -(q * l.powi(4) / (8.0 * ei) + p * l.powi(3) / (3.0 * ei)) / (1.0 + k * l.powi(3) / (3.0 * ei));
    assert!((out("v") - exact).abs() < 2e-5 * exact.abs(), "{} vs {exact}", out("v"));
    assert_eq!(out("v"), out("w"), "the body rides on the node");
}

/// Energy with bodies riding on a deforming node: the flexible pendulum with a rigid bob fixed
/// on its tip and a second pendulum hinged there. The node's displacement and rotation (a
/// Gibbs–Rodrigues rotation of the modal rotation vector, with its exact angular velocity)
/// carry both, and the node loads the modes with their whole wrench, so the equations still
/// come from one Lagrangian: undamped, the energy drifts by the integrator's error only
/// (DOP853, rtol 1e-10: below 1e-9 of the 0.43 J in play).
#[test]
fn bodies_on_a_deforming_node_conserve_energy() {
    let text = r#"
        model FlexPendulumTip {
            space = planar
            gravity = [0, -9.81] m/s^2
            const s = section(EA = 2.8e7 N, EIz = 1.4e3 N*m^2, mass = 1.2 kg/m)
            body beam: flexible {
                mesh = beam2d(from = [0, 0] m, to = [2, 0] m, elements = 10, section = s)
                modes = component(3, clamped = node(0))
                damping = 0
                stiffening = false
                point tip = node(10)
            }
            joint pivot: revolute(ground, beam, at = [0, 0] m)
            body bob: rigid { mass = 0.5 kg, inertia = 0.02 kg*m^2, at = [2.2, 0] m }
            joint glue: fixed(beam.tip, bob)
            body arm: rigid { mass = 0.3 kg, inertia = 0.01 kg*m^2, at = [2.5, 0] m }
            joint hinge: revolute(beam.tip, arm) { initial = 0.3 rad }
            output e = energy()
            output v = position(beam.tip, relative_to = beam).y
        }
        simulate swing on FlexPendulumTip { duration = 2 s, rtol = 1e-10, record every 10 ms { * } }"#;
    let s = common::compile_text(text);
    let tr = common::run_session(&s, Backend::Interp);
    let e = common::col(&tr, "e");
    let drift = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-9 * 0.43, "energy drift {drift} J");
    let v = common::col(&tr, "v");
    assert!(v.iter().map(|x| x.abs()).fold(0.0, f64::max) > 1e-3, "the tip deflects");
}

/// The spatial formulation (beam3d, 6 DOF per node, torsion inertia) against the planar one:
/// the spin-up beam as a `beam3d` in a spatial model, 8 modes (the 4 bending pairs; equal
/// stiffness in both planes), no gravity. The in-plane modes and their equations are the
/// planar model's, so the in-plane tip deflection agrees to the integrators' tolerance and the
/// out-of-plane one stays at round-off.
#[test]
fn spatial_spin_up_matches_planar() {
    let planar = spin_up(true);
    let spatial = r#"
        model SpinUp3D {
            gravity = [0, 0, 0] m/s^2
            const Ts = 15 s
            const Ws = 6 rad/s
            const s = section(EA = 2.8e7 N, EIy = 1.4e4 N*m^2, EIz = 1.4e4 N*m^2, GJ = 1e4 N*m^2, mass = 1.2 kg/m, inertia = [1e-4, 0, 0] kg*m)
            body beam: flexible {
                mesh = beam3d(from = [0, 0, 0] m, to = [10, 0, 0] m, elements = 40, section = s)
                modes = component(8, clamped = node(0))
                damping = 0
                point tip = node(40)
            }
            joint hub: revolute(ground, beam, at = [0, 0, 0] m, axis = z) {
                driven = if t < Ts { Ws / Ts * (t^2 / 2 + (Ts / (2 * pi))^2 * (cos(2 * pi * t / Ts) - 1)) } else { Ws * (t - Ts / 2) }
            }
            output v = position(beam.tip, relative_to = beam).y
            output w = position(beam.tip, relative_to = beam).z
        }
        simulate spin on SpinUp3D { duration = 20 s, rtol = 1e-8, record every 10 ms { v, w } }"#;
    let run = |text: &str| {
        let s = common::compile_text(text);
        common::run_session(&s, Backend::Interp)
    };
    let (a, b) = (run(&planar), run(spatial));
    let (va, vb) = (common::col(&a, "v"), common::col(&b, "v"));
    let dev = va.iter().zip(&vb).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(dev < 1e-5, "in-plane deflections differ by {dev} m");
    let w = common::col(&b, "w").iter().map(|x| x.abs()).fold(0.0, f64::max);
    // (Not exactly zero: the eigenvectors mix the planes at the 1e-10 level of their
    // convergence; 8e-10 m measured against the 0.57 m in plane.)
    assert!(w < 1e-7, "out-of-plane deflection {w} m");
}

/// A spatial flexible pendulum on a ball joint (quaternion coordinates), with bending in both
/// planes of different stiffness and torsional inertia, launched spinning about all three
/// axes: undamped and without stiffening, its energy is conserved to the integrator's error
/// (DOP853, rtol 1e-10: below 1e-9 of the 6.8 J).
#[test]
fn spatial_flexible_pendulum_conserves_energy() {
    let text = r#"
        model Flex3D {
            gravity = [0, 0, -9.81] m/s^2
            const s = section(EA = 2.8e7 N, EIy = 2.0e3 N*m^2, EIz = 1.4e3 N*m^2, GJ = 1e3 N*m^2, mass = 1.2 kg/m, inertia = [1e-3, 0, 0] kg*m)
            body beam: flexible {
                mesh = beam3d(from = [0, 0, 0] m, to = [2, 0, 0] m, elements = 10, section = s)
                modes = component(5, clamped = node(0))
                damping = 0
                stiffening = false
                point tip = node(10)
            }
            joint ball: spherical(ground, beam, at = [0, 0, 0] m) { rate = [1, 0.5, 2] rad/s }
            output e = energy()
            output v = position(beam.tip, relative_to = beam)
        }
        simulate swing on Flex3D { duration = 1 s, rtol = 1e-10, record every 10 ms { * } }"#;
    let s = common::compile_text(text);
    let tr = common::run_session(&s, Backend::Interp);
    let e = common::col(&tr, "e");
    let drift = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-9 * 6.8, "energy drift {drift} J");
}

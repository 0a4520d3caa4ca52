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

/// The spin-up beam (shared/data/spin-up-beam.md: L = 10 m, EI = 1.4e4 N·m², ρA = 1.2 kg/m,
/// EA = 2.8e7 N, hub angle prescribed to 6 rad/s over 15 s). With geometric stiffening the
/// in-plane tip deflection in the hub frame reaches its minimum −0.5738 m at 6.76 s in the
/// converged geometrically nonlinear peers (Exudyn ANCF 16/32 elements −0.57379 m, geometrically
/// exact beam −0.573793 m; shared/peers/RESULTS.md §4): within 1 % (the tolerance; the
/// gap of a linear-elastic modal model to the nonlinear beams is 0.1 %, from the axial–Coriolis
/// coupling it leaves out), at the same time to a sample (10 ms). After the spin-up the beam
/// returns nearly straight: the peers' largest |v| after 15 s is 3.64–3.67 mm, here within 5 %.
#[test]
fn spin_up_beam_matches_nonlinear_peers() {
    let (s, built) = common::compile_text(&spin_up(true));
    let tr = common::run_session(&s, &built, Backend::Interp);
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
/// compensated (shared/peers: the linear modal model reaches −8e10 m at 15 s). The deflection
/// must pass 10 m — the beam's own length — or the run must stop on the blow-up.
#[test]
fn spin_up_beam_diverges_without_stiffening() {
    let (s, built) = common::compile_text(&spin_up(false));
    let (tr, _) = mbdc::driver::simulate(&s, &built, 0, Backend::Interp).unwrap();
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
    let (s, built) = common::compile_text(&text);
    let tr = common::run_session(&s, &built, Backend::Interp);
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
    let (s2, built2) =
        common::compile_text(&text.replace("rtol = 1e-10", "rtol = 1e-10\n    solver = gen_alpha(rho_inf = 1, step = 0.05 ms)"));
    let tr2 = common::run_session(&s2, &built2, Backend::Interp);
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
    let (s, built) = common::compile(&common::model("changizi1986/wing.mbd"), &[]);
    let program = s.program.as_ref().unwrap();
    let a = program.analyses.iter().position(|a| a.name == "sag").expect("equilibrium `sag`");
    let rep = mbdc::driver::equilibrium(&s, &built, a).unwrap();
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

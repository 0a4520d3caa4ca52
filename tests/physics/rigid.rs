//! Rigid mechanisms: pendulum period, energy conservation of chains, the heavy top's steady
//! precession, the torque-free tumbling body.

use super::common::{col, model, run};
use mbdc::backend::Backend;

/// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean:
/// K(k) = π / (2 AGM(1, √(1 − k²))) (Abramowitz & Stegun 17.6.1).
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - k * k).sqrt());
    for _ in 0..40 {
        let (an, bn) = ((a + b) / 2.0, (a * b).sqrt());
        a = an;
        b = bn;
    }
    std::f64::consts::PI / (2.0 * a)
}

/// Times where `x` crosses zero upwards, by linear interpolation between samples.
fn upward_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for i in 1..t.len() {
        if x[i - 1] < 0.0 && x[i] >= 0.0 {
            let f = -x[i - 1] / (x[i] - x[i - 1]);
            out.push(t[i - 1] + f * (t[i] - t[i - 1]));
        }
    }
    out
}

/// Large-amplitude pendulum: T = 4 K(sin(θ0/2)) √(L/g) exactly (e.g. Landau & Lifshitz,
/// *Mechanics* §11, problem 1). The angle crosses zero where θ̈ = −(g/L) sin θ vanishes, so linear
/// interpolation between 1 ms samples is third-order accurate there (error ≪ 1e-9 s); the
/// integrator runs at rtol 1e-12. A relative error below 1e-6 therefore tests the equations.
#[test]
fn pendulum_period_matches_elliptic_integral() {
    for (theta0_deg, length) in [(150.0f64, 1.0f64), (60.0, 2.5)] {
        let sets = [("theta0", format!("{theta0_deg} deg")), ("length", format!("{length} m"))];
        let sets: Vec<(&str, &str)> = sets.iter().map(|(a, b)| (*a, b.as_str())).collect();
        let path = model("benchmarks/pendulum.mbd");
        let sets: Vec<(String, String)> = sets.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
        let mut s =
            mbdc::driver::load(&path, &sets).unwrap_or_else(|f| panic!("{}", mbdc::diag::render::to_string(&f.sources, &f.diags.list)));
        // Tighter tolerance and finer sampling than the bundled analysis.
        let program = &mut s.program;
        let mbdc::sema::hir::AnalysisKind::Simulate(sim) = &mut program.analyses[0].kind else { panic!("a simulation") };
        sim.solver.rtol = 1e-12;
        sim.solver.atol = 1e-12;
        sim.record_every = Some(1e-3);
        sim.duration = 12.0;
        let s =
            mbdc::analysis::Compiled::build(s).unwrap_or_else(|f| panic!("{}", mbdc::diag::render::to_string(&f.sources, &f.diags.list)));
        let tr = super::common::run_session(&s, Backend::Interp);
        let theta = col(&tr, "theta");
        let crossings = upward_crossings(&tr.times, &theta);
        assert!(crossings.len() >= 2, "need two upward crossings, got {crossings:?}");
        let g = 9.80665;
        let th0 = theta0_deg.to_radians();
        let exact = 4.0 * elliptic_k((th0 / 2.0).sin()) * (length / g).sqrt();
        for w in crossings.windows(2) {
            let period = w[1] - w[0];
            let rel = (period - exact).abs() / exact;
            assert!(rel < 1e-6, "θ0 = {theta0_deg}°: period {period} vs exact {exact} (rel. error {rel:e})");
        }
    }
}

/// Relative energy drift: max |E(t) − E(0)| over the run divided by the largest kinetic energy
/// reached (E(0) depends on the datum of the potential and is zero for the chain released from
/// horizontal; the kinetic energy is the scale of the motion).
fn relative_energy_drift(tr: &mbdc::solve::Trajectory) -> f64 {
    let e = col(tr, "total_energy");
    let scale = col(tr, "kinetic").iter().fold(0.0f64, |m, v| m.max(*v));
    assert!(scale > 1.0, "the mechanism must move (largest kinetic energy {scale} J)");
    e.iter().map(|v| (v - e[0]).abs()).fold(0.0, f64::max) / scale
}

/// Conservative mechanisms conserve E = T + V. At rtol 1e-10 … 1e-12 the integration error
/// over 10 s stays far below 1e-8 of the energy scale; a wrong term in M, Q or the energy
/// output (or a non-conservative bias force) breaks the bound by orders of magnitude.
#[test]
fn double_pendulum_conserves_energy() {
    let tr = run(&model("benchmarks/double_pendulum.mbd"), &[], Backend::Interp);
    let drift = relative_energy_drift(&tr);
    assert!(drift < 1e-8, "relative energy drift {drift:e}");
}

#[test]
fn chain_conserves_energy() {
    let tr = run(&model("benchmarks/chain.mbd"), &[], Backend::Interp);
    assert_eq!(col(&tr, "total_energy")[0], 0.0, "released at rest from y = 0");
    let drift = relative_energy_drift(&tr);
    assert!(drift < 1e-8, "relative energy drift {drift:e}");
}

/// The 2-link chain against the peers' reference (benches/peers/RESULTS.md, case 1, N = 2:
/// scipy DOP853 at rtol = atol = 1e-13, final absolute angles −2.315203416, −15.91651606 rad).
/// At N = 2 the reference is converged to ~1e-8 rad (RESULTS.md: rtol 1e-12 and 1e-13 agree
/// to 7e-9), and our run at rtol 1e-12 lands within 1e-7 rad.
#[test]
fn two_link_chain_matches_peer_reference() {
    let src = std::fs::read_to_string(model("benchmarks/chain.mbd")).unwrap().replace("const N = 8", "const N = 2");
    let s = super::common::compile_text(&src);
    let tr = super::common::run_session(&s, Backend::Interp);
    let a0 = *col(&tr, "angle[0]").last().unwrap();
    let a1 = *col(&tr, "angle[1]").last().unwrap();
    assert!((a0 - -2.315203416).abs() < 1e-7, "θ1(10) = {a0}");
    assert!((a0 + a1 - -15.91651606).abs() < 1e-7, "θ2(10) = {}", a0 + a1);
}

/// Heavy symmetric top in steady precession (Goldstein, *Classical Mechanics* 3rd ed. §5.7):
/// with the initial state of the model file the symmetry axis keeps its tilt and turns about
/// the vertical at the constant rate Ω, so a point on the axis at 0.1 m follows
/// (s sin Ωt, −s cos Ωt, c)·0.1 m with s = sin θ, c = cos θ. The motion is exact up to the
/// integration error (rtol 1e-12): 1e-9 of the radius bounds it over 2 s (≈ 4 precession turns).
#[test]
fn heavy_top_precesses_at_the_analytic_rate() {
    let tr = run(&model("benchmarks/top.mbd"), &[], Backend::Interp);
    let (x, y, z) = (col(&tr, "crown_position.x"), col(&tr, "crown_position.y"), col(&tr, "crown_position.z"));
    let omega = col(&tr, "precession_rate")[0];
    // Independent check of Ω from the model's data (slow root of I1 cosθ Ω² − I3 ω3 Ω + m g l = 0).
    let (m, l, i1c, i3, th, w3, g): (f64, f64, f64, f64, f64, f64, f64) = (0.5, 0.04, 2e-4, 4e-4, 30f64.to_radians(), 150.0, 9.80665);
    let i1 = i1c + m * l * l;
    let a = i1 * th.cos();
    let expect = (i3 * w3 - ((i3 * w3).powi(2) - 4.0 * a * m * g * l).sqrt()) / (2.0 * a);
    assert!((omega - expect).abs() < 1e-12 * expect, "Ω = {omega}, expected {expect}");
    let r = 0.1;
    let mut worst: f64 = 0.0;
    for (k, t) in tr.times.iter().enumerate() {
        let ex = [r * th.sin() * (omega * t).sin(), -r * th.sin() * (omega * t).cos(), r * th.cos()];
        let d = ((x[k] - ex[0]).powi(2) + (y[k] - ex[1]).powi(2) + (z[k] - ex[2]).powi(2)).sqrt();
        worst = worst.max(d);
    }
    assert!(worst < 1e-9 * r * 10.0, "axis deviates from steady precession by {worst:e} m");
    assert!(omega * tr.t_end > 2.0 * std::f64::consts::PI, "at least one precession turn");
}

/// Torque-free body (Landau & Lifshitz §37): kinetic energy and the angular momentum vector
/// (world frame) are constants of the motion, whatever the tumbling. Spun near the
/// intermediate axis the spin flips (the test checks it does, so that conservation is tested
/// on a non-trivial motion). At rtol 1e-12 both stay constant to better than 1e-8.
#[test]
fn tumbling_body_conserves_energy_and_momentum() {
    let tr = run(&model("benchmarks/tumbling.mbd"), &[], Backend::Interp);
    let ke = col(&tr, "kinetic");
    let l: Vec<Vec<f64>> = ["x", "y", "z"].iter().map(|c| col(&tr, &format!("momentum.{c}"))).collect();
    let wy = col(&tr, "omega.y");
    assert!(wy.iter().cloned().fold(f64::MAX, f64::min) < -9.0, "the spin about y must flip");
    let e0 = ke[0];
    let de = ke.iter().map(|e| (e - e0).abs()).fold(0.0, f64::max) / e0;
    assert!(de < 1e-8, "relative energy drift {de:e}");
    let l0 = [l[0][0], l[1][0], l[2][0]];
    let n0 = (l0[0] * l0[0] + l0[1] * l0[1] + l0[2] * l0[2]).sqrt();
    let mut worst: f64 = 0.0;
    for ((lx, ly), lz) in l[0].iter().zip(&l[1]).zip(&l[2]) {
        let d = ((lx - l0[0]).powi(2) + (ly - l0[1]).powi(2) + (lz - l0[2]).powi(2)).sqrt();
        worst = worst.max(d / n0);
    }
    assert!(worst < 1e-8, "angular momentum changes by {worst:e} of its magnitude (norm and direction)");
}

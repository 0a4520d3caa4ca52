//! Static equilibrium and generalized-α: analytic equilibria, the method's energy behaviour
//! and numerical damping on a linear oscillator against its amplification matrix, and a stiff
//! system run with large implicit steps.

use super::common::{col, compile_text, run_session};
use mbdc::backend::Backend;

fn equilibrium_of(text: &str) -> mbdc::post::EquilibriumReport {
    let s = compile_text(text);
    let i = s.program.analyses.iter().position(|a| matches!(a.kind, mbdc::sema::hir::AnalysisKind::Equilibrium(_))).unwrap();
    match mbdc::analysis::equilibrium(&s, i) {
        Ok(r) => r,
        Err(d) => panic!("{}", mbdc::diag::render::to_string(&s.sources, &d.list)),
    }
}

fn value(list: &[mbdc::post::Quantity], name: &str) -> f64 {
    list.iter().find(|q| q.name == name).unwrap_or_else(|| panic!("no {name} in {list:?}")).value
}

/// A mass on a vertical slide held by a spring: the static deflection is m g / k exactly
/// (2 kg · 9.81 m/s² / 400 N/m = 0.04905 m below the free length). Newton converges to
/// round-off, so 1e-12 m.
#[test]
fn spring_supported_mass_sags_by_mg_over_k() {
    let r = equilibrium_of(
        "model Sag {
            space = planar
            gravity = [0, -9.81] m/s^2
            body m: rigid { mass = 2 kg, inertia = 0.1 kg*m^2 }
            joint slide: prismatic(ground, m, axis = [0, 1]) { spring = 400 N/m }
            output y = position(m).y
        }
        equilibrium rest on Sag {}",
    );
    assert!((value(&r.coordinates, "slide") + 2.0 * 9.81 / 400.0).abs() < 1e-12, "{:?}", r.coordinates);
    assert!((value(&r.spring_forces, "slide.spring.force") + 2.0 * 9.81).abs() < 1e-10);
    assert!(r.stable);
}

/// A parallelogram linkage (two 1 m, 0.2 kg uniform links pinned to the ground 2 m apart, a
/// 3 kg top bar) with a torsional spring k at the left pivot: the top translates, and the
/// potential V(θ) = g L (M + m) cos θ + ½ k θ² (θ: link tilt, L = 1 m, M = 3 kg, m = 0.2 kg)
/// is stationary where k θ = g L (M + m) sin θ. With k = 30 N·m/rad below g L (M + m) =
/// 31.39 N·m the upright position is unstable and the buckled one stable. The root is found
/// here by bisection; mbdc solves the closed-loop statics (one loop of two rows) and must
/// agree to 1e-10 rad, carry half the top's weight in the cut pin by symmetry, and call it
/// stable.
#[test]
fn closed_loop_equilibrium_matches_the_stationary_potential() {
    let r = equilibrium_of(
        "use std::shapes::rod
        model Parallelogram {
            space = planar
            gravity = [0, -9.81] m/s^2
            body left: rigid { shape = rod(length = 1 m, mass = 0.2 kg), com = [0, 0.5] m }
            body right: rigid { shape = rod(length = 1 m, mass = 0.2 kg), com = [0, 0.5] m, at = [2, 0] m }
            body top: rigid { mass = 3 kg, inertia = 1 kg*m^2, at = [0, 1] m, com = [1, 0] m }
            joint l0: revolute(ground, left) { spring = 30 N*m/rad }
            joint r0: revolute(ground, right)
            joint l1: revolute(left, top, at = [0, 1] m)
            joint r1: revolute(top, right, at = [2, 1] m)
            output pin = reaction(r1)
        }
        equilibrium rest on Parallelogram { initial l0 = 30 deg }",
    );
    let (g, k, w) = (9.81, 30.0, 3.2);
    let f = |th: f64| k * th - g * w * th.sin();
    let (mut a, mut b) = (0.1, 1.5);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(a) * f(m) <= 0.0 {
            b = m
        } else {
            a = m
        }
    }
    let theta = 0.5 * (a + b);
    assert!((value(&r.coordinates, "l0") - theta).abs() < 1e-10, "{} vs {theta}", value(&r.coordinates, "l0"));
    assert!((value(&r.outputs, "pin.y") + 1.5 * g).abs() < 1e-9, "{:?}", r.outputs);
    assert!(r.stable);
}

/// A slider under gravity along its slide, with nothing to hold it, has no static
/// equilibrium: E0607 naming the slide.
#[test]
fn a_free_slider_has_no_equilibrium() {
    let s = compile_text(
        "model Drop {
            space = planar
            gravity = [0, -9.81] m/s^2
            body m: rigid { mass = 2 kg, inertia = 0.1 kg*m^2 }
            joint slide: prismatic(ground, m, axis = [0, 1])
            output y = position(m).y
        }
        equilibrium rest on Drop {}",
    );
    let e = mbdc::analysis::equilibrium(&s, 0).expect_err("no equilibrium");
    assert_eq!(e.list[0].code, mbdc::Code::NoEquilibrium);
    assert!(e.list[0].message.contains("joint `slide`"), "{}", e.list[0].message);
}

/// The generalized-α amplification matrix for the undamped oscillator ẍ + ω² x = 0 at
/// Ω = ω h, acting on (x, h v, h² a) (Chung & Hulbert 1993, *J. Appl. Mech.* 60, 371–375,
/// §3), built column by column from the method's recurrence with the true acceleration
/// −ω² x.
fn amplification(rho_inf: f64, big_omega: f64) -> nalgebra::Matrix3<f64> {
    let am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
    let af = rho_inf / (rho_inf + 1.0);
    let g = 0.5 + af - am;
    let b = 0.25 * (g + 0.5) * (g + 0.5);
    let w2 = big_omega * big_omega;
    // x1 = x0 + v0 + (½ − β) a0 + β a1 and (1 − αm) a1 + αm a0 = −Ω² ((1 − αf) x1 + αf x0)
    // give a1; then v1 = v0 + (1 − γ) a0 + γ a1 (all scaled by h).
    let step = |x0: f64, v0: f64, a0: f64| -> [f64; 3] {
        let a1 = (-am * a0 - w2 * ((1.0 - af) * (x0 + v0 + (0.5 - b) * a0) + af * x0)) / (1.0 - am + (1.0 - af) * w2 * b);
        let x1 = x0 + v0 + (0.5 - b) * a0 + b * a1;
        let v1 = v0 + (1.0 - g) * a0 + g * a1;
        [x1, v1, a1]
    };
    let cols = [step(1.0, 0.0, 0.0), step(0.0, 1.0, 0.0), step(0.0, 0.0, 1.0)];
    nalgebra::Matrix3::from_fn(|i, j| cols[j][i])
}

fn oscillator(rho: f64, k: f64, step: &str, duration: &str) -> mbdc::solve::Trajectory {
    let text = format!(
        "model Osc {{
            space = planar
            gravity = [0, 0] m/s^2
            body m: rigid {{ mass = 1 kg, inertia = 1 kg*m^2 }}
            joint slide: prismatic(ground, m, axis = [1, 0]) {{ spring = {k} N/m, initial = 0.1 m }}
            output x = coordinate(slide)
            output e = energy()
        }}
        simulate ring on Osc {{
            duration = {duration}
            solver = gen_alpha(rho_inf = {rho}, step = {step})
            record every {step}
        }}"
    );
    let s = compile_text(&text);
    run_session(&s, Backend::Interp)
}

/// ρ∞ = 1 is the trapezoidal rule (average acceleration), which conserves the energy of a
/// linear oscillator exactly; mbdc's Newton iteration converges each step to ~1e-13 of the
/// position, so the energy ½ k x² + ½ m v² (0.05 J) holds to 1e-10 J over 1000 steps of
/// ω h = 0.1.
#[test]
fn gen_alpha_with_rho_one_conserves_oscillator_energy() {
    let tr = oscillator(1.0, 100.0, "0.01 s", "10 s");
    let e = col(&tr, "e");
    assert!((e[0] - 0.5).abs() < 1e-12, "E0 = {}", e[0]);
    let drift = e.iter().map(|v| (v - e[0]).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-10, "drift {drift}");
}

/// With ρ∞ < 1 a mode far above the step's resolution (ω h = 100) is damped by the theory's
/// amount: mbdc's positions over the first 8 steps equal those of the amplification matrix
/// applied to the start state (x0 = 0.1 m, v0 = 0, a0 = −ω² x0, the consistent start) to
/// 1e-9 of x0 (the Newton tolerance), and the matrix's spectral radius tends to ρ∞ (checked
/// at ω h = 1e6 to 1e-3).
#[test]
fn gen_alpha_damps_high_frequencies_by_the_theoretical_amount() {
    for rho in [0.0, 0.5, 0.8] {
        // ω = 1e4 rad/s, h = 1e-2 s: Ω = 100.
        let tr = oscillator(rho, 1e8, "0.01 s", "0.08 s");
        let x = col(&tr, "x");
        let a = amplification(rho, 100.0);
        let mut s = nalgebra::Vector3::new(0.1, 0.0, -100.0 * 100.0 * 0.1);
        for (n, xn) in x.iter().enumerate().skip(1) {
            s = a * s;
            assert!((xn - s[0]).abs() < 1e-9 * 0.1, "ρ∞ = {rho}, step {n}: x = {xn} vs theory {}", s[0]);
        }
        let radius = amplification(rho, 1e6).complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!((radius - rho).abs() < 1e-3, "spectral radius {radius} vs ρ∞ = {rho}");
    }
}

/// A stiff spring (ω = 2000 rad/s) carries a 0.5 kg bob along a slow pendulum (ω ≈ 3 rad/s).
/// Generalized-α with ρ∞ = 0.8 and h = 5 ms (ω_stiff h = 10) runs in 400 steps and the
/// pendulum angle agrees with DOP853 at rtol 1e-10 (tens of thousands of steps) to 5e-3 rad:
/// the gen-α phase error of the slow mode is ~ ω t (ω h)²/12 ≈ 6 · (0.015)²/12 ≈ 1e-4 rad,
/// and the stiff mode's start transient, damped by the method, moves the slow one by ~ g/ω²
/// of the stiff spring ≈ 2.5e-6 m.
#[test]
fn stiff_system_runs_with_large_implicit_steps() {
    let model = |solver: &str| {
        format!(
            "model Stiff {{
                space = planar
                gravity = [0, -9.81] m/s^2
                body arm: rigid {{ mass = 0.1 kg, inertia = 0.01 kg*m^2, com = [0.5, 0] m }}
                body bob: rigid {{ mass = 0.5 kg, inertia = 1e-3 kg*m^2, at = [1, 0] m }}
                joint pivot: revolute(ground, arm) {{ initial = -30 deg }}
                joint spring: prismatic(arm, bob, axis = [1, 0]) {{ spring = 2e6 N/m }}
                output angle = coordinate(pivot)
            }}
            simulate swing on Stiff {{
                duration = 2 s
                solver = {solver}
                record every 10 ms
            }}"
        )
    };
    let s = compile_text(&model("dop853(rtol = 1e-10, atol = 1e-12)"));
    let ex = run_session(&s, Backend::Interp);
    // BDF2's phase error of the slow mode is ~ ω t (ω h)²/3 ≈ 6 · (0.015)²/3 ≈ 5e-4 rad.
    for (solver, tol) in [("gen_alpha(rho_inf = 0.8, step = 5 ms)", 5e-3), ("bdf(step = 5 ms)", 5e-3)] {
        let s = compile_text(&model(solver));
        let ga = run_session(&s, Backend::Interp);
        assert_eq!(ga.stats.steps, 400);
        assert!(ex.stats.steps > 10 * ga.stats.steps, "explicit took {} steps", ex.stats.steps);
        let (a, b) = (col(&ga, "angle"), col(&ex, "angle"));
        let worst = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(worst < tol, "{solver}: largest angle difference {worst}");
    }
}

/// BDF is L-stable: a mode with ω h = 100 is annihilated, not just damped — after 6 steps
/// of the 1e4 rad/s oscillator at h = 10 ms the amplitude is below 1e-6 of the start (the
/// amplification of BDF2 at Ω = ω h is O(1/Ω)).
#[test]
fn bdf_annihilates_unresolved_stiff_modes() {
    let text = "model Osc {
            space = planar
            gravity = [0, 0] m/s^2
            body m: rigid { mass = 1 kg, inertia = 1 kg*m^2 }
            joint slide: prismatic(ground, m, axis = [1, 0]) { spring = 1e8 N/m, initial = 0.1 m }
            output x = coordinate(slide)
        }
        simulate ring on Osc { duration = 0.1 s, solver = bdf(step = 10 ms), record every 10 ms }";
    let s = compile_text(text);
    let tr = run_session(&s, Backend::Interp);
    let x = col(&tr, "x");
    assert!(x[6..].iter().all(|v| v.abs() < 1e-6 * 0.1), "{x:?}");
}

/// BDF on the four-bar at fixed steps: the loop stays closed at the steps and the crank
/// error against the reference converges at second order (ratio 4 ± 15 % from 1 to 0.5 ms;
/// the backward-Euler start step adds a little first-order error).
#[test]
fn fourbar_under_bdf_is_second_order_with_closed_loop() {
    let base = std::fs::read_to_string(super::common::model("benchmarks/fourbar.mbd")).unwrap();
    let mut errs = Vec::new();
    for h in ["1 ms", "0.5 ms"] {
        let text = base.replace("solver = dop853(rtol = 1e-12, atol = 1e-12)", &format!("solver = bdf(step = {h})"));
        let s = compile_text(&text);
        let (tr, summary) = mbdc::analysis::simulate(&s, 0, Backend::Interp).expect("runs");
        assert!(tr.error.is_none());
        assert!(summary.constraints.unwrap().max_position_drift < 1e-12);
        let c = col(&tr, "crank_angle");
        errs.push((c[c.len() - 1] - 5.59557794).abs());
    }
    let ratio = errs[0] / errs[1];
    assert!((ratio - 4.0).abs() < 0.6, "errors {errs:?}, ratio {ratio}");
}

/// The four-bar under generalized-α at h = 1 ms: the loop stays closed to round-off (index-3
/// constraints are solved exactly each step) and the crank converges at second order to the
/// minimal-coordinate reference 5.59557794 rad (benches/peers RESULTS.md §2): the error ratio
/// between h = 1 ms and 0.5 ms is 4 ± 10 %.
#[test]
fn fourbar_under_gen_alpha_is_second_order_with_closed_loop() {
    let base = std::fs::read_to_string(super::common::model("benchmarks/fourbar.mbd")).unwrap();
    let mut errs = Vec::new();
    for h in ["1 ms", "0.5 ms"] {
        let text = base.replace("solver = dop853(rtol = 1e-12, atol = 1e-12)", &format!("solver = gen_alpha(rho_inf = 0.9, step = {h})"));
        let s = compile_text(&text);
        let (tr, summary) = mbdc::analysis::simulate(&s, 0, Backend::Interp).expect("runs");
        assert!(tr.error.is_none());
        assert!(summary.constraints.unwrap().max_position_drift < 1e-12);
        let c = col(&tr, "crank_angle");
        assert_eq!(tr.times[tr.times.len() - 1], 5.0);
        errs.push((c[c.len() - 1] - 5.59557794).abs());
    }
    let ratio = errs[0] / errs[1];
    assert!((ratio - 4.0).abs() < 0.4, "errors {errs:?}, ratio {ratio}");
}

/// `start = equilibrium` starts a simulation at rest in the static equilibrium: the
/// spring-supported mass then stays where it is (to the integrator's 1e-10 tolerance), under
/// both integrators.
#[test]
fn a_run_started_in_equilibrium_stays_at_rest() {
    for solver in ["dop853(rtol = 1e-10, atol = 1e-12)", "gen_alpha(step = 10 ms)"] {
        let s = compile_text(&format!(
            "model Sag {{
                space = planar
                gravity = [0, -9.81] m/s^2
                body m: rigid {{ mass = 2 kg, inertia = 0.1 kg*m^2 }}
                joint slide: prismatic(ground, m, axis = [0, 1]) {{ spring = 400 N/m, initial = 0.3 m }}
                output y = coordinate(slide)
            }}
            simulate hold on Sag {{ duration = 1 s, start = equilibrium, solver = {solver} }}"
        ));
        let tr = run_session(&s, Backend::Interp);
        for y in col(&tr, "y") {
            assert!((y + 2.0 * 9.81 / 400.0).abs() < 1e-9, "{solver}: y = {y}");
        }
    }
}

/// Generalized-α on a quaternion joint (the heavy top of models/benchmarks/top.mbd, spin
/// 60 rad/s): rotations are updated on their manifold (midpoint rule in the body-axis
/// increments), so the method stays second order — the crown position's error against DOP853
/// at rtol 1e-12 falls 4× (± 15 %) from h = 1 ms to 0.5 ms — and with ρ∞ = 1 the energy is
/// conserved to 1e-6 of its value.
#[test]
fn gen_alpha_integrates_rotations_at_second_order() {
    let base = std::fs::read_to_string(super::common::model("benchmarks/top.mbd")).unwrap();
    assert!(base.contains("solver = dop853(rtol = 1e-12, atol = 1e-12)"));
    let run = |solver: &str| {
        let s = compile_text(&base.replace("solver = dop853(rtol = 1e-12, atol = 1e-12)", solver));
        run_session(&s, Backend::Interp)
    };
    let reference = run("solver = dop853(rtol = 1e-12, atol = 1e-12)");
    let last = |tr: &mbdc::solve::Trajectory| {
        let (x, y) = (col(tr, "crown_position.x"), col(tr, "crown_position.y"));
        (x[x.len() - 1], y[y.len() - 1])
    };
    let r = last(&reference);
    let mut errs = Vec::new();
    for h in ["1 ms", "0.5 ms"] {
        let tr = run(&format!("solver = gen_alpha(rho_inf = 1, step = {h})"));
        let e = col(&tr, "total_energy");
        let drift = e.iter().map(|v| (v - e[0]).abs()).fold(0.0, f64::max);
        assert!(drift < 1e-6 * e[0].abs(), "energy drift {drift} of {}", e[0]);
        let p = last(&tr);
        errs.push(((p.0 - r.0).powi(2) + (p.1 - r.1).powi(2)).sqrt());
    }
    let ratio = errs[0] / errs[1];
    assert!((ratio - 4.0).abs() < 0.6, "errors {errs:?}, ratio {ratio}");
}

/// Static equilibrium with a rigid stop: a 2 kg mass on a 100 N/m spring would sag 0.196 m,
/// but its strut bottoms out at −0.1 m; the equilibrium rests on the stop, whose contact force
/// is the weight less the spring's 10 N (19.62 − 10 = 9.62 N), exactly.
#[test]
fn equilibrium_rests_on_a_rigid_stop() {
    let r = equilibrium_of(
        "model Gear {
            space = planar
            gravity = [0, -9.81] m/s^2
            body m: rigid { mass = 2 kg, inertia = 0.1 kg*m^2 }
            joint strut: prismatic(ground, m, axis = [0, 1]) { spring = 100 N/m, limits = [-0.1, 0.1] m, stop = constraint }
            output height = coordinate(strut)
        }
        equilibrium rest on Gear {}",
    );
    assert!((value(&r.coordinates, "strut") + 0.1).abs() < 1e-12);
    let f = r.constraint_forces.iter().find(|q| q.name == "strut (lower stop)").unwrap();
    assert!((f.value - (2.0 * 9.81 - 10.0)).abs() < 1e-9 && f.unit == "N", "{f:?}");
}

/// A four-bar whose coupler is a point mass (4 kg) on the crank pin: M is singular (turning
/// the coupler about the pin costs nothing) but the loop closure fixes that motion, so the
/// explicit methods refuse it (E0609, tests/ui) and generalized-α integrates the augmented
/// equations, started from the consistent accelerations of [[M, Gᵀ], [G, 0]]. Truth: the
/// physically equivalent mechanism with the 4 kg lumped onto the crank's tip (crank 5 kg,
/// centre of mass at 0.9 m, inertia 0.1 + 1·0.4² + 4·0.1² = 0.3 kg·m² about it) and a
/// nearly weightless coupler (1e-6 kg, 1e-4 kg·m²), whose mass matrix is regular, under
/// DOP853 at rtol 1e-12. They must agree to 1e-5 rad over 2 s at h = 0.5 ms (gen-α's own
/// error on this smooth motion is ~1e-8; the weightless coupler changes it by ~1e-6).
#[test]
fn gen_alpha_runs_a_mechanism_whose_mass_matrix_is_singular() {
    let model = |crank: &str, coupler: &str, solver: &str| {
        format!(
            "model FourBar {{
                space = planar
                gravity = [0, -9.81] m/s^2
                body crank: rigid {{ {crank}, point b = [0, 1] m }}
                body rocker: rigid {{ mass = 2 kg, inertia = 0.7 kg*m^2, at = [4, 0] m, com = [0, 1] m, point c = [0, 2] m }}
                body coupler: rigid {{ {coupler}, at = [0, 1] m }}
                joint a: revolute(ground, crank) {{ initial = -20 deg }}
                joint d: revolute(ground, rocker)
                joint b: revolute(crank.b, coupler)
                joint c: revolute(coupler, rocker.c, at = [4, 2] m)
                output crank_angle = coordinate(a)
            }}
            simulate run on FourBar {{ duration = 2 s, solver = {solver}, record every 10 ms }}"
        )
    };
    let s = compile_text(&model(
        "mass = 5 kg, inertia = 0.3 kg*m^2, com = [0, 0.9] m",
        "mass = 1e-6 kg, inertia = 1e-4 kg*m^2",
        "dop853(rtol = 1e-12, atol = 1e-12)",
    ));
    let reference = run_session(&s, Backend::Interp);
    let s = compile_text(&model(
        "mass = 1 kg, inertia = 0.1 kg*m^2, com = [0, 0.5] m",
        "mass = 4 kg",
        "gen_alpha(rho_inf = 0.9, step = 0.5 ms)",
    ));
    let tr = run_session(&s, Backend::Interp);
    let (c, r) = (col(&tr, "crank_angle"), col(&reference, "crank_angle"));
    let worst = c.iter().zip(&r).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let swing = r.iter().fold(0.0f64, |m, v| m.max((v - r[0]).abs()));
    assert!(swing > 1.0, "the crank swings ({swing} rad)");
    assert!(worst < 1e-5, "largest difference {worst} rad");
}

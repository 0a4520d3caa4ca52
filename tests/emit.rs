//! Snapshots of the generated equations: the equation dump and the emitted Rust of small
//! models. A change here is a change of the equations and must be reviewed.
//!
//! Floats are cut to 6 decimals in snapshots (the last bits of folded constants may differ
//! between platforms' libm); the back-end test checks full-precision agreement instead.

#[path = "common/mod.rs"]
mod common;

use mbdc::driver;

fn built(rel: &str) -> driver::Built {
    let s =
        driver::load(&common::model(rel), &[]).unwrap_or_else(|f| panic!("{}", mbdc::diag::render::to_string(&f.sources, &f.diags.list)));
    driver::build(&s.program, 0, driver::Needs::EQUATIONS).expect("built")
}

fn settings() -> insta::Settings {
    let mut s = insta::Settings::clone_current();
    s.add_filter(r"(\d+\.\d{6})\d+", "$1…");
    s
}

#[test]
fn pendulum_equations() {
    let b = built("benchmarks/pendulum.mbd");
    settings().bind(|| {
        insta::assert_snapshot!("pendulum_dump", driver::equations_text(&b, false));
        insta::assert_snapshot!("pendulum_rust", driver::equations_text(&b, true));
    });
}

#[test]
fn double_pendulum_equations() {
    let b = built("benchmarks/double_pendulum.mbd");
    settings().bind(|| {
        insta::assert_snapshot!("double_pendulum_dump", driver::equations_text(&b, false));
        insta::assert_snapshot!("double_pendulum_rust", driver::equations_text(&b, true));
    });
}

/// A closed loop with a drive: the dump adds the constraint rows Φ, the Jacobian G and the
/// acceleration right-hand side γ; the Rust adds the fused dynamics tape (u̇_f, M, G, γ) and
/// the position-level tape.
#[test]
fn slider_crank_equations() {
    let b = built("benchmarks/slider_crank.mbd");
    settings().bind(|| {
        insta::assert_snapshot!("slider_crank_dump", driver::equations_text(&b, false));
        insta::assert_snapshot!("slider_crank_rust", driver::equations_text(&b, true));
    });
}

/// A flexible body (the flexible pendulum: a pin and 3 cantilever modes): the dump shows the
/// coupled mass matrix M = ∂r/∂u̇ of the floating-frame residual (modal block the identity,
/// rigid–elastic coupling in the first column) and u̇ by the symbolic LDLᵀ.
#[test]
fn flexible_pendulum_equations() {
    let b = built("benchmarks/flexible_pendulum.mbd");
    settings().bind(|| {
        insta::assert_snapshot!("flexible_pendulum_dump", driver::equations_text(&b, false));
    });
}

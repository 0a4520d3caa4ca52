//! The interpreter and the two compiled back ends (Cranelift in-process, rustc) read the same
//! tape and the same op table: on seeded inputs they must agree to the last bit, on every tape
//! of every bundled model, and a whole simulation must write identical results. (The one
//! exception IEEE 754 allows: the sign and payload of a NaN are unspecified, and neither LLVM
//! nor Cranelift preserves them; two NaNs count as equal. With physical parameter values no
//! NaN arises on these inputs anyway.) The Cranelift tests need no Rust toolchain.

#[path = "common/mod.rs"]
mod common;

use mbdc::backend::tape::Tape;
use mbdc::backend::{cranelift, jit, Backend, Compiled, Interpreted, Kernel};

use common::Rng;

/// The bundled models whose tapes are compared: trees, loops (constraint tapes), flexible
/// bodies (modal and beam), runway tables, and the transport aircraft (the longest tapes).
const MODELS: &[&str] = &[
    "benchmarks/pendulum.mbd",
    "benchmarks/double_pendulum.mbd",
    "benchmarks/chain.mbd",
    "benchmarks/top.mbd",
    "benchmarks/tumbling.mbd",
    "benchmarks/flexible_pendulum.mbd",
    "benchmarks/quarter_car.mbd",
    "benchmarks/fourbar.mbd",
    "benchmarks/slider_crank.mbd",
    "benchmarks/squeezer.mbd",
    "benchmarks/spin_up_beam.mbd",
    "transport/transport.mbd",
];

/// Evaluates every tape of every model in [`MODELS`] on 200 seeded inputs (random time,
/// coordinates, speeds, accelerations and multipliers; the model's parameters) with the
/// interpreter and with the kernel `compiled` makes, and demands the same bits.
fn agree_with_interpreter(models: &[&str], compiled: impl Fn(&str, &[&Tape]) -> Vec<Compiled>) {
    let mut rng = Rng(0x9E3779B97F4A7C15);
    for rel in models {
        let s = common::compile(&common::model(rel), &[]);
        let b = s.model(0).unwrap();
        let program = &s.program;
        let params = mbdc::model::param_values(&program.dag, &program.models[0].params, &[]).unwrap();
        let tapes = b.tapes.all();
        let kernels = compiled(&b.model.name, &tapes);
        for (tape, comp) in tapes.iter().zip(&kernels) {
            let interp = Interpreted((*tape).clone());
            let mut wi = vec![0.0; interp.work_len()];
            let mut wc = vec![0.0; comp.work_len()];
            interp.init_work(&mut wi);
            comp.init_work(&mut wc);
            let mut oi = vec![0.0; interp.n_outputs()];
            let mut oc = vec![0.0; comp.n_outputs()];
            let p0 = 1 + tape.layout().nq + 2 * tape.layout().nu;
            for _ in 0..200 {
                let mut input: Vec<f64> = (0..tape.n_inputs()).map(|_| rng.next() * 4.0 - 2.0).collect();
                input[p0..p0 + params.len()].copy_from_slice(&params);
                interp.eval(&input, &mut wi, &mut oi);
                comp.eval(&input, &mut wc, &mut oc);
                for (k, (a, c)) in oi.iter().zip(&oc).enumerate() {
                    assert!(
                        a.to_bits() == c.to_bits() || (a.is_nan() && c.is_nan()),
                        "{rel}, tape {}, output {k}: {a:e} vs {c:e}",
                        tape.name()
                    );
                }
            }
        }
    }
}

#[test]
fn interpreter_and_cranelift_agree_bit_for_bit() {
    agree_with_interpreter(MODELS, |_, tapes| {
        let code = cranelift::compile(tapes).unwrap_or_else(|e| panic!("{e}"));
        tapes.iter().map(|t| Compiled::cranelift(code.clone(), t).unwrap()).collect()
    });
}

#[test]
fn interpreter_and_rustc_build_agree_bit_for_bit() {
    if !common::have_rustc() {
        panic!("rustc is needed for the rustc back end (set RUSTC or put rustc on PATH)");
    }
    // Without the transport: rustc needs half a minute and half a gigabyte for its tapes.
    agree_with_interpreter(&MODELS[..MODELS.len() - 1], |name, tapes| {
        let lib = jit::compile(&mbdc::backend::emit::emit(name, tapes)).unwrap_or_else(|e| panic!("{name}: {e}"));
        tapes.iter().map(|t| Compiled::new(lib.clone(), t).unwrap()).collect()
    });
}

/// The same simulation on the interpreter and on `backend`: the same steps and the same bits.
fn same_simulation(backend: Backend, models: &[&str]) {
    for rel in models {
        let path = common::model(rel);
        let a = common::run(&path, &[], Backend::Interp);
        let b = common::run(&path, &[], backend);
        assert_eq!(a.stats, b.stats, "{rel}: same steps, rejections and evaluations");
        assert_eq!(a.times.len(), b.times.len());
        for (x, y) in a.values.iter().zip(&b.values) {
            assert_eq!(x.to_bits(), y.to_bits(), "{rel}");
        }
    }
}

#[test]
fn simulations_are_identical_on_the_interpreter_and_the_rustc_build() {
    // A rigid chain, and a quarter car over runway tables (profile, roughness) with impacts
    // off: the tables are evaluated by the same source in both back ends.
    same_simulation(Backend::Rustc, &["benchmarks/double_pendulum.mbd", "benchmarks/quarter_car.mbd"]);
}

#[test]
fn simulations_are_identical_on_the_interpreter_and_cranelift() {
    // Also a closed loop (constraint tapes, projection) and the implicit gen-α taxi of the
    // transport over its roughness table (residual and Jacobian tapes).
    same_simulation(
        Backend::Cranelift,
        &["benchmarks/double_pendulum.mbd", "benchmarks/quarter_car.mbd", "benchmarks/fourbar.mbd", "transport/transport.mbd"],
    );
}

/// `mbdc sim --backend cranelift` with no Rust toolchain to be found: the same CSV as the
/// interpreter, and the summary names the back end.
#[test]
fn cranelift_from_the_command_line_needs_no_rustc() {
    let d = std::env::temp_dir().join(format!("mbdc_backends_cli_{}", std::process::id()));
    let run = |backend: &str| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_mbdc"))
            .args(["sim", "models/benchmarks/fourbar.mbd", "-q", "--backend", backend, "-o"])
            .arg(d.join(backend))
            .env("RUSTC", "/nonexistent/rustc")
            .env("PATH", "/nonexistent")
            .env("MBDC_CACHE_DIR", d.join("cache"))
            .current_dir(common::root())
            .output()
            .unwrap();
        assert!(out.status.success(), "{backend}: {}", String::from_utf8_lossy(&out.stderr));
    };
    run("interp");
    run("cranelift");
    let csv = |b: &str| std::fs::read(d.join(b).join("swing.csv")).unwrap();
    assert_eq!(csv("interp"), csv("cranelift"));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("cranelift").join("swing.json")).unwrap()).unwrap();
    assert_eq!(json["backend"], "cranelift");
    // Nothing was cached: Cranelift compiles in-process every run.
    assert!(!d.join("cache").exists());
    let _ = std::fs::remove_dir_all(&d);
}

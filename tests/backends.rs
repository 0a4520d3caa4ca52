//! The interpreter and the compiled back end read the same tape and the same op table: on
//! seeded inputs they must agree to the last bit, on every tape of every bundled model, and a
//! whole simulation must write identical results. (The one exception IEEE 754 allows: the
//! sign and payload of a NaN are unspecified, and LLVM does not preserve them; two NaNs count
//! as equal. With physical parameter values no NaN arises on these inputs anyway.)

#[path = "common/mod.rs"]
mod common;

use mbdc::backend::{jit, Backend, Compiled, Interpreted, Kernel};

/// xorshift64*: a fixed, seeded sequence (no clock, no OS randomness).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545F4914F6CDD1D);
        (v >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
    }
}

#[test]
fn interpreter_and_compiled_code_agree_bit_for_bit() {
    if !common::have_rustc() {
        panic!("rustc is needed for the compiled back end (set RUSTC or put rustc on PATH)");
    }
    let mut rng = Rng(0x9E3779B97F4A7C15);
    for rel in [
        "benchmarks/pendulum.mbd",
        "benchmarks/double_pendulum.mbd",
        "benchmarks/chain.mbd",
        "benchmarks/top.mbd",
        "benchmarks/tumbling.mbd",
        "benchmarks/flexible_pendulum.mbd",
        "benchmarks/quarter_car.mbd",
    ] {
        let s = common::compile(&common::model(rel), &[]);
        let b = s.model(0).unwrap();
        let program = &s.program;
        let params = mbdc::model::param_values(&program.dag, &program.models[0].params, &[]).unwrap();
        let lib = jit::compile(&b.tapes.emit(&b.model.name)).unwrap_or_else(|e| panic!("{rel}: {e}"));
        for tape in [&b.tapes.dynamics, &b.tapes.outputs, &b.tapes.energy] {
            let interp = Interpreted(tape.clone());
            let comp = Compiled::new(lib.clone(), tape).unwrap();
            let mut wi = vec![0.0; interp.work_len()];
            let mut wc = vec![0.0; comp.work_len()];
            interp.init_work(&mut wi);
            comp.init_work(&mut wc);
            let mut oi = vec![0.0; interp.n_outputs()];
            let mut oc = vec![0.0; comp.n_outputs()];
            for _ in 0..200 {
                // Random time, coordinates, speeds and accelerations; the model's parameters.
                let mut input: Vec<f64> = (0..tape.n_inputs()).map(|_| rng.next()).collect();
                let n = input.len();
                input[n - params.len()..].copy_from_slice(&params);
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
fn simulations_are_identical_on_both_back_ends() {
    // A rigid chain, and a quarter car over runway tables (profile, roughness) with impacts
    // off: the tables are evaluated by the same source in both back ends.
    for rel in ["benchmarks/double_pendulum.mbd", "benchmarks/quarter_car.mbd"] {
        let path = common::model(rel);
        let a = common::run(&path, &[], Backend::Interp);
        let b = common::run(&path, &[], Backend::Jit);
        assert_eq!(a.stats, b.stats, "{rel}: same steps, rejections and evaluations");
        assert_eq!(a.times.len(), b.times.len());
        for (x, y) in a.values.iter().zip(&b.values) {
            assert_eq!(x.to_bits(), y.to_bits(), "{rel}");
        }
    }
}

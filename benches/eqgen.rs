//! Equation generation for the N-link chain (benches/peers case 1): the time from model text
//! to the scheduled tapes, i.e. parse + name resolution + checks (`driver::load_text`) and
//! lowering + formulation + tape scheduling (`driver::build`).
//!
//! The model is `models/benchmarks/chain.mbd` with its `const N = 8` line replaced, read at
//! run time so the bench always measures the bundled model as it is now.
//!
//! Run: `cargo bench --bench eqgen` (about 25 s). After the criterion measurements a table
//! prints, for each N, the size of the dynamics tape and the time against sympy/PyDy's
//! `KanesMethod` symbolic formation (benches/peers/RESULTS.md, case 1: 0.0578 s at N = 2,
//! 0.562 s at N = 8; it was not measured at other N). Targets: 1000x faster than sympy at
//! N = 8, N = 64 in under 1 s.

use criterion::{BenchmarkId, Criterion};
use mbdc::driver::{Built, Session};
use std::collections::BTreeMap;
use std::hint::black_box;
use std::sync::Mutex;
use std::time::{Duration, Instant};

const SIZES: [usize; 6] = [2, 4, 8, 16, 32, 64];

/// sympy `KanesMethod` + `kanes_equations` median time (s) from benches/peers/RESULTS.md.
fn sympy_time(n: usize) -> Option<f64> {
    match n {
        2 => Some(0.0578),
        8 => Some(0.562),
        _ => None,
    }
}

/// The chain model with `const N = n`.
fn chain_text(n: usize) -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/benchmarks/chain.mbd");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    // Replace the whole line, so a failure to find it is loud rather than a silent N = 8 run.
    let mut found = false;
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if l.trim_start().starts_with("const N =") {
                found = true;
                format!("const N = {n}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(found, "no `const N = ...` line in {path}");
    out.join("\n") + "\n"
}

/// Compiles the chain model; panics with the rendered diagnostics if it does not compile, so
/// a broken model cannot be "benchmarked" as a fast failure.
fn load(text: &str) -> Session {
    mbdc::driver::load_text("chain.mbd", text, &[])
        .unwrap_or_else(|f| panic!("chain model does not compile:\n{}", mbdc::diag::render::to_string(&f.sources, &f.diags.list)))
}

/// Builds the (only) model of a loaded session (the derivative tapes, as `mbdc eqs`).
fn build(session: &Session) -> Built {
    mbdc::driver::build(&session.program, 0, mbdc::driver::Needs::EQUATIONS)
        .unwrap_or_else(|d| panic!("chain model does not build:\n{}", mbdc::diag::render::to_string(&session.sources, &d.list)))
}

/// Per-iteration times (s) of one criterion batch: total, load_text, build.
type Batch = (f64, f64, f64);

/// Every batch criterion ran (warm-up included), by N, so the summary table reports the same
/// measurements as criterion instead of timing again.
static BATCHES: Mutex<BTreeMap<usize, Vec<Batch>>> = Mutex::new(BTreeMap::new());

fn bench_eqgen(c: &mut Criterion) {
    let mut group = c.benchmark_group("eqgen_chain");
    for &n in &SIZES {
        let text = chain_text(n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &text, |b, text| {
            // What `b.iter(|| build(&load(text)))` measures, with the two phases timed too.
            b.iter_custom(|iters| {
                let (mut t_load, mut t_build) = (Duration::ZERO, Duration::ZERO);
                let start = Instant::now();
                for _ in 0..iters {
                    let t0 = Instant::now();
                    let session = load(black_box(text));
                    let t1 = Instant::now();
                    let built = build(&session);
                    t_load += t1 - t0;
                    t_build += t1.elapsed();
                    black_box(&built);
                    // dropping `built` and `session` counts in the total, as in a real compile
                }
                let total = start.elapsed();
                let k = iters as f64;
                let batch = (total.as_secs_f64() / k, t_load.as_secs_f64() / k, t_build.as_secs_f64() / k);
                BATCHES.lock().unwrap().entry(n).or_default().push(batch);
                total
            })
        });
    }
    group.finish();
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn print_summary() {
    let batches = BATCHES.lock().unwrap();
    println!();
    println!("Equation generation, chain model: median over criterion's batches of the time per iteration");
    println!("(load = parse + resolution + checks, build = lower + formulate + tapes; total also frees both)");
    println!("| N | dynamics tape ops | ops / N | total ms | load ms | build ms | sympy KanesMethod s | speed-up vs sympy |");
    println!("|---|---|---|---|---|---|---|---|");
    let mut verdicts = Vec::new();
    for &n in &SIZES {
        let Some(b) = batches.get(&n) else { continue }; // filtered out on the command line
        let ops = build(&load(&chain_text(n))).tapes.dynamics.instrs().len();
        let total = median(b.iter().map(|x| x.0).collect());
        let t_load = median(b.iter().map(|x| x.1).collect());
        let t_build = median(b.iter().map(|x| x.2).collect());
        let speedup = sympy_time(n).map(|s| s / total);
        let (sympy, ratio) = match (sympy_time(n), speedup) {
            (Some(s), Some(r)) => (format!("{s}"), format!("{r:.0}x")),
            _ => ("-".to_string(), "-".to_string()),
        };
        println!(
            "| {n} | {ops} | {:.1} | {:.3} | {:.3} | {:.3} | {sympy} | {ratio} |",
            ops as f64 / n as f64,
            total * 1e3,
            t_load * 1e3,
            t_build * 1e3
        );
        match n {
            8 => verdicts.push(format!("N = 8: {:.0}x faster than sympy (target >= 1000x)", speedup.unwrap_or(f64::NAN))),
            64 => verdicts.push(format!("N = 64: {:.1} ms (target < 1000 ms)", total * 1e3)),
            _ => {}
        }
    }
    println!("{}", verdicts.join("; "));
}

fn main() {
    // Short measurements: the whole bench should take well under a minute on 2 cores.
    // Command-line options (e.g. `--measurement-time 10`) still override these.
    let mut c = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(20)
        .configure_from_args();
    bench_eqgen(&mut c);
    c.final_summary();
    // `cargo bench` passes `--bench`; without it (`cargo test --benches`) criterion runs each
    // bench once as a smoke test, and a timing table of single runs would mean nothing.
    let args: Vec<String> = std::env::args().collect();
    let benchmarking = args.iter().any(|a| a == "--bench") && !args.iter().any(|a| a == "--test" || a == "--list");
    if benchmarking {
        print_summary();
    }
}

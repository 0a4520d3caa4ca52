//! Load-case sweeps: the designs' cases, the result table against closed forms, parallel runs
//! equal to serial ones bit for bit, resuming a cut table, failed cases, shards.

mod common;
use common::{num, rows};

use std::path::{Path, PathBuf};
use std::process::Command;

fn mbdc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mbdc")).args(args).current_dir(common::root()).output().expect("run mbdc")
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbdc-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A mass on a spring, released from x0 at rest: x(t) = x0 cos(√(k/m) t).
const OSCILLATOR: &str = "model Oscillator {
    gravity = [0, 0, 0] m/s^2
    param k = 100 N/m
    param m = 1 kg
    param x0 = 0.1 m
    body bob: rigid { mass = m, inertia = [1, 1, 1] kg*m^2 }
    joint slide: prismatic(ground, bob, axis = x)
    spring_damper spring on slide { k = k }
    output travel = coordinate(slide)
    output v = rate(slide)
    // Not finite once x < −5 cm: a case released from 10 cm fails (E0616).
    output stretch = ln(1 + coordinate(slide) / 0.05 m)
}
simulate ring on Oscillator {
    duration = 0.5 s
    record every 0.1 ms
    rtol = 1e-11
    atol = 1e-13
    initial slide = x0
}
";

/// Writes the oscillator with `sweep` after it; returns the file.
fn write_model(dir: &Path, sweep: &str) -> PathBuf {
    let f = dir.join("osc.mbd");
    std::fs::write(&f, format!("{OSCILLATOR}{sweep}\n")).unwrap();
    f
}

/// Runs `mbdc sweep` and returns (stdout + stderr, success).
fn sweep(file: &Path, out: &Path, extra: &[&str]) -> (String, bool) {
    let mut args = vec!["sweep", file.to_str().unwrap(), "-o", out.to_str().unwrap(), "--backend", "interp"];
    args.extend(extra);
    let o = mbdc(&args);
    (format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr)), o.status.success())
}

/// A sweep of the stiffness: each row's results equal the closed form of the undamped
/// oscillator x(t) = x0 cos(ωt), ω = √(k/m) (any dynamics text, e.g. Meirovitch, Elements of
/// Vibration Analysis, 1986, §1.2): the first minimum at half the period π√(m/k), within the
/// 0.1 ms recording interval; x(0.3 s) = x0 cos(0.3 ω) to 1e-8 m (integrated at rtol 1e-11,
/// atol 1e-13 over fewer than 5 periods); final(travel) the last sample, at 0.5 s.
#[test]
fn a_stiffness_sweep_gives_the_closed_form_period() {
    let d = tmpdir("period");
    let f = write_model(
        &d,
        "sweep stiff on ring {
    grid = { k = [100, 200, 400] N/m, m = [1, 2] kg }
    results = { half_period = time_of_min(travel), low = min(travel), mid = at(travel, 0.3 s), last = final(travel) }
}",
    );
    let (msg, ok) = sweep(&f, &d.join("out"), &[]);
    assert!(ok, "{msg}");
    let t = rows(&d.join("out/stiff.csv"));
    assert_eq!(t[0], ["case", "name", "k [N/m]", "m [kg]", "half_period [s]", "low [m]", "mid [m]", "last [m]", "status"]);
    assert_eq!(t.len(), 7);
    // The first parameter varies slowest.
    let expect = [(100.0, 1.0), (100.0, 2.0), (200.0, 1.0), (200.0, 2.0), (400.0, 1.0), (400.0, 2.0)];
    for (row, (k, m)) in t[1..].iter().zip(expect) {
        assert_eq!((num(&row[2]), num(&row[3])), (k, m));
        assert_eq!(row[8], "ok");
        let w = f64::sqrt(k / m);
        let half = std::f64::consts::PI / w;
        assert!((num(&row[4]) - half).abs() <= 0.5e-4 + 1e-12, "{row:?}: half period {half}");
        // Between samples Δ = 0.1 ms apart, the sampled extreme and the linear interpolation
        // miss the curve by at most x0·ω²·Δ²/8 (the curvature bound of linear interpolation).
        let sampling = 0.1 * w * w * 1e-8 / 8.0;
        assert!((num(&row[5]) + 0.1).abs() < sampling + 1e-9, "{row:?}");
        assert!((num(&row[6]) - 0.1 * (0.3 * w).cos()).abs() < sampling + 1e-9, "{row:?}");
        assert!((num(&row[7]) - 0.1 * (0.5 * w).cos()).abs() < 1e-8, "{row:?}");
    }
    assert_eq!(t[1][1], "1.1");
    assert_eq!(t[6][1], "3.2");
    // The envelope: the smallest x(0.3 s) with the case that gave it.
    let env = rows(&d.join("out/stiff_envelope.csv"));
    assert_eq!(env[0], ["quantity", "min", "case_of_min", "max", "case_of_max", "cases"]);
    let mid: Vec<f64> = t[1..].iter().map(|r| num(&r[6])).collect();
    let lo = mid.iter().cloned().fold(f64::INFINITY, f64::min);
    let arg = mid.iter().position(|&v| v == lo).unwrap() + 1;
    assert_eq!(env[3][..3], ["mid [m]".to_string(), lo.to_string(), arg.to_string()]);
    let arrow = std::fs::read(d.join("out/stiff.arrow")).unwrap();
    assert_eq!(&arrow[..6], b"ARROW1");
}

/// The parallel table equals the serial one byte for byte, and so do the envelope and the
/// Arrow file; the compiled back end gives the interpreter's bits.
#[test]
fn parallel_equals_serial_bit_for_bit() {
    let d = tmpdir("parallel");
    let f = write_model(
        &d,
        "sweep scatter on ring {
    latin_hypercube = { samples = 12, seed = 3, k = uniform(50 N/m, 500 N/m), x0 = normal(0.1 m, 0.01 m) }
    results = { peak = max(v), t_peak = time_of_max(v), last = final(travel) }
}",
    );
    let (msg, ok) = sweep(&f, &d.join("serial"), &["--jobs", "1"]);
    assert!(ok, "{msg}");
    let (msg, ok) = sweep(&f, &d.join("parallel"), &["--jobs", "2"]);
    assert!(ok, "{msg}");
    assert!(msg.contains("on 2 threads"), "{msg}");
    let o = mbdc(&["sweep", f.to_str().unwrap(), "-o", d.join("cranelift").to_str().unwrap(), "--backend", "cranelift", "-j", "2"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for file in ["scatter.csv", "scatter_envelope.csv", "scatter.arrow"] {
        let serial = std::fs::read(d.join("serial").join(file)).unwrap();
        assert_eq!(serial, std::fs::read(d.join("parallel").join(file)).unwrap(), "{file}");
        assert_eq!(serial, std::fs::read(d.join("cranelift").join(file)).unwrap(), "{file}");
    }
}

/// A table cut by a kill (two complete rows and half a row) is completed to the same table;
/// a rerun of a complete table runs nothing; a table of another design is refused (E0705).
#[test]
fn a_cut_table_resumes_to_the_same_table() {
    let d = tmpdir("resume");
    let f = write_model(&d, "sweep stiff on ring { grid = { k = linspace(100 N/m, 400 N/m, 5) }, results = { low = min(travel) } }");
    let (msg, ok) = sweep(&f, &d.join("full"), &[]);
    assert!(ok, "{msg}");
    let full = std::fs::read_to_string(d.join("full/stiff.csv")).unwrap();
    let lines: Vec<&str> = full.lines().collect();
    let cut = format!("{}\n{}\n{}\n{}", lines[0], lines[1], lines[2], &lines[3][..lines[3].len() / 2]);
    std::fs::create_dir_all(d.join("cut")).unwrap();
    std::fs::write(d.join("cut/stiff.csv"), cut).unwrap();
    let (msg, ok) = sweep(&f, &d.join("cut"), &[]);
    assert!(ok, "{msg}");
    assert!(msg.contains("5 cases, 3 run in"), "{msg}");
    assert!(msg.contains("2 already in the table"), "{msg}");
    assert_eq!(std::fs::read_to_string(d.join("cut/stiff.csv")).unwrap(), full);
    assert_eq!(std::fs::read(d.join("cut/stiff.arrow")).unwrap(), std::fs::read(d.join("full/stiff.arrow")).unwrap());
    let (msg, ok) = sweep(&f, &d.join("cut"), &[]);
    assert!(ok && msg.contains("0 run in") && msg.contains("5 already in the table"), "{msg}");
    // Another design into the same directory.
    let g = write_model(&d, "sweep stiff on ring { grid = { k = linspace(100 N/m, 400 N/m, 4) }, results = { low = min(travel) } }");
    let (msg, ok) = sweep(&g, &d.join("cut"), &[]);
    assert!(!ok && msg.contains("E0705"), "{msg}");
}

/// A case the model refuses (a zero mass, E0401) and a case whose output stops being finite
/// (E0616) are rows with
/// their codes and no results; the other cases run and the sweep succeeds with W0601.
#[test]
fn a_failed_case_is_recorded_with_its_code() {
    let d = tmpdir("failed");
    let f = write_model(
        &d,
        "sweep masses on ring {
    list = { m = [1, 0, 2] kg, x0 = [0.01, 0.01, 0.1] m }
    results = { low = min(travel), last = final(stretch) }
}",
    );
    let (msg, ok) = sweep(&f, &d.join("out"), &["--jobs", "2"]);
    assert!(ok, "{msg}");
    assert!(msg.contains("W0601") && msg.contains("case 2 (`2`) failed with E0401"), "{msg}");
    let t = rows(&d.join("out/masses.csv"));
    assert_eq!(t[1].last().unwrap(), "ok");
    assert_eq!(t[2][4..], ["", "", "E0401"]);
    assert_eq!(t[3][4..], ["", "", "E0616"], "ln of a negative number from 10 cm");
    // The envelope counts the cases that gave values.
    let env = rows(&d.join("out/masses_envelope.csv"));
    assert_eq!(env[1].last().unwrap(), "1");
}

/// Cases from a CSV file keep the file's names; shards split the cases in contiguous slices
/// whose rows, put together, are the full table's, and `--collect` merges them into it.
#[test]
fn case_files_and_shards() {
    let d = tmpdir("file");
    std::fs::write(
        d.join("cases.csv"),
        "# measured springs\ncase, k [N/m], x0\nsoft, 50, 0.1\nmid, 150, 0.2\nstiff, 450, 0.05\nvery, 900, 0.01\n",
    )
    .unwrap();
    let f = write_model(&d, "sweep bench on ring { file = \"cases.csv\", results = { low = min(travel) } }");
    let (msg, ok) = sweep(&f, &d.join("out"), &[]);
    assert!(ok, "{msg}");
    let t = rows(&d.join("out/bench.csv"));
    let names: Vec<&str> = t[1..].iter().map(|r| r[1].as_str()).collect();
    assert_eq!(names, ["soft", "mid", "stiff", "very"]);
    for r in &t[1..] {
        assert!((num(&r[4]) + num(&r[3])).abs() < 1e-8, "min(travel) = −x0: {r:?}");
    }
    let full = std::fs::read_to_string(d.join("out/bench.csv")).unwrap();
    let mut joined = String::new();
    for i in 1..=3 {
        let shard = format!("{i}/3");
        let (msg, ok) = sweep(&f, &d.join("shards"), &["--shard", &shard]);
        assert!(ok, "{msg}");
        let text = std::fs::read_to_string(d.join(format!("shards/bench.shard-{i}-of-3.csv"))).unwrap();
        let (header, body) = text.split_once('\n').unwrap();
        if i == 1 {
            joined.push_str(header);
            joined.push('\n');
        }
        joined.push_str(body);
    }
    assert_eq!(joined, full);
    // Collecting the shards gives the table of the run on one machine, byte for byte; without
    // one shard it names the missing file (E0706).
    let (msg, ok) = sweep(&f, &d.join("shards"), &["--collect"]);
    assert!(ok && msg.contains("4 cases collected from 3 shards"), "{msg}");
    for file in ["bench.csv", "bench_envelope.csv", "bench.arrow"] {
        assert_eq!(std::fs::read(d.join("shards").join(file)).unwrap(), std::fs::read(d.join("out").join(file)).unwrap(), "{file}");
    }
    std::fs::remove_file(d.join("shards/bench.shard-2-of-3.csv")).unwrap();
    let (msg, ok) = sweep(&f, &d.join("shards"), &["--collect"]);
    assert!(!ok && msg.contains("E0706") && msg.contains("bench.shard-2-of-3.csv"), "{msg}");
}

/// An equilibrium sweep: the static deflection of a mass on a spring under gravity along the
/// slide is −m g / k (Hooke's law).
#[test]
fn an_equilibrium_sweep_gives_the_static_deflection() {
    let d = tmpdir("statics");
    let f = d.join("hang.mbd");
    std::fs::write(
        &f,
        "model Hang {
    gravity = [-9.81, 0, 0] m/s^2
    param k = 100 N/m
    param m = 1 kg
    body bob: rigid { mass = m, inertia = [1, 1, 1] kg*m^2 }
    joint slide: prismatic(ground, bob, axis = x)
    spring_damper spring on slide { k = k }
    output travel = coordinate(slide)
}
equilibrium rest on Hang { }
sweep loads on rest { grid = { k = [100, 1000] N/m, m = [1, 3] kg }, results = { sag = value(travel) } }
",
    )
    .unwrap();
    let (msg, ok) = sweep(&f, &d.join("out"), &[]);
    assert!(ok, "{msg}");
    let t = rows(&d.join("out/loads.csv"));
    assert_eq!(t.len(), 5);
    for r in &t[1..] {
        let (k, m) = (num(&r[2]), num(&r[3]));
        assert!((num(&r[4]) + m * 9.81 / k).abs() < 1e-9, "{r:?}");
    }
}

/// The designs' cases as the elaborator makes them: a Monte-Carlo design is the same for the
/// same seed and another for another seed; a Latin hypercube has one sample in each of its
/// strata of every parameter (uniform: equal intervals of the range).
#[test]
fn random_designs_are_seeded_and_stratified() {
    let cases = |seed: u32, design: &str| {
        let text = format!("{OSCILLATOR}sweep s on ring {{ {design} = {{ samples = 20, seed = {seed}, k = uniform(100 N/m, 300 N/m), m = normal(2 kg, 0.1 kg) }}, results = {{ low = min(travel) }} }}");
        let c = common::compile_text(&text);
        let a = c.program.analyses.iter().find(|a| a.name == "s").unwrap();
        let mbdc::sema::hir::AnalysisKind::Sweep(s) = &a.kind else { panic!("not a sweep") };
        s.cases.iter().map(|c| c.values.clone()).collect::<Vec<_>>()
    };
    assert_eq!(cases(5, "monte_carlo"), cases(5, "monte_carlo"));
    assert_ne!(cases(5, "monte_carlo"), cases(6, "monte_carlo"));
    let lhs = cases(5, "latin_hypercube");
    let mut hit = [0; 20];
    for c in &lhs {
        hit[((c[0] - 100.0) / 200.0 * 20.0).floor() as usize] += 1;
    }
    assert_eq!(hit, [1; 20]);
}

/// The transport's touch-down sweep (models/transport/landing_sweep.mbd, 12 cases): every
/// case runs; at each mass and pitch the peak main-gear load grows with the sink rate (the
/// gear must absorb ½ m v² more, over a stroke that stays within its travel, 0.5 m); the
/// envelope's largest load is the table's, with its case.
#[test]
fn the_transport_landing_sweep_gives_the_gear_load_envelope() {
    let d = tmpdir("transport");
    let o = mbdc(&["sweep", "models/transport/landing_sweep.mbd", "-o", d.to_str().unwrap(), "--backend", "cranelift"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = rows(&d.join("landings.csv"));
    assert_eq!(t.len(), 13);
    let col = |name: &str| t[0].iter().position(|h| h.starts_with(name)).unwrap();
    let (sink, mass, pitch, load, stroke) = (col("sink_rate"), col("centre_mass"), col("pitch0"), col("main_load"), col("main_stroke"));
    assert!(t[1..].iter().all(|r| r.last().unwrap() == "ok"), "{t:?}");
    for r in &t[1..] {
        assert!(num(&r[stroke]) > 0.0 && num(&r[stroke]) <= 0.5 + 1e-3, "{r:?}");
    }
    // The grid's order: sink rate slowest, then mass, then pitch (4 cases per sink rate).
    for k in 1..=4 {
        let loads: Vec<f64> = (0..3).map(|s| num(&t[k + 4 * s][load])).collect();
        assert_eq!(t[k][mass], t[k + 4][mass]);
        assert_eq!(t[k][pitch], t[k + 8][pitch]);
        assert!(num(&t[k][sink]) < num(&t[k + 4][sink]));
        assert!(loads[0] < loads[1] && loads[1] < loads[2], "case {k}: {loads:?}");
    }
    let env = rows(&d.join("landings_envelope.csv"));
    let e = env.iter().find(|r| r[0].starts_with("main_load")).unwrap();
    let (best, case) =
        t[1..].iter().map(|r| (num(&r[load]), r[0].clone())).fold((f64::MIN, String::new()), |a, b| if b.0 > a.0 { b } else { a });
    assert_eq!((num(&e[3]), e[4].clone()), (best, case));
}

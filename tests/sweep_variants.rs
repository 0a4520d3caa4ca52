//! A sweep over a model's compile-time argument: one build per distinct value, each case's
//! results equal to a separate run of its model variant, and the closed form.

mod common;
use common::{num, rows};

use std::path::PathBuf;

fn mbdc(args: &[&str]) -> std::process::Output {
    common::mbdc(args)
}

fn tmpdir(name: &str) -> PathBuf {
    common::tmpdir("sweep-variants", name)
}

fn run(args: &[&str]) -> String {
    let o = mbdc(args);
    let msg = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "mbdc {args:?}:\n{msg}");
    msg
}

/// A mass of 1 kg on `springs` parallel springs of stiffness k each (a compile-time argument:
/// a `for` loop's bound), released from 10 cm: x(t) = x0 cos(ωt), ω = √(springs·k / m).
const MODEL: &str = "model Osc(springs = 1) {
    gravity = [0, 0, 0] m/s^2
    param k = 100 N/m
    body bob: rigid { mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }
    joint slide: prismatic(ground, bob, axis = x)
    for i in 0..springs {
        spring_damper spring[i] on slide { k = k }
    }
    output travel = coordinate(slide)
}
simulate ring on Osc { duration = 0.5 s, record every 0.1 ms, rtol = 1e-11, atol = 1e-13, initial slide = 0.1 m }
simulate ring_2 on Osc(springs = 2) { duration = 0.5 s, record every 0.1 ms, rtol = 1e-11, atol = 1e-13, initial slide = 0.1 m }
simulate ring_4 on Osc(springs = 4) { duration = 0.5 s, record every 0.1 ms, rtol = 1e-11, atol = 1e-13, initial slide = 0.1 m }
sweep counts on ring {
    grid = { springs = [1, 2, 4, 2], k = [100, 200] N/m }
    results = { mid = at(travel, 0.3 s), last = final(travel), low = min(travel) }
}
";

/// Eight cases over three distinct spring counts: three builds (the repeated 2 shares its
/// build), the argument a column of the table; every row equal to the bits of `mbdc sim` of
/// the variant's own analysis with `--set k=…`, and x(0.5 s) = x0 cos(0.5 ω) to 1e-8 m
/// (integrated at rtol 1e-11 over fewer than 5 periods, as tests/sweep.rs).
#[test]
fn a_swept_argument_builds_each_value_once_and_equals_its_variant() {
    let d = tmpdir("springs");
    let f = d.join("osc.mbd");
    std::fs::write(&f, MODEL).unwrap();
    let out = d.join("sweep");
    let msg = run(&["sweep", f.to_str().unwrap(), "--analysis", "counts", "-o", out.to_str().unwrap(), "--backend", "interp"]);
    assert!(msg.contains("3 builds of the model, one per distinct value of its swept arguments"), "{msg}");
    assert!(
        msg.contains("Osc (2 cases") && msg.contains("Osc(springs = 2) (4 cases") && msg.contains("Osc(springs = 4) (2 cases"),
        "{msg}"
    );
    let t = rows(&out.join("counts.csv"));
    assert_eq!(t[0], ["case", "name", "k [N/m]", "springs", "mid [m]", "last [m]", "low [m]", "status"]);
    assert_eq!(t.len(), 9);
    for row in &t[1..] {
        assert_eq!(row[7], "ok", "{row:?}");
        let (k, n) = (num(&row[2]), num(&row[3]));
        let w = (n * k).sqrt();
        assert!((num(&row[5]) - 0.1 * (0.5 * w).cos()).abs() < 1e-8, "{row:?}");
        // The same case as its own analysis on the variant.
        let analysis = match n as usize {
            1 => "ring",
            2 => "ring_2",
            _ => "ring_4",
        };
        let plain = d.join(format!("plain-{}", row[0]));
        let set = format!("k={} N/m", row[2]);
        run(&["sim", f.to_str().unwrap(), "--analysis", analysis, "-o", plain.to_str().unwrap(), "--backend", "interp", "--set", &set]);
        let csv = rows(&plain.join(format!("{analysis}.csv")));
        let col = csv[0].iter().position(|h| h.starts_with("travel")).unwrap();
        let last = num(&csv[csv.len() - 1][col]);
        assert_eq!(num(&row[5]), last, "{row:?}: final sample of {analysis}");
        let low = csv[1..].iter().map(|r| num(&r[col])).fold(f64::INFINITY, f64::min);
        assert_eq!(num(&row[6]), low, "{row:?}: smallest sample of {analysis}");
    }
}

/// Wrong value types: numbers for a boolean argument and booleans for a number are E0712;
/// a sampled design cannot take an argument (E0309).
#[test]
fn a_wrong_value_type_for_an_argument_is_refused() {
    let d = tmpdir("types");
    let f = d.join("bad.mbd");
    std::fs::write(
        &f,
        "model Osc(springs = 1, damped = false) {
    gravity = [0, 0, 0] m/s^2
    param k = 100 N/m
    body bob: rigid { mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }
    joint slide: prismatic(ground, bob, axis = x)
    for i in 0..springs {
        spring_damper spring[i] on slide { k = k, c = if damped { 1 N*s/m } else { 0 N*s/m } }
    }
    output travel = coordinate(slide)
}
simulate ring on Osc { duration = 0.5 s, initial slide = 0.1 m }
sweep a on ring {
    grid = { damped = [1, 2] }
    results = { low = min(travel) }
}
sweep b on ring {
    grid = { springs = [true, false] }
    results = { low = min(travel) }
}
sweep c on ring {
    monte_carlo = { samples = 4, springs = uniform(1, 3) }
    results = { low = min(travel) }
}
",
    )
    .unwrap();
    let o = mbdc(&["check", f.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert_eq!(err.matches("error[E0712]").count(), 2, "{err}");
    assert!(err.contains("argument `damped` of model `Osc` is a boolean"), "{err}");
    assert!(err.contains("argument `springs` of model `Osc` is a dimensionless number"), "{err}");
    assert!(err.contains("error[E0309]"), "{err}");
}

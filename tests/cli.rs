//! The command line: exit codes, message formats, result files, refusal of non-models.

#[path = "common/mod.rs"]
mod common;

use std::process::Command;

fn mbdc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mbdc")).args(args).current_dir(common::root()).output().expect("run mbdc")
}

/// A hub turning at the speed `W` with a lag arm on a spring, a torque input on the lag and
/// two outputs: the rotor of the linear, Campbell and Floquet cases.
const ROTOR: &str = "model R {
    gravity = [0, 0, 0] m/s^2
    param W = 0 rad/s
    body hub: rigid { mass = 10 kg, inertia = [1, 1, 2] kg*m^2 }
    joint shaft: revolute(ground, hub, axis = z) { speed = W }
    body arm: rigid { mass = 1 kg, inertia = [0.01, 0.01, 0.01] kg*m^2, at = [1, 0, 0] m }
    joint lag: revolute(hub, arm, at = [0.2, 0, 0] m, axis = z) { spring = 40 N*m/rad }
    input kick = torque(lag)
    output angle = coordinate(lag)
    output acc = acceleration(arm).y
}
";

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("mbdc-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn check_accepts_bundled_models() {
    let out = mbdc(&["check", "--verbose", "models/benchmarks/pendulum.mbd", "models/benchmarks/chain.mbd"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("8 degrees of freedom (Grübler count 8)"), "{err}");
}

#[test]
fn check_reports_errors_with_exit_code_1_and_json_lines() {
    let out = mbdc(&["check", "--message-format", "json", "tests/ui/topology/many_errors.mbd"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty(), "the diagnostics go to stderr, and nothing else is printed");
    let text = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).expect("one JSON object per line")).collect();
    let errors: Vec<&str> = lines.iter().filter(|v| v["severity"] == "error").map(|v| v["code"].as_str().unwrap()).collect();
    assert_eq!(errors, ["E0301", "E0206", "E0201", "E0217"]);
    // Completeness warnings wait until the errors are fixed.
    assert!(lines.iter().all(|v| v["code"] != "W0402"));
    let d = tmpdir("json-warning");
    let f = d.join("weightless.mbd");
    std::fs::write(&f, "model M {\n    body b: rigid { mass = 1 kg, inertia = [1, 1, 1] kg*m^2 }\n    joint j: spherical(ground, b)\n    output w = angular_velocity(b)\n}\n").unwrap();
    let out = mbdc(&["check", "--message-format", "json", f.to_str().unwrap()]);
    assert!(out.status.success(), "warnings alone do not fail a check");
    let v: serde_json::Value = serde_json::from_str(String::from_utf8_lossy(&out.stderr).lines().next().unwrap()).unwrap();
    assert_eq!((v["code"].as_str(), v["severity"].as_str(), v["line"].as_u64()), (Some("W0402"), Some("warning"), Some(1)));
    let first = &lines[0];
    assert_eq!(first["severity"], "error");
    assert_eq!(first["line"], 6);
    assert_eq!(first["column"], 16);
    assert!(first["file"].as_str().unwrap().ends_with("many_errors.mbd"));
    assert!(first["message"].as_str().unwrap().contains("expected a mass"));
    // The byte range and every label: the primary label is the span.
    let (start, end) = (first["span"]["start"].as_u64().unwrap(), first["span"]["end"].as_u64().unwrap());
    let text = std::fs::read_to_string(common::root().join("tests/ui/topology/many_errors.mbd")).unwrap();
    let line_start = text.split('\n').take(5).map(|l| l.len() + 1).sum::<usize>() as u64;
    assert_eq!(start, line_start + 15, "column 16 of line 6");
    assert!(end > start);
    let labels = first["labels"].as_array().unwrap();
    let primary: Vec<&serde_json::Value> = labels.iter().filter(|l| l["primary"] == true).collect();
    assert_eq!(primary.len(), 1);
    assert_eq!((primary[0]["start"].as_u64(), primary[0]["line"].as_u64()), (Some(start), Some(6)));
}

/// Parses every line of a command's stderr as JSON (`--message-format json`): it must hold
/// nothing else.
fn json_lines(out: &std::process::Output) -> Vec<serde_json::Value> {
    let err = String::from_utf8_lossy(&out.stderr);
    err.lines().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not a JSON line ({e}): {l}\n{err}"))).collect()
}

#[test]
fn every_command_prints_json_diagnostics_with_message_format_json() {
    let d = tmpdir("json-every");
    let bad = d.join("bad.mbd");
    std::fs::write(&bad, "model M {\n    body b: rigid { mass = 1 kg, inertia = [1, 1, 1] kg*m^2, colour = 2 }\n}\n").unwrap();
    let broken = d.join("broken.mbd");
    std::fs::write(&broken, "model M {\n    a = \n}\n").unwrap();
    let bad = bad.to_str().unwrap();
    let out_dir = d.join("out");
    let out_dir = out_dir.to_str().unwrap();
    let cases: [(&[&str], &str); 7] = [
        (&["check", bad], "E0206"),
        (&["sim", bad, "-o", out_dir], "E0206"),
        (&["eqs", bad], "E0206"),
        (&["modes", bad, "-o", out_dir], "E0206"),
        (&["linearize", bad, "-o", out_dir], "E0206"),
        (&["fmt", broken.to_str().unwrap()], "E0101"),
        (&["fmt", "--check", "tests/ui/syntax/misspelled_statement_keyword.mbd"], "E0101"),
    ];
    for (args, code) in cases {
        let mut all = args.to_vec();
        all.extend(["--message-format", "json"]);
        let out = mbdc(&all);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let lines = json_lines(&out);
        assert!(lines.iter().any(|v| v["code"] == code && v["severity"] == "error" && v["line"].is_u64()), "{args:?}: {lines:?}");
    }
    // A run's summary goes to stdout then, and stderr stays JSON.
    let ok = d.join("ok.mbd");
    std::fs::write(&ok, format!("{ROTOR}\nsimulate spin on R {{ duration = 0.1 s }}\n")).unwrap();
    let out = mbdc(&["sim", ok.to_str().unwrap(), "-o", out_dir, "--message-format", "json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines = json_lines(&out);
    assert!(lines.iter().all(|v| v["severity"] == "warning"), "{lines:?}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("spin"), "{}", String::from_utf8_lossy(&out.stdout));
}

#[test]
fn fmt_rewrites_files_in_place_and_check_reports_unformatted_ones() {
    let d = tmpdir("fmt");
    let f = d.join("m.mbd");
    let messy = "model M{ param l=2 m; body b : rigid {mass=1kg} // the bob\n}\n";
    std::fs::write(&f, messy).unwrap();
    let path = f.to_str().unwrap();
    // --check: exit 1, the file named with the first line that differs, nothing written.
    let out = mbdc(&["fmt", "--check", d.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("error[E0704]") && err.contains("m.mbd` is not formatted") && err.contains(":1:1"), "{err}");
    assert_eq!(std::fs::read_to_string(&f).unwrap(), messy);
    // Without --check: rewritten, and then --check passes.
    let out = mbdc(&["fmt", path]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let formatted = "model M {\n    param l = 2 m\n    body b: rigid {\n        mass = 1 kg\n    } // the bob\n}\n";
    assert_eq!(std::fs::read_to_string(&f).unwrap(), formatted);
    assert!(mbdc(&["fmt", "--check", path]).status.success());
    let leftovers: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(leftovers.len(), 1, "no temporary file left: {leftovers:?}");
    // A file that does not parse: its syntax error, exit 1, the file untouched.
    let broken = "model M {\n    a = \n}\n";
    std::fs::write(&f, broken).unwrap();
    let out = mbdc(&["fmt", path]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("error[E0101]"));
    assert_eq!(std::fs::read_to_string(&f).unwrap(), broken);
}

#[test]
fn explain_prints_a_codes_section_and_refuses_unknown_codes() {
    let out = mbdc(&["explain", "E0301"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("## E0301 — dimension mismatch\n"), "{text}");
    assert!(text.contains("**Fix.**") && !text.contains("## E0302"), "{text}");
    let out = mbdc(&["explain", "E0031"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no diagnostic code `E0031`") && err.contains("did you mean `E0301`"), "{err}");
}

#[test]
fn binary_data_and_mbdyn_decks_are_refused() {
    let d = tmpdir("refuse");
    let bin = d.join("data.mbd");
    std::fs::write(&bin, [0x7f, b'E', b'L', b'F', 0, 1, 2, 3, 0xff, 0xfe]).unwrap();
    let out = mbdc(&["check", bin.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("E0104"));
    let latin1 = d.join("latin1.mbd");
    std::fs::write(&latin1, b"model M { } // caf\xe9").unwrap();
    let out = mbdc(&["check", latin1.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("E0104"));
    let out = mbdc(&["sim", "tests/ui/syntax/mbdyn_deck.mbd"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("E0105") && err.contains("MBDyn"), "{err}");
    let out = mbdc(&["check", "no/such/file.mbd"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("E0106"));
}

#[test]
fn sim_writes_csv_and_json_with_set_overrides() {
    let d = tmpdir("sim");
    let out =
        mbdc(&["sim", "models/benchmarks/pendulum.mbd", "-o", d.to_str().unwrap(), "--set", "theta0=150 deg", "--set", "length = 2 m"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(d.join("swing.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(header, "t [s],theta [rad],omega [rad/s],bob_position.x [m],bob_position.y [m],total_energy [J]");
    let first: Vec<f64> = csv.lines().nth(1).unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(first[0], 0.0);
    assert!((first[1] - 150f64.to_radians()).abs() < 1e-15, "theta0 from --set");
    assert!((first[3] - 2.0 * 150f64.to_radians().sin()).abs() < 1e-14, "length from --set");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("swing.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "ok");
    assert_eq!(json["backend"], "interp");
    assert_eq!(json["t_end"], 10.0);
    assert!(json["steps"].as_u64().unwrap() > 10);
    assert!(json["function_evaluations"].as_u64().unwrap() > json["steps"].as_u64().unwrap());
    assert!(json["wall_time_s"].as_f64().unwrap() > 0.0);
    assert_eq!(csv.lines().count(), 1 + 1001);
}

#[test]
fn usage_errors_exit_with_2() {
    let out = mbdc(&["sim", "models/benchmarks/pendulum.mbd", "--set", "theta0"]);
    assert_eq!(out.status.code(), Some(2));
    let out = mbdc(&["sim", "models/benchmarks/pendulum.mbd", "--analysis", "swign"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("did you mean `swing`"));
    let out = mbdc(&["frobnicate"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn bad_set_values_are_model_errors() {
    let d = tmpdir("badset");
    let out = mbdc(&["sim", "models/benchmarks/pendulum.mbd", "-o", d.to_str().unwrap(), "--set", "theta0=150 m"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("E0301") && err.contains("<--set theta0>"), "{err}");
    let out = mbdc(&["sim", "models/benchmarks/pendulum.mbd", "-o", d.to_str().unwrap(), "--set", "lenght=2 m"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("E0309"));
    let out = mbdc(&["sim", "models/benchmarks/pendulum.mbd", "-o", d.to_str().unwrap(), "--set", "length=2 m +"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("E0309"));
}

/// A run that stops early keeps what it computed and says so: partial CSV, status
/// `partial`, the reason and the time reached in the summary, exit code 1.
#[test]
fn a_stopped_run_keeps_its_samples_marked_partial() {
    let d = tmpdir("partial");
    let model = d.join("limited.mbd");
    let src = std::fs::read_to_string(common::model("benchmarks/pendulum.mbd"))
        .unwrap()
        .replace("duration = 10 s", "duration = 10 s\n    max_steps = 20");
    std::fs::write(&model, src).unwrap();
    let out = mbdc(&["sim", model.to_str().unwrap(), "-o", d.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("E0604") && err.contains("partial"), "{err}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("swing.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "partial");
    let t_end = json["t_end"].as_f64().unwrap();
    assert!(t_end > 0.0 && t_end < 10.0);
    assert!(json["message"].as_str().unwrap().contains("step limit"));
    let csv = std::fs::read_to_string(d.join("swing.csv")).unwrap();
    let last_t: f64 = csv.lines().last().unwrap().split(',').next().unwrap().parse().unwrap();
    assert_eq!(last_t, t_end);
}

/// A run ended by an event's `stop` is a success (exit 0, status ok, not partial): the
/// summary names the event and its time, the JSON holds the firings and `stopped_by`, and
/// the CSV ends at the event time, √(2h/g) for a fall from h = 2 m (to 1e-9 s: located on
/// the dense output of dop853, exact for the quadratic fall).
#[test]
fn a_stop_event_ends_the_run_successfully_at_its_time() {
    let d = tmpdir("events");
    let model = d.join("fall.mbd");
    std::fs::write(
        &model,
        "model Fall {
            space = planar
            gravity = [0, -9.81] m/s^2
            param k: 1 = 0
            body ball: rigid { mass = 1 kg, inertia = 0.01 kg*m^2 }
            joint drop: prismatic(ground, ball, axis = y) { initial = 2 m }
            output height = coordinate(drop)
            output n = k
        }
        simulate fall on Fall {
            duration = 2 s
            when half: height < 1 m { set k = k + 1; record }
            when ground: height < 0 m { stop }
        }",
    )
    .unwrap();
    let out = mbdc(&["sim", model.to_str().unwrap(), "-o", d.to_str().unwrap()]);
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(text.contains("stopped by event `ground`") && text.contains("events: `half` 1×, `ground` 1×"), "{text}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("fall.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "ok");
    assert_eq!(json["partial"], false);
    let want = (2.0 * 2.0 / 9.81f64).sqrt();
    let stop = json["stopped_by"]["time"].as_f64().unwrap();
    assert!((stop - want).abs() < 1e-9, "stopped at {stop}");
    assert_eq!(json["stopped_by"]["event"], "ground");
    assert_eq!(json["t_end"].as_f64().unwrap(), stop);
    let events = json["events"].as_array().unwrap();
    assert_eq!(events.len(), 2);
    assert_eq!(events[0]["event"], "half");
    assert!((events[0]["time"].as_f64().unwrap() - (2.0 / 9.81f64).sqrt()).abs() < 1e-9);
    // The recorded `n` is the count before the event's own `set`.
    let n_col = json["columns"].as_array().unwrap().iter().position(|c| c["name"] == "n").unwrap();
    assert_eq!(events[0]["values"][n_col].as_f64(), Some(0.0));
    let csv = std::fs::read_to_string(d.join("fall.csv")).unwrap();
    let last = csv.lines().last().unwrap();
    let last_t: f64 = last.split(',').next().unwrap().parse().unwrap();
    assert_eq!(last_t, stop);
    assert_eq!(last.split(',').nth(2).unwrap().parse::<f64>().unwrap(), 1.0, "the counter after the event: {last}");
    // The events file, named in the summary: one line per firing, the recorded values (the
    // CSV's columns) for `half`, empty fields for `ground`, which records nothing.
    assert_eq!(json["events_csv"], "fall_events.csv");
    assert!(text.contains("fall_events.csv"), "{text}");
    let events_csv = std::fs::read_to_string(d.join("fall_events.csv")).unwrap();
    let lines: Vec<&str> = events_csv.lines().collect();
    assert_eq!(lines[0], "t [s],event,count,height [m],n [1]");
    assert_eq!(lines.len(), 3, "{events_csv}");
    let half: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(half[1..3], ["half", "1"]);
    assert_eq!(half[0].parse::<f64>().unwrap(), events[0]["time"].as_f64().unwrap());
    assert!((half[3].parse::<f64>().unwrap() - 1.0).abs() < 1e-9, "height at the event: {}", lines[1]);
    assert_eq!(half[4], "0");
    assert_eq!(lines[2], format!("{stop},ground,1,,"));
}

/// A `set` in an event passes the checks a start value passes (here the positive mass of
/// the body the parameter gives): a value that fails them stops the run at the event with
/// E0622 at the event, naming the check, and keeps the samples before it (partial results,
/// exit status 1).
#[test]
fn an_event_that_sets_a_refused_value_stops_the_run_with_partial_results() {
    let d = tmpdir("event-refused");
    let model = d.join("shed.mbd");
    std::fs::write(
        &model,
        "model Shed {
            space = planar
            gravity = [0, -9.81] m/s^2
            param m = 2 kg
            body ball: rigid { mass = m, inertia = 0.01 kg*m^2 }
            joint drop: prismatic(ground, ball, axis = y) { initial = 2 m }
            output height = coordinate(drop)
        }
        simulate shed on Shed {
            duration = 2 s
            record every 10 ms
            when half: height < 1 m { set m = m - 3 kg }
        }",
    )
    .unwrap();
    let out = mbdc(&["sim", model.to_str().unwrap(), "-o", d.to_str().unwrap()]);
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("error[E0622]") && text.contains("sets parameter `m` to -1"), "{text}");
    assert!(text.contains("[E0401]") && text.contains("has mass -1 kg"), "the failed check is named: {text}");
    assert!(text.contains("when half"), "the event is shown: {text}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("shed.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "partial");
    let t_half = (2.0 / 9.81f64).sqrt();
    let t_end = json["t_end"].as_f64().unwrap();
    assert!((t_end - t_half).abs() < 1e-9, "kept up to the event: {t_end}");
    assert!(std::fs::read_to_string(d.join("shed.csv")).unwrap().lines().count() > 40);
}

/// A two-link arm whose inner link has no inertia about the shoulder, released 10 µm from
/// full stretch: the mass matrix is positive definite at the start but loses rank as the arm
/// straightens (the point mass then moves along the arm at no cost to the shoulder), so the
/// run must stop with E0603 naming the shoulder, not grind through millions of steps.
#[test]
fn a_mass_matrix_that_turns_singular_stops_the_run_with_e0603() {
    let d = tmpdir("singular");
    let model = d.join("arm.mbd");
    std::fs::write(
        &model,
        "model Arm {
    space = planar
    gravity = [0, -9.81] m/s^2
    body upper: rigid { mass = 1 kg, at = [0, 0] m, point elbow = [1, 0] m }
    body lower: rigid { mass = 1 kg, at = [2, 1e-5] m }
    joint shoulder: revolute(ground, upper, at = [0, 0] m)
    joint elbow: revolute(upper.elbow, lower, at = [1, 0] m)
    output elbow_angle = coordinate(elbow)
}
simulate drop on Arm { duration = 5 s }
",
    )
    .unwrap();
    let out = mbdc(&["sim", model.to_str().unwrap(), "-o", d.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("E0603") && err.contains("shoulder.rate"), "{err}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("drop.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "partial");
    assert!(json["steps"].as_u64().unwrap() < 10_000, "{json}");
}

#[test]
fn a_file_without_analysis_has_nothing_to_run() {
    let d = tmpdir("norun");
    let f = d.join("m.mbd");
    std::fs::write(&f, "model M {}\n").unwrap();
    let out = mbdc(&["sim", f.to_str().unwrap(), "-o", d.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("E0504"));
}

#[test]
fn eqs_prints_emitted_rust_and_the_dump() {
    let out = mbdc(&["eqs", "models/benchmarks/pendulum.mbd"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("pub unsafe extern \"C\" fn mbdc_dynamics"));
    let out = mbdc(&["eqs", "models/benchmarks/pendulum.mbd", "--format", "dump"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("M[0,0] ="));
    let out = mbdc(&["eqs", "models/benchmarks/pendulum.mbd", "--model", "Nope"]);
    assert_eq!(out.status.code(), Some(2));
}

/// The compiled back end writes the same files as the interpreter (up to the back-end name
/// and wall time in the summary).
#[test]
fn jit_backend_from_the_command_line() {
    let d = tmpdir("jit");
    let (a, b) = (d.join("a"), d.join("b"));
    let cache = d.join("cache");
    let run = |o: &std::path::Path, backend: &str| {
        Command::new(env!("CARGO_BIN_EXE_mbdc"))
            .args(["sim", "models/benchmarks/double_pendulum.mbd", "-o", o.to_str().unwrap(), "--backend", backend])
            .env("MBDC_CACHE_DIR", &cache)
            .current_dir(common::root())
            .output()
            .unwrap()
    };
    assert!(run(&a, "interp").status.success());
    let out = run(&b, "jit");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read(a.join("swing.csv")).unwrap(), std::fs::read(b.join("swing.csv")).unwrap());
    // The second run loads the cached library.
    assert!(run(&b, "jit").status.success());
    assert_eq!(
        std::fs::read_dir(&cache)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == std::env::consts::DLL_EXTENSION))
            .count(),
        1
    );
}

/// A pendulum whose joint load stops being defined past 0.5 rad (the log of a negative
/// number): generalized-α climbs its retry ladder and stops with E0610 at the time the bob
/// gets there, keeping the samples before it.
#[test]
fn an_implicit_step_that_cannot_converge_stops_with_e0610() {
    let d = tmpdir("newton");
    let model = d.join("log.mbd");
    std::fs::write(
        &model,
        "model Swing {
    space = planar
    gravity = [0, -9.81] m/s^2
    body bob: rigid { mass = 1 kg, inertia = 0.01 kg*m^2, com = [1, 0] m }
    joint pivot: revolute(ground, bob) { initial = 0.3 rad, rate = 2 rad/s, torque = 1e-3 N*m * ln(0.5 - coordinate(pivot) / 1 rad) }
    output angle = coordinate(pivot)
}
simulate swing on Swing { duration = 1 s, solver = gen_alpha(step = 1 ms) }
",
    )
    .unwrap();
    let out = mbdc(&["sim", model.to_str().unwrap(), "-o", d.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("E0610") && err.contains("gen_alpha step at t ="), "{err}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("swing.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "partial");
}

/// `mbdc sim` on an equilibrium analysis writes its report (JSON and CSV) whole.
#[test]
fn an_equilibrium_analysis_writes_its_report() {
    let d = tmpdir("equilibrium");
    let model = d.join("sag.mbd");
    std::fs::write(
        &model,
        "model Sag {
    space = planar
    gravity = [0, -9.81] m/s^2
    body m: rigid { mass = 2 kg, inertia = 0.1 kg*m^2 }
    joint slide: prismatic(ground, m, axis = [0, 1]) { spring = 400 N/m }
    output height = position(m).y
}
equilibrium rest on Sag {}
",
    )
    .unwrap();
    let out = mbdc(&["sim", model.to_str().unwrap(), "-o", d.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("rest.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "ok");
    assert_eq!(json["stable"], true);
    let csv = std::fs::read_to_string(d.join("rest.csv")).unwrap();
    assert!(csv.starts_with("group,name,value,unit\n"));
    let row = csv.lines().find(|l| l.starts_with("coordinate,slide,")).expect("the slide's row");
    let v: f64 = row.split(',').nth(2).unwrap().parse().unwrap();
    assert!((v + 2.0 * 9.81 / 400.0).abs() < 1e-12);
}

/// `mbdc modes` prints the frequency table and writes NAME.json and NAME_shapes.csv for each
/// modes analysis of the file (the seed-000 wing: 2 and 6 modes).
#[test]
fn modes_writes_table_json_and_shapes() {
    let dir = tmpdir("modes");
    let out = mbdc(&["modes", "models/changizi1986/wing.mbd", "-o", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("two_modes: modes of `wing`") && table.contains("six_modes"), "{table}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("six_modes.json")).unwrap()).unwrap();
    let modes = json["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 6);
    // Kinetic-energy shares of a mode sum to 1 over the regions and the rest.
    for m in modes {
        let total: f64 = m["kinetic_energy"].as_array().unwrap().iter().map(|p| p[1].as_f64().unwrap()).sum();
        assert!((total - 1.0).abs() < 1e-12, "{total}");
    }
    let csv = std::fs::read_to_string(dir.join("two_modes_shapes.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 11, "header and one row per node");
    assert!(csv.lines().next().unwrap().ends_with("mode2 rz [rad]"));
    // A file without flexible bodies has nothing to report.
    let none = mbdc(&["modes", "models/benchmarks/pendulum.mbd", "-o", dir.to_str().unwrap()]);
    assert_eq!(none.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&none.stderr).contains("E0504"));
}

/// `mbdc modes DECK.bdf --units …` runs the modal analysis of a bulk-data deck by itself:
/// the free-free wing box (no SPCs) has six rigid-body modes, reported and left out of the
/// table; the shapes' rows are named by GRID id; the deck read in another consistent system
/// gives the same frequencies. Without `--units` the command refuses (NASTRAN data have no units).
#[test]
fn modes_of_a_bulk_data_deck() {
    let dir = tmpdir("deck-modes");
    let d = dir.to_str().unwrap();
    let out = mbdc(&["modes", "models/fe/wing_box.bdf", "--units", "mm,t,s", "--count", "4", "-o", d]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("wing_box: modes of `wing_box` (106 nodes") && table.contains("6 rigid-body modes"), "{table}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("wing_box.json")).unwrap()).unwrap();
    assert_eq!(json["rigid_body_fields_removed"], 6);
    let f: Vec<f64> = json["modes"].as_array().unwrap().iter().map(|m| m["frequency_hz"].as_f64().unwrap()).collect();
    assert_eq!(f.len(), 4);
    assert!(f.windows(2).all(|w| w[0] <= w[1]) && f[0] > 1.0, "{f:?}");
    let csv = std::fs::read_to_string(dir.join("wing_box_shapes.csv")).unwrap();
    assert!(csv.lines().nth(1).unwrap().starts_with("1,0,0,0"), "node 1 (the root) first: {}", csv.lines().nth(1).unwrap());
    // Read in another consistent system with the same time unit, the same numbers are the
    // same structure scaled (every quantity converted by its dimension), so the frequencies
    // are the same: a check of the conversion of every card's quantities.
    let si = mbdc(&["modes", "models/fe/wing_box.bdf", "--units", "m,kg,s", "--count", "4", "-o", d]);
    assert!(si.status.success(), "{}", String::from_utf8_lossy(&si.stderr));
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("wing_box.json")).unwrap()).unwrap();
    for (k, m) in json["modes"].as_array().unwrap().iter().enumerate() {
        let f_si = m["frequency_hz"].as_f64().unwrap();
        assert!((f_si - f[k]).abs() < 1e-8 * f[k], "mode {k}: {f_si} vs {}", f[k]);
    }
    let missing = mbdc(&["modes", "models/fe/wing_box.bdf", "-o", d]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("--units"), "{}", String::from_utf8_lossy(&missing.stderr));
    let bad = mbdc(&["modes", "models/fe/wing_box.bdf", "--units", "mm,s,t", "-o", d]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("not a unit of mass"), "{}", String::from_utf8_lossy(&bad.stderr));
}

/// `mbdc linearize` prints the eigenvalue table and writes NAME.json, NAME_A.csv and a
/// MATLAB/Octave script whose numbers round-trip (full precision).
#[test]
fn linearize_writes_json_csv_and_script() {
    let dir = tmpdir("linearize");
    let model = dir.join("pend.mbd");
    std::fs::write(
        &model,
        "model P {\n space = planar\n gravity = [0, -9.81] m/s^2\n body bob: rigid { mass = 1 kg, at = [0, -1 m] }\n joint pivot: revolute(ground, bob, at = [0, 0] m)\n output theta = coordinate(pivot)\n}\nlinearize hanging on P { }\n",
    )
    .unwrap();
    let out = mbdc(&["linearize", model.to_str().unwrap(), "-o", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("hanging: linear model of `P` with 2 states (pivot)"), "{table}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("hanging.json")).unwrap()).unwrap();
    let a = json["a"].as_array().unwrap();
    assert_eq!(a[1][0].as_f64().unwrap(), -9.81, "A = [[0, 1], [−g/L, 0]]");
    let script = std::fs::read_to_string(dir.join("hanging.m")).unwrap();
    assert!(script.contains("A = [0 1; -9.81 0];") && script.contains("states = {'pivot', 'pivot.rate'};"), "{script}");
    let csv = std::fs::read_to_string(dir.join("hanging_A.csv")).unwrap();
    assert_eq!(csv.lines().next().unwrap(), "state,pivot [rad],pivot.rate [rad/s]");
}

/// A Campbell diagram and a Floquet analysis from the command line: the plot in both formats
/// (PNG by its signature), the CSV and JSON; inputs give B and D files and the script's ss().
#[test]
fn campbell_floquet_and_inputs_write_their_files() {
    let dir = tmpdir("campbell");
    let model = dir.join("rotor.mbd");
    std::fs::write(
        &model,
        format!(
            "{ROTOR}linearize still on R {{ }}
campbell sweep on R {{ rotor_speed = W, speeds = [0, 30, 60] rpm, about = given }}
floquet spin on R {{ rotor = shaft, steps = 16, set W = 60 rpm }}
"
        ),
    )
    .unwrap();
    let out = mbdc(&["linearize", model.to_str().unwrap(), "-o", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let png = std::fs::read(dir.join("sweep.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(std::fs::read_to_string(dir.join("sweep.svg")).unwrap().starts_with("<svg"));
    assert!(std::fs::read_to_string(dir.join("sweep.csv")).unwrap().starts_with("W [rpm],mode1 f [Hz]"));
    let spin: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("spin.json")).unwrap()).unwrap();
    assert!((spin["period"].as_f64().unwrap() - 1.0).abs() < 1e-12, "60 rpm: T = 1 s");
    let b = std::fs::read_to_string(dir.join("still_B.csv")).unwrap();
    assert_eq!(b.lines().next().unwrap(), "state,kick [N*m]");
    let d = std::fs::read_to_string(dir.join("still_D.csv")).unwrap();
    assert_eq!(d.lines().next().unwrap(), "output,kick [N*m]");
    let script = std::fs::read_to_string(dir.join("still.m")).unwrap();
    assert!(script.contains("inputs = {'kick'};") && script.contains("ss(A, B, Cy, D"), "{script}");
}

/// `report { … }` in a simulation: the summary on stdout, the JSON, the PSD and band CSVs and
/// the plots in both formats.
#[test]
fn simulation_report_writes_spectra_and_plots() {
    let dir = tmpdir("report");
    let model = dir.join("shaker.mbd");
    std::fs::write(
        &model,
        r#"model Shaker {
    gravity = [0, 0, 0] m/s^2
    body seat: rigid { mass = 80 kg, inertia = [1, 1, 1] kg*m^2 }
    joint lift: prismatic(ground, seat, axis = z) { driven = 2 mm * sin(2 * pi * 4 / 1 s * t) }
    output az = acceleration(seat).z as g
}
simulate ride on Shaker {
    duration = 8 s
    record every 5 ms
    report { segment = 2 s, bands = octave, comfort = { z = az }, plot = true }
}
"#,
    )
    .unwrap();
    let out = mbdc(&["sim", model.to_str().unwrap(), "-o", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("ride: report over t = 0 … 8 s") && table.contains("vibration total value"), "{table}");
    let bands = std::fs::read_to_string(dir.join("ride_bands.csv")).unwrap();
    assert!(bands.starts_with("signal,centre [Hz],lower [Hz],upper [Hz],rms,unit\naz,"), "{bands}");
    assert!(std::fs::read_to_string(dir.join("ride_psd.csv")).unwrap().starts_with("f [Hz],az [g^2/Hz]"));
    for f in ["ride_time.png", "ride_psd.png"] {
        assert_eq!(&std::fs::read(dir.join(f)).unwrap()[..8], b"\x89PNG\r\n\x1a\n", "{f}");
    }
    for f in ["ride_time.svg", "ride_psd.svg"] {
        assert!(std::fs::read_to_string(dir.join(f)).unwrap().starts_with("<svg"), "{f}");
    }
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("ride_report.json")).unwrap()).unwrap();
    assert_eq!(json["comfort"][0]["weighting"], "Wk");
}

/// A ground run from the command line: the seed-000 drop prints its touch-downs and writes them
/// to the JSON summary (both gears at 0.5087 s, one impact each with the gear's impulse
/// m v = 1.9e4 kg × 9.81 m/s² × 0.5087 s, restitution 0), with the report's plots.
#[test]
fn a_drop_reports_its_impacts() {
    let d = tmpdir("drop");
    let out = mbdc(&["sim", "models/changizi1986/aircraft2d.mbd", "--analysis", "drop_2modes", "-o", d.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("impacts: 2: gear_l.tire at t = 0.50869"), "{err}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("drop_2modes.json")).unwrap()).unwrap();
    let impacts = json["impacts"].as_array().unwrap();
    assert_eq!(impacts.len(), 2);
    let p = 1.9e4 * 9.81 * 0.5087;
    for i in impacts {
        assert!((i["time"].as_f64().unwrap() - 0.5087).abs() < 5e-5);
        assert!((i["impulse"].as_f64().unwrap() / p - 1.0).abs() < 1e-3, "{i}");
        assert!(i["rebound"].as_f64().unwrap().abs() < 1e-9, "{i}");
    }
    assert!(d.join("drop_2modes_time.png").exists() && d.join("drop_2modes_time.svg").exists());
}

/// The energy line of a run is the energy balance: a pendulum with a joint damper loses
/// T + V to the damper, and the summary reports that work (negative, of the size of the
/// loss: it damps most of the 9.81 J it starts with) with a balance T + V − W constant within
/// 1e-5 J — the change of T + V alone is not reported as the error.
#[test]
fn the_energy_line_is_the_energy_balance() {
    let dir = tmpdir("energy_balance");
    let file = dir.join("damped.mbd");
    std::fs::write(
        &file,
        "model P {
            space = planar
            gravity = [0, -9.81] m/s^2
            body bob: rigid { mass = 1 kg, inertia = 1e-3 kg*m^2, at = [1, 0] m }
            joint pivot: revolute(ground, bob, at = [0, 0] m) { damper = 0.5 N*m*s/rad }
            output theta = coordinate(pivot)
        }
        simulate swing on P { duration = 10 s, solver = dop853(rtol = 1e-10, atol = 1e-12), record every 1 ms }",
    )
    .unwrap();
    let out = mbdc(&["sim", file.to_str().unwrap(), "-o", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("work of dampers, loads and drives"), "{err}");
    assert!(!err.contains("largest change"), "{err}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("swing.json")).unwrap()).unwrap();
    let e = &json["energy"];
    let (e0, e1, w, b) = (
        e["initial"].as_f64().unwrap(),
        e["final"].as_f64().unwrap(),
        e["nonconservative_work"].as_f64().unwrap(),
        e["balance_error"].as_f64().unwrap(),
    );
    assert!(w < -1.0, "the damper's work {w}");
    assert!(((e1 - e0) - w).abs() < 1e-5, "balance at the end: ΔE {} vs W {w}", e1 - e0);
    assert!(b < 1e-5, "balance error {b}");
}

/// A bare number for a parameter declared with a unit (`--set theta0=20` for `30 deg`) would
/// silently mean radians: refused with the unit to write. An unquoted unit split off by the
/// shell gets a hint to quote it.
#[test]
fn bare_set_numbers_and_split_units_are_refused_with_advice() {
    let d = tmpdir("bare-set");
    let out = mbdc(&["sim", "models/benchmarks/pendulum.mbd", "-o", d.to_str().unwrap(), "--set", "theta0=20"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("E0309") && err.contains("without a unit") && err.contains("--set 'theta0=20 deg'"), "{err}");
    assert!(!d.join("swing.csv").exists(), "nothing runs");
    // A bare zero is the same in every unit.
    let out = mbdc(&["sim", "models/benchmarks/pendulum.mbd", "-o", d.to_str().unwrap(), "--set", "theta0=0", "-q"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = mbdc(&["sim", "models/benchmarks/pendulum.mbd", "--set", "length=2.5", "m"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("quote it") && err.contains("--set 'length=2.5 m'"), "{err}");
}

/// An output that turns NaN stops the run at that sample: exit 1, the output and time named,
/// the samples before it kept and the JSON marked partial; no NaN is written.
#[test]
fn a_non_finite_output_stops_the_run_marked_partial() {
    let d = tmpdir("nan-output");
    let f = d.join("nan.mbd");
    std::fs::copy(common::root().join("docs/diagnostics/examples/nan_output.mbd"), &f).unwrap();
    let out = mbdc(&["sim", f.to_str().unwrap(), "-o", d.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("E0616") && err.contains("output `bad` is NaN"), "{err}");
    let csv = std::fs::read_to_string(d.join("swing.csv")).unwrap();
    assert!(!csv.to_lowercase().contains("nan"), "no NaN in the file");
    // acos(1.5 cos θ) is defined while |θ| > acos(2/3) = 48.19°: the pendulum released at 90°
    // gets there after a fraction of its quarter period, so some samples are kept.
    let rows = csv.lines().count() - 1;
    assert!(rows > 5 && rows < 100, "{rows} rows");
    let last_theta: f64 = csv.lines().last().unwrap().split(',').nth(1).unwrap().parse().unwrap();
    assert!(last_theta.cos() * 1.5 <= 1.0, "the last kept sample is valid: θ = {last_theta}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("swing.json")).unwrap()).unwrap();
    assert_eq!(json["partial"], true);
    assert_eq!(json["status"], "partial");
    assert!(json["message"].as_str().unwrap().contains("bad"));
}

/// The output directory is checked before the run: a directory where `NAME.json` goes stops
/// the command at once, and no file of the run (nor a temporary) is left behind.
#[test]
fn outputs_are_checked_before_the_run_and_installed_together() {
    let d = tmpdir("preflight");
    std::fs::create_dir(d.join("swing.json")).unwrap();
    let out = mbdc(&["sim", "models/benchmarks/pendulum.mbd", "-o", d.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("E0701") && err.contains("is a directory"), "{err}");
    assert!(!err.contains("simulated"), "the simulation did not run: {err}");
    let left: Vec<String> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(left, ["swing.json"], "nothing else written");
}

/// A closed pipe ends mbdc quietly (as it ends `cat`), with no panic message.
#[test]
fn a_closed_pipe_ends_quietly() {
    use std::io::Read;
    let mut child = Command::new(env!("CARGO_BIN_EXE_mbdc"))
        .args(["eqs", "models/transport/transport.mbd"])
        .current_dir(common::root())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.as_mut().unwrap().read_exact(&mut first).unwrap();
    drop(child.stdout.take());
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    let status = child.wait().unwrap();
    assert!(!err.contains("panicked") && !err.contains("internal error"), "{err}");
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        assert!(status.success() || status.signal() == Some(13), "{status:?}");
    }
}

/// Hostile texts end in a diagnostic with a code, never a crash: deep nesting (E0107), huge
/// expansions (E0219), a device as an import (E0106), tens of thousands of errors (the first
/// 500 printed and the rest counted).
#[test]
fn hostile_texts_get_codes_not_crashes() {
    let d = tmpdir("hostile");
    let cases: Vec<(&str, String, &str)> = vec![
        ("parens", format!("model M {{ param p = {}1{} }}\n", "(".repeat(3150), ")".repeat(3150)), "E0107"),
        ("sum", format!("model M {{ param p = {} }}\n", vec!["1"; 7200].join("+")), "E0107"),
        ("loops", "model M { for i in 0..100000 { for j in 0..100000 { } } }\n".into(), "E0219"),
        ("zero", "use \"/dev/zero\"\nmodel M {}\n".into(), "E0106"),
        ("dups", "model M {}\n".repeat(32_000), "E0202"),
    ];
    for (name, text, code) in cases {
        let f = d.join(format!("{name}.mbd"));
        std::fs::write(&f, text).unwrap();
        let out = mbdc(&["check", f.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {}", err.chars().take(400).collect::<String>());
        assert!(err.contains(code), "{name}: {}", err.chars().take(400).collect::<String>());
        if name == "dups" {
            assert!(
                err.contains("31499 more error(s) not shown") && err.contains("31999 error(s)"),
                "{}",
                &err[err.len().saturating_sub(300)..]
            );
        }
    }
}

/// `--limit NAME=VALUE` raises a size limit for one command; an unknown limit is a usage
/// error that lists the limits.
#[test]
fn limits_are_raised_on_the_command_line() {
    let d = tmpdir("limits");
    let f = d.join("loops.mbd");
    std::fs::write(&f, "model M { for i in 0..400 { for j in 0..400 { } } }\n").unwrap();
    let out = mbdc(&["check", f.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("E0219"));
    let out = mbdc(&["check", "--limit", "loop_expansion=1000000", f.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("E0219"), "{err}");
    let out = mbdc(&["check", "--limit", "loops=5", f.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(err.contains("loop_expansion") && err.contains("mesh_elements"), "{err}");
}

/// Past the file-size limit (`ulimit -f`) the result files fail to write: E0701, and neither
/// a result file nor a temporary one is left behind.
#[cfg(unix)]
#[test]
fn a_file_size_limit_leaves_no_partial_files() {
    let d = tmpdir("fsize");
    let script = format!("ulimit -f 4 && exec {} sim models/benchmarks/double_pendulum.mbd -o {}", env!("CARGO_BIN_EXE_mbdc"), d.display());
    let out = Command::new("sh").args(["-c", &script]).current_dir(common::root()).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("E0701"), "{err}");
    let left: Vec<String> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(left.is_empty(), "{left:?}");
}

/// Every kind of analysis in the registry runs from the command line (`mbdc sim --analysis`)
/// and writes the files its summary names, and has a diagnostic case in `tests/ui`: a kind
/// added to the registry without both fails here.
#[test]
fn every_analysis_kind_has_a_cli_case_and_a_ui_case() {
    let dir = tmpdir("kinds");
    let rotor = dir.join("rotor.mbd");
    std::fs::write(
        &rotor,
        format!(
            "{ROTOR}simulate run on R {{ duration = 0.2 s, initial lag = 0.1 rad }}
equilibrium rest on R {{ }}
linearize still on R {{ }}
campbell sweep on R {{ rotor_speed = W, speeds = [0, 30] rpm, about = given }}
floquet spin on R {{ rotor = shaft, steps = 16, set W = 60 rpm }}
sweep speeds on run {{ grid = {{ W = [0, 30] rpm }}, results = {{ peak = max(angle) }} }}
"
        ),
    )
    .unwrap();
    let wing = common::root().join("models/changizi1986/wing.mbd");
    // (keyword, file, analysis)
    let cases: [(&str, &std::path::Path, &str); 7] = [
        ("simulate", &rotor, "run"),
        ("equilibrium", &rotor, "rest"),
        ("modes", &wing, "two_modes"),
        ("linearize", &rotor, "still"),
        ("campbell", &rotor, "sweep"),
        ("floquet", &rotor, "spin"),
        ("sweep", &rotor, "speeds"),
    ];
    let registry: std::collections::BTreeSet<&str> = mbdc::analysis::REGISTRY.iter().map(|k| k.keyword()).collect();
    let covered: std::collections::BTreeSet<&str> = cases.iter().map(|c| c.0).collect();
    assert_eq!(registry, covered, "every kind in the registry needs a command-line case here");
    for (keyword, file, name) in cases {
        // The analysis is of the kind the case says (the registry maps it to that keyword).
        let c = mbdc::driver::compile(file, &[], None)
            .unwrap_or_else(|f| panic!("{}", mbdc::diag::render::to_string(&f.sources, &f.diags.list)));
        let a = c.program.analyses.iter().find(|a| a.name == name).unwrap_or_else(|| panic!("no analysis {name}"));
        assert_eq!(mbdc::analysis::registry::of(&a.kind).keyword(), keyword);
        let out_dir = dir.join(keyword);
        let out = mbdc(&["sim", file.to_str().unwrap(), "--analysis", name, "-o", out_dir.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{keyword}: {stderr}");
        let files: Vec<&str> = stderr.lines().filter_map(|l| l.split_once(" -> ")).flat_map(|(_, f)| f.split(", ")).collect();
        assert!(!files.is_empty(), "{keyword}: no files named in {stderr}");
        for f in files {
            let p = std::path::Path::new(f);
            assert!(p.starts_with(&out_dir) && p.is_file(), "{keyword}: {f} not written");
            assert!(p.file_name().unwrap().to_string_lossy().starts_with(name), "{keyword}: {f}");
        }
    }
    // A ui case: a file of tests/ui declaring an analysis of the kind, with an expected
    // diagnostic.
    let mut ui = Vec::new();
    let mut stack = vec![common::root().join("tests/ui")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "mbd") {
                ui.push(std::fs::read_to_string(&p).unwrap());
            }
        }
    }
    for keyword in registry {
        let declares = |text: &String| {
            text.contains("//~")
                && text.lines().any(|l| {
                    let w: Vec<&str> = l.split_whitespace().collect();
                    w.len() >= 3 && w[0] == keyword && w[2] == "on"
                })
        };
        assert!(ui.iter().any(declares), "no tests/ui case declares a `{keyword}` analysis");
    }
}

/// A report that cannot be made (E0617) does not lose the run: its CSV and JSON are written
/// and `mbdc sim` exits with 1.
#[test]
fn a_report_that_cannot_be_made_keeps_the_run_results() {
    let dir = tmpdir("short-report");
    let model = dir.join("shaker.mbd");
    std::fs::write(
        &model,
        "model Shaker {
    gravity = [0, 0, 0] m/s^2
    body seat: rigid { mass = 80 kg, inertia = [1, 1, 1] kg*m^2 }
    joint lift: prismatic(ground, seat, axis = z) { driven = 2 mm * sin(2 * pi * 4 / 1 s * t) }
    output az = acceleration(seat).z
}
simulate ride on Shaker { duration = 0.05 s, record every 10 ms, report { signals = [az] } }
",
    )
    .unwrap();
    let out = mbdc(&["sim", model.to_str().unwrap(), "-o", dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("error[E0617]"), "{err}");
    let csv = std::fs::read_to_string(dir.join("ride.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7, "header and 6 samples: {csv}");
    assert!(dir.join("ride.json").is_file());
}

/// `--timings` breaks each command down by stage: the file's stages once, each analysis' own
/// stages, and the simulation's JSON records the stages before its writing; none is negative
/// and together they are no more than the whole command took.
#[test]
fn timings_break_commands_down_by_stage() {
    let dir = tmpdir("timings");
    let clock = std::time::Instant::now();
    let out = mbdc(&["sim", "models/benchmarks/pendulum.mbd", "-o", dir.to_str().unwrap(), "--timings"]);
    let whole = clock.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.contains(": timings: ")).collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(
        lines[0].starts_with("models/benchmarks/pendulum.mbd: timings: parse ")
            && lines[0].contains("check ")
            && lines[0].contains("build "),
        "{err}"
    );
    assert!(lines[1].contains("solve ") && lines[1].contains("write ") && lines[1].contains("(total "), "{err}");
    let json = std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.path()).find(|p| p.extension().is_some_and(|x| x == "json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    let t = &summary["timings"];
    let mut sum = 0.0;
    for stage in ["parse_s", "check_s", "build_s", "compile_s", "solve_s"] {
        let v = t[stage].as_f64().unwrap_or_else(|| panic!("{stage} in {t}"));
        assert!(v >= 0.0, "{stage} = {v}");
        sum += v;
    }
    assert!(t["solve_s"].as_f64().unwrap() > 0.0 && t["parse_s"].as_f64().unwrap() > 0.0, "{t}");
    assert!(sum <= whole, "stages {sum} s > the whole command {whole} s");
    for args in [vec!["check", "models/benchmarks/pendulum.mbd", "--timings"], vec!["eqs", "models/benchmarks/pendulum.mbd", "--timings"]] {
        let out = mbdc(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success() && err.contains("pendulum.mbd: timings: parse "), "{args:?}: {err}");
    }
}

/// `mbdc performance` writes each performance analysis' table, JSON and (when asked) the
/// stations; an unknown `--analysis` is a usage error, a file without one has nothing to run.
#[test]
fn performance_writes_the_rotor_tables() {
    let d = tmpdir("performance");
    let out = mbdc(&["performance", "models/nrel5mw/rotor.mbd", "--analysis", "constant_speed", "-o", d.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(d.join("constant_speed.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("wind [m/s],rotor_speed [rpm],pitch [deg],tip_speed_ratio [1],power [kW],thrust [kN],torque [kN*m],cp [1],ct [1]")
    );
    assert_eq!(lines.count(), 22);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("constant_speed.json")).unwrap()).unwrap();
    assert_eq!(json["rotor"], "NREL5MW");
    assert_eq!(json["points"].as_array().unwrap().len(), 22);
    let stations = std::fs::read_to_string(d.join("constant_speed_stations.csv")).unwrap();
    // 22 points × 18 stations inside the blade (the root station lies on the hub radius).
    assert_eq!(stations.lines().count(), 1 + 22 * 18);
    let out = mbdc(&["performance", "models/nrel5mw/rotor.mbd", "--analysis", "constant_sped"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("did you mean `constant_speed`?"));
    let out = mbdc(&["performance", "models/benchmarks/pendulum.mbd"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("E0504"));
}

/// `mbdc --version` is answered before the argument parser starts (a fast path): it prints what
/// clap's `version` flag prints, and anything more on the line still goes to clap.
#[test]
fn version_prints_name_and_version() {
    for flag in ["--version", "-V"] {
        let o = mbdc(&[flag]);
        assert!(o.status.success(), "{flag}: {o:?}");
        assert_eq!(String::from_utf8_lossy(&o.stdout), concat!("mbdc ", env!("CARGO_PKG_VERSION"), "\n"), "{flag}");
    }
    // Not the lone flag: clap answers, as it did before the fast path.
    let o = mbdc(&["--version", "--timings"]);
    assert_eq!(String::from_utf8_lossy(&o.stdout), concat!("mbdc ", env!("CARGO_PKG_VERSION"), "\n"));
}

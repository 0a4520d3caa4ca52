//! `mbdc fmu`: the archive it writes and the errors it reports. (The FMUs themselves run
//! under fmpy in fmi/tests/test_fmu.py, which needs the mbdc-fmi library built.)

#[path = "common/mod.rs"]
mod common;

use std::io::Read;
use std::process::Command;

const MOTOR: &str = "fmi/tests/models/motor_pendulum.mbd";

/// Runs `mbdc` from the repository root with the FMU library named by `lib`.
fn mbdc(args: &[&str], lib: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mbdc"))
        .args(args)
        .env(mbdc::fmu::BINARY_ENV, lib)
        .current_dir(common::root())
        .output()
        .expect("run mbdc")
}

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("mbdc-fmu-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A stand-in for the library: packaging copies it without loading it.
fn fake_library(dir: &std::path::Path) -> std::path::PathBuf {
    let lib = dir.join("libmbdc_fmi.so");
    std::fs::write(&lib, b"\x7fELF stand-in").unwrap();
    lib
}

/// The codes of the JSON diagnostics on stderr.
fn codes(out: &std::process::Output) -> Vec<String> {
    String::from_utf8_lossy(&out.stderr)
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter_map(|v| v["code"].as_str().map(str::to_string))
        .collect()
}

#[test]
fn an_fmu_holds_its_description_binary_settings_and_model() {
    let dir = tmpdir("archive");
    let lib = fake_library(&dir);
    let fmu = dir.join("swing.fmu");
    let out = mbdc(&["fmu", MOTOR, "--analysis", "swing", "-o", fmu.to_str().unwrap()], &lib);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("swing: FMI 3.0 co-simulation FMU (4 parameters, 1 inputs, 3 outputs, cranelift backend)"), "{stderr}");
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut names: Vec<String> = zip.file_names().map(str::to_string).collect();
    names.sort();
    let platform = format!("binaries/{}-linux/swing.so", std::env::consts::ARCH);
    assert_eq!(names, [platform.as_str(), "modelDescription.xml", "resources/mbdc-fmu.json", "resources/model/motor_pendulum.mbd"]);
    let read = |zip: &mut zip::ZipArchive<std::fs::File>, name: &str| {
        let mut s = String::new();
        zip.by_name(name).unwrap().read_to_string(&mut s).unwrap();
        s
    };
    let xml = read(&mut zip, "modelDescription.xml");
    let settings: serde_json::Value = serde_json::from_str(&read(&mut zip, "resources/mbdc-fmu.json")).unwrap();
    // The binary checks the token it is instantiated with against its settings.
    let token = settings["token"].as_str().unwrap();
    assert!(xml.contains(&format!("instantiationToken=\"{token}\"")), "{xml}");
    assert_eq!(settings["analysis"], "swing");
    assert_eq!(settings["file"], "motor_pendulum.mbd");
    assert_eq!(read(&mut zip, "resources/model/motor_pendulum.mbd"), std::fs::read_to_string(common::root().join(MOTOR)).unwrap());
    for expected in [
        "fmiVersion=\"3.0\"",
        "<CoSimulation modelIdentifier=\"swing\" canHandleVariableCommunicationStepSize=\"true\"",
        "<DefaultExperiment startTime=\"0.0\" stopTime=\"4.0\" tolerance=\"1e-10\" stepSize=\"0.02\"/>",
        "name=\"time\" valueReference=\"0\"",
        "name=\"length\" valueReference=\"1\" description=\"parameter `length`\" causality=\"parameter\" variability=\"fixed\" unit=\"m\" start=\"1.0\"/>",
        "name=\"rod_weight\" valueReference=\"4\" description=\"parameter `rod_weight` (computed from other parameters)\" causality=\"calculatedParameter\" variability=\"fixed\" initial=\"calculated\" unit=\"N\"/>",
        "name=\"motor\" valueReference=\"5\"",
        "causality=\"input\" variability=\"continuous\" unit=\"N*m\" start=\"0.0\"/>",
        "name=\"theta\" valueReference=\"6\" description=\"output `theta`\" causality=\"output\" variability=\"continuous\" unit=\"deg\"/>",
        "<Unit name=\"deg\">\n      <BaseUnit rad=\"1\" factor=\"0.017453292519943295\"/>",
        "<Unit name=\"N*m\">\n      <BaseUnit kg=\"1\" m=\"2\" s=\"-2\"/>",
        "<Output valueReference=\"6\"/>",
        "<InitialUnknown valueReference=\"4\"/>",
    ] {
        assert!(xml.contains(expected), "missing {expected} in\n{xml}");
    }
}

#[test]
fn fmu_errors_have_codes() {
    let dir = tmpdir("errors");
    let lib = fake_library(&dir);
    let fmu = dir.join("x.fmu");
    let fmu = fmu.to_str().unwrap();
    let json = ["--message-format", "json"];
    let run = |args: &[&str]| mbdc(&[&json[..], args].concat(), &lib);

    let out = run(&["fmu", MOTOR, "--analysis", "swimg", "-o", fmu]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(codes(&out), ["E0504"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("did you mean `swing`?"));

    let out = run(&["fmu", MOTOR, "--analysis", "rest", "-o", fmu]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(codes(&out), ["E0708"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("`rest` is not a simulation but an analysis of kind `equilibrium`"));

    // Missing `-o` is a usage error.
    let out = run(&["fmu", MOTOR, "--analysis", "swing"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--output"));

    // No library to package.
    let out = mbdc(&["--message-format", "json", "fmu", MOTOR, "--analysis", "swing", "-o", fmu], &dir.join("nowhere.so"));
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(codes(&out), ["E0707"]);
    assert!(!std::path::Path::new(fmu).exists(), "no FMU is written without its binary");

    // Events cannot be exported.
    let events = dir.join("events.mbd");
    let text = std::fs::read_to_string(common::root().join(MOTOR))
        .unwrap()
        .replace("    record every 20 ms\n}", "    record every 20 ms\n    when coordinate(pivot) > 5 deg { stop }\n}");
    std::fs::write(&events, text).unwrap();
    let out = run(&["fmu", events.to_str().unwrap(), "--analysis", "swing", "-o", fmu]);
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(codes(&out), ["E0708"]);

    // A path that cannot be written.
    let out = run(&["fmu", MOTOR, "--analysis", "swing", "-o", dir.join("no/such/dir/x.fmu").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(codes(&out), ["E0701"]);
}

#[test]
fn fmu_error_text() {
    let dir = tmpdir("text");
    let lib = fake_library(&dir);
    let out = mbdc(&["fmu", MOTOR, "--analysis", "rest", "-o", dir.join("x.fmu").to_str().unwrap()], &lib);
    insta::assert_snapshot!(String::from_utf8_lossy(&out.stderr));
}

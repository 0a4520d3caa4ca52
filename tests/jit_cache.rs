//! The cache of compiled equations loads only what mbdc built: a private directory (others'
//! or shared directories are refused with E0703), a SHA-256 record checked before every load,
//! planted or corrupt entries rebuilt instead of loaded, atomic installs under concurrency.
#![cfg(unix)]

#[path = "common/mod.rs"]
mod common;

use mbdc::backend::jit::{self, CacheProblem, JitError};
use mbdc::backend::{Compiled, Interpreted, Kernel};
use sha2::{Digest, Sha256};
use std::fs;
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const DLL: &str = std::env::consts::DLL_EXTENSION;

/// A fresh directory for one test (private, like a home directory).
fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbdc-jit-cache-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    fs::set_permissions(&d, fs::Permissions::from_mode(0o700)).unwrap();
    d
}

fn sim(model: &str, out: &Path, backend: &str, cache: Option<&Path>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_mbdc"));
    c.args(["sim", model, "-q", "-o", out.to_str().unwrap(), "--backend", backend]).current_dir(common::root());
    if let Some(cache) = cache {
        c.env("MBDC_CACHE_DIR", cache);
    }
    c.output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The files of a cache directory, sorted by name.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// The one library in a cache directory.
fn library(dir: &Path) -> PathBuf {
    let libs: Vec<PathBuf> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|x| x == DLL)).collect();
    assert_eq!(libs.len(), 1, "{:?}", listing(dir));
    libs[0].clone()
}

fn record(lib: &Path) -> PathBuf {
    PathBuf::from(format!("{}.sha256", lib.display()))
}

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// The emitted source of the pendulum and its tapes.
fn pendulum() -> (String, mbdc::solve::dynamics::Tapes) {
    let c = common::compile(&common::model("benchmarks/pendulum.mbd"), &[]);
    let b = c.model(0).unwrap();
    (b.tapes.emit(&b.model.name), b.tapes.clone())
}

/// The loaded library computes what the interpreter computes.
fn agrees(lib: &std::sync::Arc<jit::Library>, tapes: &mbdc::solve::dynamics::Tapes) {
    let tape = &tapes.dynamics;
    let (interp, comp) = (Interpreted(tape.clone()), Compiled::new(lib.clone(), tape).unwrap());
    let (mut wi, mut wc) = (vec![0.0; interp.work_len()], vec![0.0; comp.work_len()]);
    interp.init_work(&mut wi);
    comp.init_work(&mut wc);
    let (mut oi, mut oc) = (vec![0.0; interp.n_outputs()], vec![0.0; comp.n_outputs()]);
    let input: Vec<f64> = (0..tape.n_inputs()).map(|k| 0.3 + 0.1 * k as f64).collect();
    interp.eval(&input, &mut wi, &mut oi);
    comp.eval(&input, &mut wc, &mut oc);
    assert_eq!(oi.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), oc.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
}

/// A library whose constructor writes `marker`: what a planted library could do.
fn marker_library(dir: &Path, marker: &Path) -> PathBuf {
    let src = dir.join("marker.rs");
    fs::write(
        &src,
        format!(
            "#[used]\n#[link_section = \".init_array\"]\nstatic INIT: extern \"C\" fn() = init;\n\
             extern \"C\" fn init() {{ let _ = std::fs::write({:?}, b\"ran\"); }}\n\
             #[no_mangle]\npub extern \"C\" fn mbdc_abi_version() -> u32 {{ 0 }}\n",
            marker.to_str().unwrap()
        ),
    )
    .unwrap();
    let lib = dir.join(format!("marker.{DLL}"));
    let out = Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into()))
        .args(["--crate-type", "cdylib", "--edition", "2021", "-o"])
        .arg(&lib)
        .arg(&src)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    lib
}

/// A library planted under the expected name — with no record, with the record of the real
/// library, or as another model's library with that one's record — is never loaded (its
/// constructor does not run), and the run gives the interpreter's results.
#[cfg(target_os = "linux")]
#[test]
fn planted_libraries_are_not_loaded() {
    let d = tmpdir("planted");
    let model = "models/benchmarks/double_pendulum.mbd";
    let reference = d.join("interp");
    assert!(sim(model, &reference, "interp", None).status.success());
    let expected = fs::read(reference.join("swing.csv")).unwrap();

    // The marker works: loading the planted library runs its constructor.
    let marker = d.join("constructor-ran");
    let planted = marker_library(&d, &marker);
    // SAFETY: the marker library's constructor only writes the marker file.
    drop(unsafe { libloading::Library::new(&planted) }.unwrap());
    assert!(marker.exists(), "the marker library's constructor did not run");
    fs::remove_file(&marker).unwrap();

    // The name the real library gets, its record, and a library of another model.
    let good = d.join("good");
    assert!(sim(model, &d.join("o"), "jit", Some(&good)).status.success());
    let name = library(&good).file_name().unwrap().to_owned();
    let other = d.join("other");
    assert!(sim("models/benchmarks/pendulum.mbd", &d.join("o"), "jit", Some(&other)).status.success());
    let other_lib = library(&other);

    let cases: [(&str, &Path, Option<PathBuf>); 3] = [
        ("no record", &planted, None),
        ("the real library's record", &planted, Some(record(&good.join(&name)))),
        ("another library and its record", &other_lib, Some(record(&other_lib))),
    ];
    for (k, (what, lib, rec)) in cases.into_iter().enumerate() {
        let cache = d.join(format!("cache{k}"));
        fs::create_dir(&cache).unwrap();
        fs::set_permissions(&cache, fs::Permissions::from_mode(0o700)).unwrap();
        fs::copy(lib, cache.join(&name)).unwrap();
        if let Some(rec) = rec {
            fs::copy(rec, record(&cache.join(&name))).unwrap();
        }
        let out_dir = d.join(format!("out{k}"));
        let out = sim(model, &out_dir, "jit", Some(&cache));
        assert!(out.status.success(), "{what}: {}", stderr(&out));
        assert!(!marker.exists(), "{what}: the planted library was loaded");
        assert_eq!(fs::read(out_dir.join("swing.csv")).unwrap(), expected, "{what}");
        // Replaced by a library that matches its record.
        let lib = fs::read(cache.join(&name)).unwrap();
        let rec = fs::read_to_string(record(&cache.join(&name))).unwrap();
        assert_eq!(rec, format!("{}  {}\n", sha256_hex(&lib), name.to_string_lossy()), "{what}");
    }
    let _ = fs::remove_dir_all(&d);
}

/// A truncated library, and garbage with a record that matches it (it passes the hash but
/// cannot be loaded), are deleted and rebuilt; the rebuilt entry is then used from the cache.
#[test]
fn corrupt_entries_are_rebuilt() {
    let d = tmpdir("corrupt");
    let (source, tapes) = pendulum();
    let first = jit::compile_in(&d.join("first"), &source).unwrap();
    assert!(!first.cached && first.discarded.is_none());
    agrees(&first, &tapes);
    let name = first.path.file_name().unwrap().to_owned();
    let bytes = fs::read(&first.path).unwrap();
    let rec = fs::read(record(&first.path)).unwrap();

    // Each case in a directory of its own: a path this process has loaded would be found
    // among the loaded libraries without reading the file again.
    let garbage = b"\x7fELF garbage, not a library".repeat(40);
    let garbage_rec = format!("{}  {}\n", sha256_hex(&garbage), name.to_string_lossy()).into_bytes();
    for (what, lib, rec, mismatch) in [
        ("truncated", &bytes[..bytes.len() / 2], &rec[..], true),
        ("garbage with a matching record", &garbage[..], &garbage_rec[..], false),
    ] {
        let cache = d.join(what.replace(' ', "-"));
        fs::create_dir(&cache).unwrap();
        fs::set_permissions(&cache, fs::Permissions::from_mode(0o700)).unwrap();
        fs::write(cache.join(&name), lib).unwrap();
        fs::write(record(&cache.join(&name)), rec).unwrap();
        let lib = jit::compile_in(&cache, &source).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(!lib.cached, "{what}: rebuilt");
        // Either the hash, or (for bytes matching their record) the loader, rejects it.
        let why = lib.discarded.clone().unwrap_or_default();
        assert!(!why.is_empty() && why.contains("does not match its SHA-256 record") == mismatch, "{what}: {why}");
        agrees(&lib, &tapes);
        let again = jit::compile_in(&cache, &source).unwrap();
        assert!(again.cached && again.discarded.is_none(), "{what}: the rebuilt entry is used");
        agrees(&again, &tapes);
    }
    let _ = fs::remove_dir_all(&d);
}

/// mbdc creates its cache directory (and missing parents) private; directories others can
/// write, links and files are refused with E0703 before anything is read or written there.
#[test]
fn cache_directories_others_could_write_are_refused() {
    let d = tmpdir("refused");
    let (source, _) = pendulum();

    let fresh = d.join("parent").join("cache");
    jit::compile_in(&fresh, &source).unwrap();
    assert_eq!(fs::metadata(&fresh).unwrap().mode() & 0o777, 0o700);
    assert_eq!(fs::metadata(d.join("parent")).unwrap().mode() & 0o777, 0o700);
    let lib = library(&fresh);
    for f in [&lib, &record(&lib)] {
        assert_eq!(fs::metadata(f).unwrap().mode() & 0o022, 0, "{}", f.display());
    }

    let open = d.join("open");
    fs::create_dir(&open).unwrap();
    fs::set_permissions(&open, fs::Permissions::from_mode(0o777)).unwrap();
    let out = sim("models/benchmarks/pendulum.mbd", &d.join("o"), "jit", Some(&open));
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("error[E0703]"), "{err}");
    assert!(err.contains(&format!("`{}`", open.display())), "{err}");
    assert!(err.contains("writable by its group and by other users (mode 0777)"), "{err}");
    assert!(err.contains(&format!("chmod 700 {}", open.display())) && err.contains("MBDC_CACHE_DIR"), "{err}");
    assert!(listing(&open).is_empty(), "nothing written in a refused directory");

    let group = d.join("group");
    fs::create_dir(&group).unwrap();
    fs::set_permissions(&group, fs::Permissions::from_mode(0o770)).unwrap();
    let e = jit::compile_in(&group, &source).err();
    assert_eq!(e, Some(JitError::CacheRefused { path: group.clone(), problem: CacheProblem::Writable(0o770) }));
    // Readable by others is fine (caches made by earlier versions of mbdc are 0755).
    fs::set_permissions(&group, fs::Permissions::from_mode(0o755)).unwrap();
    assert!(jit::compile_in(&group, &source).is_ok());

    // A link, even to a private directory of ours, and with a trailing slash.
    let link = d.join("link");
    std::os::unix::fs::symlink(&fresh, &link).unwrap();
    let out = sim("models/benchmarks/pendulum.mbd", &d.join("o"), "jit", Some(&link));
    let err = stderr(&out);
    assert!(err.contains("error[E0703]") && err.contains(&format!("it is a symbolic link (to `{}`)", fresh.display())), "{err}");
    let slash = PathBuf::from(format!("{}/", link.display()));
    assert!(matches!(jit::compile_in(&slash, &source), Err(JitError::CacheRefused { problem: CacheProblem::Symlink(_), .. })));

    let file = d.join("file");
    fs::write(&file, "").unwrap();
    assert!(matches!(jit::compile_in(&file, &source), Err(JitError::CacheRefused { problem: CacheProblem::NotADirectory, .. })));

    // Another owner: the check itself with another user id, and (as root, who can give a
    // directory away) a directory of `nobody`.
    let m = fs::symlink_metadata(&fresh).unwrap();
    assert_eq!(jit::dir_problem(&fresh, &m, m.uid()), None);
    assert_eq!(jit::dir_problem(&fresh, &m, m.uid() + 1), Some(CacheProblem::Owner { owner: m.uid(), euid: m.uid() + 1 }));
    if jit::euid() == 0 {
        let theirs = d.join("theirs");
        fs::create_dir(&theirs).unwrap();
        std::os::unix::fs::chown(&theirs, Some(65534), Some(65534)).unwrap();
        let out = sim("models/benchmarks/pendulum.mbd", &d.join("o"), "jit", Some(&theirs));
        let err = stderr(&out);
        assert!(err.contains("error[E0703]") && err.contains("it belongs to another user (uid 65534; mbdc runs as uid 0)"), "{err}");
        assert!(listing(&theirs).is_empty());
    } else {
        eprintln!("not root: the directory of another user is checked through `dir_problem` only");
    }
    let _ = fs::remove_dir_all(&d);
}

/// Processes (and threads) compiling the same equations at once all succeed: one builds,
/// the others wait for it and load its library; no temporary file is left behind.
#[test]
fn concurrent_compiles_of_the_same_model_succeed() {
    let d = tmpdir("concurrent");
    let model = "models/benchmarks/double_pendulum.mbd";
    let reference = d.join("interp");
    assert!(sim(model, &reference, "interp", None).status.success());
    let expected = fs::read(reference.join("swing.csv")).unwrap();
    let cache = d.join("cache");
    let children: Vec<_> = (0..2)
        .map(|k| {
            Command::new(env!("CARGO_BIN_EXE_mbdc"))
                .args(["sim", model, "-q", "--backend", "jit", "-o"])
                .arg(d.join(format!("out{k}")))
                .env("MBDC_CACHE_DIR", &cache)
                .current_dir(common::root())
                .spawn()
                .unwrap()
        })
        .collect();
    for (k, c) in children.into_iter().enumerate() {
        let out = c.wait_with_output().unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        assert_eq!(fs::read(d.join(format!("out{k}")).join("swing.csv")).unwrap(), expected);
    }
    let files = listing(&cache);
    assert_eq!(files.len(), 3, "library, record and lock: {files:?}");

    let (source, tapes) = pendulum();
    let threads = d.join("threads");
    let libs: Vec<_> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..2).map(|_| s.spawn(|| jit::compile_in(&threads, &source).unwrap())).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(libs.iter().filter(|l| !l.cached).count(), 1, "built once");
    for l in &libs {
        agrees(l, &tapes);
    }
    let _ = fs::remove_dir_all(&d);
}

/// `MBDC_CACHE_DIR`, else `XDG_CACHE_HOME/mbdc` (absolute only), else `~/.cache/mbdc`;
/// empty counts as unset; with none there is no cache directory.
#[test]
fn cache_location() {
    let at = |vars: &[(&str, &str)]| jit::cache_dir_from(|k| vars.iter().find(|(n, _)| *n == k).map(|(_, v)| std::ffi::OsString::from(v)));
    let all = [("MBDC_CACHE_DIR", "/c"), ("XDG_CACHE_HOME", "/x"), ("HOME", "/h")];
    assert_eq!(at(&all), Some(PathBuf::from("/c")));
    assert_eq!(at(&all[1..]), Some(PathBuf::from("/x/mbdc")));
    assert_eq!(at(&[("XDG_CACHE_HOME", "relative"), ("HOME", "/h")]), Some(PathBuf::from("/h/.cache/mbdc")));
    assert_eq!(at(&[("MBDC_CACHE_DIR", ""), ("HOME", "/h")]), Some(PathBuf::from("/h/.cache/mbdc")));
    assert_eq!(at(&[("HOME", "")]), None);
    assert_eq!(at(&[]), None);
}

/// Without HOME (nor the other variables) the library is built in a private directory of
/// its own, removed after the run: nothing is left in, or taken from, the temporary directory.
#[test]
fn without_a_cache_directory_nothing_is_shared() {
    let d = tmpdir("no-home");
    let tmp = d.join("tmp");
    fs::create_dir(&tmp).unwrap();
    // The toolchain's own rustc: a rustup proxy would look for its toolchains under HOME.
    let sysroot = Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into())).args(["--print", "sysroot"]).output().unwrap();
    let rustc = Path::new(String::from_utf8_lossy(&sysroot.stdout).trim()).join("bin").join("rustc");
    // What an earlier version of mbdc would have loaded.
    fs::create_dir(tmp.join("mbdc-cache")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_mbdc"))
        .args(["sim", "models/benchmarks/pendulum.mbd", "-q", "--backend", "jit", "-o"])
        .arg(d.join("out"))
        .env_remove("HOME")
        .env_remove("XDG_CACHE_HOME")
        .env_remove("MBDC_CACHE_DIR")
        .env("TMPDIR", &tmp)
        .env("RUSTC", &rustc)
        .current_dir(common::root())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(listing(&tmp), ["mbdc-cache"]);
    assert!(listing(&tmp.join("mbdc-cache")).is_empty());
    let _ = fs::remove_dir_all(&d);
}

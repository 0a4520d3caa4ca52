//! The compiled back end: emitted Rust built by `rustc` into a cdylib, cached by content
//! hash, loaded with `libloading`.
//!
//! The cache lives in `$MBDC_CACHE_DIR`, else `$XDG_CACHE_HOME/mbdc`, else `~/.cache/mbdc`.
//! Its key hashes the emitted source, the ABI version and the mbdc version, so a cached
//! library is never used for different equations. The rustc version is not part of the key:
//! the entry points are plain `extern "C"` functions over `f64` slices, and the emitted code
//! uses only IEEE operations and libm calls whose results do not depend on the compiler (no
//! fast-math, no contraction), so a library built by another rustc computes the same bits —
//! and a cached run needs no rustc process at all. Libraries are written to a
//! temporary name and renamed, so concurrent runs never load a half-written file.

use sha2::{Digest, Sha256};
use std::path::PathBuf;
use std::process::Command;
use std::sync::Arc;

/// Signature of an emitted entry point.
pub type EntryPoint = unsafe extern "C" fn(*const f64, *mut f64, *mut f64);

/// Why the compiled back end is unavailable.
#[derive(Debug, Clone, PartialEq)]
pub enum JitError {
    RustcMissing(String),
    CompileFailed(String),
    LoadFailed(String),
    Io(String),
}

impl std::fmt::Display for JitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            JitError::RustcMissing(m) => write!(f, "rustc was not found ({m})"),
            JitError::CompileFailed(m) => write!(f, "rustc failed on the emitted equations:\n{m}"),
            JitError::LoadFailed(m) => write!(f, "the compiled equations could not be loaded: {m}"),
            JitError::Io(m) => write!(f, "{m}"),
        }
    }
}

/// A loaded library of compiled equations.
pub struct Library {
    lib: libloading::Library,
    pub path: PathBuf,
    /// The library came from the cache (no rustc run).
    pub cached: bool,
}

impl Library {
    /// Looks up `mbdc_<name>`.
    pub fn entry(&self, name: &str) -> Result<EntryPoint, JitError> {
        let sym = format!("mbdc_{name}");
        // SAFETY: the symbol is emitted by `emit` with exactly the `EntryPoint` signature; the
        // ABI version was checked when the library was loaded.
        unsafe {
            let f: libloading::Symbol<EntryPoint> =
                self.lib.get(sym.as_bytes()).map_err(|e| JitError::LoadFailed(format!("{sym}: {e}")))?;
            Ok(*f)
        }
    }
}

fn rustc() -> String {
    std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_string())
}

/// Directory of compiled equations.
pub fn cache_dir() -> PathBuf {
    if let Ok(d) = std::env::var("MBDC_CACHE_DIR") {
        return PathBuf::from(d);
    }
    if let Ok(d) = std::env::var("XDG_CACHE_HOME") {
        return PathBuf::from(d).join("mbdc");
    }
    if let Ok(h) = std::env::var("HOME") {
        return PathBuf::from(h).join(".cache").join("mbdc");
    }
    std::env::temp_dir().join("mbdc-cache")
}

fn rustc_missing(e: std::io::Error) -> JitError {
    JitError::RustcMissing(format!("`{}`: {e}", rustc()))
}

/// Compiles (or finds in the cache) and loads the emitted source.
pub fn compile(source: &str) -> Result<Arc<Library>, JitError> {
    let mut h = Sha256::new();
    h.update(source.as_bytes());
    h.update(env!("CARGO_PKG_VERSION").as_bytes());
    h.update(super::emit::ABI_VERSION.to_le_bytes());
    let key: String = h.finalize().iter().take(16).map(|b| format!("{b:02x}")).collect();
    let dir = cache_dir();
    std::fs::create_dir_all(&dir).map_err(|e| JitError::Io(format!("cannot create the cache directory {}: {e}", dir.display())))?;
    let lib_path = dir.join(format!("mbdc_{key}.{}", std::env::consts::DLL_EXTENSION));
    let mut cached = lib_path.exists();
    if !cached {
        let tag = format!(
            "{}_{}",
            std::process::id(),
            std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0)
        );
        let src_path = dir.join(format!("mbdc_{key}_{tag}.rs"));
        let tmp_lib = dir.join(format!("mbdc_{key}_{tag}.tmp"));
        std::fs::write(&src_path, source).map_err(|e| JitError::Io(format!("cannot write {}: {e}", src_path.display())))?;
        let out = Command::new(rustc())
            .args([
                "--crate-type",
                "cdylib",
                "--edition",
                "2021",
                "-C",
                "opt-level=3",
                "-C",
                "panic=abort",
                "-C",
                "debuginfo=0",
                "--crate-name",
            ])
            .arg(format!("mbdc_{key}"))
            .arg("-o")
            .arg(&tmp_lib)
            .arg(&src_path)
            .output()
            .map_err(rustc_missing);
        let _ = std::fs::remove_file(&src_path);
        let out = out?;
        if !out.status.success() {
            let _ = std::fs::remove_file(&tmp_lib);
            let err = String::from_utf8_lossy(&out.stderr);
            return Err(JitError::CompileFailed(err.lines().take(30).collect::<Vec<_>>().join("\n")));
        }
        std::fs::rename(&tmp_lib, &lib_path).map_err(|e| JitError::Io(format!("cannot store {}: {e}", lib_path.display())))?;
    } else {
        cached = true;
    }
    // SAFETY: loading runs no initialisers beyond Rust's std (the emitted file has no statics
    // with constructors); the library is kept alive by the returned Arc.
    let lib = unsafe { libloading::Library::new(&lib_path) }.map_err(|e| JitError::LoadFailed(e.to_string()))?;
    let lib = Library { lib, path: lib_path, cached };
    // SAFETY: the symbol is emitted with this signature.
    let abi = unsafe {
        let f: libloading::Symbol<unsafe extern "C" fn() -> u32> =
            lib.lib.get(b"mbdc_abi_version").map_err(|e| JitError::LoadFailed(e.to_string()))?;
        f()
    };
    if abi != super::emit::ABI_VERSION {
        return Err(JitError::LoadFailed(format!("ABI version {abi}, expected {}", super::emit::ABI_VERSION)));
    }
    Ok(Arc::new(lib))
}

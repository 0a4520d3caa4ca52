//! The compiled back end: emitted Rust built by `rustc` into a cdylib, cached by content
//! hash, loaded with `libloading`.
//!
//! The cache lives in `$MBDC_CACHE_DIR`, else `$XDG_CACHE_HOME/mbdc`, else `~/.cache/mbdc`.
//! Its key hashes the emitted source, the ABI version and the mbdc version, so a cached
//! library is never used for different equations. The rustc version is not part of the key:
//! the entry points are plain `extern "C"` functions over `f64` slices, and the emitted code
//! uses only IEEE operations and libm calls whose results do not depend on the compiler (no
//! fast-math, no contraction), so a library built by another rustc computes the same bits —
//! and a cached run needs no rustc process at all.
//!
//! Loading a library runs its code inside mbdc, so the cache must only ever hand back what
//! mbdc built:
//!
//! - The directory is private. mbdc creates it with mode 0700; an existing one must be a
//!   directory (not a symbolic link), owned by the effective user and writable by nobody
//!   else, or it is refused ([`JitError::CacheRefused`]). Only its owner (and root) can then
//!   add, replace or rename entries, which is why checking a file and then loading it by
//!   path cannot be raced by another user: anyone able to swap the file between the two
//!   already runs as this user.
//! - Each library `mbdc_<key>.so` has a record `mbdc_<key>.so.sha256` (the format of
//!   `sha256sum`, naming the library) written when it was built. Before loading, the library
//!   and its record must be regular files owned by this user and writable by nobody else,
//!   and the library's bytes must hash to the record. An entry that fails (no record, a
//!   record of another library, truncated or foreign bytes) is deleted and rebuilt, never
//!   loaded; so is a verified entry that fails to load or has another ABI version.
//! - Builds are installed atomically: rustc writes a unique temporary name, which is renamed
//!   into place after its record. A lock file per entry (`flock`) makes processes compiling
//!   the same equations take turns: the second one waits and loads the first one's library
//!   instead of building it again or deleting it while it is being installed.
//! - Without `MBDC_CACHE_DIR`, `XDG_CACHE_HOME` or `HOME` there is no per-user place to keep
//!   libraries, and a fixed path in the shared temporary directory could be created first by
//!   another user. The library is then built in a fresh private directory (a random name
//!   created with mode 0700, which fails rather than reuse anything that exists), loaded,
//!   and the directory removed: a loaded library stays mapped, and nothing is cached.

use sha2::{Digest, Sha256};
use std::ffi::OsString;
use std::fs::{self, File};
use std::io::{ErrorKind, Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicU64, Ordering};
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
    /// The cache directory is not private to this user: nothing in it is loaded.
    CacheRefused {
        path: PathBuf,
        problem: CacheProblem,
    },
    /// Cranelift generates no code for this processor (or these settings).
    Unsupported(String),
    /// Cranelift failed on the equations (a bug in mbdc's translation).
    Codegen(String),
}

impl std::fmt::Display for JitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            JitError::RustcMissing(m) => write!(f, "rustc was not found ({m})"),
            JitError::CompileFailed(m) => write!(f, "rustc failed on the emitted equations:\n{m}"),
            JitError::LoadFailed(m) => write!(f, "the compiled equations could not be loaded: {m}"),
            JitError::Io(m) => write!(f, "{m}"),
            JitError::CacheRefused { path, problem } => {
                write!(f, "refusing the cache directory `{}` of the compiled back end: {problem}", path.display())
            }
            JitError::Unsupported(m) => write!(f, "Cranelift cannot generate code for this processor ({m})"),
            JitError::Codegen(m) => write!(f, "Cranelift failed on the equations: {m}"),
        }
    }
}

/// What makes a directory unfit to hold libraries that mbdc loads.
#[derive(Debug, Clone, PartialEq)]
pub enum CacheProblem {
    /// A symbolic link (to this target): whoever controls the link chooses the directory.
    Symlink(PathBuf),
    NotADirectory,
    /// Owned by another user, who could plant libraries in it.
    Owner {
        owner: u32,
        euid: u32,
    },
    /// Writable by its group or by others (the permission bits).
    Writable(u32),
}

impl std::fmt::Display for CacheProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CacheProblem::Symlink(t) => write!(f, "it is a symbolic link (to `{}`)", t.display()),
            CacheProblem::NotADirectory => write!(f, "it is not a directory"),
            CacheProblem::Owner { owner, euid } => write!(f, "it belongs to another user (uid {owner}; mbdc runs as uid {euid})"),
            CacheProblem::Writable(mode) => {
                let who = match (mode & 0o020 != 0, mode & 0o002 != 0) {
                    (true, true) => "its group and by other users",
                    (true, false) => "its group",
                    _ => "other users",
                };
                write!(f, "it is writable by {who} (mode {mode:04o})")
            }
        }
    }
}

impl CacheProblem {
    /// How to get a usable cache (printed as the hint of the diagnostic).
    pub fn hint(&self, path: &Path) -> String {
        let p = path.display();
        let tail = "or set MBDC_CACHE_DIR to a directory of your own (mbdc creates it with mode 0700); `--backend interp` needs no cache";
        match self {
            CacheProblem::Symlink(_) => format!("replace the link by a directory, {tail}"),
            CacheProblem::NotADirectory => format!("remove or rename `{p}`, {tail}"),
            CacheProblem::Owner { .. } => format!("libraries in it could have been planted: use a directory of your own, {tail}"),
            CacheProblem::Writable(_) => format!("make it private with `chmod 700 {p}`, {tail}"),
        }
    }
}

/// A loaded library of compiled equations.
pub struct Library {
    lib: libloading::Library,
    /// Where it was loaded from (already removed when there was no cache directory).
    pub path: PathBuf,
    /// The library came from the cache (no rustc run).
    pub cached: bool,
    /// Why an entry found in the cache was deleted and rebuilt instead of loaded.
    pub discarded: Option<String>,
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

/// Directory of compiled equations: `$MBDC_CACHE_DIR`, else `$XDG_CACHE_HOME/mbdc`, else
/// `$HOME/.cache/mbdc`; `None` without any of them (nothing is then cached between runs).
pub fn cache_dir() -> Option<PathBuf> {
    cache_dir_from(|k| std::env::var_os(k))
}

/// [`cache_dir`] with the environment given by `var`.
pub fn cache_dir_from(var: impl Fn(&str) -> Option<OsString>) -> Option<PathBuf> {
    // An empty variable counts as unset (as shells and the XDG specification treat it).
    let set = |k: &str| var(k).filter(|v| !v.is_empty()).map(PathBuf::from);
    if let Some(d) = set("MBDC_CACHE_DIR") {
        return Some(d);
    }
    // The XDG base-directory specification says to ignore a relative path.
    if let Some(d) = set("XDG_CACHE_HOME").filter(|d| d.is_absolute()) {
        return Some(d.join("mbdc"));
    }
    set("HOME").map(|h| h.join(".cache").join("mbdc"))
}

/// The effective user id of this process (0 where there are no user ids).
pub fn euid() -> u32 {
    platform::euid()
}

/// What makes the directory `path`, with metadata `m` read without following links
/// (`fs::symlink_metadata`), unfit as a cache for a process running as user `euid`.
/// Group- or world-readable is fine: reading a library does not change what mbdc loads.
pub fn dir_problem(path: &Path, m: &fs::Metadata, euid: u32) -> Option<CacheProblem> {
    if m.file_type().is_symlink() {
        return Some(CacheProblem::Symlink(fs::read_link(path).unwrap_or_default()));
    }
    if !m.is_dir() {
        return Some(CacheProblem::NotADirectory);
    }
    let (owner, mode) = platform::owner_mode(m)?;
    if owner != euid {
        return Some(CacheProblem::Owner { owner, euid });
    }
    (mode & 0o022 != 0).then_some(CacheProblem::Writable(mode))
}

/// Creates the cache directory (mode 0700, parents too, as the XDG specification asks) or
/// checks an existing one.
fn private_dir(dir: &Path) -> Result<(), JitError> {
    // Without a trailing `/` or `/.`, which would make the metadata that of a link's target.
    let dir: PathBuf = dir.components().collect();
    let dir = dir.as_path();
    let io = |what: &str, e: std::io::Error| JitError::Io(format!("cannot {what} the cache directory {}: {e}", dir.display()));
    let m = match fs::symlink_metadata(dir) {
        Ok(m) => m,
        Err(e) if e.kind() == ErrorKind::NotFound => {
            platform::create_private_dir(dir, true).map_err(|e| io("create", e))?;
            fs::symlink_metadata(dir).map_err(|e| io("read", e))?
        }
        Err(e) => return Err(io("read", e)),
    };
    match dir_problem(dir, &m, platform::euid()) {
        Some(problem) => Err(JitError::CacheRefused { path: dir.to_path_buf(), problem }),
        None => Ok(()),
    }
}

/// A fresh private directory for one process, removed when dropped.
struct PrivateTempDir(PathBuf);

impl PrivateTempDir {
    fn create() -> Result<PrivateTempDir, JitError> {
        let base = std::env::temp_dir();
        let mut last = None;
        // A random name, created exclusively: a name another user created first (even as a
        // link) fails with "exists", and the next name is tried.
        for _ in 0..16 {
            let p = base.join(format!("mbdc-{}-{:016x}", std::process::id(), rand::random::<u64>()));
            match platform::create_private_dir(&p, false) {
                Ok(()) => return Ok(PrivateTempDir(p)),
                Err(e) if e.kind() == ErrorKind::AlreadyExists => last = Some(e),
                Err(e) => {
                    last = Some(e);
                    break;
                }
            }
        }
        let why = last.map(|e| e.to_string()).unwrap_or_default();
        Err(JitError::Io(format!("cannot create a private temporary directory in {}: {why}", base.display())))
    }
}

impl Drop for PrivateTempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

fn rustc_missing(e: std::io::Error) -> JitError {
    JitError::RustcMissing(format!("`{}`: {e}", rustc()))
}

/// The cache key of emitted source: 32 hex digits of a SHA-256.
fn cache_key(source: &str) -> String {
    let mut h = Sha256::new();
    h.update(source.as_bytes());
    h.update(env!("CARGO_PKG_VERSION").as_bytes());
    h.update(super::emit::ABI_VERSION.to_le_bytes());
    hex(&h.finalize()[..16])
}

/// Compiles (or finds in the cache) and loads the emitted source.
pub fn compile(source: &str) -> Result<Arc<Library>, JitError> {
    match cache_dir() {
        Some(dir) => compile_in(&dir, source),
        None => {
            let tmp = PrivateTempDir::create()?;
            compile_in(&tmp.0, source)
        }
    }
}

/// [`compile`] with the cache in `dir`.
pub fn compile_in(dir: &Path, source: &str) -> Result<Arc<Library>, JitError> {
    private_dir(dir)?;
    // An absolute path: `dlopen` searches the library path for a bare file name.
    let abs = std::path::absolute(dir).map_err(|e| JitError::Io(format!("cannot resolve the cache directory {}: {e}", dir.display())))?;
    let key = cache_key(source);
    let name = format!("mbdc_{key}.{}", std::env::consts::DLL_EXTENSION);
    let entry = Entry { lib: abs.join(&name), record: abs.join(format!("{name}.sha256")), name };
    let _lock = EntryLock::acquire(&abs.join(format!("mbdc_{key}.lock")))?;
    let discarded = match entry.verify() {
        Ok(false) => None,
        Ok(true) => match load(&entry.lib) {
            Ok(lib) => return Ok(Arc::new(Library { lib, path: entry.lib, cached: true, discarded: None })),
            Err(e) => Some(e),
        },
        Err(e) => Some(e),
    };
    if discarded.is_some() {
        entry.remove()?;
    }
    build(&abs, &key, source, &entry)?;
    // Checked again after the rename, so that what is loaded is what the record describes.
    match entry.verify() {
        Ok(true) => {}
        Ok(false) => return Err(JitError::LoadFailed(format!("{} vanished after it was built", entry.lib.display()))),
        Err(e) => return Err(JitError::LoadFailed(format!("the library just built fails its check: {e}"))),
    }
    let lib = load(&entry.lib).map_err(JitError::LoadFailed)?;
    Ok(Arc::new(Library { lib, path: entry.lib, cached: false, discarded }))
}

/// The files of one cache entry.
struct Entry {
    /// File name of the library, as its record names it.
    name: String,
    lib: PathBuf,
    record: PathBuf,
}

impl Entry {
    /// `Ok(false)`: no library; `Ok(true)`: the library matches its record; `Err`: why the
    /// entry must not be loaded.
    fn verify(&self) -> Result<bool, String> {
        let mut lib = match open_private(&self.lib) {
            Ok(f) => f,
            Err(None) => return Ok(false),
            Err(Some(e)) => return Err(e),
        };
        let rec = match open_private(&self.record) {
            Ok(f) => f,
            Err(None) => return Err(format!("{} has no SHA-256 record", self.name)),
            Err(Some(e)) => return Err(e),
        };
        let mut text = String::new();
        // A record is one line; a longer file is not one.
        rec.take(256).read_to_string(&mut text).map_err(|e| format!("{}: {e}", self.record.display()))?;
        let recorded = text
            .strip_suffix(&format!("  {}\n", self.name))
            .filter(|h| h.len() == 64 && h.bytes().all(|b| b.is_ascii_hexdigit()))
            .ok_or_else(|| format!("{} is not a SHA-256 record of {}", self.record.display(), self.name))?;
        let mut h = Sha256::new();
        std::io::copy(&mut lib, &mut h).map_err(|e| format!("{}: {e}", self.lib.display()))?;
        if hex(&h.finalize()) != recorded.to_ascii_lowercase() {
            return Err(format!("{} does not match its SHA-256 record", self.lib.display()));
        }
        Ok(true)
    }

    fn remove(&self) -> Result<(), JitError> {
        for p in [&self.lib, &self.record] {
            match fs::remove_file(p) {
                Ok(()) => {}
                Err(e) if e.kind() == ErrorKind::NotFound => {}
                Err(e) => return Err(JitError::Io(format!("cannot remove the unusable cache entry {}: {e}", p.display()))),
            }
        }
        Ok(())
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Opens a file of the cache for reading, without following a link, and checks it is a
/// regular file of this user that nobody else can write. `Err(None)`: there is no such file.
fn open_private(path: &Path) -> Result<File, Option<String>> {
    let f = match platform::open_nofollow(path) {
        Ok(f) => f,
        Err(e) if e.kind() == ErrorKind::NotFound => return Err(None),
        Err(e) => return Err(Some(format!("{}: {e}", path.display()))),
    };
    // The metadata of the open file, not of the path: these are the bytes that are read.
    let m = f.metadata().map_err(|e| Some(format!("{}: {e}", path.display())))?;
    if !m.is_file() {
        return Err(Some(format!("{} is not a regular file", path.display())));
    }
    if let Some((owner, mode)) = platform::owner_mode(&m) {
        if owner != platform::euid() {
            return Err(Some(format!("{} belongs to another user (uid {owner})", path.display())));
        }
        if mode & 0o022 != 0 {
            return Err(Some(format!("{} is writable by other users (mode {mode:04o})", path.display())));
        }
    }
    Ok(f)
}

/// An exclusive lock on one entry, held until dropped (closing the file releases it).
struct EntryLock {
    _file: Option<File>,
}

impl EntryLock {
    fn acquire(path: &Path) -> Result<EntryLock, JitError> {
        let f = platform::open_lock(path).map_err(|e| JitError::Io(format!("cannot create the lock file {}: {e}", path.display())))?;
        // A file system without locks still gets atomic installs; only the turn-taking is
        // lost, so go on without the lock rather than fail.
        Ok(EntryLock { _file: platform::lock(&f).ok().map(|()| f) })
    }
}

/// A name no other build uses: the process id (unique among running processes) and a
/// counter (unique within this one), with the time against leftovers of a crashed process.
fn unique_tag() -> String {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0);
    format!("{}_{}_{nanos}", std::process::id(), COUNTER.fetch_add(1, Ordering::Relaxed))
}

/// Builds the library with rustc into a temporary name, writes its record and renames both
/// into place.
fn build(dir: &Path, key: &str, source: &str, entry: &Entry) -> Result<(), JitError> {
    let tag = unique_tag();
    let src_path = dir.join(format!("mbdc_{key}_{tag}.rs"));
    let tmp_lib = dir.join(format!("mbdc_{key}_{tag}.tmp"));
    let tmp_rec = dir.join(format!("mbdc_{key}_{tag}.sha256.tmp"));
    platform::create_private_file(&src_path)
        .and_then(|mut f| f.write_all(source.as_bytes()))
        .map_err(|e| JitError::Io(format!("cannot write {}: {e}", src_path.display())))?;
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
    let _ = fs::remove_file(&src_path);
    let out = out?;
    if !out.status.success() {
        let _ = fs::remove_file(&tmp_lib);
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(JitError::CompileFailed(err.lines().take(30).collect::<Vec<_>>().join("\n")));
    }
    let install = || -> std::io::Result<()> {
        // rustc's output mode follows the umask, which may let the group write.
        platform::make_private(&tmp_lib)?;
        let mut h = Sha256::new();
        std::io::copy(&mut File::open(&tmp_lib)?, &mut h)?;
        let mut rec = platform::create_private_file(&tmp_rec)?;
        rec.write_all(format!("{}  {}\n", hex(&h.finalize()), entry.name).as_bytes())?;
        rec.sync_all()?;
        // The record first: a crash between the renames leaves a record without a library,
        // which is simply built again.
        fs::rename(&tmp_rec, &entry.record)?;
        fs::rename(&tmp_lib, &entry.lib)
    };
    install().map_err(|e| {
        let _ = fs::remove_file(&tmp_lib);
        let _ = fs::remove_file(&tmp_rec);
        JitError::Io(format!("cannot store {}: {e}", entry.lib.display()))
    })
}

/// Loads a verified library and checks its ABI version.
fn load(path: &Path) -> Result<libloading::Library, String> {
    // SAFETY: loading runs the library's initialisers. The file has just been checked to be
    // the one mbdc built from emitted source (its SHA-256 matches the record written then, in
    // a directory only this user can write), and that source has no statics with
    // constructors. The library is kept alive by the returned value.
    let lib = unsafe { libloading::Library::new(path) }.map_err(|e| e.to_string())?;
    // SAFETY: `emit` defines `mbdc_abi_version` as an `extern "C" fn() -> u32`; the symbol
    // is not used after `lib` is dropped.
    let abi = unsafe { lib.get::<unsafe extern "C" fn() -> u32>(b"mbdc_abi_version").map(|f| f()) }.map_err(|e| e.to_string())?;
    if abi != super::emit::ABI_VERSION {
        return Err(format!("ABI version {abi}, expected {}", super::emit::ABI_VERSION));
    }
    Ok(lib)
}

#[cfg(unix)]
mod platform {
    use std::fs::{self, DirBuilder, File, OpenOptions};
    use std::io;
    use std::os::unix::fs::{DirBuilderExt, MetadataExt, OpenOptionsExt, PermissionsExt};
    use std::os::unix::io::AsRawFd;
    use std::path::Path;

    pub fn euid() -> u32 {
        // SAFETY: geteuid has no preconditions and cannot fail.
        unsafe { libc::geteuid() }
    }

    pub fn owner_mode(m: &fs::Metadata) -> Option<(u32, u32)> {
        Some((m.uid(), m.mode() & 0o7777))
    }

    /// Mode 0700 (less any bits the umask removes), for the created parents too.
    pub fn create_private_dir(path: &Path, recursive: bool) -> io::Result<()> {
        DirBuilder::new().recursive(recursive).mode(0o700).create(path)
    }

    /// `O_NONBLOCK`: opening a FIFO planted under the name must not hang (it is then refused
    /// as not a regular file); it changes nothing for a regular file.
    pub fn open_nofollow(path: &Path) -> io::Result<File> {
        OpenOptions::new().read(true).custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK).open(path)
    }

    pub fn create_private_file(path: &Path) -> io::Result<File> {
        OpenOptions::new().write(true).create_new(true).mode(0o600).open(path)
    }

    pub fn open_lock(path: &Path) -> io::Result<File> {
        OpenOptions::new().write(true).create(true).truncate(false).mode(0o600).custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK).open(path)
    }

    pub fn make_private(path: &Path) -> io::Result<()> {
        fs::set_permissions(path, fs::Permissions::from_mode(0o700))
    }

    /// Blocks until this process holds the exclusive lock (released when `f` is closed).
    pub fn lock(f: &File) -> io::Result<()> {
        loop {
            // SAFETY: the descriptor belongs to `f`, which is open for the whole call; flock
            // only takes an advisory lock on it.
            if unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX) } == 0 {
                return Ok(());
            }
            let e = io::Error::last_os_error();
            if e.kind() != io::ErrorKind::Interrupted {
                return Err(e);
            }
        }
    }
}

/// Without Unix owners and modes, only links and file types are checked, and builds are
/// installed atomically without taking turns.
#[cfg(not(unix))]
mod platform {
    use std::fs::{self, DirBuilder, File, OpenOptions};
    use std::io;
    use std::path::Path;

    pub fn euid() -> u32 {
        0
    }

    pub fn owner_mode(_: &fs::Metadata) -> Option<(u32, u32)> {
        None
    }

    pub fn create_private_dir(path: &Path, recursive: bool) -> io::Result<()> {
        DirBuilder::new().recursive(recursive).create(path)
    }

    pub fn open_nofollow(path: &Path) -> io::Result<File> {
        if fs::symlink_metadata(path)?.file_type().is_symlink() {
            return Err(io::Error::other("a symbolic link"));
        }
        File::open(path)
    }

    pub fn create_private_file(path: &Path) -> io::Result<File> {
        OpenOptions::new().write(true).create_new(true).open(path)
    }

    pub fn open_lock(path: &Path) -> io::Result<File> {
        OpenOptions::new().write(true).create(true).truncate(false).open(path)
    }

    pub fn make_private(_: &Path) -> io::Result<()> {
        Ok(())
    }

    pub fn lock(_: &File) -> io::Result<()> {
        Err(io::Error::other("no advisory locks"))
    }
}

//! One FMU instance: the co-simulation, the importer's logger and the FMI state machine.

use mbdc::analysis::Compiled;
use mbdc::backend::Backend;
use mbdc::fmu::cosim::{CoSim, Exported};
use mbdc::fmu::{Settings, SETTINGS_FILE};
use std::ffi::{c_char, c_void, CString};
use std::path::{Path, PathBuf};

/// `fmi3Status`.
pub type Status = i32;
pub const OK: Status = 0;
pub const ERROR: Status = 3;
pub const FATAL: Status = 4;

/// `fmi3LogMessageCallback`.
pub type LogMessage = Option<unsafe extern "C" fn(env: *mut c_void, status: Status, category: *const c_char, message: *const c_char)>;

/// Where an instance is in the FMI 3.0 co-simulation state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated,
    Initialization,
    Step,
    Terminated,
    /// A call failed with `fmi3Fatal`, or a step failed: only `fmi3FreeInstance` (and for
    /// a failed step, `fmi3Terminate`, `fmi3Reset` and getting values) remain.
    Failed,
}

/// The importer's logger.
pub struct Logger {
    pub env: *mut c_void,
    pub callback: LogMessage,
    /// `loggingOn`: informative messages too (errors are always logged).
    pub on: bool,
}

impl Logger {
    /// Logs `message` with `status` (informative messages only when logging is on).
    pub fn log(&self, status: Status, message: &str) {
        let Some(cb) = self.callback else { return };
        if status == OK && !self.on {
            return;
        }
        let category = if status == OK {
            c"logStatusOK"
        } else if status >= ERROR {
            c"logStatusError"
        } else {
            c"logStatusWarning"
        };
        let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the importer gave the callback and its environment for this instance; the
        // strings live through the call.
        unsafe { cb(self.env, status, category.as_ptr(), text.as_ptr()) };
    }
}

/// An FMU instance.
pub struct Fmu {
    pub logger: Logger,
    pub state: State,
    pub cosim: CoSim,
    /// `resources/`, to reload the model at `fmi3Reset`.
    pub resources: PathBuf,
    /// The instantiation token the importer passed.
    pub token: String,
}

/// The stack of the thread that compiles the model (as the command line's).
const STACK_BYTES: usize = 256 << 20;

/// Reads the settings and the model under `resources`, checks the token and compiles the
/// analysis; the error text (diagnostics rendered) otherwise.
pub fn load(resources: &Path, token: &str) -> Result<CoSim, String> {
    let settings_path = resources.join(SETTINGS_FILE);
    let text = std::fs::read_to_string(&settings_path).map_err(|e| format!("cannot read `{}`: {e}", settings_path.display()))?;
    let settings: Settings = serde_json::from_str(&text).map_err(|e| format!("`{}` is not valid: {e}", settings_path.display()))?;
    if settings.token != token {
        return Err(format!(
            "the instantiation token `{token}` is not this FMU's (`{}`): the modelDescription.xml read does not belong to these resources",
            settings.token
        ));
    }
    let backend = match settings.backend.as_str() {
        "interp" => Backend::Interp,
        "cranelift" => Backend::Cranelift,
        other => return Err(format!("unknown back end `{other}` in `{}`", settings_path.display())),
    };
    let model = resources.join("model").join(&settings.file);
    let compile = move || {
        let name = settings.analysis.as_str();
        let session = mbdc::driver::load_for(&model, &settings.sets, Some(name));
        let built = session.and_then(|s| Compiled::build_selected(s, &|a| a.name == name));
        let c = match built {
            Ok(c) => c,
            Err(f) => return Err(mbdc::diag::render::to_string(&f.sources, &f.diags.list)),
        };
        let i = mbdc::fmu::find_analysis(&c, name).map_err(|d| mbdc::diag::render::to_string(&c.sources, &[d]))?;
        let sources = c.sources.clone();
        Exported::new(c, i, backend).map_err(|d| mbdc::diag::render::to_string(&sources, &d.list))
    };
    std::thread::scope(|s| {
        let worker = std::thread::Builder::new()
            .name("mbdc-fmu".into())
            .stack_size(STACK_BYTES)
            .spawn_scoped(s, compile)
            .map_err(|e| format!("cannot start the thread that compiles the model: {e}"))?;
        worker
            .join()
            .map_err(|p| format!("internal error in mbdc while compiling the model (a bug, please report it): {}", panic_text(&*p)))?
    })
    .map(CoSim::from)
}

/// The message of a panic's payload.
pub fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}

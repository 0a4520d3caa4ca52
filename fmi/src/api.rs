//! The exported FMI 3.0 functions (`fmi3Functions.h`): every entry runs its work under
//! `catch_unwind`, so that no panic unwinds into the importer.

use crate::instance::{load, panic_text, Fmu, LogMessage, Logger, State, Status, ERROR, FATAL, OK};
use std::ffi::{c_char, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// `fmi3Instance`: a `Box<Fmu>` given to the importer.
type Instance = *mut c_void;

/// Runs `f` on the instance behind `instance` (`fmi3Error` for a null one), logging its
/// error text; a panic is logged and leaves the instance failed (`fmi3Fatal`).
fn with(instance: Instance, call: &str, f: impl FnOnce(&mut Fmu) -> Result<Status, String>) -> Status {
    if instance.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null instance is the `Box<Fmu>` that fmi3InstantiateCoSimulation
    // returned and fmi3FreeInstance has not freed (the importer's obligation, FMI 3.0 §2.3).
    let fmu = unsafe { &mut *(instance as *mut Fmu) };
    match catch_unwind(AssertUnwindSafe(|| f(fmu))) {
        Ok(Ok(status)) => status,
        Ok(Err(message)) => {
            fmu.logger.log(ERROR, &format!("{call}: {message}"));
            ERROR
        }
        Err(p) => {
            fmu.state = State::Failed;
            fmu.logger.log(FATAL, &format!("{call}: internal error in mbdc (a bug, please report it with the model): {}", panic_text(&*p)));
            FATAL
        }
    }
}

/// Fails unless the instance is in one of `states`.
fn expect(fmu: &Fmu, call: &str, states: &[State]) -> Result<(), String> {
    if states.contains(&fmu.state) {
        Ok(())
    } else {
        Err(format!("{call} is not allowed in state {:?}", fmu.state))
    }
}

/// A C string, or `""` for null.
///
/// # Safety
/// `p` is null or a NUL-terminated string alive for the call.
unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: per the function's contract.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// A slice from the importer's pointer and length (empty for length 0).
///
/// # Safety
/// `p` points to `n` valid values when `n > 0`.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err("a null array was passed".into());
    }
    // SAFETY: per the function's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi3SetDebugLogging(
    instance: Instance,
    logging_on: bool,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> Status {
    with(instance, "fmi3SetDebugLogging", |fmu| {
        fmu.logger.on = logging_on;
        Ok(OK)
    })
}

/// # Safety
/// The strings are null or NUL-terminated; `log_message` is null or a valid callback.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    _instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    event_mode_used: bool,
    early_return_allowed: bool,
    _required_intermediate_variables: *const u32,
    _n_required_intermediate_variables: usize,
    instance_environment: *mut c_void,
    log_message: LogMessage,
    _intermediate_update: *mut c_void,
) -> Instance {
    // SAFETY: per the function's contract.
    let (token, resources) = unsafe { (text(instantiation_token), text(resource_path)) };
    let logger = Logger { env: instance_environment, callback: log_message, on: logging_on };
    let made = catch_unwind(AssertUnwindSafe(|| {
        if event_mode_used {
            return Err("event mode is not supported: this FMU has no events (hasEventMode = false)".to_string());
        }
        if early_return_allowed {
            logger.log(OK, "early return is never used: every step ends at its communication point");
        }
        if resources.is_empty() {
            return Err("no resource path was given: the FMU's model is in its resources/ folder".to_string());
        }
        let resources = PathBuf::from(resources);
        load(&resources, &token).map(|cosim| (cosim, resources))
    }));
    match made {
        Ok(Ok((cosim, resources))) => {
            logger.log(OK, &format!("instantiated from `{}`", resources.display()));
            Box::into_raw(Box::new(Fmu { logger, state: State::Instantiated, cosim, resources, token })) as Instance
        }
        Ok(Err(message)) => {
            logger.log(ERROR, &format!("fmi3InstantiateCoSimulation: {message}"));
            std::ptr::null_mut()
        }
        Err(p) => {
            logger.log(FATAL, &format!("fmi3InstantiateCoSimulation: internal error in mbdc: {}", panic_text(&*p)));
            std::ptr::null_mut()
        }
    }
}

/// # Safety
/// `log_message` is null or a valid callback.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    instance_environment: *mut c_void,
    log_message: LogMessage,
) -> Instance {
    let logger = Logger { env: instance_environment, callback: log_message, on: false };
    logger.log(ERROR, "fmi3InstantiateModelExchange: this FMU supports co-simulation only");
    std::ptr::null_mut()
}

/// # Safety
/// `log_message` is null or a valid callback.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    instance_environment: *mut c_void,
    log_message: LogMessage,
    _clock_update: *mut c_void,
    _lock_preemption: *mut c_void,
    _unlock_preemption: *mut c_void,
) -> Instance {
    let logger = Logger { env: instance_environment, callback: log_message, on: false };
    logger.log(ERROR, "fmi3InstantiateScheduledExecution: this FMU supports co-simulation only");
    std::ptr::null_mut()
}

#[no_mangle]
pub extern "C" fn fmi3FreeInstance(instance: Instance) {
    if instance.is_null() {
        return;
    }
    // SAFETY: the `Box<Fmu>` of fmi3InstantiateCoSimulation, freed once (the importer's
    // obligation); a panic in a destructor is caught.
    let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(instance as *mut Fmu) })));
}

#[no_mangle]
pub extern "C" fn fmi3EnterInitializationMode(
    instance: Instance,
    tolerance_defined: bool,
    tolerance: f64,
    start_time: f64,
    _stop_time_defined: bool,
    _stop_time: f64,
) -> Status {
    with(instance, "fmi3EnterInitializationMode", |fmu| {
        expect(fmu, "fmi3EnterInitializationMode", &[State::Instantiated])?;
        if start_time != 0.0 {
            return Err(format!("the start time must be 0 (the analysis starts at t = 0), not {start_time} s"));
        }
        if tolerance_defined {
            fmu.cosim.set_tolerance(tolerance)?;
            fmu.logger.log(OK, &format!("relative tolerance {tolerance}"));
        }
        fmu.state = State::Initialization;
        Ok(OK)
    })
}

#[no_mangle]
pub extern "C" fn fmi3ExitInitializationMode(instance: Instance) -> Status {
    with(instance, "fmi3ExitInitializationMode", |fmu| {
        expect(fmu, "fmi3ExitInitializationMode", &[State::Initialization])?;
        match fmu.cosim.initialize() {
            Ok(()) => {
                fmu.state = State::Step;
                Ok(OK)
            }
            Err(d) => Err(d.list.iter().map(|d| format!("{} [{}]", d.message, d.code.as_str())).collect::<Vec<_>>().join("; ")),
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi3Terminate(instance: Instance) -> Status {
    with(instance, "fmi3Terminate", |fmu| {
        expect(fmu, "fmi3Terminate", &[State::Step, State::Failed])?;
        fmu.state = State::Terminated;
        Ok(OK)
    })
}

#[no_mangle]
pub extern "C" fn fmi3Reset(instance: Instance) -> Status {
    with(instance, "fmi3Reset", |fmu| {
        fmu.cosim = load(&fmu.resources, &fmu.token)?;
        fmu.state = State::Instantiated;
        Ok(OK)
    })
}

/// # Safety
/// The arrays hold `n_value_references` and `n_values` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: Instance,
    value_references: *const u32,
    n_value_references: usize,
    values: *mut f64,
    n_values: usize,
) -> Status {
    with(instance, "fmi3GetFloat64", |fmu| {
        // SAFETY: per the function's contract.
        let vrs = unsafe { slice(value_references, n_value_references) }?;
        if n_values != vrs.len() || (n_values > 0 && values.is_null()) {
            return Err(format!("{} value references but room for {n_values} values: every variable is a scalar", vrs.len()));
        }
        for (k, &vr) in vrs.iter().enumerate() {
            let v = fmu.cosim.get(vr as usize)?;
            // SAFETY: `values` holds `n_values` = `vrs.len()` elements.
            unsafe { *values.add(k) = v };
        }
        Ok(OK)
    })
}

/// # Safety
/// The arrays hold `n_value_references` and `n_values` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: Instance,
    value_references: *const u32,
    n_value_references: usize,
    values: *const f64,
    n_values: usize,
) -> Status {
    with(instance, "fmi3SetFloat64", |fmu| {
        expect(fmu, "fmi3SetFloat64", &[State::Instantiated, State::Initialization, State::Step])?;
        // SAFETY: per the function's contract.
        let (vrs, vals) = unsafe { (slice(value_references, n_value_references)?, slice(values, n_values)?) };
        if vals.len() != vrs.len() {
            return Err(format!("{} value references but {} values: every variable is a scalar", vrs.len(), vals.len()));
        }
        for (&vr, &v) in vrs.iter().zip(vals) {
            fmu.cosim.set(vr as usize, v)?;
        }
        Ok(OK)
    })
}

/// # Safety
/// The out-pointers are null or valid.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: Instance,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Status {
    let put = |p: *mut bool, v: bool| {
        if !p.is_null() {
            // SAFETY: per the function's contract.
            unsafe { *p = v };
        }
    };
    put(event_handling_needed, false);
    put(terminate_simulation, false);
    put(early_return, false);
    with(instance, "fmi3DoStep", |fmu| {
        expect(fmu, "fmi3DoStep", &[State::Step])?;
        let t = fmu.cosim.time();
        if (current_communication_point - t).abs() > 1e-9 * t.abs().max(communication_step_size.abs()).max(1.0) {
            return Err(format!("the communication point {current_communication_point} s is not the time reached, {t} s"));
        }
        let result = fmu.cosim.step(communication_step_size);
        if !last_successful_time.is_null() {
            // SAFETY: per the function's contract.
            unsafe { *last_successful_time = fmu.cosim.time() };
        }
        match result {
            Ok(()) => Ok(OK),
            Err(d) => {
                fmu.state = State::Failed;
                put(terminate_simulation, true);
                Err(format!("{} [{}]", d.message, d.code.as_str()))
            }
        }
    })
}

/// An exported function the FMU does not support: `fmi3Error`, with a logged message.
macro_rules! unsupported {
    ($name:ident($instance:ident: Instance $(, $arg:ident: $ty:ty)*)) => {
        #[no_mangle]
        pub extern "C" fn $name($instance: Instance $(, $arg: $ty)*) -> Status {
            with($instance, stringify!($name), |_| {
                Err("not supported by this FMU (co-simulation without event mode, FMU states, clocks or derivatives; Float64 variables only)".to_string())
            })
        }
    };
}

include!("unsupported.rs");

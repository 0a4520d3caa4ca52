//! The binary inside an FMU written by `mbdc fmu` (docs/fmi.md): the FMI 3.0 C API for
//! co-simulation over [`mbdc::fmu::cosim::CoSim`].
//!
//! `fmi3InstantiateCoSimulation` reads `resources/mbdc-fmu.json` and the model's files under
//! `resources/model/`, compiles the model in process (the compiler's passes recurse over the
//! syntax tree: on a thread with the command line's stack), and checks the instantiation
//! token. Every entry catches panics: none crosses the C boundary; a panic is logged and
//! returns `fmi3Fatal`. Every function the FMI 3.0 headers declare is exported (importers
//! such as fmpy bind them all when they load the library); those of model exchange,
//! scheduled execution, event mode, FMU states, clocks, derivatives and the other variable
//! types return `fmi3Error` with a logged message.
#![allow(non_snake_case)]

mod api;
mod instance;

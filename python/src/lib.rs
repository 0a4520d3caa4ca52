//! `mbdc._mbdc`: the extension module under the Python package `mbdc` (python/mbdc/).
//!
//! It loads a file as `mbdc sim` does (`driver::load_for`, `Compiled::build`), checks it as
//! `mbdc check` does (`analysis::check`) and runs its analyses through the same in-memory
//! entries the command line writes its files from (`analysis::{simulate, equilibrium,
//! linearize, modes}`). What it hands to Python is plain data — numpy arrays for the numbers,
//! JSON text for the reports' structure, the diagnostics as `--message-format json` lines —
//! which the pure-Python part turns into the package's classes.
//!
//! Every call runs on a worker thread with the command line's stack (the compiler's passes
//! recurse over the syntax tree) and without the GIL; a panic there becomes a Python
//! `RuntimeError` rather than crossing the FFI boundary.

mod convert;

use mbdc::analysis::{self, registry, Compiled};
use mbdc::backend::Backend;
use mbdc::diag::{render, Diagnostic};
use mbdc::source::SourceMap;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

/// The worker thread's stack, as the command line's: reserved address space, not memory in
/// use.
const STACK_BYTES: usize = 256 << 20;

/// Runs `f` on a worker thread with the command line's stack; a panic is returned as its
/// message.
fn on_worker<T: Send>(f: impl FnOnce() -> T + Send) -> Result<T, String> {
    std::thread::scope(|s| {
        let worker = std::thread::Builder::new()
            .name("mbdc".into())
            .stack_size(STACK_BYTES)
            .spawn_scoped(s, f)
            .map_err(|e| format!("cannot start mbdc's worker thread: {e}"))?;
        worker.join().map_err(|p| {
            let what = p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned());
            what.unwrap_or_else(|| "a panic without a message".to_string())
        })
    })
}

/// Runs `f` on the worker thread with the GIL released; a panic is a `RuntimeError`.
fn solve<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| on_worker(f))
        .map_err(|msg| PyRuntimeError::new_err(format!("internal error in mbdc (a bug, please report it with the model file): {msg}")))
}

/// Diagnostics in the two forms the Python side reads: the text of each as the command line
/// prints it, and one JSON object per line (`--message-format json`), in the same order.
fn forms(sources: &SourceMap, diags: &[Diagnostic]) -> (Vec<String>, String) {
    let texts = diags.iter().map(|d| render::to_string(sources, std::slice::from_ref(d))).collect();
    (texts, render::to_json_lines(sources, diags))
}

/// The `mbdc.ModelError` carrying diagnostics, made by the Python side from their two forms.
fn model_error(py: Python<'_>, sources: &SourceMap, diags: &[Diagnostic]) -> PyErr {
    model_error_of(py, forms(sources, diags))
}

/// The `mbdc.ModelError` of diagnostics in their two forms.
fn model_error_of(py: Python<'_>, (text, json): (Vec<String>, String)) -> PyErr {
    let made = py.import("mbdc.diagnostics").and_then(|m| m.getattr("_error")).and_then(|f| f.call1((text, json)));
    match made {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// The back end named `interp`, `cranelift` or `rustc`.
fn backend_of(name: &str) -> PyResult<Backend> {
    match name {
        "interp" => Ok(Backend::Interp),
        "cranelift" => Ok(Backend::Cranelift),
        "rustc" | "jit" => Ok(Backend::Rustc),
        other => Err(PyValueError::new_err(format!("unknown backend `{other}`: use `interp`, `cranelift` or `rustc`"))),
    }
}

/// What a finished sweep reports: its summary lines, warnings and files; or the diagnostics
/// it could not run with.
type SweepEnd = Result<(Vec<String>, Vec<Diagnostic>, Vec<PathBuf>), mbdc::Diagnostics>;

/// Diagnostics in their two forms (see [`forms`]).
type Forms = (Vec<String>, String);

/// A finished sweep as Python receives it: its summary lines, warnings and files.
type SweepSummary = (Vec<String>, Forms, Vec<PathBuf>);

/// A sweep running on its own thread, writing its table to DIR/NAME.csv row by row as the
/// cases finish, exactly as `mbdc sweep -o DIR` (the same entry, `analysis::sweep::run`);
/// Python reads the rows from the table as they appear.
#[pyclass(frozen, module = "mbdc._mbdc")]
struct SweepRun {
    compiled: Arc<Compiled>,
    table: PathBuf,
    /// The run's thread until it is joined, then what it ended with.
    thread: Mutex<Option<JoinHandle<SweepEnd>>>,
    end: Mutex<Option<Result<SweepEnd, String>>>,
}

impl SweepRun {
    /// Joins the thread once it has finished (or, with `block`, waits for it); true when the
    /// end is known.
    fn settle(&self, block: bool) -> bool {
        let mut thread = self.thread.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(t) = thread.take() {
            if !block && !t.is_finished() {
                *thread = Some(t);
                return false;
            }
            let ended = t.join().map_err(|p| {
                let what = p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned());
                what.unwrap_or_else(|| "a panic without a message".to_string())
            });
            *self.end.lock().unwrap_or_else(|p| p.into_inner()) = Some(ended);
        }
        true
    }
}

#[pymethods]
impl SweepRun {
    /// The table the sweep writes (DIR/NAME.csv).
    #[getter]
    fn table(&self) -> PathBuf {
        self.table.clone()
    }

    /// Whether the sweep has ended (every case run, or stopped by an error).
    fn done(&self) -> bool {
        self.settle(false)
    }

    /// Waits (without the GIL) for the sweep to end; then what it ended with: (summary
    /// lines, warnings in their two forms, files written). A sweep that could not run (or
    /// could not write its table) raises `ModelError`.
    fn wait(&self, py: Python<'_>) -> PyResult<SweepSummary> {
        py.detach(|| self.settle(true));
        let end = self.end.lock().unwrap_or_else(|p| p.into_inner());
        match end.as_ref() {
            Some(Ok(Ok((lines, warnings, files)))) => Ok((lines.clone(), forms(&self.compiled.sources, warnings), files.clone())),
            Some(Ok(Err(d))) => Err(model_error(py, &self.compiled.sources, &d.list)),
            Some(Err(msg)) => {
                Err(PyRuntimeError::new_err(format!("internal error in mbdc (a bug, please report it with the model file): {msg}")))
            }
            None => Err(PyRuntimeError::new_err("internal error in mbdc: the sweep's thread ended without a result")),
        }
    }
}

/// Where a model's text came from, to read it again for a check.
enum Source {
    File(PathBuf),
    Text { name: String, text: String },
}

impl Source {
    /// Reads and compiles it with the parameter overrides `sets`.
    fn load(&self, sets: &[(String, String)]) -> Result<analysis::Session, analysis::Failed> {
        match self {
            Source::File(path) => mbdc::driver::load(path, sets),
            Source::Text { name, text } => mbdc::driver::load_text(name, text, sets),
        }
    }
}

/// A loaded model file: its compiled program with the equations of every model its
/// analyses run, built once; each analysis runs on it with its own state.
#[pyclass(frozen, module = "mbdc._mbdc")]
struct Model {
    /// Shared with the threads of the sweeps it runs.
    compiled: Arc<Compiled>,
    source: Source,
    sets: Vec<(String, String)>,
}

/// Compiles a source and builds it for its analyses (as `mbdc sim` without `--analysis`).
fn build(py: Python<'_>, source: Source, sets: Vec<(String, String)>) -> PyResult<Model> {
    let built = solve(py, || source.load(&sets).and_then(Compiled::build))?;
    match built {
        Ok(compiled) => Ok(Model { compiled: Arc::new(compiled), source, sets }),
        Err(f) => Err(model_error(py, &f.sources, &f.diags.list)),
    }
}

/// Loads a model file; `sets` override parameters (`NAME`, value expression), as `--set`.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf, sets: Vec<(String, String)>) -> PyResult<Model> {
    build(py, Source::File(path), sets)
}

/// Loads a model from its text, named `name` in diagnostics.
#[pyfunction]
fn loads(py: Python<'_>, text: String, name: String, sets: Vec<(String, String)>) -> PyResult<Model> {
    build(py, Source::Text { name, text }, sets)
}

impl Model {
    /// The index of the analysis of kind `keyword` named `name` (the only one of its kind
    /// when `name` is `None`); a `ValueError` that names the candidates otherwise.
    fn find(&self, name: Option<&str>, keyword: &str) -> PyResult<usize> {
        let all = &self.compiled.program.analyses;
        let of_kind: Vec<usize> = (0..all.len()).filter(|&i| registry::of(&all[i].kind).keyword() == keyword).collect();
        let names: Vec<&str> = of_kind.iter().map(|&i| all[i].name.as_str()).collect();
        let file = self.compiled.file_name();
        let Some(name) = name else {
            return match of_kind.as_slice() {
                [i] => Ok(*i),
                [] => Err(PyValueError::new_err(format!("`{file}` has no {keyword} analysis"))),
                _ => Err(PyValueError::new_err(format!(
                    "`{file}` has {} {keyword} analyses: name one of {}",
                    of_kind.len(),
                    names.join(", ")
                ))),
            };
        };
        if let Some(&i) = of_kind.iter().find(|&&i| all[i].name == name) {
            return Ok(i);
        }
        if let Some(a) = all.iter().find(|a| a.name == name) {
            let other = registry::of(&a.kind).keyword();
            return Err(PyValueError::new_err(format!("`{name}` is a {other} analysis, not a {keyword} analysis")));
        }
        let hint = mbdc::diag::did_you_mean(name, names.iter().copied()).map(|n| format!(" (did you mean `{n}`?)")).unwrap_or_default();
        Err(PyValueError::new_err(format!(
            "no {keyword} analysis `{name}` in `{file}`{hint}; {keyword} analyses: {}",
            if names.is_empty() { "none".to_string() } else { names.join(", ") }
        )))
    }

    /// Runs `f` on analysis `i` without the GIL; its diagnostics raise `ModelError`.
    fn run<T: Send>(&self, py: Python<'_>, f: impl FnOnce(&Compiled) -> Result<T, mbdc::Diagnostics> + Send) -> PyResult<T> {
        let c: &Compiled = &self.compiled;
        solve(py, || f(c))?.map_err(|d| model_error(py, &c.sources, &d.list))
    }
}

#[pymethods]
impl Model {
    /// The name of the file (or of the text) in diagnostics.
    #[getter]
    fn file(&self) -> String {
        self.compiled.file_name()
    }

    /// The warnings of compiling and building the file: (texts, JSON lines).
    fn warnings(&self) -> (Vec<String>, String) {
        forms(&self.compiled.sources, &self.compiled.diags.list)
    }

    /// What `mbdc check` finds, errors and warnings: (texts, JSON lines).
    fn check(&self, py: Python<'_>) -> PyResult<(Vec<String>, String)> {
        let (source, sets) = (&self.source, &self.sets);
        let checked = solve(py, || match source.load(sets) {
            Ok(session) => analysis::check(session),
            Err(failed) => failed.into(),
        })?;
        Ok(forms(&checked.sources, &checked.diags.list))
    }

    /// The analyses of the file in its order: (name, kind keyword, model name).
    fn analyses(&self) -> Vec<(String, String, String)> {
        let p = &self.compiled.program;
        p.analyses.iter().map(|a| (a.name.clone(), registry::of(&a.kind).keyword().to_string(), p.models[a.model].name.clone())).collect()
    }

    /// Runs a simulation (`name`, or the file's only one) with the back end `backend`
    /// (`interp`, `cranelift` or `rustc`).
    #[pyo3(signature = (name, backend))]
    fn simulate<'py>(&self, py: Python<'py>, name: Option<&str>, backend: &str) -> PyResult<Bound<'py, PyDict>> {
        let backend = backend_of(backend)?;
        let i = self.find(name, "simulate")?;
        let (tr, summary, report) = self.run(py, |c| {
            let (tr, summary) = analysis::simulate(c, i, backend)?;
            // A report that cannot be made does not lose the run's results (as `mbdc sim`).
            let report = analysis::sim_report(c, i, &tr);
            Ok((tr, summary, report))
        })?;
        convert::simulation(py, &self.compiled.sources, &tr, &summary, report)
    }

    /// Solves an equilibrium analysis.
    #[pyo3(signature = (name))]
    fn equilibrium<'py>(&self, py: Python<'py>, name: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        let i = self.find(name, "equilibrium")?;
        let r = self.run(py, |c| analysis::equilibrium(c, i))?;
        convert::json_only(py, &r)
    }

    /// Forms the linear model of a linearize analysis.
    #[pyo3(signature = (name))]
    fn linearize<'py>(&self, py: Python<'py>, name: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        let i = self.find(name, "linearize")?;
        let r = self.run(py, |c| analysis::linearize(c, i))?;
        convert::linear(py, &r)
    }

    /// Runs a campbell analysis: its report (NAME.json) as JSON.
    #[pyo3(signature = (name))]
    fn campbell<'py>(&self, py: Python<'py>, name: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        let i = self.find(name, "campbell")?;
        let r = self.run(py, |c| analysis::campbell(c, i))?;
        convert::json_only(py, &r)
    }

    /// Runs a floquet analysis: its report (NAME.json) as JSON.
    #[pyo3(signature = (name))]
    fn floquet<'py>(&self, py: Python<'py>, name: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        let i = self.find(name, "floquet")?;
        let r = self.run(py, |c| analysis::floquet(c, i))?;
        convert::json_only(py, &r)
    }

    /// Starts sweep `name` (or the file's only one) on its own thread, writing its table and
    /// files to `output` as `mbdc sweep -o OUTPUT --jobs JOBS` does (a table already there is
    /// continued); returns the running sweep and its layout: (cases, swept parameters,
    /// results).
    #[pyo3(signature = (name, output, jobs, backend))]
    fn sweep(
        &self,
        name: Option<&str>,
        output: PathBuf,
        jobs: Option<usize>,
        backend: &str,
    ) -> PyResult<(SweepRun, (usize, usize, usize))> {
        let backend = backend_of(backend)?;
        let i = self.find(name, "sweep")?;
        let a = &self.compiled.program.analyses[i];
        let mbdc::sema::hir::AnalysisKind::Sweep(s) = &a.kind else {
            return Err(PyRuntimeError::new_err("internal error in mbdc: a sweep analysis is not a sweep"));
        };
        let layout = (s.cases.len(), s.params.len(), s.results.len());
        let table = output.join(format!("{}.csv", a.name));
        if jobs == Some(0) {
            return Err(PyValueError::new_err("jobs = 0: give at least one thread, or None for every core"));
        }
        let opts = analysis::RunOptions {
            backend,
            output,
            progress: false,
            sweep: analysis::sweep::SweepOptions { jobs, shard: None, collect: false },
        };
        let c = Arc::clone(&self.compiled);
        let thread = std::thread::Builder::new()
            .name("mbdc sweep".into())
            .stack_size(STACK_BYTES)
            .spawn(move || {
                use mbdc::analysis::Outcome;
                analysis::sweep::run(&c, i, &opts).map(|o| (o.summary(), o.warnings().to_vec(), o.files.clone()))
            })
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start the sweep's thread: {e}")))?;
        let run = SweepRun { compiled: Arc::clone(&self.compiled), table, thread: Mutex::new(Some(thread)), end: Mutex::new(None) };
        Ok((run, layout))
    }

    /// Computes the modes of a modes analysis.
    #[pyo3(signature = (name))]
    fn modes<'py>(&self, py: Python<'py>, name: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        let i = self.find(name, "modes")?;
        let r = self.run(py, |c| analysis::modes(c, i))?;
        convert::modes(py, &r)
    }
}

#[pymodule]
fn _mbdc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<SweepRun>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(loads, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

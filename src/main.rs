//! The `mbdc` command line: arguments → library call → diagnostics → exit code.
//!
//! Exit codes: 0 success, 1 errors in a model or a failed run, 2 wrong usage.

mod cli;

use clap::{Parser, ValueEnum};
use cli::{parse_sets, Cli, Command, EqsFormat, FmuBackend, MessageFormat, SlurmArgs};
use mbdc::analysis::{registry, Command as AnalysisCommand, Compiled, Outcome, RunOptions};
use mbdc::backend::Backend;
use mbdc::diag::render;
use mbdc::driver;
use std::process::ExitCode;
use std::sync::OnceLock;

/// `--message-format`, set once before the command runs.
static FORMAT: OnceLock<render::Format> = OnceLock::new();

fn format() -> render::Format {
    FORMAT.get().copied().unwrap_or_default()
}

fn json() -> bool {
    format() == render::Format::Json
}

/// Prints diagnostics in the form `--message-format` chose.
fn emit(sources: &mbdc::SourceMap, diags: &[mbdc::Diagnostic]) {
    render::emit(sources, diags, format());
}

/// Prints a line of a run's summary: on stderr, or on stdout with `--message-format json`,
/// whose stderr holds nothing but JSON lines.
fn say(line: &str) {
    if json() {
        println!("{line}");
    } else {
        eprintln!("{line}");
    }
}

/// Prints a file's diagnostics, and how many errors were found beyond those kept.
fn emit_all(sources: &mbdc::SourceMap, diags: &mbdc::Diagnostics) {
    emit(sources, &diags.list);
    if diags.dropped_errors > 0 && !json() {
        eprintln!(
            "note: {} more error(s) not shown: mbdc prints the first {} errors of a file",
            diags.dropped_errors,
            mbdc::diag::MAX_ERRORS
        );
    }
}

fn usage_error(msg: &str) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(2)
}

/// Prints what a finished run reports: its warnings (unless `quiet`), why it stopped early,
/// and (unless `quiet`, or when it stopped) its table and summary; false when it stopped.
fn report_outcome(sources: &mbdc::SourceMap, o: &dyn Outcome, quiet: bool) -> bool {
    if !quiet && !o.warnings().is_empty() {
        emit(sources, o.warnings());
    }
    if let Some(d) = o.error() {
        emit(sources, std::slice::from_ref(d));
    }
    if !quiet || o.error().is_some() {
        print!("{}", o.table());
        for line in o.summary() {
            say(&line);
        }
    }
    o.error().is_none()
}

/// Runs analyses of a compiled file through their kinds; false if any failed.
fn run_analyses(c: &Compiled, selected: &[usize], opts: &RunOptions, quiet: bool, timings: bool) -> bool {
    if timings {
        eprintln!("{}: timings: {}", c.file_name(), c.timings.line());
    }
    let mut ok = true;
    for &a in selected {
        let kind = registry::of(&c.program.analyses[a].kind);
        match kind.run(c, a, opts) {
            Ok(o) => {
                ok &= report_outcome(&c.sources, o.as_ref(), quiet);
                if timings {
                    eprintln!("{}: timings: {}", c.program.analyses[a].name, o.timings().line());
                }
            }
            Err(d) => {
                emit(&c.sources, &d.list);
                ok = false;
            }
        }
    }
    ok
}

/// The analyses a subcommand runs: those whose kind it runs, or the one named by
/// `--analysis`; a usage error for a name that is not one of them.
fn select(c: &Compiled, command: AnalysisCommand, name: Option<&str>, file: &std::path::Path) -> Result<Vec<usize>, ExitCode> {
    let analyses = &c.program.analyses;
    let runs: Vec<usize> = (0..analyses.len()).filter(|&i| registry::of(&analyses[i].kind).commands().contains(&command)).collect();
    let Some(name) = name else { return Ok(runs) };
    if let Some(&i) = runs.iter().find(|&&i| analyses[i].name == name) {
        return Ok(vec![i]);
    }
    let names: Vec<&str> = runs.iter().map(|&i| analyses[i].name.as_str()).collect();
    let hint = mbdc::diag::did_you_mean(name, names.iter().copied()).map(|n| format!(" (did you mean `{n}`?)")).unwrap_or_default();
    let what = match command {
        AnalysisCommand::Sim => "analysis",
        AnalysisCommand::Modes => "modes analysis",
        AnalysisCommand::Linearize => "linearize, campbell or floquet analysis",
        AnalysisCommand::Sweep => "sweep",
    };
    Err(usage_error(&format!("no {what} `{name}` in {}{hint}; {what} names: {}", file.display(), names.join(", "))))
}

/// Loads and builds a file for the analyses a subcommand runs (all of `mbdc sim` without
/// `--analysis`: every model is built, as `mbdc check` builds them; otherwise only what the
/// selected analyses need), printing its diagnostics (warnings unless `quiet`); `Err` with the
/// exit code when it has errors.
fn compile(
    file: &std::path::Path,
    sets: &[(String, String)],
    command: AnalysisCommand,
    analysis: Option<&str>,
    quiet: bool,
) -> Result<Compiled, ExitCode> {
    let built = driver::load_for(file, sets, analysis).and_then(|s| {
        let named = analysis.filter(|n| s.program.analyses.iter().any(|a| a.name == *n));
        // Building a large model's equations takes seconds (the NREL 5-MW turbine with its
        // aerodynamics and linear Jacobian tapes: about 10 s): a spinner on a terminal.
        let mut bar = mbdc::analysis::progress::Steps::spinner(!quiet && !json(), &format!("{}: building the equations", file.display()));
        let built = if command == AnalysisCommand::Sim && named.is_none() {
            Compiled::build(s)
        } else {
            Compiled::build_selected(s, &|a| registry::of(&a.kind).commands().contains(&command) && named.is_none_or(|n| a.name == n))
        };
        bar.finish();
        built
    });
    match built {
        Ok(c) => {
            if !c.diags.is_empty() && !quiet {
                emit_all(&c.sources, &c.diags);
            }
            Ok(c)
        }
        Err(f) => {
            emit_all(&f.sources, &f.diags);
            Err(ExitCode::from(1))
        }
    }
}

/// The `--set` values read, the file compiled for `command` and its analyses selected: what
/// `mbdc sim` and `mbdc sweep` run; none is E0504, with `empty` = (what is missing, a hint).
fn compile_runs(
    file: &std::path::Path,
    sets: &[String],
    command: AnalysisCommand,
    analysis: Option<&str>,
    quiet: bool,
    empty: (&str, &str),
) -> Result<(Compiled, Vec<usize>), ExitCode> {
    let sets = parse_sets(sets).map_err(|e| usage_error(&e))?;
    let c = compile(file, &sets, command, analysis, quiet)?;
    let selected = select(&c, command, analysis, file)?;
    if selected.is_empty() {
        // A file of rotor performance analyses only: they run with their own command.
        let performance;
        let hint = if c.program.performances.is_empty() {
            empty.1
        } else {
            performance = format!("its `performance` analyses run with `mbdc performance {}`", file.display());
            &performance
        };
        return Err(nothing_to_run(&c.sources, format!("`{}` has no {} to run", file.display(), empty.0), hint));
    }
    Ok((c, selected))
}

/// `mbdc performance FILE`: the file's performance analyses (or the one `--analysis` names).
fn performance(file: &std::path::Path, name: Option<&str>, output: &std::path::Path, quiet: bool, timings: bool) -> ExitCode {
    let s = match driver::load(file, &[]) {
        Ok(s) => s,
        Err(f) => {
            emit_all(&f.sources, &f.diags);
            return ExitCode::from(1);
        }
    };
    if !s.diags.is_empty() && !quiet {
        emit_all(&s.sources, &s.diags);
    }
    let names: Vec<&str> = s.program.performances.iter().map(|p| p.name.as_str()).collect();
    let selected: Vec<usize> = match name {
        None => (0..names.len()).collect(),
        Some(n) => match names.iter().position(|x| *x == n) {
            Some(i) => vec![i],
            None => {
                let hint =
                    mbdc::diag::did_you_mean(n, names.iter().copied()).map(|m| format!(" (did you mean `{m}`?)")).unwrap_or_default();
                return usage_error(&format!(
                    "no performance analysis `{n}` in {}{hint}; performance analyses: {}",
                    file.display(),
                    names.join(", ")
                ));
            }
        },
    };
    if selected.is_empty() {
        let hint = "add e.g. `performance curve on ROTOR { wind = [4, 8, 12] m/s, rotor_speed = 12 rpm }` to the file";
        return nothing_to_run(&s.sources, format!("`{}` has no performance analysis to run", file.display()), hint);
    }
    let mut ok = true;
    for i in selected {
        match mbdc::analysis::performance::run(&s.program, i, output) {
            Ok(o) => {
                ok &= report_outcome(&s.sources, o.as_ref(), quiet);
                if timings {
                    eprintln!("{}: timings: {}", s.program.performances[i].name, o.timings().line());
                }
            }
            Err(d) => {
                emit(&s.sources, &d.list);
                ok = false;
            }
        }
    }
    exit(ok)
}

/// E0504 for a file without anything the command can run.
fn nothing_to_run(sources: &mbdc::SourceMap, message: String, hint: &str) -> ExitCode {
    let d = mbdc::Diagnostic::error(mbdc::Code::NothingToRun, message).hint(hint.to_string());
    emit(sources, &[d]);
    ExitCode::from(1)
}

/// Whether a file is a NASTRAN bulk-data deck, by its extension.
fn is_deck(file: &std::path::Path) -> bool {
    let ext = file.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    ["bdf", "dat", "nas", "blk", "bulk"].contains(&ext.as_str())
}

/// `mbdc modes DECK.bdf --units …`: the modes of a bulk-data deck.
fn deck_modes(
    file: &std::path::Path,
    units: Option<&str>,
    count: usize,
    spc: Option<u32>,
    output: &std::path::Path,
    timings: bool,
) -> ExitCode {
    let no_file = mbdc::SourceMap::new();
    let Some(units) = units else {
        let d = mbdc::Diagnostic::error(
            mbdc::Code::BadArguments,
            format!("`{}` is a NASTRAN bulk-data deck, and NASTRAN data have no units", file.display()),
        )
        .hint("give its consistent units: `--units m,kg,s` (SI), `--units mm,t,s` (N, MPa)");
        emit(&no_file, &[d]);
        return ExitCode::from(2);
    };
    let units = match mbdc::analysis::modes::parse_units(units) {
        Ok(u) => u,
        Err(e) => {
            emit(&no_file, &[mbdc::Diagnostic::error(mbdc::Code::BadArguments, e)]);
            return ExitCode::from(2);
        }
    };
    let start = std::time::Instant::now();
    let (sources, result) = mbdc::analysis::modes::deck(file, &units, count, spc);
    let (r, warnings) = match result {
        Ok(x) => x,
        Err(errors) => {
            emit(&sources, &errors);
            return ExitCode::from(1);
        }
    };
    emit(&sources, &warnings);
    let solve = start.elapsed();
    match mbdc::analysis::modes::write(r, output) {
        Ok(o) => {
            let ok = report_outcome(&sources, &o, false);
            if timings {
                eprintln!("{}: timings: read, reduce {:.1} ms; {}", o.report.analysis, 1e3 * solve.as_secs_f64(), o.timings().line());
            }
            exit(ok)
        }
        Err(e) => {
            emit(&sources, &[write_failed(output, &e)]);
            ExitCode::from(1)
        }
    }
}

/// `mbdc modes` on a file without a `modes` analysis: every flexible body's own mode set.
fn every_body_modes(c: &Compiled, output: &std::path::Path, file: &std::path::Path, timings: bool) -> ExitCode {
    let reports = mbdc::analysis::modes::every_body(&c.program);
    if reports.is_empty() {
        return nothing_to_run(
            &c.sources,
            format!("`{}` has no flexible body", file.display()),
            "declare `body NAME: flexible { mesh = …, modes = … }`",
        );
    }
    let mut ok = true;
    for (_, r) in reports {
        let r = match r {
            Ok(r) => r,
            Err(e) => {
                emit(&c.sources, &[mbdc::Diagnostic::error(mbdc::Code::BadMesh, e)]);
                ok = false;
                continue;
            }
        };
        match mbdc::analysis::modes::write(r, output) {
            Ok(o) => {
                ok &= report_outcome(&c.sources, &o, false);
                if timings {
                    eprintln!("{}: timings: {}", o.report.analysis, o.timings().line());
                }
            }
            Err(e) => {
                emit(&c.sources, &[write_failed(output, &e)]);
                ok = false;
            }
        }
    }
    exit(ok)
}

/// E0701 for results that cannot be written.
fn write_failed(output: &std::path::Path, e: &dyn std::fmt::Display) -> mbdc::Diagnostic {
    mbdc::Diagnostic::error(mbdc::Code::OutputWriteFailed, format!("cannot write results to `{}`: {e}", output.display()))
}

fn exit(ok: bool) -> ExitCode {
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// The stack of the thread that does the work: the compiler's passes recurse over the syntax
/// tree (bounded by the nesting limit of `syntax::nesting`), and the solvers' deepest calls
/// need far less; 256 MiB is reserved address space, not memory in use.
const STACK_BYTES: usize = 256 << 20;

/// `mbdc --version` (or `-V`) alone, answered before anything else starts: no argument parser
/// built, no worker thread, no allocation. Prints what clap's `version` flag prints.
fn version_only() -> bool {
    let mut args = std::env::args_os().skip(1);
    match (args.next(), args.next()) {
        (Some(a), None) if a == "--version" || a == "-V" => {
            use std::io::Write;
            let _ = std::io::stdout().lock().write_all(concat!("mbdc ", env!("CARGO_PKG_VERSION"), "\n").as_bytes());
            true
        }
        _ => false,
    }
}

fn main() -> ExitCode {
    if version_only() {
        return ExitCode::SUCCESS;
    }
    // A closed pipe (`mbdc eqs … | head -1`) ends mbdc quietly, as it ends `cat` or `grep`,
    // instead of a failed `print!` panicking.
    #[cfg(unix)]
    // SAFETY: called before any other thread exists; SIG_DFL is a valid disposition for
    // SIGPIPE and no handler of ours is replaced.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
        // Past the file-size limit (`ulimit -f`) a write fails with an error that the result
        // writer reports and cleans up after, instead of the signal killing mbdc mid-file.
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
    std::panic::set_hook(Box::new(|info| {
        eprintln!("internal error in mbdc (a bug, please report it with the model file): {info}");
    }));
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => return clap_error(e),
    };
    let mut limits = mbdc::limits::Limits::DEFAULT;
    for l in &cli.limits {
        let set = match l.split_once('=') {
            Some((n, v)) => limits.set(n, v),
            None => Err("expected NAME=VALUE, e.g. --limit mesh_elements=1000000".to_string()),
        };
        if let Err(e) = set {
            return usage_error(&format!("`--limit {l}`: {e}"));
        }
    }
    mbdc::limits::set(limits);
    let _ = FORMAT.set(match cli.message_format {
        MessageFormat::Human => render::Format::Human,
        MessageFormat::Json => render::Format::Json,
    });
    match std::thread::Builder::new().stack_size(STACK_BYTES).spawn(move || run(cli.command, cli.timings)) {
        // A panic was already reported by the hook; 101 is Rust's exit code for it.
        Ok(worker) => worker.join().unwrap_or(ExitCode::from(101)),
        Err(e) => {
            eprintln!("error: cannot start mbdc's worker thread: {e}");
            ExitCode::from(1)
        }
    }
}

/// Prints a command-line error; for a `--set` value whose unit the shell split off
/// (`--set l=2.5 m`), says to quote it.
fn clap_error(e: clap::Error) -> ExitCode {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let code = e.exit_code();
    let _ = e.print();
    if e.kind() == ErrorKind::UnknownArgument {
        let args: Vec<String> = std::env::args().collect();
        let unknown = match e.get(ContextKind::InvalidArg) {
            Some(ContextValue::String(s)) => Some(s.clone()),
            _ => None,
        };
        if let Some(u) = unknown {
            if let Some(k) = args.iter().position(|a| *a == u).filter(|&k| k >= 2) {
                let prev = &args[k - 1];
                let set_value = (k >= 2 && args[k - 2] == "--set" && prev.contains('=')) || prev.starts_with("--set=");
                if set_value {
                    let value = prev.trim_start_matches("--set=");
                    eprintln!("\nhint: a value with a unit is one shell word: quote it, `--set '{value} {u}'`");
                }
            }
        }
    }
    ExitCode::from(code.clamp(0, 255) as u8)
}

fn run(command: Command, timings: bool) -> ExitCode {
    match command {
        Command::Check { files, verbose } => {
            let mut failed = false;
            for f in &files {
                failed |= !check_one(f, verbose, timings);
            }
            exit(!failed)
        }
        Command::Fmt { files, check } => {
            let mode = if check { mbdc::fmt::Mode::Check } else { mbdc::fmt::Mode::Write };
            exit(mbdc::fmt::run(&files, mode, format()))
        }
        Command::Explain { code } => explain(&code),
        Command::Performance { file, analysis, output, quiet } => performance(&file, analysis.as_deref(), &output, quiet, timings),
        Command::Fmu { file, analysis, output, backend, sets, quiet } => {
            let backend = match backend {
                FmuBackend::Interp => "interp",
                FmuBackend::Cranelift => "cranelift",
            };
            match parse_sets(&sets) {
                Ok(sets) => fmu(&file, &analysis, &output, backend, &sets, quiet),
                Err(e) => usage_error(&e),
            }
        }
        Command::Lsp => match mbdc::lsp::run() {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: mbdc lsp: {e}");
                ExitCode::from(1)
            }
        },
        Command::Sim { file, analysis, output, view: with_view, run: cli::RunFlags { backend, sets, quiet } } => {
            let empty = ("analysis", "add e.g. `simulate run on MODEL { duration = 10 s }` to the file");
            let (c, selected) = match compile_runs(&file, &sets, AnalysisCommand::Sim, analysis.as_deref(), quiet, empty) {
                Ok(run) => run,
                Err(code) => return code,
            };
            // What `--view` shows is known before anything runs: a long run must not end
            // without the page it was asked for.
            let viewed = if with_view {
                match viewed_simulations(&c, &selected, analysis.is_some()) {
                    Ok(v) => v,
                    Err(d) => {
                        emit(&c.sources, &[d]);
                        return ExitCode::from(1);
                    }
                }
            } else {
                Vec::new()
            };
            let opts = RunOptions { backend, output, progress: !quiet && !json(), sweep: Default::default() };
            let ran = run_analyses(&c, &selected, &opts, quiet, timings);
            // The pages come after the results, each from its own run with the poses recorded.
            exit(ran & (!with_view || view(&c, &viewed, true, &opts, quiet)))
        }
        Command::View { file, analysis, output, run: cli::RunFlags { backend, sets, quiet } } => {
            let empty = ("simulation", "add e.g. `simulate run on MODEL { duration = 10 s }` to the file");
            let (c, selected) = match compile_runs(&file, &sets, AnalysisCommand::Sim, analysis.as_deref(), quiet, empty) {
                Ok(run) => run,
                Err(code) => return code,
            };
            let opts = RunOptions { backend, output, progress: !quiet && !json(), sweep: Default::default() };
            exit(view(&c, &selected, analysis.is_some(), &opts, quiet))
        }
        Command::Sweep { file, analysis, output, backend, sets, jobs, shard, collect, slurm, quiet } => {
            let empty = ("sweep", "add e.g. `sweep cases on run { grid = { k = [1, 2] kN/m }, results = { peak = max(x) } }` to the file");
            let request = match slurm_request(&slurm, &file, backend, &sets, quiet) {
                Ok(r) => r,
                Err(code) => return code,
            };
            let (c, selected) = match compile_runs(&file, &sets, AnalysisCommand::Sweep, analysis.as_deref(), quiet, empty) {
                Ok(run) => run,
                Err(code) => return code,
            };
            if let Some(request) = request {
                return sweep_on_slurm(&c, &selected, &output, &request, quiet);
            }
            let sweep = mbdc::analysis::sweep::SweepOptions { jobs, shard, collect };
            let opts = RunOptions { backend, output, progress: !quiet && !json(), sweep };
            exit(run_analyses(&c, &selected, &opts, quiet, timings))
        }
        Command::Modes { file, analysis, output, units, count, spc } => {
            if is_deck(&file) {
                return deck_modes(&file, units.as_deref(), count, spc, &output, timings);
            }
            let c = match compile(&file, &[], AnalysisCommand::Modes, analysis.as_deref(), false) {
                Ok(c) => c,
                Err(code) => return code,
            };
            let selected = match select(&c, AnalysisCommand::Modes, analysis.as_deref(), &file) {
                Ok(s) => s,
                Err(code) => return code,
            };
            if selected.is_empty() {
                return every_body_modes(&c, &output, &file, timings);
            }
            exit(run_analyses(
                &c,
                &selected,
                &RunOptions { backend: Backend::Interp, output, progress: false, sweep: Default::default() },
                false,
                timings,
            ))
        }
        Command::Linearize { file, analysis, output } => {
            let c = match compile(&file, &[], AnalysisCommand::Linearize, analysis.as_deref(), false) {
                Ok(c) => c,
                Err(code) => return code,
            };
            let selected = match select(&c, AnalysisCommand::Linearize, analysis.as_deref(), &file) {
                Ok(s) => s,
                Err(code) => return code,
            };
            if selected.is_empty() {
                return nothing_to_run(
                    &c.sources,
                    format!("`{}` has no linearize analysis to run", file.display()),
                    "add `linearize NAME on MODEL { }` (about the static equilibrium) to the file",
                );
            }
            // Campbell and Floquet runs report their progress (on a terminal only).
            exit(run_analyses(
                &c,
                &selected,
                &RunOptions { backend: Backend::Interp, output, progress: !json(), sweep: Default::default() },
                false,
                timings,
            ))
        }
        Command::Eqs { file, model, format } => eqs(&file, model.as_deref(), format, timings),
    }
}

/// The simulations `mbdc sim --view` draws: the one named (E0504 when it is not a
/// simulation), or every simulation among `selected` (E0504 when there is none).
fn viewed_simulations(c: &Compiled, selected: &[usize], named: bool) -> Result<Vec<usize>, mbdc::Diagnostic> {
    let is_simulation = |a: usize| matches!(c.program.analyses[a].kind, mbdc::sema::hir::AnalysisKind::Simulate(_));
    if named {
        if let Some(d) = selected.iter().find_map(|&a| mbdc::view::not_viewable(c, a)) {
            return Err(d.hint("`--view` draws a `simulate` analysis: name one with `--analysis NAME`, or leave out `--view`"));
        }
        return Ok(selected.to_vec());
    }
    let simulations: Vec<usize> = selected.iter().copied().filter(|&a| is_simulation(a)).collect();
    if simulations.is_empty() {
        return Err(mbdc::Diagnostic::error(mbdc::Code::NothingToRun, format!("`{}` has no simulation to view", c.file_name()))
            .note("`--view` draws the motion of `simulate` analyses; the other analyses have none")
            .hint("add e.g. `simulate run on MODEL { duration = 10 s }` to the file, or leave out `--view`"));
    }
    Ok(simulations)
}

/// `mbdc view`: a page per simulation of `selected` (the one named, which must be one; or
/// every `simulate` analysis among them); false if any failed.
fn view(c: &Compiled, selected: &[usize], named: bool, opts: &RunOptions, quiet: bool) -> bool {
    let simulations: Vec<usize> = selected
        .iter()
        .copied()
        .filter(|&a| named || matches!(c.program.analyses[a].kind, mbdc::sema::hir::AnalysisKind::Simulate(_)))
        .collect();
    if simulations.is_empty() {
        let d = mbdc::Diagnostic::error(mbdc::Code::NothingToRun, format!("`{}` has no simulation to view", c.file_name()))
            .hint("add e.g. `simulate run on MODEL { duration = 10 s }` to the file");
        emit(&c.sources, &[d]);
        return false;
    }
    let mut ok = true;
    for a in simulations {
        match mbdc::view::run(c, a, opts) {
            Ok(o) => {
                if !quiet {
                    emit(&c.sources, &o.warnings);
                }
                if let Some(d) = &o.error {
                    emit(&c.sources, std::slice::from_ref(d));
                    ok = false;
                }
                if !quiet || o.error.is_some() {
                    say(&o.summary());
                }
            }
            Err(d) => {
                emit(&c.sources, &d.list);
                ok = false;
            }
        }
    }
    ok
}

/// What `mbdc sweep --slurm` asks for (None without `--slurm`); a usage error for a value that
/// cannot be written in the job script.
fn slurm_request(
    args: &SlurmArgs,
    file: &std::path::Path,
    backend: Backend,
    sets: &[String],
    quiet: bool,
) -> Result<Option<mbdc::sweep::slurm::Request>, ExitCode> {
    use mbdc::sweep::slurm::{self, Mode, Request};
    if !args.slurm {
        return Ok(None);
    }
    slurm::check(&args.partition, &args.time, &args.account, &args.sbatch).map_err(|e| usage_error(&e))?;
    let mbdc = std::env::current_exe().map_err(|e| usage_error(&format!("cannot find the path of this mbdc for the job script: {e}")))?;
    let backend = backend.to_possible_value().map(|v| v.get_name().to_string()).unwrap_or_default();
    let mode = match (args.emit_script, args.wait) {
        (true, _) => Mode::EmitScript,
        (false, true) => Mode::Wait,
        (false, false) => Mode::Submit,
    };
    Ok(Some(Request {
        mode,
        tasks: args.tasks,
        partition: args.partition.clone(),
        time: args.time.clone(),
        account: args.account.clone(),
        cpus_per_task: args.cpus_per_task,
        sbatch: args.sbatch.clone(),
        file: file.to_path_buf(),
        mbdc,
        args: slurm::task_args(&backend, sets),
        progress: !quiet && !json(),
    }))
}

/// `mbdc sweep --slurm`: each selected sweep's job array written, submitted, or waited for and
/// collected.
fn sweep_on_slurm(
    c: &Compiled,
    selected: &[usize],
    output: &std::path::Path,
    request: &mbdc::sweep::slurm::Request,
    quiet: bool,
) -> ExitCode {
    let mut ok = true;
    for &a in selected {
        match mbdc::analysis::sweep::slurm(c, a, output, request) {
            Ok(o) => ok &= report_outcome(&c.sources, &o, quiet),
            Err(d) => {
                emit(&c.sources, &d.list);
                ok = false;
            }
        }
    }
    exit(ok)
}

/// `mbdc check` of one file; false when it has errors.
/// `mbdc fmu`: the file compiled for the analysis, checked exportable, written with the
/// binary found beside `mbdc`.
fn fmu(
    file: &std::path::Path,
    analysis: &str,
    output: &std::path::Path,
    backend: &str,
    sets: &[(String, String)],
    quiet: bool,
) -> ExitCode {
    let built = driver::load_for(file, sets, Some(analysis)).and_then(|s| Compiled::build_selected(s, &|a| a.name == analysis));
    let c = match built {
        Ok(c) => c,
        Err(f) => {
            emit_all(&f.sources, &f.diags);
            return ExitCode::from(1);
        }
    };
    if !quiet && !c.diags.is_empty() {
        emit_all(&c.sources, &c.diags);
    }
    let i = match mbdc::fmu::find_analysis(&c, analysis) {
        Ok(i) => i,
        Err(d) => {
            emit(&c.sources, &[d]);
            return ExitCode::from(1);
        }
    };
    // What cannot be exported is said before a missing binary is.
    if let Some(d) = mbdc::fmu::exportable(&c, i) {
        emit(&c.sources, &[d]);
        return ExitCode::from(1);
    }
    let written = mbdc::fmu::binary_path()
        .map_err(|d| {
            let mut ds = mbdc::Diagnostics::new();
            ds.push(d);
            ds
        })
        .and_then(|binary| mbdc::fmu::write(&c, i, sets, backend, &binary, output));
    match written {
        Ok(vars) => {
            if !quiet {
                let count = |f: fn(&mbdc::fmu::variables::Role) -> bool| vars.iter().filter(|v| f(&v.role)).count();
                use mbdc::fmu::variables::Role;
                say(&format!(
                    "{analysis}: FMI 3.0 co-simulation FMU ({} parameters, {} inputs, {} outputs, {backend} backend) -> {}",
                    count(|r| matches!(r, Role::Parameter(_))),
                    count(|r| matches!(r, Role::Input(_))),
                    count(|r| matches!(r, Role::Output(_))),
                    output.display()
                ));
            }
            ExitCode::SUCCESS
        }
        Err(d) => {
            emit_all(&c.sources, &d);
            ExitCode::from(1)
        }
    }
}

fn check_one(f: &std::path::Path, verbose: bool, timings: bool) -> bool {
    let checked = driver::check_file(f);
    if timings {
        eprintln!("{}: timings: {}", f.display(), checked.timings.line());
    }
    emit_all(&checked.sources, &checked.diags);
    if checked.diags.has_errors() {
        if !json() {
            eprintln!("{}: {} error(s), {} warning(s)", f.display(), checked.diags.error_count(), checked.diags.warning_count());
        }
        return false;
    }
    if !json() {
        if verbose {
            for r in &checked.models {
                eprintln!(
                    "model {} ({:?}): {} bodies, {} joints, {} degrees of freedom (Grübler count {}), {} coordinates, {} operations per evaluation",
                    r.name, r.space, r.bodies, r.joints, r.dof, r.gruebler, r.coordinates, r.operations
                );
            }
        }
        eprintln!("{}: ok ({} warning(s))", f.display(), checked.diags.warning_count());
    }
    true
}

/// `mbdc eqs`: the emitted Rust or the equation dump of one model.
fn eqs(file: &std::path::Path, model: Option<&str>, format: EqsFormat, timings: bool) -> ExitCode {
    let s = match driver::load(file, &[]) {
        Ok(s) => s,
        Err(f) => {
            emit_all(&f.sources, &f.diags);
            return ExitCode::from(1);
        }
    };
    let program = &s.program;
    let index = match model {
        Some(n) => match program.model_index(n) {
            Some(i) => i,
            None => {
                let names: Vec<&str> = program.models.iter().map(|m| m.name.as_str()).collect();
                return usage_error(&format!("no model `{n}` in {}; models: {}", file.display(), names.join(", ")));
            }
        },
        None if program.models.is_empty() => {
            return nothing_to_run(&s.sources, format!("`{}` declares no model", file.display()), "declare `model NAME { … }` in the file");
        }
        None => 0,
    };
    let clock = std::time::Instant::now();
    let built = driver::build(program, index, driver::Needs::EQUATIONS);
    let build = mbdc::timings::since(clock);
    match built {
        Ok(b) => {
            let clock = std::time::Instant::now();
            print!("{}", driver::equations_text(&b, format == EqsFormat::Rust));
            if timings {
                let t = mbdc::timings::Timings { build, write: mbdc::timings::since(clock), ..s.timings };
                eprintln!("{}: timings: {}", file.display(), t.line());
            }
            ExitCode::SUCCESS
        }
        Err(d) => {
            let mut diags = s.diags;
            diags.extend(d);
            emit_all(&s.sources, &diags);
            ExitCode::from(1)
        }
    }
}

/// `mbdc explain CODE`: the code's section of the diagnostics reference; exit code 2 for a
/// code that does not exist.
fn explain(code: &str) -> ExitCode {
    match mbdc::diag::explain::explain(code) {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => usage_error(&e),
    }
}

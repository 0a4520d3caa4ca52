//! The command line's arguments (clap): the commands, their flags and their parsers. A module
//! of the `mbdc` binary (`main.rs`), not of the library.

use clap::{Parser, Subcommand, ValueEnum};
use mbdc::backend::Backend;
use std::path::PathBuf;

#[derive(Parser)]
#[command(name = "mbdc", version, about = "Compiler and solver for multibody models written in the .mbd language")]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
    /// Raise a size limit of the compiler: `--limit mesh_elements=1000000` (limits: loop_expansion,
    /// mesh_elements, evaluation_steps, call_depth, source_bytes).
    #[arg(long = "limit", value_name = "NAME=VALUE", global = true)]
    pub(crate) limits: Vec<String>,
    /// Print the time spent in each stage (parse, check, build, compile, solve, write) on
    /// stderr; simulations also record it in their JSON summary.
    #[arg(long, global = true)]
    pub(crate) timings: bool,
    /// `json`: diagnostics as one JSON object per line on stderr (code, severity, message,
    /// file, line, column, span, labels, notes, hints), for every command.
    #[arg(long, value_enum, default_value = "human", global = true)]
    pub(crate) message_format: MessageFormat,
}

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
pub(crate) enum MessageFormat {
    Human,
    Json,
}

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
pub(crate) enum EqsFormat {
    /// The emitted Rust source.
    Rust,
    /// The equations as text: M, Q, q̇ and outputs.
    Dump,
}

/// The back ends an FMU can carry (rustc would need a toolchain on the importer's machine).
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
pub(crate) enum FmuBackend {
    Interp,
    Cranelift,
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Check model files and report every problem found.
    Check {
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Also print each model's size and degrees of freedom (Grübler count).
        #[arg(short, long)]
        verbose: bool,
    },
    /// Run the simulations of a model file and write DIR/NAME.csv and DIR/NAME.json.
    Sim {
        file: PathBuf,
        /// Run only this analysis (default: every analysis in the file).
        #[arg(long)]
        analysis: Option<String>,
        /// Directory for results.
        #[arg(short, long, default_value = "out")]
        output: PathBuf,
        /// Also write DIR/NAME_view.html beside each simulation's results: the 3-D view that
        /// `mbdc view` writes (docs/viewer.md).
        #[arg(long)]
        view: bool,
        #[command(flatten)]
        run: RunFlags,
    },
    /// Run a `simulate` analysis with the bodies' poses recorded and write DIR/NAME_view.html,
    /// a self-contained page that animates the model in 3-D (docs/viewer.md).
    View {
        file: PathBuf,
        /// View only this analysis (default: every `simulate` analysis in the file).
        #[arg(long)]
        analysis: Option<String>,
        /// Directory for the page.
        #[arg(short, long, default_value = "out")]
        output: PathBuf,
        #[command(flatten)]
        run: RunFlags,
    },
    /// Run the load-case sweeps of a model file: one compiled model for every case, the cases
    /// in parallel, each case's row streamed to DIR/NAME.csv (a rerun continues the table),
    /// then DIR/NAME_envelope.csv and DIR/NAME.arrow.
    Sweep {
        file: PathBuf,
        /// Run only this sweep (default: every sweep in the file).
        #[arg(long)]
        analysis: Option<String>,
        /// Directory for results.
        #[arg(short, long, default_value = "out")]
        output: PathBuf,
        /// What evaluates the equations (see `mbdc sim --help`); compiled once for all cases.
        #[arg(long, value_enum, default_value = "cranelift")]
        backend: Backend,
        /// Override a parameter of every case: `--set 'theta0=150 deg'`.
        #[arg(long = "set", value_name = "NAME=VALUE")]
        sets: Vec<String>,
        /// Threads running cases (default: every core).
        #[arg(long, short = 'j')]
        jobs: Option<usize>,
        /// Run only slice I of N of the cases (1 ≤ I ≤ N) into DIR/NAME.shard-I-of-N.csv.
        #[arg(long, value_name = "I/N", value_parser = parse_shard, conflicts_with = "collect")]
        shard: Option<(usize, usize)>,
        /// Run nothing: merge the shards' tables in DIR into DIR/NAME.csv (the table of a run
        /// on one machine), with its envelope and Arrow copy.
        #[arg(long)]
        collect: bool,
        #[command(flatten)]
        slurm: SlurmArgs,
        /// Print nothing but errors.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Natural frequencies and mode shapes of the flexible bodies: runs the file's `modes`
    /// analyses (or, without any, each flexible body's own mode set), prints the table and
    /// writes DIR/NAME.json and DIR/NAME_shapes.csv. Given a NASTRAN bulk-data deck (.bdf,
    /// .dat, .nas, .blk, .bulk) with `--units`, the modes of the deck held by its SPCs
    /// (free-free without any).
    Modes {
        file: PathBuf,
        /// Run only this analysis.
        #[arg(long)]
        analysis: Option<String>,
        /// Directory for results.
        #[arg(short, long, default_value = "out")]
        output: PathBuf,
        /// A deck's consistent units of length, mass and time: `m,kg,s` or `mm,t,s`
        #[arg(long, value_name = "LENGTH,MASS,TIME")]
        units: Option<String>,
        /// Number of modes of a deck (rigid-body modes of a free-free deck not counted).
        #[arg(long, default_value_t = 10)]
        count: usize,
        /// The SPC set of a deck that has several.
        #[arg(long)]
        spc: Option<u32>,
    },
    /// Linear models about operating points: runs the file's `linearize` analyses (eigenvalue
    /// table; DIR/NAME.json, DIR/NAME_A.csv, DIR/NAME.m) and `campbell` analyses (frequency
    /// table; DIR/NAME.csv, DIR/NAME.json, DIR/NAME.svg, DIR/NAME.png).
    Linearize {
        file: PathBuf,
        /// Run only this analysis.
        #[arg(long)]
        analysis: Option<String>,
        /// Directory for results.
        #[arg(short, long, default_value = "out")]
        output: PathBuf,
    },
    /// Run the steady rotor performance analyses of a file (`performance NAME on ROTOR { … }`:
    /// blade-element momentum at each operating point) and write DIR/NAME.csv, DIR/NAME.json
    /// and, with `stations = true`, DIR/NAME_stations.csv.
    Performance {
        file: PathBuf,
        /// Run only this analysis.
        #[arg(long)]
        analysis: Option<String>,
        /// Directory for results.
        #[arg(short, long, default_value = "out")]
        output: PathBuf,
        /// Print nothing but errors.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Format .mbd files in place (directories: every .mbd file under them). With `--check`,
    /// change nothing and report each file that is not formatted (exit code 1), for CI.
    Fmt {
        #[arg(required = true, value_name = "FILE_OR_DIR")]
        files: Vec<PathBuf>,
        /// Report files that are not formatted (E0704) instead of rewriting them.
        #[arg(long)]
        check: bool,
    },
    /// Build an FMI 3.0 co-simulation FMU of a `simulate` analysis (docs/fmi.md): its model,
    /// parameters, inputs and recorded outputs, integrated with its integrator.
    Fmu {
        file: PathBuf,
        /// The `simulate` analysis the FMU runs.
        #[arg(long)]
        analysis: String,
        /// The FMU file to write.
        #[arg(short, long)]
        output: PathBuf,
        /// What evaluates the equations inside the FMU: `cranelift` compiles in process at
        /// instantiation, `interp` starts at once (no Rust toolchain is needed for either).
        #[arg(long, value_enum, default_value = "cranelift")]
        backend: FmuBackend,
        /// Override a parameter: `--set 'theta0=150 deg'` (the FMU's start value).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        sets: Vec<String>,
        /// Print nothing but errors.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Run the language server on standard input and output (for editors: diagnostics as you
    /// type, hover, go to definition, completion, document symbols; see docs/editors.md).
    Lsp,
    /// Print the explanation of a diagnostic code: `mbdc explain E0301`.
    Explain {
        /// A code such as `E0301` or `W0402`.
        code: String,
    },
    /// Print the generated equations of a model.
    Eqs {
        file: PathBuf,
        /// Model to print (default: the only or first model).
        #[arg(long)]
        model: Option<String>,
        #[arg(long, value_enum, default_value = "rust")]
        format: EqsFormat,
    },
}

/// `mbdc sweep --slurm …`: the sweep as a Slurm job array.
#[derive(clap::Args)]
pub(crate) struct SlurmArgs {
    /// Run the sweep on a Slurm cluster: write DIR/NAME.slurm, a job array whose tasks each run
    /// one shard of the cases with this mbdc, and submit it with `sbatch`; merge the shards
    /// with `--collect` once every task has finished (or give `--wait`).
    #[arg(long, conflicts_with_all = ["shard", "collect", "jobs"])]
    pub(crate) slurm: bool,
    /// Array tasks, each running one shard (default: one per case, at most 100; never more
    /// than the cases).
    #[arg(long, requires = "slurm", value_name = "N", value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub(crate) tasks: Option<usize>,
    /// The Slurm partition (`#SBATCH --partition`).
    #[arg(long, requires = "slurm")]
    pub(crate) partition: Option<String>,
    /// The time limit of each task, in Slurm's form (`30`, `1:00:00`, `1-12`).
    #[arg(long, requires = "slurm")]
    pub(crate) time: Option<String>,
    /// The account charged (`#SBATCH --account`).
    #[arg(long, requires = "slurm")]
    pub(crate) account: Option<String>,
    /// CPUs of each task (default 1): each task's mbdc runs that many threads.
    #[arg(long, requires = "slurm", value_name = "N", value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub(crate) cpus_per_task: Option<usize>,
    /// A further option of sbatch, written as an `#SBATCH` line: `--sbatch=--mem=2G` (repeatable).
    #[arg(long = "sbatch", value_name = "ARG", requires = "slurm", allow_hyphen_values = true)]
    pub(crate) sbatch: Vec<String>,
    /// Write DIR/NAME.slurm without submitting it (for a site's own submission tools).
    #[arg(long, requires = "slurm", conflicts_with = "wait")]
    pub(crate) emit_script: bool,
    /// Submit with `sbatch --wait`, which returns once every task has ended, then merge the
    /// shards into DIR/NAME.csv.
    #[arg(long, requires = "slurm")]
    pub(crate) wait: bool,
}

/// `--shard I/N`.
pub(crate) fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("`{s}`: expected I/N with 1 ≤ I ≤ N, e.g. --shard 3/8");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if i == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

pub(crate) fn parse_sets(sets: &[String]) -> Result<Vec<(String, String)>, String> {
    sets.iter()
        .map(|s| match s.split_once('=') {
            Some((n, v)) if !n.trim().is_empty() => Ok((n.trim().to_string(), v.to_string())),
            _ => Err(format!("`--set {s}`: expected NAME=VALUE, e.g. --set 'theta0=150 deg'")),
        })
        .collect()
}

/// The flags of the commands that run simulations (`sim`, `view`).
#[derive(clap::Args)]
pub(crate) struct RunFlags {
    /// What evaluates the equations: `interp` starts at once and suits short runs;
    /// `cranelift` compiles in-process in milliseconds (about a second for the largest
    /// models) and runs several times faster, with no toolchain; `rustc` (alias `jit`)
    /// needs a Rust toolchain and the longest first compile (cached afterwards) for the
    /// fastest code. All three give identical results.
    #[arg(long, value_enum, default_value = "interp")]
    pub(crate) backend: Backend,
    /// Override a parameter: `--set 'theta0=150 deg'` (the value is an expression).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub(crate) sets: Vec<String>,
    /// Print nothing but errors.
    #[arg(short, long)]
    pub(crate) quiet: bool,
}

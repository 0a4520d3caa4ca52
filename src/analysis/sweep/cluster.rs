//! A sweep on a cluster: merging the shards' tables into the table of a run on one machine
//! (`--collect`), and the Slurm job array that runs the shards (`--slurm`; the script itself
//! is `sweep::slurm`'s).

use super::{finish_into, layout, plots, row_prefix, shard_name, shard_range, sweep_of, Runner, SweepOptions, SweepOutcome};
use crate::analysis::{cannot_write, one, Compiled, RunOptions};
use crate::diag::{Code, Diagnostic, Diagnostics};
use crate::sema::hir;
use crate::sweep::slurm::{self as cluster, Mode, SubmitError};
use crate::sweep::table::{self, Resume, OK};
use crate::timings::Timings;
use std::path::Path;
/// Merges the shards' tables `DIR/NAME.shard-I-of-N.csv` (every I of one N, each complete and
/// of this sweep) into `DIR/NAME.csv`, the table a run on one machine writes, with its
/// envelope and Arrow copy; E0706 names a missing or unfinished shard.
pub fn collect(c: &Compiled, analysis: usize, dir: &Path) -> Result<SweepOutcome, Diagnostics> {
    let (a, s) = sweep_of(c, analysis)?;
    let runner = Runner::new(
        c,
        s,
        &RunOptions {
            backend: crate::backend::Backend::Interp,
            output: dir.to_path_buf(),
            progress: false,
            sweep: SweepOptions::default(),
        },
    )?;
    let layout = layout(c, a, s, runner.model(c, s)?);
    let shards = |why: String| {
        one(Diagnostic::error(Code::SweepShardsMissing, why)
            .at(a.span, "this sweep")
            .hint(format!("run the missing shards (`mbdc sweep FILE --shard I/N -o {}`), then collect again", dir.display())))
    };
    let prefix = format!("{}.shard-", a.name);
    let mut counts: Vec<usize> = std::fs::read_dir(dir)
        .map_err(|e| cannot_write(a, dir, e))?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter_map(|f| f.strip_prefix(&prefix)?.strip_suffix(".csv")?.split_once("-of-")?.1.parse().ok())
        .collect();
    counts.sort_unstable();
    counts.dedup();
    let n = match counts.as_slice() {
        [n] => *n,
        [] => return Err(shards(format!("`{}` holds no shard of sweep `{}`", dir.display(), a.name))),
        more => return Err(shards(format!("`{}` holds shards of {} different splits of `{}`", dir.display(), more.len(), a.name))),
    };
    let mut text = format!("{}\n", layout.header_line());
    let mut missing = Vec::new();
    for i in 1..=n {
        let path = dir.join(format!("{}.csv", shard_name(&a.name, Some((i, n)))));
        let range = shard_range(s.cases.len(), Some((i, n)));
        if !path.is_file() {
            missing.push(format!("`{}`", path.display()));
            continue;
        }
        let (_, done) = table::open(&path, &layout, |k| row_prefix(s, range.start + k)).map_err(|e| match e {
            Resume::Io(e) => cannot_write(a, dir, e),
            Resume::Mismatch(why) => shards(format!("`{}` is not a shard of this sweep: {why}", path.display())),
        })?;
        if done < range.len() {
            missing.push(format!("`{}` ({done} of {} cases)", path.display(), range.len()));
            continue;
        }
        let body = std::fs::read_to_string(&path).map_err(|e| cannot_write(a, dir, e))?;
        text.push_str(body.split_once('\n').map_or("", |(_, rows)| rows));
    }
    if !missing.is_empty() {
        return Err(shards(format!("shards of `{}` missing or unfinished: {}", a.name, missing.join(", "))));
    }
    let rows = table::parse(&text, &layout);
    let failed = rows.rows.iter().filter(|r| r.last().is_some_and(|st| st != OK)).count();
    let clock = std::time::Instant::now();
    let mut batch = crate::post::files::Batch::new(dir).map_err(|e| cannot_write(a, dir, e))?;
    let table_file = batch.write(&dir.join(format!("{}.csv", a.name)), text.as_bytes()).map_err(|e| cannot_write(a, dir, e))?;
    let mut files = vec![table_file];
    let json = super::summary::json(c, a, s, &rows, &runner.builds(c, s));
    files.extend(finish_into(&mut batch, dir, &a.name, &rows, &plots(c, a, s), &json).map_err(|e| cannot_write(a, dir, e))?);
    batch.commit().map_err(|e| cannot_write(a, dir, e))?;
    let what = format!("{}: {} cases collected from {n} shards, {failed} failed", a.name, rows.rows.len());
    let timings = Timings { write: crate::timings::since(clock), ..Default::default() };
    Ok(SweepOutcome {
        lines: vec![crate::analysis::files_line(what, &files)],
        warnings: Vec::new(),
        timings,
        ran: 0,
        failed,
        skipped: rows.rows.len(),
        files,
    })
}

/// `mbdc sweep --slurm`: writes the sweep's job-array script `DIR/NAME.slurm` (and creates
/// `DIR/slurm/` for the tasks' logs) and, unless only the script is asked for, submits it;
/// with `--wait`, waits for every task and collects the shards into `DIR/NAME.csv`.
pub fn slurm(c: &Compiled, analysis: usize, output: &Path, req: &cluster::Request) -> Result<SweepOutcome, Diagnostics> {
    let (a, s) = sweep_of(c, analysis)?;
    let logs = output.join("slurm");
    std::fs::create_dir_all(&logs).map_err(|e| cannot_write(a, &logs, e))?;
    let given = output;
    let output = std::fs::canonicalize(output).map_err(|e| cannot_write(a, output, e))?;
    let file = std::fs::canonicalize(&req.file).map_err(|e| {
        one(Diagnostic::error(Code::FileNotFound, format!("cannot find `{}` again for the job script: {e}", req.file.display())))
    })?;
    let job = cluster::Job {
        name: a.name.clone(),
        cases: s.cases.len(),
        tasks: cluster::tasks(req.tasks, s.cases.len()),
        mbdc: req.mbdc.clone(),
        file,
        output: output.clone(),
        partition: req.partition.clone(),
        time: req.time.clone(),
        account: req.account.clone(),
        cpus_per_task: req.cpus_per_task.unwrap_or(1),
        sbatch: req.sbatch.clone(),
        args: req.args.clone(),
    };
    let not_written = |why: String| one(Diagnostic::error(Code::OutputWriteFailed, why).at(a.span, "this sweep"));
    let text = cluster::script(&job).map_err(not_written)?;
    let collect_cmd = job.collect_command().map_err(not_written)?;
    let path = job.script_path();
    let mut batch = crate::post::files::Batch::new(&output).map_err(|e| cannot_write(a, &output, e))?;
    batch.write(&path, text.as_bytes()).map_err(|e| cannot_write(a, &output, e))?;
    batch.commit().map_err(|e| cannot_write(a, &output, e))?;
    let split = format!("{} cases in {} tasks", job.cases, job.tasks);
    let logs = format!("{}/{}-JOB_TASK.out", job.log_dir().display(), a.name);
    let outcome = |lines: Vec<String>| SweepOutcome {
        lines,
        warnings: Vec::new(),
        timings: Timings::default(),
        ran: 0,
        failed: 0,
        skipped: 0,
        files: vec![path.clone()],
    };
    let quoted = shlex::try_quote(path.to_str().unwrap_or_default()).map(|q| q.into_owned()).unwrap_or_default();
    if req.mode == Mode::EmitScript {
        return Ok(outcome(vec![
            crate::analysis::files_line(format!("{}: job-array script, {split}", a.name), std::slice::from_ref(&path)),
            format!("    submit it with `sbatch {quoted}`; when every task has finished, merge the shards: {collect_cmd}"),
        ]));
    }
    let clock = std::time::Instant::now();
    // Diagnostics name the script as the user named its directory.
    let shown = given.join(format!("{}.slurm", a.name));
    let id = cluster::submit(&path).map_err(|e| slurm_failed(a, &shown, e))?;
    if req.mode == Mode::Submit {
        return Ok(outcome(vec![
            crate::analysis::files_line(
                format!("{}: job array {id} submitted, {split} (logs {logs})", a.name),
                std::slice::from_ref(&path),
            ),
            format!("    when every task has finished, merge the shards: {collect_cmd}"),
        ]));
    }
    if req.progress {
        eprintln!(
            "{}: job array {id} submitted ({split}, logs {logs}); waiting for every task to end (Ctrl-C stops the waiting, not the job)",
            a.name
        );
    }
    cluster::wait(&id).map_err(|e| slurm_failed(a, &shown, e))?;
    let waited = clock.elapsed().as_secs_f64();
    let mut collected = collect(c, analysis, &output).map_err(|mut ds| {
        ds.push(
            Diagnostic::error(Code::SlurmFailed, format!("job array {id} of sweep `{}` ended without finishing every shard", a.name))
                .at(a.span, "this sweep")
                .note(format!("each task's output is in {}", logs.replace("JOB", &id)))
                .hint("run the same command again: the tasks of finished shards skip their cases, the others continue theirs"),
        );
        ds
    })?;
    collected.lines.insert(0, format!("{}: job array {id} ({split}) ended {waited:.2} s after its submission", a.name));
    Ok(collected)
}

/// E0709 (no `sbatch` or `squeue`) or E0710 (sbatch refused the job, squeue failed), with
/// Slurm's own words.
fn slurm_failed(a: &hir::Analysis, script: &Path, e: SubmitError) -> Diagnostics {
    let script = script.display();
    match e {
        SubmitError::NotFound { program, error } => {
            one(Diagnostic::error(Code::SlurmMissing, format!("cannot run Slurm's `{program}` for sweep `{}`: {error}", a.name))
                .at(a.span, "this sweep")
                .note(format!("the job-array script is written: `{script}`"))
                .note("`--slurm` submits with `sbatch` (and `--wait` asks `squeue`), which must be on PATH, as on a cluster's login nodes")
                .hint("to submit through your site's own tools, write the script only with `--emit-script`"))
        }
        SubmitError::Failed { program, status, stderr } => {
            let what = if program == "sbatch" { "refused the job array" } else { "cannot say whether the job array has ended" };
            let mut d =
                Diagnostic::error(Code::SlurmFailed, format!("{program} {what} of sweep `{}` ({status})", a.name)).at(a.span, "this sweep");
            if !stderr.is_empty() {
                d = d.note(format!("{program} said:\n{stderr}"));
            }
            one(d.note(format!("the job-array script is `{script}`")).hint(if program == "sbatch" {
                "correct what sbatch names (`--partition`, `--time`, `--account`, `--sbatch`) and submit again"
            } else {
                "once the job has ended (`squeue --me`), merge the shards with `--collect`"
            }))
        }
    }
}

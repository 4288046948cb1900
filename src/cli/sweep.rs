//! `repose sweep SCENE --vary KEY=… [--set KEY=VALUE]… [--out DIR] [--jobs N] [--emit FILE]`:
//! runs the Cartesian product of the varied values, each case into `DIR/<case>/` as
//! `repose run` would, in parallel on the local cores with one progress bar; or, with
//! `--emit`, writes one `repose run` command line per unfinished case (for GNU parallel) and
//! a Slurm array script beside it.
//!
//! A case is finished when its folder has `done` (written last by the run): a sweep started
//! again runs only the others. A case that fails is reported with its error (also written to
//! `DIR/<case>/error.txt`) and the others go on.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::CliError;
use super::run::{RunOptions, load_with_overrides, run_loaded};
use crate::engine::SolverKind;
use crate::output::record;
use crate::output::write_atomic;
use crate::study::plan::{self, Vary};

/// What `repose sweep` was asked to do: its command line's arguments (their docs are its
/// `--help`).
#[derive(Clone, Debug, Default, clap::Args)]
pub struct SweepOptions {
    /// The scene file (RON).
    pub scene: PathBuf,
    /// A varied key: KEY=V1,V2,… or KEY=A:B:STEP (repeatable; any --set key).
    #[arg(long, value_name = "KEY=VALUES")]
    pub vary: Vec<String>,
    /// Fix a scene value for every run, as for `run`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Run until this time instead of the scene's end time.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub until: Option<f64>,
    /// The sweep folder (default out/sweep-<scene name>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Runs at once (default: one per core, each with one thread).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Write one `repose run` command line per unfinished run to this file (for GNU
    /// parallel) and a Slurm array script beside it (.sbatch), instead of running.
    #[arg(long, value_name = "FILE")]
    pub emit: Option<PathBuf>,
    /// No progress bar and no summary.
    #[arg(long)]
    pub quiet: bool,
    /// The solver: cpu (the f64 reference, default) or gpu (the RPθ scheme in f32 on
    /// the Vulkan GPU; where it cannot run the scene, a message and the CPU).
    // With the GPU, one run at a time unless --jobs says otherwise (`sweep`).
    #[arg(long, value_name = "cpu|gpu", default_value = "cpu")]
    pub solver: SolverKind,
}

/// One run of a sweep: a scene, its overrides and its folder.
#[derive(Clone, Debug)]
pub struct CaseRun {
    pub name: String,
    pub scene: PathBuf,
    pub set: Vec<String>,
    pub until: Option<f64>,
    pub out: PathBuf,
    pub solver: SolverKind,
}

/// What a sweep did.
#[derive(Clone, Debug, Default)]
pub struct SweepReport {
    pub out: PathBuf,
    pub cases: usize,
    /// Cases already finished before this sweep, not run again.
    pub skipped: usize,
    /// Cases run to their end by this sweep.
    pub ran: Vec<String>,
    /// Cases that failed, with their errors.
    pub failed: Vec<(String, String)>,
}

/// Runs at once and threads per run: `cores` runs of one thread, or fewer runs sharing the
/// cores when there are fewer cases (a 2D run's bands use its threads).
pub fn default_jobs(cases: usize) -> (usize, usize) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = cases.clamp(1, cores);
    (jobs, (cores / jobs).max(1))
}

/// Plans, then runs or emits, a sweep.
pub fn sweep(opts: &SweepOptions) -> Result<SweepReport, CliError> {
    let varies: Vec<Vary> = opts
        .vary
        .iter()
        .map(|v| Vary::parse(v))
        .collect::<Result<_, _>>()
        .map_err(CliError::input)?;
    if varies.is_empty() {
        return Err(CliError::input(
            "repose sweep: expected at least one --vary KEY=V1,V2,… or --vary KEY=A:B:STEP",
        ));
    }
    if opts.jobs == Some(0) {
        return Err(CliError::input(
            "--jobs: expected a number of runs ≥ 1, found 0",
        ));
    }
    // The scene and the fixed overrides must load: a mistake there is every case's.
    load_with_overrides(&opts.scene, &opts.set)?;
    let cases = plan::cases(&opts.set, &varies).map_err(CliError::input)?;
    let sweep = |stem: &str| format!("sweep-{stem}");
    let out = super::out_folder(&opts.out, &opts.scene, sweep, "sweep folder")?;
    write_plan(&out, &varies, &cases)?;
    let runs: Vec<CaseRun> = cases
        .iter()
        .map(|c| CaseRun {
            name: c.name.clone(),
            scene: opts.scene.clone(),
            set: c.set.clone(),
            until: opts.until,
            out: out.join(&c.name),
            solver: opts.solver,
        })
        .collect();
    if let Some(file) = &opts.emit {
        return emit(file, &out, &runs, opts.quiet);
    }
    let (jobs, threads) = match opts.jobs {
        Some(j) => {
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            (j, (cores / j).max(1))
        }
        // Runs on the GPU share it: one at a time, each with the cores for its outputs.
        None if opts.solver == SolverKind::Gpu => default_jobs(1),
        None => default_jobs(runs.len()),
    };
    let mut report = run_cases(&runs, jobs, threads, opts.quiet);
    report.out = out;
    if !opts.quiet {
        println!(
            "{} cases: {} run, {} already finished, {} failed; outputs in {}",
            report.cases,
            report.ran.len(),
            report.skipped,
            report.failed.len(),
            report.out.display()
        );
    }
    Ok(report)
}

/// `DIR/cases.csv`: one row per case, its folder and varied values.
fn write_plan(out: &Path, varies: &[Vary], cases: &[plan::Case]) -> Result<(), CliError> {
    let path = out.join("cases.csv");
    write_atomic(&path, |w| {
        let keys: Vec<&str> = varies.iter().map(|v| v.key.as_str()).collect();
        writeln!(w, "case,{}", keys.join(","))?;
        for c in cases {
            let vals: Vec<&str> = c.varied.iter().map(|(_, v)| v.as_str()).collect();
            writeln!(w, "{},{}", c.name, vals.join(","))?;
        }
        Ok(())
    })
    .map_err(|e| CliError::failure(format!("{}: cannot write: {e}", path.display())))
}

/// The cases run to their end, and those that failed with their errors.
type Outcomes = (Vec<String>, Vec<(String, String)>);

/// Runs the unfinished `runs`, `jobs` at once with `threads` threads each, one progress bar
/// for all. Never stops at a failure.
pub fn run_cases(runs: &[CaseRun], jobs: usize, threads: usize, quiet: bool) -> SweepReport {
    let todo: Vec<&CaseRun> = runs.iter().filter(|r| !record::is_done(&r.out)).collect();
    let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(todo.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs {msg} [{elapsed_precise} < {eta}]",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let next = AtomicUsize::new(0);
    let results: Mutex<Outcomes> = Mutex::default();
    std::thread::scope(|scope| {
        for _ in 0..jobs.min(todo.len()).max(1) {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
                loop {
                    let n = next.fetch_add(1, Ordering::Relaxed);
                    let Some(run) = todo.get(n) else { break };
                    let result = match &pool {
                        Ok(p) => p.install(|| run_one(run)),
                        Err(e) => Err(format!("cannot start a thread pool: {e}")),
                    };
                    let mut r = results.lock().unwrap_or_else(|e| e.into_inner());
                    match result {
                        Ok(()) => r.0.push(run.name.clone()),
                        Err(e) => {
                            let _ = std::fs::create_dir_all(&run.out);
                            let _ =
                                write_atomic(&run.out.join("error.txt"), |w| writeln!(w, "{e}"));
                            let line = format!("{}: failed: {e}", run.name);
                            match &bar {
                                Some(b) => b.println(&line),
                                None if !quiet => eprintln!("{line}"),
                                None => {}
                            }
                            r.1.push((run.name.clone(), e));
                        }
                    }
                    if let Some(b) = &bar {
                        b.set_message(format!("({} failed)", r.1.len()));
                        b.inc(1);
                    }
                }
            });
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let (mut ran, mut failed) = results.into_inner().unwrap_or_else(|e| e.into_inner());
    ran.sort();
    failed.sort();
    SweepReport {
        out: PathBuf::new(),
        cases: runs.len(),
        skipped: runs.len() - todo.len(),
        ran,
        failed,
    }
}

/// One case, as `repose run --quiet`; a panic is a failure like any other.
fn run_one(run: &CaseRun) -> Result<(), String> {
    let _ = std::fs::remove_file(run.out.join("error.txt"));
    std::panic::catch_unwind(|| {
        let loaded = load_with_overrides(&run.scene, &run.set)?;
        run_loaded(
            &loaded,
            &RunOptions {
                scene: run.scene.clone(),
                set: run.set.clone(),
                until: run.until,
                out: Some(run.out.clone()),
                quiet: true,
                solver: run.solver,
                ..Default::default()
            },
        )
        .map(|_| ())
    })
    .map_err(|p| {
        let msg = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "panicked".into());
        format!("panicked: {msg}")
    })?
    .map_err(|e| e.message)
}

/// A word for a POSIX shell: as is when safe, else in single quotes.
pub fn shell_word(s: &str) -> String {
    let safe = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if safe {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// Writes the command lines of the unfinished `runs` to `file` and the Slurm array script
/// `file` with its extension replaced by `.sbatch`.
fn emit(file: &Path, out: &Path, runs: &[CaseRun], quiet: bool) -> Result<SweepReport, CliError> {
    let exe = std::env::current_exe()
        .map(|p| absolute(&p))
        .map_err(|e| CliError::failure(format!("cannot find the repose executable: {e}")))?;
    let todo: Vec<&CaseRun> = runs.iter().filter(|r| !record::is_done(&r.out)).collect();
    let write_err = |p: &Path, e: std::io::Error| {
        CliError::input(format!("{}: cannot write: {e}", p.display()))
    };
    let line = |r: &CaseRun| {
        let mut words = vec![
            "RAYON_NUM_THREADS=1".to_string(),
            shell_word(&exe.display().to_string()),
            "run".into(),
            shell_word(&absolute(&r.scene).display().to_string()),
        ];
        for s in &r.set {
            words.push("--set".into());
            words.push(shell_word(s));
        }
        if let Some(t) = r.until {
            words.push("--until".into());
            words.push(format!("{t}"));
        }
        words.push("--out".into());
        words.push(shell_word(&absolute(&r.out).display().to_string()));
        words.push("--quiet".into());
        if r.solver == SolverKind::Gpu {
            words.push("--solver gpu".into());
        }
        words.join(" ")
    };
    write_atomic(file, |w| {
        for r in &todo {
            writeln!(w, "{}", line(r))?;
        }
        Ok(())
    })
    .map_err(|e| write_err(file, e))?;
    let sbatch = file.with_extension("sbatch");
    let jobs = absolute(file);
    write_atomic(&sbatch, |w| {
        writeln!(w, "#!/bin/bash")?;
        if todo.is_empty() {
            return writeln!(w, "# Every case is finished: nothing to submit.");
        }
        writeln!(
            w,
            "# A Slurm job array: task N runs line N of {}.",
            jobs.display()
        )?;
        writeln!(
            w,
            "# Submit with: sbatch {}",
            shell_word(&absolute(&sbatch).display().to_string())
        )?;
        writeln!(w, "#SBATCH --job-name=repose-sweep")?;
        writeln!(w, "#SBATCH --array=1-{}", todo.len())?;
        writeln!(w, "#SBATCH --ntasks=1")?;
        writeln!(w, "#SBATCH --cpus-per-task=1")?;
        writeln!(
            w,
            "#SBATCH --output={}/slurm-%A_%a.out",
            shell_word(&absolute(out).display().to_string())
        )?;
        writeln!(w, "set -euo pipefail")?;
        writeln!(
            w,
            "line=$(sed -n \"${{SLURM_ARRAY_TASK_ID}}p\" {})",
            shell_word(&jobs.display().to_string())
        )?;
        writeln!(w, "eval \"$line\"")
    })
    .map_err(|e| write_err(&sbatch, e))?;
    if !quiet {
        println!(
            "{} cases, {} already finished: wrote {} command lines to {} (run with `parallel < {}`) and the Slurm array script {}",
            runs.len(),
            runs.len() - todo.len(),
            todo.len(),
            file.display(),
            file.display(),
            sbatch.display()
        );
    }
    Ok(SweepReport {
        out: out.to_path_buf(),
        cases: runs.len(),
        skipped: runs.len() - todo.len(),
        ..Default::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shell_words_quote_what_a_shell_would_expand() {
        assert_eq!(shell_word("delta0=37"), "delta0=37");
        assert_eq!(shell_word("correction=Velocity*"), "'correction=Velocity*'");
        assert_eq!(shell_word("it's"), "'it'\\''s'");
        assert_eq!(shell_word("a b"), "'a b'");
    }
}

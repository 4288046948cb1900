//! `repose reproduce [--quick] [--only TEST] [--out DIR]`: runs the eight tests of the
//! paper's section 5 and the exact solutions as one sweep (`study::paper` says which runs and
//! how each claim is judged), prints the claims table, draws the figures (PNG and SVG) and
//! writes `DIR/report.md`. Runs already finished with the same overrides are not run again.
//! Where the paper shows a 3D picture (Tests 5–8) and a renderer is given (the `gui` build:
//! `ReproduceOptions::views`), it also renders the run's state at its end time in 3D.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::CliError;
use super::sweep::{CaseRun, default_jobs, run_cases};
use crate::output::record::{self, RunRecord};
use crate::output::write_atomic;
use crate::study::claims::{self, Claim, Verdict};
use crate::study::paper::{self, Test};
use crate::study::report;

/// What `repose reproduce` was asked to do: its command line's arguments (their docs are
/// its `--help`) and what only a caller in code sets.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct ReproduceOptions {
    /// Coarser grids that give the same verdicts (for CI).
    #[arg(long)]
    pub quick: bool,
    /// Only this test: 1 to 8, or exact.
    #[arg(long, value_name = "TEST")]
    pub only: Option<String>,
    /// Output folder (default out/reproduce, out/reproduce-quick with --quick).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Runs at once (default: one per core).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// No progress and no table on standard output.
    #[arg(skip)]
    pub quiet: bool,
    /// Renders a 3D view of `scene` with overrides `set` at time `at` into the PNG `out`
    /// (the headless capture of the `gui` build); None: no 3D views.
    #[arg(skip)]
    pub views: Option<ViewRenderer>,
    /// Changes every run's `--set` list before it runs: the claim judge's own tests feed it
    /// deliberately wrong physics this way (`tests/reproduce.rs`); None: the runs as the
    /// paper's tests declare them.
    #[arg(skip)]
    pub alter: Option<fn(&mut Vec<String>)>,
}

/// A headless 3D renderer: (scene, overrides, time, PNG out).
pub type ViewRenderer = fn(&Path, &[String], f64, &Path) -> Result<(), String>;

/// What it measured.
#[derive(Clone, Debug)]
pub struct ReproduceReport {
    pub out: PathBuf,
    pub claims: Vec<Claim>,
    pub wall_s: f64,
    /// Runs that failed, with their errors.
    pub failed: Vec<(String, String)>,
    pub figures: Vec<PathBuf>,
}

/// The scene folder: `scenes/` here, else the one this crate was built from.
fn scenes_dir() -> PathBuf {
    let here = PathBuf::from("scenes");
    if here.join("test1-parabola-45.ron").is_file() {
        here
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes")
    }
}

fn selected(t: &Test, only: &Option<String>) -> bool {
    match only.as_deref() {
        None => true,
        Some(o) => o == t.id || format!("test{o}") == t.id,
    }
}

/// Runs and judges.
pub fn reproduce(opts: &ReproduceOptions) -> Result<ReproduceReport, CliError> {
    let start = Instant::now();
    let tests: Vec<Test> = paper::tests(opts.quick)
        .into_iter()
        .filter(|t| selected(t, &opts.only))
        .collect();
    if tests.is_empty() {
        return Err(CliError::input(format!(
            "--only: expected 1 to 8, test1 to test8 or exact, found '{}'",
            opts.only.as_deref().unwrap_or("")
        )));
    }
    let out = opts.out.clone().unwrap_or_else(|| {
        PathBuf::from(if opts.quick {
            "out/reproduce-quick"
        } else {
            "out/reproduce"
        })
    });
    let scenes = scenes_dir();
    let mut runs = Vec::new();
    for t in &tests {
        let dir = out.join(t.id);
        std::fs::create_dir_all(&dir).map_err(|e| {
            CliError::input(format!("{}: cannot create the folder: {e}", dir.display()))
        })?;
        for (file, text) in &t.texts {
            let path = dir.join(file);
            write_atomic(&path, |w| w.write_all(text.as_bytes()))
                .map_err(|e| CliError::failure(format!("{}: cannot write: {e}", path.display())))?;
        }
        for s in &t.specs {
            let scene = match s.scene.strip_prefix("exact:") {
                Some(file) => dir.join(file),
                None => scenes.join(&s.scene),
            };
            let run_dir = dir.join(&s.name);
            let mut set = s.set.clone();
            if let Some(alter) = opts.alter {
                alter(&mut set);
            }
            // A finished run with other overrides (another resolution) is run again.
            if record::is_done(&run_dir)
                && RunRecord::read(&run_dir).map_or(true, |r| r.set != set || r.t_end != s.until)
            {
                let _ = std::fs::remove_file(run_dir.join(record::DONE));
            }
            runs.push(CaseRun {
                name: format!("{}/{}", t.id, s.name),
                scene,
                set,
                until: Some(s.until),
                out: run_dir,
                solver: Default::default(),
            });
        }
    }
    let (jobs, threads) = match opts.jobs {
        Some(0) => {
            return Err(CliError::input(
                "--jobs: expected a number of runs ≥ 1, found 0",
            ));
        }
        Some(j) => (j, 1),
        None => default_jobs(runs.len()),
    };
    // Big runs first, so that the last ones to finish are short.
    runs.sort_by_key(|r| std::cmp::Reverse(cost(r)));
    let sweep = run_cases(&runs, jobs, threads, opts.quiet);
    let mut claims: Vec<Claim> = Vec::new();
    let mut figures = Vec::new();
    for t in &tests {
        let dir = out.join(t.id);
        claims.extend((t.judge)(&dir));
        let drawn = std::fs::create_dir_all(out.join("figures"))
            .map_err(|e| format!("{}: {e}", out.join("figures").display()))
            .and_then(|_| (t.figures)(&dir, &out));
        match drawn {
            Ok(f) => figures.extend(f),
            Err(e) if !opts.quiet => eprintln!("{}: figures: {e}", t.id),
            Err(_) => {}
        }
    }
    if let Some(render) = opts.views {
        let fig = out.join("figures");
        for t in &tests {
            for s in t.specs.iter().filter(|s| t.views.contains(&s.name)) {
                let png = fig.join(format!("{}-{}-3d.png", t.id, s.name));
                let done = std::fs::create_dir_all(&fig)
                    .map_err(|e| e.to_string())
                    .and_then(|_| render(&scenes.join(&s.scene), &s.set, s.until, &png));
                match done {
                    Ok(()) => figures.push(png),
                    Err(e) if !opts.quiet => eprintln!("{}/{}: 3D view: {e}", t.id, s.name),
                    Err(_) => {}
                }
            }
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    let rep = ReproduceReport {
        out: out.clone(),
        claims,
        wall_s,
        failed: sweep.failed,
        figures,
    };
    let md = report::markdown(
        &rep.claims,
        &rep.figures,
        &out,
        opts.quick,
        wall_s,
        &rep.failed,
    );
    let path = out.join("report.md");
    write_atomic(&path, |w| w.write_all(md.as_bytes()))
        .map_err(|e| CliError::failure(format!("{}: cannot write: {e}", path.display())))?;
    if !opts.quiet {
        println!("{}", claims::table(&rep.claims));
        let n = |v: Verdict| rep.claims.iter().filter(|c| c.verdict == v).count();
        println!(
            "{} claims: {} reproduced, {} not reproduced, {} without data; {} runs ({} run now, {} failed) in {:.0} s; wrote {}",
            rep.claims.len(),
            n(Verdict::Reproduced),
            n(Verdict::NotReproduced),
            n(Verdict::NoData),
            sweep.cases,
            sweep.ran.len(),
            rep.failed.len(),
            wall_s,
            path.display()
        );
        for (c, e) in &rep.failed {
            eprintln!("{c}: failed: {e}");
        }
    }
    Ok(rep)
}

/// A rough cost of a run (cells × simulated time), for the order of the queue.
fn cost(r: &CaseRun) -> u64 {
    let cells = r
        .set
        .iter()
        .find_map(|s| s.strip_prefix("cells="))
        .map(|c| {
            c.split('x')
                .map(|n| n.parse::<u64>().unwrap_or(1000))
                .product::<u64>()
        })
        .unwrap_or(if r.scene.to_string_lossy().contains("test7") {
            288_000
        } else {
            40_000
        });
    (cells as f64 * r.until.unwrap_or(1.0).max(0.01)) as u64
}

/// Relative path of `p` from `base` for links in the report.
pub fn relative(p: &Path, base: &Path) -> String {
    p.strip_prefix(base)
        .map(|r| r.display().to_string())
        .unwrap_or_else(|_| p.display().to_string())
}

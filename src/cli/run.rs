//! `repose run SCENE [--set KEY=VALUE]... [--until T] [--out DIR]`: runs a scene headless and
//! writes `DIR/final.csv`, `DIR/diagnostics.csv` and a snapshot per output time,
//! `peak_thickness.asc` and `peak_speed.asc` (one row in 1D), then its record `run.csv` and, last, the marker
//! `done` (`output::record`).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::CliError;
use crate::output::asc::AscGrid;
use crate::output::peaks::Peaks;
use crate::output::record::{self, RunRecord};
use crate::output::{self, write_atomic};
use crate::scene::{LoadedScene, overrides};
use crate::solver::diagnostics::Diagnostics;

/// What `repose run` was asked to do.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub scene: PathBuf,
    pub set: Vec<String>,
    pub until: Option<f64>,
    pub out: Option<PathBuf>,
    /// No progress bar and no summary.
    pub quiet: bool,
}

/// What a run did.
#[derive(Clone, Debug)]
pub struct RunSummary {
    pub out: PathBuf,
    pub steps: u64,
    pub cells: usize,
    pub wall_s: f64,
    pub cell_updates_per_s: f64,
    pub diagnostics: Vec<Diagnostics>,
    /// When the avalanche stopped: the first time after which the kinetic energy stayed
    /// below [`STOPPED`] × its peak (checked every [`STOP_CHECK_EVERY`] steps and at each
    /// output time); `None` if it did not.
    pub stop_time: Option<f64>,
    /// The peak kinetic energy and its time.
    pub peak: (f64, f64),
    /// Largest speed over the run (checked with the kinetic energy).
    pub max_speed: f64,
}

/// The fraction of its peak kinetic energy below which a run counts as stopped.
pub const STOPPED: f64 = 1e-3;

/// Steps between two checks of the kinetic energy (a check costs a pass over the cells,
/// 6 % of a 2D first-order step when done every step).
pub const STOP_CHECK_EVERY: u64 = 4;

/// Tracks the kinetic energy after every step to find when the flow stops.
#[derive(Clone, Copy, Debug, Default)]
struct StopWatch {
    peak: (f64, f64),
    below_since: Option<f64>,
}

impl StopWatch {
    fn record(&mut self, t: f64, ke: f64) {
        if ke > self.peak.0 {
            self.peak = (ke, t);
        }
        if ke < STOPPED * self.peak.0 {
            self.below_since.get_or_insert(t);
        } else {
            self.below_since = None;
        }
    }
}

/// ∑ ½ volume · speed² over the domain.
fn kinetic_energy(s: &crate::solver::Solver) -> f64 {
    (0..s.grid.cells())
        .map(|k| {
            let v = s.speed(k);
            0.5 * s.volume(k) * v * v
        })
        .sum()
}

/// Loads a scene file and applies `--set` overrides.
pub fn load_with_overrides(path: &Path, set: &[String]) -> Result<LoadedScene, CliError> {
    let mut loaded = LoadedScene::load(path).map_err(|e| CliError::input(e.to_string()))?;
    for a in set {
        overrides::apply(&mut loaded.scene, a).map_err(CliError::input)?;
    }
    if !set.is_empty() {
        loaded
            .validate()
            .map_err(|e| CliError::input(format!("after --set: {e}")))?;
    }
    Ok(loaded)
}

/// Runs a scene as `repose run` does.
pub fn run(opts: &RunOptions) -> Result<RunSummary, CliError> {
    let loaded = load_with_overrides(&opts.scene, &opts.set)?;
    run_loaded(&loaded, opts)
}

/// Runs an already loaded scene.
pub fn run_loaded(loaded: &LoadedScene, opts: &RunOptions) -> Result<RunSummary, CliError> {
    let scene = &loaded.scene;
    let t_end = match opts.until {
        Some(t) if !(t >= 0.0 && t.is_finite()) => {
            return Err(CliError::input(format!(
                "--until: expected a time ≥ 0, found {t}"
            )));
        }
        Some(t) => t,
        None => scene.t_end,
    };
    let out = opts.out.clone().unwrap_or_else(|| {
        let stem = opts
            .scene
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scene");
        PathBuf::from("out").join(stem)
    });
    let mut solver = loaded.build().map_err(|e| CliError::input(e.to_string()))?;
    std::fs::create_dir_all(&out).map_err(|e| {
        CliError::input(format!(
            "{}: cannot create the output folder: {e}",
            out.display()
        ))
    })?;
    // A folder run again is complete only once this run has finished.
    match std::fs::remove_file(out.join(record::DONE)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(CliError::failure(format!(
                "{}: cannot remove the old marker: {e}",
                out.join(record::DONE).display()
            )));
        }
        _ => {}
    }
    let io_err = |what: &Path, e: std::io::Error| {
        CliError::failure(format!("{}: cannot write: {e}", what.display()))
    };

    let bar = (!opts.quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {percent:>3}% t = {msg} [{elapsed_precise} < {eta}]",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });

    let mut diagnostics = vec![Diagnostics::of(&solver, scene.wet_threshold)];
    let mut stops: Vec<f64> = scene
        .outputs
        .iter()
        .copied()
        .filter(|&t| t < t_end)
        .collect();
    stops.push(t_end);
    let start = Instant::now();
    let cells = solver.grid.cells();
    let mut watch = StopWatch::default();
    let mut peaks = Peaks::new(&solver);
    let mut max_speed = solver.max_speed();
    for (n, &stop) in stops.iter().enumerate() {
        while solver.time() < stop {
            solver
                .step(stop - solver.time())
                .map_err(|e| CliError::failure(e.to_string()))?;
            if stop - solver.time() <= 1e-12 * stop.max(1.0) {
                solver.state.t = stop;
            }
            if solver.steps % STOP_CHECK_EVERY == 0 || solver.time() >= stop {
                watch.record(solver.time(), kinetic_energy(&solver));
                max_speed = max_speed.max(solver.max_speed());
                peaks.record(&solver);
            }
            if let Some(b) = &bar {
                b.set_position((1000.0 * solver.time() / t_end.max(f64::MIN_POSITIVE)) as u64);
                b.set_message(format!(
                    "{:.4} s, Δt = {:.2e} s",
                    solver.time(),
                    solver.last_dt
                ));
            }
        }
        let is_last = n + 1 == stops.len();
        if !is_last || scene.outputs.contains(&stop) {
            let path = out.join(format!("snapshot-{stop:.6}.csv"));
            write_atomic(&path, |w| output::write_cells(&solver, w))
                .map_err(|e| io_err(&path, e))?;
        }
        if solver.time() > 0.0 {
            diagnostics.push(Diagnostics::of(&solver, scene.wet_threshold));
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let path = out.join("final.csv");
    write_atomic(&path, |w| output::write_cells(&solver, w)).map_err(|e| io_err(&path, e))?;
    let path = out.join("diagnostics.csv");
    write_atomic(&path, |w| {
        writeln!(w, "{}", Diagnostics::CSV_HEADER)?;
        for d in &diagnostics {
            writeln!(w, "{}", d.csv_row())?;
        }
        Ok(())
    })
    .map_err(|e| io_err(&path, e))?;
    for (name, values) in [
        ("peak_thickness.asc", peaks.thickness),
        ("peak_speed.asc", peaks.speed),
    ] {
        let path = out.join(name);
        AscGrid::of(&solver.grid, values)
            .write(&path)
            .map_err(|e| io_err(&path, e))?;
    }
    let rec = RunRecord {
        scene: opts.scene.display().to_string(),
        set: opts.set.clone(),
        t_end,
        stop_time: watch.below_since.unwrap_or(f64::NAN),
        peak_kinetic_energy: watch.peak.0,
        peak_time: watch.peak.1,
        max_speed,
        outflow: solver.outflow,
        wet_threshold: scene.wet_threshold,
        steps: solver.steps,
        cells,
        wall_s,
    };
    rec.write(&out)
        .map_err(|e| io_err(&out.join(record::RECORD), e))?;
    record::mark_done(&out).map_err(|e| io_err(&out.join(record::DONE), e))?;
    let cups = if wall_s > 0.0 {
        cells as f64 * solver.steps as f64 / wall_s
    } else {
        0.0
    };
    if !opts.quiet {
        let last = diagnostics.last().copied();
        println!("{}: {} to t = {} s", loaded.file, scene.name, solver.time());
        println!(
            "{} steps on {} cells in {:.2} s: {:.3e} cell updates per second (threads: {})",
            solver.steps,
            cells,
            wall_s,
            cups,
            if solver.grid.is_2d() {
                rayon::current_num_threads()
            } else {
                1
            }
        );
        if let Some(d) = last {
            println!(
                "mass {:.6e} (outflow {:.3e}), max speed {:.4} m/s, wet X in [{}, {}], {} moving cells",
                d.mass, solver.outflow, d.max_speed, d.x_min_wet, d.x_max_wet, d.moving_cells
            );
        }
        match watch.below_since {
            Some(t) => println!(
                "at rest from t = {t:.4} s (kinetic energy below {STOPPED:e} of its peak {:.3e} at t = {:.4} s)",
                watch.peak.0, watch.peak.1
            ),
            None if watch.peak.0 > 0.0 => println!(
                "still moving at t = {} s (kinetic energy peak {:.3e} at t = {:.4} s)",
                solver.time(),
                watch.peak.0,
                watch.peak.1
            ),
            None => {}
        }
        println!("wrote {}", out.display());
    }
    Ok(RunSummary {
        stop_time: watch.below_since,
        peak: watch.peak,
        max_speed,
        out,
        steps: solver.steps,
        cells,
        wall_s,
        cell_updates_per_s: cups,
        diagnostics,
    })
}

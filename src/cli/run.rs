//! `repose run SCENE [--set KEY=VALUE]... [--until T] [--out DIR] [--format LIST]
//! [--stop LIST] [--dt-min S]`: runs a scene headless and writes `DIR/final.csv`,
//! `DIR/diagnostics.csv` and a snapshot per output time in each chosen format, the peak
//! grids `peak-thickness.asc`, `peak-speed.asc`, `peak-pressure.asc` and `deposit.asc`
//! (`output::peaks`, one row in 1D; `.tif` too with `--format tif`), then its record
//! `run.csv` and, last, the marker `done` (`output::record`), which `repose sweep` reads.
//!
//! A run that fails (a value no longer finite, a time step below the floor, positivity)
//! stops with the time, the cell and the fields, and writes the last good state it saw as
//! `last-good.csv` (and `.vti` when chosen) beside what it had written, which stays whole.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::CliError;
use crate::engine::{Engine, SolverKind};
use crate::output::checkpoint::{self, Checkpoint};
use crate::output::peaks::{self, Peaks};
use crate::output::record::{self, RunRecord};
use crate::output::{self, vtk, write_atomic};
use crate::scene::{Format, LoadedScene, Stop, overrides};
use crate::solver::diagnostics::Diagnostics;
use crate::solver::{Solver, State};

/// What `repose run` was asked to do.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub scene: PathBuf,
    pub set: Vec<String>,
    pub until: Option<f64>,
    pub out: Option<PathBuf>,
    /// No progress bar and no summary.
    pub quiet: bool,
    /// The formats to write instead of the scene's.
    pub formats: Option<Vec<Format>>,
    /// The stop criteria instead of the scene's (empty: the end time only).
    pub stop: Option<Vec<Stop>>,
    /// The floor of the time step, s, instead of [`DT_FLOOR`] × the end time.
    pub dt_min: Option<f64>,
    /// Called after every step (tests inject faults with it); `false` interrupts the run
    /// there, as a kill would.
    pub on_step: Option<fn(&mut Solver) -> bool>,
    /// Seconds of wall time between checkpoints inside an output interval, instead of
    /// [`CHECKPOINT_EVERY_S`] (0: after every step).
    pub checkpoint_every: Option<f64>,
    /// The solver that steps the run (`--solver`; `engine`).
    pub solver: SolverKind,
}

/// Wall time between the checkpoints a run writes between its output times, s: a run
/// killed between them loses at most this much.
pub const CHECKPOINT_EVERY_S: f64 = 120.0;

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopReason {
    EndTime,
    AtRest,
    KineticEnergy(f64),
}

impl StopReason {
    /// As recorded in the `stop` column of `diagnostics.csv`.
    pub fn label(self) -> &'static str {
        match self {
            StopReason::EndTime => "end_time",
            StopReason::AtRest => "at_rest",
            StopReason::KineticEnergy(_) => "kinetic_energy",
        }
    }

    fn describe(self) -> String {
        match self {
            StopReason::EndTime => "the end time".into(),
            StopReason::AtRest => "every cell at rest".into(),
            StopReason::KineticEnergy(f) => {
                format!("kinetic energy below {f:e} of its peak")
            }
        }
    }
}

/// The default floor of the time step as a fraction of the end time: a run whose CFL time
/// step falls below it would need more than 10¹² steps.
pub const DT_FLOOR: f64 = 1e-12;

/// Steps between two copies of the last good state (taken right after a check found the
/// state finite).
pub const LAST_GOOD_EVERY: u64 = 64;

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
    /// Since when every wet cell is at rest, and since when the front moves slower than
    /// 1 cm/s (`cli::stopwatch`); `None` if not at the end.
    pub stop_time_rest: Option<f64>,
    pub stop_time_front: Option<f64>,
    /// The peak kinetic energy and its time.
    pub peak: (f64, f64),
    /// Why the run ended, and when.
    pub reason: StopReason,
    pub t_final: f64,
    /// Largest speed over the run (of the peak fields, taken with the kinetic energy).
    pub max_speed: f64,
}

pub use super::stopwatch::STOPPED;
use super::stopwatch::StopWatch;

/// Steps between two checks of the stop criteria (a check costs passes over the cells: the
/// kinetic energy, then the stop watch's rest and front; the first alone was 6 % of a 2D
/// first-order step when done every step).
pub const STOP_CHECK_EVERY: u64 = 4;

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

/// The state, J, C and flags of a solver at a time when they were finite.
#[derive(Clone, Debug)]
struct LastGood {
    state: State,
    jacobian: Vec<f64>,
    correction: Vec<f64>,
    moving: Vec<u8>,
}

impl LastGood {
    fn of(s: &Solver) -> Self {
        LastGood {
            state: s.state.clone(),
            jacobian: s.jacobian.clone(),
            correction: s.correction.clone(),
            moving: s.moving.clone(),
        }
    }
    fn take(&mut self, s: &Solver) {
        self.state.clone_from(&s.state);
        self.jacobian.clone_from(&s.jacobian);
        self.correction.clone_from(&s.correction);
        self.moving.clone_from(&s.moving);
    }
    fn restore(self, s: &mut Solver) {
        s.state = self.state;
        s.jacobian = self.jacobian;
        s.correction = self.correction;
        s.moving = self.moving;
    }
}

/// Writes the outputs of one snapshot named `stem` (`snapshot-T`, `final`, `last-good`) in
/// the chosen formats; returns the ParaView files written.
fn write_snapshot(
    s: &Solver,
    out: &Path,
    stem: &str,
    csv: bool,
    vti: bool,
) -> Result<Vec<String>, CliError> {
    let mut written = Vec::new();
    if csv {
        let path = out.join(format!("{stem}.csv"));
        write_atomic(&path, |w| output::write_cells(s, w)).map_err(|e| io_err(&path, e))?;
    }
    if vti {
        let name = format!("{stem}.vti");
        let path = out.join(&name);
        write_atomic(&path, |w| vtk::write_vti(s, w)).map_err(|e| io_err(&path, e))?;
        written.push(name);
        if s.is_general() {
            let name = format!("{stem}.vts");
            let path = out.join(&name);
            write_atomic(&path, |w| vtk::write_vts(s, w)).map_err(|e| io_err(&path, e))?;
            written.push(name);
        }
    }
    Ok(written)
}

fn io_err(what: &Path, e: std::io::Error) -> CliError {
    CliError::failure(format!("{}: cannot write: {e}", what.display()))
}

/// The stop criterion that holds now, if any.
fn stop_now(rules: &[Stop], s: &Solver, ke: f64, peak: f64) -> Option<StopReason> {
    rules.iter().find_map(|r| match *r {
        Stop::AtRest if s.steps > 0 && s.moving.iter().all(|&m| m == 0) => Some(StopReason::AtRest),
        Stop::KineticEnergy(f) if peak > 0.0 && ke < f * peak => Some(StopReason::KineticEnergy(f)),
        _ => None,
    })
}

/// Runs an already loaded scene.
pub fn run_loaded(loaded: &LoadedScene, opts: &RunOptions) -> Result<RunSummary, CliError> {
    let solver = loaded.build().map_err(|e| CliError::input(e.to_string()))?;
    run_solver(loaded, solver, opts)
}

/// Runs `solver`, built from `loaded`, as `repose run` does.
pub fn run_solver(
    loaded: &LoadedScene,
    solver: Solver,
    opts: &RunOptions,
) -> Result<RunSummary, CliError> {
    run_from(loaded, solver, opts, None)
}

/// The checkpoint file of an output folder.
pub const CHECKPOINT: &str = "checkpoint.bin";

/// `repose run --resume DIR [--until T]`: continues the run whose checkpoint is in `dir`
/// (written at each output time, every [`CHECKPOINT_EVERY_S`] of wall time between them and
/// at its end) with the scene and options it was started with, to its end time or to `until`.
/// An interrupted run continued so gives the files of the uninterrupted run byte for byte;
/// a finished one extended to T gives those of a run to T whose output times include its
/// first end.
pub fn resume(dir: &Path, until: Option<f64>, quiet: bool) -> Result<RunSummary, CliError> {
    let path = dir.join(CHECKPOINT);
    let c = Checkpoint::load(&path).map_err(CliError::input)?;
    let bad = |what: &str| {
        CliError::input(format!(
            "{}: the checkpoint has no valid `{what}`",
            path.display()
        ))
    };
    let num = |key: &str| {
        c.get(key)
            .and_then(|v| v.parse::<f64>().ok())
            .ok_or_else(|| bad(key))
    };
    // A finished run is continued only to a later time, refused before anything in `dir`
    // is touched.
    let until = match until {
        Some(t) => t,
        None => num("until")?,
    };
    let t0 = c.array("scalars").map_err(|_| bad("scalars"))?;
    let t0 = *t0.first().ok_or_else(|| bad("scalars"))?;
    if until <= t0 {
        return Err(CliError::input(format!(
            "{}: the checkpoint is at t = {t0} s, the end of this run: give --until a later \
             time to continue it",
            dir.display()
        )));
    }
    let scene = PathBuf::from(c.get("scene").ok_or_else(|| bad("scene"))?);
    let set: Vec<String> = c.all("set").into_iter().map(str::to_string).collect();
    let formats = Format::parse_list(c.get("formats").ok_or_else(|| bad("formats"))?)
        .map_err(|_| bad("formats"))?;
    let stop =
        Stop::parse_list(c.get("stop").ok_or_else(|| bad("stop"))?).map_err(|_| bad("stop"))?;
    let opts = RunOptions {
        scene: scene.clone(),
        set: set.clone(),
        until: Some(until),
        out: Some(dir.to_path_buf()),
        quiet,
        formats: Some(formats),
        stop: Some(stop),
        dt_min: match c.get("dt_min") {
            Some("default") => None,
            _ => Some(num("dt_min")?),
        },
        on_step: None,
        checkpoint_every: None,
        solver: match c.get("solver") {
            None => SolverKind::Cpu,
            Some(k) => SolverKind::parse(k).map_err(|_| bad("solver"))?,
        },
    };
    let loaded = load_with_overrides(&scene, &set)?;
    if c.get("scene_fingerprint") != Some(&checkpoint::fingerprint(&loaded.text).to_string()) {
        return Err(CliError::input(format!(
            "{}: the scene file changed since the checkpoint in {} was written",
            scene.display(),
            dir.display()
        )));
    }
    let solver = loaded.build().map_err(|e| CliError::input(e.to_string()))?;
    run_from(&loaded, solver, &opts, Some(&c))
}

/// The checkpoint of a run at an output time.
#[allow(clippy::too_many_arguments)]
fn checkpoint_of(
    loaded: &LoadedScene,
    opts: &RunOptions,
    t_end: f64,
    formats: &[Format],
    rules: &[Stop],
    s: &Solver,
    watch: &StopWatch,
    diagnostics: &[Diagnostics],
    peaks: Option<&Peaks>,
    pvd: &[(f64, Vec<String>)],
) -> Checkpoint {
    let scene = std::fs::canonicalize(&opts.scene).unwrap_or_else(|_| opts.scene.clone());
    let mut meta = vec![("scene".to_string(), scene.display().to_string())];
    meta.extend(opts.set.iter().map(|a| ("set".to_string(), a.clone())));
    let names: Vec<&str> = formats
        .iter()
        .filter_map(|f| Format::ALL.iter().find(|(g, _)| g == f).map(|(_, n)| *n))
        .collect();
    let stops: Vec<String> = rules
        .iter()
        .map(|r| match r {
            Stop::AtRest => "rest".to_string(),
            Stop::KineticEnergy(f) => format!("ke={f:?}"),
        })
        .collect();
    meta.extend([
        (
            "scene_fingerprint".into(),
            checkpoint::fingerprint(&loaded.text).to_string(),
        ),
        ("until".into(), format!("{t_end:?}")),
        ("solver".into(), opts.solver.name().into()),
        ("formats".into(), names.join(",")),
        (
            "stop".into(),
            if stops.is_empty() {
                "end".into()
            } else {
                stops.join(",")
            },
        ),
        // As given, or `default` (DT_FLOOR × the end time, so that a run extended to a
        // later time gets the floor a run to that time would have).
        (
            "dt_min".into(),
            opts.dt_min
                .map_or_else(|| "default".to_string(), |d| format!("{d:?}")),
        ),
    ]);
    for (t, files) in pvd {
        meta.push(("pvd".into(), format!("{t:?} {}", files.join(" "))));
    }
    // The run's scalars first, then its clock and diagnostics, then its fields.
    let mut arrays = solver_arrays(s, "");
    arrays.insert(1, ("watch".into(), watch.to_array()));
    arrays.insert(
        2,
        (
            "diagnostics".into(),
            diagnostics
                .iter()
                .flat_map(|d| {
                    [
                        d.t,
                        d.mass,
                        d.max_speed,
                        d.kinetic_energy,
                        d.x_min_wet,
                        d.x_max_wet,
                        d.moving_cells as f64,
                    ]
                })
                .collect(),
        ),
    );
    // The companion run without correction of `speed_max: Uncorrected` and
    // `UncorrectedPeak`, with the peak speed it has had.
    if let Some(c) = s.companion() {
        let mut a = solver_arrays(c, COMPANION);
        a[0].1.push(s.companion_peak());
        arrays.extend(a);
    }
    if let Some(p) = peaks {
        arrays.push(("peak_h".into(), p.h.clone()));
        arrays.push(("peak_speed".into(), p.speed.clone()));
        arrays.push(("peak_pressure".into(), p.pressure.clone()));
    }
    Checkpoint { meta, arrays }
}

/// The prefix of the companion run's arrays in a checkpoint.
const COMPANION: &str = "companion_";

/// A solver's part of a checkpoint, each array's name after `prefix`: `scalars` (time,
/// steps, outflow, last step, the two bounds), the state, J, C and the moving flags.
fn solver_arrays(s: &Solver, prefix: &str) -> Vec<(String, Vec<f64>)> {
    let (amax, smax) = s.bounds();
    [
        (
            "scalars",
            vec![s.time(), s.steps as f64, s.outflow, s.last_dt, amax, smax],
        ),
        ("h", s.state.h.clone()),
        ("qx", s.state.qx.clone()),
        ("qy", s.state.qy.clone()),
        ("J", s.jacobian.clone()),
        ("C", s.correction.clone()),
        ("moving", s.moving.iter().map(|&m| m as f64).collect()),
    ]
    .into_iter()
    .map(|(n, a)| (format!("{prefix}{n}"), a))
    .collect()
}

/// Restores what [`solver_arrays`] wrote under `prefix` into `s`; `extra` more scalars are
/// expected after the six, and returned.
fn restore_solver(
    c: &Checkpoint,
    s: &mut Solver,
    prefix: &str,
    extra: usize,
) -> Result<Vec<f64>, String> {
    let get = |n: &str| c.array(&format!("{prefix}{n}"));
    let sc = get("scalars")?;
    if sc.len() != 6 + extra {
        return Err(format!("the checkpoint's `{prefix}scalars` are incomplete"));
    }
    let state = State {
        t: sc[0],
        h: get("h")?.to_vec(),
        qx: get("qx")?.to_vec(),
        qy: get("qy")?.to_vec(),
    };
    let moving = get("moving")?.iter().map(|&m| m as u8).collect();
    s.restore(
        state,
        get("J")?.to_vec(),
        get("C")?.to_vec(),
        moving,
        (sc[4], sc[5]),
        sc[2],
        sc[1] as u64,
        sc[3],
    )
    .map_err(|e| format!("the checkpoint does not fit the scene: {e}"))?;
    Ok(sc[6..].to_vec())
}

/// What a run continued from a checkpoint starts with.
struct Resumed {
    watch: StopWatch,
    diagnostics: Vec<Diagnostics>,
    peaks: Option<Peaks>,
    pvd: Vec<(f64, Vec<String>)>,
}

fn restore(c: &Checkpoint, s: &mut Solver, grids: bool) -> Result<Resumed, String> {
    let w = c.array("watch")?;
    restore_solver(c, s, "", 0)?;
    if c.array(&format!("{COMPANION}scalars")).is_ok() {
        let mut m = s.clone();
        let peak = restore_solver(c, &mut m, COMPANION, 1)?[0];
        s.set_companion(m, peak);
    }
    let d = c.array("diagnostics")?;
    if !d.len().is_multiple_of(7) {
        return Err("the checkpoint's diagnostics are incomplete".into());
    }
    let diagnostics = d
        .chunks_exact(7)
        .map(|r| Diagnostics {
            t: r[0],
            mass: r[1],
            max_speed: r[2],
            kinetic_energy: r[3],
            x_min_wet: r[4],
            x_max_wet: r[5],
            moving_cells: r[6] as usize,
        })
        .collect();
    let n = s.grid.cells();
    let peaks = if grids {
        for name in ["peak_h", "peak_speed", "peak_pressure"] {
            if c.array(name)?.len() != n {
                return Err(format!("the checkpoint's `{name}` does not have {n} cells"));
            }
        }
        Some(Peaks::resumed(
            c.array("peak_h")?.to_vec(),
            c.array("peak_speed")?.to_vec(),
            c.array("peak_pressure")?.to_vec(),
        ))
    } else {
        None
    };
    let pvd = c
        .all("pvd")
        .into_iter()
        .map(|l| {
            let mut parts = l.split(' ');
            let t = parts.next().and_then(|t| t.parse().ok()).unwrap_or(0.0);
            (t, parts.map(str::to_string).collect())
        })
        .collect();
    Ok(Resumed {
        watch: StopWatch::from_array(w)?,
        diagnostics,
        peaks,
        pvd,
    })
}

fn run_from(
    loaded: &LoadedScene,
    mut solver: Solver,
    opts: &RunOptions,
    from: Option<&Checkpoint>,
) -> Result<RunSummary, CliError> {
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
    let formats = opts
        .formats
        .clone()
        .unwrap_or_else(|| scene.formats.clone());
    // The ESRI grids are always written (`Format::Asc` asks for nothing more).
    let (csv, vti, tif_grids) = (
        formats.contains(&Format::Csv),
        formats.contains(&Format::Vti),
        formats.contains(&Format::Tif),
    );
    let rules = opts.stop.clone().unwrap_or_else(|| scene.stop.clone());
    let dt_floor = match opts.dt_min {
        Some(d) if !(d >= 0.0 && d.is_finite()) => {
            return Err(CliError::input(format!(
                "--dt-min: expected a time step ≥ 0, found {d}"
            )));
        }
        Some(d) => d,
        None => DT_FLOOR * t_end,
    };
    loaded
        .check_runnable(&solver, t_end)
        .map_err(|e| CliError::input(e.to_string()))?;
    solver.dt_floor = dt_floor;
    let out = super::out_folder(&opts.out, &opts.scene, str::to_owned, "output folder")?;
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
    // The grids' CRS (the bed raster read again, for a general-model run on one), before
    // any work: a failure then costs nothing.
    let crs = loaded
        .output_crs()
        .map_err(|e| CliError::input(e.to_string()))?;
    // An RPθ run on a bed raster writes its grids on the raster's cells.
    let bed_frame = loaded
        .bed_frame()
        .map_err(|e| CliError::input(e.to_string()))?;
    // What runs, written out first (`LoadedScene::resolved`): the folder alone reruns it.
    let text = loaded
        .resolved(t_end, &formats, &rules)
        .map_err(CliError::failure)?;
    let path = out.join(record::SCENE);
    write_atomic(&path, |w| w.write_all(text.as_bytes())).map_err(|e| io_err(&path, e))?;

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
    let mut watch = StopWatch::default();
    // The peak fields are always kept, taken after every step (`output::peaks`).
    let mut peaks = Some(Peaks::new(solver.grid.cells()));
    if let Some(p) = &mut peaks {
        p.record(&solver, scene.density);
    }
    let mut pvd: Vec<(f64, Vec<String>)> = Vec::new();
    if let Some(c) = from {
        let r = restore(c, &mut solver, true)
            .map_err(|e| CliError::input(format!("{}: {e}", out.join(CHECKPOINT).display())))?;
        (watch, diagnostics, peaks, pvd) = (r.watch, r.diagnostics, r.peaks, r.pvd);
    } else if vti {
        pvd.push((
            0.0,
            write_snapshot(&solver, &out, "snapshot-0.000000", false, true)?,
        ));
    }
    let t0 = solver.time();
    let mut stops: Vec<f64> = scene
        .outputs
        .iter()
        .copied()
        .filter(|&t| t < t_end)
        .collect();
    stops.push(t_end);
    let n_skip = if from.is_some() {
        stops
            .iter()
            .take_while(|&&t| t <= t0)
            .count()
            .min(stops.len() - 1)
    } else {
        0
    };
    let start = Instant::now();
    let steps0 = solver.steps;
    let cells = solver.grid.cells();
    let mut last_good = LastGood::of(&solver);
    let mut reason = StopReason::EndTime;
    // The CPU solver, or the GPU one that it follows (said on stderr where it cannot run).
    let mut engine = Engine::choose(opts.solver, &solver, &mut |m| eprintln!("{m}"));
    // Checkpoints (`CHECKPOINT`): at every output time but the last, every `every` seconds
    // of wall time between them (at the end of a step that is not an output time, so that
    // the run continues from it exactly as it would have), and at the end.
    let every = opts.checkpoint_every.unwrap_or(CHECKPOINT_EVERY_S);
    let mut saved_at = Instant::now();
    macro_rules! save_checkpoint {
        () => {{
            let c = checkpoint_of(
                loaded,
                opts,
                t_end,
                &formats,
                &rules,
                &solver,
                &watch,
                &diagnostics,
                peaks.as_ref(),
                &pvd,
            );
            let path = out.join(CHECKPOINT);
            write_atomic(&path, |w| c.write(w)).map_err(|e| io_err(&path, e))?;
            saved_at = Instant::now();
        }};
    }
    // On a failure: the last good state to `last-good.*`, the diagnostics so far, the error.
    let fail = |solver: &mut Solver,
                last_good: LastGood,
                current_is_good: bool,
                diagnostics: &[Diagnostics],
                message: String|
     -> CliError {
        if !current_is_good {
            last_good.restore(solver);
        }
        let t = solver.time();
        let mut message = message;
        match write_snapshot(solver, &out, "last-good", true, vti) {
            Ok(_) => message.push_str(&format!(
                "; wrote the last good state (t = {t} s) to {}",
                out.join("last-good.csv").display()
            )),
            Err(e) => message.push_str(&format!("; {e}")),
        }
        let path = out.join("diagnostics.csv");
        let sources = solver.sources.clone();
        let _ = write_atomic(&path, |w| {
            writeln!(w, "{}{}", Diagnostics::CSV_HEADER, poured_header(&sources))?;
            for d in diagnostics {
                writeln!(w, "{}{}", d.csv_row(), poured_cell(&sources, d.t))?;
            }
            Ok(())
        });
        CliError::failure(message)
    };
    'run: for (n, &stop) in stops.iter().enumerate().skip(n_skip) {
        while solver.time() < stop {
            let cap = stop - solver.time();
            // (The GPU's state is read back after every step: the peaks look at each.)
            if let Err(e) = engine
                .step(&mut solver, cap)
                .and_then(|()| engine.sync(&mut solver))
            {
                let good = matches!(e, crate::solver::SolverError::TimeStepCollapse { .. });
                // A state that stopped being finite is named by its first such cell.
                let message = match e {
                    crate::solver::SolverError::NotFinite { .. } => not_finite(&solver),
                    e => e.to_string(),
                };
                return Err(fail(&mut solver, last_good, good, &diagnostics, message));
            }
            if let Some(f) = opts.on_step
                && !f(&mut solver)
            {
                return Err(CliError::failure(format!(
                    "interrupted at t = {} s",
                    solver.time()
                )));
            }
            if stop - solver.time() <= 1e-12 * stop.max(1.0) {
                engine.land(&mut solver, stop);
            }
            if let Some(p) = &mut peaks {
                p.record(&solver, scene.density);
            }
            if solver.steps.is_multiple_of(STOP_CHECK_EVERY) || solver.time() >= stop {
                let ke = kinetic_energy(&solver);
                if !ke.is_finite() {
                    let message = not_finite(&solver);
                    return Err(fail(&mut solver, last_good, false, &diagnostics, message));
                }
                watch.record(&solver, ke, scene.wet_threshold);
                if solver.steps.is_multiple_of(LAST_GOOD_EVERY) {
                    last_good.take(&solver);
                }
                if let Some(r) = stop_now(&rules, &solver, ke, watch.peak.0) {
                    reason = r;
                    break 'run;
                }
            }
            if solver.time() < stop && saved_at.elapsed().as_secs_f64() >= every {
                save_checkpoint!();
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
            let stem = format!("snapshot-{stop:.6}");
            let files = write_snapshot(&solver, &out, &stem, csv, vti)?;
            if vti {
                pvd.push((stop, files));
            }
        }
        if solver.time() > 0.0 {
            diagnostics.push(Diagnostics::of(&solver, scene.wet_threshold));
        }
        if !is_last {
            save_checkpoint!();
        }
    }
    // The end: a run finished or stopped can be continued to a later time (`resume`).
    save_checkpoint!();
    let _ = saved_at;
    if reason != StopReason::EndTime {
        diagnostics.push(Diagnostics::of(&solver, scene.wet_threshold));
    }
    let wall_s = start.elapsed().as_secs_f64();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let path = out.join("final.csv");
    write_atomic(&path, |w| output::write_cells(&solver, w)).map_err(|e| io_err(&path, e))?;
    if vti {
        let files = write_snapshot(&solver, &out, "final", false, true)?;
        if pvd.last().is_none_or(|(t, _)| *t < solver.time()) {
            pvd.push((solver.time(), files));
        }
        let mut collections = vec![("run.pvd", 0usize)];
        if solver.is_general() {
            collections.push(("surface.pvd", 1));
        }
        for (name, which) in collections {
            let entries: Vec<(f64, String)> = pvd
                .iter()
                .filter_map(|(t, f)| Some((*t, f.get(which)?.clone())))
                .collect();
            let path = out.join(name);
            write_atomic(&path, |w| vtk::write_pvd(&entries, w)).map_err(|e| io_err(&path, e))?;
        }
    }
    if let Some(p) = &peaks {
        let mut fields = p.fields().to_vec();
        fields.push((peaks::DEPOSIT, &solver.state.h));
        peaks::write_grids(
            &solver.grid,
            &out,
            &fields,
            tif_grids,
            crs.as_ref(),
            bed_frame.as_ref(),
        )
        .map_err(CliError::failure)?;
    }
    let path = out.join("diagnostics.csv");
    let with_reason = !rules.is_empty();
    let sources = &solver.sources;
    write_atomic(&path, |w| {
        let poured = poured_header(sources);
        if with_reason {
            writeln!(w, "{}{poured},stop", Diagnostics::CSV_HEADER)?;
        } else {
            writeln!(w, "{}{poured}", Diagnostics::CSV_HEADER)?;
        }
        for (n, d) in diagnostics.iter().enumerate() {
            let poured = poured_cell(sources, d.t);
            if with_reason {
                let label = if n + 1 == diagnostics.len() {
                    reason.label()
                } else {
                    ""
                };
                writeln!(w, "{}{poured},{label}", d.csv_row())?;
            } else {
                writeln!(w, "{}{poured}", d.csv_row())?;
            }
        }
        Ok(())
    })
    .map_err(|e| io_err(&path, e))?;
    // The largest speed of the run, from the peak fields (kept across a resume).
    let max_speed = peaks
        .as_ref()
        .map_or(0.0, |p| p.speed.iter().fold(0.0f64, |m, &v| m.max(v)));
    let rec = RunRecord {
        scene: opts.scene.display().to_string(),
        set: opts.set.clone(),
        t_end,
        stop_time: watch.below_since.unwrap_or(f64::NAN),
        stop_time_rest: watch.rest_since.unwrap_or(f64::NAN),
        stop_time_front: watch.front_since.unwrap_or(f64::NAN),
        peak_kinetic_energy: watch.peak.0,
        peak_time: watch.peak.1,
        max_speed,
        outflow: solver.outflow,
        wet_threshold: scene.wet_threshold,
        steps: solver.steps,
        cells,
        wall_s,
        solver: engine.describe(),
    };
    rec.write(&out)
        .map_err(|e| io_err(&out.join(record::RECORD), e))?;
    record::mark_done(&out).map_err(|e| io_err(&out.join(record::DONE), e))?;
    let cups = if wall_s > 0.0 {
        cells as f64 * (solver.steps - steps0) as f64 / wall_s
    } else {
        0.0
    };
    if !opts.quiet {
        let last = diagnostics.last().copied();
        println!("{}: {} to t = {} s", loaded.file, scene.name, solver.time());
        println!(
            "{} steps on {} cells in {:.2} s: {:.3e} cell updates per second (threads: {})",
            solver.steps - steps0,
            cells,
            wall_s,
            cups,
            if solver.grid.is_2d() {
                rayon::current_num_threads()
            } else {
                1
            }
        );
        if last.is_some() && !solver.sources.is_empty() {
            println!("poured {:.6e}", solver.poured());
        }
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
        let when = |o: Option<f64>| {
            o.map_or("not by the end".to_string(), |t| {
                format!("from t = {t:.4} s")
            })
        };
        println!(
            "every wet cell at rest {}; front slower than 1 cm/s {}",
            when(watch.rest_since),
            when(watch.front_since)
        );
        if !rules.is_empty() {
            println!("stopped at t = {} s: {}", solver.time(), reason.describe());
        }
        println!("wrote {}", out.display());
    }
    Ok(RunSummary {
        stop_time: watch.below_since,
        stop_time_rest: watch.rest_since,
        stop_time_front: watch.front_since,
        peak: watch.peak,
        reason,
        t_final: solver.time(),
        max_speed,
        out,
        steps: solver.steps,
        cells,
        wall_s,
        cell_updates_per_s: cups,
        diagnostics,
    })
}

/// Where and how the state stopped being finite.
fn not_finite(s: &Solver) -> String {
    let t = s.time();
    match s.first_non_finite() {
        Some((i, j)) => {
            let k = s.grid.idx(i, j);
            let qy = s.state.qy.get(k).copied().unwrap_or(0.0);
            format!(
                "the state is not finite at t = {t} s in cell ({i}, {j}), X = {}, Y = {}: \
                 H = {}, HU = {}, HV = {qy}",
                s.grid.x(i),
                s.grid.y(j),
                s.state.h[k],
                s.state.qx[k]
            )
        }
        None => format!("the kinetic energy is not finite at t = {t} s"),
    }
}

/// The `poured` column of `diagnostics.csv`, only for runs with sources (without them the
/// file is as before).
fn poured_header(sources: &[crate::solver::Source]) -> &'static str {
    if sources.is_empty() { "" } else { ",poured" }
}

/// The volume poured up to `t` (`solver::source::poured_until`), as a CSV cell.
fn poured_cell(sources: &[crate::solver::Source], t: f64) -> String {
    if sources.is_empty() {
        String::new()
    } else {
        format!(",{:.17e}", crate::solver::source::poured_until(sources, t))
    }
}

//! A run's record and its completion marker, written by `repose run` after its other
//! outputs: `run.csv` (the overrides it ran with, when it stopped, its peaks, outflow) and,
//! last, the empty file `done`. A folder with `done` holds a complete run (every file is
//! written atomically and `done` only after them); `repose sweep` skips such folders and
//! `repose collect` reads only them.

use std::io;
use std::path::Path;

use super::{num, write_atomic};

/// Name of the completion marker.
pub const DONE: &str = "done";
/// The resolved scene of a run (`LoadedScene::resolved`), written before it starts.
pub const SCENE: &str = "scene.ron";
/// Name of the record.
pub const RECORD: &str = "run.csv";

/// What `run.csv` holds: one `key,value` line each.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunRecord {
    /// The scene file, as given.
    pub scene: String,
    /// The `--set` overrides, in order.
    pub set: Vec<String>,
    /// The end time of the run.
    pub t_end: f64,
    /// When the kinetic energy fell for good below 0.1 % of its peak (NaN: it did not).
    pub stop_time: f64,
    /// Since when every wet cell is at rest (NaN: not at the end).
    pub stop_time_rest: f64,
    /// Since when the front moves slower than 1 cm/s (NaN: not at the end).
    pub stop_time_front: f64,
    pub peak_kinetic_energy: f64,
    pub peak_time: f64,
    /// Largest speed over the run (checked with the kinetic energy).
    pub max_speed: f64,
    /// Volume that left the domain through open boundaries.
    pub outflow: f64,
    pub wet_threshold: f64,
    pub steps: u64,
    pub cells: usize,
    pub wall_s: f64,
    /// What stepped the run: `cpu`, or `gpu: ` and the adapter (`engine`); empty in
    /// records written before it was kept.
    pub solver: String,
}

impl RunRecord {
    /// Writes `run.csv` into `dir`.
    pub fn write(&self, dir: &Path) -> io::Result<()> {
        write_atomic(&dir.join(RECORD), |w| {
            writeln!(w, "key,value")?;
            writeln!(w, "scene,{}", self.scene)?;
            for s in &self.set {
                writeln!(w, "set,{s}")?;
            }
            for (k, v) in [
                ("t_end", self.t_end),
                ("stop_time", self.stop_time),
                ("stop_time_rest", self.stop_time_rest),
                ("stop_time_front", self.stop_time_front),
                ("peak_kinetic_energy", self.peak_kinetic_energy),
                ("peak_time", self.peak_time),
                ("max_speed", self.max_speed),
                ("outflow", self.outflow),
                ("wet_threshold", self.wet_threshold),
                ("wall_s", self.wall_s),
            ] {
                writeln!(w, "{k},{}", num(v))?;
            }
            writeln!(w, "steps,{}", self.steps)?;
            writeln!(w, "cells,{}", self.cells)?;
            writeln!(w, "solver,{}", self.solver)
        })
    }

    /// Reads `dir/run.csv`.
    pub fn read(dir: &Path) -> Result<RunRecord, String> {
        let path = dir.join(RECORD);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        let mut r = RunRecord {
            stop_time: f64::NAN,
            stop_time_rest: f64::NAN,
            stop_time_front: f64::NAN,
            ..Default::default()
        };
        for (n, line) in text.lines().enumerate().skip(1) {
            let bad = |what: &str| format!("{}:{}: {what}", path.display(), n + 1);
            let (k, v) = line
                .split_once(',')
                .ok_or_else(|| bad("expected key,value"))?;
            let f = || {
                v.parse::<f64>()
                    .map_err(|_| bad(&format!("expected a number for {k}, found '{v}'")))
            };
            match k {
                "scene" => r.scene = v.to_string(),
                "set" => r.set.push(v.to_string()),
                "t_end" => r.t_end = f()?,
                "stop_time" => r.stop_time = f()?,
                "stop_time_rest" => r.stop_time_rest = f()?,
                "stop_time_front" => r.stop_time_front = f()?,
                "peak_kinetic_energy" => r.peak_kinetic_energy = f()?,
                "peak_time" => r.peak_time = f()?,
                "max_speed" => r.max_speed = f()?,
                "outflow" => r.outflow = f()?,
                "wet_threshold" => r.wet_threshold = f()?,
                "wall_s" => r.wall_s = f()?,
                "steps" => r.steps = f()? as u64,
                "cells" => r.cells = f()? as usize,
                "solver" => r.solver = v.to_string(),
                _ => {} // later keys are ignored by older readers
            }
        }
        Ok(r)
    }
}

/// Marks `dir` as holding a complete run (the last file a run writes).
pub fn mark_done(dir: &Path) -> io::Result<()> {
    write_atomic(&dir.join(DONE), |_| Ok(()))
}

/// Whether `dir` holds a complete run.
pub fn is_done(dir: &Path) -> bool {
    dir.join(DONE).is_file()
}

//! Reading a run's output folder back: `run.csv`, `diagnostics.csv`, the per-cell CSV files
//! and the peak grids, and finding the finished runs (folders with `done`) under a folder.

use std::path::{Path, PathBuf};

use crate::output::asc::AscGrid;
use crate::output::peaks;
use crate::output::record::{self, RunRecord};
use crate::scene::{LoadedScene, Scene};
use crate::solver::diagnostics::Diagnostics;

/// The per-cell columns of `final.csv` or a snapshot.
#[derive(Clone, Debug, Default)]
pub struct Cells {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub b: Vec<f64>,
    pub h: Vec<f64>,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub eta: Vec<f64>,
    pub jacobian: Vec<f64>,
    pub moving: Vec<u8>,
}

impl Cells {
    /// Reads a per-cell CSV file (`output::CELLS_HEADER`).
    pub fn read(path: &Path) -> Result<Cells, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        let mut lines = text.lines();
        let header = lines.next().unwrap_or("");
        if header != crate::output::CELLS_HEADER {
            return Err(format!(
                "{}: expected the header '{}', found '{header}'",
                path.display(),
                crate::output::CELLS_HEADER
            ));
        }
        let mut c = Cells::default();
        for (n, line) in lines.enumerate() {
            let f: Vec<f64> = line
                .split(',')
                .map(|s| s.parse::<f64>())
                .collect::<Result<_, _>>()
                .ok()
                .filter(|f: &Vec<f64>| f.len() == 10)
                .ok_or_else(|| format!("{}:{}: expected 10 numbers", path.display(), n + 2))?;
            c.x.push(f[0]);
            c.y.push(f[1]);
            c.b.push(f[2]);
            c.h.push(f[3]);
            c.u.push(f[4]);
            c.v.push(f[5]);
            c.eta.push(f[6]);
            c.jacobian.push(f[7]);
            c.moving.push(f[9] as u8);
        }
        Ok(c)
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.h.len()
    }

    /// Whether there are no cells.
    pub fn is_empty(&self) -> bool {
        self.h.is_empty()
    }

    /// Cell sizes (ΔX, ΔY) from the centres (ΔY = 1 in 1D, per unit width).
    pub fn cell_size(&self) -> (f64, f64) {
        let nx = self.y.iter().take_while(|&&y| y == self.y[0]).count();
        let dx = if nx > 1 { self.x[1] - self.x[0] } else { 1.0 };
        let dy = if self.len() > nx {
            self.y[nx] - self.y[0]
        } else {
            1.0
        };
        (dx, dy)
    }
}

/// Reads `diagnostics.csv`: its seven columns of numbers, and the volume poured by the last
/// row (its `poured` column, written when the scene has sources; 0 without). The `stop`
/// column, if any, is not read.
pub fn read_diagnostics(path: &Path) -> Result<(Vec<Diagnostics>, f64), String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let poured_at = text
        .lines()
        .next()
        .and_then(|h| h.split(',').position(|c| c.trim() == "poured"));
    let mut out = Vec::new();
    let mut poured = 0.0;
    for (n, line) in text.lines().enumerate().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        let bad = || format!("{}:{}: expected 7 numbers", path.display(), n + 1);
        let f: Vec<f64> = cols
            .iter()
            .take(7)
            .map(|s| s.parse::<f64>())
            .collect::<Result<_, _>>()
            .ok()
            .filter(|f: &Vec<f64>| f.len() == 7)
            .ok_or_else(bad)?;
        if let Some(i) = poured_at {
            poured = cols
                .get(i)
                .and_then(|s| s.parse::<f64>().ok())
                .ok_or_else(|| {
                    format!("{}:{}: expected the poured volume", path.display(), n + 1)
                })?;
        }
        out.push(Diagnostics {
            t: f[0],
            mass: f[1],
            max_speed: f[2],
            kinetic_energy: f[3],
            x_min_wet: f[4],
            x_max_wet: f[5],
            moving_cells: f[6] as usize,
        });
    }
    if out.is_empty() {
        return Err(format!("{}: no rows", path.display()));
    }
    Ok((out, poured))
}

/// A finished run's folder.
#[derive(Clone, Debug)]
pub struct RunFolder {
    pub dir: PathBuf,
    pub record: RunRecord,
    pub diagnostics: Vec<Diagnostics>,
    /// The volume poured by the run's sources by its end (0 without sources).
    pub poured: f64,
    /// The scene as it ran (`scene.ron`, `LoadedScene::resolved`); None in a folder
    /// written before runs kept it.
    pub scene: Option<Scene>,
}

impl RunFolder {
    /// Reads a folder that has `done`.
    pub fn read(dir: &Path) -> Result<RunFolder, String> {
        if !record::is_done(dir) {
            return Err(format!("{}: not a finished run (no 'done')", dir.display()));
        }
        let (diagnostics, poured) = read_diagnostics(&dir.join("diagnostics.csv"))?;
        let path = dir.join(record::SCENE);
        let scene = if path.is_file() {
            Some(LoadedScene::load(&path).map_err(|e| e.to_string())?.scene)
        } else {
            None
        };
        Ok(RunFolder {
            dir: dir.to_path_buf(),
            record: RunRecord::read(dir)?,
            diagnostics,
            poured,
            scene,
        })
    }

    /// `final.csv`.
    pub fn final_cells(&self) -> Result<Cells, String> {
        Cells::read(&self.dir.join("final.csv"))
    }

    /// A snapshot at output time `t`.
    pub fn snapshot(&self, t: f64) -> Result<Cells, String> {
        Cells::read(&self.dir.join(format!("snapshot-{t:.6}.csv")))
    }

    /// `peak-thickness.asc` and `peak-speed.asc` (`output::peaks`), if there.
    pub fn peaks(&self) -> Option<Result<(AscGrid, AscGrid), String>> {
        let file = |stem: &str| self.dir.join(format!("{stem}.asc"));
        let t = file(peaks::PEAK_THICKNESS);
        t.is_file()
            .then(|| Ok((AscGrid::read(&t)?, AscGrid::read(&file(peaks::PEAK_SPEED))?)))
    }

    /// The value of override `key` in this run (the last one given wins).
    pub fn param(&self, key: &str) -> Option<&str> {
        self.record
            .set
            .iter()
            .rev()
            .find_map(|s| s.split_once('=').filter(|(k, _)| k.trim() == key))
            .map(|(_, v)| v.trim())
    }
}

/// The folders under `dir` (itself included, any depth) that hold a finished run, sorted.
pub fn finished_runs(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        if record::is_done(&d) {
            out.push(d);
            continue;
        }
        let entries = std::fs::read_dir(&d)
            .map_err(|e| format!("{}: cannot read the folder: {e}", d.display()))?;
        for e in entries.flatten() {
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                todo.push(e.path());
            }
        }
    }
    out.sort();
    Ok(out)
}

//! `repose collect DIR`: gathers the finished runs under DIR (folders with `done`, whichever
//! machine ran them) into `DIR/summary.csv`, one row per run: its folder, the varied and
//! fixed overrides, and the figures of `study::metrics`. When the runs are 2D and share a
//! grid it also writes `DIR/reached.asc` (fraction of runs reaching each cell),
//! `DIR/envelope-peak-thickness.asc` and `DIR/envelope-peak-speed.asc`.

use std::path::{Path, PathBuf};

use super::CliError;
use crate::output::{num, write_atomic};
use crate::study::folder::{RunFolder, finished_runs};
use crate::study::maps::MapBuilder;
use crate::study::metrics;

/// What `repose collect` did.
#[derive(Clone, Debug, Default)]
pub struct CollectReport {
    pub runs: usize,
    pub summary: PathBuf,
    /// The maps written (empty for 1D runs or runs on different grids).
    pub maps: Vec<PathBuf>,
    /// Folders with `done` that could not be read, with the reason.
    pub skipped: Vec<String>,
}

/// The header of `summary.csv` after the folder and parameter columns.
pub const FIGURES: &str = "stop_time,front,rear,runout,deposit_area,deposit_volume,max_speed,mass_error,\
     stop_time_rest,stop_time_front";

/// Collects `dir`.
pub fn collect(dir: &Path, quiet: bool) -> Result<CollectReport, CliError> {
    if !dir.is_dir() {
        return Err(CliError::input(format!(
            "{}: expected a sweep folder (with run folders holding 'done')",
            dir.display()
        )));
    }
    let folders = finished_runs(dir).map_err(CliError::input)?;
    if folders.is_empty() {
        return Err(CliError::input(format!(
            "{}: no finished runs (folders with 'done') under it",
            dir.display()
        )));
    }
    let mut report = CollectReport::default();
    let mut runs = Vec::new();
    for f in &folders {
        match RunFolder::read(f).and_then(|r| Ok((metrics::of(&r)?, r))) {
            Ok((m, r)) => runs.push((r, m)),
            Err(e) => report.skipped.push(e),
        }
    }
    // Parameter columns: every key any run overrides, in order of first appearance.
    let mut keys: Vec<String> = Vec::new();
    for (r, _) in &runs {
        for s in &r.record.set {
            if let Some((k, _)) = s.split_once('=')
                && !keys.iter().any(|x| x == k.trim())
            {
                keys.push(k.trim().to_string());
            }
        }
    }
    let summary = dir.join("summary.csv");
    write_atomic(&summary, |w| {
        writeln!(
            w,
            "run,scene,{}{}{FIGURES}",
            keys.join(","),
            if keys.is_empty() { "" } else { "," }
        )?;
        for (r, m) in &runs {
            let name = r
                .dir
                .strip_prefix(dir)
                .ok()
                .map(|p| p.display().to_string())
                .filter(|s| !s.is_empty())
                .unwrap_or_else(|| ".".into());
            // The scene's name as it ran (`scene.ron`), not the file's present content;
            // the path for a folder written before runs kept their scene.
            let scene = r.scene.as_ref().map_or(&r.record.scene, |s| &s.name);
            let mut row = vec![csv_field(&name), csv_field(scene)];
            row.extend(keys.iter().map(|k| csv_field(r.param(k).unwrap_or(""))));
            row.extend(
                [
                    m.stop_time,
                    m.front,
                    m.rear,
                    m.runout,
                    m.deposit_area,
                    m.deposit_volume,
                    m.max_speed,
                    m.mass_error,
                    m.stop_time_rest,
                    m.stop_time_front,
                ]
                .map(|v| num(round12(v))),
            );
            writeln!(w, "{}", row.join(","))?;
        }
        Ok(())
    })
    .map_err(|e| CliError::failure(format!("{}: cannot write: {e}", summary.display())))?;
    report.runs = runs.len();
    report.summary = summary;

    let mut maps = MapBuilder::default();
    let mut map_error = None;
    for (r, _) in &runs {
        match r.peaks() {
            None => {
                map_error = Some(format!("{}: no peak grids", r.dir.display()));
                break;
            }
            Some(Err(e)) => {
                map_error = Some(e);
                break;
            }
            Some(Ok((h, _))) if h.ny == 1 => {
                map_error = Some("1D runs have no maps".to_string());
                break;
            }
            Some(Ok((h, v))) => {
                if let Err(e) = maps.add(&h, &v, r.record.wet_threshold) {
                    map_error = Some(format!("{}: {e}", r.dir.display()));
                    break;
                }
            }
        }
    }
    match (map_error, maps.finish()) {
        (None, Some(m)) => {
            for (name, grid) in [
                ("reached.asc", &m.reached),
                ("envelope-peak-thickness.asc", &m.peak_thickness),
                ("envelope-peak-speed.asc", &m.peak_speed),
            ] {
                let path = dir.join(name);
                grid.write(&path).map_err(|e| {
                    CliError::failure(format!("{}: cannot write: {e}", path.display()))
                })?;
                report.maps.push(path);
            }
        }
        (Some(e), _) if !quiet && !e.starts_with("1D") => eprintln!("no maps: {e}"),
        _ => {}
    }
    if !quiet {
        for s in &report.skipped {
            eprintln!("skipped: {s}");
        }
        println!(
            "{} runs into {}{}",
            report.runs,
            report.summary.display(),
            if report.maps.is_empty() {
                String::new()
            } else {
                format!(
                    "; maps {}",
                    report
                        .maps
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        );
    }
    Ok(report)
}

/// `v` to 12 significant digits (sums of cell sizes carry noise in the last bits).
fn round12(v: f64) -> f64 {
    if v.is_finite() && v != 0.0 {
        format!("{v:.11e}").parse().unwrap_or(v)
    } else {
        v
    }
}

/// A CSV field, quoted when it holds a comma or a quote.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

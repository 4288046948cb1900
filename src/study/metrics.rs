//! The figures of one finished run that `repose collect` puts in a row of `summary.csv`:
//! stop time, front, rear and runout, deposit area and volume, maximum speed, mass error,
//! and the stop times by the two other definitions (every wet cell at rest, front speed).
//!
//! Front and rear are the ends of the wet extent along X (cell centres with H above the
//! run's wet threshold). The front is the downslope end: −X where the bed is lower at the
//! domain's small-X end (RPθ with θ > 0, Tests 1–7, the general model's Test 3), +X otherwise
//! (Test 8's chute, θ < 0). The runout is the distance the front travelled along X.

use super::folder::{Cells, RunFolder};

/// The per-run figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// When the kinetic energy fell for good below 0.1 % of its peak (NaN: not stopped).
    pub stop_time: f64,
    /// X of the front and rear at the end.
    pub front: f64,
    pub rear: f64,
    /// |front at the end − front at t = 0| along X.
    pub runout: f64,
    /// Wet area at the end (m²; in 1D the wet length, m).
    pub deposit_area: f64,
    /// Volume in the domain at the end (m³; in 1D per unit width, m²).
    pub deposit_volume: f64,
    /// Largest speed over the run.
    pub max_speed: f64,
    /// (volume at the end + outflow − initial volume) / initial volume.
    pub mass_error: f64,
    /// Since when every wet cell is at rest, and since when the front moves slower than
    /// 1 cm/s (`cli::stopwatch`; NaN: not at the end).
    pub stop_time_rest: f64,
    pub stop_time_front: f64,
}

/// +1 when downslope is +X, −1 when it is −X (from the bed of the middle row).
pub fn downslope(cells: &Cells) -> f64 {
    let (first, last) = (
        0,
        cells.y.iter().take_while(|&&y| y == cells.y[0]).count() - 1,
    );
    let ny = cells.len() / (last + 1);
    let row = (ny / 2) * (last + 1);
    if cells.b[row + first] <= cells.b[row + last] {
        -1.0
    } else {
        1.0
    }
}

/// The figures of `run` (reads its `final.csv`).
pub fn of(run: &RunFolder) -> Result<Metrics, String> {
    let cells = run.final_cells()?;
    Ok(of_cells(run, &cells))
}

/// The figures of `run` with its final cells already read.
pub fn of_cells(run: &RunFolder, cells: &Cells) -> Metrics {
    let d0 = run.diagnostics[0];
    let d1 = *run.diagnostics.last().unwrap();
    let down = downslope(cells);
    let (front0, front, rear) = if down < 0.0 {
        (d0.x_min_wet, d1.x_min_wet, d1.x_max_wet)
    } else {
        (d0.x_max_wet, d1.x_max_wet, d1.x_min_wet)
    };
    let (dx, dy) = cells.cell_size();
    let wet = cells
        .h
        .iter()
        .filter(|&&h| h > run.record.wet_threshold)
        .count();
    let max_speed = run
        .diagnostics
        .iter()
        .map(|d| d.max_speed)
        .fold(run.record.max_speed, f64::max);
    Metrics {
        stop_time: run.record.stop_time,
        front,
        rear,
        runout: (front - front0).abs(),
        deposit_area: wet as f64 * dx * dy,
        deposit_volume: d1.mass,
        max_speed,
        // Poured material is accounted (a run with sources may start with none).
        mass_error: (d1.mass + run.record.outflow - d0.mass - run.poured) / (d0.mass + run.poured),
        stop_time_rest: run.record.stop_time_rest,
        stop_time_front: run.record.stop_time_front,
    }
}

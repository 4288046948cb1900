//! The peak fields of a run and the grid files that carry them.
//!
//! Each cell's largest thickness H, speed |u| and pressure ρ|u|² over every step of the run
//! (taken after each step, so no maximum falls between two samples), written as
//! `peak-thickness.asc`, `peak-speed.asc` (m/s) and `peak-pressure.asc` (kPa, with the
//! scene's `density` ρ in kg/m³: AvaFrame's `ppr` convention), with `deposit.asc` (H at the
//! end), and as `.tif` beside them with `--format tif`. One writer ([`write_grids`]) for all
//! of them, through [`AscGrid`], and one reader ([`AscGrid::read`]).

use std::path::Path;

use rayon::prelude::*;

use super::asc::{AscGrid, NODATA};
use super::write_atomic;
use crate::scene::crs::Crs;
use crate::scene::geotiff;
use crate::solver::grid::Grid;
use crate::solver::{H_DRY, Solver};

/// File stems of the peak fields, in the order of [`Peaks::fields`].
pub const PEAK_THICKNESS: &str = "peak-thickness";
pub const PEAK_SPEED: &str = "peak-speed";
pub const PEAK_PRESSURE: &str = "peak-pressure";
/// File stem of the final thickness.
pub const DEPOSIT: &str = "deposit";

/// The largest H, |u| and ρ|u|² (kPa) of each cell so far.
#[derive(Clone, Debug, PartialEq)]
pub struct Peaks {
    pub h: Vec<f64>,
    pub speed: Vec<f64>,
    /// kPa.
    pub pressure: Vec<f64>,
    /// No state recorded yet: the first call looks at every cell.
    fresh: bool,
}

impl Peaks {
    /// No peaks yet over `n` cells.
    pub fn new(n: usize) -> Self {
        Peaks {
            h: vec![0.0; n],
            speed: vec![0.0; n],
            pressure: vec![0.0; n],
            fresh: true,
        }
    }

    /// Peaks carried over (a checkpoint's), to be continued by [`Peaks::record`].
    pub fn resumed(h: Vec<f64>, speed: Vec<f64>, pressure: Vec<f64>) -> Self {
        Peaks {
            h,
            speed,
            pressure,
            fresh: true,
        }
    }

    /// Takes the solver's current state into the maxima; `density` in kg/m³. Called after
    /// every step (and once at the start), it looks only at the cells the step moved
    /// (`Solver::moving`: momentum, or a thickness that changed): any other has the
    /// thickness it had at the last call and no speed, so its maxima cannot change. With
    /// sources, which pour after the flow step without flagging, every cell is looked at.
    pub fn record(&mut self, s: &Solver, density: f64) {
        let kpa = 1e-3 * density;
        let h = &s.state.h;
        let every = !s.sources.is_empty() || self.fresh;
        self.fresh = false;
        let moving = &s.moving;
        self.h
            .par_iter_mut()
            .zip(self.speed.par_iter_mut())
            .zip(self.pressure.par_iter_mut())
            .enumerate()
            .with_min_len(4096)
            .for_each(|(k, ((ph, ps), pp))| {
                if !every && moving[k] == 0 {
                    return;
                }
                *ph = ph.max(h[k]);
                // A dry cell has no speed (`State::velocity`), and the peaks start at 0.
                if h[k] > H_DRY {
                    let v = s.speed(k);
                    *ps = ps.max(v);
                    *pp = pp.max(kpa * v * v);
                }
            });
    }

    /// The fields with their file stems.
    pub fn fields(&self) -> [(&'static str, &[f64]); 3] {
        [
            (PEAK_THICKNESS, &self.h),
            (PEAK_SPEED, &self.speed),
            (PEAK_PRESSURE, &self.pressure),
        ]
    }
}

/// Writes each field as `DIR/STEM.asc`, and as `DIR/STEM.tif` too when `tif`, on the
/// solver's grid ([`AscGrid::of`]: the cells' corner and size, square cells of ΔX in 1D),
/// or, for an RPθ run on a bed raster (`frame`, `LoadedScene::bed_frame`), on the raster's
/// cells (`output::bed_frame`); each file atomically. With a CRS (`LoadedScene::output_crs`)
/// the GeoTIFFs carry its GeoKeys and each `.asc` a `.prj` beside it where its WKT is known.
/// Errors name the file.
pub fn write_grids(
    g: &Grid,
    dir: &Path,
    fields: &[(&str, &[f64])],
    tif: bool,
    crs: Option<&Crs>,
    frame: Option<&super::bed_frame::BedFrame>,
) -> Result<(), String> {
    let cannot = |path: &Path, e: std::io::Error| format!("{}: cannot write: {e}", path.display());
    for &(stem, values) in fields {
        let a = match frame {
            Some(f) => f.resample(g, values),
            None => AscGrid::of(g, values.to_vec()),
        };
        let path = dir.join(format!("{stem}.asc"));
        a.write(&path).map_err(|e| cannot(&path, e))?;
        if let Some(wkt) = crs.and_then(|c| c.wkt.as_ref()) {
            let path = dir.join(format!("{stem}.prj"));
            write_atomic(&path, |w| w.write_all(wkt.as_bytes())).map_err(|e| cannot(&path, e))?;
        }
        if tif {
            let path = dir.join(format!("{stem}.tif"));
            let bytes = geotiff::encode(a.nx, a.ny, a.x0, a.y0, a.dx, a.dy, &a.values, NODATA, crs)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            write_atomic(&path, |w| w.write_all(&bytes)).map_err(|e| cannot(&path, e))?;
        }
    }
    Ok(())
}

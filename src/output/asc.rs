//! ESRI ASCII grids of per-cell fields (the peak fields and deposit of a run,
//! `output::peaks`, and the maps of `repose collect`): writing one from a grid's values and
//! reading one back, through the format's one parser and writer (`scene::esri`, which the
//! scene's rasters read with), so that a run's grids read back as a scene's inputs.
//!
//! The grid is the model's: X, Y of the cell centres as in `final.csv` (the reference-plane
//! coordinates for RPθ, the horizontal coordinates of the bed point for the general model).
//! Square cells are written with `cellsize`; others with `dx` and `dy` (the extension that
//! GDAL reads). A 1D run is one row of square cells, centred on Y = 0.

use std::io::{self, Write};
use std::path::Path;

use super::{num, write_atomic};
use crate::scene::esri;
pub use crate::scene::esri::NODATA;
use crate::solver::grid::Grid;

/// A grid of values read from an ESRI ASCII file, rows from the south (j = 0 at the
/// smallest Y) as in the solver.
#[derive(Clone, Debug, PartialEq)]
pub struct AscGrid {
    pub nx: usize,
    pub ny: usize,
    pub x0: f64,
    pub y0: f64,
    pub dx: f64,
    pub dy: f64,
    /// `values[j * nx + i]`; no-data cells are NaN.
    pub values: Vec<f64>,
}

impl AscGrid {
    /// Same cells (count, corner and size to 1e-9 of a cell) as `other`.
    pub fn same_cells(&self, other: &AscGrid) -> bool {
        let close = |a: f64, b: f64, d: f64| (a - b).abs() <= 1e-9 * d.abs().max(1e-300);
        self.nx == other.nx
            && self.ny == other.ny
            && close(self.x0, other.x0, self.dx)
            && close(self.y0, other.y0, self.dy)
            && close(self.dx, other.dx, self.dx)
            && close(self.dy, other.dy, self.dy)
    }

    /// Writes this grid to `path` atomically.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        write_atomic(path, |w| write_grid(w, self))
    }

    /// Reads a grid written by [`AscGrid::write`], or any ESRI ASCII grid.
    pub fn read(path: &Path) -> Result<AscGrid, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        Self::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Parses the text of an ESRI ASCII grid (`scene::esri`, the parser of the scene's
    /// rasters: `xllcenter`, `cellsize` or `dx`/`dy`, counts checked against the data).
    pub fn parse(text: &str) -> Result<AscGrid, String> {
        let g = esri::parse(text).map_err(|e| match e.line {
            0 => e.message,
            n => format!("line {n}: {}", e.message),
        })?;
        Ok(AscGrid {
            nx: g.ncols,
            ny: g.nrows,
            x0: g.x0,
            y0: g.y0,
            dx: g.dx,
            dy: g.dy,
            values: g.values.iter().map(|v| v.unwrap_or(f64::NAN)).collect(),
        })
    }

    /// A grid with the solver grid's cells and these values (`values[g.idx(i, j)]`); in
    /// 1D one row of square cells of ΔX centred on Y = 0 (so that a GIS draws it to scale).
    pub fn of(g: &Grid, values: Vec<f64>) -> AscGrid {
        let (y0, dy) = if g.is_2d() {
            (g.y_min, g.dy)
        } else {
            (-0.5 * g.dx, g.dx)
        };
        AscGrid {
            nx: g.nx,
            ny: g.ny,
            x0: g.x_min,
            y0,
            dx: g.dx,
            dy,
            values,
        }
    }
}

fn write_grid(w: &mut dyn Write, a: &AscGrid) -> io::Result<()> {
    esri::write(w, a.nx, a.ny, (a.x0, a.y0), (a.dx, a.dy), &a.values, num)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_keeps_rows_from_the_south_and_both_cell_sizes() {
        let g = Grid::plane((0.0, 3.0), (-1.0, 1.0), 3, 4);
        let a = AscGrid::of(&g, (0..12).map(|k| k as f64 * 0.5).collect());
        let mut text = Vec::new();
        write_grid(&mut text, &a).unwrap();
        let text = String::from_utf8(text).unwrap();
        assert!(text.contains("dx 1\ndy 0.5\n"), "{text}");
        let b = AscGrid::parse(&text).unwrap();
        assert_eq!(a, b);
        assert!(
            AscGrid::parse("ncols 2\nnrows 1\ncellsize 1\n")
                .unwrap_err()
                .contains("xllcorner")
        );
    }

    /// A run's grid of non-square cells, written here, is a raster a scene can read
    /// (`scene::raster`): the same cells, extent and values, no-data as none.
    #[test]
    fn a_written_grid_reads_back_as_a_scene_raster() {
        let g = Grid::plane((0.0, 3.0), (-1.0, 1.0), 3, 4);
        let mut values: Vec<f64> = (0..12).map(|k| k as f64 * 0.25 - 1.0).collect();
        values[5] = f64::NAN;
        let a = AscGrid::of(&g, values.clone());
        let mut text = Vec::new();
        write_grid(&mut text, &a).unwrap();
        let r = crate::scene::raster::Raster::parse(&String::from_utf8(text).unwrap(), "peak.asc")
            .unwrap();
        assert_eq!((r.ncols, r.nrows, r.dx, r.dy), (3, 4, 1.0, 0.5));
        assert_eq!(r.extent(), ((0.0, 3.0), (-1.0, 1.0)));
        for (k, v) in values.iter().enumerate() {
            assert_eq!(r.values[k], v.is_finite().then_some(*v), "cell {k}");
        }
    }
}

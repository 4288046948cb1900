//! ESRI ASCII grids of per-cell fields (peak thickness, speed and pressure, the deposit),
//! in the frame of the run's grid: the model coordinates (X, Y), which for the general
//! model and a bed raster are the raster's own cells and georeferencing.

use std::io::{self, Write};

use crate::solver::Grid;

/// No-data value written in the header (no cell is ever no-data: dry cells hold 0).
pub const NODATA: f64 = -9999.0;

/// Writes `values` (row-major from the southern row, `grid.idx` order) as an ESRI ASCII grid
/// whose lower-left corner is (`x0`, `y0`). A grid whose cells are not square gets `dx` and
/// `dy` instead of `cellsize` (as GDAL reads and writes them).
pub fn write_asc(
    grid: &Grid,
    x0: f64,
    y0: f64,
    values: &[f64],
    w: &mut dyn Write,
) -> io::Result<()> {
    let dy = if grid.is_2d() { grid.dy } else { grid.dx };
    writeln!(w, "ncols {}", grid.nx)?;
    writeln!(w, "nrows {}", grid.ny)?;
    writeln!(w, "xllcorner {x0:?}")?;
    writeln!(w, "yllcorner {y0:?}")?;
    if (grid.dx - dy).abs() <= 1e-12 * grid.dx {
        writeln!(w, "cellsize {:?}", grid.dx)?;
    } else {
        writeln!(w, "dx {:?}", grid.dx)?;
        writeln!(w, "dy {dy:?}")?;
    }
    writeln!(w, "NODATA_value {NODATA}")?;
    for j in (0..grid.ny).rev() {
        let row: Vec<String> = (0..grid.nx)
            .map(|i| format!("{:?}", values[grid.idx(i, j)]))
            .collect();
        writeln!(w, "{}", row.join(" "))?;
    }
    Ok(())
}

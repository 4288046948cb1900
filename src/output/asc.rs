//! ESRI ASCII grids of per-cell fields (the peak fields and deposit of a run,
//! `output::peaks`, and the maps of `repose collect`): writing one from a grid's values and
//! reading one back. The one writer of Repose's grids.
//!
//! The grid is the model's: X, Y of the cell centres as in `final.csv` (the reference-plane
//! coordinates for RPθ, the horizontal coordinates of the bed point for the general model).
//! Square cells are written with `cellsize`; others with `dx` and `dy` (the extension that
//! GDAL reads). A 1D run is one row of square cells, centred on Y = 0.

use std::io::{self, Write};
use std::path::Path;

use super::{num, write_atomic};
use crate::solver::grid::Grid;

/// The value written for cells without data.
pub const NODATA: f64 = -9999.0;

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

    /// Reads a grid written by [`AscGrid::write`] (or any ESRI ASCII grid with
    /// `xllcorner`/`yllcorner` and `cellsize` or `dx`/`dy`).
    pub fn read(path: &Path) -> Result<AscGrid, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        Self::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Parses the text of an ESRI ASCII grid.
    pub fn parse(text: &str) -> Result<AscGrid, String> {
        let mut lines = text.lines().enumerate();
        let (mut nx, mut ny, mut x0, mut y0, mut dx, mut dy) = (None, None, None, None, None, None);
        let mut nodata = None;
        let mut first_data = None;
        for (n, line) in lines.by_ref() {
            let mut parts = line.split_whitespace();
            let (Some(key), Some(value)) = (parts.next(), parts.next()) else {
                continue;
            };
            let key = key.to_ascii_lowercase();
            if key.parse::<f64>().is_ok() {
                first_data = Some((n, line));
                break;
            }
            let v: f64 = value
                .parse()
                .map_err(|_| format!("line {}: expected a number after '{key}'", n + 1))?;
            match key.as_str() {
                "ncols" => nx = Some(v as usize),
                "nrows" => ny = Some(v as usize),
                "xllcorner" => x0 = Some(v),
                "yllcorner" => y0 = Some(v),
                "cellsize" => {
                    dx = Some(v);
                    dy = Some(v);
                }
                "dx" => dx = Some(v),
                "dy" => dy = Some(v),
                "nodata_value" => nodata = Some(v),
                _ => return Err(format!("line {}: unknown header '{key}'", n + 1)),
            }
        }
        let missing = |what: &str| format!("missing header '{what}'");
        let (nx, ny) = (nx.ok_or(missing("ncols"))?, ny.ok_or(missing("nrows"))?);
        let (x0, y0) = (
            x0.ok_or(missing("xllcorner"))?,
            y0.ok_or(missing("yllcorner"))?,
        );
        let (dx, dy) = (
            dx.ok_or(missing("cellsize"))?,
            dy.ok_or(missing("cellsize"))?,
        );
        let mut rows: Vec<Vec<f64>> = Vec::with_capacity(ny);
        for (n, line) in first_data.into_iter().chain(lines) {
            if line.trim().is_empty() {
                continue;
            }
            let row: Result<Vec<f64>, _> = line.split_whitespace().map(str::parse).collect();
            let row = row.map_err(|_| format!("line {}: expected numbers", n + 1))?;
            if row.len() != nx {
                return Err(format!(
                    "line {}: expected {nx} values, found {}",
                    n + 1,
                    row.len()
                ));
            }
            rows.push(row);
        }
        if rows.len() != ny {
            return Err(format!("expected {ny} rows, found {}", rows.len()));
        }
        let mut values = Vec::with_capacity(nx * ny);
        for row in rows.iter().rev() {
            values.extend(
                row.iter()
                    .map(|&v| if Some(v) == nodata { f64::NAN } else { v }),
            );
        }
        Ok(AscGrid {
            nx,
            ny,
            x0,
            y0,
            dx,
            dy,
            values,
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
    writeln!(w, "ncols {}", a.nx)?;
    writeln!(w, "nrows {}", a.ny)?;
    writeln!(w, "xllcorner {}", num(a.x0))?;
    writeln!(w, "yllcorner {}", num(a.y0))?;
    if (a.dx - a.dy).abs() <= 1e-12 * a.dx.abs() {
        writeln!(w, "cellsize {}", num(a.dx))?;
    } else {
        writeln!(w, "dx {}", num(a.dx))?;
        writeln!(w, "dy {}", num(a.dy))?;
    }
    writeln!(w, "NODATA_value {NODATA}")?;
    for j in (0..a.ny).rev() {
        let row = &a.values[j * a.nx..(j + 1) * a.nx];
        let mut line = String::with_capacity(row.len() * 8);
        for (i, &v) in row.iter().enumerate() {
            if i > 0 {
                line.push(' ');
            }
            line.push_str(&if v.is_finite() { num(v) } else { num(NODATA) });
        }
        writeln!(w, "{line}")?;
    }
    Ok(())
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
            AscGrid::parse("ncols 2\nnrows 1\n")
                .unwrap_err()
                .contains("xllcorner")
        );
    }
}

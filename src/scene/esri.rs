//! The ESRI ASCII grid format (`.asc`), read and written: the one parser and the one writer
//! of the rasters a scene reads (beds and masses, `scene::raster`) and of the grids a run
//! writes (peak fields, deposit, the maps of `repose collect`: `output::asc`), so that every
//! grid Repose writes reads back as an input.
//!
//! Header keys (any case, any order, one per line): `ncols`, `nrows`, `xllcorner` or
//! `xllcenter`, `yllcorner` or `yllcenter`, `cellsize` (square cells) or `dx` and `dy` (the
//! extension GDAL reads and writes for other cells), optional `NODATA_value`. Then `nrows`
//! lines of `ncols` finite numbers, the first being the northern row (largest y). With
//! `xllcenter` the point given is the centre of the lower-left cell, with `xllcorner` its
//! lower-left corner. The header's counts are checked against the data and never trusted
//! for an allocation (a damaged file is an error, not an out-of-memory abort). Every error
//! names its line (1-based; 0 for what is missing from the header).

use std::io::{self, Write};

/// The value written for cells without data.
pub const NODATA: f64 = -9999.0;

/// An ESRI ASCII grid: rows from the south, as the solver holds them.
#[derive(Clone, Debug, PartialEq)]
pub struct EsriGrid {
    pub ncols: usize,
    pub nrows: usize,
    /// Lower-left corner of the lower-left cell.
    pub x0: f64,
    pub y0: f64,
    /// Cell sizes (equal for `cellsize`).
    pub dx: f64,
    pub dy: f64,
    pub nodata: Option<f64>,
    /// `values[j * ncols + i]`, j = 0 the southern row; no-data cells are `None`.
    pub values: Vec<Option<f64>>,
}

/// An error in the text of a grid, at a line (0: not tied to one).
#[derive(Clone, Debug, PartialEq)]
pub struct EsriError {
    pub line: usize,
    pub message: String,
}

fn err(line: usize, message: String) -> EsriError {
    EsriError { line, message }
}

/// Parses the text of an ESRI ASCII grid.
pub fn parse(text: &str) -> Result<EsriGrid, EsriError> {
    let mut lines = text.lines().enumerate().map(|(n, l)| (n + 1, l));
    let (mut ncols, mut nrows, mut nodata) = (None, None, None);
    let (mut cellsize, mut dx, mut dy) = (None, None, None);
    let (mut x, mut y) = (None, None);
    let mut first_data = None;
    for (n, line) in lines.by_ref() {
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        let mut parts = t.split_whitespace();
        let key = parts.next().unwrap_or("").to_ascii_lowercase();
        if key.parse::<f64>().is_ok() || key == "nan" || key.starts_with('-') {
            first_data = Some((n, line));
            break;
        }
        let value = parts
            .next()
            .ok_or_else(|| err(n, format!("expected a value after the header key `{key}`")))?;
        if parts.next().is_some() {
            return Err(err(n, format!("expected one value after `{key}`")));
        }
        let num = || {
            value
                .parse::<f64>()
                .map_err(|_| err(n, format!("expected a number for `{key}`, found `{value}`")))
        };
        let size = || {
            let v = num()?;
            if !(v > 0.0 && v.is_finite()) {
                return Err(err(n, format!("expected {key} > 0, found {v}")));
            }
            Ok(v)
        };
        let count = || {
            value
                .parse::<usize>()
                .ok()
                .filter(|&v| v > 0)
                .ok_or_else(|| {
                    err(
                        n,
                        format!("expected a positive whole number for `{key}`, found `{value}`"),
                    )
                })
        };
        match key.as_str() {
            "ncols" => ncols = Some(count()?),
            "nrows" => nrows = Some(count()?),
            "xllcorner" => x = Some((num()?, false)),
            "xllcenter" => x = Some((num()?, true)),
            "yllcorner" => y = Some((num()?, false)),
            "yllcenter" => y = Some((num()?, true)),
            "cellsize" => cellsize = Some(size()?),
            "dx" => dx = Some(size()?),
            "dy" => dy = Some(size()?),
            "nodata_value" => nodata = Some(num()?),
            _ => {
                return Err(err(
                    n,
                    format!(
                        "unknown header key `{key}` (expected ncols, nrows, xllcorner, \
                         xllcenter, yllcorner, yllcenter, cellsize or dx and dy, or \
                         NODATA_value)"
                    ),
                ));
            }
        }
    }
    let missing = |what: &str| err(0, format!("the header has no `{what}`"));
    let ncols = ncols.ok_or_else(|| missing("ncols"))?;
    let nrows = nrows.ok_or_else(|| missing("nrows"))?;
    let (dx, dy) = match (cellsize, dx, dy) {
        (Some(c), None, None) => (c, c),
        (None, Some(dx), Some(dy)) => (dx, dy),
        (None, None, None) => return Err(missing("cellsize")),
        (None, _, _) => return Err(missing("dx and dy (both)")),
        (Some(_), _, _) => {
            return Err(err(
                0,
                "the header has both `cellsize` and `dx`/`dy`".into(),
            ));
        }
    };
    let (x, xc) = x.ok_or_else(|| missing("xllcorner or xllcenter"))?;
    let (y, yc) = y.ok_or_else(|| missing("yllcorner or yllcenter"))?;
    let x0 = if xc { x - 0.5 * dx } else { x };
    let y0 = if yc { y - 0.5 * dy } else { y };
    let mut rows: Vec<Vec<Option<f64>>> = Vec::with_capacity(nrows.min(1 << 16));
    let mut last_line = 0;
    for (n, line) in first_data.into_iter().chain(lines) {
        last_line = n;
        if line.trim().is_empty() {
            continue;
        }
        if rows.len() == nrows {
            return Err(err(n, format!("expected {nrows} rows of data, found more")));
        }
        let mut row = Vec::with_capacity(ncols.min(1 << 16));
        for (c, tok) in line.split_whitespace().enumerate() {
            let v: f64 = tok.parse().map_err(|_| {
                err(
                    n,
                    format!("expected a number in column {}, found `{tok}`", c + 1),
                )
            })?;
            if !v.is_finite() {
                return Err(err(
                    n,
                    format!(
                        "expected a finite number in column {}, found `{tok}`",
                        c + 1
                    ),
                ));
            }
            row.push(if nodata == Some(v) { None } else { Some(v) });
        }
        if row.len() != ncols {
            return Err(err(
                n,
                format!("expected {ncols} values in this row, found {}", row.len()),
            ));
        }
        rows.push(row);
    }
    if rows.len() != nrows {
        return Err(err(
            last_line,
            format!("expected {nrows} rows of data, found {}", rows.len()),
        ));
    }
    rows.reverse();
    Ok(EsriGrid {
        ncols,
        nrows,
        x0,
        y0,
        dx,
        dy,
        nodata,
        values: rows.into_iter().flatten().collect(),
    })
}

/// Writes a grid of `ncols` × `nrows` cells from (`x0`, `y0`) of `dx` × `dy` (`cellsize`
/// when they are equal), `values[j * ncols + i]` from the south, a value that is not finite
/// as [`NODATA`]; numbers as `fmt` writes them.
pub fn write(
    w: &mut dyn Write,
    ncols: usize,
    nrows: usize,
    (x0, y0): (f64, f64),
    (dx, dy): (f64, f64),
    values: &[f64],
    fmt: fn(f64) -> String,
) -> io::Result<()> {
    writeln!(w, "ncols {ncols}")?;
    writeln!(w, "nrows {nrows}")?;
    writeln!(w, "xllcorner {}", fmt(x0))?;
    writeln!(w, "yllcorner {}", fmt(y0))?;
    if (dx - dy).abs() <= 1e-12 * dx.abs() {
        writeln!(w, "cellsize {}", fmt(dx))?;
    } else {
        writeln!(w, "dx {}", fmt(dx))?;
        writeln!(w, "dy {}", fmt(dy))?;
    }
    writeln!(w, "NODATA_value {NODATA}")?;
    let nodata = fmt(NODATA);
    for j in (0..nrows).rev() {
        let row = &values[j * ncols..(j + 1) * ncols];
        let mut line = String::with_capacity(row.len() * 8);
        for (i, &v) in row.iter().enumerate() {
            if i > 0 {
                line.push(' ');
            }
            if v.is_finite() {
                line.push_str(&fmt(v));
            } else {
                line.push_str(&nodata);
            }
        }
        writeln!(w, "{line}")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_grids_read_back_with_either_cell_form_and_registration() {
        for (dx, dy) in [(0.5, 0.5), (1.0, 0.25)] {
            let values = [1.0, f64::NAN, 3.5, -2.0, 5.0, 6.0];
            let mut text = Vec::new();
            write(&mut text, 3, 2, (10.0, -1.0), (dx, dy), &values, |v| {
                format!("{v}")
            })
            .unwrap();
            let text = String::from_utf8(text).unwrap();
            let g = parse(&text).unwrap();
            assert_eq!(
                (g.ncols, g.nrows, g.x0, g.y0, g.dx, g.dy),
                (3, 2, 10.0, -1.0, dx, dy)
            );
            let back: Vec<f64> = g.values.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
            for (a, b) in values.iter().zip(&back) {
                assert!(a == b || (a.is_nan() && b.is_nan()), "{a} {b}\n{text}");
            }
            // xllcenter names the centre of the lower-left cell.
            let c = text
                .replace("xllcorner 10", &format!("xllcenter {}", 10.0 + 0.5 * dx))
                .replace("yllcorner -1", &format!("yllcenter {}", -1.0 + 0.5 * dy));
            let h = parse(&c).unwrap();
            assert_eq!((h.x0, h.y0), (10.0, -1.0), "{c}");
        }
    }

    #[test]
    fn cell_sizes_are_one_form_or_the_other() {
        let base = "ncols 1\nnrows 1\nxllcorner 0\nyllcorner 0\n";
        for (head, what) in [
            ("dx 1\n", "dx and dy"),
            ("cellsize 1\ndx 1\ndy 1\n", "both"),
            ("", "cellsize"),
            ("dx 0\ndy 1\n", "dx > 0"),
        ] {
            let e = parse(&format!("{base}{head}1\n")).unwrap_err();
            assert!(e.message.contains(what), "{head}: {e:?}");
        }
    }
}

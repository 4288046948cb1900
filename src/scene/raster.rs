//! Rasters: beds and initial masses from real grids, ESRI ASCII (`.asc`, the format in
//! `scene::esri`, shared with the grids a run writes, so a run's outputs read back as
//! inputs) or GeoTIFF (`scene::geotiff`), with their CRS. Every error names the file and the
//! line.

use std::path::Path;

use super::esri::EsriGrid;

/// A raster read from a file: its grid of values (`EsriGrid`, whatever the file's format:
/// the size, the lower-left corner, the cell sizes, the values row-major from the southern
/// row, `None` where there is no data), which it reads as its own fields (`r.ncols`,
/// `r.values`), the file it came from and its CRS.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster {
    pub file: String,
    pub grid: EsriGrid,
    /// Its CRS: a GeoTIFF's EPSG GeoKeys, or the `.prj` beside an ESRI grid (`scene::crs`).
    pub crs: Option<super::crs::Crs>,
}

impl std::ops::Deref for Raster {
    type Target = EsriGrid;

    fn deref(&self) -> &EsriGrid {
        &self.grid
    }
}

/// An error in a raster file: `file:line: message`, or `file: message`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}{}: {message}", super::locate::place(*.line, None))]
pub struct RasterError {
    pub file: String,
    /// 1-based; 0 when not tied to a line.
    pub line: usize,
    pub message: String,
}

impl RasterError {
    /// The file `file` could not be read at all.
    pub(super) fn unread(file: &str, e: &std::io::Error) -> RasterError {
        RasterError {
            file: file.into(),
            line: 0,
            message: format!("cannot read the raster: {e}"),
        }
    }
}

impl Raster {
    /// Reads a raster file: ESRI ASCII, or GeoTIFF for `.tif`/`.tiff` ([`super::geotiff`]).
    pub fn load(path: &Path) -> Result<Raster, RasterError> {
        if path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("tif") || e.eq_ignore_ascii_case("tiff"))
        {
            return super::geotiff::load(path);
        }
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| RasterError::unread(&file, &e))?;
        let mut r = Self::parse(&text, &file)?;
        // A `.prj` beside the grid (GDAL's and ArcGIS's convention) gives its CRS.
        if let Ok(prj) = std::fs::read_to_string(path.with_extension("prj")) {
            r.crs = Some(super::crs::Crs::from_prj(&prj));
        }
        Ok(r)
    }

    /// Parses raster text (`scene::esri`); `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Raster, RasterError> {
        let g = super::esri::parse(text).map_err(|e| RasterError {
            file: file.to_string(),
            line: e.line,
            message: e.message,
        })?;
        Ok(Raster {
            file: file.to_string(),
            grid: g,
            crs: None,
        })
    }

    /// The value of cell (i, j), j = 0 the southern row.
    pub fn value(&self, i: usize, j: usize) -> Option<f64> {
        self.values[j * self.ncols + i]
    }

    /// The data line (1-based) of row j, for messages: header lines are not counted.
    pub fn row_label(&self, j: usize) -> String {
        format!("row {} from the top", self.nrows - j)
    }

    /// (x, y) extent: ((x_min, x_max), (y_min, y_max)).
    pub fn extent(&self) -> ((f64, f64), (f64, f64)) {
        let (w, h) = (self.ncols as f64 * self.dx, self.nrows as f64 * self.dy);
        ((self.x0, self.x0 + w), (self.y0, self.y0 + h))
    }

    /// Bilinear interpolation between cell centres (clamped to the outer half cells);
    /// `None` outside the raster or next to a no-data cell.
    pub fn sample(&self, x: f64, y: f64) -> Option<f64> {
        let ((xa, xb), (ya, yb)) = self.extent();
        if !(x >= xa && x <= xb && y >= ya && y <= yb) {
            return None;
        }
        let fx = ((x - self.x0) / self.dx - 0.5).clamp(0.0, (self.ncols - 1) as f64);
        let fy = ((y - self.y0) / self.dy - 0.5).clamp(0.0, (self.nrows - 1) as f64);
        let (i, j) = (
            (fx.floor() as usize).min(self.ncols.saturating_sub(2)),
            (fy.floor() as usize).min(self.nrows.saturating_sub(2)),
        );
        let (tx, ty) = (fx - i as f64, fy - j as f64);
        let i1 = (i + 1).min(self.ncols - 1);
        let j1 = (j + 1).min(self.nrows - 1);
        let v00 = self.value(i, j)?;
        let v10 = self.value(i1, j)?;
        let v01 = self.value(i, j1)?;
        let v11 = self.value(i1, j1)?;
        Some((1.0 - ty) * ((1.0 - tx) * v00 + tx * v10) + ty * ((1.0 - tx) * v01 + tx * v11))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "ncols 3\nnrows 2\nxllcorner 1.0\nyllcorner -1\ncellsize 0.5\n\
                        NODATA_value -9999\n1 2 3\n4 5 -9999\n";

    #[test]
    fn reads_header_rows_and_nodata() {
        let r = Raster::parse(GOOD, "t.asc").unwrap();
        assert_eq!((r.ncols, r.nrows, r.x0, r.y0), (3, 2, 1.0, -1.0));
        // The first data line is the northern row.
        assert_eq!(r.value(0, 1), Some(1.0));
        assert_eq!(r.value(0, 0), Some(4.0));
        assert_eq!(r.value(2, 0), None);
        assert_eq!(r.extent(), ((1.0, 2.5), (-1.0, 0.0)));
    }

    #[test]
    fn center_registration_shifts_by_half_a_cell() {
        let t = GOOD
            .replace("xllcorner 1.0", "xllcenter 1.25")
            .replace("yllcorner -1", "YLLCENTER -0.75");
        let r = Raster::parse(&t, "t.asc").unwrap();
        assert_eq!((r.x0, r.y0), (1.0, -1.0));
    }

    #[test]
    fn bilinear_sampling_hits_cell_centres() {
        let r = Raster::parse(GOOD, "t.asc").unwrap();
        assert_eq!(r.sample(1.25, -0.25), Some(1.0));
        assert_eq!(r.sample(1.5, -0.25), Some(1.5));
        assert_eq!(r.sample(1.25, -0.5), Some(2.5));
        assert_eq!(r.sample(3.0, 0.0), None);
        assert_eq!(r.sample(2.4, -0.9), None, "next to the no-data cell");
    }

    #[test]
    fn errors_name_the_line() {
        let cases = [
            (GOOD.replace("ncols 3", "ncol 3"), 1, "unknown header key"),
            (GOOD.replace("cellsize 0.5", "dx 0.5"), 0, "dx and dy"),
            (
                GOOD.replace("cellsize 0.5", "cellsize x"),
                5,
                "expected a number",
            ),
            (GOOD.replace("4 5 -9999", "4 5"), 8, "expected 3 values"),
            (GOOD.replace("1 2 3", "1 NaN 3"), 7, "finite"),
            (GOOD.replace("4 5 -9999\n", ""), 7, "expected 2 rows"),
            (GOOD.replace("1 2 3", "1 2 3\n7 8 9"), 9, "found more"),
            (GOOD.replace("ncols 3\n", ""), 0, "no `ncols`"),
        ];
        for (text, line, what) in cases {
            let e = Raster::parse(&text, "bed.asc").unwrap_err();
            assert_eq!(e.line, line, "{e}");
            assert!(e.message.contains(what), "{e}");
            assert!(e.to_string().starts_with("bed.asc"), "{e}");
        }
    }
}

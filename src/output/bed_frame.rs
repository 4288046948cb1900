//! RPθ grids on the bed raster's cells, so that a GIS lays a run's peak fields and deposit
//! over the DEM it came from (issue 23): an RPθ run's cells are in the reference plane's
//! coordinates (X, Y), the abscissa X of the plane point under each cell (eq. 5: x = X −
//! Z sinθ, z = z0 + X tanθ + Z cosθ), which are not the DEM's x, y.
//!
//! For each raster cell, of centre (x, y) and bed elevation z, the bed point is over the
//! plane point X = cos²θ x + sinθ cosθ (z − z0) (eq. 5 solved for X, with Z the distance
//! from the plane), and the field's value there is the bilinear interpolation of the run's
//! cell values at (X, y), between cell centres (clamped to the outer half cells); raster
//! cells without data, or whose X, y fall outside the run's domain, get no data. Values are
//! as the run has them (H normal to the reference plane, speeds in its frame).

use super::asc::AscGrid;
use crate::physics::reference_plane::ReferencePlane;
use crate::scene::raster::Raster;
use crate::solver::grid::Grid;

/// The bed raster of an RPθ scene and its reference plane.
#[derive(Clone, Debug)]
pub struct BedFrame {
    pub raster: Raster,
    pub plane: ReferencePlane,
}

impl BedFrame {
    /// The run's field `values` (on `g`, 2D) on the raster's cells.
    pub fn resample(&self, g: &Grid, values: &[f64]) -> AscGrid {
        let r = &self.raster;
        let p = &self.plane;
        let mut out = Vec::with_capacity(r.ncols * r.nrows);
        for j in 0..r.nrows {
            let y = r.y0 + (j as f64 + 0.5) * r.dy;
            for i in 0..r.ncols {
                let x = r.x0 + (i as f64 + 0.5) * r.dx;
                let v = r.value(i, j).map_or(f64::NAN, |z| {
                    let xm = p.cos * p.cos * x + p.sin * p.cos * (z - p.z0);
                    bilinear(g, values, xm, y)
                });
                out.push(v);
            }
        }
        AscGrid {
            nx: r.ncols,
            ny: r.nrows,
            x0: r.x0,
            y0: r.y0,
            dx: r.dx,
            dy: r.dy,
            values: out,
        }
    }
}

/// `values` (cell centres of `g`) at (x, y): bilinear between centres, clamped to the outer
/// half cells; NaN outside the domain.
fn bilinear(g: &Grid, values: &[f64], x: f64, y: f64) -> f64 {
    if !(x >= g.x_min && x <= g.x_max && y >= g.y_min && y <= g.y_max) {
        return f64::NAN;
    }
    let at = |t: f64, lo: f64, d: f64, n: usize| {
        let f = ((t - lo) / d - 0.5).clamp(0.0, (n - 1) as f64);
        let k = (f.floor() as usize).min(n.saturating_sub(2));
        (k, (k + 1).min(n - 1), f - k as f64)
    };
    let (i0, i1, tx) = at(x, g.x_min, g.dx, g.nx);
    let (j0, j1, ty) = at(y, g.y_min, g.dy, g.ny);
    let v = |i: usize, j: usize| values[g.idx(i, j)];
    (1.0 - ty) * ((1.0 - tx) * v(i0, j0) + tx * v(i1, j0))
        + ty * ((1.0 - tx) * v(i0, j1) + tx * v(i1, j1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::esri::EsriGrid;

    /// A bed on a 30° plane raised by z0, sampled on a raster: a field linear in X comes
    /// back at each raster cell as its value at the X that eq. (5) gives for the cell's bed
    /// point, and a raster cell beyond the domain has no data.
    #[test]
    fn a_field_linear_in_x_comes_back_at_the_bed_points_abscissa() {
        let plane = ReferencePlane::new(30f64.to_radians()).through(0.4);
        let (ncols, nrows, dx, dy) = (6, 3, 0.5, 0.4);
        let bed = |x: f64| 0.4 + x * plane.tan - 0.3; // 0.3 below the plane (vertically)
        let mut values = Vec::new();
        for _ in 0..nrows {
            for i in 0..ncols {
                values.push(Some(bed((i as f64 + 0.5) * dx)));
            }
        }
        let raster = Raster {
            file: "bed.asc".into(),
            grid: EsriGrid {
                ncols,
                nrows,
                x0: 0.0,
                y0: -0.6,
                dx,
                dy,
                nodata: None,
                values,
            },
            crs: None,
        };
        let g = Grid::plane((-1.0, 2.5), (-0.6, 0.6), 70, 3);
        let field: Vec<f64> = (0..g.cells()).map(|k| 2.0 + 3.0 * g.x(k % g.nx)).collect();
        let a = BedFrame { raster, plane }.resample(&g, &field);
        assert_eq!((a.nx, a.ny, a.x0, a.dx, a.dy), (6, 3, 0.0, 0.5, 0.4));
        for i in 0..ncols {
            let x = (i as f64 + 0.5) * dx;
            let z = bed(x);
            // The plane point X whose normal passes through (x, z), from eq. (5).
            let xm = plane.cos * plane.cos * x + plane.sin * plane.cos * (z - plane.z0);
            let (xb, zb) = plane.to_cartesian(xm, (z - plane.elevation(xm, 0.0)) / plane.cos);
            assert!(
                (xb - x).abs() < 1e-12 && (zb - z).abs() < 1e-12,
                "{xb} {zb}"
            );
            let v = a.values[ncols + i];
            if xm <= 2.5 - 0.025 {
                assert!((v - (2.0 + 3.0 * xm)).abs() < 1e-12, "cell {i}: {v}");
            } else {
                assert!(v.is_nan() || (v - (2.0 + 3.0 * 2.475)).abs() < 1e-12, "{v}");
            }
        }
    }
}

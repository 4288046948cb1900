//! Output files: per-cell CSV (`final.csv`, snapshots), ParaView files ([`vtk`]), ESRI ASCII
//! grids ([`asc`]) of the peak fields ([`peaks`]) and the diagnostics table, written
//! atomically (to a temporary file renamed into place), so that an interrupted run never
//! leaves a half-written file under the final name.

pub mod asc;
pub mod bed_frame;
pub mod checkpoint;
#[cfg(feature = "gui")]
pub mod clip;
pub mod colormap;
pub mod peaks;
pub mod record;
pub mod vtk;

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use crate::solver::Solver;

/// Header of the per-cell CSV files.
pub const CELLS_HEADER: &str = "x,y,b,h,u,v,eta,J,C,moving";

/// Writes `path` through a temporary file in the same folder.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = path.with_file_name(format!(".{name}.partial"));
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp)?);
        fill(&mut w)?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()
    })();
    match result {
        Ok(()) => std::fs::rename(&tmp, path),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// A number in the shortest form that reads back to the same value.
pub fn num(v: f64) -> String {
    if v == 0.0 || (1e-4..1e7).contains(&v.abs()) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Writes one row per cell: model coordinates X, Y (the horizontal coordinates of the
/// reference-plane point, or of the bed point for the general model), bed elevation
/// (b = B̄ + cosθ B̃, or B), thickness H, velocity (U, V) (U′ for the general model),
/// free-surface elevation (η = B̄ + cosθ (B̃ + H), or B + cH, eq. 30), the J and C of the last
/// step, and 1 where the cell moved in the last step.
pub fn write_cells(s: &Solver, w: &mut dyn Write) -> io::Result<()> {
    writeln!(w, "{CELLS_HEADER}")?;
    let g = &s.grid;
    for j in 0..g.ny {
        for i in 0..g.nx {
            let k = g.idx(i, j);
            let (x, y) = (g.x(i), g.y(j));
            let h = s.state.h[k];
            let (u, v) = s.state.velocity(k);
            let (b, eta) = (s.point(i, j, 0.0).1, s.point(i, j, h).1);
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{}",
                num(x),
                num(y),
                num(b),
                num(h),
                num(u),
                num(v),
                num(eta),
                num(s.jacobian[k]),
                num(s.correction[k]),
                s.moving[k]
            )?;
        }
    }
    Ok(())
}

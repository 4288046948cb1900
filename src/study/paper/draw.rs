//! Small builders the tests' figures share: a line series, a chart with its labels, a row's
//! thickness profile, a map of a 2D state's cells and the maps of a 2D test's runs.

use std::path::{Path, PathBuf};

use super::{ByCorrection, RunName, cells_at, read};
use crate::physics::correction::Correction;
use crate::study::figures::{Chart, Map, Series, write_map};
use crate::study::folder::Cells;

/// A line: label, colour index, dashed or not, points.
pub fn series(label: String, colour: usize, dashed: bool, points: Vec<(f64, f64)>) -> Series {
    Series {
        label,
        points,
        colour,
        dashed,
    }
}

/// (X, H) of row `j`.
pub fn profile(c: &Cells, j: usize) -> Vec<(f64, f64)> {
    let nx = c.nx();
    (j * nx..(j + 1) * nx).map(|k| (c.x[k], c.h[k])).collect()
}

/// The centre-line profiles of one run per correction at three output times, a colour per
/// run, the middle time dashed; `model` names them in the legend (`RP35` → `RP35-J, t = …`).
pub fn profiles_at(
    dir: &Path,
    runs: &[Correction],
    times: [f64; 3],
    model: &str,
) -> Result<Vec<Series>, String> {
    let mut s = Vec::new();
    for (n, &c) in runs.iter().enumerate() {
        let r = read(dir, ByCorrection(c))?;
        for (k, t) in times.into_iter().enumerate() {
            let cells = cells_at(&r, t)?;
            s.push(series(
                format!("{model}-{}, t = {t} s", c.label()),
                n,
                k == 1,
                profile(&cells, cells.centre_row()),
            ));
        }
    }
    Ok(s)
}

/// The final thickness profile (row 0) of each run, a colour each in the order given, with
/// its label.
pub fn final_profiles<R: RunName>(
    dir: &Path,
    runs: impl IntoIterator<Item = (R, String)>,
) -> Result<Vec<Series>, String> {
    let mut s = Vec::new();
    for (n, (run, label)) in runs.into_iter().enumerate() {
        let r = read(dir, run)?.final_cells()?;
        s.push(series(label, n, false, profile(&r, 0)));
    }
    Ok(s)
}

/// Thickness profiles, H (m) against X (m), over `x` = (from, to).
pub fn profiles_chart(title: &str, s: Vec<Series>, x: (f64, f64)) -> Chart {
    Chart {
        x_range: Some(x),
        ..chart(title, "X (m)", "H (m)", s)
    }
}

/// A chart over the whole range of its series.
pub fn chart(title: &str, x: &str, y: &str, s: Vec<Series>) -> Chart {
    Chart {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series: s,
        x_range: None,
        y_range: None,
    }
}

/// A map of `values` on the cells of `c`, blank where the value is below 1e-6.
pub fn map_of(title: &str, label: &str, c: &Cells, values: Vec<f64>) -> Map {
    let (dx, dy) = c.cell_size();
    let (nx, ny) = (c.nx(), c.ny());
    Map {
        title: title.into(),
        x_label: "X (m)".into(),
        y_label: "Y (m)".into(),
        value_label: label.into(),
        nx,
        ny,
        extent: (
            (c.x[0] - dx / 2.0, c.x[nx - 1] + dx / 2.0),
            (c.y[0] - dy / 2.0, c.y[c.len() - 1] + dy / 2.0),
        ),
        values,
        blank_below: 1e-6,
        window: None,
    }
}

/// What a map shows of a state.
#[derive(Clone, Copy)]
pub enum Field {
    /// H (m).
    Thickness,
    /// |Q| = H|U| (m²/s).
    Discharge,
}

/// Maps of a 2D test's runs at one output time, one file per run:
/// `out/figures/<id>-<run>.png` (and SVG).
pub struct Maps<'a> {
    pub id: &'a str,
    pub t: f64,
    pub title: &'a str,
    pub field: Field,
    /// The part drawn, None for all of it.
    pub window: Option<((f64, f64), (f64, f64))>,
}

impl Maps<'_> {
    /// Draws the runs (run, legend) found under `dir` into `out/figures/`.
    pub fn draw(
        &self,
        dir: &Path,
        out: &Path,
        runs: &[(impl RunName, &str)],
    ) -> Result<Vec<PathBuf>, String> {
        let mut files = Vec::new();
        for &(run, label) in runs {
            let c = cells_at(&read(dir, run)?, self.t)?;
            let (values, what) = match self.field {
                Field::Discharge => (
                    (0..c.len())
                        .map(|k| c.h[k] * c.u[k].hypot(c.v[k]))
                        .collect(),
                    "|Q| = H|U| (m²/s)",
                ),
                Field::Thickness => (c.h.clone(), "H (m)"),
            };
            let mut m = map_of(&format!("{}: {label}", self.title), what, &c, values);
            m.window = self.window;
            let stem = out
                .join("figures")
                .join(format!("{}-{}", self.id, run.folder()));
            files.extend(write_map(&stem, &m)?);
        }
        Ok(files)
    }
}

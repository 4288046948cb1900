//! Test 5 (§5.5, Figs. 23, 24): a 2D parabola on a 45° plane (RP45), δ0 = 37°: only RP45-J
//! keeps the rear at rest.

use std::path::{Path, PathBuf};

use super::ByCorrection as Run;
use super::RunName;
use super::draw::{Field, Maps};
use super::said::test5 as said;
use super::{Spec, Test, cells_at, pick, read, set_correction};
use crate::physics::correction::Correction::{J, NC};
use crate::study::claims::{Claim, Verdict};
use crate::study::folder::RunFolder;
use crate::study::measure;

const SCENE: &str = "test5-parabola-45-2d.ron";

pub fn test(quick: bool) -> Test {
    let cells = pick(quick, "cells=240x160", "cells=480x320");
    Test {
        id: "test5",
        title: "Test 5: a 2D parabola on a 45° plane (RP45)",
        specs: [J, NC]
            .into_iter()
            .map(|c| {
                Spec::new(
                    Run(c),
                    SCENE,
                    &[cells, &set_correction(c), "output_every=0.1"],
                    0.5,
                )
            })
            .collect(),
        texts: vec![],
        views: vec![Run(J).folder(), Run(NC).folder()],
        judge,
        figures,
    }
}

/// X of the last wet cell (H > 1e-6) of the centre row at output time t.
fn centre_rear(r: &RunFolder, t: f64) -> Result<f64, String> {
    let c = cells_at(r, t)?;
    Ok(measure::wet_ends(&c, c.centre_row(), 1e-6).1)
}

fn judge(dir: &Path) -> Vec<Claim> {
    vec![said::REAR.judged(|| {
        let times = [0.1, 0.2, 0.3, 0.5];
        let rears = |c| -> Result<Vec<f64>, String> {
            let r = read(dir, Run(c))?;
            times.iter().map(|&t| centre_rear(&r, t)).collect()
        };
        let (j, nc) = (rears(J)?, rears(NC)?);
        let r = read(dir, Run(J))?;
        let x0 = r.diagnostics[0].x_max_wet;
        let dx = r.final_cells()?.cell_size().0;
        let f = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        // J: adjusts by a few cells within 0.1 s (only the centre line of the rim is below
        // 37°), then stays within two cells; NC keeps climbing, much further.
        let j_settles = j[1..].iter().all(|x| (x - j[1]).abs() <= 2.0 * dx + 1e-9);
        let nc_climbs = nc.windows(2).all(|w| w[1] > w[0]);
        let ok = j_settles && nc_climbs && nc[3] - x0 > 2.5 * (j[3] - x0);
        Ok((
            format!(
                "rear X (initial {x0:.3}) at t = 0.1, 0.2, 0.3, 0.5 s: J {}; NC {}",
                f(&j),
                f(&nc)
            ),
            Verdict::of(ok),
        ))
    })]
}

fn figures(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, String> {
    Maps {
        id: "test5",
        t: 0.5,
        title: "Test 5, δ0 = 37°, t = 0.5 s (cf. Fig. 24)",
        field: Field::Thickness,
        window: Some(((12.0, 23.0), (-3.5, 3.5))),
    }
    .draw(dir, out, &[(Run(J), "RP45-J"), (Run(NC), "RP45-NC")])
}

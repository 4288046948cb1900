//! Test 7 (§5.7, Figs. 27–29): Pouliquen & Forterre's cap on 23° (RP23, Pouliquen): the
//! front of RP23-J ahead of RP23-NC's, RP23-Mixed like NC.

use std::path::{Path, PathBuf};

use super::ByCorrection as Run;
use super::RunName;
use super::draw::{profiles_at, profiles_chart};
use super::said::test7 as said;
use super::{Spec, Test, cells_at, pick, read, set_correction};
use crate::physics::correction::Correction::{self, J, Mixed, NC};
use crate::study::claims::{Claim, Verdict};
use crate::study::figures::write_chart;
use crate::study::measure;

const SCENE: &str = "test7-pouliquen-cap-23.ron";

/// The three runs, to 1.5 s.
const RUNS: [Correction; 3] = [NC, J, Mixed];

pub fn test(quick: bool) -> Test {
    let cells = pick(quick, "cells=240x75", "cells=960x300");
    Test {
        id: "test7",
        title: "Test 7: Pouliquen & Forterre's cap on 23° (RP23, Pouliquen)",
        specs: RUNS
            .into_iter()
            .map(|c| Spec::new(Run(c), SCENE, &[cells, &set_correction(c)], 1.5))
            .collect(),
        texts: vec![],
        views: vec![Run(J).folder()],
        judge,
        figures,
    }
}

fn judge(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    v.push(said::FRONT.judged(|| {
        let mut rows = Vec::new();
        for t in [0.5, 1.0, 1.5] {
            let mut f = Vec::new();
            for c in RUNS {
                let cells = cells_at(&read(dir, Run(c))?, t)?;
                f.push(measure::wet_extent(&cells, 1e-4).0);
            }
            rows.push((t, f));
        }
        let ok = rows
            .iter()
            .all(|(_, f)| f[1] < f[0] && (f[2] - f[0]).abs() < (f[1] - f[0]).abs());
        let list: Vec<String> = rows
            .iter()
            .map(|(t, f)| format!("t = {t}: NC {:.3}, J {:.3}, Mixed {:.3}", f[0], f[1], f[2]))
            .collect();
        Ok((
            format!("fronts (X, H > 0.1 mm) {}", list.join("; ")),
            Verdict::of(ok),
        ))
    }));
    v.push(said::EXPERIMENT.no_data("experimental data not available here"));
    v
}

fn figures(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, String> {
    let s = profiles_at(dir, &RUNS, [0.5, 1.0, 1.5], "RP23")?;
    let title = "Test 7: centre-line profiles, dashed t = 1 s (cf. Fig. 29; no experimental data)";
    let ch = profiles_chart(title, s, (-0.92, 0.05));
    write_chart(&out.join("figures").join("test7-profiles"), &ch)
}

//! Test 4 (§5.4, Figs. 21, 22): Viroulet's granular release on 35° (RP35, Pouliquen). The
//! first stages (J ahead, NC and Mixed* together) and the run-out, which has no data here.

use std::path::{Path, PathBuf};

use super::ByCorrection as Run;
use super::draw::{profiles_at, profiles_chart};
use super::said::test4 as said;
use super::{Spec, Test, read, set_correction, stop};
use crate::physics::correction::Correction::{self, J, MixedStar, NC};
use crate::study::claims::{Claim, Verdict};
use crate::study::figures::write_chart;
use crate::study::folder::Cells;
use crate::study::measure;

const SCENE: &str = "test4-viroulet-35.ron";

/// The three runs, to 3 s.
const RUNS: [Correction; 3] = [NC, J, MixedStar];

pub fn test() -> Test {
    Test {
        id: "test4",
        title: "Test 4: Viroulet's granular release on 35° (RP35, Pouliquen)",
        specs: RUNS
            .into_iter()
            .map(|c| Spec::new(Run(c), SCENE, &[&set_correction(c)], 3.0))
            .collect(),
        texts: vec![],
        views: vec![],
        judge,
        figures,
    }
}

fn judge(dir: &Path) -> Vec<Claim> {
    let mut v = vec![said::RUNOUT.judged(|| {
        let mut parts = Vec::new();
        let mut fronts = Vec::new();
        for c in RUNS {
            let r = read(dir, Run(c))?;
            let left = r.record.outflow / r.diagnostics[0].mass;
            let front = measure::wet_extent(&r.final_cells()?, 1e-3).0;
            let f = if front.is_nan() {
                "no cell above 1 mm".to_string()
            } else {
                format!("front (H > 1 mm) X = {front:.3}")
            };
            parts.push(format!(
                "{}: {}, {:.0} % of the mass out of the domain, {f}",
                c.label(),
                stop(&r),
                100.0 * left
            ));
            fronts.push((front, left));
        }
        let deposits = fronts.iter().all(|f| f.1 < 0.01 && f.0.is_finite());
        let mut measured = parts.join("; ");
        if !deposits {
            measured.push_str(" (no deposit forms on this scene's plane)");
        }
        // The deposits of Fig. 22 lie on the floor after the plane, whose place and shape
        // the paper does not give (a tank 2.20 m long; the plane's length is not stated,
        // nor found in Viroulet et al. 2014): nothing to judge the run-out on.
        measured.push_str(
            "; the floor after the plane, where the paper's deposits form, is not given \
             (tank 2.20 m long, plane length not stated)",
        );
        Ok((measured, Verdict::NoData))
    })];
    v.push(said::J_AHEAD.judged(|| {
        let front = |c| -> Result<f64, String> {
            Ok(measure::wet_extent(&read(dir, Run(c))?.snapshot(0.4)?, 1e-3).0)
        };
        let (nc, ms, j) = (front(NC)?, front(MixedStar)?, front(J)?);
        Ok((
            format!("t = 0.4 s, front (H > 1 mm): NC X = {nc:.3}, Mixed* {ms:.3}, J {j:.3}"),
            Verdict::of(j < nc.min(ms)),
        ))
    }));
    v.push(said::NC_MIXEDSTAR.judged(|| {
        let nc = read(dir, Run(NC))?.snapshot(0.4)?;
        let ms = read(dir, Run(MixedStar))?.snapshot(0.4)?;
        let j = read(dir, Run(J))?.snapshot(0.4)?;
        let diff = |a: &Cells, b: &Cells| {
            a.h.iter()
                .zip(&b.h)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
        };
        let hmax = nc.h.iter().copied().fold(0.0, f64::max);
        let (d, dj) = (diff(&nc, &ms), diff(&nc, &j));
        Ok((
            format!(
                "t = 0.4 s: max |H_NC − H_Mixed*| = {d:.2e} m ({:.1} % of max H; J differs from NC by {dj:.2e} m)",
                100.0 * d / hmax
            ),
            Verdict::of(d <= 1e-3 * hmax),
        ))
    }));
    v.push(said::EXPERIMENT.no_data("experimental data not available here"));
    v
}

fn figures(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, String> {
    let s = profiles_at(dir, &RUNS, [0.1, 0.2, 0.4], "RP35")?;
    let title = "Test 4: first stages, dashed t = 0.2 s (cf. Fig. 21; no experimental data)";
    let ch = profiles_chart(title, s, (-0.6, 0.37));
    write_chart(&out.join("figures").join("test4-first-stages"), &ch)
}

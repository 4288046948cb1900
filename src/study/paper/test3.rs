//! Test 3 (§5.3, Figs. 17–19): a bend from 45° to 15° (CURV). The rear of the uncorrected
//! model spreads upward, CURV-J's does not; the corrections restricted to regimes; the
//! curvature's part in the friction.

use std::path::{Path, PathBuf};

use super::draw::{chart, final_profiles, profiles_chart, series};
use super::said::test3 as said;
use super::{RunName, Spec, Test, cells_at, pick, read, set_correction};
use crate::physics::correction::Correction::{self, J, Mixed, NC, Slope, Velocity};
use crate::study::claims::{Claim, Verdict};
use crate::study::figures::write_chart;
use crate::study::folder::RunFolder;
use crate::study::measure;

const SCENE: &str = "test3-bend-15-45.ron";

#[derive(Clone, Copy)]
enum Run {
    /// CURV with a correction, to 6 s.
    Curv(Correction),
    /// CURV-J without the curvature term (𝓗 = 0).
    FlatJ,
}

impl RunName for Run {
    fn folder(self) -> String {
        match self {
            Run::Curv(c) => format!("curv-{}", c.label()),
            Run::FlatJ => "curv-J-H0".into(),
        }
    }
}

impl Run {
    fn label(self) -> String {
        match self {
            Run::Curv(c) => format!("CURV-{}", c.label()),
            Run::FlatJ => "CURV-J without curvature".into(),
        }
    }
}

/// The corrections restricted to regimes (Fig. 19).
const PARTIAL: [Correction; 3] = [Velocity, Slope, Mixed];

pub fn test(quick: bool) -> Test {
    let cells = pick(quick, "cells=3500", "cells=7000");
    // J and NC (Figs. 17–19), and the corrections restricted to regimes (Fig. 19).
    let mut specs: Vec<Spec> = [J, NC, Velocity, Slope, Mixed]
        .into_iter()
        .map(|c| {
            Spec::new(
                Run::Curv(c),
                SCENE,
                &[cells, &set_correction(c), "output_every=0.25"],
                6.0,
            )
        })
        .collect();
    specs.push(Spec::new(
        Run::FlatJ,
        SCENE,
        &[
            cells,
            "correction=J",
            "curvature=false",
            "output_every=0.25",
        ],
        6.0,
    ));
    Test {
        id: "test3",
        title: "Test 3: a bend from 45° to 15° (CURV)",
        specs,
        texts: vec![],
        views: vec![],
        judge,
        figures,
    }
}

/// Largest X with peak thickness above `h` over the run (1D).
fn highest_rear(r: &RunFolder, h: f64) -> Result<f64, String> {
    let (peak, _) = r.peaks().ok_or("no peak grids")??;
    Ok((0..peak.nx)
        .filter(|&i| peak.values[i] > h)
        .map(|i| peak.x0 + (i as f64 + 0.5) * peak.dx)
        .fold(f64::NEG_INFINITY, f64::max))
}

/// Smallest X with H > `h` at output time `t` (1D, downslope −X).
fn front_at(r: &RunFolder, t: f64, h: f64) -> Result<f64, String> {
    Ok(measure::wet_extent(&cells_at(r, t)?, h).0)
}

/// The front (H > 1 mm) of a run at output time `t`.
fn front(dir: &Path, run: Run, t: f64) -> Result<f64, String> {
    front_at(&read(dir, run)?, t, 1e-3)
}

fn judge(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    v.push(said::REAR.judged(|| {
        let j = highest_rear(&read(dir, Run::Curv(J))?, 1e-3)?;
        let nc = highest_rear(&read(dir, Run::Curv(NC))?, 1e-3)?;
        Ok((
            format!("highest rear over 6 s: J {j:.2}, NC {nc:.2} (initial 61.0)"),
            Verdict::of(j - 61.0 < 0.5 && nc - 61.0 > 1.5),
        ))
    }));
    v.push(said::FRONT.judged(|| {
        let j = front(dir, Run::Curv(J), 6.0)?;
        let nc = front(dir, Run::Curv(NC), 6.0)?;
        Ok((
            format!("fronts at t = 6 s: J X = {j:.2}, NC X = {nc:.2}"),
            Verdict::of(j < nc - 2.0),
        ))
    }));
    v.push(said::PARTIAL.judged(|| {
        let j = front(dir, Run::Curv(J), 6.0)?;
        let nc = front(dir, Run::Curv(NC), 6.0)?;
        let mut parts = vec![format!("fronts at t = 6 s: J {j:.2}, NC {nc:.2}")];
        let (mut rears_stay, mut fronts) = (true, Vec::new());
        for c in PARTIAL {
            let r = read(dir, Run::Curv(c))?;
            let (f, rear) = (front_at(&r, 6.0, 1e-3)?, highest_rear(&r, 1e-3)?);
            rears_stay &= rear - 61.0 < 0.5;
            parts.push(format!("{} {f:.2} (highest rear {rear:.2})", c.label()));
            fronts.push(f);
        }
        let near_nc = fronts.iter().all(|&f| (f - nc).abs() < (f - j).abs());
        let slope_fastest = fronts[1] <= fronts[0] && fronts[1] <= fronts[2];
        let mixed_closest = (fronts[2] - nc).abs() <= (fronts[0] - nc).abs()
            && (fronts[2] - nc).abs() <= (fronts[1] - nc).abs();
        Ok((
            parts.join(", "),
            Verdict::of(rears_stay && near_nc && slope_fastest && mixed_closest),
        ))
    }));
    v.push(said::CURVATURE.judged(|| {
        let with = front(dir, Run::Curv(J), 4.0)?;
        let without = front(dir, Run::FlatJ, 4.0)?;
        Ok((
            format!("CURV-J fronts at t = 4 s: with 𝓗 X = {with:.2}, 𝓗 = 0 X = {without:.2}"),
            Verdict::of(without < with - 1.0),
        ))
    }));
    v
}

fn figures(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, String> {
    let fig = out.join("figures");
    let mut files = Vec::new();
    let runs = [
        Run::Curv(J),
        Run::Curv(NC),
        Run::FlatJ,
        Run::Curv(Velocity),
        Run::Curv(Slope),
        Run::Curv(Mixed),
    ];
    let mut s = Vec::new();
    for (n, run) in runs.into_iter().enumerate() {
        let r = read(dir, run)?;
        let label = run.label();
        s.push(series(
            format!("{label}: front"),
            n,
            false,
            r.diagnostics.iter().map(|d| (d.t, d.x_min_wet)).collect(),
        ));
        s.push(series(
            format!("{label}: rear"),
            n,
            true,
            r.diagnostics.iter().map(|d| (d.t, d.x_max_wet)).collect(),
        ));
    }
    files.extend(write_chart(
        &fig.join("test3-front-rear"),
        &chart(
            "Test 3, δ0 = 30°: fronts (solid) and rears (dashed) (cf. Fig. 19)",
            "t (s)",
            "X (m)",
            s,
        ),
    )?);
    let at_6 = runs[..3]
        .iter()
        .map(|&r| (r, format!("{}, t = 6 s", r.label())));
    let title = "Test 3, δ0 = 30°: thickness at t = 6 s (cf. Fig. 17)";
    let ch = profiles_chart(title, final_profiles(dir, at_6)?, (5.0, 65.0));
    files.extend(write_chart(&fig.join("test3-thickness"), &ch)?);
    Ok(files)
}

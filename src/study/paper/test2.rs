//! Test 2 (§5.2, Figs. 10–14): a wedge on a 45° slope above a horizontal plane (RP45). The
//! threshold of motion of RP45-J at arctan 3 and of RP45-NC about 20 % below it, and the
//! deposits at δ0 = 30° against the general model's (𝓗 = 0, SHALTOP's reference).

use std::path::{Path, PathBuf};

use super::draw::{chart, series};
use super::said::test2 as said;
use super::{RunName, Spec, Test, plane45, read, set_correction, tag};
use crate::physics::correction::Correction::{self, J, NC};
use crate::study::claims::{Claim, Verdict};
use crate::study::figures::write_chart;
use crate::study::folder::{Cells, RunFolder};
use crate::study::measure::{self, Plane};

const SCENE: &str = "test2-wedge-45-to-horizontal.ron";
const REFERENCE: &str = "test2-wedge-shaltop.ron";

#[derive(Clone, Copy)]
enum Run {
    /// The initial state (t = 0).
    Initial,
    /// The first moments at δ0 (degrees): rest or motion.
    Onset(Correction, f64),
    /// The general model without curvature (SHALTOP's reference), to 8 s.
    Reference,
    /// A correction's deposit at δ0 = 30°, second order, to 8 s.
    Deposit(Correction),
}

impl RunName for Run {
    fn folder(self) -> String {
        match self {
            Run::Initial => "initial".into(),
            Run::Onset(c, d) => format!("onset-{}-{d:.3}", c.label()),
            Run::Reference => "deposit-general-H0".into(),
            Run::Deposit(c) => format!("deposit-{}", tag(c)),
        }
    }
}

/// arctan 3 in degrees (the steepest free surface).
fn atan3() -> f64 {
    3f64.atan().to_degrees()
}

/// The NC δ0 values tried around NC's threshold (56.31°).
fn nc_deltas() -> Vec<f64> {
    (0..=12).map(|k| 56.0 + 0.05 * k as f64).collect()
}

/// J just below arctan 3 (moves) and just above it (rests); NC just above it.
fn onsets() -> [(Correction, f64); 3] {
    [
        (J, atan3() - 0.05),
        (J, atan3() + 0.01),
        (NC, atan3() + 0.01),
    ]
}

pub fn test(quick: bool) -> Test {
    let (cells, until) = if quick {
        ("cells=3500", 0.02)
    } else {
        ("cells=17500", 0.004)
    };
    let mut specs = vec![Spec::new(Run::Initial, SCENE, &[cells], 0.0)];
    let nc_scan = nc_deltas().into_iter().map(|d| (NC, d));
    for (c, d) in onsets().into_iter().chain(nc_scan) {
        let delta = format!("delta0={d:.3}");
        specs.push(Spec::new(
            Run::Onset(c, d),
            SCENE,
            &[cells, &set_correction(c), &delta],
            until,
        ));
    }
    let (ref_cells, rp_cells) = if quick {
        ("cells=5000", "cells=3500")
    } else {
        ("cells=25000", "cells=17500")
    };
    specs.push(Spec::new(Run::Reference, REFERENCE, &[ref_cells], 8.0));
    // Every correction's deposit (Fig. 14; J and NC also Fig. 13).
    for c in Correction::ALL {
        specs.push(Spec::new(
            Run::Deposit(c),
            SCENE,
            &[rp_cells, "order=2", &set_correction(c)],
            8.0,
        ));
    }
    Test {
        id: "test2",
        title: "Test 2: a wedge on a 45° slope above a horizontal plane (RP45)",
        specs,
        texts: vec![],
        views: vec![],
        judge,
        figures,
    }
}

/// The steepest Cartesian chord (degrees) between neighbouring free-surface points of a 1D
/// state (the wedge's face of slope 3).
fn steepest_chord(c: &Cells, plane: Plane) -> f64 {
    (0..c.len() - 1)
        .filter(|&k| c.h[k] > 0.0 || c.h[k + 1] > 0.0)
        .map(|k| {
            let (xa, za) = plane.cartesian(c.x[k], c.eta[k]);
            let (xb, zb) = plane.cartesian(c.x[k + 1], c.eta[k + 1]);
            ((zb - za) / (xb - xa)).abs().atan().to_degrees()
        })
        .fold(0.0, f64::max)
}

/// Whether a run moved at all (any speed above zero at a check).
fn moved(r: &RunFolder) -> bool {
    r.record.max_speed > 0.0 || r.diagnostics.iter().any(|d| d.moving_cells > 0)
}

/// The Cartesian front (H > 1 mm) of a correction's deposit.
fn deposit_front(dir: &Path, c: Correction) -> Result<f64, String> {
    Ok(measure::cartesian_front(
        &read(dir, Run::Deposit(c))?.final_cells()?,
        Some(plane45()),
        1e-3,
    ))
}

fn judge(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    let a3 = atan3();
    v.push(said::ANGLE.judged(|| {
        let c = read(dir, Run::Initial)?.final_cells()?;
        let steepest = steepest_chord(&c, plane45());
        Ok((
            format!("{steepest:.3}°"),
            Verdict::of((steepest - a3).abs() < 0.05),
        ))
    }));
    v.push(said::THRESHOLD_J.judged(|| {
        let [(_, d_below), (_, d_above), _] = onsets();
        let below = moved(&read(dir, Run::Onset(J, d_below))?);
        let above = moved(&read(dir, Run::Onset(J, d_above))?);
        Ok((
            format!(
                "{} at {d_below:.3}°, {} at {d_above:.3}°",
                if below { "moves" } else { "rests" },
                if above { "moves" } else { "rests" },
            ),
            Verdict::of(below && !above),
        ))
    }));
    v.push(said::THRESHOLD_NC.judged(|| {
        // The scan brackets the threshold: NC rests at d and moves at the δ0 below it. The
        // bracket must hold NC's own threshold for this wedge, tan δ = tan 45° + tan(α − 45°)
        // with α = arctan 3 the surface's Cartesian angle (the classical model compares the
        // uncorrected slope with tan δ): 56.31°, 21.3 % below arctan 3. A scan that never
        // moves or never rests, or a threshold elsewhere, is not reproduced.
        let mut lowest_rest = None;
        let mut moved_below = false;
        for d in nc_deltas().into_iter().rev() {
            if moved(&read(dir, Run::Onset(NC, d))?) {
                moved_below = true;
                break;
            }
            lowest_rest = Some(d);
        }
        let [_, _, (_, d_nc)] = onsets();
        let above = moved(&read(dir, Run::Onset(NC, d_nc))?);
        let d = lowest_rest.ok_or("NC moved at every δ0 tried (56.0°–56.6°)")?;
        let exact = (1.0 + (a3 - 45.0).to_radians().tan()).atan().to_degrees();
        let pct = 100.0 * (1.0 - d / a3);
        let bracketed = moved_below && d - 0.05 < exact && exact <= d;
        Ok((
            format!(
                "NC threshold in ({:.2}°, {d:.2}°]{}: {pct:.1} % below arctan 3 (NC's own threshold {exact:.2}°)",
                d - 0.05,
                if moved_below { "" } else { " (no motion at the lowest δ0 tried)" }
            ),
            Verdict::of(!above && bracketed && (15.0..25.0).contains(&pct)),
        ))
    }));
    v.push(said::DEPOSIT.judged(|| {
        let fr = measure::cartesian_front(&read(dir, Run::Reference)?.final_cells()?, None, 1e-3);
        let (fj, fnc) = (deposit_front(dir, J)?, deposit_front(dir, NC)?);
        Ok((
            format!(
                "fronts x = {fr:.3} (reference), {fj:.3} (J, {:.2} m off), {fnc:.3} (NC, {:.2} m off)",
                (fj - fr).abs(),
                (fnc - fr).abs()
            ),
            Verdict::of((fj - fr).abs() < 0.5 && fr - fnc > 5.0),
        ))
    }));
    v.push(said::FAMILIES.judged(|| {
        let (fj, fnc) = (deposit_front(dir, J)?, deposit_front(dir, NC)?);
        let mut parts = vec![format!("J {fj:.2}"), format!("NC {fnc:.2}")];
        let mut ok = true;
        for &c in &Correction::ALL[2..] {
            let f = deposit_front(dir, c)?;
            let near_j = (f - fj).abs() < (f - fnc).abs();
            ok &= near_j == starred(c);
            parts.push(format!("{} {f:.2}", c.label()));
        }
        Ok((
            format!("deposit fronts x (H > 1 mm): {}", parts.join(", ")),
            Verdict::of(ok),
        ))
    }));
    v
}

/// The corrections with C = J_B̃ where their criterion fails (the starred ones and J_B).
fn starred(c: Correction) -> bool {
    c.label().ends_with('*') || c == Correction::JB
}

fn figures(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, String> {
    let fig = out.join("figures");
    let mut files = Vec::new();
    let p = plane45();
    let mut s = Vec::new();
    let reference = read(dir, Run::Reference)?.final_cells()?;
    s.push(series(
        "general model without curvature (SHALTOP's reference): 1 + H".into(),
        5,
        false,
        reference
            .x
            .iter()
            .zip(&reference.h)
            .map(|(&x, &h)| (x, 1.0 + h))
            .collect(),
    ));
    for (n, c) in [J, NC].into_iter().enumerate() {
        let r = read(dir, Run::Deposit(c))?.final_cells()?;
        let xs: Vec<f64> = (0..r.len())
            .map(|k| p.cartesian(r.x[k], r.b[k]).0)
            .collect();
        s.push(series(
            format!("RP45-{}: 1 + H", c.label()),
            n,
            false,
            xs.iter().zip(&r.h).map(|(&x, &h)| (x, 1.0 + h)).collect(),
        ));
        // J where there is material (H > 1 mm), as in Fig. 12.
        let wet: Vec<(f64, f64)> = (0..r.len())
            .filter(|&k| r.h[k] > 1e-3)
            .map(|k| (xs[k], r.jacobian[k].abs()))
            .collect();
        s.push(series(
            format!("RP45-{}: |J| (H > 1 mm)", c.label()),
            n,
            true,
            wet,
        ));
    }
    let mut ch = chart(
        "Test 2, δ0 = 30°: deposits at t = 8 s, dashed |J| (cf. Figs. 12, 13)",
        "x, Cartesian (m)",
        "1 + H (m), J (–)",
        s,
    );
    ch.x_range = Some((-15.0, 2.0));
    ch.y_range = Some((0.9, 3.0));
    files.extend(write_chart(&fig.join("test2-deposit"), &ch)?);
    // Every correction's deposit (Fig. 14): starred solid, the others dashed.
    let mut s = Vec::new();
    for (n, c) in Correction::ALL.into_iter().enumerate() {
        let r = read(dir, Run::Deposit(c))?.final_cells()?;
        let pts = (0..r.len())
            .map(|k| (p.cartesian(r.x[k], r.b[k]).0, r.h[k]))
            .collect();
        let dashed = !(starred(c) || c == J);
        s.push(series(format!("RP45-{}", c.label()), n, dashed, pts));
    }
    let mut ch = chart(
        "Test 2, δ0 = 30°: deposits of every correction at t = 8 s (cf. Fig. 14)",
        "x, Cartesian (m)",
        "H (m)",
        s,
    );
    ch.x_range = Some((-15.0, 2.0));
    files.extend(write_chart(&fig.join("test2-deposits-all"), &ch)?);
    Ok(files)
}

//! Test 1 (§5.1, Figs. 6–9): a parabola on a 45° plane (RP45). The rear's rest or motion at
//! δ0 = 30°, 37° and 52°, and the fronts of every correction at 52°.

use std::path::{Path, PathBuf};

use super::draw::{final_profiles, profile, profiles_chart, series};
use super::said::test1 as said;
use super::{RunName, Said, Spec, Test, pick, plane45, read, set_correction, tag};
use crate::physics::correction::Correction::{self, J, NC};
use crate::study::claims::{Claim, Verdict};
use crate::study::figures::write_chart;
use crate::study::folder::RunFolder;
use crate::study::measure;

const SCENE: &str = "test1-parabola-45.ron";

#[derive(Clone, Copy)]
enum Run {
    /// The initial state (t = 0).
    Initial,
    /// δ0 = 30° (to 0.25 s) or 37° (to 0.5 s), J or NC.
    Rear(u32, Correction),
    /// δ0 = 52°, to 0.5 s.
    D52(Correction),
}

impl RunName for Run {
    fn folder(self) -> String {
        match self {
            Run::Initial => "initial".into(),
            Run::Rear(d, c) => format!("d{d}-{}", c.label()),
            Run::D52(c) => format!("d52-{}", tag(c)),
        }
    }
}

pub fn test(quick: bool) -> Test {
    let cells = pick(quick, "cells=2800", "cells=14000");
    let mut specs = vec![Spec::new(Run::Initial, SCENE, &[cells], 0.0)];
    for c in [J, NC] {
        for d in [30, 37] {
            let until = if d == 30 { 0.25 } else { 0.5 };
            let delta = format!("delta0={d}");
            specs.push(Spec::new(
                Run::Rear(d, c),
                SCENE,
                &[cells, &set_correction(c), &delta],
                until,
            ));
        }
    }
    for c in Correction::ALL {
        specs.push(Spec::new(
            Run::D52(c),
            SCENE,
            &[cells, &set_correction(c), "delta0=52"],
            0.5,
        ));
    }
    Test {
        id: "test1",
        title: "Test 1: a parabola on a 45° plane (RP45)",
        specs,
        texts: vec![],
        views: vec![],
        judge,
        figures,
    }
}

/// Rest or motion of a rear: "at rest" when the rear is where it started at every output,
/// "moves" when it climbed more than 0.02 m.
fn rear_motion(r: &RunFolder) -> (f64, bool) {
    let x0 = r.diagnostics[0].x_max_wet;
    let climbed = r
        .diagnostics
        .iter()
        .map(|d| d.x_max_wet - x0)
        .fold(0.0, f64::max);
    (climbed, climbed == 0.0)
}

fn fmt_rear((climbed, rests): (f64, bool)) -> String {
    if rests {
        "at rest (rear unmoved)".into()
    } else {
        format!("rear climbs {climbed:.3} m")
    }
}

fn judge(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    v.push(said::ANGLE_REAR.judged(|| {
        let c = read(dir, Run::Initial)?.final_cells()?;
        let (_, rear) = measure::edge_slopes(&c, plane45(), 0);
        Ok((
            format!("{rear:.2}° (at the wet edge)"),
            Verdict::of((rear - 36.95).abs() < 0.05),
        ))
    }));
    for (c, rests) in [(J, true), (NC, false)] {
        let id = format!("T1.rear-37-{}", c.label());
        let what = format!(
            "δ0 = 37°: the rear of RP45-{} {}",
            c.label(),
            if rests {
                "stays at rest"
            } else {
                "climbs upslope"
            }
        );
        let paper = if rests { "at rest" } else { "moves" };
        v.push(Said::new(&id, "§5.1, Fig. 8", paper, &what).judged(|| {
            let m = rear_motion(&read(dir, Run::Rear(37, c))?);
            Ok((
                format!("{} by t = 0.5 s", fmt_rear(m)),
                Verdict::of(m.1 == rests && (rests || m.0 > 0.02)),
            ))
        }));
    }
    v.push(said::REAR_30.judged(|| {
        let j = rear_motion(&read(dir, Run::Rear(30, J))?).0;
        let nc = rear_motion(&read(dir, Run::Rear(30, NC))?).0;
        Ok((
            format!("t = 0.25 s: J +{j:.3} m, NC +{nc:.3} m"),
            Verdict::of(nc > j && j > 0.02),
        ))
    }));
    for c in Correction::ALL {
        let id = format!("T1.rear-52-{}", tag(c));
        let what = format!(
            "δ0 = 52°: the rear of RP45-{} {}",
            c.label(),
            if c == NC {
                "climbs (no correction)"
            } else {
                "stays at rest (every corrected model)"
            }
        );
        let paper = if c == NC { "moves" } else { "at rest" };
        v.push(Said::new(&id, "§5.1, Fig. 9", paper, &what).judged(|| {
            let m = rear_motion(&read(dir, Run::D52(c))?);
            let mut measured = format!("{} by t = 0.5 s", fmt_rear(m));
            if c == Correction::JB {
                measured.push_str(" (C = J_B̃ is 1 where B̃ = 0: NC on this plane)");
            }
            Ok((measured, Verdict::of(m.1 == (c != NC))))
        }));
    }
    v.push(said::FRONT_52_J.judged(|| {
        let mut fronts = Vec::new();
        for c in Correction::ALL {
            let r = read(dir, Run::D52(c))?;
            fronts.push((c, measure::wet_extent(&r.final_cells()?, 1e-3).0));
        }
        let front = |c: Correction| fronts.iter().find(|f| f.0 == c).unwrap().1;
        let (j, nc) = (front(J), front(NC));
        let ahead = fronts.iter().filter(|f| f.0 != J).all(|f| f.1 > j);
        let partial_near_nc = [Correction::Velocity, Correction::Slope, Correction::Mixed]
            .iter()
            .all(|&p| (front(p) - nc).abs() < 0.5 * (j - nc).abs());
        let list: Vec<String> = fronts
            .iter()
            .map(|(c, x)| format!("{} {x:.2}", c.label()))
            .collect();
        Ok((
            format!("fronts at t = 0.5 s (X, H > 1 mm): {}", list.join(", ")),
            Verdict::of(ahead && partial_near_nc),
        ))
    }));
    v
}

fn figures(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, String> {
    let fig = out.join("figures");
    let mut files = Vec::new();
    let init = read(dir, Run::Initial)?.final_cells()?;
    let mut s = vec![series("initial".into(), 5, true, profile(&init, 0))];
    let rear = [J, NC].map(|c| (Run::Rear(37, c), format!("RP45-{}, t = 0.5 s", c.label())));
    s.extend(final_profiles(dir, rear)?);
    let mut ch = profiles_chart("Test 1, δ0 = 37°: the rear (cf. Fig. 8)", s, (59.6, 62.4));
    ch.y_range = Some((0.0, 5.2));
    files.extend(write_chart(&fig.join("test1-rear-d37"), &ch)?);
    let every = Correction::ALL.map(|c| (Run::D52(c), format!("RP45-{}", c.label())));
    let title = "Test 1, δ0 = 52°, t = 0.5 s: every correction (cf. Fig. 9)";
    let ch = profiles_chart(title, final_profiles(dir, every)?, (54.0, 62.0));
    files.extend(write_chart(&fig.join("test1-corrections-d52"), &ch)?);
    Ok(files)
}

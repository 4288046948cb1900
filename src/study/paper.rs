//! The eight tests of the paper's section 5 as runs and claims: which runs each test needs
//! (scene, overrides, end time; `quick` for coarser grids that give the same verdicts), and
//! how each claim is judged from their outputs. The runs are done elsewhere (`repose
//! reproduce` runs them as a sweep); this file only reads their folders.
//!
//! Conventions as in `/scenes`: RPθ with θ > 0 has downslope −X (front = smallest X);
//! Test 7's domain is mirrored (rear at X = 0, downslope −X); Test 8's plane has θ = −40°
//! (downslope +X).

use std::path::Path;

use super::claims::{Claim, Verdict};
use super::folder::{Cells, RunFolder};
use super::measure::{self, Plane};

/// One run a test needs.
#[derive(Clone, Debug)]
pub struct Spec {
    /// Folder name under the test's folder.
    pub name: String,
    /// A scene file in `scenes/`, or `exact:NAME` for a generated scene (see [`Test::texts`]).
    pub scene: String,
    pub set: Vec<String>,
    pub until: f64,
}

/// A test: its runs and, for generated scenes, their texts.
#[derive(Clone, Debug)]
pub struct Test {
    /// `test1` … `test8`, `exact`.
    pub id: &'static str,
    pub title: &'static str,
    pub specs: Vec<Spec>,
    /// (file name, scene text) of generated scenes.
    pub texts: Vec<(String, String)>,
}

fn spec(name: &str, scene: &str, set: &[&str], until: f64) -> Spec {
    Spec {
        name: name.into(),
        scene: scene.into(),
        set: set.iter().map(|s| s.to_string()).collect(),
        until,
    }
}

/// Every correction of Table 1 by its `--set` label.
pub const CORRECTIONS: [&str; 9] = [
    "NC",
    "J",
    "J_B",
    "Velocity",
    "Velocity*",
    "Slope",
    "Slope*",
    "Mixed",
    "Mixed*",
];

/// Folder-safe name of a correction.
pub fn tag(c: &str) -> String {
    c.replace('*', "star")
}

/// arctan 3 in degrees (Test 2's steepest free surface).
pub fn atan3() -> f64 {
    3f64.atan().to_degrees()
}

/// The NC δ0 values tried around Test 2's NC threshold (56.31°).
fn test2_nc_deltas() -> Vec<f64> {
    (0..=12).map(|k| 56.0 + 0.05 * k as f64).collect()
}

/// The tests, `quick` or at the paper's resolution.
pub fn tests(quick: bool) -> Vec<Test> {
    let q = |quick_v: &'static str, full: &'static str| if quick { quick_v } else { full };
    let mut out = Vec::new();

    // Test 1.
    let cells = q("cells=2800", "cells=14000");
    let t1 = "test1-parabola-45.ron";
    let mut specs = vec![spec("initial", t1, &[cells], 0.0)];
    for c in ["J", "NC"] {
        for d in ["30", "37"] {
            let until = if d == "30" { 0.25 } else { 0.5 };
            specs.push(spec(
                &format!("d{d}-{c}"),
                t1,
                &[cells, &format!("correction={c}"), &format!("delta0={d}")],
                until,
            ));
        }
    }
    for c in CORRECTIONS {
        specs.push(spec(
            &format!("d52-{}", tag(c)),
            t1,
            &[cells, &format!("correction={c}"), "delta0=52"],
            0.5,
        ));
    }
    out.push(Test {
        id: "test1",
        title: "Test 1: a parabola on a 45° plane (RP45)",
        specs,
        texts: vec![],
    });

    // Test 2.
    let t2 = "test2-wedge-45-to-horizontal.ron";
    let (cells, until) = if quick {
        ("cells=3500", 0.02)
    } else {
        ("cells=17500", 0.004)
    };
    let mut specs = vec![spec("initial", t2, &[cells], 0.0)];
    for (c, d) in [
        ("J", atan3() - 0.05),
        ("J", atan3() + 0.01),
        ("NC", atan3() + 0.01),
    ] {
        specs.push(spec(
            &format!("onset-{c}-{d:.3}"),
            t2,
            &[cells, &format!("correction={c}"), &format!("delta0={d:.3}")],
            until,
        ));
    }
    for d in test2_nc_deltas() {
        specs.push(spec(
            &format!("onset-NC-{d:.2}"),
            t2,
            &[cells, "correction=NC", &format!("delta0={d:.2}")],
            until,
        ));
    }
    let ref_cells = q("cells=5000", "cells=25000");
    let rp_cells = q("cells=3500", "cells=17500");
    specs.push(spec(
        "deposit-general-H0",
        "test2-wedge-shaltop.ron",
        &[ref_cells],
        8.0,
    ));
    // Every correction's deposit (Fig. 14; J and NC also Fig. 13).
    for c in CORRECTIONS {
        specs.push(spec(
            &format!("deposit-{}", tag(c)),
            t2,
            &[rp_cells, "order=2", &format!("correction={c}")],
            8.0,
        ));
    }
    out.push(Test {
        id: "test2",
        title: "Test 2: a wedge on a 45° slope above a horizontal plane (RP45)",
        specs,
        texts: vec![],
    });

    // Test 3.
    let t3 = "test3-bend-15-45.ron";
    let cells = q("cells=3500", "cells=7000");
    let mut specs = Vec::new();
    // J and NC (Figs. 17–19), and the corrections restricted to regimes (Fig. 19).
    for c in ["J", "NC", "Velocity", "Slope", "Mixed"] {
        specs.push(spec(
            &format!("curv-{c}"),
            t3,
            &[cells, &format!("correction={c}"), "output_every=0.25"],
            6.0,
        ));
    }
    specs.push(spec(
        "curv-J-H0",
        t3,
        &[
            cells,
            "correction=J",
            "curvature=false",
            "output_every=0.25",
        ],
        6.0,
    ));
    out.push(Test {
        id: "test3",
        title: "Test 3: a bend from 45° to 15° (CURV)",
        specs,
        texts: vec![],
    });

    // Test 4.
    let t4 = "test4-viroulet-35.ron";
    out.push(Test {
        id: "test4",
        title: "Test 4: Viroulet's granular release on 35° (RP35, Pouliquen)",
        specs: ["NC", "J", "Mixed*"]
            .iter()
            .map(|c| spec(&tag(c), t4, &[&format!("correction={c}")], 3.0))
            .collect(),
        texts: vec![],
    });

    // Test 5.
    let t5 = "test5-parabola-45-2d.ron";
    let cells = q("cells=240x160", "cells=480x320");
    out.push(Test {
        id: "test5",
        title: "Test 5: a 2D parabola on a 45° plane (RP45)",
        specs: ["J", "NC"]
            .iter()
            .map(|c| {
                spec(
                    c,
                    t5,
                    &[cells, &format!("correction={c}"), "output_every=0.1"],
                    0.5,
                )
            })
            .collect(),
        texts: vec![],
    });

    // Test 6.
    let t6 = "test6-cap-20-2d.ron";
    let cells = q("cells=300x400", "cells=750x1000");
    let mut specs = vec![spec("initial", t6, &[cells], 0.0)];
    for c in ["J", "NC"] {
        specs.push(spec(c, t6, &[cells, &format!("correction={c}")], 0.05));
    }
    out.push(Test {
        id: "test6",
        title: "Test 6: a cap on a 20° plane, δ0 = 58° (RP20)",
        specs,
        texts: vec![],
    });

    // Test 7.
    let t7 = "test7-pouliquen-cap-23.ron";
    let cells = q("cells=240x75", "cells=960x300");
    out.push(Test {
        id: "test7",
        title: "Test 7: Pouliquen & Forterre's cap on 23° (RP23, Pouliquen)",
        specs: ["NC", "J", "Mixed"]
            .iter()
            .map(|c| spec(c, t7, &[cells, &format!("correction={c}")], 1.5))
            .collect(),
        texts: vec![],
    });

    // Test 8.
    let rp = "test8-gray99-rp40.ron";
    let po = "test8-gray99-rp40-pouliquen.ron";
    let ge = "test8-gray99-general.ron";
    let cells: &[&str] = if quick { &["cells=168x51"] } else { &[] };
    let with = |extra: &[&str]| -> Vec<String> {
        cells.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    let mut specs = Vec::new();
    for c in ["J", "NC", "Mixed*", "Velocity", "Slope", "Mixed"] {
        specs.push(Spec {
            name: format!("coulomb-{}", tag(c)),
            scene: rp.into(),
            set: with(&[&format!("correction={c}")]),
            until: 2.5,
        });
    }
    specs.push(Spec {
        name: "pouliquen-J".into(),
        scene: po.into(),
        set: with(&[]),
        until: 2.5,
    });
    specs.push(Spec {
        name: "pouliquen-J-plus1.5".into(),
        scene: po.into(),
        set: with(&["delta1=22.5", "delta2=32.2", "delta3=23.7"]),
        until: 2.5,
    });
    if !quick {
        specs.push(spec("general", ge, &[], 2.5));
        specs.push(spec("general-H0", ge, &["curvature=false"], 2.5));
    }
    out.push(Test {
        id: "test8",
        title: "Test 8: the Gray, Wieland & Hutter chute (RP40; general model)",
        specs,
        texts: vec![],
    });

    // Exact solutions.
    let dam = super::exact::DamBreak::default();
    let layer = |delta: f64| super::exact::SlidingLayer {
        theta: 30.0,
        delta,
        u0: 2.0,
        gravity: 9.81,
    };
    let mut specs = Vec::new();
    let mut texts = Vec::new();
    for (n, o) in [(260, 1), (520, 1), (1040, 1), (520, 2)] {
        let file = format!("dam-break-{n}-o{o}.ron");
        texts.push((file.clone(), dam.scene(n, o)));
        specs.push(spec(
            &format!("dam-{n}-o{o}"),
            &format!("exact:{file}"),
            &[],
            dam.t,
        ));
    }
    let sim = super::exact::Similarity::default();
    for n in [225, 450, 900] {
        let file = format!("similarity-{n}.ron");
        texts.push((file.clone(), sim.scene(n, 1)));
        specs.push(spec(
            &format!("similarity-{n}"),
            &format!("exact:{file}"),
            &[],
            sim.t,
        ));
    }
    for d in [20.0, 40.0] {
        let file = format!("sliding-layer-{d}.ron");
        texts.push((file.clone(), layer(d).scene(3.0)));
        specs.push(spec(
            &format!("layer-{d}"),
            &format!("exact:{file}"),
            &[],
            1.0,
        ));
    }
    out.push(Test {
        id: "exact",
        title: "Exact solutions",
        specs,
        texts,
    });
    out
}

/// A test's finished run `name` under `dir`.
fn run(dir: &Path, name: &str) -> Result<RunFolder, String> {
    RunFolder::read(&dir.join(name))
}

fn plane45() -> Plane {
    Plane {
        theta: 45.0,
        z0: 0.0,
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

/// Judges a test's claims from the runs under `dir` (`dir/<run name>`).
pub fn judge(test: &str, dir: &Path) -> Vec<Claim> {
    match test {
        "test1" => test1(dir),
        "test2" => test2(dir),
        "test3" => test3(dir),
        "test4" => test4(dir),
        "test5" => test5(dir),
        "test6" => test6(dir),
        "test7" => test7(dir),
        "test8" => test8(dir),
        "exact" => exact(dir),
        _ => vec![],
    }
}

/// Runs `f`, turning an error into a "could not be measured" claim.
fn or_failed(
    id: &str,
    claim: &str,
    source: &str,
    paper: &str,
    f: impl FnOnce() -> Result<(String, Verdict), String>,
) -> Claim {
    match f() {
        Ok((measured, verdict)) => Claim::new(id, claim, source, paper, measured, verdict),
        Err(e) => Claim::failed(id, claim, source, paper, &e),
    }
}

fn test1(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    let (id, what, src, paper) = (
        "T1.angle-rear",
        "Cartesian slope of the initial free surface at the rear edge, arctan|∂xη| (the initial state only: no physics can fail it)",
        "§5.1, Fig. 6",
        "36.95°",
    );
    v.push(or_failed(id, what, src, paper, || {
        let c = run(dir, "initial")?.final_cells()?;
        let (_, rear) = measure::edge_slopes(&c, plane45(), 0);
        Ok((
            format!("{rear:.2}° (at the wet edge)"),
            Verdict::of((rear - 36.95).abs() < 0.05),
        ))
    }));
    for (c, rests) in [("J", true), ("NC", false)] {
        let id = format!("T1.rear-37-{c}");
        let what = format!(
            "δ0 = 37°: the rear of RP45-{c} {}",
            if rests {
                "stays at rest"
            } else {
                "climbs upslope"
            }
        );
        let paper = if rests { "at rest" } else { "moves" };
        v.push(or_failed(&id, &what, "§5.1, Fig. 8", paper, || {
            let r = run(dir, &format!("d37-{c}"))?;
            let m = rear_motion(&r);
            Ok((
                format!("{} by t = 0.5 s", fmt_rear(m)),
                Verdict::of(m.1 == rests && (rests || m.0 > 0.02)),
            ))
        }));
    }
    let (id, what, src, paper) = (
        "T1.rear-30",
        "δ0 = 30°: both rears climb, RP45-NC's further than RP45-J's",
        "§5.1, Fig. 7",
        "NC > J > 0",
    );
    v.push(or_failed(id, what, src, paper, || {
        let j = rear_motion(&run(dir, "d30-J")?).0;
        let nc = rear_motion(&run(dir, "d30-NC")?).0;
        Ok((
            format!("t = 0.25 s: J +{j:.3} m, NC +{nc:.3} m"),
            Verdict::of(nc > j && j > 0.02),
        ))
    }));
    for c in CORRECTIONS {
        let id = format!("T1.rear-52-{}", tag(c));
        let what = format!(
            "δ0 = 52°: the rear of RP45-{c} {}",
            if c == "NC" {
                "climbs (no correction)"
            } else {
                "stays at rest (every corrected model)"
            }
        );
        let paper = if c == "NC" { "moves" } else { "at rest" };
        v.push(or_failed(&id, &what, "§5.1, Fig. 9", paper, || {
            let r = run(dir, &format!("d52-{}", tag(c)))?;
            let m = rear_motion(&r);
            let mut measured = format!("{} by t = 0.5 s", fmt_rear(m));
            if c == "J_B" {
                measured.push_str(" (C = J_B̃ is 1 where B̃ = 0: NC on this plane)");
            }
            Ok((measured, Verdict::of(m.1 == (c != "NC"))))
        }));
    }
    let (id, what, src, paper) = (
        "T1.front-52-J",
        "δ0 = 52°: the front of RP45-J goes furthest; Slope, Velocity, Mixed fronts close to NC's",
        "§5.1, Fig. 9",
        "J ahead of all",
    );
    v.push(or_failed(id, what, src, paper, || {
        let mut fronts = Vec::new();
        for c in CORRECTIONS {
            let r = run(dir, &format!("d52-{}", tag(c)))?;
            fronts.push((c, measure::wet_extent(&r.final_cells()?, 1e-3).0));
        }
        let j = fronts.iter().find(|f| f.0 == "J").unwrap().1;
        let nc = fronts.iter().find(|f| f.0 == "NC").unwrap().1;
        let ahead = fronts.iter().filter(|f| f.0 != "J").all(|f| f.1 > j);
        let partial_near_nc = ["Velocity", "Slope", "Mixed"].iter().all(|p| {
            let x = fronts.iter().find(|f| f.0 == *p).unwrap().1;
            (x - nc).abs() < 0.5 * (j - nc).abs()
        });
        let list: Vec<String> = fronts.iter().map(|(c, x)| format!("{c} {x:.2}")).collect();
        Ok((
            format!("fronts at t = 0.5 s (X, H > 1 mm): {}", list.join(", ")),
            Verdict::of(ahead && partial_near_nc),
        ))
    }));
    v
}

/// The steepest Cartesian chord (degrees) between neighbouring free-surface points of a 1D
/// state (Test 2's face of slope 3).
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

fn test2(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    let a3 = atan3();
    let (id, what, src, paper) = (
        "T2.angle",
        "Steepest Cartesian slope of the initial free surface, arctan 3 (the initial state only)",
        "§5.2",
        "71.57°",
    );
    v.push(or_failed(id, what, src, paper, || {
        let c = run(dir, "initial")?.final_cells()?;
        let steepest = steepest_chord(&c, plane45());
        Ok((
            format!("{steepest:.3}°"),
            Verdict::of((steepest - a3).abs() < 0.05),
        ))
    }));
    let (id, what, src, paper) = (
        "T2.threshold-J",
        "RP45-J: at rest for δ0 ≥ arctan 3, moves slightly below",
        "§5.2 (i)",
        "rest at 71.575°, moves at 71.515°",
    );
    v.push(or_failed(id, what, src, paper, || {
        let below = moved(&run(dir, &format!("onset-J-{:.3}", a3 - 0.05))?);
        let above = moved(&run(dir, &format!("onset-J-{:.3}", a3 + 0.01))?);
        Ok((
            format!(
                "{} at {:.3}°, {} at {:.3}°",
                if below { "moves" } else { "rests" },
                a3 - 0.05,
                if above { "moves" } else { "rests" },
                a3 + 0.01
            ),
            Verdict::of(below && !above),
        ))
    }));
    let (id, what, src, paper) = (
        "T2.threshold-NC",
        "RP45-NC stays at rest down to a δ0 about 20 % below arctan 3",
        "§5.2",
        "about 20 % lower",
    );
    v.push(or_failed(id, what, src, paper, || {
        // The scan brackets the threshold: NC rests at d and moves at the δ0 below it. The
        // bracket must hold NC's own threshold for this wedge, tan δ = tan 45° + tan(α − 45°)
        // with α = arctan 3 the surface's Cartesian angle (the classical model compares the
        // uncorrected slope with tan δ): 56.31°, 21.3 % below arctan 3. A scan that never
        // moves or never rests, or a threshold elsewhere, is not reproduced.
        let mut lowest_rest = None;
        let mut moved_below = false;
        for d in test2_nc_deltas().iter().rev() {
            if moved(&run(dir, &format!("onset-NC-{d:.2}"))?) {
                moved_below = true;
                break;
            }
            lowest_rest = Some(*d);
        }
        let above = moved(&run(dir, &format!("onset-NC-{:.3}", a3 + 0.01))?);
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
    let (id, what, src, paper) = (
        "T2.deposit",
        "δ0 = 30°: the RP45-J deposit almost coincides with the general model's (𝓗 = 0, SHALTOP's reference); RP45-NC runs far beyond",
        "§5.2, Fig. 13",
        "J ≈ reference, NC far",
    );
    v.push(or_failed(id, what, src, paper, || {
        let fr = measure::cartesian_front(&run(dir, "deposit-general-H0")?.final_cells()?, None, 1e-3);
        let fj = measure::cartesian_front(&run(dir, "deposit-J")?.final_cells()?, Some(plane45()), 1e-3);
        let fnc = measure::cartesian_front(&run(dir, "deposit-NC")?.final_cells()?, Some(plane45()), 1e-3);
        Ok((format!("fronts x = {fr:.3} (reference), {fj:.3} (J, {:.2} m off), {fnc:.3} (NC, {:.2} m off)", (fj - fr).abs(), (fnc - fr).abs()), Verdict::of((fj - fr).abs() < 0.5 && fr - fnc > 5.0)))
    }));
    let (id, what, src, paper) = (
        "T2.families",
        "δ0 = 30°: two families of deposits, the starred corrections (C = J_B̃ where the criterion fails) near RP45-J, the others (C = 1 there) near RP45-NC",
        "§5.2, Fig. 14",
        "J_B, Velocity*, Slope*, Mixed* ≈ J; Velocity, Slope, Mixed ≈ NC",
    );
    v.push(or_failed(id, what, src, paper, || {
        let front = |c: &str| -> Result<f64, String> {
            Ok(measure::cartesian_front(
                &run(dir, &format!("deposit-{}", tag(c)))?.final_cells()?,
                Some(plane45()),
                1e-3,
            ))
        };
        let (fj, fnc) = (front("J")?, front("NC")?);
        let mut parts = vec![format!("J {fj:.2}"), format!("NC {fnc:.2}")];
        let mut ok = true;
        for c in &CORRECTIONS[2..] {
            let f = front(c)?;
            let near_j = (f - fj).abs() < (f - fnc).abs();
            ok &= near_j == (c.ends_with('*') || *c == "J_B");
            parts.push(format!("{c} {f:.2}"));
        }
        Ok((
            format!("deposit fronts x (H > 1 mm): {}", parts.join(", ")),
            Verdict::of(ok),
        ))
    }));
    v
}

/// Largest X with peak thickness above `h` over the run (1D).
fn highest_rear(r: &RunFolder, h: f64) -> Result<f64, String> {
    let (peak, _) = r.peaks().ok_or("no peak grids")??;
    Ok((0..peak.nx)
        .filter(|&i| peak.values[i] > h)
        .map(|i| peak.x0 + (i as f64 + 0.5) * peak.dx)
        .fold(f64::NEG_INFINITY, f64::max))
}

/// Smallest X with H > `h` in a snapshot (1D, downslope −X).
fn front_at(r: &RunFolder, t: f64, h: f64) -> Result<f64, String> {
    let c = if (t - r.record.t_end).abs() < 1e-9 {
        r.final_cells()?
    } else {
        r.snapshot(t)?
    };
    Ok(measure::wet_extent(&c, h).0)
}

fn test3(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    let (id, what, src, paper) = (
        "T3.rear",
        "CURV: the rear of the uncorrected model spreads upward at first, CURV-J's does not (H > 1 mm)",
        "§5.3, Fig. 19",
        "NC climbs, J stays",
    );
    v.push(or_failed(id, what, src, paper, || {
        let j = highest_rear(&run(dir, "curv-J")?, 1e-3)?;
        let nc = highest_rear(&run(dir, "curv-NC")?, 1e-3)?;
        Ok((
            format!("highest rear over 6 s: J {j:.2}, NC {nc:.2} (initial 61.0)"),
            Verdict::of(j - 61.0 < 0.5 && nc - 61.0 > 1.5),
        ))
    }));
    let (id, what, src, paper) = (
        "T3.front",
        "CURV-J's front moves faster than the uncorrected one",
        "§5.3, Figs. 17, 19",
        "J ahead",
    );
    v.push(or_failed(id, what, src, paper, || {
        let j = front_at(&run(dir, "curv-J")?, 6.0, 1e-3)?;
        let nc = front_at(&run(dir, "curv-NC")?, 6.0, 1e-3)?;
        Ok((
            format!("fronts at t = 6 s: J X = {j:.2}, NC X = {nc:.2}"),
            Verdict::of(j < nc - 2.0),
        ))
    }));
    let (id, what, src, paper) = (
        "T3.partial",
        "CURV with corrections restricted to regimes (Velocity, Slope, Mixed): rears do not spread upward; fronts close to NC's, behind J's, Slope's the fastest and Mixed's the closest to NC",
        "§5.3, Fig. 19",
        "rears stay; NC ≤ Mixed < … < Slope < J in speed",
    );
    v.push(or_failed(id, what, src, paper, || {
        let j = front_at(&run(dir, "curv-J")?, 6.0, 1e-3)?;
        let nc = front_at(&run(dir, "curv-NC")?, 6.0, 1e-3)?;
        let mut parts = vec![format!("fronts at t = 6 s: J {j:.2}, NC {nc:.2}")];
        let (mut rears_stay, mut fronts) = (true, Vec::new());
        for c in ["Velocity", "Slope", "Mixed"] {
            let r = run(dir, &format!("curv-{c}"))?;
            let (f, rear) = (front_at(&r, 6.0, 1e-3)?, highest_rear(&r, 1e-3)?);
            rears_stay &= rear - 61.0 < 0.5;
            parts.push(format!("{c} {f:.2} (highest rear {rear:.2})"));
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
    let (id, what, src, paper) = (
        "T3.curvature",
        "With 𝓗 = 0 the friction is smaller here (∂²B > 0): the mass spreads further",
        "§5.3, Fig. 17",
        "𝓗 = 0 further",
    );
    v.push(or_failed(id, what, src, paper, || {
        let with = front_at(&run(dir, "curv-J")?, 4.0, 1e-3)?;
        let without = front_at(&run(dir, "curv-J-H0")?, 4.0, 1e-3)?;
        Ok((
            format!("CURV-J fronts at t = 4 s: with 𝓗 X = {with:.2}, 𝓗 = 0 X = {without:.2}"),
            Verdict::of(without < with - 1.0),
        ))
    }));
    v
}

fn test4(dir: &Path) -> Vec<Claim> {
    let (id, what, src, paper) = (
        "T4.runout",
        "RP35: the deposit of RP35-NC runs out further than those of the corrected models",
        "§5.4, Fig. 22",
        "NC furthest",
    );
    let mut v = vec![or_failed(id, what, src, paper, || {
        let mut parts = Vec::new();
        let mut fronts = Vec::new();
        for c in ["NC", "J", "Mixed*"] {
            let r = run(dir, &tag(c))?;
            let left = r.record.outflow / r.diagnostics[0].mass;
            let front = measure::wet_extent(&r.final_cells()?, 1e-3).0;
            let f = if front.is_nan() {
                "no cell above 1 mm".to_string()
            } else {
                format!("front (H > 1 mm) X = {front:.3}")
            };
            parts.push(format!(
                "{c}: {}, {:.0} % of the mass out of the domain, {f}",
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
    let (id, what, src, paper) = (
        "T4.j-ahead",
        "In the first stages RP35-J extends further down the slope than RP35-NC and RP35-Mixed*",
        "§5.4, Fig. 21",
        "J furthest",
    );
    v.push(or_failed(id, what, src, paper, || {
        let mut fronts = Vec::new();
        for c in ["NC", "Mixedstar", "J"] {
            let cells = run(dir, c)?.snapshot(0.4)?;
            fronts.push(measure::wet_extent(&cells, 1e-3).0);
        }
        let ok = fronts[2] < fronts[0].min(fronts[1]);
        Ok((
            format!(
                "t = 0.4 s, front (H > 1 mm): NC X = {:.3}, Mixed* {:.3}, J {:.3}",
                fronts[0], fronts[1], fronts[2]
            ),
            Verdict::of(ok),
        ))
    }));
    let (id, what, src, paper) = (
        "T4.nc-mixedstar",
        "In the first stages RP35-NC is identical to RP35-Mixed*",
        "§5.4, Fig. 21",
        "identical",
    );
    v.push(or_failed(id, what, src, paper, || {
        let nc = run(dir, "NC")?.snapshot(0.4)?;
        let ms = run(dir, "Mixedstar")?.snapshot(0.4)?;
        let j = run(dir, "J")?.snapshot(0.4)?;
        let diff = |a: &Cells, b: &Cells| a.h.iter().zip(&b.h).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        let hmax = nc.h.iter().copied().fold(0.0, f64::max);
        let (d, dj) = (diff(&nc, &ms), diff(&nc, &j));
        Ok((format!("t = 0.4 s: max |H_NC − H_Mixed*| = {d:.2e} m ({:.1} % of max H; J differs from NC by {dj:.2e} m)", 100.0 * d / hmax), Verdict::of(d <= 1e-3 * hmax)))
    }));
    v.push(Claim::new(
        "T4.experiment",
        "Deposit and profiles against Viroulet's experiment",
        "§5.4, Figs. 21, 22",
        "measured profiles",
        "experimental data not available here".into(),
        Verdict::NoData,
    ));
    v
}

/// X of the last wet cell (H > 1e-6) of the centre row at output time t.
fn centre_rear(r: &RunFolder, t: f64) -> Result<f64, String> {
    let c: Cells = if (t - r.record.t_end).abs() < 1e-9 {
        r.final_cells()?
    } else {
        r.snapshot(t)?
    };
    Ok(measure::wet_ends(&c, c.centre_row(), 1e-6).1)
}

fn test5(dir: &Path) -> Vec<Claim> {
    let (id, what, src, paper) = (
        "T5.rear",
        "δ0 = 37°: only RP45-J keeps the rear at rest; RP45-NC's rear climbs (centre line)",
        "§5.5, Fig. 24",
        "J rests, NC climbs",
    );
    vec![or_failed(id, what, src, paper, || {
        let times = [0.1, 0.2, 0.3, 0.5];
        let j: Vec<f64> = times
            .iter()
            .map(|&t| centre_rear(&run(dir, "J")?, t))
            .collect::<Result<_, _>>()?;
        let nc: Vec<f64> = times
            .iter()
            .map(|&t| centre_rear(&run(dir, "NC")?, t))
            .collect::<Result<_, _>>()?;
        let r = run(dir, "J")?;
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

fn test6(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    let plane = Plane {
        theta: 20.0,
        z0: 0.0,
    };
    for (id, what, paper, value, front) in [
        (
            "T6.angle-front",
            "Cartesian slope of the initial free surface at the front edge (y = 0; the initial state only)",
            "62.76°",
            62.76,
            true,
        ),
        (
            "T6.angle-rear",
            "Cartesian slope of the initial free surface at the rear edge (y = 0; the initial state only)",
            "50.54°",
            50.54,
            false,
        ),
    ] {
        v.push(or_failed(id, what, "§5.6", paper, || {
            let c = run(dir, "initial")?.final_cells()?;
            let (f, r) = measure::edge_slopes(&c, plane, c.centre_row());
            let m = if front { f } else { r };
            Ok((
                format!("{m:.2}° (at the wet edge)"),
                Verdict::of((m - value).abs() < 0.05),
            ))
        }));
    }
    for (c, front_moves) in [("J", true), ("NC", false)] {
        let id = format!("T6.motion-{c}");
        let what = format!(
            "δ0 = 58°, t = 0.05 s: RP20-{c} moves only at the {}",
            if front_moves { "front" } else { "rear" }
        );
        let paper = if front_moves {
            "front only"
        } else {
            "rear only"
        };
        v.push(or_failed(&id, &what, "§5.6, Fig. 26", paper, || {
            let cells = run(dir, c)?.final_cells()?;
            let (front, rear) = measure::moving_ahead_and_behind(&cells, 0.3);
            let ok = if front_moves {
                front > 0 && rear == 0
            } else {
                rear > 0 && front == 0
            };
            Ok((
                format!("moving cells 0.3 m ahead of the crest {front}, behind it {rear}"),
                Verdict::of(ok),
            ))
        }));
    }
    v
}

fn test7(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    let (id, what, src, paper) = (
        "T7.front",
        "During the flow the front of RP23-J is ahead of RP23-NC's; RP23-Mixed behaves like NC",
        "§5.7, Figs. 28, 29",
        "J ahead; Mixed ≈ NC",
    );
    v.push(or_failed(id, what, src, paper, || {
        let mut rows = Vec::new();
        for t in [0.5, 1.0, 1.5] {
            let mut f = Vec::new();
            for c in ["NC", "J", "Mixed"] {
                let r = run(dir, c)?;
                let cells = if (t - r.record.t_end).abs() < 1e-9 {
                    r.final_cells()?
                } else {
                    r.snapshot(t)?
                };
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
    v.push(Claim::new(
        "T7.experiment",
        "Thickness contours against Pouliquen & Forterre's experiment",
        "§5.7, Fig. 28",
        "measured contours",
        "experimental data not available here".into(),
        Verdict::NoData,
    ));
    v
}

fn stop(r: &RunFolder) -> String {
    if r.record.stop_time.is_nan() {
        format!("still moving at {} s", r.record.t_end)
    } else {
        format!("at rest from {:.2} s", r.record.stop_time)
    }
}

fn test8(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    for (id, name, what) in [
        (
            "T8.stop-coulomb-J",
            "coulomb-J",
            "RP40-J (Coulomb 30°) stops when the experiment does",
        ),
        (
            "T8.stop-pouliquen-J",
            "pouliquen-J",
            "RP40-J (Pouliquen, L = 3.9 mm) stops at the correct time",
        ),
        (
            "T8.stop-pouliquen-J+1.5",
            "pouliquen-J-plus1.5",
            "RP40-J (Pouliquen, δ1,2,3 + 1.5°) stops at the correct time",
        ),
    ] {
        let src = if name.starts_with("coulomb") {
            "§5.8, Fig. 31"
        } else {
            "§5.8, Fig. 33"
        };
        v.push(or_failed(id, what, src, "1.79 s", || {
            let r = run(dir, name)?;
            let t = r.record.stop_time;
            Ok((
                format!(
                    "{} (rest: kinetic energy below 0.1 % of its peak)",
                    stop(&r)
                ),
                Verdict::of((t - 1.79).abs() <= 0.15),
            ))
        }));
    }
    let (id, what, src, paper) = (
        "T8.out-of-domain",
        "RP40-Velocity, RP40-Slope and RP40-Mixed spread out of the domain; RP40-J and RP40-Mixed* stay in it",
        "§5.8",
        "out: Velocity, Slope, Mixed",
    );
    v.push(or_failed(id, what, src, paper, || {
        let mut parts = Vec::new();
        let mut ok = true;
        for (c, out) in [
            ("Velocity", true),
            ("Slope", true),
            ("Mixed", true),
            ("J", false),
            ("Mixed*", false),
        ] {
            let r = run(dir, &format!("coulomb-{}", tag(c)))?;
            let frac = r.record.outflow / r.diagnostics[0].mass;
            ok &= (frac > 0.01) == out;
            parts.push(format!("{c} {:.1} %", 100.0 * frac));
        }
        Ok((
            format!(
                "mass out of the domain by 2.5 s: {} (out: more than 1 %)",
                parts.join(", ")
            ),
            Verdict::of(ok),
        ))
    }));
    if dir.join("general").is_dir() {
        let (id, what, src, paper) = (
            "T8.general-moving",
            "The general model (SHALTOP-like, C = 1) is still moving at t = 1.79 s",
            "§5.8, Figs. 32, 33",
            "moving at 1.79 s",
        );
        v.push(or_failed(id, what, src, paper, || {
            let r = run(dir, "general")?;
            let t = r.record.stop_time;
            Ok((stop(&r), Verdict::of(t.is_nan() || t > 1.79)))
        }));
        let (id, what, src, paper) = (
            "T8.curvature",
            "At t = 1 s the general model with 𝓗 = 0 moves faster than with curvature",
            "§5.8, Fig. 32",
            "𝓗 = 0 ahead",
        );
        v.push(or_failed(id, what, src, paper, || {
            let with = measure::wet_extent(&run(dir, "general")?.snapshot(1.0)?, 1e-3).1;
            let without = measure::wet_extent(&run(dir, "general-H0")?.snapshot(1.0)?, 1e-3).1;
            Ok((
                format!("fronts at t = 1 s (X, H > 1 mm): with 𝓗 {with:.3}, 𝓗 = 0 {without:.3}"),
                Verdict::of(without > with),
            ))
        }));
    }
    v.push(Claim::new(
        "T8.experiment",
        "Thickness contours against Gray, Wieland & Hutter's experiment",
        "§5.8, Figs. 31–33",
        "measured contours",
        "experimental data not available here".into(),
        Verdict::NoData,
    ));
    v
}

fn exact(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    let dam = super::exact::DamBreak::default();
    let (id, what, src, paper) = (
        "X.dam-break",
        "Dam break on 35°, δ = 20° (Mangeney et al. 2000), t = 1 s: L1 error of H and observed order",
        "exact solution (§5's scheme)",
        "order ≈ 1 (first order)",
    );
    v.push(or_failed(id, what, src, paper, || {
        let mut e = Vec::new();
        for (n, o) in [(260, 1), (520, 1), (1040, 1), (520, 2)] {
            let c = run(dir, &format!("dam-{n}-o{o}"))?.final_cells()?;
            e.push(dam.l1(&c.x, &c.h, c.x[1] - c.x[0]));
        }
        let (p1, p2) = ((e[0] / e[1]).log2(), (e[1] / e[2]).log2());
        Ok((format!("L1 {:.4}, {:.4}, {:.4} on 260, 520, 1040 cells: orders {p1:.2}, {p2:.2}; second order {:.4} on 520", e[0], e[1], e[2], e[3]), Verdict::of(p1 > 0.7 && p2 > 0.7 && e[3] < e[1])))
    }));
    for (d, what) in [
        (20.0, "accelerates as g(sinθ − tanδ cosθ)"),
        (40.0, "stops at t = u0 / (g(tanδ cosθ − sinθ)) and stays"),
    ] {
        let id = format!("X.layer-{d}");
        let what = format!("Uniform layer on a periodic 30° incline, δ = {d}°, u0 = 2 m/s: {what}");
        v.push(or_failed(
            &id,
            &what,
            "exact solution",
            "exact to round-off",
            || {
                let layer = super::exact::SlidingLayer {
                    theta: 30.0,
                    delta: d,
                    u0: 2.0,
                    gravity: 9.81,
                };
                let c = run(dir, &format!("layer-{d}"))?.final_cells()?;
                let err =
                    c.u.iter()
                        .map(|&u| (-u - layer.u(1.0)).abs())
                        .fold(0.0, f64::max);
                Ok((
                    format!("max |u − u_exact| at t = 1 s: {err:.1e} m/s"),
                    Verdict::of(err < 1e-9),
                ))
            },
        ));
    }
    let sim = super::exact::Similarity::default();
    let (id, what, src, paper) = (
        "X.similarity",
        "Savage–Hutter similarity solution (Hutter et al. 1993): parabolic cap on 35°, δ = 20°, g0 = 1 m, H0 = 0.1 m, t = 1 s: L1 error of H and observed order",
        "exact solution",
        "converges",
    );
    v.push(or_failed(id, what, src, paper, || {
        let mut e = Vec::new();
        for n in [225, 450, 900] {
            let c = run(dir, &format!("similarity-{n}"))?.final_cells()?;
            e.push(sim.l1(&c.x, &c.h, c.x[1] - c.x[0]));
        }
        let (p1, p2) = ((e[0] / e[1]).log2(), (e[1] / e[2]).log2());
        let (sc, g) = sim.centre_and_half_length(sim.t);
        Ok((format!(
                "exact centre s = {sc:.3} m, half-length {g:.3} m; L1 {:.2e}, {:.2e}, {:.2e} on 225, 450, 900 cells (of a volume {:.4} m²): orders {p1:.2}, {p2:.2}",
                e[0],
                e[1],
                e[2],
                4.0 / 3.0 * sim.h0 * sim.g0
            ),
            Verdict::of(p1 > 0.5 && p2 > 0.5),
        ))
    }));
    v
}

//! Test 8 (§5.8, Figs. 30–33): the Gray, Wieland & Hutter chute (RP40 on the chute's
//! rasters; the general model at the paper's resolution only). Stop times, what leaves the
//! domain, and the general model's motion and curvature.

use std::path::{Path, PathBuf};

use super::draw::{Field, Maps};
use super::said::test8 as said;
use super::{RunName, Said, Spec, Test, read, set_correction, stop, tag};
use crate::physics::correction::Correction::{self, J, Mixed, MixedStar, NC, Slope, Velocity};
use crate::study::claims::{Claim, Verdict};
use crate::study::measure;

const RP: &str = "test8-gray99-rp40.ron";
const POULIQUEN: &str = "test8-gray99-rp40-pouliquen.ron";
const GENERAL: &str = "test8-gray99-general.ron";

#[derive(Clone, Copy)]
enum Run {
    /// RP40, Coulomb 30°, with a correction.
    Coulomb(Correction),
    /// RP40-J, Pouliquen with L = 3.9 mm.
    PouliquenJ,
    /// RP40-J, Pouliquen with δ1, δ2, δ3 raised by 1.5°.
    PouliquenJPlus,
    /// The general model (SHALTOP-like, C = 1).
    General,
    /// The general model without curvature (𝓗 = 0).
    GeneralFlat,
}

impl RunName for Run {
    fn folder(self) -> String {
        match self {
            Run::Coulomb(c) => format!("coulomb-{}", tag(c)),
            Run::PouliquenJ => "pouliquen-J".into(),
            Run::PouliquenJPlus => "pouliquen-J-plus1.5".into(),
            Run::General => "general".into(),
            Run::GeneralFlat => "general-H0".into(),
        }
    }
}

pub fn test(quick: bool) -> Test {
    let cells: &[&str] = if quick { &["cells=168x51"] } else { &[] };
    let with = |extra: &[&str]| -> Vec<String> {
        cells.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    let spec = |run: Run, scene: &str, set: Vec<String>| Spec {
        name: run.folder(),
        scene: scene.into(),
        set,
        until: 2.5,
    };
    let mut specs = Vec::new();
    for c in [J, NC, MixedStar, Velocity, Slope, Mixed] {
        specs.push(spec(Run::Coulomb(c), RP, with(&[&set_correction(c)])));
    }
    specs.push(spec(Run::PouliquenJ, POULIQUEN, with(&[])));
    specs.push(spec(
        Run::PouliquenJPlus,
        POULIQUEN,
        with(&["delta1=22.5", "delta2=32.2", "delta3=23.7"]),
    ));
    if !quick {
        specs.push(Spec::new(Run::General, GENERAL, &[], 2.5));
        specs.push(Spec::new(
            Run::GeneralFlat,
            GENERAL,
            &["curvature=false"],
            2.5,
        ));
    }
    Test {
        id: "test8",
        title: "Test 8: the Gray, Wieland & Hutter chute (RP40; general model)",
        specs,
        texts: vec![],
        views: vec![Run::Coulomb(J).folder()],
        judge,
        figures,
    }
}

fn judge(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    for (id, run, what, src) in [
        (
            "T8.stop-coulomb-J",
            Run::Coulomb(J),
            "RP40-J (Coulomb 30°) stops when the experiment does",
            "§5.8, Fig. 31",
        ),
        (
            "T8.stop-pouliquen-J",
            Run::PouliquenJ,
            "RP40-J (Pouliquen, L = 3.9 mm) stops at the correct time",
            "§5.8, Fig. 33",
        ),
        (
            "T8.stop-pouliquen-J+1.5",
            Run::PouliquenJPlus,
            "RP40-J (Pouliquen, δ1,2,3 + 1.5°) stops at the correct time",
            "§5.8, Fig. 33",
        ),
    ] {
        v.push(Said::new(id, src, "1.79 s", what).judged(|| {
            let r = read(dir, run)?;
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
    v.push(said::OUT_OF_DOMAIN.judged(|| {
        let mut parts = Vec::new();
        let mut ok = true;
        for (c, out) in [
            (Velocity, true),
            (Slope, true),
            (Mixed, true),
            (J, false),
            (MixedStar, false),
        ] {
            let r = read(dir, Run::Coulomb(c))?;
            let frac = r.record.outflow / r.diagnostics[0].mass;
            ok &= (frac > 0.01) == out;
            parts.push(format!("{} {:.1} %", c.label(), 100.0 * frac));
        }
        Ok((
            format!(
                "mass out of the domain by 2.5 s: {} (out: more than 1 %)",
                parts.join(", ")
            ),
            Verdict::of(ok),
        ))
    }));
    if dir.join(Run::General.folder()).is_dir() {
        v.push(said::GENERAL_MOVING.judged(|| {
            let r = read(dir, Run::General)?;
            let t = r.record.stop_time;
            Ok((stop(&r), Verdict::of(t.is_nan() || t > 1.79)))
        }));
        v.push(said::CURVATURE.judged(|| {
            let front = |run| -> Result<f64, String> {
                Ok(measure::wet_extent(&read(dir, run)?.snapshot(1.0)?, 1e-3).1)
            };
            let (with, without) = (front(Run::General)?, front(Run::GeneralFlat)?);
            Ok((
                format!("fronts at t = 1 s (X, H > 1 mm): with 𝓗 {with:.3}, 𝓗 = 0 {without:.3}"),
                Verdict::of(without > with),
            ))
        }));
    }
    v.push(said::EXPERIMENT.no_data("experimental data not available here"));
    v
}

fn figures(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, String> {
    Maps {
        id: "test8",
        t: 2.5,
        title: "Test 8, t = 2.5 s (cf. Figs. 31, 33; no experimental data here)",
        field: Field::Thickness,
        window: None,
    }
    .draw(
        dir,
        out,
        &[
            (Run::Coulomb(J), "RP40-J, Coulomb 30°"),
            (Run::PouliquenJ, "RP40-J, Pouliquen"),
        ],
    )
}

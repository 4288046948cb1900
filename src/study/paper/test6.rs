//! Test 6 (§5.6, Figs. 25, 26): a cap on a 20° plane, δ0 = 58° (RP20): at t = 0.05 s RP20-J
//! moves only at the front, RP20-NC only at the rear.

use std::path::{Path, PathBuf};

use super::draw::{Field, Maps};
use super::{RunName, Said, Spec, Test, pick, read, set_correction};
use crate::physics::correction::Correction::{self, J, NC};
use crate::study::claims::{Claim, Verdict};
use crate::study::measure::{self, Plane};

const SCENE: &str = "test6-cap-20-2d.ron";

#[derive(Clone, Copy)]
enum Run {
    /// The initial state (t = 0).
    Initial,
    /// A correction's run to 0.05 s.
    Flow(Correction),
}

impl RunName for Run {
    fn folder(self) -> String {
        match self {
            Run::Initial => "initial".into(),
            Run::Flow(c) => c.label().into(),
        }
    }
}

pub fn test(quick: bool) -> Test {
    let cells = pick(quick, "cells=300x400", "cells=750x1000");
    let mut specs = vec![Spec::new(Run::Initial, SCENE, &[cells], 0.0)];
    for c in [J, NC] {
        specs.push(Spec::new(
            Run::Flow(c),
            SCENE,
            &[cells, &set_correction(c)],
            0.05,
        ));
    }
    Test {
        id: "test6",
        title: "Test 6: a cap on a 20° plane, δ0 = 58° (RP20)",
        specs,
        texts: vec![],
        views: vec![Run::Flow(J).folder(), Run::Flow(NC).folder()],
        judge,
        figures,
    }
}

fn judge(dir: &Path) -> Vec<Claim> {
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
        v.push(Said::new(id, "§5.6", paper, what).judged(|| {
            let c = read(dir, Run::Initial)?.final_cells()?;
            let (f, r) = measure::edge_slopes(&c, plane, c.centre_row());
            let m = if front { f } else { r };
            Ok((
                format!("{m:.2}° (at the wet edge)"),
                Verdict::of((m - value).abs() < 0.05),
            ))
        }));
    }
    for (c, front_moves) in [(J, true), (NC, false)] {
        let id = format!("T6.motion-{}", c.label());
        let what = format!(
            "δ0 = 58°, t = 0.05 s: RP20-{} moves only at the {}",
            c.label(),
            if front_moves { "front" } else { "rear" }
        );
        let paper = if front_moves {
            "front only"
        } else {
            "rear only"
        };
        v.push(Said::new(&id, "§5.6, Fig. 26", paper, &what).judged(|| {
            let cells = read(dir, Run::Flow(c))?.final_cells()?;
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

fn figures(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, String> {
    Maps {
        id: "test6",
        t: 0.05,
        title: "Test 6, δ0 = 58°, t = 0.05 s (cf. Fig. 26)",
        field: Field::Discharge,
        window: Some(((1.0, 4.0), (-1.6, 1.6))),
    }
    .draw(
        dir,
        out,
        &[(Run::Flow(J), "RP20-J"), (Run::Flow(NC), "RP20-NC")],
    )
}

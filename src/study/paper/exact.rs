//! The exact solutions beside the paper's tests: the dam break on 35° (Mangeney et al.
//! 2000) and its observed order, the sliding layer (accelerating and stopping), and the
//! Savage–Hutter similarity solution (Hutter et al. 1993). Their scenes are generated
//! (`study::exact`) and written beside the runs.

use std::path::{Path, PathBuf};

use super::draw::{chart, series};
use super::said::exact as said;
use super::{RunName, Said, Spec, Test, read};
use crate::study::claims::{Claim, Verdict};
use crate::study::exact::{DamBreak, Similarity, SlidingLayer};
use crate::study::figures::{Series, write_chart};
use crate::study::folder::Cells;

#[derive(Clone, Copy)]
enum Run {
    /// Dam break on `cells` cells at an order.
    Dam(usize, u8),
    /// The similarity solution on `cells` cells, first order.
    Similarity(usize),
    /// The sliding layer with δ (degrees).
    Layer(f64),
}

impl RunName for Run {
    fn folder(self) -> String {
        match self {
            Run::Dam(n, o) => format!("dam-{n}-o{o}"),
            Run::Similarity(n) => format!("similarity-{n}"),
            Run::Layer(d) => format!("layer-{d}"),
        }
    }
}

impl Run {
    /// The generated scene's file name.
    fn scene_file(self) -> String {
        match self {
            Run::Dam(n, o) => format!("dam-break-{n}-o{o}.ron"),
            Run::Similarity(n) => format!("similarity-{n}.ron"),
            Run::Layer(d) => format!("sliding-layer-{d}.ron"),
        }
    }
}

/// The dam-break runs: three first-order grids for the order, one second-order.
const DAMS: [Run; 4] = [
    Run::Dam(260, 1),
    Run::Dam(520, 1),
    Run::Dam(1040, 1),
    Run::Dam(520, 2),
];
/// The similarity runs, for the order.
const SIMILARITY: [Run; 3] = [
    Run::Similarity(225),
    Run::Similarity(450),
    Run::Similarity(900),
];

fn layer(delta: f64) -> SlidingLayer {
    SlidingLayer {
        theta: 30.0,
        delta,
        u0: 2.0,
        gravity: 9.81,
    }
}

pub fn test() -> Test {
    let (dam, sim) = (DamBreak::default(), Similarity::default());
    let mut specs = Vec::new();
    let mut texts = Vec::new();
    let runs = DAMS
        .into_iter()
        .chain(SIMILARITY)
        .chain([Run::Layer(20.0), Run::Layer(40.0)]);
    for run in runs {
        let (text, until) = match run {
            Run::Dam(n, o) => (dam.scene(n, o), dam.t),
            Run::Similarity(n) => (sim.scene(n, 1), sim.t),
            Run::Layer(d) => (layer(d).scene(3.0), 1.0),
        };
        let file = run.scene_file();
        specs.push(Spec::new(run, &format!("exact:{file}"), &[], until));
        texts.push((file, text));
    }
    Test {
        id: "exact",
        title: "Exact solutions",
        specs,
        texts,
        views: vec![],
        judge,
        figures,
    }
}

fn judge(dir: &Path) -> Vec<Claim> {
    let mut v = Vec::new();
    let dam = DamBreak::default();
    v.push(said::DAM_BREAK.judged(|| {
        let (e, (p1, p2)) = errors(dir, DAMS, |c| dam.l1(&c.x, &c.h, c.x[1] - c.x[0]))?;
        Ok((
            format!(
                "L1 {:.4}, {:.4}, {:.4} on 260, 520, 1040 cells: orders {p1:.2}, {p2:.2}; second order {:.4} on 520",
                e[0], e[1], e[2], e[3]
            ),
            Verdict::of(p1 > 0.7 && p2 > 0.7 && e[3] < e[1]),
        ))
    }));
    for (d, what) in [
        (20.0, "accelerates as g(sinθ − tanδ cosθ)"),
        (40.0, "stops at t = u0 / (g(tanδ cosθ − sinθ)) and stays"),
    ] {
        let id = format!("X.layer-{d}");
        let what = format!("Uniform layer on a periodic 30° incline, δ = {d}°, u0 = 2 m/s: {what}");
        let said = Said::new(&id, "exact solution", "exact to round-off", &what);
        v.push(said.judged(|| {
            let c = read(dir, Run::Layer(d))?.final_cells()?;
            let exact = layer(d).u(1.0);
            let err = c.u.iter().map(|&u| (-u - exact).abs()).fold(0.0, f64::max);
            Ok((
                format!("max |u − u_exact| at t = 1 s: {err:.1e} m/s"),
                Verdict::of(err < 1e-9),
            ))
        }));
    }
    let sim = Similarity::default();
    v.push(said::SIMILARITY.judged(|| {
        let (e, (p1, p2)) = errors(dir, SIMILARITY, |c| sim.l1(&c.x, &c.h, c.x[1] - c.x[0]))?;
        let (sc, g) = sim.centre_and_half_length(sim.t);
        Ok((
            format!(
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

/// The error `l1` of each run's final cells, and the observed orders between the first three
/// (grids refined by 2: log2 of successive ratios).
fn errors(
    dir: &Path,
    runs: impl IntoIterator<Item = Run>,
    l1: impl Fn(&Cells) -> f64,
) -> Result<(Vec<f64>, (f64, f64)), String> {
    let mut e = Vec::new();
    for run in runs {
        e.push(l1(&read(dir, run)?.final_cells()?));
    }
    let orders = ((e[0] / e[1]).log2(), (e[1] / e[2]).log2());
    Ok((e, orders))
}

/// (s, value) along a profile: s = −X / cosθ, the distance down the plane.
fn along(c: &Cells, cos: f64, value: impl Fn(usize) -> f64) -> Vec<(f64, f64)> {
    (0..c.len()).map(|k| (-c.x[k] / cos, value(k))).collect()
}

/// The axis of the exact solutions' figures.
const DOWNSLOPE: &str = "s, downslope along the plane (m)";

fn figures(dir: &Path, out: &Path) -> Result<Vec<PathBuf>, String> {
    let fig = out.join("figures");
    let mut files = Vec::new();
    let dam = DamBreak::default();
    let c = read(dir, Run::Dam(1040, 1))?.final_cells()?;
    let c2 = read(dir, Run::Dam(520, 2))?.final_cells()?;
    let s = against_exact(
        dam.theta,
        ("exact (Mangeney et al. 2000)", |x| dam.h(x)),
        &[
            ("RP35-NC, first order, 1040 cells", 0, false, &c),
            ("RP35-NC, second order, 520 cells", 1, true, &c2),
        ],
    );
    let ch = chart("Dam break on 35°, δ = 20°, t = 1 s", DOWNSLOPE, "H (m)", s);
    files.extend(write_chart(&fig.join("exact-dam-break"), &ch)?);
    let sim = Similarity::default();
    let c = read(dir, Run::Similarity(900))?.final_cells()?;
    let s = against_exact(
        sim.theta,
        ("exact (Savage–Hutter similarity solution)", |x| sim.h(x)),
        &[("RP35-NC, first order, 900 cells", 0, true, &c)],
    );
    let mut ch = chart(
        "Parabolic cap on 35°, δ = 20°, t = 1 s",
        DOWNSLOPE,
        "H (m)",
        s,
    );
    ch.x_range = Some((-1.5, 4.5));
    files.extend(write_chart(&fig.join("exact-similarity"), &ch)?);
    Ok(files)
}

/// The curves of an exact solution's figure on a plane of slope `theta` (degrees): the exact
/// H (its label and H(X)) on the cells of the first run, the finest, then the final H of
/// each run (label, colour, dashed, cells), all along s.
fn against_exact(
    theta: f64,
    (label, h): (&str, impl Fn(f64) -> f64),
    runs: &[(&str, usize, bool, &Cells)],
) -> Vec<Series> {
    let cos = theta.to_radians().cos();
    let on = runs[0].3;
    let mut s = vec![series(
        label.into(),
        5,
        false,
        along(on, cos, |k| h(on.x[k])),
    )];
    for &(label, colour, dashed, c) in runs {
        s.push(series(
            label.into(),
            colour,
            dashed,
            along(c, cos, |k| c.h[k]),
        ));
    }
    s
}

//! Grid refinement of releases that stop (issue 16, item 2): Test 2 at δ0 = 30°, a column
//! collapsing onto a horizontal plane (1D) and a pile on a gentle slope (2D), at orders 1
//! and 2, each on four grids refined by 2 and a reference grid twice finer again. For each
//! grid: the deposit's L1 distance to the reference (the reference's cells averaged onto
//! the coarser grid, relative to the volume), the front at the end (downslope end of the
//! cells thicker than 1e-3 of the initial maximum), and the stop time under the three
//! definitions of `cli::stopwatch` (kinetic energy below 0.1 % of its peak; every cell
//! thicker than that threshold at rest; front speed below 1 cm/s), with the observed orders
//! log2(e_h / e_{h/2}). `docs/refinement.md` holds the tables and what they show.
//!
//! The runs take minutes: `cargo test --release --no-default-features --test refinement --
//! --ignored --nocapture` prints the tables (`REFINE=collapse`, `pile` or `test2` runs one;
//! `REST=onesided` or `REST=centred` one rest criterion, `solver::RestCriterion`; both by
//! default).

mod common;

use common::load;
use repose::cli::stopwatch::StopWatch;
use repose::solver::Solver;

/// One grid's outcome.
struct Outcome {
    h: Vec<f64>,
    nx: usize,
    ny: usize,
    /// X of the front at the end.
    front: f64,
    watch: StopWatch,
    /// ΔX̂ ΔY of a cell (the volume measure of H).
    area: f64,
    steps: u64,
}

/// A release and its grids.
struct Case {
    name: &'static str,
    scene: &'static str,
    /// (nx, ny) of the four grids and the reference, coarse to fine.
    grids: [(usize, usize); 5],
    t_end: f64,
    /// +1: the front is the largest X of the deposit; −1: the smallest.
    front_side: f64,
}

fn kinetic_energy(s: &Solver) -> f64 {
    (0..s.grid.cells())
        .map(|k| {
            let v = s.speed(k);
            0.5 * s.volume(k) * v * v
        })
        .sum()
}

fn run(case: &Case, (nx, ny): (usize, usize), order: u8, rest: &str) -> Outcome {
    let cells = if ny > 1 {
        format!("cells={nx}x{ny}")
    } else {
        format!("cells={nx}")
    };
    let t_end = format!("t_end={}", case.t_end);
    let order_set = format!("order={order}");
    let rest_set = format!("rest_criterion={rest}");
    let mut s = load(case.scene, &[&cells, &order_set, &t_end, &rest_set])
        .build()
        .unwrap();
    let h0 = s.state.h.iter().fold(0.0f64, |m, &h| m.max(h));
    let wet = 1e-3 * h0;
    let mut watch = StopWatch::default();
    while s.time() < case.t_end {
        s.step(case.t_end - s.time()).unwrap();
        if s.steps.is_multiple_of(4) || s.time() >= case.t_end {
            let ke = kinetic_energy(&s);
            watch.record(&s, ke, wet);
        }
    }
    let g = &s.grid;
    let xs = (0..g.cells())
        .filter(|&k| s.state.h[k] > wet)
        .map(|k| g.x(k % g.nx));
    let front = if case.front_side > 0.0 {
        xs.fold(f64::NEG_INFINITY, f64::max)
    } else {
        xs.fold(f64::INFINITY, f64::min)
    };
    Outcome {
        nx: g.nx,
        ny: g.ny,
        front,
        watch,
        area: s.cell_area(),
        steps: s.steps,
        h: s.state.h.clone(),
    }
}

/// ∑ |H_coarse − ⟨H_fine⟩| over the coarse cells, relative to the fine volume, the fine
/// cells averaged over each coarse cell (the grids nest: nx and ny divide).
fn l1_distance(c: &Outcome, f: &Outcome) -> f64 {
    let (rx, ry) = (f.nx / c.nx, f.ny / c.ny);
    assert!(rx * c.nx == f.nx && ry * c.ny == f.ny, "grids do not nest");
    let mut d = 0.0;
    for j in 0..c.ny {
        for i in 0..c.nx {
            let mut m = 0.0;
            for jj in 0..ry {
                for ii in 0..rx {
                    m += f.h[(j * ry + jj) * f.nx + i * rx + ii];
                }
            }
            m /= (rx * ry) as f64;
            d += (c.h[j * c.nx + i] - m).abs() * c.area;
        }
    }
    d / (f.h.iter().sum::<f64>() * f.area)
}

fn order_of(e: &[f64], k: usize) -> String {
    if k + 1 < e.len() && e[k] > 0.0 && e[k + 1] > 0.0 {
        format!("{:.2}", (e[k] / e[k + 1]).log2())
    } else {
        "".into()
    }
}

fn t(o: Option<f64>) -> String {
    o.map_or("—".into(), |t| format!("{t:.3}"))
}

/// Runs `case` at `order` on its grids and prints the table; returns the deposit distances
/// and the front offsets to the reference.
fn study(case: &Case, order: u8, rest: &str) -> (Vec<f64>, Vec<f64>) {
    let runs: Vec<Outcome> = case
        .grids
        .iter()
        .map(|&g| run(case, g, order, rest))
        .collect();
    let reference = &runs[4];
    let e: Vec<f64> = runs[..4]
        .iter()
        .map(|r| l1_distance(r, reference))
        .collect();
    let df: Vec<f64> = runs[..4]
        .iter()
        .map(|r| (r.front - reference.front).abs())
        .collect();
    println!(
        "\n{} — order {order}, rest criterion {rest} (reference {}×{})",
        case.name, reference.nx, reference.ny
    );
    println!(
        "| grid | L1(H − H_ref)/V | order | front X | |front − ref| | order | t_stop KE 0.1 % | t_stop rest | t_stop front 1 cm/s | steps |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (k, r) in runs.iter().enumerate() {
        let grid = if r.ny > 1 {
            format!("{}×{}", r.nx, r.ny)
        } else {
            r.nx.to_string()
        };
        let (ek, ok, dk, odk) = if k < 4 {
            (
                format!("{:.3e}", e[k]),
                order_of(&e, k),
                format!("{:.4}", df[k]),
                order_of(&df, k),
            )
        } else {
            ("(ref)".into(), "".into(), "(ref)".into(), "".into())
        };
        println!(
            "| {grid} | {ek} | {ok} | {:.4} | {dk} | {odk} | {} | {} | {} | {} |",
            r.front,
            t(r.watch.below_since),
            t(r.watch.rest_since),
            t(r.watch.front_since),
            r.steps
        );
    }
    (e, df)
}

/// The rest criteria to study: `REST=onesided`, `centred` or both comma-separated
/// (default both).
fn criteria() -> Vec<String> {
    std::env::var("REST")
        .unwrap_or_else(|_| "onesided,centred".into())
        .split(',')
        .map(|s| s.trim().to_string())
        .collect()
}

fn wanted(name: &str) -> bool {
    std::env::var("REFINE").map_or(true, |v| v == name)
}

const COLLAPSE: Case = Case {
    name: "Column collapse onto a horizontal plane (scenes/column-collapse-1d.ron)",
    scene: "column-collapse-1d.ron",
    grids: [(200, 1), (400, 1), (800, 1), (1600, 1), (3200, 1)],
    t_end: 2.0,
    front_side: 1.0,
};

const PILE: Case = Case {
    name: "Pile on a gentle slope, 2D (scenes/pile-gentle-slope-2d.ron)",
    scene: "pile-gentle-slope-2d.ron",
    grids: [(30, 24), (60, 48), (120, 96), (240, 192), (480, 384)],
    t_end: 2.0,
    front_side: -1.0,
};

const TEST2: Case = Case {
    name: "Test 2, δ0 = 30° (scenes/test2-wedge-45-to-horizontal.ron)",
    scene: "test2-wedge-45-to-horizontal.ron",
    grids: [(875, 1), (1750, 1), (3500, 1), (7000, 1), (14000, 1)],
    t_end: 8.0,
    front_side: -1.0,
};

/// The deposits converge: each grid's distance to the reference is smaller than the
/// coarser grid's (an observed order above 0).
fn converges(e: &[f64], what: &str) {
    for k in 0..e.len() - 1 {
        assert!(e[k + 1] < e[k], "{what}: no convergence, {e:?}");
    }
}

#[test]
#[ignore = "a study: minutes of runs; see docs/refinement.md"]
fn refinement_of_releases_that_stop() {
    for case in [&COLLAPSE, &PILE, &TEST2] {
        if !wanted(case_key(case)) {
            continue;
        }
        for rest in criteria() {
            for order in [1, 2] {
                let (e, _) = study(case, order, &rest);
                converges(&e, case.name);
            }
        }
    }
}

fn case_key(case: &Case) -> &'static str {
    match case.scene {
        "column-collapse-1d.ron" => "collapse",
        "pile-gentle-slope-2d.ron" => "pile",
        _ => "test2",
    }
}

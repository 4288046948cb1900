//! `repose bench [--quick] [--csv] [--only CASE/MODEL/ORDER]`: cell updates per second of the solver on the paper's
//! grids (Test 1 in 1D, Test 5 in 2D at 480 × 320, Test 8's chute at 8.5 mm with the general
//! model) and a 512 × 512 dam break with a wet/dry front, first and second order, with RPθ
//! and with the general-topography model (model `GEN`), and the same dam break onto a wet
//! layer (no dry cell to skip). `RAYON_NUM_THREADS=1` measures one thread. The `wet` column is
//! the fraction of cells with H > 0 in the timed state.
//!
//! Each case builds the scene and runs it to t = 0.25 s, so that the pile is flowing; every
//! batch then starts from that same state and runs 100 steps. The table gives
//! the median and the spread (min–max) over the batches. A cell update is one cell advanced
//! by one time step (both stages, for second order).

use std::time::Instant;

use super::CliError;
use crate::scene::{LoadedScene, overrides};

/// Simulated time run before timing, s.
const WARM_UP_S: f64 = 0.25;

/// Steps in one timed batch (a fifth of it with `--quick`).
const STEPS_PER_BATCH: u64 = 100;

/// A benchmark case: a scene run at one order of the scheme.
#[derive(Clone, Copy, Debug)]
pub struct Case {
    pub name: &'static str,
    pub model: &'static str,
    pub scene: &'static str,
    pub order: u8,
}

/// A dam break with a wet/dry front on a 512 × 512 grid (the performance issue's case): a
/// layer of 1 m released on a 30° plane with Coulomb 20°, flowing into a dry domain.
const DAM_512: &str = include_str!("../../scenes/bench/dam-512.ron");

/// The same dam break with the general-topography model (eq. 32) over the bed
/// z = X tan30°: same physics, so the two rows compare the schemes' costs.
const DAM_512_GENERAL: &str = include_str!("../../scenes/bench/dam-512-general.ron");

/// The same dam break onto a layer 5 cm thick that covers the whole plane: no dry cell, so
/// the sweep skips nothing (the dry-cell skipping is part of the speed of the other cases).
const DAM_512_WET: &str = include_str!("../../scenes/bench/dam-512-wet.ron");

/// The wet dam break with the general-topography model.
const DAM_512_WET_GENERAL: &str = include_str!("../../scenes/bench/dam-512-wet-general.ron");

/// The cases, embedded so that `repose bench` runs from anywhere.
pub fn cases() -> Vec<Case> {
    const TEST1: &str = include_str!("../../scenes/test1-parabola-45.ron");
    const TEST5: &str = include_str!("../../scenes/test5-parabola-45-2d.ron");
    const TEST8: &str = include_str!("../../scenes/test8-gray99-analytic.ron");
    // (case, model, scene, orders), in the order of the table.
    let table: [(&'static str, &'static str, &'static str, &[u8]); 7] = [
        ("dam-2d-512x512", "RP30", DAM_512, &[1, 2]),
        ("test1-1d", "RP45", TEST1, &[1, 2]),
        ("test5-2d-480x320", "RP45", TEST5, &[1, 2]),
        ("dam-2d-512x512", "GEN", DAM_512_GENERAL, &[1, 2]),
        ("dam-wet-2d-512x512", "RP30", DAM_512_WET, &[1, 2]),
        ("dam-wet-2d-512x512", "GEN", DAM_512_WET_GENERAL, &[1, 2]),
        ("test8-2d-361x118", "GEN", TEST8, &[2]),
    ];
    table
        .into_iter()
        .flat_map(|(name, model, scene, orders)| {
            orders.iter().map(move |&order| Case {
                name,
                model,
                scene,
                order,
            })
        })
        .collect()
}

/// One measured case.
#[derive(Clone, Debug)]
pub struct Measurement {
    pub case: String,
    pub model: String,
    pub order: u8,
    pub threads: usize,
    pub cells: usize,
    pub steps: u64,
    pub wall_s: f64,
    pub median: f64,
    pub min: f64,
    pub max: f64,
    /// Fraction of the cells with H > 0 in the timed state (the sweeps skip the cells no
    /// wet cell can reach).
    pub wet: f64,
}

/// Measures one case with `batches` batches of about `batch_s` seconds each.
pub fn measure(
    case: &Case,
    batches: usize,
    batch_s: f64,
    batch_steps: u64,
) -> Result<Measurement, CliError> {
    measure_with(case, &[], WARM_UP_S, batches, batch_s, batch_steps)
}

/// `measure` with more overrides (`extra`, after the case's own) and warm-up time.
pub fn measure_with(
    case: &Case,
    extra: &[String],
    warm_up_s: f64,
    batches: usize,
    batch_s: f64,
    batch_steps: u64,
) -> Result<Measurement, CliError> {
    let mut loaded =
        LoadedScene::parse(case.scene, case.name).map_err(|e| CliError::failure(e.to_string()))?;
    let order = format!("order={}", case.order);
    for s in std::iter::once(order.as_str()).chain(extra.iter().map(String::as_str)) {
        overrides::apply(&mut loaded.scene, s).map_err(CliError::failure)?;
    }
    let mut solver = loaded
        .build()
        .map_err(|e| CliError::failure(e.to_string()))?;
    let cells = solver.grid.cells();
    // Bring the pile into motion, then time every batch from that same flowing state, so
    // that all batches measure the same work.
    solver
        .advance_to(warm_up_s)
        .map_err(|e| CliError::failure(e.to_string()))?;
    let flowing_2d = solver.grid.is_2d();
    let wet = solver.state.h.iter().filter(|&&h| h > 0.0).count() as f64 / cells as f64;
    let flowing = solver;
    let step = |solver: &mut crate::solver::Solver| {
        solver
            .step(f64::INFINITY)
            .map(|_| ())
            .map_err(|e| CliError::failure(e.to_string()))
    };
    // A batch is a fixed number of steps from the flowing state, so that every batch does
    // the same work; the number of batches fills the time budget (a first batch, not
    // counted, says how long one takes). Its first step is not timed: a cloned solver
    // rebuilds its buffers there.
    let batch = || -> Result<f64, CliError> {
        let mut s = flowing.clone();
        step(&mut s)?;
        let t = Instant::now();
        for _ in 0..batch_steps {
            step(&mut s)?;
        }
        Ok(t.elapsed().as_secs_f64())
    };
    let per_batch = batch()?;
    let repeats = ((batches as f64 * batch_s / per_batch).ceil() as usize).clamp(batches, 200);
    let mut rates = Vec::new();
    let (mut steps, mut wall) = (0u64, 0.0);
    for _ in 0..repeats {
        let w = batch()?;
        rates.push(cells as f64 * batch_steps as f64 / w);
        steps += batch_steps;
        wall += w;
    }
    rates.sort_by(|a, b| a.total_cmp(b));
    Ok(Measurement {
        case: case.name.into(),
        model: case.model.into(),
        order: case.order,
        threads: if flowing_2d {
            rayon::current_num_threads()
        } else {
            1
        },
        cells,
        steps,
        wall_s: wall,
        median: rates[rates.len() / 2],
        min: rates[0],
        max: rates[rates.len() - 1],
        wet,
    })
}

impl Case {
    /// The case's key, `case/model/order`, as `--only` matches it.
    pub fn key(&self) -> String {
        format!("{}/{}/{}", self.name, self.model, self.order)
    }
}

/// Runs the cases (those whose key contains one of `only`, or all when it is empty) and
/// prints the table (or CSV).
pub fn bench(quick: bool, csv: bool, only: &[String]) -> Result<Vec<Measurement>, CliError> {
    let selected: Vec<Case> = cases()
        .into_iter()
        .filter(|c| only.is_empty() || only.iter().any(|o| c.key().contains(o.as_str())))
        .collect();
    if selected.is_empty() {
        let keys: Vec<String> = cases().iter().map(Case::key).collect();
        return Err(CliError::input(format!(
            "no benchmark case matches --only {}; the cases are: {}",
            only.join(", "),
            keys.join(", ")
        )));
    }
    // (batches at least, seconds per batch on average): about 1 s per case with --quick.
    let (batches, batch_s) = if quick { (5, 0.2) } else { (11, 1.0) };
    if csv {
        println!("case,model,order,threads,cells,steps,median_cell_updates_per_s");
    } else {
        println!(
            "{:<20} {:<6} {:>5} {:>7} {:>8} {:>5} {:>7} {:>8} {:>12} {:>25}",
            "case",
            "model",
            "order",
            "threads",
            "cells",
            "wet",
            "steps",
            "wall_s",
            "median_cu/s",
            "spread (min-max)"
        );
    }
    let mut all = Vec::new();
    for case in selected {
        let batch_steps = if quick {
            STEPS_PER_BATCH / 5
        } else {
            STEPS_PER_BATCH
        };
        let m = measure(&case, batches, batch_s, batch_steps)?;
        if csv {
            println!(
                "{},{},{},{},{},{},{:.4e}",
                m.case, m.model, m.order, m.threads, m.cells, m.steps, m.median
            );
        } else {
            println!(
                "{:<20} {:<6} {:>5} {:>7} {:>8} {:>5.2} {:>7} {:>8.2} {:>12.3e} {:>12.3e}-{:<12.3e}",
                m.case,
                m.model,
                m.order,
                m.threads,
                m.cells,
                m.wet,
                m.steps,
                m.wall_s,
                m.median,
                m.min,
                m.max
            );
        }
        all.push(m);
    }
    Ok(all)
}

/// One row of the scaling table.
#[derive(Clone, Debug)]
pub struct ScalingRow {
    pub model: &'static str,
    pub cells: usize,
    /// Median cell updates per second with 1 and 2 threads.
    pub one: f64,
    pub two: f64,
}

/// `repose bench --scaling`: the wet dam break (no dry cell, so every cell costs the same)
/// at first order on 128², 256², 512² and 1024² cells, both models, with one and two threads
/// (each in its own thread pool): cost linear in cells × steps shows as a constant rate
/// down each column; the last column is the speed-up of two threads over one.
pub fn scaling(quick: bool) -> Result<Vec<ScalingRow>, CliError> {
    // Full: the same warm-up as the cases (the front well inside the domain).
    let (batches, batch_s, steps, warm_up) = if quick {
        (3, 0.2, 10, 0.02)
    } else {
        (7, 0.6, 40, WARM_UP_S)
    };
    println!(
        "{:<6} {:>10} {:>14} {:>14} {:>12} {:>9}",
        "model", "cells", "1 thread cu/s", "2 threads cu/s", "ns/cell/step", "speed-up"
    );
    let mut rows = Vec::new();
    for (model, scene) in [("RP30", DAM_512_WET), ("GEN", DAM_512_WET_GENERAL)] {
        for n in [128usize, 256, 512, 1024] {
            let case = Case {
                name: "dam-wet",
                model,
                scene,
                order: 1,
            };
            let extra = [format!("cells={n}x{n}")];
            let rate = |threads: usize| -> Result<f64, CliError> {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| CliError::failure(e.to_string()))?;
                pool.install(|| measure_with(&case, &extra, warm_up, batches, batch_s, steps))
                    .map(|m| m.median)
            };
            let (one, two) = (rate(1)?, rate(2)?);
            println!(
                "{:<6} {:>10} {:>14.3e} {:>14.3e} {:>12.1} {:>9.2}",
                model,
                n * n,
                one,
                two,
                1e9 / one,
                two / one
            );
            rows.push(ScalingRow {
                model,
                cells: n * n,
                one,
                two,
            });
        }
    }
    Ok(rows)
}

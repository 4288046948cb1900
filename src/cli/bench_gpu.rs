//! `repose bench --solver gpu [--quick] [--only TEXT]`: cell updates per second of the GPU
//! solver (`gpu::rp`) on the CPU bench's RPθ cases and on dam breaks from 512² to 4096²
//! (`--quick`: up to 1024²), with the adapter named in the first line. The state is built and
//! uploaded on the CPU, brought into motion on the GPU (to t = 0.25 s, as the CPU bench),
//! then timed in batches of consecutive steps (each step reads back 20 bytes: the next Δt
//! and the negativity flag); the median and spread over the batches are given. Rates on a
//! CPU adapter (lavapipe) measure correctness, not a GPU.

use std::time::Instant;

use super::CliError;
use super::bench::Case;
use crate::gpu::{Gpu, GpuRun};
use crate::scene::{LoadedScene, overrides};

/// Simulated time run before timing, s (the CPU bench's `WARM_UP_S`).
const WARM_UP_S: f64 = 0.25;

/// The GPU cases: (case, scene, orders, `cells` override or none, in --quick too).
fn cases() -> Vec<(Case, Option<usize>, bool)> {
    let rp: Vec<Case> = super::bench::cases()
        .into_iter()
        .filter(|c| c.model != "GEN")
        .collect();
    let mut out: Vec<(Case, Option<usize>, bool)> =
        rp.into_iter().map(|c| (c, None, true)).collect();
    let dam = super::bench::cases()
        .into_iter()
        .find(|c| c.name == "dam-2d-512x512" && c.model != "GEN")
        .expect("the dam break case");
    for (n, quick) in [(1024, true), (2048, false), (4096, false)] {
        let name: &'static str = match n {
            1024 => "dam-2d-1024x1024",
            2048 => "dam-2d-2048x2048",
            _ => "dam-2d-4096x4096",
        };
        out.push((
            Case {
                name,
                order: 1,
                ..dam
            },
            Some(n),
            quick,
        ));
    }
    out
}

/// Runs the GPU cases (those whose key contains one of `only`, or all) and prints the table.
pub fn bench(quick: bool, only: &[String]) -> Result<(), CliError> {
    let gpu = Gpu::new().map_err(|e| CliError::failure(e.to_string()))?;
    println!("adapter: {}", gpu.describe());
    if gpu.is_software() {
        println!("(a CPU adapter: these rates check the path, they do not measure a GPU)");
    }
    let selected: Vec<_> = cases()
        .into_iter()
        .filter(|(c, _, q)| {
            (!quick || *q) && (only.is_empty() || only.iter().any(|o| c.key().contains(o.as_str())))
        })
        .collect();
    if selected.is_empty() {
        return Err(CliError::input(format!(
            "no GPU benchmark case matches --only {}",
            only.join(", ")
        )));
    }
    let (batches, steps) = if quick { (5, 10) } else { (11, 50) };
    println!(
        "{:<20} {:<6} {:>5} {:>9} {:>7} {:>8} {:>12} {:>25}",
        "case", "model", "order", "cells", "steps", "wall_s", "median_cu/s", "spread (min-max)"
    );
    for (case, n, _) in selected {
        let mut loaded = LoadedScene::parse(case.scene, case.name)
            .map_err(|e| CliError::failure(e.to_string()))?;
        let mut set = vec![format!("order={}", case.order)];
        if let Some(n) = n {
            set.push(format!("cells={n}x{n}"));
        }
        for s in &set {
            overrides::apply(&mut loaded.scene, s).map_err(CliError::failure)?;
        }
        let solver = loaded
            .build()
            .map_err(|e| CliError::failure(e.to_string()))?;
        let cells = solver.grid.cells();
        let fail = |e: &dyn std::fmt::Display| CliError::failure(format!("{}: {e}", case.key()));
        let mut run = GpuRun::new(&gpu, &solver).map_err(|e| fail(&e))?;
        run.advance_to(&gpu, WARM_UP_S).map_err(|e| fail(&e))?;
        let mut rates = Vec::new();
        let mut wall = 0.0;
        for _ in 0..batches {
            let t = Instant::now();
            for _ in 0..steps {
                run.step(&gpu, f64::INFINITY).map_err(|e| fail(&e))?;
            }
            let w = t.elapsed().as_secs_f64();
            wall += w;
            rates.push(cells as f64 * steps as f64 / w);
        }
        rates.sort_by(|a, b| a.total_cmp(b));
        println!(
            "{:<20} {:<6} {:>5} {:>9} {:>7} {:>8.2} {:>12.3e} {:>12.3e}-{:<12.3e}",
            case.name,
            case.model,
            case.order,
            cells,
            batches * steps,
            wall,
            rates[rates.len() / 2],
            rates[0],
            rates[rates.len() - 1]
        );
    }
    Ok(())
}

//! The GPU path (`repose::gpu`, the `gpu` feature) against the f64 CPU solver, on whatever
//! Vulkan adapter there is (Mesa's lavapipe in CI): the state's round trip, and the
//! reductions a step needs (CFL wave bound, largest speed, mass) on the paper's 2D scenes
//! in motion. Tolerances follow from f32: ε₃₂ = 2⁻²⁴ ≈ 6e-8 per rounding.
#![cfg(feature = "gpu")]

mod common;

use common::{load, skip};
use repose::gpu::{Gpu, GpuState, Reducer};
use repose::solver::Solver;

const EPS32: f64 = f32::EPSILON as f64 / 2.0;

fn gpu() -> Option<Gpu> {
    match Gpu::new() {
        Ok(g) => {
            eprintln!("GPU adapter: {}", g.describe());
            Some(g)
        }
        Err(e) => {
            skip(&format!("no GPU adapter: {e}"));
            None
        }
    }
}

/// A shipped scene run on the CPU to `t`, so that it moves.
fn moving(name: &str, set: &[&str], t: f64) -> Solver {
    let mut s = load(name, set).build().unwrap();
    s.advance_to(t).unwrap();
    s
}

/// Uploaded and read back, every value is its f32 rounding, exactly; 1D keeps qy empty.
#[test]
fn state_round_trips_through_f32_exactly() {
    let Some(g) = gpu() else { return };
    for s in [
        moving("test5-parabola-45-2d.ron", &["cells=120x80"], 0.3),
        moving("test1-parabola-45.ron", &["cells=500"], 0.3),
    ] {
        let up = GpuState::upload(&g, &s.state, s.bed()).unwrap();
        let mut back = s.state.clone();
        up.read_into(&g, &mut back).unwrap();
        let f32_of = |v: &[f64]| v.iter().map(|&x| x as f32 as f64).collect::<Vec<_>>();
        assert_eq!(back.h, f32_of(&s.state.h));
        assert_eq!(back.qx, f32_of(&s.state.qx));
        assert_eq!(back.qy, f32_of(&s.state.qy));
        assert_eq!(back.qy.is_empty(), !s.grid.is_2d());
    }
}

/// The GPU's reductions of a moving state equal the CPU solver's to f32 accuracy: the wave
/// bound and the speed within 8 ε₃₂ relative (the inputs rounded once, then a division, a
/// square root, a product and two sums, each correctly rounded), Σ H within 24 ε₃₂ of the
/// f64 sum (the rounding of the inputs, ½ ε₃₂, and the two trees and Kahan's pass of
/// `gpu::reduce`, 18 ε₃₂), on Tests 5, 6 and 7 in 2D and Test 1 in 1D.
#[test]
fn reductions_match_the_cpu_solver() {
    let Some(g) = gpu() else { return };
    let r = Reducer::new(&g);
    for (name, set, t) in [
        ("test5-parabola-45-2d.ron", &["cells=150x100"][..], 0.5),
        ("test6-cap-20-2d.ron", &["cells=150x200"][..], 0.5),
        ("test7-pouliquen-cap-23.ron", &["cells=192x60"][..], 0.5),
        ("test1-parabola-45.ron", &["cells=800"][..], 0.5),
    ] {
        let s = moving(name, set, t);
        let up = GpuState::upload(&g, &s.state, s.bed()).unwrap();
        let tot = r.totals(&g, &s.grid, &s.physics, &up).unwrap();
        let amax = s.numerics.cfl / s.stable_dt();
        let h_sum: f64 = s.state.h.iter().sum();
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        eprintln!(
            "{name}: amax {} vs {amax} ({:.1} ε), speed {} vs {} ({:.1} ε), ΣH {} vs {h_sum} ({:.1} ε)",
            tot.amax,
            rel(tot.amax, amax) / EPS32,
            tot.speed_max,
            s.max_speed(),
            rel(tot.speed_max, s.max_speed()) / EPS32,
            tot.h_sum,
            rel(tot.h_sum, h_sum) / EPS32
        );
        assert!(rel(tot.amax, amax) < 8.0 * EPS32, "{name}: amax");
        if s.max_speed() == 0.0 {
            // Test 6 at this resolution, 0.5 s: at rest; so must the GPU's speed be.
            assert_eq!(tot.speed_max, 0.0, "{name}");
        } else {
            assert!(
                rel(tot.speed_max, s.max_speed()) < 8.0 * EPS32,
                "{name}: speed"
            );
        }
        assert!(rel(tot.h_sum, h_sum) < 24.0 * EPS32, "{name}: ΣH");
    }
}

/// The mass of four million cells is summed to f32 round-off of the total, not of each cell:
/// a running f32 sum of the same values is off by hundreds of ε₃₂ (628 here); the GPU's is
/// within 24 ε₃₂.
#[test]
fn a_large_grid_is_summed_to_the_round_off_of_its_total() {
    let Some(g) = gpu() else { return };
    use repose::solver::grid::Grid;
    use repose::solver::state::State;
    let (nx, ny) = (2048, 2048);
    let grid = Grid::plane((0.0, nx as f64), (0.0, ny as f64), nx, ny);
    let physics = load("test5-parabola-45-2d.ron", &["cells=20x10"])
        .build()
        .unwrap()
        .physics;
    let h: Vec<f64> = (0..nx * ny)
        .map(|k| 0.1 + 0.05 * ((k % 977) as f64 / 977.0))
        .collect();
    let exact: f64 = h.iter().map(|&x| x as f32 as f64).sum();
    let running = h.iter().fold(0.0f32, |a, &x| a + x as f32) as f64;
    let s = State::at_rest(h, true);
    let up = GpuState::upload(&g, &s, &vec![0.0; nx * ny]).unwrap();
    let tot = Reducer::new(&g).totals(&g, &grid, &physics, &up).unwrap();
    let rel = |a: f64| (a - exact).abs() / exact;
    eprintln!(
        "ΣH of {} cells: GPU {:.2} ε, running f32 sum {:.0} ε",
        nx * ny,
        rel(tot.h_sum) / EPS32,
        rel(running) / EPS32
    );
    assert!(
        rel(running) > 100.0 * EPS32,
        "the naive sum should fail here"
    );
    assert!(rel(tot.h_sum) < 24.0 * EPS32);
    assert_eq!(tot.speed_max, 0.0);
}

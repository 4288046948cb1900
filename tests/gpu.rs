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
        let up = GpuState::upload(&g, &s.state).unwrap();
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
        let up = GpuState::upload(&g, &s.state).unwrap();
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
    let up = GpuState::upload(&g, &s).unwrap();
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

use repose::gpu::GpuRun;

/// A scene as text, built on the CPU.
fn scene(text: &str) -> Solver {
    common::solver_from(text)
}

/// Steps a GPU run `n` times and requires the state never to change by a bit.
fn assert_gpu_rest(g: &Gpu, s: &Solver, n: usize) {
    let mut run = GpuRun::new(g, s).unwrap();
    let start = run.state(g).unwrap();
    for _ in 0..n {
        run.step(g, f64::INFINITY).unwrap();
    }
    let end = run.state(g).unwrap();
    let moving = run.fields(g).unwrap().moving;
    let changed = common::changed_bits(&start.h, &end.h);
    let pushed = end.qx.iter().chain(&end.qy).filter(|&&q| q != 0.0).count();
    let moved = moving.iter().filter(|&&m| m != 0).count();
    assert_eq!(
        (changed, pushed, moved),
        (0, 0, 0),
        "H changed, momentum, moving cells"
    );
    assert!(run.time() > 0.0);
}

/// A 2D pile on RP10 whose steepest free-surface chord is 2° below δ0 stays at rest bit for
/// bit for 10⁴ steps, at both orders (its faces are all held: the hold test in f32 with an
/// allowance of 16 ε₃₂, `gpu::rp`); with δ0 8° below it (the steepest discrete chord of 8 cm
/// cells is below the continuum's) the same cells move as on the CPU in the first step.
#[test]
fn a_pile_below_its_threshold_stays_at_rest_bit_for_bit_on_the_gpu() {
    let Some(g) = gpu() else { return };
    let (theta, amplitude, radius) = (10.0f64, 0.2f64, 1.0f64);
    let (t, c, s) = (
        theta.to_radians().tan(),
        theta.to_radians().cos(),
        theta.to_radians().sin(),
    );
    let m = 2.0 * amplitude * radius;
    let steepest = ((t + m * c) / (1.0 - m * s)).atan().to_degrees();
    let pile = |delta0: f64, order: u8| {
        scene(&format!(
            "Scene(name: \"p\", model: ReferencePlane(theta: {theta}),
              domain: Plane(x: (-2.0, 2.0), y: (-2.0, 2.0), cells: (48, 48)),
              mass: Paraboloid(center: (0.0, 0.0), amplitude: {amplitude}, radius: {radius}),
              friction: Coulomb(delta0: {delta0}), correction: J, cfl: 0.9, order: {order}, t_end: 1.0)"
        ))
    };
    for order in [1, 2] {
        assert_gpu_rest(
            &g,
            &pile(steepest + 2.0, order),
            if order == 1 { 10_000 } else { 2000 },
        );
        let mut cpu = pile(steepest - 8.0, order);
        let mut run = GpuRun::new(&g, &cpu).unwrap();
        run.step(&g, f64::INFINITY).unwrap();
        cpu.step(f64::INFINITY).unwrap();
        let moving = run.fields(&g).unwrap().moving;
        let count = |m: &[u8]| m.iter().filter(|&&x| x != 0).count();
        eprintln!(
            "order {order}: moving GPU {} CPU {}",
            count(&moving),
            count(&cpu.moving)
        );
        assert!(
            count(&moving) > 0,
            "order {order}: δ0 below the chord holds"
        );
        assert_eq!(moving, cpu.moving, "order {order}: the same cells move");
    }
}

/// A lake in a bowl of B̃ on a 20° plane, level in Cartesian terms, stays at rest bit for bit
/// without friction (held by the f32 allowance alone) and with 1° and 20°, shorelines
/// included (1D and 2D, orders 1 and 2).
#[test]
fn a_lake_at_rest_stays_at_rest_on_the_gpu() {
    let Some(g) = gpu() else { return };
    for (domain, bed) in [
        ("Line(x: (0.0, 4.0), cells: 400)", "Offset(\"0.5*(X-2)^2\")"),
        (
            "Plane(x: (0.0, 4.0), y: (-2.0, 2.0), cells: (60, 60))",
            "Offset(\"0.5*((X-2)^2 + Y^2)\")",
        ),
    ] {
        for delta0 in [0.0, 1.0, 20.0] {
            for order in [1, 2] {
                let s = scene(&format!(
                    "Scene(name: \"lake\", model: ReferencePlane(theta: 20.0), domain: {domain},
                      bed: {bed}, mass: Surface(\"1.0\"), friction: Coulomb(delta0: {delta0}),
                      correction: J, cfl: 0.5, order: {order}, t_end: 1.0)"
                ));
                assert_gpu_rest(&g, &s, 500);
            }
        }
    }
}

/// L1 distance of two thickness fields relative to the first's L1 norm.
fn rel_l1(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum();
    d / a.iter().map(|x| x.abs()).sum::<f64>()
}

/// The GPU run's state, flags, J and C in a copy of the CPU solver `s`, so that the study's
/// measures read it.
fn as_solver(g: &Gpu, run: &GpuRun, s: &Solver) -> Solver {
    let mut out = s.clone();
    let f = run.fields(g).unwrap();
    let t = run.totals();
    out.restore(
        run.state(g).unwrap(),
        f.jacobian,
        f.correction,
        f.moving,
        (t.amax, t.speed_max),
        0.0,
        run.steps,
        run.last_dt,
    )
    .unwrap();
    out
}

/// The GPU and the CPU runs of `s` to `t`: (CPU, GPU as a solver, GPU steps).
fn both(g: &Gpu, s: Solver, t: f64) -> (Solver, Solver, u64) {
    let mut run = GpuRun::new(g, &s).unwrap();
    run.advance_to(g, t).unwrap();
    let gs = as_solver(g, &run, &s);
    let mut cpu = s;
    cpu.advance_to(t).unwrap();
    (cpu, gs, run.steps)
}

/// The tolerance of a thickness field after `steps` steps, as L1 distance relative to its
/// L1 norm: 16 ε₃₂ a step, the rounding of the ~16 correctly rounded operations on a cell's
/// path through a stage (face flux, residual, update, projection), accumulated linearly.
fn tolerance(steps: u64) -> f64 {
    16.0 * EPS32 * steps as f64
}

/// Tests 5, 6 and 7 at coarse grids, GPU against CPU: the thickness within `tolerance`, the
/// mass within 24 ε₃₂, and the threshold verdicts the same: T5.rear (RP45-J's centre-line
/// rear stops, NC's keeps climbing: the same rear cells), T6.motion-J and T6.motion-NC (the
/// moving cells ahead of and behind the crest), Test 7's front.
#[test]
fn tests_5_6_7_on_the_gpu_give_the_cpus_thickness_and_verdicts() {
    let Some(g) = gpu() else { return };
    use repose::study::folder::Cells;
    use repose::study::measure;
    for (name, set, t) in [
        (
            "test5-parabola-45-2d.ron",
            vec!["cells=120x80", "correction=J"],
            0.3,
        ),
        (
            "test5-parabola-45-2d.ron",
            vec!["cells=120x80", "correction=NC"],
            0.3,
        ),
        (
            "test5-parabola-45-2d.ron",
            vec!["cells=120x80", "order=2"],
            0.3,
        ),
        (
            "test6-cap-20-2d.ron",
            vec!["cells=150x200", "correction=J"],
            0.05,
        ),
        (
            "test6-cap-20-2d.ron",
            vec!["cells=150x200", "correction=NC"],
            0.05,
        ),
        ("test7-pouliquen-cap-23.ron", vec!["cells=192x60"], 0.5),
    ] {
        let s = load(name, &set).build().unwrap();
        let (cpu, gs, steps) = both(&g, s, t);
        let e = rel_l1(&cpu.state.h, &gs.state.h);
        let (mc, mg) = (cpu.mass(), gs.mass());
        let (fc, rc) = measure::moving_ahead_and_behind(&Cells::of(&cpu), 0.3);
        let (fg, rg) = measure::moving_ahead_and_behind(&Cells::of(&gs), 0.3);
        let j0 = cpu.grid.ny / 2;
        let (rear_c, rear_g) = (common::rear_of_row(&cpu, j0), common::rear_of_row(&gs, j0));
        eprintln!(
            "{name} {set:?}: {steps} steps, H L1 rel {e:.2e} (tolerance {:.2e}), mass {:.1} ε₃₂, \
             moving ahead/behind CPU {fc}/{rc} GPU {fg}/{rg}, centre-line rear {rear_c} / {rear_g}",
            tolerance(steps),
            (mc - mg).abs() / mc / EPS32
        );
        assert!(e < tolerance(steps), "{name} {set:?}: H differs by {e:e}");
        assert!((mc - mg).abs() < 24.0 * EPS32 * mc, "{name} {set:?}: mass");
        assert_eq!(
            (fc > 0, rc > 0),
            (fg > 0, rg > 0),
            "{name} {set:?}: which side moves"
        );
        assert_eq!(rear_c, rear_g, "{name} {set:?}: the centre-line rear");
    }
}

/// Every correction of Table 1 and both friction laws on a small 2D release on RP30 over a
/// wavy bed, with walls, open and periodic sides: the GPU's thickness follows the CPU's
/// within `tolerance`, or, where a threshold decision of the run is itself that sensitive,
/// within twice the CPU's own spread when its friction angles move by 1e-5° (a relative change
/// of tan δ of about 3 ε₃₂, the size of the GPU's rounding). Measured: 1e-7 in 35 of the 36
/// cases; J, Coulomb 33°, order 1 is 5.25e-5 from the CPU, and the CPU at 33.00001° is
/// 5.25e-5 from itself at 33°: a face or a cell that sits on its threshold at t ≈ 0.2 s.
#[test]
fn every_correction_and_friction_law_on_the_gpu_follows_the_cpu() {
    let Some(g) = gpu() else { return };
    let corrections = [
        "NC",
        "J",
        "JB",
        "Velocity",
        "VelocityStar",
        "Slope",
        "SlopeStar",
        "Mixed",
        "MixedStar",
    ];
    let coulomb = |e: f64| format!("Coulomb(delta0: {})", 33.0 + e);
    let pouliquen = |e: f64| {
        format!(
            "Pouliquen(beta: 0.136, L: 0.00065, gamma: 0.001, delta1: {}, delta2: {}, delta3: {})",
            21.0 + e,
            30.7 + e,
            22.2 + e
        )
    };
    let frictions: [&dyn Fn(f64) -> String; 2] = [&coulomb, &pouliquen];
    for friction in frictions {
        for c in corrections {
            for (order, sides) in [
                (
                    1,
                    "(x_min: Wall, x_max: Open, y_min: Periodic, y_max: Periodic)",
                ),
                (2, "(x_min: Open, x_max: Wall, y_min: Wall, y_max: Wall)"),
            ] {
                let s = |e: f64| {
                    scene(&format!(
                        "Scene(name: \"c\", model: ReferencePlane(theta: 30.0),
                          domain: Plane(x: (-1.5, 1.5), y: (-1.0, 1.0), cells: (60, 40)),
                          boundaries: {sides},
                          bed: Offset(\"0.1*sin(2*X)*cos(Y)\"),
                          mass: Paraboloid(center: (0.2, 0.0), amplitude: 0.25, radius: 0.6),
                          friction: {}, correction: {c}, cfl: 0.8, order: {order}, t_end: 1.0)",
                        friction(e)
                    ))
                };
                let t = 0.25;
                let (cpu, gs, steps) = both(&g, s(0.0), t);
                let e = rel_l1(&cpu.state.h, &gs.state.h);
                let what = format!("{c}, {}, order {order}", friction(0.0));
                let mut bound = tolerance(steps);
                if e >= bound {
                    for d in [-1e-5, 1e-5] {
                        let mut other = s(d);
                        other.advance_to(t).unwrap();
                        bound = bound.max(2.0 * rel_l1(&cpu.state.h, &other.state.h));
                    }
                }
                eprintln!("{what}: {steps} steps, H L1 rel {e:.2e} (bound {bound:.2e})");
                assert!(e < bound, "{what}: H differs by {e:e}");
            }
        }
    }
}

/// `repose run --solver gpu` (`engine`, `gpu::Mirrored`): the run's files are written
/// from the GPU's state, so its final thickness follows the CPU run's within `tolerance`
/// of its step count, its diagnostics conserve the volume to f32 round-off of the total
/// (24 ε₃₂, the mass sum's bound above), its record names the adapter, and its peaks are
/// at least its final thickness; a scene the GPU does not run (the general model) is said
/// on standard error and runs on the CPU, so named in `run.csv`.
#[test]
fn repose_run_on_the_gpu_writes_the_cpus_outputs_within_f32() {
    use repose::cli::run::{RunOptions, run_loaded};
    use repose::engine::SolverKind;
    use repose::output::record::RunRecord;
    use repose::study::folder::RunFolder;
    if gpu().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let set = ["cells=120x80", "t_end=0.3", "output_every=0.15"];
    let go = |solver: SolverKind, name: &str| {
        let l = load("test5-parabola-45-2d.ron", &set);
        let out = dir.path().join(name);
        run_loaded(
            &l,
            &RunOptions {
                scene: common::scene_path("test5-parabola-45-2d.ron"),
                set: set.iter().map(|s| s.to_string()).collect(),
                out: Some(out.clone()),
                quiet: true,
                solver,
                ..Default::default()
            },
        )
        .unwrap();
        RunFolder::read(&out).unwrap()
    };
    let (cpu, gpu_run) = (go(SolverKind::Cpu, "cpu"), go(SolverKind::Gpu, "gpu"));
    let rec = RunRecord::read(&gpu_run.dir).unwrap();
    assert!(rec.solver.starts_with("gpu: "), "{}", rec.solver);
    assert_eq!(RunRecord::read(&cpu.dir).unwrap().solver, "cpu");
    let (a, b) = (cpu.final_cells().unwrap(), gpu_run.final_cells().unwrap());
    let e = rel_l1(&a.h, &b.h);
    println!(
        "run --solver gpu, Test 5 120 x 80 to 0.3 s: {} steps, H L1 rel {e:.2e} (tolerance {:.2e})",
        rec.steps,
        tolerance(rec.steps)
    );
    assert!(e <= tolerance(rec.steps), "H L1 rel {e}");
    let m: Vec<f64> = gpu_run.diagnostics.iter().map(|d| d.mass).collect();
    for &x in &m {
        assert!(
            (x - m[0]).abs() <= 24.0 * EPS32 * m[0],
            "mass {x} vs {}",
            m[0]
        );
    }
    assert_eq!(gpu_run.diagnostics.len(), cpu.diagnostics.len());
    let peaks =
        repose::output::asc::AscGrid::read(&gpu_run.dir.join("peak-thickness.asc")).unwrap();
    let deposit = repose::output::asc::AscGrid::read(&gpu_run.dir.join("deposit.asc")).unwrap();
    assert!(
        peaks
            .values
            .iter()
            .zip(&deposit.values)
            .all(|(p, d)| p >= d)
    );

    // The general model: said, and run on the CPU.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_repose"))
        .args([
            "run", "--solver", "gpu", "--quiet", "--until", "0.05", "--out",
        ])
        .arg(dir.path().join("general"))
        .arg(common::scene_path("test2-wedge-shaltop.ron"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("--solver gpu: the GPU solver runs the RPθ model only")
            && err.contains("running on the CPU"),
        "{err}"
    );
    let rec = RunRecord::read(&dir.path().join("general")).unwrap();
    assert_eq!(rec.solver, "cpu");
}

/// Sources on the GPU (`gpu::Mirrored`: the flow step on the GPU, the pour on the solver
/// that holds its state, the state back to the GPU): the poured cone of the lesson (RP20,
/// walls, 50 × 50) to 1 s, both orders, holds exactly the volume poured, rate × t (to f32
/// round-off of the total: 24 ε₃₂ and the f32 rounding of each pour), and its thickness
/// follows the CPU run's within the step-count tolerance.
#[test]
fn a_pour_on_the_gpu_holds_rate_times_time_and_follows_the_cpu() {
    use repose::gpu::Mirrored;
    if gpu().is_none() {
        return;
    }
    for order in ["order=1", "order=2"] {
        let s = load("lessons/pour-cone.ron", &["cells=50x50", order])
            .build()
            .unwrap();
        let mut cpu = s.clone();
        let mut on_gpu = s.clone();
        let mut m = Mirrored::new(&s).unwrap();
        let t = 1.0;
        while on_gpu.time() < t {
            let cap = t - on_gpu.time();
            m.step(&mut on_gpu, cap).unwrap();
            if t - on_gpu.time() <= 1e-12 {
                m.set_time(&mut on_gpu, t);
            }
        }
        cpu.advance_to(t).unwrap();
        let poured = 0.004 * t;
        let steps = on_gpu.steps;
        let (vg, vc) = (on_gpu.mass(), cpu.mass());
        println!(
            "pour on the GPU, {order}: {steps} steps, volume {vg:.9e} (CPU {vc:.9e}, rate × t \
             {poured:.9e}), outflow {:e}, H L1 rel {:.2e}",
            on_gpu.outflow,
            rel_l1(&cpu.state.h, &on_gpu.state.h)
        );
        assert!((vc - poured).abs() < 1e-12, "CPU volume {vc}");
        assert!(
            (vg - poured).abs() <= (24.0 + steps as f64) * EPS32 * poured,
            "GPU volume {vg} against {poured}"
        );
        assert!(on_gpu.outflow.abs() <= 24.0 * EPS32 * poured + steps as f64 * EPS32 * poured);
        let e = rel_l1(&cpu.state.h, &on_gpu.state.h);
        assert!(e <= tolerance(steps), "H L1 rel {e}");
    }
}

/// A time step below the run's floor stops a GPU run as it stops a CPU one
/// (`SolverError::TimeStepCollapse`, naming the fastest cell), instead of crawling on.
#[test]
fn a_time_step_below_the_floor_stops_the_gpu_run() {
    use repose::gpu::Mirrored;
    use repose::solver::SolverError;
    if gpu().is_none() {
        return;
    }
    let mut s = load("test5-parabola-45-2d.ron", &["cells=60x40"])
        .build()
        .unwrap();
    s.dt_floor = 1.0; // far above any CFL step of this scene
    let mut cpu = s.clone();
    let mut m = Mirrored::new(&s).unwrap();
    let e = m.step(&mut s, 0.1).unwrap_err();
    let c = cpu.step(0.1).unwrap_err();
    match (&e, &c) {
        (
            SolverError::TimeStepCollapse { i, j, floor, .. },
            SolverError::TimeStepCollapse { i: ci, j: cj, .. },
        ) => {
            assert_eq!(*floor, 1.0);
            assert_eq!((i, j), (ci, cj), "the same fastest cell: {e} / {c}");
        }
        _ => panic!("expected a time-step collapse on both: {e} / {c}"),
    }
}

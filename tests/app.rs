//! App-level tests of the visualiser's simulation plugin with Bevy's headless set-up
//! (`MinimalPlugins`, `app.update()` with a manual clock): stepping, pause, live changes of
//! correction and friction (owned by the scene), reset, compare mode. Built with the `gui`
//! feature only.
#![cfg(feature = "gui")]

mod common;

use std::time::Duration;

use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use common::{load, rear_of_row};
use repose::app::sim::{Announce, Playback, Shown, ShownRuns, Simulation, SimulationPlugin};
use repose::physics::correction::Correction;
use repose::physics::friction::FrictionLaw;
use repose::scene::Friction;

/// The teaching scene, 50 ms of real time per `update()`.
fn app(compare: Option<&[String]>) -> App {
    app_with(
        Simulation::new(load("teaching-rear-threshold.ron", &[]), compare).unwrap(),
        50,
    )
}

/// `sim` stepped by the plugin, `ms` of real time per `update()`.
fn app_with(sim: Simulation, ms: u64) -> App {
    let mut app = App::new();
    app.add_plugins(MinimalPlugins)
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(
            ms,
        )))
        .insert_resource(sim)
        .add_plugins(SimulationPlugin);
    app.update();
    app
}

fn sim(app: &mut App) -> Mut<'_, Simulation> {
    app.world_mut().resource_mut::<Simulation>()
}

fn play(app: &mut App) -> Mut<'_, Playback> {
    app.world_mut().resource_mut::<Playback>()
}

/// Plays, and updates (2 ms apart, for the stepping thread) until the playback stops, for at
/// most 500 frames.
fn play_until_it_stops(app: &mut App) {
    play(app).playing = true;
    for _ in 0..500 {
        app.update();
        if !play(app).playing {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn updates(app: &mut App, n: usize) {
    for _ in 0..n {
        app.update();
    }
}

#[test]
fn stepping_advances_time_at_the_chosen_speed_and_pause_stops_it() {
    let mut app = app(None);
    assert_eq!(sim(&mut app).time(), 0.0);
    play(&mut app).playing = true;
    play(&mut app).speed = 0.1;
    updates(&mut app, 10);
    let t = sim(&mut app).time();
    // 10 updates of 50 ms at 0.1 simulated s per real s: 0.05 s, give or take a fixed tick.
    assert!(t > 0.03 && t <= 0.05 + 1e-9, "t = {t}");
    play(&mut app).playing = false;
    updates(&mut app, 5);
    assert_eq!(sim(&mut app).time(), t, "time moved while paused");
    // A single step advances by exactly one solver step.
    sim(&mut app).single_step();
    let s = sim(&mut app);
    assert!((s.time() - t - s.last_dt()).abs() < 1e-12);
}

#[test]
fn switching_the_correction_live_changes_the_next_step() {
    let mut app = app(None);
    play(&mut app).playing = true;
    play(&mut app).speed = 0.5;
    updates(&mut app, 4);
    let rear0 = rear_of_row(&sim(&mut app).runs[0].solver, 0);
    assert_eq!(rear0, 60.9975, "with J the rear rests");
    sim(&mut app).edit_live(Some(0), |s| s.correction = Correction::NC);
    assert_eq!(
        sim(&mut app).runs[0].solver.physics.correction,
        Correction::NC
    );
    updates(&mut app, 4);
    let rear1 = rear_of_row(&sim(&mut app).runs[0].solver, 0);
    assert!(
        rear1 > rear0 + 0.05,
        "after switching to NC the rear climbs: {rear1}"
    );
    // Friction too.
    sim(&mut app).edit_live(Some(0), |s| s.friction = Friction::glass_beads());
    assert!(matches!(
        sim(&mut app).runs[0].solver.physics.friction,
        FrictionLaw::Pouliquen(_)
    ));
    updates(&mut app, 1);
}

/// The scene owns what the panels change: a live change edits the run's scene, and the
/// solver takes it from there; a change for the reset waits for the reset.
#[test]
fn live_changes_go_to_the_scene_and_the_solver_takes_them_from_it() {
    let mut app = app(Some(&["correction=NC".to_string()]));
    let mut s = sim(&mut app);
    s.edit_live(None, |s| s.cfl = 0.3);
    s.edit_live(Some(1), |s| s.correction = Correction::MixedStar);
    s.edit_live(Some(0), |s| s.friction = Friction::glass_beads());
    let abs = repose::physics::readings::Readings {
        j_factor: repose::physics::readings::JFactor::Abs,
        ..Default::default()
    };
    s.edit_live(Some(1), |s| s.readings = abs);
    // RPθ's default is Centred: the change to OneSided must reach the solver.
    assert_eq!(
        s.runs[0].solver.numerics.rest,
        repose::solver::RestCriterion::Centred
    );
    s.edit_live(Some(0), |s| {
        s.rest_criterion = Some(repose::solver::RestCriterion::OneSided)
    });
    assert_eq!(s.runs[1].solver.physics.readings, abs);
    assert_eq!(
        s.runs[0].solver.numerics.rest,
        repose::solver::RestCriterion::OneSided
    );
    assert_eq!(s.runs[0].loaded.scene.friction, Friction::glass_beads());
    assert_eq!(s.runs[1].loaded.scene.correction, Correction::MixedStar);
    for r in &s.runs {
        assert_eq!(r.loaded.scene.cfl, 0.3);
        assert_eq!(r.solver.physics, r.loaded.physics(), "{}", r.label);
        assert_eq!(r.solver.numerics, r.loaded.numerics(), "{}", r.label);
    }
    let g = s.runs[0].solver.physics.g;
    s.set_on_reset("gravity=5").unwrap();
    s.edit_live(Some(0), |s| s.correction = Correction::J);
    assert_eq!(
        s.runs[0].solver.physics.g, g,
        "gravity applies on reset only"
    );
    s.reset();
    assert_eq!(s.runs[0].solver.physics, s.runs[0].loaded.physics());
    assert_eq!(s.runs[0].solver.physics.g, 5.0);
}

#[test]
fn reset_restores_the_initial_state() {
    let mut app = app(None);
    let h0 = sim(&mut app).runs[0].solver.state.h.clone();
    play(&mut app).playing = true;
    updates(&mut app, 5);
    assert!(sim(&mut app).time() > 0.0);
    assert_ne!(sim(&mut app).runs[0].solver.state.h, h0);
    sim(&mut app).reset();
    let s = sim(&mut app);
    assert_eq!(s.time(), 0.0);
    assert_eq!(s.runs[0].solver.state.h, h0);
    assert!(s.runs[0].solver.state.qx.iter().all(|&q| q == 0.0));
}

#[test]
fn compare_mode_steps_both_runs_in_lockstep() {
    let mut app = app(Some(&["correction=NC".to_string()]));
    assert_eq!(sim(&mut app).runs.len(), 2);
    play(&mut app).playing = true;
    play(&mut app).speed = 0.5;
    updates(&mut app, 6);
    let s = sim(&mut app);
    let (a, b) = (&s.runs[0].solver, &s.runs[1].solver);
    assert!(a.time() > 0.05);
    assert_eq!(a.time(), b.time());
    assert_eq!(b.physics.correction, Correction::NC);
    // J rests at the rear, NC climbs: the two differ where the paper says they should.
    assert_eq!(rear_of_row(a, 0), 60.9975);
    assert!(rear_of_row(b, 0) > 61.0);
}

#[test]
fn background_stepping_advances_and_takes_live_changes() {
    let mut app = app(None);
    sim(&mut app).background = true;
    play(&mut app).playing = true;
    play(&mut app).speed = 0.5;
    // The runs on screen change only when a batch comes back from the stepping thread.
    for _ in 0..200 {
        app.update();
        if sim(&mut app).time() > 0.05 {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(sim(&mut app).time() > 0.05, "t = {}", sim(&mut app).time());
    let rear0 = rear_of_row(&sim(&mut app).runs[0].solver, 0);
    assert_eq!(rear0, 60.9975, "with J the rear rests");
    // A live change waits for the batch in flight, then applies to the next batch.
    sim(&mut app).edit_live(Some(0), |s| s.correction = Correction::NC);
    let t1 = sim(&mut app).time();
    for _ in 0..200 {
        app.update();
        if sim(&mut app).time() > t1 + 0.05 {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let s = sim(&mut app);
    assert_eq!(s.runs[0].solver.physics.correction, Correction::NC);
    // Four cells (measured: 0.045 m in 0.05 s; 0.05 m was allowed before issue 21, when
    // HLL's diffusion moved the rear's mass before its velocity did).
    assert!(
        rear_of_row(&s.runs[0].solver, 0) > rear0 + 0.02,
        "NC climbs after the switch: rear {} at t = {} (switched at {t1})",
        rear_of_row(&s.runs[0].solver, 0),
        s.time()
    );
}

/// The stepping thread follows the wall clock between ticks: with no tick for 300 ms (a
/// slow software frame) the simulation still advances by `speed × 300 ms`, and never runs
/// ahead of the clock. (Stepping only in batches started by ticks left the cores idle
/// between frames.)
#[test]
fn the_stepping_thread_follows_the_wall_clock_between_frames() {
    let mut app = app(None);
    sim(&mut app).background = true;
    play(&mut app).speed = 0.5;
    play(&mut app).playing = true;
    let start = std::time::Instant::now();
    app.update();
    std::thread::sleep(Duration::from_millis(300));
    // The snapshot asked for by the first tick comes in, then the one asked for after the
    // gap: what the thread did while no tick ran.
    let n0 = sim(&mut app).runs[0].history.len();
    for _ in 0..500 {
        app.update();
        if sim(&mut app).runs[0].history.len() >= n0 + 2 {
            break;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let wall = start.elapsed().as_secs_f64();
    let s = sim(&mut app);
    let t = s.time();
    // Half of 0.5 × 0.3 s leaves room for a loaded machine; stepping only at ticks gives
    // about 0.03 s here.
    assert!(t >= 0.5 * 0.5 * 0.3, "t = {t} after {wall} s of wall time");
    assert!(
        t <= 0.5 * wall + s.last_dt() + 1e-12,
        "t = {t} ahead of the clock ({wall} s)"
    );
}

/// A state with no CFL bound (all dry: no waves) follows the clock too, instead of jumping
/// to the end time in one step.
#[test]
fn a_dry_domain_follows_the_clock_instead_of_jumping_to_the_end() {
    let mut app = app(None);
    {
        let mut s = sim(&mut app);
        let st = &mut s.runs[0].solver.state;
        for v in [&mut st.h, &mut st.qx, &mut st.qy] {
            v.iter_mut().for_each(|x| *x = 0.0);
        }
        s.background = true;
    }
    play(&mut app).playing = true;
    let start = std::time::Instant::now();
    for _ in 0..20 {
        app.update();
        std::thread::sleep(Duration::from_millis(10));
    }
    app.update();
    let wall = start.elapsed().as_secs_f64();
    assert!(
        play(&mut app).playing,
        "stopped at t = {}",
        sim(&mut app).time()
    );
    let s = sim(&mut app);
    // It advanced (a run that stood still would pass the bound below), and by at most the
    // look-ahead (50 ms of real time) ahead of the clock.
    assert!(s.time() > 0.0, "still at t = 0 after {wall} s");
    assert!(
        s.time() <= wall + 0.05 + 1e-9,
        "t = {} after {wall} s",
        s.time()
    );
}

/// A step that fails stops the playback and says why, inline and on the stepping thread; the
/// runs stay where they were.
#[test]
fn a_failing_step_stops_the_playback_and_says_why() {
    for background in [false, true] {
        let mut app = app(None);
        {
            let mut s = sim(&mut app);
            s.background = background;
            // No stable time step of this scene is a second long: the first step fails.
            s.runs[0].solver.dt_floor = 1.0;
        }
        play_until_it_stops(&mut app);
        assert!(
            !play(&mut app).playing,
            "background {background}: still playing"
        );
        let s = sim(&mut app);
        let e = s.error.clone().unwrap_or_default();
        assert!(e.contains("time step"), "background {background}: {e:?}");
        assert_eq!(s.time(), 0.0, "background {background}");
    }
}

/// Playing stops at the scene's end time, exactly there, in background mode too.
#[test]
fn background_playing_stops_exactly_at_the_end_time() {
    let sim0 = Simulation::new(load("teaching-rear-threshold.ron", &["t_end=0.04"]), None);
    let mut app = app_with(sim0.unwrap(), 50);
    sim(&mut app).background = true;
    play_until_it_stops(&mut app);
    assert!(
        !play(&mut app).playing,
        "still playing at t = {}",
        sim(&mut app).time()
    );
    let s = sim(&mut app);
    assert_eq!(s.time(), 0.04);
    assert!(s.error.is_none(), "{:?}", s.error);
}

#[test]
fn the_curvature_switch_changes_a_general_topography_run() {
    // Test 3 (CURV) with and without 𝓗 in the friction, stepped by the plugin side by side:
    // in the concave bend 𝓗 > 0 raises the friction, so the run with it is slower.
    let sim0 = Simulation::new(
        load("test3-bend-15-45.ron", &["cells=1750"]),
        Some(&["curvature=true".to_string()]),
    );
    let mut app = app_with(sim0.unwrap(), 50);
    sim(&mut app).edit_live(Some(1), |s| {
        if let repose::scene::Model::Topography { curvature } = &mut s.model {
            *curvature = false
        }
    });
    assert!(!sim(&mut app).runs[1].solver.physics.curvature);
    assert!(sim(&mut app).runs[0].solver.physics.curvature);
    sim(&mut app).run_to(3.0).unwrap();
    let s = sim(&mut app);
    let ke = |k: usize| {
        let r = &s.runs[k].solver;
        (0..r.grid.cells())
            .map(|c| r.volume(c) * r.speed(c).powi(2))
            .sum::<f64>()
    };
    assert!((s.time() - 3.0).abs() < 1e-9, "{}", s.time());
    println!(
        "kinetic energy at 3 s: with 𝓗 {:.4e}, without {:.4e}",
        ke(0),
        ke(1)
    );
    assert!(ke(1) > 1.2 * ke(0), "with 𝓗 {}, without {}", ke(0), ke(1));
}

/// Frames slower than Bevy's default 250 ms cap on virtual time (software rendering of a
/// large surface takes ~0.7 s) must still advance the simulation by their full duration,
/// or the real-time factor is capped at 0.25 / 0.7 by construction.
#[test]
fn slow_frames_are_caught_up_in_full() {
    let sim0 = Simulation::new(load("teaching-rear-threshold.ron", &[]), None);
    let mut app = app_with(sim0.unwrap(), 700);
    play(&mut app).playing = true;
    play(&mut app).speed = 0.01;
    updates(&mut app, 4);
    let t = sim(&mut app).time();
    // Four frames of 0.7 s at 0.01 simulated s per real s: 0.028 s, give or take one fixed
    // tick (1/64 s of real time); with the 250 ms cap it would be 0.01 s.
    assert!(t > 0.026 && t <= 0.028 + 1e-9, "t = {t}");
}

/// The teaching sandbox (issue 15): pour, sculpt, tilt, protractor, through the simulation
/// the panels and the mouse drive.
mod sandbox {
    use super::*;
    use repose::app::sandbox::{Tool, protractor};
    use repose::scene::LoadedScene;

    fn scene(text: &str) -> Simulation {
        Simulation::new(LoadedScene::parse(text, "sandbox-test").unwrap(), None).unwrap()
    }

    /// A 2D pile resting at X = −0.5 on RP10 over a flat plane, room to the right.
    const PILE: &str = "Scene(name: \"pile\", model: ReferencePlane(theta: 10.0),
        domain: Plane(x: (-1.0, 1.0), y: (-0.5, 0.5), cells: (80, 40)),
        mass: Paraboloid(center: (-0.5, 0.0), amplitude: 0.3, radius: 0.25),
        friction: Coulomb(delta0: 30.0), correction: J, cfl: 0.5, t_end: 100.0)";

    #[test]
    fn pouring_adds_rate_times_time() {
        let mut app = app_with(scene(PILE), 50);
        let m0 = sim(&mut app).runs[0].solver.mass();
        sim(&mut app).sandbox.pour_rate = 0.002;
        let mut p = *play(&mut app);
        sim(&mut app).start_pour(&mut p, (0.5, 0.0));
        *play(&mut app) = p;
        assert!(play(&mut app).playing, "pouring plays");
        let t0 = sim(&mut app).time();
        updates(&mut app, 10);
        sim(&mut app).stop_pour();
        let t1 = sim(&mut app).time();
        updates(&mut app, 5);
        let s = sim(&mut app);
        let poured = 0.002 * (t1 - t0);
        assert!(t1 - t0 > 0.1, "poured for {} s", t1 - t0);
        assert!(
            (s.poured(0) - poured).abs() <= 1e-15,
            "{} vs {poured}",
            s.poured(0)
        );
        // mass + outflow − poured is the initial mass, to round-off (open boundaries, the
        // outflow counted; nothing reaches them).
        let m = s.runs[0].solver.mass() + s.runs[0].solver.outflow;
        assert!(
            (m - m0 - poured).abs() / (m0 + poured) < 1e-12,
            "mass {m}, {m0} + {poured}"
        );
    }

    #[test]
    fn sculpting_changes_the_bed_only_under_the_brush_and_undo_reverts_it() {
        let mut app = app_with(scene(PILE), 50);
        let (b0, h0) = {
            let s = &sim(&mut app).runs[0].solver;
            (s.bed().to_vec(), s.state.h.clone())
        };
        {
            let mut s = sim(&mut app);
            s.sandbox.tool = Tool::Raise;
            s.sandbox.brush_radius = 0.2;
            s.sandbox.brush_strength = 0.1;
            s.begin_stroke();
            for _ in 0..5 {
                s.brush((0.5, 0.0), 0.1);
            }
        }
        play(&mut app).playing = true;
        updates(&mut app, 10);
        let s = sim(&mut app);
        let r = &s.runs[0].solver;
        let g = &r.grid;
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.idx(i, j);
                let d = (g.x(i) - 0.5).hypot(g.y(j));
                assert_eq!(
                    r.bed()[k] != b0[k],
                    d < 0.2,
                    "cell ({i}, {j}), {d} from the brush"
                );
            }
        }
        // The peak of the raised bump: 5 × 0.1 × 0.1 m at the weight of the nearest centre.
        let top = r
            .bed()
            .iter()
            .zip(&b0)
            .map(|(a, b)| a - b)
            .fold(0.0, f64::max);
        assert!(top > 0.04 && top <= 0.05, "bump {top}");
        // The pile at X = −0.5 was at rest and stays bit for bit.
        assert!(r.time() > 0.1);
        assert!(common::changed_bits(&r.state.h, &h0) == 0);
        sim(&mut app).undo();
        let s = &sim(&mut app).runs[0].solver;
        assert!(common::changed_bits(s.bed(), &b0) == 0);
    }

    #[test]
    fn tilting_below_the_threshold_keeps_the_pile_and_past_it_moves_it() {
        // The pile's flanks: 2 · 0.3 · 0.25 = 0.15 (8.5°) relative to the plane; on RP10 its
        // steepest Cartesian slope is below 20°, δ0 = 30°.
        let mut app = app_with(scene(PILE), 50);
        let h0 = sim(&mut app).runs[0].solver.state.h.clone();
        play(&mut app).playing = true;
        for theta in [12.0, 15.0, 18.0] {
            sim(&mut app).tilt(theta);
            updates(&mut app, 4);
            let s = &sim(&mut app).runs[0].solver;
            assert_eq!(s.physics.plane.theta, f64::to_radians(theta));
            assert!(common::changed_bits(&s.state.h, &h0) == 0);
            assert!(
                s.state.qx.iter().all(|&q| q == 0.0),
                "moved at θ = {theta}°"
            );
        }
        sim(&mut app).tilt(35.0);
        updates(&mut app, 4);
        let s = &sim(&mut app).runs[0].solver;
        assert!(
            s.state.qx.iter().any(|&q| q != 0.0),
            "did not move at θ = 35°"
        );
    }

    #[test]
    fn the_protractor_reads_the_slope_of_a_known_surface() {
        // A plane free surface of Cartesian slope 25° over a horizontal bed, seen from RP20:
        // the conversion along the normals puts every surface point on it, so the chord
        // between any two of them is at 25°.
        let text = "Scene(name: \"ramp\", model: ReferencePlane(theta: 20.0), domain: Line(x: (0.0, 1.0), cells: 200),
            bed: Cartesian(\"0\"), mass: Surface(\"0.1 + tan(rad(25)) * x\"),
            friction: Coulomb(delta0: 30.0), correction: J, cfl: 0.5, t_end: 1.0)";
        let app = app_with(scene(text), 50);
        let s = app.world().resource::<Simulation>();
        let r = protractor(&s.runs[0].solver, (0.2, 0.0), (0.8, 0.0), 1e-6).unwrap();
        assert!((r.angle - 25.0).abs() < 1e-6, "{}", r.angle);
        assert!((r.delta0 - 30.0).abs() < 1e-12);
        assert_eq!(r.verdict(), "below the repose angle: should rest");
    }
}

/// The window's GPU solver (`Simulation::solver`, `crate::engine`): the stepping thread
/// steps the teaching scene on the GPU, the panel's "stepping on" names the adapter, the
/// J rear rests as on the CPU (the same last wet cell), and a live switch to NC reaches the
/// GPU (the thread restarts from the edited runs) and the rear climbs; a run the GPU cannot
/// step (the general model) steps on the CPU with the reason in `solver_note`.
#[cfg(feature = "gpu")]
#[test]
fn the_gpu_solver_steps_the_window_and_takes_live_changes() {
    use repose::engine::SolverKind;
    if let Err(e) = repose::gpu::Gpu::new() {
        common::skip(&format!("no GPU adapter: {e}"));
        return;
    }
    let mut app = app(None);
    sim(&mut app).background = true;
    sim(&mut app).set_solver(SolverKind::Gpu);
    play(&mut app).playing = true;
    play(&mut app).speed = 0.5;
    let until = |app: &mut App, t: f64| {
        let deadline = std::time::Instant::now() + Duration::from_secs(120);
        while sim(app).time() <= t && std::time::Instant::now() < deadline {
            app.update();
            std::thread::sleep(Duration::from_millis(5));
        }
        assert!(sim(app).time() > t, "t = {}", sim(app).time());
    };
    until(&mut app, 0.05);
    let on = sim(&mut app).running_on.clone();
    assert!(on[0].starts_with("gpu: "), "{on:?}");
    assert!(sim(&mut app).solver_note.is_none());
    let rear0 = rear_of_row(&sim(&mut app).runs[0].solver, 0);
    assert_eq!(rear0, 60.9975, "with J the rear rests");
    sim(&mut app).edit_live(Some(0), |s| s.correction = Correction::NC);
    let t1 = sim(&mut app).time();
    until(&mut app, t1 + 0.05);
    let s = sim(&mut app);
    assert!(s.running_on[0].starts_with("gpu: "));
    assert!(
        rear_of_row(&s.runs[0].solver, 0) > rear0 + 0.02,
        "NC climbs on the GPU after the switch: rear {}",
        rear_of_row(&s.runs[0].solver, 0)
    );

    // Compare mode: each run on its own GPU run, in lockstep; J's rear rests, NC's climbs.
    let both = Simulation::new(
        load("teaching-rear-threshold.ron", &[]),
        Some(&["correction=NC".to_string()]),
    );
    let mut app = app_with(both.unwrap(), 50);
    sim(&mut app).background = true;
    sim(&mut app).set_solver(SolverKind::Gpu);
    play(&mut app).playing = true;
    play(&mut app).speed = 0.5;
    until(&mut app, 0.05);
    let s = sim(&mut app);
    assert_eq!(s.running_on.len(), 2);
    assert!(
        s.running_on.iter().all(|o| o.starts_with("gpu: ")),
        "{:?}",
        s.running_on
    );
    assert_eq!(s.runs[0].solver.time(), s.runs[1].solver.time());
    assert_eq!(rear_of_row(&s.runs[0].solver, 0), 60.9975, "J rests");
    assert!(
        rear_of_row(&s.runs[1].solver, 0) > 60.9975 + 0.02,
        "NC climbs"
    );

    let general = Simulation::new(load("test2-wedge-shaltop.ron", &["cells=200"]), None);
    let mut app = app_with(general.unwrap(), 50);
    sim(&mut app).background = true;
    sim(&mut app).set_solver(SolverKind::Gpu);
    play(&mut app).playing = true;
    until(&mut app, 0.0);
    let s = sim(&mut app);
    assert_eq!(s.running_on, ["cpu"]);
    let note = s.solver_note.clone().unwrap_or_default();
    assert!(
        note.contains("RPθ model only") && note.contains("on the CPU"),
        "{note}"
    );
}

/// How often what draws the state would have redrawn: counts the frames in which Bevy's
/// change detection saw [`Shown`] (the state) and [`ShownRuns`] (the runs, the bed) changed.
#[derive(Resource, Default, Debug, PartialEq)]
struct Redraws {
    state: usize,
    runs: usize,
}

fn count_redraws(shown: Res<Shown>, runs: Res<ShownRuns>, mut n: ResMut<Redraws>) {
    n.state += shown.is_changed() as usize;
    n.runs += runs.is_changed() as usize;
}

/// Redraws follow what changed, not the frames: none while paused (though the panels and
/// the keys borrow the simulation mutably every frame, as `sim()` does here), one per
/// single step, one per frame while playing, and the meshes made again only for new runs
/// (a reset) or an edited bed.
#[test]
fn the_view_redraws_when_the_state_changes_and_only_then() {
    let mut app = app(None);
    app.init_resource::<Redraws>()
        .add_systems(Update, count_redraws.after(Announce));
    app.update();
    let counted = |app: &mut App| {
        let r = app.world().resource::<Redraws>();
        (r.state, r.runs)
    };
    // The first frame draws everything.
    assert_eq!(counted(&mut app), (1, 1));
    for _ in 0..5 {
        play(&mut app).speed = 0.1;
        app.update();
    }
    assert_eq!(counted(&mut app), (1, 1), "redrawn while paused");
    sim(&mut app).single_step();
    updates(&mut app, 3);
    assert_eq!(
        counted(&mut app),
        (2, 1),
        "one step, one redraw of the state"
    );
    play(&mut app).playing = true;
    updates(&mut app, 4);
    assert_eq!(
        counted(&mut app),
        (6, 1),
        "playing: the state each frame, the bed never"
    );
    play(&mut app).playing = false;
    sim(&mut app).reset();
    updates(&mut app, 2);
    assert_eq!(counted(&mut app), (7, 2), "a reset makes the meshes again");
    sim(&mut app).tilt(5.0);
    app.update();
    assert_eq!(counted(&mut app), (8, 3), "a tilt turns the bed");
}

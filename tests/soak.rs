//! Long runs (`--ignored`): a pile at rest for 10⁶ steps stays bit for bit the same, and a
//! flowing 2D pile runs to rest without drift in its mass.

mod common;

use common::{assert_exact_rest, solver_from};

#[test]
#[ignore]
fn a_pile_at_rest_stays_bit_identical_for_a_million_steps() {
    // The mound of tests/physics.rs (steepest free-surface slope 39.8°) under δ0 = 42°.
    let s = solver_from(
        "Scene(name: \"soak\", model: ReferencePlane(theta: 30.0), domain: Line(x: (2.0, 8.0), cells: 600),
          mass: Paraboloid(center: (5.0, 0.0), amplitude: 0.1, radius: 1.0),
          friction: Coulomb(delta0: 42.0), correction: J, cfl: 0.9, order: 2, t_end: 1.0)",
    );
    let start = std::time::Instant::now();
    assert_exact_rest(s, 1_000_000);
    println!(
        "10^6 steps at rest in {:.1} s",
        start.elapsed().as_secs_f64()
    );
}

#[test]
#[ignore]
fn a_flowing_2d_pile_runs_to_rest_without_mass_drift() {
    use repose::cli::run::{RunOptions, StopReason, run_loaded};
    use repose::scene::{LoadedScene, Stop};
    let text = "Scene(name: \"soak 2D\", model: ReferencePlane(theta: 20.0),
        domain: Plane(x: (0.0, 12.0), y: (-3.0, 3.0), cells: (240, 120)),
        boundaries: (x_min: Wall, x_max: Wall, y_min: Wall, y_max: Wall),
        mass: Paraboloid(center: (5.0, 0.0), amplitude: 0.5, radius: 1.0),
        friction: Coulomb(delta0: 26.0), correction: J, cfl: 0.9, order: 2, t_end: 60.0)";
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("soak.ron");
    std::fs::write(&file, text).unwrap();
    let l = LoadedScene::load(&file).unwrap();
    let start = std::time::Instant::now();
    let sum = run_loaded(
        &l,
        &RunOptions {
            scene: file.clone(),
            out: Some(dir.path().join("out")),
            quiet: true,
            stop: Some(vec![Stop::AtRest]),
            ..Default::default()
        },
    )
    .unwrap();
    let (first, last) = (sum.diagnostics[0], *sum.diagnostics.last().unwrap());
    let drift = ((last.mass - first.mass) / first.mass).abs();
    println!(
        "2D pile at rest at t = {} s after {} steps in {:.1} s; mass drift {drift:e}; x in [{}, {}]",
        sum.t_final,
        sum.steps,
        start.elapsed().as_secs_f64(),
        last.x_min_wet,
        last.x_max_wet
    );
    assert_eq!(sum.reason, StopReason::AtRest);
    assert!(
        last.x_max_wet < 11.5,
        "the pile stayed inside: {}",
        last.x_max_wet
    );
    assert!(drift <= 1e-12, "{drift}");
}

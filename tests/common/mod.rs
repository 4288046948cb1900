//! Helpers shared by the integration tests.
#![allow(dead_code)]

use repose::scene::{LoadedScene, overrides};
use repose::solver::Solver;
use repose::solver::diagnostics::Diagnostics;

/// A test that cannot run here (a missing tool or renderer) skips with `why` on stderr, and
/// fails instead wherever `CI` is set, to any value: no test passes in CI by skipping
/// (`.ci/run` sets `CI=true` and installs every tool the tests use).
pub fn skip(why: &str) {
    if let Some(ci) = std::env::var_os("CI") {
        panic!("cannot skip under CI={}: {why}", ci.to_string_lossy());
    }
    eprintln!("SKIPPED: {why}");
}

/// Path of a scene shipped in `scenes/`.
pub fn scene_path(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

/// Loads a shipped scene with `--set` style overrides.
pub fn load(name: &str, set: &[&str]) -> LoadedScene {
    let mut l = LoadedScene::load(&scene_path(name)).unwrap_or_else(|e| panic!("{e}"));
    for s in set {
        overrides::apply(&mut l.scene, s).unwrap();
    }
    l.validate().unwrap();
    l
}

/// Builds a solver from scene text.
pub fn solver_from(text: &str) -> Solver {
    LoadedScene::parse(text, "test")
        .unwrap_or_else(|e| panic!("{e}"))
        .build()
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Runs to `t` and returns the diagnostics there.
pub fn run_to(s: &mut Solver, t: f64) -> Diagnostics {
    s.advance_to(t).unwrap();
    Diagnostics::of(s, 1e-6)
}

/// Largest X of a wet cell (H > 1e-6) in row `j`.
pub fn rear_of_row(s: &Solver, j: usize) -> f64 {
    repose::study::measure::wet_ends(&repose::study::folder::Cells::of(s), j, 1e-6).1
}

/// How many values of `a` differ from those of `b` in any bit.
pub fn changed_bits(a: &[f64], b: &[f64]) -> usize {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .filter(|(x, y)| x.to_bits() != y.to_bits())
        .count()
}

/// Takes `n` steps and asserts that nothing changed, bit for bit.
pub fn assert_exact_rest(mut s: Solver, n: usize) {
    let h0 = s.state.h.clone();
    let wet = h0.iter().filter(|&&h| h > 0.0).count();
    assert!(wet > 50, "the test needs a real pile, got {wet} wet cells");
    for step in 0..n {
        s.step(f64::INFINITY).unwrap();
        if step % 1000 == 0 || step + 1 == n {
            assert!(s.state.qx.iter().all(|&q| q == 0.0), "moved at step {step}");
            assert!(
                s.state.qy.iter().all(|&q| q == 0.0),
                "moved across at step {step}"
            );
            let changed = changed_bits(&s.state.h, &h0);
            assert_eq!(changed, 0, "H changed in {changed} cells at step {step}");
        }
    }
    assert_eq!(s.steps as usize, n);
}

/// Pouliquen–Forterre's glass beads (the paper's section 1): (β, L, γ, δ1, δ2, δ3), angles in
/// degrees, as a scene's `friction:` value.
pub const GLASS_BEADS: (f64, f64, f64, f64, f64, f64) = (0.136, 0.65e-3, 1e-3, 21.0, 30.7, 22.2);

/// The scene text of `GLASS_BEADS`.
pub fn glass_beads() -> String {
    let (b, l, g, d1, d2, d3) = GLASS_BEADS;
    format!("Pouliquen(beta: {b}, L: {l}, gamma: {g}, delta1: {d1}, delta2: {d2}, delta3: {d3})")
}

/// h_stop(θ) of `GLASS_BEADS`: the thickness at which μ_stop(h) = tan θ, for δ1 < θ < δ2.
pub fn h_stop(theta_deg: f64) -> f64 {
    let (_, l, _, d1, d2, _) = GLASS_BEADS;
    let (t, t1, t2) = (
        theta_deg.to_radians().tan(),
        d1.to_radians().tan(),
        d2.to_radians().tan(),
    );
    l * (t2 - t) / (t - t1)
}

/// The speed of steady uniform flow of thickness `h` on a slope θ under `GLASS_BEADS`
/// (Pouliquen 1999; Pouliquen & Forterre 2002): μ_stop(h β / Fr) = tan θ gives
/// Fr = β h / h_stop(θ), so u = β h √(g h) / h_stop(θ), with Fr = |u| / √(g h) as eq. (3).
pub fn steady_speed(h: f64, theta_deg: f64, g: f64) -> f64 {
    GLASS_BEADS.0 * h * (g * h).sqrt() / h_stop(theta_deg)
}

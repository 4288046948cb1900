//! Helpers shared by the integration tests.
#![allow(dead_code)]

use repose::scene::{LoadedScene, overrides};
use repose::solver::Solver;
use repose::solver::diagnostics::Diagnostics;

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
    let g = &s.grid;
    (0..g.nx)
        .filter(|&i| s.state.h[g.idx(i, j)] > 1e-6)
        .map(|i| g.x(i))
        .fold(f64::NEG_INFINITY, f64::max)
}

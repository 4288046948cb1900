//! # Repose
//!
//! Depth-averaged granular avalanche flows with the bed-pressure correction of the friction
//! term of Bouchut, Delgado-Sánchez, Fernández-Nieto, Mangeney & Narbona-Reina: Savage–Hutter
//! type models over a reference plane of slope θ (RPθ, eqs. 7, 21, 37) and over a general
//! topography with curvature (eq. 32; CURV in 1D, SHALTOP-like in 2D; eqs. 33, 43), the
//! corrections of Table 1 and Coulomb or Pouliquen–Forterre friction. The point is the threshold of motion:
//! a pile whose free surface is below the repose angle stays exactly at rest.
//!
//! Module map (data flows one way: scene → solver → outputs):
//!
//! - [`physics`]: the paper's equations without numerics: [`physics::friction`] (eqs. 3, 4),
//!   [`physics::correction`] (Table 1, eqs. 13, 15), [`physics::reference_plane`]
//!   (eqs. 5, 6, 12, 34–36), [`physics::topography`] (eqs. 28, 31, 33, 43).
//! - [`solver`]: the finite-volume schemes: a time stepper and a sweep driver shared by the
//!   models, and one folder per model, [`solver::rp`] (RPθ) and [`solver::general`]
//!   (general topography), each stating its discrete equations (`ARCHITECTURE.md`).
//! - [`scene`]: RON scene files, validation, formulas, rasters, analytic beds, `--set`
//!   overrides.
//! - [`output`]: CSV files written atomically.
//! - [`study`]: sweep plans, finished runs read back, per-run figures and maps across runs.
//! - `gpu` (feature `gpu`, on by default): the RPθ scheme as wgpu compute shaders, checked
//!   against the CPU solver; [`engine`]: which of the two steps a run (CLI and window).
//! - [`cli`]: the `repose` command's subcommands (`run`, `bench`, `sweep`, `collect`).
//! - `app` (feature `gui`, on by default): the Bevy visualiser, plugins around the solver.
//!
//! Only `app` depends on Bevy: the solver builds and is tested without any GUI
//! (`--no-default-features`).

#[cfg(feature = "gui")]
pub mod app;
pub mod cli;
pub mod engine;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod output;
pub mod physics;
pub mod scene;
pub mod solver;
pub mod study;

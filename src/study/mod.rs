//! Studies: many runs of a scene and what is made from their outputs. This layer plans
//! sweeps and reads finished runs back; it never steps a solver (the commands in `cli`
//! drive the runs).
//!
//! - [`plan`]: `--vary` lists and ranges, their Cartesian product, case folder names.
//! - [`folder`]: a run's output folder read back (`run.csv`, `diagnostics.csv`, cells, peaks).
//! - [`metrics`]: the per-run figures of `summary.csv`.
//! - [`maps`]: maps across the runs of a 2D sweep.

pub mod folder;
pub mod maps;
pub mod metrics;
pub mod plan;

//! Studies: many runs of a scene and what is made from their outputs. This layer plans
//! sweeps and reads finished runs back; it never steps a solver (the commands in `cli`
//! drive the runs).
//!
//! - [`plan`]: `--vary` lists and ranges, their Cartesian product, case folder names.
//! - [`folder`]: a run's output folder read back (`run.csv`, `diagnostics.csv`, cells, peaks).
//! - [`metrics`]: the per-run figures of `summary.csv`.
//! - [`maps`]: maps across the runs of a 2D sweep.
//! - [`measure`]: measurements on a state's cells (wet ends, Cartesian chords, moving zones).
//! - [`exact`]: exact solutions (dam break, sliding layer) and their scenes.
//! - [`claims`]: a claim checked against runs, and the claims table.
//! - [`paper`]: the eight tests of section 5 and the exact solutions, one file each: runs,
//!   claims and figures.
//! - [`figures`]: line charts and maps as PNG and SVG (plotters).
//! - [`report`]: the report, `report.md`.

pub mod claims;
pub mod exact;
pub mod figures;
pub mod folder;
pub mod maps;
pub mod measure;
pub mod metrics;
pub mod paper;
pub mod plan;
pub mod report;

//! The finite-volume solver: reference-plane models (RPθ, eqs. 21 and 37) and the
//! general-topography model (eq. 32, CURV in 1D, with 𝓗 of eq. 33 and P_b of eq. 43).
//!
//! Layers, each using only those below it:
//!
//! ```text
//! stepper        Solver: time step, Euler or Heun, positivity, outflow
//!   │
//! model          Model: the family chosen once (RPθ or general)
//!   ├── rp/          RPθ: discrete equations (mod.rs), the sweep's rows, faces, update (sweep.rs)
//!   └── general/     general topography: equations and bounds (mod.rs), face-by-face
//!                    reference kernel (reference.rs), the sweep's rows, faces, update (sweep.rs)
//!   │
//! sweep          the sweep driver: bands of rows, ring of padded rows, dispatch by order,
//!                friction law and AVX2; `Rows`, the interface a model's sweep implements
//! heun           Heun's average with a model's wave bound (`CellBound`)
//! family         Family: what the stepper and the diagnostics ask of a model
//!   │
//! stage          what one stage reads (Stage), writes (Out) and reports (Stats, Needs)
//! flux           minmod and hydrostatic reconstruction + HLL
//! params         Physics, Numerics, Order, RestCriterion
//! grid, state    the grid and its boundaries, the conserved variables
//! ```
//!
//! [`diagnostics`] reads a solver (mass, energy, wet extent, threshold classes) and never
//! writes it.

pub mod diagnostics;
pub(crate) mod family;
pub mod flux;
pub mod general;
pub mod grid;
mod heun;
pub(crate) mod hold;
pub mod model;
pub mod params;
pub mod rp;
pub mod source;
pub(crate) mod stage;
pub mod state;
mod stepper;
pub(crate) mod sweep;

pub use grid::{Boundaries, Boundary, Grid};
pub use model::Model;
pub use params::{Numerics, Order, Physics, RestCriterion};
pub use source::Source;
pub use state::State;
pub use stepper::{Solver, SolverError, brush_cells, brush_weight};

/// Thickness below which a cell is dry: its velocity is taken as zero.
pub const H_DRY: f64 = 1e-12;

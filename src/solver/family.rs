//! What the time stepper and the diagnostics ask of a model family ([`Family`]): each
//! model folder (`rp`, `general`) implements it, and `solver::model` dispatches to it.

use super::grid::Grid;
use super::params::Physics;
use super::stage::{Out, Stage, Stats};
use super::state::State;
use crate::physics::topography::Topography;

/// What the time stepper and the diagnostics ask of a model family.
pub(crate) trait Family {
    /// The bed per cell: B̃ (RPθ) or the bed elevation B (general topography).
    fn bed(&self) -> &[f64];
    /// The bed geometry of the general-topography model (s, c, 𝓗), if this is it.
    fn topography(&self) -> Option<&Topography> {
        None
    }
    /// One stage: the state of `out` from the stage's input after Δt (the model's
    /// discrete equations), with J, C and the moving flags.
    fn stage(&mut self, stage: Stage<'_>, out: Out<'_>) -> Stats;
    /// The wave-speed bound (1/s: the CFL condition is Δt ≤ CFL / bound) and the largest
    /// speed of a state.
    fn wave_bound(&self, grid: &Grid, ph: &Physics, s: &State) -> (f64, f64);
    /// The area that a cell's H multiplies into a volume.
    fn cell_area(&self, grid: &Grid, ph: &Physics) -> f64;
    /// Σ of what H multiplies into volume over the cells (Σ H, or Σ H/c).
    fn mass_sum(&self, h: &[f64]) -> f64;
    /// The volume of cell k holding thickness `h`, with `area` the model's cell area.
    fn volume(&self, k: usize, h: f64, area: f64) -> f64;
    /// The speed of the material in cell k moving at (U, V).
    fn speed(&self, k: usize, u: f64, v: f64) -> f64;
    /// Cartesian position (x, z, y), z up, of the point at normal distance `w` above the
    /// bed of cell (i, j).
    fn point(&self, grid: &Grid, ph: &Physics, i: usize, j: usize, w: f64) -> (f64, f64, f64);
    /// The Cartesian slope of the free surface |∂x η| at cell (i, j), from centred
    /// differences of the thickness `h` (eq. 41 divided by |J|).
    fn cartesian_slope(&self, grid: &Grid, ph: &Physics, h: &[f64], i: usize, j: usize) -> f64;
    /// Step with the plain face-by-face kernel instead of the sweep (the two give the same
    /// results bit for bit); no effect where the model has a single kernel.
    fn set_reference_kernel(&mut self, _on: bool) {}
}

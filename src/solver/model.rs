//! The model family of a run, chosen once when the solver is built: RPθ over a reference
//! plane ([`rp`](super::rp), eqs. 21 and 37) or the general-topography model
//! ([`general`](super::general), eq. 32). Each is a folder that implements
//! [`Family`](super::family::Family), what the time stepper and the diagnostics ask of a
//! model; the stepper calls [`Model`], which
//! passes each call on to the family of the run (statically: the calls inline), and never
//! looks at which one it is. A
//! third model is a third folder and a third variant here.

use super::family::Family;
use super::general::GeneralModel;
use super::grid::Grid;
use super::heun;
use super::params::Physics;
use super::rp::ReferencePlaneModel;
use super::stage::{Out, Stage, Stats};
use super::state::State;
use crate::physics::topography::Topography;

/// The model of a run.
#[derive(Clone, Debug)]
pub enum Model {
    /// RPθ (eqs. 21, 37): thickness normal to a reference plane of slope θ over B̃.
    ReferencePlane(ReferencePlaneModel),
    /// General topography (eq. 32; CURV in 1D, SHALTOP-like in 2D).
    General(Box<GeneralModel>),
}

/// Passes a call on to the model family of the run.
macro_rules! each {
    ($model:expr, $m:ident => $call:expr) => {
        match $model {
            Model::ReferencePlane($m) => $call,
            Model::General($m) => $call,
        }
    };
}

impl Model {
    /// The bed per cell: B̃ (RPθ) or the bed elevation B (general topography).
    #[inline]
    pub fn bed(&self) -> &[f64] {
        each!(self, m => m.bed())
    }

    /// The bed geometry of the general-topography model; `None` for RPθ.
    #[inline]
    pub fn topography(&self) -> Option<&Topography> {
        each!(self, m => m.topography())
    }

    /// Whether this is the general-topography model.
    pub fn is_general(&self) -> bool {
        matches!(self, Model::General(_))
    }

    pub(crate) fn stage(&mut self, stage: Stage<'_>, out: Out<'_>) -> Stats {
        each!(self, m => m.stage(stage, out))
    }

    pub(crate) fn set_reference_kernel(&mut self, on: bool) {
        each!(self, m => m.set_reference_kernel(on))
    }

    pub(crate) fn wave_bound(&self, grid: &Grid, ph: &Physics, s: &State) -> (f64, f64) {
        each!(self, m => m.wave_bound(grid, ph, s))
    }

    #[inline]
    pub(crate) fn cell_area(&self, grid: &Grid, ph: &Physics) -> f64 {
        each!(self, m => m.cell_area(grid, ph))
    }

    pub(crate) fn mass_sum(&self, h: &[f64]) -> f64 {
        each!(self, m => m.mass_sum(h))
    }

    #[inline]
    pub(crate) fn point(
        &self,
        grid: &Grid,
        ph: &Physics,
        i: usize,
        j: usize,
        w: f64,
    ) -> (f64, f64, f64) {
        each!(self, m => m.point(grid, ph, i, j, w))
    }

    pub(crate) fn cartesian_slope(
        &self,
        grid: &Grid,
        ph: &Physics,
        h: &[f64],
        i: usize,
        j: usize,
    ) -> f64 {
        each!(self, m => m.cartesian_slope(grid, ph, h, i, j))
    }

    #[inline]
    pub(crate) fn volume(&self, k: usize, h: f64, area: f64) -> f64 {
        each!(self, m => m.volume(k, h, area))
    }

    #[inline]
    pub(crate) fn speed(&self, k: usize, u: f64, v: f64) -> f64 {
        each!(self, m => m.speed(k, u, v))
    }
}

/// Heun's average (`heun::average`) of a run, with its model's wave-speed bound.
impl heun::CellBound for Model {
    #[inline(always)]
    fn average_chunk<const TWO_D: bool>(&self, grid: &Grid, ph: &Physics, chunk: heun::Chunk<'_>) {
        each!(self, m => m.average_chunk::<TWO_D>(grid, ph, chunk))
    }
}

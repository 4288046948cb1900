//! Edits of a running solver, for the teaching sandbox: tilting the reference plane of RPθ,
//! sculpting the bed, removing material. Each edit leaves the solver ready to step: the bed
//! geometry is rebuilt (the general model's, from the new samples, with the differences of
//! `physics::topography`), the wave bound recomputed, and J, C and the moving flags of the
//! state refreshed by a stage of Δt = 0 (as when the solver is built). What an edit does not
//! touch stays bit for bit: a cell away from a brush keeps its H, HU, HV and its geometry
//! (the general model's geometry at a cell reads the bed at the cell and its eight
//! neighbours only, so it changes only within one cell of the brush).

use super::Solver;
use crate::physics::reference_plane::ReferencePlane;
use crate::physics::topography::Topography;
use crate::solver::grid::Grid;
use crate::solver::model::Model;

/// The weight of a brush of radius `r` at distance `d` from its centre: (1 + cos(π d/r))/2
/// inside the disc (1 at the centre, 0 at the rim), 0 outside.
#[inline]
pub fn brush_weight(d: f64, r: f64) -> f64 {
    if d < r {
        0.5 * (1.0 + (std::f64::consts::PI * d / r).cos())
    } else {
        0.0
    }
}

/// The cells under a brush at `centre` (X, Y; Y ignored in 1D) of radius `r`, with weights.
pub fn brush_cells(grid: &Grid, centre: (f64, f64), r: f64) -> Vec<(usize, f64)> {
    let two_d = grid.is_2d();
    let mut out = Vec::new();
    for j in 0..grid.ny {
        let dy = if two_d { grid.y(j) - centre.1 } else { 0.0 };
        for i in 0..grid.nx {
            let dx = grid.x(i) - centre.0;
            let w = brush_weight((dx * dx + dy * dy).sqrt(), r);
            if w > 0.0 {
                out.push((grid.idx(i, j), w));
            }
        }
    }
    out
}

impl Solver {
    /// Replaces the bed (B̃ for RPθ, B for the general model, one value per cell) and
    /// rebuilds the geometry the model derives from it. The state is kept: material over a
    /// raised bed is carried up with it (H normal to the plane or bed unchanged).
    pub fn set_bed(&mut self, bed: Vec<f64>) -> Result<(), String> {
        let n = self.grid.cells();
        if bed.len() != n {
            return Err(format!(
                "the bed has {} values, the grid {n} cells",
                bed.len()
            ));
        }
        if let Some(k) = bed.iter().position(|b| !b.is_finite()) {
            return Err(format!("the bed is not finite at cell {k}"));
        }
        // A clone keeps the model's settings (the kernel) and drops its buffers, which the
        // next stage rebuilds for the new bed.
        self.model = match &self.model {
            Model::ReferencePlane(m) => {
                let mut m = m.clone();
                m.bed = bed;
                Model::ReferencePlane(m)
            }
            Model::General(m) => {
                let mut m = m.as_ref().clone();
                let g = &self.grid;
                let dy = if g.is_2d() { g.dy } else { 1.0 };
                m.topography = Topography::from_samples(g.nx, g.ny, g.dx, dy, bed);
                Model::General(Box::new(m))
            }
        };
        self.refresh();
        Ok(())
    }

    /// Raises the bed by `amount` metres (lowers it for `amount` < 0) under a brush of
    /// radius `radius` at `centre`, weighted by [`brush_weight`]; returns the cells changed.
    pub fn sculpt_bed(&mut self, centre: (f64, f64), radius: f64, amount: f64) -> usize {
        let cells = brush_cells(&self.grid, centre, radius);
        if cells.is_empty() || amount == 0.0 || !amount.is_finite() {
            return 0;
        }
        let mut bed = self.bed().to_vec();
        for &(k, w) in &cells {
            bed[k] += amount * w;
        }
        // The bed stays finite: a finite amount on finite values.
        let _ = self.set_bed(bed);
        cells.len()
    }

    /// Removes up to `depth` metres of material (weighted by [`brush_weight`], never below
    /// H = 0) under a brush at `centre`; the velocity of what is left is kept. Returns the
    /// volume removed (the model's cell volume, as the mass).
    pub fn remove_material(&mut self, centre: (f64, f64), radius: f64, depth: f64) -> f64 {
        let cells = brush_cells(&self.grid, centre, radius);
        if depth.is_nan() || depth <= 0.0 {
            return 0.0;
        }
        let before = self.mass();
        let two_d = self.grid.is_2d();
        for &(k, w) in &cells {
            let h = self.state.h[k];
            if h <= 0.0 {
                continue;
            }
            let new = (h - depth * w).max(0.0);
            let keep = new / h;
            self.state.h[k] = new;
            self.state.qx[k] *= keep;
            if two_d {
                self.state.qy[k] *= keep;
            }
        }
        self.refresh();
        before - self.mass()
    }

    /// Tilts the reference plane of RPθ to slope `theta` (radians) as a board carrying its
    /// bed and material: a rigid rotation about the plane point at the centre of the domain.
    /// In the plane's own frame nothing moves, so B̃, H and the velocity (U, V) along the
    /// plane are kept as they are, bit for bit; what changes is the horizontal grid (the
    /// model coordinate X is the horizontal abscissa of the plane point, ΔX = ΔX̂ cosθ) and
    /// the plane z = z0 + X tanθ, which still passes through the same point at the centre.
    /// The only error of the mapping is the round-off of the new ΔX̂ = ΔX/cosθ (a relative
    /// 1e-16 in the cell area, hence in the mass). The general model has no plane to tilt.
    pub fn tilt(&mut self, theta: f64) -> Result<(), String> {
        if self.is_general() {
            return Err("the general-topography model has no reference plane to tilt".into());
        }
        if !(theta.is_finite() && theta.abs() < std::f64::consts::FRAC_PI_2) {
            return Err(format!(
                "expected a slope in (−90°, 90°), found {}°",
                theta.to_degrees()
            ));
        }
        let old = self.physics.plane;
        let new = ReferencePlane::new(theta);
        let g = &self.grid;
        let xc = 0.5 * (g.x_min + g.x_max);
        let scale = new.cos / old.cos;
        let x = (xc - (xc - g.x_min) * scale, xc + (g.x_max - xc) * scale);
        self.grid = if g.is_2d() {
            Grid::plane(x, (g.y_min, g.y_max), g.nx, g.ny)
        } else {
            Grid::line(x.0, x.1, g.nx)
        };
        // The plane passes through the same point at the centre: z0 + xc tanθ is kept.
        let z0 = old.z0 + xc * (old.tan - new.tan);
        self.physics.plane = new.through(z0);
        self.refresh();
        Ok(())
    }

    /// Replaces the state (an undo of the sandbox), if it has the grid's sizes; J, C, the
    /// flags and the wave bound follow it.
    pub fn set_state(&mut self, state: crate::solver::State) {
        let n = self.grid.cells();
        let qy = if self.grid.is_2d() { n } else { 0 };
        if state.h.len() == n && state.qx.len() == n && state.qy.len() == qy {
            self.state = state;
            self.refresh();
        }
    }

    /// After an edit: the wave bound of the state, and J, C and the flags (a stage of Δt = 0).
    /// A companion run of `SpeedMax::Uncorrected` is dropped, with its peak speed: the next
    /// step starts it again from the edited state (it would otherwise go on over the old bed,
    /// plane or material).
    fn refresh(&mut self) {
        self.companion = None;
        self.companion_peak = 0.0;
        let (amax, speed_max) = self
            .model
            .wave_bound(&self.grid, &self.physics, &self.state);
        self.amax = amax;
        self.speed_max = speed_max;
        self.stage(false, 0.0, speed_max);
    }
}

//! The finite-volume solver: reference-plane models (RPθ, eqs. 21 and 37) and the
//! general-topography model (eq. 32, CURV in 1D, with 𝓗 of eq. 33 and P_b of eq. 43).
//!
//! - [`grid`]: the uniform grid and its boundary conditions.
//! - [`state`]: the conserved variables, one contiguous array per field.
//! - [`flux`]: hydrostatic reconstruction and the HLL interface flux.
//! - [`scheme`]: the discrete equations of RPθ, with the friction threshold inside the face
//!   fluxes (exact rest) and the friction projection; its doc comment states them in full.
//! - [`curved`]: the same for the general-topography model (eq. 32, CURV in 1D), face by
//!   face: the plain reference implementation.
//! - `lanes`, `curved_sweep`: how the two schemes actually run: bands of rows swept with
//!   padded row buffers, branch-free loops the compiler vectorises (AVX2 where the CPU has
//!   it), and only the cells a wet cell can reach. Same arithmetic, bit for bit.
//! - [`diagnostics`]: mass, energy, wet extent and moving cells.
//!
//! [`Solver`] owns a run: it chooses the time step from the CFL number, applies first order
//! (forward Euler) or second order (Heun / SSP-RK2), redoes a step with half the time step if
//! it would make any thickness negative, and keeps count of the mass leaving the domain.

pub mod curved;
mod curved_sweep;
pub mod diagnostics;
pub mod flux;
pub mod grid;
mod lanes;
pub mod scheme;
pub mod state;

pub use grid::{Boundaries, Boundary, Grid};
pub use scheme::{Numerics, Order, Physics};
pub use state::State;

use crate::physics::topography::Topography;
use scheme::{Kernel, Out, Stats};

/// Thickness below which a cell is dry: its velocity is taken as zero.
pub const H_DRY: f64 = 1e-12;

/// Why a run cannot go on.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SolverError {
    #[error("the fields have {got} cells, the grid {expected}")]
    Size { expected: usize, got: usize },
    #[error("periodic boundaries must be set on both sides of the {0} direction")]
    Periodic(&'static str),
    #[error("CFL number {0} is outside (0, 1]")]
    Cfl(f64),
    #[error("the thickness would become negative even with a time step of {dt:e} s at t = {t} s")]
    Positivity { t: f64, dt: f64 },
    #[error("the state is no longer finite at t = {t} s")]
    NotFinite { t: f64 },
}

/// A running simulation.
#[derive(Clone, Debug)]
pub struct Solver {
    pub grid: Grid,
    pub boundaries: Boundaries,
    pub physics: Physics,
    pub numerics: Numerics,
    /// Per cell: B̃ (RPθ) or the bed elevation B (general topography).
    pub bed: Vec<f64>,
    /// The bed geometry of the general-topography model; `None` for RPθ.
    pub topography: Option<Topography>,
    pub state: State,
    /// J used in the last step, per cell.
    pub jacobian: Vec<f64>,
    /// C used in the last step, per cell.
    pub correction: Vec<f64>,
    /// 1 where the cell moved (non-zero velocity) after the last step.
    pub moving: Vec<u8>,
    /// Volume that has left through the boundaries so far.
    pub outflow: f64,
    /// Steps taken.
    pub steps: u64,
    /// The last time step.
    pub last_dt: f64,
    stage1: State,
    stage2: State,
    /// What each Y face gives its two cells, computed once per face (general model, 2D).
    yfaces: Vec<[f64; 6]>,
    /// The RPθ sweep's buffers, one per band of rows.
    scratch: Cache<Vec<scheme::Scratch>>,
    /// The general-topography sweep's buffers, one per band of rows.
    gscratch: Cache<Vec<curved_sweep::Scratch>>,
    /// The bed geometry padded for the sweep, built on first use.
    ptopo: Cache<curved_sweep::PaddedTopo>,
    /// Step the general model with the plain face-by-face kernel (`curved`).
    reference: bool,
    /// X faces of the general-topography scheme in 1D (2D computes them per row).
    xfaces: Vec<[f64; 6]>,
    amax: f64,
    speed_max: f64,
}

/// Buffers a step rebuilds whenever they do not fit (the sweeps' band buffers, the padded bed
/// geometry): a cloned solver starts with empty ones rather than copying them, since the
/// visualiser clones its runs for every snapshot it shows (12 MB of padded geometry on a
/// 512 × 512 general-topography grid).
#[derive(Debug, Default)]
struct Cache<T>(T);

impl<T: Default> Clone for Cache<T> {
    fn clone(&self) -> Self {
        Cache(T::default())
    }
}

impl Solver {
    /// A solver over `grid` with bed offset `bed` (B̃) and initial `state`.
    pub fn new(
        grid: Grid,
        boundaries: Boundaries,
        physics: Physics,
        numerics: Numerics,
        bed: Vec<f64>,
        state: State,
    ) -> Result<Self, SolverError> {
        Self::build(grid, boundaries, physics, numerics, bed, None, state)
    }

    /// A solver of the general-topography model over the bed geometry `topography`.
    pub fn on_topography(
        grid: Grid,
        boundaries: Boundaries,
        physics: Physics,
        numerics: Numerics,
        topography: Topography,
        state: State,
    ) -> Result<Self, SolverError> {
        let bed = topography.b.clone();
        Self::build(
            grid,
            boundaries,
            physics,
            numerics,
            bed,
            Some(topography),
            state,
        )
    }

    fn build(
        grid: Grid,
        boundaries: Boundaries,
        physics: Physics,
        numerics: Numerics,
        bed: Vec<f64>,
        topography: Option<Topography>,
        state: State,
    ) -> Result<Self, SolverError> {
        let n = grid.cells();
        for len in [bed.len(), state.h.len(), state.qx.len()] {
            if len != n {
                return Err(SolverError::Size {
                    expected: n,
                    got: len,
                });
            }
        }
        if grid.is_2d() && state.qy.len() != n {
            return Err(SolverError::Size {
                expected: n,
                got: state.qy.len(),
            });
        }
        if (boundaries.x_min == Boundary::Periodic) != (boundaries.x_max == Boundary::Periodic) {
            return Err(SolverError::Periodic("X"));
        }
        if (boundaries.y_min == Boundary::Periodic) != (boundaries.y_max == Boundary::Periodic) {
            return Err(SolverError::Periodic("Y"));
        }
        if !(numerics.cfl > 0.0 && numerics.cfl <= 1.0) {
            return Err(SolverError::Cfl(numerics.cfl));
        }
        let mut state = state;
        if !grid.is_2d() {
            state.qy.clear();
        }
        let (amax, speed_max) = match &topography {
            None => scheme::wave_bound(&grid, &physics, &state),
            Some(t) => curved::wave_bound(&grid, &physics, t, &state),
        };
        let mut solver = Solver {
            topography,
            xfaces: Vec::new(),
            jacobian: vec![1.0; n],
            correction: vec![1.0; n],
            moving: state.qx.iter().map(|&q| (q != 0.0) as u8).collect(),
            stage1: state.clone(),
            stage2: state.clone(),
            yfaces: Vec::new(),
            scratch: Default::default(),
            gscratch: Default::default(),
            ptopo: Default::default(),
            reference: false,
            grid,
            boundaries,
            physics,
            numerics,
            bed,
            state,
            outflow: 0.0,
            steps: 0,
            last_dt: 0.0,
            amax,
            speed_max,
        };
        // A stage with Δt = 0 fills J, C and the moving flags of the initial state.
        solver.stage(false, 0.0, speed_max);
        Ok(solver)
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.state.t
    }

    /// The time step the CFL condition allows now (infinite when nothing is wet).
    pub fn stable_dt(&self) -> f64 {
        if self.amax > 0.0 {
            self.numerics.cfl / self.amax
        } else {
            f64::INFINITY
        }
    }

    /// Maximum speed over the domain.
    pub fn max_speed(&self) -> f64 {
        self.speed_max
    }

    /// Area of one cell in the reference plane (ΔX̂ ΔY); for the general model, the
    /// horizontal area ΔX ΔY (the volume of cell k is then H_k / c_k times it).
    pub fn cell_area(&self) -> f64 {
        match self.topography {
            None => self.grid.dx / self.physics.plane.cos * self.grid.dy,
            Some(_) => self.grid.dx * self.grid.dy,
        }
    }

    /// Volume of material in the domain.
    pub fn mass(&self) -> f64 {
        let sum = match &self.topography {
            None => self.state.h.iter().sum::<f64>(),
            Some(t) => self.state.h.iter().zip(&t.c).map(|(h, c)| h / c).sum(),
        };
        sum * self.cell_area()
    }

    /// Volume of material in cell k (H ΔX̂ ΔY, or H/c ΔX ΔY for the general model).
    #[inline]
    pub fn volume(&self, k: usize) -> f64 {
        match &self.topography {
            None => self.state.h[k] * self.cell_area(),
            Some(t) => self.state.h[k] / t.c[k] * self.cell_area(),
        }
    }

    /// Speed of the material in cell k: |(U, V)| for RPθ, the norm of the 3D velocity of
    /// eq. (31), √(c²|U′|² + (s·U′)²), for the general model.
    #[inline]
    pub fn speed(&self, k: usize) -> f64 {
        let (u, v) = self.state.velocity(k);
        match &self.topography {
            None => scheme::norm(u, v),
            Some(t) => {
                let su = t.sx[k] * u + t.sy[k] * v;
                (t.c[k] * t.c[k] * (u * u + v * v) + su * su).sqrt()
            }
        }
    }

    /// Steps the general-topography model with its plain face-by-face kernel
    /// (`solver::curved`) instead of the vectorised sweep: the two give the same results bit
    /// for bit, and tests compare them. No effect on RPθ.
    pub fn set_reference_kernel(&mut self, on: bool) {
        self.reference = on;
    }

    /// Whether this is the general-topography model (eq. 32) rather than RPθ.
    pub fn is_general(&self) -> bool {
        self.topography.is_some()
    }

    /// Cartesian position (x, z, y), z up, of the point at normal distance `w` above the bed
    /// of cell (i, j): eq. (5) for RPθ, eq. (30) for the general model.
    pub fn point(&self, i: usize, j: usize, w: f64) -> (f64, f64, f64) {
        let k = self.grid.idx(i, j);
        let (x, y) = (self.grid.x(i), self.grid.y(j));
        match &self.topography {
            None => {
                let (cx, cz) = self.physics.plane.to_cartesian(x, self.bed[k] + w);
                (cx, cz, y)
            }
            Some(t) => (x - t.sx[k] * w, t.b[k] + t.c[k] * w, y - t.sy[k] * w),
        }
    }

    fn stage(&mut self, from_stage1: bool, dt: f64, speed_max: f64) -> Stats {
        let (input, output) = if from_stage1 {
            (&self.stage1, &mut self.stage2)
        } else {
            (&self.state, &mut self.stage1)
        };
        let coulomb_mu = match self.physics.friction {
            crate::physics::friction::FrictionLaw::Coulomb { delta0 } => Some(delta0.tan()),
            _ => None,
        };
        let out = Out {
            state: &mut *output,
            j: &mut self.jacobian,
            c: &mut self.correction,
            moving: &mut self.moving,
        };
        let second = self.numerics.order == Order::Second;
        let needs = match (second, from_stage1) {
            (false, _) => lanes::Needs::BoundAndSpeed,
            (true, false) => lanes::Needs::Speed,
            (true, true) => lanes::Needs::Nothing,
        };
        let st = match &self.topography {
            Some(topo) => {
                let kernel = curved::CurvedKernel {
                    grid: &self.grid,
                    bc: self.boundaries,
                    ph: self.physics,
                    second,
                    topo,
                    input,
                    speed_max,
                    dt,
                    coulomb_mu,
                    needs,
                };
                if self.reference {
                    kernel.run(out, &mut self.xfaces, &mut self.yfaces)
                } else {
                    self.ptopo.0.ensure(&self.grid, self.boundaries, topo);
                    kernel.sweep(out, &mut self.gscratch.0, &self.ptopo.0)
                }
            }
            None => Kernel {
                grid: &self.grid,
                bc: self.boundaries,
                ph: self.physics,
                second,
                bed: &self.bed,
                input,
                speed_max,
                dt,
                coulomb_mu,
                needs,
            }
            .run(out, &mut self.scratch.0),
        };
        output.t = input.t + dt;
        st
    }

    /// Advances by one time step of at most `dt_cap`; returns the step taken.
    pub fn step(&mut self, dt_cap: f64) -> Result<f64, SolverError> {
        let mut dt = self.stable_dt().min(dt_cap);
        if !dt.is_finite() {
            // Nothing is wet: time passes and nothing happens.
            dt = dt_cap;
            self.state.t += dt;
            self.last_dt = dt;
            self.steps += 1;
            return Ok(dt);
        }
        for _ in 0..40 {
            let s1 = self.stage(false, dt, self.speed_max);
            if s1.negative {
                dt *= 0.5;
                continue;
            }
            match self.numerics.order {
                Order::First => {
                    std::mem::swap(&mut self.state, &mut self.stage1);
                    self.finish(dt, s1.outflow_rate, s1.amax, s1.speed_max)?;
                    return Ok(dt);
                }
                Order::Second => {
                    let s2 = self.stage(true, dt, s1.speed_max);
                    if s2.negative {
                        dt *= 0.5;
                        continue;
                    }
                    // Heun: average of the initial state and the second stage.
                    let (a, s) = scheme::heun_average(
                        &self.grid,
                        &self.physics,
                        self.topography.as_ref(),
                        &mut self.state,
                        &self.stage2,
                        &mut self.moving,
                    );
                    self.state.t = self.stage1.t; // t + Δt: Heun's two stages span one step
                    self.finish(dt, 0.5 * (s1.outflow_rate + s2.outflow_rate), a, s)?;
                    return Ok(dt);
                }
            }
        }
        Err(SolverError::Positivity {
            t: self.state.t,
            dt,
        })
    }

    fn finish(
        &mut self,
        dt: f64,
        outflow_rate: f64,
        amax: f64,
        speed_max: f64,
    ) -> Result<(), SolverError> {
        if !amax.is_finite() {
            return Err(SolverError::NotFinite { t: self.state.t });
        }
        self.outflow += outflow_rate * dt;
        self.amax = amax;
        self.speed_max = speed_max;
        self.last_dt = dt;
        self.steps += 1;
        Ok(())
    }

    /// Steps until time `t` exactly (the last step is shortened to land on it).
    pub fn advance_to(&mut self, t: f64) -> Result<(), SolverError> {
        while self.state.t < t {
            let left = t - self.state.t;
            self.step(left)?;
            if t - self.state.t <= 1e-12 * t.abs().max(1.0) {
                self.state.t = t;
            }
        }
        Ok(())
    }
}

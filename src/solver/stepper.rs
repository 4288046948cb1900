//! [`Solver`] owns a run and steps it: it chooses the time step from the CFL number, applies
//! first order (forward Euler) or second order (Heun / SSP-RK2: two stages, then
//! `solver::heun`), redoes a step with half the time step if it would make any thickness
//! negative, and keeps count of the mass leaving the domain. It knows the model only
//! through [`Model`]: each stage is the model's, and so are the wave bound, volumes,
//! speeds and positions.

mod edit;

use super::grid::{Boundaries, Boundary, Grid};
use super::heun;
use super::model::Model;
use super::params::{Numerics, Order, Physics, RestCriterion};
use super::source::{self, Source};
use super::stage::{Needs, Out, Stage, Stats};
use super::state::State;
use crate::physics::correction::Correction;
use crate::physics::readings::SpeedMax;
use crate::physics::topography::Topography;
use crate::solver::general::GeneralModel;
use crate::solver::rp::ReferencePlaneModel;
pub use edit::{brush_cells, brush_weight};

/// Why a run cannot go on.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SolverError {
    #[error("the fields have {got} cells, the grid {expected}")]
    Size { expected: usize, got: usize },
    #[error("periodic boundaries must be set on both sides of the {0} direction")]
    Periodic(&'static str),
    #[error("CFL number {0} is outside (0, 1]")]
    Cfl(f64),
    #[error("the centred rest criterion is implemented for the RPθ scheme only")]
    CentredGeneral,
    #[error("the thickness would become negative even with a time step of {dt:e} s at t = {t} s")]
    Positivity { t: f64, dt: f64 },
    #[error("the state is no longer finite at t = {t} s")]
    NotFinite { t: f64 },
    #[error(
        "the time step {dt:e} s fell below the floor of {floor:e} s at t = {t} s; the fastest \
         wave is at cell ({i}, {j}), X = {x}, Y = {y}: H = {h:e} m, speed {speed:e} m/s"
    )]
    TimeStepCollapse {
        t: f64,
        dt: f64,
        floor: f64,
        i: usize,
        j: usize,
        x: f64,
        y: f64,
        h: f64,
        speed: f64,
    },
    /// The device a run was handed to (the GPU path, `gpu::mirror`) failed.
    #[error("the GPU failed: {0}")]
    Device(String),
}

/// A running simulation.
#[derive(Clone, Debug)]
pub struct Solver {
    pub grid: Grid,
    pub boundaries: Boundaries,
    pub physics: Physics,
    pub numerics: Numerics,
    /// The model family and its bed geometry, chosen when the solver is built.
    model: Model,
    pub state: State,
    /// J used in the last step, per cell.
    pub jacobian: Vec<f64>,
    /// C used in the last step, per cell.
    pub correction: Vec<f64>,
    /// 1 where the cell moved in the last step: non-zero momentum after it, or a thickness
    /// that it changed.
    pub moving: Vec<u8>,
    /// Volume that has left through the boundaries so far.
    pub outflow: f64,
    /// Steps taken.
    pub steps: u64,
    /// The last time step.
    pub last_dt: f64,
    /// A step whose CFL time step falls below this many seconds is refused with
    /// [`SolverError::TimeStepCollapse`] (default 0: no floor).
    pub dt_floor: f64,
    /// Material poured onto the bed (`solver::source`): a split step after each flow step.
    /// Empty (the default), the solver steps exactly as without sources.
    pub sources: Vec<Source>,
    stage1: State,
    stage2: State,
    amax: f64,
    speed_max: f64,
    /// The same run without correction, stepped alongside for |U|max of Table 1 when the
    /// reading `SpeedMax::Uncorrected` or `UncorrectedPeak` asks for it (None otherwise).
    companion: Option<Box<Solver>>,
    /// The largest speed the companion run has had at the start of a step since it
    /// started (`SpeedMax::UncorrectedPeak`); 0 while there is none.
    companion_peak: f64,
}

impl Solver {
    /// A solver of RPθ over `grid` with bed offset `bed` (B̃) and initial `state`.
    pub fn new(
        grid: Grid,
        boundaries: Boundaries,
        physics: Physics,
        numerics: Numerics,
        bed: Vec<f64>,
        state: State,
    ) -> Result<Self, SolverError> {
        let n = grid.cells();
        if bed.len() != n {
            return Err(SolverError::Size {
                expected: n,
                got: bed.len(),
            });
        }
        let model = Model::ReferencePlane(ReferencePlaneModel::new(bed));
        Self::build(grid, boundaries, physics, numerics, model, state)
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
        let n = grid.cells();
        if topography.b.len() != n {
            return Err(SolverError::Size {
                expected: n,
                got: topography.b.len(),
            });
        }
        let model = Model::General(Box::new(GeneralModel::new(topography)));
        Self::build(grid, boundaries, physics, numerics, model, state)
    }

    fn build(
        grid: Grid,
        boundaries: Boundaries,
        physics: Physics,
        numerics: Numerics,
        model: Model,
        state: State,
    ) -> Result<Self, SolverError> {
        let n = grid.cells();
        for len in [state.h.len(), state.qx.len()] {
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
        if numerics.rest == RestCriterion::Centred && model.is_general() {
            return Err(SolverError::CentredGeneral);
        }
        let mut state = state;
        if !grid.is_2d() {
            state.qy.clear();
        }
        let (amax, speed_max) = model.wave_bound(&grid, &physics, &state);
        let mut solver = Solver {
            model,
            jacobian: vec![1.0; n],
            correction: vec![1.0; n],
            moving: state.qx.iter().map(|&q| (q != 0.0) as u8).collect(),
            stage1: state.clone(),
            stage2: state.clone(),
            grid,
            boundaries,
            physics,
            numerics,
            state,
            outflow: 0.0,
            steps: 0,
            last_dt: 0.0,
            dt_floor: 0.0,
            sources: Vec::new(),
            amax,
            speed_max,
            companion: None,
            companion_peak: 0.0,
        };
        // A stage with Δt = 0 fills J, C and the moving flags of the initial state.
        solver.stage(false, 0.0, speed_max);
        Ok(solver)
    }

    /// The wave bound and the maximum speed the next step starts from (with the state,
    /// what a checkpoint must keep to continue bit for bit).
    pub fn bounds(&self) -> (f64, f64) {
        (self.amax, self.speed_max)
    }

    /// Continues from a checkpoint: the state, J, C, the flags, the bounds of
    /// [`Solver::bounds`], the outflow, the step count and the last step, as they were.
    #[allow(clippy::too_many_arguments)]
    pub fn restore(
        &mut self,
        state: State,
        jacobian: Vec<f64>,
        correction: Vec<f64>,
        moving: Vec<u8>,
        bounds: (f64, f64),
        outflow: f64,
        steps: u64,
        last_dt: f64,
    ) -> Result<(), SolverError> {
        let n = self.grid.cells();
        let qy = if self.grid.is_2d() { n } else { 0 };
        for (len, expected) in [
            (state.h.len(), n),
            (state.qx.len(), n),
            (state.qy.len(), qy),
            (jacobian.len(), n),
            (correction.len(), n),
            (moving.len(), n),
        ] {
            if len != expected {
                return Err(SolverError::Size { expected, got: len });
            }
        }
        self.state = state;
        self.jacobian = jacobian;
        self.correction = correction;
        self.moving = moving;
        (self.amax, self.speed_max) = bounds;
        self.companion = None;
        self.outflow = outflow;
        self.steps = steps;
        self.last_dt = last_dt;
        Ok(())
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

    /// The largest speed the companion run without correction has had at the start of a
    /// step since it started (|U|max of `SpeedMax::UncorrectedPeak`); 0 without one.
    pub fn companion_peak(&self) -> f64 {
        self.companion_peak
    }

    /// The model family of the run.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The bed per cell: B̃ (RPθ) or the bed elevation B (general topography).
    pub fn bed(&self) -> &[f64] {
        self.model.bed()
    }

    /// The bed geometry of the general-topography model; `None` for RPθ.
    pub fn topography(&self) -> Option<&Topography> {
        self.model.topography()
    }

    /// Area of one cell in the reference plane (ΔX̂ ΔY); for the general model, the
    /// horizontal area ΔX ΔY (the volume of cell k is then H_k / c_k times it).
    pub fn cell_area(&self) -> f64 {
        self.model.cell_area(&self.grid, &self.physics)
    }

    /// Volume of material in the domain.
    pub fn mass(&self) -> f64 {
        self.model.mass_sum(&self.state.h) * self.cell_area()
    }

    /// Volume of material in cell k (H ΔX̂ ΔY, or H/c ΔX ΔY for the general model).
    #[inline]
    pub fn volume(&self, k: usize) -> f64 {
        self.model.volume(k, self.state.h[k], self.cell_area())
    }

    /// Speed of the material in cell k: |(U, V)| for RPθ, the norm of the 3D velocity of
    /// eq. (31), √(c²|U′|² + (s·U′)²), for the general model.
    #[inline]
    pub fn speed(&self, k: usize) -> f64 {
        let (u, v) = self.state.velocity(k);
        self.model.speed(k, u, v)
    }

    /// Steps the general-topography model with its plain face-by-face kernel
    /// (`solver::general::reference`) instead of the vectorised sweep: the two give the
    /// same results bit for bit, and tests compare them. No effect on RPθ.
    pub fn set_reference_kernel(&mut self, on: bool) {
        self.model.set_reference_kernel(on);
    }

    /// Whether this is the general-topography model (eq. 32) rather than RPθ.
    pub fn is_general(&self) -> bool {
        self.model.is_general()
    }

    /// Cartesian position (x, z, y), z up, of the point at normal distance `w` above the bed
    /// of cell (i, j): eq. (5) for RPθ, eq. (30) for the general model.
    pub fn point(&self, i: usize, j: usize, w: f64) -> (f64, f64, f64) {
        self.model.point(&self.grid, &self.physics, i, j, w)
    }

    /// The Cartesian slope of the free surface |∂x η| at cell (i, j), centred differences
    /// (the 2D measure of eq. 41 divided by |J|).
    pub fn cartesian_slope(&self, i: usize, j: usize) -> f64 {
        self.model
            .cartesian_slope(&self.grid, &self.physics, &self.state.h, i, j)
    }

    fn stage(&mut self, from_stage1: bool, dt: f64, speed_max: f64) -> Stats {
        let (input, output) = if from_stage1 {
            (&self.stage1, &mut self.stage2)
        } else {
            (&self.state, &mut self.stage1)
        };
        let out = Out {
            state: &mut *output,
            j: &mut self.jacobian,
            c: &mut self.correction,
            moving: &mut self.moving,
        };
        let second = self.numerics.order == Order::Second;
        let needs = match (second, from_stage1) {
            (false, _) => Needs::BoundAndSpeed,
            (true, false) => Needs::Speed,
            (true, true) => Needs::Nothing,
        };
        let stage = Stage {
            grid: &self.grid,
            bc: self.boundaries,
            ph: self.physics,
            second,
            centred: self.numerics.rest == RestCriterion::Centred,
            input,
            speed_max,
            dt,
            coulomb_mu: self.physics.friction.coulomb_mu(),
            needs,
        };
        let st = self.model.stage(stage, out);
        output.t = input.t + dt;
        st
    }
    /// The cell with the fastest wave |U| + √(g H) (an estimate of the model's bound, to
    /// name the cell in errors) as (i, j, H, speed).
    pub fn fastest_cell(&self) -> (usize, usize, f64, f64) {
        let g = self.physics.g;
        let mut best = (0, f64::NEG_INFINITY);
        for k in 0..self.grid.cells() {
            let h = self.state.h[k];
            let a = self.speed(k) + (g * h.max(0.0)).sqrt();
            if a > best.1 || (a.is_nan() && !best.1.is_nan()) {
                best = (k, a);
            }
        }
        let k = best.0;
        (
            k % self.grid.nx,
            k / self.grid.nx,
            self.state.h[k],
            self.speed(k),
        )
    }

    /// The first cell whose H, HU or HV is not finite, as (i, j).
    pub fn first_non_finite(&self) -> Option<(usize, usize)> {
        let s = &self.state;
        let bad = |v: &[f64]| v.iter().position(|x| !x.is_finite());
        [bad(&s.h), bad(&s.qx), bad(&s.qy)]
            .into_iter()
            .flatten()
            .min()
            .map(|k| (k % self.grid.nx, k / self.grid.nx))
    }

    /// Volume poured by the sources from t = 0 to now ([`source::poured_until`]); the mass
    /// balance is mass + outflow − poured = the initial mass.
    pub fn poured(&self) -> f64 {
        source::poured_until(&self.sources, self.state.t)
    }

    /// Advances by one time step of at most `dt_cap`; returns the step taken. A step is, in
    /// order (`flow_step`, then the pour):
    ///
    /// 1. **CFL.** Δt = CFL / a_max, a_max = max_k((|U| + c)/ΔX̂ + (|V| + c)/ΔY) of the state
    ///    as the last step left it (`Model::wave_bound` at the start), capped by `dt_cap`;
    ///    refused below `dt_floor` ([`SolverError::TimeStepCollapse`]). Nothing wet: time
    ///    passes and nothing else happens.
    /// 2. **Companion run.** Where Table 1's |U|max is read from the run without correction
    ///    (`SpeedMax::Uncorrected`, `UncorrectedPeak`), the NC companion is advanced to this
    ///    run's time and gives |U|max for both stages; otherwise each stage uses the largest
    ///    speed at its start.
    /// 3. **Stage 1.** The model's stage from the state into `stage1`: faces (reconstruction,
    ///    flux, the hold of faces between cells at rest, `solver::hold`), then each cell's
    ///    update and friction projection (`Family::stage`).
    /// 4. **Order 2: stage 2 and Heun.** The same stage from `stage1` into `stage2`, then the
    ///    average of the initial state and `stage2`, cells that friction held at both stages
    ///    ending at rest (`solver::heun`).
    /// 5. **Halving.** A stage that would make a thickness negative beyond round-off is
    ///    redone with Δt/2 (up to 40 times, then [`SolverError::Positivity`]).
    /// 6. **Finish.** The state is checked finite; the outflow through open sides, the wave
    ///    bound of the next step, the step count and Δt are kept.
    /// 7. **Sources.** The volume the sources pour over [t, t + Δt] is added
    ///    (`solver::source`); on a dry bed the step is the pour's own CFL step.
    pub fn step(&mut self, dt_cap: f64) -> Result<f64, SolverError> {
        if self.sources.is_empty() {
            return self.flow_step(dt_cap);
        }
        let t0 = self.state.t;
        let dt = self.flow_step(self.pour_cap(dt_cap))?;
        self.pour(t0, self.state.t);
        Ok(dt)
    }

    /// The cap of a step with sources: `dt_cap`, and on a dry bed, which has no CFL bound,
    /// the CFL step of the layer being poured and no further than the next source's start.
    pub fn pour_cap(&self, dt_cap: f64) -> f64 {
        let t0 = self.state.t;
        if self.sources.is_empty() || self.stable_dt().is_finite() {
            return dt_cap;
        }
        let area = self.cell_area();
        let active = self.sources.iter().filter(|s| s.active(t0));
        let pour = active
            .map(|s| s.dry_step(&self.grid, area, self.numerics.cfl, self.physics.g))
            .fold(f64::INFINITY, f64::min);
        let next = self
            .sources
            .iter()
            .filter(|s| s.start > t0 && s.rate > 0.0)
            .map(|s| s.start - t0)
            .fold(f64::INFINITY, f64::min);
        dt_cap.min(pour).min(next)
    }

    /// Adds the volume the sources pour over [t0, t1] (`solver::source`) and recomputes the
    /// wave bound of the next step if anything was poured; returns whether anything was.
    pub fn pour(&mut self, t0: f64, t1: f64) -> bool {
        let area = self.cell_area();
        let mut poured = false;
        for s in &self.sources {
            let v = s.rate * s.overlap(t0, t1);
            if v.is_nan() || v <= 0.0 {
                continue;
            }
            let cells = s.cells(&self.grid);
            let per = v / cells.len().max(1) as f64;
            for k in cells {
                self.state.h[k] += per / self.model.volume(k, 1.0, area);
                poured = true;
            }
        }
        if poured {
            (self.amax, self.speed_max) =
                self.model
                    .wave_bound(&self.grid, &self.physics, &self.state);
        }
        poured
    }

    /// The time step the CFL condition allows, or [`SolverError::TimeStepCollapse`] (with
    /// the fastest cell) where it fell below `dt_floor`.
    pub fn check_time_step(&self) -> Result<f64, SolverError> {
        let stable = self.stable_dt();
        if stable < self.dt_floor || stable.is_nan() {
            let (i, j, h, speed) = self.fastest_cell();
            return Err(SolverError::TimeStepCollapse {
                t: self.state.t,
                dt: stable,
                floor: self.dt_floor,
                i,
                j,
                x: self.grid.x(i),
                y: self.grid.y(j),
                h,
                speed,
            });
        }
        Ok(stable)
    }

    /// One step of the flow alone (no sources).
    fn flow_step(&mut self, dt_cap: f64) -> Result<f64, SolverError> {
        let stable = self.check_time_step()?;
        let mut dt = stable.min(dt_cap);
        if !dt.is_finite() {
            // Nothing is wet: time passes and nothing happens.
            dt = dt_cap;
            self.state.t += dt;
            self.last_dt = dt;
            self.steps += 1;
            return Ok(dt);
        }
        let table_max = self.uncorrected_speed_max()?;
        for _ in 0..40 {
            let s1 = self.stage(false, dt, table_max.unwrap_or(self.speed_max));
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
                    let s2 = self.stage(true, dt, table_max.unwrap_or(s1.speed_max));
                    if s2.negative {
                        dt *= 0.5;
                        continue;
                    }
                    // Heun: average of the initial state and the second stage, cells that
                    // friction held at both stages at rest.
                    let (a, s) = heun::average(
                        &self.grid,
                        &self.physics,
                        &self.model,
                        &mut self.state,
                        &self.stage1,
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

    /// |U|max of Table 1 from the run without correction (`SpeedMax::Uncorrected` or
    /// `UncorrectedPeak`), when that reading is chosen and the correction uses |U|max: the
    /// companion NC run, started from this run's state when the reading is first needed (at
    /// t = 0 in a run from its scene), is advanced to this run's time; its largest speed at
    /// the start of the step (`Uncorrected`), or the largest of those since it started
    /// (`UncorrectedPeak`), is used for both stages. None: the run's own maximum applies.
    fn uncorrected_speed_max(&mut self) -> Result<Option<f64>, SolverError> {
        let reading = self.physics.readings.speed_max;
        if !(reading.needs_companion() && self.physics.rule().need_slow) {
            self.companion = None;
            self.companion_peak = 0.0;
            return Ok(None);
        }
        let mut ph = self.physics;
        ph.correction = Correction::NC;
        ph.readings.speed_max = SpeedMax::Current;
        if self.companion.is_none() {
            self.companion = Some(Box::new(self.clone()));
            self.companion_peak = 0.0;
        }
        let c = self.companion.as_mut().expect("just made");
        c.physics = ph;
        // The same run without correction: a pour started since (the sandbox) pours there too.
        c.sources.clone_from(&self.sources);
        c.numerics = self.numerics;
        c.boundaries = self.boundaries;
        c.dt_floor = self.dt_floor;
        c.advance_to(self.state.t)?;
        self.companion_peak = self.companion_peak.max(c.speed_max);
        Ok(Some(match reading {
            SpeedMax::UncorrectedPeak => self.companion_peak,
            _ => c.speed_max,
        }))
    }

    /// The companion NC run of `SpeedMax::Uncorrected` or `UncorrectedPeak`, if one is
    /// stepped alongside.
    pub fn companion(&self) -> Option<&Solver> {
        self.companion.as_deref()
    }

    /// Continues the companion run from a checkpoint: `companion` (a copy of this run
    /// given the companion's checkpointed state by [`Solver::restore`]) steps alongside as
    /// the companion did, with the peak speed `peak` it had.
    pub fn set_companion(&mut self, mut companion: Solver, peak: f64) {
        companion.companion = None;
        companion.companion_peak = 0.0;
        self.companion = Some(Box::new(companion));
        self.companion_peak = peak;
    }

    fn finish(
        &mut self,
        dt: f64,
        outflow_rate: f64,
        amax: f64,
        speed_max: f64,
    ) -> Result<(), SolverError> {
        // A NaN would pass `f64::max` (which drops it) and count as dry: the state itself is
        // checked, every step (a counting pass, which vectorises).
        let s = &self.state;
        if !(amax.is_finite() && finite(&s.h) && finite(&s.qx) && finite(&s.qy)) {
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

/// Whether every value of `a` is finite (no NaN, no infinity): x · 0 is 0 for a finite x
/// and NaN otherwise, and a NaN stays in a sum. Four independent sums, so that the loop
/// vectorises with the baseline SSE2 (a count of `!is_finite()` ran scalar: 7–9
/// instructions a value, 4 % of a first-order step).
fn finite(a: &[f64]) -> bool {
    let mut s = [0.0f64; 4];
    let chunks = a.chunks_exact(4);
    let rest: f64 = chunks.remainder().iter().map(|x| x * 0.0).sum();
    for c in chunks {
        for (s, x) in s.iter_mut().zip(c) {
            *s += x * 0.0;
        }
    }
    (s[0] + s[1] + s[2] + s[3] + rest) == 0.0
}

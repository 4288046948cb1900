//! A GPU run that a CPU [`Solver`] follows: `repose run --solver gpu` and `repose sweep
//! --solver gpu` step the RPθ scheme on the GPU ([`GpuRun`]) and give its state, J, C,
//! moving flags, bounds, step count and time back to the solver after each step, so that
//! everything a run does with its solver (outputs, peaks, checkpoints, stop criteria, the
//! named cell of a failure) is the same code for both.
//!
//! The GPU's state is f32 ([`GpuRun`]); read back, the solver holds those values as f64.
//! The volume that left through open sides is the fall of the GPU's mass sum (RPθ on the
//! GPU has no sources, so nothing else changes it), to f32 round-off of the total.
//!
//! Reading the state back after every step keeps the run's files exactly those of the CPU
//! path's code; it is the cost of this first form (docs/gpu.md): the step itself stays on
//! the GPU.

use super::{Gpu, GpuError, GpuRun, GpuStepError, GpuUnsupported};
use crate::solver::{Solver, SolverError};

/// A GPU run and what the solver that follows it needs.
pub struct Mirrored {
    gpu: Gpu,
    run: GpuRun,
    /// The GPU's mass sum at the start, and the solver's outflow then.
    start: (f64, f64),
}

impl Mirrored {
    /// The GPU run of `s` from its present state, on the first Vulkan adapter.
    pub fn new(s: &Solver) -> Result<Mirrored, GpuUnsupported> {
        let gpu = Gpu::new()?;
        let run = GpuRun::new(&gpu, s)?;
        let start = (run.mass(), s.outflow);
        Ok(Mirrored { gpu, run, start })
    }

    /// The adapter, as `Gpu::describe` names it.
    pub fn adapter(&self) -> String {
        self.gpu.describe()
    }

    /// One step of at most `dt_cap` on the GPU; `s` then holds its result.
    pub fn step(&mut self, s: &mut Solver, dt_cap: f64) -> Result<(), SolverError> {
        self.run.step(&self.gpu, dt_cap).map_err(|e| match e {
            GpuStepError::Positivity { t, dt } => SolverError::Positivity { t, dt },
            GpuStepError::NotFinite { t } => SolverError::NotFinite { t },
            GpuStepError::Gpu(e) => device(e),
        })?;
        self.sync(s)
    }

    /// Sets the time of both runs (a step that lands on an output time within round-off).
    pub fn set_time(&mut self, s: &mut Solver, t: f64) {
        self.run.set_time(t);
        s.state.t = t;
    }

    /// Gives the GPU run's state and fields to `s`.
    fn sync(&self, s: &mut Solver) -> Result<(), SolverError> {
        let state = self.run.state(&self.gpu).map_err(device)?;
        let f = self.run.fields(&self.gpu).map_err(device)?;
        let totals = self.run.totals();
        let outflow = self.start.1 + (self.start.0 - self.run.mass()).max(0.0);
        s.restore(
            state,
            f.jacobian,
            f.correction,
            f.moving,
            (totals.amax, totals.speed_max),
            outflow,
            self.run.steps,
            self.run.last_dt,
        )
    }
}

fn device(e: GpuError) -> SolverError {
    SolverError::Device(e.to_string())
}

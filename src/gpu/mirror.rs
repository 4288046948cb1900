//! A GPU run that a CPU [`Solver`] follows: `repose run --solver gpu`, `repose sweep
//! --solver gpu` and the window step the RPθ scheme on the GPU ([`GpuRun`]); the solver
//! takes its time and step count after each step, and its state, J, C, moving flags and
//! bounds when [`Mirrored::sync`] is called (after every step in `repose run`, whose peaks
//! look at every step; once a frame in the window), so that everything a run does with its
//! solver (outputs, peaks, checkpoints, stop criteria, the named cell of a failure) is the
//! same code for both.
//!
//! The GPU's state is f32 ([`GpuRun`]); read back, the solver holds those values as f64.
//! Sources (a scene's pours, the sandbox's) pour as on the CPU, a split step after each
//! flow step (`Solver::pour_cap`, `Solver::pour`, on the solver that holds the GPU's state),
//! and the state goes back to the GPU. The volume that left through open sides is what the
//! GPU's mass sum lacks of the start's and the volume poured since, to f32 round-off of the
//! total.
//!
//! Reading the state back after every step keeps the run's files exactly those of the CPU
//! path's code; it is the cost of `repose run` on the GPU (docs/gpu.md): the step itself
//! stays on the GPU. A run with sources is read back after every step (the pour is the
//! solver's).

use super::{Gpu, GpuError, GpuRun, GpuStepError, GpuUnsupported};
use crate::solver::source::poured_until;
use crate::solver::{Solver, SolverError};

/// A GPU run and what the solver that follows it needs.
pub struct Mirrored {
    gpu: Gpu,
    run: GpuRun,
    /// The GPU's mass sum at the start, the solver's outflow and the time then.
    start: (f64, f64, f64),
    /// The solver's state is older than the GPU's (`sync` reads it back).
    stale: bool,
}

impl Mirrored {
    /// The GPU run of `s` from its present state, on the first Vulkan adapter.
    pub fn new(s: &Solver) -> Result<Mirrored, GpuUnsupported> {
        let gpu = Gpu::new()?;
        let run = GpuRun::flow_of(&gpu, s)?;
        let start = (run.mass(), s.outflow, s.time());
        Ok(Mirrored {
            gpu,
            run,
            start,
            stale: false,
        })
    }

    /// The adapter, as `Gpu::describe` names it.
    pub fn adapter(&self) -> String {
        self.gpu.describe()
    }

    /// One step of at most `dt_cap` on the GPU; `s` then has its time and step count, and
    /// its state after [`Mirrored::sync`] (at once where `s` has sources, which pour onto the
    /// solver's state).
    pub fn step(&mut self, s: &mut Solver, dt_cap: f64) -> Result<(), SolverError> {
        let t0 = s.time();
        // The floor of the time step, as on the CPU: the fastest cell named from the state.
        let stable = self.run.stable_dt();
        if stable < s.dt_floor || stable.is_nan() {
            self.sync_at(s, t0)?;
            s.check_time_step()?;
        }
        let stepped = self.run.step(&self.gpu, s.pour_cap(dt_cap));
        if let Err(GpuStepError::NotFinite { .. }) = stepped {
            // The state as it is, so that the run names its first cell that is not finite.
            let _ = self.sync_at(s, t0);
        }
        stepped.map_err(|e| match e {
            GpuStepError::Positivity { t, dt } => SolverError::Positivity { t, dt },
            GpuStepError::NotFinite { t } => SolverError::NotFinite { t },
            GpuStepError::Gpu(e) => device(e),
        })?;
        if s.sources.is_empty() {
            s.state.t = self.run.time();
            s.steps = self.run.steps;
            s.last_dt = self.run.last_dt;
            self.stale = true;
            return Ok(());
        }
        self.sync_at(s, t0)?;
        if s.pour(t0, s.time()) {
            self.run.set_state(&self.gpu, &s.state).map_err(device)?;
        }
        Ok(())
    }

    /// Gives the GPU run's state and fields to `s`, if they are newer than its own.
    pub fn sync(&mut self, s: &mut Solver) -> Result<(), SolverError> {
        if self.stale {
            self.sync_at(s, s.time())?;
        }
        Ok(())
    }

    /// Sets the time of both runs (a step that lands on an output time within round-off).
    pub fn set_time(&mut self, s: &mut Solver, t: f64) {
        self.run.set_time(t);
        s.state.t = t;
    }

    /// Gives the GPU run's state and fields to `s`, whose sources have poured onto it up
    /// to `poured_to`.
    fn sync_at(&mut self, s: &mut Solver, poured_to: f64) -> Result<(), SolverError> {
        self.stale = false;
        let state = self.run.state(&self.gpu).map_err(device)?;
        let f = self.run.fields(&self.gpu).map_err(device)?;
        let totals = self.run.totals();
        let (m0, out0, t0) = self.start;
        let poured = poured_until(&s.sources, poured_to) - poured_until(&s.sources, t0);
        let outflow = out0 + (m0 + poured - self.run.mass()).max(0.0);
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

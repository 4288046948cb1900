//! Which solver steps a run: the f64 CPU solver (the reference, the default) or the GPU
//! one (`--solver gpu`, the `gpu` feature: `gpu::Mirrored`, the RPθ scheme in f32 whose
//! results the CPU solver takes after each step, so that the run's outputs are written by
//! the same code either way).
//!
//! A GPU asked for and not there (no Vulkan adapter, a build without the `gpu` feature, or a
//! scene the GPU path does not run: the general model, |U|max from the uncorrected run) is said on standard error, and the run goes on on the CPU; the run's
//! record (`run.csv`, `solver`) says which ran.

use crate::solver::{Solver, SolverError};

/// The solver asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverKind {
    #[default]
    Cpu,
    Gpu,
}

impl SolverKind {
    /// `cpu` or `gpu`, as on the command line and in checkpoints.
    pub fn parse(s: &str) -> Result<SolverKind, String> {
        match s {
            "cpu" => Ok(SolverKind::Cpu),
            "gpu" => Ok(SolverKind::Gpu),
            other => Err(format!("--solver: expected cpu or gpu, found '{other}'")),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Cpu => "cpu",
            SolverKind::Gpu => "gpu",
        }
    }
}

/// The solver that steps a run. Not `Clone`: a GPU run owns its device and buffers; the
/// solver that follows it holds the state that is copied.
pub enum Engine {
    Cpu,
    #[cfg(feature = "gpu")]
    Gpu(Box<crate::gpu::Mirrored>),
}

impl Engine {
    /// The engine for `kind` on `s` (its present state); where the GPU cannot run it,
    /// `warn` is told why and the CPU runs.
    pub fn choose(kind: SolverKind, s: &Solver, warn: &mut dyn FnMut(String)) -> Engine {
        match kind {
            SolverKind::Cpu => Engine::Cpu,
            #[cfg(feature = "gpu")]
            SolverKind::Gpu => match crate::gpu::Mirrored::new(s) {
                Ok(m) => Engine::Gpu(Box::new(m)),
                Err(e) => {
                    warn(format!("--solver gpu: {e}; running on the CPU"));
                    Engine::Cpu
                }
            },
            #[cfg(not(feature = "gpu"))]
            SolverKind::Gpu => {
                let _ = s;
                warn(
                    "--solver gpu: this build of repose has no GPU solver (build it with the \
                     gpu feature); running on the CPU"
                        .into(),
                );
                Engine::Cpu
            }
        }
    }

    /// What runs: `cpu`, or `gpu` and the adapter.
    pub fn describe(&self) -> String {
        match self {
            Engine::Cpu => "cpu".into(),
            #[cfg(feature = "gpu")]
            Engine::Gpu(m) => format!("gpu: {}", m.adapter()),
        }
    }

    /// Which kind runs.
    pub fn kind(&self) -> SolverKind {
        match self {
            Engine::Cpu => SolverKind::Cpu,
            #[cfg(feature = "gpu")]
            Engine::Gpu(_) => SolverKind::Gpu,
        }
    }

    /// One step of `s` of at most `dt_cap`. On the GPU `s` has the step's time and step
    /// count at once, and its state, J, C and flags after [`Engine::sync`].
    pub fn step(&mut self, s: &mut Solver, dt_cap: f64) -> Result<(), SolverError> {
        match self {
            Engine::Cpu => s.step(dt_cap).map(|_| ()),
            #[cfg(feature = "gpu")]
            Engine::Gpu(m) => m.step(s, dt_cap),
        }
    }

    /// Brings `s` up to date with the steps taken (a read-back on the GPU; nothing on the
    /// CPU, whose steps are the solver's own).
    pub fn sync(&mut self, s: &mut Solver) -> Result<(), SolverError> {
        match self {
            Engine::Cpu => {
                let _ = s;
                Ok(())
            }
            #[cfg(feature = "gpu")]
            Engine::Gpu(m) => m.sync(s),
        }
    }

    /// Steps `s` until time `t` exactly (the last step shortened to land on it), as
    /// `Solver::advance_to`.
    pub fn advance_to(&mut self, s: &mut Solver, t: f64) -> Result<(), SolverError> {
        match self {
            Engine::Cpu => s.advance_to(t),
            #[cfg(feature = "gpu")]
            Engine::Gpu(_) => {
                while s.time() < t {
                    self.step(s, t - s.time())?;
                    if t - s.time() <= 1e-12 * t.abs().max(1.0) {
                        self.land(s, t);
                    }
                }
                Ok(())
            }
        }
    }

    /// Whether the GPU adapter there is, if any, is a real GPU (not a CPU one such as
    /// lavapipe): the window's default solver is the GPU only then.
    pub fn real_gpu_present() -> bool {
        #[cfg(feature = "gpu")]
        {
            crate::gpu::Gpu::new().is_ok_and(|g| !g.is_software())
        }
        #[cfg(not(feature = "gpu"))]
        {
            false
        }
    }

    /// Sets the run's time to `t` (a step that ends within round-off of an output time).
    pub fn land(&mut self, s: &mut Solver, t: f64) {
        match self {
            Engine::Cpu => s.state.t = t,
            #[cfg(feature = "gpu")]
            Engine::Gpu(m) => m.set_time(s, t),
        }
    }
}

//! The solver on the GPU (issue 25), behind the `gpu` feature: wgpu compute shaders in WGSL,
//! the state in f32 storage buffers, read back only when something needs it. The f64 CPU
//! solver (`solver`) stays the reference; everything here is checked against it
//! (`tests/gpu.rs`), in CI on Mesa's lavapipe (Vulkan on the CPU).
//!
//! What it owns, one file each:
//! - [`device`]: the adapter and device (a clear error where there is none; whether the
//!   adapter is a real GPU or a CPU one).
//! - [`buffers`]: the state's fields as f32 storage buffers, uploaded from and read back
//!   into a [`State`](crate::solver::state::State).
//! - [`reduce`]: the reductions a step and the diagnostics need (the CFL wave bound, the
//!   largest speed, the mass), two passes of workgroup trees, so that the mass is summed to
//!   f32 round-off of the total rather than of each cell.
//!
//! - [`rp`]: the RPθ scheme (`solver::rp`, the hold test of `solver::hold` included), its
//!   face and cell kernels in `shaders/rp.wgsl`, and the time stepping around them.
//! - [`mirror`]: a GPU run that a CPU `Solver` follows step by step, so that `repose run
//!   --solver gpu` writes its outputs with the CPU path's code.

pub mod buffers;
pub mod device;
pub mod mirror;
pub mod reduce;
pub mod rp;

pub use buffers::GpuState;
pub use device::{Gpu, GpuError};
pub use mirror::Mirrored;
pub use reduce::{Reducer, Totals};
pub use rp::{GpuRun, GpuStepError, GpuUnsupported, StepFields};

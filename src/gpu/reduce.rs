//! The reductions of a state on the GPU (`shaders/reduce.wgsl`): the CFL wave bound, the
//! largest speed and the sum of H, in two passes (cells into one partial per workgroup of
//! 256, then the partials into one), so that only 16 bytes come back.
//!
//! **Accuracy of the mass.** The first pass adds 256 f32 values as a tree (8 levels), the
//! second adds its share of the partials with Kahan's compensation, then a tree again: the
//! sum is within about (8 + 2 + 8) ε₃₂ of the exact sum of the f32 thicknesses, ε₃₂ = 2⁻²⁴,
//! relative to the total, whatever the number of cells (a plain running sum would grow as
//! n ε₃₂). The maxima are exact maxima of f32 values, each a few ε₃₂ from its f64 value.

use super::buffers::GpuState;
use super::device::{Gpu, GpuError};
use crate::solver::H_DRY;
use crate::solver::grid::Grid;
use crate::solver::params::Physics;
use wgpu::util::DeviceExt;

const WG: u32 = 256;
/// Workgroups in X of one dispatch (the device limit is 65535 a dimension).
const MAX_X: u32 = 32768;

/// What the reductions give, in f64 for the host.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Totals {
    /// max over cells of (|U| + c)/ΔX̂ (+ (|V| + c)/ΔY in 2D).
    pub amax: f64,
    /// The largest speed.
    pub speed_max: f64,
    /// Σ H over the cells (times the cell area: the volume).
    pub h_sum: f64,
}

/// The two reduction pipelines.
pub struct Reducer {
    cells: wgpu::ComputePipeline,
    partials: wgpu::ComputePipeline,
}

/// The workgroup grid of a dispatch over `n` items: (x, y) with x ≤ MAX_X.
pub(crate) fn groups(n: usize) -> (u32, u32) {
    let g = (n as u32).div_ceil(WG).max(1);
    let x = g.min(MAX_X);
    (x, g.div_ceil(x))
}

impl Reducer {
    pub fn new(gpu: &Gpu) -> Reducer {
        let module = gpu
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("reduce.wgsl"),
                source: wgpu::ShaderSource::Wgsl(include_str!("shaders/reduce.wgsl").into()),
            });
        let pipeline = |entry: &str| {
            gpu.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(entry),
                    layout: None,
                    module: &module,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                })
        };
        Reducer {
            cells: pipeline("cells"),
            partials: pipeline("partials"),
        }
    }

    /// The totals of `s` on `grid` with the plane of `ph`.
    pub fn totals(
        &self,
        gpu: &Gpu,
        grid: &Grid,
        ph: &Physics,
        s: &GpuState,
    ) -> Result<Totals, GpuError> {
        let dev = &gpu.device;
        let (gx, gy) = groups(s.cells);
        let n_partials = (gx * gy) as usize;
        let params = |n: u32, groups_x: u32| {
            let u = [n, grid.is_2d() as u32, groups_x, 0];
            let f = [
                (ph.g * ph.plane.cos) as f32,
                (ph.plane.cos / grid.dx) as f32,
                (1.0 / grid.dy) as f32,
                H_DRY as f32,
            ];
            let mut b = bytemuck::cast_slice(&u).to_vec();
            b.extend_from_slice(bytemuck::cast_slice(&f));
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("reduce params"),
                contents: &b,
                usage: wgpu::BufferUsages::UNIFORM,
            })
        };
        let storage = |label: &str, n: usize| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16 * n as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        };
        let partial = storage("partials", n_partials);
        let out = storage("totals", 1);
        let (p1, p2) = (params(s.cells as u32, gx), params(n_partials as u32, 1));
        let bind = |pipe: &wgpu::ComputePipeline, entries: &[(u32, &wgpu::Buffer)]| {
            let entries: Vec<wgpu::BindGroupEntry> = entries
                .iter()
                .map(|&(binding, b)| wgpu::BindGroupEntry {
                    binding,
                    resource: b.as_entire_binding(),
                })
                .collect();
            dev.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &pipe.get_bind_group_layout(0),
                entries: &entries,
            })
        };
        let b1 = bind(
            &self.cells,
            &[(0, &p1), (1, &s.h), (2, &s.qx), (3, &s.qy), (4, &partial)],
        );
        let b2 = bind(&self.partials, &[(0, &p2), (4, &partial), (5, &out)]);
        let mut enc = dev.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.cells);
            pass.set_bind_group(0, &b1, &[]);
            pass.dispatch_workgroups(gx, gy, 1);
            pass.set_pipeline(&self.partials);
            pass.set_bind_group(0, &b2, &[]);
            pass.dispatch_workgroups(1, 1, 1);
        }
        gpu.queue.submit([enc.finish()]);
        let raw = gpu.read(&out, 16)?;
        let v: &[f32] = bytemuck::cast_slice(&raw);
        Ok(Totals {
            amax: v[0] as f64,
            speed_max: v[1] as f64,
            h_sum: v[2] as f64,
        })
    }
}

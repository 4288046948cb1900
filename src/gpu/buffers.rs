//! The state of a run on the GPU: H, qx and qy as f32 storage buffers of
//! nx × ny cells each, row after row as in [`State`] (cell (i, j) at j nx + i). f32 halves
//! the memory traffic the kernels are bound by; the f64 CPU solver stays the reference, and
//! an upload followed by a read-back returns each value rounded to f32 once.

use super::device::{Gpu, GpuError};
use crate::solver::state::State;
use wgpu::util::DeviceExt;

/// The fields of one state on the GPU.
pub struct GpuState {
    pub cells: usize,
    pub h: wgpu::Buffer,
    pub qx: wgpu::Buffer,
    pub qy: wgpu::Buffer,
}

/// f64 values rounded to f32, as bytes.
fn f32_bytes(v: &[f64]) -> Vec<u8> {
    let f: Vec<f32> = v.iter().map(|&x| x as f32).collect();
    bytemuck::cast_slice(&f).to_vec()
}

/// One field of f64 values as an f32 storage buffer (the state's fields, the bed offset B̃).
pub fn field(gpu: &Gpu, label: &str, v: &[f64]) -> Result<wgpu::Buffer, GpuError> {
    gpu.check_size(4 * v.len() as u64)?;
    Ok(gpu
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: &f32_bytes(v),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_SRC
                | wgpu::BufferUsages::COPY_DST,
        }))
}

impl GpuState {
    /// Uploads `s` (qy zero in 1D, where it is empty).
    pub fn upload(gpu: &Gpu, s: &State) -> Result<GpuState, GpuError> {
        let cells = s.h.len();
        let qy = if s.qy.is_empty() {
            vec![0.0; cells]
        } else {
            s.qy.clone()
        };
        Ok(GpuState {
            cells,
            h: field(gpu, "h", &s.h)?,
            qx: field(gpu, "qx", &s.qx)?,
            qy: field(gpu, "qy", &qy)?,
        })
    }

    /// Writes `s` into the buffers (same number of cells).
    pub fn write(&self, gpu: &Gpu, s: &State) {
        assert_eq!(s.h.len(), self.cells, "the state's size changed");
        gpu.queue.write_buffer(&self.h, 0, &f32_bytes(&s.h));
        gpu.queue.write_buffer(&self.qx, 0, &f32_bytes(&s.qx));
        if !s.qy.is_empty() {
            gpu.queue.write_buffer(&self.qy, 0, &f32_bytes(&s.qy));
        }
    }

    /// Reads the fields back into `s` (its time unchanged; qy left empty in 1D).
    pub fn read_into(&self, gpu: &Gpu, s: &mut State) -> Result<(), GpuError> {
        let bytes = 4 * self.cells as u64;
        let back = |b: &wgpu::Buffer, out: &mut Vec<f64>| -> Result<(), GpuError> {
            let raw = gpu.read(b, bytes)?;
            let f: &[f32] = bytemuck::cast_slice(&raw);
            out.clear();
            out.extend(f.iter().map(|&x| x as f64));
            Ok(())
        };
        back(&self.h, &mut s.h)?;
        back(&self.qx, &mut s.qx)?;
        if !s.qy.is_empty() {
            back(&self.qy, &mut s.qy)?;
        }
        Ok(())
    }
}

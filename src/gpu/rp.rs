//! The RPθ scheme on the GPU (`shaders/rp.wgsl`): the stage of `solver::rp` (faces with the
//! hold test of `solver::hold`, the cell update, friction, J and C), first order and Heun's
//! second order with the rest rule, every correction of Table 1, Coulomb and
//! Pouliquen–Forterre, open, wall and periodic sides, both rest criteria; the time stepping of
//! `Solver::step` steps 1, 3–6 (CFL, stages, Heun, halving, finish).
//!
//! A run starts from a CPU [`Solver`] (its grid, sides, physics, numerics, bed and state) and
//! keeps its state on the GPU; [`GpuRun::state`] reads it back. Per step it reads back 16
//! bytes of totals (the next Δt) and 4 bytes of the negativity flag (the halving), nothing
//! else. Not on the GPU yet, refused with [`GpuUnsupported`]: the general model, sources
//! (the sandbox's pours), |U|max from the run without correction (`SpeedMax::Uncorrected*`).

use super::buffers::GpuState;
use super::device::{Gpu, GpuError};
use super::reduce::{Reducer, Totals};
use crate::physics::friction::FrictionLaw;
use crate::physics::readings::{JFactor, SpeedMax};
use crate::solver::grid::{Boundary, Grid};
use crate::solver::params::{Numerics, Order, Physics, RestCriterion};
use crate::solver::state::State;
use crate::solver::{H_DRY, Solver};
use wgpu::util::DeviceExt;

/// What the GPU path does not run yet.
#[derive(Debug, thiserror::Error)]
pub enum GpuUnsupported {
    #[error("the GPU solver runs the RPθ model only (this scene uses the general model)")]
    General,
    #[error("the GPU solver has no sources yet (this run pours)")]
    Sources,
    #[error("the GPU solver reads |U|max from the run itself only (speed_max: current)")]
    Companion,
    #[error(transparent)]
    Gpu(#[from] GpuError),
}

/// Why a GPU run stopped.
#[derive(Debug, thiserror::Error)]
pub enum GpuStepError {
    #[error("the thickness would become negative even with a time step of {dt:e} s at t = {t} s")]
    Positivity { t: f64, dt: f64 },
    #[error("the state is no longer finite at t = {t} s")]
    NotFinite { t: f64 },
    #[error(transparent)]
    Gpu(#[from] GpuError),
}

/// What a step leaves besides the state, read back (`Solver`'s fields of the same names).
#[derive(Clone, Debug)]
pub struct StepFields {
    pub moving: Vec<u8>,
    pub jacobian: Vec<f64>,
    pub correction: Vec<f64>,
}

/// The f32 relative round-off of the hold test (`stage::ROUND_OFF` is 16 ε of f64).
const ROUND_OFF_32: f32 = 16.0 * f32::EPSILON;
/// A thickness below zero by less than this times max(H, 1 mm) is round-off (the CPU's
/// 1e-13 is 450 ε of f64; the same 450 ε of f32).
const NEG_ROUND_OFF_32: f32 = 450.0 * f32::EPSILON;

const WG: (u32, u32) = (64, 4);

/// A run of the RPθ scheme on the GPU.
pub struct GpuRun {
    pub grid: Grid,
    pub physics: Physics,
    pub numerics: Numerics,
    sides: [Boundary; 4],
    t: f64,
    pub steps: u64,
    pub last_dt: f64,
    /// The totals of the state (its wave bound, largest speed and ΣH).
    totals: Totals,
    state: GpuState,
    stage1: GpuState,
    stage2: GpuState,
    /// B̃, f32.
    bed: wgpu::Buffer,
    xf: wgpu::Buffer,
    yf: wgpu::Buffer,
    j: wgpu::Buffer,
    c: wgpu::Buffer,
    moving: wgpu::Buffer,
    flags: wgpu::Buffer,
    x_faces: wgpu::ComputePipeline,
    y_faces: wgpu::ComputePipeline,
    cells: wgpu::ComputePipeline,
    heun: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    reducer: Reducer,
}

fn side(b: Boundary) -> u32 {
    match b {
        Boundary::Open => 0,
        Boundary::Wall => 1,
        Boundary::Periodic => 2,
    }
}

impl GpuRun {
    /// The GPU run of `s` (its present state and settings).
    pub fn new(gpu: &Gpu, s: &Solver) -> Result<GpuRun, GpuUnsupported> {
        if !s.sources.is_empty() {
            return Err(GpuUnsupported::Sources);
        }
        Self::flow_of(gpu, s)
    }

    /// The GPU run of the flow of `s` alone: its sources, if any, are the caller's to pour
    /// between steps (`gpu::Mirrored` does, with [`GpuRun::set_state`]).
    pub fn flow_of(gpu: &Gpu, s: &Solver) -> Result<GpuRun, GpuUnsupported> {
        if s.is_general() {
            return Err(GpuUnsupported::General);
        }
        if s.physics.readings.speed_max != SpeedMax::Current && s.physics.rule().need_slow {
            return Err(GpuUnsupported::Companion);
        }
        let n = s.grid.cells();
        let (nx, ny) = (s.grid.nx, s.grid.ny);
        let faces_x = (nx + 1) * ny;
        let faces_y = if s.grid.is_2d() { nx * (ny + 1) } else { 1 };
        gpu.check_size(32 * faces_x.max(faces_y) as u64)?;
        let dev = &gpu.device;
        let bed = super::buffers::field(gpu, "bed", s.bed())?;
        let state = GpuState::upload(gpu, &s.state)?;
        let stage1 = GpuState::upload(gpu, &s.state)?;
        let stage2 = GpuState::upload(gpu, &s.state)?;
        let storage = |label: &str, bytes: usize| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes.max(16) as u64,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("rp.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shaders/rp.wgsl").into()),
        });
        let entry = |binding: u32, ty: wgpu::BufferBindingType| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let read = wgpu::BufferBindingType::Storage { read_only: true };
        let write = wgpu::BufferBindingType::Storage { read_only: false };
        let mut entries = vec![entry(0, wgpu::BufferBindingType::Uniform)];
        entries.extend((1..=4).map(|b| entry(b, read)));
        entries.extend((5..=13).map(|b| entry(b, write)));
        let layout = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("rp"),
            entries: &entries,
        });
        let pipeline_layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("rp"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = |name: &str| {
            dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(name),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some(name),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let mut run = GpuRun {
            grid: s.grid.clone(),
            physics: s.physics,
            numerics: s.numerics,
            sides: [
                s.boundaries.x_min,
                s.boundaries.x_max,
                s.boundaries.y_min,
                s.boundaries.y_max,
            ],
            t: s.time(),
            steps: s.steps,
            last_dt: s.last_dt,
            totals: Totals {
                amax: 0.0,
                speed_max: 0.0,
                h_sum: 0.0,
            },
            state,
            stage1,
            stage2,
            bed,
            xf: storage("x faces", 32 * faces_x),
            yf: storage("y faces", 32 * faces_y),
            j: storage("J", 4 * n),
            c: storage("C", 4 * n),
            moving: storage("moving", 4 * n),
            flags: storage("flags", 16),
            x_faces: pipeline("x_faces"),
            y_faces: pipeline("y_faces"),
            cells: pipeline("cells"),
            heun: pipeline("heun"),
            layout,
            reducer: Reducer::new(gpu),
        };
        run.totals = run
            .reducer
            .totals(gpu, &run.grid, &run.physics, &run.state)?;
        Ok(run)
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The time step the CFL condition allows now (infinite when nothing is wet), as
    /// `Solver::stable_dt`.
    pub fn stable_dt(&self) -> f64 {
        if self.totals.amax > 0.0 {
            self.numerics.cfl / self.totals.amax
        } else {
            f64::INFINITY
        }
    }

    /// Replaces the state by `s` (rounded to f32; the same cells) and takes its totals: a
    /// pour between two steps.
    pub fn set_state(&mut self, gpu: &Gpu, s: &State) -> Result<(), GpuError> {
        self.state.write(gpu, s);
        self.totals = self
            .reducer
            .totals(gpu, &self.grid, &self.physics, &self.state)?;
        Ok(())
    }

    /// Sets the simulated time (a run that lands on an output time within round-off, as
    /// `repose run` lands the CPU solver).
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
    }

    /// The totals of the present state: wave bound, largest speed, ΣH (× the cell area:
    /// the volume, `Solver::mass`).
    pub fn totals(&self) -> Totals {
        self.totals
    }

    /// The volume of material, ΣH ΔX̂ ΔY.
    pub fn mass(&self) -> f64 {
        self.totals.h_sum * self.grid.dx / self.physics.plane.cos * self.grid.dy
    }

    /// The state read back (f32 values as f64), at this run's time.
    pub fn state(&self, gpu: &Gpu) -> Result<State, GpuError> {
        let n = self.grid.cells();
        let mut s = State::at_rest(vec![0.0; n], self.grid.is_2d());
        self.state.read_into(gpu, &mut s)?;
        s.t = self.t;
        Ok(s)
    }

    /// The moving flags of the last step, J and C of its last stage.
    pub fn fields(&self, gpu: &Gpu) -> Result<StepFields, GpuError> {
        let n = 4 * self.grid.cells() as u64;
        let m = gpu.read(&self.moving, n)?;
        let m: &[u32] = bytemuck::cast_slice(&m);
        let f = |b: &wgpu::Buffer| -> Result<Vec<f64>, GpuError> {
            let raw = gpu.read(b, n)?;
            Ok(bytemuck::cast_slice::<u8, f32>(&raw)
                .iter()
                .map(|&x| x as f64)
                .collect())
        };
        Ok(StepFields {
            moving: m.iter().map(|&x| x as u8).collect(),
            jacobian: f(&self.j)?,
            correction: f(&self.c)?,
        })
    }

    /// The uniform parameters of a stage of step `dt` with |U|max `speed_max`.
    fn params(&self, dt: f64, speed_max: f64) -> Vec<u8> {
        let (g, ph) = (&self.grid, &self.physics);
        let pl = ph.plane;
        let rule = ph.rule();
        let flags = rule.always_j as u32
            | (rule.conditional as u32) << 1
            | (rule.need_slow as u32) << 2
            | (rule.need_path as u32) << 3
            | (rule.star as u32) << 4
            | (rule.positive as u32) << 5;
        let (coulomb, mu_c, pq) = match ph.friction {
            FrictionLaw::Coulomb { delta0 } => (1, delta0.tan(), [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]),
            FrictionLaw::Pouliquen(p) => (
                0,
                0.0,
                [
                    p.beta,
                    p.l,
                    p.gamma,
                    p.delta1.tan(),
                    p.delta2.tan(),
                    p.delta3.tan(),
                ],
            ),
        };
        let dxh = g.dx / pl.cos;
        let u = [
            g.nx as u32,
            g.ny as u32,
            g.is_2d() as u32,
            (self.numerics.order == Order::Second) as u32,
            side(self.sides[0]),
            side(self.sides[1]),
            side(self.sides[2]),
            side(self.sides[3]),
            (self.numerics.rest == RestCriterion::Centred) as u32,
            (ph.readings.j_factor == JFactor::WetSide) as u32,
            coulomb,
            flags,
        ];
        let f: [f32; 24] = [
            (ph.g * pl.cos) as f32,
            ph.g as f32,
            pl.sin as f32,
            pl.tan as f32,
            (1.0 / dxh) as f32,
            (1.0 / g.dy) as f32,
            (0.5 / dxh) as f32,
            (0.5 / g.dx) as f32,
            (0.5 / g.dy) as f32,
            (1.0 / g.dx) as f32,
            (pl.tan * dxh) as f32,
            dt as f32,
            speed_max as f32,
            mu_c as f32,
            H_DRY as f32,
            ROUND_OFF_32,
            NEG_ROUND_OFF_32,
            pq[0] as f32,
            pq[1] as f32,
            pq[2] as f32,
            pq[3] as f32,
            pq[4] as f32,
            pq[5] as f32,
            0.0,
        ];
        let mut b = bytemuck::cast_slice(&u).to_vec();
        b.extend_from_slice(bytemuck::cast_slice(&f));
        b
    }

    /// A bind group: the stage's input `inp` and its outputs.
    #[allow(clippy::too_many_arguments)]
    fn bind(
        &self,
        gpu: &Gpu,
        params: &wgpu::Buffer,
        inp: [&wgpu::Buffer; 3],
        out: [&wgpu::Buffer; 3],
        j: &wgpu::Buffer,
        c: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        let bufs: [&wgpu::Buffer; 14] = [
            params,
            &self.bed,
            inp[0],
            inp[1],
            inp[2],
            &self.xf,
            &self.yf,
            out[0],
            out[1],
            out[2],
            j,
            c,
            &self.moving,
            &self.flags,
        ];
        let entries: Vec<wgpu::BindGroupEntry> = bufs
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: b.as_entire_binding(),
            })
            .collect();
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &self.layout,
            entries: &entries,
        })
    }

    fn uniform(&self, gpu: &Gpu, bytes: &[u8]) -> wgpu::Buffer {
        gpu.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("rp params"),
                contents: bytes,
                usage: wgpu::BufferUsages::UNIFORM,
            })
    }

    fn dispatch(
        &self,
        pass: &mut wgpu::ComputePass,
        pipe: &wgpu::ComputePipeline,
        w: usize,
        h: usize,
    ) {
        pass.set_pipeline(pipe);
        pass.dispatch_workgroups((w as u32).div_ceil(WG.0), (h as u32).div_ceil(WG.1), 1);
    }

    /// One stage from `from` into `to`; returns whether a thickness would become negative.
    fn stage(
        &self,
        gpu: &Gpu,
        from: &GpuState,
        to: &GpuState,
        dt: f64,
        speed_max: f64,
    ) -> Result<bool, GpuError> {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        let params = self.uniform(gpu, &self.params(dt, speed_max));
        let group = self.bind(
            gpu,
            &params,
            [&from.h, &from.qx, &from.qy],
            [&to.h, &to.qx, &to.qy],
            &self.j,
            &self.c,
        );
        gpu.queue.write_buffer(&self.flags, 0, &[0u8; 16]);
        let mut enc = gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &group, &[]);
            self.dispatch(&mut pass, &self.x_faces, nx + 1, ny);
            if self.grid.is_2d() {
                self.dispatch(&mut pass, &self.y_faces, nx, ny + 1);
            }
            self.dispatch(&mut pass, &self.cells, nx, ny);
        }
        gpu.queue.submit([enc.finish()]);
        let flag = gpu.read(&self.flags, 4)?;
        Ok(flag != [0, 0, 0, 0])
    }

    /// Heun's average of the state and `stage2` into the state (`stage1`'s momentum decides
    /// the rest rule).
    fn average(&self, gpu: &Gpu) {
        let params = self.uniform(gpu, &self.params(0.0, 0.0));
        let group = self.bind(
            gpu,
            &params,
            [&self.stage2.h, &self.stage2.qx, &self.stage2.qy],
            [&self.state.h, &self.state.qx, &self.state.qy],
            &self.stage1.qx,
            &self.stage1.qy,
        );
        let mut enc = gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &group, &[]);
            self.dispatch(&mut pass, &self.heun, self.grid.nx, self.grid.ny);
        }
        gpu.queue.submit([enc.finish()]);
    }

    /// One time step of at most `dt_cap` (`Solver::step`'s steps 1, 3–6); returns it.
    pub fn step(&mut self, gpu: &Gpu, dt_cap: f64) -> Result<f64, GpuStepError> {
        let mut dt = self.stable_dt().min(dt_cap);
        if !dt.is_finite() {
            dt = dt_cap;
            self.t += dt;
            self.last_dt = dt;
            self.steps += 1;
            return Ok(dt);
        }
        let speed_max = self.totals.speed_max;
        for _ in 0..40 {
            if self.stage(gpu, &self.state, &self.stage1, dt, speed_max)? {
                dt *= 0.5;
                continue;
            }
            match self.numerics.order {
                Order::First => {
                    // The new state is stage 1's buffers.
                    std::mem::swap(&mut self.state, &mut self.stage1);
                }
                Order::Second => {
                    // Stage 2 limits Velocity* with stage 1's largest speed.
                    let s1 = if self.physics.rule().need_slow {
                        self.reducer
                            .totals(gpu, &self.grid, &self.physics, &self.stage1)?
                            .speed_max
                    } else {
                        speed_max
                    };
                    if self.stage(gpu, &self.stage1, &self.stage2, dt, s1)? {
                        dt *= 0.5;
                        continue;
                    }
                    self.average(gpu);
                }
            }
            self.totals = self
                .reducer
                .totals(gpu, &self.grid, &self.physics, &self.state)?;
            if !(self.totals.amax.is_finite() && self.totals.h_sum.is_finite()) {
                return Err(GpuStepError::NotFinite { t: self.t });
            }
            self.t += dt;
            self.last_dt = dt;
            self.steps += 1;
            return Ok(dt);
        }
        Err(GpuStepError::Positivity { t: self.t, dt })
    }

    /// Steps until time `t` exactly (the last step shortened to land on it).
    pub fn advance_to(&mut self, gpu: &Gpu, t: f64) -> Result<(), GpuStepError> {
        while self.t < t {
            self.step(gpu, t - self.t)?;
            if t - self.t <= 1e-12 * t.abs().max(1.0) {
                self.t = t;
            }
        }
        Ok(())
    }
}

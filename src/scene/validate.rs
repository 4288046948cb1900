//! The checks of a parsed scene: values that parse but make no sense (intervals, angles,
//! CFL number, friction parameters, sources), formulas that do not compile, rasters that do
//! not load, grids larger than the memory, and a built run whose first time step could not
//! reach its end time. Each error is located at the scene's name for the value (`locate`).

use super::expr::Expr;
use super::locate::{locate, locate_nth};
use super::{Bed, Domain, Friction, LoadedScene, Mass, Model, SceneError, Stop, crs};
use crate::solver::Solver;

impl LoadedScene {
    /// Bytes the solver needs per cell, about (state, two stages, J, C, flags, bed and its
    /// geometry, the scene's temporaries, the run's copy of the last good state and peak
    /// fields).
    pub fn bytes_per_cell(&self) -> u64 {
        match self.scene.model {
            Model::ReferencePlane { .. } => 200,
            Model::Topography { .. } => 320,
        }
    }

    /// Refuses a grid whose memory would exceed what the machine has available.
    fn check_memory(&self) -> Result<(), SceneError> {
        let (nx, ny) = match self.scene.domain {
            Domain::Line { cells, .. } => (cells, 1),
            Domain::Plane { cells, .. } => cells,
        };
        let per = self.bytes_per_cell();
        let bytes = (nx as u128) * (ny as u128) * per as u128;
        let available = available_memory().unwrap_or(u64::MAX / 2) as u128;
        // Beyond 2^31 cells in one direction the indices themselves overflow a row.
        if bytes > available || nx > u32::MAX as usize || ny > u32::MAX as usize {
            let gb = |b: u128| b as f64 / 1e9;
            return Err(self.error_at(
                "cells",
                format!(
                    "a grid of {nx} × {ny} = {} cells needs about {:.3} GB ({per} bytes a cell), \
                     more than the {:.3} GB of memory available: use fewer cells",
                    (nx as u128) * (ny as u128),
                    gb(bytes),
                    gb(available)
                ),
            ));
        }
        Ok(())
    }

    /// Refuses a built run that cannot reach `t_end`: its first time step would need more
    /// than [`MAX_STEPS`] steps (thickness or speed magnitudes that cannot be simulated).
    pub fn check_runnable(&self, solver: &Solver, t_end: f64) -> Result<(), SceneError> {
        let dt = solver.stable_dt();
        let steps = t_end / dt;
        if dt.is_finite() && steps <= MAX_STEPS && dt > 0.0 {
            return Ok(());
        }
        if dt.is_infinite() {
            return Ok(());
        }
        let (i, j, h, speed) = solver.fastest_cell();
        Err(self.error_at(
            "mass",
            format!(
                "the initial state cannot be simulated: its time step is {dt:e} s (CFL {}), \
                 {steps:e} steps to t = {t_end} s (at most {MAX_STEPS:e}); the fastest wave \
                 is at cell ({i}, {j}), X = {}, Y = {}: H = {h:e} m, speed {speed:e} m/s",
                solver.numerics.cfl,
                solver.grid.x(i),
                solver.grid.y(j),
            ),
        ))
    }

    /// Checks values that parse but make no sense.
    pub fn validate(&self) -> Result<(), SceneError> {
        let s = &self.scene;
        match s.model {
            Model::ReferencePlane { theta, z0 } => {
                if !z0.is_finite() {
                    return Err(self.error_at("z0", format!("expected a finite z0, found {z0}")));
                }
                if !(theta.is_finite() && theta.abs() < 90.0) {
                    return Err(self.error_at(
                        "theta",
                        format!("expected θ in degrees in (−90, 90), found {theta}"),
                    ));
                }
            }
            Model::Topography { .. } => {
                if matches!(s.bed, Bed::Plane | Bed::Offset(_)) {
                    return Err(self.error_at(
                        "Topography",
                        "the general-topography model needs the bed elevation: \
                         bed: Cartesian(\"…\"), Raster(\"file.asc\"), Bend(…) or Chute(…)",
                    ));
                }
            }
        }
        if let Some(e) = s.readings_conflict() {
            return Err(self.error_at("readings", e));
        }
        if let Some(e) = s.rest_conflict() {
            return Err(self.error_at("rest_criterion", e));
        }
        let interval = |(a, b): (f64, f64), name: &str| {
            if a.is_finite() && b.is_finite() && a < b {
                Ok(())
            } else {
                Err(self.error_at(
                    name,
                    format!("expected an interval (min, max) with min < max, found ({a}, {b})"),
                ))
            }
        };
        match &s.domain {
            Domain::Line { x, cells } => {
                interval(*x, "x:")?;
                if *cells < 3 {
                    return Err(
                        self.error_at("cells", format!("expected at least 3 cells, found {cells}"))
                    );
                }
            }
            Domain::Plane { x, y, cells } => {
                interval(*x, "x:")?;
                interval(*y, "y:")?;
                if cells.0 < 3 || cells.1 < 3 {
                    return Err(self.error_at(
                        "cells",
                        format!(
                            "expected at least 3 × 3 cells, found ({}, {})",
                            cells.0, cells.1
                        ),
                    ));
                }
            }
        }
        self.check_memory()?;
        if !(s.cfl > 0.0 && s.cfl <= 1.0) {
            return Err(self.error_at(
                "cfl",
                format!("expected a CFL number in (0, 1], found {}", s.cfl),
            ));
        }
        if !(s.t_end >= 0.0 && s.t_end.is_finite()) {
            return Err(self.error_at(
                "t_end",
                format!("expected an end time ≥ 0, found {}", s.t_end),
            ));
        }
        let mut last = 0.0;
        for &t in &s.outputs {
            if !(t > last && t.is_finite()) {
                return Err(self.error_at(
                    "outputs",
                    format!("expected increasing positive output times, found {t} after {last}"),
                ));
            }
            last = t;
        }
        if !(s.gravity > 0.0 && s.gravity.is_finite()) {
            return Err(self.error_at(
                "gravity",
                format!("expected gravity > 0, found {}", s.gravity),
            ));
        }
        if let Some(c) = &s.crs
            && let Err(e) = crs::Crs::parse(c)
        {
            return Err(self.error_at("crs", e));
        }
        if !(s.density > 0.0 && s.density.is_finite()) {
            return Err(self.error_at(
                "density",
                format!("expected a density > 0 in kg/m³, found {}", s.density),
            ));
        }
        if s.wet_threshold.is_nan() || s.wet_threshold < 0.0 {
            return Err(self.error_at(
                "wet_threshold",
                format!("expected a threshold ≥ 0, found {}", s.wet_threshold),
            ));
        }
        let angle = |v: f64, name: &str| {
            if v.is_finite() && (0.0..90.0).contains(&v) {
                Ok(())
            } else {
                Err(self.error_at(
                    name,
                    format!("expected {name} in degrees in [0, 90), found {v}"),
                ))
            }
        };
        match s.friction {
            Friction::Coulomb { delta0 } => angle(delta0, "delta0")?,
            Friction::Pouliquen(p) => {
                let (delta1, delta2) = (p.delta1, p.delta2);
                angle(delta1, "delta1")?;
                angle(delta2, "delta2")?;
                angle(p.delta3, "delta3")?;
                if delta2 < delta1 {
                    return Err(self.error_at(
                        "delta2",
                        format!("expected δ2 ≥ δ1, found δ1 = {delta1}, δ2 = {delta2}"),
                    ));
                }
                for (v, name) in [(p.beta, "beta"), (p.l, "L"), (p.gamma, "gamma")] {
                    if !(v > 0.0 && v.is_finite()) {
                        return Err(self.error_at(name, format!("expected {name} > 0, found {v}")));
                    }
                }
            }
        }
        for stop in &s.stop {
            if let Stop::KineticEnergy(f) = *stop
                && !(f > 0.0 && f < 1.0)
            {
                return Err(self.error_at(
                    "KineticEnergy",
                    format!("expected a fraction of the peak kinetic energy in (0, 1), found {f}"),
                ));
            }
        }
        self.check_sources()?;
        let (u, v) = s.initial_velocity;
        if !(u.is_finite() && v.is_finite()) {
            return Err(self.error_at("initial_velocity", "expected finite velocities"));
        }
        // Formulas compile and rasters load now, so that errors come before any work.
        match &s.bed {
            Bed::Plane => {}
            Bed::Raster(path) => {
                self.raster(path)?;
            }
            Bed::RasterExtended(path) => {
                self.raster(path)?;
                if matches!(s.model, Model::Topography { .. }) {
                    return Err(self.error_at(
                        "RasterExtended",
                        "the general model takes the raster's own cells: use Raster(…)",
                    ));
                }
            }
            Bed::Bend(b) => b.check().map_err(|m| self.error_at("Bend", m))?,
            Bed::Chute(c) => c.check().map_err(|m| self.error_at("Chute", m))?,
            Bed::Offset(f) => {
                self.formula(f, &["X", "Y"])?;
            }
            Bed::Cartesian(f) => {
                self.formula(f, &["x", "y"])?;
            }
        }
        match &s.mass {
            Mass::Thickness(f) => {
                self.formula(f, &["X", "Y"])?;
            }
            Mass::Surface(f) => {
                self.formula(f, &["x", "y"])?;
            }
            Mass::Raster { path, .. } => {
                self.raster(path)?;
            }
            Mass::Paraboloid {
                amplitude, radius, ..
            } => {
                if !(*amplitude > 0.0 && *radius > 0.0) {
                    return Err(
                        self.error_at("Paraboloid", "expected amplitude > 0 and radius > 0")
                    );
                }
            }
            Mass::Cap { radius, height, .. } => {
                if !(*radius > 0.0 && *height > 0.0) {
                    return Err(self.error_at("Cap", "expected radius > 0 and height > 0"));
                }
            }
        }
        Ok(())
    }

    /// Checks the sources: a centre inside the domain, radius and rate > 0, 0 ≤ start < stop.
    /// An error names the source's line (its n-th `center:` in the file).
    fn check_sources(&self) -> Result<(), SceneError> {
        let s = &self.scene;
        let grid = self.grid();
        for (n, src) in s.sources.iter().enumerate() {
            let at = |message: String| {
                let (line, column) = locate_nth(&self.text, "sources", "center", n)
                    .or_else(|| locate(&self.text, "sources"))
                    .unwrap_or((0, 0));
                SceneError {
                    file: self.file.clone(),
                    line,
                    column,
                    message: format!("source {}: {message}", n + 1),
                }
            };
            let (x, y) = src.center;
            let inside_y = !grid.is_2d() || (y >= grid.y_min && y <= grid.y_max);
            if !(x >= grid.x_min && x <= grid.x_max && inside_y) {
                return Err(at(format!(
                    "expected a center inside the domain X in [{}, {}]{}, found ({x}, {y})",
                    grid.x_min,
                    grid.x_max,
                    if grid.is_2d() {
                        format!(", Y in [{}, {}]", grid.y_min, grid.y_max)
                    } else {
                        String::new()
                    }
                )));
            }
            if !(src.radius > 0.0 && src.radius.is_finite()) {
                return Err(at(format!(
                    "expected a radius > 0 (m), found {}",
                    src.radius
                )));
            }
            if !(src.rate > 0.0 && src.rate.is_finite()) {
                return Err(at(format!(
                    "expected a rate > 0 (m³/s, m²/s in 1D), found {}",
                    src.rate
                )));
            }
            if !(src.start >= 0.0 && src.start.is_finite() && src.stop > src.start) {
                return Err(at(format!(
                    "expected 0 ≤ start < stop (s), found start {}, stop {}",
                    src.start, src.stop
                )));
            }
        }
        Ok(())
    }

    pub(super) fn formula(&self, source: &str, vars: &[&str]) -> Result<Expr, SceneError> {
        Expr::parse(source, vars).map_err(|e| {
            let (line, col) = locate(&self.text, source).unwrap_or((0, 0));
            SceneError {
                file: self.file.clone(),
                line,
                column: if line > 0 { col + e.column - 1 } else { 0 },
                message: format!("in formula \"{source}\": {}", e.message),
            }
        })
    }
}

/// The most steps a run may need at its initial time step (see
/// [`LoadedScene::check_runnable`]).
pub const MAX_STEPS: f64 = 1e9;

/// Memory available to a new process, bytes (Linux: `MemAvailable` of `/proc/meminfo`).
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

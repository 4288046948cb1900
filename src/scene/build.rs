//! A valid scene made into a [`Solver`]: the physics and numerics, the grid, the bed (a
//! plane, an offset, a Cartesian formula or raster converted along the normals, the bend,
//! the chute), the initial thickness (shapes, formulas, rasters, a free surface filled
//! down to the bed) and the sources.

use std::path::Path;

use super::locate::locate;
use super::raster::Raster;
use super::{Bed, Domain, LoadedScene, Mass, Measured, Model, SceneError, Source};
use crate::physics::reference_plane::ReferencePlane;
use crate::physics::topography::{self, Topography};
use crate::solver::{Grid, Numerics, Physics, Solver, State};

/// A Cartesian elevation z(x, y).
type Elevation = Box<dyn Fn(f64, f64) -> f64>;

impl LoadedScene {
    /// The physics of the scene: the one place a solver's [`Physics`] is made from a scene
    /// (by [`Self::build`], and by the visualiser when its panels change the scene).
    pub fn physics(&self) -> Physics {
        let s = &self.scene;
        let (theta, z0, curvature) = match s.model {
            Model::ReferencePlane { theta, z0 } => (theta, z0, true),
            Model::Topography { curvature } => (0.0, 0.0, curvature),
        };
        Physics {
            g: s.gravity,
            plane: ReferencePlane::new(theta.to_radians()).through(z0),
            friction: s.friction.law(),
            correction: s.correction,
            curvature,
            readings: s.readings,
        }
    }

    /// The numerical parameters of the scene: the one place a solver's [`Numerics`] are made
    /// from a scene, as [`Self::physics`].
    pub fn numerics(&self) -> Numerics {
        let s = &self.scene;
        Numerics {
            cfl: s.cfl,
            order: s.order,
            rest: s.rest(),
        }
    }

    /// The grid of the scene.
    pub fn grid(&self) -> Grid {
        match self.scene.domain {
            Domain::Line { x, cells } => Grid::line(x.0, x.1, cells),
            Domain::Plane { x, y, cells } => Grid::plane(x, y, cells.0, cells.1),
        }
    }

    /// Loads a raster named in the scene (path relative to the scene file).
    pub(super) fn raster(&self, path: &str) -> Result<Raster, SceneError> {
        let full = Path::new(&self.file)
            .parent()
            .unwrap_or(Path::new(""))
            .join(path);
        let (line, column) = locate(&self.text, path).unwrap_or((0, 0));
        Raster::load(&full).map_err(|e| SceneError {
            file: e.file.clone(),
            line: e.line,
            column: 0,
            message: format!(
                "{} (raster named at {}:{line}:{column})",
                e.message, self.file
            ),
        })
    }

    /// Checks that raster `r` has exactly the cells of `grid` (the general model uses raster
    /// cells as its own).
    fn same_cells(&self, r: &Raster, path: &str, grid: &Grid) -> Result<(), SceneError> {
        let ((xa, xb), (ya, yb)) = r.extent();
        let tol = 1e-6 * r.dx.min(r.dy);
        let ny = if grid.is_2d() { grid.ny } else { 1 };
        let fits = r.ncols == grid.nx
            && r.nrows == ny
            && (xa - grid.x_min).abs() <= tol
            && (xb - grid.x_max).abs() <= tol
            && (!grid.is_2d()
                || ((ya - grid.y_min).abs() <= tol && (yb - grid.y_max).abs() <= tol));
        if fits {
            return Ok(());
        }
        Err(self.error_at(
            path,
            format!(
                "the raster {} has {} × {} cells over x [{xa}, {xb}], y [{ya}, {yb}]; the domain \
                 has {} × {} cells over x [{}, {}], y [{}, {}]: the general model takes the \
                 raster's cells as its own, so they must be the same (use \
                 domain: Plane(x: ({xa}, {xb}), y: ({ya}, {yb}), cells: ({}, {})))",
                r.file,
                r.ncols,
                r.nrows,
                grid.nx,
                ny,
                grid.x_min,
                grid.x_max,
                grid.y_min,
                grid.y_max,
                r.ncols,
                r.nrows
            ),
        ))
    }

    /// The bed as a Cartesian elevation b(x, y), where the scene gives one (NaN outside a
    /// raster).
    fn cartesian_bed(&self) -> Result<Option<Elevation>, SceneError> {
        Ok(match &self.scene.bed {
            Bed::Plane | Bed::Offset(_) => None,
            Bed::Cartesian(f) => {
                let e = self.formula(f, &["x", "y"])?;
                Some(Box::new(move |x, y| e.eval(&[x, y])))
            }
            Bed::Raster(path) => {
                let r = self.raster(path)?;
                Some(Box::new(move |x, y| r.sample(x, y).unwrap_or(f64::NAN)))
            }
            Bed::RasterExtended(path) => {
                let r = self.raster(path)?;
                let ((xa, xb), (ya, yb)) = r.extent();
                Some(Box::new(move |x, y| {
                    r.sample(x.clamp(xa, xb), y.clamp(ya, yb))
                        .unwrap_or(f64::NAN)
                }))
            }
            Bed::Bend(b) => {
                let b = *b;
                Some(Box::new(move |x, _| b.elevation(x)))
            }
            Bed::Chute(c) => {
                let c = *c;
                Some(Box::new(move |x, y| c.elevation(x, y)))
            }
        })
    }

    /// B̃ per cell for RPθ.
    fn offset_bed(&self, grid: &Grid, plane: ReferencePlane) -> Result<Vec<f64>, SceneError> {
        let mut bed = vec![0.0; grid.cells()];
        if let Bed::Offset(f) = &self.scene.bed {
            let e = self.formula(f, &["X", "Y"])?;
            for j in 0..grid.ny {
                for i in 0..grid.nx {
                    bed[grid.idx(i, j)] = e.eval(&[grid.x(i), grid.y(j)]);
                }
            }
        } else if let Some(b) = self.cartesian_bed()? {
            for j in 0..grid.ny {
                let y = grid.y(j);
                for i in 0..grid.nx {
                    bed[grid.idx(i, j)] = plane
                        .offset_of_bed(grid.x(i), &|x| b(x, y))
                        .map_err(|g| self.error_at("bed", format!("bed at Y = {y}: {g}")))?;
                }
            }
        }
        Ok(bed)
    }

    /// The bed geometry of the general model.
    fn topography(&self, grid: &Grid) -> Result<Topography, SceneError> {
        let mut b = vec![0.0; grid.cells()];
        if let Bed::Raster(path) = &self.scene.bed {
            let r = self.raster(path)?;
            self.same_cells(&r, path, grid)?;
            for j in 0..grid.ny {
                for i in 0..grid.nx {
                    b[grid.idx(i, j)] = r.value(i, j).ok_or_else(|| {
                        self.error_at(
                            path,
                            format!(
                                "the bed raster {} has no data at column {}, {}",
                                r.file,
                                i + 1,
                                r.row_label(j)
                            ),
                        )
                    })?;
                }
            }
        } else {
            let f = self
                .cartesian_bed()?
                .expect("validated: the general model has a bed");
            for j in 0..grid.ny {
                for i in 0..grid.nx {
                    b[grid.idx(i, j)] = f(grid.x(i), grid.y(j));
                }
            }
        }
        if let Some(k) = b.iter().position(|v| !v.is_finite()) {
            return Err(self.error_at(
                "bed",
                format!(
                    "the bed is not finite at X = {}, Y = {}",
                    grid.x(k % grid.nx),
                    grid.y(k / grid.nx)
                ),
            ));
        }
        let dy = if grid.is_2d() { grid.dy } else { 1.0 };
        Ok(Topography::from_samples(grid.nx, grid.ny, grid.dx, dy, b))
    }

    /// The initial thickness H per cell: normal to the reference plane (`topo` = None) or to
    /// the bed.
    fn thickness(
        &self,
        grid: &Grid,
        plane: ReferencePlane,
        bed: &[f64],
        topo: Option<&Topography>,
    ) -> Result<Vec<f64>, SceneError> {
        let s = &self.scene;
        let n = grid.cells();
        let mut h = vec![0.0; n];
        let cells = || (0..grid.ny).flat_map(move |j| (0..grid.nx).map(move |i| (i, j)));
        match &s.mass {
            Mass::Paraboloid {
                center,
                amplitude,
                radius,
            } => {
                for (i, j) in cells() {
                    let cy = if grid.is_2d() { center.1 } else { 0.0 };
                    let d2 = (grid.x(i) - center.0).powi(2) + (grid.y(j) - cy).powi(2);
                    h[grid.idx(i, j)] = (amplitude * (radius * radius - d2)).max(0.0);
                }
            }
            Mass::Cap {
                center,
                radius,
                height,
            } => {
                // The footprint is measured along the plane, or along the bed at the centre
                // for the general model: d² = |ΔX|² + (∇B·ΔX)² (the bed's metric there).
                let grad = match topo {
                    None => (plane.tan, 0.0),
                    Some(t) => {
                        let i = ((center.0 - grid.x_min) / grid.dx).floor();
                        let j = ((center.1 - grid.y_min) / grid.dy).floor();
                        let k = grid.idx(
                            i.clamp(0.0, (grid.nx - 1) as f64) as usize,
                            j.clamp(0.0, (grid.ny - 1) as f64) as usize,
                        );
                        (t.sx[k] / t.c[k], t.sy[k] / t.c[k])
                    }
                };
                let rho = (radius * radius + height * height) / (2.0 * height);
                for (i, j) in cells() {
                    let cy = if grid.is_2d() { center.1 } else { 0.0 };
                    let (dx, dy) = (grid.x(i) - center.0, grid.y(j) - cy);
                    let d2 = dx * dx + dy * dy + (grad.0 * dx + grad.1 * dy).powi(2);
                    if d2 < radius * radius {
                        h[grid.idx(i, j)] = (rho * rho - d2).sqrt() - (rho - height);
                    }
                }
            }
            Mass::Thickness(f) => {
                let e = self.formula(f, &["X", "Y"])?;
                for (i, j) in cells() {
                    let v = e.eval(&[grid.x(i), grid.y(j)]);
                    if v < 0.0 {
                        return Err(self.error_at(
                            f,
                            format!("expected a thickness ≥ 0, found {v} at X = {}, Y = {} (wrap the formula in max(…, 0))", grid.x(i), grid.y(j)),
                        ));
                    }
                    h[grid.idx(i, j)] = v;
                }
            }
            Mass::Surface(f) => {
                let e = self.formula(f, &["x", "y"])?;
                let surface = |x: f64, y: f64| e.eval(&[x, y]);
                self.fill_from_surface(grid, plane, bed, topo, &surface, f, &mut h)?;
            }
            Mass::Raster { path, measured } => {
                let r = self.raster(path)?;
                if let (Some(_), Measured::Normal) = (topo, measured) {
                    self.same_cells(&r, path, grid)?;
                    for (i, j) in cells() {
                        h[grid.idx(i, j)] = r.value(i, j).unwrap_or(0.0);
                    }
                } else if let Measured::Normal = measured {
                    // RPθ: the thickness normal to the bed, taken as normal to the plane, at
                    // the foot of the plane's normal on the bed (exact where the bed is
                    // parallel to the plane; a geometric conversion through a free surface
                    // would lose the volume of steep-sided masses).
                    for (i, j) in cells() {
                        let k = grid.idx(i, j);
                        let (x, _) = plane.to_cartesian(grid.x(i), bed[k]);
                        h[k] = r.sample(x, grid.y(j)).unwrap_or(0.0);
                    }
                } else {
                    let b = self.cartesian_bed()?.map(Ok).unwrap_or_else(|| {
                        if matches!(s.bed, Bed::Plane) {
                            let t = plane.tan;
                            Ok(Box::new(move |x: f64, _: f64| x * t)
                                as Box<dyn Fn(f64, f64) -> f64>)
                        } else {
                            Err(self.error_at(
                                path,
                                "a thickness raster needs a Cartesian bed (not Offset)",
                            ))
                        }
                    })?;
                    // Outside the raster, or next to a no-data cell, there is no material.
                    let thick = |x: f64, y: f64| r.sample(x, y).unwrap_or(0.0);
                    let (dx, dy) = (r.dx, r.dy);
                    let surface = |x: f64, y: f64| {
                        let hv = match measured {
                            Measured::Vertical => thick(x, y),
                            Measured::Normal => {
                                // Normal → vertical with the bed's local slope
                                // (one-sided at the raster's edges).
                                let diff = |p: f64, m: f64, z: f64, d: f64| match (
                                    p.is_finite(),
                                    m.is_finite(),
                                ) {
                                    (true, true) => (p - m) / (2.0 * d),
                                    (true, false) => (p - z) / d,
                                    (false, true) => (z - m) / d,
                                    _ => 0.0,
                                };
                                let z = b(x, y);
                                let gx = diff(b(x + dx, y), b(x - dx, y), z, dx);
                                let gy = diff(b(x, y + dy), b(x, y - dy), z, dy);
                                thick(x, y) * (1.0 + gx * gx + gy * gy).sqrt()
                            }
                        };
                        b(x, y) + hv
                    };
                    self.fill_from_surface(grid, plane, bed, topo, &surface, path, &mut h)?;
                }
            }
        }
        if let Some(k) = h.iter().position(|v| !v.is_finite()) {
            return Err(self.error_at(
                "mass",
                format!("the initial thickness is not finite at cell {k}"),
            ));
        }
        Ok(h)
    }

    /// H from a Cartesian free surface η(x, y), by geometry along the normals.
    #[allow(clippy::too_many_arguments)]
    fn fill_from_surface(
        &self,
        grid: &Grid,
        plane: ReferencePlane,
        bed: &[f64],
        topo: Option<&Topography>,
        surface: &dyn Fn(f64, f64) -> f64,
        what: &str,
        h: &mut [f64],
    ) -> Result<(), SceneError> {
        for j in 0..grid.ny {
            let y = grid.y(j);
            for i in 0..grid.nx {
                let k = grid.idx(i, j);
                h[k] = match topo {
                    None => plane.normal_thickness(grid.x(i), bed[k], &|x| surface(x, y)),
                    Some(t) => topography::normal_thickness(t, k, (grid.x(i), y), surface),
                }
                .map_err(|g| self.error_at(what, format!("free surface at Y = {y}: {g}")))?;
            }
        }
        Ok(())
    }

    /// Builds the bed, the initial state and the solver.
    pub fn build(&self) -> Result<Solver, SceneError> {
        let s = &self.scene;
        let grid = self.grid();
        let physics = self.physics();
        let plane = physics.plane;
        let topo = match s.model {
            Model::ReferencePlane { .. } => None,
            Model::Topography { .. } => Some(self.topography(&grid)?),
        };
        let bed = match &topo {
            None => self.offset_bed(&grid, plane)?,
            Some(t) => t.b.clone(),
        };
        if let Some(k) = bed.iter().position(|b| !b.is_finite()) {
            return Err(self.error_at("bed", format!("the bed is not finite at cell {k}")));
        }
        let h = self.thickness(&grid, plane, &bed, topo.as_ref())?;
        if h.iter().all(|&v| v == 0.0) && s.sources.is_empty() {
            return Err(self.error_at(
                "mass",
                format!(
                    "the initial mass is entirely outside the domain (X in [{}, {}], Y in \
                     [{}, {}]): no cell has a thickness > 0",
                    grid.x_min, grid.x_max, grid.y_min, grid.y_max
                ),
            ));
        }
        let mut state = State::at_rest(h, grid.is_2d());
        let (u0, v0) = s.initial_velocity;
        for k in 0..grid.cells() {
            if state.h[k] > 0.0 {
                state.qx[k] = state.h[k] * u0;
                if grid.is_2d() {
                    state.qy[k] = state.h[k] * v0;
                }
            }
        }
        let numerics = self.numerics();
        let built = match topo {
            None => Solver::new(grid, s.boundaries, physics, numerics, bed, state),
            Some(t) => Solver::on_topography(grid, s.boundaries, physics, numerics, t, state),
        };
        let mut solver = built.map_err(|e| SceneError {
            file: self.file.clone(),
            line: 0,
            column: 0,
            message: e.to_string(),
        })?;
        solver.sources = s.sources.iter().map(Source::solver).collect();
        Ok(solver)
    }
}

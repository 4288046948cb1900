//! Scene files: a RON text in, a [`Solver`] out, in four jobs, one file each:
//!
//! - [`schema`]: what a scene says (the RON types, every field's unit and default);
//! - `locate`: errors, located in the file at the names of the RON;
//! - `validate`: the values that parse but make no sense, refused before any work;
//! - `build`: the bed, the thickness and the solver made from a valid scene.
//!
//! A scene names the model (a reference plane of slope θ, or the general-topography model),
//! the domain and its cells, the boundaries, the bed, the initial mass, the friction law, the
//! correction of Table 1, the CFL number, the order, the end time and the output times.
//! Angles are in degrees, lengths in metres, times in seconds. Unknown fields are errors.
//! Every error names the file, the line and column, and what was expected.
//!
//! Beds and masses are given either in model terms (B̃ or H as formulas in `X`, `Y`, or the
//! paper's analytic shapes) or in Cartesian terms (a bed b(x, y) — a formula, an ESRI raster
//! ([`raster`]) or an analytic shape ([`shapes`]) — and a free surface η(x, y) or a thickness
//! raster), converted by geometry along the normals ([`crate::physics::reference_plane`],
//! [`crate::physics::topography`]).

mod build;
pub mod crs;
pub mod esri;
pub mod expr;
pub mod geotiff;
mod locate;
pub mod overrides;
pub mod raster;
pub mod schema;
pub mod shapes;
mod validate;
pub mod wkt;

use std::path::Path;

use locate::describe_ron;

pub use locate::{SceneError, locate, locate_name};
pub use schema::*;
pub use validate::{MAX_STEPS, available_memory};

/// A scene together with the text it came from, for locating errors.
#[derive(Clone, Debug)]
pub struct LoadedScene {
    pub scene: Scene,
    pub file: String,
    pub text: String,
}

impl LoadedScene {
    /// The scene as it runs, written out as RON: every default filled in (the rest
    /// criterion named), the overrides already applied, raster paths made absolute so that
    /// the text runs from any folder (`repose run DIR/scene.ron` reruns a run from its
    /// folder alone). `t_end`, `formats` and `stop` are the run's (`--until`, `--format`,
    /// `--stop` replace the scene's), the output times past `t_end` dropped. Parsing it
    /// gives the same scene back, and the same run.
    pub fn resolved(
        &self,
        t_end: f64,
        formats: &[Format],
        stop: &[Stop],
    ) -> Result<String, String> {
        let mut s = self.scene.clone();
        s.rest_criterion = Some(s.rest());
        s.t_end = t_end;
        s.outputs.retain(|&t| t <= t_end);
        s.formats = formats.to_vec();
        s.stop = stop.to_vec();
        let base = Path::new(&self.file).parent().unwrap_or(Path::new(""));
        let absolute = |p: &mut String| {
            let full = base.join(&*p);
            *p = full.canonicalize().unwrap_or(full).display().to_string();
        };
        match &mut s.bed {
            Bed::Raster(p) | Bed::RasterExtended(p) => absolute(p),
            _ => {}
        }
        if let Mass::Raster { path, .. } = &mut s.mass {
            absolute(path);
        }
        let config = ron::ser::PrettyConfig::new()
            .struct_names(true)
            .extensions(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES);
        ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES)
            .to_string_pretty(&s, config)
            .map_err(|e| format!("the resolved scene cannot be written as RON: {e}"))
    }

    /// The CRS of the run's output grids (`scene::crs`): the scene's `crs`, else the bed
    /// raster's; for RPθ only where the grids are written on the bed raster's cells
    /// ([`Self::bed_frame`]), as its other grids are in the reference plane's coordinates.
    pub fn output_crs(&self) -> Result<Option<crs::Crs>, SceneError> {
        if !matches!(self.scene.model, Model::Topography { .. }) {
            return Ok(self.bed_frame()?.and_then(|f| f.raster.crs));
        }
        if let Some(c) = &self.scene.crs {
            return crs::Crs::parse(c)
                .map(Some)
                .map_err(|e| self.error_at("crs", e));
        }
        match &self.scene.bed {
            Bed::Raster(p) | Bed::RasterExtended(p) => Ok(self.raster(p)?.crs),
            _ => Ok(None),
        }
    }

    /// For a 2D RPθ scene on a bed raster: the raster and the reference plane, on whose
    /// cells the run's peak fields and deposit are written (`output::bed_frame`), so that
    /// they overlay the DEM. None otherwise (the general model's cells are the raster's
    /// already; a formula bed has no raster; a 1D run is one line of the plane).
    pub fn bed_frame(&self) -> Result<Option<crate::output::bed_frame::BedFrame>, SceneError> {
        let two_d = matches!(self.scene.domain, Domain::Plane { .. });
        match (&self.scene.model, &self.scene.bed) {
            (Model::ReferencePlane { .. }, Bed::Raster(p) | Bed::RasterExtended(p)) if two_d => {
                Ok(Some(crate::output::bed_frame::BedFrame {
                    raster: self.raster(p)?,
                    plane: self.physics().plane,
                }))
            }
            _ => Ok(None),
        }
    }

    /// Reads and parses a scene file.
    pub fn load(path: &Path) -> Result<LoadedScene, SceneError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| SceneError {
            file: file.clone(),
            line: 0,
            column: 0,
            message: format!("cannot read the scene: {e}"),
        })?;
        Self::parse(&text, &file)
    }

    /// Parses scene text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<LoadedScene, SceneError> {
        // `Bend(corner: …)` rather than `Bend(Bend(corner: …))` for struct-valued variants.
        let scene: Scene = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES)
            .from_str(text)
            .map_err(|e| SceneError {
                file: file.to_string(),
                line: e.span.start.line,
                column: e.span.start.col,
                message: describe_ron(&e.code),
            })?;
        let loaded = LoadedScene {
            scene,
            file: file.to_string(),
            text: text.to_string(),
        };
        loaded.validate()?;
        // As written in the file, output times lie in [0, t_end] (`--set t_end` and
        // `--until` may end a run earlier: the outputs after the end are then not written).
        let s = &loaded.scene;
        if let Some(&t) = s.outputs.iter().find(|&&t| t > s.t_end) {
            return Err(loaded.error_at(
                "outputs",
                format!(
                    "expected output times in [0, t_end] = [0, {}], found {t}",
                    s.t_end
                ),
            ));
        }
        Ok(loaded)
    }
}

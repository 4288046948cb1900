//! Scene files: the RON schema, its validation, and building a [`Solver`] from it.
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

pub mod crs;
pub mod esri;
pub mod expr;
pub mod geotiff;
pub mod overrides;
pub mod raster;
pub mod shapes;

use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::physics::correction::Correction;
use crate::physics::friction::{FrictionLaw, Pouliquen};
use crate::physics::readings::{JFactor, Jacobian, Readings};
use crate::physics::reference_plane::ReferencePlane;
use crate::physics::topography::{self, Topography};
use crate::solver::{Boundaries, Grid, Numerics, Order, Physics, RestCriterion, Solver, State};
use expr::Expr;
use raster::Raster;
use shapes::{Bend, Chute};

/// A scene as written in a `.ron` file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// A short title.
    pub name: String,
    /// What the scene shows, and any reading of the paper it relies on.
    #[serde(default)]
    pub description: String,
    pub model: Model,
    pub domain: Domain,
    #[serde(default)]
    pub boundaries: Boundaries,
    #[serde(default)]
    pub bed: Bed,
    pub mass: Mass,
    /// Initial velocity (U, V) of the wet cells, m/s (default at rest).
    #[serde(default)]
    pub initial_velocity: (f64, f64),
    pub friction: Friction,
    pub correction: Correction,
    /// CFL number in (0, 1].
    pub cfl: f64,
    /// 1 or 2.
    #[serde(default = "default_order")]
    pub order: u8,
    /// The discrete rest criterion beside a held face (`solver::RestCriterion`): `Centred`
    /// or `OneSided`. Default (None): `Centred` for RPθ, `OneSided` for the general model,
    /// which has no centred form (`Scene::rest`).
    #[serde(
        default,
        with = "plain_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub rest_criterion: Option<RestCriterion>,
    /// End time, s.
    pub t_end: f64,
    /// Times at which snapshots are written, s.
    #[serde(default)]
    pub outputs: Vec<f64>,
    /// Gravity, m/s².
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Thickness above which a cell counts as wet in the diagnostics, m.
    #[serde(default = "default_wet")]
    pub wet_threshold: f64,
    /// The coordinate reference system of the bed's x, y (`"EPSG:2056"`), for a bed given
    /// as a formula; a raster bed brings its own (`scene::crs`). Written with the general
    /// model's output grids (default none).
    #[serde(
        default,
        with = "plain_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub crs: Option<String>,
    /// Bulk density of the flowing material, kg/m³ (default 1500, dry glass beads or sand
    /// at rest); it enters only the peak pressure ρ|u|² of `peak-pressure.asc`, in kPa as
    /// AvaFrame's `ppr` (whose snow default is 200 kg/m³). The flow itself does not depend on it.
    #[serde(default = "default_density")]
    pub density: f64,
    /// The files written (default `[Csv]`): per-cell CSV snapshots, ParaView files, ESRI
    /// ASCII grids of the peak fields and the deposit. `final.csv` and `diagnostics.csv`
    /// are always written.
    #[serde(default = "default_formats")]
    pub formats: Vec<Format>,
    /// Ends the run before `t_end` when one of these holds (default none: the end time).
    #[serde(default)]
    pub stop: Vec<Stop>,
    /// The paper's open choices (`physics::readings`): `readings: (jacobian: Paper,
    /// speed_max: Uncorrected, j_factor: Abs)`, each optional (defaults `Divergence`,
    /// `Current`, `Positive`).
    #[serde(default)]
    pub readings: Readings,
    /// Material poured during the run (the sandbox's sources; default none).
    #[serde(default)]
    pub sources: Vec<Source>,
    /// A short text for a student, shown in the visualiser's panel: what to do and what to
    /// look for (lesson scenes, `scenes/lessons/`).
    #[serde(default)]
    pub lesson: String,
}

/// Material poured onto the bed during the run (`solver::source`): `rate` m³/s (m²/s in
/// 1D) spread over the cells within `radius` of `center` (model coordinates X, Y; Y is
/// ignored in 1D), from `start` to `stop` (s; default from 0 until the end).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    pub center: (f64, f64),
    pub radius: f64,
    pub rate: f64,
    #[serde(default)]
    pub start: f64,
    #[serde(default = "default_stop")]
    pub stop: f64,
}

fn default_stop() -> f64 {
    f64::INFINITY
}

impl Source {
    /// The solver's source.
    pub fn solver(&self) -> crate::solver::Source {
        crate::solver::Source {
            centre: self.center,
            radius: self.radius,
            rate: self.rate,
            start: self.start,
            stop: self.stop,
        }
    }
}

/// An output format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Format {
    /// `snapshot-T.csv` per output time (one row per cell).
    Csv,
    /// ParaView: `snapshot-T.vti` per output time, the initial and final states, and
    /// `run.pvd`; for the general model also `.vts` surfaces and `surface.pvd`.
    Vti,
    /// ESRI ASCII grids: `peak-thickness.asc`, `peak-speed.asc`, `peak-pressure.asc`,
    /// `deposit.asc` (`output::peaks`). Every run writes them now; the name is kept so that
    /// scenes and command lines that ask for it still read.
    Asc,
    /// The same grids as Float64 GeoTIFF (`.tif`).
    Tif,
}

/// An optional field written as its plain value (`rest_criterion: Centred`, not
/// `Some(Centred)`); absent, it is None (with `#[serde(default, with = "plain_option",
/// skip_serializing_if = "Option::is_none")]`).
mod plain_option {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn deserialize<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
        d: D,
    ) -> Result<Option<T>, D::Error> {
        T::deserialize(d).map(Some)
    }

    pub fn serialize<S: Serializer, T: Serialize>(v: &Option<T>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(t) => t.serialize(s),
            None => s.serialize_none(),
        }
    }
}

impl Scene {
    /// The rest criterion the run uses: the scene's, or its model's default (`Centred` for
    /// RPθ, `OneSided` for the general model).
    pub fn rest(&self) -> RestCriterion {
        self.rest_criterion.unwrap_or(match self.model {
            Model::ReferencePlane { .. } => RestCriterion::Centred,
            Model::Topography { .. } => RestCriterion::OneSided,
        })
    }

    /// Why this scene's rest criterion does not apply to its model, if it does not.
    pub fn rest_conflict(&self) -> Option<String> {
        match self.model {
            Model::Topography { .. } if self.rest() == RestCriterion::Centred => Some(
                "expected OneSided: the centred rest criterion is implemented for the RPθ \
                 scheme only (the general-topography model holds faces one-sidedly)"
                    .into(),
            ),
            _ => None,
        }
    }

    /// Why this scene's readings do not apply to its model, if they do not.
    pub fn readings_conflict(&self) -> Option<String> {
        let r = self.readings;
        match self.model {
            Model::ReferencePlane { .. } if r.jacobian != Jacobian::Divergence => Some(
                "jacobian: Paper applies to the general-topography model (RPθ's J = 1 − sinθ \
                 ∂X(B̃ + H) has one form)"
                    .into(),
            ),
            Model::Topography { .. } if r.j_factor == JFactor::WetSide => Some(
                "j_factor: WetSide is a reading of RPθ; the general-topography model offers \
                 Abs or Positive"
                    .into(),
            ),
            _ => None,
        }
    }
}

impl Format {
    /// Every format, as named on the command line.
    pub const ALL: [(Format, &'static str); 4] = [
        (Format::Csv, "csv"),
        (Format::Vti, "vti"),
        (Format::Asc, "asc"),
        (Format::Tif, "tif"),
    ];

    /// Parses a comma-separated list such as `csv,vti,asc`.
    pub fn parse_list(text: &str) -> Result<Vec<Format>, String> {
        let mut out = Vec::new();
        for word in text.split(',').map(str::trim) {
            let f = Format::ALL
                .iter()
                .find(|(_, n)| n.eq_ignore_ascii_case(word))
                .map(|&(f, _)| f)
                .ok_or_else(|| {
                    format!("--format: expected a list of csv, vti, asc, tif, found '{word}'")
                })?;
            if !out.contains(&f) {
                out.push(f);
            }
        }
        Ok(out)
    }
}

/// A criterion that ends a run before its end time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Stop {
    /// Every cell at rest (zero velocity) after a step.
    AtRest,
    /// The kinetic energy below this fraction of its peak, once it has had one.
    KineticEnergy(f64),
}

impl Stop {
    /// Parses `rest`, `ke=FRACTION` or a comma-separated list of them; `end` alone is no
    /// criterion (the end time only).
    pub fn parse_list(text: &str) -> Result<Vec<Stop>, String> {
        let mut out = Vec::new();
        for word in text.split(',').map(str::trim) {
            let stop = match word.split_once('=') {
                None if word.eq_ignore_ascii_case("end") => continue,
                None if word.eq_ignore_ascii_case("rest") => Stop::AtRest,
                Some((k, v)) if k.trim().eq_ignore_ascii_case("ke") => {
                    let f = v
                        .trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|f| *f > 0.0 && *f < 1.0);
                    Stop::KineticEnergy(f.ok_or_else(|| {
                        format!(
                            "--stop ke: expected a fraction in (0, 1), found '{}'",
                            v.trim()
                        )
                    })?)
                }
                _ => {
                    return Err(format!(
                        "--stop: expected end, rest or ke=FRACTION (comma-separated), found '{word}'"
                    ));
                }
            };
            out.push(stop);
        }
        Ok(out)
    }
}

fn default_formats() -> Vec<Format> {
    vec![Format::Csv]
}

fn default_order() -> u8 {
    1
}
fn default_gravity() -> f64 {
    9.81
}
fn default_wet() -> f64 {
    1e-6
}

fn default_density() -> f64 {
    1500.0
}

/// A Cartesian elevation z(x, y).
type Elevation = Box<dyn Fn(f64, f64) -> f64>;

/// The depth-averaged model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Model {
    /// RPθ: thickness normal to a reference plane z = z0 + X tanθ (θ in degrees, z0 in
    /// metres, default 0). θ < 0 is a plane that descends towards +X.
    ReferencePlane {
        theta: f64,
        #[serde(default)]
        z0: f64,
    },
    /// The general-topography model (eq. 32; CURV in 1D): thickness normal to the bed, over
    /// horizontal coordinates. `curvature: false` sets 𝓗 = 0 in the friction's bed pressure.
    Topography { curvature: bool },
}

/// The domain in model coordinates and its cells.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Domain {
    /// 1D: X in [x.0, x.1] with `cells` cells.
    Line { x: (f64, f64), cells: usize },
    /// 2D: (X, Y) in [x.0, x.1] × [y.0, y.1] with `cells` = (nx, ny).
    Plane {
        x: (f64, f64),
        y: (f64, f64),
        cells: (usize, usize),
    },
}

/// The bed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub enum Bed {
    /// The reference plane itself: B̃ = 0.
    #[default]
    Plane,
    /// B̃(X, Y), the signed distance from the reference plane, as a formula in `X`, `Y`.
    Offset(String),
    /// A Cartesian bed elevation b(x, y), converted to B̃ by geometry (for the general model
    /// it is the bed B itself).
    Cartesian(String),
    /// A bed elevation raster (ESRI ASCII grid), path relative to the scene file. For the
    /// general model its cells must be the domain's cells; RPθ samples it bilinearly.
    Raster(String),
    /// The same raster with its edge values continued outward (RPθ only: where the bed
    /// bends away from the plane, the plane's normals can meet the bed beyond the raster).
    RasterExtended(String),
    /// Two planes joined by a circular arc (Test 3).
    Bend(Bend),
    /// The Gray–Wieland–Hutter chute (Test 8), from its analytic description.
    Chute(Chute),
}

/// The initial mass.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Mass {
    /// H = max(amplitude · (radius² − (X − X0)² − (Y − Y0)²), 0) in model coordinates: the
    /// paper's parabolas (Tests 1, 3, 5): −5(X − 59)(X − 61) is amplitude 5, radius 1, centre 60.
    Paraboloid {
        center: (f64, f64),
        amplitude: f64,
        radius: f64,
    },
    /// A spherical cap resting on the plane: footprint radius `radius`, height `height`, both
    /// measured in the plane (along-slope distance X / cosθ), centre in model coordinates.
    Cap {
        center: (f64, f64),
        radius: f64,
        height: f64,
    },
    /// H(X, Y) normal to the reference plane, as a formula in `X`, `Y`.
    Thickness(String),
    /// A Cartesian free-surface elevation η(x, y) over the bed, converted by geometry.
    Surface(String),
    /// A thickness raster (ESRI ASCII grid), path relative to the scene file, measured
    /// vertically or normal to the bed; no-data cells hold no material.
    Raster { path: String, measured: Measured },
}

/// How a given thickness is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Measured {
    /// Along the vertical: the free surface is at b + h.
    Vertical,
    /// Along the normal to the bed.
    Normal,
}

/// The friction law, angles in degrees.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Friction {
    /// μ = tan δ0 (eq. 4).
    Coulomb { delta0: f64 },
    /// Pouliquen–Forterre (eq. 3); `L` in metres.
    Pouliquen {
        beta: f64,
        #[serde(rename = "L")]
        l: f64,
        gamma: f64,
        delta1: f64,
        delta2: f64,
        delta3: f64,
    },
}

impl Friction {
    /// The glass-bead parameters of the paper's section 1.
    pub fn glass_beads() -> Friction {
        Friction::Pouliquen {
            beta: 0.136,
            l: 0.65e-3,
            gamma: 1e-3,
            delta1: 21.0,
            delta2: 30.7,
            delta3: 22.2,
        }
    }

    /// The physics form, in radians.
    pub fn law(&self) -> FrictionLaw {
        match *self {
            Friction::Coulomb { delta0 } => FrictionLaw::Coulomb {
                delta0: delta0.to_radians(),
            },
            Friction::Pouliquen {
                beta,
                l,
                gamma,
                delta1,
                delta2,
                delta3,
            } => FrictionLaw::Pouliquen(Pouliquen {
                beta,
                l,
                gamma,
                delta1: delta1.to_radians(),
                delta2: delta2.to_radians(),
                delta3: delta3.to_radians(),
            }),
        }
    }
}

/// An error in a scene, located in its file.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    pub file: String,
    /// 1-based; 0 when the error is not tied to a place in the file.
    pub line: usize,
    pub column: usize,
    pub message: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(
                f,
                "{}:{}:{}: {}",
                self.file, self.line, self.column, self.message
            )
        } else {
            write!(f, "{}: {}", self.file, self.message)
        }
    }
}

impl std::error::Error for SceneError {}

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

    /// An error at the first place `needle` appears in the file: a name (a field such as
    /// `cells`, a variant such as `Paraboloid`) where it stands as a name of the RON, not in
    /// a string or a comment ([`locate_name`]: a lesson's prose that says "cells" is not the
    /// `cells` field); any other text (a path, a formula) where it first appears outside
    /// comments.
    pub fn error_at(&self, needle: &str, message: impl Into<String>) -> SceneError {
        let (line, column) = locate_name(&self.text, needle)
            .or_else(|| locate(&self.text, needle))
            .unwrap_or((0, 0));
        SceneError {
            file: self.file.clone(),
            line,
            column,
            message: message.into(),
        }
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
        if s.order != 1 && s.order != 2 {
            return Err(self.error_at("order", format!("expected order 1 or 2, found {}", s.order)));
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
            Friction::Pouliquen {
                beta,
                l,
                gamma,
                delta1,
                delta2,
                delta3,
            } => {
                angle(delta1, "delta1")?;
                angle(delta2, "delta2")?;
                angle(delta3, "delta3")?;
                if delta2 < delta1 {
                    return Err(self.error_at(
                        "delta2",
                        format!("expected δ2 ≥ δ1, found δ1 = {delta1}, δ2 = {delta2}"),
                    ));
                }
                for (v, name) in [(beta, "beta"), (l, "L"), (gamma, "gamma")] {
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

    fn formula(&self, source: &str, vars: &[&str]) -> Result<Expr, SceneError> {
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
            order: if s.order == 2 {
                Order::Second
            } else {
                Order::First
            },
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
    fn raster(&self, path: &str) -> Result<Raster, SceneError> {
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

/// 1-based (line, column) of the first occurrence of `needle` outside `//` comments.
pub fn locate(text: &str, needle: &str) -> Option<(usize, usize)> {
    for (n, line) in text.lines().enumerate() {
        let code = match line.find("//") {
            Some(c) if !line[..c].contains('"') => &line[..c],
            _ => line,
        };
        if let Some(c) = code.find(needle) {
            return Some((n + 1, line[..c].chars().count() + 1));
        }
    }
    None
}

/// 1-based (line, column) of the first place the name `name` (letters, digits, `_`) stands
/// as a name in RON text: a whole identifier outside string literals (`"…"` with escapes,
/// raw `r#"…"#`) and comments (`//…`, nested `/* … */`). None for a `name` that is not an
/// identifier, or that is not there.
pub fn locate_name(text: &str, name: &str) -> Option<(usize, usize)> {
    let is_ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    if name.is_empty() || !name.chars().all(is_ident) {
        return None;
    }
    let chars: Vec<char> = text.chars().collect();
    let (mut k, mut line, mut col) = (0, 1, 1);
    // Advances over one character, counting lines and columns.
    let step = |k: &mut usize, line: &mut usize, col: &mut usize| {
        if chars[*k] == '\n' {
            *line += 1;
            *col = 1;
        } else {
            *col += 1;
        }
        *k += 1;
    };
    while k < chars.len() {
        let c = chars[k];
        let next = chars.get(k + 1).copied();
        if c == '/' && next == Some('/') {
            while k < chars.len() && chars[k] != '\n' {
                step(&mut k, &mut line, &mut col);
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while k < chars.len() {
                if chars[k] == '/' && chars.get(k + 1) == Some(&'*') {
                    depth += 1;
                    step(&mut k, &mut line, &mut col);
                } else if chars[k] == '*' && chars.get(k + 1) == Some(&'/') {
                    depth -= 1;
                    step(&mut k, &mut line, &mut col);
                    if depth == 0 {
                        step(&mut k, &mut line, &mut col);
                        break;
                    }
                }
                step(&mut k, &mut line, &mut col);
            }
        } else if c == '"' || (c == 'r' && matches!(next, Some('"') | Some('#'))) {
            // A string: raw (r, hashes, quote … quote, hashes) or with escapes.
            let raw = c == 'r';
            let mut hashes = 0;
            if raw {
                step(&mut k, &mut line, &mut col);
                while k < chars.len() && chars[k] == '#' {
                    hashes += 1;
                    step(&mut k, &mut line, &mut col);
                }
                if chars.get(k) != Some(&'"') {
                    continue; // `r` or `r#` not opening a string: a name such as `r`
                }
            }
            step(&mut k, &mut line, &mut col);
            while k < chars.len() {
                if !raw && chars[k] == '\\' {
                    step(&mut k, &mut line, &mut col);
                } else if chars[k] == '"' && (0..hashes).all(|h| chars.get(k + 1 + h) == Some(&'#'))
                {
                    for _ in 0..=hashes {
                        step(&mut k, &mut line, &mut col);
                    }
                    break;
                }
                if k < chars.len() {
                    step(&mut k, &mut line, &mut col);
                }
            }
        } else if is_ident(c) {
            let (l0, c0, start) = (line, col, k);
            while k < chars.len() && is_ident(chars[k]) {
                step(&mut k, &mut line, &mut col);
            }
            if chars[start..k].iter().copied().eq(name.chars()) {
                return Some((l0, c0));
            }
        } else {
            step(&mut k, &mut line, &mut col);
        }
    }
    None
}

/// 1-based (line, column) of the `n`-th (0-based) occurrence of `needle` outside `//`
/// comments, from the line of the first `after` on.
fn locate_nth(text: &str, after: &str, needle: &str, n: usize) -> Option<(usize, usize)> {
    let (first, _) = locate(text, after)?;
    let mut seen = 0;
    for (l, line) in text.lines().enumerate().skip(first - 1) {
        let code = match line.find("//") {
            Some(c) if !line[..c].contains('"') => &line[..c],
            _ => line,
        };
        for (c, _) in code.match_indices(needle) {
            if seen == n {
                return Some((l + 1, line[..c].chars().count() + 1));
            }
            seen += 1;
        }
    }
    None
}

fn describe_ron(e: &ron::Error) -> String {
    let s = e.to_string();
    match e {
        ron::Error::NoSuchStructField { .. } | ron::Error::NoSuchEnumVariant { .. } => {
            format!("{s} (unknown names are errors)")
        }
        _ => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A name is found where it stands as a name of the RON: not in a lesson's prose, a
    /// raw string, a formula or a comment, nor as part of a longer name.
    #[test]
    fn names_are_located_outside_strings_and_comments() {
        let text = "Scene(\n  lesson: \"Choose the cells (on reset)\\\" cells\",\n  \
                    // cells in a comment\n  /* cells /* nested */ cells */ more_cells: 1,\n  \
                    note: r#\"raw \"cells\" text\"#,\n  domain: Line(x: (0, 1), cells: 2),\n)";
        assert_eq!(locate_name(text, "cells"), Some((6, 27)), "{text}");
        assert_eq!(locate_name(text, "Line"), Some((6, 11)));
        assert_eq!(locate_name(text, "more_cells"), Some((4, 34)));
        assert_eq!(locate_name(text, "x"), Some((6, 16)));
        assert_eq!(locate_name(text, "absent"), None);
        assert_eq!(locate_name(text, "../a.asc"), None, "not a name");
        // The plain search still finds text inside strings (paths, formulas).
        assert_eq!(locate(text, "(on reset)").map(|p| p.0), Some(2));
    }
}

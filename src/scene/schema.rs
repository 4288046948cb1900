//! What a scene says: the RON types of a scene file, each field with its unit and its
//! default (stated on the field, and given by `#[serde(default …)]` beside it). Nothing here
//! checks values (`validate`) or builds anything (`build`).

use serde::{Deserialize, Serialize};

use super::shapes::{Bend, Chute};
use crate::physics::correction::Correction;
use crate::physics::friction::{FrictionLaw, Pouliquen};
use crate::physics::readings::{JFactor, Jacobian, Readings};
use crate::solver::{Boundaries, Order, RestCriterion};

/// A scene as written in a `.ron` file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// A short title.
    pub name: String,
    /// What the scene shows, and any reading of the paper it relies on (default empty).
    #[serde(default)]
    pub description: String,
    /// RPθ or the general-topography model (required).
    pub model: Model,
    /// The domain in model coordinates and its cells (required).
    pub domain: Domain,
    /// The four sides, `x_min`, `x_max`, `y_min`, `y_max`, each optional (default
    /// `Open`, zero-gradient outflow, on every side).
    #[serde(default)]
    pub boundaries: Boundaries,
    /// The bed (default `Plane`: the reference plane itself, B̃ = 0).
    #[serde(default)]
    pub bed: Bed,
    /// The initial mass (required).
    pub mass: Mass,
    /// Initial velocity (U, V) of the wet cells, m/s (default at rest).
    #[serde(default)]
    pub initial_velocity: (f64, f64),
    /// Coulomb or Pouliquen–Forterre (required).
    pub friction: Friction,
    /// The correction of Table 1, `NC`, `J`, `J_B`, `Velocity`, `Velocity*`, … (required).
    pub correction: Correction,
    /// CFL number in (0, 1] (required).
    pub cfl: f64,
    /// The scheme's spatial order, `1` or `2` (default 1).
    #[serde(default = "default_order")]
    pub order: Order,
    /// The discrete rest criterion beside a held face (`solver::RestCriterion`): `Centred`
    /// or `OneSided`. Default (None): `Centred` for RPθ, `OneSided` for the general model,
    /// which has no centred form (`Scene::rest`).
    #[serde(
        default,
        with = "plain_option",
        skip_serializing_if = "Option::is_none"
    )]
    pub rest_criterion: Option<RestCriterion>,
    /// End time, s (required).
    pub t_end: f64,
    /// Times at which snapshots are written, s, increasing, in (0, t_end] (default none).
    #[serde(default)]
    pub outputs: Vec<f64>,
    /// Gravity, m/s² (default 9.81).
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Thickness above which a cell counts as wet in the diagnostics, m (default 1e-6).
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
    /// look for (lesson scenes, `scenes/lessons/`; default empty).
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

fn default_order() -> Order {
    Order::First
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
    /// Pouliquen–Forterre (eq. 3): `Pouliquen(beta: …, L: …, gamma: …, delta1: …, …)`.
    Pouliquen(PouliquenParameters),
}

/// The parameters of Pouliquen–Forterre's law (eq. 3) as a scene writes them, angles in
/// degrees (all required).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PouliquenParameters {
    pub beta: f64,
    /// L, metres.
    #[serde(rename = "L")]
    pub l: f64,
    pub gamma: f64,
    pub delta1: f64,
    pub delta2: f64,
    pub delta3: f64,
}

impl Friction {
    /// The glass-bead parameters of the paper's section 1.
    pub fn glass_beads() -> Friction {
        Friction::Pouliquen(PouliquenParameters {
            beta: 0.136,
            l: 0.65e-3,
            gamma: 1e-3,
            delta1: 21.0,
            delta2: 30.7,
            delta3: 22.2,
        })
    }

    /// The physics form, in radians.
    pub fn law(&self) -> FrictionLaw {
        match *self {
            Friction::Coulomb { delta0 } => FrictionLaw::Coulomb {
                delta0: delta0.to_radians(),
            },
            Friction::Pouliquen(p) => FrictionLaw::Pouliquen(Pouliquen {
                beta: p.beta,
                l: p.l,
                gamma: p.gamma,
                delta1: p.delta1.to_radians(),
                delta2: p.delta2.to_radians(),
                delta3: p.delta3.to_radians(),
            }),
        }
    }
}

//! `--set KEY=VALUE` overrides of a scene, applied in the order given.
//!
//! | key | value |
//! |-----|-------|
//! | `friction` | `coulomb` or `pouliquen` (switching to Pouliquen starts from the glass-bead values of section 1; switching to Coulomb takes δ0 = δ1) |
//! | `delta0` | Coulomb angle, degrees |
//! | `delta1`, `delta2`, `delta3` | Pouliquen angles, degrees |
//! | `beta`, `L`, `gamma` | Pouliquen parameters (L in metres) |
//! | `correction` | `NC`, `J`, `J_B`, `Velocity`, `Velocity*`, `Slope`, `Slope*`, `Mixed`, `Mixed*` |
//! | `cells` | `N` (1D) or `NxM` (2D) |
//! | `cfl` | CFL number in (0, 1] |
//! | `t_end` | end time, s |
//! | `order` | 1 or 2 |
//! | `theta` | slope of the reference plane, degrees (RPθ scenes) |
//! | `z0` | elevation of the reference plane at X = 0, m (RPθ scenes): z = z0 + X tanθ |
//! | `curvature` | `true` or `false`: 𝓗 in the friction's bed pressure (general-topography scenes) |
//! | `jacobian` | `divergence` (default) or `paper`: J of the general-topography model (`physics::readings`) |
//! | `speed_max` | `current` (default), `uncorrected` or `uncorrected-peak`: \|U\|max of Table 1 |
//! | `j_factor` | `positive` (default), `abs` or `wetside` (RPθ): how J enters C |
//! | `rest_criterion` | `centred` (RPθ's default) or `onesided` (the general model's only one): the discrete rest criterion beside a held face (`solver::RestCriterion`) |
//! | `gravity`, `wet_threshold` | m/s², m |
//! | `density` | kg/m³: the peak pressure ρ\|u\|² in kPa (`peak-pressure.asc`) |
//! | `output_every` | DT: output times DT, 2 DT, … before the scene's end time, instead of its `outputs` (set `t_end` first) |

use super::{Domain, Friction, Model, Scene};
use crate::physics::correction::Correction;
use crate::physics::readings::{self, JFactor, Jacobian, SpeedMax};
use crate::solver::{Order, RestCriterion};

/// The keys `--set` understands.
pub const KEYS: &[&str] = &[
    "friction",
    "delta0",
    "delta1",
    "delta2",
    "delta3",
    "beta",
    "L",
    "gamma",
    "correction",
    "cells",
    "cfl",
    "t_end",
    "order",
    "theta",
    "z0",
    "curvature",
    "jacobian",
    "speed_max",
    "j_factor",
    "rest_criterion",
    "gravity",
    "wet_threshold",
    "density",
    "output_every",
];

/// Most output times `output_every` may ask for.
pub const MAX_OUTPUTS: usize = 10_000;

/// Applies one `KEY=VALUE` to `scene`.
pub fn apply(scene: &mut Scene, assignment: &str) -> Result<(), String> {
    let Some((key, value)) = assignment.split_once('=') else {
        return Err(format!("expected KEY=VALUE, found '{assignment}'"));
    };
    let (key, value) = (key.trim(), value.trim());
    let num = || {
        value
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("--set {key}: expected a number, found '{value}'"))
    };
    match key {
        "friction" => {
            scene.friction = match (value.to_ascii_lowercase().as_str(), &scene.friction) {
                ("coulomb", Friction::Coulomb { delta0 }) => Friction::Coulomb { delta0: *delta0 },
                ("coulomb", Friction::Pouliquen(p)) => Friction::Coulomb { delta0: p.delta1 },
                ("pouliquen", Friction::Pouliquen(_)) => scene.friction.clone(),
                ("pouliquen", Friction::Coulomb { .. }) => Friction::glass_beads(),
                _ => {
                    return Err(format!(
                        "--set friction: expected 'coulomb' or 'pouliquen', found '{value}'"
                    ));
                }
            }
        }
        "delta0" => match &mut scene.friction {
            Friction::Coulomb { delta0 } => *delta0 = num()?,
            _ => {
                return Err(
                    "--set delta0 applies to Coulomb friction: set friction=coulomb first".into(),
                );
            }
        },
        "delta1" | "delta2" | "delta3" | "beta" | "L" | "gamma" => {
            let v = num()?;
            match &mut scene.friction {
                Friction::Pouliquen(p) => {
                    *match key {
                        "delta1" => &mut p.delta1,
                        "delta2" => &mut p.delta2,
                        "delta3" => &mut p.delta3,
                        "beta" => &mut p.beta,
                        "L" => &mut p.l,
                        _ => &mut p.gamma,
                    } = v
                }
                _ => {
                    return Err(format!(
                        "--set {key} applies to Pouliquen friction: set friction=pouliquen first"
                    ));
                }
            }
        }
        "correction" => {
            scene.correction = Correction::parse(value).ok_or_else(|| {
                let names: Vec<_> = Correction::ALL.iter().map(|c| c.label()).collect();
                format!(
                    "--set correction: expected one of {}, found '{value}'",
                    names.join(", ")
                )
            })?
        }
        "cells" => match &mut scene.domain {
            Domain::Line { cells, .. } => {
                *cells = value.parse().map_err(|_| {
                    format!("--set cells: expected a number of cells, found '{value}'")
                })?
            }
            Domain::Plane { cells, .. } => {
                let parsed = value
                    .split_once(['x', 'X', '×'])
                    .and_then(|(a, b)| Some((a.trim().parse().ok()?, b.trim().parse().ok()?)));
                *cells = parsed.ok_or_else(|| {
                    format!("--set cells: expected NxM for a 2D scene, found '{value}'")
                })?
            }
        },
        "cfl" => scene.cfl = num()?,
        "t_end" => scene.t_end = num()?,
        "order" => {
            scene.order = value
                .parse::<i64>()
                .ok()
                .and_then(|n| Order::try_from(n).ok())
                .ok_or_else(|| format!("--set order: expected 1 or 2, found '{value}'"))?
        }
        "theta" => match scene.model {
            Model::ReferencePlane { z0, .. } => {
                scene.model = Model::ReferencePlane { theta: num()?, z0 }
            }
            Model::Topography { .. } => {
                return Err("--set theta applies to reference-plane scenes; this scene uses the general-topography model".into());
            }
        },
        "z0" => match scene.model {
            Model::ReferencePlane { theta, .. } => {
                scene.model = Model::ReferencePlane { theta, z0: num()? }
            }
            Model::Topography { .. } => {
                return Err("--set z0 applies to reference-plane scenes; this scene uses the general-topography model".into());
            }
        },
        "curvature" => match &mut scene.model {
            Model::Topography { curvature } => {
                *curvature = value.parse().map_err(|_| {
                    format!("--set curvature: expected true or false, found '{value}'")
                })?
            }
            Model::ReferencePlane { .. } => {
                return Err("--set curvature applies to general-topography scenes (RPθ has no curvature terms)".into());
            }
        },
        "rest_criterion" => {
            let r = readings::parse(&RestCriterion::ALL, key, value)?;
            let before = scene.rest_criterion.replace(r);
            if let Some(e) = scene.rest_conflict() {
                scene.rest_criterion = before;
                return Err(format!("--set {key}: {e}"));
            }
        }
        "jacobian" | "speed_max" | "j_factor" => {
            // Checked on a copy, so that a refused value leaves the scene as it was.
            let mut r = scene.readings;
            match key {
                "jacobian" => r.jacobian = readings::parse(&Jacobian::ALL, key, value)?,
                "speed_max" => r.speed_max = readings::parse(&SpeedMax::ALL, key, value)?,
                _ => r.j_factor = readings::parse(&JFactor::ALL, key, value)?,
            }
            let before = std::mem::replace(&mut scene.readings, r);
            if let Some(e) = scene.readings_conflict() {
                scene.readings = before;
                return Err(format!("--set {key}: {e}"));
            }
        }
        "gravity" => scene.gravity = num()?,
        "wet_threshold" => scene.wet_threshold = num()?,
        "density" => scene.density = num()?,
        "output_every" => {
            let dt = num()?;
            if dt <= 0.0 || scene.t_end / dt > MAX_OUTPUTS as f64 {
                return Err(format!(
                    "--set output_every: expected an interval > 0 giving at most {MAX_OUTPUTS} outputs before t_end = {}, found '{value}'",
                    scene.t_end
                ));
            }
            scene.outputs = (1..)
                .map(|k| k as f64 * dt)
                .take_while(|&t| t < scene.t_end * (1.0 - 1e-12))
                .collect();
        }
        _ => {
            return Err(format!(
                "--set: unknown key '{key}'; known keys: {}",
                KEYS.join(", ")
            ));
        }
    }
    Ok(())
}

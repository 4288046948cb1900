//! The teaching sandbox's plain state and geometry ([`Sandbox`]): the tool in hand (pour,
//! raise or lower the bed, remove material, protractor), its radius, rate and strength, the
//! protractor's points, the undo of the last stroke; and two functions of a solver, with no
//! Bevy in them: [`pick`] (where a ray from the camera meets the free surface or the bed)
//! and [`protractor`] (the Cartesian slope angle between two points of the free surface,
//! beside δ0 and the threshold map's verdict). The [`Simulation`](super::sim::Simulation)
//! holds one and carries out the edits; the tools plugin ([`super::tools`]) feeds it the
//! mouse.

use crate::solver::diagnostics::{ThresholdClass, threshold_class};
use crate::solver::{Solver, State};

/// The tool in hand. `Orbit`: the mouse moves the camera (no tool).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tool {
    #[default]
    Orbit,
    Pour,
    Raise,
    Lower,
    Remove,
    Protractor,
}

impl Tool {
    pub const ALL: [Tool; 6] = [
        Tool::Orbit,
        Tool::Pour,
        Tool::Raise,
        Tool::Lower,
        Tool::Remove,
        Tool::Protractor,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Tool::Orbit => "Orbit",
            Tool::Pour => "Pour",
            Tool::Raise => "Raise bed",
            Tool::Lower => "Lower bed",
            Tool::Remove => "Remove",
            Tool::Protractor => "Protractor",
        }
    }

    /// Whether the tool edits the bed or the material (a stroke, which undo reverts).
    pub fn is_brush(self) -> bool {
        matches!(self, Tool::Raise | Tool::Lower | Tool::Remove)
    }
}

/// The bed and the material of one run before a stroke.
#[derive(Clone, Debug)]
pub struct Before {
    pub bed: Vec<f64>,
    pub state: State,
    pub removed: f64,
}

/// What the sandbox's tools hold.
#[derive(Clone, Debug, Default)]
pub struct Sandbox {
    pub tool: Tool,
    /// Pour: m³/s (m²/s in 1D) and the radius of the disc, m.
    pub pour_rate: f64,
    pub pour_radius: f64,
    /// Brushes: radius (m) and strength (m of bed, or of material, per second at the centre).
    pub brush_radius: f64,
    pub brush_strength: f64,
    /// Whether a live pour is running (the mouse held down with the Pour tool).
    pub pouring: bool,
    /// The protractor's points (X, Y), at most two.
    pub points: Vec<(f64, f64)>,
    /// Per run, the state before the last stroke.
    pub undo: Option<Vec<Before>>,
    /// Volume removed with the Remove brush, per run.
    pub removed: Vec<f64>,
}

impl Sandbox {
    /// Sizes for a domain: radii a few percent of its length (at least 1.5 cells), a pour
    /// that raises its disc by half its radius a second, a brush that moves the bed by a
    /// fifth of its radius a second.
    pub fn for_solver(s: &Solver) -> Sandbox {
        let g = &s.grid;
        let len = g.x_max - g.x_min;
        let cell = if g.is_2d() { g.dx.max(g.dy) } else { g.dx };
        let pour_radius = (0.03 * len).max(1.5 * cell);
        let area = if g.is_2d() {
            std::f64::consts::PI * pour_radius * pour_radius
        } else {
            2.0 * pour_radius
        };
        let brush_radius = (0.06 * len).max(2.0 * cell);
        Sandbox {
            pour_rate: area * 0.5 * pour_radius,
            pour_radius,
            brush_radius,
            brush_strength: 0.2 * brush_radius,
            ..Default::default()
        }
    }
}

/// Where the ray `origin + t dir` (world coordinates: x, z up, y, as the meshes) first
/// meets the free surface (or the bed, where dry) of `s`: the model coordinates (X, Y) of
/// the cell it meets, or `None` if it misses the domain. Marches in steps of half a cell
/// (the cell under a point is found from its x, which is X to within the layer's H sinθ).
pub fn pick(s: &Solver, origin: [f64; 3], dir: [f64; 3]) -> Option<(f64, f64)> {
    let g = &s.grid;
    let len = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
    if len.is_nan() || len <= 0.0 {
        return None;
    }
    let d = [dir[0] / len, dir[1] / len, dir[2] / len];
    let step = 0.5 * if g.is_2d() { g.dx.min(g.dy) } else { g.dx };
    let half_y = if g.is_2d() {
        None
    } else {
        Some(0.02 * (g.x_max - g.x_min))
    };
    let reach = 4.0
        * ((origin[0] - 0.5 * (g.x_min + g.x_max)).abs()
            + (origin[2] - 0.5 * (g.y_min + g.y_max)).abs()
            + origin[1].abs()
            + (g.x_max - g.x_min)
            + (g.y_max - g.y_min));
    let n = ((reach / step) as usize).min(2_000_000);
    let mut above = None;
    for m in 0..n {
        let t = m as f64 * step;
        let p = [
            origin[0] + t * d[0],
            origin[1] + t * d[1],
            origin[2] + t * d[2],
        ];
        let fi = (p[0] - g.x_min) / g.dx;
        let inside_y = match half_y {
            Some(h) => p[2].abs() <= h,
            None => p[2] >= g.y_min && p[2] <= g.y_max,
        };
        if !(fi >= 0.0 && fi < g.nx as f64 && inside_y) {
            above = None;
            continue;
        }
        let i = fi as usize;
        let j = if g.is_2d() {
            (((p[2] - g.y_min) / g.dy) as usize).min(g.ny - 1)
        } else {
            0
        };
        let k = g.idx(i, j);
        let (_, z, _) = s.point(i, j, s.state.h[k]);
        let over = p[1] > z;
        if above == Some(true) && !over {
            return Some((g.x(i), if g.is_2d() { g.y(j) } else { 0.0 }));
        }
        above = Some(over);
    }
    None
}

/// What the protractor reads between two points of the free surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// The Cartesian slope angle of the chord between the two surface points, degrees:
    /// atan(|Δz| / horizontal distance).
    pub angle: f64,
    /// δ0 (Coulomb), or the static angle of Pouliquen's μ_start at the points' mean H, degrees.
    pub delta0: f64,
    /// The threshold map's classes of the two cells (`None` where dry).
    pub classes: [Option<ThresholdClass>; 2],
    /// The two surface points, Cartesian (x, z, y).
    pub points: [(f64, f64, f64); 2],
}

impl Reading {
    /// The verdict in words: the chord against δ0.
    pub fn verdict(&self) -> &'static str {
        if self.angle <= self.delta0 {
            "below the repose angle: should rest"
        } else {
            "steeper than the repose angle: should move"
        }
    }
}

/// The protractor between the cells under model points `a` and `b` (X, Y) of `s`.
pub fn protractor(s: &Solver, a: (f64, f64), b: (f64, f64), wet: f64) -> Option<Reading> {
    let g = &s.grid;
    let (ia, ja) = g.cell_at(a.0, a.1)?;
    let (ib, jb) = g.cell_at(b.0, b.1)?;
    let pa = s.point(ia, ja, s.state.h[g.idx(ia, ja)]);
    let pb = s.point(ib, jb, s.state.h[g.idx(ib, jb)]);
    let run = ((pb.0 - pa.0).powi(2) + (pb.2 - pa.2).powi(2)).sqrt();
    if run.is_nan() || run <= 0.0 {
        return None;
    }
    let angle = ((pb.1 - pa.1).abs() / run).atan().to_degrees();
    let hm = 0.5 * (s.state.h[g.idx(ia, ja)] + s.state.h[g.idx(ib, jb)]);
    let delta0 = s.physics.friction.mu_start(hm).atan().to_degrees();
    Some(Reading {
        angle,
        delta0,
        classes: [
            threshold_class(s, ia, ja, wet),
            threshold_class(s, ib, jb, wet),
        ],
        points: [pa, pb],
    })
}

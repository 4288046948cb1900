//! Whole-domain diagnostics of a state: mass (volume), kinetic energy, maximum speed, wet
//! extent along X and the number of cells that moved in the last step.

use super::Solver;

/// Diagnostics at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics {
    pub t: f64,
    /// Volume of material ∑ H ΔX̂ ΔY (∑ H/c ΔX ΔY for the general model; per unit width in
    /// 1D).
    pub mass: f64,
    pub max_speed: f64,
    /// ∑ ½ volume · speed² (per unit density; speed as `Solver::speed`).
    pub kinetic_energy: f64,
    /// Smallest and largest X of a cell centre with H above the wet threshold (NaN if none).
    pub x_min_wet: f64,
    pub x_max_wet: f64,
    pub moving_cells: usize,
}

impl Diagnostics {
    /// Diagnostics of `s`, counting cells with H > `wet_threshold` as wet.
    pub fn of(s: &Solver, wet_threshold: f64) -> Self {
        let g = &s.grid;
        let (mut ke, mut vmax) = (0.0, 0.0f64);
        let (mut xmin, mut xmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.idx(i, j);
                let sp = s.speed(k);
                ke += 0.5 * s.volume(k) * sp * sp;
                vmax = vmax.max(sp);
                if s.state.h[k] > wet_threshold {
                    let x = g.x(i);
                    xmin = xmin.min(x);
                    xmax = xmax.max(x);
                }
            }
        }
        if xmin > xmax {
            xmin = f64::NAN;
            xmax = f64::NAN;
        }
        Diagnostics {
            t: s.time(),
            mass: s.mass(),
            max_speed: vmax,
            kinetic_energy: ke,
            x_min_wet: xmin,
            x_max_wet: xmax,
            moving_cells: s.moving.iter().map(|&m| m as usize).sum(),
        }
    }

    /// The CSV header of `diagnostics.csv`.
    pub const CSV_HEADER: &'static str =
        "t,mass,max_speed,kinetic_energy,x_min_wet,x_max_wet,moving_cells";

    /// One CSV row.
    pub fn csv_row(&self) -> String {
        format!(
            "{},{:.17e},{:.10e},{:.10e},{},{},{}",
            self.t,
            self.mass,
            self.max_speed,
            self.kinetic_energy,
            self.x_min_wet,
            self.x_max_wet,
            self.moving_cells
        )
    }
}

/// How a wet cell stands with respect to the threshold of motion: the Cartesian slope of the
/// free surface, |S| / |J| with S = (∂Xη, ∂Yη / cosθ) (eqs. 12, 41, centred differences),
/// against the static friction μ_start(H), and whether the cell moved in the last step.
/// The last two are the pathological situations of the paper's Fig. 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ThresholdClass {
    ShouldRestAndRests,
    ShouldMoveAndMoves,
    ShouldRestButMoves,
    ShouldMoveButRests,
}

impl ThresholdClass {
    /// Every class, in legend order.
    pub const ALL: [ThresholdClass; 4] = [
        ThresholdClass::ShouldRestAndRests,
        ThresholdClass::ShouldMoveAndMoves,
        ThresholdClass::ShouldRestButMoves,
        ThresholdClass::ShouldMoveButRests,
    ];

    /// A short description for legends.
    pub fn label(self) -> &'static str {
        match self {
            ThresholdClass::ShouldRestAndRests => "should rest, rests",
            ThresholdClass::ShouldMoveAndMoves => "should move, moves",
            ThresholdClass::ShouldRestButMoves => "should rest but moves",
            ThresholdClass::ShouldMoveButRests => "should move but rests",
        }
    }
}

/// The Cartesian free-surface slope |∂x η| at cell (i, j) (centred differences, the 2D
/// measure of eq. 41 divided by |J|).
pub fn cartesian_slope(s: &Solver, i: usize, j: usize) -> f64 {
    if let Some(t) = &s.topography {
        return general_slope(s, t, i, j);
    }
    let g = &s.grid;
    let p = s.physics.plane;
    let zeta = |i: usize, j: usize| s.state.h[g.idx(i, j)] + s.bed[g.idx(i, j)];
    let (il, ir) = (i.saturating_sub(1), (i + 1).min(g.nx - 1));
    let dzx = (zeta(ir, j) - zeta(il, j)) / ((ir - il).max(1) as f64 * g.dx);
    let dzy = if g.is_2d() {
        let (jl, jr) = (j.saturating_sub(1), (j + 1).min(g.ny - 1));
        (zeta(i, jr) - zeta(i, jl)) / ((jr - jl).max(1) as f64 * g.dy)
    } else {
        0.0
    };
    let jac = 1.0 - p.sin * dzx;
    (p.tan + p.cos * dzx).hypot(dzy) / jac.abs()
}

/// The same for the general model: √(Gᵗ(𝓘 − ssᵗ)G) / (c |J|), G = ∇(cH + B),
/// J = 1 − ∇·(sH) (eq. 41; in 1D exactly the Cartesian slope of the free surface).
fn general_slope(
    s: &Solver,
    t: &crate::physics::topography::Topography,
    i: usize,
    j: usize,
) -> f64 {
    let g = &s.grid;
    let h = &s.state.h;
    let eta = |k: usize| t.c[k] * h[k] + t.b[k];
    let k = g.idx(i, j);
    let (il, ir) = (i.saturating_sub(1), (i + 1).min(g.nx - 1));
    let dx = (ir - il).max(1) as f64 * g.dx;
    let (kl, kr) = (g.idx(il, j), g.idx(ir, j));
    let gx = (eta(kr) - eta(kl)) / dx;
    let mut jac = 1.0 - (t.sx[kr] * h[kr] - t.sx[kl] * h[kl]) / dx;
    let mut gy = 0.0;
    if g.is_2d() {
        let (jl, jr) = (j.saturating_sub(1), (j + 1).min(g.ny - 1));
        let dy = (jr - jl).max(1) as f64 * g.dy;
        let (kl, kr) = (g.idx(i, jl), g.idx(i, jr));
        gy = (eta(kr) - eta(kl)) / dy;
        jac -= (t.sy[kr] * h[kr] - t.sy[kl] * h[kl]) / dy;
    }
    let sg = t.sx[k] * gx + t.sy[k] * gy;
    (gx * gx + gy * gy - sg * sg).max(0.0).sqrt() / (t.c[k] * jac.abs())
}

/// The threshold class of cell (i, j), or `None` if it is dry (H ≤ `wet_threshold`).
pub fn threshold_class(
    s: &Solver,
    i: usize,
    j: usize,
    wet_threshold: f64,
) -> Option<ThresholdClass> {
    let k = s.grid.idx(i, j);
    let h = s.state.h[k];
    if h <= wet_threshold {
        return None;
    }
    let should_move = cartesian_slope(s, i, j) > s.physics.friction.mu_start(h);
    let moves = s.moving[k] == 1;
    Some(match (should_move, moves) {
        (false, false) => ThresholdClass::ShouldRestAndRests,
        (true, true) => ThresholdClass::ShouldMoveAndMoves,
        (false, true) => ThresholdClass::ShouldRestButMoves,
        (true, false) => ThresholdClass::ShouldMoveButRests,
    })
}

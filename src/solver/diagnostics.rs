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
/// measure of eq. 41 divided by |J|): the model's ([`Solver::cartesian_slope`]).
pub fn cartesian_slope(s: &Solver, i: usize, j: usize) -> f64 {
    s.cartesian_slope(i, j)
}

/// The threshold class of cell (i, j), or `None` if it is dry (H ≤ `wet_threshold`): whether
/// it should move (its Cartesian surface steeper than the friction angle, or overhanging) and
/// whether it moved in the last step.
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
    // A surface that overhangs in Cartesian terms (J ≤ 0, the J of the last step) should move
    // whatever the friction: no basal friction holds a fold (`physics::readings::JFactor`).
    let should_move =
        s.jacobian[k] <= 0.0 || cartesian_slope(s, i, j) > s.physics.friction.mu_start(h);
    let moves = s.moving[k] == 1;
    Some(match (should_move, moves) {
        (false, false) => ThresholdClass::ShouldRestAndRests,
        (true, true) => ThresholdClass::ShouldMoveAndMoves,
        (false, true) => ThresholdClass::ShouldRestButMoves,
        (true, false) => ThresholdClass::ShouldMoveButRests,
    })
}

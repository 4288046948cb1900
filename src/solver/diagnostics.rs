//! Whole-domain diagnostics of a state: mass (volume), kinetic energy, maximum speed, wet
//! extent along X and the number of cells that moved in the last step.

use super::Solver;

/// Diagnostics at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics {
    pub t: f64,
    /// Volume of material ∑ H ΔX̂ ΔY (per unit width in 1D).
    pub mass: f64,
    pub max_speed: f64,
    /// ∑ ½ H |U|² ΔX̂ ΔY (per unit density).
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
        let area = s.cell_area();
        let (mut ke, mut vmax) = (0.0, 0.0f64);
        let (mut xmin, mut xmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.idx(i, j);
                let (u, v) = s.state.velocity(k);
                let sp2 = u * u + v * v;
                ke += 0.5 * s.state.h[k] * sp2 * area;
                vmax = vmax.max(sp2.sqrt());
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

//! Mass sources: material poured onto the bed (the teaching sandbox's Pour tool and the
//! `sources` of a scene). A [`Source`] adds `rate` cubic metres of material per second (per
//! metre of width in 1D) between `start` and `stop`, spread evenly over the cells whose
//! centres lie within `radius` of `centre` (horizontal model coordinates X, Y), or over the
//! nearest cell when the disc holds no centre.
//!
//! The mass equation becomes ∂t H + ∇·(H U) = s with s ≥ 0 the source's thickness rate. It
//! is applied as a **split step after each flow step** (Lie splitting): the flow step from
//! t to t + Δt is taken as without sources, then each cell under a source gains the volume
//! rate × |[t, t + Δt] ∩ [start, stop]| / (number of cells), converted to thickness by the
//! model's own cell volume ([`Model::volume`](super::model::Model::volume): H ΔX̂ ΔY for
//! RPθ, H/c ΔX ΔY for the general model), so the volume the diagnostics call mass grows by
//! exactly rate × time, to round-off. Why after the step rather than inside it: the source
//! does not depend on the state, so the split is exact for the volume; the hold test of
//! the flow step (exact rest) sees the state as it is, so a pile away from the source stays
//! bit for bit at rest; and the positivity of the step (halve and redo) is untouched, since
//! adding thickness never makes it negative. The poured material arrives at rest: the
//! momentum H U of the cell is kept, so its velocity drops in proportion. After a pour the
//! wave bound of the next step is recomputed from the new state.
//!
//! The volume poured up to time t is [`poured_until`], a function of the sources and the
//! time only (no running sum to checkpoint).

use super::grid::Grid;

/// Material poured onto the bed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Source {
    /// Centre (X, Y) in model coordinates (Y ignored in 1D).
    pub centre: (f64, f64),
    /// Radius of the disc (1D: half-length of the interval), m.
    pub radius: f64,
    /// Volume per second, m³/s (m²/s in 1D).
    pub rate: f64,
    /// Time the pour starts, s.
    pub start: f64,
    /// Time it stops, s (infinite: until the end).
    pub stop: f64,
}

impl Source {
    /// Length of [t0, t1] ∩ [start, stop].
    #[inline]
    pub fn overlap(&self, t0: f64, t1: f64) -> f64 {
        (t1.min(self.stop) - t0.max(self.start)).max(0.0)
    }

    /// Whether the source pours at time `t` (start ≤ t < stop).
    pub fn active(&self, t: f64) -> bool {
        self.start <= t && t < self.stop && self.rate > 0.0
    }

    /// The cells the source pours into: those whose centres lie within the disc, or the
    /// nearest cell when none does; none when the centre is outside the domain.
    pub fn cells(&self, grid: &Grid) -> Vec<usize> {
        let (cx, cy) = self.centre;
        let two_d = grid.is_2d();
        if !(cx >= grid.x_min && cx <= grid.x_max) {
            return Vec::new();
        }
        if two_d && !(cy >= grid.y_min && cy <= grid.y_max) {
            return Vec::new();
        }
        let r2 = self.radius * self.radius;
        let mut out = Vec::new();
        for j in 0..grid.ny {
            let dy = if two_d { grid.y(j) - cy } else { 0.0 };
            if dy * dy > r2 {
                continue;
            }
            for i in 0..grid.nx {
                let dx = grid.x(i) - cx;
                if dx * dx + dy * dy <= r2 {
                    out.push(grid.idx(i, j));
                }
            }
        }
        if out.is_empty() {
            let i = (((cx - grid.x_min) / grid.dx) as usize).min(grid.nx - 1);
            let j = if two_d {
                (((cy - grid.y_min) / grid.dy) as usize).min(grid.ny - 1)
            } else {
                0
            };
            out.push(grid.idx(i, j));
        }
        out
    }

    /// A time step for a pour onto a dry bed, where the flow has no CFL bound: the CFL step
    /// of the layer the pour itself lays in that step, Δt = cfl Δ / √(g h) with
    /// h = rate Δt / A (A the area under the source, Δ the smaller cell side), that is
    /// Δt = (cfl Δ)^{2/3} (A / (g · rate))^{1/3}.
    pub fn dry_step(&self, grid: &Grid, cell_area: f64, cfl: f64, g: f64) -> f64 {
        let n = self.cells(grid).len().max(1) as f64;
        let side = if grid.is_2d() {
            grid.dx.min(grid.dy)
        } else {
            grid.dx
        };
        (cfl * side).powf(2.0 / 3.0) * (n * cell_area / (g * self.rate)).cbrt()
    }
}

/// Volume poured by `sources` from t = 0 to `t`.
pub fn poured_until(sources: &[Source], t: f64) -> f64 {
    sources
        .iter()
        .map(|s| s.rate * s.overlap(s.start.min(t), t))
        .fold(0.0, |a, v| a + v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn src(start: f64, stop: f64) -> Source {
        Source {
            centre: (0.0, 0.0),
            radius: 0.25,
            rate: 2.0,
            start,
            stop,
        }
    }

    #[test]
    fn overlap_and_poured_volume() {
        let s = src(1.0, 3.0);
        assert_eq!(s.overlap(0.0, 0.5), 0.0);
        assert_eq!(s.overlap(0.5, 1.5), 0.5);
        assert_eq!(s.overlap(2.5, 4.0), 0.5);
        assert_eq!(poured_until(&[s], 2.0), 2.0);
        assert_eq!(poured_until(&[s], 10.0), 4.0);
        assert_eq!(poured_until(&[src(0.0, f64::INFINITY)], 1.5), 3.0);
    }

    #[test]
    fn disc_cells_and_nearest_cell() {
        let g = Grid::plane((-1.0, 1.0), (-1.0, 1.0), 20, 20);
        // Cell centres at ±0.05, ±0.15, ±0.25, …: within 0.25 of the origin lie the 4 × 4
        // block |X|, |Y| ≤ 0.15 (0.15² + 0.15² = 0.045 ≤ 0.0625, but 0.25² + 0.05² = 0.065).
        let n = src(0.0, 1.0).cells(&g).len();
        assert_eq!(n, 16, "the disc of radius 0.25 holds {n} centres");
        let tiny = Source {
            radius: 1e-3,
            ..src(0.0, 1.0)
        };
        assert_eq!(tiny.cells(&g).len(), 1);
        let outside = Source {
            centre: (2.0, 0.0),
            ..src(0.0, 1.0)
        };
        assert!(outside.cells(&g).is_empty());
    }
}

//! Measurements on the cells of a state (a run's `final.csv` or snapshot, or a solver's
//! state through [`Cells::of`]), shared by `repose reproduce` and the paper tests: wet ends
//! of a row, Cartesian positions and free-surface chords of RPθ, free-surface slopes at the edges of a
//! pile, moving cells ahead of and behind the crest.

use super::folder::Cells;
use crate::solver::Solver;

impl Cells {
    /// The cells of a solver's current state, with the columns of `final.csv`.
    pub fn of(s: &Solver) -> Cells {
        let g = &s.grid;
        let mut c = Cells::default();
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.idx(i, j);
                let h = s.state.h[k];
                let (u, v) = s.state.velocity(k);
                c.x.push(g.x(i));
                c.y.push(g.y(j));
                c.b.push(s.point(i, j, 0.0).1);
                c.h.push(h);
                c.u.push(u);
                c.v.push(v);
                c.eta.push(s.point(i, j, h).1);
                c.jacobian.push(s.jacobian[k]);
                c.moving.push(s.moving[k]);
            }
        }
        c
    }

    /// Cells per row.
    pub fn nx(&self) -> usize {
        self.y.iter().take_while(|&&y| y == self.y[0]).count()
    }

    /// Rows.
    pub fn ny(&self) -> usize {
        self.len() / self.nx().max(1)
    }

    /// The middle row (Y = 0 in the symmetric 2D tests; the only row in 1D).
    pub fn centre_row(&self) -> usize {
        self.ny() / 2
    }
}

/// Smallest and largest X of a cell of row `j` with H > `wet` (NaN if none).
pub fn wet_ends(c: &Cells, j: usize, wet: f64) -> (f64, f64) {
    let nx = c.nx();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in j * nx..(j + 1) * nx {
        if c.h[k] > wet {
            lo = lo.min(c.x[k]);
            hi = hi.max(c.x[k]);
        }
    }
    if lo > hi {
        (f64::NAN, f64::NAN)
    } else {
        (lo, hi)
    }
}

/// Smallest and largest X of a cell anywhere with H > `wet`.
pub fn wet_extent(c: &Cells, wet: f64) -> (f64, f64) {
    (0..c.ny())
        .map(|j| wet_ends(c, j, wet))
        .filter(|e| !e.0.is_nan())
        .fold((f64::NAN, f64::NAN), |a, e| (a.0.min(e.0), a.1.max(e.1)))
}

/// The reference plane of an RPθ run, z = z0 + X tanθ (θ in degrees).
#[derive(Clone, Copy, Debug)]
pub struct Plane {
    pub theta: f64,
    pub z0: f64,
}

impl Plane {
    /// Cartesian (x, z) of the point of cell `k` whose elevation is `z` on the normal
    /// through (X, B̄(X)) (eq. 5: x = X − Z sinθ, z = B̄ + Z cosθ).
    pub fn cartesian(&self, x_model: f64, z: f64) -> (f64, f64) {
        let th = self.theta.to_radians();
        let normal = (z - self.z0 - x_model * th.tan()) / th.cos();
        (x_model - normal * th.sin(), z)
    }
}

/// Cartesian x of the bed point of the first (smallest x) cell with H > `wet`, over all rows;
/// `plane` None for the general model (its X is already horizontal).
pub fn cartesian_front(c: &Cells, plane: Option<Plane>, wet: f64) -> f64 {
    (0..c.len())
        .filter(|&k| c.h[k] > wet)
        .map(|k| match plane {
            Some(p) => p.cartesian(c.x[k], c.b[k]).0,
            None => c.x[k],
        })
        .fold(f64::INFINITY, f64::min)
}

/// The Cartesian slope angle (degrees from the horizontal) of the free surface at the two
/// wet edges of row `j`: (downslope edge, smallest X; upslope edge, largest X). Each is the
/// angle of the chord between the last two wet cells, extrapolated linearly (with the chord
/// before it) to where H reaches zero, so that it converges to the paper's arctan|∂xη| at
/// the edge at second order in ΔX; NaN for fewer than three wet cells.
pub fn edge_slopes(c: &Cells, plane: Plane, j: usize) -> (f64, f64) {
    let nx = c.nx();
    let wet: Vec<usize> = (j * nx..(j + 1) * nx).filter(|&k| c.h[k] > 0.0).collect();
    if wet.len() < 3 {
        return (f64::NAN, f64::NAN);
    }
    let angle = |a: usize, b: usize| {
        let (xa, za) = plane.cartesian(c.x[a], c.eta[a]);
        let (xb, zb) = plane.cartesian(c.x[b], c.eta[b]);
        ((zb - za) / (xb - xa)).abs().atan().to_degrees()
    };
    // Edge cell e, its neighbours inward e1, e2 (one step `s` inward each).
    let edge = |e: usize, e1: usize, e2: usize| {
        let (a1, a2) = (angle(e1, e), angle(e2, e1));
        let dx = (c.x[e] - c.x[e1]).abs();
        let slope = (c.h[e1] - c.h[e]) / dx;
        // Distance from the first chord's midpoint to H = 0, in cells.
        let beyond = 0.5
            + if slope > 0.0 {
                c.h[e] / slope / dx
            } else {
                0.0
            };
        a1 + (a1 - a2) * beyond
    };
    let n = wet.len();
    (
        edge(wet[0], wet[1], wet[2]),
        edge(wet[n - 1], wet[n - 2], wet[n - 3]),
    )
}

/// Moving cells more than `margin` downslope (smaller X) and upslope of the crest (the
/// thickest cell): (front, rear), as in Test 6.
pub fn moving_ahead_and_behind(c: &Cells, margin: f64) -> (usize, usize) {
    let crest = (0..c.len())
        .max_by(|&a, &b| c.h[a].total_cmp(&c.h[b]))
        .map_or(0.0, |k| c.x[k]);
    let (mut front, mut rear) = (0, 0);
    for k in 0..c.len() {
        if c.moving[k] == 1 {
            if c.x[k] < crest - margin {
                front += 1;
            } else if c.x[k] > crest + margin {
                rear += 1;
            }
        }
    }
    (front, rear)
}

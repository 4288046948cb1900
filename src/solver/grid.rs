//! The computational grid: a uniform Cartesian grid in the model coordinates (X, Y), one
//! row in 1D, with a boundary condition per side.
//!
//! Fields are stored row-major (`k = j * nx + i`), one contiguous `Vec<f64>` per field.

use serde::{Deserialize, Serialize};

/// Boundary condition of one side of the domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Boundary {
    /// Zero-gradient outflow: the ghost cell copies the boundary cell; mass may leave.
    #[default]
    Open,
    /// Reflective wall: the ghost cell mirrors the boundary cell with the normal velocity
    /// reversed; no mass crosses.
    Wall,
    /// Periodic: the ghost cell is the cell at the other end. Must be set on both sides.
    Periodic,
}

/// Boundary conditions of the four sides.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Boundaries {
    pub x_min: Boundary,
    pub x_max: Boundary,
    pub y_min: Boundary,
    pub y_max: Boundary,
}

/// A uniform grid of `nx × ny` cells over [x_min, x_max] × [y_min, y_max] (model coordinates).
/// In 1D `ny == 1` and the Y extent is a unit width.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub nx: usize,
    pub ny: usize,
    pub x_min: f64,
    pub x_max: f64,
    pub y_min: f64,
    pub y_max: f64,
    pub dx: f64,
    pub dy: f64,
}

impl Grid {
    /// A 1D grid of `nx` cells on [x_min, x_max].
    pub fn line(x_min: f64, x_max: f64, nx: usize) -> Self {
        Grid {
            nx,
            ny: 1,
            x_min,
            x_max,
            y_min: -0.5,
            y_max: 0.5,
            dx: (x_max - x_min) / nx as f64,
            dy: 1.0,
        }
    }

    /// A 2D grid of `nx × ny` cells.
    pub fn plane(x: (f64, f64), y: (f64, f64), nx: usize, ny: usize) -> Self {
        Grid {
            nx,
            ny,
            x_min: x.0,
            x_max: x.1,
            y_min: y.0,
            y_max: y.1,
            dx: (x.1 - x.0) / nx as f64,
            dy: (y.1 - y.0) / ny as f64,
        }
    }

    /// Whether the grid has a second dimension.
    pub fn is_2d(&self) -> bool {
        self.ny > 1
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.nx * self.ny
    }

    /// X of the centre of column `i`.
    pub fn x(&self, i: usize) -> f64 {
        self.x_min + (i as f64 + 0.5) * self.dx
    }

    /// Y of the centre of row `j` (0 in 1D).
    pub fn y(&self, j: usize) -> f64 {
        if self.is_2d() {
            self.y_min + (j as f64 + 0.5) * self.dy
        } else {
            0.0
        }
    }

    /// The cell (i, j) holding model point (X, Y) (Y ignored in 1D), or None outside the
    /// domain (or for a point that is not a number).
    pub fn cell_at(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let fi = (x - self.x_min) / self.dx;
        let fj = if self.is_2d() {
            (y - self.y_min) / self.dy
        } else {
            0.0
        };
        (fi >= 0.0 && fi < self.nx as f64 && fj >= 0.0 && fj < self.ny as f64)
            .then_some((fi as usize, fj as usize))
    }

    /// Linear index of cell (i, j).
    #[inline]
    pub fn idx(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }
}

/// Maps index `i` (any integer) of a direction of `n` cells, whose low and high sides have
/// boundaries `lo` and `hi`, to the cell whose values its ghost cell takes, and whether that
/// ghost is a wall's mirror image (the normal velocity reversed).
#[inline(always)]
pub(crate) fn map(n: usize, lo: Boundary, hi: Boundary, i: isize) -> (usize, bool) {
    let n = n as isize;
    if i >= 0 && i < n {
        return (i as usize, false);
    }
    let low = i < 0;
    match if low { lo } else { hi } {
        Boundary::Open => (if low { 0 } else { n as usize - 1 }, false),
        Boundary::Periodic => (i.rem_euclid(n) as usize, false),
        Boundary::Wall => {
            let m = if low { -1 - i } else { 2 * n - 1 - i };
            (m.clamp(0, n - 1) as usize, true)
        }
    }
}

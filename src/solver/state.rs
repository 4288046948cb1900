//! The conserved variables on the grid: thickness H (normal to the reference plane) and
//! momentum (H U, H V), U along the slope (X direction), V across it (Y). In 1D `qy` is empty:
//! a 1D run stores and sweeps nothing for the second dimension.

use rayon::prelude::*;

/// The state of the granular layer at time `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub t: f64,
    pub h: Vec<f64>,
    pub qx: Vec<f64>,
    /// Empty in 1D.
    pub qy: Vec<f64>,
}

impl State {
    /// A layer at rest with thickness `h`; `two_d` allocates the cross-slope momentum.
    pub fn at_rest(h: Vec<f64>, two_d: bool) -> Self {
        let n = h.len();
        State {
            t: 0.0,
            h,
            qx: vec![0.0; n],
            qy: if two_d { vec![0.0; n] } else { Vec::new() },
        }
    }

    /// H, qx, qy cut into pieces of `n` cells (whole rows), in parallel (2D: `qy` as long as
    /// `h`).
    pub(crate) fn par_rows_mut(
        &mut self,
        n: usize,
    ) -> impl IndexedParallelIterator<Item = (&mut [f64], &mut [f64], &mut [f64])> {
        (
            self.h.par_chunks_mut(n),
            self.qx.par_chunks_mut(n),
            self.qy.par_chunks_mut(n),
        )
            .into_par_iter()
    }

    /// H, qx, qy in pieces of `n` cells, read only ([`Self::par_rows_mut`]).
    pub(crate) fn par_rows(
        &self,
        n: usize,
    ) -> impl IndexedParallelIterator<Item = (&[f64], &[f64], &[f64])> {
        (
            self.h.par_chunks(n),
            self.qx.par_chunks(n),
            self.qy.par_chunks(n),
        )
            .into_par_iter()
    }

    /// Speed |U| of cell `k` (zero in dry cells).
    #[inline]
    pub fn speed(&self, k: usize) -> f64 {
        let h = self.h[k];
        if h <= super::H_DRY {
            return 0.0;
        }
        let qy = if self.qy.is_empty() { 0.0 } else { self.qy[k] };
        (self.qx[k] * self.qx[k] + qy * qy).sqrt() / h
    }

    /// Velocity (U, V) of cell `k`.
    #[inline]
    pub fn velocity(&self, k: usize) -> (f64, f64) {
        let h = self.h[k];
        if h <= super::H_DRY {
            return (0.0, 0.0);
        }
        let qy = if self.qy.is_empty() { 0.0 } else { self.qy[k] };
        (self.qx[k] / h, qy / h)
    }
}

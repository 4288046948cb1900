//! Row buffers of the RPθ sweep (`solver::scheme`): a row of the input mapped through the
//! boundaries and padded with ghost cells, the limited reconstruction of a row of cells in
//! one direction, and a row of face fluxes. Each is computed by a loop over contiguous
//! arrays without branches (the choices are selects), so that the compiler turns it into
//! vector instructions: the scheme's cost is in its divisions and square roots, and a
//! vector unit does four or eight at once.
//!
//! The arithmetic is the scheme's, operation for operation: `solver::scheme` documents the
//! discrete equations; this module only lays them out lane by lane.

use super::H_DRY;
use super::flux::{Side, hydrostatic_hll};
use super::grid::Boundary;
use super::scheme::{Kernel, minmod};

/// Ghost cells on each side of a padded row (the second-order stencil reaches two cells).
pub(crate) const G: usize = 2;

/// One row of the input mapped through the boundaries, with `G` ghost cells on each side:
/// padded index p is column p − G.
#[derive(Clone, Debug, Default)]
pub(crate) struct Padded {
    pub h: Vec<f64>,
    /// B̃.
    pub b: Vec<f64>,
    /// ζ = H + B̃.
    pub z: Vec<f64>,
    pub qx: Vec<f64>,
    pub qy: Vec<f64>,
    /// Velocities (0 in dry cells).
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// Momentum exactly zero.
    pub rest: Vec<bool>,
}

/// The input fields of one row, before boundary mapping.
pub(crate) struct RowIn<'a> {
    pub h: &'a [f64],
    pub b: &'a [f64],
    pub qx: &'a [f64],
    /// Empty in 1D.
    pub qy: &'a [f64],
    /// The row is a wall's mirror image: V reversed.
    pub flip_y: bool,
    pub lo: Boundary,
    pub hi: Boundary,
}

impl Padded {
    /// Fills the row from `r`, ghosts mapped through the X boundaries.
    #[inline(always)]
    pub(crate) fn gather(&mut self, r: &RowIn) {
        let nx = r.h.len();
        let w = nx + 2 * G;
        for a in [
            &mut self.h,
            &mut self.b,
            &mut self.z,
            &mut self.qx,
            &mut self.qy,
            &mut self.u,
            &mut self.v,
        ] {
            a.resize(w, 0.0);
        }
        self.rest.resize(w, false);
        self.h[G..G + nx].copy_from_slice(r.h);
        self.b[G..G + nx].copy_from_slice(r.b);
        self.qx[G..G + nx].copy_from_slice(r.qx);
        if r.qy.is_empty() {
            self.qy.fill(0.0);
        } else {
            self.qy[G..G + nx].copy_from_slice(r.qy);
        }
        for p in (0..G).chain(G + nx..w) {
            let (ii, flip_x) = Kernel::map(nx, r.lo, r.hi, p as isize - G as isize);
            self.h[p] = r.h[ii];
            self.b[p] = r.b[ii];
            self.qx[p] = if flip_x { -r.qx[ii] } else { r.qx[ii] };
            if !r.qy.is_empty() {
                self.qy[p] = r.qy[ii];
            }
        }
        let (h, b, qx, qy) = (&self.h[..w], &self.b[..w], &mut self.qx[..w], &mut self.qy[..w]);
        let (z, u, v, rest) = (
            &mut self.z[..w],
            &mut self.u[..w],
            &mut self.v[..w],
            &mut self.rest[..w],
        );
        for p in 0..w {
            if r.flip_y {
                qy[p] = -qy[p];
            }
            z[p] = h[p] + b[p];
            let inv = 1.0 / h[p];
            let wet = h[p] > H_DRY;
            u[p] = if wet { qx[p] * inv } else { 0.0 };
            v[p] = if wet { qy[p] * inv } else { 0.0 };
            rest[p] = qx[p] == 0.0 && qy[p] == 0.0;
        }
    }
}

/// Cells of a stencil in one direction: thickness, bed, ζ, normal and tangential velocity.
#[derive(Clone, Copy)]
pub(crate) struct Lane<'a> {
    pub h: &'a [f64],
    pub b: &'a [f64],
    pub z: &'a [f64],
    pub un: &'a [f64],
    pub ut: &'a [f64],
}

impl<'a> Lane<'a> {
    /// Columns `r` of a padded row, X normal (`along_x`) or Y normal.
    #[inline(always)]
    pub(crate) fn of(row: &'a Padded, r: std::ops::Range<usize>, along_x: bool) -> Self {
        let (un, ut) = if along_x { (&row.u, &row.v) } else { (&row.v, &row.u) };
        Lane {
            h: &row.h[r.clone()],
            b: &row.b[r.clone()],
            z: &row.z[r.clone()],
            un: &un[r.clone()],
            ut: &ut[r],
        }
    }

    /// The same cells shifted by `d` along the lane.
    #[inline(always)]
    pub(crate) fn shift(&self, d: usize, n: usize) -> Self {
        Lane {
            h: &self.h[d..d + n],
            b: &self.b[d..d + n],
            z: &self.z[d..d + n],
            un: &self.un[d..d + n],
            ut: &self.ut[d..d + n],
        }
    }
}

/// Face states of a row of cells on one side: thickness, potential z, normal and tangential
/// velocity.
#[derive(Clone, Debug, Default)]
pub(crate) struct Sides {
    pub h: Vec<f64>,
    pub z: Vec<f64>,
    pub un: Vec<f64>,
    pub ut: Vec<f64>,
}

impl Sides {
    #[inline(always)]
    fn resize(&mut self, n: usize) {
        for a in [&mut self.h, &mut self.z, &mut self.un, &mut self.ut] {
            a.resize(n, 0.0);
        }
    }
}

/// The limited linear reconstruction of a row of cells in one direction: their states on
/// the low (`minus`) and high (`plus`) face, and half their in-cell source −g_n H σ_ζ / d.
#[derive(Clone, Debug, Default)]
pub(crate) struct Recons {
    pub minus: Sides,
    pub plus: Sides,
    pub half_source: Vec<f64>,
}

impl Recons {
    /// Reconstructs the `n` cells `c` between their neighbours `m` and `p` (minmod on H, ζ
    /// and both velocities; dry cells stay first order).
    #[inline(always)]
    pub(crate) fn build(&mut self, n: usize, m: Lane, c: Lane, p: Lane, gn: f64, inv_d: f64) {
        self.minus.resize(n);
        self.plus.resize(n);
        self.half_source.resize(n, 0.0);
        let (m, c, p) = (m.shift(0, n), c.shift(0, n), p.shift(0, n));
        let (mi, pl, hs) = (&mut self.minus, &mut self.plus, &mut self.half_source[..n]);
        let (mh, mz, mn, mt) = (&mut mi.h[..n], &mut mi.z[..n], &mut mi.un[..n], &mut mi.ut[..n]);
        let (ph, pz, pn, pt) = (&mut pl.h[..n], &mut pl.z[..n], &mut pl.un[..n], &mut pl.ut[..n]);
        for q in 0..n {
            let (h, zeta) = (c.h[q], c.z[q]);
            let (un, ut) = (c.un[q], c.ut[q]);
            let sh = minmod(h - m.h[q], p.h[q] - h);
            let sz = minmod(zeta - m.z[q], p.z[q] - zeta);
            let sun = minmod(un - m.un[q], p.un[q] - un);
            let sut = minmod(ut - m.ut[q], p.ut[q] - ut);
            let (hm, hp) = (h - 0.5 * sh, h + 0.5 * sh);
            let (zm, zp) = (zeta - 0.5 * sz, zeta + 0.5 * sz);
            let dry = h <= H_DRY;
            mh[q] = if dry { h } else { hm };
            mz[q] = if dry { c.b[q] } else { zm - hm };
            mn[q] = if dry { un } else { un - 0.5 * sun };
            mt[q] = if dry { ut } else { ut - 0.5 * sut };
            ph[q] = if dry { h } else { hp };
            pz[q] = if dry { c.b[q] } else { zp - hp };
            pn[q] = if dry { un } else { un + 0.5 * sun };
            pt[q] = if dry { ut } else { ut + 0.5 * sut };
            hs[q] = if dry { 0.0 } else { -0.5 * gn * h * sz * inv_d };
        }
    }

    /// The low-face states as a lane (thickness, potential, velocities).
    #[inline(always)]
    pub(crate) fn minus(&self) -> FaceSide<'_> {
        FaceSide::of(&self.minus)
    }

    /// The high-face states.
    #[inline(always)]
    pub(crate) fn plus(&self) -> FaceSide<'_> {
        FaceSide::of(&self.plus)
    }
}

/// One side of a row of faces: the reconstructed states, the cells' own thickness (for the
/// tangential gravity of an X face) and their half sources.
#[derive(Clone, Copy)]
pub(crate) struct FaceSide<'a> {
    pub h: &'a [f64],
    pub z: &'a [f64],
    pub un: &'a [f64],
    pub ut: &'a [f64],
}

impl<'a> FaceSide<'a> {
    #[inline(always)]
    fn of(s: &'a Sides) -> Self {
        FaceSide {
            h: &s.h,
            z: &s.z,
            un: &s.un,
            ut: &s.ut,
        }
    }

    /// First order: a lane's cells are their own face states (potential z = B̃).
    #[inline(always)]
    pub(crate) fn cells(l: Lane<'a>) -> Self {
        FaceSide {
            h: l.h,
            z: l.b,
            un: l.un,
            ut: l.ut,
        }
    }

    #[inline(always)]
    pub(crate) fn shift(&self, d: usize, n: usize) -> Self {
        FaceSide {
            h: &self.h[d..d + n],
            z: &self.z[d..d + n],
            un: &self.un[d..d + n],
            ut: &self.ut[d..d + n],
        }
    }
}

/// What a row of faces exchanges: the mass flux (left to right), the normal momentum each
/// side receives (already divided by the spacing, with the tangential gravity and the half
/// sources), and the tangential momentum flux divided by the spacing.
#[derive(Clone, Debug, Default)]
pub(crate) struct Faces {
    pub mass: Vec<f64>,
    pub to_low: Vec<f64>,
    pub to_high: Vec<f64>,
    pub tang: Vec<f64>,
}

/// The per-face extras of one side of a row of faces: the cells' thickness (tangential
/// gravity) and half sources (second order).
#[derive(Clone, Copy)]
pub(crate) struct Extras<'a> {
    pub h: &'a [f64],
    pub half_source: Option<&'a [f64]>,
}

impl Faces {
    /// The `n` faces between `l` and `r`: hydrostatic reconstruction + HLL with effective
    /// gravity `gn`, divided by the spacing (`inv_d` = 1/d); each side also gets −`grav` H
    /// of its cell (½ g sinθ on X faces, 0 on Y faces) and its half source.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn compute(
        &mut self,
        n: usize,
        l: FaceSide,
        r: FaceSide,
        el: Extras,
        er: Extras,
        gn: f64,
        inv_d: f64,
        grav: f64,
    ) {
        for a in [
            &mut self.mass,
            &mut self.to_low,
            &mut self.to_high,
            &mut self.tang,
        ] {
            a.resize(n, 0.0);
        }
        let (l, r) = (l.shift(0, n), r.shift(0, n));
        let (hl, hr) = (&el.h[..n], &er.h[..n]);
        let (mass, to_low, to_high, tang) = (
            &mut self.mass[..n],
            &mut self.to_low[..n],
            &mut self.to_high[..n],
            &mut self.tang[..n],
        );
        match (el.half_source, er.half_source) {
            (Some(sl), Some(sr)) => {
                let (sl, sr) = (&sl[..n], &sr[..n]);
                for f in 0..n {
                    let fl = hydrostatic_hll(side(&l, f), side(&r, f), gn);
                    mass[f] = fl.mass;
                    to_low[f] = -fl.mom_l * inv_d - grav * hl[f] + sl[f];
                    to_high[f] = fl.mom_r * inv_d - grav * hr[f] + sr[f];
                    tang[f] = fl.tang * inv_d;
                }
            }
            _ => {
                for f in 0..n {
                    let fl = hydrostatic_hll(side(&l, f), side(&r, f), gn);
                    mass[f] = fl.mass;
                    to_low[f] = -fl.mom_l * inv_d - grav * hl[f] + 0.0;
                    to_high[f] = fl.mom_r * inv_d - grav * hr[f] + 0.0;
                    tang[f] = fl.tang * inv_d;
                }
            }
        }
    }

    /// Face `f` exchanges nothing (held by friction or a wall).
    #[inline(always)]
    pub(crate) fn clear(&mut self, f: usize) {
        self.mass[f] = 0.0;
        self.to_low[f] = 0.0;
        self.to_high[f] = 0.0;
        self.tang[f] = 0.0;
    }
}

#[inline(always)]
fn side(s: &FaceSide, f: usize) -> Side {
    Side {
        h: s.h[f],
        z: s.z[f],
        un: s.un[f],
        ut: s.ut[f],
    }
}

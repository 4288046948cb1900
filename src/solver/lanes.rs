//! What the sweeps of both schemes (`solver::scheme`, `solver::curved_sweep`) share — the
//! band driver, a band's output slices, wet spans — and the row buffers of the RPθ sweep: a
//! row of the input mapped through the boundaries and padded with ghost cells, and a row of
//! face fluxes with the limited reconstruction done inside the face loop. Each is computed
//! by a loop over contiguous arrays without branches (the choices are selects), so that the
//! compiler turns it into vector instructions: the scheme's cost is in its divisions and
//! square roots, and a vector unit does four or eight at once.
//!
//! The arithmetic is the scheme's, operation for operation: `solver::scheme` documents the
//! discrete equations; this module only lays them out lane by lane.

use rayon::prelude::*;

use super::H_DRY;
use super::flux::{Side, hydrostatic_hll};
use super::grid::{Boundary, Grid};
use super::scheme::{Kernel, Out, Stats, minmod};

/// Ghost cells on each side of a padded row (the second-order stencil reaches two cells).
pub(crate) const G: usize = 2;

/// Bands have at least this many rows (each band recomputes one row of Y faces).
const MIN_BAND_ROWS: usize = 8;

/// One band's (or one row's) slices of the stage's outputs.
pub(crate) struct RowOut<'a> {
    pub h: &'a mut [f64],
    pub qx: &'a mut [f64],
    /// Empty in 1D.
    pub qy: &'a mut [f64],
    pub j: &'a mut [f64],
    pub c: &'a mut [f64],
    pub moving: &'a mut [u8],
}

impl<'a> RowOut<'a> {
    /// The first `n` cells, and the rest.
    pub(crate) fn split(self, n: usize) -> (RowOut<'a>, RowOut<'a>) {
        let (h, h2) = self.h.split_at_mut(n);
        let (qx, qx2) = self.qx.split_at_mut(n);
        let (qy, qy2) = if self.qy.is_empty() {
            (self.qy, &mut [][..])
        } else {
            self.qy.split_at_mut(n)
        };
        let (j, j2) = self.j.split_at_mut(n);
        let (c, c2) = self.c.split_at_mut(n);
        let (m, m2) = self.moving.split_at_mut(n);
        (
            RowOut {
                h,
                qx,
                qy,
                j,
                c,
                moving: m,
            },
            RowOut {
                h: h2,
                qx: qx2,
                qy: qy2,
                j: j2,
                c: c2,
                moving: m2,
            },
        )
    }
}

/// The cells of a row outside `cells` (no wet cell among them and their neighbours, so
/// every face they have is dry on both sides) after a stage: H + 0, as a zero residual
/// gives, at rest, J = `jac(i)` (the bed's), C = 1, not moving.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn rest_outside<const TWO_D: bool>(
    cells: Span,
    [oh, oqx, oqy, oj, oc]: [&mut [f64]; 5],
    om: &mut [u8],
    h: impl Fn(usize) -> f64,
    jac: impl Fn(usize) -> f64,
) {
    let nx = oh.len();
    for i in (0..cells.lo.min(nx)).chain(cells.hi.max(cells.lo)..nx) {
        oh[i] = h(i) + 0.0;
        oqx[i] = 0.0;
        if TWO_D {
            oqy[i] = 0.0;
        }
        oj[i] = jac(i);
        oc[i] = 1.0;
        om[i] = 0;
    }
}

/// Runs a stage as bands of whole rows in parallel, two bands per thread (four cost more in
/// band edges than they gave in balance: 2-thread speed-up 1.65 instead of 1.82 on 256²;
/// one band in 1D): `band(two_d, j0, out, scratch)` sweeps the rows of `out` from
/// row j0 with that band's buffers, kept in `scratch` between stages.
pub(crate) fn sweep_bands<S: Default + Send>(
    grid: &Grid,
    out: Out<'_>,
    scratch: &mut Vec<S>,
    band: impl Fn(bool, usize, RowOut, &mut S) -> Stats + Sync,
) -> Stats {
    let (nx, ny) = (grid.nx, grid.ny);
    let s = out.state;
    if !grid.is_2d() {
        scratch.resize_with(1, Default::default);
        let o = RowOut {
            h: &mut s.h,
            qx: &mut s.qx,
            qy: &mut [],
            j: out.j,
            c: out.c,
            moving: out.moving,
        };
        return band(false, 0, o, &mut scratch[0]);
    }
    let rows = ny
        .div_ceil(2 * rayon::current_num_threads())
        .max(MIN_BAND_ROWS);
    scratch.resize_with(ny.div_ceil(rows), Default::default);
    let chunk = rows * nx;
    (
        s.h.par_chunks_mut(chunk),
        s.qx.par_chunks_mut(chunk),
        s.qy.par_chunks_mut(chunk),
        out.j.par_chunks_mut(chunk),
        out.c.par_chunks_mut(chunk),
        out.moving.par_chunks_mut(chunk),
        scratch.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .map(|(b, (h, qx, qy, j, c, moving, sc))| {
            let o = RowOut {
                h,
                qx,
                qy,
                j,
                c,
                moving,
            };
            band(true, b * rows, o, sc)
        })
        .reduce(Stats::default, Stats::merge)
}

/// The cells from the first to the last with H > 0 (empty when all are dry).
#[inline(always)]
pub(crate) fn wet_span(h: &[f64]) -> Span {
    match h.iter().position(|&x| x > 0.0) {
        Some(lo) => Span {
            lo,
            hi: h.iter().rposition(|&x| x > 0.0).map_or(lo, |i| i) + 1,
        },
        None => Span::EMPTY,
    }
}

/// The columns of a row that can change, from the wet span `w` (padded indices) of the row
/// and of its neighbour rows: one more cell on each side (the X neighbours), clipped to the
/// row's `nx` columns.
#[inline(always)]
pub(crate) fn active_columns(w: Span, nx: usize) -> Span {
    if w.is_empty() {
        return Span::EMPTY;
    }
    let lo = w.lo.saturating_sub(1).max(G) - G;
    let hi = (w.hi + 1).clamp(G, G + nx) - G;
    if lo < hi {
        Span { lo, hi }
    } else {
        Span::EMPTY
    }
}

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
    /// The padded cells from the first to the last with H > 0 (empty when all are dry).
    pub wet: Span,
}

/// A half-open range of indices, `lo..hi` (empty when `lo >= hi`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Span {
    pub lo: usize,
    pub hi: usize,
}

impl Span {
    pub(crate) const EMPTY: Span = Span { lo: 0, hi: 0 };

    #[inline(always)]
    pub(crate) fn is_empty(self) -> bool {
        self.lo >= self.hi
    }

    #[inline(always)]
    pub(crate) fn len(self) -> usize {
        self.hi.saturating_sub(self.lo)
    }

    /// The smallest span holding both.
    #[inline(always)]
    pub(crate) fn hull(self, o: Span) -> Span {
        match (self.is_empty(), o.is_empty()) {
            (true, _) => o,
            (_, true) => self,
            _ => Span {
                lo: self.lo.min(o.lo),
                hi: self.hi.max(o.hi),
            },
        }
    }
}

/// Row `src` (nx cells) into `dst`, padded with `G` ghost cells a side mapped through the X
/// boundaries; `reverse` for the normal momentum, which a wall mirrors.
#[inline(always)]
pub(crate) fn pad_row(src: &[f64], dst: &mut Vec<f64>, lo: Boundary, hi: Boundary, reverse: bool) {
    let nx = src.len();
    let w = nx + 2 * G;
    dst.resize(w, 0.0);
    dst[G..G + nx].copy_from_slice(src);
    for p in (0..G).chain(G + nx..w) {
        let (ii, flip) = Kernel::map(nx, lo, hi, p as isize - G as isize);
        dst[p] = if reverse && flip { -src[ii] } else { src[ii] };
    }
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
        pad_row(r.h, &mut self.h, r.lo, r.hi, false);
        pad_row(r.b, &mut self.b, r.lo, r.hi, false);
        pad_row(r.qx, &mut self.qx, r.lo, r.hi, true);
        if r.qy.is_empty() {
            self.qy.clear();
            self.qy.resize(w, 0.0);
        } else {
            pad_row(r.qy, &mut self.qy, r.lo, r.hi, false);
        }
        for a in [&mut self.z, &mut self.u, &mut self.v] {
            a.resize(w, 0.0);
        }
        self.rest.resize(w, false);
        let (h, b, qx, qy) = (
            &self.h[..w],
            &self.b[..w],
            &mut self.qx[..w],
            &mut self.qy[..w],
        );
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
        self.wet = wet_span(h);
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
        let (un, ut) = if along_x {
            (&row.u, &row.v)
        } else {
            (&row.v, &row.u)
        };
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

/// One side of a face, reconstructed: the state at the face and half the cell's in-cell
/// source (second order; 0 at first order).
#[derive(Clone, Copy)]
struct Recon {
    side: Side,
    half_source: f64,
}

/// The limited linear reconstruction (minmod on H, ζ and both velocities; dry cells stay
/// first order) of cell `q` of lane `c` between its neighbours in `m` and `p`, on its low
/// face (`HIGH` false) or its high face (`HIGH` true).
#[inline(always)]
fn reconstruct<const HIGH: bool>(
    m: &Lane,
    c: &Lane,
    p: &Lane,
    q: usize,
    gn: f64,
    inv_d: f64,
) -> Recon {
    let (h, zeta) = (c.h[q], c.z[q]);
    let (un, ut) = (c.un[q], c.ut[q]);
    let sh = minmod(h - m.h[q], p.h[q] - h);
    let sz = minmod(zeta - m.z[q], p.z[q] - zeta);
    let sun = minmod(un - m.un[q], p.un[q] - un);
    let sut = minmod(ut - m.ut[q], p.ut[q] - ut);
    let (hf, zf, unf, utf) = if HIGH {
        (
            h + 0.5 * sh,
            zeta + 0.5 * sz,
            un + 0.5 * sun,
            ut + 0.5 * sut,
        )
    } else {
        (
            h - 0.5 * sh,
            zeta - 0.5 * sz,
            un - 0.5 * sun,
            ut - 0.5 * sut,
        )
    };
    let dry = h <= H_DRY;
    Recon {
        side: Side {
            h: if dry { h } else { hf },
            z: if dry { c.b[q] } else { zf - hf },
            un: if dry { un } else { unf },
            ut: if dry { ut } else { utf },
        },
        half_source: if dry { 0.0 } else { -0.5 * gn * h * sz * inv_d },
    }
}

/// A row of faces: output arrays, one value per face.
pub(crate) struct FaceOut<'a> {
    /// Mass flux, left to right.
    pub mass: &'a mut [f64],
    /// Normal momentum the low (left) cell receives, divided by the spacing, with its
    /// tangential gravity and half source.
    pub to_low: &'a mut [f64],
    /// The same for the high (right) cell.
    pub to_high: &'a mut [f64],
    /// Tangential momentum flux divided by the spacing.
    pub tang: &'a mut [f64],
}

/// The `n` faces f between cells `l[f]` (left) and `r[f]` (right), whose outer neighbours
/// are `ll[f]` and `rr[f]` (used at second order): hydrostatic reconstruction + HLL with
/// effective gravity `gn`, divided by the spacing (`inv_d` = 1/d); each side also gets
/// −`grav` H of its cell (½ g sinθ on X faces, 0 on Y faces) and its half source. The
/// reconstruction is done here, per face, rather than stored: it costs no division.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn faces<const SECOND: bool>(
    n: usize,
    [ll, l, r, rr]: [Lane; 4],
    gn: f64,
    inv_d: f64,
    grav: f64,
    out: FaceOut,
) {
    let (ll, l, r, rr) = (ll.shift(0, n), l.shift(0, n), r.shift(0, n), rr.shift(0, n));
    face_loop::<SECOND>(
        n,
        &ll,
        &l,
        &r,
        &rr,
        gn,
        inv_d,
        grav,
        out.mass,
        out.to_low,
        out.to_high,
        out.tang,
    );
}

/// The loop of `faces`, its outputs separate `&mut` arguments so that the compiler knows
/// they overlap nothing (no run-time overlap checks to keep the loop from vectorising).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn face_loop<const SECOND: bool>(
    n: usize,
    ll: &Lane,
    l: &Lane,
    r: &Lane,
    rr: &Lane,
    gn: f64,
    inv_d: f64,
    grav: f64,
    mass: &mut [f64],
    to_low: &mut [f64],
    to_high: &mut [f64],
    tang: &mut [f64],
) {
    let (mass, to_low, to_high, tang) = (
        &mut mass[..n],
        &mut to_low[..n],
        &mut to_high[..n],
        &mut tang[..n],
    );
    for f in 0..n {
        let (a, b) = if SECOND {
            (
                reconstruct::<true>(ll, l, r, f, gn, inv_d),
                reconstruct::<false>(l, r, rr, f, gn, inv_d),
            )
        } else {
            (first_order(l, f), first_order(r, f))
        };
        let fl = hydrostatic_hll(a.side, b.side, gn);
        mass[f] = fl.mass;
        to_low[f] = -fl.mom_l * inv_d - grav * l.h[f] + a.half_source;
        to_high[f] = fl.mom_r * inv_d - grav * r.h[f] + b.half_source;
        tang[f] = fl.tang * inv_d;
    }
}

/// First order: a cell is its own face state (potential z = B̃), with no in-cell source.
#[inline(always)]
fn first_order(c: &Lane, q: usize) -> Recon {
    Recon {
        side: Side {
            h: c.h[q],
            z: c.b[q],
            un: c.un[q],
            ut: c.ut[q],
        },
        half_source: 0.0,
    }
}

/// What a row of faces exchanges (see `FaceOut`), kept between the faces' computation and
/// the update of the cells on each side.
#[derive(Clone, Debug, Default)]
pub(crate) struct Faces {
    pub mass: Vec<f64>,
    pub to_low: Vec<f64>,
    pub to_high: Vec<f64>,
    pub tang: Vec<f64>,
}

impl Faces {
    /// The arrays of a row of `n` faces, from face `from` on.
    #[inline(always)]
    pub(crate) fn out(&mut self, n: usize, from: usize) -> FaceOut<'_> {
        for a in [
            &mut self.mass,
            &mut self.to_low,
            &mut self.to_high,
            &mut self.tang,
        ] {
            a.resize(n, 0.0);
        }
        FaceOut {
            mass: &mut self.mass[from..],
            to_low: &mut self.to_low[from..],
            to_high: &mut self.to_high[from..],
            tang: &mut self.tang[from..],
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

/// What a stage reports of its output besides the state: the wave-speed bound (the next
/// time step) and the largest speed (the Velocity corrections). A first-order stage needs
/// both; the first stage of Heun's scheme only the speed (its second stage limits
/// Velocity*); the second stage neither (Heun's average computes them for the final state).
/// Leaving them out saves a division and up to three square roots per cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Needs {
    BoundAndSpeed,
    Speed,
    Nothing,
}

/// `Needs` as the code of a const parameter: 2 = bound and speed, 1 = speed, 0 = nothing.
pub(crate) const NEED_ALL: u8 = 2;
pub(crate) const NEED_SPEED: u8 = 1;
pub(crate) const NEED_NOTHING: u8 = 0;

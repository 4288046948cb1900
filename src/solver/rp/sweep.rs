//! The RPθ scheme as the sweep driver runs it (`solver::sweep`): its padded rows, its face
//! loops with the limited reconstruction done inside them, and its cell update, each a loop
//! over contiguous arrays without branches (choices are selects; negativity is counted;
//! Table 1 is a set of flags) over arrays sliced to their exact length, with outputs as
//! separate `&mut` arguments, so that the compiler vectorises them; with AVX2 four faces or
//! cells go through each division and square root, which is where the time goes. Faces
//! between two cells at rest are then tested for the hold one by one (they are few where
//! anything moves). X and Y faces are one function (`faces`, over a `sweep::FaceRow`, the
//! axis a const parameter), and so is the hold (`Kernel::held`, reading the face's
//! `sweep::Stencil`).
//!
//! The arithmetic is that of the discrete equations of `solver::rp`, operation for
//! operation: this file only lays them out lane by lane.

use super::{Consts, Kernel};
use crate::physics::correction::{Local, Rule};
use crate::physics::readings::JFactor;
use crate::solver::H_DRY;
use crate::solver::flux::{Side, hydrostatic_hll, minmod, norm};
use crate::solver::grid::{Boundary, map};
use crate::solver::hold::{self, Cone, Far, PlaneFace, RestStencil, Wall};
use crate::solver::stage::ROUND_OFF;
use crate::solver::stage::{NEED_ALL, NEED_NOTHING, NEED_SPEED, Needs, Stage, Stats};
use crate::solver::sweep::{
    FaceRow, G, RING, RestCells, RowOut, Rows, Span, Stencil, pad_row, slot, wet_span,
};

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
    /// Whether the potential rises beyond the low and the high X wall, so that the ghosts
    /// continue it (`Padded::gather`); false where that side is not a wall.
    pub rises: [bool; 2],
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
    /// tanθ ΔX̂: how much the plane's part of the potential rises over one cell along X.
    pub drop: f64,
}

impl Padded {
    /// Fills the row from `r`, ghosts mapped through the X boundaries.
    #[inline(always)]
    pub(crate) fn gather(&mut self, r: &RowIn) {
        let nx = r.h.len();
        let w = nx + 2 * G;
        pad_row(r.h, &mut self.h, r.lo, r.hi, false);
        pad_row(r.b, &mut self.b, r.lo, r.hi, false);
        self.rises = wall_ghosts(&mut self.b[..w], r.lo, r.hi, r.drop);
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

/// The bed B̃ of the X ghosts of a padded row `b` (mirrored by `pad_row`) beyond a wall,
/// from the potential z = B̃ + X̂ tanθ that the reconstruction balances (`drop` = tanθ ΔX̂
/// per cell): where z rises beyond the wall (an upslope wall), the ghosts continue it
/// linearly, so that the edge cell feels the whole weight of its half-cell and, at second
/// order, its in-cell source; elsewhere they mirror it (z of ghost m = z of the cell m − 1
/// inside), the reflection of a wall normal to the plane, which passes no mass and gives a
/// lake against it nothing. With θ = 0 a mirrored ghost is `pad_row`'s bit for bit. Returns
/// whether the low and the high wall's ghosts continue a rising potential.
#[inline(always)]
fn wall_ghosts(b: &mut [f64], lo: Boundary, hi: Boundary, drop: f64) -> [bool; 2] {
    let w = b.len();
    let nx = w - 2 * G;
    let mut rises = [false, false];
    if lo == Boundary::Wall {
        let (e, inner) = (G, (G + 1).min(G + nx - 1));
        let db = b[inner] - b[e];
        rises[0] = db + drop < 0.0;
        for m in 1..=G {
            let mf = m as f64;
            b[G - m] = if rises[0] {
                b[e] - mf * db
            } else {
                b[G + m - 1] + (2.0 * mf - 1.0) * drop
            };
        }
    }
    if hi == Boundary::Wall {
        let e = G + nx - 1;
        let inner = e.saturating_sub(1).max(G);
        let db = b[e] - b[inner];
        rises[1] = db + drop > 0.0;
        for m in 1..=G {
            let mf = m as f64;
            b[e + m] = if rises[1] {
                b[e] + mf * db
            } else {
                b[e + 1 - m] - (2.0 * mf - 1.0) * drop
            };
        }
    }
    rises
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

/// The limited linear reconstruction (minmod on H, the free surface w = ζ + X̂ tanθ and both
/// velocities; dry cells stay first order) of cell `q` of lane `c` between its neighbours in
/// `m` and `p`, on its low face (`HIGH` false) or its high face (`HIGH` true). `drop` is how
/// much the plane's potential rises from one cell to the next along the lane (tanθ ΔX̂ along
/// X, 0 along Y): differences of w are those of ζ plus `drop`. The face's potential is given
/// in the cell's own frame (w − h at the face, the plane's part measured from the cell).
#[inline(always)]
fn reconstruct<const HIGH: bool>(
    m: &Lane,
    c: &Lane,
    p: &Lane,
    q: usize,
    gn: f64,
    inv_d: f64,
    drop: f64,
) -> Recon {
    let (h, zeta) = (c.h[q], c.z[q]);
    let (un, ut) = (c.un[q], c.ut[q]);
    let sh = minmod(h - m.h[q], p.h[q] - h);
    let sz = minmod(zeta - m.z[q] + drop, p.z[q] - zeta + drop);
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
/// are `ll[f]` and `rr[f]` (used at second order): hydrostatic reconstruction (with the
/// subcell correction, `solver::flux`) + HLL on the whole potential z = B̃ + X̂ tanθ
/// (`drop` = tanθ ΔX̂ on X faces, 0 on Y faces: the right side's potential is measured from
/// the left cell) with effective gravity `gn`, divided by the spacing (`inv_d` = 1/d); each
/// side also gets its half source. The reconstruction is done here, per face, rather than
/// stored: it costs no division.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn faces<const SECOND: bool>(
    n: usize,
    [ll, l, r, rr]: [Lane; 4],
    gn: f64,
    inv_d: f64,
    drop: f64,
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
        drop,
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
    drop: f64,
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
        let (a, mut b) = if SECOND {
            (
                reconstruct::<true>(ll, l, r, f, gn, inv_d, drop),
                reconstruct::<false>(l, r, rr, f, gn, inv_d, drop),
            )
        } else {
            (first_order(l, f), first_order(r, f))
        };
        b.side.z += drop;
        let fl = hydrostatic_hll(a.side, b.side, gn);
        mass[f] = fl.mass;
        to_low[f] = -fl.mom_l * inv_d + a.half_source;
        to_high[f] = fl.mom_r * inv_d + b.half_source;
        tang[f] = fl.tang * inv_d;
    }
}

/// First order: a cell is its own face state (potential z = B̃ in the cell's own frame), with
/// no in-cell source.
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
    /// The centred rest criterion only (`RestCriterion::Centred`): whether each face is
    /// held, and the half of the driving force that a held face gives its low and high
    /// cells at rest, −½ g_n H_k S_f (`hold::rest_terms`).
    pub held: Vec<bool>,
    pub rest_low: Vec<f64>,
    pub rest_high: Vec<f64>,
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

    /// Starts the held flags of faces `from..to` of a row of `n` (centred rest criterion):
    /// none held.
    #[inline(always)]
    pub(crate) fn start_held(&mut self, n: usize, from: usize, to: usize) {
        self.held.resize(n, false);
        self.rest_low.resize(n, 0.0);
        self.rest_high.resize(n, 0.0);
        self.held[from..to].fill(false);
    }

    /// Face `f` lies between two cells at rest: `held` (`hold`), it exchanges nothing and,
    /// under the `centred` criterion, keeps what it gives its cells at rest (`rest`, the
    /// pair (to low, to high) of `hold::rest_terms`); not held, under the centred criterion
    /// it passes no mass and gives those terms (`at_rest`); under the one-sided criterion it
    /// keeps its flux.
    #[inline(always)]
    pub(crate) fn settle(
        &mut self,
        f: usize,
        held: bool,
        centred: bool,
        rest: impl FnOnce() -> (f64, f64),
    ) {
        if held {
            if centred {
                let (lo, hi) = rest();
                self.keep_held(f, lo, hi);
            }
            self.clear(f);
        } else if centred {
            let (lo, hi) = rest();
            self.at_rest(f, lo, hi);
        }
    }

    /// Face `f` is held (centred rest criterion): what it gives its low and high cells at
    /// rest when one of their other faces is open.
    #[inline(always)]
    fn keep_held(&mut self, f: usize, low: f64, high: f64) {
        self.held[f] = true;
        self.rest_low[f] = low;
        self.rest_high[f] = high;
    }

    /// Face `f` lies between two cells at rest and is not held, under the centred criterion:
    /// it passes no mass (and so no tangential momentum), and gives its low and high cells
    /// the driving force at their own thickness, `low` and `high` (`hold::rest_terms`), instead of
    /// its pressure and bed terms (`solver::rp`, "No transport at zero velocity").
    #[inline(always)]
    fn at_rest(&mut self, f: usize, low: f64, high: f64) {
        self.mass[f] = 0.0;
        self.tang[f] = 0.0;
        self.to_low[f] = low;
        self.to_high[f] = high;
    }

    /// Face `f` exchanges nothing (held by friction or a wall).
    #[inline(always)]
    fn clear(&mut self, f: usize) {
        self.mass[f] = 0.0;
        self.to_low[f] = 0.0;
        self.to_high[f] = 0.0;
        self.tang[f] = 0.0;
    }
}

/// ζ of a neighbour as the free surface of a cell of relative surface `zc` sees it: a dry
/// neighbour (H ≤ H_DRY) whose bed is at or above the cell's surface continued to it
/// (`zc + drop`, `drop` the change of ζ along a level surface over one cell: ∓tanθ ΔX̂ to
/// the high and low X neighbours, 0 across) bounds the layer without being part of its
/// surface, so the surface is continued there. The tangential slope of a lake at its
/// shoreline is then its own (zero), not that of the shore; elsewhere nothing changes.
#[inline(always)]
pub(crate) fn surface_seen(z: f64, h: f64, zc: f64, drop: f64) -> f64 {
    let level = zc + drop;
    if h <= H_DRY && z >= level { level } else { z }
}

/// The update's buffers of a row.
#[derive(Clone, Debug, Default)]
pub(crate) struct Work {
    /// Per cell, the wave-speed bound and the speed after the update.
    wave: [Vec<f64>; 2],
    /// The centred rest criterion's face contributions (`centred_terms`).
    centred: [Vec<f64>; 4],
}

/// The centred rest criterion (`RestCriterion::Centred`, module docs of `solver::rp`): the
/// momentum contributions the cells lo..hi of a row receive from their X faces (`xl`: the
/// low-side contribution of faces lo..=hi, `xh` the high-side one) and, in 2D, from the Y
/// faces below (`lh`) and above (`hl`), face-indexed from lo as the face arrays are. A cell
/// with at least one held and at least one open face receives, from each held face, what
/// that face carries at rest; a cell whose faces are all held, or none, receives exactly
/// what the one-sided criterion gives it (exact rest bit for bit).
#[inline(always)]
fn centred_terms<const TWO_D: bool>(
    lo: usize,
    hi: usize,
    xf: &Faces,
    yf: &[Faces; 2],
    [xl, xh, lh, hl]: &mut [Vec<f64>; 4],
) {
    xl.clear();
    xl.extend_from_slice(&xf.to_low[lo..=hi]);
    xh.clear();
    xh.extend_from_slice(&xf.to_high[lo..=hi]);
    lh.clear();
    hl.clear();
    if TWO_D {
        lh.extend_from_slice(&yf[0].to_high[lo..hi]);
        hl.extend_from_slice(&yf[1].to_low[lo..hi]);
    }
    for i in lo..hi {
        let (below, above) = if TWO_D {
            (yf[0].held[i], yf[1].held[i])
        } else {
            (false, false)
        };
        let (left, right) = (xf.held[i], xf.held[i + 1]);
        let any = left || right || below || above;
        let all = left && right && (!TWO_D || (below && above));
        if !any || all {
            continue;
        }
        let q = i - lo;
        if left {
            xh[q] = xf.rest_high[i];
        }
        if right {
            xl[q + 1] = xf.rest_low[i + 1];
        }
        if below {
            lh[q] = yf[0].rest_high[i];
        }
        if above {
            hl[q] = yf[1].rest_low[i];
        }
    }
}

impl Kernel<'_> {
    /// Row `r` of the input (any integer: mapped through the Y boundary).
    #[inline(always)]
    fn row_in<const TWO_D: bool>(&self, r: isize) -> RowIn<'_> {
        let g = self.stage.grid;
        let (jj, flip_y) = if TWO_D {
            map(g.ny, self.stage.bc.y_min, self.stage.bc.y_max, r)
        } else {
            (0, false)
        };
        let span = jj * g.nx..(jj + 1) * g.nx;
        let s = self.stage.input;
        RowIn {
            h: &s.h[span.clone()],
            b: &self.bed[span.clone()],
            qx: &s.qx[span.clone()],
            qy: if TWO_D { &s.qy[span] } else { &[] },
            flip_y,
            lo: self.stage.bc.x_min,
            hi: self.stage.bc.x_max,
            // As `Consts::tan_dxh`.
            drop: self.stage.ph.plane.tan * (g.dx / self.stage.ph.plane.cos),
        }
    }

    /// A ghost row `r` beyond a Y wall (row −1 or −2 below, ny or ny + 1 above) mirrors the
    /// edge rows (`map`); where B̃ rises beyond the wall, its bed continues B̃ linearly
    /// instead, column by column, as `wall_ghosts` does along X (there is no plane's part
    /// across), so that the edge cell feels its whole weight away from the wall.
    #[inline(always)]
    fn continue_y_wall(&self, r: isize, row: &mut Padded) {
        let g = self.stage.grid;
        let ny = g.ny as isize;
        let (edge, inner, m) = if r < 0 && self.stage.bc.y_min == Boundary::Wall {
            (0, 1.min(ny - 1), -r)
        } else if r >= ny && self.stage.bc.y_max == Boundary::Wall {
            (ny - 1, (ny - 2).max(0), r - ny + 1)
        } else {
            return;
        };
        let (e, n) = (edge as usize * g.nx, inner as usize * g.nx);
        let m = m as f64;
        for i in 0..g.nx {
            let db = self.bed[e + i] - self.bed[n + i];
            if db > 0.0 {
                let p = i + G;
                row.b[p] = self.bed[e + i] + m * db;
                row.z[p] = row.h[p] + row.b[p];
            }
        }
    }

    /// Whether the face of stencil `s`, between two cells at rest, is held
    /// (`hold::plane_face_held`, a `wall` or not): its driving slope S_f = (s_n, s_t), its
    /// J_f and J_B̃,f and the round-off allowance of S_f, read from the stencil the same way
    /// on both axes (`Consts::normal_slope`, `Consts::tangential_slope`), and at a shore the
    /// same of the face beyond the wet cell (`hold::Far`).
    #[inline(always)]
    fn held<const TWO_D: bool, const ALONG_X: bool>(
        &self,
        k: &Consts,
        s: &Stencil<Padded, ALONG_X>,
        wall: Wall,
    ) -> bool {
        // Whether the cells have tangential neighbours (not X faces in 1D).
        let across = TWO_D || !ALONG_X;
        // The centred tangential differences at cell n: of ζ as the cell sees it
        // (`surface_seen`: ζ falls by `level` along a level surface towards t = +1), and of B̃.
        let level = k.level_t::<ALONG_X>();
        let dt = |n: isize| {
            if across {
                surface_seen(s.z(n, 1), s.h(n, 1), s.z(n, 0), level)
                    - surface_seen(s.z(n, -1), s.h(n, -1), s.z(n, 0), -level)
            } else {
                0.0
            }
        };
        let dbt = |n: isize| if across { s.b(n, 1) - s.b(n, -1) } else { 0.0 };
        // J = 1 − sinθ ∂Xζ and J_B̃ at the face between cells n and n + 1: ∂X across it on an X
        // face, the mean of its two cells' centred differences along it on a Y face.
        let jacobians = |n: isize| {
            if ALONG_X {
                (
                    1.0 - k.sin * (s.z(n + 1, 0) - s.z(n, 0)) * k.inv_dx,
                    1.0 - k.sin * (s.b(n + 1, 0) - s.b(n, 0)) * k.inv_dx,
                )
            } else {
                let (dz, db) = (0.5 * (dt(n) + dt(n + 1)), 0.5 * (dbt(n) + dbt(n + 1)));
                (1.0 - k.sin * dz * k.inv_2dx, 1.0 - k.sin * db * k.inv_2dx)
            }
        };
        let s_n = |n: isize| k.normal_slope::<ALONG_X>(s.z(n + 1, 0) - s.z(n, 0));
        // The magnitudes S_f is computed from, each weighted as it enters.
        let size = |n: isize| {
            let t = if across {
                (s.z(n, 1).abs() + s.z(n, -1).abs()) * k.inv_2t::<ALONG_X>()
            } else {
                0.0
            };
            s.z(n, 0).abs() * k.inv_n::<ALONG_X>() + t
        };
        let (j, j_b) = jacobians(0);
        let face = PlaneFace {
            h: [s.h(0, 0), s.h(1, 0)],
            s_n: s_n(0),
            s_t: k.tangential_slope::<ALONG_X>(0.5 * (dt(0) + dt(1))),
            j,
            j_b,
            allowance: ROUND_OFF * (size(0) + size(1) + k.tan.abs()),
        };
        // The face beyond the wet cell w, between cells n and n + 1, when the other side is a
        // shore; `outer` is its cell beyond w.
        let far = || {
            let (n, w, outer, low_dry) = if s.h(1, 0) <= H_DRY {
                (-1, 0, -1, true)
            } else {
                (1, 1, 2, false)
            };
            let slope = s_n(n);
            let (j, j_b) = jacobians(n);
            Far {
                s_n: slope,
                s_t: k.tangential_slope::<ALONG_X>(dt(w)),
                j,
                j_b,
                shore: s.h(outer, 0) <= H_DRY && if low_dry { slope <= 0.0 } else { slope >= 0.0 },
            }
        };
        let cone = Cone::at(&self.stage, 0.5 * (face.h[0] + face.h[1]));
        hold::plane_face_held(&cone, wall, &face, far)
    }
}

impl RestCells for Padded {
    #[inline(always)]
    fn at_rest(&self, p: usize) -> bool {
        self.rest[p]
    }

    #[inline(always)]
    fn h(&self, p: usize) -> f64 {
        self.h[p]
    }
}

/// H, ζ and B̃ of the cell (n, t) of a face's stencil (`Stencil::at`).
impl<const ALONG_X: bool> Stencil<'_, Padded, ALONG_X> {
    #[inline(always)]
    fn h(&self, n: isize, t: isize) -> f64 {
        let (r, p) = self.at(n, t);
        r.h[p]
    }

    #[inline(always)]
    fn z(&self, n: isize, t: isize) -> f64 {
        let (r, p) = self.at(n, t);
        r.z[p]
    }

    #[inline(always)]
    fn b(&self, n: isize, t: isize) -> f64 {
        let (r, p) = self.at(n, t);
        r.b[p]
    }
}

impl Rows for Kernel<'_> {
    type Row = Padded;
    type Faces = Faces;
    type Work = Work;
    type Consts = Consts;
    type View<'a>
        = &'a [Padded; RING]
    where
        Self: 'a;

    #[inline(always)]
    fn stage(&self) -> &Stage<'_> {
        &self.stage
    }

    #[inline(always)]
    fn consts(&self) -> Consts {
        Consts::of(&self.stage)
    }

    #[inline(always)]
    fn gather<const TWO_D: bool>(&self, r: isize, row: &mut Padded) {
        row.gather(&self.row_in::<TWO_D>(r));
        if TWO_D {
            self.continue_y_wall(r, row);
        }
    }

    #[inline(always)]
    fn view<'a>(&'a self, rows: &'a [Padded; RING]) -> &'a [Padded; RING] {
        rows
    }

    #[inline(always)]
    fn wet(row: &Padded) -> Span {
        row.wet
    }

    #[inline(always)]
    fn thickness<'a>(row: &'a Padded) -> impl Fn(usize) -> f64 + 'a {
        let h: &[f64] = &row.h;
        move |i| h[i + G]
    }

    /// Dry cells keep the Jacobian of the bed, 1 − sinθ ∂X B̃.
    #[inline(always)]
    fn rest_jacobian<'a>(k: &'a Consts, row: &'a Padded) -> impl Fn(usize) -> f64 + 'a {
        let (z, sin, inv_2dx): (&[f64], f64, f64) = (&row.z, k.sin, k.inv_2dx);
        move |i| 1.0 - sin * (z[i + G + 1] - z[i + G - 1]) * inv_2dx
    }

    /// The faces `at`, X or Y (`FaceRow`): fluxes (`faces`), then each face between two cells
    /// at rest held or not (`Kernel::held`) and settled (`Faces::settle`), with under the
    /// centred criterion what it gives its cells at rest (`hold::rest_terms`). Returns the
    /// outflow rate through the domain's sides.
    #[inline(always)]
    fn faces<const TWO_D: bool, const SECOND: bool, const ALONG_X: bool>(
        &self,
        k: &Consts,
        at: &FaceRow<ALONG_X>,
        rows: &&[Padded; RING],
        out: &mut Faces,
    ) -> f64 {
        let n = at.faces.len();
        let lanes = at.lanes::<SECOND, _>(|r, p| Lane::of(&rows[slot(r)], p..p + n, ALONG_X));
        let (inv_n, rise_n) = (k.inv_n::<ALONG_X>(), k.rise_n::<ALONG_X>());
        faces::<SECOND>(
            n,
            lanes,
            k.gn,
            inv_n,
            rise_n,
            out.out(at.count, at.faces.lo),
        );
        let centred = self.stage.centred;
        if centred {
            out.start_held(at.count, at.faces.lo, at.faces.hi);
        }
        let near = at.near(rows);
        for (f, s) in at.resting(&near) {
            let ((l, pl), (r, pr)) = (s.at(0, 0), s.at(1, 0));
            // A wall holds what presses against it unless the potential rises beyond it
            // (X: `wall_ghosts`, Y: `continue_y_wall`); then the static test decides.
            let rises = if ALONG_X {
                l.rises[(f != 0) as usize]
            } else {
                l.b[pl] != r.b[pr]
            };
            let held = self.held::<TWO_D, ALONG_X>(k, &s, Wall::of(at.on_wall(f), rises));
            let rest = || {
                let stencil = RestStencil {
                    h: [l.h[pl], r.h[pr]],
                    z: [l.z[pl], r.z[pr]],
                    far: [
                        k.normal_slope::<ALONG_X>(l.z[pl] - s.z(-1, 0)),
                        k.normal_slope::<ALONG_X>(s.z(2, 0) - r.z[pr]),
                    ],
                };
                hold::rest_terms(&stencil, k.tan_n::<ALONG_X>(), -rise_n, inv_n, 0.5 * k.gn)
            };
            out.settle(f, held, centred, rest);
        }
        // A wall passes no mass: an exactly mirrored ghost gives none by symmetry (so this
        // changes no bit there), a continued one (a rising potential) would, and so would the
        // round-off of a mirrored potential on an inclined plane.
        for f in at.wall_faces() {
            out.mass[f] = 0.0;
            out.tang[f] = 0.0;
        }
        let len = match (ALONG_X, TWO_D) {
            (true, true) => k.dy,
            (true, false) => 1.0,
            (false, _) => self.stage.grid.dx / self.stage.ph.plane.cos,
        };
        at.outflow(&out.mass, len)
    }

    /// Row `j`'s residual from its faces, the update and the friction projection, into
    /// `out` (this row's slices); `mu` gives μ_b(H, |U|). Only the cells `cells` can
    /// change (every face outside them has two dry sides): the others stay dry and at rest.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn update<const TWO_D: bool, M: Fn(f64, f64) -> (f64, f64)>(
        &self,
        k: &Consts,
        j: usize,
        cells: Span,
        rows: &&[Padded; RING],
        xf: &Faces,
        yf: &[Faces; 2],
        out: RowOut,
        work: &mut Work,
        mu_of: M,
        st: &mut Stats,
    ) {
        let nx = self.stage.grid.nx;
        let ji = j as isize;
        let row = &rows[slot(ji)];
        let RowOut {
            h: oh,
            qx: oqx,
            qy: oqy,
            j: oj,
            c: oc,
            moving: om,
        } = out;
        let (lo, hi) = (cells.lo, cells.hi);
        // ζ of the rows below and above (this row's in 1D, where they are not used).
        let (z_below, z_above) = if TWO_D {
            (&rows[slot(ji - 1)].z, &rows[slot(ji + 1)].z)
        } else {
            (&row.z, &row.z)
        };
        let Work { wave, centred } = work;
        for w in wave.iter_mut() {
            w.resize(nx, 0.0);
        }
        let [wa, ws] = wave;
        let (wa, ws) = (&mut wa[lo..hi], &mut ws[lo..hi]);
        // In 1D the Y faces are not used.
        let (low, high) = (&yf[0], &yf[1]);
        fn y<const TWO_D: bool>(a: &[f64], lo: usize) -> &[f64] {
            if TWO_D { &a[lo..] } else { &[] }
        }
        let (x_to_low, x_to_high, below_to_high, above_to_low) = if self.stage.centred {
            centred_terms::<TWO_D>(lo, hi, xf, yf, centred);
            let [x_to_low, x_to_high, below_to_high, above_to_low] = &*centred;
            (
                &x_to_low[..],
                &x_to_high[..],
                &below_to_high[..],
                &above_to_low[..],
            )
        } else {
            (
                &xf.to_low[lo..],
                &xf.to_high[lo..],
                y::<TWO_D>(&low.to_high, lo),
                y::<TWO_D>(&high.to_low, lo),
            )
        };
        let inp = CellsIn {
            x_mass: &xf.mass[lo..],
            x_to_low,
            x_to_high,
            x_tang: &xf.tang[lo..],
            below_mass: y::<TWO_D>(&low.mass, lo),
            below_to_high,
            above_mass: y::<TWO_D>(&high.mass, lo),
            above_to_low,
            below_tang: y::<TWO_D>(&low.tang, lo),
            above_tang: y::<TWO_D>(&high.tang, lo),
            h_in: &row.h[lo..],
            qx_in: &row.qx[lo..],
            qy_in: &row.qy[lo..],
            z_in: &row.z[lo..],
            b_in: &row.b[lo..],
            z_below: &z_below[lo..],
            z_above: &z_above[lo..],
        };
        let step = StepConsts {
            dt: self.stage.dt,
            rule: self.stage.ph.rule(),
            speed_max: self.stage.speed_max,
            wet_side: self.stage.ph.readings.j_factor == JFactor::WetSide,
        };
        let oqy = if TWO_D { &mut oqy[lo..hi] } else { oqy };
        let outs = [
            &mut oh[lo..hi],
            &mut oqx[lo..hi],
            oqy,
            &mut oj[lo..hi],
            &mut oc[lo..hi],
        ];
        let om = &mut om[lo..hi];
        let negative = match self.stage.needs {
            Needs::BoundAndSpeed => {
                update_cells::<TWO_D, M, NEED_ALL>(k, &step, &inp, outs, om, wa, ws, mu_of)
            }
            Needs::Speed => {
                update_cells::<TWO_D, M, NEED_SPEED>(k, &step, &inp, outs, om, wa, ws, mu_of)
            }
            Needs::Nothing => {
                update_cells::<TWO_D, M, NEED_NOTHING>(k, &step, &inp, outs, om, wa, ws, mu_of)
            }
        };
        st.negative |= negative;
        st.take_bounds(self.stage.needs, wa, ws);
    }
}

/// What `update_cells` reads: one row's face contributions (X faces 0..=nx, and in 2D the
/// Y faces below and above) and its padded cells with the ζ of the rows around it.
struct CellsIn<'a> {
    /// X faces 0..=nx of the row (`FaceOut`): mass flux, what the low and the high cell
    /// receive, tangential flux. Cell i reads faces i (its low face, as the high side) and
    /// i + 1 (its high face, as the low side).
    x_mass: &'a [f64],
    x_to_low: &'a [f64],
    x_to_high: &'a [f64],
    x_tang: &'a [f64],
    /// Y faces below the row (the row is their high side) and above it (their low side),
    /// one per column; empty in 1D.
    below_mass: &'a [f64],
    below_to_high: &'a [f64],
    above_mass: &'a [f64],
    above_to_low: &'a [f64],
    below_tang: &'a [f64],
    above_tang: &'a [f64],
    /// The row's padded input cells (padded index p = i + G): H, qx, qy, ζ, B̃.
    h_in: &'a [f64],
    qx_in: &'a [f64],
    qy_in: &'a [f64],
    z_in: &'a [f64],
    b_in: &'a [f64],
    /// ζ of the padded rows below and above (the centred ∂Yζ of C's slope).
    z_below: &'a [f64],
    z_above: &'a [f64],
}

/// The time step's constants of the update.
struct StepConsts {
    dt: f64,
    rule: Rule,
    speed_max: f64,
    /// J's ∂X taken inside the material beside a dry cell (`JFactor::WetSide`).
    wet_side: bool,
}

/// The residual, update and friction projection of a row of `nx` cells (see
/// `Kernel::update`). Returns whether a cell would become negative. `NEED` says which of the
/// wave bound and the speed are written to `wa`, `ws` (`Needs`). The outputs [H, qx, qy, J,
/// C] come as an array: here that measured 10–20 % faster at second order than separate
/// `&mut` parameters (the general sweep's face loop needs those: `general::sweep::face_loop`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn update_cells<const TWO_D: bool, M: Fn(f64, f64) -> (f64, f64), const NEED: u8>(
    k: &Consts,
    step: &StepConsts,
    inp: &CellsIn,
    [oh, oqx, oqy, oj, oc]: [&mut [f64]; 5],
    om: &mut [u8],
    wa: &mut [f64],
    ws: &mut [f64],
    mu_of: M,
) -> bool {
    let nx = oh.len();
    let CellsIn {
        x_mass,
        x_to_low,
        x_to_high,
        x_tang,
        below_mass,
        below_to_high,
        above_mass,
        above_to_low,
        below_tang,
        above_tang,
        h_in,
        qx_in,
        qy_in,
        z_in,
        b_in,
        z_below,
        z_above,
    } = *inp;
    let StepConsts {
        dt,
        rule,
        speed_max,
        wet_side,
    } = *step;
    // Every array is sliced to the length the loop reads, so that it has no bounds checks
    // (an early exit keeps a loop scalar).
    let w = nx + 2 * G;
    let ny_ = if TWO_D { nx } else { 0 };
    let (x_mass, x_to_low, x_to_high, x_tang) = (
        &x_mass[..nx + 1],
        &x_to_low[..nx + 1],
        &x_to_high[..nx + 1],
        &x_tang[..nx + 1],
    );
    let (below_mass, below_to_high, above_mass, above_to_low, below_tang, above_tang) = (
        &below_mass[..ny_],
        &below_to_high[..ny_],
        &above_mass[..ny_],
        &above_to_low[..ny_],
        &below_tang[..ny_],
        &above_tang[..ny_],
    );
    let (h_in, qx_in, qy_in, z_in, b_in, z_below, z_above) = (
        &h_in[..w],
        &qx_in[..w],
        &qy_in[..w],
        &z_in[..w],
        &b_in[..w],
        &z_below[..w],
        &z_above[..w],
    );
    let oqy = if TWO_D { &mut oqy[..nx] } else { oqy };
    let (oqx, oj, oc, om, wa, ws) = (
        &mut oqx[..nx],
        &mut oj[..nx],
        &mut oc[..nx],
        &mut om[..nx],
        &mut wa[..nx],
        &mut ws[..nx],
    );
    let mut negative = 0u32;
    for i in 0..nx {
        let p = i + G;
        let mut rh = x_mass[i] * k.inv_dxh - x_mass[i + 1] * k.inv_dxh;
        let mut rqx = x_to_high[i] + x_to_low[i + 1];
        let mut rqy = x_tang[i] - x_tang[i + 1];
        if TWO_D {
            // Low face: this cell is its high side; high face: its low side.
            rh = rh + below_mass[i] * k.inv_dy - above_mass[i] * k.inv_dy;
            rqy = rqy + below_to_high[i] + above_to_low[i];
            rqx = rqx + below_tang[i] - above_tang[i];
        }
        let (h, qx, qy) = (h_in[p], qx_in[p], qy_in[p]);
        let hn0 = h + dt * rh;
        // Round-off below zero is zero; anything more makes the step be redone.
        let round_off = hn0 < 0.0 && hn0 > -1e-13 * h.max(1e-3);
        // Counted, not or-ed: an integer sum is a reduction the vectoriser knows.
        negative += ((hn0 < 0.0) & !round_off) as u32;
        let hn = if round_off { 0.0 } else { hn0 };
        let qxs = qx + dt * rqx;
        let qys = if TWO_D { qy + dt * rqy } else { 0.0 };
        let dzx = z_in[p + 1] - z_in[p - 1];
        let dbx = b_in[p + 1] - b_in[p - 1];
        // J's difference of ζ: centred, or with `wet_side` one-sided within the material at a
        // wet/dry neighbour (2 × the half-difference, so that inv_2dx applies), the bed's
        // where both neighbours are dry.
        let dj = if wet_side {
            match (h_in[p - 1] <= H_DRY, h_in[p + 1] <= H_DRY) {
                (false, false) => dzx,
                (false, true) => 2.0 * (z_in[p] - z_in[p - 1]),
                (true, false) => 2.0 * (z_in[p + 1] - z_in[p]),
                (true, true) => dbx,
            }
        } else {
            dzx
        };
        let jac = 1.0 - k.sin * dj * k.inv_2dx;
        let wet = hn > H_DRY;
        let speed_old = if h > H_DRY {
            norm(qx, qy) * (1.0 / h)
        } else {
            0.0
        };
        let (mu, rate) = mu_of(hn, speed_old);
        let s_y = if TWO_D {
            (z_above[p] - z_below[p]) * k.inv_2dy
        } else {
            0.0
        };
        let slope = norm(k.tan + dzx * k.inv_2dxh, s_y);
        let c = rule.factor(&Local {
            j: jac,
            j_b: 1.0 - k.sin * dbx * k.inv_2dx,
            slope,
            mu,
            speed: speed_old,
            speed_max,
        });
        let qn = norm(qxs, qys);
        // Friction, linearly implicit in the speed where it grows with it (module docs,
        // "Friction"): with `rate` = 0 (Coulomb, Pouliquen's Fr ≤ β) the explicit
        // projection, bit for bit.
        let cap = dt * (mu - rate * speed_old) * c * k.gn * hn;
        let f = (1.0 - cap / qn) / (1.0 + dt * c * k.gn * rate);
        let keep = wet && qn > cap;
        let nqx = if keep { qxs * f } else { 0.0 };
        let nqy = if keep { qys * f } else { 0.0 };
        oh[i] = hn;
        oqx[i] = nqx;
        if TWO_D {
            oqy[i] = nqy;
        }
        oj[i] = jac;
        oc[i] = if wet { c } else { 1.0 };
        // Moving: momentum, or a thickness that changed (mass crossed a face).
        om[i] = (nqx != 0.0 || nqy != 0.0 || hn != h) as u8;
        if NEED == NEED_NOTHING {
            continue;
        }
        let inv_h = 1.0 / hn;
        let (u, v) = (nqx * inv_h, nqy * inv_h);
        if NEED == NEED_ALL {
            let cw = (k.gn * hn).sqrt();
            let a = if TWO_D {
                (u.abs() + cw) * k.inv_dxh + (v.abs() + cw) * k.inv_dy
            } else {
                (u.abs() + cw) * k.inv_dxh
            };
            wa[i] = if wet { a } else { 0.0 };
        }
        ws[i] = if wet { norm(u, v) } else { 0.0 };
    }
    negative > 0
}

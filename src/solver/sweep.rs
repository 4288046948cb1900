//! The sweep driver that runs a stage of any model: bands of whole rows in parallel, each
//! band swept in order with a ring of padded input rows, so that every face is computed once
//! and nothing round-trips through a whole-grid buffer. Like Clawpack's stepper, which is
//! passed a Riemann solver and knows nothing of it, the driver knows nothing of the
//! equations: a model implements [`Rows`] (gather a row, a row of faces, the cell update of a
//! row) and the driver calls it. A row of faces is one type for both axes ([`FaceRow`]: the X
//! faces of a row, or the Y faces between two rows), and a face's cells are read by their
//! steps along its normal and across it ([`Stencil`]), so that each model writes its face
//! kernel once for X and Y: the axes are a const parameter, not a second copy.
//!
//! For a band starting at row j0 the driver keeps rows j − 2..=j + 2 around the current row
//! j in the ring (the second-order stencil of the faces of rows j and j + 1, and the wet
//! cells of row j + 1), and for each row: gathers row j + 2, computes the Y faces above row
//! j (those below were computed for the previous row), the X faces of row j, and the update
//! of row j. Only the cells with a wet cell among themselves and their four neighbours are
//! handed to the model ([`active_columns`]); the others provably stay dry and at rest.
//!
//! The order (first or second), the friction law's μ (constant for Coulomb) and the CPU's
//! vector width (AVX2, checked at run time) are chosen once per band and passed down as
//! const and generic parameters, so that the model's loops are compiled once per case and
//! vectorised: this changes no result, since vector square roots and divisions are
//! correctly rounded like scalar ones and no operation is fused.
//!
//! # Index convention
//!
//! ```text
//!              ghosts │          cells of row j           │ ghosts
//!   padded p:   0   1 │  2     3     …     nx     nx + 1  │ nx + 2  nx + 3
//!   column i:  −2  −1 │  0     1     …   nx − 2   nx − 1  │  nx     nx + 1     (i = p − G)
//!   X face f:         0     1     2    …        nx − 1     nx
//!
//!   X face f lies between columns f − 1 and f (padded f + 1 and f + 2): cell i has its
//!   low face i and its high face i + 1 (faces 0..=nx of a row).
//!   Y face (fj, i) lies between rows fj − 1 and fj in column i (fj in 0..=ny): row j has
//!   the Y faces (j, ·) below it and (j + 1, ·) above it, `yf[0]` and `yf[1]` of its update.
//!   Rows j − 2..=j + 2 sit in the ring at `slot(r)`; rows beyond the domain are mapped
//!   through its Y sides (`grid::map`) as columns beyond it are through its X sides.
//!   A face's low side is L and its high side R; at second order the stencil of a face is
//!   (LL, L, R, RR), the outer cells reaching the ghosts.
//!
//!   Stencil::at(n, t), n along the normal, t across:    X face f of row j   Y face (fj, i)
//!        (0, 0) L      (1, 0) R                         (j, f + 1)          (fj − 1, i + G)
//!        (−1, 0) LL    (2, 0) RR                        (j, f), (j, f + 3)  (fj − 2, ·), (fj + 1, ·)
//!        (n, ±1) the tangential neighbours of cell n    rows j ± 1          columns ± 1
//! ```
//!
//! # One vocabulary for both models
//!
//! `rp::sweep` and `general::sweep` name their parts alike: `Padded` (a row of the state
//! mapped through the boundaries, `G` ghost cells a side), `Lane` (one face's stencil, along
//! X or along Y), `reconstruct` and `Recon` (a face's limited reconstruction and its
//! result), `Faces` (a row of faces: fluxes, held flags, rest terms), `faces` (a
//! `FaceRow`'s fluxes and holds, one function for both axes), `held` (a face's hold from its
//! `Stencil`), `CellsIn` (what a row's update reads). The general model's `RowView` adds to its `Padded` the bed
//! geometry padded once per solver (`PaddedTopo`), and its `Swept` pairs its kernel with it.
//!
//! Also here, shared by the models' row buffers: [`Span`] (a range of columns),
//! [`pad_row`] (a row with `G` ghost cells a side mapped through the X boundaries) and
//! [`RowOut`] (a band's or a row's slices of the stage's outputs).

use rayon::prelude::*;

use super::grid::{Boundaries, Boundary, Grid, map};
use super::stage::{Out, Stage, Stats};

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
    /// The whole of a 1D stage's output as one row (qy empty).
    pub(crate) fn whole_1d(out: Out<'a>) -> RowOut<'a> {
        RowOut {
            h: &mut out.state.h,
            qx: &mut out.state.qx,
            qy: &mut [],
            j: out.j,
            c: out.c,
            moving: out.moving,
        }
    }

    /// A 2D stage's output in pieces of `chunk` cells (whole rows), in parallel.
    pub(crate) fn par_chunks(
        out: Out<'a>,
        chunk: usize,
    ) -> impl IndexedParallelIterator<Item = RowOut<'a>> {
        (
            out.state.par_rows_mut(chunk),
            out.j.par_chunks_mut(chunk),
            out.c.par_chunks_mut(chunk),
            out.moving.par_chunks_mut(chunk),
        )
            .into_par_iter()
            .map(|((h, qx, qy), j, c, moving)| RowOut {
                h,
                qx,
                qy,
                j,
                c,
                moving,
            })
    }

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
    if !grid.is_2d() {
        scratch.resize_with(1, Default::default);
        return band(false, 0, RowOut::whole_1d(out), &mut scratch[0]);
    }
    let rows = ny
        .div_ceil(2 * rayon::current_num_threads())
        .max(MIN_BAND_ROWS);
    scratch.resize_with(ny.div_ceil(rows), Default::default);
    RowOut::par_chunks(out, rows * nx)
        .zip(scratch.par_iter_mut())
        .enumerate()
        .map(|(b, (o, sc))| band(true, b * rows, o, sc))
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

    #[inline(always)]
    pub(crate) fn contains(self, i: usize) -> bool {
        self.lo <= i && i < self.hi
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
        let (ii, flip) = map(nx, lo, hi, p as isize - G as isize);
        dst[p] = if reverse && flip { -src[ii] } else { src[ii] };
    }
}

/// A row of faces as a model's face kernel walks it, one type for both axes: with `ALONG_X`
/// the X faces of a row (normal X), otherwise the Y faces between two rows (normal Y). It
/// says which faces, where their cells lie in the ring, and which of them lie on the
/// domain's sides; each face's cells are read through its [`Stencil`]. Face f's low cell L
/// lies in ring row `low_row`, at padded column f + 1 for an X face and f + G for a Y face
/// (the index convention above).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FaceRow<const ALONG_X: bool> {
    /// The faces, as indices into the row's face arrays (X: faces cells.lo..=cells.hi of
    /// 0..=nx; Y: columns).
    pub faces: Span,
    /// How many faces a whole row has (nx + 1 along X, nx along Y): the face arrays' length.
    pub count: usize,
    /// The ring row of the faces' low cells: the row j of X faces, row fj − 1 below Y faces.
    pub low_row: isize,
    /// Those of `faces` on the domain's low and on its high side: X faces 0 and nx where
    /// `faces` holds them; all the Y faces of row fj = 0 or fj = ny.
    pub sides: [Span; 2],
    /// Whether the low and the high side is a wall.
    pub walls: [bool; 2],
}

impl FaceRow<true> {
    /// The X faces of row `j` that touch its cells `cells` (faces cells.lo..=cells.hi).
    pub(crate) fn x(grid: &Grid, bc: &Boundaries, j: usize, cells: Span) -> Self {
        let nx = grid.nx;
        let faces = Span {
            lo: cells.lo,
            hi: cells.hi + 1,
        };
        let only = |f: usize| {
            if faces.contains(f) {
                Span { lo: f, hi: f + 1 }
            } else {
                Span::EMPTY
            }
        };
        FaceRow {
            faces,
            count: nx + 1,
            low_row: j as isize,
            sides: [only(0), only(nx)],
            walls: [bc.x_min == Boundary::Wall, bc.x_max == Boundary::Wall],
        }
    }
}

impl FaceRow<false> {
    /// The Y faces between rows `fj − 1` and `fj` (`fj` in 0..=ny) in columns `cols`.
    pub(crate) fn y(grid: &Grid, bc: &Boundaries, fj: usize, cols: Span) -> Self {
        let all_if = |side: bool| if side { cols } else { Span::EMPTY };
        FaceRow {
            faces: cols,
            count: grid.nx,
            low_row: fj as isize - 1,
            sides: [all_if(fj == 0), all_if(fj == grid.ny)],
            walls: [bc.y_min == Boundary::Wall, bc.y_max == Boundary::Wall],
        }
    }
}

impl<const ALONG_X: bool> FaceRow<ALONG_X> {
    /// The ring row and the padded column of the first face's cell `n` steps along the
    /// normal from its low cell (−1: LL, 0: L, 1: R, 2: RR): where a lane of the face loop
    /// starts.
    #[inline(always)]
    fn lane_start(&self, n: isize) -> (isize, usize) {
        if ALONG_X {
            (self.low_row, (self.faces.lo + 1).wrapping_add_signed(n))
        } else {
            (self.low_row + n, self.faces.lo + G)
        }
    }

    /// The face loop's four lanes (LL, L, R, RR), `lane(row, column)` making one from its
    /// ring row and first padded column; at first order (L, L, R, R), the outer ones unread.
    #[inline(always)]
    pub(crate) fn lanes<const SECOND: bool, L>(&self, lane: impl Fn(isize, usize) -> L) -> [L; 4] {
        let at = |n: isize| {
            let (r, p) = self.lane_start(n);
            lane(r, p)
        };
        if SECOND {
            [at(-1), at(0), at(1), at(2)]
        } else {
            [at(0), at(0), at(1), at(1)]
        }
    }

    /// The ring rows the faces' stencils read, `near[m + 1]` holding row `low_row + m`
    /// (m in −1..=2: the tangential neighbours of X faces, the normal stencil of Y faces).
    #[inline(always)]
    pub(crate) fn near<'a, R>(&self, rows: &'a [R; RING]) -> [&'a R; 4] {
        std::array::from_fn(|m| &rows[slot(self.low_row + m as isize - 1)])
    }

    /// The stencil of face `f`, over the rows `near` (`FaceRow::near`).
    #[inline(always)]
    pub(crate) fn stencil<'a, R>(&self, near: &'a [&'a R; 4], f: usize) -> Stencil<'a, R, ALONG_X> {
        Stencil {
            near,
            p: if ALONG_X { f + 1 } else { f + G },
        }
    }

    /// The faces the hold tests, with their stencils: those between two cells at rest
    /// (momentum exactly zero) with material on at least one side.
    #[inline(always)]
    pub(crate) fn resting<'a, R: RestCells>(
        &self,
        near: &'a [&'a R; 4],
    ) -> impl Iterator<Item = (usize, Stencil<'a, R, ALONG_X>)> + 'a {
        let at = *self;
        (self.faces.lo..self.faces.hi).filter_map(move |f| {
            let s = at.stencil(near, f);
            let ((l, pl), (r, pr)) = (s.at(0, 0), s.at(1, 0));
            let held_able = l.at_rest(pl) && r.at_rest(pr) && !(l.h(pl) <= 0.0 && r.h(pr) <= 0.0);
            held_able.then_some((f, s))
        })
    }

    /// Whether face `f` is on a side of the domain that is a wall.
    #[inline(always)]
    pub(crate) fn on_wall(&self, f: usize) -> bool {
        (self.walls[0] && self.sides[0].contains(f)) || (self.walls[1] && self.sides[1].contains(f))
    }

    /// The faces on a side of the domain that is a wall.
    #[inline(always)]
    pub(crate) fn wall_faces(&self) -> impl Iterator<Item = usize> {
        let wall = |s: usize| {
            if self.walls[s] {
                self.sides[s]
            } else {
                Span::EMPTY
            }
        };
        let (low, high) = (wall(0), wall(1));
        (low.lo..low.hi).chain(high.lo..high.hi)
    }

    /// The rate of mass leaving the domain through these faces, of mass flux `mass`
    /// (face-indexed, low to high) and length `len`.
    #[inline(always)]
    pub(crate) fn outflow(&self, mass: &[f64], len: f64) -> f64 {
        let mut outflow = 0.0;
        for &m in &mass[self.sides[0].lo..self.sides[0].hi] {
            outflow -= m * len;
        }
        for &m in &mass[self.sides[1].lo..self.sides[1].hi] {
            outflow += m * len;
        }
        outflow
    }
}

/// What [`FaceRow::resting`] reads of a padded row: whether a cell's momentum is exactly
/// zero, and its thickness.
pub(crate) trait RestCells {
    fn at_rest(&self, p: usize) -> bool;
    fn h(&self, p: usize) -> f64;
}

/// The cells around one face of a [`FaceRow`], by their steps from its low cell L: `n`
/// along the face's normal (−1: LL, 0: L, 1: R, 2: RR) and `t` across it (±1: the
/// tangential neighbours). The hold of both axes reads its stencil through it, so that X
/// and Y faces are one piece of code with the axes named, not swapped by hand.
pub(crate) struct Stencil<'a, R, const ALONG_X: bool> {
    near: &'a [&'a R; 4],
    /// The padded column of L.
    p: usize,
}

impl<'a, R, const ALONG_X: bool> Stencil<'a, R, ALONG_X> {
    /// The row and the padded column of the cell `n` steps along the normal from L and `t`
    /// across.
    #[inline(always)]
    pub(crate) fn at(&self, n: isize, t: isize) -> (&'a R, usize) {
        if ALONG_X {
            (self.near[(t + 1) as usize], self.p.wrapping_add_signed(n))
        } else {
            (self.near[(n + 1) as usize], self.p.wrapping_add_signed(t))
        }
    }
}

/// Padded rows a band keeps: the second-order stencil of row j reaches rows j − 2..=j + 2.
pub(crate) const RING: usize = 5;

/// Ring slot of row `r`.
#[inline(always)]
pub(crate) fn slot(r: isize) -> usize {
    r.rem_euclid(RING as isize) as usize
}

/// What a model gives the sweep driver: its row buffers and the four operations on them.
/// Each operation works on the rows of the ring (`rows[slot(r)]` holds row r) and only on
/// the columns it is given; `TWO_D` and `SECOND` are the grid's dimension and the order.
pub(crate) trait Rows: Sync {
    /// One row of the input, mapped through the boundaries and padded with `G` ghost cells.
    type Row: Default + Send + std::fmt::Debug;
    /// What a row of faces gives the cells on its two sides.
    type Faces: Default + Send + std::fmt::Debug;
    /// The update's buffers for one row.
    type Work: Default + Send + std::fmt::Debug;
    /// Constants of a stage, computed once per band.
    type Consts;
    /// The ring as the operations read it, made once per row after its gather.
    type View<'a>
    where
        Self: 'a;

    /// What the stage reads.
    fn stage(&self) -> &Stage<'_>;
    fn consts(&self) -> Self::Consts;
    /// Fills `row` with row `r` of the input (any integer: mapped through the Y boundary).
    fn gather<const TWO_D: bool>(&self, r: isize, row: &mut Self::Row);
    /// The ring's rows as the operations read them.
    fn view<'a>(&'a self, rows: &'a [Self::Row; RING]) -> Self::View<'a>;
    /// The padded cells of a row from the first to the last with H > 0.
    fn wet(row: &Self::Row) -> Span;
    /// The faces `at` (the X faces of a row or the Y faces between two rows, [`FaceRow`]):
    /// their fluxes, then the hold of those between two cells at rest; returns the outflow
    /// rate through the domain's sides. Y faces come with `TWO_D` true.
    fn faces<const TWO_D: bool, const SECOND: bool, const ALONG_X: bool>(
        &self,
        k: &Self::Consts,
        at: &FaceRow<ALONG_X>,
        rows: &Self::View<'_>,
        out: &mut Self::Faces,
    ) -> f64;
    /// H of a padded row, by column (the closures hold the row's slices, so that the loop
    /// over the dry cells reads them without reloading them from the row).
    fn thickness<'a>(row: &'a Self::Row) -> impl Fn(usize) -> f64 + 'a;
    /// J of a dry cell at rest in a column of a row (the bed's own).
    fn rest_jacobian<'a>(k: &'a Self::Consts, row: &'a Self::Row) -> impl Fn(usize) -> f64 + 'a;
    /// Row `j`'s residual from its X faces `xf` and the Y faces below and above it `yf`,
    /// the update and the friction projection into `out` (this row's slices), `mu_of`
    /// giving μ_b(H, |U|) and its rate ∂μ_b/∂|U| (`FrictionLaw::mu_and_rate`), for the cells `cells` (not empty); the driver has written the
    /// others, which stay dry and at rest.
    #[allow(clippy::too_many_arguments)]
    fn update<const TWO_D: bool, M: Fn(f64, f64) -> (f64, f64)>(
        &self,
        k: &Self::Consts,
        j: usize,
        cells: Span,
        rows: &Self::View<'_>,
        xf: &Self::Faces,
        yf: &[Self::Faces; 2],
        out: RowOut,
        work: &mut Self::Work,
        mu_of: M,
        st: &mut Stats,
    );
}

/// A band's buffers, kept between stages (the model holds one per band): the ring of
/// padded rows `R`, the faces `F` of the current row (X) and below and above it (Y), and the
/// update's buffers `W`.
#[derive(Debug, Default)]
pub(crate) struct Band<R, F, W> {
    rows: [R; RING],
    xf: F,
    yf: [F; 2],
    work: W,
}

/// The band buffers of model `K`.
pub(crate) type BandOf<K> = Band<<K as Rows>::Row, <K as Rows>::Faces, <K as Rows>::Work>;

/// Buffers a step rebuilds whenever they do not fit (the sweeps' band buffers, the padded bed
/// geometry): a cloned solver starts with empty ones rather than copying them, since the
/// visualiser clones its runs for every snapshot it shows (12 MB of padded geometry on a
/// 512 × 512 general-topography grid).
#[derive(Debug, Default)]
pub(crate) struct Cache<T>(pub T);

impl<T: Default> Clone for Cache<T> {
    fn clone(&self) -> Self {
        Cache(T::default())
    }
}

/// Runs a stage of model `k` over the whole grid: bands of rows in parallel.
pub(crate) fn run<K: Rows>(k: &K, out: Out<'_>, bands: &mut Vec<BandOf<K>>) -> Stats {
    sweep_bands(k.stage().grid, out, bands, |two_d, j0, o, b| {
        if two_d {
            band_any::<K, true>(k, j0, o, b)
        } else {
            band_any::<K, false>(k, j0, o, b)
        }
    })
}

/// `band` with the widest vector instructions the CPU has (checked once per process; the
/// results are the same bit for bit).
#[inline(always)]
fn band_any<K: Rows, const TWO_D: bool>(k: &K, j0: usize, out: RowOut, b: &mut BandOf<K>) -> Stats {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        return unsafe { band_avx2::<K, TWO_D>(k, j0, out, b) };
    }
    band_order::<K, TWO_D>(k, j0, out, b)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn band_avx2<K: Rows, const TWO_D: bool>(
    k: &K,
    j0: usize,
    out: RowOut,
    b: &mut BandOf<K>,
) -> Stats {
    band_order::<K, TWO_D>(k, j0, out, b)
}

/// `band` for the scheme's order and friction law.
#[inline(always)]
fn band_order<K: Rows, const TWO_D: bool>(
    k: &K,
    j0: usize,
    out: RowOut,
    b: &mut BandOf<K>,
) -> Stats {
    let s = k.stage();
    let g = s.ph.g;
    let friction = s.ph.friction;
    match (s.second, s.coulomb_mu) {
        (true, Some(m)) => band::<K, TWO_D, true, _>(k, j0, out, b, move |_, _| (m, 0.0)),
        (false, Some(m)) => band::<K, TWO_D, false, _>(k, j0, out, b, move |_, _| (m, 0.0)),
        (true, None) => {
            band::<K, TWO_D, true, _>(k, j0, out, b, move |h, u| friction.mu_and_rate(h, u, g))
        }
        (false, None) => {
            band::<K, TWO_D, false, _>(k, j0, out, b, move |h, u| friction.mu_and_rate(h, u, g))
        }
    }
}

/// The cells of row `j` that can change in this stage: those with a wet cell among
/// themselves and their four neighbours (rows j − 1..=j + 1 must be in the ring).
#[inline(always)]
fn active<K: Rows, const TWO_D: bool>(rows: &[K::Row; RING], j: isize, nx: usize) -> Span {
    let w = if TWO_D {
        K::wet(&rows[slot(j - 1)])
            .hull(K::wet(&rows[slot(j)]))
            .hull(K::wet(&rows[slot(j + 1)]))
    } else {
        K::wet(&rows[slot(j)])
    };
    active_columns(w, nx)
}

/// One stage on the rows j0.. of `out` (a band of whole rows), sweeping them in order with
/// the ring of padded rows: each row's X faces, and each Y face once.
#[inline(always)]
fn band<K: Rows, const TWO_D: bool, const SECOND: bool, M: Fn(f64, f64) -> (f64, f64) + Copy>(
    k: &K,
    j0: usize,
    out: RowOut,
    b: &mut BandOf<K>,
    mu_of: M,
) -> Stats {
    let c = k.consts();
    let nx = k.stage().grid.nx;
    let n_rows = out.h.len() / nx;
    let mut st = Stats::default();
    let Band { rows, xf, yf, work } = b;
    let j0i = j0 as isize;
    let mut cells;
    if TWO_D {
        for r in j0i - 2..j0i + 2 {
            k.gather::<true>(r, &mut rows[slot(r)]);
        }
        let below = active::<K, true>(rows, j0i - 1, nx);
        cells = active::<K, true>(rows, j0i, nx);
        let v = k.view(rows);
        let (grid, bc) = (k.stage().grid, &k.stage().bc);
        let at = FaceRow::y(grid, bc, j0, below.hull(cells));
        st.outflow_rate += k.faces::<true, SECOND, false>(&c, &at, &v, &mut yf[0]);
    } else {
        k.gather::<false>(0, &mut rows[slot(0)]);
        cells = active::<K, false>(rows, 0, nx);
    }
    let mut out = out;
    for j in j0..j0 + n_rows {
        let ji = j as isize;
        let mut above = Span::EMPTY;
        if TWO_D {
            k.gather::<true>(ji + 2, &mut rows[slot(ji + 2)]);
            above = active::<K, true>(rows, ji + 1, nx);
        }
        let v = k.view(rows);
        if TWO_D {
            let (grid, bc) = (k.stage().grid, &k.stage().bc);
            let at = FaceRow::y(grid, bc, j + 1, cells.hull(above));
            st.outflow_rate += k.faces::<true, SECOND, false>(&c, &at, &v, &mut yf[1]);
        }
        if !cells.is_empty() {
            let (grid, bc) = (k.stage().grid, &k.stage().bc);
            let at = FaceRow::x(grid, bc, j, cells);
            st.outflow_rate += k.faces::<TWO_D, SECOND, true>(&c, &at, &v, xf);
        }
        let (this, rest) = out.split(nx);
        let row = &rows[slot(ji)];
        let RowOut {
            h,
            qx,
            qy,
            j: jac,
            c: corr,
            moving,
        } = this;
        rest_outside::<TWO_D>(
            cells,
            [&mut *h, &mut *qx, &mut *qy, &mut *jac, &mut *corr],
            moving,
            K::thickness(row),
            K::rest_jacobian(&c, row),
        );
        if !cells.is_empty() {
            let this = RowOut {
                h,
                qx,
                qy,
                j: jac,
                c: corr,
                moving,
            };
            k.update::<TWO_D, M>(&c, j, cells, &v, xf, yf, this, work, mu_of, &mut st);
        }
        out = rest;
        if TWO_D {
            yf.swap(0, 1);
            cells = above;
        }
    }
    st
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row type that only says where it is: `rows[slot(r)]` holds `r`.
    /// The (row, padded index) that `s` reads `n` steps along the normal, `t` across.
    fn cell<const ALONG_X: bool>(
        s: &Stencil<'_, isize, ALONG_X>,
        n: isize,
        t: isize,
    ) -> (isize, usize) {
        let (r, p) = s.at(n, t);
        (*r, p)
    }

    fn ring() -> [isize; RING] {
        let mut rows = [0; RING];
        for r in -2..3 {
            rows[slot(r)] = r;
        }
        rows
    }

    /// The stencil reads the cells the index convention names, on both axes: an X face's
    /// normal runs along its row, a Y face's across the rows.
    #[test]
    fn a_face_stencil_reads_its_cells_along_and_across_the_normal() {
        let rows = ring();
        let x = FaceRow::<true> {
            faces: Span { lo: 3, hi: 6 },
            count: 11,
            low_row: 0,
            sides: [Span::EMPTY; 2],
            walls: [false; 2],
        };
        let near = x.near(&rows);
        let s = x.stencil(&near, 4);
        let at = |n, t| cell(&s, n, t);
        // X face 4 lies between columns 3 and 4: padded 5 and 6.
        assert_eq!(
            [at(0, 0), at(1, 0), at(-1, 0), at(2, 0)],
            [(0, 5), (0, 6), (0, 4), (0, 7)]
        );
        assert_eq!([at(0, 1), at(1, -1)], [(1, 5), (-1, 6)]);
        assert_eq!(
            x.lanes::<true, _>(|r, p| (r, p)),
            [(0, 3), (0, 4), (0, 5), (0, 6)]
        );
        assert_eq!(
            x.lanes::<false, _>(|r, p| (r, p)),
            [(0, 4), (0, 4), (0, 5), (0, 5)]
        );
        let y = FaceRow::<false> {
            faces: x.faces,
            count: 10,
            low_row: -1,
            sides: x.sides,
            walls: x.walls,
        };
        let near = y.near(&rows);
        let s = y.stencil(&near, 4);
        let at = |n, t| cell(&s, n, t);
        // Y face (0, 4) lies between rows −1 and 0 in column 4: padded 6.
        assert_eq!(
            [at(0, 0), at(1, 0), at(-1, 0), at(2, 0)],
            [(-1, 6), (0, 6), (-2, 6), (1, 6)]
        );
        assert_eq!([at(0, 1), at(1, -1)], [(-1, 7), (0, 5)]);
        assert_eq!(
            y.lanes::<true, _>(|r, p| (r, p)),
            [(-2, 5), (-1, 5), (0, 5), (1, 5)]
        );
    }

    /// The faces on the domain's sides: an X row's first and last face, where it holds
    /// them; a Y row's every face when it is the first or the last; walls pass nothing out,
    /// the others the mass that crosses them (out at the high side, in at the low one).
    #[test]
    fn the_sides_of_a_row_of_faces_and_what_leaves_through_them() {
        let grid = Grid::plane((0.0, 1.0), (0.0, 1.0), 4, 3);
        let bc = Boundaries {
            x_min: Boundary::Wall,
            x_max: Boundary::Open,
            y_min: Boundary::Open,
            y_max: Boundary::Open,
        };
        let x = FaceRow::x(&grid, &bc, 1, Span { lo: 0, hi: 4 });
        assert_eq!(x.faces, Span { lo: 0, hi: 5 });
        assert_eq!(x.sides, [Span { lo: 0, hi: 1 }, Span { lo: 4, hi: 5 }]);
        assert!(x.on_wall(0) && !x.on_wall(1) && !x.on_wall(4));
        assert_eq!(x.wall_faces().collect::<Vec<_>>(), vec![0]);
        let mass = [1.0, 9.0, 9.0, 9.0, 2.0];
        assert_eq!(x.outflow(&mass, 0.5), -0.5 + 1.0);
        let inner = FaceRow::x(&grid, &bc, 1, Span { lo: 1, hi: 3 });
        assert_eq!(inner.sides, [Span::EMPTY; 2]);
        assert_eq!(inner.outflow(&mass, 0.5), 0.0);
        let top = FaceRow::y(&grid, &bc, 3, Span { lo: 1, hi: 3 });
        assert_eq!(top.low_row, 2);
        assert_eq!(top.sides, [Span::EMPTY, Span { lo: 1, hi: 3 }]);
        assert!(!top.on_wall(1));
        assert_eq!(top.outflow(&[0.0, 1.0, 2.0, 0.0], 0.25), 0.75);
        let middle = FaceRow::y(&grid, &bc, 2, Span { lo: 0, hi: 4 });
        assert_eq!(middle.sides, [Span::EMPTY; 2]);
    }
}

//! Heun's scheme (SSP-RK2) closes a step with the average of the initial state and the
//! second stage, U^{n+1} = (U^n + U^(2))/2, and the wave-speed bound and largest speed of
//! the result, which give the next time step and |U|max. The average is the same for every
//! model; the bound is each model's ([`CellBound`]), computed in the same loop.
//!
//! **Cells at rest.** A wet cell whose momentum is zero after both stages (friction held it
//! at each) ends the step at rest: its average momentum is zero, not half its initial
//! one. Without this, Heun's average keeps half the initial momentum of a cell that the
//! friction projection stopped; it then halves step after step and never reaches zero, and
//! a cell not exactly at rest has no held faces, so a deposit would never come to rest and
//! its numerical diffusion would make it creep. A cell the second stage stops after a
//! moving first stage keeps the average (it stops at the next step, when its first stage
//! stops it). A cell that the average leaves dry (H ≤ H_DRY) has no momentum either, as
//! after a stage. The stages' momenta come as [`Stages`].

use rayon::prelude::*;

use super::H_DRY;
use super::grid::Grid;
use super::params::Physics;
use super::stage::max_of;
use super::state::State;

/// A model's part of Heun's average: the average of a chunk of a row with the model's
/// wave-speed bound, through [`average_cells`].
pub(crate) trait CellBound: Sync {
    /// Averages the cells of `chunk` (`out = (out + stage2)/2`, cells at rest after both
    /// stages at rest), sets their moving flags, and writes their wave bound and speed (0
    /// when dry).
    fn average_chunk<const TWO_D: bool>(&self, grid: &Grid, ph: &Physics, chunk: Chunk<'_>);
}

/// What the average reads of the two stages: H, qx, qy of the second, qx, qy of the first
/// (qy empty in 1D).
pub(crate) type Stages<'a> = [&'a [f64]; 5];

/// A piece of a row that a model averages: its first cell's linear index `k0`, the initial
/// state's H, qx, qy (`out`, averaged in place), the stages' values, the moving flags `m`
/// and, per cell, the wave bound and speed `w` the average writes.
pub(crate) struct Chunk<'a> {
    pub k0: usize,
    pub out: [&'a mut [f64]; 3],
    pub stages: Stages<'a>,
    pub m: &'a mut [u8],
    pub w: [&'a mut [f64]; 2],
}

/// Heun's average `state = (state + stage2) / 2` (cells that friction held at both stages at
/// rest, module docs), with the moving flags and the wave-speed bound of the result (rows in
/// parallel in 2D): (amax, max speed).
pub(crate) fn average<B: CellBound>(
    grid: &Grid,
    ph: &Physics,
    model: &B,
    state: &mut State,
    stage1: &State,
    stage2: &State,
    moving: &mut [u8],
) -> (f64, f64) {
    let nx = grid.nx;
    let two_d = grid.is_2d();
    let cx = Context { grid, ph, model };
    if !two_d {
        return row_any(
            cx,
            Row {
                j: 0,
                out: [&mut state.h, &mut state.qx, &mut []],
                stages: [&stage2.h, &stage2.qx, &[], &stage1.qx, &[]],
                m: moving,
            },
        );
    }
    (
        state.par_rows_mut(nx),
        stage2.par_rows(nx),
        stage1.qx.par_chunks(nx),
        stage1.qy.par_chunks(nx),
        moving.par_chunks_mut(nx),
    )
        .into_par_iter()
        .enumerate()
        .map(|(j, ((h, qx, qy), (h2, qx2, qy2), qx1, qy1, m))| {
            row_any(
                cx,
                Row {
                    j,
                    out: [h, qx, qy],
                    stages: [h2, qx2, qy2, qx1, qy1],
                    m,
                },
            )
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)))
}

/// What the average of every row reads: the grid, the physics and the model's bound.
struct Context<'a, B> {
    grid: &'a Grid,
    ph: &'a Physics,
    model: &'a B,
}

// By hand: a derive would ask `B: Copy` of the model, which only the references need.
impl<B> Clone for Context<'_, B> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<B> Copy for Context<'_, B> {}

/// One row of the average: its index j, its H, qx, qy (the initial state, averaged in
/// place), the stages' values and its moving flags.
struct Row<'a> {
    j: usize,
    out: [&'a mut [f64]; 3],
    stages: Stages<'a>,
    m: &'a mut [u8],
}

/// `row` with AVX2 when the CPU has it (bit-identical results).
fn row_any<B: CellBound>(cx: Context<'_, B>, r: Row<'_>) -> (f64, f64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        return unsafe { row_avx2(cx, r) };
    }
    row(cx, r)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn row_avx2<B: CellBound>(cx: Context<'_, B>, r: Row<'_>) -> (f64, f64) {
    row(cx, r)
}

/// Heun's average of row `j` and its bound, in chunks whose bounds are reduced after each.
#[inline(always)]
fn row<B: CellBound>(cx: Context<'_, B>, r: Row<'_>) -> (f64, f64) {
    let Context { grid, ph, model } = cx;
    let Row {
        j,
        out: [h, qx, qy],
        stages: [h2, qx2, qy2, qx1, qy1],
        m,
    } = r;
    const CHUNK: usize = 256;
    let nx = h.len();
    let two_d = !qy.is_empty();
    let (mut amax, mut smax) = (0.0f64, 0.0f64);
    let (mut wa, mut ws) = ([0.0f64; CHUNK], [0.0f64; CHUNK]);
    let mut lo = 0;
    while lo < nx {
        let n = CHUNK.min(nx - lo);
        let hi = lo + n;
        let (h, qx, h2, qx2, qx1, m) = (
            &mut h[lo..hi],
            &mut qx[lo..hi],
            &h2[lo..hi],
            &qx2[lo..hi],
            &qx1[lo..hi],
            &mut m[lo..hi],
        );
        let (qy, qy2, qy1) = if two_d {
            (&mut qy[lo..hi], &qy2[lo..hi], &qy1[lo..hi])
        } else {
            (&mut [][..], &[][..], &[][..])
        };
        let (wa, ws) = (&mut wa[..n], &mut ws[..n]);
        let chunk = Chunk {
            k0: j * grid.nx + lo,
            out: [h, qx, qy],
            stages: [h2, qx2, qy2, qx1, qy1],
            m,
            w: [&mut *wa, &mut *ws],
        };
        if two_d {
            model.average_chunk::<true>(grid, ph, chunk);
        } else {
            model.average_chunk::<false>(grid, ph, chunk);
        }
        amax = amax.max(max_of(wa));
        smax = smax.max(max_of(ws));
        lo = hi;
    }
    (amax, smax)
}

/// The averaging loop; `bound(i, h, qx, qy)` gives (wave bound, speed) of a wet cell.
#[inline(always)]
pub(crate) fn average_cells<const TWO_D: bool, B: Fn(usize, f64, f64, f64) -> (f64, f64)>(
    chunk: Chunk<'_>,
    bound: B,
) {
    let Chunk {
        out: [h, qx, qy],
        stages: [h2, qx2, qy2, qx1, qy1],
        m,
        w: [wa, ws],
        ..
    } = chunk;
    let n = h.len();
    let (qx, h2, qx2, qx1, m, wa, ws) = (
        &mut qx[..n],
        &h2[..n],
        &qx2[..n],
        &qx1[..n],
        &mut m[..n],
        &mut wa[..n],
        &mut ws[..n],
    );
    let (qy, qy2, qy1) = if TWO_D {
        (&mut qy[..n], &qy2[..n], &qy1[..n])
    } else {
        (qy, qy2, qy1)
    };
    for i in 0..n {
        // Held by friction at both stages: at rest (module docs). A select, not a branch.
        let rest_x = (qx1[i] == 0.0) & (qx2[i] == 0.0);
        let rest = if TWO_D {
            rest_x & (qy1[i] == 0.0) & (qy2[i] == 0.0)
        } else {
            rest_x
        };
        let rest = rest & (h2[i] > H_DRY);
        let h0 = h[i];
        h[i] = 0.5 * (h0 + h2[i]);
        // A dry cell has no momentum, as after a stage: the average would halve a dry cell's
        // leftover momentum step after step into subnormal numbers that never reach zero,
        // and the faces around it would never be between cells at rest.
        let rest = rest | (h[i] <= H_DRY);
        let ax = 0.5 * (qx[i] + qx2[i]);
        qx[i] = if rest { 0.0 } else { ax };
        let y = if TWO_D {
            let ay = 0.5 * (qy[i] + qy2[i]);
            qy[i] = if rest { 0.0 } else { ay };
            qy[i]
        } else {
            0.0
        };
        // Moving: momentum, or a thickness that changed (mass crossed a face).
        m[i] = (qx[i] != 0.0 || y != 0.0 || h[i] != h0) as u8;
        let (a, s) = bound(i, h[i], qx[i], y);
        let wet = h[i] > H_DRY;
        wa[i] = if wet { a } else { 0.0 };
        ws[i] = if wet { s } else { 0.0 };
    }
}

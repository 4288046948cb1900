//! The finite-volume scheme for the RPθ models (eq. 21 in 1D, eq. 37 in 2D), with the
//! friction threshold built into the interface fluxes so that piles below the repose angle
//! stay exactly at rest.
//!
//! # The continuous system it discretises
//!
//! With along-slope distance X̂ = X / cosθ, effective gravity g_n = g cosθ, the relative
//! surface ζ = H + B̃ and the velocity (U, V) of the material along and across the slope
//! (U′ = (U, V/cosθ) in eq. 37), the RPθ system is, in conservative form,
//!
//! ```text
//! ∂t H      + ∂X̂(HU)               + ∂Y(HV)               = 0
//! ∂t(HU)    + ∂X̂(HU² + g_n H²/2)   + ∂Y(HUV)              = −g_n H ∂X̂B̃ − g H sinθ − F_x
//! ∂t(HV)    + ∂X̂(HUV)              + ∂Y(HV² + g_n H²/2)   = −g_n H ∂Y B̃            − F_y
//! F = μ_b · C g H cosθ · (U, V)/|(U, V)|      (a threshold when (U, V) = 0)
//! ```
//!
//! This is eq. (37) derived from eq. (32) with s = (sinθ, 0), c = cosθ: the matrix
//! (𝓘 − ssᵗ)/c = diag(c, 1/c) of (32) makes the cross-slope pressure g_n ∂Y H, the isotropic
//! Savage–Hutter form (eq. 37 as printed writes g cosθ ∇ for both components; for V = c U′_y
//! this is the same equation). The driving slope at rest is
//! S = (tanθ + ∂X̂ζ, ∂Yζ) = (∂Xη, ∂Yη / cosθ), η = B̄ + cosθ ζ, and the model holds a pile at
//! rest where |S| ≤ μ C (eq. 11, 14, 41). With C = |J|, J = 1 − sinθ ∂X ζ, this is the
//! physical criterion |∂x η| ≤ μ in 1D (eq. 9, 12).
//!
//! # Discrete equations (first order)
//!
//! Cells k of size ΔX̂ × ΔY hold H_k, (HU)_k, (HV)_k and B̃_k. For every face f between a
//! left cell L and a right cell R (in the face's normal direction, of spacing d = ΔX̂ or ΔY):
//!
//! 1. **Static hold.** If both cells are at rest (momentum exactly zero), the face is
//!    *held* when the discrete driving slope across it is inside the friction cone:
//!    |S_f| ≤ μ_start(h̄_f) · C_f, with, for an X face,
//!    S_f = (tanθ + (ζ_R − ζ_L)/ΔX̂, ½(∂Yζ_L + ∂Yζ_R)), J_f = 1 − sinθ (ζ_R − ζ_L)/ΔX,
//!    J_B̃,f = 1 − sinθ (B̃_R − B̃_L)/ΔX, h̄_f = ½(H_L + H_R), C_f from Table 1 with |U| = 0
//!    (∂Yζ is the centred difference; a Y face swaps the roles). In 1D, |S_f|/|J_f| is
//!    exactly the slope of the chord between the two free-surface points (x, η) of the cells
//!    in Cartesian coordinates (eq. 12): the hold is the paper's threshold of motion applied
//!    to the discrete free surface. A wall face next to a cell at rest is always held: the
//!    wall supplies the normal reaction.
//!    A held face exchanges **nothing**: no mass flux, and neither the pressure, bed and
//!    gravity terms it carries (below) nor the numerical diffusion that makes sloped piles
//!    creep under a plain hydrostatic-reconstruction scheme. Friction can hold the jump, so
//!    no wave leaves the face. This is the "waves that friction can hold are suppressed"
//!    treatment of static Coulomb friction at interfaces.
//! 2. **Moving faces** (not held) exchange the hydrostatic-reconstruction HLL flux
//!    (`solver::flux`) on the potential z = B̃: mass flux F_H, and normal momentum
//!    F_n − p(h*_L) to L and F_n − p(h*_R) to R, p(h) = g_n h²/2, tangential momentum F_t.
//!    An X face also carries half of each neighbour's tangential gravity, −½ g sinθ H_k.
//!
//! The residual of cell k is the sum of what its faces give it:
//!
//! ```text
//! R_H  = Σ_f ±F_H / d
//! R_qn = Σ_f ∓(F_n − p(h*_k)) / d  − Σ_{X faces, not held} ½ g sinθ H_k
//! ```
//!
//! (upper sign for the face on the cell's low side). When no face is held this is exactly
//! the hydrostatic reconstruction scheme with the source −g H sinθ. Then
//!
//! ```text
//! H^{n+1}  = H^n + Δt R_H
//! q*       = q^n + Δt R_q
//! q^{n+1}  = q* · max(0, 1 − Δt μ_b C_k g_n H^{n+1} / |q*|)
//! ```
//!
//! The last line is the friction projection (an implicit Coulomb step): friction removes at
//! most what would stop the cell, never reverses it, and stops it exactly. μ_b is evaluated
//! with H^{n+1} and the speed at time n (so μ_start for material at rest); C_k is Table 1 at
//! the cell with centred differences J_k = 1 − sinθ (ζ_{k+1} − ζ_{k−1})/(2ΔX) and
//! |S_k| from centred differences, and |U|max the domain's maximum speed at the start of
//! the stage.
//!
//! **Exact rest.** A cell at rest whose faces are all held has R = 0 exactly, so q* = 0,
//! q^{n+1} = 0 and H^{n+1} = H^n + 0 bit for bit, for any number of steps. A state at rest
//! whose every face chord is within the threshold therefore never changes.
//!
//! # Second order
//!
//! Option `order = 2`: H, ζ and the velocities are reconstructed linearly with the minmod
//! limiter (cells at walls and dry cells stay first order), the face values feed the same
//! flux, and each cell adds the in-cell part of the well-balanced source,
//! −g_n H_k σ_ζ / d (σ_ζ the limited difference of ζ), half through each of its two faces in
//! that direction, so that a held face again removes everything it carries. Time stepping is
//! Heun's SSP-RK2: two such stages, then the average of the initial and final states.
//!
//! # Time step and positivity
//!
//! Δt = CFL / max_k((|U| + c)/ΔX̂ + (|V| + c)/ΔY), c = √(g_n H). H ≥ 0 is checked in the
//! update: a step that would make any cell negative (beyond round-off) is redone with half
//! the time step, so thickness stays non-negative and mass is never clipped. Mass changes
//! only through open boundaries, whose fluxes are accounted in `outflow`.
//!
//! # How it runs
//!
//! The stage is a sweep over bands of rows, in parallel (a few bands per thread). A band
//! keeps a ring of five input rows, mapped through the boundaries and padded with two ghost
//! cells a side (`solver::lanes`); for each row it computes the Y faces above it (those
//! below were computed for the previous row), its X faces, and its update, so that every
//! face is computed once and nothing round-trips through a whole-grid buffer. The face and
//! cell loops are written without branches (choices are selects; negativity is counted;
//! Table 1 is a set of flags) over arrays sliced to their exact length, with outputs as
//! separate `&mut` arguments, so the compiler vectorises them; with AVX2 (checked at run
//! time) four faces or cells go through each division and square root, which is where the
//! time goes. Faces between two cells at rest are then tested for the hold one by one (they
//! are few where anything moves). Only the cells with a wet cell among themselves and their
//! four neighbours are swept; the others provably stay dry and at rest, and are written as
//! such. None of this changes a bit of the results: the operations are those of the
//! face-by-face form above, in the same order (the sweep replaced a face-by-face kernel and
//! reproduced its output files byte for byte on 21 runs of the shipped scenes, walls and
//! periodic sides included; `tests/topography.rs::reference_path` compares it with the plain
//! general-model kernel on a flat bed, where the equations coincide).

use rayon::prelude::*;

use super::H_DRY;
use super::curved;
use super::grid::{Boundaries, Boundary, Grid};
use super::lanes::{
    Faces, G, Lane, NEED_ALL, NEED_NOTHING, NEED_SPEED, Needs, Padded, RowIn, RowOut, Span,
    active_columns, faces, rest_outside, sweep_bands,
};
use super::state::State;
use crate::physics::correction::{Correction, Local, Rule};
use crate::physics::friction::FrictionLaw;
use crate::physics::reference_plane::ReferencePlane;
use crate::physics::topography::Topography;

/// The physics of a run: gravity, plane, friction and correction. May change between steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Physics {
    pub g: f64,
    pub plane: ReferencePlane,
    pub friction: FrictionLaw,
    pub correction: Correction,
    /// General-topography model only: 𝓗 in the friction's bed pressure (false: 𝓗 = 0 there).
    pub curvature: bool,
}

/// Spatial order of the scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    First,
    Second,
}

/// Numerical parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Numerics {
    pub cfl: f64,
    pub order: Order,
}

/// √(a² + b²): `hypot` guards against overflow that thicknesses and speeds never reach, at
/// several times the cost (11 % of a 2D step when it was used). In 1D (b = 0) it is |a|
/// exactly, as `hypot` was.
#[inline(always)]
pub(crate) fn norm(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

/// The minmod limiter of two one-sided differences.
#[inline]
pub(crate) fn minmod(a: f64, b: f64) -> f64 {
    if a * b <= 0.0 {
        0.0
    } else if a.abs() < b.abs() {
        a
    } else {
        b
    }
}

/// Per-stage statistics.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Stats {
    /// max over cells of (|U| + c)/ΔX̂ + (|V| + c)/ΔY after the stage.
    pub amax: f64,
    /// max speed after the stage.
    pub speed_max: f64,
    /// Rate at which mass (volume) leaves through the boundaries.
    pub outflow_rate: f64,
    /// Whether any cell would have become negative.
    pub negative: bool,
}

impl Stats {
    /// Takes in the wave bounds `wa` and speeds `ws` of some cells, as far as `needs` had
    /// them computed.
    #[inline(always)]
    pub(crate) fn take_bounds(&mut self, needs: Needs, wa: &[f64], ws: &[f64]) {
        if needs == Needs::BoundAndSpeed {
            self.amax = self.amax.max(max_of(wa));
        }
        if needs != Needs::Nothing {
            self.speed_max = self.speed_max.max(max_of(ws));
        }
    }
}

impl Stats {
    pub(crate) fn merge(self, o: Stats) -> Stats {
        Stats {
            amax: self.amax.max(o.amax),
            speed_max: self.speed_max.max(o.speed_max),
            outflow_rate: self.outflow_rate + o.outflow_rate,
            negative: self.negative || o.negative,
        }
    }
}

/// Output buffers of a stage.
pub(crate) struct Out<'a> {
    pub state: &'a mut State,
    pub j: &'a mut [f64],
    pub c: &'a mut [f64],
    pub moving: &'a mut [u8],
}

/// Padded rows a band keeps: the second-order stencil of row j reaches rows j − 2..=j + 2.
const RING: usize = 5;

/// Ring slot of row `r`.
#[inline(always)]
fn slot(r: isize) -> usize {
    r.rem_euclid(RING as isize) as usize
}

/// A band's buffers, kept between stages (the solver holds one per band).
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    rows: [Padded; RING],
    /// X faces of the current row.
    xf: Faces,
    /// Y faces below and above the current row.
    yf: [Faces; 2],
    /// Per cell of the current row: wave-speed bound and speed after the update.
    wave: [Vec<f64>; 2],
}

/// The largest of `x` (0 when empty), as a fold of `f64::max` would give it, in eight
/// independent lanes.
#[inline(always)]
pub(crate) fn max_of(x: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let chunks = x.chunks_exact(8);
    let tail = chunks.remainder();
    for c in chunks {
        for l in 0..8 {
            acc[l] = acc[l].max(c[l]);
        }
    }
    let mut m = tail.iter().fold(0.0f64, |m, &v| m.max(v));
    for a in acc {
        m = m.max(a);
    }
    m
}

/// Everything one stage reads.
pub(crate) struct Kernel<'a> {
    pub grid: &'a Grid,
    pub bc: Boundaries,
    pub ph: Physics,
    pub second: bool,
    pub bed: &'a [f64],
    pub input: &'a State,
    pub speed_max: f64,
    pub dt: f64,
    /// tan δ0 for Coulomb friction, computed once per stage.
    pub coulomb_mu: Option<f64>,
    /// What the stage reports besides the state (the sweep leaves out the rest; the
    /// reference kernel computes everything).
    pub needs: super::lanes::Needs,
}

/// Constants of a stage. Divisions by the grid spacings are multiplications by their
/// reciprocals: the divider is the kernel's bottleneck (a third of its cycles went to
/// divisions by constants).
struct Consts {
    gn: f64,
    dy: f64,
    sin: f64,
    tan: f64,
    /// 1/ΔX̂, 1/ΔY.
    inv_dxh: f64,
    inv_dy: f64,
    /// 1/(2ΔX̂), 1/(2ΔX), 1/(2ΔY) (centred differences), 1/ΔX.
    inv_2dxh: f64,
    inv_2dx: f64,
    inv_2dy: f64,
    inv_dx: f64,
    /// ½ g sinθ: the tangential gravity an X face gives each neighbour, per unit H.
    half_g_sin: f64,
}

impl Kernel<'_> {
    fn consts(&self) -> Consts {
        let p = self.ph.plane;
        let (dx, dy) = (self.grid.dx, self.grid.dy);
        let dxh = dx / p.cos;
        Consts {
            gn: self.ph.g * p.cos,
            dy,
            sin: p.sin,
            tan: p.tan,
            inv_dxh: 1.0 / dxh,
            inv_dy: 1.0 / dy,
            inv_2dxh: 0.5 / dxh,
            inv_2dx: 0.5 / dx,
            inv_2dy: 0.5 / dy,
            inv_dx: 1.0 / dx,
            half_g_sin: 0.5 * self.ph.g * p.sin,
        }
    }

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

    /// Whether a face between two cells at rest is held by friction (see module docs).
    #[inline]
    fn held(&self, hl: f64, hr: f64, s_n: f64, s_t: f64, j: f64, j_b: f64) -> bool {
        let slope = norm(s_n, s_t);
        let mu = self
            .coulomb_mu
            .unwrap_or_else(|| self.ph.friction.mu_start(0.5 * (hl + hr)));
        let c = self.ph.correction.factor(&Local {
            j,
            j_b,
            slope,
            mu,
            speed: 0.0,
            speed_max: self.speed_max,
        });
        slope <= mu * c
    }

    /// Row `r` of the input (any integer: mapped through the Y boundary).
    #[inline(always)]
    fn row_in<const TWO_D: bool>(&self, r: isize) -> RowIn<'_> {
        let g = self.grid;
        let (jj, flip_y) = if TWO_D {
            Self::map(g.ny, self.bc.y_min, self.bc.y_max, r)
        } else {
            (0, false)
        };
        let span = jj * g.nx..(jj + 1) * g.nx;
        let s = self.input;
        RowIn {
            h: &s.h[span.clone()],
            b: &self.bed[span.clone()],
            qx: &s.qx[span.clone()],
            qy: if TWO_D { &s.qy[span] } else { &[] },
            flip_y,
            lo: self.bc.x_min,
            hi: self.bc.x_max,
        }
    }

    /// The Y faces between rows `fj − 1` and `fj` (`fj` in 0..=ny) in columns `cols`, held
    /// faces cleared. Returns the outflow rate through the domain's Y sides.
    #[inline(always)]
    fn y_faces<const SECOND: bool>(
        &self,
        k: &Consts,
        fj: usize,
        cols: Span,
        rows: &[Padded; RING],
        out: &mut Faces,
    ) -> f64 {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        let (jl, jr) = (fj as isize - 1, fj as isize);
        let (rl, rr) = (&rows[slot(jl)], &rows[slot(jr)]);
        let lane = |r: isize| Lane::of(&rows[slot(r)], G + cols.lo..G + cols.hi, false);
        // The outer rows matter only to the second-order reconstruction.
        let (reach_l, reach_r) = if SECOND { (jl - 1, jr + 1) } else { (jl, jr) };
        let stencil = [lane(reach_l), lane(jl), lane(jr), lane(reach_r)];
        faces::<SECOND>(
            cols.len(),
            stencil,
            k.gn,
            k.inv_dy,
            0.0,
            out.out(nx, cols.lo),
        );
        // Faces between two cells at rest: held by a wall, or by friction (module docs).
        let wall = (fj == 0 && self.bc.y_min == Boundary::Wall)
            || (fj == ny && self.bc.y_max == Boundary::Wall);
        for i in cols.lo..cols.hi {
            let p = i + G;
            if !(rl.rest[p] && rr.rest[p]) || (rl.h[p] <= 0.0 && rr.h[p] <= 0.0) {
                continue;
            }
            let held = wall || {
                // Centred X differences of ζ and B̃ on both rows.
                let dz = 0.5 * ((rl.z[p + 1] - rl.z[p - 1]) + (rr.z[p + 1] - rr.z[p - 1]));
                let db = 0.5 * ((rl.b[p + 1] - rl.b[p - 1]) + (rr.b[p + 1] - rr.b[p - 1]));
                self.held(
                    rl.h[p],
                    rr.h[p],
                    (rr.z[p] - rl.z[p]) * k.inv_dy,
                    k.tan + dz * k.inv_2dxh,
                    1.0 - k.sin * dz * k.inv_2dx,
                    1.0 - k.sin * db * k.inv_2dx,
                )
            };
            if held {
                out.clear(i);
            }
        }
        let dxh = self.grid.dx / self.ph.plane.cos;
        let mut outflow = 0.0;
        if fj == 0 {
            for &m in &out.mass[cols.lo..cols.hi] {
                outflow -= m * dxh;
            }
        } else if fj == ny {
            for &m in &out.mass[cols.lo..cols.hi] {
                outflow += m * dxh;
            }
        }
        outflow
    }

    /// The X faces of row `j` that touch its cells `cells` (faces cells.lo..=cells.hi),
    /// held faces cleared. Returns the outflow rate through the domain's X sides.
    #[inline(always)]
    fn x_faces<const TWO_D: bool, const SECOND: bool>(
        &self,
        k: &Consts,
        j: usize,
        cells: Span,
        rows: &[Padded; RING],
        out: &mut Faces,
    ) -> f64 {
        let nx = self.grid.nx;
        let ji = j as isize;
        let row = &rows[slot(ji)];
        // Face f lies between padded cells f + 1 and f + 2.
        let (f0, n) = (cells.lo, cells.len() + 1);
        let lane = Lane::of(row, f0..f0 + n + 3, true);
        let stencil = if SECOND {
            [
                lane.shift(0, n),
                lane.shift(1, n),
                lane.shift(2, n),
                lane.shift(3, n),
            ]
        } else {
            [
                lane.shift(1, n),
                lane.shift(1, n),
                lane.shift(2, n),
                lane.shift(2, n),
            ]
        };
        faces::<SECOND>(
            n,
            stencil,
            k.gn,
            k.inv_dxh,
            k.half_g_sin,
            out.out(nx + 1, f0),
        );
        // ∂Yζ at padded column p of this row, centred.
        let dyz = |p: usize| {
            if TWO_D {
                (rows[slot(ji + 1)].z[p] - rows[slot(ji - 1)].z[p]) * k.inv_2dy
            } else {
                0.0
            }
        };
        for f in f0..f0 + n {
            let (pl, pr) = (f + 1, f + 2);
            if !(row.rest[pl] && row.rest[pr]) || (row.h[pl] <= 0.0 && row.h[pr] <= 0.0) {
                continue;
            }
            let wall = (f == 0 && self.bc.x_min == Boundary::Wall)
                || (f == nx && self.bc.x_max == Boundary::Wall);
            let held = wall || {
                let dz = row.z[pr] - row.z[pl];
                let s_t = if TWO_D {
                    0.5 * (dyz(pl) + dyz(pr))
                } else {
                    0.0
                };
                self.held(
                    row.h[pl],
                    row.h[pr],
                    k.tan + dz * k.inv_dxh,
                    s_t,
                    1.0 - k.sin * dz * k.inv_dx,
                    1.0 - k.sin * (row.b[pr] - row.b[pl]) * k.inv_dx,
                )
            };
            if held {
                out.clear(f);
            }
        }
        let ylen = if TWO_D { k.dy } else { 1.0 };
        let mut outflow = 0.0;
        if f0 + n == nx + 1 {
            outflow += out.mass[nx] * ylen;
        }
        if f0 == 0 {
            outflow -= out.mass[0] * ylen;
        }
        outflow
    }

    /// Row `j`'s residual from its faces, the update and the friction projection, into
    /// `out` (this row's slices); `mu` gives μ_b(H, |U|). Only the cells `cells` can
    /// change (every face outside them has two dry sides): the others stay dry and at rest.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn update<const TWO_D: bool, M: Fn(f64, f64) -> f64>(
        &self,
        k: &Consts,
        j: usize,
        cells: Span,
        rows: &[Padded; RING],
        xf: &Faces,
        yf: &[Faces; 2],
        out: RowOut,
        wave: &mut [Vec<f64>; 2],
        mu_of: M,
        st: &mut Stats,
    ) {
        let nx = self.grid.nx;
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
        // Cells that stay dry keep the Jacobian of the bed.
        rest_outside::<TWO_D>(
            cells,
            [&mut *oh, &mut *oqx, &mut *oqy, &mut *oj, &mut *oc],
            om,
            |i| row.h[i + G],
            |i| 1.0 - k.sin * (row.z[i + G + 1] - row.z[i + G - 1]) * k.inv_2dx,
        );
        if cells.is_empty() {
            return;
        }
        let (lo, hi) = (cells.lo, cells.hi);
        // ζ of the rows below and above (this row's in 1D, where they are not used).
        let (zm, zp) = if TWO_D {
            (&rows[slot(ji - 1)].z, &rows[slot(ji + 1)].z)
        } else {
            (&row.z, &row.z)
        };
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
        let inp = CellsIn {
            xm: &xf.mass[lo..],
            xl: &xf.to_low[lo..],
            xh: &xf.to_high[lo..],
            xt: &xf.tang[lo..],
            lm: y::<TWO_D>(&low.mass, lo),
            lh: y::<TWO_D>(&low.to_high, lo),
            hm: y::<TWO_D>(&high.mass, lo),
            hl: y::<TWO_D>(&high.to_low, lo),
            lt: y::<TWO_D>(&low.tang, lo),
            ht: y::<TWO_D>(&high.tang, lo),
            h0: &row.h[lo..],
            qx0: &row.qx[lo..],
            qy0: &row.qy[lo..],
            z0: &row.z[lo..],
            b0: &row.b[lo..],
            zm: &zm[lo..],
            zp: &zp[lo..],
        };
        let step = StepConsts {
            dt: self.dt,
            rule: self.ph.correction.rule(),
            speed_max: self.speed_max,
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
        let negative = match self.needs {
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
        st.take_bounds(self.needs, wa, ws);
    }

    /// The cells of row `j` that can change in this stage: those with a wet cell among
    /// themselves and their four neighbours (rows j − 1..=j + 1 must be in the ring).
    #[inline(always)]
    fn active<const TWO_D: bool>(&self, rows: &[Padded; RING], j: isize) -> Span {
        let nx = self.grid.nx;
        let w = if TWO_D {
            rows[slot(j - 1)]
                .wet
                .hull(rows[slot(j)].wet)
                .hull(rows[slot(j + 1)].wet)
        } else {
            rows[slot(j)].wet
        };
        active_columns(w, nx)
    }

    /// One stage on the rows j0.. of `out` (a band of whole rows), sweeping them in order
    /// with a ring of padded rows: each row's X faces, and each Y face once.
    #[inline(always)]
    fn band<const TWO_D: bool, const SECOND: bool, M: Fn(f64, f64) -> f64 + Copy>(
        &self,
        j0: usize,
        out: RowOut,
        sc: &mut Scratch,
        mu_of: M,
    ) -> Stats {
        let k = self.consts();
        let nx = self.grid.nx;
        let n_rows = out.h.len() / nx;
        let mut st = Stats::default();
        let Scratch { rows, xf, yf, wave } = sc;
        let j0i = j0 as isize;
        // The ring holds rows j − 2..=j + 2 around the current row j: the second-order
        // stencil of the faces of rows j and j + 1, and the active cells of row j + 1.
        let mut cells;
        if TWO_D {
            for r in j0i - 2..j0i + 2 {
                rows[slot(r)].gather(&self.row_in::<true>(r));
            }
            let below = self.active::<true>(rows, j0i - 1);
            cells = self.active::<true>(rows, j0i);
            let cols = below.hull(cells);
            st.outflow_rate += self.y_faces::<SECOND>(&k, j0, cols, rows, &mut yf[0]);
        } else {
            rows[slot(0)].gather(&self.row_in::<false>(0));
            cells = self.active::<false>(rows, 0);
        }
        let mut out = out;
        for j in j0..j0 + n_rows {
            let ji = j as isize;
            let mut above = Span::EMPTY;
            if TWO_D {
                rows[slot(ji + 2)].gather(&self.row_in::<true>(ji + 2));
                above = self.active::<true>(rows, ji + 1);
                let cols = cells.hull(above);
                st.outflow_rate += self.y_faces::<SECOND>(&k, j + 1, cols, rows, &mut yf[1]);
            }
            if !cells.is_empty() {
                st.outflow_rate += self.x_faces::<TWO_D, SECOND>(&k, j, cells, rows, xf);
            }
            let (this, rest) = out.split(nx);
            self.update::<TWO_D, M>(&k, j, cells, rows, xf, yf, this, wave, mu_of, &mut st);
            out = rest;
            if TWO_D {
                yf.swap(0, 1);
                cells = above;
            }
        }
        st
    }

    /// `band` for the scheme's order, with the widest vector instructions the CPU has
    /// (checked once per process; the results are the same bit for bit, since vector
    /// square roots and divisions are correctly rounded like scalar ones and no operation
    /// is fused).
    #[inline(always)]
    fn band_any<const TWO_D: bool>(&self, j0: usize, out: RowOut, sc: &mut Scratch) -> Stats {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked just above.
            return unsafe { self.band_avx2::<TWO_D>(j0, out, sc) };
        }
        self.band_order::<TWO_D>(j0, out, sc)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn band_avx2<const TWO_D: bool>(&self, j0: usize, out: RowOut, sc: &mut Scratch) -> Stats {
        self.band_order::<TWO_D>(j0, out, sc)
    }

    #[inline(always)]
    fn band_order<const TWO_D: bool>(&self, j0: usize, out: RowOut, sc: &mut Scratch) -> Stats {
        let g = self.ph.g;
        let friction = self.ph.friction;
        match (self.second, self.coulomb_mu) {
            (true, Some(m)) => self.band::<TWO_D, true, _>(j0, out, sc, move |_, _| m),
            (false, Some(m)) => self.band::<TWO_D, false, _>(j0, out, sc, move |_, _| m),
            (true, None) => {
                self.band::<TWO_D, true, _>(j0, out, sc, move |h, u| friction.mu(h, u, g))
            }
            (false, None) => {
                self.band::<TWO_D, false, _>(j0, out, sc, move |h, u| friction.mu(h, u, g))
            }
        }
    }

    /// Runs the stage over the whole grid: bands of rows in parallel.
    pub(crate) fn run(&self, out: Out<'_>, scratch: &mut Vec<Scratch>) -> Stats {
        sweep_bands(self.grid, out, scratch, |two_d, j0, o, sc| {
            if two_d {
                self.band_any::<true>(j0, o, sc)
            } else {
                self.band_any::<false>(j0, o, sc)
            }
        })
    }
}

/// What `update_cells` reads: one row's face contributions (X faces 0..=nx, and in 2D the
/// Y faces below and above) and its padded cells with the ζ of the rows around it.
struct CellsIn<'a> {
    xm: &'a [f64],
    xl: &'a [f64],
    xh: &'a [f64],
    xt: &'a [f64],
    lm: &'a [f64],
    lh: &'a [f64],
    hm: &'a [f64],
    hl: &'a [f64],
    lt: &'a [f64],
    ht: &'a [f64],
    h0: &'a [f64],
    qx0: &'a [f64],
    qy0: &'a [f64],
    z0: &'a [f64],
    b0: &'a [f64],
    zm: &'a [f64],
    zp: &'a [f64],
}

/// The time step's constants of the update.
struct StepConsts {
    dt: f64,
    rule: Rule,
    speed_max: f64,
}

/// The residual, update and friction projection of a row of `nx` cells (see
/// `Kernel::update`). Returns whether a cell would become negative. `NEED` says which of the
/// wave bound and the speed are written to `wa`, `ws` (`Needs`). The outputs [H, qx, qy, J,
/// C] come as an array: here that measured 10–20 % faster at second order than separate
/// `&mut` parameters (the general sweep's face loop needs those: `curved_sweep::face_loop`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn update_cells<const TWO_D: bool, M: Fn(f64, f64) -> f64, const NEED: u8>(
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
        xm,
        xl,
        xh,
        xt,
        lm,
        lh,
        hm,
        hl,
        lt,
        ht,
        h0,
        qx0,
        qy0,
        z0,
        b0,
        zm,
        zp,
    } = *inp;
    let StepConsts {
        dt,
        rule,
        speed_max,
    } = *step;
    // Every array is sliced to the length the loop reads, so that it has no bounds checks
    // (an early exit keeps a loop scalar).
    let w = nx + 2 * G;
    let ny_ = if TWO_D { nx } else { 0 };
    let (xm, xl, xh, xt) = (&xm[..nx + 1], &xl[..nx + 1], &xh[..nx + 1], &xt[..nx + 1]);
    let (lm, lh, hm, hl, lt, ht) = (
        &lm[..ny_],
        &lh[..ny_],
        &hm[..ny_],
        &hl[..ny_],
        &lt[..ny_],
        &ht[..ny_],
    );
    let (h0, qx0, qy0, z0, b0, zm, zp) = (
        &h0[..w],
        &qx0[..w],
        &qy0[..w],
        &z0[..w],
        &b0[..w],
        &zm[..w],
        &zp[..w],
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
        let mut rh = xm[i] * k.inv_dxh - xm[i + 1] * k.inv_dxh;
        let mut rqx = xh[i] + xl[i + 1];
        let mut rqy = xt[i] - xt[i + 1];
        if TWO_D {
            // Low face: this cell is its high side; high face: its low side.
            rh = rh + lm[i] * k.inv_dy - hm[i] * k.inv_dy;
            rqy = rqy + lh[i] + hl[i];
            rqx = rqx + lt[i] - ht[i];
        }
        let (h, qx, qy) = (h0[p], qx0[p], qy0[p]);
        let hn0 = h + dt * rh;
        // Round-off below zero is zero; anything more makes the step be redone.
        let round_off = hn0 < 0.0 && hn0 > -1e-13 * h.max(1e-3);
        // Counted, not or-ed: an integer sum is a reduction the vectoriser knows.
        negative += ((hn0 < 0.0) & !round_off) as u32;
        let hn = if round_off { 0.0 } else { hn0 };
        let qxs = qx + dt * rqx;
        let qys = if TWO_D { qy + dt * rqy } else { 0.0 };
        let dzx = z0[p + 1] - z0[p - 1];
        let dbx = b0[p + 1] - b0[p - 1];
        let jac = 1.0 - k.sin * dzx * k.inv_2dx;
        let wet = hn > H_DRY;
        let speed_old = if h > H_DRY {
            norm(qx, qy) * (1.0 / h)
        } else {
            0.0
        };
        let mu = mu_of(hn, speed_old);
        let s_y = if TWO_D {
            (zp[p] - zm[p]) * k.inv_2dy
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
        let cap = dt * mu * c * k.gn * hn;
        let f = 1.0 - cap / qn;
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
        om[i] = (nqx != 0.0 || nqy != 0.0) as u8;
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

/// The wave-speed bound and speed of one cell, as `wave_bound` takes them.
#[inline(always)]
fn cell_bound(two_d: bool, gn: f64, dxh: f64, dy: f64, h: f64, qx: f64, qy: f64) -> (f64, f64) {
    if h <= H_DRY {
        (0.0, 0.0)
    } else if two_d {
        wet_bound::<true>(gn, dxh, dy, h, qx, qy)
    } else {
        wet_bound::<false>(gn, dxh, dy, h, qx, qy)
    }
}

/// Heun's average `state = (state + stage2) / 2`, with the moving flags and the wave-speed
/// bound of the result (rows in parallel in 2D): (amax, max speed). The bound is RPθ's
/// (`wet_bound`), or with `topo` the general model's (`curved::wet_bound`), selected for
/// wet cells without a branch so that the row loop vectorises.
pub(crate) fn heun_average(
    grid: &Grid,
    ph: &Physics,
    topo: Option<&Topography>,
    state: &mut State,
    stage2: &State,
    moving: &mut [u8],
) -> (f64, f64) {
    let nx = grid.nx;
    let two_d = grid.is_2d();
    if !two_d {
        return heun_row_any(
            grid,
            ph,
            topo,
            0,
            [&mut state.h, &mut state.qx, &mut []],
            [&stage2.h, &stage2.qx, &[]],
            moving,
        );
    }
    (
        state.h.par_chunks_mut(nx),
        state.qx.par_chunks_mut(nx),
        state.qy.par_chunks_mut(nx),
        stage2.h.par_chunks(nx),
        stage2.qx.par_chunks(nx),
        stage2.qy.par_chunks(nx),
        moving.par_chunks_mut(nx),
    )
        .into_par_iter()
        .enumerate()
        .map(|(j, (h, qx, qy, h2, qx2, qy2, m))| {
            heun_row_any(grid, ph, topo, j, [h, qx, qy], [h2, qx2, qy2], m)
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)))
}

/// `heun_row` with AVX2 when the CPU has it (bit-identical results).
fn heun_row_any(
    grid: &Grid,
    ph: &Physics,
    topo: Option<&Topography>,
    j: usize,
    out: [&mut [f64]; 3],
    stage2: [&[f64]; 3],
    m: &mut [u8],
) -> (f64, f64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        return unsafe { heun_row_avx2(grid, ph, topo, j, out, stage2, m) };
    }
    heun_row(grid, ph, topo, j, out, stage2, m)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn heun_row_avx2(
    grid: &Grid,
    ph: &Physics,
    topo: Option<&Topography>,
    j: usize,
    out: [&mut [f64]; 3],
    stage2: [&[f64]; 3],
    m: &mut [u8],
) -> (f64, f64) {
    heun_row(grid, ph, topo, j, out, stage2, m)
}

/// Heun's average of row `j` and its bound, in chunks whose bounds are reduced after each.
#[inline(always)]
fn heun_row(
    grid: &Grid,
    ph: &Physics,
    topo: Option<&Topography>,
    j: usize,
    [h, qx, qy]: [&mut [f64]; 3],
    [h2, qx2, qy2]: [&[f64]; 3],
    m: &mut [u8],
) -> (f64, f64) {
    const CHUNK: usize = 256;
    let nx = h.len();
    let two_d = !qy.is_empty();
    let (mut amax, mut smax) = (0.0f64, 0.0f64);
    let (mut wa, mut ws) = ([0.0f64; CHUNK], [0.0f64; CHUNK]);
    let mut lo = 0;
    while lo < nx {
        let n = CHUNK.min(nx - lo);
        let hi = lo + n;
        let (h, qx, h2, qx2, m) = (
            &mut h[lo..hi],
            &mut qx[lo..hi],
            &h2[lo..hi],
            &qx2[lo..hi],
            &mut m[lo..hi],
        );
        let (qy, qy2) = if two_d {
            (&mut qy[lo..hi], &qy2[lo..hi])
        } else {
            (&mut [][..], &[][..])
        };
        let (wa, ws) = (&mut wa[..n], &mut ws[..n]);
        match topo {
            None => {
                let gn = ph.g * ph.plane.cos;
                let dxh = grid.dx / ph.plane.cos;
                let dy = grid.dy;
                if two_d {
                    heun_cells::<true, _>(
                        [h, qx, qy],
                        [h2, qx2, qy2],
                        m,
                        [wa, ws],
                        |_, h, qx, qy| wet_bound::<true>(gn, dxh, dy, h, qx, qy),
                    );
                } else {
                    heun_cells::<false, _>(
                        [h, qx, qy],
                        [h2, qx2, qy2],
                        m,
                        [wa, ws],
                        |_, h, qx, qy| wet_bound::<false>(gn, dxh, dy, h, qx, qy),
                    );
                }
            }
            Some(t) => {
                let k0 = j * grid.nx + lo;
                let (c, sx, sy, bx, by) = (
                    &t.c[k0..k0 + n],
                    &t.sx[k0..k0 + n],
                    &t.sy[k0..k0 + n],
                    &t.bx[k0..k0 + n],
                    &t.by[k0..k0 + n],
                );
                let (g, inv_dx, inv_dy) = (ph.g, 1.0 / grid.dx, 1.0 / grid.dy);
                if two_d {
                    heun_cells::<true, _>(
                        [h, qx, qy],
                        [h2, qx2, qy2],
                        m,
                        [wa, ws],
                        |i, h, qx, qy| {
                            curved::wet_bound::<true>(
                                g,
                                inv_dx,
                                inv_dy,
                                [c[i], sx[i], sy[i], bx[i], by[i]],
                                h,
                                qx,
                                qy,
                            )
                        },
                    );
                } else {
                    heun_cells::<false, _>(
                        [h, qx, qy],
                        [h2, qx2, qy2],
                        m,
                        [wa, ws],
                        |i, h, qx, qy| {
                            curved::wet_bound::<false>(
                                g,
                                inv_dx,
                                inv_dy,
                                [c[i], sx[i], 0.0, bx[i], 0.0],
                                h,
                                qx,
                                qy,
                            )
                        },
                    );
                }
            }
        }
        amax = amax.max(max_of(wa));
        smax = smax.max(max_of(ws));
        lo = hi;
    }
    (amax, smax)
}

/// The averaging loop; `bound(i, h, qx, qy)` gives (wave bound, speed) of a wet cell.
#[inline(always)]
fn heun_cells<const TWO_D: bool, B: Fn(usize, f64, f64, f64) -> (f64, f64)>(
    [h, qx, qy]: [&mut [f64]; 3],
    [h2, qx2, qy2]: [&[f64]; 3],
    m: &mut [u8],
    [wa, ws]: [&mut [f64]; 2],
    bound: B,
) {
    let n = h.len();
    let (qx, h2, qx2, m, wa, ws) = (
        &mut qx[..n],
        &h2[..n],
        &qx2[..n],
        &mut m[..n],
        &mut wa[..n],
        &mut ws[..n],
    );
    let (qy, qy2) = if TWO_D {
        (&mut qy[..n], &qy2[..n])
    } else {
        (qy, qy2)
    };
    for i in 0..n {
        h[i] = 0.5 * (h[i] + h2[i]);
        qx[i] = 0.5 * (qx[i] + qx2[i]);
        let y = if TWO_D {
            qy[i] = 0.5 * (qy[i] + qy2[i]);
            qy[i]
        } else {
            0.0
        };
        m[i] = (qx[i] != 0.0 || y != 0.0) as u8;
        let (a, s) = bound(i, h[i], qx[i], y);
        let wet = h[i] > H_DRY;
        wa[i] = if wet { a } else { 0.0 };
        ws[i] = if wet { s } else { 0.0 };
    }
}

/// `cell_bound` of a wet cell (H > H_DRY), without a branch (for the vectorised loops).
#[inline(always)]
fn wet_bound<const TWO_D: bool>(
    gn: f64,
    dxh: f64,
    dy: f64,
    h: f64,
    qx: f64,
    qy: f64,
) -> (f64, f64) {
    let (u, v) = (qx / h, qy / h);
    let c = (gn * h).sqrt();
    let a = if TWO_D {
        (u.abs() + c) / dxh + (v.abs() + c) / dy
    } else {
        (u.abs() + c) / dxh
    };
    (a, norm(u, v))
}

/// max over cells of (|U| + c)/ΔX̂ + (|V| + c)/ΔY, and the maximum speed.
pub(crate) fn wave_bound(grid: &Grid, ph: &Physics, s: &State) -> (f64, f64) {
    let gn = ph.g * ph.plane.cos;
    let dxh = grid.dx / ph.plane.cos;
    let two_d = grid.is_2d();
    let (mut amax, mut smax) = (0.0f64, 0.0f64);
    for k in 0..s.h.len() {
        let qy = if two_d { s.qy[k] } else { 0.0 };
        let (a, sp) = cell_bound(two_d, gn, dxh, grid.dy, s.h[k], s.qx[k], qy);
        amax = amax.max(a);
        smax = smax.max(sp);
    }
    (amax, smax)
}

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

use rayon::prelude::*;

use super::H_DRY;
use super::grid::{Boundaries, Boundary, Grid};
use super::lanes::{Extras, FaceSide, Faces, G, Lane, Padded, Recons, RowIn};
use super::state::State;
use crate::physics::correction::{Correction, Local};
use crate::physics::friction::FrictionLaw;
use crate::physics::reference_plane::ReferencePlane;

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
    fn split(self, n: usize) -> (RowOut<'a>, RowOut<'a>) {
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

/// Padded rows a band keeps: the second-order stencil of row j reaches rows j − 2..=j + 2.
const RING: usize = 5;

/// Bands have at least this many rows (each band recomputes one row of Y faces).
const MIN_BAND_ROWS: usize = 8;

/// Ring slot of row `r`.
#[inline(always)]
fn slot(r: isize) -> usize {
    r.rem_euclid(RING as isize) as usize
}

/// Slot of row `r` among the two Y reconstructions kept.
#[inline(always)]
fn slot2(r: isize) -> usize {
    r.rem_euclid(2) as usize
}

/// A band's buffers, kept between stages (the solver holds one per band).
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    rows: [Padded; RING],
    /// Y reconstructions of two consecutive rows (second order).
    yrec: [Recons; 2],
    /// X reconstruction of the current row (second order).
    xrec: Recons,
    /// X faces of the current row.
    xf: Faces,
    /// Y faces below and above the current row.
    yf: [Faces; 2],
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
}

/// Constants of a stage. Divisions by the grid spacings are multiplications by their
/// reciprocals: the divider is the kernel's bottleneck (a third of its cycles went to
/// divisions by constants).
struct Consts {
    gn: f64,
    g: f64,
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
            g: self.ph.g,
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

    /// The Y reconstruction of row `r`, from the padded rows r − 1, r, r + 1.
    #[inline(always)]
    fn y_recon(&self, k: &Consts, rows: &[Padded; RING], r: isize, out: &mut Recons) {
        let nx = self.grid.nx;
        let lane = |r: isize| Lane::of(&rows[slot(r)], G..G + nx, false);
        out.build(nx, lane(r - 1), lane(r), lane(r + 1), k.gn, k.inv_dy);
    }

    /// The Y faces between rows `fj − 1` and `fj` (`fj` in 0..=ny), held faces cleared.
    /// Returns the outflow rate through the domain's Y sides.
    #[inline(always)]
    fn y_faces<const SECOND: bool>(
        &self,
        k: &Consts,
        fj: usize,
        rows: &[Padded; RING],
        yrec: &[Recons; 2],
        out: &mut Faces,
    ) -> f64 {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        let (jl, jr) = (fj as isize - 1, fj as isize);
        let (rl, rr) = (&rows[slot(jl)], &rows[slot(jr)]);
        let int = G..G + nx;
        let (el, er) = if SECOND {
            let (ql, qr) = (&yrec[slot2(jl)], &yrec[slot2(jr)]);
            let el = Extras {
                h: &rl.h[int.clone()],
                half_source: Some(&ql.half_source),
            };
            let er = Extras {
                h: &rr.h[int.clone()],
                half_source: Some(&qr.half_source),
            };
            out.compute(nx, ql.plus(), qr.minus(), el, er, k.gn, k.inv_dy, 0.0);
            (el, er)
        } else {
            let el = Extras {
                h: &rl.h[int.clone()],
                half_source: None,
            };
            let er = Extras {
                h: &rr.h[int.clone()],
                half_source: None,
            };
            let l = FaceSide::cells(Lane::of(rl, int.clone(), false));
            let r = FaceSide::cells(Lane::of(rr, int.clone(), false));
            out.compute(nx, l, r, el, er, k.gn, k.inv_dy, 0.0);
            (el, er)
        };
        let _ = (el, er);
        // Faces between two cells at rest: held by a wall, or by friction (module docs).
        let wall = (fj == 0 && self.bc.y_min == Boundary::Wall)
            || (fj == ny && self.bc.y_max == Boundary::Wall);
        for i in 0..nx {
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
            for &m in &out.mass[..nx] {
                outflow -= m * dxh;
            }
        } else if fj == ny {
            for &m in &out.mass[..nx] {
                outflow += m * dxh;
            }
        }
        outflow
    }

    /// The X faces of row `j` (faces 0..=nx), held faces cleared. Returns the outflow rate
    /// through the domain's X sides.
    #[inline(always)]
    fn x_faces<const TWO_D: bool, const SECOND: bool>(
        &self,
        k: &Consts,
        j: usize,
        rows: &[Padded; RING],
        xrec: &mut Recons,
        out: &mut Faces,
    ) -> f64 {
        let nx = self.grid.nx;
        let w = nx + 2 * G;
        let ji = j as isize;
        let row = &rows[slot(ji)];
        // Face f lies between padded cells f + 1 and f + 2.
        let n = nx + 1;
        let grav = k.half_g_sin;
        if SECOND {
            let lane = Lane::of(row, 0..w, true);
            xrec.build(
                w - 2,
                lane,
                lane.shift(1, w - 1),
                lane.shift(2, w - 2),
                k.gn,
                k.inv_dxh,
            );
            let el = Extras {
                h: &row.h[1..],
                half_source: Some(&xrec.half_source[0..]),
            };
            let er = Extras {
                h: &row.h[2..],
                half_source: Some(&xrec.half_source[1..]),
            };
            let (l, r) = (xrec.plus(), xrec.minus().shift(1, n));
            out.compute(n, l, r, el, er, k.gn, k.inv_dxh, grav);
        } else {
            let el = Extras {
                h: &row.h[1..],
                half_source: None,
            };
            let er = Extras {
                h: &row.h[2..],
                half_source: None,
            };
            let l = FaceSide::cells(Lane::of(row, 1..1 + n, true));
            let r = FaceSide::cells(Lane::of(row, 2..2 + n, true));
            out.compute(n, l, r, el, er, k.gn, k.inv_dxh, grav);
        }
        // ∂Yζ at padded column p of this row, centred.
        let dyz = |p: usize| {
            if TWO_D {
                (rows[slot(ji + 1)].z[p] - rows[slot(ji - 1)].z[p]) * k.inv_2dy
            } else {
                0.0
            }
        };
        for f in 0..n {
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
        out.mass[nx] * ylen - out.mass[0] * ylen
    }

    /// Row `j`'s residual from its faces, the update and the friction projection, into
    /// `out` (this row's slices).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn update<const TWO_D: bool>(
        &self,
        k: &Consts,
        j: usize,
        rows: &[Padded; RING],
        xf: &Faces,
        yf: &[Faces; 2],
        out: RowOut,
        st: &mut Stats,
    ) {
        let nx = self.grid.nx;
        let ji = j as isize;
        let row = &rows[slot(ji)];
        let (low, high) = (&yf[0], &yf[1]);
        let dt = self.dt;
        for i in 0..nx {
            let p = i + G;
            let mut rh = xf.mass[i] * k.inv_dxh - xf.mass[i + 1] * k.inv_dxh;
            let mut rqx = xf.to_high[i] + xf.to_low[i + 1];
            let mut rqy = xf.tang[i] - xf.tang[i + 1];
            if TWO_D {
                // Low face: this cell is its high side; high face: its low side.
                rh = rh + low.mass[i] * k.inv_dy - high.mass[i] * k.inv_dy;
                rqy = rqy + low.to_high[i] + high.to_low[i];
                rqx = rqx + low.tang[i] - high.tang[i];
            }
            let (h, qx, qy) = (row.h[p], row.qx[p], row.qy[p]);
            let mut hn = h + dt * rh;
            if hn < 0.0 {
                if hn > -1e-13 * h.max(1e-3) {
                    hn = 0.0;
                } else {
                    st.negative = true;
                }
            }
            let qxs = qx + dt * rqx;
            let qys = if TWO_D { qy + dt * rqy } else { 0.0 };
            let dzx = row.z[p + 1] - row.z[p - 1];
            let dbx = row.b[p + 1] - row.b[p - 1];
            let jac = 1.0 - k.sin * dzx * k.inv_2dx;
            let (mut nqx, mut nqy) = (0.0, 0.0);
            let mut corr = 1.0;
            if hn > H_DRY {
                let speed_old = if h > H_DRY {
                    norm(qx, qy) * (1.0 / h)
                } else {
                    0.0
                };
                let mu = self
                    .coulomb_mu
                    .unwrap_or_else(|| self.ph.friction.mu(hn, speed_old, k.g));
                let s_y = if TWO_D {
                    (rows[slot(ji + 1)].z[p] - rows[slot(ji - 1)].z[p]) * k.inv_2dy
                } else {
                    0.0
                };
                let slope = norm(k.tan + dzx * k.inv_2dxh, s_y);
                corr = self.ph.correction.factor(&Local {
                    j: jac,
                    j_b: 1.0 - k.sin * dbx * k.inv_2dx,
                    slope,
                    mu,
                    speed: speed_old,
                    speed_max: self.speed_max,
                });
                let qn = norm(qxs, qys);
                let cap = dt * mu * corr * k.gn * hn;
                if qn > cap {
                    let f = 1.0 - cap / qn;
                    nqx = qxs * f;
                    nqy = qys * f;
                }
            }
            out.h[i] = hn;
            out.qx[i] = nqx;
            if TWO_D {
                out.qy[i] = nqy;
            }
            out.j[i] = jac;
            out.c[i] = corr;
            out.moving[i] = (nqx != 0.0 || nqy != 0.0) as u8;
            if hn > H_DRY {
                let cw = (k.gn * hn).sqrt();
                let inv_h = 1.0 / hn;
                let (u, v) = (nqx * inv_h, nqy * inv_h);
                let a = if TWO_D {
                    (u.abs() + cw) * k.inv_dxh + (v.abs() + cw) * k.inv_dy
                } else {
                    (u.abs() + cw) * k.inv_dxh
                };
                st.amax = st.amax.max(a);
                st.speed_max = st.speed_max.max(norm(u, v));
            }
        }
    }

    /// One stage on the rows j0.. of `out` (a band of whole rows), sweeping them in order
    /// with a ring of padded rows: each row's X faces, and each Y face once.
    #[inline(always)]
    fn band<const TWO_D: bool, const SECOND: bool>(
        &self,
        j0: usize,
        out: RowOut,
        sc: &mut Scratch,
    ) -> Stats {
        let k = self.consts();
        let nx = self.grid.nx;
        let n_rows = out.h.len() / nx;
        let mut st = Stats::default();
        let Scratch {
            rows,
            yrec,
            xrec,
            xf,
            yf,
        } = sc;
        // Rows a row's stencil reaches above and below it.
        let reach: isize = if SECOND { 2 } else { 1 };
        let j0i = j0 as isize;
        if TWO_D {
            for r in j0i - reach..j0i + reach {
                rows[slot(r)].gather(&self.row_in::<true>(r));
            }
            if SECOND {
                for r in [j0i - 1, j0i] {
                    self.y_recon(&k, rows, r, &mut yrec[slot2(r)]);
                }
            }
            st.outflow_rate += self.y_faces::<SECOND>(&k, j0, rows, yrec, &mut yf[0]);
        } else {
            rows[slot(0)].gather(&self.row_in::<false>(0));
        }
        let mut out = out;
        for j in j0..j0 + n_rows {
            let ji = j as isize;
            if TWO_D {
                rows[slot(ji + reach)].gather(&self.row_in::<true>(ji + reach));
                if SECOND {
                    self.y_recon(&k, rows, ji + 1, &mut yrec[slot2(ji + 1)]);
                }
                st.outflow_rate += self.y_faces::<SECOND>(&k, j + 1, rows, yrec, &mut yf[1]);
            }
            st.outflow_rate += self.x_faces::<TWO_D, SECOND>(&k, j, rows, xrec, xf);
            let (this, rest) = out.split(nx);
            self.update::<TWO_D>(&k, j, rows, xf, yf, this, &mut st);
            out = rest;
            if TWO_D {
                yf.swap(0, 1);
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
        if self.second {
            self.band::<TWO_D, true>(j0, out, sc)
        } else {
            self.band::<TWO_D, false>(j0, out, sc)
        }
    }

    /// Runs the stage over the whole grid: bands of rows in parallel.
    pub(crate) fn run(&self, out: Out<'_>, scratch: &mut Vec<Scratch>) -> Stats {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        let s = out.state;
        if !self.grid.is_2d() {
            scratch.resize_with(1, Default::default);
            let o = RowOut {
                h: &mut s.h,
                qx: &mut s.qx,
                qy: &mut [],
                j: out.j,
                c: out.c,
                moving: out.moving,
            };
            return self.band_any::<false>(0, o, &mut scratch[0]);
        }
        // A few bands per thread, for load balance; each band recomputes one row of Y
        // faces (and its rows' gathers) at its low edge.
        let band = ny
            .div_ceil(4 * rayon::current_num_threads())
            .max(MIN_BAND_ROWS);
        scratch.resize_with(ny.div_ceil(band), Default::default);
        let chunk = band * nx;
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
                self.band_any::<true>(b * band, o, sc)
            })
            .reduce(Stats::default, Stats::merge)
    }
}

/// The wave-speed bound and speed of one cell, as `wave_bound` takes them.
#[inline(always)]
fn cell_bound(two_d: bool, gn: f64, dxh: f64, dy: f64, h: f64, qx: f64, qy: f64) -> (f64, f64) {
    if h <= H_DRY {
        return (0.0, 0.0);
    }
    let (u, v) = (qx / h, qy / h);
    let c = (gn * h).sqrt();
    let a = if two_d {
        (u.abs() + c) / dxh + (v.abs() + c) / dy
    } else {
        (u.abs() + c) / dxh
    };
    (a, norm(u, v))
}

/// Heun's average `state = (state + stage2) / 2`, with the moving flags and the wave-speed
/// bound of the result (rows in parallel in 2D): (amax, max speed).
pub(crate) fn heun_average(
    grid: &Grid,
    ph: &Physics,
    state: &mut State,
    stage2: &State,
    moving: &mut [u8],
) -> (f64, f64) {
    let gn = ph.g * ph.plane.cos;
    let dxh = grid.dx / ph.plane.cos;
    let (dy, nx) = (grid.dy, grid.nx);
    let two_d = grid.is_2d();
    let row = |h: &mut [f64],
               qx: &mut [f64],
               qy: &mut [f64],
               h2: &[f64],
               qx2: &[f64],
               qy2: &[f64],
               m: &mut [u8]| {
        let (mut amax, mut smax) = (0.0f64, 0.0f64);
        for i in 0..h.len() {
            h[i] = 0.5 * (h[i] + h2[i]);
            qx[i] = 0.5 * (qx[i] + qx2[i]);
            let y = if two_d {
                qy[i] = 0.5 * (qy[i] + qy2[i]);
                qy[i]
            } else {
                0.0
            };
            m[i] = (qx[i] != 0.0 || y != 0.0) as u8;
            let (a, s) = cell_bound(two_d, gn, dxh, dy, h[i], qx[i], y);
            amax = amax.max(a);
            smax = smax.max(s);
        }
        (amax, smax)
    };
    if !two_d {
        return row(
            &mut state.h,
            &mut state.qx,
            &mut [],
            &stage2.h,
            &stage2.qx,
            &[],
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
        .map(|(h, qx, qy, h2, qx2, qy2, m)| row(h, qx, qy, h2, qx2, qy2, m))
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)))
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

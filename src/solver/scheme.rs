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
use super::flux::{FaceFlux, Side, hydrostatic_hll};
use super::grid::{Boundaries, Boundary, Grid};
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

/// One cell as the kernel sees it (after boundary mapping).
#[derive(Clone, Copy, Debug)]
struct Cell {
    h: f64,
    b: f64,
    qx: f64,
    qy: f64,
}

impl Cell {
    #[inline]
    fn zeta(&self) -> f64 {
        self.h + self.b
    }
    #[inline]
    fn vel(&self) -> (f64, f64) {
        if self.h > H_DRY {
            let inv = 1.0 / self.h;
            (self.qx * inv, self.qy * inv)
        } else {
            (0.0, 0.0)
        }
    }
    #[inline]
    fn at_rest(&self) -> bool {
        self.qx == 0.0 && self.qy == 0.0
    }
}

/// One boundary-mapped row of the input (see `Kernel::view`).
#[derive(Clone, Copy)]
struct RowView<'a> {
    h: &'a [f64],
    b: &'a [f64],
    qx: &'a [f64],
    qy: &'a [f64],
    /// The row is a wall's mirror image: its V is reversed.
    flip_y: bool,
    lo: Boundary,
    hi: Boundary,
}

impl RowView<'_> {
    /// Cell i of the row, mapped through the X boundary.
    #[inline(always)]
    fn get<const TWO_D: bool>(&self, i: isize) -> Cell {
        let (ii, flip_x) = Kernel::map(self.h.len(), self.lo, self.hi, i);
        let mut c = Cell {
            h: self.h[ii],
            b: self.b[ii],
            qx: self.qx[ii],
            qy: if TWO_D { self.qy[ii] } else { 0.0 },
        };
        if flip_x {
            c.qx = -c.qx;
        }
        if self.flip_y {
            c.qy = -c.qy;
        }
        c
    }
}

/// A cell's reconstructed states on its low (`minus`) and high (`plus`) faces in one
/// direction, and half its in-cell source in that direction.
#[derive(Clone, Copy, Debug)]
struct Recon {
    minus: Side,
    plus: Side,
    half_source: f64,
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

    /// Row `j` of the input, mapped through the Y boundary once, so that its cells are
    /// fetched by column alone.
    #[inline(always)]
    fn view<const TWO_D: bool>(&self, j: isize) -> RowView<'_> {
        let g = self.grid;
        let (jj, flip_y) = if TWO_D {
            Self::map(g.ny, self.bc.y_min, self.bc.y_max, j)
        } else {
            (0, false)
        };
        let r = jj * g.nx..(jj + 1) * g.nx;
        let s = self.input;
        RowView {
            h: &s.h[r.clone()],
            b: &self.bed[r.clone()],
            qx: &s.qx[r.clone()],
            qy: if TWO_D { &s.qy[r] } else { &[] },
            flip_y,
            lo: self.bc.x_min,
            hi: self.bc.x_max,
        }
    }

    /// Reconstruction of `c` between neighbours `m` and `p` along X (`along_x`) or Y.
    #[inline]
    fn recon(&self, k: &Consts, m: Cell, c: Cell, p: Cell, along_x: bool) -> Recon {
        let (u, v) = c.vel();
        let (un, ut) = if along_x { (u, v) } else { (v, u) };
        if !self.second || c.h <= H_DRY {
            let s = Side {
                h: c.h,
                z: c.b,
                un,
                ut,
            };
            return Recon {
                minus: s,
                plus: s,
                half_source: 0.0,
            };
        }
        let (um, vm) = m.vel();
        let (up, vp) = p.vel();
        let (unm, utm, unp, utp) = if along_x {
            (um, vm, up, vp)
        } else {
            (vm, um, vp, up)
        };
        let sh = minmod(c.h - m.h, p.h - c.h);
        let sz = minmod(c.zeta() - m.zeta(), p.zeta() - c.zeta());
        let sun = minmod(un - unm, unp - un);
        let sut = minmod(ut - utm, utp - ut);
        let (hm, hp) = (c.h - 0.5 * sh, c.h + 0.5 * sh);
        let (zm, zp) = (c.zeta() - 0.5 * sz, c.zeta() + 0.5 * sz);
        let inv_d = if along_x { k.inv_dxh } else { k.inv_dy };
        Recon {
            minus: Side {
                h: hm,
                z: zm - hm,
                un: un - 0.5 * sun,
                ut: ut - 0.5 * sut,
            },
            plus: Side {
                h: hp,
                z: zp - hp,
                un: un + 0.5 * sun,
                ut: ut + 0.5 * sut,
            },
            half_source: -0.5 * k.gn * c.h * sz * inv_d,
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

    /// One stage on row `j`: residuals, update and friction projection into `out` rows.
    #[allow(clippy::too_many_arguments)]
    fn row<const TWO_D: bool>(
        &self,
        j: usize,
        oh: &mut [f64],
        oqx: &mut [f64],
        oqy: &mut [f64],
        oj: &mut [f64],
        oc: &mut [f64],
        om: &mut [u8],
        yf: &[[f64; 6]],
    ) -> Stats {
        let k = self.consts();
        let nx = self.grid.nx;
        let jj = j as isize;
        let v0 = self.view::<TWO_D>(jj);
        let (vm, vp) = if TWO_D {
            (self.view::<TWO_D>(jj - 1), self.view::<TWO_D>(jj + 1))
        } else {
            (v0, v0)
        };
        // ∂Yζ at column i of this row, centred.
        let dyz = |i: isize| {
            if TWO_D {
                (vp.get::<TWO_D>(i).zeta() - vm.get::<TWO_D>(i).zeta()) * k.inv_2dy
            } else {
                0.0
            }
        };
        let mut st = Stats::default();
        oh.fill(0.0);
        oqx.fill(0.0);
        if TWO_D {
            oqy.fill(0.0);
        }
        let ylen = if TWO_D { k.dy } else { 1.0 };

        // --- X faces ---
        let mut c0 = v0.get::<TWO_D>(-1);
        let mut c1 = v0.get::<TWO_D>(0);
        let mut left = self.recon(&k, v0.get::<TWO_D>(-2), c0, c1, true);
        for f in 0..=nx {
            let c2 = v0.get::<TWO_D>(f as isize + 1);
            let right = self.recon(&k, c0, c1, c2, true);
            let (cl, cr) = (c0, c1);
            if f < nx {
                // Centred X differences of ζ and B̃ of cell f, kept for its update below
                // (in the J and C buffers, which the update then overwrites).
                oj[f] = c2.zeta() - cl.zeta();
                oc[f] = c2.b - cl.b;
            }
            c0 = c1;
            c1 = c2;
            let (lrec, rrec) = (left, right);
            left = right;
            if cl.h <= 0.0 && cr.h <= 0.0 {
                continue;
            }
            if cl.at_rest() && cr.at_rest() {
                let wall = (f == 0 && self.bc.x_min == Boundary::Wall)
                    || (f == nx && self.bc.x_max == Boundary::Wall);
                let dz = cr.zeta() - cl.zeta();
                let held = wall || {
                    let fi = f as isize;
                    let s_t = if TWO_D {
                        0.5 * (dyz(fi - 1) + dyz(fi))
                    } else {
                        0.0
                    };
                    self.held(
                        cl.h,
                        cr.h,
                        k.tan + dz * k.inv_dxh,
                        s_t,
                        1.0 - k.sin * dz * k.inv_dx,
                        1.0 - k.sin * (cr.b - cl.b) * k.inv_dx,
                    )
                };
                if held {
                    continue;
                }
            }
            let fl: FaceFlux = hydrostatic_hll(lrec.plus, rrec.minus, k.gn);
            if f > 0 {
                let i = f - 1;
                oh[i] -= fl.mass * k.inv_dxh;
                oqx[i] += -fl.mom_l * k.inv_dxh - 0.5 * k.g * k.sin * cl.h + lrec.half_source;
                if TWO_D {
                    oqy[i] -= fl.tang * k.inv_dxh;
                }
            } else {
                st.outflow_rate -= fl.mass * ylen;
            }
            if f < nx {
                oh[f] += fl.mass * k.inv_dxh;
                oqx[f] += fl.mom_r * k.inv_dxh - 0.5 * k.g * k.sin * cr.h + rrec.half_source;
                if TWO_D {
                    oqy[f] += fl.tang * k.inv_dxh;
                }
            } else {
                st.outflow_rate += fl.mass * ylen;
            }
        }

        // --- Y faces, computed once per face by `y_face_row` ---
        if TWO_D {
            let (lo, hi) = (&yf[j * nx..(j + 1) * nx], &yf[(j + 1) * nx..(j + 2) * nx]);
            for i in 0..nx {
                // Low face: this cell is its high side; high face: this cell is its low side.
                let (l, h) = (lo[i], hi[i]);
                oh[i] += l[0];
                oqy[i] += l[1];
                oqx[i] += l[2];
                oh[i] -= h[3];
                oqy[i] += h[4];
                oqx[i] -= h[5];
            }
        }

        // --- Update and friction projection ---
        let dt = self.dt;
        for i in 0..nx {
            let ii = i as isize;
            let c = v0.get::<TWO_D>(ii);
            let mut hn = c.h + dt * oh[i];
            if hn < 0.0 {
                if hn > -1e-13 * c.h.max(1e-3) {
                    hn = 0.0;
                } else {
                    st.negative = true;
                }
            }
            let qxs = c.qx + dt * oqx[i];
            let qys = if TWO_D { c.qy + dt * oqy[i] } else { 0.0 };
            let (dzx, dbx) = (oj[i], oc[i]);
            let jac = 1.0 - k.sin * dzx * k.inv_2dx;
            let (mut qx, mut qy) = (0.0, 0.0);
            let mut corr = 1.0;
            if hn > H_DRY {
                let speed_old = if c.h > H_DRY {
                    norm(c.qx, c.qy) * (1.0 / c.h)
                } else {
                    0.0
                };
                let mu = self
                    .coulomb_mu
                    .unwrap_or_else(|| self.ph.friction.mu(hn, speed_old, k.g));
                let s_y = dyz(ii);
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
                    qx = qxs * f;
                    qy = qys * f;
                }
            }
            oh[i] = hn;
            oqx[i] = qx;
            if TWO_D {
                oqy[i] = qy;
            }
            oj[i] = jac;
            oc[i] = corr;
            om[i] = (qx != 0.0 || qy != 0.0) as u8;
            if hn > H_DRY {
                let cw = (k.gn * hn).sqrt();
                let inv_h = 1.0 / hn;
                let (u, v) = (qx * inv_h, qy * inv_h);
                let a = if TWO_D {
                    (u.abs() + cw) * k.inv_dxh + (v.abs() + cw) * k.inv_dy
                } else {
                    (u.abs() + cw) * k.inv_dxh
                };
                st.amax = st.amax.max(a);
                st.speed_max = st.speed_max.max(norm(u, v));
            }
        }
        st
    }

    /// The Y faces between cell rows `fj − 1` and `fj` (`fj` in 0..=ny): per face, what it
    /// gives its high cell (row fj: H, HV, HU) and its low cell (row fj − 1: H to subtract,
    /// HV to add, HU to subtract). Returns the outflow rate through the domain's Y sides.
    fn y_face_row(&self, fj: usize, out: &mut [[f64; 6]]) -> f64 {
        let k = self.consts();
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        let (jl, jr) = (fj as isize - 1, fj as isize);
        let wall = (fj == 0 && self.bc.y_min == Boundary::Wall)
            || (fj == ny && self.bc.y_max == Boundary::Wall);
        let mut outflow = 0.0;
        let dxh = self.grid.dx / self.ph.plane.cos;
        let (vl, vr) = (self.view::<true>(jl), self.view::<true>(jr));
        let (vll, vrr) = if self.second {
            (self.view::<true>(jl - 1), self.view::<true>(jr + 1))
        } else {
            (vl, vr)
        };
        // Centred X differences of ζ and B̃ at column i of a row.
        let dx_diffs = |v: &RowView, i: isize| {
            let (a, b) = (v.get::<true>(i + 1), v.get::<true>(i - 1));
            (a.zeta() - b.zeta(), a.b - b.b)
        };
        for (i, o) in out.iter_mut().enumerate().take(nx) {
            let ii = i as isize;
            *o = [0.0; 6];
            let cl = vl.get::<true>(ii);
            let cr = vr.get::<true>(ii);
            if cl.h <= 0.0 && cr.h <= 0.0 {
                continue;
            }
            if cl.at_rest() && cr.at_rest() {
                let held = wall || {
                    let (dzl, dbl) = dx_diffs(&vl, ii);
                    let (dzr, dbr) = dx_diffs(&vr, ii);
                    let dz = 0.5 * (dzl + dzr);
                    let db = 0.5 * (dbl + dbr);
                    self.held(
                        cl.h,
                        cr.h,
                        (cr.zeta() - cl.zeta()) * k.inv_dy,
                        k.tan + dz * k.inv_2dxh,
                        1.0 - k.sin * dz * k.inv_2dx,
                        1.0 - k.sin * db * k.inv_2dx,
                    )
                };
                if held {
                    continue;
                }
            }
            // Second neighbours matter only to the second-order reconstruction.
            let (lm, rp) = if self.second {
                (vll.get::<true>(ii), vrr.get::<true>(ii))
            } else {
                (cl, cr)
            };
            let lrec = self.recon(&k, lm, cl, cr, false);
            let rrec = self.recon(&k, cl, cr, rp, false);
            let fl = hydrostatic_hll(lrec.plus, rrec.minus, k.gn);
            let (m, t) = (fl.mass * k.inv_dy, fl.tang * k.inv_dy);
            *o = [
                m,
                fl.mom_r * k.inv_dy + rrec.half_source,
                t,
                m,
                -fl.mom_l * k.inv_dy + lrec.half_source,
                t,
            ];
            if fj == 0 {
                outflow -= fl.mass * dxh;
            } else if fj == ny {
                outflow += fl.mass * dxh;
            }
        }
        outflow
    }

    /// Runs the stage over the whole grid.
    pub(crate) fn run(&self, out: Out<'_>, yfaces: &mut Vec<[f64; 6]>) -> Stats {
        let nx = self.grid.nx;
        let s = out.state;
        if !self.grid.is_2d() {
            return self.row::<false>(
                0,
                &mut s.h,
                &mut s.qx,
                &mut [],
                out.j,
                out.c,
                out.moving,
                &[],
            );
        }
        let ny = self.grid.ny;
        yfaces.resize(nx * (ny + 1), [0.0; 6]);
        let y_outflow: f64 = yfaces
            .par_chunks_mut(nx)
            .enumerate()
            .map(|(fj, row)| self.y_face_row(fj, row))
            .sum();
        let yf: &[[f64; 6]] = yfaces;
        let st = (
            s.h.par_chunks_mut(nx),
            s.qx.par_chunks_mut(nx),
            s.qy.par_chunks_mut(nx),
            out.j.par_chunks_mut(nx),
            out.c.par_chunks_mut(nx),
            out.moving.par_chunks_mut(nx),
        )
            .into_par_iter()
            .enumerate()
            .map(|(j, (h, qx, qy, jv, cv, mv))| self.row::<true>(j, h, qx, qy, jv, cv, mv, yf))
            .reduce(Stats::default, Stats::merge);
        Stats {
            outflow_rate: st.outflow_rate + y_outflow,
            ..st
        }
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

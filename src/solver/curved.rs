//! The finite-volume scheme for the general-topography model (eq. 32 in 2D, CURV in 1D):
//! thickness H normal to an arbitrary bed B(X, Y), over horizontal coordinates X = (X, Y),
//! with the curvature tensor 𝓗 = c³∇²B (eq. 33) and the corrected bed pressure
//! P_b = C g H c (1 + U′ᵗ𝓗U′/(g c))₊ (section 5, eq. 43). Same properties as the RPθ scheme
//! of [`super::scheme`]: positivity, mass to round-off, exact rest below the threshold, a
//! second-order option.
//!
//! This file is the scheme written face by face, the plain reference; the solver runs the
//! same arithmetic as a vectorised sweep (`solver::curved_sweep`), bit for bit the same
//! (`Solver::set_reference_kernel` switches back, and the tests compare the two).
//!
//! # The continuous system it discretises
//!
//! Per unit *horizontal* area the mass is m = H/c and the momentum P = m U′. Multiplying the
//! velocity equation of (32) by m and using the mass equation gives
//!
//! ```text
//! ∂t(H/c)    + ∇·(H U′)        = 0
//! ∂t(H U′/c) + ∇·(H U′ ⊗ U′)   = −(g H / c²) (𝓘 − ssᵗ) ∇η  + (H/c) A(U′)  − (H/c) F
//! η = H c + B,   A(U′) = [(sᵗ𝓗U′) U′ − (U′ᵗ𝓗U′) s] / c,
//! F = μ_b C g c (1 + U′ᵗ𝓗U′/(g c))₊ · U′ / |U|,   |U|² = c²|U′|² + (s·U′)²
//! ```
//!
//! |U| is the speed of the material (the norm of the 3D velocity of eq. 31) and η the
//! elevation of the free surface to the model's order. At rest, friction holds the material
//! where √(Gᵗ(𝓘 − ssᵗ)G) ≤ μ C c with G = ∇η: this is eq. (41) (its left side is
//! ‖(𝓘 − ssᵗ)G/c‖_topo).
//!
//! The pressure matrix (𝓘 − ssᵗ)/c² splits into its diagonal, α_X = (1 − s_X²)/c² and
//! α_Y = (1 − s_Y²)/c², which goes into the interface fluxes, and the off-diagonal
//! −s_X s_Y / c², applied in each cell to the pressure that the faces of the other direction
//! deliver. In 1D α_X = 1 exactly: CURV is Savage–Hutter with a variable slope angle, and 𝓗
//! enters only through the friction (A = 0 in 1D, `physics::topography`).
//!
//! # Discrete equations (first order)
//!
//! Cells of ΔX × ΔY hold H_k and q_k = H_k U′_k (stored), with the bed geometry
//! B_k, s_k, c_k, 𝓗_k of `physics::topography`. For a face f between L and R of normal
//! direction n (spacing d):
//!
//! 1. **Static hold.** Both cells at rest (q = 0): the face is held when
//!    √(Gᵗ(𝓘 − s_f s_fᵗ)G) / c_f ≤ μ_start(h̄) C_f, with G_n = (η_R − η_L)/d, G_t the mean of
//!    the two cells' centred tangential differences, (−s_f, c_f) the unit normal of the mean
//!    bed gradient of the two cells, and
//!    J_f = 1 − ((s_n H)_R − (s_n H)_L)/d − mean ∂_t(s_t H) (the Jacobian of the map
//!    x = X − sH of eq. 38; the paper's 1 − s·∇H to leading order), J_B̃ = 1 (the bed is its
//!    own reference). In 1D, |G|/|J_f| is *exactly* the slope of the chord between the two
//!    free-surface points (X − sH, B + cH) of eq. (30): with C = |J| a face is held iff that
//!    chord is within the repose angle. A held face exchanges nothing.
//! 2. **Moving faces** exchange the hydrostatic-reconstruction HLL flux (`solver::flux`) on
//!    the potential η: with face values c_f, α_f, the two sides enter as h = c_k H_k / c_f,
//!    z = B_k / c_f (so z* = max(B_L, B_R)/c_f and h* = (η_k − max B)₊ / c_f), and the
//!    effective gravity is g c_f α_f. The face gives mass flux F_m and normal momentum
//!    F_n − p(h*_k) to each side, tangential momentum F_t, and Π_k = (P̂ − p(h*_k))/α_f, the
//!    isotropic pressure part (P̂ the HLL interface pressure).
//!
//! The residuals of cell k, per unit horizontal area, R_m, R_P (sums over faces as in the RPθ
//! scheme) and Π (the pressure parts), give
//!
//! ```text
//! R_Px += −(s_X s_Y / c²) Π_Y,   R_Py += −(s_X s_Y / c²) Π_X            (2D only)
//! H^{n+1} = H^n + Δt c_k R_m
//! q*      = q^n + Δt c_k R_P + Δt H^n A(U′^n)                              (2D only)
//! q^{n+1} = q* · max(0, 1 − Δt μ_b C_k g c_k H^{n+1} (1 + U′ᵗ𝓗U′/(g c))₊ / |q*|_topo)
//! ```
//!
//! with |q|²_topo = c²|q|² + (s·q)². The switch `Physics::curvature = false` sets 𝓗 = 0 in the
//! friction factor (the paper's "SHALTOP (𝓗 = 0)", "CURV-J (𝓗 = 0)"). C_k is Table 1 at the
//! cell with centred differences (J_k = 1 − ∇·(sH), J_B̃ = 1).
//!
//! **Exact rest**, **positivity** (halve-and-redo), **mass** (Σ H_k/c_k ΔXΔY changes only by
//! the boundary fluxes) and the **second order** (minmod on H, η and the velocities, in-cell
//! source −α g H σ_η / d half through each face, Heun) are as in `solver::scheme`.
//!
//! **Limitation of first order.** Hydrostatic reconstruction on the full bed keeps every
//! lake at rest exactly, but at first order a layer thinner than the bed step between two
//! cells (c H < |ΔB|) feels only part of its weight: on a slope it is driven by ~g H²/2
//! instead of g H ΔB per face, and a film thinner than ~2 μ c ΔB stays on a slope steeper
//! than the friction angle (measured on Test 2 at Δx = 5 mm: 1.8 mm on the 45° face). The
//! second-order reconstruction of η removes this on smooth slopes: a linear bed is
//! reconstructed exactly, no face sees a step, and the in-cell source carries the full
//! weight (a uniform film accelerates at exactly g(sinθ − μ cosθ), `tests/topography.rs`).
//! The general-topography scenes therefore run at second order.

use rayon::prelude::*;

use super::H_DRY;
use super::flux::{Side, hydrostatic_hll};
use super::grid::{Boundaries, Boundary, Grid};
use super::lanes::{Span, wet_span};
use super::scheme::{Kernel, Physics, Stats, minmod};
use super::state::State;
use crate::physics::correction::Local;
use crate::physics::topography::{Topography, curvature_acceleration, pressure_factor};

/// What a face gives its cells, per unit horizontal area: [mass flux (L −, R +), normal
/// momentum to L, to R, tangential flux (L −, R +), isotropic pressure to L, to R].
pub(crate) type FaceOut = [f64; 6];

#[derive(Clone, Copy, Debug)]
struct GCell {
    h: f64,
    qx: f64,
    qy: f64,
    b: f64,
    sx: f64,
    sy: f64,
    c: f64,
    /// ∇B.
    bx: f64,
    by: f64,
}

impl GCell {
    #[inline]
    fn eta(&self) -> f64 {
        self.c * self.h + self.b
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

/// A cell's two reconstructed face states along one direction and half its in-cell sources.
#[derive(Clone, Copy, Debug)]
struct Recon {
    /// (H, η, u_n, u_t) at the low and high faces.
    minus: (f64, f64, f64, f64),
    plus: (f64, f64, f64, f64),
    half_source: f64,
    half_iso: f64,
}

/// |q|_topo = √(c²|q|² + (s·q)²): H times the material speed.
#[inline(always)]
pub(crate) fn topo_norm(c: f64, sx: f64, sy: f64, qx: f64, qy: f64) -> f64 {
    let sq = sx * qx + sy * qy;
    (c * c * (qx * qx + qy * qy) + sq * sq).sqrt()
}

/// √(Gᵗ(𝓘 − ssᵗ)G) / c: the driving slope compared with μ C at rest (eq. 41).
#[inline(always)]
pub(crate) fn driving_slope(c: f64, sx: f64, sy: f64, gx: f64, gy: f64) -> f64 {
    let sg = sx * gx + sy * gy;
    (gx * gx + gy * gy - sg * sg).max(0.0).sqrt() / c
}

/// Everything one stage of the general-topography scheme reads.
pub(crate) struct CurvedKernel<'a> {
    pub grid: &'a Grid,
    pub bc: Boundaries,
    pub ph: Physics,
    pub second: bool,
    pub topo: &'a Topography,
    pub input: &'a State,
    pub speed_max: f64,
    pub dt: f64,
    pub coulomb_mu: Option<f64>,
    /// What the stage reports besides the state (the sweep leaves out the rest; the
    /// reference kernel computes everything).
    pub needs: super::lanes::Needs,
}

impl CurvedKernel<'_> {
    #[inline(always)]
    fn cell<const TWO_D: bool>(&self, i: isize, j: isize) -> GCell {
        let g = self.grid;
        let (ii, wx) = Kernel::map(g.nx, self.bc.x_min, self.bc.x_max, i);
        let (jj, wy) = if TWO_D {
            Kernel::map(g.ny, self.bc.y_min, self.bc.y_max, j)
        } else {
            (0, false)
        };
        let k = jj * g.nx + ii;
        let (s, t) = (self.input, self.topo);
        let mut c = GCell {
            h: s.h[k],
            qx: s.qx[k],
            qy: if TWO_D { s.qy[k] } else { 0.0 },
            b: t.b[k],
            sx: t.sx[k],
            sy: if TWO_D { t.sy[k] } else { 0.0 },
            c: t.c[k],
            bx: t.bx[k],
            by: if TWO_D { t.by[k] } else { 0.0 },
        };
        if wx {
            c.qx = -c.qx;
        }
        if wy {
            c.qy = -c.qy;
        }
        c
    }

    /// The neighbour of (i, j) at offset `o` along the direction (X when `along_x`).
    #[inline(always)]
    fn nb<const TWO_D: bool>(&self, along_x: bool, i: isize, j: isize, o: isize) -> GCell {
        if along_x {
            self.cell::<TWO_D>(i + o, j)
        } else {
            self.cell::<TWO_D>(i, j + o)
        }
    }

    #[inline(always)]
    fn recon(&self, m: GCell, c: GCell, p: GCell, along_x: bool, d: f64) -> Recon {
        let (u, v) = c.vel();
        let (un, ut) = if along_x { (u, v) } else { (v, u) };
        if !self.second || c.h <= H_DRY {
            let s = (c.h, c.eta(), un, ut);
            return Recon {
                minus: s,
                plus: s,
                half_source: 0.0,
                half_iso: 0.0,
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
        let se = minmod(c.eta() - m.eta(), p.eta() - c.eta());
        let sun = minmod(un - unm, unp - un);
        let sut = minmod(ut - utm, utp - ut);
        // α = (1 − s_n²)/c² = 1 + (∂_t B)², as at the faces.
        let bt = if along_x { c.by } else { c.bx };
        let alpha = 1.0 + bt * bt;
        let iso = -0.5 * self.ph.g * c.h * se * (1.0 / d);
        Recon {
            minus: (
                c.h - 0.5 * sh,
                c.eta() - 0.5 * se,
                un - 0.5 * sun,
                ut - 0.5 * sut,
            ),
            plus: (
                c.h + 0.5 * sh,
                c.eta() + 0.5 * se,
                un + 0.5 * sun,
                ut + 0.5 * sut,
            ),
            half_source: alpha * iso,
            half_iso: iso,
        }
    }

    /// Centred tangential differences at (i, j): (∂_t η, ∂_t(s_t H)).
    #[inline]
    fn tangential<const TWO_D: bool>(&self, along_x: bool, i: isize, j: isize) -> (f64, f64) {
        if !TWO_D {
            return (0.0, 0.0);
        }
        let (a, b) = (
            self.nb::<TWO_D>(!along_x, i, j, 1),
            self.nb::<TWO_D>(!along_x, i, j, -1),
        );
        let d = if along_x { self.grid.dy } else { self.grid.dx };
        let st = |c: &GCell| if along_x { c.sy } else { c.sx };
        (
            (a.eta() - b.eta()) * (0.5 / d),
            (st(&a) * a.h - st(&b) * b.h) * (0.5 / d),
        )
    }

    /// The face between cell `l` = (i, j) and its neighbour at +1 along the direction.
    /// Returns what it gives (see [`FaceOut`]) and its mass flux × face length.
    #[inline(always)]
    fn face<const TWO_D: bool>(
        &self,
        along_x: bool,
        i: isize,
        j: isize,
        wall: bool,
        [lm, cl, cr, rp]: [GCell; 4],
    ) -> (FaceOut, f64) {
        if cl.h <= 0.0 && cr.h <= 0.0 {
            return ([0.0; 6], 0.0);
        }
        let (d, len) = if along_x {
            (self.grid.dx, if TWO_D { self.grid.dy } else { 1.0 })
        } else {
            (self.grid.dy, self.grid.dx)
        };
        let sn = |c: &GCell| if along_x { c.sx } else { c.sy };
        // The face's normal from the mean bed gradient ∇B of its two cells, so that s_f and
        // c_f are those of one unit normal, and α_f = (1 − s_n,f²)/c_f² = 1 + (∂_t B)_f²
        // (exactly 1 in 1D).
        let pick = |c: &GCell| if along_x { (c.bx, c.by) } else { (c.by, c.bx) };
        let ((bnl, btl), (bnr, btr)) = (pick(&cl), pick(&cr));
        let gn_b = 0.5 * (bnl + bnr);
        let gt_b = 0.5 * (btl + btr);
        let inv_cf = (1.0 + gn_b * gn_b + gt_b * gt_b).sqrt();
        let c_f = 1.0 / inv_cf;
        let inv_d = 1.0 / d;
        let (sn_f, st_f) = (gn_b * c_f, gt_b * c_f);
        let alpha = 1.0 + gt_b * gt_b;
        let inv_ad = inv_d / alpha;
        if cl.at_rest() && cr.at_rest() {
            let held = wall || {
                let (el, hl) = self.tangential::<TWO_D>(along_x, i, j);
                let (i2, j2) = if along_x { (i + 1, j) } else { (i, j + 1) };
                let (er, hr) = self.tangential::<TWO_D>(along_x, i2, j2);
                let g_n = (cr.eta() - cl.eta()) * inv_d;
                let g_t = 0.5 * (el + er);
                let slope = driving_slope(c_f, sn_f, st_f, g_n, g_t);
                let jac = 1.0 - (sn(&cr) * cr.h - sn(&cl) * cl.h) * inv_d - 0.5 * (hl + hr);
                let mu = self
                    .coulomb_mu
                    .unwrap_or_else(|| self.ph.friction.mu_start(0.5 * (cl.h + cr.h)));
                let corr = self.ph.correction.factor(&Local {
                    j: jac,
                    j_b: 1.0,
                    slope,
                    mu,
                    speed: 0.0,
                    speed_max: self.speed_max,
                });
                slope <= mu * corr
            };
            if held {
                return ([0.0; 6], 0.0);
            }
        }
        let lrec = self.recon(lm, cl, cr, along_x, d);
        let rrec = self.recon(cl, cr, rp, along_x, d);
        let side = |c: &GCell, (h, eta, un, ut): (f64, f64, f64, f64)| Side {
            h: c.c * h * inv_cf,
            z: (eta - c.c * h) * inv_cf,
            un,
            ut,
        };
        let fl = hydrostatic_hll(
            side(&cl, lrec.plus),
            side(&cr, rrec.minus),
            self.ph.g * c_f * alpha,
        );
        (
            [
                fl.mass * inv_d,
                -fl.mom_l * inv_d + lrec.half_source,
                fl.mom_r * inv_d + rrec.half_source,
                fl.tang * inv_d,
                -fl.pres_l * inv_ad + lrec.half_iso,
                fl.pres_r * inv_ad + rrec.half_iso,
            ],
            fl.mass * len,
        )
    }

    /// The X faces of row j that touch its cells `cells` (faces cells.lo..=cells.hi; the
    /// others have two dry sides); returns the outflow rate through X sides.
    fn x_faces<const TWO_D: bool>(&self, j: usize, cells: Span, out: &mut [FaceOut]) -> f64 {
        let nx = self.grid.nx;
        let jj = j as isize;
        let mut outflow = 0.0;
        if cells.is_empty() {
            return 0.0;
        }
        // A window of four cells slides along the row: each is fetched once.
        let f0 = cells.lo as isize;
        let mut w = [
            self.cell::<TWO_D>(f0 - 2, jj),
            self.cell::<TWO_D>(f0 - 1, jj),
            self.cell::<TWO_D>(f0, jj),
            self.cell::<TWO_D>(f0 + 1, jj),
        ];
        for (f, o) in out.iter_mut().enumerate().take(cells.hi + 1).skip(cells.lo) {
            let wall = (f == 0 && self.bc.x_min == Boundary::Wall)
                || (f == nx && self.bc.x_max == Boundary::Wall);
            if f > cells.lo {
                w = [w[1], w[2], w[3], self.cell::<TWO_D>(f as isize + 1, jj)];
            }
            let (v, q) = self.face::<TWO_D>(true, f as isize - 1, jj, wall, w);
            *o = v;
            if f == 0 {
                outflow -= q;
            } else if f == nx {
                outflow += q;
            }
        }
        outflow
    }

    /// Y faces between rows fj − 1 and fj in columns `cols` (the others have two dry
    /// sides and are neither computed nor read); returns the outflow rate through Y sides.
    fn y_faces(&self, fj: usize, cols: Span, out: &mut [FaceOut]) -> f64 {
        let ny = self.grid.ny;
        let wall = (fj == 0 && self.bc.y_min == Boundary::Wall)
            || (fj == ny && self.bc.y_max == Boundary::Wall);
        let mut outflow = 0.0;
        let (jl, second) = (fj as isize - 1, self.second);
        for (i, o) in out.iter_mut().enumerate().take(cols.hi).skip(cols.lo) {
            let ii = i as isize;
            let (cl, cr) = (self.cell::<true>(ii, jl), self.cell::<true>(ii, jl + 1));
            let w = if second {
                [
                    self.cell::<true>(ii, jl - 1),
                    cl,
                    cr,
                    self.cell::<true>(ii, jl + 2),
                ]
            } else {
                [cl, cl, cr, cr]
            };
            let (v, q) = self.face::<true>(false, ii, jl, wall, w);
            *o = v;
            if fj == 0 {
                outflow -= q;
            } else if fj == ny {
                outflow += q;
            }
        }
        outflow
    }

    /// The update of row j from its faces, with the friction projection.
    #[allow(clippy::too_many_arguments)]
    fn update_row<const TWO_D: bool>(
        &self,
        j: usize,
        cells: Span,
        // The X faces of this row (nx + 1).
        xf: &[FaceOut],
        yf: &[FaceOut],
        oh: &mut [f64],
        oqx: &mut [f64],
        oqy: &mut [f64],
        oj: &mut [f64],
        oc: &mut [f64],
        om: &mut [u8],
    ) -> Stats {
        let (nx, dt, g) = (self.grid.nx, self.dt, self.ph.g);
        let (inv_2dx, inv_2dy) = (0.5 / self.grid.dx, 0.5 / self.grid.dy);
        let jj = j as isize;
        let xrow = xf;
        let mut st = Stats::default();
        // Cells that stay dry: J = 1 (no thickness around).
        super::lanes::rest_outside::<TWO_D>(
            cells,
            [&mut *oh, &mut *oqx, &mut *oqy, &mut *oj, &mut *oc],
            om,
            |i| self.input.h[j * nx + i],
            |_| 1.0,
        );
        if cells.is_empty() {
            return st;
        }
        // The cells i − 1, i, i + 1 of the row, slid along it.
        let i0 = cells.lo as isize;
        let (mut xm, mut c) = (self.cell::<TWO_D>(i0 - 1, jj), self.cell::<TWO_D>(i0, jj));
        for i in cells.lo..cells.hi {
            let ii = i as isize;
            let k = j * nx + i;
            let xp = self.cell::<TWO_D>(ii + 1, jj);
            let (lo, hi) = (xrow[i], xrow[i + 1]);
            // This cell is the right side of its low face and the left side of its high face.
            let mut rm = lo[0] - hi[0];
            let mut rx = lo[2] + hi[1];
            let mut ry = lo[3] - hi[3];
            let pix = lo[5] + hi[4];
            if TWO_D {
                let (ylo, yhi) = (yf[j * nx + i], yf[(j + 1) * nx + i]);
                rm += ylo[0] - yhi[0];
                ry += ylo[2] + yhi[1];
                rx += ylo[3] - yhi[3];
                let piy = ylo[5] + yhi[4];
                let off = -c.sx * c.sy / (c.c * c.c);
                rx += off * piy;
                ry += off * pix;
            }
            let mut hn = c.h + dt * c.c * rm;
            if hn < 0.0 {
                if hn > -1e-13 * c.h.max(1e-3) {
                    hn = 0.0;
                } else {
                    st.negative = true;
                }
            }
            let (u0, v0) = c.vel();
            let mut qxs = c.qx + dt * c.c * rx;
            let mut qys = if TWO_D { c.qy + dt * c.c * ry } else { 0.0 };
            let t = self.topo;
            if TWO_D && c.h > H_DRY {
                let (ax, ay) = curvature_acceleration(
                    (c.sx, c.sy),
                    c.c,
                    (t.hxx[k], t.hxy[k], t.hyy[k]),
                    (u0, v0),
                );
                qxs += dt * c.h * ax;
                qys += dt * c.h * ay;
            }
            // Centred J = 1 − ∇·(sH) and driving slope √(Gᵗ(𝓘 − ssᵗ)G)/c at the cell.
            let mut jac = 1.0 - (xp.sx * xp.h - xm.sx * xm.h) * inv_2dx;
            let gx = (xp.eta() - xm.eta()) * inv_2dx;
            let mut gy = 0.0;
            if TWO_D {
                let (yp, ym) = (
                    self.cell::<TWO_D>(ii, jj + 1),
                    self.cell::<TWO_D>(ii, jj - 1),
                );
                jac -= (yp.sy * yp.h - ym.sy * ym.h) * inv_2dy;
                gy = (yp.eta() - ym.eta()) * inv_2dy;
            }
            let (mut qx, mut qy) = (0.0, 0.0);
            let mut corr = 1.0;
            if hn > H_DRY {
                let speed_old = if c.h > H_DRY {
                    topo_norm(c.c, c.sx, c.sy, c.qx, c.qy) * (1.0 / c.h)
                } else {
                    0.0
                };
                let mu = self
                    .coulomb_mu
                    .unwrap_or_else(|| self.ph.friction.mu(hn, speed_old, g));
                corr = self.ph.correction.factor(&Local {
                    j: jac,
                    j_b: 1.0,
                    slope: driving_slope(c.c, c.sx, c.sy, gx, gy),
                    mu,
                    speed: speed_old,
                    speed_max: self.speed_max,
                });
                let curv = if self.ph.curvature {
                    pressure_factor(t.quadratic(k, u0, v0), g, c.c)
                } else {
                    1.0
                };
                let qn = topo_norm(c.c, c.sx, c.sy, qxs, qys);
                let cap = dt * mu * corr * g * c.c * hn * curv;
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
            let (a, s) = cell_bound(self.grid, &self.ph, t, k, hn, qx, qy);
            st.amax = st.amax.max(a);
            st.speed_max = st.speed_max.max(s);
            (xm, c) = (c, xp);
        }
        st
    }

    /// Per row, the cells that can change in this stage: those with a wet cell (H > 0)
    /// among themselves and their four neighbours. Every face outside them has two dry
    /// sides and exchanges nothing.
    fn active_cells(&self) -> Vec<Span> {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        let h = &self.input.h;
        let wet: Vec<Span> = h.par_chunks(nx).map(wet_span).collect();
        let periodic_x = self.bc.x_min == Boundary::Periodic;
        (0..ny as isize)
            .map(|j| {
                let mut w = wet[j as usize];
                if self.grid.is_2d() {
                    for o in [-1, 1] {
                        let (jj, _) = Kernel::map(ny, self.bc.y_min, self.bc.y_max, j + o);
                        w = w.hull(wet[jj]);
                    }
                }
                if w.is_empty() {
                    Span::EMPTY
                } else if periodic_x {
                    // A wet cell at one end reaches the other end's cell.
                    Span { lo: 0, hi: nx }
                } else {
                    Span {
                        lo: w.lo.saturating_sub(1),
                        hi: (w.hi + 1).min(nx),
                    }
                }
            })
            .collect()
    }

    /// Runs the stage over the whole grid; `xf`, `yf` are face buffers kept between stages.
    pub(crate) fn run(
        &self,
        out: super::scheme::Out<'_>,
        xf: &mut Vec<FaceOut>,
        yf: &mut Vec<FaceOut>,
    ) -> Stats {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        let s = out.state;
        let active = self.active_cells();
        if !self.grid.is_2d() {
            xf.resize(nx + 1, [0.0; 6]);
            let outflow = self.x_faces::<false>(0, active[0], xf);
            let st = self.update_row::<false>(
                0,
                active[0],
                xf,
                &[],
                &mut s.h,
                &mut s.qx,
                &mut [],
                out.j,
                out.c,
                out.moving,
            );
            return Stats {
                outflow_rate: outflow,
                ..st
            };
        }
        yf.resize((ny + 1) * nx, [0.0; 6]);
        let y_out: f64 = yf
            .par_chunks_mut(nx)
            .enumerate()
            .map(|(fj, row)| {
                let below = if fj > 0 { active[fj - 1] } else { Span::EMPTY };
                let above = if fj < ny { active[fj] } else { Span::EMPTY };
                self.y_faces(fj, below.hull(above), row)
            })
            .sum();
        let yf: &[FaceOut] = yf;
        // The X faces of a row are computed next to its update, into a buffer per thread.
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
            .map_init(
                || vec![[0.0; 6]; nx + 1],
                |xrow, (j, (h, qx, qy, jv, cv, mv))| {
                    let x_out = self.x_faces::<true>(j, active[j], xrow);
                    let st = self.update_row::<true>(j, active[j], xrow, yf, h, qx, qy, jv, cv, mv);
                    Stats {
                        outflow_rate: st.outflow_rate + x_out,
                        ..st
                    }
                },
            )
            .reduce(Stats::default, Stats::merge);
        Stats {
            outflow_rate: st.outflow_rate + y_out,
            ..st
        }
    }
}

/// The wave-speed bound c(|U′_n| + √(g c α_n H))/Δ summed over directions, and the speed.
#[inline]
pub(crate) fn cell_bound(
    grid: &Grid,
    ph: &Physics,
    t: &Topography,
    k: usize,
    h: f64,
    qx: f64,
    qy: f64,
) -> (f64, f64) {
    if h <= H_DRY {
        return (0.0, 0.0);
    }
    let (inv_dx, inv_dy) = (1.0 / grid.dx, 1.0 / grid.dy);
    if grid.is_2d() {
        let geo = [t.c[k], t.sx[k], t.sy[k], t.bx[k], t.by[k]];
        wet_bound::<true>(ph.g, inv_dx, inv_dy, geo, h, qx, qy)
    } else {
        let geo = [t.c[k], t.sx[k], 0.0, t.bx[k], 0.0];
        wet_bound::<false>(ph.g, inv_dx, inv_dy, geo, h, qx, qy)
    }
}

/// `cell_bound` of a wet cell (H > H_DRY) with bed geometry `[c, s_X, s_Y, ∂X B, ∂Y B]`
/// (the Y parts 0 in 1D), without a branch: the sweeps call it in their vectorised loops.
#[inline(always)]
pub(crate) fn wet_bound<const TWO_D: bool>(
    g: f64,
    inv_dx: f64,
    inv_dy: f64,
    [c, sx, sy, bx, by]: [f64; 5],
    h: f64,
    qx: f64,
    qy: f64,
) -> (f64, f64) {
    let inv_h = 1.0 / h;
    let (u, v) = (qx * inv_h, qy * inv_h);
    // α_X = (1 − s_X²)/c² = 1 + (∂Y B)², α_Y = 1 + (∂X B)².
    let ax = 1.0 + by * by;
    let mut a = c * (u.abs() + (g * c * ax * h).sqrt()) * inv_dx;
    if TWO_D {
        let ay = 1.0 + bx * bx;
        a += c * (v.abs() + (g * c * ay * h).sqrt()) * inv_dy;
    }
    (a, topo_norm(c, sx, sy, qx, qy) * inv_h)
}

/// The wave-speed bound and maximum speed of a state.
pub(crate) fn wave_bound(grid: &Grid, ph: &Physics, t: &Topography, s: &State) -> (f64, f64) {
    let two_d = grid.is_2d();
    let (mut amax, mut smax) = (0.0f64, 0.0f64);
    for k in 0..s.h.len() {
        let qy = if two_d { s.qy[k] } else { 0.0 };
        let (a, sp) = cell_bound(grid, ph, t, k, s.h[k], s.qx[k], qy);
        amax = amax.max(a);
        smax = smax.max(sp);
    }
    (amax, smax)
}

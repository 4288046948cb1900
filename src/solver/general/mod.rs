//! The finite-volume scheme for the general-topography model (eq. 32 in 2D, CURV in 1D):
//! thickness H normal to an arbitrary bed B(X, Y), over horizontal coordinates X = (X, Y),
//! with the curvature tensor 𝓗 = c³∇²B (eq. 33) and the corrected bed pressure
//! P_b = C g H c (1 + U′ᵗ𝓗U′/(g c))₊ (section 5, eq. 43). Same properties as the RPθ scheme
//! of [`super::rp`]: positivity, mass to round-off, exact rest below the threshold, a
//! second-order option.
//!
//! [`reference`] is the scheme written face by face, the plain reference; the solver runs
//! the same arithmetic as a vectorised sweep ([`sweep`], through the sweep driver
//! `solver::sweep`), bit for bit the same (`Solver::set_reference_kernel` switches back, and
//! the tests compare the two).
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
//!    x = X − sH of eq. 38; the paper's 1 − s·∇H to leading order, which
//!    `Jacobian::Paper` takes instead: differences of H times s, `j_part`), J_B̃ = 1 (the bed
//!    is its own reference). In 1D, |G|/|J_f| is *exactly* the slope of the chord between the two
//!    free-surface points (X − sH, B + cH) of eq. (30): with C = |J| a face is held iff that
//!    chord is within the repose angle. A held face exchanges nothing. As in RPθ, the test
//!    allows the round-off of its own slope (a lake level to round-off is held without
//!    friction), and the tangential differences of η continue the free surface across a dry
//!    neighbour whose bed rises above it (`eta_seen`). A shoreline needs no rule of its own
//!    here: the reconstruction is on the full potential η, so a dry bed above the wet
//!    surface gives h* = 0 on both sides and the face exchanges exactly nothing.
//!    A wall mirrors the edge cell into its ghost (the normal velocity reversed), except the
//!    bed beyond an upslope wall, which the ghost continues linearly (`wall_ghost_bed`): a
//!    mirrored bed there would be flat, and the edge cell would lose the weight of its
//!    half-face and, at second order, its whole in-cell source (the minmod slope of η against
//!    a flat ghost is 0), so a thin layer against the wall stuck on a slope steeper than δ0.
//!    A wall face next to a cell at rest is held (the wall's reaction) unless the ghost's
//!    bed rises; then the static test above decides, as for any face, and a wall it does not
//!    hold gives the edge cell its pressure and weight. A wall face passes no mass and no
//!    tangential momentum (with a mirrored ghost both are zero by symmetry; with a continued
//!    bed they are set to zero).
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
//! cell with centred differences (J_k = 1 − ∇·(sH), or 1 − s·∇H under `Jacobian::Paper`;
//! J_B̃ = 1).
//!
//! **Exact rest**, **positivity** (halve-and-redo), **mass** (Σ H_k/c_k ΔXΔY changes only by
//! the boundary fluxes) and the **second order** (minmod on H, η and the velocities, in-cell
//! source −α g H σ_η / d half through each face, Heun) are as in `solver::rp`.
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

pub(crate) mod reference;
pub(crate) mod sweep;

/// The bed of a wall's ghost cell `m` cells (1 or 2) beyond the edge cell, whose bed is `b`
/// and bed slope along the direction `slope`, on the `high` or low side: the bed continued
/// linearly, b ± m d slope, where it rises beyond the wall (an upslope wall), so that the
/// edge cell feels the weight the continued bed gives it; None where it does not rise, and
/// the ghost mirrors the edge cell (its bed included) as the reflection of a vertical wall.
#[inline(always)]
pub(crate) fn wall_ghost_bed(b: f64, slope: f64, m: usize, d: f64, high: bool) -> Option<f64> {
    let m = m as f64;
    if high && slope > 0.0 {
        Some(b + m * d * slope)
    } else if !high && slope < 0.0 {
        Some(b - m * d * slope)
    } else {
        None
    }
}

/// One direction's part of the divergence term of J over a difference from `m` to `p` (each
/// (s, H), s the bed slope along that direction), before division by the spacing, as the
/// reading `physics::readings::Jacobian` says: `Divergence` (J = 1 − ∇·(sH)) s₊H₊ − s₋H₋;
/// `Paper` (J = 1 − s·∇H, eq. 32) s_at (H₊ − H₋), with s_at the slope where J is taken.
/// With s_at the mean of s₋ and s₊ the two differ by exactly H̄ (s₊ − s₋) (the discrete
/// product rule), i.e. by H ∇·s.
#[inline(always)]
pub(crate) fn j_part(
    paper: bool,
    s_at: f64,
    (s_m, h_m): (f64, f64),
    (s_p, h_p): (f64, f64),
) -> f64 {
    if paper {
        s_at * (h_p - h_m)
    } else {
        s_p * h_p - s_m * h_m
    }
}

use crate::physics::topography::Topography;
use crate::solver::H_DRY;
use crate::solver::family::Family;
use crate::solver::grid::Grid;
use crate::solver::heun::{self, CellBound};
use crate::solver::params::Physics;
use crate::solver::stage::{Out, Stage, Stats};
use crate::solver::state::State;
use crate::solver::sweep::{self as driver, Band, Cache};

/// The general-topography model of a run: the bed geometry, and the buffers of its two
/// kernels.
#[derive(Clone, Debug)]
pub struct GeneralModel {
    pub topography: Topography,
    /// Step with the plain face-by-face kernel (`reference`) instead of the sweep.
    reference: bool,
    /// The sweep's buffers, one per band of rows.
    bands: Cache<Vec<Band<sweep::Padded, sweep::Faces, sweep::Work>>>,
    /// The bed geometry padded for the sweep, built on first use.
    padded: Cache<sweep::PaddedTopo>,
    /// The reference kernel's X faces in 1D (2D computes them per row), and Y faces.
    xfaces: Vec<reference::FaceOut>,
    yfaces: Vec<reference::FaceOut>,
}

impl GeneralModel {
    /// The model over the bed geometry `topography`.
    pub fn new(topography: Topography) -> Self {
        GeneralModel {
            topography,
            reference: false,
            bands: Default::default(),
            padded: Default::default(),
            xfaces: Vec::new(),
            yfaces: Vec::new(),
        }
    }
}

/// What one stage of the general-topography scheme reads: the stage and the bed geometry.
pub(crate) struct Kernel<'a> {
    pub stage: Stage<'a>,
    pub topo: &'a Topography,
}

impl Family for GeneralModel {
    fn bed(&self) -> &[f64] {
        &self.topography.b
    }

    fn topography(&self) -> Option<&Topography> {
        Some(&self.topography)
    }

    fn stage(&mut self, stage: Stage<'_>, out: Out<'_>) -> Stats {
        let kernel = Kernel {
            stage,
            topo: &self.topography,
        };
        if self.reference {
            kernel.run(out, &mut self.xfaces, &mut self.yfaces)
        } else {
            self.padded.0.ensure(stage.grid, stage.bc, &self.topography);
            let swept = sweep::Swept {
                k: &kernel,
                padded: &self.padded.0,
            };
            driver::run(&swept, out, &mut self.bands.0)
        }
    }

    fn wave_bound(&self, grid: &Grid, ph: &Physics, s: &State) -> (f64, f64) {
        wave_bound(grid, ph, &self.topography, s)
    }

    /// The horizontal area ΔX ΔY (the volume of cell k is H_k / c_k times it).
    fn cell_area(&self, grid: &Grid, _ph: &Physics) -> f64 {
        grid.dx * grid.dy
    }

    fn mass_sum(&self, h: &[f64]) -> f64 {
        h.iter().zip(&self.topography.c).map(|(h, c)| h / c).sum()
    }

    #[inline]
    fn volume(&self, k: usize, h: f64, area: f64) -> f64 {
        h / self.topography.c[k] * area
    }

    /// The norm of the 3D velocity of eq. (31), √(c²|U′|² + (s·U′)²).
    #[inline]
    fn speed(&self, k: usize, u: f64, v: f64) -> f64 {
        let t = &self.topography;
        let su = t.sx[k] * u + t.sy[k] * v;
        (t.c[k] * t.c[k] * (u * u + v * v) + su * su).sqrt()
    }

    /// Eq. (30): X − s w, B + c w.
    fn point(&self, grid: &Grid, _ph: &Physics, i: usize, j: usize, w: f64) -> (f64, f64, f64) {
        let k = grid.idx(i, j);
        let t = &self.topography;
        let (x, y) = (grid.x(i), grid.y(j));
        (x - t.sx[k] * w, t.b[k] + t.c[k] * w, y - t.sy[k] * w)
    }

    /// √(Gᵗ(𝓘 − ssᵗ)G) / (c |J|), G = ∇(cH + B), J = 1 − ∇·(sH) (eq. 41; in 1D exactly
    /// the Cartesian slope of the free surface).
    fn cartesian_slope(&self, grid: &Grid, _ph: &Physics, h: &[f64], i: usize, j: usize) -> f64 {
        let g = grid;
        let t = &self.topography;
        let eta = |k: usize| t.c[k] * h[k] + t.b[k];
        let k = g.idx(i, j);
        let (il, ir) = (i.saturating_sub(1), (i + 1).min(g.nx - 1));
        let dx = (ir - il).max(1) as f64 * g.dx;
        let (kl, kr) = (g.idx(il, j), g.idx(ir, j));
        let gx = (eta(kr) - eta(kl)) / dx;
        let mut jac = 1.0 - (t.sx[kr] * h[kr] - t.sx[kl] * h[kl]) / dx;
        let mut gy = 0.0;
        if g.is_2d() {
            let (jl, jr) = (j.saturating_sub(1), (j + 1).min(g.ny - 1));
            let dy = (jr - jl).max(1) as f64 * g.dy;
            let (kl, kr) = (g.idx(i, jl), g.idx(i, jr));
            gy = (eta(kr) - eta(kl)) / dy;
            jac -= (t.sy[kr] * h[kr] - t.sy[kl] * h[kl]) / dy;
        }
        let sg = t.sx[k] * gx + t.sy[k] * gy;
        (gx * gx + gy * gy - sg * sg).max(0.0).sqrt() / (t.c[k] * jac.abs())
    }

    fn set_reference_kernel(&mut self, on: bool) {
        self.reference = on;
    }
}

impl CellBound for GeneralModel {
    #[inline(always)]
    fn average_chunk<const TWO_D: bool>(&self, grid: &Grid, ph: &Physics, chunk: heun::Chunk<'_>) {
        let t = &self.topography;
        let (k0, n) = (chunk.k0, chunk.out[0].len());
        let (c, sx, sy, bx, by) = (
            &t.c[k0..k0 + n],
            &t.sx[k0..k0 + n],
            &t.sy[k0..k0 + n],
            &t.bx[k0..k0 + n],
            &t.by[k0..k0 + n],
        );
        let (g, inv_dx, inv_dy) = (ph.g, 1.0 / grid.dx, 1.0 / grid.dy);
        heun::average_cells::<TWO_D, _>(chunk, |i, h, qx, qy| {
            let geo = if TWO_D {
                [c[i], sx[i], sy[i], bx[i], by[i]]
            } else {
                [c[i], sx[i], 0.0, bx[i], 0.0]
            };
            wet_bound::<TWO_D>(g, inv_dx, inv_dy, geo, h, qx, qy)
        });
    }
}

/// η of a neighbour as the free surface of a cell with surface `eta_c` sees it: a dry
/// neighbour (H ≤ H_DRY) whose bed is at or above that surface bounds the layer without
/// being part of its surface, so the surface is continued there (a lake's tangential slope
/// at its shoreline is then its own, zero). Elsewhere the neighbour's η itself.
#[inline(always)]
pub(crate) fn eta_seen(eta: f64, h: f64, eta_c: f64) -> f64 {
    if h <= H_DRY && eta >= eta_c {
        eta_c
    } else {
        eta
    }
}

/// The held test's allowance for round-off in the driving slope (`stage::ROUND_OFF`): a lake
/// level to round-off must be held even without friction.
#[inline(always)]
pub(crate) fn round_off_allowance(eta_l: f64, eta_r: f64, inv_d: f64, inv_dt: f64) -> f64 {
    crate::solver::stage::ROUND_OFF * (eta_l.abs() + eta_r.abs()) * (inv_d + inv_dt)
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

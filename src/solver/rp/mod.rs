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
//! This is eq. (32) reduced to a plane, s = (sinθ, 0), c = cosθ: the matrix
//! (𝓘 − ssᵗ)/c = diag(c, 1/c) of (32) makes the cross-slope pressure g_n ∂Y H, the isotropic
//! Savage–Hutter form, with V = c U′_y (eq. 41). Eq. (37) as printed is *not* the same: it
//! writes g cosθ ∇ for both components of U′, which for the lateral acceleration gives
//! −g cos³θ ∂Yζ in terms of V instead of −g cosθ ∂Yζ. The code follows eqs. (32)/(41).
//! The driving slope at rest is S = (tanθ + ∂X̂ζ, ∂Yζ) = (∂Xη, ∂Yη / cosθ), η = B̄ + cosθ ζ,
//! and the model holds a pile at rest where |S| ≤ μ C (eq. 11, 14, 41). With C = |J|,
//! J = 1 − sinθ ∂X ζ, this is the physical criterion |∂x η| ≤ μ in 1D (eq. 9, 12).
//!
//! # Discrete equations (first order)
//!
//! Cells k of size ΔX̂ × ΔY hold H_k, (HU)_k, (HV)_k and B̃_k. For every face f between a
//! left cell L and a right cell R (in the face's normal direction, of spacing d = ΔX̂ or ΔY):
//!
//! 1. **Static hold** (`solver::hold`, one pure function for X and Y faces and both models).
//!    If both cells are at rest (momentum exactly zero), the face is
//!    *held* when the discrete driving slope across it is inside the friction cone:
//!    |S_f| ≤ μ_start(h̄_f) · C_f, with, for an X face,
//!    S_f = (tanθ + (ζ_R − ζ_L)/ΔX̂, ½(∂Yζ_L + ∂Yζ_R)), J_f = 1 − sinθ (ζ_R − ζ_L)/ΔX,
//!    J_B̃,f = 1 − sinθ (B̃_R − B̃_L)/ΔX, h̄_f = ½(H_L + H_R), C_f from Table 1 with |U| = 0
//!    (∂Yζ is the centred difference; a Y face swaps the roles). In 1D, |S_f|/|J_f| is
//!    exactly the slope of the chord between the two free-surface points (x, η) of the cells
//!    in Cartesian coordinates (eq. 12): the hold is the paper's threshold of motion applied
//!    to the discrete free surface. The comparison allows the round-off of the slope's own
//!    computation, 16 ε times the magnitudes it is computed from (`ROUND_OFF`), so that a
//!    lake level to round-off is held even without friction (δ0 = 0).
//!
//!    At a **shoreline** (one side dry, H ≤ H_DRY) the face is also held whenever the dry
//!    side's bed is not below the wet side's free surface continued along a level surface
//!    (s_n ≤ 0 with the low side dry, s_n ≥ 0 with the high side dry: ζ + X̂ tanθ of the
//!    dry side at or above that of the wet side): nothing can flow across, whatever the
//!    friction, as in the continuum, where a lake meets a rising shore. For the same reason
//!    the tangential differences ∂ζ seen by a face or a cell continue the free surface across
//!    a dry neighbour whose bed rises above it (`sweep::surface_seen`), so that a lake's
//!    surface slope at its shoreline is its own, zero, not that of the shore.
//!
//!    A wall face next to a cell at rest is held, the wall supplying the normal reaction to
//!    what presses against it, unless the potential rises beyond it (an upslope wall: see
//!    "Walls" below; then the static test decides). A held face exchanges **nothing**: no mass flux, and neither the pressure,
//!    bed and gravity terms it carries (below) nor the numerical diffusion that makes sloped
//!    piles creep under a plain hydrostatic-reconstruction scheme. Friction can hold the
//!    jump, so no wave leaves the face. This is the "waves that friction can hold are
//!    suppressed" treatment of static Coulomb friction at interfaces. The discrete rest
//!    criterion of a cell is therefore that of its faces: a cell at rest stays at rest
//!    exactly when all its faces are held; a cell with one held face and one open face
//!    feels the terms of the open face only (a one-sided criterion next to the hold).
//!
//!    **The discrete rest criterion**, written out (issue 16, item 2). A cell k at rest stays
//!    at rest after a step exactly when the friction projection below cancels its momentum
//!    residual: |R_q| ≤ μ_b C_k g_n H_k^{n+1} (per unit Δt). With every face held, R_q = 0
//!    and this holds bit for bit. With one X face held and the other open (1D), R_q is the
//!    open face's part alone: its momentum flux against the cell's face pressure P_k, over
//!    ΔX̂, about half of that face's driving force g_n H S_f. The continuum criterion is
//!    centred, |g_n ∂X̂ζ + g sinθ| ≤ μ C g_n: the one-sided one keeps the cell's whole
//!    friction against half of the pressure and gravity terms, so a cell beside a held face
//!    starts only when its open face is twice as steep as its friction. While an open face
//!    between two resting cells also passed HLL's diffusion of mass (the one-sided
//!    criterion still does), that error was hidden: the mass moved though the cells stayed
//!    "at rest". In 2D the same holds face by face.
//!
//!    **The centred criterion** (`RestCriterion::Centred`, RPθ's default since issue 21;
//!    the general model has only the one-sided one). A cell k at rest with at least one held face *and* at least one open face
//!    also receives, from each held face f, half of the continuum's driving force at its
//!    own thickness, −½ g_n H_k S_f, with S_f the face's driving slope of the hold test
//!    (tanθ + (ζ_R − ζ_L)/ΔX̂ on an X face, (ζ_R − ζ_L)/ΔY on a Y face; the free surface
//!    continued level across a dry shore above it, so that a shore gives nothing), and
//!    still no mass. With an open face on the other side, its momentum residual is then the
//!    open face's terms plus the held face's half: the discrete form of the centred
//!    |g_n ∂X̂ζ + g sinθ| ≤ μ C g_n, and the friction projection decides. A cell whose faces
//!    are all held still receives nothing (exact rest bit for bit), and a cell with no held
//!    face is unaffected, so the two criteria differ only at the edges of a static region.
//!    A held wall face counts as held (its ghost mirrors the potential: S_f ≈ 0). The held
//!    face's own
//!    hydrostatic-reconstruction momentum flux would be the wrong term here: it is
//!    −g_n(h_R² − h_L²)/(4d) on a flat bed, a pressure difference that, with no mass
//!    crossing, gives a thin cell beside a thick one an acceleration ~ g_n h_R²/(h_L d)
//!    (tried first: 41 m/s in a pile that moves at 0.25 m/s). What the two criteria do to
//!    releases that stop, by grid refinement: `docs/refinement.md`.
//! 2. **Moving faces** (not held) exchange the hydrostatic-reconstruction HLL flux
//!    (`solver::flux`) on the whole potential z = B̃ + X̂ tanθ (on Y faces z = B̃): mass
//!    flux F_H, normal momentum F_n − P_L to L and F_n − P_R to R, tangential momentum F_t,
//!    with P_k = p(h*_k) = g_n h*_k²/2 plus the subcell correction and the weight over the
//!    step (`solver::flux`), which make a layer of any uniform thickness on a uniform slope
//!    (the plane's and B̃'s) feel exactly its weight at first order. An X face's potential
//!    on its R side is measured from L: z_R = B̃_R + tanθ ΔX̂, z_L = B̃_L.
//! 3. **No transport at zero velocity** (centred criterion). A face between two cells at rest
//!    that is not held passes no mass (and so no tangential momentum), and gives each cell
//!    the driving force at its own thickness, −½ g_n H_k S_f, as a held face does under the
//!    centred criterion (`Faces::at_rest`): the cells gain momentum before any mass moves.
//!    In the continuum ∂t H = −∂X̂(HU) is zero where U is; HLL's diffusion
//!    s_L s_R (h*_R − h*_L)/(s_R − s_L) would move mass across such a face at once, and if
//!    friction then held both cells the step would call them "at rest" while their thickness
//!    changed (a kink on a resting slope moved 1.1 mm across its face in 1 ms so). The
//!    face's own pressure terms would be wrong without the mass: beside a thick cell they
//!    give a thin one g_n h_R²/(4 h_L d), unbounded as h_L → 0 (tried: films shot from a
//!    poured cone's rim across the table to the walls); the driving force at the cell's own
//!    thickness gives it g_n S_f/2, as the continuum does. A cell
//!    that ends a step with zero momentum then has the thickness it started with, unless mass
//!    crossed a face shared with a moving neighbour. Under either criterion the moving flags
//!    count a cell whose thickness changed as moving (`Solver::moving`: momentum, or a
//!    thickness that changed), so no step reports as rest what is not. The centred
//!    criterion and this rule belong together: with no mass moving at zero velocity, the
//!    one-sided criterion's factor of two above would hold cells whose faces are open.
//!
//! The residual of cell k is the sum of what its faces give it:
//!
//! ```text
//! R_H  = Σ_f ±F_H / d
//! R_qn = Σ_f ∓(F_n − P_k) / d
//! ```
//!
//! (upper sign for the face on the cell's low side). When no face is held this is the
//! hydrostatic reconstruction scheme on the whole potential, the plane's gravity included.
//!
//! # Off rest: why the potential includes the plane
//!
//! A lake at rest on RPθ has a level Cartesian surface, w = ζ + X̂ tanθ constant: its ζ falls
//! by tanθ ΔX̂ from cell to cell. With B̃ alone in the reconstruction and the plane's gravity
//! as a source (−½ g sinθ H_k from each X face, as this scheme had), an open face of a lake
//! saw h*_L ≠ h*_R: HLL's diffusion moved mass downslope across it and the pressure difference
//! g_n(h*_L² − h*_R²)/2 did not cancel the centred gravity halves, so a lake was balanced only
//! while the hold test kept every face shut. Disturbed (a 2 mm bump, δ0 = 0), the lake of
//! issue 21 reached 12 m/s at order 1 and crept up its bowl. With the plane in the potential
//! (Audusse et al. 2004 on z = B̃ + X̂ tanθ), a lake has h*_L = h*_R at every face and gives
//! nothing whether or not the face is held; the same bump now oscillates at mm/s and decays
//! (`tests/physics.rs::off_rest`). Plain hydrostatic reconstruction would then cost two
//! things the source form had: a uniform layer's acceleration exact to round-off (it is
//! driven by g(h Δz − Δz²/2)/d) and thin films on steep steps (a layer thinner than the step
//! per cell is driven by ~g h²/2d and sticks); the subcell correction of Chen & Noelle (2017)
//! and the weight over the step restore both (`solver::flux`). At second order w (not ζ) is
//! reconstructed, so a lake's and a uniform layer's face values are exact.
//!
//! **Walls.** A wall's ghost cells mirror the potential (z of the ghost = z of the cell
//! inside it), the reflection of a wall normal to the plane: it passes no mass and a lake
//! against it feels nothing. Where the potential rises beyond the wall (an upslope wall, the
//! plane's or B̃'s slope), the ghosts continue it linearly (`sweep::wall_ghosts`), so the edge
//! cell keeps its half-cell's weight and, at second order, its in-cell source: a layer on a
//! slope steeper than its friction slides away from the wall as the interior does, and one
//! below it stays. A wall face passes no mass; next to a cell at rest it is held unless the
//! potential rises beyond it, and then the static test decides.
//!
//! Then
//!
//! ```text
//! H^{n+1}  = H^n + Δt R_H
//! q*       = q^n + Δt R_q
//! q^{n+1}  = q* · max(0, 1 − Δt μ̃ C_k g_n H^{n+1} / |q*|) / (1 + Δt C_k g_n μ′),
//! μ̃ = μ_b − μ′ |u^n|
//! ```
//!
//! The last line is the friction projection (an implicit Coulomb step): friction removes at
//! most what would stop the cell, never reverses it, and stops it exactly. μ_b is evaluated
//! with H^{n+1} and the speed at time n (so μ_start for material at rest), and μ′ is its rate
//! ∂μ_b/∂|u| there where friction grows with speed (Pouliquen's Fr > β; 0 for Coulomb and
//! for Fr ≤ β, `FrictionLaw::mu_and_rate`).
//!
//! **Friction.** With μ′ = 0 the line is the explicit projection, bit for bit. Where μ′ > 0
//! it takes μ_b(|u^{n+1}|) ≈ μ_b(|u^n|) + μ′ (|u^{n+1}| − |u^n|): linearly implicit in the
//! speed. Found by the steady-flow test (`tests/physics.rs`, `pouliquen_flow`): friction
//! relaxes a uniform Pouliquen flow to its steady speed at the rate λ = g_n C μ′, and taken
//! explicitly it overshoots once Δt λ > 1 and settles into a two-step cycle once Δt λ > 2 (a
//! 3 mm layer on 24° with 5 cm cells, Δt ≈ 0.24 s, λ = 8.8 /s: 0.032 and 0.061 m/s in turn,
//! against the closed form 0.0445 m/s). Linearly implicit, the approach is monotone for any
//! Δt and the fixed point is unchanged (at a steady state |u^{n+1}| = |u^n| and the line is
//! the explicit one), so steady flows have exactly the closed-form Froude number.
//! C_k is Table 1 at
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
//! Option `order = 2`: H, the free surface w = ζ + X̂ tanθ (ζ across) and the velocities are
//! reconstructed linearly with the minmod limiter (dry cells stay first order; a mirrored
//! wall gives its edge cell a level surface), the face values feed the same flux, and each
//! cell adds the in-cell part of the well-balanced source, −g_n H_k σ_w / d (σ_w the limited
//! difference of w, the plane's gravity included), half through each of its two faces in
//! that direction, so that a held face again removes everything it carries. Time stepping is
//! Heun's SSP-RK2: two such stages, then the average of the initial and final states,
//! except that a wet cell whose momentum is zero after both stages (friction held it at
//! each) ends the step at rest (`solver::heun`, "cells at rest"): the average would keep half its
//! initial momentum, which halves every step and never reaches zero, so the faces of a
//! deposit would never be held again and it would creep.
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
//! [`sweep`] lays these equations out for the sweep driver (`solver::sweep`): bands of rows
//! in parallel, a ring of five padded input rows per band, every face computed once, and
//! only the cells a wet cell can reach swept (the others provably stay dry and at rest).
//! None of this changes a bit of the results: the operations are those of the face-by-face
//! form above, in the same order (the sweep replaced a face-by-face kernel and reproduced
//! its output files byte for byte on 21 runs of the shipped scenes, walls and periodic
//! sides included; `tests/topography.rs::reference_path` compares it with the plain
//! general-model kernel on a flat bed, where the equations coincide).

mod sweep;

use crate::solver::H_DRY;
use crate::solver::family::Family;
use crate::solver::flux::norm;
use crate::solver::grid::Grid;
use crate::solver::heun::{self, CellBound};
use crate::solver::params::Physics;
use crate::solver::stage::{Out, Stage, Stats};
use crate::solver::state::State;
use crate::solver::sweep::{self as driver, Band, Cache};

/// The RPθ model of a run: the bed offset B̃ over the reference plane, and the sweep's
/// buffers.
#[derive(Clone, Debug)]
pub struct ReferencePlaneModel {
    /// B̃ per cell.
    pub bed: Vec<f64>,
    /// The sweep's buffers, one per band of rows.
    bands: Cache<Vec<Band<sweep::Padded, sweep::Faces, sweep::Work>>>,
}

impl ReferencePlaneModel {
    /// The model over the bed offset `bed` (B̃ per cell).
    pub fn new(bed: Vec<f64>) -> Self {
        ReferencePlaneModel {
            bed,
            bands: Default::default(),
        }
    }
}

impl Family for ReferencePlaneModel {
    fn bed(&self) -> &[f64] {
        &self.bed
    }

    fn stage(&mut self, stage: Stage<'_>, out: Out<'_>) -> Stats {
        let kernel = Kernel {
            stage,
            bed: &self.bed,
        };
        driver::run(&kernel, out, &mut self.bands.0)
    }

    fn wave_bound(&self, grid: &Grid, ph: &Physics, s: &State) -> (f64, f64) {
        wave_bound(grid, ph, s)
    }

    /// ΔX̂ ΔY.
    fn cell_area(&self, grid: &Grid, ph: &Physics) -> f64 {
        grid.dx / ph.plane.cos * grid.dy
    }

    fn mass_sum(&self, h: &[f64]) -> f64 {
        h.iter().sum::<f64>()
    }

    #[inline]
    fn volume(&self, _k: usize, h: f64, area: f64) -> f64 {
        h * area
    }

    /// |(U, V)|.
    #[inline]
    fn speed(&self, _k: usize, u: f64, v: f64) -> f64 {
        norm(u, v)
    }

    /// Eq. (5).
    fn point(&self, grid: &Grid, ph: &Physics, i: usize, j: usize, w: f64) -> (f64, f64, f64) {
        let k = grid.idx(i, j);
        let (cx, cz) = ph.plane.to_cartesian(grid.x(i), self.bed[k] + w);
        (cx, cz, grid.y(j))
    }

    /// |∂x η| from centred differences of ζ = H + B̃ (one-sided at the domain's edges):
    /// |(tanθ + cosθ ∂Xζ, ∂Yζ)| / |J|, J = 1 − sinθ ∂Xζ (eqs. 12, 41).
    fn cartesian_slope(&self, grid: &Grid, ph: &Physics, h: &[f64], i: usize, j: usize) -> f64 {
        let g = grid;
        let p = ph.plane;
        let zeta = |i: usize, j: usize| h[g.idx(i, j)] + self.bed[g.idx(i, j)];
        let (il, ir) = (i.saturating_sub(1), (i + 1).min(g.nx - 1));
        let dzx = (zeta(ir, j) - zeta(il, j)) / ((ir - il).max(1) as f64 * g.dx);
        let dzy = if g.is_2d() {
            let (jl, jr) = (j.saturating_sub(1), (j + 1).min(g.ny - 1));
            (zeta(i, jr) - zeta(i, jl)) / ((jr - jl).max(1) as f64 * g.dy)
        } else {
            0.0
        };
        let jac = 1.0 - p.sin * dzx;
        (p.tan + p.cos * dzx).hypot(dzy) / jac.abs()
    }
}

impl CellBound for ReferencePlaneModel {
    #[inline(always)]
    fn average_chunk<const TWO_D: bool>(&self, grid: &Grid, ph: &Physics, chunk: heun::Chunk<'_>) {
        let gn = ph.g * ph.plane.cos;
        let dxh = grid.dx / ph.plane.cos;
        let dy = grid.dy;
        heun::average_cells::<TWO_D, _>(chunk, |_, h, qx, qy| {
            wet_bound::<TWO_D>(gn, dxh, dy, h, qx, qy)
        });
    }
}

/// What one stage of the RPθ scheme reads: the stage and the bed offset B̃.
pub(crate) struct Kernel<'a> {
    pub stage: Stage<'a>,
    pub bed: &'a [f64],
}

/// Constants of a stage. Divisions by the grid spacings are multiplications by their
/// reciprocals: the divider is the kernel's bottleneck (a third of its cycles went to
/// divisions by constants).
pub(crate) struct Consts {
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
    /// tanθ ΔX̂: how much ζ falls over one cell along a level free surface, and how much the
    /// plane's part of the potential z = B̃ + X̂ tanθ rises.
    tan_dxh: f64,
}

impl Consts {
    pub(super) fn of(s: &Stage) -> Consts {
        let p = s.ph.plane;
        let (dx, dy) = (s.grid.dx, s.grid.dy);
        let dxh = dx / p.cos;
        Consts {
            gn: s.ph.g * p.cos,
            dy,
            sin: p.sin,
            tan: p.tan,
            inv_dxh: 1.0 / dxh,
            inv_dy: 1.0 / dy,
            inv_2dxh: 0.5 / dxh,
            inv_2dx: 0.5 / dx,
            inv_2dy: 0.5 / dy,
            inv_dx: 1.0 / dx,
            tan_dxh: p.tan * dxh,
        }
    }

    /// 1/d along the normal of the faces of one axis (`ALONG_X`: X faces, d = ΔX̂; Y faces,
    /// d = ΔY).
    #[inline(always)]
    pub(super) fn inv_n<const ALONG_X: bool>(&self) -> f64 {
        if ALONG_X { self.inv_dxh } else { self.inv_dy }
    }

    /// 1/(2d) across those faces (centred tangential differences).
    #[inline(always)]
    pub(super) fn inv_2t<const ALONG_X: bool>(&self) -> f64 {
        if ALONG_X { self.inv_2dy } else { self.inv_2dxh }
    }

    /// tanθ along the normal (the plane's slope: X faces only).
    #[inline(always)]
    pub(super) fn tan_n<const ALONG_X: bool>(&self) -> f64 {
        if ALONG_X { self.tan } else { 0.0 }
    }

    /// How much the plane's part of the potential z = B̃ + X̂ tanθ rises from a face's low
    /// cell to its high one: tanθ ΔX̂ on X faces, 0 on Y faces.
    #[inline(always)]
    pub(super) fn rise_n<const ALONG_X: bool>(&self) -> f64 {
        if ALONG_X { self.tan_dxh } else { 0.0 }
    }

    /// How much ζ changes along a level free surface from a cell to its tangential
    /// neighbour t = +1: nothing across X faces (along Y), −tanθ ΔX̂ across Y faces.
    #[inline(always)]
    pub(super) fn level_t<const ALONG_X: bool>(&self) -> f64 {
        if ALONG_X { 0.0 } else { -self.tan_dxh }
    }

    /// The normal driving slope of a face whose ζ rises by `dz` from L to R: tanθ + dz/ΔX̂
    /// on an X face, dz/ΔY on a Y face (the components of S = (tanθ + ∂X̂ζ, ∂Yζ)).
    #[inline(always)]
    pub(super) fn normal_slope<const ALONG_X: bool>(&self, dz: f64) -> f64 {
        if ALONG_X {
            self.tan + dz * self.inv_dxh
        } else {
            dz * self.inv_dy
        }
    }

    /// The tangential driving slope of a face from the centred difference `dt` of ζ across
    /// it (ζ two cells apart): dt/(2ΔY) on an X face, tanθ + dt/(2ΔX̂) on a Y face.
    #[inline(always)]
    pub(super) fn tangential_slope<const ALONG_X: bool>(&self, dt: f64) -> f64 {
        if ALONG_X {
            dt * self.inv_2dy
        } else {
            self.tan + dt * self.inv_2dxh
        }
    }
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

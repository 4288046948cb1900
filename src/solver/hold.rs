//! A face between two cells at rest: whether friction holds it (the discrete threshold of
//! motion, eqs. 11, 14 and 41 of the paper), and what it gives its two cells under the
//! centred rest criterion. Both models and both axes call these pure functions; the sweeps
//! only read the face's stencil (`solver::rp::sweep`, `solver::general::sweep`) and the
//! general model's reference kernel does the same (`solver::general::reference`).
//!
//! ```text
//!        cell L (low side)   face f   cell R (high side)
//!     ... | LL |  L  |   ║   |  R  | RR | ...        ─► normal n (X̂ on X faces, Y on Y faces)
//!                        ║
//!   held   ⇔  |S_f| ≤ μ_start(½(H_L + H_R)) · C_f + allowance            (Cone::holds)
//!   C_f    =  Table 1 at (J_f, J_B̃,f, |S_f|, |U| = 0)
//! ```
//!
//! * **The test** ([`Cone::holds`]): the face's driving slope |S_f| against the friction
//!   cone μ C_f, C_f from Table 1 with |U| = 0, plus the round-off of the slope's own
//!   computation (`stage::ROUND_OFF` times the magnitudes it is computed from), so that a
//!   lake level to round-off is held even with μ = 0. Each model gives its own |S_f|: the
//!   RPθ scheme |(s_n, s_t)| on the plane (`solver::rp`, "Static hold"), the general model
//!   the bed-normal √(Gᵗ(𝓘 − ssᵗ)G)/c (`general::driving_slope`).
//! * **Walls** ([`Wall`]): a wall whose ghosts mirror the potential holds what presses
//!   against it; one whose ghosts continue a rising potential (an upslope wall) is tested
//!   as any face.
//! * **Shorelines** ([`plane_face_held`], RPθ only): one side dry with its bed not below
//!   the wet side's free surface continued along a level surface. Nothing can flow across,
//!   so the wet cell's own surface decides: the face beyond the wet cell ([`Far`]) is
//!   tested instead (a shoreline too: held). A lake's shore is then held, a thin layer on a
//!   slope steeper than its friction is not. (The general model's potential η already
//!   continues the surface across a shore, `general::eta_seen`: no rule of its own.)
//! * **The centred criterion's terms** ([`rest_terms`], RPθ): half of the continuum's
//!   driving force at each cell's own thickness, −½ g_n H_k S_f, that a held face (or an
//!   open one between cells at rest, which passes no mass) gives its cells.

use crate::physics::correction::{Local, Rule};
use crate::solver::H_DRY;
use crate::solver::flux::norm;
use crate::solver::stage::Stage;

/// What Table 1 and the test read of a face: |S_f| and the Jacobians J_f, J_B̃,f there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FaceSlope {
    pub slope: f64,
    pub j: f64,
    pub j_b: f64,
}

/// The friction a face at rest holds against: μ (μ_start at the face's mean thickness, tan δ0
/// for Coulomb), the run's reading of Table 1, and |U|max for the Velocity corrections.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cone {
    pub mu: f64,
    pub rule: Rule,
    pub speed_max: f64,
}

impl Cone {
    /// The cone of a face of mean thickness `h_mean` in `stage`.
    #[inline(always)]
    pub(crate) fn at(stage: &Stage, h_mean: f64) -> Cone {
        Cone {
            mu: stage
                .coulomb_mu
                .unwrap_or_else(|| stage.ph.friction.mu_start(h_mean)),
            rule: stage.ph.rule(),
            speed_max: stage.speed_max,
        }
    }

    /// The static test: |S_f| ≤ μ C_f + `allowance`.
    #[inline(always)]
    pub(crate) fn holds(&self, f: FaceSlope, allowance: f64) -> bool {
        let c = self.rule.factor(&Local {
            j: f.j,
            j_b: f.j_b,
            slope: f.slope,
            mu: self.mu,
            speed: 0.0,
            speed_max: self.speed_max,
        });
        f.slope <= self.mu * c + allowance
    }
}

/// A face on the domain's side: none, a wall whose ghosts mirror the potential (it holds),
/// or one whose ghosts continue a rising potential (the static test decides).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Wall {
    None,
    Mirrored,
    Rising,
}

impl Wall {
    /// `is_wall`: the face is a wall face; `rises`: its ghosts continue a rising potential.
    #[inline(always)]
    pub(crate) fn of(is_wall: bool, rises: bool) -> Wall {
        match (is_wall, rises) {
            (false, _) => Wall::None,
            (true, false) => Wall::Mirrored,
            (true, true) => Wall::Rising,
        }
    }
}

/// A face of the RPθ scheme between two cells at rest, as its stencil gives it: the
/// thickness of the low and high cell, the driving slope (s_n normal, s_t tangential:
/// S_f = (tanθ + (ζ_R − ζ_L)/ΔX̂, ½(∂Yζ_L + ∂Yζ_R)) on an X face, roles swapped on a Y
/// face), J_f and J_B̃,f, and the allowance for the round-off of S_f.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PlaneFace {
    pub h: [f64; 2],
    pub s_n: f64,
    pub s_t: f64,
    pub j: f64,
    pub j_b: f64,
    pub allowance: f64,
}

impl PlaneFace {
    /// |S_f| and the Jacobians.
    #[inline(always)]
    fn slope(&self) -> FaceSlope {
        FaceSlope {
            slope: norm(self.s_n, self.s_t),
            j: self.j,
            j_b: self.j_b,
        }
    }

    /// One side dry, its bed not below the other side's surface continued level (s_n ≤ 0
    /// with the low side dry, s_n ≥ 0 with the high side dry).
    #[inline(always)]
    fn is_shoreline(&self) -> bool {
        (self.h[0] <= H_DRY && self.s_n <= 0.0) || (self.h[1] <= H_DRY && self.s_n >= 0.0)
    }
}

/// The wet cell's face on the far side of a shoreline face: its driving slope (normal, and
/// the wet cell's own tangential), J and J_B̃ there, and whether it is a shoreline too.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Far {
    pub s_n: f64,
    pub s_t: f64,
    pub j: f64,
    pub j_b: f64,
    pub shore: bool,
}

/// Whether a face of the RPθ scheme between two cells at rest is held (module docs): a
/// mirrored wall holds; otherwise the static test on the face, and at a shoreline on the
/// face beyond the wet cell (`far`, read only there). The far face's slope is computed from
/// values of the same size as the near face's, so it shares its allowance.
#[inline(always)]
pub(crate) fn plane_face_held(
    cone: &Cone,
    wall: Wall,
    face: &PlaneFace,
    far: impl FnOnce() -> Far,
) -> bool {
    if wall == Wall::Mirrored || cone.holds(face.slope(), face.allowance) {
        return true;
    }
    face.is_shoreline() && {
        let f = far();
        let beyond = FaceSlope {
            slope: norm(f.s_n, f.s_t),
            j: f.j,
            j_b: f.j_b,
        };
        f.shore || cone.holds(beyond, face.allowance)
    }
}

/// Whether a face of the general model between two cells at rest is held: a mirrored wall
/// holds; otherwise the static test with the model's own |S_f| (`general::driving_slope`).
#[inline(always)]
pub(crate) fn curved_face_held(cone: &Cone, wall: Wall, face: FaceSlope, allowance: f64) -> bool {
    wall == Wall::Mirrored || cone.holds(face, allowance)
}

/// The two cells of a face at rest as the centred criterion's terms read them: thickness
/// and relative surface ζ of the low and high cell, and the normal driving slopes of the
/// faces beyond each (`far` = (beyond L, beyond R)).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RestStencil {
    pub h: [f64; 2],
    pub z: [f64; 2],
    pub far: [f64; 2],
}

/// What a face between two cells at rest gives each under the centred criterion: half of the
/// driving force of the continuum at the cell's own thickness, −½ g_n H_k S_f, with the
/// face's driving slope S_f = `tan` + (ζ_R − ζ_L)/d (`tan` = tanθ for X faces, 0 for Y faces;
/// `inv_d` = 1/d). Across a shore (one side dry, its bed at or above the wet side's surface
/// continued level, `drop` the level surface's fall over one cell towards R) the dry bed
/// bounds the layer without being part of its surface: the wet cell's surface is continued
/// with its own slope, that of its face on the far side. A lake's shore then gives its cell
/// nothing (its far slope is level), and a layer's upslope edge on a slope its whole
/// weight, as in the continuum. The force is the cell's own H times a slope, not a pressure
/// difference, so a thin cell beside a thick one gets an acceleration of the size of
/// g_n S_f. Returns (to L, to R).
#[inline(always)]
pub(crate) fn rest_terms(
    s: &RestStencil,
    tan: f64,
    drop: f64,
    inv_d: f64,
    half_gn: f64,
) -> (f64, f64) {
    let ([hl, hr], [zl, zr]) = (s.h, s.z);
    let s_f = tan + (zr - zl) * inv_d;
    let shore_r = hr <= H_DRY && zr >= zl + drop;
    let shore_l = hl <= H_DRY && zl >= zr - drop;
    let (sl, sr) = (
        if shore_r { s.far[0] } else { s_f },
        if shore_l { s.far[1] } else { s_f },
    );
    (-half_gn * hl * sl, -half_gn * hr * sr)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::correction::Correction;

    fn cone(delta: f64, correction: Correction) -> Cone {
        Cone {
            mu: delta.to_radians().tan(),
            rule: correction.rule(),
            speed_max: 0.0,
        }
    }

    /// An X face of RPθ at angle θ between cells of spacing dx (ΔX̂ = dx/cosθ) with relative
    /// surfaces zl, zr (beds bl, br), 1D: the stencil as `rp::sweep` reads it.
    fn x_face(theta: f64, dx: f64, h: [f64; 2], z: [f64; 2], b: [f64; 2]) -> PlaneFace {
        let (s, c) = theta.to_radians().sin_cos();
        let dxh = dx / c;
        let dz = z[1] - z[0];
        PlaneFace {
            h,
            s_n: s / c + dz / dxh,
            s_t: 0.0,
            j: 1.0 - s * dz / dx,
            j_b: 1.0 - s * (b[1] - b[0]) / dx,
            allowance: 1e-15,
        }
    }

    fn no_far() -> Far {
        panic!("the far face is read only at a shoreline")
    }

    /// A lake on RP20 has a level Cartesian surface: ζ falls by tanθ ΔX̂ per cell, S_f = 0 to
    /// round-off. Held without friction (μ = 0), by the allowance alone; a surface 1e-9 off
    /// level is not.
    #[test]
    fn a_level_lake_is_held_without_friction() {
        let (theta, dx) = (20.0f64, 0.01);
        let drop = theta.to_radians().tan() * dx / theta.to_radians().cos();
        let lake = x_face(theta, dx, [0.5, 0.5 - drop], [0.5, 0.5 - drop], [0.0; 2]);
        assert!(lake.s_n.abs() < 1e-12, "{}", lake.s_n);
        let frictionless = cone(0.0, Correction::NC);
        assert!(plane_face_held(&frictionless, Wall::None, &lake, no_far));
        let tilted = x_face(
            theta,
            dx,
            [0.5, 0.5 - drop + 1e-9],
            [0.5, 0.5 - drop + 1e-9],
            [0.0; 2],
        );
        assert!(!plane_face_held(&frictionless, Wall::None, &tilted, no_far));
    }

    /// In 1D, |S_f|/|J_f| is the slope of the chord between the cells' free-surface points in
    /// Cartesian coordinates (eq. 12): with C = |J| a face is held exactly when that chord is
    /// less steep than δ, whatever θ. The plane rises along X̂, so a point (X̂, ζ) sits at
    /// x = X̂ cosθ − ζ sinθ, y = X̂ sinθ + ζ cosθ, and a chord at angle α to the horizontal
    /// has Δζ/ΔX̂ = tan(α − θ). Without correction (C = 1) the threshold is |S_f| itself,
    /// which is not the chord where θ ≠ 0.
    #[test]
    fn with_j_the_hold_is_the_cartesian_chord_against_tan_delta() {
        let (delta, dx) = (30.0f64, 0.01);
        let face = |theta: f64, alpha: f64| {
            let dxh = dx / theta.to_radians().cos();
            let dz = dxh * (alpha - theta).to_radians().tan();
            x_face(theta, dx, [0.3, 0.3 + dz], [0.3, 0.3 + dz], [0.0; 2])
        };
        let j = cone(delta, Correction::J);
        for theta in [-15.0f64, 0.0, 22.0, 40.0] {
            for alpha in [-33.0f64, -30.1, -29.9, -5.0, 0.0, 27.0, 29.9, 30.1, 33.0] {
                let held = plane_face_held(&j, Wall::None, &face(theta, alpha), no_far);
                assert_eq!(held, alpha.abs() < delta, "θ {theta}, chord {alpha}°");
            }
        }
        // NC on RP22 gets both sides wrong: a chord at −25° (below δ) has |S_f| = 0.67 >
        // tan 30° and goes; one at 31° (above δ) has |S_f| = 0.56 and is held.
        let nc = cone(delta, Correction::NC);
        let mu = delta.to_radians().tan();
        let (below, above) = (face(22.0, -25.0), face(22.0, 31.0));
        assert!(below.s_n.abs() > mu && above.s_n < mu);
        assert!(!plane_face_held(&nc, Wall::None, &below, no_far));
        assert!(plane_face_held(&nc, Wall::None, &above, no_far));
        assert!(plane_face_held(&nc, Wall::None, &face(0.0, 29.9), no_far));
    }

    /// A shore: the high side dry, its bed above the lake's surface continued level. The
    /// near face's slope is steep (the shore rises), so the far face decides: a level lake's
    /// is held without friction; a thin layer on RP0 at tan 35° with δ = 30° slides.
    #[test]
    fn a_shore_is_decided_by_the_wet_cells_far_face() {
        let frictionless = cone(0.0, Correction::NC);
        let shore = PlaneFace {
            h: [0.2, 0.0],
            s_n: 3.0,
            s_t: 0.0,
            j: 1.0,
            j_b: 1.0,
            allowance: 1e-15,
        };
        let level = || Far {
            s_n: 0.0,
            s_t: 0.0,
            j: 1.0,
            j_b: 1.0,
            shore: false,
        };
        assert!(plane_face_held(&frictionless, Wall::None, &shore, level));
        let steep = || Far {
            s_n: 35.0f64.to_radians().tan(),
            ..level()
        };
        assert!(!plane_face_held(
            &cone(30.0, Correction::NC),
            Wall::None,
            &shore,
            steep
        ));
        assert!(plane_face_held(
            &cone(36.0, Correction::NC),
            Wall::None,
            &shore,
            steep
        ));
        // A shore beyond a shore (a one-cell puddle) is held whatever its slope.
        let puddle = || Far {
            shore: true,
            ..steep()
        };
        assert!(plane_face_held(&frictionless, Wall::None, &shore, puddle));
        // The dry side below the wet surface (s_n < 0 with the high side dry) is no shore:
        // the face is tested on its own and the far face is never read.
        let fall = PlaneFace { s_n: -3.0, ..shore };
        assert!(!plane_face_held(&frictionless, Wall::None, &fall, no_far));
    }

    /// A mirrored wall holds whatever presses on it; a rising one is tested as any face.
    #[test]
    fn a_mirrored_wall_holds_and_a_rising_one_is_tested() {
        let pressing = x_face(0.0, 0.01, [0.5, 0.4], [0.5, 0.4], [0.0; 2]);
        let c = cone(20.0, Correction::NC);
        assert!(plane_face_held(&c, Wall::Mirrored, &pressing, no_far));
        assert!(!plane_face_held(&c, Wall::Rising, &pressing, no_far));
        assert!(!plane_face_held(&c, Wall::None, &pressing, no_far));
        let fs = pressing.slope();
        assert!(curved_face_held(&c, Wall::Mirrored, fs, 0.0));
        assert!(!curved_face_held(&c, Wall::Rising, fs, 0.0));
        assert_eq!(Wall::of(false, true), Wall::None);
        assert_eq!(Wall::of(true, false), Wall::Mirrored);
        assert_eq!(Wall::of(true, true), Wall::Rising);
    }

    /// A kink on a resting RP0 slope (issue 21): faces at 0.5 tan 30° are held by δ = 30°,
    /// the kink's face at 1.8 tan 30° is not; between two cells at rest it gives each the
    /// driving force at its own thickness, −½ g_n H_k S_f, not a pressure difference.
    #[test]
    fn a_kink_opens_its_face_and_drives_each_cell_at_its_own_thickness() {
        let (dx, t30) = (0.01, 30.0f64.to_radians().tan());
        let c = cone(30.0, Correction::NC);
        let face = |slope: f64| {
            let z = [0.5, 0.5 - slope * dx];
            x_face(0.0, dx, z, z, [0.0; 2])
        };
        assert!(plane_face_held(&c, Wall::None, &face(0.5 * t30), no_far));
        let kink = face(1.8 * t30);
        assert!(!plane_face_held(&c, Wall::None, &kink, no_far));
        let g_n = 9.81;
        let st = RestStencil {
            h: kink.h,
            z: kink.h,
            far: [-0.5 * t30, -0.5 * t30],
        };
        let (to_l, to_r) = rest_terms(&st, 0.0, 0.0, 1.0 / dx, 0.5 * g_n);
        let s_f = (kink.h[1] - kink.h[0]) / dx;
        assert!((to_l - (-0.5 * g_n * kink.h[0] * s_f)).abs() < 1e-12);
        assert!((to_r - (-0.5 * g_n * kink.h[1] * s_f)).abs() < 1e-12);
        assert!(to_l > 0.0 && to_r > 0.0, "downslope is +X: {to_l} {to_r}");
        // Across a shore (R dry, its bed above L's surface) L gets its far face's slope:
        // level there, nothing.
        let shore = RestStencil {
            h: [0.3, 0.0],
            z: [0.3, 0.5],
            far: [0.0, 7.0],
        };
        assert_eq!(
            rest_terms(&shore, 0.0, 0.0, 1.0 / dx, 0.5 * g_n),
            (-0.0, -0.0)
        );
    }
}

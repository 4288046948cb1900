//! What the paper says, claim by claim: the id, where the paper makes it, the paper's value
//! and the claim, the first four columns of the claims table (`repose reproduce`'s
//! `report.md`, `docs/studies.md`), for every test of section 5 and the exact solutions.
//! Each test's file judges its own (`said::FRONT.judged(|| …)` measures and gives the
//! verdict); the claims whose text is made in a loop (one per correction or angle) are
//! stated where they are made.
//!
//! One table for all, so that what the study checks reads in one place, in the paper's order.

use super::Said;

/// Test 1.
#[rustfmt::skip]
pub mod test1 {
    use super::Said;

    pub const ANGLE_REAR: Said = Said::new("T1.angle-rear", "§5.1, Fig. 6", "36.95°", "Cartesian slope of the initial free surface at the rear edge, arctan|∂xη| (the initial state only: no physics can fail it)");
    pub const REAR_30: Said = Said::new("T1.rear-30", "§5.1, Fig. 7", "NC > J > 0", "δ0 = 30°: both rears climb, RP45-NC's further than RP45-J's");
    pub const FRONT_52_J: Said = Said::new("T1.front-52-J", "§5.1, Fig. 9", "J ahead of all", "δ0 = 52°: the front of RP45-J goes furthest; Slope, Velocity, Mixed fronts close to NC's");
}

/// Test 2.
#[rustfmt::skip]
pub mod test2 {
    use super::Said;

    pub const ANGLE: Said = Said::new("T2.angle", "§5.2", "71.57°", "Steepest Cartesian slope of the initial free surface, arctan 3 (the initial state only)");
    pub const THRESHOLD_J: Said = Said::new("T2.threshold-J", "§5.2 (i)", "rest at 71.575°, moves at 71.515°", "RP45-J: at rest for δ0 ≥ arctan 3, moves slightly below");
    pub const THRESHOLD_NC: Said = Said::new("T2.threshold-NC", "§5.2", "about 20 % lower", "RP45-NC stays at rest down to a δ0 about 20 % below arctan 3");
    pub const DEPOSIT: Said = Said::new("T2.deposit", "§5.2, Fig. 13", "J ≈ reference, NC far", "δ0 = 30°: the RP45-J deposit almost coincides with the general model's (𝓗 = 0, SHALTOP's reference); RP45-NC runs far beyond");
    pub const FAMILIES: Said = Said::new("T2.families", "§5.2, Fig. 14", "J_B, Velocity*, Slope*, Mixed* ≈ J; Velocity, Slope, Mixed ≈ NC", "δ0 = 30°: two families of deposits, the starred corrections (C = J_B̃ where the criterion fails) near RP45-J, the others (C = 1 there) near RP45-NC");
}

/// Test 3.
#[rustfmt::skip]
pub mod test3 {
    use super::Said;

    pub const REAR: Said = Said::new("T3.rear", "§5.3, Fig. 19", "NC climbs, J stays", "CURV: the rear of the uncorrected model spreads upward at first, CURV-J's does not (H > 1 mm)");
    pub const FRONT: Said = Said::new("T3.front", "§5.3, Figs. 17, 19", "J ahead", "CURV-J's front moves faster than the uncorrected one");
    pub const PARTIAL: Said = Said::new("T3.partial", "§5.3, Fig. 19", "rears stay; NC ≤ Mixed < … < Slope < J in speed", "CURV with corrections restricted to regimes (Velocity, Slope, Mixed): rears do not spread upward; fronts close to NC's, behind J's, Slope's the fastest and Mixed's the closest to NC");
    pub const CURVATURE: Said = Said::new("T3.curvature", "§5.3, Fig. 17", "𝓗 = 0 further", "With 𝓗 = 0 the friction is smaller here (∂²B > 0): the mass spreads further");
}

/// Test 4.
#[rustfmt::skip]
pub mod test4 {
    use super::Said;

    pub const RUNOUT: Said = Said::new("T4.runout", "§5.4, Fig. 22", "NC furthest", "RP35: the deposit of RP35-NC runs out further than those of the corrected models");
    pub const J_AHEAD: Said = Said::new("T4.j-ahead", "§5.4, Fig. 21", "J furthest", "In the first stages RP35-J extends further down the slope than RP35-NC and RP35-Mixed*");
    pub const NC_MIXEDSTAR: Said = Said::new("T4.nc-mixedstar", "§5.4, Fig. 21", "identical", "In the first stages RP35-NC is identical to RP35-Mixed*");
    pub const EXPERIMENT: Said = Said::new("T4.experiment", "§5.4, Figs. 21, 22", "measured profiles", "Deposit and profiles against Viroulet's experiment");
}

/// Test 5.
#[rustfmt::skip]
pub mod test5 {
    use super::Said;

    pub const REAR: Said = Said::new("T5.rear", "§5.5, Fig. 24", "J rests, NC climbs", "δ0 = 37°: only RP45-J keeps the rear at rest; RP45-NC's rear climbs (centre line)");
}

/// Test 7.
#[rustfmt::skip]
pub mod test7 {
    use super::Said;

    pub const FRONT: Said = Said::new("T7.front", "§5.7, Figs. 28, 29", "J ahead; Mixed ≈ NC", "During the flow the front of RP23-J is ahead of RP23-NC's; RP23-Mixed behaves like NC");
    pub const EXPERIMENT: Said = Said::new("T7.experiment", "§5.7, Fig. 28", "measured contours", "Thickness contours against Pouliquen & Forterre's experiment");
}

/// Test 8.
#[rustfmt::skip]
pub mod test8 {
    use super::Said;

    pub const OUT_OF_DOMAIN: Said = Said::new("T8.out-of-domain", "§5.8", "out: Velocity, Slope, Mixed", "RP40-Velocity, RP40-Slope and RP40-Mixed spread out of the domain; RP40-J and RP40-Mixed* stay in it");
    pub const GENERAL_MOVING: Said = Said::new("T8.general-moving", "§5.8, Figs. 32, 33", "moving at 1.79 s", "The general model (SHALTOP-like, C = 1) is still moving at t = 1.79 s");
    pub const CURVATURE: Said = Said::new("T8.curvature", "§5.8, Fig. 32", "𝓗 = 0 ahead", "At t = 1 s the general model with 𝓗 = 0 moves faster than with curvature");
    pub const EXPERIMENT: Said = Said::new("T8.experiment", "§5.8, Figs. 31–33", "measured contours", "Thickness contours against Gray, Wieland & Hutter's experiment");
}

/// The exact solutions.
#[rustfmt::skip]
pub mod exact {
    use super::Said;

    pub const DAM_BREAK: Said = Said::new("X.dam-break", "exact solution (§5's scheme)", "order ≈ 1 (first order)", "Dam break on 35°, δ = 20° (Mangeney et al. 2000), t = 1 s: L1 error of H and observed order");
    pub const SIMILARITY: Said = Said::new("X.similarity", "exact solution", "converges", "Savage–Hutter similarity solution (Hutter et al. 1993): parabolic cap on 35°, δ = 20°, g0 = 1 m, H0 = 0.1 m, t = 1 s: L1 error of H and observed order");
}

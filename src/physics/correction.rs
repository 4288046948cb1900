//! The bed-pressure correction of the friction term: Table 1 of the paper.
//!
//! The bed pressure in the friction term is P_b = C · P_bh with P_bh = g H cosθ, and C is:
//!
//! | name      | C                                                                      |
//! |-----------|------------------------------------------------------------------------|
//! | NC        | 1                                                                      |
//! | J         | \|J\|, J = 1 − sinθ ∂X(B̃ + H) (eq. 13)                                |
//! | J_B̃       | \|J_B̃\|, J_B̃ = 1 − sinθ ∂X B̃ (eq. 15)                              |
//! | Velocity  | \|J\| if \|U\| ≤ 0.1 \|U\|max, else 1                                   |
//! | Velocity* | \|J\| if \|U\| ≤ 0.1 \|U\|max, else \|J_B̃\|                            |
//! | Slope     | \|J\| if (J < 1 and \|∂Xη\| < μ) or (J > 1 and \|∂Xη\| > μ), else 1     |
//! | Slope*    | as Slope, else \|J_B̃\|                                                 |
//! | Mixed     | \|J\| if both the Velocity and the Slope conditions hold, else 1       |
//! | Mixed*    | as Mixed, else \|J_B̃\|                                                 |
//!
//! The paper's text takes |J| (eq. 13, section 5); Repose takes J₊ = max(J, 0) by default,
//! which differs only where the free surface overhangs (J ≤ 0) and is what the paper's
//! Fig. 9 needs (`physics::readings::JFactor`, where the experiment is written down; |J|
//! and a wet-side J are offered beside it).
//! The Slope condition selects the two pathological situations of Fig. 3, where the
//! uncorrected model decides the threshold of motion wrongly.
//!
//! **|U|max** is by default the current maximum speed over the whole domain at the start of
//! the step; the paper defines it from the uncorrected model, which
//! `physics::readings::SpeedMax::Uncorrected` offers (an NC run stepped alongside).
//!
//! In 2D, ∂Xη stands for the norm of the driving slope (∂Xη, ∂Yη / cosθ), the quantity the
//! model compares with μ C at rest (proof of Theorem 1, eq. 41).

use serde::{Deserialize, Serialize};

/// A correction of Table 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Correction {
    /// No correction, C = 1.
    NC,
    /// C = |J|.
    J,
    /// C = |J_B̃| (J_B̃ in the paper).
    JB,
    Velocity,
    VelocityStar,
    Slope,
    SlopeStar,
    Mixed,
    MixedStar,
}

/// What the correction factor depends on, at a cell or at a face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Local {
    /// J = 1 − sinθ ∂X(B̃ + H).
    pub j: f64,
    /// J_B̃ = 1 − sinθ ∂X B̃.
    pub j_b: f64,
    /// |∂Xη|, the magnitude of the driving free-surface slope in the model's coordinates.
    pub slope: f64,
    /// The friction coefficient μ in force at this point.
    pub mu: f64,
    /// |U| here.
    pub speed: f64,
    /// |U|max over the domain.
    pub speed_max: f64,
}

impl Correction {
    /// Every correction, in the order of Table 1.
    pub const ALL: [Correction; 9] = [
        Correction::NC,
        Correction::J,
        Correction::JB,
        Correction::Velocity,
        Correction::VelocityStar,
        Correction::Slope,
        Correction::SlopeStar,
        Correction::Mixed,
        Correction::MixedStar,
    ];

    /// The paper's name of the correction.
    pub fn label(self) -> &'static str {
        match self {
            Correction::NC => "NC",
            Correction::J => "J",
            Correction::JB => "J_B",
            Correction::Velocity => "Velocity",
            Correction::VelocityStar => "Velocity*",
            Correction::Slope => "Slope",
            Correction::SlopeStar => "Slope*",
            Correction::Mixed => "Mixed",
            Correction::MixedStar => "Mixed*",
        }
    }

    /// Parses a name as written in the paper or in a scene (`J_B`, `JB`, `Velocity*`,
    /// `VelocityStar`, case-insensitive).
    pub fn parse(name: &str) -> Option<Correction> {
        let n = name
            .trim()
            .to_ascii_lowercase()
            .replace(['_', '-', ' '], "");
        let n = n.replace("star", "*");
        Some(match n.as_str() {
            "nc" | "none" => Correction::NC,
            "j" => Correction::J,
            "jb" | "jb~" | "jbtilde" => Correction::JB,
            "velocity" => Correction::Velocity,
            "velocity*" => Correction::VelocityStar,
            "slope" => Correction::Slope,
            "slope*" => Correction::SlopeStar,
            "mixed" => Correction::Mixed,
            "mixed*" => Correction::MixedStar,
            _ => return None,
        })
    }

    /// The factor C at one place (Table 1), with J entering as |J| (the text's reading); a
    /// run's factor comes from `Physics::rule`, which applies its readings (J₊ by default).
    #[inline]
    pub fn factor(self, l: &Local) -> f64 {
        self.rule().factor(l)
    }

    /// Table 1 as flags: which conditions select |J|, and what applies otherwise (J as
    /// |J|; `Physics::rule` sets the run's reading of it).
    #[inline]
    pub fn rule(self) -> Rule {
        let (always_j, conditional, need_slow, need_path, star) = match self {
            Correction::NC => (false, false, false, false, false),
            Correction::J => (true, false, false, false, false),
            Correction::JB => (false, false, false, false, true),
            Correction::Velocity => (false, true, true, false, false),
            Correction::VelocityStar => (false, true, true, false, true),
            Correction::Slope => (false, true, false, true, false),
            Correction::SlopeStar => (false, true, false, true, true),
            Correction::Mixed => (false, true, true, true, false),
            Correction::MixedStar => (false, true, true, true, true),
        };
        Rule {
            always_j,
            conditional,
            need_slow,
            need_path,
            star,
            positive: false,
        }
    }
}

/// A correction of Table 1 as flags, so that C is chosen by selects rather than branches
/// (the solver evaluates it for rows of cells at once).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rule {
    /// C = |J| everywhere (J).
    pub always_j: bool,
    /// C = |J| where the conditions below hold (Velocity, Slope, Mixed and their stars).
    pub conditional: bool,
    /// The condition includes slow flow, |U| ≤ 0.1 |U|max.
    pub need_slow: bool,
    /// The condition includes the pathological slope of Fig. 3.
    pub need_path: bool,
    /// Otherwise |J_B̃| (the starred variants and J_B̃ itself), else 1.
    pub star: bool,
    /// J enters as J₊ = max(J, 0) instead of |J| (`physics::readings::JFactor::Positive`).
    pub positive: bool,
}

impl Rule {
    /// The factor C at one place.
    #[inline(always)]
    pub fn factor(&self, l: &Local) -> f64 {
        let slow = l.speed <= 0.1 * l.speed_max;
        let pathological = (l.j < 1.0 && l.slope < l.mu) || (l.j > 1.0 && l.slope > l.mu);
        let apply_j = self.always_j
            || (self.conditional && (slow || !self.need_slow) && (pathological || !self.need_path));
        if apply_j {
            if self.positive {
                l.j.max(0.0)
            } else {
                l.j.abs()
            }
        } else if self.star {
            l.j_b.abs()
        } else {
            1.0
        }
    }
}

impl std::fmt::Display for Correction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn local(j: f64, slope: f64, speed: f64) -> Local {
        Local {
            j,
            j_b: 2.0,
            slope,
            mu: 0.7,
            speed,
            speed_max: 10.0,
        }
    }

    #[test]
    fn table_1() {
        // Rear of a pile (J > 1) steeper than μ in X coordinates: pathological, J applies.
        let rear = local(8.07, 6.07, 0.0);
        for c in Correction::ALL {
            let expect = match c {
                Correction::NC => 1.0,
                Correction::JB => 2.0,
                _ => 8.07,
            };
            assert_eq!(c.factor(&rear), expect, "{c}");
        }
        // Fast and not pathological: Velocity falls back to 1, the starred ones to |J_B̃|.
        let fast = local(0.5, 1.0, 5.0);
        assert_eq!(Correction::Velocity.factor(&fast), 1.0);
        assert_eq!(Correction::VelocityStar.factor(&fast), 2.0);
        assert_eq!(Correction::Slope.factor(&fast), 1.0);
        assert_eq!(Correction::SlopeStar.factor(&fast), 2.0);
        assert_eq!(Correction::Mixed.factor(&fast), 1.0);
        assert_eq!(Correction::MixedStar.factor(&fast), 2.0);
        assert_eq!(Correction::J.factor(&local(-0.3, 0.0, 0.0)), 0.3);
        // Slow but not pathological: Mixed needs both conditions.
        let slow = local(0.5, 1.0, 0.5);
        assert_eq!(Correction::Velocity.factor(&slow), 0.5);
        assert_eq!(Correction::Mixed.factor(&slow), 1.0);
    }

    /// Table 1 written out case by case, against the flags of `rule`.
    #[test]
    fn rule_flags_follow_table_1() {
        for c in Correction::ALL {
            for &j in &[-0.5, 0.5, 1.0, 1.5] {
                for &slope in &[0.2, 0.7, 1.2] {
                    for &speed in &[0.0, 0.5, 5.0] {
                        let l = Local {
                            j,
                            j_b: 2.0,
                            slope,
                            mu: 0.7,
                            speed,
                            speed_max: 10.0,
                        };
                        let slow = speed <= 1.0;
                        let path = (j < 1.0 && slope < 0.7) || (j > 1.0 && slope > 0.7);
                        // Table 1, read again: where |J| applies, and what applies
                        // elsewhere (1, or 2 for the starred corrections and J_B).
                        let (applies, elsewhere) = match c {
                            Correction::NC => (false, 1.0),
                            Correction::J => (true, 1.0),
                            Correction::JB => (false, 2.0),
                            Correction::Velocity => (slow, 1.0),
                            Correction::VelocityStar => (slow, 2.0),
                            Correction::Slope => (path, 1.0),
                            Correction::SlopeStar => (path, 2.0),
                            Correction::Mixed => (slow && path, 1.0),
                            Correction::MixedStar => (slow && path, 2.0),
                        };
                        let expect = if applies { j.abs() } else { elsewhere };
                        assert_eq!(c.factor(&l), expect, "{c} {l:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn names_round_trip() {
        for c in Correction::ALL {
            assert_eq!(Correction::parse(c.label()), Some(c));
            assert_eq!(Correction::parse(&format!("{c:?}")), Some(c));
        }
        assert_eq!(Correction::parse("bogus"), None);
    }
}

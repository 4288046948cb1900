//! The readings of the paper that its text leaves open, each a named option with a
//! documented default (issue #16, items 4–6). They are physics, not numerics: each changes
//! which continuous model is solved, so a run states them (`Physics::readings`, a scene's
//! `readings: (..)`, `--set jacobian=…`, `--set speed_max=…`, `--set j_factor=…`, the
//! visualiser's correction panel).
//!
//! | option | values (default first) | what it decides |
//! |--------|------------------------|-----------------|
//! | [`Jacobian`] | `Divergence`, `Paper` | J of the general-topography model: 1 − ∇·(sH) (the Jacobian of the map x = X − sH of eq. 38) or 1 − s·∇H as eq. (32) writes it |
//! | [`SpeedMax`] | `Current`, `Uncorrected`, `UncorrectedPeak` | \|U\|max of Table 1: the running simulation's own maximum, that of the same run without correction (NC) stepped alongside, as the paper defines it, or the largest speed of that NC run in space and time so far (the paper's Q_max of Fig. 18 is a maximum "in space and time") |
//! | [`JFactor`] | `Positive`, `Abs`, `WetSide` | how J enters C where Table 1 applies it: J₊ = max(J, 0), \|J\| as the paper's text writes, or \|J\| with ∂X taken inside the material at a wet/dry neighbour (RPθ) |
//!
//! Why these defaults:
//! - `Divergence`: in 1D, |∂X η|/|J| is then *exactly* the slope of the chord between two
//!   free-surface points (X − sH, B + cH) of eq. (30), so the discrete rest test "held iff
//!   the Cartesian surface is within the repose angle" is the continuum's, with no O(H ∂X s)
//!   error on curved beds. The two agree to leading order (they differ by H ∇·s, which
//!   vanishes on a plane); the paper's eq. (32) is written to that order.
//! - `Current`: one simulation knows its own maximum; the companion run doubles the cost.
//! - `Positive`, not the text's |J|, because the paper's figures need it. At an overhanging
//!   front (J ≤ 0: the Cartesian free surface folds over, which the front of Test 1's pile
//!   does from t = 0, sinθ ∂X H ≈ 7) |J| puts a friction of up to |J| ≈ 50 times Coulomb's
//!   where the front steepens into a bore, which stops it: on Test 1 at δ0 = 52° (Fig. 9)
//!   RP45-J's front is then the *slowest* of all corrections and does not converge under
//!   refinement (front at t = 1 s, second order, 3500/7000/14000/28000 cells: X = 57.45,
//!   57.96, 58.39, 58.68, the largest C 28, 37, 41, 52 at J < 0 inside the bore), against
//!   NC's 53.69, 53.61, 53.56, 53.53. With J₊ the front goes furthest, as Fig. 9 shows
//!   ("J ahead of all"), and converges: 51.03, 51.01, 50.99, 50.98; Slope, Velocity and
//!   Mixed stay within 0.03 m of NC under both readings. `WetSide` changes nothing there
//!   (57.45 … 58.68): the front is a discontinuity of H, not of its discrete difference.
//!   Where J > 0, J₊ = |J| bit for bit, so every pile whose surface does not overhang
//!   (every pile at rest, the threshold tests of section 5) is unaffected. `Abs` keeps
//!   the text's reading (`--set j_factor=abs`).

use serde::{Deserialize, Serialize};

/// J of the general-topography model (the RPθ J = 1 − sinθ ∂X(B̃ + H) has one form).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Jacobian {
    /// J = 1 − ∇·(sH): the Jacobian of the map X ↦ x = X − s(X) H(X) (eq. 38).
    #[default]
    Divergence,
    /// J = 1 − s·∇H, as eq. (32) writes it: the above plus H ∇·s.
    Paper,
}

/// Where |U|max of Table 1 (Velocity, Velocity*, Mixed, Mixed*) comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SpeedMax {
    /// The largest speed of the running simulation at the start of the step.
    #[default]
    Current,
    /// The largest speed, at the same time, of the same run without correction (NC),
    /// stepped alongside it from the moment the reading is chosen.
    Uncorrected,
    /// The largest speed of that NC run in space *and time*: the running maximum, over the
    /// steps since the companion run started, of its largest speed at the start of a step.
    /// It never falls, so a cell that slows below 0.1 of the run's peak speed is corrected
    /// as "slow" even after the flow as a whole has slowed down.
    UncorrectedPeak,
}

/// How J enters the factor C where Table 1 applies it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum JFactor {
    /// C = J₊ = max(J, 0): an overhanging free surface (J ≤ 0) adds no bed pressure (the
    /// default: the reading the paper's Fig. 9 needs, module docs).
    #[default]
    Positive,
    /// C = |J| (eq. 13, the paper's text).
    Abs,
    /// C = |J| with ∂X(B̃ + H) taken on the wet side at a cell whose X neighbour is dry (the
    /// one-sided difference within the material; J_B̃ where both are dry), so that J does
    /// not see the jump of H to zero across a wet/dry face (|J| ~ H/ΔX there). RPθ only.
    WetSide,
}

/// The three readings of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Readings {
    pub jacobian: Jacobian,
    pub speed_max: SpeedMax,
    pub j_factor: JFactor,
}

impl Jacobian {
    pub const ALL: [(Jacobian, &'static str); 2] = [
        (Jacobian::Divergence, "divergence"),
        (Jacobian::Paper, "paper"),
    ];
}

impl SpeedMax {
    pub const ALL: [(SpeedMax, &'static str); 3] = [
        (SpeedMax::Current, "current"),
        (SpeedMax::Uncorrected, "uncorrected"),
        (SpeedMax::UncorrectedPeak, "uncorrected-peak"),
    ];

    /// Whether the reading needs the companion run without correction.
    pub fn needs_companion(self) -> bool {
        matches!(self, SpeedMax::Uncorrected | SpeedMax::UncorrectedPeak)
    }
}

impl JFactor {
    pub const ALL: [(JFactor, &'static str); 3] = [
        (JFactor::Positive, "positive"),
        (JFactor::Abs, "abs"),
        (JFactor::WetSide, "wetside"),
    ];
}

/// The value named `word` (case-insensitive) among `all`, or an error listing them.
pub fn parse<T: Copy>(all: &[(T, &'static str)], key: &str, word: &str) -> Result<T, String> {
    all.iter()
        .find(|(_, n)| n.eq_ignore_ascii_case(word.trim()))
        .map(|&(v, _)| v)
        .ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|(_, n)| *n).collect();
            format!(
                "--set {key}: expected one of {}, found '{word}'",
                names.join(", ")
            )
        })
}

/// The name of `v` among `all`.
pub fn name<T: Copy + PartialEq>(all: &[(T, &'static str)], v: T) -> &'static str {
    all.iter().find(|(x, _)| *x == v).map_or("?", |(_, n)| n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_errors_list_the_choices() {
        for &(v, n) in &JFactor::ALL {
            assert_eq!(parse(&JFactor::ALL, "j_factor", n), Ok(v));
            assert_eq!(name(&JFactor::ALL, v), n);
        }
        assert_eq!(
            parse(&Jacobian::ALL, "jacobian", "PAPER"),
            Ok(Jacobian::Paper)
        );
        let e = parse(&SpeedMax::ALL, "speed_max", "fast").unwrap_err();
        assert!(
            e.contains("current, uncorrected, uncorrected-peak") && e.contains("'fast'"),
            "{e}"
        );
    }
}

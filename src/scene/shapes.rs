//! Analytic beds of the paper's tests, as Cartesian elevations z = b(x, y).
//!
//! - [`Bend`]: two planes joined by a circular arc tangent to both (Test 3, section 5.3).
//! - [`Chute`]: the Gray, Wieland & Hutter (1999) chute of Test 8 (section 5.8), as described
//!   in `shared/data/gray99/SOURCE.md`: a plane, a circular transition to the horizontal and a
//!   horizontal run-out, with a parabolic cross-slope channel that fades out in the
//!   transition.

use serde::{Deserialize, Serialize};

/// Two planes through `corner` with slope angles `angles.0` (x below the corner) and
/// `angles.1` (above), degrees; the corner is replaced by the circular arc tangent to both at
/// distance `tangent` from it, measured along each plane.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bend {
    pub corner: (f64, f64),
    pub angles: (f64, f64),
    pub tangent: f64,
}

impl Bend {
    /// Whether the shape is well defined (distinct angles in (−90, 90), tangent > 0).
    pub fn check(&self) -> Result<(), String> {
        let (a, b) = self.angles;
        if !(a.abs() < 90.0 && b.abs() < 90.0 && a != b) {
            return Err(format!(
                "expected two different slope angles in (−90, 90), found ({a}, {b})"
            ));
        }
        if !(self.tangent > 0.0 && self.tangent.is_finite()) {
            return Err(format!("expected tangent > 0, found {}", self.tangent));
        }
        Ok(())
    }

    /// The elevation at x.
    pub fn elevation(&self, x: f64) -> f64 {
        let (x0, z0) = self.corner;
        let (a1, a2) = (self.angles.0.to_radians(), self.angles.1.to_radians());
        let t = self.tangent;
        let (xa, xb) = (x0 - t * a1.cos(), x0 + t * a2.cos());
        if x <= xa {
            return z0 + a1.tan() * (x - x0);
        }
        if x >= xb {
            return z0 + a2.tan() * (x - x0);
        }
        // The circle tangent to the first plane at (xa, za): radius t / tan(|Δ|/2), centre on
        // the normal of that plane, on the side the bed turns to.
        let za = z0 + a1.tan() * (xa - x0);
        let turn = a2 - a1;
        let r = t / (0.5 * turn.abs()).tan();
        let sign = turn.signum(); // +1: slope increases, the centre is above
        let (xc, zc) = (xa - sign * r * a1.sin(), za + sign * r * a1.cos());
        zc - sign * (r * r - (x - xc).powi(2)).max(0.0).sqrt()
    }
}

/// The Gray–Wieland–Hutter chute in horizontal coordinates: ξ = 0 at x = 0 along the chute
/// bottom; a plane of angle `angle` (degrees) for ξ < `bend.0`, a circular transition to the
/// horizontal for ξ in `bend`, horizontal beyond (elevation 0); a cross-slope channel
/// z += y² / (2 `channel_radius`) on the plane, multiplied by 1 − (3s² − 2s³),
/// s = (ξ − bend.0)/(bend.1 − bend.0), through the transition.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Chute {
    pub angle: f64,
    pub bend: (f64, f64),
    pub channel_radius: f64,
}

impl Chute {
    /// The values of `shared/data/gray99/SOURCE.md`.
    pub fn gray99() -> Chute {
        Chute {
            angle: 40.0,
            bend: (1.75, 2.15),
            channel_radius: 1.1,
        }
    }

    pub fn check(&self) -> Result<(), String> {
        if !(self.angle > 0.0 && self.angle < 90.0) {
            return Err(format!("expected angle in (0, 90), found {}", self.angle));
        }
        if !(self.bend.0 < self.bend.1 && self.bend.0.is_finite() && self.bend.1.is_finite()) {
            return Err(format!(
                "expected bend (start, end) with start < end, found ({}, {})",
                self.bend.0, self.bend.1
            ));
        }
        if self.channel_radius.is_nan() || self.channel_radius <= 0.0 {
            return Err(format!(
                "expected channel_radius > 0, found {}",
                self.channel_radius
            ));
        }
        Ok(())
    }

    /// (ξ, elevation of the chute's axis) at horizontal x.
    fn axis(&self, x: f64) -> (f64, f64) {
        let a = self.angle.to_radians();
        let (s0, s1) = self.bend;
        let r = (s1 - s0) / a;
        let x1 = s0 * a.cos(); // start of the transition
        let xf = x1 + r * a.sin(); // start of the horizontal run-out
        if x <= x1 {
            let xi = x / a.cos();
            (xi, r * (1.0 - a.cos()) + (s0 - xi) * a.sin())
        } else if x < xf {
            let psi = ((xf - x) / r).asin(); // the remaining angle of the transition
            (s1 - r * psi, r - (r * r - (x - xf).powi(2)).sqrt())
        } else {
            (s1 + (x - xf), 0.0)
        }
    }

    /// The elevation at (x, y).
    pub fn elevation(&self, x: f64, y: f64) -> f64 {
        let (xi, z) = self.axis(x);
        let (s0, s1) = self.bend;
        let s = ((xi - s0) / (s1 - s0)).clamp(0.0, 1.0);
        let fade = 1.0 - s * s * (3.0 - 2.0 * s);
        z + fade * y * y / (2.0 * self.channel_radius)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slope(f: impl Fn(f64) -> f64, x: f64) -> f64 {
        (f(x + 1e-6) - f(x - 1e-6)) / 2e-6
    }

    #[test]
    fn test3_bend_is_tangent_to_both_planes() {
        let t15 = 15f64.to_radians().tan();
        let b = Bend {
            corner: (50.0, 50.0 * t15),
            angles: (15.0, 45.0),
            tangent: 5.0,
        };
        let f = |x| b.elevation(x);
        // The planes of section 5.3 away from the arc.
        assert!((f(10.0) - (50.0 * t15 + t15 * (10.0 - 50.0))).abs() < 1e-12);
        assert!((f(60.0) - (50.0 * t15 + 10.0)).abs() < 1e-12);
        // Continuous, with continuous slope, at both ends of the arc.
        for xe in [
            50.0 - 5.0 * 15f64.to_radians().cos(),
            50.0 + 5.0 * 45f64.to_radians().cos(),
        ] {
            assert!((f(xe - 1e-9) - f(xe + 1e-9)).abs() < 1e-8);
            assert!((slope(f, xe - 1e-4) - slope(f, xe + 1e-4)).abs() < 1e-3);
        }
        // Inside the arc the slope angle goes from 15° to 45°, through 30° at the corner's
        // normal direction.
        assert!(slope(f, 50.0) > t15 && slope(f, 50.0) < 1.0);
    }

    #[test]
    fn gray99_chute_matches_its_description() {
        let c = Chute::gray99();
        let a = 40f64.to_radians();
        // 40° plane, horizontal run-out at elevation 0 beyond x ≈ 1.709 m, continuous.
        assert!((slope(|x| c.elevation(x, 0.0), 0.5) + a.tan()).abs() < 1e-6);
        assert!(c.elevation(2.5, 0.0).abs() < 1e-15);
        let xf = 1.75 * a.cos() + 0.4 / a * a.sin();
        assert!((xf - 1.7089).abs() < 1e-3);
        assert!(c.elevation(xf - 1e-9, 0.0).abs() < 1e-8);
        let x1 = 1.75 * a.cos();
        assert!((c.elevation(x1 - 1e-9, 0.0) - c.elevation(x1 + 1e-9, 0.0)).abs() < 1e-8);
        // The channel: y²/(2R) on the plane, gone on the run-out.
        assert!((c.elevation(0.5, 0.3) - c.elevation(0.5, 0.0) - 0.09 / 2.2).abs() < 1e-12);
        assert!((c.elevation(2.5, 0.3) - c.elevation(2.5, 0.0)).abs() < 1e-15);
    }
}

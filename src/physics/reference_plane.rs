//! Geometry of a reference plane of slope θ (eqs. 5, 6, 12, 34–36).
//!
//! The reference plane is z = B̄(X) = X tanθ (eq. 6 with x̄ = z̄ = 0): it rises with X, so
//! downslope is −X. A point at distance Z above the plane, over the plane point of abscissa
//! X, has Cartesian coordinates (eq. 5)
//!
//!   x = X − Z sinθ,  z = X tanθ + Z cosθ.
//!
//! The bed lies at Z = B̃(X, Y) and the free surface at Z = B̃ + H, so the free-surface
//! elevation over the plane point X is η = B̄(X) + cosθ (B̃ + H), and the Jacobian of
//! X ↦ x along the free surface is J = 1 − sinθ ∂X(B̃ + H) (eq. 12, 13). In 2D, y = Y.
//!
//! Scenes given in Cartesian terms (a bed b(x, y) and a free surface η(x, y), as the paper's
//! Tests 2 and 6) are converted by geometry: B̃ is where the normal through (X, B̄(X)) meets
//! the bed, H the length of that normal inside the material.

/// A reference plane of slope θ: B̄(X) = z0 + X tanθ (eq. 34 with x̄ = 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferencePlane {
    pub theta: f64,
    pub sin: f64,
    pub cos: f64,
    pub tan: f64,
    /// Elevation of the plane at X = 0.
    pub z0: f64,
}

/// A conversion from Cartesian terms that has no answer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("at X = {x}: {what}")]
pub struct GeometryError {
    pub x: f64,
    pub what: String,
}

impl ReferencePlane {
    /// A plane of slope `theta` (radians).
    pub fn new(theta: f64) -> Self {
        ReferencePlane {
            theta,
            sin: theta.sin(),
            cos: theta.cos(),
            tan: theta.tan(),
            z0: 0.0,
        }
    }

    /// The same plane raised to elevation `z0` at X = 0.
    pub fn through(self, z0: f64) -> Self {
        ReferencePlane { z0, ..self }
    }

    /// Cartesian (x, z) of the point at distance `z_normal` above plane abscissa `x_model` (eq. 5).
    pub fn to_cartesian(&self, x_model: f64, z_normal: f64) -> (f64, f64) {
        (
            x_model - z_normal * self.sin,
            x_model * self.tan + z_normal * self.cos + self.z0,
        )
    }

    /// Elevation B̄(X) + cosθ · w of the point at distance `w` above the plane at `x_model`:
    /// the bed elevation for w = B̃, the free-surface elevation η for w = B̃ + H.
    pub fn elevation(&self, x_model: f64, w: f64) -> f64 {
        x_model * self.tan + w * self.cos + self.z0
    }

    /// B̃ at `x_model` for a Cartesian bed z = b(x): the root of X tanθ + Z cosθ = b(X − Z sinθ).
    pub fn offset_of_bed(
        &self,
        x_model: f64,
        bed: &dyn Fn(f64) -> f64,
    ) -> Result<f64, GeometryError> {
        let f = |z: f64| {
            let (x, zc) = self.to_cartesian(x_model, z);
            zc - bed(x)
        };
        let err = |what: &str| GeometryError {
            x: x_model,
            what: what.to_string(),
        };
        let f0 = f(0.0);
        if !f0.is_finite() {
            return Err(err("the bed formula is not finite there"));
        }
        // On the plane to round-off (tan 45° is not exactly 1): B̃ = 0 exactly.
        if f0.abs() <= 1e-14 * (1.0 + (x_model * self.tan).abs()) {
            return Ok(0.0);
        }
        // Bracket the root by doubling steps away from the plane.
        let dir = if f0 < 0.0 { 1.0 } else { -1.0 };
        let (mut near, mut far) = (0.0, dir * 1e-3);
        loop {
            let v = f(far);
            if !v.is_finite() {
                return Err(err("the bed formula is not finite there"));
            }
            if (v > 0.0) != (f0 > 0.0) || v == 0.0 {
                break;
            }
            near = far;
            far *= 2.0;
            if far.abs() > 1e9 {
                return Err(err("the normal to the reference plane never meets the bed"));
            }
        }
        Ok(bisect(near, far, |z| {
            (f(z) > 0.0) == (f0 > 0.0) && f(z) != 0.0
        }))
    }

    /// H at `x_model` over the bed offset `offset` (B̃), for a material that fills
    /// b(x) ≤ z ≤ η(x): the length of the normal segment from the bed that stays inside.
    pub fn normal_thickness(
        &self,
        x_model: f64,
        offset: f64,
        surface: &dyn Fn(f64) -> f64,
    ) -> Result<f64, GeometryError> {
        let inside = |d: f64| {
            let (x, z) = self.to_cartesian(x_model, offset + d);
            z <= surface(x)
        };
        let (x0, z0) = self.to_cartesian(x_model, offset);
        if !surface(x0).is_finite() {
            return Err(GeometryError {
                x: x_model,
                what: "the free-surface formula is not finite there".into(),
            });
        }
        // Below this the thickness cannot be told from round-off in the elevations.
        let tiny = 1e-10 * (1.0 + x0.abs() + z0.abs());
        inside_length(x_model, tiny, inside)
    }
}

/// The length of the segment d ∈ [0, ∞) on which `inside(d)` holds (0 if not even at
/// `tiny`), by doubling then bisection; `x` names the place in errors.
pub(crate) fn inside_length(
    x: f64,
    tiny: f64,
    inside: impl Fn(f64) -> bool,
) -> Result<f64, GeometryError> {
    if !inside(tiny) {
        return Ok(0.0);
    }
    let (mut near, mut far) = (tiny, 2.0 * tiny);
    while inside(far) {
        near = far;
        far *= 2.0;
        if far > 1e9 {
            return Err(GeometryError {
                x,
                what: "the material has no upper free surface".into(),
            });
        }
    }
    Ok(bisect(near, far, inside))
}

/// Bisection between `inside` (predicate true) and `outside` (false), to round-off.
fn bisect(mut inside: f64, mut outside: f64, pred: impl Fn(f64) -> bool) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (inside + outside);
        if mid == inside || mid == outside {
            break;
        }
        if pred(mid) {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horizontal_bed_under_45_degree_plane() {
        // Test 2: for x < 0 the horizontal bed b = 0 lies above the plane z = x: B̃ = −√2 X
        // (positive for X < 0), and zero on the slope.
        let p = ReferencePlane::new(45f64.to_radians());
        let bed = |x: f64| x.max(0.0);
        let b = p.offset_of_bed(-2.0, &bed).unwrap();
        assert!((b - 2.0 * 2f64.sqrt()).abs() < 1e-12, "{b}");
        // The bed point lies at x = 2X, z = 0.
        let (x, z) = p.to_cartesian(-2.0, b);
        assert!((x + 4.0).abs() < 1e-12 && z.abs() < 1e-12, "{x} {z}");
        assert_eq!(p.offset_of_bed(3.0, &bed).unwrap(), 0.0);
        // A layer of vertical depth 1 over the horizontal bed has normal thickness √2 there.
        let h = p.normal_thickness(-2.0, b, &|_x| 1.0).unwrap();
        assert!((h - 2f64.sqrt()).abs() < 1e-9, "{h}");
        // Dry where the surface is the bed.
        assert_eq!(p.normal_thickness(3.0, 0.0, &bed).unwrap(), 0.0);
    }

    #[test]
    fn uniform_layer_on_the_plane() {
        let p = ReferencePlane::new(30f64.to_radians());
        let depth = 0.4; // normal thickness
        let surface = |x: f64| x * p.tan + depth / p.cos;
        let h = p.normal_thickness(1.0, 0.0, &surface).unwrap();
        assert!((h - depth).abs() < 1e-9, "{h}");
    }
}

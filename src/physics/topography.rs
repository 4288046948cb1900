//! General topography (section 4): the bed B(X, Y) over horizontal coordinates, its unit
//! normal n = (−s, c) (eq. 28), the curvature tensor 𝓗 = c³ ∇²B (eq. 33), and the two places
//! where 𝓗 enters model (32): the curvature acceleration of the momentum equation and the
//! bed-pressure factor (1 + U′ᵗ𝓗U′ / (g c))₊ of the friction term (section 5, eq. 43).
//!
//! The geometry is derived **once** from the bed sampled at the cell centres, with the same
//! differences the scheme uses (centred inside, one-sided at the domain's edges), so that a
//! plane sampled on the grid gives exactly its own slope.
//!
//! In 1D (CURV) s and U′ are scalars and the two curvature terms of the momentum equation,
//! −(U′𝓗U′)s/c and (s𝓗U′)U′/c, cancel identically: there 𝓗 acts only through the friction
//! term, as the paper notes after eq. (43). [`curvature_acceleration`] is therefore only
//! evaluated in 2D; a test checks the cancellation.

/// The geometry of a bed sampled on a uniform grid of `nx × ny` cells (row-major).
#[derive(Clone, Debug, PartialEq)]
pub struct Topography {
    /// Bed elevation B at the cell centres.
    pub b: Vec<f64>,
    /// s = ∇B / √(1 + |∇B|²), X and Y components.
    pub sx: Vec<f64>,
    pub sy: Vec<f64>,
    /// c = 1 / √(1 + |∇B|²), the cosine of the local slope angle.
    pub c: Vec<f64>,
    /// ∇B = s / c, X and Y components.
    pub bx: Vec<f64>,
    pub by: Vec<f64>,
    /// 𝓗 = c³ ∇²B: the XX, XY and YY entries.
    pub hxx: Vec<f64>,
    pub hxy: Vec<f64>,
    pub hyy: Vec<f64>,
}

/// First derivative of samples `f(0..n)` with spacing `d` at index `i`: centred inside,
/// one-sided at the ends.
fn d1(n: usize, d: f64, i: usize, f: impl Fn(usize) -> f64) -> f64 {
    if n < 2 {
        0.0
    } else if i == 0 {
        (f(1) - f(0)) / d
    } else if i == n - 1 {
        (f(n - 1) - f(n - 2)) / d
    } else {
        (f(i + 1) - f(i - 1)) / (2.0 * d)
    }
}

/// Second derivative at `i`, from the nearest full three-point stencil.
fn d2(n: usize, d: f64, i: usize, f: impl Fn(usize) -> f64) -> f64 {
    if n < 3 {
        return 0.0;
    }
    let m = i.clamp(1, n - 2);
    (f(m + 1) - 2.0 * f(m) + f(m - 1)) / (d * d)
}

impl Topography {
    /// The geometry of bed samples `b` on an `nx × ny` grid of spacing `dx × dy` (`ny = 1`:
    /// a line, and every Y derivative is zero).
    pub fn from_samples(nx: usize, ny: usize, dx: f64, dy: f64, b: Vec<f64>) -> Self {
        assert_eq!(b.len(), nx * ny);
        let n = b.len();
        let mut t = Topography {
            sx: vec![0.0; n],
            sy: vec![0.0; n],
            c: vec![1.0; n],
            bx: vec![0.0; n],
            by: vec![0.0; n],
            hxx: vec![0.0; n],
            hxy: vec![0.0; n],
            hyy: vec![0.0; n],
            b,
        };
        let at = |i: usize, j: usize| t.b[j * nx + i];
        for j in 0..ny {
            for i in 0..nx {
                let k = j * nx + i;
                let bx = d1(nx, dx, i, |ii| at(ii, j));
                let by = d1(ny, dy, j, |jj| at(i, jj));
                let bxx = d2(nx, dx, i, |ii| at(ii, j));
                let byy = d2(ny, dy, j, |jj| at(i, jj));
                let bxy = d1(ny, dy, j, |jj| d1(nx, dx, i, |ii| at(ii, jj)));
                let c = 1.0 / (1.0 + bx * bx + by * by).sqrt();
                let c3 = c * c * c;
                t.sx[k] = bx * c;
                t.sy[k] = by * c;
                t.c[k] = c;
                t.bx[k] = bx;
                t.by[k] = by;
                t.hxx[k] = c3 * bxx;
                t.hxy[k] = c3 * bxy;
                t.hyy[k] = c3 * byy;
            }
        }
        t
    }

    /// U′ᵗ𝓗U′ at cell `k`.
    #[inline]
    pub fn quadratic(&self, k: usize, u: f64, v: f64) -> f64 {
        self.hxx[k] * u * u + 2.0 * self.hxy[k] * u * v + self.hyy[k] * v * v
    }
}

/// H at cell `k` for a material that fills b ≤ z ≤ η(x, y): the length of the segment of
/// the bed normal (eq. 30: (X, Y, B) + H n) that stays below the free surface.
pub fn normal_thickness(
    t: &Topography,
    k: usize,
    (x, y): (f64, f64),
    surface: &dyn Fn(f64, f64) -> f64,
) -> Result<f64, GeometryError> {
    let (b, sx, sy, c) = (t.b[k], t.sx[k], t.sy[k], t.c[k]);
    if !surface(x, y).is_finite() {
        return Err(GeometryError {
            x,
            what: "the free surface is not finite there".into(),
        });
    }
    let tiny = 1e-10 * (1.0 + x.abs() + y.abs() + b.abs());
    inside_length(x, tiny, |d| b + c * d <= surface(x - sx * d, y - sy * d))
}

/// The curvature acceleration of eq. (32), −(U′ᵗ𝓗U′) s / c + (sᵗ𝓗U′) U′ / c, for
/// s = (sx, sy), 𝓗 = [[hxx, hxy], [hxy, hyy]] and U′ = (u, v). Zero in 1D (v = sy = 0).
#[inline]
pub fn curvature_acceleration(
    s: (f64, f64),
    c: f64,
    h: (f64, f64, f64),
    u: (f64, f64),
) -> (f64, f64) {
    let (hxx, hxy, hyy) = h;
    let hu = (hxx * u.0 + hxy * u.1, hxy * u.0 + hyy * u.1);
    let uhu = u.0 * hu.0 + u.1 * hu.1;
    let shu = s.0 * hu.0 + s.1 * hu.1;
    ((shu * u.0 - uhu * s.0) / c, (shu * u.1 - uhu * s.1) / c)
}

/// The curvature factor of the bed pressure, (1 + U′ᵗ𝓗U′ / (g c))₊ (section 5, eq. 43).
#[inline]
pub fn pressure_factor(uhu: f64, g: f64, c: f64) -> f64 {
    (1.0 + uhu / (g * c)).max(0.0)
}

use super::reference_plane::{GeometryError, inside_length};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sampled_plane_has_its_own_slope_and_no_curvature() {
        let (nx, ny, dx, dy) = (6, 4, 0.1, 0.2);
        let th = 35f64.to_radians();
        let b: Vec<f64> = (0..nx * ny)
            .map(|k| th.tan() * (k % nx) as f64 * dx)
            .collect();
        let t = Topography::from_samples(nx, ny, dx, dy, b);
        for k in 0..nx * ny {
            assert!((t.sx[k] - th.sin()).abs() < 1e-12);
            assert!((t.c[k] - th.cos()).abs() < 1e-12);
            assert!(t.sy[k].abs() < 1e-15);
            assert!(t.hxx[k].abs() < 1e-9 && t.hxy[k].abs() < 1e-9 && t.hyy[k] == 0.0);
        }
    }

    #[test]
    fn curvature_of_a_parabola_is_c_cubed_times_b_second_derivative() {
        // B = X²/2 (1D): B'' = 1, at X = 1 the slope is 1, c = 1/√2, 𝓗 = c³.
        let dx = 0.01;
        let b: Vec<f64> = (0..201).map(|i| 0.5 * (i as f64 * dx).powi(2)).collect();
        let t = Topography::from_samples(201, 1, dx, 1.0, b);
        let c = 1.0 / 2f64.sqrt();
        assert!((t.c[100] - c).abs() < 1e-12);
        assert!((t.hxx[100] - c.powi(3)).abs() < 1e-9);
        // Inside the curvature of the bed line z = B(X) is B''/(1 + B'²)^{3/2} = 𝓗.
    }

    #[test]
    fn in_one_dimension_the_curvature_acceleration_cancels() {
        for &(s, u, h) in &[(0.3, 2.0, 0.7), (-0.9, -5.5, 3.1), (0.6, 13.0, -0.02)] {
            let c = (1.0f64 - s * s).sqrt();
            let (ax, ay) = curvature_acceleration((s, 0.0), c, (h, 0.0, 0.0), (u, 0.0));
            assert!(ax.abs() <= 1e-15 * (u * u * h).abs().max(1.0), "{ax}");
            assert_eq!(ay, 0.0);
        }
    }

    #[test]
    fn pressure_factor_is_clipped_at_zero() {
        assert_eq!(pressure_factor(-100.0, 9.81, 1.0), 0.0);
        assert!((pressure_factor(9.81, 9.81, 1.0) - 2.0).abs() < 1e-15);
    }
}

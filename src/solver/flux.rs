//! The interface flux: the minmod limiter of the second-order reconstruction (and `norm`,
//! the 2-vector length the faces and cells take), and
//! hydrostatic reconstruction (Audusse, Bouchut, Bristeau, Klein & Perthame 2004) with the
//! subcell correction of Chen & Noelle (2017) around an HLL solver for the shallow-water part
//! of both models, written in the direction normal to a face.
//!
//! Inputs are the two reconstructed face states (thickness h, level z of the potential that
//! the reconstruction balances, normal and tangential velocity); w = h + z is a side's free
//! surface. With z* = max(z_L, z_R), h*_L = (h_L + z_L − z*)₊ and h*_R = (h_R + z_R − z*)₊,
//! the HLL flux F(h*_L, h*_R) is computed with wave speeds
//! s_L = min(u_L − c_L, u_R − c_R), s_R = max(u_L + c_L, u_R + c_R), c = √(g_n h),
//! replaced by the dry-front speeds u − c and u + 2c (and mirror) when one side is dry.
//! The tangential momentum is carried upwind by the mass flux.
//!
//! The momentum a face gives each side is returned with that side's own face pressure P_k
//! removed, `mom_l = F_n − P_L`, `mom_r = F_n − P_R`: this is the well-balanced source
//! written as a face contribution, so that a lake at rest (h + z constant, u = 0) gives zero
//! to both sides. Hydrostatic reconstruction takes P_k = p(h*_k), p(h) = g_n h²/2, which is
//! the source −g h ∂z of the half-cell between the cell and the face as long as the face's
//! bed z* lies below both free surfaces. Where it does not (a step higher than the layer
//! beside it: Δ* = z* − min(w_L, w_R) > 0), the high side's layer, h*_k = h_k, lies wholly
//! above the low side's surface, and p(h*_k) carries only g h_k²/2 of the weight
//! g h_k (z_k − z_low side's surface) that it has over the step: on a slope, a layer thinner
//! than the bed step per cell is driven by ~g h²/(2d) instead of g h Δz/d, and a thin film
//! sticks on a bed steeper than its friction. The subcell reconstruction of Chen & Noelle
//! lowers the face's bed to min(w_L, w_R) and integrates the source over it; written as a
//! face pressure it is (before the weight over the step below)
//!
//! ```text
//! P_k = p(h*_k) + g_n h*_k Δ*,    Δ* = (max(z_L, z_R) − min(w_L, w_R))₊
//! ```
//!
//! (only the high side has h*_k > 0 when Δ* > 0; h* and the HLL flux are unchanged).
//!
//! **The weight over the step.** Even where the layer covers the step, hydrostatic
//! reconstruction gives a face the bed force p(h_R) − p(h_L) + p(h*_L) − p(h*_R), which is
//! the centred −g h̄ (z_R − z_L) (exact for a lake and for a layer of uniform thickness on a
//! uniform slope) plus ½ g (w_R − w_L)|z_R − z_L|: a uniform layer on a slope is then driven
//! by g (h Δz − Δz²/2)/d, an O(Δz/h) error of the plane's gravity once the plane is in the
//! potential (RPθ), where it was an exact source before. The face adds the missing part,
//! half to each side, with both factors capped by the thinner side so that it stays
//! continuous where the subcell correction takes over:
//!
//! ```text
//! D = −½ g_n sgn(Δw) min(|Δw|, h_low, h_high) · min(|Δz|, h_low),   P_L −= D/2, P_R += D/2
//! ```
//!
//! (Δw = w_R − w_L, Δz = z_R − z_L, h_low and h_high the sides on the lower and the higher
//! bed). D is zero for a lake (Δw = 0), a shore (the high side dry), a front running down
//! onto a dry bed (the low side dry) and a flat bed, so those stay exactly as before. With
//! both corrections a layer of any uniform thickness h on a uniform bed step Δz per cell is
//! driven by exactly g h Δz/d: the uniform-layer acceleration g(sinθ − μ cosθ) of RPθ holds
//! at first order to round-off, and a thin film slides at first order as at second.

/// √(a² + b²): `hypot` guards against overflow that thicknesses and speeds never reach, at
/// several times the cost (11 % of a 2D step when it was used). In 1D (b = 0) it is |a|
/// exactly, as `hypot` was.
#[inline(always)]
pub(crate) fn norm(a: f64, b: f64) -> f64 {
    (a * a + b * b).sqrt()
}

/// The minmod limiter of two one-sided differences.
#[inline]
pub(crate) fn minmod(a: f64, b: f64) -> f64 {
    if a * b <= 0.0 {
        0.0
    } else if a.abs() < b.abs() {
        a
    } else {
        b
    }
}

/// One side of a face, reconstructed at the face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Side {
    pub h: f64,
    pub z: f64,
    pub un: f64,
    pub ut: f64,
}

/// What a face exchanges, per unit face length, in the face's normal direction.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FaceFlux {
    /// Mass flux from left to right.
    pub mass: f64,
    /// Normal momentum flux minus the left side's face pressure P_L: the left cell gets
    /// −mom_l/d.
    pub mom_l: f64,
    /// Normal momentum flux minus the right side's face pressure P_R: the right cell gets
    /// +mom_r/d.
    pub mom_r: f64,
    /// Tangential momentum flux.
    pub tang: f64,
    /// The pressure part of `mom_l`: the HLL interface pressure minus P_L (the general
    /// topography scheme needs the pressure apart from the advection, `solver::general`).
    pub pres_l: f64,
    /// The pressure part of `mom_r`.
    pub pres_r: f64,
}

/// Hydrostatic reconstruction with the subcell correction + HLL, with effective gravity
/// `gn` (module docs).
#[inline(always)]
pub fn hydrostatic_hll(l: Side, r: Side, gn: f64) -> FaceFlux {
    let zs = l.z.max(r.z);
    let hl = (l.h + l.z - zs).max(0.0);
    let hr = (r.h + r.z - zs).max(0.0);
    let pl = 0.5 * gn * hl * hl;
    let pr = 0.5 * gn * hr * hr;
    // The step above the lower free surface (0 wherever the layer covers the step).
    let (w_l, w_r) = (l.h + l.z, r.h + r.z);
    let step = (zs - w_l.min(w_r)).max(0.0);
    // The layer's weight over the bed step that hydrostatic reconstruction leaves out:
    // ½ g_n (w_R − w_L) |z_R − z_L| where both sides cover the step (½ g_n h² where they
    // do not), half to each side; zero for a lake (w_R = w_L), a shore (the high side dry)
    // and a flat bed.
    let (h_low, h_high) = if l.z <= r.z { (l.h, r.h) } else { (r.h, l.h) };
    let dw = w_r - w_l;
    let m = dw.abs().min(h_low).min(h_high).copysign(dw);
    let half_d = 0.25 * gn * m * (r.z - l.z).abs().min(h_low);
    // The face pressures P_L, P_R (module docs).
    let (face_l, face_r) = (pl + gn * hl * step - half_d, pr + gn * hr * step + half_d);
    let wet_l = hl > 0.0;
    let wet_r = hr > 0.0;
    // No early return for two dry sides: every choice below is a select, so that a loop of
    // faces vectorises (`solver::sweep`). Dry on both sides gives h = u = 0 and s_L = s_R = 0,
    // so the upwind branch returns the zero flux.
    let cl = (gn * hl).sqrt();
    let cr = (gn * hr).sqrt();
    let (ul, ur) = (
        if wet_l { l.un } else { 0.0 },
        if wet_r { r.un } else { 0.0 },
    );
    let (sl, sr) = if !wet_r {
        (ul - cl, ul + 2.0 * cl)
    } else if !wet_l {
        (ur - 2.0 * cr, ur + cr)
    } else {
        ((ul - cl).min(ur - cr), (ul + cl).max(ur + cr))
    };
    let (fl_m, fl_q) = (hl * ul, hl * ul * ul + pl);
    let (fr_m, fr_q) = (hr * ur, hr * ur * ur + pr);
    let (mass, mom, pres) = if sl >= 0.0 {
        (fl_m, fl_q, pl)
    } else if sr <= 0.0 {
        (fr_m, fr_q, pr)
    } else {
        let inv = 1.0 / (sr - sl);
        (
            (sr * fl_m - sl * fr_m + sl * sr * (hr - hl)) * inv,
            (sr * fl_q - sl * fr_q + sl * sr * (hr * ur - hl * ul)) * inv,
            (sr * pl - sl * pr) * inv,
        )
    };
    let tang = if mass > 0.0 { mass * l.ut } else { mass * r.ut };
    FaceFlux {
        mass,
        mom_l: mom - face_l,
        mom_r: mom - face_r,
        tang,
        pres_l: pres - face_l,
        pres_r: pres - face_r,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A side at rest.
    fn still(h: f64, z: f64) -> Side {
        Side {
            h,
            z,
            un: 0.0,
            ut: 0.0,
        }
    }

    #[test]
    fn lake_at_rest_exchanges_nothing() {
        let g = 9.81;
        let f = hydrostatic_hll(still(2.0, 0.5), still(1.5, 1.0), g);
        assert_eq!(f.mass, 0.0);
        assert!(f.mom_l.abs() < 1e-14 && f.mom_r.abs() < 1e-14, "{f:?}");
    }

    /// A uniform layer h on a uniform bed step Δz per cell, at rest: each cell's two faces
    /// are the same face, so the cell's momentum residual is P_L − P_R = mom_r − mom_l, which
    /// must be its whole weight −g h Δz (per spacing) whether the layer covers the step or
    /// not (thick, as thick, thinner, much thinner).
    #[test]
    fn a_uniform_layer_on_a_step_feels_its_whole_weight() {
        let (g, dz) = (9.81, 0.02);
        for h in [0.5, 0.02, 0.01, 0.0005] {
            let f = hydrostatic_hll(still(h, 0.0), still(h, dz), g);
            let force = f.mom_r - f.mom_l;
            assert!(
                (force + g * h * dz).abs() <= 1e-14 * g * h.max(dz) * dz,
                "h = {h}: {force} vs {}",
                -g * h * dz
            );
        }
    }

    #[test]
    fn a_shore_above_the_lake_exchanges_nothing() {
        let g = 9.81;
        let f = hydrostatic_hll(still(0.3, 0.0), still(0.0, 0.5), g);
        assert_eq!((f.mass, f.mom_l, f.mom_r), (0.0, 0.0, 0.0), "{f:?}");
    }

    #[test]
    fn consistent_with_the_physical_flux() {
        let g = 9.81;
        let s = Side {
            h: 1.3,
            z: 0.0,
            un: 7.0,
            ut: 0.5,
        };
        let f = hydrostatic_hll(s, s, g);
        assert!((f.mass - 1.3 * 7.0).abs() < 1e-12);
        assert!((f.mom_l - 1.3 * 49.0).abs() < 1e-12);
        assert!((f.tang - 1.3 * 7.0 * 0.5).abs() < 1e-12);
    }

    #[test]
    fn dry_front_speed_bounds_the_flux() {
        let g = 9.81;
        let f = hydrostatic_hll(
            Side {
                h: 1.0,
                z: 0.0,
                un: 0.0,
                ut: 0.0,
            },
            Side {
                h: 0.0,
                z: 0.0,
                un: 0.0,
                ut: 0.0,
            },
            g,
        );
        // HLL with s_L = −c, s_R = 2c: mass flux h · 2c / 3.
        assert!((f.mass - 2.0 * g.sqrt() / 3.0).abs() < 1e-12, "{f:?}");
    }
}

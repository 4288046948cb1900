//! The interface flux: the minmod limiter of the second-order reconstruction, and
//! hydrostatic reconstruction (Audusse, Bouchut, Bristeau, Klein &
//! Perthame 2004) around an HLL solver for the shallow-water part of the RPθ system, written
//! in the direction normal to a face.
//!
//! Inputs are the two reconstructed face states (thickness h, bed level z of the potential
//! that the reconstruction balances, normal and tangential velocity). With
//! z* = max(z_L, z_R), h*_L = (h_L + z_L − z*)₊ and h*_R = (h_R + z_R − z*)₊, the HLL flux
//! F(h*_L, h*_R) is computed with wave speeds
//! s_L = min(u_L − c_L, u_R − c_R), s_R = max(u_L + c_L, u_R + c_R), c = √(g_n h),
//! replaced by the dry-front speeds u − c and u + 2c (and mirror) when one side is dry.
//! The tangential momentum is carried upwind by the mass flux.
//!
//! The momentum a face gives each side is returned with that side's own pressure removed,
//! `mom_l = F_n − p(h*_L)`, `mom_r = F_n − p(h*_R)`, p(h) = g_n h²/2: this is the
//! hydrostatic-reconstruction source written as a face contribution, so that a lake at rest
//! (h + z constant, u = 0) gives zero to both sides.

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
    /// Normal momentum flux minus the left side's pressure: the left cell gets −mom_l/d.
    pub mom_l: f64,
    /// Normal momentum flux minus the right side's pressure: the right cell gets +mom_r/d.
    pub mom_r: f64,
    /// Tangential momentum flux.
    pub tang: f64,
    /// The pressure part of `mom_l`: the HLL interface pressure minus p(h*_L) (the general
    /// topography scheme needs the pressure apart from the advection, `solver::general`).
    pub pres_l: f64,
    /// The pressure part of `mom_r`.
    pub pres_r: f64,
}

/// Hydrostatic reconstruction + HLL, with effective gravity `gn`.
#[inline(always)]
pub fn hydrostatic_hll(l: Side, r: Side, gn: f64) -> FaceFlux {
    let zs = l.z.max(r.z);
    let hl = (l.h + l.z - zs).max(0.0);
    let hr = (r.h + r.z - zs).max(0.0);
    let pl = 0.5 * gn * hl * hl;
    let pr = 0.5 * gn * hr * hr;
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
        mom_l: mom - pl,
        mom_r: mom - pr,
        tang,
        pres_l: pres - pl,
        pres_r: pres - pr,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lake_at_rest_exchanges_nothing() {
        let g = 9.81;
        let f = hydrostatic_hll(
            Side {
                h: 2.0,
                z: 0.5,
                un: 0.0,
                ut: 0.0,
            },
            Side {
                h: 1.5,
                z: 1.0,
                un: 0.0,
                ut: 0.0,
            },
            g,
        );
        assert_eq!(f.mass, 0.0);
        assert!(f.mom_l.abs() < 1e-14 && f.mom_r.abs() < 1e-14, "{f:?}");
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

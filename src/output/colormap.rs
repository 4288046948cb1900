//! The continuous colour maps of Repose, one per kind of field, shared by the visualiser's
//! meshes and colour bars (`app::colormap`) and the figures of `repose reproduce`
//! (`study::figures`), from the maintained `colorous` crate (d3-scale-chromatic's maps):
//!
//! - sequential, for thickness, speed and the maps across runs: viridis;
//! - diverging, for J and C, centred on 1 ("no correction"): d3's RdBu, blue below the
//!   centre, red above.
//!
//! Colours are sRGB; `t` is clamped to [0, 1] and a NaN is 0.

/// The viridis colour of `t`, sRGB bytes.
pub fn sequential(t: f64) -> [u8; 3] {
    let c = colorous::VIRIDIS.eval_continuous(unit(t));
    [c.r, c.g, c.b]
}

/// The RdBu colour of `t` (blue at 0, light grey at ½, red at 1), sRGB bytes.
pub fn diverging(t: f64) -> [u8; 3] {
    let c = colorous::RED_BLUE.eval_continuous(1.0 - unit(t));
    [c.r, c.g, c.b]
}

fn unit(t: f64) -> f64 {
    if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_at_its_published_samples_and_rdbu_about_its_centre() {
        // matplotlib's viridis: #440154 at 0, #21918c at 0.5, #5ec962 at 0.75, #fde725 at 1
        // (to 2 units of the byte: colorous interpolates its own samples). The visualiser's
        // old table, 9 uneven samples spread evenly, gave viridis(0.6) at 0.75.
        let close = |a: [u8; 3], b: [u8; 3]| a.iter().zip(b).all(|(&x, y)| x.abs_diff(y) <= 2);
        for (t, rgb) in [
            (0.0, [0x44, 0x01, 0x54]),
            (0.5, [0x21, 0x91, 0x8c]),
            (0.75, [0x5e, 0xc9, 0x62]),
            (1.0, [0xfd, 0xe7, 0x25]),
        ] {
            assert!(
                close(sequential(t), rgb),
                "viridis({t}): {:?}",
                sequential(t)
            );
        }
        assert_eq!(sequential(f64::NAN), sequential(0.0));
        assert_eq!(sequential(2.0), sequential(1.0));
        let (lo, mid, hi) = (diverging(0.0), diverging(0.5), diverging(1.0));
        assert!(
            lo[2] > lo[0] && hi[0] > hi[2],
            "blue below, red above: {lo:?} {hi:?}"
        );
        assert!(mid.iter().all(|&v| v > 230), "a light centre: {mid:?}");
    }
}

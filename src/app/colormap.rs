//! Colour maps for the fields drawn on the granular surface, and the colour-bar data.
//!
//! Continuous fields use the sequential map (viridis: thickness, speed) or the diverging
//! one centred on 1 (RdBu: J, C, 1 is "no correction") of `output::colormap`, the same as
//! the figures'. The threshold map is categorical. Colours are sRGB in [0, 1];
//! `to_linear` converts for Bevy's vertex colours.

use crate::output::colormap;
use crate::solver::diagnostics::ThresholdClass;

/// Which map a field uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Map {
    Sequential,
    Diverging,
}

/// The sRGB colour of `t` in [0, 1].
pub fn color(map: Map, t: f32) -> [f32; 3] {
    let c = match map {
        Map::Sequential => colormap::sequential(t as f64),
        Map::Diverging => colormap::diverging(t as f64),
    };
    c.map(|v| v as f32 / 255.0)
}

/// The colour of a threshold class: the two pathological cases stand out in red and orange.
pub fn threshold_color(c: ThresholdClass) -> [f32; 3] {
    match c {
        ThresholdClass::ShouldRestAndRests => [0.55, 0.62, 0.72],
        ThresholdClass::ShouldMoveAndMoves => [0.35, 0.72, 0.40],
        ThresholdClass::ShouldRestButMoves => [0.90, 0.10, 0.12],
        ThresholdClass::ShouldMoveButRests => [1.00, 0.60, 0.00],
    }
}

/// sRGB → linear, for vertex colours.
pub fn to_linear(c: [f32; 3]) -> [f32; 4] {
    let f = |v: f32| {
        if v <= 0.04045 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    [f(c[0]), f(c[1]), f(c[2]), 1.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_middle_of_the_maps() {
        let byte = |c: [f32; 3]| c.map(|v| (v * 255.0).round() as u8);
        assert_eq!(byte(color(Map::Sequential, 0.0)), colormap::sequential(0.0));
        assert_eq!(byte(color(Map::Sequential, 2.0)), colormap::sequential(1.0));
        assert_eq!(byte(color(Map::Diverging, 0.5)), colormap::diverging(0.5));
        assert_eq!(
            byte(color(Map::Sequential, f32::NAN)),
            colormap::sequential(0.0)
        );
        let l = to_linear([1.0, 0.5, 0.0]);
        assert!(
            (l[0] - 1.0).abs() < 1e-6 && (l[1] - 0.214).abs() < 1e-3 && l[2] == 0.0 && l[3] == 1.0
        );
    }
}

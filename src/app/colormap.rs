//! Colour maps for the fields drawn on the granular surface, and the colour-bar data.
//!
//! Continuous fields use a viridis-like sequential map (thickness, speed) or a diverging
//! map centred on 1 (J, C: 1 is "no correction"). The threshold map is categorical.
//! Colours are sRGB in [0, 1]; `to_linear` converts for Bevy's vertex colours.

use crate::solver::diagnostics::ThresholdClass;

/// Control points of the sequential map (viridis, sampled).
const VIRIDIS: [[f32; 3]; 9] = [
    [0.267, 0.005, 0.329],
    [0.283, 0.141, 0.458],
    [0.254, 0.265, 0.530],
    [0.207, 0.372, 0.553],
    [0.164, 0.471, 0.558],
    [0.128, 0.567, 0.551],
    [0.135, 0.659, 0.518],
    [0.478, 0.821, 0.319],
    [0.993, 0.906, 0.144],
];

/// Control points of the diverging map (blue, white, red).
const DIVERGING: [[f32; 3]; 5] = [
    [0.230, 0.299, 0.754],
    [0.552, 0.690, 0.996],
    [0.865, 0.865, 0.865],
    [0.958, 0.604, 0.482],
    [0.706, 0.016, 0.150],
];

fn sample(points: &[[f32; 3]], t: f32) -> [f32; 3] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (points.len() - 1) as f32;
    let k = (x.floor() as usize).min(points.len() - 2);
    let f = x - k as f32;
    let (a, b) = (points[k], points[k + 1]);
    [
        a[0] + f * (b[0] - a[0]),
        a[1] + f * (b[1] - a[1]),
        a[2] + f * (b[2] - a[2]),
    ]
}

/// Which map a field uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Map {
    Sequential,
    Diverging,
}

/// The sRGB colour of `t` in [0, 1].
pub fn color(map: Map, t: f32) -> [f32; 3] {
    match map {
        Map::Sequential => sample(&VIRIDIS, t),
        Map::Diverging => sample(&DIVERGING, t),
    }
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
        assert_eq!(color(Map::Sequential, 0.0), VIRIDIS[0]);
        assert_eq!(color(Map::Sequential, 1.0), VIRIDIS[8]);
        assert_eq!(color(Map::Sequential, 2.0), VIRIDIS[8]);
        assert_eq!(color(Map::Diverging, 0.5), DIVERGING[2]);
        assert_eq!(color(Map::Sequential, f32::NAN), VIRIDIS[0]);
        let l = to_linear([1.0, 0.5, 0.0]);
        assert!(
            (l[0] - 1.0).abs() < 1e-6 && (l[1] - 0.214).abs() < 1e-3 && l[2] == 0.0 && l[3] == 1.0
        );
    }
}

//! The parameters of a run that both models read: the physics (gravity, reference plane,
//! friction law, correction of Table 1, curvature switch) and the numerics (CFL number,
//! spatial order). The solver holds one of each; the visualiser may change them between
//! steps.

use crate::physics::correction::Correction;
use crate::physics::correction::Rule;
use crate::physics::friction::FrictionLaw;
use crate::physics::readings::{JFactor, Readings};
use crate::physics::reference_plane::ReferencePlane;

/// The physics of a run: gravity, plane, friction and correction. May change between steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Physics {
    pub g: f64,
    pub plane: ReferencePlane,
    pub friction: FrictionLaw,
    pub correction: Correction,
    /// General-topography model only: 𝓗 in the friction's bed pressure (false: 𝓗 = 0 there).
    pub curvature: bool,
    /// The readings of the paper's open choices (`physics::readings`).
    pub readings: Readings,
}

impl Physics {
    /// Table 1's rule for this run's correction, with J entering as the readings say.
    #[inline]
    pub fn rule(&self) -> Rule {
        let mut r = self.correction.rule();
        r.positive = self.readings.j_factor == JFactor::Positive;
        r
    }
}

/// Spatial order of the scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    First,
    Second,
}

/// Numerical parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Numerics {
    pub cfl: f64,
    pub order: Order,
}

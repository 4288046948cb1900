//! The parameters of a run that both models read: the physics (gravity, reference plane,
//! friction law, correction of Table 1, curvature switch) and the numerics (CFL number,
//! spatial order). The solver holds one of each; the visualiser may change them between
//! steps.

use crate::physics::correction::Correction;
use crate::physics::friction::FrictionLaw;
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

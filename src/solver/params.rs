//! The parameters of a run that both models read: the physics (gravity, reference plane,
//! friction law, correction of Table 1, curvature switch) and the numerics (CFL number,
//! spatial order, rest criterion). The solver holds one of each; the visualiser may change them between
//! steps.

use crate::physics::correction::Correction;
use crate::physics::correction::Rule;
use crate::physics::friction::FrictionLaw;
use crate::physics::readings::{JFactor, Readings};
use crate::physics::reference_plane::ReferencePlane;
use serde::{Deserialize, Serialize};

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

/// Spatial order of the scheme; written `1` or `2` in a scene (any other number is refused
/// where the scene is parsed, at its place in the file).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "i64", into = "i64")]
pub enum Order {
    First,
    Second,
}

impl TryFrom<i64> for Order {
    type Error = String;

    fn try_from(n: i64) -> Result<Order, String> {
        match n {
            1 => Ok(Order::First),
            2 => Ok(Order::Second),
            _ => Err(format!("expected order 1 or 2, found {n}")),
        }
    }
}

impl From<Order> for i64 {
    fn from(o: Order) -> i64 {
        match o {
            Order::First => 1,
            Order::Second => 2,
        }
    }
}

/// The discrete rest criterion of a cell at rest beside a held face (`solver::rp`, issues
/// 16 item 2 and 21 item 3). Both keep a cell whose faces are all held exactly at rest, bit
/// for bit. The scene's default is `Centred` for RPθ and `OneSided` for the general model
/// (`scene::Scene::rest`); `Solver::new` takes what it is given.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum RestCriterion {
    /// A held face gives its cells nothing: a cell with one held and one open face weighs
    /// its whole friction against the open face's half only, and an open face between two
    /// cells at rest passes its whole HLL flux, numerical diffusion of mass included (the
    /// step reports the cells whose thickness it changes as moving).
    #[default]
    OneSided,
    /// A cell at rest with at least one open face also receives what its held faces carry
    /// at rest (their pressure, bed and gravity terms; no mass), so that its friction is
    /// weighed against the whole driving force of its cell, as in the continuum; and an open
    /// face between two cells at rest passes no mass: no transport at zero velocity. RPθ
    /// only.
    Centred,
}

impl RestCriterion {
    pub const ALL: [(RestCriterion, &'static str); 2] = [
        (RestCriterion::OneSided, "onesided"),
        (RestCriterion::Centred, "centred"),
    ];
}

/// Numerical parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Numerics {
    pub cfl: f64,
    pub order: Order,
    pub rest: RestCriterion,
}

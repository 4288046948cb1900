//! The paper's equations, free of any numerics.
//!
//! - [`friction`]: the basal friction coefficient μ_b, Coulomb (eq. 4) and
//!   Pouliquen–Forterre (eq. 3).
//! - [`correction`]: the bed-pressure correction factor C of Table 1, P_b = C · g H cosθ
//!   (eqs. 13, 15, 21, 37).
//! - [`reference_plane`]: the geometry of the reference plane of slope θ (eqs. 5, 6, 12, 34–36):
//!   model coordinates (X, Z) ↔ Cartesian (x, z), and the conversion of a Cartesian bed and
//!   free surface into B̃ and H.
//! - [`topography`]: a general bed B(X, Y): normal (eq. 28), curvature tensor 𝓗 (eq. 33),
//!   the curvature terms of eq. (32) and the bed-pressure factor of eq. (43).
//! - [`readings`]: the choices the paper's text leaves open (the form of J, |U|max, how J
//!   enters C), each a named option with its default.

pub mod correction;
pub mod friction;
pub mod readings;
pub mod reference_plane;
pub mod topography;

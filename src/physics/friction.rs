//! Basal friction coefficient μ_b (section 1 of the paper).
//!
//! - Coulomb, eq. (4): μ_b = tan δ0, the same at rest and in motion.
//! - Pouliquen–Forterre, eq. (3), with Fr = |u| / √(g h):
//!   μ_stop(h) = tan δ1 + (tan δ2 − tan δ1) / (1 + h/L),
//!   μ_start(h) = tan δ3 + (tan δ2 − tan δ1) / (1 + h/L),
//!   μ = μ_stop(h β / Fr) for Fr > β, and
//!   μ = μ_start(h) + (Fr/β)^γ (μ_stop(h) − μ_start(h)) for 0 ≤ Fr ≤ β.
//!   At rest (Fr = 0) the threshold is μ_start(h).
//!
//! Friction is a threshold, not a drag: how it is applied (a projection that stops material
//! exactly and never reverses a velocity) is the scheme's business, see `solver::rp`.

/// Parameters of the Pouliquen–Forterre law, angles in radians, lengths in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pouliquen {
    pub beta: f64,
    pub l: f64,
    pub gamma: f64,
    pub delta1: f64,
    pub delta2: f64,
    pub delta3: f64,
}

impl Pouliquen {
    /// The glass-bead values of the paper's section 1 (Pouliquen & Forterre 2002).
    pub fn glass_beads() -> Self {
        Pouliquen {
            beta: 0.136,
            l: 0.65e-3,
            gamma: 1e-3,
            delta1: 21f64.to_radians(),
            delta2: 30.7f64.to_radians(),
            delta3: 22.2f64.to_radians(),
        }
    }

    fn thickness_term(&self, h: f64) -> f64 {
        (self.delta2.tan() - self.delta1.tan()) / (1.0 + h / self.l)
    }

    /// μ_stop(h).
    pub fn mu_stop(&self, h: f64) -> f64 {
        self.delta1.tan() + self.thickness_term(h)
    }

    /// μ_start(h).
    pub fn mu_start(&self, h: f64) -> f64 {
        self.delta3.tan() + self.thickness_term(h)
    }

    /// μ_P(h, Fr), eq. (3).
    pub fn mu(&self, h: f64, froude: f64) -> f64 {
        if froude > self.beta {
            self.mu_stop(h * self.beta / froude)
        } else {
            let start = self.mu_start(h);
            start + (froude / self.beta).powf(self.gamma) * (self.mu_stop(h) - start)
        }
    }
}

/// A friction law with its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FrictionLaw {
    /// Constant μ = tan δ0 (eq. 4), δ0 in radians.
    Coulomb { delta0: f64 },
    /// μ(h, Fr) of eq. (3).
    Pouliquen(Pouliquen),
}

impl FrictionLaw {
    /// μ_b for a layer of thickness `h` moving at `speed`, with gravity `g` in Fr = |u|/√(g h).
    pub fn mu(&self, h: f64, speed: f64, g: f64) -> f64 {
        match self {
            FrictionLaw::Coulomb { delta0 } => delta0.tan(),
            FrictionLaw::Pouliquen(p) => {
                if h <= 0.0 || speed == 0.0 {
                    p.mu_start(h.max(0.0))
                } else {
                    p.mu(h, speed / (g * h).sqrt())
                }
            }
        }
    }

    /// μ_b and its rate ∂μ_b/∂|u| on the branch where friction grows with speed (Pouliquen's
    /// Fr > β, where μ = μ_stop(z), z = hβ/Fr: ∂μ/∂|u| = (tan δ2 − tan δ1)(z/L)/((1 + z/L)² |u|));
    /// 0 for Coulomb and on Pouliquen's weakening branch Fr ≤ β. The schemes use the rate to
    /// take the friction implicitly where it damps (`solver::rp`, "Friction"), so that a
    /// steady flow is reached without a limit cycle at any Δt.
    pub fn mu_and_rate(&self, h: f64, speed: f64, g: f64) -> (f64, f64) {
        match self {
            FrictionLaw::Coulomb { delta0 } => (delta0.tan(), 0.0),
            FrictionLaw::Pouliquen(p) => {
                if h <= 0.0 || speed == 0.0 {
                    return (p.mu_start(h.max(0.0)), 0.0);
                }
                let froude = speed / (g * h).sqrt();
                let mu = p.mu(h, froude);
                if froude > p.beta {
                    let z = h * p.beta / froude / p.l;
                    let rate =
                        (p.delta2.tan() - p.delta1.tan()) * z / ((1.0 + z) * (1.0 + z) * speed);
                    (mu, rate)
                } else {
                    (mu, 0.0)
                }
            }
        }
    }

    /// The constant μ = tan δ0 of Coulomb friction; `None` for a law whose μ depends on the
    /// flow. The schemes take it once per stage rather than once per cell.
    pub fn coulomb_mu(&self) -> Option<f64> {
        match self {
            FrictionLaw::Coulomb { delta0 } => Some(delta0.tan()),
            FrictionLaw::Pouliquen(_) => None,
        }
    }

    /// The static threshold: μ at rest.
    pub fn mu_start(&self, h: f64) -> f64 {
        match self {
            FrictionLaw::Coulomb { delta0 } => delta0.tan(),
            FrictionLaw::Pouliquen(p) => p.mu_start(h.max(0.0)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pouliquen_is_continuous_at_beta_and_starts_at_mu_start() {
        let p = Pouliquen::glass_beads();
        let h = 2e-3;
        let below = p.mu(h, p.beta * (1.0 - 1e-12));
        let above = p.mu(h, p.beta * (1.0 + 1e-12));
        assert!((below - above).abs() < 1e-9, "{below} vs {above}");
        assert!((below - p.mu_stop(h)).abs() < 1e-9);
        assert_eq!(p.mu(h, 0.0), p.mu_start(h));
        // Thick layers: the thresholds tend to tan δ1 and tan δ3.
        assert!((p.mu_stop(1e3) - 21f64.to_radians().tan()).abs() < 1e-5);
        assert!((p.mu_start(1e3) - 22.2f64.to_radians().tan()).abs() < 1e-5);
        // Thin layers are harder to set in motion.
        assert!(p.mu_start(1e-4) > p.mu_start(1e-2));
    }

    #[test]
    fn the_rate_is_the_derivative_of_mu_in_speed_where_friction_grows() {
        let f = FrictionLaw::Pouliquen(Pouliquen::glass_beads());
        let (h, g) = (4e-3f64, 9.81f64);
        let beta_speed = 0.136 * (g * h).sqrt();
        for speed in [1.5 * beta_speed, 3.0 * beta_speed, 20.0 * beta_speed] {
            let (mu, rate) = f.mu_and_rate(h, speed, g);
            assert_eq!(mu, f.mu(h, speed, g), "the same μ bit for bit");
            let d = 1e-6 * speed;
            let fd = (f.mu(h, speed + d, g) - f.mu(h, speed - d, g)) / (2.0 * d);
            assert!(
                rate > 0.0 && (rate - fd).abs() < 1e-6 * rate,
                "{rate} vs {fd}"
            );
        }
        // Weakening branch, rest and Coulomb: no rate.
        assert_eq!(f.mu_and_rate(h, 0.5 * beta_speed, g).1, 0.0);
        assert_eq!(f.mu_and_rate(h, 0.0, g), (f.mu_start(h), 0.0));
        let c = FrictionLaw::Coulomb {
            delta0: 30f64.to_radians(),
        };
        assert_eq!(c.mu_and_rate(h, 1.0, g), (30f64.to_radians().tan(), 0.0));
    }

    #[test]
    fn coulomb_is_constant() {
        let f = FrictionLaw::Coulomb {
            delta0: 30f64.to_radians(),
        };
        assert_eq!(f.mu(0.1, 3.0, 9.81), 30f64.to_radians().tan());
        assert_eq!(f.mu_start(0.0), 30f64.to_radians().tan());
    }
}

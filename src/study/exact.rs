//! Exact solutions the paper's tests lean on, with the scenes that pose them: the dam break
//! on an incline with Coulomb friction (Mangeney, Heinrich & Roche 2000) and the uniform
//! layer sliding on a periodic incline (u = u0 + g (sinθ − tanδ cosθ) t).

/// The dam-break set-up: slope θ, friction δ (degrees), reservoir height h0 (normal to the
/// plane) for X > 0, time t.
#[derive(Clone, Copy, Debug)]
pub struct DamBreak {
    pub theta: f64,
    pub delta: f64,
    pub h0: f64,
    pub t: f64,
    pub gravity: f64,
}

impl Default for DamBreak {
    fn default() -> Self {
        DamBreak {
            theta: 35.0,
            delta: 20.0,
            h0: 1.0,
            t: 1.0,
            gravity: 9.81,
        }
    }
}

impl DamBreak {
    /// The scene (RPθ, NC, first or second order) on `cells` cells of X ∈ [−9 cosθ, 4 cosθ].
    pub fn scene(&self, cells: usize, order: u8) -> String {
        let c = self.theta.to_radians().cos();
        format!(
            "Scene(name: \"dam-break\", model: ReferencePlane(theta: {}),
               domain: Line(x: ({}, {}), cells: {cells}),
               mass: Thickness(\"if(X > 0, {}, 0)\"), friction: Coulomb(delta0: {}),
               correction: NC, cfl: 0.9, order: {order}, t_end: {}, gravity: {})",
            self.theta,
            -9.0 * c,
            4.0 * c,
            self.h0,
            self.delta,
            self.t,
            self.gravity
        )
    }

    /// H at model abscissa X (along-slope s = −X / cosθ, downhill positive, dam at s = 0).
    pub fn h(&self, x_model: f64) -> f64 {
        let (th, de) = (self.theta.to_radians(), self.delta.to_radians());
        let (c, g, t) = (th.cos(), self.gravity, self.t);
        let s = -x_model / c;
        let c0 = (g * self.h0 * c).sqrt();
        let m = g * (th.sin() - c * de.tan());
        if s <= m * t * t / 2.0 - c0 * t {
            self.h0
        } else if s <= m * t * t / 2.0 + 2.0 * c0 * t {
            (2.0 * c0 - s / t + m * t / 2.0).powi(2) / (9.0 * g * c)
        } else {
            0.0
        }
    }

    /// L1 error ∑ |H − H_exact| Δs of a state given at cell centres X with cell size ΔX.
    pub fn l1(&self, x: &[f64], h: &[f64], dx: f64) -> f64 {
        let ds = dx / self.theta.to_radians().cos();
        x.iter()
            .zip(h)
            .map(|(&x, &h)| (h - self.h(x)).abs() * ds)
            .sum()
    }
}

/// The sliding layer: H = 0.5 m on a periodic 30° incline, downhill speed u0, friction δ.
#[derive(Clone, Copy, Debug)]
pub struct SlidingLayer {
    pub theta: f64,
    pub delta: f64,
    pub u0: f64,
    pub gravity: f64,
}

impl SlidingLayer {
    /// The scene on 50 cells.
    pub fn scene(&self, t_end: f64) -> String {
        format!(
            "Scene(name: \"sliding-layer\", model: ReferencePlane(theta: {}),
               domain: Line(x: (0.0, 2.0), cells: 50),
               boundaries: Boundaries(x_min: Periodic, x_max: Periodic, y_min: Periodic, y_max: Periodic),
               mass: Thickness(\"0.5\"), initial_velocity: ({}, 0.0),
               friction: Coulomb(delta0: {}), correction: J, cfl: 0.9, t_end: {t_end},
               gravity: {})",
            self.theta, -self.u0, self.delta, self.gravity
        )
    }

    /// The downhill speed at time t (0 once stopped, for δ > θ).
    pub fn u(&self, t: f64) -> f64 {
        let (th, de) = (self.theta.to_radians(), self.delta.to_radians());
        (self.u0 + self.gravity * (th.sin() - de.tan() * th.cos()) * t).max(0.0)
    }
}

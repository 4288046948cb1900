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

/// The similarity solution of Savage & Hutter (Hutter, Siegel, Savage & Nohguchi 1993) for
/// the hydrostatic model (earth pressure coefficient 1) with Coulomb friction: a parabolic
/// cap h = H(t) (1 − ((s − s_c)/g)²)₊ along the slope s (downhill positive) whose centre
/// slides as s_c = ½ G (sinθ − tanδ cosθ) t² and whose half-length obeys
/// g̈ = 2 G cosθ H0 g0 / g², H g = H0 g0, from rest. Valid while the whole mass moves
/// downhill (the rear speed ṡ_c − ġ stays positive), so that the friction keeps one sign:
/// tanθ − tanδ > 2 H0 / g0 ensures it from the start.
#[derive(Clone, Copy, Debug)]
pub struct Similarity {
    pub theta: f64,
    pub delta: f64,
    /// Initial half-length and height, m.
    pub g0: f64,
    pub h0: f64,
    pub t: f64,
    pub gravity: f64,
}

impl Default for Similarity {
    fn default() -> Self {
        Similarity {
            theta: 35.0,
            delta: 20.0,
            g0: 1.0,
            h0: 0.1,
            t: 1.0,
            gravity: 9.81,
        }
    }
}

impl Similarity {
    /// The scene (RPθ, NC, first or second order) on `cells` cells of s ∈ [−3, 6] m.
    pub fn scene(&self, cells: usize, order: u8) -> String {
        let c = self.theta.to_radians().cos();
        format!(
            "Scene(name: \"similarity\", model: ReferencePlane(theta: {}),
               domain: Line(x: ({}, {}), cells: {cells}),
               mass: Thickness(\"max({} * (1 - (X / {} / {})^2), 0)\"),
               friction: Coulomb(delta0: {}), correction: NC, cfl: 0.9, order: {order},
               t_end: {}, gravity: {})",
            self.theta,
            -6.0 * c,
            3.0 * c,
            self.h0,
            c,
            self.g0,
            self.delta,
            self.t,
            self.gravity
        )
    }

    /// (s_c, g) at time t (fourth-order Runge–Kutta on g̈ = K / g², 10⁴ steps).
    pub fn centre_and_half_length(&self, t: f64) -> (f64, f64) {
        let (th, de, gr) = (
            self.theta.to_radians(),
            self.delta.to_radians(),
            self.gravity,
        );
        let k = 2.0 * gr * th.cos() * self.h0 * self.g0;
        let f = |y: [f64; 2]| [y[1], k / (y[0] * y[0])];
        let n = 10_000;
        let dt = t / n as f64;
        let mut y = [self.g0, 0.0];
        for _ in 0..n {
            let a = f(y);
            let b = f([y[0] + 0.5 * dt * a[0], y[1] + 0.5 * dt * a[1]]);
            let c = f([y[0] + 0.5 * dt * b[0], y[1] + 0.5 * dt * b[1]]);
            let d = f([y[0] + dt * c[0], y[1] + dt * c[1]]);
            for i in 0..2 {
                y[i] += dt / 6.0 * (a[i] + 2.0 * b[i] + 2.0 * c[i] + d[i]);
            }
        }
        (0.5 * gr * (th.sin() - de.tan() * th.cos()) * t * t, y[0])
    }

    /// H at model abscissa X at the set-up's time.
    pub fn h(&self, x_model: f64) -> f64 {
        let (sc, g) = self.centre_and_half_length(self.t);
        self.h_with(x_model, sc, g)
    }

    fn h_with(&self, x_model: f64, sc: f64, g: f64) -> f64 {
        let s = -x_model / self.theta.to_radians().cos();
        let xi = (s - sc) / g;
        (self.h0 * self.g0 / g * (1.0 - xi * xi)).max(0.0)
    }

    /// L1 error ∑ |H − H_exact| Δs of a state at cell centres X with cell size ΔX.
    pub fn l1(&self, x: &[f64], h: &[f64], dx: f64) -> f64 {
        let (sc, g) = self.centre_and_half_length(self.t);
        let ds = dx / self.theta.to_radians().cos();
        x.iter()
            .zip(h)
            .map(|(&x, &h)| (h - self.h_with(x, sc, g)).abs() * ds)
            .sum()
    }
}

//! One stage of a time step, as every model's kernel sees it: what it reads ([`Stage`]:
//! the grid, the boundaries, the parameters, the input state, Δt and the domain's speed),
//! what it writes ([`Out`]: the new state, J, C and the moving flags) and what it reports
//! ([`Stats`]: the wave-speed bound of the next time step, the largest speed, the outflow
//! rate and whether a thickness would have become negative; [`Needs`] says which of the
//! first two the time stepper will read).

use super::grid::{Boundaries, Grid};
use super::params::Physics;
use super::state::State;

/// The relative round-off allowed in a face's driving slope: a difference of two values of
/// ζ divided by the spacing is known to a few ulps of the values, so a lake whose surface is
/// level to round-off has a discrete slope of that size, which a frictionless lake (μ = 0)
/// must still hold.
pub(crate) const ROUND_OFF: f64 = 16.0 * f64::EPSILON;

/// Everything one stage of a model reads besides the model's own bed geometry.
#[derive(Clone, Copy)]
pub(crate) struct Stage<'a> {
    pub grid: &'a Grid,
    pub bc: Boundaries,
    pub ph: Physics,
    /// Second-order reconstruction (`Order::Second`).
    pub second: bool,
    /// The centred rest criterion (`RestCriterion::Centred`; RPθ).
    pub centred: bool,
    pub input: &'a State,
    /// The largest speed at the start of the stage (|U|max of the Velocity corrections).
    pub speed_max: f64,
    pub dt: f64,
    /// tan δ0 for Coulomb friction (`FrictionLaw::coulomb_mu`), taken once per stage.
    pub coulomb_mu: Option<f64>,
    /// What the stage reports besides the state (a sweep leaves out the rest; the
    /// reference kernels compute everything).
    pub needs: Needs,
}

/// Per-stage statistics.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Stats {
    /// max over cells of (|U| + c)/ΔX̂ + (|V| + c)/ΔY after the stage.
    pub amax: f64,
    /// max speed after the stage.
    pub speed_max: f64,
    /// Rate at which mass (volume) leaves through the boundaries.
    pub outflow_rate: f64,
    /// Whether any cell would have become negative.
    pub negative: bool,
}

impl Stats {
    /// Takes in the wave bounds `wa` and speeds `ws` of some cells, as far as `needs` had
    /// them computed.
    #[inline(always)]
    pub(crate) fn take_bounds(&mut self, needs: Needs, wa: &[f64], ws: &[f64]) {
        if needs == Needs::BoundAndSpeed {
            self.amax = self.amax.max(max_of(wa));
        }
        if needs != Needs::Nothing {
            self.speed_max = self.speed_max.max(max_of(ws));
        }
    }

    /// The statistics of two parts of a stage together.
    pub(crate) fn merge(self, o: Stats) -> Stats {
        Stats {
            amax: self.amax.max(o.amax),
            speed_max: self.speed_max.max(o.speed_max),
            outflow_rate: self.outflow_rate + o.outflow_rate,
            negative: self.negative || o.negative,
        }
    }
}

/// Output buffers of a stage.
pub(crate) struct Out<'a> {
    pub state: &'a mut State,
    pub j: &'a mut [f64],
    pub c: &'a mut [f64],
    pub moving: &'a mut [u8],
}

/// The largest of `x` (0 when empty), as a fold of `f64::max` would give it, in eight
/// independent lanes.
#[inline(always)]
pub(crate) fn max_of(x: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let chunks = x.chunks_exact(8);
    let tail = chunks.remainder();
    for c in chunks {
        for l in 0..8 {
            acc[l] = acc[l].max(c[l]);
        }
    }
    let mut m = tail.iter().fold(0.0f64, |m, &v| m.max(v));
    for a in acc {
        m = m.max(a);
    }
    m
}

/// What a stage reports of its output besides the state: the wave-speed bound (the next
/// time step) and the largest speed (the Velocity corrections). A first-order stage needs
/// both; the first stage of Heun's scheme only the speed (its second stage limits
/// Velocity*); the second stage neither (Heun's average computes them for the final state).
/// Leaving them out saves a division and up to three square roots per cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Needs {
    BoundAndSpeed,
    Speed,
    Nothing,
}

/// `Needs` as the code of a const parameter: 2 = bound and speed, 1 = speed, 0 = nothing.
pub(crate) const NEED_ALL: u8 = 2;
pub(crate) const NEED_SPEED: u8 = 1;
pub(crate) const NEED_NOTHING: u8 = 0;

//! When a run's avalanche stopped, under three definitions (issue 16, item 7), recorded in
//! `run.csv`:
//!
//! - `stop_time`: the first time after which the kinetic energy ∑ ½ volume |u|² stays below
//!   [`STOPPED`] (0.1 %) of its peak so far;
//! - `stop_time_rest`: the first time after which every wet cell (H above the run's wet
//!   threshold) stays at rest: its velocity is zero after the step (the friction projection
//!   stopped it, or every face around it is held). Films thinner than the wet threshold are
//!   not counted (they are not part of the deposit's extent either);
//! - `stop_time_front`: the first time after which the speed of the front stays below
//!   [`FRONT_SPEED`] (1 cm/s). The front is the downslope end of the wet extent along X
//!   (`x_max_wet` where downslope is +X, `x_min_wet` where it is −X, both where the bed is
//!   level along X, as on a horizontal plane); its speed is the largest material speed
//!   (`Solver::speed`) of the wet cells within [`FRONT_CELLS`] cells of it, in any row. (Not
//!   each row's own downslope end: on Test 8's chute the rows along the side walls end in a
//!   film that drains down the 40° incline for seconds after the front has stopped.)
//!
//! Each is checked where the run checks its kinetic energy (every
//! [`super::run::STOP_CHECK_EVERY`] steps and at each output time); each is `None` while
//! the condition does not hold at the last check.

use crate::solver::Solver;

/// The fraction of its peak kinetic energy below which a run counts as stopped.
pub const STOPPED: f64 = 1e-3;

/// The front speed below which the front counts as stopped, m/s.
pub const FRONT_SPEED: f64 = 0.01;

/// How many cells behind the downslope end of the wet extent count as the front (the end
/// cell itself and the next one upslope).
pub const FRONT_CELLS: usize = 2;

/// Tracks the three stop criteria over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StopWatch {
    /// The peak kinetic energy and its time.
    pub peak: (f64, f64),
    /// Since when the kinetic energy is below [`STOPPED`] × its peak.
    pub below_since: Option<f64>,
    /// Since when every wet cell is at rest.
    pub rest_since: Option<f64>,
    /// Since when the front moves slower than [`FRONT_SPEED`].
    pub front_since: Option<f64>,
}

/// Whether the criterion holds now: keeps its first time, or forgets it.
fn since(slot: &mut Option<f64>, holds: bool, t: f64) {
    if holds {
        slot.get_or_insert(t);
    } else {
        *slot = None;
    }
}

impl StopWatch {
    /// Records the state of `s` at its current time, its kinetic energy `ke` already summed.
    pub fn record(&mut self, s: &Solver, ke: f64, wet_threshold: f64) {
        let t = s.time();
        if ke > self.peak.0 {
            self.peak = (ke, t);
        }
        since(&mut self.below_since, ke < STOPPED * self.peak.0, t);
        let (at_rest, front) = wet_rest_and_front_speed(s, wet_threshold);
        // Before anything has moved (t = 0, or a pile at rest from the start) the criteria
        // hold trivially; they are recorded as they are, like the kinetic energy's.
        since(&mut self.rest_since, at_rest, t);
        since(&mut self.front_since, front < FRONT_SPEED, t);
    }

    /// The values a checkpoint keeps (NaN for `None`).
    pub fn to_array(self) -> Vec<f64> {
        let n = |o: Option<f64>| o.unwrap_or(f64::NAN);
        vec![
            self.peak.0,
            self.peak.1,
            n(self.below_since),
            n(self.rest_since),
            n(self.front_since),
        ]
    }

    /// From a checkpoint's values (as [`StopWatch::to_array`] wrote them).
    pub fn from_array(w: &[f64]) -> Result<StopWatch, String> {
        if w.len() != 5 {
            return Err(format!(
                "the checkpoint's `watch` has {} values, expected 5 (written by an older \
                 repose? run the scene again)",
                w.len()
            ));
        }
        let o = |v: f64| (!v.is_nan()).then_some(v);
        Ok(StopWatch {
            peak: (w[0], w[1]),
            below_since: o(w[2]),
            rest_since: o(w[3]),
            front_since: o(w[4]),
        })
    }
}

/// +1 when downslope is +X (the bed's last cell of the middle row lower than its first),
/// −1 when it is −X, 0 where the two are level (both ends of a row are fronts).
pub fn downslope(s: &Solver) -> f64 {
    let g = &s.grid;
    let j = g.ny / 2;
    let (z0, z1) = (s.point(0, j, 0.0).1, s.point(g.nx - 1, j, 0.0).1);
    if z1 < z0 {
        1.0
    } else if z1 > z0 {
        -1.0
    } else {
        0.0
    }
}

/// Whether every wet cell of `s` has zero velocity, and the largest speed of its front
/// cells (the wet cells within [`FRONT_CELLS`] of the downslope end of the wet extent; 0
/// where no cell is wet).
pub fn wet_rest_and_front_speed(s: &Solver, wet_threshold: f64) -> (bool, f64) {
    let g = &s.grid;
    let down = downslope(s);
    let mut at_rest = true;
    let (mut lo, mut hi) = (usize::MAX, 0usize);
    for j in 0..g.ny {
        for i in 0..g.nx {
            let k = g.idx(i, j);
            if s.state.h[k] > wet_threshold {
                let (u, v) = s.state.velocity(k);
                if u != 0.0 || v != 0.0 {
                    at_rest = false;
                }
                lo = lo.min(i);
                hi = hi.max(i);
            }
        }
    }
    if lo > hi {
        return (at_rest, 0.0);
    }
    let n = FRONT_CELLS;
    let front_column = |i: usize| (down >= 0.0 && i + n > hi) || (down <= 0.0 && i < lo + n);
    // Only the columns within n of the wet extent's ends can be front columns.
    let columns: Vec<usize> = (lo..=hi)
        .filter(|&i| i < lo + n || i + n > hi)
        .filter(|&i| front_column(i))
        .collect();
    let mut front = 0.0f64;
    for j in 0..g.ny {
        for &i in &columns {
            let k = g.idx(i, j);
            if s.state.h[k] > wet_threshold {
                front = front.max(s.speed(k));
            }
        }
    }
    (at_rest, front)
}

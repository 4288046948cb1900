//! The measured rates of the running simulation ([`Rates`], a resource of plain data):
//! solver steps and simulated seconds per real second, over windows of a second of wall
//! time. The panel and the `--stats` lines show them; the simulation's plugin adds what it
//! did after each fixed tick (`sim::measure_rates`).

use std::time::Instant;

use bevy::prelude::*;

/// The rates of the last whole second (0 before the first).
#[derive(Resource, Clone, Debug)]
pub struct Rates {
    /// Solver steps per real second.
    pub steps_per_s: f64,
    /// Simulated time per real time.
    pub real_time_factor: f64,
    /// The window being measured: its start, the steps and simulated seconds in it.
    window: (Instant, u64, f64),
}

impl Default for Rates {
    fn default() -> Self {
        Rates {
            steps_per_s: 0.0,
            real_time_factor: 0.0,
            window: (Instant::now(), 0, 0.0),
        }
    }
}

impl Rates {
    /// Adds `steps` and `simulated` seconds to the window; once it is a second long, its
    /// rates become the ones shown and a new window starts.
    pub fn add(&mut self, (steps, simulated): (u64, f64)) {
        self.window.1 += steps;
        self.window.2 += simulated;
        let elapsed = self.window.0.elapsed().as_secs_f64();
        if elapsed >= 1.0 {
            self.steps_per_s = self.window.1 as f64 / elapsed;
            self.real_time_factor = self.window.2 / elapsed;
            self.window = (Instant::now(), 0, 0.0);
        }
    }
}

//! The peak thickness and peak speed of every cell over a run (`peak_thickness.asc`,
//! `peak_speed.asc`): read from the solver's state, never written into it.

use crate::solver::Solver;

/// Running maxima per cell.
#[derive(Clone, Debug, Default)]
pub struct Peaks {
    pub thickness: Vec<f64>,
    pub speed: Vec<f64>,
}

impl Peaks {
    /// The peaks of the initial state.
    pub fn new(s: &Solver) -> Self {
        let n = s.grid.cells();
        let mut p = Peaks {
            thickness: vec![0.0; n],
            speed: vec![0.0; n],
        };
        p.record(s);
        p
    }

    /// Takes the current state into the maxima (`repose run` does at each kinetic-energy
    /// check, every `STOP_CHECK_EVERY` steps and at output times).
    pub fn record(&mut self, s: &Solver) {
        for k in 0..self.thickness.len() {
            let h = s.state.h[k];
            if h > self.thickness[k] {
                self.thickness[k] = h;
            }
            let v = s.speed(k);
            if v > self.speed[k] {
                self.speed[k] = v;
            }
        }
    }
}

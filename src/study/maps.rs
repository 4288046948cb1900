//! Maps across the runs of a 2D sweep (`repose collect`): the fraction of runs in which each
//! cell was reached (peak thickness above the run's wet threshold, an exceedance-probability
//! map) and the envelopes (maxima over the runs) of peak thickness and peak speed.

use crate::output::asc::AscGrid;

/// The three maps.
#[derive(Clone, Debug)]
pub struct Maps {
    pub runs: usize,
    pub reached: AscGrid,
    pub peak_thickness: AscGrid,
    pub peak_speed: AscGrid,
}

/// Accumulates runs on one grid.
#[derive(Clone, Debug, Default)]
pub struct MapBuilder {
    maps: Option<Maps>,
}

impl MapBuilder {
    /// Adds a run's peak grids; an error if its cells differ from the first run's.
    pub fn add(&mut self, thickness: &AscGrid, speed: &AscGrid, wet: f64) -> Result<(), String> {
        let m = self.maps.get_or_insert_with(|| {
            let zero = |g: &AscGrid| AscGrid {
                values: vec![0.0; g.values.len()],
                ..g.clone()
            };
            Maps {
                runs: 0,
                reached: zero(thickness),
                peak_thickness: zero(thickness),
                peak_speed: zero(thickness),
            }
        });
        if !m.reached.same_cells(thickness) || !m.reached.same_cells(speed) {
            return Err(format!(
                "its grid ({} × {} cells from ({}, {})) differs from the first run's ({} × {} from ({}, {}))",
                thickness.nx,
                thickness.ny,
                thickness.x0,
                thickness.y0,
                m.reached.nx,
                m.reached.ny,
                m.reached.x0,
                m.reached.y0
            ));
        }
        m.runs += 1;
        for k in 0..thickness.values.len() {
            let (h, v) = (thickness.values[k], speed.values[k]);
            if h > wet {
                m.reached.values[k] += 1.0;
            }
            m.peak_thickness.values[k] = m.peak_thickness.values[k].max(h);
            m.peak_speed.values[k] = m.peak_speed.values[k].max(v);
        }
        Ok(())
    }

    /// The maps, with `reached` as a fraction of the runs; `None` without runs.
    pub fn finish(self) -> Option<Maps> {
        let mut m = self.maps?;
        let n = m.runs as f64;
        m.reached.values.iter_mut().for_each(|v| *v /= n);
        Some(m)
    }
}

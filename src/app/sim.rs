//! The running simulations and their stepping in Bevy's fixed-step schedule.
//!
//! [`Simulation`] holds one run, or two in compare mode (the same scene with different
//! corrections or friction, stepped in lockstep to the same times). A fixed-step system
//! advances simulated time by `speed × Δt_fixed` per tick, decoupled from the frame rate,
//! within a wall-clock budget per tick so that the UI stays responsive on heavy scenes
//! (the 2D solver spreads rows over rayon's threads); what the budget does not allow shows
//! as a real-time factor below the requested speed. Changing the correction, the friction
//! or the CFL number takes effect on the next step; the resolution applies on reset.

use std::time::{Duration, Instant};

use bevy::prelude::*;

use crate::physics::correction::Correction;
use crate::scene::{Friction, LoadedScene, SceneError, overrides};
use crate::solver::Solver;
use crate::solver::diagnostics::Diagnostics;

/// One simulation of a scene.
pub struct Run {
    pub label: String,
    pub loaded: LoadedScene,
    pub solver: Solver,
    /// Time series of the diagnostics, one sample per tick.
    pub history: Vec<Diagnostics>,
}

impl Run {
    fn new(loaded: LoadedScene, label: String) -> Result<Run, SceneError> {
        let solver = loaded.build()?;
        let d = Diagnostics::of(&solver, loaded.scene.wet_threshold);
        Ok(Run {
            label,
            loaded,
            solver,
            history: vec![d],
        })
    }
}

/// The simulations, the playback state and the measured rates.
#[derive(Resource)]
pub struct Simulation {
    pub runs: Vec<Run>,
    pub playing: bool,
    /// Simulated seconds per real second.
    pub speed: f64,
    /// Wall-clock budget for stepping in one fixed tick.
    pub budget: Duration,
    /// Incremented whenever a state changes (meshes and plots follow it).
    pub version: u64,
    /// Incremented whenever the runs are replaced (load, reset): the topography is redrawn.
    pub generation: u64,
    /// Solver steps per real second over the last second.
    pub steps_per_s: f64,
    /// Simulated time per real time over the last second.
    pub real_time_factor: f64,
    /// The last error (a scene that failed to load, a run that failed).
    pub error: Option<String>,
    window: (Instant, u64, f64),
}

impl Default for Simulation {
    fn default() -> Self {
        Simulation {
            runs: Vec::new(),
            playing: false,
            speed: 1.0,
            budget: Duration::from_millis(12),
            version: 0,
            generation: 0,
            steps_per_s: 0.0,
            real_time_factor: 0.0,
            error: None,
            window: (Instant::now(), 0, 0.0),
        }
    }
}

impl Simulation {
    /// A simulation of `loaded`; with `compare`, a second run with those overrides.
    pub fn new(loaded: LoadedScene, compare: Option<&[String]>) -> Result<Simulation, SceneError> {
        let mut sim = Simulation::default();
        sim.load(loaded, compare)?;
        Ok(sim)
    }

    /// Replaces the runs by `loaded` (and a compare run); on error nothing changes.
    pub fn load(
        &mut self,
        loaded: LoadedScene,
        compare: Option<&[String]>,
    ) -> Result<(), SceneError> {
        let label = loaded.scene.correction.label().to_string();
        let mut runs = vec![Run::new(loaded.clone(), label)?];
        if let Some(set) = compare {
            let mut other = loaded;
            for s in set {
                overrides::apply(&mut other.scene, s).map_err(|m| SceneError {
                    file: other.file.clone(),
                    line: 0,
                    column: 0,
                    message: m,
                })?;
            }
            let label = format!("{} ({})", other.scene.correction.label(), set.join(", "));
            runs.push(Run::new(other, label)?);
        }
        self.runs = runs;
        self.version += 1;
        self.generation += 1;
        self.error = None;
        Ok(())
    }

    /// Simulated time (of the first run).
    pub fn time(&self) -> f64 {
        self.runs.first().map_or(0.0, |r| r.solver.time())
    }

    /// Time step of the last step of the first run.
    pub fn last_dt(&self) -> f64 {
        self.runs.first().map_or(0.0, |r| r.solver.last_dt)
    }

    /// Advances every run to `target` in lockstep, within `deadline`. Returns whether it
    /// got there.
    fn advance_runs(&mut self, target: f64, deadline: Instant) -> bool {
        let mut steps = 0;
        loop {
            let Some(first) = self.runs.first_mut() else {
                return true;
            };
            if first.solver.time() >= target {
                break;
            }
            let left = target - first.solver.time();
            if let Err(e) = first.solver.step(left) {
                self.fail(e.to_string());
                return true;
            }
            steps += 1;
            let t = first.solver.time();
            for r in self.runs.iter_mut().skip(1) {
                if let Err(e) = r.solver.advance_to(t) {
                    self.error = Some(format!("{}: {e}", r.label));
                    self.playing = false;
                    return true;
                }
            }
            if Instant::now() >= deadline {
                break;
            }
        }
        self.window.1 += steps;
        self.record();
        self.runs.first().is_none_or(|r| r.solver.time() >= target)
    }

    fn fail(&mut self, msg: String) {
        self.error = Some(msg);
        self.playing = false;
    }

    fn record(&mut self) {
        for r in &mut self.runs {
            if r.history.last().is_some_and(|d| d.t == r.solver.time()) {
                continue;
            }
            r.history
                .push(Diagnostics::of(&r.solver, r.loaded.scene.wet_threshold));
        }
        self.version += 1;
    }

    /// One fixed tick of `real_dt` seconds: advances by `speed × real_dt` when playing.
    pub fn tick(&mut self, real_dt: f64) {
        if self.playing && !self.runs.is_empty() {
            let t0 = self.time();
            let end = self.runs[0].loaded.scene.t_end;
            let target =
                (t0 + self.speed * real_dt).min(if end > t0 { end } else { f64::INFINITY });
            self.advance_runs(target, Instant::now() + self.budget);
            self.window.2 += self.time() - t0;
            if end > t0 && self.time() >= end {
                self.playing = false;
            }
        }
        let elapsed = self.window.0.elapsed().as_secs_f64();
        if elapsed >= 1.0 {
            self.steps_per_s = self.window.1 as f64 / elapsed;
            self.real_time_factor = self.window.2 / elapsed;
            self.window = (Instant::now(), 0, 0.0);
        }
    }

    /// Runs every run to time `t` (no budget): for headless captures.
    pub fn run_to(&mut self, t: f64) -> Result<(), String> {
        let far = Instant::now() + Duration::from_secs(365 * 24 * 3600);
        self.advance_runs(t, far);
        match &self.error {
            Some(e) => Err(e.clone()),
            None => Ok(()),
        }
    }

    /// Takes exactly one solver step (paused or not).
    pub fn single_step(&mut self) {
        let Some(first) = self.runs.first_mut() else {
            return;
        };
        if let Err(e) = first.solver.step(f64::INFINITY) {
            self.fail(e.to_string());
            return;
        }
        let t = first.solver.time();
        for r in self.runs.iter_mut().skip(1) {
            if let Err(e) = r.solver.advance_to(t) {
                self.fail(e.to_string());
                return;
            }
        }
        self.record();
    }

    /// Back to the initial state of the scene (rebuilt, so that resolution changes apply).
    pub fn reset(&mut self) {
        let mut runs = Vec::new();
        for r in &self.runs {
            match Run::new(r.loaded.clone(), r.label.clone()) {
                Ok(n) => runs.push(n),
                Err(e) => {
                    self.fail(e.to_string());
                    return;
                }
            }
        }
        self.runs = runs;
        self.version += 1;
        self.generation += 1;
    }

    /// Sets the correction of run `k`, effective on its next step.
    pub fn set_correction(&mut self, k: usize, c: Correction) {
        if let Some(r) = self.runs.get_mut(k) {
            r.solver.physics.correction = c;
            r.loaded.scene.correction = c;
        }
    }

    /// Sets the friction law of run `k`, effective on its next step.
    pub fn set_friction(&mut self, k: usize, f: Friction) {
        if let Some(r) = self.runs.get_mut(k) {
            r.solver.physics.friction = f.law();
            r.loaded.scene.friction = f;
        }
    }

    /// Sets the CFL number of every run, effective on the next step.
    pub fn set_cfl(&mut self, cfl: f64) {
        for r in &mut self.runs {
            r.solver.numerics.cfl = cfl;
            r.loaded.scene.cfl = cfl;
        }
    }

    /// Applies a `--set` override to every run's scene, effective on reset.
    pub fn set_on_reset(&mut self, assignment: &str) -> Result<(), String> {
        for r in &mut self.runs {
            overrides::apply(&mut r.loaded.scene, assignment)?;
            r.loaded.validate().map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

/// Steps the simulation in `FixedUpdate`.
pub struct SimulationPlugin;

impl Plugin for SimulationPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<Simulation>()
            .add_systems(FixedUpdate, step_simulation);
    }
}

fn step_simulation(time: Res<Time<Fixed>>, mut sim: ResMut<Simulation>) {
    sim.tick(time.delta_secs_f64());
}

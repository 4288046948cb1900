//! The running simulations and their stepping in Bevy's fixed-step schedule.
//!
//! [`Simulation`] holds one run, or two in compare mode (the same scene with different
//! corrections or friction, stepped in lockstep to the same times). A fixed-step system asks
//! for `speed × Δt_fixed` of simulated time per tick, decoupled from the frame rate. In the
//! GUI (`background`) the steps run on a background thread, on a copy of the runs, in
//! batches of what was asked since the last one (at most a second of wall time; the 2D solver spreads rows over rayon's threads),
//! and the runs on screen are replaced by the stepped ones when a batch is done: the UI never
//! waits for the solver and shows the latest state. What the machine cannot keep up with
//! shows as a real-time factor below the requested speed. Without `background` (tests,
//! captures) the steps run inline within a 12 ms budget per tick. Changing the correction,
//! the friction or the CFL number takes effect on the next step (after the batch in flight);
//! the resolution applies on reset.

use std::sync::mpsc;
use std::time::{Duration, Instant};

use bevy::prelude::*;

use crate::physics::correction::Correction;
use crate::scene::{Friction, LoadedScene, SceneError, overrides};
use crate::solver::Solver;
use crate::solver::diagnostics::Diagnostics;

/// One simulation of a scene.
#[derive(Clone)]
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
    /// Step on a background thread while playing (the GUI); otherwise inline (tests).
    pub background: bool,
    /// A batch of steps out on the background thread.
    job: Option<Job>,
    /// Simulated time requested while a job was out.
    owed: f64,
    window: (Instant, u64, f64),
}

/// A batch of steps running on a background thread on a copy of the runs; the runs on
/// screen stay as they are until it comes back.
struct Job {
    /// In a mutex only to make the resource `Sync`: one thread ever reads it.
    rx: std::sync::Mutex<mpsc::Receiver<Done>>,
    t0: f64,
}

struct Done {
    runs: Vec<Run>,
    steps: u64,
    error: Option<String>,
}

/// Steps `runs` in lockstep towards `target` until `deadline`: (steps, error).
fn advance(runs: &mut [Run], target: f64, deadline: Instant) -> (u64, Option<String>) {
    let mut steps = 0;
    let Some((first, rest)) = runs.split_first_mut() else {
        return (0, None);
    };
    while first.solver.time() < target {
        let left = target - first.solver.time();
        if let Err(e) = first.solver.step(left) {
            return (steps, Some(e.to_string()));
        }
        steps += 1;
        let t = first.solver.time();
        for r in rest.iter_mut() {
            if let Err(e) = r.solver.advance_to(t) {
                return (steps, Some(format!("{}: {e}", r.label)));
            }
        }
        if Instant::now() >= deadline {
            break;
        }
    }
    (steps, None)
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
            background: false,
            job: None,
            owed: 0.0,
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
        self.settle();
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

    /// Advances every run to `target` in lockstep, within `deadline`, on this thread.
    fn advance_runs(&mut self, target: f64, deadline: Instant) {
        let (steps, error) = advance(&mut self.runs, target, deadline);
        self.window.1 += steps;
        if let Some(e) = error {
            self.fail(e);
        }
        self.record();
    }

    /// Waits for the background batch, if one is out, and takes its result.
    pub fn settle(&mut self) {
        if let Some(job) = self.job.take() {
            let received = job
                .rx
                .into_inner()
                .map_err(|_| ())
                .and_then(|rx| rx.recv().map_err(|_| ()));
            match received {
                Ok(done) => self.integrate(done, job.t0),
                Err(_) => self.fail("the stepping thread stopped".into()),
            }
        }
    }

    fn integrate(&mut self, done: Done, t0: f64) {
        self.runs = done.runs;
        self.window.1 += done.steps;
        self.window.2 += self.time() - t0;
        if let Some(e) = done.error {
            self.fail(e);
        }
        self.record();
        if let Some(r) = self.runs.first()
            && r.loaded.scene.t_end > t0
            && self.time() >= r.loaded.scene.t_end
        {
            self.playing = false;
        }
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
    /// In background mode a batch of steps runs on another thread on a copy of the runs,
    /// and the runs on screen are replaced when it is done; the time asked for meanwhile is
    /// carried over to the next batch.
    pub fn tick(&mut self, real_dt: f64) {
        if let Some(job) = &self.job {
            let received = match job.rx.lock() {
                Ok(rx) => rx.try_recv(),
                Err(_) => Err(mpsc::TryRecvError::Disconnected),
            };
            match received {
                Ok(done) => {
                    let t0 = job.t0;
                    self.job = None;
                    self.integrate(done, t0);
                }
                Err(mpsc::TryRecvError::Empty) => {}
                Err(mpsc::TryRecvError::Disconnected) => {
                    self.job = None;
                    self.fail("the stepping thread stopped".into());
                }
            }
        }
        if self.playing && !self.runs.is_empty() {
            let t0 = self.time();
            let end = self.runs[0].loaded.scene.t_end;
            let end = if end > t0 { end } else { f64::INFINITY };
            if !self.background {
                self.advance_runs(
                    (t0 + self.speed * real_dt).min(end),
                    Instant::now() + self.budget,
                );
                self.window.2 += self.time() - t0;
                if self.time() >= end {
                    self.playing = false;
                }
            } else {
                // At most a second of wall time is carried over.
                self.owed = (self.owed + self.speed * real_dt).min(self.speed);
                if self.job.is_none() {
                    let target = (t0 + self.owed).min(end);
                    self.owed = 0.0;
                    let mut runs = self.runs.clone();
                    let budget = Duration::from_secs(1);
                    let (tx, rx) = mpsc::channel();
                    std::thread::spawn(move || {
                        let (steps, error) = advance(&mut runs, target, Instant::now() + budget);
                        let _ = tx.send(Done { runs, steps, error });
                    });
                    self.job = Some(Job {
                        rx: std::sync::Mutex::new(rx),
                        t0,
                    });
                }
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
        self.settle();
        let far = Instant::now() + Duration::from_secs(365 * 24 * 3600);
        self.advance_runs(t, far);
        match &self.error {
            Some(e) => Err(e.clone()),
            None => Ok(()),
        }
    }

    /// Takes exactly one solver step (paused or not).
    pub fn single_step(&mut self) {
        self.settle();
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
        self.settle();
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
        self.settle();
        if let Some(r) = self.runs.get_mut(k) {
            r.solver.physics.correction = c;
            r.loaded.scene.correction = c;
        }
    }

    /// Sets the friction law of run `k`, effective on its next step.
    pub fn set_friction(&mut self, k: usize, f: Friction) {
        self.settle();
        if let Some(r) = self.runs.get_mut(k) {
            r.solver.physics.friction = f.law();
            r.loaded.scene.friction = f;
        }
    }

    /// Switches 𝓗 in the friction's bed pressure of run `k` (general model), effective on its
    /// next step.
    pub fn set_curvature(&mut self, k: usize, on: bool) {
        self.settle();
        if let Some(r) = self.runs.get_mut(k) {
            r.solver.physics.curvature = on;
            if let crate::scene::Model::Topography { curvature } = &mut r.loaded.scene.model {
                *curvature = on;
            }
        }
    }

    /// Sets the CFL number of every run, effective on the next step.
    pub fn set_cfl(&mut self, cfl: f64) {
        self.settle();
        for r in &mut self.runs {
            r.solver.numerics.cfl = cfl;
            r.loaded.scene.cfl = cfl;
        }
    }

    /// Applies a `--set` override to every run's scene, effective on reset.
    pub fn set_on_reset(&mut self, assignment: &str) -> Result<(), String> {
        self.settle();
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
            .add_systems(Startup, catch_up_slow_frames)
            .add_systems(FixedUpdate, step_simulation);
    }
}

/// Bevy advances virtual time by at most 250 ms per frame, so with slower frames (software
/// rendering takes ~0.7 s for a 480 × 320 surface) the fixed schedule, and with it the
/// simulation, fell behind real time by construction (real-time factor ≤ 0.36). Frames up
/// to 2 s are caught up in full; the stepping itself stays bounded by its own budget.
fn catch_up_slow_frames(mut time: ResMut<Time<Virtual>>) {
    time.set_max_delta(Duration::from_secs(2));
}

fn step_simulation(time: Res<Time<Fixed>>, mut sim: ResMut<Simulation>) {
    sim.tick(time.delta_secs_f64());
}

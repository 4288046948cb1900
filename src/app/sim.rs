//! The running simulations and their stepping in Bevy's fixed-step schedule.
//!
//! [`Simulation`] holds one run, or two in compare mode (the same scene with different
//! corrections or friction, stepped in lockstep to the same times). A fixed-step system asks
//! for `speed × Δt_fixed` of simulated time per tick, decoupled from the frame rate.
//!
//! In the GUI (`background`) a stepping thread owns a copy of the runs while playing and
//! steps them without pause, following the wall clock (`speed` simulated seconds per real
//! second, never ahead of it, and at most a second of debt carried when the machine cannot
//! keep up; the 2D solver spreads rows over rayon's threads). Each tick asks it for a
//! snapshot, which it sends after its next step; the runs on screen are replaced by it. The
//! UI never waits for the solver, and the solver never waits for a frame: with software
//! rendering a frame takes a large part of a second, and stepping only between frames left
//! the cores idle. What the machine cannot keep up with shows as a real-time factor below
//! the requested speed. Changing the correction, the friction or the CFL number stops the
//! thread, takes its runs back, applies the change and lets the next tick start it again;
//! the resolution applies on reset.
//!
//! Each run's scene ([`Run::loaded`]) owns the parameters that the panels change: a change
//! edits the scene, and the solver takes the live ones from it through the scene's
//! `physics()` and `numerics()`, the functions that built it. Without `background` (tests, captures) the steps run
//! inline within a 12 ms budget per tick.
//!
//! What changed reaches the view through Bevy's change detection: the simulation notes it
//! where it happens (a step or a snapshot: the state; a load, a reset or an edit of the
//! bed: the runs), and [`announce_changes`] marks [`Shown`] and [`ShownRuns`] changed once a
//! frame, before the systems that draw ([`Announce`]).
//!
//! The stepping thread steps each run with the solver chosen ([`Simulation::solver`],
//! `crate::engine`): the CPU one, or the GPU one, which it sets up from the runs it is handed
//! each time it starts (so every edit, which stops it, reaches the GPU) and whose state the
//! runs' solvers take once a frame, for the snapshot (the meshes are drawn from them as
//! before), and when it stops. Where the
//! GPU cannot run a run (no adapter, the general model) the run steps on the CPU and
//! [`Simulation::solver_note`] says why; [`Simulation::running_on`] says what stepped each
//! run. Inline stepping (tests, captures) and single steps are the CPU's.

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

use bevy::prelude::*;

use super::rates::Rates;
use super::sandbox::{Before, Sandbox, Tool};
use crate::engine::{Engine, SolverKind};
use crate::scene::{LoadedScene, Scene, SceneError, overrides};
use crate::solver::diagnostics::Diagnostics;
use crate::solver::{Solver, Source};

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
    /// The solver is built from the scene; the scene stays the owner of its parameters.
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

    /// Takes the solver's parameters from the scene, through the scene's own `physics()` and
    /// `numerics()`: all of them but those that wait for a reset, which rebuilds the solver
    /// from the scene (gravity and the order; the reference plane, which the sandbox's tilt
    /// turns without changing the scene; the model and the cells are not parameters of a
    /// built solver). A new parameter of `Physics` or `Numerics` is therefore live without a
    /// change here.
    fn take_live_parameters(&mut self) {
        let (mut physics, mut numerics) = (self.loaded.physics(), self.loaded.numerics());
        let (now_p, now_n) = (&self.solver.physics, &self.solver.numerics);
        physics.g = now_p.g;
        physics.plane = now_p.plane;
        numerics.order = now_n.order;
        self.solver.physics = physics;
        self.solver.numerics = numerics;
    }
}

/// Whether the runs play, and how fast: what the play controls set (the panel's buttons,
/// Space, S and R, `repose gui --play`, a pour, the Record button). The simulation stops it
/// when a run reaches the scene's end time or fails ([`Simulation::tick`]).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Playback {
    pub playing: bool,
    /// Simulated seconds per real second.
    pub speed: f64,
}

impl Default for Playback {
    fn default() -> Self {
        Playback {
            playing: false,
            speed: 1.0,
        }
    }
}

/// The runs on screen, their stepping (inline or on the stepping thread) and what edits
/// them: the sandbox's strokes and pours, the live parameters, loads and resets.
#[derive(Resource)]
pub struct Simulation {
    pub runs: Vec<Run>,
    /// Wall-clock budget for stepping in one fixed tick (inline mode).
    pub budget: Duration,
    /// A run reached the end time or failed since the last tick: the tick stops the
    /// [`Playback`].
    halt: bool,
    /// Solver steps taken and simulated seconds advanced since [`Self::take_progress`]
    /// last took them (for `super::rates`).
    progress: (u64, f64),
    /// The last error (a scene that failed to load, a run that failed).
    pub error: Option<String>,
    /// Step on a background thread while playing (the GUI); otherwise inline (tests).
    pub background: bool,
    /// The teaching sandbox's tools and the undo of the last stroke (`super::sandbox`).
    pub sandbox: Sandbox,
    /// The solver the stepping thread uses (the window's default: the GPU where a real
    /// one is present).
    pub solver: SolverKind,
    /// What stepped each run last (`Engine::describe`: `cpu`, or `gpu: ` and the adapter).
    pub running_on: Vec<String>,
    /// Why a run asked to step on the GPU steps on the CPU, if one does.
    pub solver_note: Option<String>,
    /// What changed since [`announce_changes`] last told the view (`Shown`, `ShownRuns`).
    changed: Changed,
    /// The stepping thread, while playing in background mode.
    worker: Option<Worker>,
}

/// The stepping thread of the GUI, which owns a copy of the runs while it plays.
struct Worker {
    shared: Arc<Shared>,
    /// In a mutex only to make the resource `Sync`: one thread ever reads it.
    snapshots: Mutex<mpsc::Receiver<Snapshot>>,
    handle: Option<std::thread::JoinHandle<Snapshot>>,
    /// Simulated time of the runs on screen when the last snapshot was taken in.
    t_shown: f64,
}

/// What the main thread and the stepping thread share.
struct Shared {
    stop: AtomicBool,
    /// A snapshot is wanted after the next step.
    want: AtomicBool,
    /// `speed`, as the bits of an f64.
    speed: AtomicU64,
}

/// A copy of the runs from the stepping thread, with the steps taken since the last one.
struct Snapshot {
    runs: Vec<Run>,
    steps: u64,
    error: Option<String>,
    /// What steps each run (`Engine::describe`), and why the GPU does not, where it does not.
    engines: Vec<String>,
    notes: Vec<String>,
}

impl Worker {
    /// Starts stepping `runs` (a copy of those on screen) towards `end`.
    fn start(runs: Vec<Run>, speed: f64, end: f64, solver: SolverKind) -> Worker {
        let shared = Arc::new(Shared {
            stop: AtomicBool::new(false),
            want: AtomicBool::new(false),
            speed: AtomicU64::new(speed.to_bits()),
        });
        let (tx, rx) = mpsc::channel();
        let t_shown = runs.first().map_or(0.0, |r| r.solver.time());
        let theirs = Arc::clone(&shared);
        let handle = std::thread::Builder::new()
            .name("repose-stepping".into())
            .spawn(move || play(runs, end, solver, &theirs, &tx))
            .ok();
        Worker {
            shared,
            snapshots: Mutex::new(rx),
            handle,
            t_shown,
        }
    }

    /// Stops the thread and takes its runs back.
    fn finish(mut self) -> Option<Snapshot> {
        self.shared.stop.store(true, Ordering::Relaxed);
        self.handle.take().and_then(|h| h.join().ok())
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
    }
}

/// How far ahead of the wall clock a step may end, in real seconds.
const LOOKAHEAD: f64 = 0.05;

/// The stepping thread: steps `runs` in lockstep, following the wall clock at the shared
/// speed, until `end`, an error, or a stop; sends a snapshot whenever one is wanted.
fn play(
    mut runs: Vec<Run>,
    end: f64,
    solver: SolverKind,
    shared: &Shared,
    tx: &mpsc::Sender<Snapshot>,
) -> Snapshot {
    let time = |runs: &[Run]| runs.first().map_or(0.0, |r| r.solver.time());
    // The solver of each run, set up from the runs as handed over.
    let mut notes = Vec::new();
    let mut engines: Vec<Engine> = runs
        .iter()
        .map(|r| {
            Engine::choose(solver, &r.solver, &mut |m| {
                notes.push(format!("{}: {m}", r.label))
            })
        })
        .collect();
    let described: Vec<String> = engines.iter().map(Engine::describe).collect();
    let mut speed = f64::from_bits(shared.speed.load(Ordering::Relaxed));
    // The clock: simulated time `base.1` at wall time `base.0`.
    let mut base = (Instant::now(), time(&runs));
    let mut steps = 0;
    let mut error = None;
    while !shared.stop.load(Ordering::Relaxed) && time(&runs) < end {
        let s = f64::from_bits(shared.speed.load(Ordering::Relaxed));
        if s != speed {
            speed = s;
            base = (Instant::now(), time(&runs));
        }
        let t = time(&runs);
        let mut target = base.1 + speed * base.0.elapsed().as_secs_f64();
        if target - t > speed {
            // More than a second behind: the debt beyond a second is dropped.
            base = (Instant::now() - Duration::from_secs(1), t);
            target = t + speed;
        }
        if t >= target {
            // Ahead of the wall clock: wait for it (in short sleeps, to stay stoppable).
            let wait = ((t - target) / speed.max(1e-9)).min(0.005);
            std::thread::sleep(Duration::from_secs_f64(wait));
        } else {
            // A step is clipped at a little ahead of the clock, not at the clock itself
            // (that would shorten every step), and not only at the end time (a dry or
            // resting state has no CFL bound, and would jump there).
            let (n, e) = advance(
                &mut runs,
                &mut engines,
                end.min(target + speed * LOOKAHEAD),
                Instant::now(),
            );
            steps += n;
            if e.is_some() {
                error = e;
                break;
            }
        }
        if shared.want.swap(false, Ordering::Relaxed) {
            // The GPU's state is read back here, once a frame, not after every step.
            if let Some(e) = sync(&mut runs, &mut engines) {
                error = Some(e);
                break;
            }
            let snap = Snapshot {
                runs: runs.clone(),
                steps,
                error: None,
                engines: described.clone(),
                notes: notes.clone(),
            };
            steps = 0;
            if tx.send(snap).is_err() {
                break;
            }
        }
    }
    if let Some(e) = sync(&mut runs, &mut engines) {
        error = error.or(Some(e));
    }
    Snapshot {
        runs,
        steps,
        error,
        engines: described,
        notes,
    }
}

/// Brings each run's solver up to date with its engine (`Engine::sync`); the first error.
fn sync(runs: &mut [Run], engines: &mut [Engine]) -> Option<String> {
    runs.iter_mut().zip(engines.iter_mut()).find_map(|(r, e)| {
        e.sync(&mut r.solver)
            .err()
            .map(|e| format!("{}: {e}", r.label))
    })
}

/// Steps `runs` in lockstep towards `target` until `deadline`, each with its engine
/// (`engines[k]` steps `runs[k]`): (steps, error).
fn advance(
    runs: &mut [Run],
    engines: &mut [Engine],
    target: f64,
    deadline: Instant,
) -> (u64, Option<String>) {
    let mut steps = 0;
    let (Some((first, rest)), Some((e0, es))) = (runs.split_first_mut(), engines.split_first_mut())
    else {
        return (0, None);
    };
    while first.solver.time() < target {
        let left = target - first.solver.time();
        if let Err(e) = e0.step(&mut first.solver, left) {
            return (steps, Some(e.to_string()));
        }
        steps += 1;
        let t = first.solver.time();
        for (r, e) in rest.iter_mut().zip(es.iter_mut()) {
            if let Err(e) = e.advance_to(&mut r.solver, t) {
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
            budget: Duration::from_millis(12),
            halt: false,
            progress: (0, 0.0),
            changed: Changed::default(),
            error: None,
            background: false,
            sandbox: Sandbox::default(),
            solver: SolverKind::Cpu,
            running_on: Vec::new(),
            solver_note: None,
            worker: None,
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
        let tool = self.sandbox.tool;
        self.sandbox = Sandbox {
            tool,
            ..Sandbox::for_solver(&runs[0].solver)
        };
        self.runs = runs;
        self.changed.replaced();
        self.error = None;
        Ok(())
    }

    /// Loads the scene file `path` (and a compare run with the `compare` overrides); on error
    /// the current runs stay and the error shows.
    pub fn open(&mut self, path: &Path, compare: Option<&[String]>) {
        match LoadedScene::load(path) {
            Ok(loaded) => {
                if let Err(e) = self.load(loaded, compare) {
                    self.error = Some(e.to_string());
                }
            }
            Err(e) => self.error = Some(e.to_string()),
        }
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
        let mut cpu: Vec<Engine> = self.runs.iter().map(|_| Engine::Cpu).collect();
        self.running_on = cpu.iter().map(Engine::describe).collect();
        let (steps, error) = advance(&mut self.runs, &mut cpu, target, deadline);
        self.progress.0 += steps;
        if let Some(e) = error {
            self.fail(e);
        }
        self.record();
    }

    /// Stops the stepping thread, if one runs, and takes its runs back.
    pub fn settle(&mut self) {
        if let Some(w) = self.worker.take() {
            let t_shown = w.t_shown;
            match w.finish() {
                Some(last) => self.integrate(last, t_shown),
                None => self.fail("the stepping thread stopped".into()),
            }
        }
    }

    /// Shows a snapshot of the stepping thread's runs (`t_shown`: the time shown until now).
    fn integrate(&mut self, snap: Snapshot, t_shown: f64) {
        self.runs = snap.runs;
        self.running_on = snap.engines;
        self.solver_note = (!snap.notes.is_empty()).then(|| snap.notes.join("; "));
        self.progress.0 += snap.steps;
        self.progress.1 += self.time() - t_shown;
        if let Some(e) = snap.error {
            self.fail(e);
        }
        self.record();
        if let Some(r) = self.runs.first()
            && r.loaded.scene.t_end > t_shown
            && self.time() >= r.loaded.scene.t_end
        {
            self.halt = true;
        }
    }

    fn fail(&mut self, msg: String) {
        self.error = Some(msg);
        self.halt = true;
    }

    /// The solver steps taken and the simulated seconds advanced since the last call.
    pub fn take_progress(&mut self) -> (u64, f64) {
        std::mem::take(&mut self.progress)
    }

    fn record(&mut self) {
        for r in &mut self.runs {
            if r.history.last().is_some_and(|d| d.t == r.solver.time()) {
                continue;
            }
            r.history
                .push(Diagnostics::of(&r.solver, r.loaded.scene.wet_threshold));
        }
        self.changed.state = true;
    }

    /// One fixed tick of `real_dt` seconds: advances by `speed × real_dt` when `play` plays.
    /// In background mode the tick only starts or stops the stepping thread, shows the
    /// snapshot it sent, if any, and asks for the next one. Stops `play` where a run
    /// reached the end time or failed, in this tick or since the last.
    pub fn tick(&mut self, play: &mut Playback, real_dt: f64) {
        if std::mem::take(&mut self.halt) {
            play.playing = false;
        }
        let end = self.runs.first().map_or(f64::INFINITY, |r| {
            let end = r.loaded.scene.t_end;
            if end > r.solver.time() {
                end
            } else {
                f64::INFINITY
            }
        });
        if self.background {
            self.tick_background(play, end);
        } else if play.playing && !self.runs.is_empty() {
            let t0 = self.time();
            self.advance_runs(
                (t0 + play.speed * real_dt).min(end),
                Instant::now() + self.budget,
            );
            self.progress.1 += self.time() - t0;
            if self.time() >= end {
                self.halt = true;
            }
        }
        if std::mem::take(&mut self.halt) {
            play.playing = false;
        }
    }

    fn tick_background(&mut self, play: &Playback, end: f64) {
        if !play.playing || self.runs.is_empty() {
            self.settle();
            return;
        }
        let Some(w) = &mut self.worker else {
            let runs = self.runs.clone();
            self.worker = Some(Worker::start(runs, play.speed, end, self.solver));
            if let Some(w) = &self.worker {
                w.shared.want.store(true, Ordering::Relaxed);
            }
            return;
        };
        w.shared
            .speed
            .store(play.speed.to_bits(), Ordering::Relaxed);
        let received = match w.snapshots.lock() {
            Ok(rx) => rx.try_recv(),
            Err(_) => Err(mpsc::TryRecvError::Disconnected),
        };
        match received {
            Ok(snap) => {
                let t_shown = w.t_shown;
                self.integrate(snap, t_shown);
                if let Some(w) = &mut self.worker {
                    w.t_shown = self.runs.first().map_or(0.0, |r| r.solver.time());
                    w.shared.want.store(true, Ordering::Relaxed);
                }
            }
            Err(mpsc::TryRecvError::Empty) => {}
            Err(mpsc::TryRecvError::Disconnected) => {
                // The thread ended (end time or error): its last runs come with the join.
                self.settle();
                self.halt = true;
            }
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
        self.changed.replaced();
        self.sandbox.undo = None;
        self.sandbox.pouring = false;
        self.sandbox.points.clear();
        self.sandbox.removed = vec![0.0; self.runs.len()];
    }

    /// Starts pouring at model point `at` (X, Y) in every run, at the sandbox's rate and
    /// radius, from now until [`Self::stop_pour`]; and `play` (time must pass to pour).
    pub fn start_pour(&mut self, play: &mut Playback, at: (f64, f64)) {
        self.settle();
        let t = self.time();
        let (rate, radius) = (self.sandbox.pour_rate, self.sandbox.pour_radius);
        if !(rate > 0.0 && radius > 0.0) {
            return;
        }
        for r in &mut self.runs {
            r.solver.sources.push(Source {
                centre: at,
                radius,
                rate,
                start: t,
                stop: f64::INFINITY,
            });
        }
        self.sandbox.pouring = true;
        play.playing = true;
    }

    /// Stops the live pours (the scene's own sources go on as declared).
    pub fn stop_pour(&mut self) {
        if !self.sandbox.pouring {
            return;
        }
        self.settle();
        let t = self.time();
        for r in &mut self.runs {
            let own = r.loaded.scene.sources.len();
            for s in r.solver.sources.iter_mut().skip(own) {
                if s.stop > t {
                    s.stop = t.max(s.start);
                }
            }
        }
        self.sandbox.pouring = false;
    }

    /// Volume poured so far in run `k` (the scene's sources and the live pours).
    pub fn poured(&self, k: usize) -> f64 {
        self.runs.get(k).map_or(0.0, |r| r.solver.poured())
    }

    /// Begins a brush stroke: keeps every run's bed and material for [`Self::undo`].
    pub fn begin_stroke(&mut self) {
        self.settle();
        let removed = &self.sandbox.removed;
        self.sandbox.undo = Some(
            self.runs
                .iter()
                .enumerate()
                .map(|(k, r)| Before {
                    bed: r.solver.bed().to_vec(),
                    state: r.solver.state.clone(),
                    removed: removed.get(k).copied().unwrap_or(0.0),
                })
                .collect(),
        );
    }

    /// Applies the brush in hand at model point `at` for `dt` seconds of brushing, in every
    /// run: raises or lowers the bed, or removes material.
    pub fn brush(&mut self, at: (f64, f64), dt: f64) {
        self.settle();
        let (tool, radius) = (self.sandbox.tool, self.sandbox.brush_radius);
        let amount = self.sandbox.brush_strength * dt;
        self.sandbox.removed.resize(self.runs.len(), 0.0);
        for (k, r) in self.runs.iter_mut().enumerate() {
            match tool {
                Tool::Raise => {
                    r.solver.sculpt_bed(at, radius, amount);
                }
                Tool::Lower => {
                    r.solver.sculpt_bed(at, radius, -amount);
                }
                Tool::Remove => {
                    self.sandbox.removed[k] += r.solver.remove_material(at, radius, amount);
                }
                _ => {}
            }
        }
        if tool.is_brush() {
            self.record_edit();
        }
    }

    /// Undoes the last stroke: every run's bed and material as they were before it (the
    /// time goes on from now).
    pub fn undo(&mut self) {
        self.settle();
        let Some(snaps) = self.sandbox.undo.take() else {
            return;
        };
        for (k, (r, snap)) in self.runs.iter_mut().zip(snaps).enumerate() {
            let t = r.solver.time();
            let mut state = snap.state;
            state.t = t;
            if let Err(e) = r.solver.set_bed(snap.bed) {
                self.error = Some(e);
            }
            r.solver.set_state(state);
            if let Some(v) = self.sandbox.removed.get_mut(k) {
                *v = snap.removed;
            }
        }
        self.record_edit();
    }

    /// Tilts the reference plane of every run to `theta` degrees (RPθ: the bed and the
    /// material turn with it, `Solver::tilt`); the scene keeps its own θ for a reset.
    pub fn tilt(&mut self, theta: f64) {
        self.settle();
        for r in &mut self.runs {
            if let Err(e) = r.solver.tilt(theta.to_radians()) {
                self.error = Some(e);
                return;
            }
        }
        self.record_edit();
    }

    /// After an edit of the bed or the material: a diagnostics sample, and the bed redrawn.
    fn record_edit(&mut self) {
        for r in &mut self.runs {
            r.history
                .push(Diagnostics::of(&r.solver, r.loaded.scene.wet_threshold));
        }
        self.changed.replaced();
    }

    /// Edits the scene of run `k` (of every run with `None`), the owner of the parameters
    /// that change live, and hands them to the solver, effective on its next step: the one
    /// way the panel changes a live parameter (the correction, the friction law, 𝓗, the
    /// readings, the rest criterion, the CFL number), e.g.
    /// `sim.edit_live(Some(0), |s| s.correction = Correction::NC)`. Parameters that wait for
    /// a reset go through [`Self::set_on_reset`].
    pub fn edit_live(&mut self, k: Option<usize>, mut edit: impl FnMut(&mut Scene)) {
        self.settle();
        for (n, r) in self.runs.iter_mut().enumerate() {
            if k.is_none_or(|k| k == n) {
                edit(&mut r.loaded.scene);
                r.take_live_parameters();
            }
        }
    }

    /// Chooses the solver of the stepping thread (`crate::engine`), from its next start.
    pub fn set_solver(&mut self, solver: SolverKind) {
        self.settle();
        self.solver = solver;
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

/// What changed in the runs since the view was last told ([`announce_changes`]).
#[derive(Clone, Copy, Debug, Default)]
struct Changed {
    /// A state: stepped, or edited by the sandbox.
    state: bool,
    /// The runs were replaced (a load, a reset) or a bed was edited.
    runs: bool,
}

impl Changed {
    fn replaced(&mut self) {
        self.state = true;
        self.runs = true;
    }
}

/// The state of the runs on screen, as Bevy's change detection sees it: changed whenever a
/// run's state changes (a step, a snapshot from the stepping thread, a sandbox edit, a new
/// run). What draws the state (the free surface, the protractor's beads) redraws on
/// `Res<Shown>::is_changed()`, after [`Announce`].
#[derive(Resource, Default)]
pub struct Shown;

/// The runs on screen and their beds: changed when the runs are replaced (a load, a reset)
/// or a bed is edited, so that the mesh entities are made again.
#[derive(Resource, Default)]
pub struct ShownRuns;

/// The system that marks [`Shown`] and [`ShownRuns`] changed: systems that draw the state
/// run after it.
#[derive(SystemSet, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Announce;

/// Steps the simulation in `FixedUpdate`, and tells the view what changed.
pub struct SimulationPlugin;

impl Plugin for SimulationPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<Simulation>()
            .init_resource::<Playback>()
            .init_resource::<Rates>()
            .init_resource::<Shown>()
            .init_resource::<ShownRuns>()
            .add_systems(Startup, catch_up_slow_frames)
            .add_systems(FixedUpdate, (step_simulation, measure_rates).chain())
            .add_systems(Update, announce_changes.in_set(Announce));
    }
}

/// Marks [`Shown`] and [`ShownRuns`] changed when the runs changed since the last frame
/// (in the fixed steps, the panels or the sandbox's tools). The panels borrow the
/// simulation mutably every frame, so its own change flag says nothing; it records what
/// really changed where that happens, and this carries it to Bevy's change detection.
fn announce_changes(
    mut sim: ResMut<Simulation>,
    mut shown: ResMut<Shown>,
    mut runs: ResMut<ShownRuns>,
) {
    let changed = std::mem::take(&mut sim.bypass_change_detection().changed);
    if changed.state {
        shown.set_changed();
    }
    if changed.runs {
        runs.set_changed();
    }
}

/// Bevy advances virtual time by at most 250 ms per frame, so with slower frames (software
/// rendering takes ~0.7 s for a 480 × 320 surface) the fixed schedule, and with it the
/// simulation, fell behind real time by construction (real-time factor ≤ 0.36). Frames up
/// to 2 s are caught up in full; the stepping itself stays bounded by its own budget.
fn catch_up_slow_frames(mut time: ResMut<Time<Virtual>>) {
    time.set_max_delta(Duration::from_secs(2));
}

fn step_simulation(
    time: Res<Time<Fixed>>,
    mut sim: ResMut<Simulation>,
    mut play: ResMut<Playback>,
) {
    sim.tick(&mut play, time.delta_secs_f64());
}

/// After each fixed tick's stepping: what the simulation did, into the rates.
fn measure_rates(mut sim: ResMut<Simulation>, mut rates: ResMut<Rates>) {
    let progress = sim.bypass_change_detection().take_progress();
    rates.add(progress);
}

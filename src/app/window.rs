//! `repose gui`: the app in a window ([`run_gui`], [`GuiOptions`]) — Bevy's default plugins
//! with a window, bevy_egui, [`ReposePlugin`] and, when asked for, the [`StatsPlugin`]; the
//! scene and the options of the command line loaded before the window opens.

use std::path::Path;
use std::process::ExitCode;

use bevy::prelude::*;
use bevy_egui::EguiPlugin;

use super::ReposePlugin;
use super::controls::Controls;
use super::record::Recorder;
use super::sim::{Playback, Simulation};
use super::stats::StatsPlugin;
use crate::engine::{Engine, SolverKind};

/// How `repose gui` starts.
#[derive(Clone, Debug, Default)]
pub struct GuiOptions {
    /// Overrides of a second run (compare mode).
    pub compare: Option<Vec<String>>,
    /// `--set` overrides of the scene (both runs in compare mode).
    pub set: Vec<String>,
    /// Start playing at once.
    pub play: bool,
    /// Print the rates once a second on standard output (CSV).
    pub stats: bool,
    /// Close the window after this many seconds of wall time.
    pub quit_after: Option<f64>,
    /// Record the window into this clip from the start, as the Record button does.
    pub record: Option<std::path::PathBuf>,
    /// The solver (`--solver`); None: the GPU where a real one is present, else the CPU.
    pub solver: Option<SolverKind>,
}

/// Opens the window on `scene` and runs until closed.
pub fn run_gui(scene: &Path, opts: GuiOptions) -> ExitCode {
    let compare = opts.compare;
    let mut sim = Simulation::default();
    sim.background = true;
    sim.solver = opts.solver.unwrap_or_else(|| {
        if Engine::real_gpu_present() {
            SolverKind::Gpu
        } else {
            SolverKind::Cpu
        }
    });
    let controls = Controls {
        compare: compare.is_some(),
        compare_with: compare
            .clone()
            .unwrap_or_else(|| vec!["correction=NC".into()])
            .join(" "),
        scene_path: scene.display().to_string(),
        ..Default::default()
    };
    sim.open(scene, controls.compare_overrides().as_deref());
    if !opts.set.is_empty() && sim.error.is_none() {
        match opts.set.iter().try_for_each(|a| sim.set_on_reset(a)) {
            Ok(()) => sim.reset(),
            Err(e) => sim.error = Some(e),
        }
    }
    // Shown in the panel too; the window opens so that another scene can be chosen.
    if let Some(e) = &sim.error {
        eprintln!("error: {e}");
    }
    // With --record, playing starts with the recording (after the window's first frames).
    let play = Playback {
        playing: opts.play && opts.record.is_none() && sim.error.is_none(),
        ..Playback::default()
    };
    let mut app = App::new();
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window {
            title: "Repose".into(),
            resolution: (1400, 900).into(),
            ..default()
        }),
        ..default()
    }))
    .add_plugins(EguiPlugin::default())
    .insert_resource(ClearColor(Color::srgb(0.93, 0.94, 0.96)))
    .insert_resource(sim)
    .insert_resource(play)
    .insert_resource(controls)
    .add_plugins(ReposePlugin);
    if let Some(path) = opts.record {
        let mut rec = app.world_mut().resource_mut::<Recorder>();
        rec.path = path.display().to_string();
        rec.wanted = true;
        rec.warm_up = super::record::WARM_UP_FRAMES;
        rec.play_on_start = opts.play;
    }

    if opts.stats || opts.quit_after.is_some() {
        app.add_plugins(StatsPlugin {
            print: opts.stats,
            quit_after: opts.quit_after,
        });
    }
    app.run();
    ExitCode::SUCCESS
}

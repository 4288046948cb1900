//! The interactive visualiser: a set of Bevy plugins around the solver (behind the `gui`
//! feature; nothing in `physics`, `solver` or `scene` depends on Bevy). One plugin per file,
//! with the resources and systems it owns:
//!
//! ```text
//! ReposePlugin (here)  SimulationPlugin + ViewPlugin + InteractionPlugin + UiPlugin
//!                      + RecordPlugin
//!   sim.rs             SimulationPlugin   Simulation: the runs, stepped in FixedUpdate;
//!                                         Playback: playing and speed; Rates (rates.rs);
//!                                         Shown, ShownRuns: what changed (Announce)
//!   view.rs            ViewPlugin         camera, lights, mesh entities (ViewSync);
//!                                         Controls, Orbit, Drawn, CaptureTarget
//!   interaction.rs     InteractionPlugin  mouse and keys; carries out PendingRequests
//!   tools.rs           ToolsPlugin        the sandbox's tools under the mouse; its panel
//!   ui.rs              UiPlugin           the egui panels and their camera; FrameTime
//!   record.rs          RecordPlugin       the Record button: the window into a clip
//! stats.rs             StatsPlugin        the --stats lines and --quit-after
//! window.rs            run_gui            repose gui: the window around ReposePlugin
//! capture.rs           capture            repose screenshot and record: Simulation-,
//!                                         View- and UiPlugin rendered into images
//! ```
//!
//! Beside them, plain data and functions: [`controls`] (what the user chose and asked
//! for), [`camera`] (the orbit and the named views), [`meshes`] and [`colormap`] (mesh data
//! and colours, tested on their own), [`sandbox`] (the sandbox's tools, picking and the
//! protractor, held by the simulation), [`rates`] (the measured rates). Files use each
//! other one way only, downwards:
//!
//! ```text
//! window → ReposePlugin (this file), stats      capture → ui, view
//! ui → view, record, tools   interaction → view   tools → view, sim   view → sim   stats, record → sim
//! any of them → controls, camera, meshes, colormap (which use no plugin's file)
//! sim → sandbox, rates (plain data), no other file of the app
//! ```
//!
//! The parameters that the panels change live (correction, friction, 𝓗, CFL) belong to each
//! run's scene: the panels read them there, [`sim::Simulation::edit_live`] writes them
//! there, and the solver takes them from it. What draws the state redraws on Bevy's change
//! detection of `Shown`, `ShownRuns` and `Controls`. The cells, like any `--set`, go to the scene
//! and apply on reset.

pub mod camera;
pub mod capture;
pub mod colormap;
pub mod controls;
pub mod interaction;
pub mod meshes;
pub mod rates;
pub mod record;
pub mod sandbox;
pub mod sim;
pub mod stats;
pub mod tools;
pub mod ui;
pub mod view;
pub mod window;

use bevy::prelude::*;

use interaction::InteractionPlugin;
use record::RecordPlugin;
use sim::SimulationPlugin;
use tools::ToolsPlugin;
use ui::UiPlugin;
use view::ViewPlugin;

/// Everything of the interactive app but the window and the renderer: the stepping, the 3D
/// view, the mouse and keys, the panels (these need bevy_egui's `EguiPlugin`) and the
/// Record button's recordings.
pub struct ReposePlugin;

impl Plugin for ReposePlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins((
            SimulationPlugin,
            ViewPlugin,
            InteractionPlugin,
            ToolsPlugin,
            UiPlugin,
            RecordPlugin,
        ));
    }
}

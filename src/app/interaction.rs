//! Mouse and keyboard ([`InteractionPlugin`]): left drag orbits, right (or middle) drag pans,
//! the wheel zooms; Space plays or pauses, `S` steps, `R` resets, `F` fits the view, `P`
//! takes a screenshot. Input over the egui panels is left to egui. It also carries out the
//! [`PendingRequests`] of the panels and the keys: open a scene, fit the view, screenshot,
//! save the state. Runs before the view draws ([`ViewSync`]).

use std::path::{Path, PathBuf};

use bevy::input::mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll};
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use bevy_egui::input::EguiWantsInput;

use super::camera::Orbit;
use super::controls::{Controls, PendingRequests};
use super::sim::{Announce, Playback, Simulation};
use super::view::{self, ViewSync};
use crate::output::{self, write_atomic};

/// Mouse (orbit, pan, zoom) and keyboard shortcuts, and the requests of the panels.
pub struct InteractionPlugin;

impl Plugin for InteractionPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<PendingRequests>().add_systems(
            Update,
            (keyboard, handle_requests, orbit_input)
                .chain()
                .before(Announce)
                .before(ViewSync),
        );
    }
}

fn keyboard(
    keys: Res<ButtonInput<KeyCode>>,
    egui: Option<Res<EguiWantsInput>>,
    mut sim: ResMut<Simulation>,
    mut play: ResMut<Playback>,
    mut pending: ResMut<PendingRequests>,
) {
    if egui.is_some_and(|e| e.wants_any_keyboard_input()) {
        return;
    }
    if keys.just_pressed(KeyCode::Space) {
        play.playing = !play.playing;
    }
    if keys.just_pressed(KeyCode::KeyS) {
        play.playing = false;
        sim.single_step();
    }
    if keys.just_pressed(KeyCode::KeyR) {
        play.playing = false;
        sim.reset();
    }
    pending.0.fit_view |= keys.just_pressed(KeyCode::KeyF);
    pending.0.screenshot |= keys.just_pressed(KeyCode::KeyP);
}

fn handle_requests(
    mut commands: Commands,
    mut pending: ResMut<PendingRequests>,
    mut sim: ResMut<Simulation>,
    controls: Res<Controls>,
    mut orbit: ResMut<Orbit>,
) {
    let r = std::mem::take(&mut pending.0);
    if r.open_scene {
        let path = controls.scene_path.trim().to_string();
        let current = sim.runs.first().map(|r| r.loaded.file.clone());
        let target = if path.is_empty() {
            current.unwrap_or_default()
        } else {
            path
        };
        sim.open(Path::new(&target), controls.compare_overrides().as_deref());
    }
    if r.fit_view {
        view::fit(&sim, &mut orbit);
    }
    if r.screenshot {
        let path = PathBuf::from("screenshots").join(format!("repose-t{:.4}.png", sim.time()));
        match std::fs::create_dir_all("screenshots") {
            Ok(()) => {
                commands
                    .spawn(Screenshot::primary_window())
                    .observe(save_to_disk(path));
            }
            Err(e) => sim.error = Some(format!("screenshots/: {e}")),
        }
    }
    if r.save_state {
        let dir = PathBuf::from("out").join("gui");
        let result = std::fs::create_dir_all(&dir).and_then(|_| {
            for (k, run) in sim.runs.iter().enumerate() {
                let path = dir.join(format!("state-run{k}-t{:.4}.csv", run.solver.time()));
                write_atomic(&path, |w| output::write_cells(&run.solver, w))?;
            }
            Ok(())
        });
        if let Err(e) = result {
            sim.error = Some(format!("{}: cannot save the state: {e}", dir.display()));
        }
    }
}

/// Orbit, pan and zoom with the mouse, unless egui has the pointer.
fn orbit_input(
    buttons: Res<ButtonInput<MouseButton>>,
    motion: Res<AccumulatedMouseMotion>,
    scroll: Res<AccumulatedMouseScroll>,
    egui: Option<Res<EguiWantsInput>>,
    sim: Res<Simulation>,
    mut orbit: ResMut<Orbit>,
) {
    if egui.is_some_and(|e| e.wants_any_pointer_input()) {
        return;
    }
    let d = motion.delta;
    // With a sandbox tool in hand the left button is the tool's (`super::tools`).
    let tool = sim.sandbox.tool != super::sandbox::Tool::Orbit;
    if buttons.pressed(MouseButton::Left) && !tool {
        orbit.yaw -= d.x * 0.005;
        orbit.pitch = (orbit.pitch + d.y * 0.005).clamp(-1.5, 1.5);
    } else if buttons.pressed(MouseButton::Right) || buttons.pressed(MouseButton::Middle) {
        let t = orbit.transform();
        let scale = orbit.radius * 0.0015;
        let pan = (-t.right() * d.x + t.up() * d.y) * scale;
        orbit.focus += pan;
    }
    if scroll.delta.y != 0.0 {
        orbit.radius = (orbit.radius * (1.0 - 0.1 * scroll.delta.y.clamp(-5.0, 5.0))).max(1e-3);
    }
}

//! The interactive visualiser: a set of Bevy plugins around the solver (behind the `gui`
//! feature; nothing in `physics`, `solver` or `scene` depends on Bevy).
//!
//! - [`sim`]: the simulations, stepped in a fixed-step system ([`sim::SimulationPlugin`]).
//! - [`meshes`], [`colormap`]: mesh data and colours, plain functions tested on their own.
//! - [`render`]: the mesh entities, rebuilt when the state or the view changes.
//! - [`camera`]: orbit, pan, zoom and fit.
//! - [`ui`]: the egui panels as plain `fn …_ui(ui, &mut state)` functions.
//! - [`capture`]: headless rendering to an image and PNG screenshots.
//! - [`stats`]: the `--stats` lines and `--quit-after` ([`stats::StatsPlugin`]).
//! - [`window`]: `repose gui`, the app in a window.
//!
//! Plugins: [`ScenePlugin`] (camera, lights, meshes), [`InteractionPlugin`] (mouse and keys),
//! [`UiPlugin`] (the panels, needs bevy_egui's `EguiPlugin`), and [`ReposePlugin`], all of them
//! with the stepping; [`window::run_gui`] adds the window and the renderer.

pub mod camera;
pub mod capture;
pub mod colormap;
pub mod meshes;
pub mod render;
pub mod sim;
pub mod stats;
pub mod ui;
pub mod window;

use std::path::{Path, PathBuf};

use bevy::camera::visibility::RenderLayers;
use bevy::camera::{CameraOutputMode, Viewport};
use bevy::prelude::*;
use bevy::render::render_resource::BlendState;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use bevy_egui::input::EguiWantsInput;
use bevy_egui::{
    EguiContexts, EguiGlobalSettings, EguiPrimaryContextPass, PrimaryEguiContext, egui,
};

use crate::output::{self, write_atomic};
use camera::{MainCamera, Orbit};
use render::Drawn;
use sim::{Simulation, SimulationPlugin};
use ui::{Controls, Requests};

/// Everything of the interactive app but the window and the renderer.
pub struct ReposePlugin;

impl Plugin for ReposePlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins((SimulationPlugin, ScenePlugin, InteractionPlugin, UiPlugin));
    }
}

/// Camera, lights and the meshes of every run, kept in sync with the simulation.
pub struct ScenePlugin;

impl Plugin for ScenePlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<Controls>()
            .init_resource::<Orbit>()
            .init_resource::<Drawn>()
            .init_resource::<PendingRequests>()
            .add_systems(Startup, setup_scene)
            .add_systems(
                Update,
                (render::sync_meshes, camera::apply_orbit)
                    .chain()
                    .in_set(SceneSync),
            );
    }
}

/// The systems that draw the state: user input runs before them.
#[derive(SystemSet, Clone, Debug, PartialEq, Eq, Hash)]
pub struct SceneSync;

/// Mouse (orbit, pan, zoom) and keyboard shortcuts, and the requests of the panels.
pub struct InteractionPlugin;

impl Plugin for InteractionPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(
            Update,
            (keyboard, handle_requests, camera::orbit_input)
                .chain()
                .before(SceneSync),
        );
    }
}

/// The egui panels.
pub struct UiPlugin;

impl Plugin for UiPlugin {
    fn build(&self, app: &mut App) {
        // The panels get a camera of their own, so that the 3D camera can draw only where
        // no panel covers it (`ui_system` sets its viewport).
        if let Some(mut s) = app.world_mut().get_resource_mut::<EguiGlobalSettings>() {
            s.auto_create_primary_context = false;
        }
        app.init_resource::<FrameTime>()
            .add_systems(Startup, spawn_ui_camera)
            .add_systems(EguiPrimaryContextPass, ui_system);
    }
}

/// The camera of the egui panels: drawn over the 3D view, into the same window or image.
fn spawn_ui_camera(mut commands: Commands, target: Option<Res<capture::CaptureTarget>>) {
    let mut camera = commands.spawn((
        PrimaryEguiContext,
        Camera2d,
        RenderLayers::none(),
        Msaa::Off,
        Camera {
            order: 1,
            output_mode: CameraOutputMode::Write {
                blend_state: Some(BlendState::ALPHA_BLENDING),
                clear_color: ClearColorConfig::None,
            },
            clear_color: ClearColorConfig::Custom(Color::NONE),
            ..default()
        },
    ));
    if let Some(t) = target {
        camera.insert(bevy::camera::RenderTarget::Image(t.image.clone().into()));
    }
}

/// The 3D camera draws only the part of its target that `free` (egui points) leaves, at
/// `ppp` pixels per point: the view is centred where it can be seen, and a software
/// renderer shades a third fewer pixels (Test 5 in a 1400 × 900 window: 0.52 → 0.33 s a frame).
fn fit_viewport(camera: &mut Camera, free: egui::Rect, ppp: f32) {
    let Some(size) = camera.physical_target_size() else {
        return;
    };
    let lo = (UVec2::new(
        (free.min.x * ppp).round().max(0.0) as u32,
        (free.min.y * ppp).round().max(0.0) as u32,
    ))
    .min(size);
    let hi = (UVec2::new(
        (free.max.x * ppp).round().max(0.0) as u32,
        (free.max.y * ppp).round().max(0.0) as u32,
    ))
    .min(size);
    let viewport = (hi.x > lo.x + 16 && hi.y > lo.y + 16).then(|| Viewport {
        physical_position: lo,
        physical_size: hi - lo,
        ..default()
    });
    let same = match (&camera.viewport, &viewport) {
        (Some(a), Some(b)) => {
            a.physical_position == b.physical_position && a.physical_size == b.physical_size
        }
        (None, None) => true,
        _ => false,
    };
    if !same {
        camera.viewport = viewport;
    }
}

/// Requests from the UI and the keyboard, handled in `Update`.
#[derive(Resource, Default)]
pub struct PendingRequests(pub Requests);

/// Smoothed frame time, ms; `frozen` keeps it (and the picture) independent of the wall
/// clock, for reproducible captures.
#[derive(Resource, Default)]
pub struct FrameTime {
    pub ms: f64,
    pub frozen: bool,
}

fn setup_scene(
    mut commands: Commands,
    mut ambient: ResMut<GlobalAmbientLight>,
    mut controls: ResMut<Controls>,
    target: Option<Res<capture::CaptureTarget>>,
    adapter: Option<Res<bevy::render::renderer::RenderAdapterInfo>>,
) {
    // On a software renderer (Mesa's lavapipe) multisampling costs a third of each frame
    // (measured on Test 5 in a 1400 × 900 window: 1.0 s → 0.65–0.74 s), time taken from the
    // solver on the same cores: the window drops it there. Captures keep it, so that golden
    // images do not depend on the display.
    let software = adapter.is_some_and(|a| format!("{:?}", a.device_type) == "Cpu");
    let mut camera = commands.spawn((
        Camera3d::default(),
        MainCamera,
        Orbit::default().transform(),
    ));
    if let Some(t) = target {
        // Headless: render into the capture image instead of a window.
        camera.insert(bevy::camera::RenderTarget::Image(t.image.clone().into()));
    } else if software {
        camera.insert(Msaa::Off);
        // Vertex work is most of a software frame (Test 5: 0.9 s at 480 × 320 cells, 0.5 s
        // at 240 × 160), and it takes the cores from the solver: draw every other cell.
        controls.mesh_side = meshes::REDUCED_VERTS_PER_SIDE;
    }
    commands.spawn((
        DirectionalLight {
            illuminance: 9000.0,
            shadow_maps_enabled: false,
            ..default()
        },
        Transform::from_xyz(-3.0, 10.0, 4.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    ambient.brightness = 600.0;
}

fn ui_system(
    mut contexts: EguiContexts,
    mut camera: Query<&mut Camera, With<MainCamera>>,
    mut sim: ResMut<Simulation>,
    mut controls: ResMut<Controls>,
    mut pending: ResMut<PendingRequests>,
    mut frame: ResMut<FrameTime>,
    time: Res<Time<Real>>,
) -> Result {
    if !frame.frozen {
        let ms = time.delta_secs_f64() * 1e3;
        frame.ms = if frame.ms == 0.0 {
            ms
        } else {
            0.9 * frame.ms + 0.1 * ms
        };
    }
    let ctx = contexts.ctx_mut()?;
    let mut root = egui::Ui::new(
        ctx.clone(),
        "repose-root".into(),
        egui::UiBuilder::new()
            .layer_id(egui::LayerId::background())
            .max_rect(ctx.viewport_rect()),
    );
    let requests = &mut pending.0;
    egui::Panel::left("controls")
        .resizable(true)
        .default_size(330.0)
        .show(&mut root, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                ui.heading("Repose");
                ui.collapsing("Scene", |ui| {
                    ui::scene_ui(ui, &mut controls, &sim, requests)
                });
                ui.separator();
                ui::playback_ui(ui, &mut sim, frame.ms);
                ui.separator();
                egui::CollapsingHeader::new("Model and friction")
                    .default_open(true)
                    .show(ui, |ui| {
                        ui::physics_ui(ui, &mut sim, 0, &mut controls);
                    });
                if sim.runs.len() > 1 {
                    egui::CollapsingHeader::new(format!("Compared run: {}", sim.runs[1].label))
                        .show(ui, |ui| {
                            ui::physics_ui(ui, &mut sim, 1, &mut controls);
                        });
                }
                ui.separator();
                egui::CollapsingHeader::new("View")
                    .default_open(true)
                    .show(ui, |ui| {
                        ui::view_ui(ui, &mut controls, &sim, requests);
                        ui.checkbox(&mut controls.show_plots, "plots");
                        let mut reduced = controls.mesh_side < meshes::MAX_VERTS_PER_SIDE;
                        if ui
                            .checkbox(&mut reduced, "reduced mesh (faster on a software renderer)")
                            .on_hover_text(format!(
                                "draw at most {} vertices per side instead of {}; the \
                                 simulation keeps every cell",
                                meshes::REDUCED_VERTS_PER_SIDE,
                                meshes::MAX_VERTS_PER_SIDE
                            ))
                            .changed()
                        {
                            controls.mesh_side = if reduced {
                                meshes::REDUCED_VERTS_PER_SIDE
                            } else {
                                meshes::MAX_VERTS_PER_SIDE
                            };
                        }
                    });
            });
        });
    if controls.show_plots {
        egui::Panel::bottom("plots")
            .resizable(true)
            .default_size(260.0)
            .show(&mut root, |ui| {
                ui::plots_ui(ui, &sim, &mut controls);
            });
    }
    let free = root.available_rect_before_wrap();
    if let Ok(mut camera) = camera.single_mut() {
        fit_viewport(&mut camera, free, ctx.pixels_per_point());
    }
    Ok(())
}

fn keyboard(
    keys: Res<ButtonInput<KeyCode>>,
    egui: Option<Res<EguiWantsInput>>,
    mut sim: ResMut<Simulation>,
    mut pending: ResMut<PendingRequests>,
) {
    if egui.is_some_and(|e| e.wants_any_keyboard_input()) {
        return;
    }
    if keys.just_pressed(KeyCode::Space) {
        sim.playing = !sim.playing;
    }
    if keys.just_pressed(KeyCode::KeyS) {
        sim.playing = false;
        sim.single_step();
    }
    if keys.just_pressed(KeyCode::KeyR) {
        sim.playing = false;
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
        render::fit(&sim, &mut orbit);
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

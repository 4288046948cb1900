//! The teaching sandbox's tools in the window ([`ToolsPlugin`]): with a tool chosen in the
//! Sandbox panel, the left mouse button over the 3D view pours (while held), raises or
//! lowers the bed, removes material (a stroke while held; `Ctrl+Z` or the panel's Undo
//! reverts the last one) or places the protractor's points; `Esc` puts the tool down (the
//! left button orbits again). The ray from the cursor meets the free surface in
//! [`sandbox::pick`] (the protractor's points are drawn as red beads on the surface); in
//! compare mode the point is taken in whichever run it falls on and
//! the edit applies to both runs, at the same model point. Also the panel
//! ([`sandbox_ui`]): the lesson's text, the tools with their sizes, the tilt of the
//! reference plane, the protractor's reading, the poured and removed volumes.

use bevy::prelude::*;
use bevy_egui::egui;
use bevy_egui::input::EguiWantsInput;

use super::camera::MainCamera;
use super::sandbox::{self, Tool};
use super::sim::{Announce, Playback, Shown, Simulation};
use super::view::run_offset;

/// The mouse and keys of the sandbox's tools.
pub struct ToolsPlugin;

impl Plugin for ToolsPlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(
            Update,
            (tool_input.before(Announce), draw_protractor.after(Announce)),
        );
    }
}

/// A marker of a protractor point.
#[derive(Component)]
struct ProtractorMark;

/// The protractor's points as red beads on the free surface of every run (redrawn when the
/// points or the state, [`Shown`], change).
fn draw_protractor(
    mut commands: Commands,
    sim: Res<Simulation>,
    shown: Res<Shown>,
    mut drawn: Local<Option<Vec<(f64, f64)>>>,
    marks: Query<Entity, With<ProtractorMark>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    if !shown.is_changed() && drawn.as_ref() == Some(&sim.sandbox.points) {
        return;
    }
    for e in &marks {
        commands.entity(e).despawn();
    }
    *drawn = Some(sim.sandbox.points.clone());
    if sim.sandbox.points.is_empty() {
        return;
    }
    let material = materials.add(StandardMaterial {
        base_color: Color::srgb(0.85, 0.1, 0.1),
        unlit: true,
        ..default()
    });
    for (k, r) in sim.runs.iter().enumerate() {
        let s = &r.solver;
        let g = &s.grid;
        let o = run_offset(&sim, k);
        let size = 0.008 * (g.x_max - g.x_min) as f32;
        let bead = meshes.add(Sphere::new(size).mesh().uv(12, 8));
        for &(x, y) in &sim.sandbox.points {
            let Some((i, j)) = g.cell_at(x, y) else {
                continue;
            };
            let (px, pz, py) = s.point(i, j, s.state.h[g.idx(i, j)]);
            commands.spawn((
                Mesh3d(bead.clone()),
                MeshMaterial3d(material.clone()),
                Transform::from_translation(Vec3::new(px as f32, pz as f32, py as f32) + o),
                ProtractorMark,
            ));
        }
    }
}

/// The model point (X, Y) under the cursor, on the first run whose bed it falls on.
fn cursor_point(
    sim: &Simulation,
    window: &Window,
    camera: &Camera,
    transform: &GlobalTransform,
) -> Option<(f64, f64)> {
    let cursor = window.cursor_position()?;
    let ray = camera.viewport_to_world(transform, cursor).ok()?;
    for (k, r) in sim.runs.iter().enumerate() {
        let o = ray.origin - run_offset(sim, k);
        let d = *ray.direction;
        if let Some(p) = sandbox::pick(
            &r.solver,
            [o.x as f64, o.y as f64, o.z as f64],
            [d.x as f64, d.y as f64, d.z as f64],
        ) {
            return Some(p);
        }
    }
    None
}

#[allow(clippy::too_many_arguments)]
fn tool_input(
    buttons: Res<ButtonInput<MouseButton>>,
    keys: Res<ButtonInput<KeyCode>>,
    egui: Option<Res<EguiWantsInput>>,
    windows: Query<&Window>,
    cameras: Query<(&Camera, &GlobalTransform), With<MainCamera>>,
    time: Res<Time<Real>>,
    mut sim: ResMut<Simulation>,
    mut play: ResMut<Playback>,
) {
    let over_panels = egui.as_ref().is_some_and(|e| e.wants_any_pointer_input());
    let typing = egui.as_ref().is_some_and(|e| e.wants_any_keyboard_input());
    if !typing {
        if keys.just_pressed(KeyCode::Escape) {
            sim.stop_pour();
            sim.sandbox.tool = Tool::Orbit;
        }
        let ctrl = keys.pressed(KeyCode::ControlLeft) || keys.pressed(KeyCode::ControlRight);
        if ctrl && keys.just_pressed(KeyCode::KeyZ) {
            sim.undo();
        }
    }
    let tool = sim.sandbox.tool;
    if buttons.just_released(MouseButton::Left) && tool == Tool::Pour {
        sim.stop_pour();
    }
    if tool == Tool::Orbit || over_panels || !buttons.pressed(MouseButton::Left) {
        return;
    }
    let (Ok(window), Ok((camera, transform))) = (windows.single(), cameras.single()) else {
        return;
    };
    let Some(at) = cursor_point(&sim, window, camera, transform) else {
        return;
    };
    let first = buttons.just_pressed(MouseButton::Left);
    match tool {
        Tool::Pour => {
            // A pour follows the cursor: a new source where it has moved by a radius.
            let moved = sim
                .runs
                .first()
                .and_then(|r| r.solver.sources.last())
                .is_none_or(|s| {
                    (s.centre.0 - at.0).hypot(s.centre.1 - at.1) > sim.sandbox.pour_radius
                });
            if first || !sim.sandbox.pouring {
                sim.start_pour(&mut play, at);
            } else if moved {
                sim.stop_pour();
                sim.start_pour(&mut play, at);
            }
        }
        Tool::Raise | Tool::Lower | Tool::Remove => {
            if first {
                sim.begin_stroke();
            }
            sim.brush(at, time.delta_secs_f64().min(0.25));
        }
        Tool::Protractor if first => {
            let points = &mut sim.sandbox.points;
            if points.len() >= 2 {
                points.clear();
            }
            points.push(at);
        }
        _ => {}
    }
}

/// The lesson of the scene, if it has one.
pub fn lesson_ui(ui: &mut egui::Ui, sim: &Simulation) {
    let Some(r) = sim.runs.first() else { return };
    let text = r.loaded.scene.lesson.trim();
    if !text.is_empty() {
        egui::CollapsingHeader::new("Lesson")
            .default_open(true)
            .show(ui, |ui| {
                for para in text.split("\n\n") {
                    ui.label(para.split_whitespace().collect::<Vec<_>>().join(" "));
                }
            });
    }
}

/// The sandbox panel: tools, sizes, tilt, protractor, volumes.
pub fn sandbox_ui(ui: &mut egui::Ui, sim: &mut Simulation) {
    let Some(first) = sim.runs.first() else {
        return;
    };
    let two_d = first.solver.grid.is_2d();
    let general = first.solver.is_general();
    let theta = first.solver.physics.plane.theta.to_degrees();
    let wet = first.loaded.scene.wet_threshold;
    ui.horizontal_wrapped(|ui| {
        for t in Tool::ALL {
            if ui
                .selectable_label(sim.sandbox.tool == t, t.label())
                .clicked()
            {
                sim.stop_pour();
                sim.sandbox.tool = t;
            }
        }
    });
    let sb = &mut sim.sandbox;
    match sb.tool {
        Tool::Orbit => {
            ui.label("Choose a tool, then click (or hold) the left button on the bed; Esc: back to orbiting.");
        }
        Tool::Pour => {
            let unit = if two_d { "m³/s" } else { "m²/s" };
            ui.add(
                egui::Slider::new(&mut sb.pour_rate, 1e-6..=10.0)
                    .logarithmic(true)
                    .text(format!("rate [{unit}]")),
            );
            ui.add(
                egui::Slider::new(&mut sb.pour_radius, 1e-3..=10.0)
                    .logarithmic(true)
                    .text("radius [m]"),
            );
            ui.label("Hold the left button on the bed to pour (time runs while you pour).");
        }
        Tool::Raise | Tool::Lower | Tool::Remove => {
            ui.add(
                egui::Slider::new(&mut sb.brush_radius, 1e-3..=10.0)
                    .logarithmic(true)
                    .text("brush radius [m]"),
            );
            ui.add(
                egui::Slider::new(&mut sb.brush_strength, 1e-4..=10.0)
                    .logarithmic(true)
                    .text("strength [m/s at the centre]"),
            );
            let what = if general { "B" } else { "B̃" };
            ui.label(match sb.tool {
                Tool::Remove => "Hold the left button to scoop material away.".to_string(),
                _ => format!("Hold the left button to move the bed ({what})."),
            });
        }
        Tool::Protractor => {
            ui.label("Click two points of the free surface.");
        }
    }
    ui.horizontal(|ui| {
        if ui
            .add_enabled(
                sim.sandbox.undo.is_some(),
                egui::Button::new("Undo stroke (Ctrl+Z)"),
            )
            .clicked()
        {
            sim.undo();
        }
    });
    if !general {
        let mut t = theta;
        if ui
            .add(
                egui::Slider::new(&mut t, -60.0..=60.0)
                    .text("tilt θ [°]")
                    .max_decimals(2),
            )
            .on_hover_text(
                "the slope of the reference plane: the bed and the material turn with it",
            )
            .changed()
        {
            sim.tilt(t);
        }
    }
    if let (Some(r), [a, b]) = (sim.runs.first(), sim.sandbox.points.as_slice())
        && let Some(reading) = sandbox::protractor(&r.solver, *a, *b, wet)
    {
        ui.label(
            egui::RichText::new(format!(
                "slope {:.2}° (δ0 = {:.2}°): {}",
                reading.angle,
                reading.delta0,
                reading.verdict()
            ))
            .strong(),
        );
        let class =
            |c: Option<crate::solver::diagnostics::ThresholdClass>| c.map_or("dry", |c| c.label());
        ui.label(format!(
            "threshold map: {} | {}",
            class(reading.classes[0]),
            class(reading.classes[1])
        ));
    } else if sim.sandbox.points.len() == 1 {
        ui.label("protractor: one point placed, click a second");
    }
    egui::Grid::new("sandbox-volumes")
        .num_columns(2)
        .show(ui, |ui| {
            for (k, r) in sim.runs.iter().enumerate() {
                ui.label(format!("poured {}", r.label));
                ui.label(format!("{:.4e}", r.solver.poured()));
                ui.end_row();
                let removed = sim.sandbox.removed.get(k).copied().unwrap_or(0.0);
                if removed > 0.0 {
                    ui.label("removed");
                    ui.label(format!("{removed:.4e}"));
                    ui.end_row();
                }
            }
        });
}

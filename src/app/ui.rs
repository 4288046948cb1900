//! The egui panels ([`UiPlugin`]): scene, playback, model, correction (all of Table 1),
//! friction law with its parameters in degrees, numerics, view (field and colour bar),
//! plots, and the Record button's section ([`super::record`]). The panels have a camera of
//! their own, drawn over the 3D view, and give the 3D camera the part of the window they
//! leave free. Each panel is a plain function of
//! `(ui, &mut state)`, tested with egui_kittest without Bevy; [`ui_system`] lays them out.
//! Values the panels change are read from the runs' scenes and written through
//! [`Simulation`]'s setters.

use bevy::camera::visibility::RenderLayers;
use bevy::camera::{CameraOutputMode, Viewport};
use bevy::prelude::*;
use bevy::render::render_resource::BlendState;
use bevy_egui::{
    EguiContexts, EguiGlobalSettings, EguiPrimaryContextPass, PrimaryEguiContext, egui,
};
use egui_plot::{Legend, Line, Plot, PlotPoints};

use super::camera::MainCamera;
use super::colormap::{self, Map};
use super::controls::{Controls, PendingRequests, Requests};
use super::meshes::{self, Field, Range, auto_range, threshold_counts};
use super::rates::Rates;
use super::record::{Recorder, record_ui};
use super::sim::{Playback, Simulation};
use super::view::CaptureTarget;
use crate::engine::SolverKind;
use crate::physics::correction::Correction;
use crate::physics::readings::{JFactor, Jacobian, Readings, SpeedMax};
use crate::scene::{Friction, Model, PouliquenParameters};
use crate::solver::RestCriterion;
use crate::solver::diagnostics::{Diagnostics, ThresholdClass};

/// The egui panels.
pub struct UiPlugin;

impl Plugin for UiPlugin {
    fn build(&self, app: &mut App) {
        // The panels get a camera of their own, so that the 3D camera can draw only where
        // no panel covers it (`ui_system` sets its viewport).
        if let Some(mut s) = app.world_mut().get_resource_mut::<EguiGlobalSettings>() {
            s.auto_create_primary_context = false;
        }
        app.init_resource::<Controls>()
            .init_resource::<PendingRequests>()
            .init_resource::<FrameTime>()
            .add_systems(Startup, spawn_ui_camera)
            .add_systems(EguiPrimaryContextPass, ui_system);
    }
}

/// Smoothed frame time, ms; `frozen` keeps it (and the picture) independent of the wall
/// clock, for reproducible captures.
#[derive(Resource, Default)]
pub struct FrameTime {
    pub ms: f64,
    pub frozen: bool,
}

/// The camera of the egui panels: drawn over the 3D view, into the same window or image.
fn spawn_ui_camera(mut commands: Commands, target: Option<Res<CaptureTarget>>) {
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

/// Lays out the panels, and gives the 3D camera the part of the window they leave free.
// A system's parameters are the resources it reads and writes: one each.
#[allow(clippy::too_many_arguments)]
pub fn ui_system(
    mut contexts: EguiContexts,
    mut camera: Query<&mut Camera, With<MainCamera>>,
    mut sim: ResMut<Simulation>,
    (mut play, rates): (ResMut<Playback>, Res<Rates>),
    mut shown_controls: ResMut<Controls>,
    mut pending: ResMut<PendingRequests>,
    mut frame: ResMut<FrameTime>,
    time: Res<Time<Real>>,
    mut recorder: Option<ResMut<Recorder>>,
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
    // The panels edit a copy, which replaces the controls only where it differs: Bevy's
    // change detection of `Controls` then says when the view must be redrawn.
    let mut controls = shown_controls.clone();
    egui::Panel::left("controls")
        .resizable(true)
        .default_size(330.0)
        .show(&mut root, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                ui.heading("Repose");
                super::tools::lesson_ui(ui, &sim);
                ui.collapsing("Scene", |ui| scene_ui(ui, &mut controls, &sim, requests));
                ui.separator();
                playback_ui(ui, &mut sim, &mut play, &rates, frame.ms);
                ui.separator();
                egui::CollapsingHeader::new("Model and friction")
                    .default_open(true)
                    .show(ui, |ui| {
                        physics_ui(ui, &mut sim, 0, &mut controls);
                    });
                if sim.runs.len() > 1 {
                    egui::CollapsingHeader::new(format!("Compared run: {}", sim.runs[1].label))
                        .show(ui, |ui| {
                            physics_ui(ui, &mut sim, 1, &mut controls);
                        });
                }
                ui.separator();
                egui::CollapsingHeader::new("Sandbox")
                    .default_open(true)
                    .show(ui, |ui| super::tools::sandbox_ui(ui, &mut sim));
                ui.separator();
                egui::CollapsingHeader::new("View")
                    .default_open(true)
                    .show(ui, |ui| {
                        view_ui(ui, &mut controls, &sim, requests);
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
                if let Some(rec) = recorder.as_deref_mut() {
                    ui.separator();
                    egui::CollapsingHeader::new("Record")
                        .default_open(true)
                        .show(ui, |ui| record_ui(ui, rec));
                }
            });
        });
    if controls.show_plots {
        egui::Panel::bottom("plots")
            .resizable(true)
            .default_size(260.0)
            .show(&mut root, |ui| {
                plots_ui(ui, &sim, &mut controls);
            });
    }
    let free = root.available_rect_before_wrap();
    if let Ok(mut camera) = camera.single_mut() {
        fit_viewport(&mut camera, free, ctx.pixels_per_point());
    }
    shown_controls.set_if_neq(controls);
    Ok(())
}

/// The nine corrections of Table 1 as buttons; returns whether the choice changed.
pub fn correction_ui(ui: &mut egui::Ui, c: &mut Correction) -> bool {
    let before = *c;
    egui::Grid::new(ui.next_auto_id())
        .num_columns(3)
        .show(ui, |ui| {
            for (n, x) in Correction::ALL.into_iter().enumerate() {
                ui.selectable_value(c, x, x.label());
                if n % 3 == 2 {
                    ui.end_row();
                }
            }
        });
    *c != before
}

/// A labelled row of named choices (`all`: value and name), one selected in `v`.
fn choice_row<T: Copy + PartialEq>(
    ui: &mut egui::Ui,
    label: &str,
    hover: &str,
    v: &mut T,
    all: &[(T, &'static str)],
) {
    ui.horizontal(|ui| {
        ui.label(label).on_hover_text(hover);
        for &(x, n) in all {
            ui.selectable_value(v, x, n);
        }
    });
}

/// The readings of the paper's open choices (`physics::readings`) that apply to the model
/// (`general`: the general-topography model); returns whether one changed.
pub fn readings_ui(ui: &mut egui::Ui, r: &mut Readings, general: bool) -> bool {
    let before = *r;
    egui::CollapsingHeader::new("the paper's open choices")
        .id_salt(ui.next_auto_id())
        .show(ui, |ui| {
            if general {
                choice_row(
                    ui,
                    "J",
                    "divergence: 1 − ∇·(sH), the Jacobian of x = X − sH (default); paper: 1 − s·∇H (eq. 32)",
                    &mut r.jacobian,
                    &Jacobian::ALL,
                );
            }
            choice_row(
                ui,
                "|U|max",
                "of Table 1: current: this run's own maximum (default); uncorrected: that of the same run without correction, stepped alongside",
                &mut r.speed_max,
                &SpeedMax::ALL,
            );
            let factors: &[(JFactor, &'static str)] =
                if general { &JFactor::ALL[..2] } else { &JFactor::ALL };
            choice_row(
                ui,
                "C from J",
                "positive: max(J, 0) (default, what the paper's Fig. 9 needs); abs: |J| (the paper's text); wetside: |J| with ∂X inside the material beside a dry cell (RPθ)",
                &mut r.j_factor,
                factors,
            );
        });
    *r != before
}

/// The discrete rest criterion beside a held face (RPθ); returns whether it changed.
pub fn rest_criterion_ui(ui: &mut egui::Ui, r: &mut RestCriterion) -> bool {
    let before = *r;
    choice_row(
        ui,
        "rest beside a held face",
        "onesided: a held face gives its cells nothing, so a cell with one held and one open \
         face weighs its friction against the open face alone (default); centred: that cell \
         also feels what its held faces carry at rest, as the continuum's criterion says",
        r,
        &RestCriterion::ALL,
    );
    *r != before
}

/// The friction law and its parameters (angles in degrees); returns whether anything changed.
pub fn friction_ui(ui: &mut egui::Ui, f: &mut Friction) -> bool {
    let before = f.clone();
    let coulomb = matches!(f, Friction::Coulomb { .. });
    let (to_coulomb, to_pouliquen) = ui
        .horizontal(|ui| {
            (
                ui.selectable_label(coulomb, "Coulomb").clicked() && !coulomb,
                ui.selectable_label(!coulomb, "Pouliquen–Forterre")
                    .clicked()
                    && coulomb,
            )
        })
        .inner;
    if to_coulomb && let Friction::Pouliquen(p) = f {
        *f = Friction::Coulomb { delta0: p.delta1 };
    }
    if to_pouliquen {
        *f = Friction::glass_beads();
    }
    match f {
        Friction::Coulomb { delta0 } => {
            angle_slider(ui, delta0, 89.0, "δ0");
        }
        Friction::Pouliquen(p) => {
            let PouliquenParameters {
                beta,
                l,
                gamma,
                delta1,
                delta2,
                delta3,
            } = p;
            angle_slider(ui, delta1, 60.0, "δ1");
            angle_slider(ui, delta2, 60.0, "δ2");
            angle_slider(ui, delta3, 60.0, "δ3");
            ui.add(
                egui::Slider::new(beta, 0.01..=1.0)
                    .text("β")
                    .logarithmic(true),
            );
            let mut mm = *l * 1e3;
            if ui
                .add(
                    egui::Slider::new(&mut mm, 0.05..=20.0)
                        .text("L [mm]")
                        .logarithmic(true),
                )
                .changed()
            {
                *l = mm * 1e-3;
            }
            ui.add(
                egui::Slider::new(gamma, 1e-4..=1.0)
                    .text("γ")
                    .logarithmic(true),
            );
            if *delta2 < *delta1 {
                *delta2 = *delta1;
            }
        }
    }
    *f != before
}

/// A friction angle in degrees, from 0 to `max`, to two decimals.
fn angle_slider(ui: &mut egui::Ui, degrees: &mut f64, max: f64, name: &str) {
    ui.add(
        egui::Slider::new(degrees, 0.0..=max)
            .text(format!("{name} [°]"))
            .max_decimals(2),
    );
}

/// Play, pause, step, reset and speed, with the measured rates.
pub fn playback_ui(
    ui: &mut egui::Ui,
    sim: &mut Simulation,
    play: &mut Playback,
    rates: &Rates,
    frame_ms: f64,
) {
    ui.horizontal(|ui| {
        let label = if play.playing {
            "⏸ Pause"
        } else {
            "▶ Play"
        };
        if ui.button(label).clicked() {
            play.playing = !play.playing;
        }
        if ui.button("Step").clicked() {
            play.playing = false;
            sim.single_step();
        }
        if ui.button("Reset").clicked() {
            play.playing = false;
            sim.reset();
        }
    });
    ui.add(
        egui::Slider::new(&mut play.speed, 0.01..=10.0)
            .logarithmic(true)
            .text("speed [sim s / s]"),
    );
    egui::Grid::new("rates").num_columns(2).show(ui, |ui| {
        ui.label("time");
        ui.label(format!("{:.4} s", sim.time()));
        ui.end_row();
        ui.label("time step");
        ui.label(format!("{:.3e} s", sim.last_dt()));
        ui.end_row();
        ui.label("steps per second");
        ui.label(format!("{:.0}", rates.steps_per_s));
        ui.end_row();
        ui.label("real-time factor");
        ui.label(format!("{:.3}", rates.real_time_factor));
        ui.end_row();
        ui.label("frame time");
        ui.label(format!("{frame_ms:.1} ms"));
        ui.end_row();
    });
    solver_ui(ui, sim);
}

/// The solver that steps the runs while playing (CPU or GPU, `crate::engine`), what
/// stepped them last, and why the GPU does not where it does not.
pub fn solver_ui(ui: &mut egui::Ui, sim: &mut Simulation) {
    let mut kind = sim.solver;
    choice_row(
        ui,
        "solver",
        "CPU: the f64 reference solver. GPU: the RPθ scheme in f32 on the GPU (the same \
         physics, checked against the CPU in tests/gpu.rs); the general model steps on \
         the CPU.",
        &mut kind,
        &[(SolverKind::Cpu, "CPU"), (SolverKind::Gpu, "GPU")],
    );
    if kind != sim.solver {
        sim.set_solver(kind);
    }
    if let Some(on) = sim.running_on.first() {
        ui.label(format!("stepping on: {on}"));
    }
    if let Some(note) = &sim.solver_note {
        ui.colored_label(egui::Color32::from_rgb(200, 120, 0), note);
    }
}

/// Model, correction, friction and numerics of run `k`, read from its scene; changes go
/// through the simulation's setters and apply to the next step.
pub fn physics_ui(ui: &mut egui::Ui, sim: &mut Simulation, k: usize, controls: &mut Controls) {
    let Some(run) = sim.runs.get(k) else { return };
    let plane = run.solver.physics.plane;
    let (general, two_d, on) = (
        run.solver.is_general(),
        run.solver.grid.is_2d(),
        run.loaded.physics().curvature,
    );
    if general {
        ui.label(if two_d {
            "model: general topography (SHALTOP-like, eq. 32)"
        } else {
            "model: CURV (general 1D topography, eq. 32)"
        });
        let mut curvature = on;
        if ui
            .checkbox(&mut curvature, "curvature term in the bed pressure (eq. 43)")
            .on_hover_text("off: the curvature tensor is set to 0 in the friction, as the paper's \"SHALTOP (H = 0)\"")
            .changed()
        {
            sim.edit_live(Some(k), |s| {
                if let Model::Topography { curvature: on } = &mut s.model {
                    *on = curvature;
                }
            });
        }
    } else {
        ui.label(format!(
            "model: RP{:.0} (reference plane θ = {:.2}°)",
            plane.theta.to_degrees().abs(),
            plane.theta.to_degrees()
        ));
        let mut curvature = false;
        ui.add_enabled(
            false,
            egui::Checkbox::new(
                &mut curvature,
                "curvature term (general-topography model only)",
            ),
        );
    }
    ui.label("correction (Table 1)");
    let mut c = sim.runs[k].loaded.scene.correction;
    if correction_ui(ui, &mut c) {
        sim.edit_live(Some(k), |s| s.correction = c);
    }
    let mut r = sim.runs[k].loaded.scene.readings;
    if readings_ui(ui, &mut r, general) {
        sim.edit_live(Some(k), |s| s.readings = r);
    }
    if !general {
        let mut rest = sim.runs[k].loaded.scene.rest();
        if rest_criterion_ui(ui, &mut rest) {
            sim.edit_live(Some(k), |s| s.rest_criterion = Some(rest));
        }
    }
    ui.label("friction");
    let mut f = sim.runs[k].loaded.scene.friction.clone();
    if friction_ui(ui, &mut f) {
        sim.edit_live(Some(k), |s| s.friction = f.clone());
    }
    if k == 0 {
        let mut cfl = sim.runs[0].loaded.scene.cfl;
        if ui
            .add(egui::Slider::new(&mut cfl, 0.05..=1.0).text("CFL"))
            .changed()
        {
            sim.edit_live(None, |s| s.cfl = cfl);
        }
        ui.horizontal(|ui| {
            ui.label("cells (on reset)");
            if controls.cells.is_empty() {
                let g = &sim.runs[0].solver.grid;
                controls.cells = if g.is_2d() {
                    format!("{}x{}", g.nx, g.ny)
                } else {
                    g.nx.to_string()
                };
            }
            ui.text_edit_singleline(&mut controls.cells);
            if ui.button("Apply").clicked() {
                let assignment = format!("cells={}", controls.cells.trim());
                match sim.set_on_reset(&assignment) {
                    Ok(()) => sim.reset(),
                    Err(e) => sim.error = Some(e),
                }
            }
        });
    }
}

/// The field shown, its colour range and the colour bar (or the threshold legend).
pub fn view_ui(
    ui: &mut egui::Ui,
    controls: &mut Controls,
    sim: &Simulation,
    requests: &mut Requests,
) {
    ui.horizontal_wrapped(|ui| {
        for f in Field::ALL {
            ui.selectable_value(
                &mut controls.field,
                f,
                f.label().split(' ').next().unwrap_or(""),
            );
        }
    });
    let Some(run) = sim.runs.first() else { return };
    let wet = run.loaded.scene.wet_threshold;
    if controls.field == Field::Threshold {
        let counts = threshold_counts(&run.solver, wet);
        for (c, n) in ThresholdClass::ALL.iter().zip(counts) {
            ui.horizontal(|ui| {
                let [r, g, b] = colormap::threshold_color(*c);
                let (rect, _) =
                    ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
                ui.painter().rect_filled(rect, 2.0, rgb(r, g, b));
                ui.label(format!("{}: {n} cells", c.label()));
            });
        }
    } else {
        ui.checkbox(&mut controls.auto_range, "automatic range");
        if controls.auto_range {
            controls.range = auto_range(&run.solver, controls.field, wet);
        } else {
            ui.horizontal(|ui| {
                ui.add(
                    egui::DragValue::new(&mut controls.range.lo)
                        .speed(0.01)
                        .prefix("min "),
                );
                ui.add(
                    egui::DragValue::new(&mut controls.range.hi)
                        .speed(0.01)
                        .prefix("max "),
                );
            });
        }
        colour_bar(ui, controls.field, controls.range);
    }
    ui.horizontal(|ui| {
        requests.fit_view |= ui.button("Fit view (F)").clicked();
        requests.screenshot |= ui.button("Screenshot (P)").clicked();
        requests.save_state |= ui.button("Save state").clicked();
    });
}

fn rgb(r: f32, g: f32, b: f32) -> egui::Color32 {
    egui::Color32::from_rgb((r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8)
}

/// A horizontal colour bar with the field's name, units and range.
pub fn colour_bar(ui: &mut egui::Ui, field: Field, range: Range) {
    ui.label(field.label());
    let (rect, _) = ui.allocate_exact_size(
        egui::vec2(ui.available_width().min(260.0), 16.0),
        egui::Sense::hover(),
    );
    let n = 64;
    let map = if matches!(field, Field::Jacobian | Field::Correction) {
        Map::Diverging
    } else {
        Map::Sequential
    };
    for k in 0..n {
        let t = (k as f32 + 0.5) / n as f32;
        let [r, g, b] = colormap::color(map, t);
        let x0 = rect.left() + rect.width() * k as f32 / n as f32;
        let x1 = rect.left() + rect.width() * (k + 1) as f32 / n as f32;
        ui.painter().rect_filled(
            egui::Rect::from_min_max(
                egui::pos2(x0, rect.top()),
                egui::pos2(x1 + 0.5, rect.bottom()),
            ),
            0.0,
            rgb(r, g, b),
        );
    }
    ui.horizontal(|ui| {
        ui.label(format!("{:.4}", range.lo));
        ui.add_space((rect.width() - 110.0).max(0.0));
        ui.label(format!("{:.4}", range.hi));
    });
}

/// The scene to open and the compare mode.
pub fn scene_ui(
    ui: &mut egui::Ui,
    controls: &mut Controls,
    sim: &Simulation,
    requests: &mut Requests,
) {
    if let Some(r) = sim.runs.first() {
        ui.label(egui::RichText::new(&r.loaded.scene.name).strong());
        ui.label(&r.loaded.file);
    }
    ui.horizontal(|ui| {
        ui.text_edit_singleline(&mut controls.scene_path);
        requests.open_scene |= ui.button("Open").clicked();
    });
    if let Ok(dir) = std::fs::read_dir("scenes") {
        let lessons = std::fs::read_dir("scenes/lessons").into_iter().flatten();
        let mut names: Vec<String> = dir
            .chain(lessons)
            .filter_map(|e| e.ok())
            .map(|e| e.path().display().to_string())
            .filter(|p| p.ends_with(".ron"))
            .collect();
        names.sort();
        egui::ComboBox::from_id_salt("scenes")
            .selected_text("scenes/…")
            .show_ui(ui, |ui| {
                for n in names {
                    if ui.selectable_label(false, &n).clicked() {
                        controls.scene_path = n;
                        requests.open_scene = true;
                    }
                }
            });
    }
    ui.horizontal(|ui| {
        requests.open_scene |= ui.checkbox(&mut controls.compare, "compare with").changed();
        ui.text_edit_singleline(&mut controls.compare_with);
    });
    if let Some(e) = &sim.error {
        ui.colored_label(egui::Color32::from_rgb(220, 60, 60), e);
    }
}

/// A time series of one diagnostic of a run.
fn series<'a>(name: String, history: &[Diagnostics], f: impl Fn(&Diagnostics) -> f64) -> Line<'a> {
    Line::new(
        name,
        history.iter().map(|d| [d.t, f(d)]).collect::<PlotPoints>(),
    )
}

/// Section plots (bed, free surface; 1 + H and J, as the paper's Figs. 11–12) and time
/// series (front and rear, maximum speed, mass).
pub fn plots_ui(ui: &mut egui::Ui, sim: &Simulation, controls: &mut Controls) {
    let Some(first) = sim.runs.first() else {
        return;
    };
    let g = &first.solver.grid;
    if g.is_2d() {
        ui.add(egui::Slider::new(&mut controls.section_y, g.y_min..=g.y_max).text("section Y"));
    }
    let j = if g.is_2d() {
        (((controls.section_y - g.y_min) / g.dy).floor().max(0.0) as usize).min(g.ny - 1)
    } else {
        0
    };
    let height = (ui.available_height() / 2.0 - 20.0).clamp(80.0, 220.0);
    ui.columns(2, |cols| {
        Plot::new("section")
            .legend(Legend::default())
            .height(height)
            .show(&mut cols[0], |p| {
                for (n, r) in sim.runs.iter().enumerate() {
                    let s = &r.solver;
                    let row = |f: &dyn Fn(usize, usize) -> [f64; 2]| -> PlotPoints {
                        (0..g.nx).map(|i| f(i, g.idx(i, j))).collect()
                    };
                    if n == 0 {
                        p.line(Line::new(
                            "bed",
                            row(&|i, _| {
                                let (x, z, _) = s.point(i, j, 0.0);
                                [x, z]
                            }),
                        ));
                    }
                    p.line(Line::new(
                        format!("free surface {}", r.label),
                        row(&|i, k| {
                            let (x, z, _) = s.point(i, j, s.state.h[k]);
                            [x, z]
                        }),
                    ));
                }
                // The paper's Fig. 3 at the protractor's first point: the free surface's
                // slope ∂x η and the friction's μ there, as lines through the surface point.
                if let (Some(r), Some(&(px, py))) = (sim.runs.first(), sim.sandbox.points.first()) {
                    for (name, pts) in fig3_lines(&r.solver, (px, py)) {
                        p.line(Line::new(name, pts));
                    }
                }
            });
        Plot::new("h-and-j")
            .legend(Legend::default())
            .height(height)
            .show(&mut cols[1], |p| {
                for r in &sim.runs {
                    let s = &r.solver;
                    p.line(Line::new(
                        format!("1 + H {}", r.label),
                        (0..g.nx)
                            .map(|i| [g.x(i), 1.0 + s.state.h[g.idx(i, j)]])
                            .collect::<PlotPoints>(),
                    ));
                    p.line(Line::new(
                        format!("J {}", r.label),
                        (0..g.nx)
                            .map(|i| [g.x(i), s.jacobian[g.idx(i, j)]])
                            .collect::<PlotPoints>(),
                    ));
                }
            });
    });
    ui.columns(2, |cols| {
        Plot::new("front-rear")
            .legend(Legend::default())
            .height(height)
            .show(&mut cols[0], |p| {
                for r in &sim.runs {
                    p.line(series(format!("front {}", r.label), &r.history, |d| {
                        d.x_min_wet
                    }));
                    p.line(series(format!("rear {}", r.label), &r.history, |d| {
                        d.x_max_wet
                    }));
                }
            });
        Plot::new("speed-mass")
            .legend(Legend::default())
            .height(height)
            .show(&mut cols[1], |p| {
                for r in &sim.runs {
                    let m0 = r.history.first().map_or(1.0, |d| d.mass);
                    p.line(series(format!("max speed {}", r.label), &r.history, |d| {
                        d.max_speed
                    }));
                    // A pour starts from nothing: its mass is shown as it is.
                    let (name, m0) = if m0 > 0.0 {
                        ("mass / initial", m0)
                    } else {
                        ("mass [m³]", 1.0)
                    };
                    p.line(series(format!("{name} {}", r.label), &r.history, |d| {
                        d.mass / m0
                    }));
                }
            });
    });
}

/// The lines of the paper's Fig. 3 at model point `at`: through the free-surface point of
/// its cell, the surface's Cartesian slope ∂x η (centred, along X) and the static friction's
/// μ (= tan δ0 for Coulomb) falling the same way, over a twentieth of the domain each side.
fn fig3_lines(s: &crate::solver::Solver, at: (f64, f64)) -> Vec<(String, PlotPoints<'static>)> {
    let g = &s.grid;
    let Some((i, j)) = g.cell_at(at.0, at.1) else {
        return Vec::new();
    };
    let surface = |i: usize| {
        let (x, z, _) = s.point(i, j, s.state.h[g.idx(i, j)]);
        (x, z)
    };
    let (x0, z0) = surface(i);
    let (a, b) = (surface(i.saturating_sub(1)), surface((i + 1).min(g.nx - 1)));
    if b.0.is_nan() || a.0.is_nan() || b.0 <= a.0 {
        return Vec::new();
    }
    let slope = (b.1 - a.1) / (b.0 - a.0);
    let mu = s.physics.friction.mu_start(s.state.h[g.idx(i, j)]);
    let half = 0.05 * (g.x_max - g.x_min);
    let line = |m: f64| -> PlotPoints<'static> {
        vec![[x0 - half, z0 - m * half], [x0 + half, z0 + m * half]].into()
    };
    vec![
        (format!("∂x η = {slope:.3}"), line(slope)),
        (format!("μ = {mu:.3}"), line(mu.copysign(slope))),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable;

    #[test]
    fn clicking_a_correction_changes_it() {
        let mut h = Harness::new_ui_state(
            |ui, c: &mut Correction| {
                correction_ui(ui, c);
            },
            Correction::NC,
        );
        h.get_by_label("Mixed*").click();
        h.run();
        assert_eq!(*h.state(), Correction::MixedStar);
        h.get_by_label("J").click();
        h.run();
        assert_eq!(*h.state(), Correction::J);
    }

    #[test]
    fn switching_the_friction_law_starts_from_the_glass_beads() {
        let mut h = Harness::new_ui_state(
            |ui, f: &mut Friction| {
                friction_ui(ui, f);
            },
            Friction::Coulomb { delta0: 37.0 },
        );
        h.get_by_label("Pouliquen–Forterre").click();
        h.run();
        assert_eq!(*h.state(), Friction::glass_beads());
        h.get_by_label("Coulomb").click();
        h.run();
        assert_eq!(*h.state(), Friction::Coulomb { delta0: 21.0 });
    }
}

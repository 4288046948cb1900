//! Headless capture (`repose screenshot`): an app of its own — the stepping, the 3D view and,
//! with `ui`, the panels — rendered by Bevy into a [`CaptureTarget`] image, with no window,
//! and written as a PNG. Works on a CPU-only machine through Mesa's lavapipe Vulkan driver;
//! without any Vulkan driver it fails with a message saying what to install.
//!
//! Pipelines compile synchronously, and the capture is taken on frame [`CAPTURE_FRAME`]:
//! the first frame may be incomplete (see `shared/notes/bevy-0.19-headless.md`).

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use bevy::app::ScheduleRunnerPlugin;
use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::render::render_resource::TextureFormat;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_egui::EguiPlugin;

use super::camera::{Orbit, View};
use super::controls::Controls;
use super::meshes::{self, Field};
use super::sim::{Simulation, SimulationPlugin};
use super::ui::{FrameTime, UiPlugin};
use super::view::{self, CaptureTarget, ViewPlugin, ViewSync};
use crate::output::write_atomic;

/// The frame on which the image is captured.
pub const CAPTURE_FRAME: u32 = 4;

/// What to capture.
#[derive(Clone, Debug)]
pub struct CaptureOptions {
    pub out: PathBuf,
    pub field: Field,
    pub size: (u32, u32),
    pub view: View,
    pub ui: bool,
    /// Draw at most `meshes::REDUCED_VERTS_PER_SIDE` vertices per side.
    pub reduced_mesh: bool,
}

#[derive(Resource)]
struct CaptureState {
    out: PathBuf,
    frame: u32,
    view: View,
    requested: bool,
    result: Option<Result<(), String>>,
    /// The outcome, read after `App::run` (which moves the world out of the app).
    outcome: Arc<Mutex<Option<Result<(), String>>>>,
}

/// Paths where a Vulkan loader and a driver manifest are looked for.
const LOADERS: &[&str] = &[
    "/usr/lib/x86_64-linux-gnu/libvulkan.so.1",
    "/usr/lib/aarch64-linux-gnu/libvulkan.so.1",
    "/usr/lib64/libvulkan.so.1",
    "/usr/lib/libvulkan.so.1",
    "/lib/x86_64-linux-gnu/libvulkan.so.1",
];
const ICD_DIRS: &[&str] = &[
    "/usr/share/vulkan/icd.d",
    "/etc/vulkan/icd.d",
    "/usr/local/share/vulkan/icd.d",
];

/// Whether a Vulkan adapter can be had here (a loader and at least one driver manifest); if
/// not, what to install.
pub fn check_adapter() -> Result<(), String> {
    let env_driver = std::env::var_os("VK_ICD_FILENAMES").is_some()
        || std::env::var_os("VK_DRIVER_FILES").is_some();
    check_adapter_in(LOADERS, ICD_DIRS, env_driver)
}

fn check_adapter_in(loaders: &[&str], icd_dirs: &[&str], env_driver: bool) -> Result<(), String> {
    let loader = loaders.iter().any(|p| Path::new(p).exists());
    let json = |f: std::io::Result<std::fs::DirEntry>| {
        f.is_ok_and(|f| f.path().extension().is_some_and(|x| x == "json"))
    };
    let driver = env_driver
        || icd_dirs
            .iter()
            .any(|d| std::fs::read_dir(d).is_ok_and(|mut e| e.any(json)));
    match (loader, driver) {
        (true, true) => Ok(()),
        (false, _) => Err("no Vulkan loader (libvulkan.so.1): rendering needs a GPU driver or Mesa's software one; \
             install them with `apt-get install mesa-vulkan-drivers libvulkan1`"
            .into()),
        (true, false) => Err("no Vulkan driver: rendering needs a GPU driver or Mesa's lavapipe; \
             install it with `apt-get install mesa-vulkan-drivers`"
            .into()),
    }
}

/// Renders `sim` as `opts` says and writes the PNG. Returns an error message on failure.
pub fn capture(sim: Simulation, opts: &CaptureOptions) -> Result<(), String> {
    check_adapter()?;
    if let Some(dir) = opts.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{}: cannot create the folder: {e}", dir.display()))?;
    }
    let outcome = Arc::new(Mutex::new(None));
    let mut app = App::new();
    app.add_plugins(
        DefaultPlugins
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                ..default()
            })
            .set(RenderPlugin {
                synchronous_pipeline_compilation: true,
                ..default()
            })
            .disable::<WinitPlugin>(),
    )
    .add_plugins(ScheduleRunnerPlugin::run_loop(Duration::ZERO));
    let mut image = Image::new_target_texture(
        opts.size.0,
        opts.size.1,
        TextureFormat::Rgba8UnormSrgb,
        None,
    );
    image.texture_descriptor.label = Some("repose-capture");
    let handle = app.world_mut().resource_mut::<Assets<Image>>().add(image);
    app.insert_resource(CaptureTarget { image: handle })
        .insert_resource(ClearColor(Color::srgb(0.93, 0.94, 0.96)))
        .insert_resource(Controls {
            field: opts.field,
            show_plots: opts.ui,
            // Without the panels nothing sets a colour range: the default one (as the
            // golden images were approved); with them, the panel's automatic range.
            auto_range: opts.ui,
            mesh_side: if opts.reduced_mesh {
                meshes::REDUCED_VERTS_PER_SIDE
            } else {
                meshes::MAX_VERTS_PER_SIDE
            },
            ..Default::default()
        })
        .insert_resource(sim)
        .insert_resource(FrameTime {
            ms: 0.0,
            frozen: true,
        })
        .insert_resource(CaptureState {
            out: opts.out.clone(),
            frame: 0,
            view: opts.view,
            requested: false,
            result: None,
            outcome: outcome.clone(),
        })
        .add_plugins((SimulationPlugin, ViewPlugin, super::tools::ToolsPlugin))
        .add_systems(Update, capture_frame.after(ViewSync));
    if opts.ui {
        app.add_plugins(EguiPlugin::default()).add_plugins(UiPlugin);
    }
    app.run();
    let result = outcome
        .lock()
        .map_err(|_| "the capture thread failed".to_string())?
        .take();
    result.unwrap_or_else(|| Err("the renderer stopped before the capture".into()))
}

fn capture_frame(
    mut commands: Commands,
    mut state: ResMut<CaptureState>,
    target: Res<CaptureTarget>,
    sim: Res<Simulation>,
    mut orbit: ResMut<Orbit>,
    mut exit: MessageWriter<AppExit>,
) {
    state.frame += 1;
    if state.frame == 1 {
        if state.view == View::Closeup {
            view::fit_mass(&sim, &mut orbit);
        } else {
            view::fit(&sim, &mut orbit);
        }
        state.view.apply(&mut orbit);
    }
    if let Some(r) = state.result.clone() {
        let ok = r.is_ok();
        if let Ok(mut o) = state.outcome.lock() {
            *o = Some(r);
        }
        exit.write(if ok {
            AppExit::Success
        } else {
            AppExit::error()
        });
        return;
    }
    if state.frame >= CAPTURE_FRAME && !state.requested {
        state.requested = true;
        commands
            .spawn(Screenshot::image(target.image.clone()))
            .observe(save_png);
    }
    if state.frame > CAPTURE_FRAME + 200 {
        state.result = Some(Err(
            "no image came back from the renderer within 200 frames".into(),
        ));
    }
}

fn save_png(captured: On<ScreenshotCaptured>, mut state: ResMut<CaptureState>) {
    let out = state.out.clone();
    let result = match captured.image.clone().try_into_dynamic() {
        Ok(img) => {
            let rgb = img.to_rgb8();
            write_atomic(&out, |w| {
                let mut buf = std::io::Cursor::new(Vec::new());
                rgb.write_to(&mut buf, image::ImageFormat::Png)
                    .map_err(std::io::Error::other)?;
                w.write_all(buf.get_ref())
            })
            .map_err(|e| format!("{}: cannot write: {e}", out.display()))
        }
        Err(e) => Err(format!("the captured image cannot be converted: {e}")),
    };
    state.result = Some(result);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_an_adapter_the_message_says_what_to_install() {
        let e =
            check_adapter_in(&["/no/such/libvulkan.so.1"], &["/no/such/icd.d"], false).unwrap_err();
        assert!(
            e.contains("apt-get install mesa-vulkan-drivers libvulkan1"),
            "{e}"
        );
        let e = check_adapter_in(&["/"], &["/no/such/icd.d"], false).unwrap_err();
        assert!(e.contains("apt-get install mesa-vulkan-drivers"), "{e}");
        assert!(check_adapter_in(&["/"], &["/no/such/icd.d"], true).is_ok());
    }
}

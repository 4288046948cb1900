//! Headless capture (`repose screenshot`, and `repose record`'s frames): an app of its own — the stepping, the 3D view and,
//! with `ui`, the panels — rendered by Bevy into a [`CaptureTarget`] image, with no window,
//! and written as a PNG ([`capture`]) or handed on, one image per time of a sequence
//! ([`capture_frames`]). Works on a CPU-only machine through Mesa's lavapipe Vulkan driver;
//! without any Vulkan driver it fails with a message saying what to install.
//!
//! Pipelines compile synchronously, and the capture is taken on frame [`CAPTURE_FRAME`]:
//! the first frame may be incomplete (see `shared/notes/bevy-0.19-headless.md`).

use std::path::Path;
use std::sync::{Arc, Mutex, mpsc};
use std::time::Duration;

use bevy::app::ScheduleRunnerPlugin;
use bevy::prelude::*;
use bevy::render::RenderPlugin;
use bevy::render::render_resource::TextureFormat;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_egui::EguiPlugin;
use image::RgbImage;

use super::camera::{Orbit, View};
use super::controls::Controls;
use super::meshes::{self, Field};
use super::sim::{Simulation, SimulationPlugin};
use super::ui::{FrameTime, UiPlugin};
use super::view::{self, CaptureTarget, ViewPlugin, ViewSync};
use crate::output::write_atomic;

/// The frame on which the image is captured.
pub const CAPTURE_FRAME: u32 = 4;

/// What to capture (the image, not where it goes).
#[derive(Clone, Debug)]
pub struct CaptureOptions {
    pub field: Field,
    pub size: (u32, u32),
    pub view: View,
    pub ui: bool,
    /// Draw at most `meshes::REDUCED_VERTS_PER_SIDE` vertices per side.
    pub reduced_mesh: bool,
}

/// Frames rendered after the simulation moved to the next time of a sequence, before that
/// time's image is asked for: the move happens after the view's systems, the meshes are
/// rebuilt in the next frame, and the image is asked for in the one after, so that a mesh
/// asset that reaches the renderer a frame late is drawn too.
pub const SETTLE_FRAMES: u32 = 2;

#[derive(Resource)]
struct CaptureState {
    /// Simulated times of the images, ascending; the simulation is at `times[shot]`.
    times: Vec<f64>,
    shot: usize,
    /// Frames since the app started (for the first image) or since the last move.
    frame: u32,
    view: View,
    requested: bool,
    /// The image of `shot` came back (and went to `frames`).
    received: bool,
    /// Where the images go, in order; the receiver is the caller's sink.
    frames: mpsc::SyncSender<RgbImage>,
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

/// Renders `sim` as `opts` says and writes the PNG `out` (atomically).
pub fn capture(sim: Simulation, opts: &CaptureOptions, out: &Path) -> Result<(), String> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{}: cannot create the folder: {e}", dir.display()))?;
    }
    let t = sim.time();
    capture_frames(sim, opts, &[t], |_, img| write_png(out, &img))
}

/// Writes `img` as the PNG `out`, atomically.
pub fn write_png(out: &Path, img: &RgbImage) -> Result<(), String> {
    write_atomic(out, |w| {
        let mut buf = std::io::Cursor::new(Vec::new());
        img.write_to(&mut buf, image::ImageFormat::Png)
            .map_err(std::io::Error::other)?;
        w.write_all(buf.get_ref())
    })
    .map_err(|e| format!("{}: cannot write: {e}", out.display()))
}

/// Renders `sim` at each of the simulated `times` (ascending, none before the simulation's
/// time) as `opts` says, in one app, and hands the images in order to `sink` (with their
/// index), on a thread of its own while the next one renders. The camera is framed once, on
/// the state at `times[0]`. Stops at the first error of the simulation, the renderer or
/// `sink`.
pub fn capture_frames(
    mut sim: Simulation,
    opts: &CaptureOptions,
    times: &[f64],
    mut sink: impl FnMut(usize, RgbImage) -> Result<(), String> + Send,
) -> Result<(), String> {
    check_adapter()?;
    let Some(&first) = times.first() else {
        return Err("no time to capture".into());
    };
    if times.windows(2).any(|w| w[1] < w[0]) || first < sim.time() {
        return Err("the times of the capture must ascend from the simulation's time".into());
    }
    sim.run_to(first)?;
    let outcome = Arc::new(Mutex::new(None));
    let (tx, rx) = mpsc::sync_channel::<RgbImage>(2);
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
            times: times.to_vec(),
            shot: 0,
            frame: 0,
            view: opts.view,
            requested: false,
            received: false,
            frames: tx,
            result: None,
            outcome: outcome.clone(),
        })
        .add_plugins((SimulationPlugin, ViewPlugin, super::tools::ToolsPlugin))
        .add_systems(Update, capture_frame.after(ViewSync));
    if opts.ui {
        app.add_plugins(EguiPlugin::default()).add_plugins(UiPlugin);
    }
    let sunk = std::thread::scope(|scope| {
        let consumer = scope.spawn(move || {
            for (k, img) in rx.into_iter().enumerate() {
                sink(k, img)?;
            }
            Ok::<(), String>(())
        });
        app.run();
        // The sender lives in the world: dropping the app ends the consumer's loop.
        drop(app);
        consumer
            .join()
            .unwrap_or_else(|_| Err("the thread writing the images failed".into()))
    });
    let result = outcome
        .lock()
        .map_err(|_| "the capture thread failed".to_string())?
        .take();
    // The sink's own error says most (the renderer only saw the channel close).
    sunk?;
    result.unwrap_or_else(|| Err("the renderer stopped before the capture".into()))
}

fn capture_frame(
    mut commands: Commands,
    mut state: ResMut<CaptureState>,
    target: Res<CaptureTarget>,
    mut sim: ResMut<Simulation>,
    mut orbit: ResMut<Orbit>,
    mut exit: MessageWriter<AppExit>,
) {
    state.frame += 1;
    if state.shot == 0 && state.frame == 1 {
        view::frame(&sim, &mut orbit, state.view);
    }
    if state.result.is_none() && state.received {
        // The image of this shot is out: move on to the next time, or finish.
        state.shot += 1;
        state.received = false;
        state.requested = false;
        state.frame = 0;
        match state.times.get(state.shot) {
            None => state.result = Some(Ok(())),
            Some(&t) => {
                if let Err(e) = sim.run_to(t) {
                    state.result = Some(Err(e));
                }
            }
        }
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
    let wait = if state.shot == 0 {
        CAPTURE_FRAME
    } else {
        SETTLE_FRAMES
    };
    if state.frame >= wait && !state.requested {
        state.requested = true;
        commands
            .spawn(Screenshot::image(target.image.clone()))
            .observe(receive_image);
    }
    if state.frame > wait + 200 {
        state.result = Some(Err(
            "no image came back from the renderer within 200 frames".into(),
        ));
    }
}

fn receive_image(captured: On<ScreenshotCaptured>, mut state: ResMut<CaptureState>) {
    match captured.image.clone().try_into_dynamic() {
        Ok(img) => {
            if state.frames.send(img.to_rgb8()).is_err() {
                // The sink stopped (its error is the outcome).
                state.result = Some(Err("the images could not be written".into()));
            }
            state.received = true;
        }
        Err(e) => state.result = Some(Err(format!("the captured image cannot be converted: {e}"))),
    }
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

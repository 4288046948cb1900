//! The window's Record button ([`RecordPlugin`], [`Recorder`], [`record_ui`]): records what
//! is on screen — the whole window, panels included — into the clip named in the panel, with
//! `repose record`'s encoders ([`crate::output::clip`]: `.mp4` through ffmpeg, `.gif`, or a
//! folder of PNG frames).
//!
//! Frames are taken at the chosen rate of *simulated* time, so that the clip plays at the
//! simulation's own pace: a frame for each 1/fps s of simulated time that passed, the frame
//! on screen repeated when one displayed frame moved the simulation further than 1/fps,
//! nothing while paused. The frames are encoded on a thread of their own, so the window does
//! not wait for the encoder; Stop finishes the clip once the last frame is in.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};
use std::thread::JoinHandle;

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy_egui::egui;
use image::RgbImage;

use super::sim::{Playback, Simulation};
use crate::output::clip::{ClipSummary, ClipWriter};

/// The Record button's recordings.
pub struct RecordPlugin;

impl Plugin for RecordPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<Recorder>()
            .add_systems(PostUpdate, record_frames);
    }
}

/// What the panel chose and the recording under way.
#[derive(Resource)]
pub struct Recorder {
    /// The clip to write (`.mp4`, `.gif`, or a folder for PNG frames).
    pub path: String,
    /// Frames per second of simulated time.
    pub fps: f64,
    /// Set by the panel: start (true) or stop (false) recording.
    pub wanted: bool,
    /// The last thing to tell: frames so far, the clip written, or an error.
    pub status: String,
    /// Frames to draw before a wanted recording starts: a window's first frames come
    /// before its pipelines are compiled and show no 3D view (`repose gui --record` waits
    /// [`WARM_UP_FRAMES`]; the button, pressed later, none).
    pub warm_up: u32,
    /// Start playing when the recording starts (`repose gui --play --record`).
    pub play_on_start: bool,
    active: Option<Active>,
}

/// Frames a recording started with the window waits for. Without it, the teaching scene
/// recorded from the start on lavapipe had a black 3D view in all its 6 frames (taken in
/// the window's first 2 s); with 20 frames (about 10 s there) the view is drawn from the
/// first frame of the clip (checked by eye, docs/rendering.md).
pub const WARM_UP_FRAMES: u32 = 20;

impl Default for Recorder {
    fn default() -> Self {
        Recorder {
            path: "clips/repose.gif".into(),
            fps: 10.0,
            wanted: false,
            status: String::new(),
            warm_up: 0,
            play_on_start: false,
            active: None,
        }
    }
}

impl Recorder {
    /// Whether a recording is under way (or finishing).
    pub fn is_recording(&self) -> bool {
        self.active.is_some()
    }
}

struct Active {
    /// Frames and how many times each is repeated, to the encoding thread.
    frames: Option<mpsc::Sender<(RgbImage, usize)>>,
    encoder: Option<JoinHandle<Result<ClipSummary, String>>>,
    /// Screenshots asked for whose image has not come back.
    in_flight: Arc<AtomicUsize>,
    /// Frames sent (repeats counted).
    sent: usize,
    /// Simulated time of the next frame.
    next_t: f64,
    /// Simulated time seen last (a reset goes back).
    last_t: f64,
}

impl Drop for Active {
    /// The app closing while recording (the window closed): the frames so far make the clip.
    fn drop(&mut self) {
        self.frames = None;
        if let Some(h) = self.encoder.take() {
            let _ = h.join();
        }
    }
}

/// How many frames are due when the simulation is at `t` and the next frame is at
/// `next_t`, at `fps` frames per second of simulated time: the count (0 if `t` is before
/// `next_t`) and the time of the frame after them. Within 1e-9 of a frame counts as on it.
pub fn frames_due(next_t: f64, t: f64, fps: f64) -> (usize, f64) {
    let passed = (t - next_t) * fps;
    if passed < -1e-9 {
        return (0, next_t);
    }
    let n = (passed + 1e-9).floor() as usize + 1;
    (n, next_t + n as f64 / fps)
}

fn start(rec: &Recorder, t: f64) -> Result<Active, String> {
    let path = PathBuf::from(rec.path.trim());
    let mut writer = ClipWriter::create(&path, rec.fps)?;
    let (tx, rx) = mpsc::channel::<(RgbImage, usize)>();
    let encoder = std::thread::spawn(move || {
        for (img, repeat) in rx {
            for _ in 0..repeat {
                writer.push(&img)?;
            }
        }
        writer.finish()
    });
    Ok(Active {
        frames: Some(tx),
        encoder: Some(encoder),
        in_flight: Arc::new(AtomicUsize::new(0)),
        sent: 0,
        next_t: t,
        last_t: t,
    })
}

/// Starts and stops recordings as the panel asks, and asks for the window's image whenever
/// frames are due. Runs after the view has drawn the state (`PostUpdate`).
fn record_frames(
    mut commands: Commands,
    mut rec: ResMut<Recorder>,
    sim: Res<Simulation>,
    mut play: ResMut<Playback>,
) {
    let t = sim.time();
    if rec.wanted && rec.active.is_none() && rec.warm_up > 0 {
        rec.warm_up -= 1;
        rec.status = "waiting for the view to be drawn".into();
        return;
    }
    if rec.wanted && rec.active.is_none() {
        match start(&rec, t) {
            Ok(a) => {
                rec.active = Some(a);
                rec.status = "recording".into();
                if std::mem::take(&mut rec.play_on_start) && sim.error.is_none() {
                    play.playing = true;
                }
            }
            Err(e) => {
                // In the panel, and on standard error for `repose gui --record`.
                eprintln!("error: {e}");
                rec.wanted = false;
                rec.status = e;
            }
        }
    }
    let fps = rec.fps;
    let wanted = rec.wanted;
    let Some(a) = rec.active.as_mut() else {
        return;
    };
    if wanted && a.frames.is_some() {
        if t < a.last_t {
            // Reset: the clip goes on from the new time.
            a.next_t = t;
        }
        a.last_t = t;
        let (n, next) = frames_due(a.next_t, t, fps);
        if n > 0
            && let Some(tx) = a.frames.clone()
        {
            a.next_t = next;
            a.sent += n;
            a.in_flight.fetch_add(1, Ordering::SeqCst);
            let in_flight = a.in_flight.clone();
            commands.spawn(Screenshot::primary_window()).observe(
                move |captured: On<ScreenshotCaptured>| {
                    if let Ok(img) = captured.image.clone().try_into_dynamic() {
                        // A send fails only when the encoder stopped on an error (shown at
                        // the end).
                        let _ = tx.send((img.to_rgb8(), n));
                    }
                    in_flight.fetch_sub(1, Ordering::SeqCst);
                },
            );
        }
        let status = format!("recording: {} frames, t = {t:.3} s", a.sent);
        rec.status = status;
        return;
    }
    // Stopping: once every image asked for is in, close the queue; once the encoder is
    // through, say what was written.
    if a.in_flight.load(Ordering::SeqCst) == 0 {
        a.frames = None;
    }
    if a.frames.is_some() || !a.encoder.as_ref().is_some_and(|h| h.is_finished()) {
        rec.status = "finishing the clip…".into();
        return;
    }
    let result = a
        .encoder
        .take()
        .map(|h| {
            h.join()
                .unwrap_or_else(|_| Err("the encoding thread failed".into()))
        })
        .unwrap_or_else(|| Err("no encoder".into()));
    rec.active = None;
    rec.status = match result {
        Ok(s) => format!(
            "wrote {} ({} frames, {}x{})",
            s.path.display(),
            s.frames,
            s.size.0,
            s.size.1
        ),
        Err(e) => format!("error: {e}"),
    };
}

/// The Record section of the panel: the clip's name, the rate, the button, the status.
pub fn record_ui(ui: &mut egui::Ui, rec: &mut Recorder) {
    let busy = rec.is_recording();
    ui.add_enabled_ui(!busy, |ui| {
        ui.horizontal(|ui| {
            ui.label("clip");
            ui.text_edit_singleline(&mut rec.path)
                .on_hover_text("FILE.mp4 (needs ffmpeg), FILE.gif, or a folder for PNG frames");
        });
        ui.add(
            egui::DragValue::new(&mut rec.fps)
                .range(0.1..=120.0)
                .speed(0.5)
                .suffix(" frames per simulated second"),
        );
    });
    let label = if rec.wanted { "■ Stop" } else { "● Record" };
    if ui
        .add_enabled(!busy || rec.wanted, egui::Button::new(label))
        .on_hover_text(
            "records the window while the simulation plays: a frame per 1/fps s of \
             simulated time",
        )
        .clicked()
    {
        rec.wanted = !rec.wanted;
    }
    if !rec.status.is_empty() {
        ui.label(&rec.status);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_follow_simulated_time_and_repeat_over_a_long_step() {
        // At the next frame's time: one frame.
        assert_eq!(frames_due(0.0, 0.0, 10.0), (1, 0.1));
        // Before it: none.
        assert_eq!(frames_due(0.1, 0.05, 10.0), (0, 0.1));
        // One displayed frame moved from 0.1 to 0.35 s at 10 fps: the frames of 0.1, 0.2
        // and 0.3 are due (the one on screen, three times); the next is at 0.4.
        let (n, next) = frames_due(0.1, 0.35, 10.0);
        assert_eq!(n, 3);
        assert!((next - 0.4).abs() < 1e-12);
        // Rounding: 0.1 + 0.2 is a hair above 0.3.
        assert_eq!(frames_due(0.3, 0.1 + 0.2, 10.0).0, 1);
    }
}

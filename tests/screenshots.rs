//! Screenshot regression: scenes rendered headless by `repose screenshot` (Bevy into an
//! image, no window; on a CPU-only machine through Mesa's lavapipe) and compared with the
//! approved images in `tests/golden/`.
//!
//! Tolerance, from measured run-to-run differences: repeated renders here were identical
//! byte for byte (0 differing pixels, maximum channel difference 0). A pixel counts as
//! different when a channel differs by more than [`PIXEL_TOL`] (room for rounding in another
//! Mesa or LLVM build); an image matches when at most [`FRACTION_TOL`] of its pixels differ.
//! On a mismatch the test writes `NAME.actual.png` and `NAME.diff.png` next to the golden
//! image and says where. `UPDATE_GOLDEN=1 cargo test --release --test screenshots` rewrites
//! the golden images.
//!
//! Without a Vulkan adapter the tests say that they were skipped and why; under CI
//! (`CI` set) they fail instead, so that they are never skipped there.
#![cfg(feature = "gui")]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{scene_path, skip};
use image::{Rgb, RgbImage};

/// Largest channel difference that does not count a pixel as different.
const PIXEL_TOL: u8 = 2;
/// Largest fraction of different pixels in a matching image.
const FRACTION_TOL: f64 = 1e-3;

/// The golden images: name, scene, arguments of `repose screenshot`.
const CASES: &[(&str, &str, &[&str])] = &[
    (
        "rp1d-test1-thickness",
        "test1-parabola-45.ron",
        &[
            "--at",
            "0.3",
            "--field",
            "thickness",
            "--view",
            "closeup",
            "--size",
            "480x320",
        ],
    ),
    (
        "rp1d-teaching-threshold-side",
        "teaching-rear-threshold.ron",
        &[
            "--at",
            "0.3",
            "--field",
            "threshold",
            "--view",
            "side",
            "--size",
            "480x320",
        ],
    ),
    (
        "rp2d-test5-jacobian",
        "test5-parabola-45-2d.ron",
        &["--at", "0.2", "--field", "jacobian", "--size", "480x320"],
    ),
    (
        "rp2d-test6-threshold-top",
        "test6-cap-20-2d.ron",
        &[
            "--at",
            "0.05",
            "--field",
            "threshold",
            "--view",
            "top",
            "--size",
            "480x320",
        ],
    ),
    (
        "ui-test1",
        "test1-parabola-45.ron",
        &[
            "--at", "0.3", "--ui", "--view", "closeup", "--size", "800x500",
        ],
    ),
    (
        "curv1d-test3-thickness-side",
        "test3-bend-15-45.ron",
        &[
            "--at",
            "2.0",
            "--set",
            "cells=3500",
            "--field",
            "thickness",
            "--view",
            "side",
            "--size",
            "480x320",
        ],
    ),
    (
        "general2d-test8-analytic-speed",
        "test8-gray99-analytic.ron",
        &["--at", "0.5", "--field", "speed", "--size", "480x320"],
    ),
    (
        "rp2d-poured-cone-side",
        "lessons/pour-cone.ron",
        &[
            "--at",
            "6.0",
            "--field",
            "thickness",
            "--view",
            "side",
            "--size",
            "480x320",
        ],
    ),
    (
        "compare-teaching-threshold",
        "teaching-rear-threshold.ron",
        &[
            "--at",
            "0.3",
            "--field",
            "threshold",
            "--compare",
            "correction=NC",
            "--size",
            "480x320",
        ],
    ),
];

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("golden")
}

/// Whether rendering is possible here; prints why not, and fails under CI.
fn can_render() -> bool {
    match repose::app::capture::check_adapter() {
        Ok(()) => true,
        Err(why) => {
            skip(&format!("no renderer for the screenshot tests: {why}"));
            false
        }
    }
}

fn render(scene: &str, args: &[&str], out: &Path) -> RgbImage {
    let xdg = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_repose"))
        .arg("screenshot")
        .arg(scene_path(scene))
        .args(args)
        .arg("--out")
        .arg(out)
        .env("XDG_RUNTIME_DIR", xdg.path())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "repose screenshot {scene} {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    image::open(out).unwrap().to_rgb8()
}

/// (fraction of differing pixels, maximum channel difference, diff image).
fn compare(a: &RgbImage, b: &RgbImage) -> (f64, u8, RgbImage) {
    assert_eq!(a.dimensions(), b.dimensions(), "image sizes differ");
    let mut diff = RgbImage::new(a.width(), a.height());
    let (mut n, mut max) = (0usize, 0u8);
    for (x, y, pa) in a.enumerate_pixels() {
        let pb = b.get_pixel(x, y);
        let d = (0..3).map(|c| pa[c].abs_diff(pb[c])).max().unwrap();
        max = max.max(d);
        if d > PIXEL_TOL {
            n += 1;
            diff.put_pixel(x, y, Rgb([255, 0, 0]));
        } else {
            let g = pa[0] / 3 + pa[1] / 3 + pa[2] / 3;
            diff.put_pixel(x, y, Rgb([g / 2 + 100, g / 2 + 100, g / 2 + 100]));
        }
    }
    (n as f64 / (a.width() * a.height()) as f64, max, diff)
}

fn matches(fraction: f64) -> bool {
    fraction <= FRACTION_TOL
}

#[test]
fn golden_images() {
    if !can_render() {
        return;
    }
    let update = std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v == "1");
    let dir = golden_dir();
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for (name, scene, args) in CASES {
        let actual_path = tmp.path().join(format!("{name}.png"));
        let actual = render(scene, args, &actual_path);
        let golden_path = dir.join(format!("{name}.png"));
        if update || !golden_path.exists() {
            assert!(
                update,
                "{}: no golden image; run with UPDATE_GOLDEN=1 to create it",
                golden_path.display()
            );
            std::fs::copy(&actual_path, &golden_path).unwrap();
            eprintln!("updated {}", golden_path.display());
            continue;
        }
        let golden = image::open(&golden_path).unwrap().to_rgb8();
        let (fraction, max, diff) = compare(&golden, &actual);
        eprintln!(
            "{name}: {:.4} % pixels differ, max channel difference {max}",
            100.0 * fraction
        );
        if !matches(fraction) {
            let a = dir.join(format!("{name}.actual.png"));
            let d = dir.join(format!("{name}.diff.png"));
            std::fs::copy(&actual_path, &a).unwrap();
            diff.save(&d).unwrap();
            failures.push(format!(
                "{name}: {:.3} % of pixels differ (tolerance {:.3} %), max channel difference {max}; see {} and {}",
                100.0 * fraction,
                100.0 * FRACTION_TOL,
                a.display(),
                d.display()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "screenshots differ from the golden images:\n{}",
        failures.join("\n")
    );
}

#[test]
fn the_comparison_catches_a_moved_mass_and_a_changed_colour_map() {
    if !can_render() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    // The teaching scene from the side at time `at`, coloured by `field`.
    let shot = |at: &str, field: &str, name: &str| {
        let args = [
            "--at", at, "--field", field, "--view", "side", "--size", "480x320",
        ];
        render("teaching-rear-threshold.ron", &args, &tmp.path().join(name))
    };
    let a = shot("0.3", "threshold", "a.png");
    for (what, other, must_match) in [
        ("run to run", shot("0.3", "threshold", "a2.png"), true),
        (
            "moved mass (20 ms later)",
            shot("0.32", "threshold", "b.png"),
            false,
        ),
        (
            "other colour map (speed)",
            shot("0.3", "speed", "c.png"),
            false,
        ),
    ] {
        let (f, max, _) = compare(&a, &other);
        eprintln!(
            "{what}: {:.4} % pixels differ, max channel difference {max}",
            100.0 * f
        );
        assert_eq!(
            matches(f),
            must_match,
            "{what}: {:.4} % of pixels differ",
            100.0 * f
        );
    }
}

/// The scene of the recorded clips whose last frame is checked against a screenshot (Test 5:
/// its material frames the overview alike at 0 and 0.2 s).
const CLIP_SCENE: &str = "test5-parabola-45-2d.ron";

/// The pour lesson, recorded too (issue 15: "a recorded clip of a pour"): a clip frames its
/// camera once, on the state at its first time (here an empty table), so its last frame is
/// not a screenshot's at 0.2 s, framed on the pile then; its frames and size are checked.
const POUR_SCENE: &str = "lessons/pour-cone.ron";

/// `repose record SCENE ARGS --out OUT` with `path` as the PATH (None: this one's).
fn record(scene: &Path, args: &[&str], out: &Path, path: Option<&str>) -> std::process::Output {
    let xdg = tempfile::tempdir().unwrap();
    let mut c = Command::new(env!("CARGO_BIN_EXE_repose"));
    c.arg("record")
        .arg(scene)
        .args(args)
        .arg("--out")
        .arg(out)
        .env("XDG_RUNTIME_DIR", xdg.path());
    if let Some(p) = path {
        c.env("PATH", p);
    }
    c.output().unwrap()
}

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(program).is_file()))
}

/// Files in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

/// A clip of `scene` from 0 to 0.2 s at 10 frames a second, 160 × 120: three frames, each
/// the state at its time (the last one matches `repose screenshot --at 0.2` within the
/// golden images' tolerance; a frame late or early would be the mass 0.1 s away, which the
/// comparison catches at 20 ms), as PNG frames, as a GIF and, where ffmpeg is, as an MP4.
fn check_clip(scene: &Path, against_screenshot: bool) {
    let tmp = tempfile::tempdir().unwrap();
    let args = [
        "--from", "0", "--to", "0.2", "--fps", "10", "--size", "160x120",
    ];
    let frames = tmp.path().join("frames");
    let o = record(scene, &args, &frames, None);
    assert!(
        o.status.success(),
        "record failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("frame 3/3"),
        "no progress line"
    );
    assert_eq!(
        listing(&frames),
        ["frame-00000.png", "frame-00001.png", "frame-00002.png"]
    );
    let last = image::open(frames.join("frame-00002.png"))
        .unwrap()
        .to_rgb8();
    assert_eq!(last.dimensions(), (160, 120));
    let first = image::open(frames.join("frame-00000.png"))
        .unwrap()
        .to_rgb8();
    assert!(!matches(compare(&first, &last).0), "the frames do not move");
    if against_screenshot {
        check_last_frame(scene, &last, tmp.path());
    }
    check_encoded(scene, &args, tmp.path());
}

/// The last frame of a clip to 0.2 s against `repose screenshot --at 0.2`.
fn check_last_frame(scene: &Path, last: &image::RgbImage, tmp: &Path) {
    let shot = render(
        scene.to_str().unwrap(),
        &["--at", "0.2", "--size", "160x120"],
        &tmp.join("shot.png"),
    );
    let (f, max, _) = compare(&shot, last);
    eprintln!(
        "last frame vs screenshot: {:.4} % pixels differ, max {max}",
        100.0 * f
    );
    assert!(
        matches(f),
        "the last frame is not the state at 0.2 s: {:.3} % differ",
        100.0 * f
    );
}

/// The same clip as a GIF (decoded: its size and three frames of 1/10 s) and, where ffmpeg
/// and ffprobe are, as an MP4.
fn check_encoded(scene: &Path, args: &[&str], tmp: &Path) {
    let gif_path = tmp.join("clip.gif");
    let o = record(scene, args, &gif_path, None);
    assert!(
        o.status.success(),
        "record failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut dec = gif::Decoder::new(std::fs::File::open(&gif_path).unwrap()).unwrap();
    assert_eq!((dec.width(), dec.height()), (160, 120));
    let mut delays = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        delays.push(f.delay);
    }
    assert_eq!(delays, [10, 10, 10], "three frames of 1/10 s");

    if on_path("ffmpeg") && on_path("ffprobe") {
        let mp4 = tmp.join("clip.mp4");
        let o = record(scene, args, &mp4, None);
        assert!(
            o.status.success(),
            "record failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let p = Command::new("ffprobe")
            .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
            .args([
                "-show_entries",
                "stream=width,height,nb_read_frames,pix_fmt",
            ])
            .args(["-of", "csv=p=0"])
            .arg(&mp4)
            .output()
            .unwrap();
        assert_eq!(
            String::from_utf8_lossy(&p.stdout).trim(),
            "160,120,yuv420p,3"
        );
    } else {
        skip("no ffmpeg/ffprobe on the PATH: the MP4 is not checked (apt-get install ffmpeg)");
    }
    let left = listing(tmp);
    assert!(left.iter().all(|n| !n.contains("partial")), "{left:?}");
}

#[test]
fn a_recorded_clip_has_its_frames_at_their_times() {
    if !can_render() {
        return;
    }
    check_clip(&scene_path(CLIP_SCENE), true);
}

#[test]
fn a_recorded_pour_has_its_frames_and_size() {
    if !can_render() {
        return;
    }
    check_clip(&scene_path(POUR_SCENE), false);
}

#[test]
fn a_failing_ffmpeg_is_reported_with_its_message_and_leaves_no_clip() {
    if !can_render() {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let bin = tmp.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let fake = bin.join("ffmpeg");
    std::fs::write(
        &fake,
        "#!/bin/sh\necho 'Unknown encoder libx264' >&2\nexit 1\n",
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:/usr/bin:/bin", bin.display());
    let out = tmp.path().join("clip.mp4");
    let args = ["--to", "0.1", "--size", "64x48"];
    let o = record(&scene_path(CLIP_SCENE), &args, &out, Some(&path));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("ffmpeg failed") && err.contains("Unknown encoder libx264"),
        "{err}"
    );
    assert_eq!(listing(tmp.path()), ["bin"]);
}

#[test]
fn bad_record_input_fails_clearly_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("file"), "x").unwrap();
    let scene = scene_path(CLIP_SCENE);
    let gif = tmp.path().join("c.gif");
    let cases: &[(&[&str], PathBuf, &str)] = &[
        (
            &["--from", "1", "--to", "0.5"],
            gif.clone(),
            "--to: expected a time ≥ the start time 1",
        ),
        (
            &["--to", "1", "--fps", "0"],
            gif.clone(),
            "--fps: expected a number of frames per second > 0",
        ),
        (
            &["--to", "1", "--fps", "-5"],
            gif.clone(),
            "--fps: expected",
        ),
        (
            &["--to", "1"],
            tmp.path().join("c.avi"),
            "unknown kind of clip '.avi'",
        ),
        (
            &["--to", "1"],
            tmp.path().join("file").join("c.gif"),
            "cannot",
        ),
        (
            &["--to", "1", "--view", "sideways"],
            gif.clone(),
            "--view: expected overview, side, top, closeup or opening",
        ),
    ];
    for (args, out, expected) in cases {
        let o = record(&scene, args, out, None);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(expected),
            "{args:?}: expected '{expected}' in: {err}"
        );
    }
    // An MP4 without ffmpeg says what to do.
    let o = record(
        &scene,
        &["--to", "1"],
        &tmp.path().join("c.mp4"),
        Some("/nonexistent"),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("needs ffmpeg, which is not on the PATH"),
        "{err}"
    );
    assert_eq!(listing(tmp.path()), ["file"]);
}

/// Screenshots of the sandbox's tools in use, for docs/sandbox.md (not compared: run with
/// `cargo test --release --test screenshots -- --ignored sandbox_tools`): the whole app with
/// its panels after a live pour, a raised and a lowered bed, a scoop removed, a tilt, and
/// the protractor's reading, written to `docs/screenshots/`.
#[test]
#[ignore]
fn sandbox_tools() {
    use repose::app::camera::View;
    use repose::app::capture::{CaptureOptions, capture};
    use repose::app::meshes::Field;
    use repose::app::sandbox::Tool;
    use repose::app::sim::{Playback, Simulation};
    if !can_render() {
        return;
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/screenshots");
    let shot = |sim: Simulation, name: &str, field: Field, view: View| {
        let opts = CaptureOptions {
            field,
            size: (1200, 1000),
            view,
            ui: true,
            reduced_mesh: false,
        };
        capture(sim, &opts, &dir.join(format!("{name}.png")))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    };
    let load = |name: &str, compare: Option<&[String]>| {
        let l = repose::scene::LoadedScene::load(&scene_path(name)).unwrap();
        Simulation::new(l, compare).unwrap()
    };
    // Pour: the lesson's own source, J beside NC, at t = 6 s (the pour ended at 4 s).
    let nc = ["correction=NC".to_string()];
    let mut sim = load("lessons/pour-cone.ron", Some(&nc));
    sim.sandbox.tool = Tool::Pour;
    sim.run_to(6.0).unwrap();
    shot(sim, "sandbox-pour-compare", Field::Threshold, View::Closeup);
    // Pour live with the tool, off centre, on the tilt lesson's plane.
    let mut sim = load("lessons/tilt-pile.ron", None);
    sim.sandbox.tool = Tool::Pour;
    sim.sandbox.pour_rate = 0.002;
    sim.start_pour(&mut Playback::default(), (-0.8, 0.2));
    sim.run_to(2.0).unwrap();
    sim.stop_pour();
    sim.run_to(3.0).unwrap();
    shot(sim, "sandbox-pour-live", Field::Thickness, View::Overview);
    // Sculpt: a bump raised and a trench lowered beside the mound, then a scoop removed.
    let mut sim = load("lessons/tilt-pile.ron", None);
    sim.sandbox.tool = Tool::Raise;
    sim.sandbox.brush_radius = 0.25;
    sim.sandbox.brush_strength = 0.1;
    sim.begin_stroke();
    sim.brush((-0.6, 0.0), 1.0);
    sim.sandbox.tool = Tool::Lower;
    sim.begin_stroke();
    for y in [-0.3, -0.15, 0.0, 0.15, 0.3] {
        sim.brush((-1.1, y), 0.5);
    }
    sim.sandbox.tool = Tool::Remove;
    sim.sandbox.brush_radius = 0.1;
    sim.begin_stroke();
    sim.brush((0.5, 0.0), 1.0);
    shot(sim, "sandbox-sculpt", Field::Thickness, View::Overview);
    // Tilt: the mound's plane raised from 10° to 18° (below its threshold: grey, at rest)
    // and to 24° (past it: green, sliding).
    for (theta, name) in [(18.0, "sandbox-tilt-18"), (24.0, "sandbox-tilt-24")] {
        let mut sim = load("lessons/tilt-pile.ron", None);
        sim.tilt(theta);
        sim.run_to(0.3).unwrap();
        shot(sim, name, Field::Threshold, View::Overview);
    }
    // Protractor: the flank of the poured cone, apex to toe along the centre line.
    let mut sim = load("lessons/pour-cone.ron", None);
    sim.run_to(6.0).unwrap();
    sim.sandbox.tool = Tool::Protractor;
    sim.sandbox.points = vec![(0.12, 0.0), (0.02, 0.0)];
    shot(sim, "sandbox-protractor", Field::Threshold, View::Closeup);
}

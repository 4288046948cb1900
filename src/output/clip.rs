//! Clips (`repose record` and the window's Record button): a sequence of RGB frames of one
//! size encoded as an MP4 (H.264, yuv420p, through `ffmpeg` on the PATH), an animated GIF
//! (the `gif` crate, each frame quantised to 256 colours of its own by NeuQuant) or a
//! folder of PNG frames (`frame-00000.png`, …), chosen by the name of the output
//! ([`ClipKind::of`]). Nothing appears under the final name until the clip is complete: the
//! frames go to a temporary name beside it, renamed into place by [`ClipWriter::finish`];
//! a writer dropped unfinished (an error, an interrupted recording) removes it.

use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

use image::RgbImage;

/// How a clip is written, from its name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClipKind {
    /// `.mp4`: H.264 through ffmpeg.
    Mp4,
    /// `.gif`: an animated GIF, looping.
    Gif,
    /// A name without an extension, or an existing folder: PNG frames in that folder.
    Frames,
}

impl ClipKind {
    /// The kind of clip `path` names, or what was expected.
    pub fn of(path: &Path) -> Result<ClipKind, String> {
        if path.is_dir() {
            return Ok(ClipKind::Frames);
        }
        match path.extension().and_then(|e| e.to_str()) {
            None => Ok(ClipKind::Frames),
            Some(e) if e.eq_ignore_ascii_case("mp4") => Ok(ClipKind::Mp4),
            Some(e) if e.eq_ignore_ascii_case("gif") => Ok(ClipKind::Gif),
            Some(e) => Err(format!(
                "{}: unknown kind of clip '.{e}': expected a .mp4 file (needs ffmpeg), a .gif \
                 file, or a folder for PNG frames (a name without an extension)",
                path.display()
            )),
        }
    }
}

/// The `ffmpeg` on the PATH, if any.
pub fn ffmpeg() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ffmpeg"))
        .find(|p| p.is_file())
}

/// What a finished clip holds.
#[derive(Clone, Debug, PartialEq)]
pub struct ClipSummary {
    pub path: PathBuf,
    pub kind: ClipKind,
    pub frames: usize,
    /// Size of the frames, pixels (the first frame's; later ones are scaled to it).
    pub size: (u32, u32),
}

enum Sink {
    /// Nothing written yet: the encoder starts with the first frame, which gives the size.
    Pending,
    Gif(Box<gif::Encoder<BufWriter<File>>>),
    Ffmpeg {
        child: Child,
        stdin: Option<ChildStdin>,
        /// ffmpeg's standard error, read on a thread so that a full pipe cannot stall it.
        stderr: Option<std::thread::JoinHandle<String>>,
    },
    Frames,
}

/// Writes a clip frame by frame: [`ClipWriter::create`], [`ClipWriter::push`] each frame,
/// [`ClipWriter::finish`].
pub struct ClipWriter {
    path: PathBuf,
    kind: ClipKind,
    /// Where the frames go until `finish` (a file, or a folder for PNG frames).
    tmp: PathBuf,
    fps: f64,
    size: Option<(u32, u32)>,
    frames: usize,
    sink: Sink,
    finished: bool,
}

impl ClipWriter {
    /// A clip at `path` (its kind from the name) of `fps` frames per second. Checks what it
    /// can before any frame: the kind, ffmpeg for an MP4, and that the folder can be written.
    pub fn create(path: &Path, fps: f64) -> Result<ClipWriter, String> {
        if !(fps > 0.0 && fps.is_finite()) {
            return Err(format!(
                "frames per second: expected a number > 0, found {fps}"
            ));
        }
        let kind = ClipKind::of(path)?;
        if kind == ClipKind::Mp4 && ffmpeg().is_none() {
            return Err(format!(
                "{}: an MP4 needs ffmpeg, which is not on the PATH: install it \
                 (`apt-get install ffmpeg`), or record a .gif or a folder of PNG frames",
                path.display()
            ));
        }
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| format!("{}: expected a file or folder name", path.display()))?;
        if kind == ClipKind::Frames && path.exists() && !holds_only_frames(path) {
            return Err(format!(
                "{}: the folder holds files other than frame-NNNNN.png: choose a new or an \
                 empty folder",
                path.display()
            ));
        }
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("{}: cannot create the folder: {e}", dir.display()))?;
        }
        let tmp = path.with_file_name(format!(".{name}.partial"));
        let cannot = |e: std::io::Error| format!("{}: cannot write: {e}", tmp.display());
        remove(&tmp);
        match kind {
            ClipKind::Frames => std::fs::create_dir(&tmp).map_err(cannot)?,
            // Created now, so that an unwritable place fails before any rendering.
            _ => drop(File::create(&tmp).map_err(cannot)?),
        }
        Ok(ClipWriter {
            path: path.to_path_buf(),
            kind,
            tmp,
            fps,
            size: None,
            frames: 0,
            sink: Sink::Pending,
            finished: false,
        })
    }

    pub fn kind(&self) -> ClipKind {
        self.kind
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Appends a frame. A frame of another size than the first is scaled to it (a window
    /// resized while recording).
    pub fn push(&mut self, frame: &RgbImage) -> Result<(), String> {
        let size = *self.size.get_or_insert(frame.dimensions());
        let scaled;
        let frame = if frame.dimensions() == size {
            frame
        } else {
            scaled = image::imageops::resize(
                frame,
                size.0,
                size.1,
                image::imageops::FilterType::Triangle,
            );
            &scaled
        };
        if matches!(self.sink, Sink::Pending) {
            self.sink = self.start(size)?;
        }
        let k = self.frames;
        let tmp = self.tmp.clone();
        match &mut self.sink {
            Sink::Pending => unreachable!("started above"),
            Sink::Gif(enc) => {
                let (w, h) = gif_size(size)?;
                let mut f = gif::Frame::from_rgb_speed(w, h, frame.as_raw(), GIF_SPEED);
                f.delay = gif_delay(self.fps);
                enc.write_frame(&f)
                    .map_err(|e| format!("{}: cannot write the GIF: {e}", tmp.display()))?;
            }
            Sink::Ffmpeg { stdin, .. } => {
                let ok = stdin
                    .as_mut()
                    .is_some_and(|s| s.write_all(frame.as_raw()).is_ok());
                if !ok {
                    // ffmpeg stopped: its exit status and message say why.
                    return Err(self.ffmpeg_failure());
                }
            }
            Sink::Frames => {
                let p = tmp.join(frame_name(k));
                frame
                    .save_with_format(&p, image::ImageFormat::Png)
                    .map_err(|e| format!("{}: cannot write: {e}", p.display()))?;
            }
        }
        self.frames += 1;
        Ok(())
    }

    fn start(&self, (w, h): (u32, u32)) -> Result<Sink, String> {
        let cannot = |e: std::io::Error| format!("{}: cannot write: {e}", self.tmp.display());
        match self.kind {
            ClipKind::Frames => Ok(Sink::Frames),
            ClipKind::Gif => {
                let (gw, gh) = gif_size((w, h))?;
                let f = BufWriter::new(File::create(&self.tmp).map_err(cannot)?);
                let gif_error = |e: gif::EncodingError| {
                    format!("{}: cannot write the GIF: {e}", self.tmp.display())
                };
                let mut enc = gif::Encoder::new(f, gw, gh, &[]).map_err(gif_error)?;
                enc.set_repeat(gif::Repeat::Infinite).map_err(gif_error)?;
                Ok(Sink::Gif(Box::new(enc)))
            }
            ClipKind::Mp4 => {
                let ffmpeg = ffmpeg().ok_or("ffmpeg is no longer on the PATH")?;
                let mut child = Command::new(ffmpeg)
                    .args(["-hide_banner", "-loglevel", "error", "-y"])
                    .args(["-f", "rawvideo", "-pix_fmt", "rgb24"])
                    .args([
                        "-s",
                        &format!("{w}x{h}"),
                        "-framerate",
                        &self.fps.to_string(),
                    ])
                    .args(["-i", "-"])
                    // H.264 in yuv420p wants even sizes: pad an odd one by a pixel.
                    .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
                    .args(["-c:v", "libx264", "-pix_fmt", "yuv420p", "-f", "mp4"])
                    .arg(&self.tmp)
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .map_err(|e| format!("ffmpeg cannot be started: {e}"))?;
                let stdin = child.stdin.take();
                let stderr = child.stderr.take().map(|mut e| {
                    std::thread::spawn(move || {
                        let mut s = String::new();
                        let _ = e.read_to_string(&mut s);
                        s
                    })
                });
                Ok(Sink::Ffmpeg {
                    child,
                    stdin,
                    stderr,
                })
            }
        }
    }

    /// Waits for ffmpeg and says how it failed (or that it stopped reading).
    fn ffmpeg_failure(&mut self) -> String {
        let Sink::Ffmpeg {
            child,
            stdin,
            stderr,
        } = &mut self.sink
        else {
            return "ffmpeg is not running".into();
        };
        drop(stdin.take());
        let status = child.wait();
        let message = stderr
            .take()
            .and_then(|h| h.join().ok())
            .unwrap_or_default();
        format!(
            "ffmpeg failed ({}): {}",
            status.map_or_else(|e| e.to_string(), |s| s.to_string()),
            message.trim()
        )
    }

    /// Completes the clip and moves it to its name (replacing a clip there). A clip needs at
    /// least one frame.
    pub fn finish(mut self) -> Result<ClipSummary, String> {
        let size = self
            .size
            .ok_or_else(|| format!("{}: no frame was recorded", self.path.display()))?;
        let tmp = self.tmp.clone();
        match std::mem::replace(&mut self.sink, Sink::Pending) {
            Sink::Pending => unreachable!("a frame was written"),
            Sink::Gif(enc) => {
                let f = enc
                    .into_inner()
                    .map_err(|e| format!("{}: cannot finish the GIF: {e}", tmp.display()))?;
                f.into_inner()
                    .map_err(|e| e.into_error())
                    .and_then(|f| f.sync_all())
                    .map_err(|e| format!("{}: cannot write: {e}", tmp.display()))?;
            }
            Sink::Ffmpeg {
                mut child,
                stdin,
                stderr,
            } => {
                drop(stdin);
                let status = child
                    .wait()
                    .map_err(|e| format!("ffmpeg did not finish: {e}"))?;
                let message = stderr.and_then(|h| h.join().ok()).unwrap_or_default();
                if !status.success() {
                    return Err(format!("ffmpeg failed ({status}): {}", message.trim()));
                }
            }
            Sink::Frames => {}
        }
        if self.kind == ClipKind::Frames && self.path.exists() {
            // A previous clip's frames (`create` checked that nothing else is there).
            std::fs::remove_dir_all(&self.path)
                .map_err(|e| format!("{}: cannot replace: {e}", self.path.display()))?;
        }
        std::fs::rename(&tmp, &self.path)
            .map_err(|e| format!("{}: cannot write: {e}", self.path.display()))?;
        self.finished = true;
        Ok(ClipSummary {
            path: self.path.clone(),
            kind: self.kind,
            frames: self.frames,
            size,
        })
    }
}

impl Drop for ClipWriter {
    fn drop(&mut self) {
        if self.finished {
            return;
        }
        if let Sink::Ffmpeg { child, stdin, .. } = &mut self.sink {
            drop(stdin.take());
            let _ = child.kill();
            let _ = child.wait();
        }
        self.sink = Sink::Pending;
        remove(&self.tmp);
    }
}

/// NeuQuant's sampling of the pixels, 1 (best) to 30 (fastest): 10, the gif crate's
/// suggestion for animations.
const GIF_SPEED: i32 = 10;

/// A GIF's frame delay, in its hundredths of a second, for `fps` frames a second (rounded:
/// 30 fps plays at 33⅓, 25 fps exactly).
pub fn gif_delay(fps: f64) -> u16 {
    (100.0 / fps).round().clamp(1.0, u16::MAX as f64) as u16
}

fn gif_size((w, h): (u32, u32)) -> Result<(u16, u16), String> {
    match (u16::try_from(w), u16::try_from(h)) {
        (Ok(w), Ok(h)) => Ok((w, h)),
        _ => Err(format!(
            "a GIF is at most 65535 pixels a side, not {w} × {h}"
        )),
    }
}

/// The name of frame `k` in a folder of PNG frames.
pub fn frame_name(k: usize) -> String {
    format!("frame-{k:05}.png")
}

fn is_frame_name(name: &str) -> bool {
    name.strip_prefix("frame-")
        .and_then(|n| n.strip_suffix(".png"))
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
}

/// Whether the folder `dir` holds nothing but PNG frames (or nothing).
fn holds_only_frames(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|entries| {
        entries.into_iter().all(|e| {
            e.is_ok_and(|e| {
                e.file_type().is_ok_and(|t| t.is_file())
                    && e.file_name().to_str().is_some_and(is_frame_name)
            })
        })
    })
}

fn remove(p: &Path) {
    if p.is_dir() {
        let _ = std::fs::remove_dir_all(p);
    } else {
        let _ = std::fs::remove_file(p);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(w: u32, h: u32, shade: u8) -> RgbImage {
        RgbImage::from_fn(w, h, |x, y| {
            image::Rgb([shade, (x % 256) as u8, (y % 256) as u8])
        })
    }

    #[test]
    fn the_kind_comes_from_the_name() {
        assert_eq!(ClipKind::of(Path::new("a/clip.mp4")), Ok(ClipKind::Mp4));
        assert_eq!(ClipKind::of(Path::new("clip.GIF")), Ok(ClipKind::Gif));
        assert_eq!(ClipKind::of(Path::new("frames")), Ok(ClipKind::Frames));
        let e = ClipKind::of(Path::new("clip.avi")).unwrap_err();
        assert!(e.contains("'.avi'") && e.contains(".gif"), "{e}");
    }

    #[test]
    fn a_gif_has_every_frame_and_appears_only_when_finished() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("clip.gif");
        let mut w = ClipWriter::create(&out, 10.0).unwrap();
        for k in 0..3 {
            w.push(&frame(40, 30, 80 * k)).unwrap();
        }
        // A frame of another size is scaled to the first one's.
        w.push(&frame(41, 31, 0)).unwrap();
        assert!(!out.exists());
        let s = w.finish().unwrap();
        assert_eq!((s.frames, s.size), (4, (40, 30)));
        let mut dec = gif::Decoder::new(File::open(&out).unwrap()).unwrap();
        assert_eq!((dec.width(), dec.height()), (40, 30));
        let mut delays = Vec::new();
        while let Some(f) = dec.read_next_frame().unwrap() {
            delays.push(f.delay);
        }
        // 1/10 s a frame, in the GIF's hundredths.
        assert_eq!(delays, [10; 4]);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn png_frames_replace_a_previous_clip_and_an_unfinished_clip_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("frames");
        for n in [3, 2] {
            let mut w = ClipWriter::create(&out, 5.0).unwrap();
            for k in 0..n {
                w.push(&frame(20, 16, k as u8)).unwrap();
            }
            w.finish().unwrap();
            let mut names: Vec<String> = std::fs::read_dir(&out)
                .unwrap()
                .map(|e| e.unwrap().file_name().into_string().unwrap())
                .collect();
            names.sort();
            let expected: Vec<String> = (0..n).map(frame_name).collect();
            assert_eq!(names, expected);
        }
        let mut w = ClipWriter::create(&dir.path().join("other.gif"), 5.0).unwrap();
        w.push(&frame(20, 16, 0)).unwrap();
        drop(w);
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(left.len(), 1, "only the frames folder: {left:?}");
        // A folder holding something else is not taken.
        std::fs::write(out.join("notes.txt"), "mine").unwrap();
        let e = ClipWriter::create(&out, 5.0).err().unwrap();
        assert!(e.contains("other than frame-NNNNN.png"), "{e}");
    }

    #[test]
    fn bad_rates_and_unwritable_places_fail_before_any_frame() {
        let dir = tempfile::tempdir().unwrap();
        for fps in [0.0, -1.0, f64::NAN] {
            assert!(ClipWriter::create(&dir.path().join("c.gif"), fps).is_err());
        }
        let file = dir.path().join("file");
        std::fs::write(&file, "x").unwrap();
        let e = ClipWriter::create(&file.join("c.gif"), 5.0).err().unwrap();
        assert!(e.contains("cannot"), "{e}");
        let e = ClipWriter::create(&dir.path().join("c.gif"), 5.0)
            .unwrap()
            .finish()
            .unwrap_err();
        assert!(e.contains("no frame"), "{e}");
    }
}

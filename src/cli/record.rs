//! `repose record`'s times: the simulated times T0, T0 + 1/N, …, T1 of a clip's frames,
//! checked before anything runs. The frames are rendered by `app::capture::capture_frames`
//! and encoded by `output::clip` (both with the `gui` feature).

/// The times of the frames from `t0` to `t1` at `fps` frames per second of simulated time:
/// T0 + k/N for k = 0, 1, … while it is at most T1 (within 1e-9 of a frame, so that
/// `--from 0 --to 1 --fps 10` gives 11 frames despite rounding), or what is wrong.
pub fn frame_times(t0: f64, t1: f64, fps: f64) -> Result<Vec<f64>, String> {
    if !(t0 >= 0.0 && t0.is_finite()) {
        return Err(format!("--from: expected a time ≥ 0, found {t0}"));
    }
    if !(t1 >= t0 && t1.is_finite()) {
        return Err(format!(
            "--to: expected a time ≥ the start time {t0}, found {t1}"
        ));
    }
    if !(fps > 0.0 && fps.is_finite()) {
        return Err(format!(
            "--fps: expected a number of frames per second > 0, found {fps}"
        ));
    }
    let n = ((t1 - t0) * fps + 1e-9).floor();
    if n >= MAX_FRAMES as f64 {
        return Err(format!(
            "{} frames from {t0} s to {t1} s at {fps} per second: at most {MAX_FRAMES} \
             (a lower --fps or a shorter span)",
            n + 1.0
        ));
    }
    Ok((0..=n as usize)
        .map(|k| (t0 + k as f64 / fps).min(t1))
        .collect())
}

/// Most frames of one clip (an hour at 30 fps): a guard against a mistyped rate.
pub const MAX_FRAMES: usize = 108_000;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_run_from_the_start_to_the_end_inclusive() {
        let t = frame_times(0.0, 1.0, 10.0).unwrap();
        assert_eq!(t.len(), 11);
        assert_eq!((t[0], t[10]), (0.0, 1.0));
        // An end between two frames is not a frame.
        assert_eq!(frame_times(0.5, 0.75, 10.0).unwrap(), [0.5, 0.6, 0.7]);
        assert_eq!(frame_times(0.2, 0.2, 25.0).unwrap(), [0.2]);
    }

    #[test]
    fn bad_times_and_rates_say_what_was_expected() {
        let e = frame_times(1.0, 0.5, 10.0).unwrap_err();
        assert!(e.starts_with("--to:") && e.contains("start time 1"), "{e}");
        for fps in [0.0, -2.0, f64::NAN, f64::INFINITY] {
            assert!(
                frame_times(0.0, 1.0, fps)
                    .unwrap_err()
                    .starts_with("--fps:")
            );
        }
        assert!(
            frame_times(-1.0, 1.0, 10.0)
                .unwrap_err()
                .starts_with("--from:")
        );
        assert!(frame_times(0.0, 1e6, 30.0).unwrap_err().contains("at most"));
    }
}

//! The stats logger ([`StatsPlugin`], `repose gui --stats --quit-after`): once a second, the
//! rates of the running app on standard output as CSV ([`STATS_HEADER`]), and the close of
//! the app after `quit_after` seconds of wall time (a recording of the Record button
//! finished first).

use bevy::prelude::*;

use super::rates::Rates;
use super::record::Recorder;
use super::sim::Simulation;

/// Once a second, the rates of the running app on standard output, as CSV: what the panel
/// shows, for measurements without reading the screen; and the close after `quit_after`.
pub struct StatsPlugin {
    pub print: bool,
    pub quit_after: Option<f64>,
}

#[derive(Resource)]
struct StatsLog {
    print: bool,
    quit_after: Option<f64>,
    start: std::time::Instant,
    window: (std::time::Instant, u64),
}

/// Header of the `--stats` lines.
pub const STATS_HEADER: &str = "wall_s,time_s,real_time_factor,steps_per_s,frame_ms";

impl Plugin for StatsPlugin {
    fn build(&self, app: &mut App) {
        let now = std::time::Instant::now();
        app.insert_resource(StatsLog {
            print: self.print,
            quit_after: self.quit_after,
            start: now,
            window: (now, 0),
        })
        .add_systems(Last, log_stats);
        if self.print {
            println!("{STATS_HEADER}");
        }
    }
}

fn log_stats(
    mut log: ResMut<StatsLog>,
    sim: Res<Simulation>,
    rates: Res<Rates>,
    recorder: Option<ResMut<Recorder>>,
    mut exit: MessageWriter<AppExit>,
) {
    log.window.1 += 1;
    let elapsed = log.window.0.elapsed().as_secs_f64();
    if elapsed >= 1.0 {
        if log.print {
            println!(
                "{:.2},{:.4},{:.3},{:.0},{:.1}",
                log.start.elapsed().as_secs_f64(),
                sim.time(),
                rates.real_time_factor,
                rates.steps_per_s,
                elapsed * 1e3 / log.window.1 as f64
            );
        }
        log.window = (std::time::Instant::now(), 0);
    }
    if log
        .quit_after
        .is_some_and(|q| log.start.elapsed().as_secs_f64() >= q)
    {
        // A recording is stopped first, and the app closes once its clip is written.
        if let Some(mut rec) = recorder
            && rec.is_recording()
        {
            rec.wanted = false;
            return;
        }
        exit.write(AppExit::Success);
    }
}

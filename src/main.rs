//! The `repose` command: `gui` (the default: the visualiser on a scene), `run` a scene
//! headless, `sweep` and `collect` many runs, `screenshot` or `record` a scene without a
//! window, or `bench` the solver. Built without the `gui` feature, the default is to run
//! the default scene headless.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use repose::cli::{self, CliError, run::RunOptions};
use repose::scene::{Format, Stop};

#[derive(Parser)]
#[command(
    name = "repose",
    version,
    about = "Granular avalanches and the threshold of motion (bed-pressure correction of the friction term)"
)]
struct Args {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Open the visualiser on a scene (default: the teaching scene).
    Gui(GuiArgs),
    /// Run a scene headless and write CSV outputs.
    Run {
        /// The scene file (RON).
        #[arg(required_unless_present = "resume")]
        scene: Option<PathBuf>,
        /// Continue the run whose output folder is DIR from its checkpoint (written at each
        /// output time, every few minutes of wall time and at the end), with the scene and
        /// options it was started with; with --until, to that later time.
        #[arg(long, value_name = "DIR", conflicts_with_all = ["scene", "set", "out", "format", "stop", "dt_min", "solver"])]
        resume: Option<PathBuf>,
        /// Override a scene value, e.g. --set correction=NC --set delta0=37 (see README).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Run until this time instead of the scene's end time.
        #[arg(long, value_name = "T", allow_negative_numbers = true)]
        until: Option<f64>,
        /// Output folder (default out/<scene name>).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// No progress bar and no summary.
        #[arg(long)]
        quiet: bool,
        /// Output formats instead of the scene's, comma-separated: csv (snapshots), vti
        /// (ParaView), asc (ESRI grids of the peak fields and the deposit).
        #[arg(long, value_name = "LIST")]
        format: Option<String>,
        /// Stop criteria instead of the scene's, comma-separated: end (the end time only),
        /// rest (every cell at rest), ke=FRACTION (kinetic energy below FRACTION of its peak).
        #[arg(long, value_name = "LIST")]
        stop: Option<String>,
        /// Floor of the time step, s (default 1e-12 × the end time): a run whose time step
        /// falls below it stops with an error.
        #[arg(long, value_name = "S", allow_negative_numbers = true)]
        dt_min: Option<f64>,
        /// The solver: cpu (the f64 reference, default) or gpu (the RPθ scheme in f32 on
        /// the Vulkan GPU; where it cannot run the scene, a message and the CPU).
        #[arg(long, value_name = "cpu|gpu", default_value = "cpu", value_parser = ["cpu", "gpu"])]
        solver: String,
    },
    /// Run a scene many times: the Cartesian product of the --vary values, in parallel,
    /// each into its own folder (or, with --emit, one command line per run).
    Sweep(cli::sweep::SweepOptions),
    /// Gather the finished runs under a folder into DIR/summary.csv (and maps for 2D runs).
    Collect {
        /// The sweep folder.
        dir: PathBuf,
        /// Print nothing.
        #[arg(long)]
        quiet: bool,
    },
    /// Run the eight tests of the paper's section 5 and the exact solutions as a sweep,
    /// print the claims table and write DIR/report.md with the figures (PNG and SVG).
    Reproduce(cli::reproduce::ReproduceOptions),
    /// Run a scene to a time and render it to a PNG without a window (CPU rendering works
    /// through Mesa's lavapipe).
    Screenshot(ShotArgs),
    /// Render a scene at the times T0, T0 + 1/N, …, T1 without a window and encode the
    /// frames: an MP4 through ffmpeg, an animated GIF, or a folder of PNG frames.
    Record(RecordArgs),
    /// Measure cell updates per second on the paper's grids.
    Bench {
        /// About a second per case.
        #[arg(long)]
        quick: bool,
        /// Print CSV.
        #[arg(long)]
        csv: bool,
        /// Only the cases whose `case/model/order` contains this text, e.g.
        /// `--only dam-2d-512x512/RP30/1` or `--only GEN` (repeatable: any of them).
        #[arg(long, value_name = "TEXT")]
        only: Vec<String>,
        /// Instead of the cases: the wet dam break on four grid sizes with one and two
        /// threads (cost per cell update, and the speed-up of two threads).
        #[arg(long, conflicts_with_all = ["csv", "only"])]
        scaling: bool,
        /// `gpu`: the GPU solver's cases (RPθ), on the Vulkan adapter (builds with the `gpu`
        /// feature, on by default).
        #[arg(long, default_value = "cpu", value_parser = ["cpu", "gpu"])]
        solver: String,
    },
}

/// `repose bench --solver gpu`.
#[cfg(feature = "gpu")]
fn bench_gpu(quick: bool, csv: bool, scaling: bool, only: &[String]) -> Result<(), cli::CliError> {
    if csv || scaling {
        return Err(cli::CliError::input(
            "--solver gpu prints its own table: --csv and --scaling are for the CPU solver",
        ));
    }
    cli::bench_gpu::bench(quick, only)
}

#[cfg(not(feature = "gpu"))]
fn bench_gpu(_: bool, _: bool, _: bool, _: &[String]) -> Result<(), cli::CliError> {
    Err(cli::CliError::input(
        "this build of repose has no GPU solver: build it with the gpu feature \
         (cargo build --release --no-default-features --features gpu, or the default features)",
    ))
}

const DEFAULT_SCENE: &str = "scenes/teaching-rear-threshold.ron";

fn default_scene() -> PathBuf {
    let scene = PathBuf::from(DEFAULT_SCENE);
    if scene.exists() {
        scene
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_SCENE)
    }
}

/// Arguments of `repose gui` (without the `gui` feature only the scene is used).
#[derive(clap::Args, Default)]
#[cfg_attr(not(feature = "gui"), allow(dead_code))]
struct GuiArgs {
    /// The scene file (RON).
    scene: Option<PathBuf>,
    /// Compare mode: a second run with these overrides, e.g. --compare correction=NC.
    #[arg(long, value_name = "KEY=VALUE")]
    compare: Vec<String>,
    /// Override a scene value, as for `run` (both runs in compare mode).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Start playing at once.
    #[arg(long)]
    play: bool,
    /// Print the simulated time, real-time factor, steps per second and frame time once
    /// a second on standard output (CSV).
    #[arg(long)]
    stats: bool,
    /// Close the window after this many seconds.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    quit_after: Option<f64>,
    /// Record the window from the start into this clip (FILE.mp4, FILE.gif or a folder), as
    /// the Record button does; with --quit-after the clip is finished before closing.
    #[arg(long, value_name = "CLIP")]
    record: Option<PathBuf>,
    /// The solver that steps the runs: cpu or gpu (default: gpu where a real GPU is
    /// present, else cpu; switchable in the panel).
    #[arg(long, value_name = "cpu|gpu", value_parser = ["cpu", "gpu"])]
    solver: Option<String>,
}

#[cfg(feature = "gui")]
fn gui(a: GuiArgs) -> Result<(), CliError> {
    if let Some(q) = a.quit_after
        && !(q > 0.0 && q.is_finite())
    {
        return Err(CliError::input(format!(
            "--quit-after: expected a number of seconds > 0, found {q}"
        )));
    }
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        return Err(CliError::input(
            "no display: the visualiser needs an X11 or Wayland display (DISPLAY is not set); \
             run it under `xvfb-run`, or use `repose run SCENE` for a headless run",
        ));
    }
    let scene = a.scene.unwrap_or_else(default_scene);
    if !scene.exists() {
        return Err(CliError::input(format!(
            "{}: no such scene file",
            scene.display()
        )));
    }
    // A clip of an unknown kind is refused before the window opens, as `repose record` does.
    if let Some(path) = &a.record {
        repose::output::clip::ClipKind::of(path).map_err(CliError::input)?;
    }
    let opts = repose::app::window::GuiOptions {
        compare: (!a.compare.is_empty()).then_some(a.compare),
        set: a.set,
        play: a.play,
        stats: a.stats,
        quit_after: a.quit_after,
        record: a.record,
        solver: a
            .solver
            .as_deref()
            .map(repose::engine::SolverKind::parse)
            .transpose()
            .map_err(CliError::input)?,
    };
    repose::app::window::run_gui(&scene, opts);
    Ok(())
}

/// What `repose screenshot` and `repose record` render, and how.
#[derive(clap::Args)]
#[cfg_attr(not(feature = "gui"), allow(dead_code))]
struct RenderArgs {
    /// The scene file (RON).
    scene: PathBuf,
    /// thickness, jacobian, correction, speed or threshold.
    #[arg(long, default_value = "thickness")]
    field: String,
    /// Image size.
    #[arg(long, value_name = "WxH", default_value = "800x600")]
    size: String,
    /// overview, side, top, closeup (the material), or opening (what the window opens on:
    /// the material, from the side for a 1D scene).
    #[arg(long, value_name = "NAME", default_value = "overview")]
    view: String,
    /// Render the whole app with its egui panels.
    #[arg(long)]
    ui: bool,
    /// Draw the reduced mesh (every other cell), as a window on a software renderer does.
    #[arg(long)]
    reduced_mesh: bool,
    /// Override a scene value, as for `run`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Compare mode: a second run with these overrides.
    #[arg(long, value_name = "KEY=VALUE")]
    compare: Vec<String>,
}

/// Arguments of `repose screenshot`.
#[derive(clap::Args)]
struct ShotArgs {
    #[command(flatten)]
    render: RenderArgs,
    /// Simulated time of the picture, s.
    #[arg(long, value_name = "T", default_value_t = 0.0)]
    at: f64,
    /// The PNG to write.
    #[arg(long, value_name = "FILE.png")]
    out: PathBuf,
}

/// Arguments of `repose record`.
#[derive(clap::Args)]
#[cfg_attr(not(feature = "gui"), allow(dead_code))]
struct RecordArgs {
    #[command(flatten)]
    render: RenderArgs,
    /// Simulated time of the first frame, s.
    #[arg(
        long,
        value_name = "T0",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    from: f64,
    /// Simulated time of the last frame, s (a frame every 1/FPS s from T0 while ≤ T1).
    #[arg(long, value_name = "T1", allow_negative_numbers = true)]
    to: f64,
    /// Frames per second of simulated time (and of the clip: it plays in simulated time).
    #[arg(
        long,
        value_name = "N",
        default_value_t = 10.0,
        allow_negative_numbers = true
    )]
    fps: f64,
    /// The clip: FILE.mp4 (H.264, needs ffmpeg on the PATH), FILE.gif, or a folder (a name
    /// without an extension) for PNG frames frame-00000.png, …
    #[arg(long, value_name = "FILE.mp4|FILE.gif|DIR")]
    out: PathBuf,
    /// No progress line.
    #[arg(long)]
    quiet: bool,
}

#[cfg(feature = "gui")]
impl RenderArgs {
    /// The capture options, checked (no file is read).
    fn options(&self) -> Result<repose::app::capture::CaptureOptions, CliError> {
        use repose::app::{camera::View, meshes::Field};
        let field = Field::parse(&self.field).ok_or_else(|| {
            CliError::input(format!(
                "--field: expected thickness, jacobian, correction, speed or threshold, found '{}'",
                self.field
            ))
        })?;
        let view = View::parse(&self.view).ok_or_else(|| {
            CliError::input(format!(
                "--view: expected {}, found '{}'",
                View::names(),
                self.view
            ))
        })?;
        let size = self
            .size
            .split_once('x')
            .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)))
            .filter(|&(w, h)| (16..=8192).contains(&w) && (16..=8192).contains(&h))
            .ok_or_else(|| {
                CliError::input(format!(
                    "--size: expected WxH between 16 and 8192, found '{}'",
                    self.size
                ))
            })?;
        Ok(repose::app::capture::CaptureOptions {
            field,
            size,
            view,
            ui: self.ui,
            reduced_mesh: self.reduced_mesh,
        })
    }

    /// The scene with its overrides (and the compared run), at its start; checks first
    /// that rendering is possible here.
    fn simulation(&self) -> Result<repose::app::sim::Simulation, CliError> {
        repose::app::capture::check_adapter().map_err(CliError::failure)?;
        let loaded = cli::run::load_with_overrides(&self.scene, &self.set)?;
        let compare = (!self.compare.is_empty()).then_some(self.compare.as_slice());
        repose::app::sim::Simulation::new(loaded, compare)
            .map_err(|e| CliError::input(e.to_string()))
    }
}

/// `repose reproduce`'s 3D views: the headless capture (the thickness, the material framed),
/// where a renderer is found.
#[cfg(feature = "gui")]
fn reproduce_views() -> Option<cli::reproduce::ViewRenderer> {
    fn render(
        scene: &std::path::Path,
        set: &[String],
        at: f64,
        out: &std::path::Path,
    ) -> Result<(), String> {
        use repose::app::capture;
        let loaded = cli::run::load_with_overrides(scene, set).map_err(|e| e.to_string())?;
        let mut sim = repose::app::sim::Simulation::new(loaded, None).map_err(|e| e.to_string())?;
        sim.run_to(at)?;
        let opts = capture::CaptureOptions {
            field: repose::app::meshes::Field::Thickness,
            size: (800, 600),
            view: repose::app::camera::View::Closeup,
            ui: false,
            reduced_mesh: false,
        };
        capture::capture(sim, &opts, out)
    }
    match repose::app::capture::check_adapter() {
        Ok(()) => Some(render),
        Err(e) => {
            eprintln!("reproduce: no 3D views ({e})");
            None
        }
    }
}

#[cfg(not(feature = "gui"))]
fn reproduce_views() -> Option<cli::reproduce::ViewRenderer> {
    None
}

#[cfg(feature = "gui")]
fn screenshot(a: ShotArgs) -> Result<(), CliError> {
    use repose::app::capture;
    let opts = a.render.options()?;
    if !(a.at >= 0.0 && a.at.is_finite()) {
        return Err(CliError::input(format!(
            "--at: expected a time ≥ 0, found {}",
            a.at
        )));
    }
    if a.out.extension().is_none_or(|e| e != "png") {
        return Err(CliError::input(format!(
            "--out: expected a .png file, found '{}'",
            a.out.display()
        )));
    }
    let mut sim = a.render.simulation()?;
    sim.run_to(a.at).map_err(CliError::failure)?;
    capture::capture(sim, &opts, &a.out).map_err(CliError::failure)?;
    println!("wrote {}", a.out.display());
    Ok(())
}

#[cfg(feature = "gui")]
fn record(a: RecordArgs) -> Result<(), CliError> {
    use repose::app::capture;
    use repose::output::clip::ClipWriter;
    use std::io::Write;
    let opts = a.render.options()?;
    let times = cli::record::frame_times(a.from, a.to, a.fps).map_err(CliError::input)?;
    // The clip's kind, ffmpeg and the folder are checked before anything is simulated.
    let mut clip = ClipWriter::create(&a.out, a.fps).map_err(CliError::input)?;
    let sim = a.render.simulation()?;
    let n = times.len();
    let start = std::time::Instant::now();
    let quiet = a.quiet;
    capture::capture_frames(sim, &opts, &times, |k, img| {
        clip.push(&img)?;
        if !quiet {
            let mut e = std::io::stderr();
            let _ = write!(
                e,
                "\rrecording: frame {}/{n}, t = {:.4} s, {:.1} s elapsed",
                k + 1,
                times[k],
                start.elapsed().as_secs_f64()
            );
            let _ = e.flush();
        }
        Ok(())
    })
    .map_err(CliError::failure)?;
    if !quiet {
        eprintln!();
    }
    let s = clip.finish().map_err(CliError::failure)?;
    println!(
        "wrote {} ({} frames, {}x{}, {} fps of simulated time)",
        s.path.display(),
        s.frames,
        s.size.0,
        s.size.1,
        a.fps
    );
    Ok(())
}

#[cfg(not(feature = "gui"))]
fn record(_a: RecordArgs) -> Result<(), CliError> {
    Err(CliError::input(
        "repose was built without the `gui` feature: recording needs it",
    ))
}

#[cfg(not(feature = "gui"))]
fn screenshot(_a: ShotArgs) -> Result<(), CliError> {
    Err(CliError::input(
        "repose was built without the `gui` feature: screenshots need it",
    ))
}

#[cfg(not(feature = "gui"))]
fn gui(a: GuiArgs) -> Result<(), CliError> {
    println!("repose: built without the `gui` feature, running the scene headless (see --help)");
    let scene = a.scene.unwrap_or_else(default_scene);
    cli::run::run(&RunOptions {
        scene,
        ..Default::default()
    })
    .map(|_| ())
}

fn main() -> ExitCode {
    let args = Args::parse();
    let result: Result<(), CliError> = match args.command {
        Some(Command::Run {
            scene,
            set,
            until,
            out,
            quiet,
            format,
            stop,
            dt_min,
            resume,
            solver,
        }) => (|| {
            if let Some(dir) = resume {
                return cli::run::resume(&dir, until, quiet).map(|_| ());
            }
            let scene = scene.unwrap_or_default();
            let formats = format
                .map(|f| Format::parse_list(&f))
                .transpose()
                .map_err(CliError::input)?;
            let stop = stop
                .map(|s| Stop::parse_list(&s))
                .transpose()
                .map_err(CliError::input)?;
            cli::run::run(&RunOptions {
                scene,
                set,
                until,
                out,
                quiet,
                formats,
                stop,
                dt_min,
                on_step: None,
                checkpoint_every: None,
                solver: repose::engine::SolverKind::parse(&solver).map_err(CliError::input)?,
            })
            .map(|_| ())
        })(),
        Some(Command::Sweep(o)) => cli::sweep::sweep(&o).and_then(|r| match r.failed.len() {
            0 => Ok(()),
            n => Err(CliError::failure(format!(
                "{n} of {} runs failed: {}",
                r.cases,
                r.failed
                    .iter()
                    .map(|(c, _)| c.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))),
        }),
        Some(Command::Reproduce(o)) => {
            cli::reproduce::reproduce(&cli::reproduce::ReproduceOptions {
                views: reproduce_views(),
                ..o
            })
            .map(|_| ())
        }
        Some(Command::Collect { dir, quiet }) => cli::collect::collect(&dir, quiet).map(|_| ()),
        Some(Command::Bench {
            quick,
            csv,
            only,
            scaling,
            solver,
        }) => {
            if solver == "gpu" {
                bench_gpu(quick, csv, scaling, &only)
            } else if scaling {
                cli::bench::scaling(quick).map(|_| ())
            } else {
                cli::bench::bench(quick, csv, &only).map(|_| ())
            }
        }
        Some(Command::Gui(args)) => gui(args),
        Some(Command::Screenshot(args)) => screenshot(args),
        Some(Command::Record(args)) => record(args),
        None => gui(GuiArgs::default()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.code as u8)
        }
    }
}

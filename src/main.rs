//! The `repose` command: `gui` (the default: the visualiser on a scene), `run` a scene
//! headless, or `bench` the solver. Built without the `gui` feature, the default is to run
//! the default scene headless.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use repose::cli::{self, CliError, run::RunOptions};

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
    Gui {
        /// The scene file (RON).
        scene: Option<PathBuf>,
        /// Compare mode: a second run with these overrides, e.g. --compare correction=NC.
        #[arg(long, value_name = "KEY=VALUE")]
        compare: Vec<String>,
    },
    /// Run a scene headless and write CSV outputs.
    Run {
        /// The scene file (RON).
        scene: PathBuf,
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
    },
    /// Measure cell updates per second on the paper's grids.
    Bench {
        /// About a second per case.
        #[arg(long)]
        quick: bool,
        /// Print CSV.
        #[arg(long)]
        csv: bool,
    },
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

#[cfg(feature = "gui")]
fn gui(scene: Option<PathBuf>, compare: Vec<String>) -> Result<(), CliError> {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        return Err(CliError::input(
            "no display: the visualiser needs an X11 or Wayland display (DISPLAY is not set); \
             run it under `xvfb-run`, or use `repose run SCENE` for a headless run",
        ));
    }
    let scene = scene.unwrap_or_else(default_scene);
    if !scene.exists() {
        return Err(CliError::input(format!(
            "{}: no such scene file",
            scene.display()
        )));
    }
    let compare = (!compare.is_empty()).then_some(compare);
    repose::app::run_gui(&scene, compare);
    Ok(())
}

#[cfg(not(feature = "gui"))]
fn gui(scene: Option<PathBuf>, _compare: Vec<String>) -> Result<(), CliError> {
    println!("repose: built without the `gui` feature, running the scene headless (see --help)");
    let scene = scene.unwrap_or_else(default_scene);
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
        }) => cli::run::run(&RunOptions {
            scene,
            set,
            until,
            out,
            quiet,
        })
        .map(|_| ()),
        Some(Command::Bench { quick, csv }) => cli::bench::bench(quick, csv).map(|_| ()),
        Some(Command::Gui { scene, compare }) => gui(scene, compare),
        None => gui(None, Vec::new()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.code as u8)
        }
    }
}

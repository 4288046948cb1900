//! The `repose` command: `run` a scene headless, or `bench` the solver. Without a
//! subcommand it runs the default teaching scene headless (the visualiser is not built yet).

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
        None => {
            let mut scene = PathBuf::from(DEFAULT_SCENE);
            if !scene.exists() {
                scene = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_SCENE);
            }
            println!("repose: no subcommand, running the default scene headless (see --help)");
            cli::run::run(&RunOptions {
                scene,
                ..Default::default()
            })
            .map(|_| ())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.code as u8)
        }
    }
}

//! The `repose` command's subcommands, as library functions so that tests can call them:
//! [`run`] (headless simulation of a scene, stepped by the `crate::engine` asked for), [`bench`] (cell updates per second; `bench_gpu`
//! for the GPU solver), [`sweep`]
//! (many runs of a scene, or their command lines), [`collect`] (a sweep's summary and maps)
//! [`reproduce`] (the paper's section 5: claims table, figures, report) and [`record`]
//! (the times of a clip's frames; the rendering is the app's).

pub mod bench;
#[cfg(feature = "gpu")]
pub mod bench_gpu;
pub mod collect;
pub mod record;
pub mod reproduce;
pub mod run;
pub mod stopwatch;
pub mod sweep;

/// An error that ends a command, with the exit code it should give.
#[derive(Debug)]
pub struct CliError {
    pub code: i32,
    pub message: String,
}

impl CliError {
    /// Bad input (exit code 2).
    pub fn input(message: impl Into<String>) -> Self {
        CliError {
            code: 2,
            message: message.into(),
        }
    }
    /// A failure while running (exit code 1).
    pub fn failure(message: impl Into<String>) -> Self {
        CliError {
            code: 1,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// The folder a command writes into: `given`, or `out/` and `name` of the scene's file stem
/// (`out/tilt-pile`, `out/sweep-tilt-pile`); made if missing. `what` names it in the error.
fn out_folder(
    given: &Option<std::path::PathBuf>,
    scene: &std::path::Path,
    name: impl FnOnce(&str) -> String,
    what: &str,
) -> Result<std::path::PathBuf, CliError> {
    let out = given.clone().unwrap_or_else(|| {
        let stem = scene
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scene");
        std::path::PathBuf::from("out").join(name(stem))
    });
    std::fs::create_dir_all(&out).map_err(|e| {
        CliError::input(format!("{}: cannot create the {what}: {e}", out.display()))
    })?;
    Ok(out)
}

//! The `repose` command and scene files as a user meets them: outputs, overrides, and clear
//! errors (file, line, column, what was expected) for bad input.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::scene_path;
use repose::scene::LoadedScene;

fn repose(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_repose"))
        .args(args)
        .output()
        .expect("cannot start repose")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn read_csv(p: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn run_writes_final_diagnostics_and_snapshots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    let o = repose(&[
        "run",
        scene_path("teaching-rear-threshold.ron").to_str().unwrap(),
        "--until",
        "0.2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("cell updates per second"), "{stdout}");
    let (h, rows) = read_csv(&out.join("final.csv"));
    assert_eq!(h, "x,y,b,h,u,v,eta,J,C,moving");
    assert_eq!(rows.len(), 2800);
    // b and eta are elevations over the 45° plane: eta − b = cos45° · h.
    for r in &rows {
        assert!((r[6] - r[2] - 45f64.to_radians().cos() * r[3]).abs() < 1e-9);
    }
    assert!(
        rows.iter().any(|r| r[9] == 1.0),
        "something moves at t = 0.2"
    );
    let (h, diag) = read_csv(&out.join("diagnostics.csv"));
    assert_eq!(
        h,
        "t,mass,max_speed,kinetic_energy,x_min_wet,x_max_wet,moving_cells"
    );
    // Initial state, the output time 0.1, and the end.
    let times: Vec<f64> = diag.iter().map(|r| r[0]).collect();
    assert_eq!(times, vec![0.0, 0.1, 0.2]);
    assert!(
        ((diag[2][1] - diag[0][1]) / diag[0][1]).abs() < 1e-12,
        "mass conserved"
    );
    assert!(out.join("snapshot-0.100000.csv").exists());
    // The correction J keeps the rear at rest: the wet extent's upper end is unchanged.
    assert_eq!(diag[2][5], diag[0][5]);
}

#[test]
fn until_zero_writes_the_initial_state_and_set_overrides_apply() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("z");
    let scene = scene_path("test1-parabola-45.ron");
    let o = repose(&[
        "run",
        scene.to_str().unwrap(),
        "--until",
        "0",
        "--set",
        "cells=700",
        "--set",
        "correction=NC",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, rows) = read_csv(&out.join("final.csv"));
    assert_eq!(rows.len(), 700);
    // H = max(−5 (X − 59)(X − 61), 0) at the cell centres.
    for r in &rows {
        let x = r[0];
        assert!((r[3] - (-5.0 * (x - 59.0) * (x - 61.0)).max(0.0)).abs() < 1e-12);
        assert_eq!(r[4], 0.0);
    }
    let (_, diag) = read_csv(&out.join("diagnostics.csv"));
    assert_eq!(diag.len(), 1);
    assert_eq!(diag[0][0], 0.0);
}

#[test]
fn bad_overrides_and_missing_files_fail_clearly() {
    let scene = scene_path("test1-parabola-45.ron");
    let s = scene.to_str().unwrap();
    for (args, expect) in [
        (vec!["run", s, "--set", "bogus=1"], "unknown key 'bogus'"),
        (vec!["run", s, "--set", "delta0=abc"], "expected a number"),
        (
            vec!["run", s, "--set", "correction=K"],
            "expected one of NC, J",
        ),
        (
            vec!["run", s, "--set", "delta1=20"],
            "applies to Pouliquen friction",
        ),
        (vec!["run", s, "--set", "cfl=1.5"], "CFL number in (0, 1]"),
        (vec!["run", "no/such/scene.ron"], "cannot read the scene"),
        (vec!["run", s, "--until", "-1"], "--until"),
    ] {
        let o = repose(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn scene_errors_name_file_line_column_and_expectation() {
    let base = std::fs::read_to_string(scene_path("test1-parabola-45.ron")).unwrap();
    let cases = [
        // An unknown field is an error, not ignored.
        (
            base.replace("cfl: 0.9,", "cfl: 0.9,\n    speed: 3.0,"),
            "speed",
            "unknown",
        ),
        // A misspelt correction.
        (
            base.replace("correction: J,", "correction: Jacobian,"),
            "Jacobian",
            "Jacobian",
        ),
        // A formula that does not parse: the column points into the formula.
        (
            base.replace(
                "mass: Paraboloid(center: (60.0, 0.0), amplitude: 5.0, radius: 1.0),",
                "mass: Thickness(\"max(-5*(X-59)*(X-61), \"),",
            ),
            "max(-5",
            "expected",
        ),
        // A value out of range.
        (base.replace("cfl: 0.9,", "cfl: 0.0,"), "cfl:", "CFL number"),
        // An order that is not a scheme of Repose, refused as the file is parsed.
        (
            base.replace("cfl: 0.9,", "cfl: 0.9,\n    order: 3,"),
            "order: 3",
            "expected order 1 or 2, found 3",
        ),
        // A wrong type.
        (
            base.replace("t_end: 1.0,", "t_end: \"soon\","),
            "t_end",
            "Expected",
        ),
    ];
    for (text, needle, expect) in cases {
        let err = LoadedScene::parse(&text, "scenes/bad.ron").unwrap_err();
        let line = text.lines().position(|l| l.contains(needle)).unwrap() + 1;
        let msg = err.to_string();
        assert!(
            msg.starts_with(&format!("scenes/bad.ron:{line}:")),
            "{msg} (expected line {line})"
        );
        assert!(msg.contains(expect), "{msg}");
    }
    // Through the command, with exit code 2 and nothing written.
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.ron");
    std::fs::write(
        &bad,
        base.replace("cfl: 0.9,", "cfl: 0.9,\n    speed: 3.0,"),
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = repose(&["run", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bad.ron:"), "{}", stderr(&o));
    assert!(!out.exists(), "a failed load must not create outputs");
    // A value checked after `--set` is named at its field, not at a word of a lesson's
    // prose ("cells" appears in the tilt lesson's text two lines before its `cells:`).
    let lesson = scene_path("lessons/tilt-pile.ron");
    let text = std::fs::read_to_string(&lesson).unwrap();
    let line = text
        .lines()
        .position(|l| l.trim_start().starts_with("domain:") && l.contains("cells:"))
        .unwrap()
        + 1;
    let o = repose(&[
        "run",
        lesson.to_str().unwrap(),
        "--set",
        "cells=2x2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(&format!("tilt-pile.ron:{line}:")) && stderr(&o).contains("3 × 3"),
        "{} (expected line {line})",
        stderr(&o)
    );
}

#[test]
fn every_shipped_scene_loads_and_builds() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut n = 0;
    let (mut lessons, mut files) = (0, Vec::new());
    for d in [dir.clone(), dir.join("lessons"), dir.join("bench")] {
        for e in std::fs::read_dir(&d).unwrap() {
            files.push(e.unwrap().path());
        }
    }
    for p in files {
        if p.extension().is_some_and(|x| x == "ron") {
            let l = LoadedScene::load(&p).unwrap_or_else(|e| panic!("{e}"));
            let s = l.build().unwrap_or_else(|e| panic!("{e}"));
            // A pour starts from an empty bed.
            assert!(
                s.mass() > 0.0 || !s.sources.is_empty(),
                "{}: no mass",
                p.display()
            );
            if p.parent().is_some_and(|d| d.ends_with("lessons")) {
                assert!(
                    !l.scene.lesson.trim().is_empty(),
                    "{}: no lesson",
                    p.display()
                );
                lessons += 1;
            }
            assert!(s.state.h.iter().all(|&h| h >= 0.0 && h.is_finite()));
            n += 1;
        }
    }
    assert!(n >= 7, "expected the paper's scenes, found {n}");
    assert!(lessons >= 3, "expected the lessons, found {lessons}");
}

#[test]
fn test2_conversion_from_cartesian_is_geometric() {
    // Over the horizontal bed (X < 0) B̃ = −√2 X, so the bed elevation b = X + B̃/√2 is 0;
    // at the top of the wedge the free surface is the horizontal η = 8.
    let l = LoadedScene::load(&scene_path("test2-wedge-45-to-horizontal.ron")).unwrap();
    let s = l.build().unwrap();
    let g = &s.grid;
    let p = s.physics.plane;
    for i in (0..g.nx).step_by(97) {
        let x = g.x(i);
        let b = p.elevation(x, s.bed()[i]);
        assert!(
            (b - x.max(0.0)).abs() < 1e-9 * (1.0 + x.abs()),
            "bed at X = {x}: {b}"
        );
        let h = s.state.h[i];
        if h > 0.0 {
            let eta = p.elevation(x, s.bed()[i] + h);
            let xs = x - (s.bed()[i] + h) * p.sin; // Cartesian x of the free-surface point
            let expect = (6.5 + 3.0 * (xs - 6.5)).min(8.0).max(xs.max(0.0));
            assert!(
                (eta - expect).abs() < 1e-9,
                "surface at X = {x}: {eta} vs {expect}"
            );
        }
    }
    // Volume of the wedge: the Cartesian cross-section ½·(1.5 + 1)·... is 0.75 m².
    assert!((s.mass() - 0.75).abs() < 1e-3, "{}", s.mass());
}

#[cfg(feature = "gui")]
#[test]
fn gui_rejects_a_time_to_quit_that_is_not_positive() {
    for bad in ["0", "-3", "inf"] {
        let o = Command::new(env!("CARGO_BIN_EXE_repose"))
            .args(["gui", "--quit-after", bad])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(
            stderr(&o).contains("--quit-after: expected a number of seconds > 0"),
            "{bad}: {}",
            stderr(&o)
        );
    }
}

#[cfg(feature = "gui")]
#[test]
fn gui_without_a_display_says_what_to_do() {
    let o = Command::new(env!("CARGO_BIN_EXE_repose"))
        .args([
            "gui",
            scene_path("teaching-rear-threshold.ron").to_str().unwrap(),
        ])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("no display") && stderr(&o).contains("xvfb-run"),
        "{}",
        stderr(&o)
    );
}

/// Runs `repose run SCENE ARGS… --quiet --out DIR/out` on scene text written to DIR.
fn run_text(dir: &Path, text: &str, args: &[&str]) -> Output {
    let scene = dir.join("scene.ron");
    std::fs::write(&scene, text).unwrap();
    let out = dir.join("out");
    let mut a = vec!["run", scene.to_str().unwrap(), "--quiet", "--out"];
    a.push(out.to_str().unwrap());
    a.extend_from_slice(args);
    repose(&a)
}

#[test]
fn physics_that_cannot_run_is_refused_before_the_run() {
    let base = std::fs::read_to_string(scene_path("test1-parabola-45.ron")).unwrap();
    let cases: Vec<(String, Vec<&str>, Vec<&str>)> = vec![
        // 800 GB of grid: refused with the number, no allocation, no backtrace.
        (
            base.clone(),
            vec!["--set", "cells=100000000000"],
            vec!["100000000000 cells needs about", "GB", "bytes a cell"],
        ),
        // A thickness of 1e300: its time step would need ~1e152 steps.
        (
            base.replace("amplitude: 5.0", "amplitude: 1e300"),
            vec![],
            vec![
                "scene.ron:11:",
                "cannot be simulated",
                "steps to t = 1 s",
                "H = 9.99",
            ],
        ),
        // The mass entirely outside the domain.
        (
            base.replace("center: (60.0, 0.0)", "center: (600.0, 0.0)"),
            vec![],
            vec![
                "scene.ron:11:",
                "entirely outside the domain",
                "X in [0, 70]",
            ],
        ),
        // An output time after the end.
        (
            base.replace("outputs: [0.1, 0.25, 0.5]", "outputs: [0.1, 2.0]"),
            vec![],
            vec![
                "scene.ron:16:",
                "output times in [0, t_end] = [0, 1], found 2",
            ],
        ),
    ];
    for (text, args, expect) in cases {
        let dir = tempfile::tempdir().unwrap();
        let start = std::time::Instant::now();
        let o = run_text(dir.path(), &text, &args);
        assert!(start.elapsed().as_secs_f64() < 10.0, "refused at once");
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            !e.contains("panicked") && !e.contains("memory allocation"),
            "{e}"
        );
        for x in expect {
            assert!(e.contains(x), "expected '{x}' in: {e}");
        }
        assert!(!dir.path().join("out").exists(), "nothing written: {e}");
    }
}

#[test]
fn a_time_step_below_the_floor_stops_with_the_time_and_the_cell() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scene_path("test1-parabola-45.ron")).unwrap();
    let o = run_text(dir.path(), &text, &["--dt-min", "0.01"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("fell below the floor of 1e-2 s at t = 0 s")
            && e.contains("cell (11999, 0), X = 59.9975"),
        "{e}"
    );
    let (_, rows) = read_csv(&dir.path().join("out/last-good.csv"));
    assert_eq!(rows.len(), 14000);
    let (_, diag) = read_csv(&dir.path().join("out/diagnostics.csv"));
    assert_eq!(diag.len(), 1);
}

/// Puts NaN into the thickest cell once t > 0.15 s.
fn poison(s: &mut repose::solver::Solver) -> bool {
    if s.time() > 0.15 {
        let k = (0..s.state.h.len())
            .max_by(|&a, &b| s.state.h[a].total_cmp(&s.state.h[b]))
            .unwrap();
        s.state.h[k] = f64::NAN;
    }
    true
}

#[test]
fn a_nan_stops_the_run_and_keeps_what_was_written() {
    use repose::cli::run::{RunOptions, run_loaded};
    let name = "teaching-rear-threshold.ron";
    let l = LoadedScene::load(&scene_path(name)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (good, bad) = (dir.path().join("good"), dir.path().join("bad"));
    let opts = |out: &Path| RunOptions {
        scene: scene_path(name),
        out: Some(out.to_path_buf()),
        quiet: true,
        until: Some(0.2),
        ..Default::default()
    };
    run_loaded(&l, &opts(&good)).unwrap();
    let e = run_loaded(
        &l,
        &RunOptions {
            on_step: Some(poison),
            ..opts(&bad)
        },
    )
    .unwrap_err();
    assert_eq!(e.code, 1);
    let m = e.message;
    assert!(
        m.contains("the state is not finite at t = 0.15") && m.contains("H = NaN"),
        "{m}"
    );
    assert!(
        m.contains("in cell (") && m.contains("wrote the last good state (t = 0.1"),
        "{m}"
    );
    // The snapshot written before the failure is whole and the same as without it.
    let snap = "snapshot-0.100000.csv";
    assert_eq!(
        std::fs::read(good.join(snap)).unwrap(),
        std::fs::read(bad.join(snap)).unwrap()
    );
    let (_, rows) = read_csv(&bad.join("last-good.csv"));
    assert_eq!(rows.len(), 2800);
    assert!(rows.iter().flatten().all(|v| v.is_finite()));
    let (_, diag) = read_csv(&bad.join("diagnostics.csv"));
    assert_eq!(
        diag.iter().map(|r| r[0]).collect::<Vec<_>>(),
        vec![0.0, 0.1]
    );
    assert!(!bad.join("final.csv").exists());
    for f in std::fs::read_dir(&bad).unwrap() {
        let n = f.unwrap().file_name();
        assert!(!n.to_string_lossy().ends_with(".partial"), "{n:?}");
    }
}

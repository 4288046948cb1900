//! `repose sweep`, `--emit` and `repose collect`: a sweep interrupted and started again
//! finishes only what was missing, a failed run stops nothing else, emitted command lines
//! run unchanged under GNU parallel, and the summary and maps of a collect.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{scene_path, skip};
use repose::cli::sweep::{SweepOptions, sweep};
use repose::output::asc::AscGrid;

fn repose(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_repose"))
        .args(args)
        .output()
        .expect("cannot start repose")
}

fn text(o: &[u8]) -> String {
    String::from_utf8_lossy(o).into_owned()
}

/// Test 1's pile on 700 cells to t = 0.1 s: four cases in milliseconds.
fn small(out: &Path) -> SweepOptions {
    SweepOptions {
        scene: scene_path("test1-parabola-45.ron"),
        vary: vec!["correction=J,NC".into(), "delta0=30,37".into()],
        set: vec!["cells=700".into()],
        until: Some(0.1),
        out: Some(out.to_path_buf()),
        jobs: Some(2),
        quiet: true,
        ..Default::default()
    }
}

#[test]
fn an_interrupted_sweep_started_again_runs_only_what_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let first = sweep(&small(&out)).unwrap();
    assert_eq!(first.ran.len(), 4, "{first:?}");
    let names = [
        "correction-J_delta0-30",
        "correction-J_delta0-37",
        "correction-NC_delta0-30",
        "correction-NC_delta0-37",
    ];
    for n in names {
        assert!(out.join(n).join("done").is_file(), "{n}: no marker");
    }
    // Interrupt one run half-way: its marker never written, a file half there.
    let cut = out.join(names[2]);
    std::fs::remove_file(cut.join("done")).unwrap();
    let full = std::fs::read(cut.join("final.csv")).unwrap();
    std::fs::write(cut.join("final.csv"), &full[..full.len() / 2]).unwrap();
    let kept: Vec<_> = [names[0], names[1], names[3]]
        .iter()
        .map(|n| {
            std::fs::metadata(out.join(n).join("final.csv"))
                .unwrap()
                .modified()
                .unwrap()
        })
        .collect();
    let second = sweep(&small(&out)).unwrap();
    eprintln!("second sweep: {second:?}");
    assert_eq!(second.ran, [names[2]]);
    assert_eq!(second.skipped, 3);
    assert!(second.failed.is_empty());
    assert_eq!(std::fs::read(cut.join("final.csv")).unwrap(), full);
    assert!(cut.join("done").is_file());
    for (n, t) in [names[0], names[1], names[3]].iter().zip(kept) {
        let now = std::fs::metadata(out.join(n).join("final.csv"))
            .unwrap()
            .modified()
            .unwrap();
        assert_eq!(now, t, "{n} was run again");
    }
    // A third time: nothing to do.
    let third = sweep(&small(&out)).unwrap();
    assert!(third.ran.is_empty() && third.skipped == 4, "{third:?}");
}

#[test]
fn a_failed_run_is_reported_and_the_others_finish() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let scene = scene_path("test1-parabola-45.ron");
    let o = repose(&[
        "sweep",
        scene.to_str().unwrap(),
        "--vary",
        "cfl=0.5,1.5,0.9",
        "--set",
        "cells=700",
        "--until",
        "0.05",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = text(&o.stderr);
    eprintln!("{err}");
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("cfl-1.5: failed") && err.contains("CFL number in (0, 1]"),
        "{err}"
    );
    assert!(err.contains("1 of 3 runs failed"), "{err}");
    assert!(out.join("cfl-0.5/done").is_file() && out.join("cfl-0.9/done").is_file());
    assert!(!out.join("cfl-1.5/done").exists());
    let e = std::fs::read_to_string(out.join("cfl-1.5/error.txt")).unwrap();
    assert!(e.contains("CFL"), "{e}");
}

#[test]
fn bad_sweep_and_collect_input_names_the_flag() {
    let scene = scene_path("test1-parabola-45.ron");
    let scene = scene.to_str().unwrap();
    for (args, expect) in [
        (
            vec!["sweep", scene, "--vary", "nope=1,2"],
            "--vary 'nope=1,2': unknown key 'nope'",
        ),
        (
            vec!["sweep", scene, "--vary", "delta0=40:30:1"],
            "expected A ≤ B",
        ),
        (vec!["sweep", scene], "at least one --vary"),
        (
            vec!["sweep", scene, "--vary", "delta0=30", "--set", "cells=x"],
            "--set cells",
        ),
        (
            vec!["sweep", scene, "--vary", "delta0=30", "--jobs", "0"],
            "--jobs",
        ),
    ] {
        let o = repose(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o.stderr));
        assert!(
            text(&o.stderr).contains(expect),
            "{args:?}: {}",
            text(&o.stderr)
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let o = repose(&["collect", dir.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("no finished runs"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn collect_writes_one_row_per_run_and_maps_across_2d_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let r = sweep(&SweepOptions {
        scene: scene_path("test5-parabola-45-2d.ron"),
        vary: vec!["delta0=30,37".into(), "correction=J,NC".into()],
        set: vec!["cells=96x64".into()],
        until: Some(0.3),
        out: Some(out.clone()),
        quiet: true,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(r.ran.len(), 4);
    let c = repose::cli::collect::collect(&out, true).unwrap();
    assert_eq!(c.runs, 4);
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    eprintln!("{summary}");
    let mut lines = summary.lines();
    assert_eq!(
        lines.next().unwrap(),
        "run,scene,cells,delta0,correction,stop_time,front,rear,runout,deposit_area,\
         deposit_volume,max_speed,mass_error,stop_time_rest,stop_time_front"
    );
    // CSV fields: the scene's name (as it ran, `scene.ron`) is quoted where it has commas.
    let split = |l: &str| {
        let (mut out, mut field, mut quoted) = (Vec::new(), String::new(), false);
        for ch in l.chars() {
            match ch {
                '"' => quoted = !quoted,
                ',' if !quoted => out.push(std::mem::take(&mut field)),
                c => field.push(c),
            }
        }
        out.push(field);
        out
    };
    let rows: Vec<Vec<String>> = lines.map(split).collect();
    assert_eq!(rows.len(), 4);
    let name = repose::scene::LoadedScene::load(&scene_path("test5-parabola-45-2d.ron"))
        .unwrap()
        .scene
        .name;
    assert_eq!(
        &rows[1][..5],
        [
            "delta0-30_correction-NC",
            name.as_str(),
            "96x64",
            "30",
            "NC"
        ]
    );
    for row in &rows {
        let mass_error: f64 = row[12].parse().unwrap();
        assert!(mass_error.abs() < 1e-12, "{row:?}");
        let runout: f64 = row[8].parse().unwrap();
        assert!(runout > 0.5, "the front moves down the 45° slope: {row:?}");
    }
    // Test 5 at 30° spreads further than at 37°.
    let area = |n: usize| rows[n][9].parse::<f64>().unwrap();
    assert!(area(0) > area(2), "{} {}", area(0), area(2));

    let reached = AscGrid::read(&out.join("reached.asc")).unwrap();
    assert_eq!((reached.nx, reached.ny), (96, 64));
    assert!(reached.values.iter().all(|&f| (0.0..=1.0).contains(&f)));
    assert!(reached.values.contains(&1.0) && reached.values.contains(&0.25));
    let env = AscGrid::read(&out.join("envelope-peak-thickness.asc")).unwrap();
    for case in ["delta0-30_correction-J", "delta0-37_correction-NC"] {
        let p = AscGrid::read(&out.join(case).join("peak-thickness.asc")).unwrap();
        assert!(p.values.iter().zip(&env.values).all(|(a, b)| a <= b));
    }
    let speed = AscGrid::read(&out.join("envelope-peak-speed.asc")).unwrap();
    assert!(speed.values.iter().any(|&v| v > 1.0));
}

#[test]
fn emitted_command_lines_run_unchanged_under_gnu_parallel() {
    let have = Command::new("parallel")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        skip("GNU parallel is not installed (apt-get install parallel; .ci/run installs it)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let jobs = dir.path().join("jobs.txt");
    let scene = scene_path("test1-parabola-45.ron");
    let o = repose(&[
        "sweep",
        scene.to_str().unwrap(),
        "--vary",
        "correction=J,NC,Velocity*",
        "--set",
        "cells=700",
        "--until",
        "0.05",
        "--out",
        out.to_str().unwrap(),
        "--emit",
        jobs.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let lines = std::fs::read_to_string(&jobs).unwrap();
    assert_eq!(lines.lines().count(), 3, "{lines}");
    let sbatch = std::fs::read_to_string(dir.path().join("jobs.sbatch")).unwrap();
    assert!(sbatch.contains("#SBATCH --array=1-3"), "{sbatch}");
    let p = Command::new("parallel")
        .arg("--will-cite")
        .stdin(std::fs::File::open(&jobs).unwrap())
        .output()
        .unwrap();
    assert!(p.status.success(), "{}{}", text(&p.stdout), text(&p.stderr));
    for c in ["correction-J", "correction-NC", "correction-Velocitystar"] {
        assert!(out.join(c).join("done").is_file(), "{c} did not finish");
    }
    // Every case is finished now: a second emit has nothing left to write.
    let o = repose(&[
        "sweep",
        scene.to_str().unwrap(),
        "--vary",
        "correction=J,NC,Velocity*",
        "--set",
        "cells=700",
        "--until",
        "0.05",
        "--out",
        out.to_str().unwrap(),
        "--emit",
        jobs.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_eq!(std::fs::read_to_string(&jobs).unwrap(), "");
    let c = repose::cli::collect::collect(&out, true).unwrap();
    assert_eq!(c.runs, 3);
}

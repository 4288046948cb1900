//! What `repose run` writes beyond the CSV: ParaView files read back, ESRI grids of the
//! peak fields and the deposit, and the stop criteria with their reason.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::scene_path;
use repose::output::asc::AscGrid;
use repose::output::vtk;
use repose::scene::raster::Raster;

fn repose(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_repose"))
        .args(args)
        .output()
        .expect("cannot start repose")
}

fn run_ok(scene: &str, out: &Path, extra: &[&str]) -> String {
    let mut a = vec!["run", scene, "--out", out.to_str().unwrap()];
    a.extend_from_slice(extra);
    let o = repose(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn read_csv(p: &Path) -> (String, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    (header, rows)
}

/// Column `c` of a per-cell CSV as numbers.
fn column(rows: &[Vec<String>], c: usize) -> Vec<f64> {
    rows.iter().map(|r| r[c].parse().unwrap()).collect()
}

fn arrays(p: &Path) -> Vec<(String, Vec<f64>)> {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    vtk::read_arrays(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn array<'a>(a: &'a [(String, Vec<f64>)], name: &str) -> &'a [f64] {
    &a.iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no {name}"))
        .1
}

#[test]
fn vti_pvd_and_asc_read_back_the_csv_values() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    let scene = scene_path("teaching-rear-threshold.ron");
    run_ok(
        scene.to_str().unwrap(),
        &out,
        &["--until", "0.2", "--quiet", "--format", "csv,vti,asc"],
    );
    for (vti, csv) in [
        ("snapshot-0.100000.vti", "snapshot-0.100000.csv"),
        ("final.vti", "final.csv"),
    ] {
        let a = arrays(&out.join(vti));
        let (_, rows) = read_csv(&out.join(csv));
        assert_eq!(rows.len(), 2800);
        // x,y,b,h,u,v,eta,J,C,moving: the CSV's shortest round-trip numbers are exact.
        for (name, c) in [
            ("b", 2),
            ("H", 3),
            ("U", 4),
            ("V", 5),
            ("eta", 6),
            ("J", 7),
            ("C", 8),
            ("moving", 9),
        ] {
            assert_eq!(
                array(&a, name),
                column(&rows, c).as_slice(),
                "{vti}: {name}"
            );
        }
        let (u, speed) = (column(&rows, 4), array(&a, "speed"));
        assert!(
            u.iter()
                .zip(speed)
                .all(|(u, s)| (u.abs() - s).abs() <= 1e-12 * s)
        );
        assert!(u.iter().any(|&u| u != 0.0));
    }
    let text = std::fs::read_to_string(out.join("snapshot-0.100000.vti")).unwrap();
    // 2800 cells in one row of square cells, their corners from (50, −ΔX/2).
    assert!(
        text.contains("WholeExtent=\"0 2800 0 1 0 0\""),
        "{}",
        &text[..300]
    );
    assert!(text.contains("Origin=\"50.0 -0.0025 0\" Spacing=\"0.005 0.005 1\""));
    assert!(text.contains("<CellData Scalars=\"H\">") && !text.contains("<PointData"));
    let pvd = std::fs::read_to_string(out.join("run.pvd")).unwrap();
    let mut files = Vec::new();
    for (t, f) in [
        (0.0, "snapshot-0.000000.vti"),
        (0.1, "snapshot-0.100000.vti"),
        (0.2, "final.vti"),
    ] {
        let entry = format!("timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"{f}\"");
        assert!(pvd.contains(&entry), "{entry} in {pvd}");
        assert!(out.join(f).exists());
        files.push(f);
    }
    assert_eq!(pvd.matches("<DataSet").count(), 3);

    // ESRI grids: the deposit is the final thickness; the peaks bound every snapshot.
    let (_, fin) = read_csv(&out.join("final.csv"));
    let (_, snap) = read_csv(&out.join("snapshot-0.100000.csv"));
    let grid = |n: &str| Raster::load(&out.join(n)).unwrap_or_else(|e| panic!("{e}"));
    let deposit = grid("deposit.asc");
    assert_eq!((deposit.ncols, deposit.nrows), (2800, 1));
    assert_eq!((deposit.x0, deposit.dx, deposit.dy), (50.0, 0.005, 0.005));
    let values = |r: &Raster| r.values.iter().map(|v| v.unwrap()).collect::<Vec<_>>();
    assert_eq!(values(&deposit), column(&fin, 3));
    let (ph, ps, pp) = (
        values(&grid("peak-thickness.asc")),
        values(&grid("peak-speed.asc")),
        values(&grid("peak-pressure.asc")),
    );
    for rows in [&fin, &snap] {
        let (h, u) = (column(rows, 3), column(rows, 4));
        for k in 0..2800 {
            assert!(
                ph[k] >= h[k] && ps[k] >= u[k].abs() && pp[k] >= 1.5 * u[k] * u[k],
                "cell {k}"
            );
        }
    }
    assert!(ps.iter().any(|&s| s > 0.0));
}

#[test]
fn general_model_writes_the_bed_surface_as_a_structured_grid() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("g");
    let scene = scene_path("test8-gray99-general.ron");
    run_ok(
        scene.to_str().unwrap(),
        &out,
        &["--until", "0.02", "--quiet", "--format", "vti"],
    );
    assert!(!out.join("snapshot-0.510000.csv").exists());
    let (_, rows) = read_csv(&out.join("final.csv"));
    let a = arrays(&out.join("final.vts"));
    let p = array(&a, "Points");
    // Cell data on the cells' corners: (nx + 1) × (ny + 1) points, each interior corner the
    // mean of its four cells' bed points (x, y, b of final.csv).
    let text = std::fs::read_to_string(out.join("final.vts")).unwrap();
    let extent = text
        .split("WholeExtent=\"")
        .nth(1)
        .and_then(|t| t.split('"').next())
        .unwrap();
    let e: Vec<usize> = extent.split(' ').map(|v| v.parse().unwrap()).collect();
    let (nx, ny) = (e[1], e[3]);
    assert_eq!(nx * ny, rows.len(), "cells = rows of final.csv");
    assert_eq!(p.len(), 3 * (nx + 1) * (ny + 1));
    assert!(text.contains("<CellData Scalars=\"H\">") && !text.contains("<PointData"));
    let (x, y, b, h) = (
        column(&rows, 0),
        column(&rows, 1),
        column(&rows, 2),
        column(&rows, 3),
    );
    for (ci, cj) in [(1, 1), (nx / 2, ny / 3), (nx - 1, ny - 1)] {
        let q = 3 * (cj * (nx + 1) + ci);
        let around = [(ci - 1, cj - 1), (ci, cj - 1), (ci - 1, cj), (ci, cj)];
        for (c, col) in [&x, &y, &b].into_iter().enumerate() {
            let mean = around.iter().map(|&(i, j)| col[j * nx + i]).sum::<f64>() / 4.0;
            assert!(
                (p[q + c] - mean).abs() <= 1e-12 * mean.abs().max(1.0),
                "corner ({ci}, {cj}), coordinate {c}: {} vs {mean}",
                p[q + c]
            );
        }
    }
    assert_eq!(array(&a, "H"), h.as_slice());
    let pvd = std::fs::read_to_string(out.join("surface.pvd")).unwrap();
    assert!(pvd.contains("file=\"snapshot-0.000000.vts\"") && pvd.contains("file=\"final.vts\""));
}

#[test]
fn peak_fields_are_the_maxima_over_every_step_in_kpa() {
    // The CLI's peak grids against the same run stepped here: each cell's largest H and |u|
    // after any step, and ρ|u|² / 1000 kPa with the scene's density (2000 kg/m³ here), bit
    // for bit (sampled every few steps, as before issue 23, they fell short). On a 1D pile
    // (order 1), Test 5 in 2D at order 2 and the poured cone (a source, which pours after
    // the flow step). One set of files, one naming, read back by the one reader; 1D is one
    // row of square cells.
    let dir = tempfile::tempdir().unwrap();
    for (name, set, until) in [
        ("teaching-rear-threshold.ron", "order=1", 0.1),
        ("test5-parabola-45-2d.ron", "cells=120x80", 0.2),
        ("lessons/pour-cone.ron", "order=2", 0.3),
    ] {
        let out = dir.path().join(name.replace('/', "-"));
        let scene = scene_path(name);
        let until_s = until.to_string();
        run_ok(
            scene.to_str().unwrap(),
            &out,
            &[
                "--set",
                "density=2000",
                "--set",
                set,
                "--until",
                &until_s,
                "--quiet",
            ],
        );
        let mut s = common::load(name, &["density=2000", set]).build().unwrap();
        let n = s.grid.cells();
        let (mut h, mut v) = (s.state.h.clone(), vec![0.0f64; n]);
        while s.time() < until {
            s.step(until - s.time()).unwrap();
            if until - s.time() <= 1e-12 * until {
                s.state.t = until;
            }
            for k in 0..n {
                h[k] = h[k].max(s.state.h[k]);
                v[k] = v[k].max(s.speed(k));
            }
        }
        let read = |stem: &str| AscGrid::read(&out.join(format!("{stem}.asc"))).unwrap();
        let (ph, ps, pp) = (
            read("peak-thickness"),
            read("peak-speed"),
            read("peak-pressure"),
        );
        if !s.grid.is_2d() {
            assert_eq!(
                (ph.nx, ph.ny, ph.dx, ph.dy, ph.y0),
                (n, 1, 0.005, 0.005, -0.0025)
            );
        }
        let kpa: Vec<f64> = v.iter().map(|v| 2.0 * v * v).collect();
        for (field, file, here) in [("H", &ph, &h), ("|u|", &ps, &v), ("ρ|u|²", &pp, &kpa)] {
            let d = common::changed_bits(&file.values, here);
            assert_eq!(
                d, 0,
                "{name}: peak {field}: {d} cells differ from every step's maximum"
            );
        }
        assert!(v.iter().any(|&v| v > 0.1), "{name}: the material must move");
        for old in ["peak_thickness.asc", "peak_speed.asc"] {
            assert!(!out.join(old).exists(), "{old} is no longer written");
        }
    }
    let scene = scene_path("teaching-rear-threshold.ron");
    // A density that is not a density is refused with the scene's name.
    let o = repose(&[
        "run",
        scene.to_str().unwrap(),
        "--set",
        "density=-1",
        "--out",
        dir.path().join("bad").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("density"), "{err}");
}

#[test]
fn a_run_folder_reruns_what_ran_from_its_scene_ron() {
    // `scene.ron` is the scene as it ran: the overrides applied, the run's end time, formats
    // and stop rules, every default named, raster paths absolute. Run again from it, from
    // another folder, it gives the same final.csv and diagnostics.csv byte for byte.
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let scene = scene_path("test8-gray99-rp40.ron");
    run_ok(
        scene.to_str().unwrap(),
        &a,
        &[
            "--set",
            "order=2",
            "--set",
            "delta0=28",
            "--until",
            "0.05",
            "--quiet",
        ],
    );
    let text = std::fs::read_to_string(a.join("scene.ron")).unwrap();
    for want in [
        "order: 2",
        "delta0: 28.0",
        "t_end: 0.05",
        "rest_criterion: Centred",
        "density: 1500.0",
    ] {
        assert!(text.contains(want), "{want} in {text}");
    }
    let o = Command::new(env!("CARGO_BIN_EXE_repose"))
        .current_dir(dir.path())
        .args([
            "run",
            a.join("scene.ron").to_str().unwrap(),
            "--quiet",
            "--out",
        ])
        .arg(&b)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["final.csv", "diagnostics.csv", "scene.ron"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn stop_criteria_end_the_run_with_their_reason() {
    let dir = tempfile::tempdir().unwrap();
    // Well below its threshold (δ0 = 85° on 45°) the pile rests: at rest within the first
    // checks. (Under the text's |J|: the pile's front overhangs in Cartesian terms, J < 0,
    // which the default J₊ lets move whatever the friction, `physics::readings`; even under
    // |J| the front cells, where C = |J| is small, slide for a few steps under the centred
    // rest criterion, which weighs their friction against their whole driving force.)
    let out = dir.path().join("rest");
    let scene = scene_path("teaching-rear-threshold.ron");
    let stdout = run_ok(
        scene.to_str().unwrap(),
        &out,
        &[
            "--set",
            "delta0=85",
            "--set",
            "j_factor=abs",
            "--stop",
            "rest",
        ],
    );
    assert!(
        stdout.contains("stopped at t = ") && stdout.contains("every cell at rest"),
        "{stdout}"
    );
    let (h, diag) = read_csv(&out.join("diagnostics.csv"));
    assert_eq!(
        h,
        "t,mass,max_speed,kinetic_energy,x_min_wet,x_max_wet,moving_cells,stop"
    );
    assert_eq!(diag.len(), 2);
    assert_eq!(diag[1][7], "at_rest");
    let t: f64 = diag[1][0].parse().unwrap();
    assert!(t > 0.0 && t < 0.02, "{t}");
    assert!(!out.join("snapshot-0.100000.csv").exists());
    let (_, fin) = read_csv(&out.join("final.csv"));
    assert!(column(&fin, 4).iter().all(|&u| u == 0.0));
    // With δ0 = 60° the front slumps and stops after the outputs at 0.1 and 0.25 s, before
    // the end at 0.5 s (0.41 s under |J|; 0.14 s before issue 21, whose thin front on the
    // 45° plane slumps further with the plane in the potential).
    let out = dir.path().join("slump");
    run_ok(
        scene.to_str().unwrap(),
        &out,
        &[
            "--set",
            "delta0=60",
            "--set",
            "j_factor=abs",
            "--stop",
            "rest",
            "--quiet",
        ],
    );
    let (_, diag) = read_csv(&out.join("diagnostics.csv"));
    let times: Vec<f64> = diag.iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(times.len(), 4);
    assert!(
        times[1] == 0.1 && times[2] == 0.25 && times[3] > 0.25 && times[3] < 0.5,
        "{times:?}"
    );
    assert_eq!((diag[2][7].as_str(), diag[3][7].as_str()), ("", "at_rest"));
    assert!(out.join("snapshot-0.250000.csv").exists());

    // The chute: kinetic energy below 0.1 % of its peak between 1.5 s and 3 s.
    let out = dir.path().join("ke");
    let scene = scene_path("test8-gray99-rp40-analytic.ron");
    let stdout = run_ok(
        scene.to_str().unwrap(),
        &out,
        &["--until", "3", "--stop", "ke=1e-3,rest"],
    );
    assert!(
        stdout.contains("kinetic energy below 1e-3 of its peak"),
        "{stdout}"
    );
    let (_, diag) = read_csv(&out.join("diagnostics.csv"));
    let last = diag.last().unwrap();
    assert_eq!(last[7], "kinetic_energy");
    assert!(diag[..diag.len() - 1].iter().all(|r| r[7].is_empty()));
    let t: f64 = last[0].parse().unwrap();
    assert!(t > 1.5 && t < 3.0, "{t}");
    // The peak is tracked every few steps, not only at the rows of diagnostics.csv: take
    // it from the summary ("… of its peak 9.857e-2 at t = …", printed to 4 digits).
    let ke: f64 = last[3].parse().unwrap();
    let peak: f64 = stdout
        .split("of its peak ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no peak in {stdout}"));
    assert!(ke < 1e-3 * peak * (1.0 + 1e-3), "{ke} {peak}");

    // Bad lists are refused.
    for (flag, bad, expect) in [
        ("--stop", "ke=2", "fraction in (0, 1)"),
        ("--stop", "soon", "expected end, rest or ke=FRACTION"),
        (
            "--format",
            "csv,png",
            "expected a list of csv, vti, asc, tif, found 'png'",
        ),
    ] {
        let o = repose(&["run", scene.to_str().unwrap(), flag, bad]);
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains(expect));
    }
}

/// Interrupts a run at t > 0.3 s (after its checkpoint at 0.25 s), as a kill would.
fn interrupt(s: &mut repose::solver::Solver) -> bool {
    s.time() <= 0.3
}

#[test]
fn resume_from_a_checkpoint_gives_the_same_files_byte_for_byte() {
    use repose::cli::run::{RunOptions, resume, run_loaded};
    use repose::scene::{Format, LoadedScene};
    let dir = tempfile::tempdir().unwrap();
    // A 2D general-model scene (a bowl with a bump), written here: resume reads the scene
    // file again.
    let bowl = dir.path().join("bowl-general.ron");
    std::fs::write(
        &bowl,
        "Scene(name: \"bowl\", model: Topography(curvature: true),
           domain: Plane(x: (-2.0, 2.0), y: (-1.5, 1.5), cells: (40, 30)),
           bed: Cartesian(\"0.5 * (x * x + 0.5 * y * y) + 0.2 * sin(2 * x) * cos(3 * y)\"),
           mass: Paraboloid(center: (0.8, 0.3), amplitude: 0.4, radius: 0.7),
           friction: Coulomb(delta0: 8.0), correction: J, cfl: 0.8, t_end: 0.5,
           outputs: [0.25])",
    )
    .unwrap();
    let short = ["t_end=0.5", "output_every=0.25"];
    for (k, (name, formats, set)) in [
        (
            "teaching-rear-threshold.ron",
            vec![Format::Csv, Format::Vti, Format::Asc],
            vec!["order=2"],
        ),
        (
            "test5-parabola-45-2d.ron",
            vec![Format::Csv],
            vec!["order=2"],
        ),
        // A pour (sources), Pouliquen–Forterre friction, the general model in 2D.
        (
            "lessons/pour-cone.ron",
            vec![Format::Csv],
            [&["cells=50x50"][..], &short].concat(),
        ),
        (
            "test7-pouliquen-cap-23.ron",
            vec![Format::Csv],
            [&["cells=96x30", "order=2"][..], &short].concat(),
        ),
        (
            "bowl-general.ron",
            vec![Format::Csv, Format::Vti],
            vec!["order=2"],
        ),
        // |U|max of Table 1 from the companion run without correction, which the
        // checkpoint must carry (Velocity* reads |U|max).
        (
            "test1-parabola-45.ron",
            vec![Format::Csv],
            [
                &["correction=Velocity*", "speed_max=uncorrected"][..],
                &short,
            ]
            .concat(),
        ),
        (
            "test1-parabola-45.ron",
            vec![Format::Csv],
            [
                &["correction=Mixed*", "speed_max=uncorrected-peak", "order=2"][..],
                &short,
            ]
            .concat(),
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let scene = if name.starts_with("bowl") {
            bowl.clone()
        } else {
            scene_path(name)
        };
        let one_d = name.starts_with("teaching");
        let name = format!("{k}-{}", name.replace('/', "-"));
        let name = name.as_str();
        let l = LoadedScene::load(&scene).unwrap();
        let (whole, cut) = (
            dir.path().join(format!("whole-{name}")),
            dir.path().join(format!("cut-{name}")),
        );
        let opts = |out: &Path| RunOptions {
            scene: scene.clone(),
            out: Some(out.to_path_buf()),
            quiet: true,
            formats: Some(formats.clone()),
            set: set.iter().map(|s| s.to_string()).collect(),
            ..Default::default()
        };
        let mut l2 = l.clone();
        for a in &set {
            repose::scene::overrides::apply(&mut l2.scene, a).unwrap();
        }
        run_loaded(&l2, &opts(&whole)).unwrap();
        // Killed after its checkpoint at the output time 0.25 s; killed after a checkpoint
        // between output times (every step here: every few minutes by default); finished
        // at the output time 0.25 s and extended with --until to the scene's end time.
        let (wall, extended) = (
            dir.path().join(format!("wall-{name}")),
            dir.path().join(format!("extended-{name}")),
        );
        // (The checkpoint after every step only on the 1D pile: Test 5's is 11 MB.)
        let kills: &[(&Path, Option<f64>)] = if one_d {
            &[(&cut, None), (&wall, Some(0.0))]
        } else {
            &[(&cut, None)]
        };
        for &(folder, every) in kills {
            let e = run_loaded(
                &l2,
                &RunOptions {
                    on_step: Some(interrupt),
                    checkpoint_every: every,
                    ..opts(folder)
                },
            )
            .unwrap_err();
            assert!(e.message.contains("interrupted"), "{}", e.message);
            assert!(!folder.join("final.csv").exists());
            let c = repose::output::checkpoint::Checkpoint::load(&folder.join("checkpoint.bin"))
                .unwrap();
            let t = c.array("scalars").unwrap()[0];
            assert!(
                if every.is_some() { t > 0.29 } else { t == 0.25 },
                "checkpoint at t = {t}"
            );
            resume(folder, None, true).unwrap();
        }
        run_loaded(
            &l2,
            &RunOptions {
                until: Some(0.25),
                ..opts(&extended)
            },
        )
        .unwrap();
        let e = resume(&extended, None, true).unwrap_err();
        assert!(
            e.message.contains("give --until a later time"),
            "{}",
            e.message
        );
        assert!(
            extended.join("done").exists(),
            "a refused resume leaves the run whole"
        );
        resume(&extended, Some(l2.scene.t_end), true).unwrap();
        let mut names: Vec<String> = std::fs::read_dir(&whole)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert!(names.contains(&"final.csv".to_string()), "{names:?}");
        // Every file the same, but the wall time in the run's record.
        let without_wall = |p: &Path| -> Vec<u8> {
            let b = std::fs::read(p).unwrap();
            if p.file_name().is_some_and(|f| f == "run.csv") {
                String::from_utf8(b)
                    .unwrap()
                    .lines()
                    .filter(|l| !l.starts_with("wall_s,"))
                    .collect::<Vec<_>>()
                    .join("\n")
                    .into_bytes()
            } else {
                b
            }
        };
        let folders: Vec<&Path> = if one_d {
            vec![&cut, &wall, &extended]
        } else {
            vec![&cut, &extended]
        };
        for folder in folders {
            for n in &names {
                assert!(
                    without_wall(&whole.join(n)) == without_wall(&folder.join(n)),
                    "{name}: {n} differs in {} after the resume",
                    folder.display()
                );
            }
        }
    }
    // Through the command, and a missing checkpoint is a clear error.
    let o = repose(&["run", "--resume", dir.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("checkpoint.bin: cannot read the checkpoint")
    );
    // A damaged checkpoint (one byte changed) is refused, naming the file; nothing is run.
    let folder = dir.path().join("cut-0-teaching-rear-threshold.ron");
    let path = folder.join("checkpoint.bin");
    let mut bytes = std::fs::read(&path).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 1;
    std::fs::write(&path, &bytes).unwrap();
    let before = std::fs::read(folder.join("final.csv")).unwrap();
    let o = repose(&["run", "--resume", folder.to_str().unwrap(), "--until", "1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("checkpoint.bin: damaged"), "{err}");
    assert_eq!(std::fs::read(folder.join("final.csv")).unwrap(), before);
}

#[test]
fn geotiff_round_trip_and_errors() {
    use repose::scene::geotiff;
    // Values, NODATA and georeferencing come back exactly.
    let (nx, ny) = (5, 3);
    let values: Vec<f64> = (0..nx * ny)
        .map(|k| (k as f64 * 0.37).sin() * 1e3)
        .collect();
    let mut with_nodata = values.clone();
    with_nodata[7] = -9999.0;
    let bytes = geotiff::encode(
        nx,
        ny,
        612_345.5,
        5_101_010.25,
        2.5,
        2.5,
        &with_nodata,
        -9999.0,
        None,
    )
    .unwrap();
    let r = geotiff::parse(&bytes, "t.tif").unwrap();
    assert_eq!(
        (r.ncols, r.nrows, r.x0, r.y0, r.dx, r.dy),
        (nx, ny, 612_345.5, 5_101_010.25, 2.5, 2.5)
    );
    assert_eq!(r.nodata, Some(-9999.0));
    for (k, v) in r.values.iter().enumerate() {
        assert_eq!(*v, if k == 7 { None } else { Some(values[k]) }, "value {k}");
    }
    // Errors name the file and what is missing or unsupported.
    let dir = tempfile::tempdir().unwrap();
    let plain = {
        let mut buf = std::io::Cursor::new(Vec::new());
        tiff::encoder::TiffEncoder::new(&mut buf)
            .unwrap()
            .write_image::<tiff::encoder::colortype::Gray32Float>(2, 2, &[1.0, 2.0, 3.0, 4.0])
            .unwrap();
        buf.into_inner()
    };
    let rgb = {
        let mut buf = std::io::Cursor::new(Vec::new());
        tiff::encoder::TiffEncoder::new(&mut buf)
            .unwrap()
            .write_image::<tiff::encoder::colortype::RGB8>(1, 1, &[1, 2, 3])
            .unwrap();
        buf.into_inner()
    };
    for (name, bytes, expect) in [
        (
            "plain.tif",
            plain,
            "expected the GeoTIFF tags ModelPixelScale and ModelTiepoint",
        ),
        ("rgb.tif", rgb, "expected a single band"),
        ("junk.tif", b"II*\0garbage".to_vec(), "not a readable TIFF"),
        ("cut.tif", bytes[..bytes.len() / 2].to_vec(), "t.tif"),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, &bytes).unwrap();
        let e = Raster::load(&p).unwrap_err().to_string();
        let expect = expect.replace("t.tif", name);
        assert!(
            e.starts_with(&p.display().to_string()) && e.contains(&expect),
            "{e}"
        );
    }
}

#[test]
fn the_beds_crs_goes_with_the_general_models_grids() {
    // Test 8's general scene on copies of its rasters: with a `.prj` beside the ESRI bed,
    // every output `.asc` gets that `.prj` and every `.tif` its EPSG code; with the bed as a
    // GeoTIFF carrying EPSG:2056 the outputs carry 2056, the `.asc` with the ESRI WKT of
    // LV95 (`scene::wkt`); a formula bed takes the scene's `crs` (a `.prj` too for a code
    // `scene::wkt` knows, none for one it does not); an RPθ run on the same bed writes its grids on
    // the bed raster's cells (`output::bed_frame`) with its CRS, and at t = 0 its deposit
    // lies where the mass raster has material. A bad `crs` names its line.
    use repose::scene::crs::Crs;
    let dir = tempfile::tempdir().unwrap();
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/gray99");
    for n in ["gray99_topography", "gray99_mass"] {
        std::fs::copy(
            assets.join(format!("{n}.asc")),
            dir.path().join(format!("{n}.asc")),
        )
        .unwrap();
    }
    let prj = "PROJCS[\"CH1903+ / LV95\",GEOGCS[\"CH1903+\",AUTHORITY[\"EPSG\",\"4150\"]],\
               AUTHORITY[\"EPSG\",\"2056\"]]";
    std::fs::write(dir.path().join("gray99_topography.prj"), prj).unwrap();
    let r = Raster::load(&dir.path().join("gray99_topography.asc")).unwrap();
    let nodata = r.nodata.unwrap_or(-9999.0);
    let v: Vec<f64> = r.values.iter().map(|v| v.unwrap_or(nodata)).collect();
    let tif = repose::scene::geotiff::encode(
        r.ncols,
        r.nrows,
        r.x0,
        r.y0,
        r.dx,
        r.dy,
        &v,
        nodata,
        Some(&Crs::parse("EPSG:2056").unwrap()),
    )
    .unwrap();
    std::fs::write(dir.path().join("bed.tif"), tif).unwrap();
    let text = std::fs::read_to_string(scene_path("test8-gray99-general.ron"))
        .unwrap()
        .replace("../assets/gray99/", &format!("{}/", dir.path().display()));
    let go = |name: &str, text: &str| -> std::path::PathBuf {
        let scene = dir.path().join(format!("{name}.ron"));
        std::fs::write(&scene, text).unwrap();
        let out = dir.path().join(name);
        run_ok(
            scene.to_str().unwrap(),
            &out,
            &["--until", "0.005", "--quiet", "--format", "tif"],
        );
        out
    };
    // The GeoKeys of an output GeoTIFF, read with the `tiff` crate (an RPθ grid's cells
    // need not be square; the keys are read from the file itself).
    let code = |out: &Path| {
        let bytes = std::fs::read(out.join("peak-speed.tif")).unwrap();
        let mut d = tiff::decoder::Decoder::new(std::io::Cursor::new(bytes)).unwrap();
        let keys = d
            .find_tag(tiff::tags::Tag::GeoKeyDirectoryTag)
            .unwrap()
            .unwrap()
            .into_u16_vec()
            .unwrap();
        Crs::from_geokeys(&keys[4..])
    };
    let out = go("asc-prj", &text);
    for n in ["peak-thickness", "peak-speed", "peak-pressure", "deposit"] {
        assert_eq!(
            std::fs::read_to_string(out.join(format!("{n}.prj"))).unwrap(),
            prj
        );
    }
    assert_eq!(code(&out).and_then(|c| c.epsg), Some(2056));
    let out = go("tif-bed", &text.replace("gray99_topography.asc", "bed.tif"));
    assert_eq!(code(&out).and_then(|c| c.epsg), Some(2056));
    let lv95 = repose::scene::wkt::for_epsg(2056).unwrap().0;
    assert_eq!(
        std::fs::read_to_string(out.join("peak-speed.prj")).unwrap(),
        lv95
    );
    assert!(lv95.starts_with("PROJCS[\"CH1903+_LV95\""));
    let formula = "Scene(name: \"bowl\", model: Topography(curvature: true),
        domain: Plane(x: (-2.0, 2.0), y: (-1.5, 1.5), cells: (20, 15)),
        bed: Cartesian(\"0.5 * x * x\"), crs: \"EPSG:32632\",
        mass: Paraboloid(center: (0.8, 0.3), amplitude: 0.4, radius: 0.7),
        friction: Coulomb(delta0: 8.0), correction: J, cfl: 0.8, t_end: 0.1)";
    let out = go("formula", formula);
    assert_eq!(code(&out).and_then(|c| c.epsg), Some(32632));
    let utm = std::fs::read_to_string(out.join("peak-thickness.prj")).unwrap();
    assert!(
        utm.starts_with("PROJCS[\"WGS_1984_UTM_Zone_32N\"")
            && utm.contains("PARAMETER[\"Central_Meridian\",9.0]"),
        "{utm}"
    );
    assert_eq!(Crs::from_prj(&utm).epsg, Some(32632));
    let out = go(
        "formula-unknown",
        &formula.replace("EPSG:32632", "EPSG:21781"),
    );
    assert_eq!(code(&out).and_then(|c| c.epsg), Some(21781));
    assert!(
        !out.join("peak-thickness.prj").exists(),
        "no WKT known for 21781"
    );
    let rp = std::fs::read_to_string(scene_path("test8-gray99-rp40.ron"))
        .unwrap()
        .replace("../assets/gray99/", &format!("{}/", dir.path().display()));
    let out = go("rp40", &rp);
    assert_eq!(code(&out).and_then(|c| c.epsg), Some(2056));
    assert_eq!(
        std::fs::read_to_string(out.join("peak-speed.prj")).unwrap(),
        prj
    );
    let bed =
        repose::output::asc::AscGrid::read(&dir.path().join("gray99_topography.asc")).unwrap();
    let peak = repose::output::asc::AscGrid::read(&out.join("peak-thickness.asc")).unwrap();
    assert!(
        peak.same_cells(&bed),
        "the RPθ grid is on the raster's cells"
    );
    // At t = 0 the deposit, resampled from the plane's cells onto the DEM's, covers every
    // cell of the mass raster that has material (bilinear: one ring of cells more at the
    // edges), within 3 % of the largest thickness (measured 2.5 %, at the edges, where
    // wet and dry cells are interpolated; 0.22 m the largest).
    let out0 = dir.path().join("rp40-t0");
    run_ok(
        dir.path().join("rp40.ron").to_str().unwrap(),
        &out0,
        &["--until", "0", "--quiet"],
    );
    let d = repose::output::asc::AscGrid::read(&out0.join("deposit.asc")).unwrap();
    let m = repose::output::asc::AscGrid::read(&dir.path().join("gray99_mass.asc")).unwrap();
    assert!(d.same_cells(&m));
    let hmax = m
        .values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let (mut both, mut extra) = (0, 0);
    for (a, b) in d.values.iter().zip(&m.values) {
        let (a, b) = (a.max(0.0), b.max(0.0)); // NaN (no data) as 0
        if b > 1e-4 {
            assert!(
                a > 1e-4 && (a - b).abs() <= 0.03 * hmax,
                "deposit {a} over mass {b}"
            );
            both += 1;
        } else if a > 1e-4 {
            extra += 1;
        }
    }
    assert!(
        both > 3000 && extra < both / 10,
        "{both} wet, {extra} beyond the mass"
    );
    // A CRS that is not one.
    let scene = dir.path().join("bad.ron");
    std::fs::write(&scene, formula.replace("EPSG:32632", "2056")).unwrap();
    let o = repose(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        dir.path().join("bad").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("bad.ron:3:") && err.contains("EPSG:n"),
        "{err}"
    );
}

#[test]
fn geotiff_grids_out_and_beds_in() {
    let dir = tempfile::tempdir().unwrap();
    // The peak grids as GeoTIFF hold the ESRI grids' values.
    let out = dir.path().join("grids");
    let scene = scene_path("teaching-rear-threshold.ron");
    run_ok(
        scene.to_str().unwrap(),
        &out,
        &["--until", "0.2", "--quiet", "--format", "asc,tif"],
    );
    for n in ["peak-thickness", "peak-speed", "peak-pressure", "deposit"] {
        let a = Raster::load(&out.join(format!("{n}.asc"))).unwrap();
        let t = Raster::load(&out.join(format!("{n}.tif"))).unwrap();
        assert_eq!(
            (&a.values, a.x0, a.y0, a.dx, a.dy),
            (&t.values, t.x0, t.y0, t.dx, t.dy),
            "{n}"
        );
    }
    // The Test 8 bed and mass as GeoTIFF give the same run as the ESRI rasters.
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/gray99");
    for n in ["gray99_topography", "gray99_mass"] {
        let r = Raster::load(&assets.join(format!("{n}.asc"))).unwrap();
        let nodata = r.nodata.unwrap_or(-9999.0);
        let v: Vec<f64> = r.values.iter().map(|v| v.unwrap_or(nodata)).collect();
        let bytes = repose::scene::geotiff::encode(
            r.ncols, r.nrows, r.x0, r.y0, r.dx, r.dy, &v, nodata, None,
        )
        .unwrap();
        std::fs::write(dir.path().join(format!("{n}.tif")), bytes).unwrap();
        let back = Raster::load(&dir.path().join(format!("{n}.tif"))).unwrap();
        assert_eq!(back.values, r.values, "{n}");
    }
    let text = std::fs::read_to_string(scene_path("test8-gray99-general.ron"))
        .unwrap()
        .replace("../assets/gray99/", "")
        .replace(".asc", ".tif");
    let tif_scene = dir.path().join("gray99-tif.ron");
    std::fs::write(&tif_scene, text).unwrap();
    let (a, b) = (dir.path().join("asc"), dir.path().join("tif"));
    run_ok(
        scene_path("test8-gray99-general.ron").to_str().unwrap(),
        &a,
        &["--until", "0.05", "--quiet"],
    );
    run_ok(
        tif_scene.to_str().unwrap(),
        &b,
        &["--until", "0.05", "--quiet"],
    );
    assert_eq!(
        std::fs::read(a.join("final.csv")).unwrap(),
        std::fs::read(b.join("final.csv")).unwrap()
    );
}

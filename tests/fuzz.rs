//! Property tests and fuzzing of the inputs: mutated scene files, random formulas and
//! rasters never panic and always give an error naming the file (and the line where there
//! is one); random piles below their threshold stay at rest bit for bit; random runs keep
//! H ≥ 0 and conserve mass. `cargo test` runs a few thousand cases in seconds; the
//! `--ignored` variants run a hundred times more.

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};

use common::{assert_exact_rest, scene_path, solver_from};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use repose::scene::LoadedScene;
use repose::scene::expr::Expr;
use repose::scene::raster::Raster;

/// The runner of the cases `cargo test` runs: a fixed seed, so a failure in CI is the same
/// failure on the next machine (`PROPTEST_RNG_SEED=n` picks another).
fn ci_runner(cases: u32) -> TestRunner {
    let rng_seed = match std::env::var("PROPTEST_RNG_SEED") {
        Ok(_) => Config::default().rng_seed,
        Err(_) => RngSeed::Fixed(0x5eed_2026),
    };
    TestRunner::new(Config {
        cases,
        failure_persistence: None,
        rng_seed,
        ..Config::default()
    })
}

/// The runner of the `--ignored` long runs: a fresh random seed each time, to find what the
/// fixed one does not (the failing case is printed; add it to the test that missed it).
fn long_runner(cases: u32) -> TestRunner {
    TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    })
}

const SCENES: [&str; 6] = [
    "teaching-rear-threshold.ron",
    "test1-parabola-45.ron",
    "test3-bend-15-45.ron",
    "test4-viroulet-35.ron",
    "test7-pouliquen-cap-23.ron",
    "test8-gray99-general.ron",
];

/// Pieces a mutation inserts: RON syntax, numbers that break physics, names.
const PIECES: [&str; 24] = [
    "(",
    ")",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "1e300",
    "-1",
    "0",
    "nan",
    "inf",
    "1e-300",
    "100000000000",
    "Plane",
    "Raster(\"nope.asc\")",
    "cells",
    "t_end: 0.0,",
    "X",
    "//",
    "outputs: [5.0],",
    "\n",
    "stop: [AtRest],",
    "formats: [Vti],",
];

#[derive(Clone, Debug)]
enum Mutation {
    Delete(usize, usize),
    Insert(usize, usize),
    /// Replace the n-th number in the text.
    Number(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1..20usize).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (any::<usize>(), 0..PIECES.len()).prop_map(|(a, p)| Mutation::Insert(a, p)),
        (any::<usize>(), 7..14usize).prop_map(|(a, p)| Mutation::Number(a, p)),
    ]
}

fn mutate(text: &str, muts: &[Mutation]) -> String {
    let mut t: Vec<char> = text.chars().collect();
    for m in muts {
        match *m {
            Mutation::Delete(a, n) if !t.is_empty() => {
                let a = a % t.len();
                t.drain(a..(a + n).min(t.len()));
            }
            Mutation::Insert(a, p) => {
                let a = a % (t.len() + 1);
                t.splice(a..a, PIECES[p].chars());
            }
            Mutation::Number(a, p) => {
                let s: String = t.iter().collect();
                let starts: Vec<usize> = s
                    .char_indices()
                    .filter(|&(i, c)| {
                        c.is_ascii_digit()
                            && (i == 0
                                || !s[..i]
                                    .ends_with(|p: char| p.is_ascii_alphanumeric() || p == '.'))
                    })
                    .map(|(i, _)| s[..i].chars().count())
                    .collect();
                if !starts.is_empty() {
                    let a = starts[a % starts.len()];
                    let end = (a..t.len())
                        .find(|&k| !(t[k].is_ascii_digit() || t[k] == '.' || t[k] == 'e'))
                        .unwrap_or(t.len());
                    t.splice(a..end, PIECES[p].chars());
                }
            }
            _ => {}
        }
    }
    t.into_iter().collect()
}

/// Cells of a scene's domain.
fn cells(l: &LoadedScene) -> u128 {
    match l.scene.domain {
        repose::scene::Domain::Line { cells, .. } => cells as u128,
        repose::scene::Domain::Plane { cells, .. } => cells.0 as u128 * cells.1 as u128,
    }
}

/// Parses, and where small enough builds and checks, a mutated scene: no panic, and every
/// error names the file (or the raster it names).
fn check_scene(text: &str) -> Result<(), TestCaseError> {
    let file = scene_path("fuzz.ron").display().to_string();
    let result = catch_unwind(AssertUnwindSafe(|| {
        let l = LoadedScene::parse(text, &file)?;
        if cells(&l) > 30_000 {
            return Ok(());
        }
        let s = l.build()?;
        l.check_runnable(&s, l.scene.t_end)
    }));
    match result {
        Err(_) => Err(TestCaseError::fail(format!("panicked on:\n{text}"))),
        Ok(Err(e)) => {
            let m = e.to_string();
            prop_assert!(
                (m.starts_with(&file) || m.contains(&format!("(raster named at {file}:")))
                    && m.len() > file.len() + 10,
                "unclear error {m}"
            );
            Ok(())
        }
        Ok(Ok(())) => Ok(()),
    }
}

fn scenes(mut runner: TestRunner) {
    let texts: Vec<String> = SCENES
        .iter()
        .map(|n| std::fs::read_to_string(scene_path(n)).unwrap())
        .collect();
    runner
        .run(
            &(0..texts.len(), prop::collection::vec(mutation(), 1..4)),
            |(k, muts)| check_scene(&mutate(&texts[k], &muts)),
        )
        .unwrap();
}

#[test]
fn mutated_scene_files_give_clear_errors() {
    scenes(ci_runner(1500));
}

#[test]
#[ignore]
fn mutated_scene_files_give_clear_errors_long() {
    scenes(long_runner(150_000));
}

const TOKENS: [&str; 30] = [
    "X", "Y", "x", "(", ")", "+", "-", "*", "/", "^", "1", "2.5", "1e308", "0", "sin", "max",
    "min", ",", "<", "==", "pi", "sqrt", "abs", " ", "rad", "if", "exp", "tan", "!", ".",
];

fn formulas(mut runner: TestRunner) {
    runner
        .run(&prop::collection::vec(0..TOKENS.len(), 0..40), |toks| {
            let src: String = toks.iter().map(|&t| TOKENS[t]).collect();
            let r = catch_unwind(|| {
                Expr::parse(&src, &["X", "Y"]).map(|e| {
                    e.eval(&[0.5, -2.0]);
                    e.eval(&[f64::MAX, 0.0]);
                })
            });
            match r {
                Err(_) => Err(TestCaseError::fail(format!("panicked on '{src}'"))),
                Ok(Err(e)) => {
                    prop_assert!(e.column >= 1 && e.column <= src.chars().count() + 1);
                    prop_assert!(e.message.len() > 10, "{}", e.message);
                    Ok(())
                }
                Ok(Ok(())) => Ok(()),
            }
        })
        .unwrap();
}

#[test]
fn random_formulas_parse_or_fail_with_a_column() {
    formulas(ci_runner(3000));
    // Nesting and length that would overflow a recursive parser's stack.
    for src in [
        "(".repeat(100_000) + "1",
        "-".repeat(100_000) + "1",
        "1+".repeat(60_000) + "1",
        "2^".repeat(50_000) + "1",
    ] {
        let e = std::thread::spawn(move || Expr::parse(&src, &["X"]).map(|_| ()))
            .join()
            .expect("no stack overflow")
            .unwrap_err();
        assert!(
            e.message.contains("deeper than 200") || e.message.contains("at most 10000 tokens"),
            "{}",
            e.message
        );
    }
}

#[test]
#[ignore]
fn random_formulas_parse_or_fail_with_a_column_long() {
    formulas(long_runner(300_000));
}

const RASTER: &str = "ncols 4\nnrows 3\nxllcorner 0.0\nyllcorner 10.0\ncellsize 0.5\nNODATA_value -9999\n1 2 3 4\n5 -9999 7 8\n9 10 11 12\n";

const RASTER_PIECES: [&str; 14] = [
    "nrows 999999999999999\n",
    "dx 0.5\n",
    "dy 2\n",
    "ncols 0\n",
    "-9999",
    "nan",
    "1e400",
    " ",
    "\n",
    "cellsize -1\n",
    "xllcenter 1\n",
    "abc",
    "ncols 18446744073709551615\n",
    "4",
];

fn rasters(mut runner: TestRunner) {
    let m = prop_oneof![
        (any::<usize>(), 1..8usize).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (any::<usize>(), 0..RASTER_PIECES.len()).prop_map(|(a, p)| Mutation::Insert(a, p)),
    ];
    runner
        .run(&prop::collection::vec(m, 1..4), |muts| {
            // Mutate with the raster's own pieces.
            let mut t: Vec<char> = RASTER.chars().collect();
            for mu in &muts {
                match *mu {
                    Mutation::Delete(a, n) if !t.is_empty() => {
                        let a = a % t.len();
                        t.drain(a..(a + n).min(t.len()));
                    }
                    Mutation::Insert(a, p) => {
                        let a = a % (t.len() + 1);
                        t.splice(a..a, RASTER_PIECES[p].chars());
                    }
                    _ => {}
                }
            }
            let text: String = t.into_iter().collect();
            // The output reader is the same parser (`scene::esri`): no panic there either.
            let out = catch_unwind(|| repose::output::asc::AscGrid::parse(&text));
            prop_assert!(out.is_ok(), "AscGrid::parse panicked on:\n{}", text);
            let r = catch_unwind(|| Raster::parse(&text, "fuzz.asc"));
            match r {
                Err(_) => Err(TestCaseError::fail(format!("panicked on:\n{text}"))),
                Ok(Err(e)) => {
                    prop_assert!(e.to_string().starts_with("fuzz.asc"), "{e}");
                    prop_assert!(e.line <= text.lines().count(), "{e}");
                    Ok(())
                }
                Ok(Ok(r)) => {
                    prop_assert_eq!(r.values.len(), r.ncols * r.nrows);
                    Ok(())
                }
            }
        })
        .unwrap();
}

#[test]
fn mutated_rasters_give_clear_errors() {
    rasters(ci_runner(2000));
}

#[test]
#[ignore]
fn mutated_rasters_give_clear_errors_long() {
    rasters(long_runner(200_000));
}

/// A real run's checkpoint and `.vti` (the teaching pile on 200 cells to 0.05 s).
fn run_files() -> (Vec<u8>, String) {
    use repose::cli::run::{RunOptions, run_loaded};
    let dir = tempfile::tempdir().unwrap();
    let scene = scene_path("teaching-rear-threshold.ron");
    let mut l = LoadedScene::load(&scene).unwrap();
    repose::scene::overrides::apply(&mut l.scene, "cells=200").unwrap();
    run_loaded(
        &l,
        &RunOptions {
            scene,
            set: vec!["cells=200".into()],
            until: Some(0.05),
            out: Some(dir.path().to_path_buf()),
            quiet: true,
            formats: Some(vec![repose::scene::Format::Vti]),
            ..Default::default()
        },
    )
    .unwrap();
    (
        std::fs::read(dir.path().join("checkpoint.bin")).unwrap(),
        std::fs::read_to_string(dir.path().join("final.vti")).unwrap(),
    )
}

#[derive(Clone, Debug)]
enum Damage {
    /// Cut the file at this byte.
    Cut(usize),
    /// Change the byte at this place by xor with this (non-zero) value.
    Flip(usize, u8),
    /// Insert these bytes here.
    Insert(usize, Vec<u8>),
}

/// A checkpoint cut short, with one byte changed or with bytes inserted is refused with an
/// error (its checksum), never read as a state and never a panic; the `.vti` reader, given
/// the same damage, returns an error or arrays and never panics.
fn damaged_files(mut runner: TestRunner) {
    use repose::output::checkpoint::Checkpoint;
    let (ck, vti) = run_files();
    assert!(
        Checkpoint::parse(&ck).is_ok(),
        "the undamaged checkpoint reads"
    );
    let damage = prop_oneof![
        any::<usize>().prop_map(Damage::Cut),
        (any::<usize>(), 1..=255u8).prop_map(|(a, x)| Damage::Flip(a, x)),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(a, b)| Damage::Insert(a, b)),
    ];
    let apply = |bytes: &[u8], d: &Damage| -> Vec<u8> {
        let mut b = bytes.to_vec();
        match d {
            Damage::Cut(a) => b.truncate(a % b.len()),
            Damage::Flip(a, x) => {
                let a = a % b.len();
                b[a] ^= x;
            }
            Damage::Insert(a, ins) => {
                let a = a % (b.len() + 1);
                b.splice(a..a, ins.iter().copied());
            }
        }
        b
    };
    runner
        .run(&damage, |d| {
            let bad = apply(&ck, &d);
            match catch_unwind(|| Checkpoint::parse(&bad)) {
                Err(_) => return Err(TestCaseError::fail(format!("panicked on {d:?}"))),
                Ok(Ok(_)) => {
                    return Err(TestCaseError::fail(format!(
                        "read a damaged checkpoint: {d:?}"
                    )));
                }
                Ok(Err(e)) => prop_assert!(!e.is_empty()),
            }
            let text = String::from_utf8_lossy(&apply(vti.as_bytes(), &d)).into_owned();
            prop_assert!(
                catch_unwind(|| repose::output::vtk::read_arrays(&text)).is_ok(),
                "the .vti reader panicked on {:?}",
                d
            );
            Ok(())
        })
        .unwrap();
}

/// Every single-byte change of a `.vti` to one of the characters its reader looks for, and
/// every cut, returns arrays or an error, never a panic (CI once found a flipped `>` that
/// made the reader slice backwards; this covers that whole family, not one seed's draw).
#[test]
fn vti_reader_survives_every_cut_and_every_structural_byte() {
    let (_, vti) = run_files();
    let bytes = vti.as_bytes();
    let read = |b: &[u8]| {
        let text = String::from_utf8_lossy(b).into_owned();
        catch_unwind(|| repose::output::vtk::read_arrays(&text)).is_ok()
    };
    for a in 0..=bytes.len() {
        assert!(
            read(&bytes[..a]),
            "the .vti reader panicked cut at byte {a}"
        );
    }
    for a in 0..bytes.len() {
        for &c in b"<>\"=/ A\n" {
            let mut b = bytes.to_vec();
            b[a] = c;
            assert!(
                read(&b),
                "the .vti reader panicked with {:?} at byte {a}",
                c as char
            );
        }
    }
}

#[test]
fn damaged_checkpoints_are_refused_and_vti_reading_never_panics() {
    damaged_files(ci_runner(1500));
}

#[test]
#[ignore]
fn damaged_checkpoints_are_refused_and_vti_reading_never_panics_long() {
    damaged_files(long_runner(100_000));
}

/// A 1D mound on a plane of slope θ with δ0 a few degrees above its steepest Cartesian
/// free-surface slope.
fn mound(theta: f64, amplitude: f64, radius: f64, order: u8, margin: f64) -> (String, f64) {
    let m = 2.0 * amplitude * radius;
    let (t, c, s) = (
        theta.to_radians().tan(),
        theta.to_radians().cos(),
        theta.to_radians().sin(),
    );
    let steepest = ((t + m * c) / (1.0 - m * s)).atan().to_degrees();
    let delta0 = steepest + margin;
    (
        format!(
            "Scene(name: \"p\", model: ReferencePlane(theta: {theta}), domain: Line(x: (0.0, 20.0), cells: 1000),
              mass: Paraboloid(center: (10.0, 0.0), amplitude: {amplitude}, radius: {radius}),
              friction: Coulomb(delta0: {delta0}), correction: J, cfl: 0.9, order: {order}, t_end: 1.0)"
        ),
        delta0,
    )
}

#[test]
fn random_piles_below_their_threshold_stay_at_rest_bit_for_bit() {
    let mut runner = ci_runner(48);
    runner
        .run(
            &(0.0..50.0f64, 0.01..0.2f64, 1.0..3.0f64, 1..=2u8),
            |(theta, a, r, order)| {
                let (text, delta0) = mound(theta, a, r, order, 2.0);
                prop_assume!(delta0 < 85.0);
                assert_exact_rest(solver_from(&text), 200);
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn random_runs_keep_h_non_negative_and_conserve_mass() {
    let mut runner = ci_runner(48);
    runner
        .run(
            &(
                0.0..50.0f64,
                0.05..2.0f64,
                0.5..3.0f64,
                1..=2u8,
                -30.0..5.0f64,
            ),
            |(theta, a, r, order, margin)| {
                let (text, delta0) = mound(theta, a, r, order, margin);
                prop_assume!(delta0 > 1.0 && delta0 < 85.0);
                let mut s = solver_from(&text);
                let m0 = s.mass();
                for _ in 0..100 {
                    s.step(f64::INFINITY).unwrap();
                }
                prop_assert!(s.state.h.iter().all(|&h| h >= 0.0 && h.is_finite()));
                let m = s.mass() + s.outflow;
                prop_assert!(((m - m0) / m0).abs() < 1e-12, "mass {m0} → {m}");
                Ok(())
            },
        )
        .unwrap();
}

fn geotiffs(mut runner: TestRunner) {
    let values: Vec<f64> = (0..20).map(|k| k as f64 * 0.5 - 3.0).collect();
    let base = repose::scene::geotiff::encode(5, 4, 100.0, 200.0, 2.0, 2.0, &values, -9999.0, None)
        .unwrap();
    let edit = (any::<usize>(), any::<u8>(), 0..3u8);
    runner
        .run(&prop::collection::vec(edit, 1..6), |edits| {
            let mut b = base.clone();
            for &(at, byte, kind) in &edits {
                let at = at % b.len();
                match kind {
                    0 => b[at] = byte,
                    1 => b.truncate(at.max(8)),
                    _ => b[at] ^= 1 << (byte % 8),
                }
            }
            let r = catch_unwind(|| repose::scene::geotiff::parse(&b, "fuzz.tif"));
            match r {
                Err(_) => Err(TestCaseError::fail(format!("panicked on {edits:?}"))),
                Ok(Err(e)) => {
                    prop_assert!(e.to_string().starts_with("fuzz.tif: "), "{e}");
                    Ok(())
                }
                Ok(Ok(r)) => {
                    prop_assert_eq!(r.values.len(), r.ncols * r.nrows);
                    Ok(())
                }
            }
        })
        .unwrap();
}

#[test]
fn mutated_geotiffs_give_clear_errors() {
    geotiffs(ci_runner(2000));
}

#[test]
#[ignore]
fn mutated_geotiffs_give_clear_errors_long() {
    geotiffs(long_runner(200_000));
}

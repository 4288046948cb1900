//! The paper's threshold-of-motion claims (section 5), on its scenes at its resolution.
//! Every test prints the numbers it measured (run with `--nocapture` to see them).

mod common;

use common::{load, rear_of_row, run_to};
use repose::solver::Solver;
use repose::study::folder::Cells;
use repose::study::measure;

fn solver(scene: &str, set: &[&str]) -> Solver {
    load(scene, set).build().unwrap()
}

/// Test 1's worked check (section 5.1): at the rear, X = 61, ∂X H = −10 on RP45, the
/// Cartesian free-surface slope is |∂x η| = |tanθ + cosθ ∂X H| / |1 − sinθ ∂X H|, 36.95°.
/// Taken from a built Test 1 solver: its J and its Cartesian slope at the last cells whose
/// centred stencils are wet equal the formula with ∂X H = −10(X − 60) (the centred
/// difference is exact on the parabola), and their slope continued linearly to X = 61 is the
/// paper's 36.95° (to its two decimals).
#[test]
fn test1_worked_check_rear_slope_is_36_95_degrees() {
    let s = solver("test1-parabola-45.ron", &["correction=J", "delta0=37"]);
    let g = &s.grid;
    let k = (1..g.nx - 1)
        .filter(|&i| s.state.h[i - 1] > 0.0 && s.state.h[i + 1] > 0.0)
        .max()
        .expect("a wet pile");
    let (sin, tan, cos) = (
        s.physics.plane.sin,
        s.physics.plane.tan,
        s.physics.plane.cos,
    );
    let angle_at = |i: usize| {
        let (x, dh) = (g.x(i), -10.0 * (g.x(i) - 60.0));
        let j_exact = 1.0 - sin * dh;
        assert!(
            (s.jacobian[i] - j_exact).abs() < 1e-9,
            "J at X = {x}: solver {}, exact {j_exact}",
            s.jacobian[i]
        );
        let angle = repose::solver::diagnostics::cartesian_slope(&s, i, 0)
            .atan()
            .to_degrees();
        let exact = ((tan + cos * dh) / j_exact).abs().atan().to_degrees();
        assert!(
            (angle - exact).abs() < 1e-6,
            "X = {x}: {angle}° vs {exact}°"
        );
        angle
    };
    let (a1, a0) = (angle_at(k), angle_at(k - 1));
    let at_61 = a1 + (a1 - a0) / g.dx * (61.0 - g.x(k));
    eprintln!(
        "rear slope {a1:.3}° at X = {}, continued to X = 61: {at_61:.3}°",
        g.x(k)
    );
    assert!(
        (at_61 - 36.95).abs() < 0.005,
        "rear slope at X = 61: {at_61}°, paper 36.95°"
    );
}

/// Test 1 (Fig. 8), δ0 = 37°: the rear face is at most 36.95° steep in Cartesian terms.
#[test]
fn test1_delta37_rear_rests_with_j_and_climbs_with_nc() {
    let mut j = solver("test1-parabola-45.ron", &["correction=J", "delta0=37"]);
    let start = run_to(&mut j, 0.0);
    let mut front = start.x_min_wet;
    for t in [0.05, 0.1, 0.25, 0.5] {
        let d = run_to(&mut j, t);
        eprintln!(
            "RP45-J  t = {t}: rear {} front {}",
            d.x_max_wet, d.x_min_wet
        );
        assert_eq!(d.x_max_wet, start.x_max_wet, "RP45-J rear moved by t = {t}");
        assert!(
            d.x_min_wet < front,
            "RP45-J front did not advance by t = {t}"
        );
        front = d.x_min_wet;
    }
    let mut nc = solver("test1-parabola-45.ron", &["correction=NC", "delta0=37"]);
    let d = run_to(&mut nc, 0.1);
    eprintln!(
        "RP45-NC t = 0.1: rear {} (from {})",
        d.x_max_wet, start.x_max_wet
    );
    // Margin from this code's output, not the paper (which shows the climb in Fig. 8 without
    // a number): measured 61.16 − 61.00 = 0.16 by t = 0.1 s (docs/tests.md, Test 1).
    assert!(
        d.x_max_wet > start.x_max_wet + 0.1,
        "RP45-NC rear should climb upslope: {}",
        d.x_max_wet
    );
}

/// Test 1 (Fig. 7), δ0 = 30°: both rears spread upslope, NC's further.
#[test]
fn test1_delta30_both_rears_climb_nc_further() {
    let x0 = 60.9975;
    let mut rears = Vec::new();
    for c in ["J", "NC"] {
        let mut s = solver(
            "test1-parabola-45.ron",
            &[&format!("correction={c}"), "delta0=30"],
        );
        let d = run_to(&mut s, 0.25);
        eprintln!("RP45-{c} δ0 = 30°, t = 0.25: rear {}", d.x_max_wet);
        assert!(
            d.x_max_wet > x0 + 0.05,
            "RP45-{c} rear should climb: {}",
            d.x_max_wet
        );
        rears.push(d.x_max_wet);
    }
    // Margins from this code's output (the paper's Fig. 7 gives the ordering, no numbers):
    // measured at t = 0.25 s J 61.21, NC 61.66 (docs/tests.md, Test 1).
    assert!(
        rears[1] > rears[0] + 0.2,
        "NC rear {} should be well above J rear {}",
        rears[1],
        rears[0]
    );
}

/// Test 1 (Fig. 9), δ0 = 52°: the rear stays at rest with every correction that applies J
/// there; NC and J_B̃ (equal to NC here, B̃ = 0) climb.
#[test]
fn test1_delta52_rear_rests_with_every_correction() {
    use repose::physics::correction::Correction;
    for c in Correction::ALL {
        let mut s = solver(
            "test1-parabola-45.ron",
            &[&format!("correction={}", c.label()), "delta0=52"],
        );
        let d = run_to(&mut s, 0.5);
        eprintln!(
            "RP45-{c} δ0 = 52°, t = 0.5: rear {} front {}",
            d.x_max_wet, d.x_min_wet
        );
        if matches!(c, Correction::NC | Correction::JB) {
            assert!(
                d.x_max_wet > 61.1,
                "{c}: rear should climb, at {}",
                d.x_max_wet
            );
        } else {
            assert_eq!(d.x_max_wet, 60.9975, "{c}: rear moved");
        }
        assert!(d.x_min_wet < 59.0, "{c}: the front (53° steep) must move");
    }
}

/// Whether Test 2 at δ0 moves within its first 20 steps.
fn test2_moves(correction: &str, delta0: f64) -> bool {
    let mut s = solver(
        "test2-wedge-45-to-horizontal.ron",
        &[
            &format!("correction={correction}"),
            &format!("delta0={delta0}"),
        ],
    );
    for _ in 0..20 {
        s.step(f64::INFINITY).unwrap();
        if s.moving.contains(&1) {
            return true;
        }
    }
    false
}

/// The smallest δ0 (to 0.005°) at which Test 2 stays at rest.
fn test2_threshold(correction: &str, lo: f64, hi: f64) -> f64 {
    let (mut moves, mut rests) = (lo, hi);
    assert!(test2_moves(correction, moves) && !test2_moves(correction, rests));
    while rests - moves > 0.005 {
        let mid = 0.5 * (moves + rests);
        if test2_moves(correction, mid) {
            moves = mid;
        } else {
            rests = mid;
        }
    }
    rests
}

/// Test 2: at rest for δ0 ≥ arctan 3 with both; J moves just below; NC only ~20 % lower.
#[test]
fn test2_threshold_is_arctan3_with_j_and_about_20_percent_lower_with_nc() {
    let atan3 = 3f64.atan().to_degrees();
    for c in ["J", "NC"] {
        assert!(
            !test2_moves(c, atan3 + 0.01),
            "{c} moved at δ0 = arctan 3 + 0.01°"
        );
    }
    let j = test2_threshold("J", 65.0, 75.0);
    let nc = test2_threshold("NC", 45.0, 65.0);
    eprintln!(
        "Test 2 threshold: RP45-J {j:.3}° (arctan 3 = {atan3:.3}°), RP45-NC {nc:.3}° ({:.1} % lower)",
        100.0 * (1.0 - nc / atan3)
    );
    assert!((j - atan3).abs() < 0.01, "J threshold {j}");
    // On the face ∂X H = 1/√2, so NC holds while tan δ0 ≥ ∂Xη = 1.5: δ0 ≥ 56.31°.
    assert!(
        (nc - 1.5f64.atan().to_degrees()).abs() < 0.5,
        "NC threshold {nc}"
    );
    assert!(nc < 0.82 * atan3);
}

/// Test 5 (Fig. 24), δ0 = 37°, 2D at 480 × 320. Only the centre line of the rear rim is
/// below 37° in Cartesian terms (off the axis the rim is steeper: 37.6° at 0.1 rad), so the
/// corrected rear adjusts by a few cells and stops, while the uncorrected rear keeps climbing.
#[test]
fn test5_delta37_rear_stops_with_j_and_climbs_with_nc() {
    let rear = |c: &str, times: &[f64]| -> Vec<f64> {
        let mut s = solver("test5-parabola-45-2d.ron", &[&format!("correction={c}")]);
        let j0 = s.grid.ny / 2;
        times
            .iter()
            .map(|&t| {
                run_to(&mut s, t);
                rear_of_row(&s, j0)
            })
            .collect()
    };
    let times = [0.1, 0.2, 0.3];
    let x0 = 20.975;
    let j = rear("J", &times);
    let nc = rear("NC", &times);
    eprintln!(
        "Test 5 centre-line rear at t = {times:?}: RP45-J {j:?}, RP45-NC {nc:?} (initial {x0})"
    );
    // Margins from this code's output (Fig. 24 gives the behaviour, no numbers): measured J
    // 20.975 → 21.025, 21.075, 21.075 and NC 21.175, 21.325, 21.525 (docs/tests.md, Test 5; before issue 21, J 21.275 from t = 0.1 s, NC 21.425, 21.725, 21.975).
    assert_eq!(j[1], j[2], "RP45-J rear should have stopped by t = 0.2");
    assert!(j[2] - x0 < 0.35, "RP45-J rear moved {}", j[2] - x0);
    assert!(
        nc[2] > nc[1] && nc[1] > nc[0],
        "RP45-NC rear should keep climbing: {nc:?}"
    );
    assert!(nc[2] - x0 > 2.5 * (j[2] - x0));
}

/// Test 6 (Fig. 26), δ0 = 58°, t = 0.05 s: front 62.76°, rear 50.54°. RP20-J moves only at
/// the front, RP20-NC only at the rear.
#[test]
fn test6_delta58_j_moves_at_front_nc_at_rear() {
    for c in ["J", "NC"] {
        let mut s = solver("test6-cap-20-2d.ron", &[&format!("correction={c}")]);
        run_to(&mut s, 0.05);
        // Moving cells 0.3 m downslope / upslope of the crest of the pile.
        let (front, rear) = measure::moving_ahead_and_behind(&Cells::of(&s), 0.3);
        let xc = {
            let k = (0..s.grid.cells())
                .max_by(|&a, &b| s.state.h[a].total_cmp(&s.state.h[b]))
                .unwrap();
            s.grid.x(k % s.grid.nx)
        };
        eprintln!(
            "Test 6 RP20-{c} t = 0.05: moving cells front {front}, rear {rear} (crest X = {xc})"
        );
        // The zero counts are the paper's claim (Fig. 26: only the front, or only the
        // rear, moves); the 1000 cells are a floor under this code's output (measured 20 366
        // and 8 032 cells before issue 21, 37 076 and 10 076 since: docs/tests.md, Test 6), so that a few moving cells do not pass.
        if c == "J" {
            assert!(front > 1000 && rear == 0, "J: front {front} rear {rear}");
        } else {
            assert!(rear > 1000 && front == 0, "NC: front {front} rear {rear}");
        }
    }
}

/// The downslope end (smallest Cartesian x of a bed point under H > 1 mm) of a 1D deposit.
fn cartesian_front(s: &Solver) -> f64 {
    let plane = (!s.is_general()).then_some(measure::Plane {
        theta: 45.0,
        z0: 0.0,
    });
    measure::cartesian_front(&Cells::of(s), plane, 1e-3)
}

/// Test 2 (Fig. 13), δ0 = 30°, second order, Δx = 5 mm on the slope: the RP45-J deposit is
/// close to the general model's with 𝓗 = 0 (the paper's SHALTOP reference); RP45-NC runs far
/// beyond it.
#[test]
fn test2_rp45_j_deposit_is_close_to_the_reference_and_nc_is_not() {
    let run = |scene: &str, set: &[&str]| {
        let mut s = solver(scene, set);
        s.advance_to(8.0).unwrap();
        s
    };
    let reference = run("test2-wedge-shaltop.ron", &["cells=5000"]);
    let j = run(
        "test2-wedge-45-to-horizontal.ron",
        &["cells=3500", "order=2"],
    );
    let nc = run(
        "test2-wedge-45-to-horizontal.ron",
        &["cells=3500", "order=2", "correction=NC"],
    );
    let (fr, fj, fnc) = (
        cartesian_front(&reference),
        cartesian_front(&j),
        cartesian_front(&nc),
    );
    println!(
        "Test 2 deposit fronts (x, m): general 𝓗 = 0 {fr:.3}, RP45-J {fj:.3} (distance {:.3}), \
         RP45-NC {fnc:.3} (distance {:.3}, outflow {:.2e} of {:.3})",
        (fj - fr).abs(),
        (fnc - fr).abs(),
        nc.outflow,
        nc.mass() + nc.outflow
    );
    // Margins from this code's output (Fig. 13 shows the deposits, no numbers): measured
    // RP45-J 0.35 m from the reference, RP45-NC 6.5 m beyond it (before issue 21; docs/tests.md, Test 2).
    assert!((fj - fr).abs() < 0.5, "RP45-J {fj} vs reference {fr}");
    assert!(fr - fnc > 5.0, "RP45-NC {fnc} vs reference {fr}");
    // The reference leaves nothing on the 45° face (δ0 = 30° < 45°).
    let on_slope: f64 = (0..reference.grid.nx)
        .filter(|&i| reference.grid.x(i) > 0.01)
        .map(|i| reference.state.h[i])
        .sum();
    assert!(on_slope * reference.grid.dx < 1e-6, "{on_slope}");
}

/// Test 3 (Fig. 19), δ0 = 30°, CURV with 𝓗: with C = J the rear barely moves upslope while
/// the uncorrected rear climbs; the front with C = J runs ahead (downslope is −X).
#[test]
fn test3_rear_stays_with_j_climbs_with_nc_and_j_front_is_ahead() {
    let wet = |s: &Solver| -> Vec<f64> {
        (0..s.grid.nx)
            .filter(|&i| s.state.h[i] > 1e-3)
            .map(|i| s.grid.x(i))
            .collect()
    };
    // The highest rear (H > 1 mm) over the first 2 s, and the front at 6 s.
    let run = |c: &str| {
        let mut s = solver(
            "test3-bend-15-45.ron",
            &["cells=3500", &format!("correction={c}")],
        );
        let mut rear = f64::NEG_INFINITY;
        for n in 1..=40 {
            s.advance_to(0.05 * n as f64).unwrap();
            rear = rear.max(*wet(&s).last().unwrap());
        }
        s.advance_to(6.0).unwrap();
        (wet(&s)[0], rear)
    };
    let ((fj, rj), (fnc, rnc)) = (run("J"), run("NC"));
    println!(
        "Test 3 (H > 1 mm): highest rear over 0–2 s CURV-J {rj:.3}, CURV-NC {rnc:.3} \
         (initial 60.995); front at 6 s CURV-J {fj:.3}, CURV-NC {fnc:.3}"
    );
    // Margins from this code's output (Figs. 18, 19 give the ordering, no numbers): measured
    // rears 61.31 (J) and 63.21 (NC), fronts at 6 s 18.17 and 25.35 (docs/tests.md, Test 3).
    assert!(rj - 61.0 < 0.5, "CURV-J rear climbed to {rj}");
    assert!(rnc - 61.0 > 1.5, "CURV-NC rear only at {rnc}");
    assert!(fj < fnc - 2.0, "fronts J {fj} NC {fnc}");
}

/// Test 8 (section 5.8) on the Gray et al. (1999) rasters (regenerated: the 0.22 m cap, the
/// channel axis at y = 0), RP40, Coulomb δ0 = 30°, at the scene's 335 × 101 cells: when
/// RP40-J and RP40-NC stop, under the definitions of `cli::stopwatch`. The experiment
/// stops at 1.79 s and so does the paper's RP40-J; this code does not reproduce it. The
/// study of docs/test8-stop.md (scripts/test8-stop-study.sh: three grids, θ = −35°, −40°,
/// −45°, z0 ± 0.1 m), rerun on issue 21's scheme, measured for RP40-J the kinetic energy
/// below 0.1 % of its peak from 2.464 s (2.443–2.479 over grids and placements), the front
/// slower than 1 cm/s from 1.215 s (1.188–1.268) and every wet cell at rest from 2.661 s
/// (2.625–2.712). (Before issue 21: 2.49 s, 1.45 s and never. With B̃ alone in the
/// reconstruction, B̃ steps 9 mm per cell on the run-out, and a layer thinner than that felt
/// the plane's whole pull but only g h²/2 of the step's push back: a 2 mm film there
/// accelerated against 30° of friction at first order, `physics::off_rest`, and the
/// deposit's thin edges, first order beside a dry cell, crept and never stopped.) RP40-NC
/// stops later
/// by kinetic energy and spreads further, to the domain's end, where its front still moves
/// as material leaves. The tolerances are the study's spreads, not the distance to 1.79 s.
///
/// A regression test, named as such: it pins what this code computes (so that a change of
/// the stop is seen and explained), not the paper's 1.79 s, which it does not reproduce
/// (T8.stop-coulomb-J, "not reproduced", docs/studies.md and docs/test8-stop.md).
#[test]
fn test8_rp40_stop_time_regression_paper_1_79_s_not_reproduced() {
    use repose::cli::run::{RunOptions, run_loaded};
    // From the study (docs/test8-stop.md), 335 × 101 cells, θ = −40°, z0 = 1.2589 m.
    const STOP_KE_J: f64 = 2.464;
    const STOP_FRONT_J: f64 = 1.215;
    const STOP_REST_J: f64 = 2.661;
    // The largest distance of a grid's (168 × 51, 670 × 202) or a placement's (θ = −35°,
    // −45°; z0 ± 0.1 m) stop time from the scene's, rounded up: 0.022 s, 0.054 s, 0.051 s.
    const KE_SPREAD: f64 = 0.03;
    const FRONT_SPREAD: f64 = 0.06;
    const REST_SPREAD: f64 = 0.06;
    let go = |c: &str| {
        let l = load("test8-gray99-rp40.ron", &[&format!("correction={c}")]);
        let out = tempfile::tempdir().unwrap();
        let opts = RunOptions {
            scene: common::scene_path("test8-gray99-rp40.ron"),
            until: Some(3.5),
            out: Some(out.path().to_path_buf()),
            quiet: true,
            ..Default::default()
        };
        run_loaded(&l, &opts).unwrap()
    };
    let (j, nc) = (go("J"), go("NC"));
    let (dj, dnc) = (
        *j.diagnostics.last().unwrap(),
        *nc.diagnostics.last().unwrap(),
    );
    println!(
        "Test 8 RP40 (rasters): J stops (KE) {:?} s, front {:?} s, every wet cell {:?}, front X {:.4}; \
         NC stops (KE) {:?} s, front {:?} s, every wet cell {:?}, front X {:.4}; experiment 1.79 s",
        j.stop_time,
        j.stop_time_front,
        j.stop_time_rest,
        dj.x_max_wet,
        nc.stop_time,
        nc.stop_time_front,
        nc.stop_time_rest,
        dnc.x_max_wet
    );
    let tj = j.stop_time.expect("RP40-J stops (kinetic energy)");
    let fj = j.stop_time_front.expect("RP40-J's front stops");
    assert!(
        (tj - STOP_KE_J).abs() <= KE_SPREAD,
        "RP40-J stops at {tj} s (KE)"
    );
    assert!(
        (fj - STOP_FRONT_J).abs() <= FRONT_SPREAD,
        "RP40-J's front stops at {fj} s"
    );
    // The experiment's (and the paper's RP40-J's) 1.79 s is not asserted: this code's
    // RP40-J stops (KE) about 0.7 s later (docs/test8-stop.md).
    // Every wet cell of RP40-J comes to rest, after its kinetic energy has fallen.
    let rj = j.stop_time_rest.expect("every wet cell of RP40-J at rest");
    assert!(
        (rj - STOP_REST_J).abs() <= REST_SPREAD && rj > tj,
        "RP40-J at rest at {rj} s"
    );
    // NC stops after J by kinetic energy and its front goes further, to the domain's end,
    // where it still moves as material leaves: J > 1 on the run-out (the plane descends,
    // the bed does not) gives J more friction there.
    let tnc = nc.stop_time.expect("RP40-NC stops (kinetic energy)");
    assert!(tnc > tj + 0.05, "J {tj}, NC {tnc}");
    assert!(
        nc.stop_time_front.is_none_or(|fnc| fnc > fj + 0.2),
        "fronts stop: J {fj}, NC {:?}",
        nc.stop_time_front
    );
    assert!(
        dnc.x_max_wet > dj.x_max_wet,
        "fronts J {} NC {}",
        dj.x_max_wet,
        dnc.x_max_wet
    );
    // Walls on three sides and the run-out beyond the raster: no mass leaves.
    assert!((dj.mass / j.diagnostics[0].mass - 1.0).abs() < 1e-12);
}

/// Test 8's general-model claims (§5.8, Figs. 32, 33; T8.general-moving, T8.curvature) at
/// the scene's raster cells (363 × 141; the general model takes the raster's own cells): the
/// general model (SHALTOP-like, C = 1) is still moving at the experiment's stop time, 1.79
/// s (its kinetic energy above 0.1 % of its peak so far, the stop rule of `repose run`, and
/// cells moving), and at t = 1 s its front (the largest X with H > 1 mm) is further with
/// 𝓗 = 0 than with the curvature term, which adds friction where ∂²B > 0.
#[test]
fn test8_general_model_moves_at_1_79_s_and_curvature_slows_its_front() {
    use repose::solver::diagnostics::Diagnostics;
    let mut with = solver("test8-gray99-general.ron", &[]);
    let mut without = solver("test8-gray99-general.ron", &["curvature=false"]);
    let mut peak = 0.0f64;
    let step_to = |s: &mut Solver, t: f64, peak: &mut f64| {
        while s.time() < t {
            s.step(t - s.time()).unwrap();
            *peak = peak.max(Diagnostics::of(s, 1e-6).kinetic_energy);
        }
    };
    step_to(&mut with, 1.0, &mut peak);
    without.advance_to(1.0).unwrap();
    let (fw, fo) = (
        Diagnostics::of(&with, 1e-3).x_max_wet,
        Diagnostics::of(&without, 1e-3).x_max_wet,
    );
    println!("Test 8, general model, fronts at t = 1 s: with 𝓗 {fw:.3}, 𝓗 = 0 {fo:.3}");
    assert!(fo > fw, "T8.curvature: 𝓗 = 0 front {fo} not ahead of {fw}");
    step_to(&mut with, 1.79, &mut peak);
    let d = Diagnostics::of(&with, 1e-6);
    println!(
        "at 1.79 s: kinetic energy {:.3e} of peak {peak:.3e}, {} cells moving",
        d.kinetic_energy, d.moving_cells
    );
    assert!(
        d.kinetic_energy > 1e-3 * peak && d.moving_cells > 0,
        "T8.general-moving: the general model has stopped by 1.79 s"
    );
}

/// Test 7 (§5.7, Figs. 27–29) on a coarse grid (240 × 75, a quarter of the paper's cells per
/// side): the initial cap holds the volume of a spherical cap of footprint radius R =
/// 0.06 m and height r = 0.031 m (the paper's "r = 0.031 m and R = 0.06 m" of Fig. 27, read
/// as the scene reads them; the other reading, R the sphere's radius and r the footprint's,
/// would give a cap 8.6 mm high holding 1.34e-5 m³), π r (3R² + r²)/6 = 1.9090e-4 m³, to the
/// quadrature of the cap's edge (measured 9e-6 relative at the paper's 960 × 300; bound
/// 2e-3 here); and during the flow the front of RP23-J runs ahead of RP23-NC's (T7.front),
/// RP23-Mixed's within a cell of NC's.
#[test]
fn test7_cap_volume_and_j_front_ahead() {
    use repose::solver::diagnostics::Diagnostics;
    let (big_r, r) = (0.06f64, 0.031f64);
    let exact = std::f64::consts::PI * r * (3.0 * big_r * big_r + r * r) / 6.0;
    let go = |c: &str| {
        solver(
            "test7-pouliquen-cap-23.ron",
            &["cells=240x75", &format!("correction={c}")],
        )
    };
    let (mut j, mut nc, mut mixed) = (go("J"), go("NC"), go("Mixed"));
    let v = j.mass();
    println!("Test 7 cap: volume {v:.6e} m³, π r (3R² + r²)/6 = {exact:.6e} m³");
    assert!(
        (v - exact).abs() < 2e-3 * exact,
        "cap volume {v} vs {exact}"
    );
    let dx = j.grid.dx;
    for t in [0.5, 1.0] {
        let front = |s: &mut Solver| {
            s.advance_to(t).unwrap();
            Diagnostics::of(s, 1e-4).x_min_wet
        };
        let (fj, fnc, fm) = (front(&mut j), front(&mut nc), front(&mut mixed));
        println!("t = {t}: fronts (X, H > 0.1 mm) J {fj:.4}, NC {fnc:.4}, Mixed {fm:.4}");
        assert!(
            fj < fnc - dx,
            "t = {t}: J's front {fj} not ahead of NC's {fnc}"
        );
        assert!(
            (fm - fnc).abs() <= dx * 1.01,
            "t = {t}: Mixed {fm} vs NC {fnc}"
        );
    }
}

/// Test 4 (section 5.4, Fig. 21) in its first stages, on the 35° plane where B̃ = 0, at a
/// quarter of the paper's resolution (500 cells of 4 mm): RP35-NC and RP35-Mixed* have the
/// same front (Mixed* applies J only where |U| ≤ 0.1 |U|max, behind the fast front), and
/// RP35-J "extends further down the slope", more than five cells ahead; no mass is made or
/// lost (what leaves the domain is counted as outflow). The deposit (Fig. 22) forms on the
/// floor after the plane, whose geometry the paper does not give: T4.runout is "no data".
#[test]
fn test4_first_stages_nc_and_mixedstar_fronts_together_j_ahead() {
    use repose::solver::diagnostics::Diagnostics;
    let go = |c: &str| {
        solver(
            "test4-viroulet-35.ron",
            &["cells=500", &format!("correction={c}")],
        )
    };
    let (mut j, mut nc, mut ms) = (go("J"), go("NC"), go("Mixed*"));
    let m0 = nc.mass();
    let dx = nc.grid.dx;
    for t in [0.2, 0.4, 0.8] {
        let front = |s: &mut Solver| {
            s.advance_to(t).unwrap();
            let m = s.mass() + s.outflow;
            assert!((m - m0).abs() < 1e-12 * m0, "t = {t}: mass {m} vs {m0}");
            Diagnostics::of(s, 1e-3).x_min_wet
        };
        let (fj, fnc, fm) = (front(&mut j), front(&mut nc), front(&mut ms));
        println!("t = {t}: fronts (X, H > 1 mm) J {fj:.4}, NC {fnc:.4}, Mixed* {fm:.4}");
        assert!(
            (fm - fnc).abs() <= dx * 1.01,
            "t = {t}: Mixed* {fm} vs NC {fnc}"
        );
        assert!(
            fj < fnc - 5.0 * dx,
            "t = {t}: J's front {fj} not ahead of NC's {fnc}"
        );
    }
}

//! Physics tests of the solver: exact rest below the threshold, exact and analytic
//! solutions, conservation and positivity. Each asserts a number from physics, except the
//! few that check a refusal of bad input (a bad source, the centred criterion on the general
//! model).

mod common;

use common::{assert_exact_rest, run_to, solver_from};
use repose::solver::Solver;

/// A scene on a plane of slope `theta` with a mound `mass`, friction `friction`.
fn mound_scene(domain: &str, theta: f64, mass: &str, friction: &str, order: u8) -> String {
    format!(
        "Scene(name: \"mound\", model: ReferencePlane(theta: {theta}), domain: {domain},
          mass: {mass}, friction: {friction}, correction: J, cfl: 0.9, order: {order}, t_end: 1.0)"
    )
}

mod exact_rest {
    use super::*;

    // A mound of height 0.1 m and half-width 1 m (|∂X H| ≤ 0.2) on a 30° plane: the steepest
    // Cartesian free-surface slope is atan((tan30° + 0.2 cos30°)/(1 − 0.2 sin30°)) = 39.8°.
    const MOUND_1D: &str = "Paraboloid(center: (5.0, 0.0), amplitude: 0.1, radius: 1.0)";
    const LINE: &str = "Line(x: (2.0, 8.0), cells: 600)";

    #[test]
    fn coulomb_1d_first_and_second_order() {
        for order in [1, 2] {
            let s = solver_from(&mound_scene(
                LINE,
                30.0,
                MOUND_1D,
                "Coulomb(delta0: 40.5)",
                order,
            ));
            assert_exact_rest(s, 10_000);
        }
    }

    #[test]
    fn the_same_mound_moves_just_above_its_steepest_slope() {
        // Guard against a test that cannot fail: 39.0° < 39.8°, so the front must move.
        let mut s = solver_from(&mound_scene(
            LINE,
            30.0,
            MOUND_1D,
            "Coulomb(delta0: 39.0)",
            1,
        ));
        for _ in 0..10 {
            s.step(f64::INFINITY).unwrap();
        }
        assert!(s.moving.contains(&1));
    }

    /// A release that stops comes to rest exactly at second order too, and then stays at
    /// rest bit for bit: the cells that friction holds at both of Heun's stages are at rest
    /// (`solver::heun`, "cells at rest"; before, Heun's average kept half of their momentum,
    /// which halved every step, so the column kept 20 cells creeping at up to 9e-5 m/s at
    /// t = 3 s and the pile most of its deposit below 1 mm/s).
    #[test]
    fn releases_that_stop_come_to_rest_exactly_at_second_order() {
        for (scene, cells) in [
            ("column-collapse-1d.ron", "cells=400"),
            ("pile-gentle-slope-2d.ron", "cells=60x48"),
        ] {
            let mut s = common::load(scene, &[cells, "order=2"]).build().unwrap();
            s.advance_to(3.0).unwrap();
            let moving = s.moving.iter().filter(|&&m| m != 0).count();
            assert_eq!(moving, 0, "{scene}: {moving} cells still moving at t = 3 s");
            let h = s.state.h.clone();
            assert!(h.iter().filter(|&&x| x > 0.0).count() > 50);
            for _ in 0..2000 {
                s.step(f64::INFINITY).unwrap();
            }
            assert!(s.state.qx.iter().chain(&s.state.qy).all(|&q| q == 0.0));
            assert_eq!(
                common::changed_bits(&h, &s.state.h),
                0,
                "{scene}: H changed after coming to rest"
            );
        }
    }

    #[test]
    fn pouliquen_1d() {
        // On 10°, |∂X H| ≤ 0.15: steepest Cartesian slope 18.4°, below μ_start ≥ tan 22.2°.
        let mass = "Paraboloid(center: (5.0, 0.0), amplitude: 0.075, radius: 1.0)";
        let f = "Pouliquen(beta: 0.136, L: 0.00065, gamma: 0.001, delta1: 21.0, delta2: 30.7, delta3: 22.2)";
        for order in [1, 2] {
            assert_exact_rest(
                solver_from(&mound_scene(LINE, 10.0, mass, f, order)),
                10_000,
            );
        }
    }

    /// Pouliquen's threshold bracketed as the Coulomb ones are. In 1D a face between two
    /// cells at rest is held when the Cartesian chord between their free-surface points is
    /// at most as steep as μ_start(h̄_f) (C = |J|: |S_f|/|J_f| is the chord's slope, module
    /// docs of `solver::rp`), so the mound rests exactly when tan δ3 ≥ max over faces of
    /// (tan chord_f − T(h̄_f)), T(h) = (tan δ2 − tan δ1)/(1 + h/L) the thickness term of
    /// μ_start. That threshold is computed from the built solver's cells (no run); the mound
    /// must rest bit for bit 10 000 steps 0.01° above it and move 0.01° below it (the hold's
    /// round-off allowance, 16 ε of the slope's terms, is far below 0.01°), orders 1 and 2.
    /// On 20°, |∂X H| ≤ 0.15: the threshold is near 27°, between δ1 and δ2.
    #[test]
    fn pouliquen_1d_rests_just_above_and_moves_just_below_its_threshold() {
        let mass = "Paraboloid(center: (5.0, 0.0), amplitude: 0.075, radius: 1.0)";
        let law = |d3: f64| {
            format!(
                "Pouliquen(beta: 0.136, L: 0.00065, gamma: 0.001, delta1: 21.0, delta2: 30.7, delta3: {d3})"
            )
        };
        let build =
            |d3: f64, order: u8| solver_from(&mound_scene(LINE, 20.0, mass, &law(d3), order));
        let s = build(25.0, 1);
        let thickness_term = |h: f64| s.physics.friction.mu_start(h) - 25f64.to_radians().tan();
        let h = &s.state.h;
        let need = (0..s.grid.nx - 1)
            .filter(|&i| h[i] > 0.0 || h[i + 1] > 0.0)
            .map(|i| {
                let (xl, zl, _) = s.point(i, 0, h[i]);
                let (xr, zr, _) = s.point(i + 1, 0, h[i + 1]);
                ((zr - zl) / (xr - xl)).abs() - thickness_term(0.5 * (h[i] + h[i + 1]))
            })
            .fold(f64::NEG_INFINITY, f64::max);
        let d3 = need.atan().to_degrees();
        eprintln!("Pouliquen mound on 20°: rests for δ3 ≥ {d3:.4}°");
        assert!(d3 > 21.0 && d3 < 30.7, "threshold {d3}° outside [δ1, δ2]");
        for order in [1, 2] {
            assert_exact_rest(build(d3 + 0.01, order), 10_000);
            let mut s = build(d3 - 0.01, order);
            s.step(f64::INFINITY).unwrap();
            let h0 = build(d3 - 0.01, order).state.h;
            assert!(
                s.moving.contains(&1) || s.state.h != h0,
                "order {order}: at rest 0.01° below the threshold {d3}°"
            );
        }
    }

    /// The 2D Pouliquen mound's threshold bracketed: δ3* found by bisection to 0.001° on
    /// whether one step from the pile changes anything (a state whose every face is held
    /// does not change by a bit, and one with an open face exchanges mass or momentum), then
    /// the pile must rest bit for bit 10 000 steps 0.01° above δ3* and move 0.01° below it.
    /// δ3* cannot be below the threshold of the X faces of the centre row alone (their
    /// tangential slope is zero by symmetry, so they are held exactly when the 1D criterion
    /// of the test above holds), which is computed from the cells and checked.
    #[test]
    fn pouliquen_2d_rests_just_above_and_moves_just_below_its_threshold() {
        let domain = "Plane(x: (3.5, 6.5), y: (-1.2, 1.2), cells: (60, 48))";
        let mass = "Paraboloid(center: (5.0, 0.0), amplitude: 0.075, radius: 1.0)";
        let build = |d3: f64| {
            solver_from(&mound_scene(
                domain,
                20.0,
                mass,
                &format!(
                    "Pouliquen(beta: 0.136, L: 0.00065, gamma: 0.001, delta1: 21.0, delta2: 30.7, delta3: {d3})"
                ),
                1,
            ))
        };
        let changes = |d3: f64| {
            let mut s = build(d3);
            let h0 = s.state.h.clone();
            s.step(f64::INFINITY).unwrap();
            s.state.h != h0 || s.moving.contains(&1)
        };
        let (mut lo, mut hi) = (21.0, 30.0);
        assert!(
            changes(lo) && !changes(hi),
            "the threshold is not in [21°, 30°]"
        );
        while hi - lo > 1e-3 {
            let mid = 0.5 * (lo + hi);
            if changes(mid) { lo = mid } else { hi = mid }
        }
        // The centre row's X faces alone.
        let s = build(25.0);
        let (g, h) = (&s.grid, &s.state.h);
        let j = g.ny / 2;
        let t = |h: f64| s.physics.friction.mu_start(h) - 25f64.to_radians().tan();
        let row = (0..g.nx - 1)
            .filter(|&i| h[g.idx(i, j)] > 0.0 || h[g.idx(i + 1, j)] > 0.0)
            .map(|i| {
                let (hl, hr) = (h[g.idx(i, j)], h[g.idx(i + 1, j)]);
                let (xl, zl, _) = s.point(i, j, hl);
                let (xr, zr, _) = s.point(i + 1, j, hr);
                ((zr - zl) / (xr - xl)).abs() - t(0.5 * (hl + hr))
            })
            .fold(f64::NEG_INFINITY, f64::max)
            .atan()
            .to_degrees();
        eprintln!(
            "2D Pouliquen mound on 20°: rests for δ3 ≥ {hi:.4}° (centre row alone {row:.4}°)"
        );
        assert!(
            hi >= row - 1e-3,
            "threshold {hi}° below the centre row's {row}°"
        );
        assert_exact_rest(build(hi + 0.01), 10_000);
        assert!(
            changes(hi - 0.01),
            "at rest 0.01° below the threshold {hi}°"
        );
    }

    #[test]
    fn coulomb_and_pouliquen_2d() {
        // A 2D mound on 10°: |∇H| ≤ 0.15; the driving slope stays below 20°.
        let domain = "Plane(x: (3.5, 6.5), y: (-1.2, 1.2), cells: (60, 48))";
        let mass = "Paraboloid(center: (5.0, 0.0), amplitude: 0.075, radius: 1.0)";
        let coulomb = "Coulomb(delta0: 22.0)";
        let pouliquen = "Pouliquen(beta: 0.136, L: 0.00065, gamma: 0.001, delta1: 21.0, delta2: 30.7, delta3: 22.2)";
        for (f, order) in [(coulomb, 1), (pouliquen, 1), (coulomb, 2)] {
            assert_exact_rest(
                solver_from(&mound_scene(domain, 10.0, mass, f, order)),
                10_000,
            );
        }
        // And the same 2D mound moves on a friction angle below its steepest slope.
        let mut s = solver_from(&mound_scene(domain, 10.0, mass, "Coulomb(delta0: 15.0)", 1));
        for _ in 0..10 {
            s.step(f64::INFINITY).unwrap();
        }
        assert!(s.moving.contains(&1));
    }
}

mod analytic {
    use super::*;

    /// Mangeney, Heinrich & Roche (2000): dam break on an incline with Coulomb friction.
    /// Along-slope coordinate s = −X / cosθ (downhill positive), dam at s = 0.
    fn dam_break_l1(cells: usize, order: u8) -> f64 {
        let dam = repose::study::exact::DamBreak::default();
        let mut s = solver_from(&dam.scene(cells, order));
        s.advance_to(dam.t).unwrap();
        let x: Vec<f64> = (0..cells).map(|i| s.grid.x(i)).collect();
        dam.l1(&x, &s.state.h, s.grid.dx)
    }

    #[test]
    fn mangeney_dam_break_converges() {
        let e: Vec<f64> = [260, 520, 1040]
            .iter()
            .map(|&n| dam_break_l1(n, 1))
            .collect();
        let p1 = (e[0] / e[1]).log2();
        let p2 = (e[1] / e[2]).log2();
        eprintln!("dam break L1 errors {e:?}, observed orders {p1:.3} {p2:.3}");
        assert!(p1 >= 0.7 && p2 >= 0.7, "orders {p1} {p2}, errors {e:?}");
        // The mass is 4 m of reservoir: the error is a small fraction of it.
        assert!(e[2] < 0.02 * 4.0, "{e:?}");
        // Second order is more accurate on the same grid.
        let e2 = dam_break_l1(520, 2);
        eprintln!("second order L1 error on 520 cells {e2:.4e}");
        assert!(e2 < e[1], "second order {e2} vs first {}", e[1]);
    }

    fn uniform_layer(delta: f64, u0: f64, two_d: bool) -> Solver {
        let domain = if two_d {
            "Plane(x: (0.0, 2.0), y: (0.0, 1.0), cells: (20, 10))"
        } else {
            "Line(x: (0.0, 2.0), cells: 50)"
        };
        // Downhill is −X: a downhill speed u0 is U = −u0.
        let text = format!(
            "Scene(name: \"layer\", model: ReferencePlane(theta: 30.0), domain: {domain},
               boundaries: Boundaries(x_min: Periodic, x_max: Periodic, y_min: Periodic, y_max: Periodic),
               mass: Thickness(\"0.5\"), initial_velocity: ({}, 0.0),
               friction: Coulomb(delta0: {delta}), correction: J, cfl: 0.9, t_end: 3.0)",
            -u0
        );
        solver_from(&text)
    }

    #[test]
    fn uniform_layer_accelerates_as_g_sin_minus_mu_cos() {
        let (th, g) = (30f64.to_radians(), 9.81);
        for two_d in [false, true] {
            let mut s = uniform_layer(20.0, 2.0, two_d);
            for t in [0.25, 0.5, 1.0] {
                s.advance_to(t).unwrap();
                let u = 2.0 + g * (th.sin() - 20f64.to_radians().tan() * th.cos()) * t;
                for k in 0..s.grid.cells() {
                    let (uu, vv) = s.state.velocity(k);
                    assert!((-uu - u).abs() < 1e-12 * u, "t = {t}: {} vs {u}", -uu);
                    assert_eq!(vv, 0.0);
                    assert_eq!(s.state.h[k], 0.5);
                }
            }
        }
    }

    #[test]
    fn uniform_layer_stops_at_u0_over_g_mu_cos_minus_sin_and_stays() {
        let (th, g, u0) = (30f64.to_radians(), 9.81, 2.0);
        let mu = 40f64.to_radians().tan();
        let t_stop = u0 / (g * (mu * th.cos() - th.sin()));
        for two_d in [false, true] {
            let mut s = uniform_layer(40.0, u0, two_d);
            let mut stopped_at = None;
            let mut last_u = u0;
            while s.time() < 3.0 {
                s.step(3.0 - s.time()).unwrap();
                let u = -s.state.velocity(0).0;
                assert!(u >= 0.0, "friction reversed the velocity: {u}");
                assert!(u <= last_u, "friction accelerated the layer");
                last_u = u;
                if u == 0.0 && stopped_at.is_none() {
                    stopped_at = Some((s.time(), s.last_dt));
                }
                if stopped_at.is_some() {
                    assert_eq!(u, 0.0, "started again at t = {}", s.time());
                }
                if s.time() < t_stop - s.last_dt {
                    let exact = u0 + g * (th.sin() - mu * th.cos()) * s.time();
                    assert!(
                        (u - exact).abs() < 1e-12,
                        "t = {}: {u} vs {exact}",
                        s.time()
                    );
                }
            }
            // The projection stops the layer in the step during which it would reverse.
            let (t, dt) = stopped_at.expect("the layer never stopped");
            assert!(
                t >= t_stop && t < t_stop + dt,
                "stopped at {t}, expected {t_stop} (Δt = {dt})"
            );
            assert!(s.state.h.iter().all(|&h| h == 0.5));
        }
    }
}

mod conservation {
    use super::*;
    use common::load;

    #[test]
    fn mass_to_round_off_and_positivity_on_test1() {
        for set in [
            &["correction=J"][..],
            &["correction=NC", "order=2"][..],
            &["correction=Mixed*", "delta0=30"][..],
        ] {
            let mut s = load("test1-parabola-45.ron", set).build().unwrap();
            let m0 = s.mass();
            while s.time() < 0.4 {
                s.step(0.4 - s.time()).unwrap();
                assert!(
                    s.state.h.iter().all(|&h| h >= 0.0),
                    "negative thickness at t = {}",
                    s.time()
                );
            }
            let rel = (s.mass() + s.outflow - m0).abs() / m0;
            assert!(rel < 1e-12, "{set:?}: relative mass error {rel:e}");
            assert_eq!(s.outflow, 0.0);
        }
    }

    #[test]
    fn outflow_through_open_boundaries_is_accounted() {
        // The dam break runs out of a short domain: what is missing has left through the edge.
        let text = "Scene(name: \"out\", model: ReferencePlane(theta: 35.0), domain: Line(x: (-1.0, 1.0), cells: 200),
            boundaries: Boundaries(x_max: Wall), mass: Thickness(\"if(X > 0, 0.5, 0)\"),
            friction: Coulomb(delta0: 20.0), correction: NC, cfl: 0.9, order: 2, t_end: 1.0)";
        let mut s = solver_from(text);
        let m0 = s.mass();
        run_to(&mut s, 1.5);
        assert!(
            s.outflow > 0.5 * m0,
            "expected most of the mass to leave, outflow {}",
            s.outflow
        );
        let rel = (s.mass() + s.outflow - m0).abs() / m0;
        assert!(rel < 1e-12, "relative mass error {rel:e}");
    }

    #[test]
    fn test5_stays_symmetric_in_y() {
        let mut s = load("test5-parabola-45-2d.ron", &["correction=J"])
            .build()
            .unwrap();
        let m0 = s.mass();
        run_to(&mut s, 0.15);
        let g = s.grid.clone();
        let hmax = s.state.h.iter().cloned().fold(0.0, f64::max);
        let mut worst: f64 = 0.0;
        for j in 0..g.ny / 2 {
            for i in 0..g.nx {
                let (a, b) = (g.idx(i, j), g.idx(i, g.ny - 1 - j));
                worst = worst.max((s.state.h[a] - s.state.h[b]).abs());
                worst = worst.max((s.state.qx[a] - s.state.qx[b]).abs() / hmax);
                worst = worst.max((s.state.qy[a] + s.state.qy[b]).abs() / hmax);
            }
        }
        assert!(worst <= 1e-12 * hmax, "asymmetry {worst:e} (max H {hmax})");
        assert!(((s.mass() - m0) / m0).abs() < 1e-12);
    }
}

mod lakes {
    //! A layer whose Cartesian free surface is horizontal is a lake at rest: it must stay
    //! exactly at rest for every δ0 ≥ 0 (δ0 = 0 is a frictionless lake), in both models,
    //! 1D and 2D, at both orders, shorelines included, where the wet cells meet a dry bed
    //! that rises above the lake.
    use super::*;

    fn lake(model: &str, domain: &str, bed: &str, delta0: f64, order: u8) -> Solver {
        solver_from(&format!(
            "Scene(name: \"lake\", model: {model}, domain: {domain}, bed: {bed},
              mass: Surface(\"1.0\"), friction: Coulomb(delta0: {delta0}), correction: J,
              cfl: 0.5, order: {order}, t_end: 1.0)"
        ))
    }

    // A bowl of B̃ on a 20° plane (RPθ) and a Cartesian bowl (general model): the level
    // z = 1 wets about half of each, between two shorelines on rising beds.
    const RP: &str = "ReferencePlane(theta: 20.0)";
    const RP_BOWL_1D: &str = "Offset(\"0.5*(X-2)^2\")";
    const RP_BOWL_2D: &str = "Offset(\"0.5*((X-2)^2 + Y^2)\")";
    const GEN: &str = "Topography(curvature: true)";
    const GEN_BOWL_1D: &str = "Cartesian(\"0.8 + 0.5*(x-2)^2\")";
    const GEN_BOWL_2D: &str = "Cartesian(\"0.8 + 0.5*((x-2)^2 + y^2)\")";
    const LINE: &str = "Line(x: (0.0, 4.0), cells: 400)";
    const PLANE: &str = "Plane(x: (0.0, 4.0), y: (-2.0, 2.0), cells: (60, 60))";

    #[test]
    fn rp_lake_1d_stays_at_rest_for_any_friction() {
        for delta0 in [0.0, 1.0, 20.0] {
            for order in [1, 2] {
                assert_exact_rest(lake(RP, LINE, RP_BOWL_1D, delta0, order), 3000);
            }
        }
    }

    #[test]
    fn rp_lake_2d_stays_at_rest_for_any_friction() {
        for delta0 in [0.0, 1.0] {
            for order in [1, 2] {
                assert_exact_rest(lake(RP, PLANE, RP_BOWL_2D, delta0, order), 500);
            }
        }
    }

    #[test]
    fn general_lake_1d_stays_at_rest_for_any_friction() {
        for delta0 in [0.0, 1.0, 20.0] {
            for order in [1, 2] {
                assert_exact_rest(lake(GEN, LINE, GEN_BOWL_1D, delta0, order), 3000);
            }
        }
    }

    #[test]
    fn general_lake_2d_stays_at_rest_for_any_friction() {
        for delta0 in [0.0, 1.0] {
            for order in [1, 2] {
                assert_exact_rest(lake(GEN, PLANE, GEN_BOWL_2D, delta0, order), 500);
            }
        }
    }
}

mod rest_criterion {
    //! The discrete rest criterion beside a held face (`solver::RestCriterion`, issue 16
    //! item 2). The centred one keeps every state whose faces are all held exactly at rest,
    //! as the one-sided one does, and differs where a cell at rest has one held face and one
    //! open face.
    use super::*;
    use repose::solver::RestCriterion;

    fn with_rest(text: &str, rest: &str) -> Solver {
        let s = text.trim_end().strip_suffix(')').unwrap();
        solver_from(&format!("{s}, rest_criterion: {rest})"))
    }

    #[test]
    fn centred_keeps_piles_and_lakes_exactly_at_rest() {
        // The mounds of `exact_rest` (1D on 30°, 2D on 10°) and the lakes in a bowl of B̃.
        let mound_1d = "Paraboloid(center: (5.0, 0.0), amplitude: 0.1, radius: 1.0)";
        let mound_2d = "Paraboloid(center: (5.0, 0.0), amplitude: 0.075, radius: 1.0)";
        let plane = "Plane(x: (3.5, 6.5), y: (-1.2, 1.2), cells: (60, 48))";
        for order in [1, 2] {
            let line = "Line(x: (2.0, 8.0), cells: 600)";
            let s = with_rest(
                &mound_scene(line, 30.0, mound_1d, "Coulomb(delta0: 40.5)", order),
                "Centred",
            );
            assert_eq!(s.numerics.rest, RestCriterion::Centred);
            assert_exact_rest(s, 3000);
            let s = with_rest(
                &mound_scene(plane, 10.0, mound_2d, "Coulomb(delta0: 22.0)", order),
                "Centred",
            );
            assert_exact_rest(s, 1000);
            for (domain, bed, n) in [
                (
                    "Line(x: (0.0, 4.0), cells: 400)",
                    "Offset(\"0.5*(X-2)^2\")",
                    3000,
                ),
                (
                    "Plane(x: (0.0, 4.0), y: (-2.0, 2.0), cells: (60, 60))",
                    "Offset(\"0.5*((X-2)^2 + Y^2)\")",
                    500,
                ),
            ] {
                for delta0 in [0.0, 1.0] {
                    let lake = format!(
                        "Scene(name: \"lake\", model: ReferencePlane(theta: 20.0), domain: {domain},
                          bed: {bed}, mass: Surface(\"1.0\"), friction: Coulomb(delta0: {delta0}),
                          correction: J, cfl: 0.5, order: {order}, t_end: 1.0)"
                    );
                    assert_exact_rest(with_rest(&lake, "Centred"), n);
                }
            }
        }
    }

    /// A layer at rest on a horizontal plane (C = 1 for NC) whose free surface has slope
    /// s1 = 0.8 μ left of a cell centre and s2 = 1.5 μ right of it (μ = tan 30°): the faces on
    /// the gentle side are held, those on the steep side are not. The cell at the kink has one
    /// held and one open face, its centred driving slope is ½(s1 + s2) = 1.15 μ, above the
    /// friction, and the open face's half alone is ½ s2 = 0.75 μ, below it.
    fn kink(rest: &str, order: u8) -> Solver {
        let mu = 30f64.to_radians().tan();
        let (s1, s2) = (0.8 * mu, 1.5 * mu);
        with_rest(
            &format!(
                "Scene(name: \"kink\", model: ReferencePlane(theta: 0.0),
                  domain: Line(x: (-1.0, 1.0), cells: 200),
                  mass: Thickness(\"1 - if(X < 0.005, {s1}, {s2}) * (X - 0.005)\"),
                  friction: Coulomb(delta0: 30.0), correction: NC, cfl: 0.5, order: {order},
                  t_end: 1.0)"
            ),
            rest,
        )
    }

    #[test]
    fn the_cell_beside_a_held_face_moves_when_its_centred_slope_exceeds_the_friction() {
        let k = 100; // the cell whose centre is the kink, X = 0.005
        for order in [1, 2] {
            let mut one_sided = kink("OneSided", order);
            let mut centred = kink("Centred", order);
            assert!((one_sided.grid.x(k) - 0.005).abs() < 1e-12);
            let h0 = centred.state.h.clone();
            one_sided.step(f64::INFINITY).unwrap();
            centred.step(f64::INFINITY).unwrap();
            // Both: the steep side moves, the gentle side (every face held) stays exactly.
            for s in [&one_sided, &centred] {
                assert!(
                    s.moving[k + 1] == 1 && s.moving[k + 5] == 1,
                    "order {order}"
                );
                for (i, h) in h0.iter().enumerate().take(k - 2) {
                    assert_eq!(s.state.h[i].to_bits(), h.to_bits(), "cell {i}");
                    assert_eq!(s.state.qx[i], 0.0, "cell {i}");
                }
            }
            // The kink cell: held by the one-sided criterion (no momentum; at second order
            // its open face may pass it mass from the side that moves, which flags it as
            // moving), set moving by the centred one, downslope (towards +X), as the
            // continuum's criterion says.
            assert_eq!(
                one_sided.state.qx[k], 0.0,
                "order {order}: one-sided holds the kink"
            );
            assert_eq!(
                centred.moving[k], 1,
                "order {order}: centred moves the kink"
            );
            assert!(centred.state.qx[k] > 0.0);
        }
    }

    #[test]
    fn the_general_model_refuses_the_centred_criterion() {
        let text = "Scene(name: \"g\", model: Topography(curvature: true),
            domain: Line(x: (-2.0, 2.0), cells: 40), bed: Cartesian(\"0.3 * x * x\"),
            mass: Thickness(\"0.05\"), friction: Coulomb(delta0: 30.0), correction: J,
            cfl: 0.5, t_end: 1.0,
            rest_criterion: Centred)";
        let e = repose::scene::LoadedScene::parse(text, "g.ron")
            .unwrap_err()
            .to_string();
        assert!(e.contains("g.ron:5") && e.contains("RPθ"), "{e}");
        let mut l =
            repose::scene::LoadedScene::parse(&text.replace("Centred", "OneSided"), "g.ron")
                .unwrap();
        let e =
            repose::scene::overrides::apply(&mut l.scene, "rest_criterion=centred").unwrap_err();
        assert!(
            e.contains("--set rest_criterion") && e.contains("RPθ"),
            "{e}"
        );
        assert_eq!(l.scene.rest(), RestCriterion::OneSided);
        let e = repose::scene::overrides::apply(&mut l.scene, "rest_criterion=middle").unwrap_err();
        assert!(
            e.contains("onesided, centred") && e.contains("'middle'"),
            "{e}"
        );
    }
}

mod walls {
    //! A wall supplies a normal reaction: it can hold material that presses against it, but
    //! it cannot pull. A layer against an upslope wall feels its whole downslope weight and,
    //! with δ0 < θ, slides away from the wall, all of it.
    use super::*;

    /// Volume of the material in the cells of a 1D run whose centre lies beyond X = `x`.
    fn volume_beyond(s: &Solver, x: f64) -> f64 {
        (0..s.grid.nx)
            .filter(|&i| s.grid.x(i) > x)
            .map(|i| s.volume(i))
            .sum()
    }

    /// A uniform 0.5 mm layer on X ∈ [1, 2] of a 30° plane (RPθ: the bed rises with X, so
    /// downslope is −X) against a wall at X = 2, δ0 = 20°. The layer slides at
    /// a = g(sinθ − tanδ0 cosθ) = 1.81 m/s²; its rear is a rarefaction whose dry edge moves
    /// at 2c = 2√(g cosθ H) = 0.13 m/s against the flow, so it leaves the wall at
    /// t = 2c/a = 0.07 s and at t = 0.5 s lies ½at² − 2ct = 0.16 m from it. No material may
    /// be left within 0.1 m of the wall (numerical diffusion spreads the edge by a few cells
    /// of 1 cm, far less than the 6 cm margin).
    #[test]
    fn a_layer_slides_away_from_an_upslope_wall() {
        for order in [1, 2] {
            let mut s = solver_from(&format!(
                "Scene(name: \"wall\", model: ReferencePlane(theta: 30.0),
                  domain: Line(x: (-2.0, 2.0), cells: 400), boundaries: (x_max: Wall),
                  mass: Thickness(\"if(X > 1, 0.0005, 0)\"), friction: Coulomb(delta0: 20.0),
                  correction: J, cfl: 0.5, order: {order}, t_end: 1.0)"
            ));
            let m0 = s.mass();
            run_to(&mut s, 0.5);
            let near = volume_beyond(&s, 1.9);
            assert!(
                near < 1e-6 * m0,
                "order {order}: {near:e} m³ of {m0:e} left within 0.1 m of the wall"
            );
            assert!((s.mass() - m0).abs() < 1e-12 * m0, "a wall loses no mass");
        }
    }

    /// Without a wall, the same: the layer's rear, where the dry bed upslope rises above
    /// its 0.5 mm surface, is a shoreline that nothing can cross, but the layer's own
    /// surface is as steep as the plane (30° > δ0 = 20°), so it slides: at t = 0.5 s its
    /// rear edge is at 2 − ½at² + 2ct = 1.84, and less than 1e-4 of the mass lies within
    /// 0.1 m of where the rear was (numerical diffusion of the edge leaves ~1e-5; one cell
    /// of the layer stuck there would hold 1e-2).
    #[test]
    fn a_thin_rear_on_a_steep_slope_slides() {
        for order in [1, 2] {
            let mut s = solver_from(&format!(
                "Scene(name: \"rear\", model: ReferencePlane(theta: 30.0),
                  domain: Line(x: (-2.0, 3.0), cells: 500),
                  mass: Thickness(\"if(X > 1, if(X < 2, 0.0005, 0), 0)\"),
                  friction: Coulomb(delta0: 20.0), correction: J, cfl: 0.5, order: {order},
                  t_end: 1.0)"
            ));
            let m0 = s.mass();
            run_to(&mut s, 0.5);
            let near = volume_beyond(&s, 1.9);
            assert!(
                near < 1e-4 * m0,
                "order {order}: {near:e} m³ of {m0:e} left within 0.1 m of the rear"
            );
        }
    }

    /// The same on the general model over the bed z = tan30° x (second order, which these
    /// scenes use: at first order a layer thinner than the bed step between two cells feels
    /// only part of its weight, `solver::general`).
    /// (It failed while the wall's ghost mirrored the bed: issue 16, item 3.)
    #[test]
    fn general_layer_slides_away_from_an_upslope_wall() {
        let mut s = solver_from(
            "Scene(name: \"wall\", model: Topography(curvature: true),
              domain: Line(x: (-2.0, 2.0), cells: 400), boundaries: (x_max: Wall),
              bed: Cartesian(\"tan(rad(30))*x\"),
              mass: Thickness(\"if(X > 1, 0.0005, 0)\"), friction: Coulomb(delta0: 20.0),
              correction: J, cfl: 0.5, order: 2, t_end: 1.0)",
        );
        let m0 = s.mass();
        run_to(&mut s, 0.5);
        let near = volume_beyond(&s, 1.9);
        assert!(
            near < 1e-6 * m0,
            "{near:e} m³ of {m0:e} left within 0.1 m of the wall"
        );
    }

    /// The general model against a downslope wall: the ghost mirrors the edge cell (the
    /// continued bed would fall away), the wall holds what presses against it, and a layer
    /// on a slope gentler than δ0 next to an upslope wall stays at rest bit for bit.
    #[test]
    fn general_walls_hold_what_presses_and_what_friction_holds() {
        let scene = |bc: &str, mass: &str, delta0: f64| {
            format!(
                "Scene(name: \"wall\", model: Topography(curvature: true),
                  domain: Line(x: (-2.0, 2.0), cells: 400), boundaries: ({bc}),
                  bed: Cartesian(\"tan(rad(30))*x\"),
                  mass: Thickness(\"{mass}\"), friction: Coulomb(delta0: {delta0}),
                  correction: J, cfl: 0.5, order: 2, t_end: 1.0)"
            )
        };
        let mut s = solver_from(&scene("x_min: Wall", "if(X < -1, 0.005, 0)", 20.0));
        let m0 = s.mass();
        run_to(&mut s, 0.5);
        assert!((s.mass() - m0).abs() < 1e-12 * m0, "a wall loses no mass");
        assert!(s.state.h[0] > 0.005, "material gathers against the wall");
        // δ0 = 35° > 30°: the layer against the upslope wall is held by friction.
        let s = solver_from(&scene("x_max: Wall", "if(X > 1, 0.0005, 0)", 35.0));
        assert_exact_rest(s, 200);
    }

    /// The same layer against a downslope wall (at X = −2, the layer on X ∈ [−2, −1])
    /// presses against it: with δ0 = 20° < 30° it moves into the wall and stops there, and
    /// the wall holds it (no mass lost, the last cell at rest).
    #[test]
    fn a_downslope_wall_holds_what_presses_against_it() {
        let mut s = solver_from(
            "Scene(name: \"wall\", model: ReferencePlane(theta: 30.0),
              domain: Line(x: (-2.0, 2.0), cells: 400), boundaries: (x_min: Wall),
              mass: Thickness(\"if(X < -1, 0.005, 0)\"), friction: Coulomb(delta0: 20.0),
              correction: J, cfl: 0.5, order: 2, t_end: 1.0)",
        );
        let m0 = s.mass();
        run_to(&mut s, 0.5);
        assert!((s.mass() - m0).abs() < 1e-12 * m0);
        assert!(s.state.h[0] > 0.005, "material gathers against the wall");
    }
}

mod readings {
    //! The paper's open choices on RPθ (`physics::readings`): how J enters C at a wet/dry
    //! neighbour, and |U|max from the run without correction stepped alongside.
    use super::*;
    use repose::physics::correction::Correction;

    /// Test 1's pile (the paper's parabola on a 45° plane), `cells` cells, with `extra`.
    fn test1(cells: usize, correction: &str, extra: &str) -> Solver {
        solver_from(&format!(
            "Scene(name: \"t1\", model: ReferencePlane(theta: 45.0),
              domain: Line(x: (0.0, 100.0), cells: {cells}),
              mass: Paraboloid(center: (60.0, 0.0), amplitude: 5.0, radius: 1.0),
              friction: Coulomb(delta0: 30.0), correction: {correction}, cfl: 0.8, order: 2,
              t_end: 1.0, {extra})"
        ))
    }

    #[test]
    fn wet_side_j_takes_the_difference_inside_the_material_at_the_edges() {
        // J = 1 − sinθ ∂X(B̃ + H): centred inside the pile, one-sided within the material in
        // the first and last wet cells, where the centred difference would see the jump of
        // H to zero (|J − 1| ~ sinθ H/(2ΔX)). B̃ = 0 here, so z = H.
        let abs = test1(1000, "J", "readings: (j_factor: Abs)");
        let wet = test1(1000, "J", "readings: (j_factor: WetSide)");
        let (h, dx, sin) = (&wet.state.h, wet.grid.dx, 45f64.to_radians().sin());
        let first = h.iter().position(|&v| v > 0.0).unwrap();
        let last = h.iter().rposition(|&v| v > 0.0).unwrap();
        assert!(last > first + 10, "the pile spans cells {first}..={last}");
        let tol = 1e-12;
        let one_sided = |a: usize, b: usize| 1.0 - sin * (h[b] - h[a]) / dx;
        assert!((wet.jacobian[first] - one_sided(first, first + 1)).abs() < tol);
        assert!((wet.jacobian[last] - one_sided(last - 1, last)).abs() < tol);
        // |J| as the paper writes it takes the centred difference across the dry cell.
        let across = 1.0 - sin * (h[last + 1] - h[last - 1]) / (2.0 * dx);
        assert!((abs.jacobian[last] - across).abs() < tol);
        // Inside, the two readings are the same J bit for bit.
        for i in first + 1..last {
            assert_eq!(
                wet.jacobian[i].to_bits(),
                abs.jacobian[i].to_bits(),
                "cell {i}"
            );
        }
    }

    #[test]
    fn positive_j_gives_no_bed_pressure_where_the_surface_overhangs() {
        // C = J₊ (the default): 0 where J ≤ 0 (the surface folds over in Cartesian terms), |J| = J elsewhere.
        // Test 1's pile on 2000 cells: |∂X H| reaches 10 at its edges, sinθ |∂X H| ≈ 7, so
        // J < 0 at one edge and J > 1 at the other.
        let abs = test1(2000, "J", "readings: (j_factor: Abs)");
        let pos = test1(2000, "J", "");
        let negative = (0..abs.grid.nx)
            .filter(|&i| abs.state.h[i] > 0.0 && abs.jacobian[i] < 0.0)
            .count();
        assert!(negative > 0, "the test needs cells with J < 0");
        for i in 0..abs.grid.nx {
            if abs.state.h[i] > 0.0 {
                let j = abs.jacobian[i];
                assert_eq!(abs.correction[i], j.abs(), "cell {i}");
                assert_eq!(pos.correction[i], j.max(0.0), "cell {i}");
            }
        }
    }

    #[test]
    fn uncorrected_speed_max_steps_an_nc_run_alongside() {
        // Velocity* with |U|max from the run without correction: the companion is that NC
        // run, at the same time as the corrected one, started from the same pile. Its
        // largest speed equals that of an NC run stepped alone to the same time to the time
        // discretisation (the two take different steps: the companion's are cut at the
        // corrected run's times): second order in Δt, 1 % is generous.
        let mut vs = test1(1000, "VelocityStar", "readings: (speed_max: Uncorrected)");
        let mut alone = test1(1000, "NC", "");
        let mut current = test1(1000, "VelocityStar", "");
        for t in [0.25, 0.5, 1.0] {
            vs.advance_to(t).unwrap();
            current.advance_to(t).unwrap();
            // The companion was brought to the start of the corrected run's last step.
            let c = vs.companion().expect("a companion NC run");
            assert_eq!(c.physics.correction, Correction::NC);
            assert!(
                (c.time() - (vs.time() - vs.last_dt)).abs() < 1e-12,
                "{} vs {}",
                c.time(),
                vs.time()
            );
            alone.advance_to(c.time()).unwrap();
            let (a, b) = (c.max_speed(), alone.max_speed());
            println!("t = {}: companion |U|max {a}, NC alone {b}", c.time());
            assert!(
                (a - b).abs() <= 0.01 * b,
                "t = {t}: companion {a} vs NC alone {b}"
            );
        }
        assert!(
            current.companion().is_none(),
            "the default reading needs no companion"
        );
        // The reading changes the run: NC's |U|max exceeds Velocity*'s own.
        assert!(
            vs.state.h != current.state.h,
            "the two readings gave the same run"
        );
    }
    #[test]
    fn uncorrected_peak_is_the_nc_runs_largest_speed_in_space_and_time() {
        // Issue 21 item 5. A pile on RP20 steeper than δ0 = 30° slumps and stops: its NC
        // speed rises and falls. With `UncorrectedPeak` the |U|max of Table 1 is the largest
        // speed the NC companion has had at the start of any step so far: the running
        // maximum, bit for bit, of what `Uncorrected` uses step by step.
        let scene = |reading: &str| {
            solver_from(&format!(
                "Scene(name: \"slump\", model: ReferencePlane(theta: 20.0),
                  domain: Line(x: (0.0, 20.0), cells: 400),
                  mass: Paraboloid(center: (10.0, 0.0), amplitude: 0.1, radius: 2.0),
                  friction: Coulomb(delta0: 30.0), correction: Velocity, cfl: 0.8, order: 2,
                  t_end: 3.0, readings: (speed_max: {reading}))"
            ))
        };
        let mut peak = scene("UncorrectedPeak");
        let mut now = scene("Uncorrected");
        let mut running = 0.0f64;
        let mut last = 0.0;
        while peak.time() < 3.0 {
            peak.step(3.0 - peak.time()).unwrap();
            let c = peak.companion().expect("a companion NC run");
            running = running.max(c.max_speed());
            last = c.max_speed();
            assert_eq!(peak.companion_peak().to_bits(), running.to_bits());
        }
        now.advance_to(3.0).unwrap();
        println!("NC peak speed {running} m/s, at the last step {last} m/s");
        // The slump has slowed: the two readings differ, and so do the runs.
        assert!(
            last < 0.5 * running,
            "the NC run did not slow: {last} of {running}"
        );
        assert!(
            peak.state.h != now.state.h,
            "the peak reading changed nothing"
        );
        // Mass is the same in both (a reading of the friction moves no material).
        let sum = |s: &Solver| s.state.h.iter().sum::<f64>();
        assert!((sum(&peak) - sum(&now)).abs() < 1e-12 * sum(&now));
    }
}

/// The sandbox (issue 15): material poured from a source, the cone it builds and the angle
/// of its flanks at rest; tilting the plane; sculpting the bed.
mod sandbox {
    use super::*;

    /// A pour onto a horizontal Cartesian bed (z = 0) seen from a reference plane of slope
    /// `theta` (the bed is B̃ in the plane's coordinates, converted by geometry), Coulomb
    /// δ0 = `delta0`, from a source at X = 0 that pours `rate` for `pour` seconds.
    fn pour_scene(
        domain: &str,
        theta: f64,
        delta0: f64,
        correction: &str,
        rate: f64,
        pour: f64,
    ) -> String {
        pour_scene_order(domain, theta, delta0, correction, rate, pour, 1)
    }

    fn pour_scene_order(
        domain: &str,
        theta: f64,
        delta0: f64,
        correction: &str,
        rate: f64,
        pour: f64,
        order: u8,
    ) -> String {
        format!(
            "Scene(name: \"pour\", model: ReferencePlane(theta: {theta}), domain: {domain},
              boundaries: Boundaries(x_min: Wall, x_max: Wall, y_min: Wall, y_max: Wall),
              bed: Cartesian(\"0\"), mass: Thickness(\"0\"),
              friction: Coulomb(delta0: {delta0}), correction: {correction}, cfl: 0.5, order: {order},
              t_end: 100.0,
              sources: [(center: (0.0, 0.0), radius: 0.02, rate: {rate}, start: 0.0, stop: {pour})])"
        )
    }

    /// Runs until every cell is at rest (zero momentum after a step) or `t_max`.
    fn settle(s: &mut Solver, t_max: f64) -> bool {
        while s.time() < t_max {
            s.step(t_max - s.time()).unwrap();
            let still = s.state.qx.iter().chain(&s.state.qy).all(|&q| q == 0.0);
            if still && s.time() > s.sources.iter().map(|x| x.stop).fold(0.0, f64::max) {
                return true;
            }
        }
        false
    }

    /// The Cartesian angles (degrees) of the two flanks of the pile in row `j`, facing −x
    /// (downslope of the plane: the front) and +x (upslope: the rear): a least-squares line
    /// through the free-surface points (x, z) of the cells whose surface lies between 25 %
    /// and 75 % of the apex height above the bed — away from the rounded apex (the source's
    /// cells) and the toe (the last cells, where the layer thins to a cell's chord).
    fn flank_angles(s: &Solver, j: usize) -> (f64, f64) {
        let g = &s.grid;
        let pts: Vec<(f64, f64, f64)> = (0..g.nx)
            .map(|i| {
                let k = g.idx(i, j);
                let (x, z, _) = s.point(i, j, s.state.h[k]);
                let (_, zb, _) = s.point(i, j, 0.0);
                (x, z, z - zb)
            })
            .collect();
        let (apex, top) =
            pts.iter().enumerate().fold(
                (0, 0.0f64),
                |a, (i, p)| if p.2 > a.1 { (i, p.2) } else { a },
            );
        let fit = |range: &mut dyn Iterator<Item = usize>| {
            let sel: Vec<(f64, f64)> = range
                .map(|i| pts[i])
                .filter(|p| p.2 > 0.25 * top && p.2 < 0.75 * top)
                .map(|p| (p.0, p.1))
                .collect();
            assert!(sel.len() >= 8, "only {} points on a flank", sel.len());
            let n = sel.len() as f64;
            let (mx, mz) = sel
                .iter()
                .fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
            let (sxz, sxx) = sel.iter().fold((0.0, 0.0), |a, p| {
                (a.0 + (p.0 - mx) * (p.1 - mz), a.1 + (p.0 - mx) * (p.0 - mx))
            });
            (sxz / sxx).atan().to_degrees().abs()
        };
        (fit(&mut (0..apex)), fit(&mut (apex + 1..g.nx)))
    }

    /// The rest angle of an NC flank in Cartesian terms, from the hold test of C = 1:
    /// |S| ≤ μ with S = m |J|, J = 1/(cos²θ + m sinθ cosθ) for a surface of Cartesian slope
    /// m = dz/dx (docs/exact-rest.md); the front (m > 0 here: the surface
    /// rises towards +X) rests at tan α = μ cos²θ / (1 − μ sinθ cosθ), the rear (m < 0) at
    /// tan α = μ cos²θ / (1 + μ sinθ cosθ).
    fn nc_rest_angles(theta: f64, delta0: f64) -> (f64, f64) {
        let (t, mu) = (theta.to_radians(), delta0.to_radians().tan());
        let (c2, sc) = (t.cos().powi(2), t.sin() * t.cos());
        (
            (mu * c2 / (1.0 - mu * sc)).atan().to_degrees(),
            (mu * c2 / (1.0 + mu * sc)).atan().to_degrees(),
        )
    }

    #[test]
    fn a_bad_source_is_refused_with_its_line() {
        let text = "Scene(name: \"bad\", model: ReferencePlane(theta: 0.0), domain: Line(x: (-1.0, 1.0), cells: 40),
            mass: Thickness(\"0\"), friction: Coulomb(delta0: 30.0), correction: J, cfl: 0.5, t_end: 1.0,
            sources: [
                (center: (0.0, 0.0), radius: 0.1, rate: 0.01),
                (center: (0.5, 0.0), radius: 0.1, rate: -2.0),
                (center: (5.0, 0.0), radius: 0.1, rate: 0.01),
            ])";
        let e = repose::scene::LoadedScene::parse(text, "bad.ron")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("bad.ron:5:"), "{e}");
        assert!(e.contains("source 2: expected a rate > 0"), "{e}");
        let text = text.replace("rate: -2.0", "rate: 2.0");
        let e = repose::scene::LoadedScene::parse(&text, "bad.ron")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("bad.ron:6:")
                && e.contains("source 3: expected a center inside the domain"),
            "{e}"
        );
    }

    #[test]
    fn poured_volume_is_rate_times_time_and_mass_balance_holds() {
        let text = pour_scene(
            "Line(x: (-1.0, 1.0), cells: 400)",
            20.0,
            30.0,
            "J",
            0.01,
            1.0,
        );
        let mut s = solver_from(&text);
        assert_eq!(s.mass(), 0.0);
        for t in [0.25, 0.5, 1.0, 1.5] {
            s.advance_to(t).unwrap();
            let poured = 0.01 * t.min(1.0);
            // `poured()` is the analytic rate × time (this checks the run lands on t); the
            // mass balance below is what tests the pour: the split step adds rate × Δt per
            // step, and the sum equals rate × t to round-off.
            assert_eq!(s.poured(), poured);
            let rel = (s.mass() + s.outflow - poured).abs() / poured;
            assert!(
                rel < 1e-12,
                "t = {t}: mass {} poured {poured}: {rel:e}",
                s.mass()
            );
            assert!(s.state.h.iter().all(|&h| h >= 0.0));
        }
    }

    #[test]
    fn a_source_far_away_leaves_a_resting_pile_bit_for_bit() {
        // A mound below its threshold at X = −0.5 and a pour at X = 0.6 on a 2 m line: until
        // the poured material reaches the mound, the mound's cells do not change by a bit.
        let text = "Scene(name: \"far\", model: ReferencePlane(theta: 0.0), domain: Line(x: (-1.0, 1.0), cells: 400),
            mass: Paraboloid(center: (-0.5, 0.0), amplitude: 0.5, radius: 0.2),
            friction: Coulomb(delta0: 30.0), correction: J, cfl: 0.5, t_end: 1.0,
            sources: [(center: (0.6, 0.0), radius: 0.02, rate: 0.002)])";
        let mut s = solver_from(text);
        let h0 = s.state.h.clone();
        s.advance_to(1.0).unwrap();
        let left: Vec<usize> = (0..200).collect();
        assert!(
            left.iter()
                .all(|&k| s.state.h[k].to_bits() == h0[k].to_bits())
        );
        assert!(s.mass() > 0.002 * 0.99 + h0.iter().sum::<f64>() * s.cell_area());
    }

    #[test]
    fn a_poured_ridge_rests_at_the_repose_angle_with_j_and_not_with_nc() {
        // 1D (a ridge per unit width): horizontal bed, reference plane θ = 20°, δ0 = 30°,
        // second order, 2.5 mm cells (about 40 points a flank in the fit). J: the hold test
        // is the Cartesian chord within δ0 (eq. 12), so a flank can rest at δ0 at most, and
        // a slow pour steepens it until it holds there. NC: C = 1 holds the flanks at the
        // angles of `nc_rest_angles` (front 32.05°, rear 23.27°), the rear's error being the
        // paper's rear threshold (section 5.1, Fig. 3).
        //
        // A fast pour rests below those angles: with one friction coefficient a layer
        // avalanching down a flank at δ0 does not decelerate, so what arrives with speed runs
        // on and lowers the flank. Measured (1280 cells, order 2), J front 27.3°, 29.3°,
        // 29.8° for rates 0.01, 0.0025, 0.000625 m²/s (the deficit 2.7°, 0.7°, 0.17°, a
        // quarter for each quarter of the rate), NC's front 29.6°, 31.3°, 31.9°; the cells
        // change nothing (640 to 2560: within 0.2°; these before Heun's cells at rest). So the
        // angles are measured at the slowest rate (same volume, poured over 32 s) and allowed
        // 0.3° (the inertial deficit left there; on these 640 cells now J 29.80° / 29.92°, NC
        // 31.87° / 23.12°: 0.20° and 0.17° below, so about 0.1° to spare); the fast pour must
        // be lower by more than 1° (the explanation itself, asserted).
        let (theta, delta0) = (20.0, 30.0);
        let domain = "Line(x: (-0.8, 0.8), cells: 640)";
        let mut measured = Vec::new();
        for c in ["J", "NC"] {
            for (rate, pour) in [(0.000625, 32.0), (0.01, 2.0)] {
                let text = pour_scene_order(domain, theta, delta0, c, rate, pour, 2);
                let mut s = solver_from(&text);
                assert!(
                    settle(&mut s, 100.0),
                    "{c}: still moving at t = {}",
                    s.time()
                );
                let rel = (s.mass() + s.outflow - s.poured()).abs() / s.poured();
                assert!(rel < 1e-12, "{c}: mass − poured off by {rel:e}");
                let (front, rear) = flank_angles(&s, 0);
                println!(
                    "ridge RP{theta}-{c}, δ0 = {delta0}°, rate {rate} m²/s: front {front:.3}°, \
                     rear {rear:.3}° (at rest, t = {:.2} s)",
                    s.time()
                );
                measured.push((front, rear));
            }
        }
        let (jf, jr) = measured[0];
        assert!(
            (jf - delta0).abs() < 0.3 && (jr - delta0).abs() < 0.3,
            "J: {jf}, {jr}"
        );
        assert!(
            measured[1].0 < jf - 1.0,
            "J: the fast pour should rest lower"
        );
        let (nf, nr) = nc_rest_angles(theta, delta0);
        println!("NC theory: front {nf:.3}°, rear {nr:.3}°");
        let (mf, mr) = measured[2];
        assert!(
            (mf - nf).abs() < 0.3 && (mr - nr).abs() < 0.3,
            "NC: {mf}, {mr}"
        );
        assert!(
            measured[3].0 < mf - 1.0,
            "NC: the fast pour should rest lower"
        );
    }

    #[test]
    fn a_poured_cone_rests_near_the_repose_angle_with_j_on_every_side() {
        // 2D cone on a horizontal bed under a plane of θ = 10° (gently inclined), δ0 = 30°,
        // 1 cm cells, order 2; flanks measured along row 50 (Y = 0.005). A slow pour
        // (0.00025 m³/s for 32 s): J front 29.54°, rear 29.65°; NC front 31.26°, rear 26.58°
        // (its 1D theory on θ = 10°: 31.85°, 27.00°). The same volume poured 16 times faster
        // (0.004 m³/s for 2 s) rests lower, J at 25.8° / 27.1°: the inertia of the pour, as
        // on the ridge (4 times faster: 28.7° / 29.0°). Asserted: the slow J cone within 1°
        // of δ0 on both flanks and its flanks within 0.5° of each other; NC within 1° of its
        // theory and its flanks more than 3° apart; the fast J pour lower by more than 1°.
        let (theta, delta0) = (10.0, 30.0);
        let cone = |c: &str, rate: f64, pour: f64| {
            let text = pour_scene_order(
                "Plane(x: (-0.5, 0.5), y: (-0.5, 0.5), cells: (100, 100))",
                theta,
                delta0,
                c,
                rate,
                pour,
                2,
            );
            let mut s = solver_from(&text);
            assert!(
                settle(&mut s, pour + 20.0),
                "{c}: still moving at t = {}",
                s.time()
            );
            let rel = (s.mass() + s.outflow - s.poured()).abs() / s.poured();
            assert!(rel < 1e-12, "{c}: mass − poured off by {rel:e}");
            let (front, rear) = flank_angles(&s, 50);
            println!(
                "cone RP{theta}-{c}, {rate} m³/s: front {front:.3}°, rear {rear:.3}° \
                 (at rest, t = {:.2} s)",
                s.time()
            );
            (front, rear)
        };
        let (jf, jr) = cone("J", 0.00025, 32.0);
        assert!(
            (jf - delta0).abs() < 1.0 && (jr - delta0).abs() < 1.0,
            "J: {jf}, {jr}"
        );
        assert!((jf - jr).abs() < 0.5, "J: flanks {jf}, {jr}");
        let (nf, nr) = nc_rest_angles(theta, delta0);
        println!("NC theory (1D): front {nf:.3}°, rear {nr:.3}°");
        let (mf, mr) = cone("NC", 0.00025, 32.0);
        assert!(
            (mf - nf).abs() < 1.0 && (mr - nr).abs() < 1.0,
            "NC: flanks {mf}, {mr} against {nf}, {nr}"
        );
        assert!(mf - mr > 3.0, "NC: flanks {mf}, {mr}");
        let (ff, fr) = cone("J", 0.004, 2.0);
        assert!(ff < jf - 1.0 && fr < jr - 1.0, "J fast pour: {ff}, {fr}");
    }

    #[test]
    fn tilting_keeps_a_pile_below_threshold_and_moves_it_past() {
        // A low mound, H = 0.05 (1 − X²) (|∂X H| ≤ 0.1, 5.7° to the plane) on RP10, δ0 = 30°:
        // its steepest Cartesian slope is about 16°. Tilted to 18° it stays below 30° (24°)
        // and rests bit for bit (the tilt keeps B̃, H and U); at 34° it passes 30° and moves.
        let text = "Scene(name: \"tilt\", model: ReferencePlane(theta: 10.0), domain: Line(x: (-2.0, 2.0), cells: 400),
            mass: Paraboloid(center: (0.0, 0.0), amplitude: 0.05, radius: 1.0),
            friction: Coulomb(delta0: 30.0), correction: J, cfl: 0.5, t_end: 1.0)";
        let mut s = solver_from(text);
        let h0 = s.state.h.clone();
        let m0 = s.mass();
        let steepest = |s: &Solver| {
            (0..s.grid.nx)
                .filter(|&i| s.state.h[i] > 0.0)
                .map(|i| s.cartesian_slope(i, 0).atan().to_degrees())
                .fold(0.0f64, f64::max)
        };
        // Raise the plane in steps of 2° to 18°, stepping 50 steps at each: at rest, bit for bit.
        for deg in (12..=18).step_by(2) {
            s.tilt((deg as f64).to_radians()).unwrap();
            assert!(steepest(&s) < 30.0, "θ = {deg}: steepest {}", steepest(&s));
            for _ in 0..50 {
                s.step(f64::INFINITY).unwrap();
            }
            assert!(s.state.qx.iter().all(|&q| q == 0.0), "moved at θ = {deg}°");
            assert!(common::changed_bits(&s.state.h, &h0) == 0);
        }
        // The cell area ΔX̂ ΔY = ΔX/cosθ: kept to round-off through the tilts.
        assert!(
            (s.mass() - m0).abs() / m0 < 1e-14,
            "mass {} vs {m0}",
            s.mass()
        );
        // Past the threshold (θ + the mound's 5.7° > 30°, i.e. θ > about 24.3°): it moves.
        s.tilt(34f64.to_radians()).unwrap();
        assert!(steepest(&s) > 30.0);
        for _ in 0..50 {
            s.step(f64::INFINITY).unwrap();
        }
        assert!(
            s.state.qx.iter().any(|&q| q != 0.0),
            "did not move at θ = 34°"
        );
    }

    #[test]
    fn sculpting_changes_the_bed_only_under_the_brush() {
        // General model (its geometry is derived from the bed) and RPθ, 2D: a pile resting at
        // one side, a brush on the other: the bed changes only within the brush, the pile's
        // cells stay bit for bit over 100 steps.
        for model in ["ReferencePlane(theta: 10.0)", "Topography(curvature: true)"] {
            let text = format!(
                "Scene(name: \"sculpt\", model: {model}, domain: Plane(x: (-1.0, 1.0), y: (-1.0, 1.0), cells: (60, 60)),
                 bed: Cartesian(\"0.1 * x\"),
                 mass: Thickness(\"max(0.02 * (1 - ((X + 0.5)^2 + Y^2) / 0.09), 0)\"),
                 friction: Coulomb(delta0: 30.0), correction: J, cfl: 0.5, t_end: 1.0)"
            );
            let mut s = solver_from(&text);
            let (b0, h0) = (s.bed().to_vec(), s.state.h.clone());
            let changed = s.sculpt_bed((0.5, 0.0), 0.2, 0.05);
            assert!(changed > 20, "{model}: {changed} cells under the brush");
            for j in 0..60 {
                for i in 0..60 {
                    let k = s.grid.idx(i, j);
                    let d = ((s.grid.x(i) - 0.5).powi(2) + s.grid.y(j).powi(2)).sqrt();
                    let same = s.bed()[k].to_bits() == b0[k].to_bits();
                    assert_eq!(same, d >= 0.2, "{model}: cell ({i}, {j}) at {d}");
                }
            }
            for _ in 0..100 {
                s.step(f64::INFINITY).unwrap();
            }
            assert!(common::changed_bits(&s.state.h, &h0) == 0, "{model}");
            assert!(
                s.state.qx.iter().all(|&q| q == 0.0),
                "{model}: the pile moved"
            );
            let removed = s.remove_material((-0.5, 0.0), 0.1, 1.0);
            assert!(removed > 0.0 && s.state.h.iter().all(|&h| h >= 0.0));
        }
    }
}

mod not_finite {
    //! A NaN or an infinity in the state is an error of `Solver::step` itself (issue 21, item
    //! 6): `f64::max` drops a NaN from the wave bound and a NaN cell counts as dry, so
    //! without the check a run would go on with a hole in it.
    use super::*;

    #[test]
    fn a_nan_or_an_infinity_in_the_state_is_an_error_of_the_step() {
        for (k, bad) in [(0usize, f64::NAN), (1, f64::INFINITY), (2, f64::NAN)] {
            let mut s = solver_from(&mound_scene(
                "Line(x: (2.0, 8.0), cells: 600)",
                30.0,
                "Paraboloid(center: (5.0, 0.0), amplitude: 0.1, radius: 1.0)",
                "Coulomb(delta0: 20.0)",
                1,
            ));
            s.step(f64::INFINITY).unwrap();
            match k {
                0 => s.state.h[300] = bad,
                1 => s.state.qx[300] = bad,
                _ => s.state.h[10] = bad, // a dry cell far from the mound
            }
            let e = s.step(f64::INFINITY);
            assert!(
                matches!(e, Err(repose::solver::SolverError::NotFinite { .. })),
                "{k}: {e:?}"
            );
        }
    }
}

mod off_rest {
    //! The RPθ scheme off rest (issue 21): a disturbed lake stays a lake, a thin film on a
    //! bed steeper than its friction slides at the model's acceleration, a cell that ends a
    //! step at rest keeps its thickness, and a layer against an upslope wall feels its whole
    //! weight. `solver::rp`, "Off rest".
    use super::*;

    /// Total energy per unit width (1D) or of the domain (2D) of an RPθ run:
    /// Σ (½ |q|²/H + g_n (½ H² + H z)) ΔX̂ ΔY, z = B̃ + X̂ tanθ the potential.
    fn energy(s: &Solver) -> f64 {
        let p = s.physics.plane;
        let gn = s.physics.g * p.cos;
        let (dxh, dy) = (
            s.grid.dx / p.cos,
            if s.grid.is_2d() { s.grid.dy } else { 1.0 },
        );
        let bed = s.bed();
        let mut e = 0.0;
        for j in 0..s.grid.ny {
            for i in 0..s.grid.nx {
                let k = s.grid.idx(i, j);
                let h = s.state.h[k];
                if h <= 0.0 {
                    continue;
                }
                let qy = if s.grid.is_2d() { s.state.qy[k] } else { 0.0 };
                let z = bed[k] + s.grid.x(i) / p.cos * p.tan;
                e += (0.5 * (s.state.qx[k].powi(2) + qy * qy) / h + gn * h * (0.5 * h + z))
                    * dxh
                    * dy;
            }
        }
        e
    }

    /// A lake whose Cartesian free surface is level at z = 1 on RPθ, in a bowl of B̃, with a
    /// bump of `a` m over |X − x_b| < w where the lake is deeper than 5 cm: (scene, the lake's
    /// depth at the bump).
    #[allow(clippy::too_many_arguments)]
    fn disturbed_lake(
        theta: f64,
        domain: &str,
        bowl: &str,
        bowl_at: &dyn Fn(f64, f64) -> f64,
        (xb, w): (f64, f64),
        a: f64,
        delta0: f64,
        order: u8,
    ) -> (String, f64) {
        let t = theta.to_radians();
        let lake = format!("((1.0 - X*tan(rad({theta})))/cos(rad({theta})) - ({bowl}))");
        let mass = format!(
            "Thickness(\"max(0, {lake}) + if(abs(X-{xb}) < {w}, if({lake} > 0.05, {a}, 0), 0)\")"
        );
        let depth = (1.0 - xb * t.tan()) / t.cos() - bowl_at(xb, 0.0);
        (
            format!(
                "Scene(name: \"lake\", model: ReferencePlane(theta: {theta}), domain: {domain},
                  bed: Offset(\"{bowl}\"), mass: {mass}, friction: Coulomb(delta0: {delta0}),
                  correction: J, cfl: 0.9, order: {order}, t_end: 1.0)"
            ),
            depth,
        )
    }

    /// What a disturbed lake did over a run.
    struct Watched {
        /// The largest speed of any wet cell (H > 1e-6 m, printed only), of the cells at
        /// least as thick as the bump, and of those deeper than `DEEP`, sampled every 0.05 s.
        umax: f64,
        umax_shore: f64,
        umax_deep: f64,
        /// The most cells wet at once that were dry at the start.
        wetted: usize,
        /// The energy's largest rise above its initial value, as a fraction of the
        /// perturbation's energy (the initial energy less the undisturbed lake's).
        rise: f64,
        /// The largest speed at the end.
        end: f64,
        /// Where the largest speed was: (t, X, H).
        at: (f64, f64, f64),
    }

    const DEEP: f64 = 0.1;

    /// Steps the lake `s` disturbed by a bump `a` m high (whose undisturbed lake is `rest`)
    /// for `t` s.
    fn watch(mut s: Solver, rest: &Solver, a: f64, t: f64) -> Watched {
        let wet = |s: &Solver| -> Vec<bool> { s.state.h.iter().map(|&h| h > 1e-6).collect() };
        let speeds = |s: &Solver, depth: f64| {
            (0..s.state.h.len())
                .filter(|&k| s.state.h[k] > depth)
                .map(|k| {
                    let (u, v) = s.state.velocity(k);
                    u.hypot(v)
                })
                .fold(0.0f64, f64::max)
        };
        let w0 = wet(&s);
        let e0 = energy(&s);
        let perturbation = e0 - energy(rest);
        assert!(perturbation > 0.0);
        let mut w = Watched {
            umax: 0.0,
            umax_shore: 0.0,
            umax_deep: 0.0,
            wetted: 0,
            rise: 0.0,
            end: 0.0,
            at: (0.0, 0.0, 0.0),
        };
        let mut next = 0.0;
        while s.state.t < t {
            s.step(f64::INFINITY).unwrap();
            if s.state.t >= next {
                next += 0.05;
                let u = speeds(&s, 1e-6);
                if u > w.umax {
                    let k = (0..s.state.h.len())
                        .filter(|&k| s.state.h[k] > 1e-6)
                        .max_by(|&a, &b| {
                            let sp = |k: usize| s.state.velocity(k).0.hypot(s.state.velocity(k).1);
                            sp(a).total_cmp(&sp(b))
                        })
                        .unwrap();
                    w.at = (s.state.t, s.grid.x(k % s.grid.nx), s.state.h[k]);
                }
                w.umax = w.umax.max(u);
                w.umax_shore = w.umax_shore.max(speeds(&s, a));
                w.umax_deep = w.umax_deep.max(speeds(&s, DEEP));
                w.rise = w.rise.max((energy(&s) - e0) / perturbation);
                let now = wet(&s);
                w.wetted = w
                    .wetted
                    .max(now.iter().zip(&w0).filter(|(a, b)| **a && !**b).count());
            }
        }
        w.end = speeds(&s, 1e-6);
        w
    }

    /// The bounds a disturbed lake must keep, for a bump of `a` m at depth `hb` on an
    /// effective gravity `gn`. Linear waves move the water at a √(g_n/h) (the bump splits
    /// into two waves of a/2) and shoal by Green's law, (h_b/h)^¼: 3 a √(g_n/DEEP) bounds
    /// the cells deeper than `DEEP` (the factor (h_b/DEEP)^¼ ≤ 1.6 here), and twice the
    /// shoaled linear speed at the shallowest depth counted, 2 √(g_n a) (h_b/a)^¼, bounds every
    /// cell at least as thick as the bump (the run-up's edge, thinner than the wave itself,
    /// has no wave speed to compare with; its energy is in the next bound). The energy
    /// E = Σ ½|q|²/H + g_n(½H² + H z) never rises by more than 1 % of the perturbation's
    /// (the scheme dissipates; the level lake is the state of least energy), so the kinetic
    /// energy stays below it everywhere, the edge included; and the lake wets at most two
    /// cells beyond its initial shore.
    fn assert_a_lake(w: &Watched, a: f64, hb: f64, gn: f64, what: &str) {
        let deep = 3.0 * a * (gn / DEEP).sqrt();
        let shore = 2.0 * (gn * a).sqrt() * (hb / a).powf(0.25);
        println!(
            "{what}: |u|max deeper than {DEEP} m {:.2e} (bound {deep:.2e}), thicker than the \
             bump {:.2e} (bound {shore:.2e}), any wet cell {:.2e} at (t, X, H) = {:.3?}, at the \
             end {:.2e}, {} cells wetted, energy rise {:.1e} of the perturbation's",
            w.umax_deep, w.umax_shore, w.umax, w.at, w.end, w.wetted, w.rise,
        );
        assert!(
            w.umax_deep <= deep,
            "{what}: |u|max in deep water {}",
            w.umax_deep
        );
        assert!(w.umax_shore <= shore, "{what}: |u|max {}", w.umax_shore);
        assert!(
            w.wetted <= 2,
            "{what}: {} cells wetted beyond the lake",
            w.wetted
        );
        assert!(
            w.rise <= 0.01,
            "{what}: energy rose by {} of the perturbation's",
            w.rise
        );
    }

    /// Runs the lake `lake(a)` (scene, depth at the bump) for `t` s against its undisturbed
    /// `lake(0)` and asserts `assert_a_lake`.
    fn check_lake(lake: &dyn Fn(f64) -> (String, f64), a: f64, gn: f64, t: f64, what: &str) {
        let (text, depth) = lake(a);
        let rest = solver_from(&lake(0.0).0);
        let w = watch(solver_from(&text), &rest, a, t);
        assert_a_lake(&w, a, depth, gn, &format!("{what} (depth {depth:.2} m)"));
    }

    #[test]
    fn a_disturbed_lake_stays_a_lake_1d() {
        // Two angles, two bowls each (the issue's on 20°; on 35° its downslope rim is too
        // low to hold the lake, which would reach the domain's open end), a bump in the deep
        // water and one near the shore, without and with a little friction, both orders.
        let line = "Line(x: (-1.0, 5.0), cells: 600)";
        type Bowl<'a> = (&'a str, &'a dyn Fn(f64, f64) -> f64);
        let wide: Bowl = ("0.2*(X-2)^2", &|x, _| 0.2 * (x - 2.0).powi(2));
        let mid: Bowl = ("0.5*(X-1.5)^2", &|x, _| 0.5 * (x - 1.5).powi(2));
        let narrow: Bowl = ("1.0*(X-1.5)^2", &|x, _| (x - 1.5).powi(2));
        let a = 0.002;
        for (theta, bowls) in [(20.0, [wide, mid]), (35.0, [mid, narrow])] {
            let gn = 9.81 * f64::to_radians(theta).cos();
            for (bowl, at) in bowls {
                // The lake's wet interval on this plane and bowl, from the scene itself.
                let (probe, _) = disturbed_lake(theta, line, bowl, at, (0.0, 0.03), 0.0, 0.0, 1);
                let s = solver_from(&probe);
                let wet: Vec<f64> = (0..s.grid.nx)
                    .filter(|&i| s.state.h[i] > 0.0)
                    .map(|i| s.grid.x(i))
                    .collect();
                let (lo, hi) = (wet[0], *wet.last().unwrap());
                assert!(
                    lo > -0.9 && hi < 4.9,
                    "RP{theta} {bowl}: the lake is not in its bowl"
                );
                for xb in [0.5 * (lo + hi), lo + 0.15 * (hi - lo)] {
                    for delta0 in [0.0, 1.0] {
                        for order in [1, 2] {
                            let lake = |a| {
                                disturbed_lake(theta, line, bowl, at, (xb, 0.03), a, delta0, order)
                            };
                            check_lake(
                                &lake,
                                a,
                                gn,
                                10.0,
                                &format!(
                                    "RP{theta} bowl {bowl} bump at {xb:.2} δ0 {delta0} order {order}"
                                ),
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_disturbed_lake_stays_a_lake_2d() {
        let plane = "Plane(x: (0.0, 4.0), y: (-2.0, 2.0), cells: (60, 60))";
        let bowl = "0.5*((X-2)^2 + Y^2)";
        let at = |x: f64, y: f64| 0.5 * ((x - 2.0).powi(2) + y * y);
        let a = 0.002;
        let gn = 9.81 * 20f64.to_radians().cos();
        for order in [1, 2] {
            for delta0 in [0.0, 1.0] {
                // A strip two cells wide (ΔX = 6.7 cm).
                let lake =
                    |a| disturbed_lake(20.0, plane, bowl, &at, (1.4, 0.07), a, delta0, order);
                check_lake(
                    &lake,
                    a,
                    gn,
                    5.0,
                    &format!("2D RP20 δ0 {delta0} order {order}"),
                );
            }
        }
    }

    /// A film of thickness `h` over |X − 1| < 0.5 on RPθ over an offset bed of slope
    /// `beta` (B̃ = tan β X̂), Coulomb δ0, NC: in its interior it accelerates at
    /// g_n (tanθ + tan β − tan δ0) along −X̂ (the model's own answer, C = 1).
    fn film(theta: f64, beta: f64, delta0: f64, h: f64, cells: usize, order: u8) -> Solver {
        solver_from(&format!(
            "Scene(name: \"film\", model: ReferencePlane(theta: {theta}),
              domain: Line(x: (0.0, 2.0), cells: {cells}),
              bed: Offset(\"tan(rad({beta}))*X/cos(rad({theta}))\"),
              mass: Thickness(\"if(abs(X-1) < 0.5, {h}, 0)\"),
              friction: Coulomb(delta0: {delta0}), correction: NC, cfl: 0.5, order: {order},
              t_end: 1.0)"
        ))
    }

    #[test]
    fn a_thin_film_slides_at_the_models_acceleration() {
        let h = 0.0005;
        for (theta, beta, delta0) in [(0.0, 30.0, 20.0), (0.0, 40.0, 30.0), (25.0, 10.0, 30.0)] {
            let (t, b, d) = (
                f64::to_radians(theta),
                f64::to_radians(beta),
                f64::to_radians(delta0),
            );
            let gn = 9.81 * t.cos();
            let exact = gn * (t.tan() + b.tan() - d.tan());
            for (cells, order) in [(200, 1), (40, 1), (200, 2)] {
                let mut s = film(theta, beta, delta0, h, cells, order);
                s.advance_to(0.1).unwrap();
                let k = s.grid.nx / 2;
                let a = -s.state.qx[k] / s.state.h[k] / 0.1;
                // Both orders: the film's interior is a uniform layer on a uniform slope, which
                // the scheme drives by exactly its weight (`solver::flux`, "The weight over
                // the step"), at first order though the bed steps ΔB̃ = tan β ΔX̂ per cell
                // are 10–80 times the film; 1e-9 allows the round-off of ~10³ steps.
                println!(
                    "RP{theta} bed {beta}° δ0 {delta0}° {cells} cells order {order}: a = {a:.6}, \
                     exact {exact:.6}"
                );
                assert!((a - exact).abs() <= 1e-9 * exact, "{a} vs {exact}");
            }
            // Below its friction the same film rests bit for bit.
            for order in [1, 2] {
                let slope = (t.tan() + b.tan()).atan().to_degrees();
                assert_exact_rest(film(theta, beta, slope + 5.0, h, 200, order), 2000);
            }
        }
    }

    #[test]
    fn a_thin_film_on_a_horizontal_run_out_seen_from_rp40_decelerates_at_g_tan_delta() {
        // The run-out of Test 8 as RP40 sees it: θ = −40° and B̃ rising at tan 40° per X̂, so
        // the bed is horizontal and its potential z = B̃ + X̂ tanθ is flat, while B̃ alone
        // steps 9 mm per cell. A 2 mm film sliding at 0.5 m/s with δ0 = 30° must decelerate
        // at g cos40° tan30° (the model's U, along the plane). With B̃ alone in the
        // reconstruction (before issue 21) the film felt g h²/2 of the B̃ step's push
        // against the plane's whole pull, and accelerated at order 1 (0.526 m/s at 0.02 s).
        let (t, mu) = (40f64.to_radians(), 30f64.to_radians().tan());
        for order in [1, 2] {
            let mut s = solver_from(&format!(
                "Scene(name: \"run-out\", model: ReferencePlane(theta: -40.0),
                  domain: Line(x: (0.0, 1.0), cells: 120),
                  bed: Offset(\"tan(rad(40))*X/cos(rad(40))\"),
                  mass: Thickness(\"if(abs(X-0.5) < 0.3, 0.002, 0)\"),
                  initial_velocity: (0.5, 0.0), friction: Coulomb(delta0: 30.0),
                  correction: NC, cfl: 0.5, order: {order}, t_end: 1.0)"
            ));
            s.advance_to(0.02).unwrap();
            let k = s.grid.nx / 2;
            let u = s.state.qx[k] / s.state.h[k];
            let exact = 0.5 - 9.81 * t.cos() * mu * 0.02;
            assert!((u - exact).abs() <= 1e-9, "order {order}: {u} vs {exact}");
            assert_eq!(s.state.h[k], 0.002);
        }
    }

    /// The edges of a sliding film (`docs/film-edges.md`). Seen from a frame that moves with
    /// its interior, a film on a plane is a shallow-water layer at rest between two dam
    /// breaks into dry bed: its edges are rarefactions, so it never thickens and every speed
    /// lies within 2c = 2√(g_n h0) of the interior's, −a t. Ignored while the scheme breaks
    /// both (its rear cells run into the interior and build a bulge, its front cells lag):
    /// the weight of an edge cell is taken with H^n and its friction with H^{n+1}, measured
    /// in that page, a change of the scheme left for an issue of its own.
    #[test]
    #[ignore = "a known defect of the scheme at a film's edges: docs/film-edges.md"]
    fn a_sliding_films_edges_are_rarefactions() {
        let (h0, t_end) = (0.0005, 0.3);
        let th = 30f64.to_radians();
        let gn = 9.81 * th.cos();
        let c = (gn * h0).sqrt();
        let mut wrong = Vec::new();
        for delta0 in [0.0, 20.0] {
            let u_in = -gn * (th.tan() - f64::to_radians(delta0).tan()) * t_end;
            for order in [1, 2] {
                let mut s = film(30.0, 0.0, delta0, h0, 200, order);
                s.advance_to(t_end).unwrap();
                let h = &s.state.h;
                let h_max = h.iter().copied().fold(0.0, f64::max);
                // Beyond the fan, in the cells thicker than 5 % of h0 (q/H of the thinnest
                // is round-off's); 0.01 m/s (8 % of 2c) for the fan's edges smeared over a
                // few cells. A rarefaction never thickens, and neither does a monotone
                // scheme's smeared one: 1 %.
                let beyond = (0..h.len())
                    .filter(|&k| h[k] > 0.05 * h0)
                    .map(|k| (s.state.qx[k] / h[k] - u_in).abs() - 2.0 * c)
                    .fold(0.0, f64::max);
                println!(
                    "δ0 {delta0}° order {order}: max H / h0 {:.4}, speed beyond the fan \
                     {beyond:.4} m/s",
                    h_max / h0
                );
                if h_max > 1.01 * h0 || beyond > 0.01 {
                    wrong.push(format!(
                        "δ0 {delta0}° order {order}: max H / h0 = {:.4}, {beyond:.3} m/s \
                         beyond the fan",
                        h_max / h0
                    ));
                }
            }
        }
        assert!(wrong.is_empty(), "{}", wrong.join("; "));
    }

    #[test]
    fn a_layer_against_an_upslope_y_wall_feels_its_whole_weight() {
        // The same across the slope: RP10 over B̃ = tan 30° Y with a wall at y_max, a layer
        // 5 cm thick against it, Coulomb 25° (tan 25° = 0.47; the driving slope is
        // |(tan 10°, tan 30°)| = 0.60): after the first step (order 1) the row against the
        // wall has the interior's momentum exactly, the layer being still uniform; with a
        // mirrored bed it felt half its cross-slope weight.
        let (t10, t30, t25) = (
            10f64.to_radians().tan(),
            30f64.to_radians().tan(),
            25f64.to_radians().tan(),
        );
        let gn = 9.81 * 10f64.to_radians().cos();
        let slope = t10.hypot(t30);
        let exact = gn * (slope - t25);
        let mut s = solver_from(
            "Scene(name: \"y wall\", model: ReferencePlane(theta: 10.0),
              domain: Plane(x: (0.0, 1.0), y: (0.0, 1.0), cells: (20, 50)),
              boundaries: (x_min: Periodic, x_max: Periodic, y_max: Wall),
              bed: Offset(\"tan(rad(30))*Y\"), mass: Thickness(\"if(Y > 0.5, 0.05, 0)\"),
              friction: Coulomb(delta0: 25.0), correction: NC, cfl: 0.5, order: 1,
              t_end: 1.0)",
        );
        let dt = s.step(f64::INFINITY).unwrap();
        let g = s.grid;
        for j in [g.ny - 1, g.ny - 10] {
            let k = g.idx(5, j);
            let (u, v) = s.state.velocity(k);
            let speed = u.hypot(v);
            assert!(
                (speed - exact * dt).abs() <= 1e-9 * exact * dt,
                "row {j}: {speed} vs {}",
                exact * dt
            );
            assert!(v < 0.0, "row {j} moves away from the wall");
        }
    }

    /// Issue 21's measurement: the volume that crosses faces between two cells at rest, on
    /// the column collapse and Tests 1, 2 and 5 (coarse grids), under both rest criteria.
    /// It is the volume gained or lost by cells that were at rest with every cell within
    /// `order` faces at rest when the step began (a stage reaches one cell further, so all
    /// the faces that could feed them then lie between cells at rest), summed over the run.
    /// A study, not a check: `cargo test --release --no-default-features --test physics
    /// volume_across -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn volume_across_faces_between_cells_at_rest() {
        for (scene, set, t) in [
            ("column-collapse-1d.ron", "cells=800", 3.0),
            ("test1-parabola-45.ron", "cells=1400", 0.5),
            ("test2-wedge-45-to-horizontal.ron", "cells=1200", 1.0),
            ("test5-parabola-45-2d.ron", "cells=120x80", 0.3),
        ] {
            for (rest, order, cfl_factor) in [
                ("onesided", 1, 1.0),
                ("centred", 1, 1.0),
                ("onesided", 2, 1.0),
                ("centred", 2, 1.0),
                ("centred", 2, 0.5),
                ("centred", 2, 0.25),
            ] {
                let cfl = common::load(scene, &[]).scene.cfl * cfl_factor;
                let l = common::load(
                    scene,
                    &[
                        set,
                        &format!("rest_criterion={rest}"),
                        &format!("order={order}"),
                        &format!("cfl={cfl}"),
                    ],
                );
                let mut s = l.build().unwrap();
                let (nx, ny) = (s.grid.nx, s.grid.ny);
                let area = s.cell_area();
                let volume0 = s.mass();
                let mut crossed = 0.0;
                while s.state.t < t {
                    let h0 = s.state.h.clone();
                    let still = |k: usize| {
                        s.state.qx[k] == 0.0 && s.state.qy.get(k).is_none_or(|&q| q == 0.0)
                    };
                    // A stage reaches one cell: a step of `order` stages, `order` cells.
                    let r = order as i64;
                    let mut quiet = vec![false; h0.len()];
                    for j in 0..ny {
                        for i in 0..nx {
                            let mut q = true;
                            for di in -r..=r {
                                for dj in -(r - di.abs())..=(r - di.abs()) {
                                    let (ii, jj) = (i as i64 + di, j as i64 + dj);
                                    if ii >= 0
                                        && jj >= 0
                                        && (ii as usize) < nx
                                        && (jj as usize) < ny
                                    {
                                        q &= still(s.grid.idx(ii as usize, jj as usize));
                                    }
                                }
                            }
                            quiet[s.grid.idx(i, j)] = q;
                        }
                    }
                    s.step(t - s.state.t).unwrap();
                    for k in 0..h0.len() {
                        if quiet[k] {
                            crossed += (s.state.h[k] - h0[k]).abs() * area;
                        }
                    }
                }
                println!(
                    "{scene} ({set}, {rest}, order {order}, CFL {cfl}, to t = {t} s): {crossed:.3e} m³ (of a volume {volume0:.3e}) \
                     across faces between cells at rest"
                );
            }
        }
    }

    /// A layer at rest on a horizontal plane whose free surface has slope `s1` μ left of
    /// X = `xk` (a face or a cell centre) and `s2` μ right of it, μ = tan 30°.
    fn kink(s1: f64, s2: f64, xk: f64, rest: &str, order: u8) -> Solver {
        let mu = 30f64.to_radians().tan();
        solver_from(&format!(
            "Scene(name: \"kink\", model: ReferencePlane(theta: 0.0),
              domain: Line(x: (0.0, 0.4), cells: 40),
              mass: Thickness(\"0.5 - {s1}*{mu}*X - if(X > {xk}, {d}*(X - {xk}), 0)\"),
              friction: Coulomb(delta0: 30.0), correction: NC, cfl: 0.5, order: {order},
              t_end: 1.0, rest_criterion: {rest})",
            d = (s2 - s1) * mu
        ))
    }

    #[test]
    fn no_cell_at_rest_changes_its_thickness_and_kinks_move() {
        // The issue's kink (one face at 1.8 μ in a slope at 0.5 μ: the two kink cells have a
        // centred slope of 1.15 μ), a kink at a cell centre, and a sharper one.
        for (s1, s2, xk) in [(0.5, 1.8, 0.2), (0.8, 1.5, 0.205), (0.3, 2.5, 0.1)] {
            for rest in ["OneSided", "Centred"] {
                for order in [1, 2] {
                    let mut s = kink(s1, s2, xk, rest, order);
                    let mut moved = 0;
                    for step in 0..400 {
                        let h0 = s.state.h.clone();
                        s.step(f64::INFINITY).unwrap();
                        for (k, h) in h0.iter().enumerate() {
                            if s.moving[k] == 0 {
                                assert_eq!(
                                    h.to_bits(),
                                    s.state.h[k].to_bits(),
                                    "{rest} order {order}: cell {k} at rest after step {step} changed"
                                );
                            }
                        }
                        moved += s.moving.iter().filter(|&&m| m == 1).count();
                    }
                    if rest == "Centred" {
                        // The cells whose centred slope is above the friction move.
                        assert!(moved > 0, "kink ({s1}, {s2}) at {xk}: nothing moved");
                    }
                }
            }
        }
    }

    #[test]
    fn a_layer_against_an_upslope_wall_feels_its_whole_weight() {
        // RP0 over B̃ = tan 30° X with a wall at the top (x_max), Coulomb 20°, a layer 5 cm
        // thick at rest against the wall. Its weight drives it at g (tan 30° − tan 20°) =
        // 2.09 m/s² away from the wall; with a mirrored bed the cell against the wall felt
        // half its bed slope, g (½ tan 30° − tan 20°) < 0, and stuck. After the first step
        // the wall cell has the interior's momentum (the layer is still uniform); later the
        // wall, which keeps the material's velocity there at zero, opens a rarefaction and
        // the wall cell lags, but keeps sliding.
        for order in [1, 2] {
            let mut s = solver_from(&format!(
                "Scene(name: \"wall\", model: ReferencePlane(theta: 0.0),
                  domain: Line(x: (0.0, 1.0), cells: 100), boundaries: (x_max: Wall),
                  bed: Offset(\"tan(rad(30))*X\"), mass: Thickness(\"if(X > 0.5, 0.05, 0)\"),
                  friction: Coulomb(delta0: 20.0), correction: NC, cfl: 0.5, order: {order},
                  t_end: 1.0)"
            ));
            let n = s.grid.nx;
            let exact = 9.81 * (30f64.to_radians().tan() - 20f64.to_radians().tan());
            let dt = s.step(f64::INFINITY).unwrap();
            let u = |s: &Solver, k: usize| -s.state.qx[k] / s.state.h[k];
            if order == 1 {
                assert!((u(&s, n - 1) - exact * dt).abs() <= 1e-12 * exact * dt);
            }
            assert!((u(&s, n - 20) - exact * dt).abs() <= 1e-12 * exact * dt);
            s.advance_to(0.05).unwrap();
            println!(
                "order {order}: wall cell {:.4} m/s, interior {:.4} m/s (exact {:.4})",
                u(&s, n - 1),
                u(&s, n - 20),
                exact * 0.05
            );
            assert!((u(&s, n - 20) - exact * 0.05).abs() <= 1e-9 * exact * 0.05);
            assert!(u(&s, n - 1) > 0.0, "the wall cell stuck");
        }
    }
}

/// Pouliquen–Forterre friction in motion (issue 22 item 2): steady uniform flow on an
/// incline reaches the closed form Fr = β h / h_stop(θ) from above and below; a layer thinner
/// than h_stop(θ) stops and stays; one on a slope steeper than δ2 accelerates, never by less
/// than g (sin θ − tan δ2 cos θ) nor more than g (sin θ − tan δ1 cos θ).
mod pouliquen_flow {
    use super::*;
    use common::{GLASS_BEADS, glass_beads, h_stop, steady_speed};

    const G: f64 = 9.81;

    /// A uniform layer of thickness `h` on RPθ, periodic, moving downslope at `u0`.
    fn layer(theta: f64, h: f64, u0: f64, two_d: bool, order: u8) -> Solver {
        let domain = if two_d {
            "Plane(x: (0.0, 0.4), y: (0.0, 0.2), cells: (8, 4))"
        } else {
            "Line(x: (0.0, 0.4), cells: 8)"
        };
        solver_from(&format!(
            "Scene(name: \"pf\", model: ReferencePlane(theta: {theta}), domain: {domain},
              boundaries: (x_min: Periodic, x_max: Periodic, y_min: Periodic, y_max: Periodic),
              mass: Thickness(\"{h}\"), initial_velocity: ({}, 0.0),
              friction: {}, correction: J, cfl: 0.9, order: {order}, t_end: 10.0)",
            -u0,
            glass_beads()
        ))
    }

    /// Downslope speeds of every cell (downslope is −X).
    fn speeds(s: &Solver) -> Vec<f64> {
        (0..s.grid.cells())
            .map(|k| -s.state.velocity(k).0)
            .collect()
    }

    #[test]
    fn steady_uniform_flow_has_the_closed_form_froude_number() {
        // Two slopes and thicknesses, from half and twice the steady speed. The relaxation
        // rate is g cos θ ∂μ/∂u at the steady state: 2.9 /s (25°, 5 mm) and 8.8 /s (24°,
        // 3 mm), so by t = 8 s the distance is e^-23 of the start at most; the scheme's
        // friction takes μ at the speed of the step's start, so its fixed point is the
        // continuum's exactly: 1e-7 is round-off and the decay's tail, not a fit.
        for (theta, h) in [(25.0, 5e-3), (24.0, 3e-3)] {
            let exact = steady_speed(h, theta, G);
            assert!(
                exact / (G * h).sqrt() > GLASS_BEADS.0,
                "the steady state lies on the Fr > β branch"
            );
            for two_d in [false, true] {
                for order in [1, 2] {
                    for start in [0.5, 2.0] {
                        let mut s = layer(theta, h, start * exact, two_d, order);
                        s.advance_to(8.0).unwrap();
                        for (k, u) in speeds(&s).into_iter().enumerate() {
                            assert!(
                                (u - exact).abs() < 1e-7 * exact,
                                "θ = {theta}, h = {h}, 2D {two_d}, order {order}, from \
                                 {start} u: cell {k} at {u} m/s, closed form {exact} m/s"
                            );
                            assert_eq!(s.state.h[k], h, "the layer stays uniform");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_layer_thinner_than_h_stop_stops_and_stays() {
        // h = h_stop(25°)/2, launched at 0.1 m/s: μ ≥ μ_stop(h) > tan θ at every speed, so it
        // decelerates at least at g (μ_stop(h) cos θ − sin θ) and stops by u0 / that; at
        // rest μ_start(h) > tan θ holds it.
        let theta = 25.0f64;
        let h = 0.5 * h_stop(theta);
        let (_, l, _, d1, d2, _) = GLASS_BEADS;
        let (t1, t2) = (d1.to_radians().tan(), d2.to_radians().tan());
        let mu_stop = t1 + (t2 - t1) / (1.0 + h / l);
        let th = theta.to_radians();
        let bound = 0.1 / (G * (mu_stop * th.cos() - th.sin()));
        for two_d in [false, true] {
            let mut s = layer(theta, h, 0.1, two_d, 1);
            let mut stopped = None;
            while s.time() < bound + 1.0 {
                s.step(bound + 1.0 - s.time()).unwrap();
                let u = speeds(&s)[0];
                if stopped.is_some() {
                    assert_eq!(u, 0.0, "started again at t = {}", s.time());
                } else if u == 0.0 {
                    stopped = Some(s.time());
                }
            }
            let t = stopped.expect("the thin layer never stopped");
            println!("h = {h:.2e} m: stopped at t = {t:.4} s (bound {bound:.4} s)");
            assert!(t <= bound + s.last_dt, "stopped at {t} s, after {bound} s");
        }
    }

    #[test]
    fn a_layer_on_a_slope_above_delta2_accelerates() {
        let (_, _, _, d1, d2, _) = GLASS_BEADS;
        let th = 33f64.to_radians();
        let (t1, t2) = (d1.to_radians().tan(), d2.to_radians().tan());
        let (least, most) = (
            G * (th.sin() - t2 * th.cos()),
            G * (th.sin() - t1 * th.cos()),
        );
        for two_d in [false, true] {
            let u0 = 0.2;
            let mut s = layer(33.0, 5e-3, u0, two_d, 2);
            let mut last = (0.0, u0);
            while s.time() < 1.0 {
                s.step(1.0 - s.time()).unwrap();
                let (t, u) = (s.time(), speeds(&s)[0]);
                let a = (u - last.1) / (t - last.0);
                assert!(
                    a >= least * (1.0 - 1e-9) && a <= most * (1.0 + 1e-9),
                    "t = {t}: acceleration {a}, bounds {least}..{most}"
                );
                last = (t, u);
            }
        }
    }
}

/// Table 1 inside the solver (issue 22 item 3): in a run, the C that each of the nine
/// corrections applies at every wet cell equals Table 1's definition, written out here on
/// its own (not through `Rule`), from the run's state at the start of the step: J = 1 −
/// sinθ ∂X(B̃ + H) and J_B̃ = 1 − sinθ ∂X B̃ by centred differences in X, the driving slope
/// |S| = |(tanθ + ∂X̂ζ, ∂Yζ)| (ζ = B̃ + H, X̂ = X / cosθ), |U| at the start of the step and
/// |U|max the largest of them, μ = tan δ0, J entering as J₊ (the default reading). The
/// state is Test 2's built bed (B̃ of the corner between the 45° slope and the horizontal,
/// so J_B̃ ≠ 1 on the horizontal) in 2D with a lateral tilt, its wedge moved down to the
/// corner and run until it spreads across it, so that cells on both sides of every
/// condition are checked.
mod table1_in_solver {
    use super::*;
    use repose::physics::correction::Correction;

    fn run(correction: &str) -> Solver {
        let mut s = solver_from(&format!(
            "Scene(name: \"t2-2d\", model: ReferencePlane(theta: 45.0),
              domain: Plane(x: (-4.0, 4.0), y: (-2.0, 2.0), cells: (160, 40)),
              bed: Cartesian(\"max(x, 0)\"),
              mass: Surface(\"max(min(0.5 + 3*(x - 0.5) + 0.4*y, 2.0), max(x, 0))\"),
              friction: Coulomb(delta0: 30.0), correction: {correction}, cfl: 0.7,
              order: 1, t_end: 1.0)"
        ));
        s.advance_to(0.4).unwrap();
        s
    }

    #[test]
    fn every_correction_applies_table_1_at_every_cell() {
        let mut seen = [0usize; 6];
        for c in Correction::ALL {
            let mut s = run(&format!("{c:?}"));
            let (nx, ny) = (s.grid.nx, s.grid.ny);
            let (sin, cos, tan) = (
                s.physics.plane.sin,
                s.physics.plane.cos,
                s.physics.plane.tan,
            );
            let (dx, dy) = (s.grid.dx, s.grid.dy);
            let mu = 30f64.to_radians().tan();
            let h0 = s.state.h.clone();
            let zeta: Vec<f64> = h0.iter().zip(s.bed()).map(|(h, b)| b + h).collect();
            let b = s.bed().to_vec();
            let speed0: Vec<f64> = (0..h0.len())
                .map(|k| {
                    if h0[k] > 1e-12 {
                        s.state.velocity(k).0.hypot(s.state.velocity(k).1)
                    } else {
                        0.0
                    }
                })
                .collect();
            let umax = speed0.iter().cloned().fold(0.0, f64::max);
            assert!(
                (s.max_speed() - umax).abs() <= 1e-14 * umax,
                "{c}: |U|max {} vs the state's {umax}",
                s.max_speed()
            );
            s.step(f64::INFINITY).unwrap();
            let (mut checked, mut near) = (0, 0);
            for j in 1..ny - 1 {
                for i in 1..nx - 1 {
                    let k = s.grid.idx(i, j);
                    if s.state.h[k] <= 1e-12 {
                        continue;
                    }
                    let (l, r) = (s.grid.idx(i - 1, j), s.grid.idx(i + 1, j));
                    let (d, u) = (s.grid.idx(i, j - 1), s.grid.idx(i, j + 1));
                    // Written as the kernel rounds them (its 1/(2ΔX), 1/(2ΔX̂), 1/(2ΔY)),
                    // so that cells on an edge are judged as the kernel judges them.
                    let (i2dx, i2dxh, i2dy) = (0.5 / dx, 0.5 / (dx / cos), 0.5 / dy);
                    let jac = 1.0 - sin * (zeta[r] - zeta[l]) * i2dx;
                    let j_b = 1.0 - sin * (b[r] - b[l]) * i2dx;
                    let (sx, sy) = (
                        tan + (zeta[r] - zeta[l]) * i2dxh,
                        (zeta[u] - zeta[d]) * i2dy,
                    );
                    let slope = (sx * sx + sy * sy).sqrt();
                    // Cells within a few ulps of a condition's edge (not on it exactly, as J
                    // is wherever ζ is level in X) are counted, not judged.
                    let edge =
                        |a: f64, b: f64| a != b && (a - b).abs() <= 1e-14 * (a.abs() + b.abs());
                    if edge(speed0[k], 0.1 * umax) || edge(slope, mu) || edge(jac, 1.0) {
                        println!(
                            "near an edge: |U| {} of {}, |S| {slope}, J {jac}",
                            speed0[k],
                            0.1 * umax
                        );
                        near += 1;
                        continue;
                    }
                    let slow = speed0[k] <= 0.1 * umax;
                    let path = (jac < 1.0 && slope < mu) || (jac > 1.0 && slope > mu);
                    let (jp, jb) = (jac.max(0.0), j_b.abs());
                    let expected = match c {
                        Correction::NC => 1.0,
                        Correction::J => jp,
                        Correction::JB => jb,
                        Correction::Velocity => {
                            if slow {
                                jp
                            } else {
                                1.0
                            }
                        }
                        Correction::VelocityStar => {
                            if slow {
                                jp
                            } else {
                                jb
                            }
                        }
                        Correction::Slope => {
                            if path {
                                jp
                            } else {
                                1.0
                            }
                        }
                        Correction::SlopeStar => {
                            if path {
                                jp
                            } else {
                                jb
                            }
                        }
                        Correction::Mixed => {
                            if slow && path {
                                jp
                            } else {
                                1.0
                            }
                        }
                        Correction::MixedStar => {
                            if slow && path {
                                jp
                            } else {
                                jb
                            }
                        }
                    };
                    let got = s.correction[k];
                    assert!(
                        (got - expected).abs() <= 1e-12 * expected.abs().max(1.0),
                        "{c} at cell ({i}, {j}): C = {got}, Table 1 gives {expected} \
                         (J {jac}, J_B̃ {j_b}, |S| {slope}, |U| {}, |U|max {umax})",
                        speed0[k]
                    );
                    checked += 1;
                    seen[0] += slow as usize;
                    seen[1] += !slow as usize;
                    seen[2] += path as usize;
                    seen[3] += !path as usize;
                    seen[4] += (j_b != 1.0) as usize;
                    seen[5] += (jac > 1.0) as usize;
                }
            }
            println!("{c}: {checked} wet cells checked, {near} within round-off of an edge");
            assert!(
                checked > 500 && near * 100 <= checked,
                "{c}: {checked} checked, {near} near"
            );
        }
        println!(
            "slow {}, fast {}, pathological {}, not {}, J_B̃ ≠ 1 {}, J > 1 {}",
            seen[0], seen[1], seen[2], seen[3], seen[4], seen[5]
        );
        assert!(
            seen.iter().all(|&n| n > 50),
            "the state must straddle every condition: {seen:?}"
        );
    }
}

mod axes {
    //! The X and Y faces of the RPθ scheme are one kernel (`solver::sweep::FaceRow`): on a
    //! horizontal reference plane (θ = 0, where nothing tells X from Y) the same pile on a
    //! bed falling along +X and along +Y is held the same, exactly, and flows the same, to
    //! round-off (the update sums its X and its Y faces in one order, so a transposed run
    //! is not bit for bit the same).
    use super::*;

    /// A mound of 5 cm over a radius of 0.3 m on a bed falling at 20° along `axis`.
    fn mound_on_ramp(axis: &str, delta0: f64, order: u8) -> Solver {
        solver_from(&format!(
            "Scene(name: \"ramp\", model: ReferencePlane(theta: 0.0),
              domain: Plane(x: (-1.0, 1.0), y: (-1.0, 1.0), cells: (48, 48)),
              bed: Offset(\"-tan(rad(20))*{axis}\"),
              mass: Paraboloid(center: (0.0, 0.0), amplitude: 0.05, radius: 0.3),
              friction: Coulomb(delta0: {delta0}), correction: J, cfl: 0.9, order: {order},
              t_end: 1.0)"
        ))
    }

    #[test]
    fn a_pile_falling_along_x_or_along_y_is_held_and_flows_alike() {
        // The free surface is at most atan(tan 20° + 2 · 0.05/0.3) = 34.9° steep: δ = 38°
        // holds it on both axes; with δ = 15°, below the bed's 20°, the whole mound slides.
        for order in [1, 2] {
            assert_exact_rest(mound_on_ramp("X", 38.0, order), 300);
            assert_exact_rest(mound_on_ramp("Y", 38.0, order), 300);
            let (mut x, mut y) = (
                mound_on_ramp("X", 15.0, order),
                mound_on_ramp("Y", 15.0, order),
            );
            x.advance_to(0.3).unwrap();
            y.advance_to(0.3).unwrap();
            let n = 48;
            let hmax = x.state.h.iter().cloned().fold(0.0, f64::max);
            let moving = x.moving.iter().filter(|&&m| m == 1).count();
            assert!(
                moving > 100,
                "order {order}: the mound must flow ({moving} moving)"
            );
            let qmax = x.state.qx.iter().fold(0.0f64, |m, q| m.max(q.abs()));
            let (mut dh, mut dq) = (0.0f64, 0.0f64);
            for j in 0..n {
                for i in 0..n {
                    let (a, b) = (j * n + i, i * n + j);
                    dh = dh.max((x.state.h[a] - y.state.h[b]).abs());
                    dq = dq.max((x.state.qx[a] - y.state.qy[b]).abs());
                    dq = dq.max((x.state.qy[a] - y.state.qx[b]).abs());
                }
            }
            println!(
                "order {order}: transposed |ΔH|/H {:.1e}, |Δq|/q {:.1e}",
                dh / hmax,
                dq / qmax
            );
            assert!(
                dh <= 1e-11 * hmax && dq <= 1e-11 * qmax,
                "order {order}: {dh:e} {dq:e}"
            );
        }
    }
}

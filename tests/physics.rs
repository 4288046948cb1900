//! Physics tests of the solver: exact rest below the threshold, exact and analytic
//! solutions, conservation and positivity. Each asserts a number from physics.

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
}

//! The general-topography model (eq. 32, CURV in 1D): reduction to RPθ on a plane, exact rest
//! on a curved bed, rotation invariance, lakes at rest, conservation, exact acceleration of a
//! thin layer, the curvature term, and scene/raster errors.

mod common;

use common::{assert_exact_rest, solver_from};
use repose::scene::LoadedScene;
use repose::solver::Solver;
use repose::solver::diagnostics::cartesian_slope;

/// A general-model scene.
fn scene(domain: &str, bed: &str, mass: &str, friction: &str, order: u8, extra: &str) -> String {
    format!(
        "Scene(name: \"t\", model: Topography(curvature: true), domain: {domain}, bed: {bed},
          mass: {mass}, friction: {friction}, correction: J, cfl: 0.9, order: {order},
          t_end: 1.0, {extra})"
    )
}

/// Relative L1 distance between two thickness fields.
fn rel_l1(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum();
    d / b.iter().map(|v| v.abs()).sum::<f64>()
}

mod plane {
    use super::*;

    fn pair(cells: usize, order: u8) -> (Solver, Solver) {
        let domain = format!("Line(x: (50.0, 63.0), cells: {cells})");
        let mass = "Paraboloid(center: (60.0, 0.0), amplitude: 5.0, radius: 1.0)";
        // The general model's rest criterion (one-sided) for both.
        let rp = format!(
            "Scene(name: \"rp\", model: ReferencePlane(theta: 45.0), domain: {domain},
              mass: {mass}, friction: Coulomb(delta0: 30.0), correction: NC, cfl: 0.9,
              order: {order}, t_end: 1.0, rest_criterion: OneSided)"
        );
        let general = scene(
            &domain,
            "Cartesian(\"x\")",
            mass,
            "Coulomb(delta0: 30.0)",
            order,
            "",
        )
        .replace("correction: J", "correction: NC");
        (solver_from(&rp), solver_from(&general))
    }

    #[test]
    fn the_general_model_on_a_plane_is_rp_theta_to_round_off() {
        // Same equations on a plane (s = (sinθ, 0), c = cosθ, 𝓗 = 0), and since issue 21 the
        // same scheme: the plane's weight enters both through the reconstructed potential
        // (before, RPθ took it as a source and the two differed by a discretisation error
        // that shrank with Δx), with the same rest criterion; NC, so that the models' two
        // forms of J do not enter.
        for order in [1u8, 2] {
            let mut d = Vec::new();
            for cells in [1300, 2600] {
                let (mut rp, mut general) = pair(cells, order);
                rp.advance_to(0.25).unwrap();
                general.advance_to(0.25).unwrap();
                d.push(rel_l1(&general.state.h, &rp.state.h));
                assert!((general.mass() - rp.mass()).abs() < 1e-12 * rp.mass());
            }
            println!(
                "order {order}: relative L1 distance RP45 vs general on 1300/2600 cells: {d:?}"
            );
            // Round-off, amplified by the limiters at second order (3e-11 measured, 2600 cells).
            assert!(d.iter().all(|&x| x < 1e-9), "{d:?}");
        }
    }

    #[test]
    fn the_same_threshold_of_motion_as_rp_theta() {
        // A low parabola on 45° (∂X H ≤ 0.4, so that its surface does not fold: J > 0): both
        // models hold it exactly when δ0 exceeds the steepest chord of the discrete free
        // surface (≈ 60.8° at the front, arctan((1 + 0.4c)/(1 − 0.4s))), and move it below.
        let domain = "Line(x: (55.0, 63.0), cells: 800)";
        let mass = "Paraboloid(center: (60.0, 0.0), amplitude: 0.2, radius: 1.0)";
        // The general model's rest criterion (one-sided) for both: the face chord decides.
        let rp = |d: f64| {
            solver_from(&format!(
                "Scene(name: \"rp\", model: ReferencePlane(theta: 45.0), domain: {domain},
                  mass: {mass}, friction: Coulomb(delta0: {d}), correction: J, cfl: 0.9,
                  t_end: 1.0, rest_criterion: OneSided)"
            ))
        };
        let general = |d: f64| {
            solver_from(&scene(
                domain,
                "Cartesian(\"x\")",
                mass,
                &format!("Coulomb(delta0: {d})"),
                1,
                "",
            ))
        };
        let (a, b) = (steepest_chord(&rp(80.0)), steepest_chord(&general(80.0)));
        println!("steepest chord: RP45 {a:.4}°, general {b:.4}°");
        assert!((a - 60.8).abs() < 0.2 && (a - b).abs() < 1e-6, "{a} {b}");
        assert_exact_rest(rp(a + 0.01), 2000);
        assert_exact_rest(general(a + 0.01), 2000);
        for s in [rp(a - 0.01), general(a - 0.01)] {
            assert!(changes_in_one_step(s));
        }
        // RPθ's own (centred) criterion weighs each cell's friction against the mean of its
        // two faces' driving slopes, so its threshold lies below the steepest chord, by
        // about half the change of the chord from one face to the next (the surface's
        // curvature times Δx): bracketed by bisection to 0.001°.
        let centred = |d: f64| {
            solver_from(&format!(
                "Scene(name: \"rp\", model: ReferencePlane(theta: 45.0), domain: {domain},
                  mass: {mass}, friction: Coulomb(delta0: {d}), correction: J, cfl: 0.9,
                  t_end: 1.0)"
            ))
        };
        let (mut lo, mut hi) = (a - 5.0, a + 0.01);
        assert!(changes_in_one_step(centred(lo)) && !changes_in_one_step(centred(hi)));
        while hi - lo > 1e-3 {
            let mid = 0.5 * (lo + hi);
            if changes_in_one_step(centred(mid)) {
                lo = mid
            } else {
                hi = mid
            }
        }
        println!("RP45 centred threshold {hi:.4}° (steepest chord {a:.4}°)");
        assert_exact_rest(centred(hi + 0.01), 2000);
        // Measured 0.075° below.
        assert!(
            hi <= a + 1e-3 && a - hi < 0.2,
            "centred threshold {hi}° against {a}°"
        );
    }
}

/// Whether one step changes the state (momentum, or mass moved by a face no longer held).
fn changes_in_one_step(mut s: Solver) -> bool {
    let h0 = s.state.h.clone();
    s.step(f64::INFINITY).unwrap();
    s.moving.contains(&1) || s.state.h != h0
}

/// The steepest chord, in degrees, between the Cartesian free-surface points of two
/// neighbouring cells of a 1D solver (the bed point where a cell is dry): with C = |J| the
/// discrete threshold of motion (`solver::rp`, `solver::general`).
fn steepest_chord(s: &Solver) -> f64 {
    let h = &s.state.h;
    (0..s.grid.nx - 1)
        .filter(|&i| h[i] > 0.0 || h[i + 1] > 0.0)
        .map(|i| {
            let (xl, zl, _) = s.point(i, 0, h[i]);
            let (xr, zr, _) = s.point(i + 1, 0, h[i + 1]);
            ((zr - zl) / (xr - xl)).abs().atan().to_degrees()
        })
        .fold(0.0, f64::max)
}

mod rest {
    use super::*;

    /// A low mound in the bend of Test 3 (slopes 15° to 45°).
    fn mound(delta: f64, order: u8) -> Solver {
        solver_from(&scene(
            "Line(x: (40.0, 60.0), cells: 2000)",
            "Bend(corner: (50.0, 13.397459621556135), angles: (15.0, 45.0), tangent: 5.0)",
            "Paraboloid(center: (50.0, 0.0), amplitude: 0.1, radius: 2.0)",
            &format!("Coulomb(delta0: {delta})"),
            order,
            "",
        ))
    }

    #[test]
    fn a_pile_on_the_curved_test3_bed_below_the_threshold_stays_exactly_at_rest() {
        let s = mound(80.0, 1);
        let max = steepest_chord(&s);
        let centred = (0..s.grid.nx)
            .filter(|&i| s.state.h[i] > 0.0)
            .map(|i| cartesian_slope(&s, i, 0).atan().to_degrees())
            .fold(0.0, f64::max);
        println!("mound in the bend: steepest chord {max:.4}°, centred {centred:.4}°");
        assert!(max > 30.0 && max < 50.0, "{max}");
        for order in [1, 2] {
            assert_exact_rest(mound(max + 0.01, order), 5000);
            // …and it is the threshold that holds it: just below, it moves.
            assert!(
                changes_in_one_step(mound(max - 0.01, order)),
                "order {order}"
            );
        }
    }
}

mod symmetry {
    use super::*;

    fn release(bed: &str) -> Solver {
        let mut s = solver_from(&scene(
            "Plane(x: (-1.0, 1.0), y: (-1.0, 1.0), cells: (48, 48))",
            &format!("Cartesian(\"{bed}\")"),
            "Cap(center: (0.0, 0.0), radius: 0.35, height: 0.12)",
            "Coulomb(delta0: 20.0)",
            2,
            "",
        ));
        s.advance_to(0.15).unwrap();
        s
    }

    #[test]
    fn the_same_release_along_plus_x_minus_x_and_plus_y_agrees_to_round_off() {
        let t = 30f64.to_radians().tan();
        let px = release(&format!("{t:?}*x"));
        let mx = release(&format!("-{t:?}*x"));
        let py = release(&format!("{t:?}*y"));
        let n = 48;
        let hmax = px.state.h.iter().cloned().fold(0.0, f64::max);
        let moved = px.moving.iter().filter(|&&m| m == 1).count();
        assert!(moved > 100, "the release must flow: {moved} moving cells");
        let (mut dm, mut dt) = (0.0f64, 0.0f64);
        for j in 0..n {
            for i in 0..n {
                let h = px.state.h[j * n + i];
                dm = dm.max((h - mx.state.h[j * n + (n - 1 - i)]).abs());
                dt = dt.max((h - py.state.h[i * n + j]).abs());
            }
        }
        println!(
            "max |ΔH| / max H: mirrored {:.2e}, transposed {:.2e}",
            dm / hmax,
            dt / hmax
        );
        assert!(dm <= 1e-11 * hmax && dt <= 1e-11 * hmax, "{dm:e} {dt:e}");
    }
}

mod lake {
    use super::*;

    #[test]
    fn a_frictionless_lake_in_a_bowl_stays_at_rest() {
        for order in [1, 2] {
            let mut s = solver_from(&scene(
                "Plane(x: (-1.0, 1.0), y: (-1.0, 1.0), cells: (40, 40))",
                "Cartesian(\"0.6*(x*x + y*y) + 0.2*x*y\")",
                "Surface(\"0.25\")",
                "Coulomb(delta0: 0.0)",
                order,
                "",
            ));
            let h0 = s.state.h.clone();
            let wet = h0.iter().filter(|&&h| h > 0.0).count();
            assert!(wet > 300, "{wet}");
            for _ in 0..1000 {
                s.step(f64::INFINITY).unwrap();
            }
            let dh = s
                .state
                .h
                .iter()
                .zip(&h0)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            println!(
                "order {order}: max speed {:.2e} m/s, max |ΔH| {dh:.2e} m",
                s.max_speed()
            );
            // Round-off of the initial surface (bisection) only.
            assert!(s.max_speed() < 1e-9, "{}", s.max_speed());
            assert!(dh < 1e-12, "{dh}");
        }
    }
}

mod conservation {
    use super::*;

    #[test]
    fn mass_to_round_off_with_walls_on_a_curved_bed() {
        let mut s = solver_from(&scene(
            "Plane(x: (-1.0, 1.0), y: (-1.0, 1.0), cells: (40, 40))",
            "Cartesian(\"0.4*(x*x + y*y) + 0.3*x\")",
            "Cap(center: (0.4, 0.2), radius: 0.4, height: 0.2)",
            "Coulomb(delta0: 10.0)",
            2,
            "boundaries: (x_min: Wall, x_max: Wall, y_min: Wall, y_max: Wall),",
        ));
        let m0 = s.mass();
        s.advance_to(0.5).unwrap();
        assert!(s.moving.contains(&1));
        assert!(s.state.h.iter().all(|&h| h >= 0.0));
        assert!((s.mass() - m0).abs() < 1e-12 * m0, "{} {}", s.mass(), m0);
        assert_eq!(s.outflow, 0.0);
    }
}

mod slope {
    use super::*;

    #[test]
    fn a_thin_layer_on_a_slope_accelerates_as_g_sin_minus_mu_cos() {
        // 2 mm on a 45° plane with 1 cm cells: c H = 1.4 mm is below the bed step between
        // cells (1 cm), the case hydrostatic reconstruction handles worst. At second order
        // the interior of the layer must accelerate exactly at g (sinθ − tanδ cosθ).
        let mut s = solver_from(&scene(
            "Line(x: (0.0, 10.0), cells: 1000)",
            "Cartesian(\"x\")",
            "Thickness(\"0.002*clamp(10*min(X - 3, 7 - X), 0, 1)\")",
            "Coulomb(delta0: 30.0)",
            2,
            "",
        ));
        s.advance_to(0.2).unwrap();
        let th = 45f64.to_radians();
        let exact = 9.81 * (th.sin() - 30f64.to_radians().tan() * th.cos()) * 0.2;
        let (u, _) = s.state.velocity(500);
        println!("U′ at X = 5: {u} m/s, exact −{exact}");
        assert!((u + exact).abs() < 1e-9 * exact, "{u} vs −{exact}");
    }
}

mod curvature {
    use super::*;

    fn test3(curvature: bool) -> Solver {
        let l = common::load(
            "test3-bend-15-45.ron",
            &["cells=1750", &format!("curvature={curvature}")],
        );
        let mut s = l.build().unwrap();
        s.advance_to(4.0).unwrap();
        s
    }

    fn front(s: &Solver) -> f64 {
        (0..s.grid.nx)
            .filter(|&i| s.state.h[i] > 1e-3)
            .map(|i| s.grid.x(i))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn curvature_slows_the_flow_through_the_concave_bend() {
        // ∂²B > 0 in the bend: (1 + U′²𝓗/(g c)) > 1 raises the friction (section 5.3).
        let (with, without) = (test3(true), test3(false));
        let (fw, fo) = (front(&with), front(&without));
        println!("Test 3 at t = 4 s: front with 𝓗 {fw:.3}, with 𝓗 = 0 {fo:.3}");
        assert!(fw > fo + 0.5, "{fw} vs {fo}");
    }

    #[test]
    fn on_a_plane_the_curvature_switch_changes_nothing() {
        let run = |c: bool| {
            let text = scene(
                "Line(x: (55.0, 63.0), cells: 800)",
                "Cartesian(\"x\")",
                "Paraboloid(center: (60.0, 0.0), amplitude: 5.0, radius: 1.0)",
                "Coulomb(delta0: 30.0)",
                2,
                "",
            )
            .replace("curvature: true", &format!("curvature: {c}"));
            let mut s = solver_from(&text);
            s.advance_to(0.2).unwrap();
            s.state.h
        };
        // 𝓗 from second differences of a sampled plane is round-off (~1e-13), not 0.
        let (a, b) = (run(true), run(false));
        assert!(rel_l1(&a, &b) < 1e-10, "{}", rel_l1(&a, &b));
    }
}

mod errors {
    use super::*;

    const RASTER: &str = "ncols 4\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 0.5\n\
                          1 1 1 1\n2 2 2 2\n3 3 3 3\n";

    fn load_with(raster: &str, cells: &str) -> String {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("bed.asc"), raster).unwrap();
        let text = format!(
            "Scene(name: \"r\", model: Topography(curvature: true),\n\
             domain: Plane(x: (0.0, 2.0), y: (0.0, 1.5), cells: {cells}),\n\
             bed: Raster(\"bed.asc\"),\n\
             mass: Cap(center: (1.0, 0.75), radius: 0.5, height: 0.1),\n\
             friction: Coulomb(delta0: 30.0), correction: J, cfl: 0.5, t_end: 1.0)"
        );
        let path = dir.path().join("scene.ron");
        std::fs::write(&path, text).unwrap();
        match LoadedScene::load(&path).and_then(|l| l.build().map(|_| ())) {
            Ok(()) => "ok".into(),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn a_good_raster_loads() {
        assert_eq!(load_with(RASTER, "(4, 3)"), "ok");
    }

    #[test]
    fn malformed_rasters_name_the_file_and_the_line() {
        let cases = [
            (
                RASTER.replace("cellsize", "cellsise"),
                "bed.asc:5:",
                "unknown header key",
            ),
            (
                RASTER.replace("2 2 2 2", "2 2 2"),
                "bed.asc:7:",
                "expected 4 values",
            ),
            (
                RASTER.replace("3 3 3 3", "3 nan 3 3"),
                "bed.asc:8:",
                "finite",
            ),
            (
                RASTER.replace("nrows 3", "nrows 4"),
                "bed.asc:8:",
                "expected 4 rows",
            ),
        ];
        for (text, place, what) in cases {
            let e = load_with(&text, "(4, 3)");
            assert!(e.contains(place) && e.contains(what), "{e}");
            assert!(e.contains("raster named at"), "{e}");
        }
    }

    #[test]
    fn a_raster_that_does_not_match_the_domain_is_an_error() {
        let e = load_with(RASTER, "(8, 6)");
        assert!(
            e.contains("scene.ron:3:") && e.contains("4 × 3 cells"),
            "{e}"
        );
        assert!(e.contains("must be the same"), "{e}");
    }

    #[test]
    fn the_general_model_needs_a_bed_elevation() {
        let e = LoadedScene::parse(
            "Scene(name: \"x\", model: Topography(curvature: true),
              domain: Line(x: (0.0, 1.0), cells: 10), mass: Thickness(\"0.1\"),
              friction: Coulomb(delta0: 30.0), correction: J, cfl: 0.5, t_end: 1.0)",
            "s.ron",
        )
        .unwrap_err();
        assert!(
            e.to_string().starts_with("s.ron:1:") && e.message.contains("needs the bed"),
            "{e}"
        );
    }
}

mod reference_path {
    //! The solver's kernels are sweeps (`solver::rp::sweep` for RPθ, `solver::general::sweep` for
    //! the general model): bands of padded rows, vectorised face and cell loops, dry regions
    //! skipped. The general model also keeps its plain face-by-face kernel
    //! (`solver::general::reference`, `Solver::set_reference_kernel`). On a flat horizontal bed the two
    //! models are the same equations (c = 1, s = 0, 𝓗 = 0; on any other bed H is measured
    //! differently) and the schemes the same arithmetic, so the RPθ sweep must agree with the
    //! plain general kernel to round-off; on curved beds the general sweep must reproduce the
    //! plain kernel bit for bit.
    use super::*;

    fn pair(domain: &str, mass: &str, order: u8) -> (Solver, Solver) {
        let common = format!(
            "domain: {domain}, mass: {mass}, friction: Coulomb(delta0: 5.0), correction: J,
             cfl: 0.8, order: {order}, t_end: 1.0,
             boundaries: (x_min: Wall, x_max: Open, y_min: Open, y_max: Wall)"
        );
        // The general model's criterion is the one-sided one: the RPθ run takes it too.
        let rp = format!(
            "Scene(name: \"rp\", model: ReferencePlane(theta: 0.0), bed: Plane, \
             rest_criterion: OneSided, {common})"
        );
        let general = format!(
            "Scene(name: \"g\", model: Topography(curvature: true), bed: Cartesian(\"0\"), {common})"
        );
        let mut general = solver_from(&general);
        general.set_reference_kernel(true);
        (solver_from(&rp), general)
    }

    #[test]
    fn optimised_rp_kernel_equals_the_plain_general_kernel_on_a_horizontal_bed() {
        for (domain, mass) in [
            (
                "Line(x: (-2.0, 2.0), cells: 400)",
                "Paraboloid(center: (0.3, 0.0), amplitude: 0.5, radius: 1.0)",
            ),
            (
                "Plane(x: (-2.0, 2.0), y: (-1.5, 1.5), cells: (80, 60))",
                "Paraboloid(center: (0.3, -0.2), amplitude: 2.0, radius: 0.8)",
            ),
        ] {
            for order in [1u8, 2] {
                let (mut rp, mut general) = pair(domain, mass, order);
                let mut worst = 0.0f64;
                for _ in 0..200 {
                    rp.step(f64::INFINITY).unwrap();
                    general.step(f64::INFINITY).unwrap();
                    for k in 0..rp.grid.cells() {
                        worst = worst.max((rp.state.h[k] - general.state.h[k]).abs());
                    }
                }
                let moving = rp.moving.iter().filter(|&&m| m == 1).count();
                println!(
                    "{domain}, order {order}: max |ΔH| {worst:.2e} over 200 steps, {moving} moving cells"
                );
                assert!(moving > 20, "the test needs a flow");
                assert!(worst < 1e-12, "{worst:e}");
                assert!((rp.state.t - general.state.t).abs() < 1e-12 * rp.state.t);
            }
        }
    }
}

mod sweep_vs_reference {
    //! The general model's sweep against its plain face-by-face kernel, bit for bit, on
    //! curved beds with every kind of boundary, both friction laws, at both orders, in 1D
    //! and 2D.
    use super::*;

    fn compare(text: &str, steps: usize) {
        let mut fast = solver_from(text);
        let mut plain = solver_from(text);
        plain.set_reference_kernel(true);
        for n in 0..steps {
            fast.step(f64::INFINITY).unwrap();
            plain.step(f64::INFINITY).unwrap();
            assert_eq!(fast.state, plain.state, "step {n}");
        }
        assert_eq!(fast.jacobian, plain.jacobian);
        assert_eq!(fast.correction, plain.correction);
        assert_eq!(fast.moving, plain.moving);
        assert_eq!(fast.outflow.to_bits(), plain.outflow.to_bits());
        let moving = fast.moving.iter().filter(|&&m| m == 1).count();
        println!("{moving} cells moving after {steps} steps: identical");
        assert!(moving > 20, "the test needs a flow");
    }

    #[test]
    fn the_general_sweep_is_the_plain_kernel_bit_for_bit() {
        let bowl = "0.5 * (x * x + 0.5 * y * y) + 0.2 * sin(2 * x) * cos(3 * y)";
        for order in [1, 2] {
            for (bc, corr, friction, readings) in [
                (
                    "(x_min: Wall, x_max: Open, y_min: Open, y_max: Wall)",
                    "J",
                    "Coulomb(delta0: 8.0)",
                    "",
                ),
                // The paper's readings (physics::readings): J = 1 − s·∇H, J₊, and |U|max
                // from the companion NC run (which inherits the kernel).
                (
                    "(x_min: Wall, x_max: Open, y_min: Open, y_max: Wall)",
                    "MixedStar",
                    "Coulomb(delta0: 8.0)",
                    "readings: (jacobian: Paper, speed_max: Uncorrected, j_factor: Positive),",
                ),
                (
                    "(x_min: Periodic, x_max: Periodic, y_min: Wall, y_max: Wall)",
                    "MixedStar",
                    "Pouliquen(beta: 0.136, L: 0.00065, gamma: 0.001, delta1: 8.0, delta2: 20.0, delta3: 9.0)",
                    "",
                ),
                (
                    "(x_min: Open, x_max: Wall, y_min: Periodic, y_max: Periodic)",
                    "Slope",
                    "Coulomb(delta0: 12.0)",
                    "",
                ),
            ] {
                compare(
                    &format!(
                        "Scene(name: \"bowl\", model: Topography(curvature: true),
                         domain: Plane(x: (-2.0, 2.0), y: (-1.5, 1.5), cells: (60, 44)),
                         bed: Cartesian(\"{bowl}\"),
                         mass: Paraboloid(center: (0.8, 0.3), amplitude: 0.4, radius: 0.7),
                         friction: {friction}, correction: {corr}, cfl: 0.8, order: {order},
                         t_end: 1.0, boundaries: {bc}, {readings})"
                    ),
                    60,
                );
            }
            compare(
                &format!(
                    "Scene(name: \"line\", model: Topography(curvature: true),
                     domain: Line(x: (0.0, 70.0), cells: 700),
                     bed: Bend(corner: (50.0, 13.397459621556135), angles: (15.0, 45.0), tangent: 5.0),
                     mass: Paraboloid(center: (60.0, 0.0), amplitude: 5.0, radius: 1.0),
                     friction: Coulomb(delta0: 30.0), correction: J, cfl: 0.8, order: {order},
                     t_end: 1.0, boundaries: (x_min: Wall, x_max: Open))"
                ),
                300,
            );
            compare(
                &format!(
                    "Scene(name: \"line, the paper's J\", model: Topography(curvature: true),
                     domain: Line(x: (0.0, 70.0), cells: 700),
                     bed: Bend(corner: (50.0, 13.397459621556135), angles: (15.0, 45.0), tangent: 5.0),
                     mass: Paraboloid(center: (60.0, 0.0), amplitude: 5.0, radius: 1.0),
                     friction: Coulomb(delta0: 30.0), correction: J, cfl: 0.8, order: {order},
                     t_end: 1.0, boundaries: (x_min: Wall, x_max: Open),
                     readings: (jacobian: Paper))"
                ),
                300,
            );
        }
    }
}

mod thickness {
    //! Initial thickness given vertically or normal to the bed, converted by geometry.
    use super::*;

    const SLOPE: f64 = 0.5;

    #[test]
    fn a_uniform_vertical_layer_on_a_plane_is_h_cos_theta_normal_to_it() {
        // Free surface 0.2 m above the bed z = 0.5 x, vertically: H = 0.2 cosθ, tanθ = 0.5.
        let s = solver_from(&scene(
            "Line(x: (0.0, 4.0), cells: 40)",
            &format!("Cartesian(\"{SLOPE}*x\")"),
            &format!("Surface(\"{SLOPE}*x + 0.2\")"),
            "Coulomb(delta0: 30.0)",
            1,
            "",
        ));
        let want = 0.2 * SLOPE.atan().cos();
        for (i, &h) in s.state.h.iter().enumerate() {
            assert!((h - want).abs() < 1e-12, "cell {i}: {h} vs {want}");
        }
    }

    fn raster(value: f64) -> String {
        let mut t = String::from("ncols 8\nnrows 4\nxllcorner 0\nyllcorner 0\ncellsize 0.5\n");
        for _ in 0..4 {
            t.push_str(&vec![value.to_string(); 8].join(" "));
            t.push('\n');
        }
        t
    }

    fn raster_scene(measured: &str) -> Solver {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("mass.asc"), raster(0.2)).unwrap();
        let text = scene(
            "Plane(x: (0.0, 4.0), y: (0.0, 2.0), cells: (8, 4))",
            &format!("Cartesian(\"{SLOPE}*x\")"),
            &format!("Raster(path: \"mass.asc\", measured: {measured})"),
            "Coulomb(delta0: 30.0)",
            1,
            "",
        );
        let path = dir.path().join("s.ron");
        std::fs::write(&path, text).unwrap();
        LoadedScene::load(&path).unwrap().build().unwrap()
    }

    #[test]
    fn raster_thickness_vertical_or_normal() {
        let c = SLOPE.atan().cos();
        let normal = raster_scene("Normal");
        assert!(normal.state.h.iter().all(|&h| h == 0.2));
        // Vertical: converted along the normals; the raster ends at x = 4, so the last column
        // (whose normal leaves the raster) is left out of the check.
        let vertical = raster_scene("Vertical");
        for j in 0..4 {
            for i in 0..7 {
                let h = vertical.state.h[j * 8 + i];
                assert!(
                    (h - 0.2 * c).abs() < 1e-12,
                    "({i}, {j}): {h} vs {}",
                    0.2 * c
                );
            }
        }
    }
}

mod readings {
    //! The paper's open choices (`physics::readings`) on the general model: the two forms of
    //! J, and the errors of readings that do not apply.
    use super::*;

    /// J of every cell at t = 0 (the solver fills it with a Δt = 0 stage) for a uniform
    /// layer of thickness `h` normal to the bed `bed` on (−2, 2), 400 cells.
    fn jacobians(bed: &str, h: f64, jacobian: &str) -> (Solver, Vec<f64>) {
        let s = solver_from(&scene(
            "Line(x: (-2.0, 2.0), cells: 400)",
            &format!("Cartesian(\"{bed}\")"),
            &format!("Thickness(\"{h}\")"),
            "Coulomb(delta0: 60.0)",
            1,
            &format!("readings: (jacobian: {jacobian})"),
        ));
        let j = s.jacobian.clone();
        (s, j)
    }

    #[test]
    fn the_two_forms_of_j_differ_by_h_div_s_and_agree_on_a_plane() {
        // 1 − s·∇H − (1 − ∇·(sH)) = H ∂x s for a uniform H; s = B'/√(1 + B'²), so on
        // B = a x², ∂x s = 2a/(1 + 4a²x²)^{3/2}. The centred differences are exact to
        // O(Δx²) (Δx = 0.01: relative 1e-4 of the curvature's scale), so 1e-3 of the largest
        // value bounds the discretisation error with a factor ten to spare. With H uniform,
        // J_paper is exactly 1 (∇H = 0): this checks J_div's H ∂x s and that the paper's form
        // adds nothing there; the s·∇H term itself runs in `sweep_vs_reference` (Test 3 with
        // `jacobian: Paper`, kernel against kernel).
        let (a, h) = (0.3, 0.05);
        let (s, div) = jacobians(&format!("{a} * x * x"), h, "Divergence");
        let (_, paper) = jacobians(&format!("{a} * x * x"), h, "Paper");
        let peak = h * 2.0 * a;
        for i in 2..s.grid.nx - 2 {
            let x = s.grid.x(i);
            let want = h * 2.0 * a / (1.0 + 4.0 * a * a * x * x).powf(1.5);
            let got = paper[i] - div[i];
            assert!(
                (got - want).abs() <= 1e-3 * peak,
                "cell {i} (x = {x}): J_paper − J_div = {got}, H ∂x s = {want}"
            );
        }
        // On a plane ∇·s = 0: the two are the same J to round-off.
        let (_, div) = jacobians("0.7 * x", h, "Divergence");
        let (_, paper) = jacobians("0.7 * x", h, "Paper");
        for (i, (d, p)) in div.iter().zip(&paper).enumerate() {
            assert!((d - p).abs() < 1e-13, "cell {i}: {d} vs {p}");
        }
    }

    #[test]
    fn readings_that_do_not_apply_are_refused_with_the_line() {
        let general = scene(
            "Line(x: (-2.0, 2.0), cells: 40)",
            "Cartesian(\"0.3 * x * x\")",
            "Thickness(\"0.05\")",
            "Coulomb(delta0: 30.0)",
            1,
            "\n readings: (j_factor: WetSide)",
        );
        let e = LoadedScene::parse(&general, "g.ron")
            .unwrap_err()
            .to_string();
        assert!(e.contains("g.ron:4") && e.contains("WetSide"), "{e}");
        let mut l = LoadedScene::parse(
            &scene(
                "Line(x: (-2.0, 2.0), cells: 40)",
                "Cartesian(\"0.3 * x * x\")",
                "Thickness(\"0.05\")",
                "Coulomb(delta0: 30.0)",
                1,
                "",
            ),
            "g.ron",
        )
        .unwrap();
        let e = repose::scene::overrides::apply(&mut l.scene, "j_factor=wetside").unwrap_err();
        assert!(e.contains("--set j_factor") && e.contains("RPθ"), "{e}");
        let e = repose::scene::overrides::apply(&mut l.scene, "jacobian=exact").unwrap_err();
        assert!(
            e.contains("divergence, paper") && e.contains("'exact'"),
            "{e}"
        );
        repose::scene::overrides::apply(&mut l.scene, "jacobian=paper").unwrap();
        assert_eq!(
            l.physics().readings.jacobian,
            repose::physics::readings::Jacobian::Paper
        );
    }
}

/// Pouliquen–Forterre friction in motion on the general model (issue 22 item 2): a uniform
/// layer on a Cartesian plane B = x tan θ (the model's bed is the plane itself, c = cos θ),
/// open at both ends, reaches the closed-form steady speed u = β h √(g h) / h_stop(θ) away
/// from the ends (disturbances from them travel at most (|u| + √(g h)) t); one thinner than
/// h_stop stops; on a slope above δ2 the layer accelerates.
mod pouliquen_flow {
    use super::*;
    use common::{GLASS_BEADS, glass_beads, h_stop, steady_speed};

    const G: f64 = 9.81;

    fn layer(theta: f64, h: f64, u0: f64, two_d: bool, order: u8) -> Solver {
        layer_on(theta, h, u0, two_d, order, 400)
    }

    /// `layer` on `nx` cells along x.
    fn layer_on(theta: f64, h: f64, u0: f64, two_d: bool, order: u8, nx: usize) -> Solver {
        let domain = if two_d {
            format!("Plane(x: (0.0, 8.0), y: (0.0, 0.06), cells: ({nx}, 3))")
        } else {
            format!("Line(x: (0.0, 8.0), cells: {nx})")
        };
        solver_from(&format!(
            "Scene(name: \"pf\", model: Topography(curvature: true), domain: {domain},
              bed: Cartesian(\"x * tan(rad({theta}))\"),
              boundaries: (y_min: Periodic, y_max: Periodic),
              mass: Thickness(\"{h}\"), initial_velocity: ({}, 0.0),
              friction: {}, correction: J, cfl: 0.9, order: {order}, t_end: 10.0)",
            -u0,
            glass_beads()
        ))
    }

    /// The cells with 3.5 ≤ x ≤ 4.5 (2.5 m from either end).
    fn middle(s: &Solver) -> Vec<usize> {
        (0..s.grid.cells())
            .filter(|&k| {
                let x = s.grid.x(k % s.grid.nx);
                (3.5..=4.5).contains(&x)
            })
            .collect()
    }

    #[test]
    fn steady_uniform_flow_has_the_closed_form_froude_number() {
        // 25°, 5 mm on 2 cm cells: relaxation rate 2.9 /s, so by t = 6 s within e^-17 of
        // the start; the ends' disturbances reach 6 × 0.37 = 2.2 m in, short of the middle.
        // 24°, 3 mm on 8 cm cells: rate 8.8 /s against Δt ≈ 0.34 s, where friction taken
        // explicitly ends in a two-step cycle (`solver::rp`, "Friction"). The tolerance,
        // 1e-6, is the decay's tail, not a fit.
        for (theta, h, nx) in [(25.0, 5e-3, 400), (24.0, 3e-3, 100)] {
            let exact = steady_speed(h, theta, G);
            for two_d in [false, true] {
                for order in [1, 2] {
                    for start in [0.5, 2.0] {
                        let mut s = layer_on(theta, h, start * exact, two_d, order, nx);
                        s.advance_to(6.0).unwrap();
                        for k in middle(&s) {
                            let u = s.speed(k);
                            assert!(
                                (u - exact).abs() < 1e-6 * exact,
                                "θ = {theta}, 2D {two_d}, order {order}, from {start} u: \
                                 cell {k} at {u} m/s, closed form {exact} m/s"
                            );
                            assert!(
                                (s.state.h[k] - h).abs() < 1e-12,
                                "cell {k}: H {}",
                                s.state.h[k]
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn thin_layers_stop_and_layers_above_delta2_accelerate() {
        // h = h_stop(25°)/2 at 0.1 m/s stops by u0 / (g (μ_stop(h) cos θ − sin θ)).
        let (_, l, _, d1, d2, _) = GLASS_BEADS;
        let (t1, t2) = (d1.to_radians().tan(), d2.to_radians().tan());
        let th = 25f64.to_radians();
        let h = 0.5 * h_stop(25.0);
        let mu_stop = t1 + (t2 - t1) / (1.0 + h / l);
        let bound = 0.1 / (G * (mu_stop * th.cos() - th.sin()));
        let mut s = layer(25.0, h, 0.1, false, 1);
        s.advance_to(bound).unwrap();
        for k in middle(&s) {
            assert_eq!(s.speed(k), 0.0, "cell {k} still moving at t = {bound}");
        }
        s.advance_to(bound + 1.0).unwrap();
        for k in middle(&s) {
            assert_eq!(s.speed(k), 0.0, "cell {k} started again");
        }
        // 33° > δ2: over 1 s the speed gains between g (sin θ − tan δ2 cos θ) and
        // g (sin θ − tan δ1 cos θ) per second.
        let th = 33f64.to_radians();
        let mut s = layer(33.0, 5e-3, 0.2, false, 2);
        s.advance_to(1.0).unwrap();
        let (least, most) = (
            0.2 + G * (th.sin() - t2 * th.cos()),
            0.2 + G * (th.sin() - t1 * th.cos()),
        );
        for k in middle(&s) {
            let u = s.speed(k);
            assert!(
                u >= least && u <= most,
                "cell {k}: {u} m/s, bounds {least}..{most}"
            );
        }
    }
}

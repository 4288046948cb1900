//! The figures of `repose reproduce`, one or two per paper figure that shows a simulation,
//! drawn from the finished runs of each test, and `report.md` (the claims table and every
//! figure).

use std::path::{Path, PathBuf};

use super::claims::{self, Claim, Verdict};
use super::figures::{Chart, Map, Series, write_chart, write_map};
use super::folder::{Cells, RunFolder};
use super::measure::Plane;
use super::paper::{CORRECTIONS, tag};

/// The runs of a map figure (folder, legend), the time, the title and the part drawn.
type MapRuns<'a> = (
    Vec<(&'a str, &'a str)>,
    f64,
    &'a str,
    Option<((f64, f64), (f64, f64))>,
);

fn run(dir: &Path, name: &str) -> Result<RunFolder, String> {
    RunFolder::read(&dir.join(name))
}

fn cells_at(r: &RunFolder, t: f64) -> Result<Cells, String> {
    if (t - r.record.t_end).abs() < 1e-9 {
        r.final_cells()
    } else {
        r.snapshot(t)
    }
}

fn series(label: String, colour: usize, dashed: bool, points: Vec<(f64, f64)>) -> Series {
    Series {
        label,
        points,
        colour,
        dashed,
    }
}

/// (X, H) of row `j`.
fn profile(c: &Cells, j: usize) -> Vec<(f64, f64)> {
    let nx = c.nx();
    (j * nx..(j + 1) * nx).map(|k| (c.x[k], c.h[k])).collect()
}

fn chart(title: &str, x: &str, y: &str, s: Vec<Series>) -> Chart {
    Chart {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series: s,
        x_range: None,
        y_range: None,
    }
}

fn map_of(title: &str, label: &str, c: &Cells, values: Vec<f64>) -> Map {
    let (dx, dy) = c.cell_size();
    let (nx, ny) = (c.nx(), c.ny());
    Map {
        title: title.into(),
        x_label: "X (m)".into(),
        y_label: "Y (m)".into(),
        value_label: label.into(),
        nx,
        ny,
        extent: (
            (c.x[0] - dx / 2.0, c.x[nx - 1] + dx / 2.0),
            (c.y[0] - dy / 2.0, c.y[c.len() - 1] + dy / 2.0),
        ),
        values,
        blank_below: 1e-6,
        window: None,
    }
}

/// The figures of test `id` from its runs under `dir`, into `out/figures/`.
pub fn figures(id: &str, dir: &Path, out: &Path) -> Result<Vec<PathBuf>, String> {
    let fig = out.join("figures");
    std::fs::create_dir_all(&fig).map_err(|e| format!("{}: {e}", fig.display()))?;
    let mut files = Vec::new();
    match id {
        "test1" => {
            let init = run(dir, "initial")?.final_cells()?;
            let mut s = vec![series("initial".into(), 5, true, profile(&init, 0))];
            for (n, c) in ["J", "NC"].iter().enumerate() {
                let r = run(dir, &format!("d37-{c}"))?.final_cells()?;
                s.push(series(
                    format!("RP45-{c}, t = 0.5 s"),
                    n,
                    false,
                    profile(&r, 0),
                ));
            }
            let mut ch = chart(
                "Test 1, δ0 = 37°: the rear (cf. Fig. 8)",
                "X (m)",
                "H (m)",
                s,
            );
            ch.x_range = Some((59.6, 62.4));
            ch.y_range = Some((0.0, 5.2));
            files.extend(write_chart(&fig.join("test1-rear-d37"), &ch)?);
            let mut s = Vec::new();
            for (n, c) in CORRECTIONS.iter().enumerate() {
                let r = run(dir, &format!("d52-{}", tag(c)))?.final_cells()?;
                s.push(series(format!("RP45-{c}"), n, false, profile(&r, 0)));
            }
            let mut ch = chart(
                "Test 1, δ0 = 52°, t = 0.5 s: every correction (cf. Fig. 9)",
                "X (m)",
                "H (m)",
                s,
            );
            ch.x_range = Some((54.0, 62.0));
            files.extend(write_chart(&fig.join("test1-corrections-d52"), &ch)?);
        }
        "test2" => {
            let p = Plane {
                theta: 45.0,
                z0: 0.0,
            };
            let mut s = Vec::new();
            let reference = run(dir, "deposit-general-H0")?.final_cells()?;
            s.push(series(
                "general model without curvature (SHALTOP's reference): 1 + H".into(),
                5,
                false,
                reference
                    .x
                    .iter()
                    .zip(&reference.h)
                    .map(|(&x, &h)| (x, 1.0 + h))
                    .collect(),
            ));
            for (n, c) in ["J", "NC"].iter().enumerate() {
                let r = run(dir, &format!("deposit-{c}"))?.final_cells()?;
                let xs: Vec<f64> = (0..r.len())
                    .map(|k| p.cartesian(r.x[k], r.b[k]).0)
                    .collect();
                s.push(series(
                    format!("RP45-{c}: 1 + H"),
                    n,
                    false,
                    xs.iter().zip(&r.h).map(|(&x, &h)| (x, 1.0 + h)).collect(),
                ));
                // J where there is material (H > 1 mm), as in Fig. 12.
                let wet: Vec<(f64, f64)> = (0..r.len())
                    .filter(|&k| r.h[k] > 1e-3)
                    .map(|k| (xs[k], r.jacobian[k].abs()))
                    .collect();
                s.push(series(format!("RP45-{c}: |J| (H > 1 mm)"), n, true, wet));
            }
            let mut ch = chart(
                "Test 2, δ0 = 30°: deposits at t = 8 s, dashed |J| (cf. Figs. 12, 13)",
                "x, Cartesian (m)",
                "1 + H (m), J (–)",
                s,
            );
            ch.x_range = Some((-15.0, 2.0));
            ch.y_range = Some((0.9, 3.0));
            files.extend(write_chart(&fig.join("test2-deposit"), &ch)?);
            // Every correction's deposit (Fig. 14): starred solid, the others dashed.
            let mut s = Vec::new();
            for (n, c) in CORRECTIONS.iter().enumerate() {
                let r = run(dir, &format!("deposit-{}", tag(c)))?.final_cells()?;
                let pts = (0..r.len())
                    .map(|k| (p.cartesian(r.x[k], r.b[k]).0, r.h[k]))
                    .collect();
                let dashed = !(c.ends_with('*') || *c == "J_B" || *c == "J");
                s.push(series(format!("RP45-{c}"), n, dashed, pts));
            }
            let mut ch = chart(
                "Test 2, δ0 = 30°: deposits of every correction at t = 8 s (cf. Fig. 14)",
                "x, Cartesian (m)",
                "H (m)",
                s,
            );
            ch.x_range = Some((-15.0, 2.0));
            files.extend(write_chart(&fig.join("test2-deposits-all"), &ch)?);
        }
        "test3" => {
            let mut s = Vec::new();
            for (n, (name, label)) in [
                ("curv-J", "CURV-J"),
                ("curv-NC", "CURV-NC"),
                ("curv-J-H0", "CURV-J without curvature"),
                ("curv-Velocity", "CURV-Velocity"),
                ("curv-Slope", "CURV-Slope"),
                ("curv-Mixed", "CURV-Mixed"),
            ]
            .iter()
            .enumerate()
            {
                let r = run(dir, name)?;
                s.push(series(
                    format!("{label}: front"),
                    n,
                    false,
                    r.diagnostics.iter().map(|d| (d.t, d.x_min_wet)).collect(),
                ));
                s.push(series(
                    format!("{label}: rear"),
                    n,
                    true,
                    r.diagnostics.iter().map(|d| (d.t, d.x_max_wet)).collect(),
                ));
            }
            files.extend(write_chart(
                &fig.join("test3-front-rear"),
                &chart(
                    "Test 3, δ0 = 30°: fronts (solid) and rears (dashed) (cf. Fig. 19)",
                    "t (s)",
                    "X (m)",
                    s,
                ),
            )?);
            let mut s = Vec::new();
            for (n, (name, label)) in [
                ("curv-J", "CURV-J"),
                ("curv-NC", "CURV-NC"),
                ("curv-J-H0", "CURV-J without curvature"),
            ]
            .iter()
            .enumerate()
            {
                let r = run(dir, name)?.final_cells()?;
                s.push(series(
                    format!("{label}, t = 6 s"),
                    n,
                    false,
                    profile(&r, 0),
                ));
            }
            let mut ch = chart(
                "Test 3, δ0 = 30°: thickness at t = 6 s (cf. Fig. 17)",
                "X (m)",
                "H (m)",
                s,
            );
            ch.x_range = Some((5.0, 65.0));
            files.extend(write_chart(&fig.join("test3-thickness"), &ch)?);
        }
        "test4" => {
            let mut s = Vec::new();
            for (n, c) in ["NC", "J", "Mixed*"].iter().enumerate() {
                let r = run(dir, &tag(c))?;
                for (k, t) in [0.1, 0.2, 0.4].iter().enumerate() {
                    let cells = cells_at(&r, *t)?;
                    s.push(series(
                        format!("RP35-{c}, t = {t} s"),
                        n,
                        k == 1,
                        profile(&cells, 0),
                    ));
                }
            }
            let mut ch = chart(
                "Test 4: first stages, dashed t = 0.2 s (cf. Fig. 21; no experimental data)",
                "X (m)",
                "H (m)",
                s,
            );
            ch.x_range = Some((-0.6, 0.37));
            files.extend(write_chart(&fig.join("test4-first-stages"), &ch)?);
        }
        "test5" | "test6" | "test8" => {
            let (names, t, title, window): MapRuns = match id {
                "test5" => (
                    vec![("J", "RP45-J"), ("NC", "RP45-NC")],
                    0.5,
                    "Test 5, δ0 = 37°, t = 0.5 s (cf. Fig. 24)",
                    Some(((12.0, 23.0), (-3.5, 3.5))),
                ),
                "test6" => (
                    vec![("J", "RP20-J"), ("NC", "RP20-NC")],
                    0.05,
                    "Test 6, δ0 = 58°, t = 0.05 s (cf. Fig. 26)",
                    Some(((1.0, 4.0), (-1.6, 1.6))),
                ),
                _ => (
                    vec![
                        ("coulomb-J", "RP40-J, Coulomb 30°"),
                        ("pouliquen-J", "RP40-J, Pouliquen"),
                    ],
                    2.5,
                    "Test 8, t = 2.5 s (cf. Figs. 31, 33; no experimental data here)",
                    None,
                ),
            };
            for (name, label) in names {
                let r = run(dir, name)?;
                let c = cells_at(&r, t)?;
                let (values, what) = if id == "test6" {
                    (
                        (0..c.len())
                            .map(|k| c.h[k] * c.u[k].hypot(c.v[k]))
                            .collect(),
                        "|Q| = H|U| (m²/s)",
                    )
                } else {
                    (c.h.clone(), "H (m)")
                };
                let mut m = map_of(&format!("{title}: {label}"), what, &c, values);
                m.window = window;
                let stem = format!("{id}-{}", tag(name));
                files.extend(write_map(&fig.join(stem), &m)?);
            }
        }
        "test7" => {
            let mut s = Vec::new();
            for (n, c) in ["NC", "J", "Mixed"].iter().enumerate() {
                let r = run(dir, c)?;
                for (k, t) in [0.5, 1.0, 1.5].iter().enumerate() {
                    let cells = cells_at(&r, *t)?;
                    s.push(series(
                        format!("RP23-{c}, t = {t} s"),
                        n,
                        k % 2 == 1,
                        profile(&cells, cells.centre_row()),
                    ));
                }
            }
            let mut ch = chart(
                "Test 7: centre-line profiles, dashed t = 1 s (cf. Fig. 29; no experimental data)",
                "X (m)",
                "H (m)",
                s,
            );
            ch.x_range = Some((-0.92, 0.05));
            files.extend(write_chart(&fig.join("test7-profiles"), &ch)?);
        }
        "exact" => {
            let dam = super::exact::DamBreak::default();
            let c = run(dir, "dam-1040-o1")?.final_cells()?;
            let c2 = run(dir, "dam-520-o2")?.final_cells()?;
            let cos = dam.theta.to_radians().cos();
            let s = vec![
                series(
                    "exact (Mangeney et al. 2000)".into(),
                    5,
                    false,
                    c.x.iter().map(|&x| (-x / cos, dam.h(x))).collect(),
                ),
                series(
                    "RP35-NC, first order, 1040 cells".into(),
                    0,
                    false,
                    c.x.iter().zip(&c.h).map(|(&x, &h)| (-x / cos, h)).collect(),
                ),
                series(
                    "RP35-NC, second order, 520 cells".into(),
                    1,
                    true,
                    c2.x.iter()
                        .zip(&c2.h)
                        .map(|(&x, &h)| (-x / cos, h))
                        .collect(),
                ),
            ];
            files.extend(write_chart(
                &fig.join("exact-dam-break"),
                &chart(
                    "Dam break on 35°, δ = 20°, t = 1 s",
                    "s, downslope along the plane (m)",
                    "H (m)",
                    s,
                ),
            )?);
        }
        _ => {}
    }
    if id == "exact" {
        let sim = super::exact::Similarity::default();
        let c = run(dir, "similarity-900")?.final_cells()?;
        let cos = sim.theta.to_radians().cos();
        let s = vec![
            series(
                "exact (Savage–Hutter similarity solution)".into(),
                5,
                false,
                c.x.iter().map(|&x| (-x / cos, sim.h(x))).collect(),
            ),
            series(
                "RP35-NC, first order, 900 cells".into(),
                0,
                true,
                c.x.iter().zip(&c.h).map(|(&x, &h)| (-x / cos, h)).collect(),
            ),
        ];
        let mut ch = chart(
            "Parabolic cap on 35°, δ = 20°, t = 1 s",
            "s, downslope along the plane (m)",
            "H (m)",
            s,
        );
        ch.x_range = Some((-1.5, 4.5));
        files.extend(write_chart(&fig.join("exact-similarity"), &ch)?);
    }
    Ok(files)
}

/// `report.md`: what was run, the claims table, and the figures.
pub fn markdown(
    claims: &[Claim],
    figures: &[PathBuf],
    out: &Path,
    quick: bool,
    wall_s: f64,
    failed: &[(String, String)],
) -> String {
    let n = |v: Verdict| claims.iter().filter(|c| c.verdict == v).count();
    let mut s = format!(
        "# Reproducing section 5\n\n`repose reproduce{}`: {} claims, {} reproduced, {} **not reproduced**, {} without data; {:.0} s on this machine.\n\n",
        if quick { " --quick" } else { "" },
        claims.len(),
        n(Verdict::Reproduced),
        n(Verdict::NotReproduced),
        n(Verdict::NoData),
        wall_s
    );
    s.push_str(
        "The experimental data of Tests 4, 7 and 8 are not available here: those figures show the simulations alone.\n\n",
    );
    s.push_str(&claims::table(claims));
    if !failed.is_empty() {
        s.push_str("\n## Runs that failed\n\n");
        for (c, e) in failed {
            s.push_str(&format!("- `{c}`: {e}\n"));
        }
    }
    s.push_str("\n## Figures\n\n");
    for f in figures
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "png"))
    {
        let rel = f
            .strip_prefix(out)
            .map(|r| r.display().to_string())
            .unwrap_or_else(|_| f.display().to_string());
        let name = f.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        // The charts come as SVG too; the 3D views are PNG only.
        let svg = if f.with_extension("svg").is_file() {
            format!(" ([SVG]({}))", rel.replace(".png", ".svg"))
        } else {
            String::new()
        };
        s.push_str(&format!("### {name}\n\n![{name}]({rel}){svg}\n\n"));
    }
    s
}

//! `report.md` of `repose reproduce`: what was run, the claims table and every figure (each
//! test draws its own, `study::paper`).

use std::path::{Path, PathBuf};

use super::claims::{self, Claim, Verdict};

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

//! `repose reproduce --quick`: every claim listed in `tests/reproduce-passing.txt` (those
//! reproduced when the list was made) must still be reproduced. A claim that newly fails
//! fails this test with its row; a claim that newly passes is printed, to be added to the
//! list.

use repose::cli::reproduce::{ReproduceOptions, reproduce};
use repose::study::claims::{self, Verdict};

#[test]
fn every_claim_reproduced_today_is_still_reproduced() {
    let dir = tempfile::tempdir().unwrap();
    let rep = reproduce(&ReproduceOptions {
        quick: true,
        out: Some(dir.path().to_path_buf()),
        quiet: true,
        ..Default::default()
    })
    .unwrap();
    eprintln!(
        "{}\n{} claims in {:.1} s",
        claims::table(&rep.claims),
        rep.claims.len(),
        rep.wall_s
    );
    assert!(rep.failed.is_empty(), "runs failed: {:?}", rep.failed);
    let list = include_str!("reproduce-passing.txt");
    let expected: Vec<&str> = list
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect();
    let mut broken = Vec::new();
    for id in &expected {
        match rep.claims.iter().find(|c| c.id == *id) {
            None => broken.push(format!("{id}: no longer in the table")),
            Some(c) if c.verdict != Verdict::Reproduced => broken.push(c.row()),
            Some(_) => {}
        }
    }
    for c in &rep.claims {
        if c.verdict == Verdict::Reproduced && !expected.contains(&c.id.as_str()) {
            eprintln!(
                "newly reproduced (add it to tests/reproduce-passing.txt): {}",
                c.id
            );
        }
    }
    assert!(
        broken.is_empty(),
        "claims reproduced before and not now:\n{}",
        broken.join("\n")
    );
    // The report and its figures are there.
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("| T1.rear-37-J |") && md.contains("not available here"));
    for f in &rep.figures {
        assert!(
            std::fs::metadata(f).unwrap().len() > 1000,
            "{}",
            f.display()
        );
    }
    assert!(rep.figures.len() >= 20, "{} figures", rep.figures.len());
}

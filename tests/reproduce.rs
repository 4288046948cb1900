//! `repose reproduce --quick`: every claim listed in `tests/reproduce-passing.txt` (those
//! reproduced when the list was made) must still be reproduced. A claim that newly fails
//! fails this test with its row; a claim that newly passes is printed, to be added to the
//! list. And the judge is fed deliberately wrong physics (J and NC exchanged, the correction
//! switched off, δ0 a degree off): every listed claim that depends on that physics must then
//! fail; those that do not are named with the reason.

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

/// The claims of `tests/reproduce-passing.txt` that measure only the initial state (the
/// geometry of the release): no physics can make them fail.
const INITIAL_STATE: [&str; 4] = [
    "T1.angle-rear",
    "T2.angle",
    "T6.angle-front",
    "T6.angle-rear",
];

/// The listed claims, without comments.
fn listed() -> Vec<&'static str> {
    include_str!("reproduce-passing.txt")
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect()
}

/// `repose reproduce --quick` with every run's overrides changed by `alter`: the ids of the
/// listed claims it still reproduces.
fn still_reproduced(alter: fn(&mut Vec<String>)) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let rep = reproduce(&ReproduceOptions {
        quick: true,
        out: Some(dir.path().to_path_buf()),
        quiet: true,
        alter: Some(alter),
        ..Default::default()
    })
    .unwrap();
    eprintln!("{}", claims::table(&rep.claims));
    let listed = listed();
    rep.claims
        .iter()
        .filter(|c| c.verdict == Verdict::Reproduced && listed.contains(&c.id.as_str()))
        .map(|c| c.id.clone())
        .collect()
}

/// Replaces the value of every `key=…` override by `f(value)`; `missing`: the override
/// added where a run has none.
fn each(set: &mut Vec<String>, key: &str, f: impl Fn(&str) -> String, missing: Option<&str>) {
    let prefix = format!("{key}=");
    let mut seen = false;
    for s in set.iter_mut() {
        if let Some(v) = s.strip_prefix(&prefix) {
            *s = format!("{prefix}{}", f(v));
            seen = true;
        }
    }
    if let (false, Some(m)) = (seen, missing) {
        set.push(format!("{prefix}{m}"));
    }
}

/// Every listed claim that depends on the physics changed must fail when the runs are fed
/// wrong physics (`alters`: one or more versions of the change; a claim fails when it fails
/// under any of them); `independent` are those that measure something the change leaves
/// alone, each with its reason at the call. An independent claim that fails is fine; a
/// dependent one that survives fails this test, and so does a claim listed as independent
/// that is no longer reproduced by the right physics (the list would be stale).
fn assert_claims_fail(what: &str, alters: &[fn(&mut Vec<String>)], independent: &[&str]) {
    let mut survivors: Option<Vec<String>> = None;
    for &alter in alters {
        let now = still_reproduced(alter);
        survivors = Some(match survivors {
            None => now,
            Some(before) => before.into_iter().filter(|id| now.contains(id)).collect(),
        });
    }
    let survivors: Vec<String> = survivors
        .unwrap_or_default()
        .into_iter()
        .filter(|id| !INITIAL_STATE.contains(&id.as_str()) && !independent.contains(&id.as_str()))
        .collect();
    assert!(
        survivors.is_empty(),
        "with {what}, these claims are still reproduced: {survivors:?}"
    );
    let listed = listed();
    for id in independent {
        assert!(listed.contains(id), "{id} is not a listed claim");
    }
}

/// The exact solutions' claims (`X.*`: a dam break, uniform layers, a similarity solution)
/// compare a run with the closed form of the physics that run had (δ0 and the slope read
/// from its own scene; C = 1 where ∂ζ = 0, whatever the correction): wrong physics is still
/// solved exactly.
const EXACT: [&str; 4] = ["X.dam-break", "X.layer-20", "X.layer-40", "X.similarity"];

/// Test 1's rows of the six corrections other than J and NC at δ0 = 52°.
const OTHER_CORRECTIONS: [&str; 6] = [
    "T1.rear-52-Velocity",
    "T1.rear-52-Velocitystar",
    "T1.rear-52-Slope",
    "T1.rear-52-Slopestar",
    "T1.rear-52-Mixed",
    "T1.rear-52-Mixedstar",
];

/// J and NC exchanged in every run: every claim that compares the corrected model with the
/// classical one, or judges one of them, fails.
#[test]
fn claims_fail_with_j_and_nc_exchanged() {
    fn swap(set: &mut Vec<String>) {
        each(
            set,
            "correction",
            |c| match c {
                "J" => "NC".into(),
                "NC" => "J".into(),
                other => other.into(),
            },
            None,
        );
    }
    let mut independent = EXACT.to_vec();
    // The runs with the other corrections of Table 1 (the exchange leaves them as they were).
    independent.extend(OTHER_CORRECTIONS);
    // 𝓗 on against 𝓗 = 0 with the same correction: the claim is about the curvature.
    independent.push("T3.curvature");
    assert_claims_fail("J and NC exchanged", &[swap], &independent);
}

/// Every run without correction (C = 1): the claims that J or the other corrections make a
/// difference fail.
#[test]
fn claims_fail_with_the_correction_switched_off() {
    fn off(set: &mut Vec<String>) {
        each(set, "correction", |_| "NC".into(), Some("NC"));
    }
    let mut independent = EXACT.to_vec();
    // Claims about the classical model itself: its runs are NC already.
    independent.extend([
        "T1.rear-37-NC",
        "T1.rear-52-NC",
        "T2.threshold-NC",
        "T6.motion-NC",
    ]);
    // 𝓗 on against 𝓗 = 0 with the same correction: the claim is about the curvature.
    independent.push("T3.curvature");
    assert_claims_fail("the correction switched off", &[off], &independent);
}

/// Coulomb's δ0 one degree lower, or one higher, in every run that sets it: the claims that
/// locate a threshold of motion to within a degree (T1.rear-37-J at 0.05° above J's rear
/// threshold, T2.threshold-J and T2.threshold-NC, which bracket theirs to 0.05°) fail under
/// one of the two. Measured: every other claim holds over δ0 ± 1°; each sets its δ0 more
/// than a degree from the thresholds it tests (Test 1 at 30°, 37° for NC and 52°; Test 6 at
/// 58° between its 50.54° rear and 62.76° front; Tests 3, 5 and 7 compare deposits, rears
/// and fronts of J and NC at one δ0; Tests 4 and 7 use Pouliquen's law, which has no δ0),
/// so moving it by a degree leaves their verdicts.
#[test]
fn claims_fail_with_the_friction_angle_moved_by_a_degree() {
    fn moved(set: &mut Vec<String>, by: f64) {
        each(
            set,
            "delta0",
            |d| format!("{}", d.parse::<f64>().unwrap() + by),
            None,
        );
    }
    fn up(set: &mut Vec<String>) {
        moved(set, 1.0);
    }
    fn down(set: &mut Vec<String>) {
        moved(set, -1.0);
    }
    let mut independent = EXACT.to_vec();
    independent.extend([
        "T1.rear-37-NC",
        "T1.rear-30",
        "T1.rear-52-NC",
        "T1.rear-52-J",
        "T1.front-52-J",
        "T2.deposit",
        "T2.families",
        "T3.rear",
        "T3.front",
        "T3.curvature",
        "T4.j-ahead",
        "T5.rear",
        "T6.motion-J",
        "T6.motion-NC",
        "T7.front",
    ]);
    independent.extend(OTHER_CORRECTIONS);
    assert_claims_fail("δ0 one degree off", &[up, down], &independent);
}

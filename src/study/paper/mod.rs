//! The eight tests of the paper's section 5 and the exact solutions, one file each: the runs
//! a test needs (scene, overrides, end time; `quick` for coarser grids that give the same
//! verdicts), how each of its claims is judged from their outputs, and its figures. The runs
//! are done elsewhere (`repose reproduce` runs them as a sweep); these files only read their
//! folders.
//!
//! Each test names its runs by a type of its own (`test1::Run` …) that implements
//! [`RunName`]: the run list and the judge both go through it, so a judge cannot ask for a
//! folder that the list spells differently.
//!
//! Conventions as in `/scenes`: RPθ with θ > 0 has downslope −X (front = smallest X);
//! Test 7's domain is mirrored (rear at X = 0, downslope −X); Test 8's plane has θ = −40°
//! (downslope +X).

use std::path::{Path, PathBuf};

use super::claims::{Claim, Verdict};
use super::folder::{Cells, RunFolder};
use super::measure::Plane;
use crate::physics::correction::Correction;

mod draw;
mod exact;
mod said;
mod test1;
mod test2;
mod test3;
mod test4;
mod test5;
mod test6;
mod test7;
mod test8;

/// A run of a test, by the name of its folder under the test's folder.
pub trait RunName: Copy {
    fn folder(self) -> String;
}

/// The run of a test that has one run per correction, in a folder named after it (`J`,
/// `NC`, `Mixedstar`).
#[derive(Clone, Copy)]
struct ByCorrection(Correction);

impl RunName for ByCorrection {
    fn folder(self) -> String {
        tag(self.0)
    }
}

/// One run a test needs.
#[derive(Clone, Debug)]
pub struct Spec {
    /// Folder name under the test's folder.
    pub name: String,
    /// A scene file in `scenes/`, or `exact:NAME` for a generated scene (see [`Test::texts`]).
    pub scene: String,
    pub set: Vec<String>,
    pub until: f64,
}

impl Spec {
    fn new(run: impl RunName, scene: &str, set: &[&str], until: f64) -> Spec {
        Spec {
            name: run.folder(),
            scene: scene.into(),
            set: set.iter().map(|s| s.to_string()).collect(),
            until,
        }
    }
}

/// The judge of a test: its claims from the runs under a folder (`dir/<run name>`).
pub type Judge = fn(&Path) -> Vec<Claim>;
/// The figures of a test from its runs under the first folder, into the second.
pub type Draw = fn(&Path, &Path) -> Result<Vec<PathBuf>, String>;

/// A test: its runs, the texts of its generated scenes, its judge and its figures.
#[derive(Clone, Debug)]
pub struct Test {
    /// `test1` … `test8`, `exact`.
    pub id: &'static str,
    pub title: &'static str,
    pub specs: Vec<Spec>,
    /// (file name, scene text) of generated scenes.
    pub texts: Vec<(String, String)>,
    /// The runs rendered in 3D where the paper shows a 3D picture (folder names of `specs`).
    pub views: Vec<String>,
    pub judge: Judge,
    /// Draws into `out/figures/`.
    pub figures: Draw,
}

/// The tests, `quick` or at the paper's resolution.
pub fn tests(quick: bool) -> Vec<Test> {
    vec![
        test1::test(quick),
        test2::test(quick),
        test3::test(quick),
        test4::test(),
        test5::test(quick),
        test6::test(quick),
        test7::test(quick),
        test8::test(quick),
        exact::test(),
    ]
}

/// `quick_v` or `full`.
fn pick(quick: bool, quick_v: &'static str, full: &'static str) -> &'static str {
    if quick { quick_v } else { full }
}

/// Folder-safe name of a correction (`Mixed*` → `Mixedstar`).
fn tag(c: Correction) -> String {
    c.label().replace('*', "star")
}

/// `correction=LABEL`.
fn set_correction(c: Correction) -> String {
    format!("correction={}", c.label())
}

/// A test's finished run under `dir`.
fn read(dir: &Path, run: impl RunName) -> Result<RunFolder, String> {
    RunFolder::read(&dir.join(run.folder()))
}

/// A run's state at output time `t` (its final state at its end time).
fn cells_at(r: &RunFolder, t: f64) -> Result<Cells, String> {
    if (t - r.record.t_end).abs() < 1e-9 {
        r.final_cells()
    } else {
        r.snapshot(t)
    }
}

/// The plane of Tests 1, 2 and 5 (RP45).
fn plane45() -> Plane {
    Plane {
        theta: 45.0,
        z0: 0.0,
    }
}

/// "still moving at T s" or "at rest from T s".
fn stop(r: &RunFolder) -> String {
    if r.record.stop_time.is_nan() {
        format!("still moving at {} s", r.record.t_end)
    } else {
        format!("at rest from {:.2} s", r.record.stop_time)
    }
}

/// What the paper says: a claim's stable id, where the paper makes it (section and figure),
/// the paper's value and the claim itself: the head of a row of the claims table, which
/// [`Said::judged`] completes with what the runs measured. Each test states its own in a
/// table (`mod said`) above its judge.
#[derive(Clone, Copy, Debug)]
struct Said<'a> {
    id: &'a str,
    source: &'a str,
    paper: &'a str,
    claim: &'a str,
}

impl<'a> Said<'a> {
    const fn new(id: &'a str, source: &'a str, paper: &'a str, claim: &'a str) -> Self {
        Said {
            id,
            source,
            paper,
            claim,
        }
    }

    /// The claim with what `measure` gives (the measured value and the verdict), or "could
    /// not be measured" and the error where the runs failed or their outputs do not read.
    fn judged(self, measure: impl FnOnce() -> Result<(String, Verdict), String>) -> Claim {
        let Said {
            id,
            source,
            paper,
            claim,
        } = self;
        match measure() {
            Ok((measured, verdict)) => Claim::new(id, claim, source, paper, measured, verdict),
            Err(e) => Claim::failed(id, claim, source, paper, &e),
        }
    }

    /// The claim with nothing here to compare with, and why.
    fn no_data(self, why: &str) -> Claim {
        Claim::new(
            self.id,
            self.claim,
            self.source,
            self.paper,
            why.into(),
            Verdict::NoData,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::tests;

    #[test]
    fn every_3d_view_names_a_run_of_its_test() {
        for quick in [false, true] {
            for t in tests(quick) {
                for v in &t.views {
                    assert!(
                        t.specs.iter().any(|s| &s.name == v),
                        "{}/{v} is not a run of {} (quick: {quick})",
                        t.id,
                        t.id
                    );
                }
            }
        }
    }

    #[test]
    fn run_folders_are_unique_within_a_test() {
        for quick in [false, true] {
            for t in tests(quick) {
                let mut names: Vec<&str> = t.specs.iter().map(|s| s.name.as_str()).collect();
                names.sort();
                let n = names.len();
                names.dedup();
                assert_eq!(names.len(), n, "{}: two runs share a folder", t.id);
            }
        }
    }
}

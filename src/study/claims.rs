//! A claim of the paper checked against runs: what it says, where, the paper's value, the
//! measured value and the verdict; and the claims table as Markdown.

/// The verdict on a claim.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Reproduced,
    NotReproduced,
    /// Nothing to compare with here (experimental data not available).
    NoData,
}

impl Verdict {
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::NotReproduced => "NOT reproduced",
            Verdict::NoData => "no data",
        }
    }

    /// `Reproduced` when `ok`, else `NotReproduced`.
    pub fn of(ok: bool) -> Verdict {
        if ok {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        }
    }
}

/// One row of the claims table.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    /// A stable identifier, e.g. `T1.rear-37-J` (the regression test keys on it).
    pub id: String,
    pub claim: String,
    /// Where the paper makes it: section and figure.
    pub source: String,
    pub paper: String,
    pub measured: String,
    pub verdict: Verdict,
}

impl Claim {
    pub fn new(
        id: &str,
        claim: &str,
        source: &str,
        paper: &str,
        measured: String,
        verdict: Verdict,
    ) -> Claim {
        Claim {
            id: id.into(),
            claim: claim.into(),
            source: source.into(),
            paper: paper.into(),
            measured,
            verdict,
        }
    }

    /// A claim whose runs failed or whose outputs could not be read.
    pub fn failed(id: &str, claim: &str, source: &str, paper: &str, error: &str) -> Claim {
        Claim::new(
            id,
            claim,
            source,
            paper,
            format!("could not be measured: {error}"),
            Verdict::NotReproduced,
        )
    }

    /// The Markdown row (`|` and `*` escaped).
    pub fn row(&self) -> String {
        let esc = |s: &str| s.replace('|', "\\|").replace('*', "\\*");
        format!(
            "| {} | {} | {} | {} | {} | {} |",
            esc(&self.id),
            esc(&self.claim),
            esc(&self.source),
            esc(&self.paper),
            esc(&self.measured),
            if self.verdict == Verdict::NotReproduced {
                format!("**{}**", self.verdict.label())
            } else {
                self.verdict.label().to_string()
            }
        )
    }
}

/// The claims as a Markdown table.
pub fn table(claims: &[Claim]) -> String {
    let mut s = String::from(
        "| id | claim | where | paper | measured | verdict |\n|---|---|---|---|---|---|\n",
    );
    for c in claims {
        s.push_str(&c.row());
        s.push('\n');
    }
    s
}

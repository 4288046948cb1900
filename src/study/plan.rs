//! A sweep's plan: the `--vary KEY=V1,V2,…` and `--vary KEY=A:B:STEP` lists, their
//! Cartesian product and the name of each case's folder.

use crate::scene::overrides;

/// One varied key and its values, as `--set` would take them.
#[derive(Clone, Debug, PartialEq)]
pub struct Vary {
    pub key: String,
    pub values: Vec<String>,
}

/// Largest number of values a range may expand to.
pub const MAX_RANGE: usize = 100_000;

impl Vary {
    /// Parses `KEY=V1,V2,…` or `KEY=A:B:STEP` (A, A + STEP, … up to B inclusive, to a
    /// millionth of a step).
    pub fn parse(arg: &str) -> Result<Vary, String> {
        let bad = |what: String| format!("--vary '{arg}': {what}");
        let (key, list) = arg
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=V1,V2,… or KEY=A:B:STEP".into()))?;
        let key = key.trim();
        if !overrides::KEYS.contains(&key) {
            return Err(bad(format!(
                "unknown key '{key}'; known keys: {}",
                overrides::KEYS.join(", ")
            )));
        }
        let values: Vec<String> = if list.contains(':') && !list.contains(',') {
            let parts: Vec<&str> = list.split(':').collect();
            let nums: Option<Vec<f64>> = parts
                .iter()
                .map(|p| p.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
                .collect();
            let (a, b, step) = match (parts.len(), nums) {
                (3, Some(n)) => (n[0], n[1], n[2]),
                _ => return Err(bad("expected A:B:STEP with three numbers".into())),
            };
            if step <= 0.0 || b < a {
                return Err(bad(format!(
                    "expected A ≤ B and STEP > 0, found A = {a}, B = {b}, STEP = {step}"
                )));
            }
            let n = ((b - a) / step + 1e-6).floor();
            if n >= MAX_RANGE as f64 {
                return Err(bad(format!("more than {MAX_RANGE} values")));
            }
            (0..=n as usize)
                .map(|k| format_value(a + k as f64 * step))
                .collect()
        } else {
            list.split(',').map(|v| v.trim().to_string()).collect()
        };
        if values.iter().any(|v| v.is_empty()) {
            return Err(bad("an empty value".into()));
        }
        Ok(Vary {
            key: key.to_string(),
            values,
        })
    }
}

/// A number of a range as `--set` takes it: the shortest decimal within 1e-9 relative.
fn format_value(v: f64) -> String {
    for digits in 0..=12 {
        let s = format!("{v:.digits$}");
        let back: f64 = s.parse().unwrap_or(f64::NAN);
        if (back - v).abs() <= 1e-9 * v.abs().max(1e-12) {
            return s;
        }
    }
    format!("{v}")
}

/// One case of a sweep: its folder name and its overrides (the fixed ones first).
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub name: String,
    /// The varied `KEY=VALUE` of this case, in the order of the `--vary` flags.
    pub varied: Vec<(String, String)>,
    /// Every override, the fixed `--set` first, then the varied ones.
    pub set: Vec<String>,
}

/// The Cartesian product of `varies` (the last varies fastest), each case with `fixed`
/// before its own values. Two cases that would share a folder name are an error.
pub fn cases(fixed: &[String], varies: &[Vary]) -> Result<Vec<Case>, String> {
    for (n, v) in varies.iter().enumerate() {
        if varies[..n].iter().any(|w| w.key == v.key) {
            return Err(format!("--vary {}: the key is varied twice", v.key));
        }
    }
    let total: usize = varies.iter().map(|v| v.values.len()).product();
    let mut out = Vec::with_capacity(total);
    for mut k in 0..total {
        let mut varied = vec![(String::new(), String::new()); varies.len()];
        for (n, v) in varies.iter().enumerate().rev() {
            varied[n] = (v.key.clone(), v.values[k % v.values.len()].clone());
            k /= v.values.len();
        }
        let name = folder_name(&varied);
        let set = fixed
            .iter()
            .cloned()
            .chain(varied.iter().map(|(k, v)| format!("{k}={v}")))
            .collect();
        out.push(Case { name, varied, set });
    }
    let mut names: Vec<&str> = out.iter().map(|c| c.name.as_str()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!(
            "--vary: two cases would share the folder '{}' (a value given twice?)",
            w[0]
        ));
    }
    Ok(out)
}

/// The folder of a case: `key-value` joined by `_`, with `*` spelled `star` and any other
/// character outside `[A-Za-z0-9.+-]` as `~`; `base` when nothing varies.
pub fn folder_name(varied: &[(String, String)]) -> String {
    if varied.is_empty() {
        return "base".into();
    }
    let clean = |s: &str| {
        s.chars()
            .map(|c| match c {
                'a'..='z' | 'A'..='Z' | '0'..='9' | '.' | '+' | '-' => c.to_string(),
                '*' => "star".into(),
                _ => "~".into(),
            })
            .collect::<String>()
    };
    varied
        .iter()
        .map(|(k, v)| format!("{}-{}", clean(k), clean(v)))
        .collect::<Vec<_>>()
        .join("_")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_ranges_product_and_names() {
        let d = Vary::parse("delta0=30:31:0.25").unwrap();
        assert_eq!(d.values, ["30", "30.25", "30.5", "30.75", "31"]);
        let d = Vary::parse("delta0=0.1:0.3:0.1").unwrap();
        assert_eq!(d.values, ["0.1", "0.2", "0.3"]);
        let c = Vary::parse("correction=J,NC,Velocity*").unwrap();
        let cases = cases(&["order=2".into()], &[d, c]).unwrap();
        assert_eq!(cases.len(), 9);
        assert_eq!(cases[1].name, "delta0-0.1_correction-NC");
        assert_eq!(cases[2].name, "delta0-0.1_correction-Velocitystar");
        assert_eq!(cases[1].set, ["order=2", "delta0=0.1", "correction=NC"]);
        assert!(
            Vary::parse("nope=1")
                .unwrap_err()
                .contains("unknown key 'nope'")
        );
        assert!(Vary::parse("delta0=3:1:1").unwrap_err().contains("A ≤ B"));
        assert!(Vary::parse("delta0").unwrap_err().contains("KEY=V1"));
        let twice = Vary::parse("delta0=1,1").unwrap();
        assert!(super::cases(&[], &[twice]).unwrap_err().contains("share"));
        assert_eq!(super::cases(&[], &[]).unwrap()[0].name, "base");
    }
}

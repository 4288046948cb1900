//! Errors in a scene and where they stand in its file: [`SceneError`] (file, line, column,
//! what was expected), the search for a name of the RON outside strings and comments
//! ([`locate_name`]), the plain search for paths and formulas ([`locate`]), and the words
//! for the RON parser's own errors, which come with their spans.

use super::LoadedScene;

/// An error in a scene, located in its file: `file:line:column: message`, or `file: message`
/// where it has no place in the file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}{}: {message}", place(*.line, Some(*.column)))]
pub struct SceneError {
    pub file: String,
    /// 1-based; 0 when the error is not tied to a place in the file.
    pub line: usize,
    pub column: usize,
    pub message: String,
}

/// Where an error stands after its file's name, as compilers write it: `:line:column`,
/// `:line` (no column), or nothing where `line` is 0 (not tied to a place in the file).
pub(crate) fn place(line: usize, column: Option<usize>) -> String {
    match (line, column) {
        (0, _) => String::new(),
        (l, Some(c)) => format!(":{l}:{c}"),
        (l, None) => format!(":{l}"),
    }
}

impl LoadedScene {
    /// An error at the first place `needle` appears in the file: a name (a field such as
    /// `cells`, a variant such as `Paraboloid`) where it stands as a name of the RON, not in
    /// a string or a comment ([`locate_name`]: a lesson's prose that says "cells" is not the
    /// `cells` field); any other text (a path, a formula) where it first appears outside
    /// comments.
    pub fn error_at(&self, needle: &str, message: impl Into<String>) -> SceneError {
        let (line, column) = locate_name(&self.text, needle)
            .or_else(|| locate(&self.text, needle))
            .unwrap_or((0, 0));
        SceneError {
            file: self.file.clone(),
            line,
            column,
            message: message.into(),
        }
    }
}

/// 1-based (line, column) of the first occurrence of `needle` outside `//` comments.
pub fn locate(text: &str, needle: &str) -> Option<(usize, usize)> {
    for (n, line) in text.lines().enumerate() {
        let code = match line.find("//") {
            Some(c) if !line[..c].contains('"') => &line[..c],
            _ => line,
        };
        if let Some(c) = code.find(needle) {
            return Some((n + 1, line[..c].chars().count() + 1));
        }
    }
    None
}

/// 1-based (line, column) of the first place the name `name` (letters, digits, `_`) stands
/// as a name in RON text: a whole identifier outside string literals (`"…"` with escapes,
/// raw `r#"…"#`) and comments (`//…`, nested `/* … */`). None for a `name` that is not an
/// identifier, or that is not there.
pub fn locate_name(text: &str, name: &str) -> Option<(usize, usize)> {
    let is_ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    if name.is_empty() || !name.chars().all(is_ident) {
        return None;
    }
    let chars: Vec<char> = text.chars().collect();
    let (mut k, mut line, mut col) = (0, 1, 1);
    // Advances over one character, counting lines and columns.
    let step = |k: &mut usize, line: &mut usize, col: &mut usize| {
        if chars[*k] == '\n' {
            *line += 1;
            *col = 1;
        } else {
            *col += 1;
        }
        *k += 1;
    };
    while k < chars.len() {
        let c = chars[k];
        let next = chars.get(k + 1).copied();
        if c == '/' && next == Some('/') {
            while k < chars.len() && chars[k] != '\n' {
                step(&mut k, &mut line, &mut col);
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while k < chars.len() {
                if chars[k] == '/' && chars.get(k + 1) == Some(&'*') {
                    depth += 1;
                    step(&mut k, &mut line, &mut col);
                } else if chars[k] == '*' && chars.get(k + 1) == Some(&'/') {
                    depth -= 1;
                    step(&mut k, &mut line, &mut col);
                    if depth == 0 {
                        step(&mut k, &mut line, &mut col);
                        break;
                    }
                }
                step(&mut k, &mut line, &mut col);
            }
        } else if c == '"' || (c == 'r' && matches!(next, Some('"') | Some('#'))) {
            // A string: raw (r, hashes, quote … quote, hashes) or with escapes.
            let raw = c == 'r';
            let mut hashes = 0;
            if raw {
                step(&mut k, &mut line, &mut col);
                while k < chars.len() && chars[k] == '#' {
                    hashes += 1;
                    step(&mut k, &mut line, &mut col);
                }
                if chars.get(k) != Some(&'"') {
                    continue; // `r` or `r#` not opening a string: a name such as `r`
                }
            }
            step(&mut k, &mut line, &mut col);
            while k < chars.len() {
                if !raw && chars[k] == '\\' {
                    step(&mut k, &mut line, &mut col);
                } else if chars[k] == '"' && (0..hashes).all(|h| chars.get(k + 1 + h) == Some(&'#'))
                {
                    for _ in 0..=hashes {
                        step(&mut k, &mut line, &mut col);
                    }
                    break;
                }
                if k < chars.len() {
                    step(&mut k, &mut line, &mut col);
                }
            }
        } else if is_ident(c) {
            let (l0, c0, start) = (line, col, k);
            while k < chars.len() && is_ident(chars[k]) {
                step(&mut k, &mut line, &mut col);
            }
            if chars[start..k].iter().copied().eq(name.chars()) {
                return Some((l0, c0));
            }
        } else {
            step(&mut k, &mut line, &mut col);
        }
    }
    None
}

/// 1-based (line, column) of the `n`-th (0-based) occurrence of `needle` outside `//`
/// comments, from the line of the first `after` on.
pub(super) fn locate_nth(
    text: &str,
    after: &str,
    needle: &str,
    n: usize,
) -> Option<(usize, usize)> {
    let (first, _) = locate(text, after)?;
    let mut seen = 0;
    for (l, line) in text.lines().enumerate().skip(first - 1) {
        let code = match line.find("//") {
            Some(c) if !line[..c].contains('"') => &line[..c],
            _ => line,
        };
        for (c, _) in code.match_indices(needle) {
            if seen == n {
                return Some((l + 1, line[..c].chars().count() + 1));
            }
            seen += 1;
        }
    }
    None
}

pub(super) fn describe_ron(e: &ron::Error) -> String {
    let s = e.to_string();
    match e {
        ron::Error::NoSuchStructField { .. } | ron::Error::NoSuchEnumVariant { .. } => {
            format!("{s} (unknown names are errors)")
        }
        _ => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An error reads as a compiler's: `file:line:column: what` for a scene, `file:line: what`
    /// for a raster (no column), `file: what` where it has no place in the file.
    #[test]
    fn errors_name_the_file_then_the_line_and_column() {
        let scene = |line, column| SceneError {
            file: "scenes/a.ron".into(),
            line,
            column,
            message: "expected a number".into(),
        };
        assert_eq!(
            scene(12, 7).to_string(),
            "scenes/a.ron:12:7: expected a number"
        );
        assert_eq!(scene(0, 0).to_string(), "scenes/a.ron: expected a number");
        let raster = |line| crate::scene::raster::RasterError {
            file: "bed.asc".into(),
            line,
            message: "expected 4 values".into(),
        };
        assert_eq!(raster(5).to_string(), "bed.asc:5: expected 4 values");
        assert_eq!(raster(0).to_string(), "bed.asc: expected 4 values");
    }

    /// A name is found where it stands as a name of the RON: not in a lesson's prose, a
    /// raw string, a formula or a comment, nor as part of a longer name.
    #[test]
    fn names_are_located_outside_strings_and_comments() {
        let text = "Scene(\n  lesson: \"Choose the cells (on reset)\\\" cells\",\n  \
                    // cells in a comment\n  /* cells /* nested */ cells */ more_cells: 1,\n  \
                    note: r#\"raw \"cells\" text\"#,\n  domain: Line(x: (0, 1), cells: 2),\n)";
        assert_eq!(locate_name(text, "cells"), Some((6, 27)), "{text}");
        assert_eq!(locate_name(text, "Line"), Some((6, 11)));
        assert_eq!(locate_name(text, "more_cells"), Some((4, 34)));
        assert_eq!(locate_name(text, "x"), Some((6, 16)));
        assert_eq!(locate_name(text, "absent"), None);
        assert_eq!(locate_name(text, "../a.asc"), None, "not a name");
        // The plain search still finds text inside strings (paths, formulas).
        assert_eq!(locate(text, "(on reset)").map(|p| p.0), Some(2));
    }
}

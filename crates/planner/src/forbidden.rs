//! Forbidden objects: the paper's plain-text list and name matching.
//!
//! One object name per line, UTF-8 (a byte-order mark is skipped), `#`
//! starts a comment line, blank lines are ignored, `*` and `?` are globs.
//! A line that is not valid UTF-8 or holds control characters is an error
//! naming the line. Patterns that match no object of a scene are warnings
//! that list the closest names.

use std::path::{Path, PathBuf};

use octree_core::Scene;

/// A bad forbidden-objects file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{path}:{line}: {message}", path = path.display())]
pub struct ForbiddenError {
    /// The file.
    pub path: PathBuf,
    /// Line number, from 1.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// The patterns of a forbidden-objects file, in order, duplicates removed.
///
/// # Errors
/// A line that is not UTF-8 or that holds control characters.
pub fn parse_forbidden(bytes: &[u8], path: &Path) -> Result<Vec<String>, ForbiddenError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut out: Vec<String> = Vec::new();
    for (n, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let error = |message: String| ForbiddenError {
            path: path.to_path_buf(),
            line: n + 1,
            message,
        };
        let text = std::str::from_utf8(raw).map_err(|e| error(format!("not UTF-8 ({e})")))?;
        let name = text.trim();
        if name.is_empty() || name.starts_with('#') {
            continue;
        }
        if let Some(c) = name.chars().find(|c| c.is_control()) {
            return Err(error(format!("control character {c:?} in an object name")));
        }
        if !out.iter().any(|p| p == name) {
            out.push(name.to_owned());
        }
    }
    Ok(out)
}

/// Whether `name` matches `pattern`, where `*` matches any run of
/// characters and `?` any one character.
#[must_use]
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let s: Vec<char> = name.chars().collect();
    let (mut i, mut j) = (0, 0);
    // Position after the last `*` in the pattern, and where it started in
    // the name: backtrack there on a mismatch.
    let mut star: Option<(usize, usize)> = None;
    while j < s.len() {
        // A `*` is a glob even where the name holds a `*`.
        if i < p.len() && p[i] == '*' {
            star = Some((i + 1, j));
            i += 1;
        } else if i < p.len() && (p[i] == '?' || p[i] == s[j]) {
            i += 1;
            j += 1;
        } else if let Some((after, from)) = star {
            i = after;
            j = from + 1;
            star = Some((after, from + 1));
        } else {
            return false;
        }
    }
    p[i..].iter().all(|&c| c == '*')
}

/// Edit distance between two names (for suggestions).
fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// Forbidden patterns resolved against a scene.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ForbiddenSet {
    /// One flag per object of the scene.
    pub objects: Vec<bool>,
    /// One message per pattern that matched nothing, with the closest names.
    pub warnings: Vec<String>,
}

impl ForbiddenSet {
    /// Resolves `patterns` against `scene`'s object names.
    #[must_use]
    pub fn resolve(scene: &Scene, patterns: &[String]) -> Self {
        let names: Vec<&str> = scene.objects().iter().map(|o| o.name.as_str()).collect();
        let mut objects = vec![false; names.len()];
        let mut warnings = Vec::new();
        for pattern in patterns {
            let mut matched = false;
            for (flag, name) in objects.iter_mut().zip(&names) {
                if glob_match(pattern, name) {
                    *flag = true;
                    matched = true;
                }
            }
            if !matched {
                let mut close: Vec<(usize, &str)> = names
                    .iter()
                    .map(|n| (levenshtein(pattern, n), *n))
                    .collect();
                close.sort_unstable();
                let list: Vec<String> = close
                    .iter()
                    .take(3)
                    .map(|(_, n)| format!("{n:?}"))
                    .collect();
                warnings.push(format!(
                    "forbidden object {pattern:?} matches no object; closest: {}",
                    if list.is_empty() {
                        "none".to_owned()
                    } else {
                        list.join(", ")
                    }
                ));
            }
        }
        Self { objects, warnings }
    }

    /// Whether object `index` is forbidden.
    #[must_use]
    pub fn contains(&self, index: usize) -> bool {
        self.objects.get(index).copied().unwrap_or(false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs() {
        assert!(glob_match("river*", "river"));
        assert!(glob_match("river*", "river-north"));
        assert!(!glob_match("river*", "the river"));
        assert!(glob_match("*tree?", "oak-tree3"));
        assert!(!glob_match("*tree?", "oak-tree"));
        assert!(glob_match("a*b*c", "aXXbYYc"));
        assert!(!glob_match("a*b*c", "aXXbYY"));
        assert!(glob_match("*", ""));
        assert!(glob_match("mesh-Frauen*", "mesh-Frauenkirche-itu_marble"));
        assert!(glob_match("box#2", "box#2"));
        assert!(glob_match("tree-*", "tree-*?ab"));
        assert!(glob_match("é?", "éa"));
    }

    #[test]
    fn edit_distance() {
        assert_eq!(levenshtein("kitten", "sitting"), 3);
        assert_eq!(levenshtein("", "abc"), 3);
        assert_eq!(levenshtein("bridge", "bridge"), 0);
    }
}

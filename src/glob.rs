//! Path globs for `shadelab.toml` (`ignore`, `[stages]`): `*` and `?`
//! within one folder, `**` as a whole segment for any number of folders,
//! `[abc]`, `[a-z]` and `[!a-z]` for one character.
//!
//! Our own, not a crate's: the validator is a dependency other projects
//! build cold, and a regex engine for a handful of globs was a fifth of its
//! build (docs/BENCHMARKS.md).

use std::path::{Component, Path};

/// A compiled glob, matched against relative paths.
#[derive(Debug, Clone)]
pub struct Glob {
    segments: Vec<Segment>,
}

#[derive(Debug, Clone)]
enum Segment {
    /// `**`: any number of folders, none included.
    AnyDepth,
    Name(Vec<Piece>),
}

#[derive(Debug, Clone)]
enum Piece {
    Char(char),
    /// `?`
    One,
    /// `*`
    Any,
    /// `[…]`: ranges (a single character is a range of one), negated or not.
    Class {
        negated: bool,
        ranges: Vec<(char, char)>,
    },
}

/// Why a pattern is no glob.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GlobError {
    #[error("unclosed character class `[`")]
    UnclosedClass,
    #[error("empty character class `[]`")]
    EmptyClass,
    #[error("`**` must be a whole folder name (`a/**/b`), not part of one")]
    PartialAnyDepth,
}

impl Glob {
    /// Parses `pattern`, whose segments are separated by `/`.
    pub fn new(pattern: &str) -> Result<Glob, GlobError> {
        let segments = pattern
            .split('/')
            .filter(|s| !s.is_empty())
            .map(|s| match s {
                "**" => Ok(Segment::AnyDepth),
                s if s.contains("**") => Err(GlobError::PartialAnyDepth),
                s => pieces(s).map(Segment::Name),
            })
            .collect::<Result<_, _>>()?;
        Ok(Glob { segments })
    }

    /// Whether `path` (relative, its folders in order) matches.
    pub fn is_match(&self, path: &Path) -> bool {
        let names: Vec<Vec<char>> = path
            .components()
            .filter_map(|c| match c {
                Component::Normal(n) => Some(n.to_string_lossy().chars().collect()),
                _ => None,
            })
            .collect();
        // `at[i][j]`: segments from `i` match names from `j` (filled from the end).
        let (p, n) = (self.segments.len(), names.len());
        let mut at = vec![vec![false; n + 1]; p + 1];
        at[p][n] = true;
        for i in (0..p).rev() {
            for j in (0..=n).rev() {
                at[i][j] = match &self.segments[i] {
                    Segment::AnyDepth => at[i + 1][j] || (j < n && at[i][j + 1]),
                    Segment::Name(pieces) => {
                        j < n && name_matches(pieces, &names[j]) && at[i + 1][j + 1]
                    }
                };
            }
        }
        at[0][0]
    }
}

fn pieces(segment: &str) -> Result<Vec<Piece>, GlobError> {
    let mut out = Vec::new();
    let mut chars = segment.chars().peekable();
    while let Some(c) = chars.next() {
        out.push(match c {
            '*' => Piece::Any,
            '?' => Piece::One,
            '[' => {
                let negated = chars.next_if(|&c| c == '!' || c == '^').is_some();
                let mut ranges = Vec::new();
                loop {
                    match chars.next() {
                        None => return Err(GlobError::UnclosedClass),
                        // `]` first is a member, as in shells.
                        Some(']') if !ranges.is_empty() => break,
                        Some(']') if chars.peek().is_none() => return Err(GlobError::EmptyClass),
                        Some(lo) => {
                            let hi = if chars.next_if_eq(&'-').is_some() {
                                match chars.next_if(|&c| c != ']') {
                                    Some(hi) => hi,
                                    None => {
                                        // `[a-]`: a `-` of its own.
                                        ranges.push(('-', '-'));
                                        lo
                                    }
                                }
                            } else {
                                lo
                            };
                            ranges.push((lo, hi));
                        }
                    }
                }
                Piece::Class { negated, ranges }
            }
            c => Piece::Char(c),
        });
    }
    Ok(out)
}

/// Wildcard matching of one name, `*` backtracking to the last star only
/// (linear in practice, never exponential).
fn name_matches(pieces: &[Piece], name: &[char]) -> bool {
    let (mut p, mut n) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while n < name.len() {
        let one = match pieces.get(p) {
            Some(Piece::Char(c)) => *c == name[n],
            Some(Piece::One) => true,
            Some(Piece::Class { negated, ranges }) => {
                ranges
                    .iter()
                    .any(|&(lo, hi)| lo <= name[n] && name[n] <= hi)
                    != *negated
            }
            Some(Piece::Any) => {
                star = Some((p, n));
                p += 1;
                continue;
            }
            None => false,
        };
        if one {
            p += 1;
            n += 1;
        } else if let Some((sp, sn)) = star {
            p = sp + 1;
            n = sn + 1;
            star = Some((sp, sn + 1));
        } else {
            return false;
        }
    }
    pieces[p..].iter().all(|piece| matches!(piece, Piece::Any))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(pattern: &str, path: &str) -> bool {
        Glob::new(pattern).unwrap().is_match(Path::new(path))
    }

    #[test]
    fn stars_stay_in_a_folder_and_double_stars_span_them() {
        assert!(m("*.glsl", "a.glsl"));
        assert!(!m("*.glsl", "post/a.glsl"));
        assert!(m("**/*.glsl", "a.glsl"));
        assert!(m("**/*.glsl", "post/deep/a.glsl"));
        assert!(m("shaders/post/*.glsl", "shaders/post/bloom.glsl"));
        assert!(!m("shaders/post/*.glsl", "shaders/post/x/bloom.glsl"));
        assert!(m("engine/**", "engine/a/b.frag"));
        assert!(m("a/**/b.vert", "a/b.vert"));
        assert!(m("a/**/b.vert", "a/x/y/b.vert"));
        assert!(!m("a/**/b.vert", "b/x/b.vert"));
        assert!(m("*.inc.glsl", "light.inc.glsl"));
        assert!(!m("*.inc.glsl", "light.glsl"));
        assert!(m("a*b*c", "aXXbYYc"));
        assert!(!m("a*b*c", "aXXbYY"));
        assert!(m("*", "x"));
        assert!(!m("?", "xy"));
        assert!(m("v?.frag", "v2.frag"));
    }

    #[test]
    fn classes_ranges_and_negation() {
        assert!(m("v[0-9].frag", "v7.frag"));
        assert!(!m("v[0-9].frag", "vx.frag"));
        assert!(m("v[!0-9].frag", "vx.frag"));
        assert!(m("[]a].glsl", "].glsl"));
        assert!(m("[a-].glsl", "-.glsl"));
        assert_eq!(Glob::new("a[").err(), Some(GlobError::UnclosedClass));
        assert_eq!(Glob::new("a**b").err(), Some(GlobError::PartialAnyDepth));
    }

    #[test]
    fn many_stars_stay_fast() {
        // Backtracking to the last star only: no blow-up.
        let pattern = "*a*a*a*a*a*a*a*a*a*a*b";
        let name = "a".repeat(200);
        assert!(!m(pattern, &name));
        let deep = "**/".repeat(50) + "x";
        let path = "d/".repeat(200) + "y";
        assert!(!m(&deep, &path));
    }
}

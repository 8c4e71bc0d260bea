//! Loading shader files and expanding `#include "relative/path"`.
//!
//! Neither naga nor the GL driver understands `#include`, so both are given the
//! expanded text, and every diagnostic they produce comes back through the
//! [`SourceMap`] to the file and line the user actually wrote.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::diag::{Diagnostic, Location, Origin};

/// Index of a file in [`Expanded::files`].
pub type FileId = usize;

/// One file as read from disk (or from memory in tests and the reload worker).
#[derive(Debug, Clone)]
pub struct SourceFile {
    pub path: PathBuf,
    pub text: String,
}

/// Where an expanded line came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LineOrigin {
    pub file: FileId,
    /// 1-based line in that file.
    pub line: u32,
}

/// Maps every line of the expanded text back to its file and line.
#[derive(Debug, Clone, Default)]
pub struct SourceMap {
    /// `lines[i]` is the origin of expanded line `i + 1`.
    lines: Vec<LineOrigin>,
}

impl SourceMap {
    /// The origin of a 1-based expanded line; lines past the end map to the last one.
    pub fn origin(&self, expanded_line: u32) -> Option<LineOrigin> {
        if self.lines.is_empty() {
            return None;
        }
        let index = (expanded_line.max(1) as usize - 1).min(self.lines.len() - 1);
        Some(self.lines[index])
    }

    pub fn line_count(&self) -> usize {
        self.lines.len()
    }
}

/// A shader after include expansion.
#[derive(Debug, Clone)]
pub struct Expanded {
    /// The root file first, then every included file in first-use order.
    pub files: Vec<SourceFile>,
    pub text: String,
    pub map: SourceMap,
}

impl Expanded {
    /// A user location for a 1-based expanded line and 1-based column.
    pub fn locate(&self, expanded_line: u32, column: u32) -> Option<Location> {
        let origin = self.map.origin(expanded_line)?;
        Some(Location {
            file: self.files[origin.file].path.clone(),
            line: origin.line,
            column,
        })
    }

    /// The text of a user's line, for excerpts.
    pub fn user_line(&self, file: &Path, line: u32) -> Option<&str> {
        let f = self.files.iter().find(|f| f.path == file)?;
        f.text.lines().nth(line.checked_sub(1)? as usize)
    }

    /// Every file this shader depends on (the root and its includes).
    pub fn paths(&self) -> impl Iterator<Item = &Path> {
        self.files.iter().map(|f| f.path.as_path())
    }
}

/// Where sources come from. The file system in the CLI; memory in tests.
pub trait SourceLoader {
    fn load(&mut self, path: &Path) -> std::io::Result<String>;
}

/// Reads files from disk.
pub struct FsLoader;

impl SourceLoader for FsLoader {
    fn load(&mut self, path: &Path) -> std::io::Result<String> {
        std::fs::read_to_string(path)
    }
}

/// Files held in memory, keyed by path.
#[derive(Default)]
pub struct MemoryLoader {
    pub files: HashMap<PathBuf, String>,
}

impl MemoryLoader {
    pub fn with(mut self, path: impl Into<PathBuf>, text: impl Into<String>) -> Self {
        self.files.insert(path.into(), text.into());
        self
    }
}

impl SourceLoader for MemoryLoader {
    fn load(&mut self, path: &Path) -> std::io::Result<String> {
        self.files
            .get(path)
            .cloned()
            .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"))
    }
}

/// Why a shader could not be expanded. The diagnostic points at the including line.
#[derive(Debug, Clone)]
pub struct IncludeError {
    pub diagnostic: Diagnostic,
}

/// Reads `root` and expands its includes, depth first.
///
/// An `#include` line is replaced by the included file's lines. A file that
/// says `#pragma once` is included only the first time.
pub fn expand(root: &Path, loader: &mut dyn SourceLoader) -> Result<Expanded, IncludeError> {
    let text = loader.load(root).map_err(|e| IncludeError {
        diagnostic: Diagnostic::error(
            Origin::Include,
            format!("cannot read {}: {e}", root.display()),
        ),
    })?;
    expand_text(root, text, loader)
}

/// Like [`expand`], for a root whose text is already in hand.
pub fn expand_text(
    root: &Path,
    text: String,
    loader: &mut dyn SourceLoader,
) -> Result<Expanded, IncludeError> {
    let mut state = Expander {
        loader,
        files: vec![SourceFile {
            path: root.to_path_buf(),
            text,
        }],
        once_done: Vec::new(),
        out: String::new(),
        lines: Vec::new(),
        stack: Vec::new(),
    };
    state.expand_file(0)?;
    Ok(Expanded {
        files: state.files,
        text: state.out,
        map: SourceMap { lines: state.lines },
    })
}

struct Expander<'a> {
    loader: &'a mut dyn SourceLoader,
    files: Vec<SourceFile>,
    once_done: Vec<PathBuf>,
    out: String,
    lines: Vec<LineOrigin>,
    stack: Vec<FileId>,
}

impl Expander<'_> {
    fn expand_file(&mut self, id: FileId) -> Result<(), IncludeError> {
        self.stack.push(id);
        let text = self.files[id].text.clone();
        let dir = self.files[id]
            .path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        for (index, line) in text.lines().enumerate() {
            let line_no = index as u32 + 1;
            let here = LineOrigin {
                file: id,
                line: line_no,
            };
            let location = |column: u32| Location {
                file: self.files[id].path.clone(),
                line: line_no,
                column,
            };
            if is_pragma_once(line) {
                // Keep the line (as a blank) so the map stays one line per line.
                self.push_line("", here);
                continue;
            }
            let Some(target) = parse_include(line) else {
                self.push_line(line, here);
                continue;
            };
            let column = line.find('#').map_or(1, |c| c as u32 + 1);
            let target = match target {
                Ok(t) => t,
                Err(message) => {
                    return Err(IncludeError {
                        diagnostic: Diagnostic::error(Origin::Include, message)
                            .at(location(column))
                            .with_length(line.trim_end().len() as u32 + 1 - column),
                    });
                }
            };
            let path = normalize(&dir.join(target));
            if let Some(pos) = self.stack.iter().position(|&f| self.files[f].path == path) {
                let chain: Vec<String> = self.stack[pos..]
                    .iter()
                    .map(|&f| self.files[f].path.display().to_string())
                    .chain([path.display().to_string()])
                    .collect();
                return Err(IncludeError {
                    diagnostic: Diagnostic::error(
                        Origin::Include,
                        format!("include cycle: {}", chain.join(" -> ")),
                    )
                    .at(location(column)),
                });
            }
            if self.once_done.contains(&path) {
                self.push_line("", here);
                continue;
            }
            let included = match self.loader.load(&path) {
                Ok(t) => t,
                Err(e) => {
                    return Err(IncludeError {
                        diagnostic: Diagnostic::error(
                            Origin::Include,
                            format!("cannot include \"{target}\" ({}): {e}", path.display()),
                        )
                        .at(location(column)),
                    });
                }
            };
            if included.lines().any(is_pragma_once) {
                self.once_done.push(path.clone());
            }
            let child = match self.files.iter().position(|f| f.path == path) {
                Some(existing) => existing,
                None => {
                    self.files.push(SourceFile {
                        path,
                        text: included,
                    });
                    self.files.len() - 1
                }
            };
            let before = self.lines.len();
            self.expand_file(child)?;
            if self.lines.len() == before {
                // An empty include still occupies the directive's line.
                self.push_line("", here);
            }
        }
        self.stack.pop();
        Ok(())
    }

    fn push_line(&mut self, line: &str, origin: LineOrigin) {
        self.out.push_str(line);
        self.out.push('\n');
        self.lines.push(origin);
    }
}

fn directive(line: &str) -> Option<(&str, &str)> {
    let rest = line.trim_start().strip_prefix('#')?.trim_start();
    let end = rest
        .find(|c: char| !c.is_ascii_alphanumeric() && c != '_')
        .unwrap_or(rest.len());
    Some((&rest[..end], rest[end..].trim()))
}

fn is_pragma_once(line: &str) -> bool {
    matches!(directive(line), Some(("pragma", arg)) if arg == "once")
}

/// `Some(Ok(path))` for a well-formed include, `Some(Err(message))` for a broken one.
fn parse_include(line: &str) -> Option<Result<&str, String>> {
    let (name, arg) = directive(line)?;
    if name != "include" {
        return None;
    }
    // Drop a trailing line comment.
    let arg = arg.split("//").next().unwrap_or("").trim();
    let quoted = arg
        .strip_prefix('"')
        .and_then(|a| a.strip_suffix('"'))
        .or_else(|| arg.strip_prefix('<').and_then(|a| a.strip_suffix('>')));
    Some(match quoted {
        Some(p) if !p.is_empty() => Ok(p),
        _ => Err(format!(
            "malformed #include: expected #include \"relative/path\", found `{}`",
            line.trim()
        )),
    })
}

/// Folds `.` and `..` without touching the file system, so that two spellings
/// of the same include compare equal (cycles, `#pragma once`).
fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for part in path.components() {
        match part {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_includes_map_lines_back() {
        let mut loader = MemoryLoader::default()
            .with(
                "s/a.frag",
                "#version 330\n#include \"inc/b.glsl\"\nvoid main(){}\n",
            )
            .with(
                "s/inc/b.glsl",
                "float b1;\n#include \"c.glsl\"\nfloat b3;\n",
            )
            .with("s/inc/c.glsl", "float c1;\n");
        let e = expand(Path::new("s/a.frag"), &mut loader).unwrap();
        assert_eq!(
            e.text,
            "#version 330\nfloat b1;\nfloat c1;\nfloat b3;\nvoid main(){}\n"
        );
        let at = |l| {
            let o = e.map.origin(l).unwrap();
            (e.files[o.file].path.to_str().unwrap().to_string(), o.line)
        };
        assert_eq!(at(1), ("s/a.frag".into(), 1));
        assert_eq!(at(2), ("s/inc/b.glsl".into(), 1));
        assert_eq!(at(3), ("s/inc/c.glsl".into(), 1));
        assert_eq!(at(4), ("s/inc/b.glsl".into(), 3));
        assert_eq!(at(5), ("s/a.frag".into(), 3));
    }

    #[test]
    fn cycle_is_reported_at_the_including_line() {
        let mut loader = MemoryLoader::default()
            .with("a.frag", "#version 330\n#include \"b.glsl\"\n")
            .with("b.glsl", "\n\n  #include \"a.frag\"\n");
        let err = expand(Path::new("a.frag"), &mut loader).unwrap_err();
        let loc = err.diagnostic.location.unwrap();
        assert_eq!(loc.file, Path::new("b.glsl"));
        assert_eq!(loc.line, 3);
        assert_eq!(loc.column, 3);
        assert!(err.diagnostic.message.contains("include cycle"));
    }

    #[test]
    fn missing_include_names_the_file() {
        let mut loader =
            MemoryLoader::default().with("a.frag", "#version 330\n#include \"nope.glsl\"\n");
        let err = expand(Path::new("a.frag"), &mut loader).unwrap_err();
        assert_eq!(err.diagnostic.line(), Some(2));
        assert!(err.diagnostic.message.contains("nope.glsl"));
    }

    #[test]
    fn pragma_once_includes_a_file_once() {
        let mut loader = MemoryLoader::default()
            .with(
                "a.frag",
                "#include \"x.glsl\"\n#include \"./x.glsl\"\nmain\n",
            )
            .with("x.glsl", "#pragma once\nfloat x;\n");
        let e = expand(Path::new("a.frag"), &mut loader).unwrap();
        assert_eq!(e.text, "\nfloat x;\n\nmain\n");
        assert_eq!(e.map.line_count(), 4);
    }

    #[test]
    fn malformed_include_is_an_error() {
        let mut loader = MemoryLoader::default().with("a.frag", "#include nope\n");
        let err = expand(Path::new("a.frag"), &mut loader).unwrap_err();
        assert!(err.diagnostic.message.contains("malformed #include"));
    }
}

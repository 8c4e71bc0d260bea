//! Failures outside the shaders, as rows of the problems panel: a preset
//! that does not load (at its key and line), a model or texture, a save, a
//! screenshot, the split view, the watcher, the editor. A row stays until
//! the same kind (and subject) next succeeds or fails again.

use std::fmt::Display;
use std::path::{Path, PathBuf};

use crate::diag::{Diagnostic, Location, Origin};
use crate::preset::PresetError;
use crate::scene::loader::LoadError;
use crate::ui::ProblemKind;

/// One failure, ready for the panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub kind: ProblemKind,
    /// Which one of its kind (`material 2 ao`); rows of one kind and
    /// subject replace each other. Empty when the kind has one row.
    pub subject: String,
    pub diagnostic: Diagnostic,
    /// The file to open when the diagnostic has no position in it.
    pub file: Option<PathBuf>,
}

impl Problem {
    /// A failure with no place in a file.
    pub fn new(kind: ProblemKind, message: impl Display) -> Problem {
        Problem {
            kind,
            subject: String::new(),
            diagnostic: Diagnostic::error(Origin::Workbench, one_line(message)),
            file: None,
        }
    }

    /// A preset error at its file, line and column, the key path leading
    /// the message (`camera.distance: expected a number`).
    pub fn preset(e: &PresetError) -> Problem {
        let message = if e.key.is_empty() {
            e.message.clone()
        } else {
            format!("{}: {}", e.key, e.message)
        };
        let mut p = Problem::new(ProblemKind::Preset, message);
        if e.line > 0 {
            p.diagnostic = p.diagnostic.at(Location {
                file: e.file.clone(),
                line: e.line as u32,
                column: e.column.max(1) as u32,
            });
        } else {
            p.file = Some(e.file.clone());
        }
        p
    }

    /// A model or image that did not load: at its line when the parser
    /// gave one, else about the file.
    pub fn load(kind: ProblemKind, e: &LoadError) -> Problem {
        let line = match e {
            LoadError::Obj { line, .. } | LoadError::Mtl { line, .. } => *line,
            LoadError::Number { line, .. } => Some(*line),
            _ => None,
        };
        let mut p = Problem::new(kind, e);
        match line {
            Some(line) => {
                p.diagnostic = p.diagnostic.at(Location {
                    file: e.path().to_path_buf(),
                    line: line as u32,
                    column: 1,
                });
            }
            None => p.file = Some(e.path().to_path_buf()),
        }
        p
    }

    pub fn about(mut self, subject: impl Into<String>) -> Problem {
        self.subject = subject.into();
        self
    }

    pub fn in_file(mut self, file: &Path) -> Problem {
        self.file = Some(file.to_path_buf());
        self
    }
}

/// Multi-line errors (a build's list of diagnostics) joined into one line.
fn one_line(message: impl Display) -> String {
    message.to_string().lines().collect::<Vec<_>>().join("; ")
}

/// The workbench's current failures, oldest first.
#[derive(Debug, Clone, Default)]
pub struct Problems {
    rows: Vec<Problem>,
}

impl Problems {
    /// Shows `problem` (and logs it) in place of the row of its kind and subject.
    pub fn report(&mut self, problem: Problem) {
        log::error!("{}: {}", problem.kind.label(), problem.diagnostic);
        self.solved(problem.kind, &problem.subject);
        self.rows.push(problem);
    }

    /// The row of this kind and subject is over.
    pub fn solved(&mut self, kind: ProblemKind, subject: &str) {
        self.rows
            .retain(|p| !(p.kind == kind && p.subject == subject));
    }

    /// Every row of this kind is over.
    pub fn solved_all(&mut self, kind: ProblemKind) {
        self.rows.retain(|p| p.kind != kind);
    }

    pub fn iter(&self) -> impl Iterator<Item = &Problem> {
        self.rows.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_replace_their_kind_and_subject_and_clear_on_success() {
        let mut problems = Problems::default();
        problems.report(Problem::new(ProblemKind::Screenshot, "disk full"));
        problems.report(Problem::new(ProblemKind::Texture, "a").about("material 0 ao"));
        problems.report(Problem::new(ProblemKind::Texture, "b").about("material 1 ao"));
        problems.report(Problem::new(ProblemKind::Screenshot, "read-only\nfolder"));
        let rows: Vec<(&str, &str)> = problems
            .iter()
            .map(|p| (p.kind.label(), p.diagnostic.message.as_str()))
            .collect();
        assert_eq!(
            rows,
            [
                ("texture", "a"),
                ("texture", "b"),
                ("screenshot", "read-only; folder")
            ]
        );
        problems.solved(ProblemKind::Texture, "material 0 ao");
        assert_eq!(problems.iter().count(), 2);
        problems.solved_all(ProblemKind::Texture);
        problems.solved(ProblemKind::Screenshot, "");
        assert_eq!(problems.iter().count(), 0);
    }

    #[test]
    fn preset_errors_keep_key_and_line() {
        let text = "name = \"x\"\n[camera]\ndistance = \"far\"\n";
        let e = crate::preset::Preset::parse(text, "/p/x.toml", "/p").unwrap_err();
        let p = Problem::preset(&e);
        let loc = p.diagnostic.location.as_ref().expect("a line");
        assert_eq!((loc.file.as_path(), loc.line), (Path::new("/p/x.toml"), 3));
        assert!(
            p.diagnostic.message.starts_with("camera.distance: "),
            "{}",
            p.diagnostic.message
        );
        // No position (the file is missing): the row is about the file.
        let e = crate::preset::Preset::load("/nonexistent/shadelab.toml").unwrap_err();
        let p = Problem::preset(&e);
        assert_eq!(p.diagnostic.location, None);
        assert_eq!(
            p.file.as_deref(),
            Some(Path::new("/nonexistent/shadelab.toml"))
        );
    }
}

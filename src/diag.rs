//! Diagnostics shared by every judge of a shader: the include expander, the
//! dialect bridge and lint, naga, and the GL driver. Each one reports into the
//! same type so that every front end (human, gcc, json, the UI) renders them alike.

use std::fmt;
use std::path::PathBuf;

/// How bad a diagnostic is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
// serde only for the driver sandbox's messages (`gl`): the validator alone
// builds without it.
#[cfg_attr(feature = "gl", derive(serde::Serialize, serde::Deserialize))]
pub enum Severity {
    Error,
    Warning,
    Note,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
            Severity::Note => "note",
        }
    }
}

/// Which judge produced a diagnostic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Origin {
    Naga,
    Lint,
    /// The typed checker (`glsl::check`).
    Check,
    Driver,
    Include,
    /// shadelab itself failed (a panic caught): a bug to report.
    Internal,
    /// The workbench: a preset, a save, a screenshot or a texture that failed.
    Workbench,
    /// The renderer: values that set nothing, scene files it passed over.
    Render,
    /// What `check` was told to put around a shader (`--glsl-version`,
    /// `-D`, `--preamble`, `shadelab.toml`).
    Options,
    /// `check --portable`: what a target (WebGPU, WebGL 2, Vulkan 1.0) lacks.
    Portable,
}

impl Origin {
    pub fn as_str(self) -> &'static str {
        match self {
            Origin::Naga => "naga",
            Origin::Internal => "internal",
            Origin::Workbench => "workbench",
            Origin::Lint => "lint",
            Origin::Check => "check",
            Origin::Driver => "driver",
            Origin::Include => "include",
            Origin::Render => "render",
            Origin::Options => "options",
            Origin::Portable => "portable",
        }
    }
}

/// A position in one of the user's own files (not the expanded or bridged text).
/// Lines and columns are 1-based; column counts bytes within the line.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Location {
    pub file: PathBuf,
    pub line: u32,
    pub column: u32,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.column)
    }
}

/// One message about a shader, already mapped back to the user's file and line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub origin: Origin,
    pub message: String,
    /// `None` when the judge gave no position (some driver messages, naga panics).
    pub location: Option<Location>,
    /// Length in bytes of the primary label, for excerpts; 0 for a point.
    pub length: u32,
    /// Extra lines shown under the message.
    pub notes: Vec<String>,
}

impl Diagnostic {
    pub fn new(severity: Severity, origin: Origin, message: impl Into<String>) -> Self {
        Diagnostic {
            severity,
            origin,
            message: message.into(),
            location: None,
            length: 0,
            notes: Vec::new(),
        }
    }

    pub fn error(origin: Origin, message: impl Into<String>) -> Self {
        Self::new(Severity::Error, origin, message)
    }

    pub fn warning(origin: Origin, message: impl Into<String>) -> Self {
        Self::new(Severity::Warning, origin, message)
    }

    pub fn at(mut self, location: Location) -> Self {
        self.location = Some(location);
        self
    }

    pub fn with_length(mut self, length: u32) -> Self {
        self.length = length;
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    pub fn line(&self) -> Option<u32> {
        self.location.as_ref().map(|l| l.line)
    }
}

impl fmt::Display for Diagnostic {
    /// The one-line form: `file:line:col: error: message` (gcc style).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(loc) = &self.location {
            write!(f, "{loc}: ")?;
        }
        write!(f, "{}: {}", self.severity.as_str(), self.message)
    }
}

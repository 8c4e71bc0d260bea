//! The `check` job: every judge over a set of files.
//!
//! A file is expanded (includes), bridged, linted and validated by naga; with
//! `--gl` the driver compiles the expanded source too. naga never becomes the
//! only judge: an `unchecked` shader is decided by the driver.

use std::path::{Path, PathBuf};

use crate::diag::{Diagnostic, Location, Origin, Severity};
use crate::gl::DriverMessage;
use crate::glsl::source::{self, Expanded, FsLoader, Rooted, SourceLoader};
use crate::glsl::validate::{self, Verdict};
use crate::platform::driver_sandbox::{self, DriverSandbox, Job, SandboxError};
use crate::platform::headless::{self, HeadlessGl, Profile};
use crate::stage::Stage;

/// What one file got from every judge.
pub struct FileReport {
    pub path: PathBuf,
    pub stage: Stage,
    /// The combined verdict: naga/lint, then the driver when it ran.
    pub verdict: Verdict,
    /// naga's own verdict, before the driver.
    pub naga_verdict: Verdict,
    /// `Some(true)` when the driver compiled (and linked, if asked) it.
    pub driver_ok: Option<bool>,
    pub diagnostics: Vec<Diagnostic>,
    /// The sources, for excerpts; `None` when the file could not be read.
    pub expanded: Option<Expanded>,
    /// A file could not be read at all (exit status 2, not 1).
    pub io_error: bool,
}

impl FileReport {
    pub fn first_error_line(&self, from_driver: bool) -> Option<u32> {
        self.diagnostics
            .iter()
            .filter(|d| d.is_error() && ((d.origin == Origin::Driver) == from_driver))
            .find_map(Diagnostic::line)
    }
}

/// Runs the judges. Holds the headless GL contexts when `--gl` is on, made on
/// first use, or the child process that holds them ([`DriverSandbox`]).
pub struct Checker {
    use_gl: bool,
    contexts: Vec<HeadlessGl>,
    sandbox: Option<DriverSandbox>,
    /// Whether the driver also sees what naga rejected (to compare judges).
    driver_after_naga_error: bool,
    include_roots: Vec<PathBuf>,
}

impl Checker {
    /// A checker that compiles in this process (tests, the library).
    pub fn new(use_gl: bool) -> Self {
        Checker {
            use_gl,
            contexts: Vec::new(),
            sandbox: None,
            driver_after_naga_error: true,
            include_roots: Vec::new(),
        }
    }

    /// Compiles in a child process instead, so that a driver crash is a
    /// diagnostic, not the end of the run.
    pub fn sandboxed(mut self, sandbox: DriverSandbox) -> Self {
        self.sandbox = Some(sandbox);
        self
    }

    /// When the point is a verdict, the driver never sees a source naga
    /// rejected: it adds nothing and may crash on it.
    pub fn verdicts_only(mut self) -> Self {
        self.driver_after_naga_error = false;
        self
    }

    /// Lets [`Checker::check_file`]'s includes come from these folders too
    /// (the folders given to `check`, `--include-root`).
    pub fn with_include_roots(mut self, roots: Vec<PathBuf>) -> Self {
        self.include_roots = roots;
        self
    }

    /// Checks a file from disk.
    pub fn check_file(&mut self, path: &Path, stage: Stage, link: bool) -> FileReport {
        let roots = std::mem::take(&mut self.include_roots);
        let mut loader = Rooted {
            loader: &mut FsLoader,
            roots: &roots,
        };
        let report = self.check_with(path, stage, link, &mut loader);
        self.include_roots = roots;
        report
    }

    /// Checks a file through any loader (memory in tests, the reload worker's cache).
    pub fn check_with(
        &mut self,
        path: &Path,
        stage: Stage,
        link: bool,
        loader: &mut dyn SourceLoader,
    ) -> FileReport {
        let expanded = match source::expand(path, loader) {
            Ok(e) => e,
            Err(e) => {
                return FileReport {
                    path: path.to_path_buf(),
                    stage,
                    verdict: Verdict::Error,
                    naga_verdict: Verdict::Error,
                    driver_ok: None,
                    diagnostics: vec![e.diagnostic],
                    expanded: None,
                    io_error: e.io,
                };
            }
        };
        let validation = validate::validate(&expanded, stage);
        let mut diagnostics = validation.diagnostics;
        let naga_verdict = validation.verdict;
        let mut verdict = naga_verdict;
        let mut driver_ok = None;
        if self.use_gl && (self.driver_after_naga_error || naga_verdict != Verdict::Error) {
            let version = validation.bridged.version;
            let profile = headless::for_glsl_version(
                version.map_or(110, |v| v.number),
                version.is_some_and(|v| v.compatibility),
            );
            match self.driver(profile, &expanded, stage, link) {
                Ok(messages) => {
                    let failed = messages.iter().any(|m| m.severity == Severity::Error);
                    driver_ok = Some(!failed);
                    diagnostics.extend(driver_diagnostics(&messages, &expanded));
                    if failed {
                        verdict = Verdict::Error;
                    }
                }
                Err(e @ (SandboxError::Crashed(_) | SandboxError::TimedOut)) => {
                    // The driver cannot run this shader: an error on it.
                    driver_ok = Some(false);
                    verdict = Verdict::Error;
                    diagnostics.push(
                        Diagnostic::error(Origin::Driver, e.to_string()).at(file_location(path)),
                    );
                }
                Err(SandboxError::Unavailable(e)) => diagnostics.push(Diagnostic::warning(
                    Origin::Driver,
                    format!("no headless GL driver, so only naga judged this file: {e}"),
                )),
            }
        }
        FileReport {
            path: path.to_path_buf(),
            stage,
            verdict,
            naga_verdict,
            driver_ok,
            diagnostics,
            expanded: Some(expanded),
            io_error: false,
        }
    }

    fn context(&mut self, profile: Profile) -> Result<&HeadlessGl, headless::HeadlessError> {
        let index = match self.contexts.iter().position(|c| c.profile() == profile) {
            Some(i) => i,
            None => {
                self.contexts.push(HeadlessGl::new(profile)?);
                self.contexts.len() - 1
            }
        };
        let ctx = &self.contexts[index];
        // Only one context is current per thread; make ours current before use.
        ctx.make_current()?;
        Ok(ctx)
    }

    /// Compiles (and links, if asked, or for a geometry shader) with the driver.
    /// Returns every message; an error among them means the driver rejected it.
    fn driver(
        &mut self,
        profile: Profile,
        expanded: &Expanded,
        stage: Stage,
        link: bool,
    ) -> Result<Vec<DriverMessage>, SandboxError> {
        let job = Job {
            compatibility: profile == Profile::Compatibility,
            stages: vec![(stage, expanded.text.clone())],
            link,
        };
        let verdict = match &mut self.sandbox {
            Some(sandbox) => sandbox.judge(&job)?,
            None => {
                let ctx = self
                    .context(profile)
                    .map_err(|e| SandboxError::Unavailable(e.to_string()))?;
                driver_sandbox::compile_job(ctx.gl(), &job)
            }
        };
        Ok(verdict.for_stage(0))
    }
}

/// Driver messages as diagnostics at the user's lines, Mesa's overload
/// candidates folded into notes of their error.
pub fn driver_diagnostics(messages: &[DriverMessage], expanded: &Expanded) -> Vec<Diagnostic> {
    fold_candidates(messages.iter().map(|m| driver_diagnostic(m, expanded)))
}

fn driver_diagnostic(m: &DriverMessage, expanded: &Expanded) -> Diagnostic {
    let mut d = Diagnostic::new(m.severity, Origin::Driver, m.message.clone());
    if let Some(line) = m.line {
        // Drivers number lines as the expanded source has them; map to the user's file.
        if let Some(loc) = expanded.locate(line, m.column.unwrap_or(1)) {
            d = d.at(loc);
        }
    }
    d
}

/// Mesa lists overload candidates as one error line each, at the same place
/// as the error itself; they read better as notes of that one error.
fn fold_candidates(messages: impl Iterator<Item = Diagnostic>) -> Vec<Diagnostic> {
    let mut out: Vec<Diagnostic> = Vec::new();
    let mut folding = false;
    for d in messages {
        if folding
            && let Some(last) = out.last_mut()
            && last.location == d.location
            && d.severity == last.severity
        {
            last.notes.push(format!("candidate: {}", d.message));
            continue;
        }
        folding = d.message.trim_end().ends_with("candidates are:");
        out.push(d);
    }
    out
}

/// The files to check under `paths`: files as given, folders searched for
/// shader extensions (sorted, so output is stable).
pub fn collect_files(
    paths: &[PathBuf],
    stage_override: Option<Stage>,
) -> std::io::Result<Vec<(PathBuf, Stage)>> {
    let mut out = Vec::new();
    for path in paths {
        if path.is_dir() {
            let mut found = Vec::new();
            walk(path, &mut found)?;
            found.sort();
            for f in found {
                if let Some(stage) = stage_override.or_else(|| Stage::from_path(&f)) {
                    out.push((f, stage));
                }
            }
        } else if let Err(e) = source::source_metadata(path) {
            // Not a folder, and not a file one can read: say why (a FIFO, a
            // device, a symlink loop) rather than block on it or call it missing.
            return Err(match e.kind() {
                std::io::ErrorKind::NotFound => std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    format!("{}: no such file or folder", path.display()),
                ),
                _ => std::io::Error::other(format!("{}: {e}", path.display())),
            });
        } else {
            let stage = stage_override
                .or_else(|| Stage::from_path(path))
                .ok_or_else(|| {
                    std::io::Error::other(format!(
                        "{}: cannot tell the stage from the extension; use --stage vert|frag|geom",
                        path.display()
                    ))
                })?;
            out.push((path.clone(), stage));
        }
    }
    Ok(out)
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            walk(&path, out)?;
        } else if Stage::from_path(&path).is_some() {
            out.push(path);
        }
    }
    Ok(())
}

/// A location for diagnostics that concern a whole file.
pub fn file_location(path: &Path) -> Location {
    Location {
        file: path.to_path_buf(),
        line: 1,
        column: 1,
    }
}

//! The `check` job: every judge over a set of files.
//!
//! A file is expanded (includes), bridged, linted and validated by naga; with
//! `--gl` the driver compiles the expanded source too. naga never becomes the
//! only judge: an `unchecked` shader is decided by the driver.
//!
//! The driver is there with the `gl` feature; without it a checker asked for
//! it says so in a warning on each file and naga judges alone.

use std::path::{Path, PathBuf};

use crate::diag::{Diagnostic, Location, Origin, Severity};
#[cfg(feature = "gl")]
use crate::gl::DriverMessage;
use crate::glsl::bridge::Version;
use crate::glsl::source::{
    self, Expanded, FsLoader, IncludeError, Rooted, Searching, SourceLoader,
};
use crate::glsl::validate::{self, Verdict};
#[cfg(feature = "gl")]
use crate::platform::driver_sandbox::{self, Job, SandboxError};
#[cfg(feature = "gl")]
use crate::platform::headless::{self, HeadlessGl, Profile};
use crate::prepend::{self, Prepend};
use crate::stage::Stage;

/// How files are checked beyond their own text: what the command line (or
/// `shadelab.toml`) says to put before them and where includes come from.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Setup {
    pub prepend: Prepend,
    /// `-I` folders, searched after the including file's own.
    pub search_dirs: Vec<PathBuf>,
    /// More folders includes may come from, besides the checker's own.
    pub include_roots: Vec<PathBuf>,
    /// Warnings about the shader count as errors.
    pub werror: bool,
}

/// What one file got from every judge.
#[derive(Debug)]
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

/// Runs the judges. With `--gl`, the driver compiles in the process's driver
/// sandbox when one is installed (`driver_sandbox::install`, as the binary
/// does), else in headless GL contexts of this process, made on first use.
pub struct Checker {
    use_gl: bool,
    #[cfg(feature = "gl")]
    contexts: Vec<HeadlessGl>,
    /// Whether the driver also sees what naga rejected (to compare judges).
    driver_after_naga_error: bool,
    include_roots: Vec<PathBuf>,
    setup: Setup,
    /// Also say what WebGPU, WebGL 2 and Vulkan 1.0 would lack (`--portable`).
    portable: bool,
}

impl Checker {
    pub fn new(use_gl: bool) -> Self {
        Checker {
            use_gl,
            #[cfg(feature = "gl")]
            contexts: Vec::new(),
            driver_after_naga_error: true,
            include_roots: Vec::new(),
            setup: Setup::default(),
            portable: false,
        }
    }

    /// What [`Checker::check_file`] and [`Checker::check_with`] put before
    /// each file and where they look for includes.
    pub fn with_setup(mut self, setup: Setup) -> Self {
        self.setup = setup;
        self
    }

    /// Adds `portable` warnings: what each target a shader may be exported
    /// to lacks (`export::portable`). The verdict stays GL 3.3's.
    pub fn portable(mut self, on: bool) -> Self {
        self.portable = on;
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
        let setup = self.setup.clone();
        self.check_file_in(path, stage, link, &setup)
    }

    /// Checks a file from disk with its own setup (one `shadelab.toml`'s).
    pub fn check_file_in(
        &mut self,
        path: &Path,
        stage: Stage,
        link: bool,
        setup: &Setup,
    ) -> FileReport {
        let mut roots = self.include_roots.clone();
        roots.extend(setup.include_roots.iter().cloned());
        let mut loader = Rooted {
            loader: &mut FsLoader,
            roots: &roots,
        };
        self.check_in(path, stage, link, &mut loader, setup)
    }

    /// Checks a file through any loader (memory in tests, the reload worker's cache).
    pub fn check_with(
        &mut self,
        path: &Path,
        stage: Stage,
        link: bool,
        loader: &mut dyn SourceLoader,
    ) -> FileReport {
        let setup = self.setup.clone();
        self.check_in(path, stage, link, loader, &setup)
    }

    fn check_in(
        &mut self,
        path: &Path,
        stage: Stage,
        link: bool,
        loader: &mut dyn SourceLoader,
        setup: &Setup,
    ) -> FileReport {
        let mut loader = Searching::new(loader, setup.search_dirs.clone());
        let (expanded, mut diagnostics, preamble_files) =
            match expand_with_prepend(path, &mut loader, &setup.prepend) {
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
        let (mut report, versioned) = self.judge(path, stage, link, expanded);
        diagnostics.append(&mut report.diagnostics);
        for d in &mut diagnostics {
            prepend::mark_prepended(d, &preamble_files, path);
        }
        if !versioned && setup.prepend.version.is_none() {
            diagnostics.push(
                Diagnostic::new(
                    Severity::Note,
                    Origin::Check,
                    "for an engine that puts #version in at run time, give it with \
                     --glsl-version (or `version` in shadelab.toml)",
                )
                .at(file_location(path)),
            );
        }
        if setup.werror {
            promote_warnings(&mut diagnostics);
            if diagnostics.iter().any(Diagnostic::is_error) {
                report.verdict = Verdict::Error;
            }
        }
        report.diagnostics = diagnostics;
        report
    }

    /// naga (bridge, lint, checker) and, when asked, the driver on one expanded source.
    /// The file's report, and whether its source has a `#version`.
    fn judge(
        &mut self,
        path: &Path,
        stage: Stage,
        link: bool,
        expanded: Expanded,
    ) -> (FileReport, bool) {
        let validation = validate::validate(&expanded, stage);
        let versioned = validation.bridged.version.is_some();
        #[cfg(feature = "workbench")]
        let portable = if self.portable {
            crate::export::portable::warnings(&validation, &expanded, stage)
        } else {
            Vec::new()
        };
        #[cfg(not(feature = "workbench"))]
        let portable = self
            .portable
            .then(|| {
                Diagnostic::warning(
                    Origin::Portable,
                    "this build has no export back ends (the `workbench` feature): nothing was checked for portability",
                )
            })
            .into_iter()
            .collect::<Vec<_>>();
        let mut diagnostics = validation.diagnostics;
        diagnostics.extend(portable);
        let naga_verdict = validation.verdict;
        let mut verdict = naga_verdict;
        let mut driver_ok = None;
        if self.use_gl && (self.driver_after_naga_error || naga_verdict != Verdict::Error) {
            let (ok, mut messages) =
                self.driver_judges(path, stage, link, &expanded, validation.bridged.version);
            driver_ok = ok;
            if ok == Some(false) {
                verdict = Verdict::Error;
            }
            diagnostics.append(&mut messages);
        }
        let report = FileReport {
            path: path.to_path_buf(),
            stage,
            verdict,
            naga_verdict,
            driver_ok,
            diagnostics,
            expanded: Some(expanded),
            io_error: false,
        };
        (report, versioned)
    }

    /// The driver's judgement of one expanded source: whether it compiled
    /// (`None` when no driver ran) and what it said, at the user's lines.
    #[cfg(feature = "gl")]
    fn driver_judges(
        &mut self,
        path: &Path,
        stage: Stage,
        link: bool,
        expanded: &Expanded,
        version: Option<Version>,
    ) -> (Option<bool>, Vec<Diagnostic>) {
        let profile = headless::for_glsl_version(
            version.map_or(110, |v| v.number),
            version.is_some_and(|v| v.compatibility),
        );
        match self.driver(profile, expanded, stage, link) {
            Ok(messages) => {
                let failed = messages.iter().any(|m| m.severity == Severity::Error);
                (Some(!failed), driver_diagnostics(&messages, expanded))
            }
            // The driver cannot run this shader: an error on it.
            Err(e @ (SandboxError::Crashed(_) | SandboxError::TimedOut)) => (
                Some(false),
                vec![Diagnostic::error(Origin::Driver, e.to_string()).at(file_location(path))],
            ),
            Err(SandboxError::Unavailable(e)) => (
                None,
                vec![Diagnostic::warning(
                    Origin::Driver,
                    format!("no headless GL driver, so only naga judged this file: {e}"),
                )],
            ),
        }
    }

    /// Built without the `gl` feature there is no driver to ask.
    #[cfg(not(feature = "gl"))]
    fn driver_judges(
        &mut self,
        _path: &Path,
        _stage: Stage,
        _link: bool,
        _expanded: &Expanded,
        _version: Option<Version>,
    ) -> (Option<bool>, Vec<Diagnostic>) {
        (
            None,
            vec![Diagnostic::warning(
                Origin::Driver,
                "no GL driver: shadelab was built without its `gl` feature, \
                 so only naga judged this file",
            )],
        )
    }

    #[cfg(feature = "gl")]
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
    #[cfg(feature = "gl")]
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
        let verdict = match driver_sandbox::prove(&job)? {
            Some(verdict) => verdict,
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

/// A file expanded with what `prepend` puts before it, the notes that says
/// about the result, and the files that came from the preamble.
fn expand_with_prepend(
    path: &Path,
    loader: &mut dyn SourceLoader,
    prepend: &Prepend,
) -> Result<(Expanded, Vec<Diagnostic>, Vec<PathBuf>), IncludeError> {
    let user = source::expand(path, loader)?;
    if prepend.is_empty() {
        return Ok((user, Vec::new(), Vec::new()));
    }
    let preamble = match &prepend.preamble {
        Some(p) => Some(source::expand(p, loader).map_err(|mut e| {
            e.diagnostic.message = format!("{} (the preamble)", e.diagnostic.message);
            e
        })?),
        None => None,
    };
    let preamble_files = preamble
        .iter()
        .flat_map(|p| p.files.iter().map(|f| f.path.clone()))
        .collect();
    let (expanded, notes) = prepend::apply(user, preamble, prepend);
    Ok((expanded, notes, preamble_files))
}

/// `--werror`: every warning about the shader (one with a place in it) is an error.
fn promote_warnings(diagnostics: &mut [Diagnostic]) {
    for d in diagnostics {
        if d.severity == Severity::Warning && d.location.is_some() {
            d.severity = Severity::Error;
            d.notes.push("a warning, made an error by --werror".into());
        }
    }
}

/// Driver messages as diagnostics at the user's lines, Mesa's overload
/// candidates folded into notes of their error.
#[cfg(feature = "gl")]
pub fn driver_diagnostics(messages: &[DriverMessage], expanded: &Expanded) -> Vec<Diagnostic> {
    fold_candidates(messages.iter().map(|m| driver_diagnostic(m, expanded)))
}

#[cfg(feature = "gl")]
fn driver_diagnostic(m: &DriverMessage, expanded: &Expanded) -> Diagnostic {
    let mut d = Diagnostic::new(m.severity, Origin::Driver, m.message.clone());
    if let Some(line) = m.line {
        // Drivers number lines as the expanded source has them; map to the user's file.
        if let Some(loc) = expanded.locate(line, m.column.unwrap_or(1)) {
            d = d.at(loc);
        }
    }
    expanded.note_includes(&mut d);
    d
}

/// Mesa lists overload candidates as one error line each, at the same place
/// as the error itself; they read better as notes of that one error.
#[cfg(feature = "gl")]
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

/// What [`collect_files`] found: the files to check, and what it skipped.
#[derive(Debug, Default)]
pub struct Collected {
    pub files: Vec<(PathBuf, Stage)>,
    /// One line each, for things passed over (FIFOs, devices, link loops).
    pub warnings: Vec<String>,
}

/// The files to check under `paths`: files as given, folders searched for
/// shader extensions (sorted, so output is stable).
///
/// Each real folder is visited once, however many symlinks lead to it, so
/// a link back up the tree is a loop that is reported and not followed;
/// each real file is checked once, under the first path that reached it.
/// Inside folders, only regular files are taken: a FIFO or a device named
/// `x.frag` is skipped with a warning and never opened.
pub fn collect_files(
    paths: &[PathBuf],
    stage_override: Option<Stage>,
) -> std::io::Result<Collected> {
    collect_files_with(paths, stage_override, &Stage::from_path)
}

/// [`collect_files`] where `stage_of` says which files are shaders, and of
/// what stage, when `stage_override` does not (a project's globs and stage
/// comments, before the extension).
pub fn collect_files_with(
    paths: &[PathBuf],
    stage_override: Option<Stage>,
    stage_of: &dyn Fn(&Path) -> Option<Stage>,
) -> std::io::Result<Collected> {
    let mut out = Collected::default();
    let mut seen = Seen::default();
    for path in paths {
        let meta = source::metadata(path).map_err(|e| {
            let message = if e.kind() == std::io::ErrorKind::NotFound {
                "no such file or folder".to_string()
            } else {
                e.to_string()
            };
            std::io::Error::new(e.kind(), format!("{}: {message}", path.display()))
        })?;
        if meta.is_dir() {
            walk(path, &meta, stage_override, stage_of, &mut seen, &mut out)?;
        } else if meta.is_file() {
            let stage = stage_override.or_else(|| stage_of(path)).ok_or_else(|| {
                std::io::Error::other(format!(
                    "{}: cannot tell the stage from the extension; use --stage vert|frag|geom, \
                     a `// shadelab: stage=vert` line or [stages] in shadelab.toml",
                    path.display()
                ))
            })?;
            if seen.first_visit(&meta) {
                out.files.push((path.clone(), stage));
            }
        } else {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!(
                    "{}: not a regular file ({}); shadelab reads only files",
                    path.display(),
                    kind_name(&meta)
                ),
            ));
        }
    }
    Ok(out)
}

/// The real files and folders visited so far, by (device, inode).
#[derive(Default)]
struct Seen(std::collections::HashSet<(u64, u64)>);

impl Seen {
    fn first_visit(&mut self, meta: &std::fs::Metadata) -> bool {
        self.0.insert(file_id(meta))
    }
}

fn file_id(meta: &std::fs::Metadata) -> (u64, u64) {
    use std::os::unix::fs::MetadataExt;
    (meta.dev(), meta.ino())
}

fn kind_name(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_fifo() {
        "a FIFO"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else {
        "not a file or folder"
    }
}

/// Depth first with an explicit stack (no recursion on deep trees); the
/// files are sorted by path before the duplicates are dropped.
fn walk(
    root: &Path,
    root_meta: &std::fs::Metadata,
    stage_override: Option<Stage>,
    stage_of: &dyn Fn(&Path) -> Option<Stage>,
    seen: &mut Seen,
    out: &mut Collected,
) -> std::io::Result<()> {
    if !seen.first_visit(root_meta) {
        return Ok(());
    }
    let in_dir = |dir: &Path, e: std::io::Error| {
        std::io::Error::new(e.kind(), format!("{}: {e}", dir.display()))
    };
    // Each entry: a folder to read, with the (dev, inode) of the folders
    // above it, to tell a loop from a second link to the same folder.
    let mut stack = vec![(root.to_path_buf(), vec![file_id(root_meta)])];
    let mut files = Vec::new();
    while let Some((dir, ancestors)) = stack.pop() {
        let listed = std::fs::read_dir(&dir).and_then(|entries| {
            entries
                .map(|e| e.map(|e| e.path()))
                .collect::<Result<Vec<_>, _>>()
        });
        let mut entries = match listed {
            Ok(entries) => entries,
            // The folder asked for must be read; one below it that cannot
            // be (no permission) costs its files, not the whole run.
            Err(e) if dir != root => {
                out.warnings
                    .push(format!("{}: skipped: {e}", dir.display()));
                continue;
            }
            Err(e) => return Err(in_dir(&dir, e)),
        };
        entries.sort();
        let mut subdirs = Vec::new();
        for path in entries {
            let shader = stage_of(&path).is_some();
            let meta = match source::metadata(&path) {
                Ok(m) => m,
                Err(e) => {
                    // A dangling link or a link loop: only worth a word when
                    // it has a shader's name.
                    if shader {
                        out.warnings
                            .push(format!("{}: skipped: {e}", path.display()));
                    }
                    continue;
                }
            };
            if meta.is_dir() {
                let id = file_id(&meta);
                if ancestors.contains(&id) {
                    out.warnings.push(format!(
                        "{}: a link back to a folder above it (a loop); not followed",
                        path.display()
                    ));
                } else if seen.first_visit(&meta) {
                    let mut chain = ancestors.clone();
                    chain.push(id);
                    subdirs.push((path, chain));
                }
            } else if shader {
                if !meta.is_file() {
                    out.warnings.push(format!(
                        "{}: skipped: {}, not a regular file",
                        path.display(),
                        kind_name(&meta)
                    ));
                } else {
                    files.push((path, file_id(&meta)));
                }
            }
        }
        stack.extend(subdirs);
    }
    files.sort();
    for (path, id) in files {
        if seen.0.insert(id)
            && let Some(stage) = stage_override.or_else(|| stage_of(&path))
        {
            out.files.push((path, stage));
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

//! The library's front door: [`Checker`], [`Options`], [`Report`], over the
//! modules `shadelab check` is made of ([`crate::check`], [`crate::config`],
//! [`crate::report`]). It does what the command does, with nothing printed.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::check::{self, FileReport, Setup};
use crate::config::{self, Projects};
use crate::diag::Diagnostic;
use crate::glsl::source::{FsLoader, MemoryLoader, Rooted, SourceLoader};
use crate::glsl::validate::{self, Verdict};
use crate::prepend::{Define, GlslVersion, Prepend, Profile};
use crate::report::{self, Format};
use crate::stage::Stage;

/// How [`Checker`] checks shaders: what `shadelab check`'s options say,
/// as a builder. Every option is empty by default, and each file's nearest
/// `shadelab.toml` applies (under these options, which win), as on the
/// command line. Mistakes in them (a bad macro name, a version GL 3.3 does
/// not have) are the [`Error`] of the first check.
///
/// ```
/// use shadelab::{Options, Profile};
///
/// let options = Options::new()
///     .glsl_version(330)
///     .profile(Profile::Core)
///     .define("MAX_LIGHTS", "4")
///     .include_dir("engine/include")
///     .werror(true);
/// # let _ = options;
/// ```
#[derive(Debug, Clone)]
pub struct Options {
    prepend: Prepend,
    version: Option<u32>,
    profile: Option<Profile>,
    search_dirs: Vec<PathBuf>,
    include_roots: Vec<PathBuf>,
    werror: bool,
    stage: Option<Stage>,
    config: bool,
    #[cfg(feature = "gl")]
    driver: bool,
    /// The first option that was refused, reported by the first check.
    refused: Option<String>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            prepend: Prepend::default(),
            version: None,
            profile: None,
            search_dirs: Vec::new(),
            include_roots: Vec::new(),
            werror: false,
            stage: None,
            config: true,
            #[cfg(feature = "gl")]
            driver: false,
            refused: None,
        }
    }
}

impl Options {
    /// No options; `shadelab.toml` is read.
    pub fn new() -> Options {
        Options::default()
    }

    /// `-D NAME=VALUE`: a `#define` put before each file (its lines keep
    /// their numbers). Applied in order with [`Options::undefine`].
    pub fn define(mut self, name: &str, value: &str) -> Options {
        let arg = format!("{name}={value}");
        match Define::parse_set(&arg) {
            Ok(d) => self.prepend.defines.push(d),
            Err(e) => self.refuse(e),
        }
        self
    }

    /// `-U NAME`: an `#undef` put before each file.
    pub fn undefine(mut self, name: &str) -> Options {
        match Define::parse_unset(name) {
            Ok(d) => self.prepend.defines.push(d),
            Err(e) => self.refuse(e),
        }
        self
    }

    /// `--glsl-version`: the `#version` (130, 140, 150 or 330) of files that
    /// have none, as an engine that prepends it would compile them. A file's
    /// own `#version` wins, with a note.
    pub fn glsl_version(mut self, number: u32) -> Options {
        self.version = Some(number);
        self
    }

    /// `--profile`: the profile of [`Options::glsl_version`] (150 and later).
    pub fn profile(mut self, profile: Profile) -> Options {
        self.profile = Some(profile);
        self
    }

    /// `--preamble`: a file an engine puts before every shader. Errors in
    /// it say "in the preamble".
    pub fn preamble(mut self, file: impl Into<PathBuf>) -> Options {
        self.prepend.preamble = Some(file.into());
        self
    }

    /// `-I`: a folder searched for includes that the including file's own
    /// folder lacks, in the order given. It is an include root too.
    pub fn include_dir(mut self, dir: impl Into<PathBuf>) -> Options {
        self.search_dirs.push(dir.into());
        self
    }

    /// `--include-root`: a folder includes may be read from, besides the
    /// folders checked and each file's own.
    pub fn include_root(mut self, dir: impl Into<PathBuf>) -> Options {
        self.include_roots.push(dir.into());
        self
    }

    /// `--werror`: warnings about a shader are errors.
    pub fn werror(mut self, on: bool) -> Options {
        self.werror = on;
        self
    }

    /// `--stage`: every file is of this stage, whatever its name says.
    pub fn stage(mut self, stage: Stage) -> Options {
        self.stage = Some(stage);
        self
    }

    /// Whether each file's nearest `shadelab.toml` applies (the default;
    /// `false` is `--no-config`).
    pub fn config(mut self, on: bool) -> Options {
        self.config = on;
        self
    }

    /// `--gl`: the GL driver (a headless EGL context) compiles what naga
    /// did not reject, as a second judge. Needs the `gl` feature; without a
    /// driver on the machine each file gets a warning and naga judges alone.
    #[cfg(feature = "gl")]
    pub fn driver(mut self, on: bool) -> Options {
        self.driver = on;
        self
    }

    fn refuse(&mut self, problem: String) {
        self.refused.get_or_insert(problem);
    }

    /// What these options put around each file, or the first refused one.
    fn setup(&self) -> Result<Setup, Error> {
        if let Some(problem) = &self.refused {
            return Err(Error::new(problem.clone()));
        }
        let version = match self.version {
            Some(number) => Some(GlslVersion::new(number, self.profile).map_err(Error::new)?),
            None if self.profile.is_some() => {
                return Err(Error::new("a profile needs a GLSL version too"));
            }
            None => None,
        };
        Ok(Setup {
            prepend: Prepend {
                version,
                ..self.prepend.clone()
            },
            search_dirs: self.search_dirs.clone(),
            include_roots: Vec::new(),
            werror: self.werror,
        })
    }

    fn use_driver(&self) -> bool {
        #[cfg(feature = "gl")]
        return self.driver;
        #[cfg(not(feature = "gl"))]
        false
    }
}

/// Checks shader files as `shadelab check` does: include expansion, the
/// GL 3.3 bridge, the typed checker and lint, naga, and with
/// [`Options::driver`] the GL driver. Each call judges on a thread of its
/// own with the stack naga needs.
///
/// The `#[test]` a project writes to keep its shaders valid (here on this
/// crate's own `shaders` folder):
///
/// ```
/// # /*
/// #[test]
/// # */
/// fn shaders_are_valid() {
///     let report = shadelab::Checker::new(shadelab::Options::new())
///         .check(["shaders"])
///         .expect("shader files and their shadelab.toml");
///     assert!(report.is_ok(), "{report}");
/// }
/// # shaders_are_valid();
/// ```
///
/// A source in memory, and what a report says about it:
///
/// ```
/// use shadelab::{Checker, Options, Stage};
///
/// let source = "#version 330 core
/// out vec4 color;
/// void main() {
///     color = vec3(1.0);
/// }
/// ";
/// let report = Checker::new(Options::new())
///     .check_source("tint.frag", Stage::Fragment, source)
///     .unwrap();
/// assert!(!report.is_ok());
/// let error = report.errors().next().unwrap();
/// assert_eq!(error.line(), Some(4));
/// assert!(report.to_string().starts_with("tint.frag:4:"), "{report}");
/// ```
#[derive(Debug, Clone, Default)]
pub struct Checker {
    options: Options,
}

impl Checker {
    pub fn new(options: Options) -> Checker {
        Checker { options }
    }

    /// Checks files and folders (searched for `.vert .vs .frag .fs .geom
    /// .gs`, and what `shadelab.toml`'s `[stages]` names). `Err` for what
    /// makes `shadelab check` exit 2 before it judges: a path that is not
    /// there, a broken `shadelab.toml`, a refused option, no shader files.
    ///
    /// The engine fixture of this crate's tests, whose `shadelab.toml` gives
    /// the version, defines, preamble and include folder its shaders lack,
    /// and which has three errors on purpose:
    ///
    /// ```
    /// let report = shadelab::Checker::new(shadelab::Options::new())
    ///     .check(["tests/fixtures/engine"])
    ///     .unwrap();
    /// assert_eq!(report.errors().count(), 3, "{report}");
    /// let waves = report
    ///     .errors()
    ///     .find(|d| d.location.as_ref().is_some_and(|l| l.file.ends_with("waves.glsl")))
    ///     .unwrap();
    /// assert_eq!(waves.line(), Some(3));
    /// ```
    pub fn check<P: AsRef<Path>>(
        &mut self,
        paths: impl IntoIterator<Item = P>,
    ) -> Result<Report, Error> {
        let setup = self.options.setup()?;
        let paths: Vec<PathBuf> = paths
            .into_iter()
            .map(|p| p.as_ref().to_path_buf())
            .collect();
        let mut projects = Projects::default();
        let found = if self.options.config {
            config::collect_files(&paths, self.options.stage, &mut projects).map_err(Error)?
        } else {
            check::collect_files(&paths, self.options.stage)
                .map(|c| config::Found {
                    files: c.files.into_iter().map(|(p, s)| (p, s, None)).collect(),
                    warnings: c.warnings,
                    ignored: 0,
                })
                .map_err(|e| Error(e.into()))?
        };
        if found.files.is_empty() && found.ignored == 0 {
            return Err(Error::new(
                "no shader files (.vert .vs .frag .fs .geom .gs) under the given paths",
            ));
        }
        // A folder given is a root for the includes of every file under it.
        let mut roots = self.options.include_roots.clone();
        roots.extend(paths.iter().filter(|p| p.is_dir()).cloned());
        let use_gl = self.options.use_driver();
        let files = on_judge_stack(|| {
            let mut checker = check::Checker::new(use_gl)
                .verdicts_only()
                .with_include_roots(roots);
            found
                .files
                .iter()
                .map(|(path, stage, project)| {
                    let setup = match project {
                        Some(p) => config::overlay(&setup, &p.setup),
                        None => setup.clone(),
                    };
                    checker.check_file_in(path, *stage, false, &setup)
                })
                .collect()
        });
        Ok(Report {
            files,
            skipped: found.warnings,
        })
    }

    /// Checks one source held in memory, as if it were the file `name`
    /// (which names it in diagnostics; its extension is not read). Its
    /// includes and the preamble are read from disk, as for a file there.
    pub fn check_source(
        &mut self,
        name: impl AsRef<Path>,
        stage: Stage,
        source: &str,
    ) -> Result<Report, Error> {
        let setup = self.options.setup()?;
        let name = name.as_ref();
        let mut loader = MemoryFirst(MemoryLoader::default().with(name, source));
        let use_gl = self.options.use_driver();
        let roots = self.options.include_roots.clone();
        let file = on_judge_stack(|| {
            let mut loader = Rooted {
                loader: &mut loader,
                roots: &roots,
            };
            check::Checker::new(use_gl)
                .verdicts_only()
                .with_setup(setup.clone())
                .check_with(name, stage, false, &mut loader)
        });
        Ok(Report {
            files: vec![file],
            skipped: Vec::new(),
        })
    }
}

/// Runs `work` on a judge stack, or here when no thread can be had (then
/// naga's judgement is handed to a judge thread of its own).
fn on_judge_stack<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    let mut work = Some(work);
    match validate::with_judge_stack(|| work.take().map(|w| w())) {
        Ok(Some(r)) => r,
        _ => (work.take().expect("the work ran nowhere"))(),
    }
}

/// The source in memory; anything else (its includes, the preamble) from disk.
struct MemoryFirst(MemoryLoader);

impl SourceLoader for MemoryFirst {
    fn load(&mut self, path: &Path) -> std::io::Result<String> {
        match self.0.files.get(path) {
            Some(text) => Ok(text.clone()),
            None => FsLoader.load(path),
        }
    }
}

/// What one check found: a [`FileReport`] per file, in the order checked.
/// Its `Display` is every diagnostic in the one-line gcc form
/// (`file:line:col: error: message`), for assertion messages.
#[derive(Debug)]
pub struct Report {
    files: Vec<FileReport>,
    skipped: Vec<String>,
}

impl Report {
    /// Whether no file has an error (an `unchecked` file, one naga cannot
    /// judge, is not an error: the driver would decide).
    pub fn is_ok(&self) -> bool {
        self.files.iter().all(|f| f.verdict != Verdict::Error)
    }

    /// Each file's report: its stage, verdict and diagnostics.
    pub fn files(&self) -> &[FileReport] {
        &self.files
    }

    /// Every diagnostic of every file: errors, warnings and notes.
    pub fn diagnostics(&self) -> impl Iterator<Item = &Diagnostic> {
        self.files.iter().flat_map(|f| f.diagnostics.iter())
    }

    /// The errors among [`Report::diagnostics`].
    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.diagnostics().filter(|d| d.is_error())
    }

    /// What the search of folders passed over, one line each (FIFOs,
    /// devices, link loops).
    pub fn skipped(&self) -> &[String] {
        &self.skipped
    }

    /// The report as `shadelab check --format` writes it: `human`, `gcc`,
    /// `json`, or for CI `github`, `sarif` (SARIF 2.1.0, with the `sarif`
    /// feature) and `junit` (JUnit XML, with the `junit` feature).
    ///
    /// ```
    /// use shadelab::{Checker, Format, Options, Stage};
    ///
    /// let report = Checker::new(Options::new())
    ///     .check_source("a.vert", Stage::Vertex, "#version 330\nvoid main() { gl_Position = vec4(0.0); }\n")
    ///     .unwrap();
    /// assert!(report.format(Format::Github).is_empty());
    /// # #[cfg(feature = "junit")]
    /// assert!(report.format(Format::Junit).contains("<testcase name=\"a.vert\""));
    /// # #[cfg(feature = "sarif")] {
    /// let sarif: serde_json::Value = serde_json::from_str(&report.format(Format::Sarif)).unwrap();
    /// assert_eq!(sarif["version"], "2.1.0");
    /// # }
    /// ```
    pub fn format(&self, format: Format) -> String {
        let each = |f: fn(&FileReport) -> String| self.files.iter().map(f).collect::<String>();
        match format {
            Format::Human => each(report::human),
            Format::Gcc => each(report::gcc),
            Format::Github => each(report::github),
            Format::Json => report::json(&self.files),
            #[cfg(feature = "sarif")]
            Format::Sarif => report::sarif(&self.files),
            #[cfg(feature = "junit")]
            Format::Junit => report::junit(&self.files),
        }
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.format(Format::Gcc))
    }
}

/// Why a check could not judge at all: what `shadelab check` exits 2 for.
#[derive(Debug)]
pub struct Error(anyhow::Error);

impl Error {
    fn new(message: impl Into<String>) -> Error {
        Error(anyhow::Error::msg(message.into()))
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:#}", self.0)
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.source()
    }
}

//! `shadelab.toml`: a project's settings for `shadelab check`, found by
//! walking up from each checked file (the nearest one wins), the way
//! rustfmt.toml and .clang-format are. Paths in it are relative to its own
//! folder. The command line wins over it. docs/CONFIG.md has the keys.

use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use toml::de::{DeString, DeTable, DeValue};

use crate::check::{self, Setup};
use crate::glob::Glob;
use crate::glsl::source;
use crate::prepend::{Define, GlslVersion, Prepend, Profile};
use crate::preset::PresetError;
use crate::preset::error::{ErrorKind, Seg, line_col, locate_path, render_path, with_article};
use crate::stage::Stage;

pub const FILE_NAME: &str = "shadelab.toml";

/// A config error: one line with the file, line, column and key, as a
/// preset's (`shadelab.toml:4:11: stages."*.glsl": …`).
pub type ConfigError = PresetError;

/// `shadelab.toml`'s keys as written, before their values are checked.
#[derive(Default)]
struct RawConfig {
    version: Option<u32>,
    profile: Option<String>,
    preamble: Option<PathBuf>,
    include_dirs: Vec<PathBuf>,
    include_roots: Vec<PathBuf>,
    defines: Vec<String>,
    undefines: Vec<String>,
    ignore: Vec<String>,
    /// `[stages]`, `"glob" = "stage"` in the order written.
    stages: Vec<(String, String)>,
    werror: Option<bool>,
}

/// The keys of a `shadelab.toml`, as an unknown key's message lists them.
const KEYS: [&str; 10] = [
    "version",
    "profile",
    "preamble",
    "include_dirs",
    "include_roots",
    "defines",
    "undefines",
    "ignore",
    "stages",
    "werror",
];

type Entry<'a, 't> = (
    &'a toml::Spanned<DeString<'t>>,
    &'a toml::Spanned<DeValue<'t>>,
);

/// A table's entries in the order the file has them (the map is sorted).
fn written_order<'a, 't>(table: &'a DeTable<'t>) -> Vec<Entry<'a, 't>> {
    let mut entries: Vec<Entry<'a, 't>> = table.iter().collect();
    entries.sort_by_key(|(k, _)| k.span().start);
    entries
}

impl RawConfig {
    /// Reads the keys from toml's spanned tree by hand rather than through
    /// serde's derive, which the validator would otherwise build for this
    /// one struct (docs/BENCHMARKS.md, cold build). Each mistake is one
    /// error at its key (a wrong type at the value).
    fn read<'t>(
        text: &'t str,
        file: &Path,
    ) -> Result<(RawConfig, toml::Spanned<DeTable<'t>>), ConfigError> {
        let tree = crate::preset::error::parse_tree(text, file)?;
        let raw = RawConfig::from_table(tree.get_ref(), text, file)?;
        Ok((raw, tree))
    }

    fn from_table(table: &DeTable<'_>, text: &str, file: &Path) -> Result<RawConfig, ConfigError> {
        let error = |path: &[Seg], at: usize, kind: ErrorKind, message: String| {
            PresetError::new(file, render_path(path), line_col(text, at), kind, message)
        };
        let wrong = |path: &[Seg], value: &toml::Spanned<DeValue<'_>>, expected: &str| {
            error(
                path,
                value.span().start,
                ErrorKind::WrongType,
                format!(
                    "expected {expected}, found {}",
                    with_article(value.get_ref().type_str())
                ),
            )
        };
        let string = |path: &[Seg], value: &toml::Spanned<DeValue<'_>>| match value.get_ref() {
            DeValue::String(s) => Ok(s.to_string()),
            _ => Err(wrong(path, value, "a string")),
        };
        let strings = |name: &str, value: &toml::Spanned<DeValue<'_>>| {
            let DeValue::Array(items) = value.get_ref() else {
                return Err(wrong(
                    &[Seg::Key(name.into())],
                    value,
                    "an array of strings",
                ));
            };
            items
                .iter()
                .enumerate()
                .map(|(i, item)| string(&[Seg::Key(name.into()), Seg::Index(i)], item))
                .collect::<Result<Vec<String>, ConfigError>>()
        };
        let paths = |name: &str, value| {
            strings(name, value).map(|v| v.into_iter().map(PathBuf::from).collect())
        };
        let mut raw = RawConfig::default();
        for (key, value) in written_order(table) {
            let name: &str = key.get_ref();
            let at = [Seg::Key(name.into())];
            match name {
                "version" => {
                    let DeValue::Integer(n) = value.get_ref() else {
                        return Err(wrong(&at, value, "an integer"));
                    };
                    let n = u32::from_str_radix(n.as_str(), n.radix()).map_err(|_| {
                        error(
                            &at,
                            value.span().start,
                            ErrorKind::BadValue,
                            format!("`{}` is no GLSL version", n.as_str()),
                        )
                    })?;
                    raw.version = Some(n);
                }
                "profile" => raw.profile = Some(string(&at, value)?),
                "preamble" => raw.preamble = Some(string(&at, value)?.into()),
                "include_dirs" => raw.include_dirs = paths(name, value)?,
                "include_roots" => raw.include_roots = paths(name, value)?,
                "defines" => raw.defines = strings(name, value)?,
                "undefines" => raw.undefines = strings(name, value)?,
                "ignore" => raw.ignore = strings(name, value)?,
                "stages" => {
                    let DeValue::Table(stages) = value.get_ref() else {
                        return Err(wrong(&at, value, "a table of \"glob\" = \"stage\""));
                    };
                    for (glob, stage) in written_order(stages) {
                        let glob = glob.get_ref().to_string();
                        let at = [Seg::Key(name.into()), Seg::Key(glob.clone())];
                        raw.stages.push((glob, string(&at, stage)?));
                    }
                }
                "werror" => {
                    let DeValue::Boolean(b) = value.get_ref() else {
                        return Err(wrong(&at, value, "a boolean"));
                    };
                    raw.werror = Some(*b);
                }
                other => {
                    return Err(error(
                        &at,
                        key.span().start,
                        ErrorKind::UnknownKey,
                        format!(
                            "unknown key `{other}`, expected one of {}",
                            KEYS.map(|k| format!("`{k}`")).join(", ")
                        ),
                    ));
                }
            }
        }
        Ok(raw)
    }
}

/// One `shadelab.toml`, read.
#[derive(Debug)]
pub struct Project {
    /// The file itself.
    pub file: PathBuf,
    /// Its folder (absolute): what its paths and globs are relative to.
    pub dir: PathBuf,
    pub setup: Setup,
    /// `"glob" = "stage"` in the order written; the first match wins.
    stages: Vec<(Glob, Stage)>,
    ignore: Vec<Glob>,
}

impl Project {
    /// Reads and checks a `shadelab.toml`.
    pub fn load(file: &Path) -> Result<Project, ConfigError> {
        let file = &near(file);
        let text = source::read_source(file).map_err(|e| {
            PresetError::new(
                file,
                String::new(),
                (0, 0),
                ErrorKind::Io,
                format!("cannot read: {e}"),
            )
        })?;
        let dir = std::path::absolute(file)
            .ok()
            .and_then(|f| f.parent().map(Path::to_path_buf))
            .unwrap_or_default();
        Project::parse(&text, file, &dir)
    }

    /// A `shadelab.toml`'s text, its paths taken relative to `dir`.
    pub fn parse(text: &str, file: &Path, dir: &Path) -> Result<Project, ConfigError> {
        let (raw, tree) = RawConfig::read(text, file)?;
        // A value of the right type that is not allowed, at its key.
        let bad = |path: Vec<Seg>, message: String| {
            let span = locate_path(&tree, &path);
            PresetError::new(
                file,
                render_path(&path),
                line_col(text, span.start),
                ErrorKind::BadValue,
                message,
            )
        };
        let key = |k: &str| vec![Seg::Key(k.into())];
        let at_index = |k: &str, i: usize| vec![Seg::Key(k.into()), Seg::Index(i)];

        let profile = match raw.profile.as_deref() {
            None => None,
            Some(p) => Some(Profile::parse(p).ok_or_else(|| {
                bad(
                    key("profile"),
                    format!("`{p}` is not a profile; expected \"core\" or \"compatibility\""),
                )
            })?),
        };
        let version = match raw.version {
            None if profile.is_some() => {
                return Err(bad(
                    key("profile"),
                    "a profile needs a `version` (150 or 330)".into(),
                ));
            }
            None => None,
            Some(n) => Some(GlslVersion::new(n, profile).map_err(|e| bad(key("version"), e))?),
        };
        let mut defines = Vec::new();
        for (i, d) in raw.defines.iter().enumerate() {
            defines.push(Define::parse_set(d).map_err(|e| bad(at_index("defines", i), e))?);
        }
        for (i, d) in raw.undefines.iter().enumerate() {
            defines.push(Define::parse_unset(d).map_err(|e| bad(at_index("undefines", i), e))?);
        }
        let mut ignore = Vec::new();
        for (i, pattern) in raw.ignore.iter().enumerate() {
            ignore.push(glob(pattern).map_err(|e| bad(at_index("ignore", i), e))?);
        }
        let mut stages = Vec::new();
        for (pattern, word) in &raw.stages {
            let at = vec![Seg::Key("stages".into()), Seg::Key(pattern.clone())];
            let stage = Stage::from_short(word).ok_or_else(|| {
                bad(
                    at.clone(),
                    format!("`{word}` is not a stage; expected \"vert\", \"frag\" or \"geom\""),
                )
            })?;
            let matcher = glob(pattern).map_err(|e| bad(at, e))?;
            stages.push((matcher, stage));
        }
        // Paths it names are shown as the user gave the checked files:
        // relative to the current folder when they lie inside it.
        let base = near(dir);
        let within = |p: &PathBuf| base.join(p);
        Ok(Project {
            file: near(file),
            dir: dir.to_path_buf(),
            setup: Setup {
                prepend: Prepend {
                    version,
                    defines,
                    preamble: raw.preamble.as_ref().map(within),
                },
                search_dirs: raw.include_dirs.iter().map(within).collect(),
                include_roots: raw.include_roots.iter().map(within).collect(),
                werror: raw.werror.unwrap_or(false),
            },
            stages,
            ignore,
        })
    }

    /// `path` relative to this project's folder, when it lies inside it.
    fn relative(&self, path: &Path) -> Option<PathBuf> {
        let absolute = std::path::absolute(path).ok()?;
        absolute.strip_prefix(&self.dir).ok().map(Path::to_path_buf)
    }

    pub fn ignores(&self, path: &Path) -> bool {
        self.relative(path)
            .is_some_and(|rel| self.ignore.iter().any(|g| g.is_match(&rel)))
    }

    /// The stage a `stages` glob gives `path`.
    pub fn stage_by_glob(&self, path: &Path) -> Option<Stage> {
        let rel = self.relative(path)?;
        self.stages
            .iter()
            .find(|(m, _)| m.is_match(&rel))
            .map(|(_, s)| *s)
    }
}

/// `path` relative to the current folder when it lies inside it (what
/// diagnostics, GitHub annotations and SARIF want), else as it is.
fn near(path: &Path) -> PathBuf {
    std::env::current_dir()
        .ok()
        .and_then(|cwd| path.strip_prefix(cwd).ok().map(Path::to_path_buf))
        .unwrap_or_else(|| path.to_path_buf())
}

/// A glob as `ignore` and `stages` read it: without a `/` it matches a
/// file name in any folder (as in .gitignore); with one, the path from the
/// config's folder, where `*` stays within a folder and `**` spans them.
fn glob(pattern: &str) -> Result<Glob, String> {
    let anchored = if pattern.contains('/') {
        pattern.trim_start_matches('/').to_string()
    } else {
        format!("**/{pattern}")
    };
    Glob::new(&anchored).map_err(|e| format!("`{pattern}` is not a glob: {e}"))
}

/// The shader extensions whose files may say their stage in a comment.
const GLSL_EXTENSIONS: [&str; 10] = [
    "glsl", "vert", "frag", "geom", "vs", "fs", "gs", "vsh", "fsh", "gsh",
];

/// How many bytes of a file are read for a `// shadelab: stage=…` comment.
const STAGE_COMMENT_BYTES: u64 = 4096;

/// The stage a `// shadelab: stage=vert` line near the top of the file names.
pub fn stage_comment(path: &Path) -> Option<Stage> {
    let ext = path.extension()?.to_str()?;
    if !GLSL_EXTENSIONS.contains(&ext) {
        return None;
    }
    // Only a regular file is opened: a FIFO named x.glsl would never end.
    source::source_metadata(path).ok()?;
    let file = std::fs::File::open(path).ok()?;
    if !file.metadata().ok()?.is_file() {
        return None;
    }
    let mut head = Vec::new();
    file.take(STAGE_COMMENT_BYTES).read_to_end(&mut head).ok()?;
    let head = String::from_utf8_lossy(&head);
    head.lines().find_map(|line| {
        let rest = line.trim_start().strip_prefix("//")?.trim_start();
        let word = rest.strip_prefix("shadelab:")?.trim_start();
        Stage::from_short(word.strip_prefix("stage=")?.trim())
    })
}

/// The `shadelab.toml`s of the files checked, each read once.
#[derive(Default)]
pub struct Projects {
    /// Folder (absolute) → the nearest project at or above it.
    by_dir: HashMap<PathBuf, Option<Arc<Project>>>,
}

impl Projects {
    /// The project nearest above `file`, if any.
    pub fn for_file(&mut self, file: &Path) -> Result<Option<Arc<Project>>, ConfigError> {
        let Ok(absolute) = std::path::absolute(file) else {
            return Ok(None);
        };
        match absolute.parent() {
            Some(dir) => self.for_dir(dir),
            None => Ok(None),
        }
    }

    fn for_dir(&mut self, dir: &Path) -> Result<Option<Arc<Project>>, ConfigError> {
        if let Some(found) = self.by_dir.get(dir) {
            return Ok(found.clone());
        }
        let candidate = dir.join(FILE_NAME);
        let found = if candidate.is_file() {
            Some(Arc::new(Project::load(&candidate)?))
        } else {
            match dir.parent() {
                Some(parent) => self.for_dir(parent)?,
                None => None,
            }
        };
        self.by_dir.insert(dir.to_path_buf(), found.clone());
        Ok(found)
    }
}

/// The files to check under `paths`, as [`check::collect_files`] finds
/// them, with the project each belongs to: its `ignore` globs drop files
/// (named ones too), and a stage comes from `stage_override`, else a
/// `// shadelab: stage=` line, a `[stages]` glob, the extension.
pub struct Found {
    pub files: Vec<(PathBuf, Stage, Option<Arc<Project>>)>,
    pub warnings: Vec<String>,
    /// Files left out by `ignore` globs.
    pub ignored: usize,
}

pub fn collect_files(
    paths: &[PathBuf],
    stage_override: Option<Stage>,
    projects: &mut Projects,
) -> anyhow::Result<Found> {
    let projects = std::cell::RefCell::new(projects);
    // The first config error met inside the walk, which cannot return one.
    let config_error = std::cell::RefCell::new(None);
    let project_of = |path: &Path| match projects.borrow_mut().for_file(path) {
        Ok(p) => p,
        Err(e) => {
            config_error.borrow_mut().get_or_insert(e);
            None
        }
    };
    let ignored = std::cell::Cell::new(0usize);
    let is_ignored = |path: &Path, project: &Option<Arc<Project>>| {
        let yes = project.as_ref().is_some_and(|p| p.ignores(path));
        if yes {
            ignored.set(ignored.get() + 1);
        }
        yes
    };
    let stage_of = |path: &Path| {
        let project = project_of(path);
        if project.as_ref().is_some_and(|p| p.ignores(path)) {
            return None;
        }
        stage_comment(path)
            .or_else(|| project.as_ref().and_then(|p| p.stage_by_glob(path)))
            .or_else(|| Stage::from_path(path))
    };
    // Named files that a project ignores are not checked either (a
    // pre-commit hook passes every staged file).
    let named: Vec<PathBuf> = paths
        .iter()
        .filter(|p| p.is_dir() || !is_ignored(p, &project_of(p)))
        .cloned()
        .collect();
    let collected = check::collect_files_with(&named, stage_override, &stage_of);
    // A broken shadelab.toml is the error to report, even when it also
    // left a file without a stage.
    if let Some(e) = config_error.borrow_mut().take() {
        return Err(e.into());
    }
    let collected = collected?;
    let mut files = Vec::new();
    for (path, stage) in collected.files {
        let project = project_of(&path);
        // A --stage run still honours `ignore`.
        if !is_ignored(&path, &project) {
            files.push((path, stage, project));
        }
    }
    Ok(Found {
        files,
        warnings: collected.warnings,
        ignored: ignored.get(),
    })
}

/// The command line's setup over a project's: the command line's version,
/// profile and preamble win; its `-D`/`-U` come after the project's, which
/// lose any name the command line sets; its `-I` folders are searched first.
pub fn overlay(command_line: &Setup, project: &Setup) -> Setup {
    let named = |d: &Define| match d {
        Define::Set { name, .. } | Define::Unset(name) => name.clone(),
    };
    let overridden: Vec<String> = command_line.prepend.defines.iter().map(named).collect();
    let mut defines: Vec<Define> = project
        .prepend
        .defines
        .iter()
        .filter(|d| !overridden.contains(&named(d)))
        .cloned()
        .collect();
    defines.extend(command_line.prepend.defines.iter().cloned());
    Setup {
        prepend: Prepend {
            version: command_line.prepend.version.or(project.prepend.version),
            defines,
            preamble: command_line
                .prepend
                .preamble
                .clone()
                .or_else(|| project.prepend.preamble.clone()),
        },
        search_dirs: command_line
            .search_dirs
            .iter()
            .chain(&project.search_dirs)
            .cloned()
            .collect(),
        include_roots: command_line
            .include_roots
            .iter()
            .chain(&project.include_roots)
            .cloned()
            .collect(),
        werror: command_line.werror || project.werror,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Project, ConfigError> {
        Project::parse(text, Path::new("shadelab.toml"), Path::new("/proj"))
    }

    #[test]
    fn every_key_is_read_with_paths_from_the_configs_folder() {
        let p = parse(
            "version = 330\nprofile = \"core\"\npreamble = \"engine/pre.glsl\"\n\
             include_dirs = [\"engine/include\"]\ninclude_roots = [\"../shared\"]\n\
             defines = [\"SHADOWS\", \"TAPS=4\"]\nundefines = [\"DEBUG\"]\n\
             ignore = [\"include/**\", \"*.inc.glsl\"]\nwerror = true\n\
             [stages]\n\"shaders/*.glsl\" = \"vert\"\n\"*.glsl\" = \"frag\"\n",
        )
        .unwrap();
        let s = &p.setup;
        assert_eq!(
            s.prepend.version,
            Some(GlslVersion::new(330, Some(Profile::Core)).unwrap())
        );
        assert_eq!(
            s.prepend.preamble.as_deref(),
            Some(Path::new("/proj/engine/pre.glsl"))
        );
        assert_eq!(s.search_dirs, [PathBuf::from("/proj/engine/include")]);
        assert_eq!(s.include_roots, [PathBuf::from("/proj/../shared")]);
        assert_eq!(s.prepend.defines.len(), 3);
        assert!(s.werror);
        // Written order: the first glob that matches wins.
        assert_eq!(
            p.stage_by_glob(Path::new("/proj/shaders/a.glsl")),
            Some(Stage::Vertex)
        );
        assert_eq!(
            p.stage_by_glob(Path::new("/proj/shaders/deeper/a.glsl")),
            Some(Stage::Fragment)
        );
        assert_eq!(p.stage_by_glob(Path::new("/proj/a.vert")), None);
        assert!(p.ignores(Path::new("/proj/include/x.glsl")));
        assert!(p.ignores(Path::new("/proj/deep/a.inc.glsl")));
        assert!(!p.ignores(Path::new("/proj/shaders/include.glsl")));
        assert!(!p.ignores(Path::new("/elsewhere/include/x.glsl")));
    }

    #[test]
    fn mistakes_are_one_line_with_key_and_line() {
        let err = |text: &str| parse(text).unwrap_err().to_string();
        assert_eq!(
            err("version = 330\n[stages]\n\"*.glsl\" = \"fragment shader\"\n"),
            "shadelab.toml:3:12: stages.\"*.glsl\": `fragment shader` is not a stage; expected \"vert\", \"frag\" or \"geom\""
        );
        let e = err("\ndefines = [\"OK\", \"9BAD\"]\n");
        assert!(e.starts_with("shadelab.toml:2:"), "{e}");
        assert!(e.contains("defines[1]"), "{e}");
        let e = err("version = 120\n");
        assert!(e.starts_with("shadelab.toml:1:11: version:"), "{e}");
        let e = err("versoin = 330\n");
        assert!(e.contains("unknown key `versoin`"), "{e}");
        assert!(e.starts_with("shadelab.toml:1:"), "{e}");
        let e = err("include_dirs = \"engine\"\n");
        assert!(e.contains("include_dirs"), "{e}");
        let e = err("profile = \"core\"\n");
        assert!(e.contains("profile: a profile needs a `version`"), "{e}");
        let e = err("ignore = [\"a[\"]\n");
        assert!(e.contains("ignore[0]"), "{e}");
        // Wrong types, at the value, in TOML's words.
        assert_eq!(
            err("werror = \"yes\"\n"),
            "shadelab.toml:1:10: werror: expected a boolean, found a string"
        );
        assert_eq!(
            err("\ndefines = [\"A\", 2]\n"),
            "shadelab.toml:2:17: defines[1]: expected a string, found an integer"
        );
        let e = err("stages = \"frag\"\n");
        assert!(
            e.starts_with("shadelab.toml:1:10: stages: expected a table"),
            "{e}"
        );
        let e = err("version = -330\n");
        assert!(e.starts_with("shadelab.toml:1:11: version:"), "{e}");
        for e in [
            err("version = 330\n[stages]\n\"*.glsl\" = \"fragment shader\"\n"),
            err("version = = 1"),
        ] {
            assert_eq!(e.lines().count(), 1, "{e}");
        }
    }

    #[test]
    fn the_command_line_wins() {
        let project =
            parse("version = 150\ndefines = [\"A=1\", \"B=2\"]\ninclude_dirs = [\"inc\"]\n")
                .unwrap()
                .setup;
        let command_line = Setup {
            prepend: Prepend {
                version: Some(GlslVersion::new(330, None).unwrap()),
                defines: vec![Define::parse_set("A=5").unwrap()],
                preamble: None,
            },
            search_dirs: vec!["cli".into()],
            ..Setup::default()
        };
        let s = overlay(&command_line, &project);
        assert_eq!(s.prepend.version.map(|v| v.number), Some(330));
        assert_eq!(
            s.prepend.defines,
            [
                Define::parse_set("B=2").unwrap(),
                Define::parse_set("A=5").unwrap()
            ]
        );
        assert_eq!(
            s.search_dirs,
            [PathBuf::from("cli"), PathBuf::from("/proj/inc")]
        );
    }

    #[test]
    fn a_stage_comment_names_the_stage() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("sky.glsl");
        std::fs::write(
            &file,
            "// Sky dome.\n// shadelab: stage=vert\nvoid main(){}\n",
        )
        .unwrap();
        assert_eq!(stage_comment(&file), Some(Stage::Vertex));
        std::fs::write(&file, "void main(){}\n").unwrap();
        assert_eq!(stage_comment(&file), None);
        let other = dir.path().join("notes.txt");
        std::fs::write(&other, "// shadelab: stage=vert\n").unwrap();
        assert_eq!(stage_comment(&other), None);
    }
}

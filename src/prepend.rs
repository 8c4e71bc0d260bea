//! What `check` puts before a shader's own lines, as an engine does at run
//! time: a `#version` for files without one (`--glsl-version`), `-D`/`-U`
//! definitions and an engine's preamble (`--preamble`).
//!
//! The result is one [`Expanded`] whose source map still sends every line
//! to the file that holds it, so diagnostics land on the user's own lines;
//! the definitions and a made-up `#version` live in a file of their own,
//! [`COMMAND_LINE`].

use std::path::{Path, PathBuf};

use crate::diag::{Diagnostic, Location, Origin, Severity};
use crate::glsl::source::{Expanded, FileId, LineOrigin, SourceFile, SourceMap};
use crate::glsl::token::{self, Kind};

/// The file name that lines from the command line (and `shadelab.toml`) carry.
pub const COMMAND_LINE: &str = "<command line>";

/// A `-D NAME[=VALUE]` or a `-U NAME`, in the order given.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Define {
    Set { name: String, value: Option<String> },
    Unset(String),
}

impl Define {
    /// `-D`'s argument: `NAME` (defined as 1, as glslangValidator and cc do)
    /// or `NAME=VALUE`.
    pub fn parse_set(arg: &str) -> Result<Define, String> {
        let (name, value) = match arg.split_once('=') {
            Some((n, v)) => (n, Some(v.to_string())),
            None => (arg, None),
        };
        check_macro_name(name)?;
        if value.as_deref().is_some_and(|v| v.contains(['\n', '\r'])) {
            return Err(format!("-D {name}: a value cannot span lines"));
        }
        // A trailing `\` would join the next line to the definition and an
        // open `/*` would comment out what follows: the user's own lines.
        if value
            .as_deref()
            .is_some_and(|v| v.trim_end().ends_with('\\') || v.contains("/*"))
        {
            return Err(format!(
                "-D {name}: a value cannot end in `\\` or open a `/*` comment"
            ));
        }
        Ok(Define::Set {
            name: name.to_string(),
            value,
        })
    }

    /// `-U`'s argument: a macro name.
    pub fn parse_unset(arg: &str) -> Result<Define, String> {
        check_macro_name(arg)?;
        Ok(Define::Unset(arg.to_string()))
    }

    fn directive(&self) -> String {
        match self {
            Define::Set { name, value: None } => format!("#define {name} 1"),
            Define::Set {
                name,
                value: Some(v),
            } => format!("#define {name} {v}"),
            Define::Unset(name) => format!("#undef {name}"),
        }
    }
}

fn check_macro_name(name: &str) -> Result<(), String> {
    let mut chars = name.chars();
    let starts_well = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    if starts_well && chars.all(|c| c.is_ascii_alphanumeric() || c == '_') {
        Ok(())
    } else {
        Err(format!(
            "`{name}` is not a macro name (letters, digits and _, not starting with a digit)"
        ))
    }
}

/// The profile word of a `#version` line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    Core,
    Compatibility,
}

impl Profile {
    pub fn parse(s: &str) -> Option<Profile> {
        match s {
            "core" => Some(Profile::Core),
            "compatibility" => Some(Profile::Compatibility),
            _ => None,
        }
    }
}

/// The `#version` for files that lack one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GlslVersion {
    pub number: u32,
    pub profile: Option<Profile>,
}

/// The versions `--glsl-version` takes: those GL 3.3 drivers compile.
pub const GLSL_VERSIONS: [u32; 4] = [130, 140, 150, 330];

impl GlslVersion {
    /// `130|140|150|330` with an optional profile; profiles exist from 1.50 on.
    pub fn new(number: u32, profile: Option<Profile>) -> Result<GlslVersion, String> {
        if !GLSL_VERSIONS.contains(&number) {
            return Err(format!(
                "GLSL version {number}: expected one of 130, 140, 150, 330"
            ));
        }
        if profile.is_some() && number < 150 {
            return Err(format!(
                "GLSL {number} has no profiles (they start at 150); leave the profile out"
            ));
        }
        Ok(GlslVersion { number, profile })
    }

    fn directive(self) -> String {
        match self.profile {
            None => format!("#version {}", self.number),
            Some(Profile::Core) => format!("#version {} core", self.number),
            Some(Profile::Compatibility) => format!("#version {} compatibility", self.number),
        }
    }
}

/// Everything put before a file's own lines.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Prepend {
    pub version: Option<GlslVersion>,
    pub defines: Vec<Define>,
    pub preamble: Option<PathBuf>,
}

impl Prepend {
    pub fn is_empty(&self) -> bool {
        self.version.is_none() && self.defines.is_empty() && self.preamble.is_none()
    }
}

/// The lines of one expanded text with their origins, and the index of
/// its `#version` line when that is its first token.
struct Part {
    lines: Vec<(String, LineOrigin)>,
    version: Option<usize>,
}

impl Part {
    /// `expanded`'s lines, with file ids moved up by `offset`.
    fn of(expanded: &Expanded, offset: FileId) -> Part {
        let lines = expanded
            .text
            .lines()
            .zip(expanded.map.origins())
            .map(|(text, o)| {
                (
                    text.to_string(),
                    LineOrigin {
                        file: o.file + offset,
                        line: o.line,
                    },
                )
            })
            .collect();
        Part {
            lines,
            version: version_line(&expanded.text),
        }
    }
}

/// The 0-based line of `#version` when it is the text's first token (the
/// only place it counts).
fn version_line(text: &str) -> Option<usize> {
    let tokens = token::tokenize(text);
    let mut code = tokens.iter().filter(|t| !t.is_trivia());
    let hash = code.next()?;
    let name = code.next()?;
    let is_version = hash.directive
        && hash.text(text) == "#"
        && name.kind == Kind::Ident
        && name.text(text) == "version"
        && name.line == hash.line;
    is_version.then(|| hash.line as usize - 1)
}

/// `user` with `prepend` put before its lines: the first `#version` (the
/// user's, else the preamble's, else `prepend.version`) first, then the
/// definitions, the preamble and the user's lines. The notes say which
/// `#version` gave way to which.
///
/// The user's file stays `files[0]`; the preamble's files, then
/// [`COMMAND_LINE`], follow its own.
pub fn apply(
    user: Expanded,
    preamble: Option<Expanded>,
    prepend: &Prepend,
) -> (Expanded, Vec<Diagnostic>) {
    let mut notes = Vec::new();
    let user_part = Part::of(&user, 0);
    let mut files = user.files;
    let mut included_from = user.included_from;
    let preamble_part = preamble.map(|p| {
        let offset = files.len();
        let part = Part::of(&p, offset);
        files.extend(p.files);
        included_from.extend(
            p.included_from
                .into_iter()
                .map(|from| from.map(|(f, line)| (f + offset, line))),
        );
        part
    });
    let command_line = files.len();
    let mut command_lines: Vec<String> = Vec::new();
    let mut out: Vec<(String, LineOrigin)> = Vec::new();
    let mut push_command_line = |out: &mut Vec<(String, LineOrigin)>, text: String| {
        command_lines.push(text.clone());
        out.push((
            text,
            LineOrigin {
                file: command_line,
                line: command_lines.len() as u32,
            },
        ));
    };

    // Which part's `#version` leads: the user's own wins.
    let user_version = user_part.version;
    let preamble_version = preamble_part.as_ref().and_then(|p| p.version);
    let user_version_at = user_version.map(|i| {
        let o = user_part.lines[i].1;
        Location {
            file: files[o.file].path.clone(),
            line: o.line,
            column: 1,
        }
    });
    let (mut user_rest, mut preamble_rest): (&[_], &[_]) = (
        &user_part.lines,
        preamble_part.as_ref().map_or(&[][..], |p| &p.lines),
    );
    let mut blank_preamble_version = None;
    if let Some(i) = user_version {
        out.extend_from_slice(&user_part.lines[..=i]);
        user_rest = &user_part.lines[i + 1..];
        let at = user_version_at.clone();
        if let Some(v) = prepend.version {
            notes.push(version_note(
                format!(
                    "this file's #version wins over `{}` given for files without one",
                    v.directive()
                ),
                at.clone(),
            ));
        }
        if let Some(j) = preamble_version {
            blank_preamble_version = Some(j);
            notes.push(version_note(
                "this file's #version wins over the preamble's, which is left out".into(),
                at,
            ));
        }
    } else if let (Some(j), Some(p)) = (preamble_version, &preamble_part) {
        out.extend_from_slice(&p.lines[..=j]);
        preamble_rest = &p.lines[j + 1..];
    } else if let Some(v) = prepend.version {
        push_command_line(&mut out, v.directive());
    }
    for d in &prepend.defines {
        push_command_line(&mut out, d.directive());
    }
    for (index, (text, origin)) in preamble_rest.iter().enumerate() {
        // A blank keeps the line (and the map) where the preamble's
        // overruled `#version` was.
        let overruled = blank_preamble_version == Some(index);
        out.push((
            if overruled {
                String::new()
            } else {
                text.clone()
            },
            *origin,
        ));
    }
    out.extend_from_slice(user_rest);

    if !command_lines.is_empty() {
        files.push(SourceFile {
            path: PathBuf::from(COMMAND_LINE),
            text: command_lines.join("\n") + "\n",
        });
        included_from.push(None);
    }
    let mut text = String::with_capacity(out.iter().map(|(t, _)| t.len() + 1).sum());
    for (line, _) in &out {
        text.push_str(line);
        text.push('\n');
    }
    let map = SourceMap::from_origins(out.into_iter().map(|(_, o)| o).collect());
    (
        Expanded {
            files,
            text,
            map,
            included_from,
        },
        notes,
    )
}

fn version_note(message: String, at: Option<Location>) -> Diagnostic {
    let d = Diagnostic::new(Severity::Note, Origin::Options, message);
    match at {
        Some(at) => d.at(at),
        None => d,
    }
}

/// Says where a diagnostic is when it lies in the preamble (or a file it
/// includes) or in the command-line lines, since neither is the checked file.
pub fn mark_prepended(d: &mut Diagnostic, preamble_files: &[PathBuf], checked: &Path) {
    let Some(loc) = &d.location else { return };
    if preamble_files.contains(&loc.file) {
        d.message = format!(
            "{} (in the preamble, put before {})",
            d.message,
            checked.display()
        );
    } else if loc.file == Path::new(COMMAND_LINE) {
        d.message = format!("{} (in the -D/-U definitions)", d.message);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::glsl::source::{MemoryLoader, expand};

    fn expanded(path: &str, text: &str) -> Expanded {
        let mut loader = MemoryLoader::default().with(path, text);
        expand(Path::new(path), &mut loader).unwrap()
    }

    /// (file, line) of every line of the combined text.
    fn origins(e: &Expanded) -> Vec<(String, u32)> {
        e.map
            .origins()
            .iter()
            .map(|o| (e.files[o.file].path.display().to_string(), o.line))
            .collect()
    }

    #[test]
    fn a_version_and_defines_go_before_the_users_lines() {
        let prepend = Prepend {
            version: Some(GlslVersion::new(330, Some(Profile::Core)).unwrap()),
            defines: vec![
                Define::parse_set("SHADOWS").unwrap(),
                Define::parse_set("TAPS=4").unwrap(),
                Define::parse_unset("DEBUG").unwrap(),
            ],
            preamble: None,
        };
        let (e, notes) = apply(
            expanded("a.frag", "out vec4 c;\nvoid main(){}\n"),
            None,
            &prepend,
        );
        assert!(notes.is_empty());
        assert_eq!(
            e.text,
            "#version 330 core\n#define SHADOWS 1\n#define TAPS 4\n#undef DEBUG\nout vec4 c;\nvoid main(){}\n"
        );
        assert_eq!(
            origins(&e),
            [
                ("<command line>".to_string(), 1),
                ("<command line>".into(), 2),
                ("<command line>".into(), 3),
                ("<command line>".into(), 4),
                ("a.frag".into(), 1),
                ("a.frag".into(), 2),
            ]
        );
        assert_eq!(e.files[0].path, Path::new("a.frag"));
    }

    #[test]
    fn the_users_version_stays_first_and_wins_with_a_note() {
        let prepend = Prepend {
            version: Some(GlslVersion::new(150, None).unwrap()),
            defines: vec![Define::parse_set("X=2").unwrap()],
            preamble: None,
        };
        let (e, notes) = apply(
            expanded("a.frag", "// header\n#version 330 core\nvoid main(){}\n"),
            None,
            &prepend,
        );
        assert_eq!(
            e.text,
            "// header\n#version 330 core\n#define X 2\nvoid main(){}\n"
        );
        assert_eq!(
            origins(&e),
            [
                ("a.frag".to_string(), 1),
                ("a.frag".into(), 2),
                ("<command line>".into(), 1),
                ("a.frag".into(), 3),
            ]
        );
        assert_eq!(notes.len(), 1);
        assert_eq!(notes[0].severity, Severity::Note);
        assert_eq!(notes[0].line(), Some(2));
        assert!(
            notes[0].message.contains("#version 150"),
            "{}",
            notes[0].message
        );
    }

    #[test]
    fn a_preamble_keeps_its_own_lines_and_its_version_leads() {
        let preamble = expanded(
            "engine/pre.glsl",
            "#version 330 core\nuniform float time;\n",
        );
        let prepend = Prepend {
            defines: vec![Define::parse_set("Q").unwrap()],
            preamble: Some("engine/pre.glsl".into()),
            ..Prepend::default()
        };
        let (e, _) = apply(
            expanded("a.frag", "void main(){}\n"),
            Some(preamble),
            &prepend,
        );
        assert_eq!(
            e.text,
            "#version 330 core\n#define Q 1\nuniform float time;\nvoid main(){}\n"
        );
        assert_eq!(
            origins(&e),
            [
                ("engine/pre.glsl".to_string(), 1),
                ("<command line>".into(), 1),
                ("engine/pre.glsl".into(), 2),
                ("a.frag".into(), 1),
            ]
        );
    }

    #[test]
    fn a_users_version_blanks_the_preambles() {
        let preamble = expanded("pre.glsl", "#version 150\nfloat k;\n");
        let (e, notes) = apply(
            expanded("a.frag", "#version 330\nvoid main(){}\n"),
            Some(preamble),
            &Prepend::default(),
        );
        assert_eq!(e.text, "#version 330\n\nfloat k;\nvoid main(){}\n");
        assert_eq!(e.map.origins()[1].line, 1);
        assert_eq!(notes.len(), 1);
    }

    #[test]
    fn bad_names_and_versions_are_refused() {
        assert!(Define::parse_set("1X").is_err());
        assert!(Define::parse_set("=3").is_err());
        assert!(Define::parse_unset("A-B").is_err());
        assert!(Define::parse_set("A=1 \\").is_err());
        assert!(Define::parse_set("A=/* x").is_err());
        assert!(Define::parse_set("A=x // y").is_ok());
        assert_eq!(
            Define::parse_set("A=").unwrap(),
            Define::Set {
                name: "A".into(),
                value: Some(String::new())
            }
        );
        assert!(GlslVersion::new(120, None).is_err());
        assert!(GlslVersion::new(140, Some(Profile::Core)).is_err());
    }

    #[test]
    fn version_counts_only_as_the_first_token() {
        assert_eq!(version_line("/* a */\n  #version 330\n"), Some(1));
        assert_eq!(version_line("#define A\n#version 330\n"), None);
        assert_eq!(version_line("void main(){}\n"), None);
    }
}

//! `PresetError`, and how a byte span in the preset's text becomes a key
//! path (`materials.gold.roughness`) and a line and column.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// What kind of mistake a [`PresetError`] reports.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ErrorKind {
    /// The preset file could not be read.
    Io,
    /// The text is not valid TOML.
    Syntax,
    /// A key the format does not have (a typo, usually).
    UnknownKey,
    /// A value of the wrong type (`distance = "far"`).
    WrongType,
    /// A required key is absent (`name`, a pass's `kind`, an object's `shape`).
    MissingKey,
    /// A value of the right type that is not allowed: an unknown enum value
    /// (`kind = "forwrd"`), a number out of range, keys that contradict.
    BadValue,
    /// An array with the wrong number of elements (`target = [0, 1]`).
    BadLength,
    /// A referenced file does not exist (or is not a file). Holds the
    /// resolved absolute path.
    MissingFile(PathBuf),
    /// An object or the grid names a material that `[materials]` lacks.
    /// Holds the name.
    UnknownMaterial(String),
}

/// One error in a preset, at its file, key path, line and column.
///
/// Displays as one line:
/// `presets/pbr.toml:12:9: materials.gold.roughness: expected a number, found a string`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct PresetError {
    /// The preset file, as given to `load` / `parse`.
    pub file: PathBuf,
    /// Dotted key path (`pass[1].fragment`); empty for the whole document
    /// (syntax and I/O errors).
    pub key: String,
    /// 1-based; 0 when there is no position (I/O errors).
    pub line: usize,
    /// 1-based, in characters; 0 when there is no position.
    pub column: usize,
    pub kind: ErrorKind,
    /// What is wrong, without the location.
    pub message: String,
}

impl fmt::Display for PresetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:", self.file.display())?;
        if self.line > 0 {
            write!(f, "{}:{}:", self.line, self.column)?;
        }
        if !self.key.is_empty() {
            write!(f, " {}:", self.key)?;
        }
        write!(f, " {}", self.message)
    }
}

impl PresetError {
    pub(crate) fn new(
        file: &Path,
        key: String,
        (line, column): (usize, usize),
        kind: ErrorKind,
        message: impl Into<String>,
    ) -> Self {
        let message: String = message.into();
        PresetError {
            file: file.to_path_buf(),
            key,
            line,
            column,
            kind,
            // Display promises one line.
            message: message.replace(['\r', '\n'], " "),
        }
    }
}

/// One step of a key path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Seg {
    Key(String),
    Index(usize),
}

impl From<&str> for Seg {
    fn from(s: &str) -> Self {
        Seg::Key(s.to_string())
    }
}

impl From<usize> for Seg {
    fn from(i: usize) -> Self {
        Seg::Index(i)
    }
}

/// Builds a key path from keys and indices: `key_path!["pass", 1, "fragment"]`.
macro_rules! key_path {
    ($($seg:expr),* $(,)?) => {
        [$($crate::preset::error::Seg::from($seg)),*]
    };
}
pub(crate) use key_path;

/// `materials.gold.roughness`, `pass[1].fragment`, `materials."gold leaf"`.
pub(crate) fn render_path(path: &[Seg]) -> String {
    let mut out = String::new();
    for seg in path {
        match seg {
            Seg::Index(i) => {
                out.push('[');
                out.push_str(&i.to_string());
                out.push(']');
            }
            Seg::Key(k) => {
                if !out.is_empty() {
                    out.push('.');
                }
                let bare = !k.is_empty()
                    && k.chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
                if bare {
                    out.push_str(k);
                } else {
                    out.push('"');
                    for c in k.chars() {
                        match c {
                            '"' => out.push_str("\\\""),
                            '\\' => out.push_str("\\\\"),
                            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
                            c => out.push(c),
                        }
                    }
                    out.push('"');
                }
            }
        }
    }
    out
}

/// 1-based line and column (in characters) of a byte offset.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut off = offset.min(text.len());
    while !text.is_char_boundary(off) {
        off -= 1;
    }
    let before = &text[..off];
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

/// The key path of the smallest key or value whose span holds `span`,
/// and the TOML type of the value when its span is exactly `span`.
pub(crate) fn locate_span(
    root: &Spanned<DeTable<'_>>,
    span: &Range<usize>,
) -> (Vec<Seg>, Option<&'static str>) {
    struct Best {
        len: usize,
        path: Vec<Seg>,
        found: Option<&'static str>,
    }
    fn consider(
        best: &mut Best,
        candidate: Range<usize>,
        path: &[Seg],
        found: Option<&'static str>,
        span: &Range<usize>,
    ) {
        if candidate.start <= span.start && span.end <= candidate.end {
            let len = candidate.end - candidate.start;
            if len < best.len || (len == best.len && path.len() > best.path.len()) {
                best.len = len;
                best.path = path.to_vec();
                best.found = if candidate == *span { found } else { None };
            }
        }
    }
    fn walk_value(
        best: &mut Best,
        value: &Spanned<DeValue<'_>>,
        path: &mut Vec<Seg>,
        span: &Range<usize>,
    ) {
        match value.get_ref() {
            DeValue::Table(table) => walk_table(best, table, path, span),
            DeValue::Array(array) => {
                for (i, item) in array.iter().enumerate() {
                    path.push(Seg::Index(i));
                    consider(
                        best,
                        item.span(),
                        path,
                        Some(item.get_ref().type_str()),
                        span,
                    );
                    walk_value(best, item, path, span);
                    path.pop();
                }
            }
            _ => {}
        }
    }
    fn walk_table(best: &mut Best, table: &DeTable<'_>, path: &mut Vec<Seg>, span: &Range<usize>) {
        for (key, value) in table {
            path.push(Seg::Key(key.get_ref().to_string()));
            consider(best, key.span(), path, None, span);
            consider(
                best,
                value.span(),
                path,
                Some(value.get_ref().type_str()),
                span,
            );
            walk_value(best, value, path, span);
            path.pop();
        }
    }

    let mut best = Best {
        len: usize::MAX,
        path: Vec::new(),
        found: None,
    };
    consider(&mut best, root.span(), &[], Some("table"), span);
    walk_table(&mut best, root.get_ref(), &mut Vec::new(), span);
    (best.path, best.found)
}

/// The span of the value at `path`, or of its nearest ancestor that exists.
pub(crate) fn locate_path(root: &Spanned<DeTable<'_>>, path: &[Seg]) -> Range<usize> {
    let mut span = root.span();
    let mut table = Some(root.get_ref());
    let mut array = None;
    for seg in path {
        let next: Option<&Spanned<DeValue<'_>>> = match seg {
            Seg::Key(k) => table.and_then(|t| t.get(k.as_str())),
            Seg::Index(i) => array.and_then(|a: &toml::de::DeArray<'_>| a.get(*i)),
        };
        let Some(next) = next else { break };
        span = next.span();
        table = next.get_ref().as_table();
        array = next.get_ref().as_array();
    }
    span
}

/// `a string`, `an integer`... for a TOML type name.
pub(crate) fn with_article(type_name: &str) -> String {
    let starts_with_vowel = type_name.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {type_name}", if starts_with_vowel { "an" } else { "a" })
}

/// serde's "unexpected" (`string "x"`, `integer `3``, `sequence`) as a noun.
fn found_from_serde(unexpected: &str) -> String {
    let word = |w: &str| unexpected == w || unexpected.starts_with(&format!("{w} "));
    if word("string") {
        "a string".into()
    } else if word("integer") {
        "an integer".into()
    } else if word("floating point") {
        "a float".into()
    } else if word("boolean") {
        "a boolean".into()
    } else if word("sequence") {
        "an array".into()
    } else if word("map") {
        "a table".into()
    } else {
        unexpected.to_string()
    }
}

/// serde's expectations in TOML words.
fn toml_words(expected: &str) -> String {
    match expected {
        "a sequence" => "an array".into(),
        "a map" => "a table".into(),
        other => other.to_string(),
    }
}

/// Reads serde's standard messages. Returns the kind, our message, and the
/// key to append to the path (for a missing key, the key itself).
pub(crate) fn describe_de_message(
    message: &str,
    found: Option<&str>,
) -> (ErrorKind, String, Option<String>) {
    let found_noun = |unexpected: &str| match found {
        Some(t) => with_article(t),
        None => found_from_serde(unexpected),
    };
    if let Some(rest) = message.strip_prefix("unknown field `")
        && let Some((name, tail)) = rest.split_once('`')
    {
        let tail = tail.trim_start_matches(',').trim_start();
        let msg = if tail.is_empty() {
            format!("unknown key `{name}`")
        } else {
            format!("unknown key `{name}`, {tail}")
        };
        return (ErrorKind::UnknownKey, msg, None);
    }
    if message.starts_with("unknown variant `") {
        let msg = message
            .replacen("unknown variant", "unknown value", 1)
            .replace('`', "\"");
        return (ErrorKind::BadValue, msg, None);
    }
    if let Some(rest) = message.strip_prefix("missing field `")
        && let Some((name, _)) = rest.split_once('`')
    {
        return (
            ErrorKind::MissingKey,
            format!("missing key `{name}`"),
            Some(name.to_string()),
        );
    }
    if let Some(rest) = message.strip_prefix("invalid type: ")
        && let Some(at) = rest.rfind(", expected ")
    {
        let (unexpected, expected) = (&rest[..at], &rest[at + ", expected ".len()..]);
        let msg = format!(
            "expected {}, found {}",
            toml_words(expected),
            found_noun(unexpected)
        );
        return (ErrorKind::WrongType, msg, None);
    }
    if let Some(rest) = message.strip_prefix("invalid length ")
        && let Some((n, expected)) = rest.split_once(", expected ")
    {
        let found = match n {
            "0" => "an empty array".to_string(),
            "1" => "1 number".to_string(),
            n => format!("{n} numbers"),
        };
        return (
            ErrorKind::BadLength,
            format!("expected {expected}, found {found}"),
            None,
        );
    }
    if let Some(rest) = message.strip_prefix("invalid value: ")
        && let Some(at) = rest.rfind(", expected ")
    {
        let (unexpected, expected) = (&rest[..at], &rest[at + ", expected ".len()..]);
        let unexpected = unexpected
            .replacen("floating point", "float", 1)
            .replace('`', "");
        return (
            ErrorKind::BadValue,
            format!("expected {expected}, found {unexpected}"),
            None,
        );
    }
    // toml's own words for a non-string where a name (`kind`, `shape`) goes.
    if message == "wanted string or table" {
        let msg = format!("expected a string, found {}", found_noun("value"));
        return (ErrorKind::WrongType, msg, None);
    }
    (ErrorKind::BadValue, message.to_string(), None)
}

/// A TOML text's spanned tree, or its syntax error at line and column: the
/// first step of reading a preset and a `shadelab.toml`.
pub(crate) fn parse_tree<'t>(
    text: &'t str,
    file: &Path,
) -> Result<Spanned<DeTable<'t>>, PresetError> {
    DeTable::parse(text).map_err(|e| {
        let at = e.span().map_or(0, |s| s.start);
        PresetError::new(
            file,
            String::new(),
            line_col(text, at),
            ErrorKind::Syntax,
            e.message(),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_render_like_toml_keys() {
        assert_eq!(
            render_path(&key_path!["materials", "gold", "roughness"]),
            "materials.gold.roughness"
        );
        assert_eq!(
            render_path(&key_path!["pass", 1, "fragment"]),
            "pass[1].fragment"
        );
        assert_eq!(
            render_path(&key_path!["materials", "gold leaf"]),
            "materials.\"gold leaf\""
        );
        assert_eq!(render_path(&key_path!["a\"b"]), "\"a\\\"b\"");
        assert_eq!(render_path(&[]), "");
    }

    #[test]
    fn lines_and_columns_are_one_based_characters() {
        let text = "a = 1\nbé = 2\r\nc = 3";
        assert_eq!(line_col(text, 0), (1, 1));
        assert_eq!(line_col(text, 6), (2, 1));
        // 'é' is two bytes but one column.
        assert_eq!(line_col(text, 6 + "bé ".len()), (2, 4));
        assert_eq!(line_col(text, text.len()), (3, 6));
        // Past the end and inside a character: clamped, no panic.
        assert_eq!(line_col(text, 10_000), (3, 6));
        assert_eq!(line_col(text, 8), (2, 2));
    }

    #[test]
    fn serde_messages_become_toml_words() {
        let (k, m, _) = describe_de_message("invalid type: string \"x\", expected a number", None);
        assert_eq!(
            (k, m.as_str()),
            (ErrorKind::WrongType, "expected a number, found a string")
        );
        let (_, m, _) =
            describe_de_message("invalid type: map, expected a sequence", Some("table"));
        assert_eq!(m, "expected an array, found a table");
        let (_, m, _) = describe_de_message(
            "invalid type: integer `3`, expected a string",
            Some("integer"),
        );
        assert_eq!(m, "expected a string, found an integer");
        let (k, m, _) = describe_de_message(
            "unknown variant `forwrd`, expected one of `shadow`, `sky`, `forward`",
            None,
        );
        assert_eq!(k, ErrorKind::BadValue);
        assert_eq!(
            m,
            "unknown value \"forwrd\", expected one of \"shadow\", \"sky\", \"forward\""
        );
        let (k, m, extra) = describe_de_message("missing field `kind`", None);
        assert_eq!(
            (k, m.as_str(), extra.as_deref()),
            (ErrorKind::MissingKey, "missing key `kind`", Some("kind"))
        );
        let (k, m, _) =
            describe_de_message("unknown field `distnce`, expected `distance` or `v`", None);
        assert_eq!(
            (k, m.as_str()),
            (
                ErrorKind::UnknownKey,
                "unknown key `distnce`, expected `distance` or `v`"
            )
        );
        let (k, m, _) =
            describe_de_message("invalid length 2, expected an array of 3 numbers", None);
        assert_eq!(
            (k, m.as_str()),
            (
                ErrorKind::BadLength,
                "expected an array of 3 numbers, found 2 numbers"
            )
        );
        let (k, m, _) = describe_de_message(
            "invalid value: floating point `inf`, expected a finite number",
            None,
        );
        assert_eq!(
            (k, m.as_str()),
            (
                ErrorKind::BadValue,
                "expected a finite number, found float inf"
            )
        );
        let (k, m, _) = describe_de_message("wanted string or table", Some("integer"));
        assert_eq!(
            (k, m.as_str()),
            (ErrorKind::WrongType, "expected a string, found an integer")
        );
        let (k, m, _) = describe_de_message("something else", None);
        assert_eq!((k, m.as_str()), (ErrorKind::BadValue, "something else"));
    }

    #[test]
    fn spans_map_to_the_innermost_key() {
        let text = "name = \"a\"\n[camera]\ndistance = 5\n[[pass]]\nkind = \"sky\"\n[[pass]]\nkind = 3\nv = [1, \"x\"]\n";
        let tree = DeTable::parse(text).unwrap();
        let at = |needle: &str| {
            let start = text.find(needle).unwrap();
            locate_span(&tree, &(start..start + needle.len()))
        };
        assert_eq!(render_path(&at("distance").0), "camera.distance");
        let (p, found) = at("3");
        assert_eq!(
            (render_path(&p).as_str(), found),
            ("pass[1].kind", Some("integer"))
        );
        assert_eq!(render_path(&at("\"x\"").0), "pass[1].v[1]");
        assert_eq!(locate_span(&tree, &(0..0)).0, Vec::<Seg>::new());
        let span = locate_path(&tree, &key_path!["pass", 1, "v"]);
        assert_eq!(&text[span], "[1, \"x\"]");
        // A key that is absent: its nearest ancestor (the [[pass]] header).
        let span = locate_path(&tree, &key_path!["pass", 0, "fragment"]);
        assert_eq!(&text[span], "[[pass]]");
    }
}

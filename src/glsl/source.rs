//! Loading shader files and expanding `#include "relative/path"`.
//!
//! Neither naga nor the GL driver understands `#include`, so both are given the
//! expanded text, and every diagnostic they produce comes back through the
//! [`SourceMap`] to the file and line the user actually wrote.

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

use super::preprocess::LineConditions;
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

    /// A map from the origin of each expanded line, in order.
    pub fn from_origins(lines: Vec<LineOrigin>) -> Self {
        SourceMap { lines }
    }

    /// The origin of every expanded line, in order.
    pub fn origins(&self) -> &[LineOrigin] {
        &self.lines
    }
}

/// A shader after include expansion.
#[derive(Debug, Clone)]
pub struct Expanded {
    /// The root file first, then every included file in first-use order.
    pub files: Vec<SourceFile>,
    pub text: String,
    pub map: SourceMap,
    /// `included_from[i]`: the file and line of the `#include` that first
    /// brought in `files[i]` (`None` for the root).
    pub included_from: Vec<Option<(FileId, u32)>>,
}

impl Expanded {
    /// "included from pbr.frag:14" for a location in an included file,
    /// innermost first, up to the root; empty for the root's own lines.
    pub fn include_chain(&self, file: &Path) -> Vec<String> {
        let mut chain = Vec::new();
        let mut at = self.files.iter().position(|f| f.path == file);
        while let Some((parent, line)) =
            at.and_then(|i| self.included_from.get(i).copied().flatten())
        {
            chain.push(format!(
                "included from {}:{line}",
                self.files[parent].path.display()
            ));
            // A cycle cannot reach here (expansion refuses it); stop anyway.
            if chain.len() > self.files.len() {
                break;
            }
            at = Some(parent);
        }
        chain
    }

    /// Adds the include chain of its location to a diagnostic's notes.
    pub fn note_includes(&self, d: &mut crate::diag::Diagnostic) {
        if let Some(l) = &d.location {
            for note in self.include_chain(&l.file) {
                if !d.notes.contains(&note) {
                    d.notes.push(note);
                }
            }
        }
    }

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

/// The largest source file shadelab reads, root or include (1 MiB).
pub const MAX_FILE_BYTES: u64 = 1 << 20;
/// The largest expanded text of one shader, all its includes together (4 MiB).
pub const MAX_EXPANDED_BYTES: usize = 4 << 20;
/// The deepest chain of includes (a includes b includes c …).
pub const MAX_INCLUDE_DEPTH: usize = 64;

/// Where sources come from. The file system in the CLI; memory in tests.
pub trait SourceLoader {
    fn load(&mut self, path: &Path) -> std::io::Result<String>;

    /// Folders, besides the root file's own, that includes may come from.
    fn include_roots(&self) -> &[PathBuf] {
        &[]
    }

    /// Folders searched, in order, for an include that the including
    /// file's own folder lacks (`-I DIR`).
    fn search_dirs(&self) -> &[PathBuf] {
        &[]
    }
}

/// Reads files from disk (regular files only, up to [`MAX_FILE_BYTES`]).
pub struct FsLoader;

impl SourceLoader for FsLoader {
    fn load(&mut self, path: &Path) -> std::io::Result<String> {
        read_source(path)
    }
}

/// Another loader, with more folders that includes may come from
/// (the preset's folder, the folders given to `check`, `--include-root`).
pub struct Rooted<'a> {
    pub loader: &'a mut dyn SourceLoader,
    pub roots: &'a [PathBuf],
}

impl SourceLoader for Rooted<'_> {
    fn load(&mut self, path: &Path) -> std::io::Result<String> {
        self.loader.load(path)
    }

    fn include_roots(&self) -> &[PathBuf] {
        self.roots
    }
}

/// Another loader, with folders searched for includes (`-I DIR`); each
/// one is an include root too.
pub struct Searching<'a> {
    loader: &'a mut dyn SourceLoader,
    roots: Vec<PathBuf>,
    dirs: Vec<PathBuf>,
}

impl<'a> Searching<'a> {
    pub fn new(loader: &'a mut dyn SourceLoader, dirs: Vec<PathBuf>) -> Self {
        let mut roots = loader.include_roots().to_vec();
        roots.extend(dirs.iter().cloned());
        Searching {
            loader,
            roots,
            dirs,
        }
    }
}

impl SourceLoader for Searching<'_> {
    fn load(&mut self, path: &Path) -> std::io::Result<String> {
        self.loader.load(path)
    }

    fn include_roots(&self) -> &[PathBuf] {
        &self.roots
    }

    fn search_dirs(&self) -> &[PathBuf] {
        &self.dirs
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

/// Why a path is not a readable source. Travels inside an [`std::io::Error`]
/// so that any loader can give it; [`ReadError::of`] gets it back.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadError {
    /// A folder, device, FIFO or socket: reading one may never end.
    NotRegular(&'static str),
    /// Over [`MAX_FILE_BYTES`].
    TooLarge,
    /// The first byte that is not UTF-8, at a 1-based line and byte column.
    NotUtf8 {
        line: u32,
        column: u32,
        byte: u8,
    },
    SymlinkLoop,
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadError::NotRegular(what) => {
                write!(
                    f,
                    "not a regular file ({what}); shadelab reads only regular files"
                )
            }
            ReadError::TooLarge => write!(
                f,
                "larger than {} MiB, the most shadelab reads from one source file",
                MAX_FILE_BYTES >> 20
            ),
            ReadError::NotUtf8 { byte, .. } => {
                write!(f, "not UTF-8 (byte 0x{byte:02x}); save the file as UTF-8")
            }
            ReadError::SymlinkLoop => {
                write!(f, "a symlink loop (a link that leads back to itself)")
            }
        }
    }
}

impl std::error::Error for ReadError {}

impl ReadError {
    /// The reason inside an I/O error, when it is one of ours.
    pub fn of(e: &std::io::Error) -> Option<ReadError> {
        e.get_ref()?.downcast_ref::<ReadError>().copied()
    }

    /// About the text rather than about reading it (exit status 1, not 2).
    fn is_content(self) -> bool {
        matches!(self, ReadError::TooLarge | ReadError::NotUtf8 { .. })
    }

    fn into_io(self) -> std::io::Error {
        use std::io::ErrorKind;
        let kind = match self {
            ReadError::NotRegular(_) => ErrorKind::InvalidInput,
            ReadError::TooLarge => ErrorKind::FileTooLarge,
            ReadError::NotUtf8 { .. } => ErrorKind::InvalidData,
            ReadError::SymlinkLoop => ErrorKind::Other,
        };
        std::io::Error::new(kind, self)
    }
}

/// `ELOOP`, which std has no stable kind for.
#[cfg(target_os = "linux")]
const ELOOP: i32 = 40;
#[cfg(not(target_os = "linux"))]
const ELOOP: i32 = 62;

/// The metadata of `path` if it may be read as a source: a regular file, or
/// a link to one. Devices, FIFOs and sockets are refused before any read.
pub fn source_metadata(path: &Path) -> std::io::Result<std::fs::Metadata> {
    let meta = metadata(path)?;
    regular(&meta)?;
    Ok(meta)
}

/// `std::fs::metadata`, links followed, with a symlink loop named as one.
pub fn metadata(path: &Path) -> std::io::Result<std::fs::Metadata> {
    std::fs::metadata(path).map_err(|e| {
        if e.raw_os_error() == Some(ELOOP) {
            ReadError::SymlinkLoop.into_io()
        } else {
            e
        }
    })
}

fn regular(meta: &std::fs::Metadata) -> std::io::Result<()> {
    if meta.is_file() {
        return Ok(());
    }
    let t = meta.file_type();
    let what = if t.is_dir() {
        "a folder"
    } else {
        special_kind(t)
    };
    Err(ReadError::NotRegular(what).into_io())
}

#[cfg(unix)]
fn special_kind(t: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a file"
    }
}

#[cfg(not(unix))]
fn special_kind(_: std::fs::FileType) -> &'static str {
    "not a file"
}

/// Reads a source file from disk: a regular file of at most
/// [`MAX_FILE_BYTES`], in UTF-8.
pub fn read_source(path: &Path) -> std::io::Result<String> {
    decode(read_regular(path, MAX_FILE_BYTES)?)
}

/// The bytes of a regular file of at most `limit` bytes ([`ReadError::TooLarge`] past it).
pub fn read_regular(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let meta = source_metadata(path)?;
    if meta.len() > limit {
        return Err(ReadError::TooLarge.into_io());
    }
    let file = std::fs::File::open(path)?;
    // The path may name something else by now: judge what was opened, and
    // never read past the limit, whatever it grew to.
    regular(&file.metadata()?)?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge.into_io());
    }
    Ok(bytes)
}

/// UTF-8 bytes as text. Bytes that are not UTF-8 inside comments (a
/// Latin-1 `// café` from an older editor) become U+FFFD, as drivers ignore
/// comments (the lint warns of each); anywhere else the text is refused
/// with the first such byte's line and column (lines end at LF, CRLF or a
/// lone CR, as [`expand`] counts them).
pub fn decode(bytes: Vec<u8>) -> std::io::Result<String> {
    let e = match String::from_utf8(bytes) {
        Ok(text) => return Ok(text),
        Err(e) => e,
    };
    let bytes = e.as_bytes();
    let in_comment = comment_bytes(bytes);
    let mut at = e.utf8_error().valid_up_to();
    let mut outside = None;
    while at < bytes.len() {
        match std::str::from_utf8(&bytes[at..]) {
            Ok(_) => break,
            Err(e) => {
                let bad = at + e.valid_up_to();
                if !in_comment[bad] {
                    outside = Some(bad);
                    break;
                }
                at = bad + e.error_len().unwrap_or(bytes.len() - bad);
            }
        }
    }
    let Some(at) = outside else {
        return Ok(String::from_utf8_lossy(bytes).into_owned());
    };
    // Columns count from after a BOM, as in the expanded text.
    let bom = if bytes.starts_with("\u{feff}".as_bytes()) {
        3
    } else {
        0
    };
    let (mut line, mut line_start) = (1u32, bom);
    for (i, &b) in bytes[..at].iter().enumerate() {
        if b == b'\n' || (b == b'\r' && bytes.get(i + 1) != Some(&b'\n')) {
            line += 1;
            line_start = i + 1;
        }
    }
    Err(ReadError::NotUtf8 {
        line,
        column: (at - line_start) as u32 + 1,
        byte: bytes[at],
    }
    .into_io())
}

/// Which bytes are inside a `//` or `/* */` comment (ASCII delimiters mean
/// the same in any ASCII-compatible encoding). A `//` comment goes on past
/// a backslash-newline, as the tokenizer reads it.
fn comment_bytes(bytes: &[u8]) -> Vec<bool> {
    let mut mask = vec![false; bytes.len()];
    let mut i = 0;
    while i < bytes.len() {
        match (bytes[i], bytes.get(i + 1)) {
            (b'/', Some(b'/')) => {
                let start = i;
                while i < bytes.len() && bytes[i] != b'\n' && bytes[i] != b'\r' {
                    if bytes[i] == b'\\' && matches!(bytes.get(i + 1), Some(b'\n' | b'\r')) {
                        i += 1;
                        if bytes[i] == b'\r' && bytes.get(i + 1) == Some(&b'\n') {
                            i += 1;
                        }
                    }
                    i += 1;
                }
                mask[start..i].fill(true);
            }
            (b'/', Some(b'*')) => {
                let start = i;
                i += 2;
                while i < bytes.len() && !(bytes[i] == b'*' && bytes.get(i + 1) == Some(&b'/')) {
                    i += 1;
                }
                i = (i + 2).min(bytes.len());
                mask[start..i].fill(true);
            }
            _ => i += 1,
        }
    }
    mask
}

/// A file's text as the expander reads it. A BOM is dropped (editors do not
/// show one, so columns count from after it); lone CRs (old Mac line ends)
/// become LFs, so that lines are the lines the editor shows.
fn clean(text: String) -> String {
    let text = match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    };
    let b = text.as_bytes();
    let lone_cr = (0..b.len()).any(|i| b[i] == b'\r' && b.get(i + 1) != Some(&b'\n'));
    let text = if lone_cr {
        text.replace("\r\n", "\n").replace('\r', "\n")
    } else {
        text
    };
    join_split_tokens(text)
}

/// A `\` at a line's end splices the next line on (GLSL 4.20, and Mesa in
/// every version), even inside a token: `f\` then `oo` is `foo`. Where a
/// splice cuts a token, the token's rest is moved up and the rest of its
/// line padded to keep its columns, so that every line stays where it
/// was; splices between tokens stay for the tokenizer, which reads them.
fn join_split_tokens(text: String) -> String {
    let b = text.as_bytes();
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_' || c == b'.';
    let pair = |a: u8, c: u8| {
        matches!(
            [a, c],
            [b'/', b'/' | b'*' | b'=']
                | [b'*', b'/' | b'=']
                | [b'+', b'+' | b'=']
                | [b'-', b'-' | b'=']
                | [b'<', b'<' | b'=']
                | [b'>', b'>' | b'=']
                | [b'=' | b'!' | b'%' | b'^' | b'&' | b'|', b'=']
                | [b'&', b'&']
                | [b'|', b'|']
                | [b'^', b'^']
                | [b'#', b'#']
        )
    };
    let mut cuts = Vec::new();
    let (mut line_comment, mut block_comment) = (false, false);
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'\n' => line_comment = false,
            b'/' if !line_comment && !block_comment && b.get(i + 1) == Some(&b'/') => {
                line_comment = true
            }
            b'/' if !line_comment && !block_comment && b.get(i + 1) == Some(&b'*') => {
                block_comment = true;
                i += 1;
            }
            b'*' if block_comment && b.get(i + 1) == Some(&b'/') => {
                block_comment = false;
                i += 1;
            }
            b'\\' if !line_comment && i > 0 => {
                let newline = match b.get(i + 1..i + 3) {
                    Some([b'\r', b'\n']) => 2,
                    _ if b.get(i + 1) == Some(&b'\n') => 1,
                    _ => 0,
                };
                let after = i + 1 + newline;
                if let (true, Some(&next)) = (newline > 0, b.get(after)) {
                    let prev = b[i - 1];
                    let rest = if word(prev) && word(next) {
                        b[after..].iter().take_while(|&&c| word(c)).count()
                    } else if pair(prev, next) {
                        1
                    } else {
                        0
                    };
                    if rest > 0 {
                        cuts.push((i, newline, rest));
                    }
                }
            }
            _ => {}
        }
        i += 1;
    }
    if cuts.is_empty() {
        return text;
    }
    let mut out = String::with_capacity(text.len() + 16);
    let mut from = 0;
    for (at, newline, rest) in cuts {
        let after = at + 1 + newline;
        out.push_str(&text[from..at]);
        out.push_str(&text[after..after + rest]);
        out.push_str(&text[at + 1..after]);
        // The rest of the line keeps its columns.
        out.extend(std::iter::repeat_n(' ', rest));
        from = after + rest;
    }
    out.push_str(&text[from..]);
    out
}

/// Why a shader could not be expanded. The diagnostic points at the including line.
#[derive(Debug, Clone)]
pub struct IncludeError {
    pub diagnostic: Diagnostic,
    /// A file could not be read (missing root, permissions, not a regular
    /// file, a symlink loop): an I/O error, not an error in the shader.
    pub io: bool,
}

impl IncludeError {
    fn new(diagnostic: Diagnostic) -> Self {
        IncludeError {
            diagnostic,
            io: false,
        }
    }
}

/// Why one candidate path of an include was not taken.
enum Miss {
    /// Not there (or outside the roots): the next candidate may have it.
    Absent(IncludeError),
    /// There but unusable: the include fails.
    Fatal(IncludeError),
}

/// Reads `root` and expands its includes, depth first.
///
/// An `#include` line is replaced by the included file's lines. A file that
/// says `#pragma once` is included only the first time. Includes in block
/// comments and in `#if` branches that are surely skipped become blank
/// lines; an include must resolve inside the root file's folder or one of
/// the loader's [`SourceLoader::include_roots`].
pub fn expand(root: &Path, loader: &mut dyn SourceLoader) -> Result<Expanded, IncludeError> {
    let text = loader.load(root).map_err(|e| {
        let reason = ReadError::of(&e);
        let at = match reason {
            Some(ReadError::NotUtf8 { line, column, .. }) => Some((line, column)),
            _ => None,
        };
        let mut d = Diagnostic::error(
            Origin::Include,
            format!("cannot read {}: {e}", root.display()),
        );
        if let Some((line, column)) = at {
            d = d.at(Location {
                file: root.to_path_buf(),
                line,
                column,
            });
        }
        IncludeError {
            diagnostic: d,
            io: !reason.is_some_and(ReadError::is_content),
        }
    })?;
    expand_text(root, text, loader)
}

/// Like [`expand`], for a root whose text is already in hand.
pub fn expand_text(
    root: &Path,
    text: String,
    loader: &mut dyn SourceLoader,
) -> Result<Expanded, IncludeError> {
    let root_key = absolute(root);
    let mut roots: Vec<PathBuf> = Vec::new();
    for r in root_key
        .parent()
        .map(Path::to_path_buf)
        .into_iter()
        .chain(loader.include_roots().iter().map(|r| absolute(r)))
    {
        if !roots.contains(&r) {
            roots.push(r);
        }
    }
    let search = loader.search_dirs().to_vec();
    let mut state = Expander {
        loader,
        search,
        files: vec![SourceFile {
            path: root.to_path_buf(),
            text: clean(text),
        }],
        info: Vec::new(),
        roots,
        resolved: HashMap::new(),
        out: String::new(),
        lines: Vec::new(),
        stack: Vec::new(),
        in_comment: false,
        conditions: LineConditions::default(),
    };
    state
        .info
        .push(FileInfo::new(root_key, &state.files[0].text));
    if state.files[0].text.len() as u64 > MAX_FILE_BYTES {
        return Err(IncludeError::new(
            Diagnostic::error(
                Origin::Include,
                format!("cannot read {}: {}", root.display(), ReadError::TooLarge),
            )
            .at(Location {
                file: root.to_path_buf(),
                line: 1,
                column: 1,
            }),
        ));
    }
    state.expand_file(0)?;
    Ok(Expanded {
        files: state.files,
        text: state.out,
        map: SourceMap { lines: state.lines },
        included_from: state.info.iter().map(|i| i.included_from).collect(),
    })
}

struct Expander<'a> {
    loader: &'a mut dyn SourceLoader,
    /// `-I` folders, tried in order after the including file's own.
    search: Vec<PathBuf>,
    files: Vec<SourceFile>,
    /// `info[i]` is about `files[i]`.
    info: Vec<FileInfo>,
    /// Absolute, folded folders an include must lie in.
    roots: Vec<PathBuf>,
    /// `(including file, target as written)` → the file it names.
    resolved: HashMap<(FileId, String), FileId>,
    out: String,
    lines: Vec<LineOrigin>,
    stack: Vec<FileId>,
    /// A block comment runs on into the next line (across files too: the
    /// expanded text is what the preprocessor reads).
    in_comment: bool,
    conditions: LineConditions,
}

struct FileInfo {
    /// The absolute, folded path: what identity (cycles, `#pragma once`, the
    /// file cache) and the roots compare.
    key: PathBuf,
    says_once: bool,
    /// Said `#pragma once` and was expanded.
    once_done: bool,
    /// The file and line of the first `#include` that expanded it.
    included_from: Option<(FileId, u32)>,
}

impl FileInfo {
    fn new(key: PathBuf, text: &str) -> Self {
        // A `#pragma once` inside a comment does not count.
        let mut in_comment = false;
        FileInfo {
            key,
            says_once: text
                .lines()
                .any(|l| is_pragma_once(&code_of(l, &mut in_comment))),
            once_done: false,
            included_from: None,
        }
    }
}

impl Expander<'_> {
    fn expand_file(&mut self, id: FileId) -> Result<(), IncludeError> {
        self.stack.push(id);
        // Lent out while it is expanded: a file being expanded is never
        // expanded again inside itself (that is a cycle, an error).
        let text = std::mem::take(&mut self.files[id].text);
        let result = self.expand_lines(id, &text);
        self.files[id].text = text;
        self.stack.pop();
        result
    }

    fn expand_lines(&mut self, id: FileId, text: &str) -> Result<(), IncludeError> {
        for (index, line) in text.lines().enumerate() {
            let line_no = index as u32 + 1;
            let here = LineOrigin {
                file: id,
                line: line_no,
            };
            if self.out.len() > MAX_EXPANDED_BYTES {
                return Err(IncludeError::new(
                    Diagnostic::error(
                        Origin::Include,
                        format!(
                            "the expanded source passed {} MiB, the most shadelab expands; \
                             every #include copies its file, so repeated includes add up",
                            MAX_EXPANDED_BYTES >> 20
                        ),
                    )
                    .at(self.location(here, 1)),
                ));
            }
            let code = code_of(line, &mut self.in_comment);
            if is_pragma_once(&code) {
                // Keep the line (as a blank) so the map stays one line per line.
                self.push_line("", here);
                continue;
            }
            let Some(target) = parse_include(&code) else {
                self.conditions.line(&code);
                self.push_line(line, here);
                continue;
            };
            if self.conditions.skipping() {
                self.push_line("", here);
                continue;
            }
            let column = code.find('#').map_or(1, |c| c as u32 + 1);
            let target = match target {
                Ok(t) => t,
                Err(message) => {
                    return Err(IncludeError::new(
                        Diagnostic::error(Origin::Include, message)
                            .at(self.location(here, column))
                            .with_length(code.trim_end().len() as u32 + 1 - column),
                    ));
                }
            };
            if self.stack.len() >= MAX_INCLUDE_DEPTH {
                return Err(IncludeError::new(
                    Diagnostic::error(
                        Origin::Include,
                        format!("includes nest deeper than {MAX_INCLUDE_DEPTH} files"),
                    )
                    .at(self.location(here, column)),
                ));
            }
            // An include already resolved from this file is not resolved or read again.
            let child = match self.resolved.get(&(id, target.to_string())) {
                Some(&child) => child,
                None => {
                    let at = self.location(here, column);
                    let child = self.resolve(id, target, at)?;
                    self.resolved.insert((id, target.to_string()), child);
                    child
                }
            };
            if let Some(pos) = self.stack.iter().position(|&f| f == child) {
                let chain: Vec<String> = self.stack[pos..]
                    .iter()
                    .chain([&child])
                    .map(|&f| self.files[f].path.display().to_string())
                    .collect();
                return Err(IncludeError::new(
                    Diagnostic::error(
                        Origin::Include,
                        format!("include cycle: {}", chain.join(" -> ")),
                    )
                    .at(self.location(here, column)),
                ));
            }
            let info = &mut self.info[child];
            if info.once_done {
                self.push_line("", here);
                continue;
            }
            info.once_done = info.says_once;
            info.included_from.get_or_insert((id, here.line));
            let before = self.lines.len();
            self.expand_file(child)?;
            if self.lines.len() == before {
                // An empty include still occupies the directive's line.
                self.push_line("", here);
            }
        }
        Ok(())
    }

    fn location(&self, at: LineOrigin, column: u32) -> Location {
        Location {
            file: self.files[at.file].path.clone(),
            line: at.line,
            column,
        }
    }

    /// The file `target` names from file `from`: found among those
    /// already read, or read now if it lies inside a root.
    ///
    /// The including file's folder is tried first, then each `-I` folder;
    /// the first that holds it inside the roots wins. When none does, the
    /// error is the one about the including file's folder.
    fn resolve(
        &mut self,
        from: FileId,
        target: &str,
        at: Location,
    ) -> Result<FileId, IncludeError> {
        let dir = self.files[from].path.parent().unwrap_or(Path::new(""));
        let mut candidates = vec![normalize(&dir.join(target))];
        for d in &self.search {
            let path = normalize(&d.join(target));
            if !candidates.contains(&path) {
                candidates.push(path);
            }
        }
        let searched = candidates.len() > 1;
        let mut first_miss = None;
        for path in candidates {
            match self.resolve_at(path, target, at.clone()) {
                Ok(id) => return Ok(id),
                Err(Miss::Absent(e)) => {
                    first_miss.get_or_insert(e);
                }
                Err(Miss::Fatal(e)) => return Err(e),
            }
        }
        let mut e = first_miss.expect("at least one candidate was tried");
        if searched {
            let dirs: Vec<String> = self
                .search
                .iter()
                .map(|d| d.display().to_string())
                .collect();
            e.diagnostic
                .notes
                .push(format!("also searched -I {}", dirs.join(", ")));
        }
        Err(e)
    }

    /// The include at `path` if it lies inside a root and exists.
    fn resolve_at(&mut self, path: PathBuf, target: &str, at: Location) -> Result<FileId, Miss> {
        let key = absolute(&path);
        let error = |message: String| {
            IncludeError::new(Diagnostic::error(Origin::Include, message).at(at.clone()))
        };
        if !self.roots.iter().any(|r| key.starts_with(r)) {
            let roots: Vec<String> = self.roots.iter().map(|r| r.display().to_string()).collect();
            // Say where a relative path leads; an absolute one says it itself.
            let leads = if Path::new(target) == key {
                String::new()
            } else {
                format!(" is {},", key.display())
            };
            return Err(Miss::Absent(error(format!(
                "#include \"{target}\"{leads} outside the include roots ({}); \
                 allow its folder with --include-root DIR",
                roots.join(", ")
            ))));
        }
        if let Some(existing) = self.info.iter().position(|i| i.key == key) {
            return Ok(existing);
        }
        let text = match self.loader.load(&path) {
            Ok(t) => clean(t),
            Err(e) => {
                let error = self.load_error(&e, target, &path, at);
                return Err(if e.kind() == std::io::ErrorKind::NotFound {
                    Miss::Absent(error)
                } else {
                    Miss::Fatal(error)
                });
            }
        };
        if text.len() as u64 > MAX_FILE_BYTES {
            return Err(Miss::Fatal(error(format!(
                "cannot include \"{target}\" ({}): {}",
                path.display(),
                ReadError::TooLarge
            ))));
        }
        self.info.push(FileInfo::new(key, &text));
        self.files.push(SourceFile { path, text });
        Ok(self.files.len() - 1)
    }

    fn load_error(
        &self,
        e: &std::io::Error,
        target: &str,
        path: &Path,
        at: Location,
    ) -> IncludeError {
        let reason = ReadError::of(e);
        let (message, at) = match reason {
            // Point at the bad byte itself.
            Some(r @ ReadError::NotUtf8 { line, column, .. }) => (
                format!("{r} (included by {at})"),
                Location {
                    file: path.to_path_buf(),
                    line,
                    column,
                },
            ),
            _ => (
                format!("cannot include \"{target}\" ({}): {e}", path.display()),
                at,
            ),
        };
        IncludeError {
            diagnostic: Diagnostic::error(Origin::Include, message).at(at),
            // A missing include is a mistake in the shader, not an I/O failure.
            io: !reason.is_some_and(ReadError::is_content)
                && e.kind() != std::io::ErrorKind::NotFound,
        }
    }

    fn push_line(&mut self, line: &str, origin: LineOrigin) {
        self.out.push_str(line);
        self.out.push('\n');
        self.lines.push(origin);
    }
}

/// `line` with its comments blanked (byte columns kept), carrying whether a
/// block comment runs on past it. Inside a directive's quotes nothing is a comment.
fn code_of<'l>(line: &'l str, in_comment: &mut bool) -> Cow<'l, str> {
    if !*in_comment && !line.contains('/') {
        return Cow::Borrowed(line);
    }
    let bytes = line.as_bytes();
    let mut out = String::with_capacity(line.len());
    let mut quoted = false;
    let mut chars = line.char_indices();
    while let Some((i, c)) = chars.next() {
        let next = bytes.get(i + 1).copied();
        if *in_comment {
            if c == '*' && next == Some(b'/') {
                chars.next();
                *in_comment = false;
                out.push_str("  ");
            } else {
                out.extend(std::iter::repeat_n(' ', c.len_utf8()));
            }
        } else if quoted {
            quoted = c != '"';
            out.push(c);
        } else if c == '"' && out.trim_start().starts_with('#') {
            quoted = true;
            out.push(c);
        } else if c == '/' && next == Some(b'*') {
            chars.next();
            *in_comment = true;
            out.push_str("  ");
        } else if c == '/' && next == Some(b'/') {
            break;
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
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

/// `Some(Ok(path))` for a well-formed include, `Some(Err(message))` for a
/// broken one. `line` has its comments blanked.
fn parse_include(line: &str) -> Option<Result<&str, String>> {
    let (name, arg) = directive(line)?;
    if name != "include" {
        return None;
    }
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

/// Folds `.` and `..` without touching the file system, so that two
/// spellings of the same include compare equal. A `..` that climbs past the
/// start of a relative path is kept (`../x`); past `/` it stays at `/`.
fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for part in path.components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir => match out.components().next_back() {
                Some(Component::Normal(_)) => {
                    out.pop();
                }
                Some(Component::RootDir | Component::Prefix(_)) => {}
                _ => out.push(".."),
            },
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// `path` made absolute against the current folder, then folded.
fn absolute(path: &Path) -> PathBuf {
    normalize(&std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()))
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
    fn a_location_in_an_include_knows_who_included_it() {
        let mut loader = MemoryLoader::default()
            .with(
                "s/a.frag",
                "#version 330\n\n#include \"inc/b.glsl\"\nvoid main(){}\n",
            )
            .with("s/inc/b.glsl", "float b1;\n#include \"c.glsl\"\n")
            .with("s/inc/c.glsl", "float c1;\n");
        let e = expand(Path::new("s/a.frag"), &mut loader).unwrap();
        assert_eq!(
            e.include_chain(Path::new("s/inc/c.glsl")),
            ["included from s/inc/b.glsl:2", "included from s/a.frag:3"]
        );
        assert!(e.include_chain(Path::new("s/a.frag")).is_empty());
        let mut d = Diagnostic::error(Origin::Check, "x").at(e.locate(4, 1).unwrap());
        e.note_includes(&mut d);
        assert_eq!(
            d.notes,
            ["included from s/inc/b.glsl:2", "included from s/a.frag:3"]
        );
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
        // Commented out, it does not count.
        let mut loader = MemoryLoader::default()
            .with("a.frag", "#include \"x.glsl\"\n#include \"x.glsl\"\n")
            .with("x.glsl", "/*\n#pragma once\n*/\n");
        let e = expand(Path::new("a.frag"), &mut loader).unwrap();
        assert_eq!(e.text, "/*\n#pragma once\n*/\n".repeat(2));
    }

    #[test]
    fn search_dirs_come_after_the_including_files_folder() {
        let mut memory = MemoryLoader::default()
            .with(
                "s/a.frag",
                "#include \"common.glsl\"\n#include \"only_in_lib.glsl\"\n",
            )
            .with("s/common.glsl", "float own;\n")
            .with("lib/common.glsl", "float lib;\n")
            .with("other/only_in_lib.glsl", "float other;\n")
            .with("lib/only_in_lib.glsl", "float lib2;\n");
        let mut loader = Searching::new(&mut memory, vec!["lib".into(), "other".into()]);
        let e = expand(Path::new("s/a.frag"), &mut loader).unwrap();
        assert_eq!(e.text, "float own;\nfloat lib2;\n");
        assert_eq!(e.files[2].path, Path::new("lib/only_in_lib.glsl"));

        let mut memory = MemoryLoader::default().with("s/a.frag", "#include \"nope.glsl\"\n");
        let mut loader = Searching::new(&mut memory, vec!["lib".into()]);
        let err = expand(Path::new("s/a.frag"), &mut loader).unwrap_err();
        assert!(
            err.diagnostic.message.contains("s/nope.glsl"),
            "{}",
            err.diagnostic.message
        );
        assert_eq!(err.diagnostic.notes, ["also searched -I lib"]);
        assert!(!err.io);
    }

    #[test]
    fn malformed_include_is_an_error() {
        let mut loader = MemoryLoader::default().with("a.frag", "#include nope\n");
        let err = expand(Path::new("a.frag"), &mut loader).unwrap_err();
        assert!(err.diagnostic.message.contains("malformed #include"));
    }

    #[test]
    fn normalize_folds_lexically_and_keeps_a_leading_climb() {
        let n = |p: &str| normalize(Path::new(p));
        assert_eq!(n("./a/./b"), Path::new("a/b"));
        assert_eq!(n("a/../../b"), Path::new("../b"));
        assert_eq!(n("../x/../../y"), Path::new("../../y"));
        assert_eq!(
            n("../../inc/../absinc.glsl"),
            Path::new("../../absinc.glsl")
        );
        assert_eq!(n("/../../etc/passwd"), Path::new("/etc/passwd"));
        assert_eq!(
            n("s/../../../../etc/passwd"),
            Path::new("../../../etc/passwd")
        );
    }

    #[test]
    fn includes_resolve_from_a_relative_including_file() {
        let mut memory = MemoryLoader::default()
            .with("../dotdot.frag", "#include \"../absinc.glsl\"\n")
            .with("../../absinc.glsl", "float absinc;\n")
            .with("absinc.glsl", "float decoy;\n");
        let roots = [PathBuf::from("../..")];
        let mut loader = Rooted {
            loader: &mut memory,
            roots: &roots,
        };
        let e = expand(Path::new("../dotdot.frag"), &mut loader).unwrap();
        assert_eq!(e.text, "float absinc;\n");
        assert_eq!(e.files[1].path, Path::new("../../absinc.glsl"));
    }

    #[test]
    fn includes_outside_the_roots_are_refused() {
        for target in [
            "../../../../../../etc/passwd",
            "/etc/shadow",
            "../sibling/x.glsl",
        ] {
            let mut loader = MemoryLoader::default()
                .with(
                    "/w/s/a.frag",
                    format!("#version 330\n  #include \"{target}\"\n"),
                )
                .with("/etc/passwd", "root:x:0:0")
                .with("/etc/shadow", "root:secret")
                .with("/w/sibling/x.glsl", "float x;\n");
            let err = expand(Path::new("/w/s/a.frag"), &mut loader).unwrap_err();
            let d = &err.diagnostic;
            assert_eq!(
                (d.line(), d.location.as_ref().unwrap().column),
                (Some(2), 3)
            );
            assert!(
                d.message.contains("outside the include roots (/w/s)"),
                "{}",
                d.message
            );
            assert!(d.message.contains("--include-root"), "{}", d.message);
            assert!(!err.io);
        }
        // A root of the loader's lets the sibling in.
        let mut memory = MemoryLoader::default()
            .with("/w/s/a.frag", "#include \"../sibling/x.glsl\"\n")
            .with("/w/sibling/x.glsl", "float x;\n");
        let roots = [PathBuf::from("/w/sibling")];
        let mut loader = Rooted {
            loader: &mut memory,
            roots: &roots,
        };
        assert_eq!(
            expand(Path::new("/w/s/a.frag"), &mut loader).unwrap().text,
            "float x;\n"
        );
    }

    /// The expanded text of `root` (at /t/a.frag) with `b.glsl` = `float b;`.
    fn expanded(root: &str) -> String {
        let mut loader = MemoryLoader::default()
            .with("/t/a.frag", root)
            .with("/t/b.glsl", "float b;\n");
        let e = expand(Path::new("/t/a.frag"), &mut loader).unwrap();
        // One expanded line per user line: skipped includes are blanks.
        assert_eq!(e.map.line_count(), root.lines().count(), "{root}");
        e.text
    }

    #[test]
    fn includes_in_comments_and_dead_branches_are_blank_lines() {
        // Comment lines stay as they are; only the include is not read.
        assert_eq!(
            expanded("/* x\n#include \"nope\"\n*/\n"),
            "/* x\n#include \"nope\"\n*/\n"
        );
        assert_eq!(
            expanded("/* one line */ #include \"b.glsl\"\n"),
            "float b;\n"
        );
        assert_eq!(expanded("// #include \"nope\"\n"), "// #include \"nope\"\n");
        assert_eq!(
            expanded("#if 0\n#include \"nope\"\n#else\n#include \"b.glsl\"\n#endif\n"),
            "#if 0\n\n#else\nfloat b;\n#endif\n"
        );
        assert_eq!(
            expanded(
                "#define X 2\n#if X > 1 && defined(X)\n#include \"b.glsl\"\n#elif 1\n#include \"nope\"\n#endif\n"
            ),
            "#define X 2\n#if X > 1 && defined(X)\nfloat b;\n#elif 1\n\n#endif\n"
        );
        assert_eq!(
            expanded("#ifdef Y\n#if 1\n#include \"nope\"\n#endif\n#endif\n"),
            "#ifdef Y\n#if 1\n\n#endif\n#endif\n"
        );
        assert_eq!(
            expanded("#define Z\n#undef Z\n#ifndef Z\n#include \"b.glsl\"\n#endif\n"),
            "#define Z\n#undef Z\n#ifndef Z\nfloat b;\n#endif\n"
        );
        // A continued directive is one directive.
        assert_eq!(
            expanded("#if 1 && \\\n    0\n#include \"nope\"\n#endif\n"),
            "#if 1 && \\\n    0\n\n#endif\n"
        );
        // A path may hold what looks like a comment.
        let mut loader = MemoryLoader::default()
            .with("/t/a.frag", "#include \"x/*y.glsl\" /* c */\n")
            .with("/t/x/*y.glsl", "float y;\n");
        assert_eq!(
            expand(Path::new("/t/a.frag"), &mut loader).unwrap().text,
            "float y;\n"
        );
    }

    #[test]
    fn what_cannot_be_decided_yet_is_included() {
        // Predefined by the version or the driver: unknown until then.
        for condition in [
            "#if __VERSION__ >= 330",
            "#ifdef GL_ARB_explicit_attrib_location",
            "#ifndef GL_core_profile",
            "#if defined(GL_ES) || 0",
            "#if UNDEFINED_NAME",
        ] {
            let text = format!("{condition}\n#include \"b.glsl\"\n#endif\n");
            assert!(expanded(&text).contains("float b;"), "{condition}");
        }
        // A define under an unknown condition makes every later one unknown.
        let text =
            "#if __VERSION__ > 100\n#define A\n#endif\n#ifndef A\n#include \"b.glsl\"\n#endif\n";
        assert!(expanded(text).contains("float b;"));
        // An unknown level's #else is unknown too; a known one inside it still counts.
        let text =
            "#ifdef GL_ES\n#else\n#if 0\n#include \"nope\"\n#endif\n#include \"b.glsl\"\n#endif\n";
        assert_eq!(
            expanded(text),
            "#ifdef GL_ES\n#else\n#if 0\n\n#endif\nfloat b;\n#endif\n"
        );
    }

    #[test]
    fn splices_inside_tokens_join_them_and_keep_the_lines() {
        let text = "uniform vec4 f\\\noo;\n/\\\n* c */ x +\\\n+;\n#define M(a) \\\n  a\n// no \\\nsplice\n".to_string();
        let joined = join_split_tokens(text.clone());
        assert_eq!(joined.lines().count(), text.lines().count(), "{joined}");
        assert_eq!(
            joined,
            "uniform vec4 foo\n  ;\n/*\n  c */ x ++\n ;\n#define M(a) \\\n  a\n// no \\\nsplice\n"
        );
    }

    #[test]
    fn a_bom_is_dropped_and_lone_crs_end_lines() {
        let mut loader = MemoryLoader::default()
            .with(
                "/t/a.frag",
                "\u{feff}#version 330\r#include \"b.glsl\"\rvoid main(){}\r",
            )
            .with("/t/b.glsl", "\u{feff}float b;\r\nfloat c;\r\n");
        let e = expand(Path::new("/t/a.frag"), &mut loader).unwrap();
        assert_eq!(e.text, "#version 330\nfloat b;\nfloat c;\nvoid main(){}\n");
        assert_eq!(
            e.files[0].text,
            "#version 330\n#include \"b.glsl\"\nvoid main(){}\n"
        );
        assert_eq!(e.locate(4, 1).unwrap().line, 3);
    }

    #[test]
    fn an_include_bomb_stops_at_the_expanded_limit() {
        let mut loader = MemoryLoader::default().with("/t/a.frag", "#include \"l0\"\n");
        for k in 0..25 {
            loader = loader.with(
                format!("/t/l{k}"),
                format!("#include \"l{}\"\n", k + 1).repeat(2),
            );
        }
        loader = loader.with("/t/l25", "float leaf;\n");
        let start = std::time::Instant::now();
        let err = expand(Path::new("/t/a.frag"), &mut loader).unwrap_err();
        assert!(
            err.diagnostic.message.contains("passed 4 MiB"),
            "{}",
            err.diagnostic.message
        );
        assert!(start.elapsed() < std::time::Duration::from_secs(5));
    }

    #[test]
    fn deep_chains_and_big_files_are_refused() {
        let mut loader = MemoryLoader::default().with("/t/a.frag", "#include \"c0\"\n");
        for k in 0..200 {
            loader = loader.with(format!("/t/c{k}"), format!("#include \"c{}\"\n", k + 1));
        }
        let err = expand(Path::new("/t/a.frag"), &mut loader).unwrap_err();
        assert!(
            err.diagnostic.message.contains("deeper than 64"),
            "{}",
            err.diagnostic.message
        );
        let big = "x".repeat(MAX_FILE_BYTES as usize + 1);
        let mut loader = MemoryLoader::default()
            .with("/t/a.frag", "#include \"big\"\n")
            .with("/t/big", big.clone());
        let err = expand(Path::new("/t/a.frag"), &mut loader).unwrap_err();
        assert!(err.diagnostic.message.contains("larger than 1 MiB"));
        let err = expand_text(Path::new("/t/a.frag"), big, &mut loader).unwrap_err();
        assert!(err.diagnostic.message.contains("larger than 1 MiB"));
    }

    #[test]
    fn bad_utf8_is_placed_at_its_byte() {
        let err = decode(b"ab\ncd\r\nx\xff".to_vec()).unwrap_err();
        assert_eq!(
            ReadError::of(&err),
            Some(ReadError::NotUtf8 {
                line: 3,
                column: 2,
                byte: 0xff
            })
        );
        let err = decode(b"\xEF\xBB\xBFab\xff".to_vec()).unwrap_err();
        assert!(matches!(
            ReadError::of(&err),
            Some(ReadError::NotUtf8 {
                line: 1,
                column: 3,
                ..
            })
        ));
        let err = decode(b"a\rb\xc3".to_vec()).unwrap_err();
        assert!(matches!(
            ReadError::of(&err),
            Some(ReadError::NotUtf8 {
                line: 2,
                column: 2,
                ..
            })
        ));
    }

    #[test]
    fn bytes_that_are_not_utf8_in_comments_are_read_as_replacement_characters() {
        // Latin-1 `é` in a line comment and in a block comment: read.
        let text = decode(b"// caf\xE9\nfloat x; /* na\xEFve\n \xFF */ float y;\n".to_vec())
            .expect("only comments hold them");
        assert_eq!(
            text,
            "// caf\u{fffd}\nfloat x; /* na\u{fffd}ve\n \u{fffd} */ float y;\n"
        );
        // Past the comment's end, the first byte outside is named.
        let err = decode(b"// ok \xE9\nfloat \xE9x;\n".to_vec()).unwrap_err();
        assert_eq!(
            ReadError::of(&err),
            Some(ReadError::NotUtf8 {
                line: 2,
                column: 7,
                byte: 0xe9
            })
        );
        // A backslash-newline continues a line comment; a closed block ends.
        assert!(decode(b"// a \\\n b \xE9\n".to_vec()).is_ok());
        assert!(decode(b"/* a */ \xE9".to_vec()).is_err());
    }

    #[cfg(unix)]
    #[test]
    fn only_bounded_regular_files_are_read() {
        let err = read_source(Path::new("/dev/zero")).unwrap_err();
        assert_eq!(
            ReadError::of(&err),
            Some(ReadError::NotRegular("a character device"))
        );
        let dir = tempfile::tempdir().unwrap();
        let err = read_source(dir.path()).unwrap_err();
        assert_eq!(ReadError::of(&err), Some(ReadError::NotRegular("a folder")));
        let big = dir.path().join("big.glsl");
        std::fs::write(&big, vec![b' '; MAX_FILE_BYTES as usize + 1]).unwrap();
        let err = read_source(&big).unwrap_err();
        assert_eq!(ReadError::of(&err), Some(ReadError::TooLarge));
        assert_eq!(
            read_regular(&big, MAX_FILE_BYTES + 1).unwrap().len() as u64,
            MAX_FILE_BYTES + 1
        );
        let looped = dir.path().join("loop.glsl");
        std::os::unix::fs::symlink(&looped, &looped).unwrap();
        let err = read_source(&looped).unwrap_err();
        assert_eq!(ReadError::of(&err), Some(ReadError::SymlinkLoop));
    }
}

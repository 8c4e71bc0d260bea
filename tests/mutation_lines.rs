//! Where the naga path puts the first error for realistic one-line mistakes.
//!
//! Valid shaders nobody wrote for shadelab's rules (the passing piglit cases,
//! the shipped shaders, the tutorial shaders) get one mistake on one line of
//! their own file: a dropped `;`, a misspelt name, a vector of the wrong size,
//! a missing argument, a write to a uniform, a swizzle past the vector's size.
//! A mutant counts only if the GL driver rejects it; it is a hit when the
//! naga path (bridge + lint + naga, no driver) puts its first error on the
//! broken line of that same file (for a dropped `;`, that line or the next
//! code line).
//!
//! The piglit part reads the corpus from `SHADELAB_PIGLIT` and says it was
//! skipped without it; without a headless GL driver the whole test says it
//! was skipped. `SHADELAB_MUTATION_EXTRA=DIR` adds every `.vert`/`.frag`
//! under DIR, to measure on shaders kept out of the repo.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Once;

use shadelab::check::{Checker, FileReport};
use shadelab::corpus;
use shadelab::diag::{Diagnostic, Origin, Severity};
use shadelab::glsl::source::{self, FsLoader, SourceLoader};
use shadelab::glsl::token::{self, Kind, Token};
use shadelab::glsl::validate::Verdict;
use shadelab::glsl::{builtins, syntax};
use shadelab::stage::Stage;

/// Prints past libtest's capture (it captures the print macros, not the
/// stderr handle), so skips and figures show in every CI log.
macro_rules! say {
    ($($arg:tt)*) => {{
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// The share of kept mutants whose first naga-path error is on the broken
/// line: the bar of the front-end issue. Measured 99.5% with the piglit
/// corpus and 100% without it (before the typed checker: 66.8% and 62.6%).
const MIN_ON_LINE: f64 = 0.98;

/// Per-kind floors apply only to kinds with at least this many kept mutants.
const MIN_KEPT_FOR_A_FLOOR: usize = 20;

/// Mutants kept per kind per shader, and candidates tried to get them.
const KEEP_PER_KIND: usize = 3;
const TRIES_PER_KIND: usize = 6;
/// Misses listed in the log.
const MISSES_SHOWN: usize = 40;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
enum Mutation {
    Semicolon,
    Misspelt,
    VectorSize,
    MissingArg,
    WriteUniform,
    Swizzle,
}

impl Mutation {
    const ALL: [Mutation; 6] = [
        Mutation::Semicolon,
        Mutation::Misspelt,
        Mutation::VectorSize,
        Mutation::MissingArg,
        Mutation::WriteUniform,
        Mutation::Swizzle,
    ];

    /// A few points under the measured share (with and without piglit).
    fn floor(self) -> f64 {
        // Measured with piglit / without: semicolon 99.0% / 100%, the
        // other kinds 98.9–100% / 100%. A kind may miss a few mutants of
        // shaders naga cannot check at all (token pasting), not more.
        match self {
            Mutation::Semicolon | Mutation::MissingArg => 0.95,
            Mutation::Misspelt
            | Mutation::VectorSize
            | Mutation::WriteUniform
            | Mutation::Swizzle => 0.97,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Mutation::Semicolon => "semicolon",
            Mutation::Misspelt => "misspelt",
            Mutation::VectorSize => "vector_size",
            Mutation::MissingArg => "missing_arg",
            Mutation::WriteUniform => "write_uniform",
            Mutation::Swizzle => "swizzle",
        }
    }
}

/// A shader to mutate.
struct Source {
    path: PathBuf,
    /// The path shown in the log (relative to its corpus).
    name: String,
    stage: Stage,
    link: bool,
}

/// One edit on one line of the root file.
#[derive(Debug, Clone)]
struct Edit {
    line: u32,
    start: usize,
    end: usize,
    with: String,
    /// Another line that also counts as on target (the code line after a dropped `;`).
    also: Option<u32>,
}

impl Edit {
    fn apply(&self, text: &str) -> String {
        format!("{}{}{}", &text[..self.start], self.with, &text[self.end..])
    }
}

/// Serves the mutant for the root file and reads every other file (includes) from disk.
struct Overlay<'a> {
    root: &'a Path,
    text: &'a str,
}

impl SourceLoader for Overlay<'_> {
    fn load(&mut self, path: &Path) -> std::io::Result<String> {
        if path == self.root {
            Ok(self.text.to_string())
        } else {
            std::fs::read_to_string(path)
        }
    }
}

/// A fixed-seed xorshift64*, seeded per shader and kind so that adding a
/// shader does not reshuffle the others.
struct Rng(u64);

impl Rng {
    fn new(name: &str, kind: Mutation) -> Self {
        // FNV-1a over the name and the kind.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in name.bytes().chain(kind.name().bytes()) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        Rng(h | 1)
    }

    fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            let j = self.below(i + 1);
            items.swap(i, j);
        }
    }
}

const KEYWORDS: &[&str] = &[
    "attribute",
    "const",
    "uniform",
    "varying",
    "layout",
    "centroid",
    "flat",
    "smooth",
    "noperspective",
    "break",
    "continue",
    "do",
    "for",
    "while",
    "switch",
    "case",
    "default",
    "if",
    "else",
    "in",
    "out",
    "inout",
    "true",
    "false",
    "invariant",
    "discard",
    "return",
    "struct",
    "precision",
    "highp",
    "mediump",
    "lowp",
    "sizeof",
];

fn is_type(name: &str, structs: &HashSet<String>) -> bool {
    syntax::is_builtin_type(name) || structs.contains(name)
}

/// Which component count a `vecN`/`ivecN`/`uvecN`/`bvecN` type name has.
fn vector_size(name: &str) -> Option<(&str, u8)> {
    for prefix in ["vec", "ivec", "uvec", "bvec"] {
        if let Some(rest) = name.strip_prefix(prefix)
            && let [d @ b'2'..=b'4'] = rest.as_bytes()
        {
            return Some((prefix, d - b'0'));
        }
    }
    None
}

/// A value of a uniform's type, for `write_uniform`.
fn zero_value(ty: &str) -> Option<String> {
    Some(match ty {
        "float" => "0.0".into(),
        "int" => "0".into(),
        "uint" => "0u".into(),
        "bool" => "false".into(),
        _ => match vector_size(ty) {
            Some(("vec", _)) => format!("{ty}(0.0)"),
            Some(("ivec", _)) => format!("{ty}(0)"),
            Some(("uvec", _)) => format!("{ty}(0u)"),
            Some(("bvec", _)) => format!("{ty}(false)"),
            _ if ty.starts_with("mat") && is_type(ty, &HashSet::new()) => format!("{ty}(1.0)"),
            _ => return None,
        },
    })
}

/// What the whole shader (includes expanded) declares.
#[derive(Default)]
struct Names {
    /// Every identifier anywhere, directives included: a typo must not land on one.
    all: HashSet<String>,
    structs: HashSet<String>,
    /// Variables, parameters, functions and macros.
    declared: HashSet<String>,
    /// The declared types of each name (several when scopes disagree).
    types: HashMap<String, HashSet<String>>,
    /// Non-array uniforms of a basic type, in order of declaration.
    uniforms: Vec<(String, String)>,
}

fn code_tokens(text: &str) -> Vec<Token> {
    token::tokenize(text)
        .into_iter()
        .filter(|t| !t.is_trivia() && !t.directive)
        .collect()
}

fn names_of(text: &str) -> Names {
    let all_tokens = token::tokenize(text);
    let mut n = Names::default();
    for (i, t) in all_tokens.iter().enumerate() {
        if t.kind == Kind::Ident {
            n.all.insert(t.text(text).to_string());
        }
        // `#define NAME`: a macro the shader declares.
        if t.directive && t.text(text) == "define" {
            let next = all_tokens[i + 1..].iter().find(|t| !t.is_trivia());
            if let Some(name) = next.filter(|t| t.kind == Kind::Ident && t.directive) {
                n.declared.insert(name.text(text).to_string());
            }
        }
    }
    let code = code_tokens(text);
    let s = |i: usize| code.get(i).map_or("", |t: &Token| t.text(text));
    for i in 0..code.len() {
        if s(i) == "struct" && code.get(i + 1).is_some_and(|t| t.kind == Kind::Ident) {
            n.structs.insert(s(i + 1).to_string());
        }
    }
    for i in 0..code.len().saturating_sub(1) {
        let (ty, name) = (s(i), s(i + 1));
        if is_type(ty, &n.structs)
            && code[i + 1].kind == Kind::Ident
            && !is_type(name, &n.structs)
            && !KEYWORDS.contains(&name)
            && (i == 0 || s(i - 1) != ".")
        {
            n.declared.insert(name.to_string());
            n.types
                .entry(name.to_string())
                .or_default()
                .insert(ty.to_string());
        }
    }
    for i in 0..code.len() {
        if s(i) != "uniform" {
            continue;
        }
        let mut j = i + 1;
        while matches!(s(j), "highp" | "mediump" | "lowp") {
            j += 1;
        }
        let (ty, name) = (s(j), s(j + 1));
        if zero_value(ty).is_some()
            && code.get(j + 1).is_some_and(|t| t.kind == Kind::Ident)
            && s(j + 2) != "["
        {
            n.uniforms.push((name.to_string(), ty.to_string()));
        }
    }
    n
}

/// `;` that end a line, outside `for (...)` headers. The next code line counts too.
fn semicolons(text: &str) -> Vec<Edit> {
    let all = token::tokenize(text);
    let mut out = Vec::new();
    let mut depth = 0i32;
    for (i, t) in all.iter().enumerate() {
        if t.is_trivia() || t.directive {
            continue;
        }
        match t.text(text) {
            "(" => depth += 1,
            ")" => depth -= 1,
            ";" if depth == 0 => {
                let rest = &all[i + 1..];
                let ends_line = rest
                    .iter()
                    .find(|r| !matches!(r.kind, Kind::Space | Kind::BlockComment))
                    .is_none_or(|r| matches!(r.kind, Kind::Newline | Kind::LineComment));
                let next_line = rest
                    .iter()
                    .find(|r| !r.is_trivia() && !r.directive)
                    .map(|r| r.line);
                if ends_line && let Some(next) = next_line {
                    out.push(Edit {
                        line: t.line,
                        start: t.start,
                        end: t.end,
                        with: String::new(),
                        also: Some(next),
                    });
                }
            }
            _ => {}
        }
    }
    out
}

fn is_assignment(op: &str) -> bool {
    matches!(
        op,
        "=" | "+=" | "-=" | "*=" | "/=" | "%=" | "&=" | "|=" | "^=" | "<<=" | ">>="
    )
}

/// A realistic typo of `name` (a changed, dropped or doubled letter) that names nothing.
fn typo(name: &str, names: &Names, rng: &mut Rng) -> Option<String> {
    const ROWS: [&str; 3] = ["qwertyuiop", "asdfghjkl", "zxcvbnm"];
    let neighbours = |c: char| -> Vec<char> {
        let lower = c.to_ascii_lowercase();
        let mut out = Vec::new();
        for row in ROWS {
            if let Some(p) = row.find(lower) {
                let row: Vec<char> = row.chars().collect();
                if p > 0 {
                    out.push(row[p - 1]);
                }
                if p + 1 < row.len() {
                    out.push(row[p + 1]);
                }
            }
        }
        if c.is_ascii_uppercase() {
            out.iter_mut().for_each(|o| *o = o.to_ascii_uppercase());
        }
        out
    };
    let chars: Vec<char> = name.chars().collect();
    let letters: Vec<usize> = (0..chars.len())
        .filter(|&i| chars[i].is_ascii_alphabetic())
        .collect();
    if letters.is_empty() {
        return None;
    }
    for _ in 0..16 {
        let at = letters[rng.below(letters.len())];
        let mut c = chars.clone();
        match rng.below(3) {
            0 => {
                let options = neighbours(chars[at]);
                c[at] = options[rng.below(options.len())];
            }
            1 if chars.len() > 1 => {
                c.remove(at);
            }
            _ => c.insert(at, chars[at]),
        }
        let candidate: String = c.into_iter().collect();
        let valid = candidate
            .chars()
            .next()
            .is_some_and(|f| f.is_ascii_alphabetic() || f == '_');
        if valid
            && candidate != name
            && !names.all.contains(&candidate)
            && !KEYWORDS.contains(&candidate.as_str())
            && !builtins::is_known_name(&candidate)
            && !is_type(&candidate, &names.structs)
        {
            return Some(candidate);
        }
    }
    None
}

/// Identifiers on the right of an assignment that name something declared or built in.
fn misspellings(text: &str, names: &Names, rng: &mut Rng) -> Vec<Edit> {
    let code = code_tokens(text);
    let mut out = Vec::new();
    // The bracket depth of the assignment whose right side we are on; a
    // `layout(location = 0)` closes before the declaration it qualifies.
    let mut assignment: Option<i32> = None;
    let mut depth = 0i32;
    for (i, t) in code.iter().enumerate() {
        let s = t.text(text);
        match s {
            ";" | "{" | "}" => assignment = None,
            "(" | "[" => depth += 1,
            ")" | "]" => {
                depth -= 1;
                if assignment.is_some_and(|d| depth < d) {
                    assignment = None;
                }
            }
            _ if t.kind == Kind::Punct && is_assignment(s) => assignment = Some(depth),
            _ => {}
        }
        let prev = if i > 0 { code[i - 1].text(text) } else { "" };
        let next = code.get(i + 1).map_or("", |n| n.text(text));
        let known = names.declared.contains(s)
            || builtins::is_known_name(s)
            || (s.starts_with("gl_") && s.len() > 3);
        // Not a member, not a name being declared or assigned to.
        if assignment.is_some()
            && t.kind == Kind::Ident
            && known
            && !is_type(s, &names.structs)
            && !KEYWORDS.contains(&s)
            && prev != "."
            && !is_type(prev, &names.structs)
            && !is_assignment(next)
            && let Some(wrong) = typo(s, names, rng)
        {
            out.push(Edit {
                line: t.line,
                start: t.start,
                end: t.end,
                with: wrong,
                also: None,
            });
        }
    }
    out
}

/// `vecN name = ...` declarations, with N changed.
fn vector_sizes(text: &str, rng: &mut Rng) -> Vec<Edit> {
    let code = code_tokens(text);
    let mut out = Vec::new();
    for i in 0..code.len().saturating_sub(2) {
        let ty = code[i].text(text);
        let Some((prefix, size)) = vector_size(ty).filter(|(p, _)| *p != "bvec") else {
            continue;
        };
        if code[i + 1].kind != Kind::Ident || code[i + 2].text(text) != "=" {
            continue;
        }
        let others: Vec<u8> = (2..=4).filter(|&n| n != size).collect();
        let new = others[rng.below(others.len())];
        out.push(Edit {
            line: code[i].line,
            start: code[i].start,
            end: code[i].end,
            with: format!("{prefix}{new}"),
            also: None,
        });
    }
    out
}

/// Calls (not constructors, not definitions) with two or more arguments,
/// the last one dropped; only where the dropped text is on one line.
fn missing_args(text: &str, names: &Names) -> Vec<Edit> {
    let code = code_tokens(text);
    let mut out = Vec::new();
    for i in 0..code.len().saturating_sub(1) {
        let callee = code[i].text(text);
        if code[i].kind != Kind::Ident
            || code[i + 1].text(text) != "("
            || KEYWORDS.contains(&callee)
            || is_type(callee, &names.structs)
        {
            continue;
        }
        if i > 0 {
            let prev = code[i - 1].text(text);
            if prev == "." || is_type(prev, &names.structs) {
                continue;
            }
        }
        let mut depth = 0;
        let mut last_comma = None;
        let mut close = None;
        for (j, t) in code.iter().enumerate().skip(i + 1) {
            match t.text(text) {
                "(" | "[" => depth += 1,
                ")" | "]" => {
                    depth -= 1;
                    if depth == 0 {
                        close = Some(j);
                        break;
                    }
                }
                "," if depth == 1 => last_comma = Some(j),
                _ => {}
            }
        }
        if let (Some(c), Some(p)) = (last_comma, close)
            && code[c].line == code[p].line
        {
            out.push(Edit {
                line: code[c].line,
                start: code[c].start,
                end: code[p].start,
                with: String::new(),
                also: None,
            });
        }
    }
    out
}

/// Lines that start a statement inside a function body, each prefixed with
/// an assignment to a uniform.
fn uniform_writes(text: &str, names: &Names, rng: &mut Rng) -> Vec<Edit> {
    if names.uniforms.is_empty() {
        return Vec::new();
    }
    let code = code_tokens(text);
    let mut out = Vec::new();
    // Whether each open brace opens code (a function body or a block in one).
    let mut braces: Vec<bool> = Vec::new();
    let mut parens = 0i32;
    for (i, t) in code.iter().enumerate() {
        let s = t.text(text);
        let prev = if i > 0 { code[i - 1].text(text) } else { "" };
        let in_code = braces.last() == Some(&true);
        let first_on_line = i == 0 || code[i - 1].line != t.line;
        if first_on_line
            && in_code
            && parens == 0
            && matches!(prev, ";" | "{" | "}")
            && !matches!(s, "}" | "{" | "else" | "case" | "default" | "while")
        {
            let (name, ty) = &names.uniforms[rng.below(names.uniforms.len())];
            let value = zero_value(ty).expect("uniforms are of basic types");
            out.push(Edit {
                line: t.line,
                start: t.start,
                end: t.start,
                with: format!("{name} = {value}; "),
                also: None,
            });
        }
        match s {
            "(" => parens += 1,
            ")" => parens -= 1,
            "{" => {
                let code_brace = matches!(prev, ")" | "else" | "do")
                    || (in_code && matches!(prev, ";" | "{" | "}"));
                braces.push(code_brace);
            }
            "}" => {
                braces.pop();
            }
            _ => {}
        }
    }
    out
}

/// Existing swizzles of a vec2/vec3 (its one declared type visible), with
/// the last component moved past the vector's size.
fn swizzles(text: &str, names: &Names) -> Vec<Edit> {
    const SETS: [&str; 3] = ["xyzw", "rgba", "stpq"];
    let code = code_tokens(text);
    let mut out = Vec::new();
    for i in 0..code.len().saturating_sub(2) {
        let name = code[i].text(text);
        if code[i].kind != Kind::Ident
            || code[i + 1].text(text) != "."
            || code[i + 2].kind != Kind::Ident
            || (i > 0 && code[i - 1].text(text) == ".")
        {
            continue;
        }
        let Some(types) = names.types.get(name).filter(|t| t.len() == 1) else {
            continue;
        };
        let Some((_, size)) = types.iter().next().and_then(|t| vector_size(t)) else {
            continue;
        };
        if size == 4 {
            continue;
        }
        let swizzle = code[i + 2].text(text);
        let Some(set) = SETS
            .iter()
            .find(|set| swizzle.chars().all(|c| set[..size as usize].contains(c)))
        else {
            continue;
        };
        let past = set.as_bytes()[size as usize] as char;
        let end = code[i + 2].end;
        out.push(Edit {
            line: code[i + 2].line,
            start: end - 1,
            end,
            with: past.to_string(),
            also: None,
        });
    }
    out
}

fn candidates(kind: Mutation, text: &str, names: &Names, rng: &mut Rng) -> Vec<Edit> {
    match kind {
        Mutation::Semicolon => semicolons(text),
        Mutation::Misspelt => misspellings(text, names, rng),
        Mutation::VectorSize => vector_sizes(text, rng),
        Mutation::MissingArg => missing_args(text, names),
        Mutation::WriteUniform => uniform_writes(text, names, rng),
        Mutation::Swizzle => swizzles(text, names),
    }
}

fn disable_mesa_cache() {
    static ENV: Once = Once::new();
    ENV.call_once(|| {
        // SAFETY: runs once, before this process makes any GL or EGL call.
        unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    });
}

fn shader_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            shader_files(&path, out);
        } else {
            out.push(path);
        }
    }
}

/// The `.vert` and `.frag` files among `files`, in order, named by their
/// path under `base` after `prefix`.
fn push_shaders(out: &mut Vec<Source>, mut files: Vec<PathBuf>, base: &Path, prefix: &str) {
    files.sort();
    for path in files {
        let stage = match path.extension().and_then(|e| e.to_str()) {
            Some("vert") => Stage::Vertex,
            Some("frag") => Stage::Fragment,
            _ => continue,
        };
        let name = format!(
            "{prefix}{}",
            path.strip_prefix(base).unwrap_or(&path).display()
        );
        out.push(Source {
            path,
            name,
            stage,
            link: false,
        });
    }
}

fn sources() -> Vec<Source> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    match std::env::var_os("SHADELAB_PIGLIT") {
        None => say!(
            "SKIPPED (part): mutation lines on piglit: SHADELAB_PIGLIT is not set (.ci/run sets it to ../shared/corpus/piglit)"
        ),
        Some(dir) => {
            let dir = PathBuf::from(dir);
            let cases =
                corpus::read_manifest(&dir.join("manifest.tsv")).expect("the manifest reads");
            for case in cases.into_iter().filter(|c| c.expect_pass) {
                if case.stage == Stage::Geometry {
                    continue;
                }
                let name = format!(
                    "piglit/{}",
                    case.path.strip_prefix(&dir).unwrap_or(&case.path).display()
                );
                out.push(Source {
                    path: case.path,
                    name,
                    stage: case.stage,
                    link: case.check_link,
                });
            }
        }
    }
    // A folder of shaders from elsewhere, to measure on (never in CI).
    if let Some(dir) = std::env::var_os("SHADELAB_MUTATION_EXTRA") {
        let dir = PathBuf::from(dir);
        let mut files = Vec::new();
        shader_files(&dir, &mut files);
        push_shaders(&mut out, files, &dir, "extra/");
    }
    for folder in ["shaders", "tests/shaders/tutorial"] {
        let dir = root.join(folder);
        if !dir.is_dir() {
            say!("SKIPPED (part): mutation lines on {folder}/: no such folder");
            continue;
        }
        let mut files = Vec::new();
        if folder == "shaders" {
            // The shipped shaders; shaders/include/ holds only includes.
            files.extend(
                std::fs::read_dir(&dir)
                    .expect("shaders/ reads")
                    .flatten()
                    .map(|e| e.path())
                    .filter(|p| p.is_file()),
            );
        } else {
            shader_files(&dir, &mut files);
        }
        push_shaders(&mut out, files, root, "");
    }
    out
}

/// The naga path's first error with a line (what `first_error_line(false)` reads).
fn first_naga_error(report: &FileReport) -> Option<&Diagnostic> {
    report
        .diagnostics
        .iter()
        .filter(|d| d.is_error() && d.origin != Origin::Driver)
        .find(|d| d.line().is_some())
}

struct Outcome {
    source: String,
    kind: Mutation,
    line: u32,
    hit: bool,
    /// Why not, for a miss.
    category: String,
    reported: String,
    message: String,
    driver_line: Option<u32>,
    excerpt: String,
}

fn score(
    source: &Source,
    original: Verdict,
    kind: Mutation,
    edit: &Edit,
    mutant: &str,
    report: &FileReport,
) -> Outcome {
    let first = first_naga_error(report);
    assert_eq!(
        first.and_then(Diagnostic::line),
        report.first_error_line(false),
        "the first naga-path error line is read as check.rs reads it"
    );
    let loc = first.and_then(|d| d.location.as_ref());
    let in_file = loc.is_some_and(|l| l.file == source.path);
    let line = loc.map(|l| l.line);
    let on_target = in_file && line.is_some_and(|l| l == edit.line || Some(l) == edit.also);
    let hit = report.naga_verdict == Verdict::Error && on_target;
    let code_line = |n: u32| code_tokens(mutant).iter().any(|t| t.line == n);
    let category = match (report.naga_verdict, loc) {
        _ if hit => String::new(),
        _ if original == Verdict::Error => {
            "the original is already rejected by the naga path".into()
        }
        (Verdict::Unchecked, _) if original == Verdict::Unchecked => {
            // naga's own errors in an unchecked file become notes.
            let noted = report.diagnostics.iter().any(|d| {
                d.severity == Severity::Note
                    && d.message.starts_with("(not blocking")
                    && d.location.as_ref().is_some_and(|l| {
                        l.file == source.path && (l.line == edit.line || Some(l.line) == edit.also)
                    })
            });
            if noted {
                "unchecked file (naga's error on the line demoted to a note)".into()
            } else {
                "unchecked file (nothing on the line)".into()
            }
        }
        (Verdict::Unchecked, _) => "unchecked mutant (the mistake made naga give up)".into(),
        (Verdict::Ok, _) => "naga path accepts the mutant".into(),
        (Verdict::Error, None) => "error without a line".into(),
        (Verdict::Error, Some(_)) if !in_file => "error in another file".into(),
        (Verdict::Error, Some(l)) if !code_line(l.line) => {
            "error on a line without code (blank, comment, directive)".into()
        }
        (Verdict::Error, Some(l)) if l.line < edit.line => "error on an earlier line".into(),
        (Verdict::Error, Some(_)) => "error on a later line".into(),
    };
    let reported = match loc {
        Some(l) if in_file => l.line.to_string(),
        Some(l) => format!(
            "{}:{}",
            l.file.file_name().map_or_else(
                || l.file.display().to_string(),
                |f| f.to_string_lossy().into_owned()
            ),
            l.line
        ),
        None => "-".into(),
    };
    let message = match first {
        Some(d) => format!(
            "[{}] {}",
            d.origin.as_str(),
            d.message.lines().next().unwrap_or("")
        ),
        None => format!("(naga {})", report.naga_verdict.as_str()),
    };
    let driver_line = report
        .diagnostics
        .iter()
        .filter(|d| d.is_error() && d.origin == Origin::Driver)
        .find_map(Diagnostic::line);
    let excerpt = mutant
        .lines()
        .nth(edit.line as usize - 1)
        .unwrap_or("")
        .trim()
        .chars()
        .take(90)
        .collect();
    Outcome {
        source: source.name.clone(),
        kind,
        line: edit.line,
        hit,
        category,
        reported,
        message,
        driver_line,
        excerpt,
    }
}

#[test]
fn first_error_is_on_the_broken_line() {
    disable_mesa_cache();
    let sources = sources();
    assert!(!sources.is_empty(), "no shaders to mutate");
    let mut checker = Checker::new(true);

    let mut generated: BTreeMap<Mutation, usize> = BTreeMap::new();
    let mut outcomes: Vec<Outcome> = Vec::new();
    let mut driver_rejects_original = Vec::new();
    let mut naga_rejects_original = Vec::new();
    let mut unchecked_original: BTreeMap<String, usize> = BTreeMap::new();
    let mut unchecked_files = 0;
    let mut driver_checked = false;
    for source in &sources {
        // As `check` reads it: bytes that are not UTF-8 only in comments
        // are read; a file with them elsewhere is no valid shader to break.
        let bytes = std::fs::read(&source.path)
            .unwrap_or_else(|e| panic!("{}: {e}", source.path.display()));
        let Ok(original) = shadelab::glsl::source::decode(bytes) else {
            say!("  not UTF-8 outside comments, left out: {}", source.name);
            continue;
        };
        let base = checker.check_file(&source.path, source.stage, source.link);
        match base.driver_ok {
            None if !driver_checked => {
                say!(
                    "SKIPPED: mutation lines: no headless GL driver, so no mutant can be confirmed: {}",
                    base.diagnostics
                        .iter()
                        .filter(|d| d.origin == Origin::Driver)
                        .map(|d| d.message.as_str())
                        .collect::<Vec<_>>()
                        .join("; ")
                );
                return;
            }
            Some(true) => {}
            _ => {
                driver_rejects_original.push(source.name.clone());
                continue;
            }
        }
        driver_checked = true;
        match base.naga_verdict {
            Verdict::Error => naga_rejects_original.push(format!(
                "{} ({})",
                source.name,
                first_naga_error(&base).map_or_else(
                    || "no located error".to_string(),
                    |d| format!("{}: {}", d.line().unwrap_or(0), d.message)
                )
            )),
            Verdict::Unchecked => {
                for d in &base.diagnostics {
                    if let Some(what) = d.message.strip_prefix("naga cannot check ") {
                        let what = what.split(';').next().unwrap_or(what).to_string();
                        *unchecked_original.entry(what).or_insert(0) += 1;
                    }
                }
                unchecked_files += 1;
            }
            Verdict::Ok => {}
        }
        let expanded = source::expand(&source.path, &mut FsLoader).expect("the original expands");
        let names = names_of(&expanded.text);
        let line_count = original.lines().count();
        for kind in Mutation::ALL {
            let mut rng = Rng::new(&source.name, kind);
            let mut sites = candidates(kind, &original, &names, &mut rng);
            rng.shuffle(&mut sites);
            let mut used_lines = HashSet::new();
            let (mut tried, mut kept) = (0, 0);
            for edit in sites {
                if tried == TRIES_PER_KIND || kept == KEEP_PER_KIND {
                    break;
                }
                if !used_lines.insert(edit.line) {
                    continue;
                }
                let mutant = edit.apply(&original);
                assert_eq!(
                    mutant.lines().count(),
                    line_count,
                    "a mutant keeps the lines"
                );
                tried += 1;
                let mut loader = Overlay {
                    root: &source.path,
                    text: &mutant,
                };
                let report =
                    checker.check_with(&source.path, source.stage, source.link, &mut loader);
                if report.driver_ok != Some(false) {
                    continue;
                }
                kept += 1;
                outcomes.push(score(
                    source,
                    base.naga_verdict,
                    kind,
                    &edit,
                    &mutant,
                    &report,
                ));
            }
            *generated.entry(kind).or_default() += tried;
        }
    }

    say!(
        "mutation lines: {} shaders, {} rejected by the driver as written (not mutated), {} unchecked by naga as written, {} rejected by the naga path as written",
        sources.len(),
        driver_rejects_original.len(),
        unchecked_files,
        naga_rejects_original.len(),
    );
    for (what, count) in &unchecked_original {
        say!("  unchecked as written, {count} times: naga cannot check {what}");
    }
    for name in &driver_rejects_original {
        say!("  driver rejects as written: {name}");
    }
    for name in &naga_rejects_original {
        say!("  naga path rejects as written: {name}");
    }
    let figure = |hits: usize, kept: usize| {
        if kept == 0 {
            0.0
        } else {
            hits as f64 / kept as f64
        }
    };
    let mut per_kind = BTreeMap::new();
    for kind in Mutation::ALL {
        let kept = outcomes.iter().filter(|o| o.kind == kind).count();
        let hits = outcomes.iter().filter(|o| o.kind == kind && o.hit).count();
        let gen_count = generated.get(&kind).copied().unwrap_or(0);
        say!(
            "  {:<13} {:>4}/{:<4} on the line ({:5.1}%), {} generated, {} kept",
            kind.name(),
            hits,
            kept,
            figure(hits, kept) * 100.0,
            gen_count,
            kept
        );
        per_kind.insert(kind, figure(hits, kept));
    }
    let kept = outcomes.len();
    let hits = outcomes.iter().filter(|o| o.hit).count();
    let total_generated: usize = generated.values().sum();
    let overall = figure(hits, kept);
    say!(
        "  {:<13} {:>4}/{:<4} on the line ({:5.1}%), {} generated, {} kept",
        "overall",
        hits,
        kept,
        overall * 100.0,
        total_generated,
        kept
    );
    let mut categories: BTreeMap<(&str, Mutation), usize> = BTreeMap::new();
    for o in outcomes.iter().filter(|o| !o.hit) {
        *categories.entry((o.category.as_str(), o.kind)).or_default() += 1;
    }
    say!("  misses by cause:");
    for ((category, kind), count) in &categories {
        say!("    {count:>4} {category} ({})", kind.name());
    }
    // Examples from every cause in turn, so that one common cause does not hide the others.
    let mut by_cause: BTreeMap<&str, Vec<&Outcome>> = BTreeMap::new();
    for o in outcomes.iter().filter(|o| !o.hit) {
        by_cause.entry(o.category.as_str()).or_default().push(o);
    }
    let all_misses = std::env::var_os("SHADELAB_MUTATION_ALL_MISSES").is_some();
    let mut shown = Vec::new();
    for round in 0.. {
        let before = shown.len();
        for misses in by_cause.values() {
            if let Some(o) = misses.get(round) {
                shown.push(*o);
            }
        }
        if shown.len() == before || (!all_misses && shown.len() >= MISSES_SHOWN) {
            break;
        }
    }
    if !all_misses {
        shown.truncate(MISSES_SHOWN);
    }
    shown.sort_by_key(|o| (o.category.as_str(), o.kind, o.source.as_str(), o.line));
    let miss_count = outcomes.len() - hits;
    say!(
        "  {} of {miss_count} misses, every cause in turn (file:line kind -> reported line; driver's line; first error | mutated line; SHADELAB_MUTATION_ALL_MISSES=1 lists all):",
        shown.len()
    );
    let mut cause = "";
    for o in shown {
        if o.category != cause {
            cause = &o.category;
            say!("   {cause}:");
        }
        say!(
            "    {}:{} {} -> {}; driver {}; {} | {}",
            o.source,
            o.line,
            o.kind.name(),
            o.reported,
            o.driver_line.map_or_else(|| "-".into(), |l| l.to_string()),
            o.message,
            o.excerpt
        );
    }

    assert!(kept > 0, "the driver rejected no mutant");
    let low: Vec<String> = Mutation::ALL
        .iter()
        .filter(|k| {
            outcomes.iter().filter(|o| o.kind == **k).count() >= MIN_KEPT_FOR_A_FLOOR
                && per_kind[*k] < k.floor()
        })
        .map(|k| {
            format!(
                "{} {:.1}% < {:.0}%",
                k.name(),
                per_kind[k] * 100.0,
                k.floor() * 100.0
            )
        })
        .collect();
    assert!(
        low.is_empty(),
        "kinds below their floor: {}",
        low.join(", ")
    );
    assert!(
        overall >= MIN_ON_LINE,
        "first errors on the broken line for {:.1}% of {kept} mutants, below {:.0}%",
        overall * 100.0,
        MIN_ON_LINE * 100.0
    );
}

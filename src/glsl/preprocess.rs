//! The preprocessor the typed checker reads through: active `#if` branches
//! and macro expansion, on our own tokens.
//!
//! naga runs its own preprocessor on the bridged text; the checker needs the
//! same view of the user's text (a `#define NR_LIGHTS 4` is a number, a
//! disabled `#ifdef` branch is not code) while keeping every token's place in
//! the user's text. An expanded token takes the place of its macro's use, so
//! a diagnostic inside a macro lands on the line that used it.
//!
//! Whatever this preprocessor cannot follow exactly (token pasting,
//! stringizing, a runaway expansion) makes it give up: the checker then stays
//! silent and naga judges alone. It never guesses.

use naga::FastHashMap as HashMap;
use std::borrow::Cow;

use super::limits::MAX_EXPANDED_TOKENS;
use super::token::{Kind, Token};

/// A token after preprocessing, placed where the user wrote it (or, for a
/// token of a macro's expansion, where the macro was used).
#[derive(Debug, Clone)]
pub struct PpToken<'a> {
    pub text: Cow<'a, str>,
    pub kind: Kind,
    /// Byte offset, 1-based line and column in the expanded source.
    pub offset: usize,
    pub line: u32,
    pub column: u32,
    /// Whether the token came out of a macro expansion.
    pub from_macro: bool,
}

/// Why the preprocessor stopped; the checker then leaves the shader to naga.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GiveUp {
    /// `#` in a macro body, a `##` at its start or end, or a paste that
    /// makes no single token: naga's preprocessor and the driver judge.
    Pasting,
    /// An expansion past [`MAX_EXPANDED_TOKENS`] (hostile `#define`
    /// doubling), at the 1-based line and column of the macro use.
    Budget { line: u32, column: u32 },
    /// Macros or `#if` parentheses nested past what the preprocessor follows.
    Depth,
    /// An `#if` the evaluator cannot read, or a division by zero in one.
    Condition,
    /// A macro called with the wrong number of arguments (naga says so).
    Arguments,
}

/// Macro and `#if` nesting followed before giving up (no real shader nests
/// macros this deep; the token budget is [`MAX_EXPANDED_TOKENS`]).
const DEPTH_BUDGET: usize = 64;

#[derive(Debug, Clone)]
struct Macro<'a> {
    params: Option<Vec<Cow<'a, str>>>,
    body: Vec<PpToken<'a>>,
}

/// Joins a macro body's substituted pieces (one per body token), pasting
/// the tokens on either side of each `##` of the body into one token.
fn paste<'a>(
    pieces: Vec<Vec<PpToken<'a>>>,
    body: &[PpToken<'a>],
) -> Result<Vec<PpToken<'a>>, GiveUp> {
    let mut out: Vec<PpToken<'a>> = Vec::new();
    let mut glue = false;
    for (piece, b) in pieces.into_iter().zip(body) {
        if b.text == "##" {
            glue = true;
            continue;
        }
        let mut piece = piece.into_iter();
        if std::mem::take(&mut glue) {
            // An empty argument pastes nothing.
            if let (Some(left), Some(right)) = (out.pop(), piece.next()) {
                let text = format!("{}{}", left.text, right.text);
                let tokens = super::token::tokenize(&text);
                let [one] = tokens.as_slice() else {
                    // Pasting must make one token (`+` and `x` do not).
                    return Err(GiveUp::Pasting);
                };
                out.push(PpToken {
                    kind: one.kind,
                    text: Cow::Owned(text),
                    ..left
                });
            }
        }
        out.extend(piece);
    }
    Ok(out)
}

/// The code tokens as written, no directive obeyed and no macro expanded:
/// what the bridge reads when the preprocessor gives up ([`GiveUp`]), so
/// that it still sees every declaration (each branch of an `#if` too).
pub fn verbatim<'a>(src: &'a str, tokens: &[Token]) -> Vec<PpToken<'a>> {
    tokens
        .iter()
        .filter(|t| !t.is_trivia() && !t.directive)
        .map(|&t| PpToken::of(src, t))
        .collect()
}

/// The words after the `#` of the preprocessor line at token `i`, and the
/// index of its newline.
fn directive_words<'a>(src: &'a str, tokens: &[Token], i: usize) -> (Vec<PpToken<'a>>, usize) {
    let (words, end) = super::token::directive_tokens(tokens, i);
    let words = words
        .iter()
        .skip(1)
        .map(|&w| PpToken::of(src, tokens[w]))
        .collect();
    (words, end)
}

/// Which of `tokens` lie in a branch the preprocessor surely skips, read
/// with the directives alone and leniently, as the include expander reads
/// them (an `#if` it cannot read keeps its branches, and it never gives
/// up): the lint's active code, from the same `#if` evaluation as ours.
pub fn surely_skipped(src: &str, tokens: &[Token], predefined: &[(String, String)]) -> Vec<bool> {
    let mut p = Preprocessor::with(predefined, 0);
    let mut branches: Vec<Branch> = Vec::new();
    let mut skipped = vec![false; tokens.len()];
    let mut i = 0;
    while i < tokens.len() {
        if tokens[i].directive {
            let (words, end) = directive_words(src, tokens, i);
            let _ = p.directive(&mut branches, &words, false);
            i = end + 1;
            continue;
        }
        skipped[i] = active(&branches) == Some(false);
        i += 1;
    }
    skipped
}

/// [`preprocess`], or, where it gives up, the tokens as written
/// ([`verbatim`]): for a reader of the tree that needs no reason why.
pub fn preprocess_or_verbatim<'a>(
    src: &'a str,
    tokens: &[Token],
    predefined: &'a [(String, String)],
) -> Vec<PpToken<'a>> {
    preprocess(src, tokens, predefined).unwrap_or_else(|_| verbatim(src, tokens))
}

/// Preprocesses `tokens` of `src`. `predefined` are the version's macros
/// (`__VERSION__`, `GL_core_profile`, …).
pub fn preprocess<'a>(
    src: &'a str,
    tokens: &[Token],
    predefined: &'a [(String, String)],
) -> Result<Vec<PpToken<'a>>, GiveUp> {
    let mut p = Preprocessor::with(predefined, tokens.len() / 2);
    let mut branches: Vec<Branch> = Vec::new();
    let mut pending: Vec<PpToken<'a>> = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        let t = tokens[i];
        if t.directive {
            let (words, end) = directive_words(src, tokens, i);
            // Code before a directive is expanded with the macros defined so far.
            p.flush(&mut pending)?;
            p.directive(&mut branches, &words, true)?;
            // Past the directive's newline (it belongs to the directive).
            i = end + 1;
            continue;
        }
        if !t.is_trivia() && active(&branches) == Some(true) {
            pending.push(PpToken::of(src, t));
        }
        i += 1;
    }
    p.flush(&mut pending)?;
    Ok(p.out)
}

struct Preprocessor<'a> {
    macros: HashMap<Cow<'a, str>, Macro<'a>>,
    out: Vec<PpToken<'a>>,
    produced: usize,
    /// The user's place of the token being expanded (for the budget's error).
    site: (u32, u32),
    /// A `#define` or `#undef` ran where the lenient reading could not tell
    /// whether its branch was live, so no macro is known for sure any more.
    uncertain: bool,
}

impl<'a> Preprocessor<'a> {
    /// A preprocessor that knows the version's macros.
    fn with(predefined: &'a [(String, String)], capacity: usize) -> Self {
        let mut p = Preprocessor {
            macros: HashMap::default(),
            out: Vec::with_capacity(capacity),
            produced: 0,
            site: (0, 0),
            uncertain: false,
        };
        for (name, value) in predefined {
            let body = super::token::tokenize(value)
                .into_iter()
                .filter(|t| !t.is_trivia())
                .map(|t| PpToken {
                    text: Cow::Borrowed(t.text(value)),
                    kind: t.kind,
                    offset: 0,
                    line: 0,
                    column: 0,
                    from_macro: true,
                })
                .collect();
            p.macros
                .insert(Cow::Borrowed(name.as_str()), Macro { params: None, body });
        }
        p
    }

    fn flush(&mut self, pending: &mut Vec<PpToken<'a>>) -> Result<(), GiveUp> {
        if pending.is_empty() {
            return Ok(());
        }
        let input = std::mem::take(pending);
        if self.macros.is_empty() {
            self.out.extend(input);
            return Ok(());
        }
        let mut out = std::mem::take(&mut self.out);
        let result = self.expand(input, &mut Vec::new(), 0, &mut out);
        self.out = out;
        result
    }

    /// One directive, from the words after its `#` (the name first).
    /// `strict`: an unreadable condition gives up (the checker's reading);
    /// otherwise it makes a branch of unknown state (the include expander's).
    fn directive(
        &mut self,
        branches: &mut Vec<Branch>,
        words: &[PpToken<'a>],
        strict: bool,
    ) -> Result<(), GiveUp> {
        let parent = active(branches);
        let word = words.first().map_or("", |w| w.text.as_ref());
        let rest = words.get(1..).unwrap_or(&[]);
        let holds = |p: &mut Self, word: &str| match p.condition(word, rest, strict) {
            Ok(c) => Ok(Some(c)),
            Err(e) if strict => Err(e),
            Err(_) => Ok(None),
        };
        match word {
            "if" | "ifdef" | "ifndef" => {
                let c = if parent == Some(false) {
                    Some(false)
                } else {
                    holds(self, word)?
                };
                branches.push(Branch {
                    this: c,
                    taken: c,
                    parent,
                });
            }
            "elif" => {
                let Some(top) = branches.last().copied() else {
                    return Ok(());
                };
                let c = if top.taken == Some(true) || top.parent == Some(false) {
                    Some(false)
                } else {
                    and3(top.taken.map(|t| !t), holds(self, "if")?)
                };
                if let Some(top) = branches.last_mut() {
                    top.this = c;
                    top.taken = or3(top.taken, c);
                }
            }
            "else" => {
                if let Some(top) = branches.last_mut() {
                    top.this = top.taken.map(|t| !t);
                    top.taken = Some(true);
                }
            }
            "endif" => {
                branches.pop();
            }
            "define" | "undef" if parent.is_none() => self.uncertain = true,
            "define" if parent == Some(true) => match self.define(rest) {
                Err(_) if !strict => self.uncertain = true,
                other => other?,
            },
            "undef" if parent == Some(true) => {
                if let Some(name) = rest.first() {
                    self.macros.remove(name.text.as_ref());
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// `#define NAME body` or `#define NAME(params) body`, from the words after `define`.
    fn define(&mut self, words: &[PpToken<'a>]) -> Result<(), GiveUp> {
        let Some(name) = words.first() else {
            return Ok(());
        };
        if name.kind != Kind::Ident {
            return Ok(());
        }
        // A function-like macro has `(` right after its name, with no space.
        let function_like = words
            .get(1)
            .is_some_and(|t| t.text == "(" && t.offset == name.offset + name.text.len());
        let mut params = None;
        let mut body_from = 1;
        if function_like {
            let mut names = Vec::new();
            let mut k = 2;
            while k < words.len() && words[k].text != ")" {
                if words[k].kind == Kind::Ident {
                    names.push(words[k].text.clone());
                } else if words[k].text == "..." || words[k].text == "." {
                    return Err(GiveUp::Pasting);
                }
                k += 1;
            }
            params = Some(names);
            body_from = k + 1;
        }
        let body: Vec<PpToken<'a>> = words
            .get(body_from..)
            .unwrap_or(&[])
            .iter()
            .map(|t| PpToken {
                from_macro: true,
                ..t.clone()
            })
            .collect();
        // `#` (stringizing: GLSL has no strings) and a `##` with nothing
        // on one side are left to naga's preprocessor and the driver.
        let dangling = |t: Option<&PpToken>| t.is_none_or(|t| t.text == "##");
        if body.iter().any(|t| t.text == "#")
            || (!body.is_empty() && (dangling(body.first()) || dangling(body.last())))
        {
            return Err(GiveUp::Pasting);
        }
        self.macros
            .insert(name.text.clone(), Macro { params, body });
        Ok(())
    }

    /// Expands `input` into `out`; `disabled` are the macros being expanded
    /// (a macro never expands inside itself).
    fn expand(
        &mut self,
        input: Vec<PpToken<'a>>,
        disabled: &mut Vec<Cow<'a, str>>,
        depth: usize,
        out: &mut Vec<PpToken<'a>>,
    ) -> Result<(), GiveUp> {
        if depth > DEPTH_BUDGET {
            return Err(GiveUp::Depth);
        }
        let mut i = 0;
        while i < input.len() {
            let t = &input[i];
            self.site = (t.line, t.column);
            let macro_ = (t.kind == Kind::Ident && !disabled.contains(&t.text))
                .then(|| self.macros.get(&t.text))
                .flatten();
            let Some(m) = macro_ else {
                let mut t = input[i].clone();
                // The built-in macros of every GLSL version that are no
                // `#define`: the line of their use, and source string 0.
                if t.kind == Kind::Ident && matches!(t.text.as_ref(), "__LINE__" | "__FILE__") {
                    let value = if t.text == "__LINE__" { t.line } else { 0 };
                    t.text = Cow::Owned(value.to_string());
                    t.kind = Kind::Number;
                    t.from_macro = true;
                }
                out.push(t);
                self.count(1)?;
                i += 1;
                continue;
            };
            let m = m.clone();
            let site = input[i].clone();
            let mut body: Vec<PpToken<'a>>;
            match &m.params {
                None => {
                    body = paste(m.body.iter().map(|b| vec![b.clone()]).collect(), &m.body)?;
                    i += 1;
                }
                Some(params) => {
                    // A function-like macro without `(` is a plain name.
                    if input.get(i + 1).is_none_or(|n| n.text != "(") {
                        out.push(input[i].clone());
                        self.count(1)?;
                        i += 1;
                        continue;
                    }
                    let Some((args, next)) = arguments(&input, i + 1) else {
                        out.push(input[i].clone());
                        self.count(1)?;
                        i += 1;
                        continue;
                    };
                    if args.len() != params.len()
                        && !(params.is_empty() && args.len() == 1 && args[0].is_empty())
                    {
                        return Err(GiveUp::Arguments);
                    }
                    let mut expanded_args = Vec::with_capacity(args.len());
                    for arg in &args {
                        let mut e = Vec::new();
                        self.expand(arg.clone(), disabled, depth + 1, &mut e)?;
                        expanded_args.push(e);
                    }
                    // A parameter beside `##` takes its argument as written.
                    let pasted = |j: usize| {
                        (j > 0 && m.body[j - 1].text == "##")
                            || m.body.get(j + 1).is_some_and(|t| t.text == "##")
                    };
                    let pieces = m
                        .body
                        .iter()
                        .enumerate()
                        .map(|(j, b)| match params.iter().position(|p| *p == b.text) {
                            Some(k) if pasted(j) => args.get(k).cloned().unwrap_or_default(),
                            Some(k) => expanded_args.get(k).cloned().unwrap_or_default(),
                            None => vec![b.clone()],
                        })
                        .collect();
                    body = paste(pieces, &m.body)?;
                    i = next;
                }
            }
            for b in &mut body {
                b.offset = site.offset;
                b.line = site.line;
                b.column = site.column;
                b.from_macro = true;
            }
            self.count(body.len())?;
            disabled.push(site.text.clone());
            let result = self.expand(body, disabled, depth + 1, out);
            disabled.pop();
            result?;
        }
        Ok(())
    }

    fn count(&mut self, n: usize) -> Result<(), GiveUp> {
        self.produced += n;
        if self.produced > MAX_EXPANDED_TOKENS {
            let (line, column) = self.site;
            Err(GiveUp::Budget { line, column })
        } else {
            Ok(())
        }
    }

    /// Whether an `#if`/`#ifdef`/`#ifndef` line holds. Not `strict`, a
    /// name the driver may predefine (`GL_…`, `__…`) or any name left after
    /// expansion makes it unreadable instead of 0.
    fn condition(
        &mut self,
        word: &str,
        rest: &[PpToken<'a>],
        strict: bool,
    ) -> Result<bool, GiveUp> {
        if self.uncertain {
            return Err(GiveUp::Condition);
        }
        let defined = |p: &Self, name: Option<&str>| match name {
            Some(n) if p.macros.contains_key(n) => Ok(true),
            Some(n) if !strict && (n.starts_with("GL_") || n.contains("__")) => {
                Err(GiveUp::Condition)
            }
            _ => Ok(false),
        };
        let name = rest.first().map(|t| t.text.as_ref());
        match word {
            "ifdef" => return defined(self, name),
            "ifndef" => return defined(self, name).map(|d| !d),
            _ => {}
        }
        // `defined X` and `defined(X)` are read before expansion.
        let mut tokens: Vec<PpToken<'a>> = Vec::new();
        let mut k = 0;
        while k < rest.len() {
            if rest[k].text == "defined" {
                let (name, next) = match rest.get(k + 1).map(|t| t.text.as_ref()) {
                    Some("(") => (rest.get(k + 2).map(|t| t.text.as_ref()), k + 4),
                    other => (other, k + 2),
                };
                let value = defined(self, name)?;
                tokens.push(PpToken {
                    text: Cow::Borrowed(if value { "1" } else { "0" }),
                    kind: Kind::Number,
                    from_macro: false,
                    ..rest[k].clone()
                });
                k = next;
                continue;
            }
            tokens.push(rest[k].clone());
            k += 1;
        }
        let mut expanded = Vec::new();
        self.expand(tokens, &mut Vec::new(), 0, &mut expanded)?;
        if !strict && expanded.iter().any(|t| t.kind == Kind::Ident) {
            return Err(GiveUp::Condition);
        }
        let texts: Vec<&str> = expanded.iter().map(|t| t.text.as_ref()).collect();
        let mut e = Eval {
            toks: &texts,
            pos: 0,
            depth: 0,
        };
        let v = e.expr(0)?;
        if e.pos != texts.len() {
            return Err(GiveUp::Condition);
        }
        Ok(v != 0)
    }
}

impl<'a> PpToken<'a> {
    fn of(src: &'a str, t: Token) -> Self {
        PpToken {
            text: Cow::Borrowed(t.text(src)),
            kind: t.kind,
            offset: t.start,
            line: t.line,
            column: t.column,
            from_macro: false,
        }
    }
}

/// One `#if` … `#endif` level. `None` is "cannot tell", which only the
/// lenient reading ([`LineConditions`]) produces.
#[derive(Debug, Clone, Copy)]
struct Branch {
    /// This branch is live, as far as this level goes.
    this: Option<bool>,
    /// Some branch of this level was taken.
    taken: Option<bool>,
    /// The enclosing level is live.
    parent: Option<bool>,
}

fn active(branches: &[Branch]) -> Option<bool> {
    branches
        .last()
        .map_or(Some(true), |b| and3(b.this, b.parent))
}

/// Three-valued `&&` and `||`: a known `false` (`true`) decides alone.
fn and3(a: Option<bool>, b: Option<bool>) -> Option<bool> {
    match (a, b) {
        (Some(false), _) | (_, Some(false)) => Some(false),
        (Some(true), Some(true)) => Some(true),
        _ => None,
    }
}

fn or3(a: Option<bool>, b: Option<bool>) -> Option<bool> {
    and3(a.map(|v| !v), b.map(|v| !v)).map(|v| !v)
}

/// The `#define`s and `#if`s of a text read line by line, for the include
/// expander, which must know whether an `#include` is live before it reads
/// the file. It runs before the version's macros are known, so what it
/// cannot decide stays unknown ("live", for an include), never guessed.
pub struct LineConditions {
    p: Preprocessor<'static>,
    branches: Vec<Branch>,
    /// A directive continued with `\` so far.
    pending: String,
}

impl Default for LineConditions {
    fn default() -> Self {
        LineConditions {
            p: Preprocessor {
                macros: HashMap::default(),
                out: Vec::new(),
                produced: 0,
                site: (0, 0),
                uncertain: false,
            },
            branches: Vec::new(),
            pending: String::new(),
        }
    }
}

impl LineConditions {
    /// Reads one line of code (comments already blanked); only directives count.
    pub fn line(&mut self, code: &str) {
        if self.pending.is_empty() && !code.trim_start().starts_with('#') {
            return;
        }
        self.pending.push_str(code);
        if code.ends_with('\\') {
            self.pending.push('\n');
            return;
        }
        let text = std::mem::take(&mut self.pending);
        let words: Vec<PpToken<'static>> = super::token::tokenize(&text)
            .into_iter()
            .filter(|t| t.directive && !t.is_trivia())
            .skip(1)
            .map(|t| PpToken {
                text: Cow::Owned(t.text(&text).to_string()),
                kind: t.kind,
                offset: t.start,
                line: t.line,
                column: t.column,
                from_macro: false,
            })
            .collect();
        // Not strict: this never gives up.
        let _ = self.p.directive(&mut self.branches, &words, false);
    }

    /// Whether the next line is surely in a branch the preprocessor skips.
    pub fn skipping(&self) -> bool {
        active(&self.branches) == Some(false)
    }
}

/// The arguments of a macro call whose `(` is at `open`, and the index after `)`.
#[allow(clippy::type_complexity)]
fn arguments<'a>(input: &[PpToken<'a>], open: usize) -> Option<(Vec<Vec<PpToken<'a>>>, usize)> {
    let mut depth = 0usize;
    let mut args = vec![Vec::new()];
    for (k, t) in input.iter().enumerate().skip(open) {
        match t.text.as_ref() {
            "(" => {
                depth += 1;
                if depth == 1 {
                    continue;
                }
            }
            ")" => {
                depth -= 1;
                if depth == 0 {
                    if args.len() == 1 && args[0].is_empty() {
                        args.clear();
                    }
                    return Some((args, k + 1));
                }
            }
            "," if depth == 1 => {
                args.push(Vec::new());
                continue;
            }
            _ => {}
        }
        if let Some(last) = args.last_mut() {
            last.push(t.clone());
        }
    }
    None
}

/// An `#if` expression over integers, C's precedence; unknown names are 0.
struct Eval<'s> {
    toks: &'s [&'s str],
    pos: usize,
    /// Parentheses open, bounded like macro nesting.
    depth: usize,
}

const BINARY: &[(&str, u8)] = &[
    ("||", 1),
    ("&&", 2),
    ("|", 3),
    ("^", 4),
    ("&", 5),
    ("==", 6),
    ("!=", 6),
    ("<", 7),
    (">", 7),
    ("<=", 7),
    (">=", 7),
    ("<<", 8),
    (">>", 8),
    ("+", 9),
    ("-", 9),
    ("*", 10),
    ("/", 10),
    ("%", 10),
];

impl Eval<'_> {
    fn expr(&mut self, min: u8) -> Result<i64, GiveUp> {
        let mut lhs = self.unary(0)?;
        while let Some(op) = self.toks.get(self.pos) {
            let Some(&(_, prec)) = BINARY.iter().find(|(o, _)| o == op) else {
                break;
            };
            if prec <= min {
                break;
            }
            self.pos += 1;
            let rhs = self.expr(prec)?;
            lhs = match *op {
                "||" => i64::from(lhs != 0 || rhs != 0),
                "&&" => i64::from(lhs != 0 && rhs != 0),
                "|" => lhs | rhs,
                "^" => lhs ^ rhs,
                "&" => lhs & rhs,
                "==" => i64::from(lhs == rhs),
                "!=" => i64::from(lhs != rhs),
                "<" => i64::from(lhs < rhs),
                ">" => i64::from(lhs > rhs),
                "<=" => i64::from(lhs <= rhs),
                ">=" => i64::from(lhs >= rhs),
                "<<" => lhs.wrapping_shl(rhs as u32),
                ">>" => lhs.wrapping_shr(rhs as u32),
                "+" => lhs.wrapping_add(rhs),
                "-" => lhs.wrapping_sub(rhs),
                "*" => lhs.wrapping_mul(rhs),
                "/" => lhs.checked_div(rhs).ok_or(GiveUp::Condition)?,
                "%" => lhs.checked_rem(rhs).ok_or(GiveUp::Condition)?,
                _ => return Err(GiveUp::Condition),
            };
        }
        Ok(lhs)
    }

    fn unary(&mut self, depth: usize) -> Result<i64, GiveUp> {
        if depth + self.depth > DEPTH_BUDGET {
            return Err(GiveUp::Depth);
        }
        let t = *self.toks.get(self.pos).ok_or(GiveUp::Condition)?;
        self.pos += 1;
        match t {
            "-" => Ok(self.unary(depth + 1)?.wrapping_neg()),
            "+" => self.unary(depth + 1),
            "!" => Ok(i64::from(self.unary(depth + 1)? == 0)),
            "~" => Ok(!self.unary(depth + 1)?),
            "(" => {
                self.depth += 1;
                let v = self.expr(0);
                self.depth -= 1;
                let v = v?;
                if self.toks.get(self.pos) != Some(&")") {
                    return Err(GiveUp::Condition);
                }
                self.pos += 1;
                Ok(v)
            }
            _ if t.starts_with(|c: char| c.is_ascii_digit()) => super::syntax::parse_int(t)
                .map(|v| v as i64)
                .ok_or(GiveUp::Condition),
            _ if t.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') => Ok(0),
            _ => Err(GiveUp::Condition),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::glsl::token::tokenize;

    fn texts(src: &str) -> Vec<String> {
        let defs = vec![("__VERSION__".to_string(), "330".to_string())];
        preprocess(src, &tokenize(src), &defs)
            .unwrap()
            .into_iter()
            .map(|t| t.text.into_owned())
            .collect()
    }

    #[test]
    fn object_and_function_macros_expand_at_the_use() {
        let src =
            "#define N 4\n#define SAT(x) clamp(x, 0.0, 1.0)\nfloat a[N];\nfloat b = SAT(a[1]);\n";
        let t = texts(src);
        assert_eq!(
            t.join(" "),
            "float a [ 4 ] ; float b = clamp ( a [ 1 ] , 0.0 , 1.0 ) ;"
        );
        let toks = preprocess(src, &tokenize(src), &[]).unwrap();
        let clamp = toks.iter().find(|t| t.text == "clamp").unwrap();
        assert_eq!((clamp.line, clamp.from_macro), (4, true));
    }

    #[test]
    fn pasting_joins_tokens_before_they_are_rescanned() {
        // The tokens are pasted as written, then `INT` expands.
        let src = "#define I i\n#define N n\n#define T t\n#define INT invalid_type\n#define X I ## N ## T\nX y;\n";
        assert_eq!(texts(src).join(" "), "invalid_type y ;");
        // Arguments beside `##` are not expanded first; others are.
        let src = "#define A 1\n#define CAT(a, b) a ## b + b\nint CAT(x, A);\n";
        assert_eq!(texts(src).join(" "), "int xA + 1 ;");
        let src = "#define NUM(a, b) a ## b\nfloat f = NUM(1, 5);\n";
        assert_eq!(texts(src).join(" "), "float f = 15 ;");
    }

    #[test]
    fn conditions_choose_one_branch() {
        let src = "#if __VERSION__ >= 330 && defined(X) || 1\nint a;\n#elif 1\nint b;\n#else\nint c;\n#endif\n#ifdef Y\nint d;\n#endif\n";
        assert_eq!(texts(src).join(" "), "int a ;");
        let src = "#if (2 + 3) * 2 == 10\nint a;\n#else\nint b;\n#endif\n";
        assert_eq!(texts(src).join(" "), "int a ;");
    }

    #[test]
    fn a_runaway_or_unreadable_input_gives_up() {
        let mut src = String::from("#define M0 x\n");
        for k in 1..=30 {
            src += &format!("#define M{k} M{} M{}\n", k - 1, k - 1);
        }
        src += "M30\n";
        assert!(matches!(
            preprocess(&src, &tokenize(&src), &[]).unwrap_err(),
            GiveUp::Budget { line: 32, .. }
        ));
        let src = format!(
            "#if {}1{}\n#endif\n",
            "(".repeat(100_000),
            ")".repeat(100_000)
        );
        assert_eq!(
            preprocess(&src, &tokenize(&src), &[]).unwrap_err(),
            GiveUp::Depth
        );
        let src = "#if 1 / 0\n#endif\n";
        assert!(preprocess(src, &tokenize(src), &[]).is_err());
        let src = "#define CAT(a, b) a ## b\n#define BAD(a) ## a\n";
        assert_eq!(
            preprocess(src, &tokenize(src), &[]).unwrap_err(),
            GiveUp::Pasting
        );
        let src = "#define CAT(a, b) a + b\n#define PLUS(a) a ## +\nint x = PLUS(y);\n";
        assert_eq!(
            preprocess(src, &tokenize(src), &[]).unwrap_err(),
            GiveUp::Pasting
        );
    }
}

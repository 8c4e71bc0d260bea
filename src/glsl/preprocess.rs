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
    /// `##` or `#` in a macro body, which naga's preprocessor judges.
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

/// Preprocesses `tokens` of `src`. `predefined` are the version's macros
/// (`__VERSION__`, `GL_core_profile`, …).
pub fn preprocess<'a>(
    src: &'a str,
    tokens: &[Token],
    predefined: &'a [(String, String)],
) -> Result<Vec<PpToken<'a>>, GiveUp> {
    let mut p = Preprocessor {
        macros: HashMap::default(),
        out: Vec::with_capacity(tokens.len() / 2),
        produced: 0,
        site: (0, 0),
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
    // (this branch active, a branch of this #if taken, parent active)
    let mut stack: Vec<(bool, bool, bool)> = Vec::new();
    let active = |stack: &[(bool, bool, bool)]| stack.last().is_none_or(|s| s.0 && s.2);
    let mut pending: Vec<PpToken<'a>> = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        let t = tokens[i];
        if t.directive {
            let mut j = i;
            let mut words: Vec<Token> = Vec::new();
            while j < tokens.len() && tokens[j].directive && tokens[j].kind != Kind::Newline {
                if !tokens[j].is_trivia() {
                    words.push(tokens[j]);
                }
                j += 1;
            }
            // Code before a directive is expanded with the macros defined so far.
            p.flush(&mut pending)?;
            let parent = active(&stack);
            let word = words.get(1).map(|w| w.text(src)).unwrap_or("");
            let rest = words.get(2..).unwrap_or(&[]);
            match word {
                "if" | "ifdef" | "ifndef" => {
                    let c = parent && p.condition(src, word, rest)?;
                    stack.push((c, c, parent));
                }
                "elif" => {
                    let taken = stack.last().is_some_and(|s| s.1);
                    let parent_active = stack.last().is_none_or(|s| s.2);
                    let c = !taken && parent_active && p.condition(src, "if", rest)?;
                    if let Some(top) = stack.last_mut() {
                        top.0 = c;
                        top.1 |= c;
                    }
                }
                "else" => {
                    if let Some(top) = stack.last_mut() {
                        top.0 = !top.1;
                        top.1 = true;
                    }
                }
                "endif" => {
                    stack.pop();
                }
                "define" if parent => p.define(src, &words[2..])?,
                "undef" if parent => {
                    if let Some(name) = rest.first() {
                        p.macros.remove(name.text(src));
                    }
                }
                _ => {}
            }
            // Past the directive's newline (it belongs to the directive).
            i = j + 1;
            continue;
        }
        if !t.is_trivia() && active(&stack) {
            pending.push(PpToken {
                text: Cow::Borrowed(t.text(src)),
                kind: t.kind,
                offset: t.start,
                line: t.line,
                column: t.column,
                from_macro: false,
            });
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
}

impl<'a> Preprocessor<'a> {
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

    /// `#define NAME body` or `#define NAME(params) body`, from the words after `define`.
    fn define(&mut self, src: &'a str, words: &[Token]) -> Result<(), GiveUp> {
        let Some(name) = words.first() else {
            return Ok(());
        };
        if name.kind != Kind::Ident {
            return Ok(());
        }
        // A function-like macro has `(` right after its name, with no space.
        let function_like = words
            .get(1)
            .is_some_and(|t| t.text(src) == "(" && t.start == name.end);
        let mut params = None;
        let mut body_from = 1;
        if function_like {
            let mut names = Vec::new();
            let mut k = 2;
            while k < words.len() && words[k].text(src) != ")" {
                if words[k].kind == Kind::Ident {
                    names.push(Cow::Borrowed(words[k].text(src)));
                } else if words[k].text(src) == "..." || words[k].text(src) == "." {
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
                text: Cow::Borrowed(t.text(src)),
                kind: t.kind,
                offset: t.start,
                line: t.line,
                column: t.column,
                from_macro: true,
            })
            .collect();
        if body.iter().any(|t| t.text == "#" || t.text == "##") {
            return Err(GiveUp::Pasting);
        }
        self.macros
            .insert(Cow::Borrowed(name.text(src)), Macro { params, body });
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
                out.push(input[i].clone());
                self.count(1)?;
                i += 1;
                continue;
            };
            let m = m.clone();
            let site = input[i].clone();
            let mut body: Vec<PpToken<'a>> = Vec::new();
            match &m.params {
                None => {
                    body.extend(m.body.iter().cloned());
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
                    for arg in args {
                        let mut e = Vec::new();
                        self.expand(arg, disabled, depth + 1, &mut e)?;
                        expanded_args.push(e);
                    }
                    for b in &m.body {
                        match params.iter().position(|p| *p == b.text) {
                            Some(k) => {
                                if let Some(arg) = expanded_args.get(k) {
                                    body.extend(arg.iter().cloned());
                                }
                            }
                            None => body.push(b.clone()),
                        }
                    }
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

    /// Whether an `#if`/`#ifdef`/`#ifndef` line holds.
    fn condition(&mut self, src: &'a str, word: &str, rest: &[Token]) -> Result<bool, GiveUp> {
        let name = rest.first().map(|t| t.text(src));
        match word {
            "ifdef" => return Ok(name.is_some_and(|n| self.macros.contains_key(n))),
            "ifndef" => return Ok(!name.is_some_and(|n| self.macros.contains_key(n))),
            _ => {}
        }
        // `defined X` and `defined(X)` are read before expansion.
        let mut tokens: Vec<PpToken<'a>> = Vec::new();
        let mut k = 0;
        while k < rest.len() {
            let text = rest[k].text(src);
            if text == "defined" {
                let (name, next) = match rest.get(k + 1).map(|t| t.text(src)) {
                    Some("(") => (rest.get(k + 2).map(|t| t.text(src)), k + 4),
                    other => (other, k + 2),
                };
                let value = name.is_some_and(|n| self.macros.contains_key(n));
                tokens.push(PpToken {
                    text: Cow::Borrowed(if value { "1" } else { "0" }),
                    kind: Kind::Number,
                    offset: rest[k].start,
                    line: rest[k].line,
                    column: rest[k].column,
                    from_macro: false,
                });
                k = next;
                continue;
            }
            tokens.push(PpToken {
                text: Cow::Borrowed(text),
                kind: rest[k].kind,
                offset: rest[k].start,
                line: rest[k].line,
                column: rest[k].column,
                from_macro: false,
            });
            k += 1;
        }
        let mut expanded = Vec::new();
        self.expand(tokens, &mut Vec::new(), 0, &mut expanded)?;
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
        let src = "#define CAT(a, b) a ## b\n";
        assert_eq!(
            preprocess(src, &tokenize(src), &[]).unwrap_err(),
            GiveUp::Pasting
        );
    }
}

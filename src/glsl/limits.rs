//! The limits a shader must stay within before any judge reads it.
//!
//! naga's front end and validator recurse once per level of nesting, with no
//! limit of their own: 2 500 nested calls overflow an 8 MiB stack (about
//! 3.3 KiB a level, measured by `limits::tests` and the hostile-input tests).
//! So the source is measured first, in one linear pass over its tokens, and
//! every judge then runs only on a stack that holds the deepest source that
//! passes ([`JUDGE_STACK_BYTES`]): `check`, `render` and the reload worker
//! judge on such a thread ([`super::validate::with_judge_stack`]), and any
//! other caller of [`super::validate::validate`] gets a judge thread of that
//! size. Our own parser and checker recurse too (the syntax tree stops at
//! 200 levels, but a debug build spends over 10 KiB a level of nested
//! calls, more than a test thread's 2 MiB holds), so they run there as well.
//!
//! The numbers are far above what real shaders reach (their deepest nesting
//! is under 20 levels, their longest statements under 200 operators) and far
//! below what the stack allows.

/// Brackets and blocks (`(`, `[`, `{`) open at once.
pub const MAX_NESTING: usize = 200;

/// Operators, member accesses and control keywords in one statement (a
/// left-leaning `a + b + …` nests in naga as deeply as it is long).
pub const MAX_CHAIN: usize = 4096;

/// `else` branches open at once, across all blocks (`else if` chains nest).
pub const MAX_ELSE_CHAIN: usize = 256;

/// Tokens after macro expansion (a `#define` that doubles at every level
/// reaches billions).
pub const MAX_EXPANDED_TOKENS: usize = 1 << 20;

/// Tokens in one function body that naga is given: its typifier is
/// quadratic in a function's expressions (20 000 statements of
/// `x = x + u;`, 120 000 tokens, take 0.8 s; 40 000 take 3.3 s; 15 000
/// statements of 48 tokens take 9 s). A longer function is left to the driver.
pub const MAX_NAGA_FUNCTION_TOKENS: usize = 1 << 16;

/// The stack naga always runs on. The deepest source within
/// the limits needs about 15 MiB in naga (4 552 levels at 3.3 KiB); the rest
/// is margin for our own passes and for debug builds. Only the pages a
/// shader touches are ever committed.
pub const JUDGE_STACK_BYTES: usize = 64 << 20;

/// The stack of the thread that runs our lint and checker beside naga
/// (naga itself stays on the judge stack). The deepest source within the
/// limits needs about 2.2 MiB there in a debug build (11 KiB a level of
/// nested calls); a stack this size is also one glibc keeps and reuses
/// (its cache holds 40 MiB), where a 64 MiB one is mapped afresh for every
/// check, which cost about 60 µs a check of `pbr.frag` (docs/BENCHMARKS.md).
pub const CHECK_STACK_BYTES: usize = 16 << 20;

/// Which limit a source crosses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exceeded {
    Nesting,
    Chain,
    ElseChain,
    ExpandedTokens,
    /// A function too long for naga: not an error, the driver decides.
    NagaFunctionTokens,
}

/// A limit crossed at a 1-based line and column of the expanded source.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Breach {
    pub what: Exceeded,
    pub line: u32,
    pub column: u32,
}

impl Breach {
    /// Whether the shader may not be judged at all (otherwise naga alone skips it).
    pub fn is_error(&self) -> bool {
        self.what != Exceeded::NagaFunctionTokens
    }

    pub fn message(&self) -> String {
        match self.what {
            Exceeded::Nesting => format!(
                "nesting deeper than {MAX_NESTING} levels of brackets and blocks (shadelab's limit; see docs/RELIABILITY.md)"
            ),
            Exceeded::Chain => format!(
                "more than {MAX_CHAIN} operators in one statement (shadelab's limit; see docs/RELIABILITY.md)"
            ),
            Exceeded::ElseChain => format!(
                "more than {MAX_ELSE_CHAIN} `else` branches nested in one another, as in a long `else if` chain (shadelab's limit; see docs/RELIABILITY.md)"
            ),
            Exceeded::ExpandedTokens => format!(
                "more than {MAX_EXPANDED_TOKENS} tokens after macro expansion (shadelab's limit; see docs/RELIABILITY.md)"
            ),
            Exceeded::NagaFunctionTokens => format!(
                "naga cannot check a function of more than {MAX_NAGA_FUNCTION_TOKENS} tokens in reasonable time; this shader is unchecked and the driver decides"
            ),
        }
    }
}

/// One token as the scan sees it: its text and its 1-based line and column.
pub type Spot<'a> = (&'a str, u32, u32);

/// Measures a token stream against the limits, in one pass. The first limit
/// crossed wins; a function too long for naga is reported only when nothing
/// worse is found.
pub fn measure<'a>(tokens: impl IntoIterator<Item = Spot<'a>>) -> Option<Breach> {
    let mut tokens = tokens.into_iter().peekable();
    // Open brackets; for each, the `else` branches open at its level and
    // the statement's chain when it opened.
    let mut open: Vec<(usize, usize)> = Vec::new();
    let mut elses_here = 0usize;
    let mut elses_total = 0usize;
    let mut chain = 0usize;
    let mut function_tokens = 0usize;
    let mut too_long: Option<Breach> = None;
    while let Some((text, line, column)) = tokens.next() {
        let at = |what| Breach { what, line, column };
        let next = tokens.peek().map_or("", |t| t.0);
        if !open.is_empty() {
            function_tokens += 1;
            if function_tokens > MAX_NAGA_FUNCTION_TOKENS && too_long.is_none() {
                too_long = Some(at(Exceeded::NagaFunctionTokens));
            }
        }
        // On bytes: slice patterns compare inline, `str` patterns call memcmp
        // (this runs for every token of every check).
        match text.as_bytes() {
            [b'(' | b'[' | b'{'] => {
                if open.len() >= MAX_NESTING {
                    return Some(at(Exceeded::Nesting));
                }
                open.push((elses_here, chain));
                elses_here = 0;
                if text == "{" {
                    chain = 0;
                    if open.len() == 1 {
                        function_tokens = 0;
                    }
                }
            }
            [b')' | b']' | b'}'] => {
                // The inner level's `else` chain ends with its block.
                elses_total = elses_total.saturating_sub(elses_here);
                elses_here = open.pop().map_or(0, |o| o.0);
                if text == "}" {
                    chain = 0;
                    if next != "else" {
                        elses_total = elses_total.saturating_sub(elses_here);
                        elses_here = 0;
                    }
                }
            }
            [b';'] => {
                chain = 0;
                if next != "else" {
                    elses_total = elses_total.saturating_sub(elses_here);
                    elses_here = 0;
                }
            }
            // Each argument (or array element) is a tree of its own: a
            // table of 10 000 negative numbers nests no deeper than one.
            [b','] => chain = open.last().map_or(0, |o| o.1),
            b"else" => {
                elses_here += 1;
                elses_total += 1;
                if elses_total > MAX_ELSE_CHAIN {
                    return Some(at(Exceeded::ElseChain));
                }
            }
            _ if counts_in_chain(text) => {
                chain += 1;
                if chain > MAX_CHAIN {
                    return Some(at(Exceeded::Chain));
                }
            }
            _ => {}
        }
    }
    too_long
}

/// Tokens that deepen naga's tree within a statement.
fn counts_in_chain(text: &str) -> bool {
    let operator = |b: &u8| b"+-*/%<>=!&|^~".contains(b);
    match text.as_bytes() {
        b"if" | b"for" | b"while" | b"do" | b"switch" | b"." | b"?" => true,
        bytes => !bytes.is_empty() && bytes.iter().all(operator),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::glsl::token::tokenize;

    fn breach(src: &str) -> Option<Exceeded> {
        let tokens = tokenize(src);
        measure(
            tokens
                .iter()
                .filter(|t| !t.is_trivia())
                .map(|t| (t.text(src), t.line, t.column)),
        )
        .map(|b| b.what)
    }

    #[test]
    fn real_shapes_pass() {
        let src = "void main() { if (a) { x = 1.0; } else if (b) { x = a + b * c; } else { for (int i = 0; i < 4; i++) { y += x; } } }";
        assert_eq!(breach(src), None);
        let elifs = "if (a) { x = 1; } else if (b) { x = 2; } ".repeat(MAX_ELSE_CHAIN);
        assert_eq!(breach(&format!("void main() {{ {elifs} }}")), None);
    }

    #[test]
    fn each_limit_is_crossed_where_it_is() {
        let deep = format!(
            "{}1.0{}",
            "(".repeat(MAX_NESTING + 1),
            ")".repeat(MAX_NESTING + 1)
        );
        assert_eq!(breach(&deep), Some(Exceeded::Nesting));
        let sum = vec!["u"; MAX_CHAIN + 2].join(" + ");
        assert_eq!(breach(&format!("float x = {sum};")), Some(Exceeded::Chain));
        let elifs = "else if (b) { x = 2; } ".repeat(MAX_ELSE_CHAIN + 1);
        assert_eq!(
            breach(&format!("void main() {{ if (a) {{ }} {elifs} }}")),
            Some(Exceeded::ElseChain)
        );
        // `else` chains nested in each other's blocks add up.
        let nested = "if (a) { } else if (b) { } else { ".repeat(MAX_ELSE_CHAIN / 2 + 1);
        assert_eq!(
            breach(&format!("void main() {{ {nested} }}")),
            Some(Exceeded::ElseChain)
        );
        // Arguments do not add up; a chain inside one still counts.
        let table = format!("float[]({})", vec!["-1.0"; 2 * MAX_CHAIN].join(", "));
        assert_eq!(breach(&format!("const float t[] = {table};")), None);
        let inner = format!("f(1.0, {})", vec!["u"; MAX_CHAIN + 2].join(" + "));
        assert_eq!(
            breach(&format!("float x = {inner};")),
            Some(Exceeded::Chain)
        );
        let ifs = "if (u > 0.0) ".repeat(MAX_CHAIN);
        assert_eq!(
            breach(&format!("void main() {{ {ifs} x = 1.0; }}")),
            Some(Exceeded::Chain)
        );
        let long = "x = 1.0;".repeat(MAX_NAGA_FUNCTION_TOKENS / 4 + 1);
        assert_eq!(
            breach(&format!("void main() {{ {long} }} void f() {{ }}")),
            Some(Exceeded::NagaFunctionTokens)
        );
    }
}

//! A GLSL tokenizer that knows comments, preprocessor lines and literals.
//!
//! The bridge and the lint work on these tokens rather than on regexes, so a
//! `uniform` inside a comment or a `texture2D` inside a macro body is seen for
//! what it is. Every token keeps its byte span, line and column, and the
//! trivia (white space, comments) are tokens too, so the text can be rebuilt
//! exactly.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Ident,
    Number,
    Punct,
    Space,
    Newline,
    LineComment,
    BlockComment,
    /// Anything the tokenizer does not know (a stray `@` or `$`, a non-ASCII character).
    Other,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Token {
    pub kind: Kind,
    pub start: usize,
    pub end: usize,
    /// 1-based line and byte column of the first character.
    pub line: u32,
    pub column: u32,
    /// Part of a preprocessor line (`#` first on its line, through continuations).
    pub directive: bool,
}

impl Token {
    pub fn text<'a>(&self, src: &'a str) -> &'a str {
        &src[self.start..self.end]
    }

    pub fn is_trivia(&self) -> bool {
        matches!(
            self.kind,
            Kind::Space | Kind::Newline | Kind::LineComment | Kind::BlockComment
        )
    }
}

/// Multi-character operators, longest first.
const PUNCTS: &[&str] = &[
    "<<=", ">>=", "++", "--", "&&", "||", "^^", "<=", ">=", "==", "!=", "+=", "-=", "*=", "/=",
    "%=", "&=", "|=", "^=", "<<", ">>", "##",
];

/// Which bytes start one of [`PUNCTS`], derived from it at compile time.
const PUNCT_STARTS: [bool; 256] = {
    let mut starts = [false; 256];
    let mut i = 0;
    while i < PUNCTS.len() {
        starts[PUNCTS[i].as_bytes()[0] as usize] = true;
        i += 1;
    }
    starts
};

/// The length of the operator at the start of `rest` (which starts with
/// punctuation): the longest of [`PUNCTS`] that matches, else 1. The list
/// is searched only when the first byte can start one (this runs per token).
fn punct_len(rest: &[u8]) -> usize {
    if !rest.first().is_some_and(|&b| PUNCT_STARTS[b as usize]) {
        return 1;
    }
    PUNCTS
        .iter()
        .find(|p| rest.starts_with(p.as_bytes()))
        .map_or(1, |p| p.len())
}

pub fn tokenize(src: &str) -> Vec<Token> {
    let bytes = src.as_bytes();
    // About one token (trivia included) per two or three bytes of GLSL:
    // sized once for a shader of usual size, not grown through copies
    // (capped, so a huge hostile source does not reserve ahead).
    let mut tokens = Vec::with_capacity((src.len() / 2).min(1 << 16) + 16);
    let mut pos = 0;
    let mut line = 1u32;
    let mut line_start = 0usize;
    // Whether only white space has been seen on the current line.
    let mut at_line_start = true;
    let mut in_directive = false;
    while pos < bytes.len() {
        let start = pos;
        let start_line = line;
        let column = (start - line_start) as u32 + 1;
        let c = bytes[pos];
        let kind = if c == b'\n' {
            pos += 1;
            Kind::Newline
        } else if let Some(len) = continuation(&bytes[pos..]) {
            // A line continuation: the directive goes on.
            pos += len;
            Kind::Space
        } else if c.is_ascii_whitespace() {
            while pos < bytes.len() && bytes[pos] != b'\n' && bytes[pos].is_ascii_whitespace() {
                pos += 1;
            }
            Kind::Space
        } else if c == b'/' && bytes.get(pos + 1) == Some(&b'/') {
            while pos < bytes.len() && bytes[pos] != b'\n' {
                // A backslash at the end of a line comment continues it, as in C.
                if bytes[pos] == b'\\' && bytes.get(pos + 1) == Some(&b'\n') {
                    pos += 1;
                }
                pos += 1;
            }
            Kind::LineComment
        } else if c == b'/' && bytes.get(pos + 1) == Some(&b'*') {
            pos += 2;
            while pos < bytes.len() && !(bytes[pos] == b'*' && bytes.get(pos + 1) == Some(&b'/')) {
                pos += 1;
            }
            pos = (pos + 2).min(bytes.len());
            Kind::BlockComment
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while pos < bytes.len() && (bytes[pos].is_ascii_alphanumeric() || bytes[pos] == b'_') {
                pos += 1;
            }
            Kind::Ident
        } else if c.is_ascii_digit()
            || (c == b'.' && bytes.get(pos + 1).is_some_and(u8::is_ascii_digit))
        {
            let hex = c == b'0' && matches!(bytes.get(pos + 1), Some(b'x' | b'X'));
            pos += 1;
            while pos < bytes.len() {
                let b = bytes[pos];
                // An exponent sign belongs to a decimal literal: `1e-3`.
                let exponent_sign =
                    !hex && (b == b'+' || b == b'-') && matches!(bytes[pos - 1], b'e' | b'E');
                if !(b.is_ascii_alphanumeric() || b == b'_' || b == b'.' || exponent_sign) {
                    break;
                }
                pos += 1;
            }
            Kind::Number
        } else if c.is_ascii_punctuation() {
            pos += punct_len(&bytes[pos..]);
            Kind::Punct
        } else {
            // One whole UTF-8 character.
            let ch_len = src[pos..].chars().next().map_or(1, char::len_utf8);
            pos += ch_len;
            Kind::Other
        };
        if kind == Kind::Punct && c == b'#' && at_line_start {
            in_directive = true;
        }
        let directive = in_directive;
        tokens.push(Token {
            kind,
            start,
            end: pos,
            line: start_line,
            column,
            directive,
        });
        // Advance the line counter over every newline the token holds (only
        // a newline, a comment or a line continuation can hold one).
        if kind == Kind::Newline {
            line += 1;
            line_start = pos;
        } else if matches!(kind, Kind::Space | Kind::LineComment | Kind::BlockComment) {
            for (i, b) in bytes[start..pos].iter().enumerate() {
                if *b == b'\n' {
                    line += 1;
                    line_start = start + i + 1;
                }
            }
        }
        match kind {
            Kind::Newline => {
                at_line_start = true;
                in_directive = false;
            }
            // A block comment spanning lines inside a directive ends it, as in cpp.
            Kind::BlockComment if src[start..pos].contains('\n') => {
                at_line_start = false;
                in_directive = false;
            }
            Kind::Space | Kind::BlockComment => {}
            _ => at_line_start = false,
        }
    }
    tokens
}

/// Whether a preprocessor line names `word` (an extension in
/// `#extension NAME : …`), as the lint's and the checker's version rules ask.
pub fn directive_names(src: &str, tokens: &[Token], word: &str) -> bool {
    tokens.iter().any(|t| t.directive && t.text(src) == word)
}

/// The non-trivia tokens of the preprocessor line that starts at token `i`
/// (its `#` first), and the index of the newline that ends it (or the end).
pub fn directive_tokens(tokens: &[Token], i: usize) -> (Vec<usize>, usize) {
    let mut j = i;
    let mut words = Vec::new();
    while j < tokens.len() && tokens[j].directive && tokens[j].kind != Kind::Newline {
        if !tokens[j].is_trivia() {
            words.push(j);
        }
        j += 1;
    }
    (words, j)
}

/// The bracket that closes the one opening at `open`, searched before
/// `end`, for a single lookup where a [`Brackets`] table is not at hand
/// (a macro body's words). `text(k)` is token `k`'s text.
pub fn closing_bracket<'a>(
    text: impl Fn(usize) -> &'a str,
    open: usize,
    end: usize,
) -> Option<usize> {
    let (opening, closing) = match text(open) {
        "(" => ("(", ")"),
        "[" => ("[", "]"),
        "{" => ("{", "}"),
        _ => return None,
    };
    let mut depth = 0usize;
    for k in open..end {
        let t = text(k);
        if t == opening {
            depth += 1;
        } else if t == closing {
            depth -= 1;
            if depth == 0 {
                return Some(k);
            }
        }
    }
    None
}

/// The matching bracket of every `(`, `[` and `{` of a token sequence,
/// built once in one pass, so that finding a body's end is a lookup rather
/// than a scan (a scan per lookup is quadratic on deep nesting). Each kind
/// of bracket is matched with its own kind only, whatever lies between.
#[derive(Debug, Clone, Default)]
pub struct Brackets {
    partner: Vec<u32>,
}

impl Brackets {
    const NONE: u32 = u32::MAX;

    pub fn new<'a>(texts: impl Iterator<Item = &'a str>) -> Self {
        let mut partner = Vec::new();
        let mut open: [Vec<u32>; 3] = Default::default();
        for (k, t) in texts.enumerate() {
            partner.push(Self::NONE);
            let (kind, opening) = match t {
                "(" => (0, true),
                "[" => (1, true),
                "{" => (2, true),
                ")" => (0, false),
                "]" => (1, false),
                "}" => (2, false),
                _ => continue,
            };
            if opening {
                open[kind].push(k as u32);
            } else if let Some(o) = open[kind].pop() {
                partner[o as usize] = k as u32;
            }
        }
        Brackets { partner }
    }

    /// The index of the bracket that closes the one opening at `k`.
    pub fn closing(&self, k: usize) -> Option<usize> {
        self.partner
            .get(k)
            .filter(|&&p| p != Self::NONE)
            .map(|&p| p as usize)
    }
}

/// The comma-separated parts of tokens `from..to` (parameters, arguments,
/// declarators) as index ranges, splitting only at commas outside brackets.
/// `text(k)` is token `k`'s text. Nothing between the brackets is one part
/// per comma plus one; an empty range has no parts.
pub fn split_commas<'a>(
    text: impl Fn(usize) -> &'a str,
    from: usize,
    to: usize,
) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut depth = 0i32;
    let mut start = from;
    for k in from..to {
        match text(k) {
            "(" | "[" | "{" => depth += 1,
            ")" | "]" | "}" => depth -= 1,
            "," if depth == 0 => {
                out.push((start, k));
                start = k + 1;
            }
            _ => {}
        }
    }
    if to > from {
        out.push((start, to));
    }
    out
}

/// The length of a backslash-newline (or backslash-CRLF) at the start of `rest`.
fn continuation(rest: &[u8]) -> Option<usize> {
    match rest {
        [b'\\', b'\n', ..] => Some(2),
        [b'\\', b'\r', b'\n', ..] => Some(3),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(src: &str) -> Vec<(Kind, &str, bool)> {
        tokenize(src)
            .into_iter()
            .filter(|t| !t.is_trivia())
            .map(|t| (t.kind, t.text(src), t.directive))
            .collect()
    }

    #[test]
    fn round_trips_and_counts_lines() {
        let src = "#version 330 core\n/* a\n b */ uniform vec3 x; // c\nfloat f = 1.5e-3 + .5;\n";
        let toks = tokenize(src);
        let rebuilt: String = toks.iter().map(|t| t.text(src)).collect();
        assert_eq!(rebuilt, src);
        let f = toks.iter().find(|t| t.text(src) == "f").unwrap();
        assert_eq!((f.line, f.column), (4, 7));
        let u = toks.iter().find(|t| t.text(src) == "uniform").unwrap();
        assert_eq!((u.line, u.column), (3, 7));
    }

    #[test]
    fn directives_and_operators() {
        let k = kinds("#define T(a) texture2D(a, \\\n uv)\nx <<= 0x1Fu;");
        assert!(k.iter().take_while(|t| t.1 != "x").all(|t| t.2));
        assert!(k.contains(&(Kind::Ident, "uv", true)));
        assert!(k.contains(&(Kind::Punct, "<<=", false)));
        assert!(k.contains(&(Kind::Number, "0x1Fu", false)));
    }

    #[test]
    fn brackets_match_by_kind_in_one_pass() {
        let t = ["f", "(", "a", "[", "(", ")", "]", ")", "{", "(", "}"];
        let b = Brackets::new(t.iter().copied());
        assert_eq!(b.closing(1), Some(7));
        assert_eq!(b.closing(3), Some(6));
        assert_eq!(b.closing(4), Some(5));
        assert_eq!(b.closing(8), Some(10));
        assert_eq!(b.closing(9), None);
        assert_eq!(b.closing(0), None);
    }

    #[test]
    fn one_closing_bracket_is_found_by_kind() {
        let t = ["[", "(", "[", "]", "]", ")", "x"];
        assert_eq!(closing_bracket(|k| t[k], 0, t.len()), Some(4));
        assert_eq!(closing_bracket(|k| t[k], 1, t.len()), Some(5));
        assert_eq!(closing_bracket(|k| t[k], 0, 4), None);
        assert_eq!(closing_bracket(|k| t[k], 6, t.len()), None);
    }

    #[test]
    fn commas_split_only_outside_brackets() {
        let t = [
            "a", ",", "f", "(", "b", ",", "c", ")", ",", "d", "[", "1", ",", "2", "]",
        ];
        assert_eq!(
            split_commas(|k| t[k], 0, t.len()),
            vec![(0, 1), (2, 8), (9, 15)]
        );
        assert!(split_commas(|k| t[k], 3, 3).is_empty());
    }

    #[test]
    fn hash_mid_line_is_not_a_directive() {
        let k = kinds("a # b\n  # if 1\n");
        assert_eq!(k[1], (Kind::Punct, "#", false));
        assert_eq!(k[3], (Kind::Punct, "#", true));
    }
}

//! Uniform annotations: `@name(args)` words in the trailing comment of a
//! uniform's declaring line, which shape the control the workbench shows.
//!
//! ```glsl
//! uniform float roughness; // the roughness @range(0, 1) @step(0.01) @default(0.5)
//! uniform vec3 tint;       // @color @label("Tint")
//! ```
//!
//! Everything in the comment that is not an annotation is ordinary comment
//! text and is ignored. An `@` counts as the start of an annotation only when
//! a letter or `_` follows it and no letter, digit or `_` comes right before it
//! (so `me@example.com` is prose). Arguments must follow the name at once:
//! `@range(0, 1)`, not `@range (0, 1)`.
//!
//! | annotation        | arguments                                  |
//! |-------------------|--------------------------------------------|
//! | `@range(min, max)`| two numbers, `min < max`                   |
//! | `@step(s)`        | one number, `s > 0`                        |
//! | `@default(v, …)`  | 1 to 16 numbers                            |
//! | `@label("text")`  | one double-quoted string (`\"`, `\\` escape) |
//! | `@color`, `@log`, `@hidden` | none (`@color()` is accepted)    |
//!
//! A malformed annotation is reported and has no effect; the others on the
//! same line still apply. An annotation given twice is reported and the first
//! one counts.

/// What the annotations of one uniform ask for.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Annotations {
    /// `@range(min, max)`, with `min < max`.
    pub range: Option<(f64, f64)>,
    /// `@step(s)`, with `s > 0`.
    pub step: Option<f64>,
    /// `@default(v, …)`: 1 to 16 components, as written (not checked against the type).
    pub default: Option<Vec<f64>>,
    /// `@color`: show a vec3/vec4 as a colour picker.
    pub color: bool,
    /// `@log`: a logarithmic slider.
    pub log: bool,
    /// `@hidden`: no control.
    pub hidden: bool,
    /// `@label("text")`: the control's caption instead of the uniform's name.
    pub label: Option<String>,
}

/// The names [`parse_annotations`] knows, for messages.
pub const KNOWN: &[&str] = &[
    "range", "step", "default", "color", "log", "hidden", "label",
];

/// Most components a `@default` may list (a mat4).
pub const MAX_DEFAULT_COMPONENTS: usize = 16;

/// Parses the annotations in a comment's text.
///
/// Returns what was understood and, for each malformed annotation, the byte
/// offset in `comment` of its `@` and a message. The comment may include its
/// `//` or `/* */` delimiters; they are ordinary text here.
pub fn parse_annotations(comment: &str) -> (Annotations, Vec<(usize, String)>) {
    let mut out = Annotations::default();
    let mut problems = Vec::new();
    let mut seen: Vec<&str> = Vec::new();
    let bytes = comment.as_bytes();
    let mut pos = 0;
    while let Some(at) = next_annotation(comment, pos) {
        let name_start = at + 1;
        let name_end = ident_end(bytes, name_start);
        let name = &comment[name_start..name_end];
        let (args, resume) = if bytes.get(name_end) == Some(&b'(') {
            match split_args(comment, name_end + 1) {
                Ok((args, close)) => (Some(args), close + 1),
                Err((message, resume)) => {
                    problems.push((at, format!("`@{name}`: {message}")));
                    pos = resume;
                    continue;
                }
            }
        } else {
            (None, name_end)
        };
        pos = resume;
        if !KNOWN.contains(&name) {
            problems.push((
                at,
                format!(
                    "unknown annotation `@{name}`; known: {}",
                    KNOWN
                        .iter()
                        .map(|k| format!("@{k}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
            continue;
        }
        let args = args.unwrap_or_default();
        match apply(&mut out, name, &args, seen.contains(&name)) {
            Ok(()) => seen.push(name),
            Err(message) => problems.push((at, message)),
        }
    }
    (out, problems)
}

/// One argument as written, with quotes already understood.
#[derive(Debug, Clone, PartialEq)]
enum Arg {
    /// Unquoted text, trimmed.
    Bare(String),
    /// A double-quoted string, unescaped.
    Quoted(String),
}

impl Arg {
    fn shown(&self) -> String {
        match self {
            Arg::Bare(s) => s.clone(),
            Arg::Quoted(s) => format!("{s:?}"),
        }
    }
}

fn apply(out: &mut Annotations, name: &str, args: &[Arg], repeated: bool) -> Result<(), String> {
    let numbers = |want: &str| -> Result<Vec<f64>, String> {
        args.iter()
            .map(|a| match a {
                Arg::Bare(s) => parse_number(s)
                    .ok_or_else(|| format!("`@{name}`: `{s}` is not a number ({want})")),
                Arg::Quoted(_) => Err(format!(
                    "`@{name}`: {} is a string, not a number ({want})",
                    a.shown()
                )),
            })
            .collect()
    };
    // Check everything first, so that a repeat is reported only when it is well formed.
    let check_flag = || -> Result<(), String> {
        if args.is_empty() {
            Ok(())
        } else {
            Err(format!("`@{name}` takes no arguments"))
        }
    };
    let apply_now = |out: &mut Annotations| -> Result<(), String> {
        match name {
            "range" => {
                let want = "two numbers, min and max";
                if args.len() != 2 {
                    return Err(format!(
                        "`@range` takes {want}; found {}",
                        count(args.len())
                    ));
                }
                let v = numbers(want)?;
                if v[0] >= v[1] {
                    return Err(format!(
                        "`@range({}, {})`: min must be less than max",
                        v[0], v[1]
                    ));
                }
                if !repeated {
                    out.range = Some((v[0], v[1]));
                }
            }
            "step" => {
                let want = "one positive number";
                if args.len() != 1 {
                    return Err(format!("`@step` takes {want}; found {}", count(args.len())));
                }
                let v = numbers(want)?;
                if v[0] <= 0.0 {
                    return Err(format!("`@step({})`: the step must be positive", v[0]));
                }
                if !repeated {
                    out.step = Some(v[0]);
                }
            }
            "default" => {
                let want = format!("1 to {MAX_DEFAULT_COMPONENTS} numbers");
                if args.is_empty() || args.len() > MAX_DEFAULT_COMPONENTS {
                    return Err(format!(
                        "`@default` takes {want}; found {}",
                        count(args.len())
                    ));
                }
                let v = numbers(&want)?;
                if !repeated {
                    out.default = Some(v);
                }
            }
            "label" => match args {
                [Arg::Quoted(s)] => {
                    if !repeated {
                        out.label = Some(s.clone());
                    }
                }
                _ => {
                    return Err(format!(
                        "`@label` takes one quoted string, like `@label(\"Roughness\")`; found {}",
                        if args.len() == 1 {
                            args[0].shown()
                        } else {
                            count(args.len())
                        }
                    ));
                }
            },
            "color" => {
                check_flag()?;
                out.color = true;
            }
            "log" => {
                check_flag()?;
                out.log = true;
            }
            "hidden" => {
                check_flag()?;
                out.hidden = true;
            }
            _ => unreachable!("checked against KNOWN"),
        }
        Ok(())
    };
    apply_now(out)?;
    if repeated {
        return Err(format!("`@{name}` is given twice; the first one counts"));
    }
    Ok(())
}

fn count(n: usize) -> String {
    match n {
        0 => "no arguments".into(),
        1 => "1 argument".into(),
        n => format!("{n} arguments"),
    }
}

fn is_ident_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

fn ident_end(bytes: &[u8], from: usize) -> usize {
    let mut end = from;
    while end < bytes.len() && is_ident_byte(bytes[end]) {
        end += 1;
    }
    end
}

/// Whether an annotation starts at byte `i` (an `@` there, see the module docs).
fn starts_annotation(bytes: &[u8], i: usize) -> bool {
    bytes[i] == b'@'
        && bytes
            .get(i + 1)
            .is_some_and(|&b| b.is_ascii_alphabetic() || b == b'_')
        && (i == 0 || !is_ident_byte(bytes[i - 1]))
}

/// The byte offset of the next annotation's `@` at or after `from`.
fn next_annotation(comment: &str, from: usize) -> Option<usize> {
    let bytes = comment.as_bytes();
    (from..bytes.len()).find(|&i| starts_annotation(bytes, i))
}

/// Splits the arguments that start at `from` (just past the `(`).
///
/// Returns the arguments and the offset of the closing `)`, or a message and
/// where to go on scanning: another annotation met before the `)` means this
/// one was never closed, and scanning resumes at it.
fn split_args(comment: &str, from: usize) -> Result<(Vec<Arg>, usize), (String, usize)> {
    let bytes = comment.as_bytes();
    let mut args = Vec::new();
    let mut i = from;
    let mut bare_start = from;
    // A quoted string seen in the current argument, and whether text followed it.
    let mut quoted: Option<String> = None;
    let finish = |args: &mut Vec<Arg>,
                  quoted: &mut Option<String>,
                  text: &str,
                  last: bool|
     -> Result<(), String> {
        let bare = text.trim();
        match quoted.take() {
            Some(s) if bare.is_empty() => args.push(Arg::Quoted(s)),
            Some(_) => return Err(format!("unexpected `{bare}` next to a string")),
            None if bare.is_empty() => {
                // `()` is no arguments; `(1,)` or `(,1)` has an empty one.
                if !(last && args.is_empty()) {
                    return Err("an argument is empty".into());
                }
            }
            None => args.push(Arg::Bare(bare.to_string())),
        }
        Ok(())
    };
    while i < bytes.len() {
        match bytes[i] {
            b'"' => {
                if quoted.is_some() || !comment[bare_start..i].trim().is_empty() {
                    let stray = comment[bare_start..i].trim();
                    return Err((format!("unexpected `{stray}` next to a string"), i + 1));
                }
                let (s, end) = read_string(comment, i + 1)
                    .ok_or_else(|| ("a string is never closed".to_string(), bytes.len()))?;
                quoted = Some(s);
                i = end + 1;
                bare_start = i;
                continue;
            }
            b',' => {
                finish(&mut args, &mut quoted, &comment[bare_start..i], false)
                    .map_err(|m| (m, i + 1))?;
                bare_start = i + 1;
            }
            b')' => {
                finish(&mut args, &mut quoted, &comment[bare_start..i], true)
                    .map_err(|m| (m, i + 1))?;
                return Ok((args, i));
            }
            _ if starts_annotation(bytes, i) => {
                return Err(("`(` is never closed".into(), i));
            }
            _ => {}
        }
        i += 1;
    }
    Err(("`(` is never closed".into(), bytes.len()))
}

/// Reads a string body starting just past its opening quote; returns the
/// unescaped text and the offset of the closing quote.
fn read_string(comment: &str, from: usize) -> Option<(String, usize)> {
    let mut out = String::new();
    let mut chars = comment[from..].char_indices();
    while let Some((i, c)) = chars.next() {
        match c {
            '"' => return Some((out, from + i)),
            '\\' => match chars.next() {
                Some((_, e @ ('"' | '\\'))) => out.push(e),
                Some((_, other)) => {
                    out.push('\\');
                    out.push(other);
                }
                None => return None,
            },
            c => out.push(c),
        }
    }
    None
}

/// A decimal number: optional sign, digits with an optional point, an optional
/// exponent. No `inf`, `nan`, hex or suffixes.
fn parse_number(s: &str) -> Option<f64> {
    let body = s.strip_prefix(['+', '-']).unwrap_or(s);
    let (mantissa, exponent) = match body.find(['e', 'E']) {
        Some(e) => (&body[..e], Some(&body[e + 1..])),
        None => (body, None),
    };
    let digits_ok = |m: &str| {
        let mut parts = m.splitn(2, '.');
        let whole = parts.next().unwrap_or("");
        let frac = parts.next().unwrap_or("");
        (!whole.is_empty() || !frac.is_empty())
            && whole.bytes().all(|b| b.is_ascii_digit())
            && frac.bytes().all(|b| b.is_ascii_digit())
    };
    let exponent_ok = |e: &str| {
        let digits = e.strip_prefix(['+', '-']).unwrap_or(e);
        !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit())
    };
    if !digits_ok(mantissa) || !exponent.is_none_or(exponent_ok) {
        return None;
    }
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(comment: &str) -> Annotations {
        let (a, problems) = parse_annotations(comment);
        assert!(problems.is_empty(), "{comment}: {problems:?}");
        a
    }

    /// The single problem a comment has: its offset and message.
    fn bad(comment: &str) -> (Annotations, usize, String) {
        let (a, problems) = parse_annotations(comment);
        assert_eq!(problems.len(), 1, "{comment}: {problems:?}");
        let (offset, message) = problems.into_iter().next().unwrap();
        (a, offset, message)
    }

    #[test]
    fn every_annotation_at_once() {
        let a = ok(
            r#"// @range(0, 1) @step(0.01) @default(0.5) @color @log @hidden @label("Roughness")"#,
        );
        assert_eq!(
            a,
            Annotations {
                range: Some((0.0, 1.0)),
                step: Some(0.01),
                default: Some(vec![0.5]),
                color: true,
                log: true,
                hidden: true,
                label: Some("Roughness".into()),
            }
        );
    }

    #[test]
    fn ordinary_comments_are_ignored() {
        assert_eq!(ok("// just a comment"), Annotations::default());
        assert_eq!(ok(""), Annotations::default());
        let a = ok("// the roughness @range(0,1), mail me@example.com, 50 @ 2 (or so)");
        assert_eq!(a.range, Some((0.0, 1.0)));
        assert_eq!(Annotations { range: None, ..a }, Annotations::default());
        // A space before the parenthesis makes it prose, and the flag stands alone.
        let a = ok("// @color (the tint)");
        assert!(a.color);
    }

    #[test]
    fn numbers_in_many_spellings() {
        let a = ok("@range(-1.5e2, +.5) @step(1.) @default(3, -0, 1E-3, 2.5e+1)");
        assert_eq!(a.range, Some((-150.0, 0.5)));
        assert_eq!(a.step, Some(1.0));
        assert_eq!(a.default, Some(vec![3.0, 0.0, 0.001, 25.0]));
        let a = ok("@default( 1 ,2,\t3 )");
        assert_eq!(a.default, Some(vec![1.0, 2.0, 3.0]));
    }

    #[test]
    fn unknown_annotation() {
        let (a, offset, message) = bad("// nice @rnage(0, 1) @color");
        assert_eq!(offset, 8);
        assert!(message.contains("unknown annotation `@rnage`"), "{message}");
        assert!(message.contains("@range"), "{message}");
        assert!(a.color, "the other annotations still apply");
        assert_eq!(a.range, None);
    }

    #[test]
    fn range_needs_two_ordered_numbers() {
        let (a, offset, message) = bad("// @range(1)");
        assert_eq!((a.range, offset), (None, 3));
        assert!(message.contains("found 1 argument"), "{message}");

        let (_, _, message) = bad("@range(0, 1, 2)");
        assert!(message.contains("found 3 arguments"), "{message}");

        let (_, _, message) = bad("@range");
        assert!(message.contains("found no arguments"), "{message}");

        let (a, _, message) = bad("@range(1, 0)");
        assert_eq!(a.range, None);
        assert!(message.contains("min must be less than max"), "{message}");

        let (_, _, message) = bad("@range(2, 2)");
        assert!(message.contains("min must be less than max"), "{message}");

        let (_, _, message) = bad("@range(zero, 1)");
        assert!(message.contains("`zero` is not a number"), "{message}");
    }

    #[test]
    fn step_needs_one_positive_number() {
        let (a, _, message) = bad("@step(0)");
        assert_eq!(a.step, None);
        assert!(message.contains("must be positive"), "{message}");
        let (_, _, message) = bad("@step(-0.1)");
        assert!(message.contains("must be positive"), "{message}");
        let (_, _, message) = bad("@step(0.1, 0.2)");
        assert!(message.contains("found 2 arguments"), "{message}");
        let (_, _, message) = bad("@step()");
        assert!(message.contains("found no arguments"), "{message}");
    }

    #[test]
    fn default_takes_one_to_sixteen_numbers() {
        let sixteen = vec!["1"; 16].join(", ");
        assert_eq!(
            ok(&format!("@default({sixteen})")).default,
            Some(vec![1.0; 16])
        );
        let (a, _, message) = bad(&format!("@default({sixteen}, 1)"));
        assert_eq!(a.default, None);
        assert!(message.contains("found 17 arguments"), "{message}");
        let (_, _, message) = bad("@default()");
        assert!(message.contains("found no arguments"), "{message}");
    }

    #[test]
    fn unparsable_numbers() {
        for (comment, word) in [
            ("@default(1, 2x)", "2x"),
            ("@default(1.0f)", "1.0f"),
            ("@default(0x10)", "0x10"),
            ("@default(inf)", "inf"),
            ("@default(NaN)", "NaN"),
            ("@default(1e)", "1e"),
            ("@default(.)", "."),
            ("@default(1 2)", "1 2"),
            ("@default(--1)", "--1"),
        ] {
            let (a, _, message) = bad(comment);
            assert_eq!(a.default, None);
            assert!(
                message.contains(&format!("`{word}` is not a number")),
                "{comment}: {message}"
            );
        }
        let (_, _, message) = bad(r#"@default("1")"#);
        assert!(message.contains("is a string, not a number"), "{message}");
    }

    #[test]
    fn empty_arguments() {
        let (_, _, message) = bad("@default(1,)");
        assert!(message.contains("empty"), "{message}");
        let (_, _, message) = bad("@default(,1)");
        assert!(message.contains("empty"), "{message}");
        let (_, _, message) = bad("@default( , )");
        assert!(message.contains("empty"), "{message}");
    }

    #[test]
    fn label_takes_one_quoted_string() {
        assert_eq!(
            ok(r#"@label("Base colour, linear")"#).label.as_deref(),
            Some("Base colour, linear")
        );
        assert_eq!(
            ok(r#"@label("say \"hi\" \\ (ok) @x")"#).label.as_deref(),
            Some(r#"say "hi" \ (ok) @x"#)
        );
        assert_eq!(ok(r#"@label( "" )"#).label.as_deref(), Some(""));

        let (a, _, message) = bad("@label(Roughness)");
        assert_eq!(a.label, None);
        assert!(message.contains("one quoted string"), "{message}");
        assert!(message.contains("found Roughness"), "{message}");

        let (_, _, message) = bad(r#"@label("a", "b")"#);
        assert!(message.contains("found 2 arguments"), "{message}");

        let (_, _, message) = bad("@label");
        assert!(message.contains("found no arguments"), "{message}");

        let (_, _, message) = bad(r#"@label("a" b)"#);
        assert!(message.contains("unexpected `b`"), "{message}");

        let (_, _, message) = bad(r#"@label(x "a")"#);
        assert!(message.contains("unexpected `x`"), "{message}");
    }

    #[test]
    fn unclosed_quote() {
        let (a, offset, message) = bad(r#"// @color @label("Rough"#);
        assert!(a.color);
        assert_eq!(a.label, None);
        assert_eq!(offset, 10);
        assert!(
            message.contains("`@label`: a string is never closed"),
            "{message}"
        );
        // An escaped quote does not close it.
        let (_, _, message) = bad(r#"@label("a\")"#);
        assert!(message.contains("never closed"), "{message}");
    }

    #[test]
    fn unclosed_parenthesis() {
        let (a, offset, message) = bad("// @range(0, 1");
        assert_eq!((a.range, offset), (None, 3));
        assert!(
            message.contains("`@range`: `(` is never closed"),
            "{message}"
        );

        // The next annotation ends the broken one, and still counts.
        let (a, offset, message) = bad("@range(0, 1 @step(0.5)");
        assert_eq!(offset, 0);
        assert!(message.contains("never closed"), "{message}");
        assert_eq!((a.range, a.step), (None, Some(0.5)));
    }

    #[test]
    fn flags_take_no_arguments() {
        for flag in ["color", "log", "hidden"] {
            let (a, offset, message) = bad(&format!("x @{flag}(1)"));
            assert_eq!(offset, 2);
            assert_eq!(a, Annotations::default(), "{flag}");
            assert!(
                message.contains(&format!("`@{flag}` takes no arguments")),
                "{message}"
            );
        }
        let a = ok("@color() @log() @hidden()");
        assert!(a.color && a.log && a.hidden);
    }

    #[test]
    fn repeats_keep_the_first() {
        let (a, offset, message) = bad("@range(0, 1) @range(2, 3)");
        assert_eq!(a.range, Some((0.0, 1.0)));
        assert_eq!(offset, 13);
        assert!(message.contains("given twice"), "{message}");
        // A broken first one does not count, so the second is no repeat.
        let (a, offset, _) = bad("@step(0) @step(2)");
        assert_eq!((a.step, offset), (Some(2.0), 0));
    }

    #[test]
    fn offsets_are_bytes_and_survive_unicode() {
        let comment = "// größe → @step(-1) @label(\"Größe\") @bogus";
        let (a, problems) = parse_annotations(comment);
        assert_eq!(a.label.as_deref(), Some("Größe"));
        let offsets: Vec<usize> = problems.iter().map(|p| p.0).collect();
        assert_eq!(
            offsets,
            vec![
                comment.find("@step").unwrap(),
                comment.find("@bogus").unwrap()
            ]
        );
    }

    #[test]
    fn several_problems_in_one_comment() {
        let comment = "@range(1,0) @step(x) @default() @wat @log";
        let (a, problems) = parse_annotations(comment);
        assert!(a.log);
        let offsets: Vec<usize> = problems.iter().map(|p| p.0).collect();
        let at = |w: &str| comment.find(w).unwrap();
        assert_eq!(
            offsets,
            vec![at("@range"), at("@step"), at("@default"), at("@wat")]
        );
        assert_eq!(offsets, vec![0, 12, 21, 32]);
    }
}

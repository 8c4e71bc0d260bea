//! Reading a driver's shader or program info log into structured messages.
//!
//! Every vendor prints its own format, and none is specified, so we match the
//! common shapes line by line and keep anything else as an unplaced message
//! rather than drop it: a log line we do not understand may still be the only
//! clue to why a shader failed.

use crate::diag::Severity;

/// One message from a GL driver's info log, before it is mapped back to the
/// user's files.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct DriverMessage {
    pub severity: Severity,
    /// The GLSL source string index (the number before the line); 0 when the
    /// driver gave none.
    pub source_string: u32,
    /// 1-based, as the driver printed it; `None` when the line gave no place.
    pub line: Option<u32>,
    /// 1-based; only Mesa prints one.
    pub column: Option<u32>,
    pub message: String,
}

impl DriverMessage {
    fn unplaced(severity: Severity, message: &str) -> Self {
        DriverMessage {
            severity,
            source_string: 0,
            line: None,
            column: None,
            message: message.trim().to_string(),
        }
    }
}

/// Parse a whole info log.
///
/// Skipped: empty lines, lines of bare punctuation (NVIDIA's `-----` rules,
/// the lone `.` Mesa's linker leaves after some warnings), glslang's closing
/// `N compilation errors.  No code generated.` summary, and exact repeats
/// (Mesa's linker reports some warnings once per pass).
pub fn parse_info_log(log: &str) -> Vec<DriverMessage> {
    let mut messages: Vec<DriverMessage> = Vec::new();
    for line in log.lines().map(clean_line) {
        if line.is_empty() || !line.bytes().any(|b| b.is_ascii_alphanumeric()) || is_summary(line) {
            continue;
        }
        let message = parse_line(line);
        if !messages.contains(&message) {
            messages.push(message);
        }
    }
    messages
}

/// Trim, and drop the `.` that Mesa's linker glues to the start of the line
/// after some warnings (its format strings end in `\n.`).
fn clean_line(line: &str) -> &str {
    let line = line.trim();
    match line.strip_prefix('.') {
        Some(rest) if rest.starts_with(|c: char| c.is_ascii_alphabetic()) => rest,
        _ => line,
    }
}

fn parse_line(line: &str) -> DriverMessage {
    parse_mesa(line)
        .or_else(|| parse_nvidia(line))
        .or_else(|| parse_glslang(line))
        .unwrap_or_else(|| parse_unplaced(line))
}

/// glslang and the drivers derived from it end a failed compile with a count
/// that repeats what the messages already said.
fn is_summary(line: &str) -> bool {
    let lower = line.to_ascii_lowercase();
    lower.contains("compilation error") && lower.contains("no code generated")
}

/// Mesa: `0:41(2): error: message`, `0:3(10): preprocessor error: message`.
fn parse_mesa(line: &str) -> Option<DriverMessage> {
    let (source, rest) = split_number(line)?;
    let rest = rest.strip_prefix(':')?;
    let (line_no, rest) = split_number(rest)?;
    let rest = rest.strip_prefix('(')?;
    let (column, rest) = split_number(rest)?;
    let rest = rest.strip_prefix("):")?;
    let (kind, message) = rest.split_once(':')?;
    let severity = severity_word(kind)?;
    Some(DriverMessage {
        severity,
        source_string: source,
        line: Some(line_no),
        column: Some(column),
        message: message.trim().to_string(),
    })
}

/// NVIDIA: `0(41) : error C0000: message`, `0(7) : warning C7533: message`,
/// `0(9) : fatal error C9999: message`.
fn parse_nvidia(line: &str) -> Option<DriverMessage> {
    let (source, rest) = split_number(line)?;
    let rest = rest.strip_prefix('(')?;
    let (line_no, rest) = split_number(rest)?;
    let rest = rest.strip_prefix(')')?.trim_start().strip_prefix(':')?;
    let (head, message) = rest.split_once(':')?;
    // `head` is the severity, then usually an error code such as `C0000`.
    let mut words = head.split_whitespace().collect::<Vec<_>>();
    if words.last().is_some_and(|w| {
        w.len() > 1 && w.starts_with('C') && w[1..].bytes().all(|b| b.is_ascii_digit())
    }) {
        words.pop();
    }
    let severity = severity_word(&words.join(" "))?;
    Some(DriverMessage {
        severity,
        source_string: source,
        line: Some(line_no),
        column: None,
        message: message.trim().to_string(),
    })
}

/// glslang, AMD, Intel, Apple: `ERROR: 0:41: 'x' : message`,
/// `WARNING: 0:41: message`.
fn parse_glslang(line: &str) -> Option<DriverMessage> {
    let (kind, rest) = line.split_once(':')?;
    let severity = severity_word(kind)?;
    let (source, rest) = split_number(rest.trim_start())?;
    let rest = rest.strip_prefix(':')?;
    let (line_no, rest) = split_number(rest)?;
    let message = rest.strip_prefix(':')?;
    Some(DriverMessage {
        severity,
        source_string: source,
        line: Some(line_no),
        column: None,
        message: message.trim().to_string(),
    })
}

/// Anything else. A leading `error:`/`warning:` (Mesa's link errors, glslang's
/// unplaced errors) still sets the severity; other lines (NVIDIA's
/// `Fragment info` headers, free text) become notes.
fn parse_unplaced(line: &str) -> DriverMessage {
    if let Some((kind, message)) = line.split_once(':')
        && let Some(severity) = severity_word(kind)
    {
        return DriverMessage::unplaced(severity, message);
    }
    DriverMessage::unplaced(Severity::Note, line)
}

/// `error`, `ERROR`, `fatal error`, `preprocessor error`, `warning`, ...
/// Only short phrases count, so free text with a colon is not mistaken for one.
fn severity_word(kind: &str) -> Option<Severity> {
    let kind = kind.trim().to_ascii_lowercase();
    let last = kind.rsplit(' ').next()?;
    if kind.split(' ').count() > 2 {
        return None;
    }
    match last {
        "error" => Some(Severity::Error),
        "warning" => Some(Severity::Warning),
        "note" | "info" => Some(Severity::Note),
        _ => None,
    }
}

/// A leading decimal number and the text after it.
fn split_number(s: &str) -> Option<(u32, &str)> {
    let end = s.bytes().take_while(u8::is_ascii_digit).count();
    if end == 0 {
        return None;
    }
    Some((s[..end].parse().ok()?, &s[end..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn placed(severity: Severity, line: u32, column: Option<u32>, message: &str) -> DriverMessage {
        DriverMessage {
            severity,
            source_string: 0,
            line: Some(line),
            column,
            message: message.to_string(),
        }
    }

    #[test]
    fn mesa_error_and_warning() {
        let log = "0:41(2): error: `x' undeclared\n0:7(15): warning: `y' used uninitialized\n";
        assert_eq!(
            parse_info_log(log),
            vec![
                placed(Severity::Error, 41, Some(2), "`x' undeclared"),
                placed(Severity::Warning, 7, Some(15), "`y' used uninitialized"),
            ]
        );
    }

    #[test]
    fn mesa_preprocessor_error_and_other_source_string() {
        let log = "2:3(10): preprocessor error: syntax error, unexpected NEWLINE";
        let got = parse_info_log(log);
        assert_eq!(got.len(), 1);
        assert_eq!(got[0].severity, Severity::Error);
        assert_eq!(got[0].source_string, 2);
        assert_eq!(got[0].line, Some(3));
        assert_eq!(got[0].column, Some(10));
        assert_eq!(got[0].message, "syntax error, unexpected NEWLINE");
    }

    #[test]
    fn mesa_message_keeps_inner_colons() {
        let got = parse_info_log("0:5(1): error: syntax error, unexpected ':', expecting ';'");
        assert_eq!(
            got[0].message,
            "syntax error, unexpected ':', expecting ';'"
        );
    }

    #[test]
    fn nvidia_error_warning_and_fatal() {
        let log = "0(41) : error C0000: syntax error, unexpected '}' at token \"}\"\n\
                   0(7) : warning C7533: global variable gl_FragColor is deprecated\n\
                   0(9) : fatal error C9999: too many errors\n";
        assert_eq!(
            parse_info_log(log),
            vec![
                placed(
                    Severity::Error,
                    41,
                    None,
                    "syntax error, unexpected '}' at token \"}\""
                ),
                placed(
                    Severity::Warning,
                    7,
                    None,
                    "global variable gl_FragColor is deprecated"
                ),
                placed(Severity::Error, 9, None, "too many errors"),
            ]
        );
    }

    #[test]
    fn nvidia_link_log_headers_are_notes() {
        let log = "Fragment info\n-------------\n0(3) : error C1008: undefined variable \"q\"\n";
        assert_eq!(
            parse_info_log(log),
            vec![
                DriverMessage::unplaced(Severity::Note, "Fragment info"),
                placed(Severity::Error, 3, None, "undefined variable \"q\""),
            ]
        );
    }

    #[test]
    fn glslang_style_with_summary_skipped() {
        let log = "ERROR: 0:41: 'x' : undeclared identifier \n\
                   WARNING: 0:12: 'y' : unused\n\
                   ERROR: 1 compilation errors.  No code generated.\n\n";
        assert_eq!(
            parse_info_log(log),
            vec![
                placed(Severity::Error, 41, None, "'x' : undeclared identifier"),
                placed(Severity::Warning, 12, None, "'y' : unused"),
            ]
        );
    }

    #[test]
    fn amd_summary_variant_skipped() {
        let log = "ERROR: 0:4: error(#143) Undeclared identifier: z\n\
                   ERROR: error(#273) 1 compilation errors.  No code generated";
        let got = parse_info_log(log);
        assert_eq!(got.len(), 1);
        assert_eq!(got[0].line, Some(4));
        assert_eq!(got[0].message, "error(#143) Undeclared identifier: z");
    }

    #[test]
    fn apple_style() {
        let got = parse_info_log("ERROR: 0:8: Use of undeclared identifier 'w'");
        assert_eq!(
            got,
            vec![placed(
                Severity::Error,
                8,
                None,
                "Use of undeclared identifier 'w'"
            )]
        );
    }

    #[test]
    fn unplaced_lines_keep_severity_words() {
        let log = "error: fragment shader output `c' has no location\n\
                   warning: extension unsupported\n\
                   ERROR: Linking failed\n";
        assert_eq!(
            parse_info_log(log),
            vec![
                DriverMessage::unplaced(
                    Severity::Error,
                    "fragment shader output `c' has no location"
                ),
                DriverMessage::unplaced(Severity::Warning, "extension unsupported"),
                DriverMessage::unplaced(Severity::Error, "Linking failed"),
            ]
        );
    }

    #[test]
    fn odd_lines_become_unplaced_notes() {
        let log = "  \n\tsomething odd happened: really\n\n0:x(1): error: not a number\n";
        let got = parse_info_log(log);
        assert_eq!(
            got,
            vec![
                DriverMessage::unplaced(Severity::Note, "something odd happened: really"),
                DriverMessage::unplaced(Severity::Note, "0:x(1): error: not a number"),
            ]
        );
    }

    #[test]
    fn mesa_linker_dot_and_repeats() {
        // Verbatim from Mesa 22.3 linking an unwritten fragment input.
        let log = "warning: fragment shader varying v not written by vertex shader\n\
                   .warning: fragment shader varying v not written by vertex shader\n\
                   .warning: fragment shader varying v not written by vertex shader\n.";
        assert_eq!(
            parse_info_log(log),
            vec![DriverMessage::unplaced(
                Severity::Warning,
                "fragment shader varying v not written by vertex shader"
            )]
        );
    }

    #[test]
    fn repeats_at_different_places_are_kept() {
        let got = parse_info_log("0:1(1): error: a\n0:2(1): error: a\n0:1(1): error: a\n");
        assert_eq!(got.len(), 2);
        assert_eq!(got[1].line, Some(2));
    }

    #[test]
    fn empty_log_gives_nothing() {
        assert!(parse_info_log("").is_empty());
        assert!(parse_info_log("\n  \n\r\n").is_empty());
    }

    #[test]
    fn crlf_line_endings() {
        let got = parse_info_log("0:2(3): error: a\r\n0:4(5): warning: b\r\n");
        assert_eq!(
            got,
            vec![
                placed(Severity::Error, 2, Some(3), "a"),
                placed(Severity::Warning, 4, Some(5), "b"),
            ]
        );
    }
}

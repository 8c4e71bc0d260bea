//! Rendering diagnostics: `human` (codespan excerpts), `gcc` (one line each)
//! and `json` (the contract other tools read).

use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label, Severity as CsSeverity};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term::{self, Config};
use serde::Serialize;

use crate::check::FileReport;
use crate::diag::{Diagnostic, Severity};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Human,
    Gcc,
    Json,
}

impl Format {
    pub fn parse(s: &str) -> Option<Format> {
        match s {
            "human" => Some(Format::Human),
            "gcc" => Some(Format::Gcc),
            "json" => Some(Format::Json),
            _ => None,
        }
    }
}

/// `file:line:col: severity: message`, the form editors and CI logs parse.
pub fn gcc(report: &FileReport) -> String {
    let mut out = String::new();
    for d in &report.diagnostics {
        match &d.location {
            Some(_) => out.push_str(&format!("{d}\n")),
            None => out.push_str(&format!("{}: {d}\n", report.path.display())),
        }
    }
    out
}

/// codespan-style text with an excerpt of the user's line.
pub fn human(report: &FileReport) -> String {
    let mut files = SimpleFiles::new();
    let mut ids = Vec::new();
    if let Some(expanded) = &report.expanded {
        for f in &expanded.files {
            ids.push((
                f.path.clone(),
                files.add(f.path.display().to_string(), f.text.clone()),
            ));
        }
    }
    let config = Config::default();
    let mut out = String::new();
    for d in &report.diagnostics {
        let severity = match d.severity {
            Severity::Error => CsSeverity::Error,
            Severity::Warning => CsSeverity::Warning,
            Severity::Note => CsSeverity::Note,
        };
        let mut cs = CsDiagnostic::new(severity)
            .with_message(format!("[{}] {}", d.origin.as_str(), d.message))
            .with_notes(d.notes.clone());
        let mut located = false;
        if let Some(loc) = &d.location
            && let Some((_, id)) = ids.iter().find(|(p, _)| *p == loc.file)
            && let Ok(file) = files.get(*id)
        {
            // A line too long to read (generated or hostile source) is
            // shown as a window around the column, in codespan's shape.
            if let Some((text, column)) = shorten_line(file.source(), loc.line, loc.column) {
                let line = text.lines().nth(loc.line as usize - 1).unwrap_or("");
                let gutter = " ".repeat(loc.line.to_string().len());
                let caret = " ".repeat(line[..column as usize - 1].chars().count());
                out.push_str(&format!(
                    "{}: [{}] {}\n{gutter} ┌─ {}:{}:{}\n{gutter} │\n{} │ {line}\n{gutter} │ {caret}^\n\n",
                    d.severity.as_str(),
                    d.origin.as_str(),
                    d.message,
                    file.name(),
                    loc.line,
                    loc.column,
                    loc.line,
                ));
                for note in &d.notes {
                    out.insert_str(out.len() - 1, &format!("{gutter} = {note}\n"));
                }
                continue;
            }
            if let Some(range) = byte_range(file.source(), loc.line, loc.column, d.length) {
                cs = cs.with_labels(vec![Label::primary(*id, range)]);
                located = true;
            }
        }
        if !located {
            // No excerpt to show: say where, as gcc would.
            out.push_str(&format!("{}\n", one_line(report, d)));
            continue;
        }
        let _ = term::emit_to_string(&mut out, &config, &files, &cs);
    }
    out
}

fn one_line(report: &FileReport, d: &Diagnostic) -> String {
    match &d.location {
        Some(_) => d.to_string(),
        None => format!("{}: {d}", report.path.display()),
    }
}

/// Excerpt lines longer than this are cut to a window around the column.
const EXCERPT_WIDTH: usize = 160;

/// `text` with line `line` cut to [`EXCERPT_WIDTH`] bytes around `column`,
/// and the column in the cut line; `None` when the line is short enough.
fn shorten_line(text: &str, line: u32, column: u32) -> Option<(String, u32)> {
    let start = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1) as usize)
        .map(str::len)
        .sum::<usize>();
    let rest = text.get(start..)?;
    let long = &rest[..rest.find('\n').unwrap_or(rest.len())];
    if long.len() <= EXCERPT_WIDTH {
        return None;
    }
    let col = (column.max(1) as usize - 1).min(long.len());
    let floor = |mut i: usize| {
        while !long.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    let from = floor(col.saturating_sub(EXCERPT_WIDTH / 3));
    let to = floor((from + EXCERPT_WIDTH).min(long.len()));
    let (before, after) = (
        if from > 0 { "…" } else { "" },
        if to < long.len() { "…" } else { "" },
    );
    let cut = format!("{before}{}{after}", &long[from..to]);
    let mut out = String::with_capacity(text.len() - long.len() + cut.len());
    out.push_str(&text[..start]);
    out.push_str(&cut);
    out.push_str(&rest[long.len()..]);
    Some((out, (col - from + before.len() + 1) as u32))
}

/// The byte range of a label: from the column for `length` bytes, clipped to the line.
fn byte_range(text: &str, line: u32, column: u32, length: u32) -> Option<std::ops::Range<usize>> {
    let mut start = 0usize;
    for _ in 1..line {
        start += text[start..].find('\n')? + 1;
    }
    let line_len = text[start..].find('\n').unwrap_or(text.len() - start);
    let col = (column.max(1) as usize - 1).min(line_len);
    let len = (length as usize)
        .max(1)
        .min(line_len.saturating_sub(col).max(1));
    let end = (start + col + len).min(text.len());
    Some(start + col..end.max(start + col))
}

#[derive(Serialize)]
struct JsonDiagnostic<'a> {
    severity: &'a str,
    file: String,
    line: u32,
    column: u32,
    message: &'a str,
    source: &'a str,
}

#[derive(Serialize)]
struct JsonFile<'a> {
    path: String,
    stage: &'a str,
    verdict: &'a str,
    diagnostics: Vec<JsonDiagnostic<'a>>,
}

#[derive(Serialize)]
struct JsonOutput<'a> {
    files: Vec<JsonFile<'a>>,
}

/// `{"files":[{"path","stage","verdict","diagnostics":[…]}]}`.
pub fn json(reports: &[FileReport]) -> String {
    let files = reports
        .iter()
        .map(|r| JsonFile {
            path: r.path.display().to_string(),
            stage: r.stage.short(),
            verdict: r.verdict.as_str(),
            diagnostics: r
                .diagnostics
                .iter()
                .map(|d| JsonDiagnostic {
                    severity: d.severity.as_str(),
                    file: d.location.as_ref().map_or_else(
                        || r.path.display().to_string(),
                        |l| l.file.display().to_string(),
                    ),
                    line: d.location.as_ref().map_or(0, |l| l.line),
                    column: d.location.as_ref().map_or(0, |l| l.column),
                    message: &d.message,
                    source: d.origin.as_str(),
                })
                .collect(),
        })
        .collect();
    serde_json::to_string(&JsonOutput { files }).unwrap_or_else(|_| "{\"files\":[]}".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_line_is_cut_around_its_column() {
        let long = format!("{}X{}", "(".repeat(10_000), ")".repeat(10_000));
        let text = format!("first\n{long}\nlast\n");
        let (cut, column) = shorten_line(&text, 2, 10_001).unwrap();
        let line = cut.lines().nth(1).unwrap();
        assert!(line.len() <= EXCERPT_WIDTH + 6, "{}", line.len());
        assert_eq!(&line[column as usize - 1..column as usize], "X");
        assert_eq!(cut.lines().count(), 3);
        assert!(shorten_line(&text, 1, 1).is_none());
    }
}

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
            && let Some(range) = byte_range(file.source(), loc.line, loc.column, d.length)
        {
            cs = cs.with_labels(vec![Label::primary(*id, range)]);
            located = true;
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

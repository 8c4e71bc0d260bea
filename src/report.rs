//! Rendering diagnostics: `human` (codespan excerpts), `gcc` (one line each),
//! `json` (the contract other tools read), and what CI systems read:
//! `github` (Actions workflow commands), `sarif` (SARIF 2.1.0, for code
//! scanning) and `junit` (JUnit XML, one test case per file).

use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label, Severity as CsSeverity};
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term::{self, Config};

use crate::check::FileReport;
#[cfg(feature = "sarif")]
use crate::diag::Origin;
use crate::diag::{Diagnostic, Severity};
#[cfg(feature = "junit")]
use crate::glsl::validate::Verdict;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Human,
    Gcc,
    Json,
    Github,
    /// With the `sarif` feature (the command always has it).
    #[cfg(feature = "sarif")]
    Sarif,
    /// With the `junit` feature (the command always has it).
    #[cfg(feature = "junit")]
    Junit,
}

impl Format {
    /// Every format this build has, by the name `--format` takes.
    pub const ALL: &'static [(&'static str, Format)] = &[
        ("human", Format::Human),
        ("gcc", Format::Gcc),
        ("json", Format::Json),
        ("github", Format::Github),
        #[cfg(feature = "sarif")]
        ("sarif", Format::Sarif),
        #[cfg(feature = "junit")]
        ("junit", Format::Junit),
    ];

    /// The names `--format` takes.
    pub fn names() -> impl Iterator<Item = &'static str> {
        Self::ALL.iter().map(|(name, _)| *name)
    }

    pub fn parse(s: &str) -> Option<Format> {
        Self::ALL
            .iter()
            .find(|(name, _)| *name == s)
            .map(|(_, f)| *f)
    }
}

/// The file a diagnostic is about and the place in it, for formats whose
/// readers open the file: its location's, else the checked file. A place
/// in the `-D`/`-U` lines is in no file on disk: the checked file, no line.
fn place<'a>(
    report: &'a FileReport,
    d: &'a Diagnostic,
) -> (&'a std::path::Path, Option<&'a crate::diag::Location>) {
    match &d.location {
        Some(l) if l.file != std::path::Path::new(crate::prepend::COMMAND_LINE) => {
            (&l.file, Some(l))
        }
        _ => (&report.path, None),
    }
}

/// The message with its notes, each on a line of its own.
fn with_notes(d: &Diagnostic) -> String {
    let mut text = d.message.clone();
    for note in &d.notes {
        text.push('\n');
        text.push_str(note);
    }
    text
}

/// GitHub Actions workflow commands, one per diagnostic:
/// `::error file=a.frag,line=3,col=5,title=shadelab naga::message`.
/// Actions shows them as annotations on the lines of the pull request.
pub fn github(report: &FileReport) -> String {
    let mut out = String::new();
    for d in &report.diagnostics {
        let command = match d.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
            Severity::Note => "notice",
        };
        let (file, at) = place(report, d);
        let mut properties = vec![format!(
            "file={}",
            github_property(&file.display().to_string())
        )];
        if let Some(l) = at {
            properties.push(format!("line={}", l.line));
            properties.push(format!("col={}", l.column));
            if d.length > 0 {
                properties.push(format!("endColumn={}", l.column + d.length));
            }
        }
        properties.push(format!("title=shadelab {}", d.origin.as_str()));
        out.push_str(&format!(
            "::{command} {}::{}\n",
            properties.join(","),
            github_data(&with_notes(d))
        ));
    }
    out
}

/// A workflow command's message: `%`, CR and LF escaped, as the runner reads them.
fn github_data(text: &str) -> String {
    text.replace('%', "%25")
        .replace('\r', "%0D")
        .replace('\n', "%0A")
}

/// A workflow command's property value: the message escapes, and `:` and `,`.
fn github_property(text: &str) -> String {
    github_data(text).replace(':', "%3A").replace(',', "%2C")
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

/// `{"files":[{"path","stage","verdict","diagnostics":[…]}]}`.
pub fn json(reports: &[FileReport]) -> String {
    let mut out = Json::default();
    out.open('{');
    out.key("files");
    out.open('[');
    for r in reports {
        let path = r.path.display().to_string();
        out.open('{');
        out.key("path");
        out.string(&path);
        out.key("stage");
        out.string(r.stage.short());
        out.key("verdict");
        out.string(r.verdict.as_str());
        out.key("diagnostics");
        out.open('[');
        for d in &r.diagnostics {
            out.open('{');
            out.key("severity");
            out.string(d.severity.as_str());
            out.key("file");
            match &d.location {
                Some(l) => out.string(&l.file.display().to_string()),
                None => out.string(&path),
            }
            out.key("line");
            out.number(d.location.as_ref().map_or(0, |l| l.line).into());
            out.key("column");
            out.number(d.location.as_ref().map_or(0, |l| l.column).into());
            out.key("message");
            out.string(&d.message);
            out.key("source");
            out.string(d.origin.as_str());
            out.close('}');
        }
        out.close(']');
        out.close('}');
    }
    out.close(']');
    out.close('}');
    out.finish()
}

/// A compact JSON writer for the reports the validator prints: objects,
/// arrays, strings and numbers, in the order written. Written by hand, not
/// derived, so that the validator builds without serde (its cold build,
/// docs/BENCHMARKS.md).
#[derive(Default)]
pub(crate) struct Json {
    text: String,
    /// Whether the object or array being written has an element already.
    started: Vec<bool>,
}

impl Json {
    /// Before a value or key: a comma after the previous element.
    fn element(&mut self) {
        if let Some(started) = self.started.last_mut() {
            if *started {
                self.text.push(',');
            }
            *started = true;
        }
    }

    pub(crate) fn open(&mut self, bracket: char) {
        self.element();
        self.text.push(bracket);
        self.started.push(false);
    }

    pub(crate) fn close(&mut self, bracket: char) {
        self.started.pop();
        self.text.push(bracket);
    }

    /// An object's key; its value comes next.
    pub(crate) fn key(&mut self, key: &str) {
        self.element();
        self.quoted(key);
        self.text.push(':');
        // The value belongs to this key: no comma before it.
        if let Some(started) = self.started.last_mut() {
            *started = false;
        }
    }

    pub(crate) fn string(&mut self, s: &str) {
        self.element();
        self.quoted(s);
    }

    pub(crate) fn number(&mut self, n: f64) {
        self.element();
        if n.is_finite() {
            // Counts come out as integers (`3`, not `3.0`).
            if n.fract() == 0.0 && n.abs() < 1e15 {
                self.text.push_str(&format!("{}", n as i64));
            } else {
                self.text.push_str(&format!("{n}"));
            }
        } else {
            self.text.push_str("null");
        }
    }

    fn quoted(&mut self, s: &str) {
        self.text.push('"');
        for c in s.chars() {
            match c {
                '"' => self.text.push_str("\\\""),
                '\\' => self.text.push_str("\\\\"),
                '\n' => self.text.push_str("\\n"),
                '\r' => self.text.push_str("\\r"),
                '\t' => self.text.push_str("\\t"),
                c if (c as u32) < 0x20 => self.text.push_str(&format!("\\u{:04x}", c as u32)),
                c => self.text.push(c),
            }
        }
        self.text.push('"');
    }

    pub(crate) fn finish(self) -> String {
        self.text
    }
}

/// What each judge is, as SARIF rule descriptions say it.
#[cfg(feature = "sarif")]
fn origin_description(origin: Origin) -> &'static str {
    match origin {
        Origin::Naga => "naga's GLSL front end and validator, through the GL 3.3 bridge",
        Origin::Lint => "GL 3.3 rules that naga does not check",
        Origin::Check => "the typed checker: declarations, types and overloads",
        Origin::Driver => "the GL driver's own compiler",
        Origin::Include => "reading sources and expanding #include",
        Origin::Options => "what the command line or shadelab.toml put before the shader",
        Origin::Internal => "shadelab itself failed (a bug to report)",
        Origin::Workbench => "the workbench",
        Origin::Portable => "what an export target (WebGPU, WebGL 2, Vulkan 1.0) lacks",
        Origin::Render => "the renderer",
    }
}

/// A path as a SARIF artifact URI: relative paths stay relative (to the
/// folder the check ran in, as code scanning expects), with `/` separators
/// and the characters a URI cannot hold percent-encoded.
#[cfg(feature = "sarif")]
fn artifact_uri(path: &std::path::Path) -> String {
    let text = path.to_string_lossy().replace('\\', "/");
    let mut uri = String::with_capacity(text.len());
    let absolute = path.is_absolute() || text.starts_with('/');
    if absolute {
        uri.push_str(if text.starts_with('/') {
            "file://"
        } else {
            "file:///"
        });
    }
    for byte in text.bytes() {
        // A `:` of a relative path would read as a scheme; an absolute
        // one's (a drive letter) stays.
        let plain =
            byte.is_ascii_alphanumeric() || b"/-._~".contains(&byte) || (absolute && byte == b':');
        if plain {
            uri.push(byte as char);
        } else {
            uri.push_str(&format!("%{byte:02X}"));
        }
    }
    uri
}

/// The longest line given whole as a SARIF snippet.
#[cfg(feature = "sarif")]
const SNIPPET_MAX_BYTES: usize = 1000;

/// A SARIF region: the line, the columns in Unicode code points (the run's
/// `columnKind`; ours count bytes), and the user's line as the snippet.
#[cfg(feature = "sarif")]
fn sarif_region(
    report: &FileReport,
    d: &Diagnostic,
    l: &crate::diag::Location,
) -> serde_sarif::sarif::Region {
    let text = report
        .expanded
        .as_ref()
        .and_then(|e| e.user_line(&l.file, l.line));
    // Bytes before `byte` (0-based) as code points; past the end or inside
    // a character, the byte count stands.
    let chars_before = |byte: usize| match text {
        Some(t) if t.is_char_boundary(byte.min(t.len())) => {
            t[..byte.min(t.len())].chars().count() + byte.saturating_sub(t.len())
        }
        _ => byte,
    };
    let start = l.column.max(1) as usize - 1;
    let mut region = serde_sarif::sarif::Region::builder()
        .start_line(i64::from(l.line.max(1)))
        .start_column(chars_before(start) as i64 + 1)
        .build();
    if d.length > 0 {
        region.end_column = Some(chars_before(start + d.length as usize) as i64 + 1);
    }
    if let Some(t) = text.filter(|t| t.len() <= SNIPPET_MAX_BYTES) {
        region.snippet = Some(
            serde_sarif::sarif::ArtifactContent::builder()
                .text(t)
                .build(),
        );
    }
    region
}

/// SARIF 2.1.0 for every file: one rule per judge that spoke, one result per
/// diagnostic, with the line and column and the user's line as a snippet.
#[cfg(feature = "sarif")]
pub fn sarif(reports: &[FileReport]) -> String {
    use serde_sarif::sarif;
    let mut origins: Vec<Origin> = Vec::new();
    for d in reports.iter().flat_map(|r| &r.diagnostics) {
        if !origins.contains(&d.origin) {
            origins.push(d.origin);
        }
    }
    let rules = origins
        .iter()
        .map(|o| {
            sarif::ReportingDescriptor::builder()
                .id(o.as_str())
                .name(o.as_str())
                .short_description(&origin_description(*o).to_string())
                .build()
        })
        .collect::<Vec<_>>();
    let mut results = Vec::new();
    for r in reports {
        for d in &r.diagnostics {
            let level = match d.severity {
                Severity::Error => sarif::ResultLevel::Error,
                Severity::Warning => sarif::ResultLevel::Warning,
                Severity::Note => sarif::ResultLevel::Note,
            };
            let (file, at) = place(r, d);
            let artifact = sarif::ArtifactLocation::builder()
                .uri(artifact_uri(file))
                .build();
            let mut physical = sarif::PhysicalLocation::builder()
                .artifact_location(artifact)
                .build();
            if let Some(l) = at {
                physical.region = Some(sarif_region(r, d, l));
            }
            let rule_index = origins.iter().position(|o| *o == d.origin).unwrap_or(0);
            results.push(
                sarif::Result::builder()
                    .rule_id(d.origin.as_str())
                    .rule_index(rule_index as i64)
                    .level(level)
                    .message(&with_notes(d))
                    .locations(vec![
                        sarif::Location::builder()
                            .physical_location(physical)
                            .build(),
                    ])
                    .build(),
            );
        }
    }
    let driver = sarif::ToolComponent::builder()
        .name("shadelab")
        .version(env!("CARGO_PKG_VERSION"))
        .rules(rules)
        .build();
    let mut run = sarif::Run::builder().tool(driver).results(results).build();
    run.column_kind = Some(serde_json::Value::from("unicodeCodePoints"));
    let log = sarif::Sarif::builder()
        .version(sarif::Version::V2_1_0.to_string())
        .schema(sarif::SCHEMA_URL)
        .runs(vec![run])
        .build();
    serde_json::to_string_pretty(&log).unwrap_or_else(|e| format!("{{\"error\":\"{e}\"}}"))
}

#[cfg(feature = "junit")]
/// JUnit XML: one test suite, one test case per file. A file naga (or the
/// driver) rejected is a failure listing its diagnostics; one that could
/// not be read is an error; one no judge could decide is skipped.
pub fn junit(reports: &[FileReport]) -> String {
    use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};
    let mut suite = TestSuite::new("shadelab check");
    for r in reports {
        let listing: String = r
            .diagnostics
            .iter()
            .map(|d| format!("{}\n", one_line(r, d)))
            .collect();
        let first_error = r.diagnostics.iter().find(|d| d.is_error());
        let failed = r.io_error || r.verdict == Verdict::Error;
        let status = if failed {
            let kind = if r.io_error {
                NonSuccessKind::Error
            } else {
                NonSuccessKind::Failure
            };
            let mut status = TestCaseStatus::non_success(kind);
            if let Some(d) = first_error {
                status.set_message(d.message.as_str());
                status.set_type(d.origin.as_str());
            }
            status.set_description(listing.as_str());
            status
        } else if r.verdict == Verdict::Unchecked && r.driver_ok.is_none() {
            let mut status = TestCaseStatus::skipped();
            status.set_message("unchecked: naga cannot model this shader and no driver judged it");
            status
        } else {
            TestCaseStatus::success()
        };
        let mut case = TestCase::new(r.path.display().to_string(), status);
        case.set_classname(format!("shadelab.{}", r.stage.short()));
        if !listing.is_empty() && !failed {
            // Warnings and notes of a file that passed.
            case.set_system_out(listing.as_str());
        }
        suite.add_test_case(case);
    }
    let mut report = Report::new("shadelab");
    report.add_test_suite(suite);
    report
        .to_string()
        .unwrap_or_else(|e| format!("<!-- shadelab: cannot write JUnit XML: {e} -->\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_strings_escape_what_a_parser_reads_back() {
        let tricky = "say \"hi\" \\ tab\there\nline\r\u{1}é";
        let mut out = Json::default();
        out.open('{');
        out.key("s");
        out.string(tricky);
        out.key("list");
        out.open('[');
        out.number(3.0);
        out.number(98.5);
        out.number(f64::NAN);
        out.open('{');
        out.close('}');
        out.close(']');
        out.close('}');
        let text = out.finish();
        let back: serde_json::Value = serde_json::from_str(&text).expect(&text);
        assert_eq!(back["s"], tricky, "{text}");
        assert_eq!(
            back["list"],
            serde_json::json!([3, 98.5, null, {}]),
            "{text}"
        );
    }

    #[test]
    fn workflow_commands_escape_what_the_runner_reads() {
        assert_eq!(github_data("50% off\r\nnext"), "50%25 off%0D%0Anext");
        assert_eq!(github_property("a,b:c%.frag"), "a%2Cb%3Ac%25.frag");
    }

    #[test]
    #[cfg(feature = "sarif")]
    fn artifact_uris_are_relative_unless_the_path_is_not() {
        use std::path::Path;
        assert_eq!(
            artifact_uri(Path::new("shaders/a b.frag")),
            "shaders/a%20b.frag"
        );
        assert_eq!(artifact_uri(Path::new("c:d.frag")), "c%3Ad.frag");
        assert_eq!(
            artifact_uri(Path::new("/work/a.frag")),
            "file:///work/a.frag"
        );
    }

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

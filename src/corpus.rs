//! `check --manifest`: runs a corpus of cases with known verdicts and measures
//! how often shadelab agrees with a conforming compiler.

use std::path::{Path, PathBuf};

use crate::check::Checker;
use crate::glsl::validate::Verdict;
use crate::stage::Stage;

/// One row of a manifest (`path stage glsl_version expect_result check_link`).
#[derive(Debug, Clone)]
pub struct Case {
    pub path: PathBuf,
    pub stage: Stage,
    pub glsl_version: String,
    pub expect_pass: bool,
    pub check_link: bool,
}

/// A manifest that cannot be used, with the line at fault.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    #[error("{path}: cannot read manifest: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}:{line}: {message}")]
    Bad {
        path: String,
        line: usize,
        message: String,
    },
}

pub fn read_manifest(path: &Path) -> Result<Vec<Case>, ManifestError> {
    let text = std::fs::read_to_string(path).map_err(|source| ManifestError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let base = path.parent().unwrap_or(Path::new("."));
    let bad = |line: usize, message: String| ManifestError::Bad {
        path: path.display().to_string(),
        line,
        message,
    };
    let mut cases = Vec::new();
    for (i, row) in text.lines().enumerate() {
        let line = i + 1;
        if row.trim().is_empty() || (i == 0 && row.starts_with("path\t")) {
            continue;
        }
        let cols: Vec<&str> = row.split('\t').collect();
        if cols.len() != 5 {
            return Err(bad(
                line,
                format!("expected 5 tab-separated columns, found {}", cols.len()),
            ));
        }
        // Each field names its column (1-based, as a spreadsheet shows it).
        let field = |column: usize, name: &str, message: String| {
            bad(line, format!("column {column} ({name}): {message}"))
        };
        let stage = Stage::from_short(cols[1]).ok_or_else(|| {
            field(
                2,
                "stage",
                format!("`{}` is not vert, frag or geom", cols[1]),
            )
        })?;
        if !is_version_number(cols[2]) {
            return Err(field(
                3,
                "glsl_version",
                format!("`{}` is not a version number such as 1.30 or 330", cols[2]),
            ));
        }
        let expect_pass = match cols[3] {
            "pass" => true,
            "fail" => false,
            other => {
                return Err(field(
                    4,
                    "expect_result",
                    format!("`{other}` is not pass or fail"),
                ));
            }
        };
        let check_link = match cols[4] {
            "true" => true,
            "false" => false,
            other => {
                return Err(field(
                    5,
                    "check_link",
                    format!("`{other}` is not true or false"),
                ));
            }
        };
        let case_path = base.join(cols[0]);
        // A case that cannot be read has no verdict to compare: counting it
        // as a rejection would turn a broken corpus into perfect agreement.
        if let Err(message) = readable_file(&case_path) {
            return Err(field(
                1,
                "path",
                format!("{}: {message}", case_path.display()),
            ));
        }
        cases.push(Case {
            path: case_path,
            stage,
            glsl_version: cols[2].to_string(),
            expect_pass,
            check_link,
        });
    }
    if cases.is_empty() {
        return Err(bad(1, "the manifest lists no cases".into()));
    }
    Ok(cases)
}

/// `1.30` (piglit's spelling) or `330` (the `#version` one).
fn is_version_number(s: &str) -> bool {
    let (major, minor) = s.split_once('.').unwrap_or((s, "0"));
    let digits = |p: &str| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit());
    digits(major) && digits(minor)
}

/// A regular file that opens; FIFOs and devices are refused unopened.
fn readable_file(path: &Path) -> Result<(), String> {
    let meta = std::fs::metadata(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_string(),
        _ => e.to_string(),
    })?;
    if !meta.is_file() {
        return Err("not a regular file".into());
    }
    std::fs::File::open(path)
        .map(drop)
        .map_err(|e| e.to_string())
}

#[derive(Debug, Clone, Default)]
pub struct LineMatch {
    pub compared: usize,
    pub same_line: usize,
}

/// The figures `check --manifest --format json` prints.
#[derive(Debug, Clone, Default)]
pub struct CorpusReport {
    pub cases: usize,
    pub agreement: f64,
    pub pass_total: usize,
    pub pass_accepted: usize,
    pub fail_total: usize,
    pub fail_rejected: usize,
    pub unchecked: usize,
    pub false_rejects: Vec<String>,
    pub false_accepts: Vec<String>,
    pub line_match: LineMatch,
}

impl CorpusReport {
    /// The figures as one JSON object, its keys the fields' names
    /// (`check --manifest --format json`).
    pub fn to_json(&self) -> String {
        let mut out = crate::report::Json::default();
        out.open('{');
        for (key, n) in [
            ("cases", self.cases),
            ("pass_total", self.pass_total),
            ("pass_accepted", self.pass_accepted),
            ("fail_total", self.fail_total),
            ("fail_rejected", self.fail_rejected),
            ("unchecked", self.unchecked),
        ] {
            out.key(key);
            out.number(n as f64);
        }
        out.key("agreement");
        out.number(self.agreement);
        for (key, list) in [
            ("false_rejects", &self.false_rejects),
            ("false_accepts", &self.false_accepts),
        ] {
            out.key(key);
            out.open('[');
            for path in list {
                out.string(path);
            }
            out.close(']');
        }
        out.key("line_match");
        out.open('{');
        out.key("compared");
        out.number(self.line_match.compared as f64);
        out.key("same_line");
        out.number(self.line_match.same_line as f64);
        out.close('}');
        out.close('}');
        out.finish()
    }

    pub fn false_reject_rate(&self) -> f64 {
        if self.pass_total == 0 {
            0.0
        } else {
            self.false_rejects.len() as f64 / self.pass_total as f64
        }
    }
}

/// Runs every case. `base` is stripped from paths in the report.
pub fn run(cases: &[Case], checker: &mut Checker, base: &Path) -> CorpusReport {
    let mut r = CorpusReport {
        cases: cases.len(),
        ..Default::default()
    };
    for case in cases {
        let report = checker.check_file(&case.path, case.stage, case.check_link);
        let accepted = report.verdict != Verdict::Error;
        if report.verdict == Verdict::Unchecked {
            r.unchecked += 1;
        }
        let name = case
            .path
            .strip_prefix(base)
            .unwrap_or(&case.path)
            .display()
            .to_string();
        if case.expect_pass {
            r.pass_total += 1;
            if accepted {
                r.pass_accepted += 1;
            } else {
                r.false_rejects.push(name);
            }
        } else {
            r.fail_total += 1;
            if accepted {
                r.false_accepts.push(name);
            } else {
                r.fail_rejected += 1;
            }
        }
        if report.driver_ok.is_some()
            && let (Some(ours), Some(driver)) = (
                report.first_error_line(false),
                report.first_error_line(true),
            )
        {
            r.line_match.compared += 1;
            if ours == driver {
                r.line_match.same_line += 1;
            }
        }
    }
    r.agreement = if r.cases == 0 {
        0.0
    } else {
        (r.pass_accepted + r.fail_rejected) as f64 / r.cases as f64
    };
    r
}

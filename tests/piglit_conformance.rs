//! Conformance against Mesa's piglit glslparsertest cases.
//!
//! The corpus lives outside the repo; `.ci/run` points `SHADELAB_PIGLIT` at
//! `../shared/corpus/piglit`. Without it the test says it was skipped.
//!
//! The bars apply to the naga path alone (bridge + lint + naga, no driver):
//! that is the judge shadelab runs on every save before the driver compile,
//! so it is the one whose verdicts must agree with a conforming compiler.

use std::io::Write;
use std::path::PathBuf;

use shadelab::check::Checker;
use shadelab::corpus;

/// Prints past libtest's capture (it captures the print macros, not the
/// stderr handle), so skips and figures show in every CI log.
macro_rules! say {
    ($($arg:tt)*) => {{
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

const MIN_AGREEMENT: f64 = 0.97;
const MAX_FALSE_REJECTS: f64 = 0.0;

#[test]
fn piglit_agreement_on_the_naga_path() {
    let Some(dir) = std::env::var_os("SHADELAB_PIGLIT") else {
        say!(
            "SKIPPED: piglit conformance: SHADELAB_PIGLIT is not set (.ci/run sets it to ../shared/corpus/piglit)"
        );
        return;
    };
    let dir = PathBuf::from(dir);
    let manifest = dir.join("manifest.tsv");
    let cases = corpus::read_manifest(&manifest).expect("the manifest reads");
    let mut checker = Checker::new(false);
    let r = corpus::run(&cases, &mut checker, &dir);
    say!(
        "piglit (naga path): {} cases, agreement {:.1}%, pass accepted {}/{}, fail rejected {}/{}, unchecked {}, false rejects {:.1}%",
        r.cases,
        r.agreement * 100.0,
        r.pass_accepted,
        r.pass_total,
        r.fail_rejected,
        r.fail_total,
        r.unchecked,
        r.false_reject_rate() * 100.0
    );
    for p in &r.false_rejects {
        say!("  false reject: {p}");
    }
    for p in &r.false_accepts {
        say!("  false accept: {p}");
    }
    assert_eq!(r.cases, cases.len());
    assert_eq!(r.pass_total + r.fail_total, r.cases);
    assert!(
        r.agreement >= MIN_AGREEMENT,
        "agreement {:.1}% is below {:.0}%",
        r.agreement * 100.0,
        MIN_AGREEMENT * 100.0
    );
    assert!(
        r.false_reject_rate() <= MAX_FALSE_REJECTS,
        "false rejects {:.1}% exceed {:.0}%: {:?}",
        r.false_reject_rate() * 100.0,
        MAX_FALSE_REJECTS * 100.0,
        r.false_rejects
    );
}

#[test]
#[cfg(feature = "gl")]
fn piglit_with_the_driver_reports_line_agreement() {
    let Some(dir) = std::env::var_os("SHADELAB_PIGLIT") else {
        say!("SKIPPED: piglit --gl figures: SHADELAB_PIGLIT is not set");
        return;
    };
    // SAFETY: set before any GL context exists in this test process.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let dir = PathBuf::from(dir);
    let cases = corpus::read_manifest(&dir.join("manifest.tsv")).expect("the manifest reads");
    let mut checker = Checker::new(true);
    let r = corpus::run(&cases, &mut checker, &dir);
    say!(
        "piglit (--gl): agreement {:.1}%, false rejects {:.1}%, first error line same as Mesa's: {}/{}",
        r.agreement * 100.0,
        r.false_reject_rate() * 100.0,
        r.line_match.same_line,
        r.line_match.compared
    );
    // With the driver as a judge too, nothing naga accepted may be lost, and
    // the driver's rejections only add: agreement cannot fall below the naga path's.
    let mut naga_only = Checker::new(false);
    let n = corpus::run(&cases, &mut naga_only, &dir);
    assert!(r.fail_rejected >= n.fail_rejected);
    assert!(
        r.line_match.compared > 0,
        "no case had both a naga and a driver error line"
    );
    let same = r.line_match.same_line as f64 / r.line_match.compared as f64;
    assert!(
        same >= 0.8,
        "first error lines agree with Mesa in only {:.0}% of cases",
        same * 100.0
    );
}

/// Words of naga's internals that no message may show: arena indices, Rust
/// debug types, the `(in Function …)` trail.
fn leaks_internals(message: &str) -> bool {
    const DEBUG: &[&str] = &[
        "(in Function",
        "(in Entry point",
        "Vector {",
        "Scalar {",
        "Matrix {",
        " { kind:",
        "TypeName(",
        "Identifier(\"",
        "Handle(",
    ];
    let arena_index = message.match_indices('[').any(|(i, _)| {
        let rest = &message[i + 1..];
        let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
        digits > 0 && rest.as_bytes().get(digits) == Some(&b']') && message[..i].ends_with(' ')
    });
    arena_index || DEBUG.iter().any(|d| message.contains(d))
}

#[test]
fn no_message_shows_naga_internals_and_the_bridge_keeps_every_line() {
    let Some(dir) = std::env::var_os("SHADELAB_PIGLIT") else {
        say!("SKIPPED: piglit messages: SHADELAB_PIGLIT is not set");
        return;
    };
    // The detector itself sees what naga 31 would print unrewritten.
    assert!(leaks_internals(
        "Operation Multiply can't work with [6] (of type Vector { size: Tri })"
    ));
    assert!(!leaks_internals("'*' cannot take 'vec3' and 'vec2'"));
    let dir = PathBuf::from(dir);
    let cases = corpus::read_manifest(&dir.join("manifest.tsv")).expect("the manifest reads");
    let mut checker = Checker::new(false);
    let mut leaks = Vec::new();
    let mut moved = Vec::new();
    for case in &cases {
        let report = checker.check_file(&case.path, case.stage, false);
        for d in &report.diagnostics {
            if leaks_internals(&d.message) || d.notes.iter().any(|n| leaks_internals(n)) {
                leaks.push(format!("{}: {}", case.path.display(), d.message));
            }
        }
        // Every bridge rule is line-preserving: naga's line N is the user's line N.
        if let Some(expanded) = &report.expanded {
            let bridged = shadelab::glsl::bridge::bridge(&expanded.text, case.stage);
            if bridged.text.lines().count() != expanded.text.lines().count() {
                moved.push(case.path.display().to_string());
            }
        }
    }
    say!(
        "piglit messages: {} cases, {} messages leak naga internals, {} bridged texts change the line count",
        cases.len(),
        leaks.len(),
        moved.len()
    );
    assert!(leaks.is_empty(), "messages with naga internals: {leaks:#?}");
    assert!(moved.is_empty(), "the bridge moved lines in: {moved:#?}");
}

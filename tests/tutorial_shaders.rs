//! Shaders in the style of real tutorials and engines (tests/shaders/tutorial,
//! written for this project): interface blocks, material structs with
//! samplers, light arrays, `#define` loops, multi-declarators, explicit
//! locations, geometry shaders reading input blocks. Every one is valid
//! GL 3.3 (the driver compiles and links each pair), so the naga path must
//! never reject one, and must check every one fully: `ok`, not `unchecked`
//! (geometry shaders excepted: naga has no geometry stage). The driver
//! links a geometry shader behind a vertex stage made from its inputs.

use std::io::Write;
use std::path::{Path, PathBuf};

use shadelab::check::Checker;
use shadelab::glsl::validate::Verdict;
use shadelab::stage::Stage;

macro_rules! say {
    ($($arg:tt)*) => {{
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

fn shaders() -> Vec<(PathBuf, Stage)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/shaders/tutorial");
    let mut out: Vec<(PathBuf, Stage)> = std::fs::read_dir(&dir)
        .expect("tests/shaders/tutorial exists")
        .filter_map(|e| {
            let path = e.ok()?.path();
            let stage = match path.extension()?.to_str()? {
                "vert" => Stage::Vertex,
                "frag" => Stage::Fragment,
                "geom" => Stage::Geometry,
                _ => return None,
            };
            Some((path, stage))
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[test]
fn every_tutorial_shader_is_fully_checked_by_naga() {
    let files = shaders();
    assert!(files.len() >= 40, "only {} tutorial shaders", files.len());
    let mut checker = Checker::new(false);
    let mut failures = Vec::new();
    for (path, stage) in &files {
        let report = checker.check_file(path, *stage, false);
        // naga has no geometry stage: the only shaders that may be unchecked.
        let expected = if *stage == Stage::Geometry {
            Verdict::Unchecked
        } else {
            Verdict::Ok
        };
        if report.verdict != expected {
            let first = report
                .diagnostics
                .iter()
                .find(|d| d.severity != shadelab::diag::Severity::Note)
                .map(ToString::to_string)
                .unwrap_or_default();
            failures.push(format!(
                "{}: {} — {first}",
                path.file_name().unwrap().to_string_lossy(),
                report.verdict.as_str()
            ));
        }
    }
    say!(
        "tutorial shaders: {} of {} ok on the naga path",
        files.len() - failures.len(),
        files.len()
    );
    for f in &failures {
        say!("  {f}");
    }
    assert!(failures.is_empty(), "not ok: {failures:#?}");
}

#[test]
#[cfg(feature = "gl")]
fn the_driver_compiles_every_tutorial_shader() {
    // SAFETY: set before any GL context exists in this test process.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let mut checker = Checker::new(true);
    let mut rejected = Vec::new();
    for (path, stage) in shaders() {
        let report = checker.check_file(&path, stage, true);
        match report.driver_ok {
            None => {
                say!("SKIPPED: tutorial shaders with the driver: no headless GL");
                return;
            }
            Some(false) => rejected.push(path.display().to_string()),
            Some(true) => {}
        }
    }
    assert!(rejected.is_empty(), "the driver rejects {rejected:#?}");
}

/// naga 31 panics on a global `const` array indexed inside another constant
/// expression (valid GLSL, compiled by Mesa). A crash of naga's is caught and
/// never blocks the shader: the driver decides.
#[test]
fn a_naga_panic_never_rejects_a_valid_shader() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("const_index.vert");
    std::fs::write(
        &path,
        "#version 330\nconst int start[3] = int[3](3, 2, 1);\nuniform vec4 u[start[2] + 1];\nvoid main() { gl_Position = u[0]; }\n",
    )
    .expect("the shader is written");
    let report = Checker::new(false).check_file(&path, Stage::Vertex, false);
    assert_ne!(report.verdict, Verdict::Error, "{:#?}", report.diagnostics);
}

/// An extension none of our judges models changes the rules (here
/// GL_ARB_gpu_shader5's implicit int→uint): the shader is left to the
/// driver, never rejected; without the extension the same line is an error.
#[test]
fn an_unmodelled_extension_leaves_the_shader_to_the_driver() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let body = "out vec4 c;\nvoid main() { uint u = 1; c = vec4(float(u)); }\n";
    let with = dir.path().join("with.frag");
    let without = dir.path().join("without.frag");
    std::fs::write(
        &with,
        format!("#version 330\n#extension GL_ARB_gpu_shader5 : enable\n{body}"),
    )
    .expect("written");
    std::fs::write(&without, format!("#version 330\n\n{body}")).expect("written");
    let mut checker = Checker::new(false);
    let report = checker.check_file(&with, Stage::Fragment, false);
    assert_eq!(
        report.verdict,
        Verdict::Unchecked,
        "{:#?}",
        report.diagnostics
    );
    assert!(
        report
            .diagnostics
            .iter()
            .any(|d| d.message.contains("GL_ARB_gpu_shader5") && d.line() == Some(2))
    );
    let report = checker.check_file(&without, Stage::Fragment, false);
    assert_eq!(report.verdict, Verdict::Error);
    assert_eq!(report.first_error_line(false), Some(4));
}

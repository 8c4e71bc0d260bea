//! Hostile shader sources: each one used to abort, hang or exhaust memory
//! (issue 8). Every one must now end quickly with one clear error at the
//! user's line, on the CLI and through the library from any thread.
//!
//! The sources are generated here, never stored.

use std::path::Path;
#[cfg(feature = "cli")]
use std::time::Duration;

#[cfg(feature = "cli")]
mod watchdog;

use shadelab::glsl::limits::{MAX_CHAIN, MAX_ELSE_CHAIN, MAX_NAGA_FUNCTION_TOKENS, MAX_NESTING};
use shadelab::glsl::source::{self, MemoryLoader};
use shadelab::glsl::validate::{self, Verdict};
use shadelab::stage::Stage;

fn fragment(body: &str) -> String {
    format!(
        "#version 330\nout vec4 color;\nuniform float u;\nfloat f(float a) {{ return a; }}\nvoid main() {{\n{body}\ncolor = vec4(x);\n}}\n"
    )
}

/// The hostile shapes, each past its limit by far (the sizes that used to
/// overflow an 8 MiB stack or run for minutes).
fn hostile() -> Vec<(&'static str, String, &'static str)> {
    vec![
        (
            "parentheses",
            fragment(&format!(
                "float x = {}1.0{};",
                "(".repeat(10_000),
                ")".repeat(10_000)
            )),
            "nesting deeper than",
        ),
        (
            "blocks",
            fragment(&format!(
                "float x = 0.0; {}x = 1.0;{}",
                "{".repeat(5_000),
                "}".repeat(5_000)
            )),
            "nesting deeper than",
        ),
        (
            "ifs",
            fragment(&format!(
                "float x = 0.0; {}x = 1.0;",
                "if (u > 0.0) ".repeat(5_000)
            )),
            "operators in one statement",
        ),
        (
            "sum",
            fragment(&format!("float x = {};", vec!["1.0"; 8_000].join("+"))),
            "operators in one statement",
        ),
        (
            "calls",
            fragment(&format!(
                "float x = {}1.0{};",
                "f(".repeat(3_000),
                ")".repeat(3_000)
            )),
            "nesting deeper than",
        ),
        (
            "negations",
            fragment(&format!("float x = {}u;", "- ".repeat(30_000))),
            "operators in one statement",
        ),
        (
            "else-if chain",
            fragment(&format!(
                "float x = 0.0; if (u > 0.0) {{ x = 1.0; }} {}",
                "else if (u > 1.0) { x = 2.0; } ".repeat(5_000)
            )),
            "`else` branches",
        ),
        (
            "#define doubling",
            {
                let mut s = String::from("#version 330\nout vec4 color;\n#define M0 u\n");
                for k in 1..=30 {
                    s += &format!("#define M{k} (M{} + M{})\n", k - 1, k - 1);
                }
                s + "uniform float u;\nvoid main() { color = vec4(M30); }\n"
            },
            "tokens after macro expansion",
        ),
        (
            "#if parentheses",
            format!(
                "#version 330\n#if {}1{}\n#endif\nout vec4 color;\nvoid main() {{ color = vec4(1.0); }}\n",
                "(".repeat(100_000),
                ")".repeat(100_000)
            ),
            "nesting deeper than",
        ),
    ]
}

#[test]
fn hostile_sources_are_one_error_at_the_users_line_from_any_thread() {
    for (name, text, message) in hostile() {
        let path = Path::new("hostile.frag");
        let mut loader = MemoryLoader::default().with(path, text.clone());
        let expanded = source::expand(path, &mut loader).expect("expands");
        // A test thread has a 2 MiB stack: the judges must not depend on
        // the caller's.
        let validation = std::thread::Builder::new()
            .stack_size(2 << 20)
            .spawn(move || validate::validate(&expanded, Stage::Fragment))
            .unwrap()
            .join()
            .unwrap_or_else(|_| panic!("{name}: validation panicked"));
        assert_eq!(validation.verdict, Verdict::Error, "{name}");
        let errors: Vec<_> = validation
            .diagnostics
            .iter()
            .filter(|d| d.is_error())
            .collect();
        assert_eq!(errors.len(), 1, "{name}: {errors:?}");
        assert!(
            errors[0].message.contains(message),
            "{name}: {}",
            errors[0].message
        );
        let line = errors[0].line().expect("has a line") as usize;
        assert!(
            line > 1 && line <= text.lines().count(),
            "{name}: line {line}"
        );
    }
}

#[test]
fn sources_at_the_limits_are_still_judged() {
    // Just inside every limit: the verdict is naga's, not the limit's.
    let deep = MAX_NESTING - 10;
    let nested = |open: &str, inner: &str, close: &str| {
        fragment(&format!(
            "float x = 0.0; {}{inner}{};",
            open.repeat(deep),
            close.repeat(deep)
        ))
    };
    let cases = [
        nested("x = (", "1.0", ")"),
        // Calls, unary operators and statements nest in our parser and
        // checker as in naga: on a test thread's 2 MiB stack, the deepest
        // must still be judged.
        nested("x = abs(", "u", ")"),
        // Past 4 KiB the lint and the checker run on a thread of their own,
        // beside naga: it must hold them at the limit too.
        nested("x = abs(", "u", ")") + &format!("// {}\n", "padding ".repeat(600)),
        nested("x = -(", "1.0", ")"),
        nested("if (u > 0.0) ", "x = 1.0", ""),
        nested("{ ", "x = 1.0; ", "}"),
        fragment(&format!(
            "float x = {};",
            vec!["u"; MAX_CHAIN / 2].join("+")
        )),
        fragment(&format!(
            "float x = 0.0; if (u > 0.0) {{ x = 1.0; }} {}",
            "else if (u > 1.0) { x = 2.0; } ".repeat(MAX_ELSE_CHAIN - 1)
        )),
    ];
    for text in cases {
        let path = Path::new("edge.frag");
        let mut loader = MemoryLoader::default().with(path, text);
        let expanded = source::expand(path, &mut loader).expect("expands");
        let v = validate::validate(&expanded, Stage::Fragment);
        assert_eq!(v.verdict, Verdict::Ok, "{:?}", v.diagnostics);
    }
}

#[test]
fn a_function_too_long_for_naga_is_left_to_the_driver() {
    let body = format!(
        "float x = 0.0;\n{}",
        "x = x + u;\n".repeat(MAX_NAGA_FUNCTION_TOKENS + 1)
    );
    let path = Path::new("long.frag");
    let mut loader = MemoryLoader::default().with(path, fragment(&body));
    let expanded = source::expand(path, &mut loader).expect("expands");
    let v = validate::validate(&expanded, Stage::Fragment);
    assert_eq!(v.verdict, Verdict::Unchecked, "{:?}", v.diagnostics);
    let warning = v
        .diagnostics
        .iter()
        .find(|d| d.message.contains("tokens in reasonable time"))
        .expect("says why");
    // The token past the limit: `{` of main, then `float x = 0.0 ;`, six per line.
    let line = 6 + (MAX_NAGA_FUNCTION_TOKENS - 5).div_ceil(6) as u32;
    assert_eq!(warning.line(), Some(line), "{warning}");
}

#[cfg(feature = "cli")]
/// Runs the binary with a deadline: its exit code and all it printed.
fn shadelab_within(args: &[&str], deadline: Duration) -> (Option<i32>, String) {
    let mut command = watchdog::shadelab();
    command.args(args);
    let out = watchdog::run(command, deadline);
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.code(), text)
}

#[test]
#[cfg(feature = "cli")]
fn check_ends_every_hostile_file_with_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut paths = Vec::new();
    for (k, (_, text, _)) in hostile().into_iter().enumerate() {
        let p = dir.path().join(format!("h{k}.frag"));
        std::fs::write(&p, text).unwrap();
        paths.push(p);
    }
    let args: Vec<&str> = std::iter::once("check")
        .chain(paths.iter().map(|p| p.to_str().unwrap()))
        .collect();
    let (code, out) = shadelab_within(&args, Duration::from_secs(60));
    assert_eq!(code, Some(1), "{out}");
    for p in &paths {
        assert!(
            out.contains(&format!("{}: error", p.display())),
            "{}: {out}",
            p.display()
        );
    }
    assert!(!out.contains("overflowed"), "{out}");
}

/// Mesa dies with SIGFPE folding this (naga accepts it: the value is
/// undefined in GLSL, not an error).
#[cfg(all(feature = "gl", feature = "cli"))]
const DRIVER_KILLER: &str = "#version 330 core\nout vec4 color;\nvoid main() {\n    int m = -2147483647 - 1;\n    int d = -1;\n    color = vec4(float(m / d));\n}\n";

#[test]
#[cfg(all(feature = "gl", feature = "cli"))]
fn a_crashing_driver_is_a_diagnostic_and_the_next_job_gets_a_fresh_child() {
    use shadelab::platform::driver_sandbox::{DriverSandbox, Job, SandboxError};
    // A stand-in for a driver that dies on its first job, whatever the job.
    let dir = tempfile::tempdir().unwrap();
    let fake = dir.path().join("dies-with-sigfpe");
    std::fs::write(&fake, "#!/bin/sh\nread job\nkill -FPE $$\n").unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let mut sandbox = DriverSandbox::new(&fake);
    let job = Job {
        compatibility: false,
        stages: vec![(
            Stage::Fragment,
            "#version 330 core\nvoid main() {}\n".into(),
        )],
        link: false,
    };
    for _ in 0..2 {
        assert_eq!(
            sandbox.judge(&job).unwrap_err(),
            SandboxError::Crashed("SIGFPE".into())
        );
    }
    // The real worker, on Mesa: a shader that compiles is judged normally.
    let mut real = DriverSandbox::new(env!("CARGO_BIN_EXE_shadelab"));
    match real.judge(&job) {
        Ok(verdict) => assert!(!verdict.failed(), "{verdict:?}"),
        Err(SandboxError::Unavailable(why)) => eprintln!("SKIPPED the real driver: {why}"),
        Err(e) => panic!("{e}"),
    }
}

#[test]
#[cfg(all(feature = "gl", feature = "cli"))]
fn check_gl_survives_the_driver_and_judges_the_other_files() {
    let dir = tempfile::tempdir().unwrap();
    let killer = dir.path().join("killer.frag");
    let fine = dir.path().join("fine.frag");
    std::fs::write(&killer, DRIVER_KILLER).unwrap();
    std::fs::write(
        &fine,
        "#version 330 core\nout vec4 color;\nvoid main() { color = vec4(1.0); }\n",
    )
    .unwrap();
    let (code, out) = shadelab_within(
        &[
            "check",
            "--gl",
            killer.to_str().unwrap(),
            fine.to_str().unwrap(),
        ],
        Duration::from_secs(60),
    );
    assert!(out.contains(&format!("{}: ok", fine.display())), "{out}");
    if out.contains("no headless GL driver") {
        eprintln!("SKIPPED: no headless GL driver here");
        return;
    }
    // This Mesa crashes on it (llvmpipe does); another driver may not.
    if out.contains("crashed") {
        assert!(
            out.contains("the GL driver crashed compiling this shader (SIGFPE)"),
            "{out}"
        );
        assert!(
            out.contains(&format!("{}: error", killer.display())),
            "{out}"
        );
        assert_eq!(code, Some(1), "{out}");
    } else {
        eprintln!("note: this driver did not crash on the INT_MIN / -1 shader");
    }
}

#[test]
#[cfg(all(feature = "workbench", feature = "cli"))]
fn render_refuses_a_program_that_kills_the_driver_without_dying() {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::copy(
        root.join("shaders/common.vert"),
        dir.path().join("common.vert"),
    )
    .unwrap();
    std::fs::write(dir.path().join("killer.frag"), DRIVER_KILLER).unwrap();
    let preset = dir.path().join("killer.toml");
    std::fs::write(
        &preset,
        "name = \"killer\"\n[[pass]]\nkind = \"forward\"\nvertex = \"common.vert\"\nfragment = \"killer.frag\"\n[[object]]\nshape = \"sphere\"\nradius = 1\n",
    )
    .unwrap();
    let png = dir.path().join("out.png");
    let (code, out) = shadelab_within(
        &[
            "render",
            preset.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
            "--size",
            "32x32",
        ],
        Duration::from_secs(60),
    );
    // Either the driver crashed in the child (an error, exit 1) or this
    // driver compiles it: never a signal in shadelab itself.
    assert!(code.is_some(), "killed by a signal: {out}");
    if out.contains("crashed") {
        assert_eq!(code, Some(1), "{out}");
        assert!(out.contains("killer.frag"), "{out}");
        assert!(!png.exists());
    }
}

#[test]
fn a_geometry_shader_checked_as_a_vertex_shader_says_so_at_its_layout() {
    let text = "#version 330 core\nlayout(triangles) in;\nlayout(triangle_strip, max_vertices = 3) out;\nin vec3 vPos[];\nout vec3 gPos;\nvoid main() {\n    for (int i = 0; i < 3; i++) {\n        gPos = vPos[i];\n        gl_Position = gl_in[i].gl_Position;\n        EmitVertex();\n    }\n    EndPrimitive();\n}\n";
    let path = Path::new("g.vert");
    let mut loader = MemoryLoader::default().with(path, text);
    let expanded = source::expand(path, &mut loader).expect("expands");
    let v = validate::validate(&expanded, Stage::Vertex);
    assert_eq!(v.verdict, Verdict::Error);
    let first = v.diagnostics.iter().find(|d| d.is_error()).unwrap();
    assert_eq!(first.line(), Some(2), "{first}");
    assert!(first.message.contains("geometry shader"), "{first}");
    for d in &v.diagnostics {
        assert!(!d.message.contains("_sl_"), "the bridge's names leak: {d}");
    }
}

#[test]
fn an_overflowing_division_in_an_if_is_named_in_glsl_words() {
    let text = "#version 330 core\n#if (-9223372036854775807 - 1) / -1\n#endif\nout vec4 color;\nvoid main() { color = vec4(1.0); }\n";
    let path = Path::new("pp.frag");
    let mut loader = MemoryLoader::default().with(path, text);
    let expanded = source::expand(path, &mut loader).expect("expands");
    let v = validate::validate(&expanded, Stage::Fragment);
    let first = v
        .diagnostics
        .iter()
        .find(|d| d.is_error())
        .expect("an error");
    assert_eq!(first.line(), Some(2), "{first}");
    assert!(first.message.contains("overflows"), "{first}");
    assert!(!first.message.contains("DivisionByZero"), "{first}");
}

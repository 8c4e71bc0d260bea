//! The shaders shipped in `shaders/` must pass every judge, and the CLI must
//! report a broken copy of them at the right place in every output format.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Once;

use shadelab::check::{Checker, FileReport};
use shadelab::diag::Origin;
use shadelab::gl::{compile_shader, link_program};
use shadelab::glsl::source::{self, FsLoader};
use shadelab::glsl::validate::Verdict;
use shadelab::glsl::{reflect, validate};
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::stage::Stage;

fn shaders_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders")
}

/// Every file under `dir`, sorted.
fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(d) = pending.pop() {
        for entry in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let path = entry.unwrap().path();
            if path.is_dir() {
                pending.push(path);
            } else {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// The shipped stage files (includes are checked through the files that include them).
fn shipped() -> Vec<(PathBuf, Stage)> {
    let files: Vec<_> = walk(&shaders_dir())
        .into_iter()
        .filter_map(|p| Stage::from_path(&p).map(|s| (p, s)))
        .collect();
    assert!(
        !files.is_empty(),
        "no shaders under {}",
        shaders_dir().display()
    );
    files
}

/// Mesa's on-disk shader cache would hide compile work and write outside the
/// build tree; turn it off before this process makes any GL call.
fn disable_mesa_cache() {
    static ENV: Once = Once::new();
    ENV.call_once(|| {
        // SAFETY: runs once, and every test that makes GL or EGL calls (the
        // only code here that reads the environment outside std, whose own
        // reads take std's environment lock) waits on this `Once` first.
        unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    });
}

fn describe(report: &FileReport) -> String {
    let mut out = format!(
        "{}: verdict {}, naga {}, driver_ok {:?}",
        report.path.display(),
        report.verdict.as_str(),
        report.naga_verdict.as_str(),
        report.driver_ok
    );
    for d in &report.diagnostics {
        out.push_str(&format!("\n    [{}] {d}", d.origin.as_str()));
    }
    out
}

fn assert_all_pass(use_gl: bool) {
    let mut checker = Checker::new(use_gl);
    let mut problems = Vec::new();
    for (path, stage) in shipped() {
        let report = checker.check_file(&path, stage, false);
        let errors = report.diagnostics.iter().any(|d| d.is_error());
        let driver_missing = use_gl && report.driver_ok != Some(true);
        if report.verdict != Verdict::Ok || errors || driver_missing {
            problems.push(describe(&report));
        }
    }
    assert!(
        problems.is_empty(),
        "shipped shaders failed (gl: {use_gl}):\n{}",
        problems.join("\n")
    );
}

#[test]
fn shipped_shaders_pass_the_naga_path() {
    assert_all_pass(false);
}

#[test]
fn shipped_shaders_pass_the_driver() {
    disable_mesa_cache();
    assert_all_pass(true);
}

/// No file in shaders/ escapes checking: every include is used by some shader.
#[test]
fn every_include_is_checked_through_a_shader() {
    let mut used = Vec::new();
    for (path, _) in shipped() {
        let expanded = source::expand(&path, &mut FsLoader)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.diagnostic));
        used.extend(expanded.paths().map(Path::to_path_buf));
    }
    let unused: Vec<_> = walk(&shaders_dir())
        .into_iter()
        .filter(|p| Stage::from_path(p).is_none())
        .filter(|p| !used.contains(p))
        .collect();
    assert!(unused.is_empty(), "never included: {unused:?}");
}

/// The shipped vertex shader links with every shipped fragment shader, so the
/// interfaces (names, types, the matrix varying) agree.
#[test]
fn common_vertex_shader_links_with_every_fragment_shader() {
    disable_mesa_cache();
    let gl = HeadlessGl::new(Profile::Core).unwrap_or_else(|e| panic!("no headless GL: {e}"));
    let expand = |path: &Path| {
        source::expand(path, &mut FsLoader)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.diagnostic))
            .text
    };
    let vertex_path = shaders_dir().join("common.vert");
    let vertex = compile_shader(gl.gl(), Stage::Vertex, &expand(&vertex_path))
        .unwrap_or_else(|m| panic!("common.vert: {m:#?}"));
    let mut problems = Vec::new();
    for (path, stage) in shipped() {
        if stage != Stage::Fragment {
            continue;
        }
        let fragment = match compile_shader(gl.gl(), stage, &expand(&path)) {
            Ok(f) => f,
            Err(m) => {
                problems.push(format!("{}: {m:#?}", path.display()));
                continue;
            }
        };
        if let Err(m) = link_program(gl.gl(), &[&vertex.shader, &fragment.shader]) {
            problems.push(format!("common.vert + {}: {m:#?}", path.display()));
        }
    }
    assert!(
        problems.is_empty(),
        "link failures:\n{}",
        problems.join("\n")
    );
}

fn shadelab(args: &[&str], paths: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .env("MESA_SHADER_CACHE_DISABLE", "true")
        .arg("check")
        .args(args)
        .args(paths)
        .output()
        .expect("cannot run shadelab")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn show(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        stdout(o),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn cli_accepts_the_shipped_folder() {
    for args in [&[][..], &["--gl"][..]] {
        let out = shadelab(args, &[&shaders_dir()]);
        assert_eq!(out.status.code(), Some(0), "check {args:?}: {}", show(&out));
        let text = stdout(&out);
        for (path, _) in shipped() {
            assert!(
                text.contains(&format!("{}: ok", path.display())),
                "no `ok` for {}: {text}",
                path.display()
            );
        }
    }
}

#[test]
fn cli_exits_2_for_a_missing_path() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.frag");
    let out = shadelab(&[], &[&missing]);
    assert_eq!(out.status.code(), Some(2), "{}", show(&out));
}

/// A copy of shaders/ in a temporary folder.
fn copy_of_shaders() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let from = shaders_dir();
    for file in walk(&from) {
        let to = dir.path().join(file.strip_prefix(&from).unwrap());
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(&file, &to).unwrap();
    }
    dir
}

/// Replaces the one line of `file` containing `needle` by `line`; returns
/// the 1-based line number.
fn break_line(file: &Path, needle: &str, line: &str) -> u32 {
    let text = std::fs::read_to_string(file).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let index = lines
        .iter()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("{} has no line with {needle:?}", file.display()));
    lines[index] = line;
    std::fs::write(file, lines.join("\n") + "\n").unwrap();
    index as u32 + 1
}

/// Where a mistake was planted, as every format must report it.
struct Planted {
    /// The shader given to the CLI.
    shader: PathBuf,
    /// The file holding the mistake (the shader or one of its includes).
    file: PathBuf,
    line: u32,
    column: u32,
    text: &'static str,
}

fn assert_reported(dir: &Path, p: &Planted) {
    // gcc: `file:line:col: error: …`, one line each.
    let gcc = shadelab(&["--format", "gcc"], &[dir]);
    assert_eq!(gcc.status.code(), Some(1), "gcc: {}", show(&gcc));
    let want = format!("{}:{}:{}: error:", p.file.display(), p.line, p.column);
    assert!(
        stdout(&gcc).lines().any(|l| l.starts_with(&want)),
        "gcc output lacks {want:?}: {}",
        show(&gcc)
    );

    // json: the broken file is an error, its first error diagnostic on the line.
    let json = shadelab(&["--format", "json"], &[dir]);
    assert_eq!(json.status.code(), Some(1), "json: {}", show(&json));
    let value: serde_json::Value = serde_json::from_slice(&json.stdout)
        .unwrap_or_else(|e| panic!("json output does not parse ({e}): {}", show(&json)));
    let files = value["files"].as_array().expect("`files` array");
    let entry = files
        .iter()
        .find(|f| f["path"].as_str() == Some(&p.shader.display().to_string()))
        .unwrap_or_else(|| panic!("no entry for {}: {value}", p.shader.display()));
    assert_eq!(entry["verdict"], "error", "{entry}");
    let first = entry["diagnostics"]
        .as_array()
        .and_then(|ds| ds.iter().find(|d| d["severity"] == "error"))
        .unwrap_or_else(|| panic!("no error diagnostic: {entry}"));
    assert_eq!(first["file"].as_str(), Some(&*p.file.display().to_string()));
    assert_eq!(first["line"].as_u64(), Some(u64::from(p.line)), "{first}");
    assert_eq!(
        first["column"].as_u64(),
        Some(u64::from(p.column)),
        "{first}"
    );
    for f in files.iter().filter(|f| f["path"] != entry["path"]) {
        assert_eq!(f["verdict"], "ok", "an unbroken copy failed: {f}");
    }

    // human: an excerpt of the user's line, with its number.
    let human = shadelab(&["--format", "human"], &[dir]);
    assert_eq!(human.status.code(), Some(1), "human: {}", show(&human));
    let text = stdout(&human);
    let excerpt = text
        .lines()
        .find(|l| l.contains(p.text.trim()))
        .unwrap_or_else(|| panic!("human output lacks the line {:?}: {text}", p.text));
    assert!(
        excerpt.trim_start().starts_with(&p.line.to_string()),
        "excerpt not numbered {}: {excerpt:?}",
        p.line
    );
    assert!(
        text.contains(&format!("{}: error", p.shader.display())),
        "no error verdict line: {text}"
    );
}

#[test]
fn cli_reports_a_broken_shader_in_every_format() {
    let dir = copy_of_shaders();
    let shader = dir.path().join("pbr.frag");
    let text = "    vec3 v = normalize(eyePosition - worldPos);";
    let line = break_line(&shader, "vec3 v = normalize(eyePos - worldPos);", text);
    let column = text.find("eyePosition").unwrap() as u32 + 1;
    let planted = Planted {
        file: shader.clone(),
        shader,
        line,
        column,
        text,
    };
    assert_reported(dir.path(), &planted);
}

#[test]
fn cli_reports_a_mistake_in_an_include_at_the_include() {
    let dir = copy_of_shaders();
    let include = dir.path().join("include").join("brdf.glsl");
    // Only pbr.frag may report the include's mistake: drop the other user.
    std::fs::remove_file(dir.path().join("reflection.frag")).unwrap();
    let text = "    float nDotH = max(dot(n, halfway), 0.0);";
    let line = break_line(&include, "float nDotH = max(dot(n, h), 0.0);", text);
    let column = text.find("halfway").unwrap() as u32 + 1;
    let planted = Planted {
        shader: dir.path().join("pbr.frag"),
        file: include,
        line,
        column,
        text,
    };
    assert_reported(dir.path(), &planted);
}

#[test]
fn driver_agrees_on_the_planted_line() {
    disable_mesa_cache();
    let dir = copy_of_shaders();
    let shader = dir.path().join("blinn_phong.frag");
    let line = break_line(
        &shader,
        "vec3 v = normalize(eyePos - worldPos);",
        "    vec3 v = normalize(eyePos - worldPosition);",
    );
    let report = Checker::new(true).check_file(&shader, Stage::Fragment, false);
    assert_eq!(report.verdict, Verdict::Error, "{}", describe(&report));
    assert_eq!(report.driver_ok, Some(false), "{}", describe(&report));
    assert_eq!(
        report.first_error_line(false),
        Some(line),
        "{}",
        describe(&report)
    );
    assert_eq!(
        report.first_error_line(true),
        Some(line),
        "{}",
        describe(&report)
    );
    // Both judges blame the misspelt name first.
    for driver in [false, true] {
        let first = report
            .diagnostics
            .iter()
            .find(|d| d.is_error() && ((d.origin == Origin::Driver) == driver));
        assert!(
            first.is_some_and(|d| d.message.contains("worldPosition")),
            "{}",
            describe(&report)
        );
    }
}

/// The annotations the workbench reads parse cleanly and fit their uniforms:
/// every visible value uniform has a `@default` of its size, inside its
/// `@range`, and `@color` is only on vec3/vec4.
#[test]
fn shipped_annotations_are_well_formed() {
    let mut problems = Vec::new();
    let mut defaults = 0;
    for (path, stage) in shipped() {
        let expanded = source::expand(&path, &mut FsLoader)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.diagnostic));
        let validation = validate::validate(&expanded, stage);
        let (uniforms, diagnostics) = reflect::reflect(&validation, &expanded);
        for d in diagnostics {
            problems.push(format!("{}: {d}", path.display()));
        }
        for u in uniforms {
            let at = format!("{}:{} `{}`", u.file.display(), u.line, u.name);
            let a = &u.annotations;
            let components = match u.glsl_type.as_str() {
                "float" | "int" | "uint" | "bool" => Some(1),
                "vec2" => Some(2),
                "vec3" => Some(3),
                "vec4" => Some(4),
                _ => None,
            };
            if a.color && !matches!(u.glsl_type.as_str(), "vec3" | "vec4") {
                problems.push(format!("{at}: @color on a {}", u.glsl_type));
            }
            if a.hidden || u.glsl_type.starts_with("sampler") {
                continue;
            }
            let Some(n) = components else {
                problems.push(format!("{at}: a visible {} has no control", u.glsl_type));
                continue;
            };
            match &a.default {
                None => problems.push(format!("{at}: no @default")),
                Some(d) if d.len() != n => {
                    problems.push(format!("{at}: @default has {} values, wants {n}", d.len()))
                }
                Some(d) => {
                    defaults += 1;
                    if let Some((lo, hi)) = a.range {
                        if d.iter().any(|v| *v < lo || *v > hi) {
                            problems.push(format!("{at}: @default {d:?} outside [{lo}, {hi}]"));
                        }
                        if a.log && lo <= 0.0 {
                            problems.push(format!("{at}: @log with a range reaching {lo}"));
                        }
                    }
                }
            }
        }
    }
    assert!(
        problems.is_empty(),
        "annotation problems:\n{}",
        problems.join("\n")
    );
    // flat 4, blinn_phong 6, pbr 8: a reflection that finds none would pass vacuously.
    assert!(
        defaults >= 18,
        "only {defaults} uniforms with a @default were reflected"
    );
}

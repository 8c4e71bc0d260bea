//! Hostile sources and includes (issue 8): devices, FIFOs, include bombs,
//! paths that climb out of the folder the user opened, includes hidden in
//! comments or `#if 0`, and text that is not plain UTF-8 with LF line ends.
//! Each case ran away, hung, leaked a file or gave a baffling message before;
//! each now ends quickly with one clear line, or works.
//!
//! The CLI runs under a watchdog: a regression fails the test instead of
//! hanging CI or filling the machine's memory.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

mod watchdog;

/// The longest a hostile case may take; all of them take well under a second.
const WATCHDOG: Duration = Duration::from_secs(20);

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

impl Run {
    fn all(&self) -> String {
        format!("{}{}", self.stdout, self.stderr)
    }
}

/// The run exited with `code` and said each of `needles` (on stdout or stderr).
fn expect(run: &Run, code: i32, needles: &[&str]) {
    let all = run.all();
    assert_eq!(run.code, code, "{all}");
    for needle in needles {
        assert!(all.contains(needle), "no {needle:?} in:\n{all}");
    }
}

/// Runs `shadelab ARGS` in `cwd`, killed (and the test failed) after [`WATCHDOG`].
fn shadelab(cwd: &Path, args: &[&str]) -> Run {
    let mut command = watchdog::shadelab();
    command.args(args).current_dir(cwd);
    let out = watchdog::run(command, WATCHDOG);
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// A fresh folder with these files in it.
fn folder(files: &[(&str, &[u8])]) -> tempfile::TempDir {
    let dir = tempfile::Builder::new()
        .prefix("shadelab-hostile-")
        .tempdir()
        .expect("temp dir");
    for (name, bytes) in files {
        let path = dir.path().join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, bytes).unwrap();
    }
    dir
}

const MAIN: &str = "void main() { o = vec4(1.0); }\n";

/// A fragment shader whose second line is `line`.
fn frag_with(line: &str) -> Vec<u8> {
    format!("#version 330 core\n{line}\nout vec4 o;\n{MAIN}").into_bytes()
}

fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo runs");
    assert!(status.success(), "mkfifo {}", path.display());
}

fn symlink(target: impl AsRef<Path>, link: &Path) {
    std::os::unix::fs::symlink(target, link).expect("symlink");
}

fn check(dir: &Path, args: &[&str]) -> Run {
    let mut all = vec!["check"];
    all.extend(args);
    shadelab(dir, &all)
}

#[test]
fn absolute_includes_are_refused_at_the_include_line() {
    for target in ["/dev/zero", "/dev/urandom", "/etc/shadow", "/etc/passwd"] {
        let dir = folder(&[("a.frag", &frag_with(&format!("#include \"{target}\"")))]);
        let run = check(dir.path(), &["a.frag"]);
        assert_eq!(run.code, 1, "{target}: {}", run.all());
        let line = run
            .stdout
            .lines()
            .find(|l| l.contains("outside the include roots"))
            .unwrap_or_else(|| panic!("{target}: {}", run.all()));
        assert!(line.contains("a.frag:2:1"), "{line}");
        assert!(
            line.contains(target) && line.contains("--include-root"),
            "{line}"
        );
        // Nothing of the file is shown.
        assert!(!run.all().contains("root:"), "{}", run.all());
    }
}

#[test]
fn devices_are_refused_even_where_the_folder_is_allowed() {
    let dir = folder(&[("a.frag", &frag_with("#include \"/dev/zero\""))]);
    let run = check(dir.path(), &["--include-root", "/dev", "a.frag"]);
    expect(&run, 2, &["not a regular file (a character device)"]);
    // A link inside the folder to a device is no way round it.
    for device in ["/dev/zero", "/dev/urandom"] {
        let dir = folder(&[("a.frag", &frag_with("#include \"dev.glsl\""))]);
        symlink(device, &dir.path().join("dev.glsl"));
        let run = check(dir.path(), &["a.frag"]);
        expect(&run, 2, &["a.frag:2:1", "a character device"]);
    }
}

#[test]
fn fifos_are_refused_instead_of_blocking() {
    // Included.
    let dir = folder(&[("a.frag", &frag_with("#include \"pipe.glsl\""))]);
    mkfifo(&dir.path().join("pipe.glsl"));
    let run = check(dir.path(), &["a.frag"]);
    expect(&run, 2, &["a.frag:2:1", "not a regular file (a FIFO)"]);

    // Named like a shader in a checked folder: skipped with a warning, and
    // the other files are still judged.
    let dir = folder(&[("good.frag", &frag_with(""))]);
    mkfifo(&dir.path().join("x.frag"));
    let run = check(dir.path(), &["."]);
    expect(&run, 0, &["x.frag: skipped: a FIFO", "good.frag: ok"]);

    // Given by name.
    let run = check(dir.path(), &["x.frag"]);
    expect(&run, 2, &["x.frag: not a regular file (a FIFO)"]);
}

#[test]
fn an_include_bomb_ends_at_the_size_limit() {
    // l0 includes l1 twice, l1 includes l2 twice, … 25 levels: 2^25 copies.
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    files.push(("a.frag".into(), frag_with("#include \"l0.glsl\"")));
    for k in 0..25 {
        let next = format!("#include \"l{}.glsl\"\n", k + 1);
        files.push((format!("l{k}.glsl"), next.repeat(2).into_bytes()));
    }
    files.push(("l25.glsl".into(), b"float leaf;\n".to_vec()));
    let refs: Vec<(&str, &[u8])> = files
        .iter()
        .map(|(n, b)| (n.as_str(), b.as_slice()))
        .collect();
    let dir = folder(&refs);
    // The watchdog fails a run that does not end; how long it takes is
    // the benchmarks' business.
    let run = check(dir.path(), &["a.frag"]);
    expect(&run, 1, &["the expanded source passed 4 MiB"]);
}

#[test]
fn a_file_over_the_size_limit_is_refused() {
    let big = format!("// {}\n", "x".repeat(1 << 20));
    let dir = folder(&[
        ("a.frag", &frag_with("#include \"big.glsl\"")),
        ("big.glsl", big.as_bytes()),
        ("b.frag", big.as_bytes()),
    ]);
    let run = check(dir.path(), &["a.frag"]);
    expect(&run, 1, &["a.frag:2:1", "larger than 1 MiB"]);
    let run = check(dir.path(), &["b.frag"]);
    expect(&run, 1, &["larger than 1 MiB"]);
}

#[test]
fn dot_dot_climbs_from_the_including_file_not_from_the_current_folder() {
    // A/absinc.glsl is the right one; A/inc/sub/absinc.glsl is a decoy in the
    // current folder that would break the shader.
    let dir = folder(&[
        (
            "A/inc/dotdot.frag",
            &frag_with("#include \"../absinc.glsl\"\nvec4 f() { return absinc; }"),
        ),
        ("A/absinc.glsl", b"const vec4 absinc = vec4(1.0);\n"),
        ("A/inc/sub/absinc.glsl", b"this is not GLSL\n"),
    ]);
    let sub = dir.path().join("A/inc/sub");
    let run = check(&sub, &["--include-root", "../..", "../dotdot.frag"]);
    expect(&run, 0, &["../dotdot.frag: ok"]);
    // Without the root, A/absinc.glsl is outside the checked file's folder.
    let run = check(&sub, &["../dotdot.frag"]);
    let a = dir.path().join("A").canonicalize().unwrap();
    let leads = format!("is {}, outside", a.join("absinc.glsl").display());
    expect(&run, 1, &[&leads]);
}

#[test]
fn climbing_out_of_the_root_is_refused_not_folded_away() {
    let dir = folder(&[(
        "a.frag",
        &frag_with("#include \"../../../../../../etc/passwd\""),
    )]);
    let run = check(dir.path(), &["a.frag"]);
    expect(&run, 1, &["is /etc/passwd, outside the include roots"]);
    assert!(!run.all().contains("root:"), "{}", run.all());
}

#[test]
fn a_folder_given_to_check_is_a_root_for_the_files_under_it() {
    let dir = folder(&[
        (
            "shaders/sub/a.frag",
            &frag_with("#include \"../common.glsl\"\nvec4 f() { return common_; }"),
        ),
        ("shaders/common.glsl", b"const vec4 common_ = vec4(1.0);\n"),
    ]);
    let run = check(dir.path(), &["shaders"]);
    expect(&run, 0, &[]);
    // The file alone has only its own folder.
    let run = check(dir.path(), &["shaders/sub/a.frag"]);
    expect(&run, 1, &[]);
    let run = check(
        dir.path(),
        &["--include-root", "shaders", "shaders/sub/a.frag"],
    );
    expect(&run, 0, &[]);
}

#[test]
fn includes_in_comments_and_skipped_branches_are_not_read() {
    let text = "#version 330 core
/* a comment that spans lines
#include \"missing_in_comment.glsl\"
*/
#if 0
#include \"missing_if0.glsl\"
#endif
#define HAVE_A
#ifndef HAVE_A
#include \"missing_ifndef.glsl\"
#elif defined(HAVE_A)
#include \"a.glsl\"
#else
#include \"missing_else.glsl\"
#endif
#ifdef NOT_DEFINED
#include \"missing_ifdef.glsl\"
#endif
out vec4 o;
void main() { o = vec4(a); }
";
    let dir = folder(&[
        ("s.frag", text.as_bytes()),
        ("a.glsl", b"const float a = 1.0;\n"),
    ]);
    let run = check(dir.path(), &["s.frag"]);
    expect(&run, 0, &[]);

    // What cannot be decided before the version is known is still read.
    let dir = folder(&[(
        "s.frag",
        &frag_with("#if __VERSION__ >= 330\n#include \"missing.glsl\"\n#endif"),
    )]);
    let run = check(dir.path(), &["s.frag"]);
    expect(&run, 1, &["s.frag:3:1", "missing.glsl"]);
}

#[test]
fn a_skipped_include_keeps_later_lines_in_place() {
    let text = "#version 330 core\n#if 0\n#include \"gone.glsl\"\n#endif\nout vec4 o;\nvoid main() { o = vec4(undefined_name); }\n";
    let dir = folder(&[("s.frag", text.as_bytes())]);
    let run = check(dir.path(), &["--format", "gcc", "s.frag"]);
    expect(&run, 1, &["s.frag:6:"]);
    assert!(!run.stdout.contains("gone.glsl"), "{}", run.all());
}

#[test]
fn a_bom_is_accepted() {
    let mut text = b"\xEF\xBB\xBF".to_vec();
    text.extend(frag_with("#include \"inc.glsl\""));
    let mut inc = b"\xEF\xBB\xBF".to_vec();
    inc.extend(b"const float k = 1.0;\n");
    let dir = folder(&[("bom.frag", &text), ("inc.glsl", &inc)]);
    let run = check(dir.path(), &["bom.frag"]);
    expect(&run, 0, &[]);
    // Columns count from after the BOM, as the editor shows them.
    let text = b"\xEF\xBB\xBFmissing version;\n";
    let dir = folder(&[("bom.frag", text)]);
    let run = check(dir.path(), &["--format", "gcc", "bom.frag"]);
    expect(&run, 1, &["bom.frag:1:1:"]);
}

/// Drivers ignore comments, so a Latin-1 `// café` is a valid shader: it is
/// read (the byte as U+FFFD) with a warning at the byte. Outside a comment
/// such a byte is an error at its line and column.
#[test]
fn bytes_that_are_not_utf8_are_named_by_line_and_column() {
    let text = b"#version 330 core\nout vec4 o;\n// caf\xE9\nvoid main() { o = vec4(1.0); }\n";
    let code = b"#version 330 core\nout vec4 o;\n// caf\xE9\nvoid main() { o = vec4(1.0) \xE9; }\n";
    let dir = folder(&[
        ("latin1.frag", text),
        ("code.frag", code),
        ("a.frag", &frag_with("#include \"latin1.glsl\"")),
        ("latin1.glsl", b"float x;\nfloat \xFFy;\n"),
    ]);
    let run = check(dir.path(), &["--format", "gcc", "latin1.frag"]);
    expect(
        &run,
        0,
        &["latin1.frag:3:7: warning: a byte that is not UTF-8 in a comment, read as U+FFFD"],
    );
    let run = check(dir.path(), &["--format", "gcc", "code.frag"]);
    expect(
        &run,
        1,
        &["code.frag:4:29: error: cannot read code.frag: not UTF-8 (byte 0xe9)"],
    );
    let run = check(dir.path(), &["--format", "gcc", "a.frag"]);
    expect(
        &run,
        1,
        &[
            "latin1.glsl:2:7: error: not UTF-8 (byte 0xff)",
            "included by a.frag:2:1",
        ],
    );
}

#[test]
fn cr_line_ends_are_lines() {
    let ok = String::from_utf8(frag_with(""))
        .unwrap()
        .replace('\n', "\r");
    let broken = "#version 330 core\rout vec4 o;\rvoid main() { o = vec4(nope); }\r";
    let dir = folder(&[("cr.frag", ok.as_bytes()), ("bad.frag", broken.as_bytes())]);
    let run = check(dir.path(), &["cr.frag"]);
    expect(&run, 0, &[]);
    let run = check(dir.path(), &["--format", "gcc", "bad.frag"]);
    expect(&run, 1, &["bad.frag:3:"]);
    assert!(!run.stdout.contains("entry point"), "{}", run.all());
}

#[test]
fn glsl_es_is_named() {
    let text =
        "#version 300 es\nprecision mediump float;\nout vec4 o;\nvoid main() { o = vec4(1.0); }\n";
    let dir = folder(&[("es.frag", text.as_bytes())]);
    let run = check(dir.path(), &["--format", "gcc", "es.frag"]);
    expect(&run, 1, &[]);
    let first = run.stdout.lines().next().unwrap_or_default();
    assert!(first.contains("es.frag:1:1"), "{}", run.all());
    assert!(first.contains("GLSL ES"), "{}", run.all());
    assert!(!run.stdout.contains("no such"), "{}", run.all());
}

#[test]
fn a_symlink_loop_is_called_one() {
    let dir = folder(&[("a.frag", &frag_with("#include \"loop.glsl\""))]);
    symlink("loop.glsl", &dir.path().join("loop.glsl"));
    symlink("loop2.frag", &dir.path().join("loop1.frag"));
    symlink("loop1.frag", &dir.path().join("loop2.frag"));
    let run = check(dir.path(), &["a.frag"]);
    expect(&run, 2, &["a.frag:2:1", "symlink loop"]);
    let run = check(dir.path(), &["loop1.frag"]);
    expect(&run, 2, &["loop1.frag: a symlink loop"]);
}

#[test]
fn an_unreadable_file_is_an_io_error() {
    use std::os::unix::fs::PermissionsExt;
    let dir = folder(&[("locked.frag", &frag_with("")), ("ok.frag", &frag_with(""))]);
    let locked = dir.path().join("locked.frag");
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o000)).unwrap();
    if std::fs::read(&locked).is_ok() {
        // Root reads anything; there is no unreadable file to try.
        eprintln!("skipped: running with permission to read a mode-000 file");
        return;
    }
    let run = check(dir.path(), &["."]);
    expect(&run, 2, &["cannot read", "ok.frag: ok"]);
}

#[cfg(feature = "workbench")]
/// A preset in a temporary folder whose fragment shader includes `include`.
fn preset_with_include(include: &str) -> tempfile::TempDir {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let vert = std::fs::read(root.join("shaders/common.vert")).unwrap();
    let flat = std::fs::read_to_string(root.join("shaders/flat.frag")).unwrap();
    let frag = flat.replacen(
        "#include \"include/color.glsl\"",
        &format!("#include \"{include}\""),
        1,
    );
    assert_ne!(frag, flat, "flat.frag includes include/color.glsl");
    let color = std::fs::read(root.join("shaders/include/color.glsl")).unwrap();
    let preset = std::fs::read_to_string(root.join("presets/flat.toml"))
        .unwrap()
        .replace("../shaders/", "shaders/");
    folder(&[
        ("p/preset.toml", preset.as_bytes()),
        ("p/shaders/common.vert", &vert),
        ("p/shaders/flat.frag", frag.as_bytes()),
        ("lib/color.glsl", &color),
    ])
}

#[test]
#[cfg(feature = "workbench")]
fn render_takes_include_root() {
    let dir = preset_with_include("../../lib/color.glsl");
    let out: std::path::PathBuf = dir.path().join("out.png");
    let args = ["render", "p/preset.toml", "--size", "32x32", "-o"];
    let mut plain = args.to_vec();
    plain.push(out.to_str().unwrap());
    let run = shadelab(dir.path(), &plain);
    expect(&run, 1, &["outside the include roots"]);
    assert!(!out.exists());
    let mut allowed = plain.clone();
    allowed.extend(["--include-root", "lib"]);
    let run = shadelab(dir.path(), &allowed);
    if run.stderr.contains("headless") || run.stderr.contains("EGL") {
        eprintln!("skipped the render half: no headless GL ({})", run.stderr);
        return;
    }
    expect(&run, 0, &[]);
    assert!(out.exists());
}

//! `shadelab check` with glslangValidator's options (issue 13): `-D`, `-U`,
//! `-I`, `--glsl-version`/`--profile`, `--preamble`, `--werror`, `--quiet`.
//! Every diagnostic must still land on the line the user wrote.

use std::path::{Path, PathBuf};

#[path = "support/check_cli.rs"]
mod check_cli;
use check_cli::check;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, text).unwrap();
    path
}

/// `(file, line, severity)` of each gcc-format line.
fn places(gcc: &str) -> Vec<(String, u32, String)> {
    gcc.lines()
        .filter_map(|l| {
            let mut parts = l.splitn(5, ':');
            let file = parts.next()?.to_string();
            let line = parts.next()?.parse().ok()?;
            let _column = parts.next()?;
            let severity = parts.next()?.trim().to_string();
            Some((file, line, severity))
        })
        .collect()
}

fn errors(gcc: &str) -> Vec<(String, u32)> {
    places(gcc)
        .into_iter()
        .filter(|(_, _, s)| s == "error")
        .map(|(f, l, _)| (f, l))
        .collect()
}

const VERSIONLESS: &str = "out vec4 color;\nvoid main() {\n    color = vec4(1.0);\n}\n";

#[test]
fn glsl_version_stands_in_for_a_missing_version() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "a.frag", VERSIONLESS);
    let bare = check(dir.path(), &["--format", "gcc", "a.frag"]);
    assert_eq!(bare.code, 1, "{}", bare.stdout);
    assert!(bare.stdout.contains("missing #version"), "{}", bare.stdout);
    assert!(
        bare.stdout.contains("give it with --glsl-version"),
        "{}",
        bare.stdout
    );
    assert!(!bare.stdout.contains("<command line>"), "{}", bare.stdout);

    let given = check(dir.path(), &["--glsl-version", "330", "a.frag"]);
    assert_eq!(given.code, 0, "{}{}", given.stdout, given.stderr);
    assert!(given.stdout.contains("a.frag: ok"), "{}", given.stdout);

    // A profile needs GLSL 1.50 or later; a refusal is one line, status 2.
    let bad = check(
        dir.path(),
        &["--glsl-version", "140", "--profile", "core", "a.frag"],
    );
    assert_eq!(bad.code, 2);
    assert_eq!(bad.stderr.lines().count(), 1, "{}", bad.stderr);
    assert!(bad.stderr.contains("no profiles"), "{}", bad.stderr);
}

#[test]
fn a_files_own_version_wins_with_a_note() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "a.frag",
        &format!("#version 330 core\n{VERSIONLESS}"),
    );
    let run = check(
        dir.path(),
        &["--glsl-version", "150", "--format", "gcc", "a.frag"],
    );
    assert_eq!(run.code, 0, "{}", run.stdout);
    assert_eq!(
        places(&run.stdout),
        [("a.frag".to_string(), 1, "note".to_string())]
    );
    assert!(run.stdout.contains("#version 150"), "{}", run.stdout);
}

#[test]
fn defines_apply_before_the_source_and_errors_keep_their_lines() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "blur.frag",
        "out vec4 color;\n\
         const int taps = TAPS;\n\
         void main() {\n\
         #ifdef BROKEN\n\
             color = vec4(undeclared);\n\
         #endif\n\
             color = vec4(float(taps));\n\
         }\n",
    );
    let base = ["--glsl-version", "330", "--format", "gcc"];
    let without = check(dir.path(), &[&base[..], &["blur.frag"]].concat());
    assert_eq!(without.code, 1);
    assert_eq!(errors(&without.stdout)[0], ("blur.frag".to_string(), 2));

    let with = check(
        dir.path(),
        &[&base[..], &["-DTAPS=4", "blur.frag"]].concat(),
    );
    assert_eq!(with.code, 0, "{}", with.stdout);

    let broken = check(
        dir.path(),
        &[&base[..], &["-D", "TAPS=4", "-D", "BROKEN", "blur.frag"]].concat(),
    );
    assert_eq!(broken.code, 1);
    let lines = errors(&broken.stdout);
    assert!(!lines.is_empty());
    assert!(
        lines.iter().all(|e| *e == ("blur.frag".to_string(), 5)),
        "{}",
        broken.stdout
    );

    // -D then -U: undefined again, in command-line order.
    let undone = check(
        dir.path(),
        &[
            &base[..],
            &["-DTAPS=4", "-DBROKEN", "-UBROKEN", "blur.frag"],
        ]
        .concat(),
    );
    assert_eq!(undone.code, 0, "{}", undone.stdout);
    let redone = check(
        dir.path(),
        &[
            &base[..],
            &["-DTAPS=4", "-UBROKEN", "-DBROKEN", "blur.frag"],
        ]
        .concat(),
    );
    assert_eq!(redone.code, 1, "{}", redone.stdout);

    let bad = check(dir.path(), &["-D", "9LIVES", "blur.frag"]);
    assert_eq!(bad.code, 2);
    assert!(bad.stderr.contains("not a macro name"), "{}", bad.stderr);
}

#[test]
fn include_dirs_are_searched_after_the_files_own_folder() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "shaders/a.frag",
        "#version 330 core\n#include \"light.glsl\"\nout vec4 color;\nvoid main() { color = vec4(light()); }\n",
    );
    write(
        dir.path(),
        "engine/include/light.glsl",
        "float light() {\n    return missing_name;\n}\n",
    );
    let bare = check(dir.path(), &["--format", "gcc", "shaders/a.frag"]);
    assert_eq!(bare.code, 1);
    assert!(bare.stdout.contains("light.glsl"), "{}", bare.stdout);

    let run = check(
        dir.path(),
        &["-I", "engine/include", "--format", "gcc", "shaders/a.frag"],
    );
    assert_eq!(run.code, 1, "{}", run.stdout);
    let lines = errors(&run.stdout);
    assert_eq!(
        lines[0],
        ("engine/include/light.glsl".to_string(), 2),
        "{}",
        run.stdout
    );
}

#[test]
fn preamble_lines_are_the_preambles_and_user_lines_the_users() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "engine/pre.glsl",
        "#version 330 core\nuniform float time;\n",
    );
    write(
        dir.path(),
        "a.frag",
        "out vec4 color;\nvoid main() {\n    color = vec4(time);\n}\n",
    );
    write(
        dir.path(),
        "b.frag",
        "out vec4 color;\nvoid main() {\n    color = vec4(time + nope);\n}\n",
    );
    let run = check(
        dir.path(),
        &["--preamble", "engine/pre.glsl", "--format", "gcc", "a.frag"],
    );
    assert_eq!(run.code, 0, "{}", run.stdout);
    let run = check(
        dir.path(),
        &["--preamble", "engine/pre.glsl", "--format", "gcc", "b.frag"],
    );
    assert_eq!(run.code, 1);
    assert_eq!(errors(&run.stdout)[0], ("b.frag".to_string(), 3));

    write(
        dir.path(),
        "engine/bad.glsl",
        "#version 330 core\nuniform float time\nuniform float other;\n",
    );
    let run = check(
        dir.path(),
        &["--preamble", "engine/bad.glsl", "--format", "gcc", "a.frag"],
    );
    assert_eq!(run.code, 1);
    let first = run.stdout.lines().next().unwrap_or_default();
    assert!(first.starts_with("engine/bad.glsl:"), "{}", run.stdout);
    assert!(first.contains("in the preamble"), "{}", run.stdout);

    let missing = check(dir.path(), &["--preamble", "engine/none.glsl", "a.frag"]);
    assert_eq!(missing.code, 2, "{}", missing.stdout);
}

#[test]
fn werror_fails_on_warnings_and_quiet_prints_only_errors() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "old.vert",
        "#version 330 core\nattribute vec4 v;\nvoid main() {\n    gl_Position = v;\n}\n",
    );
    write(
        dir.path(),
        "fine.frag",
        &format!("#version 330 core\n{VERSIONLESS}"),
    );
    let plain = check(dir.path(), &["--format", "gcc", "old.vert"]);
    assert_eq!(plain.code, 0, "{}", plain.stdout);
    assert_eq!(places(&plain.stdout)[0].2, "warning", "{}", plain.stdout);

    let strict = check(dir.path(), &["--werror", "--format", "gcc", "old.vert"]);
    assert_eq!(strict.code, 1, "{}", strict.stdout);
    assert_eq!(places(&strict.stdout)[0].2, "error", "{}", strict.stdout);

    let quiet = check(dir.path(), &["--quiet", "old.vert", "fine.frag"]);
    assert_eq!(quiet.code, 0);
    assert_eq!(quiet.stdout, "", "{}", quiet.stdout);
    let loud = check(dir.path(), &["old.vert", "fine.frag"]);
    assert!(loud.stdout.contains("fine.frag: ok"), "{}", loud.stdout);
}

//! The "engine" fixture (tests/fixtures/engine): version-less shaders that
//! an engine completes at run time with a `#version`, defines and a
//! preamble, includes from an include dir, and stages by extension, by a
//! `[stages]` glob and by a `// shadelab: stage=` comment — all told to
//! `shadelab check` by the fixture's shadelab.toml alone (issue 13).
//!
//! Each line a diagnostic must land on carries `// expect: error` or
//! `// expect: warning`; the test checks that every diagnostic is on such a
//! line of the right file and that every such line gets one.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

const FIXTURE: &str = "tests/fixtures/engine";

#[path = "support/check_cli.rs"]
mod check_cli;
use check_cli::check as shadelab;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `(file, line, severity)` of each error and warning of a gcc-format run.
fn findings(gcc: &str) -> BTreeSet<(String, u32, String)> {
    gcc.lines()
        .filter_map(|l| {
            let mut parts = l.splitn(5, ':');
            let file = parts.next()?.to_string();
            let line = parts.next()?.parse().ok()?;
            let _column = parts.next()?;
            let severity = parts.next()?.trim().to_string();
            (severity != "note").then_some((file, line, severity))
        })
        .collect()
}

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files_under(&path, out);
        } else {
            out.push(path);
        }
    }
}

/// The `// expect:` lines of the fixture, as paths from the repository root.
fn expected() -> BTreeSet<(String, u32, String)> {
    let mut files = Vec::new();
    files_under(&root().join(FIXTURE), &mut files);
    let mut out = BTreeSet::new();
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let shown = file
            .strip_prefix(root())
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        for (i, line) in text.lines().enumerate() {
            if let Some((_, severity)) = line.split_once("// expect: ") {
                out.insert((shown.clone(), i as u32 + 1, severity.trim().to_string()));
            }
        }
    }
    out
}

#[test]
fn every_diagnostic_lands_on_its_file_and_line() {
    let want = expected();
    assert_eq!(want.len(), 4, "the fixture's markers: {want:?}");
    let run = shadelab(root(), &["--format", "gcc", FIXTURE]);
    assert_eq!(run.code, 1, "{}{}", run.stdout, run.stderr);
    assert_eq!(run.stderr, "");
    assert_eq!(findings(&run.stdout), want, "{}", run.stdout);
    // The ignore globs keep the engine's own files and wip/ out.
    assert!(!run.stdout.contains("wip/"), "{}", run.stdout);
}

#[test]
fn every_file_is_checked_with_its_stage_and_only_those() {
    let run = shadelab(root(), &[FIXTURE]);
    let verdicts: Vec<&str> = run
        .stdout
        .lines()
        .filter(|l| l.starts_with(FIXTURE) && (l.ends_with(": ok") || l.ends_with(": error")))
        .collect();
    let f = |rest: &str| format!("{FIXTURE}/shaders/{rest}");
    assert_eq!(
        verdicts,
        [
            f("legacy.vert: ok"),
            f("mesh.frag: ok"),
            f("mesh.vert: ok"),
            f("post/bloom.glsl: error"),
            f("sky.glsl: error"),
            f("water.fs: error"),
        ],
        "{}",
        run.stdout
    );
    // The include error says which shader pulled it in.
    assert!(
        run.stdout
            .contains(&format!("included from {FIXTURE}/shaders/water.fs:1")),
        "{}",
        run.stdout
    );
}

#[test]
fn the_config_is_found_from_a_folder_below_it() {
    let shaders = root().join(FIXTURE).join("shaders");
    let run = shadelab(
        &shaders,
        &["--format", "gcc", "post/bloom.glsl", "mesh.frag"],
    );
    assert_eq!(run.code, 1, "{}{}", run.stdout, run.stderr);
    let found = findings(&run.stdout);
    assert_eq!(
        found,
        BTreeSet::from([("post/bloom.glsl".to_string(), 8, "error".to_string())]),
        "{}",
        run.stdout
    );
    // A file an ignore glob names is skipped even when named.
    let run = shadelab(&shaders, &["wip/unfinished.frag"]);
    assert_eq!(run.code, 0, "{}{}", run.stdout, run.stderr);
}

#[test]
fn the_command_line_wins_over_the_config() {
    // -D replaces the config's MAX_LIGHTS; the bad value is the definition's fault.
    let run = shadelab(
        root(),
        &[
            "--format",
            "gcc",
            "-D",
            "MAX_LIGHTS=2.5",
            &format!("{FIXTURE}/shaders/mesh.frag"),
        ],
    );
    assert_eq!(run.code, 1, "{}", run.stdout);
    assert!(
        run.stdout.starts_with("<command line>:") && run.stdout.contains("-D/-U definitions"),
        "{}",
        run.stdout
    );
    // Without the config the engine's shaders have no #version.
    let run = shadelab(
        root(),
        &[
            "--format",
            "gcc",
            "--no-config",
            &format!("{FIXTURE}/shaders/mesh.vert"),
        ],
    );
    assert_eq!(run.code, 1);
    assert!(run.stdout.contains("missing #version"), "{}", run.stdout);
}

#[test]
fn a_broken_config_is_one_line_with_its_key_and_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("shadelab.toml"),
        "version = 330\n\n[stages]\n\"*.glsl\" = \"pixel\"\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("a.frag"),
        "#version 330 core\nvoid main() {}\n",
    )
    .unwrap();
    let run = shadelab(dir.path(), &["a.frag"]);
    assert_eq!(run.code, 2, "{}{}", run.stdout, run.stderr);
    assert_eq!(run.stdout, "");
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
    assert!(
        run.stderr.contains("shadelab.toml:4:") && run.stderr.contains("stages.\"*.glsl\""),
        "{}",
        run.stderr
    );

    std::fs::write(
        dir.path().join("shadelab.toml"),
        "version = 330\nversion = 150\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("b.glsl"), "void main() {}\n").unwrap();
    let run = shadelab(dir.path(), &["b.glsl"]);
    assert_eq!(run.code, 2, "{}{}", run.stdout, run.stderr);
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
    assert!(run.stderr.contains("shadelab.toml:2:"), "{}", run.stderr);
}

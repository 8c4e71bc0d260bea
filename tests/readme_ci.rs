//! README's "Validate shaders in CI" works as written (issue 13): the
//! `shadelab check` commands its job shows check the engine fixture, the
//! `#[test]` it shows finds the fixture's errors, and the pre-commit hook
//! it names exists.

use std::path::Path;

const FIXTURE: &str = "tests/fixtures/engine";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn readme_section() -> String {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let start = readme
        .find("## Validate shaders in CI")
        .expect("README has the CI section");
    let rest = &readme[start + 3..];
    let end = rest.find("\n## ").map_or(rest.len(), |i| i);
    rest[..end].to_string()
}

#[cfg(feature = "cli")]
/// The `shadelab check …` commands of the section's workflow, with
/// `$SHADERS` as the fixture, as argument lists (without a redirection).
fn commands(section: &str) -> Vec<Vec<String>> {
    section
        .lines()
        .filter_map(|l| l.trim().strip_prefix("run: shadelab check "))
        .map(|args| {
            let args = args.split(" > ").next().unwrap();
            args.split_whitespace()
                .map(|a| a.replace("\"$SHADERS\"", FIXTURE))
                .collect()
        })
        .collect()
}

#[test]
#[cfg(feature = "cli")]
fn the_workflows_commands_check_the_fixture() {
    let section = readme_section();
    assert!(
        section.contains(&format!("SHADERS: {FIXTURE}")),
        "{section}"
    );
    let commands = commands(&section);
    assert_eq!(commands.len(), 2, "{commands:?}");
    for args in commands {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .arg("check")
            .args(&args)
            .current_dir(root())
            .env("MESA_SHADER_CACHE_DISABLE", "true")
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        // The fixture has errors on purpose: status 1, never 2.
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stdout}");
        assert!(out.stderr.is_empty(), "{args:?}");
        match args
            .iter()
            .position(|a| a == "--format")
            .map(|i| &args[i + 1])
        {
            Some(f) if f == "github" => {
                assert_eq!(stdout.lines().count(), 4, "{stdout}");
                assert!(stdout.lines().all(|l| l.starts_with("::")), "{stdout}");
            }
            Some(f) if f == "sarif" => {
                let log: serde_json::Value = serde_json::from_str(&stdout).unwrap();
                assert_eq!(log["version"], "2.1.0");
                assert_eq!(log["runs"][0]["results"].as_array().unwrap().len(), 4);
            }
            other => panic!("unexpected format {other:?}"),
        }
    }
}

/// The README's `#[test]`, on the fixture instead of `shaders`: its report.
fn readme_test_body(folder: &str) -> shadelab::Report {
    shadelab::Checker::new(shadelab::Options::new())
        .check([folder])
        .expect("shader files and their shadelab.toml")
}

#[test]
fn the_readme_test_finds_the_fixtures_errors() {
    let section = readme_section();
    for line in [
        "shadelab = { git = \"https://github.com/OWNER/shadelab\", default-features = false }",
        "    let report = shadelab::Checker::new(shadelab::Options::new())",
        "        .check([\"shaders\"])",
        "        .expect(\"shader files and their shadelab.toml\");",
        "    assert!(report.is_ok(), \"{report}\");",
    ] {
        assert!(section.contains(line), "README lost `{line}`");
    }
    let report = readme_test_body(&root().join(FIXTURE).display().to_string());
    assert!(!report.is_ok());
    let errors = report.to_string();
    assert_eq!(
        errors.lines().filter(|l| l.contains(": error: ")).count(),
        3,
        "{errors}"
    );
    assert!(errors.contains("waves.glsl:3:22: error:"), "{errors}");
    // The same errors as `shadelab check --format gcc` lists.
    assert_eq!(report.errors().count(), 3, "{errors}");
}

/// The README's `#[test]` as written passes on this crate's own shaders.
#[test]
fn the_readme_test_passes_on_the_shipped_shaders() {
    let report = readme_test_body(&root().join("shaders").display().to_string());
    assert!(report.is_ok(), "{report}");
}

#[test]
fn the_pre_commit_hook_checks_shader_files() {
    let hooks = std::fs::read_to_string(root().join(".pre-commit-hooks.yaml")).unwrap();
    assert!(hooks.contains("- id: shadelab-check"), "{hooks}");
    assert!(hooks.contains("entry: shadelab check"), "{hooks}");
    assert!(
        hooks.contains("files: \\.(vert|frag|geom|glsl)$"),
        "{hooks}"
    );
    assert!(readme_section().contains("id: shadelab-check"));
}

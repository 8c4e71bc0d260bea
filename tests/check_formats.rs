//! The CI formats of `shadelab check` (issue 13): `github` (Actions
//! workflow commands), `sarif` (SARIF 2.1.0 for code scanning) and `junit`
//! (JUnit XML, one test case per file), on the engine fixture
//! (tests/fixtures/engine) and on files made to stress each format.

use std::path::Path;

const FIXTURE: &str = "tests/fixtures/engine";

#[path = "support/check_cli.rs"]
mod check_cli;
use check_cli::check as shadelab;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

#[test]
fn github_annotations_name_file_line_and_column() {
    let run = shadelab(root(), &["--format", "github", FIXTURE]);
    assert_eq!(run.code, 1, "{}{}", run.stdout, run.stderr);
    let f = |rest: &str| format!("{FIXTURE}/{rest}");
    assert_eq!(
        run.stdout.lines().collect::<Vec<_>>(),
        [
            format!(
                "::warning file={},line=2,col=1,endColumn=10,title=shadelab lint::`attribute` is deprecated; use `in`/`out`",
                f("shaders/legacy.vert")
            ),
            format!(
                "::error file={},line=8,col=13,endColumn=14,title=shadelab check::cannot assign a value of type 'vec3' to 'color' of type 'vec4'",
                f("shaders/post/bloom.glsl")
            ),
            format!(
                "::error file={},line=8,col=37,endColumn=44,title=shadelab check::unknown identifier 'horizon'",
                f("shaders/sky.glsl")
            ),
            // A note goes on a line of its own, escaped: one command per diagnostic.
            format!(
                "::error file={},line=3,col=22,endColumn=32,title=shadelab check::unknown identifier 'wave_scale'%0Aincluded from {}:1",
                f("engine/include/waves.glsl"),
                f("shaders/water.fs")
            ),
        ]
    );
}

#[test]
fn github_properties_and_messages_are_escaped() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "odd,name:50%.frag",
        "#version 330 core\nout vec4 c;\nvoid main() {\n    c = vec4(nope);\n}\n",
    );
    let run = shadelab(dir.path(), &["--format", "github", "."]);
    assert_eq!(run.code, 1, "{}{}", run.stdout, run.stderr);
    let line = run.stdout.lines().next().unwrap_or_default();
    assert!(
        line.starts_with("::error file=./odd%2Cname%3A50%25.frag,line=4,col=14,"),
        "{line}"
    );
    assert_eq!(run.stdout.lines().count(), 1, "{}", run.stdout);

    // A -D value's mistake is on the checked file, without a line (the
    // definitions are in no file the runner could open).
    write(
        dir.path(),
        "taps.frag",
        "out vec4 c;\nuniform float w[TAPS];\nvoid main() {\n    c = vec4(w[0]);\n}\n",
    );
    let run = shadelab(
        dir.path(),
        &[
            "--format",
            "github",
            "--glsl-version",
            "330",
            "-DTAPS=2.5",
            "taps.frag",
        ],
    );
    assert_eq!(run.code, 1, "{}{}", run.stdout, run.stderr);
    for line in run.stdout.lines() {
        assert!(line.starts_with("::error file=taps.frag,title="), "{line}");
    }
}

/// The `// expect:` line `n` (1-based) of a fixture file, and whether it is one.
fn fixture_line(uri: &str, n: u64) -> String {
    let text = std::fs::read_to_string(root().join(uri)).unwrap();
    text.lines().nth(n as usize - 1).unwrap().to_string()
}

#[test]
fn sarif_is_2_1_0_with_a_rule_per_kind_and_located_results() {
    let run = shadelab(root(), &["--format", "sarif", FIXTURE]);
    assert_eq!(run.code, 1, "{}", run.stderr);
    let log: serde_json::Value = serde_json::from_str(&run.stdout).expect("SARIF is JSON");
    assert_eq!(log["version"], "2.1.0");
    assert!(
        log["$schema"].as_str().unwrap().contains("sarif-2.1.0"),
        "{}",
        log["$schema"]
    );
    let runs = log["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 1);
    let run0 = &runs[0];
    assert_eq!(run0["tool"]["driver"]["name"], "shadelab");
    assert_eq!(run0["columnKind"], "unicodeCodePoints");
    let rules: Vec<&str> = run0["tool"]["driver"]["rules"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["id"].as_str().unwrap())
        .collect();
    // One rule per kind of diagnostic that occurred, each once.
    let mut sorted = rules.clone();
    sorted.sort();
    assert_eq!(sorted, ["check", "lint"]);
    for r in run0["tool"]["driver"]["rules"].as_array().unwrap() {
        assert!(r["shortDescription"]["text"].as_str().unwrap().len() > 10);
    }

    let results = run0["results"].as_array().unwrap();
    let mut places = Vec::new();
    for r in results {
        let rule = r["ruleId"].as_str().unwrap();
        let index = r["ruleIndex"].as_u64().unwrap() as usize;
        assert_eq!(rules[index], rule, "{r}");
        let physical = &r["locations"][0]["physicalLocation"];
        let uri = physical["artifactLocation"]["uri"].as_str().unwrap();
        let region = &physical["region"];
        let line = region["startLine"].as_u64().unwrap();
        let column = region["startColumn"].as_u64().unwrap();
        assert!(region["endColumn"].as_u64().unwrap() > column, "{r}");
        // The snippet is the user's own line, not the expanded text's.
        let text = fixture_line(uri, line);
        assert_eq!(region["snippet"]["text"], text.as_str(), "{r}");
        assert!(text.contains("// expect: "), "{uri}:{line}: {text}");
        places.push((
            uri.to_string(),
            line,
            column,
            r["level"].as_str().unwrap().to_string(),
        ));
    }
    let f = |rest: &str| format!("{FIXTURE}/{rest}");
    assert_eq!(
        places,
        [
            (f("shaders/legacy.vert"), 2, 1, "warning".into()),
            (f("shaders/post/bloom.glsl"), 8, 13, "error".into()),
            (f("shaders/sky.glsl"), 8, 37, "error".into()),
            (f("engine/include/waves.glsl"), 3, 22, "error".into()),
        ]
    );
}

#[test]
fn sarif_columns_count_characters_and_command_line_places_have_no_region() {
    let dir = tempfile::tempdir().unwrap();
    // "é" is two bytes: byte column 23 (gcc's) is character column 22.
    write(
        dir.path(),
        "accent.frag",
        "#version 330 core\nout vec4 c;\nvoid main() {\n    /* é */ c = vec4(nope);\n}\n",
    );
    let gcc = shadelab(dir.path(), &["--format", "gcc", "accent.frag"]);
    assert!(
        gcc.stdout.starts_with("accent.frag:4:23: error:"),
        "{}",
        gcc.stdout
    );
    let run = shadelab(dir.path(), &["--format", "sarif", "accent.frag"]);
    let log: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let region = &log["runs"][0]["results"][0]["locations"][0]["physicalLocation"]["region"];
    assert_eq!(region["startLine"], 4);
    assert_eq!(region["startColumn"], 22, "{region}");
    assert_eq!(region["endColumn"], 26, "{region}");

    write(
        dir.path(),
        "taps.frag",
        "out vec4 c;\nuniform float w[TAPS];\nvoid main() {\n    c = vec4(w[0]);\n}\n",
    );
    let run = shadelab(
        dir.path(),
        &[
            "--format",
            "sarif",
            "--glsl-version",
            "330",
            "-DTAPS=2.5",
            "taps.frag",
        ],
    );
    assert_eq!(run.code, 1);
    let log: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let results = log["runs"][0]["results"].as_array().unwrap();
    assert!(!results.is_empty());
    for r in results {
        let physical = &r["locations"][0]["physicalLocation"];
        assert_eq!(physical["artifactLocation"]["uri"], "taps.frag", "{r}");
        assert!(physical.get("region").is_none(), "{r}");
    }

    // No diagnostics: still a valid log, with no results.
    write(
        dir.path(),
        "fine.frag",
        "#version 330 core\nvoid main() {}\n",
    );
    let run = shadelab(dir.path(), &["--format", "sarif", "fine.frag"]);
    assert_eq!(run.code, 0);
    let log: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(log["runs"][0]["results"].as_array().map(Vec::len), Some(0));
}

/// The `<testcase …>…</testcase>` (or `<testcase …/>`) element naming `name`.
fn test_case<'a>(xml: &'a str, name: &str) -> &'a str {
    let start = xml
        .find(&format!("<testcase name=\"{name}\""))
        .unwrap_or_else(|| panic!("no test case {name} in {xml}"));
    let rest = &xml[start..];
    let open_end = rest.find('>').unwrap();
    if rest[..open_end].ends_with('/') {
        return &rest[..=open_end];
    }
    let end = rest.find("</testcase>").unwrap() + "</testcase>".len();
    &rest[..end]
}

#[test]
fn junit_has_one_test_case_per_file() {
    let run = shadelab(root(), &["--format", "junit", FIXTURE]);
    assert_eq!(run.code, 1, "{}", run.stderr);
    let xml = &run.stdout;
    assert!(xml.starts_with("<?xml"), "{xml}");
    assert!(
        xml.contains("<testsuite name=\"shadelab check\" tests=\"6\" skipped=\"0\" errors=\"0\" failures=\"3\""),
        "{xml}"
    );
    assert_eq!(xml.matches("<testcase ").count(), 6, "{xml}");
    let f = |rest: &str| format!("{FIXTURE}/shaders/{rest}");

    let sky = test_case(xml, &f("sky.glsl"));
    assert!(sky.contains("classname=\"shadelab.vert\""), "{sky}");
    assert!(
        sky.contains("<failure message=\"unknown identifier &apos;horizon&apos;\" type=\"check\">"),
        "{sky}"
    );
    assert!(
        sky.contains(&format!("{}:8:37: error:", f("sky.glsl"))),
        "{sky}"
    );
    // An include's error fails the file that includes it.
    let water = test_case(xml, &f("water.fs"));
    assert!(
        water.contains(&format!("{FIXTURE}/engine/include/waves.glsl:3:22: error:")),
        "{water}"
    );
    // A passing file with a warning keeps it as output, not as a failure.
    let legacy = test_case(xml, &f("legacy.vert"));
    assert!(!legacy.contains("<failure"), "{legacy}");
    assert!(legacy.contains("<system-out>"), "{legacy}");
    let mesh = test_case(xml, &f("mesh.frag"));
    assert!(
        !mesh.contains("<failure") && !mesh.contains("<system-out>"),
        "{mesh}"
    );
}

#[test]
fn junit_reports_an_unreadable_source_as_an_error() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "a.frag",
        "out vec4 c;\nvoid main() { c = vec4(1.0); }\n",
    );
    let run = shadelab(
        dir.path(),
        &["--format", "junit", "--preamble", "missing.glsl", "a.frag"],
    );
    assert_ne!(run.code, 0);
    let case = test_case(&run.stdout, "a.frag");
    assert!(case.contains("<error "), "{case}");
    assert!(run.stdout.contains("errors=\"1\""), "{}", run.stdout);
}

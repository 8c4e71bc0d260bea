//! `shadelab render`: a PNG of the right size, `--set` taking effect, and
//! one-line errors for a bad preset and a broken shader.

use std::path::Path;
use std::process::Command;

fn shadelab(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(args)
        .env("MESA_SHADER_CACHE_DISABLE", "true")
        .output()
        .expect("shadelab runs")
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn renders_a_preset_to_png_and_applies_set() {
    let dir = tempfile::tempdir().unwrap();
    let preset = root().join("presets/flat.toml");
    let plain = dir.path().join("plain.png");
    let red = dir.path().join("red.png");
    let out = shadelab(&[
        "render",
        preset.to_str().unwrap(),
        "-o",
        plain.to_str().unwrap(),
        "--size",
        "96x64",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = shadelab(&[
        "render",
        preset.to_str().unwrap(),
        "-o",
        red.to_str().unwrap(),
        "--size",
        "96x64",
        "--set",
        "albedo=1,0,0",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let plain = image::open(&plain).unwrap().to_rgb8();
    let red = image::open(&red).unwrap().to_rgb8();
    assert_eq!(plain.dimensions(), (96, 64));
    // The centre of the sphere: the override made it pure red.
    let c = red.get_pixel(48, 32);
    assert!(c[0] > 100 && c[1] == 0 && c[2] == 0, "{c:?}");
    assert_ne!(plain.get_pixel(48, 32), c);
}

#[test]
fn a_bad_preset_is_one_line_with_file_key_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    let vert = root().join("shaders/common.vert");
    std::fs::write(
        &bad,
        format!(
            "name = \"x\"\n[[pass]]\nkind = \"forward\"\nvertex = {:?}\nfragment = \"nope.frag\"\n",
            vert.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = shadelab(&[
        "render",
        bad.to_str().unwrap(),
        "-o",
        dir.path().join("x.png").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("bad.toml:5:") && err.contains("pass[0].fragment"),
        "{err}"
    );
}

/// Renders a one-pass preset of `common.vert` and a fragment shader named
/// `name` holding `text`, in a fresh folder: the run and its stderr.
fn render_fragment(name: &str, text: &str) -> (std::process::Output, String) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(name), text).unwrap();
    let preset = dir.path().join("p.toml");
    let vert = root().join("shaders/common.vert");
    std::fs::write(
        &preset,
        format!(
            "name = \"b\"\n[[pass]]\nkind = \"forward\"\nvertex = {:?}\nfragment = {name:?}\n[[object]]\nshape = \"cube\"\n",
            vert.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = shadelab(&[
        "render",
        preset.to_str().unwrap(),
        "-o",
        dir.path().join("x.png").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    (out, err)
}

#[test]
fn a_broken_shader_is_reported_at_its_line() {
    let (out, err) = render_fragment(
        "broken.frag",
        "#version 330 core\nout vec4 fragColor;\nvoid main() {\n    fragColor = vec4(undefinedThing);\n}\n",
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(err.contains("broken.frag:4:"), "{err}");
}

#[test]
fn a_link_error_is_placed_at_the_declaration_it_names() {
    // common.vert writes `vec3 worldPos`; this stage reads a vec4.
    let (out, err) = render_fragment(
        "mismatch.frag",
        "#version 330 core\nout vec4 fragColor;\n\nin vec4 worldPos;\nvoid main() {\n    fragColor = worldPos;\n}\n",
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(err.contains("mismatch.frag:4:9: error: link:"), "{err}");
    assert!(err.contains("worldPos"), "{err}");
}

/// `shadelab probe`'s JSON for one pixel.
fn probe_json(preset: &Path, pixel: &str, size: &str) -> serde_json::Value {
    let out = shadelab(&[
        "probe",
        preset.to_str().unwrap(),
        "--pixel",
        pixel,
        "--size",
        size,
        "--format",
        "json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn probe_reads_the_pixel_render_writes_and_says_what_each_line_computed() {
    let dir = tempfile::tempdir().unwrap();
    let preset = root().join("presets/pbr.toml");
    let png = dir.path().join("pbr.png");
    let out = shadelab(&[
        "render",
        preset.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--size",
        "96x64",
    ]);
    assert!(out.status.success());
    let image = image::open(&png).unwrap().to_rgba8();
    // A sphere of the grid, by the same pixel (0,0 the top left).
    let (x, y) = (30, 22);
    let report = probe_json(&preset, &format!("{x},{y}"), "96x64");
    assert_eq!(report["pixel"], serde_json::json!([x, y]));
    let gpu: Vec<u8> = serde_json::from_value(report["gpu_rgba8"].clone()).expect("covered");
    assert_eq!(gpu, image.get_pixel(x, y).0.to_vec(), "the PNG's pixel");
    let probe: Vec<u8> = serde_json::from_value(report["probe_rgba8"].clone()).unwrap();
    assert!(
        gpu.iter().zip(&probe).all(|(a, b)| a.abs_diff(*b) <= 1),
        "{gpu:?} {probe:?}"
    );
    assert!(
        report["object"]["name"]
            .as_str()
            .unwrap()
            .starts_with("grid[")
    );
    let lines = report["lines"].as_array().unwrap();
    let assigned = |name: &str| {
        lines.iter().any(|l| {
            l["file"].as_str().unwrap().ends_with("pbr.frag")
                && l["values"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|v| v["name"] == name)
        })
    };
    assert!(assigned("nDotL") && assigned("fragColor"), "{lines:#?}");
    assert_eq!(report["not_modelled"], serde_json::json!([]));

    // The background: no object, both colours null.
    let sky = probe_json(&root().join("presets/flat.toml"), "1,1", "96x64");
    assert_eq!(sky["object"], serde_json::Value::Null);
    assert_eq!(sky["gpu_rgba8"], serde_json::Value::Null);
    assert_eq!(sky["probe_rgba8"], serde_json::Value::Null);
}

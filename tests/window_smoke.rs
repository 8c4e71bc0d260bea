//! The window under a real X server (Xvfb in CI): open the PBR preset,
//! render 30 frames, write a screenshot, exit 0. `.ci/run` runs the tests
//! under `xvfb-run`; without a display this test says it was skipped.

use std::io::Write;
use std::path::Path;
use std::process::Command;

#[test]
fn the_window_renders_30_frames_and_writes_a_screenshot() {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED: window smoke test: no DISPLAY (.ci/run runs the tests under xvfb-run)"
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("smoke.png");
    let preset = Path::new(env!("CARGO_MANIFEST_DIR")).join("presets/pbr.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .arg(&preset)
        .args(["--exit-after-frames", "30", "--screenshot"])
        .arg(&shot)
        .env("MESA_SHADER_CACHE_DISABLE", "true")
        .output()
        .expect("shadelab runs");
    assert!(
        out.status.success(),
        "exit {:?}\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(&shot).expect("a screenshot").to_rgb8();
    assert!(
        img.width() >= 320 && img.height() >= 200,
        "{:?}",
        img.dimensions()
    );
    // Not blank: the sky, the spheres and the text make many colours, and
    // no single colour covers most of the frame.
    let mut counts = std::collections::HashMap::new();
    for p in img.pixels() {
        *counts.entry(p.0).or_insert(0usize) += 1;
    }
    let total = (img.width() * img.height()) as usize;
    let largest = counts.values().max().copied().unwrap_or(0);
    assert!(counts.len() > 500, "only {} colours", counts.len());
    assert!(
        largest < total / 2,
        "one colour covers {largest} of {total} pixels"
    );
}

#[test]
fn the_window_opens_on_a_broken_shader_and_draws_the_placeholder() {
    if std::env::var_os("DISPLAY").is_none() && std::env::var_os("WAYLAND_DISPLAY").is_none() {
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED: window test: no DISPLAY (.ci/run runs the tests under xvfb-run)"
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::copy(
        root.join("shaders/common.vert"),
        dir.path().join("common.vert"),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("broken.frag"),
        "#version 330 core\nout vec4 color;\nvoid main() {\n    color = vec4(1.0)\n}\n",
    )
    .unwrap();
    let preset = dir.path().join("broken.toml");
    std::fs::write(
        &preset,
        "name = \"broken\"\n[[pass]]\nkind = \"forward\"\nvertex = \"common.vert\"\nfragment = \"broken.frag\"\n[camera]\ndistance = 3\n[[object]]\nshape = \"sphere\"\nradius = 1\n",
    )
    .unwrap();
    let shot = dir.path().join("broken.png");
    let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .arg(&preset)
        .args(["--exit-after-frames", "3", "--screenshot"])
        .arg(&shot)
        .env("MESA_SHADER_CACHE_DISABLE", "true")
        .output()
        .expect("shadelab runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "exit {:?}\n{stderr}",
        out.status.code()
    );
    assert!(stderr.contains("broken.frag:4"), "{stderr}");
    // The sphere, in the placeholder's grey (0.25 → 64), fills the middle
    // of the scene's part of the window.
    let img = image::open(&shot).expect("a screenshot").to_rgb8();
    let grey = img.pixels().filter(|p| p.0 == [64, 64, 64]).count();
    assert!(grey > 1000, "{grey} placeholder pixels");
}

//! Golden images of every shipped preset at 256×256, and of a two-pane
//! comparison at 512×256.
//!
//! `SHADELAB_BLESS=1 cargo test --test golden` rewrites tests/golden/*.png.
//! On a mismatch, an amplified difference image is written to
//! target/golden-diff/NAME-diff.png beside the rendered NAME.png.
//!
//! Tolerance: a pixel matches when every channel is within 2/255; at most
//! 0.2 % of pixels may miss, and none by more than 48/255. Rasterisation is
//! deterministic on one driver; the slack absorbs driver updates that move
//! an edge pixel or round a value differently.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[path = "support/golden.rs"]
mod golden_diff;

use shadelab::app::{Workbench, WorkbenchOptions};
use shadelab::gl::{Framebuffer, TextureFormat};
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::preset::Preset;
use shadelab::render::headless::render_image;
use shadelab::ui::SplitView;

const SIZE: u32 = 256;
const CHANNEL_TOLERANCE: i32 = 2;
const MAX_MISSING_FRACTION: f64 = 0.002;
const MAX_CHANNEL_ERROR: i32 = 48;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn check(gl: &HeadlessGl, name: &str) -> Result<(), String> {
    let preset = Preset::load(root().join("presets").join(format!("{name}.toml")))
        .map_err(|e| e.to_string())?;
    let (image, _) =
        render_image(gl, &preset, SIZE, SIZE, BTreeMap::new()).map_err(|e| e.to_string())?;
    check_image(name, &image.rgba, SIZE, SIZE)
}

/// Compares a top-down RGBA8 image with tests/golden/NAME.png (or blesses it).
fn check_image(name: &str, rgba: &[u8], width: u32, height: u32) -> Result<(), String> {
    let golden = root().join("tests/golden").join(format!("{name}.png"));
    if std::env::var_os("SHADELAB_BLESS").is_some() {
        image::save_buffer(
            &golden,
            rgba,
            width,
            height,
            image::ExtendedColorType::Rgba8,
        )
        .map_err(|e| e.to_string())?;
        eprintln!("blessed {}", golden.display());
        return Ok(());
    }
    let expected = image::open(&golden)
        .map_err(|e| {
            format!(
                "{}: {e} (run with SHADELAB_BLESS=1 to create it)",
                golden.display()
            )
        })?
        .to_rgba8();
    if expected.dimensions() != (width, height) {
        return Err(format!(
            "{}: golden is {:?}, not {width}x{height}",
            golden.display(),
            expected.dimensions()
        ));
    }
    let golden_diff::Comparison {
        missing,
        worst,
        diff,
    } = golden_diff::compare(rgba, expected.as_raw(), 3, CHANNEL_TOLERANCE);
    let fraction = missing as f64 / (width * height) as f64;
    if fraction > MAX_MISSING_FRACTION || worst > MAX_CHANNEL_ERROR {
        let out = root().join("target/golden-diff");
        let _ = std::fs::create_dir_all(&out);
        let save = |file: String, pixels: &[u8]| {
            let _ = image::save_buffer(
                out.join(file),
                pixels,
                width,
                height,
                image::ExtendedColorType::Rgba8,
            );
        };
        save(format!("{name}.png"), rgba);
        save(format!("{name}-diff.png"), &diff);
        return Err(format!(
            "{name}: {missing} pixels ({:.3} %) differ by more than {CHANNEL_TOLERANCE}, worst {worst}; see {}",
            fraction * 100.0,
            out.display()
        ));
    }
    eprintln!("{name}: {missing} pixels beyond {CHANNEL_TOLERANCE}/255, worst {worst}");
    Ok(())
}

#[test]
fn every_shipped_preset_matches_its_golden_image() {
    // SAFETY: set before any context exists.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let gl = HeadlessGl::new(Profile::Core).expect("a headless GL context");
    let failures: Vec<String> = ["flat", "blinn_phong", "pbr", "shadow", "reflection"]
        .iter()
        .filter_map(|name| check(&gl, name).err())
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The comparison view, two panes of the Blinn-Phong preset's scene: its
/// own lighting model, then flat, which shows the materials' diffuse
/// colours (red sphere, blue cube). Labels are the UI's and not in it.
#[test]
fn a_two_pane_comparison_matches_its_golden_image() {
    // SAFETY: set before any context exists.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let gl = HeadlessGl::new(Profile::Core).expect("a headless GL context");
    let preset = Preset::load(root().join("presets/blinn_phong.toml")).unwrap();
    let mut options = WorkbenchOptions::new(preset);
    options.profiling = false;
    options.split = SplitView::Two;
    let (wake, woken) = std::sync::mpsc::channel();
    let mut workbench = Workbench::new(gl.gl(), options, move || {
        let _ = wake.send(());
    })
    .unwrap();
    let start = std::time::Instant::now();
    while workbench.jobs_in_flight() > 0 {
        assert!(start.elapsed().as_secs() < 90, "the panes did not load");
        let _ = woken.recv_timeout(std::time::Duration::from_millis(200));
        workbench.poll();
    }
    let labels: Vec<String> = workbench
        .model()
        .comparison
        .panes
        .into_iter()
        .map(|p| p.label)
        .collect();
    assert_eq!(
        labels,
        [
            "Blinn-Phong sphere and cube · blinn_phong.frag",
            "Flat sphere · flat.frag"
        ]
    );
    let (width, height) = (2 * SIZE, SIZE);
    let target = Framebuffer::color_depth(gl.gl(), width, height, TextureFormat::Rgba8).unwrap();
    workbench.render(Some(&target), [0, 0, width as i32, height as i32]);
    let rgba = target.read_rgba8_top_down();
    drop(target);
    drop(workbench);
    check_image("compare_two", &rgba, width, height).unwrap();
}

#[test]
fn the_comparison_notices_a_changed_picture() {
    // A blessed golden must not match a different preset's picture: the
    // check is not satisfied by any image.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    if std::env::var_os("SHADELAB_BLESS").is_some() {
        return;
    }
    let gl = HeadlessGl::new(Profile::Core).expect("a headless GL context");
    let preset = Preset::load(root().join("presets/flat.toml")).unwrap();
    let (image, _) = render_image(&gl, &preset, SIZE, SIZE, BTreeMap::new()).unwrap();
    let other = image::open(root().join("tests/golden/blinn_phong.png"))
        .unwrap()
        .to_rgba8();
    let differing = image
        .rgba
        .chunks(4)
        .zip(other.as_raw().chunks(4))
        .filter(|(a, b)| (0..3).any(|c| (a[c] as i32 - b[c] as i32).abs() > CHANNEL_TOLERANCE))
        .count();
    assert!(differing as f64 / (SIZE * SIZE) as f64 > MAX_MISSING_FRACTION);
}

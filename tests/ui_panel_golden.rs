//! The uniform panel and the error panel of the PBR program, drawn
//! headlessly by egui_glow into a 480×720 RGBA8 framebuffer with egui's
//! default fonts at 1 pixel per point, compared with
//! tests/golden/ui_panel.png.
//!
//! `SHADELAB_BLESS=1 cargo test --test ui_panel_golden` rewrites the golden
//! image. On a mismatch the rendered image and an amplified difference are
//! written to target/golden-diff/ui_panel.png and ui_panel-diff.png.
//!
//! Tolerance: a pixel matches when every channel is within 4/255; at most
//! 0.1 % of the pixels may miss, and none by more than 48/255. Glyphs are
//! rasterised on the CPU into egui's atlas and drawn pixel-aligned, so a
//! driver only moves anti-aliased edges by a little; one changed digit
//! differs by far more than 48 somewhere.
//!
//! Every input is fixed: the model's values and diagnostics are written
//! out here (no absolute paths, no timings), the clock advances a second a
//! frame so that every animation has finished by the frame that is kept.

#[path = "support/golden.rs"]
mod golden_diff;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glow::HasContext;
use glutin::api::egl::device::Device;
use glutin::api::egl::display::Display;
use glutin::prelude::*;

use shadelab::diag::{Diagnostic, Location, Origin};
use shadelab::gl::{Framebuffer, TextureFormat};
use shadelab::glsl::source::FsLoader;
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::preset::Preset;
use shadelab::render::Renderer;
use shadelab::render::semantic::Semantic;
use shadelab::ui::model::{ErrorEntry, ErrorPanelModel, UniformValues, ValueSource};
use shadelab::ui::{UiAction, control_specs, error_panel, uniform_panel};

const WIDTH: u32 = 480;
const HEIGHT: u32 = 720;
const CHANNEL_TOLERANCE: i32 = 4;
const MAX_MISSING_FRACTION: f64 = 0.001;
const MAX_CHANNEL_ERROR: i32 = 48;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// An `Arc` glow table for the current headless context, as egui_glow wants
/// (`HeadlessGl` hands out an `Rc`). EGL's `eglGetProcAddress` does not
/// depend on the display it is asked through, so a display on the first
/// device gives the entry points of whatever context is current.
fn arc_gl() -> (Display, Arc<glow::Context>) {
    let device = Device::query_devices()
        .expect("EGL devices")
        .next()
        .expect("an EGL device");
    // SAFETY: no native display is involved.
    let display = unsafe { Display::with_device(&device, None) }.expect("an EGL display");
    // SAFETY: a context is current on this thread (made by HeadlessGl).
    let gl =
        unsafe { glow::Context::from_loader_function_cstr(|name| display.get_proc_address(name)) };
    (display, Arc::new(gl))
}

/// Deterministic values: the shader defaults, with the engine's light and
/// a few user edits.
fn values(specs: &[shadelab::ui::ControlSpec]) -> UniformValues {
    let mut current: BTreeMap<String, Vec<f32>> = specs
        .iter()
        .filter_map(|s| s.default.clone().map(|d| (s.name.clone(), d)))
        .collect();
    for (name, v) in [
        ("lightDir", vec![0.557, 0.643, 0.526]),
        ("lightColor", vec![1.0, 0.97, 0.9]),
        ("lightIntensity", vec![3.0]),
        ("roughness", vec![0.35]),
        ("metallic", vec![0.333]),
        ("albedo", vec![0.9, 0.1, 0.05]),
        ("ambientLevel", vec![0.03]),
    ] {
        current.insert(name.to_string(), v);
    }
    // A grid sphere is selected: its material feeds albedo and roughness
    // (the user edited both), the preset feeds ambientLevel.
    let sources = specs
        .iter()
        .filter(|s| !s.semantic && s.components() > 0)
        .map(|s| {
            let source = match s.name.as_str() {
                "albedo" | "roughness" | "metallic" | "ao" => {
                    ValueSource::Material("grid[3][2]".into())
                }
                "ambientLevel" => ValueSource::Preset,
                _ => ValueSource::Default,
            };
            (s.name.clone(), source)
        })
        .collect();
    UniformValues {
        current,
        sources,
        scope: Some("grid[3][2] · material grid[3][2]".into()),
        overridden: BTreeSet::from(["roughness".to_string(), "albedo".to_string()]),
        textures: BTreeMap::from([("aoMap".to_string(), PathBuf::from("textures/ao.png"))]),
        image_files: vec!["textures/ao.png".into(), "textures/checker.png".into()],
        root: None,
        can_save: true,
    }
}

fn errors() -> ErrorPanelModel {
    let source = "    float occlusion = ao * roughnes;";
    let error = Diagnostic::error(Origin::Naga, "unknown identifier `roughnes`")
        .at(Location {
            file: "shaders/pbr.frag".into(),
            line: 58,
            column: source.find("roughnes").unwrap() as u32 + 1,
        })
        .with_length(8)
        .with_note("did you mean `roughness`?");
    let warning = Diagnostic::warning(Origin::Lint, "`shadowBiasMax` is below `shadowBiasMin`").at(
        Location {
            file: "shaders/include/shadow.glsl".into(),
            line: 15,
            column: 7,
        },
    );
    let driver = Diagnostic::error(Origin::Driver, "link: fragment shader failed to compile");
    let shadow_source = format!(
        "{}float shadowBias(float nDotL, float biasMin, float biasMax)\n",
        "//\n".repeat(14)
    );
    ErrorPanelModel {
        entries: vec![
            ErrorEntry {
                excerpt: Some(source.to_string()),
                ..ErrorEntry::new(error, None)
            },
            ErrorEntry::new(warning, Some(&shadow_source)),
            ErrorEntry::new(driver, None),
        ],
        stale: true,
        placeholder: false,
        root: None,
    }
}

/// Where `text` was drawn, from egui's shapes.
fn text_rect(shapes: &[egui::epaint::ClippedShape], text: &str) -> Option<egui::Rect> {
    fn walk(shape: &egui::Shape, text: &str) -> Option<egui::Rect> {
        match shape {
            egui::Shape::Text(t) if t.galley.text() == text => {
                Some(t.galley.rect.translate(t.pos.to_vec2()))
            }
            egui::Shape::Vec(v) => v.iter().find_map(|s| walk(s, text)),
            _ => None,
        }
    }
    shapes.iter().find_map(|c| walk(&c.shape, text))
}

struct Rendered {
    rgba: Vec<u8>,
    /// Where the heading and one label were drawn, in pixels.
    labels: Vec<(String, egui::Rect)>,
    actions: Vec<UiAction>,
}

fn render(headless: &HeadlessGl) -> Rendered {
    let preset = Preset::load(root().join("presets/pbr.toml")).expect("the pbr preset");
    let renderer = Renderer::new(headless.gl(), &preset, BTreeMap::new(), &mut FsLoader)
        .expect("the pbr renderer");
    // Pass 0 draws the sky; pass 1 is the PBR program.
    let specs = control_specs(renderer.program(1));
    assert!(
        specs
            .iter()
            .any(|s| s.name == "roughness" && !s.semantic && !s.hidden)
    );
    assert!(
        specs
            .iter()
            .any(|s| s.name == Semantic::LightDir.name() && s.semantic)
    );
    let values = values(&specs);
    let errors = errors();

    let (_display, gl) = arc_gl();
    let mut painter =
        egui_glow::Painter::new(gl.clone(), "", None, false).expect("an egui_glow painter");
    let target = Framebuffer::color_depth(headless.gl(), WIDTH, HEIGHT, TextureFormat::Rgba8)
        .expect("a framebuffer");

    let ctx = egui::Context::default();
    ctx.set_theme(egui::Theme::Dark);
    let mut actions = Vec::new();
    let mut labels = Vec::new();
    for frame in 0..6 {
        let mut viewports = egui::ViewportIdMap::default();
        viewports.insert(
            egui::ViewportId::ROOT,
            egui::ViewportInfo {
                native_pixels_per_point: Some(1.0),
                ..Default::default()
            },
        );
        let input = egui::RawInput {
            viewports,
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(WIDTH as f32, HEIGHT as f32),
            )),
            max_texture_side: Some(4096),
            time: Some(f64::from(frame)),
            predicted_dt: 1.0,
            ..Default::default()
        };
        let mut output = ctx.run_ui(input, |ui| {
            egui::CentralPanel::default_margins().show(ui, |ui| {
                actions.extend(uniform_panel(ui, "forward", &specs, &values));
                ui.separator();
                ui.strong("Problems");
                actions.extend(error_panel(ui, &errors));
            });
        });
        assert_eq!(output.pixels_per_point, 1.0);
        labels = ["Uniforms · forward pass", "Ambient occlusion", "error"]
            .iter()
            .filter_map(|t| text_rect(&output.shapes, t).map(|r| (t.to_string(), r)))
            .collect();
        let primitives = ctx.tessellate(std::mem::take(&mut output.shapes), 1.0);
        // SAFETY: the headless context is current; the target is complete.
        unsafe {
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(target.raw()));
            gl.viewport(0, 0, WIDTH as i32, HEIGHT as i32);
            gl.disable(glow::SCISSOR_TEST);
            gl.clear_color(0.0, 0.0, 0.0, 1.0);
            gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
        }
        painter.paint_and_update_textures(
            [WIDTH, HEIGHT],
            1.0,
            &primitives,
            &mut output.textures_delta,
        );
    }
    // SAFETY: as above.
    unsafe {
        gl.finish();
        gl.bind_framebuffer(glow::FRAMEBUFFER, None);
    }
    let rgba = target.read_rgba8_top_down();
    painter.destroy();
    Rendered {
        rgba,
        labels,
        actions,
    }
}

/// Writes the rendered image (and the difference) to target/golden-diff.
fn write_failure(rgba: &[u8], diff: Option<&[u8]>) -> PathBuf {
    let dir = root().join("target/golden-diff");
    let _ = std::fs::create_dir_all(&dir);
    let save = |name: &str, data: &[u8]| {
        let _ = image::save_buffer(
            dir.join(name),
            data,
            WIDTH,
            HEIGHT,
            image::ExtendedColorType::Rgba8,
        );
    };
    save("ui_panel.png", rgba);
    if let Some(d) = diff {
        save("ui_panel-diff.png", d);
    }
    dir
}

fn luminance(p: &[u8]) -> u32 {
    (p[0] as u32 * 3 + p[1] as u32 * 6 + p[2] as u32) / 10
}

#[test]
fn uniform_and_error_panels_match_the_golden_image() {
    // SAFETY: set before any context exists.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let headless = HeadlessGl::new(Profile::Core).expect("a headless GL context");
    let out = render(&headless);
    assert_eq!(out.actions, vec![], "nobody clicked");
    assert_eq!(out.rgba.len(), (WIDTH * HEIGHT * 4) as usize);

    // Not blank: many colours, and text where the labels were laid out
    // (light glyph pixels on the dark panel).
    let distinct: BTreeSet<[u8; 4]> = out
        .rgba
        .chunks(4)
        .map(|p| [p[0], p[1], p[2], p[3]])
        .collect();
    assert!(distinct.len() > 50, "only {} colours", distinct.len());
    assert_eq!(out.labels.len(), 3, "labels laid out: {:?}", out.labels);
    for (text, rect) in &out.labels {
        let (mut light, mut dark) = (0, 0);
        for y in rect.top() as u32..(rect.bottom().ceil() as u32).min(HEIGHT) {
            for x in rect.left() as u32..(rect.right().ceil() as u32).min(WIDTH) {
                let i = ((y * WIDTH + x) * 4) as usize;
                let l = luminance(&out.rgba[i..i + 4]);
                if l > 110 {
                    light += 1;
                } else if l < 60 {
                    dark += 1;
                }
            }
        }
        if light <= 5 || dark <= 5 {
            write_failure(&out.rgba, None);
            panic!("`{text}` at {rect:?}: {light} light and {dark} dark pixels");
        }
    }

    let golden = root().join("tests/golden/ui_panel.png");
    if std::env::var_os("SHADELAB_BLESS").is_some() {
        image::save_buffer(
            &golden,
            &out.rgba,
            WIDTH,
            HEIGHT,
            image::ExtendedColorType::Rgba8,
        )
        .expect("write the golden image");
        eprintln!("blessed {}", golden.display());
        return;
    }
    let expected = image::open(&golden)
        .unwrap_or_else(|e| {
            panic!(
                "{}: {e} (run with SHADELAB_BLESS=1 to create it)",
                golden.display()
            )
        })
        .to_rgba8();
    assert_eq!(expected.dimensions(), (WIDTH, HEIGHT), "golden size");
    let golden_diff::Comparison {
        missing,
        worst,
        diff,
    } = golden_diff::compare(&out.rgba, expected.as_raw(), 4, CHANNEL_TOLERANCE);
    let fraction = missing as f64 / (WIDTH * HEIGHT) as f64;
    if fraction > MAX_MISSING_FRACTION || worst > MAX_CHANNEL_ERROR {
        let dir = write_failure(&out.rgba, Some(&diff));
        panic!(
            "ui_panel: {missing} pixels ({:.3} %) differ by more than {CHANNEL_TOLERANCE}, worst {worst}; see {}",
            fraction * 100.0,
            dir.display()
        );
    }
    eprintln!("ui_panel: {missing} pixels beyond {CHANNEL_TOLERANCE}/255, worst {worst}");
}

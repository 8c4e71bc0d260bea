//! The pixel probe against the GPU on the shipped presets: each preset is
//! rendered headlessly (llvmpipe), and 200 pixels chosen at random over the
//! pixels an object covers (fixed seed) are probed. The probe's colour must
//! equal the GPU's within 1/255 for at least 99 % of them, and within
//! 3/255 for all; nothing may be "not modelled".

use std::path::Path;

use shadelab::gl::{Framebuffer, TextureFormat};
use shadelab::glsl::source::FsLoader;
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::preset::Preset;
use shadelab::render::Renderer;
use shadelab::render::probe::FrameProbe;

const WIDTH: u32 = 160;
const HEIGHT: u32 = 90;
const PIXELS: usize = 200;

/// A small deterministic generator (no dependency, fixed seed).
struct Lcg(u64);

impl Lcg {
    fn below(&mut self, n: u32) -> u32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 33) % u64::from(n)) as u32
    }
}

/// (pixels probed, within 1/255, worst difference) for one preset.
fn probe_preset(gl: &HeadlessGl, name: &str) -> (usize, usize, u8) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("presets/{name}.toml"));
    let preset = Preset::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut renderer = Renderer::new(gl.gl(), &preset, Default::default(), &mut FsLoader)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let target = Framebuffer::color_depth(gl.gl(), WIDTH, HEIGHT, TextureFormat::Rgba8).unwrap();
    let roots = preset.include_roots();
    let frame = FrameProbe::new(&mut renderer, gl.gl(), &target, &roots);
    let mut random = Lcg(0x5eed_0000 + name.len() as u64);
    let (mut probed, mut close, mut worst) = (0, 0, 0u8);
    let mut tries = 0;
    while probed < PIXELS {
        tries += 1;
        assert!(tries < 50_000, "{name}: too few covered pixels");
        let pixel = [random.below(WIDTH), random.below(HEIGHT)];
        let report = frame.at(pixel);
        if report.object.is_none() {
            continue;
        }
        assert!(
            report.not_modelled.is_empty(),
            "{name} {pixel:?}: {:?}",
            report.not_modelled
        );
        let gpu = report.gpu_rgba8.expect("a covered pixel's colour");
        let cpu = report
            .probe_rgba8
            .unwrap_or_else(|| panic!("{name} {pixel:?}: no colour: {report:?}"));
        let diff = (0..4).map(|c| gpu[c].abs_diff(cpu[c])).max().unwrap_or(0);
        assert!(diff <= 3, "{name} {pixel:?}: GPU {gpu:?}, probe {cpu:?}");
        worst = worst.max(diff);
        close += usize::from(diff <= 1);
        probed += 1;
    }
    (probed, close, worst)
}

#[test]
fn the_probe_computes_the_gpus_colour_on_every_preset() {
    // SAFETY: set before any context exists; this binary has one test.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let gl = HeadlessGl::new(Profile::Core).expect("a headless GL context");
    for name in ["flat", "blinn_phong", "pbr", "shadow", "reflection"] {
        let (probed, close, worst) = probe_preset(&gl, name);
        println!(
            "{name}: {close}/{probed} pixels within 1/255 ({:.1} %), worst {worst}/255",
            100.0 * close as f64 / probed as f64
        );
        assert!(
            close * 100 >= probed * 99,
            "{name}: only {close}/{probed} within 1/255"
        );
    }
}

#[test]
fn a_nan_behind_a_uniform_is_flagged_at_its_line_through_the_whole_frame() {
    // SAFETY: set before any context exists.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let shaders = dir.path().join("shaders");
    copy_tree(&root.join("shaders"), &shaders);
    let flat = std::fs::read_to_string(root.join("shaders/flat.frag")).unwrap();
    let seeded = flat
        .replace(
            "out vec4 fragColor;",
            "uniform float k; // @default(1)\nout vec4 fragColor;",
        )
        .replace(
            "    fragColor = vec4(linearToSrgb(color), 1.0);",
            "    float s = sqrt(k);\n    fragColor = vec4(linearToSrgb(color) * s, 1.0);",
        );
    assert_ne!(seeded, flat);
    std::fs::write(shaders.join("flat.frag"), &seeded).unwrap();
    let line = seeded.lines().position(|l| l.contains("sqrt(k)")).unwrap() as u32 + 1;
    std::fs::create_dir_all(dir.path().join("presets")).unwrap();
    let preset_path = dir.path().join("presets/flat.toml");
    std::fs::copy(root.join("presets/flat.toml"), &preset_path).unwrap();
    let preset = Preset::load(&preset_path).unwrap_or_else(|e| panic!("{e}"));

    let gl = HeadlessGl::new(Profile::Core).expect("a headless GL context");
    let overrides = [("k".to_string(), vec![-1.0])].into_iter().collect();
    let mut renderer =
        Renderer::new(gl.gl(), &preset, overrides, &mut FsLoader).unwrap_or_else(|e| panic!("{e}"));
    let target = Framebuffer::color_depth(gl.gl(), WIDTH, HEIGHT, TextureFormat::Rgba8).unwrap();
    let frame = FrameProbe::new(&mut renderer, gl.gl(), &target, &preset.include_roots());
    let report = frame.at([WIDTH / 2, HEIGHT / 2]);
    assert!(report.object.is_some(), "the sphere covers the centre");
    let flag = report
        .flags
        .iter()
        .find(|f| f.file.ends_with("flat.frag"))
        .unwrap_or_else(|| panic!("no flag: {report:#?}"));
    assert_eq!(flag.line, line, "{flag:?}");
    assert!(flag.what.to_lowercase().contains("nan"), "{flag:?}");
}

#[test]
fn the_id_pass_follows_a_vertex_shader_that_moves_the_geometry() {
    // SAFETY: set before any context exists.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    copy_tree(&root.join("shaders"), &dir.path().join("shaders"));
    let vert = dir.path().join("shaders/common.vert");
    let text = std::fs::read_to_string(&vert).unwrap();
    let moved = text
        .replace(
            "uniform vec3 eyePos;",
            "uniform vec3 shift; // @default(0, 0, 0)\nuniform vec3 eyePos;",
        )
        .replace(
            "    vec4 world = worldTransform * vec4(position, 1.0);",
            "    vec4 world = worldTransform * vec4(position, 1.0);\n    world.xyz += shift;",
        );
    assert_ne!(moved, text);
    std::fs::write(&vert, moved).unwrap();
    std::fs::create_dir_all(dir.path().join("presets")).unwrap();
    let preset_path = dir.path().join("presets/flat.toml");
    std::fs::copy(root.join("presets/flat.toml"), &preset_path).unwrap();
    let preset = Preset::load(&preset_path).unwrap_or_else(|e| panic!("{e}"));
    let gl = HeadlessGl::new(Profile::Core).expect("a headless GL context");
    let overrides = [("shift".to_string(), vec![0.9, 0.0, 0.0])]
        .into_iter()
        .collect();
    let mut renderer =
        Renderer::new(gl.gl(), &preset, overrides, &mut FsLoader).unwrap_or_else(|e| panic!("{e}"));
    let target = Framebuffer::color_depth(gl.gl(), WIDTH, HEIGHT, TextureFormat::Rgba8).unwrap();
    let frame = FrameProbe::new(&mut renderer, gl.gl(), &target, &preset.include_roots());
    // Along the middle row: the sphere's rightmost covered pixel, where
    // the mesh as loaded (unmoved) is not.
    let row = HEIGHT / 2;
    let covered: Vec<_> = (0..WIDTH)
        .map(|x| frame.at([x, row]))
        .filter(|r| r.object.is_some())
        .collect();
    assert!(!covered.is_empty(), "the moved sphere is on the row");
    let right = covered.last().unwrap();
    assert!(right.not_modelled.is_empty(), "{:?}", right.not_modelled);
    let (gpu, cpu) = (right.gpu_rgba8.unwrap(), right.probe_rgba8.unwrap());
    assert!(
        (0..4).all(|c| gpu[c].abs_diff(cpu[c]) <= 1),
        "{gpu:?} {cpu:?}"
    );
    let unmoved_right = {
        let mut renderer = Renderer::new(gl.gl(), &preset, Default::default(), &mut FsLoader)
            .unwrap_or_else(|e| panic!("{e}"));
        let frame = FrameProbe::new(&mut renderer, gl.gl(), &target, &preset.include_roots());
        (0..WIDTH)
            .filter(|&x| frame.at([x, row]).object.is_some())
            .max()
            .unwrap()
    };
    assert!(
        right.pixel[0] > unmoved_right + 5,
        "moved {:?}, unmoved right edge {unmoved_right}",
        right.pixel
    );
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let path = entry.path();
        if path.is_dir() {
            copy_tree(&path, &to.join(entry.file_name()));
        } else {
            std::fs::copy(&path, to.join(entry.file_name())).unwrap();
        }
    }
}

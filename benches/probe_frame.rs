//! The pixel probe on a real frame (Mesa llvmpipe through EGL): the PBR
//! preset at 1280×720. What a Ctrl+click costs, in three parts: the frame
//! drawn offscreen with its id pass and the shaders judged again
//! (`FrameProbe::new`), the first pixel (which reads the textures back from
//! the GPU), and each further pixel of the same frame.
//!
//! Run: `cargo bench --bench probe_frame`. The interpreter alone is
//! `cargo bench --bench probe`.

use std::path::Path;
use std::time::{Duration, Instant};

use shadelab::gl::{Framebuffer, TextureFormat};
use shadelab::glsl::source::FsLoader;
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::preset::Preset;
use shadelab::render::Renderer;
use shadelab::render::probe::FrameProbe;

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 720;

fn median(mut samples: Vec<Duration>) -> Duration {
    samples.sort();
    samples[samples.len() / 2]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn main() {
    // SAFETY: set before any context exists.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let gl = HeadlessGl::new(Profile::Core).expect("a headless GL context");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("presets/pbr.toml");
    let preset = Preset::load(&path).expect("the PBR preset");
    let mut renderer =
        Renderer::new(gl.gl(), &preset, Default::default(), &mut FsLoader).expect("a renderer");
    let target = Framebuffer::color_depth(gl.gl(), WIDTH, HEIGHT, TextureFormat::Rgba8).unwrap();
    let roots = preset.include_roots();
    // Pixels on spheres of the grid (a sphere in each of its rows).
    let pixels: Vec<[u32; 2]> = (0..7).map(|i| [640, 100 + i * 88]).collect();
    let (mut frames, mut firsts, mut rest) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..6 {
        let start = Instant::now();
        let frame = FrameProbe::new(&mut renderer, gl.gl(), &target, &roots);
        let made = start.elapsed();
        let start = Instant::now();
        let first = frame.at(pixels[0]);
        let first_time = start.elapsed();
        assert!(
            first.object.is_some() && first.not_modelled.is_empty(),
            "{first:?}"
        );
        let mut further = Vec::new();
        for p in &pixels[1..] {
            let start = Instant::now();
            let r = frame.at(*p);
            further.push(start.elapsed());
            assert!(r.not_modelled.is_empty(), "{r:?}");
        }
        // The first round warms llvmpipe's code for the programs.
        if round > 0 {
            frames.push(made);
            firsts.push(first_time);
            rest.extend(further);
        }
    }
    println!("| PBR 1280×720, median | ms |");
    println!("| --- | --- |");
    println!(
        "| frame + id pass + judging (`FrameProbe::new`) | {:.1} |",
        ms(median(frames))
    );
    println!(
        "| first pixel (textures read back) | {:.1} |",
        ms(median(firsts))
    );
    println!(
        "| each further pixel of the frame | {:.2} |",
        ms(median(rest))
    );
}

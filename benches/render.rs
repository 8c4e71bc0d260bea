//! Headless frame times (Mesa llvmpipe through EGL): each shipped preset at
//! 1280×720, frame time against sphere count and triangle count, and the
//! engine against a bare GL loop drawing the same geometry with the same
//! program, measured in the same run.
//!
//! Run: `cargo bench --bench render`. It prints Markdown tables; the figures
//! in docs/BENCHMARKS.md come from it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::{Duration, Instant};

use glow::HasContext;

use shadelab::gl::{self, Framebuffer, TextureFormat, as_bytes};
use shadelab::glsl::source::{self, FsLoader};
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::preset::Preset;
use shadelab::render::Renderer;
use shadelab::render::assemble::DefaultTextures;
use shadelab::render::engine::upload_env;
use shadelab::scene::mesh;
use shadelab::stage::Stage;

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 720;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// The median of `runs` frames after 2 warm-up frames; `glFinish` closes each.
fn time_frames(gl: &glow::Context, runs: usize, mut frame: impl FnMut()) -> Duration {
    for _ in 0..2 {
        frame();
        unsafe { gl.finish() };
    }
    let mut samples: Vec<Duration> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            frame();
            unsafe { gl.finish() };
            t.elapsed()
        })
        .collect();
    samples.sort();
    samples[samples.len() / 2]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1000.0
}

fn spheres_preset(count: usize, segments: u32, rings: u32) -> Preset {
    let side = (count as f64).sqrt().ceil() as usize;
    let mut text = String::from(
        "name = \"bench\"\n[[pass]]\nkind = \"forward\"\nfragment = \"pbr.frag\"\n\
         [camera]\ndistance = 40\npitch = 0\n[environment]\nkind = \"procedural\"\n[materials.m]\nalbedo = [0.8, 0.5, 0.3]\n",
    );
    for i in 0..count {
        let (x, y) = ((i % side) as f32, (i / side) as f32);
        let spacing = 24.0 / side as f32;
        text.push_str(&format!(
            "[[object]]\nshape = \"sphere\"\nradius = {}\nsegments = {segments}\nrings = {rings}\nmaterial = \"m\"\nposition = [{}, {}, 0]\n",
            spacing * 0.4,
            (x - side as f32 / 2.0) * spacing,
            (y - side as f32 / 2.0) * spacing
        ));
    }
    Preset::parse(&text, Path::new("bench.toml"), root().join("shaders")).expect("bench preset")
}

/// Least-squares fit y = a + b x and its R².
fn linear_fit(points: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / n, sy / n);
    let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = points.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    let ss_tot: f64 = points.iter().map(|(_, y)| (y - my).powi(2)).sum();
    let ss_res: f64 = points.iter().map(|(x, y)| (y - (a + b * x)).powi(2)).sum();
    (a, b, 1.0 - ss_res / ss_tot)
}

/// The same spheres, drawn by hand: one program, one VAO, locations looked
/// up once, uniforms set per draw. The floor the engine is measured against.
fn bare_loop(
    glc: &Rc<glow::Context>,
    count: usize,
    segments: u32,
    rings: u32,
    renderer: &Renderer,
    target: &Framebuffer,
) -> Duration {
    let load = |p: &str, stage| {
        let e = source::expand(&root().join("shaders").join(p), &mut FsLoader).unwrap();
        gl::compile_shader(glc, stage, &e.text).unwrap().shader
    };
    let vs = load("common.vert", Stage::Vertex);
    let fs = load("pbr.frag", Stage::Fragment);
    let program = gl::link_program(glc, &[&vs, &fs]).unwrap().program;
    let sphere = mesh::uv_sphere(1.0, segments, rings);
    let side = (count as f64).sqrt().ceil() as usize;
    let spacing = 24.0 / side as f32;
    let worlds: Vec<[f32; 16]> = (0..count)
        .map(|i| {
            let (x, y) = ((i % side) as f32, (i / side) as f32);
            glam::Mat4::from_scale_rotation_translation(
                glam::Vec3::splat(spacing * 0.4),
                glam::Quat::IDENTITY,
                glam::Vec3::new(
                    (x - side as f32 / 2.0) * spacing,
                    (y - side as f32 / 2.0) * spacing,
                    0.0,
                ),
            )
            .to_cols_array()
        })
        .collect();
    let view_proj = renderer
        .camera
        .view_projection(WIDTH as f32 / HEIGHT as f32)
        .to_cols_array();
    let eye = renderer.camera.eye().to_array();
    let to_light = renderer.light.to_light().to_array();
    unsafe {
        let vao = glc.create_vertex_array().unwrap();
        glc.bind_vertex_array(Some(vao));
        let vbo = glc.create_buffer().unwrap();
        glc.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
        glc.buffer_data_u8_slice(
            glow::ARRAY_BUFFER,
            as_bytes(&sphere.interleaved()),
            glow::STATIC_DRAW,
        );
        let ibo = glc.create_buffer().unwrap();
        glc.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(ibo));
        glc.buffer_data_u8_slice(
            glow::ELEMENT_ARRAY_BUFFER,
            as_bytes(&sphere.indices),
            glow::STATIC_DRAW,
        );
        for (loc, comps, off) in [(0, 3, 0), (1, 3, 3), (2, 3, 6), (3, 3, 9), (4, 2, 12)] {
            glc.enable_vertex_attrib_array(loc);
            glc.vertex_attrib_pointer_f32(loc, comps, glow::FLOAT, false, 56, off * 4);
        }
        let p = program.raw();
        let loc = |n: &str| glc.get_uniform_location(p, n);
        let (world_loc, vp_loc, eye_loc, light_loc) = (
            loc("worldTransform"),
            loc("viewProjTransform"),
            loc("eyePos"),
            loc("lightDir"),
        );
        // The same textures and material values the engine gives the program.
        let defaults = DefaultTextures::new(glc).unwrap();
        let env = upload_env(glc, renderer.env_image.as_ref().unwrap()).unwrap();
        glc.use_program(Some(p));
        for (name, unit) in [("aoMap", 0), ("envMap", 1), ("shadowMap", 2)] {
            glc.uniform_1_i32(loc(name).as_ref(), unit);
        }
        for (name, v) in [
            ("metallic", 0.0),
            ("roughness", 0.5),
            ("ao", 1.0),
            ("lightIntensity", 1.0),
            ("ambientLevel", 0.03),
            ("envIntensity", 1.0),
            ("shadowBiasMin", 0.001),
            ("shadowBiasMax", 0.01),
        ] {
            glc.uniform_1_f32(loc(name).as_ref(), v);
        }
        glc.uniform_1_i32(loc("shadowPcf").as_ref(), 1);
        glc.uniform_3_f32(loc("albedo").as_ref(), 0.8, 0.5, 0.3);
        glc.uniform_3_f32(loc("lightColor").as_ref(), 1.0, 1.0, 1.0);
        for (unit, texture) in [
            (0, defaults.white.raw()),
            (1, env.raw()),
            (2, defaults.lit_shadow.raw()),
        ] {
            glc.active_texture(glow::TEXTURE0 + unit);
            glc.bind_texture(glow::TEXTURE_2D, Some(texture));
        }
        let d = time_frames(glc, 15, || {
            glc.bind_framebuffer(glow::FRAMEBUFFER, Some(target.raw()));
            glc.viewport(0, 0, WIDTH as i32, HEIGHT as i32);
            glc.enable(glow::DEPTH_TEST);
            glc.depth_mask(true);
            glc.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
            glc.use_program(Some(p));
            glc.bind_vertex_array(Some(vao));
            glc.uniform_matrix_4_f32_slice(vp_loc.as_ref(), false, &view_proj);
            glc.uniform_3_f32_slice(eye_loc.as_ref(), &eye);
            glc.uniform_3_f32_slice(light_loc.as_ref(), &to_light);
            for w in &worlds {
                glc.uniform_matrix_4_f32_slice(world_loc.as_ref(), false, w);
                glc.draw_elements(
                    glow::TRIANGLES,
                    sphere.indices.len() as i32,
                    glow::UNSIGNED_INT,
                    0,
                );
            }
        });
        glc.delete_vertex_array(vao);
        glc.delete_buffer(vbo);
        glc.delete_buffer(ibo);
        d
    }
}

fn main() {
    // SAFETY: set before any context exists.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    if std::env::args().any(|a| a == "--list") {
        return; // `cargo bench -- --list` probes harness=false benches
    }
    let ctx = HeadlessGl::new(Profile::Core).expect("headless GL");
    let glc = ctx.gl().clone();
    println!("renderer: {} / {}", ctx.renderer(), ctx.version());
    let target = Framebuffer::color_depth(&glc, WIDTH, HEIGHT, TextureFormat::Rgba8).unwrap();

    println!("\n| preset | frame ms (median of 15) | draws |\n| --- | --- | --- |");
    for name in ["flat", "blinn_phong", "pbr", "shadow", "reflection"] {
        let preset = Preset::load(root().join("presets").join(format!("{name}.toml"))).unwrap();
        let mut r = Renderer::new(&glc, &preset, BTreeMap::new(), &mut FsLoader).unwrap();
        let d = time_frames(&glc, 15, || r.render(Some(&target), WIDTH, HEIGHT));
        println!("| {name} | {:.2} | {} |", ms(d), r.draw_count());
    }

    println!(
        "\n| spheres (2k triangles each) | engine ms | bare GL ms | engine / bare |\n| --- | --- | --- | --- |"
    );
    let mut points = Vec::new();
    for count in [1usize, 25, 100, 225, 400] {
        let preset = spheres_preset(count, 32, 32);
        let mut r = Renderer::new(&glc, &preset, BTreeMap::new(), &mut FsLoader).unwrap();
        let engine = time_frames(&glc, 15, || r.render(Some(&target), WIDTH, HEIGHT));
        let bare = bare_loop(&glc, count, 32, 32, &r, &target);
        points.push((count as f64, ms(engine)));
        println!(
            "| {count} | {:.2} | {:.2} | {:.2} |",
            ms(engine),
            ms(bare),
            ms(engine) / ms(bare)
        );
    }
    let (a, b, r2) = linear_fit(&points);
    println!("\nfit: {a:.2} ms + {b:.4} ms per sphere, R² = {r2:.4}");

    println!(
        "\n| triangles (one sphere) | engine ms | bare GL ms | engine / bare |\n| --- | --- | --- | --- |"
    );
    let mut points = Vec::new();
    for (segments, rings) in [
        (100u32, 50u32),
        (224, 112),
        (448, 224),
        (708, 354),
        (1000, 500),
    ] {
        let triangles = (segments * rings * 2) as f64;
        let preset = spheres_preset(1, segments, rings);
        let mut r = Renderer::new(&glc, &preset, BTreeMap::new(), &mut FsLoader).unwrap();
        let engine = time_frames(&glc, 9, || r.render(Some(&target), WIDTH, HEIGHT));
        let bare = bare_loop(&glc, 1, segments, rings, &r, &target);
        points.push((triangles, ms(engine)));
        println!(
            "| {:.0}k | {:.2} | {:.2} | {:.2} |",
            triangles / 1000.0,
            ms(engine),
            ms(bare),
            ms(engine) / ms(bare)
        );
    }
    let (a, b, r2) = linear_fit(&points);
    println!(
        "\nfit: {a:.2} ms + {:.4} ms per 1k triangles, R² = {r2:.4}",
        b * 1000.0
    );
}

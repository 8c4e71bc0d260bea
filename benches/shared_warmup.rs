//! Does a warm-up draw in a second, shared context spare the frame
//! thread's context the driver's code generation at its first draw?
//!
//! For each preset and size: the median steady frame, then new programs
//! (a fresh constant each, so no cache can answer) brought in three ways,
//! timing the frame thread's first and second frames with the new program:
//!
//! - **cold**: compiled and linked on the frame thread's context (today's
//!   reload);
//! - **linked elsewhere**: compiled and linked in a shared context on
//!   another thread, handed over as a program name after a fence;
//! - **warmed elsewhere**: as above, plus one frame of the same scene (its
//!   own copy: vertex arrays and framebuffers are not shared) drawn with
//!   the new program in that context, into a target of the same size and
//!   formats, before the hand-over.
//!
//! Also prints whether the driver offers `GL_KHR_parallel_shader_compile`
//! or `GL_ARB_parallel_shader_compile`.
//!
//! Run: `cargo bench --bench shared_warmup` (`WARMUP_PROGRAMS=n`;
//! `WARMUP_SKIP_WARMED=1` leaves the warm-up draw out, `WARMUP_SHADER_CACHE=1`
//! turns Mesa's disk cache on, in a fresh folder; `WARMUP_PRESET=name`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use glow::HasContext;

use shadelab::gl::{Fence, FenceStatus, Framebuffer, TextureFormat};
use shadelab::glsl::source::{FsLoader, SourceLoader};
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::preset::Preset;
use shadelab::render::Renderer;
use shadelab::render::program::{self, DetachedProgram};

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1000.0
}

fn median_or_nan(v: Vec<f64>) -> f64 {
    if v.is_empty() { f64::NAN } else { median(v) }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The fragment shader with a fresh constant: a program no cache knows.
struct Variant<'a> {
    path: &'a Path,
    text: String,
}

impl SourceLoader for Variant<'_> {
    fn load(&mut self, path: &Path) -> std::io::Result<String> {
        if path == self.path {
            Ok(self.text.clone())
        } else {
            std::fs::read_to_string(path)
        }
    }
}

fn variant_text(original: &str, n: usize) -> String {
    // Appends a uniform-free constant to the last line of main's output.
    let marker = "void main()";
    let at = original.find(marker).expect("a main function");
    let mut text = original.to_string();
    text.insert_str(
        at,
        &format!("const float shadelabWarmupVariant{n} = {}.0;\n", n + 1),
    );
    text
}

enum Way {
    Cold,
    Linked,
    Warmed,
}

fn main() {
    // `WARMUP_SHADER_CACHE=1`: Mesa's disk cache on, in a fresh folder (does
    // a warm-up elsewhere reach the frame thread's context through it?).
    let cache = std::env::var_os("WARMUP_SHADER_CACHE").map(|_| tempfile::tempdir().unwrap());
    // SAFETY: set before any context exists, on the only thread.
    unsafe {
        match &cache {
            Some(dir) => {
                std::env::set_var("MESA_SHADER_CACHE_DISABLE", "false");
                std::env::set_var("MESA_SHADER_CACHE_DIR", dir.path());
            }
            None => std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true"),
        }
    }
    let programs = std::env::var("WARMUP_PROGRAMS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(6);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // `WARMUP_SKIP_WARMED=1`: only the cold and linked-elsewhere ways (the
    // warm-up draw has crashed llvmpipe here, see docs/BENCHMARKS.md).
    let skip_warmed = std::env::var_os("WARMUP_SKIP_WARMED").is_some();
    let gl = HeadlessGl::new(Profile::Core).expect("a headless GL context");
    let glc = gl.gl().clone();
    let extensions: Vec<String> = glc
        .supported_extensions()
        .iter()
        .filter(|e| e.contains("parallel_shader_compile"))
        .cloned()
        .collect();
    println!(
        "\n## Warm-up in a shared context: {} / {}\n",
        gl.renderer(),
        gl.version()
    );
    println!("parallel shader compile extensions: {extensions:?}");
    println!(
        "Mesa's shader cache: {}\n",
        if cache.is_some() {
            "on (a fresh folder)"
        } else {
            "off"
        }
    );
    println!(
        "| preset, size | steady | cold: first / second frame | linked elsewhere: first / second | warmed elsewhere: first / second | warm-up frames (other context): first / second |"
    );
    println!("| --- | --- | --- | --- | --- | --- |");
    let mut last = None;
    for (name, width, height) in [
        ("pbr", 640, 360),
        ("pbr", 1280, 720),
        ("blinn_phong", 640, 360),
        ("blinn_phong", 1280, 720),
    ] {
        // `WARMUP_PRESET=name`: that preset only.
        if std::env::var("WARMUP_PRESET").is_ok_and(|p| p != name) {
            continue;
        }
        let preset_path = root.join(format!("presets/{name}.toml"));
        let preset = Preset::load(&preset_path).unwrap();
        let mut renderer = Renderer::new(&glc, &preset, BTreeMap::new(), &mut FsLoader).unwrap();
        let target = Framebuffer::color_depth(&glc, width, height, TextureFormat::Rgba8).unwrap();
        let frame = |renderer: &mut Renderer| {
            let t = Instant::now();
            renderer.render(Some(&target), width, height);
            unsafe { glc.finish() };
            ms(t.elapsed())
        };
        for _ in 0..3 {
            frame(&mut renderer);
        }
        let steady = median((0..9).map(|_| frame(&mut renderer)).collect());
        let pass = (0..renderer.pass_count())
            .find(|&i| renderer.pass_info(i).0 == shadelab::preset::PassKind::Forward)
            .expect("a forward pass");
        let (_, vertex, fragment) = renderer.pass_info(pass);
        let (vertex, fragment): (PathBuf, PathBuf) = (vertex.into(), fragment.into());
        let original = std::fs::read_to_string(&fragment).unwrap();

        // The other context, with its own copy of the scene.
        let shared = gl.shared_context().expect("a shared context");
        let (job_tx, job_rx) = mpsc::channel::<(usize, bool)>();
        let (done_tx, done_rx) = mpsc::channel::<(DetachedProgram, Fence, f64)>();
        let worker = {
            let (preset, vertex, fragment, original) = (
                preset.clone(),
                vertex.clone(),
                fragment.clone(),
                original.clone(),
            );
            std::thread::spawn(move || {
                let current = shared.make_current().expect("current");
                let glw = current.gl().clone();
                let mut copy =
                    Renderer::new(&glw, &preset, BTreeMap::new(), &mut FsLoader).unwrap();
                let small =
                    Framebuffer::color_depth(&glw, width, height, TextureFormat::Rgba8).unwrap();
                copy.render(Some(&small), width, height);
                let mut warm_second = Vec::new();
                while let Ok((n, warm)) = job_rx.recv() {
                    let mut loader = Variant {
                        path: &fragment,
                        text: variant_text(&original, n),
                    };
                    let prepared = program::prepare(&vertex, &fragment, &mut loader).unwrap();
                    let linked = program::link(&glw, prepared).unwrap();
                    let mut warm_ms = 0.0;
                    let linked = if warm {
                        let old = copy.swap_program(pass, linked);
                        let t = Instant::now();
                        copy.render(Some(&small), width, height);
                        unsafe { glw.finish() };
                        warm_ms = ms(t.elapsed());
                        let t = Instant::now();
                        copy.render(Some(&small), width, height);
                        unsafe { glw.finish() };
                        warm_second.push(ms(t.elapsed()));
                        copy.swap_program(pass, old)
                    } else {
                        linked
                    };
                    let fence = Fence::insert(&glw).unwrap();
                    done_tx.send((linked.detach(), fence, warm_ms)).unwrap();
                }
                drop(copy);
                drop(small);
                warm_second
            })
        };

        let mut cells = Vec::new();
        let mut warm_frames = Vec::new();
        let mut n = 0;
        for way in [Way::Cold, Way::Linked, Way::Warmed] {
            if matches!(way, Way::Warmed) && skip_warmed {
                cells.push("(skipped)".to_string());
                continue;
            }
            let (mut first, mut second) = (Vec::new(), Vec::new());
            for _ in 0..programs {
                n += 1;
                let linked = match way {
                    Way::Cold => {
                        let mut loader = Variant {
                            path: &fragment,
                            text: variant_text(&original, n),
                        };
                        let prepared = program::prepare(&vertex, &fragment, &mut loader).unwrap();
                        program::link(&glc, prepared).unwrap()
                    }
                    Way::Linked | Way::Warmed => {
                        job_tx.send((n, matches!(way, Way::Warmed))).unwrap();
                        let (detached, fence, warm_ms) = done_rx.recv().unwrap();
                        while fence.status(&glc) == FenceStatus::Pending {
                            std::thread::yield_now();
                        }
                        fence.delete(&glc);
                        if matches!(way, Way::Warmed) {
                            warm_frames.push(warm_ms);
                        }
                        detached.attach(&glc)
                    }
                };
                drop(renderer.swap_program(pass, linked));
                first.push(frame(&mut renderer));
                second.push(frame(&mut renderer));
            }
            cells.push(format!("{:.1} / {:.1}", median(first), median(second)));
        }
        drop(job_tx);
        let warm_second = worker.join().unwrap();
        last = Some((vertex, fragment, original, n + 1));
        println!(
            "| {name} {width}×{height} | {steady:.1} | {} | {} | {} | {:.1} / {:.1} |",
            cells[0],
            cells[1],
            cells[2],
            median_or_nan(warm_frames),
            median_or_nan(warm_second)
        );
    }
    println!("\nmedians of {programs} programs per cell, ms, each frame closed by glFinish");
    // Last, since it changes the context's compiler threads for good.
    if let Some((vertex, fragment, original, n)) = last {
        println!(
            "\nKHR_parallel_shader_compile (Blinn-Phong, threads = max): compile + link calls returned / COMPLETION_STATUS true after {}",
            parallel_compile(&glc, &vertex, &fragment, &original, n)
        );
    }
}

/// `glMaxShaderCompilerThreadsKHR`, then compile and link with the raw
/// calls: how long until the calls return, and until `COMPLETION_STATUS`.
fn parallel_compile(
    gl: &glow::Context,
    vertex: &Path,
    fragment: &Path,
    original: &str,
    n: usize,
) -> String {
    let vs = shadelab::glsl::source::expand(vertex, &mut FsLoader)
        .unwrap()
        .text;
    let mut loader = Variant {
        path: fragment,
        text: variant_text(original, n),
    };
    let fs = shadelab::glsl::source::expand(fragment, &mut loader)
        .unwrap()
        .text;
    unsafe {
        gl.max_shader_compiler_threads(u32::MAX);
        let t = Instant::now();
        let program = gl.create_program().unwrap();
        let mut shaders = Vec::new();
        for (kind, text) in [(glow::VERTEX_SHADER, &vs), (glow::FRAGMENT_SHADER, &fs)] {
            let s = gl.create_shader(kind).unwrap();
            gl.shader_source(s, text);
            gl.compile_shader(s);
            gl.attach_shader(program, s);
            shaders.push(s);
        }
        gl.link_program(program);
        let returned = ms(t.elapsed());
        let pending_at_return = !gl.get_program_completion_status(program);
        while !gl.get_program_completion_status(program) {
            std::thread::yield_now();
        }
        let complete = ms(t.elapsed());
        assert!(gl.get_program_link_status(program));
        for s in shaders {
            gl.delete_shader(s);
        }
        gl.delete_program(program);
        format!(
            "{returned:.1} / {complete:.1}{}",
            if pending_at_return {
                " (pending at return)"
            } else {
                " (complete at return)"
            }
        )
    }
}

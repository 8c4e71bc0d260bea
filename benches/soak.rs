//! The soak: 1000 saves through the reload pipeline, with the resources the
//! process holds sampled as it goes. Nothing may grow with the number of
//! saves: resident memory settles, and open files, threads and live GL
//! programs stay constant.
//!
//! The driver sandbox is installed, as the binary installs it, so its
//! child and pipes are part of what must stay constant.
//!
//! Each save alternates a valid variant of the flat preset's fragment
//! shader with a broken one (a refused save must leak nothing either),
//! written in place, and waits for the pipeline's answer and a frame.
//!
//! Run: `cargo bench --bench soak` (`SOAK_SAVES=n` for another count).
//! It prints a Markdown table; docs/RELIABILITY.md quotes it.

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;
use std::time::{Duration, Instant};

use glow::HasContext;

use shadelab::gl::{Framebuffer, TextureFormat};
use shadelab::glsl::source::FsLoader;
use shadelab::lab::{Applied, ReloadOptions, ReloadPipeline};
use shadelab::platform::driver_sandbox::{self, DriverSandbox};
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::preset::Preset;
use shadelab::render::Renderer;

mod support;

const SIZE: u32 = 128;

/// What the process holds at one moment.
#[derive(Debug, Clone, Copy)]
struct Held {
    rss_kib: u64,
    fds: usize,
    threads: usize,
    programs: usize,
}

fn held(gl: &glow::Context, highest_name: u32) -> Held {
    let status = fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|v| v.split_whitespace().next()?.parse().ok())
            .unwrap_or(0)
    };
    let count = |dir: &str| fs::read_dir(dir).map_or(0, |d| d.count());
    // GL names are small integers handed out in order: probe them all.
    let programs = (1..=highest_name)
        .filter(|&n| unsafe {
            gl.is_program(glow::NativeProgram(std::num::NonZeroU32::new(n).unwrap()))
        })
        .count();
    Held {
        rss_kib: field("VmRSS:"),
        fds: count("/proc/self/fd"),
        threads: field("Threads:") as usize,
        programs,
    }
}

fn main() {
    // SAFETY: set before any context exists, on the only thread.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let saves = support::env_count("SOAK_SAVES", 1000);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    support::copy_dir(&root.join("shaders"), &dir.path().join("shaders"));
    support::copy_dir(&root.join("presets"), &dir.path().join("presets"));
    let frag = dir.path().join("shaders/flat.frag");
    let original = fs::read_to_string(&frag).unwrap();
    let good = |i: usize| format!("{original}\n// save {i}\n");
    let broken = |i: usize| format!("{original}\nfloat broken{i} = ;\n");

    // As the binary does: every save is compiled in the driver sandbox first.
    driver_sandbox::install(DriverSandbox::new(env!("CARGO_BIN_EXE_shadelab")));
    let gl = HeadlessGl::new(Profile::Core).expect("a headless GL context");
    let glc = gl.gl().clone();
    let preset = Preset::load(dir.path().join("presets/flat.toml")).unwrap();
    let mut renderer = Renderer::new(&glc, &preset, BTreeMap::new(), &mut FsLoader).unwrap();
    let target = Framebuffer::color_depth(&glc, SIZE, SIZE, TextureFormat::Rgba8).unwrap();
    let mut pipeline = ReloadPipeline::new(
        &renderer,
        &preset,
        ReloadOptions::default(),
        Box::new(|| {}),
    )
    .unwrap();
    let frame = |r: &mut Renderer| {
        r.render(Some(&target), SIZE, SIZE);
        unsafe { glc.finish() };
    };
    frame(&mut renderer);
    // Room for every name the run could reach without leaking.
    let highest = 4096;
    let mut samples = vec![(0, held(&glc, highest))];
    let mut missed = 0;
    let started = Instant::now();
    for i in 1..=saves {
        let text = if i % 2 == 0 { good(i) } else { broken(i) };
        fs::write(&frag, &text).unwrap();
        let deadline = Instant::now() + Duration::from_secs(10);
        let mut answered = false;
        while !answered && Instant::now() < deadline {
            if pipeline.wait(deadline.saturating_duration_since(Instant::now())) {
                let applied = pipeline.apply(&mut renderer, &glc);
                answered = applied
                    .iter()
                    .any(|a| matches!(a, Applied::Swapped { .. } | Applied::Kept { .. }));
            }
        }
        missed += usize::from(!answered);
        frame(&mut renderer);
        if i % (saves / 10).max(1) == 0 {
            samples.push((i, held(&glc, highest)));
        }
    }
    println!(
        "\n## Soak: {saves} saves of flat.frag (valid and broken in turn), {} / {}, {:.1} s\n",
        gl.renderer(),
        gl.version(),
        started.elapsed().as_secs_f64()
    );
    println!("missed saves: {missed}\n");
    println!("| saves | RSS (MiB) | open fds | threads | live GL programs |");
    println!("|---:|---:|---:|---:|---:|");
    for (i, h) in &samples {
        println!(
            "| {i} | {:.1} | {} | {} | {} |",
            h.rss_kib as f64 / 1024.0,
            h.fds,
            h.threads,
            h.programs
        );
    }
    let s = pipeline.stats();
    println!(
        "\npipeline: {} changes, {} prepares ({} refused), {} swaps",
        s.changes, s.prepares, s.prepare_errors, s.swaps
    );
}

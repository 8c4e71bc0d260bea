//! Save → picture latency of the reload pipeline, against its floor.
//!
//! 200 saves of the PBR fragment shader (the shipped `pbr` preset: sky +
//! 7×7 sphere grid, drawn headless at 640×360), alternating two valid
//! variants. Each save is made by a real writer process, alternating an
//! atomic rename (`sh -c 'cp variant tmp && mv tmp pbr.frag'`) and an
//! in-place write (`cp variant pbr.frag`). Measured per save: from just
//! before the writer is spawned to the end of the first frame drawn with
//! the new program (`glFinish`), and each step between.
//!
//! The floor, in the same run, next to each save (before it for half the
//! saves, after it for the other half): the same content through `prepare`
//! + `link` + one frame, with no watcher, no threads and no writer. Ratio goal: pipeline p50 ≤ floor p50 + 5 ms.
//!
//! The reloads link on the linker's thread (a context shared with the
//! frame thread's), as the workbench does.
//!
//! Then the frame loop during saves: for the PBR and Blinn-Phong presets
//! at 640×360 and 1280×720, a loop that draws without pause (each
//! iteration: `apply` what is ready, render, `glFinish`) while real writer
//! processes save the forward pass's fragment shader, one save at a time.
//! Two ways of linking take turns save by save (so that both see the same
//! machine load), each with its own copy of the files, renderer and
//! pipeline: the GL thread compiling and linking (as before the link
//! thread), and the link thread. Reported per way: the steady frame (the
//! one after each first new frame), the frames while a save is in flight,
//! the frame that swaps the program in and draws it first, the worst
//! frame, and save → first new frame.
//!
//! Run: `cargo bench --bench reload` (`RELOAD_SAVES=n` for fewer saves,
//! `FRAME_LOOP_SAVES=n` for the frame loop's, `RELOAD_ONLY=frame-loop` or
//! `latency` for one half). It prints Markdown tables; docs/BENCHMARKS.md
//! quotes them.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

use glow::HasContext;

use shadelab::gl::{Framebuffer, TextureFormat};
use shadelab::glsl::source::{FsLoader, SourceLoader};
use shadelab::lab::{Applied, Linker, ReloadOptions, ReloadPipeline, Timings, content_hash};
use shadelab::platform::driver_sandbox::{DriverSandbox, Job};
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::preset::Preset;
use shadelab::render::Renderer;
use shadelab::render::program;
use shadelab::stage::Stage;

mod support;

const WIDTH: u32 = 640;
const HEIGHT: u32 = 360;
const WARM_UP: usize = 4;

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1000.0
}

/// Nearest-rank percentile of sorted samples.
fn pct(sorted: &[f64], p: f64) -> f64 {
    let rank = ((p / 100.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

struct Row {
    name: &'static str,
    samples: Vec<f64>,
}

fn row(name: &'static str, mut samples: Vec<f64>) -> Row {
    samples.sort_by(f64::total_cmp);
    Row { name, samples }
}

fn print_table(rows: &[Row]) {
    println!("| step | p50 ms | p95 ms | p99 ms | mean ms |");
    println!("| --- | --- | --- | --- | --- |");
    for r in rows {
        let s = &r.samples;
        let mean = s.iter().sum::<f64>() / s.len() as f64;
        println!(
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} |",
            r.name,
            pct(s, 50.0),
            pct(s, 95.0),
            pct(s, 99.0),
            mean
        );
    }
}

/// The writer process for save `i`: odd saves rename into place, even
/// ones write in place.
fn spawn_writer(i: usize, variant: &Path, tmp: &Path, target: &Path) -> Child {
    if i % 2 == 1 {
        Command::new("sh")
            .arg("-c")
            .arg("cp \"$1\" \"$2\" && mv -f \"$2\" \"$3\"")
            .arg("sh")
            .args([variant, tmp, target])
            .spawn()
            .expect("sh")
    } else {
        Command::new("cp")
            .args([variant, target])
            .spawn()
            .expect("cp")
    }
}

/// One file from memory, the rest from disk.
struct Overlay<'a> {
    path: &'a Path,
    text: &'a str,
}

impl SourceLoader for Overlay<'_> {
    fn load(&mut self, path: &Path) -> std::io::Result<String> {
        if path == self.path {
            Ok(self.text.to_string())
        } else {
            fs::read_to_string(path)
        }
    }
}

struct Sample {
    start: Instant,
    exited: Instant,
    timings: Timings,
    rename: bool,
}

fn main() {
    // SAFETY: set before any context exists, on the only thread.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let only = std::env::var("RELOAD_ONLY").unwrap_or_default();
    if only != "frame-loop" {
        latency();
    }
    if only != "latency" {
        frame_loops();
    }
}

fn latency() {
    let saves = support::env_count("RELOAD_SAVES", 200);

    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    support::copy_dir(&root.join("shaders"), &dir.path().join("shaders"));
    support::copy_dir(&root.join("presets"), &dir.path().join("presets"));
    let frag = dir.path().join("shaders/pbr.frag");
    let tmp = dir.path().join("shaders/.pbr.frag.tmp");
    let original = fs::read_to_string(&frag).unwrap();
    let line = "    vec3 ambient = vec3(ambientLevel) * albedo * occlusion;\n";
    assert!(original.contains(line));
    let variants: Vec<(PathBuf, u64, String)> = [("a", "1.0"), ("b", "0.98")]
        .iter()
        .map(|(name, k)| {
            let text = original.replace(
                line,
                &format!(
                    "    // variant {name}\n    vec3 ambient = vec3(ambientLevel) * albedo * occlusion * {k};\n"
                ),
            );
            let path = dir.path().join(format!("variant_{name}.frag"));
            fs::write(&path, &text).unwrap();
            (path, content_hash(text.as_bytes()), text)
        })
        .collect();

    let gl = HeadlessGl::new(Profile::Core).expect("a headless GL context");
    let glc = gl.gl().clone();
    let preset = Preset::load(dir.path().join("presets/pbr.toml")).unwrap();
    let mut renderer = Renderer::new(&glc, &preset, BTreeMap::new(), &mut FsLoader).unwrap();
    let target = Framebuffer::color_depth(&glc, WIDTH, HEIGHT, TextureFormat::Rgba8).unwrap();
    let pass = (0..renderer.pass_count())
        .find(|&i| renderer.pass_info(i).2 == frag)
        .expect("the PBR pass");
    let (_, vertex, _) = renderer.pass_info(pass);
    let vertex = vertex.to_path_buf();
    let frame = |renderer: &mut Renderer| {
        renderer.render(Some(&target), WIDTH, HEIGHT);
        unsafe { glc.finish() };
    };
    frame(&mut renderer);

    let linker = Linker::new(gl.shared_context().unwrap()).unwrap();
    let mut pipeline = ReloadPipeline::new_linking(
        &renderer,
        &preset,
        ReloadOptions::default(),
        Some(linker.handle()),
        Box::new(|| {}),
    )
    .unwrap();

    let mut samples: Vec<Sample> = Vec::new();
    let mut floor: Vec<f64> = Vec::new();
    let mut floor_steps: Vec<[f64; 3]> = Vec::new();
    let mut missed = 0;
    for i in 0..saves + WARM_UP {
        let (variant, hash, text) = &variants[i % 2];
        // The floor: the same content, straight through, on this thread.
        // Half the saves measure it first, so neither side gains from order.
        let mut run_floor = |renderer: &mut Renderer| {
            let mut loader = Overlay { path: &frag, text };
            let t0 = Instant::now();
            let prepared = program::prepare(&vertex, &frag, &mut loader).unwrap();
            let t1 = Instant::now();
            let linked = program::link(&glc, prepared).unwrap();
            let t2 = Instant::now();
            drop(renderer.swap_program(pass, linked));
            frame(renderer);
            let t3 = Instant::now();
            if i >= WARM_UP {
                floor.push(ms(t3 - t0));
                floor_steps.push([ms(t1 - t0), ms(t2 - t1), ms(t3 - t2)]);
            }
        };
        let floor_first = i % 4 >= 2;
        if floor_first {
            run_floor(&mut renderer);
        }

        let start = Instant::now();
        let mut child = spawn_writer(i, variant, &tmp, &frag);
        // Its exit time, without blocking this thread.
        let exit = std::thread::spawn(move || {
            child.wait().unwrap();
            Instant::now()
        });
        let deadline = start + Duration::from_secs(10);
        let mut done = None;
        while done.is_none() && Instant::now() < deadline {
            if !pipeline.wait(deadline.saturating_duration_since(Instant::now())) {
                continue;
            }
            let applied = pipeline.apply(&mut renderer, &glc);
            if applied.iter().any(Applied::is_swap) {
                frame(&mut renderer);
                let finished = pipeline.mark_first_frame(Instant::now());
                done = finished.into_iter().find(|(p, _)| *p == pass);
            }
            for a in &applied {
                if let Applied::Kept { diagnostics, .. } = a {
                    panic!("save {i} refused: {diagnostics:?}");
                }
                if let Applied::Swapped { hash: h, .. } = a {
                    assert_eq!(h, hash, "save {i}: an unexpected content");
                }
            }
        }
        let exited = exit.join().unwrap();
        if !floor_first {
            run_floor(&mut renderer);
        }
        match done {
            Some((_, timings)) if i >= WARM_UP => samples.push(Sample {
                start,
                exited,
                timings,
                rename: i % 2 == 1,
            }),
            Some(_) => {}
            None => {
                missed += 1;
                if i >= WARM_UP {
                    floor.pop();
                    floor_steps.pop();
                }
            }
        }
    }

    let info = format!("{} / {}", gl.renderer(), gl.version());
    println!(
        "\n## Reload latency: {} saves of pbr.frag, {WIDTH}×{HEIGHT}, {info}\n",
        samples.len()
    );
    println!("missed saves: {missed}\n");
    let t = |f: &dyn Fn(&Sample) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
    let total = row(
        "**save → first frame**",
        t(&|s| ms(s.timings.first_frame.unwrap() - s.start)),
    );
    let rows = vec![
        row(
            "event (writer spawn → first event)",
            t(&|s| ms(s.timings.first_event - s.start)),
        ),
        row(
            "writer process (spawn → exit)",
            t(&|s| ms(s.exited - s.start)),
        ),
        row("read (first event → bytes)", t(&|s| ms(s.timings.read()))),
        row("queue (→ worker)", t(&|s| ms(s.timings.to_worker()))),
        row("validate (prepare)", t(&|s| ms(s.timings.prepare()))),
        row(
            "compile + link (linker thread)",
            t(&|s| ms(s.timings.link().unwrap())),
        ),
        row("wait (→ GL thread)", t(&|s| ms(s.timings.to_gl().unwrap()))),
        row(
            "first frame (render + glFinish)",
            t(&|s| ms(s.timings.frame().unwrap())),
        ),
    ];
    let floor_row = row("**floor: prepare + link + frame**", floor.clone());
    let floor_rows = vec![
        row("floor: prepare", floor_steps.iter().map(|s| s[0]).collect()),
        row(
            "floor: compile + link",
            floor_steps.iter().map(|s| s[1]).collect(),
        ),
        row("floor: frame", floor_steps.iter().map(|s| s[2]).collect()),
    ];
    let by_style = |rename: bool| {
        samples
            .iter()
            .filter(|s| s.rename == rename)
            .map(|s| ms(s.timings.first_frame.unwrap() - s.start))
            .collect::<Vec<f64>>()
    };
    let paired = row(
        "pipeline − floor, same save (paired)",
        samples
            .iter()
            .zip(&floor)
            .map(|(s, f)| ms(s.timings.first_frame.unwrap() - s.start) - f)
            .collect(),
    );
    let from_event = row(
        "first event → first frame",
        t(&|s| ms(s.timings.total().unwrap())),
    );
    let event_by_style = |rename: bool| {
        samples
            .iter()
            .filter(|s| s.rename == rename)
            .map(|s| ms(s.timings.first_event - s.start))
            .collect::<Vec<f64>>()
    };
    let renames = row("save → first frame, rename saves", by_style(true));
    let in_place = row("save → first frame, in-place saves", by_style(false));
    let (p50, f50) = (pct(&total.samples, 50.0), pct(&floor_row.samples, 50.0));
    let mut all = vec![total];
    all.extend(rows);
    all.push(floor_row);
    all.extend(floor_rows);
    all.push(paired);
    all.push(from_event);
    all.push(renames);
    all.push(in_place);
    all.push(row(
        "event, rename saves (sh + cp + mv)",
        event_by_style(true),
    ));
    all.push(row("event, in-place saves (cp)", event_by_style(false)));
    print_table(&all);
    println!(
        "\np50: {p50:.2} ms against a floor of {f50:.2} ms: +{:.2} ms, ratio {:.3} (goal: ≤ floor + 5 ms)",
        p50 - f50,
        p50 / f50
    );
    let s = pipeline.stats();
    println!(
        "pipeline stats: {} changes, {} prepares, {} links, {} swaps, {} superseded",
        s.changes, s.prepares, s.links, s.swaps, s.superseded
    );

    // What the driver sandbox adds to each save: the binary installs one,
    // and `prepare` (on the reload worker, off the frame thread) has the
    // child compile and link both stages before the GL thread sees them.
    let mut sandbox = DriverSandbox::new(env!("CARGO_BIN_EXE_shadelab"));
    let vertex_text = shadelab::glsl::source::expand(&vertex, &mut FsLoader)
        .unwrap()
        .text;
    let mut child = Vec::new();
    for i in 0..saves.min(100) + WARM_UP {
        let (_, _, text) = &variants[i % 2];
        let job = Job {
            compatibility: false,
            stages: vec![
                (Stage::Vertex, vertex_text.clone()),
                (Stage::Fragment, expand(&frag, text)),
            ],
            link: true,
        };
        let t0 = Instant::now();
        let verdict = sandbox.judge(&job).expect("the sandbox compiles");
        assert!(!verdict.failed(), "{verdict:?}");
        if i >= WARM_UP {
            child.push(ms(t0.elapsed()));
        }
    }
    println!();
    print_table(&[row(
        "driver sandbox: compile + link in the child, per save (on the worker)",
        child,
    )]);
}

/// The fragment shader with its includes, as the sandbox is given it.
fn expand(frag: &Path, text: &str) -> String {
    let mut loader = Overlay { path: frag, text };
    shadelab::glsl::source::expand(frag, &mut loader)
        .unwrap()
        .text
}

/// Frame-loop figures of one way of linking, for one preset and size.
#[derive(Default)]
struct Loop {
    /// The frame after each first new frame (back to steady).
    steady: Vec<f64>,
    /// Frames while a save was in flight (writer spawned, not swapped yet).
    in_flight: Vec<f64>,
    /// The frame that swapped the new program in and drew it first.
    swap: Vec<f64>,
    /// Every frame of the run.
    all: Vec<f64>,
    latency: Vec<f64>,
    missed: usize,
}

fn frame_loops() {
    let saves = support::env_count("FRAME_LOOP_SAVES", support::env_count("RELOAD_SAVES", 200));
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let gl = HeadlessGl::new(Profile::Core).expect("a headless GL context");
    let linker = Linker::new(gl.shared_context().unwrap()).unwrap();
    println!(
        "\n## The frame loop during {saves} saves per way of linking, {} / {}\n",
        gl.renderer(),
        gl.version()
    );
    println!(
        "| preset, size | compile + link on | steady frame | frames while a save is in flight: p50 / p95 / worst | the swap frame: p50 / p95 | all frames: p95 / worst | worst / steady | save → first new frame p50 (p95) | missed |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for (name, width, height) in [
        ("pbr", 640, 360),
        ("pbr", 1280, 720),
        ("blinn_phong", 640, 360),
        ("blinn_phong", 1280, 720),
    ] {
        let loops = frame_loop(&gl, root, name, width, height, saves, linker.handle());
        for (l, on) in loops.iter().zip(["frame thread", "link thread"]) {
            let sorted = |v: &[f64]| {
                let mut v = v.to_vec();
                v.sort_by(f64::total_cmp);
                v
            };
            let (steady, in_flight, swap, all, latency) = (
                sorted(&l.steady),
                sorted(&l.in_flight),
                sorted(&l.swap),
                sorted(&l.all),
                sorted(&l.latency),
            );
            let steady = pct(&steady, 50.0);
            let worst = *all.last().unwrap();
            println!(
                "| {name} {width}×{height} | {on} | {steady:.2} | {:.2} / {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {worst:.2} | {:.2}× | {:.2} ({:.2}) | {} |",
                pct(&in_flight, 50.0),
                pct(&in_flight, 95.0),
                in_flight.last().unwrap(),
                pct(&swap, 50.0),
                pct(&swap, 95.0),
                pct(&all, 95.0),
                worst / steady,
                pct(&latency, 50.0),
                pct(&latency, 95.0),
                l.missed
            );
        }
    }
    println!(
        "\nms; every frame is apply + render + glFinish; the two ways take turns save by save, so that both see the same load"
    );
}

/// The forward pass's fragment shader with a constant before `main`.
fn loop_variant(original: &str, k: &str) -> String {
    let at = original.find("void main()").expect("a main function");
    let mut text = original.to_string();
    text.insert_str(
        at,
        &format!("// variant {k}\nconst float shadelabVariant = {k};\n"),
    );
    text
}

/// One way of linking: its own copy of the files, renderer and pipeline.
struct Way {
    pipeline: ReloadPipeline,
    renderer: Renderer,
    frag: PathBuf,
    tmp: PathBuf,
    variants: Vec<(PathBuf, u64)>,
    _dir: tempfile::TempDir,
}

fn way(
    gl: &HeadlessGl,
    root: &Path,
    name: &str,
    linker: Option<shadelab::lab::LinkerHandle>,
) -> Way {
    let glc = gl.gl().clone();
    let dir = tempfile::tempdir().unwrap();
    support::copy_dir(&root.join("shaders"), &dir.path().join("shaders"));
    support::copy_dir(&root.join("presets"), &dir.path().join("presets"));
    let preset = Preset::load(dir.path().join(format!("presets/{name}.toml"))).unwrap();
    let renderer = Renderer::new(&glc, &preset, BTreeMap::new(), &mut FsLoader).unwrap();
    let pass = (0..renderer.pass_count())
        .find(|&i| renderer.pass_info(i).0 == shadelab::preset::PassKind::Forward)
        .expect("a forward pass");
    let frag = renderer.pass_info(pass).2.to_path_buf();
    let tmp = frag.with_extension("frag.tmp");
    let original = fs::read_to_string(&frag).unwrap();
    let variants = ["1.0", "2.0"]
        .iter()
        .enumerate()
        .map(|(i, k)| {
            let text = loop_variant(&original, k);
            let path = dir.path().join(format!("variant_{i}.frag"));
            fs::write(&path, &text).unwrap();
            (path, content_hash(text.as_bytes()))
        })
        .collect();
    let pipeline = ReloadPipeline::new_linking(
        &renderer,
        &preset,
        ReloadOptions::default(),
        linker,
        Box::new(|| {}),
    )
    .unwrap();
    Way {
        pipeline,
        renderer,
        frag,
        tmp,
        variants,
        _dir: dir,
    }
}

/// Saves `saves` times per way, the two ways taking turns: the frame
/// thread linking (`[0]`), then the link thread (`[1]`).
fn frame_loop(
    gl: &HeadlessGl,
    root: &Path,
    name: &str,
    width: u32,
    height: u32,
    saves: usize,
    linker: shadelab::lab::LinkerHandle,
) -> [Loop; 2] {
    let glc = gl.gl().clone();
    let target = Framebuffer::color_depth(&glc, width, height, TextureFormat::Rgba8).unwrap();
    let mut ways = [way(gl, root, name, None), way(gl, root, name, Some(linker))];
    let mut loops = [Loop::default(), Loop::default()];
    let mut exits = Vec::new();
    for i in 0..2 * (saves + WARM_UP) {
        let which = i % 2;
        let w = &mut ways[which];
        let counted = i >= 2 * WARM_UP;
        let frame = |renderer: &mut Renderer| {
            renderer.render(Some(&target), width, height);
            unsafe { glc.finish() };
        };
        // Two frames first: the way's renderer is steady again.
        for _ in 0..2 {
            w.pipeline.apply(&mut w.renderer, &glc);
            frame(&mut w.renderer);
        }
        let (variant, hash) = &w.variants[(i / 2) % 2];
        let start = Instant::now();
        let mut child = spawn_writer(i / 2, variant, &w.tmp, &w.frag);
        exits.push(std::thread::spawn(move || child.wait().unwrap()));
        let l = &mut loops[which];
        let mut swapped = false;
        while !swapped {
            let t = Instant::now();
            let applied = w.pipeline.apply(&mut w.renderer, &glc);
            frame(&mut w.renderer);
            let end = Instant::now();
            w.pipeline.mark_first_frame(end);
            for a in &applied {
                match a {
                    Applied::Swapped { hash: h, .. } => {
                        assert_eq!(h, hash, "an unexpected content");
                        swapped = true;
                    }
                    Applied::Kept { diagnostics, .. } => {
                        panic!("a save refused: {diagnostics:?}")
                    }
                    Applied::Resource { .. } => {}
                }
            }
            if counted {
                l.all.push(ms(end - t));
                if swapped {
                    l.swap.push(ms(end - t));
                    l.latency.push(ms(end - start));
                } else {
                    l.in_flight.push(ms(end - t));
                }
            }
            if !swapped && start.elapsed() > Duration::from_secs(10) {
                l.missed += 1;
                break;
            }
        }
        // The frame after: steady again.
        let t = Instant::now();
        w.pipeline.apply(&mut w.renderer, &glc);
        frame(&mut w.renderer);
        if counted {
            l.steady.push(ms(t.elapsed()));
            l.all.push(ms(t.elapsed()));
        }
    }
    for e in exits {
        e.join().unwrap();
    }
    loops
}

//! The reload pipeline end to end, headless: real files in a temporary
//! folder, a real watcher, programs linked by Mesa, pixels read back.

#[path = "support/scratch.rs"]
mod scratch;

use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use shadelab::gl::{Framebuffer, TextureFormat};
use shadelab::glsl::source::FsLoader;
use shadelab::lab::{
    Applied, Linker, ReloadOptions, ReloadPipeline, Stats, Step, UniformState, UniformStore,
    WatchOptions, content_hash, preset_key,
};
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::preset::Preset;
use shadelab::render::Renderer;

const SIZE: u32 = 64;
/// How long to wait for a reload on a loaded machine.
const PATIENCE: Duration = Duration::from_secs(60);

// One GL test at a time: llvmpipe on two cores, and timing-sensitive counts.
static SERIAL: Mutex<()> = Mutex::new(());

fn gl() -> HeadlessGl {
    // SAFETY: set before any context exists; tests of this file run one at a time.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    HeadlessGl::new(Profile::Core).expect("a headless GL context")
}

/// A temporary folder with a copy of the shipped shaders and `presets/`.
fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    scratch::copy_dir(&root.join("shaders"), &dir.path().join("shaders"));
    fs::create_dir_all(dir.path().join("presets")).unwrap();
    dir
}

const SPHERE: &str = "[camera]\ndistance = 4\n\
    [[object]]\nshape = \"sphere\"\nradius = 1\nsegments = 32\nrings = 16\n";

fn write_preset(dir: &Path, name: &str, passes: &str) -> PathBuf {
    let path = dir.join("presets").join(format!("{name}.toml"));
    fs::write(&path, format!("name = \"{name}\"\n{passes}\n{SPHERE}")).unwrap();
    path
}

const FLAT: &str = "[[pass]]\nkind = \"forward\"\nvertex = \"../shaders/common.vert\"\nfragment = \"../shaders/flat.frag\"\n";

// Fields drop in order: GL objects before the context.
struct Lab {
    pipeline: ReloadPipeline,
    /// Links off the frame thread, as the workbench does (`None`: the
    /// frame thread links). Held for the pipeline's sake.
    _linker: Option<Linker>,
    renderer: Renderer,
    target: Framebuffer,
    preset: Preset,
    gl: HeadlessGl,
}

impl Lab {
    /// Links on a linker thread, as the workbench does.
    fn new(preset_path: &Path, watch: WatchOptions) -> Lab {
        let gl = gl();
        let linker = Linker::new(gl.shared_context().unwrap()).unwrap();
        Lab::with(gl, preset_path, watch, Some(linker))
    }

    /// Links on the frame thread (no shared context).
    fn on_frame_thread(preset_path: &Path, watch: WatchOptions) -> Lab {
        Lab::with(gl(), preset_path, watch, None)
    }

    fn with(
        gl: HeadlessGl,
        preset_path: &Path,
        watch: WatchOptions,
        linker: Option<Linker>,
    ) -> Lab {
        let preset = Preset::load(preset_path).unwrap_or_else(|e| panic!("{e}"));
        let renderer = Renderer::new(gl.gl(), &preset, BTreeMap::new(), &mut FsLoader)
            .unwrap_or_else(|e| panic!("{e}"));
        let target = Framebuffer::color_depth(gl.gl(), SIZE, SIZE, TextureFormat::Rgba8).unwrap();
        let pipeline = ReloadPipeline::new_linking(
            &renderer,
            &preset,
            ReloadOptions { watch },
            linker.as_ref().map(Linker::handle),
            Box::new(|| {}),
        )
        .unwrap();
        Lab {
            _linker: linker,
            gl,
            renderer,
            target,
            pipeline,
            preset,
        }
    }

    /// Renders a frame and returns the centre pixel (on the sphere).
    fn centre(&mut self) -> [u8; 4] {
        self.renderer.render(Some(&self.target), SIZE, SIZE);
        let rgba = self.target.read_rgba8();
        let i = ((SIZE / 2 * SIZE + SIZE / 2) * 4) as usize;
        rgba[i..i + 4].try_into().unwrap()
    }

    /// Applies results until `done` says enough, rendering a frame after
    /// each swap; everything applied, in order.
    fn until(&mut self, mut done: impl FnMut(&[Applied]) -> bool) -> Vec<Applied> {
        let start = Instant::now();
        let mut all = Vec::new();
        while !done(&all) {
            let left = PATIENCE.saturating_sub(start.elapsed());
            assert!(
                !left.is_zero(),
                "timed out; applied so far: {all:#?}\nstats: {:?}",
                self.pipeline.stats()
            );
            if self.pipeline.wait(left) {
                let gl = self.gl.gl().clone();
                let applied = self.pipeline.apply(&mut self.renderer, &gl);
                if applied.iter().any(Applied::is_swap) {
                    self.centre();
                    self.pipeline.mark_first_frame(Instant::now());
                }
                all.extend(applied);
            }
        }
        all
    }

    /// Applies whatever arrives within `window`.
    fn drain_for(&mut self, window: Duration) -> Vec<Applied> {
        let end = Instant::now() + window;
        let mut all = Vec::new();
        loop {
            let left = end.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return all;
            }
            if self.pipeline.wait(left) {
                let gl = self.gl.gl().clone();
                all.extend(self.pipeline.apply(&mut self.renderer, &gl));
            }
        }
    }
}

fn swapped_with(applied: &[Applied], want: u64) -> bool {
    applied
        .iter()
        .any(|a| matches!(a, Applied::Swapped { hash, .. } if *hash == want))
}

fn kept(applied: &[Applied]) -> bool {
    applied.iter().any(|a| matches!(a, Applied::Kept { .. }))
}

fn flat_with(body: &str) -> String {
    let original =
        fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/flat.frag"))
            .unwrap();
    original.replace("    fragColor = vec4(linearToSrgb(color), 1.0);\n", body)
}

fn constant(rgb: [f32; 3], note: &str) -> String {
    flat_with(&format!(
        "    fragColor = vec4({:.1}, {:.1}, {:.1}, 1.0); // {note}\n",
        rgb[0], rgb[1], rgb[2]
    ))
}

fn delta(after: Stats, before: Stats) -> [u64; 4] {
    [
        after.changes - before.changes,
        after.prepares - before.prepares,
        after.links - before.links,
        after.swaps - before.swaps,
    ]
}

#[test]
fn edits_reach_the_picture_and_broken_saves_keep_it() {
    edits_and_broken_saves(Lab::new);
}

#[test]
fn edits_reach_the_picture_and_broken_saves_keep_it_linking_on_the_frame_thread() {
    edits_and_broken_saves(Lab::on_frame_thread);
}

fn edits_and_broken_saves(lab: fn(&Path, WatchOptions) -> Lab) {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let preset = write_preset(dir.path(), "flat", FLAT);
    let frag = dir.path().join("shaders/flat.frag");
    let mut lab = lab(&preset, WatchOptions::default());
    let lit = lab.centre();
    assert_ne!(lit, [51, 102, 153, 255]);

    // (1) An edit brings the new program.
    let blue = constant([0.2, 0.4, 0.6], "blue");
    fs::write(&frag, &blue).unwrap();
    let applied = lab.until(|a| swapped_with(a, content_hash(blue.as_bytes())));
    assert_eq!(applied.len(), 1, "{applied:#?}");
    assert_eq!(lab.centre(), [51, 102, 153, 255]);
    let status = lab.pipeline.status(0);
    assert!(status.current);
    assert_eq!(status.reloads, 1);
    let t = status.last.expect("timings after the first frame");
    assert!(t.total().unwrap() >= t.link().unwrap());

    // (2) A broken save: diagnostics at the user's line, the old program runs on.
    let bad_line = "    vec3 color = albedo * radiance * nDotL;";
    let broken = blue.replace(
        bad_line,
        "    vec3 color = albedo * radiance * nDotL * missingThing;",
    );
    let line = 1 + broken
        .lines()
        .position(|l| l.contains("missingThing"))
        .unwrap() as u32;
    fs::write(&frag, &broken).unwrap();
    let applied = lab.until(kept);
    let Some(Applied::Kept {
        step, diagnostics, ..
    }) = applied.last()
    else {
        panic!("{applied:#?}")
    };
    assert_eq!(*step, Step::Validate);
    let error = diagnostics.iter().find(|d| d.is_error()).expect("an error");
    let at = error.location.as_ref().expect("a location");
    assert!(at.file.ends_with("shaders/flat.frag"), "{error}");
    assert_eq!(at.line, line, "{error}");
    assert!(error.message.contains("missingThing"), "{error}");
    let status = lab.pipeline.status(0);
    assert!(!status.current);
    assert!(status.diagnostics.iter().any(|d| d.is_error()));
    assert_eq!(lab.centre(), [51, 102, 153, 255], "the old program runs on");

    // (3) Fixing it recovers.
    let orange = constant([0.6, 0.4, 0.2], "orange");
    fs::write(&frag, &orange).unwrap();
    lab.until(|a| swapped_with(a, content_hash(orange.as_bytes())));
    assert_eq!(lab.centre(), [153, 102, 51, 255]);
    let status = lab.pipeline.status(0);
    assert!(status.current);
    assert!(!status.diagnostics.iter().any(|d| d.is_error()));
    assert_eq!(status.reloads, 2);

    let s = lab.pipeline.stats();
    assert_eq!((s.changes, s.prepares, s.prepare_errors), (3, 3, 1));
    assert_eq!((s.links, s.link_errors, s.swaps), (2, 0, 2));
}

#[test]
fn every_save_style_is_compiled_once() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let preset = write_preset(dir.path(), "flat", FLAT);
    let frag = dir.path().join("shaders/flat.frag");
    let tmp = dir.path().join("shaders/.flat.frag.tmp");
    // Long enough that a stalled writer on a loaded 2-core machine stays inside one burst.
    let quiet = Duration::from_millis(800);
    let mut lab = Lab::new(
        &preset,
        WatchOptions {
            quiet,
            ..WatchOptions::default()
        },
    );
    let mut before = lab.pipeline.stats();
    // Waits for the final contents, then for quiet, and checks the counts.
    let mut expect = |lab: &mut Lab, text: &str, counts: [u64; 4], what: &str| {
        if counts[0] > 0 {
            lab.until(|a| swapped_with(a, content_hash(text.as_bytes())));
        }
        let late = lab.drain_for(quiet * 3);
        assert!(late.is_empty(), "{what}: late results {late:#?}");
        let now = lab.pipeline.stats();
        assert_eq!(delta(now, before), counts, "{what}: {now:?}");
        before = now;
    };

    // vim-style: write a temporary file, rename it over the shader.
    let a = constant([0.2, 0.4, 0.6], "renamed");
    fs::write(&tmp, &a).unwrap();
    fs::rename(&tmp, &frag).unwrap();
    expect(&mut lab, &a, [1, 1, 1, 1], "rename");
    assert_eq!(lab.centre(), [51, 102, 153, 255]);

    // Truncate, pause, write.
    let b = constant([0.6, 0.4, 0.2], "truncated");
    let mut f = fs::OpenOptions::new()
        .write(true)
        .truncate(true)
        .open(&frag)
        .unwrap();
    std::thread::sleep(Duration::from_millis(5));
    f.write_all(b.as_bytes()).unwrap();
    drop(f);
    expect(&mut lab, &b, [1, 1, 1, 1], "truncate + write");

    // Delete, then recreate.
    let c = constant([0.2, 0.6, 0.4], "recreated");
    fs::remove_file(&frag).unwrap();
    std::thread::sleep(Duration::from_millis(5));
    fs::write(&frag, &c).unwrap();
    expect(&mut lab, &c, [1, 1, 1, 1], "delete + recreate");
    assert_eq!(lab.centre(), [51, 153, 102, 255]);

    // The same bytes again: nothing to do.
    fs::write(&frag, &c).unwrap();
    expect(&mut lab, &c, [0, 0, 0, 0], "identical save");

    // 50 saves within a second, each renamed into place (so every read
    // sees a whole file). The first is delivered at once (the file was
    // quiet), the other 49 coalesce into one delivery of the last.
    let last = constant([0.4, 0.2, 0.6], "burst 49");
    for i in 0..50 {
        let text = if i == 49 {
            last.clone()
        } else {
            constant([0.4, 0.2, 0.6], &format!("burst {i}"))
        };
        fs::write(&tmp, &text).unwrap();
        fs::rename(&tmp, &frag).unwrap();
        std::thread::sleep(Duration::from_millis(15));
    }
    expect(&mut lab, &last, [2, 2, 2, 2], "burst");
    assert_eq!(lab.centre(), [102, 51, 153, 255]);
}

#[test]
fn includes_reload_their_dependants_and_the_watch_follows_them() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    // Two programs include brdf.glsl; the sky does not.
    let preset = write_preset(
        dir.path(),
        "two",
        "[[pass]]\nkind = \"sky\"\n\
         [[pass]]\nkind = \"forward\"\nfragment = \"../shaders/pbr.frag\"\n\
         [[pass]]\nkind = \"forward\"\nfragment = \"../shaders/reflection.frag\"\n\
         [environment]\nkind = \"procedural\"\n",
    );
    let shaders = dir.path().join("shaders");
    let canonical = |p: &str| fs::canonicalize(&shaders).unwrap().join(p);
    let mut lab = Lab::new(&preset, WatchOptions::default());
    assert_eq!(lab.renderer.pass_count(), 3);
    let watched = lab.pipeline.watched_files();
    assert!(
        watched.contains(&canonical("include/brdf.glsl")),
        "{watched:?}"
    );
    assert!(watched.contains(&preset_key(&lab.preset).canonicalize().unwrap()));

    let brdf = shaders.join("include/brdf.glsl");
    let edited =
        fs::read_to_string(&brdf).unwrap() + "\n// edited\nfloat unusedHelper() { return 1.0; }\n";
    fs::write(&brdf, &edited).unwrap();
    let hash = content_hash(edited.as_bytes());
    let applied = lab.until(|a| {
        a.iter()
            .filter(|x| swapped_with(std::slice::from_ref(x), hash))
            .count()
            == 2
    });
    let mut passes: Vec<usize> = applied
        .iter()
        .filter_map(|a| match a {
            Applied::Swapped { pass, .. } => Some(*pass),
            _ => None,
        })
        .collect();
    passes.sort();
    assert_eq!(passes, [1, 2]);
    assert!(lab.drain_for(Duration::from_millis(300)).is_empty());
    let s = lab.pipeline.stats();
    assert_eq!((s.changes, s.prepares, s.swaps), (1, 2, 2));
    assert_eq!(lab.pipeline.status(0).reloads, 0);

    // The sky gains an include that does not exist yet: refused, and the
    // missing file is watched, so creating it reloads the sky.
    let sky = shaders.join("sky.frag");
    let sky_text = fs::read_to_string(&sky).unwrap();
    let with_include = sky_text.replace(
        "#include \"include/env.glsl\"\n",
        "#include \"include/env.glsl\"\n#include \"include/later.glsl\"\n",
    );
    assert_ne!(with_include, sky_text);
    fs::write(&sky, &with_include).unwrap();
    let applied = lab.until(kept);
    let Some(Applied::Kept {
        pass: 0,
        diagnostics,
        ..
    }) = applied.last()
    else {
        panic!("{applied:#?}")
    };
    assert!(
        diagnostics[0].message.contains("later.glsl"),
        "{diagnostics:?}"
    );
    assert!(
        lab.pipeline
            .watched_files()
            .contains(&canonical("include/later.glsl"))
    );

    let later = "// created later\nconst float LATER = 1.0;\n";
    fs::write(shaders.join("include/later.glsl"), later).unwrap();
    let applied = lab.until(|a| swapped_with(a, content_hash(later.as_bytes())));
    assert!(matches!(
        applied.last(),
        Some(Applied::Swapped { pass: 0, .. })
    ));
    assert!(lab.pipeline.status(0).current);
    assert!(
        lab.pipeline
            .status(0)
            .files
            .iter()
            .any(|f| f.ends_with("include/later.glsl"))
    );

    // Dropping the include drops the watch.
    fs::write(&sky, &sky_text).unwrap();
    lab.until(|a| swapped_with(a, content_hash(sky_text.as_bytes())));
    assert!(
        !lab.pipeline
            .watched_files()
            .contains(&canonical("include/later.glsl"))
    );

    // The preset file itself is reported for the window to reload.
    let preset_text = fs::read_to_string(&preset).unwrap() + "\n# touched\n";
    fs::write(&preset, &preset_text).unwrap();
    let applied = lab.until(|a| a.iter().any(|x| matches!(x, Applied::Resource { .. })));
    assert!(matches!(
        applied.last(),
        Some(Applied::Resource {
            kind: shadelab::lab::ResourceKind::Preset,
            ..
        })
    ));
}

const TINT: &str = "#version 330 core\n\
    uniform vec3 tint; // @default(0.2, 0.4, 0.6)\n\
    out vec4 fragColor;\n\
    void main() { fragColor = vec4(tint, 1.0); }\n";

#[test]
fn tweaked_values_survive_reloads_failures_and_preset_switches() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let frag = dir.path().join("shaders/tint.frag");
    fs::write(&frag, TINT).unwrap();
    let preset = write_preset(
        dir.path(),
        "tint",
        "[[pass]]\nkind = \"forward\"\nfragment = \"../shaders/tint.frag\"\n",
    );
    let mut lab = Lab::new(&preset, WatchOptions::default());
    let key = preset_key(&lab.preset);
    let mut store = UniformStore::new(&key);
    assert_eq!(lab.centre(), [51, 102, 153, 255], "the @default");

    let controls = store.controls(&lab.renderer);
    let tint = controls.iter().find(|c| c.key.name == "tint").unwrap();
    assert_eq!(tint.key.glsl_type, "vec3");
    assert_eq!(tint.default.as_deref(), Some(&[0.2f32, 0.4, 0.6][..]));
    assert!(!tint.tweaked);

    let ty = shadelab::lab::declared_type(&lab.renderer, "tint").unwrap();
    store.set("tint", ty, vec![0.6, 0.4, 0.2]);
    let reports = store.apply(&mut lab.renderer);
    assert_eq!(reports[0].state, UniformState::Applied);
    assert_eq!(lab.centre(), [153, 102, 51, 255]);

    // A reload: the value stays.
    let reloaded = TINT.replace("void main()", "// reloaded\nvoid main()");
    fs::write(&frag, &reloaded).unwrap();
    lab.until(|a| swapped_with(a, content_hash(reloaded.as_bytes())));
    store.apply(&mut lab.renderer);
    assert_eq!(lab.centre(), [153, 102, 51, 255]);

    // A refused reload: the value and the picture stay.
    fs::write(&frag, TINT.replace("vec4(tint, 1.0)", "vec4(tint, 1.0")).unwrap();
    lab.until(kept);
    assert_eq!(lab.centre(), [153, 102, 51, 255]);
    assert_eq!(store.get("tint", "vec3"), Some(&[0.6f32, 0.4, 0.2][..]));

    // The type changes: kept, not applied, reported.
    let float = TINT
        .replace(
            "uniform vec3 tint; // @default(0.2, 0.4, 0.6)",
            "uniform float tint;",
        )
        .replace("vec4(tint, 1.0)", "vec4(vec3(tint), 1.0)");
    fs::write(&frag, &float).unwrap();
    lab.until(|a| swapped_with(a, content_hash(float.as_bytes())));
    let reports = store.apply(&mut lab.renderer);
    assert_eq!(
        reports[0].state,
        UniformState::TypeMismatch {
            declared: vec!["float".into()]
        }
    );
    assert!(!lab.renderer.overrides().contains_key("tint"));
    assert_eq!(lab.centre(), [0, 0, 0, 255]);

    // Back to vec3: applied again.
    fs::write(&frag, TINT).unwrap();
    lab.until(|a| swapped_with(a, content_hash(TINT.as_bytes())));
    assert_eq!(
        store.apply(&mut lab.renderer)[0].state,
        UniformState::Applied
    );
    assert_eq!(lab.centre(), [153, 102, 51, 255]);

    // Another preset and back, on a new renderer (as a preset switch makes).
    store.select(dir.path().join("presets/other.toml"));
    assert_eq!(store.get("tint", "vec3"), None);
    store.set("tint", "vec3", vec![1.0, 1.0, 1.0]);
    store.select(&key);
    drop(lab.pipeline);
    let mut renderer = Renderer::new(lab.gl.gl(), &lab.preset, BTreeMap::new(), &mut FsLoader)
        .unwrap_or_else(|e| panic!("{e}"));
    store.apply(&mut renderer);
    renderer.render(Some(&lab.target), SIZE, SIZE);
    let rgba = lab.target.read_rgba8();
    let i = ((SIZE / 2 * SIZE + SIZE / 2) * 4) as usize;
    assert_eq!(&rgba[i..i + 4], [153, 102, 51, 255]);

    // A reset goes back to the default.
    assert!(store.reset("tint", "vec3"));
    store.apply(&mut renderer);
    assert!(renderer.overrides().is_empty());
    renderer.render(Some(&lab.target), SIZE, SIZE);
    let rgba = lab.target.read_rgba8();
    assert_eq!(&rgba[i..i + 4], [51, 102, 153, 255]);
}

#[test]
fn starting_on_a_broken_shader_shows_its_error_and_the_fix_reloads() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let preset_path = write_preset(dir.path(), "flat", FLAT);
    let frag = dir.path().join("shaders/flat.frag");
    let broken = constant([0.2, 0.4, 0.6], "blue").replace("1.0); // blue", "1.0) // blue");
    fs::write(&frag, &broken).unwrap();

    let gl = gl();
    let preset = Preset::load(&preset_path).unwrap();
    let (renderer, refused) =
        Renderer::new_keeping_going(gl.gl(), &preset, BTreeMap::new(), &mut FsLoader)
            .expect("a renderer despite the broken shader");
    assert_eq!(refused.len(), 1);
    assert_eq!(refused[0].0, 0);
    let mut pipeline = ReloadPipeline::new(
        &renderer,
        &preset,
        ReloadOptions {
            watch: WatchOptions::default(),
        },
        Box::new(|| {}),
    )
    .unwrap();
    pipeline.refused_at_start(0, refused.into_iter().next().unwrap().1);
    let status = pipeline.status(0);
    assert!(!status.current && status.placeholder);
    let error = status.diagnostics.iter().find(|d| d.is_error()).unwrap();
    assert!(
        error
            .location
            .as_ref()
            .unwrap()
            .file
            .ends_with("shaders/flat.frag")
    );
    let target = Framebuffer::color_depth(gl.gl(), SIZE, SIZE, TextureFormat::Rgba8).unwrap();
    let mut lab = Lab {
        pipeline,
        _linker: None,
        renderer,
        target,
        preset,
        gl,
    };
    // The placeholder's grey, not the user's colour and not the clear colour.
    assert_eq!(lab.centre(), [64, 64, 64, 255]);

    let fixed = constant([0.2, 0.4, 0.6], "blue");
    fs::write(&frag, &fixed).unwrap();
    lab.until(|a| swapped_with(a, content_hash(fixed.as_bytes())));
    assert_eq!(lab.centre(), [51, 102, 153, 255]);
    let status = lab.pipeline.status(0);
    assert!(status.current && !status.placeholder);
}

#[test]
fn the_old_program_keeps_drawing_while_a_slow_compile_is_in_flight() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let preset = write_preset(dir.path(), "flat", FLAT);
    let frag = dir.path().join("shaders/flat.frag");
    let gl = gl();
    // The linker stops before each compile until the test lets it go.
    let (entered_tx, entered) = mpsc::channel();
    let (release, released) = mpsc::channel::<()>();
    let hook = Box::new(move || {
        let _ = entered_tx.send(Instant::now());
        let _ = released.recv_timeout(PATIENCE);
    });
    let linker = Linker::with_hook(gl.shared_context().unwrap(), hook).unwrap();
    let mut lab = Lab::with(gl, &preset, WatchOptions::default(), Some(linker));
    let lit = lab.centre();
    assert_ne!(lit, [0, 0, 0, 0], "the sphere is drawn");

    // A save, held in its compile.
    let blue = constant([0.2, 0.4, 0.6], "blue");
    fs::write(&frag, &blue).unwrap();
    entered
        .recv_timeout(PATIENCE)
        .expect("the save reaches the linker");
    // A second save while the first is in flight: it must come after it.
    let orange = constant([0.6, 0.4, 0.2], "orange");
    fs::write(&frag, &orange).unwrap();
    let gl = lab.gl.gl().clone();
    let mut frames = 0;
    let start = Instant::now();
    // The frame loop goes on, drawing the old program, for a while.
    while start.elapsed() < Duration::from_millis(300) || frames < 5 {
        let applied = lab.pipeline.apply(&mut lab.renderer, &gl);
        assert!(applied.is_empty(), "nothing is ready: {applied:#?}");
        assert_eq!(lab.centre(), lit, "frame {frames}: the old program draws");
        frames += 1;
    }
    assert!(lab.pipeline.status(0).current);
    assert_eq!(lab.pipeline.stats().swaps, 0);

    // Let the first compile go, then the second.
    release.send(()).unwrap();
    release.send(()).unwrap();
    let applied = lab.until(|a| swapped_with(a, content_hash(orange.as_bytes())));
    assert_eq!(lab.centre(), [153, 102, 51, 255], "the last save shows");
    // Blue either showed first or was superseded by orange: never after it.
    let hashes: Vec<u64> = applied
        .iter()
        .filter_map(|a| match a {
            Applied::Swapped { hash, .. } => Some(*hash),
            _ => None,
        })
        .collect();
    assert!(
        hashes
            == [
                content_hash(blue.as_bytes()),
                content_hash(orange.as_bytes())
            ]
            || hashes == [content_hash(orange.as_bytes())],
        "{applied:#?}"
    );
    let s = lab.pipeline.stats();
    assert_eq!((s.changes, s.prepares, s.links), (2, 2, 2), "{s:?}");
    assert_eq!(s.swaps + s.superseded, 2, "{s:?}");
    let t = lab.pipeline.status(0).last.expect("timings");
    assert!(t.linked_on_worker);
    assert!(t.link().unwrap() >= Duration::from_millis(0));
}

#[test]
fn a_link_error_off_the_frame_thread_is_at_the_users_line() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let preset = write_preset(dir.path(), "flat", FLAT);
    let frag = dir.path().join("shaders/flat.frag");
    let mut lab = Lab::new(&preset, WatchOptions::default());
    let lit = lab.centre();
    // Valid alone (naga judges one stage), refused by the driver's link:
    // the vertex shader writes `texCoord` as a vec2.
    let broken = flat_with("    fragColor = vec4(texCoord, 0.0, 1.0);\n")
        .replace("in vec2 texCoord;", "in vec3 texCoord;")
        .replace("vec4(texCoord, 0.0, 1.0)", "vec4(texCoord, 1.0)");
    let line = 1 + broken
        .lines()
        .position(|l| l.contains("in vec3 texCoord"))
        .unwrap() as u32;
    fs::write(&frag, &broken).unwrap();
    let applied = lab.until(kept);
    let Some(Applied::Kept {
        step, diagnostics, ..
    }) = applied.last()
    else {
        panic!("{applied:#?}")
    };
    assert_eq!(*step, Step::Link, "{diagnostics:#?}");
    let error = diagnostics.iter().find(|d| d.is_error()).expect("an error");
    let at = error.location.as_ref().expect("a location");
    assert!(at.file.ends_with("shaders/flat.frag"), "{error}");
    assert_eq!(at.line, line, "{error}");
    assert!(!lab.pipeline.status(0).current);
    assert_eq!(lab.centre(), lit, "the old program runs on");
    let s = lab.pipeline.stats();
    assert_eq!((s.links, s.link_errors, s.swaps), (1, 1, 0));
}

/// GL program names in use, probed one by one (Mesa hands them out in
/// order from 1).
fn live_programs(gl: &glow::Context) -> usize {
    use glow::HasContext;
    (1..=256u32)
        .filter(|&n| unsafe {
            gl.is_program(glow::NativeProgram(std::num::NonZeroU32::new(n).unwrap()))
        })
        .count()
}

#[test]
fn closing_a_pipeline_deletes_the_programs_it_linked_and_never_handed_over() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let preset = write_preset(dir.path(), "flat", FLAT);
    let frag = dir.path().join("shaders/flat.frag");
    let gl = gl();
    let linker = Linker::new(gl.shared_context().unwrap()).unwrap();
    let Lab {
        mut pipeline,
        renderer,
        gl: context,
        _linker: linker,
        ..
    } = Lab::with(gl, &preset, WatchOptions::default(), Some(linker));
    let gl = context.gl().clone();
    let before = live_programs(&gl);

    // A save linked on the link thread and queued, never applied.
    fs::write(&frag, constant([0.2, 0.4, 0.6], "blue")).unwrap();
    let start = Instant::now();
    while !pipeline.wait(Duration::from_millis(100)) {
        assert!(start.elapsed() < PATIENCE, "the save is linked");
    }
    // Its fence: the link is done in the share group.
    unsafe { glow::HasContext::finish(&*gl) };
    assert_eq!(live_programs(&gl), before + 1, "the linked program exists");

    pipeline.close(&gl);
    assert_eq!(live_programs(&gl), before, "and is gone with the pipeline");
    drop((renderer, linker));
}

//! The application layer driven headlessly: a `Workbench` on a headless GL
//! context, scripted UI actions, real saves in a temporary folder (copies
//! of the shipped preset and shaders), results taken in as the window
//! would (wake → `poll`), pixels read back from an offscreen target.

#[path = "support/scratch.rs"]
mod scratch;

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant};

use shadelab::app::{Workbench, WorkbenchOptions};
use shadelab::gl::{Framebuffer, TextureFormat};
use shadelab::lab::Linker;
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::preset::Preset;
use shadelab::ui::{
    ErrorEntry, Health, ProblemKind, SplitView, UiAction, UniformValues, ValueSource,
    WorkbenchModel,
};

const SIZE: u32 = 64;
/// How long to wait for a reload or a load on a loaded machine.
const PATIENCE: Duration = Duration::from_secs(90);

// One GL test at a time: llvmpipe on two cores.
static SERIAL: Mutex<()> = Mutex::new(());

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// A temporary folder with the shipped shaders and `presets/flat.toml`.
fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    scratch::copy_dir(&root().join("shaders"), &dir.path().join("shaders"));
    fs::create_dir_all(dir.path().join("presets")).unwrap();
    fs::copy(
        root().join("presets/flat.toml"),
        dir.path().join("presets/flat.toml"),
    )
    .unwrap();
    dir
}

/// [`workspace`] with the shipped PBR sphere grid as well.
fn pbr_workspace() -> tempfile::TempDir {
    let dir = workspace();
    fs::copy(
        root().join("presets/pbr.toml"),
        dir.path().join("presets/pbr.toml"),
    )
    .unwrap();
    dir
}

fn flat_preset_text() -> String {
    fs::read_to_string(root().join("presets/flat.toml")).unwrap()
}

// Fields drop in order: GL objects before the context.
struct Bench {
    workbench: Workbench,
    target: Framebuffer,
    woken: Receiver<()>,
    gl: HeadlessGl,
}

impl Bench {
    fn open(preset: &Path, configure: impl FnOnce(&mut WorkbenchOptions)) -> Bench {
        // SAFETY: set before any context exists; the tests run one at a time.
        unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
        let gl = HeadlessGl::new(Profile::Core).expect("a headless GL context");
        let preset = Preset::load(preset).unwrap_or_else(|e| panic!("{e}"));
        let mut options = WorkbenchOptions::new(preset);
        options.profiling = false;
        configure(&mut options);
        let (wake, woken) = channel();
        // Reloads link off the frame thread, as in the window.
        let linker = Linker::new(gl.shared_context().unwrap()).unwrap();
        let workbench = Workbench::with_linker(gl.gl(), options, Some(linker), move || {
            let _ = wake.send(());
        })
        .unwrap_or_else(|e| panic!("{e}"));
        let target = Framebuffer::color_depth(gl.gl(), SIZE, SIZE, TextureFormat::Rgba8).unwrap();
        Bench {
            workbench,
            target,
            woken,
            gl,
        }
    }

    /// Takes in results as the window does (wake, then `poll`, then a
    /// frame) until `done` holds.
    fn until(&mut self, what: &str, mut done: impl FnMut(&mut Bench) -> bool) {
        let start = Instant::now();
        loop {
            self.workbench.poll();
            self.frame();
            if done(self) {
                return;
            }
            let left = PATIENCE.saturating_sub(start.elapsed());
            assert!(
                !left.is_zero(),
                "timed out waiting for {what}; problems: {:#?}",
                self.model().problems.entries
            );
            let _ = self
                .woken
                .recv_timeout(left.min(Duration::from_millis(200)));
        }
    }

    /// Until every job started so far has come back.
    fn settle(&mut self) {
        self.until("the loader jobs", |b| b.workbench.jobs_in_flight() == 0);
    }

    fn frame(&mut self) {
        let _ = &self.gl;
        self.workbench
            .render(Some(&self.target), [0, 0, SIZE as i32, SIZE as i32]);
    }

    /// A frame's centre pixel (on the sphere).
    fn centre(&mut self) -> [u8; 4] {
        self.frame();
        let rgba = self.target.read_rgba8();
        let i = ((SIZE / 2 * SIZE + SIZE / 2) * 4) as usize;
        rgba[i..i + 4].try_into().unwrap()
    }

    fn model(&self) -> WorkbenchModel {
        self.workbench.model()
    }

    /// A scene node by name.
    fn node(&self, name: &str) -> usize {
        self.model()
            .scene
            .nodes
            .iter()
            .position(|n| n.name == name)
            .unwrap_or_else(|| panic!("no node {name}"))
    }

    /// The uniform panel of the pass that declares `uniform`.
    fn panel_of(&self, uniform: &str) -> UniformValues {
        self.model()
            .uniforms
            .into_iter()
            .find(|p| p.specs.iter().any(|s| s.name == uniform))
            .unwrap_or_else(|| panic!("no pass declares {uniform}"))
            .values
    }

    /// A frame's pixel at the centre of a node, projected with the camera.
    fn pixel_of(&mut self, node: usize) -> [u8; 4] {
        self.frame();
        let renderer = self.workbench.renderer();
        let centre = renderer.scene().nodes[node].world.w_axis;
        let clip = renderer.camera.view_projection(1.0) * centre;
        let to_pixel = |ndc: f32| ((ndc * 0.5 + 0.5) * SIZE as f32) as usize;
        let (x, y) = (to_pixel(clip.x / clip.w), to_pixel(clip.y / clip.w));
        let rgba = self.target.read_rgba8();
        let i = (y * SIZE as usize + x) * 4;
        rgba[i..i + 4].try_into().unwrap()
    }

    fn rows(&self, kind: ProblemKind) -> Vec<ErrorEntry> {
        self.model()
            .problems
            .entries
            .into_iter()
            .filter(|e| e.kind == kind)
            .collect()
    }
}

fn line_of(text: &str, needle: &str) -> u32 {
    text.lines().position(|l| l.contains(needle)).unwrap() as u32 + 1
}

fn reddish(p: [u8; 4]) -> bool {
    p[0] > 60 && p[0] > 2 * p[1] && p[0] > 2 * p[2]
}

fn greyish(p: [u8; 4]) -> bool {
    p[0] > 40 && p[0].abs_diff(p[1]) < 8 && p[1].abs_diff(p[2]) < 8
}

#[test]
fn a_broken_preset_reload_shows_its_key_and_line_and_recovers() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let preset = dir.path().join("presets/flat.toml");
    let mut bench = Bench::open(&preset, |_| {});
    let grey = bench.centre();
    assert!(greyish(grey), "{grey:?}");
    assert!(bench.rows(ProblemKind::Preset).is_empty());

    // A value of the wrong type, saved for real.
    let broken = flat_preset_text().replace("distance = 4", "distance = \"far\"");
    fs::write(&preset, &broken).unwrap();
    bench.until("the preset's problem row", |b| {
        !b.rows(ProblemKind::Preset).is_empty()
    });
    let rows = bench.rows(ProblemKind::Preset);
    assert_eq!(rows.len(), 1, "{rows:#?}");
    let loc = rows[0].diagnostic.location.clone().expect("a line");
    assert_eq!(loc.line, line_of(&broken, "distance = \"far\""));
    assert!(
        loc.file.ends_with("presets/flat.toml"),
        "{}",
        loc.file.display()
    );
    assert!(
        rows[0].diagnostic.message.starts_with("camera.distance: "),
        "{}",
        rows[0].diagnostic.message
    );
    assert_eq!(rows[0].tag(), "preset");
    let copied = rows[0].location_text().unwrap();
    assert!(copied.ends_with(&format!("flat.toml:{}:{}", loc.line, loc.column)));
    // The running picture stays; the bar says something is wrong.
    assert_eq!(bench.centre(), grey);
    assert_eq!(bench.model().status.health(), Health::Error);

    // A good save (a red clay this time) clears the row and takes effect.
    let red = flat_preset_text().replace("albedo = [0.8, 0.8, 0.8]", "albedo = [0.8, 0.05, 0.05]");
    fs::write(&preset, red).unwrap();
    bench.until("the fixed preset", |b| {
        b.rows(ProblemKind::Preset).is_empty() && reddish(b.centre())
    });
    assert_eq!(bench.model().status.health(), Health::Ok);
}

#[test]
fn two_quick_preset_switches_end_on_the_later_one() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let presets = dir.path().join("presets");
    // The first switch goes to a preset that is a named pipe: its loader
    // blocks until the test writes it, after the second switch has
    // landed. Without generations the first one would land last.
    let slow = presets.join("slow.toml");
    let made = std::process::Command::new("mkfifo").arg(&slow).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo");
    let red = flat_preset_text()
        .replace("name = \"Flat sphere\"", "name = \"Red sphere\"")
        .replace("albedo = [0.8, 0.8, 0.8]", "albedo = [0.8, 0.05, 0.05]");
    fs::write(presets.join("red.toml"), red).unwrap();

    let mut bench = Bench::open(&presets.join("flat.toml"), |_| {});
    let listed = bench.model().scene_controls.presets;
    assert_eq!(listed, ["flat", "red", "slow"]);
    bench.workbench.apply(UiAction::SelectPreset(2));
    bench.workbench.apply(UiAction::SelectPreset(1));
    assert!(bench.model().loading);
    bench.until("the red preset", |b| {
        b.workbench.preset().name == "Red sphere"
    });
    // The red preset's own follow-up jobs (sources, portability) come
    // back; the slow one still reads.
    bench.until("only the slow preset still reading", |b| {
        b.workbench.jobs_in_flight() == 1
    });
    // Now the earlier request finishes, a good preset, and is dropped.
    let slow_text = flat_preset_text().replace("name = \"Flat sphere\"", "name = \"Slow\"");
    fs::write(&slow, slow_text).unwrap();
    bench.settle();
    assert_eq!(bench.workbench.preset().name, "Red sphere");
    assert_eq!(bench.workbench.stale_results_dropped(), 1);
    let model = bench.model();
    assert_eq!(model.title, "shadelab — Red sphere");
    assert_eq!(model.scene_controls.current_preset, Some(1));
    assert!(!model.loading);
    assert!(model.problems.entries.is_empty(), "{:#?}", model.problems);
    let centre = bench.centre();
    assert!(reddish(centre), "{centre:?}");
}

#[test]
fn a_failed_screenshot_is_a_problem_row_until_one_is_written() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    // A "folder" that is a file: no one can write under it (root neither).
    let not_a_folder = dir.path().join("not-a-folder");
    fs::write(&not_a_folder, "").unwrap();
    let mut bench = Bench::open(&dir.path().join("presets/flat.toml"), |o| {
        o.screenshot_dir = not_a_folder.clone();
    });
    let centre = bench.centre();
    bench.workbench.apply(UiAction::Screenshot);
    bench.settle();
    let rows = bench.rows(ProblemKind::Screenshot);
    assert_eq!(rows.len(), 1, "{:#?}", bench.model().problems);
    let message = &rows[0].diagnostic.message;
    assert!(message.contains("not-a-folder/flat-sphere-"), "{message}");
    assert!(rows[0].diagnostic.is_error());
    assert_eq!(bench.model().status.errors, 1);
    assert_eq!(bench.model().status.health(), Health::Error);
    assert_eq!(bench.workbench.last_screenshot(), None);

    // Into a real folder: written, named by date and time, the view's
    // pixels (not the UI's), and the row is gone.
    let shots = dir.path().join("shots");
    fs::create_dir(&shots).unwrap();
    bench.workbench.set_screenshot_dir(shots.clone());
    bench.workbench.apply(UiAction::Screenshot);
    bench.settle();
    assert!(bench.rows(ProblemKind::Screenshot).is_empty());
    let written = bench
        .workbench
        .last_screenshot()
        .expect("a screenshot")
        .to_path_buf();
    assert_eq!(written.parent(), Some(shots.as_path()));
    let name = written.file_name().unwrap().to_string_lossy().into_owned();
    // flat-sphere-YYYYmmdd-HHMMSS.png
    assert_eq!(name.len(), "flat-sphere-".len() + 15 + 4, "{name}");
    assert!(
        name.starts_with("flat-sphere-20") && name.ends_with(".png"),
        "{name}"
    );
    let img = image::open(&written).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (SIZE, SIZE));
    // The file is top-down, the framebuffer bottom-up: the centre is the same pixel.
    let p = img.get_pixel(SIZE / 2, SIZE - 1 - SIZE / 2).0;
    assert_eq!(p, centre);
}

#[test]
fn open_in_editor_runs_the_template_and_reports_failures() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let out = dir.path().join("editor-args.txt");
    let template = format!(
        "sh -c 'printf \"%s|\" \"$0\" \"$1\" \"$2\" > \"{}\"' {{file}} {{line}} {{col}}",
        out.display()
    );
    let mut bench = Bench::open(&dir.path().join("presets/flat.toml"), |o| {
        o.editor = Some(template);
    });
    let file = dir.path().join("shaders/my flat.frag");
    bench.workbench.apply(UiAction::OpenInEditor {
        file: file.clone(),
        line: 30,
        column: 5,
    });
    bench.settle();
    // The path with a space arrived as one argument, then line and column.
    assert_eq!(
        fs::read_to_string(&out).unwrap(),
        format!("{}|30|5|", file.display())
    );
    assert!(bench.rows(ProblemKind::Editor).is_empty());

    let mut open_with = |template: &str, line| {
        bench.workbench.set_editor(Some(template.into()));
        bench.workbench.apply(UiAction::OpenInEditor {
            file: file.clone(),
            line,
            column: 1,
        });
        bench.settle();
        bench.rows(ProblemKind::Editor)
    };
    assert!(open_with("true {file}", 1).is_empty());

    // An editor that fails, one that does not exist: rows, not log lines.
    let rows = open_with("false", 1);
    assert_eq!(rows.len(), 1);
    assert!(
        rows[0].diagnostic.message.starts_with("`false ")
            && rows[0].diagnostic.message.contains("failed"),
        "{}",
        rows[0].diagnostic.message
    );
    let rows = open_with("/nonexistent/shadelab-editor {file}:{line}", 2);
    assert_eq!(rows.len(), 1, "one row per kind: {rows:#?}");
    assert!(
        rows[0].diagnostic.message.contains("did not start"),
        "{}",
        rows[0].diagnostic.message
    );
    assert!(rows[0].diagnostic.message.contains("my flat.frag:2"));
}

#[test]
fn a_broken_shader_save_keeps_the_last_good_pixels_and_lists_the_line() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let frag = dir.path().join("shaders/flat.frag");
    let original = fs::read_to_string(&frag).unwrap();
    let mut bench = Bench::open(&dir.path().join("presets/flat.toml"), |_| {});
    let grey = bench.centre();
    assert!(greyish(grey), "{grey:?}");
    assert!(!bench.model().problems.stale);

    let broken = original.replace(
        "fragColor = vec4(linearToSrgb(color), 1.0);",
        "fragColor = vec4(linearToSrgb(colour), 1.0);",
    );
    assert_ne!(broken, original);
    fs::write(&frag, &broken).unwrap();
    bench.until("the refused build", |b| b.model().problems.stale);
    assert_eq!(bench.centre(), grey, "the last good program draws on");
    let model = bench.model();
    assert!(!model.problems.placeholder);
    let row = model
        .problems
        .entries
        .iter()
        .find(|e| e.kind == ProblemKind::Shader && e.diagnostic.is_error())
        .expect("the shader's error");
    let loc = row.diagnostic.location.as_ref().unwrap();
    assert_eq!(loc.file.file_name().unwrap(), "flat.frag");
    assert_eq!(loc.line, line_of(&broken, "linearToSrgb(colour)"));
    assert!(
        row.diagnostic.message.contains("colour"),
        "{}",
        row.diagnostic.message
    );
    assert_eq!(model.status.health(), Health::Error);
    // The excerpt comes from a loader thread's read.
    bench.until("the excerpt", |b| {
        b.model()
            .problems
            .entries
            .iter()
            .any(|e| e.excerpt.as_deref().is_some_and(|x| x.contains("colour")))
    });

    // An error in an include carries the chain back to the shader.
    let include = dir.path().join("shaders/include/color.glsl");
    let include_text = fs::read_to_string(&include).unwrap();
    fs::write(&frag, &original).unwrap();
    fs::write(&include, format!("{include_text}\nfloat broken = ;\n")).unwrap();
    bench.until("the include's error", |b| {
        b.model().problems.entries.iter().any(|e| {
            e.diagnostic
                .location
                .as_ref()
                .is_some_and(|l| l.file.ends_with("include/color.glsl"))
        })
    });
    let model = bench.model();
    let row = model
        .problems
        .entries
        .iter()
        .find(|e| e.kind == ProblemKind::Shader && e.diagnostic.is_error())
        .unwrap();
    let chain = format!("flat.frag:{}", line_of(&original, "#include"));
    assert!(
        row.diagnostic
            .notes
            .iter()
            .any(|n| n.starts_with("included from") && n.ends_with(&chain)),
        "{:?}",
        row.diagnostic.notes
    );
    assert_eq!(bench.centre(), grey);

    // Fixed: the new program draws and the list is empty again.
    fs::write(&include, &include_text).unwrap();
    let blue = original.replace(
        "fragColor = vec4(linearToSrgb(color), 1.0);",
        "fragColor = vec4(0.2, 0.4, 0.6, 1.0);",
    );
    fs::write(&frag, blue).unwrap();
    bench.until("the fixed shader", |b| b.centre() == [51, 102, 153, 255]);
    let model = bench.model();
    assert!(!model.problems.stale);
    assert!(model.problems.entries.is_empty(), "{:#?}", model.problems);
    assert_eq!(model.status.health(), Health::Ok);
}

#[test]
fn save_to_preset_writes_on_a_loader_thread_and_a_failure_is_a_row() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let preset = dir.path().join("presets/flat.toml");
    let mut bench = Bench::open(&preset, |_| {});
    bench.workbench.apply(UiAction::SetUniform {
        name: "albedo".into(),
        value: vec![0.8, 0.05, 0.05],
    });
    assert!(reddish(bench.centre()));
    bench.workbench.apply(UiAction::SaveToPreset);
    bench.settle();
    assert!(bench.rows(ProblemKind::Save).is_empty());
    // albedo is material-fed: an override for all objects is in effect in
    // every object's material, so it is saved into the material's entry
    // (a [uniforms] value would be beaten by the material).
    let saved = fs::read_to_string(&preset).unwrap();
    assert!(
        saved.contains("[materials.clay]\nalbedo = [0.8, 0.05, 0.05]\n"),
        "{saved}"
    );
    assert!(!saved.contains("[uniforms]"), "{saved}");
    // The shipped comments survive.
    assert!(saved.contains("# degrees about +Y"), "{saved}");

    // A preset that is no longer TOML cannot be saved into.
    fs::write(&preset, "name = [[[\n").unwrap();
    bench.workbench.apply(UiAction::SaveToPreset);
    bench.settle();
    let rows = bench.rows(ProblemKind::Save);
    assert_eq!(rows.len(), 1, "{:#?}", bench.model().problems);
    assert!(
        rows[0].diagnostic.message.contains("not valid TOML"),
        "{}",
        rows[0].diagnostic.message
    );
    assert_eq!(rows[0].file.as_deref(), Some(preset.as_path()));
    assert_eq!(fs::read_to_string(&preset).unwrap(), "name = [[[\n");
}

#[test]
fn a_texture_that_does_not_decode_is_a_row_about_its_file() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let bad = dir.path().join("presets/garbled.png");
    fs::write(&bad, b"not a png at all").unwrap();
    let mut bench = Bench::open(&dir.path().join("presets/flat.toml"), |_| {});
    let grey = bench.centre();
    assert!(bench.model().scene.image_files.contains(&bad));
    bench.workbench.apply(UiAction::SetMaterialTexture {
        material: 0,
        slot: shadelab::scene::TextureSlot::Diffuse,
        file: Some(bad.clone()),
    });
    bench.settle();
    let rows = bench.rows(ProblemKind::Texture);
    assert_eq!(rows.len(), 1, "{:#?}", bench.model().problems);
    assert_eq!(rows[0].file.as_deref(), Some(bad.as_path()));
    assert_eq!(rows[0].location_text(), Some(bad.display().to_string()));
    assert!(matches!(
        rows[0].open_action(),
        Some(UiAction::OpenInEditor {
            line: 1,
            column: 1,
            ..
        })
    ));
    // The slot keeps what it had.
    assert_eq!(bench.centre(), grey);
    // Emptying the slot is a success for it.
    bench.workbench.apply(UiAction::SetMaterialTexture {
        material: 0,
        slot: shadelab::scene::TextureSlot::Diffuse,
        file: None,
    });
    assert!(bench.rows(ProblemKind::Texture).is_empty());
}

#[test]
fn the_uniform_panel_shows_the_selected_spheres_material_and_its_source() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = pbr_workspace();
    let mut bench = Bench::open(&dir.path().join("presets/pbr.toml"), |_| {});
    let spec_default = |b: &Bench, name: &str| {
        b.model()
            .uniforms
            .into_iter()
            .flat_map(|p| p.specs)
            .find(|s| s.name == name)
            .and_then(|s| s.default)
    };
    // What the shader's annotations say, which the grid never shows.
    assert_eq!(spec_default(&bench, "metallic"), Some(vec![0.0]));
    assert_eq!(spec_default(&bench, "roughness"), Some(vec![0.5]));

    // All objects: 49 materials with different metallic values, so no single
    // value; the albedo all of them share; the preset's and the engine's own.
    let all = bench.panel_of("metallic");
    assert_eq!(all.scope, None);
    assert_eq!(all.sources["metallic"], ValueSource::Materials);
    assert!(!all.current.contains_key("metallic"), "{:?}", all.current);
    assert_eq!(all.sources["albedo"], ValueSource::Materials);
    assert_eq!(all.current["albedo"], vec![0.9, 0.1, 0.05]);
    assert_eq!(all.sources["ambientLevel"], ValueSource::Preset);
    assert_eq!(all.current["ambientLevel"], vec![0.03]);
    assert_eq!(all.sources["lightIntensity"], ValueSource::Engine);

    // A sphere in row 2, column 5: its own material's values.
    let node = bench.node("grid[2][5]");
    bench.workbench.apply(UiAction::SelectNode(Some(node)));
    assert_eq!(bench.model().scene.selected, Some(node));
    let one = bench.panel_of("metallic");
    let material = ValueSource::Material("grid[2][5]".into());
    assert_eq!(one.sources["metallic"], material);
    assert_eq!(one.current["metallic"], vec![5.0 / 6.0]);
    assert_eq!(one.sources["roughness"], material);
    assert_eq!(one.current["roughness"], vec![2.0 / 6.0]);
    assert_eq!(one.current["albedo"], vec![0.9, 0.1, 0.05]);
    assert_eq!(one.sources["ambientLevel"], ValueSource::Preset);
    assert!(one.overridden.is_empty());
    let scope = one.scope.expect("a scope");
    assert!(scope.contains("grid[2][5]"), "{scope}");

    // An override for all objects beats every material, and says so.
    bench.workbench.apply(UiAction::SelectNode(None));
    bench.workbench.apply(UiAction::SetUniform {
        name: "roughness".into(),
        value: vec![0.9],
    });
    bench.workbench.apply(UiAction::SelectNode(Some(node)));
    let overridden = bench.panel_of("roughness");
    assert_eq!(overridden.sources["roughness"], ValueSource::Override);
    assert_eq!(overridden.current["roughness"], vec![0.9]);
    assert_eq!(overridden.sources["metallic"], material);
}

#[test]
fn editing_a_selected_spheres_material_changes_it_and_not_its_neighbour() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = pbr_workspace();
    let mut bench = Bench::open(&dir.path().join("presets/pbr.toml"), |_| {});
    let (edited, neighbour) = (bench.node("grid[3][3]"), bench.node("grid[3][4]"));
    let (before, beside) = (bench.pixel_of(edited), bench.pixel_of(neighbour));
    assert!(reddish(before), "{before:?}");

    bench.workbench.apply(UiAction::SelectNode(Some(edited)));
    let blue = vec![0.02, 0.1, 0.9];
    bench.workbench.apply(UiAction::SetUniform {
        name: "albedo".into(),
        value: blue.clone(),
    });
    let after = bench.pixel_of(edited);
    assert!(after[2] > after[0] && after[2] > 2 * before[2], "{after:?}");
    assert_eq!(bench.pixel_of(neighbour), beside);
    let panel = bench.panel_of("albedo");
    assert_eq!(panel.current["albedo"], blue);
    assert_eq!(
        panel.sources["albedo"],
        ValueSource::Material("grid[3][3]".into())
    );
    assert!(panel.overridden.contains("albedo"), "reset is offered");
    // The material tab shows the same material changed.
    let model = bench.model();
    let m = model.scene.nodes[edited].material.unwrap();
    let param = model.scene.materials[m]
        .params
        .iter()
        .find(|p| p.name == "albedo")
        .unwrap();
    assert_eq!(param.value, blue);
    // No override was made: all objects still show their materials.
    bench.workbench.apply(UiAction::SelectNode(None));
    assert!(bench.workbench.renderer().overrides().is_empty());
    assert_eq!(
        bench.panel_of("albedo").sources["albedo"],
        ValueSource::Materials
    );
    assert!(!bench.panel_of("albedo").current.contains_key("albedo"));

    // Reset goes back to the preset's material.
    bench.workbench.apply(UiAction::SelectNode(Some(edited)));
    bench.workbench.apply(UiAction::ResetUniform {
        name: "albedo".into(),
    });
    assert_eq!(bench.pixel_of(edited), before);
    assert!(bench.panel_of("albedo").overridden.is_empty());
}

#[test]
fn a_tweak_saved_to_the_preset_reloads_to_the_same_pixels() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = pbr_workspace();
    let preset = dir.path().join("presets/pbr.toml");
    let shown: Vec<(String, [u8; 4])>;
    {
        let mut bench = Bench::open(&preset, |_| {});
        let names = ["grid[1][1]", "grid[5][5]"];
        let original: Vec<[u8; 4]> = names
            .iter()
            .map(|n| {
                let node = bench.node(n);
                bench.pixel_of(node)
            })
            .collect();
        // A green metal sphere, and more ambient light for all.
        bench
            .workbench
            .apply(UiAction::SelectNode(Some(bench.node("grid[1][1]"))));
        for (name, value) in [("metallic", vec![1.0]), ("albedo", vec![0.1, 0.6, 0.2])] {
            bench.workbench.apply(UiAction::SetUniform {
                name: name.into(),
                value,
            });
        }
        bench.workbench.apply(UiAction::SelectNode(None));
        bench.workbench.apply(UiAction::SetUniform {
            name: "ambientLevel".into(),
            value: vec![0.25],
        });
        shown = names
            .iter()
            .map(|n| {
                let node = bench.node(n);
                (n.to_string(), bench.pixel_of(node))
            })
            .collect();
        for ((_, now), was) in shown.iter().zip(&original) {
            assert_ne!(now, was, "the tweak shows");
        }
        bench.workbench.apply(UiAction::SaveToPreset);
        bench.settle();
        assert!(
            bench.rows(ProblemKind::Save).is_empty(),
            "{:#?}",
            bench.model().problems
        );
    }

    // Each value where it takes effect, the comments kept.
    let saved = fs::read_to_string(&preset).unwrap();
    assert!(
        saved.contains("albedo = [0.9, 0.1, 0.05]   # linear RGB"),
        "{saved}"
    );
    assert!(
        saved.contains("[materials.\"grid[1][1]\"]\nalbedo = [0.1, 0.6, 0.2]\nmetallic = 1.0\n"),
        "{saved}"
    );
    let uniforms = &saved[saved.find("[uniforms]").unwrap()..];
    assert!(uniforms.contains("ambientLevel = 0.25"), "{saved}");
    assert!(!uniforms.contains("metallic") && !uniforms.contains("albedo"));

    // A fresh workbench on the saved file (a restart): the same pixels, and
    // the panel says they come from the preset now.
    let mut bench = Bench::open(&preset, |_| {});
    for (name, pixel) in &shown {
        let node = bench.node(name);
        assert_eq!(bench.pixel_of(node), *pixel, "{name}");
    }
    bench
        .workbench
        .apply(UiAction::SelectNode(Some(bench.node("grid[1][1]"))));
    let panel = bench.panel_of("metallic");
    assert_eq!(panel.current["metallic"], vec![1.0]);
    assert_eq!(
        panel.sources["metallic"],
        ValueSource::Material("grid[1][1]".into())
    );
    assert_eq!(panel.current["ambientLevel"], vec![0.25]);
    assert_eq!(panel.sources["ambientLevel"], ValueSource::Preset);
    assert!(bench.workbench.renderer().overrides().is_empty());
}

#[test]
fn an_opened_model_is_framed_and_reset_camera_frames_it_again() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    // A cube far from the preset's view, with no normals in the file.
    let obj = dir.path().join("presets/far_cube.obj");
    let mut text = String::new();
    for z in [50.0, 58.0] {
        for (x, y) in [(50.0, 50.0), (58.0, 50.0), (58.0, 58.0), (50.0, 58.0)] {
            text.push_str(&format!("v {x} {y} {z}\n"));
        }
    }
    text.push_str("f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6\n");
    fs::write(&obj, text).unwrap();
    let mut bench = Bench::open(&dir.path().join("presets/flat.toml"), |_| {});
    let background = {
        let b = bench.workbench.renderer().bounds();
        assert!(b.center().length() < 2.0);
        bench.pixel_of(bench.node("sphere"))
    };
    bench.workbench.apply(UiAction::OpenModel(obj.clone()));
    bench.settle();
    assert!(bench.rows(ProblemKind::Model).is_empty());
    let camera = bench.workbench.renderer().camera;
    let centre = glam::Vec3::splat(54.0);
    let radius = (8.0f32 * 8.0 * 3.0).sqrt() * 0.5;
    let framed = radius / (camera.fov_y_deg.to_radians() * 0.5).sin();
    assert!(
        camera.target.abs_diff_eq(centre, 1e-4),
        "{:?}",
        camera.target
    );
    assert!(
        (camera.distance - framed).abs() < 1e-3,
        "{}",
        camera.distance
    );
    // The cube fills the centre of the view.
    let lit = bench.centre();
    assert_ne!(lit, background);
    assert!(lit[0] > 30, "{lit:?}");

    bench.workbench.orbit_camera(40.0, 20.0);
    bench.workbench.zoom_camera(6.0);
    bench.workbench.pan_camera(0.5, 0.5);
    bench.workbench.apply(UiAction::ResetCamera);
    let camera = bench.workbench.renderer().camera;
    assert!(
        camera.target.abs_diff_eq(centre, 1e-4),
        "{:?}",
        camera.target
    );
    assert!((camera.distance - framed).abs() < 1e-3);
    assert_eq!(bench.centre(), lit);
}

#[test]
fn dropped_files_are_opened_by_their_kind() {
    use shadelab::scene::TextureSlot;
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let presets = dir.path().join("presets");
    let mut bench = Bench::open(&presets.join("flat.toml"), |_| {});
    let sphere = bench.node("sphere");

    // An image: into the chosen slot of the selected node's material.
    let png = dir.path().join("checker.png");
    image::RgbaImage::from_fn(4, 4, |x, y| {
        image::Rgba(if (x + y) % 2 == 0 {
            [255; 4]
        } else {
            [0, 0, 0, 255]
        })
    })
    .save(&png)
    .unwrap();
    bench.workbench.apply(UiAction::SelectNode(Some(sphere)));
    bench
        .workbench
        .apply(UiAction::SelectDropSlot(TextureSlot::Ao));
    bench.workbench.apply(UiAction::DropFile(png.clone()));
    bench.settle();
    let model = bench.model();
    assert_eq!(model.scene.drop_slot, TextureSlot::Ao);
    let material = &model.scene.materials[model.scene.nodes[sphere].material.unwrap()];
    assert!(
        material
            .textures
            .contains(&(TextureSlot::Ao, Some(png.clone()))),
        "{:?}",
        material.textures
    );
    assert!(material.textures.contains(&(TextureSlot::Diffuse, None)));

    // An environment map, then one that does not decode: a row, and the
    // first one stays.
    let hdr = dir.path().join("sky.hdr");
    image::Rgb32FImage::from_pixel(8, 4, image::Rgb([0.5, 0.6, 0.9]))
        .save(&hdr)
        .unwrap();
    bench.workbench.apply(UiAction::DropFile(hdr.clone()));
    bench.settle();
    assert_eq!(bench.model().scene.environment, Some(hdr.clone()));
    let garbled = dir.path().join("garbled.hdr");
    fs::write(&garbled, "#?RADIANCE\nnot really\n").unwrap();
    bench.workbench.apply(UiAction::DropFile(garbled.clone()));
    bench.settle();
    let rows = bench.rows(ProblemKind::Texture);
    assert_eq!(rows.len(), 1, "{rows:#?}");
    assert!(
        rows[0].diagnostic.message.contains("garbled.hdr"),
        "{}",
        rows[0].diagnostic.message
    );
    assert_eq!(bench.model().scene.environment, Some(hdr.clone()));

    // Something else: a row about the file; the scene is untouched.
    let notes = dir.path().join("notes.txt");
    fs::write(&notes, "hello").unwrap();
    bench.workbench.apply(UiAction::DropFile(notes.clone()));
    let rows = bench.rows(ProblemKind::DroppedFile);
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0].file.as_deref(), Some(notes.as_path()));

    // A model: it replaces the objects (and clears that row).
    let obj = dir.path().join("tri.obj");
    fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    bench.workbench.apply(UiAction::DropFile(obj.clone()));
    bench.settle();
    assert!(bench.rows(ProblemKind::DroppedFile).is_empty());
    assert!(bench.rows(ProblemKind::Model).is_empty());
    let nodes = bench.model().scene.nodes;
    assert_eq!(nodes[0].name, "tri", "{nodes:#?}");
    assert!(nodes.iter().all(|n| n.name != "sphere"));
    // The dropped environment outlives the scene switch.
    assert_eq!(bench.model().scene.environment, Some(hdr));
}

// ---- the comparison view ----

/// The clear colour of the view (linear 0.05, 0.05, 0.06 written as is).
const BACKGROUND: [u8; 4] = [13, 13, 15, 255];

/// A frame of `width`×`height` (bottom-up RGBA8) from the workbench.
fn view_of(bench: &mut Bench, width: u32, height: u32) -> Vec<u8> {
    let target = Framebuffer::color_depth(bench.gl.gl(), width, height, TextureFormat::Rgba8)
        .expect("a target");
    bench
        .workbench
        .render(Some(&target), [0, 0, width as i32, height as i32]);
    target.read_rgba8()
}

fn pixel(rgba: &[u8], width: u32, x: u32, y: u32) -> [u8; 4] {
    let i = ((y * width + x) * 4) as usize;
    rgba[i..i + 4].try_into().unwrap()
}

fn near(a: [u8; 4], b: [u8; 4], tolerance: u8) -> bool {
    (0..3).all(|c| a[c].abs_diff(b[c]) <= tolerance)
}

fn srgb(linear: f32) -> f32 {
    let c = linear.clamp(0.0, 1.0);
    if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

fn to_rgb8(linear: glam::Vec3) -> [u8; 4] {
    let q = |c: f32| (srgb(c) * 255.0).round() as u8;
    [q(linear.x), q(linear.y), q(linear.z), 255]
}

/// The unit sphere at the origin as the pixel at `(px, py)` of a pane
/// `[x, y, w, h]` sees it: its normal there (the ray through the pixel's
/// centre hits it) and the direction to the eye.
fn sphere_at(bench: &Bench, pane: [u32; 4], px: u32, py: u32) -> (glam::Vec3, glam::Vec3) {
    let camera = bench.workbench.renderer().camera;
    let [x, y, w, h] = pane;
    let inverse = camera.view_projection(w as f32 / h as f32).inverse();
    let ndc = |p: u32, o: u32| (p - o) as f32 + 0.5;
    let (nx, ny) = (
        ndc(px, x) / w as f32 * 2.0 - 1.0,
        ndc(py, y) / h as f32 * 2.0 - 1.0,
    );
    let near = inverse.project_point3(glam::Vec3::new(nx, ny, -1.0));
    let far = inverse.project_point3(glam::Vec3::new(nx, ny, 1.0));
    let dir = (far - near).normalize();
    // |near + t dir| = 1, the nearer root.
    let b = near.dot(dir);
    let t = -b - (b * b - (near.length_squared() - 1.0)).sqrt();
    let hit = near + dir * t;
    (hit.normalize(), (camera.eye() - hit).normalize())
}

/// A workspace with the shipped shaders, `presets/flat.toml` and these
/// other presets from `presets/`.
fn workspace_with(presets: &[&str]) -> tempfile::TempDir {
    let dir = workspace();
    for name in presets {
        fs::copy(
            root().join("presets").join(name),
            dir.path().join("presets").join(name),
        )
        .unwrap();
    }
    dir
}

#[test]
fn each_comparison_pane_shows_the_whole_sphere_framed_for_its_own_shape() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace_with(&["blinn_phong.toml"]);
    let mut bench = Bench::open(&dir.path().join("presets/flat.toml"), |_| {});
    bench
        .workbench
        .apply(UiAction::SetSplitView(SplitView::Two));
    bench.settle();
    let labels: Vec<String> = bench
        .model()
        .comparison
        .panes
        .iter()
        .map(|p| p.label.clone())
        .collect();
    assert_eq!(
        labels,
        [
            "Flat sphere · flat.frag",
            "Blinn-Phong sphere and cube · blinn_phong.frag"
        ]
    );
    // Square panes (128×64), then tall ones (64×64: 32×64 each).
    for (width, height) in [(128, 64), (64, 64)] {
        let rgba = view_of(&mut bench, width, height);
        let pane_width = width / 2;
        for pane in 0..2 {
            let left = pane * pane_width;
            let centre = pixel(&rgba, width, left + pane_width / 2, height / 2);
            assert!(
                !near(centre, BACKGROUND, 30),
                "pane {pane} of {width}×{height}: centre {centre:?} is not lit"
            );
            for (x, y) in [
                (left + 1, height / 2),
                (left + pane_width - 2, height / 2),
                (left + pane_width / 2, 1),
                (left + pane_width / 2, height - 2),
            ] {
                let edge = pixel(&rgba, width, x, y);
                assert!(
                    near(edge, BACKGROUND, 1),
                    "pane {pane} of {width}×{height}: ({x}, {y}) is {edge:?}, not the background"
                );
            }
        }
    }
}

#[test]
fn comparison_panes_take_the_materials_colour_in_every_lighting_model() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // The scene's own shader is Blinn-Phong: its materials' colour is
    // `diffuse`, which the flat pane must show as its albedo.
    let dir = workspace();
    let diffuse = glam::Vec3::new(0.7, 0.08, 0.06);
    let red = flat_preset_text()
        .replace("flat.frag", "blinn_phong.frag")
        .replace("albedo = [0.8, 0.8, 0.8]", "diffuse = [0.7, 0.08, 0.06]");
    let red_path = dir.path().join("presets/red.toml");
    fs::write(&red_path, red).unwrap();
    let mut bench = Bench::open(&red_path, |_| {});
    bench
        .workbench
        .apply(UiAction::SetSplitView(SplitView::Two));
    bench.settle();
    assert_eq!(
        bench.model().comparison.panes[1].label,
        "Flat sphere · flat.frag"
    );
    let rgba = view_of(&mut bench, 128, 64);
    let light = bench.workbench.renderer().light;
    let to_light = light.to_light().normalize();
    // Lambert: albedo × light colour × intensity × n·l, then sRGB.
    let (n, _) = sphere_at(&bench, [64, 0, 64, 64], 96, 32);
    let flat = diffuse * light.color * light.intensity * n.dot(to_light).max(0.0);
    let got = pixel(&rgba, 128, 96, 32);
    // Tolerance 3/255: 8-bit rounding and the tessellated sphere's normals.
    assert!(
        near(got, to_rgb8(flat), 3),
        "flat pane {got:?}, expected {:?}",
        to_rgb8(flat)
    );

    // The other way: a flat scene's albedo is the Blinn-Phong pane's diffuse.
    drop(bench);
    let dir = workspace_with(&["blinn_phong.toml"]);
    let albedo = glam::Vec3::new(0.2, 0.5, 0.8);
    let blue = flat_preset_text().replace("albedo = [0.8, 0.8, 0.8]", "albedo = [0.2, 0.5, 0.8]");
    let flat_path = dir.path().join("presets/flat.toml");
    fs::write(&flat_path, blue).unwrap();
    let mut bench = Bench::open(&flat_path, |_| {});
    bench
        .workbench
        .apply(UiAction::SetSplitView(SplitView::Two));
    bench.settle();
    let rgba = view_of(&mut bench, 128, 64);
    let light = bench.workbench.renderer().light;
    let l = light.to_light().normalize();
    let (n, v) = sphere_at(&bench, [64, 0, 64, 64], 96, 32);
    // blinn_phong.frag with the material defaults (ambient 0.05, specular
    // 0.5, shininess 32), white maps (the ambient term is the ambient
    // colour times the diffuse map, not the diffuse colour), no shadow pass.
    let n_dot_l = n.dot(l).max(0.0);
    let h = (l + v).normalize();
    let spec = if n_dot_l > 0.0 {
        n.dot(h).max(0.0).powf(32.0)
    } else {
        0.0
    };
    let blinn =
        glam::Vec3::splat(0.05) + (albedo * n_dot_l + glam::Vec3::splat(0.5) * spec) * light.color;
    let got = pixel(&rgba, 128, 96, 32);
    assert!(
        near(got, to_rgb8(blinn), 3),
        "Blinn-Phong pane {got:?}, expected {:?}",
        to_rgb8(blinn)
    );
}

/// A preset of `flat.toml`'s scene whose shader paints every fragment one
/// colour: which side of a wipe a pixel is on is plain to see.
fn solid_preset(dir: &Path, name: &str, body: &str) -> PathBuf {
    let shader = dir.join(format!("shaders/{name}.frag"));
    fs::write(
        &shader,
        format!("#version 330 core\nout vec4 fragColor;\nvoid main()\n{{\n{body}\n}}\n"),
    )
    .unwrap();
    let path = dir.join(format!("presets/{name}.toml"));
    fs::write(
        &path,
        flat_preset_text()
            .replace("flat.frag", &format!("{name}.frag"))
            .replace("Flat sphere", name),
    )
    .unwrap();
    path
}

#[test]
fn the_wipe_line_moves_which_model_a_pixel_shows_and_a_broken_pane_keeps_its_picture() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    solid_preset(
        dir.path(),
        "magenta",
        "    fragColor = vec4(1.0, 0.0, 1.0, 1.0);",
    );
    // Listed after the others: no default pane picks it.
    solid_preset(dir.path(), "zz_broken", "    fragColor = vec4(1.0;");
    let mut bench = Bench::open(&dir.path().join("presets/flat.toml"), |_| {});
    bench
        .workbench
        .apply(UiAction::SetSplitView(SplitView::Wipe));
    bench.settle();
    let magenta = [255, 0, 255, 255];
    // On the sphere, 60 % across the view.
    let (x, y) = (38, 32);
    bench.workbench.apply(UiAction::SetWipeDivider(0.75));
    let left = pixel(&view_of(&mut bench, 64, 64), 64, x, y);
    assert!(greyish(left), "left of the line: flat, got {left:?}");
    bench.workbench.apply(UiAction::SetWipeDivider(0.25));
    let right = pixel(&view_of(&mut bench, 64, 64), 64, x, y);
    assert!(
        near(right, magenta, 0),
        "right of the line: magenta, got {right:?}"
    );
    assert_eq!(bench.model().comparison.divider, 0.25);
    // Both sides are the same framing: the sphere's edge, left and right.
    let rgba = view_of(&mut bench, 64, 64);
    assert!(near(pixel(&rgba, 64, 1, y), BACKGROUND, 1));
    assert!(near(pixel(&rgba, 64, 62, y), BACKGROUND, 1));

    // A pane switched to a preset whose shader does not build keeps the
    // last good picture and lists why.
    let index = bench
        .model()
        .comparison
        .presets
        .iter()
        .position(|p| p == "zz_broken")
        .expect("the broken preset listed");
    bench.workbench.apply(UiAction::SetPanePreset {
        pane: 1,
        preset: index,
    });
    bench.until("the pane's error", |b| {
        !b.rows(ProblemKind::SplitView).is_empty()
    });
    let row = &bench.rows(ProblemKind::SplitView)[0];
    assert!(
        row.diagnostic
            .message
            .starts_with("pane 2 (zz_broken.toml): "),
        "{}",
        row.diagnostic
    );
    let at = row.diagnostic.location.as_ref().expect("the error's line");
    assert!(at.file.ends_with("shaders/zz_broken.frag"), "{at:?}");
    assert_eq!(at.line, 5);
    let kept = pixel(&view_of(&mut bench, 64, 64), 64, x, y);
    assert!(near(kept, magenta, 0), "the last good pane: {kept:?}");
}

// ---- the view ----

/// A preset of `flat.toml`'s scene with its own fragment shader.
fn shader_preset(dir: &Path, name: &str, declarations: &str, body: &str) -> PathBuf {
    fs::write(
        dir.join(format!("shaders/{name}.frag")),
        format!(
            "#version 330 core\n{declarations}\nout vec4 fragColor;\nvoid main()\n{{\n    {body}\n}}\n"
        ),
    )
    .unwrap();
    let path = dir.join(format!("presets/{name}.toml"));
    fs::write(
        &path,
        flat_preset_text().replace("flat.frag", &format!("{name}.frag")),
    )
    .unwrap();
    path
}

#[test]
fn pausing_freezes_time_and_frame_and_scrubbing_sets_time_in_the_shader() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let preset = shader_preset(
        dir.path(),
        "clock",
        "uniform float time;",
        "fragColor = vec4(fract(time), 0.0, 0.0, 1.0);",
    );
    let mut bench = Bench::open(&preset, |_| {});
    bench.workbench.apply(UiAction::SetTimePaused(true));
    bench.workbench.apply(UiAction::ScrubTime(2.25));
    // fract(2.25) = 0.25: 64/255 (± 1 for rounding).
    let red = bench.centre()[0];
    assert!(red.abs_diff(64) <= 1, "{red}");
    let frame = bench.workbench.renderer().clock().1;
    std::thread::sleep(Duration::from_millis(50));
    let red = bench.centre()[0];
    assert!(red.abs_diff(64) <= 1, "paused: {red}");
    assert_eq!(bench.model().view.time, 2.25);
    assert!(bench.model().view.paused);
    assert_eq!(bench.workbench.renderer().clock(), (2.25, frame));
    bench.workbench.apply(UiAction::SetTimePaused(false));
    bench.frame();
    std::thread::sleep(Duration::from_millis(50));
    bench.frame();
    let (time, running_frame) = bench.workbench.renderer().clock();
    assert!(time >= 2.25 + 0.04, "{time}");
    assert_eq!(running_frame, frame + 2);
}

#[test]
fn the_mouse_uniform_is_the_pointer_in_the_view_y_up_with_its_buttons() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let preset = shader_preset(
        dir.path(),
        "pointer",
        "uniform vec4 mouse;",
        "fragColor = vec4(mouse.x / 255.0, mouse.y / 255.0, mouse.z * 0.5 + mouse.w * 0.25, 1.0);",
    );
    let mut bench = Bench::open(&preset, |_| {});
    // The view is the right 56 columns of the target, as beside a panel.
    let view = [8, 0, 56, 64];
    bench.workbench.render(Some(&bench.target), view);
    bench.workbench.apply(UiAction::Pointer {
        position: [28.0, 40.0],
        left: true,
        right: false,
    });
    bench.workbench.render(Some(&bench.target), view);
    let rgba = bench.target.read_rgba8();
    let got = pixel(&rgba, SIZE, 8 + 28, 32);
    // x 28 - 8 = 20 in the view, y 40, left down: blue 0.5.
    assert!(near(got, [20, 40, 128, 255], 1), "{got:?}");
    bench.workbench.apply(UiAction::Pointer {
        position: [28.0, 40.0],
        left: false,
        right: true,
    });
    bench.workbench.render(Some(&bench.target), view);
    let got = pixel(&bench.target.read_rgba8(), SIZE, 8 + 28, 32);
    assert!(near(got, [20, 40, 64, 255], 1), "{got:?}");
}

#[test]
fn f12_saves_the_view_at_its_size_and_shift_f12_the_window_each_with_a_toast() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let shots = dir.path().join("shots");
    fs::create_dir_all(&shots).unwrap();
    let mut bench = Bench::open(&dir.path().join("presets/flat.toml"), |o| {
        o.screenshot_dir = shots.clone();
    });
    // The view: 48×32 of the window, the rest is panels.
    bench
        .workbench
        .render(Some(&bench.target), [16, 32, 48, 32]);
    bench.workbench.apply(UiAction::Screenshot);
    bench.until("the view's screenshot", |b| {
        b.workbench.last_screenshot().is_some()
    });
    let path = bench.workbench.last_screenshot().unwrap().to_path_buf();
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        name.starts_with("flat-sphere-")
            && name.ends_with(".png")
            && name.len() == "flat-sphere-20260101-000000.png".len(),
        "{name}"
    );
    let image = image::open(&path).unwrap();
    assert_eq!((image.width(), image.height()), (48, 32));
    let toast = bench.model().view.toast.expect("a toast");
    assert!(toast.contains(&path.display().to_string()), "{toast}");

    // Shift+F12: the window is asked to read its framebuffer, once.
    bench.workbench.apply(UiAction::ScreenshotWithUi);
    let window_shot = bench
        .workbench
        .take_window_capture()
        .expect("a capture asked for");
    assert_eq!(bench.workbench.take_window_capture(), None);
    assert!(window_shot.starts_with(&shots));
    bench
        .workbench
        .save_window_capture(window_shot.clone(), vec![255; 8 * 4 * 4], 8, 4);
    bench.until("the window's screenshot", |b| {
        b.workbench.last_screenshot() == Some(window_shot.as_path())
    });
    assert_eq!(image::open(&window_shot).unwrap().width(), 8);

    // Tab and F11 are state the window follows.
    bench.workbench.apply(UiAction::ToggleUi);
    bench.workbench.apply(UiAction::ToggleFullscreen);
    let view = bench.model().view;
    assert!(view.ui_hidden && view.fullscreen);
    bench.workbench.apply(UiAction::ToggleUi);
    assert!(!bench.model().view.ui_hidden);
}

/// Where a node's centre is drawn in a view `[x, y, w, h]` (window pixels,
/// y up), projected with the camera alone (not by the pick's ray casting).
fn drawn_at(bench: &Bench, node: usize, view: [f32; 4]) -> [f32; 2] {
    let renderer = bench.workbench.renderer();
    let [x, y, w, h] = view;
    let centre = renderer.scene().nodes[node].world.w_axis;
    let clip = renderer.camera.view_projection(w / h) * centre;
    [
        x + (clip.x / clip.w * 0.5 + 0.5) * w,
        y + (clip.y / clip.w * 0.5 + 0.5) * h,
    ]
}

#[test]
fn a_click_in_the_view_selects_the_sphere_drawn_there_in_every_pane() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = pbr_workspace();
    let mut bench = Bench::open(&dir.path().join("presets/pbr.toml"), |_| {});
    let whole = [0.0, 0.0, SIZE as f32, SIZE as f32];
    bench.frame();
    for name in ["grid[0][0]", "grid[3][3]", "grid[6][2]", "grid[1][6]"] {
        let node = bench.node(name);
        let at = drawn_at(&bench, node, whole);
        bench.workbench.apply(UiAction::PickAt(at));
        assert_eq!(bench.model().scene.selected, Some(node), "{name} at {at:?}");
    }

    // The sphere picked is the one drawn under the pointer: its material
    // turned blue turns that pixel blue, and only that one.
    let (picked, other) = (bench.node("grid[2][4]"), bench.node("grid[4][2]"));
    let (before, beside) = (bench.pixel_of(picked), bench.pixel_of(other));
    bench
        .workbench
        .apply(UiAction::PickAt(drawn_at(&bench, picked, whole)));
    bench.workbench.apply(UiAction::SetUniform {
        name: "albedo".into(),
        value: vec![0.02, 0.1, 0.9],
    });
    let after = bench.pixel_of(picked);
    assert!(after[2] > after[0] && after[2] > 2 * before[2], "{after:?}");
    assert_eq!(bench.pixel_of(other), beside);

    // Between the spheres and outside the view: all objects.
    bench
        .workbench
        .apply(UiAction::PickAt([0.5, SIZE as f32 - 0.5]));
    assert_eq!(bench.model().scene.selected, None);
    bench
        .workbench
        .apply(UiAction::PickAt(drawn_at(&bench, picked, whole)));
    bench
        .workbench
        .apply(UiAction::PickAt([SIZE as f32 + 10.0, 5.0]));
    assert_eq!(bench.model().scene.selected, None);

    // Side by side, each pane frames the scene for its own shape: a click
    // in the right pane picks what that pane draws there.
    bench
        .workbench
        .apply(UiAction::SetSplitView(SplitView::Two));
    bench.settle();
    let half = SIZE as f32 / 2.0;
    let node = bench.node("grid[5][1]");
    for pane in [
        [0.0, 0.0, half, SIZE as f32],
        [half, 0.0, half, SIZE as f32],
    ] {
        bench.workbench.apply(UiAction::SelectNode(None));
        let at = drawn_at(&bench, node, pane);
        bench.workbench.apply(UiAction::PickAt(at));
        assert_eq!(bench.model().scene.selected, Some(node), "pane {pane:?}");
    }
}

#[test]
fn the_pickers_follow_files_added_to_and_removed_from_the_preset_folder() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = pbr_workspace();
    let mut bench = Bench::open(&dir.path().join("presets/pbr.toml"), |_| {});
    let models = |b: &Bench| b.model().scene.model_files;
    let images = |b: &Bench| b.model().scene.image_files;
    assert!(models(&bench).is_empty(), "{:?}", models(&bench));

    let model = dir.path().join("presets/wave.obj");
    fs::write(&model, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    bench.until("the new model in the list", |b| {
        models(b).iter().any(|m| m.ends_with("wave.obj"))
    });
    let image = dir.path().join("presets/checker.png");
    fs::copy(root().join("tests/golden/flat.png"), &image).unwrap();
    bench.until("the new image in the list", |b| {
        images(b).iter().any(|m| m.ends_with("checker.png"))
    });
    // Renamed, then removed: gone from the lists.
    fs::rename(&model, dir.path().join("presets/renamed.obj")).unwrap();
    bench.until("the renamed model", |b| {
        let m = models(b);
        m.iter().any(|m| m.ends_with("renamed.obj")) && !m.iter().any(|m| m.ends_with("wave.obj"))
    });
    fs::remove_file(&image).unwrap();
    bench.until("the image gone", |b| images(b).is_empty());
}

#[test]
fn the_path_field_completes_from_the_preset_folder_and_opens_by_kind() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = pbr_workspace();
    fs::create_dir_all(dir.path().join("presets/models")).unwrap();
    fs::write(
        dir.path().join("presets/models/tri.obj"),
        "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let mut bench = Bench::open(&dir.path().join("presets/pbr.toml"), |_| {});
    let completions = |b: &Bench| b.model().scene.path_completions;
    bench.workbench.apply(UiAction::CompletePath("mo".into()));
    bench.until("completions of `mo`", |b| completions(b).typed == "mo");
    assert_eq!(completions(&bench).candidates, ["models/"]);
    bench
        .workbench
        .apply(UiAction::CompletePath("models/".into()));
    bench.until("completions of `models/`", |b| {
        completions(b).typed == "models/"
    });
    assert_eq!(completions(&bench).candidates, ["models/tri.obj"]);

    bench
        .workbench
        .apply(UiAction::OpenPath("models/tri.obj".into()));
    bench.until("the typed model loaded", |b| {
        b.model().scene.nodes.iter().any(|n| n.name == "tri")
    });
    // A path to nothing is a problem row about that file.
    bench.workbench.apply(UiAction::OpenPath("gone.obj".into()));
    bench.until("the missing model's row", |b| {
        b.rows(ProblemKind::Model)
            .iter()
            .any(|r| r.diagnostic.message.contains("gone.obj"))
    });
}

#[test]
fn switching_vsync_says_so_and_a_refusal_says_why() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let mut bench = Bench::open(&dir.path().join("presets/flat.toml"), |_| {});
    let toast = |b: &Bench| b.model().view.toast.unwrap_or_default();
    bench.workbench.apply(UiAction::VsyncSet {
        on: false,
        refused: None,
    });
    assert!(toast(&bench).starts_with("Vsync off"), "{}", toast(&bench));
    bench.workbench.apply(UiAction::VsyncSet {
        on: true,
        refused: None,
    });
    assert!(toast(&bench).starts_with("Vsync on"), "{}", toast(&bench));
    bench.workbench.apply(UiAction::VsyncSet {
        on: true,
        refused: Some("no swap control".into()),
    });
    assert!(
        toast(&bench).contains("no swap control"),
        "{}",
        toast(&bench)
    );
}

#[test]
fn engine_fed_matrices_show_what_the_frame_was_given() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = pbr_workspace();
    let mut bench = Bench::open(&dir.path().join("presets/pbr.toml"), |_| {});
    bench.frame();
    let close = |a: &[f32], b: &[f32]| {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5)
    };
    // The camera's, for the square view the frame was drawn in.
    let expected = bench
        .workbench
        .renderer()
        .camera
        .view_projection(1.0)
        .to_cols_array();
    let panel = bench.panel_of("viewProjTransform");
    assert_eq!(panel.sources["viewProjTransform"], ValueSource::Engine);
    assert!(
        close(&panel.current["viewProjTransform"], &expected),
        "{:?}",
        panel.current["viewProjTransform"]
    );
    // Per object: none for all objects, the selected node's otherwise.
    let all = bench.panel_of("worldTransform");
    assert_eq!(all.sources["worldTransform"], ValueSource::Engine);
    assert!(!all.current.contains_key("worldTransform"));
    let node = bench.node("grid[2][5]");
    bench.workbench.apply(UiAction::SelectNode(Some(node)));
    let world = bench.workbench.renderer().scene().nodes[node]
        .world
        .to_cols_array();
    let one = bench.panel_of("worldTransform");
    assert!(close(&one.current["worldTransform"], &world));
    assert!(
        one.current["worldTransform"][12..15]
            .iter()
            .any(|t| t.abs() > 0.1),
        "a grid sphere is away from the origin"
    );
}

#[test]
fn export_shaders_writes_every_pass_into_the_presets_export_folder_with_a_toast() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let preset = dir.path().join("presets/flat.toml");
    let mut bench = Bench::open(&preset, |_| {});
    bench.workbench.apply(UiAction::ExportShaders);
    bench.settle();
    assert!(
        bench.rows(ProblemKind::Export).is_empty(),
        "{:#?}",
        bench.model().problems
    );
    let out = dir.path().join("presets/export");
    for file in [
        "common.vert.wgsl",
        "common.vert.wgsl.json",
        "flat.frag.spv",
        "flat.frag.es.glsl",
        "flat.frag.330.glsl",
        "flat.frag.metal",
        "flat.frag.hlsl.json",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let toast = bench.model().view.toast.expect("a toast");
    assert!(toast.starts_with("Exported 24 files to"), "{toast}");

    // A broken shader is a row on its file; the last good outputs stay.
    let frag = dir.path().join("shaders/flat.frag");
    fs::write(
        &frag,
        "#version 330 core\nout vec4 c;\nvoid main() { c = 1; }\n",
    )
    .unwrap();
    bench.workbench.apply(UiAction::ExportShaders);
    bench.settle();
    let rows = bench.rows(ProblemKind::Export);
    assert_eq!(rows.len(), 1, "{rows:#?}");
    assert!(
        rows[0].diagnostic.message.contains("errors"),
        "{:?}",
        rows[0]
    );
    assert!(out.join("flat.frag.wgsl").is_file());
}

#[test]
fn a_saved_texture_is_uploaded_off_the_frame_thread_and_shows() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    fs::write(
        dir.path().join("shaders/unlit_map.frag"),
        "#version 330 core\n\
         in vec2 texCoord;\n\
         uniform sampler2D diffuseMap;\n\
         out vec4 fragColor;\n\
         void main() { fragColor = vec4(texture(diffuseMap, texCoord).rgb, 1.0); }\n",
    )
    .unwrap();
    let png = dir.path().join("solid.png");
    let solid = |rgb: [u8; 3], path: &Path| {
        image::RgbaImage::from_pixel(4, 4, image::Rgba([rgb[0], rgb[1], rgb[2], 255]))
            .save(path)
            .unwrap();
    };
    solid([255, 0, 0], &png);
    let preset = dir.path().join("presets/unlit.toml");
    fs::write(
        &preset,
        "name = \"unlit\"\n\
         [[pass]]\nkind = \"forward\"\nvertex = \"../shaders/common.vert\"\nfragment = \"../shaders/unlit_map.frag\"\n\
         [camera]\ndistance = 4\n\
         [materials.map]\ndiffuse_map = \"../solid.png\"\n\
         [[object]]\nname = \"sphere\"\nshape = \"sphere\"\nmaterial = \"map\"\nradius = 1\n",
    )
    .unwrap();
    let mut bench = Bench::open(&preset, |_| {});
    assert_eq!(bench.centre(), [255, 0, 0, 255]);

    // A save of the texture (written aside, renamed into place).
    let aside = dir.path().join("solid.tmp.png");
    solid([0, 255, 0], &aside);
    fs::rename(&aside, &png).unwrap();
    bench.until("the green texture", |b| b.centre() == [0, 255, 0, 255]);
    assert!(bench.rows(ProblemKind::Texture).is_empty());
}

#[test]
fn every_frame_around_a_reload_draws_the_whole_grid_in_place() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = pbr_workspace();
    let mut bench = Bench::open(&dir.path().join("presets/pbr.toml"), |_| {});
    bench.frame();
    let steady = bench.target.read_rgba8();
    bench.frame();
    assert_eq!(bench.target.read_rgba8(), steady, "a steady frame");
    let before = format!("{:?}", bench.model().status.reload);

    // A save that changes nothing the shader computes: every frame, while
    // the new program is built and on the first one it draws, is the same
    // picture (no sphere out of its column, none missing).
    let frag = dir.path().join("shaders/pbr.frag");
    let text = fs::read_to_string(&frag).unwrap();
    fs::write(&frag, format!("{text}\n// saved again\n")).unwrap();
    let mut frames = 0;
    bench.until("the reloaded program", |b| {
        frames += 1;
        assert_eq!(
            b.target.read_rgba8(),
            steady,
            "frame {frames} after the save differs"
        );
        format!("{:?}", b.model().status.reload) != before
    });
    // One more frame with the new program in place.
    bench.frame();
    assert_eq!(bench.target.read_rgba8(), steady);
    assert!(bench.model().problems.entries.is_empty());
}

#[test]
fn a_pass_exports_alone_to_the_folder_or_one_stage_to_the_clipboard() {
    use shadelab::export::Format;
    use shadelab::stage::Stage;
    use shadelab::ui::ExportTo;
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = pbr_workspace();
    let mut bench = Bench::open(&dir.path().join("presets/pbr.toml"), |_| {});
    let model = bench.model();
    let forward = model
        .uniforms
        .iter()
        .position(|p| p.pass == "forward")
        .expect("a forward pass");
    assert_eq!(
        model.uniforms[forward].shaders,
        Some(["common.vert".to_string(), "pbr.frag".to_string()])
    );

    bench.workbench.apply(UiAction::ExportPass {
        pass: forward,
        to: ExportTo::Folder,
    });
    bench.settle();
    let out = dir.path().join("presets/export");
    assert!(out.join("pbr.frag.wgsl").is_file());
    assert!(out.join("common.vert.hlsl.json").is_file());
    let written: Vec<String> = fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        written
            .iter()
            .all(|f| f.starts_with("pbr.frag.") || f.starts_with("common.vert.")),
        "only the forward pass's shaders: {written:?}"
    );
    assert_eq!(written.len(), 24, "{written:?}");

    // One stage as text: nothing on the clipboard until the job is back.
    bench.workbench.apply(UiAction::ExportPass {
        pass: forward,
        to: ExportTo::Clipboard {
            stage: Stage::Fragment,
            format: Format::Wgsl,
        },
    });
    bench.settle();
    let text = bench.workbench.take_clipboard().expect("text to copy");
    assert!(text.contains("@fragment"), "{text}");
    naga::front::wgsl::parse_str(&text).expect("WGSL that parses");
    assert_eq!(bench.workbench.take_clipboard(), None, "taken once");
    let toast = bench.model().view.toast.expect("a toast");
    assert!(toast.starts_with("Copied pbr.frag as WGSL ("), "{toast}");

    // A stage that does not export is a row, and nothing is copied.
    fs::write(
        dir.path().join("shaders/pbr.frag"),
        "#version 330 core\nout vec4 c;\nvoid main() { c = 1; }\n",
    )
    .unwrap();
    bench.workbench.apply(UiAction::ExportPass {
        pass: forward,
        to: ExportTo::Clipboard {
            stage: Stage::Fragment,
            format: Format::Msl,
        },
    });
    bench.settle();
    assert_eq!(bench.workbench.take_clipboard(), None);
    let rows = bench.rows(ProblemKind::Export);
    assert_eq!(rows.len(), 1, "{rows:#?}");
}

#[test]
fn what_an_export_target_lacks_is_a_warning_row_naming_the_target_at_its_line() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let preset = shader_preset(
        dir.path(),
        "primitive",
        "",
        "fragColor = vec4(0.5, 0.5, 0.5, 1.0);",
    );
    let mut bench = Bench::open(&preset, |_| {});
    let portable = |b: &Bench| -> Vec<ErrorEntry> {
        b.model()
            .problems
            .entries
            .into_iter()
            .filter(|e| e.diagnostic.origin == shadelab::diag::Origin::Portable)
            .collect()
    };
    assert!(portable(&bench).is_empty(), "a plain shader ports anywhere");

    // gl_PrimitiveID is GL 3.3's, beyond WebGPU's, WebGL 2's and Vulkan 1.0's
    // baseline: a warning at its line, and the picture is drawn all the same.
    let frag = dir.path().join("shaders/primitive.frag");
    let text = "#version 330 core\nout vec4 fragColor;\nvoid main()\n{\n    \
                float odd = float(gl_PrimitiveID % 2);\n    \
                fragColor = vec4(odd, 0.5, 0.5, 1.0);\n}\n";
    fs::write(&frag, text).unwrap();
    bench.until("the portability warning", |b| !portable(b).is_empty());
    let rows = portable(&bench);
    let row = &rows[0];
    assert!(!row.diagnostic.is_error());
    let message = &row.diagnostic.message;
    for target in ["WebGPU", "WebGL 2", "Vulkan 1.0"] {
        assert!(message.contains(target), "{message}");
    }
    assert!(message.contains("gl_PrimitiveID"), "{message}");
    let at = row.diagnostic.location.as_ref().expect("a place");
    assert_eq!(at.file.file_name().unwrap(), "primitive.frag");
    assert_eq!(at.line, 5, "{message}");
    assert!(!bench.model().problems.stale, "the program was taken in");
}

#[test]
fn ctrl_click_probes_the_pixel_and_the_probe_follows_tweaks_until_closed() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = workspace();
    let mut bench = Bench::open(&dir.path().join("presets/flat.toml"), |_| {});
    bench.frame();
    let gpu_centre = bench.centre();
    bench.workbench.apply(UiAction::ProbeAt([32.5, 32.5]));
    assert!(bench.model().probe.expect("a panel").pending);
    bench.until("the probe's report", |b| {
        b.model().probe.is_some_and(|p| p.report.is_some())
    });
    let probe = bench.model().probe.unwrap();
    // From the top left of the 64×64 view: row 64 − 1 − 32.
    assert_eq!(probe.pixel, [32, 31]);
    let report = probe.report.unwrap();
    assert_eq!(
        report.object.as_ref().map(|o| o.name.as_str()),
        Some("sphere")
    );
    let (gpu, cpu) = (report.gpu_rgba8.unwrap(), report.probe_rgba8.unwrap());
    assert!(
        (0..4).all(|c| gpu[c].abs_diff(cpu[c]) <= 1),
        "{gpu:?} {cpu:?}"
    );
    assert!(near(gpu, gpu_centre, 3), "{gpu:?} {gpu_centre:?}");
    assert!(
        report.lines.iter().any(|l| l
            .values
            .iter()
            .any(|v| v.name == "fragColor" && !v.expression.is_empty())),
        "{:#?}",
        report.lines
    );

    // A tweak: the probe runs again and sees the new colour.
    bench.workbench.apply(UiAction::SetUniform {
        name: "albedo".into(),
        value: vec![1.0, 0.0, 0.0],
    });
    let red = bench.model().probe.unwrap().report.unwrap();
    let [r, g, b, _] = red.probe_rgba8.unwrap();
    assert!(r > 100 && g == 0 && b == 0, "{:?}", red.probe_rgba8);
    assert_eq!(red.gpu_rgba8, red.probe_rgba8);

    // A save: judged again, and the probe shows the new shader's colour.
    let frag = dir.path().join("shaders/flat.frag");
    let text = fs::read_to_string(&frag).unwrap();
    fs::write(
        &frag,
        text.replace(
            "fragColor = vec4(linearToSrgb(color), 1.0);",
            "fragColor = vec4(0.2, 0.4, 0.6, 1.0);",
        ),
    )
    .unwrap();
    bench.until("the probe of the saved shader", |b| {
        b.model()
            .probe
            .and_then(|p| p.report)
            .is_some_and(|r| r.probe_rgba8 == Some([51, 102, 153, 255]))
    });
    bench.workbench.apply(UiAction::CloseProbe);
    assert!(bench.model().probe.is_none());
}

//! [`Workbench`]: the application behind the window. It owns the renderer,
//! the reload pipeline, the user's tweaks, the loader jobs and the problem
//! list; it takes the UI's actions ([`Workbench::apply`]), the wake-ups of
//! its threads ([`Workbench::poll`]) and draws frames
//! ([`Workbench::render`]); the panels draw from [`Workbench::model`].

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;
use std::time::Instant;

use crate::gl::{Fence, FenceStatus, Framebuffer, SharedTexture, Texture, TextureFormat};
use crate::glsl::source::FsLoader;
use crate::lab::linker::{Linker, LinkerHandle};
use crate::lab::reload::{Applied, ReloadOptions, ReloadPipeline, ResourceKind};
use crate::lab::uniforms::{UniformState, UniformStore, preset_key};
use crate::preset::{Preset, PresetError};
use crate::render::Renderer;
use crate::render::assemble::LoadedScene;
use crate::render::image_file::{ImageFileError, ImageTarget};
use crate::render::program::ProgramError;
use crate::scene::TextureSlot;
use crate::scene::env::EnvImage;
use crate::scene::loader::{DecodedImage, LoadError};
use crate::ui::{self, ProblemKind, SplitView, UiAction};

use super::editor::EditorCommand;
use super::files::{FolderFiles, FolderWatch, same_file};
use super::jobs::{JobKey, JobPanicked, Jobs, Wake};
use super::problems::{Problem, Problems};

mod compare;
mod model;
mod probing;
mod scope;
mod view;

/// What the workbench opens, and how.
#[derive(Debug, Clone)]
pub struct WorkbenchOptions {
    pub preset: Preset,
    pub split: SplitView,
    /// The "open in editor" template (`code -g {file}:{line}:{col}`);
    /// `None`: `$SHADELAB_EDITOR`, `$VISUAL`, then `$EDITOR`.
    pub editor: Option<String>,
    /// Where screenshots go.
    pub screenshot_dir: PathBuf,
    pub reload: ReloadOptions,
    /// GPU timer queries per pass, for the status bar.
    pub profiling: bool,
}

impl WorkbenchOptions {
    pub fn new(preset: Preset) -> WorkbenchOptions {
        WorkbenchOptions {
            preset,
            split: SplitView::Single,
            editor: None,
            screenshot_dir: PathBuf::from("."),
            reload: ReloadOptions::default(),
            profiling: true,
        }
    }
}

/// A scene a loader thread prepared: the preset read (for a switch) and
/// its CPU scene loaded, or why not.
type SceneLoad = Result<(Box<Preset>, LoadedScene, Listed), Box<Problem>>;

/// The pickers' files with the watch that keeps them current, both made
/// on the loader thread (listing and watching folders is file I/O).
struct Listed {
    files: FolderFiles,
    watch: Option<FolderWatch>,
}

/// What a loader thread hands back to the frame thread.
enum JobDone {
    Scene(SceneLoad),
    Texture {
        material: usize,
        slot: TextureSlot,
        path: PathBuf,
        image: Result<TextureReady, LoadError>,
    },
    Sources(Vec<(PathBuf, String)>),
    Screenshot {
        path: PathBuf,
        written: Result<(), ImageFileError>,
    },
    /// Export shaders: the folder, how many files were written, and each
    /// shader's refusals (`(file, reason)`).
    Exported {
        dir: PathBuf,
        written: usize,
        refused: Vec<(PathBuf, String)>,
    },
    /// The probe's shaders, judged on a loader thread.
    ProbeStages(Result<std::sync::Arc<crate::render::probe::ProbeStages>, String>),
    /// A pass's `portable` warnings (both stages), read and judged again.
    Portability {
        pass: usize,
        warnings: Vec<crate::diag::Diagnostic>,
    },
    /// One stage exported for the clipboard: its text, or why not.
    Copied {
        path: PathBuf,
        format: crate::export::Format,
        text: Result<String, String>,
    },
    /// Save to preset: the preset file, rewritten with the user's values;
    /// `skipped`: what had no place in it.
    Saved {
        path: PathBuf,
        saved: Result<(), crate::preset::save::SaveError>,
        skipped: Vec<String>,
    },
    /// The editor command ran (`Ok`), or why it failed or did not start.
    Editor(Result<(), String>),
    /// An environment map decoded (or not).
    Environment {
        path: PathBuf,
        image: Result<EnvImage, LoadError>,
    },
    /// A comparison pane's preset read and its shaders judged (or not).
    Pane(compare::PaneLoad),
    /// The pickers' files, listed again after a folder changed.
    Files(FolderFiles),
    /// What the path field's text may go on to.
    Completions(ui::PathCompletions),
}

/// A texture file decoded on a loader thread, and uploaded there through
/// the link thread when the workbench has one.
enum TextureReady {
    /// To upload on the frame thread (no link thread).
    Decoded(DecodedImage),
    /// Uploaded in the link thread's context, which waited for `fence`:
    /// adopt it once it says so here too.
    Uploaded {
        texture: SharedTexture,
        fence: Fence,
        srgb: bool,
    },
    /// The link thread could not upload it.
    Failed(crate::gl::GlError),
}

/// The workbench's state and behaviour, with no window: GL through the
/// context it is given, everything else through plain data.
pub struct Workbench {
    // Field order is drop order: the pipeline stops before the renderer it
    // watches, GL objects go before the context.
    reload: Option<ReloadPipeline>,
    /// Compiles and links reloads off the frame thread, in a context
    /// sharing the frame thread's objects (`None`: the frame thread links).
    /// It outlives the pipelines that send it work.
    linker: Option<Linker>,
    /// The comparison's panes (their renderers drop before the context).
    compare: compare::Comparison,
    renderer: Renderer,
    gl: Rc<glow::Context>,
    preset: Preset,
    /// The user's tweaks, per preset, by name and type.
    store: UniformStore,
    /// The node the uniform panel speaks for; `None`: all objects.
    selected: Option<usize>,
    /// The user's edits of the current preset's materials.
    material_edits: scope::MaterialEdits,
    /// The scene's materials as loaded: what a reset goes back to.
    pristine_materials: Vec<crate::scene::Material>,
    /// The scene is a model the user opened: with no camera of its own, the
    /// view frames its bounds (on load and on Reset camera).
    model_scene: bool,
    /// What the scene load in flight makes of `model_scene` (`None`: a
    /// reload, which keeps it and the view).
    next_model_scene: Option<bool>,
    /// The texture slot a dropped image goes into.
    drop_slot: TextureSlot,
    /// The environment map the user dropped: it outlives scene switches.
    environment: Option<(PathBuf, EnvImage)>,
    specs: Vec<Vec<ui::ControlSpec>>,
    /// What the export targets lack in each pass's program (`portable`
    /// warnings), judged on a loader thread after the program changed.
    portable: Vec<Vec<crate::diag::Diagnostic>>,
    /// The pixel probe, while its panel is open.
    probe: Option<probing::Probing>,
    files: FolderFiles,
    /// Marks `files` stale when a folder they come from changes.
    folder_watch: Option<FolderWatch>,
    /// The path field's latest completions.
    completions: ui::PathCompletions,
    /// File texts for the problems' excerpts, read off the frame thread.
    sources: HashMap<PathBuf, String>,
    problems: Problems,
    jobs: Jobs<JobDone>,
    editor: Option<String>,
    screenshot_dir: PathBuf,
    reload_options: ReloadOptions,
    wake: Wake,
    profiling: bool,
    /// The last rect drawn, in pixels: the screenshot's size.
    viewport: [i32; 4],
    last_frame: Option<Instant>,
    frame_ms: f32,
    reload_timing: Option<ui::model::ReloadTiming>,
    last_screenshot: Option<PathBuf>,
    view: view::ViewState,
}

impl Workbench {
    /// Builds the renderer (a broken shader opens on a placeholder, its
    /// errors listed), lists the preset's folder and starts watching.
    /// `wake` is called from other threads whenever [`Workbench::poll`]
    /// has something to do.
    pub fn new(
        gl: &Rc<glow::Context>,
        options: WorkbenchOptions,
        wake: impl Fn() + Send + Sync + 'static,
    ) -> anyhow::Result<Workbench> {
        Self::with_linker(gl, options, None, wake)
    }

    /// [`Workbench::new`], with reloads compiled and linked by `linker`
    /// (whose context shares `gl`'s objects) so that the frame thread
    /// keeps drawing meanwhile.
    pub fn with_linker(
        gl: &Rc<glow::Context>,
        options: WorkbenchOptions,
        linker: Option<Linker>,
        wake: impl Fn() + Send + Sync + 'static,
    ) -> anyhow::Result<Workbench> {
        let wake: Wake = Arc::new(wake);
        let link = linker.as_ref().map(Linker::handle);
        let (mut renderer, refused) = build_renderer(gl, &options.preset)?;
        renderer.set_profiling(options.profiling);
        let mut problems = Problems::default();
        let mut reload = match start_reload(&renderer, &options.preset, options.reload, link, &wake)
        {
            Ok(r) => Some(r),
            Err(e) => {
                problems.report(Problem::new(ProblemKind::HotReload, e));
                None
            }
        };
        mark_refused(&mut reload, &mut problems, refused);
        let pristine_materials = renderer.scene().materials.clone();
        let mut workbench = Workbench {
            reload,
            linker,
            compare: compare::Comparison::new(),
            specs: specs_of(&renderer),
            portable: Vec::new(),
            probe: None,
            renderer,
            gl: gl.clone(),
            store: UniformStore::new(preset_key(&options.preset)),
            selected: None,
            material_edits: scope::MaterialEdits::new(),
            pristine_materials,
            model_scene: false,
            next_model_scene: None,
            drop_slot: TextureSlot::Diffuse,
            environment: None,
            // Before the first frame: the lists come with later loads.
            files: FolderFiles::beside(&options.preset),
            folder_watch: FolderWatch::new(&FolderFiles::folders(&options.preset), wake.clone()),
            completions: ui::PathCompletions::default(),
            preset: options.preset,
            sources: HashMap::new(),
            problems,
            jobs: Jobs::new(wake.clone()),
            editor: options.editor,
            screenshot_dir: options.screenshot_dir,
            reload_options: options.reload,
            wake,
            profiling: options.profiling,
            viewport: [0, 0, 0, 0],
            last_frame: None,
            frame_ms: 0.0,
            reload_timing: None,
            last_screenshot: None,
            view: view::ViewState::new(),
        };
        workbench.set_split(options.split);
        workbench.request_sources();
        workbench.request_portability(None);
        Ok(workbench)
    }

    // ---- what the window calls ----

    /// Does what the user asked. `CopyLocation` is the window's (its
    /// clipboard) and does nothing here.
    pub fn apply(&mut self, action: UiAction) {
        // A tweak the probed pixel depends on runs the probe again.
        let rerun = self.probe.is_some()
            && matches!(
                action,
                UiAction::SetUniform { .. }
                    | UiAction::ResetUniform { .. }
                    | UiAction::SetLight(_)
                    | UiAction::ResetCamera
            );
        self.apply_now(action);
        if rerun {
            self.rerun_probe();
        }
    }

    fn apply_now(&mut self, action: UiAction) {
        match action {
            UiAction::SetUniform { name, value } if self.edits_materials(&name) => {
                self.set_scope_materials(&name, &value)
            }
            UiAction::SetUniform { name, value } => match self.glsl_type_of(&name) {
                Some(t) => {
                    self.store.set(&name, &t, value);
                    self.apply_store();
                }
                None => self.renderer.set_override(&name, Some(value)),
            },
            UiAction::ResetUniform { name } if self.edits_materials(&name) => {
                self.reset_scope_materials(&name)
            }
            UiAction::ResetUniform { name } => match self.glsl_type_of(&name) {
                Some(t) => {
                    self.store.reset(&name, &t);
                    self.apply_store();
                }
                None => self.renderer.set_override(&name, None),
            },
            UiAction::SaveToPreset => self.save_to_preset(),
            UiAction::CopyLocation(_) => {}
            UiAction::OpenInEditor { file, line, column } => {
                self.open_in_editor(&file, line, column)
            }
            UiAction::SetLight(model) => {
                self.renderer.light.direction = -model.direction();
                self.renderer.light.color = model.color.into();
                self.renderer.light.intensity = model.intensity;
            }
            UiAction::ResetCamera => {
                let c = &self.preset.camera;
                self.renderer.camera.target = c.target;
                self.renderer.camera.distance = c.distance;
                self.renderer.camera.yaw_deg = c.yaw;
                self.renderer.camera.pitch_deg = c.pitch;
                if self.model_scene {
                    self.frame_scene();
                }
            }
            UiAction::SetSplitView(split) => self.set_split(split),
            UiAction::SetPanePreset { pane, preset } => self.set_pane_preset(pane, preset),
            UiAction::SetWipeDivider(fraction) => self.set_wipe_divider(fraction),
            UiAction::SelectPreset(i) => {
                if let Some(path) = self.files.presets.get(i).cloned() {
                    self.open_preset_file(path);
                }
            }
            UiAction::SetMaterialTexture {
                material,
                slot,
                file,
            } => self.load_texture(material, slot, file),
            UiAction::SetTexture { name, file } => {
                // A sampler of the program: switch that slot of every material.
                if let Some(slot) = crate::render::assemble::slot_for_sampler(&name) {
                    for material in 0..self.renderer.scene().materials.len() {
                        self.load_texture(material, slot, file.clone());
                    }
                }
            }
            UiAction::SelectModel(i) => {
                if let Some(path) = self.files.models.get(i).cloned() {
                    self.open_model(path);
                }
            }
            UiAction::OpenModel(path) => self.open_model(path),
            UiAction::DropFile(path) => self.open_dropped(path),
            UiAction::CompletePath(typed) => {
                let base = self.typed_paths_base();
                self.spawn(Some(JobKey::Completions), move || {
                    JobDone::Completions(super::files::complete(&typed, &base))
                });
            }
            UiAction::OpenPath(typed) => {
                let path = super::files::resolve_typed(&typed, &self.typed_paths_base());
                self.open_dropped(path);
            }
            UiAction::SelectDropSlot(slot) => self.drop_slot = slot,
            UiAction::SelectNode(node) => self.select_node(node),
            UiAction::PickAt(position) => self.select_node(self.node_at(position)),
            UiAction::ProbeAt(position) => self.probe_at(position),
            UiAction::CloseProbe => self.probe = None,
            UiAction::SetNodeTransform {
                node,
                position,
                rotation_deg,
                scale,
            } => {
                for r in self.renderers_mut() {
                    r.set_node_transform(node, position.into(), rotation_deg.into(), scale.into());
                }
            }
            UiAction::SetMaterialParam {
                material,
                name,
                value,
            } => self.set_material(material, name, value),
            UiAction::Screenshot => self.take_screenshot(),
            UiAction::ExportShaders => self.export_shaders(|_| true),
            UiAction::ExportPass {
                pass,
                to: ui::ExportTo::Folder,
            } => self.export_shaders(|i| i == pass),
            UiAction::ExportPass {
                pass,
                to: ui::ExportTo::Clipboard { stage, format },
            } => self.export_to_clipboard(pass, stage, format),
            action @ (UiAction::ScreenshotWithUi
            | UiAction::ToggleUi
            | UiAction::ToggleFullscreen
            | UiAction::SetTimePaused(_)
            | UiAction::ScrubTime(_)
            | UiAction::VsyncSet { .. }
            | UiAction::Pointer { .. }) => self.apply_view(action),
        }
    }

    /// Takes in what the loader threads and the reload pipeline finished:
    /// call it whenever `wake` was called (it never blocks).
    pub fn poll(&mut self) {
        if self
            .folder_watch
            .as_ref()
            .is_some_and(FolderWatch::take_stale)
        {
            let folders = FolderFiles::folders(&self.preset);
            self.spawn(Some(JobKey::Folders), move || {
                JobDone::Files(FolderFiles::list(&folders))
            });
        }
        self.finish_jobs();
        self.apply_reloads();
    }

    /// Draws the scene (side by side in a split view) into `rect`
    /// (`[x, y, width, height]`, GL's y up) of `target`, the default
    /// framebuffer when `None`.
    pub fn render(&mut self, target: Option<&Framebuffer>, rect: [i32; 4]) {
        // A program linked off the frame thread whose fence had not
        // signalled at the last poll: take it in now if it has.
        if self.reload.as_ref().is_some_and(ReloadPipeline::pending) {
            self.apply_reloads();
        }

        self.viewport = rect;
        self.feed_view();
        self.draw_views(target, rect);
        if let Some(reload) = &mut self.reload {
            for (pass, timings) in reload.mark_first_frame(Instant::now()) {
                self.reload_timing = timings.total().map(|total| ui::model::ReloadTiming {
                    total_ms: total.as_secs_f32() * 1000.0,
                    stages: timings
                        .stages()
                        .into_iter()
                        .map(|(name, d)| (name.to_string(), d.as_secs_f32() * 1000.0))
                        .collect(),
                });
                log::info!("pass {pass} reloaded");
            }
        }
        let now = Instant::now();
        if let Some(last) = self.last_frame {
            self.frame_ms = (now - last).as_secs_f32() * 1000.0;
        }
        self.last_frame = Some(now);
    }

    /// Someone else (the UI painter) changed GL state: the renderers'
    /// caches must forget theirs.
    pub fn gl_state_changed(&mut self) {
        for r in self.renderers_mut() {
            r.state.invalidate();
        }
    }

    /// Turns the camera about its target (degrees).
    pub fn orbit_camera(&mut self, yaw_deg: f32, pitch_deg: f32) {
        self.renderer.camera.orbit(yaw_deg, pitch_deg);
    }

    /// Moves the camera's target, in fractions of the view's height.
    pub fn pan_camera(&mut self, dx: f32, dy: f32) {
        self.renderer.camera.pan(dx, dy);
    }

    /// Scales the camera's distance (below 1: closer).
    pub fn zoom_camera(&mut self, factor: f32) {
        self.renderer.camera.zoom(factor);
    }

    // ---- for tests and the window's extras ----

    pub fn preset(&self) -> &Preset {
        &self.preset
    }

    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    pub fn reload_pipeline(&self) -> Option<&ReloadPipeline> {
        self.reload.as_ref()
    }

    /// Jobs started whose results have not been taken in by `poll` yet.
    pub fn jobs_in_flight(&self) -> usize {
        self.jobs.in_flight()
    }

    /// Loader results dropped because a later request superseded them.
    pub fn stale_results_dropped(&self) -> u64 {
        self.jobs.stale_dropped()
    }

    /// The last screenshot written.
    pub fn last_screenshot(&self) -> Option<&Path> {
        self.last_screenshot.as_deref()
    }

    pub fn set_screenshot_dir(&mut self, dir: PathBuf) {
        self.screenshot_dir = dir;
    }

    pub fn set_editor(&mut self, template: Option<String>) {
        self.editor = template;
    }

    // ---- jobs ----

    fn spawn(&mut self, key: Option<JobKey>, work: impl FnOnce() -> JobDone + Send + 'static) {
        if let Err(e) = self.jobs.spawn(key, work) {
            self.problems.report(Problem::new(
                ProblemKind::Preset,
                format!("no loader thread: {e}"),
            ));
        }
    }

    /// Opens a preset file (another one, or the same one changed on disk):
    /// read and loaded on a loader thread, assembled in `finish_jobs`; the
    /// running picture stays until then.
    fn open_preset_file(&mut self, path: PathBuf) {
        self.next_model_scene = Some(false);
        let include_roots = self.preset.extra_include_roots.clone();
        let wake = self.wake.clone();
        self.spawn(Some(JobKey::Scene), move || {
            let preset =
                Preset::load(&path).map_err(|e: PresetError| Box::new(Problem::preset(&e)));
            JobDone::Scene(preset.and_then(|mut preset| {
                preset.extra_include_roots = include_roots;
                load_scene(preset, wake)
            }))
        });
    }

    /// Loads `preset`'s scene on a loader thread (a model was picked, or
    /// a model file changed).
    fn load_scene_async(&mut self, preset: Preset) {
        let wake = self.wake.clone();
        self.spawn(Some(JobKey::Scene), move || {
            JobDone::Scene(load_scene(preset, wake))
        });
    }

    /// The folder a relative path in the path field starts from: the
    /// preset's.
    fn typed_paths_base(&self) -> PathBuf {
        self.preset
            .source
            .as_ref()
            .and_then(|p| p.parent())
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
    }

    /// Loads a model in place of the preset's objects.
    fn open_model(&mut self, path: PathBuf) {
        let mut preset = self.preset.clone();
        preset.objects = vec![crate::preset::Object {
            name: path.file_stem().map(|s| s.to_string_lossy().into_owned()),
            shape: crate::preset::Shape::Model { path },
            material: None,
            position: glam::Vec3::ZERO,
            rotation: glam::Vec3::ZERO,
            scale: glam::Vec3::ONE,
        }];
        preset.grid = None;
        self.load_scene_async(preset);
        self.next_model_scene = Some(true);
    }

    /// Decodes an image for a slot on a loader thread; `None` empties the
    /// slot now (and makes a load still running for it stale).
    fn load_texture(&mut self, material: usize, slot: TextureSlot, file: Option<PathBuf>) {
        let key = JobKey::Texture { material, slot };
        let Some(path) = file else {
            self.jobs.supersede(key);
            for r in self.renderers_mut() {
                r.clear_material_texture(material, slot);
            }
            self.problems
                .solved(ProblemKind::Texture, &texture_subject(material, slot));
            return;
        };
        let uploader = self.linker.as_ref().map(Linker::handle);
        self.spawn(Some(key), move || {
            let image = crate::scene::loader::decode_image(&path, slot.is_srgb()).map(|image| {
                let Some(uploader) = uploader else {
                    return TextureReady::Decoded(image);
                };
                let srgb = image.srgb;
                match uploader.upload(image) {
                    Ok(Ok(up)) => TextureReady::Uploaded {
                        texture: up.texture,
                        fence: up.fence,
                        srgb,
                    },
                    Ok(Err(e)) => TextureReady::Failed(e),
                    Err(Some(image)) => TextureReady::Decoded(*image),
                    Err(None) => TextureReady::Failed(crate::gl::GlError::Create {
                        what: "texture",
                        message: "the link thread stopped while uploading it".to_string(),
                    }),
                }
            });
            JobDone::Texture {
                material,
                slot,
                path,
                image,
            }
        });
    }

    /// Opens a file dropped on the window by its kind: a model, an image
    /// for the drop slot of the materials in the panel's scope, or an
    /// environment map. Anything else is a problem row.
    fn open_dropped(&mut self, path: PathBuf) {
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match extension.as_str() {
            "obj" => self.open_model(path),
            "hdr" => {
                self.spawn(Some(JobKey::Environment), move || {
                    let image = crate::scene::env::load_equirect(&path);
                    JobDone::Environment { path, image }
                });
            }
            "png" | "jpg" | "jpeg" => {
                for material in self.scope_materials() {
                    self.load_texture(material, self.drop_slot, Some(path.clone()));
                }
            }
            _ => {
                let problem = Problem::new(
                    ProblemKind::DroppedFile,
                    format!(
                        "{}: not a model (.obj), an image (.png, .jpg) or an environment map (.hdr)",
                        path.display()
                    ),
                )
                .in_file(&path);
                self.problems.report(problem);
                return;
            }
        }
        self.problems.solved(ProblemKind::DroppedFile, "");
    }

    fn finish_environment(&mut self, path: PathBuf, image: Result<EnvImage, LoadError>) {
        let image = match image {
            Ok(image) => image,
            Err(e) => {
                let problem = Problem::load(ProblemKind::Texture, &e).about("environment");
                self.problems.report(problem);
                return;
            }
        };
        self.environment = Some((path, image));
        self.apply_environment();
    }

    /// Puts the user's environment map into every renderer.
    fn apply_environment(&mut self) {
        let Some((path, image)) = self.environment.clone() else {
            return;
        };
        let mut failed = None;
        for r in self.renderers_mut() {
            if let Err(e) = r.set_environment(image.clone()) {
                failed = Some(e);
            }
        }
        match failed {
            None => self.problems.solved(ProblemKind::Texture, "environment"),
            Some(e) => self.problems.report(
                Problem::new(ProblemKind::Texture, format!("{}: {e}", path.display()))
                    .about("environment")
                    .in_file(&path),
            ),
        }
    }

    /// Reads the files the current diagnostics point into, for excerpts.
    fn request_sources(&mut self) {
        let Some(reload) = &self.reload else {
            return;
        };
        let files: Vec<PathBuf> = reload
            .statuses()
            .iter()
            .flat_map(|s| s.diagnostics.iter())
            .chain(self.portable.iter().flatten())
            .filter_map(|d| d.location.as_ref().map(|l| l.file.clone()))
            .collect();
        if files.is_empty() {
            return;
        }
        self.spawn(Some(JobKey::Sources), move || {
            JobDone::Sources(
                files
                    .into_iter()
                    .filter_map(|f| crate::glsl::source::read_source(&f).ok().map(|t| (f, t)))
                    .collect(),
            )
        });
    }

    /// Judges what the export targets lack in one pass's program (`None`:
    /// every pass), on a loader thread: the same check as `check
    /// --portable`, kept off the reload's path (it validates each module
    /// again and runs three back ends, about 1.3 ms a stage in release).
    fn request_portability(&mut self, pass: Option<usize>) {
        let passes: Vec<usize> = match pass {
            Some(p) => vec![p],
            None => {
                self.portable.clear();
                (0..self.preset.passes.len()).collect()
            }
        };
        for index in passes {
            let Some(p) = self.preset.passes.get(index) else {
                continue;
            };
            let stages = [
                (p.vertex.clone(), crate::stage::Stage::Vertex),
                (p.fragment.clone(), crate::stage::Stage::Fragment),
            ];
            let roots = self.preset.include_roots();
            self.spawn(Some(JobKey::Portability(index)), move || {
                let warnings = crate::glsl::validate::with_judge_stack(|| {
                    stages
                        .iter()
                        .flat_map(|(path, stage)| {
                            crate::export::portable::of_file(path, *stage, &roots)
                        })
                        .collect()
                })
                .unwrap_or_default();
                JobDone::Portability {
                    pass: index,
                    warnings,
                }
            });
        }
    }

    /// Finishes, on the GL thread, what the loader threads prepared.
    fn finish_jobs(&mut self) {
        for done in self.jobs.finished() {
            match done {
                Ok(JobDone::Scene(Ok((preset, loaded, listed)))) => {
                    self.swap_scene(*preset, loaded, listed)
                }
                Ok(JobDone::Scene(Err(problem))) => self.problems.report(*problem),
                Ok(JobDone::Texture {
                    material,
                    slot,
                    path,
                    image,
                }) => self.finish_texture(material, slot, &path, image),
                Ok(JobDone::Sources(texts)) => self.sources.extend(texts),
                Ok(JobDone::ProbeStages(stages)) => self.probe_stages_judged(stages),
                Ok(JobDone::Portability { pass, warnings }) => {
                    if self.portable.len() <= pass {
                        self.portable.resize(pass + 1, Vec::new());
                    }
                    self.portable[pass] = warnings;
                    self.request_sources();
                }
                Ok(JobDone::Files(files)) => self.files = files,
                Ok(JobDone::Completions(found)) => self.completions = found,
                Ok(JobDone::Screenshot { path, written }) => match written {
                    Ok(()) => {
                        log::info!("screenshot written to {}", path.display());
                        self.problems.solved(ProblemKind::Screenshot, "");
                        self.view.toast(format!("Saved {}", path.display()));
                        self.last_screenshot = Some(path);
                    }
                    Err(e) => self
                        .problems
                        .report(Problem::new(ProblemKind::Screenshot, e)),
                },
                Ok(JobDone::Exported {
                    dir,
                    written,
                    refused,
                }) => {
                    self.problems.solved(ProblemKind::Export, "");
                    for (file, why) in &refused {
                        self.problems
                            .report(Problem::new(ProblemKind::Export, why).in_file(file));
                    }
                    self.view.toast(format!(
                        "Exported {written} files to {}{}",
                        dir.display(),
                        if refused.is_empty() {
                            String::new()
                        } else {
                            format!("; {} not exported (see problems)", refused.len())
                        }
                    ));
                }
                Ok(JobDone::Copied { path, format, text }) => {
                    let name = path.file_name().unwrap_or_default().to_string_lossy();
                    match text {
                        Ok(text) => {
                            self.problems.solved(ProblemKind::Export, "");
                            self.view.toast(format!(
                                "Copied {name} as {} ({} lines)",
                                format.title(),
                                text.lines().count()
                            ));
                            self.view.clipboard = Some(text);
                        }
                        Err(why) => self
                            .problems
                            .report(Problem::new(ProblemKind::Export, why).in_file(&path)),
                    }
                }
                Ok(JobDone::Saved {
                    path,
                    saved,
                    skipped,
                }) => match saved {
                    Ok(()) if skipped.is_empty() => self.problems.solved(ProblemKind::Save, ""),
                    Ok(()) => self
                        .problems
                        .report(Problem::new(ProblemKind::Save, skipped.join("\n")).in_file(&path)),
                    Err(e) => self
                        .problems
                        .report(Problem::new(ProblemKind::Save, e).in_file(&path)),
                },
                Ok(JobDone::Environment { path, image }) => self.finish_environment(path, image),
                Ok(JobDone::Pane(load)) => self.finish_pane(load),
                Ok(JobDone::Editor(Ok(()))) => {}
                Ok(JobDone::Editor(Err(message))) => self
                    .problems
                    .report(Problem::new(ProblemKind::Editor, message)),
                Err(JobPanicked { key }) => self.problems.report(Problem::new(
                    match key {
                        Some(JobKey::Texture { .. } | JobKey::Environment) => ProblemKind::Texture,
                        Some(JobKey::Scene) => ProblemKind::Preset,
                        Some(JobKey::Pane(_)) => ProblemKind::SplitView,
                        _ => ProblemKind::Render,
                    },
                    "a loader thread stopped without a result (a bug in shadelab)",
                )),
            }
        }
    }

    /// Stage two of a scene load: a new renderer, pipeline and split view
    /// in place of the old ones. Texture loads for the old scene are stale.
    fn swap_scene(&mut self, preset: Preset, loaded: LoadedScene, listed: Listed) {
        let built = Renderer::with_scene_keeping_going(
            &self.gl,
            &preset,
            loaded,
            self.renderer.overrides().clone(),
            &mut FsLoader,
        );
        let (mut renderer, refused) = match built {
            Ok(built) => built,
            Err(e) => {
                let problem = Problem::new(ProblemKind::Preset, render_error_text(&e));
                let problem = match &preset.source {
                    Some(file) => problem.in_file(file),
                    None => problem,
                };
                self.problems.report(problem);
                return;
            }
        };
        renderer.set_profiling(self.profiling);
        // The same preset reloaded (a model changed) keeps the view.
        let same_preset = preset.source == self.preset.source;
        if same_preset {
            renderer.camera = self.renderer.camera;
            renderer.light = self.renderer.light;
        }
        // A model just opened is framed; a reload keeps the view.
        let frame = self.next_model_scene == Some(true);
        if let Some(model_scene) = self.next_model_scene.take() {
            self.model_scene = model_scene;
        }
        let selected_name = self
            .selected
            .and_then(|n| self.renderer.scene().nodes.get(n))
            .map(|n| n.name.clone());
        self.jobs.supersede_where(|k| {
            matches!(
                k,
                JobKey::Texture { .. } | JobKey::Sources | JobKey::Folders
            )
        });
        // Programs linked for the old scene and never taken in go with it.
        if let Some(old) = self.reload.take() {
            old.close(&self.gl);
        }
        self.renderer = renderer;
        if frame {
            self.frame_scene();
        }
        self.specs = specs_of(&self.renderer);
        let link = self.linker.as_ref().map(Linker::handle);
        self.reload = match start_reload(
            &self.renderer,
            &preset,
            self.reload_options,
            link,
            &self.wake,
        ) {
            Ok(r) => {
                self.problems.solved(ProblemKind::HotReload, "");
                Some(r)
            }
            Err(e) => {
                self.problems
                    .report(Problem::new(ProblemKind::HotReload, e));
                None
            }
        };
        mark_refused(&mut self.reload, &mut self.problems, refused);
        self.store.select(preset_key(&preset));
        self.preset = preset;
        self.files = listed.files;
        self.folder_watch = listed.watch;
        self.sources.clear();
        self.request_portability(None);
        self.apply_store();
        self.carry_scope(same_preset, selected_name);
        self.rebuild_panes();
        self.apply_environment();
        self.problems.solved(ProblemKind::Preset, "");
        self.problems.solved(ProblemKind::Model, "");
        self.problems.solved_all(ProblemKind::Texture);
        self.request_sources();
    }

    fn finish_texture(
        &mut self,
        material: usize,
        slot: TextureSlot,
        path: &Path,
        image: Result<TextureReady, LoadError>,
    ) {
        let subject = texture_subject(material, slot);
        let report = |problems: &mut Problems, e: String| {
            let problem = Problem::new(ProblemKind::Texture, format!("{}: {e}", path.display()))
                .about(subject.clone())
                .in_file(path);
            problems.report(problem);
        };
        let image = match image {
            Ok(TextureReady::Decoded(image)) => image,
            Ok(TextureReady::Uploaded {
                texture,
                fence,
                srgb,
            }) => {
                // The link thread waited for the fence before replying.
                let status = fence.status(&self.gl);
                fence.delete(&self.gl);
                let texture = Rc::new(Texture::adopt(&self.gl, texture));
                if status != FenceStatus::Signaled {
                    report(
                        &mut self.problems,
                        "the driver did not finish uploading it; the current texture stays"
                            .to_string(),
                    );
                    return;
                }
                for r in self.renderers_mut() {
                    r.put_material_texture(material, slot, path, srgb, texture.clone());
                }
                self.problems.solved(ProblemKind::Texture, &subject);
                return;
            }
            Ok(TextureReady::Failed(e)) => {
                report(&mut self.problems, e.to_string());
                return;
            }
            // A bad image keeps the current one.
            Err(e) => {
                let problem = Problem::load(ProblemKind::Texture, &e).about(subject);
                self.problems.report(problem);
                return;
            }
        };
        match self
            .renderer
            .set_material_texture(material, slot, path, &image)
        {
            Ok(_) => self.problems.solved(ProblemKind::Texture, &subject),
            Err(e) => report(&mut self.problems, e.to_string()),
        }
        for pane in self.compare.renderers_mut() {
            // The main renderer's result is the one reported.
            let _ = pane.set_material_texture(material, slot, path, &image);
        }
    }

    // ---- reloads ----

    /// Swaps in the programs the reload pipeline finished; reloads the
    /// preset, models and textures whose files changed.
    fn apply_reloads(&mut self) {
        let Some(reload) = &mut self.reload else {
            return;
        };
        let applied = reload.apply(&mut self.renderer, &self.gl);
        let mut preset_changed = false;
        let mut asset_changes: Vec<PathBuf> = Vec::new();
        let mut swapped = false;
        for a in &applied {
            match a {
                Applied::Swapped { pass, .. } => {
                    self.specs[*pass] = ui::control_specs(self.renderer.program(*pass));
                    swapped = true;
                    self.request_portability(Some(*pass));
                    self.request_probe_stages();
                }
                Applied::Kept { diagnostics, .. } => {
                    for d in diagnostics.iter().filter(|d| d.is_error()) {
                        log::warn!("{d}");
                    }
                }
                Applied::Resource {
                    kind: ResourceKind::Preset,
                    ..
                } => preset_changed = true,
                Applied::Resource { change, .. } => asset_changes.push(change.path.clone()),
            }
        }
        if swapped {
            // The tweaks go to the new program only where their types still match.
            self.apply_store();
        }
        if !applied.is_empty() {
            self.request_sources();
        }
        if preset_changed && let Some(path) = self.preset.source.clone() {
            // A broken preset save keeps the running picture (and the scene
            // reload below would be superseded by this one anyway).
            self.open_preset_file(path);
            return;
        }
        let model_changed = asset_changes.iter().any(|c| {
            self.preset.objects.iter().any(|o| match &o.shape {
                crate::preset::Shape::Model { path } => same_file(path, c),
                _ => false,
            })
        });
        if model_changed {
            self.load_scene_async(self.preset.clone());
        }
        for path in asset_changes {
            let uses: Vec<(usize, TextureSlot)> = self
                .renderer
                .scene()
                .materials
                .iter()
                .enumerate()
                .flat_map(|(i, m)| {
                    TextureSlot::ALL
                        .into_iter()
                        .filter(|s| {
                            m.textures
                                .get(*s)
                                .is_some_and(|t| same_file(&t.path, &path))
                        })
                        .map(move |s| (i, s))
                })
                .collect();
            for (material, slot) in uses {
                self.load_texture(material, slot, Some(path.clone()));
            }
        }
    }

    // ---- actions ----

    fn save_to_preset(&mut self) {
        let Some(path) = self.preset.source.clone() else {
            return;
        };
        let (values, skipped) = self.preset_values();
        self.spawn(None, move || {
            let saved = crate::preset::save::save_values(&path, &values);
            JobDone::Saved {
                path,
                saved,
                skipped,
            }
        });
    }

    /// Exports every pass's shaders, every format, into the preset's
    /// `export/` folder on a loader thread (`export::job`, on a judge stack).
    /// Exports the passes `passes` picks (all of them, or one) into the
    /// preset's `export/` folder, on a loader thread.
    fn export_shaders(&mut self, passes: impl Fn(usize) -> bool) {
        let roots = self.preset.include_roots();
        let dir = self.preset.base_dir.join("export");
        let mut items: Vec<crate::export::job::Item> = Vec::new();
        for (_, pass) in self
            .preset
            .passes
            .iter()
            .enumerate()
            .filter(|(i, _)| passes(*i))
        {
            for (path, stage) in [
                (&pass.vertex, crate::stage::Stage::Vertex),
                (&pass.fragment, crate::stage::Stage::Fragment),
            ] {
                if !items.iter().any(|i| &i.path == path) {
                    items.push(crate::export::job::Item {
                        path: path.clone(),
                        stage,
                        include_roots: roots.clone(),
                    });
                }
            }
        }
        self.spawn(None, move || {
            let outcomes = crate::glsl::validate::with_judge_stack(|| {
                crate::export::job::run(&items, &crate::export::Format::ALL, &dir)
            });
            let (written, refused) = match outcomes {
                Ok(outcomes) => (
                    outcomes.iter().map(|o| o.written.len()).sum(),
                    outcomes
                        .iter()
                        .flat_map(|o| o.errors.iter().map(|e| (o.path.clone(), e.to_string())))
                        .collect(),
                ),
                Err(e) => (
                    0,
                    vec![(dir.clone(), format!("no thread to export on: {e}"))],
                ),
            };
            JobDone::Exported {
                dir,
                written,
                refused,
            }
        });
    }

    /// One stage of a pass in one text format, for the clipboard: judged
    /// and written on a loader thread, put on the clipboard when it comes
    /// back (`take_clipboard`).
    fn export_to_clipboard(
        &mut self,
        pass: usize,
        stage: crate::stage::Stage,
        format: crate::export::Format,
    ) {
        let Some(pass) = self.preset.passes.get(pass) else {
            return;
        };
        let path = match stage {
            crate::stage::Stage::Vertex => pass.vertex.clone(),
            _ => pass.fragment.clone(),
        };
        let roots = self.preset.include_roots();
        self.spawn(None, move || {
            let text = crate::glsl::validate::with_judge_stack(|| {
                crate::export::load(&path, stage, &roots)
                    .and_then(|e| e.write(format))
                    .map(|e| e.text().unwrap_or_default().to_string())
                    .map_err(|e| e.to_string())
            })
            .unwrap_or_else(|e| Err(format!("no thread to export on: {e}")));
            JobDone::Copied { path, format, text }
        });
    }

    /// Renders the view alone (no UI) offscreen at the last viewport's
    /// size and writes it on a loader thread.
    fn take_screenshot(&mut self) {
        let [_, _, w, h] = self.viewport;
        let (w, h) = if w > 0 && h > 0 {
            (w as u32, h as u32)
        } else {
            (640, 480)
        };
        let target = match Framebuffer::color_depth(&self.gl, w, h, TextureFormat::Rgba8) {
            Ok(t) => t,
            Err(e) => {
                self.problems
                    .report(Problem::new(ProblemKind::Screenshot, e));
                return;
            }
        };
        self.draw_views(Some(&target), [0, 0, w as i32, h as i32]);
        let rgba = target.read_rgba8_top_down();
        drop(target);
        // The deleted framebuffer may have been the cached binding.
        self.gl_state_changed();
        let path = self.next_screenshot_path();
        self.spawn(None, move || {
            let written = ImageTarget::parse(&path).and_then(|t| t.write(&rgba, w, h));
            JobDone::Screenshot { path, written }
        });
    }

    /// Starts the editor on a loader thread, which waits for it so that a
    /// failure (or a command that does not start) becomes a problem row.
    fn open_in_editor(&mut self, file: &Path, line: u32, column: u32) {
        let command =
            match EditorCommand::resolve(self.editor.as_deref(), |name| std::env::var(name).ok()) {
                Ok(c) => c,
                Err(e) => {
                    self.problems.report(Problem::new(ProblemKind::Editor, e));
                    return;
                }
            };
        self.problems.solved(ProblemKind::Editor, "");
        let invocation = command.invocation(file, line, column);
        self.spawn(None, move || {
            let status = std::process::Command::new(&invocation.program)
                .args(&invocation.args)
                .stdin(std::process::Stdio::null())
                .status();
            JobDone::Editor(match status {
                Ok(s) if s.success() => Ok(()),
                Ok(s) => Err(format!("`{invocation}` failed ({s})")),
                Err(e) => Err(format!("`{invocation}` did not start: {e}")),
            })
        });
    }

    // ---- drawing ----

    fn draw_views(&mut self, target: Option<&Framebuffer>, rect: [i32; 4]) {
        if !self.draw_comparison(target, rect) {
            self.renderer.render_viewport(target, rect);
        }
    }

    /// Points the camera at the whole scene, backed off until it fits.
    fn frame_scene(&mut self) {
        let bounds = self.renderer.bounds();
        if !bounds.is_empty() {
            self.renderer
                .camera
                .frame(bounds.center(), bounds.bounding_radius());
        }
    }

    fn renderers_mut(&mut self) -> impl Iterator<Item = &mut Renderer> {
        std::iter::once(&mut self.renderer).chain(self.compare.renderers_mut())
    }

    /// Pushes the user's tweaks (by name and type) to every renderer.
    fn apply_store(&mut self) {
        for report in self.store.apply(&mut self.renderer) {
            if report.state != UniformState::Applied {
                log::warn!("{report:?}");
            }
        }
        for pane in self.compare.renderers_mut() {
            self.store.apply(pane);
        }
    }

    fn glsl_type_of(&self, name: &str) -> Option<String> {
        self.specs
            .iter()
            .flatten()
            .find(|s| s.name == name)
            .map(|s| s.glsl_type.clone())
    }
}

/// Stage one of a scene load, with the folder lists (a loader thread's work).
fn load_scene(preset: Preset, wake: Wake) -> SceneLoad {
    match crate::render::assemble::load_scene(&preset) {
        Ok(loaded) => {
            let folders = FolderFiles::folders(&preset);
            let listed = Listed {
                watch: FolderWatch::new(&folders, wake),
                files: FolderFiles::list(&folders),
            };
            Ok((Box::new(preset), loaded, listed))
        }
        Err(e) => {
            let kind = match e {
                LoadError::Image { .. } => ProblemKind::Texture,
                _ => ProblemKind::Model,
            };
            Err(Box::new(Problem::load(kind, &e)))
        }
    }
}

fn texture_subject(material: usize, slot: TextureSlot) -> String {
    format!("material {material} {slot:?}")
}

fn render_error_text(e: &crate::render::RenderError) -> String {
    let lines: Vec<String> = e.diagnostics().iter().map(|d| d.to_string()).collect();
    if lines.is_empty() {
        e.to_string()
    } else {
        lines.join("\n")
    }
}

fn build_renderer(
    gl: &Rc<glow::Context>,
    preset: &Preset,
) -> anyhow::Result<(Renderer, Vec<(usize, ProgramError)>)> {
    Renderer::new_keeping_going(gl, preset, BTreeMap::new(), &mut FsLoader)
        .map_err(|e| anyhow::anyhow!("{}", render_error_text(&e)))
}

/// Watches the preset's files; without a watcher the workbench still runs.
fn start_reload(
    renderer: &Renderer,
    preset: &Preset,
    options: ReloadOptions,
    linker: Option<LinkerHandle>,
    wake: &Wake,
) -> Result<ReloadPipeline, crate::lab::watch::WatchError> {
    let wake = wake.clone();
    ReloadPipeline::new_linking(renderer, preset, options, linker, Box::new(move || wake()))
}

/// Passes whose programs were refused at build: their errors show (and
/// are logged), as after a refused save, until a good save. Without a
/// pipeline to carry them they become the workbench's own rows.
fn mark_refused(
    reload: &mut Option<ReloadPipeline>,
    problems: &mut Problems,
    refused: Vec<(usize, ProgramError)>,
) {
    for (pass, error) in refused {
        for d in error.diagnostics.iter().filter(|d| d.is_error()) {
            log::error!("{d}");
        }
        match reload {
            Some(reload) => reload.refused_at_start(pass, error),
            None => {
                for (i, d) in error.diagnostics.into_iter().enumerate() {
                    problems.report(Problem {
                        kind: ProblemKind::Shader,
                        subject: format!("pass {pass} #{i}"),
                        diagnostic: d,
                        file: None,
                    });
                }
            }
        }
    }
}

fn specs_of(renderer: &Renderer) -> Vec<Vec<ui::ControlSpec>> {
    (0..renderer.pass_count())
        .map(|i| ui::control_specs(renderer.program(i)))
        .collect()
}

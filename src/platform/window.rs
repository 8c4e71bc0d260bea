//! The window: winit 0.30's `ApplicationHandler`, a GL 3.3 core context
//! through glutin-winit, egui through egui-winit and egui_glow.
//!
//! This is the thin integration layer: it owns the event loop, the context
//! and the frame; the picture comes from `render`, the reloads from `lab`,
//! the panels from `ui`.

use std::collections::BTreeMap;
use std::num::NonZeroU32;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;
use std::time::Instant;

use glow::HasContext;
use glutin::config::{Config, ConfigTemplateBuilder, GlConfig};
use glutin::context::{
    ContextApi, ContextAttributesBuilder, GlProfile, NotCurrentGlContext, PossiblyCurrentContext,
    Version,
};
use glutin::display::{GetGlDisplay, GlDisplay};
use glutin::surface::{GlSurface, Surface, SwapInterval, WindowSurface};
use glutin_winit::{DisplayBuilder, GlWindow};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::keyboard::{Key, NamedKey};
use winit::raw_window_handle::HasWindowHandle;
use winit::window::{Window, WindowAttributes, WindowId};

use crate::diag::{Diagnostic, Origin, Severity};
use crate::glsl::source::FsLoader;
use crate::glsl::validate::Verdict;
use crate::lab::reload::{Applied, ReloadOptions, ReloadPipeline, ResourceKind};
use crate::lab::uniforms::UniformStore;
use crate::preset::Preset;
use crate::render::Renderer;
use crate::render::image_file::ImageTarget;
use crate::ui::{self, UiAction};

/// What the window opens and how long it stays.
#[derive(Debug, Clone)]
pub struct WindowOptions {
    pub preset: Preset,
    /// Exit after this many frames (smoke tests, screenshots from scripts).
    pub exit_after_frames: Option<u64>,
    /// Write the last frame there as PNG before exiting (with `exit_after_frames`).
    pub screenshot: Option<PathBuf>,
    pub vsync: bool,
    /// Programs side by side at start: 1, 2 (flat | Blinn-Phong) or 3 (… | the preset's).
    pub split: u32,
}

/// Wakes the event loop from other threads (the file watcher, the reload
/// worker, the loaders).
#[derive(Debug, Clone, Copy)]
pub enum Wake {
    Reload,
    Job,
}

/// Work done off the frame thread, finished on it.
enum Job {
    /// A decoded image for a material slot.
    Texture {
        material: usize,
        slot: crate::scene::material::TextureSlot,
        path: PathBuf,
        image: Result<crate::scene::loader::DecodedImage, crate::scene::loader::LoadError>,
    },
    /// The texts of files that diagnostics point into, for excerpts.
    Sources(Vec<(PathBuf, String)>),
    /// Something a loader thread could not do, for the error panel.
    Problem(Problem, String),
    /// A preset whose CPU scene (a model, say) is loaded.
    Scene {
        preset: Box<Preset>,
        loaded: Result<crate::render::assemble::LoadedScene, crate::scene::loader::LoadError>,
    },
}

/// What failed outside the shaders: shown in the error panel (not only
/// logged), one entry per kind, until that kind next succeeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Problem {
    Preset,
    Reload,
    Save,
    Screenshot,
    Texture,
    SplitView,
    HotReload,
}

impl Problem {
    fn label(self) -> &'static str {
        match self {
            Problem::Preset => "preset",
            Problem::Reload => "reload",
            Problem::Save => "save to preset",
            Problem::Screenshot => "screenshot",
            Problem::Texture => "texture",
            Problem::SplitView => "split view",
            Problem::HotReload => "hot reload is off",
        }
    }
}

/// Runs the window until it is closed (or `exit_after_frames` is reached).
pub fn run(options: WindowOptions) -> anyhow::Result<()> {
    let event_loop = EventLoop::<Wake>::with_user_event().build()?;
    let proxy = event_loop.create_proxy();
    let mut app = App {
        options,
        proxy,
        running: None,
        error: None,
    };
    event_loop.run_app(&mut app)?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

struct App {
    options: WindowOptions,
    proxy: EventLoopProxy<Wake>,
    running: Option<Running>,
    error: Option<anyhow::Error>,
}

/// Everything that exists while the window is open. Field order is drop
/// order: GL objects go before the context and surface.
struct Running {
    /// Stopped before the renderer it watches.
    reload: Option<ReloadPipeline>,
    /// Failures outside the shaders, for the error panel (see [`Problem`]).
    problems: Vec<(Problem, Diagnostic)>,
    store: UniformStore,
    preset: Preset,
    specs: Vec<Vec<ui::ControlSpec>>,
    status: ui::model::StatusModel,
    split: ui::model::SplitView,
    proxy: EventLoopProxy<Wake>,
    /// The other lighting models of a split view (flat, Blinn-Phong), same scene.
    side: Vec<Renderer>,
    /// Presets beside the open one, for the picker.
    preset_files: Vec<PathBuf>,
    /// Models (.obj) in the preset's folder and assets/, for the model picker.
    model_files: Vec<PathBuf>,
    /// Image files in the preset's folder, for texture slots.
    image_files: Vec<PathBuf>,
    jobs: (std::sync::mpsc::Sender<Job>, std::sync::mpsc::Receiver<Job>),
    /// File texts for the error panel's excerpts, read off the frame thread.
    sources: std::collections::HashMap<PathBuf, String>,
    renderer: Renderer,
    egui: egui_glow::EguiGlow,
    gl: Rc<glow::Context>,
    surface: Surface<WindowSurface>,
    context: PossiblyCurrentContext,
    window: Window,
    frames: u64,
    vsync: bool,
    /// Where the scene is drawn: the window minus the panels, in pixels.
    viewport: Option<[i32; 4]>,
    input: Input,
    last_frame: Instant,
    frame_ms: f32,
}

#[derive(Default)]
struct Input {
    orbiting: bool,
    panning: bool,
    cursor: Option<(f64, f64)>,
}

impl ApplicationHandler<Wake> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        match Running::new(event_loop, &self.options, &self.proxy) {
            Ok(r) => {
                r.window.request_redraw();
                self.running = Some(r);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn user_event(&mut self, event_loop: &ActiveEventLoop, _event: Wake) {
        let Some(r) = &mut self.running else {
            return;
        };
        r.finish_jobs();
        if let Err(e) = r.apply_reloads() {
            r.problem(Problem::Reload, &e);
            if self.options.exit_after_frames.is_some() {
                self.error = Some(e);
                event_loop.exit();
            }
        }
        r.window.request_redraw();
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(r) = &mut self.running else {
            return;
        };
        let response = r.egui.on_window_event(&r.window, &event);
        if response.repaint {
            r.window.request_redraw();
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let (Some(w), Some(h)) =
                    (NonZeroU32::new(size.width), NonZeroU32::new(size.height))
                {
                    r.surface.resize(&r.context, w, h);
                }
                r.window.request_redraw();
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = r.frame(&self.options) {
                    self.error = Some(e);
                    event_loop.exit();
                    return;
                }
                if self
                    .options
                    .exit_after_frames
                    .is_some_and(|n| r.frames >= n)
                {
                    event_loop.exit();
                    return;
                }
                r.window.request_redraw();
            }
            _ if response.consumed => {}
            WindowEvent::MouseInput { state, button, .. } => {
                let down = state == ElementState::Pressed;
                match button {
                    MouseButton::Left => r.input.orbiting = down,
                    MouseButton::Right | MouseButton::Middle => r.input.panning = down,
                    _ => {}
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let Some((x, y)) = r.input.cursor {
                    let (dx, dy) = ((position.x - x) as f32, (position.y - y) as f32);
                    if r.input.orbiting {
                        r.renderer.camera.orbit(-dx * 0.3, dy * 0.3);
                    } else if r.input.panning {
                        let h = r.window.inner_size().height.max(1) as f32;
                        r.renderer.camera.pan(-dx / h, dy / h);
                    }
                }
                r.input.cursor = Some((position.x, position.y));
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                r.renderer.camera.zoom(0.9f32.powf(lines));
            }
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed
                    && event.logical_key == Key::Named(NamedKey::F12) =>
            {
                r.take_screenshot(&self.options.preset.name);
            }
            // V toggles vsync.
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed
                    && event.logical_key == Key::Character("v".into()) =>
            {
                r.vsync = !r.vsync;
                let interval = if r.vsync {
                    SwapInterval::Wait(NonZeroU32::MIN)
                } else {
                    SwapInterval::DontWait
                };
                if let Err(e) = r.surface.set_swap_interval(&r.context, interval) {
                    log::warn!("vsync setting refused: {e}");
                }
            }
            _ => {}
        }
    }
}

impl Running {
    fn new(
        event_loop: &ActiveEventLoop,
        options: &WindowOptions,
        proxy: &EventLoopProxy<Wake>,
    ) -> anyhow::Result<Running> {
        let attributes = WindowAttributes::default()
            .with_title(format!("shadelab — {}", options.preset.name))
            .with_inner_size(winit::dpi::LogicalSize::new(1280.0, 800.0));
        let template = ConfigTemplateBuilder::new()
            .with_depth_size(24)
            .with_alpha_size(8);
        let (window, config) = DisplayBuilder::new()
            .with_window_attributes(Some(attributes))
            .build(event_loop, template, pick_config)
            .map_err(|e| anyhow::anyhow!("no GL configuration for a window: {e}"))?;
        let window = window.ok_or_else(|| anyhow::anyhow!("the window could not be created"))?;
        let handle = window.window_handle()?.as_raw();
        let display = config.display();
        let context_attributes = ContextAttributesBuilder::new()
            .with_profile(GlProfile::Core)
            .with_context_api(ContextApi::OpenGl(Some(Version::new(3, 3))))
            .build(Some(handle));
        // SAFETY: the handle is the live window's.
        let context = unsafe { display.create_context(&config, &context_attributes)? };
        let surface_attributes = window.build_surface_attributes(Default::default())?;
        // SAFETY: as above.
        let surface = unsafe { display.create_window_surface(&config, &surface_attributes)? };
        let context = context.make_current(&surface)?;
        let interval = if options.vsync {
            SwapInterval::Wait(NonZeroU32::MIN)
        } else {
            SwapInterval::DontWait
        };
        if let Err(e) = surface.set_swap_interval(&context, interval) {
            log::warn!("vsync setting refused: {e}");
        }
        let loader = |s: &std::ffi::CStr| display.get_proc_address(s);
        // SAFETY: the context is current; both glow tables call into it.
        let gl = Rc::new(unsafe { glow::Context::from_loader_function_cstr(loader) });
        // Broken shaders do not stop the window: their passes run a
        // placeholder and their errors show until a good save.
        let (mut renderer, refused) = build_renderer(&gl, &options.preset)?;
        // egui's painter must be destroyed by hand: made after the last `?`.
        let egui_gl = Arc::new(unsafe { glow::Context::from_loader_function_cstr(loader) });
        let egui = egui_glow::EguiGlow::new(
            event_loop,
            egui_gl,
            None,
            Some(window.scale_factor() as f32),
            true,
        );
        renderer.set_profiling(true);
        let (mut reload, reload_problem) = match start_reload(&renderer, &options.preset, proxy) {
            Ok(r) => (Some(r), None),
            Err(e) => {
                log::error!("hot reload is off: {e}");
                let message = format!("{}: {e}", Problem::HotReload.label());
                let d = Diagnostic::error(Origin::Workbench, message);
                (None, Some((Problem::HotReload, d)))
            }
        };
        for (pass, error) in refused {
            for d in error.diagnostics.iter().filter(|d| d.is_error()) {
                log::error!("{d}");
            }
            if let Some(reload) = &mut reload {
                reload.refused_at_start(pass, error);
            }
        }
        let store = UniformStore::new(crate::lab::uniforms::preset_key(&options.preset));
        let specs = specs_of(&renderer);
        let split = match options.split {
            2 => ui::model::SplitView::Two,
            3 => ui::model::SplitView::Three,
            _ => ui::model::SplitView::default(),
        };
        let mut running = Running {
            reload,
            problems: reload_problem.into_iter().collect(),
            store,
            preset: options.preset.clone(),
            specs,
            status: ui::model::StatusModel::default(),
            split: ui::model::SplitView::default(),
            proxy: proxy.clone(),
            side: Vec::new(),
            preset_files: presets_beside(&options.preset),
            model_files: files_beside(&options.preset, &["obj"]),
            image_files: files_beside(&options.preset, &["png", "jpg", "jpeg", "hdr"]),
            jobs: std::sync::mpsc::channel(),
            sources: std::collections::HashMap::new(),
            renderer,
            egui,
            gl,
            surface,
            context,
            window,
            frames: 0,
            vsync: options.vsync,
            viewport: None,
            input: Input::default(),
            last_frame: Instant::now(),
            frame_ms: 0.0,
        };
        running.set_split(split);
        running.request_sources();
        Ok(running)
    }

    fn frame(&mut self, options: &WindowOptions) -> anyhow::Result<()> {
        let size = self.window.inner_size();
        let (w, h) = (size.width.max(1), size.height.max(1));
        // The scene fills the part of the window the panels leave free.
        let rect = self.viewport.unwrap_or([0, 0, w as i32, h as i32]);
        if self.side.is_empty() {
            self.renderer.render_viewport(None, rect);
        } else {
            // Side by side, one camera and one light: the origin's comparison.
            let views = self.side.len() + usize::from(self.split.count() > self.side.len());
            let width = rect[2] / views as i32;
            for (i, side) in self.side.iter_mut().enumerate() {
                side.camera = self.renderer.camera;
                side.light = self.renderer.light;
                // Each renderer caches GL state; another one just changed it.
                side.state.invalidate();
                side.render_viewport(None, [rect[0] + width * i as i32, rect[1], width, rect[3]]);
            }
            if views > self.side.len() {
                self.renderer.state.invalidate();
                let x = rect[0] + width * self.side.len() as i32;
                self.renderer
                    .render_viewport(None, [x, rect[1], width, rect[3]]);
            }
        }
        if let Some(reload) = &mut self.reload {
            for (pass, timings) in reload.mark_first_frame(Instant::now()) {
                self.status.reload = timings.total().map(|total| ui::model::ReloadTiming {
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
        self.refresh_status();
        let mut actions = Vec::new();
        let mut central: Option<(egui::Rect, f32)> = None;
        let (specs, values, errors, status, scene, toolbar, scene_panel) = self.models();
        self.egui.run(&self.window, |ui| {
            egui::Panel::bottom("status")
                .show(ui, |ui| actions.extend(ui::panels::status_bar(ui, &status)));
            egui::Panel::right("workbench")
                .default_size(340.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        actions.extend(ui::panels::toolbar(ui, &toolbar));
                        ui.separator();
                        actions.extend(ui::panels::scene_controls(ui, &scene));
                        ui.separator();
                        if !errors.entries.is_empty() || errors.stale {
                            actions.extend(ui::panels::error_panel(ui, &errors));
                            ui.separator();
                        }
                        for (i, (specs, values)) in specs.iter().zip(&values).enumerate() {
                            if specs.iter().any(|s| !s.hidden) {
                                ui.push_id(i, |ui| {
                                    actions.extend(ui::panels::uniform_panel(ui, specs, values))
                                });
                            }
                        }
                        ui.separator();
                        egui::CollapsingHeader::new("Scene").show(ui, |ui| {
                            actions.extend(ui::panels::scene_panel(ui, &scene_panel))
                        });
                    });
                });
            central = Some((ui.available_rect_before_wrap(), ui.ctx().pixels_per_point()));
        });
        if let Some((r, ppp)) = central {
            let x = (r.min.x * ppp).round() as i32;
            let width = (r.width() * ppp).round() as i32;
            let height = (r.height() * ppp).round() as i32;
            // egui's y runs down from the top; GL's up from the bottom.
            let y = h as i32 - (r.max.y * ppp).round() as i32;
            if width > 0 && height > 0 {
                self.viewport = Some([x, y.max(0), width, height]);
            }
        }
        for action in actions {
            self.act(action, options);
        }
        self.egui.paint(&self.window);
        // egui drew with its own GL state: the cache must forget ours.
        self.renderer.state.invalidate();
        self.frames += 1;
        if options.exit_after_frames.is_some_and(|n| self.frames >= n)
            && let Some(path) = &options.screenshot
        {
            self.screenshot(path)?;
        }
        self.surface.swap_buffers(&self.context)?;
        let now = Instant::now();
        self.frame_ms = (now - self.last_frame).as_secs_f32() * 1000.0;
        self.last_frame = now;
        Ok(())
    }

    /// Swaps in programs the reload pipeline finished; reloads the preset
    /// when its file changed.
    fn apply_reloads(&mut self) -> anyhow::Result<()> {
        let Some(reload) = &mut self.reload else {
            return Ok(());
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
                }
                Applied::Kept { diagnostics, .. } => {
                    for d in diagnostics.iter().filter(|d| d.severity == Severity::Error) {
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
        // A changed model reloads the scene; a changed texture, every slot using it.
        let models: Vec<PathBuf> = self
            .preset
            .objects
            .iter()
            .filter_map(|o| match &o.shape {
                crate::preset::Shape::Model { path } => Some(path.clone()),
                _ => None,
            })
            .collect();
        if asset_changes
            .iter()
            .any(|c| models.iter().any(|m| same_file(m, c)))
        {
            self.reload_scene();
        }
        for path in asset_changes {
            let uses: Vec<(usize, crate::scene::material::TextureSlot)> = self
                .renderer
                .scene()
                .materials
                .iter()
                .enumerate()
                .flat_map(|(i, m)| {
                    crate::scene::material::TextureSlot::ALL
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
        if preset_changed && let Some(path) = self.preset.source.clone() {
            // Read on a loader thread; a broken preset save keeps the running picture.
            self.open_preset_file(path);
        }
        Ok(())
    }

    fn refresh_status(&mut self) {
        let fps = if self.frame_ms > 0.0 {
            1000.0 / self.frame_ms
        } else {
            0.0
        };
        self.status.fps = fps;
        self.status.frame_ms = self.frame_ms;
        self.status.passes = self
            .renderer
            .pass_gpu_ms()
            .into_iter()
            .map(|(kind, ms)| ui::model::PassTiming {
                label: kind.as_str().to_string(),
                gpu_ms: ms,
            })
            .collect();
        self.status.verdicts = (0..self.renderer.pass_count())
            .map(|i| {
                let (kind, ..) = self.renderer.pass_info(i);
                let mut verdict =
                    ui::model::PassVerdict::of(kind.as_str(), self.renderer.program(i));
                // The bar speaks of the latest build, as the banner does,
                // not of the program still drawing.
                if let Some(status) = self.reload.as_ref().and_then(|r| r.statuses().get(i))
                    && !status.current
                {
                    let failed_in = |path: &Path| {
                        status.diagnostics.iter().any(|d| {
                            d.is_error() && d.location.as_ref().is_some_and(|l| l.file == path)
                        })
                    };
                    let vertex = failed_in(&status.vertex);
                    if vertex {
                        verdict.vertex = Verdict::Error;
                    }
                    if !vertex || failed_in(&status.fragment) {
                        verdict.fragment = Verdict::Error;
                    }
                }
                verdict
            })
            .collect();
    }

    /// The panels' models, cloned out so egui's closure borrows nothing of `self`.
    #[allow(clippy::type_complexity)]
    fn models(
        &self,
    ) -> (
        Vec<Vec<ui::ControlSpec>>,
        Vec<ui::model::UniformValues>,
        ui::model::ErrorPanelModel,
        ui::model::StatusModel,
        ui::model::SceneControlsModel,
        ui::model::ToolbarModel,
        ui::model::ScenePanelModel,
    ) {
        let root = self
            .preset
            .source
            .as_ref()
            .and_then(|p| p.parent())
            .map(Path::to_path_buf);
        let values = self
            .specs
            .iter()
            .map(|specs| {
                let mut v = ui::model::UniformValues::resolve(
                    specs,
                    self.renderer.overrides(),
                    self.renderer.preset_uniforms(),
                );
                v.root = root.clone();
                v.image_files = self.image_files.clone();
                v.can_save = self.preset.source.is_some();
                // What the engine feeds, shown as it is fed.
                for (name, value) in self.engine_values() {
                    if !v.overridden.contains(name) {
                        v.current.insert(name.to_string(), value);
                    }
                }
                v
            })
            .collect();
        let mut errors = ui::model::ErrorPanelModel {
            root: root.clone(),
            ..Default::default()
        };
        // What the renderer passed over (values that set nothing, missing
        // textures) has no file line; it is listed first.
        for w in self.renderer.warnings() {
            errors.entries.push(ui::model::ErrorEntry::new(
                Diagnostic::warning(Origin::Render, w.clone()),
                None,
            ));
        }
        for (_, d) in &self.problems {
            errors
                .entries
                .push(ui::model::ErrorEntry::new(d.clone(), None));
        }
        if let Some(reload) = &self.reload {
            for status in reload.statuses() {
                errors.stale |= !status.current;
                errors.placeholder |= status.placeholder;
                for d in &status.diagnostics {
                    if d.severity == Severity::Note {
                        continue;
                    }
                    // Excerpts come from texts a loader thread read (see `request_sources`).
                    let text = d.location.as_ref().and_then(|l| self.sources.get(&l.file));
                    errors.entries.push(ui::model::ErrorEntry::new(
                        d.clone(),
                        text.map(String::as_str),
                    ));
                }
            }
        }
        let light = self.renderer.light;
        let current = self
            .preset_files
            .iter()
            .position(|p| Some(p) == self.preset.source.as_ref());
        let scene = ui::model::SceneControlsModel {
            presets: self
                .preset_files
                .iter()
                .map(|p| {
                    p.file_stem()
                        .unwrap_or_default()
                        .to_string_lossy()
                        .into_owned()
                })
                .collect(),
            current_preset: current,
            models: self
                .model_files
                .iter()
                .map(|p| {
                    p.file_name()
                        .unwrap_or_default()
                        .to_string_lossy()
                        .into_owned()
                })
                .collect(),
            light: ui::model::LightModel::from_direction(
                light.direction,
                light.color,
                light.intensity,
            ),
            ..Default::default()
        };
        let toolbar = ui::model::ToolbarModel { split: self.split };
        let mut panel = ui::model::ScenePanelModel::from_scene(self.renderer.scene());
        panel.root = root;
        panel.image_files = self.image_files.clone();
        panel.model_files = self.model_files.clone();
        (
            self.specs.clone(),
            values,
            errors,
            self.status.clone(),
            scene,
            toolbar,
            panel,
        )
    }

    fn act(&mut self, action: UiAction, _options: &WindowOptions) {
        match action {
            UiAction::SetUniform { name, value } => match self.glsl_type_of(&name) {
                Some(t) => {
                    self.store.set(&name, &t, value);
                    self.apply_store();
                }
                None => self.renderer.set_override(&name, Some(value)),
            },
            UiAction::ResetUniform { name } => match self.glsl_type_of(&name) {
                Some(t) => {
                    self.store.reset(&name, &t);
                    self.apply_store();
                }
                None => self.renderer.set_override(&name, None),
            },
            UiAction::SaveToPreset => {
                if let Some(path) = &self.preset.source {
                    let values: Vec<(String, Vec<f32>)> = self
                        .specs
                        .iter()
                        .flat_map(|specs| ui::values_to_save(specs, self.renderer.overrides()))
                        .collect();
                    match crate::preset::save::save_uniforms(path, &values) {
                        Ok(_) => self.solved(Problem::Save),
                        Err(e) => self.problem(Problem::Save, &e),
                    }
                }
            }
            UiAction::CopyLocation(text) => self.egui.egui_ctx.copy_text(text),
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
            }
            UiAction::SetSplitView(split) => self.set_split(split),
            UiAction::SelectPreset(i) => {
                if let Some(path) = self.preset_files.get(i).cloned() {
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
                if let Some(path) = self.model_files.get(i).cloned() {
                    self.open_model(path);
                }
            }
            UiAction::OpenModel(path) => self.open_model(path),
            UiAction::SetNodeTransform {
                node,
                rotation_deg,
                scale,
            } => {
                self.renderer
                    .set_node_transform(node, rotation_deg.into(), scale.into());
                for side in &mut self.side {
                    side.set_node_transform(node, rotation_deg.into(), scale.into());
                }
            }
            UiAction::SetMaterialParam {
                material,
                name,
                value,
            } => {
                self.renderer.set_material_param(material, name, &value);
                for side in &mut self.side {
                    side.set_material_param(material, name, &value);
                }
            }
            UiAction::Screenshot => self.take_screenshot(&self.preset.name.clone()),
        }
    }

    /// The values the engine feeds itself (semantic uniforms).
    fn engine_values(&self) -> Vec<(&'static str, Vec<f32>)> {
        let light = self.renderer.light;
        let (time, frame) = self.renderer.clock();
        vec![
            ("lightDir", light.to_light().to_array().to_vec()),
            ("lightColor", light.color.to_array().to_vec()),
            ("lightIntensity", vec![light.intensity]),
            ("eyePos", self.renderer.camera.eye().to_array().to_vec()),
            ("time", vec![time]),
            ("frame", vec![frame as f32]),
        ]
    }

    /// Reads, on a thread, the files the current diagnostics point into.
    fn request_sources(&mut self) {
        let Some(reload) = &self.reload else {
            return;
        };
        let files: Vec<PathBuf> = reload
            .statuses()
            .iter()
            .flat_map(|s| s.diagnostics.iter())
            .filter_map(|d| d.location.as_ref().map(|l| l.file.clone()))
            .collect();
        if files.is_empty() {
            return;
        }
        let sender = self.jobs.0.clone();
        let proxy = self.proxy.clone();
        std::thread::spawn(move || {
            let texts = files
                .into_iter()
                .filter_map(|f| crate::glsl::source::read_source(&f).ok().map(|t| (f, t)))
                .collect();
            let _ = sender.send(Job::Sources(texts));
            let _ = proxy.send_event(Wake::Job);
        });
    }

    /// Opens another preset: read and load on a loader thread, assembled in
    /// `finish_jobs`; the running picture stays until then.
    fn open_preset_file(&mut self, path: PathBuf) {
        let sender = self.jobs.0.clone();
        let proxy = self.proxy.clone();
        let include_roots = self.preset.extra_include_roots.clone();
        std::thread::spawn(move || {
            match Preset::load(&path) {
                Ok(mut preset) => {
                    preset.extra_include_roots = include_roots;
                    let loaded = crate::render::assemble::load_scene(&preset);
                    let _ = sender.send(Job::Scene {
                        preset: Box::new(preset),
                        loaded,
                    });
                }
                Err(e) => {
                    let _ = sender.send(Job::Problem(Problem::Preset, e.to_string()));
                }
            }
            let _ = proxy.send_event(Wake::Job);
        });
    }

    /// Reloads the scene (a model file changed) on a loader thread; the
    /// running picture stays until it is ready.
    fn reload_scene(&mut self) {
        self.load_scene_async(self.preset.clone());
    }

    /// Stage one of a scene load on a thread; `finish_jobs` does stage two.
    fn load_scene_async(&self, preset: Preset) {
        let sender = self.jobs.0.clone();
        let proxy = self.proxy.clone();
        std::thread::spawn(move || {
            let loaded = crate::render::assemble::load_scene(&preset);
            let _ = sender.send(Job::Scene {
                preset: Box::new(preset),
                loaded,
            });
            let _ = proxy.send_event(Wake::Job);
        });
    }

    /// Pushes the user's tweaks (by name and type) to every renderer.
    fn apply_store(&mut self) {
        for report in self.store.apply(&mut self.renderer) {
            if report.state != crate::lab::uniforms::UniformState::Applied {
                log::warn!("{report:?}");
            }
        }
        for side in &mut self.side {
            self.store.apply(side);
        }
    }

    /// Decodes an image on a thread; `finish_jobs` uploads it.
    fn load_texture(
        &mut self,
        material: usize,
        slot: crate::scene::material::TextureSlot,
        file: Option<PathBuf>,
    ) {
        let Some(path) = file else {
            self.renderer.clear_material_texture(material, slot);
            return;
        };
        let sender = self.jobs.0.clone();
        let proxy = self.proxy.clone();
        std::thread::spawn(move || {
            let image = crate::scene::loader::decode_image(&path, slot.is_srgb());
            let _ = sender.send(Job::Texture {
                material,
                slot,
                path,
                image,
            });
            let _ = proxy.send_event(Wake::Job);
        });
    }

    /// Loads a model into the scene (in place of the preset's objects) on a
    /// thread; `finish_jobs` assembles it.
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
    }

    /// Finishes, on the GL thread, what the loader threads prepared.
    fn finish_jobs(&mut self) {
        while let Ok(job) = self.jobs.1.try_recv() {
            match job {
                Job::Texture {
                    material,
                    slot,
                    path,
                    image,
                } => match image {
                    Ok(img) => {
                        match self
                            .renderer
                            .set_material_texture(material, slot, &path, &img)
                        {
                            Ok(_) => self.solved(Problem::Texture),
                            Err(e) => {
                                self.problem(Problem::Texture, &format!("{}: {e}", path.display()))
                            }
                        }
                        for side in &mut self.side {
                            let _ = side.set_material_texture(material, slot, &path, &img);
                        }
                    }
                    // A bad image keeps the current one.
                    Err(e) => self.problem(Problem::Texture, &e),
                },
                Job::Problem(kind, message) => self.problem(kind, &message),
                Job::Sources(texts) => self.sources.extend(texts),
                Job::Scene { preset, loaded } => match loaded {
                    Ok(loaded) => match Renderer::with_scene(
                        &self.gl,
                        &preset,
                        loaded,
                        self.renderer.overrides().clone(),
                        &mut FsLoader,
                    ) {
                        Ok(mut r) => {
                            r.set_profiling(true);
                            // The same preset reloaded (a model changed) keeps the view.
                            if preset.source == self.preset.source {
                                r.camera = self.renderer.camera;
                                r.light = self.renderer.light;
                            }
                            self.reload = None;
                            self.renderer = r;
                            self.specs = specs_of(&self.renderer);
                            self.reload = match start_reload(&self.renderer, &preset, &self.proxy) {
                                Ok(r) => {
                                    self.solved(Problem::HotReload);
                                    Some(r)
                                }
                                Err(e) => {
                                    self.problem(Problem::HotReload, &e);
                                    None
                                }
                            };
                            self.store.select(crate::lab::uniforms::preset_key(&preset));
                            self.preset = *preset;
                            self.apply_store();
                            self.set_split(self.split);
                            self.window
                                .set_title(&format!("shadelab — {}", self.preset.name));
                            self.solved(Problem::Preset);
                        }
                        Err(e) => self.problem(Problem::Preset, &e),
                    },
                    Err(e) => self.problem(Problem::Preset, &e),
                },
            }
        }
    }

    /// Builds (or drops) the flat and Blinn-Phong renderers of a split view.
    fn set_split(&mut self, split: ui::model::SplitView) {
        self.split = split;
        self.side.clear();
        let models: &[&str] = match split.count() {
            2 | 3 => &["flat.frag", "blinn_phong.frag"],
            _ => &[],
        };
        for fragment in models {
            let mut preset = self.preset.clone();
            let shader = preset.shader_dir.join(fragment);
            for pass in preset
                .passes
                .iter_mut()
                .filter(|p| p.kind == crate::preset::PassKind::Forward)
            {
                pass.fragment = shader.clone();
            }
            match build_renderer(&self.gl, &preset) {
                Ok((mut r, refused)) => {
                    for (_, e) in refused {
                        self.problem(Problem::SplitView, &e);
                    }
                    self.store.apply(&mut r);
                    self.side.push(r);
                }
                Err(e) => self.problem(Problem::SplitView, &e),
            }
        }
    }

    fn glsl_type_of(&self, name: &str) -> Option<String> {
        self.specs
            .iter()
            .flatten()
            .find(|s| s.name == name)
            .map(|s| s.glsl_type.clone())
    }

    fn take_screenshot(&mut self, preset_name: &str) {
        let name = screenshot_name(preset_name);
        match self.screenshot(&name) {
            Ok(()) => {
                log::info!("screenshot written to {}", name.display());
                self.solved(Problem::Screenshot);
            }
            Err(e) => self.problem(Problem::Screenshot, &e),
        }
    }

    /// Shows a failure in the error panel (and the log) until its kind
    /// next succeeds.
    fn problem(&mut self, kind: Problem, e: &dyn std::fmt::Display) {
        let message = format!("{}: {e}", kind.label());
        log::error!("{message}");
        self.problems.retain(|(k, _)| *k != kind);
        self.problems
            .push((kind, Diagnostic::error(Origin::Workbench, message)));
    }

    fn solved(&mut self, kind: Problem) {
        self.problems.retain(|(k, _)| *k != kind);
    }

    /// Writes the back buffer (the frame just drawn) as PNG or JPEG, by
    /// the path's extension; the file is replaced whole or not at all.
    fn screenshot(&self, path: &Path) -> anyhow::Result<()> {
        let target = ImageTarget::parse(path)?;
        let size = self.window.inner_size();
        let (w, h) = (size.width.max(1), size.height.max(1));
        let mut pixels = vec![0u8; (w * h * 4) as usize];
        // SAFETY: reads the bound default framebuffer into a buffer of the right size.
        unsafe {
            self.gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            self.gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
            self.gl.read_pixels(
                0,
                0,
                w as i32,
                h as i32,
                glow::RGBA,
                glow::UNSIGNED_BYTE,
                glow::PixelPackData::Slice(Some(&mut pixels)),
            );
        }
        let row = (w * 4) as usize;
        let flipped: Vec<u8> = pixels.chunks(row).rev().flatten().copied().collect();
        Ok(target.write(&flipped, w, h)?)
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        self.egui.destroy();
    }
}

fn build_renderer(
    gl: &Rc<glow::Context>,
    preset: &Preset,
) -> anyhow::Result<(Renderer, Vec<(usize, crate::render::program::ProgramError)>)> {
    Renderer::new_keeping_going(gl, preset, BTreeMap::new(), &mut FsLoader).map_err(|e| {
        let lines: Vec<String> = e.diagnostics().iter().map(|d| d.to_string()).collect();
        if lines.is_empty() {
            anyhow::anyhow!("{e}")
        } else {
            anyhow::anyhow!("{}", lines.join("\n"))
        }
    })
}

/// Watches the preset's files; without a watcher the window still runs.
fn start_reload(
    renderer: &Renderer,
    preset: &Preset,
    proxy: &EventLoopProxy<Wake>,
) -> Result<ReloadPipeline, crate::lab::watch::WatchError> {
    let proxy = proxy.clone();
    let wake = Box::new(move || {
        let _ = proxy.send_event(Wake::Reload);
    });
    ReloadPipeline::new(renderer, preset, ReloadOptions::default(), wake)
}

fn same_file(a: &Path, b: &Path) -> bool {
    a == b || matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}

/// The `.toml` files in the preset's folder, sorted (read once, at start).
fn presets_beside(preset: &Preset) -> Vec<PathBuf> {
    let Some(dir) = preset.source.as_ref().and_then(|p| p.parent()) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "toml"))
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

/// Files with these extensions in the preset's folder and in `assets/` beside it (read at start).
fn files_beside(preset: &Preset, extensions: &[&str]) -> Vec<PathBuf> {
    let Some(dir) = preset.source.as_ref().and_then(|p| p.parent()) else {
        return Vec::new();
    };
    let mut files = Vec::new();
    for d in [dir.to_path_buf(), dir.join("assets"), dir.join("../assets")] {
        if let Ok(rd) = std::fs::read_dir(&d) {
            files.extend(rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| {
                p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| extensions.contains(&e.to_ascii_lowercase().as_str()))
            }));
        }
    }
    files.sort();
    files
}

fn specs_of(renderer: &Renderer) -> Vec<Vec<ui::ControlSpec>> {
    (0..renderer.pass_count())
        .map(|i| ui::control_specs(renderer.program(i)))
        .collect()
}

/// The config with the most samples among those with depth, as usual.
fn pick_config(configs: Box<dyn Iterator<Item = Config> + '_>) -> Config {
    configs
        .reduce(|best, c| {
            if c.num_samples() > best.num_samples() {
                c
            } else {
                best
            }
        })
        .expect("the display offers no GL configuration")
}

/// `PRESET-YYYYmmdd-HHMMSS.png` in the current folder.
fn screenshot_name(preset: &str) -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let slug: String = preset
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    PathBuf::from(format!("{slug}-{secs}.png"))
}

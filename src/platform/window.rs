//! The window: winit 0.30's `ApplicationHandler`, a GL 3.3 core context
//! through glutin-winit, egui through egui-winit and egui_glow.
//!
//! Only the integration lives here: the event loop, the context and
//! surface, input translated into camera moves, the panels drawn from the
//! workbench's model and their actions handed back. What the application
//! does is `app::Workbench`'s.

use std::num::NonZeroU32;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::Arc;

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

use crate::app::{Workbench, WorkbenchOptions, capture};
use crate::lab::Linker;
use crate::platform::shared::SharedContext;
use crate::preset::Preset;
use crate::render::image_file::ImageTarget;
use crate::ui::{self, SplitView, UiAction};

/// What the window opens and how long it stays.
#[derive(Debug, Clone)]
pub struct WindowOptions {
    pub preset: Preset,
    /// Exit after this many frames (smoke tests, screenshots from scripts).
    pub exit_after_frames: Option<u64>,
    /// Write the last frame there as PNG before exiting (with `exit_after_frames`).
    pub screenshot: Option<PathBuf>,
    pub vsync: bool,
    /// The view at start: one lighting model, 2 to 4 panes, or a wipe.
    pub split: SplitView,
    /// The "open in editor" command template (`code -g {file}:{line}:{col}`).
    pub editor: Option<String>,
}

/// Wakes the event loop from the workbench's threads (the file watcher,
/// the reload worker, the loaders).
#[derive(Debug, Clone, Copy)]
pub struct Wake;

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
    workbench: Workbench,
    egui: egui_glow::EguiGlow,
    gl: Rc<glow::Context>,
    surface: Surface<WindowSurface>,
    context: PossiblyCurrentContext,
    window: Window,
    title: String,
    frames: u64,
    vsync: bool,
    /// Where the scene is drawn: the window minus the panels, in pixels.
    viewport: Option<[i32; 4]>,
    input: Input,
}

#[derive(Default)]
struct Input {
    orbiting: bool,
    panning: bool,
    shift: bool,
    control: bool,
    cursor: Option<(f64, f64)>,
    /// Where the left button went down in the view, until the pointer
    /// moves far enough to make it a drag: a release there is a click.
    click_from: Option<(f64, f64)>,
}

/// How far (window pixels) a press may move and still be a click.
const CLICK_SLOP: f64 = 4.0;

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

    fn user_event(&mut self, _event_loop: &ActiveEventLoop, _event: Wake) {
        if let Some(r) = &mut self.running {
            r.workbench.poll();
            r.window.request_redraw();
        }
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
            WindowEvent::DroppedFile(path) => r.workbench.apply(UiAction::DropFile(path)),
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
            // A release always ends a drag, wherever the pointer is.
            WindowEvent::MouseInput {
                state: ElementState::Released,
                button,
                ..
            } => {
                match button {
                    MouseButton::Left => {
                        r.input.orbiting = false;
                        if r.input.click_from.take().is_some() {
                            r.send_click();
                        }
                    }
                    MouseButton::Right | MouseButton::Middle => r.input.panning = false,
                    _ => {}
                }
                r.send_pointer();
            }
            WindowEvent::ModifiersChanged(modifiers) => {
                r.input.shift = modifiers.state().shift_key();
                r.input.control = modifiers.state().control_key();
            }
            _ if response.consumed => {}
            // Scroll and drag go to the panels or the view, never both.
            WindowEvent::MouseInput { button, .. } if !r.pointer_over_ui() => {
                match button {
                    MouseButton::Left => {
                        r.input.orbiting = true;
                        r.input.click_from = r.input.cursor;
                    }
                    MouseButton::Right | MouseButton::Middle => r.input.panning = true,
                    _ => {}
                }
                r.send_pointer();
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let Some((x, y)) = r.input.cursor {
                    let (dx, dy) = ((position.x - x) as f32, (position.y - y) as f32);
                    if r.input.orbiting {
                        r.workbench.orbit_camera(-dx * 0.3, dy * 0.3);
                    } else if r.input.panning {
                        let h = r.window.inner_size().height.max(1) as f32;
                        r.workbench.pan_camera(-dx / h, dy / h);
                    }
                }
                r.input.cursor = Some((position.x, position.y));
                if let Some((x, y)) = r.input.click_from
                    && (position.x - x).hypot(position.y - y) > CLICK_SLOP
                {
                    r.input.click_from = None;
                }
                if r.input.orbiting || r.input.panning || !r.pointer_over_ui() {
                    r.send_pointer();
                }
            }
            WindowEvent::MouseWheel { delta, .. } if !r.pointer_over_ui() => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                r.workbench.zoom_camera(0.9f32.powf(lines));
            }
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                let action = match &event.logical_key {
                    Key::Named(NamedKey::F12) if r.input.shift => Some(UiAction::ScreenshotWithUi),
                    Key::Named(NamedKey::F12) => Some(UiAction::Screenshot),
                    Key::Named(NamedKey::F11) => Some(UiAction::ToggleFullscreen),
                    Key::Named(NamedKey::Tab) => Some(UiAction::ToggleUi),
                    // V toggles vsync (the window's own setting).
                    Key::Character(c) if c.as_str() == "v" => {
                        r.vsync = !r.vsync;
                        let refused = set_vsync(&r.surface, &r.context, r.vsync).err();
                        Some(UiAction::VsyncSet {
                            on: r.vsync,
                            refused,
                        })
                    }
                    _ => None,
                };
                if let Some(action) = action {
                    r.workbench.apply(action);
                    r.window.request_redraw();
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
        let title = format!("shadelab — {}", options.preset.name);
        let attributes = WindowAttributes::default()
            .with_title(title.clone())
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
        if let Err(e) = set_vsync(&surface, &context, options.vsync) {
            // Before the workbench exists: the toggle (V) reports later refusals.
            log::warn!("vsync setting refused: {e}");
        }
        let loader = |s: &std::ffi::CStr| display.get_proc_address(s);
        // SAFETY: the context is current; both glow tables call into it.
        let gl = Rc::new(unsafe { glow::Context::from_loader_function_cstr(loader) });
        let mut workbench_options = WorkbenchOptions::new(options.preset.clone());
        workbench_options.split = options.split;
        workbench_options.editor = options.editor.clone();
        // Reloads compile and link in a second context sharing this one's
        // objects, so that the frame loop keeps drawing meanwhile.
        let linker = SharedContext::new(&display, &config, &context, GlProfile::Core)
            .and_then(Linker::new)
            .map_err(|e| log::warn!("{e}; reloads compile and link on the frame thread"))
            .ok();
        let proxy = proxy.clone();
        let workbench = Workbench::with_linker(&gl, workbench_options, linker, move || {
            let _ = proxy.send_event(Wake);
        })?;
        // egui's painter must be destroyed by hand: made after the last `?`.
        let egui_gl = Arc::new(unsafe { glow::Context::from_loader_function_cstr(loader) });
        let egui = egui_glow::EguiGlow::new(
            event_loop,
            egui_gl,
            None,
            Some(window.scale_factor() as f32),
            true,
        );
        Ok(Running {
            workbench,
            egui,
            gl,
            surface,
            context,
            window,
            title,
            frames: 0,
            vsync: options.vsync,
            viewport: None,
            input: Input::default(),
        })
    }

    fn frame(&mut self, options: &WindowOptions) -> anyhow::Result<()> {
        let size = self.window.inner_size();
        let (w, h) = (size.width.max(1), size.height.max(1));
        // The scene fills the part of the window the panels left free last frame.
        let rect = self.viewport.unwrap_or([0, 0, w as i32, h as i32]);
        self.workbench.render(None, rect);
        let model = self.workbench.model();
        let mut actions = Vec::new();
        let mut central: Option<(egui::Rect, f32)> = None;
        self.egui.run(&self.window, |ui| {
            let (panel_actions, rect) = ui::workbench(ui, &model);
            actions = panel_actions;
            central = Some((rect, ui.ctx().pixels_per_point()));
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
            match action {
                // The clipboard is the window's.
                UiAction::CopyLocation(text) => self.egui.egui_ctx.copy_text(text),
                action => self.workbench.apply(action),
            }
        }
        if let Some(text) = self.workbench.take_clipboard() {
            self.egui.egui_ctx.copy_text(text);
        }
        if model.title != self.title {
            self.window.set_title(&model.title);
            self.title = model.title;
        }
        self.egui.paint(&self.window);
        // egui drew with its own GL state: the caches must forget ours.
        self.workbench.gl_state_changed();
        if let Some(path) = self.workbench.take_window_capture() {
            let rgba = capture::read_default_framebuffer(&self.gl, w, h);
            self.workbench.save_window_capture(path, rgba, w, h);
        }
        if model.view.fullscreen != self.window.fullscreen().is_some() {
            self.window.set_fullscreen(
                model
                    .view
                    .fullscreen
                    .then_some(winit::window::Fullscreen::Borderless(None)),
            );
        }
        self.frames += 1;
        if options.exit_after_frames.is_some_and(|n| self.frames >= n)
            && let Some(path) = &options.screenshot
        {
            // The whole window, UI included, as scripts expect; written
            // here because the process exits right after.
            let rgba = capture::read_default_framebuffer(&self.gl, w, h);
            ImageTarget::parse(path)?.write(&rgba, w, h)?;
        }
        self.surface.swap_buffers(&self.context)?;
        Ok(())
    }
}

impl Running {
    /// egui has the pointer: over a panel or a label, or dragging in one.
    fn pointer_over_ui(&self) -> bool {
        let ctx = &self.egui.egui_ctx;
        ctx.is_pointer_over_egui() || ctx.egui_wants_pointer_input()
    }

    /// A click in the view selects what is under it; Ctrl+click probes
    /// the pixel.
    fn send_click(&mut self) {
        if let Some(position) = self.pointer_gl() {
            self.workbench.apply(if self.input.control {
                UiAction::ProbeAt(position)
            } else {
                UiAction::PickAt(position)
            });
        }
    }

    /// The pointer in window pixels from the bottom-left (GL's y up).
    fn pointer_gl(&self) -> Option<[f32; 2]> {
        let (x, y) = self.input.cursor?;
        let height = self.window.inner_size().height as f64;
        Some([x as f32, (height - y) as f32])
    }

    /// The pointer and buttons, for the `mouse` uniform (GL's y up).
    fn send_pointer(&mut self) {
        let Some(position) = self.pointer_gl() else {
            return;
        };
        self.workbench.apply(UiAction::Pointer {
            position,
            left: self.input.orbiting,
            right: self.input.panning,
        });
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        self.egui.destroy();
    }
}

/// Sets the swap interval; `Err` says why the driver refused.
fn set_vsync(
    surface: &Surface<WindowSurface>,
    context: &PossiblyCurrentContext,
    on: bool,
) -> Result<(), String> {
    let interval = if on {
        SwapInterval::Wait(NonZeroU32::MIN)
    } else {
        SwapInterval::DontWait
    };
    surface
        .set_swap_interval(context, interval)
        .map_err(|e| e.to_string())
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

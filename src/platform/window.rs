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

use crate::glsl::source::FsLoader;
use crate::preset::Preset;
use crate::render::Renderer;

/// What the window opens and how long it stays.
#[derive(Debug, Clone)]
pub struct WindowOptions {
    pub preset: Preset,
    /// Exit after this many frames (smoke tests, screenshots from scripts).
    pub exit_after_frames: Option<u64>,
    /// Write the last frame there as PNG before exiting (with `exit_after_frames`).
    pub screenshot: Option<PathBuf>,
    pub vsync: bool,
}

/// Wakes the event loop from other threads (the file watcher, the reload worker).
#[derive(Debug, Clone, Copy)]
pub enum Wake {
    Reload,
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
    #[allow(dead_code)]
    proxy: EventLoopProxy<Wake>,
    running: Option<Running>,
    error: Option<anyhow::Error>,
}

/// Everything that exists while the window is open. Field order is drop
/// order: GL objects go before the context and surface.
struct Running {
    renderer: Renderer,
    egui: egui_glow::EguiGlow,
    gl: Rc<glow::Context>,
    surface: Surface<WindowSurface>,
    context: PossiblyCurrentContext,
    window: Window,
    frames: u64,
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
        match Running::new(event_loop, &self.options) {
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
        if let Some(r) = &self.running {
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
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                if event.logical_key == Key::Named(NamedKey::F12) {
                    let name = screenshot_name(&self.options.preset.name);
                    if let Err(e) = r.screenshot(&name) {
                        log::error!("screenshot: {e}");
                    } else {
                        log::info!("screenshot written to {}", name.display());
                    }
                }
            }
            _ => {}
        }
    }
}

impl Running {
    fn new(event_loop: &ActiveEventLoop, options: &WindowOptions) -> anyhow::Result<Running> {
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
        let egui_gl = Arc::new(unsafe { glow::Context::from_loader_function_cstr(loader) });
        let egui = egui_glow::EguiGlow::new(
            event_loop,
            egui_gl,
            None,
            Some(window.scale_factor() as f32),
            true,
        );
        let renderer = Renderer::new(&gl, &options.preset, BTreeMap::new(), &mut FsLoader)
            .map_err(|e| {
                let lines: Vec<String> = e.diagnostics().iter().map(|d| d.to_string()).collect();
                if lines.is_empty() {
                    anyhow::anyhow!("{e}")
                } else {
                    anyhow::anyhow!("{}", lines.join("\n"))
                }
            })?;
        Ok(Running {
            renderer,
            egui,
            gl,
            surface,
            context,
            window,
            frames: 0,
            input: Input::default(),
            last_frame: Instant::now(),
            frame_ms: 0.0,
        })
    }

    fn frame(&mut self, options: &WindowOptions) -> anyhow::Result<()> {
        let size = self.window.inner_size();
        let (w, h) = (size.width.max(1), size.height.max(1));
        self.renderer.render(None, w, h);
        // egui drew with its own state: forget ours.
        let frame_ms = self.frame_ms;
        let preset_name = options.preset.name.clone();
        self.egui.run(&self.window, |ui| {
            egui::Area::new(egui::Id::unique("status"))
                .anchor(egui::Align2::LEFT_BOTTOM, [8.0, -8.0])
                .show(ui.ctx(), |ui| {
                    ui.label(format!("{preset_name} · {frame_ms:.1} ms"));
                });
        });
        self.egui.paint(&self.window);
        self.renderer.state.invalidate();
        self.frames += 1;
        if options.exit_after_frames.is_some_and(|n| self.frames >= n) {
            if let Some(path) = &options.screenshot {
                self.screenshot(path)?;
            }
        }
        self.surface.swap_buffers(&self.context)?;
        let now = Instant::now();
        self.frame_ms = (now - self.last_frame).as_secs_f32() * 1000.0;
        self.last_frame = now;
        Ok(())
    }

    /// Writes the back buffer (the frame just drawn) as PNG.
    fn screenshot(&self, path: &Path) -> anyhow::Result<()> {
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
        image::save_buffer(path, &flipped, w, h, image::ExtendedColorType::Rgba8)
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        self.egui.destroy();
    }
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

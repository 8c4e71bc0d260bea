//! A headless OpenGL ES 3 context, as `platform::headless` makes desktop
//! ones: EGL's device platform, no surface. glutin binds
//! `EGL_OPENGL_ES_API` for a `ContextApi::Gles` context.

use std::rc::Rc;

use glow::HasContext;
use glutin::api::egl::context::PossiblyCurrentContext;
use glutin::api::egl::device::Device;
use glutin::api::egl::display::Display;
use glutin::config::{Api, ConfigSurfaceTypes, ConfigTemplateBuilder};
use glutin::context::{ContextApi, ContextAttributesBuilder, Version};
use glutin::prelude::*;

/// Fields drop in order: the function table, the context, the display.
pub struct Gles {
    pub gl: Rc<glow::Context>,
    _context: PossiblyCurrentContext,
    _display: Display,
}

impl Gles {
    /// An ES 3.0 (or later) context on the first EGL device that gives one.
    pub fn new() -> Result<Gles, String> {
        let devices = Device::query_devices().map_err(|e| format!("no EGL devices: {e}"))?;
        let mut tried = Vec::new();
        for device in devices {
            match Self::on_device(&device) {
                Ok(gles) => return Ok(gles),
                Err(e) => tried.push(e),
            }
        }
        Err(format!("no EGL device gave GLES 3: {}", tried.join("; ")))
    }

    fn on_device(device: &Device) -> Result<Gles, String> {
        // SAFETY: no native display is passed.
        let display = unsafe { Display::with_device(device, None) }.map_err(|e| e.to_string())?;
        let template = ConfigTemplateBuilder::new()
            .with_api(Api::GLES3)
            .with_surface_type(ConfigSurfaceTypes::empty())
            .build();
        // SAFETY: the template names no native window.
        let config = unsafe { display.find_configs(template) }
            .map_err(|e| e.to_string())?
            .next()
            .ok_or("no GLES 3 config")?;
        let attributes = ContextAttributesBuilder::new()
            .with_context_api(ContextApi::Gles(Some(Version::new(3, 0))))
            .build(None);
        // SAFETY: the config came from this display; no window is involved.
        let context = unsafe { display.create_context(&config, &attributes) }
            .map_err(|e| e.to_string())?
            .make_current_surfaceless()
            .map_err(|e| e.to_string())?;
        // SAFETY: the context is current on this thread.
        let gl = unsafe {
            glow::Context::from_loader_function_cstr(|name| display.get_proc_address(name))
        };
        Ok(Gles {
            gl: Rc::new(gl),
            _context: context,
            _display: display,
        })
    }

    /// `GL_VERSION`, e.g. `OpenGL ES 3.2 Mesa 22.3.6`.
    pub fn version(&self) -> String {
        // SAFETY: the context is current; GL_VERSION is a valid query.
        unsafe { self.gl.get_parameter_string(glow::VERSION) }
    }
}

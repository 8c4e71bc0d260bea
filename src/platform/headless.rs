//! A GL context with no window and no display server, for checking shaders
//! against the real driver from the command line, in tests and on CI.
//!
//! We go through EGL's *device* platform (`EGL_EXT_platform_device`) rather
//! than a window system, and make the context current without any surface
//! (`EGL_KHR_surfaceless_context`): compiling and linking needs no framebuffer.
//!
//! One context is current per thread: making a second `HeadlessGl` leaves
//! the first one not current, so call [`HeadlessGl::make_current`] before
//! going back to it.
//!
//! # What Mesa accepts (found by experiment)
//!
//! Mesa 22.3.6, llvmpipe (LLVM 15), no display. Asked for 3.3, it gives
//! `4.5 (Core Profile)` and `4.5 (Compatibility Profile)` contexts.
//! `tests/gl_headless.rs` (`mesa_profile_observations`) pins these:
//!
//! - A **core** context compiles `#version 110`, `120`, `130` and `140`.
//!   1.30 sources even keep the old built-ins there (`gl_ModelViewMatrix`,
//!   `gl_FragColor`); 1.40 loses `gl_ModelViewMatrix` (undeclared). Any
//!   `#version N compatibility` line is refused outright on line 1
//!   ("the compatibility profile is not supported").
//! - A **compatibility** context compiles all of those, 1.40 with the old
//!   built-ins (ARB_compatibility), and `#version 330 compatibility`. It
//!   still holds a `#version 330 core` source to the core language:
//!   `gl_ModelViewMatrix` there is undeclared, as in a core context.
//! - Both are lax about deprecated-but-present names in 3.30 core:
//!   `gl_FragColor`, `texture2D` and `varying` compile without a word;
//!   `gl_FragColor` becomes undeclared only from `#version 420`.
//!
//! See [`for_glsl_version`] for the choice this leads to.
use std::fmt;
use std::rc::Rc;

use glow::HasContext;
use glutin::api::egl::context::PossiblyCurrentContext;
use glutin::api::egl::device::Device;
use glutin::api::egl::display::Display;
use glutin::config::{Api, ConfigSurfaceTypes, ConfigTemplateBuilder};
use glutin::context::{ContextApi, ContextAttributesBuilder, GlProfile, Version};
use glutin::prelude::*;

/// Which GL profile to ask the driver for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Profile {
    Core,
    Compatibility,
}

impl fmt::Display for Profile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Profile::Core => "core",
            Profile::Compatibility => "compatibility",
        })
    }
}

/// The profile of context to compile a `#version version` source in
/// (`compatibility`: its `#version` line says `compatibility`).
///
/// `compatibility` sources need a compatibility context: core refuses them.
/// Below 1.40 Mesa's core context would do too (it behaves the same as
/// compatibility for 1.30), but GLSL 1.30 belongs to GL 3.0, which has no
/// core profile, and stricter core-only drivers refuse it, so those go to a
/// compatibility context as well. 1.40 and later get core, which is the one
/// that removes 1.40's deprecated built-ins.
pub fn for_glsl_version(version: u32, compatibility: bool) -> Profile {
    if compatibility || version < 140 {
        Profile::Compatibility
    } else {
        Profile::Core
    }
}

/// Why no headless context could be made.
#[derive(Debug, thiserror::Error)]
pub enum HeadlessError {
    /// libEGL is missing or lacks the device extensions.
    #[error(
        "cannot enumerate EGL devices (is libEGL with EGL_EXT_device_enumeration installed?): {0}"
    )]
    NoEgl(#[source] glutin::error::Error),
    #[error("EGL reports no devices")]
    NoDevices,
    /// Every device failed; one entry per device, saying how.
    #[error("no EGL device gave a {profile} GL 3.3 context; tried: {}", .tried.join("; "))]
    NoUsableDevice {
        profile: Profile,
        tried: Vec<String>,
    },
    #[error("cannot make the {profile} context current again: {source}")]
    MakeCurrent {
        profile: Profile,
        #[source]
        source: glutin::error::Error,
    },
}

/// A surfaceless GL context, current on the creating thread once made.
/// It is `!Send`: GL objects belong to the thread their context is current on.
///
/// Fields drop in declaration order: the glow function table goes first, then
/// the EGL context, then the display it was made on.
pub struct HeadlessGl {
    gl: Rc<glow::Context>,
    context: PossiblyCurrentContext,
    /// Held so the display outlives the context, and for shared contexts.
    display: Display,
    config: glutin::api::egl::config::Config,
    profile: Profile,
}

impl fmt::Debug for HeadlessGl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("HeadlessGl")
            .field("profile", &self.profile)
            .field("renderer", &self.renderer())
            .field("version", &self.version())
            .finish()
    }
}

impl HeadlessGl {
    /// Make a GL 3.3 (or later) context of `profile`, trying each EGL device
    /// in the order EGL lists them and keeping the first that works.
    pub fn new(profile: Profile) -> Result<HeadlessGl, HeadlessError> {
        let devices: Vec<Device> = Device::query_devices()
            .map_err(HeadlessError::NoEgl)?
            .collect();
        if devices.is_empty() {
            return Err(HeadlessError::NoDevices);
        }
        let mut tried = Vec::new();
        for (index, device) in devices.iter().enumerate() {
            let label = format!(
                "device {index} ({}, {})",
                device.name().unwrap_or("unnamed"),
                device.vendor().unwrap_or("unknown vendor")
            );
            match Self::on_device(device, profile) {
                Ok(headless) => {
                    log::debug!(
                        "headless GL on {label}: {} / {}",
                        headless.renderer(),
                        headless.version()
                    );
                    return Ok(headless);
                }
                Err(why) => {
                    log::debug!("headless GL: {label} failed: {why}");
                    tried.push(format!("{label}: {why}"));
                }
            }
        }
        Err(HeadlessError::NoUsableDevice { profile, tried })
    }

    fn on_device(device: &Device, profile: Profile) -> Result<HeadlessGl, String> {
        // SAFETY: no native display handle is passed, so there is nothing for
        // EGL to borrow.
        let display = unsafe { Display::with_device(device, None) }
            .map_err(|e| format!("eglGetPlatformDisplay: {e}"))?;

        // No surface type at all: EGL treats an empty SURFACE_TYPE mask as
        // "any", so configs made only for surfaceless use still match. Ask for
        // no depth or stencil either; we never draw to a default framebuffer.
        let template = ConfigTemplateBuilder::new()
            .with_api(Api::OPENGL)
            .with_surface_type(ConfigSurfaceTypes::empty())
            .with_alpha_size(0)
            .with_depth_size(0)
            .with_stencil_size(0)
            .build();
        // SAFETY: the template names no native window.
        let config = unsafe { display.find_configs(template) }
            .map_err(|e| format!("eglChooseConfig: {e}"))?
            .next()
            .ok_or_else(|| "no desktop-GL config".to_string())?;

        let gl_profile = match profile {
            Profile::Core => GlProfile::Core,
            Profile::Compatibility => GlProfile::Compatibility,
        };
        let attributes = ContextAttributesBuilder::new()
            .with_profile(gl_profile)
            .with_context_api(ContextApi::OpenGl(Some(Version::new(3, 3))))
            .build(None);
        // SAFETY: the config came from this display and no window is involved.
        let not_current = unsafe { display.create_context(&config, &attributes) }
            .map_err(|e| format!("eglCreateContext ({profile} 3.3): {e}"))?;
        let context = not_current
            .make_current_surfaceless()
            .map_err(|e| format!("eglMakeCurrent (surfaceless): {e}"))?;

        // SAFETY: the context is current on this thread, and the loader hands
        // back EGL's own entry points for it.
        let gl = unsafe {
            glow::Context::from_loader_function_cstr(|name| display.get_proc_address(name))
        };
        let version = gl.version();
        if (version.major, version.minor) < (3, 3) {
            return Err(format!(
                "driver gave GL {}.{}, need 3.3",
                version.major, version.minor
            ));
        }

        Ok(HeadlessGl {
            gl: Rc::new(gl),
            context,
            display,
            config,
            profile,
        })
    }

    /// Make this context current on the calling thread again, after another
    /// `HeadlessGl` was made (or made current) here.
    pub fn make_current(&self) -> Result<(), HeadlessError> {
        self.context
            .make_current_surfaceless()
            .map_err(|source| HeadlessError::MakeCurrent {
                profile: self.profile,
                source,
            })
    }

    /// A second context of the same profile that shares this one's objects,
    /// to be made current on another thread (the reload worker's).
    pub fn shared_context(&self) -> Result<super::shared::SharedContext, String> {
        let profile = match self.profile {
            Profile::Core => GlProfile::Core,
            Profile::Compatibility => GlProfile::Compatibility,
        };
        super::shared::SharedContext::new(
            &glutin::display::Display::Egl(self.display.clone()),
            &glutin::config::Config::Egl(self.config.clone()),
            &self.context,
            profile,
        )
    }

    /// The glow function table for the current context. Clones of the `Rc`
    /// (held by [`crate::gl::Shader`] and friends) should not outlive `self`:
    /// once the EGL context is gone their deletes do nothing useful.
    pub fn gl(&self) -> &Rc<glow::Context> {
        &self.gl
    }

    /// The profile this context was made with.
    pub fn profile(&self) -> Profile {
        self.profile
    }

    /// `GL_RENDERER`, e.g. `llvmpipe (LLVM 15.0.6, 256 bits)`.
    pub fn renderer(&self) -> String {
        // SAFETY: the context is current and GL_RENDERER is a valid query.
        unsafe { self.gl.get_parameter_string(glow::RENDERER) }
    }

    /// `GL_VERSION`, e.g. `4.5 (Core Profile) Mesa 22.3.6`.
    pub fn version(&self) -> String {
        // SAFETY: the context is current and GL_VERSION is a valid query.
        unsafe { self.gl.get_parameter_string(glow::VERSION) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_per_glsl_version() {
        assert_eq!(for_glsl_version(130, false), Profile::Compatibility);
        assert_eq!(for_glsl_version(140, false), Profile::Core);
        assert_eq!(for_glsl_version(150, false), Profile::Core);
        assert_eq!(for_glsl_version(330, false), Profile::Core);
        assert_eq!(for_glsl_version(150, true), Profile::Compatibility);
        assert_eq!(for_glsl_version(330, true), Profile::Compatibility);
    }
}

//! A second GL context that shares objects (programs, shaders, buffers,
//! textures, sync objects; not vertex arrays or framebuffers) with the
//! frame thread's, made on the frame thread and made current, with no
//! surface, on another thread: the reload worker compiles and links there,
//! so that the frame thread keeps drawing while a program is built.
//!
//! Both the window's context (EGL or GLX, through glutin-winit) and the
//! headless one ([`crate::platform::headless`]) can make one.

use std::fmt;
use std::rc::Rc;

use glutin::config::Config;
use glutin::context::{
    AsRawContext, ContextApi, ContextAttributesBuilder, GlProfile, NotCurrentContext,
    PossiblyCurrentContext, Version,
};
use glutin::display::{Display, GlDisplay};

/// A context sharing objects with another, not current anywhere yet: it
/// moves to the thread that will use it.
pub struct SharedContext {
    context: NotCurrentContext,
    display: Display,
}

impl fmt::Debug for SharedContext {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("SharedContext")
    }
}

// The context is not current on any thread, and glutin's displays are
// thread-safe handles.
const _: fn() = || {
    fn assert_send<T: Send>() {}
    assert_send::<SharedContext>();
};

impl SharedContext {
    /// A GL 3.3 context of `profile` on `display` with `config` (those of
    /// `share_with`), sharing `share_with`'s objects.
    pub fn new(
        display: &Display,
        config: &Config,
        share_with: &impl AsRawContext,
        profile: GlProfile,
    ) -> Result<SharedContext, String> {
        let attributes = ContextAttributesBuilder::new()
            .with_profile(profile)
            .with_context_api(ContextApi::OpenGl(Some(Version::new(3, 3))))
            .with_sharing(share_with)
            .build(None);
        // SAFETY: no native window is involved; the config is the display's.
        let context = unsafe { display.create_context(config, &attributes) }
            .map_err(|e| format!("a shared GL context could not be made: {e}"))?;
        Ok(SharedContext {
            context,
            display: display.clone(),
        })
    }

    /// Makes it current, with no surface, on the calling thread (for good:
    /// the context stays current there until the returned value drops).
    pub fn make_current(self) -> Result<CurrentShared, String> {
        let context: PossiblyCurrentContext = match self.context {
            NotCurrentContext::Egl(c) => c
                .make_current_surfaceless()
                .map(PossiblyCurrentContext::Egl),
            NotCurrentContext::Glx(c) => c
                .make_current_surfaceless()
                .map(PossiblyCurrentContext::Glx),
        }
        .map_err(|e| format!("the shared GL context could not be made current: {e}"))?;
        let display = self.display;
        // SAFETY: the context is current on this thread; the loader hands
        // back the display's entry points.
        let gl = unsafe {
            glow::Context::from_loader_function_cstr(|name| display.get_proc_address(name))
        };
        Ok(CurrentShared {
            gl: Rc::new(gl),
            _context: context,
            _display: display,
        })
    }
}

/// A shared context current on this thread. Fields drop in order: the
/// function table, the context, then the display.
pub struct CurrentShared {
    gl: Rc<glow::Context>,
    _context: PossiblyCurrentContext,
    _display: Display,
}

impl CurrentShared {
    pub fn gl(&self) -> &Rc<glow::Context> {
        &self.gl
    }
}

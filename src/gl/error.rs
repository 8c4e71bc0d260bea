//! Why a GL object could not be made or used, and the driver's error codes
//! spelled out.

use glow::HasContext;

/// A creation or upload failure of one of the GL object wrappers
/// ([`crate::gl::Buffer`], [`crate::gl::Texture`], ...). Every variant says
/// what was being made and why it failed; none of these wrappers panics on
/// bad input.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GlError {
    /// A `glCreate*` / `glGen*` call gave no object.
    #[error("cannot create a GL {what}: {message}")]
    Create { what: &'static str, message: String },
    /// The arguments were refused before any GL call (sizes, formats,
    /// ranges, option combinations).
    #[error("invalid {what}: {reason}")]
    Invalid { what: &'static str, reason: String },
    /// Texture data whose length does not match its size and format.
    #[error(
        "texture data for a {width}x{height} {format} texture must hold {expected} {unit}, it holds {actual}"
    )]
    DataSize {
        width: u32,
        height: u32,
        format: &'static str,
        /// In elements of the data (bytes for `U8`, floats for `F32`).
        expected: usize,
        actual: usize,
        unit: &'static str,
    },
    /// `glCheckFramebufferStatus` did not say complete.
    #[error("framebuffer is incomplete: {name} (0x{status:04X})")]
    FramebufferIncomplete { status: u32, name: &'static str },
    /// The driver raised an error while the object was being made (for
    /// example `GL_OUT_OF_MEMORY` on a large upload).
    #[error("{call} raised {name} (0x{code:04X})")]
    Driver {
        call: &'static str,
        code: u32,
        name: &'static str,
    },
}

impl GlError {
    pub(crate) fn invalid(what: &'static str, reason: impl Into<String>) -> GlError {
        GlError::Invalid {
            what,
            reason: reason.into(),
        }
    }

    pub(crate) fn create(what: &'static str, message: String) -> GlError {
        GlError::Create { what, message }
    }
}

/// The name of a `glGetError` code, e.g. `GL_INVALID_ENUM`.
pub fn gl_error_name(code: u32) -> &'static str {
    match code {
        glow::NO_ERROR => "GL_NO_ERROR",
        glow::INVALID_ENUM => "GL_INVALID_ENUM",
        glow::INVALID_VALUE => "GL_INVALID_VALUE",
        glow::INVALID_OPERATION => "GL_INVALID_OPERATION",
        glow::INVALID_FRAMEBUFFER_OPERATION => "GL_INVALID_FRAMEBUFFER_OPERATION",
        glow::OUT_OF_MEMORY => "GL_OUT_OF_MEMORY",
        glow::STACK_UNDERFLOW => "GL_STACK_UNDERFLOW",
        glow::STACK_OVERFLOW => "GL_STACK_OVERFLOW",
        glow::CONTEXT_LOST => "GL_CONTEXT_LOST",
        _ => "an unknown GL error",
    }
}

/// The name of a `glCheckFramebufferStatus` result, e.g.
/// `GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT`.
pub fn framebuffer_status_name(status: u32) -> &'static str {
    match status {
        glow::FRAMEBUFFER_COMPLETE => "GL_FRAMEBUFFER_COMPLETE",
        glow::FRAMEBUFFER_UNDEFINED => "GL_FRAMEBUFFER_UNDEFINED",
        glow::FRAMEBUFFER_INCOMPLETE_ATTACHMENT => "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT",
        glow::FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT => {
            "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT"
        }
        glow::FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER => "GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER",
        glow::FRAMEBUFFER_INCOMPLETE_READ_BUFFER => "GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER",
        glow::FRAMEBUFFER_UNSUPPORTED => "GL_FRAMEBUFFER_UNSUPPORTED",
        glow::FRAMEBUFFER_INCOMPLETE_MULTISAMPLE => "GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE",
        glow::FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS => "GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS",
        // glCheckFramebufferStatus itself failed (bad target).
        0 => "no status (glCheckFramebufferStatus failed)",
        _ => "an unknown framebuffer status",
    }
}

/// At most this many stale errors are drained: a lost context may report
/// `GL_CONTEXT_LOST` forever.
const MAX_DRAINED: usize = 16;

/// Clear errors left by earlier, unrelated GL calls so that [`check_error`]
/// blames only the calls made after this. They are logged, not lost.
pub(crate) fn drain_errors(gl: &glow::Context, before: &str) {
    for _ in 0..MAX_DRAINED {
        // SAFETY: the context is current (every wrapper's precondition).
        let code = unsafe { gl.get_error() };
        if code == glow::NO_ERROR {
            return;
        }
        log::warn!(
            "GL error {} (0x{code:04X}) was pending before {before}",
            gl_error_name(code)
        );
    }
}

/// The first error raised since the last [`drain_errors`], as a
/// [`GlError::Driver`] naming `call`; any further ones are drained.
pub(crate) fn check_error(gl: &glow::Context, call: &'static str) -> Result<(), GlError> {
    // SAFETY: the context is current.
    let code = unsafe { gl.get_error() };
    if code == glow::NO_ERROR {
        return Ok(());
    }
    drain_errors(gl, call);
    Err(GlError::Driver {
        call,
        code,
        name: gl_error_name(code),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        assert_eq!(gl_error_name(glow::OUT_OF_MEMORY), "GL_OUT_OF_MEMORY");
        assert_eq!(
            framebuffer_status_name(glow::FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT),
            "GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT"
        );
        let e = GlError::FramebufferIncomplete {
            status: glow::FRAMEBUFFER_UNSUPPORTED,
            name: framebuffer_status_name(glow::FRAMEBUFFER_UNSUPPORTED),
        };
        assert_eq!(
            e.to_string(),
            "framebuffer is incomplete: GL_FRAMEBUFFER_UNSUPPORTED (0x8CDD)"
        );
    }
}

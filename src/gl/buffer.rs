//! Owned GL buffer objects holding vertex or index data.
//!
//! Uploads go through the `GL_COPY_WRITE_BUFFER` binding point, which is
//! neither part of a vertex array's state nor of anything the
//! [`StateCache`](crate::gl::StateCache) tracks: making or updating a buffer
//! never changes the index buffer of whatever vertex array happens to be
//! bound. Desktop GL buffers are untyped, so the target used for the upload
//! does not limit where the buffer is bound later. That binding point is left
//! unbound afterwards.

use std::fmt;
use std::rc::Rc;

use glow::HasContext;

use super::error::{GlError, check_error, drain_errors};

/// What a buffer will be bound as; [`crate::gl::VertexArray::new`] checks it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BufferKind {
    /// Per-vertex attribute data (`GL_ARRAY_BUFFER`).
    Vertex,
    /// Element indices (`GL_ELEMENT_ARRAY_BUFFER`).
    Index,
}

/// How often the contents change: a hint to the driver, not a restriction
/// (a `Static` buffer can still be [updated](Buffer::update)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Usage {
    /// Written once, drawn many times (`GL_STATIC_DRAW`).
    Static,
    /// Rewritten often (`GL_DYNAMIC_DRAW`).
    Dynamic,
}

impl Usage {
    fn gl(self) -> u32 {
        match self {
            Usage::Static => glow::STATIC_DRAW,
            Usage::Dynamic => glow::DYNAMIC_DRAW,
        }
    }
}

/// A GL buffer object of fixed size, deleted on drop.
///
/// Like every wrapper here it holds the context it was made with; that
/// context must be current on this thread whenever the buffer is used or
/// dropped.
pub struct Buffer {
    gl: Rc<glow::Context>,
    raw: glow::Buffer,
    kind: BufferKind,
    usage: Usage,
    len: usize,
}

impl fmt::Debug for Buffer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Buffer")
            .field("raw", &self.raw)
            .field("kind", &self.kind)
            .field("usage", &self.usage)
            .field("len", &self.len)
            .finish()
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: `raw` was created on this context and is deleted only here.
        unsafe { self.gl.delete_buffer(self.raw) }
    }
}

impl Buffer {
    /// A buffer holding a copy of `bytes` (which may be empty). Use
    /// [`as_bytes`] to pass `f32` / `u32` / `u16` slices.
    pub fn new(
        gl: &Rc<glow::Context>,
        kind: BufferKind,
        usage: Usage,
        bytes: &[u8],
    ) -> Result<Buffer, GlError> {
        if i32::try_from(bytes.len()).is_err() {
            return Err(GlError::invalid(
                "buffer",
                format!("{} bytes is more than GL can address", bytes.len()),
            ));
        }
        drain_errors(gl, "glBufferData");
        // SAFETY: the context is current; the buffer is owned by `Buffer`
        // from its creation on, so every exit path deletes it.
        unsafe {
            let raw = gl
                .create_buffer()
                .map_err(|e| GlError::create("buffer", e))?;
            let buffer = Buffer {
                gl: Rc::clone(gl),
                raw,
                kind,
                usage,
                len: bytes.len(),
            };
            gl.bind_buffer(glow::COPY_WRITE_BUFFER, Some(raw));
            gl.buffer_data_u8_slice(glow::COPY_WRITE_BUFFER, bytes, usage.gl());
            gl.bind_buffer(glow::COPY_WRITE_BUFFER, None);
            check_error(gl, "glBufferData")?;
            Ok(buffer)
        }
    }

    /// Overwrite `bytes.len()` bytes starting at `offset` (`glBufferSubData`).
    /// The buffer keeps its size: a range past the end is an error.
    pub fn update(&self, offset: usize, bytes: &[u8]) -> Result<(), GlError> {
        let end = offset.checked_add(bytes.len());
        if end.is_none_or(|end| end > self.len) {
            return Err(GlError::invalid(
                "buffer update",
                format!(
                    "{} bytes at offset {offset} do not fit a buffer of {} bytes",
                    bytes.len(),
                    self.len
                ),
            ));
        }
        if bytes.is_empty() {
            return Ok(());
        }
        // The range fits `len`, which fits an i32 (checked in `new`).
        let offset = offset as i32;
        // SAFETY: the context is current and `raw` is a live buffer holding
        // at least `offset + bytes.len()` bytes.
        unsafe {
            self.gl.bind_buffer(glow::COPY_WRITE_BUFFER, Some(self.raw));
            self.gl
                .buffer_sub_data_u8_slice(glow::COPY_WRITE_BUFFER, offset, bytes);
            self.gl.bind_buffer(glow::COPY_WRITE_BUFFER, None);
        }
        Ok(())
    }

    /// The size in bytes, fixed at creation.
    pub fn len_bytes(&self) -> usize {
        self.len
    }

    pub fn kind(&self) -> BufferKind {
        self.kind
    }

    pub fn usage(&self) -> Usage {
        self.usage
    }

    /// The GL name, for calls these wrappers do not cover.
    pub fn raw(&self) -> glow::Buffer {
        self.raw
    }
}

mod sealed {
    pub trait Sealed {}
}

/// Plain-old-data element types [`as_bytes`] accepts: every bit pattern of
/// their size is initialised memory, with no padding. Sealed, so the
/// guarantee cannot be claimed for a type that has padding (a `(u8, u32)` is
/// `Copy` but holds three uninitialised bytes, and viewing those as `u8` is
/// undefined behaviour).
pub trait Plain: Copy + sealed::Sealed {}

macro_rules! plain {
    ($($t:ty),*) => {
        $(impl sealed::Sealed for $t {} impl Plain for $t {})*
    };
}
plain!(u8, i8, u16, i16, u32, i32, u64, i64, f32, f64);

// An array has no padding between or after its elements.
impl<T: Plain, const N: usize> sealed::Sealed for [T; N] {}
impl<T: Plain, const N: usize> Plain for [T; N] {}

/// View a slice of plain numbers (`f32`, `u32`, `[f32; 3]`, ...) as its bytes
/// in native byte order, for [`Buffer::new`] and [`Buffer::update`].
pub fn as_bytes<T: Plain>(slice: &[T]) -> &[u8] {
    // SAFETY: `T: Plain` is implemented only for primitive numbers and arrays
    // of them, which have no padding, so all `size_of_val(slice)` bytes are
    // initialised; `u8` has alignment 1; the returned slice borrows `slice`,
    // so the memory stays alive and unmutated for its lifetime.
    unsafe { std::slice::from_raw_parts(slice.as_ptr().cast::<u8>(), size_of_val(slice)) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn as_bytes_is_native_endian_and_sized() {
        let floats = [1.0f32, -2.5];
        let bytes = as_bytes(&floats);
        assert_eq!(bytes.len(), 8);
        assert_eq!(&bytes[..4], &1.0f32.to_ne_bytes());
        assert_eq!(&bytes[4..], &(-2.5f32).to_ne_bytes());

        let vec3s = [[1u32, 2, 3], [4, 5, 6]];
        assert_eq!(as_bytes(&vec3s).len(), 24);
        assert_eq!(as_bytes::<u16>(&[]).len(), 0);
    }
}

//! Owned framebuffer objects: a colour target with depth, or depth alone
//! (a shadow map), each attachment a [`Texture`] that shaders can sample.
//!
//! Bind one for drawing with
//! [`StateCache::bind_framebuffer`](crate::gl::StateCache::bind_framebuffer)
//! and set the viewport to its size. The `read_*` methods bind it for
//! reading only for the duration of the call.

use std::fmt;
use std::rc::Rc;

use glow::HasContext;

use super::error::{GlError, check_error, drain_errors, framebuffer_status_name};
use super::state::{name, next_object_id};
use super::texture::{Filter, Texture, TextureFormat, TextureOptions, Wrap};

/// A complete framebuffer and its attachments, deleted on drop (the context
/// must be current then).
pub struct Framebuffer {
    gl: Rc<glow::Context>,
    raw: glow::Framebuffer,
    id: u64,
    width: u32,
    height: u32,
    color: Option<Texture>,
    depth: Texture,
}

impl fmt::Debug for Framebuffer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Framebuffer")
            .field("raw", &self.raw)
            .field("width", &self.width)
            .field("height", &self.height)
            .field("color", &self.color)
            .field("depth", &self.depth)
            .finish()
    }
}

impl Drop for Framebuffer {
    fn drop(&mut self) {
        // SAFETY: `raw` was created on this context and is deleted only here;
        // the attachments are deleted after it, when the fields drop.
        unsafe { self.gl.delete_framebuffer(self.raw) }
    }
}

impl Framebuffer {
    /// A render target: a `color` texture (linear, clamped, no mipmaps) at
    /// colour attachment 0, and a `Depth32F` texture (nearest, no compare)
    /// as depth. Depth is a texture rather than a renderbuffer so that
    /// shaders can read scene depth; it costs the same.
    ///
    /// `color` must be a colour format. Whether it can be rendered to is the
    /// driver's call (`Rgb16F`/`Rgb32F` need not be): if not, the error
    /// names the framebuffer status.
    pub fn color_depth(
        gl: &Rc<glow::Context>,
        width: u32,
        height: u32,
        color: TextureFormat,
    ) -> Result<Framebuffer, GlError> {
        if color.is_depth() {
            return Err(GlError::invalid(
                "framebuffer",
                format!("{color} is not a colour format"),
            ));
        }
        let color_options = TextureOptions {
            mipmaps: false,
            filter: Filter::Linear,
            wrap: Wrap::ClampToEdge,
            compare: false,
        };
        let color = Texture::new_2d(gl, width, height, color, None, color_options)?;
        let depth_options = TextureOptions {
            filter: Filter::Nearest,
            ..color_options
        };
        let depth = Texture::new_2d(
            gl,
            width,
            height,
            TextureFormat::Depth32F,
            None,
            depth_options,
        )?;
        Framebuffer::assemble(gl, width, height, Some(color), depth)
    }

    /// A shadow map: a `Depth32F` texture with compare mode on (`LEQUAL`,
    /// for `sampler2DShadow`), linear (so lookups may be 2x2 PCF filtered)
    /// and clamped to the edge, and no colour attachment.
    pub fn depth_only(
        gl: &Rc<glow::Context>,
        width: u32,
        height: u32,
    ) -> Result<Framebuffer, GlError> {
        let options = TextureOptions {
            mipmaps: false,
            filter: Filter::Linear,
            wrap: Wrap::ClampToEdge,
            compare: true,
        };
        let depth = Texture::new_2d(gl, width, height, TextureFormat::Depth32F, None, options)?;
        Framebuffer::assemble(gl, width, height, None, depth)
    }

    fn assemble(
        gl: &Rc<glow::Context>,
        width: u32,
        height: u32,
        color: Option<Texture>,
        depth: Texture,
    ) -> Result<Framebuffer, GlError> {
        drain_errors(gl, "framebuffer setup");
        // SAFETY: the context is current; the framebuffer is owned by
        // `Framebuffer` from its creation on; the textures are live.
        unsafe {
            let previous_draw = gl.get_parameter_i32(glow::DRAW_FRAMEBUFFER_BINDING);
            let previous_read = gl.get_parameter_i32(glow::READ_FRAMEBUFFER_BINDING);
            let raw = gl
                .create_framebuffer()
                .map_err(|e| GlError::create("framebuffer", e))?;
            let framebuffer = Framebuffer {
                gl: Rc::clone(gl),
                raw,
                id: next_object_id(),
                width,
                height,
                color,
                depth,
            };
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(raw));
            if let Some(color) = &framebuffer.color {
                gl.framebuffer_texture_2d(
                    glow::FRAMEBUFFER,
                    glow::COLOR_ATTACHMENT0,
                    glow::TEXTURE_2D,
                    Some(color.raw()),
                    0,
                );
                gl.draw_buffer(glow::COLOR_ATTACHMENT0);
                gl.read_buffer(glow::COLOR_ATTACHMENT0);
            } else {
                // Without this GL 3.3 calls a depth-only framebuffer
                // incomplete (draw / read buffer names a missing attachment).
                gl.draw_buffer(glow::NONE);
                gl.read_buffer(glow::NONE);
            }
            gl.framebuffer_texture_2d(
                glow::FRAMEBUFFER,
                glow::DEPTH_ATTACHMENT,
                glow::TEXTURE_2D,
                Some(framebuffer.depth.raw()),
                0,
            );
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            gl.bind_framebuffer(
                glow::DRAW_FRAMEBUFFER,
                name(previous_draw).map(glow::NativeFramebuffer),
            );
            gl.bind_framebuffer(
                glow::READ_FRAMEBUFFER,
                name(previous_read).map(glow::NativeFramebuffer),
            );
            check_error(gl, "framebuffer setup")?;
            if status != glow::FRAMEBUFFER_COMPLETE {
                return Err(GlError::FramebufferIncomplete {
                    status,
                    name: framebuffer_status_name(status),
                });
            }
            Ok(framebuffer)
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// The colour attachment; `None` for [`depth_only`](Self::depth_only).
    pub fn color_texture(&self) -> Option<&Texture> {
        self.color.as_ref()
    }

    /// The depth attachment: a shadow-compare texture for
    /// [`depth_only`](Self::depth_only), a plain one for
    /// [`color_depth`](Self::color_depth).
    pub fn depth_texture(&self) -> &Texture {
        &self.depth
    }

    /// The GL name, for calls these wrappers do not cover.
    pub fn raw(&self) -> glow::Framebuffer {
        self.raw
    }

    pub(crate) fn object_id(&self) -> u64 {
        self.id
    }

    /// The colour attachment as RGBA bytes, rows bottom-up as GL gives them
    /// (row 0 is the bottom of the image). Float targets are clamped to
    /// `[0, 1]` and scaled; sRGB targets give their stored (encoded) bytes.
    ///
    /// # Panics
    ///
    /// On a [`depth_only`](Self::depth_only) framebuffer, which has no colour.
    pub fn read_rgba8(&self) -> Vec<u8> {
        self.read(true, glow::RGBA, glow::UNSIGNED_BYTE, 4)
    }

    /// [`read_rgba8`](Self::read_rgba8) with rows top-down, as image files
    /// store them.
    pub fn read_rgba8_top_down(&self) -> Vec<u8> {
        let bottom_up = self.read_rgba8();
        let row = self.width as usize * 4;
        if row == 0 {
            return bottom_up;
        }
        bottom_up
            .chunks_exact(row)
            .rev()
            .flatten()
            .copied()
            .collect()
    }

    /// The colour attachment as RGBA floats, rows bottom-up; unclamped for
    /// float targets.
    ///
    /// # Panics
    ///
    /// On a [`depth_only`](Self::depth_only) framebuffer.
    pub fn read_rgba_f32(&self) -> Vec<f32> {
        floats(self.read(true, glow::RGBA, glow::FLOAT, 16))
    }

    /// The depth attachment, one float in `[0, 1]` per pixel, rows
    /// bottom-up.
    pub fn read_depth_f32(&self) -> Vec<f32> {
        floats(self.read(false, glow::DEPTH_COMPONENT, glow::FLOAT, 4))
    }

    fn read(&self, color: bool, format: u32, ty: u32, pixel_bytes: usize) -> Vec<u8> {
        assert!(
            !color || self.color.is_some(),
            "read_rgba*: this framebuffer is depth-only and has no colour attachment"
        );
        let mut out = vec![0u8; self.width as usize * self.height as usize * pixel_bytes];
        // SAFETY: the context is current; `out` holds exactly
        // width * height pixels of `pixel_bytes` at pack alignment 1, and no
        // pixel-pack buffer is bound (shadelab binds none).
        unsafe {
            let gl = &self.gl;
            let previous_read = gl.get_parameter_i32(glow::READ_FRAMEBUFFER_BINDING);
            let previous_alignment = gl.get_parameter_i32(glow::PACK_ALIGNMENT);
            gl.bind_framebuffer(glow::READ_FRAMEBUFFER, Some(self.raw));
            gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
            gl.read_pixels(
                0,
                0,
                self.width as i32,
                self.height as i32,
                format,
                ty,
                glow::PixelPackData::Slice(Some(&mut out)),
            );
            gl.pixel_store_i32(glow::PACK_ALIGNMENT, previous_alignment);
            gl.bind_framebuffer(
                glow::READ_FRAMEBUFFER,
                name(previous_read).map(glow::NativeFramebuffer),
            );
        }
        out
    }
}

fn floats(bytes: Vec<u8>) -> Vec<f32> {
    bytes
        .chunks_exact(4)
        .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}

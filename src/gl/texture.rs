//! Owned 2D textures: colour (8-bit, sRGB, half and full float) and depth.
//!
//! # sRGB
//!
//! The `*Srgb` formats store sRGB-encoded bytes (as image files hold them)
//! and the sampler decodes them to linear values on every lookup, before
//! filtering: a shader sampling a byte of 188 sees about 0.50, not 0.74.
//! Use them for colour images (albedo, emissive); use the plain formats for
//! data (normals, roughness, masks), which must not be decoded.

use std::fmt;
use std::rc::Rc;

use glow::HasContext;

use super::buffer::as_bytes;
use super::error::{GlError, check_error, drain_errors};
use super::state::{name, next_object_id};

/// The internal format of a texture, with the client data it accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TextureFormat {
    /// 8-bit RGBA, sRGB-encoded colour, linear alpha. `U8` data.
    Rgba8Srgb,
    /// 8-bit RGBA. `U8` data.
    Rgba8,
    /// 8-bit RGB, sRGB-encoded. `U8` data.
    Rgb8Srgb,
    /// 8-bit RGB. `U8` data.
    Rgb8,
    /// One 8-bit channel. `U8` data.
    R8,
    /// Half-float RGBA. `F32` data, converted by the driver.
    Rgba16F,
    /// Half-float RGB. `F32` data. Not required to be renderable.
    Rgb16F,
    /// Float RGB. `F32` data. Not required to be renderable.
    Rgb32F,
    /// Float RGBA. `F32` data.
    Rgba32F,
    /// 24-bit depth. `F32` data in `[0, 1]`.
    Depth24,
    /// Float depth. `F32` data in `[0, 1]`.
    Depth32F,
    /// Two 32-bit unsigned integers (the probe's id pass renders into it;
    /// no client data).
    Rg32Ui,
}

impl TextureFormat {
    /// Components per texel in the client data.
    pub fn channels(self) -> u32 {
        use TextureFormat::*;
        match self {
            Rgba8Srgb | Rgba8 | Rgba16F | Rgba32F => 4,
            Rgb8Srgb | Rgb8 | Rgb16F | Rgb32F => 3,
            R8 | Depth24 | Depth32F => 1,
            Rg32Ui => 2,
        }
    }

    pub fn is_depth(self) -> bool {
        matches!(self, TextureFormat::Depth24 | TextureFormat::Depth32F)
    }

    /// Whether the sampler decodes sRGB (and an sRGB-enabled framebuffer
    /// encodes writes).
    pub fn is_srgb(self) -> bool {
        matches!(self, TextureFormat::Rgba8Srgb | TextureFormat::Rgb8Srgb)
    }

    /// Whether the client data is `U8` (else `F32`).
    pub fn takes_u8(self) -> bool {
        use TextureFormat::*;
        matches!(self, Rgba8Srgb | Rgba8 | Rgb8Srgb | Rgb8 | R8)
    }

    /// The GL internal-format name, e.g. `GL_SRGB8_ALPHA8`.
    pub fn name(self) -> &'static str {
        use TextureFormat::*;
        match self {
            Rgba8Srgb => "GL_SRGB8_ALPHA8",
            Rgba8 => "GL_RGBA8",
            Rgb8Srgb => "GL_SRGB8",
            Rgb8 => "GL_RGB8",
            R8 => "GL_R8",
            Rgba16F => "GL_RGBA16F",
            Rgb16F => "GL_RGB16F",
            Rgb32F => "GL_RGB32F",
            Rgba32F => "GL_RGBA32F",
            Depth24 => "GL_DEPTH_COMPONENT24",
            Depth32F => "GL_DEPTH_COMPONENT32F",
            Rg32Ui => "GL_RG32UI",
        }
    }

    /// `(internal format, client format, client type)` for `glTexImage2D`.
    fn gl(self) -> (u32, u32, u32) {
        use TextureFormat::*;
        match self {
            Rgba8Srgb => (glow::SRGB8_ALPHA8, glow::RGBA, glow::UNSIGNED_BYTE),
            Rgba8 => (glow::RGBA8, glow::RGBA, glow::UNSIGNED_BYTE),
            Rgb8Srgb => (glow::SRGB8, glow::RGB, glow::UNSIGNED_BYTE),
            Rgb8 => (glow::RGB8, glow::RGB, glow::UNSIGNED_BYTE),
            R8 => (glow::R8, glow::RED, glow::UNSIGNED_BYTE),
            Rgba16F => (glow::RGBA16F, glow::RGBA, glow::FLOAT),
            Rgb16F => (glow::RGB16F, glow::RGB, glow::FLOAT),
            Rgb32F => (glow::RGB32F, glow::RGB, glow::FLOAT),
            Rgba32F => (glow::RGBA32F, glow::RGBA, glow::FLOAT),
            Depth24 => (glow::DEPTH_COMPONENT24, glow::DEPTH_COMPONENT, glow::FLOAT),
            Depth32F => (glow::DEPTH_COMPONENT32F, glow::DEPTH_COMPONENT, glow::FLOAT),
            Rg32Ui => (glow::RG32UI, glow::RG_INTEGER, glow::UNSIGNED_INT),
        }
    }
}

impl fmt::Display for TextureFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Initial texel data, rows bottom-up (GL's order), tightly packed.
#[derive(Debug, Clone, Copy)]
pub enum TextureData<'a> {
    U8(&'a [u8]),
    F32(&'a [f32]),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Filter {
    Linear,
    Nearest,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Wrap {
    Repeat,
    ClampToEdge,
}

/// Sampling state, fixed at creation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TextureOptions {
    /// Allocate and generate a full mip chain (trilinear / nearest-mip
    /// minification). Not for depth formats.
    pub mipmaps: bool,
    pub filter: Filter,
    pub wrap: Wrap,
    /// Depth formats only: compare mode `GL_COMPARE_REF_TO_TEXTURE` with
    /// `GL_LEQUAL`, for `sampler2DShadow` lookups (1.0 where the reference
    /// is `<=` the stored depth). With `Filter::Linear` the driver may blend
    /// four comparisons (hardware PCF).
    pub compare: bool,
}

impl Default for TextureOptions {
    /// Linear, repeating, no mipmaps, no compare.
    fn default() -> Self {
        TextureOptions {
            mipmaps: false,
            filter: Filter::Linear,
            wrap: Wrap::Repeat,
            compare: false,
        }
    }
}

/// A texture on its way between contexts that share objects: deleted by
/// nobody until [`Texture::adopt`] owns it again.
#[derive(Debug)]
pub struct SharedTexture {
    raw: glow::Texture,
    width: u32,
    height: u32,
    format: TextureFormat,
    options: TextureOptions,
}

/// A 2D texture, deleted on drop (the context must be current then).
pub struct Texture {
    gl: Rc<glow::Context>,
    raw: glow::Texture,
    id: u64,
    width: u32,
    height: u32,
    format: TextureFormat,
    options: TextureOptions,
}

impl fmt::Debug for Texture {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Texture")
            .field("raw", &self.raw)
            .field("width", &self.width)
            .field("height", &self.height)
            .field("format", &self.format)
            .field("options", &self.options)
            .finish()
    }
}

impl Drop for Texture {
    fn drop(&mut self) {
        // SAFETY: `raw` was created on this context and is deleted only here.
        unsafe { self.gl.delete_texture(self.raw) }
    }
}

impl Texture {
    /// A `width` x `height` texture of `format`, filled from `data` (rows
    /// bottom-up, no row padding) or left undefined (`None`, e.g. for render
    /// targets).
    ///
    /// Every argument is checked first: a size of 0 or past
    /// `GL_MAX_TEXTURE_SIZE`, data of the wrong kind (`U8` for a float
    /// format) or length (it must hold `width * height * channels` values),
    /// `compare` on a colour format and `mipmaps` on a depth format are
    /// errors. The texture previously bound to `GL_TEXTURE_2D` on the active
    /// unit, and `GL_UNPACK_ALIGNMENT`, are restored before returning.
    pub fn new_2d(
        gl: &Rc<glow::Context>,
        width: u32,
        height: u32,
        format: TextureFormat,
        data: Option<TextureData<'_>>,
        options: TextureOptions,
    ) -> Result<Texture, GlError> {
        // SAFETY: the context is current; a plain limit query.
        let max = unsafe { gl.get_parameter_i32(glow::MAX_TEXTURE_SIZE) };
        validate(width, height, format, data, options, max.max(0) as u32)?;

        let (internal, client_format, client_type) = format.gl();
        let pixels = match data {
            None => None,
            Some(TextureData::U8(bytes)) => Some(bytes),
            Some(TextureData::F32(floats)) => Some(as_bytes(floats)),
        };
        let (min_filter, mag_filter) = match (options.filter, options.mipmaps) {
            (Filter::Linear, true) => (glow::LINEAR_MIPMAP_LINEAR, glow::LINEAR),
            (Filter::Nearest, true) => (glow::NEAREST_MIPMAP_NEAREST, glow::NEAREST),
            (Filter::Linear, false) => (glow::LINEAR, glow::LINEAR),
            (Filter::Nearest, false) => (glow::NEAREST, glow::NEAREST),
        };
        let wrap = match options.wrap {
            Wrap::Repeat => glow::REPEAT,
            Wrap::ClampToEdge => glow::CLAMP_TO_EDGE,
        };

        drain_errors(gl, "glTexImage2D");
        // SAFETY: the context is current; the texture is owned by `Texture`
        // from its creation on; `pixels` holds exactly the texels GL reads
        // (checked by `validate`, with unpack alignment 1).
        unsafe {
            let previous = gl.get_parameter_i32(glow::TEXTURE_BINDING_2D);
            let previous_alignment = gl.get_parameter_i32(glow::UNPACK_ALIGNMENT);
            let raw = gl
                .create_texture()
                .map_err(|e| GlError::create("texture", e))?;
            let texture = Texture {
                gl: Rc::clone(gl),
                raw,
                id: next_object_id(),
                width,
                height,
                format,
                options,
            };
            let target = glow::TEXTURE_2D;
            gl.bind_texture(target, Some(raw));
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
            gl.tex_image_2d(
                target,
                0,
                internal as i32,
                width as i32,
                height as i32,
                0,
                client_format,
                client_type,
                glow::PixelUnpackData::Slice(pixels),
            );
            gl.tex_parameter_i32(target, glow::TEXTURE_MIN_FILTER, min_filter as i32);
            gl.tex_parameter_i32(target, glow::TEXTURE_MAG_FILTER, mag_filter as i32);
            gl.tex_parameter_i32(target, glow::TEXTURE_WRAP_S, wrap as i32);
            gl.tex_parameter_i32(target, glow::TEXTURE_WRAP_T, wrap as i32);
            if options.mipmaps {
                gl.generate_mipmap(target);
            } else {
                // Complete with level 0 alone, whatever the filter.
                gl.tex_parameter_i32(target, glow::TEXTURE_MAX_LEVEL, 0);
            }
            if options.compare {
                gl.tex_parameter_i32(
                    target,
                    glow::TEXTURE_COMPARE_MODE,
                    glow::COMPARE_REF_TO_TEXTURE as i32,
                );
                gl.tex_parameter_i32(target, glow::TEXTURE_COMPARE_FUNC, glow::LEQUAL as i32);
            }
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, previous_alignment);
            gl.bind_texture(target, name(previous).map(glow::NativeTexture));
            check_error(gl, "glTexImage2D")?;
            Ok(texture)
        }
    }

    /// A 1x1 texture of one colour (nearest, repeating), for default
    /// material inputs: `srgb` picks `Rgba8Srgb` (colour is decoded when
    /// sampled) over `Rgba8` (bytes read as they are).
    pub fn solid(gl: &Rc<glow::Context>, rgba: [u8; 4], srgb: bool) -> Result<Texture, GlError> {
        let format = if srgb {
            TextureFormat::Rgba8Srgb
        } else {
            TextureFormat::Rgba8
        };
        let options = TextureOptions {
            filter: Filter::Nearest,
            ..TextureOptions::default()
        };
        Texture::new_2d(gl, 1, 1, format, Some(TextureData::U8(&rgba)), options)
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn format(&self) -> TextureFormat {
        self.format
    }

    pub fn options(&self) -> TextureOptions {
        self.options
    }

    /// The GL name, for calls these wrappers do not cover.
    pub fn raw(&self) -> glow::Texture {
        self.raw
    }

    pub(crate) fn object_id(&self) -> u64 {
        self.id
    }

    /// Lets go of the texture without deleting it, for a context that
    /// shares this one's objects (the link thread uploads a reload's
    /// textures and hands them to the frame thread this way).
    pub fn into_shared(self) -> SharedTexture {
        let shared = SharedTexture {
            raw: self.raw,
            width: self.width,
            height: self.height,
            format: self.format,
            options: self.options,
        };
        std::mem::forget(self);
        shared
    }

    /// Takes ownership, in `gl`'s context, of a texture made in a context
    /// that shares objects with it, once that context's work on it is
    /// complete ([`crate::gl::Fence`]).
    pub fn adopt(gl: &Rc<glow::Context>, shared: SharedTexture) -> Texture {
        Texture {
            gl: Rc::clone(gl),
            raw: shared.raw,
            id: next_object_id(),
            width: shared.width,
            height: shared.height,
            format: shared.format,
            options: shared.options,
        }
    }
}

fn validate(
    width: u32,
    height: u32,
    format: TextureFormat,
    data: Option<TextureData<'_>>,
    options: TextureOptions,
    max_size: u32,
) -> Result<(), GlError> {
    let bad = |reason: String| Err(GlError::invalid("texture", reason));
    if width == 0 || height == 0 || width > max_size || height > max_size {
        return bad(format!(
            "size {width}x{height} is outside 1 to {max_size} (GL_MAX_TEXTURE_SIZE)"
        ));
    }
    if options.compare && !format.is_depth() {
        return bad(format!("compare mode needs a depth format, not {format}"));
    }
    if options.mipmaps && format.is_depth() {
        return bad(format!("no mipmaps for the depth format {format}"));
    }
    let Some(data) = data else {
        return Ok(());
    };
    let (actual, unit, is_u8) = match data {
        TextureData::U8(bytes) => (bytes.len(), "bytes", true),
        TextureData::F32(floats) => (floats.len(), "floats", false),
    };
    if is_u8 != format.takes_u8() {
        return bad(format!(
            "{format} takes {} data, not {unit}",
            if format.takes_u8() { "U8" } else { "F32" }
        ));
    }
    let expected = (width as usize)
        .checked_mul(height as usize)
        .and_then(|n| n.checked_mul(format.channels() as usize));
    if expected != Some(actual) {
        return Err(GlError::DataSize {
            width,
            height,
            format: format.name(),
            expected: expected.unwrap_or(usize::MAX),
            actual,
            unit,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const OPTS: TextureOptions = TextureOptions {
        mipmaps: false,
        filter: Filter::Linear,
        wrap: Wrap::Repeat,
        compare: false,
    };

    #[test]
    fn validation() {
        use TextureFormat::*;
        let ok = |w, h, f, d| validate(w, h, f, d, OPTS, 4096);
        assert!(ok(2, 2, Rgba8, Some(TextureData::U8(&[0; 16]))).is_ok());
        assert!(ok(1, 3, Rgb8Srgb, Some(TextureData::U8(&[0; 9]))).is_ok());
        assert!(ok(2, 1, Rgb32F, Some(TextureData::F32(&[0.0; 6]))).is_ok());
        assert!(ok(64, 64, Depth32F, None).is_ok());

        let short = ok(2, 2, Rgba8, Some(TextureData::U8(&[0; 15]))).unwrap_err();
        assert_eq!(
            short.to_string(),
            "texture data for a 2x2 GL_RGBA8 texture must hold 16 bytes, it holds 15"
        );
        assert!(ok(2, 2, Rgba32F, Some(TextureData::U8(&[0; 64]))).is_err());
        assert!(ok(1, 1, R8, Some(TextureData::F32(&[0.0]))).is_err());
        assert!(ok(0, 4, Rgba8, None).is_err());
        assert!(ok(4097, 4, Rgba8, None).is_err());

        let compare = TextureOptions {
            compare: true,
            ..OPTS
        };
        assert!(validate(4, 4, Rgba8, None, compare, 4096).is_err());
        assert!(validate(4, 4, Depth24, None, compare, 4096).is_ok());
        let mips = TextureOptions {
            mipmaps: true,
            ..OPTS
        };
        assert!(validate(4, 4, Depth32F, None, mips, 4096).is_err());
    }
}

//! Rendering a preset without a window: a headless context, an offscreen
//! target, a read-back and an image file.

use crate::gl::{Framebuffer, TextureFormat};
use crate::glsl::source::FsLoader;
use crate::platform::headless::{HeadlessError, HeadlessGl, Profile};
use crate::preset::Preset;
use std::collections::BTreeMap;

use super::image_file::ImageTarget;
use super::{RenderError, Renderer};

/// Why a headless render failed.
#[derive(Debug, thiserror::Error)]
pub enum HeadlessRenderError {
    #[error("{0}")]
    Context(#[from] HeadlessError),
    #[error("{0}")]
    Render(#[from] RenderError),
    #[error("{0}")]
    Gl(#[from] crate::gl::GlError),
    #[error("{0}")]
    Write(#[from] super::image_file::ImageFileError),
}

impl HeadlessRenderError {
    pub fn diagnostics(&self) -> &[crate::diag::Diagnostic] {
        match self {
            HeadlessRenderError::Render(e) => e.diagnostics(),
            _ => &[],
        }
    }
}

/// An offscreen RGBA8 image of a preset, rows top to bottom.
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

/// Renders one frame of `preset` at `width`×`height`. Returns the image and
/// the renderer's warnings.
pub fn render_image(
    gl: &HeadlessGl,
    preset: &Preset,
    width: u32,
    height: u32,
    overrides: BTreeMap<String, Vec<f32>>,
) -> Result<(Image, Renderer), HeadlessRenderError> {
    let mut renderer = Renderer::new(gl.gl(), preset, overrides, &mut FsLoader)?;
    let target = Framebuffer::color_depth(gl.gl(), width, height, TextureFormat::Rgba8)?;
    renderer.render(Some(&target), width, height);
    let rgba = target.read_rgba8_top_down();
    Ok((
        Image {
            width,
            height,
            rgba,
        },
        renderer,
    ))
}

/// `shadelab render`: one frame to an image file (or standard output).
pub fn render_to_file(
    preset: &Preset,
    width: u32,
    height: u32,
    overrides: BTreeMap<String, Vec<f32>>,
    output: &ImageTarget,
) -> Result<Vec<String>, HeadlessRenderError> {
    output.ready()?;
    let gl = HeadlessGl::new(Profile::Core)?;
    let (image, renderer) = render_image(&gl, preset, width, height, overrides)?;
    output.write(&image.rgba, width, height)?;
    let mut warnings: Vec<String> = renderer.warnings().cloned().collect();
    warnings.extend(
        renderer
            .diagnostics
            .iter()
            .filter(|d| d.severity == crate::diag::Severity::Warning)
            .map(|d| d.to_string()),
    );
    Ok(warnings)
}

/// `shadelab probe`: one frame of `preset` at `width`×`height`, as
/// `shadelab render` draws it, and the probe of pixel `(x, y)` (from the
/// top left) on it.
pub fn probe_preset(
    preset: &Preset,
    width: u32,
    height: u32,
    overrides: BTreeMap<String, Vec<f32>>,
    pixel: [u32; 2],
) -> Result<super::probe::PixelReport, HeadlessRenderError> {
    let gl = HeadlessGl::new(Profile::Core)?;
    let mut renderer = Renderer::new(gl.gl(), preset, overrides, &mut FsLoader)?;
    let target = Framebuffer::color_depth(gl.gl(), width, height, TextureFormat::Rgba8)?;
    let report = super::probe::probe_pixel(
        &mut renderer,
        gl.gl(),
        &target,
        pixel,
        &preset.include_roots(),
    );
    Ok(report)
}

//! Where a rendered image goes: a PNG or JPEG file, chosen by extension and
//! written with [`crate::fsutil::replace_file`], or PNG on standard output.
//!
//! The target is parsed (and refused) before anything is rendered, so a bad
//! `-o` never costs a render and never touches the path.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

use image::ImageEncoder;

/// An encoding shadelab writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    Png,
    /// JPEG has no alpha: it is dropped.
    Jpeg,
}

/// Where to write an image.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ImageTarget {
    /// `-`: PNG to standard output.
    Stdout,
    File {
        path: PathBuf,
        format: ImageFormat,
    },
}

/// Why an image target was refused or could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ImageFileError {
    #[error(
        "{}: unknown image format `.{ext}`; use .png, .jpg or .jpeg (or - for PNG on standard output)",
        path.display()
    )]
    UnknownExtension { path: PathBuf, ext: String },
    #[error(
        "{}: no extension to choose the image format by; use .png, .jpg or .jpeg (or - for PNG on standard output)",
        path.display()
    )]
    NoExtension { path: PathBuf },
    #[error("-: standard output is a terminal; redirect it (`-o - > out.png`) or name a file")]
    StdoutIsTerminal,
    #[error("{}: cannot encode the image: {source}", target.display())]
    Encode {
        target: PathBuf,
        source: image::ImageError,
    },
    #[error("{}: {source}", target.display())]
    Write {
        target: PathBuf,
        source: std::io::Error,
    },
}

impl ImageTarget {
    /// `-` is standard output; a device (`/dev/null`, `/dev/full`) gets PNG;
    /// anything else must end in `.png`, `.jpg` or `.jpeg` (any case).
    pub fn parse(path: &Path) -> Result<ImageTarget, ImageFileError> {
        if path == Path::new("-") {
            return Ok(ImageTarget::Stdout);
        }
        let Some(ext) = path.extension() else {
            if is_device(path) {
                return Ok(ImageTarget::File {
                    path: path.to_path_buf(),
                    format: ImageFormat::Png,
                });
            }
            return Err(ImageFileError::NoExtension {
                path: path.to_path_buf(),
            });
        };
        let ext = ext.to_string_lossy();
        let format = match ext.to_ascii_lowercase().as_str() {
            "png" => ImageFormat::Png,
            "jpg" | "jpeg" => ImageFormat::Jpeg,
            _ => {
                return Err(ImageFileError::UnknownExtension {
                    path: path.to_path_buf(),
                    ext: ext.into_owned(),
                });
            }
        };
        Ok(ImageTarget::File {
            path: path.to_path_buf(),
            format,
        })
    }

    /// The name to show the user.
    pub fn display_path(&self) -> PathBuf {
        match self {
            ImageTarget::Stdout => PathBuf::from("-"),
            ImageTarget::File { path, .. } => path.clone(),
        }
    }

    /// Refuses a target that cannot work whatever the image is (a terminal
    /// for standard output), so the caller can say so before rendering.
    pub fn ready(&self) -> Result<(), ImageFileError> {
        if *self == ImageTarget::Stdout && std::io::stdout().is_terminal() {
            return Err(ImageFileError::StdoutIsTerminal);
        }
        Ok(())
    }

    /// Encodes `rgba` (rows top to bottom) and writes it; a file is replaced
    /// whole or not at all.
    pub fn write(&self, rgba: &[u8], width: u32, height: u32) -> Result<(), ImageFileError> {
        self.ready()?;
        let format = match self {
            ImageTarget::Stdout => ImageFormat::Png,
            ImageTarget::File { format, .. } => *format,
        };
        let target = self.display_path();
        let bytes =
            encode(format, rgba, width, height).map_err(|source| ImageFileError::Encode {
                target: target.clone(),
                source,
            })?;
        let written = match self {
            ImageTarget::Stdout => {
                let mut out = std::io::stdout().lock();
                out.write_all(&bytes).and_then(|()| out.flush())
            }
            ImageTarget::File { path, .. } => crate::fsutil::replace_file(path, &bytes),
        };
        written.map_err(|source| ImageFileError::Write { target, source })
    }
}

fn is_device(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::metadata(path).is_ok_and(|m| {
        let t = m.file_type();
        t.is_char_device() || t.is_block_device()
    })
}

/// The whole file in memory, so nothing reaches the disk until encoding worked.
fn encode(
    format: ImageFormat,
    rgba: &[u8],
    width: u32,
    height: u32,
) -> Result<Vec<u8>, image::ImageError> {
    let mut bytes = Vec::new();
    match format {
        ImageFormat::Png => image::codecs::png::PngEncoder::new(&mut bytes).write_image(
            rgba,
            width,
            height,
            image::ExtendedColorType::Rgba8,
        )?,
        ImageFormat::Jpeg => {
            let rgb: Vec<u8> = rgba
                .chunks_exact(4)
                .flat_map(|p| [p[0], p[1], p[2]])
                .collect();
            image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 92).write_image(
                &rgb,
                width,
                height,
                image::ExtendedColorType::Rgb8,
            )?
        }
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extensions_choose_the_format() {
        let file = |p: &str| match ImageTarget::parse(Path::new(p)).unwrap() {
            ImageTarget::File { format, .. } => format,
            ImageTarget::Stdout => panic!("{p} is a file"),
        };
        assert_eq!(file("a.png"), ImageFormat::Png);
        assert_eq!(file("a.JPG"), ImageFormat::Jpeg);
        assert_eq!(file("dir/a.jpeg"), ImageFormat::Jpeg);
        assert_eq!(
            ImageTarget::parse(Path::new("-")).unwrap(),
            ImageTarget::Stdout
        );
        assert!(matches!(
            ImageTarget::parse(Path::new("a.gif")),
            Err(ImageFileError::UnknownExtension { .. })
        ));
        assert!(matches!(
            ImageTarget::parse(Path::new("out")),
            Err(ImageFileError::NoExtension { .. })
        ));
    }

    #[test]
    fn jpeg_drops_alpha_and_reads_back() {
        let rgba = [200u8, 10, 10, 0].repeat(16 * 8);
        let bytes = encode(ImageFormat::Jpeg, &rgba, 16, 8).unwrap();
        let back = image::load_from_memory(&bytes).unwrap().to_rgb8();
        assert_eq!(back.dimensions(), (16, 8));
        assert!(back.get_pixel(3, 3)[0] > 150);
    }
}

//! The files the pickers offer, listed from the preset's folder (on a
//! loader thread with each scene load, never on the frame thread).

use std::path::{Path, PathBuf};

use crate::preset::Preset;

/// Presets, models and images beside a preset, each list sorted.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FolderFiles {
    /// The `.toml` files of the preset's folder.
    pub presets: Vec<PathBuf>,
    /// `.obj` files in the preset's folder and in `assets/` beside it.
    pub models: Vec<PathBuf>,
    /// Images for texture slots, from the same folders.
    pub images: Vec<PathBuf>,
}

const MODEL_EXTENSIONS: &[&str] = &["obj"];
const IMAGE_EXTENSIONS: &[&str] = &["png", "jpg", "jpeg", "hdr"];

impl FolderFiles {
    /// Reads the folders (blocking: call it on a loader thread).
    pub fn beside(preset: &Preset) -> FolderFiles {
        let Some(dir) = preset.source.as_ref().and_then(|p| p.parent()) else {
            return FolderFiles::default();
        };
        let assets = [dir.to_path_buf(), dir.join("assets"), dir.join("../assets")];
        FolderFiles {
            presets: with_extensions(&[dir.to_path_buf()], &["toml"]),
            models: with_extensions(&assets, MODEL_EXTENSIONS),
            images: with_extensions(&assets, IMAGE_EXTENSIONS),
        }
    }
}

fn with_extensions(dirs: &[PathBuf], extensions: &[&str]) -> Vec<PathBuf> {
    let wanted = |p: &Path| {
        p.extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| extensions.contains(&e.to_ascii_lowercase().as_str()))
    };
    let mut files: Vec<PathBuf> = dirs
        .iter()
        .filter_map(|d| std::fs::read_dir(d).ok())
        .flat_map(|rd| rd.filter_map(|e| e.ok().map(|e| e.path())))
        .filter(|p| wanted(p))
        .collect();
    files.sort();
    files
}

/// Whether two paths name one file (the same path, or the same canonical one).
pub fn same_file(a: &Path, b: &Path) -> bool {
    a == b || matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}

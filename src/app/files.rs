//! The files the pickers offer, listed from the preset's folder (on a
//! loader thread with each scene load, never on the frame thread), and
//! listed again when a file appears in, leaves or is renamed in one of
//! those folders ([`FolderWatch`]).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use notify::{Config, EventKind, EventKindMask, RecommendedWatcher, RecursiveMode};

use super::jobs::Wake;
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
        Self::list(&Self::folders(preset))
    }

    /// Reads [`FolderFiles::folders`] (blocking: call it on a loader thread).
    pub fn list(folders: &[PathBuf]) -> FolderFiles {
        let Some(dir) = folders.first() else {
            return FolderFiles::default();
        };
        FolderFiles {
            presets: with_extensions(std::slice::from_ref(dir), &["toml"]),
            models: with_extensions(folders, MODEL_EXTENSIONS),
            images: with_extensions(folders, IMAGE_EXTENSIONS),
        }
    }

    /// The folders the lists come from: the preset's own first, then
    /// `assets/` beside it and beside its parent.
    pub fn folders(preset: &Preset) -> Vec<PathBuf> {
        match preset.source.as_ref().and_then(|p| p.parent()) {
            Some(dir) => vec![dir.to_path_buf(), dir.join("assets"), dir.join("../assets")],
            None => Vec::new(),
        }
    }
}

/// Watches the folders of [`FolderFiles::folders`]: a file created,
/// removed or renamed in one marks the lists stale and wakes the frame
/// loop, which lists them again on a loader thread. A folder that does not
/// exist is not watched (it is listed again with the next scene).
pub struct FolderWatch {
    _watcher: RecommendedWatcher,
    stale: Arc<AtomicBool>,
}

impl FolderWatch {
    /// `None` when the platform gives no watcher; the lists then change
    /// only with a scene load.
    pub fn new(folders: &[PathBuf], wake: Wake) -> Option<FolderWatch> {
        let stale = Arc::new(AtomicBool::new(false));
        let flag = stale.clone();
        let config = Config::default().with_event_kinds(
            EventKindMask::CREATE | EventKindMask::REMOVE | EventKindMask::MODIFY_NAME,
        );
        let handler = move |event: notify::Result<notify::Event>| {
            let listed = |e: &notify::Event| {
                matches!(
                    e.kind,
                    EventKind::Create(_) | EventKind::Remove(_) | EventKind::Modify(_)
                )
            };
            if event.as_ref().map_or(true, listed) && !flag.swap(true, Ordering::AcqRel) {
                wake();
            }
        };
        let mut watcher = <RecommendedWatcher as notify::Watcher>::new(handler, config)
            .map_err(|e| log::warn!("the file lists will not follow the folders: {e}"))
            .ok()?;
        for dir in folders {
            // A folder that does not exist cannot be watched: skipped.
            let _ = notify::Watcher::watch(&mut watcher, dir, RecursiveMode::NonRecursive);
        }
        Some(FolderWatch {
            _watcher: watcher,
            stale,
        })
    }

    /// Whether a folder changed since the last call.
    pub fn take_stale(&self) -> bool {
        self.stale.swap(false, Ordering::AcqRel)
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

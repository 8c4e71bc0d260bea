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
use crate::ui::PathCompletions;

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

/// At most this many candidates are listed.
const MAX_CANDIDATES: usize = 40;

/// Where a typed path points: `~/` is the home folder, a relative path is
/// relative to `base` (the preset's folder).
pub fn resolve_typed(typed: &str, base: &Path) -> PathBuf {
    let typed = typed.trim();
    if let Some(rest) = typed.strip_prefix("~/")
        && let Some(home) = std::env::var_os("HOME")
    {
        return PathBuf::from(home).join(rest);
    }
    base.join(typed)
}

/// The folders and openable files (models, images, `.hdr`) whose names
/// start with what is typed after the last `/`, case-insensitively;
/// hidden entries only when the typed name starts with a dot. Blocking:
/// call it on a loader thread.
pub fn complete(typed: &str, base: &Path) -> PathCompletions {
    let (head, stem) = match typed.rfind('/') {
        Some(slash) => typed.split_at(slash + 1),
        None => ("", typed),
    };
    let folder = if head.is_empty() {
        base.to_path_buf()
    } else {
        resolve_typed(head, base)
    };
    let wanted = stem.to_lowercase();
    let mut found: Vec<(bool, String)> = std::fs::read_dir(&folder)
        .into_iter()
        .flatten()
        .filter_map(|entry| {
            let entry = entry.ok()?;
            let name = entry.file_name().into_string().ok()?;
            if !name.to_lowercase().starts_with(&wanted)
                || (name.starts_with('.') && !stem.starts_with('.'))
            {
                return None;
            }
            // Follows links, as opening the file would.
            let is_dir = entry.path().is_dir();
            (is_dir || openable(Path::new(&name))).then_some((is_dir, name))
        })
        .collect();
    found.sort_by(|a, b| b.0.cmp(&a.0).then_with(|| a.1.cmp(&b.1)));
    PathCompletions {
        typed: typed.to_string(),
        candidates: found
            .into_iter()
            .take(MAX_CANDIDATES)
            .map(|(is_dir, name)| format!("{head}{name}{}", if is_dir { "/" } else { "" }))
            .collect(),
    }
}

/// Whether the workbench can open this file by its kind (see `DropFile`).
pub fn openable(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .is_some_and(|e| {
            MODEL_EXTENSIONS.contains(&e.as_str()) || IMAGE_EXTENSIONS.contains(&e.as_str())
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder() -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        for f in [
            "Bunny.obj",
            "bench.png",
            "notes.txt",
            "sky.hdr",
            ".hidden.obj",
        ] {
            std::fs::write(dir.path().join(f), b"").unwrap();
        }
        std::fs::create_dir(dir.path().join("models")).unwrap();
        std::fs::write(dir.path().join("models/wave.obj"), b"").unwrap();
        dir
    }

    #[test]
    fn completions_list_folders_first_then_openable_files_by_prefix() {
        let dir = folder();
        let all = complete("", dir.path());
        assert_eq!(
            all.candidates,
            ["models/", "Bunny.obj", "bench.png", "sky.hdr"]
        );
        // Case-insensitive on the typed name; the typed folder is kept.
        assert_eq!(
            complete("b", dir.path()).candidates,
            ["Bunny.obj", "bench.png"]
        );
        assert_eq!(
            complete("models/w", dir.path()).candidates,
            ["models/wave.obj"]
        );
        assert_eq!(complete(".h", dir.path()).candidates, [".hidden.obj"]);
        assert!(complete("nothing/", dir.path()).candidates.is_empty());
        // An absolute folder completes as typed.
        let absolute = format!("{}/mo", dir.path().display());
        assert_eq!(
            complete(&absolute, Path::new("/")).candidates,
            [format!("{}/models/", dir.path().display())]
        );
    }

    #[test]
    fn typed_paths_resolve_against_the_base_or_home() {
        let base = Path::new("/presets");
        assert_eq!(
            resolve_typed("a/b.obj", base),
            Path::new("/presets/a/b.obj")
        );
        assert_eq!(resolve_typed("/x.png", base), Path::new("/x.png"));
        if let Some(home) = std::env::var_os("HOME") {
            assert_eq!(
                resolve_typed("~/m.obj", base),
                Path::new(&home).join("m.obj")
            );
        }
    }
}

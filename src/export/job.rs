//! The `export` job: shader files, folders and presets in, files out.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::{ExportError, Format, file_names, load};
use crate::check;
use crate::fsutil;
use crate::preset::Preset;
use crate::stage::Stage;

/// One shader to export, with where its includes may come from.
#[derive(Debug, Clone)]
pub struct Item {
    pub path: PathBuf,
    pub stage: Stage,
    pub include_roots: Vec<PathBuf>,
}

/// The shaders under `paths`: files, folders (as `check` collects them)
/// and presets (`.toml`: every program of every pass), each file once.
pub fn collect(
    paths: &[PathBuf],
    stage: Option<Stage>,
    include_roots: &[PathBuf],
) -> Result<(Vec<Item>, Vec<String>), String> {
    let mut items: Vec<Item> = Vec::new();
    let mut warnings = Vec::new();
    let push = |items: &mut Vec<Item>, item: Item| {
        if !items
            .iter()
            .any(|i| i.path == item.path && i.stage == item.stage)
        {
            items.push(item);
        }
    };
    for path in paths {
        if path.extension().is_some_and(|e| e == "toml") {
            let preset = Preset::load(path).map_err(|e| e.to_string())?;
            let mut roots = preset.include_roots();
            roots.extend(include_roots.iter().cloned());
            for pass in &preset.passes {
                for (file, stage) in [
                    (&pass.vertex, Stage::Vertex),
                    (&pass.fragment, Stage::Fragment),
                ] {
                    push(
                        &mut items,
                        Item {
                            path: file.clone(),
                            stage,
                            include_roots: roots.clone(),
                        },
                    );
                }
            }
            continue;
        }
        let collected =
            check::collect_files(std::slice::from_ref(path), stage).map_err(|e| e.to_string())?;
        warnings.extend(collected.warnings);
        let mut roots = include_roots.to_vec();
        if path.is_dir() {
            roots.push(path.clone());
        }
        for (file, stage) in collected.files {
            push(
                &mut items,
                Item {
                    path: file,
                    stage,
                    include_roots: roots.clone(),
                },
            );
        }
    }
    Ok((items, warnings))
}

/// What became of one shader.
#[derive(Debug)]
pub struct Outcome {
    pub path: PathBuf,
    pub stage: Stage,
    /// Every file written (outputs and sidecars).
    pub written: Vec<PathBuf>,
    /// Why some or all of it was not exported.
    pub errors: Vec<ExportError>,
}

/// The name an item's outputs start with: its file stem, or, when two
/// items of one stage share a stem, the stem and its folder's name.
fn output_names(items: &[Item]) -> Vec<String> {
    let stem = |i: &Item| {
        i.path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "shader".into())
    };
    let mut count: HashMap<(String, Stage), usize> = HashMap::new();
    for i in items {
        *count.entry((stem(i), i.stage)).or_default() += 1;
    }
    items
        .iter()
        .map(|i| {
            let s = stem(i);
            if count[&(s.clone(), i.stage)] > 1
                && let Some(folder) = i.path.parent().and_then(Path::file_name)
            {
                format!("{}-{s}", folder.to_string_lossy())
            } else {
                s
            }
        })
        .collect()
}

/// Exports every item to every format into `out_dir` (made if missing).
/// Each output is written whole or not at all.
pub fn run(items: &[Item], formats: &[Format], out_dir: &Path) -> Vec<Outcome> {
    let names = output_names(items);
    let made = std::fs::create_dir_all(out_dir).map_err(|e| ExportError::Read {
        message: format!("{}: {e}", out_dir.display()),
        io: true,
    });
    items
        .iter()
        .zip(names)
        .map(|(item, name)| {
            let mut outcome = Outcome {
                path: item.path.clone(),
                stage: item.stage,
                written: Vec::new(),
                errors: Vec::new(),
            };
            if let Err(e) = &made {
                outcome.errors.push(e.clone());
                return outcome;
            }
            let exportable = match load(&item.path, item.stage, &item.include_roots) {
                Ok(e) => e,
                Err(e) => {
                    outcome.errors.push(e);
                    return outcome;
                }
            };
            for &format in formats {
                let exported = match exportable.write(format) {
                    Ok(e) => e,
                    Err(e) => {
                        outcome.errors.push(e);
                        continue;
                    }
                };
                let (code_name, sidecar_name) = file_names(&name, item.stage, format);
                for (file, bytes) in [
                    (out_dir.join(code_name), exported.bytes()),
                    (
                        out_dir.join(sidecar_name),
                        exported.sidecar_json().into_bytes(),
                    ),
                ] {
                    match fsutil::replace_file(&file, &bytes) {
                        Ok(()) => outcome.written.push(file),
                        Err(e) => outcome.errors.push(ExportError::Read {
                            message: format!("{}: {e}", file.display()),
                            io: true,
                        }),
                    }
                }
            }
            outcome
        })
        .collect()
}

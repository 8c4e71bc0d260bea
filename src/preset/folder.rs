//! A folder of shaders opened without a preset: its fragment shader on a
//! sphere, with the default camera, light and environment.

use std::path::{Path, PathBuf};

use super::{Preset, PresetError};

/// Builds a preset for `dir`: the first `.frag`/`.fs` (by name) on a sphere,
/// with the folder's first `.vert`/`.vs`, or the shipped common.vert.
pub fn folder_preset(dir: &Path) -> Result<Preset, PresetError> {
    // The preset's paths are resolved against its folder: they must not be
    // relative to the current one as well (`shadelab myshaders`).
    let absolute = std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf());
    let dir = absolute.as_path();
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| rd.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.sort();
    let with_ext = |exts: &[&str]| {
        files
            .iter()
            .find(|p| {
                p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| exts.contains(&e))
            })
            .cloned()
    };
    let fragment = with_ext(&["frag", "fs"]).unwrap_or_else(|| dir.join("main.frag"));
    let vertex = with_ext(&["vert", "vs"])
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/common.vert"));
    let text = format!(
        "name = {name:?}\n\
         [[pass]]\nkind = \"forward\"\nvertex = {vertex:?}\nfragment = {fragment:?}\n\
         [camera]\ndistance = 3\npitch = 15\n\
         [environment]\nkind = \"procedural\"\n\
         [[object]]\nshape = \"sphere\"\nradius = 1\nsegments = 128\nrings = 64\n",
        name = dir.file_name().map_or_else(
            || dir.display().to_string(),
            |n| n.to_string_lossy().into_owned()
        ),
        vertex = vertex.display().to_string(),
        fragment = fragment.display().to_string(),
    );
    Preset::parse(&text, dir.join("(folder)"), dir)
}

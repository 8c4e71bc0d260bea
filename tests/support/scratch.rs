//! Scratch folders for tests and benchmarks that save files for real.

use std::fs;
use std::path::Path;

/// Copies a folder tree (the shipped shaders and presets into a scratch
/// folder the test may save into).
pub fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            fs::copy(e.path(), target).unwrap();
        }
    }
}

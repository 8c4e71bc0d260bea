//! Writing files without ever destroying the one that was there.
//!
//! [`replace_file`] writes the new bytes to a temporary file in the target's
//! own folder, flushes it to disk, and renames it over the target. A failure
//! at any step (a full disk, a read-only folder, a crash) leaves the old file
//! whole and removes the temporary one. Renders, screenshots and preset saves
//! all go through it.
//!
//! What the target may be:
//! - missing, or a regular file: replaced atomically (a symlink to a regular
//!   file is followed, so the link survives and its target is replaced; the
//!   replaced file keeps its permissions; a file with other hard links
//!   gets a new inode under this name, the other names keep the old bytes);
//! - a character or block device (`/dev/null`, `/dev/full`): written in place,
//!   since renaming over a device would swap it for a plain file; a write
//!   error is reported as it comes;
//! - a folder, a FIFO or a socket: refused before anything is written (a FIFO
//!   with no reader would block forever; pipe through `-o -` instead).

use std::fs::{self, OpenOptions};
use std::io::{self, Write};
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Writes `bytes` to `path` so that the old content survives any failure.
pub fn replace_file(path: &Path, bytes: &[u8]) -> io::Result<()> {
    match fs::metadata(path) {
        Ok(meta) => {
            let kind = meta.file_type();
            if kind.is_file() {
                // Through a symlink, replace what it points at, not the link.
                let real = fs::canonicalize(path)?;
                write_then_rename(&real, bytes, Some(meta.permissions()))
            } else if kind.is_char_device() || kind.is_block_device() {
                let mut f = OpenOptions::new().write(true).open(path)?;
                f.write_all(bytes)?;
                f.flush()
            } else if kind.is_dir() {
                Err(io::Error::new(io::ErrorKind::IsADirectory, "is a folder"))
            } else {
                Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    "not a regular file (a FIFO or a socket); shadelab only writes files and devices",
                ))
            }
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => write_then_rename(path, bytes, None),
        Err(e) => Err(e),
    }
}

/// The temporary file beside `path`: hidden, and unique per process and
/// call, so two writers never share one.
fn temp_path(path: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "file".into());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

fn write_then_rename(
    path: &Path,
    bytes: &[u8],
    permissions: Option<fs::Permissions>,
) -> io::Result<()> {
    let temp = temp_path(path);
    let result = (|| {
        let mut f = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)?;
        f.write_all(bytes)?;
        if let Some(p) = permissions {
            f.set_permissions(p)?;
        }
        // On disk before the rename, so a crash cannot leave an empty file.
        f.sync_all()?;
        drop(f);
        fs::rename(&temp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_a_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        replace_file(&path, b"one").unwrap();
        replace_file(&path, b"two").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"two");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_symlink_keeps_pointing_at_the_new_content() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.txt");
        let link = dir.path().join("link.txt");
        fs::write(&real, b"old").unwrap();
        std::os::unix::fs::symlink(&real, &link).unwrap();
        replace_file(&link, b"new").unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read(&real).unwrap(), b"new");
    }

    #[test]
    fn a_folder_is_refused_and_left_alone() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub");
        fs::create_dir(&path).unwrap();
        assert!(replace_file(&path, b"x").is_err());
        assert!(path.is_dir());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_replaced_file_keeps_its_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.toml");
        fs::write(&path, b"old").unwrap();
        fs::set_permissions(&path, fs::Permissions::from_mode(0o640)).unwrap();
        replace_file(&path, b"new").unwrap();
        let mode = fs::metadata(&path).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o640);
    }

    #[test]
    fn a_fifo_is_refused_unopened() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("pipe.png");
        let made = std::process::Command::new("mkfifo").arg(&path).status();
        if !made.is_ok_and(|s| s.success()) {
            return; // no mkfifo here: nothing to test
        }
        // Opening it for writing would block with no reader: it must not be opened.
        let e = replace_file(&path, b"x").unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{e}");
    }

    #[test]
    fn a_full_device_reports_the_error() {
        if Path::new("/dev/full").exists() {
            let e = replace_file(Path::new("/dev/full"), b"x").unwrap_err();
            assert_eq!(e.raw_os_error(), Some(28), "{e}"); // ENOSPC
        }
    }
}

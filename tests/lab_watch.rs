//! The folder watcher against real file-system events: every way editors
//! save ends in exactly one delivery of the final contents.

use std::fs::{self, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::Duration;

use shadelab::lab::{FileChange, WatchOptions, Watcher, content_hash};

/// Long enough that a loaded machine never splits one scripted save.
const QUIET: Duration = Duration::from_millis(300);
/// How long to wait for an expected delivery.
const PATIENCE: Duration = Duration::from_secs(20);

struct Rig {
    _dir: tempfile::TempDir,
    file: PathBuf,
    watcher: Watcher,
    rx: Receiver<FileChange>,
    wakes: Arc<AtomicUsize>,
}

fn rig(settle_on_close: bool) -> Rig {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a.frag");
    fs::write(&file, "original\n").unwrap();
    let (tx, rx) = mpsc::channel();
    let wakes = Arc::new(AtomicUsize::new(0));
    let w = wakes.clone();
    let watcher = Watcher::new(
        vec![file.clone()],
        WatchOptions {
            quiet: QUIET,
            settle_on_close,
        },
        tx,
        Box::new(move || {
            w.fetch_add(1, Ordering::SeqCst);
        }),
    )
    .unwrap();
    Rig {
        _dir: dir,
        file,
        watcher,
        rx,
        wakes,
    }
}

/// Every delivery until none has come for three quiet windows, after the
/// first one (which must come within `PATIENCE`, unless `expect_none`).
fn deliveries(rx: &Receiver<FileChange>, expect_none: bool) -> Vec<FileChange> {
    let mut out = Vec::new();
    let first = if expect_none { QUIET * 3 } else { PATIENCE };
    match rx.recv_timeout(first) {
        Ok(c) => out.push(c),
        Err(RecvTimeoutError::Timeout) if expect_none => return out,
        Err(e) => panic!("no delivery: {e}"),
    }
    while let Ok(c) = rx.recv_timeout(QUIET * 3) {
        out.push(c);
    }
    out
}

fn texts(changes: &[FileChange]) -> Vec<String> {
    changes
        .iter()
        .map(|c| c.text().unwrap().to_string())
        .collect()
}

fn canonical(p: &Path) -> PathBuf {
    fs::canonicalize(p).unwrap()
}

#[test]
fn every_save_style_delivers_the_final_contents_once() {
    let r = rig(true);
    let dir = r.file.parent().unwrap().to_path_buf();

    // In place.
    fs::write(&r.file, "in place\n").unwrap();
    let got = deliveries(&r.rx, false);
    assert_eq!(texts(&got), ["in place\n"]);
    assert_eq!(got[0].path, canonical(&r.file));
    assert_eq!(got[0].hash, content_hash(b"in place\n"));
    // A lone save is not held for the quiet window: its writer closed the file.
    assert!(got[0].read_at - got[0].first_event < QUIET, "{got:?}");

    // vim / JetBrains / VS Code: a temporary file renamed over the original.
    let tmp = dir.join(".a.frag.swp");
    fs::write(&tmp, "renamed\n").unwrap();
    fs::rename(&tmp, &r.file).unwrap();
    assert_eq!(texts(&deliveries(&r.rx, false)), ["renamed\n"]);

    // Truncate, pause, write, on one descriptor.
    let mut f = OpenOptions::new()
        .write(true)
        .truncate(true)
        .open(&r.file)
        .unwrap();
    std::thread::sleep(Duration::from_millis(5));
    f.write_all(b"truncated then written\n").unwrap();
    drop(f);
    assert_eq!(
        texts(&deliveries(&r.rx, false)),
        ["truncated then written\n"]
    );

    // Truncate and close, then write: the empty file is never delivered.
    drop(fs::File::create(&r.file).unwrap());
    std::thread::sleep(Duration::from_millis(50));
    let mut f = OpenOptions::new().append(true).open(&r.file).unwrap();
    f.write_all(b"two opens\n").unwrap();
    drop(f);
    let got = deliveries(&r.rx, false);
    assert_eq!(texts(&got), ["two opens\n"]);
    // The second close came within the window of the first: held for it.
    assert!(got[0].read_at - got[0].first_event >= QUIET, "{got:?}");

    // Delete, then recreate: the folder's watch sees the new file.
    fs::remove_file(&r.file).unwrap();
    std::thread::sleep(Duration::from_millis(5));
    fs::write(&r.file, "recreated\n").unwrap();
    assert_eq!(texts(&deliveries(&r.rx, false)), ["recreated\n"]);

    // The same bytes again: nothing.
    fs::write(&r.file, "recreated\n").unwrap();
    assert!(deliveries(&r.rx, true).is_empty());

    // A burst of 50 renames, 15 ms apart: the first save is delivered at
    // once (nothing came before it within the window), the rest coalesce
    // into one delivery of the last.
    for i in 0..50 {
        fs::write(&tmp, format!("burst {i}\n")).unwrap();
        fs::rename(&tmp, &r.file).unwrap();
        std::thread::sleep(Duration::from_millis(15));
    }
    let got = texts(&deliveries(&r.rx, false));
    assert_eq!(got.len(), 2, "{got:?}");
    assert_ne!(got[0], "burst 49\n");
    assert_eq!(got[1], "burst 49\n");

    // One wake per delivery (each read delivers one file here).
    assert_eq!(r.wakes.load(Ordering::SeqCst), 7);
    drop(r.watcher);
}

#[test]
fn without_settling_a_burst_of_in_place_saves_delivers_once() {
    let r = rig(false);
    for i in 0..50 {
        fs::write(&r.file, format!("burst {i}\n")).unwrap();
        std::thread::sleep(Duration::from_millis(15));
    }
    assert_eq!(texts(&deliveries(&r.rx, false)), ["burst 49\n"]);
    assert_eq!(r.wakes.load(Ordering::SeqCst), 1);
}

#[test]
fn the_file_set_can_change_and_paths_are_canonical() {
    let r = rig(true);
    let other_dir = tempfile::tempdir().unwrap();
    let other = other_dir.path().join("b.glsl");
    fs::write(&other, "b0\n").unwrap();
    // A spelling with `.` and a file that does not exist yet.
    let later = r.file.parent().unwrap().join("./later.glsl");
    r.watcher.set_files(vec![
        r.file.clone(),
        other_dir.path().join(".").join("b.glsl"),
        later.clone(),
    ]);
    // set_files is asynchronous: give it a moment.
    std::thread::sleep(Duration::from_millis(200));

    fs::write(&other, "b1\n").unwrap();
    let got = deliveries(&r.rx, false);
    assert_eq!(texts(&got), ["b1\n"]);
    assert_eq!(got[0].path, canonical(&other));

    fs::write(&later, "created\n").unwrap();
    let got = deliveries(&r.rx, false);
    assert_eq!(texts(&got), ["created\n"]);
    assert_eq!(got[0].path, canonical(&later));

    // Dropped from the set: its saves are not reported any more.
    r.watcher.set_files(vec![r.file.clone()]);
    std::thread::sleep(Duration::from_millis(200));
    fs::write(&other, "b2\n").unwrap();
    fs::write(&later, "again\n").unwrap();
    assert!(deliveries(&r.rx, true).is_empty());
    fs::write(&r.file, "still watched\n").unwrap();
    assert_eq!(texts(&deliveries(&r.rx, false)), ["still watched\n"]);
}

#[test]
fn dropping_the_watcher_stops_its_thread() {
    let r = rig(true);
    drop(r.watcher);
    // The thread held the only sender.
    assert!(matches!(
        r.rx.recv_timeout(PATIENCE),
        Err(RecvTimeoutError::Disconnected)
    ));
}

#[test]
fn a_folder_deleted_and_recreated_is_watched_again() {
    let dir = tempfile::tempdir().unwrap();
    let shaders = dir.path().join("shaders");
    fs::create_dir(&shaders).unwrap();
    let file = shaders.join("a.frag");
    fs::write(&file, "original\n").unwrap();
    let file = canonical(&file);
    let (tx, rx) = mpsc::channel();
    let _watcher = Watcher::new(
        vec![file.clone()],
        WatchOptions {
            quiet: QUIET,
            settle_on_close: true,
        },
        tx,
        Box::new(|| {}),
    )
    .unwrap();
    // `rm -rf shaders && cp -r backup shaders`, as a checkout does.
    fs::remove_dir_all(&shaders).unwrap();
    std::thread::sleep(QUIET);
    fs::create_dir(&shaders).unwrap();
    fs::write(&file, "restored\n").unwrap();
    assert_eq!(texts(&deliveries(&rx, false)), ["restored\n"]);
    // And the new folder's watch works for the next save.
    fs::write(&file, "edited\n").unwrap();
    assert_eq!(texts(&deliveries(&rx, false)), ["edited\n"]);
}

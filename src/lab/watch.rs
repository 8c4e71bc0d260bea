//! Watching the user's files from a thread of its own.
//!
//! Editors save in many ways: in place (truncate, write, close), by writing
//! a temporary file and renaming it over the original (vim, JetBrains "safe
//! write", VS Code), or by deleting and recreating the file. A watch on the
//! file itself dies with the first rename or delete, so we watch the
//! *parent folder* of every file of interest (non-recursive) and filter the
//! folder's events by path: a file renamed into place, or recreated, is
//! seen like any other write.
//!
//! Per file, events are coalesced: a delivery happens once the file has been
//! quiet for [`WatchOptions::quiet`]. One exception makes single saves
//! fast: an event that says a writer has finished (closed after writing,
//! renamed into place) is delivered at once when it is the first such event
//! for the file in a quiet window. A second one inside the window means a
//! burst (a script, a formatter, `git checkout`), and the burst is delivered
//! once, when it has calmed down ([`WatchOptions::settle_on_close`] turns
//! the exception off).
//!
//! The file is read here, never on the caller's thread. A read that finds
//! the file missing or empty (a save caught between its truncate and its
//! write) delivers nothing and waits for the next event; a read whose bytes
//! hash to what was last delivered (or, for the files given at start, to
//! what was on disk then) delivers nothing either.

use std::collections::hash_map::DefaultHasher;
use std::collections::{HashMap, HashSet};
use std::hash::Hasher;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use notify::event::{AccessKind, AccessMode, ModifyKind, RenameMode};
use notify::{Config, Event, EventKind, EventKindMask, RecommendedWatcher, RecursiveMode};

/// The most the watcher reads of one file (shaders, presets, models, textures).
const MAX_WATCHED_BYTES: u64 = 1 << 30;

/// A watched file's bytes. Regular files only and bounded: a watched path
/// may become a FIFO or a link to a device, which must not block or grow
/// the watcher.
fn read_watched(path: &Path) -> std::io::Result<Vec<u8>> {
    crate::glsl::source::read_regular(path, MAX_WATCHED_BYTES)
}

/// How the watcher coalesces events.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WatchOptions {
    /// How long a file must be quiet before it is read (default 10 ms).
    pub quiet: Duration,
    /// Deliver a save at once when its writer says it is done (close after
    /// write, rename into place) and the file had no such event within
    /// `quiet` before (default `true`). With `false`, every delivery waits
    /// for `quiet`.
    pub settle_on_close: bool,
}

impl Default for WatchOptions {
    fn default() -> Self {
        WatchOptions {
            quiet: Duration::from_millis(10),
            settle_on_close: true,
        }
    }
}

/// A file's new contents, read on the watcher thread.
#[derive(Debug, Clone)]
pub struct FileChange {
    /// The canonical path.
    pub path: PathBuf,
    /// The whole file. Shaders and presets are UTF-8 text (see [`FileChange::text`]);
    /// textures are not.
    pub bytes: Arc<[u8]>,
    /// [`content_hash`] of `bytes`.
    pub hash: u64,
    /// When the first event of this change arrived.
    pub first_event: Instant,
    /// When the file was read.
    pub read_at: Instant,
}

impl FileChange {
    /// The contents as text, if they are UTF-8.
    pub fn text(&self) -> Option<&str> {
        std::str::from_utf8(&self.bytes).ok()
    }
}

/// The hash the watcher compares contents by.
pub fn content_hash(bytes: &[u8]) -> u64 {
    let mut h = DefaultHasher::new();
    h.write(bytes);
    h.finish()
}

/// Why the watcher could not start.
#[derive(Debug, thiserror::Error)]
pub enum WatchError {
    #[error("file watcher: {0}")]
    Notify(#[from] notify::Error),
    #[error("cannot start the watcher thread: {0}")]
    Thread(#[from] std::io::Error),
    #[error("the watcher thread stopped while starting")]
    Stopped,
}

enum Msg {
    Event(notify::Result<Event>),
    SetFiles(Vec<PathBuf>),
    Stop,
}

/// How often a deleted folder is looked for again.
const LOST_FOLDER_RETRY: Duration = Duration::from_millis(250);

/// Changes the set of files a running [`Watcher`] reports; `Send` and cheap
/// to clone, so a worker thread can keep the set in step with includes.
#[derive(Clone)]
pub struct WatchHandle {
    tx: Sender<Msg>,
}

impl WatchHandle {
    /// Replaces the files of interest. Their folders are watched from now
    /// on; folders no file needs any more are dropped.
    pub fn set_files(&self, files: Vec<PathBuf>) {
        let _ = self.tx.send(Msg::SetFiles(files));
    }
}

/// A folder watcher on its own thread; stops (and joins) when dropped.
pub struct Watcher {
    handle: WatchHandle,
    thread: Option<JoinHandle<()>>,
}

impl Watcher {
    /// Starts watching `files` and returns once their folders are watched
    /// and their current contents hashed, so a save made after this returns
    /// is never missed. Each change is sent on `changes`, then `wake` is
    /// called (the window passes its event-loop proxy).
    pub fn new(
        files: Vec<PathBuf>,
        options: WatchOptions,
        changes: Sender<FileChange>,
        wake: Box<dyn Fn() + Send>,
    ) -> Result<Watcher, WatchError> {
        let (tx, rx) = mpsc::channel();
        let (ready_tx, ready_rx) = mpsc::channel();
        let events = tx.clone();
        let thread = std::thread::Builder::new()
            .name("shadelab-watch".into())
            .spawn(move || {
                let config = Config::default().with_event_kinds(
                    EventKindMask::CREATE
                        | EventKindMask::REMOVE
                        | EventKindMask::MODIFY_DATA
                        | EventKindMask::MODIFY_NAME
                        | EventKindMask::ACCESS_CLOSE,
                );
                let notify = match <RecommendedWatcher as notify::Watcher>::new(
                    move |e| {
                        let _ = events.send(Msg::Event(e));
                    },
                    config,
                ) {
                    Ok(w) => w,
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                        return;
                    }
                };
                let mut state = State {
                    options,
                    notify,
                    files: HashMap::new(),
                    dirs: HashSet::new(),
                    lost: HashSet::new(),
                    canonical_dirs: HashMap::new(),
                    changes,
                    wake,
                };
                state.set_files(files, true);
                let _ = ready_tx.send(Ok(()));
                state.run(rx);
            })?;
        match ready_rx.recv() {
            Ok(Ok(())) => Ok(Watcher {
                handle: WatchHandle { tx },
                thread: Some(thread),
            }),
            Ok(Err(e)) => {
                let _ = thread.join();
                Err(WatchError::Notify(e))
            }
            Err(_) => {
                let _ = thread.join();
                Err(WatchError::Stopped)
            }
        }
    }

    /// See [`WatchHandle::set_files`]. Files new to the set are not hashed
    /// up front: their first change is always delivered.
    pub fn set_files(&self, files: Vec<PathBuf>) {
        self.handle.set_files(files);
    }

    /// A handle for changing the file set from another thread.
    pub fn handle(&self) -> WatchHandle {
        self.handle.clone()
    }
}

impl Drop for Watcher {
    fn drop(&mut self) {
        let _ = self.handle.tx.send(Msg::Stop);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The canonical form of a path whose file may not exist (yet): its
/// folder canonicalised, then its name.
pub fn canonical(path: &Path) -> PathBuf {
    if let Ok(p) = std::fs::canonicalize(path) {
        return p;
    }
    match (path.parent(), path.file_name()) {
        (Some(dir), Some(name)) => match std::fs::canonicalize(dir) {
            Ok(d) => d.join(name),
            Err(_) => std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()),
        },
        _ => path.to_path_buf(),
    }
}

#[derive(Default)]
struct FileState {
    /// Set while a read is due: the first event's time and when to read.
    pending: Option<(Instant, Instant)>,
    last_hash: Option<u64>,
    /// The last event that said a writer finished.
    last_settle: Option<Instant>,
    /// The tracker of the last rename into place (inotify reports a rename
    /// twice, as `To` and as `Both`).
    last_rename: Option<usize>,
}

struct State {
    options: WatchOptions,
    notify: RecommendedWatcher,
    files: HashMap<PathBuf, FileState>,
    dirs: HashSet<PathBuf>,
    /// Watched folders that were deleted (or renamed away): retried until
    /// they exist again, then their files are read.
    lost: HashSet<PathBuf>,
    /// Reported folder spelling → canonical folder.
    canonical_dirs: HashMap<PathBuf, PathBuf>,
    changes: Sender<FileChange>,
    wake: Box<dyn Fn() + Send>,
}

/// What an event says about a file it names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Signal {
    /// Something changed; read once the file is quiet.
    Activity,
    /// A writer finished: closed after writing, or renamed into place.
    Settled,
    /// The file left (deleted, renamed away) or was only looked at.
    Ignore,
}

fn signals(kind: &EventKind, paths: usize) -> Vec<Signal> {
    let one = |s| vec![s; paths];
    match kind {
        EventKind::Access(AccessKind::Close(AccessMode::Write)) => one(Signal::Settled),
        EventKind::Access(_) | EventKind::Remove(_) => one(Signal::Ignore),
        EventKind::Modify(ModifyKind::Name(RenameMode::From)) => one(Signal::Ignore),
        EventKind::Modify(ModifyKind::Name(RenameMode::To)) => one(Signal::Settled),
        // [from, to]: only the destination gains contents.
        EventKind::Modify(ModifyKind::Name(RenameMode::Both)) => (0..paths)
            .map(|i| {
                if i + 1 == paths {
                    Signal::Settled
                } else {
                    Signal::Ignore
                }
            })
            .collect(),
        _ => one(Signal::Activity),
    }
}

impl State {
    fn run(&mut self, rx: Receiver<Msg>) {
        loop {
            let retry = (!self.lost.is_empty()).then(|| Instant::now() + LOST_FOLDER_RETRY);
            let next = self
                .files
                .values()
                .filter_map(|f| f.pending.map(|p| p.1))
                .chain(retry)
                .min();
            let msg = match next {
                None => rx.recv().map_err(|_| RecvTimeoutError::Disconnected),
                Some(at) => rx.recv_timeout(at.saturating_duration_since(Instant::now())),
            };
            match msg {
                Ok(Msg::Event(Ok(event))) => self.on_event(event),
                Ok(Msg::Event(Err(e))) => log::warn!("file watcher: {e}"),
                Ok(Msg::SetFiles(files)) => self.set_files(files, false),
                Ok(Msg::Stop) | Err(RecvTimeoutError::Disconnected) => return,
                Err(RecvTimeoutError::Timeout) => {}
            }
            self.rewatch_lost();
            self.read_due();
        }
    }

    /// A watched folder that went away takes its inotify watch with it.
    fn lose(&mut self, dir: &Path) {
        if self.dirs.remove(dir) {
            let _ = notify::Watcher::unwatch(&mut self.notify, dir);
            self.lost.insert(dir.to_path_buf());
        }
    }

    /// Watches lost folders again once they exist, and reads their files:
    /// a folder recreated with its files (`git checkout`, a copy) sends no
    /// event we could have seen.
    fn rewatch_lost(&mut self) {
        if self.lost.is_empty() {
            return;
        }
        let back: Vec<PathBuf> = self.lost.iter().filter(|d| d.is_dir()).cloned().collect();
        for dir in back {
            if notify::Watcher::watch(&mut self.notify, &dir, RecursiveMode::NonRecursive).is_err()
            {
                continue;
            }
            self.lost.remove(&dir);
            self.dirs.insert(dir.clone());
            let now = Instant::now();
            for (path, f) in &mut self.files {
                if path.parent() == Some(dir.as_path()) {
                    f.pending = Some((f.pending.map_or(now, |p| p.0), now));
                }
            }
        }
    }

    fn set_files(&mut self, files: Vec<PathBuf>, seed: bool) {
        let wanted: HashMap<PathBuf, PathBuf> =
            files.iter().map(|f| (canonical(f), f.clone())).collect();
        self.files.retain(|p, _| wanted.contains_key(p));
        let dirs: HashSet<PathBuf> = wanted
            .keys()
            .filter_map(|p| p.parent().map(Path::to_path_buf))
            .collect();
        for gone in self.dirs.difference(&dirs) {
            let _ = notify::Watcher::unwatch(&mut self.notify, gone);
        }
        self.lost.retain(|d| dirs.contains(d));
        let mut watched = HashSet::new();
        for dir in dirs {
            if self.dirs.contains(&dir) {
                watched.insert(dir);
                continue;
            }
            if !dir.is_dir() {
                // Not there (yet): watched once it appears.
                self.lost.insert(dir);
                continue;
            }
            match notify::Watcher::watch(&mut self.notify, &dir, RecursiveMode::NonRecursive) {
                Ok(()) => {
                    self.canonical_dirs.insert(dir.clone(), dir.clone());
                    watched.insert(dir);
                }
                Err(e) => log::warn!("cannot watch {}: {e}", dir.display()),
            }
        }
        self.dirs = watched;
        for path in wanted.keys() {
            if self.files.contains_key(path) {
                continue;
            }
            // Hashed after the folder's watch is in place: a save from now
            // on is either in this hash or in an event.
            let last_hash = if seed {
                read_watched(path).ok().map(|b| content_hash(&b))
            } else {
                None
            };
            self.files.insert(
                path.clone(),
                FileState {
                    last_hash,
                    ..FileState::default()
                },
            );
        }
    }

    /// The key in `files` for a path an event names, if it is one of ours.
    fn key(&mut self, path: &Path) -> Option<PathBuf> {
        if self.files.contains_key(path) {
            return Some(path.to_path_buf());
        }
        let (dir, name) = (path.parent()?, path.file_name()?);
        let dir = match self.canonical_dirs.get(dir) {
            Some(d) => d.clone(),
            None => {
                let d = std::fs::canonicalize(dir).ok()?;
                self.canonical_dirs.insert(dir.to_path_buf(), d.clone());
                d
            }
        };
        let p = dir.join(name);
        self.files.contains_key(&p).then_some(p)
    }

    fn on_event(&mut self, event: Event) {
        let now = Instant::now();
        if event.need_rescan() {
            // Events were lost: look at every file once it is quiet.
            for f in self.files.values_mut() {
                let first = f.pending.map_or(now, |p| p.0);
                f.pending = Some((first, now + self.options.quiet));
            }
            return;
        }
        if matches!(event.kind, EventKind::Remove(_)) {
            // The folder itself, or a file of a folder that is gone.
            for path in &event.paths {
                if self.dirs.contains(path) {
                    self.lose(path);
                } else if let Some(dir) = path.parent()
                    && self.dirs.contains(dir)
                    && !dir.is_dir()
                {
                    self.lose(dir);
                }
            }
        }
        let tracker = event.attrs.tracker();
        let signals = signals(&event.kind, event.paths.len());
        for (path, signal) in event.paths.iter().zip(signals) {
            if signal == Signal::Ignore {
                continue;
            }
            let Some(key) = self.key(path) else {
                continue;
            };
            let quiet = self.options.quiet;
            let settle = self.options.settle_on_close;
            let f = self.files.get_mut(&key).expect("key() found it");
            let is_rename = matches!(event.kind, EventKind::Modify(ModifyKind::Name(_)));
            if is_rename && tracker.is_some() {
                if f.last_rename == tracker {
                    continue; // the same rename, reported again
                }
                f.last_rename = tracker;
            }
            let first = f.pending.map_or(now, |p| p.0);
            let due = match signal {
                Signal::Settled => {
                    let isolated = f.last_settle.is_none_or(|t| now - t >= quiet);
                    f.last_settle = Some(now);
                    if settle && isolated { now } else { now + quiet }
                }
                _ => now + quiet,
            };
            f.pending = Some((first, due));
        }
    }

    fn read_due(&mut self) {
        let now = Instant::now();
        let due: Vec<PathBuf> = self
            .files
            .iter()
            .filter(|(_, f)| f.pending.is_some_and(|p| p.1 <= now))
            .map(|(p, _)| p.clone())
            .collect();
        let mut sent = false;
        for path in due {
            let f = self.files.get_mut(&path).expect("listed above");
            let (first_event, _) = f.pending.take().expect("pending");
            let bytes = match read_watched(&path) {
                Ok(b) if !b.is_empty() => b,
                // Gone or empty: mid-save; the next event brings the rest.
                _ => continue,
            };
            let read_at = Instant::now();
            let hash = content_hash(&bytes);
            if f.last_hash == Some(hash) {
                continue;
            }
            f.last_hash = Some(hash);
            let change = FileChange {
                path,
                bytes: bytes.into(),
                hash,
                first_event,
                read_at,
            };
            if self.changes.send(change).is_ok() {
                sent = true;
            }
        }
        if sent {
            (self.wake)();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use notify::event::{CreateKind, DataChange, RemoveKind};

    #[test]
    fn rename_both_settles_only_its_destination() {
        let kind = EventKind::Modify(ModifyKind::Name(RenameMode::Both));
        assert_eq!(signals(&kind, 2), vec![Signal::Ignore, Signal::Settled]);
    }

    #[test]
    fn leaving_events_are_ignored() {
        for kind in [
            EventKind::Remove(RemoveKind::File),
            EventKind::Modify(ModifyKind::Name(RenameMode::From)),
            EventKind::Access(AccessKind::Close(AccessMode::Read)),
        ] {
            assert_eq!(signals(&kind, 1), vec![Signal::Ignore], "{kind:?}");
        }
        for kind in [
            EventKind::Create(CreateKind::File),
            EventKind::Modify(ModifyKind::Data(DataChange::Any)),
            EventKind::Any,
        ] {
            assert_eq!(signals(&kind, 1), vec![Signal::Activity], "{kind:?}");
        }
    }

    #[test]
    fn missing_files_canonicalise_through_their_folder() {
        let dir = tempfile::tempdir().unwrap();
        let real = std::fs::canonicalize(dir.path()).unwrap();
        assert_eq!(
            canonical(&dir.path().join("./nope.glsl")),
            real.join("nope.glsl")
        );
    }
}

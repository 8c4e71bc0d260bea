//! The reload pipeline: a save on disk becomes a new program in a pass.
//!
//! ```text
//!  watcher thread        worker thread                     GL thread (the window)
//!  event → quiet → read → FileChange → prepare → link ───→ apply: fence? adopt, swap,
//!                         (includes, bridge,   (linker       drop old; render,
//!                          lint, naga; no GL)   thread)      mark_first_frame
//! ```
//!
//! With a [`Linker`] (a GL context shared with the frame thread's, on a
//! thread of its own) the driver's compile and link and the uniform table
//! are done off the frame thread, which keeps drawing the running program
//! and only adopts a finished one. Without one (no shared context could be
//! made) the GL thread links in `apply`, as it always did.
//!
//! The worker keeps the latest contents of every file the watcher delivered
//! and reads the others from disk. A change reloads every program whose
//! files (shaders and includes) contain the changed path, so an include edit
//! reloads all its dependants. A program that fails to validate or to link
//! is never swapped in: the pass keeps running its last good program and
//! [`PassStatus`] says so, with the diagnostics at the user's lines.
//!
//! The set of watched files follows each program's includes: after every
//! attempt the worker re-registers what the attempt read, including a
//! missing include (so creating it reloads the program), and, while the
//! attempt failed, the files of the program still running.

use std::collections::{HashMap, HashSet, VecDeque};
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::diag::{Diagnostic, Origin};
use crate::gl::{Fence, FenceStatus, Program};
use crate::glsl::source::{self, Rooted, SourceLoader};
use crate::preset::{PassKind, Preset};
use crate::render::Renderer;
use crate::render::program::{self, DetachedProgram, Prepared, ProgramError};

use super::linker::{LinkFailed, LinkerHandle};

use super::watch::{self, FileChange, WatchError, WatchHandle, WatchOptions, Watcher};

/// Files that are not shaders but that the window reloads itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ResourceKind {
    /// The preset file: reload the preset (and make a new pipeline).
    Preset,
    /// A texture, model or environment image the preset names.
    Asset,
}

/// Pipeline settings.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReloadOptions {
    pub watch: WatchOptions,
}

/// Where the time of one reload went. Instants, so the caller can subtract
/// its own (a save's start, in the benchmark).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Timings {
    /// The first file-system event of the save.
    pub first_event: Instant,
    /// The watcher read the file.
    pub read_at: Instant,
    pub prepare_start: Instant,
    pub prepare_end: Instant,
    /// The driver's compile and link (on the linker's thread when
    /// `linked_on_worker`, else on the GL thread).
    pub link_start: Option<Instant>,
    pub link_end: Option<Instant>,
    pub linked_on_worker: bool,
    /// The GL thread took the result in.
    pub applied: Option<Instant>,
    /// Set by [`ReloadPipeline::mark_first_frame`].
    pub first_frame: Option<Instant>,
}

impl Timings {
    /// Event → read: the quiet window (when one applied) and the read.
    pub fn read(&self) -> Duration {
        self.read_at - self.first_event
    }

    /// Read → the worker starting on it.
    pub fn to_worker(&self) -> Duration {
        self.prepare_start.saturating_duration_since(self.read_at)
    }

    /// Includes, bridge, lint and naga.
    pub fn prepare(&self) -> Duration {
        self.prepare_end - self.prepare_start
    }

    /// The worker done (validated, and linked when it links) → the GL
    /// thread picking it up.
    pub fn to_gl(&self) -> Option<Duration> {
        let done = if self.linked_on_worker {
            self.link_end?
        } else {
            self.prepare_end
        };
        Some(self.applied?.saturating_duration_since(done))
    }

    /// The driver's compile and link.
    pub fn link(&self) -> Option<Duration> {
        Some(self.link_end? - self.link_start?)
    }

    /// Linked and taken in by the GL thread → the first frame with the
    /// program done.
    pub fn frame(&self) -> Option<Duration> {
        let from = if self.linked_on_worker {
            self.applied?
        } else {
            self.link_end?
        };
        Some(self.first_frame?.saturating_duration_since(from))
    }

    /// First event → first frame.
    pub fn total(&self) -> Option<Duration> {
        Some(self.first_frame? - self.first_event)
    }

    /// The known steps in order, for a status line.
    pub fn stages(&self) -> Vec<(&'static str, Duration)> {
        let mut out = vec![
            ("read", self.read()),
            ("queue", self.to_worker()),
            ("validate", self.prepare()),
        ];
        let link = self.link().map(|d| ("compile+link", d));
        let wait = self.to_gl().map(|d| ("wait", d));
        if self.linked_on_worker {
            out.extend(link.into_iter().chain(wait));
        } else {
            out.extend(wait.into_iter().chain(link));
        }
        out.extend(self.frame().map(|d| ("frame", d)));
        out
    }
}

/// What the worker made of a save that passed its judges.
pub enum Built {
    /// Validated: the GL thread compiles and links it (no linker).
    Prepared(Box<Prepared>),
    /// Compiled and linked by the linker; the GL thread adopts the program
    /// once `fence` has signalled.
    Linked {
        program: Box<DetachedProgram>,
        fence: Fence,
    },
}

/// The worker's verdict on one program, on its way to the GL thread.
pub struct ReloadResult {
    pub pass: usize,
    /// The file whose change caused it, and its hash.
    pub trigger: PathBuf,
    pub hash: u64,
    /// `Err`: refused by `step`.
    pub outcome: Result<Built, ProgramError>,
    pub step: Step,
    pub timings: Timings,
}

enum Update {
    Program(Box<ReloadResult>),
    Resource(ResourceKind, FileChange),
}

/// Which step refused a program.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// Includes, bridge, lint or naga (the worker).
    Validate,
    /// The driver's compile or link (the linker's thread, else the GL thread).
    Link,
}

/// What [`ReloadPipeline::apply`] did.
#[derive(Debug, Clone)]
pub enum Applied {
    /// The pass runs a new program.
    Swapped {
        pass: usize,
        trigger: PathBuf,
        hash: u64,
        timings: Timings,
    },
    /// The new source was refused; the pass keeps its last good program.
    Kept {
        pass: usize,
        trigger: PathBuf,
        hash: u64,
        step: Step,
        diagnostics: Vec<Diagnostic>,
    },
    /// A preset or asset file changed: the window reloads it.
    Resource {
        kind: ResourceKind,
        change: FileChange,
    },
}

impl Applied {
    pub fn is_swap(&self) -> bool {
        matches!(self, Applied::Swapped { .. })
    }
}

/// One pass as the UI shows it.
#[derive(Debug, Clone)]
pub struct PassStatus {
    pub kind: PassKind,
    pub vertex: PathBuf,
    pub fragment: PathBuf,
    /// The files the running program was built from.
    pub files: Vec<PathBuf>,
    /// The latest attempt's diagnostics: its errors when it was refused,
    /// else the running program's warnings and notes.
    pub diagnostics: Vec<Diagnostic>,
    /// `false` while the latest source is refused and the pass runs the
    /// last good program (the UI's marker).
    pub current: bool,
    /// Programs swapped in so far.
    pub reloads: u64,
    /// The pass draws a placeholder: no build of it has succeeded yet.
    pub placeholder: bool,
    /// The last reload that reached a frame.
    pub last: Option<Timings>,
}

/// Counts since the pipeline started, for tests and the status bar.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// File changes the worker received.
    pub changes: u64,
    /// Programs validated (`prepare`).
    pub prepares: u64,
    pub prepare_errors: u64,
    /// Programs compiled and linked by the driver.
    pub links: u64,
    pub link_errors: u64,
    pub swaps: u64,
    /// Worker results skipped because a newer one for the same pass was queued.
    pub superseded: u64,
}

#[derive(Default)]
struct Counters {
    changes: AtomicU64,
    prepares: AtomicU64,
    prepare_errors: AtomicU64,
    links: AtomicU64,
    link_errors: AtomicU64,
    swaps: AtomicU64,
    superseded: AtomicU64,
}

fn bump(c: &AtomicU64) {
    c.fetch_add(1, Ordering::Relaxed);
}

/// A program the worker rebuilds when one of its files changes.
#[derive(Debug, Clone)]
pub struct ProgramSpec {
    pub pass: usize,
    pub vertex: PathBuf,
    pub fragment: PathBuf,
    /// Shaders and includes it was built from.
    pub files: Vec<PathBuf>,
    /// Folders its includes may come from besides each shader's own.
    pub include_roots: Vec<PathBuf>,
}

/// Watches a renderer's files and turns saves into programs. Owned by the
/// GL thread; one per renderer (a new preset gets a new pipeline). Dropping
/// it stops both threads.
pub struct ReloadPipeline {
    // Dropped first: stopping the watcher disconnects the worker.
    watcher: Option<Watcher>,
    worker: Option<JoinHandle<()>>,
    results: Receiver<Update>,
    queued: VecDeque<Update>,
    status: Vec<PassStatus>,
    awaiting_frame: Vec<(usize, Timings)>,
    counters: Arc<Counters>,
    watched: Arc<Mutex<Vec<PathBuf>>>,
}

impl ReloadPipeline {
    /// Watches every pass's files and the preset's other files (the preset
    /// itself, textures, models, the environment image). `wake` is called
    /// whenever something is ready for [`ReloadPipeline::apply`].
    pub fn new(
        renderer: &Renderer,
        preset: &Preset,
        options: ReloadOptions,
        wake: Box<dyn Fn() + Send>,
    ) -> Result<ReloadPipeline, WatchError> {
        Self::new_linking(renderer, preset, options, None, wake)
    }

    /// [`ReloadPipeline::new`], compiling and linking on `linker`'s thread
    /// (when given) rather than on the GL thread.
    pub fn new_linking(
        renderer: &Renderer,
        preset: &Preset,
        options: ReloadOptions,
        linker: Option<LinkerHandle>,
        wake: Box<dyn Fn() + Send>,
    ) -> Result<ReloadPipeline, WatchError> {
        let mut programs = Vec::new();
        let mut status = Vec::new();
        let mut shaders: HashSet<PathBuf> = HashSet::new();
        for pass in 0..renderer.pass_count() {
            let (kind, vertex, fragment) = renderer.pass_info(pass);
            let p = renderer.program(pass);
            shaders.extend([vertex.to_path_buf(), fragment.to_path_buf()]);
            programs.push(ProgramSpec {
                pass,
                vertex: vertex.to_path_buf(),
                fragment: fragment.to_path_buf(),
                files: p.files.clone(),
                include_roots: preset.include_roots(),
            });
            status.push(PassStatus {
                kind,
                vertex: vertex.to_path_buf(),
                fragment: fragment.to_path_buf(),
                files: p.files.clone(),
                diagnostics: p.diagnostics.clone(),
                current: true,
                reloads: 0,
                placeholder: false,
                last: None,
            });
        }
        let resources = preset
            .files()
            .into_iter()
            .filter(|f| !shaders.contains(f))
            .map(|f| {
                let kind = if preset.source.as_ref() == Some(&f) {
                    ResourceKind::Preset
                } else {
                    ResourceKind::Asset
                };
                (f, kind)
            })
            .collect();
        Self::with_programs_linking(programs, resources, status, options, linker, wake)
    }

    /// [`ReloadPipeline::new`] from parts: the programs, the other files and
    /// the initial status of each pass (same order as `programs`' passes).
    pub fn with_programs(
        programs: Vec<ProgramSpec>,
        resources: Vec<(PathBuf, ResourceKind)>,
        status: Vec<PassStatus>,
        options: ReloadOptions,
        wake: Box<dyn Fn() + Send>,
    ) -> Result<ReloadPipeline, WatchError> {
        Self::with_programs_linking(programs, resources, status, options, None, wake)
    }

    /// [`ReloadPipeline::with_programs`] with an optional linker.
    pub fn with_programs_linking(
        programs: Vec<ProgramSpec>,
        resources: Vec<(PathBuf, ResourceKind)>,
        status: Vec<PassStatus>,
        options: ReloadOptions,
        linker: Option<LinkerHandle>,
        wake: Box<dyn Fn() + Send>,
    ) -> Result<ReloadPipeline, WatchError> {
        let mut files: Vec<PathBuf> = programs.iter().flat_map(|p| p.files.clone()).collect();
        files.extend(resources.iter().map(|r| r.0.clone()));
        let (change_tx, change_rx) = mpsc::channel();
        let watcher = Watcher::new(files, options.watch, change_tx, Box::new(|| {}))?;
        let (out, results) = mpsc::channel();
        let counters = Arc::new(Counters::default());
        let watched = Arc::new(Mutex::new(Vec::new()));
        let mut worker = Worker {
            programs: Vec::new(),
            resources: HashMap::new(),
            cache: HashMap::new(),
            canon: HashMap::new(),
            watch: watcher.handle(),
            watched: watched.clone(),
            out,
            wake,
            counters: counters.clone(),
            linker,
        };
        let (ready_tx, ready_rx) = mpsc::channel();
        // Judges every save: naga runs in place on its stack.
        let thread = crate::glsl::validate::spawn_judge_thread("shadelab-reload", move || {
            worker.start(programs, resources);
            let _ = ready_tx.send(());
            worker.run(change_rx);
        })?;
        // Startup only: the file set is known once this returns.
        let _ = ready_rx.recv();
        Ok(ReloadPipeline {
            watcher: Some(watcher),
            worker: Some(thread),
            results,
            queued: VecDeque::new(),
            status,
            awaiting_frame: Vec::new(),
            counters,
            watched,
        })
    }

    /// Blocks until something is ready for [`ReloadPipeline::apply`], at
    /// most `timeout`; `true` when something is. For loops without an event
    /// loop (tests, benchmarks); the window waits for `wake` instead.
    pub fn wait(&mut self, timeout: Duration) -> bool {
        if !self.queued.is_empty() {
            return true;
        }
        match self.results.recv_timeout(timeout) {
            Ok(u) => {
                self.queued.push_back(u);
                true
            }
            Err(RecvTimeoutError::Timeout | RecvTimeoutError::Disconnected) => false,
        }
    }

    /// Something is queued that [`ReloadPipeline::apply`] could not take
    /// in yet (a program whose fence has not signalled): call it again on
    /// a later frame.
    pub fn pending(&self) -> bool {
        !self.queued.is_empty()
    }

    /// On the GL thread, with the renderer's context current: swaps in what
    /// the worker built (adopting what the linker linked, once its fence
    /// has signalled; linking here what it only validated), or keeps the
    /// running program and records why. Of several results queued for one
    /// pass only the newest is taken. Never blocks: a program whose fence
    /// has not signalled stays queued, with everything after it, for a
    /// later call ([`ReloadPipeline::pending`]). Returns what happened, in
    /// order.
    pub fn apply(&mut self, renderer: &mut Renderer, gl: &Rc<glow::Context>) -> Vec<Applied> {
        self.queued.extend(self.results.try_iter());
        let updates: Vec<Update> = self.queued.drain(..).collect();
        let mut newest: HashMap<usize, usize> = HashMap::new();
        for (i, u) in updates.iter().enumerate() {
            if let Update::Program(r) = u {
                newest.insert(r.pass, i);
            }
        }
        let mut out = Vec::new();
        let mut blocked = false;
        for (i, u) in updates.into_iter().enumerate() {
            if blocked {
                self.queued.push_back(u);
                continue;
            }
            match u {
                Update::Resource(kind, change) => out.push(Applied::Resource { kind, change }),
                Update::Program(r) if newest.get(&r.pass) != Some(&i) => {
                    bump(&self.counters.superseded);
                    discard(*r, gl);
                }
                Update::Program(r) => match self.apply_program(renderer, gl, *r) {
                    Taken::Done(applied) => out.extend(applied),
                    Taken::NotYet(r) => {
                        self.queued.push_back(Update::Program(r));
                        blocked = true;
                    }
                },
            }
        }
        out
    }

    fn apply_program(
        &mut self,
        renderer: &mut Renderer,
        gl: &Rc<glow::Context>,
        mut r: ReloadResult,
    ) -> Taken {
        if let Ok(Built::Linked { fence, .. }) = &r.outcome {
            match fence.status(gl) {
                FenceStatus::Signaled => {}
                FenceStatus::Pending => return Taken::NotYet(Box::new(r)),
                FenceStatus::Failed => {
                    let files = match &r.outcome {
                        Ok(Built::Linked { program, .. }) => program.files.clone(),
                        _ => Vec::new(),
                    };
                    discard_built(std::mem::replace(&mut r.outcome, Err(ProgramError {
                        diagnostics: vec![
                            Diagnostic::error(
                                Origin::Driver,
                                "the driver lost the program linked off the frame thread; the last good program runs on",
                            )
                            .at(crate::check::file_location(&r.trigger)),
                        ],
                        files,
                    })), gl);
                    r.step = Step::Link;
                }
            }
        }
        let Some(status) = self.status.get_mut(r.pass) else {
            discard(r, gl);
            return Taken::Done(None);
        };
        if r.pass >= renderer.pass_count() {
            discard(r, gl);
            return Taken::Done(None);
        }
        let (_, vertex, fragment) = renderer.pass_info(r.pass);
        if vertex != status.vertex || fragment != status.fragment {
            log::warn!("reload for pass {} does not match the renderer", r.pass);
            discard(r, gl);
            return Taken::Done(None);
        }
        let mut timings = r.timings;
        timings.applied = Some(Instant::now());
        let refused = |status: &mut PassStatus, step, e: ProgramError| {
            status.current = false;
            status.diagnostics = e.diagnostics.clone();
            Applied::Kept {
                pass: r.pass,
                trigger: r.trigger.clone(),
                hash: r.hash,
                step,
                diagnostics: e.diagnostics,
            }
        };
        let linked = match r.outcome {
            Err(e) => return Taken::Done(Some(refused(status, r.step, e))),
            Ok(Built::Linked { program, fence }) => {
                fence.delete(gl);
                program.attach(gl)
            }
            Ok(Built::Prepared(prepared)) => {
                timings.link_start = timings.applied;
                let linked = program::link(gl, *prepared);
                timings.link_end = Some(Instant::now());
                bump(&self.counters.links);
                match linked {
                    Ok(p) => p,
                    Err(e) => {
                        bump(&self.counters.link_errors);
                        return Taken::Done(Some(refused(status, Step::Link, e)));
                    }
                }
            }
        };
        status.files = linked.files.clone();
        status.diagnostics = linked.diagnostics.clone();
        status.current = true;
        status.placeholder = false;
        status.reloads += 1;
        // The old program is deleted here, with the context current.
        drop(renderer.swap_program(r.pass, linked));
        bump(&self.counters.swaps);
        self.awaiting_frame.push((r.pass, timings));
        Taken::Done(Some(Applied::Swapped {
            pass: r.pass,
            trigger: r.trigger,
            hash: r.hash,
            timings,
        }))
    }

    /// Marks a pass whose program was refused before the pipeline started
    /// (the renderer runs a placeholder): its errors show, as after a
    /// refused save, until a good save replaces it.
    pub fn refused_at_start(&mut self, pass: usize, error: ProgramError) {
        if let Some(status) = self.status.get_mut(pass) {
            status.current = false;
            status.placeholder = true;
            status.files = error.files;
            status.diagnostics = error.diagnostics;
        }
    }

    /// Call after the first frame drawn since [`ReloadPipeline::apply`]
    /// swapped programs in (after `glFinish` or the buffer swap, as the
    /// caller measures). Returns the completed timings.
    pub fn mark_first_frame(&mut self, at: Instant) -> Vec<(usize, Timings)> {
        let done: Vec<(usize, Timings)> = self
            .awaiting_frame
            .drain(..)
            .map(|(pass, mut t)| {
                t.first_frame = Some(at);
                (pass, t)
            })
            .collect();
        for (pass, t) in &done {
            self.status[*pass].last = Some(*t);
        }
        done
    }

    pub fn status(&self, pass: usize) -> &PassStatus {
        &self.status[pass]
    }

    pub fn statuses(&self) -> &[PassStatus] {
        &self.status
    }

    /// Every pass's current diagnostics, for the error panel.
    pub fn diagnostics(&self) -> impl Iterator<Item = (usize, &Diagnostic)> {
        self.status
            .iter()
            .enumerate()
            .flat_map(|(i, s)| s.diagnostics.iter().map(move |d| (i, d)))
    }

    pub fn stats(&self) -> Stats {
        let c = &self.counters;
        let get = |a: &AtomicU64| a.load(Ordering::Relaxed);
        Stats {
            changes: get(&c.changes),
            prepares: get(&c.prepares),
            prepare_errors: get(&c.prepare_errors),
            links: get(&c.links),
            link_errors: get(&c.link_errors),
            swaps: get(&c.swaps),
            superseded: get(&c.superseded),
        }
    }

    /// The files watched now (canonical), as the worker last set them.
    pub fn watched_files(&self) -> Vec<PathBuf> {
        self.watched.lock().map(|w| w.clone()).unwrap_or_default()
    }
}

impl ReloadPipeline {
    /// Stops both threads, then deletes, with the GL thread's context
    /// current, every program the linker made that was never taken in
    /// (results still queued or on their way). Dropping the pipeline
    /// instead stops the threads but cannot reach GL to delete them.
    pub fn close(mut self, gl: &Rc<glow::Context>) {
        drop(self.watcher.take());
        if let Some(t) = self.worker.take() {
            let _ = t.join();
        }
        self.queued.extend(self.results.try_iter());
        for update in self.queued.drain(..) {
            if let Update::Program(r) = update {
                discard(*r, gl);
            }
        }
    }
}

impl Drop for ReloadPipeline {
    fn drop(&mut self) {
        drop(self.watcher.take());
        if let Some(t) = self.worker.take() {
            let _ = t.join();
        }
    }
}

/// What [`ReloadPipeline::apply_program`] did with a result.
enum Taken {
    Done(Option<Applied>),
    /// Its fence has not signalled: queued again.
    NotYet(Box<ReloadResult>),
}

/// A result never swapped in: a program the linker made is deleted here
/// (it belongs to the share group, so the GL thread's context may).
fn discard(r: ReloadResult, gl: &Rc<glow::Context>) {
    discard_built(r.outcome, gl);
}

fn discard_built(outcome: Result<Built, ProgramError>, gl: &Rc<glow::Context>) {
    if let Ok(Built::Linked { program, fence }) = outcome {
        fence.delete(gl);
        drop(Program::adopt(gl, program.program));
    }
}

struct Entry {
    pass: usize,
    vertex: PathBuf,
    fragment: PathBuf,
    /// Canonical.
    files: HashSet<PathBuf>,
    include_roots: Vec<PathBuf>,
}

struct Worker {
    programs: Vec<Entry>,
    resources: HashMap<PathBuf, ResourceKind>,
    /// The latest contents the watcher delivered, by canonical path.
    cache: HashMap<PathBuf, Arc<[u8]>>,
    canon: HashMap<PathBuf, PathBuf>,
    watch: WatchHandle,
    watched: Arc<Mutex<Vec<PathBuf>>>,
    out: Sender<Update>,
    wake: Box<dyn Fn() + Send>,
    counters: Arc<Counters>,
    linker: Option<LinkerHandle>,
}

fn canonical_cached(memo: &mut HashMap<PathBuf, PathBuf>, path: &Path) -> PathBuf {
    if let Some(c) = memo.get(path) {
        return c.clone();
    }
    let c = watch::canonical(path);
    memo.insert(path.to_path_buf(), c.clone());
    c
}

/// The worker's loader: delivered contents first, else the disk. Records
/// every path asked for, found or not.
struct CacheLoader<'a> {
    cache: &'a HashMap<PathBuf, Arc<[u8]>>,
    canon: &'a mut HashMap<PathBuf, PathBuf>,
    requested: HashSet<PathBuf>,
}

impl SourceLoader for CacheLoader<'_> {
    fn load(&mut self, path: &Path) -> std::io::Result<String> {
        let c = canonical_cached(self.canon, path);
        let cached = self.cache.get(&c).cloned();
        self.requested.insert(c);
        match cached {
            Some(bytes) => source::decode(bytes.to_vec()),
            None => source::read_source(path),
        }
    }
}

impl Worker {
    fn start(&mut self, programs: Vec<ProgramSpec>, resources: Vec<(PathBuf, ResourceKind)>) {
        for p in programs {
            let files = p
                .files
                .iter()
                .map(|f| canonical_cached(&mut self.canon, f))
                .collect();
            self.programs.push(Entry {
                pass: p.pass,
                vertex: p.vertex,
                fragment: p.fragment,
                files,
                include_roots: p.include_roots,
            });
        }
        for (path, kind) in resources {
            let c = canonical_cached(&mut self.canon, &path);
            self.resources.insert(c, kind);
        }
        *self.watched.lock().expect("not poisoned") = self.watch_set();
    }

    fn run(&mut self, rx: Receiver<FileChange>) {
        while let Ok(first) = rx.recv() {
            let mut batch = vec![first];
            batch.extend(rx.try_iter());
            self.handle(batch);
        }
    }

    fn watch_set(&self) -> Vec<PathBuf> {
        let mut set: Vec<PathBuf> = self
            .programs
            .iter()
            .flat_map(|e| e.files.iter().cloned())
            .chain(self.resources.keys().cloned())
            .collect::<HashSet<_>>()
            .into_iter()
            .collect();
        set.sort();
        set
    }

    fn send(&self, update: Update) {
        if self.out.send(update).is_ok() {
            (self.wake)();
        }
    }

    fn handle(&mut self, batch: Vec<FileChange>) {
        // For each program, the newest change among its files.
        let mut affected: Vec<Option<usize>> = vec![None; self.programs.len()];
        for (i, change) in batch.iter().enumerate() {
            bump(&self.counters.changes);
            self.cache.insert(change.path.clone(), change.bytes.clone());
            if let Some(&kind) = self.resources.get(&change.path) {
                self.send(Update::Resource(kind, change.clone()));
            }
            for (e, slot) in self.programs.iter().zip(affected.iter_mut()) {
                if e.files.contains(&change.path) {
                    *slot = Some(i);
                }
            }
        }
        for (index, slot) in affected.into_iter().enumerate() {
            let Some(c) = slot else { continue };
            let change = &batch[c];
            let prepare_start = Instant::now();
            let entry = &self.programs[index];
            let mut loader = CacheLoader {
                cache: &self.cache,
                canon: &mut self.canon,
                requested: HashSet::new(),
            };
            // A panic in any judge is this save's internal error, never
            // the end of hot reload.
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                program::prepare(
                    &entry.vertex,
                    &entry.fragment,
                    &mut Rooted {
                        loader: &mut loader,
                        roots: &entry.include_roots,
                    },
                )
            }))
            .unwrap_or_else(|_| {
                Err(ProgramError {
                    diagnostics: vec![
                        Diagnostic::error(
                            Origin::Internal,
                            "internal error: shadelab panicked judging this save; the last good program runs on (please report it)",
                        )
                        .at(crate::check::file_location(&change.path)),
                    ],
                    files: vec![change.path.clone()],
                })
            });
            let prepare_end = Instant::now();
            let requested = loader.requested;
            bump(&self.counters.prepares);
            let entry = &mut self.programs[index];
            if outcome.is_ok() {
                entry.files = requested;
            } else {
                bump(&self.counters.prepare_errors);
                entry.files.extend(requested);
            }
            let pass = entry.pass;
            // Watch what it read before the GL thread hears of it.
            self.update_watch();
            let mut timings = Timings {
                first_event: change.first_event,
                read_at: change.read_at,
                prepare_start,
                prepare_end,
                link_start: None,
                link_end: None,
                linked_on_worker: false,
                applied: None,
                first_frame: None,
            };
            let (outcome, step) = match outcome {
                Ok(prepared) => self.link(prepared, &change.path, &mut timings),
                Err(e) => (Err(e), Step::Validate),
            };
            let result = ReloadResult {
                pass,
                trigger: change.path.clone(),
                hash: change.hash,
                outcome,
                step,
                timings,
            };
            self.send(Update::Program(Box::new(result)));
        }
    }

    /// The driver's compile and link on the linker's thread, when there is
    /// one; else the program goes to the GL thread to be linked there.
    fn link(
        &self,
        prepared: Prepared,
        trigger: &Path,
        timings: &mut Timings,
    ) -> (Result<Built, ProgramError>, Step) {
        let Some(linker) = &self.linker else {
            return (Ok(Built::Prepared(Box::new(prepared))), Step::Link);
        };
        let files = prepared.files();
        let reply = match linker.link(prepared) {
            Ok(reply) => reply,
            Err(LinkFailed::Stopped(prepared)) => {
                return (Ok(Built::Prepared(prepared)), Step::Link);
            }
            Err(LinkFailed::Lost) => {
                let e = ProgramError {
                    diagnostics: vec![
                        Diagnostic::error(
                            Origin::Internal,
                            "internal error: the link thread stopped while linking this save; the last good program runs on (please report it)",
                        )
                        .at(crate::check::file_location(trigger)),
                    ],
                    files,
                };
                return (Err(e), Step::Link);
            }
        };
        bump(&self.counters.links);
        timings.link_start = Some(reply.start);
        timings.link_end = Some(reply.end);
        timings.linked_on_worker = true;
        match reply.outcome {
            Ok((program, fence)) => (
                Ok(Built::Linked {
                    program: Box::new(program),
                    fence,
                }),
                Step::Link,
            ),
            Err(e) => {
                bump(&self.counters.link_errors);
                (Err(e), Step::Link)
            }
        }
    }

    fn update_watch(&self) {
        let set = self.watch_set();
        let mut watched = self.watched.lock().expect("not poisoned");
        if *watched != set {
            self.watch.set_files(set.clone());
            *watched = set;
        }
    }
}

//! The live loop: files watched on a thread, programs validated on a
//! worker, compiled and linked on a link thread (a context sharing the GL
//! thread's objects), swapped in on the GL thread, and the user's uniform
//! values kept across all of it. No window code here: the window passes a
//! wake callback (its event-loop proxy) and calls [`ReloadPipeline::apply`]
//! and [`ReloadPipeline::mark_first_frame`] from its frame.
//!
//! - [`watch`]: folder watches, per-file coalescing, reads off the frame thread.
//! - [`reload`]: the pipeline from a save to a swapped program, with timings.
//! - [`linker`]: the driver's compile and link off the frame thread.
//! - [`uniforms`]: tweaked values per preset, by name and type.

pub mod linker;
pub mod reload;
pub mod uniforms;
pub mod watch;

pub use linker::{LinkHook, Linker, LinkerHandle};
pub use reload::{
    Applied, Built, PassStatus, ProgramSpec, ReloadOptions, ReloadPipeline, ReloadResult,
    ResourceKind, Stats, Step, Timings,
};
pub use uniforms::{
    DefaultSource, UniformControl, UniformKey, UniformReport, UniformState, UniformStore,
    declared_type, preset_key,
};
pub use watch::{FileChange, WatchError, WatchHandle, WatchOptions, Watcher, content_hash};

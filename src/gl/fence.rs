//! A fence between two contexts that share objects: the reload worker's
//! context puts one after its work on a program, the frame thread's
//! context asks, without blocking, whether that work is complete.
//!
//! GL makes a shared object's new state visible to another context once
//! the commands that changed it have completed (and the object is bound
//! again there); a fence is how the other context learns that they have.
//! Sync objects are themselves shared between sharing contexts.

use glow::HasContext;

use super::error::GlError;

/// Whether the commands before a fence have completed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FenceStatus {
    Signaled,
    /// Not yet: ask again next frame.
    Pending,
    /// The driver lost the fence (a lost context): treat the work as failed.
    Failed,
}

/// A `glFenceSync` object. It has no context of its own, so it may move to
/// another thread; it is deleted by [`Fence::delete`] (one dropped without
/// it leaks a sync object, never deletes in the wrong context).
#[derive(Debug)]
pub struct Fence {
    sync: glow::Fence,
}

// SAFETY: a GLsync is a name, valid in every context that shares objects
// with the one that made it; nothing here touches GL until a method is
// called with the caller's current context.
unsafe impl Send for Fence {}

impl Fence {
    /// Puts a fence after every command issued so far in the current
    /// context and flushes, so that another context's wait can end.
    pub fn insert(gl: &glow::Context) -> Result<Fence, GlError> {
        // SAFETY: plain GL calls on the caller's current context.
        unsafe {
            let sync = gl
                .fence_sync(glow::SYNC_GPU_COMMANDS_COMPLETE, 0)
                .map_err(|e| GlError::create("fence", e))?;
            gl.flush();
            Ok(Fence { sync })
        }
    }

    /// Never blocks: a zero timeout.
    pub fn status(&self, gl: &glow::Context) -> FenceStatus {
        // SAFETY: `sync` is a live sync object shared with the current context.
        match unsafe { gl.client_wait_sync(self.sync, 0, 0) } {
            glow::ALREADY_SIGNALED | glow::CONDITION_SATISFIED => FenceStatus::Signaled,
            glow::TIMEOUT_EXPIRED => FenceStatus::Pending,
            _ => FenceStatus::Failed,
        }
    }

    /// Blocks up to `timeout` for the fence, flushing first. For the
    /// thread that made it (the link thread), never the frame thread.
    pub fn wait(&self, gl: &glow::Context, timeout: std::time::Duration) -> FenceStatus {
        let nanos = i32::try_from(timeout.as_nanos()).unwrap_or(i32::MAX);
        // SAFETY: `sync` is a live sync object of the current context.
        match unsafe { gl.client_wait_sync(self.sync, glow::SYNC_FLUSH_COMMANDS_BIT, nanos) } {
            glow::ALREADY_SIGNALED | glow::CONDITION_SATISFIED => FenceStatus::Signaled,
            glow::TIMEOUT_EXPIRED => FenceStatus::Pending,
            _ => FenceStatus::Failed,
        }
    }

    /// Deletes the sync object (in any context sharing it).
    pub fn delete(self, gl: &glow::Context) {
        // SAFETY: `sync` is live and deleted only here.
        unsafe { gl.delete_sync(self.sync) }
    }
}

//! GPU timing with `GL_TIME_ELAPSED` queries (core since GL 3.3,
//! `ARB_timer_query`).
//!
//! Only one `GL_TIME_ELAPSED` query can run at a time: do not nest them.
//! Results arrive some frames later; poll [`TimerQuery::result_ns`] (never
//! blocks) in a live view and use [`TimerQuery::wait_ns`] (blocks until the
//! GPU has finished the timed work) only in tests and benchmarks.
//!
//! Found by experiment: Mesa llvmpipe (22.3) times a query begun before the
//! context's first rendering (draw or clear) from 0, so the result is the
//! clock's absolute value (about the system uptime). Render something before
//! the first query.

use std::fmt;
use std::rc::Rc;

use glow::HasContext;

use super::error::GlError;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Never begun: the query name is not an object yet, so GL cannot be
    /// asked about it.
    Idle,
    Running,
    Ended,
}

/// A reusable time-elapsed query, deleted on drop (the context must be
/// current then).
pub struct TimerQuery {
    gl: Rc<glow::Context>,
    raw: glow::Query,
    phase: Phase,
}

impl fmt::Debug for TimerQuery {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TimerQuery")
            .field("raw", &self.raw)
            .field("phase", &self.phase)
            .finish()
    }
}

impl Drop for TimerQuery {
    fn drop(&mut self) {
        // SAFETY: `raw` was created on this context and is deleted only here.
        // Deleting a running query ends it.
        unsafe { self.gl.delete_query(self.raw) }
    }
}

impl TimerQuery {
    pub fn new(gl: &Rc<glow::Context>) -> Result<TimerQuery, GlError> {
        // SAFETY: the context is current.
        let raw = unsafe { gl.create_query() }.map_err(|e| GlError::create("query", e))?;
        Ok(TimerQuery {
            gl: Rc::clone(gl),
            raw,
            phase: Phase::Idle,
        })
    }

    /// Start timing the GL commands that follow. A query still running is
    /// ended first; an earlier result not yet read is discarded.
    pub fn begin(&mut self) {
        if self.phase == Phase::Running {
            self.end();
        }
        // SAFETY: the context is current; no other time-elapsed query runs
        // (the module's documented rule).
        unsafe { self.gl.begin_query(glow::TIME_ELAPSED, self.raw) }
        self.phase = Phase::Running;
    }

    /// Stop timing. Does nothing unless running.
    pub fn end(&mut self) {
        if self.phase != Phase::Running {
            return;
        }
        // SAFETY: the context is current and this query is the running one.
        unsafe { self.gl.end_query(glow::TIME_ELAPSED) }
        self.phase = Phase::Ended;
    }

    /// The elapsed GPU time in nanoseconds if the result is available now;
    /// `None` while the GPU is still behind, and before the first
    /// `begin`/`end`. Never blocks.
    pub fn result_ns(&self) -> Option<u64> {
        if self.phase != Phase::Ended {
            return None;
        }
        let available = self.query_u64(glow::QUERY_RESULT_AVAILABLE);
        (available != 0).then(|| self.query_u64(glow::QUERY_RESULT))
    }

    /// The elapsed GPU time in nanoseconds, waiting for the GPU to finish
    /// if need be; `None` only if the query has not been begun and ended.
    pub fn wait_ns(&self) -> Option<u64> {
        (self.phase == Phase::Ended).then(|| self.query_u64(glow::QUERY_RESULT))
    }

    /// `glGetQueryObjectui64v(pname)` on an ended query; `GL_QUERY_RESULT`
    /// blocks until the result is ready.
    fn query_u64(&self, pname: u32) -> u64 {
        let gl = &self.gl;
        let version = gl.version();
        // glow's `get_query_parameter_u32/u64` call the core functions only
        // when the GL 4.5 DSA entry points are loaded, and otherwise the ES
        // extension's, which a desktop GL 3.3 driver lacks (glow panics).
        let dsa = (version.major, version.minor) >= (4, 5)
            || gl
                .supported_extensions()
                .contains("GL_ARB_direct_state_access");
        if dsa {
            // SAFETY: the context is current; the query has ended.
            return unsafe { gl.get_query_parameter_u64(self.raw, pname) };
        }
        let mut value: u64 = 0;
        // SAFETY: the context is current and the query has ended. Below GL
        // 4.5 without DSA, `_with_offset` calls core `glGetQueryObjectui64v`
        // with the "offset" as its pointer argument. That is a client pointer
        // (here to `value`, alive for the call) unless a query buffer is
        // bound; query buffers (GL 4.4 / ARB_query_buffer_object) are
        // unbound first where they exist.
        unsafe {
            if (version.major, version.minor) >= (4, 4)
                || gl
                    .supported_extensions()
                    .contains("GL_ARB_query_buffer_object")
            {
                gl.bind_buffer(glow::QUERY_BUFFER, None);
            }
            gl.get_query_parameter_u64_with_offset(self.raw, pname, &raw mut value as usize);
        }
        value
    }

    /// The GL name, for calls these wrappers do not cover.
    pub fn raw(&self) -> glow::Query {
        self.raw
    }
}

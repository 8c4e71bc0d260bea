//! The one place GL state changes go through while drawing, so that
//! redundant binds, program switches and toggles are skipped.
//!
//! # What the cache knows
//!
//! It remembers what it set last; after [`StateCache::new`] and
//! [`StateCache::invalidate`] it knows nothing, so the first call of each
//! kind always reaches GL. Code that changes GL state behind its back (egui,
//! a foreign renderer) must be followed by `invalidate()`.
//!
//! The object constructors ([`Texture::new_2d`], [`VertexArray::new`],
//! [`Framebuffer::color_depth`], ...) bind what they build but put the
//! previous bindings back before returning, so making objects mid-frame does
//! not make the cache wrong.
//!
//! # Why objects are compared by id, not only by GL name
//!
//! GL reuses the names of deleted objects, and deleting a bound texture,
//! vertex array or framebuffer silently unbinds it. A cache keyed on names
//! alone would then skip binding a new object that got the old one's name.
//! Textures, vertex arrays and framebuffers therefore carry a process-unique
//! id besides their name, and the cache compares that id. Programs are
//! compared by name (`glow::Program`): a program that is current is only
//! flagged for deletion when dropped, so its name cannot be handed out again
//! while the cache still records it as current.

use std::fmt;
use std::rc::Rc;
use std::sync::atomic::{AtomicU64, Ordering};

use glow::HasContext;

use super::framebuffer::Framebuffer;
use super::program::Program;
use super::texture::Texture;
use super::vertex_array::VertexArray;

static NEXT_OBJECT_ID: AtomicU64 = AtomicU64::new(1);

/// A process-unique id for a bindable object, never reused.
pub(crate) fn next_object_id() -> u64 {
    NEXT_OBJECT_ID.fetch_add(1, Ordering::Relaxed)
}

/// The object a binding query (`glGetIntegerv(GL_*_BINDING)`) names; 0 is
/// none.
pub(crate) fn name(value: i32) -> Option<std::num::NonZeroU32> {
    std::num::NonZeroU32::new(value as u32)
}

/// Which faces [`StateCache::set_cull`] discards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Face {
    Front,
    Back,
}

/// Counts of the GL calls the cache made or skipped, for tests and the
/// stats overlay.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StateStats {
    /// `glUseProgram` calls made.
    pub program_switches: u64,
    /// `glBindTexture` calls made.
    pub texture_binds: u64,
    /// `glActiveTexture` calls made.
    pub unit_switches: u64,
    /// `glBindVertexArray` calls made.
    pub vao_binds: u64,
    /// `glBindFramebuffer` calls made.
    pub fbo_binds: u64,
    /// Requests of any kind that matched the known state and made no call.
    pub skipped: u64,
}

/// See the [module docs](self). `None` in a field means "not known".
pub struct StateCache {
    gl: Rc<glow::Context>,
    program: Option<Option<glow::Program>>,
    vao: Option<Option<u64>>,
    framebuffer: Option<Option<u64>>,
    active_unit: Option<u32>,
    /// Object id bound to `GL_TEXTURE_2D`, per unit.
    textures: Vec<Option<u64>>,
    /// `GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS`: units past it are not cached.
    max_units: u32,
    viewport: Option<[i32; 4]>,
    scissor: Option<Option<[i32; 4]>>,
    depth_test: Option<bool>,
    depth_write: Option<bool>,
    cull: Option<Option<Face>>,
    cull_face: Option<Face>,
    blend: Option<bool>,
    blend_func_set: bool,
    framebuffer_srgb: Option<bool>,
    clear_color: Option<[f32; 4]>,
    stats: StateStats,
}

impl fmt::Debug for StateCache {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("StateCache")
            .field("program", &self.program)
            .field("vao", &self.vao)
            .field("framebuffer", &self.framebuffer)
            .field("active_unit", &self.active_unit)
            .field("textures", &self.textures)
            .field("viewport", &self.viewport)
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

impl StateCache {
    /// A cache for `gl` that knows nothing yet.
    pub fn new(gl: &Rc<glow::Context>) -> StateCache {
        // SAFETY: the context is current; a plain limit query.
        let max_units = unsafe { gl.get_parameter_i32(glow::MAX_COMBINED_TEXTURE_IMAGE_UNITS) };
        StateCache {
            max_units: max_units.max(0) as u32,
            gl: Rc::clone(gl),
            program: None,
            vao: None,
            framebuffer: None,
            active_unit: None,
            textures: Vec::new(),
            viewport: None,
            scissor: None,
            depth_test: None,
            depth_write: None,
            cull: None,
            cull_face: None,
            blend: None,
            blend_func_set: false,
            framebuffer_srgb: None,
            clear_color: None,
            stats: StateStats::default(),
        }
    }

    /// Forget everything, after code outside the cache touched GL state.
    /// The counters are kept.
    pub fn invalidate(&mut self) {
        self.program = None;
        self.vao = None;
        self.framebuffer = None;
        self.active_unit = None;
        self.textures.clear();
        self.viewport = None;
        self.scissor = None;
        self.depth_test = None;
        self.depth_write = None;
        self.cull = None;
        self.cull_face = None;
        self.blend = None;
        self.blend_func_set = false;
        self.framebuffer_srgb = None;
        self.clear_color = None;
    }

    pub fn stats(&self) -> StateStats {
        self.stats
    }

    pub fn reset_stats(&mut self) {
        self.stats = StateStats::default();
    }

    /// The context this cache drives.
    pub fn gl(&self) -> &Rc<glow::Context> {
        &self.gl
    }

    /// Set `slot` to `value`, returning whether GL must be called.
    fn change<T: PartialEq>(slot: &mut Option<T>, value: T, skipped: &mut u64) -> bool {
        if slot.as_ref() == Some(&value) {
            *skipped += 1;
            false
        } else {
            *slot = Some(value);
            true
        }
    }

    /// `glUseProgram`; `None` unbinds.
    pub fn use_program(&mut self, program: Option<&Program>) {
        let raw = program.map(Program::raw);
        if Self::change(&mut self.program, raw, &mut self.stats.skipped) {
            self.stats.program_switches += 1;
            // SAFETY: the context is current; `raw` is a live program.
            unsafe { self.gl.use_program(raw) }
        }
    }

    /// `glBindVertexArray`; `None` unbinds.
    pub fn bind_vertex_array(&mut self, vao: Option<&VertexArray>) {
        let id = vao.map(VertexArray::object_id);
        if Self::change(&mut self.vao, id, &mut self.stats.skipped) {
            self.stats.vao_binds += 1;
            // SAFETY: the context is current; the array is live.
            unsafe { self.gl.bind_vertex_array(vao.map(VertexArray::raw)) }
        }
    }

    /// Bind `texture` to `GL_TEXTURE_2D` of texture unit `unit` (0-based;
    /// what a sampler uniform is set to), switching the active unit only
    /// when it differs. A unit past the driver's limit is passed to GL
    /// uncached (GL reports `GL_INVALID_ENUM`).
    pub fn bind_texture(&mut self, unit: u32, texture: &Texture) {
        if unit >= self.max_units {
            self.active_unit = None;
            self.stats.unit_switches += 1;
            self.stats.texture_binds += 1;
            // SAFETY: the context is current; GL rejects the bad unit.
            unsafe {
                self.gl.active_texture(glow::TEXTURE0.wrapping_add(unit));
                self.gl.bind_texture(glow::TEXTURE_2D, Some(texture.raw()));
            }
            return;
        }
        let index = unit as usize;
        if self.textures.len() <= index {
            self.textures.resize(index + 1, None);
        }
        let id = texture.object_id();
        if self.textures[index] == Some(id) {
            self.stats.skipped += 1;
            return;
        }
        self.active_texture(unit);
        self.textures[index] = Some(id);
        self.stats.texture_binds += 1;
        // SAFETY: the context is current; the texture is live.
        unsafe { self.gl.bind_texture(glow::TEXTURE_2D, Some(texture.raw())) }
    }

    fn active_texture(&mut self, unit: u32) {
        if Self::change(&mut self.active_unit, unit, &mut self.stats.skipped) {
            self.stats.unit_switches += 1;
            // SAFETY: the context is current.
            unsafe { self.gl.active_texture(glow::TEXTURE0.wrapping_add(unit)) }
        }
    }

    /// `glBindFramebuffer(GL_FRAMEBUFFER)` (draw and read); `None` is the
    /// default framebuffer. The viewport is not changed: set it with
    /// [`viewport`](Self::viewport) to the framebuffer's size.
    pub fn bind_framebuffer(&mut self, framebuffer: Option<&Framebuffer>) {
        let id = framebuffer.map(Framebuffer::object_id);
        if Self::change(&mut self.framebuffer, id, &mut self.stats.skipped) {
            self.stats.fbo_binds += 1;
            // SAFETY: the context is current; the framebuffer is live.
            unsafe {
                self.gl
                    .bind_framebuffer(glow::FRAMEBUFFER, framebuffer.map(Framebuffer::raw))
            }
        }
    }

    pub fn viewport(&mut self, x: i32, y: i32, width: i32, height: i32) {
        if Self::change(
            &mut self.viewport,
            [x, y, width, height],
            &mut self.stats.skipped,
        ) {
            // SAFETY: the context is current.
            unsafe { self.gl.viewport(x, y, width, height) }
        }
    }

    /// Enable the scissor test with this `[x, y, width, height]` box, or
    /// disable it (`None`). It also clips [`clear`](Self::clear); egui
    /// leaves it enabled.
    pub fn set_scissor(&mut self, rect: Option<[i32; 4]>) {
        if !Self::change(&mut self.scissor, rect, &mut self.stats.skipped) {
            return;
        }
        // SAFETY: the context is current.
        unsafe {
            match rect {
                Some([x, y, w, h]) => {
                    self.gl.enable(glow::SCISSOR_TEST);
                    self.gl.scissor(x, y, w, h);
                }
                None => self.gl.disable(glow::SCISSOR_TEST),
            }
        }
    }

    fn toggle(&self, cap: u32, on: bool) {
        // SAFETY: the context is current; `cap` is a valid capability.
        unsafe {
            if on {
                self.gl.enable(cap)
            } else {
                self.gl.disable(cap)
            }
        }
    }

    /// `GL_DEPTH_TEST`, with GL's default `GL_LESS` comparison.
    pub fn set_depth_test(&mut self, on: bool) {
        if Self::change(&mut self.depth_test, on, &mut self.stats.skipped) {
            self.toggle(glow::DEPTH_TEST, on);
        }
    }

    /// `glDepthMask`.
    pub fn set_depth_write(&mut self, on: bool) {
        if Self::change(&mut self.depth_write, on, &mut self.stats.skipped) {
            // SAFETY: the context is current.
            unsafe { self.gl.depth_mask(on) }
        }
    }

    /// Discard `Some(face)`, or cull nothing (`None`). Front faces are GL's
    /// default counter-clockwise ones.
    pub fn set_cull(&mut self, face: Option<Face>) {
        if !Self::change(&mut self.cull, face, &mut self.stats.skipped) {
            return;
        }
        self.toggle(glow::CULL_FACE, face.is_some());
        if let Some(face) = face
            && self.cull_face != Some(face)
        {
            self.cull_face = Some(face);
            let mode = match face {
                Face::Front => glow::FRONT,
                Face::Back => glow::BACK,
            };
            // SAFETY: the context is current.
            unsafe { self.gl.cull_face(mode) }
        }
    }

    /// Blending for straight (not premultiplied) alpha: colour
    /// `src * a + dst * (1 - a)`, alpha `src + dst * (1 - a)`. The function is
    /// set whenever the cache does not know it (egui sets its own).
    pub fn set_blend(&mut self, on: bool) {
        if Self::change(&mut self.blend, on, &mut self.stats.skipped) {
            self.toggle(glow::BLEND, on);
        }
        if on && !self.blend_func_set {
            self.blend_func_set = true;
            // SAFETY: the context is current.
            unsafe {
                self.gl.blend_equation(glow::FUNC_ADD);
                self.gl.blend_func_separate(
                    glow::SRC_ALPHA,
                    glow::ONE_MINUS_SRC_ALPHA,
                    glow::ONE,
                    glow::ONE_MINUS_SRC_ALPHA,
                );
            }
        }
    }

    /// `GL_FRAMEBUFFER_SRGB`: when on, writes to an sRGB colour target are
    /// encoded from linear (and blending happens in linear space). Off, an
    /// sRGB target stores the shader's values unchanged.
    pub fn set_framebuffer_srgb(&mut self, on: bool) {
        if Self::change(&mut self.framebuffer_srgb, on, &mut self.stats.skipped) {
            self.toggle(glow::FRAMEBUFFER_SRGB, on);
        }
    }

    pub fn clear_color(&mut self, r: f32, g: f32, b: f32, a: f32) {
        if Self::change(&mut self.clear_color, [r, g, b, a], &mut self.stats.skipped) {
            // SAFETY: the context is current.
            unsafe { self.gl.clear_color(r, g, b, a) }
        }
    }

    /// Clear the bound framebuffer's colour and/or depth (to GL's clear depth,
    /// 1.0 unless changed). GL skips
    /// the depth clear while depth writes are off, so they are switched on
    /// for it and back off afterwards. The scissor box, if any, applies.
    pub fn clear(&mut self, color: bool, depth: bool) {
        let mut mask = 0;
        if color {
            mask |= glow::COLOR_BUFFER_BIT;
        }
        if depth {
            mask |= glow::DEPTH_BUFFER_BIT;
        }
        if mask == 0 {
            return;
        }
        let restore_depth_write = depth && self.depth_write == Some(false);
        if depth {
            self.set_depth_write(true);
        }
        // SAFETY: the context is current.
        unsafe { self.gl.clear(mask) }
        if restore_depth_write {
            self.set_depth_write(false);
        }
    }
}

//! Semantic uniforms: the values the engine feeds to any program that
//! declares them, under the origin's names, so its shaders run unchanged.
//!
//! Locations are looked up once, when a program links ([`UniformTable`]);
//! a frame only walks the cached list. The table is documented in
//! docs/UNIFORMS.md.

use std::cell::RefCell;

use glow::HasContext;

use crate::export::sidecar::{self, Sidecar};
use crate::gl::{ActiveUniform, Program};

/// A value the engine owns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Semantic {
    /// `mat4`: object → world.
    WorldTransform,
    /// `mat4`: world → clip, for the camera.
    ViewProjTransform,
    /// `mat4`: clip → world, for the camera (the sky pass rebuilds view rays with it).
    InvViewProjTransform,
    /// `mat3`: inverse transpose of the world transform's 3×3 part.
    NormalMatrix,
    /// `vec3`: the camera's position in world space.
    EyePos,
    /// `vec3`: from a surface toward the light (normalised).
    LightDir,
    /// `vec3`: the light's colour times its intensity is *not* folded in: colour only.
    LightColor,
    /// `float`: the light's intensity.
    LightIntensity,
    /// `mat4`: world → the light camera's clip space (shadow lookups).
    LightCameraTransform,
    /// `sampler2DShadow`: the shadow map (a lit 1×1 map when there is no shadow pass).
    ShadowMap,
    /// `sampler2D`: the equirectangular environment (black 1×1 when there is none).
    EnvMap,
    /// `float`: seconds since the renderer started.
    Time,
    /// `vec2`: the render target's size in pixels.
    Resolution,
    /// `int`: frames drawn so far.
    Frame,
    /// `vec4`: the pointer in the view, like Shadertoy's `iMouse`: xy its
    /// position in pixels from the view's bottom-left, z 1 while the left
    /// button is down, w 1 while the right one is.
    Mouse,
}

impl Semantic {
    pub const ALL: [Semantic; 15] = [
        Semantic::WorldTransform,
        Semantic::ViewProjTransform,
        Semantic::InvViewProjTransform,
        Semantic::NormalMatrix,
        Semantic::EyePos,
        Semantic::LightDir,
        Semantic::LightColor,
        Semantic::LightIntensity,
        Semantic::LightCameraTransform,
        Semantic::ShadowMap,
        Semantic::EnvMap,
        Semantic::Time,
        Semantic::Resolution,
        Semantic::Frame,
        Semantic::Mouse,
    ];

    /// The uniform's name in GLSL.
    pub fn name(self) -> &'static str {
        match self {
            Semantic::WorldTransform => "worldTransform",
            Semantic::ViewProjTransform => "viewProjTransform",
            Semantic::InvViewProjTransform => "invViewProjTransform",
            Semantic::NormalMatrix => "normalMatrix",
            Semantic::EyePos => "eyePos",
            Semantic::LightDir => "lightDir",
            Semantic::LightColor => "lightColor",
            Semantic::LightIntensity => "lightIntensity",
            Semantic::LightCameraTransform => "lightCameraTransform",
            Semantic::ShadowMap => "shadowMap",
            Semantic::EnvMap => "envMap",
            Semantic::Time => "time",
            Semantic::Resolution => "resolution",
            Semantic::Frame => "frame",
            Semantic::Mouse => "mouse",
        }
    }

    /// The GLSL type a program must declare it with to be fed.
    pub fn glsl_type(self) -> &'static str {
        match self {
            Semantic::WorldTransform
            | Semantic::ViewProjTransform
            | Semantic::InvViewProjTransform
            | Semantic::LightCameraTransform => "mat4",
            Semantic::NormalMatrix => "mat3",
            Semantic::EyePos | Semantic::LightDir | Semantic::LightColor => "vec3",
            Semantic::LightIntensity | Semantic::Time => "float",
            Semantic::ShadowMap => "sampler2DShadow",
            Semantic::EnvMap => "sampler2D",
            Semantic::Resolution => "vec2",
            Semantic::Frame => "int",
            Semantic::Mouse => "vec4",
        }
    }

    pub fn from_name(name: &str) -> Option<Semantic> {
        Semantic::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Whether the value changes per object (the rest are set once per pass).
    pub fn per_object(self) -> bool {
        matches!(self, Semantic::WorldTransform | Semantic::NormalMatrix)
    }
}

/// A uniform the program declares that the engine does not own: a material
/// parameter, a preset default, a user's slider.
#[derive(Debug, Clone)]
pub struct UserUniform {
    pub name: String,
    pub type_name: &'static str,
    pub size: i32,
    pub location: Slot,
    /// The texture unit, for samplers.
    pub unit: Option<u32>,
}

/// Every active uniform of a linked program, split into semantic and user
/// uniforms, with locations and texture units assigned once at link time.
#[derive(Debug, Clone, Default)]
pub struct UniformTable {
    pub semantic: Vec<(Semantic, Slot, Option<u32>)>,
    pub user: Vec<UserUniform>,
    /// A semantic name declared with another type: it is left to the user,
    /// and the UI says why.
    pub mismatched: Vec<(String, &'static str)>,
}

/// The uniform blocks an exported program's values go to (its loose
/// uniforms gathered into one block per stage, docs/EXPORT.md), indexed by
/// [`BlockSlot::block`]. Kept beside the [`UniformTable`], not in it: the
/// table crosses from the link thread, the buffers belong to the GL thread.
pub type BlockFeeds = Vec<std::rc::Rc<BlockFeed>>;

/// Uploads and binds the blocks of an exported program (nothing for others).
///
/// # Safety
/// A GL context must be current.
pub unsafe fn bind_blocks(blocks: &[std::rc::Rc<BlockFeed>], gl: &glow::Context) {
    for b in blocks {
        // SAFETY: the caller guarantees a current context.
        unsafe { b.bind(gl) };
    }
}

/// Where a uniform's value goes.
#[derive(Debug, Clone)]
pub enum Slot {
    /// `glUniform*` at a location.
    Location(glow::UniformLocation),
    /// Bytes of one of [`UniformTable::blocks`], as an export's sidecar lays them out.
    Block(BlockSlot),
}

/// One member of an exported uniform block.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockSlot {
    pub block: usize,
    pub offset: u32,
    /// Bytes between array elements.
    pub array_stride: u32,
    /// Bytes between matrix columns.
    pub column_stride: u32,
    /// Carried as a `uint` (a `bool` source).
    pub bool_as_uint: bool,
}

/// A uniform buffer the renderer fills from the values it would give the
/// loose uniforms, uploaded before a draw when a value changed.
pub struct BlockFeed {
    gl: std::rc::Rc<glow::Context>,
    pub buffer: glow::Buffer,
    /// The binding point the block is bound to (`glUniformBlockBinding`).
    pub binding: u32,
    pub bytes: RefCell<Vec<u8>>,
    pub dirty: std::cell::Cell<bool>,
}

impl std::fmt::Debug for BlockFeed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BlockFeed")
            .field("buffer", &self.buffer)
            .field("binding", &self.binding)
            .finish()
    }
}

impl Drop for BlockFeed {
    fn drop(&mut self) {
        // SAFETY: the buffer was made on this context and is deleted only here.
        unsafe { self.gl.delete_buffer(self.buffer) }
    }
}

impl BlockFeed {
    /// Writes `words` (4 bytes each) from `offset`.
    pub fn write(&self, offset: u32, words: &[[u8; 4]]) {
        let mut bytes = self.bytes.borrow_mut();
        for (i, w) in words.iter().enumerate() {
            let at = offset as usize + 4 * i;
            if let Some(slot) = bytes.get_mut(at..at + 4)
                && slot != w
            {
                slot.copy_from_slice(w);
                self.dirty.set(true);
            }
        }
    }

    /// Uploads the bytes when they changed, and binds the buffer to its
    /// binding point (other programs use the same points).
    ///
    /// # Safety
    /// A GL context must be current.
    pub unsafe fn bind(&self, gl: &glow::Context) {
        // SAFETY: the caller guarantees a current context; the buffer is ours.
        unsafe {
            gl.bind_buffer(glow::UNIFORM_BUFFER, Some(self.buffer));
            if self.dirty.replace(false) {
                gl.buffer_sub_data_u8_slice(glow::UNIFORM_BUFFER, 0, &self.bytes.borrow());
            }
            gl.bind_buffer(glow::UNIFORM_BUFFER, None);
            gl.bind_buffer_base(glow::UNIFORM_BUFFER, self.binding, Some(self.buffer));
        }
    }
}

/// The GLSL type names a value can have, as `&'static str`.
const VALUE_TYPES: &[&str] = &[
    "float", "vec2", "vec3", "vec4", "int", "ivec2", "ivec3", "ivec4", "uint", "uvec2", "uvec3",
    "uvec4", "bool", "bvec2", "bvec3", "bvec4", "mat2", "mat3", "mat4", "mat2x3", "mat2x4",
    "mat3x2", "mat3x4", "mat4x2", "mat4x3",
];

impl UniformTable {
    /// Builds the table and binds each sampler to its own texture unit (set
    /// once here, since a sampler's unit never changes for a program).
    pub fn new(gl: &glow::Context, program: &Program) -> UniformTable {
        let mut table = UniformTable::default();
        let mut next_unit = 0u32;
        let uniforms: Vec<ActiveUniform> = program.active_uniforms();
        // SAFETY: plain GL calls on the current context with a live program.
        unsafe { gl.use_program(Some(program.raw())) };
        for u in uniforms {
            let Some(location) = u.location else {
                continue; // block members have no location
            };
            let unit = if u.type_name.starts_with("sampler")
                || u.type_name.starts_with("isampler")
                || u.type_name.starts_with("usampler")
            {
                let unit = next_unit;
                next_unit += 1;
                unsafe { gl.uniform_1_i32(Some(&location), unit as i32) };
                Some(unit)
            } else {
                None
            };
            match Semantic::from_name(&u.name) {
                Some(s) if s.glsl_type() == u.type_name => {
                    table.semantic.push((s, Slot::Location(location), unit))
                }
                Some(s) => {
                    table.mismatched.push((u.name.clone(), s.glsl_type()));
                    table.user.push(UserUniform {
                        name: u.name,
                        type_name: u.type_name,
                        size: u.size,
                        location: Slot::Location(location),
                        unit,
                    });
                }
                None => table.user.push(UserUniform {
                    name: u.name,
                    type_name: u.type_name,
                    size: u.size,
                    location: Slot::Location(location),
                    unit,
                }),
            }
        }
        unsafe { gl.use_program(None) };
        table
    }

    /// The table of a program linked from exported GLSL 330 stages
    /// (`sidecars`, one per stage): each combined sampler under the user's
    /// name, and each member of the loose uniforms' blocks as a slot of a
    /// buffer made here, the block bound to binding point `k` for the
    /// `k`th sidecar.
    pub fn for_export(
        gl: &std::rc::Rc<glow::Context>,
        program: &Program,
        sidecars: &[&Sidecar],
    ) -> Result<(UniformTable, BlockFeeds), String> {
        let raw = program.raw();
        let mut table = UniformTable::default();
        let mut blocks = BlockFeeds::new();
        let mut next_unit = 0u32;
        let classify = |table: &mut UniformTable,
                        name: String,
                        type_name: &'static str,
                        size: i32,
                        slot: Slot,
                        unit: Option<u32>| {
            match Semantic::from_name(&name) {
                Some(s) if s.glsl_type() == type_name => table.semantic.push((s, slot, unit)),
                found => {
                    if let Some(s) = found {
                        table.mismatched.push((name.clone(), s.glsl_type()));
                    }
                    table.user.push(UserUniform {
                        name,
                        type_name,
                        size,
                        location: slot,
                        unit,
                    });
                }
            }
        };
        // SAFETY: plain GL calls on the current context with a live program.
        unsafe { gl.use_program(Some(raw)) };
        for u in program.active_uniforms() {
            let Some(location) = u.location else { continue };
            let user = sidecars.iter().flat_map(|s| &s.textures).find(
                |t| matches!(&t.target, Some(sidecar::Target::Glsl { name }) if *name == u.name),
            );
            let Some(user) = user else { continue };
            let unit = next_unit;
            next_unit += 1;
            // SAFETY: as above.
            unsafe { gl.uniform_1_i32(Some(&location), unit as i32) };
            let name = user.name.clone();
            classify(
                &mut table,
                name,
                u.type_name,
                u.size,
                Slot::Location(location),
                Some(unit),
            );
        }
        unsafe { gl.use_program(None) };
        for (binding, sidecar) in sidecars.iter().enumerate() {
            let Some(block) = &sidecar.uniforms else {
                continue;
            };
            let Some(sidecar::Target::Glsl { name }) = &block.target else {
                return Err(format!(
                    "the {} stage's block has no GLSL name",
                    sidecar.stage
                ));
            };
            // SAFETY: plain GL calls on the current context.
            let buffer = unsafe {
                let Some(index) = gl.get_uniform_block_index(raw, name) else {
                    continue; // not active: nothing reads it
                };
                gl.uniform_block_binding(raw, index, binding as u32);
                let buffer = gl.create_buffer()?;
                gl.bind_buffer(glow::UNIFORM_BUFFER, Some(buffer));
                gl.buffer_data_size(glow::UNIFORM_BUFFER, block.size as i32, glow::DYNAMIC_DRAW);
                gl.bind_buffer(glow::UNIFORM_BUFFER, None);
                buffer
            };
            let index = blocks.len();
            blocks.push(std::rc::Rc::new(BlockFeed {
                gl: gl.clone(),
                buffer,
                binding: binding as u32,
                bytes: RefCell::new(vec![0; block.size as usize]),
                dirty: std::cell::Cell::new(true),
            }));
            for (name, m, offset) in block_leaves(&block.members) {
                let declared = m.declared_type.as_deref().unwrap_or(&m.glsl_type);
                let (element, size) = match declared.split_once('[') {
                    Some((e, n)) => (e, n.trim_end_matches(']').parse().unwrap_or(1)),
                    None => (declared, 1),
                };
                let Some(type_name) = VALUE_TYPES.iter().copied().find(|t| *t == element) else {
                    continue; // no value of the engine's fits it
                };
                let array_stride = m.array_stride.unwrap_or(0);
                let slot = BlockSlot {
                    block: index,
                    offset,
                    array_stride,
                    // A padded `matCx2` is its columns as array elements.
                    column_stride: m
                        .matrix_stride
                        .unwrap_or(array_stride)
                        .max(if type_name.starts_with("mat") { 16 } else { 0 }),
                    bool_as_uint: element.starts_with('b'),
                };
                classify(&mut table, name, type_name, size, Slot::Block(slot), None);
            }
        }
        Ok((table, blocks))
    }

    pub fn has(&self, s: Semantic) -> bool {
        self.semantic.iter().any(|(x, _, _)| *x == s)
    }

    pub fn user(&self, name: &str) -> Option<&UserUniform> {
        self.user.iter().find(|u| u.name == name)
    }
}

/// The members of an exported block that hold values, as GL names them
/// (`light.color`, `lights[1].color`), each with its offset in the block:
/// structs and arrays of structs are walked down to their fields.
fn block_leaves(members: &[sidecar::Member]) -> Vec<(String, &sidecar::Member, u32)> {
    fn walk<'m>(
        name: String,
        m: &'m sidecar::Member,
        offset: u32,
        out: &mut Vec<(String, &'m sidecar::Member, u32)>,
    ) {
        if m.fields.is_empty() {
            out.push((name, m, offset));
            return;
        }
        // An array of structs: std140 makes its size its elements' strides.
        let elements: Vec<(String, u32)> = match m.array_stride.filter(|&s| s > 0) {
            Some(stride) => (0..m.size / stride)
                .map(|i| (format!("{name}[{i}]"), offset + i * stride))
                .collect(),
            None => vec![(name, offset)],
        };
        for (element, at) in elements {
            for f in &m.fields {
                walk(format!("{element}.{}", f.name), f, at + f.offset, out);
            }
        }
    }
    let mut out = Vec::new();
    for m in members {
        walk(m.name.clone(), m, m.offset, &mut out);
    }
    out
}

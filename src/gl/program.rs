//! Owned GL shader and program objects, and the compile / link / introspect
//! steps the checker and the live view share.
//!
//! Each object holds the `Rc<glow::Context>` it was made with so it can delete
//! itself; all of them must be used on the thread whose context is current.

use std::fmt;
use std::rc::Rc;

use glow::HasContext;

use super::info_log::{DriverMessage, parse_info_log};
use crate::diag::Severity;
use crate::stage::Stage;

/// A GL shader object, deleted on drop.
pub struct Shader {
    gl: Rc<glow::Context>,
    raw: glow::Shader,
    stage: Stage,
}

impl Shader {
    pub fn raw(&self) -> glow::Shader {
        self.raw
    }

    pub fn stage(&self) -> Stage {
        self.stage
    }
}

impl fmt::Debug for Shader {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Shader")
            .field("raw", &self.raw)
            .field("stage", &self.stage)
            .finish()
    }
}

impl Drop for Shader {
    fn drop(&mut self) {
        // SAFETY: `raw` was created on this context and is deleted only here.
        unsafe { self.gl.delete_shader(self.raw) }
    }
}

/// A GL program object, deleted on drop.
pub struct Program {
    gl: Rc<glow::Context>,
    raw: glow::Program,
}

impl fmt::Debug for Program {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Program").field("raw", &self.raw).finish()
    }
}

impl Drop for Program {
    fn drop(&mut self) {
        // SAFETY: `raw` was created on this context and is deleted only here.
        unsafe { self.gl.delete_program(self.raw) }
    }
}

/// A program name on its way from one context to another that shares its
/// objects: deleted by nobody until [`Program::adopt`] owns it again (a
/// program dropped on the way is leaked, never deleted in the wrong place).
#[derive(Debug)]
pub struct SharedProgram {
    raw: glow::Program,
}

impl SharedProgram {
    pub fn raw(&self) -> glow::Program {
        self.raw
    }
}

/// A shader that compiled, with whatever the driver said about it (warnings).
#[derive(Debug)]
pub struct CompiledShader {
    pub shader: Shader,
    pub log: Vec<DriverMessage>,
}

/// A program that linked, with whatever the driver said about it.
#[derive(Debug)]
pub struct LinkedProgram {
    pub program: Program,
    pub log: Vec<DriverMessage>,
}

/// One active uniform of a linked program.
#[derive(Debug, Clone, PartialEq)]
pub struct ActiveUniform {
    /// As GL names it, without the `[0]` GL appends to arrays.
    pub name: String,
    /// The GL type enum, e.g. `GL_FLOAT_VEC3`.
    pub gl_type: u32,
    /// The GLSL spelling of `gl_type` (`vec3`, `sampler2D`); `unknown` for
    /// types shadelab does not know.
    pub type_name: &'static str,
    /// Array length; 1 for a non-array.
    pub size: i32,
    /// `None` for uniforms with no location (members of uniform blocks).
    pub location: Option<glow::UniformLocation>,
}

fn shader_kind(stage: Stage) -> u32 {
    match stage {
        Stage::Vertex => glow::VERTEX_SHADER,
        Stage::Fragment => glow::FRAGMENT_SHADER,
        Stage::Geometry => glow::GEOMETRY_SHADER,
    }
}

/// Compile one stage. `Ok` holds the shader and any warnings; `Err` holds at
/// least one `Error` message.
pub fn compile_shader(
    gl: &Rc<glow::Context>,
    stage: Stage,
    source: &str,
) -> Result<CompiledShader, Vec<DriverMessage>> {
    // SAFETY: the caller's context is current on this thread; the shader is
    // owned by `Shader` from here on, so every exit path deletes it.
    let shader = unsafe {
        let raw = gl
            .create_shader(shader_kind(stage))
            .map_err(|e| vec![failure(format!("glCreateShader({stage}) failed: {e}"))])?;
        let shader = Shader {
            gl: Rc::clone(gl),
            raw,
            stage,
        };
        gl.shader_source(raw, source);
        gl.compile_shader(raw);
        shader
    };
    // SAFETY: as above; `shader.raw` is a live shader object.
    let (ok, raw_log) = unsafe {
        (
            gl.get_shader_compile_status(shader.raw),
            gl.get_shader_info_log(shader.raw),
        )
    };
    let log = parse_info_log(&raw_log);
    if ok {
        Ok(CompiledShader { shader, log })
    } else {
        Err(ensure_error(log, &raw_log, "compile"))
    }
}

/// Link `shaders` into a program, detaching them afterwards so that dropping
/// a `Shader` really frees it. `Err` holds at least one `Error` message.
pub fn link_program(
    gl: &Rc<glow::Context>,
    shaders: &[&Shader],
) -> Result<LinkedProgram, Vec<DriverMessage>> {
    // SAFETY: the caller's context is current; the program is owned by
    // `Program` from here on, and every shader is a live object of this context.
    let (program, ok, raw_log) = unsafe {
        let raw = gl
            .create_program()
            .map_err(|e| vec![failure(format!("glCreateProgram failed: {e}"))])?;
        let program = Program {
            gl: Rc::clone(gl),
            raw,
        };
        for shader in shaders {
            gl.attach_shader(raw, shader.raw);
        }
        gl.link_program(raw);
        for shader in shaders {
            gl.detach_shader(raw, shader.raw);
        }
        let ok = gl.get_program_link_status(raw);
        let raw_log = gl.get_program_info_log(raw);
        (program, ok, raw_log)
    };
    let log = parse_info_log(&raw_log);
    if ok {
        Ok(LinkedProgram { program, log })
    } else {
        Err(ensure_error(log, &raw_log, "link"))
    }
}

fn failure(message: String) -> DriverMessage {
    DriverMessage {
        severity: Severity::Error,
        source_string: 0,
        line: None,
        column: None,
        message,
    }
}

/// A failed step must report an error even when the driver's log is empty or
/// holds only notes; otherwise callers would see a failure with no cause.
fn ensure_error(mut log: Vec<DriverMessage>, raw_log: &str, step: &str) -> Vec<DriverMessage> {
    if log.is_empty() {
        let raw = raw_log.trim();
        log.push(failure(if raw.is_empty() {
            format!("{step} failed with an empty info log")
        } else {
            raw.to_string()
        }));
    } else if !log.iter().any(|m| m.severity == Severity::Error) {
        log.push(failure(format!("{step} failed")));
    }
    log
}

impl Program {
    pub fn raw(&self) -> glow::Program {
        self.raw
    }

    /// Lets go of the program without deleting it, for a context that
    /// shares this one's objects (the reload worker's context hands its
    /// programs to the frame thread's this way).
    pub fn into_shared(self) -> SharedProgram {
        let raw = self.raw;
        std::mem::forget(self);
        SharedProgram { raw }
    }

    /// Takes ownership, in `gl`'s context, of a program made in a context
    /// that shares objects with it. The caller has waited for the other
    /// context's work on it to complete ([`crate::gl::Fence`]).
    pub fn adopt(gl: &Rc<glow::Context>, shared: SharedProgram) -> Program {
        Program {
            gl: Rc::clone(gl),
            raw: shared.raw,
        }
    }

    /// Every active uniform, with its location looked up once, here: callers
    /// cache this at link time instead of asking GL by name every frame.
    pub fn active_uniforms(&self) -> Vec<ActiveUniform> {
        let gl = &self.gl;
        // SAFETY: the context is current and `raw` is a linked program.
        unsafe {
            let count = gl.get_active_uniforms(self.raw);
            (0..count)
                .filter_map(|index| gl.get_active_uniform(self.raw, index))
                .map(|u| {
                    let location = gl.get_uniform_location(self.raw, &u.name);
                    let name = u.name.strip_suffix("[0]").unwrap_or(&u.name).to_string();
                    ActiveUniform {
                        name,
                        gl_type: u.utype,
                        type_name: glsl_type_name(u.utype),
                        size: u.size,
                        location,
                    }
                })
                .collect()
        }
    }
}

/// The GLSL name of a uniform type enum as returned by `glGetActiveUniform`.
pub fn glsl_type_name(gl_type: u32) -> &'static str {
    match gl_type {
        glow::FLOAT => "float",
        glow::FLOAT_VEC2 => "vec2",
        glow::FLOAT_VEC3 => "vec3",
        glow::FLOAT_VEC4 => "vec4",
        glow::DOUBLE => "double",
        glow::DOUBLE_VEC2 => "dvec2",
        glow::DOUBLE_VEC3 => "dvec3",
        glow::DOUBLE_VEC4 => "dvec4",
        glow::INT => "int",
        glow::INT_VEC2 => "ivec2",
        glow::INT_VEC3 => "ivec3",
        glow::INT_VEC4 => "ivec4",
        glow::UNSIGNED_INT => "uint",
        glow::UNSIGNED_INT_VEC2 => "uvec2",
        glow::UNSIGNED_INT_VEC3 => "uvec3",
        glow::UNSIGNED_INT_VEC4 => "uvec4",
        glow::BOOL => "bool",
        glow::BOOL_VEC2 => "bvec2",
        glow::BOOL_VEC3 => "bvec3",
        glow::BOOL_VEC4 => "bvec4",
        glow::FLOAT_MAT2 => "mat2",
        glow::FLOAT_MAT3 => "mat3",
        glow::FLOAT_MAT4 => "mat4",
        glow::FLOAT_MAT2x3 => "mat2x3",
        glow::FLOAT_MAT2x4 => "mat2x4",
        glow::FLOAT_MAT3x2 => "mat3x2",
        glow::FLOAT_MAT3x4 => "mat3x4",
        glow::FLOAT_MAT4x2 => "mat4x2",
        glow::FLOAT_MAT4x3 => "mat4x3",
        glow::DOUBLE_MAT2 => "dmat2",
        glow::DOUBLE_MAT3 => "dmat3",
        glow::DOUBLE_MAT4 => "dmat4",
        glow::DOUBLE_MAT2x3 => "dmat2x3",
        glow::DOUBLE_MAT2x4 => "dmat2x4",
        glow::DOUBLE_MAT3x2 => "dmat3x2",
        glow::DOUBLE_MAT3x4 => "dmat3x4",
        glow::DOUBLE_MAT4x2 => "dmat4x2",
        glow::DOUBLE_MAT4x3 => "dmat4x3",
        glow::SAMPLER_1D => "sampler1D",
        glow::SAMPLER_2D => "sampler2D",
        glow::SAMPLER_3D => "sampler3D",
        glow::SAMPLER_CUBE => "samplerCube",
        glow::SAMPLER_1D_SHADOW => "sampler1DShadow",
        glow::SAMPLER_2D_SHADOW => "sampler2DShadow",
        glow::SAMPLER_1D_ARRAY => "sampler1DArray",
        glow::SAMPLER_2D_ARRAY => "sampler2DArray",
        glow::SAMPLER_1D_ARRAY_SHADOW => "sampler1DArrayShadow",
        glow::SAMPLER_2D_ARRAY_SHADOW => "sampler2DArrayShadow",
        glow::SAMPLER_CUBE_SHADOW => "samplerCubeShadow",
        glow::SAMPLER_CUBE_MAP_ARRAY => "samplerCubeArray",
        glow::SAMPLER_CUBE_MAP_ARRAY_SHADOW => "samplerCubeArrayShadow",
        glow::SAMPLER_BUFFER => "samplerBuffer",
        glow::SAMPLER_2D_RECT => "sampler2DRect",
        glow::SAMPLER_2D_RECT_SHADOW => "sampler2DRectShadow",
        glow::SAMPLER_2D_MULTISAMPLE => "sampler2DMS",
        glow::SAMPLER_2D_MULTISAMPLE_ARRAY => "sampler2DMSArray",
        glow::INT_SAMPLER_1D => "isampler1D",
        glow::INT_SAMPLER_2D => "isampler2D",
        glow::INT_SAMPLER_3D => "isampler3D",
        glow::INT_SAMPLER_CUBE => "isamplerCube",
        glow::INT_SAMPLER_1D_ARRAY => "isampler1DArray",
        glow::INT_SAMPLER_2D_ARRAY => "isampler2DArray",
        glow::INT_SAMPLER_CUBE_MAP_ARRAY => "isamplerCubeArray",
        glow::INT_SAMPLER_BUFFER => "isamplerBuffer",
        glow::INT_SAMPLER_2D_RECT => "isampler2DRect",
        glow::INT_SAMPLER_2D_MULTISAMPLE => "isampler2DMS",
        glow::INT_SAMPLER_2D_MULTISAMPLE_ARRAY => "isampler2DMSArray",
        glow::UNSIGNED_INT_SAMPLER_1D => "usampler1D",
        glow::UNSIGNED_INT_SAMPLER_2D => "usampler2D",
        glow::UNSIGNED_INT_SAMPLER_3D => "usampler3D",
        glow::UNSIGNED_INT_SAMPLER_CUBE => "usamplerCube",
        glow::UNSIGNED_INT_SAMPLER_1D_ARRAY => "usampler1DArray",
        glow::UNSIGNED_INT_SAMPLER_2D_ARRAY => "usampler2DArray",
        glow::UNSIGNED_INT_SAMPLER_CUBE_MAP_ARRAY => "usamplerCubeArray",
        glow::UNSIGNED_INT_SAMPLER_BUFFER => "usamplerBuffer",
        glow::UNSIGNED_INT_SAMPLER_2D_RECT => "usampler2DRect",
        glow::UNSIGNED_INT_SAMPLER_2D_MULTISAMPLE => "usampler2DMS",
        glow::UNSIGNED_INT_SAMPLER_2D_MULTISAMPLE_ARRAY => "usampler2DMSArray",
        _ => "unknown",
    }
}

/// A minimal vertex stage for link-checking a geometry shader on its own: GL
/// will not link a program that has a geometry stage but no vertex stage.
pub fn pass_through_vertex_for_geometry() -> &'static str {
    "#version 330 core\n\
     layout(location = 0) in vec4 position;\n\
     void main() {\n    gl_Position = position;\n}\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_names() {
        assert_eq!(glsl_type_name(glow::FLOAT_VEC3), "vec3");
        assert_eq!(glsl_type_name(glow::SAMPLER_2D_SHADOW), "sampler2DShadow");
        assert_eq!(glsl_type_name(glow::UNSIGNED_INT_VEC2), "uvec2");
        assert_eq!(glsl_type_name(glow::INT_SAMPLER_2D), "isampler2D");
        assert_eq!(glsl_type_name(glow::FLOAT_MAT4), "mat4");
        assert_eq!(glsl_type_name(0xdead), "unknown");
    }

    #[test]
    fn geometry_helper_is_a_330_core_vertex_shader() {
        let src = pass_through_vertex_for_geometry();
        assert!(src.starts_with("#version 330 core\n"));
        assert!(src.contains("gl_Position"));
    }

    #[test]
    fn failures_always_carry_an_error() {
        let empty = ensure_error(Vec::new(), "  \n", "compile");
        assert_eq!(empty.len(), 1);
        assert_eq!(empty[0].severity, Severity::Error);
        assert_eq!(empty[0].message, "compile failed with an empty info log");

        let notes = ensure_error(parse_info_log("Fragment info"), "Fragment info", "link");
        assert_eq!(notes.len(), 2);
        assert_eq!(notes[1].severity, Severity::Error);
    }
}

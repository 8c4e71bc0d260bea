//! The GL layer: owned shader/program objects over glow and the driver's info
//! log read into structured messages. It knows nothing of files or includes;
//! mapping driver lines back to the user's sources is the checker's job.

pub mod info_log;
pub mod program;

pub use info_log::{DriverMessage, parse_info_log};
pub use program::{
    ActiveUniform, CompiledShader, LinkedProgram, Program, Shader, compile_shader, glsl_type_name,
    link_program, pass_through_vertex_for_geometry,
};

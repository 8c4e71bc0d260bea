//! The GL layer: owned shader/program objects over glow and the driver's info
//! log read into structured messages. It knows nothing of files or includes;
//! mapping driver lines back to the user's sources is the checker's job.

pub mod buffer;
pub mod error;
pub mod fence;
pub mod framebuffer;
pub mod info_log;
pub mod program;
pub mod state;
pub mod texture;
pub mod timer;
pub mod vertex_array;

pub use buffer::{Buffer, BufferKind, Plain, Usage, as_bytes};
pub use error::{GlError, framebuffer_status_name, gl_error_name};
pub use fence::{Fence, FenceStatus};
pub use framebuffer::Framebuffer;
pub use info_log::{DriverMessage, parse_info_log};
pub use program::{
    ActiveUniform, CompiledShader, LinkedProgram, Program, Shader, SharedProgram, compile_shader,
    glsl_type_name, link_program, pass_through_vertex_for_geometry,
};
pub use state::{Face, StateCache, StateStats};
pub use texture::{
    Filter, SharedTexture, Texture, TextureData, TextureFormat, TextureOptions, Wrap,
};
pub use timer::TimerQuery;
pub use vertex_array::{AttributeKind, IndexType, VertexArray, VertexAttribute, VertexFormat};

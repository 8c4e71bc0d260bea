//! The GLSL pipeline, with no GL: sources and includes, the dialect bridge,
//! lint, naga validation and reflection.

pub mod annotate;
pub mod bridge;
pub mod edit;
pub mod lint;
pub mod reflect;
pub mod source;
pub mod token;
pub mod validate;

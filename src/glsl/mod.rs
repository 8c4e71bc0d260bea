//! The GLSL pipeline, with no GL: sources and includes, tokens, the
//! preprocessor and one syntax tree, the typed checker, the dialect bridge,
//! lint, naga validation and reflection.

pub mod annotate;
pub mod bridge;
pub mod builtins;
pub mod check;
pub mod constant;
pub mod edit;
pub mod geometry;
pub mod limits;
pub mod lint;
pub mod naga_message;
pub mod preprocess;
pub mod reflect;
pub mod source;
pub mod syntax;
pub mod token;
pub mod validate;

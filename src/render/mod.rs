//! Rendering: the passes, the semantic uniform binding, and the two-stage
//! scene load (CPU, then GPU).

pub mod assemble;
pub mod engine;
pub mod headless;
pub mod image_file;
pub mod probe;
pub mod program;
pub mod semantic;
pub mod value;

pub use engine::{RenderError, Renderer};

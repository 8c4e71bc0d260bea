//! Where GL contexts come from. Only a headless one for now: checking shaders
//! must work on machines with no display at all.

pub mod headless;
pub mod window;

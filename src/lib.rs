//! shadelab: a live workbench for OpenGL 3.3 shaders.
//!
//! The library holds every stage; `main.rs` is a thin CLI over it.
//! Dependencies point one way: `glsl` (no GL) and `gl` are the leaves.

pub mod app;
pub mod check;
pub mod config;
pub mod corpus;
pub mod diag;
pub mod export;
pub mod fsutil;
pub mod gl;
pub mod glsl;
pub mod lab;
pub mod platform;
pub mod prepend;
pub mod preset;
pub mod render;
pub mod report;
pub mod scene;
pub mod stage;
pub mod ui;

//! CPU-side scene data: geometry, materials, a flat node hierarchy, camera,
//! lights, environment maps and the off-thread model loader.
//!
//! Nothing here touches GL. The scene is data-oriented (arrays indexed by
//! `usize`) so a GL-thread assembler can upload it in one sweep, and a model
//! load splits in two: [`loader`] parses and decodes on a worker thread, the
//! assembler turns the result into buffers and textures on the GL thread.
//!
//! Conventions shared with the shaders (right-handed, Y up, GL clip space):
//! - front faces are counter-clockwise; normals point outward;
//! - vertex layout: see [`mesh::VERTEX_LAYOUT`] (14 floats, locations 0..=4);
//! - tangent frame: T along +u, B along +v, `cross(T, B) == N` for generated
//!   meshes (loaded meshes carry handedness in the sign of B);
//! - images are stored bottom row first (row 0 is v = 0), as `glTexImage2D`
//!   expects;
//! - the equirect mapping is in [`mod@env`], the light direction convention in
//!   [`light`], the camera angles in [`camera`].

pub mod bounds;
pub mod camera;
pub mod env;
pub mod grid;
pub mod light;
pub mod loader;
pub mod material;
pub mod mesh;
pub mod pick;
pub mod storage;

pub use bounds::Aabb;
pub use camera::OrbitCamera;
pub use env::{EnvImage, dir_to_equirect_uv, equirect_uv_to_dir, load_equirect, procedural_sky};
pub use grid::{GridCell, MIN_ROUGHNESS, add_pbr_sphere_grid, pbr_sphere_grid};
pub use light::DirectionalLight;
pub use loader::{
    DecodedImage, LoadError, LoadHandle, LoadStatus, LoadedModel, PixelData, Progress, load_model,
    spawn_load,
};
pub use material::{Material, TextureRef, TextureSlot, TextureSlots, default_texel};
pub use mesh::{MeshData, VERTEX_LAYOUT, VertexAttribute};
pub use storage::{MergeOffsets, Node, SceneError, SceneStorage, Transform};

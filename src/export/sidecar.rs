//! The binding sidecar: how to wire up an exported shader without reading
//! the bridge. One JSON file beside each output (docs/EXPORT.md).

use serde::{Deserialize, Serialize};

/// Everything an application binds to one exported stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sidecar {
    /// `wgsl`, `spv`, `glsl-es`, `glsl330`, `msl` or `hlsl`.
    pub format: String,
    /// `vertex` or `fragment`.
    pub stage: String,
    /// The user's shader file.
    pub source: String,
    /// The entry point's name in the output (`main`, `main_` in MSL, …).
    pub entry_point: String,
    /// The loose uniforms, gathered into one block.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uniforms: Option<Block>,
    /// The shader's own uniform blocks.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub blocks: Vec<Block>,
    /// Each `sampler*` uniform: a texture and a sampler in every target
    /// but GLSL, where they are one combined sampler again.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub textures: Vec<Texture>,
    /// Vertex attributes, or the fragment shader's varyings.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<Varying>,
    /// The vertex shader's varyings, or the fragment shader's colour outputs.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outputs: Vec<Varying>,
    /// What this target loses or changes, in words.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// A uniform (constant) buffer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Block {
    /// The block's type name in the module (`Uniforms` for the loose ones).
    pub name: String,
    pub group: u32,
    pub binding: u32,
    /// Bytes, a multiple of 16.
    pub size: u32,
    pub members: Vec<Member>,
    /// Where this target binds it (see [`Target`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<Target>,
}

/// One member of a block, at the offset naga's layouter gave it (std140).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Member {
    /// The user's name.
    pub name: String,
    /// The type in the block, GLSL spelling (`vec3`, `mat4`, `float[4]`, `uint`).
    pub glsl_type: String,
    pub offset: u32,
    pub size: u32,
    /// For arrays: bytes from one element to the next.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub array_stride: Option<u32>,
    /// For matrices (and arrays of them): bytes from one column to the next.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix_stride: Option<u32>,
    /// When the member is not the uniform's own type: how it is carried
    /// (`bool as uint`: 0 is false, anything else true; elements in `vec4`s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub carried_as: Option<String>,
    /// Then, the uniform's type as the source declares it (`bool`, `float[3]`, `mat2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub declared_type: Option<String>,
    /// For a struct (or an array of structs: one element's), its members,
    /// at offsets from the struct's start.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fields: Vec<Member>,
}

/// A `sampler*` uniform of the source.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Texture {
    /// The user's name (`diffuseMap`, `maps[1]`, `material.diffuse`).
    pub name: String,
    /// The user's type (`sampler2D`, `sampler2DShadow`, `samplerCube`).
    pub glsl_type: String,
    pub group: u32,
    /// The texture's binding.
    pub binding: u32,
    /// Its sampler's binding (a comparison sampler for shadow types).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampler_binding: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<Target>,
}

/// A target's own place for a resource, beside group and binding.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// GLSL 330 and ES 3.00 have no bindings: the name to look up
    /// (`glGetUniformBlockIndex`, `glGetUniformLocation`) and bind by hand.
    Glsl { name: String },
    /// Metal: `[[buffer(n)]]`, `[[texture(n)]]` with `[[sampler(n)]]`.
    Msl {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        buffer: Option<u8>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        texture: Option<u8>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        sampler: Option<u8>,
    },
    /// HLSL registers: `b`, `t` (the sampler: see the notes), in `space`.
    Hlsl { register: String, space: u32 },
}

/// A stage input or output at a location.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Varying {
    /// The user's name; a matrix varying is one entry per column
    /// (`TBN[0]`, `TBN[1]`, …).
    pub name: String,
    pub glsl_type: String,
    pub location: u32,
    /// `perspective` (smooth), `linear` (noperspective) or `flat`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interpolation: Option<String>,
    /// `centroid` or `sample`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampling: Option<String>,
    /// GLSL targets: the name naga gives it (`_vs2fs_location0`), for
    /// `glBindAttribLocation` where no `layout(location)` is written.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub glsl_name: Option<String>,
}

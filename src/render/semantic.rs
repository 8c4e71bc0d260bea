//! Semantic uniforms: the values the engine feeds to any program that
//! declares them, under the origin's names, so its shaders run unchanged.
//!
//! Locations are looked up once, when a program links ([`UniformTable`]);
//! a frame only walks the cached list. The table is documented in
//! docs/UNIFORMS.md.

use glow::HasContext;

use crate::gl::{ActiveUniform, Program};

/// A value the engine owns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Semantic {
    /// `mat4`: object → world.
    WorldTransform,
    /// `mat4`: world → clip, for the camera.
    ViewProjTransform,
    /// `mat4`: clip → world, for the camera (the sky pass rebuilds view rays with it).
    InvViewProjTransform,
    /// `mat3`: inverse transpose of the world transform's 3×3 part.
    NormalMatrix,
    /// `vec3`: the camera's position in world space.
    EyePos,
    /// `vec3`: from a surface toward the light (normalised).
    LightDir,
    /// `vec3`: the light's colour times its intensity is *not* folded in: colour only.
    LightColor,
    /// `float`: the light's intensity.
    LightIntensity,
    /// `mat4`: world → the light camera's clip space (shadow lookups).
    LightCameraTransform,
    /// `sampler2DShadow`: the shadow map (a lit 1×1 map when there is no shadow pass).
    ShadowMap,
    /// `sampler2D`: the equirectangular environment (black 1×1 when there is none).
    EnvMap,
    /// `float`: seconds since the renderer started.
    Time,
    /// `vec2`: the render target's size in pixels.
    Resolution,
    /// `int`: frames drawn so far.
    Frame,
    /// `vec4`: the pointer in the view, like Shadertoy's `iMouse`: xy its
    /// position in pixels from the view's bottom-left, z 1 while the left
    /// button is down, w 1 while the right one is.
    Mouse,
}

impl Semantic {
    pub const ALL: [Semantic; 15] = [
        Semantic::WorldTransform,
        Semantic::ViewProjTransform,
        Semantic::InvViewProjTransform,
        Semantic::NormalMatrix,
        Semantic::EyePos,
        Semantic::LightDir,
        Semantic::LightColor,
        Semantic::LightIntensity,
        Semantic::LightCameraTransform,
        Semantic::ShadowMap,
        Semantic::EnvMap,
        Semantic::Time,
        Semantic::Resolution,
        Semantic::Frame,
        Semantic::Mouse,
    ];

    /// The uniform's name in GLSL.
    pub fn name(self) -> &'static str {
        match self {
            Semantic::WorldTransform => "worldTransform",
            Semantic::ViewProjTransform => "viewProjTransform",
            Semantic::InvViewProjTransform => "invViewProjTransform",
            Semantic::NormalMatrix => "normalMatrix",
            Semantic::EyePos => "eyePos",
            Semantic::LightDir => "lightDir",
            Semantic::LightColor => "lightColor",
            Semantic::LightIntensity => "lightIntensity",
            Semantic::LightCameraTransform => "lightCameraTransform",
            Semantic::ShadowMap => "shadowMap",
            Semantic::EnvMap => "envMap",
            Semantic::Time => "time",
            Semantic::Resolution => "resolution",
            Semantic::Frame => "frame",
            Semantic::Mouse => "mouse",
        }
    }

    /// The GLSL type a program must declare it with to be fed.
    pub fn glsl_type(self) -> &'static str {
        match self {
            Semantic::WorldTransform
            | Semantic::ViewProjTransform
            | Semantic::InvViewProjTransform
            | Semantic::LightCameraTransform => "mat4",
            Semantic::NormalMatrix => "mat3",
            Semantic::EyePos | Semantic::LightDir | Semantic::LightColor => "vec3",
            Semantic::LightIntensity | Semantic::Time => "float",
            Semantic::ShadowMap => "sampler2DShadow",
            Semantic::EnvMap => "sampler2D",
            Semantic::Resolution => "vec2",
            Semantic::Frame => "int",
            Semantic::Mouse => "vec4",
        }
    }

    pub fn from_name(name: &str) -> Option<Semantic> {
        Semantic::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Whether the value changes per object (the rest are set once per pass).
    pub fn per_object(self) -> bool {
        matches!(self, Semantic::WorldTransform | Semantic::NormalMatrix)
    }
}

/// A uniform the program declares that the engine does not own: a material
/// parameter, a preset default, a user's slider.
#[derive(Debug, Clone)]
pub struct UserUniform {
    pub name: String,
    pub type_name: &'static str,
    pub size: i32,
    pub location: glow::UniformLocation,
    /// The texture unit, for samplers.
    pub unit: Option<u32>,
}

/// Every active uniform of a linked program, split into semantic and user
/// uniforms, with locations and texture units assigned once at link time.
#[derive(Debug, Clone, Default)]
pub struct UniformTable {
    pub semantic: Vec<(Semantic, glow::UniformLocation, Option<u32>)>,
    pub user: Vec<UserUniform>,
    /// A semantic name declared with another type: it is left to the user,
    /// and the UI says why.
    pub mismatched: Vec<(String, &'static str)>,
}

impl UniformTable {
    /// Builds the table and binds each sampler to its own texture unit (set
    /// once here, since a sampler's unit never changes for a program).
    pub fn new(gl: &glow::Context, program: &Program) -> UniformTable {
        let mut table = UniformTable::default();
        let mut next_unit = 0u32;
        let uniforms: Vec<ActiveUniform> = program.active_uniforms();
        // SAFETY: plain GL calls on the current context with a live program.
        unsafe { gl.use_program(Some(program.raw())) };
        for u in uniforms {
            let Some(location) = u.location else {
                continue; // block members have no location
            };
            let unit = if u.type_name.starts_with("sampler")
                || u.type_name.starts_with("isampler")
                || u.type_name.starts_with("usampler")
            {
                let unit = next_unit;
                next_unit += 1;
                unsafe { gl.uniform_1_i32(Some(&location), unit as i32) };
                Some(unit)
            } else {
                None
            };
            match Semantic::from_name(&u.name) {
                Some(s) if s.glsl_type() == u.type_name => table.semantic.push((s, location, unit)),
                Some(s) => {
                    table.mismatched.push((u.name.clone(), s.glsl_type()));
                    table.user.push(UserUniform {
                        name: u.name,
                        type_name: u.type_name,
                        size: u.size,
                        location,
                        unit,
                    });
                }
                None => table.user.push(UserUniform {
                    name: u.name,
                    type_name: u.type_name,
                    size: u.size,
                    location,
                    unit,
                }),
            }
        }
        unsafe { gl.use_program(None) };
        table
    }

    pub fn has(&self, s: Semantic) -> bool {
        self.semantic.iter().any(|(x, _, _)| *x == s)
    }

    pub fn user(&self, name: &str) -> Option<&UserUniform> {
        self.user.iter().find(|u| u.name == name)
    }
}

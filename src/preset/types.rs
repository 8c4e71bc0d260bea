//! The resolved preset: what the renderer consumes. Every default is filled
//! in, every path is absolute, every angle is still in degrees (as written).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::camera::rh::view;
use glam::{EulerRot, Mat4, Quat, Vec3};
use serde::Deserialize;

/// What a pass draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "snake_case", expecting = "a pass kind string")]
pub enum PassKind {
    /// Depth from the light into the shadow map.
    Shadow,
    /// The environment behind everything.
    Sky,
    /// The objects, lit, with their materials.
    Forward,
}

impl PassKind {
    /// The name used in presets.
    pub fn as_str(self) -> &'static str {
        match self {
            PassKind::Shadow => "shadow",
            PassKind::Sky => "sky",
            PassKind::Forward => "forward",
        }
    }

    /// The shader file names used when a pass leaves `vertex` / `fragment`
    /// out, inside the preset's `shader_dir`. `None`: that stage is required.
    pub(crate) fn default_shaders(self) -> (&'static str, Option<&'static str>) {
        match self {
            PassKind::Shadow => ("shadow_depth.vert", Some("shadow_depth.frag")),
            PassKind::Sky => ("sky.vert", Some("sky.frag")),
            PassKind::Forward => ("common.vert", None),
        }
    }
}

/// One `[[pass]]`: a program and what it draws.
#[derive(Debug, Clone, PartialEq)]
pub struct Pass {
    pub kind: PassKind,
    /// Absolute path of the vertex shader.
    pub vertex: PathBuf,
    /// Absolute path of the fragment shader.
    pub fragment: PathBuf,
}

impl Pass {
    /// Absolute path of the vertex shader.
    pub fn vertex_path(&self) -> &Path {
        &self.vertex
    }

    /// Absolute path of the fragment shader.
    pub fn fragment_path(&self) -> &Path {
        &self.fragment
    }
}

/// An orbit camera around `target`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub target: Vec3,
    /// Distance from `target` to the eye, world units.
    pub distance: f32,
    /// Degrees around +Y; 0 puts the eye on +Z of the target, 90 on +X.
    pub yaw: f32,
    /// Degrees above the horizontal plane through the target (-89..=89);
    /// positive looks down on the target.
    pub pitch: f32,
    /// Vertical field of view, degrees.
    pub fov: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            target: Vec3::ZERO,
            distance: 5.0,
            yaw: 0.0,
            pitch: 15.0,
            fov: 45.0,
        }
    }
}

impl Camera {
    /// Where the eye is, in world space.
    pub fn eye(&self) -> Vec3 {
        self.target + self.distance * direction_from_angles(self.yaw, self.pitch)
    }

    /// The right-handed view matrix (+Y up).
    pub fn view_matrix(&self) -> Mat4 {
        view::look_at_mat4(self.eye(), self.target, Vec3::Y)
    }

    /// `fov` in radians.
    pub fn fov_radians(&self) -> f32 {
        self.fov.to_radians()
    }
}

/// The unit vector at `azimuth` degrees around +Y (0 = +Z, 90 = +X) and
/// `elevation` degrees above the XZ plane.
pub fn direction_from_angles(azimuth: f32, elevation: f32) -> Vec3 {
    let (az, el) = (azimuth.to_radians(), elevation.to_radians());
    Vec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos())
}

/// The one directional light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Light {
    /// Unit vector: the direction the light travels (from the light into
    /// the scene). Shaders' `lightDir` is [`Light::to_light`].
    pub direction: Vec3,
    /// Linear RGB.
    pub color: Vec3,
    pub intensity: f32,
}

impl Default for Light {
    fn default() -> Self {
        Light {
            direction: -direction_from_angles(45.0, 45.0),
            color: Vec3::ONE,
            intensity: 1.0,
        }
    }
}

impl Light {
    /// Unit vector from a surface toward the light (`-direction`).
    pub fn to_light(&self) -> Vec3 {
        -self.direction
    }
}

/// Where the environment (sky, reflections, ambient) comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum EnvironmentSource {
    /// A sky computed in the shader. `sun_direction` is a unit vector from
    /// the scene toward the sun (by default the light's `to_light()`).
    Procedural { sun_direction: Vec3 },
    /// An equirectangular image (absolute path), e.g. a `.hdr`.
    File { path: PathBuf },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Environment {
    pub source: EnvironmentSource,
    /// Multiplier on the environment's radiance.
    pub intensity: f32,
}

/// A material: Blinn-Phong and metallic-roughness parameters side by side;
/// each program reads the ones it knows. Colours are linear RGB.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub ambient: Vec3,
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub shininess: f32,
    pub albedo: Vec3,
    pub metallic: f32,
    pub roughness: f32,
    pub ao: f32,
    pub emissive: Vec3,
    /// Texture maps, absolute paths.
    pub diffuse_map: Option<PathBuf>,
    pub specular_map: Option<PathBuf>,
    pub normal_map: Option<PathBuf>,
    pub emissive_map: Option<PathBuf>,
    pub metallic_map: Option<PathBuf>,
    pub roughness_map: Option<PathBuf>,
    pub ao_map: Option<PathBuf>,
}

impl Material {
    /// The defaults of every material key (and the material of an object
    /// without `material`).
    pub const DEFAULT: Material = Material {
        ambient: Vec3::new(0.05, 0.05, 0.05),
        diffuse: Vec3::new(0.8, 0.8, 0.8),
        specular: Vec3::new(0.5, 0.5, 0.5),
        shininess: 32.0,
        albedo: Vec3::new(0.8, 0.8, 0.8),
        metallic: 0.0,
        roughness: 0.5,
        ao: 1.0,
        emissive: Vec3::ZERO,
        diffuse_map: None,
        specular_map: None,
        normal_map: None,
        emissive_map: None,
        metallic_map: None,
        roughness_map: None,
        ao_map: None,
    };

    /// Every texture map that is set, with its key name.
    pub fn maps(&self) -> impl Iterator<Item = (&'static str, &Path)> {
        [
            ("diffuse_map", &self.diffuse_map),
            ("specular_map", &self.specular_map),
            ("normal_map", &self.normal_map),
            ("emissive_map", &self.emissive_map),
            ("metallic_map", &self.metallic_map),
            ("roughness_map", &self.roughness_map),
            ("ao_map", &self.ao_map),
        ]
        .into_iter()
        .filter_map(|(name, path)| path.as_deref().map(|p| (name, p)))
    }
}

impl Default for Material {
    fn default() -> Self {
        Material::DEFAULT
    }
}

pub(crate) static DEFAULT_MATERIAL: Material = Material::DEFAULT;

/// The geometry of an object, in its local space (centred on the origin).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A UV sphere: `segments` around, `rings` from pole to pole.
    Sphere {
        radius: f32,
        segments: u32,
        rings: u32,
    },
    /// A square in the XZ plane facing +Y, `size` on a side.
    Plane { size: f32 },
    /// A cube from -0.5 to 0.5 on each axis.
    Cube,
    /// A mesh file (absolute path), e.g. a Wavefront `.obj`.
    Model { path: PathBuf },
}

impl Shape {
    /// The `shape` name used in presets.
    pub fn name(&self) -> &'static str {
        match self {
            Shape::Sphere { .. } => "sphere",
            Shape::Plane { .. } => "plane",
            Shape::Cube => "cube",
            Shape::Model { .. } => "model",
        }
    }
}

/// One thing in the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    pub name: Option<String>,
    pub shape: Shape,
    /// A key of [`Preset::materials`](super::Preset::materials); `None`:
    /// [`Material::DEFAULT`]. Checked to exist.
    pub material: Option<String>,
    pub position: Vec3,
    /// Euler angles in degrees, `R = Rx * Ry * Rz` (glam's `EulerRot::XYZ`,
    /// as `scene::Transform`): a vector turns about Z first, then Y, then X.
    pub rotation: Vec3,
    pub scale: Vec3,
}

impl Object {
    /// The rotation as a quaternion.
    pub fn rotation_quat(&self) -> Quat {
        let r = self.rotation;
        Quat::from_euler(
            EulerRot::XYZ,
            r.x.to_radians(),
            r.y.to_radians(),
            r.z.to_radians(),
        )
    }

    /// Local to world: `T * R * S`.
    pub fn transform(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation_quat(), self.position)
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case", expecting = "a grid kind string")]
pub enum GridKind {
    /// Spheres with metallic rising left to right and roughness top to bottom.
    PbrSpheres,
}

/// The `[grid]` section as resolved. Its spheres are already in
/// [`Preset::objects`](super::Preset::objects) (after the `[[object]]`s) and
/// their materials in [`Preset::materials`](super::Preset::materials).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub kind: GridKind,
    pub rows: u32,
    pub cols: u32,
    pub spacing: f32,
    pub radius: f32,
    pub center: Vec3,
    /// The material each sphere starts from (before metallic / roughness).
    pub material: Option<String>,
}

/// A uniform default from `[uniforms]`.
#[derive(Debug, Clone, PartialEq)]
pub enum UniformValue {
    Bool(bool),
    /// Written without a decimal point; use [`UniformValue::as_f32`] for a
    /// `float` uniform.
    Int(i64),
    Float(f32),
    /// 1 to 16 numbers (vec2..vec4, mat2..mat4, arrays).
    Vector(Vec<f32>),
}

impl UniformValue {
    /// The value as one float (`true` is 1), or `None` for a vector.
    pub fn as_f32(&self) -> Option<f32> {
        match *self {
            UniformValue::Bool(b) => Some(if b { 1.0 } else { 0.0 }),
            UniformValue::Int(i) => Some(i as f32),
            UniformValue::Float(f) => Some(f),
            UniformValue::Vector(_) => None,
        }
    }

    /// The value as floats: one for a scalar, all for a vector.
    pub fn to_floats(&self) -> Vec<f32> {
        match self {
            UniformValue::Vector(v) => v.clone(),
            other => other.as_f32().into_iter().collect(),
        }
    }
}

/// Shadow-map settings (used when there is a shadow pass).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shadow {
    /// Width and height of the depth texture, texels.
    pub map_size: u32,
    /// Depth bias at grazing light, in depth units (`shadowBiasMax`).
    pub bias_max: f32,
    /// Depth bias facing the light (`shadowBiasMin`).
    pub bias_min: f32,
    /// Percentage-closer filtering.
    pub pcf: bool,
    /// Draw back faces into the map (front faces culled): lit surfaces are
    /// then never compared with their own depth.
    pub cull_front: bool,
}

impl Default for Shadow {
    fn default() -> Self {
        Shadow {
            map_size: 2048,
            bias_max: 0.01,
            bias_min: 0.001,
            pcf: true,
            cull_front: true,
        }
    }
}

/// Uniforms by name, in name order.
pub type Uniforms = BTreeMap<String, UniformValue>;

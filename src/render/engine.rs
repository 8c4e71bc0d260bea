//! The engine: a list of passes (the origin's list of renderers) over one
//! scene, one camera and one light.
//!
//! Per frame it sets each pass's program once, the pass-wide semantic
//! uniforms once, then walks the draws sorted by material, re-sending a
//! material's values only when the material changes. Every bind goes through
//! the [`StateCache`], so repeated binds and program switches are skipped.

use std::collections::BTreeMap;
use std::path::Path;
use std::rc::Rc;
use std::time::Instant;

use glam::{Mat3, Mat4, Vec3};
use glow::HasContext;

use crate::diag::Diagnostic;
use crate::gl::{
    Face, Framebuffer, GlError, StateCache, Texture, TextureData, TextureFormat, TextureOptions,
    VertexArray, Wrap,
};
use crate::glsl::source::{Rooted, SourceLoader};
use crate::preset::{EnvironmentSource, PassKind, Preset};
use crate::scene::bounds::Aabb;
use crate::scene::camera::OrbitCamera;
use crate::scene::env::{self, EnvImage};
use crate::scene::light::DirectionalLight;
use crate::scene::loader::LoadError;
use crate::scene::mesh;

use super::assemble::{self, GpuScene, LoadedScene};
use super::program::{self, PassProgram, ProgramError};
use super::semantic::{Semantic, Slot};
use super::value::UniformValue;

/// Why a renderer could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("{0}")]
    Load(#[from] LoadError),
    #[error("{pass} pass: {error}")]
    Program {
        pass: &'static str,
        error: ProgramError,
    },
    #[error("GL: {0}")]
    Gl(#[from] GlError),
    #[error("{0}")]
    Environment(String),
}

impl RenderError {
    /// Every diagnostic, for a program error.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            RenderError::Program { error, .. } => &error.diagnostics,
            _ => &[],
        }
    }
}

/// What one draw was given: see [`Renderer::draw_inputs`].
#[derive(Default)]
pub struct DrawInputs<'a> {
    pub values: Vec<(String, Vec<f32>)>,
    pub textures: Vec<(String, &'a Texture)>,
}

/// Where a user uniform's value comes from, decided once per program.
#[derive(Debug, Clone)]
enum Source {
    /// A fixed value (an override, the preset's `[uniforms]`, the shader's default).
    Constant(UniformValue),
    /// The object's material.
    Material(&'static str),
    /// A texture slot of the object's material (or its default texel).
    Texture(crate::scene::material::TextureSlot),
    /// Nothing: GL's zero, or a sampler with nothing to read (white).
    Unset,
}

struct Pass {
    kind: PassKind,
    /// GPU time of this pass, when profiling (a query per pass, read a frame later).
    timer: Option<crate::gl::TimerQuery>,
    timer_started: bool,
    gpu_ms: Option<f32>,
    vertex: std::path::PathBuf,
    fragment: std::path::PathBuf,
    program: PassProgram,
    /// One entry per user uniform of `program.table.user`, same order.
    sources: Vec<Source>,
}

/// Where a renderer's programs come from.
enum Programs<'a> {
    /// Built from the preset's files through this loader.
    Build(&'a mut dyn SourceLoader),
    /// Linked already, one per pass.
    Linked(Vec<PassProgram>),
}

/// Renders a preset into framebuffers.
pub struct Renderer {
    gl: Rc<glow::Context>,
    pub state: StateCache,
    passes: Vec<Pass>,
    gpu: GpuScene,
    loaded: LoadedScene,
    /// A triangle covering the screen (the sky pass; its shader ignores the vertices).
    fullscreen: VertexArray,
    shadow_map: Option<Framebuffer>,
    env: Rc<Texture>,
    pub env_image: Option<EnvImage>,
    pub camera: OrbitCamera,
    pub light: DirectionalLight,
    shadow_cull_front: bool,
    frame: u64,
    started: Instant,
    /// The `time` and `frame` to feed instead of this renderer's own clock
    /// (the workbench's, which can be paused and scrubbed).
    pub clock: Option<(f32, u64)>,
    /// The `mouse` uniform's value (see [`Semantic::Mouse`]).
    pub mouse: [f32; 4],
    /// The pass-wide values the last frame fed (for the uniform panel).
    last_frame: Option<FrameValues>,
    /// Preset defaults and `--set` values, by uniform name.
    overrides: BTreeMap<String, Vec<f32>>,
    preset_uniforms: BTreeMap<String, Vec<f32>>,
    /// A comparison pane's: the material value its colour uniforms read
    /// (see [`Renderer::pane`]); `None`: each reads its own.
    colour_from: Option<&'static str>,
    /// The scene's and the environment's warnings (see [`Renderer::warnings`]).
    pub warnings: Vec<String>,
    /// The values [`Renderer::value_warnings`] judges, as the renderer was
    /// made: the preset's file, its `[uniforms]` and the `--set` values (not
    /// the UI's tweaks, which only ever set declared uniforms).
    judged: JudgedValues,
    /// Values that set nothing, for the current programs.
    value_warnings: Vec<String>,
    /// Notes and warnings from building the programs.
    pub diagnostics: Vec<Diagnostic>,
    bounds: Aabb,
}

/// See [`Renderer::value_warnings`].
#[derive(Debug, Clone, Default)]
struct JudgedValues {
    file: String,
    set: BTreeMap<String, Vec<f32>>,
    uniforms: BTreeMap<String, Vec<f32>>,
}

/// Environment texture size for procedural skies: 1024×512 texels of
/// 32-bit float RGBA (8 MiB) keeps the sun's disk a few texels wide.
const SKY_SIZE: (u32, u32) = (1024, 512);

impl Renderer {
    /// Builds programs, loads the scene (stage one, then stage two on this
    /// thread) and the environment. `overrides` beat every other value.
    pub fn new(
        gl: &Rc<glow::Context>,
        preset: &Preset,
        overrides: BTreeMap<String, Vec<f32>>,
        loader: &mut dyn SourceLoader,
    ) -> Result<Renderer, RenderError> {
        let loaded = assemble::load_scene(preset)?;
        Self::with_scene(gl, preset, loaded, overrides, loader)
    }

    /// Stage two only: a scene that stage one (`assemble::load_scene`)
    /// already built, for example on a loader thread.
    pub fn with_scene(
        gl: &Rc<glow::Context>,
        preset: &Preset,
        loaded: LoadedScene,
        overrides: BTreeMap<String, Vec<f32>>,
        loader: &mut dyn SourceLoader,
    ) -> Result<Renderer, RenderError> {
        Self::assemble(
            gl,
            preset,
            loaded,
            overrides,
            Programs::Build(loader),
            false,
            None,
        )
        .map(|(r, _)| r)
    }

    /// Like [`Renderer::new`], but a pass whose program cannot be built runs
    /// a neutral placeholder instead, and its error is returned beside the
    /// renderer: the workbench opens on broken work, shows the errors and
    /// watches the files, and the first good save replaces the placeholder.
    pub fn new_keeping_going(
        gl: &Rc<glow::Context>,
        preset: &Preset,
        overrides: BTreeMap<String, Vec<f32>>,
        loader: &mut dyn SourceLoader,
    ) -> Result<(Renderer, Vec<(usize, ProgramError)>), RenderError> {
        let loaded = assemble::load_scene(preset)?;
        Self::with_scene_keeping_going(gl, preset, loaded, overrides, loader)
    }

    /// [`Renderer::new_keeping_going`] on a scene that stage one already
    /// built (a preset switch done on a loader thread).
    pub fn with_scene_keeping_going(
        gl: &Rc<glow::Context>,
        preset: &Preset,
        loaded: LoadedScene,
        overrides: BTreeMap<String, Vec<f32>>,
        loader: &mut dyn SourceLoader,
    ) -> Result<(Renderer, Vec<(usize, ProgramError)>), RenderError> {
        Self::assemble(
            gl,
            preset,
            loaded,
            overrides,
            Programs::Build(loader),
            true,
            None,
        )
    }

    /// A comparison pane of `scene`: `preset`'s passes, drawn with
    /// `programs` (one per pass, linked already) over a copy of `scene`'s
    /// scene, with its overrides and its environment texture shared.
    /// `colour`: the material value the pane's colour uniforms (`albedo`,
    /// `diffuseColor`) read, so that every lighting model shows the
    /// material in the colour the scene's own shader gives it.
    pub fn pane(
        scene: &Renderer,
        preset: &Preset,
        programs: Vec<PassProgram>,
        colour: Option<&'static str>,
    ) -> Result<Renderer, RenderError> {
        if programs.len() != preset.passes.len() {
            return Err(RenderError::Environment(format!(
                "{} programs for {} passes",
                programs.len(),
                preset.passes.len()
            )));
        }
        let environment = (scene.env.clone(), scene.env_image.clone());
        let (mut renderer, _) = Self::assemble(
            &scene.gl,
            preset,
            scene.loaded.clone(),
            scene.overrides.clone(),
            Programs::Linked(programs),
            false,
            Some(environment),
        )?;
        renderer.colour_from = colour;
        renderer.refresh_sources();
        Ok(renderer)
    }

    /// The programs of every pass, in order, for a pane rebuilt over a new
    /// scene without building them again.
    pub fn into_programs(self) -> Vec<PassProgram> {
        self.passes.into_iter().map(|p| p.program).collect()
    }

    /// The material colour this renderer's forward shader reads: `albedo`
    /// (flat, PBR) or `diffuseColor` (Blinn-Phong); `None` if neither.
    pub fn colour_uniform(&self) -> Option<&'static str> {
        let declared = |name: &str| {
            self.passes
                .iter()
                .filter(|p| p.kind == PassKind::Forward)
                .any(|p| p.program.table.user.iter().any(|u| u.name == name))
        };
        COLOUR_UNIFORMS.iter().copied().find(|u| declared(u))
    }

    fn assemble(
        gl: &Rc<glow::Context>,
        preset: &Preset,
        loaded: LoadedScene,
        overrides: BTreeMap<String, Vec<f32>>,
        programs: Programs<'_>,
        keep_going: bool,
        environment: Option<(Rc<Texture>, Option<EnvImage>)>,
    ) -> Result<(Renderer, Vec<(usize, ProgramError)>), RenderError> {
        let mut refused = Vec::new();
        let gpu = GpuScene::assemble(gl, &loaded)?;
        let fullscreen = assemble::upload_mesh(gl, &mesh::fullscreen_triangle())?;

        let mut env_warning = None;
        let (env_texture, env_image) = match (environment, &preset.environment.source) {
            (Some(shared), _) => shared,
            (None, EnvironmentSource::Procedural { sun_direction }) => {
                let img = env::procedural_sky(SKY_SIZE.0, SKY_SIZE.1, *sun_direction);
                (Rc::new(upload_env(gl, &img)?), Some(img))
            }
            // As for a texture a material names, an image that does not
            // load (missing, garbled, too large to decode) is a warning and
            // the black environment stands in.
            (None, EnvironmentSource::File { path }) => match env::load_equirect(path) {
                Ok(img) => (Rc::new(upload_env(gl, &img)?), Some(img)),
                Err(e) => {
                    env_warning = Some(format!("{e}; using a black environment"));
                    let black = EnvImage {
                        width: 1,
                        height: 1,
                        rgb: vec![0.0; 3],
                    };
                    (Rc::new(upload_env(gl, &black)?), Some(black))
                }
            },
        };

        let preset_uniforms = preset
            .uniforms
            .iter()
            .map(|(k, v)| (k.clone(), v.to_floats()))
            .collect();
        let mut renderer = Renderer {
            gl: gl.clone(),
            state: StateCache::new(gl),
            passes: Vec::new(),
            bounds: loaded.scene.bounds(),
            warnings: loaded.warnings.clone(),
            loaded,
            gpu,
            fullscreen,
            shadow_map: None,
            env: env_texture,
            env_image,
            camera: OrbitCamera {
                target: preset.camera.target,
                distance: preset.camera.distance,
                yaw_deg: preset.camera.yaw,
                pitch_deg: preset.camera.pitch,
                fov_y_deg: preset.camera.fov,
                ..OrbitCamera::default()
            },
            light: DirectionalLight {
                direction: preset.light.direction,
                color: preset.light.color,
                intensity: preset.light.intensity,
            },
            shadow_cull_front: preset.shadow.cull_front,
            frame: 0,
            started: Instant::now(),
            clock: None,
            mouse: [0.0; 4],
            last_frame: None,
            judged: JudgedValues {
                file: preset
                    .source
                    .as_ref()
                    .map_or_else(|| preset.name.clone(), |p| p.display().to_string()),
                set: overrides.clone(),
                uniforms: preset
                    .uniforms
                    .iter()
                    .map(|(k, v)| (k.clone(), v.to_floats()))
                    .collect(),
            },
            value_warnings: Vec::new(),
            overrides,
            preset_uniforms,
            colour_from: None,
            diagnostics: Vec::new(),
        };
        renderer.camera.far = (renderer.camera.distance + renderer.bounds.bounding_radius() * 4.0)
            .max(renderer.camera.far);
        // Preset sections that are uniforms by another name; `[uniforms]` wins.
        let pcf = if preset.shadow.pcf { 1.0 } else { 0.0 };
        let mut sections = vec![
            ("shadowBiasMin", preset.shadow.bias_min),
            ("shadowBiasMax", preset.shadow.bias_max),
            ("shadowPcf", pcf),
        ];
        if preset.environment.intensity != 1.0 {
            sections.push(("envIntensity", preset.environment.intensity));
        }
        for (name, value) in sections {
            renderer
                .preset_uniforms
                .entry(name.into())
                .or_insert(vec![value]);
        }
        let roots = preset.include_roots();
        let (mut loader, mut linked) = match programs {
            Programs::Build(loader) => (
                Some(Rooted {
                    loader,
                    roots: &roots,
                }),
                Vec::new().into_iter(),
            ),
            Programs::Linked(programs) => (None, programs.into_iter()),
        };
        for (index, pass) in preset.passes.iter().enumerate() {
            let built = match (&mut loader, linked.next()) {
                (_, Some(program)) => Ok(program),
                (Some(loader), None) => program::build(gl, &pass.vertex, &pass.fragment, loader),
                (None, None) => unreachable!("Renderer::pane checks one program per pass"),
            };
            let built = match built {
                Ok(built) => built,
                Err(error) if keep_going => {
                    let mut placeholder =
                        program::placeholder(gl).map_err(|error| RenderError::Program {
                            pass: "placeholder",
                            error,
                        })?;
                    // Watched as the pass's own files, so that a fix reloads it.
                    placeholder.files = error.files.clone();
                    refused.push((index, error));
                    placeholder
                }
                Err(error) => {
                    return Err(RenderError::Program {
                        pass: pass.kind.as_str(),
                        error,
                    });
                }
            };
            renderer
                .diagnostics
                .extend(built.diagnostics.iter().cloned());
            let sources = renderer.sources_for(&built);
            renderer.passes.push(Pass {
                kind: pass.kind,
                timer: None,
                timer_started: false,
                gpu_ms: None,
                vertex: pass.vertex.clone(),
                fragment: pass.fragment.clone(),
                program: built,
                sources,
            });
            if pass.kind == PassKind::Shadow && renderer.shadow_map.is_none() {
                let size = preset.shadow.map_size;
                renderer.shadow_map = Some(Framebuffer::depth_only(gl, size, size)?);
            }
        }
        renderer.warnings.extend(env_warning);
        renderer.value_warnings = renderer.judge_values();
        Ok((renderer, refused))
    }

    /// Every warning of the renderer, one line each: the scene's, then the
    /// values that set nothing for the programs it runs now.
    pub fn warnings(&self) -> impl Iterator<Item = &String> {
        self.warnings.iter().chain(&self.value_warnings)
    }

    /// One line for each `--set` or `[uniforms]` value that sets nothing
    /// (unknown name, engine-fed, sampler, material-fed, wrong count), or
    /// that lies outside the `@range` its shader declares.
    fn judge_values(&self) -> Vec<String> {
        let JudgedValues {
            file,
            set,
            uniforms,
        } = &self.judged;
        let mut out = Vec::new();
        for (name, numbers) in set {
            if let Some(why) = self.why_ignored(name, numbers, false) {
                out.push(format!("--set {name}: {why}"));
            }
        }
        for (name, numbers) in uniforms {
            // A `--set` beating the preset is what the user asked for.
            if set.contains_key(name) {
                continue;
            }
            if let Some(why) = self.why_ignored(name, numbers, true) {
                out.push(format!("{file}: `uniforms.{name}`: {why}"));
            }
        }
        out
    }

    /// Mirrors [`Renderer::sources_for`]: why a value for `name` reaches no
    /// program, or why it is suspect; `None` when it is used as given.
    fn why_ignored(&self, name: &str, numbers: &[f32], from_preset: bool) -> Option<String> {
        let nothing = "this value sets nothing";
        let users: Vec<_> = self
            .passes
            .iter()
            .flat_map(|p| p.program.table.user.iter())
            .filter(|u| u.name == name)
            .collect();
        if users.is_empty() {
            if let Some(s) = Semantic::from_name(name) {
                let hint = match s {
                    Semantic::LightDir | Semantic::LightColor | Semantic::LightIntensity => {
                        " (set it in the preset's [light])"
                    }
                    _ => " (docs/UNIFORMS.md)",
                };
                return Some(format!("fed by the engine{hint}; {nothing}"));
            }
            let declared = self
                .passes
                .iter()
                .any(|p| p.program.reflected.iter().any(|r| r.name == name));
            return Some(if declared {
                format!("declared but unused, so the driver removed it; {nothing}")
            } else {
                format!("no shader of the preset declares this uniform; {nothing}")
            });
        }
        if users.iter().all(|u| u.unit.is_some()) {
            return Some(format!("a sampler, which reads a texture; {nothing}"));
        }
        if from_preset && MATERIAL_UNIFORMS.contains(&name) {
            return Some(format!(
                "set per object by its material; {nothing} (change the material, or use --set)"
            ));
        }
        for u in users.iter().filter(|u| u.unit.is_none()) {
            if let Err(e) = UniformValue::for_type(u.type_name, u.size, numbers) {
                return Some(format!("{e}; {nothing}"));
            }
        }
        let declared = self.passes.iter().flat_map(|p| p.program.reflected.iter());
        for r in declared.filter(|r| r.name == name) {
            if let Some((lo, hi)) = r.annotations.range
                && let Some(x) = numbers
                    .iter()
                    .find(|&&x| f64::from(x) < lo || f64::from(x) > hi)
            {
                return Some(format!(
                    "{x} is outside @range({lo}, {hi}) declared at {}:{}",
                    r.file.display(),
                    r.line
                ));
            }
        }
        None
    }

    /// Decides, once, where each user uniform of a program gets its value.
    fn sources_for(&self, p: &PassProgram) -> Vec<Source> {
        p.table
            .user
            .iter()
            .map(|u| {
                let fixed = |numbers: &[f32]| {
                    UniformValue::for_type(u.type_name, u.size, numbers)
                        .map(Source::Constant)
                        .ok()
                };
                if let Some(v) = self.overrides.get(&u.name).and_then(|v| fixed(v)) {
                    return v;
                }
                if u.unit.is_some() {
                    return match assemble::slot_for_sampler(&u.name) {
                        Some(slot) => Source::Texture(slot),
                        None => Source::Unset,
                    };
                }
                if let Some(name) = MATERIAL_UNIFORMS.iter().find(|n| **n == u.name) {
                    return Source::Material(match self.colour_from {
                        Some(colour) if COLOUR_UNIFORMS.contains(name) => colour,
                        _ => name,
                    });
                }
                self.preset_uniforms
                    .get(&u.name)
                    .and_then(|v| fixed(v))
                    .or_else(|| p.shader_defaults.get(&u.name).and_then(|v| fixed(v)))
                    .unwrap_or(Source::Unset)
            })
            .collect()
    }

    /// Times each pass on the GPU from now on (timer queries; results lag a frame).
    pub fn set_profiling(&mut self, on: bool) {
        for p in &mut self.passes {
            p.timer = if on {
                crate::gl::TimerQuery::new(&self.gl).ok()
            } else {
                None
            };
            p.gpu_ms = None;
            p.timer_started = false;
        }
    }

    /// Each pass's last measured GPU time in ms (`None` until a result arrives).
    pub fn pass_gpu_ms(&self) -> Vec<(PassKind, Option<f32>)> {
        self.passes.iter().map(|p| (p.kind, p.gpu_ms)).collect()
    }

    /// Reads the previous result if it is ready, then starts timing again;
    /// while a result is still in flight the pass goes untimed this frame.
    fn begin_timer(&mut self, index: usize) {
        let pass = &mut self.passes[index];
        let Some(timer) = &mut pass.timer else {
            return;
        };
        if pass.timer_started {
            match timer.result_ns() {
                Some(ns) => pass.gpu_ms = Some(ns as f32 / 1e6),
                None => return,
            }
        }
        timer.begin();
        pass.timer_started = true;
    }

    /// The preset's `[uniforms]` as the renderer applies them (with the
    /// environment's intensity folded in).
    pub fn preset_uniforms(&self) -> &BTreeMap<String, Vec<f32>> {
        &self.preset_uniforms
    }

    /// Sets a node's position, rotation (Euler XYZ, degrees) and scale;
    /// world transforms follow in the one parent-first pass.
    pub fn set_node_transform(
        &mut self,
        node: usize,
        position: Vec3,
        rotation_deg: Vec3,
        scale: Vec3,
    ) {
        let Some(n) = self.loaded.scene.nodes.get_mut(node) else {
            return;
        };
        n.local.translation = position;
        n.local.rotation_euler_deg = rotation_deg;
        n.local.scale = scale;
        self.loaded.scene.update_world_transforms();
    }

    /// Sets one material parameter by its preset key (`diffuse`,
    /// `roughness`, …), on the CPU scene and in the values the passes send.
    /// `material` may be the default material nodes without one draw with
    /// (see [`Renderer::material_of_node`]).
    pub fn set_material_param(&mut self, material: usize, key: &str, value: &[f32]) {
        let Some(uniform) = material_uniform(key) else {
            return;
        };
        if value.is_empty() {
            return;
        }
        if let Some(m) = self.loaded.scene.materials.get_mut(material) {
            let v3 = || {
                Vec3::new(
                    value[0],
                    value.get(1).copied().unwrap_or(value[0]),
                    value.get(2).copied().unwrap_or(value[0]),
                )
            };
            match key {
                "ambient" => m.ambient = v3(),
                "diffuse" => m.diffuse = v3(),
                "specular" => m.specular = v3(),
                "shininess" => m.shininess = value[0],
                "albedo" => m.albedo = v3(),
                "metallic" => m.metallic = value[0],
                "roughness" => m.roughness = value[0],
                "ao" => m.ao = value[0],
                _ => m.emissive = v3(),
            }
        }
        if let Some(gm) = self.gpu.materials.get_mut(material)
            && let Some(slot) = gm.values.iter_mut().find(|(n, _)| *n == uniform)
        {
            slot.1 = value.to_vec();
        }
    }

    /// The material `node` draws with (its own, else the default one, whose
    /// index is one past the scene's materials); `None` for a node that
    /// draws nothing.
    pub fn material_of_node(&self, node: usize) -> Option<usize> {
        let n = self.loaded.scene.nodes.get(node)?;
        n.geometry?;
        Some(n.material.unwrap_or(self.loaded.scene.materials.len()))
    }

    /// The value a material sends for a material-fed uniform (`albedo`,
    /// `diffuseColor`, …), as the draws send it.
    pub fn material_value(&self, material: usize, uniform: &str) -> Option<&[f32]> {
        self.gpu.materials.get(material)?.value(uniform)
    }

    /// Puts a decoded image in a material's texture slot (uploaded here, on
    /// the GL thread; decode it elsewhere).
    pub fn set_material_texture(
        &mut self,
        material: usize,
        slot: crate::scene::material::TextureSlot,
        path: &Path,
        image: &crate::scene::loader::DecodedImage,
    ) -> Result<(), GlError> {
        let texture = Rc::new(assemble::upload_image(&self.gl, image)?);
        self.put_material_texture(material, slot, path, image.srgb, texture);
        Ok(())
    }

    /// Puts an uploaded texture (of this context, or adopted from one that
    /// shares its objects) in a material's slot; `srgb`: how it was
    /// uploaded. Renderers on one context may share it.
    pub fn put_material_texture(
        &mut self,
        material: usize,
        slot: crate::scene::material::TextureSlot,
        path: &Path,
        srgb: bool,
        texture: Rc<crate::gl::Texture>,
    ) {
        if let Some(m) = self.loaded.scene.materials.get_mut(material) {
            *m.textures.get_mut(slot) = Some(crate::scene::material::TextureRef {
                path: path.to_path_buf(),
                srgb,
            });
        }
        if let Some(gm) = self.gpu.materials.get_mut(material) {
            gm.textures.retain(|(s, _)| *s != slot);
            gm.textures.push((slot, texture));
        }
        self.state.invalidate();
    }

    /// Empties a material's texture slot (its default texel stands in).
    pub fn clear_material_texture(
        &mut self,
        material: usize,
        slot: crate::scene::material::TextureSlot,
    ) {
        if let Some(m) = self.loaded.scene.materials.get_mut(material) {
            *m.textures.get_mut(slot) = None;
        }
        if let Some(gm) = self.gpu.materials.get_mut(material) {
            gm.textures.retain(|(s, _)| *s != slot);
        }
    }

    /// Puts a decoded equirectangular image in as the environment
    /// (uploaded here, on the GL thread; decode it elsewhere).
    pub fn set_environment(&mut self, image: EnvImage) -> Result<(), RenderError> {
        self.env = Rc::new(upload_env(&self.gl, &image)?);
        self.env_image = Some(image);
        self.state.invalidate();
        Ok(())
    }

    /// The CPU scene (nodes, geometries, materials).
    pub fn scene(&self) -> &crate::scene::storage::SceneStorage {
        &self.loaded.scene
    }

    /// Seconds since start and frames drawn, as the semantic uniforms see them.
    pub fn clock(&self) -> (f32, u64) {
        self.clock
            .unwrap_or((self.started.elapsed().as_secs_f32(), self.frame))
    }

    /// How many passes the preset runs.
    pub fn pass_count(&self) -> usize {
        self.passes.len()
    }

    /// A pass's kind and its shader files (as the preset names them).
    pub fn pass_info(&self, index: usize) -> (PassKind, &Path, &Path) {
        let p = &self.passes[index];
        (p.kind, &p.vertex, &p.fragment)
    }

    /// A pass's current program.
    pub fn program(&self, index: usize) -> &PassProgram {
        &self.passes[index].program
    }

    /// Puts a newly linked program in a pass and returns the old one (the
    /// caller drops it while the context is current). Where each uniform
    /// gets its value is decided again for the new program.
    pub fn swap_program(&mut self, index: usize, program: PassProgram) -> PassProgram {
        let sources = self.sources_for(&program);
        let pass = &mut self.passes[index];
        pass.sources = sources;
        // A relink may drop a texture unit the cache remembers.
        self.state.invalidate();
        let old = std::mem::replace(&mut pass.program, program);
        // The new program may declare what the old one did not, or drop it.
        self.value_warnings = self.judge_values();
        old
    }

    /// Sets (or, with `None`, clears) a user value that beats every other
    /// source, for every pass that declares the uniform.
    pub fn set_override(&mut self, name: &str, values: Option<Vec<f32>>) {
        match values {
            Some(v) => self.overrides.insert(name.to_string(), v),
            None => self.overrides.remove(name),
        };
        self.refresh_sources();
    }

    /// Decides again where every pass's uniforms get their values.
    fn refresh_sources(&mut self) {
        for i in 0..self.passes.len() {
            let sources = self.sources_for(&self.passes[i].program);
            self.passes[i].sources = sources;
        }
    }

    /// The current user overrides.
    pub fn overrides(&self) -> &BTreeMap<String, Vec<f32>> {
        &self.overrides
    }

    /// The value a semantic uniform was last given, as the shader reads
    /// it (matrices column by column): the last frame's for the pass-wide
    /// ones, `node`'s for the per-object ones; `None` before the first
    /// frame, for a per-object one without a node, and for samplers.
    pub fn fed_value(&self, semantic: Semantic, node: Option<usize>) -> Option<Vec<f32>> {
        let world = || Some(self.loaded.scene.nodes.get(node?)?.world);
        let f = self.last_frame.as_ref();
        Some(match semantic {
            Semantic::WorldTransform => world()?.to_cols_array().to_vec(),
            Semantic::NormalMatrix => Mat3::from_mat4(world()?)
                .inverse()
                .transpose()
                .to_cols_array()
                .to_vec(),
            Semantic::ShadowMap | Semantic::EnvMap => return None,
            Semantic::ViewProjTransform => f?.view_proj.to_cols_array().to_vec(),
            Semantic::InvViewProjTransform => f?.inv_view_proj.to_cols_array().to_vec(),
            Semantic::LightCameraTransform => f?.light_camera.to_cols_array().to_vec(),
            Semantic::EyePos => f?.eye.to_array().to_vec(),
            Semantic::LightDir => f?.to_light.to_array().to_vec(),
            Semantic::LightColor => f?.light_color.to_array().to_vec(),
            Semantic::LightIntensity => vec![f?.light_intensity],
            Semantic::Time => vec![f?.time],
            Semantic::Resolution => f?.resolution.to_vec(),
            Semantic::Frame => vec![f?.frame as f32],
            Semantic::Mouse => f?.mouse.to_vec(),
        })
    }

    /// What a draw of `node` in pass `index` was given in the last frame:
    /// each numeric uniform by its GLSL name (semantic ones as fed, user
    /// ones from their constant or the node's material) and each sampler's
    /// texture. The pixel probe runs the shaders on these.
    pub fn draw_inputs(&self, index: usize, node: usize) -> DrawInputs<'_> {
        let mut out = DrawInputs::default();
        let Some(pass) = self.passes.get(index) else {
            return out;
        };
        let material = self
            .gpu
            .draws
            .iter()
            .find(|d| d.0 == node)
            .and_then(|d| self.gpu.materials.get(d.2));
        for (semantic, _, unit) in &pass.program.table.semantic {
            let name = semantic.name().to_string();
            if unit.is_some() {
                let texture: &Texture = match semantic {
                    Semantic::ShadowMap => match &self.shadow_map {
                        Some(map) => map.depth_texture(),
                        None => &self.gpu.defaults.lit_shadow,
                    },
                    _ => &self.env,
                };
                out.textures.push((name, texture));
            } else if let Some(v) = self.fed_value(*semantic, Some(node)) {
                out.values.push((name, v));
            }
        }
        for (u, source) in pass.program.table.user.iter().zip(&pass.sources) {
            match source {
                Source::Constant(v) => out.values.push((u.name.clone(), v.components.clone())),
                Source::Material(name) => {
                    if let Some(v) = material.and_then(|m| m.value(name)) {
                        out.values.push((u.name.clone(), v.to_vec()));
                    }
                }
                Source::Texture(slot) => {
                    let texture = material
                        .and_then(|m| m.texture(*slot))
                        .unwrap_or_else(|| self.gpu.defaults.for_slot(*slot));
                    out.textures.push((u.name.clone(), texture));
                }
                Source::Unset => {
                    if u.unit.is_some() {
                        out.textures
                            .push((u.name.clone(), &self.gpu.defaults.white));
                    }
                }
            }
        }
        out
    }

    /// Draws every object once with `program` (already current) into
    /// `target`, with the forward pass's state (depth test, back faces
    /// culled) and a cleared target; `before_draw` sets what a draw of a
    /// node needs (the probe's id pass sets its uniforms there).
    pub fn draw_objects_with(
        &mut self,
        target: &Framebuffer,
        mut before_draw: impl FnMut(&Renderer, usize),
    ) {
        self.state.bind_framebuffer(Some(target));
        self.state
            .viewport(0, 0, target.width() as i32, target.height() as i32);
        self.state.set_scissor(None);
        self.state.set_depth_test(true);
        self.state.set_depth_write(true);
        self.state.set_cull(Some(Face::Back));
        self.state.clear_color(0.0, 0.0, 0.0, 0.0);
        self.state.clear(true, true);
        // Whatever program the state cache believes current is not.
        self.state.invalidate();
        let draws = self.gpu.draws.clone();
        for (node, geometry, _) in draws {
            before_draw(self, node);
            if let Some(mesh) = self.gpu.meshes.get(geometry) {
                mesh.draw(&mut self.state);
            }
        }
        self.state.invalidate();
    }

    /// The index of the last pass that draws the scene's objects.
    pub fn object_pass(&self) -> Option<usize> {
        self.passes
            .iter()
            .rposition(|p| p.kind == PassKind::Forward)
    }

    /// The scene's world-space bounds.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The light camera of the shadow pass, fitted to the scene.
    pub fn light_camera(&self) -> Mat4 {
        self.light.shadow_view_projection(&self.bounds)
    }

    /// Draws one frame into `target` (the default framebuffer when `None`).
    pub fn render(&mut self, target: Option<&Framebuffer>, width: u32, height: u32) {
        self.render_viewport(target, [0, 0, width as i32, height as i32]);
    }

    /// Draws one frame into a rectangle `[x, y, width, height]` of `target`
    /// (GL's convention: y up from the bottom); the rest is left alone.
    pub fn render_viewport(&mut self, target: Option<&Framebuffer>, rect: [i32; 4]) {
        self.render_clipped(target, rect, rect);
    }

    /// Draws one frame framed for `rect` but only inside `clip` (both
    /// `[x, y, width, height]`, y up): one side of a wipe comparison.
    pub fn render_clipped(&mut self, target: Option<&Framebuffer>, rect: [i32; 4], clip: [i32; 4]) {
        let [x, y, width, height] = rect;
        let (width, height) = (width.max(1) as u32, height.max(1) as u32);
        let aspect = width as f32 / height as f32;
        let view_proj = self.camera.view_projection(aspect);
        let (time, frame) = self.clock();
        let frame_values = FrameValues {
            view_proj,
            inv_view_proj: view_proj.inverse(),
            eye: self.camera.eye(),
            to_light: self.light.to_light(),
            light_color: self.light.color,
            light_intensity: self.light.intensity,
            light_camera: self.light_camera(),
            time,
            resolution: [width as f32, height as f32],
            frame,
            mouse: self.mouse,
        };
        self.last_frame = Some(frame_values);

        self.state.bind_framebuffer(target);
        self.state.viewport(x, y, width as i32, height as i32);
        self.state.set_depth_write(true);
        self.state.clear_color(0.05, 0.05, 0.06, 1.0);
        // Clear and draw only inside the clip: a window shares its
        // framebuffer with the UI, a wipe with the other side.
        self.state.set_scissor(Some(clip));
        self.state.clear(true, true);

        for index in 0..self.passes.len() {
            self.begin_timer(index);
            match self.passes[index].kind {
                PassKind::Shadow => {
                    let Some(map) = self.shadow_map.take() else {
                        continue;
                    };
                    // The whole map, whatever the view's clip.
                    self.state.set_scissor(None);
                    self.state.bind_framebuffer(Some(&map));
                    self.state
                        .viewport(0, 0, map.width() as i32, map.height() as i32);
                    self.state.set_depth_test(true);
                    self.state.set_depth_write(true);
                    self.state.clear(false, true);
                    // Back faces into the map: lit front faces then sit a
                    // whole object's thickness in front of the stored depth,
                    // and one-sided receivers (a ground plane) cannot shadow
                    // themselves; the slope-scaled bias covers the rest.
                    self.state
                        .set_cull(self.shadow_cull_front.then_some(Face::Front));
                    self.draw_objects(index, &frame_values);
                    self.shadow_map = Some(map);
                    self.state.bind_framebuffer(target);
                    self.state.viewport(x, y, width as i32, height as i32);
                    self.state.set_scissor(Some(clip));
                }
                PassKind::Sky => {
                    self.state.set_depth_test(false);
                    self.state.set_depth_write(false);
                    self.state.set_cull(None);
                    self.begin_pass(index, &frame_values);
                    self.fullscreen.draw(&mut self.state);
                }
                PassKind::Forward => {
                    self.state.set_depth_test(true);
                    self.state.set_depth_write(true);
                    self.state.set_cull(Some(Face::Back));
                    self.draw_objects(index, &frame_values);
                }
            }
            if let Some(t) = &mut self.passes[index].timer {
                t.end();
            }
        }
        self.state.set_scissor(None);
        self.frame += 1;
    }

    /// Uses the pass's program and sets its pass-wide uniforms.
    fn begin_pass(&mut self, index: usize, f: &FrameValues) {
        let gl = self.gl.clone();
        let pass = &self.passes[index];
        self.state.use_program(Some(&pass.program.program));
        let blocks = &pass.program.blocks;
        for (semantic, slot, unit) in &pass.program.table.semantic {
            let location = match slot {
                Slot::Location(location) => location,
                Slot::Block(_) => {
                    // An exported program's block: the same values, as bytes.
                    if let Some((type_name, value)) = semantic_value(*semantic, f) {
                        // SAFETY: the program is current.
                        unsafe { value.apply(&gl, type_name, slot, blocks) };
                    }
                    continue;
                }
            };
            let loc = Some(location);
            // SAFETY: the program is current; values match the declared types.
            unsafe {
                match semantic {
                    Semantic::ViewProjTransform => {
                        gl.uniform_matrix_4_f32_slice(loc, false, &f.view_proj.to_cols_array())
                    }
                    Semantic::InvViewProjTransform => {
                        gl.uniform_matrix_4_f32_slice(loc, false, &f.inv_view_proj.to_cols_array())
                    }
                    Semantic::LightCameraTransform => {
                        gl.uniform_matrix_4_f32_slice(loc, false, &f.light_camera.to_cols_array())
                    }
                    Semantic::EyePos => gl.uniform_3_f32_slice(loc, &f.eye.to_array()),
                    Semantic::LightDir => gl.uniform_3_f32_slice(loc, &f.to_light.to_array()),
                    Semantic::LightColor => gl.uniform_3_f32_slice(loc, &f.light_color.to_array()),
                    Semantic::LightIntensity => gl.uniform_1_f32(loc, f.light_intensity),
                    Semantic::Time => gl.uniform_1_f32(loc, f.time),
                    Semantic::Resolution => gl.uniform_2_f32_slice(loc, &f.resolution),
                    Semantic::Frame => gl.uniform_1_i32(loc, f.frame as i32),
                    Semantic::Mouse => gl.uniform_4_f32_slice(loc, &f.mouse),
                    Semantic::ShadowMap | Semantic::EnvMap => {}
                    Semantic::WorldTransform | Semantic::NormalMatrix => {}
                }
            }
            if let Some(unit) = unit {
                let texture = match semantic {
                    Semantic::ShadowMap => match &self.shadow_map {
                        Some(map) => map.depth_texture(),
                        None => &self.gpu.defaults.lit_shadow,
                    },
                    _ => &self.env,
                };
                self.state.bind_texture(*unit, texture);
            }
        }
        for (u, source) in pass.program.table.user.iter().zip(&pass.sources) {
            match source {
                // SAFETY: the program is current.
                Source::Constant(v) => unsafe { v.apply(&gl, u.type_name, &u.location, blocks) },
                Source::Unset => {
                    if let Some(unit) = u.unit {
                        self.state.bind_texture(unit, &self.gpu.defaults.white);
                    }
                }
                Source::Material(_) | Source::Texture(_) => {}
            }
        }
        // SAFETY: the context is current.
        unsafe { crate::render::semantic::bind_blocks(&pass.program.blocks, &gl) };
    }

    fn draw_objects(&mut self, index: usize, f: &FrameValues) {
        self.begin_pass(index, f);
        let gl = self.gl.clone();
        let pass = &self.passes[index];
        let world_loc = pass
            .program
            .table
            .semantic
            .iter()
            .find(|s| s.0 == Semantic::WorldTransform)
            .map(|s| &s.1);
        let normal_loc = pass
            .program
            .table
            .semantic
            .iter()
            .find(|s| s.0 == Semantic::NormalMatrix)
            .map(|s| &s.1);
        let blocks = &pass.program.blocks;
        let mut last_material = usize::MAX;
        for &(node, geometry, material) in &self.gpu.draws {
            let world = self.loaded.scene.nodes[node].world;
            // SAFETY: the program is current.
            unsafe {
                match world_loc {
                    Some(Slot::Location(loc)) => {
                        gl.uniform_matrix_4_f32_slice(Some(loc), false, &world.to_cols_array())
                    }
                    Some(slot) => {
                        UniformValue::new(world.to_cols_array()).apply(&gl, "mat4", slot, blocks)
                    }
                    None => {}
                }
                if let Some(slot) = normal_loc {
                    let normal = Mat3::from_mat4(world).inverse().transpose();
                    match slot {
                        Slot::Location(loc) => {
                            gl.uniform_matrix_3_f32_slice(Some(loc), false, &normal.to_cols_array())
                        }
                        _ => UniformValue::new(normal.to_cols_array())
                            .apply(&gl, "mat3", slot, blocks),
                    }
                }
            }
            if material != last_material {
                let m = &self.gpu.materials[material];
                for (u, source) in pass.program.table.user.iter().zip(&pass.sources) {
                    match source {
                        Source::Material(name) => {
                            if let Some(values) = m.value(name)
                                && let Ok(v) = UniformValue::for_type(u.type_name, u.size, values)
                            {
                                // SAFETY: the program is current.
                                unsafe { v.apply(&gl, u.type_name, &u.location, blocks) };
                            }
                        }
                        Source::Texture(slot) => {
                            if let Some(unit) = u.unit {
                                let t = m
                                    .texture(*slot)
                                    .unwrap_or_else(|| self.gpu.defaults.for_slot(*slot));
                                self.state.bind_texture(unit, t);
                            }
                        }
                        _ => {}
                    }
                }
                last_material = material;
            }
            // SAFETY: the context is current.
            unsafe { crate::render::semantic::bind_blocks(&pass.program.blocks, &gl) };
            self.gpu.meshes[geometry].draw(&mut self.state);
        }
    }

    /// Every user uniform of every pass with its current constant value, for
    /// the CLI's `--set` help and the UI.
    pub fn programs(&self) -> impl Iterator<Item = (PassKind, &PassProgram)> {
        self.passes.iter().map(|p| (p.kind, &p.program))
    }

    /// Number of draws per forward pass (for benchmarks).
    pub fn draw_count(&self) -> usize {
        self.gpu.draws.len()
    }

    /// The files every program was built from.
    pub fn shader_files(&self) -> Vec<&Path> {
        self.passes
            .iter()
            .flat_map(|p| p.program.files.iter().map(|f| f.as_path()))
            .collect()
    }
}

/// Material uniform names a program may declare (docs/UNIFORMS.md).
pub const MATERIAL_UNIFORMS: &[&str] = &[
    "ambientColor",
    "diffuseColor",
    "specularColor",
    "shininess",
    "albedo",
    "metallic",
    "roughness",
    "ao",
    "emissive",
];

/// The material-fed uniforms that are a lighting model's surface colour.
pub const COLOUR_UNIFORMS: &[&str] = &["albedo", "diffuseColor"];

/// The preset key (`[materials.NAME]`) of a material-fed uniform:
/// `diffuseColor` is `diffuse`, `metallic` is `metallic`.
/// A pass-wide semantic value as numbers, with the type it is declared as.
fn semantic_value(s: Semantic, f: &FrameValues) -> Option<(&'static str, UniformValue)> {
    let v = |type_name, c: &[f32]| Some((type_name, UniformValue::new(c.to_vec())));
    match s {
        Semantic::ViewProjTransform => v("mat4", &f.view_proj.to_cols_array()),
        Semantic::InvViewProjTransform => v("mat4", &f.inv_view_proj.to_cols_array()),
        Semantic::LightCameraTransform => v("mat4", &f.light_camera.to_cols_array()),
        Semantic::EyePos => v("vec3", &f.eye.to_array()),
        Semantic::LightDir => v("vec3", &f.to_light.to_array()),
        Semantic::LightColor => v("vec3", &f.light_color.to_array()),
        Semantic::LightIntensity => v("float", &[f.light_intensity]),
        Semantic::Time => v("float", &[f.time]),
        Semantic::Resolution => v("vec2", &f.resolution),
        Semantic::Frame => v("int", &[f.frame as f32]),
        Semantic::Mouse => v("vec4", &f.mouse),
        Semantic::ShadowMap | Semantic::EnvMap => None,
        Semantic::WorldTransform | Semantic::NormalMatrix => None,
    }
}

pub fn material_key(uniform: &str) -> Option<&'static str> {
    Some(match uniform {
        "ambientColor" => "ambient",
        "diffuseColor" => "diffuse",
        "specularColor" => "specular",
        "shininess" => "shininess",
        "albedo" => "albedo",
        "metallic" => "metallic",
        "roughness" => "roughness",
        "ao" => "ao",
        "emissive" => "emissive",
        _ => return None,
    })
}

/// The uniform a material's preset key feeds; the inverse of [`material_key`].
pub fn material_uniform(key: &str) -> Option<&'static str> {
    MATERIAL_UNIFORMS
        .iter()
        .copied()
        .find(|u| material_key(u) == Some(key))
}

#[derive(Debug, Clone, Copy)]
struct FrameValues {
    view_proj: Mat4,
    inv_view_proj: Mat4,
    eye: Vec3,
    to_light: Vec3,
    light_color: Vec3,
    light_intensity: f32,
    light_camera: Mat4,
    time: f32,
    resolution: [f32; 2],
    frame: u64,
    mouse: [f32; 4],
}

/// Uploads an equirect map: RGBA32F (so the CPU reference samples the same
/// numbers), mipmapped for rough reflections, repeating around and clamped
/// at the poles.
pub fn upload_env(gl: &Rc<glow::Context>, img: &EnvImage) -> Result<Texture, RenderError> {
    let rgba: Vec<f32> = img
        .rgb
        .chunks_exact(3)
        .flat_map(|c| [c[0], c[1], c[2], 1.0])
        .collect();
    let texture = Texture::new_2d(
        gl,
        img.width,
        img.height,
        TextureFormat::Rgba32F,
        Some(TextureData::F32(&rgba)),
        TextureOptions {
            mipmaps: true,
            wrap: Wrap::Repeat,
            ..TextureOptions::default()
        },
    )?;
    // SAFETY: a plain parameter change on a live texture; the binding is restored.
    unsafe {
        let previous = gl.get_parameter_i32(glow::TEXTURE_BINDING_2D);
        gl.bind_texture(glow::TEXTURE_2D, Some(texture.raw()));
        gl.tex_parameter_i32(
            glow::TEXTURE_2D,
            glow::TEXTURE_WRAP_T,
            glow::CLAMP_TO_EDGE as i32,
        );
        let previous = std::num::NonZeroU32::new(previous as u32).map(glow::NativeTexture);
        gl.bind_texture(glow::TEXTURE_2D, previous);
    }
    Ok(texture)
}

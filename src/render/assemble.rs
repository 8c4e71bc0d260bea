//! The two stages of a load, as in the origin: [`load_scene`] builds the
//! CPU scene (meshes, materials, nodes, decoded images) and may run off the
//! GL thread; [`GpuScene::assemble`] uploads it on the GL thread.

use std::collections::{BTreeMap, HashMap};
use std::rc::Rc;

use glam::Vec3;

use crate::gl::{
    Buffer, BufferKind, GlError, IndexType, Texture, TextureData, TextureFormat, TextureOptions,
    Usage, VertexArray, VertexFormat, as_bytes,
};
use crate::preset::{self, Preset, Shape};
use crate::scene::loader::{self, DecodedImage, LoadError, PixelData};
use crate::scene::material::{Material, TextureRef, TextureSlot};
use crate::scene::mesh::{self, MeshData};
use crate::scene::storage::{SceneStorage, Transform};

/// Stage one's output: everything the GPU needs, nothing GL.
#[derive(Clone)]
pub struct LoadedScene {
    pub scene: SceneStorage,
    pub images: BTreeMap<TextureRef, DecodedImage>,
    pub warnings: Vec<String>,
}

/// Builds the preset's scene on the CPU: one node per object (a model's own
/// nodes hang under it), one geometry per distinct shape, one material per
/// preset material, and every texture file decoded.
pub fn load_scene(preset: &Preset) -> Result<LoadedScene, LoadError> {
    let mut scene = SceneStorage::new();
    let mut images = BTreeMap::new();
    let mut warnings = Vec::new();
    let mut material_index: HashMap<String, usize> = HashMap::new();
    let mut shape_index: HashMap<String, usize> = HashMap::new();

    let mut material_for = |scene: &mut SceneStorage, name: Option<&str>| -> usize {
        let key = name.unwrap_or("").to_string();
        if let Some(&i) = material_index.get(&key) {
            return i;
        }
        let m = match name.and_then(|n| preset.materials.get(n)) {
            Some(m) => m.clone(),
            None => preset::Material::DEFAULT,
        };
        scene.materials.push(scene_material(&key, &m));
        let i = scene.materials.len() - 1;
        material_index.insert(key, i);
        i
    };

    for (i, object) in preset.objects.iter().enumerate() {
        let name = object
            .name
            .clone()
            .unwrap_or_else(|| format!("object[{i}]"));
        let local = Transform {
            translation: object.position,
            rotation_euler_deg: object.rotation,
            scale: object.scale,
        };
        match &object.shape {
            Shape::Model { path } => {
                let model = loader::load_model(path, &mut |_| {})?;
                warnings.extend(model.warnings.iter().cloned());
                images.extend(model.textures);
                let root = scene.add_node(name, None, local, None, None);
                let override_material = object
                    .material
                    .as_deref()
                    .map(|m| material_for(&mut scene, Some(m)));
                // `root` was just added, so the merge cannot miss its parent.
                let Ok(offsets) = scene.merge(model.scene, Some(root)) else {
                    continue;
                };
                if let Some(m) = override_material {
                    for n in &mut scene.nodes[offsets.node..] {
                        if n.geometry.is_some() {
                            n.material = Some(m);
                        }
                    }
                }
            }
            shape => {
                let key = format!("{shape:?}");
                let geometry = *shape_index.entry(key).or_insert_with(|| {
                    scene.geometries.push(shape_mesh(shape));
                    scene.geometries.len() - 1
                });
                let material = material_for(&mut scene, object.material.as_deref());
                scene.add_node(name, None, local, Some(geometry), Some(material));
            }
        }
    }
    for m in &scene.materials {
        for slot in TextureSlot::ALL {
            if let Some(r) = m.textures.get(slot) {
                if images.contains_key(r) {
                    continue;
                }
                match loader::decode_image(&r.path, r.srgb) {
                    Ok(img) => {
                        images.insert(r.clone(), img);
                    }
                    // The default texel stands in; the picture keeps going.
                    Err(e) => warnings.push(e.to_string()),
                }
            }
        }
    }
    scene.update_world_transforms();
    Ok(LoadedScene {
        scene,
        images,
        warnings,
    })
}

fn shape_mesh(shape: &Shape) -> MeshData {
    match *shape {
        Shape::Sphere {
            radius,
            segments,
            rings,
        } => mesh::uv_sphere(radius, segments, rings),
        Shape::Plane { size } => mesh::plane(size, size, 1),
        Shape::Cube => mesh::cube(1.0),
        Shape::Model { .. } => unreachable!("models are loaded, not generated"),
    }
}

/// A preset material as the scene's: colour maps are sRGB, data maps linear.
fn scene_material(name: &str, m: &preset::Material) -> Material {
    let tex = |p: &Option<std::path::PathBuf>, srgb: bool| {
        p.as_ref().map(|path| TextureRef {
            path: path.clone(),
            srgb,
        })
    };
    let mut out = Material {
        name: name.to_string(),
        ambient: m.ambient,
        diffuse: m.diffuse,
        specular: m.specular,
        shininess: m.shininess,
        albedo: m.albedo,
        metallic: m.metallic,
        roughness: m.roughness,
        ao: m.ao,
        emissive: m.emissive,
        ..Material::default()
    };
    out.textures.diffuse = tex(&m.diffuse_map, true);
    out.textures.specular = tex(&m.specular_map, true);
    out.textures.emissive = tex(&m.emissive_map, true);
    out.textures.normal = tex(&m.normal_map, false);
    out.textures.metallic = tex(&m.metallic_map, false);
    out.textures.roughness = tex(&m.roughness_map, false);
    out.textures.ao = tex(&m.ao_map, false);
    out
}

/// The scene on the GPU: one vertex array per geometry, textures per
/// material slot (the 1×1 defaults where a map is missing), and the draws.
pub struct GpuScene {
    pub meshes: Vec<VertexArray>,
    pub materials: Vec<GpuMaterial>,
    /// (node, geometry, material) for every node that draws, sorted by
    /// material then geometry so a pass changes state as little as possible.
    pub draws: Vec<(usize, usize, usize)>,
    pub defaults: DefaultTextures,
}

/// One material's numbers and textures, by the uniform names shaders use.
pub struct GpuMaterial {
    pub values: Vec<(&'static str, Vec<f32>)>,
    pub textures: Vec<(TextureSlot, Rc<Texture>)>,
}

impl GpuMaterial {
    pub fn value(&self, uniform: &str) -> Option<&[f32]> {
        self.values
            .iter()
            .find(|(n, _)| *n == uniform)
            .map(|(_, v)| v.as_slice())
    }

    pub fn texture(&self, slot: TextureSlot) -> Option<&Rc<Texture>> {
        self.textures
            .iter()
            .find(|(s, _)| *s == slot)
            .map(|(_, t)| t)
    }
}

/// The 1×1 stand-ins, so one shader serves every material.
pub struct DefaultTextures {
    pub white: Rc<Texture>,
    pub flat_normal: Rc<Texture>,
    pub black: Rc<Texture>,
    /// Depth 1.0 with compare mode: every lookup is lit.
    pub lit_shadow: Rc<Texture>,
    /// A black environment: no light from it.
    pub black_env: Rc<Texture>,
}

impl DefaultTextures {
    pub fn new(gl: &Rc<glow::Context>) -> Result<DefaultTextures, GlError> {
        let solid = |rgba: [u8; 4]| Texture::solid(gl, rgba, false).map(Rc::new);
        let lit_shadow = Texture::new_2d(
            gl,
            1,
            1,
            TextureFormat::Depth32F,
            Some(TextureData::F32(&[1.0])),
            TextureOptions {
                compare: true,
                ..TextureOptions::default()
            },
        )?;
        let black_env = Texture::new_2d(
            gl,
            1,
            1,
            TextureFormat::Rgba32F,
            Some(TextureData::F32(&[0.0, 0.0, 0.0, 1.0])),
            TextureOptions::default(),
        )?;
        Ok(DefaultTextures {
            white: solid(TextureSlot::Diffuse.default_texel())?,
            flat_normal: solid(TextureSlot::Normal.default_texel())?,
            black: solid(TextureSlot::Emissive.default_texel())?,
            lit_shadow: Rc::new(lit_shadow),
            black_env: Rc::new(black_env),
        })
    }

    pub fn for_slot(&self, slot: TextureSlot) -> &Rc<Texture> {
        match slot {
            TextureSlot::Normal => &self.flat_normal,
            TextureSlot::Emissive => &self.black,
            _ => &self.white,
        }
    }
}

/// The interleaved layout of `MeshData::interleaved`: locations 0–4.
pub fn mesh_vertex_format() -> VertexFormat {
    VertexFormat::interleaved(&[(0, 3), (1, 3), (2, 3), (3, 3), (4, 2)])
}

/// Uploads one mesh.
pub fn upload_mesh(gl: &Rc<glow::Context>, mesh: &MeshData) -> Result<VertexArray, GlError> {
    let vertices = mesh.interleaved();
    let vbo = Buffer::new(gl, BufferKind::Vertex, Usage::Static, as_bytes(&vertices))?;
    let indices = if mesh.indices.is_empty() {
        None
    } else {
        let ibo = Buffer::new(
            gl,
            BufferKind::Index,
            Usage::Static,
            as_bytes(&mesh.indices),
        )?;
        Some((ibo, IndexType::U32, mesh.indices.len() as u32))
    };
    VertexArray::new(
        gl,
        vbo,
        indices,
        &mesh_vertex_format(),
        mesh.vertex_count() as u32,
    )
}

/// Uploads a decoded image: 8-bit images as RGBA8 (sRGB where colour),
/// HDR as RGB32F; mipmapped.
pub fn upload_image(gl: &Rc<glow::Context>, img: &DecodedImage) -> Result<Texture, GlError> {
    let options = TextureOptions {
        mipmaps: true,
        ..TextureOptions::default()
    };
    match &img.pixels {
        PixelData::Rgba8(p) => Texture::new_2d(
            gl,
            img.width,
            img.height,
            if img.srgb {
                TextureFormat::Rgba8Srgb
            } else {
                TextureFormat::Rgba8
            },
            Some(TextureData::U8(p)),
            options,
        ),
        PixelData::RgbF32(p) => Texture::new_2d(
            gl,
            img.width,
            img.height,
            TextureFormat::Rgb32F,
            Some(TextureData::F32(p)),
            options,
        ),
    }
}

impl GpuScene {
    /// Stage two: uploads on the GL thread.
    pub fn assemble(gl: &Rc<glow::Context>, loaded: &LoadedScene) -> Result<GpuScene, GlError> {
        let defaults = DefaultTextures::new(gl)?;
        let meshes = loaded
            .scene
            .geometries
            .iter()
            .map(|m| upload_mesh(gl, m))
            .collect::<Result<Vec<_>, _>>()?;
        let mut uploaded: HashMap<&TextureRef, Rc<Texture>> = HashMap::new();
        for (r, img) in &loaded.images {
            uploaded.insert(r, Rc::new(upload_image(gl, img)?));
        }
        let mut materials: Vec<GpuMaterial> = loaded
            .scene
            .materials
            .iter()
            .map(|m| gpu_material(m, &uploaded))
            .collect();
        // Nodes without a material draw with the default one, at the end.
        materials.push(gpu_material(&Material::default(), &uploaded));
        let default_material = materials.len() - 1;
        let mut draws: Vec<(usize, usize, usize)> = loaded
            .scene
            .nodes
            .iter()
            .enumerate()
            .filter_map(|(i, n)| {
                n.geometry
                    .map(|g| (i, g, n.material.unwrap_or(default_material)))
            })
            .collect();
        draws.sort_by_key(|&(node, g, m)| (m, g, node));
        Ok(GpuScene {
            meshes,
            materials,
            draws,
            defaults,
        })
    }
}

fn gpu_material(m: &Material, uploaded: &HashMap<&TextureRef, Rc<Texture>>) -> GpuMaterial {
    let v3 = |v: Vec3| vec![v.x, v.y, v.z];
    let values = vec![
        ("ambientColor", v3(m.ambient)),
        ("diffuseColor", v3(m.diffuse)),
        ("specularColor", v3(m.specular)),
        ("shininess", vec![m.shininess]),
        ("albedo", v3(m.albedo)),
        ("metallic", vec![m.metallic]),
        ("roughness", vec![m.roughness]),
        ("ao", vec![m.ao]),
        ("emissive", v3(m.emissive)),
    ];
    let textures = TextureSlot::ALL
        .into_iter()
        .filter_map(|slot| {
            let r = m.textures.get(slot)?;
            uploaded.get(r).map(|t| (slot, t.clone()))
        })
        .collect();
    GpuMaterial { values, textures }
}

/// The material slot a sampler uniform reads, by the names docs/UNIFORMS.md lists.
pub fn slot_for_sampler(name: &str) -> Option<TextureSlot> {
    Some(match name {
        "diffuseMap" | "albedoMap" => TextureSlot::Diffuse,
        "specularMap" => TextureSlot::Specular,
        "normalMap" => TextureSlot::Normal,
        "emissiveMap" => TextureSlot::Emissive,
        "metallicMap" => TextureSlot::Metallic,
        "roughnessMap" => TextureSlot::Roughness,
        "aoMap" => TextureSlot::Ao,
        _ => return None,
    })
}

//! From the written preset (`raw`) to the resolved one (`types`): defaults,
//! ranges, cross references, the grid, and paths made absolute.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Component, Path, PathBuf};

use glam::Vec3;
use toml::Spanned;
use toml::de::DeTable;

use super::error::{ErrorKind, PresetError, Seg, key_path, line_col, locate_path, render_path};
use super::raw::{
    EnvKind, Num, RawEnvironment, RawGrid, RawLight, RawMaterial, RawObject, RawPreset, ShapeKind,
    Text, V3,
};
use super::types::{
    Camera, Environment, EnvironmentSource, Grid, GridKind, Light, Material, Object, Pass,
    PassKind, Shadow, Shape, Uniforms, direction_from_angles,
};

/// A file the preset refers to, and where.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FileRef {
    /// Absolute.
    pub path: PathBuf,
    /// As written (or as defaulted), for messages.
    pub written: String,
    pub key: String,
    pub line: usize,
    pub column: usize,
}

/// The parts of a preset `build` produces.
pub(crate) struct Built {
    pub name: String,
    pub description: String,
    pub shader_dir: PathBuf,
    pub passes: Vec<Pass>,
    pub camera: Camera,
    pub light: Light,
    pub environment: Environment,
    pub materials: BTreeMap<String, Material>,
    pub objects: Vec<Object>,
    pub grid: Option<Grid>,
    pub uniforms: Uniforms,
    pub shadow: Shadow,
    pub refs: Vec<FileRef>,
}

/// Where a shader of a pass lives when the pass leaves it out.
const DEFAULT_SHADER_DIR: &str = "../shaders";

/// Camera pitch limit, degrees (as `scene::camera::MAX_PITCH_DEG`).
const MAX_PITCH: f32 = 89.0;
/// Most rows or columns in a grid.
const MAX_GRID: u32 = 32;
/// Most segments or rings of a sphere.
const MAX_TESSELLATION: u32 = 1024;
/// Shadow-map sizes allowed.
const SHADOW_MAP_SIZES: Range<u32> = 16..16385;

pub(crate) struct Ctx<'a> {
    pub file: &'a Path,
    pub text: &'a str,
    pub tree: &'a Spanned<DeTable<'a>>,
    /// Absolute folder that relative paths start from.
    pub base_dir: &'a Path,
    pub refs: Vec<FileRef>,
}

type Result<T> = std::result::Result<T, PresetError>;

impl Ctx<'_> {
    pub fn error_at_span(
        &self,
        path: &[Seg],
        span: Range<usize>,
        kind: ErrorKind,
        msg: impl Into<String>,
    ) -> PresetError {
        PresetError::new(
            self.file,
            render_path(path),
            line_col(self.text, span.start),
            kind,
            msg,
        )
    }

    pub fn error(&self, path: &[Seg], kind: ErrorKind, msg: impl Into<String>) -> PresetError {
        let span = locate_path(self.tree, path);
        self.error_at_span(path, span, kind, msg)
    }

    fn bad(&self, path: &[Seg], msg: impl Into<String>) -> PresetError {
        self.error(path, ErrorKind::BadValue, msg)
    }

    /// Resolves a written path and records it for the file check.
    fn file(&mut self, path: &[Seg], text: &Text) -> Result<PathBuf> {
        let written = text.get_ref();
        if written.trim().is_empty() {
            return Err(self.error_at_span(path, text.span(), ErrorKind::BadValue, "empty path"));
        }
        let resolved = resolve(self.base_dir, Path::new(written));
        let (line, column) = line_col(self.text, text.span().start);
        self.refs.push(FileRef {
            path: resolved.clone(),
            written: written.clone(),
            key: render_path(path),
            line,
            column,
        });
        Ok(resolved)
    }

    fn optional_file(&mut self, path: &[Seg], text: &Option<Text>) -> Result<Option<PathBuf>> {
        text.as_ref().map(|t| self.file(path, t)).transpose()
    }

    /// A file the preset implies (a pass's default shader), located at
    /// `at` (the nearest written key) but reported under `path`.
    fn implied_file(
        &mut self,
        path: &[Seg],
        at: &[Seg],
        dir: &Path,
        shown_dir: &str,
        name: &str,
    ) -> PathBuf {
        let resolved = normalize(&dir.join(name));
        let (line, column) = line_col(self.text, locate_path(self.tree, at).start);
        self.refs.push(FileRef {
            path: resolved.clone(),
            written: format!("{}/{name}", shown_dir.trim_end_matches(['/', '\\'])),
            key: render_path(path),
            line,
            column,
        });
        resolved
    }
}

/// `base/p`, absolute, with `.` and `..` folded lexically.
pub(crate) fn resolve(base: &Path, p: &Path) -> PathBuf {
    normalize(&base.join(p))
}

/// Folds `.` and `..` without touching the file system.
pub(crate) fn normalize(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                let can_pop = matches!(out.components().next_back(), Some(Component::Normal(_)));
                if can_pop {
                    out.pop();
                } else if !matches!(
                    out.components().next_back(),
                    Some(Component::RootDir | Component::Prefix(_))
                ) {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    if out.as_os_str().is_empty() {
        out.push(".");
    }
    out
}

/// An absolute, normalized folder.
pub(crate) fn absolute_dir(dir: &Path) -> PathBuf {
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    normalize(&std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf()))
}

fn v3(v: Option<V3>, default: Vec3) -> Vec3 {
    v.map_or(default, |V3(a)| Vec3::from_array(a))
}

fn num(v: Option<Num>, default: f32) -> f32 {
    v.map_or(default, |Num(n)| n)
}

fn is_glsl_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

impl Ctx<'_> {
    fn check_range(&self, path: &[Seg], value: f32, lo: f32, hi: f32) -> Result<()> {
        if (lo..=hi).contains(&value) {
            Ok(())
        } else {
            Err(self.bad(
                path,
                format!("must be between {lo} and {hi}, found {value}"),
            ))
        }
    }

    fn check_positive(&self, path: &[Seg], value: f32) -> Result<()> {
        if value > 0.0 {
            Ok(())
        } else {
            Err(self.bad(path, format!("must be greater than 0, found {value}")))
        }
    }

    fn check_non_negative(&self, path: &[Seg], value: f32) -> Result<()> {
        if value >= 0.0 {
            Ok(())
        } else {
            Err(self.bad(path, format!("must not be negative, found {value}")))
        }
    }

    fn check_color(&self, path: &[Seg], c: Vec3) -> Result<()> {
        if c.min_element() >= 0.0 {
            Ok(())
        } else {
            Err(self.bad(path, "colour components must not be negative"))
        }
    }

    fn unit(&self, path: &[Seg], v: Vec3) -> Result<Vec3> {
        v.try_normalize()
            .ok_or_else(|| self.bad(path, "must not be the zero vector"))
    }

    fn count(&self, path: &[Seg], v: u32, lo: u32, hi: u32) -> Result<u32> {
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(self.bad(path, format!("must be between {lo} and {hi}, found {v}")))
        }
    }

    fn material_ref(
        &self,
        path: &[Seg],
        name: &Text,
        materials: &BTreeMap<String, RawMaterial>,
    ) -> Result<String> {
        let wanted = name.get_ref();
        if materials.contains_key(wanted) {
            return Ok(wanted.clone());
        }
        let known: Vec<String> = materials.keys().map(|k| format!("\"{k}\"")).collect();
        let msg = if known.is_empty() {
            format!("unknown material \"{wanted}\" (the preset defines no [materials])")
        } else {
            format!(
                "unknown material \"{wanted}\", defined: {}",
                known.join(", ")
            )
        };
        Err(self.error_at_span(
            path,
            name.span(),
            ErrorKind::UnknownMaterial(wanted.clone()),
            msg,
        ))
    }

    pub fn build(&mut self, raw: RawPreset) -> Result<Built> {
        if raw.name.trim().is_empty() {
            return Err(self.bad(&key_path!["name"], "must not be empty"));
        }

        let (shader_dir, shown_dir) = match &raw.shader_dir {
            Some(t) if t.get_ref().trim().is_empty() => {
                return Err(self.error_at_span(
                    &key_path!["shader_dir"],
                    t.span(),
                    ErrorKind::BadValue,
                    "empty path",
                ));
            }
            Some(t) => (
                resolve(self.base_dir, Path::new(t.get_ref())),
                t.get_ref().clone(),
            ),
            None => (
                resolve(self.base_dir, Path::new(DEFAULT_SHADER_DIR)),
                DEFAULT_SHADER_DIR.to_string(),
            ),
        };

        let passes = self.passes(&raw, &shader_dir, &shown_dir)?;
        let camera = self.camera(&raw)?;
        let light = self.light(raw.light.as_ref())?;
        let environment = self.environment(raw.environment.as_ref(), &light)?;

        let mut materials = BTreeMap::new();
        for (name, m) in &raw.materials {
            let built = self.material(name, m, &Material::DEFAULT)?;
            materials.insert(name.clone(), built);
        }

        let mut objects = Vec::with_capacity(raw.object.len());
        for (i, o) in raw.object.iter().enumerate() {
            objects.push(self.object(i, o, &raw.materials)?);
        }

        let grid = match &raw.grid {
            Some(g) => Some(self.grid(g, &raw.materials, &mut materials, &mut objects)?),
            None => None,
        };

        let mut uniforms = Uniforms::new();
        for (name, value) in &raw.uniforms {
            let at = key_path!["uniforms", name.as_str()];
            if !is_glsl_identifier(name) {
                return Err(self.bad(&at, format!("\"{name}\" is not a GLSL identifier")));
            }
            if name.starts_with("gl_") {
                return Err(self.bad(&at, "names starting with gl_ are reserved by GLSL"));
            }
            uniforms.insert(name.clone(), value.clone());
        }

        let shadow = self.shadow(&raw)?;

        Ok(Built {
            name: raw.name,
            description: raw.description.unwrap_or_default(),
            shader_dir,
            passes,
            camera,
            light,
            environment,
            materials,
            objects,
            grid,
            uniforms,
            shadow,
            refs: std::mem::take(&mut self.refs),
        })
    }

    fn passes(&mut self, raw: &RawPreset, dir: &Path, shown_dir: &str) -> Result<Vec<Pass>> {
        if raw.pass.is_empty() {
            return Err(self.bad(&key_path!["pass"], "at least one [[pass]] is required"));
        }
        let mut passes = Vec::with_capacity(raw.pass.len());
        let mut seen_forward = false;
        let mut seen_shadow = false;
        for (i, p) in raw.pass.iter().enumerate() {
            let kind_at = key_path!["pass", i, "kind"];
            match p.kind {
                PassKind::Shadow if seen_shadow => {
                    return Err(self.bad(&kind_at, "only one shadow pass is allowed"));
                }
                PassKind::Shadow if seen_forward => {
                    return Err(self.bad(
                        &kind_at,
                        "the shadow pass must come before the forward passes that sample it",
                    ));
                }
                PassKind::Shadow => seen_shadow = true,
                PassKind::Forward => seen_forward = true,
                PassKind::Sky => {}
            }
            let (default_vert, default_frag) = p.kind.default_shaders();
            let vertex_at = key_path!["pass", i, "vertex"];
            let vertex = match &p.vertex {
                Some(t) => self.file(&vertex_at, t)?,
                None => self.implied_file(
                    &vertex_at,
                    &key_path!["pass", i],
                    dir,
                    shown_dir,
                    default_vert,
                ),
            };
            let fragment_at = key_path!["pass", i, "fragment"];
            let fragment = match (&p.fragment, default_frag) {
                (Some(t), _) => self.file(&fragment_at, t)?,
                (None, Some(name)) => {
                    self.implied_file(&fragment_at, &key_path!["pass", i], dir, shown_dir, name)
                }
                (None, None) => {
                    return Err(self.error(
                        &fragment_at,
                        ErrorKind::MissingKey,
                        format!(
                            "missing key `fragment` (a {} pass has no default fragment shader)",
                            p.kind.as_str()
                        ),
                    ));
                }
            };
            passes.push(Pass {
                kind: p.kind,
                vertex,
                fragment,
            });
        }
        Ok(passes)
    }

    fn camera(&self, raw: &RawPreset) -> Result<Camera> {
        let d = Camera::default();
        let Some(c) = &raw.camera else {
            return Ok(d);
        };
        let camera = Camera {
            target: v3(c.target, d.target),
            distance: num(c.distance, d.distance),
            yaw: num(c.yaw, d.yaw),
            pitch: num(c.pitch, d.pitch),
            fov: num(c.fov, d.fov),
        };
        self.check_positive(&key_path!["camera", "distance"], camera.distance)?;
        self.check_range(
            &key_path!["camera", "pitch"],
            camera.pitch,
            -MAX_PITCH,
            MAX_PITCH,
        )?;
        if !(camera.fov > 0.0 && camera.fov < 180.0) {
            // 179.9999999 is stored as 180: say so, or "found 180" reads as a lie.
            let rounded = if camera.fov == 180.0 {
                " (after rounding to a 32-bit float, as any value within 0.00001 of 180 is)"
            } else {
                ""
            };
            return Err(self.bad(
                &key_path!["camera", "fov"],
                format!(
                    "must be between 0 and 180 degrees (exclusive), found {}{rounded}",
                    camera.fov
                ),
            ));
        }
        Ok(camera)
    }

    fn light(&self, raw: Option<&RawLight>) -> Result<Light> {
        let d = Light::default();
        let Some(l) = raw else {
            return Ok(d);
        };
        let direction = match (l.direction, l.azimuth.is_some() || l.elevation.is_some()) {
            (Some(_), true) => {
                let which = if l.azimuth.is_some() {
                    "azimuth"
                } else {
                    "elevation"
                };
                return Err(self.bad(
                    &key_path!["light", which],
                    "give either `direction` or `azimuth`/`elevation`, not both",
                ));
            }
            (Some(V3(dir)), false) => {
                self.unit(&key_path!["light", "direction"], Vec3::from_array(dir))?
            }
            (None, true) => {
                let elevation = num(l.elevation, DEFAULT_ELEVATION);
                self.check_range(&key_path!["light", "elevation"], elevation, -90.0, 90.0)?;
                -direction_from_angles(num(l.azimuth, DEFAULT_AZIMUTH), elevation)
            }
            (None, false) => d.direction,
        };
        let light = Light {
            direction,
            color: v3(l.color, d.color),
            intensity: num(l.intensity, d.intensity),
        };
        self.check_color(&key_path!["light", "color"], light.color)?;
        self.check_non_negative(&key_path!["light", "intensity"], light.intensity)?;
        Ok(light)
    }

    fn environment(&mut self, raw: Option<&RawEnvironment>, light: &Light) -> Result<Environment> {
        let procedural = EnvironmentSource::Procedural {
            sun_direction: light.to_light(),
        };
        let Some(e) = raw else {
            return Ok(Environment {
                source: procedural,
                intensity: 1.0,
            });
        };
        let source = match e.kind.unwrap_or(EnvKind::Procedural) {
            EnvKind::Procedural => {
                if e.path.is_some() {
                    return Err(self.bad(
                        &key_path!["environment", "path"],
                        "`path` is only for kind = \"file\"",
                    ));
                }
                match e.sun_direction {
                    Some(V3(s)) => EnvironmentSource::Procedural {
                        sun_direction: self.unit(
                            &key_path!["environment", "sun_direction"],
                            Vec3::from_array(s),
                        )?,
                    },
                    None => procedural,
                }
            }
            EnvKind::File => {
                if e.sun_direction.is_some() {
                    return Err(self.bad(
                        &key_path!["environment", "sun_direction"],
                        "`sun_direction` is only for kind = \"procedural\"",
                    ));
                }
                let Some(p) = &e.path else {
                    return Err(self.error(
                        &key_path!["environment", "path"],
                        ErrorKind::MissingKey,
                        "missing key `path` (kind = \"file\" needs an image)",
                    ));
                };
                EnvironmentSource::File {
                    path: self.file(&key_path!["environment", "path"], p)?,
                }
            }
        };
        let intensity = num(e.intensity, 1.0);
        self.check_non_negative(&key_path!["environment", "intensity"], intensity)?;
        Ok(Environment { source, intensity })
    }

    /// `[materials.NAME]`: the keys it gives over `d` (the defaults, or a
    /// grid cell's material).
    fn material(&mut self, name: &str, m: &RawMaterial, d: &Material) -> Result<Material> {
        let at = |key: &str| key_path!["materials", name, key];
        let file = |this: &mut Self, key: &str, raw: &Option<Text>, base: &Option<PathBuf>| {
            Ok::<_, PresetError>(this.optional_file(&at(key), raw)?.or_else(|| base.clone()))
        };
        let out = Material {
            ambient: v3(m.ambient, d.ambient),
            diffuse: v3(m.diffuse, d.diffuse),
            specular: v3(m.specular, d.specular),
            shininess: num(m.shininess, d.shininess),
            albedo: v3(m.albedo, d.albedo),
            metallic: num(m.metallic, d.metallic),
            roughness: num(m.roughness, d.roughness),
            ao: num(m.ao, d.ao),
            emissive: v3(m.emissive, d.emissive),
            diffuse_map: file(self, "diffuse_map", &m.diffuse_map, &d.diffuse_map)?,
            specular_map: file(self, "specular_map", &m.specular_map, &d.specular_map)?,
            normal_map: file(self, "normal_map", &m.normal_map, &d.normal_map)?,
            emissive_map: file(self, "emissive_map", &m.emissive_map, &d.emissive_map)?,
            metallic_map: file(self, "metallic_map", &m.metallic_map, &d.metallic_map)?,
            roughness_map: file(self, "roughness_map", &m.roughness_map, &d.roughness_map)?,
            ao_map: file(self, "ao_map", &m.ao_map, &d.ao_map)?,
        };
        for (key, c) in [
            ("ambient", out.ambient),
            ("diffuse", out.diffuse),
            ("specular", out.specular),
            ("albedo", out.albedo),
            ("emissive", out.emissive),
        ] {
            self.check_color(&at(key), c)?;
        }
        self.check_positive(&at("shininess"), out.shininess)?;
        self.check_range(&at("metallic"), out.metallic, 0.0, 1.0)?;
        self.check_range(&at("roughness"), out.roughness, 0.0, 1.0)?;
        self.check_range(&at("ao"), out.ao, 0.0, 1.0)?;
        Ok(out)
    }

    fn object(
        &mut self,
        i: usize,
        o: &RawObject,
        materials: &BTreeMap<String, RawMaterial>,
    ) -> Result<Object> {
        let at = |key: &str| key_path!["object", i, key];
        let shape = o.shape.as_str();
        let only = |key: &str, for_shape: ShapeKind| {
            format!("`{key}` applies only to shape = \"{}\"", for_shape.as_str())
        };
        let stray: [(&str, bool, ShapeKind); 5] = [
            ("radius", o.radius.is_some(), ShapeKind::Sphere),
            ("segments", o.segments.is_some(), ShapeKind::Sphere),
            ("rings", o.rings.is_some(), ShapeKind::Sphere),
            ("size", o.size.is_some(), ShapeKind::Plane),
            ("model", o.model.is_some(), ShapeKind::Model),
        ];
        for (key, present, for_shape) in stray {
            if present && o.shape != for_shape {
                return Err(self.bad(&at(key), only(key, for_shape)));
            }
        }
        let built_shape = match o.shape {
            ShapeKind::Sphere => {
                let radius = num(o.radius, 1.0);
                self.check_positive(&at("radius"), radius)?;
                Shape::Sphere {
                    radius,
                    segments: self.count(
                        &at("segments"),
                        o.segments.map_or(64, |c| c.0),
                        3,
                        MAX_TESSELLATION,
                    )?,
                    rings: self.count(
                        &at("rings"),
                        o.rings.map_or(32, |c| c.0),
                        2,
                        MAX_TESSELLATION,
                    )?,
                }
            }
            ShapeKind::Plane => {
                let size = num(o.size, 10.0);
                self.check_positive(&at("size"), size)?;
                Shape::Plane { size }
            }
            ShapeKind::Cube => Shape::Cube,
            ShapeKind::Model => match &o.model {
                Some(t) => Shape::Model {
                    path: self.file(&at("model"), t)?,
                },
                None => {
                    return Err(self.error(
                        &at("model"),
                        ErrorKind::MissingKey,
                        format!("missing key `model` (shape = \"{shape}\" needs a mesh file)"),
                    ));
                }
            },
        };
        let material = o
            .material
            .as_ref()
            .map(|m| self.material_ref(&at("material"), m, materials))
            .transpose()?;
        let scale = o.scale.map_or(Vec3::ONE, |s| Vec3::from_array(s.0));
        if scale.x == 0.0 || scale.y == 0.0 || scale.z == 0.0 {
            return Err(self.bad(&at("scale"), "scale components must not be 0"));
        }
        Ok(Object {
            name: o.name.clone(),
            shape: built_shape,
            material,
            position: v3(o.position, Vec3::ZERO),
            rotation: v3(o.rotation, Vec3::ZERO),
            scale,
        })
    }

    fn grid(
        &mut self,
        g: &RawGrid,
        raw_materials: &BTreeMap<String, RawMaterial>,
        materials: &mut BTreeMap<String, Material>,
        objects: &mut Vec<Object>,
    ) -> Result<Grid> {
        let at = |key: &str| key_path!["grid", key];
        let grid = Grid {
            kind: g.kind.unwrap_or(GridKind::PbrSpheres),
            rows: self.count(&at("rows"), g.rows.map_or(7, |c| c.0), 1, MAX_GRID)?,
            cols: self.count(&at("cols"), g.cols.map_or(7, |c| c.0), 1, MAX_GRID)?,
            spacing: num(g.spacing, 2.5),
            radius: num(g.radius, 1.0),
            center: v3(g.center, Vec3::ZERO),
            material: g
                .material
                .as_ref()
                .map(|m| self.material_ref(&at("material"), m, raw_materials))
                .transpose()?,
        };
        self.check_positive(&at("spacing"), grid.spacing)?;
        self.check_positive(&at("radius"), grid.radius)?;
        let base = grid
            .material
            .as_ref()
            .and_then(|m| materials.get(m))
            .cloned()
            .unwrap_or_default();
        match grid.kind {
            GridKind::PbrSpheres => {
                // The chart's layout (metallic by column, roughness by row,
                // row 0 at the top) is the scene module's, used as is.
                for cell in crate::scene::grid::pbr_sphere_grid(grid.rows, grid.cols, grid.spacing)
                {
                    {
                        let (row, col) = (cell.row, cell.col);
                        let name = grid_name(row, col);
                        let mut material = Material {
                            metallic: cell.metallic,
                            roughness: cell.roughness,
                            ..base.clone()
                        };
                        // `[materials."grid[r][c]"]` changes one cell: its
                        // keys over the base material and the chart's ramp.
                        if let Some(raw) = raw_materials.get(&name) {
                            material = self.material(&name, raw, &material)?;
                        }
                        materials.insert(name.clone(), material);
                        let offset = cell.transform.translation;
                        objects.push(Object {
                            name: Some(name.clone()),
                            shape: Shape::Sphere {
                                radius: grid.radius,
                                segments: 64,
                                rings: 32,
                            },
                            material: Some(name),
                            position: grid.center + offset,
                            rotation: Vec3::ZERO,
                            scale: Vec3::ONE,
                        });
                    }
                }
            }
        }
        Ok(grid)
    }

    fn shadow(&self, raw: &RawPreset) -> Result<Shadow> {
        let d = Shadow::default();
        let Some(s) = &raw.shadow else {
            return Ok(d);
        };
        let at = |key: &str| key_path!["shadow", key];
        let shadow = Shadow {
            map_size: s.map_size.map_or(d.map_size, |c| c.0),
            bias_max: num(s.bias_max, d.bias_max),
            bias_min: num(s.bias_min, d.bias_min),
            pcf: s.pcf.unwrap_or(d.pcf),
            cull_front: s.cull_front.unwrap_or(d.cull_front),
        };
        if !SHADOW_MAP_SIZES.contains(&shadow.map_size) {
            return Err(self.bad(
                &at("map_size"),
                format!(
                    "must be between {} and {}, found {}",
                    SHADOW_MAP_SIZES.start,
                    SHADOW_MAP_SIZES.end - 1,
                    shadow.map_size
                ),
            ));
        }
        self.check_non_negative(&at("bias_max"), shadow.bias_max)?;
        self.check_non_negative(&at("bias_min"), shadow.bias_min)?;
        if shadow.bias_min > shadow.bias_max {
            return Err(self.bad(
                &at("bias_min"),
                format!(
                    "must not be greater than bias_max ({}), found {}",
                    shadow.bias_max, shadow.bias_min
                ),
            ));
        }
        Ok(shadow)
    }
}

/// Light angles used when only one of azimuth / elevation is given.
const DEFAULT_AZIMUTH: f32 = 45.0;
const DEFAULT_ELEVATION: f32 = 45.0;

/// The object and material name of the grid sphere at `row`, `col`.
pub(crate) fn grid_name(row: u32, col: u32) -> String {
    format!("grid[{row}][{col}]")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalize_folds_dots_lexically() {
        assert_eq!(
            normalize(Path::new("/a/b/../c/./d")),
            PathBuf::from("/a/c/d")
        );
        assert_eq!(normalize(Path::new("/a/../../b")), PathBuf::from("/b"));
        assert_eq!(normalize(Path::new("../x")), PathBuf::from("../x"));
        assert_eq!(normalize(Path::new("a/..")), PathBuf::from("."));
        assert_eq!(
            resolve(Path::new("/w/presets"), Path::new("../shaders/pbr.frag")),
            PathBuf::from("/w/shaders/pbr.frag")
        );
        // An absolute path in a preset is used as it is.
        assert_eq!(
            resolve(Path::new("/w/presets"), Path::new("/tmp/sky.hdr")),
            PathBuf::from("/tmp/sky.hdr")
        );
    }

    #[test]
    fn absolute_dir_is_absolute() {
        assert!(absolute_dir(Path::new("")).is_absolute());
        assert!(absolute_dir(Path::new("presets")).is_absolute());
    }

    #[test]
    fn glsl_identifiers() {
        assert!(is_glsl_identifier("lightIntensity"));
        assert!(is_glsl_identifier("_x1"));
        assert!(!is_glsl_identifier("1x"));
        assert!(!is_glsl_identifier("a-b"));
        assert!(!is_glsl_identifier(""));
    }
}

//! Presets: TOML files that say what the renderer draws (passes and their
//! programs, scene, materials, environment, light, camera, uniform
//! defaults). The format is in docs/PRESETS.md.
//!
//! [`Preset::load`] reads, parses, validates and checks that every
//! referenced file exists (without reading it). Every mistake is a
//! [`PresetError`] at the preset's file, key path, line and column; nothing
//! here panics on user data.
//!
//! Without the `workbench` feature only [`PresetError`] is here: the errors
//! of `shadelab.toml` (`crate::config`) are of the same kind.

#[cfg(feature = "workbench")]
mod build;
// Some of its helpers serve only the preset format.
#[cfg_attr(
    not(feature = "workbench"),
    allow(dead_code, unused_macros, unused_imports)
)]
pub(crate) mod error;
#[cfg(feature = "workbench")]
mod folder;
#[cfg(feature = "workbench")]
mod raw;
#[cfg(feature = "workbench")]
pub mod save;
#[cfg(feature = "workbench")]
mod types;
#[cfg(feature = "workbench")]
pub use folder::folder_preset;

#[cfg(feature = "workbench")]
use std::collections::BTreeMap;
#[cfg(feature = "workbench")]
use std::path::{Path, PathBuf};

#[cfg(feature = "workbench")]
use toml::de::DeTable;

pub use error::{ErrorKind, PresetError};
#[cfg(feature = "workbench")]
pub use types::{
    Camera, Environment, EnvironmentSource, Grid, GridKind, Light, Material, Object, Pass,
    PassKind, Shadow, Shape, UniformValue, Uniforms, direction_from_angles,
};

#[cfg(feature = "workbench")]
use build::{Ctx, FileRef, absolute_dir};
#[cfg(feature = "workbench")]
use error::{Seg, describe_de_message, line_col, locate_span, render_path};
#[cfg(feature = "workbench")]
use raw::RawPreset;

/// A parsed, validated preset. Paths are absolute; defaults are filled in.
#[cfg(feature = "workbench")]
#[derive(Debug, Clone, PartialEq)]
pub struct Preset {
    pub name: String,
    /// Empty when not given.
    pub description: String,
    /// Absolute path of the preset file when it came from [`Preset::load`].
    pub source: Option<PathBuf>,
    /// The absolute folder relative paths start from (the preset's folder).
    pub base_dir: PathBuf,
    /// Where passes' default shaders are (`shader_dir`, default `../shaders`).
    pub shader_dir: PathBuf,
    /// In drawing order; never empty.
    pub passes: Vec<Pass>,
    pub camera: Camera,
    pub light: Light,
    pub environment: Environment,
    /// By name; includes the grid's generated materials.
    pub materials: BTreeMap<String, Material>,
    /// `[[object]]`s in order, then the grid's spheres (row by row).
    pub objects: Vec<Object>,
    pub grid: Option<Grid>,
    /// Defaults for the programs' uniforms, by uniform name.
    pub uniforms: Uniforms,
    pub shadow: Shadow,
    /// More folders shaders' `#include`s may come from (`--include-root`),
    /// besides [`Preset::include_roots`]' own.
    pub extra_include_roots: Vec<PathBuf>,
    /// The file name used in messages.
    display_file: PathBuf,
    refs: Vec<FileRef>,
}

#[cfg(feature = "workbench")]
impl Preset {
    /// Reads and validates a preset file, checking that every file it
    /// references exists. Relative paths in it start from its folder.
    pub fn load(path: impl AsRef<Path>) -> Result<Preset, PresetError> {
        let preset = Self::load_unchecked(path)?;
        match preset.missing_files().into_iter().next() {
            Some(err) => Err(err),
            None => Ok(preset),
        }
    }

    /// [`Preset::load`] without the check that referenced files exist; see
    /// [`Preset::missing_files`].
    pub fn load_unchecked(path: impl AsRef<Path>) -> Result<Preset, PresetError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| {
            PresetError::new(
                path,
                String::new(),
                (0, 0),
                ErrorKind::Io,
                format!("cannot read: {e}"),
            )
        })?;
        let base = path.parent().unwrap_or(Path::new(""));
        let mut preset = Self::parse_unchecked(&text, path, base)?;
        preset.source = Some(build::normalize(
            &std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()),
        ));
        Ok(preset)
    }

    /// Parses and validates preset text. `file` is only used in messages;
    /// relative paths in the text start from `base_dir`; referenced files
    /// are checked to exist.
    pub fn parse(
        text: &str,
        file: impl AsRef<Path>,
        base_dir: impl AsRef<Path>,
    ) -> Result<Preset, PresetError> {
        let preset = Self::parse_unchecked(text, file, base_dir)?;
        match preset.missing_files().into_iter().next() {
            Some(err) => Err(err),
            None => Ok(preset),
        }
    }

    /// [`Preset::parse`] without the check that referenced files exist.
    pub fn parse_unchecked(
        text: &str,
        file: impl AsRef<Path>,
        base_dir: impl AsRef<Path>,
    ) -> Result<Preset, PresetError> {
        let file = file.as_ref();
        let base_dir = absolute_dir(base_dir.as_ref());
        let (raw, tree) = parse_located::<RawPreset>(text, file)?;
        let mut ctx = Ctx {
            file,
            text,
            tree: &tree,
            base_dir: &base_dir,
            refs: Vec::new(),
        };
        let b = ctx.build(raw)?;
        Ok(Preset {
            name: b.name,
            description: b.description,
            source: None,
            base_dir,
            shader_dir: b.shader_dir,
            passes: b.passes,
            camera: b.camera,
            light: b.light,
            environment: b.environment,
            materials: b.materials,
            objects: b.objects,
            grid: b.grid,
            uniforms: b.uniforms,
            shadow: b.shadow,
            extra_include_roots: Vec::new(),
            display_file: file.to_path_buf(),
            refs: b.refs,
        })
    }

    /// One error for each referenced file that does not exist or is not a
    /// file, in the order the preset mentions them. Nothing is read.
    pub fn missing_files(&self) -> Vec<PresetError> {
        self.refs
            .iter()
            .filter_map(|r| {
                let problem = match std::fs::metadata(&r.path) {
                    Ok(m) if m.is_file() => return None,
                    Ok(_) => "not a file",
                    Err(_) => "file not found",
                };
                Some(PresetError::new(
                    &self.display_file,
                    r.key.clone(),
                    (r.line, r.column),
                    ErrorKind::MissingFile(r.path.clone()),
                    format!("{problem}: {}", r.written),
                ))
            })
            .collect()
    }

    /// Every file the preset uses, absolute, without duplicates: the preset
    /// file itself (when loaded from disk), then shaders, models, textures
    /// and the environment image in the order the preset mentions them.
    /// Shaders' `#include`s are not listed (the shader pipeline knows them).
    pub fn files(&self) -> Vec<PathBuf> {
        let mut out: Vec<PathBuf> = Vec::new();
        for p in self.source.iter().chain(self.refs.iter().map(|r| &r.path)) {
            if !out.contains(p) {
                out.push(p.clone());
            }
        }
        out
    }

    /// The folders shaders' `#include`s may come from besides each shader's
    /// own: the preset's folder, its `shader_dir`, and the extra roots.
    pub fn include_roots(&self) -> Vec<PathBuf> {
        let mut roots = vec![self.base_dir.clone(), self.shader_dir.clone()];
        roots.extend(self.extra_include_roots.iter().cloned());
        roots
    }

    /// The material an object is drawn with ([`Material::DEFAULT`] when it
    /// names none).
    pub fn material_of(&self, object: &Object) -> &Material {
        object
            .material
            .as_ref()
            .and_then(|name| self.materials.get(name))
            .unwrap_or(&types::DEFAULT_MATERIAL)
    }

    /// The first pass of a kind.
    pub fn pass(&self, kind: PassKind) -> Option<&Pass> {
        self.passes.iter().find(|p| p.kind == kind)
    }

    /// Whether the preset renders a shadow map.
    pub fn has_shadows(&self) -> bool {
        self.pass(PassKind::Shadow).is_some()
    }
}

/// A TOML text read into `T`, with the spanned tree its errors (and the
/// caller's own checks) are located by: a syntax error at its line and
/// column, a serde error at the key its span falls in.
#[cfg(feature = "workbench")]
pub(crate) fn parse_located<'t, T: serde::de::DeserializeOwned>(
    text: &'t str,
    file: &Path,
) -> Result<(T, toml::Spanned<DeTable<'t>>), PresetError> {
    let tree = error::parse_tree(text, file)?;
    let value = T::deserialize(toml::de::Deserializer::from(tree.clone()))
        .map_err(|e| de_error(file, text, &tree, &e))?;
    Ok((value, tree))
}

/// A serde error, at the key its span falls in.
#[cfg(feature = "workbench")]
pub(crate) fn de_error(
    file: &Path,
    text: &str,
    tree: &toml::Spanned<DeTable<'_>>,
    e: &toml::de::Error,
) -> PresetError {
    let span = e.span().unwrap_or(0..0);
    let (mut path, found) = locate_span(tree, &span);
    let (kind, mut message, extra) = describe_de_message(e.message(), found);
    if let Some(key) = extra {
        path.push(Seg::Key(key));
    }
    // `[pass]` where `[[pass]]` was meant.
    if kind == ErrorKind::WrongType
        && found == Some("table")
        && let [Seg::Key(k)] = path.as_slice()
        && (k == "pass" || k == "object")
    {
        message.push_str(&format!(" (write [[{k}]] for each {k})"));
    }
    PresetError::new(
        file,
        render_path(&path),
        line_col(text, span.start),
        kind,
        message,
    )
}

#[cfg(all(test, feature = "workbench"))]
mod tests {
    use super::*;

    const MINIMAL: &str = "name = \"t\"\n[[pass]]\nkind = \"forward\"\nfragment = \"f.frag\"\n";

    fn parse(text: &str) -> Result<Preset, PresetError> {
        Preset::parse_unchecked(text, "t.toml", "/w/presets")
    }

    #[test]
    fn minimal_preset_gets_defaults() {
        let p = parse(MINIMAL).unwrap();
        assert_eq!(p.name, "t");
        assert_eq!(p.passes.len(), 1);
        assert_eq!(p.passes[0].vertex, PathBuf::from("/w/shaders/common.vert"));
        assert_eq!(p.passes[0].fragment, PathBuf::from("/w/presets/f.frag"));
        assert_eq!(p.camera, Camera::default());
        assert_eq!(p.light, Light::default());
        assert_eq!(p.shadow, Shadow::default());
        assert!(p.objects.is_empty());
        assert_eq!(
            p.files(),
            vec![
                PathBuf::from("/w/shaders/common.vert"),
                PathBuf::from("/w/presets/f.frag")
            ]
        );
        let EnvironmentSource::Procedural { sun_direction } = p.environment.source else {
            panic!("default environment is procedural");
        };
        assert!((sun_direction - p.light.to_light()).length() < 1e-6);
    }

    #[test]
    fn light_angles_point_down_from_the_sky() {
        let text = format!("{MINIMAL}[light]\nazimuth = 0\nelevation = 90\n");
        let p = parse(&text).unwrap();
        assert!((p.light.direction - glam::Vec3::NEG_Y).length() < 1e-6);
        let text = format!("{MINIMAL}[light]\ndirection = [0, -2, 0]\n");
        assert!((parse(&text).unwrap().light.direction - glam::Vec3::NEG_Y).length() < 1e-6);
        let text = format!("{MINIMAL}[light]\ndirection = [0, -2, 0]\nelevation = 3\n");
        let e = parse(&text).unwrap_err();
        assert_eq!((e.key.as_str(), e.line), ("light.elevation", 7));
    }

    #[test]
    fn camera_eye_orbits_the_target() {
        let c = Camera {
            target: glam::Vec3::new(1.0, 0.0, 0.0),
            distance: 2.0,
            yaw: 90.0,
            pitch: 0.0,
            fov: 45.0,
        };
        assert!((c.eye() - glam::Vec3::new(3.0, 0.0, 0.0)).length() < 1e-5);
    }

    #[test]
    fn grid_expands_into_spheres_with_ramps() {
        let text =
            format!("{MINIMAL}[grid]\nkind = \"pbr_spheres\"\nrows = 2\ncols = 3\nspacing = 2\n");
        let p = parse(&text).unwrap();
        assert_eq!(p.objects.len(), 6);
        let last = p.objects.last().unwrap();
        // Row 0 is the top: the last sphere is bottom right.
        assert_eq!(last.position, glam::Vec3::new(2.0, -1.0, 0.0));
        let m = p.material_of(last);
        assert_eq!((m.metallic, m.roughness), (1.0, 1.0));
        let first = p.material_of(&p.objects[0]);
        assert_eq!((first.metallic, first.roughness), (0.0, 0.05));
    }

    #[test]
    fn object_without_material_uses_the_default() {
        let text = format!("{MINIMAL}[[object]]\nshape = \"cube\"\nscale = 2\n");
        let p = parse(&text).unwrap();
        assert_eq!(p.material_of(&p.objects[0]), &Material::DEFAULT);
        assert_eq!(p.objects[0].scale, glam::Vec3::splat(2.0));
    }

    #[test]
    fn syntax_errors_have_a_line() {
        let e = parse("name = \"a\"\nb = = 3\n").unwrap_err();
        assert_eq!(
            (e.kind.clone(), e.line, e.key.as_str()),
            (ErrorKind::Syntax, 2, "")
        );
        assert!(e.to_string().starts_with("t.toml:2:"), "{e}");
    }

    #[test]
    fn missing_name_is_at_the_top() {
        let e = parse("[[pass]]\nkind = \"sky\"\n").unwrap_err();
        assert_eq!(
            (e.kind, e.key.as_str(), e.line),
            (ErrorKind::MissingKey, "name", 1)
        );
    }

    #[test]
    fn table_instead_of_array_of_tables_is_explained() {
        let e = parse("name = \"a\"\n[pass]\nkind = \"sky\"\n").unwrap_err();
        assert_eq!(e.key, "pass");
        assert!(e.message.contains("[[pass]]"), "{}", e.message);
    }

    #[test]
    fn io_error_has_no_position() {
        let e = Preset::load("/nonexistent/shadelab/x.toml").unwrap_err();
        assert_eq!((&e.kind, e.line), (&ErrorKind::Io, 0));
        assert!(
            e.to_string()
                .starts_with("/nonexistent/shadelab/x.toml: cannot read")
        );
    }
}

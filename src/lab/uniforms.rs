//! The values the user tweaked, kept apart from the programs they feed.
//!
//! A value is stored per preset (keyed by the preset file's path, see
//! [`preset_key`]) under its uniform's name *and* GLSL type, so a reload, a
//! refused reload, or a switch to another preset and back loses nothing.
//! [`UniformStore::apply`] pushes the values into a renderer as overrides;
//! a value whose (name, type) no longer matches what the programs declare
//! (the user changed `vec3 tint` to `float tint`) is kept but not applied,
//! and reported, until the declaration matches again.
//!
//! # Defaults shown next to a control
//!
//! The value a uniform has when the user has not touched it, as the
//! renderer resolves it (docs/UNIFORMS.md), from the strongest source:
//!
//! 1. a `--set` value the renderer was made with ([`DefaultSource::CommandLine`]);
//! 2. the object's material, for the material names ([`DefaultSource::Material`]:
//!    per object, so no single value is shown);
//! 3. the preset's `[uniforms]` table ([`DefaultSource::Preset`]);
//! 4. the shader's `@default(...)` annotation ([`DefaultSource::Annotation`]);
//! 5. the GLSL initialiser ([`DefaultSource::Initializer`]);
//! 6. nothing: GL's zero ([`DefaultSource::None`]).
//!
//! A tweak beats all of them.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use crate::glsl::annotate::Annotations;
use crate::glsl::reflect::ReflectedUniform;
use crate::preset::Preset;
use crate::render::Renderer;
use crate::render::engine::MATERIAL_UNIFORMS;
use crate::render::semantic::Semantic;
use crate::render::value::{UniformValue, component_count};

/// A uniform as the store knows it: name and GLSL element type.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct UniformKey {
    pub name: String,
    /// The element type as GL and the reflection spell it: `float`, `vec3`, `mat4`, …
    pub glsl_type: String,
}

impl UniformKey {
    pub fn new(name: impl Into<String>, glsl_type: impl Into<String>) -> Self {
        UniformKey {
            name: name.into(),
            glsl_type: glsl_type.into(),
        }
    }
}

/// The key a preset's values are stored under: its file, else its folder
/// and name (a preset parsed from memory).
pub fn preset_key(preset: &Preset) -> PathBuf {
    preset
        .source
        .clone()
        .unwrap_or_else(|| preset.base_dir.join(&preset.name))
}

/// What became of one stored value in [`UniformStore::apply`].
#[derive(Debug, Clone, PartialEq)]
pub enum UniformState {
    /// Fed to the programs.
    Applied,
    /// The programs declare the name with other types; kept, not applied.
    TypeMismatch { declared: Vec<String> },
    /// No program declares it (any more, or the driver dropped it); kept.
    NotDeclared,
    /// The numbers do not fit the declared type (wrong count); kept.
    Invalid(String),
}

#[derive(Debug, Clone, PartialEq)]
pub struct UniformReport {
    pub key: UniformKey,
    pub state: UniformState,
}

/// Where a displayed default comes from (strongest first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DefaultSource {
    CommandLine,
    Material,
    Preset,
    Annotation,
    Initializer,
    None,
}

/// One control for the uniform panel.
#[derive(Debug, Clone, PartialEq)]
pub struct UniformControl {
    pub key: UniformKey,
    /// `@label`, else the name.
    pub label: String,
    pub annotations: Annotations,
    pub array_len: Option<u32>,
    /// The untweaked value, where one value exists.
    pub default: Option<Vec<f32>>,
    pub default_source: DefaultSource,
    /// The tweak, else the default.
    pub value: Option<Vec<f32>>,
    pub tweaked: bool,
    /// The passes whose programs declare it.
    pub passes: Vec<usize>,
}

/// The user's values for every preset of a session.
#[derive(Debug, Clone, Default)]
pub struct UniformStore {
    presets: HashMap<PathBuf, BTreeMap<UniformKey, Vec<f32>>>,
    current: PathBuf,
    /// The `--set` values renderers are made with: what a reset goes back to.
    base: BTreeMap<String, Vec<f32>>,
}

impl UniformStore {
    /// A store whose current preset is `preset` (see [`preset_key`]).
    pub fn new(preset: impl Into<PathBuf>) -> Self {
        UniformStore {
            current: preset.into(),
            ..UniformStore::default()
        }
    }

    /// The overrides every renderer of the session is made with (`--set`):
    /// kept in the renderer under the tweaks, restored by a reset.
    pub fn with_base(mut self, base: BTreeMap<String, Vec<f32>>) -> Self {
        self.base = base;
        self
    }

    /// Makes another preset current; its earlier tweaks come back. Call
    /// [`UniformStore::apply`] on the new renderer.
    pub fn select(&mut self, preset: impl AsRef<Path>) {
        self.current = preset.as_ref().to_path_buf();
    }

    pub fn current(&self) -> &Path {
        &self.current
    }

    pub fn set(&mut self, name: &str, glsl_type: &str, values: Vec<f32>) {
        self.presets
            .entry(self.current.clone())
            .or_default()
            .insert(UniformKey::new(name, glsl_type), values);
    }

    /// Forgets a tweak; `true` if there was one.
    pub fn reset(&mut self, name: &str, glsl_type: &str) -> bool {
        self.presets
            .get_mut(&self.current)
            .is_some_and(|m| m.remove(&UniformKey::new(name, glsl_type)).is_some())
    }

    /// Forgets every tweak of the current preset.
    pub fn reset_all(&mut self) {
        self.presets.remove(&self.current);
    }

    pub fn get(&self, name: &str, glsl_type: &str) -> Option<&[f32]> {
        self.presets
            .get(&self.current)?
            .get(&UniformKey::new(name, glsl_type))
            .map(Vec::as_slice)
    }

    /// The current preset's tweaks, in key order.
    pub fn tweaks(&self) -> impl Iterator<Item = (&UniformKey, &[f32])> {
        self.presets
            .get(&self.current)
            .into_iter()
            .flat_map(|m| m.iter().map(|(k, v)| (k, v.as_slice())))
    }

    /// Makes the renderer's overrides the base values plus every tweak that
    /// fits what the programs declare now. Call after a program is swapped
    /// in, after a tweak or reset, and on a new renderer. Only changed
    /// names are pushed. Reports every tweak's fate.
    pub fn apply(&self, renderer: &mut Renderer) -> Vec<UniformReport> {
        // name → (type, array size) as the linked programs declare it.
        let mut declared: BTreeMap<&str, Vec<(&'static str, i32)>> = BTreeMap::new();
        for (_, p) in renderer.programs() {
            for u in &p.table.user {
                if component_count(u.type_name).is_some() {
                    let d = declared.entry(u.name.as_str()).or_default();
                    if !d.contains(&(u.type_name, u.size)) {
                        d.push((u.type_name, u.size));
                    }
                }
            }
        }
        let mut desired = self.base.clone();
        let mut reports = Vec::new();
        for (key, values) in self.tweaks() {
            let state = match declared.get(key.name.as_str()) {
                None => UniformState::NotDeclared,
                Some(decls) => match decls.iter().find(|d| d.0 == key.glsl_type) {
                    None => UniformState::TypeMismatch {
                        declared: decls.iter().map(|d| d.0.to_string()).collect(),
                    },
                    Some(&(ty, size)) => match UniformValue::for_type(ty, size, values) {
                        Ok(_) => {
                            desired.insert(key.name.clone(), values.to_vec());
                            UniformState::Applied
                        }
                        Err(why) => UniformState::Invalid(why),
                    },
                },
            };
            reports.push(UniformReport {
                key: key.clone(),
                state,
            });
        }
        let stale: Vec<String> = renderer
            .overrides()
            .keys()
            .filter(|k| !desired.contains_key(*k))
            .cloned()
            .collect();
        for name in stale {
            renderer.set_override(&name, None);
        }
        for (name, values) in desired {
            if renderer.overrides().get(&name) != Some(&values) {
                renderer.set_override(&name, Some(values));
            }
        }
        reports
    }

    /// Every user uniform the renderer's programs declare (numeric ones: a
    /// sampler is not a value), once per (name, type), with its default
    /// and current value.
    pub fn controls(&self, renderer: &Renderer) -> Vec<UniformControl> {
        let mut out: Vec<UniformControl> = Vec::new();
        for (pass, (_, p)) in renderer.programs().enumerate() {
            for r in &p.reflected {
                if component_count(&r.glsl_type).is_none()
                    || Semantic::from_name(&r.name).is_some_and(|s| s.glsl_type() == r.glsl_type)
                {
                    continue;
                }
                let key = UniformKey::new(&r.name, &r.glsl_type);
                if let Some(c) = out.iter_mut().find(|c| c.key == key) {
                    if !c.passes.contains(&pass) {
                        c.passes.push(pass);
                    }
                    continue;
                }
                let (default, default_source) =
                    default_of(r, renderer.preset_uniforms(), &self.base);
                let tweak = self.get(&key.name, &key.glsl_type).map(<[f32]>::to_vec);
                out.push(UniformControl {
                    label: r
                        .annotations
                        .label
                        .clone()
                        .unwrap_or_else(|| r.name.clone()),
                    annotations: r.annotations.clone(),
                    array_len: r.array_len,
                    tweaked: tweak.is_some(),
                    value: tweak.or_else(|| default.clone()),
                    default,
                    default_source,
                    passes: vec![pass],
                    key,
                });
            }
        }
        out
    }
}

/// The type the renderer's programs declare a numeric user uniform with
/// (the first pass that declares it): for a UI action that names only the
/// uniform.
pub fn declared_type(renderer: &Renderer, name: &str) -> Option<&'static str> {
    renderer.programs().find_map(|(_, p)| {
        p.table
            .user(name)
            .map(|u| u.type_name)
            .filter(|t| component_count(t).is_some())
    })
}

/// The untweaked value of a uniform and its source (see the module docs).
pub fn default_of(
    r: &ReflectedUniform,
    preset_uniforms: &BTreeMap<String, Vec<f32>>,
    base: &BTreeMap<String, Vec<f32>>,
) -> (Option<Vec<f32>>, DefaultSource) {
    let to_f32 = |v: &Vec<f64>| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
    if let Some(v) = base.get(&r.name) {
        return (Some(v.clone()), DefaultSource::CommandLine);
    }
    if MATERIAL_UNIFORMS.contains(&r.name.as_str()) {
        return (None, DefaultSource::Material);
    }
    // As the renderer applies them: `[uniforms]` plus the sections it folds
    // in (`[environment] intensity`, `[shadow]`); see `Renderer::preset_uniforms`.
    if let Some(v) = preset_uniforms.get(&r.name) {
        return (Some(v.clone()), DefaultSource::Preset);
    }
    if let Some(v) = &r.annotations.default {
        return (Some(to_f32(v)), DefaultSource::Annotation);
    }
    if let Some(v) = &r.initializer {
        return (Some(to_f32(v)), DefaultSource::Initializer);
    }
    (None, DefaultSource::None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::glsl::reflect;
    use crate::glsl::source::MemoryLoader;
    use crate::render::program;

    #[test]
    fn tweaks_are_per_preset_and_type() {
        let mut s = UniformStore::new("a.toml");
        s.set("tint", "vec3", vec![1.0, 0.0, 0.0]);
        assert_eq!(s.get("tint", "vec3"), Some(&[1.0, 0.0, 0.0][..]));
        assert_eq!(s.get("tint", "float"), None);
        s.select("b.toml");
        assert_eq!(s.get("tint", "vec3"), None);
        s.set("tint", "float", vec![0.5]);
        s.select("a.toml");
        assert_eq!(s.get("tint", "vec3"), Some(&[1.0, 0.0, 0.0][..]));
        assert!(s.reset("tint", "vec3"));
        assert!(!s.reset("tint", "vec3"));
        s.select("b.toml");
        assert_eq!(s.tweaks().count(), 1);
    }

    #[test]
    fn defaults_follow_the_renderers_precedence() {
        let frag = "#version 330 core\n\
            uniform float a; // @default(2)\n\
            uniform float b = 3.0;\n\
            uniform float c = 4.0; // @default(5)\n\
            uniform float d = 6.0;\n\
            uniform float e;\n\
            uniform float roughness = 0.5;\n\
            out vec4 o;\n\
            void main() { o = vec4(a + b + c + d + e + roughness); }\n";
        let vert = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n";
        let mut loader = MemoryLoader::default()
            .with("/s/x.vert", vert)
            .with("/s/x.frag", frag);
        let prepared =
            program::prepare(Path::new("/s/x.vert"), Path::new("/s/x.frag"), &mut loader)
                .unwrap_or_else(|e| panic!("{e}"));
        let fs = &prepared.fragment;
        let (uniforms, _) = reflect::reflect(&fs.validation, &fs.expanded);
        let preset = Preset::parse_unchecked(
            "name = \"t\"\n[[pass]]\nkind = \"forward\"\nfragment = \"x.frag\"\n\
             [uniforms]\nd = 7.0\n",
            "t.toml",
            "/s",
        )
        .unwrap();
        let base: BTreeMap<String, Vec<f32>> = [("e".to_string(), vec![8.0])].into();
        let preset_uniforms: BTreeMap<String, Vec<f32>> = preset
            .uniforms
            .iter()
            .map(|(k, v)| (k.clone(), v.to_floats()))
            .collect();
        let of = |name: &str| {
            let r = uniforms.iter().find(|u| u.name == name).unwrap();
            default_of(r, &preset_uniforms, &base)
        };
        assert_eq!(of("a"), (Some(vec![2.0]), DefaultSource::Annotation));
        assert_eq!(of("b"), (Some(vec![3.0]), DefaultSource::Initializer));
        assert_eq!(of("c"), (Some(vec![5.0]), DefaultSource::Annotation));
        assert_eq!(of("d"), (Some(vec![7.0]), DefaultSource::Preset));
        assert_eq!(of("e"), (Some(vec![8.0]), DefaultSource::CommandLine));
        assert_eq!(of("roughness"), (None, DefaultSource::Material));
    }
}

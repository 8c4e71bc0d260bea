//! The uniform panel's scope and the material-fed uniforms: which objects
//! the panel speaks for (the selected node, else all of them), what their
//! materials send, where an edit goes, and where save to preset writes
//! each value so that it takes effect again after a reload.

use std::collections::{BTreeMap, BTreeSet};

use crate::preset::save::PresetValues;
use crate::render::Renderer;
use crate::render::engine::material_key;
use crate::scene::SceneStorage;
use crate::ui::{self, ValueSource};

use super::Workbench;

/// The user's edits of materials by material name, then preset key: kept
/// across reloads of the same preset, written by save to preset.
pub(super) type MaterialEdits = BTreeMap<String, BTreeMap<&'static str, Vec<f32>>>;

impl Workbench {
    /// The materials the panel speaks for: those the selected node (or the
    /// nodes under it) draws with, else those of every node; each once.
    pub(super) fn scope_materials(&self) -> Vec<usize> {
        let scene = self.renderer.scene();
        let nodes = match self.selected {
            Some(node) => subtree(scene, node),
            None => (0..scene.nodes.len()).collect(),
        };
        let mut out = Vec::new();
        for node in nodes {
            if let Some(m) = self.renderer.material_of_node(node)
                && !out.contains(&m)
            {
                out.push(m);
            }
        }
        out
    }

    /// What the materials in scope send for each material-fed uniform of
    /// `specs`: their value when they agree, and which material it is.
    pub(super) fn material_values(
        &self,
        specs: &[ui::ControlSpec],
    ) -> BTreeMap<String, ui::model::MaterialValue> {
        let materials = self.scope_materials();
        let source = match materials.as_slice() {
            [one] => ValueSource::Material(material_name(&self.renderer, *one)),
            _ => ValueSource::Materials,
        };
        specs
            .iter()
            .filter(|s| !s.semantic && s.components() > 0 && material_key(&s.name).is_some())
            .map(|s| {
                let mut values = materials
                    .iter()
                    .map(|&m| self.renderer.material_value(m, &s.name));
                let first = values.next().flatten();
                let agreed = values.all(|v| v == first);
                let value = first.filter(|_| agreed).map(<[f32]>::to_vec);
                (s.name.clone(), (value, source.clone()))
            })
            .collect()
    }

    /// The material-fed uniforms of `specs` the user edited in the scope's
    /// materials (their reset goes back to the preset's value).
    pub(super) fn edited_in_scope(&self, specs: &[ui::ControlSpec]) -> BTreeSet<String> {
        if self.selected.is_none() {
            return BTreeSet::new();
        }
        let edited: Vec<&BTreeMap<&'static str, Vec<f32>>> = self
            .scope_materials()
            .into_iter()
            .filter_map(|m| self.material_edits.get(&material_name(&self.renderer, m)))
            .collect();
        specs
            .iter()
            .filter(|s| {
                material_key(&s.name).is_some_and(|key| edited.iter().any(|e| e.contains_key(key)))
            })
            .map(|s| s.name.clone())
            .collect()
    }

    /// What the panel's header says it edits; `None`: all objects.
    pub(super) fn scope_label(&self) -> Option<String> {
        let node = self.renderer.scene().nodes.get(self.selected?)?;
        Some(match self.scope_materials().as_slice() {
            [one] => {
                let material = material_name(&self.renderer, *one);
                let material = if material.is_empty() {
                    "the default material".to_string()
                } else {
                    format!("material {material}")
                };
                format!("{} · {material}", node.name)
            }
            many => format!("{} · {} materials", node.name, many.len()),
        })
    }

    /// Whether an edit of `uniform` goes to the scope's materials: it is
    /// material-fed, an object is selected, and no override beats the
    /// materials (an override is edited where it is, as the panel shows).
    pub(super) fn edits_materials(&self, uniform: &str) -> bool {
        self.selected.is_some()
            && material_key(uniform).is_some()
            && !self.renderer.overrides().contains_key(uniform)
    }

    /// Sets a material-fed uniform in every material of the scope.
    pub(super) fn set_scope_materials(&mut self, uniform: &str, value: &[f32]) {
        let Some(key) = material_key(uniform) else {
            return;
        };
        for m in self.scope_materials() {
            self.set_material(m, key, value.to_vec());
        }
    }

    /// Puts a material-fed uniform of the scope's materials back to the
    /// values the preset gave them.
    pub(super) fn reset_scope_materials(&mut self, uniform: &str) {
        let Some(key) = material_key(uniform) else {
            return;
        };
        for m in self.scope_materials() {
            let loaded = self.pristine_materials.get(m).cloned().unwrap_or_default();
            let model = ui::MaterialModel::from_material(&loaded);
            if let Some(p) = model.params.iter().find(|p| p.name == key) {
                for r in self.renderers_mut() {
                    r.set_material_param(m, key, &p.value);
                }
            }
            let name = material_name(&self.renderer, m);
            if let Some(edits) = self.material_edits.get_mut(&name) {
                edits.remove(key);
                if edits.is_empty() {
                    self.material_edits.remove(&name);
                }
            }
        }
    }

    /// Sets one parameter of a material (by preset key) in every renderer
    /// and keeps it for save to preset and reloads.
    pub(super) fn set_material(&mut self, material: usize, key: &'static str, value: Vec<f32>) {
        for r in self.renderers_mut() {
            r.set_material_param(material, key, &value);
        }
        let name = material_name(&self.renderer, material);
        self.material_edits
            .entry(name)
            .or_default()
            .insert(key, value);
    }

    /// What save to preset writes, each value where it takes effect:
    /// overrides of plain uniforms into `[uniforms]`; material edits, and
    /// overrides of material-fed uniforms (in effect on every object),
    /// into the entries of the materials they change. Also returns what has
    /// no place in the preset file (a model's own material).
    pub(super) fn preset_values(&self) -> (PresetValues, Vec<String>) {
        let mut out = PresetValues::default();
        let mut edits = self.material_edits.clone();
        let mut seen = BTreeSet::new();
        let everywhere: Vec<usize> = {
            let scene = self.renderer.scene();
            let mut all: Vec<usize> = (0..scene.nodes.len())
                .filter_map(|n| self.renderer.material_of_node(n))
                .collect();
            all.sort_unstable();
            all.dedup();
            all
        };
        for specs in &self.specs {
            for (name, value) in ui::values_to_save(specs, self.renderer.overrides()) {
                if !seen.insert(name.clone()) {
                    continue;
                }
                match material_key(&name) {
                    None => out.uniforms.push((name, value)),
                    Some(key) => {
                        for &m in &everywhere {
                            edits
                                .entry(material_name(&self.renderer, m))
                                .or_default()
                                .insert(key, value.clone());
                        }
                    }
                }
            }
        }
        let mut skipped = Vec::new();
        for (material, keys) in edits {
            if self.preset.materials.contains_key(&material) {
                for (key, value) in keys {
                    out.materials
                        .push((material.clone(), key.to_string(), value));
                }
            } else {
                let keys: Vec<&str> = keys.keys().copied().collect();
                let what = if material.is_empty() {
                    "objects without a material".to_string()
                } else {
                    format!("material \"{material}\"")
                };
                skipped.push(format!(
                    "{what}: {} not saved, the preset has no [materials] entry for it",
                    keys.join(", ")
                ));
            }
        }
        (out, skipped)
    }

    /// Chooses the node the panel speaks for (`None`: all objects).
    pub(super) fn select_node(&mut self, node: Option<usize>) {
        self.selected = node.filter(|&n| n < self.renderer.scene().nodes.len());
    }

    /// After a new scene: the same preset keeps the user's material edits
    /// and selection (by node name); another preset starts afresh.
    pub(super) fn carry_scope(&mut self, same_preset: bool, selected_name: Option<String>) {
        self.pristine_materials = self.renderer.scene().materials.clone();
        if !same_preset {
            self.material_edits.clear();
            self.selected = None;
            return;
        }
        self.selected = selected_name.and_then(|name| {
            self.renderer
                .scene()
                .nodes
                .iter()
                .position(|n| n.name == name)
        });
        let edits = std::mem::take(&mut self.material_edits);
        for r in self.renderers_mut() {
            apply_material_edits(&edits, r);
        }
        self.material_edits = edits;
    }
}

/// A material's name as the preset names it ("" for objects without one;
/// "default" for the one a model's unmaterialed meshes draw with).
fn material_name(renderer: &Renderer, material: usize) -> String {
    renderer
        .scene()
        .materials
        .get(material)
        .map_or_else(|| "default".to_string(), |m| m.name.clone())
}

/// `node` and every node under it.
fn subtree(scene: &SceneStorage, node: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut stack = vec![node];
    while let Some(n) = stack.pop() {
        let Some(found) = scene.nodes.get(n) else {
            continue;
        };
        // A malformed tree cannot loop forever.
        if out.contains(&n) {
            continue;
        }
        out.push(n);
        stack.extend(found.children.iter().rev());
    }
    out
}

/// Applies the user's material edits to a renderer's materials, by name.
pub(super) fn apply_material_edits(edits: &MaterialEdits, renderer: &mut Renderer) {
    let targets: Vec<(usize, &'static str, &Vec<f32>)> = renderer
        .scene()
        .materials
        .iter()
        .enumerate()
        .filter_map(|(i, m)| edits.get(&m.name).map(|e| (i, e)))
        .flat_map(|(i, e)| e.iter().map(move |(key, v)| (i, *key, v)))
        .collect();
    for (material, key, value) in targets {
        renderer.set_material_param(material, key, value);
    }
}

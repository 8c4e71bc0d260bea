//! The plain models the panels draw: structs the window fills each frame
//! from the renderer, the reload pipeline and the scene. Nothing here holds
//! GL objects or touches files; the helpers only convert data.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::diag::Diagnostic;
use crate::glsl::validate::{Unchecked, Verdict};
use crate::preset::direction_from_angles;
use crate::render::program::PassProgram;
use crate::scene::{SceneStorage, TextureSlot};

/// Where the value a control shows comes from, strongest first as the
/// engine resolves it (docs/UNIFORMS.md): the panel's small source label.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ValueSource {
    /// A value for every object (the user's, in "all objects" mode, or
    /// `--set`): it beats materials and the preset.
    Override,
    /// The material of the selected object, by name (all objects sharing
    /// it take an edit).
    Material(String),
    /// The materials of several objects (all objects, or a group node);
    /// with no value shown when they differ.
    Materials,
    /// The preset's `[uniforms]` (with the sections folded into it).
    Preset,
    /// The shader's `@default(...)`, else its GLSL initialiser.
    Default,
    /// Fed by the engine every frame.
    Engine,
    /// Nothing sets it: GL's zero.
    Unset,
}

impl ValueSource {
    /// The label next to the control.
    pub fn label(&self) -> String {
        match self {
            ValueSource::Override => "override".into(),
            ValueSource::Material(_) => "material".into(),
            ValueSource::Materials => "materials".into(),
            ValueSource::Preset => "preset".into(),
            ValueSource::Default => "@default".into(),
            ValueSource::Engine => "engine".into(),
            ValueSource::Unset => "unset".into(),
        }
    }
}

/// What the uniform panel shows besides the specs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UniformValues {
    /// The value each uniform has now for the objects in scope (what the
    /// engine sends: see [`UniformValues::resolve`]; semantic values as the
    /// engine last fed them). Colours linear. A uniform missing here has no
    /// single value (materials that differ) or none at all.
    pub current: BTreeMap<String, Vec<f32>>,
    /// Where each value of `current` comes from, for every spec with a value
    /// (and for material-fed ones that differ between objects).
    pub sources: BTreeMap<String, ValueSource>,
    /// Uniforms the user changed in this scope (their reset button is enabled).
    pub overridden: BTreeSet<String>,
    /// What the panel edits: the selected object (and its material), or
    /// `None` for all objects (edits are overrides).
    pub scope: Option<String>,
    /// The image bound to each sampler, by uniform name, when it is a file.
    pub textures: BTreeMap<String, PathBuf>,
    /// Image files the texture pickers offer (the preset folder's images).
    pub image_files: Vec<PathBuf>,
    /// Shown paths are relative to this folder (the preset's).
    pub root: Option<PathBuf>,
    /// Whether "Save to preset" can work (the preset came from a file).
    pub can_save: bool,
}

/// What the materials in scope send for a material-fed uniform: one value,
/// or `None` when they differ; and from which material(s).
pub type MaterialValue = (Option<Vec<f32>>, ValueSource);

impl UniformValues {
    /// `current` and `sources` for `specs` as the engine resolves user
    /// uniforms: the user's `overrides` (`Renderer::overrides`) first, then
    /// what the `materials` in scope send (for material-fed names), then
    /// the preset's `[uniforms]`, then the shader's default. Semantic
    /// uniforms are left out: the workbench adds what the engine fed them.
    /// The file lists, `scope`, `root` and `can_save` stay empty.
    pub fn resolve(
        specs: &[super::ControlSpec],
        overrides: &BTreeMap<String, Vec<f32>>,
        materials: &BTreeMap<String, MaterialValue>,
        preset: &BTreeMap<String, Vec<f32>>,
    ) -> UniformValues {
        let mut values = UniformValues::default();
        for s in specs.iter().filter(|s| !s.semantic && s.components() > 0) {
            let (value, source) = if let Some(v) = overrides.get(&s.name) {
                values.overridden.insert(s.name.clone());
                (Some(v.clone()), ValueSource::Override)
            } else if let Some((v, source)) = materials.get(&s.name) {
                (v.clone(), source.clone())
            } else if let Some(v) = preset.get(&s.name) {
                (Some(v.clone()), ValueSource::Preset)
            } else if let Some(v) = &s.default {
                (Some(v.clone()), ValueSource::Default)
            } else {
                (None, ValueSource::Unset)
            };
            if let Some(v) = value {
                values.current.insert(s.name.clone(), v);
            }
            values.sources.insert(s.name.clone(), source);
        }
        values
    }
}

/// What a problem row is about: a shader build, or a failure of the
/// workbench around it. Rows of a kind replace each other (see `app`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ProblemKind {
    /// A diagnostic of a shader build (naga, the checker, the lint, the driver).
    Shader,
    /// What the renderer passed over: values that set nothing, missing files.
    Render,
    /// A preset that does not load (with its key and line).
    Preset,
    /// A model file that does not load.
    Model,
    /// An image for a texture slot that does not load or upload.
    Texture,
    /// Save to preset.
    Save,
    Screenshot,
    /// The comparison programs of the split view.
    SplitView,
    /// The file watcher could not start: saves are not seen.
    HotReload,
    /// The "open in editor" command.
    Editor,
    /// A file dropped on the window that the workbench cannot open.
    DroppedFile,
    /// Export shaders: a shader that was not exported, or a file not written.
    Export,
    /// What an export target (WebGPU, WebGL 2, Vulkan 1.0) lacks in a
    /// program that GL 3.3 runs: warnings at the user's lines.
    Portable,
}

impl ProblemKind {
    pub fn label(self) -> &'static str {
        match self {
            ProblemKind::Shader => "shader",
            ProblemKind::Render => "render",
            ProblemKind::Preset => "preset",
            ProblemKind::Model => "model",
            ProblemKind::Texture => "texture",
            ProblemKind::Save => "save to preset",
            ProblemKind::Screenshot => "screenshot",
            ProblemKind::SplitView => "split view",
            ProblemKind::HotReload => "hot reload is off",
            ProblemKind::Editor => "editor",
            ProblemKind::DroppedFile => "dropped file",
            ProblemKind::Export => "export",
            ProblemKind::Portable => "portable",
        }
    }
}

/// One row of the problems panel.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorEntry {
    pub diagnostic: Diagnostic,
    /// The text of the diagnostic's line in its file, if known.
    pub excerpt: Option<String>,
    pub kind: ProblemKind,
    /// The file the row is about when the diagnostic has no line in it
    /// (an image that does not decode), for "open in editor".
    pub file: Option<PathBuf>,
}

impl ErrorEntry {
    /// A shader entry whose excerpt is taken from `source`, the text of
    /// the diagnostic's file (`None` leaves no excerpt).
    pub fn new(diagnostic: Diagnostic, source: Option<&str>) -> ErrorEntry {
        ErrorEntry::of_kind(ProblemKind::Shader, diagnostic, source)
    }

    /// An entry of any kind, excerpt as for [`ErrorEntry::new`].
    pub fn of_kind(kind: ProblemKind, diagnostic: Diagnostic, source: Option<&str>) -> ErrorEntry {
        let excerpt = match (&diagnostic.location, source) {
            (Some(loc), Some(text)) => excerpt_line(text, loc.line),
            _ => None,
        };
        ErrorEntry {
            diagnostic,
            excerpt,
            kind,
            file: None,
        }
    }

    /// `file:line:col` (the full path; `file` alone without a position),
    /// what the copy button puts on the clipboard.
    pub fn location_text(&self) -> Option<String> {
        match (&self.diagnostic.location, &self.file) {
            (Some(l), _) => Some(l.to_string()),
            (None, Some(file)) => Some(file.display().to_string()),
            (None, None) => None,
        }
    }

    /// What "open in editor" asks for: the file, line and column (1 when
    /// the row has a file but no position).
    pub fn open_action(&self) -> Option<super::UiAction> {
        let (file, line, column) = match (&self.diagnostic.location, &self.file) {
            (Some(l), _) => (l.file.clone(), l.line.max(1), l.column.max(1)),
            (None, Some(file)) => (file.clone(), 1, 1),
            (None, None) => return None,
        };
        Some(super::UiAction::OpenInEditor { file, line, column })
    }

    /// The row's tag: the judge for shader diagnostics, else the kind.
    pub fn tag(&self) -> &'static str {
        match self.kind {
            ProblemKind::Shader => self.diagnostic.origin.as_str(),
            kind => kind.label(),
        }
    }
}

/// Line `line` (1-based) of `text`, without its line ending.
pub fn excerpt_line(text: &str, line: u32) -> Option<String> {
    let index = (line as usize).checked_sub(1)?;
    text.lines()
        .nth(index)
        .map(|l| l.trim_end_matches('\r').to_string())
}

/// The error panel's model.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ErrorPanelModel {
    /// Errors first, as the build reported them.
    pub entries: Vec<ErrorEntry>,
    /// The latest build failed and the last good program is still drawing.
    pub stale: bool,
    /// No build of a pass has succeeded yet: a placeholder draws instead.
    pub placeholder: bool,
    /// Shown paths are relative to this folder.
    pub root: Option<PathBuf>,
}

/// One pass's GPU time.
#[derive(Debug, Clone, PartialEq)]
pub struct PassTiming {
    pub label: String,
    /// `None` while the timer query has no result yet.
    pub gpu_ms: Option<f32>,
}

/// How long the last reload took, and where the time went.
#[derive(Debug, Clone, PartialEq)]
pub struct ReloadTiming {
    /// From the file change being seen to the new program drawing.
    pub total_ms: f32,
    /// Steps in order (`read`, `naga`, `compile`, `link`, …) and their times.
    pub stages: Vec<(String, f32)>,
}

/// naga's verdicts for one pass.
#[derive(Debug, Clone, PartialEq)]
pub struct PassVerdict {
    pub label: String,
    pub vertex: Verdict,
    pub fragment: Verdict,
    /// Why a stage is unchecked: what naga cannot model.
    pub reasons: Vec<String>,
}

impl PassVerdict {
    /// The verdicts of a built program, with why a stage is unchecked.
    pub fn of(label: impl Into<String>, program: &PassProgram) -> PassVerdict {
        PassVerdict {
            label: label.into(),
            vertex: program.verdicts[0],
            fragment: program.verdicts[1],
            reasons: unchecked_reasons(&program.unchecked),
        }
    }

    /// The worse of the two stages.
    pub fn verdict(&self) -> Verdict {
        let rank = |v: Verdict| match v {
            Verdict::Ok => 0,
            Verdict::Unchecked => 1,
            Verdict::Error => 2,
        };
        if rank(self.vertex) >= rank(self.fragment) {
            self.vertex
        } else {
            self.fragment
        }
    }
}

/// What naga could not model, with the place when known
/// (`textureGather at pbr.frag:12`), from the validation's typed reasons.
pub fn unchecked_reasons(reasons: &[Unchecked]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for u in reasons {
        let reason = match &u.location {
            Some(l) => format!(
                "{} at {}:{}",
                u.what,
                l.file.file_name().map_or_else(
                    || l.file.display().to_string(),
                    |n| n.to_string_lossy().into_owned()
                ),
                l.line
            ),
            None => u.what.clone(),
        };
        if !out.contains(&reason) {
            out.push(reason);
        }
    }
    out
}

/// The status bar's model.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StatusModel {
    pub fps: f32,
    /// CPU time of the last frame.
    pub frame_ms: f32,
    pub passes: Vec<PassTiming>,
    /// `None` before the first reload.
    pub reload: Option<ReloadTiming>,
    pub verdicts: Vec<PassVerdict>,
    /// Rows of the problems panel that are errors.
    pub errors: usize,
    /// Rows of the problems panel that are warnings.
    pub warnings: usize,
}

/// The worst of everything the status bar reports, for its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub enum Health {
    #[default]
    Ok,
    /// A warning row, or a stage naga could not judge.
    Warning,
    /// An error row, or a stage whose latest build failed.
    Error,
}

impl StatusModel {
    /// The worst verdict of the passes and the problem rows.
    pub fn health(&self) -> Health {
        let rows = if self.errors > 0 {
            Health::Error
        } else if self.warnings > 0 {
            Health::Warning
        } else {
            Health::Ok
        };
        self.verdicts
            .iter()
            .map(|v| match v.verdict() {
                Verdict::Ok => Health::Ok,
                Verdict::Unchecked => Health::Warning,
                Verdict::Error => Health::Error,
            })
            .fold(rows, Health::max)
    }
}

/// How the view shows lighting models: the preset's alone, 2 to 4 panes
/// side by side (each the whole scene), or a wipe (one view, split by a
/// draggable line between two models).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum SplitView {
    #[default]
    Single,
    Two,
    Three,
    Four,
    Wipe,
}

impl SplitView {
    pub const ALL: [SplitView; 5] = [
        SplitView::Single,
        SplitView::Two,
        SplitView::Three,
        SplitView::Four,
        SplitView::Wipe,
    ];

    /// How many lighting models are shown.
    pub fn count(self) -> usize {
        match self {
            SplitView::Single => 1,
            SplitView::Two | SplitView::Wipe => 2,
            SplitView::Three => 3,
            SplitView::Four => 4,
        }
    }

    /// Side by side with this many panes (2 to 4; others: one view).
    pub fn panes(count: usize) -> SplitView {
        match count {
            2 => SplitView::Two,
            3 => SplitView::Three,
            4 => SplitView::Four,
            _ => SplitView::Single,
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            SplitView::Single => "single",
            SplitView::Two => "2 panes",
            SplitView::Three => "3 panes",
            SplitView::Four => "4 panes",
            SplitView::Wipe => "wipe",
        }
    }

    /// Each pane's `[x, width]` within a view's `[x, width]`: equal
    /// columns, or (a wipe, a single view) the whole view for each.
    pub fn pane_columns(self, x: f32, width: f32) -> Vec<[f32; 2]> {
        match self {
            SplitView::Two | SplitView::Three | SplitView::Four => {
                let n = self.count() as f32;
                (0..self.count())
                    .map(|i| {
                        let left = (x + width * i as f32 / n).round();
                        let right = (x + width * (i + 1) as f32 / n).round();
                        [left, right - left]
                    })
                    .collect()
            }
            SplitView::Single | SplitView::Wipe => vec![[x, width]; self.count()],
        }
    }
}

/// The view's own state: what the keys toggle, the clock, the toast.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ViewModel {
    /// Tab: the panels are hidden, the view fills the window.
    pub ui_hidden: bool,
    /// F11.
    pub fullscreen: bool,
    /// The `time`/`frame` clock stands still.
    pub paused: bool,
    /// Seconds on the clock (`time`).
    pub time: f32,
    /// A short message over the view (a screenshot's path).
    pub toast: Option<String>,
}

/// One pane of a comparison: the lighting model it shows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PaneModel {
    /// The preset's name and its forward shader (`PBR sphere grid · pbr.frag`).
    pub label: String,
    /// Its preset's index in [`ComparisonModel::presets`].
    pub preset: Option<usize>,
    /// Its programs are still being read and built.
    pub loading: bool,
}

/// The comparison drawn over the view: which models, where the wipe is.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ComparisonModel {
    pub split: SplitView,
    /// Left to right (in a wipe: left of the line, then right of it).
    pub panes: Vec<PaneModel>,
    /// The wipe's line, as a fraction of the view's width from its left.
    pub divider: f32,
    /// The presets a pane can show, by name.
    pub presets: Vec<String>,
}

/// The toolbar's model.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ToolbarModel {
    pub split: SplitView,
}

/// The light as the panel edits it: the direction *toward* the light as
/// two angles (as in presets' `[light]`), a linear colour and an intensity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightModel {
    /// Degrees about +Y from +Z toward +X.
    pub azimuth_deg: f32,
    /// Degrees above the horizon (-90..=90).
    pub elevation_deg: f32,
    /// Linear RGB.
    pub color: [f32; 3],
    pub intensity: f32,
}

impl Default for LightModel {
    fn default() -> Self {
        LightModel {
            azimuth_deg: 45.0,
            elevation_deg: 45.0,
            color: [1.0; 3],
            intensity: 1.0,
        }
    }
}

impl LightModel {
    /// From a light's travel `direction` (from the light into the scene, as
    /// `preset::Light::direction` and `scene::DirectionalLight`).
    pub fn from_direction(direction: Vec3, color: Vec3, intensity: f32) -> LightModel {
        let to_light = (-direction).normalize_or(Vec3::Y);
        LightModel {
            azimuth_deg: to_light.x.atan2(to_light.z).to_degrees(),
            elevation_deg: to_light.y.clamp(-1.0, 1.0).asin().to_degrees(),
            color: color.to_array(),
            intensity,
        }
    }

    /// The travel direction (unit), the opposite of the angles' vector.
    pub fn direction(&self) -> Vec3 {
        -direction_from_angles(self.azimuth_deg, self.elevation_deg)
    }
}

/// The scene controls' model.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneControlsModel {
    /// Preset names, as the picker lists them.
    pub presets: Vec<String>,
    pub current_preset: Option<usize>,
    /// Model names (files or shapes).
    pub models: Vec<String>,
    pub current_model: Option<usize>,
    pub light: LightModel,
}

/// A mesh's numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometryInfo {
    pub name: String,
    pub vertices: usize,
    pub triangles: usize,
    pub attributes: Vec<&'static str>,
}

/// One node of the scene tree.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeModel {
    pub name: String,
    pub parent: Option<usize>,
    pub children: Vec<usize>,
    pub position: [f32; 3],
    pub rotation_deg: [f32; 3],
    pub scale: [f32; 3],
    pub geometry: Option<GeometryInfo>,
    /// Index into [`ScenePanelModel::materials`]; `None`: the default material.
    pub material: Option<usize>,
}

/// A material parameter as the material tab edits it.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialParam {
    pub name: &'static str,
    /// Linear for colours.
    pub value: Vec<f32>,
    pub color: bool,
    /// Slider range for scalars.
    pub range: (f32, f32),
}

/// A material and its texture slots.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialModel {
    pub name: String,
    pub params: Vec<MaterialParam>,
    /// Every slot, in [`TextureSlot::ALL`] order, with its file if set.
    pub textures: Vec<(TextureSlot, Option<PathBuf>)>,
}

impl MaterialModel {
    pub fn from_material(m: &crate::scene::Material) -> MaterialModel {
        let color = |name, v: Vec3| MaterialParam {
            name,
            value: v.to_array().to_vec(),
            color: true,
            range: (0.0, 1.0),
        };
        let scalar = |name, v: f32, range| MaterialParam {
            name,
            value: vec![v],
            color: false,
            range,
        };
        MaterialModel {
            name: m.name.clone(),
            params: vec![
                color("ambient", m.ambient),
                color("diffuse", m.diffuse),
                color("specular", m.specular),
                scalar("shininess", m.shininess, (1.0, 1024.0)),
                color("albedo", m.albedo),
                scalar("metallic", m.metallic, (0.0, 1.0)),
                scalar("roughness", m.roughness, (0.0, 1.0)),
                scalar("ao", m.ao, (0.0, 1.0)),
                color("emissive", m.emissive),
            ],
            textures: TextureSlot::ALL
                .into_iter()
                .map(|s| (s, m.textures.get(s).map(|t| t.path.clone())))
                .collect(),
        }
    }
}

/// The files a path typed in the path field may go on to: what the UI
/// lists under the field, for the text it was asked for.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PathCompletions {
    /// The text these complete (the field may have moved on since).
    pub typed: String,
    /// The field's text for each candidate, folders first (ending in `/`).
    pub candidates: Vec<String>,
}

/// The scene panel's model.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScenePanelModel {
    pub nodes: Vec<NodeModel>,
    /// The node the uniform panel speaks for; `None`: all objects.
    pub selected: Option<usize>,
    /// The texture slot a dropped image goes into (of the selected node's
    /// material, else of every material).
    pub drop_slot: TextureSlot,
    /// The environment map file the user dropped, once it is in use.
    pub environment: Option<PathBuf>,
    pub materials: Vec<MaterialModel>,
    /// Image files a texture slot can switch to.
    pub image_files: Vec<PathBuf>,
    /// Model files the browser lists.
    pub model_files: Vec<PathBuf>,
    /// What the path field's text may go on to.
    pub path_completions: PathCompletions,
    /// Shown paths are relative to this folder.
    pub root: Option<PathBuf>,
}

impl ScenePanelModel {
    /// Nodes, geometry and materials of a scene (file lists left empty).
    pub fn from_scene(scene: &SceneStorage) -> ScenePanelModel {
        let nodes = scene
            .nodes
            .iter()
            .map(|n| NodeModel {
                name: n.name.clone(),
                parent: n.parent,
                children: n.children.clone(),
                position: n.local.translation.to_array(),
                rotation_deg: n.local.rotation_euler_deg.to_array(),
                scale: n.local.scale.to_array(),
                geometry: n
                    .geometry
                    .and_then(|g| scene.geometries.get(g))
                    .map(|m| GeometryInfo {
                        name: m.name.clone(),
                        vertices: m.vertex_count(),
                        triangles: m.triangle_count(),
                        attributes: m.present_attributes(),
                    }),
                material: n.material,
            })
            .collect();
        ScenePanelModel {
            nodes,
            materials: scene
                .materials
                .iter()
                .map(MaterialModel::from_material)
                .collect(),
            ..ScenePanelModel::default()
        }
    }
}

/// One pass's uniform panel: its controls and their values.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PassUniforms {
    /// The pass's kind (`sky`, `forward`, …), which names its panel.
    pub pass: String,
    pub specs: Vec<super::ControlSpec>,
    pub values: UniformValues,
    /// The file names of its vertex and fragment shaders, for its export
    /// menu (`None`: nothing to export, as for a placeholder).
    pub shaders: Option<[String; 2]>,
}

/// The probe panel: the pixel asked about and what was found there.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ProbePanelModel {
    /// From the top left of the view.
    pub pixel: [u32; 2],
    /// Being judged or run: nothing to show yet.
    pub pending: bool,
    pub report: Option<crate::render::probe::PixelReport>,
    /// Why there is no report (the shaders did not judge, …).
    pub error: Option<String>,
}

/// Everything the workbench's panels draw, filled by `app::Workbench::model`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WorkbenchModel {
    /// The window's title.
    pub title: String,
    pub toolbar: ToolbarModel,
    pub view: ViewModel,
    pub comparison: ComparisonModel,
    pub scene_controls: SceneControlsModel,
    /// Every problem, shader or not, errors first.
    pub problems: ErrorPanelModel,
    /// One entry per pass, in pass order.
    pub uniforms: Vec<PassUniforms>,
    pub scene: ScenePanelModel,
    pub status: StatusModel,
    /// The probe panel, while one is open (Ctrl+click in the view).
    pub probe: Option<ProbePanelModel>,
    /// A loader job (preset, model, texture) is still running.
    pub loading: bool,
}

/// `path` relative to `root` when inside it, else as given.
pub fn display_path(path: &Path, root: Option<&Path>) -> String {
    root.and_then(|r| path.strip_prefix(r).ok())
        .unwrap_or(path)
        .display()
        .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diag::{Location, Origin};
    use crate::scene::{Material, Transform, mesh};

    #[test]
    fn excerpts_and_copied_locations() {
        let text = "a\r\nsecond line\nthird";
        assert_eq!(excerpt_line(text, 2).as_deref(), Some("second line"));
        assert_eq!(excerpt_line(text, 1).as_deref(), Some("a"));
        assert_eq!(excerpt_line(text, 0), None);
        assert_eq!(excerpt_line(text, 9), None);
        let d = Diagnostic::error(Origin::Naga, "bad").at(Location {
            file: "/p/shaders/x.frag".into(),
            line: 3,
            column: 2,
        });
        let e = ErrorEntry::new(d, Some(text));
        assert_eq!(e.excerpt.as_deref(), Some("third"));
        assert_eq!(e.location_text().as_deref(), Some("/p/shaders/x.frag:3:2"));
        assert_eq!(e.tag(), "naga");
        assert_eq!(
            e.open_action(),
            Some(crate::ui::UiAction::OpenInEditor {
                file: "/p/shaders/x.frag".into(),
                line: 3,
                column: 2
            })
        );
        let e = ErrorEntry::new(Diagnostic::error(Origin::Driver, "x"), Some(text));
        assert_eq!((e.excerpt.clone(), e.location_text()), (None, None));
        assert_eq!(e.open_action(), None);
        // A file without a position: the file alone, opened at its start.
        let mut e = ErrorEntry::of_kind(
            ProblemKind::Texture,
            Diagnostic::error(Origin::Workbench, "bad png"),
            None,
        );
        e.file = Some("/p/t.png".into());
        assert_eq!(e.location_text().as_deref(), Some("/p/t.png"));
        assert_eq!(e.tag(), "texture");
        assert!(matches!(
            e.open_action(),
            Some(crate::ui::UiAction::OpenInEditor {
                line: 1,
                column: 1,
                ..
            })
        ));
        assert_eq!(
            display_path(Path::new("/p/shaders/x.frag"), Some(Path::new("/p"))),
            "shaders/x.frag"
        );
        assert_eq!(
            display_path(Path::new("/q/x"), Some(Path::new("/p"))),
            "/q/x"
        );
    }

    #[test]
    fn values_resolve_like_the_engine() {
        use crate::ui::controls::{ActiveInfo, specs_from};
        let active = |name: &str, t: &str, semantic| ActiveInfo {
            name: name.into(),
            type_name: t.into(),
            size: 1,
            unit: None,
            semantic,
        };
        let defaults = [("a", vec![1.0]), ("b", vec![2.0]), ("c", vec![3.0])]
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect();
        let specs = specs_from(
            &[],
            &[
                active("a", "float", false),
                active("b", "float", false),
                active("c", "float", false),
                active("time", "float", true),
                active("m", "sampler2D", false),
            ],
            &defaults,
        );
        let overrides = BTreeMap::from([("a".to_string(), vec![10.0])]);
        let preset = BTreeMap::from([("a".to_string(), vec![20.0]), ("b".to_string(), vec![30.0])]);
        // `c` is material-fed here: the material beats its default.
        let materials = BTreeMap::from([(
            "c".to_string(),
            (Some(vec![0.25]), ValueSource::Material("steel".into())),
        )]);
        let v = UniformValues::resolve(&specs, &overrides, &materials, &preset);
        assert_eq!(
            v.current,
            BTreeMap::from([
                ("a".to_string(), vec![10.0]),
                ("b".to_string(), vec![30.0]),
                ("c".to_string(), vec![0.25]),
            ])
        );
        assert_eq!(v.overridden, BTreeSet::from(["a".to_string()]));
        assert_eq!(v.sources["a"], ValueSource::Override);
        assert_eq!(v.sources["b"], ValueSource::Preset);
        assert_eq!(v.sources["c"].label(), "material");
        let v = UniformValues::resolve(&specs, &BTreeMap::new(), &BTreeMap::new(), &preset);
        assert_eq!(v.sources["c"], ValueSource::Default);
        assert_eq!(v.current["c"], vec![3.0]);
    }

    #[test]
    fn reasons_for_unchecked() {
        let at = |line| Location {
            file: "/s/pbr.frag".into(),
            line,
            column: 5,
        };
        let reasons = vec![
            Unchecked {
                what: "`textureGather`".into(),
                location: Some(at(12)),
            },
            // The same construct twice on one line is one reason.
            Unchecked {
                what: "`textureGather`".into(),
                location: Some(at(12)),
            },
            Unchecked {
                what: "geometry shaders".into(),
                location: None,
            },
        ];
        assert_eq!(
            unchecked_reasons(&reasons),
            ["`textureGather` at pbr.frag:12", "geometry shaders"]
        );
        let v = PassVerdict {
            label: "forward".into(),
            vertex: Verdict::Ok,
            fragment: Verdict::Unchecked,
            reasons: vec![],
        };
        assert_eq!(v.verdict(), Verdict::Unchecked);
    }

    #[test]
    fn status_health_is_the_worst_of_verdicts_and_rows() {
        let pass = |fragment| PassVerdict {
            label: "forward".into(),
            vertex: Verdict::Ok,
            fragment,
            reasons: vec![],
        };
        let mut s = StatusModel {
            verdicts: vec![pass(Verdict::Ok)],
            ..StatusModel::default()
        };
        assert_eq!(s.health(), Health::Ok);
        s.warnings = 1;
        assert_eq!(s.health(), Health::Warning);
        // A failed screenshot is no shader verdict, yet the bar turns red.
        s.errors = 1;
        assert_eq!(s.health(), Health::Error);
        s.errors = 0;
        s.warnings = 0;
        s.verdicts.push(pass(Verdict::Unchecked));
        assert_eq!(s.health(), Health::Warning);
        s.verdicts.push(pass(Verdict::Error));
        assert_eq!(s.health(), Health::Error);
    }

    #[test]
    fn light_angles_round_trip() {
        let l = LightModel {
            azimuth_deg: 30.0,
            elevation_deg: 40.0,
            color: [1.0, 0.9, 0.8],
            intensity: 3.0,
        };
        let dir = l.direction();
        // The light travels downward for a positive elevation.
        assert!(dir.y < 0.0);
        let back = LightModel::from_direction(dir, Vec3::new(1.0, 0.9, 0.8), 3.0);
        assert!((back.azimuth_deg - 30.0).abs() < 1e-3, "{back:?}");
        assert!((back.elevation_deg - 40.0).abs() < 1e-3, "{back:?}");
        assert_eq!(back.color, l.color);
        // Same convention as presets.
        let preset = crate::preset::Light::default();
        let m = LightModel::from_direction(preset.direction, preset.color, preset.intensity);
        assert!((m.azimuth_deg - 45.0).abs() < 1e-3 && (m.elevation_deg - 45.0).abs() < 1e-3);
    }

    #[test]
    fn scene_model_lists_nodes_geometry_and_materials() {
        let mut scene = SceneStorage::new();
        let g = scene.add_geometry(mesh::cube(1.0));
        let mut m = Material::named("steel");
        m.textures.set(
            TextureSlot::Normal,
            Some(crate::scene::TextureRef::for_slot(
                "/t/n.png",
                TextureSlot::Normal,
            )),
        );
        let mi = scene.add_material(m);
        let t = Transform {
            rotation_euler_deg: Vec3::new(0.0, 30.0, 0.0),
            scale: Vec3::splat(2.0),
            ..Transform::IDENTITY
        };
        let root = scene.add_node("root", None, Transform::IDENTITY, None, None);
        let cube = scene.add_node("cube", Some(root), t, Some(g), Some(mi));
        let model = ScenePanelModel::from_scene(&scene);
        assert_eq!(model.nodes.len(), 2);
        assert_eq!(model.nodes[root].children, vec![cube]);
        let n = &model.nodes[cube];
        assert_eq!((n.rotation_deg, n.scale), ([0.0, 30.0, 0.0], [2.0; 3]));
        let geo = n.geometry.as_ref().unwrap();
        assert_eq!((geo.vertices, geo.triangles), (24, 12));
        assert!(geo.attributes.contains(&"normal"));
        let mat = &model.materials[n.material.unwrap()];
        assert_eq!(mat.name, "steel");
        assert_eq!(mat.textures.len(), 7);
        assert_eq!(
            mat.textures[2],
            (TextureSlot::Normal, Some(PathBuf::from("/t/n.png")))
        );
        assert!(mat.params.iter().any(|p| p.name == "roughness" && !p.color));
    }
}

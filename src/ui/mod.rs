//! The workbench's panels, apart from the window that hosts them.
//!
//! Everything here works on plain data: a panel function takes an
//! `&mut egui::Ui` and a model the window fills (values, lists, timings),
//! draws, and returns what the user asked for as [`UiAction`]s. It owns no
//! GL objects, threads or files and never changes the renderer itself; the
//! application (`crate::app::Workbench`) applies the actions; the window
//! only hosts the panels.
//!
//! - [`controls`]: which control each uniform gets ([`control_specs`]), pure.
//! - [`model`]: the models the workbench fills.
//! - [`panels`]: the egui drawing functions.

pub mod color;
pub mod controls;
pub mod model;
pub mod panels;

use std::path::PathBuf;

use crate::scene::TextureSlot;

pub use controls::{ColorSpace, ControlKind, ControlSpec, Element, control_specs, values_to_save};
pub use model::{
    ComparisonModel, ErrorEntry, ErrorPanelModel, GeometryInfo, Health, LightModel, MaterialModel,
    MaterialParam, NodeModel, PaneModel, PassTiming, PassUniforms, PassVerdict, PathCompletions,
    ProbePanelModel, ProblemKind, ReloadTiming, SceneControlsModel, ScenePanelModel, SplitView,
    StatusModel, ToolbarModel, UniformValues, ValueSource, ViewModel, WorkbenchModel,
};
pub use panels::{
    error_panel, scene_controls, scene_panel, status_bar, toolbar, uniform_panel, workbench,
};

/// What the user asked for. The workbench applies it; nothing in `ui` does.
#[derive(Debug, Clone, PartialEq)]
pub enum UiAction {
    /// A new value for a user uniform (all components; colours linear): an
    /// override for all objects, or, for a material-fed uniform with an
    /// object selected, that object's material.
    SetUniform { name: String, value: Vec<f32> },
    /// Drop the user's value in the panel's scope: the override, or the
    /// selected material's edit (back to the preset's value).
    ResetUniform { name: String },
    /// Bind another image file to a sampler (`None`: back to the default).
    SetTexture { name: String, file: Option<PathBuf> },
    /// Write the user's values into the preset where they take effect:
    /// `[uniforms]`, or the materials' entries
    /// (see [`crate::preset::save::save_values`]).
    SaveToPreset,
    /// Put `file:line:col` on the clipboard (the window's clipboard).
    CopyLocation(String),
    /// Open a file at a line and column in the user's editor.
    OpenInEditor {
        file: PathBuf,
        line: u32,
        column: u32,
    },
    /// Switch to the preset at this index of the list the window gave.
    SelectPreset(usize),
    /// Switch the model at this index of the list the window gave.
    SelectModel(usize),
    /// New light settings (angles in degrees, colour linear).
    SetLight(LightModel),
    /// Put the camera back where the preset has it.
    ResetCamera,
    /// Choose the object the uniform panel speaks for (its material takes
    /// edits of material-fed uniforms); `None`: all objects (edits are
    /// overrides).
    SelectNode(Option<usize>),
    /// New position, rotation (Euler XYZ, degrees) and scale for a scene node.
    SetNodeTransform {
        node: usize,
        position: [f32; 3],
        rotation_deg: [f32; 3],
        scale: [f32; 3],
    },
    /// A new value for a material parameter (`diffuse`, `roughness`, …;
    /// colours linear).
    SetMaterialParam {
        material: usize,
        name: &'static str,
        value: Vec<f32>,
    },
    /// Another image file for a material's texture slot (`None`: empty).
    SetMaterialTexture {
        material: usize,
        slot: TextureSlot,
        file: Option<PathBuf>,
    },
    /// Load this model file (from the model browser).
    OpenModel(PathBuf),
    /// A file dropped on the window, opened by its kind: `.obj` a model, an
    /// image the texture of the drop slot, `.hdr` the environment.
    DropFile(PathBuf),
    /// The texture slot a dropped image goes into.
    SelectDropSlot(TextureSlot),
    /// One lighting model, 2 to 4 side by side, or a wipe between two.
    SetSplitView(SplitView),
    /// Show the lighting model (the passes and `[uniforms]`) of the preset
    /// at this index of [`ComparisonModel::presets`] in a pane.
    SetPanePreset { pane: usize, preset: usize },
    /// Move the wipe's line (a fraction of the view's width, from its left).
    SetWipeDivider(f32),
    /// Save the view alone (no UI) as a PNG (F12).
    Screenshot,
    /// Export every pass's shaders (WGSL, SPIR-V, GLSL ES 3.00, GLSL 330,
    /// MSL, HLSL, each with its binding sidecar) into the preset's
    /// `export/` folder (docs/EXPORT.md).
    ExportShaders,
    /// Export one pass (the index of [`WorkbenchModel::uniforms`]): into
    /// the preset's `export/` folder, or one stage in one text format to
    /// the clipboard.
    ExportPass { pass: usize, to: ExportTo },
    /// Save the whole window, UI included (Shift+F12): the window reads its
    /// framebuffer after painting (see `Workbench::take_window_capture`).
    ScreenshotWithUi,
    /// Hide or show the panels (Tab).
    ToggleUi,
    /// Fullscreen on or off (F11).
    ToggleFullscreen,
    /// Stop or restart the `time`/`frame` clock.
    SetTimePaused(bool),
    /// Set the clock to this many seconds.
    ScrubTime(f32),
    /// The pointer over the view: its position in the window's pixels from
    /// the bottom-left (GL's y up), and the left and right buttons.
    Pointer {
        position: [f32; 2],
        left: bool,
        right: bool,
    },
    /// The window switched vsync (V): on or off, or why the driver refused.
    VsyncSet { on: bool, refused: Option<String> },
    /// The path field's text changed: list what it may go on to.
    CompletePath(String),
    /// Open the file the path field names (relative to the preset's
    /// folder), by its kind as a dropped file is.
    OpenPath(String),
    /// A click in the view (no drag), at the window's pixels from the
    /// bottom-left: select the object under it, or all objects where the
    /// click hits none.
    PickAt([f32; 2]),
    /// Ctrl+click in the view, at the window's pixels from the bottom-left:
    /// probe the pixel there (what its fragment shader computed, line by
    /// line); it reruns on reloads and tweaks until closed.
    ProbeAt([f32; 2]),
    /// Close the probe panel.
    CloseProbe,
}

/// Where [`UiAction::ExportPass`] puts its output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportTo {
    /// Every format of both stages, with sidecars, into `export/`.
    Folder,
    /// One stage's text in one format, on the clipboard (SPIR-V is binary:
    /// folder only).
    Clipboard {
        stage: crate::stage::Stage,
        format: crate::export::Format,
    },
}

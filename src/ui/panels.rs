//! The panels: each draws a model into an [`egui::Ui`] and returns the
//! user's requests as [`UiAction`]s. No panel changes its model; the window
//! applies the actions and passes the new state next frame.
//!
//! Where a panel needs to remember something between frames that only the
//! UI cares about (the scene panel's tab, the selected node), it keeps it in
//! egui's memory under the panel's id.

use std::path::{Path, PathBuf};

use egui::{
    Button, CollapsingHeader, Color32, ComboBox, DragValue, Frame, Grid, RichText, Sense, Slider,
    Stroke, Ui,
};

use crate::diag::Severity;
use crate::glsl::validate::Verdict;
use crate::scene::TextureSlot;

use super::controls::{ControlKind, ControlSpec, Element, linear_to_srgb, srgb_hex};
use super::model::{
    ComparisonModel, ErrorEntry, ErrorPanelModel, Health, LightModel, MaterialModel, NodeModel,
    PathCompletions, SceneControlsModel, ScenePanelModel, SplitView, StatusModel, ToolbarModel,
    UniformValues, ValueSource, WorkbenchModel, display_path,
};
use super::{ExportTo, UiAction};

const ERROR_COLOR: Color32 = Color32::from_rgb(0xf0, 0x50, 0x50);
const WARNING_COLOR: Color32 = Color32::from_rgb(0xe8, 0xb0, 0x30);
const NOTE_COLOR: Color32 = Color32::from_rgb(0x80, 0xa8, 0xd8);
const OK_COLOR: Color32 = Color32::from_rgb(0x60, 0xc0, 0x60);

// ---- uniforms ----

/// One control per visible spec with the value in effect for the objects
/// in scope and where it comes from, a reset button for each editable one,
/// engine-fed values read-only, `@hidden` ones in a collapsed section; on
/// top, the pass's name, what the panel edits and a "Save to preset"
/// button.
pub fn uniform_panel(
    ui: &mut Ui,
    pass: &str,
    specs: &[ControlSpec],
    values: &UniformValues,
) -> Vec<UiAction> {
    pass_panel(ui, pass, None, specs, values)
}

/// The uniform panel of the pass at `index` of the model, with its export
/// menu when it has `shaders` (their file names).
fn pass_panel(
    ui: &mut Ui,
    pass: &str,
    export: Option<(usize, &[String; 2])>,
    specs: &[ControlSpec],
    values: &UniformValues,
) -> Vec<UiAction> {
    let mut actions = Vec::new();
    ui.horizontal(|ui| {
        ui.strong(if pass.is_empty() {
            "Uniforms".to_string()
        } else {
            format!("Uniforms · {pass} pass")
        });
        if let Some((index, shaders)) = export {
            export_menu(ui, index, shaders, &mut actions);
        }
        let save = ui
            .add_enabled(values.can_save, Button::new("Save to preset"))
            .on_hover_text(
                "Write the edited values where they take effect: the materials' \
                 entries, or the preset's [uniforms]",
            )
            .on_disabled_hover_text("The preset has no file to save to");
        if save.clicked() {
            actions.push(UiAction::SaveToPreset);
        }
    });
    ui.horizontal(|ui| match &values.scope {
        Some(scope) => {
            ui.label(format!("Editing: {scope}"));
            if ui
                .small_button("All objects")
                .on_hover_text("Edit every object: values become overrides")
                .clicked()
            {
                actions.push(UiAction::SelectNode(None));
            }
        }
        None => {
            ui.label("Editing: all objects")
                .on_hover_text("Values set here override every material; pick a node in the scene to edit its material");
        }
    });
    let (hidden, shown): (Vec<&ControlSpec>, Vec<&ControlSpec>) =
        specs.iter().partition(|s| s.hidden);
    if shown.is_empty() {
        ui.weak("No uniforms to edit.");
    } else {
        uniform_grid(ui, "uniforms", &shown, values, &mut actions);
    }
    if !hidden.is_empty() {
        CollapsingHeader::new(format!("Hidden ({})", hidden.len()))
            .id_salt("hidden_uniforms")
            .default_open(false)
            .show(ui, |ui| {
                uniform_grid(ui, "hidden_uniforms_grid", &hidden, values, &mut actions);
            });
    }
    actions
}

/// A pass's Export menu: the whole pass into `export/`, or one stage in a
/// text format to the clipboard.
fn export_menu(ui: &mut Ui, pass: usize, shaders: &[String; 2], actions: &mut Vec<UiAction>) {
    use crate::export::Format;
    use crate::stage::Stage;
    ui.menu_button("Export", |ui| {
        if ui
            .button("All formats to export/")
            .on_hover_text(
                "WGSL, SPIR-V, GLSL ES 3.00, GLSL 330, MSL and HLSL of both stages, \
                 with binding sidecars, into the preset's export/ folder",
            )
            .clicked()
        {
            actions.push(UiAction::ExportPass {
                pass,
                to: ExportTo::Folder,
            });
            ui.close();
        }
        for (stage, file) in [Stage::Vertex, Stage::Fragment].into_iter().zip(shaders) {
            ui.menu_button(format!("Copy {file} as"), |ui| {
                for format in Format::ALL.into_iter().filter(|f| *f != Format::Spv) {
                    if ui.button(format.title()).clicked() {
                        actions.push(UiAction::ExportPass {
                            pass,
                            to: ExportTo::Clipboard { stage, format },
                        });
                        ui.close();
                    }
                }
            });
        }
    });
}

/// The pixel probe: the colours the GPU and the probe found, then every
/// line that ran with what it assigned; a click on a value shows the
/// expression it was computed by.
pub fn probe_panel(ui: &mut Ui, model: &super::ProbePanelModel) -> Vec<UiAction> {
    let mut actions = Vec::new();
    let [x, y] = model.pixel;
    ui.horizontal(|ui| {
        ui.strong(format!("Probe · pixel {x},{y}"));
        if ui
            .small_button("close")
            .on_hover_text("Ctrl+click in the view probes another pixel")
            .clicked()
        {
            actions.push(UiAction::CloseProbe);
        }
    });
    if let Some(e) = &model.error {
        ui.colored_label(Color32::from_rgb(230, 90, 80), e);
        return actions;
    }
    let Some(report) = &model.report else {
        ui.weak("Probing…");
        return actions;
    };
    let Some(object) = &report.object else {
        ui.weak("No object covers this pixel (the background)");
        return actions;
    };
    ui.label(format!("{} · triangle {}", object.name, object.triangle));
    let colour_row = |ui: &mut Ui, label: &str, rgba: Option<[u8; 4]>| {
        ui.horizontal(|ui| {
            ui.label(label);
            match rgba {
                Some([r, g, b, a]) => {
                    let (rect, _) = ui.allocate_exact_size(egui::vec2(24.0, 14.0), Sense::hover());
                    ui.painter().rect_filled(
                        rect,
                        2.0,
                        Color32::from_rgba_unmultiplied(r, g, b, a),
                    );
                    ui.monospace(format!("{r} {g} {b} {a}"));
                }
                None => {
                    ui.weak("-");
                }
            }
        });
    };
    colour_row(ui, "GPU  ", report.gpu_rgba8);
    colour_row(ui, "probe", report.probe_rgba8);
    for f in &report.flags {
        ui.colored_label(
            Color32::from_rgb(230, 160, 60),
            format!("{}:{}: {}", file_name(&f.file), f.line, f.what),
        );
    }
    for n in &report.not_modelled {
        ui.weak(format!("not modelled: {n}"));
    }
    let open_id = egui::Id::unique("probe-open-value");
    let mut open: Option<(usize, usize)> = ui.data(|d| d.get_temp(open_id));
    egui::ScrollArea::vertical()
        .id_salt("probe-lines")
        .max_height(320.0)
        .show(ui, |ui| {
            for (i, line) in report.lines.iter().enumerate() {
                ui.monospace(format!("{}:{}", file_name(&line.file), line.line));
                for (j, v) in line.values.iter().enumerate() {
                    let at = if v.iterations.is_empty() {
                        String::new()
                    } else {
                        format!("  [{}]", join(&v.iterations))
                    };
                    let text = format!("  {} {} = {}{at}", v.type_name, v.name, v.value);
                    let selected = open == Some((i, j));
                    ui.horizontal(|ui| {
                        if ui
                            .selectable_label(selected, RichText::new(text).monospace())
                            .on_hover_text("Show the expression it was computed by")
                            .clicked()
                        {
                            open = if selected { None } else { Some((i, j)) };
                        }
                        if let Some(rgb) = v.rgb {
                            // The stored components as 8-bit colour (a
                            // value past 0..1 shows clamped).
                            let byte = |c: f32| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
                            let (rect, _) =
                                ui.allocate_exact_size(egui::vec2(14.0, 14.0), Sense::hover());
                            ui.painter().rect_filled(
                                rect,
                                2.0,
                                Color32::from_rgb(byte(rgb[0]), byte(rgb[1]), byte(rgb[2])),
                            );
                        }
                    });
                    if open == Some((i, j)) {
                        ui.weak(format!("      = {}", v.expression));
                    }
                }
            }
        });
    ui.data_mut(|d| match open {
        Some(at) => {
            d.insert_temp(open_id, at);
        }
        None => d.remove::<(usize, usize)>(open_id),
    });
    actions
}

fn file_name(path: &str) -> &str {
    path.rsplit(['/', '\\']).next().unwrap_or(path)
}

fn join(iterations: &[u32]) -> String {
    iterations
        .iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

fn uniform_grid(
    ui: &mut Ui,
    id: &str,
    specs: &[&ControlSpec],
    values: &UniformValues,
    actions: &mut Vec<UiAction>,
) {
    // egui sizes a grid's columns from its previous frame, and lays out a
    // grid it has not seen before in a hidden pass first. Rows that change
    // (a reload adds a uniform) make a new grid, so the first frame shown
    // is never drawn with the old widths.
    let rows: Vec<(&str, &str)> = specs
        .iter()
        .map(|s| (s.name.as_str(), s.label.as_str()))
        .collect();
    Grid::new((id, rows))
        .num_columns(3)
        .striped(true)
        .spacing([8.0, 4.0])
        .show(ui, |ui| {
            for spec in specs {
                uniform_rows(ui, spec, values, actions);
            }
        });
}

/// The value a spec shows: the current one, else the default, sized to the spec.
fn value_of(spec: &ControlSpec, values: &UniformValues) -> Vec<f32> {
    let n = spec.components();
    let mut v = values
        .current
        .get(&spec.name)
        .or(spec.default.as_ref())
        .cloned()
        .unwrap_or_default();
    if v.len() == 1 && n > 1 {
        v = vec![v[0]; n];
    }
    v.resize(n, 0.0);
    v
}

fn uniform_rows(
    ui: &mut Ui,
    spec: &ControlSpec,
    values: &UniformValues,
    actions: &mut Vec<UiAction>,
) {
    let value = value_of(spec, values);
    let per = spec.kind.components();
    // Samplers take one row whatever their array length.
    let rows = if per == 0 { 1 } else { spec.elements() };
    for element in 0..rows {
        let label = if spec.array_len.is_some() && per > 0 {
            format!("{}[{element}]", spec.label)
        } else {
            spec.label.clone()
        };
        label_cell(ui, spec, &label);
        let slice = &value[element * per..(element + 1) * per];
        let source = values.sources.get(&spec.name);
        // Never a made-up zero: a value that differs per object (a
        // material's, the world matrix) shows once an object is selected.
        // A sampler has no components: the engine binds one texture for all.
        let differs = per > 0
            && matches!(source, Some(ValueSource::Materials | ValueSource::Engine))
            && !values.current.contains_key(&spec.name);
        ui.push_id((&spec.name, element), |ui| {
            if differs {
                ui.weak("differs per object")
                    .on_hover_text("Select an object to see the value it is drawn with");
            } else if let Some(new) = control_cell(ui, spec, slice, values, actions) {
                let mut whole = value.clone();
                whole[element * per..(element + 1) * per].copy_from_slice(&new);
                actions.push(UiAction::SetUniform {
                    name: spec.name.clone(),
                    value: whole,
                });
            }
        });
        let resettable = !spec.read_only() && !matches!(spec.kind, ControlKind::Texture { .. });
        if element == 0 && spec.semantic {
            ui.weak("engine")
                .on_hover_text("Fed by the engine every frame; not editable here");
        } else if element == 0 && resettable && spec.active {
            ui.horizontal(|ui| {
                if let Some(source) = source {
                    ui.weak(RichText::new(source.label()).small())
                        .on_hover_text(source_tip(source));
                }
                let changed = values.overridden.contains(&spec.name);
                let reset = ui
                    .add_enabled(changed, Button::new("reset").small())
                    .on_hover_text(
                        "Drop the edit: back to the material's, the preset's or the shader's value",
                    );
                if reset.clicked() {
                    actions.push(UiAction::ResetUniform {
                        name: spec.name.clone(),
                    });
                }
            });
        } else {
            ui.label("");
        }
        ui.end_row();
    }
}

/// What a source label means, for its tooltip.
fn source_tip(source: &ValueSource) -> String {
    let text = match source {
        ValueSource::Override => "Set for every object; beats materials and the preset",
        ValueSource::Material(name) => {
            let name = if name.is_empty() { "default" } else { name };
            return format!(
                "Material {name}, the selected object's (edits change every object sharing it)"
            );
        }
        ValueSource::Materials => "Each object's material",
        ValueSource::Preset => "The preset's [uniforms]",
        ValueSource::Default => "The shader's @default or initialiser",
        ValueSource::Engine => "Fed by the engine every frame",
        ValueSource::Unset => "Nothing sets it: zero",
    };
    text.to_string()
}

fn label_cell(ui: &mut Ui, spec: &ControlSpec, label: &str) {
    let text = if spec.active {
        RichText::new(label)
    } else {
        RichText::new(label).weak()
    };
    let response = ui.label(text);
    let mut tip = format!("{}: {}", spec.name, spec.glsl_type);
    if let Some(n) = spec.array_len {
        tip.push_str(&format!("[{n}]"));
    }
    if spec.semantic {
        tip.push_str("\nfed by the engine (read-only)");
    }
    if !spec.active {
        tip.push_str("\nunused: the driver removed it from the linked program");
    }
    if let ControlKind::Color { .. } = spec.kind {
        tip.push_str("\nstored as linear RGB; the picker and hex show sRGB");
    }
    if let Some((file, line)) = &spec.declared_at {
        let name = file.file_name().map_or_else(
            || file.display().to_string(),
            |n| n.to_string_lossy().into(),
        );
        tip.push_str(&format!("\ndeclared at {name}:{line}"));
    }
    response.on_hover_text(tip);
}

/// Draws one element's control; returns its new value when the user changed it.
fn control_cell(
    ui: &mut Ui,
    spec: &ControlSpec,
    value: &[f32],
    values: &UniformValues,
    actions: &mut Vec<UiAction>,
) -> Option<Vec<f32>> {
    if !spec.active {
        ui.weak("unused");
        return None;
    }
    if let ControlKind::Texture { slot } = spec.kind {
        texture_cell(ui, spec, slot, values, actions);
        return None;
    }
    if spec.read_only() {
        read_only_cell(ui, spec, value);
        return None;
    }
    match spec.kind {
        ControlKind::Slider {
            min,
            max,
            step,
            log,
        } => {
            let mut v = value[0];
            let mut slider = Slider::new(&mut v, min..=max)
                .logarithmic(log)
                .clamping(egui::SliderClamping::Edits);
            if let Some(s) = step {
                slider = slider.step_by(s as f64);
            }
            ui.add(slider).changed().then(|| vec![v])
        }
        ControlKind::IntSlider { min, max } => {
            let mut v = value[0].round() as i32;
            ui.add(Slider::new(&mut v, min..=max).clamping(egui::SliderClamping::Edits))
                .changed()
                .then(|| vec![v as f32])
        }
        ControlKind::IntDrag { unsigned } => {
            let mut v = value[0].round() as i64;
            let mut drag = DragValue::new(&mut v).speed(0.1);
            if unsigned {
                drag = drag.range(0..=i64::from(u32::MAX));
            }
            ui.add(drag).changed().then(|| vec![v as f32])
        }
        ControlKind::Checkbox => {
            let mut b = value[0] != 0.0;
            ui.checkbox(&mut b, "")
                .changed()
                .then(|| vec![f32::from(u8::from(b))])
        }
        ControlKind::Vector { element, range, .. } => vector_cell(ui, value, element, range),
        ControlKind::Color { alpha, .. } => {
            let new = color_cell(ui, value, alpha);
            ui_hex(ui, new.as_deref().unwrap_or(value));
            new
        }
        ControlKind::Matrix { .. } | ControlKind::Texture { .. } | ControlKind::Unsupported => None,
    }
}

fn vector_cell(
    ui: &mut Ui,
    value: &[f32],
    element: Element,
    range: Option<(f32, f32)>,
) -> Option<Vec<f32>> {
    let mut out = value.to_vec();
    let mut changed = false;
    ui.horizontal(|ui| {
        for v in out.iter_mut() {
            match element {
                Element::Bool => {
                    let mut b = *v != 0.0;
                    if ui.checkbox(&mut b, "").changed() {
                        *v = f32::from(u8::from(b));
                        changed = true;
                    }
                }
                Element::Int | Element::Uint => {
                    let mut i = v.round() as i64;
                    let mut drag = DragValue::new(&mut i).speed(0.1);
                    if element == Element::Uint {
                        drag = drag.range(0..=i64::from(u32::MAX));
                    }
                    if ui.add(drag).changed() {
                        *v = i as f32;
                        changed = true;
                    }
                }
                Element::Float => {
                    let speed = range.map_or(0.01, |(lo, hi)| ((hi - lo) / 200.0) as f64);
                    let mut drag = DragValue::new(v).speed(speed).max_decimals(3);
                    if let Some((lo, hi)) = range {
                        drag = drag.range(lo..=hi);
                    }
                    changed |= ui.add(drag).changed();
                }
            }
        }
    });
    changed.then_some(out)
}

fn color_cell(ui: &mut Ui, value: &[f32], alpha: bool) -> Option<Vec<f32>> {
    let mut c: Vec<f32> = (0..if alpha { 4 } else { 3 })
        .map(|i| value.get(i).copied().unwrap_or(1.0))
        .collect();
    super::color::color_edit(ui, &mut c).changed().then_some(c)
}

fn ui_hex(ui: &mut Ui, linear: &[f32]) {
    ui.monospace(srgb_hex(linear))
        .on_hover_text("sRGB of the stored linear value");
}

/// A colour swatch for a linear colour.
fn swatch(ui: &mut Ui, linear: &[f32]) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(24.0, 14.0), Sense::hover());
    let byte =
        |i: usize| (linear_to_srgb(linear.get(i).copied().unwrap_or(0.0)) * 255.0).round() as u8;
    ui.painter()
        .rect_filled(rect, 2.0, Color32::from_rgb(byte(0), byte(1), byte(2)));
}

fn numbers(v: &[f32]) -> String {
    v.iter()
        .map(|x| format!("{x:.3}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn read_only_cell(ui: &mut Ui, spec: &ControlSpec, value: &[f32]) {
    match spec.kind {
        ControlKind::Color { .. } => {
            ui.horizontal(|ui| {
                swatch(ui, value);
                ui.monospace(numbers(value));
            });
        }
        ControlKind::Matrix { columns, rows } => {
            ui.vertical(|ui| {
                for r in 0..rows {
                    let row: Vec<f32> = (0..columns)
                        .map(|c| value.get(c * rows + r).copied().unwrap_or(0.0))
                        .collect();
                    ui.monospace(numbers(&row));
                }
            });
        }
        ControlKind::Checkbox => {
            ui.monospace(if value[0] != 0.0 { "true" } else { "false" });
        }
        ControlKind::IntSlider { .. } | ControlKind::IntDrag { .. } => {
            ui.monospace(format!("{}", value[0].round() as i64));
        }
        ControlKind::Unsupported => {
            ui.weak(format!("({} not editable)", spec.glsl_type));
        }
        _ => {
            ui.monospace(numbers(value));
        }
    }
}

fn texture_cell(
    ui: &mut Ui,
    spec: &ControlSpec,
    slot: Option<u32>,
    values: &UniformValues,
    actions: &mut Vec<UiAction>,
) {
    let unit = slot.map_or_else(String::new, |u| format!("unit {u}"));
    if spec.semantic {
        ui.weak(if unit.is_empty() {
            "engine's texture".to_string()
        } else {
            unit
        });
        return;
    }
    let root = values.root.as_deref();
    let current = values.textures.get(&spec.name);
    let shown = current.map_or_else(|| "default".to_string(), |p| display_path(p, root));
    ui.horizontal(|ui| {
        ComboBox::from_id_salt(("texture", &spec.name))
            .selected_text(shown)
            .show_ui(ui, |ui| {
                if ui.selectable_label(current.is_none(), "default").clicked() && current.is_some()
                {
                    actions.push(UiAction::SetTexture {
                        name: spec.name.clone(),
                        file: None,
                    });
                }
                for file in &values.image_files {
                    let selected = current == Some(file);
                    if ui
                        .selectable_label(selected, display_path(file, root))
                        .clicked()
                        && !selected
                    {
                        actions.push(UiAction::SetTexture {
                            name: spec.name.clone(),
                            file: Some(file.clone()),
                        });
                    }
                }
            });
        ui.weak(unit);
    });
}

// ---- errors ----

fn severity_color(s: Severity) -> Color32 {
    match s {
        Severity::Error => ERROR_COLOR,
        Severity::Warning => WARNING_COLOR,
        Severity::Note => NOTE_COLOR,
    }
}

/// The caret line under an excerpt: spaces up to `column` (1-based, bytes;
/// tabs kept so they line up), then `^` and `~` over `length` bytes.
pub fn caret_line(excerpt: &str, column: u32, length: u32) -> String {
    let start = (column.max(1) as usize - 1).min(excerpt.len());
    let mut out: String = excerpt
        .char_indices()
        .take_while(|(i, _)| *i < start)
        .map(|(_, c)| if c == '\t' { '\t' } else { ' ' })
        .collect();
    out.push('^');
    let rest = excerpt[start..].chars().count();
    let tildes = (length as usize)
        .saturating_sub(1)
        .min(rest.saturating_sub(1));
    out.extend(std::iter::repeat_n('~', tildes));
    out
}

/// The excerpt block: `line | source` over `     | ^~~`, with the line's
/// leading whitespace dropped (the caret moves with it).
pub fn excerpt_text(excerpt: &str, line: u32, column: u32, length: u32) -> String {
    let trimmed = excerpt.trim_start();
    let dropped = (excerpt.len() - trimmed.len()) as u32;
    let column = if column > dropped {
        column - dropped
    } else {
        1
    };
    let number = line.to_string();
    let gutter = " ".repeat(number.len());
    format!(
        "{number} | {trimmed}\n{gutter} | {}",
        caret_line(trimmed, column, length)
    )
}

/// Every problem with its tag, `file:line:col`, its message and notes (the
/// include chain), the source line with a caret, and buttons copying the
/// location and opening it in the editor; a banner when the last good
/// program is still running.
pub fn error_panel(ui: &mut Ui, model: &ErrorPanelModel) -> Vec<UiAction> {
    let mut actions = Vec::new();
    if model.stale {
        Frame::new()
            .fill(Color32::from_rgb(0x50, 0x18, 0x18))
            .stroke(Stroke::new(1.0, ERROR_COLOR))
            .inner_margin(6.0)
            .corner_radius(3.0)
            .show(ui, |ui| {
                let text = if model.placeholder {
                    "Build failed: a grey placeholder draws until the shader builds"
                } else {
                    "Build failed: the last good program is still running"
                };
                ui.label(RichText::new(text).color(Color32::WHITE).strong());
            });
    }
    if model.entries.is_empty() {
        if !model.stale {
            ui.label(RichText::new("No problems").color(OK_COLOR));
        }
        return actions;
    }
    let root = model.root.as_deref();
    for (i, entry) in model.entries.iter().enumerate() {
        if i > 0 {
            ui.separator();
        }
        ui.push_id(i, |ui| diagnostic_entry(ui, entry, root, &mut actions));
    }
    actions
}

fn diagnostic_entry(
    ui: &mut Ui,
    entry: &ErrorEntry,
    root: Option<&Path>,
    actions: &mut Vec<UiAction>,
) {
    let d = &entry.diagnostic;
    ui.horizontal_wrapped(|ui| {
        ui.label(
            RichText::new(d.severity.as_str())
                .color(severity_color(d.severity))
                .strong(),
        );
        ui.weak(format!("[{}]", entry.tag()));
        let shown = match (&d.location, &entry.file) {
            (Some(loc), _) => Some(format!(
                "{}:{}:{}",
                display_path(&loc.file, root),
                loc.line,
                loc.column
            )),
            (None, Some(file)) => Some(display_path(file, root)),
            (None, None) => None,
        };
        if let Some(shown) = shown {
            ui.monospace(shown);
            if ui
                .small_button("copy")
                .on_hover_text("Copy file:line:col")
                .clicked()
                && let Some(text) = entry.location_text()
            {
                actions.push(UiAction::CopyLocation(text));
            }
            if ui
                .small_button("open")
                .on_hover_text("Open in the editor ($VISUAL, $EDITOR or --editor)")
                .clicked()
                && let Some(open) = entry.open_action()
            {
                actions.push(open);
            }
        }
    });
    ui.label(&d.message);
    for note in &d.notes {
        ui.weak(format!("note: {note}"));
    }
    if let (Some(excerpt), Some(loc)) = (&entry.excerpt, &d.location) {
        ui.add(
            egui::Label::new(
                RichText::new(excerpt_text(excerpt, loc.line, loc.column, d.length)).monospace(),
            )
            .wrap_mode(egui::TextWrapMode::Extend),
        );
    }
}

// ---- status bar ----

/// fps, frame time, GPU time per pass, the last reload's latency with its
/// breakdown, naga's verdict per pass (with why a stage is unchecked).
pub fn status_bar(ui: &mut Ui, model: &StatusModel) -> Vec<UiAction> {
    ui.horizontal_wrapped(|ui| {
        // First, in the colour of the worst verdict: what needs a look.
        let (color, text) = match model.health() {
            Health::Ok => (OK_COLOR, "ok".to_string()),
            Health::Warning => (WARNING_COLOR, counted(model.errors, model.warnings)),
            Health::Error => (ERROR_COLOR, counted(model.errors, model.warnings)),
        };
        ui.label(RichText::new(format!("● {text}")).color(color).monospace());
        ui.separator();
        ui.monospace(format!("{:.0} fps", model.fps));
        ui.monospace(format!("{:.2} ms", model.frame_ms));
        if !model.passes.is_empty() {
            ui.separator();
            let gpu = model
                .passes
                .iter()
                .map(|p| match p.gpu_ms {
                    Some(ms) => format!("{} {ms:.2}", p.label),
                    None => format!("{} -", p.label),
                })
                .collect::<Vec<_>>()
                .join(" · ");
            ui.monospace(format!("GPU ms: {gpu}"));
        }
        if let Some(r) = &model.reload {
            ui.separator();
            let steps = r
                .stages
                .iter()
                .map(|(name, ms)| format!("{name} {ms:.1}"))
                .collect::<Vec<_>>()
                .join(" · ");
            let text = if steps.is_empty() {
                format!("reload {:.1} ms", r.total_ms)
            } else {
                format!("reload {:.1} ms ({steps})", r.total_ms)
            };
            ui.monospace(text);
        }
        for v in &model.verdicts {
            ui.separator();
            let verdict = v.verdict();
            let color = match verdict {
                Verdict::Ok => OK_COLOR,
                Verdict::Unchecked => WARNING_COLOR,
                Verdict::Error => ERROR_COLOR,
            };
            let mut text = format!("naga {}: {}", v.label, verdict.as_str());
            if verdict == Verdict::Unchecked && !v.reasons.is_empty() {
                text.push_str(&format!(" ({})", v.reasons.join("; ")));
            }
            ui.label(RichText::new(text).color(color).monospace())
                .on_hover_text(format!(
                    "vertex: {}, fragment: {}",
                    v.vertex.as_str(),
                    v.fragment.as_str()
                ));
        }
    });
    Vec::new()
}

/// `2 errors · 1 warning`; `unchecked` when only a verdict is at fault.
fn counted(errors: usize, warnings: usize) -> String {
    let plural = |n: usize, one: &str| {
        if n == 1 {
            format!("1 {one}")
        } else {
            format!("{n} {one}s")
        }
    };
    match (errors, warnings) {
        (0, 0) => "see the verdicts".to_string(),
        (e, 0) => plural(e, "error"),
        (0, w) => plural(w, "warning"),
        (e, w) => format!("{} · {}", plural(e, "error"), plural(w, "warning")),
    }
}

// ---- the whole workbench ----

/// Every panel of the workbench around the view: the status bar below,
/// the side panel (toolbar, scene controls, problems, uniforms, scene) on
/// the right. Returns the actions and the rect left for the view, in points.
pub fn workbench(ui: &mut Ui, model: &WorkbenchModel) -> (Vec<UiAction>, egui::Rect) {
    let mut actions = Vec::new();
    if !model.view.ui_hidden {
        egui::Panel::bottom("status").show(ui, |ui| actions.extend(status_bar(ui, &model.status)));
        egui::Panel::right("workbench")
            .resizable(true)
            .default_size(340.0)
            .size_range(220.0..=900.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    actions.extend(toolbar(ui, &model.toolbar));
                    actions.extend(clock(ui, &model.view));
                    ui.separator();
                    actions.extend(scene_controls(ui, &model.scene_controls));
                    if model.loading {
                        ui.weak("Loading…");
                    }
                    ui.separator();
                    if let Some(probe) = &model.probe {
                        actions.extend(probe_panel(ui, probe));
                        ui.separator();
                    }
                    if !model.problems.entries.is_empty() || model.problems.stale {
                        actions.extend(error_panel(ui, &model.problems));
                        ui.separator();
                    }
                    for (i, pass) in model.uniforms.iter().enumerate() {
                        if pass.specs.iter().any(|s| !s.hidden) {
                            ui.push_id(i, |ui| {
                                actions.extend(pass_panel(
                                    ui,
                                    &pass.pass,
                                    pass.shaders.as_ref().map(|s| (i, s)),
                                    &pass.specs,
                                    &pass.values,
                                ))
                            });
                        }
                    }
                    ui.separator();
                    CollapsingHeader::new("Scene")
                        .show(ui, |ui| actions.extend(scene_panel(ui, &model.scene)));
                });
            });
    }
    let view = ui.available_rect_before_wrap();
    if !model.view.ui_hidden {
        actions.extend(comparison_overlay(ui, view, &model.comparison));
    }
    if let Some(text) = &model.view.toast {
        egui::Area::new(ui.scope_id().with("toast"))
            .anchor(
                egui::Align2::LEFT_BOTTOM,
                egui::vec2(view.min.x + 8.0, -8.0),
            )
            .interactable(false)
            .show(ui.ctx(), |ui| {
                Frame::popup(ui.style()).show(ui, |ui| ui.label(text));
            });
    }
    (actions, view)
}

/// The `time`/`frame` clock: pause and scrub.
pub fn clock(ui: &mut Ui, model: &super::model::ViewModel) -> Vec<UiAction> {
    let mut actions = Vec::new();
    ui.horizontal(|ui| {
        ui.label("Time:");
        let text = if model.paused { "Play" } else { "Pause" };
        if ui.button(text).clicked() {
            actions.push(UiAction::SetTimePaused(!model.paused));
        }
        let mut time = model.time;
        let scrub = ui.add(
            DragValue::new(&mut time)
                .speed(0.01)
                .range(0.0..=f32::MAX)
                .suffix(" s"),
        );
        if scrub.changed() {
            actions.push(UiAction::ScrubTime(time));
        }
    });
    ui.weak("Tab hides the UI · F11 fullscreen · F12 saves the view · Shift+F12 the window");
    actions
}

// ---- comparison ----

/// Over the view (`view`, in points): each pane's label, a picker of the
/// preset whose lighting model it shows; in a wipe, the draggable line.
pub fn comparison_overlay(ui: &mut Ui, view: egui::Rect, model: &ComparisonModel) -> Vec<UiAction> {
    let mut actions = Vec::new();
    if model.split == SplitView::Single {
        return actions;
    }
    let wipe = model.split == SplitView::Wipe;
    let line_x = view.min.x + view.width() * model.divider.clamp(0.0, 1.0);
    let columns = model.split.pane_columns(view.min.x, view.width());
    for (pane, (state, [left, span])) in model.panes.iter().zip(columns).enumerate() {
        // A wipe's right-hand model is labelled right of the line.
        let (x, room) = match (wipe, pane) {
            (true, 0) => (left, line_x - left),
            (true, _) => (line_x, view.max.x - line_x),
            _ => (left, span),
        };
        // The label stays within its pane: a long name is cut short (the
        // whole name is in the picker and on hover).
        let label_width = (room - 40.0).max(40.0);
        egui::Area::new(ui.scope_id().with(("pane label", pane)))
            .fixed_pos(egui::pos2(x + 6.0, view.min.y + 6.0))
            .show(ui.ctx(), |ui| {
                ui.set_max_width(label_width + 24.0);
                Frame::popup(ui.style()).show(ui, |ui| {
                    ui.horizontal(|ui| {
                        ComboBox::from_id_salt(("pane preset", pane))
                            .selected_text(RichText::new(&state.label).strong())
                            .width(label_width)
                            .truncate()
                            .show_ui(ui, |ui| {
                                for (index, name) in model.presets.iter().enumerate() {
                                    let chosen = state.preset == Some(index);
                                    if ui.selectable_label(chosen, name).clicked() && !chosen {
                                        actions.push(UiAction::SetPanePreset {
                                            pane,
                                            preset: index,
                                        });
                                    }
                                }
                            });
                        if state.loading {
                            ui.weak("loading…");
                        }
                    });
                });
            });
    }
    if wipe {
        // An area of its own, so that the window sees the pointer is egui's
        // over the line and leaves the camera alone.
        let handle = egui::vec2(10.0, view.height());
        egui::Area::new(ui.scope_id().with("wipe line"))
            .fixed_pos(egui::pos2(line_x - handle.x / 2.0, view.min.y))
            .show(ui.ctx(), |ui| {
                let (rect, response) = ui.allocate_exact_size(handle, Sense::drag());
                let response = response.on_hover_cursor(egui::CursorIcon::ResizeHorizontal);
                if response.dragged()
                    && let Some(pointer) = response.interact_pointer_pos()
                    && view.width() > 0.0
                {
                    let fraction = ((pointer.x - view.min.x) / view.width()).clamp(0.0, 1.0);
                    actions.push(UiAction::SetWipeDivider(fraction));
                }
                let x = rect.center().x;
                ui.painter().line_segment(
                    [egui::pos2(x, rect.min.y), egui::pos2(x, rect.max.y)],
                    Stroke::new(2.0, Color32::WHITE),
                );
            });
    }
    actions
}

// ---- toolbar ----

/// The view's choice (one lighting model, 2 to 4 panes, a wipe) and the
/// screenshot button (F12 is the window's own shortcut).
pub fn toolbar(ui: &mut Ui, model: &ToolbarModel) -> Vec<UiAction> {
    let mut actions = Vec::new();
    ui.horizontal(|ui| {
        ui.label("View:");
        for split in SplitView::ALL {
            if ui
                .selectable_label(model.split == split, split.label())
                .clicked()
                && model.split != split
            {
                actions.push(UiAction::SetSplitView(split));
            }
        }
        ui.separator();
        if ui
            .button("Screenshot")
            .on_hover_text("Save a PNG of the view (F12)")
            .clicked()
        {
            actions.push(UiAction::Screenshot);
        }
        if ui
            .button("Export shaders")
            .on_hover_text(
                "Write every pass's shaders as WGSL, SPIR-V, GLSL ES 3.00, GLSL 330, MSL \
                 and HLSL, with binding sidecars, into the preset's export/ folder",
            )
            .clicked()
        {
            actions.push(UiAction::ExportShaders);
        }
    });
    actions
}

// ---- scene controls ----

fn picker(
    ui: &mut Ui,
    id: &str,
    items: &[String],
    current: Option<usize>,
    pick: impl Fn(usize) -> UiAction,
    actions: &mut Vec<UiAction>,
) {
    let shown = current
        .and_then(|i| items.get(i))
        .cloned()
        .unwrap_or_else(|| "(none)".into());
    ComboBox::from_id_salt(id)
        .selected_text(shown)
        .show_ui(ui, |ui| {
            for (i, item) in items.iter().enumerate() {
                if ui
                    .selectable_label(current == Some(i), item.as_str())
                    .clicked()
                    && current != Some(i)
                {
                    actions.push(pick(i));
                }
            }
        });
}

/// Preset and model pickers, the light (direction as azimuth and
/// elevation, colour, intensity) and a camera reset.
pub fn scene_controls(ui: &mut Ui, model: &SceneControlsModel) -> Vec<UiAction> {
    let mut actions = Vec::new();
    let mut light: LightModel = model.light;
    let mut light_changed = false;
    Grid::new("scene_controls")
        .num_columns(2)
        .spacing([8.0, 4.0])
        .show(ui, |ui| {
            ui.label("Preset");
            picker(
                ui,
                "preset_picker",
                &model.presets,
                model.current_preset,
                UiAction::SelectPreset,
                &mut actions,
            );
            ui.end_row();
            ui.label("Model");
            picker(
                ui,
                "model_picker",
                &model.models,
                model.current_model,
                UiAction::SelectModel,
                &mut actions,
            );
            ui.end_row();
            ui.label("Light azimuth");
            light_changed |= ui
                .add(Slider::new(&mut light.azimuth_deg, -180.0..=180.0).suffix("°"))
                .changed();
            ui.end_row();
            ui.label("Light elevation");
            light_changed |= ui
                .add(Slider::new(&mut light.elevation_deg, -90.0..=90.0).suffix("°"))
                .changed();
            ui.end_row();
            ui.label("Light colour");
            ui.horizontal(|ui| {
                light_changed |= super::color::color_edit(ui, &mut light.color).changed();
                ui_hex(ui, &light.color);
            });
            ui.end_row();
            ui.label("Light intensity");
            light_changed |= ui
                .add(Slider::new(&mut light.intensity, 0.0..=100.0).logarithmic(true))
                .changed();
            ui.end_row();
        });
    if light_changed {
        actions.push(UiAction::SetLight(light));
    }
    if ui.button("Reset camera").clicked() {
        actions.push(UiAction::ResetCamera);
    }
    actions
}

// ---- scene panel ----

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
enum SceneTab {
    #[default]
    Nodes,
    Material,
    Models,
}

/// The node tree with each node's rotation and scale, its geometry's
/// numbers, a material tab (parameters and texture slots, each switchable
/// to another image) and a model browser.
pub fn scene_panel(ui: &mut Ui, model: &ScenePanelModel) -> Vec<UiAction> {
    let mut actions = Vec::new();
    let tab_id = ui.scope_id().with("scene_tab");
    let mut tab: SceneTab = ui.ctx().data(|d| d.get_temp(tab_id)).unwrap_or_default();
    let selected = model.selected.filter(|&s| s < model.nodes.len());
    ui.horizontal(|ui| {
        ui.selectable_value(&mut tab, SceneTab::Nodes, "Nodes");
        ui.selectable_value(&mut tab, SceneTab::Material, "Material");
        ui.selectable_value(&mut tab, SceneTab::Models, "Models");
    });
    ui.separator();
    match tab {
        SceneTab::Nodes => {
            if model.nodes.is_empty() {
                ui.weak("The scene is empty.");
            }
            if ui
                .selectable_label(selected.is_none(), "All objects")
                .on_hover_text("The uniform panel edits every object (overrides)")
                .clicked()
                && selected.is_some()
            {
                actions.push(UiAction::SelectNode(None));
            }
            // The filter is the panel's own: nothing else needs it.
            let filter_id = ui.scope_id().with("node_filter");
            let mut filter: String = ui.ctx().data(|d| d.get_temp(filter_id)).unwrap_or_default();
            ui.add(egui::TextEdit::singleline(&mut filter).hint_text("Filter nodes by name"));
            let mut picked = selected;
            egui::ScrollArea::vertical()
                .id_salt("node_list")
                .max_height(260.0)
                .show(ui, |ui| {
                    let needle = filter.trim().to_lowercase();
                    if needle.is_empty() {
                        for (i, n) in model.nodes.iter().enumerate() {
                            if n.parent.is_none() {
                                node_tree(ui, model, i, &mut picked);
                            }
                        }
                        return;
                    }
                    // Filtered: the matching nodes as one flat list.
                    let matching = model
                        .nodes
                        .iter()
                        .enumerate()
                        .filter(|(_, n)| n.name.to_lowercase().contains(&needle));
                    let mut any = false;
                    for (i, n) in matching {
                        any = true;
                        if ui.selectable_label(picked == Some(i), &n.name).clicked() {
                            picked = Some(i);
                        }
                    }
                    if !any {
                        ui.weak("No node matches.");
                    }
                });
            ui.ctx().data_mut(|d| d.insert_temp(filter_id, filter));
            if picked != selected {
                actions.push(UiAction::SelectNode(picked));
            }
            if let Some(i) = selected {
                ui.separator();
                node_details(ui, model, i, &mut actions);
            }
        }
        SceneTab::Material => {
            let material = selected
                .and_then(|i| model.nodes[i].material)
                .or((!model.materials.is_empty()).then_some(0));
            let mat_id = ui.scope_id().with("scene_material");
            let mut shown: Option<usize> = ui
                .ctx()
                .data(|d| d.get_temp(mat_id))
                .flatten()
                .or(material)
                .filter(|&m| m < model.materials.len());
            ui.horizontal(|ui| {
                ui.label("Dropped images go to");
                ComboBox::from_id_salt("drop_slot")
                    .selected_text(model.drop_slot.name())
                    .show_ui(ui, |ui| {
                        for slot in TextureSlot::ALL {
                            if ui
                                .selectable_label(slot == model.drop_slot, slot.name())
                                .clicked()
                                && slot != model.drop_slot
                            {
                                actions.push(UiAction::SelectDropSlot(slot));
                            }
                        }
                    });
            })
            .response
            .on_hover_text("Of the selected node's material, else of every material");
            if model.materials.is_empty() {
                ui.weak("No materials.");
            } else {
                let names: Vec<String> = model.materials.iter().map(|m| m.name.clone()).collect();
                ComboBox::from_id_salt("material_picker")
                    .selected_text(shown.map_or("(none)", |m| names[m].as_str()))
                    .show_ui(ui, |ui| {
                        for (i, name) in names.iter().enumerate() {
                            ui.selectable_value(&mut shown, Some(i), name.as_str());
                        }
                    });
                if let Some(m) = shown {
                    material_tab(ui, model, m, &model.materials[m], &mut actions);
                }
            }
            ui.ctx().data_mut(|d| d.insert_temp(mat_id, shown));
        }
        SceneTab::Models => {
            path_field(ui, &model.path_completions, &mut actions);
            ui.separator();
            if model.model_files.is_empty() {
                ui.weak("No model files in the preset's folder.");
            }
            for file in &model.model_files {
                if ui
                    .selectable_label(false, display_path(file, model.root.as_deref()))
                    .on_hover_text("Load this model")
                    .clicked()
                {
                    actions.push(UiAction::OpenModel(file.clone()));
                }
            }
        }
    }
    ui.ctx().data_mut(|d| d.insert_temp(tab_id, tab));
    actions
}

/// A path to open (a model, an image for the drop slot, an `.hdr`
/// environment), relative to the preset's folder, with the folders and
/// files it may go on to listed under it.
fn path_field(ui: &mut Ui, completions: &PathCompletions, actions: &mut Vec<UiAction>) {
    let id = ui.make_persistent_id("path_field");
    let mut text: String = ui.ctx().data(|d| d.get_temp(id)).unwrap_or_default();
    let mut open = false;
    ui.horizontal(|ui| {
        let field = ui.add(
            egui::TextEdit::singleline(&mut text)
                .hint_text("path to .obj, image or .hdr")
                .desired_width(ui.available_width() - 50.0),
        );
        // Focus lists the folder afresh; each change lists it for the new text.
        if field.changed() || field.gained_focus() {
            actions.push(UiAction::CompletePath(text.clone()));
        }
        open |= field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        open |= ui
            .add_enabled(!text.trim().is_empty(), egui::Button::new("Open"))
            .on_hover_text("Open it as a dropped file is opened, by its kind")
            .clicked();
    });
    // Only the completions of the text shown: a late answer to older text
    // is not listed.
    if completions.typed == text && !completions.candidates.is_empty() {
        egui::ScrollArea::vertical()
            .id_salt("path_completions")
            .max_height(120.0)
            .show(ui, |ui| {
                for candidate in &completions.candidates {
                    if ui.selectable_label(false, candidate.as_str()).clicked() {
                        text = candidate.clone();
                        if candidate.ends_with('/') {
                            actions.push(UiAction::CompletePath(text.clone()));
                        } else {
                            open = true;
                        }
                    }
                }
            });
    }
    if open && !text.trim().is_empty() {
        actions.push(UiAction::OpenPath(text.clone()));
    }
    ui.ctx().data_mut(|d| d.insert_temp(id, text));
}

fn node_tree(ui: &mut Ui, model: &ScenePanelModel, index: usize, selected: &mut Option<usize>) {
    let node: &NodeModel = &model.nodes[index];
    let name = if node.name.is_empty() {
        format!("node {index}")
    } else {
        node.name.clone()
    };
    if node.children.is_empty() {
        if ui
            .selectable_label(*selected == Some(index), name)
            .clicked()
        {
            *selected = Some(index);
        }
        return;
    }
    let header = CollapsingHeader::new(name)
        .id_salt(("node", index))
        .default_open(true)
        .show(ui, |ui| {
            for &child in &node.children {
                if child < model.nodes.len() && child != index {
                    node_tree(ui, model, child, selected);
                }
            }
        });
    if header.header_response.clicked() {
        *selected = Some(index);
    }
}

fn xyz(ui: &mut Ui, v: &mut [f32; 3], speed: f64, suffix: &str) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        for c in v.iter_mut() {
            changed |= ui
                .add(
                    DragValue::new(c)
                        .speed(speed)
                        .max_decimals(3)
                        .suffix(suffix),
                )
                .changed();
        }
    });
    changed
}

fn node_details(ui: &mut Ui, model: &ScenePanelModel, index: usize, actions: &mut Vec<UiAction>) {
    let node = &model.nodes[index];
    let mut position = node.position;
    let mut rotation = node.rotation_deg;
    let mut scale = node.scale;
    let mut changed = false;
    Grid::new("node_details")
        .num_columns(2)
        .spacing([8.0, 4.0])
        .show(ui, |ui| {
            ui.label("Position");
            changed |= xyz(ui, &mut position, 0.01, "");
            ui.end_row();
            ui.label("Rotation");
            changed |= xyz(ui, &mut rotation, 1.0, "°");
            ui.end_row();
            ui.label("Scale");
            changed |= xyz(ui, &mut scale, 0.01, "");
            ui.end_row();
            if let Some(g) = &node.geometry {
                ui.label("Geometry");
                ui.label(&g.name);
                ui.end_row();
                ui.label("Vertices");
                ui.monospace(g.vertices.to_string());
                ui.end_row();
                ui.label("Triangles");
                ui.monospace(g.triangles.to_string());
                ui.end_row();
                ui.label("Attributes");
                ui.label(g.attributes.join(", "));
                ui.end_row();
            }
            ui.label("Material");
            ui.label(
                node.material
                    .and_then(|m| model.materials.get(m))
                    .map_or("default", |m| m.name.as_str()),
            );
            ui.end_row();
        });
    if changed {
        actions.push(UiAction::SetNodeTransform {
            node: index,
            position,
            rotation_deg: rotation,
            scale,
        });
    }
}

fn material_tab(
    ui: &mut Ui,
    model: &ScenePanelModel,
    index: usize,
    material: &MaterialModel,
    actions: &mut Vec<UiAction>,
) {
    Grid::new(("material_params", index))
        .num_columns(2)
        .striped(true)
        .spacing([8.0, 4.0])
        .show(ui, |ui| {
            for p in &material.params {
                ui.label(p.name);
                let new = if p.color && p.value.len() >= 3 {
                    ui.horizontal(|ui| {
                        let new = color_cell(ui, &p.value, false);
                        ui_hex(ui, new.as_deref().unwrap_or(&p.value));
                        new
                    })
                    .inner
                } else if let Some(&v) = p.value.first() {
                    let mut v = v;
                    let (lo, hi) = p.range;
                    ui.add(Slider::new(&mut v, lo..=hi).logarithmic(lo > 0.0 && hi / lo > 100.0))
                        .changed()
                        .then(|| vec![v])
                } else {
                    ui.label("");
                    None
                };
                if let Some(value) = new {
                    actions.push(UiAction::SetMaterialParam {
                        material: index,
                        name: p.name,
                        value,
                    });
                }
                ui.end_row();
            }
        });
    ui.separator();
    ui.strong("Texture slots");
    Grid::new(("material_textures", index))
        .num_columns(2)
        .spacing([8.0, 4.0])
        .show(ui, |ui| {
            for (slot, file) in &material.textures {
                ui.label(slot.name());
                slot_picker(ui, model, index, *slot, file.as_ref(), actions);
                ui.end_row();
            }
        });
}

fn slot_picker(
    ui: &mut Ui,
    model: &ScenePanelModel,
    material: usize,
    slot: TextureSlot,
    current: Option<&PathBuf>,
    actions: &mut Vec<UiAction>,
) {
    let root = model.root.as_deref();
    let shown = current.map_or_else(|| "(none)".to_string(), |p| display_path(p, root));
    ComboBox::from_id_salt(("slot", material, slot.name()))
        .selected_text(shown)
        .show_ui(ui, |ui| {
            if ui.selectable_label(current.is_none(), "(none)").clicked() && current.is_some() {
                actions.push(UiAction::SetMaterialTexture {
                    material,
                    slot,
                    file: None,
                });
            }
            for file in &model.image_files {
                let selected = current == Some(file);
                if ui
                    .selectable_label(selected, display_path(file, root))
                    .clicked()
                    && !selected
                {
                    actions.push(UiAction::SetMaterialTexture {
                        material,
                        slot,
                        file: Some(file.clone()),
                    });
                }
            }
        });
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use super::*;
    use crate::diag::{Diagnostic, Location, Origin};
    use crate::ui::controls::ColorSpace;
    use crate::ui::model::{PassTiming, PassVerdict, ReloadTiming};

    #[test]
    fn carets_line_up() {
        assert_eq!(caret_line("float x = y;", 11, 1), "          ^");
        assert_eq!(caret_line("float x = yy;", 11, 2), "          ^~");
        assert_eq!(caret_line("\tx = y;", 6, 1), "\t    ^");
        // Past the end or too long: clamped.
        assert_eq!(caret_line("ab", 9, 5), "  ^");
        assert_eq!(caret_line("abc", 2, 99), " ^~");
        assert_eq!(caret_line("", 0, 0), "^");
        assert_eq!(
            excerpt_text("    x = yy;", 12, 9, 2),
            "12 | x = yy;\n   |     ^~"
        );
        // A column inside the dropped indentation points at the first character.
        assert_eq!(excerpt_text("  x", 3, 1, 0), "3 | x\n  | ^");
    }

    fn spec(name: &str, kind: ControlKind) -> ControlSpec {
        ControlSpec {
            name: name.into(),
            label: name.into(),
            glsl_type: "float".into(),
            array_len: None,
            kind,
            default: None,
            semantic: false,
            hidden: false,
            active: true,
            declared_at: None,
        }
    }

    /// Drives a panel frame by frame, as a window would, and clicks on text.
    struct Harness<F: FnMut(&mut Ui) -> Vec<UiAction>> {
        ctx: egui::Context,
        panel: F,
        frame: u32,
        shapes: Vec<egui::epaint::ClippedShape>,
    }

    impl<F: FnMut(&mut Ui) -> Vec<UiAction>> Harness<F> {
        fn new(panel: F) -> Self {
            let mut h = Harness {
                ctx: egui::Context::default(),
                panel,
                frame: 0,
                shapes: Vec::new(),
            };
            // Let sizes settle (egui lays out some widgets from the previous frame).
            assert_eq!(h.step(vec![]), vec![]);
            assert_eq!(h.step(vec![]), vec![]);
            h
        }

        fn step(&mut self, events: Vec<egui::Event>) -> Vec<UiAction> {
            let input = egui::RawInput {
                screen_rect: Some(egui::Rect::from_min_size(
                    egui::Pos2::ZERO,
                    egui::vec2(600.0, 800.0),
                )),
                time: Some(f64::from(self.frame) / 60.0),
                events,
                ..Default::default()
            };
            self.frame += 1;
            let mut actions = Vec::new();
            let panel = &mut self.panel;
            let mut out = self.ctx.run_ui(input, |ui| actions.extend(panel(ui)));
            out.textures_delta.clear();
            self.shapes = out.shapes;
            actions
        }

        /// Where a text (a label, a button's caption) was drawn last frame.
        fn find(&self, text: &str) -> Option<egui::Rect> {
            fn walk(shape: &egui::Shape, text: &str) -> Option<egui::Rect> {
                match shape {
                    egui::Shape::Text(t) if t.galley.text() == text => {
                        Some(t.galley.rect.translate(t.pos.to_vec2()))
                    }
                    egui::Shape::Vec(v) => v.iter().find_map(|s| walk(s, text)),
                    _ => None,
                }
            }
            self.shapes.iter().find_map(|c| walk(&c.shape, text))
        }

        /// Clicks the centre of `text`; returns the actions of the frames.
        fn click(&mut self, text: &str) -> Vec<UiAction> {
            let pos = self
                .find(text)
                .unwrap_or_else(|| panic!("`{text}` is not on screen"))
                .center();
            self.click_at(pos)
        }

        /// Presses and releases the primary button at `pos` (two frames),
        /// then one more frame; returns the actions of the frames.
        fn click_at(&mut self, pos: egui::Pos2) -> Vec<UiAction> {
            let button = |pressed| egui::Event::PointerButton {
                pos,
                button: egui::PointerButton::Primary,
                pressed,
                modifiers: egui::Modifiers::NONE,
            };
            let mut actions = self.step(vec![egui::Event::PointerMoved(pos), button(true)]);
            actions.extend(self.step(vec![button(false)]));
            actions.extend(self.step(vec![]));
            actions
        }

        /// The first shape (popups included) that `pick` finds a rect in.
        fn rect_of(&self, pick: fn(&egui::Shape) -> Option<egui::Rect>) -> Option<egui::Rect> {
            fn walk(
                shape: &egui::Shape,
                pick: fn(&egui::Shape) -> Option<egui::Rect>,
            ) -> Option<egui::Rect> {
                match shape {
                    egui::Shape::Vec(v) => v.iter().find_map(|s| walk(s, pick)),
                    other => pick(other),
                }
            }
            self.shapes.iter().find_map(|c| walk(&c.shape, pick))
        }
    }

    fn sample_specs() -> Vec<ControlSpec> {
        vec![
            ControlSpec {
                label: "Roughness".into(),
                ..spec(
                    "roughness",
                    ControlKind::Slider {
                        min: 0.0,
                        max: 1.0,
                        step: None,
                        log: false,
                    },
                )
            },
            spec(
                "tint",
                ControlKind::Color {
                    alpha: false,
                    space: ColorSpace::Linear,
                },
            ),
            spec("albedoMap", ControlKind::Texture { slot: Some(0) }),
            ControlSpec {
                semantic: true,
                ..spec(
                    "viewProjTransform",
                    ControlKind::Matrix {
                        columns: 4,
                        rows: 4,
                    },
                )
            },
            ControlSpec {
                hidden: true,
                ..spec("h", ControlKind::Checkbox)
            },
        ]
    }

    #[test]
    fn panels_draw_without_actions_when_untouched() {
        let specs = sample_specs();
        let values = UniformValues {
            current: BTreeMap::from([("roughness".to_string(), vec![0.5])]),
            ..Default::default()
        };
        let errors = ErrorPanelModel {
            entries: vec![ErrorEntry::new(
                Diagnostic::error(Origin::Naga, "bad").at(Location {
                    file: "/p/a.frag".into(),
                    line: 1,
                    column: 3,
                }),
                Some("a = b;"),
            )],
            stale: true,
            placeholder: false,
            root: Some("/p".into()),
        };
        let status = StatusModel {
            fps: 60.0,
            frame_ms: 16.6,
            passes: vec![
                PassTiming {
                    label: "sky".into(),
                    gpu_ms: Some(0.12),
                },
                PassTiming {
                    label: "forward".into(),
                    gpu_ms: None,
                },
            ],
            reload: Some(ReloadTiming {
                total_ms: 19.34,
                stages: vec![("read".into(), 0.2), ("naga".into(), 3.1)],
            }),
            verdicts: vec![
                PassVerdict {
                    label: "sky".into(),
                    vertex: Verdict::Ok,
                    fragment: Verdict::Ok,
                    reasons: vec![],
                },
                PassVerdict {
                    label: "forward".into(),
                    vertex: Verdict::Ok,
                    fragment: Verdict::Unchecked,
                    reasons: vec!["`textureGather` at pbr.frag:12".into()],
                },
            ],
            errors: 1,
            warnings: 2,
        };
        let scene = ScenePanelModel::default();
        let mut h = Harness::new(|ui| {
            let mut a = uniform_panel(ui, "forward", &specs, &values);
            a.extend(error_panel(ui, &errors));
            a.extend(status_bar(ui, &status));
            a.extend(toolbar(ui, &ToolbarModel::default()));
            a.extend(scene_controls(ui, &SceneControlsModel::default()));
            a.extend(scene_panel(ui, &scene));
            a
        });
        assert_eq!(h.step(vec![]), vec![]);
        // What the models say is on screen.
        for text in [
            "Roughness",
            "a.frag:1:3",
            "Build failed: the last good program is still running",
            "60 fps",
            "16.60 ms",
            "GPU ms: sky 0.12 · forward -",
            "reload 19.3 ms (read 0.2 · naga 3.1)",
            "naga sky: ok",
            "naga forward: unchecked (`textureGather` at pbr.frag:12)",
            "Hidden (1)",
            "1 | a = b;\n  |   ^",
            "● 1 error · 2 warnings",
            "[naga]",
        ] {
            assert!(h.find(text).is_some(), "`{text}` not drawn");
        }
        // Hidden specs stay folded.
        assert!(h.find("h").is_none());
    }

    #[test]
    fn the_workbench_layout_draws_every_part_of_its_model() {
        let mut problem = ErrorEntry::of_kind(
            crate::ui::ProblemKind::Preset,
            Diagnostic::error(Origin::Workbench, "camera.distance: expected a number").at(
                Location {
                    file: "/p/flat.toml".into(),
                    line: 12,
                    column: 12,
                },
            ),
            None,
        );
        problem.file = None;
        let model = WorkbenchModel {
            title: "shadelab — flat".into(),
            problems: ErrorPanelModel {
                entries: vec![problem],
                root: Some("/p".into()),
                ..Default::default()
            },
            status: StatusModel {
                errors: 1,
                ..Default::default()
            },
            uniforms: vec![crate::ui::PassUniforms {
                pass: "forward".into(),
                specs: sample_specs(),
                values: UniformValues::default(),
                shaders: Some(["common.vert".into(), "pbr.frag".into()]),
            }],
            loading: true,
            ..Default::default()
        };
        let mut rect = None;
        let mut h = Harness::new(|ui| {
            let (actions, r) = workbench(ui, &model);
            rect = Some(r);
            actions
        });
        for text in [
            "● 1 error",
            "[preset]",
            "flat.toml:12:12",
            "camera.distance: expected a number",
            "Loading…",
            "Roughness",
            "Scene",
        ] {
            assert!(h.find(text).is_some(), "`{text}` not drawn");
        }
        assert_eq!(
            h.click("open"),
            vec![UiAction::OpenInEditor {
                file: "/p/flat.toml".into(),
                line: 12,
                column: 12
            }]
        );
        // The view keeps the top left, the side panel the right, the
        // status bar the bottom.
        let view = rect.expect("a view rect");
        assert_eq!(view.min, egui::Pos2::ZERO);
        assert!(view.max.x > 0.0 && view.max.x < 600.0, "{view:?}");
        assert!(view.max.y > 700.0 && view.max.y < 800.0, "{view:?}");
    }

    #[test]
    fn clicks_become_actions() {
        let specs = sample_specs();
        let values = UniformValues {
            can_save: true,
            overridden: ["roughness".to_string()].into(),
            image_files: vec!["/p/tex/a.png".into(), "/p/tex/b.png".into()],
            root: Some("/p".into()),
            ..Default::default()
        };
        let errors = ErrorPanelModel {
            entries: vec![ErrorEntry::new(
                Diagnostic::error(Origin::Naga, "bad").at(Location {
                    file: "/p/a.frag".into(),
                    line: 7,
                    column: 3,
                }),
                None,
            )],
            stale: false,
            placeholder: false,
            root: None,
        };
        let mut h = Harness::new(|ui| {
            let mut a = uniform_panel(ui, "forward", &specs, &values);
            a.extend(error_panel(ui, &errors));
            a.extend(toolbar(ui, &ToolbarModel::default()));
            a
        });
        assert_eq!(h.click("Save to preset"), vec![UiAction::SaveToPreset]);
        assert_eq!(
            h.click("reset"),
            vec![UiAction::ResetUniform {
                name: "roughness".into()
            }]
        );
        assert_eq!(
            h.click("copy"),
            vec![UiAction::CopyLocation("/p/a.frag:7:3".into())]
        );
        assert_eq!(
            h.click("open"),
            vec![UiAction::OpenInEditor {
                file: "/p/a.frag".into(),
                line: 7,
                column: 3
            }]
        );
        assert_eq!(h.click("Screenshot"), vec![UiAction::Screenshot]);
        assert_eq!(h.click("Export shaders"), vec![UiAction::ExportShaders]);
        assert_eq!(
            h.click("3 panes"),
            vec![UiAction::SetSplitView(SplitView::Three)]
        );
        // The texture picker: open it, pick a file.
        assert_eq!(h.click("default"), vec![]);
        assert_eq!(
            h.click("tex/b.png"),
            vec![UiAction::SetTexture {
                name: "albedoMap".into(),
                file: Some("/p/tex/b.png".into())
            }]
        );
    }

    /// Every character drawn, with its font, including popups.
    fn drawn_chars(shapes: &[egui::epaint::ClippedShape]) -> Vec<(char, egui::FontId)> {
        fn walk(shape: &egui::Shape, out: &mut Vec<(char, egui::FontId)>) {
            match shape {
                egui::Shape::Text(t) => {
                    let job = &t.galley.job;
                    for section in &job.sections {
                        let range = &section.byte_range;
                        let text = &job.text[range.start.0..range.end.0];
                        out.extend(text.chars().map(|c| (c, section.format.font_id.clone())));
                    }
                }
                egui::Shape::Vec(v) => v.iter().for_each(|s| walk(s, out)),
                _ => {}
            }
        }
        let mut out = Vec::new();
        shapes.iter().for_each(|c| walk(&c.shape, &mut out));
        out
    }

    #[test]
    fn the_colour_picker_popup_draws_no_missing_glyph() {
        let specs = vec![spec(
            "tint",
            ControlKind::Color {
                alpha: false,
                space: ColorSpace::Linear,
            },
        )];
        let values = UniformValues {
            current: BTreeMap::from([("tint".to_string(), vec![1.0, 0.0, 0.0])]),
            ..Default::default()
        };
        let mut h = Harness::new(|ui| uniform_panel(ui, "forward", &specs, &values));
        // The colour button is the swatch painted in the value's colour.
        let swatch = h
            .rect_of(|shape| match shape {
                egui::Shape::Rect(r) if r.fill == egui::Color32::RED => Some(r.rect),
                _ => None,
            })
            .expect("the colour button's swatch");
        h.click_at(swatch.center());
        let chars = drawn_chars(&h.shapes);
        assert!(h.find("linear").is_some(), "the picker is not open");
        let missing: Vec<char> = h.ctx.fonts_mut(|fonts| {
            chars
                .iter()
                .filter(|(c, font)| !c.is_whitespace() && !fonts.has_glyph(font, *c))
                .map(|(c, _)| *c)
                .collect()
        });
        assert!(missing.is_empty(), "drawn without a glyph: {missing:?}");

        // A click at the square's top left (no saturation, full value)
        // picks white, as a linear value.
        let square = h
            .rect_of(|shape| match shape {
                egui::Shape::Mesh(m) => Some(m.calc_bounds()),
                _ => None,
            })
            .expect("the picker's square");
        let actions = h.click_at(square.min + egui::vec2(0.5, 0.5));
        let Some(UiAction::SetUniform { name, value }) = actions.first() else {
            panic!("no new value: {actions:?}");
        };
        assert_eq!(name, "tint");
        assert!(value.iter().all(|c| (c - 1.0).abs() < 1e-2), "{value:?}");
    }

    #[test]
    fn a_grid_whose_rows_change_is_laid_out_anew_before_it_is_shown() {
        // A reload that adds a uniform with a longer name: the first frame
        // shown after it must not draw the old column widths.
        let slider = ControlKind::Slider {
            min: 0.0,
            max: 1.0,
            step: None,
            log: false,
        };
        let before = vec![spec("k", slider.clone())];
        let after = vec![
            spec("k", slider.clone()),
            spec("a_much_longer_uniform_name", slider),
        ];
        let values = UniformValues {
            current: BTreeMap::from([
                ("k".to_string(), vec![0.25]),
                ("a_much_longer_uniform_name".to_string(), vec![0.75]),
            ]),
            ..Default::default()
        };
        let reloaded = std::cell::Cell::new(false);
        let mut h = Harness::new(|ui| {
            let specs = if reloaded.get() { &after } else { &before };
            uniform_panel(ui, "forward", specs, &values)
        });
        reloaded.set(true);
        h.step(vec![]);
        let label = h.find("a_much_longer_uniform_name").expect("the new label");
        let control = h.find("0.75").expect("the new slider's value");
        assert!(
            label.max.x <= control.min.x,
            "the label {label:?} runs into its control {control:?}"
        );
    }

    #[test]
    fn an_engine_texture_names_its_unit_and_never_differs_per_object() {
        let specs = vec![ControlSpec {
            semantic: true,
            ..spec("envMap", ControlKind::Texture { slot: Some(3) })
        }];
        let values = UniformValues {
            sources: BTreeMap::from([("envMap".to_string(), ValueSource::Engine)]),
            ..Default::default()
        };
        let h = Harness::new(|ui| uniform_panel(ui, "sky", &specs, &values));
        assert!(h.find("unit 3").is_some());
        assert!(h.find("differs per object").is_none());
    }

    #[test]
    fn a_pass_panels_export_menu_exports_the_pass_or_copies_a_stage() {
        use crate::export::Format;
        use crate::stage::Stage;
        let specs = sample_specs();
        let values = UniformValues::default();
        let shaders = ["common.vert".to_string(), "pbr.frag".to_string()];
        let mut h =
            Harness::new(|ui| pass_panel(ui, "forward", Some((1, &shaders)), &specs, &values));
        assert_eq!(h.click("Export"), vec![]);
        assert_eq!(
            h.click("All formats to export/"),
            vec![UiAction::ExportPass {
                pass: 1,
                to: ExportTo::Folder
            }]
        );
        h.click("Export");
        let pointer = h
            .find("Copy pbr.frag as")
            .expect("the fragment's submenu")
            .center();
        h.step(vec![egui::Event::PointerMoved(pointer)]);
        h.step(vec![]);
        assert!(h.find("SPIR-V").is_none(), "binary: folder only");
        assert_eq!(
            h.click("GLSL ES 3.00"),
            vec![UiAction::ExportPass {
                pass: 1,
                to: ExportTo::Clipboard {
                    stage: Stage::Fragment,
                    format: Format::GlslEs
                }
            }]
        );
    }

    #[test]
    fn the_probe_panel_shows_both_colours_and_a_values_expression_on_click() {
        use crate::render::probe::{PixelReport, ProbedLine, ProbedObject, ProbedValue};
        let model = crate::ui::ProbePanelModel {
            pixel: [3, 4],
            pending: false,
            report: Some(PixelReport {
                pixel: [3, 4],
                gpu_rgba8: Some([10, 20, 30, 255]),
                probe_rgba8: Some([10, 20, 31, 255]),
                object: Some(ProbedObject {
                    node: 0,
                    name: "sphere".into(),
                    triangle: 7,
                }),
                lines: vec![ProbedLine {
                    file: "/p/shaders/flat.frag".into(),
                    line: 24,
                    values: vec![ProbedValue {
                        name: "n".into(),
                        type_name: "vec3".into(),
                        value: "vec3(0.0, 0.0, 1.0)".into(),
                        iterations: Vec::new(),
                        expression: "normalize(TBN[2])".into(),
                        rgb: Some([0.0, 0.0, 1.0]),
                    }],
                }],
                ..PixelReport::default()
            }),
            error: None,
        };
        let mut h = Harness::new(|ui| probe_panel(ui, &model));
        for text in [
            "Probe · pixel 3,4",
            "sphere · triangle 7",
            "10 20 30 255",
            "10 20 31 255",
            "flat.frag:24",
        ] {
            assert!(h.find(text).is_some(), "`{text}` not drawn");
        }
        let swatch = h.rect_of(|shape| match shape {
            egui::Shape::Rect(r) if r.fill == egui::Color32::from_rgb(0, 0, 255) => Some(r.rect),
            _ => None,
        });
        assert!(swatch.is_some(), "a vec3's swatch");
        let value = "  vec3 n = vec3(0.0, 0.0, 1.0)";
        assert!(h.find("      = normalize(TBN[2])").is_none());
        h.click(value);
        assert!(
            h.find("      = normalize(TBN[2])").is_some(),
            "the expression"
        );
        h.click(value);
        assert!(
            h.find("      = normalize(TBN[2])").is_none(),
            "folded again"
        );
        assert_eq!(h.click("close"), vec![UiAction::CloseProbe]);
    }

    #[test]
    fn scene_panel_tabs_and_browser() {
        let mut scene = crate::scene::SceneStorage::new();
        let g = scene.add_geometry(crate::scene::mesh::cube(1.0));
        let m = scene.add_material(crate::scene::Material::named("steel"));
        let root = scene.add_node("root", None, crate::scene::Transform::IDENTITY, None, None);
        scene.add_node(
            "cube",
            Some(root),
            crate::scene::Transform::IDENTITY,
            Some(g),
            Some(m),
        );
        let mut model = ScenePanelModel::from_scene(&scene);
        model.model_files = vec!["/p/models/bunny.obj".into()];
        model.image_files = vec!["/p/tex/n.png".into()];
        model.root = Some("/p".into());
        let controls = SceneControlsModel {
            presets: vec!["flat".into(), "pbr".into()],
            current_preset: Some(0),
            models: vec!["sphere".into()],
            current_model: Some(0),
            ..Default::default()
        };
        // The selection is the workbench's: applied here as it would.
        let model = std::cell::RefCell::new(model);
        let mut h = Harness::new(|ui| {
            let mut a = scene_controls(ui, &controls);
            let scene = scene_panel(ui, &model.borrow());
            for action in &scene {
                if let UiAction::SelectNode(node) = action {
                    model.borrow_mut().selected = *node;
                }
            }
            a.extend(scene);
            a
        });
        assert_eq!(h.click("Reset camera"), vec![UiAction::ResetCamera]);
        assert_eq!(h.click("flat"), vec![]);
        assert_eq!(h.click("pbr"), vec![UiAction::SelectPreset(1)]);
        // Selecting a node asks the workbench, then shows its geometry.
        assert_eq!(h.click("cube"), vec![UiAction::SelectNode(Some(1))]);
        h.step(vec![]);
        assert!(h.find("24").is_some() && h.find("12").is_some());
        assert!(h.find("Position").is_some());
        assert_eq!(h.click("All objects"), vec![UiAction::SelectNode(None)]);
        assert_eq!(h.click("cube"), vec![UiAction::SelectNode(Some(1))]);
        h.step(vec![]);
        assert!(h.find("position, normal, tangent, bitangent, uv").is_some());
        // The material tab lists the slots; switch one to an image.
        assert_eq!(h.click("Material"), vec![]);
        assert!(h.find("steel").is_some());
        let slots: Vec<_> = TextureSlot::ALL.iter().map(|s| s.name()).collect();
        assert!(slots.iter().all(|s| h.find(s).is_some()));
        // Open the picker of the third slot (normal): the third "(none)".
        let nones: Vec<egui::Rect> = {
            fn walk(shape: &egui::Shape, out: &mut Vec<egui::Rect>) {
                match shape {
                    egui::Shape::Text(t) if t.galley.text() == "(none)" => {
                        out.push(t.galley.rect.translate(t.pos.to_vec2()))
                    }
                    egui::Shape::Vec(v) => v.iter().for_each(|s| walk(s, out)),
                    _ => {}
                }
            }
            let mut out = Vec::new();
            h.shapes.iter().for_each(|c| walk(&c.shape, &mut out));
            out.sort_by(|a, b| a.top().total_cmp(&b.top()));
            out
        };
        assert_eq!(nones.len(), 7);
        let pos = nones[2].center();
        let button = |pressed| egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        };
        h.step(vec![egui::Event::PointerMoved(pos), button(true)]);
        h.step(vec![button(false)]);
        h.step(vec![]);
        assert_eq!(
            h.click("tex/n.png"),
            vec![UiAction::SetMaterialTexture {
                material: 0,
                slot: TextureSlot::Normal,
                file: Some("/p/tex/n.png".into())
            }]
        );
        assert_eq!(h.click("Models"), vec![]);
        assert_eq!(
            h.click("models/bunny.obj"),
            vec![UiAction::OpenModel("/p/models/bunny.obj".into())]
        );
    }

    #[test]
    fn the_path_field_asks_for_completions_and_opens_what_is_picked_or_typed() {
        let completions = std::cell::RefCell::new(PathCompletions::default());
        let mut h = Harness::new(|ui| {
            let mut actions = Vec::new();
            path_field(ui, &completions.borrow(), &mut actions);
            actions
        });
        // Focus asks for the empty text's completions; typing, for each text.
        assert_eq!(
            h.click("path to .obj, image or .hdr"),
            vec![UiAction::CompletePath(String::new())]
        );
        assert_eq!(
            h.step(vec![egui::Event::Text("mo".into())]),
            vec![UiAction::CompletePath("mo".into())]
        );
        // A late answer for older text is not listed.
        *completions.borrow_mut() = PathCompletions {
            typed: "m".into(),
            candidates: vec!["mine.obj".into()],
        };
        h.step(vec![]);
        assert!(h.find("mine.obj").is_none());
        *completions.borrow_mut() = PathCompletions {
            typed: "mo".into(),
            candidates: vec!["models/".into(), "moon.png".into()],
        };
        h.step(vec![]);
        // A folder goes on completing; a file opens.
        assert_eq!(
            h.click("models/"),
            vec![UiAction::CompletePath("models/".into())]
        );
        *completions.borrow_mut() = PathCompletions {
            typed: "models/".into(),
            candidates: vec!["models/wave.obj".into()],
        };
        h.step(vec![]);
        assert_eq!(
            h.click("models/wave.obj"),
            vec![UiAction::OpenPath("models/wave.obj".into())]
        );
        // Enter in the field opens what is typed.
        h.click("models/wave.obj");
        let field = h.find("models/wave.obj").unwrap().center();
        let press = |pressed| egui::Event::PointerButton {
            pos: field,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        };
        h.step(vec![egui::Event::PointerMoved(field), press(true)]);
        h.step(vec![press(false)]);
        let enter = |pressed| egui::Event::Key {
            key: egui::Key::Enter,
            physical_key: None,
            pressed,
            repeat: false,
            modifiers: egui::Modifiers::NONE,
        };
        let actions = h.step(vec![enter(true), enter(false)]);
        assert!(
            actions.contains(&UiAction::OpenPath("models/wave.obj".into())),
            "{actions:?}"
        );
    }
}

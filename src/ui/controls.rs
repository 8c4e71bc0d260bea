//! What control each uniform of a program gets: a pure description, no egui.
//!
//! [`control_specs`] walks the uniforms a program declares (in declaration
//! order, vertex stage first, as [`PassProgram::reflected`] lists them), then
//! any active uniform the declarations do not name one for one (members of a
//! struct uniform, `light.color`). Each becomes a [`ControlSpec`].
//!
//! # Which control
//!
//! | GLSL type                     | control                                          |
//! |-------------------------------|--------------------------------------------------|
//! | `float`                       | [`ControlKind::Slider`] (range: see below)      |
//! | `int` with `@range`           | [`ControlKind::IntSlider`] (`ceil(min)..=floor(max)`) |
//! | `int` without, `uint`         | [`ControlKind::IntDrag`]                         |
//! | `bool`                        | [`ControlKind::Checkbox`]                        |
//! | `vec3`/`vec4` that is a colour| [`ControlKind::Color`]                           |
//! | other `vecN`, `ivecN`, `uvecN`, `bvecN` | [`ControlKind::Vector`]                |
//! | `matN`, `matCxR`              | [`ControlKind::Matrix`], read-only               |
//! | `sampler…`                    | [`ControlKind::Texture`] with its texture unit   |
//! | anything else (`double`, …)   | [`ControlKind::Unsupported`], read-only          |
//!
//! A `vec3`/`vec4` is a colour when it says `@color`, or when its name
//! contains (ignoring case) `color`, `colour`, `albedo`, `diffuse`,
//! `specular`, `ambient` or `emissive`.
//!
//! # Slider ranges
//!
//! A `float` slider's range is, first match wins:
//!
//! 1. `@range(min, max)`, as written;
//! 2. `0..1` when one of the words of the name (split at `_` and at
//!    lower-to-upper case changes: `aoStrength` is `ao`, `strength`) is a
//!    factor word: [`FACTOR_WORDS`] (`roughness`, `metallic`, `ao`, …);
//! 3. otherwise `min(0, 2·d) .. max(1, 2·d)` where `d` is the default
//!    (`@default`, else the GLSL initialiser, else 0): a value of 5 gets
//!    `0..10`, one of 0.3 gets `0..1`, one of -2 gets `-4..1`.
//!
//! `@step` and `@log` pass through. `@range` on a vector bounds its drag
//! values.
//!
//! # Colours are linear
//!
//! A colour uniform's value — in [`ControlSpec::default`], in the panel's
//! model and in every action — is **linear RGB(A)**, what the shader
//! receives. The picker (egui's, fed linear values) shows sRGB: its swatch,
//! its hex and its 0–255 readouts are the sRGB encoding of the stored
//! linear value, and a colour picked there is converted back to linear
//! before it is stored. [`linear_to_srgb`], [`srgb_to_linear`] and
//! [`srgb_hex`] are the conversions used for that display.
//!
//! Semantic uniforms ([`Semantic`]) are fed by the engine: their specs have
//! `semantic: true` and the panel shows their value without letting it be
//! edited.

use std::collections::HashMap;
use std::path::PathBuf;

use crate::glsl::reflect::ReflectedUniform;
use crate::render::program::PassProgram;
use crate::render::semantic::Semantic;

/// Name words that make an un-annotated `float` a 0..1 factor.
pub const FACTOR_WORDS: &[&str] = &[
    "roughness",
    "metallic",
    "metalness",
    "ao",
    "occlusion",
    "opacity",
    "alpha",
    "transparency",
    "factor",
    "mix",
    "blend",
    "coverage",
];

/// Substrings (lower case) that make a `vec3`/`vec4` a colour.
pub const COLOR_WORDS: &[&str] = &[
    "color", "colour", "albedo", "diffuse", "specular", "ambient", "emissive",
];

/// The colour space a colour control stores its value in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ColorSpace {
    /// Linear RGB (the shader's space); the picker shows sRGB.
    Linear,
}

/// The element type of a [`ControlKind::Vector`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Element {
    Float,
    Int,
    Uint,
    Bool,
}

/// The widget a uniform is shown with.
#[derive(Debug, Clone, PartialEq)]
pub enum ControlKind {
    Slider {
        min: f32,
        max: f32,
        step: Option<f32>,
        log: bool,
    },
    IntSlider {
        min: i32,
        max: i32,
    },
    IntDrag {
        unsigned: bool,
    },
    Checkbox,
    Vector {
        components: usize,
        element: Element,
        /// `@range`, bounding each component.
        range: Option<(f32, f32)>,
    },
    Color {
        alpha: bool,
        space: ColorSpace,
    },
    /// Read-only; values column by column.
    Matrix {
        columns: usize,
        rows: usize,
    },
    /// A sampler. `slot` is its texture unit (`None` when the driver dropped it).
    Texture {
        slot: Option<u32>,
    },
    /// A type the workbench has no control for; shown read-only.
    Unsupported,
}

impl ControlKind {
    /// How many floats one element of the uniform takes in a value.
    pub fn components(&self) -> usize {
        match self {
            ControlKind::Slider { .. }
            | ControlKind::IntSlider { .. }
            | ControlKind::IntDrag { .. }
            | ControlKind::Checkbox => 1,
            ControlKind::Vector { components, .. } => *components,
            ControlKind::Color { alpha, .. } => 3 + usize::from(*alpha),
            ControlKind::Matrix { columns, rows } => columns * rows,
            ControlKind::Texture { .. } | ControlKind::Unsupported => 0,
        }
    }

    /// A short name, for tests and tooltips.
    pub fn name(&self) -> &'static str {
        match self {
            ControlKind::Slider { .. } => "slider",
            ControlKind::IntSlider { .. } => "int slider",
            ControlKind::IntDrag { .. } => "int drag",
            ControlKind::Checkbox => "checkbox",
            ControlKind::Vector { .. } => "vector",
            ControlKind::Color { .. } => "color",
            ControlKind::Matrix { .. } => "matrix",
            ControlKind::Texture { .. } => "texture",
            ControlKind::Unsupported => "unsupported",
        }
    }
}

/// One uniform's control.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlSpec {
    /// The uniform's name in GLSL (the key of values and actions).
    pub name: String,
    /// `@label`, else the name.
    pub label: String,
    /// The element type as GLSL spells it (`vec3`, `sampler2D`).
    pub glsl_type: String,
    /// The array length, for arrays; the control repeats per element.
    pub array_len: Option<u32>,
    pub kind: ControlKind,
    /// The shader's default (`@default`, else the GLSL initialiser), all
    /// elements; colours linear.
    pub default: Option<Vec<f32>>,
    /// Fed by the engine: shown, not editable.
    pub semantic: bool,
    /// `@hidden`.
    pub hidden: bool,
    /// The linked program uses it (the driver keeps only uniforms it needs).
    pub active: bool,
    /// Where it is declared (`None` for uniforms only the driver reports).
    pub declared_at: Option<(PathBuf, u32)>,
}

impl ControlSpec {
    /// Elements: the array length, else 1.
    pub fn elements(&self) -> usize {
        self.array_len.map_or(1, |n| n.max(1) as usize)
    }

    /// Floats in the whole value (0 for samplers).
    pub fn components(&self) -> usize {
        self.kind.components() * self.elements()
    }

    /// Not editable: engine-fed, a matrix, or a type without a control.
    pub fn read_only(&self) -> bool {
        self.semantic
            || matches!(
                self.kind,
                ControlKind::Matrix { .. } | ControlKind::Unsupported
            )
    }

    /// Whether it can be written to a preset's `[uniforms]` (an editable number).
    pub fn saveable(&self) -> bool {
        !self.read_only() && !matches!(self.kind, ControlKind::Texture { .. })
    }
}

/// An active uniform as the linked program reports it: the part of the
/// uniform table the controls need.
#[derive(Debug, Clone, PartialEq)]
pub struct ActiveInfo {
    pub name: String,
    pub type_name: String,
    pub size: i32,
    pub unit: Option<u32>,
    pub semantic: bool,
}

/// The controls for every uniform `program` declares or uses.
pub fn control_specs(program: &PassProgram) -> Vec<ControlSpec> {
    let table = &program.table;
    let mut active: Vec<ActiveInfo> = table
        .semantic
        .iter()
        .map(|(s, _, unit)| ActiveInfo {
            name: s.name().to_string(),
            type_name: s.glsl_type().to_string(),
            size: 1,
            unit: *unit,
            semantic: true,
        })
        .collect();
    active.extend(table.user.iter().map(|u| ActiveInfo {
        name: u.name.clone(),
        type_name: u.type_name.to_string(),
        size: u.size,
        unit: u.unit,
        semantic: false,
    }));
    specs_from(&program.reflected, &active, &program.shader_defaults)
}

/// [`control_specs`] from its parts: the declarations, the active uniforms
/// and the shader defaults by name.
pub fn specs_from(
    reflected: &[ReflectedUniform],
    active: &[ActiveInfo],
    defaults: &HashMap<String, Vec<f32>>,
) -> Vec<ControlSpec> {
    let mut out: Vec<ControlSpec> = Vec::new();
    for r in reflected {
        if !is_known_type(&r.glsl_type) {
            // A struct: its members come from the active list below.
            continue;
        }
        let found = active.iter().find(|a| a.name == r.name);
        let semantic = match found {
            Some(a) => a.semantic,
            None => Semantic::from_name(&r.name).is_some_and(|s| s.glsl_type() == r.glsl_type),
        };
        let default = defaults.get(&r.name).cloned();
        let a = &r.annotations;
        let kind = kind_for(
            &r.name,
            &r.glsl_type,
            Hints {
                range: a.range.map(|(lo, hi)| (lo as f32, hi as f32)),
                step: a.step.map(|s| s as f32),
                log: a.log,
                color: a.color,
                default: default.as_ref().and_then(|d| d.first().copied()),
                unit: found.and_then(|f| f.unit),
            },
        );
        out.push(ControlSpec {
            name: r.name.clone(),
            label: a.label.clone().unwrap_or_else(|| r.name.clone()),
            glsl_type: r.glsl_type.clone(),
            array_len: r.array_len.filter(|&n| n > 0),
            kind,
            default,
            semantic,
            hidden: a.hidden,
            active: found.is_some(),
            declared_at: Some((r.file.clone(), r.line)),
        });
    }
    for a in active {
        if out.iter().any(|s| s.name == a.name) {
            continue;
        }
        let default = defaults.get(&a.name).cloned();
        let kind = kind_for(
            &a.name,
            &a.type_name,
            Hints {
                default: default.as_ref().and_then(|d| d.first().copied()),
                unit: a.unit,
                ..Hints::default()
            },
        );
        out.push(ControlSpec {
            name: a.name.clone(),
            label: a.name.clone(),
            glsl_type: a.type_name.clone(),
            array_len: (a.size > 1).then_some(a.size as u32),
            kind,
            default,
            semantic: a.semantic,
            hidden: false,
            active: true,
            declared_at: None,
        });
    }
    out
}

/// The editable numbers of `values` to write to a preset's `[uniforms]`:
/// one entry per saveable spec that has a value, in spec order.
pub fn values_to_save(
    specs: &[ControlSpec],
    values: &std::collections::BTreeMap<String, Vec<f32>>,
) -> Vec<(String, Vec<f32>)> {
    specs
        .iter()
        .filter(|s| s.saveable())
        .filter_map(|s| values.get(&s.name).map(|v| (s.name.clone(), v.clone())))
        .collect()
}

#[derive(Debug, Clone, Copy, Default)]
struct Hints {
    range: Option<(f32, f32)>,
    step: Option<f32>,
    log: bool,
    color: bool,
    default: Option<f32>,
    unit: Option<u32>,
}

fn is_known_type(t: &str) -> bool {
    matches!(t, "float" | "int" | "uint" | "bool" | "double")
        || vector_parts(t).is_some()
        || matrix_parts(t).is_some()
        || is_sampler(t)
        || t.starts_with("dvec")
        || t.starts_with("dmat")
}

fn is_sampler(t: &str) -> bool {
    t.starts_with("sampler") || t.starts_with("isampler") || t.starts_with("usampler")
}

/// `vec3` → (Float, 3), `bvec2` → (Bool, 2).
fn vector_parts(t: &str) -> Option<(Element, usize)> {
    let (element, rest) = if let Some(r) = t.strip_prefix("vec") {
        (Element::Float, r)
    } else if let Some(r) = t.strip_prefix("ivec") {
        (Element::Int, r)
    } else if let Some(r) = t.strip_prefix("uvec") {
        (Element::Uint, r)
    } else if let Some(r) = t.strip_prefix("bvec") {
        (Element::Bool, r)
    } else {
        return None;
    };
    match rest {
        "2" => Some((element, 2)),
        "3" => Some((element, 3)),
        "4" => Some((element, 4)),
        _ => None,
    }
}

/// `mat4` → (4, 4), `mat3x2` → (3 columns, 2 rows).
fn matrix_parts(t: &str) -> Option<(usize, usize)> {
    let rest = t.strip_prefix("mat")?;
    let dim = |s: &str| match s {
        "2" => Some(2),
        "3" => Some(3),
        "4" => Some(4),
        _ => None,
    };
    match rest.split_once('x') {
        Some((c, r)) => Some((dim(c)?, dim(r)?)),
        None => dim(rest).map(|n| (n, n)),
    }
}

/// The words of a camelCase / snake_case name, lower case.
fn words(name: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut current = String::new();
    let mut prev_lower = false;
    for c in name.chars() {
        if c == '_' || !c.is_alphanumeric() {
            if !current.is_empty() {
                out.push(std::mem::take(&mut current));
            }
            prev_lower = false;
            continue;
        }
        if c.is_uppercase() && prev_lower && !current.is_empty() {
            out.push(std::mem::take(&mut current));
        }
        prev_lower = c.is_lowercase() || c.is_ascii_digit();
        current.extend(c.to_lowercase());
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// Whether the name reads as a 0..1 factor ([`FACTOR_WORDS`]).
pub fn is_factor_name(name: &str) -> bool {
    words(name)
        .iter()
        .any(|w| FACTOR_WORDS.contains(&w.as_str()))
}

/// Whether the name reads as a colour ([`COLOR_WORDS`], as substrings).
pub fn is_color_name(name: &str) -> bool {
    let lower = name.to_lowercase();
    COLOR_WORDS.iter().any(|w| lower.contains(w))
}

/// The slider range of a `float` without `@range` (see the module docs).
pub fn default_float_range(name: &str, default: Option<f32>) -> (f32, f32) {
    if is_factor_name(name) {
        return (0.0, 1.0);
    }
    let d = default.filter(|d| d.is_finite()).unwrap_or(0.0);
    ((2.0 * d).min(0.0), (2.0 * d).max(1.0))
}

fn kind_for(name: &str, glsl_type: &str, h: Hints) -> ControlKind {
    match glsl_type {
        "float" => {
            let (min, max) = h
                .range
                .unwrap_or_else(|| default_float_range(name, h.default));
            ControlKind::Slider {
                min,
                max,
                step: h.step,
                log: h.log,
            }
        }
        "int" => match h.range {
            Some((lo, hi)) if lo.ceil() <= hi.floor() => ControlKind::IntSlider {
                min: lo.ceil() as i32,
                max: hi.floor() as i32,
            },
            _ => ControlKind::IntDrag { unsigned: false },
        },
        "uint" => ControlKind::IntDrag { unsigned: true },
        "bool" => ControlKind::Checkbox,
        t if is_sampler(t) => ControlKind::Texture { slot: h.unit },
        t => {
            if let Some((element, components)) = vector_parts(t) {
                if element == Element::Float && components >= 3 && (h.color || is_color_name(name))
                {
                    return ControlKind::Color {
                        alpha: components == 4,
                        space: ColorSpace::Linear,
                    };
                }
                return ControlKind::Vector {
                    components,
                    element,
                    range: h.range,
                };
            }
            if let Some((columns, rows)) = matrix_parts(t) {
                return ControlKind::Matrix { columns, rows };
            }
            ControlKind::Unsupported
        }
    }
}

// ---- colour display ----

/// The sRGB encoding (0..1) of a linear value (0..1, clamped).
pub fn linear_to_srgb(linear: f32) -> f32 {
    let l = linear.clamp(0.0, 1.0);
    if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// The linear value (0..1) of an sRGB-encoded one (0..1, clamped).
pub fn srgb_to_linear(srgb: f32) -> f32 {
    let s = srgb.clamp(0.0, 1.0);
    if s <= 0.040_45 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// `#rrggbb` of the sRGB encoding of a linear colour (extra components ignored).
pub fn srgb_hex(linear: &[f32]) -> String {
    let mut s = String::from("#");
    for i in 0..3 {
        let v = linear.get(i).copied().unwrap_or(0.0);
        let byte = (linear_to_srgb(v) * 255.0).round() as u8;
        s.push_str(&format!("{byte:02x}"));
    }
    s
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::glsl::reflect;
    use crate::glsl::source::{MemoryLoader, expand};
    use crate::glsl::validate::validate;
    use crate::stage::Stage;

    /// Reflects a fragment shader's uniforms without GL.
    fn reflect_text(text: &str) -> (Vec<ReflectedUniform>, HashMap<String, Vec<f32>>) {
        let mut loader = MemoryLoader::default().with("/t/s.frag", text);
        let expanded = expand(Path::new("/t/s.frag"), &mut loader).unwrap();
        let validation = validate(&expanded, Stage::Fragment);
        let (uniforms, _) = reflect::reflect(&validation, &expanded);
        let defaults = uniforms
            .iter()
            .filter_map(|u| {
                let d = u.annotations.default.as_ref().or(u.initializer.as_ref())?;
                Some((u.name.clone(), d.iter().map(|&x| x as f32).collect()))
            })
            .collect();
        (uniforms, defaults)
    }

    fn active(name: &str, type_name: &str) -> ActiveInfo {
        ActiveInfo {
            name: name.into(),
            type_name: type_name.into(),
            size: 1,
            unit: None,
            semantic: Semantic::from_name(name).is_some_and(|s| s.glsl_type() == type_name),
        }
    }

    const SHADER: &str = "#version 330 core
uniform float roughness;
uniform float gain = 5.0;
uniform float bias;
uniform float offset = -2.0;
uniform float expo;        // @range(0.01, 100) @log @step(0.5)
uniform int count;         // @range(0.5, 8.5)
uniform int seed;
uniform uint mask;
uniform bool enabled;      // @label(\"Enabled\") @default(1)
uniform vec3 baseColour;
uniform vec4 tint;         // @color
uniform vec3 SpecularTint;
uniform vec3 offset3;      // @range(-1, 1)
uniform vec2 uvScale = vec2(1.0, 2.0);
uniform ivec2 cells;
uniform mat4 worldTransform; // @hidden
uniform mat3x2 skew;
uniform sampler2D albedoMap;
uniform float weights[3];
uniform vec3 lightDir;
out vec4 color;
void main() {
    color = vec4(roughness + gain + bias + offset + expo + float(count + seed) + float(mask)
        + weights[0] + skew[0][0] + lightDir.x, baseColour + SpecularTint + offset3 + tint.rgb)
        + vec4(uvScale, vec2(cells)) + texture(albedoMap, uvScale) + worldTransform[0];
    if (!enabled) color = vec4(0.0);
}
";

    fn by_name<'a>(specs: &'a [ControlSpec], name: &str) -> &'a ControlSpec {
        specs
            .iter()
            .find(|s| s.name == name)
            .unwrap_or_else(|| panic!("no spec for {name}"))
    }

    #[test]
    fn every_type_gets_its_control() {
        let (reflected, defaults) = reflect_text(SHADER);
        let mut act: Vec<ActiveInfo> = reflected
            .iter()
            .map(|r| active(&r.name, &r.glsl_type))
            .collect();
        act.iter_mut().find(|a| a.name == "albedoMap").unwrap().unit = Some(2);
        act.iter_mut().find(|a| a.name == "weights").unwrap().size = 3;
        let specs = specs_from(&reflected, &act, &defaults);
        let names: Vec<&str> = specs.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "roughness",
                "gain",
                "bias",
                "offset",
                "expo",
                "count",
                "seed",
                "mask",
                "enabled",
                "baseColour",
                "tint",
                "SpecularTint",
                "offset3",
                "uvScale",
                "cells",
                "worldTransform",
                "skew",
                "albedoMap",
                "weights",
                "lightDir"
            ]
        );
        let slider = |min: f32, max: f32| ControlKind::Slider {
            min,
            max,
            step: None,
            log: false,
        };
        assert_eq!(by_name(&specs, "roughness").kind, slider(0.0, 1.0));
        assert_eq!(by_name(&specs, "gain").kind, slider(0.0, 10.0));
        assert_eq!(by_name(&specs, "bias").kind, slider(0.0, 1.0));
        assert_eq!(by_name(&specs, "offset").kind, slider(-4.0, 1.0));
        assert_eq!(
            by_name(&specs, "expo").kind,
            ControlKind::Slider {
                min: 0.01,
                max: 100.0,
                step: Some(0.5),
                log: true
            }
        );
        assert_eq!(
            by_name(&specs, "count").kind,
            ControlKind::IntSlider { min: 1, max: 8 }
        );
        assert_eq!(
            by_name(&specs, "seed").kind,
            ControlKind::IntDrag { unsigned: false }
        );
        assert_eq!(
            by_name(&specs, "mask").kind,
            ControlKind::IntDrag { unsigned: true }
        );
        let enabled = by_name(&specs, "enabled");
        assert_eq!(enabled.kind, ControlKind::Checkbox);
        assert_eq!(enabled.label, "Enabled");
        assert_eq!(enabled.default, Some(vec![1.0]));
        let color = |alpha| ControlKind::Color {
            alpha,
            space: ColorSpace::Linear,
        };
        assert_eq!(by_name(&specs, "baseColour").kind, color(false));
        assert_eq!(by_name(&specs, "tint").kind, color(true));
        assert_eq!(by_name(&specs, "SpecularTint").kind, color(false));
        assert_eq!(
            by_name(&specs, "offset3").kind,
            ControlKind::Vector {
                components: 3,
                element: Element::Float,
                range: Some((-1.0, 1.0))
            }
        );
        let uv = by_name(&specs, "uvScale");
        assert_eq!(uv.default, Some(vec![1.0, 2.0]));
        assert_eq!(uv.components(), 2);
        assert_eq!(
            by_name(&specs, "cells").kind,
            ControlKind::Vector {
                components: 2,
                element: Element::Int,
                range: None
            }
        );
        let world = by_name(&specs, "worldTransform");
        assert!(world.hidden && world.semantic && world.read_only());
        assert_eq!(
            world.kind,
            ControlKind::Matrix {
                columns: 4,
                rows: 4
            }
        );
        assert_eq!(
            by_name(&specs, "skew").kind,
            ControlKind::Matrix {
                columns: 3,
                rows: 2
            }
        );
        assert_eq!(
            by_name(&specs, "albedoMap").kind,
            ControlKind::Texture { slot: Some(2) }
        );
        let weights = by_name(&specs, "weights");
        assert_eq!((weights.array_len, weights.components()), (Some(3), 3));
        let light = by_name(&specs, "lightDir");
        assert!(light.semantic && light.read_only() && !light.saveable());
        assert!(specs.iter().all(|s| s.active));
    }

    #[test]
    fn inactive_and_undeclared_uniforms() {
        let (reflected, defaults) = reflect_text(SHADER);
        // Only two survive linking, and the driver reports a struct member
        // the declarations do not name.
        let act = vec![
            active("gain", "float"),
            active("time", "float"),
            active("light.color", "vec3"),
        ];
        let specs = specs_from(&reflected, &act, &defaults);
        assert!(by_name(&specs, "gain").active);
        assert!(!by_name(&specs, "roughness").active);
        // Not active, but still the engine's by name and type.
        assert!(by_name(&specs, "lightDir").semantic);
        let member = specs.last().unwrap();
        assert_eq!(member.name, "light.color");
        assert_eq!(member.declared_at, None);
        assert!(matches!(member.kind, ControlKind::Color { .. }));
        let time = by_name(&specs, "time");
        assert!(time.semantic && time.active);
    }

    #[test]
    fn name_rules() {
        assert!(is_factor_name("aoStrength"));
        assert!(is_factor_name("metallic_factor"));
        assert!(is_factor_name("Roughness"));
        assert!(!is_factor_name("chaos"));
        assert!(!is_factor_name("envIntensity"));
        assert!(is_color_name("lightColor"));
        assert!(is_color_name("ALBEDO"));
        assert!(is_color_name("emissiveTint"));
        assert!(!is_color_name("lightDir"));
        assert_eq!(default_float_range("shininess", Some(32.0)), (0.0, 64.0));
        assert_eq!(default_float_range("k", Some(0.3)), (0.0, 1.0));
        assert_eq!(default_float_range("k", None), (0.0, 1.0));
        assert_eq!(default_float_range("k", Some(f32::NAN)), (0.0, 1.0));
        assert_eq!(words("envIntensity"), ["env", "intensity"]);
        assert_eq!(words("shadow_bias2Min"), ["shadow", "bias2", "min"]);
        assert_eq!(words("HDRScale"), ["hdrscale"]);
    }

    #[test]
    fn srgb_round_trip_and_hex() {
        for i in 0..=20 {
            let v = i as f32 / 20.0;
            assert!((srgb_to_linear(linear_to_srgb(v)) - v).abs() < 1e-5, "{v}");
        }
        // Linear 0.5 is sRGB 188 (0xbc); linear 0.214 is about sRGB 0.5.
        assert_eq!(srgb_hex(&[1.0, 0.5, 0.0]), "#ffbc00");
        assert!((linear_to_srgb(0.214_041) - 0.5).abs() < 1e-4);
        assert_eq!(srgb_hex(&[2.0, -1.0, 0.0, 0.5]), "#ff0000");
    }

    #[test]
    fn values_to_save_keeps_editable_numbers_only() {
        let (reflected, defaults) = reflect_text(SHADER);
        let act: Vec<ActiveInfo> = reflected
            .iter()
            .map(|r| active(&r.name, &r.glsl_type))
            .collect();
        let specs = specs_from(&reflected, &act, &defaults);
        let values: std::collections::BTreeMap<String, Vec<f32>> = [
            ("gain", vec![3.0]),
            ("lightDir", vec![0.0, 1.0, 0.0]),
            ("worldTransform", vec![1.0; 16]),
            ("albedoMap", vec![]),
            ("tint", vec![1.0, 0.0, 0.0, 1.0]),
            ("unknown", vec![1.0]),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        assert_eq!(
            values_to_save(&specs, &values),
            vec![
                ("gain".to_string(), vec![3.0]),
                ("tint".to_string(), vec![1.0, 0.0, 0.0, 1.0])
            ]
        );
    }
}

//! The controls generated for every shipped preset's programs, against
//! lists written out by hand from the shaders' declarations and
//! annotations (shaders/*.vert, shaders/*.frag).
//!
//! Texture units are not compared (the driver orders active uniforms), only
//! that an active sampler has one. Whether a uniform survives linking is
//! compared only where the shader's output depends on it; for the rest
//! (`eyePos` in a vertex shader that does not use it, a transform feeding
//! an unread varying) the driver is free to choose.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use shadelab::glsl::source::{FsLoader, MemoryLoader};
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::preset::Preset;
use shadelab::render::Renderer;
use shadelab::render::program;
use shadelab::ui::controls::{ColorSpace, ControlKind, ControlSpec, Element, control_specs};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn gl() -> HeadlessGl {
    // SAFETY: set before any context exists; every test sets the same value.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    HeadlessGl::new(Profile::Core).expect("a headless GL context")
}

/// One expected control.
#[derive(Debug, Clone)]
struct Want {
    name: &'static str,
    kind: ControlKind,
    label: Option<&'static str>,
    semantic: bool,
    hidden: bool,
    /// `Some`: must be (in)active; `None`: the driver decides.
    active: Option<bool>,
    default: Option<Vec<f32>>,
}

fn want(name: &'static str, kind: ControlKind) -> Want {
    Want {
        name,
        kind,
        label: None,
        semantic: false,
        hidden: false,
        active: Some(true),
        default: None,
    }
}

impl Want {
    fn label(mut self, l: &'static str) -> Self {
        self.label = Some(l);
        self
    }
    fn semantic(mut self) -> Self {
        self.semantic = true;
        self
    }
    fn hidden(mut self) -> Self {
        self.hidden = true;
        self
    }
    fn maybe_active(mut self) -> Self {
        self.active = None;
        self
    }
    fn default(mut self, d: &[f32]) -> Self {
        self.default = Some(d.to_vec());
        self
    }
}

fn slider(min: f32, max: f32, step: Option<f32>, log: bool) -> ControlKind {
    ControlKind::Slider {
        min,
        max,
        step,
        log,
    }
}

fn rgb() -> ControlKind {
    ControlKind::Color {
        alpha: false,
        space: ColorSpace::Linear,
    }
}

fn vec3() -> ControlKind {
    ControlKind::Vector {
        components: 3,
        element: Element::Float,
        range: None,
    }
}

fn mat4() -> ControlKind {
    ControlKind::Matrix {
        columns: 4,
        rows: 4,
    }
}

/// A texture; the unit is checked separately.
fn texture() -> ControlKind {
    ControlKind::Texture { slot: None }
}

// ---- what each shader declares ----

fn common_vert() -> Vec<Want> {
    vec![
        want("worldTransform", mat4()).semantic().hidden(),
        want("viewProjTransform", mat4()).semantic().hidden(),
        want("lightCameraTransform", mat4())
            .semantic()
            .hidden()
            .maybe_active(),
        want("eyePos", vec3()).semantic().hidden().maybe_active(),
    ]
}

fn light_dir_and_color() -> Vec<Want> {
    vec![
        want("lightDir", vec3())
            .semantic()
            .label("Direction to light")
            .default(&[0.3, 1.0, 0.5]),
        want("lightColor", rgb())
            .semantic()
            .label("Light colour")
            .default(&[1.0, 1.0, 1.0]),
    ]
}

fn shadow_uniforms() -> Vec<Want> {
    vec![
        want("shadowMap", texture()).semantic().hidden(),
        want("shadowBiasMin", slider(0.0, 0.01, Some(0.0001), false)).default(&[0.001]),
        want("shadowBiasMax", slider(0.0, 0.05, Some(0.0001), false)).default(&[0.01]),
        want("shadowPcf", ControlKind::Checkbox)
            .label("Soft shadow edges (PCF)")
            .default(&[1.0]),
    ]
}

fn sky_pass() -> Vec<Want> {
    vec![
        want("invViewProjTransform", mat4()).semantic().hidden(),
        want("eyePos", vec3()).semantic().hidden(),
        want("envMap", texture()).semantic().label("Environment"),
        want("envIntensity", slider(0.0, 4.0, Some(0.01), false))
            .label("Environment intensity")
            .default(&[1.0]),
    ]
}

fn flat_forward() -> Vec<Want> {
    let mut w = common_vert();
    w.extend(light_dir_and_color());
    w.push(
        want("lightIntensity", slider(0.01, 100.0, None, true))
            .semantic()
            .default(&[1.0]),
    );
    w.push(
        want("albedo", rgb())
            .label("Albedo")
            .default(&[0.8, 0.8, 0.8]),
    );
    w
}

fn blinn_phong_forward() -> Vec<Want> {
    let mut w = common_vert();
    // eyePos is declared again in the fragment shader, and used there.
    w[3].active = Some(true);
    w.extend(light_dir_and_color());
    w.extend([
        want("ambientColor", rgb())
            .label("Ambient")
            .default(&[0.05, 0.05, 0.05]),
        want("diffuseColor", rgb())
            .label("Diffuse")
            .default(&[0.8, 0.8, 0.8]),
        want("specularColor", rgb())
            .label("Specular")
            .default(&[0.5, 0.5, 0.5]),
        want("shininess", slider(1.0, 1024.0, Some(1.0), true)).default(&[32.0]),
        want("diffuseMap", texture()).label("Diffuse map"),
        want("specularMap", texture()).label("Specular map"),
        want("normalMap", texture()).label("Normal map"),
        want("emissiveMap", texture()).label("Emissive map"),
    ]);
    w.extend(shadow_uniforms());
    w
}

fn pbr_forward() -> Vec<Want> {
    let mut w = common_vert();
    w[3].active = Some(true);
    w.extend(light_dir_and_color());
    w.extend([
        want("lightIntensity", slider(0.01, 100.0, None, true))
            .semantic()
            .default(&[3.0]),
        want("albedo", rgb())
            .label("Albedo")
            .default(&[1.0, 0.5, 0.2]),
        want("metallic", slider(0.0, 1.0, Some(0.01), false)).default(&[0.0]),
        want("roughness", slider(0.0, 1.0, Some(0.01), false)).default(&[0.5]),
        want("ao", slider(0.0, 1.0, Some(0.01), false))
            .label("Ambient occlusion")
            .default(&[1.0]),
        want("ambientLevel", slider(0.0, 1.0, Some(0.001), false)).default(&[0.03]),
        want("aoMap", texture()).label("AO map"),
        want("envMap", texture()).semantic().label("Environment"),
        want("envIntensity", slider(0.0, 4.0, Some(0.01), false))
            .label("Environment intensity")
            .default(&[1.0]),
    ]);
    w.extend(shadow_uniforms());
    w
}

fn reflection_forward() -> Vec<Want> {
    let mut w = common_vert();
    w[3].active = Some(true);
    w.extend(light_dir_and_color());
    w.extend([
        want("lightIntensity", slider(0.01, 100.0, None, true))
            .semantic()
            .default(&[3.0]),
        want("albedo", rgb())
            .label("Reflectance / albedo")
            .default(&[1.0, 1.0, 1.0]),
        want("metallic", slider(0.0, 1.0, Some(0.01), false)).default(&[1.0]),
        want("roughness", slider(0.0, 1.0, Some(0.01), false)).default(&[0.2]),
        want("mirror", ControlKind::Checkbox)
            .label("Perfect mirror")
            .default(&[1.0]),
        want("envMap", texture()).semantic().label("Environment"),
        want("envIntensity", slider(0.0, 4.0, Some(0.01), false))
            .label("Environment intensity")
            .default(&[1.0]),
    ]);
    w
}

fn shadow_pass() -> Vec<Want> {
    vec![
        want("worldTransform", mat4()).semantic().hidden(),
        want("lightCameraTransform", mat4()).semantic().hidden(),
    ]
}

/// Differences between the specs and the expectation, one line each.
fn compare(context: &str, got: &[ControlSpec], wanted: &[Want]) -> Vec<String> {
    let mut problems = Vec::new();
    let got_names: Vec<&str> = got.iter().map(|s| s.name.as_str()).collect();
    let wanted_names: Vec<&str> = wanted.iter().map(|w| w.name).collect();
    if got_names != wanted_names {
        problems.push(format!(
            "{context}: uniforms\n   got {got_names:?}\n  want {wanted_names:?}"
        ));
        return problems;
    }
    for (s, w) in got.iter().zip(wanted) {
        let at = format!("{context}: `{}`", w.name);
        let kind_matches = match (&s.kind, &w.kind) {
            (ControlKind::Texture { slot }, ControlKind::Texture { .. }) => {
                if s.active && slot.is_none() {
                    problems.push(format!("{at}: an active sampler without a unit"));
                }
                true
            }
            (a, b) => a == b,
        };
        if !kind_matches {
            problems.push(format!("{at}: kind {:?}, want {:?}", s.kind, w.kind));
        }
        let label = w.label.unwrap_or(w.name);
        if s.label != label {
            problems.push(format!("{at}: label {:?}, want {label:?}", s.label));
        }
        if (s.semantic, s.hidden) != (w.semantic, w.hidden) {
            problems.push(format!(
                "{at}: (semantic, hidden) = {:?}, want {:?}",
                (s.semantic, s.hidden),
                (w.semantic, w.hidden)
            ));
        }
        if let Some(active) = w.active
            && s.active != active
        {
            problems.push(format!("{at}: active {}, want {active}", s.active));
        }
        if s.default != w.default {
            problems.push(format!(
                "{at}: default {:?}, want {:?}",
                s.default, w.default
            ));
        }
        if s.array_len.is_some() {
            problems.push(format!("{at}: not an array"));
        }
    }
    problems
}

#[test]
fn every_shipped_preset_gets_the_expected_controls() {
    let gl = gl();
    let cases: Vec<(&str, Vec<Vec<Want>>)> = vec![
        ("flat", vec![flat_forward()]),
        ("blinn_phong", vec![blinn_phong_forward()]),
        ("pbr", vec![sky_pass(), pbr_forward()]),
        ("shadow", vec![shadow_pass(), blinn_phong_forward()]),
        ("reflection", vec![sky_pass(), reflection_forward()]),
    ];
    let mut problems = Vec::new();
    for (name, passes) in cases {
        let preset = Preset::load(root().join("presets").join(format!("{name}.toml")))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let renderer = Renderer::new(gl.gl(), &preset, BTreeMap::new(), &mut FsLoader)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(renderer.pass_count(), passes.len(), "{name}: passes");
        for (i, wanted) in passes.iter().enumerate() {
            let specs = control_specs(renderer.program(i));
            problems.extend(compare(&format!("{name} pass {i}"), &specs, wanted));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Uniforms without annotations get the documented default ranges and kinds.
#[test]
fn unannotated_uniforms_get_default_ranges() {
    let gl = gl();
    let vert = "#version 330 core\n\
layout(location = 0) in vec3 position;\n\
void main() { gl_Position = vec4(position, 1.0); }\n";
    let frag = "#version 330 core\n\
uniform float roughness;\n\
uniform float aoStrength;\n\
uniform float exposure = 5.0;\n\
uniform float gain;\n\
uniform int steps;\n\
uniform vec3 baseColour;\n\
uniform vec4 emissiveTint;\n\
uniform vec2 offset;\n\
uniform float weights[4];\n\
uniform sampler2D detail;\n\
out vec4 color;\n\
void main() {\n\
    float w = weights[0] + weights[1] + weights[2] + weights[3];\n\
    color = vec4(baseColour * (roughness + aoStrength + exposure + gain + float(steps) + w), 1.0)\n\
        + emissiveTint + vec4(offset, 0.0, 0.0) + texture(detail, offset);\n\
}\n";
    let mut loader = MemoryLoader::default()
        .with("/mem/t.vert", vert)
        .with("/mem/t.frag", frag);
    let built = program::build(
        gl.gl(),
        Path::new("/mem/t.vert"),
        Path::new("/mem/t.frag"),
        &mut loader,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let specs = control_specs(&built);
    let got: Vec<(&str, &ControlKind, Option<u32>)> = specs
        .iter()
        .map(|s| (s.name.as_str(), &s.kind, s.array_len))
        .collect();
    let unit = specs
        .iter()
        .find(|s| s.name == "detail")
        .and_then(|s| match s.kind {
            ControlKind::Texture { slot } => slot,
            _ => None,
        });
    assert!(unit.is_some(), "the sampler has a unit");
    let expected_detail = ControlKind::Texture { slot: unit };
    let expected: Vec<(&str, ControlKind, Option<u32>)> = vec![
        ("roughness", slider(0.0, 1.0, None, false), None),
        ("aoStrength", slider(0.0, 1.0, None, false), None),
        ("exposure", slider(0.0, 10.0, None, false), None),
        ("gain", slider(0.0, 1.0, None, false), None),
        ("steps", ControlKind::IntDrag { unsigned: false }, None),
        ("baseColour", rgb(), None),
        (
            "emissiveTint",
            ControlKind::Color {
                alpha: true,
                space: ColorSpace::Linear,
            },
            None,
        ),
        (
            "offset",
            ControlKind::Vector {
                components: 2,
                element: Element::Float,
                range: None,
            },
            None,
        ),
        ("weights", slider(0.0, 1.0, None, false), Some(4)),
        ("detail", expected_detail, None),
    ];
    let expected: Vec<(&str, &ControlKind, Option<u32>)> =
        expected.iter().map(|(n, k, a)| (*n, k, *a)).collect();
    assert_eq!(got, expected);
    assert!(specs.iter().all(|s| s.active && !s.semantic && !s.hidden));
    let exposure = specs.iter().find(|s| s.name == "exposure").unwrap();
    assert_eq!(exposure.default, Some(vec![5.0]));
}

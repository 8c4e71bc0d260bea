//! The pixel probe's interpreter on small shaders validated by shadelab's
//! own pipeline, with values worked out by hand, and on every shipped
//! shader with plausible inputs.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use shadelab::glsl::reflect::reflect;
use shadelab::glsl::source::{self, Expanded, FsLoader, MemoryLoader};
use shadelab::glsl::validate::{Validation, Verdict, validate};
use shadelab::probe::texture::{Compare, Filter, Level, SamplerState, Texture, Wrap};
use shadelab::probe::{
    self, Derivatives, FlagKind, FragmentLane, Options, ProbeResult, Quad, SpanMap, StopKind,
    Uniforms, Value, VertexInput,
};
use shadelab::stage::Stage;

struct Compiled {
    module: naga::Module,
    info: naga::valid::ModuleInfo,
    spans: SpanMap,
    renames: Vec<(String, String)>,
    expanded: Expanded,
    validation: Validation,
}

fn judged(expanded: Expanded, stage: Stage) -> Compiled {
    let validation = validate(&expanded, stage);
    assert_eq!(
        validation.verdict,
        Verdict::Ok,
        "{:#?}",
        validation.diagnostics
    );
    let module = validation.module.clone().expect("a module");
    let info = probe::analyse(&module).expect("valid");
    Compiled {
        spans: SpanMap::new(&validation.bridged, &expanded),
        renames: validation.bridged.renames.clone(),
        module,
        info,
        expanded,
        validation,
    }
}

fn compile(src: &str, stage: Stage) -> Compiled {
    let name = if stage == Stage::Vertex {
        "t.vert"
    } else {
        "t.frag"
    };
    let e = source::expand_text(Path::new(name), src.into(), &mut MemoryLoader::default())
        .expect("expands");
    judged(e, stage)
}

fn shipped(name: &str) -> Compiled {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("shaders")
        .join(name);
    let stage = if name.ends_with(".vert") {
        Stage::Vertex
    } else {
        Stage::Fragment
    };
    judged(
        source::expand(&path, &mut FsLoader).expect("expands"),
        stage,
    )
}

/// A quad at pixel (0, 0) whose lanes get `varyings(x, y)`.
fn quad_with(varyings: impl Fn(f32, f32) -> Vec<(&'static str, Value)>) -> Quad {
    Quad::around(0, 0, |x, y| {
        let mut lane = FragmentLane::at(x, y);
        let (fx, fy) = (lane.frag_coord[0], lane.frag_coord[1]);
        lane.varyings = varyings(fx, fy)
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect();
        lane
    })
}

fn run(c: &Compiled, uniforms: &[(&str, &[f32])], quad: &Quad) -> ProbeResult {
    run_with(c, uniforms, Vec::new(), quad, Derivatives::Coarse)
}

fn run_with(
    c: &Compiled,
    uniforms: &[(&str, &[f32])],
    textures: Vec<(&str, Texture)>,
    quad: &Quad,
    derivatives: Derivatives,
) -> ProbeResult {
    let mut u = Uniforms::new(&c.module, &c.renames);
    for (name, v) in uniforms {
        u.set_f32s(name, v).unwrap_or_else(|e| panic!("{e}"));
    }
    for (name, t) in textures {
        u.set_texture(name, t).unwrap_or_else(|e| panic!("{e}"));
    }
    let options = Options {
        spans: Some(&c.spans),
        derivatives,
        ..Options::default()
    };
    probe::run_fragment(&c.module, &c.info, "main", quad, &u, &options).expect("inputs fit")
}

fn color(r: &ProbeResult) -> [f32; 4] {
    assert!(r.not_modelled.is_empty(), "{:#?}", r.not_modelled);
    r.color(0).expect("a colour output")
}

fn plain_quad() -> Quad {
    quad_with(|_, _| Vec::new())
}

#[test]
fn a_loop_with_break_sums_and_traces_each_iteration() {
    let c = compile(
        "#version 330 core
out vec4 o;
void main() {
    float s = 0.0;
    for (int i = 0; i < 10; ++i) {
        if (i == 4) break;
        s += float(i);
    }
    o = vec4(s, 0.0, 0.0, 1.0);
}
",
        Stage::Fragment,
    );
    let r = run(&c, &[], &plain_quad());
    assert_eq!(color(&r), [6.0, 0.0, 0.0, 1.0]);
    let sums: Vec<(f32, Vec<u32>, u32)> = r
        .trace
        .entries
        .iter()
        .filter(|e| e.name == "s")
        .map(|e| {
            let line = e.location.as_ref().map_or(0, |l| l.line);
            (e.value.to_f32s().unwrap()[0], e.iterations.clone(), line)
        })
        .collect();
    assert_eq!(
        sums,
        vec![
            (0.0, vec![], 4),
            (0.0, vec![0], 7),
            (1.0, vec![1], 7),
            (3.0, vec![2], 7),
            (6.0, vec![3], 7)
        ]
    );
}

#[test]
fn a_switch_falls_through_breaks_and_defaults() {
    let c = compile(
        "#version 330 core
uniform int k;
out vec4 o;
void main() {
    int r = 0;
    switch (k) {
    case 1: r += 1;
    case 2: r += 10; break;
    case 3: r = 100; break;
    default: r = -1;
    }
    o = vec4(float(r));
}
",
        Stage::Fragment,
    );
    for (k, want) in [(1.0, 11.0), (2.0, 10.0), (3.0, 100.0), (7.0, -1.0)] {
        assert_eq!(
            color(&run(&c, &[("k", &[k])], &plain_quad()))[0],
            want,
            "k = {k}"
        );
    }
}

#[test]
fn user_functions_inout_parameters_and_struct_arrays() {
    let c = compile(
        "#version 330 core
struct Light { vec3 color; float power; };
out vec4 o;
void scale(inout vec3 c, float k) { c *= k; }
float total(Light ls[2]) { return ls[0].power + ls[1].power; }
void main() {
    Light ls[2];
    ls[0] = Light(vec3(1.0, 0.0, 0.0), 2.0);
    ls[1].color = vec3(0.0, 1.0, 0.0);
    ls[1].power = 3.0;
    vec3 c = ls[0].color + ls[1].color;
    scale(c, total(ls));
    o = vec4(c, 1.0);
}
",
        Stage::Fragment,
    );
    let r = run(&c, &[], &plain_quad());
    assert_eq!(color(&r), [5.0, 5.0, 0.0, 1.0]);
    let names: Vec<&str> = r.trace.entries.iter().map(|e| e.name.as_str()).collect();
    assert!(names.contains(&"ls[1].power"), "{names:?}");
    assert!(names.contains(&"ls[0]"), "{names:?}");
}

#[test]
fn smoothstep_pow_and_friends_at_their_edges() {
    let c = compile(
        "#version 330 core
uniform vec4 x;
out vec4 o;
void main() {
    o = vec4(smoothstep(0.0, 1.0, x.x), smoothstep(0.0, 1.0, x.y), pow(x.z, 10.0), inversesqrt(x.w));
}
",
        Stage::Fragment,
    );
    let r = run(&c, &[("x", &[0.25, -1.0, 2.0, 4.0])], &plain_quad());
    assert_eq!(color(&r), [0.15625, 0.0, 1024.0, 0.5]);
    let r = run(&c, &[("x", &[2.0, 0.5, 0.0, 0.0])], &plain_quad());
    assert_eq!(color(&r), [1.0, 0.5, 0.0, f32::INFINITY]);
    assert!(
        r.flags.iter().any(|f| f.what == FlagKind::Inf),
        "{:#?}",
        r.flags
    );

    // pow of a negative base: undefined in GLSL, NaN on GPUs (exp2(y log2 x)).
    let r = run(&c, &[("x", &[0.0, 0.0, -2.0, 1.0])], &plain_quad());
    assert!(color(&r)[2].is_nan());
    let undefined: Vec<_> = r
        .flags
        .iter()
        .filter(|f| f.what == FlagKind::Undefined)
        .collect();
    assert_eq!(undefined.len(), 1, "{:#?}", r.flags);
    assert_eq!(undefined[0].location.as_ref().map(|l| l.line), Some(5));
}

#[test]
fn clamp_mix_step_fract_mod_and_geometry() {
    let c = compile(
        "#version 330 core
uniform vec3 a;
out vec4 o;
void main() {
    vec3 n = normalize(a);
    vec3 r = reflect(vec3(1.0, -1.0, 0.0), vec3(0.0, 1.0, 0.0));
    float m = mod(-1.5, 1.0);
    o = vec4(clamp(a.x, 0.0, 1.0) + mix(2.0, 4.0, 0.25), n.y + r.y, m + fract(-0.25), step(0.5, a.z) + dot(cross(vec3(1, 0, 0), vec3(0, 1, 0)), vec3(0, 0, 1)));
}
",
        Stage::Fragment,
    );
    let r = run(&c, &[("a", &[3.0, 4.0, 0.0])], &plain_quad());
    assert_eq!(color(&r), [1.0 + 2.5, 0.8 + 1.0, 0.5 + 0.75, 0.0 + 1.0]);
}

#[test]
fn integers_wrap_and_divide_toward_zero() {
    let c = compile(
        "#version 330 core
uniform int one;
out vec4 o;
void main() {
    int big = 2147483647 + one;
    int q = (-7 * one) / 2;
    int rem = 7 % (3 * one);
    uint u = uint(one) - 2u;
    o = vec4(float(big == -2147483647 - 1), float(q), float(rem), float(u == 4294967295u));
}
",
        Stage::Fragment,
    );
    let r = run(&c, &[("one", &[1.0])], &plain_quad());
    assert_eq!(color(&r), [1.0, -3.0, 1.0, 1.0]);
    // Division by zero: undefined, and no GPU's answer can be predicted.
    let r = run(&c, &[("one", &[0.0])], &plain_quad());
    assert_eq!(r.not_modelled.len(), 1);
    assert_eq!(r.not_modelled[0].kind, StopKind::Undefined);
    assert_eq!(r.not_modelled[0].location.as_ref().map(|l| l.line), Some(7));
}

#[test]
fn matrices_multiply_invert_and_transpose() {
    let c = compile(
        "#version 330 core
uniform mat3 m;
out vec4 o;
void main() {
    mat3 i = inverse(m);
    vec3 v = (i * m) * vec3(1.0, 2.0, 3.0);
    vec3 w = vec3(1.0, 0.0, 0.0) * transpose(m);
    o = vec4(v.x + v.y + v.z, w.x + 10.0 * w.y, determinant(m), 1.0);
}
",
        Stage::Fragment,
    );
    // Column-major: columns (2,0,0), (1,1,0), (0,0,4).
    let r = run(
        &c,
        &[("m", &[2.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 4.0])],
        &plain_quad(),
    );
    let got = color(&r);
    assert!((got[0] - 6.0).abs() < 1e-6, "{got:?}");
    // e0 · mᵀ = (m e0)ᵀ: m's column 0, (2, 0, 0).
    assert_eq!(got[1], 2.0);
    assert_eq!(got[2], 8.0);
}

#[test]
fn a_sqrt_of_minus_one_behind_a_uniform_is_flagged_at_its_line() {
    let c = compile(
        "#version 330 core
uniform float u;
out vec4 o;
void main() {
    float a = u * 2.0;
    float b = sqrt(a);
    float c = b + 1.0;
    o = vec4(c);
}
",
        Stage::Fragment,
    );
    let r = run(&c, &[("u", &[-0.5])], &plain_quad());
    assert!(color(&r)[0].is_nan());
    let nans: Vec<_> = r.flags.iter().filter(|f| f.what == FlagKind::NaN).collect();
    assert_eq!(nans.len(), 1, "only where it arises: {:#?}", r.flags);
    let at = nans[0].location.as_ref().expect("a location");
    assert_eq!((at.file.as_path(), at.line), (Path::new("t.frag"), 6));
    // With a positive value: no flag.
    let r = run(&c, &[("u", &[2.0])], &plain_quad());
    assert_eq!(color(&r)[0], 3.0);
    assert!(r.flags.is_empty(), "{:#?}", r.flags);
}

#[test]
fn derivatives_of_a_varying_across_the_quad() {
    let c = compile(
        "#version 330 core
in float v;
in float w;
out vec4 o;
void main() {
    o = vec4(dFdx(v), dFdy(v), fwidth(v), dFdx(w));
}
",
        Stage::Fragment,
    );
    let quad = Quad::around(1, 1, |x, y| {
        let mut lane = FragmentLane::at(x, y);
        let (fx, fy) = (lane.frag_coord[0], lane.frag_coord[1]);
        lane.varyings = HashMap::from([
            ("v".to_string(), Value::from(3.0 * fx + 5.0 * fy)),
            ("w".to_string(), Value::from(fx * fy)),
        ]);
        lane
    });
    assert_eq!(quad.probed, 3);
    // Lanes: (0.5, 0.5), (1.5, 0.5), (0.5, 1.5), (1.5, 1.5); w = x·y.
    let coarse = run_with(&c, &[], Vec::new(), &quad, Derivatives::Coarse);
    assert_eq!(color(&coarse), [3.0, 5.0, 8.0, 0.75 - 0.25]);
    let fine = run_with(&c, &[], Vec::new(), &quad, Derivatives::Fine);
    assert_eq!(color(&fine), [3.0, 5.0, 8.0, 2.25 - 0.75]);
}

#[test]
fn a_derivative_in_non_uniform_control_flow_is_not_modelled() {
    let c = compile(
        "#version 330 core
in float v;
out vec4 o;
void main() {
    float d = 0.0;
    if (v > 1.0) {
        d = dFdx(v);
    }
    o = vec4(d);
}
",
        Stage::Fragment,
    );
    let quad = quad_with(|x, _| vec![("v", Value::from(x))]);
    let r = run(&c, &[], &quad);
    // The probed lane (x = 0.5) does not take the branch: fine.
    assert!(r.not_modelled.is_empty(), "{:#?}", r.not_modelled);
    let quad = Quad::around(1, 0, |x, y| {
        let mut lane = FragmentLane::at(x, y);
        lane.varyings = HashMap::from([("v".to_string(), Value::from(lane.frag_coord[0]))]);
        lane
    });
    let r = run(&c, &[], &quad);
    assert_eq!(r.not_modelled.len(), 1);
    assert_eq!(r.not_modelled[0].kind, StopKind::NotModelled);
    assert_eq!(r.not_modelled[0].location.as_ref().map(|l| l.line), Some(7));
}

fn level(width: u32, height: u32, texels: &[f32]) -> Level {
    Level {
        width,
        height,
        texels: texels.iter().map(|&r| [r, 0.0, 0.0, 1.0]).collect(),
    }
}

#[test]
fn a_texture_lookup_filters_linearly() {
    let c = compile(
        "#version 330 core
uniform sampler2D t;
uniform vec2 at;
out vec4 o;
void main() {
    o = texture(t, at);
}
",
        Stage::Fragment,
    );
    let sampler = SamplerState {
        wrap_s: Wrap::ClampToEdge,
        wrap_t: Wrap::ClampToEdge,
        mipmap: None,
        ..SamplerState::default()
    };
    let tex = || Texture::from_levels(vec![level(2, 2, &[0.0, 0.4, 0.8, 1.0])], sampler).unwrap();
    // u = 0.375·2 − 0.5 = 0.25, v = 0.625·2 − 0.5 = 0.75.
    let r = run_with(
        &c,
        &[("at", &[0.375, 0.625])],
        vec![("t", tex())],
        &plain_quad(),
        Derivatives::Coarse,
    );
    let want = 0.25 * 0.25 * 0.4 + 0.75 * 0.75 * 0.8 + 0.25 * 0.75 * 1.0;
    assert!(
        (color(&r)[0] - want).abs() < 1e-6,
        "{:?} vs {want}",
        color(&r)
    );
    // Outside, clamped to the edge: texel (1, 1).
    let r = run_with(
        &c,
        &[("at", &[3.0, 3.0])],
        vec![("t", tex())],
        &plain_quad(),
        Derivatives::Coarse,
    );
    assert_eq!(color(&r)[0], 1.0);
    // Repeat: s = 1.0 gives u = 1.5, halfway between texel 1 and texel 2,
    // which wraps to texel 0.
    let repeat = Texture::from_levels(
        vec![level(2, 1, &[0.0, 1.0])],
        SamplerState {
            mipmap: None,
            ..SamplerState::default()
        },
    )
    .unwrap();
    let r = run_with(
        &c,
        &[("at", &[1.0, 0.5])],
        vec![("t", repeat)],
        &plain_quad(),
        Derivatives::Coarse,
    );
    assert_eq!(color(&r)[0], 0.5);
}

#[test]
fn implicit_mip_selection_follows_the_quads_derivatives() {
    let c = compile(
        "#version 330 core
uniform sampler2D t;
in vec2 uv;
out vec4 o;
void main() {
    o = texture(t, uv) + vec4(0.0, textureLod(t, uv, 1.0).r, float(textureSize(t, 1).x), 0.0);
}
",
        Stage::Fragment,
    );
    let tex = Texture::from_levels(
        vec![
            level(4, 4, &[0.0; 16]),
            level(2, 2, &[1.0; 4]),
            level(1, 1, &[2.0]),
        ],
        SamplerState::default(),
    )
    .unwrap();
    // uv moves 0.375 per pixel: ρ = 0.375 · 4 = 1.5 texels, λ = log2(1.5),
    // between level 0 (0.0) and level 1 (1.0).
    let quad = quad_with(|x, y| vec![("uv", Value::floats(&[x * 0.375, y * 0.375]))]);
    let r = run_with(&c, &[], vec![("t", tex)], &quad, Derivatives::Coarse);
    let got = color(&r);
    assert!((got[0] - 1.5f32.log2()).abs() < 1e-6, "{got:?}");
    assert_eq!(got[1], 1.0);
    assert_eq!(got[2], 2.0);
}

#[test]
fn a_shadow_lookup_compares_and_filters() {
    let c = compile(
        "#version 330 core
uniform sampler2DShadow s;
uniform vec3 p;
out vec4 o;
void main() {
    o = vec4(texture(s, p));
}
",
        Stage::Fragment,
    );
    // Depths 0.2 on the left column, 0.8 on the right: a reference of 0.5
    // halfway between the columns is lit on the right only.
    let map = || Texture::depth(2, 2, &[0.2, 0.8, 0.2, 0.8], Compare::LessEqual).unwrap();
    let r = run_with(
        &c,
        &[("p", &[0.5, 0.5, 0.5])],
        vec![("s", map())],
        &plain_quad(),
        Derivatives::Coarse,
    );
    assert_eq!(color(&r)[0], 0.5);
    let r = run_with(
        &c,
        &[("p", &[0.75, 0.5, 0.5])],
        vec![("s", map())],
        &plain_quad(),
        Derivatives::Coarse,
    );
    assert_eq!(color(&r)[0], 1.0);
    let nearest = SamplerState {
        mag_filter: Filter::Nearest,
        min_filter: Filter::Nearest,
        ..map().sampler
    };
    let t = Texture {
        sampler: nearest,
        ..map()
    };
    let r = run_with(
        &c,
        &[("p", &[0.25, 0.5, 0.5])],
        vec![("s", t)],
        &plain_quad(),
        Derivatives::Coarse,
    );
    assert_eq!(color(&r)[0], 0.0);
}

#[test]
fn srgb_textures_are_decoded_before_filtering() {
    let t = Texture::from_rgba8(1, 1, &[188, 0, 255, 128], true, SamplerState::default()).unwrap();
    let texel = t.levels[0].texels[0];
    // 188/255 decodes to 0.5029 (the sRGB curve), alpha stays linear.
    assert!((texel[0] - 0.502_886).abs() < 1e-5, "{texel:?}");
    assert_eq!((texel[1], texel[2]), (0.0, 1.0));
    assert!((texel[3] - 128.0 / 255.0).abs() < 1e-7);
}

#[test]
fn discard_and_runaway_loops() {
    let c = compile(
        "#version 330 core
uniform float u;
out vec4 o;
void main() {
    if (u > 0.5) discard;
    float x = 0.0;
    while (x >= 0.0) { x += u; }
    o = vec4(x);
}
",
        Stage::Fragment,
    );
    let r = run(&c, &[("u", &[1.0])], &plain_quad());
    assert!(r.discarded && r.outputs.is_empty() && r.not_modelled.is_empty());
    let r = run(&c, &[("u", &[0.0])], &plain_quad());
    assert_eq!(r.not_modelled.len(), 1);
    assert_eq!(r.not_modelled[0].kind, StopKind::Limit);
    let r = run(&c, &[("u", &[-1.0])], &plain_quad());
    assert_eq!(color(&r)[0], -1.0);
}

#[test]
fn bool_and_matrix_uniforms_carried_as_private_globals() {
    let c = compile(
        "#version 330 core
uniform bool on;
uniform mat3x2 m;
uniform float w[3];
out vec4 o;
void main() {
    vec2 v = m * vec3(1.0, 1.0, 1.0);
    o = vec4(on ? v : vec2(-1.0), w[2], 1.0);
}
",
        Stage::Fragment,
    );
    let m = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
    let r = run(
        &c,
        &[("on", &[1.0]), ("m", &m), ("w", &[0.0, 0.0, 7.0])],
        &plain_quad(),
    );
    assert_eq!(color(&r), [9.0, 12.0, 7.0, 1.0]);
    let r = run(
        &c,
        &[("on", &[0.0]), ("m", &m), ("w", &[0.0, 0.0, 7.0])],
        &plain_quad(),
    );
    assert_eq!(color(&r), [-1.0, -1.0, 7.0, 1.0]);
}

#[test]
fn a_vertex_shader_runs_on_one_vertex() {
    let c = shipped("sky.vert");
    let u = Uniforms::new(&c.module, &c.renames);
    let positions: Vec<[f32; 4]> = (0..3)
        .map(|i| {
            let input = VertexInput {
                vertex_index: i,
                ..VertexInput::default()
            };
            let r = probe::run_vertex(&c.module, &c.info, "main", &input, &u, &Options::default())
                .unwrap();
            assert!(r.not_modelled.is_empty(), "{:#?}", r.not_modelled);
            r.position().unwrap()
        })
        .collect();
    assert_eq!(
        positions,
        vec![
            [-1.0, -1.0, 1.0, 1.0],
            [3.0, -1.0, 1.0, 1.0],
            [-1.0, 3.0, 1.0, 1.0]
        ]
    );
}

/// Plausible values for every uniform reflection lists: a unit-ish light,
/// an eye above, mid-range parameters, identity matrices, textures of
/// 4×4 texels with mipmaps, a shadow map half at depth 0.3.
fn plausible_uniforms<'m>(c: &'m Compiled) -> Uniforms<'m> {
    let (reflected, _) = reflect(&c.validation, &c.expanded);
    let mut u = Uniforms::new(&c.module, &c.renames);
    for r in reflected {
        let name = r.name.as_str();
        if u.is_texture(name) {
            let t = if u.is_depth_texture(name) {
                Texture::depth(4, 4, &[0.3; 16], Compare::LessEqual).unwrap()
            } else {
                let rgba: Vec<u8> = (0..64).map(|i| (i * 4) as u8).collect();
                Texture::from_rgba8(4, 4, &rgba, true, SamplerState::default())
                    .unwrap()
                    .with_box_mipmaps()
            };
            u.set_texture(name, t).unwrap_or_else(|e| panic!("{e}"));
            continue;
        }
        let count = u
            .component_count(name)
            .unwrap_or_else(|| panic!("no uniform {name}"));
        let values: Vec<f32> = match (name, count) {
            (_, 16) => vec![
                1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.,
            ],
            ("eyePos", 3) => vec![0.0, 2.0, 3.0],
            ("lightDir", 3) => vec![0.3, 1.0, 0.5],
            _ => (0..count).map(|i| 0.5 + 0.1 * i as f32).collect(),
        };
        u.set_f32s(name, &values)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    u
}

#[test]
fn every_shipped_shader_runs_without_anything_not_modelled() {
    for name in [
        "flat.frag",
        "blinn_phong.frag",
        "pbr.frag",
        "reflection.frag",
        "sky.frag",
        "shadow_depth.frag",
    ] {
        let c = shipped(name);
        let u = plausible_uniforms(&c);
        let entry = &c.module.entry_points[0].function;
        let quad = Quad::around(10, 11, |x, y| {
            let mut lane = FragmentLane::at(x, y);
            for a in &entry.arguments {
                let Some(arg) = a.name.clone() else { continue };
                let mut rest: &[f32] = &[
                    0.3 + 0.01 * x as f32,
                    0.8,
                    0.5 + 0.01 * y as f32,
                    0.9,
                    0.2,
                    0.1,
                    0.7,
                    0.4,
                    0.6,
                ];
                if let Some(v) = probe::from_f32s(&c.module, a.ty, &mut rest) {
                    lane.varyings.insert(arg, v);
                }
            }
            lane
        });
        let options = Options {
            spans: Some(&c.spans),
            ..Options::default()
        };
        let r = probe::run_fragment(&c.module, &c.info, "main", &quad, &u, &options).unwrap();
        assert!(r.not_modelled.is_empty(), "{name}: {:#?}", r.not_modelled);
        if name != "shadow_depth.frag" {
            let rgba = r.color(0).unwrap_or_else(|| panic!("{name}: no colour"));
            assert!(
                rgba.iter()
                    .all(|x| x.is_finite() && (0.0..=1.0).contains(x)),
                "{name}: {rgba:?}"
            );
            assert!(!r.trace.entries.is_empty(), "{name}: nothing traced");
            assert!(
                r.trace.entries.iter().all(|e| e.location.is_some()),
                "{name}: an entry without a line"
            );
        }
    }
    for name in ["common.vert", "shadow_depth.vert", "sky.vert"] {
        let c = shipped(name);
        let u = plausible_uniforms(&c);
        let entry = &c.module.entry_points[0].function;
        let mut input = VertexInput::default();
        for a in &entry.arguments {
            let Some(arg) = a.name.clone() else { continue };
            let mut rest: &[f32] = &[0.3, 0.8, 0.5, 1.0];
            if let Some(v) = probe::from_f32s(&c.module, a.ty, &mut rest) {
                input.attributes.insert(arg, v);
            }
        }
        let r =
            probe::run_vertex(&c.module, &c.info, "main", &input, &u, &Options::default()).unwrap();
        assert!(r.not_modelled.is_empty(), "{name}: {:#?}", r.not_modelled);
        let p = r
            .position()
            .unwrap_or_else(|| panic!("{name}: no gl_Position"));
        assert!(p.iter().all(|x| x.is_finite()), "{name}: {p:?}");
    }
}

#[test]
fn a_vertex_feeds_the_fragment_stage_by_name() {
    let vert = shipped("common.vert");
    let frag = shipped("flat.frag");
    let vu = plausible_uniforms(&vert);
    let mut input = VertexInput::default();
    input
        .attributes
        .insert("position".into(), Value::floats(&[0.0, 1.0, 0.0]));
    input
        .attributes
        .insert("normal".into(), Value::floats(&[0.0, 1.0, 0.0]));
    input
        .attributes
        .insert("tangent".into(), Value::floats(&[1.0, 0.0, 0.0]));
    input
        .attributes
        .insert("bitangent".into(), Value::floats(&[0.0, 0.0, -1.0]));
    input
        .attributes
        .insert("uv".into(), Value::floats(&[0.5, 0.5]));
    let v = probe::run_vertex(
        &vert.module,
        &vert.info,
        "main",
        &input,
        &vu,
        &Options::default(),
    )
    .unwrap();
    assert!(v.not_modelled.is_empty(), "{:#?}", v.not_modelled);
    let varyings = v.varyings();
    assert!(varyings.contains_key("_sl_TBN_c2"), "{:?}", varyings.keys());
    let quad = Quad::around(0, 0, |x, y| FragmentLane {
        varyings: varyings.clone(),
        ..FragmentLane::at(x, y)
    });
    let r = run(
        &frag,
        &[
            ("lightDir", &[0.0, 1.0, 0.0]),
            ("lightColor", &[1.0, 1.0, 1.0]),
            ("lightIntensity", &[1.0]),
            ("albedo", &[0.5, 0.5, 0.5]),
        ],
        &quad,
    );
    // n = (0, 1, 0) faces the light: colour = albedo, sRGB-encoded.
    let want = 1.055 * 0.5f32.powf(1.0 / 2.4) - 0.055;
    let got = color(&r);
    assert!((got[0] - want).abs() < 1e-5, "{got:?} vs {want}");
}

#[test]
fn struct_and_array_uniforms_are_set_by_their_gl_names() {
    let c = compile(
        "#version 330 core
struct Material { vec3 albedo; float gloss; };
uniform Material material;
uniform Material layers[2];
uniform vec4 tints[3];
in vec2 uv;
out vec4 o;
void main() {
    o = vec4(material.albedo * material.gloss + layers[1].albedo, tints[2].w + uv.x);
}
",
        Stage::Fragment,
    );
    let mut u = Uniforms::new(&c.module, &c.renames);
    let mut names: Vec<&str> = u.names().collect();
    names.sort();
    assert!(
        !names.contains(&"uv") && !names.contains(&"o"),
        "the stage's interface is no uniform: {names:?}"
    );
    for (name, v) in [
        ("material.albedo", &[1.0, 2.0, 3.0][..]),
        ("material.gloss", &[0.5]),
        ("layers[1].albedo", &[10.0, 20.0, 30.0]),
        ("tints[2]", &[0.0, 0.0, 0.0, 4.0]),
    ] {
        u.set_f32s(name, v)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    assert!(u.set_f32s("material.shine", &[1.0]).is_err());
    assert!(u.set_f32s("layers[2].albedo", &[1.0, 1.0, 1.0]).is_err());
    assert!(u.set_f32s("material.gloss", &[1.0, 1.0]).is_err());
    let quad = quad_with(|_, _| vec![("uv", Value::floats(&[0.25, 0.0]))]);
    let r =
        probe::run_fragment(&c.module, &c.info, "main", &quad, &u, &Options::default()).unwrap();
    assert_eq!(color(&r), [10.5, 21.0, 31.5, 4.25]);
}

#[test]
fn more_built_ins_with_exact_values() {
    let c = compile(
        // findMSB is GLSL 4.00's (or GL_ARB_gpu_shader5's).
        "#version 400 core
uniform float one;
out vec4 o;
void main() {
    vec3 r = refract(vec3(0.0, -1.0, 0.0), vec3(0.0, 1.0, 0.0), 0.5 * one);
    vec3 f = faceforward(vec3(0.0, 0.0, 1.0), vec3(0.0, 0.0, 1.0), vec3(0.0, 0.0, 1.0));
    int msb = findMSB(int(8.0 * one)) + findMSB(-1) * 10;
    float t = trunc(-2.5 * one) + round(2.5 * one) * 10.0 + sign(-3.0 * one) * 100.0;
    o = vec4(r.y + f.z, float(msb), t, floatBitsToUint(one) == 0x3f800000u ? 1.0 : 0.0);
}
",
        Stage::Fragment,
    );
    let r = run(&c, &[("one", &[1.0])], &plain_quad());
    // refract straight through: (0, −1, 0); faceforward flips: −1; findMSB(8) = 3, findMSB(−1) = −1;
    // trunc(−2.5) = −2, round(2.5) = 2 (to even), sign(−3) = −1.
    assert_eq!(color(&r), [-2.0, 3.0 - 10.0, -2.0 + 20.0 - 100.0, 1.0]);
}

#[test]
fn a_traced_value_keeps_its_expression_tree() {
    let c = shipped("flat.frag");
    let mut u = plausible_uniforms(&c);
    u.set_f32s("lightDir", &[0.0, 2.0, 0.0]).unwrap();
    let tbn = Value::matrix(&[&[1.0, 0.0, 0.0], &[0.0, 0.0, -1.0], &[0.0, 1.0, 0.0]]).unwrap();
    let quad = Quad::around(0, 0, |x, y| FragmentLane {
        varyings: HashMap::from([
            ("TBN".to_string(), tbn.clone()),
            ("worldPos".to_string(), Value::floats(&[0.0, 1.0, 0.0])),
            ("texCoord".to_string(), Value::floats(&[0.5, 0.5])),
        ]),
        ..FragmentLane::at(x, y)
    });
    let options = Options {
        spans: Some(&c.spans),
        ..Options::default()
    };
    let r = probe::run_fragment(&c.module, &c.info, "main", &quad, &u, &options).unwrap();
    assert!(r.not_modelled.is_empty(), "{:#?}", r.not_modelled);
    let e = r
        .trace
        .entries
        .iter()
        .find(|e| e.name == "nDotL")
        .expect("nDotL traced");
    assert_eq!(e.value, Value::from(1.0));
    assert_eq!(e.type_name.as_deref(), Some("float"));
    let at = e.location.as_ref().unwrap();
    assert_eq!(
        (at.file.file_name().unwrap().to_str(), at.line),
        (Some("flat.frag"), 26)
    );
    let f = probe::function_of(&c.module, r.entry_point, e.function).unwrap();
    assert_eq!(
        probe::expression_text(&c.module, f, e.expression),
        "max(dot(l, n), 0.0)"
    );
    let rows = r.trace.lines();
    let lines: Vec<u32> = rows
        .iter()
        .filter_map(|row| row.at.as_ref().map(|a| a.1))
        .collect();
    assert!(lines.windows(2).any(|w| w == [24, 25]), "{lines:?}");
    // A line of the include (`linearToSrgb`), inside the call.
    let inner = r
        .trace
        .entries
        .iter()
        .find(|e| e.call_depth == 2)
        .expect("the include's lines");
    assert!(
        inner
            .location
            .as_ref()
            .unwrap()
            .file
            .ends_with("include/color.glsl"),
        "{inner:#?}"
    );
}

#[test]
fn texel_fetch_offsets_gradients_bias_and_projection() {
    let c = compile(
        "#version 330 core
uniform sampler2D t;
out vec4 o;
void main() {
    float fetched = texelFetch(t, ivec2(2, 1), 0).r;
    float offset = textureOffset(t, vec2(0.125, 0.125), ivec2(1, 0)).r;
    float grad = textureGrad(t, vec2(0.5), vec2(0.5, 0.0), vec2(0.0, 0.0)).r;
    float proj = textureProj(t, vec3(0.25, 0.25, 2.0)).r;
    o = vec4(fetched, offset, grad, proj);
}
",
        Stage::Fragment,
    );
    // Level 0: 4×4, texel (x, y) = x + 4y; level 1 all 100; level 2 all 200.
    let level0: Vec<f32> = (0..16).map(|i| i as f32).collect();
    let t = Texture::from_levels(
        vec![
            level(4, 4, &level0),
            level(2, 2, &[100.0; 4]),
            level(1, 1, &[200.0]),
        ],
        SamplerState {
            mag_filter: Filter::Nearest,
            min_filter: Filter::Nearest,
            mipmap: Some(Filter::Nearest),
            ..SamplerState::default()
        },
    )
    .unwrap();
    let r = run_with(&c, &[], vec![("t", t)], &plain_quad(), Derivatives::Coarse);
    // texelFetch (2, 1) = 6; (0.125, 0.125) is texel (0, 0), offset to (1, 0) = 1;
    // a gradient of 0.5 is 2 texels: λ = 1, level 1; textureProj: (0.125, 0.125) → 0.
    assert_eq!(color(&r), [6.0, 1.0, 100.0, 0.0]);
}

#[test]
fn inputs_list_interpolation_qualifiers() {
    let c = compile(
        "#version 330 core
flat in int id;
noperspective in vec2 screen;
smooth in vec3 normal;
out vec4 o;
void main() {
    o = vec4(normal, float(id) + screen.x);
}
",
        Stage::Fragment,
    );
    let inputs = probe::inputs(&c.module, "main", naga::ShaderStage::Fragment).unwrap();
    let got: Vec<(&str, Option<naga::Interpolation>)> = inputs
        .iter()
        .map(|i| (i.name.as_str(), i.interpolation))
        .collect();
    use naga::Interpolation::*;
    assert_eq!(
        got,
        vec![
            ("id", Some(Flat)),
            ("screen", Some(Linear)),
            ("normal", Some(Perspective))
        ]
    );
    // A derivative-free shader can run on one fragment repeated.
    let lane = FragmentLane {
        varyings: HashMap::from([
            ("id".to_string(), Value::from(2)),
            ("screen".to_string(), Value::floats(&[0.5, 0.0])),
            ("normal".to_string(), Value::floats(&[0.0, 0.0, 1.0])),
        ]),
        ..FragmentLane::at(0, 0)
    };
    let r = run(&c, &[], &Quad::uniform(lane.clone()));
    assert_eq!(color(&r), [0.0, 0.0, 1.0, 2.5]);
    // A missing input is the caller's mistake, said before anything runs.
    let mut partial = lane;
    partial.varyings.remove("screen");
    let u = Uniforms::new(&c.module, &c.renames);
    let e = probe::run_fragment(
        &c.module,
        &c.info,
        "main",
        &Quad::uniform(partial),
        &u,
        &Options::default(),
    );
    assert!(
        matches!(&e, Err(probe::InputError::MissingInput(name, 0)) if name == "screen"),
        "{e:?}"
    );
}

#[test]
fn a_store_to_a_part_also_shows_the_whole_variable() {
    let c = compile(
        "#version 330 core
out vec4 o;
void main() {
    vec3 c = vec3(1.0, 2.0, 3.0);
    c.y = 5.0;
    o = vec4(c, 1.0);
}
",
        Stage::Fragment,
    );
    let r = run(&c, &[], &plain_quad());
    let e = r
        .trace
        .entries
        .iter()
        .find(|e| e.name == "c.y")
        .expect("c.y traced");
    assert_eq!(e.value, Value::from(5.0));
    assert_eq!(e.whole, Some(Value::floats(&[1.0, 5.0, 3.0])));
}

#[test]
fn deep_nesting_runs_on_a_test_threads_stack() {
    // 190 nested ifs (inside shadelab's limit of 200), on a test thread's
    // 2 MiB stack.
    let depth = 190;
    let mut body = String::from("float x = 0.0;\n");
    for _ in 0..depth {
        body.push_str("if (u > 0.0) {\n");
    }
    body.push_str("x = 1.0;\n");
    for _ in 0..depth {
        body.push_str("}\n");
    }
    let src = format!(
        "#version 330 core\nuniform float u;\nout vec4 o;\nvoid main() {{\n{body}o = vec4(x);\n}}\n"
    );
    // naga's validator (probe::analyse) needs a judge's stack at this depth.
    let c = std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(move || compile(&src, Stage::Fragment))
        .unwrap()
        .join()
        .unwrap();
    let r = run(&c, &[("u", &[1.0])], &plain_quad());
    assert_eq!(color(&r)[0], 1.0);
}

#[test]
fn integer_and_depth_textures_read_in_their_own_types() {
    let c = compile(
        "#version 330 core
uniform isampler2D ids;
uniform sampler2D depth;
out vec4 o;
void main() {
    ivec4 id = texelFetch(ids, ivec2(1, 0), 0);
    o = vec4(float(id.x * 2), float(id.w), texelFetch(depth, ivec2(0, 0), 0).r, 1.0);
}
",
        Stage::Fragment,
    );
    let ids = Texture::from_levels(
        vec![Level {
            width: 2,
            height: 1,
            texels: vec![[0.0, 0.0, 0.0, 0.0], [21.0, 0.0, 0.0, -3.0]],
        }],
        SamplerState::default(),
    )
    .unwrap();
    let depth = Texture::from_levels(vec![level(1, 1, &[0.25])], SamplerState::default()).unwrap();
    let r = run_with(
        &c,
        &[],
        vec![("ids", ids), ("depth", depth)],
        &plain_quad(),
        Derivatives::Coarse,
    );
    assert_eq!(color(&r), [42.0, -3.0, 0.25, 1.0]);
}

#[test]
fn cube_maps_pick_the_face_and_its_coordinates_as_gl_says() {
    let c = compile(
        "#version 330 core
uniform samplerCube sky;
uniform vec3 d;
in vec3 dir;
out vec4 o;
void main() {
    o = vec4(texture(sky, d).r, texture(sky, dir).g, 0.0, 1.0);
}
",
        Stage::Fragment,
    );
    // Face f, level 0 (2×2): red = 10·f + texel index; green 0. Level 1
    // (1×1): green 1. Nearest within a level, linear between levels.
    let faces: Vec<Vec<Level>> = (0..6)
        .map(|f| {
            let l0 = Level {
                width: 2,
                height: 2,
                texels: (0..4)
                    .map(|i| [(10 * f + i) as f32, 0.0, 0.0, 1.0])
                    .collect(),
            };
            let l1 = Level {
                width: 1,
                height: 1,
                texels: vec![[0.0, 1.0, 0.0, 1.0]],
            };
            vec![l0, l1]
        })
        .collect();
    let sampler = SamplerState {
        wrap_s: Wrap::ClampToEdge,
        wrap_t: Wrap::ClampToEdge,
        mag_filter: Filter::Nearest,
        min_filter: Filter::Nearest,
        mipmap: Some(Filter::Linear),
        ..SamplerState::default()
    };
    let sky = Texture::cube(faces, sampler).unwrap();
    // On the lanes, dir = (1.5 x, 1.5 y, 1) in pixel units: on +Z,
    // s = (1.5 x + 1) / 2, ds/dx = 0.75 of a face, ρ = 1.5 texels.
    let quad = quad_with(|x, y| {
        vec![(
            "dir",
            Value::floats(&[1.5 * (x - 0.5), 1.5 * (y - 0.5), 1.0]),
        )]
    });
    for (d, red) in [
        // +X: s = ½(−z/|x| + 1), t = ½(−y/|x| + 1): (1, −0.5, −0.5) → (0.75, 0.75), texel 3.
        ([1.0, -0.5, -0.5], 3.0),
        // −Y: s = ½(x + 1), t = ½(−z + 1): (−0.5, −1, −0.5) → (0.25, 0.75), texel 2.
        ([-0.5, -1.0, -0.5], 32.0),
        // −Z: s = ½(−x + 1), t = ½(−y + 1): (0.5, 0.5, −1) → (0.25, 0.25), texel 0.
        ([0.5, 0.5, -1.0], 50.0),
    ] {
        let r = run_with(
            &c,
            &[("d", &d)],
            vec![("sky", sky.clone())],
            &quad,
            Derivatives::Fine,
        );
        let got = color(&r);
        assert_eq!(got[0], red, "{d:?}");
        assert!((got[1] - 1.5f32.log2()).abs() < 1e-6, "{got:?}");
    }
    // A 2D texture on a cube sampler is the caller's mistake.
    let flat = Texture::from_levels(vec![level(1, 1, &[0.0])], SamplerState::default()).unwrap();
    let r = run_with(
        &c,
        &[("d", &[1.0, 0.0, 0.0])],
        vec![("sky", flat)],
        &quad,
        Derivatives::Fine,
    );
    assert_eq!(r.not_modelled[0].kind, StopKind::Input);
}

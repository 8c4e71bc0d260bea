//! One test per dialect-bridge rule: the rewrite keeps every line where it
//! was, and naga accepts the result. A few tests also pin the column map and
//! the mapping of bridged names back to the user's spelling.

use std::path::Path;

use shadelab::glsl::bridge;
use shadelab::glsl::source::{MemoryLoader, expand_text};
use shadelab::glsl::validate::{Verdict, validate};
use shadelab::stage::Stage;

/// Bridges and validates; asserts the line count is kept and naga says ok.
/// Returns the bridged text for rule-specific checks.
fn accepts(src: &str, stage: Stage) -> String {
    let expanded = expand_text(
        Path::new("t.glsl"),
        src.to_string(),
        &mut MemoryLoader::default(),
    )
    .expect("expands");
    let v = validate(&expanded, stage);
    assert_eq!(
        v.bridged.text.lines().count(),
        src.lines().count(),
        "the bridge moved lines:\n{}",
        v.bridged.text
    );
    assert_eq!(
        v.verdict,
        Verdict::Ok,
        "expected ok, got {:?}: {:#?}\n--- bridged ---\n{}",
        v.verdict,
        v.diagnostics,
        v.bridged.text
    );
    v.bridged.text
}

fn first_error(src: &str, stage: Stage) -> shadelab::diag::Diagnostic {
    let expanded = expand_text(
        Path::new("t.glsl"),
        src.to_string(),
        &mut MemoryLoader::default(),
    )
    .unwrap();
    let v = validate(&expanded, stage);
    v.diagnostics
        .into_iter()
        .find(|d| d.is_error())
        .unwrap_or_else(|| panic!("expected an error for:\n{src}"))
}

#[test]
fn version_line_and_version_macros() {
    let out = accepts(
        "#version 330 core\n\
         #if __VERSION__ != 330\n#error wrong version\n#endif\n\
         #ifndef GL_core_profile\n#error no core\n#endif\n\
         #ifndef GL_FRAGMENT_PRECISION_HIGH\n#error no highp\n#endif\n\
         out vec4 c;\nvoid main() { c = vec4(float(__VERSION__)); }\n",
        Stage::Fragment,
    );
    assert!(out.starts_with("#version 450 core\n"));
}

#[test]
fn loose_uniforms_become_blocks_in_place() {
    let out = accepts(
        "#version 330 core\nuniform vec3 tint;\nuniform float k = 0.5, j;\nuniform mat4 m[2];\nout vec4 c;\n\
         void main() { c = m[1] * vec4(tint * k * j, 1.0); }\n",
        Stage::Fragment,
    );
    let line2 = out.lines().nth(1).unwrap();
    assert!(
        line2.contains("uniform _sl_u_tint { vec3 tint; };"),
        "{line2}"
    );
    assert!(
        !out.lines().nth(2).unwrap().contains("0.5"),
        "initialiser kept in a block"
    );
}

#[test]
fn bool_and_matcx2_uniforms_become_private_globals() {
    let out = accepts(
        "#version 330 core\nuniform bool on;\nuniform bvec2 bits;\nuniform mat2 r;\nuniform mat3x2 q;\nout vec4 c;\n\
         void main() { c = on && bits.x ? vec4(r * q[0], 0.0, 1.0) : vec4(0.0); }\n",
        Stage::Fragment,
    );
    assert!(
        out.lines()
            .nth(1)
            .unwrap()
            .trim_start()
            .starts_with("bool on;")
    );
}

#[test]
fn combined_samplers_split_through_functions_and_calls() {
    let out = accepts(
        "#version 330 core\nuniform sampler2D albedoMap;\nuniform sampler2DShadow shadowMap;\nuniform samplerCube env;\n\
         in vec2 uv;\nout vec4 c;\n\
         vec4 fetch(sampler2D s, vec2 p) { return texture(s, p) + texelFetch(s, ivec2(0), 0); }\n\
         float lit(sampler2DShadow s, vec3 p) { return texture(s, p); }\n\
         void main() {\n  ivec2 size = textureSize(albedoMap, 0);\n\
           c = fetch(albedoMap, uv) * lit(shadowMap, vec3(uv, 0.5)) + texture(env, vec3(uv, 1.0)) + vec4(size, 0, 0);\n}\n",
        Stage::Fragment,
    );
    assert!(out.contains("texture2D albedoMap;"));
    assert!(out.contains("samplerShadow _sl_s_shadowMap;"));
    assert!(out.contains("fetch(albedoMap, _sl_s_albedoMap, uv)"));
    assert!(out.contains("texture(sampler2D(s, _sl_s_s), p)"));
}

#[test]
fn in_out_get_locations_counting_columns_and_elements() {
    let out = accepts(
        "#version 330 core\nin vec3 a;\nin mat3 m;\nin vec2 b[2];\nlayout(location = 6) in vec4 fixedSlot;\nin float e;\n\
         out vec3 o1;\nout vec2 o2;\n\
         void main() { o1 = m * a + fixedSlot.xyz; o2 = b[1] * e; gl_Position = vec4(a, 1.0); }\n",
        Stage::Vertex,
    );
    let lines: Vec<&str> = out.lines().collect();
    assert!(lines[1].contains("layout(location=0)"));
    assert!(lines[2].contains("layout(location=1)") && lines[2].contains("layout(location=3)"));
    assert!(lines[3].contains("layout(location=4)"));
    // 6 is taken explicitly; the next free one after 4,5 is 7.
    assert!(lines[5].contains("layout(location=7)"), "{}", lines[5]);
    assert!(lines[6].contains("layout(location=0)") && lines[7].contains("layout(location=1)"));
}

#[test]
fn integer_varyings_get_flat() {
    let out = accepts(
        "#version 330 core\nin vec4 p;\nout int id;\nout uvec2 bits;\nflat out ivec3 done;\n\
         void main() { id = 1; bits = uvec2(2u); done = ivec3(3); gl_Position = p; }\n",
        Stage::Vertex,
    );
    assert!(out.lines().nth(2).unwrap().contains("flat out int id"));
    assert!(!out.lines().nth(4).unwrap().contains("flat flat"));
}

#[test]
fn matrix_varyings_become_columns_stored_before_every_return() {
    let out = accepts(
        "#version 330 core\nin vec3 n;\nout mat3 TBN;\nuniform bool early;\n\
         void main() {\n  TBN = mat3(n, n, n);\n  gl_Position = vec4(n, 1.0);\n  if (early) return;\n  TBN[0] = vec3(0.0);\n}\n",
        Stage::Vertex,
    );
    assert!(out.contains("_sl_TBN_c0 = TBN[0];"));
    let ret_line = out.lines().nth(7).unwrap();
    assert!(ret_line.contains("{ _sl_TBN_c0 = TBN[0];"), "{ret_line}");
    // And the fragment side: built at the start of main.
    let frag = accepts(
        "#version 330 core\nin mat3 TBN;\nout vec4 c;\nvoid main() {\n  c = vec4(TBN * vec3(0, 0, 1), 1.0);\n}\n",
        Stage::Fragment,
    );
    assert!(frag.contains("TBN = mat3(_sl_TBN_c0, _sl_TBN_c1, _sl_TBN_c2);"));
}

#[test]
fn attribute_and_varying_become_in_and_out() {
    accepts(
        "#version 130\nattribute vec4 pos;\nvarying vec2 uv;\nvoid main() { uv = pos.xy; gl_Position = pos; }\n",
        Stage::Vertex,
    );
    let out = accepts(
        "#version 130\nvarying vec2 uv;\nvoid main() { gl_FragColor = vec4(uv, 0.0, 1.0); }\n",
        Stage::Fragment,
    );
    assert!(out.lines().nth(1).unwrap().contains("in vec2 uv"));
}

#[test]
fn vertex_and_instance_ids() {
    let out = accepts(
        "#version 330 core\nvoid main() { gl_Position = vec4(float(gl_VertexID), float(gl_InstanceID), 0.0, 1.0); }\n",
        Stage::Vertex,
    );
    assert!(out.contains("int(gl_VertexIndex)") && out.contains("int(gl_InstanceIndex)"));
}

#[test]
fn frag_color_and_frag_data_become_private_globals() {
    accepts(
        "#version 130\nuniform vec4 tint;\nvoid main() {\n  gl_FragColor = tint;\n}\n",
        Stage::Fragment,
    );
    accepts(
        "#version 130\nvoid main() {\n  gl_FragData[0] = vec4(1.0);\n  gl_FragData[1] = vec4(0.0);\n}\n",
        Stage::Fragment,
    );
}

#[test]
fn gl_max_constants() {
    let out = accepts(
        "#version 330 core\nout vec4 c;\nvoid main() { float a[gl_MaxDrawBuffers]; a[0] = float(gl_MaxTextureImageUnits); c = vec4(a[0]); }\n",
        Stage::Fragment,
    );
    assert!(out.contains("float a[8]"));
}

#[test]
fn unsized_array_constructors_get_sizes() {
    let out = accepts(
        "#version 330 core\nout vec4 c;\nconst float w[] = float[](0.25, 0.5, 0.25);\n\
         void main() { vec2 o[] = vec2[](vec2(1.0, 0.0), vec2(0.0, 1.0)); c = vec4(w[1] + o[1].y); }\n",
        Stage::Fragment,
    );
    assert!(out.contains("w[3] = float[3]("));
    assert!(out.contains("o[2] = vec2[2]("));
}

#[test]
fn unnamed_prototype_parameters_get_names() {
    accepts(
        "#version 330 core\nout vec4 c;\nfloat scale(float, int);\nvoid main() { c = vec4(scale(2.0, 3)); }\n\
         float scale(float x, int n) { return x * float(n); }\n",
        Stage::Fragment,
    );
}

#[test]
fn legacy_texture_functions() {
    let out = accepts(
        "#version 130\nuniform sampler2D t;\nuniform samplerCube e;\nuniform sampler2DShadow s;\nin vec2 uv;\n\
         void main() { gl_FragColor = texture2D(t, uv) + textureCube(e, vec3(uv, 1.0)) + shadow2D(s, vec3(uv, 0.5)).rrrr; }\n",
        Stage::Fragment,
    );
    assert!(
        out.contains("vec4(texture("),
        "shadow2D must keep its vec4 result"
    );
}

#[test]
fn names_reserved_in_450_are_renamed_and_mapped_back() {
    accepts(
        "#version 330 core\nout vec4 c;\nvoid main() { float sample = 0.5; float patch = 1.0; c = vec4(sample * patch); }\n",
        Stage::Fragment,
    );
    // An error about a renamed name speaks of the user's name.
    let d = first_error(
        "#version 330 core\nout vec4 c;\nvoid main() { vec2 sample = vec2(1.0);\n  c = sample.xyzw; }\n",
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(4));
    assert!(!d.message.contains("_sl_"), "{}", d.message);
}

#[test]
fn shader_without_main_and_vertex_without_position() {
    accepts(
        "#version 330 core\nfloat helper(float x) { return x * 2.0; }\n",
        Stage::Fragment,
    );
    accepts(
        "#version 330 core\nout float v;\nvoid main() { v = 1.0; }\n",
        Stage::Vertex,
    );
}

#[test]
fn precision_qualifiers_and_const_in_parameters() {
    accepts(
        "#version 130\nprecision highp float;\nprecision mediump sampler2D;\nuniform lowp vec4 tint;\n\
         float f(const in highp float x) { return x; }\nvoid main() { gl_FragColor = tint * f(1.0); }\n",
        Stage::Fragment,
    );
}

#[test]
fn extensions_and_uniform_block_layouts() {
    let out = accepts(
        "#version 140\n#extension GL_ARB_explicit_attrib_location : enable\n\
         layout(shared) uniform Light { vec4 color; vec3 dir; };\nuniform Extra { float e; } extra;\nout vec4 c;\n\
         void main() { c = color * dir.x * extra.e; }\n",
        Stage::Fragment,
    );
    assert!(out.contains("layout(binding=0, std140) uniform Light"));
}

#[test]
fn clip_distance_is_left_to_the_driver() {
    // naga's GLSL front end cannot size gl_ClipDistance: unchecked, never an error.
    let src =
        "#version 130\nin vec4 p;\nvoid main() { gl_Position = p; gl_ClipDistance[0] = p.x; }\n";
    let expanded = expand_text(
        Path::new("t.glsl"),
        src.to_string(),
        &mut MemoryLoader::default(),
    )
    .unwrap();
    let v = validate(&expanded, Stage::Vertex);
    assert_eq!(v.verdict, Verdict::Unchecked, "{:#?}", v.diagnostics);
    assert!(v.unchecked_reasons()[0].contains("gl_ClipDistance"));
    assert_eq!(v.bridged.text.lines().count(), src.lines().count());
}

#[test]
fn columns_map_back_through_a_rewritten_line() {
    // `tint` sits after text the bridge inserted on line 2; the error about
    // `undefinedThing` on the same line must keep the user's column.
    let src = "#version 330 core\nuniform vec3 tint; float bad = undefinedThing;\nout vec4 c;\nvoid main() { c = vec4(tint, bad); }\n";
    let d = first_error(src, Stage::Fragment);
    let loc = d.location.expect("located");
    assert_eq!(loc.line, 2);
    assert_eq!(
        loc.column,
        src.lines().nth(1).unwrap().find("undefinedThing").unwrap() as u32 + 1
    );
}

#[test]
fn bridge_alone_never_changes_the_line_count_of_the_corpus_of_tests_above() {
    // A mixed shader that triggers many rules on few lines.
    let src = "#version 130\nattribute mat4 m; uniform sampler2D t; uniform bool b; varying vec2 uv; out int id;\n\
               void main() { uv = texture2D(t, vec2(0.0)).xy; id = gl_VertexID; gl_Position = m[0]; }\n";
    let out = bridge::bridge(src, Stage::Vertex);
    assert_eq!(out.text.lines().count(), src.lines().count());
}

#[test]
fn valid_glsl_naga_cannot_type_is_unchecked_not_an_error() {
    for src in [
        "#version 330 core\nstruct L { vec3 c; float p; };\nuniform L a;\nuniform L b;\nout vec4 o;\nvoid main() { o = vec4(a == b ? 1.0 : 0.0); }\n",
        "#version 330 core\nout vec4 o;\nvoid main() { float x[2] = float[2](1.0, 2.0); float y[2] = x; o = vec4(x != y ? 1.0 : 0.0); }\n",
        "#version 330 core\nuniform mat3 a, b;\nout vec4 o;\nvoid main() { o = vec4(matrixCompMult(a, b)[0], 1.0); }\n",
    ] {
        let expanded = expand_text(
            Path::new("t.glsl"),
            src.to_string(),
            &mut MemoryLoader::default(),
        )
        .unwrap();
        let v = validate(&expanded, Stage::Fragment);
        assert_eq!(v.verdict, Verdict::Unchecked, "{src}\n{:#?}", v.diagnostics);
    }
}

#[test]
fn a_missing_semicolon_is_reported_on_its_own_line() {
    let d = first_error(
        "#version 330 core\nout vec4 c;\nvoid main() {\n    c = vec4(1.0)\n}\n",
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(4), "{d}");
    assert!(d.message.to_lowercase().contains("semicolon"));
}

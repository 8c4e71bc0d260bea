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

/// naga's path over `src` as a file of its own.
fn judged(src: &str, stage: Stage) -> shadelab::glsl::validate::Validation {
    let expanded = expand_text(
        Path::new("t.glsl"),
        src.to_string(),
        &mut MemoryLoader::default(),
    )
    .unwrap();
    validate(&expanded, stage)
}

/// The uniforms reflection finds in a fragment shader `src`.
fn reflected(src: &str) -> Vec<shadelab::glsl::reflect::ReflectedUniform> {
    let expanded = expand_text(
        Path::new("t.glsl"),
        src.to_string(),
        &mut MemoryLoader::default(),
    )
    .unwrap();
    let v = validate(&expanded, Stage::Fragment);
    shadelab::glsl::reflect::reflect(&v, &expanded).0
}

/// A valid shader broken at one use (`from` → `to`): the first error is on
/// the user's line `line`, in the user's names (no `_sl_` of the bridge's).
fn broken_use_is_reported_at(src: &str, from: &str, to: &str, stage: Stage, line: u32) {
    let d = first_error(&src.replace(from, to), stage);
    assert_eq!(d.line(), Some(line), "{d}");
    assert!(!d.message.contains("_sl_"), "{}", d.message);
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

/// A std140 block strides `float`, `int` and `vec2` array elements at 16
/// bytes, so in one `uniform float w[3]` would be another type than a local
/// `float[3]`: copied whole (to a local, or as an argument), naga would
/// reject valid GLSL. Such arrays are private globals, as bools are.
#[test]
fn uniform_arrays_of_scalars_and_vec2s_copy_whole_into_locals_and_arguments() {
    let out = accepts(
        "#version 330 core\nuniform float weights[3];\nuniform vec2[2] offsets;\nuniform int ids[2], count;\nuniform vec4 wide[2];\nout vec4 c;\n\
         float total(float w[3]) { return w[0] + w[1] + w[2]; }\n\
         void main() {\n    float local[3] = weights;\n    vec2 o[2] = offsets;\n    int i[2] = ids;\n    vec4 v[2] = wide;\n\
             c = vec4(total(weights) + local[1] + o[1].x + float(i[0] + count)) + v[1];\n}\n",
        Stage::Fragment,
    );
    let line = |n: usize| out.lines().nth(n).unwrap().trim_start().to_string();
    assert!(line(1).starts_with("float weights[3];"), "{}", line(1));
    assert!(!line(2).contains("uniform"), "{}", line(2));
    assert!(!line(3).contains("uniform"), "{}", line(3));
    // A vec4 array has the same stride anywhere: it stays in its block.
    assert!(line(4).contains("uniform _sl_u_wide"), "{}", line(4));
}

/// A local of an array type written before the name (`vec4[2] tex`) hides
/// the sampler of its name: the tree says it is a declaration.
#[test]
fn a_local_of_an_array_type_hides_a_sampler_of_its_name() {
    accepts(
        "#version 330 core\nuniform sampler2D tex;\nin vec2 uv;\nout vec4 c;\n\
         void main() {\n    c = texture(tex, uv);\n    { vec4[2] tex = vec4[2](vec4(1.0), vec4(2.0)); c += tex[0] + tex[1]; }\n}\n",
        Stage::Fragment,
    );
}

/// `void main() { … };` has a `;` alone at global scope: GLSL 4.60 allows
/// it and Mesa accepts it at any version; naga's parser stops at it. The
/// bridge blanks it; the lint warns (glslang rejects it before 4.60).
#[test]
fn a_semicolon_alone_at_global_scope_is_left_out() {
    let src = "#version 330 core\nout vec4 c;\nfloat f(float x) { return x; };\nvoid main()\n{\n    c = vec4(f(1.0));\n};\n";
    accepts(src, Stage::Fragment);
    let v = judged(src, Stage::Fragment);
    let warning = v
        .diagnostics
        .iter()
        .find(|d| d.message.contains("a `;` with no declaration"))
        .unwrap_or_else(|| panic!("{:#?}", v.diagnostics));
    assert_eq!(warning.line(), Some(3), "{warning}");
}

/// naga cannot write through a swizzle of a matrix column (`m[3].xyz = p;`,
/// "Can't lookup field"), which GLSL allows and engines use to place a
/// transform. The checker, which knows `m[3]` is a column, writes it for
/// naga: one component as an index, components in order as the column.
#[test]
fn writes_through_a_swizzle_of_a_matrix_column_are_said_for_naga() {
    let out = accepts(
        "#version 330 core\nuniform vec3 offset;\nuniform int k;\nout vec4 c;\nvoid main() {\n    mat4 m = mat4(1.0);\n    m[3].xyz += offset * 2.0;\n    m[k].w = 0.5;\n    m[1].yz = offset.xy;\n    c = m[3] + m[1];\n}\n",
        Stage::Fragment,
    );
    // Compared without spaces: the user's spacing stays around the value.
    let line = |n: usize| out.lines().nth(n).unwrap().replace(' ', "");
    assert_eq!(line(6), "m[3]=vec4(m[3].xyz+(offset*2.0),m[3].w);");
    assert_eq!(line(7), "m[k][3]=0.5;");
    assert_eq!(line(8), "m[1]=vec4(m[1].x,(offset.xy),m[1].w);");
    // Out of order, the column cannot be written once: the driver decides.
    let v = judged(
        "#version 330 core\nout vec4 c;\nvoid main() {\n    mat4 m = mat4(1.0);\n    m[3].zx = vec2(1.0);\n    c = m[3];\n}\n",
        Stage::Fragment,
    );
    assert_eq!(v.verdict, Verdict::Unchecked, "{:#?}", v.diagnostics);
}

/// naga has no `gl_DepthRange`: a private struct of GL's type stands in,
/// so that its fields read and type as GL's, and messages say its name.
#[test]
fn gl_depth_range_is_a_struct_of_its_fields() {
    accepts(
        "#version 330 core\nout vec4 c;\nvoid main() {\n    float d = (gl_FragCoord.z - gl_DepthRange.near) / gl_DepthRange.diff;\n    c = vec4(d, gl_DepthRange.far, 0.0, 1.0);\n}\n",
        Stage::Fragment,
    );
    let d = first_error(
        "#version 330 core\nout vec4 c;\nvoid main() {\n    c = vec4(gl_DepthRange.nearr);\n}\n",
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(4), "{d}");
    assert!(!d.message.contains("_sl_"), "{}", d.message);
}

/// naga's std140 rules cannot lay out every block GL can (here an array of
/// a struct whose members naga aligns otherwise). The rest of the shader is
/// still checked, with the block as plain variables: a valid one is `ok`
/// with a note at the block, a mistake elsewhere is an error at its line,
/// and export refuses it (it would read other bytes).
#[test]
fn a_block_naga_cannot_lay_out_leaves_the_rest_of_the_shader_checked() {
    let src = "#version 330 core\nstruct Light { bool on; float cutOff; vec3 pos; vec3 color; };\nlayout(std140) uniform Lights {\n    Light light[3];\n};\nout vec4 c;\nvoid main() {\n    vec3 sum = vec3(0.0);\n    for (int i = 0; i < 3; i++)\n        if (light[i].on) sum += light[i].color * light[i].cutOff;\n    c = vec4(sum, 1.0);\n}\n";
    let v = judged(src, Stage::Fragment);
    assert_eq!(v.verdict, Verdict::Ok, "{:#?}", v.diagnostics);
    let note = &v.layouts_left_to_driver;
    assert_eq!(note.len(), 1, "{:#?}", v.diagnostics);
    assert_eq!(note[0].location.as_ref().map(|l| l.line), Some(3));
    let broken = src.replace(
        "light[i].color * light[i].cutOff",
        "light[i].color * light[i].pos.xy",
    );
    let d = first_error(&broken, Stage::Fragment);
    assert_eq!(d.line(), Some(10), "{d}");
    #[cfg(feature = "workbench")]
    {
        let refused = shadelab::export::exportable(&v, Stage::Fragment, Path::new("t.frag"));
        assert!(
            matches!(refused, Err(shadelab::export::ExportError::BlockLayout(_))),
            "{:?}",
            refused.err()
        );
    }
}

/// naga lays out every struct by std140, so a `float[2]` member strides 16
/// bytes and a `float[2](…)` does not: moving such an array whole into or
/// out of a member is valid GLSL that naga refuses. The checker knows the
/// types and leaves those shaders to the driver (`unchecked`, never
/// `error`); indexing the member element by element is checked as usual.
#[test]
fn whole_scalar_arrays_moved_into_struct_members_are_left_to_the_driver() {
    let head = "#version 330 core\nstruct Light { vec3 color; float k[2]; };\nfloat sum(float a[2]) { return a[0] + a[1]; }\nout vec4 c;\nvoid main() {\n";
    for body in [
        "    Light l = Light(vec3(1.0), float[2](0.5, 1.0));\n    c = vec4(l.color, l.k[1]);\n",
        "    Light l; l.k = float[2](0.5, 1.0);\n    c = vec4(l.k[0]);\n",
        "    Light l; l.k[0] = 1.0; float x[2] = l.k;\n    c = vec4(x[0]);\n",
        "    Light l; l.k[0] = 1.0; l.k[1] = 2.0;\n    c = vec4(sum(l.k));\n",
    ] {
        let v = judged(&format!("{head}{body}}}\n"), Stage::Fragment);
        assert_eq!(
            v.verdict,
            Verdict::Unchecked,
            "{body}: {:#?}",
            v.diagnostics
        );
    }
    accepts(
        &format!("{head}    Light l; l.k[0] = 1.0; l.k[1] = l.k[0];\n    c = vec4(l.k[1]);\n}}\n"),
        Stage::Fragment,
    );
}

/// `mat2(v)` of a `vec4` is valid GLSL that naga's front end refuses (no
/// single vector for a matrix): the checker says it as the two columns.
#[test]
fn a_mat2_from_one_vec4_is_said_as_its_columns() {
    let out = accepts(
        "#version 330 core\nuniform vec4 packed;\nout vec4 c;\nvoid main() {\n    mat2 r = mat2(packed);\n    c = vec4(r * vec2(1.0), 0.0, 1.0);\n}\n",
        Stage::Fragment,
    );
    assert!(
        out.lines()
            .nth(4)
            .unwrap()
            .contains("mat2(packed.xy, packed.zw)"),
        "{out}"
    );
}

/// naga's front end finds no local `const` in an array size (`float w[N];`
/// beside `const int N = 3;` in a function: "unknown identifier"). Every
/// size that is not a literal is written as the value the tree folds.
#[test]
fn array_sizes_from_local_constants_are_written_as_their_values() {
    let out = accepts(
        "#version 330 core\nout vec4 c;\nvoid main() {\n    const int N = 3;\n    float w[N] = float[N](1.0, 2.0, 3.0);\n    vec2 p[N - 1];\n    p[1] = vec2(w[2]);\n    c = vec4(p[1], w[0], 1.0);\n}\n",
        Stage::Fragment,
    );
    assert!(
        out.lines()
            .nth(4)
            .unwrap()
            .contains("float w[3] = float[3]("),
        "{out}"
    );
    assert!(out.lines().nth(5).unwrap().contains("vec2 p[2];"), "{out}");
}

/// `__LINE__` and `__FILE__` are macros of every GLSL version that no
/// `#define` makes: our preprocessor gives the line of their use and
/// source string 0, so the checker types them as `int`s.
#[test]
fn line_and_file_macros_are_integers() {
    accepts(
        "#version 330 core\nout vec4 c;\nvoid main() {\n    int line = __LINE__ + __FILE__;\n    c = vec4(float(line));\n}\n",
        Stage::Fragment,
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
fn clip_distance_is_sized_by_its_redeclaration_or_its_constant_indices() {
    // Sized by the largest constant index (GLSL's implicit size), or redeclared.
    let out = accepts(
        "#version 130\nin vec4 p;\nvoid main() { gl_Position = p; gl_ClipDistance[0] = p.x; gl_ClipDistance[2] = p.y; }\n",
        Stage::Vertex,
    );
    assert!(out.contains("float _sl_ClipDistance[3];"), "{out}");
    accepts(
        "#version 130\nout float gl_ClipDistance[4];\nin vec4 p;\nuniform int n;\n\
         void main() { gl_Position = p; for (int i = 0; i < gl_ClipDistance.length(); i++) gl_ClipDistance[i] = p.x; }\n",
        Stage::Vertex,
    );
    // A broken use is still reported, at its line and with the user's name.
    let d = first_error(
        "#version 130\nin vec4 p;\nvoid main() { gl_Position = p;\n  gl_ClipDistance[1] = p.xy; }\n",
        Stage::Vertex,
    );
    assert_eq!(d.line(), Some(4), "{d}");
    assert!(!d.message.contains("_sl_"), "{}", d.message);
    // A non-constant index without a redeclaration leaves it without a
    // size, which GLSL 1.30–3.30 forbids (Mesa too: tests/broken_shaders.rs).
    let src = "#version 130\nin vec4 p;\nuniform int n;\nvoid main() { gl_Position = p;\n  gl_ClipDistance[n] = p.x; }\n";
    let d = first_error(src, Stage::Vertex);
    assert_eq!(d.line(), Some(5), "{d}");
    assert!(d.message.contains("no size"), "{d}");
    // Sized by a redeclaration, the same index is fine.
    let sized = src.replace(
        "uniform int n;",
        "uniform int n; out float gl_ClipDistance[2];",
    );
    assert_ne!(judged(&sized, Stage::Vertex).verdict, Verdict::Error);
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

/// The `layout(location=N)` of the declaration of `name` in bridged text.
fn location_of(bridged: &str, name: &str) -> u32 {
    let at = bridged
        .find(&format!(" {name};"))
        .or_else(|| bridged.find(&format!(" {name}[")))
        .unwrap_or_else(|| panic!("{name} not declared:\n{bridged}"));
    let head = &bridged[..at];
    let l = head.rfind("layout(location=").expect("located") + "layout(location=".len();
    head[l..].split(')').next().unwrap().parse().unwrap()
}

const VS_BLOCK: &str = "#version 330 core
layout (location = 0) in vec3 aPos;
layout (location = 1) in vec3 aNormal;
in vec2 aTexCoords;
out vec3 loose;
out VS_OUT {
    vec3 FragPos;
    smooth vec3 Normal;
    vec2 TexCoords;
    int id;
    mat3 TBN;
} vs_out;
out Extra { vec4 tint; };
out Arr { vec2 uv; } arr[2];
uniform mat4 model;
void main() {
    vs_out.FragPos = vec3(model * vec4(aPos, 1.0));
    vs_out.Normal = aNormal;
    vs_out.TexCoords = aTexCoords;
    vs_out.id = 3;
    vs_out.TBN = mat3(1.0);
    tint = vec4(1.0);
    arr[0].uv = aTexCoords; arr[1].uv = vec2(0.0);
    loose = aPos;
    gl_Position = vec4(aPos, 1.0);
}
";

const FS_BLOCK: &str = "#version 330 core
in VS_OUT {
    vec3 FragPos;
    smooth vec3 Normal;
    vec2 TexCoords;
    flat int id;
    mat3 TBN;
} fs_in;
in Arr { vec2 uv; } arr[2];
out vec4 FragColor;
void main() {
    vec3 n = fs_in.TBN * normalize(fs_in.Normal);
    FragColor = vec4(fs_in.FragPos + n, float(fs_in.id)) + vec4(fs_in.TexCoords, arr[1].uv);
}
";

#[test]
fn stage_interface_blocks_become_located_globals_matching_across_stages() {
    let vs = accepts(VS_BLOCK, Stage::Vertex);
    let fs = accepts(FS_BLOCK, Stage::Fragment);
    // Declared on the members' own lines; integers get `flat`.
    assert!(
        vs.lines()
            .nth(6)
            .unwrap()
            .contains("out vec3 _sl_VS_OUT_FragPos;"),
        "{vs}"
    );
    assert!(
        vs.lines()
            .nth(9)
            .unwrap()
            .contains("flat out int _sl_VS_OUT_id;")
    );
    assert!(
        vs.lines()
            .nth(16)
            .unwrap()
            .contains("_sl_VS_OUT_FragPos = vec3(")
    );
    // The same locations in both stages, from the block's name.
    for name in [
        "_sl_VS_OUT_FragPos",
        "_sl_VS_OUT_Normal",
        "_sl_VS_OUT_TexCoords",
        "_sl_VS_OUT_id",
        "_sl_VS_OUT_TBN_c0",
        "_sl_VS_OUT_TBN_c2",
        "_sl_Arr_uv",
    ] {
        assert_eq!(location_of(&vs, name), location_of(&fs, name), "{name}");
    }
    // A matrix member takes three locations; loose outputs keep theirs.
    assert_eq!(
        location_of(&vs, "_sl_VS_OUT_TBN_c2"),
        location_of(&vs, "_sl_VS_OUT_TBN_c0") + 2
    );
    assert_eq!(location_of(&vs, "loose"), 0);
    assert!(fs.contains("_sl_Arr_uv[1]"));

    // A broken use is reported at the user's line, in the user's names.
    let broken = FS_BLOCK.replace("fs_in.FragPos + n", "fs_in.TexCoords.xyz + n");
    let d = first_error(&broken, Stage::Fragment);
    assert_eq!(d.line(), Some(13), "{d}");
    assert!(!d.message.contains("_sl_"), "{}", d.message);
    let d = first_error(
        &VS_BLOCK.replace("vs_out.Normal = aNormal;", "vs_out.Normal.w = 1.0;"),
        Stage::Vertex,
    );
    assert_eq!(d.line(), Some(18), "{d}");
}

#[test]
fn struct_uniforms_are_private_globals_that_no_layout_can_reject() {
    let src = "#version 330 core
struct PointLight {
    vec3 position;
    float constant;
    float linear;
    float quadratic;
    vec3 ambient;
    vec3 diffuse;
};
#define NR_POINT_LIGHTS 4
uniform PointLight pointLights[NR_POINT_LIGHTS];
uniform PointLight sun;
out vec4 FragColor;
void main() {
    vec3 sum = sun.ambient;
    for (int i = 0; i < NR_POINT_LIGHTS; i++)
        sum += pointLights[i].diffuse * pointLights[i].constant;
    FragColor = vec4(sum, 1.0);
}
";
    let out = accepts(src, Stage::Fragment);
    assert!(
        out.lines()
            .nth(10)
            .unwrap()
            .trim_start()
            .starts_with("PointLight pointLights[")
    );
    let d = first_error(
        &src.replace(
            "sum += pointLights[i].diffuse",
            "sum += pointLights[i].position.w",
        ),
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(17), "{d}");
    // Writing to one is still an error (the lint knows it is a uniform).
    let d = first_error(
        &src.replace(
            "vec3 sum = sun.ambient;",
            "sun.ambient = vec3(0.0); vec3 sum = sun.ambient;",
        ),
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(15), "{d}");
}

#[test]
fn samplers_in_structs_are_split_out_and_uses_rewritten_in_place() {
    let src = "#version 330 core
struct Material {
    sampler2D diffuse;
    sampler2D specular;
    float shininess;
};
struct Light { vec3 color; sampler2DShadow shadowMap; };
struct Maps { sampler2D a; };
uniform Material material;
uniform Light lights[2];
uniform Maps maps;
in vec2 uv;
out vec4 FragColor;
vec4 sample2(sampler2D s, vec2 p) { return texture(s, p); }
void main() {
    vec4 d = texture(material.diffuse, uv) * material.shininess;
    float lit = texture(lights[1].shadowMap, vec3(uv, 0.5)) + texture(lights[0].shadowMap, vec3(uv, 0.5));
    FragColor = d + sample2(material.specular, uv) * lit * vec4(lights[0].color, 1.0) + texture(maps.a, uv);
}
";
    let out = accepts(src, Stage::Fragment);
    assert!(out.contains("texture(sampler2D(_sl_material_diffuse, _sl_s_material_diffuse), uv)"));
    assert!(out.contains("sample2(_sl_material_specular, _sl_s_material_specular, uv)"));
    assert!(out.contains("_sl_lights_1_shadowMap"));
    assert!(!out.lines().nth(2).unwrap().contains("sampler2D"));

    // Reflection names them as the driver does.
    let uniforms = reflected(src);
    let names: Vec<(&str, &str)> = uniforms
        .iter()
        .map(|u| (u.name.as_str(), u.glsl_type.as_str()))
        .collect();
    for want in [
        ("material", "Material"),
        ("material.diffuse", "sampler2D"),
        ("material.specular", "sampler2D"),
        ("lights[0].shadowMap", "sampler2DShadow"),
        ("lights[1].shadowMap", "sampler2DShadow"),
        ("maps.a", "sampler2D"),
    ] {
        assert!(names.contains(&want), "{want:?} not in {names:?}");
    }

    // A broken use: a 2D sampler looked up with a vec3, at the user's line and name.
    broken_use_is_reported_at(
        src,
        "texture(material.diffuse, uv)",
        "texture(material.diffuse, 1)",
        Stage::Fragment,
        16,
    );
}

#[test]
fn locals_and_parameters_may_shadow_a_struct_name() {
    let src = "#version 330 core
struct Attenuation { float k; };
uniform Attenuation att;
out vec4 c;
float f(float Attenuation) { return Attenuation * 2.0; }
void main() {
    float Attenuation = att.k;
    Attenuation += f(Attenuation);
    c = vec4(Attenuation);
}
";
    let out = accepts(src, Stage::Fragment);
    assert!(out.contains("float _sl_v_Attenuation = att.k;"), "{out}");
    broken_use_is_reported_at(
        src,
        "c = vec4(Attenuation);",
        "c = Attenuation.xyzw;",
        Stage::Fragment,
        9,
    );
}

#[test]
fn explicit_locations_are_kept_and_never_reused() {
    let out = accepts(
        "#version 330 core
in vec3 aPos;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in mat4 instance;
in vec2 uv;
out vec3 n;
out vec2 t;
void main() { n = aNormal + aPos; t = uv; gl_Position = instance * vec4(aPos, 1.0); }
",
        Stage::Vertex,
    );
    assert_eq!(location_of(&out, "aPos"), 0);
    assert_eq!(location_of(&out, "_sl_instance_c3"), 5);
    assert_eq!(location_of(&out, "uv"), 6);
    assert_eq!(location_of(&out, "t"), 1);
}

#[test]
fn declarator_lists_give_each_name_its_own_array_size() {
    accepts(
        "#version 330 core
struct s1 { float x; };
uniform vec2 c, d[2];
out vec4 o;
void main() {
    s1 a[3], b[3];
    a[2].x = d[1].x; b[2] = a[2];
    o = vec4(c, d[1].y, b[2].x);
}
",
        Stage::Fragment,
    );
    let d = first_error(
        "#version 330 core\nuniform vec2 c, d[2];\nout vec4 o;\nvoid main() { o = vec4(c, d[2]); }\n",
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(4), "{d}");
}

#[test]
fn sampler_arrays_indexed_by_constants_split_per_element() {
    let src = "#version 330 core
const int LAYERS = 3;
uniform sampler2D textures[LAYERS];
in vec2 uv;
out vec4 c;
vec4 get(sampler2D s) { return texture(s, uv); }
void main() {
    c = texture(textures[0], uv) + get(textures[2]) + texture(textures[1], uv * 2.0);
}
";
    let out = accepts(src, Stage::Fragment);
    assert!(out.contains("texture(sampler2D(_sl_textures_0, _sl_s_textures_0), uv)"));
    assert!(out.contains("get(_sl_textures_2, _sl_s_textures_2)"));
    let expanded = expand_text(
        Path::new("t.glsl"),
        src.to_string(),
        &mut MemoryLoader::default(),
    )
    .unwrap();
    let v = validate(&expanded, Stage::Fragment);
    let (uniforms, _) = shadelab::glsl::reflect::reflect(&v, &expanded);
    assert_eq!(uniforms.len(), 1, "{uniforms:?}");
    assert_eq!(
        (
            uniforms[0].name.as_str(),
            uniforms[0].glsl_type.as_str(),
            uniforms[0].array_len
        ),
        ("textures", "sampler2D", Some(3))
    );
    // A broken use keeps the user's line and names.
    broken_use_is_reported_at(
        src,
        "texture(textures[1], uv * 2.0)",
        "texture(textures[1], 2.0)",
        Stage::Fragment,
        8,
    );
}

#[test]
fn primitive_id_in_a_fragment_shader() {
    accepts(
        "#version 150\nout vec4 c;\nvoid main() { c = vec4(float(gl_PrimitiveID % 3)); }\n",
        Stage::Fragment,
    );
}

#[test]
fn samplers_named_in_macro_bodies_are_split_too() {
    let out = accepts(
        "#version 330 core
struct L { vec3 c; sampler2D map; };
uniform L lights[2];
uniform sampler2D tex;
uniform sampler2D layers[2];
in vec2 uv;
out vec4 c;
float f(sampler2D s) { return texture(s, uv).r; }
#define TEX(p) texture(tex, p)
#define LIGHT(i) (f(lights[i].map) * lights[i].c + texture(layers[i], uv).rgb)
void main() { c = TEX(uv) + vec4(LIGHT(0) + LIGHT(1), 1.0); }
",
        Stage::Fragment,
    );
    assert!(
        out.contains("texture(sampler2D(tex, _sl_s_tex), p)"),
        "{out}"
    );
    assert!(
        out.contains("f(_sl_lights_0_map, _sl_s_lights_0_map)"),
        "{out}"
    );
    let d = first_error(
        "#version 330 core\nuniform sampler2D tex;\nout vec4 c;\n#define TEX(p) texture(tex, p)\nvoid main() {\n  c = TEX(1.0); }\n",
        Stage::Fragment,
    );
    assert!(!d.message.contains("_sl_"), "{}", d.message);
}

#[test]
fn default_block_layouts_and_matrix_order_are_left_to_the_driver() {
    let src = "#version 330 core
layout(std140) uniform;
layout(std140, column_major) uniform;
layout(row_major) uniform;
layout(std140, row_major) uniform Light { mat4 view; vec4 tint; };
layout(column_major) uniform Extra { layout(row_major) mat3 turn; layout(column_major) mat2x3 q; };
out vec4 c;
void main() {
    c = view * tint + vec4(turn * q * vec2(1.0), 0.0);
}
";
    let out = accepts(src, Stage::Fragment);
    for line in out.lines().skip(1).take(3) {
        assert!(line.trim().is_empty(), "{out}");
    }
    assert!(!out.contains("_major"), "{out}");
    broken_use_is_reported_at(
        src,
        "c = view * tint +",
        "c = view * tint.xyz +",
        Stage::Fragment,
        9,
    );
}

#[test]
fn blend_index_zero_alone_is_a_plain_output() {
    let src = "#version 330 core
layout(location = 0, index = 0) out vec4 color;
layout(index = 0, location = 1) out vec4 glow;
void main() {
    color = vec4(1.0);
    glow = vec4(0.5);
}
";
    let out = accepts(src, Stage::Fragment);
    assert!(!out.contains("index"), "{out}");
    let d = first_error(
        &src.replace("glow = vec4(0.5);", "glow = vec3(0.5);"),
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(6), "{d}");
    assert!(d.message.contains("glow"), "{}", d.message);
    // A real dual-source pair keeps its indices.
    let pair = bridge::bridge(
        "#version 330 core\nlayout(location = 0, index = 0) out vec4 a;\n\
         layout(location = 0, index = 1) out vec4 b;\nvoid main() { a = vec4(1.0); b = a; }\n",
        Stage::Fragment,
    );
    assert!(pair.text.contains("index = 0") && pair.text.contains("index = 1"));
}

#[test]
fn implicit_lod_lookups_in_vertex_shaders_sample_level_zero() {
    let src = "#version 330 core
uniform sampler2D height;
uniform sampler2DShadow depth;
uniform samplerCube sky;
struct M { sampler3D volume; float k; };
uniform M m;
in vec2 uv;
void main() {
    float h = texture(height, uv).r + texture2D(height, uv).g + textureProj(height, vec3(uv, 1.0)).b;
    h += textureOffset(height, uv, ivec2(1, 0)).a + shadow2D(depth, vec3(uv, 0.5)).r;
    h += textureCube(sky, vec3(uv, 1.0)).r + texture(m.volume, vec3(uv, m.k)).r;
    gl_Position = vec4(uv, h, 1.0);
}
";
    let out = accepts(src, Stage::Vertex);
    assert!(
        out.contains("textureLod(sampler2D(height, _sl_s_height), uv, 0.0).r"),
        "{out}"
    );
    assert!(
        out.contains("textureLodOffset(sampler2D(height, _sl_s_height), uv, 0.0, ivec2(1, 0))"),
        "{out}"
    );
    assert!(out.contains("vec4(textureLod("), "{out}");
    // No explicit-LOD form: left as it is.
    let cube = bridge::bridge(
        "#version 330 core\nuniform samplerCubeShadow s;\nvoid main() { gl_Position = vec4(texture(s, vec4(1.0))); }\n",
        Stage::Vertex,
    );
    assert!(!cube.text.contains("textureLod"), "{}", cube.text);
    broken_use_is_reported_at(
        src,
        "texture(height, uv).r +",
        "texture(height, uv.x).r +",
        Stage::Vertex,
        9,
    );
}

#[test]
fn locals_and_parameters_hide_a_sampler_of_their_name() {
    let src = "#version 330 core
uniform sampler2D albedo;
uniform sampler2D masks[2];
in vec2 uv;
out vec4 c;
vec4 tint(vec4 albedo) { return albedo * 0.5; }
void main() {
    vec4 base = texture(albedo, uv);
    {
        vec4 glow = texture(masks[1], uv), albedo = base * glow;
        base += albedo;
    }
    for (int albedo = 0; albedo < 2; ++albedo) base += vec4(float(albedo));
    c = tint(base) + texture(albedo, uv);
}
";
    let out = accepts(src, Stage::Fragment);
    assert!(out.contains("base += albedo;"), "{out}");
    assert!(
        out.contains("texture(sampler2D(albedo, _sl_s_albedo), uv);\n}"),
        "{out}"
    );
    broken_use_is_reported_at(
        src,
        "base += albedo;",
        "base += albedo.xyz;",
        Stage::Fragment,
        11,
    );
}

#[test]
fn unsized_declarators_take_a_sized_constructors_size() {
    let src = "#version 330 core
const vec4 palette[] = vec4[3](vec4(1.0), vec4(0.5), vec4(0.0));
out vec4 c;
void main() {
    float w[] = float[2](0.25, 0.75);
    c = palette[2] * w[1];
}
";
    let out = accepts(src, Stage::Fragment);
    assert!(out.contains("palette[3] = vec4[3]("), "{out}");
    assert!(out.contains("w[2] = float[2]("), "{out}");
    let d = first_error(
        &src.replace("float[2](0.25, 0.75)", "float[2](0.25, 0.75, 1.0)"),
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(5), "{d}");
}

#[test]
fn plain_per_vertex_redeclarations_and_point_coord_are_checked() {
    let src = "#version 150
in vec4 p;
out gl_PerVertex {
    vec4 gl_Position;
    float gl_PointSize;
};
void main() {
    gl_Position = p;
    gl_PointSize = 2.0;
}
";
    accepts(src, Stage::Vertex);
    // A redeclaration is no write: naga still gets its gl_Position.
    accepts(
        "#version 150\nout gl_PerVertex { vec4 gl_Position; };\nvoid main() {}\n",
        Stage::Vertex,
    );
    let d = first_error(
        &src.replace("gl_PointSize = 2.0;", "gl_PointSize = vec2(2.0);"),
        Stage::Vertex,
    );
    assert_eq!(d.line(), Some(9), "{d}");
    let frag = "#version 330 core\nout vec4 c;\nvoid main() {\n    vec2 q = gl_PointCoord;\n    c = vec4(q, 0.0, 1.0);\n}\n";
    accepts(frag, Stage::Fragment);
    let d = first_error(
        &frag.replace("vec2 q = gl_PointCoord;", "vec3 q = gl_PointCoord;"),
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(4), "{d}");
}

#[test]
fn texture_on_an_integer_sampler_becomes_the_nearest_texel_fetch() {
    let src = "#version 330 core\nuniform usampler2D ids;\nuniform isampler3D volume;\nstruct M { isampler2D labels; };\nuniform M m;\nin vec2 uv;\nout vec4 color;\nvoid main() {\n    uvec4 id = texture(ids, uv);\n    ivec4 v = texture(volume, vec3(uv, 0.5));\n    ivec4 l = texture(m.labels, uv * 2.0);\n    color = vec4(id) + vec4(v) + vec4(l);\n}\n";
    let bridged = accepts(src, Stage::Fragment);
    let line = |n: usize| bridged.lines().nth(n - 1).unwrap().to_string();
    assert!(line(9).contains("texelFetch("), "{}", line(9));
    assert!(line(9).contains("textureSize("), "{}", line(9));
    assert!(line(10).contains("ivec3(("), "{}", line(10));
    assert!(line(11).contains("texelFetch("), "{}", line(11));
    // The value keeps its integer type: assigning it to a float vector is
    // still the user's mistake, on the user's line.
    broken_use_is_reported_at(
        src,
        "uvec4 id = texture",
        "uvec3 id = texture",
        Stage::Fragment,
        9,
    );
    // A shape the rewrite does not take (a bias) stays unchecked, never wrong.
    let biased = src.replace("texture(ids, uv)", "texture(ids, uv, 1.0)");
    assert_eq!(judged(&biased, Stage::Fragment).verdict, Verdict::Unchecked);
}

#[test]
fn rectangle_and_buffer_samplers_read_as_2d_and_1d_textures() {
    let src = "#version 330 core\nuniform sampler2DRect frame;\nuniform isamplerBuffer table;\nout vec4 color;\nvoid main() {\n    ivec2 size = textureSize(frame);\n    vec4 a = texture(frame, gl_FragCoord.xy);\n    vec4 b = texelFetch(frame, ivec2(gl_FragCoord.xy) % size);\n    ivec4 t = texelFetch(table, textureSize(table) - 1);\n    color = a + b + vec4(t);\n}\n";
    let bridged = accepts(src, Stage::Fragment);
    assert!(bridged.contains("texture2D frame"), "{bridged}");
    assert!(bridged.contains("itexture1D table"), "{bridged}");
    let line = |n: usize| bridged.lines().nth(n - 1).unwrap().to_string();
    assert!(line(6).contains(", 0)"), "{}", line(6));
    assert!(line(9).matches(", 0)").count() == 2, "{}", line(9));
    // Reflection keeps the user's types.
    let uniforms = reflected(src);
    let types: Vec<&str> = uniforms.iter().map(|u| u.glsl_type.as_str()).collect();
    assert_eq!(types, ["sampler2DRect", "isamplerBuffer"]);
    // A wrong coordinate is still the user's mistake, at the user's line.
    broken_use_is_reported_at(
        src,
        "texelFetch(table, textureSize(table) - 1)",
        "texelFetch(table, vec2(1.0))",
        Stage::Fragment,
        9,
    );
}

#[test]
fn sampler_arrays_inside_structs_split_per_element() {
    let src = "#version 330 core\nstruct Material {\n    sampler2D maps[2];\n    vec4 tint;\n};\nuniform Material material;\nuniform Material layers[2];\nin vec2 uv;\nout vec4 color;\nvoid main() {\n    vec4 a = texture(material.maps[0], uv) + texture(material.maps[1], uv);\n    vec4 b = texture(layers[1].maps[1], uv) * layers[0].tint;\n    color = a + b * material.tint;\n}\n";
    let bridged = accepts(src, Stage::Fragment);
    assert!(bridged.contains("_sl_material_maps_1"), "{bridged}");
    assert!(bridged.contains("_sl_layers_1_maps_1"), "{bridged}");
    // Reflection names them as the driver does.
    let uniforms = reflected(src);
    let names: Vec<&str> = uniforms.iter().map(|u| u.name.as_str()).collect();
    for want in ["material.maps[0]", "material.maps[1]", "layers[1].maps[1]"] {
        assert!(names.contains(&want), "{want} not in {names:?}");
    }
    broken_use_is_reported_at(
        src,
        "vec4 a = texture(material.maps[0], uv)",
        "vec3 a = texture(material.maps[0], uv)",
        Stage::Fragment,
        11,
    );
    // Out of bounds or not constant: never a wrong verdict.
    for use_ in ["material.maps[2]", "material.maps[int(uv.x)]"] {
        let other = src.replace("material.maps[1]", use_);
        assert_ne!(
            judged(&other, Stage::Fragment).verdict,
            Verdict::Ok,
            "{use_}"
        );
    }
}

#[test]
fn pack420_bindings_initializer_lists_and_qualifier_orders() {
    let frag = "#version 330 core\n#extension GL_ARB_shading_language_420pack : require\n#define UNIT 2\nlayout(binding = UNIT) uniform sampler2D tex;\nlayout(std140, binding = 2) uniform Params\n{\n    vec4 tint;\n} params;\nin flat int id;\nin smooth vec2 uv;\ncentroid flat in float level;\nout vec4 color;\nstruct S { float a; vec2 b; };\nconst float weights[3] = { 0.25, 0.5, 0.25 };\nfloat f(in const float x)\n{\n    const float y = sin(x);\n    return y;\n}\nvoid main()\n{\n    S s = { 1.0, vec2(0.5) };\n    mat2 m = { vec2(1.0, 0.0), { 0.0, 1.0 } };\n    float w[] = { 1.0, 2.0, };\n    vec4 v = texture(tex, uv) * params.tint;\n    color = v * (weights[id] + w[1] + s.b.x + m[1].y + f(uv.x) + level);\n}\n";
    let bridged = accepts(frag, Stage::Fragment);
    // The user's binding goes: GL's unit 2 and binding point 2 are apart, naga's are one.
    assert!(!bridged.contains("binding = 2"), "{bridged}");
    let vert = "#version 330 core\n#extension GL_ARB_shading_language_420pack : enable\nin vec3 position;\nout flat invariant float a;\nout centroid flat float b;\nsmooth out vec2 c;\nvoid main() {\n    a = 1.0; b = 2.0; c = position.xy;\n    gl_Position = vec4(position, 1.0);\n}\n";
    accepts(vert, Stage::Vertex);
    // A wrong element is the user's mistake, at the element.
    let d = first_error(
        &frag.replace("{ 1.0, vec2(0.5) }", "{ vec2(0.5), 1.0 }"),
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(22), "{d}");
    assert!(d.message.contains("'float'"), "{d}");
    // Without the extension the same lists are errors of GLSL 3.30.
    let plain = frag.replace("#extension GL_ARB_shading_language_420pack : require", "");
    let d = first_error(&plain, Stage::Fragment);
    assert!(
        d.message.contains("4.20") && d.message.contains("420pack"),
        "{d}"
    );
}

#[test]
fn pack420_vector_length_and_scalar_swizzles_are_said_again_for_naga() {
    let src = "#version 330 core\n#extension GL_ARB_shading_language_420pack : enable\nin vec2 uv;\nout vec4 color;\nvoid main()\n{\n    float s = uv.x;\n    vec3 g = s.xxx;\n    mat3x2 m = mat3x2(1.0);\n    float n = float(g.length() + m.length() + uv.length());\n    color = vec4(g * s.r, n);\n}\n";
    let bridged = accepts(src, Stage::Fragment);
    let lines: Vec<&str> = bridged.lines().collect();
    assert!(lines[7].contains("vec3(s)"), "{}", lines[7]);
    assert!(lines[9].contains("float(3 + 3 + 2)"), "{}", lines[9]);
    // A mistake beside them is still found, at its line.
    broken_use_is_reported_at(
        src,
        "color = vec4(g * s.r, n)",
        "color = vec3(g * s.r, n)",
        Stage::Fragment,
        11,
    );
    // Made by a macro, the construct cannot be rewritten in place: unchecked, never wrong.
    let macro_made = src.replace(
        "    float s = uv.x;\n",
        "    float s = uv.x;\n#define ALL(x) x.xxx\n",
    );
    let macro_made = macro_made.replace("vec3 g = s.xxx", "vec3 g = ALL(s)");
    let v = judged(&macro_made, Stage::Fragment);
    assert_eq!(v.verdict, Verdict::Unchecked, "{:#?}", v.diagnostics);
    assert!(
        v.unchecked_reasons()[0].contains("a swizzle of a scalar"),
        "{:?}",
        v.unchecked_reasons()
    );
}

#[test]
fn a_struct_specified_in_a_uniform_declaration_is_a_struct_and_its_uniform() {
    // Panda3D's style: the struct, named or not, in the declaration itself,
    // with a sampler member and an array of it.
    let src = "#version 150
uniform struct
  { vec4 diffuse
  ;
  } p3d_Material;
#define LIGHTS 2
uniform struct Light
  { vec3 color
  ; sampler2DShadow shadowMap
  ;
  } p3d_LightSource[LIGHTS];
in vec3 uvw;
out vec4 fragColor;
void main() {
    struct { float k; } local = struct_placeholder;
    float lit = texture(p3d_LightSource[1].shadowMap, uvw);
    fragColor = p3d_Material.diffuse * lit * vec4(p3d_LightSource[0].color, local.k);
}
";
    // An unnamed local struct too (its constructor is unnamed, so it is
    // initialised from an ordinary value here).
    let src = src.replace(
        "    struct { float k; } local = struct_placeholder;",
        "    struct { float k; } local; local.k = 1.0;",
    );
    let out = accepts(&src, Stage::Fragment);
    // The unnamed ones get a name on their own line; the uniforms lose `uniform`.
    assert!(
        out.lines().nth(1).unwrap().contains("struct _sl_struct_"),
        "{out}"
    );
    assert!(!out.lines().nth(1).unwrap().contains("uniform"), "{out}");
    assert!(out.contains("_sl_p3d_LightSource_1_shadowMap"), "{out}");
    let uniforms = reflected(&src);
    let names: Vec<&str> = uniforms.iter().map(|u| u.name.as_str()).collect();
    for want in [
        "p3d_Material",
        "p3d_LightSource[0].shadowMap",
        "p3d_LightSource[1].shadowMap",
    ] {
        assert!(names.contains(&want), "{want} not in {names:?}");
    }
    // No lint mistakes it for an interface block, and a mistake in a use
    // is at the user's line, in the user's words (no `_sl_struct_`).
    let d = first_error(
        &src.replace("p3d_Material.diffuse *", "p3d_Material.difuse *"),
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(17), "{d}");
    assert!(!d.message.contains("_sl_"), "{d}");
}

#[test]
fn array_sizes_are_folded_from_constant_expressions() {
    // `const int` arithmetic and macros: the sampler array splits per
    // element, and the varying array takes one location per element.
    let src = "#version 330 core
const int CASCADES = 2;
#define PER_CASCADE 2
uniform sampler2D shadowMaps[CASCADES * PER_CASCADE];
in float weights[CASCADES + 1];
in vec2 uv;
out vec4 color;
void main() {
    color = texture(shadowMaps[3], uv) * (weights[0] + weights[2]);
}
";
    let out = accepts(src, Stage::Fragment);
    assert!(out.contains("_sl_shadowMaps_3"), "{out}");
    // 0, 1, 2 for the weights, so 3 for the next input.
    assert!(out.lines().nth(5).unwrap().contains("location=3"), "{out}");
}

#[test]
fn declarations_in_branches_the_preprocessor_drops_are_left_alone() {
    // The bridge reads the preprocessed tree: a uniform in a dropped
    // branch is not given a block (naga skips it, as the driver does).
    let src = "#version 330 core
#define HQ 1
#if HQ
uniform vec3 tint;
#else
uniform vec3 tint;
uniform sampler2D extra;
#endif
out vec4 color;
void main() { color = vec4(tint, 1.0); }
";
    let out = accepts(src, Stage::Fragment);
    assert!(out.lines().nth(3).unwrap().contains("_sl_u_tint"), "{out}");
    assert_eq!(
        out.lines().nth(5).unwrap().trim(),
        "uniform vec3 tint;",
        "{out}"
    );
    assert!(!out.contains("_sl_s_extra"), "{out}");
}

#[test]
fn a_size_given_by_another_arrays_length_is_written_as_its_value() {
    // naga folds no `length()` of a local in an array size; the driver does.
    let src = "#version 150
#define KERNEL 4
out vec4 color;
void main() {
    vec4 colors[KERNEL * 2];
    int bins[colors.length()];
    bins[7] = 1;
    colors[0] = vec4(float(bins[7]));
    color = colors[0];
}
";
    let out = accepts(src, Stage::Fragment);
    assert_eq!(out.lines().nth(5).unwrap().trim(), "int bins[8];", "{out}");
    // Past its end is still an error, at the user's line.
    let d = first_error(
        &src.replace("bins[7] = 1;", "bins[8] = 1;"),
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(7), "{d}");
}

#[test]
fn a_sampler_in_a_struct_array_indexed_by_a_variable_is_checked_with_a_stand_in() {
    // GL allows `lights[i].shadowMap`; the split globals cannot be indexed,
    // so element 0's stand in: naga checks the use's types, and the
    // shader is `ok`, but it is not exported (it would read element 0).
    let src = "#version 330 core
struct Light { vec3 color; sampler2DShadow shadowMap; };
#define LIGHTS 3
uniform Light lights[LIGHTS];
in vec3 uvw;
out vec4 fragColor;
void main() {
    float lit = 0.0;
    for (int i = 0; i < LIGHTS; ++i)
        lit += texture(lights[i].shadowMap, uvw) * lights[i].color.r;
    fragColor = vec4(lit);
}
";
    accepts(src, Stage::Fragment);
    let v = judged(src, Stage::Fragment);
    assert_eq!(v.bridged.stand_ins.len(), 1, "{:?}", v.bridged.stand_ins);
    assert_eq!(v.bridged.stand_ins[0].line, 10);
    // (tests/export_proof.rs: such a shader is not exported.)
    // The use's types are checked: a 2D lookup on the shadow sampler fails there.
    broken_use_is_reported_at(
        src,
        "texture(lights[i].shadowMap, uvw)",
        "texture(lights[i].shadowMap, uvw.xy)",
        Stage::Fragment,
        10,
    );
}

#[test]
fn the_lint_skips_the_branches_the_preprocessor_skips() {
    // One `#if` evaluation for the lint and the checker: a 4.x-only branch
    // (`#if __VERSION__ >= 400`, an expression the lint once read as
    // active) is skipped, and a reserved word in it is no error.
    let src = "#version 330 core
out vec4 color;
#if __VERSION__ >= 400
int goto = 1;
#else
const int level = 1;
#endif
void main() { color = vec4(float(level)); }
";
    accepts(src, Stage::Fragment);
    // In the live branch the same word is an error, at its line.
    let d = first_error(
        &src.replace("const int level = 1;", "int goto = 1;"),
        Stage::Fragment,
    );
    assert_eq!(d.line(), Some(6), "{d}");
}

#[test]
fn comments_are_left_out_of_what_naga_reads_with_lines_and_columns_kept() {
    let src = "#version 330 core\n\
               // a line comment\n\
               uniform float gain; // @range(0, 2)\n\
               /* a block\n   comment */ out vec4 color;\n\
               #define K /* inline */ 2.0 // trailing\n\
               // spliced \\\nstill the comment\n\
               void main() { color = vec4(gain */**/K); }\n";
    let text = accepts(src, Stage::Fragment);
    for gone in [
        "a line comment",
        "@range",
        "a block",
        "comment */",
        "inline",
        "trailing",
    ] {
        assert!(!text.contains(gone), "`{gone}` still in:\n{text}");
    }
    // A line splice continues a comment onto the next line: left as written.
    assert!(text.contains("// spliced \\\nstill the comment"), "{text}");
    // Between two tokens a comment becomes a space: `gain * K` stays three tokens.
    assert!(text.contains("vec4(gain * K)"), "{text}");
    // Tokens after a deleted comment map back to the user's columns.
    let v = judged(src, Stage::Fragment);
    let column_in = |text: &str, line: usize, word: &str| {
        text.lines()
            .nth(line - 1)
            .and_then(|l| l.find(word))
            .unwrap() as u32
            + 1
    };
    for (line, word) in [(5, "out"), (9, "K)")] {
        let bridged = column_in(&v.bridged.text, line, word);
        assert_eq!(
            v.bridged.columns.to_input(line as u32, bridged),
            column_in(src, line, word),
            "line {line}, `{word}`"
        );
    }
}

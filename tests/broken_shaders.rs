//! A table of small, deliberately broken GL 3.3 shaders: one realistic mistake
//! each. Every case is judged twice:
//!
//! * by the naga path (`Checker::new(false)`): the verdict must be `error` and
//!   the first error must sit on the expected file and line and mention the
//!   expected fragment;
//! * by Mesa (`Checker::new(true)`): the driver must reject it too, and its
//!   first error must sit on the same file and line (or on `driver_line`,
//!   where Mesa places it elsewhere; each such case says why).
//!
//! Shaders whose include expansion fails never reach naga or the driver; for
//! those the second check asserts that the driver was not consulted.
//!
//! All failures are collected and reported together. Cases marked
//! `known_gap` are bugs of the naga path that are not fixed yet: the naga
//! check runs and prints them without asserting; the Mesa check asserts them
//! like every other case (the shader is broken either way).
//!
//! Each case marks the line of its mistake with `// <-`; `table_is_sound`
//! checks that the marker and the expected line agree, so the numbers in the
//! table cannot drift from the sources.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use shadelab::check::{Checker, FileReport};
use shadelab::diag::{Diagnostic, Origin};
use shadelab::glsl::source::MemoryLoader;
use shadelab::glsl::validate::Verdict;
use shadelab::stage::Stage;

const V: Stage = Stage::Vertex;
const F: Stage = Stage::Fragment;

/// The folder the in-memory root files live in.
const DIR: &str = "cases";

/// Marks the line of the deliberate mistake in a case's source.
const MARK: &str = "// <-";

struct Case {
    name: &'static str,
    stage: Stage,
    source: &'static str,
    /// Other files, as `(path relative to DIR, text)`.
    files: Vec<(&'static str, &'static str)>,
    /// 1-based line of the first error, in `file`.
    line: u32,
    /// The file holding the error, relative to DIR; `None` for the root file.
    file: Option<&'static str>,
    /// Lowercase substring of the naga/lint/include message.
    fragment: &'static str,
    /// Where Mesa puts its first error, when not on `line`.
    driver_line: Option<u32>,
    /// Why the naga path does not yet get this case right; skips its asserts.
    known_gap: Option<&'static str>,
}

fn case(
    name: &'static str,
    stage: Stage,
    line: u32,
    fragment: &'static str,
    source: &'static str,
) -> Case {
    Case {
        name,
        stage,
        source,
        files: Vec::new(),
        line,
        file: None,
        fragment,
        driver_line: None,
        known_gap: None,
    }
}

impl Case {
    /// Adds a file the root includes (path relative to DIR).
    fn with_file(mut self, path: &'static str, text: &'static str) -> Self {
        self.files.push((path, text));
        self
    }

    /// The error is expected in this file (relative to DIR), not the root.
    fn error_in(mut self, path: &'static str) -> Self {
        self.file = Some(path);
        self
    }

    fn driver_line(mut self, line: u32) -> Self {
        self.driver_line = Some(line);
        self
    }

    /// Marks a case the naga path misses today (reported, not asserted).
    /// None is marked now: the typed checker closed the last two.
    #[allow(dead_code)]
    fn known_gap(mut self, why: &'static str) -> Self {
        self.known_gap = Some(why);
        self
    }

    fn root(&self) -> PathBuf {
        let ext = match self.stage {
            Stage::Vertex => "vert",
            Stage::Fragment => "frag",
            Stage::Geometry => "geom",
        };
        Path::new(DIR).join(format!("{}.{ext}", self.name))
    }

    fn expected_file(&self) -> PathBuf {
        match self.file {
            Some(f) => Path::new(DIR).join(f),
            None => self.root(),
        }
    }

    fn expected_text(&self) -> &'static str {
        match self.file {
            Some(f) => {
                self.files
                    .iter()
                    .find(|(p, _)| *p == f)
                    .unwrap_or_else(|| panic!("{}: no file {f} in the case", self.name))
                    .1
            }
            None => self.source,
        }
    }

    fn loader(&self) -> MemoryLoader {
        let mut loader = MemoryLoader::default().with(self.root(), self.source);
        for (path, text) in &self.files {
            loader = loader.with(Path::new(DIR).join(path), *text);
        }
        loader
    }

    fn check(&self, checker: &mut Checker) -> FileReport {
        checker.check_with(&self.root(), self.stage, false, &mut self.loader())
    }
}

#[rustfmt::skip]
fn cases() -> Vec<Case> {
    vec![
        // ---- syntax ----
        case("missing_semicolon_before_brace", F, 4, "semicolon", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0) // <-
}
"#)
            // Mesa, like naga, reports the `}` that follows.
            .driver_line(5),
        case("missing_semicolon_global", F, 2, "semicolon", r#"#version 330 core
uniform vec3 tint // <-
out vec4 fragColor;
void main() {
    fragColor = vec4(tint, 1.0);
}
"#)
            // Mesa reports the `out` that follows.
            .driver_line(3),
        case("stray_closing_brace", F, 6, "end of the file", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0);
}
} // <-
"#),
        case("unbalanced_parenthesis", F, 4, "`)`", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = vec4((0.5, 0.5, 0.5, 1.0); // <-
}
"#),
        case("missing_closing_brace_of_if", F, 7, "end of file", r#"#version 330 core
uniform float k;
out vec4 fragColor;
void main() {
    if (k > 0.5) {
        fragColor = vec4(1.0);
} // <-
"#),
        case("else_without_if", F, 5, "else", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0);
    else fragColor = vec4(0.0); // <-
}
"#),
        case("double_dot_literal", F, 4, "float literal", r#"#version 330 core
out vec4 fragColor;
void main() {
    float x = 1.0.5; // <-
    fragColor = vec4(x);
}
"#),
        case("unterminated_block_comment", F, 4, "comment", r#"#version 330 core
out vec4 fragColor;
void main() {
    /* fragColor = vec4(1.0); // <-
    fragColor = vec4(0.0);
}
"#)
            // Mesa reports the end of the file.
            .driver_line(6),
        case("for_with_commas", F, 4, "already declared", r#"#version 330 core
out vec4 fragColor;
void main() {
    for (int i = 0, i < 4, i++) { // <-
        fragColor += vec4(0.25);
    }
}
"#),
        case("for_missing_semicolon", F, 4, "`;`", r#"#version 330 core
out vec4 fragColor;
void main() {
    for (int i = 0 i < 4; i++) { // <-
        fragColor += vec4(0.25);
    }
}
"#),
        // ---- names ----
        case("typo_in_type_name", F, 4, "flaot", r#"#version 330 core
out vec4 fragColor;
void main() {
    flaot x = 0.5; // <-
    fragColor = vec4(x);
}
"#),
        case("typo_in_constructor", F, 4, "vce4", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = vce4(1.0); // <-
}
"#),
        case("british_spelling_of_builtin", F, 5, "normalise", r#"#version 330 core
in vec3 normal;
out vec4 fragColor;
void main() {
    vec3 n = normalise(normal); // <-
    fragColor = vec4(n, 1.0);
}
"#),
        case("typo_in_variable_name", F, 5, "colr", r#"#version 330 core
uniform vec3 color;
out vec4 fragColor;
void main() {
    fragColor = vec4(colr, 1.0); // <-
}
"#),
        case("undeclared_variable", F, 4, "brightness", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = vec4(brightness); // <-
}
"#),
        case("undefined_function", F, 4, "tonemap", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = vec4(tonemap(vec3(2.0)), 1.0); // <-
}
"#),
        case("variable_used_out_of_scope", F, 7, "total", r#"#version 330 core
out vec4 fragColor;
void main() {
    for (int i = 0; i < 4; i++) {
        float total = float(i);
    }
    fragColor = vec4(total); // <-
}
"#),
        case("function_called_before_declaration", F, 4, "shade", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = shade(0.5); // <-
}
vec4 shade(float x) {
    return vec4(x);
}
"#),
        case("redeclared_local", F, 5, "already declared", r#"#version 330 core
out vec4 fragColor;
void main() {
    float a = 1.0;
    float a = 2.0; // <-
    fragColor = vec4(a);
}
"#),
        case("function_defined_twice", F, 5, "already defined", r#"#version 330 core
out vec4 fragColor;
float f(float x) { return x; }
float g(float x) { return x * 2.0; }
float f(float x) { return x + 1.0; } // <-
void main() {
    fragColor = vec4(f(1.0) + g(1.0));
}
"#),
        case("reserved_word_input_as_name", F, 4, "input", r#"#version 330 core
out vec4 fragColor;
void main() {
    float input = 0.5; // <-
    fragColor = vec4(input);
}
"#),
        case("reserved_word_class_as_name", F, 2, "class", r#"#version 330 core
uniform int class; // <-
out vec4 fragColor;
void main() {
    fragColor = vec4(float(class));
}
"#),
        case("keyword_switch_as_name", F, 4, "switch", r#"#version 330 core
out vec4 fragColor;
void main() {
    float switch = 1.0; // <-
    fragColor = vec4(switch);
}
"#),
        case("reserved_word_volatile_as_name", F, 4, "volatile", r#"#version 330 core
out vec4 fragColor;
void main() {
    float volatile = 1.0; // <-
    fragColor = vec4(volatile);
}
"#),
        case("gl_prefixed_local", F, 4, "reserved", r#"#version 330 core
out vec4 fragColor;
void main() {
    float gl_Brightness = 0.5; // <-
    fragColor = vec4(gl_Brightness);
}
"#),
        case("gl_prefixed_uniform", F, 2, "reserved", r#"#version 330 core
uniform vec4 gl_Tint; // <-
out vec4 fragColor;
void main() {
    fragColor = gl_Tint;
}
"#),
        // ---- built-in functions: arguments ----
        case("normalize_with_two_arguments", F, 5, "normalize", r#"#version 330 core
in vec3 normal;
out vec4 fragColor;
void main() {
    vec3 n = normalize(normal, vec3(0.0, 1.0, 0.0)); // <-
    fragColor = vec4(n, 1.0);
}
"#),
        case("dot_with_one_argument", F, 5, "dot", r#"#version 330 core
in vec3 normal;
out vec4 fragColor;
void main() {
    float d = dot(normal); // <-
    fragColor = vec4(d);
}
"#),
        case("mix_with_two_arguments", F, 6, "mix", r#"#version 330 core
uniform vec3 a;
uniform vec3 b;
out vec4 fragColor;
void main() {
    fragColor = vec4(mix(a, b), 1.0); // <-
}
"#),
        case("clamp_with_two_arguments", F, 5, "clamp", r#"#version 330 core
uniform float k;
out vec4 fragColor;
void main() {
    fragColor = vec4(clamp(k, 0.0)); // <-
}
"#),
        case("length_with_two_arguments", F, 5, "length", r#"#version 330 core
in vec3 p;
out vec4 fragColor;
void main() {
    fragColor = vec4(length(p, vec3(1.0))); // <-
}
"#),
        case("cross_of_vec2", F, 6, "cross", r#"#version 330 core
uniform vec2 a;
uniform vec2 b;
out vec4 fragColor;
void main() {
    fragColor = vec4(cross(a, b), 1.0); // <-
}
"#),
        case("pow_with_one_argument", F, 5, "pow", r#"#version 330 core
uniform vec3 c;
out vec4 fragColor;
void main() {
    fragColor = vec4(pow(c), 1.0); // <-
}
"#),
        case("texture_without_coordinates", F, 5, "texture", r#"#version 330 core
uniform sampler2D albedoMap;
out vec4 fragColor;
void main() {
    fragColor = texture(albedoMap); // <-
}
"#),
        case("texture_with_float_coordinate", F, 6, "texture", r#"#version 330 core
uniform sampler2D albedoMap;
in vec2 uv;
out vec4 fragColor;
void main() {
    fragColor = texture(albedoMap, uv.x); // <-
}
"#),
        case("texture2D_on_a_cube_map", F, 6, "texture", r#"#version 330 core
uniform samplerCube environment;
in vec3 dir;
out vec4 fragColor;
void main() {
    fragColor = texture2D(environment, dir.xy); // <-
}
"#),
        case("texture_with_sampler_and_uv_swapped", F, 6, "texture", r#"#version 330 core
uniform sampler2D albedoMap;
in vec2 uv;
out vec4 fragColor;
void main() {
    fragColor = texture(uv, albedoMap); // <-
}
"#),
        // ---- user functions ----
        case("user_function_too_many_arguments", F, 5, "luminance", r#"#version 330 core
out vec4 fragColor;
float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }
void main() {
    fragColor = vec4(luminance(vec3(1.0), 2.0)); // <-
}
"#),
        case("user_function_wrong_argument_type", F, 5, "luminance", r#"#version 330 core
out vec4 fragColor;
float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }
void main() {
    fragColor = vec4(luminance(1.0)); // <-
}
"#),
        case("return_value_from_void_function", F, 4, "return", r#"#version 330 core
out vec4 fragColor;
void setColor() {
    return vec4(1.0); // <-
}
void main() {
    setColor();
}
"#),
        case("bare_return_in_float_function", F, 4, "return", r#"#version 330 core
out vec4 fragColor;
float half_of(float x) {
    return; // <-
}
void main() {
    fragColor = vec4(half_of(1.0));
}
"#),
        case("return_of_wrong_type", F, 4, "return", r#"#version 330 core
out vec4 fragColor;
float brightness(vec3 c) {
    return c * 0.5; // <-
}
void main() {
    fragColor = vec4(brightness(vec3(1.0)));
}
"#),
        // `float f = 1;` is legal, but a return value is not converted.
        case("return_int_from_float_function", F, 4, "return", r#"#version 330 core
out vec4 fragColor;
float one() {
    return 1; // <-
}
void main() {
    fragColor = vec4(one());
}
"#),
        case("out_parameter_given_a_constant", F, 5, "left hand side", r#"#version 330 core
out vec4 fragColor;
void fill(out float x) { x = 1.0; }
void main() {
    fill(0.5); // <-
    fragColor = vec4(1.0);
}
"#),
        // ---- assignments to what cannot be written ----
        case("assign_to_uniform", F, 5, "read-only", r#"#version 330 core
uniform float exposure;
out vec4 fragColor;
void main() {
    exposure = 2.0; // <-
    fragColor = vec4(exposure);
}
"#),
        case("assign_to_fragment_input", F, 5, "read-only", r#"#version 330 core
in vec2 uv;
out vec4 fragColor;
void main() {
    uv = uv * 2.0; // <-
    fragColor = vec4(uv, 0.0, 1.0);
}
"#),
        case("assign_to_vertex_input", V, 4, "read-only", r#"#version 330 core
layout(location = 0) in vec3 position;
void main() {
    position.y += 1.0; // <-
    gl_Position = vec4(position, 1.0);
}
"#),
        case("assign_to_const", F, 5, "read-only", r#"#version 330 core
const float scale = 2.0;
out vec4 fragColor;
void main() {
    scale = 3.0; // <-
    fragColor = vec4(scale);
}
"#),
        case("assign_to_gl_FragCoord", F, 4, "read-only", r#"#version 330 core
out vec4 fragColor;
void main() {
    gl_FragCoord = vec4(0.0); // <-
    fragColor = vec4(1.0);
}
"#),
        case("const_without_initializer", F, 4, "initiali", r#"#version 330 core
out vec4 fragColor;
void main() {
    const float k; // <-
    fragColor = vec4(k);
}
"#),
        // ---- types ----
        case("vec4_assigned_to_vec3", F, 4, "cannot initialize", r#"#version 330 core
out vec4 fragColor;
void main() {
    vec3 c = vec4(1.0); // <-
    fragColor = vec4(c, 1.0);
}
"#),
        case("vec2_assigned_to_vec3", F, 5, "cannot initialize", r#"#version 330 core
in vec2 uv;
out vec4 fragColor;
void main() {
    vec3 c = uv; // <-
    fragColor = vec4(c, 1.0);
}
"#),
        case("vec3_written_to_vec4_output", F, 5, "cannot assign", r#"#version 330 core
uniform vec3 color;
out vec4 fragColor;
void main() {
    fragColor = color; // <-
}
"#),
        case("gl_Position_given_a_vec3", V, 4, "cannot assign", r#"#version 330 core
layout(location = 0) in vec3 position;
void main() {
    gl_Position = position; // <-
}
"#),
        case("add_vec2_and_vec3", F, 6, "'+' cannot take 'vec2' and 'vec3'", r#"#version 330 core
in vec2 uv;
uniform vec3 offset;
out vec4 fragColor;
void main() {
    vec3 c = uv + offset; // <-
    fragColor = vec4(c, 1.0);
}
"#),
        case("constructor_with_too_few_components", F, 4, "components", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0, 0.5); // <-
}
"#),
        case("constructor_with_too_many_components", F, 4, "too many", r#"#version 330 core
out vec4 fragColor;
void main() {
    vec3 c = vec3(1.0, 0.5, 0.25, 1.0); // <-
    fragColor = vec4(c, 1.0);
}
"#),
        case("int_initialised_with_float", F, 4, "cannot initialize", r#"#version 330 core
out vec4 fragColor;
void main() {
    int steps = 2.5; // <-
    fragColor = vec4(float(steps));
}
"#),
        case("uint_initialised_with_int_literal", F, 4, "implicit conversion between int and uint", r#"#version 330 core
out vec4 fragColor;
void main() {
    uint count = 1; // <-
    fragColor = vec4(float(count));
}
"#),
        case("uint_initialised_with_int_variable", F, 5, "implicit conversion between int and uint", r#"#version 330 core
uniform int n;
out vec4 fragColor;
void main() {
    uint count = n; // <-
    fragColor = vec4(float(count));
}
"#),
        case("int_plus_uint", F, 6, "convert", r#"#version 330 core
uniform int a;
uniform uint b;
out vec4 fragColor;
void main() {
    uint s = a + b; // <-
    fragColor = vec4(float(s));
}
"#),
        case("int_initialised_with_uint", F, 5, "implicit conversion between int and uint", r#"#version 330 core
uniform uint n;
out vec4 fragColor;
void main() {
    int count = n; // <-
    fragColor = vec4(float(count));
}
"#),
        case("ivec2_times_float", F, 5, "cannot initialize", r#"#version 330 core
uniform ivec2 size;
out vec4 fragColor;
void main() {
    ivec2 half_size = size * 0.5; // <-
    fragColor = vec4(vec2(half_size), 0.0, 1.0);
}
"#),
        case("bool_initialised_with_int", F, 4, "cannot initialize", r#"#version 330 core
out vec4 fragColor;
void main() {
    bool on = 1; // <-
    fragColor = vec4(on ? 1.0 : 0.0);
}
"#),
        case("float_as_if_condition", F, 5, "must be a 'bool'", r#"#version 330 core
uniform float k;
out vec4 fragColor;
void main() {
    if (k) { // <-
        fragColor = vec4(1.0);
    }
}
"#),
        case("assignment_as_if_condition", F, 6, "must be a 'bool'", r#"#version 330 core
uniform float threshold;
out vec4 fragColor;
void main() {
    float v = threshold * 2.0;
    if (v = threshold) { // <-
        fragColor = vec4(1.0);
    }
}
"#),
        case("ternary_branches_differ", F, 5, "different types", r#"#version 330 core
uniform bool on;
out vec4 fragColor;
void main() {
    vec3 c = on ? vec3(1.0) : 0.0; // <-
    fragColor = vec4(c, 1.0);
}
"#),
        case("less_than_on_vectors", F, 6, "'<' cannot take", r#"#version 330 core
uniform vec3 a;
uniform vec3 b;
out vec4 fragColor;
void main() {
    if (a < b) { // <-
        fragColor = vec4(1.0);
    }
}
"#),
        case("modulo_on_floats", F, 5, "float", r#"#version 330 core
uniform float t;
out vec4 fragColor;
void main() {
    float f = t % 1.0; // <-
    fragColor = vec4(f);
}
"#),
        case("bitwise_and_on_float", F, 5, "'&' cannot take 'float'", r#"#version 330 core
uniform float t;
out vec4 fragColor;
void main() {
    float f = t & 1.0; // <-
    fragColor = vec4(f);
}
"#),
        case("not_on_float", F, 5, "'!' cannot take 'float'", r#"#version 330 core
uniform float t;
out vec4 fragColor;
void main() {
    bool b = !t; // <-
    fragColor = vec4(b ? 1.0 : 0.0);
}
"#),
        case("switch_on_float", F, 5, "switch", r#"#version 330 core
uniform float t;
out vec4 fragColor;
void main() {
    switch (t) { // <-
        case 0: fragColor = vec4(1.0); break;
        default: fragColor = vec4(0.0); break;
    }
}
"#),
        case("double_without_fp64", F, 4, "double", r#"#version 330 core
out vec4 fragColor;
void main() {
    double d = 1.0; // <-
    fragColor = vec4(float(d));
}
"#),
        // ---- swizzles and indices ----
        case("swizzle_z_of_vec2", F, 5, "swizzle", r#"#version 330 core
in vec2 uv;
out vec4 fragColor;
void main() {
    fragColor = vec4(uv.z); // <-
}
"#),
        case("swizzle_mixes_xyzw_and_rgba", F, 5, "swizzle", r#"#version 330 core
uniform vec4 color;
out vec4 fragColor;
void main() {
    fragColor = vec4(color.xg, 0.0, 1.0); // <-
}
"#),
        case("swizzle_longer_than_four", F, 5, "swizzle", r#"#version 330 core
uniform vec4 color;
out vec4 fragColor;
void main() {
    fragColor = color.rgbar; // <-
}
"#),
        case("swizzle_with_unknown_letter", F, 5, "swizzle", r#"#version 330 core
uniform vec4 color;
out vec4 fragColor;
void main() {
    fragColor = vec4(color.rgq, 1.0); // <-
}
"#),
        case("swizzle_result_too_long", F, 5, "cannot initialize", r#"#version 330 core
uniform vec4 color;
out vec4 fragColor;
void main() {
    vec3 c = color.xyzz; // <-
    fragColor = vec4(c, 1.0);
}
"#),
        case("array_index_past_the_end", F, 6, "bounds", r#"#version 330 core
uniform float weights[3];
out vec4 fragColor;
void main() {
    float w = weights[0] + weights[1] + weights[2];
    w += weights[3]; // <-
    fragColor = vec4(w);
}
"#),
        case("local_array_index_past_the_end", F, 5, "bounds", r#"#version 330 core
out vec4 fragColor;
void main() {
    float a[2] = float[2](1.0, 2.0);
    fragColor = vec4(a[2]); // <-
}
"#),
        case("negative_array_index", F, 5, "negative", r#"#version 330 core
uniform float weights[3];
out vec4 fragColor;
void main() {
    fragColor = vec4(weights[-1]); // <-
}
"#),
        case("vector_index_past_the_end", F, 5, "bounds", r#"#version 330 core
uniform vec3 c;
out vec4 fragColor;
void main() {
    fragColor = vec4(c[3]); // <-
}
"#),
        case("matrix_column_past_the_end", V, 5, "bounds", r#"#version 330 core
layout(location = 0) in vec3 position;
uniform mat3 basis;
void main() {
    gl_Position = vec4(basis[3], 1.0); // <-
}
"#),
        case("array_size_from_uniform", F, 5, "runtime", r#"#version 330 core
uniform int count;
out vec4 fragColor;
void main() {
    float values[count]; // <-
    fragColor = vec4(1.0);
}
"#),
        case("array_initialiser_wrong_size", F, 4, "cannot initialize 'float[2] a'", r#"#version 330 core
out vec4 fragColor;
void main() {
    float a[2] = float[3](1.0, 2.0, 3.0); // <-
    fragColor = vec4(a[0]);
}
"#),
        case("float_array_index", F, 5, "index", r#"#version 330 core
uniform float weights[3];
out vec4 fragColor;
void main() {
    fragColor = vec4(weights[1.0]); // <-
}
"#),
        // ---- structs ----
        case("struct_member_typo", F, 9, "colour", r#"#version 330 core
struct Light {
    vec3 color;
    float intensity;
};
uniform Light light;
out vec4 fragColor;
void main() {
    fragColor = vec4(light.colour, 1.0); // <-
}
"#),
        case("struct_constructor_missing_field", F, 8, "needs 2 arguments", r#"#version 330 core
struct Light {
    vec3 color;
    float intensity;
};
out vec4 fragColor;
void main() {
    Light l = Light(vec3(1.0)); // <-
    fragColor = vec4(l.color * l.intensity, 1.0);
}
"#),
        case("struct_member_initialiser", F, 3, "cannot have an initializer", r#"#version 330 core
struct Light {
    vec3 color = vec3(1.0); // <-
};
out vec4 fragColor;
void main() {
    Light l;
    fragColor = vec4(l.color, 1.0);
}
"#),
        case("struct_field_given_wrong_type", F, 9, "cannot assign", r#"#version 330 core
struct Light {
    vec3 color;
    float intensity;
};
out vec4 fragColor;
void main() {
    Light l;
    l.intensity = vec3(1.0); // <-
    fragColor = vec4(l.color * l.intensity, 1.0);
}
"#),
        case("struct_type_name_typo", F, 7, "lihgt", r#"#version 330 core
struct Light {
    vec3 color;
};
out vec4 fragColor;
void main() {
    Lihgt l; // <-
    fragColor = vec4(l.color, 1.0);
}
"#),
        // ---- control flow and stages ----
        case("break_outside_loop", F, 4, "break", r#"#version 330 core
out vec4 fragColor;
void main() {
    break; // <-
    fragColor = vec4(1.0);
}
"#),
        case("continue_outside_loop", F, 5, "continue", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0);
    continue; // <-
}
"#),
        case("discard_in_vertex_shader", V, 4, "discard", r#"#version 330 core
layout(location = 0) in vec3 position;
void main() {
    if (position.x > 1.0) discard; // <-
    gl_Position = vec4(position, 1.0);
}
"#),
        case("gl_Position_in_fragment_shader", F, 4, "gl_position", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = gl_Position; // <-
}
"#),
        case("gl_FragCoord_in_vertex_shader", V, 4, "gl_fragcoord", r#"#version 330 core
layout(location = 0) in vec3 position;
void main() {
    gl_Position = vec4(position, 1.0) + gl_FragCoord; // <-
}
"#),
        case("main_with_parameter", F, 3, "main", r#"#version 330 core
out vec4 fragColor;
void main(float x) { // <-
    fragColor = vec4(x);
}
"#),
        case("uniform_declared_in_function", F, 4, "storage qualifier", r#"#version 330 core
out vec4 fragColor;
void main() {
    uniform float k; // <-
    fragColor = vec4(k);
}
"#),
        case("sampler_as_local_variable", F, 5, "sampler2d", r#"#version 330 core
uniform sampler2D albedoMap;
out vec4 fragColor;
void main() {
    sampler2D s = albedoMap; // <-
    fragColor = texture(s, vec2(0.5));
}
"#),
        case("integer_input_not_flat", F, 2, "flat", r#"#version 330 core
in int materialId; // <-
out vec4 fragColor;
void main() {
    fragColor = vec4(float(materialId));
}
"#),
        case("gl_FragColor_and_user_output", F, 5, "gl_fragcolor", r#"#version 330 core
out vec4 fragColor;
void main() {
    gl_FragColor = vec4(1.0);
    fragColor = vec4(1.0); // <-
}
"#)
            // Mesa checks this after parsing and reports it at 1:0.
            .driver_line(1),
        case("explicit_location_on_vertex_output", V, 3, "location", r#"#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) out vec3 color; // <-
void main() {
    color = position;
    gl_Position = vec4(position, 1.0);
}
"#),
        case("sampler_binding_needs_420", F, 2, "binding", r#"#version 330 core
layout(binding = 0) uniform sampler2D albedoMap; // <-
out vec4 fragColor;
void main() {
    fragColor = texture(albedoMap, vec2(0.5));
}
"#),
        // ---- preprocessor and #version ----
        case("error_directive", F, 3, "error", r#"#version 330 core
#ifndef QUALITY
#error QUALITY must be defined // <-
#endif
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0);
}
"#),
        case("endif_without_if", F, 6, "endif", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0);
}
#endif // <-
"#),
        case("macro_with_wrong_argument_count", F, 5, "argument", r#"#version 330 core
#define SQUARE(x) ((x) * (x))
out vec4 fragColor;
void main() {
    fragColor = vec4(SQUARE(0.5, 2.0)); // <-
}
"#),
        case("no_such_glsl_version", F, 1, "version", r#"#version 340 core // <-
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0);
}
"#),
        case("missing_version", F, 1, "version", r#"out vec4 fragColor; // <-
void main() {
    fragColor = vec4(1.0);
}
"#),
        case("version_not_first", F, 2, "version", r#"uniform float k;
#version 330 core // <-
out vec4 fragColor;
void main() {
    fragColor = vec4(k);
}
"#),
        // ---- includes ----
        case("include_of_missing_file", F, 2, "lighting.glsl", r#"#version 330 core
#include "include/lighting.glsl" // <-
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0);
}
"#),
        case("include_without_quotes", F, 2, "malformed #include", r#"#version 330 core
#include include/util.glsl // <-
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0);
}
"#).with_file("include/util.glsl", "float util() { return 1.0; }\n"),
        case("include_cycle", F, 1, "include cycle", r#"#version 330 core
#include "b.glsl"
out vec4 fragColor;
void main() {
    fragColor = vec4(b());
}
"#).with_file("a.glsl", "#include \"b.glsl\" // <-\nfloat a() { return 1.0; }\n")
            .with_file("b.glsl", "#include \"a.glsl\"\nfloat b() { return a(); }\n")
            .error_in("a.glsl"),
        case("undeclared_name_in_include", F, 3, "gama", r#"#version 330 core
#include "include/color.glsl"
out vec4 fragColor;
void main() {
    fragColor = vec4(encode(vec3(0.5)), 1.0);
}
"#).with_file("include/color.glsl", r#"#pragma once
vec3 encode(vec3 c) {
    return pow(c, vec3(1.0 / gama)); // <-
}
"#).error_in("include/color.glsl"),
        case("extra_parenthesis_in_include", F, 3, "`;`", r#"#version 330 core
#include "include/brdf.glsl"
out vec4 fragColor;
void main() {
    fragColor = vec4(lambert(0.5));
}
"#).with_file("include/brdf.glsl", r#"#pragma once
float lambert(float nDotL) {
    float k = max(nDotL, 0.0)); // <-
    return k;
}
"#).error_in("include/brdf.glsl"),
        case("type_error_in_nested_include", F, 3, "xyzw", r#"#version 330 core
#include "include/outer.glsl"
out vec4 fragColor;
void main() {
    fragColor = vec4(outer(), 1.0);
}
"#).with_file("include/outer.glsl", r#"#include "inner.glsl"
vec3 outer() { return inner(); }
"#).with_file("include/inner.glsl", r#"vec3 inner() {
    float x = 0.5;
    return x.xyzw; // <-
}
"#).error_in("include/inner.glsl"),
        case("error_after_include_maps_to_root", F, 6, "roughnes", r#"#version 330 core
#include "include/util.glsl"
uniform float roughness;
out vec4 fragColor;
void main() {
    fragColor = vec4(util(roughnes)); // <-
}
"#).with_file("include/util.glsl", r#"#pragma once
float util(float x) {
    return x * x;
}
"#),
        case("wrong_call_to_included_function", F, 5, "util", r#"#version 330 core
#include "include/util.glsl"
out vec4 fragColor;
void main() {
    fragColor = vec4(util(vec2(1.0))); // <-
}
"#).with_file("include/util.glsl", r#"#pragma once
float util(float x) {
    return x * x;
}
"#),
        // ---- more realistic slips ----
        case("texture_rgb_into_vec4", F, 6, "cannot assign", r#"#version 330 core
uniform sampler2D albedoMap;
in vec2 uv;
out vec4 fragColor;
void main() {
    fragColor = texture(albedoMap, uv).rgb; // <-
}
"#),
        case("texelFetch_with_float_coordinates", F, 6, "texelfetch", r#"#version 330 core
uniform sampler2D albedoMap;
in vec2 uv;
out vec4 fragColor;
void main() {
    fragColor = texelFetch(albedoMap, uv, 0); // <-
}
"#),
        case("textureSize_without_lod", F, 5, "texturesize", r#"#version 330 core
uniform sampler2D albedoMap;
out vec4 fragColor;
void main() {
    vec2 size = vec2(textureSize(albedoMap)); // <-
    fragColor = vec4(size, 0.0, 1.0);
}
"#),
        case("shadow_lookup_with_vec2", F, 6, "texture", r#"#version 330 core
uniform sampler2DShadow shadowMap;
in vec4 lightSpacePos;
out vec4 fragColor;
void main() {
    float lit = texture(shadowMap, lightSpacePos.xy); // <-
    fragColor = vec4(lit);
}
"#),
        case("void_result_used", F, 5, "void", r#"#version 330 core
out vec4 fragColor;
void shade() { }
void main() {
    float x = shade(); // <-
    fragColor = vec4(x);
}
"#),
        case("swizzle_with_repeat_as_target", F, 5, "duplicate", r#"#version 330 core
out vec4 fragColor;
void main() {
    vec3 c = vec3(0.0);
    c.xx = vec2(1.0); // <-
    fragColor = vec4(c, 1.0);
}
"#),
        case("struct_defined_twice", F, 5, "light", r#"#version 330 core
struct Light { vec3 color; };
out vec4 fragColor;
float unused;
struct Light { vec3 color; float range; }; // <-
void main() {
    fragColor = vec4(1.0);
}
"#),
        case("output_declared_twice", F, 3, "fragcolor", r#"#version 330 core
out vec4 fragColor;
out vec4 fragColor; // <-
void main() {
    fragColor = vec4(1.0);
}
"#),
        case("scalar_constructor_with_two_arguments", F, 4, "too many", r#"#version 330 core
out vec4 fragColor;
void main() {
    int i = int(1.0, 2.0); // <-
    fragColor = vec4(float(i));
}
"#),
        case("mat2_constructor_with_three_floats", F, 4, "components", r#"#version 330 core
out vec4 fragColor;
void main() {
    mat2 m = mat2(1.0, 0.0, 1.0); // <-
    fragColor = vec4(m[0], m[1]);
}
"#),
        case("input_with_initialiser", F, 2, "initiali", r#"#version 330 core
in float fade = 1.0; // <-
out vec4 fragColor;
void main() {
    fragColor = vec4(fade);
}
"#),
        case("uniform_vec3_initialised_with_float", F, 2, "vec3", r#"#version 330 core
uniform vec3 tint = 1.0; // <-
out vec4 fragColor;
void main() {
    fragColor = vec4(tint, 1.0);
}
"#),
        case("array_length_without_parentheses", F, 5, "length", r#"#version 330 core
uniform float weights[4];
out vec4 fragColor;
void main() {
    int n = weights.length; // <-
    fragColor = vec4(float(n));
}
"#),
        case("increment_of_bool", F, 5, "bool", r#"#version 330 core
out vec4 fragColor;
void main() {
    bool on = false;
    on++; // <-
    fragColor = vec4(on ? 1.0 : 0.0);
}
"#),
        case("integer_literal_too_large", F, 4, "32 bits", r#"#version 330 core
out vec4 fragColor;
void main() {
    int big = 4294967296; // <-
    fragColor = vec4(float(big));
}
"#),
        case("bad_octal_literal", F, 4, "literal", r#"#version 330 core
out vec4 fragColor;
void main() {
    int i = 09; // <-
    fragColor = vec4(float(i));
}
"#),
        case("exponent_without_digits", F, 4, "float", r#"#version 330 core
out vec4 fragColor;
void main() {
    float x = 1e; // <-
    fragColor = vec4(x);
}
"#),
        case("matrix_element_past_the_end", F, 5, "bounds", r#"#version 330 core
uniform mat4 m;
out vec4 fragColor;
void main() {
    fragColor = vec4(m[0][4]); // <-
}
"#),
        case("gl_Vertex_in_core_profile", V, 3, "gl_vertex", r#"#version 330 core
void main() {
    gl_Position = gl_Vertex; // <-
}
"#),
        case("ftransform_in_core_profile", V, 3, "ftransform", r#"#version 330 core
void main() {
    gl_Position = ftransform(); // <-
}
"#),
        case("vertex_input_bool", V, 2, "bool", r#"#version 330 core
in bool visible; // <-
void main() {
    gl_Position = vec4(visible ? 1.0 : 0.0);
}
"#),
        case("bool_vertex_output", V, 3, "bool", r#"#version 330 core
layout(location = 0) in vec3 position;
out bool visible; // <-
void main() {
    visible = position.x > 0.0;
    gl_Position = vec4(position, 1.0);
}
"#),
        case("flat_on_vertex_input", V, 2, "flat", r#"#version 330 core
layout(location = 0) flat in vec3 position; // <-
void main() {
    gl_Position = vec4(position, 1.0);
}
"#),
        case("initializer_list_without_420pack", F, 4, "initializer lists", r#"#version 330 core
in vec2 uv;
out vec4 fragColor;
const float weights[2] = { 0.25, 0.75 }; // <-
void main() {
    fragColor = vec4(uv * weights[0], 0.0, 1.0);
}
"#),
        case("scalar_swizzle_without_420pack", F, 5, "swizzling a 'float'", r#"#version 330 core
in vec2 uv;
out vec4 fragColor;
void main() {
    vec3 g = uv.x.xxx; // <-
    fragColor = vec4(g, 1.0);
}
"#),
        case("vector_length_without_420pack", F, 5, "`.length()` of a 'vec2'", r#"#version 330 core
in vec2 uv;
out vec4 fragColor;
void main() {
    float n = float(uv.length()); // <-
    fragColor = vec4(uv, n, 1.0);
}
"#),
        case("initializer_list_of_the_wrong_size", F, 6, "needs 2 elements, got 3", r#"#version 330 core
#extension GL_ARB_shading_language_420pack : require
in vec2 uv;
out vec4 fragColor;
void main() {
    vec2 v = { 1.0, 2.0, 3.0 }; // <-
    fragColor = vec4(uv * v, 0.0, 1.0);
}
"#),
        case("storage_qualifier_given_twice", V, 2, "given twice", r#"#version 330 core
in in vec3 position; // <-
void main() {
    gl_Position = vec4(position, 1.0);
}
"#),
        case("in_and_out_on_one_varying", V, 3, "cannot qualify the same declaration", r#"#version 330 core
in vec3 position;
in out vec2 uv; // <-
void main() {
    gl_Position = vec4(position, 1.0);
}
"#),
        case("two_layouts_without_420pack", V, 2, "second `layout", r#"#version 330 core
layout(location = 0) layout(location = 1) in vec3 position; // <-
void main() {
    gl_Position = vec4(position, 1.0);
}
"#),
        case("constructor_style_member_in_an_output_block", V, 4, "expected `;`", r#"#version 330 core
in vec3 position;
out Block {
    vec4 tint(1.0, 0.0, 0.0, 1.0); // <-
} vs_out;
void main() {
    vs_out.tint = vec4(1.0);
    gl_Position = vec4(position, 1.0);
}
"#),
        case("clip_distance_without_size_indexed_by_a_variable", V, 5, "gl_clipdistance", r#"#version 330 core
in vec3 position;
uniform int plane;
void main() {
    gl_ClipDistance[plane] = dot(position, vec3(1.0)); // <-
    gl_Position = vec4(position, 1.0);
}
"#),
        case("precision_statement_without_semicolon", F, 2, "missing semicolon", r#"#version 330 core
precision highp float // <-
uniform vec4 tint;
out vec4 fragColor;
void main() {
    fragColor = tint;
}
"#)
            // Mesa reports the `uniform` that follows.
            .driver_line(3),
        case("per_vertex_member_without_semicolon", V, 5, "missing semicolon", r#"#version 330 core
in vec3 position;
out gl_PerVertex
{
    vec4 gl_Position // <-
};
void main() {
    gl_Position = vec4(position, 1.0);
}
"#)
            // Mesa reports the `}` that follows.
            .driver_line(6),
        case("default_block_layout_without_semicolon", F, 2, "cannot qualify the same declaration", r#"#version 330 core
layout(std140) uniform // <-
layout(location = 0) out vec4 fragColor;
void main() {
    fragColor = vec4(1.0);
}
"#),
        case("initializer_on_the_next_line_of_the_wrong_size", V, 4, "cannot initialize 'vec2 world'", r#"#version 330 core
in vec3 position;
void main() {
    vec2 world = // <-
        vec4(position, 1.0);
    gl_Position = vec4(world, 0.0, 1.0);
}
"#),
        case("misspelt_type_in_a_local_declaration", F, 5, "did you mean 'vec3'", r#"#version 330 core
in vec2 uv;
out vec4 fragColor;
void main() {
    vex3 n = vec3(uv, 1.0); // <-
    fragColor = vec4(n, 1.0);
}
"#),
        case("unknown_type_made_by_token_pasting", F, 5, "unknown type 'lihgt'", r#"#version 330 core
struct Light { vec3 color; };
#define TYPE(a, b) a ## b
out vec4 fragColor;
uniform TYPE(li, hgt) sun; // <-
void main() {
    fragColor = vec4(1.0);
}
"#),
        case("attribute_in_fragment_shader", F, 2, "attribute", r#"#version 330 core
attribute vec2 uv; // <-
out vec4 fragColor;
void main() {
    fragColor = vec4(uv, 0.0, 1.0);
}
"#),
        case("if_without_endif", F, 2, "without a matching #endif", r#"#version 330 core
#ifdef FANCY // <-
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0);
}
"#),
        case("missing_file_in_nested_include", F, 2, "missing.glsl", r#"#version 330 core
#include "include/outer.glsl"
out vec4 fragColor;
void main() {
    fragColor = vec4(1.0);
}
"#).with_file("include/outer.glsl", "float outer() { return 1.0; }\n#include \"missing.glsl\" // <-\n")
            .error_in("include/outer.glsl"),
        case("include_without_pragma_once_twice", F, 1, "already defined", r#"#version 330 core
#include "include/util.glsl"
#include "include/util.glsl"
out vec4 fragColor;
void main() {
    fragColor = vec4(util(0.5));
}
"#).with_file("include/util.glsl", "float util(float x) { return x * x; } // <-\n")
            .error_in("include/util.glsl"),
        // ---- built-ins of later versions (naga knows them) ----
        case("packing_function_before_400", F, 4, "needs glsl 4.00", r#"#version 330 core
out vec4 fragColor;
void main() {
    uint bits = packUnorm2x16(vec2(0.5)); // <-
    fragColor = vec4(float(bits));
}
"#),
        case("texture_gather_before_400", F, 5, "needs glsl 4.00", r#"#version 330 core
uniform sampler2D tex;
in vec2 uv;
out vec4 fragColor;
void main() { fragColor = textureGather(tex, uv); } // <-
"#),
        // ---- constructors ----
        case("vector_from_a_shorter_vector", F, 4, "needs 4 components, got 3", r#"#version 330 core
out vec4 fragColor;
void main() {
    fragColor = vec4(vec3(1.0)); // <-
}
"#),
        case("prototype_qualifiers_differ", F, 3, "qualified otherwise than in its prototype", r#"#version 330 core
float scale(float x);
float scale(const in float x) { return 2.0 * x; } // <-
out vec4 fragColor;
void main() { fragColor = vec4(scale(0.5)); }
"#),
    ]
}

/// The first error among a report's diagnostics, optionally from one judge only.
fn first_error(report: &FileReport, driver: bool) -> Option<&Diagnostic> {
    report
        .diagnostics
        .iter()
        .find(|d| d.is_error() && ((d.origin == Origin::Driver) == driver))
}

fn describe(report: &FileReport) -> String {
    let mut out = format!(
        "verdict {}, naga {}, driver_ok {:?}",
        report.verdict.as_str(),
        report.naga_verdict.as_str(),
        report.driver_ok
    );
    for d in &report.diagnostics {
        let _ = write!(out, "\n      [{}] {d}", d.origin.as_str());
    }
    out
}

/// Why the naga path got a case wrong, or `None` when it got it right.
fn naga_problem(c: &Case, report: &FileReport) -> Option<String> {
    if report.verdict != Verdict::Error {
        return Some(format!("not rejected ({})", describe(report)));
    }
    let Some(d) = first_error(report, false) else {
        return Some(format!("no error diagnostic ({})", describe(report)));
    };
    let Some(loc) = &d.location else {
        return Some(format!("first error has no location: {d}"));
    };
    let mut problems = Vec::new();
    if loc.file != c.expected_file() || loc.line != c.line {
        problems.push(format!(
            "first error at {}:{}, expected {}:{}",
            loc.file.display(),
            loc.line,
            c.expected_file().display(),
            c.line
        ));
    }
    if !d.message.to_lowercase().contains(c.fragment) {
        problems.push(format!("message lacks {:?}", c.fragment));
    }
    if problems.is_empty() {
        None
    } else {
        Some(format!("{} ({})", problems.join("; "), describe(report)))
    }
}

#[cfg(feature = "gl")]
/// Why Mesa's judgement of a case differs from the table, or `None`.
fn driver_problem(c: &Case, naga: &FileReport, report: &FileReport) -> Option<String> {
    if first_error(naga, false).is_some_and(|d| d.origin == Origin::Include) {
        // Expansion failed: no judge ever saw the text.
        return (report.driver_ok.is_some() || report.verdict != Verdict::Error).then(|| {
            format!(
                "include failure should stop before the driver ({})",
                describe(report)
            )
        });
    }
    if report.driver_ok != Some(false) {
        return Some(format!("Mesa did not reject it ({})", describe(report)));
    }
    let Some(d) = first_error(report, true) else {
        return Some(format!("no driver error ({})", describe(report)));
    };
    let line = c.driver_line.unwrap_or(c.line);
    match &d.location {
        Some(loc) if loc.file == c.expected_file() && loc.line == line => None,
        Some(loc) => Some(format!(
            "Mesa's first error at {}:{}, expected {}:{line}: {}",
            loc.file.display(),
            loc.line,
            c.expected_file().display(),
            d.message
        )),
        None => Some(format!("Mesa's first error has no line: {}", d.message)),
    }
}

/// Runs every case with `judge` and asserts them all at once. With
/// `skip_gaps`, cases with a `known_gap` are run and printed, not asserted.
fn run_table(what: &str, skip_gaps: bool, mut judge: impl FnMut(&Case) -> Option<String>) {
    let cases = cases();
    let mut failures = Vec::new();
    let mut gaps = Vec::new();
    let mut passed = 0;
    for c in &cases {
        let problem = judge(c);
        match (c.known_gap.filter(|_| skip_gaps), problem) {
            (None, None) => passed += 1,
            (None, Some(p)) => failures.push(format!("  {}: {p}", c.name)),
            (Some(why), Some(p)) => gaps.push(format!("  {} [known gap: {why}]: {p}", c.name)),
            (Some(why), None) => gaps.push(format!(
                "  {} [known gap: {why}]: now passes; drop its known_gap",
                c.name
            )),
        }
    }
    println!("{what}: {passed} of {} cases pass", cases.len());
    if !gaps.is_empty() {
        println!("{what}: known gaps (not asserted):\n{}", gaps.join("\n"));
    }
    assert!(
        failures.is_empty(),
        "{what}: {} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

#[cfg(feature = "gl")]
/// Mesa's on-disk shader cache would hide compile work and write outside the
/// build tree; turn it off before this process makes any GL call.
fn disable_mesa_cache() {
    static ENV: std::sync::Once = std::sync::Once::new();
    ENV.call_once(|| {
        // SAFETY: runs once, and every test that makes GL or EGL calls (the
        // only code here that reads the environment outside std, whose own
        // reads take std's environment lock) waits on this `Once` first.
        unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    });
}

#[test]
fn table_is_sound() {
    let cases = cases();
    let mut names: Vec<&str> = cases.iter().map(|c| c.name).collect();
    names.sort_unstable();
    for pair in names.windows(2) {
        assert_ne!(pair[0], pair[1], "two cases share a name");
    }
    let active = cases.iter().filter(|c| c.known_gap.is_none()).count();
    assert!(active >= 60, "only {active} cases are asserted");
    let mut problems = Vec::new();
    for c in &cases {
        let marked: Vec<u32> = c
            .expected_text()
            .lines()
            .enumerate()
            .filter(|(_, l)| l.contains(MARK))
            .map(|(i, _)| i as u32 + 1)
            .collect();
        if marked != [c.line] {
            problems.push(format!(
                "  {}: expected line {}, marker on {marked:?}",
                c.name, c.line
            ));
        }
        if c.fragment != c.fragment.to_lowercase() {
            problems.push(format!("  {}: fragment must be lowercase", c.name));
        }
    }
    assert!(
        problems.is_empty(),
        "table errors:\n{}",
        problems.join("\n")
    );
}

#[test]
fn naga_path_rejects_each_case_at_its_line() {
    let mut checker = Checker::new(false);
    run_table("naga path", true, |c| {
        naga_problem(c, &c.check(&mut checker))
    });
}

#[test]
#[cfg(feature = "gl")]
fn mesa_rejects_each_case_at_the_same_line() {
    disable_mesa_cache();
    let mut naga = Checker::new(false);
    let mut gl = Checker::new(true);
    run_table("mesa", false, |c| {
        let report = c.check(&mut gl);
        driver_problem(c, &c.check(&mut naga), &report)
    });
}

/// Prints what each judge says about every case, for writing the table:
/// `cargo test --test broken_shaders dump_table -- --ignored --nocapture`.
#[test]
#[ignore = "prints the table's verdicts; run by hand"]
#[cfg(feature = "gl")]
fn dump_table() {
    disable_mesa_cache();
    let mut naga = Checker::new(false);
    let mut gl = Checker::new(true);
    for c in cases() {
        let n = c.check(&mut naga);
        let g = c.check(&mut gl);
        let show = |d: Option<&Diagnostic>| {
            d.map_or("-".to_string(), |d| format!("[{}] {d}", d.origin.as_str()))
        };
        println!(
            "{} (line {}):\n  naga: {}\n  mesa: {}",
            c.name,
            c.line,
            show(first_error(&n, false)),
            show(first_error(&g, true))
        );
    }
}

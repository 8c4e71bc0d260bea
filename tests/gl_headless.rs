//! The GL layer against a real driver, through a headless EGL context.
//! Needs libEGL with a device platform (Mesa llvmpipe is enough; no display).

use std::sync::Once;

use shadelab::diag::Severity;
use shadelab::gl::{ActiveUniform, DriverMessage, compile_shader, link_program};
use shadelab::gl::{Shader, pass_through_vertex_for_geometry};
use shadelab::platform::headless::{HeadlessGl, Profile, for_glsl_version};
use shadelab::stage::Stage;

/// Every test calls this first, before any GL: Mesa's on-disk shader cache
/// would otherwise hide compile work and write outside the build tree.
fn headless(profile: Profile) -> HeadlessGl {
    static ENV: Once = Once::new();
    ENV.call_once(|| {
        // SAFETY: runs once, before this process makes any GL or EGL call;
        // the other test threads are blocked on the `Once` meanwhile.
        unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    });
    HeadlessGl::new(profile).unwrap_or_else(|e| panic!("no headless {profile} context: {e}"))
}

fn is_mesa(gl: &HeadlessGl) -> bool {
    gl.version().contains("Mesa")
}

fn compile_ok(gl: &HeadlessGl, stage: Stage, source: &str) -> Shader {
    match compile_shader(gl.gl(), stage, source) {
        Ok(compiled) => compiled.shader,
        Err(messages) => panic!("{stage} shader failed to compile: {messages:#?}\n{source}"),
    }
}

fn compile_err(gl: &HeadlessGl, stage: Stage, source: &str) -> Vec<DriverMessage> {
    match compile_shader(gl.gl(), stage, source) {
        Ok(compiled) => panic!("{stage} shader compiled, log {:?}\n{source}", compiled.log),
        Err(messages) => messages,
    }
}

fn first_error(messages: &[DriverMessage]) -> &DriverMessage {
    messages
        .iter()
        .find(|m| m.severity == Severity::Error)
        .unwrap_or_else(|| panic!("no Error among {messages:#?}"))
}

const VERTEX_330: &str = "#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 mvp;
uniform float w[3];
out vec2 uv;
void main() {
    uv = position.xy * w[0] + vec2(w[1], w[2]);
    gl_Position = mvp * vec4(position, 1.0);
}
";

const FRAGMENT_330: &str = "#version 330 core
in vec2 uv;
uniform sampler2D tex;
uniform sampler2DShadow shadow;
uniform samplerCube sky;
uniform isampler2D ids;
uniform vec3 tint;
uniform uvec2 frame;
uniform bool enabled;
layout(std140) uniform Lights { vec4 light_color; };
out vec4 color;
void main() {
    vec4 c = texture(tex, uv) * texture(shadow, vec3(uv, 0.5));
    c += texture(sky, vec3(uv, 1.0)) + vec4(texture(ids, uv)) + light_color;
    c.rgb *= tint * float(frame.x + frame.y);
    color = enabled ? c : vec4(0.0);
}
";

fn find<'a>(uniforms: &'a [ActiveUniform], name: &str) -> &'a ActiveUniform {
    uniforms
        .iter()
        .find(|u| u.name == name)
        .unwrap_or_else(|| panic!("no active uniform {name} in {uniforms:#?}"))
}

#[test]
fn context_reports_driver_strings() {
    let core = headless(Profile::Core);
    assert_eq!(core.profile(), Profile::Core);
    assert!(!core.renderer().is_empty());
    let version = core.version();
    let major: u32 = version[..1]
        .parse()
        .expect("GL_VERSION starts with a digit");
    assert!(major >= 3, "{version}");
    if is_mesa(&core) {
        assert!(version.contains("Core Profile"), "{version}");
        let compat = headless(Profile::Compatibility);
        assert!(
            compat.version().contains("Compatibility Profile"),
            "{}",
            compat.version()
        );
    }
}

#[test]
fn good_pair_links_and_lists_uniforms() {
    let gl = headless(Profile::Core);
    let vs = compile_ok(&gl, Stage::Vertex, VERTEX_330);
    let fs = compile_ok(&gl, Stage::Fragment, FRAGMENT_330);
    assert_eq!(vs.stage(), Stage::Vertex);
    let linked = link_program(gl.gl(), &[&vs, &fs]).expect("good pair links");
    assert!(
        linked.log.iter().all(|m| m.severity != Severity::Error),
        "{:?}",
        linked.log
    );
    // The shaders were detached after linking, so the program outlives them.
    drop((vs, fs));

    let uniforms = linked.program.active_uniforms();
    let expect = [
        ("mvp", "mat4", 1),
        ("w", "float", 3),
        ("tex", "sampler2D", 1),
        ("shadow", "sampler2DShadow", 1),
        ("sky", "samplerCube", 1),
        ("ids", "isampler2D", 1),
        ("tint", "vec3", 1),
        ("frame", "uvec2", 1),
        ("enabled", "bool", 1),
        ("light_color", "vec4", 1),
    ];
    assert_eq!(uniforms.len(), expect.len(), "{uniforms:#?}");
    for (name, type_name, size) in expect {
        let u = find(&uniforms, name);
        assert_eq!(u.type_name, type_name, "{name}");
        assert_eq!(u.size, size, "{name}");
    }
    assert_eq!(find(&uniforms, "w").gl_type, glow::FLOAT);
    // Plain uniforms have a location; block members do not.
    for u in &uniforms {
        assert_eq!(u.location.is_some(), u.name != "light_color", "{u:?}");
    }
}

#[test]
fn broken_fragment_reports_error_on_its_line() {
    let gl = headless(Profile::Core);
    let source = "#version 330 core
out vec4 color;
void main() {
    vec4 c = vec4(1.0);
    color = c * undefined_thing;
}
";
    let messages = compile_err(&gl, Stage::Fragment, source);
    let error = first_error(&messages);
    assert_eq!(error.line, Some(5), "{messages:#?}");
    assert_eq!(error.source_string, 0);
    assert!(error.message.contains("undefined_thing"), "{error:?}");
    if is_mesa(&gl) {
        // Mesa alone prints a column: where the offending expression starts.
        assert!(error.column.is_some(), "{error:?}");
    }
}

#[test]
fn syntax_error_is_placed_too() {
    let gl = headless(Profile::Core);
    let source = "#version 330 core\nout vec4 color;\nvoid main() {\n    color = vec4(1.0)\n}\n";
    let messages = compile_err(&gl, Stage::Fragment, source);
    let line = first_error(&messages)
        .line
        .expect("a syntax error has a line");
    // Drivers blame the line of the missing `;` or the token after it.
    assert!(line == 4 || line == 5, "{messages:#?}");
}

#[test]
fn warnings_come_back_with_a_successful_compile() {
    let gl = headless(Profile::Core);
    if !is_mesa(&gl) {
        return; // Which warnings a driver prints is its own business.
    }
    let source = "#version 330 core\nout vec4 c;\nvoid main() { float x; c = vec4(x); }\n";
    let compiled = compile_shader(gl.gl(), Stage::Fragment, source).expect("compiles");
    assert_eq!(compiled.log.len(), 1, "{:?}", compiled.log);
    assert_eq!(compiled.log[0].severity, Severity::Warning);
    assert_eq!(compiled.log[0].line, Some(3));
    assert!(compiled.log[0].message.contains("uninitialized"));
}

#[test]
fn link_error_is_an_error() {
    let gl = headless(Profile::Core);
    let vs = compile_ok(
        &gl,
        Stage::Vertex,
        "#version 330 core\nout vec2 shared_v;\nvoid main() { shared_v = vec2(1.0); gl_Position = vec4(0.0); }\n",
    );
    let fs = compile_ok(
        &gl,
        Stage::Fragment,
        "#version 330 core\nin vec3 shared_v;\nout vec4 c;\nvoid main() { c = vec4(shared_v, 1.0); }\n",
    );
    let messages = link_program(gl.gl(), &[&vs, &fs]).expect_err("vec2 out, vec3 in");
    let error = first_error(&messages);
    assert!(error.message.contains("shared_v"), "{messages:#?}");
    assert_eq!(error.line, None, "link errors have no source line");
}

#[test]
fn link_warning_comes_back_once() {
    let gl = headless(Profile::Core);
    if !is_mesa(&gl) {
        return;
    }
    let vs = compile_ok(
        &gl,
        Stage::Vertex,
        "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n",
    );
    let fs = compile_ok(
        &gl,
        Stage::Fragment,
        "#version 330 core\nin vec3 never_written;\nout vec4 c;\nvoid main() { c = vec4(never_written, 1.0); }\n",
    );
    // Mesa links this with a warning it prints three times, each followed by a
    // stray `.`; the parser keeps one clean copy.
    let linked = link_program(gl.gl(), &[&vs, &fs]).expect("only a warning");
    assert_eq!(linked.log.len(), 1, "{:?}", linked.log);
    assert_eq!(linked.log[0].severity, Severity::Warning);
    assert!(
        linked.log[0]
            .message
            .starts_with("fragment shader varying never_written")
    );
}

#[test]
fn geometry_shader_links_behind_the_pass_through_vertex() {
    let gl = headless(Profile::Core);
    let vs = compile_ok(&gl, Stage::Vertex, pass_through_vertex_for_geometry());
    let gs = compile_ok(
        &gl,
        Stage::Geometry,
        "#version 330 core
layout(triangles) in;
layout(line_strip, max_vertices = 4) out;
uniform float offset;
void main() {
    for (int i = 0; i < 3; i++) {
        gl_Position = gl_in[i].gl_Position + vec4(offset);
        EmitVertex();
    }
    EndPrimitive();
}
",
    );
    assert_eq!(gs.stage(), Stage::Geometry);
    let linked = link_program(gl.gl(), &[&vs, &gs]).expect("vertex + geometry links");
    let uniforms = linked.program.active_uniforms();
    assert_eq!(uniforms.len(), 1);
    assert_eq!(uniforms[0].name, "offset");
    assert_eq!(uniforms[0].type_name, "float");

    // A geometry-only error is reported as a geometry compile failure.
    let messages = compile_err(
        &gl,
        Stage::Geometry,
        "#version 330 core\nlayout(points) in;\nlayout(points, max_vertices = 1) out;\nvoid main() { EmitVertex(nope); }\n",
    );
    assert_eq!(first_error(&messages).line, Some(4), "{messages:#?}");
}

#[test]
fn compatibility_context_compiles_and_links_glsl_130() {
    let gl = headless(for_glsl_version(130, false));
    assert_eq!(gl.profile(), Profile::Compatibility);
    let vs = compile_ok(
        &gl,
        Stage::Vertex,
        "#version 130\nout vec4 tint;\nvoid main() {\n    tint = gl_Color;\n    gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;\n}\n",
    );
    let fs = compile_ok(
        &gl,
        Stage::Fragment,
        "#version 130\nin vec4 tint;\nuniform vec4 scale;\nvoid main() { gl_FragColor = tint * scale; }\n",
    );
    let linked = link_program(gl.gl(), &[&vs, &fs]).expect("GLSL 1.30 pair links");
    let uniforms = linked.program.active_uniforms();
    let scale = find(&uniforms, "scale");
    assert_eq!(scale.type_name, "vec4");
    assert!(scale.location.is_some());
}

/// Pins what the module docs of `platform::headless` say about Mesa.
#[test]
fn mesa_profile_observations() {
    let core = headless(Profile::Core);
    if !is_mesa(&core) {
        return;
    }
    let compat = headless(Profile::Compatibility);
    let frag_130 = "#version 130\nout vec4 c;\nvoid main() { c = gl_ModelViewMatrix[0]; }\n";
    let frag_140 = "#version 140\nout vec4 c;\nvoid main() { c = gl_ModelViewMatrix[0]; }\n";
    let frag_140_plain = "#version 140\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n";
    let frag_330_compat = "#version 330 compatibility\nvoid main() { gl_FragColor = vec4(1.0); }\n";
    let frag_330_removed =
        "#version 330 core\nout vec4 c;\nvoid main() { c = gl_ModelViewMatrix[0]; }\n";
    let frag_330 = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n";

    // Making `compat` left `core` not current; switch back before using it.
    core.make_current().expect("core current again");
    // Core takes 1.30 (compatibility built-ins and all) and plain 1.40 ...
    compile_ok(&core, Stage::Fragment, frag_130);
    compile_ok(&core, Stage::Fragment, frag_140_plain);
    // ... but not 1.40's removed built-ins, nor any `compatibility` source.
    assert_eq!(
        first_error(&compile_err(&core, Stage::Fragment, frag_140)).line,
        Some(3)
    );
    let e = compile_err(&core, Stage::Fragment, frag_330_compat);
    assert_eq!(first_error(&e).line, Some(1));
    assert!(
        first_error(&e).message.contains("compatibility profile"),
        "{e:?}"
    );

    // Compatibility takes all of those, including 1.40 with the old built-ins ...
    compat.make_current().expect("compat current again");
    compile_ok(&compat, Stage::Fragment, frag_130);
    compile_ok(&compat, Stage::Fragment, frag_140);
    compile_ok(&compat, Stage::Fragment, frag_330_compat);
    compile_ok(&compat, Stage::Fragment, frag_330);
    // ... and still holds a `core` source to the core language.
    let e = compile_err(&compat, Stage::Fragment, frag_330_removed);
    assert_eq!(first_error(&e).line, Some(3), "{e:?}");
    assert!(
        first_error(&e).message.contains("gl_ModelViewMatrix"),
        "{e:?}"
    );
}

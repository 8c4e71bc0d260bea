//! The GL object wrappers (buffers, vertex arrays, textures, framebuffers,
//! timer queries, the state cache) against a real driver, headless: draw into
//! offscreen framebuffers and check the pixels that come back.

use std::rc::Rc;
use std::sync::Once;

use glow::HasContext;
use shadelab::gl::{
    AttributeKind, Buffer, BufferKind, Filter, Framebuffer, GlError, IndexType, Program,
    StateCache, Texture, TextureData, TextureFormat, TextureOptions, TimerQuery, Usage,
    VertexArray, VertexFormat, Wrap, as_bytes, compile_shader, link_program,
};
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::stage::Stage;

const SIZE: u32 = 64;

/// Every test calls this first, before any GL.
fn headless() -> HeadlessGl {
    static ENV: Once = Once::new();
    ENV.call_once(|| {
        // SAFETY: runs once, before this process makes any GL or EGL call;
        // the other test threads are blocked on the `Once` meanwhile.
        unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    });
    HeadlessGl::new(Profile::Core).unwrap_or_else(|e| panic!("no headless core context: {e}"))
}

fn program(gl: &Rc<glow::Context>, vertex: &str, fragment: &str) -> Program {
    let compile = |stage, source| match compile_shader(gl, stage, source) {
        Ok(compiled) => compiled.shader,
        Err(messages) => panic!("{stage} shader failed: {messages:#?}\n{source}"),
    };
    let vs = compile(Stage::Vertex, vertex);
    let fs = compile(Stage::Fragment, fragment);
    match link_program(gl, &[&vs, &fs]) {
        Ok(linked) => linked.program,
        Err(messages) => panic!("link failed: {messages:#?}"),
    }
}

fn uniform_location(program: &Program, name: &str) -> glow::UniformLocation {
    program
        .active_uniforms()
        .into_iter()
        .find(|u| u.name == name)
        .and_then(|u| u.location)
        .unwrap_or_else(|| panic!("no active uniform {name}"))
}

fn no_gl_error(gl: &glow::Context) {
    // SAFETY: the test's context is current.
    let code = unsafe { gl.get_error() };
    assert_eq!(code, glow::NO_ERROR, "GL error 0x{code:04X}");
}

fn binding(gl: &glow::Context, pname: u32) -> u32 {
    // SAFETY: the test's context is current; a plain state query.
    unsafe { gl.get_parameter_i32(pname) as u32 }
}

/// Bind `fb` for drawing with a viewport covering it.
fn target(state: &mut StateCache, fb: &Framebuffer) {
    state.bind_framebuffer(Some(fb));
    state.viewport(0, 0, fb.width() as i32, fb.height() as i32);
}

fn pixel(bottom_up: &[u8], x: u32, y: u32) -> [u8; 4] {
    let i = ((y * SIZE + x) * 4) as usize;
    bottom_up[i..i + 4].try_into().unwrap()
}

/// Vertex shader for a full-screen triangle with no vertex attributes.
const FULLSCREEN_VS: &str = "#version 330 core
out vec2 uv;
void main() {
    vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    uv = p * 0.5 + 0.5;
    gl_Position = vec4(p, 0.0, 1.0);
}
";

/// A full-screen triangle: no attributes, three vertices from `gl_VertexID`.
fn fullscreen(gl: &Rc<glow::Context>) -> VertexArray {
    let empty = Buffer::new(gl, BufferKind::Vertex, Usage::Static, &[]).unwrap();
    VertexArray::new(gl, empty, None, &VertexFormat::new(), 3).unwrap()
}

const MESH_VS: &str = "#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 tangent;
layout(location = 3) in vec3 bitangent;
layout(location = 4) in vec2 uv;
out vec4 v_color;
void main() {
    v_color = vec4(normal.x, tangent.y, bitangent.z, uv.x);
    gl_Position = vec4(position, 1.0);
}
";

const COLOR_FS: &str = "#version 330 core
in vec4 v_color;
out vec4 color;
void main() {
    color = v_color;
}
";

/// Which side of the triangle's edges the centre of pixel (x, y) lies on:
/// `Some(true)` more than a pixel inside, `Some(false)` more than a pixel
/// outside, `None` near an edge (left to the rasteriser's tie rules).
fn coverage(triangle: [[f32; 2]; 3], x: u32, y: u32) -> Option<bool> {
    let to_px = |p: [f32; 2]| {
        [
            (p[0] + 1.0) * 0.5 * SIZE as f32,
            (p[1] + 1.0) * 0.5 * SIZE as f32,
        ]
    };
    let [a, b, c] = triangle.map(to_px);
    let p = [x as f32 + 0.5, y as f32 + 0.5];
    // Signed distance (in pixels) of p from edge u->v; positive on the left,
    // which is inside for a counter-clockwise triangle.
    let distance = |u: [f32; 2], v: [f32; 2]| {
        let (ex, ey) = (v[0] - u[0], v[1] - u[1]);
        (ex * (p[1] - u[1]) - ey * (p[0] - u[0])) / (ex * ex + ey * ey).sqrt()
    };
    let d = [distance(a, b), distance(b, c), distance(c, a)];
    if d.iter().all(|&d| d > 1.0) {
        Some(true)
    } else if d.iter().any(|&d| d < -1.0) {
        Some(false)
    } else {
        None
    }
}

#[test]
fn triangle_with_the_mesh_layout_draws_exact_pixels() {
    let ctx = headless();
    let gl = ctx.gl();
    let mut state = StateCache::new(gl);
    let fb = Framebuffer::color_depth(gl, SIZE, SIZE, TextureFormat::Rgba8).unwrap();
    let program = program(gl, MESH_VS, COLOR_FS);

    let triangle = [[-0.5f32, -0.6], [0.7, -0.4], [0.1, 0.8]];
    let mut vertices = Vec::new();
    for [x, y] in triangle {
        vertices.extend_from_slice(&[x, y, 0.0]); // position
        vertices.extend_from_slice(&[0.2, 0.9, 0.9]); // normal: x used
        vertices.extend_from_slice(&[0.9, 0.4, 0.9]); // tangent: y used
        vertices.extend_from_slice(&[0.9, 0.9, 0.8]); // bitangent: z used
        vertices.extend_from_slice(&[0.6, 0.9]); // uv: x used
    }
    let format = VertexFormat::interleaved(&[(0, 3), (1, 3), (2, 3), (3, 3), (4, 2)]);
    assert_eq!(format.stride, 56);
    let buffer = Buffer::new(gl, BufferKind::Vertex, Usage::Static, as_bytes(&vertices)).unwrap();
    assert_eq!(buffer.len_bytes(), 3 * 56);
    let vao = VertexArray::new(gl, buffer, None, &format, 3).unwrap();
    assert_eq!(vao.index_count(), 0);

    target(&mut state, &fb);
    state.clear_color(0.0, 0.0, 0.0, 0.0);
    state.clear(true, true);
    state.use_program(Some(&program));
    vao.draw(&mut state);
    no_gl_error(gl);

    let pixels = fb.read_rgba8();
    assert_eq!(pixels.len(), (SIZE * SIZE * 4) as usize);
    let (mut inside, mut outside) = (0, 0);
    for y in 0..SIZE {
        for x in 0..SIZE {
            match coverage(triangle, x, y) {
                Some(true) => {
                    inside += 1;
                    assert_eq!(pixel(&pixels, x, y), [51, 102, 204, 153], "at ({x}, {y})");
                }
                Some(false) => {
                    outside += 1;
                    assert_eq!(pixel(&pixels, x, y), [0, 0, 0, 0], "at ({x}, {y})");
                }
                None => {}
            }
        }
    }
    assert!(
        inside > 300 && outside > 2000,
        "{inside} inside, {outside} outside"
    );

    // Top-down rows are the bottom-up rows reversed.
    let top_down = fb.read_rgba8_top_down();
    let row = (SIZE * 4) as usize;
    for y in 0..SIZE as usize {
        let flipped = SIZE as usize - 1 - y;
        assert_eq!(
            top_down[y * row..(y + 1) * row],
            pixels[flipped * row..(flipped + 1) * row]
        );
    }
}

const QUAD_VS: &str = "#version 330 core
layout(location = 0) in vec2 position;
layout(location = 1) in vec4 color;
out vec4 v_color;
void main() {
    v_color = color;
    gl_Position = vec4(position, 0.0, 1.0);
}
";

/// Four corners of an axis-aligned quad with one packed byte colour:
/// `vec2` position then four `U8Norm` bytes, 12 bytes a vertex.
fn quad_vertices(x0: f32, y0: f32, x1: f32, y1: f32, rgba: [u8; 4]) -> Vec<u8> {
    let mut bytes = Vec::new();
    for [x, y] in [[x0, y0], [x1, y0], [x1, y1], [x0, y1]] {
        bytes.extend_from_slice(as_bytes(&[x, y]));
        bytes.extend_from_slice(&rgba);
    }
    bytes
}

fn quad_format() -> VertexFormat {
    VertexFormat::new()
        .with_attribute(0, 2, AttributeKind::F32)
        .with_attribute(1, 4, AttributeKind::U8Norm)
}

fn quad(
    gl: &Rc<glow::Context>,
    corners: [f32; 4],
    rgba: [u8; 4],
    index_type: IndexType,
) -> VertexArray {
    let [x0, y0, x1, y1] = corners;
    let vertices = quad_vertices(x0, y0, x1, y1, rgba);
    let vertices = Buffer::new(gl, BufferKind::Vertex, Usage::Static, &vertices).unwrap();
    let indices = [0u32, 1, 2, 2, 3, 0];
    let index_bytes = match index_type {
        IndexType::U32 => as_bytes(&indices).to_vec(),
        IndexType::U16 => as_bytes(&indices.map(|i| i as u16)).to_vec(),
    };
    let indices = Buffer::new(gl, BufferKind::Index, Usage::Static, &index_bytes).unwrap();
    VertexArray::new(
        gl,
        vertices,
        Some((indices, index_type, 6)),
        &quad_format(),
        4,
    )
    .unwrap()
}

#[test]
fn indexed_quads_with_byte_colours_cover_exact_rectangles() {
    let ctx = headless();
    let gl = ctx.gl();
    let mut state = StateCache::new(gl);
    let fb = Framebuffer::color_depth(gl, SIZE, SIZE, TextureFormat::Rgba8).unwrap();
    let program = program(gl, QUAD_VS, COLOR_FS);
    assert_eq!(quad_format().stride, 12);

    // Pixel edges fall on the quads' edges: x -0.75..-0.25 is columns 8..24.
    let green = [0, 255, 0, 255];
    let other = [10, 128, 200, 77];
    let left = quad(gl, [-0.75, -0.5, -0.25, 0.5], green, IndexType::U32);
    let right = quad(gl, [0.25, -0.5, 0.75, 0.5], other, IndexType::U16);
    assert_eq!(left.index_count(), 6);
    assert_eq!(right.index_type(), Some(IndexType::U16));

    target(&mut state, &fb);
    state.clear_color(0.0, 0.0, 1.0, 1.0);
    state.clear(true, true);
    state.use_program(Some(&program));
    left.draw(&mut state);
    right.draw(&mut state);
    no_gl_error(gl);

    let pixels = fb.read_rgba8();
    for y in 0..SIZE {
        for x in 0..SIZE {
            let rows = (16..48).contains(&y);
            let expected = if rows && (8..24).contains(&x) {
                green
            } else if rows && (40..56).contains(&x) {
                other
            } else {
                [0, 0, 255, 255]
            };
            assert_eq!(pixel(&pixels, x, y), expected, "at ({x}, {y})");
        }
    }
}

const SAMPLE_FS: &str = "#version 330 core
uniform sampler2D tex;
in vec2 uv;
out vec4 color;
void main() {
    color = texture(tex, uv);
}
";

/// The sRGB transfer function's decode, to 8 bits.
fn srgb_to_linear_u8(encoded: u8) -> u8 {
    let c = f64::from(encoded) / 255.0;
    let linear = if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    };
    (linear * 255.0).round() as u8
}

fn close(actual: [u8; 4], expected: [u8; 4], tolerance: u8) -> bool {
    actual
        .iter()
        .zip(expected)
        .all(|(&a, e)| a.abs_diff(e) <= tolerance)
}

#[test]
fn srgb_textures_decode_when_sampled() {
    let ctx = headless();
    let gl = ctx.gl();
    let mut state = StateCache::new(gl);
    let fb = Framebuffer::color_depth(gl, SIZE, SIZE, TextureFormat::Rgba8).unwrap();
    let program = program(gl, FULLSCREEN_VS, SAMPLE_FS);
    let triangle = fullscreen(gl);

    let mut draw_with = |texture: &Texture| {
        target(&mut state, &fb);
        state.use_program(Some(&program));
        state.bind_texture(0, texture);
        triangle.draw(&mut state);
        no_gl_error(gl);
        fb.read_rgba8()
    };

    let rgba = [188, 64, 255, 128];
    let srgb = Texture::solid(gl, rgba, true).unwrap();
    assert_eq!(srgb.format(), TextureFormat::Rgba8Srgb);
    let linear = Texture::solid(gl, rgba, false).unwrap();

    // sRGB decodes colour, never alpha; 188 is about half intensity.
    let expected = [
        srgb_to_linear_u8(188),
        srgb_to_linear_u8(64),
        srgb_to_linear_u8(255),
        128,
    ];
    assert_eq!(expected[0], 128);
    let decoded = pixel(&draw_with(&srgb), 32, 32);
    assert!(
        close(decoded, expected, 1),
        "sRGB texel {rgba:?} sampled as {decoded:?}, expected {expected:?}"
    );
    assert_eq!(pixel(&draw_with(&linear), 32, 32), rgba);

    // A 2x2 RGB texture: 6-byte rows, which the default unpack alignment of
    // 4 would misread. Nearest sampling gives each quadrant one texel.
    let texels = [
        [255, 0, 0],
        [0, 255, 0], // bottom row
        [0, 0, 255],
        [255, 255, 0], // top row
    ];
    let options = TextureOptions {
        filter: Filter::Nearest,
        wrap: Wrap::ClampToEdge,
        ..TextureOptions::default()
    };
    let data: Vec<u8> = texels.concat();
    let rgb = Texture::new_2d(
        gl,
        2,
        2,
        TextureFormat::Rgb8,
        Some(TextureData::U8(&data)),
        options,
    )
    .unwrap();
    assert_eq!((rgb.width(), rgb.height()), (2, 2));
    let pixels = draw_with(&rgb);
    for (i, [r, g, b]) in texels.into_iter().enumerate() {
        let (x, y) = (8 + 32 * (i as u32 % 2), 8 + 32 * (i as u32 / 2));
        assert_eq!(pixel(&pixels, x, y), [r, g, b, 255], "texel {i}");
    }
}

const SHADOW_FS: &str = "#version 330 core
uniform sampler2DShadow shadow;
uniform float ref_depth;
in vec2 uv;
out vec4 color;
void main() {
    color = vec4(texture(shadow, vec3(uv, ref_depth)));
}
";

#[test]
fn depth_only_framebuffer_is_a_shadow_map() {
    let ctx = headless();
    let gl = ctx.gl();
    let mut state = StateCache::new(gl);
    let shadow = Framebuffer::depth_only(gl, SIZE, SIZE).unwrap();
    assert!(shadow.color_texture().is_none());
    assert_eq!(shadow.depth_texture().format(), TextureFormat::Depth32F);
    assert!(shadow.depth_texture().options().compare);

    // Depth pass: the left half at NDC z = 0 (depth 0.5), the rest cleared
    // to 1.0.
    let occluder = quad(gl, [-1.0, -1.0, 0.0, 1.0], [0; 4], IndexType::U16);
    let depth_program = program(gl, QUAD_VS, COLOR_FS);
    target(&mut state, &shadow);
    state.set_depth_write(false); // `clear` must switch it on for the clear
    state.set_depth_test(true);
    state.clear(false, true);
    state.set_depth_write(true);
    state.use_program(Some(&depth_program));
    occluder.draw(&mut state);
    no_gl_error(gl);

    let depth = shadow.read_depth_f32();
    assert_eq!(depth.len(), (SIZE * SIZE) as usize);
    assert_eq!(depth[(32 * SIZE + 8) as usize], 0.5);
    assert_eq!(depth[(32 * SIZE + 56) as usize], 1.0);

    // Lookup pass: compare each pixel's reference depth with the map.
    let fb = Framebuffer::color_depth(gl, SIZE, SIZE, TextureFormat::Rgba8).unwrap();
    let lookup = program(gl, FULLSCREEN_VS, SHADOW_FS);
    let ref_depth = uniform_location(&lookup, "ref_depth");
    let triangle = fullscreen(gl);
    let mut lit = |reference: f32| {
        target(&mut state, &fb);
        state.set_depth_test(false);
        state.use_program(Some(&lookup));
        // SAFETY: the context is current and `lookup` is the program in use.
        unsafe { gl.uniform_1_f32(Some(&ref_depth), reference) };
        state.bind_texture(0, shadow.depth_texture());
        triangle.draw(&mut state);
        no_gl_error(gl);
        let pixels = fb.read_rgba8();
        // Well inside each half, away from the filtered boundary.
        (pixel(&pixels, 8, 32)[0], pixel(&pixels, 56, 32)[0])
    };
    // LEQUAL: lit (1) where the reference is at or in front of the stored depth.
    assert_eq!(lit(0.25), (255, 255));
    assert_eq!(lit(0.75), (0, 255));
    assert_eq!(lit(0.5), (255, 255));
}

#[test]
fn float_targets_read_back_unclamped() {
    let ctx = headless();
    let gl = ctx.gl();
    let mut state = StateCache::new(gl);
    let fb = Framebuffer::color_depth(gl, SIZE, SIZE, TextureFormat::Rgba32F).unwrap();
    assert_eq!(fb.color_texture().unwrap().format(), TextureFormat::Rgba32F);
    target(&mut state, &fb);
    state.clear_color(0.25, 2.0, -1.0, 0.75);
    state.clear(true, true);
    let floats = fb.read_rgba_f32();
    assert_eq!(floats.len(), (SIZE * SIZE * 4) as usize);
    assert_eq!(floats[..4], [0.25, 2.0, -1.0, 0.75]);
    // As bytes: clamped to [0, 1] and scaled.
    assert_eq!(pixel(&fb.read_rgba8(), 5, 60), [64, 255, 0, 191]);
    no_gl_error(gl);
}

#[test]
fn state_cache_skips_redundant_calls() {
    let ctx = headless();
    let gl = ctx.gl();
    let mut state = StateCache::new(gl);
    let p1 = program(gl, QUAD_VS, COLOR_FS);
    let p2 = program(gl, FULLSCREEN_VS, SAMPLE_FS);
    let t1 = Texture::solid(gl, [1, 2, 3, 4], false).unwrap();
    let t2 = Texture::solid(gl, [5, 6, 7, 8], false).unwrap();

    state.use_program(Some(&p1));
    state.use_program(Some(&p1));
    assert_eq!(state.stats().program_switches, 1);
    assert_eq!(state.stats().skipped, 1);
    state.use_program(Some(&p2));
    assert_eq!(state.stats().program_switches, 2);
    assert_eq!(binding(gl, glow::CURRENT_PROGRAM), p2.raw().0.get());

    state.bind_texture(0, &t1);
    state.bind_texture(0, &t1);
    state.bind_texture(1, &t2);
    state.bind_texture(1, &t2);
    state.bind_texture(0, &t1); // still on unit 0: no unit switch either
    let stats = state.stats();
    assert_eq!(stats.texture_binds, 2);
    assert_eq!(stats.unit_switches, 2);
    assert_eq!(stats.skipped, 4);
    assert_eq!(binding(gl, glow::ACTIVE_TEXTURE), glow::TEXTURE1);
    assert_eq!(binding(gl, glow::TEXTURE_BINDING_2D), t2.raw().0.get());

    // Making objects leaves the bindings the cache knows about alone.
    let t3 = Texture::solid(gl, [0; 4], true).unwrap();
    let fb = Framebuffer::color_depth(gl, 8, 8, TextureFormat::Rgba8).unwrap();
    assert_eq!(binding(gl, glow::TEXTURE_BINDING_2D), t2.raw().0.get());
    state.bind_framebuffer(Some(&fb));
    state.bind_framebuffer(Some(&fb));
    let vao = fullscreen(gl);
    state.bind_vertex_array(Some(&vao));
    state.bind_vertex_array(Some(&vao));
    let _other_vao = fullscreen(gl);
    let _other_fb = Framebuffer::depth_only(gl, 8, 8).unwrap();
    assert_eq!(binding(gl, glow::VERTEX_ARRAY_BINDING), vao.raw().0.get());
    assert_eq!(
        binding(gl, glow::DRAW_FRAMEBUFFER_BINDING),
        fb.raw().0.get()
    );
    assert_eq!(
        binding(gl, glow::READ_FRAMEBUFFER_BINDING),
        fb.raw().0.get()
    );
    let _ = fb.read_rgba8();
    assert_eq!(
        binding(gl, glow::READ_FRAMEBUFFER_BINDING),
        fb.raw().0.get()
    );
    let stats = state.stats();
    assert_eq!((stats.fbo_binds, stats.vao_binds), (1, 1));
    assert_eq!(stats.skipped, 6);

    state.viewport(0, 0, 8, 8);
    state.viewport(0, 0, 8, 8);
    state.set_depth_test(true);
    state.set_depth_test(true);
    assert_eq!(state.stats().skipped, 8);

    // A new texture may get a dropped one's name; the cache must still bind it.
    let old_name = t2.raw();
    drop(t2);
    let t4 = Texture::solid(gl, [9; 4], false).unwrap();
    println!("name reused: {}", t4.raw() == old_name);
    state.bind_texture(1, &t4);
    assert_eq!(state.stats().texture_binds, 3);
    assert_eq!(binding(gl, glow::TEXTURE_BINDING_2D), t4.raw().0.get());
    drop(t3);

    // After foreign GL calls, `invalidate` makes the next call go through.
    state.reset_stats();
    // SAFETY: the context is current; stands in for egui touching GL.
    unsafe { gl.use_program(None) };
    state.invalidate();
    state.use_program(Some(&p2));
    assert_eq!(state.stats().program_switches, 1);
    assert_eq!(state.stats().skipped, 0);
    assert_eq!(binding(gl, glow::CURRENT_PROGRAM), p2.raw().0.get());
    no_gl_error(gl);
}

#[test]
fn invalid_arguments_are_errors_not_panics() {
    let ctx = headless();
    let gl = ctx.gl();
    let nearest = TextureOptions {
        filter: Filter::Nearest,
        ..TextureOptions::default()
    };
    let texture = |w, h, format, data| Texture::new_2d(gl, w, h, format, data, nearest);

    let short = texture(4, 4, TextureFormat::Rgba8, Some(TextureData::U8(&[0; 63])));
    match short {
        Err(GlError::DataSize {
            expected, actual, ..
        }) => assert_eq!((expected, actual), (64, 63)),
        other => panic!("expected a data-size error, got {other:?}"),
    }
    let floats = [0.0f32; 12];
    assert!(
        texture(
            2,
            2,
            TextureFormat::Rgba32F,
            Some(TextureData::F32(&floats))
        )
        .is_err()
    );
    assert!(texture(2, 2, TextureFormat::Rgb32F, Some(TextureData::F32(&floats))).is_ok());
    let bytes = TextureData::U8(&[0; 48]);
    assert!(texture(2, 2, TextureFormat::Rgb32F, Some(bytes)).is_err());
    assert!(texture(0, 2, TextureFormat::Rgba8, None).is_err());
    assert!(texture(1 << 20, 1, TextureFormat::Rgba8, None).is_err());
    let compare = TextureOptions {
        compare: true,
        ..nearest
    };
    assert!(Texture::new_2d(gl, 2, 2, TextureFormat::Rgba8, None, compare).is_err());
    assert!(Framebuffer::color_depth(gl, 4, 4, TextureFormat::Depth24).is_err());
    assert!(Framebuffer::color_depth(gl, 0, 4, TextureFormat::Rgba8).is_err());

    let buffer = Buffer::new(gl, BufferKind::Vertex, Usage::Dynamic, &[0; 16]).unwrap();
    assert!(buffer.update(8, &[1; 8]).is_ok());
    assert!(buffer.update(9, &[1; 8]).is_err());
    assert!(buffer.update(usize::MAX, &[1]).is_err());

    // Too few bytes for the vertex count; wrong kinds of buffer.
    let format = VertexFormat::interleaved(&[(0, 2)]);
    let make = |kind, bytes: &[u8]| Buffer::new(gl, kind, Usage::Static, bytes).unwrap();
    let short = make(BufferKind::Vertex, &[0; 23]);
    assert!(VertexArray::new(gl, short, None, &format, 3).is_err());
    let as_index = make(BufferKind::Index, &[0; 24]);
    assert!(VertexArray::new(gl, as_index, None, &format, 3).is_err());
    let indices = Some((make(BufferKind::Index, &[0; 10]), IndexType::U16, 6));
    assert!(VertexArray::new(gl, make(BufferKind::Vertex, &[0; 24]), indices, &format, 3).is_err());
    let indices = Some((make(BufferKind::Index, &[0; 12]), IndexType::U16, 6));
    assert!(VertexArray::new(gl, make(BufferKind::Vertex, &[0; 24]), indices, &format, 3).is_ok());
    let five = VertexFormat::interleaved(&[(0, 5)]);
    assert!(VertexArray::new(gl, make(BufferKind::Vertex, &[0; 60]), None, &five, 3).is_err());

    // Nothing above reached GL with bad arguments.
    no_gl_error(gl);
}

#[test]
fn timer_query_reports_after_wait() {
    let ctx = headless();
    let gl = ctx.gl();
    let mut state = StateCache::new(gl);
    let fb = Framebuffer::color_depth(gl, SIZE, SIZE, TextureFormat::Rgba8).unwrap();
    let program = program(gl, FULLSCREEN_VS, SAMPLE_FS);
    let texture = Texture::solid(gl, [1, 2, 3, 4], false).unwrap();
    let triangle = fullscreen(gl);

    // Mesa llvmpipe (22.3) measures a query begun before the context's
    // first rendering from time 0, giving the clock's absolute value: render
    // something first.
    target(&mut state, &fb);
    state.clear(true, true);

    let mut query = TimerQuery::new(gl).unwrap();
    assert_eq!(query.result_ns(), None);
    assert_eq!(query.wait_ns(), None);
    query.begin();
    assert_eq!(query.result_ns(), None);
    state.use_program(Some(&program));
    state.bind_texture(0, &texture);
    for _ in 0..4 {
        triangle.draw(&mut state);
    }
    query.end();
    let ns = query.wait_ns().expect("an ended query has a result");
    assert!(
        ns < 10_000_000_000,
        "{ns} ns for four full-screen triangles"
    );
    assert_eq!(query.result_ns(), Some(ns));
    no_gl_error(gl);

    // Reusable.
    query.begin();
    triangle.draw(&mut state);
    query.end();
    assert!(query.wait_ns().is_some());
}

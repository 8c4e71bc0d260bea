//! The pixel probe against Mesa (llvmpipe, headless): a fragment shader of
//! derivatives, a mipmapped lookup with implicit level selection and
//! transcendental functions, drawn over a 16×16 float target and probed at
//! every pixel. It tells which derivative convention the driver uses and
//! how far its level selection and its functions are from the probe's:
//! llvmpipe takes fine derivatives for `dFdx`, coarse ones for the level of
//! detail, and λ = ½·log2(ρ²) with a piecewise-linear log2
//! (`Options::llvmpipe`).

use std::path::Path;

use glow::HasContext;

use shadelab::glsl::source::{self, MemoryLoader};
use shadelab::glsl::validate::{Verdict, validate};
use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::probe::texture::{Level, LodFormula, SamplerState, Texture};
use shadelab::probe::{self, Derivatives, FragmentLane, Options, Quad, Uniforms};
use shadelab::stage::Stage;

const SIZE: i32 = 16;

const VERTEX: &str = "#version 330 core
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0 - 1.0;
    gl_Position = vec4(p, 0.0, 1.0);
}
";

const SEPARABLE: &str = "#version 330 core
uniform sampler2D t;
uniform float k;
out vec4 o;
void main() {
    vec2 p = gl_FragCoord.xy;
    float w = p.x * p.y * k;
    vec2 uv = p * p * vec2(0.006, 0.003) * k;
    o = vec4(dFdx(w), dFdy(w), texture(t, uv).r, pow(p.x * 0.1, 2.2) + sin(p.y * 0.7) + exp(-p.x * 0.3));
}
";

/// A level of detail whose u and v each vary along both axes: the quad's
/// rows have different derivatives, so a per-pixel and a per-quad level of
/// detail differ.
const MIXED: &str = "#version 330 core
uniform sampler2D t;
uniform float k;
out vec4 o;
void main() {
    vec2 p = gl_FragCoord.xy;
    vec2 uv = vec2(p.x * p.y * 0.0021, p.y * p.y * 0.003 + p.x * p.x * 0.004) * k;
    o = vec4(texture(t, uv).r, texture(t, uv * 0.5).r, texture(t, uv.yx * 1.7).r, 1.0);
}
";

/// Levels 16² → 1², level i holding the value i everywhere: a lookup's
/// red channel is its level of detail (clamped to 0..4).
fn levels() -> Vec<Level> {
    (0..5)
        .map(|i| {
            let n = 16u32 >> i;
            Level {
                width: n,
                height: n,
                texels: vec![[i as f32, 0.0, 0.0, 1.0]; (n * n) as usize],
            }
        })
        .collect()
}

fn compile(gl: &glow::Context, kind: u32, src: &str) -> glow::Shader {
    // SAFETY: the context is current; the shader is used on this thread only.
    unsafe {
        let s = gl.create_shader(kind).expect("a shader");
        gl.shader_source(s, src);
        gl.compile_shader(s);
        assert!(
            gl.get_shader_compile_status(s),
            "{}",
            gl.get_shader_info_log(s)
        );
        s
    }
}

/// The GPU's RGBA at every pixel, bottom row first.
fn draw(headless: &HeadlessGl, fragment: &str) -> Vec<[f32; 4]> {
    draw_with(headless, fragment, None)
}

/// An 8-bit 4×4 texture (sRGB or not), linear, no mipmaps.
struct Bytes<'a> {
    rgba: &'a [u8],
    srgb: bool,
}

fn draw_with(headless: &HeadlessGl, fragment: &str, bytes: Option<Bytes<'_>>) -> Vec<[f32; 4]> {
    draw_any(headless, fragment, Upload::Flat(bytes))
}

enum Upload<'a> {
    /// The float mip chain of [`levels`], or 8-bit level 0.
    Flat(Option<Bytes<'a>>),
    /// Six 2×2 float faces, nearest, no mipmaps.
    Cube(&'a [Vec<[f32; 4]>]),
}

fn draw_any(headless: &HeadlessGl, fragment: &str, upload: Upload<'_>) -> Vec<[f32; 4]> {
    let bytes = match &upload {
        Upload::Flat(b) => b.as_ref(),
        Upload::Cube(_) => None,
    };
    let gl = headless.gl();
    // SAFETY: the context is current on this thread; every object is made
    // and used here.
    unsafe {
        let program = gl.create_program().expect("a program");
        let (vs, fs) = (
            compile(gl, glow::VERTEX_SHADER, VERTEX),
            compile(gl, glow::FRAGMENT_SHADER, fragment),
        );
        gl.attach_shader(program, vs);
        gl.attach_shader(program, fs);
        gl.link_program(program);
        assert!(
            gl.get_program_link_status(program),
            "{}",
            gl.get_program_info_log(program)
        );

        let target = gl.create_texture().expect("a texture");
        gl.bind_texture(glow::TEXTURE_2D, Some(target));
        gl.tex_image_2d(
            glow::TEXTURE_2D,
            0,
            glow::RGBA32F as i32,
            SIZE,
            SIZE,
            0,
            glow::RGBA,
            glow::FLOAT,
            glow::PixelUnpackData::Slice(None),
        );
        let fbo = gl.create_framebuffer().expect("a framebuffer");
        gl.bind_framebuffer(glow::FRAMEBUFFER, Some(fbo));
        gl.framebuffer_texture_2d(
            glow::FRAMEBUFFER,
            glow::COLOR_ATTACHMENT0,
            glow::TEXTURE_2D,
            Some(target),
            0,
        );
        assert_eq!(
            gl.check_framebuffer_status(glow::FRAMEBUFFER),
            glow::FRAMEBUFFER_COMPLETE
        );

        let t = gl.create_texture().expect("a texture");
        gl.active_texture(glow::TEXTURE0);
        if let Upload::Cube(faces) = &upload {
            gl.bind_texture(glow::TEXTURE_CUBE_MAP, Some(t));
            for (f, texels) in faces.iter().enumerate() {
                let data: Vec<u8> = texels
                    .iter()
                    .flatten()
                    .flat_map(|x| x.to_ne_bytes())
                    .collect();
                gl.tex_image_2d(
                    glow::TEXTURE_CUBE_MAP_POSITIVE_X + f as u32,
                    0,
                    glow::RGBA32F as i32,
                    2,
                    2,
                    0,
                    glow::RGBA,
                    glow::FLOAT,
                    glow::PixelUnpackData::Slice(Some(&data)),
                );
            }
            for (k, v) in [
                (glow::TEXTURE_MIN_FILTER, glow::NEAREST),
                (glow::TEXTURE_MAG_FILTER, glow::NEAREST),
                (glow::TEXTURE_WRAP_S, glow::CLAMP_TO_EDGE),
                (glow::TEXTURE_WRAP_T, glow::CLAMP_TO_EDGE),
            ] {
                gl.tex_parameter_i32(glow::TEXTURE_CUBE_MAP, k, v as i32);
            }
        } else {
            gl.bind_texture(glow::TEXTURE_2D, Some(t));
        }
        if let Some(b) = &bytes {
            let format = if b.srgb {
                glow::SRGB8_ALPHA8
            } else {
                glow::RGBA8
            };
            gl.tex_image_2d(
                glow::TEXTURE_2D,
                0,
                format as i32,
                4,
                4,
                0,
                glow::RGBA,
                glow::UNSIGNED_BYTE,
                glow::PixelUnpackData::Slice(Some(b.rgba)),
            );
            gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MAX_LEVEL, 0);
        }
        let float_chain = matches!(upload, Upload::Flat(None));
        for (i, l) in levels().iter().enumerate().filter(|_| float_chain) {
            let bytes: Vec<u8> = l
                .texels
                .iter()
                .flatten()
                .flat_map(|x| x.to_ne_bytes())
                .collect();
            gl.tex_image_2d(
                glow::TEXTURE_2D,
                i as i32,
                glow::RGBA32F as i32,
                l.width as i32,
                l.height as i32,
                0,
                glow::RGBA,
                glow::FLOAT,
                glow::PixelUnpackData::Slice(Some(&bytes)),
            );
        }
        let min = if float_chain {
            glow::LINEAR_MIPMAP_LINEAR
        } else {
            glow::LINEAR
        };
        gl.tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MIN_FILTER, min as i32);
        gl.tex_parameter_i32(
            glow::TEXTURE_2D,
            glow::TEXTURE_MAG_FILTER,
            glow::LINEAR as i32,
        );

        let vao = gl.create_vertex_array().expect("a vertex array");
        gl.bind_vertex_array(Some(vao));
        gl.viewport(0, 0, SIZE, SIZE);
        gl.use_program(Some(program));
        gl.uniform_1_i32(gl.get_uniform_location(program, "t").as_ref(), 0);
        gl.uniform_1_f32(gl.get_uniform_location(program, "k").as_ref(), 1.0);
        gl.draw_arrays(glow::TRIANGLES, 0, 3);

        let mut bytes = vec![0u8; (SIZE * SIZE * 16) as usize];
        gl.read_pixels(
            0,
            0,
            SIZE,
            SIZE,
            glow::RGBA,
            glow::FLOAT,
            glow::PixelPackData::Slice(Some(&mut bytes)),
        );
        bytes
            .chunks_exact(16)
            .map(|p| {
                std::array::from_fn(|i| {
                    f32::from_ne_bytes([p[4 * i], p[4 * i + 1], p[4 * i + 2], p[4 * i + 3]])
                })
            })
            .collect()
    }
}

/// The probe's RGBA at every pixel with `options`.
fn probe_all(fragment: &str, options: &Options<'_>) -> Vec<[f32; 4]> {
    probe_with(
        fragment,
        options,
        Texture::from_levels(levels(), SamplerState::default()).unwrap(),
    )
}

fn probe_with(fragment: &str, options: &Options<'_>, texture: Texture) -> Vec<[f32; 4]> {
    let e = source::expand_text(
        Path::new("gpu.frag"),
        fragment.into(),
        &mut MemoryLoader::default(),
    )
    .expect("expands");
    let v = validate(&e, Stage::Fragment);
    assert_eq!(v.verdict, Verdict::Ok);
    let module = v.module.expect("a module");
    let info = probe::analyse(&module).expect("valid");
    let mut u = Uniforms::new(&module, &v.bridged.renames);
    if u.component_count("k").is_some() {
        u.set_f32s("k", &[1.0]).unwrap();
    }
    u.set_texture("t", texture).unwrap();
    (0..SIZE as u32 * SIZE as u32)
        .map(|i| {
            let (x, y) = (i % SIZE as u32, i / SIZE as u32);
            let quad = Quad::around(x, y, FragmentLane::at);
            let r = probe::run_fragment(&module, &info, "main", &quad, &u, options)
                .expect("inputs fit");
            assert!(r.not_modelled.is_empty(), "{:#?}", r.not_modelled);
            r.color(0).expect("a colour")
        })
        .collect()
}

fn worst(probe: &[[f32; 4]], gpu: &[[f32; 4]], c: usize) -> f32 {
    probe
        .iter()
        .zip(gpu)
        .map(|(p, g)| (p[c] - g[c]).abs())
        .fold(0.0f32, f32::max)
}

fn gl() -> HeadlessGl {
    // SAFETY: set before any context exists; Mesa reads it at context creation.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    HeadlessGl::new(Profile::Core).expect("a headless GL context")
}

#[test]
fn plain_derivatives_are_fine_ones_on_llvmpipe_and_functions_agree() {
    let gpu = draw(&gl(), SEPARABLE);
    for (mode, exact) in [(Derivatives::Fine, true), (Derivatives::Coarse, false)] {
        let p = probe_all(
            SEPARABLE,
            &Options {
                derivatives: mode,
                ..Options::default()
            },
        );
        eprintln!(
            "{mode:?}: worst |probe - llvmpipe|: dFdx {:e}, dFdy {:e}",
            worst(&p, &gpu, 0),
            worst(&p, &gpu, 1)
        );
        // Differences of exact products: equal, or off by whole pixels.
        assert_eq!(
            worst(&p, &gpu, 0) == 0.0 && worst(&p, &gpu, 1) == 0.0,
            exact,
            "{mode:?}"
        );
    }
    let p = probe_all(
        SEPARABLE,
        &Options {
            derivatives: Derivatives::Fine,
            ..Options::default()
        },
    );
    eprintln!("pow + sin + exp: worst {:e}", worst(&p, &gpu, 3));
    assert!(worst(&p, &gpu, 3) < 1e-5);
}

#[test]
fn llvmpipes_level_of_detail_is_reproduced() {
    let headless = gl();
    let mut best = (f32::INFINITY, String::new());
    for fragment in [SEPARABLE, MIXED] {
        let gpu = draw(&headless, fragment);
        let channels: &[usize] = if fragment == SEPARABLE {
            &[2]
        } else {
            &[0, 1, 2]
        };
        for formula in [LodFormula::Exact, LodFormula::Llvmpipe] {
            for lod_derivatives in [Derivatives::Coarse, Derivatives::Fine] {
                let options = Options {
                    derivatives: Derivatives::Fine,
                    lod_derivatives,
                    lod: formula,
                    ..Options::default()
                };
                let p = probe_all(fragment, &options);
                let w = channels
                    .iter()
                    .map(|&c| worst(&p, &gpu, c))
                    .fold(0.0f32, f32::max);
                let name = format!("{formula:?} with {lod_derivatives:?} derivatives");
                eprintln!(
                    "{}: {name}: worst λ difference {w:e}",
                    if fragment == SEPARABLE {
                        "separable"
                    } else {
                        "mixed"
                    }
                );
                if fragment == MIXED && w < best.0 {
                    best = (w, name);
                }
            }
        }
    }
    eprintln!("closest: {} ({:e})", best.1, best.0);
    assert!(
        best.0 < 1e-3,
        "no formula reproduces llvmpipe's level of detail: {best:?}"
    );
}

/// Bilinear lookups of 8-bit textures between texel centres.
const BILINEAR: &str = "#version 330 core
uniform sampler2D t;
out vec4 o;
void main() {
    o = texture(t, gl_FragCoord.xy * vec2(0.0731, 0.0557) - 0.1);
}
";

#[test]
fn eight_bit_filtering_is_within_one_and_a_half_steps_of_llvmpipes() {
    let headless = gl();
    let rgba: Vec<u8> = (0u32..64).map(|i| ((i * 97 + 31) % 256) as u8).collect();
    for srgb in [false, true] {
        let gpu = draw_with(&headless, BILINEAR, Some(Bytes { rgba: &rgba, srgb }));
        let sampler = SamplerState {
            mipmap: None,
            ..SamplerState::default()
        };
        let texture = Texture::from_rgba8(4, 4, &rgba, srgb, sampler).unwrap();
        let p = probe_with(BILINEAR, &Options::llvmpipe(), texture);
        let w = (0..4).map(|c| worst(&p, &gpu, c)).fold(0.0f32, f32::max);
        eprintln!(
            "{}: worst |probe - llvmpipe| {w:e} ({:.3} steps of 1/255)",
            if srgb { "SRGB8_ALPHA8" } else { "RGBA8" },
            w * 255.0
        );
        // llvmpipe filters 8-bit images in fixed point and returns 8-bit
        // results; the probe's f32 weights are not that (docs/PROBE.md).
        let steps = if srgb { 1.0 } else { 1.5 };
        assert!(w < steps / 255.0, "{w}");
    }
}

const CUBE: &str = "#version 330 core
uniform samplerCube t;
out vec4 o;
void main() {
    vec2 a = (gl_FragCoord.xy / 16.0 * 2.0 - 1.0) * vec2(3.14159265, 1.5707963);
    o = texture(t, vec3(cos(a.x) * cos(a.y), sin(a.y), sin(a.x) * cos(a.y)));
}
";

#[test]
fn cube_faces_and_their_texels_are_llvmpipes() {
    // Face f, texel i: 10·f + i in red.
    let faces: Vec<Vec<[f32; 4]>> = (0..6)
        .map(|f| {
            (0..4)
                .map(|i| [(10 * f + i) as f32, 0.0, 0.0, 1.0])
                .collect()
        })
        .collect();
    let gpu = draw_any(&gl(), CUBE, Upload::Cube(&faces));
    let sampler = SamplerState {
        wrap_s: shadelab::probe::texture::Wrap::ClampToEdge,
        wrap_t: shadelab::probe::texture::Wrap::ClampToEdge,
        mag_filter: shadelab::probe::texture::Filter::Nearest,
        min_filter: shadelab::probe::texture::Filter::Nearest,
        mipmap: None,
        ..SamplerState::default()
    };
    let cube = Texture::cube(
        faces
            .iter()
            .map(|texels| {
                vec![Level {
                    width: 2,
                    height: 2,
                    texels: texels.clone(),
                }]
            })
            .collect(),
        sampler,
    )
    .unwrap();
    let p = probe_with(CUBE, &Options::llvmpipe(), cube);
    let differing = p.iter().zip(&gpu).filter(|(a, b)| a[0] != b[0]).count();
    let seen: std::collections::BTreeSet<i32> = gpu.iter().map(|g| g[0] as i32 / 10).collect();
    eprintln!(
        "cube: faces seen {seen:?}; {differing} of {} pixels differ",
        gpu.len()
    );
    assert_eq!(seen.len(), 6, "every face is drawn");
    assert_eq!(differing, 0);
}

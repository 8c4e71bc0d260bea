//! The shipped shaders, rendered headlessly by Mesa, against a CPU
//! reference of the same equations (tests/support/reference.rs).
//!
//! Each test renders a scene whose geometry is known analytically (a unit
//! sphere, a plane), rebuilds the surface point and normal for chosen
//! pixels by ray casting with the renderer's own camera matrices, evaluates
//! the equation on the CPU with the same inputs and the same sRGB encoding,
//! and requires the 8-bit results to agree within a stated tolerance.

mod support;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::Vec3;

use shadelab::platform::headless::{HeadlessGl, Profile};
use shadelab::preset::Preset;
use shadelab::render::Renderer;
use shadelab::render::headless::{Image, render_image};
use support::reference::{self as r, pixel_ray, ray_plane_y, ray_sphere};

/// Per-channel tolerance on 8-bit values.
const TOLERANCE: i32 = 3;
const SIZE: u32 = 256;

fn shaders() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders")
}

fn gl() -> HeadlessGl {
    // SAFETY: set before any context exists; Mesa reads it at context creation.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    HeadlessGl::new(Profile::Core).expect("a headless GL context")
}

/// Parses a preset whose relative paths resolve against shaders/.
fn preset(text: &str) -> Preset {
    let dir = shaders();
    Preset::parse(text, Path::new("test.toml"), &dir).unwrap_or_else(|e| panic!("{e}"))
}

fn render(gl: &HeadlessGl, p: &Preset, set: &[(&str, &[f32])]) -> (Image, Renderer) {
    render_at(gl, p, set, SIZE)
}

fn render_at(gl: &HeadlessGl, p: &Preset, set: &[(&str, &[f32])], size: u32) -> (Image, Renderer) {
    let overrides: BTreeMap<String, Vec<f32>> = set
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_vec()))
        .collect();
    match render_image(gl, p, size, size, overrides) {
        Ok(x) => x,
        Err(e) => panic!("render failed: {e}\n{:#?}", e.diagnostics()),
    }
}

/// The pixel at GL coordinates (x, y), y = 0 at the bottom.
fn pixel(img: &Image, x: u32, y: u32) -> [u8; 3] {
    let row = img.height - 1 - y;
    let i = ((row * img.width + x) * 4) as usize;
    [img.rgba[i], img.rgba[i + 1], img.rgba[i + 2]]
}

fn max_diff(a: [u8; 3], b: [u8; 3]) -> i32 {
    (0..3)
        .map(|i| (a[i] as i32 - b[i] as i32).abs())
        .max()
        .unwrap()
}

/// Pixels of a unit sphere at the origin facing the camera: (x, y, point, normal, to_eye).
fn sphere_pixels(
    renderer: &Renderer,
    step: u32,
    min_facing: f32,
) -> Vec<(u32, u32, Vec3, Vec3, Vec3)> {
    let inv = renderer.camera.view_projection(1.0).inverse();
    let eye = renderer.camera.eye();
    let mut out = Vec::new();
    for y in (step / 2..SIZE).step_by(step as usize) {
        for x in (step / 2..SIZE).step_by(step as usize) {
            let (o, d) = pixel_ray(inv, x, y, SIZE, SIZE);
            if let Some(t) = ray_sphere(o, d, Vec3::ZERO, 1.0) {
                let p = o + d * t;
                let n = p.normalize();
                let v = (eye - p).normalize();
                if n.dot(v) > min_facing {
                    out.push((x, y, p, n, v));
                }
            }
        }
    }
    out
}

/// Compares chosen pixels; panics with every mismatch listed.
fn assert_matches(img: &Image, expected: &[(u32, u32, [u8; 3])], what: &str) {
    assert!(
        expected.len() >= 50,
        "{what}: only {} pixels chosen",
        expected.len()
    );
    let mut worst = 0;
    let mut bad = Vec::new();
    for &(x, y, want) in expected {
        let got = pixel(img, x, y);
        let d = max_diff(got, want);
        worst = worst.max(d);
        if d > TOLERANCE {
            bad.push(format!("({x},{y}): got {got:?}, want {want:?}"));
        }
    }
    assert!(
        bad.is_empty(),
        "{what}: {} of {} pixels off by more than {TOLERANCE}/255 (worst {worst}):\n{}",
        bad.len(),
        expected.len(),
        bad.join("\n")
    );
    eprintln!("{what}: {} pixels, worst error {worst}/255", expected.len());
}

const SPHERE: &str = r#"
[camera]
target = [0, 0, 0]
distance = 3.2
yaw = 25
pitch = 15
fov = 45

[light]
azimuth = 60
elevation = 35
color = [1.0, 0.95, 0.9]
intensity = 2.5

[[object]]
shape = "sphere"
radius = 1
segments = 256
rings = 128
material = "m"
"#;

#[test]
fn flat_matches_the_cpu_reference() {
    let gl = gl();
    let p = preset(&format!(
        "name = \"flat\"\n[[pass]]\nkind = \"forward\"\nfragment = \"flat.frag\"\n{SPHERE}\n[materials.m]\nalbedo = [0.7, 0.45, 0.2]\n"
    ));
    let (img, renderer) = render(&gl, &p, &[]);
    let light = renderer.light;
    let albedo = Vec3::new(0.7, 0.45, 0.2);
    let expected: Vec<_> = sphere_pixels(&renderer, 7, 0.25)
        .into_iter()
        .map(|(x, y, _, n, _)| {
            let c = r::flat(n, light.to_light(), light.color * light.intensity, albedo);
            (x, y, r::to_u8(r::srgb_encode(c)))
        })
        .collect();
    assert_matches(&img, &expected, "flat");
}

/// The sphere's analytic tangent frame (T along +u, B along +v), as the mesh generator builds it.
fn sphere_frame(n: Vec3) -> (Vec3, Vec3) {
    let t = Vec3::new(n.z, 0.0, -n.x).normalize();
    let b = n.cross(t);
    (t, b)
}

#[test]
fn blinn_phong_matches_the_cpu_reference() {
    let gl = gl();
    let p = preset(&format!(
        "name = \"bp\"\n[[pass]]\nkind = \"forward\"\nfragment = \"blinn_phong.frag\"\n{SPHERE}\n\
         [materials.m]\nambient = [0.08, 0.06, 0.05]\ndiffuse = [0.6, 0.3, 0.25]\nspecular = [0.5, 0.5, 0.5]\nshininess = 24\n"
    ));
    let (img, renderer) = render(&gl, &p, &[]);
    let light = renderer.light;
    // The default normal map texel (128, 128, 255) is not exactly "up": the
    // reference tilts the normal the same way, through the same frame.
    let a = 128.0 / 255.0 * 2.0 - 1.0;
    let expected: Vec<_> = sphere_pixels(&renderer, 7, 0.25)
        .into_iter()
        .map(|(x, y, _, n, v)| {
            let (t, b) = sphere_frame(n);
            let mapped = (t * a + b * a + n).normalize();
            let c = r::blinn_phong(
                mapped,
                light.to_light(),
                v,
                light.color,
                Vec3::new(0.08, 0.06, 0.05),
                Vec3::new(0.6, 0.3, 0.25),
                Vec3::splat(0.5),
                24.0,
            );
            (x, y, r::to_u8(r::srgb_encode(c)))
        })
        .collect();
    assert_matches(&img, &expected, "blinn-phong");
}

#[test]
fn pbr_matches_the_cpu_reference() {
    let gl = gl();
    for (metallic, roughness) in [(0.0, 0.35), (1.0, 0.5), (0.5, 0.8)] {
        let p = preset(&format!(
            "name = \"pbr\"\n[[pass]]\nkind = \"forward\"\nfragment = \"pbr.frag\"\n{SPHERE}\n\
             [materials.m]\nalbedo = [0.9, 0.6, 0.3]\nmetallic = {metallic}\nroughness = {roughness}\nao = 0.8\n"
        ));
        // The environment is proven by the reflection test; here only the light.
        let (img, renderer) = render(
            &gl,
            &p,
            &[("envIntensity", &[0.0]), ("ambientLevel", &[0.05])],
        );
        let light = renderer.light;
        let albedo = Vec3::new(0.9, 0.6, 0.3);
        let expected: Vec<_> = sphere_pixels(&renderer, 7, 0.25)
            .into_iter()
            .map(|(x, y, _, n, v)| {
                let direct = r::cook_torrance(n, v, light.to_light(), albedo, metallic, roughness)
                    * light.color
                    * light.intensity;
                let ambient = 0.05 * albedo * 0.8;
                (x, y, r::to_u8(r::srgb_encode(ambient + direct)))
            })
            .collect();
        assert_matches(
            &img,
            &expected,
            &format!("pbr metallic {metallic} roughness {roughness}"),
        );
    }
}

#[test]
fn pbr_grid_highlights_fall_with_roughness_and_metals_lose_their_diffuse() {
    let gl = gl();
    // Large enough that the highlights of all but the smoothest spheres
    // cover several pixels.
    const GRID_SIZE: u32 = 1024;
    let p = Preset::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("presets/pbr.toml")).unwrap();
    let (img, renderer) = render_at(
        &gl,
        &p,
        &[("envIntensity", &[0.0]), ("ambientLevel", &[0.0])],
        GRID_SIZE,
    );
    let view_proj = renderer.camera.view_projection(1.0);
    let inv = view_proj.inverse();
    let eye = renderer.camera.eye();
    let light = renderer.light;
    let grid = p.grid.as_ref().unwrap();
    let luminance = |c: [u8; 3]| 0.2126 * c[0] as f32 + 0.7152 * c[1] as f32 + 0.0722 * c[2] as f32;
    let at = |x: u32, y: u32| {
        let row = GRID_SIZE - 1 - y;
        let i = ((row * GRID_SIZE + x) * 4) as usize;
        [img.rgba[i], img.rgba[i + 1], img.rgba[i + 2]]
    };
    let mut metal_checks = 0;
    for col in 0..grid.cols {
        let mut peaks = Vec::new();
        for row in 0..grid.rows {
            let object = &p.objects[(row * grid.cols + col) as usize];
            let m = p.material_of(object);
            let c = view_proj * object.position.extend(1.0);
            let (cx, cy) = (
                (c.x / c.w * 0.5 + 0.5) * GRID_SIZE as f32,
                (c.y / c.w * 0.5 + 0.5) * GRID_SIZE as f32,
            );
            let reach = 60.0;
            let mut peak = 0.0f32;
            // Where the light falls fully but the specular lobe is negligible.
            let mut quietest: Option<(f32, u32, u32, Vec3, f32)> = None;
            for y in (cy - reach).max(0.0) as u32..((cy + reach) as u32).min(GRID_SIZE) {
                for x in (cx - reach).max(0.0) as u32..((cx + reach) as u32).min(GRID_SIZE) {
                    let (o, d) = pixel_ray(inv, x, y, GRID_SIZE, GRID_SIZE);
                    let Some(t) = ray_sphere(o, d, object.position, grid.radius) else {
                        continue;
                    };
                    let hit = o + d * t;
                    let n = (hit - object.position).normalize();
                    let v = (eye - hit).normalize();
                    if n.dot(v) < 0.3 {
                        continue;
                    }
                    peak = peak.max(luminance(at(x, y)));
                    if n.dot(light.to_light()) > 0.5 {
                        // The specular part alone: Cook-Torrance with kd = 0.
                        let spec_rgb =
                            r::cook_torrance(n, v, light.to_light(), m.albedo, 1.0, m.roughness)
                                * light.color
                                * light.intensity;
                        let spec = spec_rgb.max_element();
                        if quietest.is_none_or(|(best, ..)| spec < best) {
                            quietest = Some((spec, x, y, spec_rgb, n.dot(light.to_light())));
                        }
                    }
                }
            }
            peaks.push((m.roughness, peak));
            if let Some((_, x, y, spec_rgb, n_dot_l)) = quietest {
                let got = at(x, y);
                if m.metallic == 1.0 {
                    // At metallic 1 the pixel is the specular lobe alone ...
                    let want = r::to_u8(r::srgb_encode(spec_rgb));
                    assert!(
                        max_diff(got, want) <= TOLERANCE,
                        "metallic 1, roughness {}: got {got:?}, specular alone is {want:?}",
                        m.roughness
                    );
                    // ... and a diffuse term, had it stayed, would show clearly.
                    let diffuse = m.albedo / r::PI * n_dot_l * light.color * light.intensity;
                    let with_diffuse = r::to_u8(r::srgb_encode(spec_rgb + diffuse));
                    assert!(
                        max_diff(got, with_diffuse) > 20,
                        "metallic 1, roughness {}: the diffuse term would not be visible",
                        m.roughness
                    );
                    metal_checks += 1;
                }
                if m.metallic == 0.0 {
                    assert!(
                        luminance(got) > 40.0,
                        "metallic 0, roughness {}: a lit pixel is too dark {got:?}",
                        m.roughness
                    );
                }
            }
        }
        // The peak falls as roughness rises. Below roughness 0.3 the
        // highlight is smaller than a pixel even at this size, so the
        // sampled peak says nothing there.
        let resolved: Vec<f32> = peaks
            .iter()
            .filter(|(r, _)| *r >= 0.3)
            .map(|(_, p)| *p)
            .collect();
        for w in resolved.windows(2) {
            assert!(
                w[1] <= w[0] + 1.0,
                "column {col}: highlight peaks do not fall with roughness: {peaks:?}"
            );
        }
        assert!(
            resolved[0] > resolved[resolved.len() - 1] + 10.0,
            "column {col}: no clear fall: {peaks:?}"
        );
    }
    assert_eq!(metal_checks, grid.rows, "every metal sphere is checked");
}

const GROUND: &str = r#"
[camera]
target = [0, 0, 0]
distance = 9
yaw = 10
pitch = 50
fov = 50

[[object]]
shape = "plane"
size = 12
material = "ground"

[materials.ground]
ambient = [0.2, 0.2, 0.2]
diffuse = [0.7, 0.7, 0.7]
specular = [0, 0, 0]
shininess = 8
"#;

/// The Blinn-Phong value of the ground (no specular), lit or not.
fn ground(n_dot_l: f32, light: Vec3, lit: bool) -> [u8; 3] {
    let ambient = Vec3::splat(0.2);
    let diffuse = Vec3::splat(0.7) * n_dot_l.max(0.0) * light;
    r::to_u8(r::srgb_encode(
        ambient + if lit { diffuse } else { Vec3::ZERO },
    ))
}

#[test]
fn shadows_darken_exactly_the_analytic_shadow_region() {
    let gl = gl();
    let p = preset(&format!(
        "name = \"shadow\"\n[[pass]]\nkind = \"shadow\"\n[[pass]]\nkind = \"forward\"\nfragment = \"blinn_phong.frag\"\n{GROUND}\n\
         [light]\nazimuth = 120\nelevation = 55\ncolor = [1, 1, 1]\nintensity = 1\n\
         [[object]]\nshape = \"sphere\"\nradius = 1\nsegments = 128\nrings = 64\nposition = [0, 1.6, 0]\nmaterial = \"ground\"\n"
    ));
    let (img, renderer) = render(&gl, &p, &[]);
    let inv = renderer.camera.view_projection(1.0).inverse();
    let to_light = renderer.light.to_light();
    let center = Vec3::new(0.0, 1.6, 0.0);
    // Half a PCF kernel plus a texel of the 2048² map over the scene's span, with room to spare.
    let margin = 0.12;
    let (mut inside, mut outside) = (Vec::new(), Vec::new());
    for y in (1..SIZE).step_by(3) {
        for x in (1..SIZE).step_by(3) {
            let (o, d) = pixel_ray(inv, x, y, SIZE, SIZE);
            let Some(t) = ray_plane_y(o, d, 0.0) else {
                continue;
            };
            if ray_sphere(o, d, center, 1.0).is_some_and(|s| s < t) {
                continue; // the sphere itself
            }
            let hit = o + d * t;
            if hit.x.abs() > 5.5 || hit.z.abs() > 5.5 {
                continue;
            }
            // Distance from the sphere's centre to the ray toward the light.
            let to_c = center - hit;
            let along = to_c.dot(to_light);
            let miss = (to_c - to_light * along).length();
            if along > 0.0 && miss < 1.0 - margin {
                inside.push((x, y, ground(to_light.y, Vec3::ONE, false)));
            } else if along <= 0.0 || miss > 1.0 + margin {
                outside.push((x, y, ground(to_light.y, Vec3::ONE, true)));
            }
        }
    }
    assert_matches(&img, &inside, "inside the shadow (ambient only)");
    assert_matches(&img, &outside, "outside the shadow (untouched)");
}

#[test]
fn a_plane_lit_at_sixty_degrees_shows_no_acne_from_the_bias_alone() {
    let gl = gl();
    // Culling off: the plane is in its own shadow map, so only the
    // slope-scaled bias stands between it and acne.
    let text = |bias_min: f32| {
        format!(
            "name = \"acne\"\n[[pass]]\nkind = \"shadow\"\n[[pass]]\nkind = \"forward\"\nfragment = \"blinn_phong.frag\"\n{GROUND}\n\
             [light]\nazimuth = 20\nelevation = 30\ncolor = [1, 1, 1]\nintensity = 1\n\
             [shadow]\ncull_front = false\nbias_min = {bias_min}\nbias_max = 0.01\n"
        )
    };
    let check = |img: &Image, renderer: &Renderer| -> Vec<(u32, u32, [u8; 3])> {
        let inv = renderer.camera.view_projection(1.0).inverse();
        let to_light = renderer.light.to_light();
        let mut expected = Vec::new();
        for y in 0..SIZE {
            for x in 0..SIZE {
                let (o, d) = pixel_ray(inv, x, y, SIZE, SIZE);
                let Some(t) = ray_plane_y(o, d, 0.0) else {
                    continue;
                };
                let hit = o + d * t;
                // Keep clear of the plane's edge by a pixel's footprint.
                if hit.x.abs() < 5.8 && hit.z.abs() < 5.8 {
                    expected.push((x, y, ground(to_light.y, Vec3::ONE, true)));
                }
            }
        }
        let _ = img;
        expected
    };
    let p = preset(&text(0.001));
    let (img, renderer) = render(&gl, &p, &[]);
    // 60° incidence: the light is 30° above the plane.
    assert!((renderer.light.to_light().y - 0.5).abs() < 1e-4);
    let expected = check(&img, &renderer);
    assert!(
        expected.len() > 10_000,
        "the plane should fill much of the view"
    );
    assert_matches(&img, &expected, "plane at 60°");

    // The same scene without bias does show acne: the check can fail.
    let p = preset(&text(0.0).replace("bias_max = 0.01", "bias_max = 0.0"));
    let (img, renderer) = render(&gl, &p, &[]);
    let expected = check(&img, &renderer);
    let acne = expected
        .iter()
        .filter(|&&(x, y, want)| max_diff(pixel(&img, x, y), want) > TOLERANCE)
        .count();
    assert!(
        acne > expected.len() / 20,
        "no bias should cause acne, but only {acne} pixels differ"
    );
}

#[test]
fn a_mirror_sphere_shows_the_environment_in_the_reflected_direction() {
    let gl = gl();
    let p = preset(&format!(
        "name = \"mirror\"\n[[pass]]\nkind = \"sky\"\n[[pass]]\nkind = \"forward\"\nfragment = \"reflection.frag\"\n{SPHERE}\n\
         [materials.m]\nalbedo = [1, 1, 1]\n[environment]\nkind = \"procedural\"\nintensity = 1\n[uniforms]\nmirror = true\n"
    ));
    let (img, renderer) = render(&gl, &p, &[("envIntensity", &[0.8])]);
    let env = renderer
        .env_image
        .as_ref()
        .expect("a procedural environment");
    let eye = renderer.camera.eye();
    let encode = |c: Vec3| r::to_u8(r::srgb_encode(c * 0.8));
    let mut expected = Vec::new();
    for (x, y, p, n, _) in sphere_pixels(&renderer, 5, 0.3) {
        let d = (p - eye).normalize();
        let reflected = d - 2.0 * d.dot(n) * n;
        let want = encode(env.sample(reflected));
        // Skip where the environment changes fast (the sun's rim, the
        // horizon line): a sub-texel difference would dominate there.
        let steep = [Vec3::X, Vec3::Y, Vec3::Z].iter().any(|&axis| {
            let nudged = (reflected + axis * 0.01).normalize();
            max_diff(encode(env.sample(nudged)), want) > 2
        });
        if !steep {
            expected.push((x, y, want));
        }
    }
    assert_matches(&img, &expected, "mirror");
}

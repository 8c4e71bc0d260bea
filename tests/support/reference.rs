//! CPU reference of the shipped shaders' equations, in plain Rust, for the
//! correctness tests. Written from the equations (docs, the origin), not
//! translated from the GLSL, so a mistake in either shows as a mismatch.

#![allow(dead_code)]

use glam::{Mat4, Vec2, Vec3, Vec4};

pub const PI: f32 = std::f32::consts::PI;

/// Linear → sRGB (IEC 61966-2-1), clamped, per channel.
pub fn srgb_encode(c: Vec3) -> Vec3 {
    let f = |x: f32| {
        let x = x.clamp(0.0, 1.0);
        if x <= 0.003_130_8 {
            x * 12.92
        } else {
            1.055 * x.powf(1.0 / 2.4) - 0.055
        }
    };
    Vec3::new(f(c.x), f(c.y), f(c.z))
}

/// An 8-bit UNORM store of an encoded colour.
pub fn to_u8(c: Vec3) -> [u8; 3] {
    let q = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    [q(c.x), q(c.y), q(c.z)]
}

/// Flat: L = Σ Lᵢ (ωᵢ·n), one light, times the albedo.
pub fn flat(n: Vec3, to_light: Vec3, radiance: Vec3, albedo: Vec3) -> Vec3 {
    albedo * radiance * n.dot(to_light.normalize()).max(0.0)
}

/// Blinn-Phong: ambient + diffuse (n·l) + specular (n·normalize(l+v))^shininess.
#[allow(clippy::too_many_arguments)]
pub fn blinn_phong(
    n: Vec3,
    to_light: Vec3,
    to_eye: Vec3,
    light: Vec3,
    ambient: Vec3,
    diffuse: Vec3,
    specular: Vec3,
    shininess: f32,
) -> Vec3 {
    let l = to_light.normalize();
    let v = to_eye.normalize();
    let h = (l + v).normalize();
    let n_dot_l = n.dot(l).max(0.0);
    let spec = if n_dot_l > 0.0 {
        n.dot(h).max(0.0).powf(shininess)
    } else {
        0.0
    };
    ambient + (diffuse * n_dot_l + specular * spec) * light
}

/// GGX normal distribution, α = roughness².
pub fn ggx_d(n_dot_h: f32, roughness: f32) -> f32 {
    let a = roughness * roughness;
    let a2 = a * a;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    a2 / (PI * d * d).max(1e-4)
}

/// Smith with Schlick-GGX, k = (r + 1)² / 8.
pub fn smith_g(n_dot_v: f32, n_dot_l: f32, roughness: f32) -> f32 {
    let k = (roughness + 1.0).powi(2) / 8.0;
    let g1 = |x: f32| x / (x * (1.0 - k) + k).max(1e-4);
    g1(n_dot_v) * g1(n_dot_l)
}

/// Schlick's Fresnel.
pub fn fresnel(cos_theta: f32, f0: Vec3) -> Vec3 {
    f0 + (Vec3::ONE - f0) * (1.0 - cos_theta).clamp(0.0, 1.0).powi(5)
}

/// Cook-Torrance times n·l: kd·albedo/π + DFG / (4 (n·v)(n·l)),
/// kd = (1 − F)(1 − metallic), F0 = mix(0.04, albedo, metallic).
pub fn cook_torrance(
    n: Vec3,
    to_eye: Vec3,
    to_light: Vec3,
    albedo: Vec3,
    metallic: f32,
    roughness: f32,
) -> Vec3 {
    let v = to_eye.normalize();
    let l = to_light.normalize();
    let h = (v + l).normalize();
    let n_dot_v = n.dot(v).max(0.0);
    let n_dot_l = n.dot(l).max(0.0);
    let f0 = Vec3::splat(0.04).lerp(albedo, metallic);
    let d = ggx_d(n.dot(h).max(0.0), roughness);
    let g = smith_g(n_dot_v, n_dot_l, roughness);
    let f = fresnel(h.dot(v).max(0.0), f0);
    let specular = f * (d * g) / (4.0 * n_dot_v * n_dot_l).max(1e-4);
    let kd = (Vec3::ONE - f) * (1.0 - metallic);
    (kd * albedo / PI + specular) * n_dot_l
}

/// The camera ray through the centre of pixel (x, y) (GL's convention: y = 0
/// is the bottom row) of a `w`×`h` target.
pub fn pixel_ray(inv_view_proj: Mat4, x: u32, y: u32, w: u32, h: u32) -> (Vec3, Vec3) {
    let ndc = Vec2::new(
        (x as f32 + 0.5) / w as f32 * 2.0 - 1.0,
        (y as f32 + 0.5) / h as f32 * 2.0 - 1.0,
    );
    let near = inv_view_proj * Vec4::new(ndc.x, ndc.y, -1.0, 1.0);
    let far = inv_view_proj * Vec4::new(ndc.x, ndc.y, 1.0, 1.0);
    let near = near.truncate() / near.w;
    let far = far.truncate() / far.w;
    (near, (far - near).normalize())
}

/// The nearest hit of a ray with a sphere, if any: the distance along the ray.
pub fn ray_sphere(origin: Vec3, dir: Vec3, center: Vec3, radius: f32) -> Option<f32> {
    let oc = origin - center;
    let b = oc.dot(dir);
    let c = oc.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    (t > 0.0).then_some(t)
}

/// A ray's hit with the plane y = height.
pub fn ray_plane_y(origin: Vec3, dir: Vec3, height: f32) -> Option<f32> {
    if dir.y.abs() < 1e-6 {
        return None;
    }
    let t = (height - origin.y) / dir.y;
    (t > 0.0).then_some(t)
}

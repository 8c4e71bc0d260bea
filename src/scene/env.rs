//! Equirectangular (latitude-longitude) environment maps.
//!
//! Mapping, shared with the GLSL (keep both in sync):
//! ```text
//! u = 0.5 + atan(d.x, -d.z) / (2π)        // GLSL atan(y, x) == atan2
//! v = 0.5 + asin(clamp(d.y, -1, 1)) / π
//! ```
//! so v = 1 is straight up (+Y), v = 0 straight down, u = 0.5 looks toward
//! -Z (the default camera's view), u = 0.75 toward +X, u = 0.25 toward -X,
//! and the seam u = 0 / 1 is behind the default camera (+Z).
//!
//! Images are stored with row 0 at the bottom (v = 0), the order
//! `glTexImage2D` expects, so files (top row first) are flipped on load.
//! Upload as `GL_RGB32F` or `GL_RGB16F` with `GL_REPEAT` in S, `GL_CLAMP_TO_EDGE`
//! in T and no mipmaps; [`EnvImage::sample`] (GL_LINEAR) and
//! [`EnvImage::sample_nearest`] (GL_NEAREST) then reproduce what the GPU
//! samples, up to its filtering precision.

use std::f32::consts::{PI, TAU};
use std::path::Path;

use glam::{Vec2, Vec3};

use super::loader::LoadError;

/// Direction (need not be normalized, must be non-zero) to equirect uv.
pub fn dir_to_equirect_uv(dir: Vec3) -> Vec2 {
    let d = dir.normalize_or(Vec3::NEG_Z);
    let u = 0.5 + d.x.atan2(-d.z) / TAU;
    let v = 0.5 + d.y.clamp(-1.0, 1.0).asin() / PI;
    Vec2::new(u, v)
}

/// Inverse of [`dir_to_equirect_uv`]; returns a unit vector.
pub fn equirect_uv_to_dir(uv: Vec2) -> Vec3 {
    let phi = (uv.x - 0.5) * TAU;
    let theta = (uv.y - 0.5) * PI;
    let (sp, cp) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    Vec3::new(ct * sp, st, -ct * cp)
}

/// A linear-radiance RGB image in equirect layout, row 0 = v 0 (bottom).
#[derive(Debug, Clone, PartialEq)]
pub struct EnvImage {
    pub width: u32,
    pub height: u32,
    /// `width * height * 3` floats, rows bottom to top.
    pub rgb: Vec<f32>,
}

impl EnvImage {
    /// The texel at column `x`, row `y` (row 0 is the bottom).
    pub fn texel(&self, x: u32, y: u32) -> Vec3 {
        let i = (y as usize * self.width as usize + x as usize) * 3;
        Vec3::new(self.rgb[i], self.rgb[i + 1], self.rgb[i + 2])
    }

    /// The texel GL_NEAREST picks at `uv`: u wraps, v clamps.
    pub fn texel_for_uv(&self, uv: Vec2) -> (u32, u32) {
        let (w, h) = (self.width as i64, self.height as i64);
        let x = ((uv.x * w as f32).floor() as i64).rem_euclid(w);
        let y = ((uv.y * h as f32).floor() as i64).clamp(0, h - 1);
        (x as u32, y as u32)
    }

    /// The texel GL_NEAREST picks for a direction.
    pub fn texel_for_dir(&self, dir: Vec3) -> (u32, u32) {
        self.texel_for_uv(dir_to_equirect_uv(dir))
    }

    /// Direction through the centre of texel (x, y).
    pub fn texel_dir(&self, x: u32, y: u32) -> Vec3 {
        equirect_uv_to_dir(Vec2::new(
            (x as f32 + 0.5) / self.width as f32,
            (y as f32 + 0.5) / self.height as f32,
        ))
    }

    pub fn sample_nearest(&self, dir: Vec3) -> Vec3 {
        let (x, y) = self.texel_for_dir(dir);
        self.texel(x, y)
    }

    /// Bilinear sample at `uv` like GL_LINEAR with REPEAT in u and
    /// CLAMP_TO_EDGE in v (texel centres at (i + 0.5) / size).
    pub fn sample_uv(&self, uv: Vec2) -> Vec3 {
        let (w, h) = (self.width as i64, self.height as i64);
        let fx = uv.x * w as f32 - 0.5;
        let fy = uv.y * h as f32 - 0.5;
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let xs = [x0.rem_euclid(w), (x0 + 1).rem_euclid(w)];
        let ys = [y0.clamp(0, h - 1), (y0 + 1).clamp(0, h - 1)];
        let t = |xi: usize, yi: usize| self.texel(xs[xi] as u32, ys[yi] as u32);
        let bottom = t(0, 0).lerp(t(1, 0), tx);
        let top = t(0, 1).lerp(t(1, 1), tx);
        bottom.lerp(top, ty)
    }

    /// Bilinear sample for a direction.
    pub fn sample(&self, dir: Vec3) -> Vec3 {
        self.sample_uv(dir_to_equirect_uv(dir))
    }
}

/// Sun angular radius of [`procedural_sky`], in degrees. Much larger than
/// the real sun so the disk spans several texels even at 512x256 and
/// reflection tests can hit it reliably.
pub const SUN_ANGULAR_RADIUS_DEG: f32 = 3.0;
/// Radiance inside the sun disk (per channel, slightly warm).
pub const SUN_RADIANCE: Vec3 = Vec3::new(40.0, 38.0, 34.0);

/// The analytic sky [`procedural_sky`] bakes, for exact CPU references:
/// a gradient from a bright horizon to a deeper-blue zenith, a dark ground
/// below the horizon (with a short blend so bilinear filtering has no hard
/// step), and a sun disk around `sun_dir` (the direction toward the sun).
pub fn sky_radiance(dir: Vec3, sun_dir: Vec3) -> Vec3 {
    let d = dir.normalize_or(Vec3::Y);
    let horizon = Vec3::new(1.0, 0.95, 0.9) * 1.5;
    let zenith = Vec3::new(0.12, 0.28, 0.75);
    let ground = Vec3::new(0.06, 0.05, 0.04);
    let y = d.y;
    let mut c = if y >= 0.0 {
        horizon.lerp(zenith, y.sqrt())
    } else {
        let t = smoothstep(0.0, 0.05, -y);
        (horizon * 0.4).lerp(ground, t)
    };
    let sun = sun_dir.normalize_or(Vec3::Y);
    if d.dot(sun) >= SUN_ANGULAR_RADIUS_DEG.to_radians().cos() {
        c = SUN_RADIANCE;
    }
    c
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Bakes [`sky_radiance`] into an equirect image, one evaluation at each
/// texel centre.
pub fn procedural_sky(width: u32, height: u32, sun_dir: Vec3) -> EnvImage {
    let (width, height) = (width.max(1), height.max(1));
    let mut img = EnvImage {
        width,
        height,
        rgb: Vec::with_capacity(width as usize * height as usize * 3),
    };
    for y in 0..height {
        for x in 0..width {
            let c = sky_radiance(img.texel_dir(x, y), sun_dir);
            img.rgb.extend_from_slice(&c.to_array());
        }
    }
    img
}

/// The sRGB transfer function inverse (8-bit file values to linear).
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Loads an equirect map: Radiance `.hdr` as linear radiance, PNG/JPEG as
/// sRGB converted to linear. Flipped so row 0 is the bottom.
pub fn load_equirect(path: &Path) -> Result<EnvImage, LoadError> {
    let img = image::ImageReader::open(path)
        .map_err(|source| LoadError::Io {
            path: path.to_owned(),
            source,
        })?
        .with_guessed_format()
        .map_err(|source| LoadError::Io {
            path: path.to_owned(),
            source,
        })?
        .decode()
        .map_err(|source| LoadError::Image {
            path: path.to_owned(),
            source,
        })?
        .flipv();
    let hdr = matches!(
        img,
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
    );
    let rgb = img.to_rgb32f();
    let (width, height) = rgb.dimensions();
    let mut data = rgb.into_raw();
    if !hdr {
        // to_rgb32f only rescales 0..255 to 0..1; the values are still sRGB.
        for v in &mut data {
            *v = srgb_to_linear(*v);
        }
    }
    Ok(EnvImage {
        width,
        height,
        rgb: data,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_conventions() {
        let uv = dir_to_equirect_uv(Vec3::Y);
        assert!((uv.y - 1.0).abs() < 1e-6);
        let uv = dir_to_equirect_uv(Vec3::NEG_Y);
        assert!(uv.y.abs() < 1e-6);
        let uv = dir_to_equirect_uv(Vec3::NEG_Z);
        assert!(uv.abs_diff_eq(Vec2::new(0.5, 0.5), 1e-6));
        let uv = dir_to_equirect_uv(Vec3::X);
        assert!(uv.abs_diff_eq(Vec2::new(0.75, 0.5), 1e-6));
        let uv = dir_to_equirect_uv(Vec3::NEG_X);
        assert!(uv.abs_diff_eq(Vec2::new(0.25, 0.5), 1e-6));
        let u = dir_to_equirect_uv(Vec3::Z).x;
        assert!(u.abs() < 1e-6 || (u - 1.0).abs() < 1e-6);
    }

    #[test]
    fn round_trips() {
        for i in 0..50 {
            for j in 1..50 {
                let uv = Vec2::new(i as f32 / 50.0 + 0.01, j as f32 / 50.0);
                let d = equirect_uv_to_dir(uv);
                assert!((d.length() - 1.0).abs() < 1e-5);
                let back = dir_to_equirect_uv(d);
                assert!(back.abs_diff_eq(uv, 1e-4), "{uv} -> {d} -> {back}");
                let again = equirect_uv_to_dir(back);
                assert!(again.abs_diff_eq(d, 1e-4));
            }
        }
    }

    #[test]
    fn nearest_and_bilinear_agree_at_texel_centres() {
        let img = procedural_sky(64, 32, Vec3::new(0.3, 0.5, -0.8));
        for (x, y) in [(0, 0), (63, 31), (10, 20), (32, 16)] {
            let d = img.texel_dir(x, y);
            assert_eq!(img.texel_for_dir(d), (x, y));
            assert!(img.sample(d).abs_diff_eq(img.texel(x, y), 1e-3));
            assert_eq!(img.sample_nearest(d), img.texel(x, y));
        }
    }

    #[test]
    fn bilinear_wraps_in_u_and_clamps_in_v() {
        let mut img = EnvImage {
            width: 4,
            height: 2,
            rgb: vec![0.0; 4 * 2 * 3],
        };
        // Column 0 = 1, column 3 = 3, rows equal.
        for y in 0..2 {
            img.rgb[(y * 4) * 3] = 1.0;
            img.rgb[(y * 4 + 3) * 3] = 3.0;
        }
        // u = 0 is halfway between the centres of column 3 and column 0.
        let s = img.sample_uv(Vec2::new(0.0, 0.5));
        assert!((s.x - 2.0).abs() < 1e-6);
        // Beyond the last row centre v clamps to the edge row.
        assert_eq!(img.sample_uv(Vec2::new(0.125, 1.0)).x, 1.0);
        assert_eq!(img.sample_uv(Vec2::new(0.125, 0.0)).x, 1.0);
        assert_eq!(img.texel_for_uv(Vec2::new(1.0, 1.0)), (0, 1));
        assert_eq!(img.texel_for_uv(Vec2::new(-0.01, -1.0)), (3, 0));
    }

    #[test]
    fn sky_has_sun_gradient_and_ground() {
        let sun = Vec3::new(0.5, 0.6, -0.6).normalize();
        let img = procedural_sky(256, 128, sun);
        let s = img.sample_nearest(sun);
        assert!(s.min_element() >= 20.0 && s.max_element() <= 50.0, "{s}");
        let horizon = img.sample_nearest(Vec3::new(-1.0, 0.02, 0.0));
        let zenith = img.sample_nearest(Vec3::Y);
        let ground = img.sample_nearest(Vec3::new(0.0, -1.0, 0.2));
        assert!(horizon.length() > zenith.length());
        assert!(zenith.z > zenith.x, "zenith should be blue: {zenith}");
        assert!(ground.length() < zenith.length() && ground.length() < 0.2);
        // Row 0 is the bottom: the ground.
        assert_eq!(img.texel(5, 0), sky_radiance(img.texel_dir(5, 0), sun));
        assert!(img.texel(5, 0).length() < 0.2 && img.texel(5, 127).length() > 0.2);
        for v in &img.rgb {
            assert!(v.is_finite() && *v >= 0.0);
        }
    }
}

//! A directional light and its shadow-map camera.
//!
//! Two directions are in play and are easy to mix up:
//! - [`DirectionalLight::direction`] is the way the light *travels* (from the
//!   sun into the scene), used to aim the shadow camera;
//! - [`DirectionalLight::to_light`] is its negation, the unit vector from a
//!   surface *toward* the light. The shaders' `lightDir` uniform means this
//!   one (`NdotL = dot(N, lightDir)`), so upload `to_light()`.

use glam::camera::rh::{proj::opengl, view};
use glam::{Mat4, Vec3};

use super::bounds::Aabb;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionalLight {
    /// Direction the light travels, normalized.
    pub direction: Vec3,
    /// Linear colour.
    pub color: Vec3,
    pub intensity: f32,
}

impl Default for DirectionalLight {
    fn default() -> Self {
        Self::from_angles(45.0, 45.0)
    }
}

impl DirectionalLight {
    /// Builds a light from where it comes from: `elevation_deg` above the
    /// horizon, `azimuth_deg` about +Y measured from +Z toward +X (the same
    /// sense as the orbit camera's yaw, so azimuth = camera yaw means the
    /// light comes from behind the viewer). White, intensity 1.
    pub fn from_angles(azimuth_deg: f32, elevation_deg: f32) -> Self {
        let (sa, ca) = azimuth_deg.to_radians().sin_cos();
        let (se, ce) = elevation_deg.to_radians().sin_cos();
        let to_light = Vec3::new(ce * sa, se, ce * ca);
        Self {
            direction: -to_light.normalize(),
            color: Vec3::ONE,
            intensity: 1.0,
        }
    }

    /// Unit vector from a surface toward the light (`-direction`), the
    /// shaders' `lightDir`.
    pub fn to_light(&self) -> Vec3 {
        (-self.direction).try_normalize().unwrap_or(Vec3::Y)
    }

    /// `color * intensity`, the radiance scale the shaders multiply by.
    pub fn radiance(&self) -> Vec3 {
        self.color * self.intensity
    }

    /// Up vector for the light's view: +Y unless the light is (nearly)
    /// vertical, then +Z, so look-at never degenerates and the shadow map
    /// does not spin as the light passes overhead.
    pub fn shadow_up(&self) -> Vec3 {
        let d = self.travel_dir();
        if d.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y }
    }

    fn travel_dir(&self) -> Vec3 {
        self.direction.try_normalize().unwrap_or(Vec3::NEG_Y)
    }

    /// Light view-projection for a shadow map covering `bounds`: an
    /// orthographic box around the bounds' bounding sphere (radius r, 0.5%
    /// margin), seen along `direction`, with near = 0 and far = 2r. Fitting
    /// the sphere instead of the box keeps the texel footprint constant as
    /// the light rotates. Output is GL clip space (z in -1..1); map it to
    /// 0..1 in the shader with `* 0.5 + 0.5`.
    pub fn shadow_view_projection(&self, bounds: &Aabb) -> Mat4 {
        let (center, radius) = if bounds.is_empty() {
            (Vec3::ZERO, 1.0)
        } else {
            let r = bounds.bounding_radius();
            (bounds.center(), if r > 1e-6 { r } else { 1.0 })
        };
        let r = radius * 1.005;
        let dir = self.travel_dir();
        let eye = center - dir * r;
        let view = view::look_to_mat4(eye, dir, self.shadow_up());
        let proj = opengl::orthographic(-r, r, -r, r, 0.0, 2.0 * r);
        proj * view
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn to_light_is_minus_direction() {
        let l = DirectionalLight::from_angles(0.0, 90.0);
        assert!(l.direction.abs_diff_eq(Vec3::NEG_Y, 1e-6));
        assert!(l.to_light().abs_diff_eq(Vec3::Y, 1e-6));
        let l = DirectionalLight::from_angles(90.0, 0.0);
        assert!(l.to_light().abs_diff_eq(Vec3::X, 1e-6));
        let l = DirectionalLight {
            direction: Vec3::new(0.0, -2.0, 0.0),
            ..Default::default()
        };
        assert!(l.to_light().abs_diff_eq(Vec3::Y, 1e-6));
    }

    #[test]
    fn shadow_box_fits_bounds() {
        let b = Aabb::new(Vec3::new(-1.0, 0.0, -2.0), Vec3::new(3.0, 2.0, 2.0));
        for (az, el) in [(30.0, 40.0), (0.0, 90.0), (123.0, -89.9), (200.0, 5.0)] {
            let l = DirectionalLight::from_angles(az, el);
            let m = l.shadow_view_projection(&b);
            assert!(m.is_finite());
            for c in b.corners() {
                let p = m.project_point3(c);
                assert!(p.abs().max_element() <= 1.0 + 1e-5, "{az} {el}: {p}");
            }
            // The sphere touches the box edges: tight within the margin.
            let r = b.bounding_radius();
            let edge = b.center() + l.shadow_up().cross(l.direction).normalize() * r;
            let p = m.project_point3(edge);
            assert!(p.x.abs() > 0.99 || p.y.abs() > 0.99, "not tight: {p}");
            // Closer to the light means smaller depth.
            let near = m.project_point3(b.center() + l.to_light() * 0.5);
            let far = m.project_point3(b.center() - l.to_light() * 0.5);
            assert!(near.z < far.z);
        }
    }

    #[test]
    fn shadow_of_empty_bounds_is_finite() {
        let m = DirectionalLight::default().shadow_view_projection(&Aabb::EMPTY);
        assert!(m.is_finite());
    }
}

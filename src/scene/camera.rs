//! An orbit camera for inspecting one model: the eye moves on a sphere
//! around a target.
//!
//! Angles: yaw turns about world +Y, pitch raises the eye. At yaw = 0,
//! pitch = 0 the eye is on +Z of the target, looking toward -Z; yaw = 90°
//! puts it on +X; positive pitch puts it above the target (looking down).
//! Pitch is clamped to ±89° so the view never aligns with the +Y up vector.
//! Matrices are right-handed with GL clip space (z in -1..1).

use glam::camera::rh::{proj::opengl, view};
use glam::{Mat4, Vec3};

/// Pitch limit in degrees, short of the poles where look-at degenerates.
pub const MAX_PITCH_DEG: f32 = 89.0;
/// Smallest orbit distance [`OrbitCamera::zoom`] allows.
pub const MIN_DISTANCE: f32 = 1e-3;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitCamera {
    pub target: Vec3,
    pub distance: f32,
    pub yaw_deg: f32,
    pub pitch_deg: f32,
    /// The field of view across the view's height, or its width when that
    /// is the narrower side.
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            target: Vec3::ZERO,
            distance: 3.0,
            yaw_deg: 0.0,
            pitch_deg: 0.0,
            fov_y_deg: 45.0,
            near: 0.05,
            far: 100.0,
        }
    }
}

impl OrbitCamera {
    /// Unit vector from the target toward the eye.
    pub fn offset_dir(&self) -> Vec3 {
        let (sy, cy) = self.yaw_deg.to_radians().sin_cos();
        let (sp, cp) = self.pitch_deg.to_radians().sin_cos();
        Vec3::new(cp * sy, sp, cp * cy)
    }

    pub fn eye(&self) -> Vec3 {
        self.target + self.offset_dir() * self.distance
    }

    /// Unit view direction (eye toward target).
    pub fn forward(&self) -> Vec3 {
        -self.offset_dir()
    }

    /// Camera right vector in world space (always horizontal).
    pub fn right(&self) -> Vec3 {
        let (sy, cy) = self.yaw_deg.to_radians().sin_cos();
        Vec3::new(cy, 0.0, -sy)
    }

    /// Camera up vector in world space.
    pub fn up(&self) -> Vec3 {
        self.right().cross(self.forward())
    }

    pub fn view(&self) -> Mat4 {
        view::look_at_mat4(self.eye(), self.target, Vec3::Y)
    }

    pub fn projection(&self, aspect: f32) -> Mat4 {
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        // The field of view spans the view's narrower side, so a tall view
        // (a comparison pane) frames the scene as a wide one does.
        let half = (self.fov_y_deg.to_radians() * 0.5).tan();
        let fov_y = if aspect < 1.0 {
            2.0 * (half / aspect).atan()
        } else {
            self.fov_y_deg.to_radians()
        };
        opengl::perspective(fov_y, aspect, self.near, self.far)
    }

    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    /// Adds to yaw and pitch (degrees); pitch is clamped, yaw wraps to
    /// [0, 360) so it does not grow without bound.
    pub fn orbit(&mut self, dyaw_deg: f32, dpitch_deg: f32) {
        self.yaw_deg = (self.yaw_deg + dyaw_deg).rem_euclid(360.0);
        self.pitch_deg = (self.pitch_deg + dpitch_deg).clamp(-MAX_PITCH_DEG, MAX_PITCH_DEG);
    }

    /// Multiplies the distance (factor < 1 moves closer).
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).max(MIN_DISTANCE);
        }
    }

    /// Moves the target (and eye) in the view plane. `dx`, `dy` are in units
    /// of the orbit distance, so panning feels the same at any zoom:
    /// `target += (right * dx + up * dy) * distance`.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        self.target += (self.right() * dx + self.up() * dy) * self.distance;
    }

    /// Points the camera at a sphere and backs off until it fits the
    /// vertical field of view; near/far bracket it.
    pub fn frame(&mut self, center: Vec3, radius: f32) {
        let radius = if radius.is_finite() && radius > 0.0 {
            radius
        } else {
            1.0
        };
        self.target = center;
        let half = (self.fov_y_deg.to_radians() * 0.5).max(1e-3);
        self.distance = radius / half.sin();
        self.near = (self.distance - radius).max(self.distance * 1e-3) * 0.5;
        self.far = (self.distance + radius) * 2.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angle_convention() {
        let mut c = OrbitCamera {
            distance: 2.0,
            ..Default::default()
        };
        assert!(c.eye().abs_diff_eq(Vec3::new(0.0, 0.0, 2.0), 1e-6));
        c.yaw_deg = 90.0;
        assert!(c.eye().abs_diff_eq(Vec3::new(2.0, 0.0, 0.0), 1e-5));
        c.yaw_deg = 0.0;
        c.pitch_deg = 30.0;
        assert!(c.eye().y > 0.0);
        assert!((c.eye().length() - 2.0).abs() < 1e-5);
    }

    #[test]
    fn view_maps_target_in_front() {
        let c = OrbitCamera {
            target: Vec3::new(1.0, 2.0, 3.0),
            yaw_deg: 37.0,
            pitch_deg: -20.0,
            ..Default::default()
        };
        let v = c.view().transform_point3(c.target);
        assert!(v.abs_diff_eq(Vec3::new(0.0, 0.0, -c.distance), 1e-5), "{v}");
        // Right and up in world space map to +X and +Y in view space.
        let r = c.view().transform_vector3(c.right());
        let u = c.view().transform_vector3(c.up());
        assert!(r.abs_diff_eq(Vec3::X, 1e-5) && u.abs_diff_eq(Vec3::Y, 1e-5));
    }

    #[test]
    fn projection_is_gl_clip_space() {
        let c = OrbitCamera::default();
        let p = c.projection(1.5);
        let near = p.project_point3(Vec3::new(0.0, 0.0, -c.near));
        let far = p.project_point3(Vec3::new(0.0, 0.0, -c.far));
        assert!((near.z + 1.0).abs() < 1e-4 && (far.z - 1.0).abs() < 1e-4);
        let top = (c.fov_y_deg.to_radians() * 0.5).tan();
        let edge = p.project_point3(Vec3::new(0.0, top, -1.0));
        assert!((edge.y - 1.0).abs() < 1e-5);
    }

    #[test]
    fn a_tall_view_keeps_the_field_of_view_across_its_width() {
        let c = OrbitCamera::default();
        let side = (c.fov_y_deg.to_radians() * 0.5).tan();
        let edge = c.projection(0.5).project_point3(Vec3::new(side, 0.0, -1.0));
        assert!((edge.x - 1.0).abs() < 1e-5, "{edge}");
    }

    #[test]
    fn orbit_clamps_zoom_and_pan() {
        let mut c = OrbitCamera::default();
        c.orbit(370.0, 200.0);
        assert!((c.yaw_deg - 10.0).abs() < 1e-4);
        assert_eq!(c.pitch_deg, MAX_PITCH_DEG);
        c.orbit(0.0, -500.0);
        assert_eq!(c.pitch_deg, -MAX_PITCH_DEG);
        assert!(c.view().is_finite());
        let d = c.distance;
        c.zoom(0.5);
        assert!((c.distance - d * 0.5).abs() < 1e-6);
        c.zoom(0.0);
        assert!((c.distance - d * 0.5).abs() < 1e-6);
        c.zoom(1e-9);
        assert_eq!(c.distance, MIN_DISTANCE);

        let mut c = OrbitCamera::default();
        c.pan(0.5, 0.0);
        assert!(c.target.abs_diff_eq(Vec3::new(1.5, 0.0, 0.0), 1e-5));
        c.pan(0.0, 1.0);
        assert!(c.target.abs_diff_eq(Vec3::new(1.5, 3.0, 0.0), 1e-5));
    }

    #[test]
    fn frame_fits_sphere() {
        let mut c = OrbitCamera::default();
        c.frame(Vec3::ONE, 2.0);
        assert!(c.near < c.distance - 2.0 && c.far > c.distance + 2.0);
        let half = (c.fov_y_deg.to_radians() * 0.5).sin();
        assert!((2.0 / c.distance - half).abs() < 1e-5);
    }
}

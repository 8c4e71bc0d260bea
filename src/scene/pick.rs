//! Which node a ray from the camera hits first: the click-to-select of the
//! view. Exact against the triangles (a sphere's bounding box covers its
//! neighbours' corners in a tight grid), with each node's box tested first
//! so that a click costs a few boxes and the triangles of one or two meshes.
//!
//! The geometry is the scene's as loaded; a vertex shader that moves
//! vertices is not followed (the picture may differ from the pick).

use glam::{Mat4, Vec3, Vec4Swizzles};

use super::bounds::Aabb;
use super::mesh::MeshData;
use super::storage::SceneStorage;

/// A half-line in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    pub origin: Vec3,
    /// Not necessarily of unit length: distances are in its units.
    pub direction: Vec3,
}

impl Ray {
    /// The ray through a point of the view, given in normalized device
    /// coordinates (`-1..1`, y up), for a view-projection matrix.
    pub fn through_ndc(view_projection: &Mat4, ndc: [f32; 2]) -> Option<Ray> {
        let inverse = view_projection.inverse();
        let unproject = |z: f32| {
            let p = inverse * glam::Vec4::new(ndc[0], ndc[1], z, 1.0);
            (p.w.abs() > f32::EPSILON).then(|| p.xyz() / p.w)
        };
        let (near, far) = (unproject(-1.0)?, unproject(1.0)?);
        let direction = far - near;
        (direction.is_finite() && direction.length_squared() > 0.0).then_some(Ray {
            origin: near,
            direction,
        })
    }

    fn transformed(&self, m: &Mat4) -> Ray {
        Ray {
            origin: m.transform_point3(self.origin),
            direction: m.transform_vector3(self.direction),
        }
    }

    /// Where the ray enters the box, as a parameter along it (0 when it
    /// starts inside); `None` when it misses.
    fn enters(&self, b: &Aabb) -> Option<f32> {
        let (mut lo, mut hi) = (0.0f32, f32::INFINITY);
        for axis in 0..3 {
            let (o, d) = (self.origin[axis], self.direction[axis]);
            let (min, max) = (b.min[axis], b.max[axis]);
            if d.abs() < f32::EPSILON {
                if o < min || o > max {
                    return None;
                }
                continue;
            }
            let (a, c) = ((min - o) / d, (max - o) / d);
            lo = lo.max(a.min(c));
            hi = hi.min(a.max(c));
            if lo > hi {
                return None;
            }
        }
        Some(lo)
    }

    /// The nearest triangle of `mesh` the ray crosses (either face): the
    /// parameter along the ray, and the triangle's index.
    fn nearest_triangle(&self, mesh: &MeshData) -> Option<(f32, usize)> {
        let vertex = |i: u32| mesh.positions.get(i as usize).map(|p| Vec3::from(*p));
        mesh.indices
            .chunks_exact(3)
            .enumerate()
            .filter_map(|(i, t)| {
                let at = self.crosses(vertex(t[0])?, vertex(t[1])?, vertex(t[2])?)?;
                Some((at, i))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// Möller–Trumbore: the parameter where the ray crosses triangle `abc`.
    fn crosses(&self, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
        let (e1, e2) = (b - a, c - a);
        let p = self.direction.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-12 {
            return None;
        }
        let s = self.origin - a;
        let u = s.dot(p) / det;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(e1);
        let v = self.direction.dot(q) / det;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = e2.dot(q) / det;
        (t >= 0.0).then_some(t)
    }
}

/// The node with geometry that `ray` hits first, if any.
pub fn pick(scene: &SceneStorage, ray: Ray) -> Option<usize> {
    hit(scene, ray).map(|h| h.node)
}

/// What a ray hits first: the node and which of its mesh's triangles (its
/// index in the triangle list, as `gl_PrimitiveID` counts them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub node: usize,
    pub triangle: usize,
}

/// The node and triangle `ray` hits first, if any.
pub fn hit(scene: &SceneStorage, ray: Ray) -> Option<Hit> {
    let mut best: Option<(f32, Hit)> = None;
    for (index, node) in scene.nodes.iter().enumerate() {
        let Some(mesh) = node.geometry.and_then(|g| scene.geometries.get(g)) else {
            continue;
        };
        let to_object = node.world.inverse();
        if !to_object.is_finite() {
            continue;
        }
        // The same parameter in both spaces: the map is affine.
        let local = ray.transformed(&to_object);
        let nearer = |t: f32| best.is_none_or(|(b, _)| t < b);
        if !local.enters(&mesh.bounds()).is_some_and(nearer) {
            continue;
        }
        if let Some((t, triangle)) = local.nearest_triangle(mesh).filter(|&(t, _)| nearer(t)) {
            best = Some((
                t,
                Hit {
                    node: index,
                    triangle,
                },
            ));
        }
    }
    best.map(|(_, hit)| hit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::storage::{Node, Transform};

    fn quad() -> MeshData {
        MeshData {
            name: "quad".into(),
            positions: vec![
                [-1.0, -1.0, 0.0],
                [1.0, -1.0, 0.0],
                [1.0, 1.0, 0.0],
                [-1.0, 1.0, 0.0],
            ],
            indices: vec![0, 1, 2, 0, 2, 3],
            ..MeshData::default()
        }
    }

    fn scene_of(positions: &[Vec3]) -> SceneStorage {
        let mut scene = SceneStorage::default();
        scene.geometries.push(quad());
        for (k, p) in positions.iter().enumerate() {
            scene.nodes.push(Node {
                name: format!("n{k}"),
                local: Transform::from_translation(*p),
                world: Mat4::IDENTITY,
                parent: None,
                children: Vec::new(),
                geometry: Some(0),
                material: None,
            });
        }
        scene.update_world_transforms();
        scene
    }

    fn down_z(x: f32, y: f32) -> Ray {
        Ray {
            origin: Vec3::new(x, y, 10.0),
            direction: Vec3::new(0.0, 0.0, -1.0),
        }
    }

    #[test]
    fn the_nearest_node_under_the_ray_wins() {
        // Two quads one behind the other, a third to the side.
        let scene = scene_of(&[
            Vec3::new(0.0, 0.0, -2.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(5.0, 0.0, 0.0),
        ]);
        assert_eq!(pick(&scene, down_z(0.5, 0.5)), Some(1));
        assert_eq!(pick(&scene, down_z(5.2, -0.9)), Some(2));
        assert_eq!(pick(&scene, down_z(2.5, 0.0)), None);
        // Pointing away: nothing behind the origin counts.
        let away = Ray {
            direction: Vec3::new(0.0, 0.0, 1.0),
            ..down_z(0.0, 0.0)
        };
        assert_eq!(pick(&scene, away), None);
    }

    #[test]
    fn scaled_and_rotated_nodes_are_hit_where_they_are_drawn() {
        let mut scene = scene_of(&[Vec3::ZERO]);
        scene.nodes[0].local.scale = Vec3::splat(3.0);
        scene.nodes[0].local.rotation_euler_deg = Vec3::new(0.0, 0.0, 45.0);
        scene.update_world_transforms();
        // The rotated square's corner reaches (0, 3·√2) on the y axis.
        assert_eq!(pick(&scene, down_z(0.0, 4.0)), Some(0));
        assert_eq!(pick(&scene, down_z(0.0, 4.3)), None);
        assert_eq!(pick(&scene, down_z(2.9, 2.9)), None);
    }

    #[test]
    fn a_ray_through_the_centre_of_the_view_looks_where_the_camera_looks() {
        let eye = Vec3::new(0.0, 0.0, 5.0);
        let view = glam::camera::rh::view::look_at_mat4(eye, Vec3::ZERO, Vec3::Y);
        let projection = glam::camera::rh::proj::opengl::perspective(1.0, 1.5, 0.1, 100.0);
        let ray = Ray::through_ndc(&(projection * view), [0.0, 0.0]).unwrap();
        let d = ray.direction.normalize();
        assert!((d - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-4, "{d}");
        assert!((ray.origin - Vec3::new(0.0, 0.0, 4.9)).length() < 1e-3);
        // The view's right edge: the ray leans right by the half-width.
        let edge = Ray::through_ndc(&(projection * view), [1.0, 0.0]).unwrap();
        let lean = edge.direction.x / -edge.direction.z;
        assert!((lean - 1.5 * 0.5f32.tan()).abs() < 1e-4, "{lean}");
    }
}

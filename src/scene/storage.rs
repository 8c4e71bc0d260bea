//! The data-oriented scene: flat arrays of geometries, materials and nodes
//! that refer to each other by index.
//!
//! Nodes are kept in topological order (a parent's index is always smaller
//! than its children's), so world transforms are one forward pass over the
//! array with no recursion and no visited set, and a GL assembler can upload
//! the arrays as they are.

use glam::{EulerRot, Mat4, Quat, Vec3};
use thiserror::Error;

use super::bounds::Aabb;
use super::material::Material;
use super::mesh::MeshData;

/// A local transform as edited in the UI.
///
/// `matrix() = T * R * S`, with `R = Rx * Ry * Rz` (glam's intrinsic
/// `EulerRot::XYZ`): a vector is rotated about Z first, then Y, then X, all
/// in the parent frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    pub translation: Vec3,
    /// Euler angles in degrees, order as above.
    pub rotation_euler_deg: Vec3,
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        translation: Vec3::ZERO,
        rotation_euler_deg: Vec3::ZERO,
        scale: Vec3::ONE,
    };

    pub fn from_translation(translation: Vec3) -> Self {
        Self {
            translation,
            ..Self::IDENTITY
        }
    }

    pub fn rotation(&self) -> Quat {
        let r = self.rotation_euler_deg;
        Quat::from_euler(
            EulerRot::XYZ,
            r.x.to_radians(),
            r.y.to_radians(),
            r.z.to_radians(),
        )
    }

    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation(), self.translation)
    }
}

/// One entry of the hierarchy. `world` is derived state, refreshed by
/// [`SceneStorage::update_world_transforms`].
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    pub name: String,
    pub local: Transform,
    pub world: Mat4,
    pub parent: Option<usize>,
    pub children: Vec<usize>,
    /// Index into [`SceneStorage::geometries`]; `None` for a pure group.
    pub geometry: Option<usize>,
    /// Index into [`SceneStorage::materials`]; `None` means
    /// [`Material::default`].
    pub material: Option<usize>,
}

#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum SceneError {
    /// The parent must already exist: that keeps parents before children.
    #[error("node {child}: parent {parent} does not precede it (parents must be added first)")]
    ParentOrder { child: usize, parent: usize },
    #[error("node {0} does not exist")]
    NoSuchNode(usize),
    #[error("geometry {0} does not exist")]
    NoSuchGeometry(usize),
    #[error("material {0} does not exist")]
    NoSuchMaterial(usize),
}

/// Where the arrays of a merged scene start inside the target scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MergeOffsets {
    pub geometry: usize,
    pub material: usize,
    pub node: usize,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneStorage {
    pub geometries: Vec<MeshData>,
    pub materials: Vec<Material>,
    pub nodes: Vec<Node>,
}

impl SceneStorage {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn add_geometry(&mut self, mesh: MeshData) -> usize {
        self.geometries.push(mesh);
        self.geometries.len() - 1
    }

    pub fn add_material(&mut self, material: Material) -> usize {
        self.materials.push(material);
        self.materials.len() - 1
    }

    /// Appends a node and returns its index.
    ///
    /// # Panics
    /// If `parent`, `geometry` or `material` do not exist yet; use
    /// [`SceneStorage::try_add_node`] to get an error instead. A parent that
    /// does not exist yet would break the parent-before-child order, so an
    /// out-of-order add is rejected rather than silently reordered.
    pub fn add_node(
        &mut self,
        name: impl Into<String>,
        parent: Option<usize>,
        local: Transform,
        geometry: Option<usize>,
        material: Option<usize>,
    ) -> usize {
        match self.try_add_node(name, parent, local, geometry, material) {
            Ok(i) => i,
            Err(e) => panic!("add_node: {e}"),
        }
    }

    /// Like [`SceneStorage::add_node`], with bad indices reported as errors.
    /// The new node's `world` is computed immediately from its parent's.
    pub fn try_add_node(
        &mut self,
        name: impl Into<String>,
        parent: Option<usize>,
        local: Transform,
        geometry: Option<usize>,
        material: Option<usize>,
    ) -> Result<usize, SceneError> {
        let index = self.nodes.len();
        if let Some(p) = parent
            && p >= index
        {
            return Err(SceneError::ParentOrder {
                child: index,
                parent: p,
            });
        }
        if let Some(g) = geometry
            && g >= self.geometries.len()
        {
            return Err(SceneError::NoSuchGeometry(g));
        }
        if let Some(m) = material
            && m >= self.materials.len()
        {
            return Err(SceneError::NoSuchMaterial(m));
        }
        let parent_world = parent.map_or(Mat4::IDENTITY, |p| self.nodes[p].world);
        self.nodes.push(Node {
            name: name.into(),
            local,
            world: parent_world * local.matrix(),
            parent,
            children: Vec::new(),
            geometry,
            material,
        });
        if let Some(p) = parent {
            self.nodes[p].children.push(index);
        }
        Ok(index)
    }

    /// Moves `child` under `new_parent` (or to the root). Only parents with a
    /// smaller index are accepted, which keeps the order invariant and makes
    /// cycles impossible; anything else is rejected with
    /// [`SceneError::ParentOrder`] and the scene is left unchanged.
    /// World transforms are stale afterwards until the next update.
    pub fn set_parent(
        &mut self,
        child: usize,
        new_parent: Option<usize>,
    ) -> Result<(), SceneError> {
        if child >= self.nodes.len() {
            return Err(SceneError::NoSuchNode(child));
        }
        if let Some(p) = new_parent
            && p >= child
        {
            return Err(SceneError::ParentOrder { child, parent: p });
        }
        if let Some(old) = self.nodes[child].parent {
            self.nodes[old].children.retain(|&c| c != child);
        }
        self.nodes[child].parent = new_parent;
        if let Some(p) = new_parent {
            self.nodes[p].children.push(child);
        }
        Ok(())
    }

    /// Recomputes every `world` as `parent.world * local.matrix()` in one
    /// forward pass; correct because parents precede children.
    pub fn update_world_transforms(&mut self) {
        for i in 0..self.nodes.len() {
            let local = self.nodes[i].local.matrix();
            let world = match self.nodes[i].parent {
                Some(p) => {
                    debug_assert!(p < i, "node order invariant broken");
                    self.nodes[p].world * local
                }
                None => local,
            };
            self.nodes[i].world = world;
        }
    }

    /// World-space bounds of every node with geometry, from the current
    /// `world` matrices (call [`SceneStorage::update_world_transforms`]
    /// after edits). Empty when nothing has geometry.
    pub fn bounds(&self) -> Aabb {
        let mut out = Aabb::EMPTY;
        for n in &self.nodes {
            if let Some(g) = n.geometry {
                out = out.union(&self.geometries[g].bounds().transformed(&n.world));
            }
        }
        out
    }

    pub fn roots(&self) -> impl Iterator<Item = usize> + '_ {
        self.nodes
            .iter()
            .enumerate()
            .filter(|(_, n)| n.parent.is_none())
            .map(|(i, _)| i)
    }

    pub fn find_node(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.name == name)
    }

    /// The material a node is drawn with (the default for `None`).
    pub fn material_of(&self, node: usize) -> std::borrow::Cow<'_, Material> {
        match self.nodes[node].material {
            Some(m) => std::borrow::Cow::Borrowed(&self.materials[m]),
            None => std::borrow::Cow::Owned(Material::default()),
        }
    }

    /// Appends `other`, remapping its indices; its roots are attached under
    /// `parent` (which must exist) or stay roots. Order is preserved because
    /// every appended node lands after all existing ones. World transforms
    /// are recomputed.
    pub fn merge(
        &mut self,
        other: SceneStorage,
        parent: Option<usize>,
    ) -> Result<MergeOffsets, SceneError> {
        let offsets = MergeOffsets {
            geometry: self.geometries.len(),
            material: self.materials.len(),
            node: self.nodes.len(),
        };
        if let Some(p) = parent
            && p >= offsets.node
        {
            return Err(SceneError::NoSuchNode(p));
        }
        self.geometries.extend(other.geometries);
        self.materials.extend(other.materials);
        for mut n in other.nodes {
            let index = self.nodes.len();
            n.parent = match n.parent {
                Some(p) => Some(p + offsets.node),
                None => {
                    if let Some(p) = parent {
                        self.nodes[p].children.push(index);
                    }
                    parent
                }
            };
            for c in &mut n.children {
                *c += offsets.node;
            }
            n.geometry = n.geometry.map(|g| g + offsets.geometry);
            n.material = n.material.map(|m| m + offsets.material);
            self.nodes.push(n);
        }
        self.update_world_transforms();
        Ok(offsets)
    }
}

#[cfg(test)]
mod tests {
    use super::super::mesh;
    use super::*;

    fn approx(a: Mat4, b: Mat4) -> bool {
        a.abs_diff_eq(b, 1e-5)
    }

    #[test]
    fn transform_matrix_order() {
        let t = Transform {
            translation: Vec3::new(1.0, 2.0, 3.0),
            rotation_euler_deg: Vec3::new(0.0, 90.0, 0.0),
            scale: Vec3::splat(2.0),
        };
        // Scale, then rotate +X to -Z about Y, then translate.
        let p = t.matrix().transform_point3(Vec3::X);
        assert!(p.abs_diff_eq(Vec3::new(1.0, 2.0, 1.0), 1e-5), "{p}");
        let r = Transform {
            rotation_euler_deg: Vec3::new(30.0, 40.0, 50.0),
            ..Transform::IDENTITY
        };
        let expected = Mat4::from_rotation_x(30f32.to_radians())
            * Mat4::from_rotation_y(40f32.to_radians())
            * Mat4::from_rotation_z(50f32.to_radians());
        assert!(approx(r.matrix(), expected));
    }

    #[test]
    fn three_level_hierarchy() {
        let mut s = SceneStorage::new();
        let root_t = Transform::from_translation(Vec3::new(10.0, 0.0, 0.0));
        let mid_t = Transform {
            rotation_euler_deg: Vec3::new(0.0, 0.0, 90.0),
            ..Transform::IDENTITY
        };
        let leaf_t = Transform {
            translation: Vec3::new(1.0, 0.0, 0.0),
            scale: Vec3::splat(3.0),
            ..Transform::IDENTITY
        };
        let root = s.add_node("root", None, root_t, None, None);
        let mid = s.add_node("mid", Some(root), mid_t, None, None);
        let leaf = s.add_node("leaf", Some(mid), leaf_t, None, None);
        assert_eq!(s.nodes[root].children, [mid]);
        assert_eq!(s.nodes[mid].children, [leaf]);

        // Scramble the cache, then one pass must rebuild it.
        for n in &mut s.nodes {
            n.world = Mat4::ZERO;
        }
        s.update_world_transforms();
        let expected = root_t.matrix() * mid_t.matrix() * leaf_t.matrix();
        assert!(approx(s.nodes[leaf].world, expected));
        // Leaf origin: (1,0,0) rotated 90 degrees about Z is (0,1,0), then +10 x.
        let o = s.nodes[leaf].world.transform_point3(Vec3::ZERO);
        assert!(o.abs_diff_eq(Vec3::new(10.0, 1.0, 0.0), 1e-5), "{o}");

        // Editing a parent's local propagates down.
        s.nodes[root].local.translation = Vec3::ZERO;
        s.update_world_transforms();
        let o = s.nodes[leaf].world.transform_point3(Vec3::ZERO);
        assert!(o.abs_diff_eq(Vec3::new(0.0, 1.0, 0.0), 1e-5));
    }

    #[test]
    fn out_of_order_add_and_bad_reparent_are_rejected() {
        let mut s = SceneStorage::new();
        let a = s.add_node("a", None, Transform::IDENTITY, None, None);
        let b = s.add_node("b", Some(a), Transform::IDENTITY, None, None);
        assert_eq!(
            s.try_add_node("c", Some(5), Transform::IDENTITY, None, None),
            Err(SceneError::ParentOrder {
                child: 2,
                parent: 5
            })
        );
        assert_eq!(
            s.try_add_node("c", None, Transform::IDENTITY, Some(0), None),
            Err(SceneError::NoSuchGeometry(0))
        );
        assert_eq!(s.nodes.len(), 2);
        // Making a a child of b would put a parent after its child (a cycle here).
        assert_eq!(
            s.set_parent(a, Some(b)),
            Err(SceneError::ParentOrder {
                child: a,
                parent: b
            })
        );
        assert_eq!(
            s.set_parent(b, Some(b)),
            Err(SceneError::ParentOrder {
                child: b,
                parent: b
            })
        );
        assert_eq!(s.nodes[a].parent, None);
        // A legal reparent keeps children lists consistent.
        let c = s.add_node("c", None, Transform::IDENTITY, None, None);
        s.set_parent(c, Some(b)).unwrap();
        assert_eq!(s.nodes[b].children, [c]);
        s.set_parent(c, Some(a)).unwrap();
        assert_eq!(s.nodes[b].children, Vec::<usize>::new());
        assert_eq!(s.nodes[a].children, [b, c]);
    }

    #[test]
    #[should_panic(expected = "parent")]
    fn add_node_panics_on_missing_parent() {
        let mut s = SceneStorage::new();
        s.add_node("x", Some(0), Transform::IDENTITY, None, None);
    }

    #[test]
    fn world_bounds() {
        let mut s = SceneStorage::new();
        assert!(s.bounds().is_empty());
        let g = s.add_geometry(mesh::cube(2.0));
        let root = s.add_node(
            "r",
            None,
            Transform::from_translation(Vec3::new(5.0, 0.0, 0.0)),
            None,
            None,
        );
        s.add_node(
            "c",
            Some(root),
            Transform {
                scale: Vec3::new(1.0, 2.0, 1.0),
                ..Transform::IDENTITY
            },
            Some(g),
            None,
        );
        let b = s.bounds();
        assert!(b.min.abs_diff_eq(Vec3::new(4.0, -2.0, -1.0), 1e-5));
        assert!(b.max.abs_diff_eq(Vec3::new(6.0, 2.0, 1.0), 1e-5));
    }

    #[test]
    fn merge_remaps_indices() {
        let mut a = SceneStorage::new();
        a.add_geometry(mesh::cube(1.0));
        a.add_material(Material::named("a"));
        let holder = a.add_node(
            "holder",
            None,
            Transform::from_translation(Vec3::Y),
            None,
            None,
        );

        let mut b = SceneStorage::new();
        let g = b.add_geometry(mesh::plane(1.0, 1.0, 1));
        let m = b.add_material(Material::named("b"));
        let r = b.add_node("br", None, Transform::IDENTITY, None, None);
        b.add_node("bc", Some(r), Transform::IDENTITY, Some(g), Some(m));

        let off = a.merge(b, Some(holder)).unwrap();
        assert_eq!(
            off,
            MergeOffsets {
                geometry: 1,
                material: 1,
                node: 1
            }
        );
        assert_eq!(a.nodes[1].parent, Some(holder));
        assert_eq!(a.nodes[holder].children, [1]);
        assert_eq!(a.nodes[1].children, [2]);
        assert_eq!(a.nodes[2].parent, Some(1));
        assert_eq!(a.nodes[2].geometry, Some(1));
        assert_eq!(a.nodes[2].material, Some(1));
        assert_eq!(a.material_of(2).name, "b");
        assert!(
            a.nodes[2]
                .world
                .transform_point3(Vec3::ZERO)
                .abs_diff_eq(Vec3::Y, 1e-6)
        );
        for (i, n) in a.nodes.iter().enumerate() {
            assert!(n.parent.is_none_or(|p| p < i));
        }
        assert!(a.merge(SceneStorage::new(), Some(99)).is_err());
    }
}

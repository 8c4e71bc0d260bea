//! The classic PBR test chart: a grid of spheres sweeping metallic across
//! columns and roughness down rows, to compare lighting models side by side.

use glam::Vec3;

use super::material::Material;
use super::mesh;
use super::storage::{SceneStorage, Transform};

/// Roughness floor of the grid. GGX at roughness 0 is a delta lobe: point
/// and directional lights produce no visible highlight (or NaN/inf from the
/// `1 / (alpha^2 ...)` terms), so the "smooth" row uses this instead.
pub const MIN_ROUGHNESS: f32 = 0.05;

/// One sphere of the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridCell {
    pub row: u32,
    pub col: u32,
    pub transform: Transform,
    pub metallic: f32,
    pub roughness: f32,
}

/// Cells of a `rows` x `cols` grid in the XY plane (z = 0), centred on the
/// origin and facing a camera on +Z: column 0 on the left (-X) has
/// metallic 0, the last column 1; row 0 at the top (+Y) has roughness 0
/// (clamped to [`MIN_ROUGHNESS`]), the last row 1. Centres are `spacing`
/// apart. Returned row by row.
pub fn pbr_sphere_grid(rows: u32, cols: u32, spacing: f32) -> Vec<GridCell> {
    let ramp = |i: u32, n: u32| {
        if n > 1 {
            i as f32 / (n - 1) as f32
        } else {
            0.0
        }
    };
    let mut out = Vec::with_capacity((rows * cols) as usize);
    for row in 0..rows {
        for col in 0..cols {
            let x = (col as f32 - (cols as f32 - 1.0) * 0.5) * spacing;
            let y = ((rows as f32 - 1.0) * 0.5 - row as f32) * spacing;
            out.push(GridCell {
                row,
                col,
                transform: Transform::from_translation(Vec3::new(x, y, 0.0)),
                metallic: ramp(col, cols),
                roughness: ramp(row, rows).max(MIN_ROUGHNESS),
            });
        }
    }
    out
}

/// Adds the grid to `scene`: one shared sphere geometry of `radius`, one
/// material per cell (a copy of `base` with that cell's metallic and
/// roughness), and a group node "pbr_grid" (under `parent`) holding one
/// node per sphere. Returns the group node.
pub fn add_pbr_sphere_grid(
    scene: &mut SceneStorage,
    parent: Option<usize>,
    rows: u32,
    cols: u32,
    spacing: f32,
    radius: f32,
    base: &Material,
) -> usize {
    let sphere = scene.add_geometry(mesh::uv_sphere(radius, 64, 32));
    let group = scene.add_node("pbr_grid", parent, Transform::IDENTITY, None, None);
    for cell in pbr_sphere_grid(rows, cols, spacing) {
        let name = format!("sphere_r{}_c{}", cell.row, cell.col);
        let material = scene.add_material(Material {
            name: format!("{} m{:.2} r{:.2}", base.name, cell.metallic, cell.roughness),
            metallic: cell.metallic,
            roughness: cell.roughness,
            ..base.clone()
        });
        scene.add_node(
            name,
            Some(group),
            cell.transform,
            Some(sphere),
            Some(material),
        );
    }
    group
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_and_layout() {
        let cells = pbr_sphere_grid(7, 7, 2.0);
        assert_eq!(cells.len(), 49);
        let at = |r, c| cells.iter().find(|g| g.row == r && g.col == c).unwrap();
        assert_eq!(at(0, 0).metallic, 0.0);
        assert_eq!(at(0, 6).metallic, 1.0);
        assert_eq!(at(0, 3).roughness, MIN_ROUGHNESS);
        assert_eq!(at(6, 3).roughness, 1.0);
        assert!((at(3, 3).roughness - 0.5).abs() < 1e-6);
        // Left to right, top to bottom, centred.
        assert!(at(0, 0).transform.translation.x < at(0, 6).transform.translation.x);
        assert!(at(0, 0).transform.translation.y > at(6, 0).transform.translation.y);
        assert_eq!(at(3, 3).transform.translation, Vec3::ZERO);
        assert_eq!(at(0, 6).transform.translation, Vec3::new(6.0, 6.0, 0.0));
    }

    #[test]
    fn adds_nodes_sharing_one_sphere() {
        let mut s = SceneStorage::new();
        let g = add_pbr_sphere_grid(&mut s, None, 7, 7, 1.0, 0.4, &Material::default());
        assert_eq!(s.geometries.len(), 1);
        assert_eq!(s.materials.len(), 49);
        assert_eq!(s.nodes[g].children.len(), 49);
        for &c in &s.nodes[g].children {
            assert_eq!(s.nodes[c].geometry, Some(0));
        }
        let last = *s.nodes[g].children.last().unwrap();
        let m = &s.materials[s.nodes[last].material.unwrap()];
        assert_eq!((m.metallic, m.roughness), (1.0, 1.0));
        let b = s.bounds();
        assert!((b.max.x - 3.4).abs() < 1e-4 && (b.min.y + 3.4).abs() < 1e-4);
    }

    #[test]
    fn single_row_or_column() {
        let cells = pbr_sphere_grid(1, 1, 1.0);
        assert_eq!(cells[0].metallic, 0.0);
        assert_eq!(cells[0].roughness, MIN_ROUGHNESS);
        assert!(pbr_sphere_grid(0, 5, 1.0).is_empty());
    }
}

//! Triangle meshes on the CPU, built-in generators and tangent-frame helpers.
//!
//! Conventions (shared with the shaders):
//! - counter-clockwise triangles are front faces, normals point outward;
//! - tangents follow +u, bitangents +v; the generators build right-handed
//!   frames (`cross(T, B) == N`), [`generate_tangents`] keeps the handedness of
//!   the uv mapping in the sign of B (mirrored uvs give `cross(T, B) == -N`),
//!   so shaders should use the B attribute rather than rebuilding it;
//! - uvs have (0, 0) at the bottom-left of an image stored bottom row first.

use std::collections::HashMap;

use glam::{Vec2, Vec3};

use super::bounds::Aabb;

/// One vertex attribute inside [`MeshData::interleaved`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VertexAttribute {
    pub name: &'static str,
    /// `layout(location = N)` in the vertex shader.
    pub location: u32,
    pub components: u32,
    /// Offset from the start of a vertex, in floats (multiply by 4 for bytes).
    pub offset_floats: u32,
}

/// The interleaved vertex layout: position(3) normal(3) tangent(3)
/// bitangent(3) uv(2), locations 0..=4.
pub const VERTEX_LAYOUT: [VertexAttribute; 5] = [
    VertexAttribute {
        name: "position",
        location: 0,
        components: 3,
        offset_floats: 0,
    },
    VertexAttribute {
        name: "normal",
        location: 1,
        components: 3,
        offset_floats: 3,
    },
    VertexAttribute {
        name: "tangent",
        location: 2,
        components: 3,
        offset_floats: 6,
    },
    VertexAttribute {
        name: "bitangent",
        location: 3,
        components: 3,
        offset_floats: 9,
    },
    VertexAttribute {
        name: "uv",
        location: 4,
        components: 2,
        offset_floats: 12,
    },
];

/// A triangle list with separate attribute arrays (one entry per vertex).
///
/// Attribute arrays are either empty (absent) or as long as `positions`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    pub name: String,
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub tangents: Vec<[f32; 3]>,
    pub bitangents: Vec<[f32; 3]>,
    pub uvs: Vec<[f32; 2]>,
    /// Triangle list, three indices per triangle.
    pub indices: Vec<u32>,
}

impl MeshData {
    /// Floats per vertex in [`MeshData::interleaved`].
    pub const FLOATS_PER_VERTEX: usize = 14;
    /// Vertex stride in bytes for `glVertexAttribPointer`.
    pub const STRIDE_BYTES: usize = Self::FLOATS_PER_VERTEX * 4;

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Vertex data in the [`VERTEX_LAYOUT`] order, ready for one VBO.
    /// Absent attributes are written as zeros (loaded meshes always have
    /// normals and a tangent frame; see the loader).
    pub fn interleaved(&self) -> Vec<f32> {
        let n = self.vertex_count();
        let mut out = Vec::with_capacity(n * Self::FLOATS_PER_VERTEX);
        for i in 0..n {
            out.extend_from_slice(&self.interleaved_vertex(i));
        }
        out
    }

    /// One vertex of [`MeshData::interleaved`] (zeros past the end).
    pub fn interleaved_vertex(&self, i: usize) -> [f32; Self::FLOATS_PER_VERTEX] {
        let get3 = |v: &[[f32; 3]]| v.get(i).copied().unwrap_or([0.0; 3]);
        let mut out = [0.0; Self::FLOATS_PER_VERTEX];
        let parts = [
            get3(&self.positions),
            get3(&self.normals),
            get3(&self.tangents),
            get3(&self.bitangents),
        ];
        for (k, part) in parts.iter().enumerate() {
            out[k * 3..k * 3 + 3].copy_from_slice(part);
        }
        out[12..].copy_from_slice(&self.uvs.get(i).copied().unwrap_or([0.0; 2]));
        out
    }

    /// Object-space bounds of the positions.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.positions.iter().map(|p| Vec3::from(*p)))
    }

    /// Attribute names that are actually present, for the UI.
    pub fn present_attributes(&self) -> Vec<&'static str> {
        let n = self.vertex_count();
        let mut v = vec!["position"];
        for (name, len) in [
            ("normal", self.normals.len()),
            ("tangent", self.tangents.len()),
            ("bitangent", self.bitangents.len()),
            ("uv", self.uvs.len()),
        ] {
            if len == n && n > 0 {
                v.push(name);
            }
        }
        v
    }

    /// The attribute names of the interleaved layout, for the UI.
    pub fn attributes() -> &'static [&'static str] {
        &["position", "normal", "tangent", "bitangent", "uv"]
    }

    pub fn has_normals(&self) -> bool {
        !self.positions.is_empty() && self.normals.len() == self.positions.len()
    }

    pub fn has_uvs(&self) -> bool {
        !self.positions.is_empty() && self.uvs.len() == self.positions.len()
    }

    pub fn has_tangents(&self) -> bool {
        !self.positions.is_empty()
            && self.tangents.len() == self.positions.len()
            && self.bitangents.len() == self.positions.len()
    }

    /// Iterates triangles as index triples.
    pub fn triangles(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]])
    }

    fn pos(&self, i: u32) -> Vec3 {
        Vec3::from(self.positions[i as usize])
    }
}

/// A UV sphere centred on the origin.
///
/// `segments` (>= 3) runs around the Y axis, `rings` (>= 2) from pole to
/// pole. Positions are computed in f64 and lie on the analytic sphere; the
/// normal is the normalized position. The seam (u = 0 = 1) is duplicated and
/// faces -Z, away from a default camera on +Z; pole vertices are duplicated
/// per segment (u at the segment centre) and the degenerate pole triangles
/// are dropped.
///
/// uv: `u = 0.5 + atan2(x, z) / 2π`, `v = 0.5 + asin(y / r) / π`, so u
/// increases counter-clockwise seen from +Y and an image reads unmirrored
/// from outside. This is NOT the environment-map mapping in
/// [`super::env`] (that one is seen from inside).
pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> MeshData {
    use std::f64::consts::PI;
    let segments = segments.max(3);
    let rings = rings.max(2);
    let r = radius as f64;
    let mut m = MeshData {
        name: "uv_sphere".into(),
        ..Default::default()
    };
    for i in 0..=rings {
        let v = i as f64 / rings as f64;
        let theta = -PI / 2.0 + PI * v;
        for j in 0..=segments {
            let pole = i == 0 || i == rings;
            let u = if pole {
                // The j == segments pole copy is unused; keep its u in range.
                ((j as f64 + 0.5) / segments as f64).min(1.0)
            } else {
                j as f64 / segments as f64
            };
            let phi = -PI + 2.0 * PI * u;
            let (st, ct) = theta.sin_cos();
            let (sp, cp) = phi.sin_cos();
            let n = if i == 0 {
                [0.0, -1.0, 0.0]
            } else if i == rings {
                [0.0, 1.0, 0.0]
            } else {
                [ct * sp, st, ct * cp]
            };
            m.positions
                .push([(n[0] * r) as f32, (n[1] * r) as f32, (n[2] * r) as f32]);
            m.normals.push([n[0] as f32, n[1] as f32, n[2] as f32]);
            // d/dphi and d/dtheta of the position, normalized.
            m.tangents.push([cp as f32, 0.0, -sp as f32]);
            m.bitangents
                .push([(-st * sp) as f32, ct as f32, (-st * cp) as f32]);
            m.uvs.push([u as f32, v as f32]);
        }
    }
    let stride = segments + 1;
    for i in 0..rings {
        for j in 0..segments {
            let a = i * stride + j;
            let b = a + 1;
            let c = a + stride;
            let d = c + 1;
            if i == 0 {
                // a and b are both the south pole; a is the copy centred on
                // this segment's u.
                m.indices.extend_from_slice(&[a, d, c]);
            } else if i == rings - 1 {
                // c and d are both the north pole; likewise c.
                m.indices.extend_from_slice(&[a, b, c]);
            } else {
                m.indices.extend_from_slice(&[a, b, d, a, d, c]);
            }
        }
    }
    m
}

/// A plane in XZ facing +Y, centred on the origin, split into
/// `subdivisions` (>= 1) quads per side.
///
/// u runs along +X, v along -Z (so `cross(T, B) = +Y`); uv (0, 0) is the
/// (-x, +z) corner, the one nearest a default camera on +Z.
pub fn plane(size_x: f32, size_z: f32, subdivisions: u32) -> MeshData {
    let n = subdivisions.max(1);
    let mut m = MeshData {
        name: "plane".into(),
        ..Default::default()
    };
    for i in 0..=n {
        let v = i as f32 / n as f32;
        for j in 0..=n {
            let u = j as f32 / n as f32;
            m.positions
                .push([(u - 0.5) * size_x, 0.0, (0.5 - v) * size_z]);
            m.normals.push([0.0, 1.0, 0.0]);
            m.tangents.push([1.0, 0.0, 0.0]);
            m.bitangents.push([0.0, 0.0, -1.0]);
            m.uvs.push([u, v]);
        }
    }
    let stride = n + 1;
    for i in 0..n {
        for j in 0..n {
            let a = i * stride + j;
            let (b, c) = (a + 1, a + stride);
            let d = c + 1;
            m.indices.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    m
}

/// An axis-aligned cube of edge `size` centred on the origin, 4 vertices per
/// face so each face has its own normal and a full 0..1 uv square.
pub fn cube(size: f32) -> MeshData {
    let h = size * 0.5;
    // (normal, tangent); bitangent = normal x tangent keeps cross(T, B) = N.
    let faces = [
        (Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_X, Vec3::Z),
        (Vec3::Y, Vec3::X),
        (Vec3::NEG_Y, Vec3::X),
        (Vec3::Z, Vec3::X),
        (Vec3::NEG_Z, Vec3::NEG_X),
    ];
    let mut m = MeshData {
        name: "cube".into(),
        ..Default::default()
    };
    for (n, t) in faces {
        let b = n.cross(t);
        let base = m.positions.len() as u32;
        for (du, dv) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
            let p = (n + t * (2.0 * du - 1.0) + b * (2.0 * dv - 1.0)) * h;
            m.positions.push(p.to_array());
            m.normals.push(n.to_array());
            m.tangents.push(t.to_array());
            m.bitangents.push(b.to_array());
            m.uvs.push([du, dv]);
        }
        m.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    m
}

/// One triangle covering all of clip space; draw it with an identity
/// transform. uv is 0..1 over the visible square.
pub fn fullscreen_triangle() -> MeshData {
    MeshData {
        name: "fullscreen_triangle".into(),
        positions: vec![[-1.0, -1.0, 0.0], [3.0, -1.0, 0.0], [-1.0, 3.0, 0.0]],
        normals: vec![[0.0, 0.0, 1.0]; 3],
        tangents: vec![[1.0, 0.0, 0.0]; 3],
        bitangents: vec![[0.0, 1.0, 0.0]; 3],
        uvs: vec![[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]],
        indices: vec![0, 1, 2],
    }
}

/// Replaces the mesh by an unwelded copy with one face normal per triangle
/// (facets; models without normals get [`compute_smooth_normals`]).
/// Degenerate triangles get +Y. Tangents are cleared; call
/// [`generate_tangents`] afterwards.
pub fn compute_flat_normals(mesh: &mut MeshData) {
    let has_uvs = mesh.has_uvs();
    let mut positions = Vec::with_capacity(mesh.indices.len());
    let mut normals = Vec::with_capacity(mesh.indices.len());
    let mut uvs = Vec::new();
    for [a, b, c] in mesh.triangles() {
        let (pa, pb, pc) = (mesh.pos(a), mesh.pos(b), mesh.pos(c));
        let n = (pb - pa).cross(pc - pa).try_normalize().unwrap_or(Vec3::Y);
        for i in [a, b, c] {
            positions.push(mesh.positions[i as usize]);
            normals.push(n.to_array());
            if has_uvs {
                uvs.push(mesh.uvs[i as usize]);
            }
        }
    }
    mesh.indices = (0..positions.len() as u32).collect();
    mesh.positions = positions;
    mesh.normals = normals;
    mesh.uvs = uvs;
    mesh.tangents.clear();
    mesh.bitangents.clear();
}

/// The crease angle models without normals are smoothed with: edges
/// sharper than this stay hard (a cube keeps its faces, a sphere is round).
pub const SMOOTHING_CREASE_DEG: f32 = 60.0;

/// Gives a mesh without normals smooth ones: each corner's normal is the
/// area-weighted sum of the face normals around its position (vertices at
/// the same position count as one, so uv seams do not show) whose faces
/// lie within `crease_deg` of the corner's own face. A vertex whose
/// corners disagree (it sits on a crease) is split, one copy per normal.
/// Degenerate triangles get +Y. Tangents are cleared; call
/// [`generate_tangents`] afterwards.
pub fn compute_smooth_normals(mesh: &mut MeshData, crease_deg: f32) {
    let triangles: Vec<[u32; 3]> = mesh.triangles().collect();
    // The cross product's length is twice the area: summing it weights by area.
    let weighted: Vec<Vec3> = triangles
        .iter()
        .map(|&[a, b, c]| {
            let (pa, pb, pc) = (mesh.pos(a), mesh.pos(b), mesh.pos(c));
            (pb - pa).cross(pc - pa)
        })
        .collect();
    let unit: Vec<Vec3> = weighted
        .iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::Y))
        .collect();
    let key = |i: u32| mesh.positions[i as usize].map(f32::to_bits);
    let mut around: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
    for (t, tri) in triangles.iter().enumerate() {
        for &i in tri {
            around.entry(key(i)).or_default().push(t);
        }
    }
    // A little slack, so faces exactly at the crease angle are smoothed.
    let min_cos = crease_deg.to_radians().cos() - 1e-4;
    let has_uvs = mesh.has_uvs();
    let mut out = MeshData {
        name: mesh.name.clone(),
        ..MeshData::default()
    };
    let mut made: HashMap<(u32, [u32; 3]), u32> = HashMap::new();
    for (t, tri) in triangles.iter().enumerate() {
        for &i in tri {
            let sum: Vec3 = around[&key(i)]
                .iter()
                .filter(|&&other| unit[other].dot(unit[t]) >= min_cos)
                .map(|&other| weighted[other])
                .sum();
            let normal = sum.try_normalize().unwrap_or(unit[t]);
            let index = *made
                .entry((i, normal.to_array().map(f32::to_bits)))
                .or_insert_with(|| {
                    out.positions.push(mesh.positions[i as usize]);
                    out.normals.push(normal.to_array());
                    if has_uvs {
                        out.uvs.push(mesh.uvs[i as usize]);
                    }
                    out.positions.len() as u32 - 1
                });
            out.indices.push(index);
        }
    }
    *mesh = out;
}

/// Builds per-vertex tangents and bitangents from the uv mapping: per
/// triangle dP/du and dP/dv, summed per vertex (the unnormalized sums weight
/// by area), T Gram-Schmidt orthogonalized against N, and
/// `B = sign * cross(N, T)` where the sign follows the summed dP/dv, so
/// mirrored uv islands keep the right orientation.
///
/// Needs normals (call [`compute_flat_normals`] first if absent). Without
/// uvs, or where the uv mapping is degenerate, an arbitrary orthonormal frame
/// around N is used so the attribute is never zero or NaN.
pub fn generate_tangents(mesh: &mut MeshData) {
    if !mesh.has_normals() {
        compute_flat_normals(mesh);
    }
    let n = mesh.vertex_count();
    let mut tan = vec![Vec3::ZERO; n];
    let mut bit = vec![Vec3::ZERO; n];
    if mesh.has_uvs() {
        for [a, b, c] in mesh.triangles() {
            let (pa, pb, pc) = (mesh.pos(a), mesh.pos(b), mesh.pos(c));
            let uv = |i: u32| Vec2::from(mesh.uvs[i as usize]);
            let (ua, ub, uc) = (uv(a), uv(b), uv(c));
            let (e1, e2) = (pb - pa, pc - pa);
            let (d1, d2) = (ub - ua, uc - ua);
            let det = d1.x * d2.y - d2.x * d1.y;
            if det.abs() < 1e-12 || !det.is_finite() {
                continue;
            }
            let r = 1.0 / det;
            let t = (e1 * d2.y - e2 * d1.y) * r;
            let bt = (e2 * d1.x - e1 * d2.x) * r;
            if !t.is_finite() || !bt.is_finite() {
                continue;
            }
            for i in [a, b, c] {
                tan[i as usize] += t;
                bit[i as usize] += bt;
            }
        }
    }
    mesh.tangents.clear();
    mesh.bitangents.clear();
    for i in 0..mesh.vertex_count() {
        let nrm = Vec3::from(mesh.normals[i])
            .try_normalize()
            .unwrap_or(Vec3::Y);
        let t = (tan[i] - nrm * nrm.dot(tan[i])).try_normalize();
        let (t, b) = match t {
            Some(t) => {
                let b = nrm.cross(t);
                let sign = if b.dot(bit[i]) < 0.0 { -1.0 } else { 1.0 };
                (t, b * sign)
            }
            None => nrm.any_orthonormal_pair(),
        };
        mesh.tangents.push(t.to_array());
        mesh.bitangents.push(b.to_array());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle's geometric normal agrees with its vertex normals,
    /// i.e. it is CCW seen from the side the normals point to.
    fn assert_ccw_outward(m: &MeshData) {
        for [a, b, c] in m.triangles() {
            let (pa, pb, pc) = (m.pos(a), m.pos(b), m.pos(c));
            let face = (pb - pa).cross(pc - pa);
            assert!(face.length() > 0.0, "degenerate triangle {a} {b} {c}");
            for i in [a, b, c] {
                let n = Vec3::from(m.normals[i as usize]);
                assert!(face.dot(n) > 0.0, "triangle {a} {b} {c} is clockwise");
            }
        }
    }

    fn assert_frames(m: &MeshData, right_handed: bool) {
        for i in 0..m.vertex_count() {
            let n = Vec3::from(m.normals[i]);
            let t = Vec3::from(m.tangents[i]);
            let b = Vec3::from(m.bitangents[i]);
            assert!((n.length() - 1.0).abs() < 1e-5);
            assert!((t.length() - 1.0).abs() < 1e-5, "tangent {i} {t}");
            assert!((b.length() - 1.0).abs() < 1e-5, "bitangent {i} {b}");
            assert!(n.dot(t).abs() < 1e-5, "T not orthogonal to N at {i}");
            assert!(n.dot(b).abs() < 1e-5, "B not orthogonal to N at {i}");
            if right_handed {
                assert!(t.cross(b).distance(n) < 1e-4, "frame {i} not right-handed");
            }
        }
    }

    #[test]
    fn sphere_on_radius_outward_ccw() {
        let r = 2.5;
        let m = uv_sphere(r, 32, 16);
        assert_eq!(m.vertex_count(), 33 * 17);
        // Two triangles per quad minus one per segment at each pole.
        assert_eq!(m.triangle_count(), 32 * 16 * 2 - 2 * 32);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            let p = Vec3::from(*p);
            let n = Vec3::from(*n);
            assert!((p.length() - r).abs() < 1e-5, "{p} off the sphere");
            assert!((n.length() - 1.0).abs() < 1e-6);
            assert!(n.distance(p.normalize()) < 1e-6, "normal not outward");
        }
        assert_ccw_outward(&m);
        assert_frames(&m, true);
    }

    #[test]
    fn sphere_uv_convention() {
        let m = uv_sphere(1.0, 8, 4);
        for (p, uv) in m.positions.iter().zip(&m.uvs) {
            assert!((0.0..=1.0).contains(&uv[0]) && (0.0..=1.0).contains(&uv[1]));
            let p = Vec3::from(*p);
            let v = 0.5 + p.y.clamp(-1.0, 1.0).asin() / std::f32::consts::PI;
            assert!((uv[1] - v).abs() < 1e-5);
            if p.x.abs() + p.z.abs() > 1e-3 {
                let u = 0.5 + p.x.atan2(p.z) / std::f32::consts::TAU;
                let du = (uv[0] - u).abs();
                assert!(du < 1e-5 || (du - 1.0).abs() < 1e-5, "u {} vs {u}", uv[0]);
            }
        }
    }

    #[test]
    fn plane_counts_and_orientation() {
        let m = plane(4.0, 2.0, 3);
        assert_eq!(m.vertex_count(), 16);
        assert_eq!(m.triangle_count(), 18);
        let b = m.bounds();
        assert_eq!(b.min, Vec3::new(-2.0, 0.0, -1.0));
        assert_eq!(b.max, Vec3::new(2.0, 0.0, 1.0));
        assert_ccw_outward(&m);
        assert_frames(&m, true);
    }

    #[test]
    fn cube_counts_and_orientation() {
        let m = cube(2.0);
        assert_eq!(m.vertex_count(), 24);
        assert_eq!(m.triangle_count(), 12);
        assert_eq!(m.bounds(), Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0)));
        assert_ccw_outward(&m);
        assert_frames(&m, true);
        // Face normals point away from the centre.
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!(Vec3::from(*p).dot(Vec3::from(*n)) > 0.0);
        }
    }

    #[test]
    fn fullscreen_triangle_covers_clip_space() {
        let m = fullscreen_triangle();
        assert_eq!((m.vertex_count(), m.triangle_count()), (3, 1));
        assert_ccw_outward(&m);
        assert_eq!(m.interleaved().len(), 3 * MeshData::FLOATS_PER_VERTEX);
    }

    #[test]
    fn interleaved_layout() {
        let m = cube(1.0);
        let v = m.interleaved();
        assert_eq!(v.len(), 24 * 14);
        let k = 5 * 14;
        assert_eq!(&v[k..k + 3], &m.positions[5]);
        assert_eq!(&v[k + 3..k + 6], &m.normals[5]);
        assert_eq!(&v[k + 6..k + 9], &m.tangents[5]);
        assert_eq!(&v[k + 9..k + 12], &m.bitangents[5]);
        assert_eq!(&v[k + 12..k + 14], &m.uvs[5]);
        let names: Vec<_> = VERTEX_LAYOUT.iter().map(|a| a.name).collect();
        assert_eq!(names, MeshData::attributes());
        let floats: u32 = VERTEX_LAYOUT.iter().map(|a| a.components).sum();
        assert_eq!(floats as usize, MeshData::FLOATS_PER_VERTEX);
    }

    #[test]
    fn generated_tangents_match_analytic_ones() {
        for original in [cube(1.0), plane(1.0, 1.0, 2), uv_sphere(1.0, 24, 12)] {
            let mut m = original.clone();
            m.tangents.clear();
            m.bitangents.clear();
            generate_tangents(&mut m);
            assert_frames(&m, false);
            for i in 0..m.vertex_count() {
                // The sphere's poles have uv-degenerate neighbourhoods; the
                // rest must agree with the analytic frame.
                if original.normals[i][1].abs() > 0.999 && original.name == "uv_sphere" {
                    continue;
                }
                let t = Vec3::from(m.tangents[i]);
                let b = Vec3::from(m.bitangents[i]);
                assert!(
                    t.dot(Vec3::from(original.tangents[i])) > 0.95,
                    "{} tangent {i}",
                    original.name
                );
                assert!(b.dot(Vec3::from(original.bitangents[i])) > 0.95);
            }
        }
    }

    #[test]
    fn mirrored_uvs_flip_bitangent() {
        let mut m = plane(1.0, 1.0, 1);
        for uv in &mut m.uvs {
            uv[0] = 1.0 - uv[0];
        }
        generate_tangents(&mut m);
        for i in 0..4 {
            let t = Vec3::from(m.tangents[i]);
            let b = Vec3::from(m.bitangents[i]);
            assert!(t.distance(Vec3::NEG_X) < 1e-5);
            assert!(b.distance(Vec3::NEG_Z) < 1e-5);
            assert!(t.cross(b).distance(Vec3::NEG_Y) < 1e-5);
        }
    }

    #[test]
    fn flat_normals_unweld() {
        let mut m = cube(1.0);
        m.normals.clear();
        m.tangents.clear();
        m.bitangents.clear();
        compute_flat_normals(&mut m);
        assert_eq!(m.vertex_count(), 36);
        assert_ccw_outward(&m);
        generate_tangents(&mut m);
        assert!(m.has_tangents());
        assert_frames(&m, true);
    }

    /// A mesh of positions and triangles only.
    fn bare(positions: &[[f32; 3]], indices: &[u32]) -> MeshData {
        MeshData {
            positions: positions.to_vec(),
            indices: indices.to_vec(),
            ..MeshData::default()
        }
    }

    #[test]
    fn smooth_normals_of_a_flat_quad_are_its_plane() {
        let mut m = bare(
            &[
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [2.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
            ],
            &[0, 1, 2, 0, 2, 3],
        );
        compute_smooth_normals(&mut m, SMOOTHING_CREASE_DEG);
        assert_eq!((m.vertex_count(), m.triangle_count()), (4, 2));
        for n in &m.normals {
            assert!(Vec3::from(*n).abs_diff_eq(Vec3::Z, 1e-6), "{n:?}");
        }
    }

    /// Three faces of a cube meeting at the corner (1, 1, 1), one triangle
    /// each, all of the same area; the corner is one shared vertex.
    fn cube_corner() -> MeshData {
        bare(
            &[
                [1.0, 1.0, 1.0],
                [0.0, 1.0, 1.0],
                [1.0, 0.0, 1.0],
                [1.0, 1.0, 0.0],
            ],
            // +Z face, +X face, +Y face; counter-clockwise from outside.
            &[0, 1, 2, 0, 2, 3, 0, 3, 1],
        )
    }

    #[test]
    fn a_cube_corner_keeps_its_crease() {
        let mut m = cube_corner();
        compute_smooth_normals(&mut m, SMOOTHING_CREASE_DEG);
        // 90° between the faces: the corner splits into one vertex per face,
        // each with its face's normal.
        let corner: Vec<Vec3> = (0..m.vertex_count())
            .filter(|&i| m.positions[i] == [1.0, 1.0, 1.0])
            .map(|i| Vec3::from(m.normals[i]))
            .collect();
        assert_eq!(corner.len(), 3);
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            assert!(
                corner.iter().any(|n| n.abs_diff_eq(axis, 1e-6)),
                "{corner:?}"
            );
        }
        for [a, b, c] in m.triangles() {
            let face = (m.pos(b) - m.pos(a)).cross(m.pos(c) - m.pos(a)).normalize();
            for i in [a, b, c] {
                assert!(Vec3::from(m.normals[i as usize]).abs_diff_eq(face, 1e-6));
            }
        }

        // Past the crease angle the corner is one vertex, equally weighted.
        let mut m = cube_corner();
        compute_smooth_normals(&mut m, 100.0);
        let i = m
            .positions
            .iter()
            .position(|p| *p == [1.0, 1.0, 1.0])
            .unwrap();
        assert_eq!(
            m.positions
                .iter()
                .filter(|p| **p == [1.0, 1.0, 1.0])
                .count(),
            1
        );
        assert!(Vec3::from(m.normals[i]).abs_diff_eq(Vec3::ONE.normalize(), 1e-6));
    }

    #[test]
    fn smooth_normals_weight_by_area_and_ignore_seams() {
        // Two faces meeting at 30° along the X axis, the one above twice
        // as large; its edge vertices are duplicated (a uv seam).
        let tilt = 30f32.to_radians();
        let far = [0.0, tilt.sin() * 2.0, tilt.cos() * 2.0];
        let mut m = bare(
            &[
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 0.0, -1.0],
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                far,
            ],
            &[0, 1, 2, 3, 5, 4],
        );
        compute_smooth_normals(&mut m, SMOOTHING_CREASE_DEG);
        let flat = Vec3::Y;
        let tilted = Vec3::new(0.0, tilt.cos(), -tilt.sin());
        let expected = (flat * 1.0 + tilted * 2.0).normalize();
        for i in [0, 1] {
            assert!(
                Vec3::from(m.normals[i]).abs_diff_eq(expected, 1e-5),
                "{:?}",
                m.normals[i]
            );
        }
        assert!(Vec3::from(m.normals[m.indices[4] as usize]).abs_diff_eq(tilted, 1e-5));
    }

    #[test]
    fn tangents_without_uvs_are_a_valid_frame() {
        let mut m = cube(1.0);
        m.uvs.clear();
        generate_tangents(&mut m);
        assert_frames(&m, true);
    }
}

//! Scene loading end to end: OBJ + MTL + images written to a temp dir, then
//! loaded through the blocking and the threaded entry points.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use glam::Vec3;
use shadelab::scene::{LoadError, LoadStatus, PixelData, TextureSlot, env, load_model, spawn_load};

const OBJ: &str = "\
# a textured quad and a bare triangle
mtllib scene.mtl
o quad
v -1 0 1
v 1 0 1
v 1 0 -1
v -1 0 -1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 1 0
usemtl red
f 1/1/1 2/2/1 3/3/1 4/4/1
o bare
v 0 1 0
v 1 1 0
v 0 2 0
usemtl plain
f 5 6 7
";

const MTL: &str = "\
newmtl red
Ka 0.1 0.0 0.0
Kd 0.8 0.1 0.2
Ks 0.5 0.5 0.5
Ns 64
map_Kd tex.png
map_Bump -bm 1.0 missing_normal.png
newmtl plain
Kd 0.3 0.3 0.3
Pr 0.25
Pm 1
";

/// A 2x3 PNG: top row red, middle green, bottom row blue (file order).
fn write_png(path: &Path) {
    let img = image::RgbaImage::from_fn(2, 3, |_, y| match y {
        0 => image::Rgba([255, 0, 0, 255]),
        1 => image::Rgba([0, 255, 0, 255]),
        _ => image::Rgba([0, 0, 255, 255]),
    });
    img.save(path).unwrap();
}

fn write_scene(dir: &Path) -> PathBuf {
    fs::write(dir.join("scene.obj"), OBJ).unwrap();
    fs::write(dir.join("scene.mtl"), MTL).unwrap();
    write_png(&dir.join("tex.png"));
    dir.join("scene.obj")
}

/// A unit cube of 8 shared corners and no normals, and a gently bent strip.
const BARE_OBJ: &str = "\
o cube
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 4 8 7 3
f 1 5 8 4
f 2 3 7 6
o strip
v 0 5 0
v 1 5 0
v 2 5.2 0
v 0 5 1
v 1 5 1
v 2 5.2 1
f 9 12 13 10
f 10 13 14 11
";

#[test]
fn an_obj_without_normals_is_smoothed_within_the_crease_angle() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("bare.obj");
    fs::write(&obj, BARE_OBJ).unwrap();
    let m = load_model(&obj, &mut |_| {}).unwrap();
    let s = &m.scene;
    let cube = &s.geometries[s.nodes[0].geometry.unwrap()];
    // 90° edges are creases: each corner splits into its three faces',
    // each normal the face's own axis, pointing out of the cube.
    assert_eq!((cube.vertex_count(), cube.triangle_count()), (24, 12));
    for (p, n) in cube.positions.iter().zip(&cube.normals) {
        let n = Vec3::from(*n);
        let axis = [Vec3::X, Vec3::Y, Vec3::Z]
            .into_iter()
            .find(|a| n.abs().abs_diff_eq(*a, 1e-6))
            .unwrap_or_else(|| panic!("{n:?} is not a face normal"));
        let outward = Vec3::from(*p) - Vec3::splat(0.5);
        assert!(n.dot(outward) > 0.0, "{p:?} {n:?}");
        assert!(axis.dot(n).abs() == 1.0);
    }
    // The strip bends by about 11° at x = 1: one smooth normal there,
    // between the two faces'.
    let strip = &s.geometries[s.nodes[1].geometry.unwrap()];
    assert_eq!(strip.vertex_count(), 6);
    let at_bend: Vec<Vec3> = strip
        .positions
        .iter()
        .zip(&strip.normals)
        .filter(|(p, _)| p[0] == 1.0)
        .map(|(_, n)| Vec3::from(*n))
        .collect();
    assert_eq!(at_bend.len(), 2);
    for n in at_bend {
        assert!(n.x < 0.0 && n.y > 0.9 && n.x > -0.2, "{n:?}");
    }
}

#[test]
fn loads_obj_mtl_and_texture() {
    let dir = tempfile::tempdir().unwrap();
    let obj = write_scene(dir.path());
    let mut steps = Vec::new();
    let m = load_model(&obj, &mut |p| steps.push(p)).unwrap();

    let s = &m.scene;
    assert_eq!(s.geometries.len(), 2);
    assert_eq!(s.nodes.len(), 2);
    assert_eq!(s.materials.len(), 2);
    assert_eq!(s.nodes[0].name, "quad");
    assert_eq!(s.nodes[1].name, "bare");

    let quad = &s.geometries[s.nodes[0].geometry.unwrap()];
    assert_eq!(quad.vertex_count(), 4);
    assert_eq!(quad.triangle_count(), 2);
    assert!(quad.has_uvs() && quad.has_normals() && quad.has_tangents());
    for i in 0..4 {
        // u along +X, v along -Z, normal +Y.
        assert!(Vec3::from(quad.tangents[i]).abs_diff_eq(Vec3::X, 1e-5));
        assert!(Vec3::from(quad.bitangents[i]).abs_diff_eq(Vec3::NEG_Z, 1e-5));
    }
    assert_eq!(quad.interleaved().len(), 4 * 14);

    // No normals in the file: generated (smooth), still a full frame.
    let bare = &s.geometries[s.nodes[1].geometry.unwrap()];
    assert_eq!(bare.triangle_count(), 1);
    assert!(bare.has_normals() && bare.has_tangents() && !bare.has_uvs());
    assert!(Vec3::from(bare.normals[0]).abs_diff_eq(Vec3::Z, 1e-6));

    let red = &s.materials[s.nodes[0].material.unwrap()];
    assert_eq!(red.name, "red");
    assert_eq!(red.diffuse, Vec3::new(0.8, 0.1, 0.2));
    assert_eq!(red.albedo, red.diffuse);
    assert_eq!(red.ambient, Vec3::new(0.1, 0.0, 0.0));
    assert_eq!(red.specular, Vec3::splat(0.5));
    assert_eq!(red.shininess, 64.0);
    let plain = &s.materials[s.nodes[1].material.unwrap()];
    assert_eq!((plain.roughness, plain.metallic), (0.25, 1.0));

    // Diffuse map resolved relative to the .obj, sRGB, decoded and flipped.
    let tex = red.textures.diffuse.as_ref().expect("diffuse map");
    assert_eq!(tex.path, dir.path().join("tex.png"));
    assert!(tex.srgb);
    let img = m.texture(tex).expect("decoded");
    assert_eq!((img.width, img.height, img.srgb), (2, 3, true));
    let PixelData::Rgba8(px) = &img.pixels else {
        panic!("expected RGBA8")
    };
    assert_eq!(px.len(), 2 * 3 * 4);
    assert_eq!(
        &px[0..4],
        &[0, 0, 255, 255],
        "row 0 must be the file's bottom row"
    );
    assert_eq!(&px[8..12], &[0, 255, 0, 255]);
    assert_eq!(
        &px[16..20],
        &[255, 0, 0, 255],
        "last row is the file's top row"
    );

    // The missing normal map is a warning and an empty slot.
    assert!(red.textures.normal.is_none());
    assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
    assert!(
        m.warnings[0].contains("missing_normal.png"),
        "{}",
        m.warnings[0]
    );
    assert_eq!(
        TextureSlot::Normal.default_texel(),
        [128, 128, 255, 255],
        "the assembler falls back to this"
    );

    // Progress is monotonic and ends complete.
    assert!(steps.len() >= 3);
    assert!(steps.windows(2).all(|w| w[0].done <= w[1].done));
    let last = steps.last().unwrap();
    assert_eq!(last.done, last.total);
}

#[test]
fn malformed_obj_names_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("broken.obj");
    fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 zz 0\nf 1 2 3\n").unwrap();
    let err = load_model(&obj, &mut |_| {}).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("broken.obj"), "{msg}");
    assert!(msg.contains("line 3"), "{msg}");
    assert!(matches!(err, LoadError::Obj { .. }));
    assert_eq!(err.path(), obj);
}

#[test]
fn missing_obj_names_file() {
    let dir = tempfile::tempdir().unwrap();
    let err = load_model(&dir.path().join("nope.obj"), &mut |_| {}).unwrap_err();
    assert!(err.to_string().contains("nope.obj"), "{err}");
}

#[test]
fn a_missing_mtl_warns_and_a_garbled_one_names_itself() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("m.obj");
    fs::write(
        &obj,
        "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    // Missing: like a missing texture, a warning, and default materials.
    let m = load_model(&obj, &mut |_| {}).expect("renders without its materials");
    assert!(
        m.warnings.len() == 1 && m.warnings[0].contains("gone.mtl"),
        "{:?}",
        m.warnings
    );
    assert!(m.scene.materials.is_empty());

    fs::write(&obj, "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    fs::write(dir.path().join("bad.mtl"), "newmtl x\nKd 1 oops 1\n").unwrap();
    let err = load_model(&obj, &mut |_| {}).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("bad.mtl") && msg.contains("line 2"), "{msg}");
    assert!(matches!(err, LoadError::Mtl { .. }));
}

#[test]
fn bad_image_names_the_image() {
    let dir = tempfile::tempdir().unwrap();
    let obj = write_scene(dir.path());
    fs::write(dir.path().join("tex.png"), b"definitely not a png").unwrap();
    let err = load_model(&obj, &mut |_| {}).unwrap_err();
    assert!(matches!(err, LoadError::Image { .. }), "{err}");
    assert!(err.to_string().contains("tex.png"), "{err}");
}

#[test]
fn spawn_load_reports_progress_then_done() {
    let dir = tempfile::tempdir().unwrap();
    let obj = write_scene(dir.path());
    let mut h = spawn_load(obj.clone());
    assert_eq!(h.path(), obj);
    let mut progress = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(30);
    let result = loop {
        match h.poll() {
            Some(LoadStatus::Progress { done, total, what }) => progress.push((done, total, what)),
            Some(LoadStatus::Done(r)) => break r,
            None => {
                assert!(Instant::now() < deadline, "load never finished");
                std::thread::sleep(Duration::from_millis(1));
            }
        }
    };
    assert!(h.is_finished());
    assert!(h.poll().is_none(), "Done is reported once");
    let model = result.unwrap();
    assert_eq!(model.scene.nodes.len(), 2);
    assert!(!progress.is_empty());
    assert!(progress[0].2.contains("scene.obj"), "{:?}", progress[0]);
    let (done, total, _) = progress.last().unwrap();
    assert_eq!(done, total);

    // Errors come back through the same channel.
    let h = spawn_load(dir.path().join("absent.obj"));
    let err = h.wait().unwrap_err();
    assert!(err.to_string().contains("absent.obj"));
}

#[test]
fn equirect_png_is_linearized_and_flipped() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("sky.png");
    // Top row mid-grey sRGB (128), bottom row black.
    let img = image::RgbImage::from_fn(4, 2, |_, y| {
        if y == 0 {
            image::Rgb([128, 128, 128])
        } else {
            image::Rgb([0, 0, 0])
        }
    });
    img.save(&p).unwrap();
    let e = env::load_equirect(&p).unwrap();
    assert_eq!((e.width, e.height), (4, 2));
    assert_eq!(e.texel(0, 0), Vec3::ZERO, "row 0 is the bottom");
    let top = e.texel(1, 1);
    assert!(
        (top.x - 0.2158).abs() < 1e-3,
        "sRGB 128 is ~0.216 linear: {top}"
    );
    // Straight up samples the top row.
    assert_eq!(e.sample_nearest(Vec3::Y), top);
}

#[test]
fn equirect_hdr_stays_linear() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("sky.hdr");
    let w = 4;
    let h = 2;
    // File order: top row bright (radiance 20), bottom row 0.5.
    let pixels: Vec<image::Rgb<f32>> = (0..w * h)
        .map(|i| {
            if i < w {
                image::Rgb([20.0, 20.0, 20.0])
            } else {
                image::Rgb([0.5, 0.5, 0.5])
            }
        })
        .collect();
    let f = fs::File::create(&p).unwrap();
    image::codecs::hdr::HdrEncoder::new(f)
        .encode(&pixels, w, h)
        .unwrap();
    let e = env::load_equirect(&p).unwrap();
    assert!((e.texel(0, 0).x - 0.5).abs() < 1e-2);
    assert!((e.texel(0, 1).x - 20.0).abs() < 0.2);

    // As a material texture an HDR decodes to linear floats.
    let img = shadelab::scene::loader::decode_image(&p, true).unwrap();
    assert!(!img.srgb);
    let PixelData::RgbF32(px) = &img.pixels else {
        panic!("expected floats")
    };
    assert!((px[0] - 0.5).abs() < 1e-2);
}

#[test]
fn equirect_missing_file_names_it() {
    let err = env::load_equirect(Path::new("/nonexistent/dir/sky.hdr")).unwrap_err();
    assert!(err.to_string().contains("sky.hdr"));
}

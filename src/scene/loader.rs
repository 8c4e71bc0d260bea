//! Stage one of the two-stage model load: parse OBJ/MTL and decode textures
//! off the GL thread. The result ([`LoadedModel`]) is plain CPU data; stage
//! two (a GL-thread assembler, elsewhere) uploads it.
//!
//! Errors always name the file at fault (the `.obj`, the `.mtl` or the
//! image). A texture file that does not exist is not an error: the slot is
//! left empty (the default texel is used) and a warning is recorded, because
//! downloaded models very often reference textures they do not ship.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::io::{self, Cursor};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::thread::JoinHandle;

use glam::Vec3;
use thiserror::Error;

use super::material::{Material, TextureRef, TextureSlot};
use super::mesh::{self, MeshData};
use super::storage::{SceneStorage, Transform};

#[derive(Debug, Error)]
pub enum LoadError {
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: io::Error },
    #[error("{}: {}{}", path.display(), line_prefix(*line), describe(*source))]
    Obj {
        path: PathBuf,
        /// 1-based line for syntax errors; `None` when tobj reports the
        /// problem only once the object is complete (e.g. a bad index).
        line: Option<usize>,
        source: tobj::LoadError,
    },
    #[error("{}: line {line}: {message}", path.display())]
    Number {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{}: {}{}", path.display(), line_prefix(*line), describe(*source))]
    Mtl {
        path: PathBuf,
        line: Option<usize>,
        source: tobj::LoadError,
    },
    #[error("{}: {source}", path.display())]
    Image {
        path: PathBuf,
        source: image::ImageError,
    },
    #[error("{}: the loader thread stopped without a result", path.display())]
    Panicked { path: PathBuf },
}

impl LoadError {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            LoadError::Io { path, .. }
            | LoadError::Obj { path, .. }
            | LoadError::Number { path, .. }
            | LoadError::Mtl { path, .. }
            | LoadError::Image { path, .. }
            | LoadError::Panicked { path } => path,
        }
    }
}

/// tobj's words, where they do not say what is wrong.
fn describe(e: tobj::LoadError) -> String {
    match e {
        // tobj reads lines as UTF-8 text; this is what its "read error" means.
        tobj::LoadError::ReadError => "not UTF-8 text (is this a binary file?)".into(),
        other => other.to_string(),
    }
}

/// The first `v`, `vn` or `vt` number that is not finite (`nan`, `inf`, or
/// too large for 32 bits), which tobj would take as it is.
fn check_numbers(path: &Path, data: &[u8]) -> Result<(), LoadError> {
    for (i, line) in data.split(|&b| b == b'\n').enumerate() {
        let Ok(line) = std::str::from_utf8(line) else {
            continue; // tobj reports it, with its line
        };
        let mut words = line.split_whitespace();
        let what = match words.next() {
            Some("v") => "vertex position",
            Some("vn") => "normal",
            Some("vt") => "texture coordinate",
            _ => continue,
        };
        if let Some(bad) = words.find(|w| w.parse::<f32>().is_ok_and(|x| !x.is_finite())) {
            return Err(LoadError::Number {
                path: path.to_owned(),
                line: i + 1,
                message: format!("{what} `{bad}` is not a finite number"),
            });
        }
    }
    Ok(())
}

fn line_prefix(line: Option<usize>) -> String {
    line.map(|l| format!("line {l}: ")).unwrap_or_default()
}

/// Decoded pixels, rows bottom to top.
#[derive(Debug, Clone, PartialEq)]
pub enum PixelData {
    /// 4 bytes per pixel (8-bit files).
    Rgba8(Vec<u8>),
    /// 3 floats per pixel, linear (Radiance HDR).
    RgbF32(Vec<f32>),
}

/// A decoded texture ready for `glTexImage2D` (row 0 is the bottom row).
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedImage {
    pub width: u32,
    pub height: u32,
    pub pixels: PixelData,
    /// Upload as sRGB. Follows the slot for 8-bit images; always false for
    /// float (HDR) data, which is linear whatever the slot.
    pub srgb: bool,
}

/// Decodes PNG/JPEG (to RGBA8) or Radiance HDR (to RGB f32) and flips it to
/// GL row order.
pub fn decode_image(path: &Path, srgb: bool) -> Result<DecodedImage, LoadError> {
    let io_err = |source| LoadError::Io {
        path: path.to_owned(),
        source,
    };
    let img = image::ImageReader::open(path)
        .map_err(io_err)?
        .with_guessed_format()
        .map_err(io_err)?
        .decode()
        .map_err(|source| LoadError::Image {
            path: path.to_owned(),
            source,
        })?
        .flipv();
    let (width, height) = (img.width(), img.height());
    let float = matches!(
        img,
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
    );
    Ok(if float {
        DecodedImage {
            width,
            height,
            pixels: PixelData::RgbF32(img.to_rgb32f().into_raw()),
            srgb: false,
        }
    } else {
        DecodedImage {
            width,
            height,
            pixels: PixelData::Rgba8(img.to_rgba8().into_raw()),
            srgb,
        }
    })
}

/// Everything stage two needs. Node `material` indices point into
/// `scene.materials`; texture slots name entries of `textures`.
#[derive(Debug, Clone, Default)]
pub struct LoadedModel {
    pub source: PathBuf,
    pub scene: SceneStorage,
    /// Decoded images keyed by the exact reference (path and colour space)
    /// the materials hold.
    pub textures: BTreeMap<TextureRef, DecodedImage>,
    /// Non-fatal problems, one line each, naming the file concerned.
    pub warnings: Vec<String>,
}

impl LoadedModel {
    pub fn texture(&self, r: &TextureRef) -> Option<&DecodedImage> {
        self.textures.get(r)
    }
}

/// A progress report: `done` of `total` steps, `what` is the step starting.
/// `total` may grow once the OBJ is parsed and the work is known.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Progress {
    pub done: u32,
    pub total: u32,
    pub what: String,
}

pub enum LoadStatus {
    Progress { done: u32, total: u32, what: String },
    Done(Result<LoadedModel, LoadError>),
}

impl std::fmt::Debug for LoadStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadStatus::Progress { done, total, what } => {
                write!(f, "Progress({done}/{total} {what})")
            }
            LoadStatus::Done(Ok(m)) => write!(f, "Done(Ok({}))", m.source.display()),
            LoadStatus::Done(Err(e)) => write!(f, "Done(Err({e}))"),
        }
    }
}

enum Msg {
    Progress(Progress),
    Done(Result<LoadedModel, LoadError>),
}

/// A load running on its own thread. Poll it from the UI loop.
pub struct LoadHandle {
    path: PathBuf,
    rx: Receiver<Msg>,
    thread: Option<JoinHandle<()>>,
    finished: bool,
}

impl LoadHandle {
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// True once [`LoadHandle::poll`] has returned `Done`.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The next status message, without blocking: progress reports in
    /// order, then exactly one `Done`, then `None` forever. `None` before
    /// that means nothing new yet. Call it in a loop to drain.
    pub fn poll(&mut self) -> Option<LoadStatus> {
        if self.finished {
            return None;
        }
        match self.rx.try_recv() {
            Ok(Msg::Progress(p)) => Some(LoadStatus::Progress {
                done: p.done,
                total: p.total,
                what: p.what,
            }),
            Ok(Msg::Done(r)) => Some(self.finish(r)),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(self.finish(Err(LoadError::Panicked {
                path: self.path.clone(),
            }))),
        }
    }

    fn finish(&mut self, r: Result<LoadedModel, LoadError>) -> LoadStatus {
        self.finished = true;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        LoadStatus::Done(r)
    }

    /// Blocks until the load ends, dropping progress reports.
    pub fn wait(mut self) -> Result<LoadedModel, LoadError> {
        if self.finished {
            return Err(LoadError::Panicked { path: self.path });
        }
        loop {
            match self.rx.recv() {
                Ok(Msg::Progress(_)) => continue,
                Ok(Msg::Done(r)) => {
                    if let Some(t) = self.thread.take() {
                        let _ = t.join();
                    }
                    return r;
                }
                Err(_) => return Err(LoadError::Panicked { path: self.path }),
            }
        }
    }
}

/// Starts [`load_model`] on a worker thread.
pub fn spawn_load(path: PathBuf) -> LoadHandle {
    let (tx, rx) = mpsc::channel();
    let p = path.clone();
    let thread = std::thread::Builder::new()
        .name("shadelab-loader".into())
        .spawn(move || {
            let progress_tx = tx.clone();
            let r = load_model(&p, &mut |pr| {
                let _ = progress_tx.send(Msg::Progress(pr));
            });
            let _ = tx.send(Msg::Done(r));
        })
        .ok();
    LoadHandle {
        path,
        rx,
        thread,
        finished: false,
    }
}

/// 1-based number of the line that ends at byte `pos` (the last one read).
fn line_at(data: &[u8], pos: usize) -> usize {
    let pos = pos.min(data.len());
    let newlines = data[..pos].iter().filter(|&&b| b == b'\n').count();
    if pos > 0 && data[pos - 1] != b'\n' {
        newlines + 1
    } else {
        newlines.max(1)
    }
}

/// Errors tobj raises while reading a line, as opposed to when it closes an
/// object; only these have a meaningful line number.
fn is_syntax_error(e: tobj::LoadError) -> bool {
    use tobj::LoadError as E;
    matches!(
        e,
        E::ReadError
            | E::UnrecognizedCharacter
            | E::PositionParseError
            | E::ScalingByZeroError
            | E::ColorParseError
            | E::NormalParseError
            | E::TexcoordParseError
            | E::FaceParseError
            | E::MaterialParseError
            | E::InvalidObjectName
    )
}

fn read_file(path: &Path) -> Result<Vec<u8>, LoadError> {
    std::fs::read(path).map_err(|source| LoadError::Io {
        path: path.to_owned(),
        source,
    })
}

fn parse_mtl(path: &Path) -> Result<tobj::MTLLoadResult, LoadError> {
    let data = read_file(path)?;
    let mut cur = Cursor::new(data.as_slice());
    match tobj::load_mtl_buf(&mut cur) {
        Ok(r) => Ok(Ok(r)),
        Err(source) => Err(LoadError::Mtl {
            path: path.to_owned(),
            line: is_syntax_error(source).then(|| line_at(&data, cur.position() as usize)),
            source,
        }),
    }
}

/// Texture file name from an MTL map statement, skipping options such as
/// `-bm 1.0` or `-s 1 1 1`, and accepting Windows separators.
fn texture_path(spec: &str, dir: &Path) -> Option<PathBuf> {
    let mut words = spec.split_whitespace().peekable();
    while let Some(&w) = words.peek() {
        let fixed = match w {
            "-blendu" | "-blendv" | "-bm" | "-boost" | "-cc" | "-clamp" | "-imfchan"
            | "-texres" | "-type" => 1,
            "-mm" => 2,
            "-o" | "-s" | "-t" => 0,
            _ => break,
        };
        words.next();
        if fixed == 0 {
            // Up to three numbers follow.
            for _ in 0..3 {
                if words.peek().is_some_and(|n| n.parse::<f32>().is_ok()) {
                    words.next();
                }
            }
        } else {
            for _ in 0..fixed {
                words.next();
            }
        }
    }
    let name: Vec<&str> = words.collect();
    if name.is_empty() {
        return None;
    }
    let name = name.join(" ").replace('\\', "/");
    Some(dir.join(name))
}

/// Perceptual roughness matching a Blinn-Phong exponent, for MTL files
/// without a `Pr`: alpha^2 = 2 / (n + 2) and alpha = roughness^2.
pub fn roughness_from_shininess(n: f32) -> f32 {
    (2.0 / (n.max(0.0) + 2.0)).powf(0.25)
}

fn convert_material(m: &tobj::Material, dir: &Path) -> Material {
    let mut out = Material::named(m.name.clone());
    if let Some(kd) = m.diffuse {
        out.diffuse = Vec3::from(kd);
        out.albedo = out.diffuse;
    }
    if let Some(ka) = m.ambient {
        out.ambient = Vec3::from(ka);
    }
    if let Some(ks) = m.specular {
        out.specular = Vec3::from(ks);
    }
    if let Some(ke) = m.emissive {
        out.emissive = Vec3::from(ke);
    }
    if let Some(ns) = m.shininess {
        out.shininess = ns;
        out.roughness = roughness_from_shininess(ns);
    }
    let param = |k: &str| m.unknown_param.get(k).map(String::as_str);
    let scalar = |k: &str| param(k).and_then(|v| v.trim().parse::<f32>().ok());
    if let Some(pr) = scalar("Pr") {
        out.roughness = pr.clamp(0.0, 1.0);
    }
    if let Some(pm) = scalar("Pm") {
        out.metallic = pm.clamp(0.0, 1.0);
    }
    // `map_Bump` / `bump` are treated as tangent-space normal maps, which is
    // what most PBR-era exporters put there; `norm` wins when present.
    let maps = [
        (TextureSlot::Diffuse, m.diffuse_texture.as_deref()),
        (TextureSlot::Specular, m.specular_texture.as_deref()),
        (
            TextureSlot::Normal,
            param("norm").or(m.normal_texture.as_deref()),
        ),
        (TextureSlot::Emissive, param("map_Ke")),
        (TextureSlot::Metallic, param("map_Pm")),
        (TextureSlot::Roughness, param("map_Pr")),
        (TextureSlot::Ao, param("map_ao").or(param("map_AO"))),
    ];
    for (slot, spec) in maps {
        if let Some(path) = spec.and_then(|s| texture_path(s, dir)) {
            out.textures
                .set(slot, Some(TextureRef::for_slot(path, slot)));
        }
    }
    out
}

fn convert_mesh(model: &tobj::Model) -> MeshData {
    let m = &model.mesh;
    let n = m.positions.len() / 3;
    let mut out = MeshData {
        name: model.name.clone(),
        positions: m
            .positions
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2]])
            .collect(),
        indices: m.indices.clone(),
        ..Default::default()
    };
    if m.normals.len() == n * 3 {
        out.normals = m
            .normals
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2]])
            .collect();
    }
    if m.texcoords.len() == n * 2 {
        out.uvs = m.texcoords.chunks_exact(2).map(|p| [p[0], p[1]]).collect();
    }
    if !out.has_normals() {
        mesh::compute_smooth_normals(&mut out, mesh::SMOOTHING_CREASE_DEG);
    }
    // With uvs this follows the mapping (needed by normal maps); without,
    // it still gives a valid frame so the attribute is never zero.
    mesh::generate_tangents(&mut out);
    out
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// Loads an OBJ (with its MTL files and textures) synchronously, reporting
/// each step to `progress`. This is what [`spawn_load`] runs.
///
/// One node per OBJ object/group, all roots with identity transforms; use
/// [`SceneStorage::merge`] to place them under a parent.
pub fn load_model(
    path: &Path,
    progress: &mut dyn FnMut(Progress),
) -> Result<LoadedModel, LoadError> {
    let obj_name = file_name(path);
    progress(Progress {
        done: 0,
        total: 1,
        what: format!("parsing {obj_name}"),
    });
    let dir = path.parent().unwrap_or(Path::new("")).to_owned();
    let data = read_file(path)?;
    check_numbers(path, &data)?;
    let mut cur = Cursor::new(data.as_slice());
    // `..Default` covers fields that only exist with tobj's optional features.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let mtl_error: RefCell<Option<LoadError>> = RefCell::new(None);
    // A missing library is like a missing texture: downloaded models often
    // lack it, so the model renders with default materials and a warning.
    let missing_mtl: RefCell<Vec<String>> = RefCell::new(Vec::new());
    let parsed = tobj::load_obj_buf(&mut cur, &options, |mtl: &Path| {
        match parse_mtl(&dir.join(mtl)) {
            Ok(r) => r,
            Err(LoadError::Io { path, source }) if source.kind() == io::ErrorKind::NotFound => {
                missing_mtl.borrow_mut().push(format!(
                    "{}: material library not found; using default materials",
                    path.display()
                ));
                Err(tobj::LoadError::OpenFileFailed)
            }
            Err(e) => {
                mtl_error.borrow_mut().get_or_insert(e);
                Err(tobj::LoadError::OpenFileFailed)
            }
        }
    });
    if let Some(e) = mtl_error.into_inner() {
        return Err(e);
    }
    let missing_mtl = missing_mtl.into_inner();
    let (models, materials) = parsed.map_err(|source| LoadError::Obj {
        path: path.to_owned(),
        line: is_syntax_error(source).then(|| line_at(&data, cur.position() as usize)),
        source,
    })?;
    let materials = match materials {
        Ok(m) => m,
        // Only missing libraries failed (the others are reported above).
        Err(_) if !missing_mtl.is_empty() => Vec::new(),
        Err(source) => {
            return Err(LoadError::Mtl {
                path: path.to_owned(),
                line: None,
                source,
            });
        }
    };

    let mut out = LoadedModel {
        source: path.to_owned(),
        warnings: missing_mtl,
        ..Default::default()
    };
    out.scene.materials = materials
        .iter()
        .map(|m| convert_material(m, &dir))
        .collect();

    let mut refs: Vec<TextureRef> = Vec::new();
    for m in &out.scene.materials {
        for (_, r) in m.textures.iter() {
            if !refs.contains(r) {
                refs.push(r.clone());
            }
        }
    }
    let total = 1 + models.len() as u32 + refs.len() as u32;
    let mut done = 1;

    for model in &models {
        progress(Progress {
            done,
            total,
            what: format!("mesh '{}'", model.name),
        });
        done += 1;
        if model.mesh.indices.is_empty() {
            out.warnings.push(format!(
                "{obj_name}: object '{}' has no faces; skipped",
                model.name
            ));
            continue;
        }
        let material = match model.mesh.material_id {
            Some(id) if id < out.scene.materials.len() => Some(id),
            Some(id) => {
                out.warnings.push(format!(
                    "{obj_name}: object '{}' uses unknown material #{id}; using the default",
                    model.name
                ));
                None
            }
            None => None,
        };
        let g = out.scene.add_geometry(convert_mesh(model));
        out.scene.add_node(
            model.name.clone(),
            None,
            Transform::IDENTITY,
            Some(g),
            material,
        );
    }

    for r in refs {
        progress(Progress {
            done,
            total,
            what: format!("texture {}", file_name(&r.path)),
        });
        done += 1;
        match decode_image(&r.path, r.srgb) {
            Ok(img) => {
                out.textures.insert(r, img);
            }
            Err(LoadError::Io { source, .. }) if source.kind() == io::ErrorKind::NotFound => {
                let mut users = Vec::new();
                for m in &mut out.scene.materials {
                    for slot in TextureSlot::ALL {
                        if m.textures.get(slot) == Some(&r) {
                            m.textures.set(slot, None);
                            users.push(format!("{}.{}", m.name, slot.name()));
                        }
                    }
                }
                out.warnings.push(format!(
                    "{}: texture not found (used by {}); using the default",
                    r.path.display(),
                    users.join(", ")
                ));
            }
            Err(e) => return Err(e),
        }
    }
    progress(Progress {
        done: total,
        total,
        what: "done".into(),
    });
    // The caller shows them (the renderer's warnings reach stderr and the
    // workbench's panel); at warn level they would print twice.
    for w in &out.warnings {
        log::debug!("{w}");
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texture_spec_options_are_skipped() {
        let d = Path::new("/m");
        assert_eq!(texture_path("a.png", d), Some(PathBuf::from("/m/a.png")));
        assert_eq!(
            texture_path("-bm 0.5 -s 1 2 3 -clamp on tex\\n.png", d),
            Some(PathBuf::from("/m/tex/n.png"))
        );
        assert_eq!(
            texture_path("-o 1 my file.png", d),
            Some(PathBuf::from("/m/my file.png"))
        );
        assert_eq!(texture_path("-bm 1", d), None);
    }

    #[test]
    fn line_numbers() {
        let d = b"a\nbb\ncc";
        assert_eq!(line_at(d, 2), 1);
        assert_eq!(line_at(d, 5), 2);
        assert_eq!(line_at(d, 7), 3);
        assert_eq!(line_at(d, 0), 1);
    }

    #[test]
    fn roughness_mapping() {
        assert!((roughness_from_shininess(32.0) - 0.49).abs() < 0.01);
        assert!(roughness_from_shininess(0.0) > 0.99);
        assert!(roughness_from_shininess(1000.0) < 0.25);
    }
}

//! The pixel probe on a rendered frame: which object and triangle a pixel
//! shows, its inputs exactly as the frame gave them, and the naga IR
//! interpreter (`crate::probe`) run on them (docs/PROBE.md).
//!
//! For one pixel: the ray through its centre finds the node and triangle
//! the frame drew there (exact ray/triangle tests on the scene's meshes);
//! the pass's shaders are read and judged again, for their naga modules;
//! the vertex shader runs on the triangle's three vertices with the
//! uniforms that draw had ([`Renderer::draw_inputs`]); the varyings are
//! interpolated at the pixel and its quad's three neighbours from the
//! vertices' clip positions, as the rasterizer does (perspective-correct,
//! `noperspective` and `flat` honoured); the fragment shader runs on the
//! quad with the textures read back from the GPU, level by level.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;

use glow::HasContext;
use serde::Serialize;

use super::engine::Renderer;
use super::semantic::Slot;
use super::value::UniformValue;
use crate::gl::{Framebuffer, Texture, TextureFormat};
use crate::glsl::validate::{self, Validation, Verdict};
use crate::probe::texture::{Compare, Filter, Level, SamplerState, Texture as ProbeTexture, Wrap};
use crate::probe::{
    self, FragmentLane, Options, ProbeResult, Quad, SpanMap, Uniforms, Value, VertexInput,
};
use crate::scene::mesh::{MeshData, VERTEX_LAYOUT};
use crate::scene::pick::{self, Ray};
use crate::stage::Stage;

/// What the probe found at one pixel, as `shadelab probe --format json`
/// writes it.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct PixelReport {
    /// From the top left of the rendered image, as in `shadelab render`'s PNG.
    pub pixel: [u32; 2],
    /// What the GPU wrote there; `None` where no object covers the pixel.
    pub gpu_rgba8: Option<[u8; 4]>,
    /// What the probe computed; `None` where no object covers the pixel or
    /// the run stopped.
    pub probe_rgba8: Option<[u8; 4]>,
    pub object: Option<ProbedObject>,
    /// Every source line that ran, in order, with what it assigned.
    pub lines: Vec<ProbedLine>,
    pub flags: Vec<ProbedFlag>,
    pub not_modelled: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProbedObject {
    pub node: usize,
    pub name: String,
    pub triangle: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProbedLine {
    pub file: String,
    pub line: u32,
    pub values: Vec<ProbedValue>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProbedValue {
    pub name: String,
    #[serde(rename = "type")]
    pub type_name: String,
    pub value: String,
    /// The loop iterations it was assigned in, outermost first.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub iterations: Vec<u32>,
    /// The expression it was computed by, as GLSL text (the tree under
    /// the value, for the panel).
    pub expression: String,
    /// A `vec3`/`vec4`'s first three components, for a swatch (as stored:
    /// the panel shows them as the colour they would encode).
    #[serde(skip)]
    pub rgb: Option<[f32; 3]>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProbedFlag {
    pub file: String,
    pub line: u32,
    pub what: String,
}

impl PixelReport {
    /// The report for a terminal: the colours, then each line with its
    /// values, then flags and what was not modelled.
    pub fn human(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        let [x, y] = self.pixel;
        let rgba = |c: Option<[u8; 4]>| match c {
            Some([r, g, b, a]) => format!("{r} {g} {b} {a}"),
            None => "-".into(),
        };
        let _ = writeln!(out, "pixel {x},{y}");
        match &self.object {
            Some(o) => {
                let _ = writeln!(
                    out,
                    "object {} ({}), triangle {}",
                    o.name, o.node, o.triangle
                );
            }
            None => {
                let _ = writeln!(out, "no object covers this pixel");
            }
        }
        let _ = writeln!(out, "gpu   rgba8 {}", rgba(self.gpu_rgba8));
        let _ = writeln!(out, "probe rgba8 {}", rgba(self.probe_rgba8));
        for line in &self.lines {
            let values: Vec<String> = line
                .values
                .iter()
                .map(|v| {
                    let at = if v.iterations.is_empty() {
                        String::new()
                    } else {
                        format!(" (iteration {:?})", v.iterations)
                    };
                    format!("{} {} = {}{at}", v.type_name, v.name, v.value)
                })
                .collect();
            let _ = writeln!(out, "{}:{}: {}", line.file, line.line, values.join("; "));
        }
        for f in &self.flags {
            let _ = writeln!(out, "flag {}:{}: {}", f.file, f.line, f.what);
        }
        for n in &self.not_modelled {
            let _ = writeln!(out, "not modelled: {n}");
        }
        out
    }
}

/// The object pass's two stages, judged again for the probe: their naga
/// modules, analyses and maps back to the user's lines.
pub struct ProbeStages {
    vertex: Judged,
    fragment: Judged,
}

/// Reads and judges a pass's shaders for the probe (no GL: any thread).
pub fn judge_stages(
    vertex: &Path,
    fragment: &Path,
    roots: &[PathBuf],
) -> Result<ProbeStages, String> {
    validate::with_judge_stack(|| {
        Ok(ProbeStages {
            vertex: judge(vertex, Stage::Vertex, roots)?,
            fragment: judge(fragment, Stage::Fragment, roots)?,
        })
    })
    .unwrap_or_else(|e| Err(format!("no thread to judge on: {e}")))
}

/// One stage judged again for the probe.
struct Judged {
    /// Taken out of `validation`, which keeps the bridge's renames.
    module: naga::Module,
    /// The expanded source (includes in place), for the id pass's compile.
    text: String,
    validation: Validation,
    info: naga::valid::ModuleInfo,
    spans: SpanMap,
}

fn judge(path: &Path, stage: Stage, roots: &[PathBuf]) -> Result<Judged, String> {
    let (expanded, mut validation) =
        validate::validate_file(path, stage, roots).map_err(|e| e.diagnostic.to_string())?;
    if validation.verdict != Verdict::Ok {
        return Err(format!(
            "{}: naga's verdict is {:?}, so there is no module to run",
            path.display(),
            validation.verdict
        ));
    }
    let module = validation
        .module
        .take()
        .ok_or_else(|| format!("{}: no module", path.display()))?;
    let info = probe::analyse(&module).map_err(|e| e.to_string())?;
    let spans = SpanMap::new(&validation.bridged, &expanded);
    Ok(Judged {
        module,
        text: expanded.text.clone(),
        validation,
        info,
        spans,
    })
}

/// A rendered frame, ready to be probed at any of its pixels: the frame's
/// pixels read back, the object pass's shaders judged again, and the
/// textures read back from the GPU as draws need them.
pub struct FrameProbe<'r> {
    renderer: &'r Renderer,
    gl: Rc<glow::Context>,
    rgba: Vec<u8>,
    width: u32,
    height: u32,
    pass: Option<usize>,
    stages: Result<Arc<ProbeStages>, String>,
    /// The id pass: per pixel (bottom row first) the node + 1 (0: none)
    /// and the triangle the GPU drew there.
    ids: Result<Vec<[u32; 2]>, String>,
    textures: std::cell::RefCell<HashMap<glow::Texture, Result<Arc<ProbeTexture>, String>>>,
}

/// Renders one frame into `target` and probes pixel `(x, y)` (from the top
/// left). `roots` are the preset's include roots.
pub fn probe_pixel(
    renderer: &mut Renderer,
    gl: &Rc<glow::Context>,
    target: &Framebuffer,
    pixel: [u32; 2],
    roots: &[PathBuf],
) -> PixelReport {
    FrameProbe::new(renderer, gl, target, roots).at(pixel)
}

impl<'r> FrameProbe<'r> {
    /// Renders one frame into `target` (its size) and prepares to probe it,
    /// judging the object pass's shaders (they are read from disk).
    pub fn new(
        renderer: &'r mut Renderer,
        gl: &Rc<glow::Context>,
        target: &Framebuffer,
        roots: &[PathBuf],
    ) -> FrameProbe<'r> {
        let stages = match renderer.object_pass() {
            None => Err("no pass draws the scene's objects".to_string()),
            Some(pass) => {
                let (_, vertex, fragment) = renderer.pass_info(pass);
                judge_stages(vertex, fragment, roots).map(Arc::new)
            }
        };
        FrameProbe::with_stages(renderer, gl, target, stages)
    }

    /// [`FrameProbe::new`] with the object pass's shaders judged already
    /// ([`judge_stages`], on another thread).
    pub fn with_stages(
        renderer: &'r mut Renderer,
        gl: &Rc<glow::Context>,
        target: &Framebuffer,
        stages: Result<Arc<ProbeStages>, String>,
    ) -> FrameProbe<'r> {
        let (width, height) = (target.width(), target.height());
        renderer.render(Some(target), width, height);
        let rgba = target.read_rgba8();
        let pass = renderer.object_pass();
        let ids = match (&stages, pass) {
            (Ok(s), Some(pass)) => id_pass(renderer, gl, [width, height], pass, &s.vertex.text),
            (Err(e), _) => Err(e.clone()),
            (_, None) => Err("no pass draws the scene's objects".into()),
        };
        FrameProbe {
            ids,
            renderer,
            gl: gl.clone(),
            rgba,
            width,
            height,
            pass,
            stages,
            textures: std::cell::RefCell::new(HashMap::new()),
        }
    }

    /// The frame's pixel `(x, y)` from the top left, as the GPU wrote it.
    pub fn gpu_rgba8(&self, [x, y]: [u32; 2]) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let at = (((self.height - 1 - y) * self.width + x) * 4) as usize;
        self.rgba.get(at..at + 4).map(|p| [p[0], p[1], p[2], p[3]])
    }

    /// Probes pixel `(x, y)` (from the top left) of the frame.
    pub fn at(&self, [x, y]: [u32; 2]) -> PixelReport {
        let (width, height) = (self.width, self.height);
        let renderer = self.renderer;
        let gl = &self.gl;
        let mut report = PixelReport {
            pixel: [x, y],
            ..PixelReport::default()
        };
        let Some(gpu) = self.gpu_rgba8([x, y]) else {
            report.not_modelled.push(format!(
                "pixel {x},{y} is outside the {width}x{height} frame"
            ));
            return report;
        };
        // GL's window coordinates: y up from the bottom row.
        let gy = height - 1 - y;
        let aspect = width as f32 / height as f32;
        let view_projection = renderer.camera.view_projection(aspect);
        let ndc = [
            2.0 * (x as f32 + 0.5) / width as f32 - 1.0,
            2.0 * (gy as f32 + 0.5) / height as f32 - 1.0,
        ];
        // What the GPU drew there (the id pass); the ray through the
        // pixel's centre only where the id pass could not be drawn.
        let hit = match &self.ids {
            Ok(ids) => match ids.get((gy * width + x) as usize) {
                Some(&[node, triangle]) if node > 0 => Some(pick::Hit {
                    node: node as usize - 1,
                    triangle: triangle as usize,
                }),
                _ => None,
            },
            Err(e) => {
                report.not_modelled.push(format!("no id pass ({e}): the object is the one the ray through the pixel's centre hits"));
                Ray::through_ndc(&view_projection, ndc).and_then(|r| pick::hit(renderer.scene(), r))
            }
        };
        let Some(hit) = hit else {
            return report;
        };
        let Some(pass) = self.pass else {
            return report;
        };
        report.gpu_rgba8 = Some(gpu);
        let scene = renderer.scene();
        let node = &scene.nodes[hit.node];
        report.object = Some(ProbedObject {
            node: hit.node,
            name: node.name.clone(),
            triangle: hit.triangle,
        });
        let Some(mesh) = node.geometry.and_then(|g| scene.geometries.get(g)) else {
            return report;
        };
        let (vertex, fragment) = match &self.stages {
            Ok(s) => (&s.vertex, &s.fragment),
            Err(e) => {
                report.not_modelled.push(e.clone());
                return report;
            }
        };
        let inputs = renderer.draw_inputs(pass, hit.node);
        let mut notes = Vec::new();
        let mut cache = self.textures.borrow_mut();
        let textures: HashMap<String, Arc<ProbeTexture>> = inputs
            .textures
            .iter()
            .filter_map(|(name, t)| {
                // Shared, not copied: a shadow map is 16 MiB of texels.
                let read = cache
                    .entry(t.raw())
                    .or_insert_with(|| read_back(gl, t).map(Arc::new));
                match read {
                    Ok(t) => Some((name.clone(), t.clone())),
                    Err(e) => {
                        notes.push(format!("texture {name}: {e}"));
                        None
                    }
                }
            })
            .collect();
        drop(cache);
        let vertex_uniforms = uniforms_for(vertex, &inputs.values, &textures, &mut notes);
        let fragment_uniforms = uniforms_for(fragment, &inputs.values, &textures, &mut notes);
        let options = Options {
            spans: Some(&fragment.spans),
            ..Options::llvmpipe()
        };
        let vertex_options = Options {
            spans: Some(&vertex.spans),
            ..Options::llvmpipe()
        };

        // The triangle's three vertices through the vertex shader.
        let vertex_module = &vertex.module;
        let attributes = match probe::inputs(vertex_module, "main", naga::ShaderStage::Vertex) {
            Ok(a) => a,
            Err(e) => {
                report.not_modelled.push(e.to_string());
                return report;
            }
        };
        let indices = &mesh.indices[hit.triangle * 3..hit.triangle * 3 + 3];
        let mut ran = Vec::new();
        for &index in indices {
            let mut input = VertexInput {
                vertex_index: index,
                ..VertexInput::default()
            };
            for a in &attributes {
                let Some(location) = a.location else { continue };
                let floats = attribute(mesh, location, index as usize);
                if let Some(v) = probe::from_f32s(vertex_module, a.ty, &mut floats.as_slice()) {
                    input.attributes.insert(a.name.clone(), v);
                }
            }
            match probe::run_vertex(
                vertex_module,
                &vertex.info,
                "main",
                &input,
                &vertex_uniforms,
                &vertex_options,
            ) {
                Ok(r) if r.not_modelled.is_empty() => ran.push(r),
                Ok(r) => {
                    report
                        .not_modelled
                        .extend(r.not_modelled.iter().map(|s| format!("vertex shader: {s}")));
                    return report;
                }
                Err(e) => {
                    report.not_modelled.push(format!("vertex shader: {e}"));
                    return report;
                }
            }
        }
        let Some(clip) = ran
            .iter()
            .map(|r| r.position())
            .collect::<Option<Vec<[f32; 4]>>>()
        else {
            report
                .not_modelled
                .push("the vertex shader wrote no gl_Position".into());
            return report;
        };

        // Window positions of the vertices; each lane's weights from them.
        let window: Vec<[f32; 3]> = clip
            .iter()
            .map(|c| {
                [
                    (c[0] / c[3] * 0.5 + 0.5) * width as f32,
                    (c[1] / c[3] * 0.5 + 0.5) * height as f32,
                    c[2] / c[3] * 0.5 + 0.5,
                ]
            })
            .collect();
        let area = edge(window[0], window[1], window[2]);
        if area == 0.0 {
            report
                .not_modelled
                .push("the triangle has no area on screen".into());
            return report;
        }
        let fragment_module = &fragment.module;
        let varyings_in = match probe::inputs(fragment_module, "main", naga::ShaderStage::Fragment)
        {
            Ok(v) => v,
            Err(e) => {
                report.not_modelled.push(e.to_string());
                return report;
            }
        };
        let outputs: Vec<HashMap<String, Value>> = ran.iter().map(|r| r.varyings()).collect();
        let lane = |px: u32, py: u32| {
            let p = [px as f32 + 0.5, py as f32 + 0.5, 0.0];
            // Screen-space weights (they go past 0..1 for a helper lane off the
            // triangle, as the GPU's do).
            let screen = [
                edge(window[1], window[2], p) / area,
                edge(window[2], window[0], p) / area,
                edge(window[0], window[1], p) / area,
            ];
            let inv_w = [1.0 / clip[0][3], 1.0 / clip[1][3], 1.0 / clip[2][3]];
            let sum: f32 = (0..3).map(|i| screen[i] * inv_w[i]).sum();
            let perspective = [
                screen[0] * inv_w[0] / sum,
                screen[1] * inv_w[1] / sum,
                screen[2] * inv_w[2] / sum,
            ];
            let depth: f32 = (0..3).map(|i| screen[i] * window[i][2]).sum();
            let mut lane = FragmentLane {
                frag_coord: [p[0], p[1], depth, sum],
                front_facing: area > 0.0,
                primitive_id: hit.triangle as u32,
                ..FragmentLane::at(px, py)
            };
            for input in &varyings_in {
                if input.builtin.is_some() {
                    continue;
                }
                let values: Option<Vec<&Value>> =
                    outputs.iter().map(|o| o.get(&input.name)).collect();
                let Some(values) = values else { continue };
                let value = match input.interpolation {
                    // GL's provoking vertex is the last one.
                    Some(naga::Interpolation::Flat) => Some(values[2].clone()),
                    Some(naga::Interpolation::Linear) => {
                        probe::value::interpolate([values[0], values[1], values[2]], screen)
                    }
                    _ => probe::value::interpolate([values[0], values[1], values[2]], perspective),
                };
                if let Some(v) = value {
                    lane.varyings.insert(input.name.clone(), v);
                }
            }
            lane
        };
        let quad = Quad::around(x, gy, lane);
        let result = match probe::run_fragment(
            fragment_module,
            &fragment.info,
            "main",
            &quad,
            &fragment_uniforms,
            &options,
        ) {
            Ok(r) => r,
            Err(e) => {
                report.not_modelled.push(format!("fragment shader: {e}"));
                return report;
            }
        };
        report.not_modelled.extend(notes);
        fill(&mut report, &result, fragment_module);
        report
    }
}

/// The id pass's fragment shader: which draw (its node + 1) and which
/// triangle of it covers each pixel.
const ID_FRAGMENT: &str = "#version 330 core
uniform uint shadelabDrawId;
out uvec2 shadelabId;
void main() { shadelabId = uvec2(shadelabDrawId, uint(gl_PrimitiveID)); }
";

/// Draws the id pass: the object pass's own vertex shader (so that a
/// shader moving vertices is followed) with [`ID_FRAGMENT`], every draw
/// with the uniforms it had, into an `RG32UI` target; returns its pixels.
fn id_pass(
    renderer: &mut Renderer,
    gl: &Rc<glow::Context>,
    [width, height]: [u32; 2],
    pass: usize,
    vertex: &str,
) -> Result<Vec<[u32; 2]>, String> {
    use crate::gl::program::{compile_shader, link_program};
    let target = Framebuffer::color_depth(gl, width, height, TextureFormat::Rg32Ui)
        .map_err(|e| e.to_string())?;
    let driver = |log: Vec<crate::gl::DriverMessage>| {
        log.iter()
            .map(|m| m.message.clone())
            .collect::<Vec<_>>()
            .join("; ")
    };
    let vs = compile_shader(gl, Stage::Vertex, vertex).map_err(driver)?;
    let fs = compile_shader(gl, Stage::Fragment, ID_FRAGMENT).map_err(driver)?;
    let program = link_program(gl, &[&vs.shader, &fs.shader])
        .map_err(driver)?
        .program;
    // Looked up once for the pass, as a program's table is at link time.
    let uniforms: Vec<(String, &'static str, Slot)> = program
        .active_uniforms()
        .into_iter()
        .filter_map(|u| Some((u.name, u.type_name, Slot::Location(u.location?))))
        .collect();
    let draw_id = uniforms
        .iter()
        .find(|(name, ..)| name == "shadelabDrawId")
        .map(|(_, _, slot)| slot.clone());
    // SAFETY: the context is current; the program is in use while drawing.
    unsafe {
        gl.use_program(Some(program.raw()));
        renderer.draw_objects_with(&target, |r, node| {
            let inputs = r.draw_inputs(pass, node);
            for (name, type_name, slot) in &uniforms {
                if let Some((_, v)) = inputs.values.iter().find(|(n, _)| n == name) {
                    UniformValue::new(v.clone()).apply(gl, type_name, slot, &[]);
                }
            }
            if let Some(slot) = &draw_id {
                UniformValue::new([node as f32 + 1.0]).apply(gl, "uint", slot, &[]);
            }
        });
        let mut bytes = vec![0u8; width as usize * height as usize * 8];
        gl.read_pixels(
            0,
            0,
            width as i32,
            height as i32,
            glow::RG_INTEGER,
            glow::UNSIGNED_INT,
            glow::PixelPackData::Slice(Some(&mut bytes)),
        );
        gl.use_program(None);
        Ok(bytes
            .chunks_exact(8)
            .map(|b| {
                [
                    u32::from_ne_bytes([b[0], b[1], b[2], b[3]]),
                    u32::from_ne_bytes([b[4], b[5], b[6], b[7]]),
                ]
            })
            .collect())
    }
}

/// A stage's uniforms, each given what the draw was given (numbers by
/// name, textures read back); what cannot be set is a note.
fn uniforms_for<'m>(
    judged: &'m Judged,
    values: &[(String, Vec<f32>)],
    textures: &HashMap<String, Arc<ProbeTexture>>,
    notes: &mut Vec<String>,
) -> Uniforms<'m> {
    let module = &judged.module;
    let mut u = Uniforms::new(module, &judged.validation.bridged.renames);
    let wanted: Vec<String> = u.names().map(str::to_string).collect();
    for name in wanted {
        let result = if let Some((_, v)) = values.iter().find(|(n, _)| *n == name) {
            u.set_f32s(&name, v)
        } else if let Some(t) = textures.get(&name) {
            u.set_texture(&name, t.clone())
        } else {
            continue;
        };
        if let Err(e) = result {
            notes.push(format!("uniform {name}: {e}"));
        }
    }
    u
}

/// The signed area (doubled) of `abc` on screen: positive counter-clockwise.
fn edge(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> f32 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// A vertex attribute as the vertex array feeds it: the mesh's components
/// at `location`, completed with GL's (0, 0, 0, 1).
fn attribute(mesh: &MeshData, location: u32, vertex: usize) -> Vec<f32> {
    let data: Vec<f32> = match VERTEX_LAYOUT.iter().find(|a| a.location == location) {
        Some(a) => {
            let floats = mesh.interleaved_vertex(vertex);
            let start = a.offset_floats as usize;
            floats[start..start + a.components as usize].to_vec()
        }
        None => Vec::new(),
    };
    let mut out = [0.0, 0.0, 0.0, 1.0];
    for (slot, v) in out.iter_mut().zip(&data) {
        *slot = *v;
    }
    out.to_vec()
}

/// The report's colour, lines, flags and stops from a fragment run.
fn fill(report: &mut PixelReport, result: &ProbeResult, module: &naga::Module) {
    report.probe_rgba8 = result
        .color(0)
        .map(|c| c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8));
    if result.discarded {
        report.probe_rgba8 = None;
        report
            .not_modelled
            .push("the fragment was discarded".into());
    }
    for line in result.trace.lines() {
        let Some((file, number)) = &line.at else {
            continue;
        };
        report.lines.push(ProbedLine {
            file: file.display().to_string(),
            line: *number,
            values: line
                .entries
                .iter()
                .map(|e| ProbedValue {
                    name: e.name.clone(),
                    type_name: e.type_name.clone().unwrap_or_default(),
                    value: e.value.to_string(),
                    iterations: e.iterations.clone(),
                    rgb: matches!(e.type_name.as_deref(), Some("vec3" | "vec4"))
                        .then(|| e.value.to_f32s())
                        .flatten()
                        .map(|f| [f[0], f[1], f[2]]),
                    expression: probe::function_of(module, result.entry_point, e.function)
                        .map(|f| probe::expression_text(module, f, e.expression))
                        .unwrap_or_default(),
                })
                .collect(),
        });
    }
    for f in &result.flags {
        if let Some(l) = &f.location {
            report.flags.push(ProbedFlag {
                file: l.file.display().to_string(),
                line: l.line,
                what: f.message.clone(),
            });
        }
    }
    report
        .not_modelled
        .extend(result.not_modelled.iter().map(ToString::to_string));
}

/// A texture read back from the GPU, every level, with the sampling state
/// GL holds for it (queried, not assumed: the renderer may change a
/// parameter after creating a texture, as the environment's `WRAP_T`).
fn read_back(gl: &glow::Context, t: &Texture) -> Result<ProbeTexture, String> {
    let format = t.format();
    let (w, h) = (t.width(), t.height());
    // SAFETY: the context is current; the buffers hold what is asked for.
    unsafe {
        gl.bind_texture(glow::TEXTURE_2D, Some(t.raw()));
        let parameter = |p: u32| gl.get_tex_parameter_i32(glow::TEXTURE_2D, p) as u32;
        let wrap = |p: u32| match parameter(p) {
            glow::CLAMP_TO_EDGE => Wrap::ClampToEdge,
            glow::MIRRORED_REPEAT => Wrap::MirroredRepeat,
            glow::CLAMP_TO_BORDER => Wrap::ClampToBorder,
            _ => Wrap::Repeat,
        };
        let (min_filter, mipmap) = match parameter(glow::TEXTURE_MIN_FILTER) {
            glow::NEAREST => (Filter::Nearest, None),
            glow::LINEAR => (Filter::Linear, None),
            glow::NEAREST_MIPMAP_NEAREST => (Filter::Nearest, Some(Filter::Nearest)),
            glow::LINEAR_MIPMAP_NEAREST => (Filter::Linear, Some(Filter::Nearest)),
            glow::NEAREST_MIPMAP_LINEAR => (Filter::Nearest, Some(Filter::Linear)),
            _ => (Filter::Linear, Some(Filter::Linear)),
        };
        let mag_filter = match parameter(glow::TEXTURE_MAG_FILTER) {
            glow::NEAREST => Filter::Nearest,
            _ => Filter::Linear,
        };
        let compare =
            (parameter(glow::TEXTURE_COMPARE_MODE) == glow::COMPARE_REF_TO_TEXTURE).then(|| {
                match parameter(glow::TEXTURE_COMPARE_FUNC) {
                    glow::GEQUAL => Compare::GreaterEqual,
                    glow::LESS => Compare::Less,
                    glow::GREATER => Compare::Greater,
                    glow::EQUAL => Compare::Equal,
                    glow::NOTEQUAL => Compare::NotEqual,
                    glow::ALWAYS => Compare::Always,
                    glow::NEVER => Compare::Never,
                    _ => Compare::LessEqual,
                }
            });
        let full_chain = 32 - w.max(h).max(1).leading_zeros();
        let max_level = parameter(glow::TEXTURE_MAX_LEVEL).min(full_chain - 1);
        let levels_count = if mipmap.is_some() { max_level + 1 } else { 1 };
        let mut levels = Vec::new();
        for level in 0..levels_count {
            let lw = (w >> level).max(1);
            let lh = (h >> level).max(1);
            let floats = |format: u32, per: usize| {
                let mut bytes = vec![0u8; lw as usize * lh as usize * per * 4];
                gl.get_tex_image(
                    glow::TEXTURE_2D,
                    level as i32,
                    format,
                    glow::FLOAT,
                    glow::PixelPackData::Slice(Some(&mut bytes)),
                );
                bytes
                    .chunks_exact(4)
                    .map(|b| f32::from_ne_bytes([b[0], b[1], b[2], b[3]]))
                    .collect::<Vec<f32>>()
            };
            let texels: Vec<[f32; 4]> = if format.is_depth() {
                floats(glow::DEPTH_COMPONENT, 1)
                    .into_iter()
                    .map(|d| [d, 0.0, 0.0, 1.0])
                    .collect()
            } else if format.takes_u8() {
                // 8 bits a channel: the stored bytes, decoded as the
                // sampler decodes them.
                let mut bytes = vec![0u8; (lw * lh * 4) as usize];
                gl.get_tex_image(
                    glow::TEXTURE_2D,
                    level as i32,
                    glow::RGBA,
                    glow::UNSIGNED_BYTE,
                    glow::PixelPackData::Slice(Some(&mut bytes)),
                );
                let one = ProbeTexture::from_rgba8(
                    lw,
                    lh,
                    &bytes,
                    format.is_srgb(),
                    SamplerState::default(),
                )
                .map_err(|e| e.to_string())?;
                one.levels
                    .into_iter()
                    .next()
                    .map(|l| l.texels)
                    .unwrap_or_default()
            } else {
                floats(glow::RGBA, 4)
                    .chunks_exact(4)
                    .map(|c| [c[0], c[1], c[2], c[3]])
                    .collect()
            };
            levels.push(Level {
                width: lw,
                height: lh,
                texels,
            });
        }
        let sampler = SamplerState {
            wrap_s: wrap(glow::TEXTURE_WRAP_S),
            wrap_t: wrap(glow::TEXTURE_WRAP_T),
            mag_filter,
            min_filter,
            mipmap,
            max_level: levels_count - 1,
            compare,
            ..SamplerState::default()
        };
        let mut texture = ProbeTexture::from_levels(levels, sampler).map_err(|e| e.to_string())?;
        texture.fixed_point_depth = format == TextureFormat::Depth24;
        Ok(texture)
    }
}

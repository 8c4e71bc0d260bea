//! A pass's program, built from its files through every judge: include
//! expansion, bridge + lint + naga, then the driver's compile and link.
//!
//! naga's `error` blocks (the user's line is known); `unchecked` goes on to
//! the driver, which has the last word. The result carries the program, its
//! uniform table (locations found once, here) and each user uniform's
//! default from the shader (`@default`, else the GLSL initialiser).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use crate::check::driver_diagnostics;
use crate::diag::{Diagnostic, Origin, Severity};
use crate::gl::{self, Program};
use crate::glsl::reflect::{self, ReflectedUniform};
use crate::glsl::source::{self, Expanded, SourceLoader};
use crate::glsl::validate::{self, Verdict};
use crate::platform::driver_sandbox::{self, Job, SandboxError};
use crate::stage::Stage;

use super::semantic::UniformTable;

/// A linked program with what the renderer needs to feed it.
pub struct PassProgram {
    pub program: Program,
    pub table: UniformTable,
    /// An exported program's uniform blocks (empty for the others).
    pub blocks: crate::render::semantic::BlockFeeds,
    /// Defaults from the shaders, by uniform name (annotation, else initialiser).
    pub shader_defaults: HashMap<String, Vec<f32>>,
    /// The uniforms as the shaders declare them (for the UI).
    pub reflected: Vec<ReflectedUniform>,
    /// Warnings and notes from every judge.
    pub diagnostics: Vec<Diagnostic>,
    /// Every file the program was built from (shaders and their includes).
    pub files: Vec<PathBuf>,
    /// naga's verdicts per stage, vertex then fragment.
    pub verdicts: [Verdict; 2],
    /// Why a stage is `unchecked`, both stages' reasons.
    pub unchecked: Vec<validate::Unchecked>,
}

/// A [`PassProgram`] on its way from the context that linked it (the
/// reload worker's) to one that shares its objects (the frame thread's):
/// the program as a bare name, and everything else as plain data.
pub struct DetachedProgram {
    pub program: gl::SharedProgram,
    pub table: UniformTable,
    pub shader_defaults: HashMap<String, Vec<f32>>,
    pub reflected: Vec<ReflectedUniform>,
    pub diagnostics: Vec<Diagnostic>,
    pub files: Vec<PathBuf>,
    pub verdicts: [Verdict; 2],
    pub unchecked: Vec<validate::Unchecked>,
}

// It crosses from the reload worker to the GL thread.
const _: fn() = || {
    fn assert_send<T: Send>() {}
    assert_send::<DetachedProgram>();
};

impl PassProgram {
    /// Lets go of the program object (see [`gl::Program::into_shared`]).
    pub fn detach(self) -> DetachedProgram {
        DetachedProgram {
            program: self.program.into_shared(),
            table: self.table,
            shader_defaults: self.shader_defaults,
            reflected: self.reflected,
            diagnostics: self.diagnostics,
            files: self.files,
            verdicts: self.verdicts,
            unchecked: self.unchecked,
        }
    }
}

impl DetachedProgram {
    /// Owns the program again in `gl`'s context, which shares objects with
    /// the one that linked it and has seen that context's work complete.
    /// The uniform table (locations, sampler units) is the program's own
    /// state and carries over as it is.
    pub fn attach(self, gl: &Rc<glow::Context>) -> PassProgram {
        PassProgram {
            program: Program::adopt(gl, self.program),
            table: self.table,
            blocks: Vec::new(),
            shader_defaults: self.shader_defaults,
            reflected: self.reflected,
            diagnostics: self.diagnostics,
            files: self.files,
            verdicts: self.verdicts,
            unchecked: self.unchecked,
        }
    }
}

/// Why a program was not built: every diagnostic, errors first.
#[derive(Debug, Clone)]
pub struct ProgramError {
    pub diagnostics: Vec<Diagnostic>,
    pub files: Vec<PathBuf>,
}

impl std::fmt::Display for ProgramError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.diagnostics.iter().find(|d| d.is_error()) {
            Some(d) => write!(f, "{d}"),
            None => write!(f, "the program could not be built"),
        }
    }
}

impl std::error::Error for ProgramError {}

/// One stage after the GL-free judges.
pub struct StageSource {
    pub expanded: Expanded,
    pub verdict: Verdict,
    pub validation: validate::Validation,
}

/// Both stages judged without GL (includes, bridge, lint, naga): the part
/// of a build that runs on a worker thread. [`link`] finishes it on the GL thread.
pub struct Prepared {
    pub vertex: StageSource,
    pub fragment: StageSource,
}

impl Prepared {
    /// Every file the program is built from (shaders and includes).
    pub fn files(&self) -> Vec<PathBuf> {
        let mut files: Vec<PathBuf> = self
            .vertex
            .expanded
            .paths()
            .map(Path::to_path_buf)
            .collect();
        for p in self.fragment.expanded.paths() {
            if !files.iter().any(|f| f == p) {
                files.push(p.to_path_buf());
            }
        }
        files
    }
}

// A prepared program moves from the reload worker to the GL thread.
const _: fn() = || {
    fn assert_send<T: Send>() {}
    assert_send::<Prepared>();
};

/// The GL-free half of [`build`]: expand, bridge, lint and validate both stages.
pub fn prepare(
    vertex: &Path,
    fragment: &Path,
    loader: &mut dyn SourceLoader,
) -> Result<Prepared, ProgramError> {
    let prepared = Prepared {
        vertex: judge(vertex, Stage::Vertex, loader)?,
        fragment: judge(fragment, Stage::Fragment, loader)?,
    };
    survive_driver(&prepared, vertex, fragment)?;
    Ok(prepared)
}

/// Compiles and links the program in the driver sandbox first, when the
/// process has one: a source that crashes or hangs the driver there never
/// reaches the context that draws. The sandbox's compile errors are left
/// to [`link`], which reports them on the user's lines.
fn survive_driver(prepared: &Prepared, vertex: &Path, fragment: &Path) -> Result<(), ProgramError> {
    let texts = [
        (Stage::Vertex, &prepared.vertex.expanded.text, vertex),
        (Stage::Fragment, &prepared.fragment.expanded.text, fragment),
    ];
    let job = |stages: &[usize], link: bool| Job {
        compatibility: false,
        stages: stages
            .iter()
            .map(|&i| (texts[i].0, texts[i].1.clone()))
            .collect(),
        link,
    };
    let failure = match driver_sandbox::prove(&job(&[0, 1], true)) {
        Ok(_) | Err(SandboxError::Unavailable(_)) => return Ok(()),
        Err(e) => e,
    };
    // Which stage was it? Each alone, without the link; else the link.
    let culprit = (0..2).find_map(|i| match driver_sandbox::prove(&job(&[i], false)) {
        Err(e @ (SandboxError::Crashed(_) | SandboxError::TimedOut)) => Some((i, e)),
        _ => None,
    });
    let (path, error) = match culprit {
        Some((i, e)) => (texts[i].2, e.to_string()),
        None => (fragment, format!("{failure} (while linking)")),
    };
    Err(ProgramError {
        diagnostics: vec![
            Diagnostic::error(Origin::Driver, error).at(crate::check::file_location(path)),
        ],
        files: prepared.files(),
    })
}

fn judge(
    path: &Path,
    stage: Stage,
    loader: &mut dyn SourceLoader,
) -> Result<StageSource, ProgramError> {
    let expanded = source::expand(path, loader).map_err(|e| ProgramError {
        diagnostics: vec![e.diagnostic],
        files: vec![path.to_path_buf()],
    })?;
    let validation = validate::validate(&expanded, stage);
    if validation.verdict == Verdict::Error {
        return Err(ProgramError {
            diagnostics: validation.diagnostics.clone(),
            files: expanded.paths().map(Path::to_path_buf).collect(),
        });
    }
    Ok(StageSource {
        verdict: validation.verdict,
        expanded,
        validation,
    })
}

/// The names a driver quotes in a message: Mesa writes `` `name' ``, others
/// `"name"` or `'name'`.
fn quoted_names(message: &str) -> impl Iterator<Item = &str> {
    message
        .split(['`', '"', '\''])
        .skip(1)
        .step_by(2)
        .filter(|n| !n.is_empty() && n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
}

/// Where a stage declares `name` as a global `in`, `out`, `uniform`,
/// `varying` or `attribute` (at the name, on the user's line).
fn interface_declaration(src: &StageSource, name: &str) -> Option<crate::diag::Location> {
    let text = &src.expanded.text;
    let mut depth = 0i32;
    let mut qualified = false;
    for t in src
        .validation
        .tokens
        .iter()
        .filter(|t| !t.is_trivia() && !t.directive)
    {
        match t.text(text) {
            "{" => depth += 1,
            "}" => depth -= 1,
            ";" if depth == 0 => qualified = false,
            "in" | "out" | "uniform" | "varying" | "attribute" if depth == 0 => qualified = true,
            word if depth == 0 && qualified && word == name => {
                return src.expanded.locate(t.line, t.column);
            }
            _ => {}
        }
    }
    None
}

/// A neutral program for a pass whose own program could not be built at
/// start: mid-grey surfaces, so that the scene is visible and nothing
/// pretends to be the user's shading.
pub fn placeholder(gl: &Rc<glow::Context>) -> Result<PassProgram, ProgramError> {
    const VERTEX: &str = "#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 worldTransform;    // @hidden
uniform mat4 viewProjTransform; // @hidden
void main() { gl_Position = viewProjTransform * worldTransform * vec4(position, 1.0); }
";
    const FRAGMENT: &str = "#version 330 core
out vec4 color;
void main() { color = vec4(0.25, 0.25, 0.25, 1.0); }
";
    let (vertex, fragment) = (
        Path::new("<shadelab placeholder>.vert"),
        Path::new("<shadelab placeholder>.frag"),
    );
    let mut loader = source::MemoryLoader::default()
        .with(vertex, VERTEX)
        .with(fragment, FRAGMENT);
    build(gl, vertex, fragment, &mut loader)
}

/// Builds a program from a vertex and a fragment shader file.
pub fn build(
    gl: &Rc<glow::Context>,
    vertex: &Path,
    fragment: &Path,
    loader: &mut dyn SourceLoader,
) -> Result<PassProgram, ProgramError> {
    link(gl, prepare(vertex, fragment, loader)?)
}

/// The GL half of [`build`]: the driver's compile and link, then the uniform table.
pub fn link(gl: &Rc<glow::Context>, prepared: Prepared) -> Result<PassProgram, ProgramError> {
    let files = prepared.files();
    let Prepared {
        vertex: vs,
        fragment: fs,
    } = prepared;
    let mut diagnostics: Vec<Diagnostic> = vs
        .validation
        .diagnostics
        .iter()
        .chain(&fs.validation.diagnostics)
        .cloned()
        .collect();
    let fail = |mut diagnostics: Vec<Diagnostic>, files: &[PathBuf]| {
        diagnostics.sort_by_key(|d| d.severity);
        ProgramError {
            diagnostics,
            files: files.to_vec(),
        }
    };

    let compile = |src: &StageSource, stage: Stage| {
        gl::compile_shader(gl, stage, &src.expanded.text)
            .map_err(|m| driver_diagnostics(&m, &src.expanded))
    };
    let vertex_shader = match compile(&vs, Stage::Vertex) {
        Ok(c) => {
            diagnostics.extend(driver_diagnostics(&c.log, &vs.expanded));
            c.shader
        }
        Err(d) => {
            diagnostics.extend(d);
            return Err(fail(diagnostics, &files));
        }
    };
    let fragment_shader = match compile(&fs, Stage::Fragment) {
        Ok(c) => {
            diagnostics.extend(driver_diagnostics(&c.log, &fs.expanded));
            c.shader
        }
        Err(d) => {
            diagnostics.extend(d);
            return Err(fail(diagnostics, &files));
        }
    };
    let linked = match gl::link_program(gl, &[&vertex_shader, &fragment_shader]) {
        Ok(l) => l,
        Err(messages) => {
            // Link messages carry no line: they go to the declaration of
            // the interface name they quote, else to the fragment shader.
            for m in messages {
                let mut d =
                    Diagnostic::new(m.severity, Origin::Driver, format!("link: {}", m.message));
                let place = quoted_names(&m.message)
                    .find_map(|name| {
                        // "vertex shader output `x' … fragment shader input": the
                        // stage that comes last in the message declared it last.
                        let order = if m.message.contains("fragment shader input") {
                            [&fs, &vs]
                        } else {
                            [&vs, &fs]
                        };
                        order.iter().find_map(|s| interface_declaration(s, name))
                    })
                    .or_else(|| fs.expanded.locate(1, 1));
                if let Some(loc) = place {
                    d = d.at(loc);
                }
                diagnostics.push(d);
            }
            return Err(fail(diagnostics, &files));
        }
    };
    for m in &linked.log {
        if m.severity != Severity::Note {
            diagnostics.push(Diagnostic::new(
                m.severity,
                Origin::Driver,
                format!("link: {}", m.message),
            ));
        }
    }

    let (shader_defaults, reflected, warnings) = shader_defaults(&vs, &fs);
    diagnostics.extend(warnings);
    let table = UniformTable::new(gl, &linked.program);
    for (name, expected) in &table.mismatched {
        diagnostics.push(Diagnostic::warning(
            Origin::Lint,
            format!("`{name}` is a semantic uniform of type `{expected}`; declared otherwise, the engine does not feed it"),
        ));
    }
    Ok(PassProgram {
        program: linked.program,
        table,
        blocks: Vec::new(),
        shader_defaults,
        reflected,
        diagnostics,
        files,
        verdicts: [vs.verdict, fs.verdict],
        unchecked: vs
            .validation
            .unchecked
            .iter()
            .chain(&fs.validation.unchecked)
            .cloned()
            .collect(),
    })
}

/// Each user uniform's default from the shaders (`@default`, else the
/// GLSL initialiser), the reflected uniforms, and annotation warnings.
fn shader_defaults(
    vs: &StageSource,
    fs: &StageSource,
) -> (
    HashMap<String, Vec<f32>>,
    Vec<ReflectedUniform>,
    Vec<Diagnostic>,
) {
    let mut diagnostics = Vec::new();
    let mut shader_defaults = HashMap::new();
    let mut reflected = Vec::new();
    for src in [vs, fs] {
        let (uniforms, warnings) = reflect::reflect(&src.validation, &src.expanded);
        diagnostics.extend(warnings);
        for u in uniforms {
            let default = u
                .annotations
                .default
                .as_ref()
                .map(|v| v.iter().map(|&x| x as f32).collect::<Vec<f32>>())
                .or_else(|| {
                    u.initializer
                        .as_ref()
                        .map(|v| v.iter().map(|&x| x as f32).collect())
                });
            if let Some(d) = default {
                shader_defaults.entry(u.name.clone()).or_insert(d);
            }
            if !reflected
                .iter()
                .any(|r: &ReflectedUniform| r.name == u.name)
            {
                reflected.push(u);
            }
        }
    }
    (shader_defaults, reflected, diagnostics)
}

/// A pass's program linked from the exported GLSL 330 of its two stages
/// (`export`, docs/EXPORT.md) instead of the user's source, fed through
/// the loose uniforms' blocks that the sidecars lay out, with the defaults
/// and annotations of `prepared`, the source's own judgement. The
/// renderer draws with it as with the original: the proof that an export
/// means what its source means.
pub fn link_exported(
    gl: &Rc<glow::Context>,
    prepared: &Prepared,
    vertex: &crate::export::Exported,
    fragment: &crate::export::Exported,
) -> Result<PassProgram, ProgramError> {
    let files = prepared.files();
    let driver = |messages: Vec<crate::gl::DriverMessage>| ProgramError {
        diagnostics: messages
            .into_iter()
            .map(|m| Diagnostic::new(m.severity, Origin::Driver, m.message))
            .collect(),
        files: files.clone(),
    };
    let text = |e: &crate::export::Exported| e.text().unwrap_or_default().to_string();
    let vs = gl::compile_shader(gl, Stage::Vertex, &text(vertex)).map_err(driver)?;
    let fs = gl::compile_shader(gl, Stage::Fragment, &text(fragment)).map_err(driver)?;
    let linked = gl::link_program(gl, &[&vs.shader, &fs.shader]).map_err(driver)?;
    let (table, blocks) =
        UniformTable::for_export(gl, &linked.program, &[&vertex.sidecar, &fragment.sidecar])
            .map_err(|e| ProgramError {
                diagnostics: vec![Diagnostic::error(Origin::Internal, e)],
                files: files.clone(),
            })?;
    let (shader_defaults, reflected, diagnostics) =
        shader_defaults(&prepared.vertex, &prepared.fragment);
    Ok(PassProgram {
        program: linked.program,
        table,
        blocks,
        shader_defaults,
        reflected,
        diagnostics,
        files,
        verdicts: [prepared.vertex.verdict, prepared.fragment.verdict],
        unchecked: Vec::new(),
    })
}

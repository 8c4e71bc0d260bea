//! Export: a checked shader's validated naga module as WGSL, SPIR-V,
//! GLSL ES 3.00, GLSL 330, MSL and HLSL, each with a JSON binding sidecar.
//!
//! Only a shader naga judged `ok` is exported: an `unchecked` one was never
//! modelled by naga (the driver alone judged it), an `error` one has no
//! module. [`module::prepare`] gathers the loose uniforms into one block
//! and numbers the resources; each back end then writes the same module.
//! No GL, no winit, no egui. The back ends recurse on nested expressions:
//! call this on a judge stack (`validate::with_judge_stack`), as `check`
//! does. docs/EXPORT.md has the binding layout and what each target loses.

pub mod job;
pub mod module;
pub mod portable;
pub mod sidecar;

use std::collections::HashMap;
use std::fmt;
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use naga::back;
use naga::proc::Layouter;
use naga::{AddressSpace, Binding, Handle, ImageClass, ImageDimension, ScalarKind, TypeInner};

use crate::glsl::bridge::{Bridged, UniformCarrier};
use crate::glsl::validate::{self, Validation, Verdict};
use crate::stage::Stage;
use module::{Carried, UNIFORMS_VAR};
use sidecar::{Block, Member, Sidecar, Target, Texture, Varying};

/// A target language.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Format {
    Wgsl,
    Spv,
    GlslEs,
    Glsl330,
    Msl,
    Hlsl,
}

impl Format {
    pub const ALL: [Format; 6] = [
        Format::Wgsl,
        Format::Spv,
        Format::GlslEs,
        Format::Glsl330,
        Format::Msl,
        Format::Hlsl,
    ];

    /// The name on the command line and in sidecars.
    pub fn name(self) -> &'static str {
        match self {
            Format::Wgsl => "wgsl",
            Format::Spv => "spv",
            Format::GlslEs => "glsl-es",
            Format::Glsl330 => "glsl330",
            Format::Msl => "msl",
            Format::Hlsl => "hlsl",
        }
    }

    pub fn parse(s: &str) -> Option<Format> {
        Format::ALL.into_iter().find(|f| f.name() == s)
    }

    /// The language's own name, for people.
    pub fn title(self) -> &'static str {
        match self {
            Format::Wgsl => "WGSL",
            Format::Spv => "SPIR-V",
            Format::GlslEs => "GLSL ES 3.00",
            Format::Glsl330 => "GLSL 330",
            Format::Msl => "MSL",
            Format::Hlsl => "HLSL",
        }
    }

    /// The output file's extension, after `<name>.<stage>.`.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Wgsl => "wgsl",
            Format::Spv => "spv",
            Format::GlslEs => "es.glsl",
            Format::Glsl330 => "330.glsl",
            Format::Msl => "metal",
            Format::Hlsl => "hlsl",
        }
    }

    fn is_glsl(self) -> bool {
        matches!(self, Format::GlslEs | Format::Glsl330)
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why a shader was not exported.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ExportError {
    /// The checker or naga rejected it.
    #[error("the shader has errors ({0}); fix them to export it")]
    Rejected(String),
    /// naga could not model it; the driver alone judged it.
    #[error("the shader is unchecked ({0}): naga cannot model it, so there is no module to export")]
    Unchecked(String),
    /// naga checked it with element 0 standing for an element it cannot
    /// know ([`crate::glsl::bridge::Bridged::stand_ins`]).
    #[error(
        "naga checked the types of {0} with element 0 standing in; the module reads element 0 there, so it is not exported"
    )]
    StandIn(String),
    #[error("geometry shaders cannot be exported: naga has no geometry stage")]
    Geometry,
    /// naga checked it with a uniform block as plain variables: naga cannot
    /// lay the block out as GL does, so an export would read other bytes.
    #[error(
        "naga cannot lay out {0} as GL does (it checked the shader with the block as plain variables), so an export would read other bytes than the application writes"
    )]
    BlockLayout(String),
    /// A loose uniform that no block can hold as the source declares it.
    #[error("the uniform `{name}` cannot be carried in the exported uniform block: {why}")]
    Uniform { name: String, why: String },
    /// The module made for export did not validate (a bug of ours).
    #[error("internal error: the module made for export does not validate: {0}")]
    Invalid(String),
    /// A back end refused the module, or panicked on it. `at`: where the
    /// shader first uses what the target lacks, when that is known (a
    /// byte offset in the bridged text naga read).
    #[error("naga's {format} back end: {message}")]
    Backend {
        format: Format,
        message: String,
        at: Option<usize>,
    },
    /// The file or one of its includes could not be read or expanded.
    #[error("{message}")]
    Read {
        message: String,
        /// An I/O error (exit status 2), not a mistake in the shader.
        io: bool,
    },
}

impl ExportError {
    /// Whether this is an I/O error (`check`'s exit status 2) rather than
    /// a refusal (1).
    pub fn is_io(&self) -> bool {
        matches!(self, ExportError::Read { io: true, .. })
    }
}

/// Reads, checks (naga's path, no driver) and prepares one shader file,
/// its includes found beside it or under `include_roots`.
pub fn load(
    path: &Path,
    stage: Stage,
    include_roots: &[PathBuf],
) -> Result<Exportable, ExportError> {
    let (_, validation) =
        validate::validate_file(path, stage, include_roots).map_err(|e| ExportError::Read {
            message: e.diagnostic.to_string(),
            io: e.io,
        })?;
    exportable(&validation, stage, path)
}

/// What a back end wrote.
#[derive(Debug, Clone, PartialEq)]
pub enum Code {
    Text(String),
    SpirV(Vec<u32>),
}

/// One exported stage: the code and its sidecar.
#[derive(Debug, Clone)]
pub struct Exported {
    pub format: Format,
    pub code: Code,
    pub sidecar: Sidecar,
}

impl Exported {
    /// The file's bytes (SPIR-V little-endian words).
    pub fn bytes(&self) -> Vec<u8> {
        match &self.code {
            Code::Text(t) => t.clone().into_bytes(),
            Code::SpirV(words) => words.iter().flat_map(|w| w.to_le_bytes()).collect(),
        }
    }

    /// The text, for text formats.
    pub fn text(&self) -> Option<&str> {
        match &self.code {
            Code::Text(t) => Some(t),
            Code::SpirV(_) => None,
        }
    }

    /// The sidecar as pretty JSON.
    pub fn sidecar_json(&self) -> String {
        serde_json::to_string_pretty(&self.sidecar).unwrap_or_default() + "\n"
    }
}

/// The MSL versions tried, lowest first.
const MSL_VERSIONS: [(u8, u8); 5] = [(2, 0), (2, 1), (2, 2), (2, 3), (2, 4)];

/// The output's and the sidecar's file names: `<name>.<stage>.<ext>` and
/// `<name>.<stage>.<format>.json`.
pub fn file_names(name: &str, stage: Stage, format: Format) -> (String, String) {
    (
        format!("{name}.{}.{}", stage.short(), format.extension()),
        format!("{name}.{}.{}.json", stage.short(), format.name()),
    )
}

/// A checked shader made ready for every back end.
pub struct Exportable {
    /// For SPIR-V and GLSL, which have `inverse`.
    native: module::Prepared,
    /// For WGSL, MSL and HLSL when the shader calls `inverse`: the module
    /// naga made of the text with [`INVERSE_POLYFILL`].
    portable: Option<Result<module::Prepared, ExportError>>,
    stage: Stage,
    source: PathBuf,
    /// `readable(bridged name)` → the user's name (`t_1` → `t[1]`).
    user_names: HashMap<String, String>,
    /// The user's type of each `sampler*` uniform, by its user name.
    sampler_types: HashMap<String, String>,
    /// What this shader loses in every target, beyond the format's notes.
    losses: Vec<String>,
}

/// Refuses what cannot be exported; else the module, ready.
pub fn exportable(
    validation: &Validation,
    stage: Stage,
    source: &Path,
) -> Result<Exportable, ExportError> {
    if stage == Stage::Geometry {
        return Err(ExportError::Geometry);
    }
    match validation.verdict {
        Verdict::Error => {
            let first = validation
                .diagnostics
                .iter()
                .find(|d| d.is_error())
                .map(|d| match d.line() {
                    Some(line) => format!("line {line}: {}", d.message),
                    None => d.message.clone(),
                })
                .unwrap_or_else(|| "naga rejected it".into());
            return Err(ExportError::Rejected(first));
        }
        Verdict::Unchecked => {
            let reasons = validation.unchecked_reasons();
            let why = if reasons.is_empty() {
                "naga cannot check it".to_string()
            } else {
                reasons.join("; ")
            };
            return Err(ExportError::Unchecked(why));
        }
        Verdict::Ok => {}
    }
    if let Some(s) = validation.bridged.stand_ins.first() {
        return Err(ExportError::StandIn(format!(
            "{} (line {})",
            s.construct, s.line
        )));
    }
    if let Some(block) = validation.layouts_left_to_driver.first() {
        let line = block
            .location
            .as_ref()
            .map_or(String::new(), |l| format!(" (line {})", l.line));
        return Err(ExportError::BlockLayout(format!("a uniform block{line}")));
    }
    let Some(module) = &validation.module else {
        return Err(ExportError::Invalid(
            "an `ok` verdict without a module".into(),
        ));
    };
    let native = guarded(None, || module::prepare(module, &validation.bridged, stage))?;
    let portable = uses_inverse(module).then(|| {
        let bridged = with_inverse_polyfill(&validation.bridged).ok_or_else(|| {
            ExportError::Invalid("no `#version` line for the `inverse` polyfill".into())
        })?;
        let module = validate::run_naga(&bridged, stage).map_err(|f| {
            let why = f
                .errors
                .first()
                .map(|e| e.message.clone())
                .unwrap_or_default();
            ExportError::Uniform {
                name: "inverse".into(),
                why: format!("naga rejected the `inverse` polyfill: {why}"),
            }
        })?;
        guarded(None, || module::prepare(&module, &bridged, stage))
    });
    Ok(Exportable {
        native,
        portable,
        stage,
        source: source.to_path_buf(),
        user_names: user_names(&validation.bridged),
        sampler_types: validation
            .bridged
            .uniforms
            .iter()
            .filter(|u| u.carrier == UniformCarrier::Sampler)
            .map(|u| (u.name.clone(), u.glsl_type.clone()))
            .collect(),
        losses: losses(&validation.bridged, stage),
    })
}

/// What the bridge made of the shader that no export carries.
fn losses(bridged: &Bridged, stage: Stage) -> Vec<String> {
    let mut out = Vec::new();
    // A vertex shader's clip distances become the built-in output again
    // (module::clip_distances); what a fragment shader reads of them does not.
    if stage != Stage::Vertex && bridged.made(crate::glsl::bridge::CLIP_DISTANCE) {
        out.push("`gl_ClipDistance` is read from a private array for naga (docs/VALIDATION.md): the export reads zeros, not the interpolated distances".into());
    }
    if bridged.made(crate::glsl::bridge::DEPTH_RANGE) {
        out.push("`gl_DepthRange` is a private struct for naga (docs/VALIDATION.md): the export reads zeros, not the depth range".into());
    }
    out
}

/// `inverse` for the targets whose languages have none (WGSL, MSL, HLSL),
/// in the GLSL naga reads, before the user's code: cofactors over the
/// determinant (for `mat4`, by the 2×2 minors of the first two and the
/// last two columns).
const INVERSE_POLYFILL: &str = concat!(
    "mat2 _sl_inverse(mat2 _sl_m) { return mat2(_sl_m[1][1], -_sl_m[0][1], -_sl_m[1][0], _sl_m[0][0]) * (1.0 / (_sl_m[0][0] * _sl_m[1][1] - _sl_m[1][0] * _sl_m[0][1])); }\n",
    "mat3 _sl_inverse(mat3 _sl_m) { mat3 _sl_r = mat3(cross(_sl_m[1], _sl_m[2]), cross(_sl_m[2], _sl_m[0]), cross(_sl_m[0], _sl_m[1])); return transpose(_sl_r) * (1.0 / dot(_sl_m[0], _sl_r[0])); }\n",
    "mat4 _sl_inverse(mat4 _sl_m) { float _sl_s0 = _sl_m[0][0]*_sl_m[1][1] - _sl_m[1][0]*_sl_m[0][1]; float _sl_s1 = _sl_m[0][0]*_sl_m[1][2] - _sl_m[1][0]*_sl_m[0][2]; float _sl_s2 = _sl_m[0][0]*_sl_m[1][3] - _sl_m[1][0]*_sl_m[0][3]; float _sl_s3 = _sl_m[0][1]*_sl_m[1][2] - _sl_m[1][1]*_sl_m[0][2]; float _sl_s4 = _sl_m[0][1]*_sl_m[1][3] - _sl_m[1][1]*_sl_m[0][3]; float _sl_s5 = _sl_m[0][2]*_sl_m[1][3] - _sl_m[1][2]*_sl_m[0][3]; float _sl_c5 = _sl_m[2][2]*_sl_m[3][3] - _sl_m[3][2]*_sl_m[2][3]; float _sl_c4 = _sl_m[2][1]*_sl_m[3][3] - _sl_m[3][1]*_sl_m[2][3]; float _sl_c3 = _sl_m[2][1]*_sl_m[3][2] - _sl_m[3][1]*_sl_m[2][2]; float _sl_c2 = _sl_m[2][0]*_sl_m[3][3] - _sl_m[3][0]*_sl_m[2][3]; float _sl_c1 = _sl_m[2][0]*_sl_m[3][2] - _sl_m[3][0]*_sl_m[2][2]; float _sl_c0 = _sl_m[2][0]*_sl_m[3][1] - _sl_m[3][0]*_sl_m[2][1]; float _sl_d = 1.0 / (_sl_s0*_sl_c5 - _sl_s1*_sl_c4 + _sl_s2*_sl_c3 + _sl_s3*_sl_c2 - _sl_s4*_sl_c1 + _sl_s5*_sl_c0); return mat4(_sl_m[1][1]*_sl_c5 - _sl_m[1][2]*_sl_c4 + _sl_m[1][3]*_sl_c3, -_sl_m[0][1]*_sl_c5 + _sl_m[0][2]*_sl_c4 - _sl_m[0][3]*_sl_c3, _sl_m[3][1]*_sl_s5 - _sl_m[3][2]*_sl_s4 + _sl_m[3][3]*_sl_s3, -_sl_m[2][1]*_sl_s5 + _sl_m[2][2]*_sl_s4 - _sl_m[2][3]*_sl_s3, -_sl_m[1][0]*_sl_c5 + _sl_m[1][2]*_sl_c2 - _sl_m[1][3]*_sl_c1, _sl_m[0][0]*_sl_c5 - _sl_m[0][2]*_sl_c2 + _sl_m[0][3]*_sl_c1, -_sl_m[3][0]*_sl_s5 + _sl_m[3][2]*_sl_s2 - _sl_m[3][3]*_sl_s1, _sl_m[2][0]*_sl_s5 - _sl_m[2][2]*_sl_s2 + _sl_m[2][3]*_sl_s1, _sl_m[1][0]*_sl_c4 - _sl_m[1][1]*_sl_c2 + _sl_m[1][3]*_sl_c0, -_sl_m[0][0]*_sl_c4 + _sl_m[0][1]*_sl_c2 - _sl_m[0][3]*_sl_c0, _sl_m[3][0]*_sl_s4 - _sl_m[3][1]*_sl_s2 + _sl_m[3][3]*_sl_s0, -_sl_m[2][0]*_sl_s4 + _sl_m[2][1]*_sl_s2 - _sl_m[2][3]*_sl_s0, -_sl_m[1][0]*_sl_c3 + _sl_m[1][1]*_sl_c1 - _sl_m[1][2]*_sl_c0, _sl_m[0][0]*_sl_c3 - _sl_m[0][1]*_sl_c1 + _sl_m[0][2]*_sl_c0, -_sl_m[3][0]*_sl_s3 + _sl_m[3][1]*_sl_s1 - _sl_m[3][2]*_sl_s0, _sl_m[2][0]*_sl_s3 - _sl_m[2][1]*_sl_s1 + _sl_m[2][2]*_sl_s0) * _sl_d; }\n",
    "#define inverse(m) _sl_inverse(m)\n",
);

/// Whether an entry point reads or writes the built-in.
fn uses_builtin(module: &naga::Module, builtin: naga::BuiltIn) -> bool {
    let is = |b: &Option<Binding>| matches!(b, Some(Binding::BuiltIn(x)) if *x == builtin);
    let in_type = |ty: Handle<naga::Type>| match &module.types[ty].inner {
        TypeInner::Struct { members, .. } => members.iter().any(|m| is(&m.binding)),
        _ => false,
    };
    module.entry_points.iter().any(|ep| {
        ep.function
            .arguments
            .iter()
            .any(|a| is(&a.binding) || in_type(a.ty))
            || ep
                .function
                .result
                .as_ref()
                .is_some_and(|r| is(&r.binding) || in_type(r.ty))
    })
}

/// Where the shader first uses an entry point input or output whose
/// binding `is` picks: the GLSL front end gives each a private global of
/// its name (the argument's, or the result member's), and the earliest
/// expression naming that global is the user's first read or write.
fn first_use_of_binding(
    module: &naga::Module,
    is: impl Fn(&Option<Binding>) -> bool,
) -> Option<usize> {
    let arguments = module
        .entry_points
        .iter()
        .flat_map(|ep| &ep.function.arguments)
        .filter(|a| is(&a.binding))
        .filter_map(|a| a.name.as_deref());
    let results = module
        .entry_points
        .iter()
        .filter_map(|ep| ep.function.result.as_ref())
        .flat_map(|r| match &module.types[r.ty].inner {
            TypeInner::Struct { members, .. } => members.as_slice(),
            _ => &[],
        })
        .filter(|m| is(&m.binding))
        .filter_map(|m| m.name.as_deref());
    let names: Vec<&str> = arguments.chain(results).collect();
    first_use_of_globals(module, &names)
}

/// The globals of the module named one of `names`.
fn globals_named(module: &naga::Module, names: &[&str]) -> Vec<Handle<naga::GlobalVariable>> {
    module
        .global_variables
        .iter()
        .filter(|(_, g)| g.name.as_deref().is_some_and(|n| names.contains(&n)))
        .map(|(h, _)| h)
        .collect()
}

/// The earliest expression that names one of the globals `names`.
fn first_use_of_globals(module: &naga::Module, names: &[&str]) -> Option<usize> {
    let globals = globals_named(module, names);
    let functions = module
        .functions
        .iter()
        .map(|(_, f)| f)
        .chain(module.entry_points.iter().map(|ep| &ep.function));
    functions
        .flat_map(|f| {
            f.expressions.iter().filter_map(|(h, e)| match e {
                naga::Expression::GlobalVariable(g) if globals.contains(g) => {
                    f.expressions.get_span(h).to_range().map(|r| r.start)
                }
                _ => None,
            })
        })
        .min()
}

/// The earliest access to one of the globals `names` in the user's functions
/// (naga's GLSL front end puts the user's `main` in one; the entry point is
/// its wrapper): a load, an index or a member of it, not the declaration
/// (where the front end names a declared global in each function). The
/// naming expression counts only in a function with no such access.
fn first_access_of_globals(module: &naga::Module, names: &[&str]) -> Option<usize> {
    use naga::Expression as E;
    let globals = globals_named(module, names);
    module
        .functions
        .iter()
        .filter_map(|(_, f)| {
            let start = |h| f.expressions.get_span(h).to_range().map(|r| r.start);
            let named: Vec<Handle<E>> = f
                .expressions
                .iter()
                .filter(|(_, e)| matches!(e, E::GlobalVariable(g) if globals.contains(g)))
                .map(|(h, _)| h)
                .collect();
            let uses = f.expressions.iter().filter_map(|(h, e)| match *e {
                E::Load { pointer: b }
                | E::Access { base: b, .. }
                | E::AccessIndex { base: b, .. }
                    if named.contains(&b) =>
                {
                    start(h)
                }
                _ => None,
            });
            uses.min()
                .or_else(|| named.iter().filter_map(|&h| start(h)).min())
        })
        .min()
}

/// Where the first `switch` is (a byte offset in the bridged text) that
/// has a case with statements falling through into the next: the case
/// naga's WGSL writer cannot write, found in the IR as the writer finds it.
fn fall_through_switch(module: &naga::Module) -> Option<usize> {
    fn in_block(block: &naga::Block, first: &mut Option<usize>) {
        for (statement, span) in block.span_iter() {
            match statement {
                naga::Statement::Switch { cases, .. } => {
                    if cases.iter().any(|c| c.fall_through && !c.body.is_empty())
                        && let Some(r) = span.to_range()
                    {
                        *first = Some(first.map_or(r.start, |f| f.min(r.start)));
                    }
                    for c in cases {
                        in_block(&c.body, first);
                    }
                }
                naga::Statement::Block(b) => in_block(b, first),
                naga::Statement::If { accept, reject, .. } => {
                    in_block(accept, first);
                    in_block(reject, first);
                }
                naga::Statement::Loop {
                    body, continuing, ..
                } => {
                    in_block(body, first);
                    in_block(continuing, first);
                }
                _ => {}
            }
        }
    }
    let mut first = None;
    for f in module
        .functions
        .iter()
        .map(|(_, f)| f)
        .chain(module.entry_points.iter().map(|ep| &ep.function))
    {
        in_block(&f.body, &mut first);
    }
    first
}

/// Whether any function of `module` calls `inverse`.
fn uses_inverse(module: &naga::Module) -> bool {
    let calls = |f: &naga::Function| {
        f.expressions.iter().any(|(_, e)| {
            matches!(
                e,
                naga::Expression::Math {
                    fun: naga::MathFunction::Inverse,
                    ..
                }
            )
        })
    };
    module.functions.iter().any(|(_, f)| calls(f))
        || module.entry_points.iter().any(|e| calls(&e.function))
}

/// The bridged text with [`INVERSE_POLYFILL`] after its `#version` line.
fn with_inverse_polyfill(bridged: &Bridged) -> Option<Bridged> {
    let text = &bridged.text;
    let version = crate::glsl::token::tokenize(text)
        .into_iter()
        .find(|t| t.directive && t.text(text) == "version")?;
    let line_end = text[version.end..]
        .find('\n')
        .map(|i| version.end + i + 1)?;
    let mut out = bridged.clone();
    out.text = format!(
        "{}{INVERSE_POLYFILL}{}",
        &text[..line_end],
        &text[line_end..]
    );
    Some(out)
}

fn user_names(bridged: &Bridged) -> HashMap<String, String> {
    bridged
        .renames
        .iter()
        .filter(|(_, user)| !user.contains(' '))
        .map(|(b, user)| (module::readable(b), user.clone()))
        .collect()
}

/// Runs a back end (or the module's preparation) with its panics caught:
/// naga's back ends assert on what they do not expect.
fn guarded<R>(
    format: Option<Format>,
    work: impl FnOnce() -> Result<R, ExportError>,
) -> Result<R, ExportError> {
    match panic::catch_unwind(AssertUnwindSafe(work)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".into());
            Err(match format {
                Some(format) => ExportError::Backend {
                    format,
                    message: format!("panicked: {what}"),
                    at: None,
                },
                None => ExportError::Invalid(format!("panicked: {what}")),
            })
        }
    }
}

impl Exportable {
    /// The module the back ends write (for SPIR-V and GLSL; WGSL, MSL
    /// and HLSL get one with an `inverse` polyfill where it is called).
    pub fn module(&self) -> &naga::Module {
        &self.native.module
    }

    fn prepared_for(&self, format: Format) -> Result<&module::Prepared, ExportError> {
        match (format, &self.portable) {
            (Format::Wgsl | Format::Msl | Format::Hlsl, Some(portable)) => {
                portable.as_ref().map_err(Clone::clone)
            }
            _ => Ok(&self.native),
        }
    }

    pub fn stage(&self) -> Stage {
        self.stage
    }

    fn naga_stage(&self) -> naga::ShaderStage {
        match self.stage {
            Stage::Vertex => naga::ShaderStage::Vertex,
            _ => naga::ShaderStage::Fragment,
        }
    }

    fn entry_name(&self) -> String {
        self.native
            .module
            .entry_points
            .first()
            .map(|e| e.name.clone())
            .unwrap_or_else(|| "main".into())
    }

    /// Writes the module in `format`, with its sidecar.
    pub fn write(&self, format: Format) -> Result<Exported, ExportError> {
        guarded(Some(format), || self.write_unguarded(format))
    }

    fn write_unguarded(&self, format: Format) -> Result<Exported, ExportError> {
        let p = self.prepared_for(format)?;
        let module = &p.module;
        let info = &p.info;
        let fail = |message: String| ExportError::Backend {
            format,
            message,
            at: None,
        };
        let mut sidecar = self.sidecar(p, format);
        let code = match format {
            Format::Wgsl if let Some(at) = fall_through_switch(module) => {
                // naga's WGSL writer refuses it too, untyped and unplaced.
                return Err(ExportError::Backend {
                    format,
                    message: "WGSL has no fall-through from one `switch` case into the next (a case with statements and no `break`)".into(),
                    at: Some(at),
                });
            }
            Format::Wgsl if uses_builtin(module, naga::BuiltIn::PointSize) => {
                // naga's WGSL writer refuses it with no place.
                return Err(ExportError::Backend {
                    format,
                    message: "WGSL has no `gl_PointSize` (WebGPU draws points one pixel wide)"
                        .into(),
                    at: first_use_of_binding(module, |b| {
                        matches!(b, Some(Binding::BuiltIn(naga::BuiltIn::PointSize)))
                    }),
                });
            }
            Format::Wgsl => Code::Text(
                back::wgsl::write_string(module, info, back::wgsl::WriterFlags::empty())
                    .map_err(|e| fail(e.to_string()))?,
            ),
            Format::Spv => {
                let options = back::spv::Options {
                    lang_version: (1, 0),
                    flags: back::spv::WriterFlags::ADJUST_COORDINATE_SPACE
                        | back::spv::WriterFlags::LABEL_VARYINGS,
                    ..Default::default()
                };
                let pipeline = back::spv::PipelineOptions {
                    shader_stage: self.naga_stage(),
                    entry_point: self.entry_name(),
                };
                Code::SpirV(
                    back::spv::write_vec(module, info, &options, Some(&pipeline))
                        .map_err(|e| fail(e.to_string()))?,
                )
            }
            Format::GlslEs if uses_builtin(module, naga::BuiltIn::PrimitiveIndex) => {
                // naga would write it with an extension ES 3.00 does not have.
                return Err(ExportError::Backend {
                    format,
                    message: "GLSL ES 3.00 has no `gl_PrimitiveID`".into(),
                    at: first_use_of_binding(module, |b| {
                        matches!(b, Some(Binding::BuiltIn(naga::BuiltIn::PrimitiveIndex)))
                    }),
                });
            }
            Format::GlslEs | Format::Glsl330 => {
                let version = if format == Format::GlslEs {
                    back::glsl::Version::Embedded {
                        version: 300,
                        is_webgl: false,
                    }
                } else {
                    back::glsl::Version::Desktop(330)
                };
                let options = back::glsl::Options {
                    version,
                    // The IR holds GL's clip space as the user wrote it:
                    // nothing to adjust for a GL target.
                    writer_flags: back::glsl::WriterFlags::empty(),
                    ..Default::default()
                };
                let pipeline = back::glsl::PipelineOptions {
                    shader_stage: self.naga_stage(),
                    entry_point: self.entry_name(),
                    multiview: None,
                };
                let mut text = String::new();
                let reflection = back::glsl::Writer::new(
                    &mut text,
                    module,
                    info,
                    &options,
                    &pipeline,
                    naga::proc::BoundsCheckPolicies::default(),
                )
                .and_then(|mut w| w.write())
                .map_err(|e| {
                    // What the version lacks, typed: placed at its first use.
                    let at = match &e {
                        back::glsl::Error::MissingFeatures(f, _)
                            if f.contains(back::glsl::Features::NOPERSPECTIVE_QUALIFIER) =>
                        {
                            first_use_of_binding(module, |b| {
                                matches!(
                                    b,
                                    Some(Binding::Location {
                                        interpolation: Some(naga::Interpolation::Linear),
                                        ..
                                    })
                                )
                            })
                        }
                        _ => None,
                    };
                    ExportError::Backend {
                        format,
                        message: e.to_string(),
                        at,
                    }
                })?;
                self.glsl_targets(p, &mut sidecar, &reflection);
                Code::Text(text)
            }
            Format::Msl => {
                let (map, slots) = self.msl_map(p);
                let pipeline = back::msl::PipelineOptions {
                    entry_point: Some((self.naga_stage(), self.entry_name())),
                    ..Default::default()
                };
                // The lowest MSL version that has what the shader uses
                // (`[[primitive_id]]` 2.2, `[[invariant]]` 2.1, …).
                let mut written = None;
                for version in MSL_VERSIONS {
                    let options = back::msl::Options {
                        lang_version: version,
                        per_entry_point_map: [(self.entry_name(), map.clone())]
                            .into_iter()
                            .collect(),
                        fake_missing_bindings: false,
                        ..Default::default()
                    };
                    match back::msl::write_string(module, info, &options, &pipeline) {
                        Ok(out) => {
                            written = Some((version, out));
                            break;
                        }
                        Err(e)
                            if e.to_string().contains("MSL")
                                && version != MSL_VERSIONS[MSL_VERSIONS.len() - 1] => {}
                        Err(e) => return Err(fail(e.to_string())),
                    }
                }
                let Some(((major, minor), (text, translation))) = written else {
                    return Err(fail("no MSL version to write".into()));
                };
                sidecar.notes.push(format!(
                    "MSL {major}.{minor}: the lowest version with what the shader uses"
                ));
                if let Some(name) = translation.entry_point_names.into_iter().next() {
                    sidecar.entry_point = name.map_err(|e| fail(e.to_string()))?;
                }
                self.msl_targets(&mut sidecar, &slots);
                Code::Text(text)
            }
            Format::Hlsl => {
                let options = back::hlsl::Options {
                    shader_model: back::hlsl::ShaderModel::V5_1,
                    ..Default::default()
                };
                let pipeline = back::hlsl::PipelineOptions {
                    entry_point: Some((self.naga_stage(), self.entry_name())),
                    ..Default::default()
                };
                let mut text = String::new();
                let reflection = back::hlsl::Writer::new(&mut text, &options, &pipeline)
                    .write(module, info, None)
                    .map_err(|e| fail(e.to_string()))?;
                if let Some(name) = reflection.entry_point_names.into_iter().next() {
                    sidecar.entry_point = name.map_err(|e| fail(e.to_string()))?;
                }
                for b in sidecar.uniforms.iter_mut().chain(&mut sidecar.blocks) {
                    b.target = Some(Target::Hlsl {
                        register: format!("b{}", b.binding),
                        space: b.group,
                    });
                }
                for t in &mut sidecar.textures {
                    t.target = Some(Target::Hlsl {
                        register: format!("t{}", t.binding),
                        space: t.group,
                    });
                }
                Code::Text(text)
            }
        };
        Ok(Exported {
            format,
            code,
            sidecar,
        })
    }

    /// The sidecar's format-independent part.
    fn sidecar(&self, p: &module::Prepared, format: Format) -> Sidecar {
        let module = &p.module;
        let mut layouter = Layouter::default();
        // The module validated, so its types lay out.
        let _ = layouter.update(module.to_ctx());
        let mut sidecar = Sidecar {
            format: format.name().into(),
            stage: self.stage.word().into(),
            source: self.source.display().to_string(),
            entry_point: self.entry_name(),
            uniforms: None,
            blocks: Vec::new(),
            textures: Vec::new(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            notes: notes(format),
        };
        sidecar.notes.extend(self.losses.iter().cloned());
        let user = |name: &str| {
            self.user_names
                .get(name)
                .cloned()
                .unwrap_or_else(|| name.to_string())
        };
        for (_, g) in module.global_variables.iter() {
            let (Some(binding), name) = (g.binding, g.name.clone().unwrap_or_default()) else {
                continue;
            };
            match (g.space, &module.types[g.ty].inner) {
                (AddressSpace::Uniform, TypeInner::Struct { members, span }) => {
                    let loose = name == UNIFORMS_VAR;
                    let members = members
                        .iter()
                        .filter(|m| !is_padding(m))
                        .map(|m| {
                            let planned = loose
                                .then(|| p.members.iter().find(|p| Some(&p.name) == m.name.as_ref()))
                                .flatten();
                            let declared_type = planned
                                .filter(|p| p.carried != Carried::AsDeclared)
                                .map(|p| p.declared.clone());
                            let carried = planned.and_then(|p| match p.carried {
                                    Carried::BoolAsUint => Some(
                                        "bool as uint: 0 is false, anything else true".into(),
                                    ),
                                    Carried::Padded => Some(
                                        "each element (or column) in the first components of a 16-byte vec4, as std140 lays it out".into(),
                                    ),
                                    Carried::Std140 => Some(
                                        "the struct in a copy of its type laid out by std140; see `fields`".into(),
                                    ),
                                    Carried::AsDeclared => None,
                                });
                            let (array_stride, matrix_stride) = strides(module, m.ty);
                            Member {
                                name: m.name.clone().unwrap_or_default(),
                                glsl_type: glsl_type(module, m.ty),
                                offset: m.offset,
                                size: layouter[m.ty].size,
                                array_stride,
                                matrix_stride,
                                carried_as: carried,
                                declared_type,
                                fields: fields(module, &layouter, m.ty),
                            }
                        })
                        .collect();
                    let block = Block {
                        name: module.types[g.ty].name.clone().unwrap_or(name),
                        group: binding.group,
                        binding: binding.binding,
                        size: *span,
                        members,
                        target: None,
                    };
                    if loose {
                        sidecar.uniforms = Some(block);
                    } else {
                        sidecar.blocks.push(block);
                    }
                }
                (AddressSpace::Handle, TypeInner::Image { .. }) => {
                    let sampler_binding = module
                        .global_variables
                        .iter()
                        .find(|(_, s)| s.name.as_deref() == Some(&format!("{name}_sampler")))
                        .and_then(|(_, s)| s.binding)
                        .map(|b| b.binding);
                    let user_name = user(&name);
                    let glsl_type = self
                        .sampler_types
                        .get(&user_name)
                        .or_else(|| {
                            user_name
                                .split_once('[')
                                .and_then(|(base, _)| self.sampler_types.get(base))
                        })
                        .cloned()
                        .unwrap_or_else(|| glsl_type(module, g.ty));
                    sidecar.textures.push(Texture {
                        name: user_name,
                        glsl_type,
                        group: binding.group,
                        binding: binding.binding,
                        sampler_binding,
                        target: None,
                    });
                }
                _ => {}
            }
        }
        if let Some(ep) = module.entry_points.first() {
            let stage = self.stage;
            let push = |list: &mut Vec<Varying>, name: &str, ty, binding: &Binding, output| {
                if let Binding::Location {
                    location,
                    interpolation,
                    sampling,
                    ..
                } = *binding
                {
                    list.push(Varying {
                        name: varying_user_name(&user(&module::readable(name))),
                        glsl_type: glsl_type(module, ty),
                        location,
                        interpolation: interpolation.map(|i| format!("{i:?}").to_lowercase()),
                        sampling: sampling.map(|s| format!("{s:?}").to_lowercase()),
                        glsl_name: format
                            .is_glsl()
                            .then(|| glsl_varying_name(stage, output, location)),
                    });
                }
            };
            for a in &ep.function.arguments {
                let name = a.name.clone().unwrap_or_default();
                match (&a.binding, &module.types[a.ty].inner) {
                    (Some(b), _) => push(&mut sidecar.inputs, &name, a.ty, b, false),
                    (None, TypeInner::Struct { members, .. }) => {
                        for m in members {
                            if let Some(b) = &m.binding {
                                let n = m.name.clone().unwrap_or_default();
                                push(&mut sidecar.inputs, &n, m.ty, b, false);
                            }
                        }
                    }
                    _ => {}
                }
            }
            if let Some(r) = &ep.function.result {
                match (&r.binding, &module.types[r.ty].inner) {
                    (Some(b), _) => push(&mut sidecar.outputs, "", r.ty, b, true),
                    (None, TypeInner::Struct { members, .. }) => {
                        for m in members {
                            if let Some(b) = &m.binding {
                                let n = m.name.clone().unwrap_or_default();
                                push(&mut sidecar.outputs, &n, m.ty, b, true);
                            }
                        }
                    }
                    _ => {}
                }
            }
        }
        sidecar.inputs.sort_by_key(|v| v.location);
        sidecar.outputs.sort_by_key(|v| v.location);
        for m in sidecar.uniforms.iter().flat_map(|b| &b.members) {
            if m.carried_as
                .as_deref()
                .is_some_and(|c| c.starts_with("bool"))
            {
                sidecar.notes.push(format!(
                    "`{}` is a bool uniform in the source; set it as a uint (0 false, 1 true)",
                    m.name
                ));
            }
        }
        sidecar
    }

    /// GLSL's names for the blocks and combined samplers.
    fn glsl_targets(
        &self,
        p: &module::Prepared,
        sidecar: &mut Sidecar,
        reflection: &back::glsl::ReflectionInfo,
    ) {
        let module = &p.module;
        let binding_of = |h: Handle<naga::GlobalVariable>| module.global_variables[h].binding;
        for (h, name) in &reflection.uniforms {
            let Some(b) = binding_of(*h) else { continue };
            for block in sidecar.uniforms.iter_mut().chain(&mut sidecar.blocks) {
                if block.group == b.group && block.binding == b.binding {
                    block.target = Some(Target::Glsl { name: name.clone() });
                }
            }
        }
        for (name, mapping) in &reflection.texture_mapping {
            let Some(b) = binding_of(mapping.texture) else {
                continue;
            };
            for t in &mut sidecar.textures {
                if t.group == b.group && t.binding == b.binding {
                    t.target = Some(Target::Glsl { name: name.clone() });
                }
            }
        }
    }

    /// Metal's slots: buffers, textures and samplers each counted from 0
    /// in binding order.
    fn msl_map(&self, p: &module::Prepared) -> (back::msl::EntryPointResources, MslSlots) {
        let module = &p.module;
        let mut map = back::msl::EntryPointResources::default();
        let mut slots = MslSlots::default();
        let (mut buffers, mut textures, mut samplers) = (0u8, 0u8, 0u8);
        for (_, g) in module.global_variables.iter() {
            let Some(binding) = g.binding else { continue };
            let mut target = back::msl::BindTarget::default();
            match module.types[g.ty].inner {
                TypeInner::Image { .. } => {
                    target.texture = Some(textures);
                    slots.textures.insert(binding.binding, textures);
                    textures = textures.saturating_add(1);
                }
                TypeInner::Sampler { .. } => {
                    target.sampler = Some(back::msl::BindSamplerTarget::Resource(samplers));
                    slots.samplers.insert(binding.binding, samplers);
                    samplers = samplers.saturating_add(1);
                }
                _ => {
                    target.buffer = Some(buffers);
                    slots.buffers.insert(binding.binding, buffers);
                    buffers = buffers.saturating_add(1);
                }
            }
            map.resources.insert(binding, target);
        }
        (map, slots)
    }

    fn msl_targets(&self, sidecar: &mut Sidecar, slots: &MslSlots) {
        for b in sidecar.uniforms.iter_mut().chain(&mut sidecar.blocks) {
            b.target = Some(Target::Msl {
                buffer: slots.buffers.get(&b.binding).copied(),
                texture: None,
                sampler: None,
            });
        }
        for t in &mut sidecar.textures {
            t.target = Some(Target::Msl {
                buffer: None,
                texture: slots.textures.get(&t.binding).copied(),
                sampler: t
                    .sampler_binding
                    .and_then(|s| slots.samplers.get(&s).copied()),
            });
        }
    }
}

#[derive(Default)]
struct MslSlots {
    buffers: HashMap<u32, u8>,
    textures: HashMap<u32, u8>,
    samplers: HashMap<u32, u8>,
}

/// The bridge's matrix varyings are one vector per column,
/// `_sl_TBN_c1` (readable: `TBN_c1`): the user's `TBN[1]`.
fn varying_user_name(name: &str) -> String {
    if let Some((base, column)) = name.rsplit_once("_c")
        && !base.is_empty()
        && column.len() == 1
        && column.chars().all(|c| c.is_ascii_digit())
    {
        return format!("{base}[{column}]");
    }
    name.to_string()
}

/// A member `module::prepare` added so that WGSL lays a struct out as std140.
fn is_padding(m: &naga::StructMember) -> bool {
    m.name.as_deref().is_some_and(|n| {
        n.strip_prefix("_pad")
            .is_some_and(|k| !k.is_empty() && k.chars().all(|c| c.is_ascii_digit()))
    })
}

/// The members of a struct type (or of an array's struct elements), at
/// offsets from the struct's start.
fn fields(module: &naga::Module, layouter: &Layouter, ty: Handle<naga::Type>) -> Vec<Member> {
    match module.types[ty].inner {
        TypeInner::Array { base, .. } => fields(module, layouter, base),
        TypeInner::Struct { ref members, .. } => members
            .iter()
            .filter(|m| !is_padding(m))
            .map(|m| {
                let (array_stride, matrix_stride) = strides(module, m.ty);
                Member {
                    name: m.name.clone().unwrap_or_default(),
                    glsl_type: glsl_type(module, m.ty),
                    offset: m.offset,
                    size: layouter[m.ty].size,
                    array_stride,
                    matrix_stride,
                    carried_as: None,
                    declared_type: None,
                    fields: fields(module, layouter, m.ty),
                }
            })
            .collect(),
        _ => Vec::new(),
    }
}

/// naga's GLSL names for located varyings.
fn glsl_varying_name(stage: Stage, output: bool, location: u32) -> String {
    let prefix = match (stage, output) {
        (Stage::Vertex, false) => "p2vs",
        (Stage::Vertex, true) | (_, false) => "vs2fs",
        (_, true) => "fs2p",
    };
    format!("_{prefix}_location{location}")
}

fn strides(module: &naga::Module, ty: Handle<naga::Type>) -> (Option<u32>, Option<u32>) {
    match module.types[ty].inner {
        TypeInner::Array { base, stride, .. } => (Some(stride), strides(module, base).1),
        TypeInner::Matrix { rows, scalar, .. } => (None, Some(column_bytes(rows, scalar.width))),
        _ => (None, None),
    }
}

/// A matrix column's stride: a vec2's size, else a vec4's (naga's layout).
fn column_bytes(rows: naga::VectorSize, width: u8) -> u32 {
    let n = match rows {
        naga::VectorSize::Bi => 2,
        _ => 4,
    };
    n * width as u32
}

/// A naga type in GLSL's spelling.
pub fn glsl_type(module: &naga::Module, ty: Handle<naga::Type>) -> String {
    let scalar_name = |s: naga::Scalar| match (s.kind, s.width) {
        (ScalarKind::Float, 8) => "double",
        (ScalarKind::Float, _) => "float",
        (ScalarKind::Sint, _) => "int",
        (ScalarKind::Uint, _) => "uint",
        (ScalarKind::Bool, _) => "bool",
        _ => "abstract",
    };
    let prefix = |s: naga::Scalar| match (s.kind, s.width) {
        (ScalarKind::Float, 8) => "d",
        (ScalarKind::Float, _) => "",
        (ScalarKind::Sint, _) => "i",
        (ScalarKind::Uint, _) => "u",
        (ScalarKind::Bool, _) => "b",
        _ => "",
    };
    match module.types[ty].inner {
        TypeInner::Scalar(s) => scalar_name(s).into(),
        TypeInner::Vector { size, scalar } => format!("{}vec{}", prefix(scalar), size as u8),
        TypeInner::Matrix {
            columns,
            rows,
            scalar,
        } => {
            if columns == rows {
                format!("{}mat{}", prefix(scalar), columns as u8)
            } else {
                format!("{}mat{}x{}", prefix(scalar), columns as u8, rows as u8)
            }
        }
        TypeInner::Array { base, size, .. } => match size {
            naga::ArraySize::Constant(n) => format!("{}[{n}]", glsl_type(module, base)),
            _ => format!("{}[]", glsl_type(module, base)),
        },
        TypeInner::Struct { .. } => module.types[ty].name.clone().unwrap_or_default(),
        TypeInner::Image {
            dim,
            arrayed,
            class,
            ..
        } => {
            let kind = match class {
                ImageClass::Sampled { kind, .. } => prefix(naga::Scalar { kind, width: 4 }),
                _ => "",
            };
            let dim = match dim {
                ImageDimension::D1 => "1D",
                ImageDimension::D2 => "2D",
                ImageDimension::D3 => "3D",
                ImageDimension::Cube => "Cube",
            };
            format!("{kind}texture{dim}{}", if arrayed { "Array" } else { "" })
        }
        TypeInner::Sampler { comparison } => if comparison {
            "samplerShadow"
        } else {
            "sampler"
        }
        .into(),
        _ => format!("{:?}", module.types[ty].inner),
    }
}

/// What a target loses or changes against the GL 3.3 source, said in
/// every sidecar of that target.
fn notes(format: Format) -> Vec<String> {
    let depth = "clip-space z is as the GL source computes it (-1..1 is visible); this target clips at 0..1, so give the shader a projection matrix made for it";
    let mut notes = vec![
        "loose uniforms are members of one block, `Uniforms`, at binding 0 of the stage's group (vertex 0, fragment 1); textures and samplers follow in declaration order".to_string(),
    ];
    match format {
        Format::Wgsl => notes.push(depth.into()),
        Format::Spv => {
            notes.push(depth.into());
            notes.push(
                "y is flipped for Vulkan's clip space (as wgpu does): a standard viewport shows the image upright"
                    .into(),
            );
        }
        Format::Msl => notes.push(depth.into()),
        Format::Hlsl => {
            notes.push(depth.into());
            notes.push("samplers are read from naga's sampler heaps (`nagaSamplerHeap`, `nagaComparisonSamplerHeap`) through a per-group index buffer, wgpu's D3D12 scheme".into());
        }
        Format::GlslEs | Format::Glsl330 => {
            notes.push("GLSL 3.30 and ES 3.00 have no bindings: bind the uniform block and each combined sampler by the name given here; varyings between stages match by naga's names (`_vs2fs_locationN`)".into());
            if format == Format::GlslEs {
                notes.push("ES 3.00 has no 1D textures: a `sampler1D` is a `sampler2D` one texel tall (bind a 2D texture); floats and ints are `highp`".into());
            }
        }
    }
    notes
}

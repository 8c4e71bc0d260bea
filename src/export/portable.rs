//! `check --portable`: what a checked shader would lose on the targets
//! people ship to. naga validated the module with every capability; here
//! it is validated again with a target's baseline (none of naga's optional
//! capabilities: no `double`, no `gl_ClipDistance`, no `gl_PrimitiveID`, …)
//! and written by the target's back end. What a target lacks is a
//! `portable` warning naming the target, at the user's line when naga
//! gives a place. The verdict does not change: GL 3.3 has it all.

use std::path::{Path, PathBuf};

use naga::valid::{Capabilities, ValidationFlags, Validator};

use super::{Format, exportable};
use crate::diag::{Diagnostic, Origin};
use crate::glsl::naga_message;
use crate::glsl::source::Expanded;
use crate::glsl::validate::{Validation, Verdict};
use crate::stage::Stage;

/// A target a shader may be taken to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// WebGPU's baseline: WGSL with no optional features.
    WebGpu,
    /// WebGL 2: GLSL ES 3.00.
    WebGl2,
    /// Vulkan 1.0 with no optional features: SPIR-V 1.0.
    Vulkan10,
}

impl Target {
    pub const ALL: [Target; 3] = [Target::WebGpu, Target::WebGl2, Target::Vulkan10];

    pub fn name(self) -> &'static str {
        match self {
            Target::WebGpu => "WebGPU",
            Target::WebGl2 => "WebGL 2",
            Target::Vulkan10 => "Vulkan 1.0",
        }
    }

    fn format(self) -> Format {
        match self {
            Target::WebGpu => Format::Wgsl,
            Target::WebGl2 => Format::GlslEs,
            Target::Vulkan10 => Format::Spv,
        }
    }
}

/// The `portable` warnings of a checked shader: none for one that is not
/// `ok` (it is not exported at all: its own diagnostics say why).
pub fn warnings(validation: &Validation, expanded: &Expanded, stage: Stage) -> Vec<Diagnostic> {
    let (Verdict::Ok, Some(module)) = (validation.verdict, &validation.module) else {
        return Vec::new();
    };
    if stage == Stage::Geometry {
        return Vec::new();
    }
    let file = expanded
        .files
        .first()
        .map(|f| f.path.clone())
        .unwrap_or_default();
    let at_file = || crate::check::file_location(&file);
    let mut out = Vec::new();
    let exported = exportable(validation, stage, &file);
    // The baseline of each target: none of naga's optional capabilities,
    // on the module as exported (its clip distances are the built-in).
    let judged = exported.as_ref().map_or(module, |e| e.module());
    let baseline = Validator::new(ValidationFlags::all(), Capabilities::empty()).validate(judged);
    let lacking = baseline.err().map(|e| {
        let missing = missing_capabilities(e.as_inner());
        // An entry point's built-in output has no span of its own: the
        // clip distances are placed at the user's first use of them.
        let span = e
            .spans()
            .filter_map(|(s, _)| s.to_range())
            .last()
            .map(|r| r.start)
            .or_else(|| {
                missing
                    .filter(|c| c.contains(Capabilities::CLIP_DISTANCES))
                    .and_then(|_| {
                        super::first_access_of_globals(
                            module,
                            &[crate::glsl::bridge::CLIP_DISTANCE],
                        )
                    })
            });
        // The capability naga names, as a value; its own message only when
        // the error carries none.
        let message = match missing.and_then(capability_list) {
            Some(words) => format!("{words}, an optional feature"),
            None => in_glsl_words(
                &validation
                    .bridged
                    .user_message(&naga_message::describe(e.as_inner(), judged)),
            ),
        };
        (span, message)
    });
    let mut warn = |targets: &[Target], message: String, location| {
        let names: Vec<&str> = targets.iter().map(|t| t.name()).collect();
        out.push(
            Diagnostic::warning(Origin::Portable, format!("{}: {message}", names.join(", ")))
                .at(location),
        );
    };
    if let Some((span, message)) = &lacking {
        let location = span
            .and_then(|offset| user_place(validation, expanded, offset))
            .unwrap_or_else(at_file);
        warn(
            &Target::ALL,
            format!("beyond the baseline: {message}"),
            location,
        );
    }
    for target in Target::ALL {
        let refused = match &exported {
            Ok(e) => e.write(target.format()).err(),
            Err(why) => Some(why.clone()),
        };
        if let Some(why) = refused {
            let location = match &why {
                super::ExportError::Backend {
                    at: Some(offset), ..
                } => user_place(validation, expanded, *offset),
                _ => None,
            };
            warn(&[target], why.to_string(), location.unwrap_or_else(at_file));
        }
    }
    out
}

/// The `portable` warnings of a shader file read from disk (includes beside
/// it or under `include_roots`); none when it cannot be read or is not
/// `ok`: its build says why.
pub fn of_file(path: &Path, stage: Stage, include_roots: &[PathBuf]) -> Vec<Diagnostic> {
    match crate::glsl::validate::validate_file(path, stage, include_roots) {
        Ok((expanded, validation)) => warnings(&validation, &expanded, stage),
        Err(_) => Vec::new(),
    }
}

/// The capabilities a baseline validation found missing, read from the
/// typed errors along the chain (`None` when no error on it names one).
fn missing_capabilities(error: &(dyn std::error::Error + 'static)) -> Option<Capabilities> {
    use naga::valid::{
        EntryPointError, ExpressionError, FunctionError, GlobalVariableError, TypeError,
        VaryingError, WidthError,
    };
    let mut at = Some(error);
    while let Some(e) = at {
        let caps = if let Some(e) = e.downcast_ref::<VaryingError>() {
            match e {
                VaryingError::UnsupportedCapability(c) => Some(*c),
                _ => None,
            }
        } else if let Some(e) = e.downcast_ref::<EntryPointError>() {
            // `Result` is transparent: its varying error is not on the chain.
            match e {
                EntryPointError::UnsupportedCapability(c)
                | EntryPointError::Result(VaryingError::UnsupportedCapability(c))
                | EntryPointError::Argument(_, VaryingError::UnsupportedCapability(c)) => Some(*c),
                _ => None,
            }
        } else if let Some(e) = e.downcast_ref::<GlobalVariableError>() {
            match e {
                GlobalVariableError::UnsupportedCapability(c) => Some(*c),
                _ => None,
            }
        } else if let Some(e) = e.downcast_ref::<ExpressionError>() {
            match e {
                ExpressionError::MissingCapabilities(c) => Some(*c),
                _ => None,
            }
        } else if let Some(e) = e.downcast_ref::<FunctionError>() {
            match e {
                FunctionError::MissingCapability(c) => Some(*c),
                _ => None,
            }
        } else if let Some(e) = e.downcast_ref::<TypeError>() {
            match e {
                TypeError::MissingCapability(c) => Some(*c),
                _ => None,
            }
        } else if let Some(WidthError::MissingCapability { flag, .. }) =
            e.downcast_ref::<WidthError>()
        {
            Capabilities::from_name(flag)
        } else {
            None
        };
        if caps.is_some() {
            return caps;
        }
        at = e.source();
    }
    None
}

/// Capabilities in GLSL's words (`None` for none).
fn capability_list(caps: Capabilities) -> Option<String> {
    let words: Vec<String> = caps
        .iter_names()
        .map(|(n, _)| capability_words(n))
        .collect();
    (!words.is_empty()).then(|| words.join(", "))
}

/// A naga capability as the GLSL a user wrote.
fn capability_words(flag: &str) -> String {
    match flag {
        "FLOAT64" => "64-bit floats (`double`)".into(),
        "CLIP_DISTANCES" => "`gl_ClipDistance`".into(),
        "CULL_DISTANCE" => "`gl_CullDistance`".into(),
        "PRIMITIVE_INDEX" => "`gl_PrimitiveID`".into(),
        "MULTISAMPLED_SHADING" => "per-sample shading (`sample`)".into(),
        "MULTIVIEW" => "multiview".into(),
        other => other.to_ascii_lowercase().replace('_', " "),
    }
}

/// naga's capability messages with GLSL's names (`Using \`f64\` values
/// requires the \`naga::valid::Capabilities::FLOAT64\` flag`).
fn in_glsl_words(message: &str) -> String {
    let mut out = message.replace("`f64`", "`double`");
    for (flag, _) in Capabilities::all().iter_names() {
        out = out.replace(
            &format!("the `naga::valid::Capabilities::{flag}` flag"),
            &format!("an optional feature: {}", capability_words(flag)),
        );
    }
    out.replace("naga::valid::Capabilities::", "")
}

/// The user's place of a byte offset in the bridged text naga read.
fn user_place(
    validation: &Validation,
    expanded: &Expanded,
    offset: usize,
) -> Option<crate::diag::Location> {
    let text = &validation.bridged.text;
    let before = text.get(..offset.min(text.len()))?;
    let line = before.matches('\n').count() as u32 + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = (before.len() - line_start) as u32 + 1;
    expanded.locate(line, validation.bridged.columns.to_input(line, column))
}

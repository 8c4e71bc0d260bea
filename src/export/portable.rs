//! `check --portable`: what a checked shader would lose on the targets
//! people ship to. naga validated the module with every capability; here
//! it is validated again with a target's baseline (none of naga's optional
//! capabilities: no `double`, no `gl_ClipDistance`, no `gl_PrimitiveID`, …)
//! and written by the target's back end. What a target lacks is a
//! `portable` warning naming the target, at the user's line when naga
//! gives a place. The verdict does not change: GL 3.3 has it all.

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
    // The baseline of each target: none of naga's optional capabilities.
    let baseline = Validator::new(ValidationFlags::all(), Capabilities::empty()).validate(module);
    let lacking = baseline.err().map(|e| {
        let span = e
            .spans()
            .filter_map(|(s, _)| s.to_range())
            .last()
            .map(|r| r.start);
        let message = validation
            .bridged
            .user_message(&naga_message::describe(e.as_inner(), module));
        (span, in_glsl_words(&message))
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
    let exported = exportable(validation, stage, &file);
    for target in Target::ALL {
        let refused = match &exported {
            Ok(e) => e.write(target.format()).err(),
            Err(why) => Some(why.clone()),
        };
        if let Some(why) = refused {
            warn(&[target], why.to_string(), at_file());
        }
    }
    out
}

/// naga's capability messages with GLSL's names (`Using \`f64\` values
/// requires the \`naga::valid::Capabilities::FLOAT64\` flag`).
fn in_glsl_words(message: &str) -> String {
    const WORDS: &[(&str, &str)] = &[
        ("FLOAT64", "64-bit floats (`double`)"),
        ("CLIP_DISTANCES", "`gl_ClipDistance`"),
        ("CULL_DISTANCE", "`gl_CullDistance`"),
        ("PRIMITIVE_INDEX", "`gl_PrimitiveID`"),
        ("MULTISAMPLED_SHADING", "per-sample shading (`sample`)"),
        ("MULTIVIEW", "multiview"),
    ];
    let mut out = message.replace("`f64`", "`double`");
    for (flag, words) in WORDS {
        out = out.replace(
            &format!("the `naga::valid::Capabilities::{flag}` flag"),
            &format!("an optional feature: {words}"),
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

//! The uniforms a shader declares, as the workbench shows them: name, type,
//! array length, annotations, GLSL initialiser and where the user wrote it.
//!
//! naga is the source of truth for types and array lengths when it accepted
//! the shader (`validation.module` is `Some`): sizes given by constants or
//! macros come out resolved, and a uniform inside an inactive `#if` branch is
//! not reported. For shaders naga could not model (`unchecked`) or rejected,
//! the declaration as the bridge saw it is used, with array sizes resolved
//! from `const int N = …;` or `#define N …` where it can be; a size it cannot
//! resolve is reported as `Some(0)`.
//!
//! Annotations (see [`annotate`](super::annotate)) come from the comments
//! that follow a declaration's `;` on the same line. Malformed ones are
//! reported as lint warnings at the annotation.

use std::collections::HashMap;
use std::path::PathBuf;

use naga::{AddressSpace, ArraySize, Handle, ImageClass, ImageDimension, ScalarKind, TypeInner};

use super::annotate::{Annotations, parse_annotations};
use super::bridge::{self, PREFIX, UniformCarrier, UniformDecl};
use super::check::DeclaredUniform;
use super::constant;
use super::source::Expanded;
use super::token::{Kind, Token};
use super::validate::{Validation, user_location};
use crate::diag::{Diagnostic, Origin};

/// One uniform, as a control in the workbench needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReflectedUniform {
    pub name: String,
    /// The element type in GLSL 330 spelling: `float`, `vec3`, `mat4`,
    /// `mat3x2`, `int`, `uint`, `bool`, `bvec2`, `sampler2D`, `samplerCube`,
    /// `sampler2DShadow`, a struct's name, …  Square matrices are `matN`.
    pub glsl_type: String,
    /// The array length, if an array; `Some(0)` when it could not be resolved.
    pub array_len: Option<u32>,
    pub annotations: Annotations,
    /// The GLSL initialiser's value, when it is made of literals only:
    /// components in order (matrices column by column, arrays element by
    /// element), `true`/`false` as 1/0. `None` without an initialiser, or
    /// when it is not a constant literal of the uniform's type.
    pub initializer: Option<Vec<f64>>,
    /// The user's line (in `file`) of the uniform's name.
    pub line: u32,
    pub file: PathBuf,
}

/// The uniforms of a validated shader, in declaration order, and a warning
/// for each malformed annotation.
pub fn reflect(
    validation: &Validation,
    expanded: &Expanded,
) -> (Vec<ReflectedUniform>, Vec<Diagnostic>) {
    let src = expanded.text.as_str();
    // The tokens validation made of this very text.
    let tokens = &validation.tokens;
    let names: HashMap<(u32, u32), usize> = tokens
        .iter()
        .enumerate()
        .filter(|(_, t)| t.kind == Kind::Ident)
        .map(|(i, t)| ((t.line, t.column), i))
        .collect();
    let mut decls: Vec<&UniformDecl> = validation
        .bridged
        .uniforms
        .iter()
        .filter(|d| !d.name.starts_with(PREFIX))
        .collect();
    decls.sort_by_key(|d| (d.line, d.column));

    let mut index = validation
        .module
        .as_ref()
        .map(|m| ModuleIndex::new(m, &validation.bridged));
    // The checker's reading of each declaration, by the place of its name.
    let declared: HashMap<(u32, u32), &DeclaredUniform> = validation
        .declared
        .iter()
        .flatten()
        .map(|u| ((u.line, u.column), u))
        .collect();

    let mut uniforms = Vec::new();
    let mut problems = Problems::default();
    for d in decls {
        let tree = declared.get(&(d.line, d.column));
        // Without naga's module or the tree, the size is unknown (0).
        let declared_len = || {
            d.array
                .as_ref()
                .map(|_| tree.and_then(|u| u.array_len).unwrap_or(0))
        };
        let (glsl_type, array_len) = match index.as_mut() {
            Some(ix) => match ix.claim(d) {
                Some(found) => found,
                // Not in the module: preprocessed away.
                None => continue,
            },
            None => (canonical_type(&d.glsl_type).to_string(), declared_len()),
        };
        let mut array_len = array_len;
        if d.carrier == UniformCarrier::Sampler && array_len.is_none() {
            // A sampler array split per element: the size is the declaration's.
            array_len = declared_len();
        }
        let initializer = tree.and_then(|u| u.initializer.as_ref()).and_then(|value| {
            let (components, count) = constant::fit(value, &glsl_type, array_len)?;
            if array_len == Some(0) {
                // `uniform float w[] = float[](…)` sized by its initialiser.
                array_len = count;
            }
            Some(components)
        });
        let annotations = match names.get(&(d.line, d.column)) {
            Some(&at) => annotations_after(src, tokens, at, &d.name, &mut problems),
            None => Annotations::default(),
        };
        let location = user_location(expanded, d.line, d.column);
        uniforms.push(ReflectedUniform {
            name: d.name.clone(),
            glsl_type,
            array_len,
            annotations,
            initializer,
            line: location.line,
            file: location.file,
        });
    }
    (uniforms, problems.into_diagnostics(expanded))
}

// ---- annotations ----

/// Malformed annotations, once each even when a comment serves several names
/// (`uniform float a, b; // @rang(0, 1)`).
#[derive(Default)]
struct Problems {
    /// (byte offset in the expanded text, length, message, uniform names).
    found: Vec<(usize, u32, String, Vec<String>)>,
}

impl Problems {
    fn add(&mut self, offset: usize, length: u32, message: String, uniform: &str) {
        match self.found.iter_mut().find(|p| p.0 == offset) {
            Some(p) => p.3.push(uniform.to_string()),
            None => self
                .found
                .push((offset, length, message, vec![uniform.to_string()])),
        }
    }

    fn into_diagnostics(self, expanded: &Expanded) -> Vec<Diagnostic> {
        let src = expanded.text.as_str();
        self.found
            .into_iter()
            .map(|(offset, length, message, names)| {
                let (line, column) = line_column(src, offset);
                let names = names
                    .iter()
                    .map(|n| format!("`{n}`"))
                    .collect::<Vec<_>>()
                    .join(", ");
                let noun = if names.contains(',') {
                    "uniforms"
                } else {
                    "uniform"
                };
                Diagnostic::warning(Origin::Lint, format!("{message} (on {noun} {names})"))
                    .at(user_location(expanded, line, column))
                    .with_length(length)
            })
            .collect()
    }
}

/// 1-based line and byte column of a byte offset.
fn line_column(src: &str, offset: usize) -> (u32, u32) {
    let before = &src[..offset];
    let line = before.matches('\n').count() as u32 + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, (offset - line_start) as u32 + 1)
}

/// The annotations in the comments after the declaration whose name is
/// token `name_at`: those following its `;`, on the `;`'s line.
fn annotations_after(
    src: &str,
    tokens: &[Token],
    name_at: usize,
    uniform: &str,
    problems: &mut Problems,
) -> Annotations {
    let Some(semi) = statement_end(src, tokens, name_at) else {
        return Annotations::default();
    };
    let line = tokens[semi].line;
    let mut merged = Annotations::default();
    for t in &tokens[semi + 1..] {
        let text = t.text(src);
        let (body_start, body) = match t.kind {
            Kind::Space => continue,
            Kind::LineComment if t.line == line => (2, &text[2..]),
            Kind::BlockComment if t.line == line => {
                let end = if text.len() >= 4 && text.ends_with("*/") {
                    text.len() - 2
                } else {
                    text.len()
                };
                (2, &text[2..end])
            }
            _ => break,
        };
        let (found, bad) = parse_annotations(body);
        merge(&mut merged, found);
        for (offset, message) in bad {
            let at = t.start + body_start + offset;
            let name_len = src[at + 1..]
                .bytes()
                .take_while(|b| b.is_ascii_alphanumeric() || *b == b'_')
                .count();
            problems.add(at, 1 + name_len as u32, message, uniform);
        }
        if text.contains('\n') {
            break;
        }
    }
    merged
}

/// Annotations from a later comment on the same line add to the earlier ones;
/// where both set a value, the first one counts.
fn merge(into: &mut Annotations, from: Annotations) {
    into.range = into.range.or(from.range);
    into.step = into.step.or(from.step);
    if into.default.is_none() {
        into.default = from.default;
    }
    if into.label.is_none() {
        into.label = from.label;
    }
    into.color |= from.color;
    into.log |= from.log;
    into.hidden |= from.hidden;
}

/// The `;` that ends the statement holding token `from`, skipping brackets.
fn statement_end(src: &str, tokens: &[Token], from: usize) -> Option<usize> {
    let mut depth = 0i32;
    for (i, t) in tokens.iter().enumerate().skip(from) {
        if t.is_trivia() || t.directive {
            continue;
        }
        match t.text(src) {
            "(" | "[" | "{" => depth += 1,
            ")" | "]" | "}" => {
                depth -= 1;
                if depth < 0 {
                    return None;
                }
            }
            ";" if depth == 0 => return Some(i),
            _ => {}
        }
    }
    None
}

// ---- naga ----

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SlotKind {
    /// A member of a bridge-made block (`_sl_u_x { vec3 x; }`).
    LooseBlock,
    /// A member of a block the user declared.
    UserBlock,
    Private,
    Texture,
}

/// Something in the module a declaration can be matched with.
struct Slot {
    name: String,
    /// The bridged (= expanded) line of the global's name; 0 if naga gave no span.
    line: u32,
    ty: Handle<naga::Type>,
    kind: SlotKind,
    /// For textures: whether the bridge's paired sampler compares (a shadow sampler).
    comparison: bool,
    claimed: bool,
}

struct ModuleIndex<'m> {
    module: &'m naga::Module,
    slots: Vec<Slot>,
}

impl<'m> ModuleIndex<'m> {
    fn new(module: &'m naga::Module, bridged: &bridge::Bridged) -> Self {
        let bridged_text = bridged.text.as_str();
        let line_of = |h: Handle<naga::GlobalVariable>| {
            module
                .global_variables
                .get_span(h)
                .to_range()
                .map_or(0, |r| {
                    line_column(bridged_text, r.start.min(bridged_text.len())).0
                })
        };
        let comparison_of = |texture: &str| {
            // `t` pairs with `_sl_s_t`; a split struct member `_sl_m_x` with `_sl_s_m_x`.
            let sampler = format!("{PREFIX}s_{}", texture.trim_start_matches(PREFIX));
            module.global_variables.iter().any(|(_, g)| {
                g.name.as_deref() == Some(sampler.as_str())
                    && matches!(
                        module.types[g.ty].inner,
                        TypeInner::Sampler { comparison: true }
                    )
            })
        };
        let mut slots = Vec::new();
        for (h, g) in module.global_variables.iter() {
            let line = line_of(h);
            let mut slot = |name: &str, ty, kind, comparison| {
                slots.push(Slot {
                    name: name.to_string(),
                    line,
                    ty,
                    kind,
                    comparison,
                    claimed: false,
                });
            };
            match g.space {
                AddressSpace::Uniform => {
                    // A block, or an array of blocks.
                    let mut ty = g.ty;
                    if let TypeInner::Array { base, .. } = module.types[ty].inner {
                        ty = base;
                    }
                    let block = &module.types[ty];
                    let TypeInner::Struct { members, .. } = &block.inner else {
                        continue;
                    };
                    let loose = block
                        .name
                        .as_deref()
                        .is_some_and(|n| n.starts_with(&format!("{PREFIX}u_")));
                    let kind = if loose {
                        SlotKind::LooseBlock
                    } else {
                        SlotKind::UserBlock
                    };
                    for m in members {
                        if let Some(name) = &m.name {
                            slot(name, m.ty, kind, false);
                        }
                    }
                }
                AddressSpace::Private => {
                    if let Some(name) = &g.name {
                        slot(name, g.ty, SlotKind::Private, false);
                    }
                }
                AddressSpace::Handle => {
                    let Some(global) = g.name.as_deref() else {
                        continue;
                    };
                    // A sampler split out of a struct uniform goes by the
                    // driver's name for it, `material.diffuse`.
                    // An array of samplers split per element goes by element 0.
                    let name = if global.starts_with(PREFIX) {
                        match bridged.renames.iter().find(|(b, _)| b == global) {
                            Some((_, user)) if user.contains('.') => user.as_str(),
                            Some((_, user)) if user.ends_with("[0]") => {
                                user.trim_end_matches("[0]")
                            }
                            _ => continue,
                        }
                    } else {
                        global
                    };
                    let mut inner = &module.types[g.ty].inner;
                    if let TypeInner::BindingArray { base, .. } = inner {
                        inner = &module.types[*base].inner;
                    }
                    if matches!(inner, TypeInner::Image { .. }) {
                        slot(name, g.ty, SlotKind::Texture, comparison_of(global));
                    }
                }
                _ => {}
            }
        }
        ModuleIndex { module, slots }
    }

    /// The type and array length of the global carrying `d`, claimed so that
    /// no other declaration gets it.
    fn claim(&mut self, d: &UniformDecl) -> Option<(String, Option<u32>)> {
        let kinds: &[SlotKind] = match d.carrier {
            // A struct holding bools is carried as a private global too.
            UniformCarrier::Block => &[SlotKind::LooseBlock, SlotKind::Private],
            UniformCarrier::Private => &[SlotKind::Private],
            UniformCarrier::Sampler => &[SlotKind::Texture],
            UniformCarrier::BlockMember => &[SlotKind::UserBlock],
        };
        // The nearest global at or above the declaration: a block's span is its
        // name, members follow on later lines.
        let slot = self
            .slots
            .iter_mut()
            .filter(|s| {
                !s.claimed && s.name == d.name && kinds.contains(&s.kind) && s.line <= d.line
            })
            .max_by_key(|s| s.line)?;
        slot.claimed = true;
        let (ty, comparison) = (slot.ty, slot.comparison);
        let module = self.module;
        let (element, len) = match module.types[ty].inner {
            TypeInner::Array { base, size, .. } | TypeInner::BindingArray { base, size } => {
                (base, Some(array_len(size)))
            }
            _ => (ty, None),
        };
        let name = match &module.types[element].inner {
            TypeInner::Image {
                dim,
                arrayed,
                class,
            } => {
                let from_naga = sampler_name(*dim, *arrayed, *class, comparison);
                // The declaration's spelling, when it names the same kind of
                // texture: naga only learns a texture is a depth texture from its use.
                match from_naga {
                    Some(n) if same_texture(&n, &d.glsl_type) => d.glsl_type.clone(),
                    Some(n) => n,
                    None => d.glsl_type.clone(),
                }
            }
            _ => type_name(module, element).unwrap_or_else(|| d.glsl_type.clone()),
        };
        Some((name, len))
    }
}

fn array_len(size: ArraySize) -> u32 {
    match size {
        ArraySize::Constant(n) => n.get(),
        ArraySize::Pending(_) | ArraySize::Dynamic => 0,
    }
}

/// Whether two sampler spellings differ at most in `Shadow`.
fn same_texture(a: &str, b: &str) -> bool {
    // A rectangle or buffer texture reaches naga as a 2D or 1D one.
    bridge::is_sampler_type(b)
        && a.trim_end_matches("Shadow") == bridge::naga_combined(b).trim_end_matches("Shadow")
}

/// The GLSL 330 combined-sampler name of a naga image type.
fn sampler_name(
    dim: ImageDimension,
    arrayed: bool,
    class: ImageClass,
    comparison: bool,
) -> Option<String> {
    let (prefix, multi, shadow) = match class {
        ImageClass::Sampled { kind, multi } => {
            let prefix = match kind {
                ScalarKind::Float => "",
                ScalarKind::Sint => "i",
                ScalarKind::Uint => "u",
                _ => return None,
            };
            (prefix, multi, comparison && prefix.is_empty())
        }
        ImageClass::Depth { multi } => ("", multi, true),
        ImageClass::External | ImageClass::Storage { .. } => return None,
    };
    let dim = match dim {
        ImageDimension::D1 => "1D",
        ImageDimension::D2 => "2D",
        ImageDimension::D3 => "3D",
        ImageDimension::Cube => "Cube",
    };
    Some(format!(
        "{prefix}sampler{dim}{}{}{}",
        if multi { "MS" } else { "" },
        if arrayed { "Array" } else { "" },
        if shadow { "Shadow" } else { "" },
    ))
}

/// The GLSL spelling of a naga value type, if it has one.
fn type_name(module: &naga::Module, ty: Handle<naga::Type>) -> Option<String> {
    let scalar_prefix = |s: naga::Scalar| -> Option<&'static str> {
        Some(match (s.kind, s.width) {
            (ScalarKind::Float, 4) => "",
            (ScalarKind::Float, 8) => "d",
            (ScalarKind::Sint, 4) => "i",
            (ScalarKind::Uint, 4) => "u",
            (ScalarKind::Bool, _) => "b",
            _ => return None,
        })
    };
    let t = &module.types[ty];
    Some(match &t.inner {
        TypeInner::Scalar(s) => match (s.kind, s.width) {
            (ScalarKind::Float, 4) => "float".into(),
            (ScalarKind::Float, 8) => "double".into(),
            (ScalarKind::Sint, 4) => "int".into(),
            (ScalarKind::Uint, 4) => "uint".into(),
            (ScalarKind::Bool, _) => "bool".into(),
            _ => return None,
        },
        TypeInner::Vector { size, scalar } => {
            format!("{}vec{}", scalar_prefix(*scalar)?, *size as u32)
        }
        TypeInner::Matrix {
            columns,
            rows,
            scalar,
        } => {
            let prefix = match scalar_prefix(*scalar)? {
                p @ ("" | "d") => p,
                _ => return None,
            };
            let (c, r) = (*columns as u32, *rows as u32);
            if c == r {
                format!("{prefix}mat{c}")
            } else {
                format!("{prefix}mat{c}x{r}")
            }
        }
        TypeInner::Struct { .. } => t.name.clone()?,
        TypeInner::Array { base, size, .. } => {
            format!("{}[{}]", type_name(module, *base)?, array_len(*size))
        }
        _ => return None,
    })
}

/// `mat2x2` → `mat2` (and so on); every other name as is.
fn canonical_type(t: &str) -> &str {
    match t {
        "mat2x2" => "mat2",
        "mat3x3" => "mat3",
        "mat4x4" => "mat4",
        "dmat2x2" => "dmat2",
        "dmat3x3" => "dmat3",
        "dmat4x4" => "dmat4",
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;
    use crate::glsl::source::{MemoryLoader, expand_text};
    use crate::glsl::validate::{self, Verdict};
    use crate::stage::Stage;

    const SHADER: &str = r#"#version 330 core
const int N = 4;
struct Light { vec3 pos; float k; };
uniform float roughness; // the roughness @range(0, 1) @step(0.01) @default(0.5)
uniform vec3 tint = vec3(1.0, 0.5, 0.2); // @color @label("Tint")
uniform vec3 grey = vec3(0.5); // @colour @range(1, 0)
uniform int count = 3; // @range(0, 10) @step(1)
uniform bool enabled = true; // @hidden
uniform mat4 model = mat4(1.0);
uniform mat2 rot; // @default(1, 0, 0, 1)
uniform mat3x2 skew;
uniform sampler2D albedo; // @label("Albedo"
uniform sampler2DShadow shadowMap;
uniform samplerCube sky;
uniform float weights[N]; // @range(0, 1)
uniform float k = 0.5, exposure = -1.5e-1; /* @log */ // @range(0.01, 100) @lg
uniform Light light;
uniform Params {
    float gain; // @range(0, 2)
    vec4 bias; /* @default(0, 0, 0, 1) */
} params;
uniform bvec2 mask = bvec2(true, false);
uniform vec3 scaled = vec3(k);
uniform uint seed = 0x10u;
uniform float fromInt = 2;
#ifdef NOPE
uniform float gone; // @range(oops)
#endif
out vec4 color;
void main() {
    color = texture(albedo, vec2(0.5)) * roughness + vec4(tint, 1.0) * float(count);
}
"#;

    fn run(text: &str) -> (Validation, Expanded) {
        let expanded = expand_text(
            Path::new("t.frag"),
            text.to_string(),
            &mut MemoryLoader::default(),
        )
        .unwrap();
        let v = validate::validate(&expanded, Stage::Fragment);
        (v, expanded)
    }

    fn u(name: &str, glsl_type: &str, line: u32) -> ReflectedUniform {
        ReflectedUniform {
            name: name.into(),
            glsl_type: glsl_type.into(),
            array_len: None,
            annotations: Annotations::default(),
            initializer: None,
            line,
            file: PathBuf::from("t.frag"),
        }
    }

    fn ann() -> Annotations {
        Annotations::default()
    }

    /// (file, line, column, length, message) of each warning, checking they are lint warnings.
    fn warnings(diags: &[Diagnostic]) -> Vec<(String, u32, u32, u32, String)> {
        diags
            .iter()
            .map(|d| {
                assert_eq!(d.severity, crate::diag::Severity::Warning, "{d}");
                assert_eq!(d.origin, Origin::Lint, "{d}");
                let l = d.location.clone().expect("located");
                (
                    l.file.display().to_string(),
                    l.line,
                    l.column,
                    d.length,
                    d.message.clone(),
                )
            })
            .collect()
    }

    /// The 1-based column of `needle` in line `line` of `text`.
    fn column_of(text: &str, line: u32, needle: &str) -> u32 {
        let l = text.lines().nth(line as usize - 1).unwrap();
        l.find(needle).unwrap() as u32 + 1
    }

    #[test]
    fn reflects_every_kind_of_uniform() {
        let (v, e) = run(SHADER);
        assert_eq!(v.verdict, Verdict::Ok, "{:?}", v.diagnostics);
        assert!(v.module.is_some());
        let (uniforms, diags) = reflect(&v, &e);
        let identity4 = vec![
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ];
        let k_notes = Annotations {
            range: Some((0.01, 100.0)),
            log: true,
            ..ann()
        };
        let expected = vec![
            ReflectedUniform {
                annotations: Annotations {
                    range: Some((0.0, 1.0)),
                    step: Some(0.01),
                    default: Some(vec![0.5]),
                    ..ann()
                },
                ..u("roughness", "float", 4)
            },
            ReflectedUniform {
                annotations: Annotations {
                    color: true,
                    label: Some("Tint".into()),
                    ..ann()
                },
                initializer: Some(vec![1.0, 0.5, 0.2]),
                ..u("tint", "vec3", 5)
            },
            // Both annotations are malformed: nothing applies.
            ReflectedUniform {
                initializer: Some(vec![0.5, 0.5, 0.5]),
                ..u("grey", "vec3", 6)
            },
            ReflectedUniform {
                annotations: Annotations {
                    range: Some((0.0, 10.0)),
                    step: Some(1.0),
                    ..ann()
                },
                initializer: Some(vec![3.0]),
                ..u("count", "int", 7)
            },
            ReflectedUniform {
                annotations: Annotations {
                    hidden: true,
                    ..ann()
                },
                initializer: Some(vec![1.0]),
                ..u("enabled", "bool", 8)
            },
            ReflectedUniform {
                initializer: Some(identity4),
                ..u("model", "mat4", 9)
            },
            ReflectedUniform {
                annotations: Annotations {
                    default: Some(vec![1.0, 0.0, 0.0, 1.0]),
                    ..ann()
                },
                ..u("rot", "mat2", 10)
            },
            u("skew", "mat3x2", 11),
            u("albedo", "sampler2D", 12),
            u("shadowMap", "sampler2DShadow", 13),
            u("sky", "samplerCube", 14),
            ReflectedUniform {
                array_len: Some(4),
                annotations: Annotations {
                    range: Some((0.0, 1.0)),
                    ..ann()
                },
                ..u("weights", "float", 15)
            },
            ReflectedUniform {
                annotations: k_notes.clone(),
                initializer: Some(vec![0.5]),
                ..u("k", "float", 16)
            },
            ReflectedUniform {
                annotations: k_notes,
                initializer: Some(vec![-0.15]),
                ..u("exposure", "float", 16)
            },
            u("light", "Light", 17),
            ReflectedUniform {
                annotations: Annotations {
                    range: Some((0.0, 2.0)),
                    ..ann()
                },
                ..u("gain", "float", 19)
            },
            ReflectedUniform {
                annotations: Annotations {
                    default: Some(vec![0.0, 0.0, 0.0, 1.0]),
                    ..ann()
                },
                ..u("bias", "vec4", 20)
            },
            ReflectedUniform {
                initializer: Some(vec![1.0, 0.0]),
                ..u("mask", "bvec2", 22)
            },
            // `vec3(k)` names a uniform: not a constant literal.
            u("scaled", "vec3", 23),
            ReflectedUniform {
                initializer: Some(vec![16.0]),
                ..u("seed", "uint", 24)
            },
            ReflectedUniform {
                initializer: Some(vec![2.0]),
                ..u("fromInt", "float", 25)
            },
        ];
        assert_eq!(uniforms.len(), expected.len(), "{uniforms:#?}");
        for (got, want) in uniforms.iter().zip(&expected) {
            assert_eq!(got, want);
        }

        let w = warnings(&diags);
        let at =
            |line: u32, needle: &str| ("t.frag".to_string(), line, column_of(SHADER, line, needle));
        assert_eq!(w.len(), 4, "{w:#?}");
        assert_eq!((w[0].0.clone(), w[0].1, w[0].2), at(6, "@colour"));
        assert_eq!(w[0].3, "@colour".len() as u32);
        assert_eq!(w[0].2, 35);
        assert!(
            w[0].4.contains("unknown annotation `@colour`"),
            "{}",
            w[0].4
        );
        assert!(w[0].4.contains("(on uniform `grey`)"), "{}", w[0].4);
        assert_eq!((w[1].0.clone(), w[1].1, w[1].2), at(6, "@range"));
        assert!(w[1].4.contains("min must be less than max"), "{}", w[1].4);
        assert_eq!((w[2].0.clone(), w[2].1, w[2].2), at(12, "@label"));
        assert!(w[2].4.contains("never closed"), "{}", w[2].4);
        assert!(w[2].4.contains("`albedo`"), "{}", w[2].4);
        // One comment serves two names: one warning, naming both.
        assert_eq!((w[3].0.clone(), w[3].1, w[3].2), at(16, "@lg"));
        assert!(
            w[3].4.contains("(on uniforms `k`, `exposure`)"),
            "{}",
            w[3].4
        );
    }

    #[test]
    fn sampler_types_come_back_in_glsl_330_spelling() {
        let text = "#version 330 core
uniform sampler1D a;
uniform isampler2D b;
uniform usampler3D c;
uniform sampler2DArray d;
uniform sampler2DMS e;
uniform sampler2DArrayShadow f;
uniform samplerCubeShadow g;
uniform sampler1DArrayShadow h;
uniform isampler2DArray i;
out vec4 o;
void main() {
    o = vec4(texture(f, vec4(0.5)));
}
";
        let (v, e) = run(text);
        assert_eq!(v.verdict, Verdict::Ok, "{:?}", v.diagnostics);
        let (uniforms, diags) = reflect(&v, &e);
        assert!(diags.is_empty());
        let got: Vec<(&str, &str, u32)> = uniforms
            .iter()
            .map(|u| (u.name.as_str(), u.glsl_type.as_str(), u.line))
            .collect();
        assert_eq!(
            got,
            vec![
                ("a", "sampler1D", 2),
                ("b", "isampler2D", 3),
                ("c", "usampler3D", 4),
                ("d", "sampler2DArray", 5),
                ("e", "sampler2DMS", 6),
                ("f", "sampler2DArrayShadow", 7),
                ("g", "samplerCubeShadow", 8),
                ("h", "sampler1DArrayShadow", 9),
                ("i", "isampler2DArray", 10),
            ]
        );
        // naga's own types name the same samplers, shadow from the sampler
        // (unused `g`, `h`) or the depth class (`f`, used with a compare).
        let module = v.module.as_ref().unwrap();
        let mut from_naga = Vec::new();
        for (_, g) in module.global_variables.iter() {
            if let TypeInner::Image {
                dim,
                arrayed,
                class,
            } = module.types[g.ty].inner
            {
                let name = g.name.clone().unwrap();
                let sampler = format!("{PREFIX}s_{name}");
                let comparison = module.global_variables.iter().any(|(_, s)| {
                    s.name.as_deref() == Some(&sampler)
                        && matches!(
                            module.types[s.ty].inner,
                            TypeInner::Sampler { comparison: true }
                        )
                });
                if name == "f" {
                    assert!(matches!(class, ImageClass::Depth { .. }));
                }
                from_naga.push(sampler_name(dim, arrayed, class, comparison).unwrap());
            }
        }
        let declared: Vec<&str> = got.iter().map(|g| g.1).collect();
        assert_eq!(from_naga, declared);
    }

    #[test]
    fn uniforms_from_an_include_are_located_in_it() {
        let mut loader = MemoryLoader::default().with(
            "lib/common.glsl",
            "// shared\nuniform float time; // @step(0) @range(0, 60)\n",
        );
        let root = "#version 330 core\n#include \"lib/common.glsl\"\nuniform vec2 res;\nout vec4 o;\nvoid main() { o = vec4(time, res, 1.0); }\n";
        let e = expand_text(Path::new("t.frag"), root.to_string(), &mut loader).unwrap();
        let v = validate::validate(&e, Stage::Fragment);
        assert_eq!(v.verdict, Verdict::Ok, "{:?}", v.diagnostics);
        let (uniforms, diags) = reflect(&v, &e);
        assert_eq!(
            uniforms,
            vec![
                ReflectedUniform {
                    annotations: Annotations {
                        range: Some((0.0, 60.0)),
                        ..ann()
                    },
                    file: PathBuf::from("lib/common.glsl"),
                    ..u("time", "float", 2)
                },
                // Expanded line 4, user line 3 of the root.
                u("res", "vec2", 3),
            ]
        );
        let w = warnings(&diags);
        assert_eq!(w.len(), 1);
        assert_eq!(
            (w[0].0.as_str(), w[0].1, w[0].2, w[0].3),
            ("lib/common.glsl", 2, 24, 5)
        );
        assert_eq!(w[0].2, column_of(&e.files[1].text, 2, "@step"));
        assert!(w[0].4.contains("must be positive"), "{}", w[0].4);
    }

    #[test]
    fn the_module_decides_what_exists_and_its_types() {
        let text = "#version 330 core
#define HQ
#define COLOR vec3
#ifdef HQ
uniform vec4 c; // @color
#else
uniform vec3 c; // @color @bogus
#endif
uniform COLOR tint;
struct S { bool on; float v; };
uniform S s;
uniform A { float x; } a;
uniform B {
    int x;
} b;
out vec4 o;
void main() { o = vec4(c.x + tint.x + a.x + float(b.x) + s.v); }
";
        let (v, e) = run(text);
        assert_eq!(v.verdict, Verdict::Ok, "{:?}", v.diagnostics);
        let (uniforms, diags) = reflect(&v, &e);
        let color = Annotations {
            color: true,
            ..ann()
        };
        assert_eq!(
            uniforms,
            vec![
                ReflectedUniform {
                    annotations: color.clone(),
                    ..u("c", "vec4", 5)
                },
                u("tint", "vec3", 9),
                u("s", "S", 11),
                u("x", "float", 12),
                u("x", "int", 14),
            ]
        );
        // The inactive branch's annotations are not judged.
        assert!(diags.is_empty(), "{diags:?}");

        // Without HQ the other branch is the shader.
        let (v, e) = run(&text.replace("#define HQ\n", "#define LQ\n"));
        assert_eq!(v.verdict, Verdict::Ok, "{:?}", v.diagnostics);
        let (uniforms, diags) = reflect(&v, &e);
        assert_eq!(uniforms[0].glsl_type, "vec3");
        assert_eq!(uniforms[0].line, 7);
        assert_eq!(uniforms[0].annotations, color);
        assert_eq!(uniforms.iter().filter(|u| u.name == "c").count(), 1);
        let w = warnings(&diags);
        assert_eq!(w.len(), 1);
        assert_eq!((w[0].1, w[0].2), (7, column_of(text, 7, "@bogus")));
    }

    #[test]
    fn without_a_module_the_declarations_are_used() {
        let text = "#version 330 core
const int N = 4;
#define M 3
uniform float w[N]; // @range(0, 1)
uniform vec2 v[M];
uniform float u[] = float[](1.0, 2.0, 3.0);
uniform float q[N + 1];
uniform mat2x2 r = mat2x2(1.0, 2.0, 3.0, 4.0);
uniform vec3 c = vec3(1.0); // @color @nope
uniform sampler2DMSArray ms;
out vec4 o;
void main() { o = vec4(w[0]); }
";
        let (v, e) = run(text);
        assert_eq!(v.verdict, Verdict::Unchecked, "{:?}", v.diagnostics);
        assert!(v.module.is_none());
        let (uniforms, diags) = reflect(&v, &e);
        assert_eq!(
            uniforms,
            vec![
                ReflectedUniform {
                    array_len: Some(4),
                    annotations: Annotations {
                        range: Some((0.0, 1.0)),
                        ..ann()
                    },
                    ..u("w", "float", 4)
                },
                ReflectedUniform {
                    array_len: Some(3),
                    ..u("v", "vec2", 5)
                },
                ReflectedUniform {
                    array_len: Some(3),
                    initializer: Some(vec![1.0, 2.0, 3.0]),
                    ..u("u", "float", 6)
                },
                // A constant expression: folded by the checker on the tree.
                ReflectedUniform {
                    array_len: Some(5),
                    ..u("q", "float", 7)
                },
                ReflectedUniform {
                    initializer: Some(vec![1.0, 2.0, 3.0, 4.0]),
                    ..u("r", "mat2", 8)
                },
                ReflectedUniform {
                    annotations: Annotations {
                        color: true,
                        ..ann()
                    },
                    initializer: Some(vec![1.0, 1.0, 1.0]),
                    ..u("c", "vec3", 9)
                },
                u("ms", "sampler2DMSArray", 10),
            ]
        );
        let w = warnings(&diags);
        assert_eq!(w.len(), 1);
        assert_eq!((w[0].1, w[0].2), (9, column_of(text, 9, "@nope")));
    }

    #[test]
    fn annotations_follow_the_statement_on_its_last_line() {
        let text = "#version 330 core
uniform vec3 a =
    vec3(0.25); // @color
uniform float b; /* @range(0, 2) */ uniform float c; // @step(0.5)
uniform float d; // @range(0, 1)
    // @step(9) on the next line is not d's
uniform float e; /* @default(1)
   @bogus */
out vec4 o;
void main() { o = vec4(a, b + c + d + e); }
";
        let (v, e) = run(text);
        assert_eq!(v.verdict, Verdict::Ok, "{:?}", v.diagnostics);
        let (uniforms, diags) = reflect(&v, &e);
        assert_eq!(
            uniforms,
            vec![
                ReflectedUniform {
                    annotations: Annotations {
                        color: true,
                        ..ann()
                    },
                    initializer: Some(vec![0.25; 3]),
                    ..u("a", "vec3", 2)
                },
                ReflectedUniform {
                    annotations: Annotations {
                        range: Some((0.0, 2.0)),
                        ..ann()
                    },
                    ..u("b", "float", 4)
                },
                ReflectedUniform {
                    annotations: Annotations {
                        step: Some(0.5),
                        ..ann()
                    },
                    ..u("c", "float", 4)
                },
                ReflectedUniform {
                    annotations: Annotations {
                        range: Some((0.0, 1.0)),
                        ..ann()
                    },
                    ..u("d", "float", 5)
                },
                ReflectedUniform {
                    annotations: Annotations {
                        default: Some(vec![1.0]),
                        ..ann()
                    },
                    ..u("e", "float", 7)
                },
            ]
        );
        // A block comment's later line: located there.
        let w = warnings(&diags);
        assert_eq!(w.len(), 1);
        assert_eq!((w[0].1, w[0].2, w[0].3), (8, 4, 6));
    }

    /// The shaders shipped in `shaders/`: their annotations are well formed
    /// and every uniform they declare is reflected.
    #[test]
    fn shipped_shaders_reflect_cleanly() {
        use crate::glsl::source::{FsLoader, expand};
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
        let mut checked = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let stage = match path.extension().and_then(|e| e.to_str()) {
                Some("frag") => Stage::Fragment,
                Some("vert") => Stage::Vertex,
                _ => continue,
            };
            let e = expand(&path, &mut FsLoader).unwrap();
            let v = validate::validate(&e, stage);
            assert!(
                v.module.is_some(),
                "{}: {:?}",
                path.display(),
                v.diagnostics
            );
            let (uniforms, diags) = reflect(&v, &e);
            assert!(diags.is_empty(), "{}: {diags:?}", path.display());
            let declared = v
                .bridged
                .uniforms
                .iter()
                .filter(|d| !d.name.starts_with(PREFIX))
                .count();
            assert_eq!(uniforms.len(), declared, "{}", path.display());
            checked += 1;
        }
        assert!(checked > 0);
    }
}

//! The validated module made ready for other targets.
//!
//! The bridge gives naga one uniform block per loose uniform
//! (`_sl_u_tint { vec3 tint; }`) and makes `bool`, `bvecN`, `matCx2` and
//! struct uniforms private globals (std140 blocks cannot hold them in
//! naga's model). An exported shader needs what GL gave the loose uniforms:
//! values the application sets. So here every loose uniform becomes a
//! member of one block, `Uniforms`, laid out by std140's rules (checked by
//! naga's validator): the blocks' members keep their types, and the private
//! ones are members too (`bool` as `uint`, `bvecN` as `uvecN`), copied into
//! their private global at the start of the entry point. Then every
//! resource is numbered again (the stage's group; the block first), the
//! bridge's `_sl_` names get readable spellings, what is no longer used is
//! dropped, and the module is validated again.

use naga::proc::{Alignment, Layouter};
use naga::valid::{Capabilities, ValidationFlags, Validator};
use naga::{
    AddressSpace, ArraySize, Expression, GlobalVariable, Handle, Module, ResourceBinding, Scalar,
    ScalarKind, Span, Statement, StructMember, Type, TypeInner,
};

use super::ExportError;
use crate::glsl::bridge::{self, Bridged, PREFIX, UniformCarrier};
use crate::stage::Stage;

/// The name of the block that holds the loose uniforms.
pub const UNIFORMS_TYPE: &str = "Uniforms";
/// Its instance (WGSL's `var<uniform>`, GLSL's instance name).
pub const UNIFORMS_VAR: &str = "uniforms";

/// How one loose uniform travels in the block.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Carried {
    /// As declared.
    AsDeclared,
    /// A `bool` or `bvecN` as `uint`/`uvecN`: 0 is false, anything else true.
    BoolAsUint,
    /// An array of scalars or `vec2`s (or a `matCx2`'s columns) as `vec4`
    /// elements: std140's 16 bytes each, the value in the first components.
    Padded,
    /// A struct in a copy of its type laid out by std140 (`Light_std140`).
    Std140,
}

/// One member of the loose uniforms' block, before layout names.
#[derive(Debug, Clone)]
pub struct PlannedMember {
    pub name: String,
    pub carried: Carried,
    /// The uniform's type as the source declares it (`bool`, `float[3]`).
    pub declared: String,
}

/// The module after [`prepare`], with what the sidecar needs to know.
pub struct Prepared {
    pub module: Module,
    pub info: naga::valid::ModuleInfo,
    /// The members of [`UNIFORMS_TYPE`], in order, when it has any.
    pub members: Vec<PlannedMember>,
    /// The bind group of this stage's resources.
    pub group: u32,
}

/// The bind group of a stage: vertex 0, fragment 1, so that the two stages
/// of a program never claim the same binding.
pub fn group_of(stage: Stage) -> u32 {
    match stage {
        Stage::Vertex => 0,
        _ => 1,
    }
}

/// Makes the exportable module out of the one naga validated.
pub fn prepare(module: &Module, bridged: &Bridged, stage: Stage) -> Result<Prepared, ExportError> {
    let mut module = module.clone();
    let group = group_of(stage);

    // The bridge's per-uniform blocks, and the private globals that carry
    // loose uniforms, in declaration (handle) order.
    let private_names: Vec<&str> = bridged
        .uniforms
        .iter()
        .filter(|u| u.carrier == UniformCarrier::Private)
        .map(|u| u.name.as_str())
        .collect();
    enum Source {
        Block(Handle<GlobalVariable>),
        Private(Handle<GlobalVariable>),
    }
    let mut sources = Vec::new();
    for (h, g) in module.global_variables.iter() {
        let type_name = module.types[g.ty].name.as_deref().unwrap_or("");
        let var_name = g.name.as_deref().unwrap_or("");
        if g.space == AddressSpace::Uniform
            && (type_name.starts_with(&format!("{PREFIX}u_"))
                || var_name.starts_with(&format!("{PREFIX}u_")))
        {
            sources.push(Source::Block(h));
        } else if g.space == AddressSpace::Private && private_names.contains(&var_name) {
            sources.push(Source::Private(h));
        }
    }

    // The members of the merged block, with where each comes from.
    struct Planned {
        name: String,
        ty: Handle<Type>,
        carried: Carried,
        declared: String,
    }
    let mut planned: Vec<Planned> = Vec::new();
    // (old block global, its member index) → merged member index: read in place.
    let mut block_members: Vec<(Handle<GlobalVariable>, u32, u32)> = Vec::new();
    // What is copied from the merged block first thing in the entry point.
    let mut copies: Vec<CopyIn> = Vec::new();
    for source in &sources {
        match *source {
            Source::Block(h) => {
                let ty = module.global_variables[h].ty;
                let TypeInner::Struct { ref members, .. } = module.types[ty].inner else {
                    continue;
                };
                let members: Vec<(String, Handle<Type>)> = members
                    .iter()
                    .enumerate()
                    .map(|(k, m)| {
                        let name = m.name.clone().unwrap_or_else(|| format!("member{k}"));
                        (name, m.ty)
                    })
                    .collect();
                // A block holding an array that WGSL cannot lay out as
                // std140 does (elements under 16 bytes) becomes a private
                // copy, filled from padded elements.
                let padded: Vec<Option<(Handle<Type>, u32, u32)>> = members
                    .iter()
                    .map(|(_, ty)| padded_array(&mut module, *ty))
                    .collect();
                let private = padded.iter().any(Option::is_some);
                if private {
                    let g = &mut module.global_variables[h];
                    g.space = AddressSpace::Private;
                    g.binding = None;
                }
                for (k, ((name, ty), padded)) in members.into_iter().zip(padded).enumerate() {
                    let index = planned.len() as u32;
                    let declared = super::glsl_type(&module, ty);
                    let into = Into::Member(h, k as u32);
                    match padded {
                        Some((ty, count, width)) => {
                            copies.push(CopyIn::Elements {
                                into,
                                from: index,
                                count,
                                width,
                                to_bool: false,
                            });
                            planned.push(Planned {
                                name,
                                ty,
                                carried: Carried::Padded,
                                declared,
                            });
                            continue;
                        }
                        None if private => copies.push(CopyIn::Whole {
                            into,
                            from: index,
                            to_bool: false,
                        }),
                        None => block_members.push((h, k as u32, index)),
                    }
                    planned.push(Planned {
                        name,
                        ty,
                        carried: Carried::AsDeclared,
                        declared,
                    });
                }
            }
            Source::Private(h) => {
                let g = &module.global_variables[h];
                let (name, ty) = (g.name.clone().unwrap_or_default(), g.ty);
                let index = planned.len() as u32;
                let into = Into::Global(h);
                let declared = super::glsl_type(&module, ty);
                let (ty, carried, copy) = match carrier(&mut module, ty, &name)? {
                    Carrier::Same => (
                        ty,
                        Carried::AsDeclared,
                        CopyIn::Whole {
                            into,
                            from: index,
                            to_bool: false,
                        },
                    ),
                    Carrier::Mirror(mirror, paths) => (
                        mirror,
                        Carried::Std140,
                        CopyIn::Fields {
                            into,
                            from: index,
                            paths,
                        },
                    ),
                    Carrier::Uint(ty) => (
                        ty,
                        Carried::BoolAsUint,
                        CopyIn::Whole {
                            into,
                            from: index,
                            to_bool: true,
                        },
                    ),
                    Carrier::Elements {
                        ty,
                        count,
                        width,
                        to_bool,
                    } => (
                        ty,
                        if to_bool {
                            Carried::BoolAsUint
                        } else {
                            Carried::Padded
                        },
                        CopyIn::Elements {
                            into,
                            from: index,
                            count,
                            width,
                            to_bool,
                        },
                    ),
                };
                copies.push(copy);
                planned.push(Planned {
                    name,
                    ty,
                    carried,
                    declared,
                });
            }
        }
    }
    let mut layouter = Layouter::default();
    layouter
        .update(module.to_ctx())
        .map_err(|e| ExportError::Invalid(format!("layout: {e}")))?;

    let mut merged = None;
    if !planned.is_empty() {
        // std140: a member at a multiple of its alignment (16 for arrays,
        // structs and matrix columns), the member after an array or a
        // struct at a multiple of 16.
        let mut offset = 0u32;
        let mut members = Vec::with_capacity(planned.len());
        for p in &planned {
            let layout = layouter[p.ty];
            let inner = &module.types[p.ty].inner;
            let aggregate = matches!(
                inner,
                TypeInner::Array { .. } | TypeInner::Struct { .. } | TypeInner::Matrix { .. }
            );
            let alignment = if aggregate {
                layout.alignment.max(Alignment::MIN_UNIFORM)
            } else {
                layout.alignment
            };
            offset = alignment.round_up(offset);
            members.push(StructMember {
                name: Some(p.name.clone()),
                ty: p.ty,
                binding: None,
                offset,
            });
            offset += layout.size;
            if aggregate {
                offset = Alignment::MIN_UNIFORM.round_up(offset);
            }
        }
        let span = Alignment::MIN_UNIFORM.round_up(offset);
        let (members, index_of) = with_padding(&mut module, members, span)?;
        for (_, _, merged) in &mut block_members {
            *merged = index_of[*merged as usize];
        }
        for copy in &mut copies {
            match copy {
                CopyIn::Whole { from, .. }
                | CopyIn::Elements { from, .. }
                | CopyIn::Fields { from, .. } => *from = index_of[*from as usize],
            }
        }
        let ty = module.types.insert(
            Type {
                name: Some(UNIFORMS_TYPE.into()),
                inner: TypeInner::Struct { members, span },
            },
            Span::UNDEFINED,
        );
        let var = module.global_variables.append(
            GlobalVariable {
                name: Some(UNIFORMS_VAR.into()),
                space: AddressSpace::Uniform,
                binding: Some(ResourceBinding { group, binding: 0 }),
                ty,
                init: None,
                memory_decorations: Default::default(),
            },
            Span::UNDEFINED,
        );
        merged = Some(var);
    }

    if let Some(var) = merged {
        // Every use of an old block's member is the merged block's member.
        let remap = |f: &mut naga::Function| {
            let mut from_block: Vec<(Handle<Expression>, Handle<GlobalVariable>)> = Vec::new();
            for (h, e) in f.expressions.iter_mut() {
                match e {
                    Expression::GlobalVariable(g)
                        if block_members.iter().any(|(b, _, _)| b == g) =>
                    {
                        from_block.push((h, *g));
                        *g = var;
                    }
                    Expression::AccessIndex { base, index } => {
                        if let Some((_, g)) = from_block.iter().find(|(e, _)| e == base)
                            && let Some((_, _, merged)) =
                                block_members.iter().find(|(b, k, _)| b == g && k == index)
                        {
                            *index = *merged;
                        }
                    }
                    _ => {}
                }
            }
        };
        for (_, f) in module.functions.iter_mut() {
            remap(f);
        }
        for ep in &mut module.entry_points {
            remap(&mut ep.function);
        }
        if !copies.is_empty() {
            for ep in &mut module.entry_points {
                let f = &mut ep.function;
                let mut prologue = naga::Block::new();
                for copy in &copies {
                    copy_in(f, &mut prologue, var, copy);
                }
                let body = std::mem::take(&mut f.body);
                prologue.extend_block(body);
                f.body = prologue;
            }
        }
    }

    clip_distances(&mut module);
    rename(&mut module);
    // The old blocks are unused now: dropped, with their types.
    naga::compact::compact(&mut module, naga::compact::KeepUnused::No);
    // Every resource in the stage's group: the loose uniforms' block at 0,
    // the rest in declaration order.
    let mut next = 1;
    for (_, g) in module.global_variables.iter_mut() {
        let Some(binding) = g.binding.as_mut() else {
            continue;
        };
        if g.space == AddressSpace::Uniform && g.name.as_deref() == Some(UNIFORMS_VAR) {
            *binding = ResourceBinding { group, binding: 0 };
        } else {
            *binding = ResourceBinding {
                group,
                binding: next,
            };
            next += 1;
        }
    }
    let info = Validator::new(ValidationFlags::all(), Capabilities::all())
        .validate(&module)
        .map_err(|e| ExportError::Invalid(e.as_inner().to_string()))?;
    Ok(Prepared {
        module,
        info,
        members: planned
            .into_iter()
            .map(|p| PlannedMember {
                name: p.name,
                carried: p.carried,
                declared: p.declared,
            })
            .collect(),
        group,
    })
}

/// The bridge writes `gl_ClipDistance` to a private array
/// (`_sl_ClipDistance[N]`, docs/VALIDATION.md): naga's GLSL front end has no
/// sized built-in for it. An export makes the array what it is in GL: a
/// vertex output with the `ClipDistance` built-in binding, a member added to
/// the entry point's result, filled from the private array at each return.
fn clip_distances(module: &mut Module) {
    let Some((global, array_ty)) = module
        .global_variables
        .iter()
        .find(|(_, g)| {
            g.space == AddressSpace::Private && g.name.as_deref() == Some(bridge::CLIP_DISTANCE)
        })
        .map(|(h, g)| (h, g.ty))
    else {
        return;
    };
    let mut layouter = Layouter::default();
    if layouter.update(module.to_ctx()).is_err() {
        return;
    }
    let clip = layouter[array_ty];
    for ep in &mut module.entry_points {
        if ep.stage != naga::ShaderStage::Vertex {
            continue;
        }
        let Some(result) = ep.function.result.clone() else {
            continue;
        };
        // The result's members, and how to read each from a returned value.
        let (mut members, name, old_span, old_align, fields) = match &module.types[result.ty] {
            Type {
                name,
                inner: TypeInner::Struct { members, span },
            } => {
                let align = members
                    .iter()
                    .map(|m| layouter[m.ty].alignment)
                    .max()
                    .unwrap_or(Alignment::ONE);
                let fields = members.len() as u32;
                (members.clone(), name.clone(), *span, align, Some(fields))
            }
            _ => {
                let only = StructMember {
                    name: Some("value".into()),
                    ty: result.ty,
                    binding: result.binding.clone(),
                    offset: 0,
                };
                let l = layouter[result.ty];
                (vec![only], None, l.size, l.alignment, None)
            }
        };
        let offset = clip.alignment.round_up(old_span);
        members.push(StructMember {
            name: Some("gl_ClipDistance".into()),
            ty: array_ty,
            binding: Some(naga::Binding::BuiltIn(naga::BuiltIn::ClipDistances)),
            offset,
        });
        let span = old_align.max(clip.alignment).round_up(offset + clip.size);
        let ty = module.types.insert(
            Type {
                name: name.or_else(|| Some("VertexOutput".into())),
                inner: TypeInner::Struct { members, span },
            },
            Span::UNDEFINED,
        );
        let f = &mut ep.function;
        f.result = Some(naga::FunctionResult { ty, binding: None });
        let body = std::mem::take(&mut f.body);
        f.body = with_clip_distances(f, body, global, ty, fields);
    }
}

/// `body` with each `return value;` returning `value`'s members and the
/// clip distances (`fields`: the old result's member count; `None` when the
/// old result was one value, not a struct).
fn with_clip_distances(
    f: &mut naga::Function,
    body: naga::Block,
    global: Handle<GlobalVariable>,
    ty: Handle<Type>,
    fields: Option<u32>,
) -> naga::Block {
    let mut out = naga::Block::with_capacity(body.len());
    for (statement, span) in body.span_into_iter() {
        let statement = match statement {
            Statement::Return { value: Some(value) } => {
                let array = f
                    .expressions
                    .append(Expression::GlobalVariable(global), Span::UNDEFINED);
                let first = f.expressions.len();
                let mut components: Vec<Handle<Expression>> = match fields {
                    Some(n) => (0..n)
                        .map(|index| {
                            f.expressions.append(
                                Expression::AccessIndex { base: value, index },
                                Span::UNDEFINED,
                            )
                        })
                        .collect(),
                    None => vec![value],
                };
                components.push(
                    f.expressions
                        .append(Expression::Load { pointer: array }, Span::UNDEFINED),
                );
                let composed = f
                    .expressions
                    .append(Expression::Compose { ty, components }, Span::UNDEFINED);
                let emitted = f.expressions.range_from(first);
                out.push(Statement::Emit(emitted), span);
                Statement::Return {
                    value: Some(composed),
                }
            }
            Statement::Block(b) => Statement::Block(with_clip_distances(f, b, global, ty, fields)),
            Statement::If {
                condition,
                accept,
                reject,
            } => Statement::If {
                condition,
                accept: with_clip_distances(f, accept, global, ty, fields),
                reject: with_clip_distances(f, reject, global, ty, fields),
            },
            Statement::Loop {
                body,
                continuing,
                break_if,
            } => Statement::Loop {
                body: with_clip_distances(f, body, global, ty, fields),
                continuing,
                break_if,
            },
            Statement::Switch { selector, cases } => Statement::Switch {
                selector,
                cases: cases
                    .into_iter()
                    .map(|c| naga::SwitchCase {
                        body: with_clip_distances(f, c.body, global, ty, fields),
                        ..c
                    })
                    .collect(),
            },
            other => other,
        };
        out.push(statement, span);
    }
    out
}

/// Where a value copied in at the start goes.
#[derive(Clone, Copy)]
enum Into {
    /// A private global (a bridged `bool`, `matCx2` or struct uniform).
    Global(Handle<GlobalVariable>),
    /// A member of a bridge block made private.
    Member(Handle<GlobalVariable>, u32),
}

/// One loose uniform copied from the merged block into its private home.
enum CopyIn {
    /// `into = uniforms.m` (`bool(…)` of it).
    Whole {
        into: Into,
        from: u32,
        to_bool: bool,
    },
    /// `into[i] = uniforms.m[i].x` (or `.xy`, or whole), for `count` elements
    /// (columns of a matrix).
    Elements {
        into: Into,
        from: u32,
        count: u32,
        width: u32,
        to_bool: bool,
    },
    /// `into.a.b[i] = uniforms.m.a.b[i]` for every path: a struct from its
    /// std140 copy.
    Fields {
        into: Into,
        from: u32,
        paths: Vec<(Vec<u32>, Vec<u32>)>,
    },
}

/// Appends the expressions and statements of one copy to an entry point.
fn copy_in(
    f: &mut naga::Function,
    prologue: &mut naga::Block,
    block: Handle<GlobalVariable>,
    copy: &CopyIn,
) {
    let mut add = |e: Expression| f.expressions.append(e, Span::UNDEFINED);
    let (into, from) = match *copy {
        CopyIn::Whole { into, from, .. }
        | CopyIn::Elements { into, from, .. }
        | CopyIn::Fields { into, from, .. } => (into, from),
    };
    if let CopyIn::Fields { paths, .. } = copy {
        let block = add(Expression::GlobalVariable(block));
        let Into::Global(target_global) = into else {
            return;
        };
        let target = add(Expression::GlobalVariable(target_global));
        for (path, src_path) in paths {
            let first = add(Expression::AccessIndex {
                base: block,
                index: from,
            });
            let mut src = first;
            let mut dst = target;
            for &i in src_path {
                src = add(Expression::AccessIndex {
                    base: src,
                    index: i,
                });
            }
            let value = add(Expression::Load { pointer: src });
            for &i in path {
                dst = add(Expression::AccessIndex {
                    base: dst,
                    index: i,
                });
            }
            prologue.push(
                Statement::Emit(naga::Range::new_from_bounds(
                    first,
                    if path.is_empty() { value } else { dst },
                )),
                Span::UNDEFINED,
            );
            prologue.push(
                Statement::Store {
                    pointer: dst,
                    value,
                },
                Span::UNDEFINED,
            );
        }
        return;
    }
    let block = add(Expression::GlobalVariable(block));
    let (target_global, target_member) = match into {
        Into::Global(g) => (g, None),
        Into::Member(g, k) => (g, Some(k)),
    };
    let target = add(Expression::GlobalVariable(target_global));
    let first = add(Expression::AccessIndex {
        base: block,
        index: from,
    });
    let target = match target_member {
        Some(k) => add(Expression::AccessIndex {
            base: target,
            index: k,
        }),
        None => target,
    };
    let cast = |add: &mut dyn FnMut(Expression) -> Handle<Expression>, value, to_bool| {
        if to_bool {
            add(Expression::As {
                expr: value,
                target: Scalar::BOOL,
            })
        } else {
            value
        }
    };
    match *copy {
        CopyIn::Fields { .. } => {}
        CopyIn::Whole { to_bool, .. } => {
            let value = add(Expression::Load { pointer: first });
            let value = cast(&mut add, value, to_bool);
            prologue.push(
                Statement::Emit(naga::Range::new_from_bounds(first, value)),
                Span::UNDEFINED,
            );
            prologue.push(
                Statement::Store {
                    pointer: target,
                    value,
                },
                Span::UNDEFINED,
            );
        }
        CopyIn::Elements {
            count,
            width,
            to_bool,
            ..
        } => {
            // `first` and, for a member, the target's access.
            let last = if target_member.is_some() {
                target
            } else {
                first
            };
            prologue.push(
                Statement::Emit(naga::Range::new_from_bounds(first, last)),
                Span::UNDEFINED,
            );
            for i in 0..count {
                let element = add(Expression::AccessIndex {
                    base: first,
                    index: i,
                });
                let loaded = add(Expression::Load { pointer: element });
                use naga::SwizzleComponent::{X, Y, Z};
                let value = match width {
                    1 => add(Expression::AccessIndex {
                        base: loaded,
                        index: 0,
                    }),
                    2 => add(Expression::Swizzle {
                        size: naga::VectorSize::Bi,
                        vector: loaded,
                        pattern: [X, Y, X, X],
                    }),
                    3 => add(Expression::Swizzle {
                        size: naga::VectorSize::Tri,
                        vector: loaded,
                        pattern: [X, Y, Z, X],
                    }),
                    _ => loaded,
                };
                let value = cast(&mut add, value, to_bool);
                let slot = add(Expression::AccessIndex {
                    base: target,
                    index: i,
                });
                prologue.push(
                    Statement::Emit(naga::Range::new_from_bounds(element, slot)),
                    Span::UNDEFINED,
                );
                prologue.push(
                    Statement::Store {
                        pointer: slot,
                        value,
                    },
                    Span::UNDEFINED,
                );
            }
        }
    }
}

/// How a private loose uniform travels in the block.
enum Carrier {
    /// As declared (a struct).
    Same,
    /// A struct (or an array of them) in a copy of its type laid out by
    /// std140, copied in field by field: `(the copy, the fields' paths)`.
    Mirror(Handle<Type>, Vec<(Vec<u32>, Vec<u32>)>),
    /// `bool` → `uint`, `bvecN` → `uvecN`.
    Uint(Handle<Type>),
    /// Element by element (a `matCx2`'s columns, a `bool` array's elements),
    /// each in a 16-byte slot as std140 lays them out.
    Elements {
        ty: Handle<Type>,
        count: u32,
        width: u32,
        to_bool: bool,
    },
}

fn add_type(module: &mut Module, inner: TypeInner) -> Handle<Type> {
    module
        .types
        .insert(Type { name: None, inner }, Span::UNDEFINED)
}

/// `array<vec4<T>, n>` (stride 16) for `count` elements of `T`.
fn slots(module: &mut Module, scalar: Scalar, count: u32) -> Handle<Type> {
    let vec4 = add_type(
        module,
        TypeInner::Vector {
            size: naga::VectorSize::Quad,
            scalar,
        },
    );
    add_type(
        module,
        TypeInner::Array {
            base: vec4,
            size: ArraySize::Constant(
                std::num::NonZeroU32::new(count.max(1)).unwrap_or(std::num::NonZeroU32::MIN),
            ),
            stride: 16,
        },
    )
}

/// A block member that is an array of scalars or `vec2`s: std140 gives
/// each element 16 bytes, which WGSL (and naga's other back ends) can only
/// say with `vec4` elements. `(the padded type, count, width)`.
fn padded_array(module: &mut Module, ty: Handle<Type>) -> Option<(Handle<Type>, u32, u32)> {
    let TypeInner::Array {
        base,
        size: ArraySize::Constant(n),
        ..
    } = module.types[ty].inner
    else {
        return None;
    };
    let (scalar, width) = match module.types[base].inner {
        TypeInner::Scalar(s) => (s, 1),
        TypeInner::Vector {
            size: naga::VectorSize::Bi,
            scalar,
        } => (scalar, 2),
        _ => return None,
    };
    Some((slots(module, scalar, n.get()), n.get(), width))
}

/// How the private global of a loose uniform is carried in the block.
fn carrier(module: &mut Module, ty: Handle<Type>, name: &str) -> Result<Carrier, ExportError> {
    let uint = |s: Scalar| Scalar {
        kind: ScalarKind::Uint,
        width: if s.kind == ScalarKind::Bool {
            4
        } else {
            s.width
        },
    };
    let refuse = |why: &str| ExportError::Uniform {
        name: name.into(),
        why: why.into(),
    };
    match module.types[ty].inner {
        TypeInner::Scalar(s) if s.kind == ScalarKind::Bool => {
            Ok(Carrier::Uint(add_type(module, TypeInner::Scalar(uint(s)))))
        }
        TypeInner::Vector { size, scalar } if scalar.kind == ScalarKind::Bool => {
            Ok(Carrier::Uint(add_type(
                module,
                TypeInner::Vector {
                    size,
                    scalar: uint(scalar),
                },
            )))
        }
        TypeInner::Matrix {
            columns,
            rows: naga::VectorSize::Bi,
            scalar,
        } => Ok(Carrier::Elements {
            ty: slots(module, scalar, columns as u32),
            count: columns as u32,
            width: 2,
            to_bool: false,
        }),
        TypeInner::Array {
            base,
            size: ArraySize::Constant(n),
            ..
        } => match module.types[base].inner {
            TypeInner::Scalar(s) if s.kind == ScalarKind::Bool => Ok(Carrier::Elements {
                ty: slots(module, uint(s), n.get()),
                count: n.get(),
                width: 1,
                to_bool: true,
            }),
            TypeInner::Vector { size, scalar } if scalar.kind == ScalarKind::Bool => {
                Ok(Carrier::Elements {
                    ty: slots(module, uint(scalar), n.get()),
                    count: n.get(),
                    width: size as u32,
                    to_bool: true,
                })
            }
            TypeInner::Matrix {
                rows: naga::VectorSize::Bi,
                ..
            } => Err(refuse("arrays of `matCx2` have no block layout here")),
            // Scalars and `vec2`s (private for naga: a block strides them
            // wider): std140's 16 bytes each, as `vec4` slots.
            TypeInner::Scalar(_)
            | TypeInner::Vector {
                size: naga::VectorSize::Bi,
                ..
            } => match padded_array(module, ty) {
                Some((ty, count, width)) => Ok(Carrier::Elements {
                    ty,
                    count,
                    width,
                    to_bool: false,
                }),
                None => Ok(Carrier::Same),
            },
            _ if holds_bool(module, base) => {
                Err(refuse("a struct with a `bool` member has no block layout"))
            }
            _ => mirrored(module, ty, name),
        },
        TypeInner::Struct { .. } if holds_bool(module, ty) => {
            Err(refuse("a struct with a `bool` member has no block layout"))
        }
        TypeInner::Struct { .. } => mirrored(module, ty, name),
        _ => Ok(Carrier::Same),
    }
}

/// `members` at their std140 offsets, with `float` members (`_pad0`, …)
/// wherever a member's natural offset (its type's own alignment, all WGSL
/// can say) falls short of it, and at the end up to `span`: WGSL, whose
/// struct members carry no offsets, then lays the struct out as GL's
/// std140 does. Also each given member's new index.
fn with_padding(
    module: &mut Module,
    members: Vec<StructMember>,
    span: u32,
) -> Result<(Vec<StructMember>, Vec<u32>), ExportError> {
    let float = add_type(module, TypeInner::Scalar(Scalar::F32));
    let mut layouter = Layouter::default();
    layouter
        .update(module.to_ctx())
        .map_err(|e| ExportError::Invalid(format!("layout: {e}")))?;
    let mut out = Vec::with_capacity(members.len());
    let mut index_of = Vec::with_capacity(members.len());
    let mut end = 0u32;
    let mut pads = 0;
    let mut pad_to = |out: &mut Vec<StructMember>, end: &mut u32, to: u32| {
        while *end + 4 <= to {
            out.push(StructMember {
                name: Some(format!("_pad{pads}")),
                ty: float,
                binding: None,
                offset: *end,
            });
            pads += 1;
            *end += 4;
        }
    };
    for m in members {
        let layout = layouter[m.ty];
        if layout.alignment.round_up(end) < m.offset {
            pad_to(&mut out, &mut end, m.offset);
        }
        end = m.offset + layout.size;
        index_of.push(out.len() as u32);
        out.push(m);
    }
    // WGSL's size of the struct: its end rounded to its largest alignment.
    let alignment = out
        .iter()
        .map(|m| layouter[m.ty].alignment)
        .max()
        .unwrap_or(Alignment::FOUR);
    if alignment.round_up(end) < span {
        pad_to(&mut out, &mut end, span);
    }
    Ok((out, index_of))
}

/// [`Carrier::Mirror`] when the type's own layout is not std140's.
fn mirrored(module: &mut Module, ty: Handle<Type>, name: &str) -> Result<Carrier, ExportError> {
    match std140_mirror(module, ty, name)? {
        Some(mirror) => {
            let mut paths = Vec::new();
            leaf_paths(
                module,
                ty,
                mirror,
                &mut Vec::new(),
                &mut Vec::new(),
                &mut paths,
            );
            Ok(Carrier::Mirror(mirror, paths))
        }
        None => Ok(Carrier::Same),
    }
}

/// A copy of a struct (or array) type laid out by std140's rules, when its
/// own layout differs (naga lays out a loose struct for private use).
fn std140_mirror(
    module: &mut Module,
    ty: Handle<Type>,
    name: &str,
) -> Result<Option<Handle<Type>>, ExportError> {
    let refuse = |why: &str| ExportError::Uniform {
        name: name.into(),
        why: why.into(),
    };
    let layout_of = |module: &Module, ty: Handle<Type>| {
        let mut layouter = Layouter::default();
        layouter
            .update(module.to_ctx())
            .map(|()| layouter[ty])
            .map_err(|e| ExportError::Invalid(format!("layout: {e}")))
    };
    match module.types[ty].inner.clone() {
        TypeInner::Struct { members, span } => {
            let mut changed = false;
            let mut offset = 0u32;
            let mut out = Vec::with_capacity(members.len());
            for m in &members {
                let mirror = std140_mirror(module, m.ty, name)?;
                changed |= mirror.is_some();
                let mty = mirror.unwrap_or(m.ty);
                let layout = layout_of(module, mty)?;
                let aggregate = matches!(
                    module.types[mty].inner,
                    TypeInner::Array { .. } | TypeInner::Struct { .. } | TypeInner::Matrix { .. }
                );
                let alignment = if aggregate {
                    layout.alignment.max(Alignment::MIN_UNIFORM)
                } else {
                    layout.alignment
                };
                offset = alignment.round_up(offset);
                changed |= offset != m.offset;
                out.push(StructMember {
                    name: m.name.clone(),
                    ty: mty,
                    binding: None,
                    offset,
                });
                offset += layout.size;
                if aggregate {
                    offset = Alignment::MIN_UNIFORM.round_up(offset);
                }
            }
            let new_span = Alignment::MIN_UNIFORM.round_up(offset);
            if !changed && new_span == span {
                return Ok(None);
            }
            let (out, _) = with_padding(module, out, new_span)?;
            let type_name = module.types[ty]
                .name
                .as_ref()
                .map(|n| format!("{n}_std140"));
            Ok(Some(module.types.insert(
                Type {
                    name: type_name,
                    inner: TypeInner::Struct {
                        members: out,
                        span: new_span,
                    },
                },
                Span::UNDEFINED,
            )))
        }
        TypeInner::Array {
            base,
            size: size @ ArraySize::Constant(_),
            stride,
        } => {
            if matches!(
                module.types[base].inner,
                TypeInner::Scalar(_)
                    | TypeInner::Vector {
                        size: naga::VectorSize::Bi,
                        ..
                    }
            ) {
                return Err(refuse(
                    "an array of scalars or `vec2`s inside a struct has no block layout here",
                ));
            }
            let mirror = std140_mirror(module, base, name)?;
            let b = mirror.unwrap_or(base);
            let layout = layout_of(module, b)?;
            let new_stride = Alignment::MIN_UNIFORM.round_up(layout.to_stride());
            if mirror.is_none() && new_stride == stride {
                return Ok(None);
            }
            Ok(Some(add_type(
                module,
                TypeInner::Array {
                    base: b,
                    size,
                    stride: new_stride,
                },
            )))
        }
        TypeInner::Matrix {
            rows: naga::VectorSize::Bi,
            ..
        } => Err(refuse(
            "a `matCx2` inside a struct has no block layout here",
        )),
        _ => Ok(None),
    }
}

/// The paths (member and element indices) at which `dst` and its std140
/// copy `src` hold values of one type, for a copy field by field.
fn leaf_paths(
    module: &Module,
    dst: Handle<Type>,
    src: Handle<Type>,
    path: &mut Vec<u32>,
    src_path: &mut Vec<u32>,
    out: &mut Vec<(Vec<u32>, Vec<u32>)>,
) {
    if dst == src {
        out.push((path.clone(), src_path.clone()));
        return;
    }
    match (&module.types[dst].inner, &module.types[src].inner) {
        (TypeInner::Struct { members: d, .. }, TypeInner::Struct { members: s, .. }) => {
            // The copy has padding members: fields meet by name.
            for (i, dm) in d.iter().enumerate() {
                let Some((k, sm)) = s.iter().enumerate().find(|(_, sm)| sm.name == dm.name) else {
                    continue;
                };
                path.push(i as u32);
                src_path.push(k as u32);
                leaf_paths(module, dm.ty, sm.ty, path, src_path, out);
                src_path.pop();
                path.pop();
            }
        }
        (
            TypeInner::Array {
                base: d,
                size: ArraySize::Constant(n),
                ..
            },
            TypeInner::Array { base: s, .. },
        ) => {
            for e in 0..n.get() {
                path.push(e);
                src_path.push(e);
                leaf_paths(module, *d, *s, path, src_path, out);
                src_path.pop();
                path.pop();
            }
        }
        _ => out.push((path.clone(), src_path.clone())),
    }
}

fn holds_bool(module: &Module, ty: Handle<Type>) -> bool {
    match module.types[ty].inner {
        TypeInner::Scalar(s) | TypeInner::Vector { scalar: s, .. } => s.kind == ScalarKind::Bool,
        TypeInner::Array { base, .. } => holds_bool(module, base),
        TypeInner::Struct { ref members, .. } => members.iter().any(|m| holds_bool(module, m.ty)),
        _ => false,
    }
}

/// A readable spelling for a name the bridge made: `_sl_s_t` (the sampler
/// of `t`) → `t_sampler`, `_sl_kw_sample` → `sample`, `_sl_t_1` → `t_1`.
/// The back ends' namers make each spelling unique and legal in the target.
pub fn readable(name: &str) -> String {
    let Some(rest) = name.strip_prefix(PREFIX) else {
        return name.to_string();
    };
    if let Some(of) = rest.strip_prefix("s_") {
        format!("{of}_sampler")
    } else if let Some(word) = rest.strip_prefix("kw_") {
        word.to_string()
    } else if let Some(var) = rest.strip_prefix("v_") {
        var.to_string()
    } else {
        rest.to_string()
    }
}

fn rename(module: &mut Module) {
    let fix = |name: &mut Option<String>| {
        if let Some(n) = name
            && n.starts_with(PREFIX)
        {
            *n = readable(n);
        }
    };
    for (_, g) in module.global_variables.iter_mut() {
        fix(&mut g.name);
    }
    let fix_function = |f: &mut naga::Function| {
        fix(&mut f.name);
        for a in &mut f.arguments {
            fix(&mut a.name);
        }
        for (_, l) in f.local_variables.iter_mut() {
            fix(&mut l.name);
        }
        for (_, n) in f.named_expressions.iter_mut() {
            if n.starts_with(PREFIX) {
                *n = readable(n);
            }
        }
    };
    for (_, f) in module.functions.iter_mut() {
        fix_function(f);
    }
    for ep in &mut module.entry_points {
        fix_function(&mut ep.function);
    }
}

//! GLSL-like text of an expression tree, for the probe panel's "what made
//! this value" view: `max(dot(n, l), 0.0)`.

use naga::{
    BinaryOperator, DerivativeAxis, Expression, Function, Handle, Literal, MathFunction, Module,
    RelationalFunction, TypeInner, UnaryOperator,
};

/// Past this depth a subtree is written `…`.
const MAX_DEPTH: u32 = 12;

/// The function a trace entry ran in: `function`, or the entry point's
/// own when `None`.
pub fn function_of(
    module: &Module,
    entry_point: usize,
    function: Option<Handle<Function>>,
) -> Option<&Function> {
    match function {
        Some(h) => module.functions.try_get(h).ok(),
        None => module.entry_points.get(entry_point).map(|e| &e.function),
    }
}

/// The text of `expr` in `function` (from [`function_of`]), as GLSL would
/// spell it, with loads left implicit and the bridge's uniform blocks
/// hidden (`albedo`, not `_sl_u_albedo.albedo`).
pub fn expression_text(module: &Module, function: &Function, expr: Handle<Expression>) -> String {
    let mut out = String::new();
    write(module, function, expr, 0, &mut out);
    out
}

fn write(module: &Module, f: &Function, h: Handle<Expression>, depth: u32, out: &mut String) {
    let Ok(expr) = f.expressions.try_get(h) else {
        out.push('?');
        return;
    };
    if depth > MAX_DEPTH {
        out.push('…');
        return;
    }
    let sub = |h: Handle<Expression>, out: &mut String| write(module, f, h, depth + 1, out);
    let call = |name: &str, args: &[Handle<Expression>], out: &mut String| {
        out.push_str(name);
        out.push('(');
        for (i, a) in args.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            write(module, f, *a, depth + 1, out);
        }
        out.push(')');
    };
    match expr {
        Expression::Literal(l) => out.push_str(&literal(l)),
        Expression::Constant(c) => {
            let name = module
                .constants
                .try_get(*c)
                .ok()
                .and_then(|c| c.name.clone());
            out.push_str(name.as_deref().unwrap_or("const"));
        }
        Expression::ZeroValue(ty) => {
            out.push_str(&type_text(module, *ty));
            out.push_str("(0)");
        }
        Expression::Compose { ty, components } => call(&type_text(module, *ty), components, out),
        Expression::Access { base, index } => {
            sub(*base, out);
            out.push('[');
            sub(*index, out);
            out.push(']');
        }
        Expression::AccessIndex { base, index } => {
            access_index(module, f, *base, *index, depth, out)
        }
        Expression::Splat { size, value } => call(&format!("vec{}", *size as u8), &[*value], out),
        Expression::Swizzle {
            size,
            vector,
            pattern,
        } => {
            sub(*vector, out);
            out.push('.');
            for p in &pattern[..*size as usize] {
                out.push(['x', 'y', 'z', 'w'][*p as usize]);
            }
        }
        Expression::FunctionArgument(i) => {
            let name = f.arguments.get(*i as usize).and_then(|a| a.name.clone());
            out.push_str(&name.unwrap_or_else(|| format!("arg{i}")));
        }
        Expression::GlobalVariable(g) => {
            let name = module
                .global_variables
                .try_get(*g)
                .ok()
                .and_then(|g| g.name.clone());
            out.push_str(name.as_deref().unwrap_or("?"));
        }
        Expression::LocalVariable(l) => {
            let name = f
                .local_variables
                .try_get(*l)
                .ok()
                .and_then(|l| l.name.clone());
            out.push_str(name.as_deref().unwrap_or("?"));
        }
        Expression::Load { pointer } => sub(*pointer, out),
        Expression::ImageSample {
            image,
            coordinate,
            depth_ref,
            level,
            ..
        } => {
            let mut args = vec![*image, *coordinate];
            args.extend(*depth_ref);
            match level {
                naga::SampleLevel::Exact(l) => {
                    args.push(*l);
                    call("textureLod", &args, out)
                }
                naga::SampleLevel::Bias(b) => {
                    args.push(*b);
                    call("texture", &args, out)
                }
                naga::SampleLevel::Gradient { x, y } => {
                    args.extend([*x, *y]);
                    call("textureGrad", &args, out)
                }
                _ => call("texture", &args, out),
            }
        }
        Expression::ImageLoad {
            image, coordinate, ..
        } => call("texelFetch", &[*image, *coordinate], out),
        Expression::ImageQuery { image, .. } => call("textureSize", &[*image], out),
        Expression::Unary { op, expr } => {
            out.push(match op {
                UnaryOperator::Negate => '-',
                UnaryOperator::LogicalNot => '!',
                UnaryOperator::BitwiseNot => '~',
            });
            sub(*expr, out);
        }
        Expression::Binary { op, left, right } => {
            if depth > 0 {
                out.push('(');
            }
            sub(*left, out);
            out.push_str(binary(*op));
            sub(*right, out);
            if depth > 0 {
                out.push(')');
            }
        }
        Expression::Select {
            condition,
            accept,
            reject,
        } => {
            out.push('(');
            sub(*condition, out);
            out.push_str(" ? ");
            sub(*accept, out);
            out.push_str(" : ");
            sub(*reject, out);
            out.push(')');
        }
        Expression::Derivative { axis, expr, .. } => {
            let name = match axis {
                DerivativeAxis::X => "dFdx",
                DerivativeAxis::Y => "dFdy",
                DerivativeAxis::Width => "fwidth",
            };
            call(name, &[*expr], out)
        }
        Expression::Relational { fun, argument } => {
            let name = match fun {
                RelationalFunction::All => "all",
                RelationalFunction::Any => "any",
                RelationalFunction::IsNan => "isnan",
                RelationalFunction::IsInf => "isinf",
            };
            call(name, &[*argument], out)
        }
        Expression::Math {
            fun,
            arg,
            arg1,
            arg2,
            arg3,
        } => {
            let args: Vec<_> = [Some(*arg), *arg1, *arg2, *arg3]
                .into_iter()
                .flatten()
                .collect();
            call(&math_name(*fun), &args, out)
        }
        Expression::As { expr, target } => {
            let name = match target.kind {
                naga::ScalarKind::Sint => "int",
                naga::ScalarKind::Uint => "uint",
                naga::ScalarKind::Bool => "bool",
                _ => "float",
            };
            call(name, &[*expr], out)
        }
        Expression::Bitcast { expr, .. } => call("bitcast", &[*expr], out),
        Expression::CallResult(callee) => {
            let name = module
                .functions
                .try_get(*callee)
                .ok()
                .and_then(|c| c.name.clone());
            out.push_str(name.as_deref().unwrap_or("?"));
            out.push_str("(…)");
        }
        _ => out.push('?'),
    }
}

/// `.member`, `.x` or `[i]` after a base; a member of one of the bridge's
/// nameless uniform blocks is written alone.
fn access_index(
    module: &Module,
    f: &Function,
    base: Handle<Expression>,
    index: u32,
    depth: u32,
    out: &mut String,
) {
    let global_ty = match f.expressions.try_get(base) {
        Ok(Expression::GlobalVariable(g)) => module.global_variables.try_get(*g).ok(),
        _ => None,
    };
    if let Some(g) = global_ty
        && g.name.is_none()
        && let TypeInner::Struct { members, .. } = &module.types[g.ty].inner
    {
        let name = members.get(index as usize).and_then(|m| m.name.clone());
        out.push_str(name.as_deref().unwrap_or("?"));
        return;
    }
    write(module, f, base, depth + 1, out);
    // The base's type: a named variable's, else unknown (written `[i]`).
    let ty = match f.expressions.try_get(base) {
        Ok(Expression::GlobalVariable(g)) => module.global_variables.try_get(*g).ok().map(|g| g.ty),
        Ok(Expression::LocalVariable(l)) => f.local_variables.try_get(*l).ok().map(|l| l.ty),
        _ => None,
    };
    match ty.map(|t| &module.types[t].inner) {
        Some(TypeInner::Struct { members, .. }) => {
            out.push('.');
            let name = members.get(index as usize).and_then(|m| m.name.clone());
            out.push_str(name.as_deref().unwrap_or("?"));
        }
        Some(TypeInner::Vector { .. }) if index < 4 => {
            out.push('.');
            out.push(['x', 'y', 'z', 'w'][index as usize]);
        }
        _ => out.push_str(&format!("[{index}]")),
    }
}

fn literal(l: &Literal) -> String {
    match *l {
        Literal::F32(x) => {
            if x.fract() == 0.0 && x.abs() < 1e9 {
                format!("{x:.1}")
            } else {
                format!("{x}")
            }
        }
        Literal::I32(x) => x.to_string(),
        Literal::U32(x) => format!("{x}u"),
        Literal::Bool(b) => b.to_string(),
        other => format!("{other:?}"),
    }
}

fn binary(op: BinaryOperator) -> &'static str {
    use BinaryOperator as B;
    match op {
        B::Add => " + ",
        B::Subtract => " - ",
        B::Multiply => " * ",
        B::Divide => " / ",
        B::Modulo => " % ",
        B::Equal => " == ",
        B::NotEqual => " != ",
        B::Less => " < ",
        B::LessEqual => " <= ",
        B::Greater => " > ",
        B::GreaterEqual => " >= ",
        B::And => " & ",
        B::ExclusiveOr => " ^ ",
        B::InclusiveOr => " | ",
        B::LogicalAnd => " && ",
        B::LogicalOr => " || ",
        B::ShiftLeft => " << ",
        B::ShiftRight => " >> ",
    }
}

fn math_name(fun: MathFunction) -> String {
    use MathFunction as M;
    match fun {
        M::Atan2 => "atan",
        M::Round => "roundEven",
        M::Outer => "outerProduct",
        M::FaceForward => "faceforward",
        M::SmoothStep => "smoothstep",
        M::InverseSqrt => "inversesqrt",
        M::CountOneBits => "bitCount",
        M::ReverseBits => "bitfieldReverse",
        M::ExtractBits => "bitfieldExtract",
        M::InsertBits => "bitfieldInsert",
        M::FirstTrailingBit => "findLSB",
        M::FirstLeadingBit => "findMSB",
        other => return format!("{other:?}").to_lowercase(),
    }
    .to_string()
}

fn type_text(module: &Module, ty: Handle<naga::Type>) -> String {
    let t = &module.types[ty];
    if let Some(name) = &t.name {
        return name.clone();
    }
    let prefix = |s: naga::Scalar| match s.kind {
        naga::ScalarKind::Sint => "i",
        naga::ScalarKind::Uint => "u",
        naga::ScalarKind::Bool => "b",
        _ => "",
    };
    match &t.inner {
        TypeInner::Scalar(s) => match s.kind {
            naga::ScalarKind::Sint => "int".into(),
            naga::ScalarKind::Uint => "uint".into(),
            naga::ScalarKind::Bool => "bool".into(),
            _ => "float".into(),
        },
        TypeInner::Vector { size, scalar } => format!("{}vec{}", prefix(*scalar), *size as u8),
        TypeInner::Matrix { columns, rows, .. } if columns == rows => {
            format!("mat{}", *columns as u8)
        }
        TypeInner::Matrix { columns, rows, .. } => format!("mat{}x{}", *columns as u8, *rows as u8),
        TypeInner::Array { base, .. } => format!("{}[]", type_text(module, *base)),
        _ => "?".into(),
    }
}

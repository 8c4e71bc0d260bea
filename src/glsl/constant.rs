//! Constant values of GLSL initialisers, by GLSL's rules, read from the
//! syntax tree: `0.5`, `-1`, `true`, `vec3(1.0)`, `vec4(vec3(0.5), 1.0)`,
//! `mat3(2.0)`, `float[3](1.0, 2.0, 3.0)`.
//!
//! The checker evaluates each uniform's initialiser here as it walks the
//! tree (`check::Checked::uniforms`); reflection fits the value to the type
//! naga gives the uniform. One reading of the source, shared: there is no
//! second expression parser for initialisers.

use super::syntax::{BinOp, Callee, Expr, ExprKind, TypeKind, UnOp};
// The front end's one scalar kind.
pub use super::check::Scalar;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    Scalar,
    Vector(u32),
    /// Columns, rows.
    Matrix(u32, u32),
}

impl Shape {
    fn components(self) -> usize {
        match self {
            Shape::Scalar => 1,
            Shape::Vector(n) => n as usize,
            Shape::Matrix(c, r) => (c * r) as usize,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Type {
    pub scalar: Scalar,
    pub shape: Shape,
}

/// A GLSL scalar, vector or matrix type name.
pub fn type_of(name: &str) -> Option<Type> {
    let scalar_of = |p: &str| match p {
        "" | "d" => Some(Scalar::Float),
        "i" => Some(Scalar::Int),
        "u" => Some(Scalar::Uint),
        "b" => Some(Scalar::Bool),
        _ => None,
    };
    let dim = |s: &str| match s {
        "2" => Some(2),
        "3" => Some(3),
        "4" => Some(4),
        _ => None,
    };
    let (scalar, shape) = match name {
        "float" | "double" => (Scalar::Float, Shape::Scalar),
        "int" => (Scalar::Int, Shape::Scalar),
        "uint" => (Scalar::Uint, Shape::Scalar),
        "bool" => (Scalar::Bool, Shape::Scalar),
        _ => {
            if let Some(at) = name.find("vec") {
                (
                    scalar_of(&name[..at])?,
                    Shape::Vector(dim(&name[at + 3..])?),
                )
            } else {
                let rest = name.strip_prefix("d").unwrap_or(name);
                let dims = rest.strip_prefix("mat")?;
                let shape = match dims.split_once('x') {
                    Some((c, r)) => Shape::Matrix(dim(c)?, dim(r)?),
                    None => {
                        let n = dim(dims)?;
                        Shape::Matrix(n, n)
                    }
                };
                (Scalar::Float, shape)
            }
        }
    };
    Some(Type { scalar, shape })
}

/// A constant value: one typed value, or an array of them.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    One {
        ty: Type,
        components: Vec<f64>,
    },
    Array {
        element: Type,
        elements: Vec<Vec<f64>>,
    },
}

/// The components of `value` as the initialiser of a uniform of type
/// `glsl_type` (with `array_len`), and the array length it implies.
/// `None` when they do not fit; `array_len == Some(0)` means unknown.
pub fn fit(
    value: &Value,
    glsl_type: &str,
    array_len: Option<u32>,
) -> Option<(Vec<f64>, Option<u32>)> {
    let target = type_of(glsl_type)?;
    match (value, array_len) {
        (Value::One { ty, components }, None) => {
            let out = convert_to(*ty, target, components)?;
            Some((out, None))
        }
        (Value::Array { element, elements }, Some(n)) => {
            if n != 0 && elements.len() != n as usize {
                return None;
            }
            let mut out = Vec::new();
            for e in elements {
                out.extend(convert_to(*element, target, e)?);
            }
            Some((out, Some(elements.len() as u32)))
        }
        _ => None,
    }
}

/// An implicit conversion, as GLSL 330 allows in an initialiser.
fn convert_to(from: Type, to: Type, components: &[f64]) -> Option<Vec<f64>> {
    if from.shape != to.shape {
        return None;
    }
    let allowed = from.scalar == to.scalar
        || matches!(
            (from.scalar, to.scalar),
            (Scalar::Int, Scalar::Uint | Scalar::Float) | (Scalar::Uint, Scalar::Float)
        );
    if !allowed {
        return None;
    }
    components.iter().map(|&c| cast(c, to.scalar)).collect()
}

/// An explicit conversion, as constructors make.
fn cast(c: f64, to: Scalar) -> Option<f64> {
    Some(match to {
        Scalar::Float => c,
        Scalar::Int => {
            let t = c.trunc();
            if t < i32::MIN as f64 || t > i32::MAX as f64 {
                return None;
            }
            t
        }
        Scalar::Uint => {
            let t = c.trunc();
            if t < 0.0 || t > u32::MAX as f64 {
                return None;
            }
            t
        }
        Scalar::Bool => {
            if c != 0.0 {
                1.0
            } else {
                0.0
            }
        }
    })
}

fn negate(v: Value) -> Option<Value> {
    match v {
        Value::One { ty, components } if ty.scalar != Scalar::Bool => {
            let components = components
                .into_iter()
                .map(|c| if c == 0.0 { 0.0 } else { -c })
                .collect();
            Some(Value::One { ty, components })
        }
        _ => None,
    }
}

/// A constructor call `ty(args)`, by GLSL's rules.
fn construct(ty: Type, args: &[Value]) -> Option<Value> {
    let mut parts: Vec<(Type, &[f64])> = Vec::new();
    for a in args {
        match a {
            Value::One { ty, components } => parts.push((*ty, components)),
            Value::Array { .. } => return None,
        }
    }
    let components = constructor_components(ty.shape, &parts)?
        .into_iter()
        .map(|c| cast(c, ty.scalar))
        .collect::<Option<Vec<_>>>()?;
    Some(Value::One { ty, components })
}

fn constructor_components(shape: Shape, parts: &[(Type, &[f64])]) -> Option<Vec<f64>> {
    let want = shape.components();
    let cells = |cols: u32, rows: u32| (0..cols).flat_map(move |i| (0..rows).map(move |j| (i, j)));
    match (shape, parts) {
        // One scalar: the scalar, a splat, or a diagonal.
        (_, [(from, c)]) if from.shape == Shape::Scalar => Some(match shape {
            Shape::Scalar | Shape::Vector(_) => vec![c[0]; want],
            Shape::Matrix(cols, rows) => cells(cols, rows)
                .map(|(i, j)| if i == j { c[0] } else { 0.0 })
                .collect(),
        }),
        // The first component of anything.
        (Shape::Scalar, [(_, c)]) => Some(vec![c[0]]),
        (Shape::Scalar, _) => None,
        // A matrix from a matrix: the overlap, the rest from the identity.
        (
            Shape::Matrix(cols, rows),
            [
                (
                    Type {
                        shape: Shape::Matrix(fc, fr),
                        ..
                    },
                    c,
                ),
            ],
        ) => Some(
            cells(cols, rows)
                .map(|(i, j)| {
                    if i < *fc && j < *fr {
                        c[(i * fr + j) as usize]
                    } else if i == j {
                        1.0
                    } else {
                        0.0
                    }
                })
                .collect(),
        ),
        // A matrix among other arguments is an error.
        (Shape::Matrix(..), _)
            if parts.len() > 1 && parts.iter().any(|p| matches!(p.0.shape, Shape::Matrix(..))) =>
        {
            None
        }
        _ => by_components(parts, want),
    }
}

/// Components taken in order; every argument must give at least one.
fn by_components(parts: &[(Type, &[f64])], want: usize) -> Option<Vec<f64>> {
    let mut out = Vec::new();
    for (_, c) in parts {
        if out.len() >= want {
            return None;
        }
        out.extend_from_slice(c);
    }
    if out.len() < want {
        return None;
    }
    out.truncate(want);
    Some(out)
}

/// The value of a constant expression made of literals and constructors;
/// `None` for anything else (names, operators, calls of functions).
pub fn evaluate(e: &Expr) -> Option<Value> {
    let one = |scalar, v| Value::One {
        ty: Type {
            scalar,
            shape: Shape::Scalar,
        },
        components: vec![v],
    };
    match &e.kind {
        ExprKind::Int(v) => Some(one(Scalar::Int, i32::try_from(*v).ok()? as f64)),
        ExprKind::Uint(v) => Some(one(Scalar::Uint, u32::try_from(*v).ok()? as f64)),
        ExprKind::Float(v) => Some(one(Scalar::Float, (*v).filter(|v| v.is_finite())?)),
        ExprKind::Bool(b) => Some(one(Scalar::Bool, if *b { 1.0 } else { 0.0 })),
        ExprKind::Unary(UnOp::Plus, inner) => evaluate(inner),
        ExprKind::Unary(UnOp::Neg, inner) => negate(evaluate(inner)?),
        ExprKind::Call {
            callee: Callee::Name(name, _),
            args,
        } => {
            let ty = type_of(name)?;
            let args = args.iter().map(evaluate).collect::<Option<Vec<_>>>()?;
            construct(ty, &args)
        }
        ExprKind::Call {
            callee: Callee::Array(spec),
            args,
        } => {
            let TypeKind::Named(name) = &spec.kind else {
                return None;
            };
            let element = type_of(name)?;
            let size = match spec.array.as_slice() {
                [one] => match &one.size {
                    None => None,
                    Some(Expr {
                        kind: ExprKind::Int(n) | ExprKind::Uint(n),
                        ..
                    }) => Some(*n),
                    Some(_) => return None,
                },
                _ => return None,
            };
            let args = args.iter().map(evaluate).collect::<Option<Vec<_>>>()?;
            if size.is_some_and(|n| n as usize != args.len()) || args.is_empty() {
                return None;
            }
            let elements = args
                .iter()
                .map(|a| match a {
                    Value::One { ty, components } => convert_to(*ty, element, components),
                    Value::Array { .. } => None,
                })
                .collect::<Option<Vec<_>>>()?;
            Some(Value::Array { element, elements })
        }
        _ => None,
    }
}

/// What [`integer`] asks its caller about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Named<'a> {
    /// A constant's value (`const int N = 4;`, a GL limit).
    Constant(&'a str),
    /// `name.length()`: an array's declared size.
    LengthOf(&'a str),
}

/// The value of an integer constant expression (an array size, a `const
/// int`'s initialiser): literals, names and array lengths `lookup` knows,
/// `+ - * /` and parentheses. `None` for anything else, or on overflow or
/// division by zero.
pub fn integer(e: &Expr, lookup: &dyn Fn(Named) -> Option<u64>) -> Option<u64> {
    match &e.kind {
        ExprKind::Int(v) | ExprKind::Uint(v) => Some(*v),
        ExprKind::Ident(name) => lookup(Named::Constant(name)),
        ExprKind::Length(array) => match &array.kind {
            ExprKind::Ident(name) => lookup(Named::LengthOf(name)),
            _ => None,
        },
        ExprKind::Binary(op, a, b) => {
            let (a, b) = (integer(a, lookup)?, integer(b, lookup)?);
            match op {
                BinOp::Add => a.checked_add(b),
                BinOp::Sub => a.checked_sub(b),
                BinOp::Mul => a.checked_mul(b),
                BinOp::Div => a.checked_div(b),
                _ => None,
            }
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::glsl::preprocess::preprocess;
    use crate::glsl::syntax::{self, External};
    use crate::glsl::token::tokenize;

    /// `text` as the initialiser of a uniform of type `ty` (`len` elements).
    fn init(text: &str, ty: &str, len: Option<u32>) -> Option<Vec<f64>> {
        let src = format!("uniform float u = {text};");
        let pp = preprocess(&src, &tokenize(&src), &[]).ok()?;
        let unit = syntax::parse(&pp).ok()?;
        let Some(External::Declaration(d)) = unit.items.first() else {
            return None;
        };
        let value = evaluate(d.declarators[0].init.as_ref()?)?;
        fit(&value, ty, len).map(|f| f.0)
    }
    #[test]
    fn initialisers_by_glsl_rules() {
        assert_eq!(init("0.5", "float", None), Some(vec![0.5]));
        assert_eq!(init("- 0.5", "float", None), Some(vec![-0.5]));
        assert_eq!(init("( 2.5e1 )", "float", None), Some(vec![25.0]));
        assert_eq!(init("1.5f", "float", None), Some(vec![1.5]));
        assert_eq!(init("3", "float", None), Some(vec![3.0]));
        assert_eq!(init("010", "int", None), Some(vec![8.0]));
        assert_eq!(init("0xFFu", "uint", None), Some(vec![255.0]));
        assert_eq!(init("true", "bool", None), Some(vec![1.0]));
        assert_eq!(init("false", "bool", None), Some(vec![0.0]));
        assert_eq!(init("vec3 ( 1.0 )", "vec3", None), Some(vec![1.0; 3]));
        assert_eq!(
            init("vec4(vec3(0.5), 1)", "vec4", None),
            Some(vec![0.5, 0.5, 0.5, 1.0])
        );
        assert_eq!(
            init("vec2(vec4(1, 2, 3, 4))", "vec2", None),
            Some(vec![1.0, 2.0])
        );
        assert_eq!(init("-vec2(1, -2)", "vec2", None), Some(vec![-1.0, 2.0]));
        assert_eq!(
            init("ivec2(1.7, -2.7)", "ivec2", None),
            Some(vec![1.0, -2.0])
        );
        assert_eq!(
            init("bvec3(0, 2.5, false)", "bvec3", None),
            Some(vec![0.0, 1.0, 0.0])
        );
        assert_eq!(init("float(vec2(7, 8))", "float", None), Some(vec![7.0]));
        assert_eq!(
            init("mat2(2.0)", "mat2", None),
            Some(vec![2.0, 0.0, 0.0, 2.0])
        );
        assert_eq!(
            init("mat3x2(1, 2, 3, 4, 5, 6)", "mat3x2", None),
            Some(vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
        );
        assert_eq!(
            init("mat2(vec2(1, 2), vec2(3, 4))", "mat2", None),
            Some(vec![1.0, 2.0, 3.0, 4.0])
        );
        // A matrix from a bigger and a smaller one.
        assert_eq!(
            init("mat2(mat3(1, 2, 3, 4, 5, 6, 7, 8, 9))", "mat2", None),
            Some(vec![1.0, 2.0, 4.0, 5.0])
        );
        assert_eq!(
            init("mat3(mat2(5))", "mat3", None),
            Some(vec![5.0, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 1.0])
        );
        assert_eq!(
            init("vec2[2](vec2(1), vec2(2, 3))", "vec2", Some(2)),
            Some(vec![1.0, 1.0, 2.0, 3.0])
        );
        assert_eq!(
            init("int[](1, 2, 3)", "int", Some(0)),
            Some(vec![1.0, 2.0, 3.0])
        );
    }

    #[test]
    fn initialisers_that_are_not_constant_literals() {
        for (text, ty, len) in [
            ("k", "float", None),
            ("vec3(k)", "vec3", None),
            ("0.5 * 2.0", "float", None),
            ("sin(1.0)", "float", None),
            ("Light(vec3(1), 1.0)", "Light", None),
            // Wrong shape or count for the uniform.
            ("0.5", "vec3", None),
            ("vec2(1.0)", "vec3", None),
            ("vec3(1.0, 2.0)", "vec3", None),
            ("vec2(1, 2, 3)", "vec2", None),
            ("vec2(vec2(1), 3)", "vec2", None),
            ("mat2(mat2(1), 1.0)", "mat2", None),
            ("float[2](1.0, 2.0)", "float", Some(3)),
            ("float[3](1.0, 2.0)", "float", Some(2)),
            ("1.0", "float", Some(1)),
            // No implicit conversion from float to int or from numbers to bool.
            ("1.5", "int", None),
            ("1", "bool", None),
            ("-1", "uint", None),
            ("uint(-1.0)", "uint", None),
            ("-true", "bool", None),
            // Not literals.
            ("1.0.0", "float", None),
            ("08", "int", None),
            ("vec3(1.0", "vec3", None),
            ("vec3(1.0) )", "vec3", None),
            ("vec3(,)", "vec3", None),
            ("@", "float", None),
        ] {
            assert_eq!(init(text, ty, len), None, "{text} as {ty} {len:?}");
        }
    }
}

//! Operators and built-in functions on [`Value`]s, with GLSL's semantics
//! in f32 (formulas as the GLSL 4.60 specification writes them, chapter 8),
//! integer arithmetic wrapping as GLSL 3.30 says it does.
//!
//! Where GLSL leaves a result undefined, the function either stops
//! ([`Fault::Undefined`]: no value a GPU gives can be predicted, such as
//! an integer division by zero) or computes what the specification's
//! formula gives and says so in `notes` (a NaN from `pow(-2.0, 2.0)`,
//! which is what `exp2(y * log2(x))` on every GPU we know gives).

use naga::{BinaryOperator, MathFunction, RelationalFunction, ScalarKind, UnaryOperator};

use super::value::{Matrix, Scalar, Value, Vector};

/// Why an operation gave no value.
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// Outside what the probe models.
    NotModelled(String),
    /// GLSL leaves the result undefined and no GPU's answer can be predicted.
    Undefined(String),
    /// A loop or call budget ran out.
    Limit(String),
}

pub type Outcome = Result<Value, Fault>;

/// Soft undefined behaviour met while computing a value, in GLSL words.
pub type Notes = Vec<String>;

fn not_modelled(what: impl Into<String>) -> Fault {
    Fault::NotModelled(what.into())
}

fn shape_mismatch(what: &str) -> Fault {
    not_modelled(format!(
        "operands of {what} of shapes the probe does not combine"
    ))
}

/// Applies `f` to each component of a scalar or vector.
fn map1(v: &Value, f: &mut dyn FnMut(Scalar) -> Result<Scalar, Fault>) -> Outcome {
    match v {
        Value::Scalar(s) => Ok(Value::Scalar(f(*s)?)),
        Value::Vector(vec) => {
            let out: Vec<Scalar> = vec
                .components()
                .iter()
                .map(|&s| f(s))
                .collect::<Result<_, _>>()?;
            Ok(Value::Vector(
                Vector::new(&out).ok_or_else(|| shape_mismatch("a function"))?,
            ))
        }
        Value::Matrix(m) => {
            let mut out = *m;
            for c in 0..m.cols() {
                for r in 0..m.rows() {
                    match f(Scalar::F32(m.m[c][r]))? {
                        Scalar::F32(x) => out.m[c][r] = x,
                        _ => return Err(shape_mismatch("a matrix function")),
                    }
                }
            }
            Ok(Value::Matrix(out))
        }
        _ => Err(shape_mismatch("a function")),
    }
}

/// Component-wise over several operands; a scalar operand is used for
/// every component (GLSL's `clamp(vec3, float, float)` and naga's
/// vector-by-scalar products).
fn map_n(args: &[&Value], f: &mut dyn FnMut(&[Scalar]) -> Result<Scalar, Fault>) -> Outcome {
    let mut len = None;
    let mut matrix = None;
    for a in args {
        match a {
            Value::Scalar(_) => {}
            Value::Vector(v) => match len {
                None => len = Some(v.len()),
                Some(n) if n == v.len() => {}
                Some(_) => return Err(shape_mismatch("a component-wise operation")),
            },
            Value::Matrix(m) => match matrix {
                None => matrix = Some(*m),
                Some(o) if o.columns == m.columns && o.rows == m.rows => {}
                Some(_) => return Err(shape_mismatch("a component-wise operation")),
            },
            _ => return Err(shape_mismatch("a component-wise operation")),
        }
    }
    if let Some(m) = matrix {
        if len.is_some() {
            return Err(shape_mismatch("a component-wise operation"));
        }
        let mut out = m;
        let mut parts = vec![Scalar::F32(0.0); args.len()];
        for c in 0..m.cols() {
            for r in 0..m.rows() {
                for (k, a) in args.iter().enumerate() {
                    parts[k] = match a {
                        Value::Matrix(x) => Scalar::F32(x.m[c][r]),
                        Value::Scalar(s) => *s,
                        _ => unreachable!("checked above"),
                    };
                }
                match f(&parts)? {
                    Scalar::F32(x) => out.m[c][r] = x,
                    _ => return Err(shape_mismatch("a matrix operation")),
                }
            }
        }
        return Ok(Value::Matrix(out));
    }
    let component = |a: &Value, i: usize| match a {
        Value::Scalar(s) => *s,
        Value::Vector(v) => v.components()[i],
        _ => unreachable!("checked above"),
    };
    let mut parts = vec![Scalar::F32(0.0); args.len()];
    match len {
        None => {
            for (k, a) in args.iter().enumerate() {
                parts[k] = component(a, 0);
            }
            Ok(Value::Scalar(f(&parts)?))
        }
        Some(n) => {
            let mut out = Vec::with_capacity(n);
            for i in 0..n {
                for (k, a) in args.iter().enumerate() {
                    parts[k] = component(a, i);
                }
                out.push(f(&parts)?);
            }
            Vector::new(&out)
                .map(Value::Vector)
                .ok_or_else(|| shape_mismatch("a component-wise operation"))
        }
    }
}

/// Component-wise over float operands only.
fn map_f32(args: &[&Value], f: &mut dyn FnMut(&[f32]) -> f32) -> Outcome {
    let mut xs = [0.0f32; 4];
    map_n(args, &mut |parts| {
        for (k, p) in parts.iter().enumerate() {
            xs[k] = p
                .as_f32()
                .ok_or_else(|| not_modelled("this function on non-float operands"))?;
        }
        Ok(Scalar::F32(f(&xs[..parts.len()])))
    })
}

fn floats(v: &Value) -> Result<Vec<f32>, Fault> {
    match v {
        Value::Scalar(_) | Value::Vector(_) => v
            .to_f32s()
            .ok_or_else(|| not_modelled("a geometric function on non-float operands")),
        _ => Err(shape_mismatch("a geometric function")),
    }
}

fn dot(a: &[f32], b: &[f32]) -> f32 {
    // In order, unfused: what a GPU's dot product does within an ULP.
    a.iter().zip(b).fold(0.0, |acc, (x, y)| acc + x * y)
}

pub fn unary(op: UnaryOperator, v: &Value) -> Outcome {
    map1(v, &mut |s| {
        Ok(match (op, s) {
            (UnaryOperator::Negate, Scalar::F32(x)) => Scalar::F32(-x),
            (UnaryOperator::Negate, Scalar::I32(x)) => Scalar::I32(x.wrapping_neg()),
            (UnaryOperator::Negate, Scalar::U32(x)) => Scalar::U32(x.wrapping_neg()),
            (UnaryOperator::LogicalNot, Scalar::Bool(b)) => Scalar::Bool(!b),
            (UnaryOperator::BitwiseNot, Scalar::I32(x)) => Scalar::I32(!x),
            (UnaryOperator::BitwiseNot, Scalar::U32(x)) => Scalar::U32(!x),
            (UnaryOperator::BitwiseNot, Scalar::Bool(b)) => Scalar::Bool(!b),
            _ => return Err(not_modelled(format!("{op:?} on {s:?}"))),
        })
    })
}

/// A binary operator: naga's rules (same types, plus the products of
/// matrices, vectors and scalars).
pub fn binary(op: BinaryOperator, a: &Value, b: &Value, notes: &mut Notes) -> Outcome {
    use BinaryOperator as B;
    if op == B::Multiply {
        match (a, b) {
            (Value::Matrix(x), Value::Matrix(y)) => return matrix_product(x, y),
            (Value::Matrix(m), Value::Vector(v)) => return matrix_times_vector(m, v),
            (Value::Vector(v), Value::Matrix(m)) => return vector_times_matrix(v, m),
            _ => {}
        }
    }
    map_n(&[a, b], &mut |p| scalar_binary(op, p[0], p[1], notes))
}

fn scalar_binary(
    op: BinaryOperator,
    a: Scalar,
    b: Scalar,
    notes: &mut Notes,
) -> Result<Scalar, Fault> {
    use BinaryOperator as B;
    use Scalar::{Bool, F32, I32, U32};
    let compare = |o: std::cmp::Ordering| -> Option<bool> {
        use std::cmp::Ordering::*;
        Some(match op {
            B::Equal => o == Equal,
            B::NotEqual => o != Equal,
            B::Less => o == Less,
            B::LessEqual => o != Greater,
            B::Greater => o == Greater,
            B::GreaterEqual => o != Less,
            _ => return None,
        })
    };
    Ok(match (a, b) {
        (F32(x), F32(y)) => match op {
            B::Add => F32(x + y),
            B::Subtract => F32(x - y),
            B::Multiply => F32(x * y),
            B::Divide => F32(x / y),
            // naga's float `%` (WGSL's, SPIR-V's OpFRem): truncated. GLSL's
            // `mod` reaches the IR as `x - y * floor(x / y)` instead.
            B::Modulo => F32(x - y * (x / y).trunc()),
            _ => {
                // IEEE comparisons: every one with a NaN is false but `!=`.
                let r = match x.partial_cmp(&y) {
                    Some(o) => compare(o),
                    None => Some(op == B::NotEqual),
                };
                Bool(r.ok_or_else(|| not_modelled(format!("{op:?} on floats")))?)
            }
        },
        (I32(x), I32(y)) => match op {
            B::Add => I32(x.wrapping_add(y)),
            B::Subtract => I32(x.wrapping_sub(y)),
            B::Multiply => I32(x.wrapping_mul(y)),
            B::Divide | B::Modulo if y == 0 => {
                return Err(Fault::Undefined("an integer division by zero".into()));
            }
            B::Divide => {
                if x == i32::MIN && y == -1 {
                    notes.push("an integer division that overflows".into());
                }
                I32(x.wrapping_div(y))
            }
            B::Modulo => {
                if x < 0 || y < 0 {
                    notes.push(
                        "`%` with a negative operand (its sign is undefined in GLSL 3.30)".into(),
                    );
                }
                I32(x.wrapping_rem(y))
            }
            B::And => I32(x & y),
            B::InclusiveOr => I32(x | y),
            B::ExclusiveOr => I32(x ^ y),
            B::ShiftLeft | B::ShiftRight => return shift(op, a, i64::from(y)),
            _ => Bool(compare(x.cmp(&y)).ok_or_else(|| not_modelled(format!("{op:?} on ints")))?),
        },
        (U32(x), U32(y)) => match op {
            B::Add => U32(x.wrapping_add(y)),
            B::Subtract => U32(x.wrapping_sub(y)),
            B::Multiply => U32(x.wrapping_mul(y)),
            B::Divide | B::Modulo if y == 0 => {
                return Err(Fault::Undefined("an integer division by zero".into()));
            }
            B::Divide => U32(x / y),
            B::Modulo => U32(x % y),
            B::And => U32(x & y),
            B::InclusiveOr => U32(x | y),
            B::ExclusiveOr => U32(x ^ y),
            B::ShiftLeft | B::ShiftRight => return shift(op, a, i64::from(y)),
            _ => Bool(compare(x.cmp(&y)).ok_or_else(|| not_modelled(format!("{op:?} on uints")))?),
        },
        (I32(_) | U32(_), I32(_) | U32(_)) if matches!(op, B::ShiftLeft | B::ShiftRight) => {
            return shift(op, a, b.as_index().unwrap_or(0));
        }
        (Bool(x), Bool(y)) => match op {
            B::LogicalAnd | B::And => Bool(x && y),
            B::LogicalOr | B::InclusiveOr => Bool(x || y),
            B::ExclusiveOr | B::NotEqual => Bool(x != y),
            B::Equal => Bool(x == y),
            _ => return Err(not_modelled(format!("{op:?} on bools"))),
        },
        _ => return Err(not_modelled(format!("{op:?} on {a:?} and {b:?}"))),
    })
}

fn shift(op: BinaryOperator, a: Scalar, by: i64) -> Result<Scalar, Fault> {
    if !(0..32).contains(&by) {
        return Err(Fault::Undefined(format!(
            "a shift by {by} (GLSL leaves shifts outside 0..31 undefined)"
        )));
    }
    let by = by as u32;
    Ok(match (op, a) {
        (BinaryOperator::ShiftLeft, Scalar::I32(x)) => Scalar::I32(x.wrapping_shl(by)),
        (BinaryOperator::ShiftLeft, Scalar::U32(x)) => Scalar::U32(x.wrapping_shl(by)),
        // Arithmetic for signed values, logical for unsigned, as GLSL says.
        (BinaryOperator::ShiftRight, Scalar::I32(x)) => Scalar::I32(x >> by),
        (BinaryOperator::ShiftRight, Scalar::U32(x)) => Scalar::U32(x >> by),
        _ => return Err(not_modelled("a shift of a non-integer")),
    })
}

fn matrix_product(a: &Matrix, b: &Matrix) -> Outcome {
    if a.cols() != b.rows() {
        return Err(shape_mismatch("a matrix product"));
    }
    let mut out =
        Matrix::new(b.cols(), a.rows()).ok_or_else(|| shape_mismatch("a matrix product"))?;
    for c in 0..b.cols() {
        for r in 0..a.rows() {
            let mut acc = 0.0f32;
            for k in 0..a.cols() {
                acc += a.m[k][r] * b.m[c][k];
            }
            out.m[c][r] = acc;
        }
    }
    Ok(Value::Matrix(out))
}

fn matrix_times_vector(m: &Matrix, v: &Vector) -> Outcome {
    let x = floats(&Value::Vector(*v))?;
    if x.len() != m.cols() {
        return Err(shape_mismatch("a matrix-vector product"));
    }
    let out: Vec<f32> = (0..m.rows())
        .map(|r| (0..m.cols()).fold(0.0f32, |acc, c| acc + m.m[c][r] * x[c]))
        .collect();
    Ok(Value::floats(&out))
}

fn vector_times_matrix(v: &Vector, m: &Matrix) -> Outcome {
    let x = floats(&Value::Vector(*v))?;
    if x.len() != m.rows() {
        return Err(shape_mismatch("a vector-matrix product"));
    }
    let out: Vec<f32> = (0..m.cols())
        .map(|c| dot(&x, &m.m[c][..m.rows()]))
        .collect();
    Ok(Value::floats(&out))
}

pub fn relational(fun: RelationalFunction, v: &Value) -> Outcome {
    match fun {
        RelationalFunction::All | RelationalFunction::Any => {
            let bools: Vec<bool> = v
                .scalars()
                .ok_or_else(|| shape_mismatch("all/any"))?
                .iter()
                .map(|s| {
                    s.as_bool()
                        .ok_or_else(|| not_modelled("all/any of non-bools"))
                })
                .collect::<Result<_, _>>()?;
            Ok(Value::from(if fun == RelationalFunction::All {
                bools.iter().all(|&b| b)
            } else {
                bools.iter().any(|&b| b)
            }))
        }
        RelationalFunction::IsNan | RelationalFunction::IsInf => map1(v, &mut |s| {
            let x = s
                .as_f32()
                .ok_or_else(|| not_modelled("isnan/isinf of a non-float"))?;
            Ok(Scalar::Bool(if fun == RelationalFunction::IsNan {
                x.is_nan()
            } else {
                x.is_infinite()
            }))
        }),
    }
}

/// GLSL's `pow`: `exp2(y * log2(x))`, undefined for x < 0 and for x = 0
/// with y ≤ 0; the GPU's NaN there, with a note.
fn pow(x: f32, y: f32, notes: &mut Notes) -> f32 {
    if x < 0.0 || (x == 0.0 && y <= 0.0) {
        notes.push(format!("pow({x}, {y}) is undefined in GLSL"));
        return f32::NAN;
    }
    x.powf(y)
}

/// One built-in function. `args` are the evaluated `arg`, `arg1`.. of the
/// IR's `Math` expression.
pub fn math(fun: MathFunction, args: &[Value], notes: &mut Notes) -> Outcome {
    use MathFunction as M;
    let arg = |i: usize| -> Result<&Value, Fault> {
        args.get(i)
            .ok_or_else(|| not_modelled(format!("{fun:?} with {} arguments", args.len())))
    };
    let a = arg(0)?;
    let f1 = |f: fn(f32) -> f32| map_f32(&[a], &mut |x| f(x[0]));
    match fun {
        M::Abs => map1(a, &mut |s| {
            Ok(match s {
                Scalar::F32(x) => Scalar::F32(x.abs()),
                Scalar::I32(x) => Scalar::I32(x.wrapping_abs()),
                Scalar::U32(x) => Scalar::U32(x),
                Scalar::Bool(_) => return Err(not_modelled("abs of a bool")),
            })
        }),
        M::Min | M::Max => {
            let b = arg(1)?;
            map_n(&[a, b], &mut |p| min_max(fun == M::Min, p[0], p[1]))
        }
        M::Clamp => {
            let (lo, hi) = (arg(1)?, arg(2)?);
            let mut undefined = false;
            let v = map_n(&[a, lo, hi], &mut |p| {
                if scalar_binary(BinaryOperator::Greater, p[1], p[2], &mut Vec::new())?
                    == Scalar::Bool(true)
                {
                    undefined = true;
                }
                min_max(true, min_max(false, p[0], p[1])?, p[2])
            })?;
            if undefined {
                notes.push("clamp with minVal > maxVal is undefined in GLSL".into());
            }
            Ok(v)
        }
        // max then min, as GPUs clamp: a NaN comes out 0 (`f32::clamp` keeps it).
        #[allow(clippy::manual_clamp)]
        M::Saturate => map_f32(&[a], &mut |x| x[0].max(0.0).min(1.0)),
        M::Cos => f1(f32::cos),
        M::Cosh => f1(f32::cosh),
        M::Sin => f1(f32::sin),
        M::Sinh => f1(f32::sinh),
        M::Tan => f1(f32::tan),
        M::Tanh => f1(f32::tanh),
        M::Acos => f1(f32::acos),
        M::Asin => f1(f32::asin),
        M::Atan => f1(f32::atan),
        M::Atan2 => {
            let b = arg(1)?;
            let mut undefined = false;
            let v = map_f32(&[a, b], &mut |p| {
                undefined |= p[0] == 0.0 && p[1] == 0.0;
                p[0].atan2(p[1])
            })?;
            if undefined {
                notes.push("atan(0, 0) is undefined in GLSL".into());
            }
            Ok(v)
        }
        M::Asinh => f1(f32::asinh),
        M::Acosh => f1(f32::acosh),
        M::Atanh => f1(f32::atanh),
        M::Radians => f1(|x| x * (std::f32::consts::PI / 180.0)),
        M::Degrees => f1(|x| x * (180.0 / std::f32::consts::PI)),
        M::Ceil => f1(f32::ceil),
        M::Floor => f1(f32::floor),
        // naga's `Round` is round-half-to-even (GLSL's `roundEven`; GLSL's
        // `round` may do either, and GPUs round to even).
        M::Round => f1(f32::round_ties_even),
        M::Fract => f1(|x| x - x.floor()),
        M::Trunc => f1(f32::trunc),
        M::Modf => {
            let whole = f1(f32::trunc)?;
            let fract = map_f32(&[a], &mut |x| x[0] - x[0].trunc())?;
            Ok(Value::Composite(vec![fract, whole]))
        }
        M::Frexp => Err(not_modelled("frexp")),
        M::Ldexp => {
            let e = arg(1)?;
            map_n(&[a, e], &mut |p| match (p[0], p[1]) {
                (Scalar::F32(x), Scalar::I32(n)) => Ok(Scalar::F32(x * 2f32.powi(n))),
                _ => Err(not_modelled("ldexp of these types")),
            })
        }
        M::Exp => f1(f32::exp),
        M::Exp2 => f1(f32::exp2),
        M::Log => f1(f32::ln),
        M::Log2 => f1(f32::log2),
        M::Pow => {
            let b = arg(1)?;
            map_f32(&[a, b], &mut |p| pow(p[0], p[1], notes))
        }
        M::Dot => {
            let (x, y) = (floats(a)?, floats(arg(1)?)?);
            if x.len() != y.len() {
                return Err(shape_mismatch("dot"));
            }
            Ok(Value::from(dot(&x, &y)))
        }
        M::Outer => {
            let (c, r) = (floats(a)?, floats(arg(1)?)?);
            let mut m =
                Matrix::new(r.len(), c.len()).ok_or_else(|| shape_mismatch("outerProduct"))?;
            for (j, y) in r.iter().enumerate() {
                for (i, x) in c.iter().enumerate() {
                    m.m[j][i] = x * y;
                }
            }
            Ok(Value::Matrix(m))
        }
        M::Cross => {
            let (x, y) = (floats(a)?, floats(arg(1)?)?);
            if x.len() != 3 || y.len() != 3 {
                return Err(shape_mismatch("cross"));
            }
            Ok(Value::floats(&[
                x[1] * y[2] - y[1] * x[2],
                x[2] * y[0] - y[2] * x[0],
                x[0] * y[1] - y[0] * x[1],
            ]))
        }
        M::Distance => {
            let (x, y) = (floats(a)?, floats(arg(1)?)?);
            if x.len() != y.len() {
                return Err(shape_mismatch("distance"));
            }
            let d: Vec<f32> = x.iter().zip(&y).map(|(p, q)| p - q).collect();
            Ok(Value::from(dot(&d, &d).sqrt()))
        }
        M::Length => {
            let x = floats(a)?;
            Ok(Value::from(dot(&x, &x).sqrt()))
        }
        M::Normalize => {
            // x * inversesqrt(dot(x, x)), as GPUs compute it: a zero vector
            // gives NaN (0 * inf), which GLSL leaves undefined.
            let x = floats(a)?;
            let d = dot(&x, &x);
            if d == 0.0 {
                notes.push("normalize of a zero vector is undefined in GLSL".into());
            }
            let k = 1.0 / d.sqrt();
            let out: Vec<f32> = x.iter().map(|c| c * k).collect();
            Ok(Value::floats(&out))
        }
        M::FaceForward => {
            let (n, i, nref) = (floats(a)?, floats(arg(1)?)?, floats(arg(2)?)?);
            let flip = dot(&nref, &i) >= 0.0;
            let out: Vec<f32> = n.iter().map(|c| if flip { -c } else { *c }).collect();
            Ok(Value::floats(&out))
        }
        M::Reflect => {
            let (i, n) = (floats(a)?, floats(arg(1)?)?);
            if i.len() != n.len() {
                return Err(shape_mismatch("reflect"));
            }
            let k = 2.0 * dot(&n, &i);
            let out: Vec<f32> = i.iter().zip(&n).map(|(x, y)| x - k * y).collect();
            Ok(Value::floats(&out))
        }
        M::Refract => {
            let (i, n) = (floats(a)?, floats(arg(1)?)?);
            let eta = arg(2)?
                .as_scalar()
                .and_then(Scalar::as_f32)
                .ok_or_else(|| shape_mismatch("refract"))?;
            if i.len() != n.len() {
                return Err(shape_mismatch("refract"));
            }
            let d = dot(&n, &i);
            let k = 1.0 - eta * eta * (1.0 - d * d);
            let out: Vec<f32> = if k < 0.0 {
                vec![0.0; i.len()]
            } else {
                let s = eta * d + k.sqrt();
                i.iter().zip(&n).map(|(x, y)| eta * x - s * y).collect()
            };
            Ok(Value::floats(&out))
        }
        M::Sign => map1(a, &mut |s| {
            Ok(match s {
                Scalar::F32(x) => Scalar::F32(if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    // ±0 stays itself; NaN stays NaN.
                    x
                }),
                Scalar::I32(x) => Scalar::I32(x.signum()),
                _ => return Err(not_modelled("sign of this type")),
            })
        }),
        M::Fma => map_f32(&[a, arg(1)?, arg(2)?], &mut |p| p[0].mul_add(p[1], p[2])),
        M::Mix => {
            // The specification's x·(1−a) + y·a.
            map_f32(&[a, arg(1)?, arg(2)?], &mut |p| {
                p[0] * (1.0 - p[2]) + p[1] * p[2]
            })
        }
        M::Step => map_f32(&[a, arg(1)?], &mut |p| if p[1] < p[0] { 0.0 } else { 1.0 }),
        M::SmoothStep => {
            let mut undefined = false;
            let v = map_f32(&[a, arg(1)?, arg(2)?], &mut |p| {
                let (e0, e1, x) = (p[0], p[1], p[2]);
                undefined |= e0 >= e1;
                #[allow(clippy::manual_clamp)]
                let t = ((x - e0) / (e1 - e0)).max(0.0).min(1.0);
                t * t * (3.0 - 2.0 * t)
            })?;
            if undefined {
                notes.push("smoothstep with edge0 >= edge1 is undefined in GLSL".into());
            }
            Ok(v)
        }
        M::Sqrt => f1(f32::sqrt),
        M::InverseSqrt => f1(|x| 1.0 / x.sqrt()),
        M::Transpose => match a {
            Value::Matrix(m) => {
                let mut t =
                    Matrix::new(m.rows(), m.cols()).ok_or_else(|| shape_mismatch("transpose"))?;
                for c in 0..m.cols() {
                    for r in 0..m.rows() {
                        t.m[r][c] = m.m[c][r];
                    }
                }
                Ok(Value::Matrix(t))
            }
            _ => Err(shape_mismatch("transpose")),
        },
        M::Determinant => match a {
            Value::Matrix(m) if m.cols() == m.rows() => Ok(Value::from(determinant(m))),
            _ => Err(shape_mismatch("determinant")),
        },
        M::Inverse => match a {
            Value::Matrix(m) if m.cols() == m.rows() => {
                let det = determinant(m);
                if det == 0.0 {
                    notes.push("inverse of a singular matrix is undefined in GLSL".into());
                }
                Ok(Value::Matrix(inverse(m, det)))
            }
            _ => Err(shape_mismatch("inverse")),
        },
        M::CountOneBits => int_map(a, |x| x.count_ones()),
        M::ReverseBits => int_map(a, u32::reverse_bits),
        M::FirstTrailingBit => int_map(a, |x| if x == 0 { u32::MAX } else { x.trailing_zeros() }),
        M::FirstLeadingBit => map1(a, &mut |s| {
            Ok(match s {
                Scalar::U32(x) => Scalar::U32(if x == 0 {
                    u32::MAX
                } else {
                    31 - x.leading_zeros()
                }),
                // findMSB of a signed value: the highest bit unlike the sign bit.
                Scalar::I32(x) => {
                    let y = if x < 0 { !x } else { x } as u32;
                    Scalar::I32(if y == 0 {
                        -1
                    } else {
                        31 - y.leading_zeros() as i32
                    })
                }
                _ => return Err(not_modelled("findMSB of a non-integer")),
            })
        }),
        M::CountTrailingZeros => int_map(a, |x| x.trailing_zeros()),
        M::CountLeadingZeros => int_map(a, |x| x.leading_zeros()),
        M::ExtractBits => {
            let (offset, count) = (scalar_u32(arg(1)?)?, scalar_u32(arg(2)?)?);
            if offset.saturating_add(count) > 32 {
                return Err(Fault::Undefined("bitfieldExtract past bit 31".into()));
            }
            map1(a, &mut |s| {
                if count == 0 {
                    return Ok(match s {
                        Scalar::I32(_) => Scalar::I32(0),
                        _ => Scalar::U32(0),
                    });
                }
                Ok(match s {
                    Scalar::U32(x) => Scalar::U32((x >> offset) & (u32::MAX >> (32 - count))),
                    Scalar::I32(x) => Scalar::I32((x << (32 - offset - count)) >> (32 - count)),
                    _ => return Err(not_modelled("bitfieldExtract of a non-integer")),
                })
            })
        }
        M::InsertBits => {
            let insert = arg(1)?;
            let (offset, count) = (scalar_u32(arg(2)?)?, scalar_u32(arg(3)?)?);
            if offset.saturating_add(count) > 32 {
                return Err(Fault::Undefined("bitfieldInsert past bit 31".into()));
            }
            let mask = if count == 0 {
                0
            } else {
                (u32::MAX >> (32 - count)) << offset
            };
            map_n(&[a, insert], &mut |p| {
                Ok(match (p[0], p[1]) {
                    (Scalar::U32(x), Scalar::U32(y)) => {
                        Scalar::U32((x & !mask) | ((y << offset) & mask))
                    }
                    (Scalar::I32(x), Scalar::I32(y)) => {
                        let (x, y) = (x as u32, y as u32);
                        Scalar::I32(((x & !mask) | ((y << offset) & mask)) as i32)
                    }
                    _ => return Err(not_modelled("bitfieldInsert of these types")),
                })
            })
        }
        M::QuantizeToF16 => Err(not_modelled("quantizeToF16")),
        other => Err(not_modelled(format!("the built-in {other:?}"))),
    }
}

fn scalar_u32(v: &Value) -> Result<u32, Fault> {
    v.as_scalar()
        .and_then(Scalar::as_index)
        .and_then(|i| u32::try_from(i).ok())
        .ok_or_else(|| Fault::Undefined("a negative bit offset or count".into()))
}

/// A bit function of u32 components, its result in the operand's type.
fn int_map(v: &Value, f: fn(u32) -> u32) -> Outcome {
    map1(v, &mut |s| match s {
        Scalar::U32(x) => Ok(Scalar::U32(f(x))),
        Scalar::I32(x) => Ok(Scalar::I32(f(x as u32) as i32)),
        _ => Err(not_modelled("a bit function of a non-integer")),
    })
}

fn min_max(min: bool, a: Scalar, b: Scalar) -> Result<Scalar, Fault> {
    Ok(match (a, b) {
        // f32::min/max return the other operand for one NaN, as IEEE's
        // minNum/maxNum and GPUs do (GLSL leaves it undefined).
        (Scalar::F32(x), Scalar::F32(y)) => Scalar::F32(if min { x.min(y) } else { x.max(y) }),
        (Scalar::I32(x), Scalar::I32(y)) => Scalar::I32(if min { x.min(y) } else { x.max(y) }),
        (Scalar::U32(x), Scalar::U32(y)) => Scalar::U32(if min { x.min(y) } else { x.max(y) }),
        _ => return Err(not_modelled("min/max of these types")),
    })
}

fn minor(m: &Matrix, skip_c: usize, skip_r: usize) -> Matrix {
    let n = m.cols();
    let mut out = Matrix::new(n - 1, n - 1).unwrap_or(*m);
    for (cc, c) in (0..n).filter(|&c| c != skip_c).enumerate() {
        for (rr, r) in (0..n).filter(|&r| r != skip_r).enumerate() {
            out.m[cc][rr] = m.m[c][r];
        }
    }
    out
}

fn determinant(m: &Matrix) -> f32 {
    let a = &m.m;
    match m.cols() {
        2 => a[0][0] * a[1][1] - a[1][0] * a[0][1],
        3 => {
            a[0][0] * (a[1][1] * a[2][2] - a[2][1] * a[1][2])
                - a[1][0] * (a[0][1] * a[2][2] - a[2][1] * a[0][2])
                + a[2][0] * (a[0][1] * a[1][2] - a[1][1] * a[0][2])
        }
        _ => (0..m.cols())
            .map(|c| {
                let sign = if c % 2 == 0 { 1.0 } else { -1.0 };
                sign * a[c][0] * determinant(&minor(m, c, 0))
            })
            .sum(),
    }
}

/// The adjugate over the determinant (GPUs' inverse is a polyfill of the
/// same cofactor formula).
fn inverse(m: &Matrix, det: f32) -> Matrix {
    let n = m.cols();
    let mut out = *m;
    if n == 2 {
        let a = &m.m;
        out.m[0][0] = a[1][1] / det;
        out.m[0][1] = -a[0][1] / det;
        out.m[1][0] = -a[1][0] / det;
        out.m[1][1] = a[0][0] / det;
        return out;
    }
    for c in 0..n {
        for r in 0..n {
            let sign = if (c + r) % 2 == 0 { 1.0 } else { -1.0 };
            // inverse[c][r] = cofactor(r, c) / det (the transpose of the cofactors).
            out.m[c][r] = sign * determinant(&minor(m, r, c)) / det;
        }
    }
    out
}

/// GLSL's conversions (`float(i)`, `int(f)`, `bool(x)`, `uint(i)`).
pub fn convert(v: &Value, target: naga::Scalar, notes: &mut Notes) -> Outcome {
    let mut undefined = None;
    let out = map1(v, &mut |s| {
        Ok(match (s, target.kind) {
            (Scalar::F32(x), ScalarKind::Float) => Scalar::F32(x),
            (Scalar::F32(x), ScalarKind::Sint) => {
                if !(x > -2_147_483_904.0 && x < 2_147_483_648.0) {
                    undefined = Some(format!("int({x}) is undefined in GLSL"));
                }
                Scalar::I32(x as i32)
            }
            (Scalar::F32(x), ScalarKind::Uint) => {
                if !(x > -1.0 && x < 4_294_967_296.0) {
                    undefined = Some(format!("uint({x}) is undefined in GLSL"));
                }
                Scalar::U32(x as u32)
            }
            (Scalar::F32(x), ScalarKind::Bool) => Scalar::Bool(x != 0.0),
            (Scalar::I32(x), ScalarKind::Float) => Scalar::F32(x as f32),
            (Scalar::I32(x), ScalarKind::Sint) => Scalar::I32(x),
            // GLSL keeps the bits between int and uint.
            (Scalar::I32(x), ScalarKind::Uint) => Scalar::U32(x as u32),
            (Scalar::I32(x), ScalarKind::Bool) => Scalar::Bool(x != 0),
            (Scalar::U32(x), ScalarKind::Float) => Scalar::F32(x as f32),
            (Scalar::U32(x), ScalarKind::Sint) => Scalar::I32(x as i32),
            (Scalar::U32(x), ScalarKind::Uint) => Scalar::U32(x),
            (Scalar::U32(x), ScalarKind::Bool) => Scalar::Bool(x != 0),
            (Scalar::Bool(b), ScalarKind::Float) => Scalar::F32(if b { 1.0 } else { 0.0 }),
            (Scalar::Bool(b), ScalarKind::Sint) => Scalar::I32(i32::from(b)),
            (Scalar::Bool(b), ScalarKind::Uint) => Scalar::U32(u32::from(b)),
            (Scalar::Bool(b), ScalarKind::Bool) => Scalar::Bool(b),
            _ => return Err(not_modelled(format!("a conversion to {target:?}"))),
        })
    })?;
    notes.extend(undefined);
    Ok(out)
}

/// `floatBitsToInt` and friends: the same 32 bits read as another type.
pub fn bitcast(v: &Value, target: naga::Scalar) -> Outcome {
    map1(v, &mut |s| {
        let bits = match s {
            Scalar::F32(x) => x.to_bits(),
            Scalar::I32(x) => x as u32,
            Scalar::U32(x) => x,
            Scalar::Bool(_) => return Err(not_modelled("a bitcast of a bool")),
        };
        Ok(match target.kind {
            ScalarKind::Float => Scalar::F32(f32::from_bits(bits)),
            ScalarKind::Sint => Scalar::I32(bits as i32),
            ScalarKind::Uint => Scalar::U32(bits),
            _ => return Err(not_modelled("a bitcast to this type")),
        })
    })
}

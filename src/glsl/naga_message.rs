//! naga's validation errors in GLSL words, built from the typed error values.
//!
//! naga's own `Display` names arena handles (`[6]`), Rust debug types
//! (`Vector { size: Tri, … }`) and a trail of the enclosing items. A user
//! needs the reason with GLSL types. The known variants are rewritten from
//! their fields; any other keeps naga's innermost reason with the handles
//! taken out.

use naga::valid::{
    CallError, ComposeError, EntryPointError, ExpressionError, FunctionError, LocalVariableError,
    ValidationError,
};
use naga::{Module, TypeInner};

/// The reason for a validation error, in GLSL words.
pub fn describe(error: &ValidationError, module: &Module) -> String {
    match error {
        ValidationError::Function { source, .. } => function(source, module),
        ValidationError::EntryPoint {
            source: EntryPointError::Function(source),
            ..
        } => function(source, module),
        other => innermost(other),
    }
}

fn function(error: &FunctionError, module: &Module) -> String {
    match error {
        FunctionError::Expression { source, .. } => expression(source, module),
        FunctionError::LocalVariable {
            name,
            source: LocalVariableError::InitializerType,
            ..
        } => {
            format!("the initializer of '{name}' does not have the type '{name}' is declared with")
        }
        FunctionError::InvalidStorePointer(_) => {
            "this cannot be assigned to: it is not a variable the shader may write".into()
        }
        FunctionError::InvalidStoreTypes { .. } => {
            "the value assigned does not have the type of the variable it is assigned to".into()
        }
        FunctionError::InvalidReturnType { expected_ty, .. } => match expected_ty {
            Some(ty) => format!(
                "the value returned is not a '{}', the function's return type",
                glsl_type(&module.types[*ty].inner, module)
            ),
            None => "a function returning void cannot return a value".into(),
        },
        FunctionError::InvalidIfType(_) => "the condition of 'if' must be a 'bool'".into(),
        FunctionError::InvalidSwitchType(_) => {
            "the selector of 'switch' must be an 'int' or a 'uint'".into()
        }
        FunctionError::InvalidCall { error, .. } => match error {
            CallError::ArgumentCount { required, seen } => {
                format!("the function takes {required} arguments, not {seen}")
            }
            CallError::ArgumentType {
                index, required, ..
            } => format!(
                "argument {} must be a '{}'",
                index + 1,
                glsl_type(&module.types[*required].inner, module)
            ),
            CallError::Argument { source, .. } => expression(source, module),
            other => innermost(other),
        },
        other => innermost(other),
    }
}

fn expression(error: &ExpressionError, module: &Module) -> String {
    match error {
        ExpressionError::InvalidBinaryOperandTypes {
            op,
            lhs_type,
            rhs_type,
            ..
        } => format!(
            "'{}' cannot take '{}' and '{}'",
            binary_symbol(*op),
            glsl_type(lhs_type, module),
            glsl_type(rhs_type, module)
        ),
        ExpressionError::InvalidUnaryOperandType(op, _) => {
            let symbol = match op {
                naga::UnaryOperator::Negate => "-",
                naga::UnaryOperator::LogicalNot => "!",
                naga::UnaryOperator::BitwiseNot => "~",
            };
            format!("'{symbol}' cannot take this operand's type")
        }
        ExpressionError::InvalidSwizzleComponent(component, size) => {
            let c = match component {
                naga::SwizzleComponent::X => 'x',
                naga::SwizzleComponent::Y => 'y',
                naga::SwizzleComponent::Z => 'z',
                naga::SwizzleComponent::W => 'w',
            };
            format!(
                "swizzle component '{c}' is past the end of a vector of {} components",
                *size as u8
            )
        }
        ExpressionError::Compose(ComposeError::ComponentCount { given, expected }) => {
            format!("the constructor needs {expected} components, got {given}")
        }
        ExpressionError::Compose(ComposeError::ComponentType { index }) => {
            format!(
                "argument {} of the constructor has the wrong type",
                index + 1
            )
        }
        ExpressionError::Compose(ComposeError::Type(ty)) => format!(
            "a '{}' cannot be constructed this way",
            glsl_type(&module.types[*ty].inner, module)
        ),
        ExpressionError::SelectValuesTypeMismatch { accept, reject } => format!(
            "the two sides of '?:' have different types, '{}' and '{}'",
            glsl_type(accept, module),
            glsl_type(reject, module)
        ),
        ExpressionError::SelectConditionNotABool { actual } => format!(
            "the condition of '?:' must be a 'bool', not '{}'",
            glsl_type(actual, module)
        ),
        ExpressionError::InvalidIndexType(_) => "an index must be an 'int' or a 'uint'".into(),
        ExpressionError::IndexOutOfBounds(_, index) => format!("index {index} is out of bounds"),
        ExpressionError::NegativeIndex(_) => "an index cannot be negative".into(),
        other => innermost(other),
    }
}

/// naga's innermost reason, with arena handles (`[6]`) taken out.
fn innermost(error: &dyn std::error::Error) -> String {
    let mut e = error;
    while let Some(inner) = e.source() {
        e = inner;
    }
    let text = e.to_string();
    let mut out = String::with_capacity(text.len());
    let mut rest = text.as_str();
    while let Some(open) = rest.find('[') {
        let after = &rest[open + 1..];
        let digits = after.bytes().take_while(u8::is_ascii_digit).count();
        if digits > 0 && after.as_bytes().get(digits) == Some(&b']') {
            out.push_str(rest[..open].trim_end());
            rest = &after[digits + 1..];
        } else {
            out.push_str(&rest[..=open]);
            rest = after;
        }
    }
    out.push_str(rest);
    out
}

fn binary_symbol(op: naga::BinaryOperator) -> &'static str {
    use naga::BinaryOperator as B;
    match op {
        B::Add => "+",
        B::Subtract => "-",
        B::Multiply => "*",
        B::Divide => "/",
        B::Modulo => "%",
        B::Equal => "==",
        B::NotEqual => "!=",
        B::Less => "<",
        B::LessEqual => "<=",
        B::Greater => ">",
        B::GreaterEqual => ">=",
        B::And => "&",
        B::ExclusiveOr => "^",
        B::InclusiveOr => "|",
        B::LogicalAnd => "&&",
        B::LogicalOr => "||",
        B::ShiftLeft => "<<",
        B::ShiftRight => ">>",
    }
}

/// A naga type as GLSL spells it.
pub fn glsl_type(inner: &TypeInner, module: &Module) -> String {
    let scalar = |s: &naga::Scalar| match (s.kind, s.width) {
        (naga::ScalarKind::Float, 8) => ("double", "d"),
        (naga::ScalarKind::Float, _) => ("float", ""),
        (naga::ScalarKind::Sint, _) => ("int", "i"),
        (naga::ScalarKind::Uint, _) => ("uint", "u"),
        (naga::ScalarKind::Bool, _) => ("bool", "b"),
        _ => ("scalar", ""),
    };
    match inner {
        TypeInner::Scalar(s) => scalar(s).0.into(),
        TypeInner::Vector { size, scalar: s } => format!("{}vec{}", scalar(s).1, *size as u8),
        TypeInner::Matrix { columns, rows, .. } if columns == rows => {
            format!("mat{}", *columns as u8)
        }
        TypeInner::Matrix { columns, rows, .. } => {
            format!("mat{}x{}", *columns as u8, *rows as u8)
        }
        TypeInner::Array { base, size, .. } => {
            let base = glsl_type(&module.types[*base].inner, module);
            match size {
                naga::ArraySize::Constant(n) => format!("{base}[{n}]"),
                _ => format!("{base}[]"),
            }
        }
        TypeInner::Pointer { base, .. } => glsl_type(&module.types[*base].inner, module),
        TypeInner::ValuePointer {
            size: Some(size),
            scalar: s,
            ..
        } => format!("{}vec{}", scalar(s).1, *size as u8),
        TypeInner::ValuePointer { scalar: s, .. } => scalar(s).0.into(),
        TypeInner::Struct { .. } => module
            .types
            .iter()
            .find(|(_, t)| t.inner == *inner)
            .and_then(|(_, t)| t.name.clone())
            .unwrap_or_else(|| "struct".into()),
        TypeInner::Image { .. } => "texture".into(),
        TypeInner::Sampler { .. } => "sampler".into(),
        _ => "value".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_are_taken_out_of_the_fallback() {
        #[derive(Debug, thiserror::Error)]
        #[error("Loading of [12] can't be done")]
        struct E;
        assert_eq!(innermost(&E), "Loading of can't be done");
    }
}

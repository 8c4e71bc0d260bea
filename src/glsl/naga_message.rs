//! naga's validation errors in GLSL words, built from the typed error values.
//!
//! naga's own `Display` names arena handles (`[6]`), Rust debug types
//! (`Vector { size: Tri, … }`) and a trail of the enclosing items. A user
//! needs the reason with GLSL types. The known variants are rewritten from
//! their fields; any other keeps naga's innermost reason with the handles
//! taken out.

use naga::front::glsl::{ErrorKind, ExpectedToken, TokenValue};
use naga::proc::ConstantEvaluatorError;
use naga::valid::{
    CallError, ComposeError, EntryPointError, ExpressionError, FunctionError, GlobalVariableError,
    LocalVariableError, TypeFlags, ValidationError,
};
use naga::{Module, TypeInner};

/// What a naga error means for the verdict, read from its typed value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Class {
    /// naga's parser wanted a `;`.
    MissingSemicolon,
    /// A constant expression whose value GLSL leaves undefined (division by
    /// zero, inf or NaN, a math function outside its domain, overflow):
    /// valid GLSL, not ill-formed.
    UndefinedConstant,
    /// `==`/`!=` on a struct or an array: valid GLSL that naga cannot type.
    AggregateComparison,
    /// A uniform block's layout naga models differently from GL's std140
    /// (a `mat2` member, a struct's padding): GL 3.3 has no explicit offsets,
    /// so this is never the user's mistake.
    BlockLayout,
    /// naga panicked (a bug of naga's, caught): it judged nothing.
    Panic,
    Other,
}

/// A parse error of naga's GLSL front end in GLSL words, and its class.
/// `found` is the text at the error's span.
pub fn parse_error(kind: &ErrorKind, found: &str) -> (Class, String) {
    let found = found.trim();
    let text = match kind {
        ErrorKind::InvalidToken(_, expected) => {
            let wanted: Vec<String> = expected.iter().map(expected_token).collect();
            let class = if expected
                .iter()
                .any(|e| matches!(e, ExpectedToken::Token(TokenValue::Semicolon)))
            {
                Class::MissingSemicolon
            } else {
                Class::Other
            };
            let found = if found.is_empty() {
                "the end of the line".to_string()
            } else {
                format!("`{found}`")
            };
            return (
                class,
                format!("expected {}, found {found}", wanted.join(" or ")),
            );
        }
        ErrorKind::EndOfFile => "unexpected end of file".into(),
        ErrorKind::UnknownVariable(name) => format!("unknown identifier '{name}'"),
        ErrorKind::UnknownType(name) => format!("unknown type '{name}'"),
        ErrorKind::UnknownField(name) => format!("unknown field '{name}'"),
        ErrorKind::UnknownLayoutQualifier(name) => format!("unknown layout qualifier '{name}'"),
        ErrorKind::VariableAlreadyDeclared(name) => {
            format!("'{name}' is already declared in this scope")
        }
        ErrorKind::NotImplemented(what) => format!("naga does not implement {what}"),
        ErrorKind::UnsupportedMatrixWithTwoRowsInStd140 { columns } => {
            return (
                Class::BlockLayout,
                format!("naga cannot lay out a mat{columns}x2 in a std140 uniform block"),
            );
        }
        ErrorKind::SemanticError(message) => return semantic(message),
        ErrorKind::PreprocessorError(e) => preprocessor(&format!("{e:?}")),
        other => innermost(other),
    };
    (Class::Other, text)
}

/// naga 31's front end reports its semantic errors as text only
/// (`ErrorKind::SemanticError(String)`); these are compared with the
/// renderings of naga's own typed values where it has them.
fn semantic(message: &str) -> (Class, String) {
    if is_undefined_constant(message) {
        return (Class::UndefinedConstant, message.to_string());
    }
    // The typifier's `IncompatibleOperands` reaches the front end as Debug text.
    if message.contains("IncompatibleOperands(\"Equal(")
        || message.contains("IncompatibleOperands(\"NotEqual(")
    {
        return (Class::AggregateComparison, message.to_string());
    }
    if let Some(name) = message
        .strip_prefix("Unknown function '")
        .and_then(|r| r.strip_suffix('\''))
    {
        let text = if super::builtins::is_known_name(name) {
            format!("no overload of the built-in `{name}` takes these arguments")
        } else {
            format!("unknown function `{name}`, or no overload of it takes these arguments")
        };
        return (Class::Other, text);
    }
    (Class::Other, without_debug_values(message))
}

/// naga's text with any Rust debug value (`HirExpr { kind: …, meta: … }`)
/// replaced by "this expression": some of its semantic errors embed one.
fn without_debug_values(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(open) = rest.find(" {") {
        // The debug value starts at the type name before ` {`.
        let name_start = rest[..open]
            .rfind(|c: char| !c.is_ascii_alphanumeric() && c != '_')
            .map_or(0, |i| i + 1);
        let is_type_name = rest[name_start..open].starts_with(|c: char| c.is_ascii_uppercase());
        let mut depth = 0usize;
        let mut end = None;
        for (i, c) in rest[open + 1..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = Some(open + 1 + i + 1);
                        break;
                    }
                }
                _ => {}
            }
        }
        match (is_type_name, end) {
            (true, Some(end)) => {
                out.push_str(&rest[..name_start]);
                out.push_str("this expression");
                rest = &rest[end..];
            }
            _ => {
                out.push_str(&rest[..open + 2]);
                rest = &rest[open + 2..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// Whether `message` renders one of naga's constant-evaluation errors for a
/// value GLSL leaves undefined.
fn is_undefined_constant(message: &str) -> bool {
    use naga::valid::LiteralError;
    let exact = [
        ConstantEvaluatorError::DivisionByZero,
        ConstantEvaluatorError::RemainderByZero,
        ConstantEvaluatorError::ShiftedMoreThan32Bits,
        ConstantEvaluatorError::InvalidClamp,
        ConstantEvaluatorError::Literal(LiteralError::NaN),
        ConstantEvaluatorError::Literal(LiteralError::Infinity),
    ];
    if exact.iter().any(|e| e.to_string() == message) {
        return true;
    }
    // Variants that name the function or operation: compare around it.
    let with_name = [
        ConstantEvaluatorError::InvalidMathArgValue("\u{0}".into()),
        ConstantEvaluatorError::Overflow("\u{0}".into()),
    ];
    with_name.iter().any(|e| {
        let rendered = e.to_string();
        let (before, after) = rendered.split_once('\u{0}').unwrap_or((&rendered, ""));
        message.len() > before.len() + after.len()
            && message.starts_with(before)
            && message.ends_with(after)
    })
}

/// pp-rs's error names (naga does not re-export the type) as sentences.
fn preprocessor(name: &str) -> String {
    match name {
        "ErrorDirective" => "#error directive reached".into(),
        "EndifOutsideOfBlock" => "#endif without a matching #if".into(),
        "UnfinishedBlock" => "#if without a matching #endif".into(),
        "TooManyDefineArguments" => "a macro is called with too many arguments".into(),
        "TooFewDefineArguments" => "a macro is called with too few arguments".into(),
        "UnexpectedHash" => "unexpected `#`".into(),
        "IntegerOverflow" => "an integer in a preprocessor line is too large".into(),
        "FloatParsingError" => "a malformed number in a preprocessor line".into(),
        "UnexpectedCharacter" => "a character the preprocessor does not read".into(),
        "UnexpectedNewLine" => "a preprocessor line ends too early".into(),
        "UnexpectedEndOfInput" => "the source ends inside a preprocessor construct".into(),
        "DuplicateParameter" => "a macro names the same parameter twice".into(),
        "UnknownDirective" => "unknown preprocessor directive".into(),
        "DefineRedefined" => "a macro is defined again with another body".into(),
        "ElifOutsideOfBlock" => "#elif without a matching #if".into(),
        "ElseOutsideOfBlock" => "#else without a matching #if".into(),
        "ElifAfterElse" => "#elif after #else".into(),
        "MoreThanOneElse" => "a second #else for one #if".into(),
        "LineOverflow" => "a #line number is too large".into(),
        "NotSupported16BitLiteral" | "NotSupported64BitLiteral" => {
            "a 16- or 64-bit literal, which GLSL 1.30–3.30 does not have".into()
        }
        "MacroNotDefined" => "an undefined macro in a preprocessor expression".into(),
        "RecursionLimitReached" => "macros expand into themselves too deeply".into(),
        // naga's preprocessor says so for an overflowing division too.
        "DivisionByZero" => {
            "division by zero, or one that overflows (`INT_MIN / -1`), in an #if expression".into()
        }
        "RemainderByZero" => {
            "remainder by zero, or one that overflows, in an #if expression".into()
        }
        other if other.starts_with("UnexpectedToken") => {
            "an unexpected token in a preprocessor line".into()
        }
        other => format!("preprocessor: {other}"),
    }
}

fn expected_token(e: &ExpectedToken) -> String {
    match e {
        ExpectedToken::Token(t) => match token_text(t) {
            Some(text) => format!("`{text}`"),
            None => "a keyword".into(),
        },
        ExpectedToken::TypeName => "a type".into(),
        ExpectedToken::Identifier => "a name".into(),
        ExpectedToken::IntLiteral => "an integer".into(),
        ExpectedToken::FloatLiteral => "a float".into(),
        ExpectedToken::BoolLiteral => "`true` or `false`".into(),
        ExpectedToken::Eof => "the end of the file".into(),
    }
}

fn token_text(t: &TokenValue) -> Option<&'static str> {
    use TokenValue as T;
    Some(match t {
        T::Semicolon => ";",
        T::Comma => ",",
        T::Colon => ":",
        T::Dot => ".",
        T::LeftBrace => "{",
        T::RightBrace => "}",
        T::LeftParen => "(",
        T::RightParen => ")",
        T::LeftBracket => "[",
        T::RightBracket => "]",
        T::LeftAngle => "<",
        T::RightAngle => ">",
        T::Assign => "=",
        T::Plus => "+",
        T::Dash => "-",
        T::Star => "*",
        T::Slash => "/",
        T::Percent => "%",
        T::Bang => "!",
        T::Tilde => "~",
        T::Question => "?",
        T::Layout => "layout",
        T::In => "in",
        T::Out => "out",
        T::Uniform => "uniform",
        T::Const => "const",
        T::Struct => "struct",
        T::Void => "void",
        T::Return => "return",
        T::While => "while",
        _ => return None,
    })
}

/// What a validation error means for the verdict.
pub fn validation_class(error: &ValidationError) -> Class {
    match error {
        ValidationError::GlobalVariable {
            source: naga::valid::GlobalVariableError::Alignment(..),
            ..
        } => Class::BlockLayout,
        _ => Class::Other,
    }
}

/// The reason for a validation error, in GLSL words.
pub fn describe(error: &ValidationError, module: &Module) -> String {
    match error {
        ValidationError::Function { source, .. } => function(source, module),
        ValidationError::EntryPoint {
            source: EntryPointError::Function(source),
            ..
        } => function(source, module),
        ValidationError::GlobalVariable { name, source, .. } => match source {
            GlobalVariableError::MissingTypeFlags { required, seen }
                if required.contains(TypeFlags::CONSTRUCTIBLE)
                    && !seen.contains(TypeFlags::CONSTRUCTIBLE) =>
            {
                format!("'{name}' needs a type of known size here (an array without a size?)")
            }
            GlobalVariableError::MissingTypeFlags { .. }
            | GlobalVariableError::InvalidType(_)
            | GlobalVariableError::InvalidUsage(_) => {
                format!("'{name}' has a type that its storage qualifier cannot hold")
            }
            other => innermost(other),
        },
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
        FunctionError::LocalVariable {
            name,
            source: LocalVariableError::InvalidType(_),
            ..
        } => format!("the local '{name}' needs a type of known size (an array without a size?)"),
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
    without_debug_values(&without_debug_tuples(&out))
}

/// naga's text with any Rust tuple value (`TypeFlags(DATA | COPY)`,
/// `Capabilities(FLOAT64)`) replaced by "this value".
fn without_debug_tuples(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(open) = rest.find('(') {
        let name_start = rest[..open]
            .rfind(|c: char| !c.is_ascii_alphanumeric() && c != '_')
            .map_or(0, |i| i + 1);
        let is_type_name = rest[name_start..open].starts_with(|c: char| c.is_ascii_uppercase());
        let mut depth = 0usize;
        let close = rest[open..].char_indices().find_map(|(i, c)| {
            match c {
                '(' => depth += 1,
                ')' => depth -= 1,
                _ => {}
            }
            (depth == 0).then_some(open + i + 1)
        });
        match (is_type_name, close) {
            (true, Some(close)) => {
                out.push_str(&rest[..name_start]);
                out.push_str("this value");
                rest = &rest[close..];
            }
            _ => {
                out.push_str(&rest[..=open]);
                rest = &rest[open + 1..];
            }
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
    fn debug_values_are_taken_out_of_semantic_errors() {
        let m = "HirExpr { kind: Call(FunctionCall { kind: TypeConstructor([0]), args: [[0]] }), meta: Span { start: 480, end: 499 } } cannot be in the left hand side";
        assert_eq!(
            semantic(m).1,
            "this expression cannot be in the left hand side"
        );
        assert_eq!(semantic("Unknown variable: x").1, "Unknown variable: x");
    }

    #[test]
    fn handles_are_taken_out_of_the_fallback() {
        #[derive(Debug, thiserror::Error)]
        #[error("Loading of [12] can't be done")]
        struct E;
        assert_eq!(innermost(&E), "Loading of can't be done");
    }

    #[test]
    fn debug_tuples_are_taken_out_of_the_fallback() {
        #[derive(Debug, thiserror::Error)]
        #[error(
            "Type flags TypeFlags(DATA | COPY) do not meet the required TypeFlags(Outer(INNER)) (see f(x))"
        )]
        struct E;
        assert_eq!(
            innermost(&E),
            "Type flags this value do not meet the required this value (see f(x))"
        );
    }
}

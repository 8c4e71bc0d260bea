//! The typed checker: GLSL 1.30–3.30 types on the syntax tree, and the first
//! real mistake reported at the expression that is wrong, in GLSL words.
//!
//! naga types the bridged GLSL 450 too, but it reports a wrong initializer at
//! the later use, an overload mismatch as an unknown function, and its types
//! as Rust debug text. The checker runs first, on the user's own tokens, and
//! says `cannot initialize 'vec2 n' with a value of type 'vec3'` on the line
//! of the mistake, with the nearest names for a typo.
//!
//! It is deliberately partial: every type it cannot work out is
//! [`Ty::Unknown`], which satisfies every rule, so the checker is silent
//! rather than wrong. naga and the driver stay the judges of the rest.

use naga::FastHashMap as HashMap;
use std::fmt;

use super::bridge::Bridged;
use super::builtins::{self, Builtin};
use super::constant;
use super::edit::Edit;
use super::preprocess::PpToken;
use super::source::Expanded;
use super::syntax;
use super::syntax::{
    ArraySize, BinOp, Callee, Declaration, Expr, ExprKind, External, Function, Qualifiers, Span,
    Stmt, Tok, TypeKind, TypeSpec, UnOp, Unit,
};
use super::validate::user_location;
use crate::diag::{Diagnostic, Location, Origin};
use crate::stage::Stage;

/// A scalar kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scalar {
    Float,
    Int,
    Uint,
    Bool,
}

impl Scalar {
    fn prefix(self) -> &'static str {
        match self {
            Scalar::Float => "",
            Scalar::Int => "i",
            Scalar::Uint => "u",
            Scalar::Bool => "b",
        }
    }

    fn name(self) -> &'static str {
        match self {
            Scalar::Float => "float",
            Scalar::Int => "int",
            Scalar::Uint => "uint",
            Scalar::Bool => "bool",
        }
    }
}

/// A GLSL type, as far as the checker models it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ty<'t> {
    Void,
    Scalar(Scalar),
    Vector(Scalar, u8),
    /// Columns, rows.
    Matrix(u8, u8),
    Sampler(&'t str),
    /// Index into the checker's struct table, with its name.
    Struct(u32, &'t str),
    /// Element type and size (`None` when unsized or not a known constant).
    Array(Box<Ty<'t>>, Option<u64>),
    /// Anything the checker does not model: it satisfies every rule.
    Unknown,
}

impl fmt::Display for Ty<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Ty::Void => write!(f, "void"),
            Ty::Scalar(s) => write!(f, "{}", s.name()),
            Ty::Vector(s, n) => write!(f, "{}vec{n}", s.prefix()),
            Ty::Matrix(c, r) if c == r => write!(f, "mat{c}"),
            Ty::Matrix(c, r) => write!(f, "mat{c}x{r}"),
            Ty::Sampler(name) | Ty::Struct(_, name) => write!(f, "{name}"),
            Ty::Array(e, Some(n)) => write!(f, "{e}[{n}]"),
            Ty::Array(e, None) => write!(f, "{e}[]"),
            Ty::Unknown => write!(f, "?"),
        }
    }
}

impl<'t> Ty<'t> {
    /// The type a built-in type name stands for.
    pub fn builtin(name: &'t str) -> Option<Ty<'t>> {
        let scalar = |c: &str| match c {
            "" => Some(Scalar::Float),
            "i" => Some(Scalar::Int),
            "u" => Some(Scalar::Uint),
            "b" => Some(Scalar::Bool),
            _ => None,
        };
        Some(match name {
            "void" => Ty::Void,
            "float" => Ty::Scalar(Scalar::Float),
            "int" => Ty::Scalar(Scalar::Int),
            "uint" => Ty::Scalar(Scalar::Uint),
            "bool" => Ty::Scalar(Scalar::Bool),
            _ if name.contains("sampler") => Ty::Sampler(name),
            _ => {
                if let Some(at) = name.find("vec") {
                    let s = scalar(&name[..at])?;
                    let n: u8 = name[at + 3..].parse().ok()?;
                    return (2..=4).contains(&n).then_some(Ty::Vector(s, n));
                }
                let dims = name.strip_prefix("mat")?;
                let (c, r) = match dims.split_once('x') {
                    Some((c, r)) => (c.parse().ok()?, r.parse().ok()?),
                    None => {
                        let n: u8 = dims.parse().ok()?;
                        (n, n)
                    }
                };
                if !(2..=4).contains(&c) || !(2..=4).contains(&r) {
                    return None;
                }
                Ty::Matrix(c, r)
            }
        })
    }

    fn is_unknown(&self) -> bool {
        match self {
            Ty::Unknown => true,
            Ty::Array(e, _) => e.is_unknown(),
            _ => false,
        }
    }

    /// Scalar kind of a scalar or vector (matrices are float).
    pub fn scalar(&self) -> Option<Scalar> {
        match self {
            Ty::Scalar(s) | Ty::Vector(s, _) => Some(*s),
            Ty::Matrix(..) => Some(Scalar::Float),
            _ => None,
        }
    }

    /// How many scalars a constructor argument contributes.
    fn components(&self) -> Option<u32> {
        match self {
            Ty::Scalar(_) => Some(1),
            Ty::Vector(_, n) => Some(u32::from(*n)),
            Ty::Matrix(c, r) => Some(u32::from(*c) * u32::from(*r)),
            _ => None,
        }
    }

    fn with_scalar(&self, s: Scalar) -> Ty<'t> {
        match self {
            Ty::Scalar(_) => Ty::Scalar(s),
            Ty::Vector(_, n) => Ty::Vector(s, *n),
            other => other.clone(),
        }
    }
}

/// Whether a value of `from` may initialize or be passed as `to`, with
/// GLSL 1.30–3.30's implicit conversions (int and uint to float).
pub fn converts(from: &Ty, to: &Ty) -> bool {
    if from.is_unknown() || to.is_unknown() || from == to {
        return true;
    }
    match (from, to) {
        (Ty::Scalar(a), Ty::Scalar(Scalar::Float))
        | (Ty::Vector(a, _), Ty::Vector(Scalar::Float, _))
            if matches!(a, Scalar::Int | Scalar::Uint) =>
        {
            from.with_scalar(Scalar::Float) == *to
        }
        (Ty::Array(a, n), Ty::Array(b, m)) => {
            converts(a, b)
                && a.is_unknown() == b.is_unknown()
                && (n.is_none() || m.is_none() || n == m)
        }
        _ => false,
    }
}

/// What to add to a mismatch message when the two types differ only in
/// signedness: GLSL before 4.00 has no implicit int↔uint conversion.
fn signedness_hint(from: &Ty, to: &Ty) -> String {
    let signed = |t: &Ty| matches!(t.scalar(), Some(Scalar::Int | Scalar::Uint));
    if signed(from) && signed(to) && from.with_scalar(Scalar::Int) == to.with_scalar(Scalar::Int) {
        format!("; GLSL 1.30–3.30 has no implicit conversion between int and uint: write `{to}(…)`")
    } else {
        String::new()
    }
}

/// One finding of the checker, on token indices of the preprocessed stream.
#[derive(Debug, Clone)]
pub struct Finding {
    pub span: Span,
    pub message: String,
    pub notes: Vec<String>,
}

#[derive(Debug, Clone)]
struct Var<'t> {
    ty: Ty<'t>,
    /// The qualifier that makes it read-only (`uniform`, `in`, `const`, …).
    read_only: Option<&'static str>,
    /// The value of a `const` integer, for array sizes and indices.
    value: Option<u64>,
    /// A global `out`: in a fragment shader, one of its own outputs.
    output: bool,
}

#[derive(Debug, Clone)]
struct StructInfo<'t> {
    members: Vec<(&'t str, Ty<'t>)>,
}

#[derive(Debug, Clone)]
struct Signature<'t> {
    params: Vec<Ty<'t>>,
    /// Per parameter: whether a value flows in, out, or both (`inout`).
    dirs: Vec<Dir>,
    ret: Ty<'t>,
}

impl<'t> Signature<'t> {
    /// Whether arguments of `types` fit, with GLSL's conversions.
    fn takes(&self, types: &[Ty<'t>]) -> bool {
        self.params.len() == types.len()
            && self
                .params
                .iter()
                .zip(&self.dirs)
                .zip(types)
                .all(|((p, d), t)| d.passes(t, p))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Dir {
    In,
    Out,
    InOut,
}

impl Dir {
    /// Whether an argument of type `arg` may be passed for `param`: an
    /// input converts the argument to the parameter, an output the
    /// parameter back to the argument.
    fn passes(self, arg: &Ty, param: &Ty) -> bool {
        match self {
            Dir::In => converts(arg, param),
            Dir::Out => converts(param, arg),
            Dir::InOut => converts(arg, param) && converts(param, arg),
        }
    }
}

/// `3.30` for 330.
fn version_words(version: u32) -> String {
    format!("{}.{:02}", version / 100, version % 100)
}

/// The type names a misspelt type is compared with.
const SUGGESTED_TYPES: &[&str] = &[
    "void",
    "bool",
    "int",
    "uint",
    "float",
    "vec2",
    "vec3",
    "vec4",
    "ivec2",
    "ivec3",
    "ivec4",
    "uvec2",
    "uvec3",
    "uvec4",
    "bvec2",
    "bvec3",
    "bvec4",
    "mat2",
    "mat3",
    "mat4",
    "mat2x3",
    "mat2x4",
    "mat3x2",
    "mat3x4",
    "mat4x2",
    "mat4x3",
    "sampler1D",
    "sampler2D",
    "sampler3D",
    "samplerCube",
    "sampler2DShadow",
    "sampler2DArray",
    "sampler2DRect",
    "samplerBuffer",
    "isampler2D",
    "usampler2D",
];

/// gl_MaxClipDistances in GL 3.3 (the minimum an implementation gives).
const MAX_CLIP_DISTANCES: u64 = 8;

/// The texture functions whose offset argument (at this position) must be
/// a constant expression.
const OFFSET_ARGUMENT: &[(&str, usize)] = &[
    ("textureOffset", 2),
    ("textureProjOffset", 2),
    ("texelFetchOffset", 3),
    ("textureLodOffset", 3),
    ("textureProjLodOffset", 3),
    ("textureGradOffset", 4),
    ("textureProjGradOffset", 4),
];

/// What the checker found in an expanded shader, at the user's lines.
#[derive(Debug, Default)]
pub struct Checked {
    /// Type errors. Empty when the shader cannot be read this far (no
    /// `#version`, a construct the parser does not model, a geometry
    /// shader): naga and the driver judge it.
    pub errors: Vec<Diagnostic>,
    /// A `;` the parser needed at a line's end: a missing semicolon, unless
    /// the parser met something it does not model. The caller reports it
    /// only when naga's parser also fails.
    pub missing_semicolon: Option<Diagnostic>,
    /// Where the parser stopped for want of a token (not at a construct it
    /// does not model): a syntax error, when naga's parser stops there too.
    pub wanted_token_at: Option<Location>,
    /// The global uniforms, by the expanded line and column of their name;
    /// `None` when the shader could not be read this far.
    pub uniforms: Option<Vec<DeclaredUniform>>,
    /// Valid constructs naga cannot read, where they are, and how to say
    /// them for naga (see [`UnitReport::beyond_naga`]).
    pub beyond_naga: Vec<NagaRewrite>,
}

/// A global uniform as the checker read it from the tree.
#[derive(Debug, Clone)]
pub struct DeclaredUniform {
    pub name: String,
    /// 1-based, in the expanded text.
    pub line: u32,
    pub column: u32,
    /// See [`UniformAt::array_len`].
    pub array_len: Option<u32>,
    pub initializer: Option<constant::Value>,
}

/// Types the shader, given its preprocessed tokens (`None` when the
/// preprocessor gave up: the checker then stays silent).
pub fn diagnostics(
    expanded: &Expanded,
    parsed: Option<&syntax::Parsed>,
    bridged: &Bridged,
    stage: Stage,
) -> Checked {
    let mut out = Checked::default();
    let Some(version) = bridged.version.map(|v| v.number) else {
        return out;
    };
    let dialect = Dialect::new(version, &bridged.extensions);
    if stage == Stage::Geometry {
        return out;
    }
    let Some(parsed) = parsed else {
        return out;
    };
    let pp = parsed.tokens;
    if let Some(stop) = parsed.stop {
        out.missing_semicolon = missing_semicolon(expanded, pp, stop);
        out.wanted_token_at = stop
            .expected
            .and_then(|_| pp.get(stop.at as usize))
            .filter(|t| !t.from_macro)
            .map(|t| user_location(expanded, t.line, t.column));
        return out;
    }
    let unit = &parsed.unit;
    let report = check_unit(unit, stage, dialect);
    out.uniforms = Some(
        report
            .uniforms
            .into_iter()
            .map(|u| {
                let t = &pp[u.at as usize];
                DeclaredUniform {
                    name: u.name,
                    line: t.line,
                    column: t.column,
                    array_len: u.array_len,
                    initializer: u.initializer,
                }
            })
            .collect(),
    );
    out.errors = report
        .findings
        .into_iter()
        .map(|f| {
            let (at, length) = place(expanded, pp, f.span);
            let mut d = Diagnostic::error(Origin::Check, f.message)
                .at(at)
                .with_length(length);
            d.notes = f.notes;
            d
        })
        .collect();
    out.beyond_naga = report
        .beyond_naga
        .into_iter()
        .map(|b| NagaRewrite {
            what: b.what,
            location: place(expanded, pp, b.span).0,
            edits: edits(pp, &b.rewrite),
        })
        .collect();
    out
}

/// A [`BeyondNaga`] in the user's files, with its rewrite as edits of the
/// expanded text.
#[derive(Debug, Clone)]
pub struct NagaRewrite {
    pub what: &'static str,
    pub location: Location,
    /// `None` when a token of it came from a macro: the rewrite cannot be
    /// made in the text naga reads, and the shader stays unchecked.
    pub edits: Option<Vec<Edit>>,
}

/// The byte range in the expanded text of the tokens of `span`, if none
/// came from a macro.
fn byte_range(pp: &[PpToken], span: Span) -> Option<(usize, usize)> {
    let tokens = pp.get(span.lo as usize..span.hi as usize)?;
    if tokens.is_empty() || tokens.iter().any(|t| t.from_macro) {
        return None;
    }
    let (first, last) = (tokens.first()?, tokens.last()?);
    Some((first.offset, last.offset + last.text.len()))
}

fn edits(pp: &[PpToken], rewrite: &Rewrite) -> Option<Vec<Edit>> {
    let edit = |start, end, text: &str| Edit {
        start,
        end,
        text: text.to_string(),
        early: false,
    };
    match rewrite {
        Rewrite::Replace { span, text } => {
            let (start, end) = byte_range(pp, *span)?;
            Some(vec![edit(start, end, text)])
        }
        Rewrite::Wrap {
            base,
            tail,
            open,
            close,
        } => {
            let (start, _) = byte_range(pp, *base)?;
            let (tail_start, tail_end) = byte_range(pp, *tail)?;
            Some(vec![
                edit(start, start, open),
                edit(tail_start, tail_end, close),
            ])
        }
        Rewrite::Splice {
            replace,
            text,
            after,
            close,
        } => {
            let (start, end) = byte_range(pp, *replace)?;
            let (_, after_end) = byte_range(pp, *after)?;
            Some(vec![
                edit(start, end, text),
                edit(after_end, after_end, close),
            ])
        }
        Rewrite::NotMade => None,
    }
}

/// Where a span of preprocessed tokens starts in the user's files, and how
/// many columns it covers on that line.
fn place(expanded: &Expanded, pp: &[PpToken], span: Span) -> (Location, u32) {
    let first = &pp[span.lo as usize];
    let last = &pp[(span.hi as usize).saturating_sub(1).max(span.lo as usize)];
    let length = if last.line == first.line && !first.from_macro && !last.from_macro {
        last.offset + last.text.len() - first.offset
    } else {
        first.text.len()
    };
    (
        user_location(expanded, first.line, first.column),
        length as u32,
    )
}

/// A parse that stopped wanting `;` before a token on a later line: the
/// semicolon belongs at the end of the previous token, on the user's line.
fn missing_semicolon(
    expanded: &Expanded,
    pp: &[PpToken],
    stop: syntax::Stop,
) -> Option<Diagnostic> {
    if stop.expected != Some(";") {
        return None;
    }
    let at = stop.at as usize;
    let prev = pp.get(at.checked_sub(1)?)?;
    let next = pp.get(at);
    if prev.from_macro || next.is_some_and(|n| n.from_macro || n.line == prev.line) {
        return None;
    }
    let column = prev.column + prev.text.len() as u32;
    let message = match next {
        Some(n) => format!("missing semicolon (`;`) before `{}`", n.text),
        None => "missing semicolon (`;`) at the end".to_string(),
    };
    Some(Diagnostic::error(Origin::Check, message).at(user_location(expanded, prev.line, column)))
}

/// Checks a parsed shader.
pub fn check<'t>(unit: &Unit<'t>, stage: Stage, dialect: impl Into<Dialect>) -> Vec<Finding> {
    check_unit(unit, stage, dialect).findings
}

/// A global uniform as the checker typed it, by the token of its name.
#[derive(Debug, Clone)]
pub struct UniformAt {
    pub at: Tok,
    pub name: String,
    /// Its (outermost) array length: `Some(0)` when the size is not a
    /// constant the checker folds; `None` for a non-array.
    pub array_len: Option<u32>,
    /// Its initialiser, when that is a constant literal.
    pub initializer: Option<constant::Value>,
}

/// The language a shader is written in: its `#version`, and whether
/// `GL_ARB_shading_language_420pack` brings 4.20's relaxations to it
/// (initializer lists, `.length()` on vectors, scalar swizzles, any
/// qualifier order, `layout(binding)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dialect {
    pub version: u32,
    pub pack420: bool,
}

/// The extension that gives a 1.30–4.10 shader GLSL 4.20's relaxations.
pub const PACK420: &str = "GL_ARB_shading_language_420pack";

impl Dialect {
    /// The dialect of a shader with this `#version` and these enabled extensions.
    pub fn new(version: u32, extensions: &[String]) -> Self {
        Dialect {
            version,
            pack420: version >= 420 || extensions.iter().any(|e| e == PACK420),
        }
    }
}

impl From<u32> for Dialect {
    fn from(version: u32) -> Self {
        Dialect::new(version, &[])
    }
}

/// What the checker learned from a parsed shader.
#[derive(Debug, Default)]
pub struct UnitReport {
    pub findings: Vec<Finding>,
    pub uniforms: Vec<UniformAt>,
    /// Valid constructs that naga's GLSL front end cannot read (a scalar
    /// swizzle, `.length()` of a vector), each with the rewrite, made from
    /// their types, that says the same in words naga reads.
    pub beyond_naga: Vec<BeyondNaga>,
}

/// A valid construct naga cannot read: what it is, in GLSL words, where,
/// and how to say it for naga.
#[derive(Debug)]
pub struct BeyondNaga {
    pub what: &'static str,
    pub span: Span,
    pub rewrite: Rewrite,
}

/// A rewrite of preprocessed tokens for naga.
#[derive(Debug)]
pub enum Rewrite {
    /// The tokens of `span` become `text` (`v.length()` → `4`).
    Replace { span: Span, text: String },
    /// `open` goes before the tokens of `base`, and the tokens of `tail`
    /// become `close` (`s.xxx` → `vec3(s)`).
    Wrap {
        base: Span,
        tail: Span,
        open: String,
        close: String,
    },
    /// The tokens of `replace` become `text`, and `close` goes after the
    /// tokens of `after` (`m[3].xyz += v` → `m[3] = vec4(m[3].xyz + (v), m[3].w)`).
    Splice {
        replace: Span,
        text: String,
        after: Span,
        close: String,
    },
    /// No rewrite says it in naga's words: the shader stays `unchecked`.
    NotMade,
}

/// naga's GLSL front end lays out every struct by std140, so a struct's
/// `float`, `int` or `vec2` array member strides 16 bytes: another type than
/// the same array elsewhere. Moving one whole into or out of a member (a
/// constructor's argument, an assignment, an initializer) is valid GLSL that
/// naga refuses ("Composing 1's component type is not expected").
const MEMBER_ARRAY: &str = "a whole array of `float`, `int` or `vec2` moved into or out of a struct member (naga strides arrays in structs as std140 does)";

fn member_array_strides_differ(ty: &Ty) -> bool {
    matches!(ty, Ty::Array(e, _) if matches!(**e, Ty::Scalar(_) | Ty::Vector(_, 2)))
}

/// The text of an expression that is names, members and indices by names
/// or literals only (`m[3]`, `obj.model[i]`): one that reads the same, with
/// no side effect, however often it is written.
fn plain_text(e: &Expr) -> Option<String> {
    match &e.kind {
        ExprKind::Ident(name) => Some((*name).to_string()),
        ExprKind::Int(v) | ExprKind::Uint(v) => Some(v.to_string()),
        ExprKind::Field(base, name, _) => Some(format!("{}.{name}", plain_text(base)?)),
        ExprKind::Index(base, index) => {
            let index = match index.kind {
                ExprKind::Ident(_) | ExprKind::Int(_) | ExprKind::Uint(_) => plain_text(index)?,
                _ => return None,
            };
            Some(format!("{}[{index}]", plain_text(base)?))
        }
        _ => None,
    }
}

/// Checks a parsed shader, and gives its uniforms as read on the way.
pub fn check_unit<'t>(unit: &Unit<'t>, stage: Stage, dialect: impl Into<Dialect>) -> UnitReport {
    let dialect = dialect.into();
    let mut c = Checker {
        uniforms: Vec::new(),
        stage,
        switches: Vec::new(),
        builtin_count: 0,
        used_builtins: Vec::new(),
        version: dialect.version,
        pack420: dialect.pack420,
        beyond_naga: Vec::new(),
        matrix_columns: Vec::new(),
        fragment_writes: [None; 3],
        uniform_blocks: Vec::new(),
        block_names: Vec::new(),
        structs: Vec::new(),
        struct_ids: HashMap::default(),
        struct_names: Vec::new(),
        scopes: vec![Vec::new()],
        functions: HashMap::default(),
        findings: Vec::new(),
        ret: None,
    };
    c.builtin_variables();
    c.builtin_count = c.scopes[0].len();
    c.collect_functions(unit);
    c.prototype_qualifiers(unit);
    for item in &unit.items {
        match item {
            External::Declaration(d) => c.declaration(d, true),
            External::Function(f) => c.function(f),
            External::Block(b) => {
                c.layout_values(&b.qualifiers);
                if b.name.0 == "gl_PerVertex" {
                    // Any member of the built-in block, redeclared or not.
                    let members = ["gl_Position", "gl_PointSize", "gl_ClipDistance"];
                    c.redeclared_after_use(&members, b.name.0, b.name.1);
                }
                let members = c.members(&b.members);
                c.block_names.push(b.name);
                match &b.instance {
                    Some(inst) => {
                        let id = c.struct_at(b.span.lo, members);
                        if b.qualifiers.has("uniform") {
                            c.uniform_blocks.push(id);
                        }
                        let ty = c.arrayed(Ty::Struct(id, b.name.0), &inst.array);
                        let read_only = c.read_only(&b.qualifiers, true);
                        c.redeclaration(inst.name, inst.at, &ty);
                        c.declare_var(inst.name, ty, read_only);
                    }
                    None => {
                        let read_only = c.read_only(&b.qualifiers, true);
                        let names = b.members.iter().flat_map(|m| m.declarators.iter());
                        for ((name, ty), decl) in members.into_iter().zip(names) {
                            // An unnamed block's members are globals: no clash allowed.
                            c.redeclaration(name, decl.at, &ty);
                            c.declare_var(name, ty, read_only);
                        }
                    }
                }
            }
            External::Other(_) | External::Broken(_) => {}
        }
    }
    c.fragment_outputs();
    c.block_name_clashes();
    UnitReport {
        findings: c.findings,
        uniforms: c.uniforms,
        beyond_naga: c.beyond_naga,
    }
}

struct Checker<'t> {
    stage: Stage,
    /// The selector types of the `switch`es being checked, innermost last.
    switches: Vec<Ty<'t>>,
    /// How many entries of the global scope are the built-in variables.
    builtin_count: usize,
    /// The built-in variables used so far, for "redeclared after use".
    used_builtins: Vec<&'t str>,
    /// The user's `#version`.
    version: u32,
    /// 4.20's relaxations apply (see [`Dialect`]).
    pack420: bool,
    beyond_naga: Vec<BeyondNaga>,
    /// Index expressions that take a matrix's column, with the column's
    /// size (see [`Checker::column_swizzle_write`]).
    matrix_columns: Vec<(Span, u8)>,
    /// The first writes of `gl_FragColor`, `gl_FragData` and an own output.
    fragment_writes: [Option<(Span, &'t str)>; 3],
    /// The struct ids of uniform blocks with an instance name.
    uniform_blocks: Vec<u32>,
    /// Every interface block's name, where it is written.
    block_names: Vec<(&'t str, Tok)>,
    structs: Vec<StructInfo<'t>>,
    /// Struct ids by the token their definition starts at.
    struct_ids: HashMap<Tok, u32>,
    /// Struct names in scope, innermost last.
    struct_names: Vec<(&'t str, u32)>,
    scopes: Vec<Vec<(&'t str, Var<'t>)>>,
    functions: HashMap<&'t str, Vec<Signature<'t>>>,
    findings: Vec<Finding>,
    uniforms: Vec<UniformAt>,
    /// The return type and name of the function being checked.
    ret: Option<(Ty<'t>, &'t str)>,
}

impl<'t> Checker<'t> {
    fn error(&mut self, span: Span, message: impl Into<String>) {
        self.findings.push(Finding {
            span,
            message: message.into(),
            notes: Vec::new(),
        });
    }

    fn declare_var(&mut self, name: &'t str, ty: Ty<'t>, read_only: Option<&'static str>) {
        if let Some(scope) = self.scopes.last_mut() {
            scope.push((
                name,
                Var {
                    ty,
                    read_only,
                    value: None,
                    output: false,
                },
            ));
        }
    }

    /// The qualifier that makes a declared variable read-only, if any.
    fn read_only(&self, q: &Qualifiers<'_>, global: bool) -> Option<&'static str> {
        if q.has("const") {
            return Some("const");
        }
        if !global {
            return None;
        }
        ["uniform", "in", "attribute"]
            .into_iter()
            .find(|w| q.has(w))
            .or_else(|| (self.stage == Stage::Fragment && q.has("varying")).then_some("varying"))
    }

    /// A write to `target`: its variable must be writable.
    fn written(&mut self, target: &Expr<'t>) {
        let mut root = target;
        while let ExprKind::Field(base, ..) | ExprKind::Index(base, _) = &root.kind {
            root = base;
        }
        let ExprKind::Ident(name) = root.kind else {
            return;
        };
        let Some(var) = self.lookup(name) else {
            return;
        };
        let (read_only, output) = (var.read_only, var.output);
        if let Some(q) = read_only {
            let message = if name.starts_with("gl_") {
                format!(
                    "`{name}` is a read-only built-in input in a {} shader",
                    self.stage.word()
                )
            } else {
                format!("`{name}` is a `{q}` variable and is read-only")
            };
            self.error(root.span, message);
        }
        if self.stage == Stage::Fragment {
            let slot = match name {
                "gl_FragColor" => Some(0),
                "gl_FragData" => Some(1),
                _ => output.then_some(2),
            };
            if let Some(slot) = slot {
                self.fragment_writes[slot].get_or_insert((root.span, name));
            }
        }
    }

    /// A block's name may not be a global variable's, a function's or a
    /// struct's, declared before or after it (run after the whole unit).
    fn block_name_clashes(&mut self) {
        for (name, at) in std::mem::take(&mut self.block_names) {
            let global = self.scopes[0]
                .iter()
                .skip(self.builtin_count)
                .any(|(n, _)| *n == name);
            if global
                || self.functions.contains_key(name)
                || self.struct_names.iter().any(|(n, _)| *n == name)
            {
                self.error(
                    Span { lo: at, hi: at + 1 },
                    format!("the block name `{name}` is already used by another global"),
                );
            }
        }
    }

    /// A fragment shader writes `gl_FragColor`, `gl_FragData` or its own
    /// outputs, not two of them (statically: dead code counts).
    fn fragment_outputs(&mut self) {
        let [color, data, own] = self.fragment_writes;
        let later = |a: (Span, &str), b: (Span, &str)| if a.0.lo > b.0.lo { a.0 } else { b.0 };
        if let (Some(c), Some(d)) = (color, data) {
            self.error(
                later(c, d),
                "a fragment shader cannot write both `gl_FragColor` and `gl_FragData`",
            );
        } else if let (Some(builtin), Some(user)) = (color.or(data), own) {
            self.error(
                later(builtin, user),
                format!(
                    "a fragment shader cannot write both `{}` and its own output `{}`",
                    builtin.1, user.1
                ),
            );
        }
    }

    fn lookup(&self, name: &str) -> Option<&Var<'t>> {
        self.scopes
            .iter()
            .rev()
            .find_map(|s| s.iter().rev().find(|(n, _)| *n == name).map(|(_, v)| v))
    }

    fn builtin_variables(&mut self) {
        let vec4 = Ty::Vector(Scalar::Float, 4);
        let float = Ty::Scalar(Scalar::Float);
        let int = Ty::Scalar(Scalar::Int);
        let mut vars: Vec<(&'static str, Ty<'t>)> =
            vec![("gl_ClipDistance", Ty::Array(Box::new(float.clone()), None))];
        match self.stage {
            Stage::Vertex => vars.extend([
                ("gl_Position", vec4.clone()),
                ("gl_PointSize", float.clone()),
                ("gl_VertexID", int.clone()),
                ("gl_InstanceID", int.clone()),
            ]),
            Stage::Fragment => vars.extend([
                ("gl_FragCoord", vec4.clone()),
                ("gl_FrontFacing", Ty::Scalar(Scalar::Bool)),
                ("gl_PointCoord", Ty::Vector(Scalar::Float, 2)),
                ("gl_FragDepth", float.clone()),
                ("gl_FragColor", vec4.clone()),
                ("gl_FragData", Ty::Array(Box::new(vec4), None)),
                ("gl_PrimitiveID", int),
            ]),
            Stage::Geometry => {}
        }
        // The built-in inputs of the stage (a fragment shader's
        // gl_ClipDistance too) cannot be written.
        let inputs: &[&str] = match self.stage {
            Stage::Fragment => &[
                "gl_ClipDistance",
                "gl_FragCoord",
                "gl_FrontFacing",
                "gl_PointCoord",
                "gl_PrimitiveID",
            ],
            Stage::Vertex => &["gl_VertexID", "gl_InstanceID"],
            Stage::Geometry => &[],
        };
        for (name, ty) in vars {
            let read_only = inputs.contains(&name).then_some("in");
            self.declare_var(name, ty, read_only);
        }
    }

    fn struct_id(&self, name: &str) -> Option<u32> {
        self.struct_names
            .iter()
            .rev()
            .find(|(n, _)| *n == name)
            .map(|(_, id)| *id)
    }

    fn const_size(&self, size: &ArraySize<'t>) -> Option<u64> {
        size.size.as_ref().and_then(|e| self.const_int(e))
    }

    /// An integer constant expression's value, for array sizes.
    fn const_int(&self, e: &Expr<'t>) -> Option<u64> {
        let lookup = |named: constant::Named| match named {
            constant::Named::Constant(name) => match self.lookup(name) {
                Some(v) => v.value,
                None => super::bridge::GL_MAX_CONSTANTS
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, v)| u64::from(*v)),
            },
            constant::Named::LengthOf(name) => match self.lookup(name).map(|v| &v.ty) {
                Some(Ty::Array(_, n)) => *n,
                _ => None,
            },
        };
        constant::integer(e, &lookup)
    }

    fn arrayed(&self, mut ty: Ty<'t>, sizes: &[ArraySize<'t>]) -> Ty<'t> {
        for size in sizes.iter().rev() {
            ty = Ty::Array(Box::new(ty), self.const_size(size));
        }
        ty
    }

    /// The type a type specifier names; a struct definition is declared.
    fn type_of(&mut self, spec: &TypeSpec<'t>) -> Ty<'t> {
        let base = match &spec.kind {
            TypeKind::Named(name) => match Ty::builtin(name) {
                Some(t) => t,
                None => match self.struct_id(name) {
                    Some(id) => Ty::Struct(id, name),
                    None => Ty::Unknown,
                },
            },
            TypeKind::Unknown(name, at) => {
                let mut message = match self.lookup(name) {
                    Some(_) => format!("'{name}' is a variable, not a type"),
                    None => format!("unknown type '{name}'"),
                };
                let structs = self.struct_names.iter().map(|(n, _)| *n);
                if let Some(best) = nearest(name, SUGGESTED_TYPES.iter().copied().chain(structs)) {
                    message += &format!("; did you mean '{best}'?");
                }
                self.error(
                    Span {
                        lo: *at,
                        hi: *at + 1,
                    },
                    message,
                );
                Ty::Unknown
            }
            TypeKind::Struct(def) => {
                let members = self.members(&def.members);
                let id = self.struct_at(def.span.lo, members);
                let name = def.name.map_or("struct", |(n, _)| n);
                if let Some((n, _)) = def.name {
                    self.struct_names.push((n, id));
                }
                Ty::Struct(id, name)
            }
        };
        self.arrayed(base, &spec.array)
    }

    fn members(&mut self, decls: &[Declaration<'t>]) -> Vec<(&'t str, Ty<'t>)> {
        let mut out = Vec::new();
        for d in decls {
            let base = self.type_of(&d.ty);
            for decl in &d.declarators {
                if let Some(init) = &decl.init {
                    self.error(
                        init.span,
                        format!(
                            "member '{}' cannot have an initializer: struct and block members take none",
                            decl.name
                        ),
                    );
                }
                out.push((decl.name, self.arrayed(base.clone(), &decl.array)));
            }
        }
        out
    }

    /// Every function's signatures before any body, so that a call before a
    /// prototype is not mistaken for an unknown function (the driver judges order).
    fn collect_functions(&mut self, unit: &Unit<'t>) {
        for item in &unit.items {
            match item {
                External::Function(f) => {
                    let params = f
                        .params
                        .iter()
                        .map(|p| {
                            let base = self.type_of(&p.ty);
                            self.arrayed(base, &p.array)
                        })
                        .collect();
                    let dirs = f
                        .params
                        .iter()
                        .map(
                            |p| match (p.qualifiers.has("out"), p.qualifiers.has("inout")) {
                                (_, true) => Dir::InOut,
                                (true, _) => Dir::Out,
                                _ => Dir::In,
                            },
                        )
                        .collect();
                    let ret = self.type_of(&f.ret);
                    let sigs = self.functions.entry(f.name).or_default();
                    if !sigs.iter().any(|s: &Signature| s.params == params) {
                        sigs.push(Signature { params, dirs, ret });
                    }
                }
                External::Declaration(d) => {
                    // Struct types used in signatures must exist first.
                    if let TypeKind::Struct(_) = d.ty.kind {
                        self.type_of(&d.ty);
                    }
                }
                _ => {}
            }
        }
        // Struct names come into scope again, in order, in the main pass;
        // their ids stay (`struct_at`), so the signatures' types still match.
        self.struct_names.clear();
    }

    /// The id of the struct (or block) defined at token `at`: one id per
    /// definition, however many passes read it.
    fn struct_at(&mut self, at: Tok, members: Vec<(&'t str, Ty<'t>)>) -> u32 {
        if let Some(&id) = self.struct_ids.get(&at) {
            return id;
        }
        let id = self.structs.len() as u32;
        self.structs.push(StructInfo { members });
        self.struct_ids.insert(at, id);
        id
    }

    /// A qualifier given twice, or two of one kind (storage, interpolation)
    /// on one declaration, `layout(…)`s between them or not. The second
    /// kind is reported at the first word: the usual cause is a missing
    /// `;` after it (`layout(std140) uniform` then `out vec4 c;`).
    fn qualifier_words(&mut self, q: &Qualifiers<'t>) {
        for (i, &(word, at)) in q.words.iter().enumerate() {
            if q.words[..i].iter().any(|(w, _)| *w == word) {
                self.error(
                    Span { lo: at, hi: at + 1 },
                    format!("`{word}` is given twice"),
                );
                return;
            }
        }
        for kind in [
            &["in", "out", "inout", "attribute", "varying", "uniform"][..],
            &["smooth", "flat", "noperspective"][..],
        ] {
            let mut of_kind = q.words.iter().filter(|(w, _)| kind.contains(w));
            if let (Some(&(first, at)), Some(&(second, _))) = (of_kind.next(), of_kind.next()) {
                self.error(
                    Span { lo: at, hi: at + 1 },
                    format!("`{first}` and `{second}` cannot qualify the same declaration"),
                );
                return;
            }
        }
    }

    /// Before GLSL 4.40 a layout value is an integer literal, not an expression.
    fn layout_values(&mut self, q: &Qualifiers<'t>) {
        self.qualifier_words(q);
        if self.version >= 440 {
            return;
        }
        for item in &q.layout {
            if let Some(v) = &item.value
                && !matches!(v.kind, ExprKind::Int(_) | ExprKind::Uint(_))
            {
                self.error(
                    v.span,
                    format!(
                        "the value of '{}' must be an integer literal before GLSL 4.40",
                        item.name
                    ),
                );
            }
        }
    }

    fn declaration(&mut self, d: &Declaration<'t>, global: bool) {
        self.layout_values(&d.qualifiers);
        let base = self.type_of(&d.ty);
        let q = &d.qualifiers;
        let interface = global
            && ["in", "out", "attribute", "varying"]
                .iter()
                .any(|w| q.has(w));
        for decl in &d.declarators {
            let at = Span {
                lo: decl.at,
                hi: decl.at + 1,
            };
            if q.has("const") && decl.init.is_none() {
                self.error(
                    at,
                    format!("`const` variable `{}` needs an initialiser", decl.name),
                );
            }
            if interface && decl.init.is_some() {
                self.error(
                    at,
                    format!(
                        "shader inputs and outputs cannot have an initialiser (`{}`)",
                        decl.name
                    ),
                );
            }
            let mut ty = self.arrayed(base.clone(), &decl.array);
            if let Some(init) = &decl.init {
                let value = self.initial_value(init, &ty);
                // An unsized array takes its size from the initializer.
                if let (Ty::Array(e, None), Ty::Array(_, Some(n))) = (&ty, &value) {
                    // naga sizes it from a constructor, not from a list:
                    // the size is written in for it.
                    let open_size = decl.array.first().or(d.ty.array.first());
                    if let (ExprKind::List(_), Some(size)) = (&init.kind, open_size) {
                        let rewrite = Rewrite::Replace {
                            span: size.span,
                            text: format!("[{n}]"),
                        };
                        self.beyond_naga(
                            size.span,
                            "an array sized by its initializer list",
                            rewrite,
                        );
                    }
                    ty = Ty::Array(e.clone(), Some(*n));
                }
                if matches!(init.kind, ExprKind::Field(..)) && member_array_strides_differ(&ty) {
                    self.beyond_naga(init.span, MEMBER_ARRAY, Rewrite::NotMade);
                }
                if !converts(&value, &ty) {
                    // From the name: the declared type is half of the
                    // mistake, and may stand a line above the value.
                    let span = Span {
                        lo: decl.at,
                        hi: init.span.hi,
                    };
                    self.error(
                        span,
                        format!(
                            "cannot initialize '{} {}' with a value of type '{}'{}",
                            ty,
                            decl.name,
                            value,
                            signedness_hint(&value, &ty)
                        ),
                    );
                }
            }
            if global && q.has("uniform") {
                self.uniforms.push(UniformAt {
                    at: decl.at,
                    name: decl.name.to_string(),
                    array_len: match &ty {
                        Ty::Array(_, n) => Some(n.and_then(|n| u32::try_from(n).ok()).unwrap_or(0)),
                        _ => None,
                    },
                    initializer: decl.init.as_ref().and_then(constant::evaluate),
                });
            }
            if decl.name == "gl_ClipDistance" {
                self.clip_distance_redeclaration(q, &ty, decl.at);
            } else if interface {
                self.interface_variable(q, &ty, decl.name, decl.at);
            }
            let read_only = self.read_only(&d.qualifiers, global);
            // Only the first redeclaration must precede every use; a later
            // identical one may follow uses (the lint checks they agree).
            if decl.name == "gl_FragCoord" && self.lookup_global_declared(decl.name).is_none() {
                self.redeclared_after_use(&["gl_FragCoord"], decl.name, decl.at);
            }
            self.redeclaration(decl.name, decl.at, &ty);
            let value = match (&decl.init, &ty) {
                (Some(init), Ty::Scalar(Scalar::Int | Scalar::Uint)) if q.has("const") => {
                    self.const_int(init)
                }
                _ => None,
            };
            self.declare_var(decl.name, ty, read_only);
            if let Some(scope) = self.scopes.last_mut()
                && let Some((_, var)) = scope.last_mut()
            {
                var.value = value;
                var.output = global && q.has("out");
            }
        }
    }

    /// The types a stage input or output may have, by stage and version.
    fn interface_variable(&mut self, q: &Qualifiers<'t>, ty: &Ty<'t>, name: &str, at: Tok) {
        let span = Span { lo: at, hi: at + 1 };
        let input = q.has("in")
            || q.has("attribute")
            || (self.stage == Stage::Fragment && q.has("varying"));
        let what = if input { "input" } else { "output" };
        let mut element = ty;
        while let Ty::Array(e, _) = element {
            element = e;
        }
        let message = match element {
            Ty::Scalar(Scalar::Bool) | Ty::Vector(Scalar::Bool, _) => {
                Some(format!("shader {what}s cannot be of type '{element}'"))
            }
            Ty::Struct(..) if self.version < 150 => Some(format!(
                "shader {what}s cannot be structs in GLSL {}",
                version_words(self.version)
            )),
            _ if self.stage == Stage::Vertex
                && input
                && matches!(ty, Ty::Array(..))
                && self.version < 150 =>
            {
                Some(format!(
                    "vertex shader inputs cannot be arrays in GLSL {}",
                    version_words(self.version)
                ))
            }
            Ty::Matrix(..) if self.stage == Stage::Fragment && !input => {
                Some("fragment shader outputs cannot be matrices".to_string())
            }
            Ty::Scalar(Scalar::Int | Scalar::Uint) | Ty::Vector(Scalar::Int | Scalar::Uint, _)
                if self.stage == Stage::Fragment && input && !q.has("flat") =>
            {
                Some(format!(
                    "integer fragment inputs must be qualified `flat` (`flat in {ty} {name}`)"
                ))
            }
            Ty::Sampler(_) => Some(format!("shader {what}s cannot be samplers")),
            _ => None,
        };
        if let Some(message) = message {
            self.error(span, message);
        }
        if q.has("attribute") && self.stage != Stage::Vertex {
            self.error(span, "`attribute` is only for vertex shader inputs");
        }
    }

    /// A redeclaration of `gl_ClipDistance`: an `in` (fragment) or `out`
    /// float array, of at most gl_MaxClipDistances.
    fn clip_distance_redeclaration(&mut self, q: &Qualifiers<'t>, ty: &Ty<'t>, at: Tok) {
        let span = Span { lo: at, hi: at + 1 };
        let storage = if self.stage == Stage::Fragment {
            "in"
        } else {
            "out"
        };
        if !q.has(storage) {
            self.error(
                span,
                format!(
                    "'gl_ClipDistance' must be redeclared as `{storage}` in a {} shader",
                    self.stage.word()
                ),
            );
        } else if !matches!(ty, Ty::Array(e, _) if **e == Ty::Scalar(Scalar::Float)) {
            self.error(
                span,
                format!("'gl_ClipDistance' is a float array, not '{ty}'"),
            );
        } else if let Ty::Array(_, Some(n)) = ty
            && *n > MAX_CLIP_DISTANCES
        {
            self.error(
                span,
                format!("'gl_ClipDistance' cannot be larger than gl_MaxClipDistances ({MAX_CLIP_DISTANCES}), found {n}"),
            );
        }
    }

    /// Whether `e` is a constant expression: literals, `const` variables,
    /// `gl_Max*`, and operators, constructors, built-in calls (not texture
    /// lookups), members and indices of constants.
    fn is_constant(&self, e: &Expr<'t>) -> bool {
        match &e.kind {
            ExprKind::Int(_) | ExprKind::Uint(_) | ExprKind::Float(_) | ExprKind::Bool(_) => true,
            ExprKind::Ident(name) => match self.lookup(name) {
                Some(v) => v.read_only == Some("const"),
                None => name.starts_with("gl_Max"),
            },
            ExprKind::Unary(op, a) => {
                !matches!(
                    op,
                    UnOp::PreInc | UnOp::PreDec | UnOp::PostInc | UnOp::PostDec
                ) && self.is_constant(a)
            }
            ExprKind::Binary(_, a, b) | ExprKind::Index(a, b) => {
                self.is_constant(a) && self.is_constant(b)
            }
            ExprKind::Ternary(c, a, b) => {
                self.is_constant(c) && self.is_constant(a) && self.is_constant(b)
            }
            ExprKind::Field(base, ..) => self.is_constant(base),
            ExprKind::Length(base) => matches!(self.static_type(base), Some(Ty::Array(_, Some(_)))),
            ExprKind::Call { callee, args } => {
                let constant_callee = match callee {
                    Callee::Array(_) => true,
                    Callee::Name(name, _) => {
                        Ty::builtin(name).is_some()
                            || self.struct_id(name).is_some()
                            || (builtins::lookup(name).is_some()
                                && !self.functions.contains_key(name)
                                && !name.starts_with("texture")
                                && !name.starts_with("texel")
                                && !name.starts_with("shadow"))
                    }
                };
                constant_callee && args.iter().all(|a| self.is_constant(a))
            }
            ExprKind::Assign(..) | ExprKind::Comma(..) | ExprKind::List(_) => false,
        }
    }

    /// The declared type of a plain variable, without typing anything.
    fn static_type(&self, e: &Expr<'t>) -> Option<Ty<'t>> {
        match &e.kind {
            ExprKind::Ident(name) => self.lookup(name).map(|v| v.ty.clone()),
            _ => None,
        }
    }

    /// The type of a declarator's value: an expression's, or for a braced
    /// list the target's, once its elements are checked against it.
    fn initial_value(&mut self, init: &Expr<'t>, target: &Ty<'t>) -> Ty<'t> {
        let ExprKind::List(items) = &init.kind else {
            return self.expr(init);
        };
        if !self.pack420 {
            self.error(
                init.span,
                format!(
                    "initializer lists (`{{ … }}`) need GLSL 4.20 or `#extension {PACK420}`; write a constructor, `{target}(…)`"
                ),
            );
            return Ty::Unknown;
        }
        let expected: Vec<Ty<'t>> = match target {
            Ty::Array(element, size) => {
                let n = size.map_or(items.len(), |n| n as usize);
                vec![(**element).clone(); n]
            }
            Ty::Struct(id, _) => self.structs[*id as usize]
                .members
                .iter()
                .map(|(_, t)| t.clone())
                .collect(),
            Ty::Vector(scalar, n) => vec![Ty::Scalar(*scalar); *n as usize],
            Ty::Matrix(columns, rows) => vec![Ty::Vector(Scalar::Float, *rows); *columns as usize],
            Ty::Unknown => {
                for item in items {
                    self.initial_value(item, &Ty::Unknown);
                }
                return Ty::Unknown;
            }
            _ => {
                self.error(
                    init.span,
                    format!("a '{target}' cannot take an initializer list; only vectors, matrices, arrays and structs can"),
                );
                return Ty::Unknown;
            }
        };
        if items.len() != expected.len() {
            self.error(
                init.span,
                format!(
                    "the initializer list for '{target}' needs {} elements, got {}",
                    expected.len(),
                    items.len()
                ),
            );
            return Ty::Unknown;
        }
        for (item, want) in items.iter().zip(&expected) {
            let got = self.initial_value(item, want);
            if !converts(&got, want) {
                self.error(
                    item.span,
                    format!(
                        "cannot initialize an element of type '{want}' with a value of type '{got}'{}",
                        signedness_hint(&got, want)
                    ),
                );
            }
        }
        match target {
            Ty::Array(element, None) => Ty::Array(element.clone(), Some(items.len() as u64)),
            _ => target.clone(),
        }
    }

    /// A redeclaration of `name` made by the shader (not the built-in one).
    fn lookup_global_declared(&self, name: &str) -> Option<&Var<'t>> {
        self.scopes
            .first()?
            .iter()
            .skip(self.builtin_count)
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v)
    }

    /// `gl_FragCoord` and the `gl_PerVertex` block may be redeclared only
    /// before their first use.
    fn redeclared_after_use(&mut self, names: &[&str], what: &str, at: Tok) {
        if let Some(used) = names.iter().find(|n| self.used_builtins.contains(n)) {
            self.error(
                Span { lo: at, hi: at + 1 },
                format!("'{what}' is redeclared after '{used}' is used; redeclare it first"),
            );
        }
    }

    /// A name declared twice in one scope. Built-ins may be redeclared, and
    /// an unsized array may be redeclared with a size.
    fn redeclaration(&mut self, name: &'t str, at: Tok, ty: &Ty<'t>) {
        if name.starts_with("gl_") {
            return;
        }
        let Some(scope) = self.scopes.last() else {
            return;
        };
        let sizes_an_array = |old: &Ty| matches!((old, ty), (Ty::Array(_, None), Ty::Array(..)));
        if scope
            .iter()
            .any(|(n, v)| *n == name && !sizes_an_array(&v.ty))
        {
            self.error(
                Span { lo: at, hi: at + 1 },
                format!("'{name}' is already declared in this scope"),
            );
        }
    }

    fn function(&mut self, f: &Function<'t>) {
        self.return_qualifiers(f);
        let ret = self.type_of(&f.ret);
        let Some(body) = &f.body else {
            return;
        };
        self.scopes.push(Vec::new());
        for p in &f.params {
            self.qualifier_words(&p.qualifiers);
            let base = self.type_of(&p.ty);
            let ty = self.arrayed(base, &p.array);
            if let Some((name, at)) = p.name {
                let read_only = self.read_only(&p.qualifiers, false);
                self.redeclaration(name, at, &ty);
                self.declare_var(name, ty, read_only);
            }
        }
        self.ret = Some((ret, f.name));
        let structs = self.struct_names.len();
        for s in body {
            self.statement(s);
        }
        self.struct_names.truncate(structs);
        self.ret = None;
        self.scopes.pop();
    }

    /// A definition's parameters are qualified as its prototype's (`const`,
    /// `in`, `out`, `inout`; Mesa: "qualifiers don't match prototype").
    fn prototype_qualifiers(&mut self, unit: &Unit<'t>) {
        let key = |f: &Function<'t>| -> Option<Vec<(&'t str, usize)>> {
            f.params
                .iter()
                .map(|p| match p.ty.kind {
                    TypeKind::Named(n) => Some((n, p.ty.array.len() + p.array.len())),
                    _ => None,
                })
                .collect()
        };
        let words = |p: &syntax::Param<'t>| {
            let mut w: Vec<&str> = p
                .qualifiers
                .words
                .iter()
                .map(|(w, _)| *w)
                .filter(|w| matches!(*w, "const" | "out" | "inout"))
                .collect();
            w.sort_unstable();
            w
        };
        let mut prototypes: Vec<&Function<'t>> = Vec::new();
        for item in &unit.items {
            let External::Function(f) = item else {
                continue;
            };
            let Some(k) = key(f) else {
                continue;
            };
            let earlier = prototypes
                .iter()
                .find(|p| p.name == f.name && key(p).as_ref() == Some(&k))
                .copied();
            match earlier {
                Some(proto) => {
                    for (a, b) in proto.params.iter().zip(&f.params) {
                        if words(a) != words(b) {
                            self.error(
                                b.span,
                                format!(
                                    "parameter {} of '{}' is qualified otherwise than in its prototype",
                                    b.name.map_or("".to_string(), |(n, _)| format!("'{n}'")),
                                    f.name
                                ),
                            );
                            break;
                        }
                    }
                }
                None if f.body.is_none() => prototypes.push(f),
                None => {}
            }
        }
    }

    /// Only a precision may qualify a function's return type (Mesa: "return
    /// type has qualifiers"). Qualifiers before a function are most often a
    /// statement above whose `;` was dropped (`layout(std140) uniform`).
    fn return_qualifiers(&mut self, f: &Function<'t>) {
        let q = &f.qualifiers;
        let precision = |w: &str| matches!(w, "highp" | "mediump" | "lowp" | "precise");
        let mut wrong: Vec<(Span, &str)> = q
            .layout_spans
            .iter()
            .map(|&s| (s, "layout(…)"))
            .chain(
                q.words
                    .iter()
                    .filter(|(w, _)| !precision(w))
                    .map(|&(w, at)| (Span { lo: at, hi: at + 1 }, w)),
            )
            .collect();
        wrong.sort_by_key(|(s, _)| s.lo);
        let (Some((first, _)), Some((last, _))) = (wrong.first(), wrong.last()) else {
            return;
        };
        let names: Vec<&str> = wrong.iter().map(|&(_, n)| n).collect();
        self.error(
            Span {
                lo: first.lo,
                hi: last.hi,
            },
            format!(
                "only a precision can qualify the return type of `{}` (here `{}`); if these qualifiers end a declaration above, it needs a `;`",
                f.name,
                names.join(" ")
            ),
        );
    }

    fn block(&mut self, body: &[Stmt<'t>]) {
        self.scopes.push(Vec::new());
        let structs = self.struct_names.len();
        for s in body {
            self.statement(s);
        }
        self.struct_names.truncate(structs);
        self.scopes.pop();
    }

    fn condition(&mut self, e: &Expr<'t>, what: &str) {
        let ty = self.expr(e);
        if !ty.is_unknown() && ty != Ty::Scalar(Scalar::Bool) {
            self.error(
                e.span,
                format!("the condition of {what} must be a 'bool', not '{ty}'"),
            );
        }
    }

    fn statement(&mut self, s: &Stmt<'t>) {
        match s {
            Stmt::Declaration(d) => self.declaration(d, false),
            Stmt::Expr(e) => {
                self.expr(e);
            }
            Stmt::Block(body) => self.block(body),
            Stmt::If {
                cond,
                then,
                otherwise,
            } => {
                self.condition(cond, "'if'");
                self.block(std::slice::from_ref(then));
                if let Some(o) = otherwise {
                    self.block(std::slice::from_ref(o));
                }
            }
            Stmt::For {
                init,
                cond,
                step,
                body,
            } => {
                self.scopes.push(Vec::new());
                if let Some(i) = init {
                    self.statement(i);
                }
                if let Some(c) = cond {
                    self.condition(c, "'for'");
                }
                if let Some(st) = step {
                    self.expr(st);
                }
                self.block(std::slice::from_ref(body));
                self.scopes.pop();
            }
            Stmt::While { cond, body } => {
                self.condition(cond, "'while'");
                self.block(std::slice::from_ref(body));
            }
            Stmt::DoWhile { body, cond } => {
                self.block(std::slice::from_ref(body));
                self.condition(cond, "'do-while'");
            }
            Stmt::Switch { selector, body } => {
                let ty = self.expr(selector);
                let integer = matches!(ty, Ty::Scalar(Scalar::Int | Scalar::Uint));
                if !ty.is_unknown() && !integer {
                    self.error(
                        selector.span,
                        format!("a switch selector must be a scalar int or uint, not '{ty}'"),
                    );
                }
                self.switches.push(if integer { ty } else { Ty::Unknown });
                self.block(body);
                self.switches.pop();
            }
            Stmt::Case(Some(e), _) => {
                let label = self.expr(e);
                let selector = self.switches.last().cloned().unwrap_or(Ty::Unknown);
                if !label.is_unknown() && !selector.is_unknown() && label != selector {
                    self.error(
                        e.span,
                        format!(
                            "a case label of type '{label}' does not match the '{selector}' selector"
                        ),
                    );
                }
            }
            Stmt::Return(value, span) => {
                let Some((ret, name)) = self.ret.clone() else {
                    return;
                };
                match value {
                    Some(e) => {
                        let ty = self.expr(e);
                        if ret == Ty::Void {
                            self.error(
                                e.span,
                                format!("'{name}' returns void, so 'return' cannot give a value"),
                            );
                        } else if !converts(&ty, &ret) {
                            self.error(
                                e.span,
                                format!(
                                    "cannot return a value of type '{ty}' from '{name}', which returns '{ret}'"
                                ),
                            );
                        }
                    }
                    None if ret != Ty::Void && !ret.is_unknown() => {
                        self.error(
                            *span,
                            format!("'{name}' must return a value of type '{ret}'"),
                        );
                    }
                    None => {}
                }
            }
            Stmt::Case(None, _)
            | Stmt::Break(_)
            | Stmt::Continue(_)
            | Stmt::Discard(_)
            | Stmt::Empty => {}
        }
    }

    /// Notes a valid construct naga cannot read (see [`UnitReport::beyond_naga`]).
    fn beyond_naga(&mut self, span: Span, what: &'static str, rewrite: Rewrite) {
        self.beyond_naga.push(BeyondNaga {
            what,
            span,
            rewrite,
        });
    }

    /// The type of an expression; errors are reported and give `Unknown`,
    /// so one mistake is reported once.
    /// Recursion runs through this function alone, whose frame stays
    /// small: what each kind of expression checks once its operands are
    /// typed lives in a function of its own (a long `.x.x.x…` chain nests
    /// as deep as it is long).
    fn expr(&mut self, e: &Expr<'t>) -> Ty<'t> {
        match &e.kind {
            ExprKind::Int(_) => Ty::Scalar(Scalar::Int),
            ExprKind::Uint(_) => Ty::Scalar(Scalar::Uint),
            ExprKind::Float(_) => Ty::Scalar(Scalar::Float),
            ExprKind::Bool(_) => Ty::Scalar(Scalar::Bool),
            ExprKind::Ident(name) => self.identifier(name, e.span),
            ExprKind::Unary(op, operand) => {
                let ty = self.expr(operand);
                if matches!(
                    op,
                    UnOp::PreInc | UnOp::PreDec | UnOp::PostInc | UnOp::PostDec
                ) {
                    self.written(operand);
                }
                self.unary(*op, ty, e.span)
            }
            ExprKind::Binary(op, a, b) => {
                let ta = self.expr(a);
                let tb = self.expr(b);
                self.binary(*op, ta, tb, e.span)
            }
            ExprKind::Assign(op, target, value) => {
                let tt = self.expr(target);
                self.written(target);
                let tv = self.expr(value);
                self.column_swizzle_write(*op, target, value);
                let member = |e: &Expr| matches!(e.kind, ExprKind::Field(..));
                if member(target) != member(value) && member_array_strides_differ(&tt) {
                    self.beyond_naga(e.span, MEMBER_ARRAY, Rewrite::NotMade);
                }
                self.assigned(*op, target, value, tt, tv, e.span)
            }
            ExprKind::Ternary(cond, a, b) => {
                self.condition(cond, "'?:'");
                let ta = self.expr(a);
                let tb = self.expr(b);
                self.chosen(ta, tb, e.span)
            }
            ExprKind::Comma(a, b) => {
                self.expr(a);
                self.expr(b)
            }
            ExprKind::Index(base, index) => {
                let tb = self.expr(base);
                let ti = self.expr(index);
                if let Ty::Matrix(_, rows) = tb {
                    self.matrix_columns.push((e.span, rows));
                }
                self.indexed(base, index, tb, ti)
            }
            ExprKind::Length(base) => {
                let of = self.expr(base);
                self.length_of(e, base, of)
            }
            // Only a declarator's value may be a list (`initial_value`).
            ExprKind::List(_) => Ty::Unknown,
            ExprKind::Field(base, name, at) => {
                let tb = self.expr(base);
                self.member(base, name, *at, tb)
            }
            ExprKind::Call { callee, args } => self.call(callee, args, e.span),
        }
    }

    /// naga's GLSL front end cannot write through a swizzle of a matrix's
    /// column (`m[3].xyz = p;`, `m[3].x += 1.0;`: "Can't lookup field"),
    /// valid GLSL that reads it fine. One component becomes an index
    /// (`m[3][0]`); components in order become the whole column
    /// (`m[3] = vec4(p, m[3].w)`), when the column's expression is a plain
    /// name and index that can be read twice. Anything else is left to the
    /// driver (`unchecked`).
    fn column_swizzle_write(&mut self, op: Option<BinOp>, target: &Expr<'t>, value: &Expr<'t>) {
        let ExprKind::Field(column, swizzle, _) = &target.kind else {
            return;
        };
        let Some(&(_, rows)) = self
            .matrix_columns
            .iter()
            .find(|(span, _)| *span == column.span)
        else {
            return;
        };
        // Not a swizzle of the column: the checker reports the field.
        let (Ok(_), Some(set)) = (self::swizzle(swizzle, rows), swizzle_set(swizzle)) else {
            return;
        };
        let picked: Vec<usize> = swizzle.chars().filter_map(|c| set.find(c)).collect();
        let tail = Span {
            lo: column.span.hi,
            hi: target.span.hi,
        };
        let what = "a write through a swizzle of a matrix column";
        if let [one] = picked[..] {
            let text = format!("[{one}]");
            self.beyond_naga(target.span, what, Rewrite::Replace { span: tail, text });
            return;
        }
        let first = picked[0];
        let in_order = picked.iter().enumerate().all(|(i, &c)| c == first + i);
        let (Some(a), true) = (plain_text(column), in_order) else {
            self.beyond_naga(target.span, what, Rewrite::NotMade);
            return;
        };
        let letters: Vec<char> = set.chars().collect();
        let component = |i: usize| format!("{a}.{}", letters[i]);
        let before: Vec<String> = (0..first).map(component).collect();
        let after: Vec<String> = (first + picked.len()..rows as usize)
            .map(component)
            .collect();
        let open = match op {
            None => "(".to_string(),
            Some(op) => format!("{a}.{swizzle} {} (", op.symbol()),
        };
        let lead = if before.is_empty() {
            String::new()
        } else {
            before.join(", ") + ", "
        };
        let trail = if after.is_empty() {
            String::new()
        } else {
            ", ".to_string() + &after.join(", ")
        };
        let rewrite = Rewrite::Splice {
            replace: Span {
                lo: target.span.lo,
                hi: value.span.lo,
            },
            text: format!("{a} = vec{rows}({lead}{open}"),
            after: value.span,
            close: format!("){trail})"),
        };
        self.beyond_naga(target.span, what, rewrite);
    }

    #[inline(never)]
    fn assigned(
        &mut self,
        op: Option<BinOp>,
        target: &Expr<'t>,
        value: &Expr<'t>,
        tt: Ty<'t>,
        tv: Ty<'t>,
        span: Span,
    ) -> Ty<'t> {
        let result = match op {
            Some(op) => self.binary(op, tt.clone(), tv, span),
            None => tv,
        };
        if !converts(&result, &tt) {
            let what = match lvalue_text(target) {
                Some(text) => format!("'{text}'"),
                None => "the target".to_string(),
            };
            self.error(
                value.span,
                format!(
                    "cannot assign a value of type '{result}' to {what} of type '{tt}'{}",
                    signedness_hint(&result, &tt)
                ),
            );
        }
        tt
    }

    /// The type of `c ? a : b`.
    #[inline(never)]
    fn chosen(&mut self, ta: Ty<'t>, tb: Ty<'t>, span: Span) -> Ty<'t> {
        if converts(&tb, &ta) {
            if ta.is_unknown() { tb } else { ta }
        } else if converts(&ta, &tb) {
            tb
        } else {
            self.error(
                span,
                format!("the two sides of '?:' have different types, '{ta}' and '{tb}'"),
            );
            Ty::Unknown
        }
    }

    #[inline(never)]
    fn indexed(&mut self, base: &Expr<'t>, index: &Expr<'t>, tb: Ty<'t>, ti: Ty<'t>) -> Ty<'t> {
        if !ti.is_unknown() && !matches!(ti, Ty::Scalar(Scalar::Int | Scalar::Uint)) {
            self.error(
                index.span,
                format!("an index must be an 'int' or 'uint', not '{ti}'"),
            );
        }
        // The built-in is sized by a redeclaration, or by the
        // constant indices it is used with (GLSL 1.30–3.30).
        if let (ExprKind::Ident("gl_ClipDistance"), Ty::Array(_, None)) = (&base.kind, &tb) {
            match self.const_int(index) {
                None if !ti.is_unknown() => self.error(
                    index.span,
                    "'gl_ClipDistance' has no size, so its indices must be constant; redeclare it with one first (`out float gl_ClipDistance[N];`)",
                ),
                Some(i) if i >= MAX_CLIP_DISTANCES => self.error(
                    index.span,
                    format!("index {i} is out of bounds for 'gl_ClipDistance', which has at most gl_MaxClipDistances ({MAX_CLIP_DISTANCES})"),
                ),
                _ => {}
            }
        }
        // Before GLSL 4.00, arrays of samplers and of uniform blocks
        // take constant indices only.
        let what = match &tb {
            Ty::Array(element, _) => match **element {
                Ty::Sampler(_) => Some("arrays of samplers"),
                Ty::Struct(id, _) if self.uniform_blocks.contains(&id) => {
                    Some("arrays of uniform blocks")
                }
                _ => None,
            },
            _ => None,
        };
        if let Some(what) = what
            && self.version < 400
            && !self.is_constant(index)
        {
            self.error(
                index.span,
                format!("{what} may be indexed only with constant expressions before GLSL 4.00"),
            );
        }
        // A constant index past a vector's or matrix's size, or an
        // array's declared one.
        let count = match tb {
            Ty::Vector(_, n) => Some((u64::from(n), "components")),
            Ty::Matrix(c, _) => Some((u64::from(c), "columns")),
            _ => None,
        };
        if let (Some((n, what)), Some(i)) = (count, self.const_int(index))
            && i >= n
        {
            self.error(
                index.span,
                format!("index {i} is out of bounds for a '{tb}', which has {n} {what}"),
            );
            return Ty::Unknown;
        }
        if let (Ty::Array(_, Some(n)), Some(i)) = (&tb, self.const_int(index))
            && i >= *n
        {
            let name = lvalue_text(base).unwrap_or_else(|| "the array".into());
            self.error(
                index.span,
                format!("index {i} is out of bounds for `{name}`, whose size is {n}"),
            );
            return Ty::Unknown;
        }
        match tb {
            Ty::Array(elem, _) => *elem,
            Ty::Vector(s, _) => Ty::Scalar(s),
            Ty::Matrix(_, r) => Ty::Vector(Scalar::Float, r),
            Ty::Scalar(_) => {
                self.error(base.span, format!("cannot index a value of type '{tb}'"));
                Ty::Unknown
            }
            _ => Ty::Unknown,
        }
    }

    #[inline(never)]
    fn length_of(&mut self, e: &Expr<'t>, base: &Expr<'t>, of: Ty<'t>) -> Ty<'t> {
        if let (ExprKind::Ident("gl_ClipDistance"), Ty::Array(_, None)) = (&base.kind, &of) {
            self.error(
                e.span,
                "'gl_ClipDistance' has no size until it is redeclared with one; `.length()` needs a sized array",
            );
        }
        if let Ty::Vector(_, n) | Ty::Matrix(n, _) = of {
            if self.pack420 {
                // A constant: the components of a vector, the columns of a matrix.
                let rewrite = Rewrite::Replace {
                    span: e.span,
                    text: n.to_string(),
                };
                self.beyond_naga(e.span, "`.length()` of a vector or matrix", rewrite);
            } else {
                self.error(
                    e.span,
                    format!("`.length()` of a '{of}' needs GLSL 4.20 or `#extension {PACK420}`; before, only arrays have it"),
                );
            }
        }
        Ty::Scalar(Scalar::Int)
    }

    #[inline(never)]
    fn member(&mut self, base: &Expr<'t>, name: &'t str, at: Tok, tb: Ty<'t>) -> Ty<'t> {
        let span = Span { lo: at, hi: at + 1 };
        if let (Ty::Scalar(scalar), true) = (&tb, self.pack420) {
            return self.scalar_swizzle(*scalar, base.span, name, span);
        }
        self.field(tb, name, span)
    }

    fn identifier(&mut self, name: &'t str, span: Span) -> Ty<'t> {
        if name.starts_with("gl_") && !self.used_builtins.contains(&name) {
            self.used_builtins.push(name);
        }
        if let Some(v) = self.lookup(name) {
            return v.ty.clone();
        }
        if name.starts_with("gl_") {
            // Built-in variables and constants the checker does not list:
            // the lint and naga judge them.
            return if name.starts_with("gl_Max") {
                Ty::Scalar(Scalar::Int)
            } else {
                Ty::Unknown
            };
        }
        let candidates: Vec<&str> = self
            .scopes
            .iter()
            .flat_map(|s| s.iter().map(|(n, _)| *n))
            .collect();
        let mut message = format!("unknown identifier '{name}'");
        if let Some(best) = nearest(name, candidates.iter().copied()) {
            message += &format!("; did you mean '{best}'?");
        }
        self.error(span, message);
        Ty::Unknown
    }

    fn field(&mut self, base: Ty<'t>, name: &'t str, span: Span) -> Ty<'t> {
        match base {
            Ty::Vector(s, n) => match swizzle(name, n) {
                Ok(1) => Ty::Scalar(s),
                Ok(len) => Ty::Vector(s, len),
                Err(SwizzleError::PastSize(c)) => {
                    self.error(
                        span,
                        format!(
                            "swizzle '.{name}' reaches past the end of a '{base}': '{c}' needs more than {n} components"
                        ),
                    );
                    Ty::Unknown
                }
                Err(SwizzleError::TooLong) => {
                    self.error(
                        span,
                        format!("swizzle '.{name}' is longer than four components"),
                    );
                    Ty::Unknown
                }
                Err(SwizzleError::MixedSets) => {
                    self.error(
                        span,
                        format!("swizzle '.{name}' mixes letters of the sets xyzw, rgba and stpq"),
                    );
                    Ty::Unknown
                }
                Err(SwizzleError::NotASwizzle) => {
                    self.error(span, format!("'{base}' has no field '{name}'"));
                    Ty::Unknown
                }
            },
            Ty::Scalar(_) if swizzle(name, 4).is_ok() => {
                self.error(
                    span,
                    format!("swizzling a '{base}' (`.{name}`) needs GLSL 4.20 or `#extension {PACK420}`; write a constructor"),
                );
                Ty::Unknown
            }
            Ty::Struct(id, sname) => {
                let info = &self.structs[id as usize];
                if let Some((_, ty)) = info.members.iter().find(|(m, _)| *m == name) {
                    return ty.clone();
                }
                let names: Vec<&str> = info.members.iter().map(|(m, _)| *m).collect();
                let mut message = format!("'{sname}' has no member '{name}'");
                if let Some(best) = nearest(name, names.into_iter()) {
                    message += &format!("; did you mean '{best}'?");
                }
                self.error(span, message);
                Ty::Unknown
            }
            Ty::Matrix(_, rows) => {
                let hint = if swizzle(name, rows).is_ok() {
                    format!(": a matrix is indexed by column first (`m[0].{name}`)")
                } else {
                    String::new()
                };
                self.error(span, format!("'{base}' has no field '{name}'{hint}"));
                Ty::Unknown
            }
            Ty::Scalar(_) | Ty::Sampler(_) | Ty::Void | Ty::Array(..) => {
                self.error(span, format!("'{base}' has no field '{name}'"));
                Ty::Unknown
            }
            Ty::Unknown => Ty::Unknown,
        }
    }

    /// `s.x`, `s.xxx` on a scalar `s` (GLSL 4.20, 420pack): said to naga
    /// as `s` and `vec3(s)`.
    fn scalar_swizzle(&mut self, scalar: Scalar, base: Span, name: &str, at: Span) -> Ty<'t> {
        let len = match swizzle(name, 1) {
            Ok(len) => len,
            Err(_) => {
                let ty = Ty::Scalar(scalar);
                self.error(
                    at,
                    format!("'{ty}' has no field '{name}': a scalar's only component is x, r or s"),
                );
                return Ty::Unknown;
            }
        };
        let tail = Span {
            lo: base.hi,
            hi: at.hi,
        };
        let (ty, rewrite) = if len == 1 {
            let rewrite = Rewrite::Replace {
                span: tail,
                text: String::new(),
            };
            (Ty::Scalar(scalar), rewrite)
        } else {
            let ty = Ty::Vector(scalar, len);
            let rewrite = Rewrite::Wrap {
                base,
                tail,
                open: format!("{ty}("),
                close: ")".into(),
            };
            (ty, rewrite)
        };
        self.beyond_naga(at, "a swizzle of a scalar", rewrite);
        ty
    }

    fn unary(&mut self, op: UnOp, ty: Ty<'t>, span: Span) -> Ty<'t> {
        if ty.is_unknown() {
            return Ty::Unknown;
        }
        let ok = match op {
            UnOp::Not => ty == Ty::Scalar(Scalar::Bool),
            UnOp::BitNot => {
                matches!(ty.scalar(), Some(Scalar::Int | Scalar::Uint))
                    && !matches!(ty, Ty::Matrix(..))
            }
            _ => matches!(
                ty.scalar(),
                Some(Scalar::Float | Scalar::Int | Scalar::Uint)
            ),
        };
        if ok {
            ty
        } else {
            let symbol = match op {
                UnOp::Neg => "-",
                UnOp::Plus => "+",
                UnOp::Not => "!",
                UnOp::BitNot => "~",
                UnOp::PreInc | UnOp::PostInc => "++",
                UnOp::PreDec | UnOp::PostDec => "--",
            };
            self.error(span, format!("'{symbol}' cannot take '{ty}'"));
            Ty::Unknown
        }
    }

    fn binary(&mut self, op: BinOp, a: Ty<'t>, b: Ty<'t>, span: Span) -> Ty<'t> {
        if a.is_unknown() || b.is_unknown() {
            return match op {
                BinOp::Less
                | BinOp::Greater
                | BinOp::LessEq
                | BinOp::GreaterEq
                | BinOp::Eq
                | BinOp::NotEq
                | BinOp::And
                | BinOp::Or
                | BinOp::Xor => Ty::Scalar(Scalar::Bool),
                _ => Ty::Unknown,
            };
        }
        match binary_type(op, &a, &b) {
            BinaryType::Ok(t) => t,
            BinaryType::Signedness => {
                self.error(
                    span,
                    format!(
                        "cannot convert between '{a}' and '{b}' implicitly in '{}' (GLSL 1.30–3.30); write '{b}(…)' or '{a}(…)'",
                        op.symbol()
                    ),
                );
                Ty::Unknown
            }
            BinaryType::FloatRemainder => {
                let float = if a.scalar() == Some(Scalar::Float) {
                    &a
                } else {
                    &b
                };
                self.error(
                    span,
                    format!("`%` needs integer operands, not '{float}'; use mod() for floats"),
                );
                Ty::Unknown
            }
            BinaryType::Bad => {
                self.error(
                    span,
                    format!("'{}' cannot take '{a}' and '{b}'", op.symbol()),
                );
                Ty::Unknown
            }
        }
    }

    fn call(&mut self, callee: &Callee<'t>, args: &[Expr<'t>], span: Span) -> Ty<'t> {
        let types: Vec<Ty<'t>> = args.iter().map(|a| self.expr(a)).collect();
        if let Callee::Name(name, _) = callee
            && self.functions.contains_key(name)
        {
            for (arg, t) in args.iter().zip(&types) {
                if matches!(arg.kind, ExprKind::Field(..)) && member_array_strides_differ(t) {
                    self.beyond_naga(arg.span, MEMBER_ARRAY, Rewrite::NotMade);
                }
            }
        }
        if let Callee::Name(name, _) = callee
            && !self.functions.contains_key(name)
            && let Some(&(_, at)) = OFFSET_ARGUMENT.iter().find(|(f, _)| f == name)
            && let Some(offset) = args.get(at)
            && !self.is_constant(offset)
        {
            self.error(
                offset.span,
                format!("the offset of `{name}` must be a constant expression"),
            );
        }
        match callee {
            Callee::Array(spec) => {
                let ty = self.type_of(spec);
                let Ty::Array(elem, size) = ty else {
                    return Ty::Unknown;
                };
                if let Some(n) = size
                    && n != types.len() as u64
                {
                    self.error(
                        span,
                        format!("'{elem}[{n}](...)' needs {n} elements, got {}", types.len()),
                    );
                    return Ty::Unknown;
                }
                for (arg, t) in args.iter().zip(&types) {
                    if !converts(t, &elem) {
                        self.error(
                            arg.span,
                            format!("an element of '{elem}[]' cannot be a '{t}'"),
                        );
                        return Ty::Unknown;
                    }
                }
                Ty::Array(elem, Some(types.len() as u64))
            }
            Callee::Name(name, at) => {
                let name_span = Span {
                    lo: *at,
                    hi: *at + 1,
                };
                if let Some(ty) = Ty::builtin(name) {
                    return self.constructor(ty, args, &types, span);
                }
                if let Some(id) = self.struct_id(name) {
                    return self.struct_constructor(id, name, args, &types, span);
                }
                if let Some(sigs) = self.functions.get(name).cloned() {
                    // A user function named like a built-in (older GLSL let
                    // shaders overload them): either may take the call.
                    if builtins::is_known_name(name) {
                        let fits_builtin = builtins::lookup(name)
                            .is_none_or(|b| builtins::resolve(b, &types).is_some());
                        let fits_user = sigs.iter().any(|s| s.takes(&types));
                        if fits_builtin && !fits_user {
                            return builtins::lookup(name)
                                .and_then(|b| builtins::resolve(b, &types))
                                .unwrap_or(Ty::Unknown);
                        }
                    }
                    return self.user_call(name, &sigs, &types, span);
                }
                if let Some(b) = builtins::lookup(name) {
                    return self.builtin_call(name, b, &types, span);
                }
                if builtins::is_known_name(name) || name.starts_with("gl_") {
                    return Ty::Unknown;
                }
                let mut candidates: Vec<&str> = builtins::names().collect();
                candidates.extend(self.functions.keys().copied());
                let mut message = format!("unknown function '{name}'");
                if let Some(best) = nearest(name, candidates.into_iter()) {
                    message += &format!("; did you mean '{best}'?");
                }
                self.error(name_span, message);
                Ty::Unknown
            }
        }
    }

    fn constructor(
        &mut self,
        ty: Ty<'t>,
        args: &[Expr<'t>],
        types: &[Ty<'t>],
        span: Span,
    ) -> Ty<'t> {
        if types.iter().any(Ty::is_unknown) {
            return ty;
        }
        let Some(needed) = ty.components() else {
            return if matches!(ty, Ty::Sampler(_) | Ty::Void) {
                Ty::Unknown
            } else {
                ty
            };
        };
        for (arg, t) in args.iter().zip(types) {
            if t.components().is_none() {
                self.error(arg.span, format!("'{ty}(...)' cannot take a '{t}'"));
                return Ty::Unknown;
            }
        }
        if types.is_empty() {
            self.error(span, format!("'{ty}(...)' needs arguments"));
            return Ty::Unknown;
        }
        let got: u32 = types.iter().filter_map(Ty::components).sum();
        // One scalar fills a vector or a matrix's diagonal; one matrix
        // converts to another; a scalar takes a vector's first component.
        // Any other single argument must have the components (`vec4(v3)`
        // is an error; naga even folds a constant one without complaint).
        if types.len() == 1 {
            let enough = match (&ty, &types[0]) {
                (_, Ty::Scalar(_)) | (Ty::Scalar(_), _) | (Ty::Matrix(..), Ty::Matrix(..)) => true,
                _ => got >= needed,
            };
            if !enough {
                self.error(
                    span,
                    format!("'{ty}(...)' needs {needed} components, got {got}"),
                );
                return Ty::Unknown;
            }
            // naga takes no single vector for a matrix: `mat2(v)` of a
            // `vec4` is said as its two columns.
            if let (Ty::Matrix(..), Ty::Vector(..)) = (&ty, &types[0]) {
                let what = "a matrix built from one vector";
                let arg = &args[0];
                let rewrite = match (plain_text(arg), &ty) {
                    (Some(a), Ty::Matrix(2, 2)) => Rewrite::Replace {
                        span: arg.span,
                        text: format!("{a}.xy, {a}.zw"),
                    },
                    _ => Rewrite::NotMade,
                };
                self.beyond_naga(arg.span, what, rewrite);
            }
            return ty;
        }
        if got < needed {
            self.error(
                span,
                format!("'{ty}(...)' needs {needed} components, got {got}"),
            );
            return Ty::Unknown;
        }
        // The last argument may be used in part; one past the components
        // needed is an error (matrices are left to naga).
        if !matches!(ty, Ty::Matrix(..)) {
            let mut used = 0;
            for (i, t) in types.iter().enumerate() {
                used += t.components().unwrap_or(0);
                if used >= needed && i + 1 < types.len() {
                    self.error(
                        args[i + 1].span,
                        format!("too many arguments to the '{ty}' constructor"),
                    );
                    return Ty::Unknown;
                }
            }
        }
        ty
    }

    fn struct_constructor(
        &mut self,
        id: u32,
        name: &'t str,
        args: &[Expr<'t>],
        types: &[Ty<'t>],
        span: Span,
    ) -> Ty<'t> {
        let members = self.structs[id as usize].members.clone();
        if members.len() != types.len() {
            self.error(
                span,
                format!(
                    "'{name}(...)' needs {} arguments, one per member, got {}",
                    members.len(),
                    types.len()
                ),
            );
            return Ty::Unknown;
        }
        for ((arg, t), (m, mt)) in args.iter().zip(types).zip(&members) {
            if !converts(t, mt) {
                self.error(
                    arg.span,
                    format!("member '{m}' of '{name}' is a '{mt}', not a '{t}'"),
                );
                return Ty::Unknown;
            }
            if member_array_strides_differ(mt) {
                self.beyond_naga(arg.span, MEMBER_ARRAY, Rewrite::NotMade);
            }
        }
        Ty::Struct(id, name)
    }

    fn user_call(
        &mut self,
        name: &str,
        sigs: &[Signature<'t>],
        types: &[Ty<'t>],
        span: Span,
    ) -> Ty<'t> {
        if let Some(s) = sigs.iter().find(|s| {
            s.params.iter().zip(types).all(|(p, t)| p == t) && s.params.len() == types.len()
        }) {
            return s.ret.clone();
        }
        let matching: Vec<&Signature> = sigs.iter().filter(|s| s.takes(types)).collect();
        match matching.as_slice() {
            [one] => one.ret.clone(),
            [] => {
                let candidates = sigs
                    .iter()
                    .map(|s| format!("{name}({})", list(&s.params)))
                    .collect::<Vec<_>>();
                self.findings.push(Finding {
                    span,
                    message: format!("no overload of '{name}' takes ({})", list(types)),
                    notes: vec![format!("candidates: {}", candidates.join(", "))],
                });
                Ty::Unknown
            }
            // GLSL 1.30–3.30: a call that conversions fit to more than one
            // overload is an error (4.00 added ranking rules).
            several if self.version < 400 && !types.iter().any(Ty::is_unknown) => {
                let candidates = several
                    .iter()
                    .map(|s| format!("{name}({})", list(&s.params)))
                    .collect::<Vec<_>>();
                self.findings.push(Finding {
                    span,
                    message: format!(
                        "the call '{name}({})' is ambiguous: conversions fit more than one overload",
                        list(types)
                    ),
                    notes: vec![format!("candidates: {}", candidates.join(", "))],
                });
                Ty::Unknown
            }
            _ => Ty::Unknown,
        }
    }

    fn builtin_call(&mut self, name: &str, b: &Builtin, types: &[Ty<'t>], span: Span) -> Ty<'t> {
        if types.iter().any(Ty::is_unknown) {
            // Still check the count when every overload disagrees with it.
            if b.overloads.iter().all(|o| o.params.len() != types.len()) {
                self.no_overload(name, b, types, span);
            }
            return Ty::Unknown;
        }
        if let Some(ret) = builtins::resolve(b, types) {
            return ret;
        }
        self.no_overload(name, b, types, span);
        Ty::Unknown
    }

    fn no_overload(&mut self, name: &str, b: &Builtin, types: &[Ty<'t>], span: Span) {
        let args = types
            .iter()
            .map(|t| {
                if t.is_unknown() {
                    "...".into()
                } else {
                    t.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join(", ");
        let candidates = b
            .overloads
            .iter()
            .map(|o| format!("{name}({})", o.params.join(", ")))
            .collect::<Vec<_>>();
        self.findings.push(Finding {
            span,
            message: format!("no overload of '{name}' takes ({args})"),
            notes: vec![format!("candidates: {}", candidates.join(", "))],
        });
    }
}

/// How the user wrote an assignment's target (`light.color`, `w[i]`).
fn lvalue_text(e: &Expr) -> Option<String> {
    match &e.kind {
        ExprKind::Ident(n) => Some((*n).to_string()),
        ExprKind::Field(base, name, _) => Some(format!("{}.{name}", lvalue_text(base)?)),
        ExprKind::Index(base, index) => {
            let i = match &index.kind {
                ExprKind::Int(v) | ExprKind::Uint(v) => v.to_string(),
                ExprKind::Ident(n) => (*n).to_string(),
                _ => "…".to_string(),
            };
            Some(format!("{}[{i}]", lvalue_text(base)?))
        }
        _ => None,
    }
}

fn list(types: &[Ty]) -> String {
    types
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

enum BinaryType<'t> {
    Ok(Ty<'t>),
    Bad,
    /// int beside uint: no implicit conversion before GLSL 4.00.
    Signedness,
    /// `%` with a float operand.
    FloatRemainder,
}

/// The result of `a op b` under GLSL 1.30–3.30's rules.
fn binary_type<'t>(op: BinOp, a: &Ty<'t>, b: &Ty<'t>) -> BinaryType<'t> {
    use BinaryType::{Bad, Ok as Fine, Signedness};
    let bool_ = Ty::Scalar(Scalar::Bool);
    match op {
        BinOp::And | BinOp::Or | BinOp::Xor => {
            if *a == bool_ && *b == bool_ {
                Fine(bool_)
            } else {
                Bad
            }
        }
        BinOp::Eq | BinOp::NotEq => {
            if converts(a, b) || converts(b, a) {
                Fine(bool_)
            } else {
                Bad
            }
        }
        BinOp::Less | BinOp::Greater | BinOp::LessEq | BinOp::GreaterEq => match (a, b) {
            (Ty::Scalar(x), Ty::Scalar(y)) if *x != Scalar::Bool && *y != Scalar::Bool => {
                match unify(*x, *y) {
                    Some(_) => Fine(bool_),
                    None => Signedness,
                }
            }
            _ => Bad,
        },
        _ => {
            let integer_only = matches!(
                op,
                BinOp::Rem | BinOp::Shl | BinOp::Shr | BinOp::BitAnd | BinOp::BitOr | BinOp::BitXor
            );
            let (Some(sa), Some(sb)) = (a.scalar(), b.scalar()) else {
                return Bad;
            };
            if sa == Scalar::Bool || sb == Scalar::Bool {
                return Bad;
            }
            if integer_only {
                if sa == Scalar::Float || sb == Scalar::Float {
                    return if op == BinOp::Rem {
                        BinaryType::FloatRemainder
                    } else {
                        Bad
                    };
                }
                if matches!(op, BinOp::Shl | BinOp::Shr) {
                    // Shifts keep the left type; signedness may differ.
                    return match (a, b) {
                        (Ty::Vector(_, n), Ty::Vector(_, m)) if n != m => Bad,
                        (Ty::Scalar(_), Ty::Vector(..)) => Bad,
                        _ => Fine(a.clone()),
                    };
                }
            }
            let Some(s) = unify(sa, sb) else {
                return Signedness;
            };
            match (a, b) {
                (Ty::Scalar(_), Ty::Scalar(_)) => Fine(Ty::Scalar(s)),
                (Ty::Scalar(_), Ty::Vector(_, n)) | (Ty::Vector(_, n), Ty::Scalar(_)) => {
                    Fine(Ty::Vector(s, *n))
                }
                (Ty::Vector(_, n), Ty::Vector(_, m)) if n == m => Fine(Ty::Vector(s, *n)),
                (Ty::Matrix(c, r), Ty::Scalar(_)) | (Ty::Scalar(_), Ty::Matrix(c, r))
                    if !integer_only =>
                {
                    Fine(Ty::Matrix(*c, *r))
                }
                (Ty::Matrix(c1, r1), Ty::Matrix(c2, r2)) if op == BinOp::Mul => {
                    if c1 == r2 {
                        Fine(Ty::Matrix(*c2, *r1))
                    } else {
                        Bad
                    }
                }
                (Ty::Matrix(c1, r1), Ty::Matrix(c2, r2))
                    if matches!(op, BinOp::Add | BinOp::Sub | BinOp::Div) =>
                {
                    if c1 == c2 && r1 == r2 {
                        Fine(Ty::Matrix(*c1, *r1))
                    } else {
                        Bad
                    }
                }
                (Ty::Matrix(c, r), Ty::Vector(Scalar::Float | Scalar::Int | Scalar::Uint, n))
                    if op == BinOp::Mul =>
                {
                    if c == n {
                        Fine(Ty::Vector(Scalar::Float, *r))
                    } else {
                        Bad
                    }
                }
                (Ty::Vector(_, n), Ty::Matrix(c, r)) if op == BinOp::Mul => {
                    if r == n {
                        Fine(Ty::Vector(Scalar::Float, *c))
                    } else {
                        Bad
                    }
                }
                _ => Bad,
            }
        }
    }
}

/// The common scalar kind of two operands: int and uint go to float beside
/// a float; int beside uint is `None`.
fn unify(a: Scalar, b: Scalar) -> Option<Scalar> {
    match (a, b) {
        _ if a == b => Some(a),
        (Scalar::Float, Scalar::Int | Scalar::Uint)
        | (Scalar::Int | Scalar::Uint, Scalar::Float) => Some(Scalar::Float),
        _ => None,
    }
}

enum SwizzleError {
    PastSize(char),
    TooLong,
    MixedSets,
    NotASwizzle,
}

/// The length of a swizzle on a vector of `n` components.
const SWIZZLE_SETS: [&str; 3] = ["xyzw", "rgba", "stpq"];

/// The letter set of a swizzle: the one its first letter is in.
fn swizzle_set(name: &str) -> Option<&'static str> {
    let first = name.chars().next()?;
    SWIZZLE_SETS.iter().copied().find(|s| s.contains(first))
}

fn swizzle(name: &str, n: u8) -> Result<u8, SwizzleError> {
    if !name
        .chars()
        .all(|c| SWIZZLE_SETS.iter().any(|s| s.contains(c)))
    {
        return Err(SwizzleError::NotASwizzle);
    }
    let set = swizzle_set(name).ok_or(SwizzleError::NotASwizzle)?;
    if name.len() > 4 {
        return Err(SwizzleError::TooLong);
    }
    for c in name.chars() {
        let index = set.find(c).ok_or(SwizzleError::MixedSets)?;
        if index >= usize::from(n) {
            return Err(SwizzleError::PastSize(c));
        }
    }
    Ok(name.len() as u8)
}

/// The closest name to `name` by edit distance, if any is close enough to
/// be the intended one.
pub fn nearest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.len() / 3).clamp(1, 3);
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        if c == name || c.starts_with("gl_") && !name.starts_with("gl_") {
            continue;
        }
        let d = edit_distance(name, c);
        if d <= limit && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

/// Levenshtein distance with a transposition counting as one edit.
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    if a.len().abs_diff(b.len()) > 3 {
        return usize::MAX;
    }
    let mut prev2 = vec![0usize; b.len() + 1];
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0usize; b.len() + 1];
    for i in 1..=a.len() {
        cur[0] = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                cur[j] = cur[j].min(prev2[j - 2] + 1);
            }
        }
        std::mem::swap(&mut prev2, &mut prev);
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::glsl::token::tokenize;

    /// (line, message) of every finding in a fragment shader.
    fn findings(src: &str) -> Vec<(u32, String)> {
        findings_in(src, Stage::Fragment)
    }

    fn findings_in(src: &str, stage: Stage) -> Vec<(u32, String)> {
        let defines = vec![("__VERSION__".to_string(), "330".to_string())];
        let pp = crate::glsl::preprocess::preprocess(src, &tokenize(src), &defines)
            .expect("preprocesses");
        let unit = syntax::parse(&pp).expect("parses");
        check(&unit, stage, 330)
            .into_iter()
            .map(|f| (pp[f.span.lo as usize].line, f.message))
            .collect()
    }

    /// Rules the checker took over from the token lint: each shader breaks
    /// one, on the line and with the words given.
    #[test]
    fn interface_and_constant_rules() {
        let v = Stage::Vertex;
        let f = Stage::Fragment;
        let cases: &[(Stage, &str, u32, &str)] = &[
            (
                f,
                "out vec4 c;\nvoid main() {\n  gl_FragCoord = vec4(0.0); c = vec4(1.0);\n}\n",
                3,
                "read-only built-in input in a fragment shader",
            ),
            (
                v,
                "void main() {\n  gl_VertexID = 1; gl_Position = vec4(0.0);\n}\n",
                2,
                "read-only built-in input in a vertex shader",
            ),
            (
                f,
                "out vec4 c;\nvoid main() {\n  c = vec4(1.0);\n  gl_FragColor = vec4(0.0);\n}\n",
                4,
                "cannot write both `gl_FragColor` and its own output `c`",
            ),
            (
                f,
                "void main() {\n  gl_FragColor = vec4(0.0);\n  gl_FragData[0] = vec4(1.0);\n}\n",
                3,
                "cannot write both `gl_FragColor` and `gl_FragData`",
            ),
            (
                f,
                "uniform sampler2D s;\nuniform int o;\nin vec2 uv;\nout vec4 c;\nvoid main() {\n  c = textureOffset(s, uv, ivec2(o, 0));\n}\n",
                6,
                "the offset of `textureOffset` must be a constant",
            ),
            (
                f,
                "uniform sampler2D s[2];\nuniform int i;\nin vec2 uv;\nout vec4 c;\nvoid main() {\n  c = texture(s[i], uv);\n}\n",
                6,
                "arrays of samplers may be indexed only with constant",
            ),
            (
                f,
                "uniform B { vec4 t; } b[2];\nuniform int i;\nout vec4 c;\nvoid main() {\n  c = b[i].t;\n}\n",
                5,
                "arrays of uniform blocks may be indexed only with constant",
            ),
            (
                f,
                "in int id;\nout vec4 c;\nvoid main() { c = vec4(id); }\n",
                1,
                "integer fragment inputs must be qualified `flat`",
            ),
            (
                v,
                "in vec3 p;\nout bvec2 on;\nvoid main() { on = bvec2(true); gl_Position = vec4(p, 1.0); }\n",
                2,
                "shader outputs cannot be of type 'bvec2'",
            ),
            (
                f,
                "in vec2 uv;\nout mat2 m;\nvoid main() { m = mat2(1.0); }\n",
                2,
                "fragment shader outputs cannot be matrices",
            ),
            (
                v,
                "float block;\nout block { vec4 a; } inst;\nvoid main() { gl_Position = inst.a; }\n",
                2,
                "the block name `block` is already used",
            ),
            (
                v,
                "out float gl_ClipDistance[9];\nvoid main() { gl_Position = vec4(0.0); }\n",
                1,
                "cannot be larger than gl_MaxClipDistances (8)",
            ),
            (
                v,
                "in float gl_ClipDistance[4];\nvoid main() { gl_Position = vec4(0.0); }\n",
                1,
                "must be redeclared as `out`",
            ),
            (
                v,
                "void main() {\n  gl_ClipDistance[8] = 0.0; gl_Position = vec4(0.0);\n}\n",
                2,
                "index 8 is out of bounds for 'gl_ClipDistance'",
            ),
            (
                v,
                "void main() {\n  gl_Position = vec4(float(gl_ClipDistance.length()));\n}\n",
                2,
                "no size until it is redeclared",
            ),
            // A dropped `;` after a default block layout: its qualifiers
            // fall onto the function below, at their own line.
            (
                v,
                "layout(std140) uniform\n\nvoid main() {\n  gl_Position = vec4(0.0);\n}\n",
                1,
                "only a precision can qualify the return type of `main` (here `layout(…) uniform`)",
            ),
            (
                f,
                "out vec4 c;\nconst float g(float x);\nvoid main() { c = vec4(1.0); }\n",
                2,
                "(here `const`)",
            ),
            (
                f,
                "out vec4 c;\nfloat g(float x);\nfloat g(const in float x) { return x; }\nvoid main() { c = vec4(g(1.0)); }\n",
                3,
                "parameter 'x' of 'g' is qualified otherwise than in its prototype",
            ),
        ];
        for (stage, body, line, words) in cases {
            let src = format!("#version 330 core\n{body}");
            let got = findings_in(&src, *stage);
            assert!(
                got.iter().any(|(l, m)| *l == line + 1 && m.contains(words)),
                "{body}\nwanted line {} `{words}`, got {got:?}",
                line + 1
            );
        }
        // Constants are constant: literals, `const`s, constructors, built-ins.
        let precise = "#version 330 core\nout vec4 c;\nhighp float f(mediump float x) { return x; }\nvoid main() { c = vec4(f(1.0)); }\n";
        assert_eq!(findings_in(precise, Stage::Fragment), []);
        // `in` is the default; the same qualifiers in another order match.
        let same = "#version 330 core\nout vec4 c;\nfloat f(float x, inout float y);\nfloat f(in float x, inout float y) { return x + y; }\nvoid main() { float y = 1.0; c = vec4(f(1.0, y)); }\n";
        assert_eq!(findings_in(same, Stage::Fragment), []);
        let ok = "#version 330 core\nuniform sampler2D s[2];\nconst int k = 1;\nin vec2 uv;\nout vec4 c;\nvoid main() {\n  c = texture(s[k - 1], uv) + textureOffset(s[1], uv, ivec2(k, int(abs(-2.0))));\n}\n";
        assert_eq!(findings_in(ok, Stage::Fragment), []);
    }

    #[test]
    fn valid_idioms_pass() {
        let src = r#"#version 330 core
in VS_OUT { vec3 FragPos; vec2 uv; flat int id; } fs_in;
struct Light { vec3 position; float constant; float linear; vec3 color; };
struct Material { sampler2D diffuse; float shininess; };
struct Attenuation { float k; };
#define NR_LIGHTS 4
uniform Light lights[NR_LIGHTS];
uniform Material material;
uniform vec2 offset, scale[2];
uniform mat3 normalMatrix;
uniform sampler2DShadow shadowMap;
uniform isampler2D ids;
layout(location = 0) out vec4 color;
float atten(Attenuation a, float d) { float Attenuation = a.k * d; return Attenuation; }
vec3 shade(Light l, vec3 n) { return l.color * max(dot(n, normalize(l.position - fs_in.FragPos)), 0.0); }
void main() {
    vec3 n = normalize(normalMatrix * vec3(fs_in.uv, 1.0));
    vec3 c = vec3(0.0);
    for (int i = 0; i < NR_LIGHTS; i++) { c += shade(lights[i], n) / (lights[i].constant + 1); }
    float s = texture(shadowMap, vec3(fs_in.uv, 0.5));
    ivec4 id = texelFetch(ids, ivec2(gl_FragCoord.xy), 0);
    vec2 size = vec2(textureSize(material.diffuse, 0)) * scale[1] + offset;
    c = mix(c, texture(material.diffuse, fs_in.uv).rgb, 0.5) * pow(s, 2) + float(id.x) + size.x;
    c *= clamp(atten(Attenuation(1.0), 2.0), 0, 1);
    float w[3] = float[](1.0, 2.0, 3.0);
    mat4 m = mat4(1.0); vec4 p = m * vec4(c, 1.0); p.xy *= 0.5;
    bool b = any(lessThan(p.xyz, vec3(0.0))) && gl_FrontFacing;
    color = b ? vec4(c, w[2]) : vec4(p.rgb, 1);
}
"#;
        assert_eq!(findings(src), Vec::<(u32, String)>::new());
    }

    #[test]
    fn mistakes_are_found_at_their_line_in_glsl_words() {
        let cases: &[(&str, &str)] = &[
            (
                "vec2 n = normalize(vec3(1.0));",
                "cannot initialize 'vec2 n' with a value of type 'vec3'",
            ),
            (
                "vec3 a = vec3(1.0) * vec2(1.0);",
                "'*' cannot take 'vec3' and 'vec2'",
            ),
            (
                "vec4 a = vec4(vec2(1.0), 1.0);",
                "'vec4(...)' needs 4 components, got 3",
            ),
            ("float a = pow(2.0);", "no overload of 'pow' takes (float)"),
            (
                "vec3 lightPos = vec3(1.0); vec3 d = lightPoss;",
                "unknown identifier 'lightPoss'; did you mean 'lightPos'?",
            ),
            (
                "vec3 d = normalise(vec3(1.0));",
                "unknown function 'normalise'; did you mean 'normalize'?",
            ),
            (
                "vec2 v = vec2(1.0); float z = v.z;",
                "swizzle '.z' reaches past the end of a 'vec2'",
            ),
            (
                "tint = vec3(0.0);",
                "`tint` is a `uniform` variable and is read-only",
            ),
            (
                "if (1.0) {}",
                "the condition of 'if' must be a 'bool', not 'float'",
            ),
            (
                "mat4 m = mat4(1.0); vec3 p = m.xyz;",
                "'mat4' has no field 'xyz': a matrix is indexed by column first (`m[0].xyz`)",
            ),
            (
                "float f = 1.0; float g = f.value;",
                "'float' has no field 'value'",
            ),
            // One vector with too few components (naga folds a constant one).
            (
                "vec4 a = vec4(vec3(1.0));",
                "'vec4(...)' needs 4 components, got 3",
            ),
        ];
        for (body, want) in cases {
            let src = format!(
                "#version 330 core\nuniform vec3 tint;\nout vec4 c;\nvoid main() {{\n    {body}\n}}\n"
            );
            let got = findings(&src);
            assert!(
                got.first()
                    .is_some_and(|(line, m)| *line == 5 && m.starts_with(want)),
                "{body}: {got:?}"
            );
        }
    }

    #[test]
    fn a_parameter_shadowing_a_uniform_is_writable() {
        let src = "#version 330 core\nuniform vec3 albedo;\nvec3 f(vec3 albedo) { albedo *= 2.0; return albedo; }\nout vec4 c;\nvoid main() { c = vec4(f(albedo), 1.0); }\n";
        assert_eq!(findings(src), Vec::<(u32, String)>::new());
        let src = "#version 330 core\nuniform vec3 albedo;\nvec3 f(vec3 x) { return x; }\nout vec4 c;\nvoid main() { albedo = vec3(1.0); c = vec4(f(albedo), 1.0); }\n";
        assert_eq!(findings(src).len(), 1);
    }

    #[test]
    fn blocks_before_structs_keep_signatures_matching() {
        let src = "#version 330 core\nin VS_OUT { vec3 p; } fs_in;\nstruct L { vec3 c; };\nuniform L light;\nvec3 f(L l) { return l.c; }\nout vec4 c;\nvoid main() { struct M { float x; } m = M(1.0); c = vec4(f(light) * m.x + fs_in.p, 1.0); }\n";
        assert_eq!(findings(src), Vec::<(u32, String)>::new());
    }

    #[test]
    fn overloads_follow_glsl_330_rules() {
        // An `out` argument converts from the parameter back to the argument.
        let src = "#version 330 core\nvoid f(in vec4 a, out ivec4 b) { b = ivec4(a); }\nout vec4 c;\nvoid main() { vec4 v; f(ivec4(1), v); c = v; }\n";
        assert_eq!(findings(src), Vec::<(u32, String)>::new());
        // Conversions that fit two overloads: an error before GLSL 4.00.
        let src = "#version 330 core\nfloat f(float a, int b) { return a; }\nfloat f(int a, float b) { return b; }\nout vec4 c;\nvoid main() { c = vec4(f(1, 2)); }\n";
        let got = findings(src);
        assert!(got.len() == 1 && got[0].1.contains("ambiguous"), "{got:?}");
    }

    #[test]
    fn redeclarations_and_layout_values() {
        let src = "#version 330 core\nuniform float inst;\nuniform B { float x; } inst;\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n";
        let got = findings(src);
        assert!(
            got.len() == 1 && got[0].0 == 3 && got[0].1.contains("already declared"),
            "{got:?}"
        );
        // An unsized array may be redeclared with a size; built-ins may be redeclared.
        let src = "#version 330 core\nuniform float w[];\nuniform float w[3];\nlayout(origin_upper_left) in vec4 gl_FragCoord;\nout vec4 c;\nvoid main() { c = vec4(w[0]); }\n";
        assert_eq!(findings(src), Vec::<(u32, String)>::new());
        let src = "#version 330 core\nlayout(location = 1 + 1) in vec3 p;\nvoid main() { gl_Position = vec4(p, 1.0); }\n";
        let got = findings_in(src, Stage::Vertex);
        assert!(
            got.len() == 1 && got[0].1.contains("integer literal"),
            "{got:?}"
        );
    }

    #[test]
    fn a_user_overload_of_a_built_in_keeps_the_built_in() {
        let src = "#version 330 core\nvec3 pow(vec3 b, float e) { return b * e; }\nout vec4 c;\nvoid main() { c = vec4(pow(vec3(1.0), 2.0), pow(2.0, 3.0)); }\n";
        assert_eq!(findings(src), Vec::<(u32, String)>::new());
    }

    #[test]
    fn vertex_built_ins_are_typed() {
        let src = "#version 330 core\nin vec3 p;\nvoid main() { gl_Position = vec4(p, float(gl_VertexID)); gl_PointSize = 1.0; }\n";
        assert_eq!(findings_in(src, Stage::Vertex), Vec::<(u32, String)>::new());
        let src = "#version 330 core\nin vec3 p;\nvoid main() { gl_Position = p; }\n";
        assert_eq!(findings_in(src, Stage::Vertex).len(), 1);
    }

    #[test]
    fn edit_distance_finds_typos() {
        assert_eq!(edit_distance("lightPoss", "lightPos"), 1);
        assert_eq!(edit_distance("nromal", "normal"), 1);
        assert_eq!(
            nearest("lightPoss", ["lightPos", "viewPos", "light"].into_iter()),
            Some("lightPos")
        );
        assert_eq!(nearest("x", ["abc"].into_iter()), None);
    }

    #[test]
    fn types_print_as_glsl() {
        assert_eq!(Ty::builtin("mat2x3").unwrap().to_string(), "mat2x3");
        assert_eq!(Ty::builtin("mat3").unwrap().to_string(), "mat3");
        assert_eq!(Ty::builtin("ivec2").unwrap().to_string(), "ivec2");
        assert_eq!(
            Ty::Array(Box::new(Ty::Scalar(Scalar::Float)), Some(3)).to_string(),
            "float[3]"
        );
    }
}

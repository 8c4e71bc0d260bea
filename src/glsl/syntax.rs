//! One syntax tree of a GLSL 1.30–3.30 shader, with a span on everything.
//!
//! The tree is parsed once from the preprocessed tokens ([`super::preprocess`])
//! and read by the typed checker ([`super::check`]). Spans are ranges of token
//! indices, so every node knows the user's line and column of its first and
//! last token, and a diagnostic can label exactly the expression at fault.
//!
//! The parser is strict about what it accepts and gives up (returns `None`)
//! on anything it does not model, rather than guess: a shader it cannot read
//! is judged by naga and the driver alone. It also gives up past a nesting
//! depth, so hostile input cannot overflow the stack here.

use super::preprocess::PpToken;
use super::token::Kind;

/// Token index into the preprocessed tokens.
pub type Tok = u32;

/// The tokens `lo..hi` (exclusive) of a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Span {
    pub lo: Tok,
    pub hi: Tok,
}

#[derive(Debug)]
pub struct Unit<'t> {
    pub items: Vec<External<'t>>,
}

#[derive(Debug)]
pub enum External<'t> {
    Declaration(Declaration<'t>),
    Function(Function<'t>),
    Block(InterfaceBlock<'t>),
    /// Precision statements, `invariant gl_Position;`, `layout(…) in;`, a stray `;`.
    Other(Span),
    /// Tokens the parser could not read (a mistake, or a construct it does
    /// not model), up to the end of the declaration or function they start:
    /// the parse goes on after them (see [`parse_recovering`]).
    Broken(Span),
}

#[derive(Debug, Default)]
pub struct Qualifiers<'t> {
    pub words: Vec<(&'t str, Tok)>,
    pub layout: Vec<LayoutItem<'t>>,
    /// Each `layout(…)`, from the keyword to its `)`.
    pub layout_spans: Vec<Span>,
}

impl Qualifiers<'_> {
    pub fn has(&self, word: &str) -> bool {
        self.words.iter().any(|(w, _)| *w == word)
    }
}

#[derive(Debug)]
pub struct LayoutItem<'t> {
    pub name: &'t str,
    pub at: Tok,
    pub value: Option<Expr<'t>>,
}

#[derive(Debug)]
pub struct TypeSpec<'t> {
    pub kind: TypeKind<'t>,
    pub array: Vec<ArraySize<'t>>,
    pub span: Span,
}

#[derive(Debug)]
pub enum TypeKind<'t> {
    Named(&'t str),
    Struct(Box<StructDef<'t>>),
    /// A name that is no type in scope, where a declaration's type stands
    /// (`vex3 n = …;`): the checker reports it.
    Unknown(&'t str, Tok),
}

/// `[]` or `[N]`.
#[derive(Debug)]
pub struct ArraySize<'t> {
    pub size: Option<Expr<'t>>,
    pub span: Span,
}

#[derive(Debug)]
pub struct StructDef<'t> {
    pub name: Option<(&'t str, Tok)>,
    pub members: Vec<Declaration<'t>>,
    pub span: Span,
}

#[derive(Debug)]
pub struct Declaration<'t> {
    pub qualifiers: Qualifiers<'t>,
    pub ty: TypeSpec<'t>,
    pub declarators: Vec<Declarator<'t>>,
    pub span: Span,
}

#[derive(Debug)]
pub struct Declarator<'t> {
    pub name: &'t str,
    pub at: Tok,
    pub array: Vec<ArraySize<'t>>,
    pub init: Option<Expr<'t>>,
}

/// `uniform Name { … } instance[N];`, and `in`/`out` blocks.
#[derive(Debug)]
pub struct InterfaceBlock<'t> {
    pub qualifiers: Qualifiers<'t>,
    pub name: (&'t str, Tok),
    pub members: Vec<Declaration<'t>>,
    pub instance: Option<Declarator<'t>>,
    pub span: Span,
}

#[derive(Debug)]
pub struct Function<'t> {
    pub qualifiers: Qualifiers<'t>,
    pub ret: TypeSpec<'t>,
    pub name: &'t str,
    pub at: Tok,
    pub params: Vec<Param<'t>>,
    /// `None` for a prototype.
    pub body: Option<Vec<Stmt<'t>>>,
    pub span: Span,
}

#[derive(Debug)]
pub struct Param<'t> {
    pub qualifiers: Qualifiers<'t>,
    pub ty: TypeSpec<'t>,
    pub name: Option<(&'t str, Tok)>,
    pub array: Vec<ArraySize<'t>>,
    pub span: Span,
}

#[derive(Debug)]
pub enum Stmt<'t> {
    Declaration(Declaration<'t>),
    Expr(Expr<'t>),
    Block(Vec<Stmt<'t>>),
    If {
        cond: Expr<'t>,
        then: Box<Stmt<'t>>,
        otherwise: Option<Box<Stmt<'t>>>,
    },
    For {
        init: Option<Box<Stmt<'t>>>,
        cond: Option<Expr<'t>>,
        step: Option<Expr<'t>>,
        body: Box<Stmt<'t>>,
    },
    While {
        cond: Expr<'t>,
        body: Box<Stmt<'t>>,
    },
    DoWhile {
        body: Box<Stmt<'t>>,
        cond: Expr<'t>,
    },
    Switch {
        selector: Expr<'t>,
        body: Vec<Stmt<'t>>,
    },
    /// `case e:`, or `default:` with `None`.
    Case(Option<Expr<'t>>, Span),
    Return(Option<Expr<'t>>, Span),
    Break(Span),
    Continue(Span),
    Discard(Span),
    Empty,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Shl,
    Shr,
    BitAnd,
    BitOr,
    BitXor,
    And,
    Or,
    Xor,
    Less,
    Greater,
    LessEq,
    GreaterEq,
    Eq,
    NotEq,
}

impl BinOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Rem => "%",
            BinOp::Shl => "<<",
            BinOp::Shr => ">>",
            BinOp::BitAnd => "&",
            BinOp::BitOr => "|",
            BinOp::BitXor => "^",
            BinOp::And => "&&",
            BinOp::Or => "||",
            BinOp::Xor => "^^",
            BinOp::Less => "<",
            BinOp::Greater => ">",
            BinOp::LessEq => "<=",
            BinOp::GreaterEq => ">=",
            BinOp::Eq => "==",
            BinOp::NotEq => "!=",
        }
    }
}

/// Binary operators with C's precedence (higher binds tighter).
const BINARY: &[(&str, BinOp, u8)] = &[
    ("||", BinOp::Or, 1),
    ("^^", BinOp::Xor, 2),
    ("&&", BinOp::And, 3),
    ("|", BinOp::BitOr, 4),
    ("^", BinOp::BitXor, 5),
    ("&", BinOp::BitAnd, 6),
    ("==", BinOp::Eq, 7),
    ("!=", BinOp::NotEq, 7),
    ("<", BinOp::Less, 8),
    (">", BinOp::Greater, 8),
    ("<=", BinOp::LessEq, 8),
    (">=", BinOp::GreaterEq, 8),
    ("<<", BinOp::Shl, 9),
    (">>", BinOp::Shr, 9),
    ("+", BinOp::Add, 10),
    ("-", BinOp::Sub, 10),
    ("*", BinOp::Mul, 11),
    ("/", BinOp::Div, 11),
    ("%", BinOp::Rem, 11),
];

const ASSIGN: &[(&str, Option<BinOp>)] = &[
    ("=", None),
    ("+=", Some(BinOp::Add)),
    ("-=", Some(BinOp::Sub)),
    ("*=", Some(BinOp::Mul)),
    ("/=", Some(BinOp::Div)),
    ("%=", Some(BinOp::Rem)),
    ("<<=", Some(BinOp::Shl)),
    (">>=", Some(BinOp::Shr)),
    ("&=", Some(BinOp::BitAnd)),
    ("|=", Some(BinOp::BitOr)),
    ("^=", Some(BinOp::BitXor)),
];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnOp {
    Neg,
    Plus,
    Not,
    BitNot,
    PreInc,
    PreDec,
    PostInc,
    PostDec,
}

#[derive(Debug)]
pub struct Expr<'t> {
    pub kind: ExprKind<'t>,
    pub span: Span,
}

#[derive(Debug)]
pub enum ExprKind<'t> {
    Ident(&'t str),
    Int(u64),
    Uint(u64),
    /// `None` when malformed (the lint's business).
    Float(Option<f64>),
    Bool(bool),
    Unary(UnOp, Box<Expr<'t>>),
    Binary(BinOp, Box<Expr<'t>>, Box<Expr<'t>>),
    /// `a = b`, or `a op= b`.
    Assign(Option<BinOp>, Box<Expr<'t>>, Box<Expr<'t>>),
    Ternary(Box<Expr<'t>>, Box<Expr<'t>>, Box<Expr<'t>>),
    Call {
        callee: Callee<'t>,
        args: Vec<Expr<'t>>,
    },
    Index(Box<Expr<'t>>, Box<Expr<'t>>),
    Field(Box<Expr<'t>>, &'t str, Tok),
    /// `a.length()`.
    Length(Box<Expr<'t>>),
    Comma(Box<Expr<'t>>, Box<Expr<'t>>),
    /// `{ a, b, … }`, an initializer list (GLSL 4.20 or 420pack); only
    /// after a declarator's `=` or inside another list.
    List(Vec<Expr<'t>>),
}

#[derive(Debug)]
pub enum Callee<'t> {
    /// A function, or the constructor of a named type.
    Name(&'t str, Tok),
    /// `float[3](…)`, `float[](…)`.
    Array(TypeSpec<'t>),
}

/// The built-in type names of GLSL 1.30–4.x (a 4.x type in a 3.30 shader is
/// the lint's and the driver's business; here it is still a type).
pub fn is_builtin_type(t: &str) -> bool {
    matches!(
        t,
        "void"
            | "bool"
            | "int"
            | "uint"
            | "float"
            | "double"
            | "vec2"
            | "vec3"
            | "vec4"
            | "bvec2"
            | "bvec3"
            | "bvec4"
            | "ivec2"
            | "ivec3"
            | "ivec4"
            | "uvec2"
            | "uvec3"
            | "uvec4"
            | "dvec2"
            | "dvec3"
            | "dvec4"
            | "mat2"
            | "mat3"
            | "mat4"
            | "mat2x2"
            | "mat2x3"
            | "mat2x4"
            | "mat3x2"
            | "mat3x3"
            | "mat3x4"
            | "mat4x2"
            | "mat4x3"
            | "mat4x4"
            | "dmat2"
            | "dmat3"
            | "dmat4"
    ) || is_sampler_name(t)
}

fn is_sampler_name(t: &str) -> bool {
    let rest = t
        .strip_prefix("sampler")
        .or_else(|| t.strip_prefix("isampler"))
        .or_else(|| t.strip_prefix("usampler"));
    rest.is_some_and(|r| {
        matches!(
            r,
            "1D" | "2D"
                | "3D"
                | "Cube"
                | "1DShadow"
                | "2DShadow"
                | "CubeShadow"
                | "1DArray"
                | "2DArray"
                | "1DArrayShadow"
                | "2DArrayShadow"
                | "2DRect"
                | "2DRectShadow"
                | "Buffer"
                | "2DMS"
                | "2DMSArray"
                | "CubeArray"
                | "CubeArrayShadow"
        )
    })
}

/// Qualifier keywords of GLSL 1.30–3.30. (`sample`, `patch`, `buffer`,
/// `shared` are names before 4.00/4.30.)
fn is_qualifier(t: &str) -> bool {
    matches!(
        t,
        "const"
            | "in"
            | "out"
            | "inout"
            | "uniform"
            | "attribute"
            | "varying"
            | "centroid"
            | "flat"
            | "smooth"
            | "noperspective"
            | "invariant"
            | "highp"
            | "mediump"
            | "lowp"
    )
}

/// Nesting past this gives up (hostile input; no real shader comes close).
const MAX_DEPTH: u32 = 200;

/// Where the parser stopped, when it did not read the whole shader.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stop {
    /// The token it stopped at.
    pub at: Tok,
    /// The token it needed there, when it stopped for want of one
    /// (otherwise it met a construct it does not model).
    pub expected: Option<&'static str>,
}

/// Parses preprocessed tokens; `Err` when the parser meets a mistake or
/// anything it does not model.
pub fn parse<'t>(tokens: &'t [PpToken<'t>]) -> Result<Unit<'t>, Stop> {
    let parsed = parse_recovering(tokens);
    match parsed.stop {
        Some(stop) => Err(stop),
        None => Ok(parsed.unit),
    }
}

/// The one parse of a shader, shared by the bridge and the checker.
#[derive(Debug)]
pub struct Parsed<'t> {
    pub tokens: &'t [PpToken<'t>],
    pub unit: Unit<'t>,
    /// Where the parser first stopped; the externals it could not read are
    /// [`External::Broken`] and the rest of the unit is still parsed.
    pub stop: Option<Stop>,
}

impl Parsed<'_> {
    /// No tokens, no tree: for text that is judged without one.
    pub fn empty() -> Parsed<'static> {
        Parsed {
            tokens: &[],
            unit: Unit { items: Vec::new() },
            stop: None,
        }
    }
}

/// Parses preprocessed tokens, going on past what it cannot read: such an
/// external declaration becomes [`External::Broken`], up to its `;` (or a
/// function's closing `}`) outside brackets, and the first stop is kept.
pub fn parse_recovering<'t>(tokens: &'t [PpToken<'t>]) -> Parsed<'t> {
    let mut p = Parser {
        toks: tokens,
        pos: 0,
        depth: 0,
        scopes: vec![Vec::new()],
        expected: None,
    };
    let mut items = Vec::new();
    let mut stop = None;
    while p.pos < tokens.len() {
        let lo = p.pos;
        match p.external() {
            Some(item) => items.push(item),
            None => {
                let here = p.expected.take().unwrap_or(Stop {
                    at: p.pos as Tok,
                    expected: None,
                });
                stop.get_or_insert(here);
                p.depth = 0;
                p.scopes.truncate(1);
                p.pos = external_end(tokens, lo);
                items.push(External::Broken(Span {
                    lo: lo as Tok,
                    hi: p.pos as Tok,
                }));
            }
        }
    }
    Parsed {
        tokens,
        unit: Unit { items },
        stop,
    }
}

/// One past the last token of the external declaration that starts at
/// `lo`, read by brackets alone: its `;` outside brackets, or the `}`
/// closing a function body (`) {`). Always past `lo`.
fn external_end(tokens: &[PpToken], lo: usize) -> usize {
    let text = |k: usize| tokens.get(k).map_or("", |t| t.text.as_ref());
    let mut depth = 0i64;
    // The last `(` opened outside brackets: a parameter list's, or a layout's.
    let mut outer_paren = lo;
    let mut k = lo;
    while k < tokens.len() {
        match text(k) {
            "(" | "[" => {
                if depth == 0 {
                    outer_paren = k;
                }
                depth += 1
            }
            ")" | "]" => depth -= 1,
            ";" if depth <= 0 => return k + 1,
            "{" if depth <= 0 => {
                let function = k > lo
                    && text(k - 1) == ")"
                    && (outer_paren == 0 || text(outer_paren - 1) != "layout");
                let mut braces = 0i64;
                while k < tokens.len() {
                    match text(k) {
                        "{" => braces += 1,
                        "}" => {
                            braces -= 1;
                            if braces == 0 {
                                break;
                            }
                        }
                        _ => {}
                    }
                    k += 1;
                }
                if function {
                    return (k + 1).min(tokens.len());
                }
            }
            _ => {}
        }
        k += 1;
    }
    tokens.len().max(lo + 1)
}

struct Parser<'t> {
    toks: &'t [PpToken<'t>],
    pos: usize,
    depth: u32,
    /// Names declared per scope: `true` for a struct type, `false` for a
    /// variable that shadows one (`float Attenuation` beside `struct Attenuation`).
    scopes: Vec<Vec<(&'t str, bool)>>,
    /// The first token that was needed and missing.
    expected: Option<Stop>,
}

impl<'t> Parser<'t> {
    fn peek(&self) -> &'t str {
        self.peek_at(0)
    }

    fn peek_at(&self, k: usize) -> &'t str {
        self.toks.get(self.pos + k).map_or("", |t| t.text.as_ref())
    }

    fn kind_at(&self, k: usize) -> Option<Kind> {
        self.toks.get(self.pos + k).map(|t| t.kind)
    }

    fn at(&self) -> Tok {
        self.pos as Tok
    }

    fn bump(&mut self) -> &'t str {
        let t = self.peek();
        self.pos += 1;
        t
    }

    fn eat(&mut self, s: &str) -> bool {
        if self.peek() == s {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, s: &'static str) -> Option<()> {
        if self.eat(s) {
            return Some(());
        }
        if self.expected.is_none() {
            self.expected = Some(Stop {
                at: self.at(),
                expected: Some(s),
            });
        }
        None
    }

    fn ident(&mut self) -> Option<(&'t str, Tok)> {
        if self.kind_at(0) == Some(Kind::Ident) && !is_keyword(self.peek()) {
            let at = self.at();
            Some((self.bump(), at))
        } else {
            None
        }
    }

    fn span_from(&self, lo: Tok) -> Span {
        Span {
            lo,
            hi: self.at().max(lo + 1),
        }
    }

    fn enter(&mut self) -> Option<()> {
        self.depth += 1;
        (self.depth <= MAX_DEPTH).then_some(())
    }

    fn leave(&mut self) {
        self.depth -= 1;
    }

    fn is_type_name(&self, t: &str) -> bool {
        if is_builtin_type(t) {
            return true;
        }
        for scope in self.scopes.iter().rev() {
            if let Some((_, is_type)) = scope.iter().rev().find(|(n, _)| *n == t) {
                return *is_type;
            }
        }
        false
    }

    fn declare(&mut self, name: &'t str, is_type: bool) {
        if let Some(scope) = self.scopes.last_mut() {
            scope.push((name, is_type));
        }
    }

    fn qualifiers(&mut self) -> Option<Qualifiers<'t>> {
        let mut q = Qualifiers::default();
        loop {
            let t = self.peek();
            if t == "layout" {
                let lo = self.at();
                self.pos += 1;
                self.expect("(")?;
                loop {
                    let (name, at) = self.ident().or_else(|| {
                        // `shared` is a layout word too.
                        (self.kind_at(0) == Some(Kind::Ident)).then(|| {
                            let at = self.at();
                            (self.bump(), at)
                        })
                    })?;
                    let value = if self.eat("=") {
                        Some(self.assignment()?)
                    } else {
                        None
                    };
                    q.layout.push(LayoutItem { name, at, value });
                    if !self.eat(",") {
                        break;
                    }
                }
                self.expect(")")?;
                q.layout_spans.push(self.span_from(lo));
            } else if is_qualifier(t) {
                let at = self.at();
                q.words.push((self.bump(), at));
            } else {
                return Some(q);
            }
        }
    }

    fn array_sizes(&mut self) -> Option<Vec<ArraySize<'t>>> {
        let mut sizes = Vec::new();
        while self.peek() == "[" {
            let lo = self.at();
            self.pos += 1;
            let size = if self.peek() == "]" {
                None
            } else {
                Some(self.expression()?)
            };
            self.expect("]")?;
            sizes.push(ArraySize {
                size,
                span: self.span_from(lo),
            });
        }
        Some(sizes)
    }

    fn type_spec(&mut self) -> Option<TypeSpec<'t>> {
        let lo = self.at();
        let kind = if self.peek() == "struct" {
            TypeKind::Struct(Box::new(self.struct_def()?))
        } else {
            let t = self.peek();
            if self.unknown_type_here() {
                let at = self.at();
                self.pos += 1;
                TypeKind::Unknown(t, at)
            } else if self.kind_at(0) != Some(Kind::Ident) || !self.is_type_name(t) {
                return None;
            } else {
                self.pos += 1;
                TypeKind::Named(t)
            }
        };
        let array = self.array_sizes()?;
        Some(TypeSpec {
            kind,
            array,
            span: self.span_from(lo),
        })
    }

    fn struct_def(&mut self) -> Option<StructDef<'t>> {
        let lo = self.at();
        self.expect("struct")?;
        let name = self.ident();
        self.expect("{")?;
        self.enter()?;
        let mut members = Vec::new();
        while !self.eat("}") {
            let mlo = self.at();
            let qualifiers = self.qualifiers()?;
            let ty = self.type_spec()?;
            let declarators = self.declarators(false)?;
            self.expect(";")?;
            members.push(Declaration {
                qualifiers,
                ty,
                declarators,
                span: self.span_from(mlo),
            });
        }
        self.leave();
        if let Some((n, _)) = name {
            self.declare(n, true);
        }
        Some(StructDef {
            name,
            members,
            span: self.span_from(lo),
        })
    }

    fn declarators(&mut self, variables: bool) -> Option<Vec<Declarator<'t>>> {
        let mut out = Vec::new();
        loop {
            let (name, at) = self.ident()?;
            let array = self.array_sizes()?;
            // Members take no initializer; the checker says so, at the `=`'s value.
            let init = if self.eat("=") {
                Some(self.initializer()?)
            } else {
                None
            };
            // Members of structs and blocks are no names in scope.
            if variables {
                self.declare(name, false);
            }
            out.push(Declarator {
                name,
                at,
                array,
                init,
            });
            if !self.eat(",") {
                return Some(out);
            }
        }
    }

    fn external(&mut self) -> Option<External<'t>> {
        let lo = self.at();
        if self.eat(";") {
            return Some(External::Other(self.span_from(lo)));
        }
        if self.eat("precision") {
            // `precision highp float;`: a precision word, a type, a `;`.
            if !matches!(self.peek(), "highp" | "mediump" | "lowp") {
                return None;
            }
            self.bump();
            if self.kind_at(0) != Some(Kind::Ident) {
                return None;
            }
            self.bump();
            self.expect(";")?;
            return Some(External::Other(self.span_from(lo)));
        }
        let qualifiers = self.qualifiers()?;
        // `layout(std140) uniform;`, `invariant gl_Position;`
        if self.eat(";") {
            return Some(External::Other(self.span_from(lo)));
        }
        if qualifiers.has("invariant")
            && self.kind_at(0) == Some(Kind::Ident)
            && !self.is_type_name(self.peek())
        {
            while !self.eat(";") {
                self.bump();
                if self.pos >= self.toks.len() {
                    return None;
                }
            }
            return Some(External::Other(self.span_from(lo)));
        }
        // An interface block: a qualifier, a name, `{` (a struct's name
        // too: the clash is the checker's to report).
        if !qualifiers.words.is_empty()
            && self.kind_at(0) == Some(Kind::Ident)
            && self.peek_at(1) == "{"
            && self.peek() != "struct"
            && !is_builtin_type(self.peek())
        {
            return self.interface_block(qualifiers, lo).map(External::Block);
        }
        let ty = self.type_spec()?;
        if self.eat(";") {
            // `struct S { … };`
            return Some(External::Declaration(Declaration {
                qualifiers,
                ty,
                declarators: Vec::new(),
                span: self.span_from(lo),
            }));
        }
        if self.kind_at(0) == Some(Kind::Ident) && self.peek_at(1) == "(" {
            return self.function(qualifiers, ty, lo).map(External::Function);
        }
        let declarators = self.declarators(true)?;
        self.expect(";")?;
        Some(External::Declaration(Declaration {
            qualifiers,
            ty,
            declarators,
            span: self.span_from(lo),
        }))
    }

    fn interface_block(
        &mut self,
        qualifiers: Qualifiers<'t>,
        lo: Tok,
    ) -> Option<InterfaceBlock<'t>> {
        let name = self.ident()?;
        self.expect("{")?;
        let mut members = Vec::new();
        while !self.eat("}") {
            let mlo = self.at();
            let q = self.qualifiers()?;
            let ty = self.type_spec()?;
            // A struct defined in a block (the lint reports it) names nothing.
            let declarators = if matches!(ty.kind, TypeKind::Struct(_)) && self.peek() == ";" {
                Vec::new()
            } else {
                self.declarators(false)?
            };
            self.expect(";")?;
            members.push(Declaration {
                qualifiers: q,
                ty,
                declarators,
                span: self.span_from(mlo),
            });
        }
        let instance = if let Some((n, at)) = self.ident() {
            let array = self.array_sizes()?;
            self.declare(n, false);
            Some(Declarator {
                name: n,
                at,
                array,
                init: None,
            })
        } else {
            None
        };
        self.expect(";")?;
        Some(InterfaceBlock {
            qualifiers,
            name,
            members,
            instance,
            span: self.span_from(lo),
        })
    }

    fn function(
        &mut self,
        qualifiers: Qualifiers<'t>,
        ret: TypeSpec<'t>,
        lo: Tok,
    ) -> Option<Function<'t>> {
        let (name, at) = self.ident()?;
        self.expect("(")?;
        self.scopes.push(Vec::new());
        let mut params = Vec::new();
        if self.peek() == "void" && self.peek_at(1) == ")" {
            self.pos += 1;
        }
        while self.peek() != ")" {
            let plo = self.at();
            let q = self.qualifiers()?;
            let ty = self.type_spec()?;
            let pname = self.ident();
            let array = self.array_sizes()?;
            if let Some((n, _)) = pname {
                self.declare(n, false);
            }
            params.push(Param {
                qualifiers: q,
                ty,
                name: pname,
                array,
                span: self.span_from(plo),
            });
            if !self.eat(",") {
                break;
            }
        }
        self.expect(")")?;
        let body = if self.eat(";") {
            None
        } else {
            self.expect("{")?;
            Some(self.statements_until_brace()?)
        };
        self.scopes.pop();
        Some(Function {
            qualifiers,
            ret,
            name,
            at,
            params,
            body,
            span: self.span_from(lo),
        })
    }

    /// Statements up to and including the closing `}`.
    fn statements_until_brace(&mut self) -> Option<Vec<Stmt<'t>>> {
        self.enter()?;
        let mut out = Vec::new();
        while !self.eat("}") {
            if self.pos >= self.toks.len() {
                return None;
            }
            out.push(self.statement()?);
        }
        self.leave();
        Some(out)
    }

    /// Whether a declaration starts here (in a function body).
    /// Two names in a row, the first no type in scope: a declaration with
    /// a misspelt or undeclared type (nothing else in GLSL reads so).
    fn unknown_type_here(&self) -> bool {
        let name = |k: usize| self.kind_at(k) == Some(Kind::Ident) && !is_keyword(self.peek_at(k));
        name(0) && name(1) && !self.is_type_name(self.peek())
    }

    fn starts_declaration(&self) -> bool {
        let t = self.peek();
        if is_qualifier(t) || t == "struct" || t == "layout" || self.unknown_type_here() {
            return true;
        }
        if self.kind_at(0) != Some(Kind::Ident) || !self.is_type_name(t) {
            return false;
        }
        // `vec3 x`, `float[3] x`, but not `vec3(…)` or `float[3](…)`.
        match self.peek_at(1) {
            "[" => {
                let rest = self.toks.len() - self.pos;
                super::token::closing_bracket(|k| self.peek_at(k), 1, rest)
                    .is_some_and(|close| self.peek_at(close + 1) != "(")
            }
            _ => self.kind_at(1) == Some(Kind::Ident),
        }
    }

    fn declaration_statement(&mut self) -> Option<Declaration<'t>> {
        let lo = self.at();
        let qualifiers = self.qualifiers()?;
        let ty = self.type_spec()?;
        let declarators = if self.peek() == ";" {
            Vec::new()
        } else {
            self.declarators(true)?
        };
        Some(Declaration {
            qualifiers,
            ty,
            declarators,
            span: self.span_from(lo),
        })
    }

    fn statement(&mut self) -> Option<Stmt<'t>> {
        self.enter()?;
        let s = self.statement_inner();
        self.leave();
        s
    }

    fn statement_inner(&mut self) -> Option<Stmt<'t>> {
        let lo = self.at();
        match self.peek() {
            ";" => {
                self.pos += 1;
                Some(Stmt::Empty)
            }
            "{" => {
                self.pos += 1;
                self.scopes.push(Vec::new());
                let body = self.statements_until_brace();
                self.scopes.pop();
                Some(Stmt::Block(body?))
            }
            "if" => self.if_statement(),
            "for" => self.for_statement(),
            "while" => self.while_statement(),
            "do" => self.do_statement(),
            "switch" => self.switch_statement(),
            "case" => self.case_label(lo),
            "default" => {
                self.pos += 1;
                self.expect(":")?;
                Some(Stmt::Case(None, self.span_from(lo)))
            }
            "return" => self.return_statement(lo),
            "break" | "continue" | "discard" => {
                let word = self.bump();
                self.expect(";")?;
                let span = self.span_from(lo);
                Some(match word {
                    "break" => Stmt::Break(span),
                    "continue" => Stmt::Continue(span),
                    _ => Stmt::Discard(span),
                })
            }
            _ if self.starts_declaration() => self.local_declaration(),
            _ => self.expression_statement(),
        }
    }

    #[inline(never)]
    fn case_label(&mut self, lo: Tok) -> Option<Stmt<'t>> {
        self.pos += 1;
        let e = self.expression()?;
        self.expect(":")?;
        Some(Stmt::Case(Some(e), self.span_from(lo)))
    }

    #[inline(never)]
    fn return_statement(&mut self, lo: Tok) -> Option<Stmt<'t>> {
        self.pos += 1;
        let e = if self.peek() == ";" {
            None
        } else {
            Some(self.expression()?)
        };
        self.expect(";")?;
        Some(Stmt::Return(e, self.span_from(lo)))
    }

    #[inline(never)]
    fn local_declaration(&mut self) -> Option<Stmt<'t>> {
        let d = self.declaration_statement()?;
        self.expect(";")?;
        Some(Stmt::Declaration(d))
    }

    #[inline(never)]
    fn expression_statement(&mut self) -> Option<Stmt<'t>> {
        let e = self.expression()?;
        self.expect(";")?;
        Some(Stmt::Expr(e))
    }

    // Out of line, so that the frame of `statement_inner`, which every
    // nested statement pays, stays small (debug builds keep every arm's
    // temporaries in it).
    #[inline(never)]
    fn if_statement(&mut self) -> Option<Stmt<'t>> {
        self.pos += 1;
        self.expect("(")?;
        let cond = self.expression()?;
        self.expect(")")?;
        let then = Box::new(self.scoped_statement()?);
        let otherwise = if self.eat("else") {
            Some(Box::new(self.scoped_statement()?))
        } else {
            None
        };
        Some(Stmt::If {
            cond,
            then,
            otherwise,
        })
    }

    #[inline(never)]
    fn for_statement(&mut self) -> Option<Stmt<'t>> {
        self.pos += 1;
        self.expect("(")?;
        self.scopes.push(Vec::new());
        let result = (|| {
            let init = if self.eat(";") {
                None
            } else if self.starts_declaration() {
                let d = self.declaration_statement()?;
                self.expect(";")?;
                Some(Box::new(Stmt::Declaration(d)))
            } else {
                let e = self.expression()?;
                self.expect(";")?;
                Some(Box::new(Stmt::Expr(e)))
            };
            let cond = if self.peek() == ";" {
                None
            } else {
                Some(self.expression()?)
            };
            self.expect(";")?;
            let step = if self.peek() == ")" {
                None
            } else {
                Some(self.expression()?)
            };
            self.expect(")")?;
            let body = Box::new(self.scoped_statement()?);
            Some(Stmt::For {
                init,
                cond,
                step,
                body,
            })
        })();
        self.scopes.pop();
        result
    }

    #[inline(never)]
    fn while_statement(&mut self) -> Option<Stmt<'t>> {
        self.pos += 1;
        self.expect("(")?;
        if self.starts_declaration() {
            return None;
        }
        let cond = self.expression()?;
        self.expect(")")?;
        let body = Box::new(self.scoped_statement()?);
        Some(Stmt::While { cond, body })
    }

    #[inline(never)]
    fn do_statement(&mut self) -> Option<Stmt<'t>> {
        self.pos += 1;
        let body = Box::new(self.scoped_statement()?);
        self.expect("while")?;
        self.expect("(")?;
        let cond = self.expression()?;
        self.expect(")")?;
        self.expect(";")?;
        Some(Stmt::DoWhile { body, cond })
    }

    #[inline(never)]
    fn switch_statement(&mut self) -> Option<Stmt<'t>> {
        self.pos += 1;
        self.expect("(")?;
        let selector = self.expression()?;
        self.expect(")")?;
        self.expect("{")?;
        self.scopes.push(Vec::new());
        let body = self.statements_until_brace();
        self.scopes.pop();
        Some(Stmt::Switch {
            selector,
            body: body?,
        })
    }

    /// A statement that opens its own scope (the body of `if`, `for`, `while`).
    fn scoped_statement(&mut self) -> Option<Stmt<'t>> {
        self.scopes.push(Vec::new());
        let s = self.statement();
        self.scopes.pop();
        s
    }

    /// A declarator's value: an expression, or a braced list of them
    /// (nested, with an optional trailing comma).
    fn initializer(&mut self) -> Option<Expr<'t>> {
        let lo = self.at();
        if !self.eat("{") {
            return self.assignment();
        }
        self.enter()?;
        let mut items = Vec::new();
        while self.peek() != "}" {
            items.push(self.initializer()?);
            if !self.eat(",") {
                break;
            }
        }
        self.leave();
        self.expect("}")?;
        Some(Expr {
            kind: ExprKind::List(items),
            span: self.span_from(lo),
        })
    }

    fn expression(&mut self) -> Option<Expr<'t>> {
        let lo = self.at();
        let mut e = self.assignment()?;
        while self.eat(",") {
            let rhs = self.assignment()?;
            e = Expr {
                kind: ExprKind::Comma(Box::new(e), Box::new(rhs)),
                span: self.span_from(lo),
            };
        }
        Some(e)
    }

    fn assignment(&mut self) -> Option<Expr<'t>> {
        self.enter()?;
        let e = self.assignment_inner();
        self.leave();
        e
    }

    fn assignment_inner(&mut self) -> Option<Expr<'t>> {
        let lo = self.at();
        let lhs = self.ternary()?;
        if let Some(&(_, op)) = ASSIGN.iter().find(|(s, _)| *s == self.peek()) {
            self.pos += 1;
            let rhs = self.assignment()?;
            return Some(Expr {
                kind: ExprKind::Assign(op, Box::new(lhs), Box::new(rhs)),
                span: self.span_from(lo),
            });
        }
        Some(lhs)
    }

    fn ternary(&mut self) -> Option<Expr<'t>> {
        let lo = self.at();
        let cond = self.binary(0)?;
        if !self.eat("?") {
            return Some(cond);
        }
        let a = self.expression()?;
        self.expect(":")?;
        let b = self.assignment()?;
        Some(Expr {
            kind: ExprKind::Ternary(Box::new(cond), Box::new(a), Box::new(b)),
            span: self.span_from(lo),
        })
    }

    fn binary(&mut self, min: u8) -> Option<Expr<'t>> {
        let lo = self.at();
        let mut lhs = self.unary()?;
        // A left-leaning chain (`a + b + …`) deepens the tree without
        // recursing here; count it so the checker's walk stays bounded too.
        let mut chain = 0u32;
        loop {
            let t = self.peek();
            let Some(&(_, op, prec)) = BINARY.iter().find(|(s, _, _)| *s == t) else {
                break;
            };
            if prec <= min {
                break;
            }
            self.pos += 1;
            self.enter()?;
            let rhs = self.binary(prec);
            self.leave();
            chain += 1;
            if self.depth + chain > MAX_DEPTH {
                return None;
            }
            lhs = Expr {
                kind: ExprKind::Binary(op, Box::new(lhs), Box::new(rhs?)),
                span: self.span_from(lo),
            };
        }
        Some(lhs)
    }

    fn unary(&mut self) -> Option<Expr<'t>> {
        let lo = self.at();
        let op = match self.peek() {
            "-" => Some(UnOp::Neg),
            "+" => Some(UnOp::Plus),
            "!" => Some(UnOp::Not),
            "~" => Some(UnOp::BitNot),
            "++" => Some(UnOp::PreInc),
            "--" => Some(UnOp::PreDec),
            _ => None,
        };
        if let Some(op) = op {
            self.pos += 1;
            self.enter()?;
            let e = self.unary();
            self.leave();
            return Some(Expr {
                kind: ExprKind::Unary(op, Box::new(e?)),
                span: self.span_from(lo),
            });
        }
        self.postfix()
    }

    fn postfix(&mut self) -> Option<Expr<'t>> {
        let lo = self.at();
        let mut e = self.primary()?;
        let mut chain = 0u32;
        loop {
            chain += 1;
            if self.depth + chain > MAX_DEPTH {
                return None;
            }
            match self.peek() {
                "[" => {
                    self.pos += 1;
                    let index = self.expression()?;
                    self.expect("]")?;
                    e = Expr {
                        kind: ExprKind::Index(Box::new(e), Box::new(index)),
                        span: self.span_from(lo),
                    };
                }
                "." => {
                    self.pos += 1;
                    let at = self.at();
                    if self.kind_at(0) != Some(Kind::Ident) {
                        return None;
                    }
                    let name = self.bump();
                    if name == "length" && self.peek() == "(" && self.peek_at(1) == ")" {
                        self.pos += 2;
                        e = Expr {
                            kind: ExprKind::Length(Box::new(e)),
                            span: self.span_from(lo),
                        };
                    } else {
                        e = Expr {
                            kind: ExprKind::Field(Box::new(e), name, at),
                            span: self.span_from(lo),
                        };
                    }
                }
                "++" | "--" => {
                    let op = if self.bump() == "++" {
                        UnOp::PostInc
                    } else {
                        UnOp::PostDec
                    };
                    e = Expr {
                        kind: ExprKind::Unary(op, Box::new(e)),
                        span: self.span_from(lo),
                    };
                }
                _ => return Some(e),
            }
        }
    }

    fn primary(&mut self) -> Option<Expr<'t>> {
        let lo = self.at();
        let t = self.peek();
        let kind = match self.kind_at(0)? {
            Kind::Number => {
                self.pos += 1;
                number(t)?
            }
            Kind::Ident if t == "true" || t == "false" => {
                self.pos += 1;
                ExprKind::Bool(t == "true")
            }
            Kind::Ident if self.is_type_name(t) && self.peek_at(1) == "[" => {
                // An array constructor: `float[3](…)`.
                let ty = self.type_spec()?;
                self.expect("(")?;
                let args = self.arguments()?;
                ExprKind::Call {
                    callee: Callee::Array(ty),
                    args,
                }
            }
            Kind::Ident if !is_keyword(t) || self.is_type_name(t) => {
                self.pos += 1;
                if self.eat("(") {
                    let args = self.arguments()?;
                    ExprKind::Call {
                        callee: Callee::Name(t, lo),
                        args,
                    }
                } else if self.is_type_name(t) && !is_builtin_type(t) {
                    // A struct name used as a value.
                    return None;
                } else if is_builtin_type(t) {
                    return None;
                } else {
                    ExprKind::Ident(t)
                }
            }
            Kind::Punct if t == "(" => {
                self.pos += 1;
                self.enter()?;
                let e = self.expression();
                self.leave();
                let e = e?;
                self.expect(")")?;
                // Keep the parentheses in the span: `(a + b)` is what the user wrote.
                return Some(Expr {
                    kind: e.kind,
                    span: self.span_from(lo),
                });
            }
            _ => return None,
        };
        Some(Expr {
            kind,
            span: self.span_from(lo),
        })
    }

    /// Call arguments after `(`, through `)`.
    fn arguments(&mut self) -> Option<Vec<Expr<'t>>> {
        let mut args = Vec::new();
        if self.peek() == "void" && self.peek_at(1) == ")" {
            self.pos += 2;
            return Some(args);
        }
        if self.eat(")") {
            return Some(args);
        }
        loop {
            args.push(self.assignment()?);
            if self.eat(")") {
                return Some(args);
            }
            self.expect(",")?;
        }
    }
}

/// Words that can never name a variable.
fn is_keyword(t: &str) -> bool {
    is_qualifier(t)
        || matches!(
            t,
            "if" | "else"
                | "for"
                | "while"
                | "do"
                | "switch"
                | "case"
                | "default"
                | "break"
                | "continue"
                | "return"
                | "discard"
                | "struct"
                | "layout"
                | "precision"
                | "true"
                | "false"
        )
        || is_builtin_type(t)
}

fn number(t: &str) -> Option<ExprKind<'static>> {
    let is_float = !t.starts_with("0x")
        && !t.starts_with("0X")
        && (t.contains('.') || t.contains(['e', 'E']) || t.ends_with(['f', 'F']));
    if is_float {
        let body = t
            .strip_suffix("lf")
            .or_else(|| t.strip_suffix("LF"))
            .or_else(|| t.strip_suffix(['f', 'F']))
            .unwrap_or(t);
        return Some(ExprKind::Float(body.parse().ok()));
    }
    if t.ends_with(['u', 'U']) {
        return parse_int(t).map(ExprKind::Uint);
    }
    parse_int(t).map(ExprKind::Int)
}

/// An integer literal's value: decimal, octal (`017`) or hex, with an
/// optional `u`; `None` when it is malformed (`09`, `0x`). A literal too
/// large for 64 bits saturates, so that the lint's 32-bit rule reports it.
/// The one integer-literal reader of the front end (the preprocessor, the
/// tree, the lint and the bridge all read literals here).
pub fn parse_int(text: &str) -> Option<u64> {
    let t = text.trim_end_matches(['u', 'U']);
    let (digits, radix) = if let Some(hex) = t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
        (hex, 16)
    } else if t.len() > 1 && t.starts_with('0') {
        (&t[1..], 8)
    } else {
        (t, 10)
    };
    if digits.is_empty() || !digits.chars().all(|c| c.is_digit(radix)) {
        return None;
    }
    Some(u64::from_str_radix(digits, radix).unwrap_or(u64::MAX))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::glsl::preprocess::preprocess;
    use crate::glsl::token::tokenize;

    fn parsed(src: &str) -> Option<usize> {
        let toks = preprocess(src, &tokenize(src), &[]).ok()?;
        parse(&toks).ok().map(|u| u.items.len())
    }

    #[test]
    fn parsing_goes_on_past_what_it_cannot_read() {
        // A dropped `;` in the first function, and a `{` no struct or
        // block opens: each is one broken external, up to its end, and
        // the declarations after each are read as ever.
        let src = "uniform vec3 a;
void f() { float x = 1.0 float y; }
uniform vec3 b;
layout(std140) { float z; } q;
void main() { }
";
        let toks = preprocess(src, &tokenize(src), &[]).unwrap();
        let p = parse_recovering(&toks);
        let kinds: Vec<&str> = p
            .unit
            .items
            .iter()
            .map(|i| match i {
                External::Declaration(_) => "declaration",
                External::Function(_) => "function",
                External::Block(_) => "block",
                External::Other(_) => "other",
                External::Broken(_) => "broken",
            })
            .collect();
        assert_eq!(
            kinds,
            ["declaration", "broken", "declaration", "broken", "function"]
        );
        let stop = p.stop.expect("a stop");
        assert_eq!(toks[stop.at as usize].text, "float");
        assert_eq!(stop.expected, Some(";"));
        let External::Broken(span) = &p.unit.items[1] else {
            unreachable!()
        };
        assert_eq!(toks[span.hi as usize - 1].text, "}");
        // The strict parse still refuses it, at the same place.
        assert_eq!(parse(&toks).err(), Some(stop));
    }

    #[test]
    fn parses_a_tutorial_shader() {
        let src = r#"#version 330 core
struct Material { sampler2D diffuse; float shininess; };
struct Attenuation { float k; };
uniform Material material;
uniform vec2 offset, scale[2];
in VS_OUT { vec3 FragPos; vec2 uv; } fs_in;
layout(location = 0) out vec4 color;
float f(float, int);
float atten(Attenuation a, float d) { float Attenuation = a.k * d; return Attenuation; }
void main() {
    float w[3] = float[3](1.0, 2.0, 3.0);
    for (int i = 0; i < 3; ++i) { if (i == 1) continue; w[i] *= 2.0; }
    switch (1) { case 0: break; default: break; }
    vec3 c = texture(material.diffuse, fs_in.uv).rgb * (w[0] > 1.0 ? 1.0 : 0.5);
    color = vec4(c, 1.0);
}
"#;
        assert_eq!(parsed(src), Some(9));
    }

    #[test]
    fn gives_up_on_deep_nesting_instead_of_overflowing() {
        let deep = format!(
            "void main() {{ float x = {}1.0{}; }}",
            "(".repeat(10_000),
            ")".repeat(10_000)
        );
        assert_eq!(parsed(&deep), None);
        let chain = format!("void main() {{ float x = 1.0{}; }}", "+1.0".repeat(8_000));
        assert_eq!(parsed(&chain), None);
        let blocks = format!("void main() {}{}", "{".repeat(5_000), "}".repeat(5_000));
        assert_eq!(parsed(&blocks), None);
    }

    #[test]
    fn integer_literals_read_alike() {
        assert_eq!(parse_int("017"), Some(15));
        assert_eq!(parse_int("0x1Fu"), Some(31));
        assert_eq!(parse_int("0"), Some(0));
        assert_eq!(parse_int("42u"), Some(42));
        assert_eq!(parse_int("09"), None);
        assert_eq!(parse_int("0x"), None);
        assert_eq!(parse_int("99999999999999999999999"), Some(u64::MAX));
    }
}

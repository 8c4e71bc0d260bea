//! What naga-after-the-bridge accepts but GLSL 1.30–3.30 rejects.
//!
//! naga checks Vulkan GLSL 450, which is looser than 1.30–3.30 in places
//! (implicit int→uint, reserved words, qualifier order, the fixed-function
//! built-ins of 1.30). Each rule here is a rule of the user's GLSL version,
//! checked on the user's tokens (not the bridged text), so every diagnostic
//! lands on the user's own line. Rules are listed in docs/VALIDATION.md.

use std::collections::HashSet;
use std::sync::LazyLock;

use naga::{FastHashMap, FastHashSet};

use super::bridge::{self, Bridged};
use super::builtins;
use super::check::{Dialect, PACK420};
use super::preprocess::{self, PpToken};
use super::source::Expanded;
use super::syntax::{External, Parsed, Tok, TypeKind};
use super::token::{self, Kind, Token};
use super::validate::user_location;
use crate::diag::{Diagnostic, Origin};
use crate::stage::Stage;

/// The lint of a tokenized shader. `parsed` is the syntax tree of its
/// preprocessed tokens (`None` where the preprocessor gave up): the rules
/// about declarations read it.
pub fn lint(
    expanded: &Expanded,
    tokens: &[Token],
    parsed: Option<&Parsed>,
    bridged: &Bridged,
    stage: Stage,
) -> Vec<Diagnostic> {
    let version = bridged.version.map_or(110, |v| v.number);
    let compatibility = version < 140 || bridged.version.is_some_and(|v| v.compatibility);
    let code = active_code(&expanded.text, tokens, bridged);
    let brackets = token::Brackets::new(code.iter().map(|t| t.text(&expanded.text)));
    let pack420 = Dialect::new(version, &bridged.extensions).pack420;
    let mut l = Linter {
        src: &expanded.text,
        expanded,
        stage,
        version,
        pack420,
        compatibility,
        all: tokens,
        code,
        brackets,
        out: Vec::new(),
        structs: FastHashSet::default(),
    };
    l.version_line(bridged);
    l.collect_structs();
    l.reserved_words();
    l.builtins();
    l.qualifiers();
    l.stage_interface();
    if let Some(parsed) = parsed {
        l.interface_blocks(parsed);
        l.stray_semicolons(parsed);
    }
    l.literals();
    l.frag_coord_layouts();
    l.comments();
    l.declarations();
    l.entry_point();
    l.layouts();
    // One message per line and text is enough.
    let mut seen = HashSet::new();
    l.out.retain(|d| seen.insert((d.line(), d.message.clone())));
    l.out
}

struct Linter<'a> {
    src: &'a str,
    expanded: &'a Expanded,
    stage: Stage,
    version: u32,
    /// 4.20's relaxations apply (see [`Dialect`]).
    pack420: bool,
    /// The fixed-function built-ins exist (GLSL 1.30, or a compatibility profile).
    compatibility: bool,
    all: &'a [Token],
    code: Vec<Token>,
    /// Matching brackets of `code`.
    brackets: token::Brackets,
    out: Vec<Diagnostic>,
    structs: FastHashSet<String>,
}

const BASIC_TYPES: &[&str] = &[
    "void", "bool", "int", "uint", "float", "vec2", "vec3", "vec4", "bvec2", "bvec3", "bvec4",
    "ivec2", "ivec3", "ivec4", "uvec2", "uvec3", "uvec4", "mat2", "mat3", "mat4", "mat2x2",
    "mat2x3", "mat2x4", "mat3x2", "mat3x3", "mat3x4", "mat4x2", "mat4x3", "mat4x4",
];

const QUALIFIER_WORDS: &[&str] = &[
    "const",
    "uniform",
    "in",
    "out",
    "inout",
    "attribute",
    "varying",
    "centroid",
    "flat",
    "smooth",
    "noperspective",
    "invariant",
    "highp",
    "mediump",
    "lowp",
    "layout",
];

const OTHER_KEYWORDS: &[&str] = &[
    "break",
    "continue",
    "do",
    "for",
    "while",
    "switch",
    "case",
    "default",
    "if",
    "else",
    "true",
    "false",
    "discard",
    "return",
    "struct",
    "precision",
];

/// Words GLSL 1.30 reserves for future use (section 3.6), with the version
/// from which each is no longer merely reserved (it became a keyword or was dropped).
const RESERVED: &[(&str, u32)] = &[
    ("common", 9999),
    ("partition", 9999),
    ("active", 9999),
    ("asm", 9999),
    ("class", 9999),
    ("union", 9999),
    ("enum", 9999),
    ("typedef", 9999),
    ("template", 9999),
    ("this", 9999),
    ("goto", 9999),
    ("inline", 9999),
    ("noinline", 9999),
    ("volatile", 420),
    ("public", 9999),
    ("static", 9999),
    ("extern", 9999),
    ("external", 9999),
    ("interface", 9999),
    ("long", 9999),
    ("short", 9999),
    ("double", 400),
    ("half", 9999),
    ("fixed", 9999),
    ("unsigned", 9999),
    ("superp", 9999),
    ("input", 9999),
    ("output", 9999),
    ("hvec2", 9999),
    ("hvec3", 9999),
    ("hvec4", 9999),
    ("dvec2", 400),
    ("dvec3", 400),
    ("dvec4", 400),
    ("fvec2", 9999),
    ("fvec3", 9999),
    ("fvec4", 9999),
    ("sampler2DRect", 140),
    ("sampler3DRect", 9999),
    ("sampler2DRectShadow", 140),
    ("samplerBuffer", 140),
    ("filter", 9999),
    ("image1D", 420),
    ("image2D", 420),
    ("image3D", 420),
    ("imageCube", 420),
    ("iimage1D", 420),
    ("iimage2D", 420),
    ("iimage3D", 420),
    ("iimageCube", 420),
    ("uimage1D", 420),
    ("uimage2D", 420),
    ("uimage3D", 420),
    ("uimageCube", 420),
    ("image1DArray", 420),
    ("image2DArray", 420),
    ("iimage1DArray", 420),
    ("iimage2DArray", 420),
    ("uimage1DArray", 420),
    ("uimage2DArray", 420),
    ("image1DShadow", 9999),
    ("image2DShadow", 9999),
    ("image1DArrayShadow", 9999),
    ("image2DArrayShadow", 9999),
    ("imageBuffer", 420),
    ("iimageBuffer", 420),
    ("uimageBuffer", 420),
    ("sizeof", 9999),
    ("cast", 9999),
    ("namespace", 9999),
    ("using", 9999),
    ("row_major", 140),
    ("packed", 140),
];

/// Built-ins of the core language, by stage and the version that added them.
const CORE_BUILTINS: &[(&str, &[Stage], u32)] = &[
    ("gl_Position", &[Stage::Vertex, Stage::Geometry], 130),
    ("gl_PointSize", &[Stage::Vertex, Stage::Geometry], 130),
    (
        "gl_ClipDistance",
        &[Stage::Vertex, Stage::Fragment, Stage::Geometry],
        130,
    ),
    ("gl_VertexID", &[Stage::Vertex], 130),
    ("gl_InstanceID", &[Stage::Vertex], 140),
    (
        "gl_PerVertex",
        &[Stage::Vertex, Stage::Geometry, Stage::Fragment],
        150,
    ),
    ("gl_in", &[Stage::Geometry], 150),
    ("gl_Layer", &[Stage::Geometry], 150),
    ("gl_PrimitiveIDIn", &[Stage::Geometry], 150),
    ("gl_PrimitiveID", &[Stage::Geometry, Stage::Fragment], 150),
    ("gl_FragCoord", &[Stage::Fragment], 130),
    ("gl_FrontFacing", &[Stage::Fragment], 130),
    ("gl_PointCoord", &[Stage::Fragment], 130),
    ("gl_FragDepth", &[Stage::Fragment], 130),
    // Deprecated but still in the core language up to 3.30 (Mesa agrees).
    ("gl_FragColor", &[Stage::Fragment], 130),
    ("gl_FragData", &[Stage::Fragment], 130),
    (
        "gl_DepthRange",
        &[Stage::Vertex, Stage::Fragment, Stage::Geometry],
        130,
    ),
    (
        "gl_DepthRangeParameters",
        &[Stage::Vertex, Stage::Fragment, Stage::Geometry],
        130,
    ),
];

const ALL_STAGES: &[Stage] = &[Stage::Vertex, Stage::Fragment, Stage::Geometry];

const CORE_CONSTANTS: &[(&str, u32)] = &[
    ("gl_MaxVertexAttribs", 130),
    ("gl_MaxVertexUniformComponents", 130),
    ("gl_MaxVaryingFloats", 130),
    ("gl_MaxVaryingComponents", 130),
    ("gl_MaxVertexTextureImageUnits", 130),
    ("gl_MaxCombinedTextureImageUnits", 130),
    ("gl_MaxTextureImageUnits", 130),
    ("gl_MaxFragmentUniformComponents", 130),
    ("gl_MaxDrawBuffers", 130),
    ("gl_MaxClipDistances", 130),
    ("gl_MaxVertexOutputComponents", 150),
    ("gl_MaxGeometryInputComponents", 150),
    ("gl_MaxGeometryOutputComponents", 150),
    ("gl_MaxFragmentInputComponents", 150),
    ("gl_MaxGeometryTextureImageUnits", 150),
    ("gl_MaxGeometryOutputVertices", 150),
    ("gl_MaxGeometryTotalOutputComponents", 150),
    ("gl_MaxGeometryUniformComponents", 150),
    ("gl_MaxGeometryVaryingComponents", 150),
];

/// The fixed-function built-ins: in 1.30 and in compatibility profiles only.
const COMPAT_BUILTINS: &[(&str, &[Stage])] = &[
    ("gl_ClipVertex", &[Stage::Vertex]),
    ("gl_Vertex", &[Stage::Vertex]),
    ("gl_Normal", &[Stage::Vertex]),
    ("gl_MultiTexCoord0", &[Stage::Vertex]),
    ("gl_MultiTexCoord1", &[Stage::Vertex]),
    ("gl_MultiTexCoord2", &[Stage::Vertex]),
    ("gl_MultiTexCoord3", &[Stage::Vertex]),
    ("gl_MultiTexCoord4", &[Stage::Vertex]),
    ("gl_MultiTexCoord5", &[Stage::Vertex]),
    ("gl_MultiTexCoord6", &[Stage::Vertex]),
    ("gl_MultiTexCoord7", &[Stage::Vertex]),
    ("gl_FogCoord", &[Stage::Vertex]),
    ("gl_FrontColor", &[Stage::Vertex]),
    ("gl_BackColor", &[Stage::Vertex]),
    ("gl_FrontSecondaryColor", &[Stage::Vertex]),
    ("gl_BackSecondaryColor", &[Stage::Vertex]),
    ("gl_Color", ALL_STAGES),
    ("gl_SecondaryColor", ALL_STAGES),
    ("gl_TexCoord", ALL_STAGES),
    ("gl_FogFragCoord", ALL_STAGES),
    ("gl_ModelViewMatrix", ALL_STAGES),
    ("gl_ProjectionMatrix", ALL_STAGES),
    ("gl_ModelViewProjectionMatrix", ALL_STAGES),
    ("gl_TextureMatrix", ALL_STAGES),
    ("gl_NormalMatrix", ALL_STAGES),
    ("gl_ModelViewMatrixInverse", ALL_STAGES),
    ("gl_ProjectionMatrixInverse", ALL_STAGES),
    ("gl_ModelViewProjectionMatrixInverse", ALL_STAGES),
    ("gl_TextureMatrixInverse", ALL_STAGES),
    ("gl_ModelViewMatrixTranspose", ALL_STAGES),
    ("gl_ProjectionMatrixTranspose", ALL_STAGES),
    ("gl_ModelViewProjectionMatrixTranspose", ALL_STAGES),
    ("gl_TextureMatrixTranspose", ALL_STAGES),
    ("gl_ModelViewMatrixInverseTranspose", ALL_STAGES),
    ("gl_ProjectionMatrixInverseTranspose", ALL_STAGES),
    ("gl_ModelViewProjectionMatrixInverseTranspose", ALL_STAGES),
    ("gl_TextureMatrixInverseTranspose", ALL_STAGES),
    ("gl_NormalScale", ALL_STAGES),
    ("gl_ClipPlane", ALL_STAGES),
    ("gl_Point", ALL_STAGES),
    ("gl_PointParameters", ALL_STAGES),
    ("gl_FrontMaterial", ALL_STAGES),
    ("gl_BackMaterial", ALL_STAGES),
    ("gl_MaterialParameters", ALL_STAGES),
    ("gl_LightSource", ALL_STAGES),
    ("gl_LightSourceParameters", ALL_STAGES),
    ("gl_LightModel", ALL_STAGES),
    ("gl_LightModelParameters", ALL_STAGES),
    ("gl_FrontLightModelProduct", ALL_STAGES),
    ("gl_BackLightModelProduct", ALL_STAGES),
    ("gl_LightModelProducts", ALL_STAGES),
    ("gl_FrontLightProduct", ALL_STAGES),
    ("gl_BackLightProduct", ALL_STAGES),
    ("gl_LightProducts", ALL_STAGES),
    ("gl_TextureEnvColor", ALL_STAGES),
    ("gl_EyePlaneS", ALL_STAGES),
    ("gl_EyePlaneT", ALL_STAGES),
    ("gl_EyePlaneR", ALL_STAGES),
    ("gl_EyePlaneQ", ALL_STAGES),
    ("gl_ObjectPlaneS", ALL_STAGES),
    ("gl_ObjectPlaneT", ALL_STAGES),
    ("gl_ObjectPlaneR", ALL_STAGES),
    ("gl_ObjectPlaneQ", ALL_STAGES),
    ("gl_Fog", ALL_STAGES),
    ("gl_FogParameters", ALL_STAGES),
    ("gl_MaxLights", ALL_STAGES),
    ("gl_MaxClipPlanes", ALL_STAGES),
    ("gl_MaxTextureUnits", ALL_STAGES),
    ("gl_MaxTextureCoords", ALL_STAGES),
];

// Every identifier of every save goes through these: hash them.
static BASIC_TYPE_SET: LazyLock<FastHashSet<&str>> =
    LazyLock::new(|| BASIC_TYPES.iter().copied().collect());
static QUALIFIER_SET: LazyLock<FastHashSet<&str>> =
    LazyLock::new(|| QUALIFIER_WORDS.iter().copied().collect());
static KEYWORD_SET: LazyLock<FastHashSet<&str>> =
    LazyLock::new(|| OTHER_KEYWORDS.iter().copied().collect());
static RESERVED_MAP: LazyLock<FastHashMap<&str, u32>> =
    LazyLock::new(|| RESERVED.iter().copied().collect());

fn is_type_word(t: &str) -> bool {
    // Every type starts with a lowercase letter; most tokens do not.
    t.as_bytes().first().is_some_and(u8::is_ascii_lowercase)
        && (BASIC_TYPE_SET.contains(t) || bridge::is_sampler_type(t))
}

fn is_qualifier(t: &str) -> bool {
    QUALIFIER_SET.contains(t)
}

fn is_other_keyword(t: &str) -> bool {
    KEYWORD_SET.contains(t)
}

impl<'a> Linter<'a> {
    fn t(&self, k: usize) -> &'a str {
        self.code.get(k).map_or("", |t| t.text(self.src))
    }

    fn error_at(&mut self, k: usize, message: impl Into<String>) {
        let Some(tok) = self.code.get(k).copied() else {
            return;
        };
        self.error_tok(tok, message);
    }

    fn error_tok(&mut self, tok: Token, message: impl Into<String>) {
        self.error_place(tok.line, tok.column, tok.end - tok.start, message);
    }

    fn error_place(&mut self, line: u32, column: u32, length: usize, message: impl Into<String>) {
        let loc = user_location(self.expanded, line, column);
        self.out.push(
            Diagnostic::error(Origin::Lint, message)
                .at(loc)
                .with_length(length as u32),
        );
    }

    fn matching(&self, k: usize) -> Option<usize> {
        self.brackets.closing(k)
    }

    /// Whether the shader names an extension on a preprocessor line.
    fn extension(&self, name: &str) -> bool {
        token::directive_names(self.src, self.all, name)
    }

    fn is_type(&self, t: &str) -> bool {
        t.as_bytes()
            .first()
            .is_some_and(|b| b.is_ascii_alphabetic() || *b == b'_')
            && (is_type_word(t) || self.structs.contains(t))
    }

    fn ver(&self) -> String {
        format!("GLSL {}.{:02}", self.version / 100, self.version % 100)
    }

    // ---- rules ----

    fn version_line(&mut self, bridged: &Bridged) {
        match bridged.version {
            None => {
                let d = Diagnostic::error(
                    Origin::Lint,
                    "missing #version: without one a shader is GLSL 1.10; write `#version 330 core`",
                );
                let (line, column) = self.code.first().map_or((1, 1), |t| (t.line, t.column));
                self.out
                    .push(d.at(user_location(self.expanded, line, column)));
            }
            Some(v) => {
                let known = matches!(
                    v.number,
                    110 | 120 | 130 | 140 | 150 | 330 | 400 | 410 | 420 | 430 | 440 | 450 | 460
                );
                let loc = user_location(self.expanded, v.line, 1);
                // The word after the number, if any.
                let words: Vec<&str> = self
                    .expanded
                    .text
                    .lines()
                    .nth(v.line as usize - 1)
                    .unwrap_or("")
                    .split("//")
                    .next()
                    .unwrap_or("")
                    .split_whitespace()
                    .collect();
                let profile = words
                    .iter()
                    .position(|w| w.ends_with("version"))
                    .and_then(|i| words.get(i + 2));
                // `300 es`, and `100` (ES 1.00, which has no profile word).
                if profile == Some(&"es") || v.number == 100 {
                    self.out.push(
                        Diagnostic::error(
                            Origin::Lint,
                            format!(
                                "#version {}{}: that is GLSL ES (OpenGL ES, WebGL), which shadelab does not check; \
                                 it checks desktop GLSL 1.30–3.30, e.g. `#version 330 core`",
                                v.number,
                                if profile.is_some() { " es" } else { "" }
                            ),
                        )
                        .at(loc),
                    );
                    return;
                }
                if !known {
                    self.out.push(
                        Diagnostic::error(
                            Origin::Lint,
                            format!("#version {}: no such GLSL version", v.number),
                        )
                        .at(loc),
                    );
                    return;
                }
                if let Some(p) = profile {
                    if v.number < 150 {
                        self.out.push(
                            Diagnostic::error(
                                Origin::Lint,
                                format!(
                                    "#version {}: profiles (`{p}`) exist from GLSL 1.50",
                                    v.number
                                ),
                            )
                            .at(loc.clone()),
                        );
                    } else if *p != "core" && *p != "compatibility" {
                        self.out.push(
                            Diagnostic::error(
                                Origin::Lint,
                                format!("\"{p}\" is not a shading language profile; it must be `core` or `compatibility`"),
                            )
                            .at(loc.clone()),
                        );
                    }
                }
                if v.number < 130 {
                    self.out.push(
                        Diagnostic::warning(
                            Origin::Lint,
                            format!(
                                "#version {}: shadelab targets GLSL 1.30–3.30; older shaders are checked as 1.30",
                                v.number
                            ),
                        )
                        .at(loc),
                    );
                }
            }
        }
    }

    /// The struct names, which are types to the precision rule.
    fn collect_structs(&mut self) {
        for k in 1..self.code.len() {
            if self.t(k - 1) == "struct" && self.code[k].kind == Kind::Ident {
                self.structs.insert(self.t(k).to_string());
            }
        }
    }

    fn reserved_words(&mut self) {
        for k in 0..self.code.len() {
            let tok = self.code[k];
            if tok.kind != Kind::Ident {
                continue;
            }
            let text = tok.text(self.src);
            if let Some(&until) = RESERVED_MAP.get(text) {
                let in_layout = self.inside_layout(k);
                if self.version < until && !in_layout {
                    self.error_at(k, format!("`{text}` is a reserved word in {}", self.ver()));
                    continue;
                }
            }
            if text.as_bytes().windows(2).any(|w| w == b"__")
                && !matches!(text, "__LINE__" | "__FILE__" | "__VERSION__")
            {
                // Reserved by the spec, but drivers only warn.
                self.warn_at(
                    k,
                    format!("`{text}`: names containing two consecutive underscores are reserved"),
                );
                continue;
            }
            // A keyword used as a name: `float sampler1D;`, `int mediump;`.
            let is_keyword = is_type_word(text)
                || is_qualifier(text)
                || is_other_keyword(text)
                || (text == "layout" && self.version >= 140);
            if is_keyword
                && k > 0
                && (self.is_type(self.t(k - 1)) || self.t(k - 1) == ",")
                && matches!(self.t(k + 1), ";" | "=" | "," | "[")
                && self.t(k - 1) != "("
            {
                let prev_is_type = self.is_type(self.t(k - 1));
                if prev_is_type {
                    self.error_at(
                        k,
                        format!("`{text}` is a keyword and cannot be used as a name"),
                    );
                }
            }
        }
    }

    fn inside_layout(&self, k: usize) -> bool {
        let mut depth = 0;
        let mut j = k;
        while j > 0 {
            j -= 1;
            match self.t(j) {
                ")" => depth += 1,
                "(" => {
                    if depth == 0 {
                        return j > 0 && self.t(j - 1) == "layout";
                    }
                    depth -= 1;
                }
                ";" | "{" | "}" => return false,
                _ => {}
            }
        }
        false
    }

    fn builtins(&mut self) {
        for k in 0..self.code.len() {
            let tok = self.code[k];
            if tok.kind != Kind::Ident || self.t(k.wrapping_sub(1)) == "." {
                continue;
            }
            let text = tok.text(self.src);
            if let Some((since, extension)) = builtins::introduced(text)
                && self.version < since
                && self.t(k + 1) == "("
                && !self.declares_function(text)
            {
                let major = since / 100;
                let minor = since % 100 / 10;
                self.error_at(
                    k,
                    format!(
                        "`{text}()` needs GLSL {major}.{minor:02} or `#extension {extension} : enable`; {} has no such built-in",
                        self.ver()
                    ),
                );
                continue;
            }
            if !text.starts_with("gl_") {
                continue;
            }
            let core = CORE_BUILTINS
                .iter()
                .find(|b| b.0 == text)
                .map(|b| (b.1, b.2))
                .or_else(|| {
                    CORE_CONSTANTS
                        .iter()
                        .find(|c| c.0 == text)
                        .map(|c| (ALL_STAGES, c.1))
                });
            if let Some((stages, since)) = core {
                if !stages.contains(&self.stage) {
                    self.error_at(
                        k,
                        format!(
                            "`{text}` is not available in a {} shader",
                            stage_word(self.stage)
                        ),
                    );
                } else if self.version < since {
                    self.error_at(k, format!("`{text}` does not exist in {}", self.ver()));
                }
                continue;
            }
            if let Some(&(_, stages)) = COMPAT_BUILTINS.iter().find(|b| b.0 == text) {
                if !self.compatibility {
                    self.error_at(
                        k,
                        format!(
                            "`{text}` is undeclared: the fixed-function built-ins were removed in GLSL 1.40 (use `#version {} compatibility` or your own uniform/input)",
                            self.version.max(150)
                        ),
                    );
                } else if !stages.contains(&self.stage) {
                    self.error_at(
                        k,
                        format!(
                            "`{text}` is not available in a {} shader",
                            stage_word(self.stage)
                        ),
                    );
                }
                continue;
            }
            self.error_at(
                k,
                format!(
                    "`{text}` is undeclared; names beginning with `gl_` are reserved for built-ins"
                ),
            );
        }
    }

    /// Whether the shader declares a function of this name (its own
    /// `fma()` is no use of the built-in).
    fn declares_function(&self, name: &str) -> bool {
        (1..self.code.len()).any(|j| {
            self.t(j) == name
                && self.t(j + 1) == "("
                && self.code[j - 1].kind == Kind::Ident
                && self.t(j - 1) != "return"
        })
    }

    /// Qualifier order (strict before 4.20), interpolation placement, and
    /// precision qualifiers only before float, int and sampler types.
    fn qualifiers(&mut self) {
        let rank = |q: &str| match q {
            "invariant" => Some(0),
            "smooth" | "flat" | "noperspective" => Some(1),
            "centroid" => Some(2),
            "const" | "in" | "out" | "inout" | "attribute" | "varying" | "uniform" => Some(3),
            "highp" | "mediump" | "lowp" => Some(4),
            _ => None,
        };
        let mut k = 0;
        while k < self.code.len() {
            if rank(self.t(k)).is_none() || (k > 0 && rank(self.t(k - 1)).is_some()) {
                k += 1;
                continue;
            }
            // A run of qualifiers starting at k.
            let start = k;
            let mut end = k;
            while end < self.code.len() && rank(self.t(end)).is_some() {
                end += 1;
            }
            let words: Vec<&str> = (start..end).map(|j| self.t(j)).collect();
            let next = self.t(end).to_string();
            let mut errors: Vec<(usize, String)> = Vec::new();
            for w in 1..words.len() {
                let (a, b) = (rank(words[w - 1]).unwrap(), rank(words[w]).unwrap());
                // `centroid` right before in/out/varying is one storage qualifier.
                if b < a && !self.pack420 {
                    let what = match rank(words[w]) {
                        Some(4) => {
                            "precision qualifiers must come last, just before the type".to_string()
                        }
                        _ => format!(
                            "`{}` must come before `{}`: qualifiers go invariant, interpolation, storage, precision",
                            words[w],
                            words[w - 1]
                        ),
                    };
                    errors.push((start + w, what));
                }
            }
            let has = |q: &str| words.contains(&q);
            let interp = words
                .iter()
                .find(|w| matches!(**w, "smooth" | "flat" | "noperspective"))
                .copied();
            if let Some(i) = interp {
                if has("varying") {
                    errors.push((start, format!("`{i}` cannot be used with the deprecated `varying`; use `{i} in`/`{i} out`")));
                }
                if self.stage == Stage::Vertex && (has("in") || has("attribute")) {
                    errors.push((
                        start,
                        format!("`{i}` cannot be applied to vertex shader inputs"),
                    ));
                }
                if self.stage == Stage::Fragment && has("out") {
                    errors.push((
                        start,
                        format!("`{i}` cannot be applied to fragment shader outputs"),
                    ));
                }
            }
            if has("centroid") {
                if self.stage == Stage::Vertex && (has("in") || has("attribute")) {
                    errors.push((
                        start,
                        "`centroid` cannot be applied to vertex shader inputs".into(),
                    ));
                }
                if self.stage == Stage::Fragment && has("out") {
                    errors.push((
                        start,
                        "`centroid` cannot be applied to fragment shader outputs".into(),
                    ));
                }
            }
            if let Some(p) = words.iter().position(|w| rank(w) == Some(4)) {
                let target = next.as_str();
                let ok = matches!(target, "float" | "int" | "uint")
                    || target.starts_with("vec")
                    || target.starts_with("ivec")
                    || target.starts_with("uvec")
                    || target.starts_with("mat")
                    || bridge::is_sampler_type(target);
                if !ok {
                    let why = if self.structs.contains(target) {
                        "precision qualifiers cannot be applied to structures".to_string()
                    } else if target.starts_with("bool") || target.starts_with("bvec") {
                        "precision qualifiers apply only to float, int and sampler types, not bool"
                            .to_string()
                    } else {
                        format!(
                            "a precision qualifier must be followed by a type, found `{target}`"
                        )
                    };
                    errors.push((start + p, why));
                }
            }
            for (at, message) in errors {
                self.error_at(at, message);
            }
            k = end;
        }
        // `precision` statements: only float, int and sampler types.
        for k in 0..self.code.len() {
            if self.t(k) == "precision" {
                let ty = self.t(k + 2).to_string();
                if !(ty == "float" || ty == "int" || bridge::is_sampler_type(&ty)) {
                    self.error_at(
                        k + 2,
                        format!("default precision can be set only for float, int and sampler types, not `{ty}`"),
                    );
                }
            }
        }
    }

    /// Stage inputs and outputs: their types and explicit locations.
    fn stage_interface(&mut self) {
        let has_ext = self.extension("GL_ARB_explicit_attrib_location");
        // Separate shader objects give every input and output a location.
        let separate = self.extension("GL_ARB_separate_shader_objects");
        let blocks = self.extension("GL_ARB_uniform_buffer_object");
        for k in 0..self.code.len() {
            // `layout(location = …)` on an in/out.
            if self.t(k) == "layout" && self.t(k + 1) == "(" {
                let close = self.matching(k + 1).unwrap_or(k + 1);
                let has_location = (k + 2..close).any(|j| self.t(j) == "location");
                let after = self.t(close + 1);
                if has_location
                    && matches!(after, "in" | "out")
                    && self.version < 330
                    && !has_ext
                    && !separate
                {
                    self.error_at(
                        k,
                        format!(
                            "`layout(location = …)` on a shader {} needs GLSL 3.30 or `#extension GL_ARB_explicit_attrib_location : enable`",
                            if after == "in" { "input" } else { "output" }
                        ),
                    );
                }
                // Extensions that bring `layout` to 1.30.
                if self.version < 140 && !has_ext && !separate && !blocks {
                    self.error_at(k, format!("`layout` is not a keyword in {}", self.ver()));
                }
            }
        }
        // `attribute` and `varying` outside a compatibility profile.
        for k in 0..self.code.len() {
            let word = self.t(k);
            if matches!(word, "attribute" | "varying")
                && !self.compatibility
                && self.depth_at(k) == 0
            {
                self.warn_at(k, format!("`{word}` is deprecated; use `in`/`out`"));
            }
        }
    }

    fn warn_at(&mut self, k: usize, message: impl Into<String>) {
        let Some(tok) = self.code.get(k).copied() else {
            return;
        };
        let loc = user_location(self.expanded, tok.line, tok.column);
        self.out.push(
            Diagnostic::warning(Origin::Lint, message)
                .at(loc)
                .with_length((tok.end - tok.start) as u32),
        );
    }

    /// A `;` alone at global scope is GLSL 4.60's; before it the grammar has
    /// none (glslang rejects it, Mesa accepts it): one warning, at the first.
    fn stray_semicolons(&mut self, parsed: &Parsed) {
        if self.version >= 460 {
            return;
        }
        let stray = parsed.unit.items.iter().find_map(|item| match item {
            External::Other(span) if span.hi == span.lo + 1 => {
                let t = &parsed.tokens[span.lo as usize];
                (t.text == ";").then_some(t)
            }
            _ => None,
        });
        if let Some(t) = stray {
            let loc = user_location(self.expanded, t.line, t.column);
            self.out.push(
                Diagnostic::warning(
                    Origin::Lint,
                    "a `;` with no declaration: GLSL allows one at global scope only from 4.60 (Mesa accepts it, glslang rejects it)",
                )
                .at(loc)
                .with_length(1),
            );
        }
    }

    /// Interface blocks (1.40 uniform blocks, 1.50 in/out blocks).
    /// Rules of GLSL 1.30–3.30 for interface blocks, on the tree's blocks.
    fn interface_blocks(&mut self, parsed: &Parsed) {
        let mut seen: HashSet<(&str, &str)> = HashSet::new();
        for item in &parsed.unit.items {
            let External::Block(b) = item else {
                continue;
            };
            let Some(&(storage, storage_at)) = b
                .qualifiers
                .words
                .iter()
                .find(|(w, _)| matches!(*w, "uniform" | "in" | "out"))
            else {
                continue;
            };
            let at = |t: Tok| &parsed.tokens[t as usize];
            let (name, name_at) = b.name;
            if storage != "uniform" && self.version < 150 {
                self.error_pp(
                    at(storage_at),
                    format!("`{storage}` interface blocks need GLSL 1.50"),
                );
            }
            if storage == "uniform" && self.version < 140 {
                self.error_pp(at(storage_at), "uniform blocks need GLSL 1.40");
            }
            if (storage == "in" && self.stage == Stage::Vertex)
                || (storage == "out" && self.stage == Stage::Fragment)
            {
                self.error_pp(
                    at(storage_at),
                    format!(
                        "`{storage}` interface blocks are not allowed in a {} shader",
                        stage_word(self.stage)
                    ),
                );
            }
            if !seen.insert((storage, name)) {
                self.error_pp(
                    at(name_at),
                    format!("interface block `{name}` is declared twice"),
                );
            }
            for m in &b.members {
                for &(word, word_at) in &m.qualifiers.words {
                    if matches!(word, "attribute" | "varying") {
                        self.error_pp(
                            at(word_at),
                            format!("`{word}` cannot be used on an interface block member"),
                        );
                    }
                    if matches!(word, "in" | "out" | "uniform") && word != storage {
                        self.error_pp(
                            at(word_at),
                            format!(
                                "member qualifier `{word}` does not match the `{storage}` block"
                            ),
                        );
                    }
                }
                let ty_at = at(m.ty.span.lo);
                match &m.ty.kind {
                    TypeKind::Struct(_) => {
                        self.error_pp(ty_at, "structs cannot be defined inside an interface block")
                    }
                    TypeKind::Named(t) if storage == "uniform" && bridge::is_sampler_type(t) => {
                        self.error_pp(
                            ty_at,
                            format!("uniform blocks cannot hold samplers (`{t}`)"),
                        )
                    }
                    TypeKind::Named(t)
                        if (t.starts_with("bool") || t.starts_with("bvec"))
                            && storage != "uniform" =>
                    {
                        self.error_pp(
                            ty_at,
                            format!("shader inputs and outputs cannot be of type `{t}`"),
                        )
                    }
                    _ => {}
                }
            }
            // Where the block's `{` and `}` are among the lint's tokens.
            let close_tok = b.instance.as_ref().map_or(b.span.hi - 2, |i| i.at - 1);
            let (Some(open), Some(close)) = (
                self.code_index(at(name_at + 1)),
                self.code_index(at(close_tok)),
            ) else {
                continue;
            };
            match &b.instance {
                Some(inst) => self.block_instance_uses(inst.name, !inst.array.is_empty(), close),
                None => {
                    let block_at = self.code_index(at(b.span.lo)).unwrap_or(open);
                    self.unnamed_block_members(open, close, block_at)
                }
            }
        }
    }

    /// The position among the lint's tokens of a preprocessed token the
    /// user wrote.
    fn code_index(&self, t: &PpToken) -> Option<usize> {
        if t.from_macro {
            return None;
        }
        self.code.binary_search_by_key(&t.offset, |c| c.start).ok()
    }

    fn error_pp(&mut self, t: &PpToken, message: impl Into<String>) {
        self.error_place(t.line, t.column, t.text.len(), message);
    }

    fn block_instance_uses(&mut self, inst: &str, arrayed: bool, after: usize) {
        for j in after + 2..self.code.len() {
            if self.t(j) != inst || self.t(j.wrapping_sub(1)) == "." {
                continue;
            }
            if arrayed && self.t(j + 1) == "." {
                self.error_at(
                    j,
                    format!("`{inst}` is an array of blocks: index it before taking a member"),
                );
            }
        }
    }

    fn unnamed_block_members(&mut self, open: usize, close: usize, block_at: usize) {
        let mut names = Vec::new();
        for j in open + 1..close {
            if self.code[j].kind == Kind::Ident
                && matches!(self.t(j + 1), ";" | "[" | ",")
                && !is_type_word(self.t(j))
            {
                names.push((j, self.t(j).to_string()));
            }
        }
        for (j, name) in names {
            // Unnamed block members live in the global scope.
            let clash = (0..self.code.len()).any(|q| {
                (q < block_at || q > close)
                    && self.t(q) == name
                    && (self.is_type(self.t(q.wrapping_sub(1))) || self.t(q.wrapping_sub(1)) == "]")
                    && matches!(self.t(q + 1), ";" | "[" | "," | "=")
                    && self.depth_at(q) == 0
            });
            if clash {
                self.error_at(
                    j,
                    format!("`{name}` is already declared in the global scope"),
                );
            }
        }
    }

    fn depth_at(&self, k: usize) -> i32 {
        let mut depth = 0;
        for j in 0..k {
            match self.t(j) {
                "{" => depth += 1,
                "}" => depth -= 1,
                _ => {}
            }
        }
        depth
    }

    /// int ↔ uint without a constructor: GLSL before 4.00 has no such implicit conversion.
    /// Integer literals that do not fit in 32 bits, and malformed float literals.
    fn literals(&mut self) {
        for k in 0..self.code.len() {
            let tok = self.code[k];
            if tok.kind != Kind::Number {
                continue;
            }
            let text = tok.text(self.src);
            let bytes = text.as_bytes();
            let hex = bytes.len() > 1 && bytes[0] == b'0' && matches!(bytes[1], b'x' | b'X');
            let is_float = !hex
                && bytes
                    .iter()
                    .any(|b| matches!(b, b'.' | b'e' | b'E' | b'f' | b'F'));
            if is_float {
                // Rust's float grammar matches GLSL's once the suffix is off.
                let body = text
                    .strip_suffix("lf")
                    .or_else(|| text.strip_suffix("LF"))
                    .or_else(|| text.strip_suffix(['f', 'F']))
                    .unwrap_or(text);
                if body.parse::<f64>().is_err() {
                    self.error_at(k, format!("`{text}` is not a valid float literal"));
                }
                continue;
            }
            match super::syntax::parse_int(text) {
                Some(v) if v > u32::MAX as u64 => {
                    self.error_at(
                        k,
                        format!("integer literal `{text}` does not fit in 32 bits"),
                    );
                }
                None if !text.to_ascii_lowercase().ends_with("lf") => {
                    self.error_at(k, format!("`{text}` is not a valid integer literal"));
                }
                _ => {}
            }
        }
    }

    /// Unterminated block comments.
    fn comments(&mut self) {
        let unterminated: Vec<Token> = self
            .all
            .iter()
            .filter(|t| {
                // `/*/` ends with `*/` but is not closed: a closed one is 4 bytes or more.
                t.kind == Kind::BlockComment
                    && (!t.text(self.src).ends_with("*/") || t.end - t.start < 4)
            })
            .copied()
            .collect();
        for t in unterminated {
            self.error_tok(
                t,
                "unterminated `/*` comment: it runs to the end of the file",
            );
        }
        // Bytes that were not UTF-8 in comments were read as U+FFFD
        // (`source::decode`): one warning, at the first.
        let mut replaced = self.all.iter().filter(|t| {
            matches!(t.kind, Kind::LineComment | Kind::BlockComment)
                && t.text(self.src).contains('\u{fffd}')
        });
        if let Some(first) = replaced.next().copied() {
            let more = replaced.count();
            let text = first.text(self.src);
            let at = text.find('\u{fffd}').unwrap_or(0);
            let before = &text[..at];
            let (line, column) = match before.rfind('\n') {
                Some(nl) => (
                    first.line + before.matches('\n').count() as u32,
                    (at - nl) as u32,
                ),
                None => (first.line, first.column + at as u32),
            };
            let others = match more {
                0 => String::new(),
                1 => " (and in 1 more comment)".to_string(),
                n => format!(" (and in {n} more comments)"),
            };
            let loc = user_location(self.expanded, line, column);
            self.out.push(
                Diagnostic::warning(
                    Origin::Lint,
                    format!(
                        "a byte that is not UTF-8 in a comment{others}, read as U+FFFD: compilers ignore comments, but save the file as UTF-8"
                    ),
                )
                .at(loc)
                .with_length(3),
            );
        }
    }

    /// Global declarations: `const` without initialiser, initialised inputs
    /// and outputs, uniform initialisers of the wrong type, names declared
    /// twice, structs defined twice, and a missing `;` between declarations.
    fn declarations(&mut self) {
        let mut depth = 0i32;
        let mut parens = 0i32;
        let mut structs_seen: FastHashSet<String> = FastHashSet::default();
        for k in 0..self.code.len() {
            match self.t(k) {
                "{" => depth += 1,
                "}" => depth -= 1,
                "(" => parens += 1,
                ")" => parens -= 1,
                _ => {}
            }
            let tok = self.code[k];
            if tok.kind != Kind::Ident {
                continue;
            }
            let name = self.t(k);
            if self.t(k.wrapping_sub(1)) == "struct" && self.t(k + 1) == "{" {
                if !structs_seen.insert(name.to_string()) {
                    self.error_at(k, format!("struct `{name}` is defined twice"));
                }
                continue;
            }
            // A missing `;`: a declared name followed by the next declaration's qualifier.
            if depth == 0
                && parens == 0
                && k > 0
                && self.code[k - 1].kind == Kind::Ident
                && self.code[k - 1].line < tok.line
                && matches!(
                    name,
                    "in" | "out"
                        | "uniform"
                        | "const"
                        | "layout"
                        | "attribute"
                        | "varying"
                        | "flat"
                        | "smooth"
                        | "struct"
                )
                && !is_type_word(self.t(k - 1))
                && !is_qualifier(self.t(k - 1))
                && !is_other_keyword(self.t(k - 1))
            {
                let prev = self.code[k - 1];
                let at = Token {
                    start: prev.end,
                    end: prev.end,
                    column: prev.column + (prev.end - prev.start) as u32,
                    ..prev
                };
                let prev_text = prev.text(self.src).to_string();
                self.error_tok(at, format!("missing semicolon after `{prev_text}`"));
                continue;
            }
            // `const` without an initialiser, initialised inputs and outputs,
            // uniform initialisers and names declared twice are the checker's
            // rules, on the tree.
        }
    }

    /// `main` takes no parameters and returns void; `discard` is fragment-only.
    fn entry_point(&mut self) {
        for k in 1..self.code.len() {
            if self.t(k) == "main" && self.t(k + 1) == "(" && self.code[k - 1].kind == Kind::Ident {
                let close = self.matching(k + 1).unwrap_or(k + 1);
                let params: Vec<&str> = (k + 2..close).map(|j| self.t(j)).collect();
                let returns = self.t(k - 1);
                if !(params.is_empty() || params == ["void"]) || returns != "void" {
                    self.error_at(k, "`main` takes no parameters and returns void");
                }
            }
            if self.t(k) == "discard" && self.stage != Stage::Fragment {
                self.error_at(k, "`discard` is only allowed in fragment shaders");
            }
        }
    }

    /// Layout qualifiers newer than the user's version.
    fn layouts(&mut self) {
        // GL_ARB_separate_shader_objects gives varyings locations before 4.10.
        // (An extension none of our judges models makes the whole shader
        // unchecked: `validate`.)
        let separate = self.extension("GL_ARB_separate_shader_objects");
        for k in 0..self.code.len() {
            if self.t(k) != "layout" || self.t(k + 1) != "(" {
                continue;
            }
            let close = self.matching(k + 1).unwrap_or(k + 1);
            if self.t(close + 1) == "layout" && !self.pack420 {
                self.error_at(
                    close + 1,
                    format!("a second `layout(…)` on one declaration needs GLSL 4.20 or `#extension {PACK420}`; put the items in one"),
                );
            }
            let storage = (close + 1..self.code.len())
                .map(|j| self.t(j))
                .find(|t| matches!(*t, "in" | "out" | "uniform"))
                .unwrap_or("");
            for j in k + 2..close {
                match self.t(j) {
                    "binding" if !self.pack420 => {
                        self.error_at(j, format!("`layout(binding = …)` needs GLSL 4.20 or `#extension {PACK420}`; in {} set the unit with glUniform1i", self.ver()));
                    }
                    "location" if self.version < 410 => {
                        let bad = !separate
                            && ((storage == "out" && self.stage == Stage::Vertex)
                                || (storage == "in" && self.stage == Stage::Fragment));
                        if bad {
                            self.error_at(j, format!("`layout(location = …)` on a {} shader {} needs GLSL 4.10 (only vertex inputs and fragment outputs take locations in {})", stage_word(self.stage), if storage == "in" { "input" } else { "output" }, self.ver()));
                        }
                        if storage == "uniform"
                            && self.version < 430
                            && !self.extension("GL_ARB_explicit_uniform_location")
                        {
                            self.error_at(j, "`layout(location = …)` on a uniform needs GLSL 4.30 or GL_ARB_explicit_uniform_location");
                        }
                    }
                    word @ ("points"
                    | "lines"
                    | "lines_adjacency"
                    | "triangles"
                    | "triangles_adjacency"
                    | "line_strip"
                    | "triangle_strip"
                    | "max_vertices"
                    | "invocations")
                        if self.stage != Stage::Geometry =>
                    {
                        self.error_at(j, format!("`layout({word})` belongs to a geometry shader, and this file is checked as a {} shader (name it .geom or pass --stage geom)", stage_word(self.stage)));
                    }
                    _ => {}
                }
            }
        }
    }

    /// Every redeclaration of gl_FragCoord must carry the same layout.
    fn frag_coord_layouts(&mut self) {
        let mut first: Option<String> = None;
        for k in 0..self.code.len() {
            if self.t(k) != "gl_FragCoord" || !(k > 0 && self.t(k - 1) == "vec4") {
                continue;
            }
            // Find `layout(...)` before `in vec4 gl_FragCoord`.
            let mut quals = String::new();
            let mut j = k - 1;
            while j > 0 && self.t(j - 1) != ";" && self.t(j - 1) != "}" {
                j -= 1;
            }
            if self.t(j) == "layout" {
                let close = self.matching(j + 1).unwrap_or(j + 1);
                let mut words: Vec<&str> = (j + 2..close)
                    .map(|q| self.t(q))
                    .filter(|w| *w != ",")
                    .collect();
                words.sort();
                quals = words.join(",");
            }
            match &first {
                None => first = Some(quals),
                Some(f) if *f != quals => {
                    self.error_at(k, format!("gl_FragCoord is redeclared with different layout qualifiers ({quals}) from the first ({f})"));
                }
                _ => {}
            }
        }
    }
}

/// The code tokens the preprocessor keeps, as far as a simple evaluator can
/// tell: `#ifdef`/`#ifndef`/`#if defined`/`#if 0|1` on macros the shader or
/// its version defines. Other conditions count as true, so a doubtful branch is linted.
/// The code tokens the preprocessor does not surely skip.
fn active_code(src: &str, tokens: &[Token], bridged: &Bridged) -> Vec<Token> {
    let skipped = preprocess::surely_skipped(src, tokens, &bridged.defines);
    tokens
        .iter()
        .zip(skipped)
        .filter(|(t, skipped)| !t.is_trivia() && !t.directive && !skipped)
        .map(|(t, _)| *t)
        .collect()
}

fn stage_word(stage: Stage) -> &'static str {
    stage.word()
}

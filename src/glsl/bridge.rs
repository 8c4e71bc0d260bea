//! The dialect bridge: GLSL 1.30–3.30 (core or compatibility) in, GLSL 450 with
//! Vulkan rules out, for naga's front end.
//!
//! It works on [`token`](super::token) streams and never adds or removes a
//! line, so naga's line numbers are the user's. Each rewrite is documented in
//! docs/VALIDATION.md; the column map lets columns map back too.

use std::sync::LazyLock;

use naga::{FastHashMap, FastHashSet};

// Fx hashing: the bridge looks names up per token, where SipHash shows.
type HashMap<K, V> = FastHashMap<K, V>;
type HashSet<T> = FastHashSet<T>;

use super::constant;
use super::edit::{self, ColumnMap, Edit};
use super::preprocess::{self, PpToken};
use super::syntax::{self, ExprKind, External, Parsed, Stmt, Tok, TypeKind};
use super::token::{self, Kind, Token};
use crate::stage::Stage;

/// The user's `#version` line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Version {
    pub number: u32,
    pub compatibility: bool,
    /// 1-based line of the directive.
    pub line: u32,
}

/// A construct naga cannot model; the shader is `unchecked` and the driver decides.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unsupported {
    pub construct: String,
    pub line: u32,
    pub column: u32,
}

/// How a loose uniform was carried into GLSL 450.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UniformCarrier {
    /// Its own uniform block, in place.
    Block,
    /// A private global (bool, bvec, matCx2: blocks cannot hold them).
    Private,
    /// A texture plus a sampler.
    Sampler,
    /// A member of a user-declared uniform block.
    BlockMember,
}

/// A uniform as the user declared it, for reflection and annotations.
#[derive(Debug, Clone)]
pub struct UniformDecl {
    pub name: String,
    /// The type as spelled (`vec3`, `sampler2D`, a struct name).
    pub glsl_type: String,
    /// The array size as spelled, if an array (`4`, `N`, or empty for `[]`).
    pub array: Option<String>,
    pub line: u32,
    pub column: u32,
    pub carrier: UniformCarrier,
}

/// The bridge's output.
#[derive(Debug, Clone)]
pub struct Bridged {
    pub text: String,
    pub columns: ColumnMap,
    pub version: Option<Version>,
    pub unsupported: Vec<Unsupported>,
    /// Uses naga checks with element 0 standing for an element it cannot
    /// know (`lights[i].shadowMap`: the globals of `lights[0]`): every
    /// element has the same type, so the types are checked, but the
    /// module reads element 0 there, so it is not exported.
    pub stand_ins: Vec<Unsupported>,
    pub uniforms: Vec<UniformDecl>,
    /// Defines to give naga's preprocessor, as the user's version would have them.
    pub defines: Vec<(String, String)>,
    /// `(bridged spelling, user spelling)` for names the bridge made or changed.
    pub renames: Vec<(String, String)>,
    /// The extensions the shader enables, requires or warns on (not `all`,
    /// not those it disables), in order.
    pub extensions: Vec<String>,
}

impl Bridged {
    /// Whether the bridge made a stand-in of this name (one of its
    /// constants, [`CLIP_DISTANCE`], [`DEPTH_RANGE`]) for the shader.
    pub fn made(&self, name: &str) -> bool {
        self.renames.iter().any(|(bridged, _)| bridged == name)
    }

    /// Rewrites a naga message so that it speaks of the user's names.
    pub fn user_message(&self, message: &str) -> String {
        let mut out = message.to_string();
        for (bridged, user) in &self.renames {
            if out.contains(bridged.as_str()) {
                out = out.replace(bridged.as_str(), user);
            }
        }
        // A name the bridge made that has no user spelling (the name it
        // gives a nameless declaration) must not reach the user either.
        while let Some(at) = out.find(PREFIX) {
            let end = out[at..]
                .find(|c: char| !c.is_ascii_alphanumeric() && c != '_')
                .map_or(out.len(), |e| at + e);
            out.replace_range(at..end, "a name shadelab's bridge added");
        }
        out
    }
}

/// Prefix of every name the bridge invents, so they never clash with the user's.
pub const PREFIX: &str = "_sl_";
/// The private array that stands for `gl_ClipDistance` (see [`Bridged::made`]).
pub const CLIP_DISTANCE: &str = "_sl_ClipDistance";
/// The private struct that stands for `gl_DepthRange`.
pub const DEPTH_RANGE: &str = "_sl_DepthRange";

/// Texture functions removed from GLSL 450 and their modern forms.
/// The bool says whether the old form returned vec4 from a shadow lookup.
const TEXTURE_RENAMES: &[(&str, &str, bool)] = &[
    ("texture1D", "texture", false),
    ("texture1DProj", "textureProj", false),
    ("texture1DLod", "textureLod", false),
    ("texture1DProjLod", "textureProjLod", false),
    ("texture2D", "texture", false),
    ("texture2DProj", "textureProj", false),
    ("texture2DLod", "textureLod", false),
    ("texture2DProjLod", "textureProjLod", false),
    ("texture3D", "texture", false),
    ("texture3DProj", "textureProj", false),
    ("texture3DLod", "textureLod", false),
    ("texture3DProjLod", "textureProjLod", false),
    ("textureCube", "texture", false),
    ("textureCubeLod", "textureLod", false),
    ("shadow1D", "texture", true),
    ("shadow1DProj", "textureProj", true),
    ("shadow1DLod", "textureLod", true),
    ("shadow1DProjLod", "textureProjLod", true),
    ("shadow2D", "texture", true),
    ("shadow2DProj", "textureProj", true),
    ("shadow2DLod", "textureLod", true),
    ("shadow2DProjLod", "textureProjLod", true),
    ("texture2DRect", "texture", false),
    ("texture2DRectProj", "textureProj", false),
    ("shadow2DRect", "texture", true),
    ("shadow2DRectProj", "textureProj", true),
];

/// Implicit-LOD lookups, their explicit-LOD form and argument count
/// (without bias: GLSL allows a bias only in fragment shaders).
const IMPLICIT_LOD: &[(&str, &str, usize)] = &[
    ("texture", "textureLod", 2),
    ("textureProj", "textureProjLod", 2),
    ("textureOffset", "textureLodOffset", 3),
    ("textureProjOffset", "textureProjLodOffset", 3),
    ("texture1D", "textureLod", 2),
    ("texture2D", "textureLod", 2),
    ("texture3D", "textureLod", 2),
    ("textureCube", "textureLod", 2),
    ("texture1DProj", "textureProjLod", 2),
    ("texture2DProj", "textureProjLod", 2),
    ("texture3DProj", "textureProjLod", 2),
    ("shadow1D", "textureLod", 2),
    ("shadow2D", "textureLod", 2),
    ("shadow1DProj", "textureProjLod", 2),
    ("shadow2DProj", "textureProjLod", 2),
];

/// Whether GLSL 1.30–3.30 has the explicit-LOD lookup `function` for a
/// float or shadow sampler type (integer lookups naga cannot check anyway).
fn has_lod_form(sampler: &str, function: &str) -> bool {
    let sampler = &naga_combined(sampler);
    let sampler = sampler.as_str();
    let lod = matches!(
        sampler,
        "sampler1D"
            | "sampler2D"
            | "sampler3D"
            | "samplerCube"
            | "sampler1DArray"
            | "sampler2DArray"
            | "sampler1DShadow"
            | "sampler2DShadow"
            | "sampler1DArrayShadow"
    );
    match function {
        "textureLod" => lod,
        "textureLodOffset" => lod && sampler != "samplerCube",
        _ => matches!(
            sampler,
            "sampler1D" | "sampler2D" | "sampler3D" | "sampler1DShadow" | "sampler2DShadow"
        ),
    }
}

/// `gl_Max*` built-in constants, at the minimums GL 3.3 guarantees.
pub const GL_MAX_CONSTANTS: &[(&str, u32)] = &[
    ("gl_MaxVertexAttribs", 16),
    ("gl_MaxVertexUniformComponents", 1024),
    ("gl_MaxVaryingFloats", 60),
    ("gl_MaxVaryingComponents", 60),
    ("gl_MaxVertexOutputComponents", 64),
    ("gl_MaxGeometryInputComponents", 64),
    ("gl_MaxGeometryOutputComponents", 128),
    ("gl_MaxFragmentInputComponents", 128),
    ("gl_MaxVertexTextureImageUnits", 16),
    ("gl_MaxCombinedTextureImageUnits", 48),
    ("gl_MaxTextureImageUnits", 16),
    ("gl_MaxFragmentUniformComponents", 1024),
    ("gl_MaxDrawBuffers", 8),
    ("gl_MaxClipDistances", 8),
    ("gl_MaxClipPlanes", 8),
    ("gl_MaxTextureUnits", 2),
    ("gl_MaxTextureCoords", 8),
    ("gl_MaxLights", 8),
    ("gl_MaxGeometryTextureImageUnits", 16),
    ("gl_MaxGeometryOutputVertices", 256),
    ("gl_MaxGeometryTotalOutputComponents", 1024),
    ("gl_MaxGeometryUniformComponents", 1024),
    ("gl_MaxGeometryVaryingComponents", 64),
];

/// Words that are names in GLSL ≤ 3.30 but keywords (or Vulkan GLSL types) in
/// 450, with the version that reserved them.
const RESERVED_IN_450: &[(&str, u32)] = &[
    ("sample", 400),
    ("patch", 400),
    ("subroutine", 400),
    ("buffer", 430),
    ("shared", 430),
    ("coherent", 420),
    ("volatile", 420),
    ("restrict", 420),
    ("readonly", 420),
    ("writeonly", 420),
    ("atomic_uint", 420),
    ("precise", 400),
    ("resource", 420),
    ("sampler", 9999),
    ("samplerShadow", 9999),
    ("texture1D", 9999),
    ("texture2D", 9999),
    ("texture3D", 9999),
    ("textureCube", 9999),
    ("texture1DArray", 9999),
    ("texture2DArray", 9999),
    ("texture2DMS", 9999),
    ("texture2DRect", 9999),
    ("textureBuffer", 9999),
    ("image1D", 420),
    ("image2D", 420),
    ("image3D", 420),
    ("imageCube", 420),
    ("image2DArray", 420),
    ("image1DArray", 420),
    ("image2DRect", 420),
    ("imageBuffer", 420),
    ("iimage2D", 420),
    ("uimage2D", 420),
    ("samplerCubeArray", 400),
    ("samplerCubeArrayShadow", 400),
    ("isamplerCubeArray", 400),
    ("usamplerCubeArray", 400),
    ("dmat2", 400),
    ("dmat3", 400),
    ("dmat4", 400),
    ("demote", 9999),
];

/// Combined sampler types naga can model: (GLSL 330 type, texture type, sampler type, dims).
const SAMPLERS: &[(&str, &str, &str)] = &[
    ("sampler1D", "texture1D", "sampler"),
    ("sampler2D", "texture2D", "sampler"),
    ("sampler3D", "texture3D", "sampler"),
    ("samplerCube", "textureCube", "sampler"),
    ("sampler1DArray", "texture1DArray", "sampler"),
    ("sampler2DArray", "texture2DArray", "sampler"),
    ("sampler2DMS", "texture2DMS", "sampler"),
    ("sampler2DMSArray", "texture2DMSArray", "sampler"),
    ("sampler1DShadow", "texture1D", "samplerShadow"),
    ("sampler2DShadow", "texture2D", "samplerShadow"),
    ("samplerCubeShadow", "textureCube", "samplerShadow"),
    ("sampler1DArrayShadow", "texture1DArray", "samplerShadow"),
    ("sampler2DArrayShadow", "texture2DArray", "samplerShadow"),
    ("isampler1D", "itexture1D", "sampler"),
    ("isampler2D", "itexture2D", "sampler"),
    ("isampler3D", "itexture3D", "sampler"),
    ("isamplerCube", "itextureCube", "sampler"),
    ("isampler1DArray", "itexture1DArray", "sampler"),
    ("isampler2DArray", "itexture2DArray", "sampler"),
    ("isampler2DMS", "itexture2DMS", "sampler"),
    ("usampler1D", "utexture1D", "sampler"),
    ("usampler2D", "utexture2D", "sampler"),
    ("usampler3D", "utexture3D", "sampler"),
    ("usamplerCube", "utextureCube", "sampler"),
    ("usampler1DArray", "utexture1DArray", "sampler"),
    ("usampler2DArray", "utexture2DArray", "sampler"),
    ("usampler2DMS", "utexture2DMS", "sampler"),
    // Rectangle and buffer textures become the 2D and 1D textures they
    // read like (naga has neither); `naga_combined` spells their uses, and
    // `texelFetch`/`textureSize` on them gain the level they lack.
    ("sampler2DRect", "texture2D", "sampler"),
    ("sampler2DRectShadow", "texture2D", "samplerShadow"),
    ("isampler2DRect", "itexture2D", "sampler"),
    ("usampler2DRect", "utexture2D", "sampler"),
    ("samplerBuffer", "texture1D", "sampler"),
    ("isamplerBuffer", "itexture1D", "sampler"),
    ("usamplerBuffer", "utexture1D", "sampler"),
];

/// The combined sampler type naga reads for a user's type: a rectangle
/// texture is a 2D one, a buffer texture a 1D one.
pub fn naga_combined(ty: &str) -> String {
    ty.replace("2DRect", "2D").replace("Buffer", "1D")
}

/// Sampler types with no mipmap level: `texelFetch` and `textureSize` on
/// them take none, where naga's 2D and 1D forms need one.
fn has_no_levels(ty: &str) -> bool {
    ty.contains("2DRect") || ty.ends_with("Buffer")
}

/// Sampler types that naga has no model for at all.
const UNMODELLED_SAMPLERS: &[&str] =
    &["sampler2DMSArray", "isampler2DMSArray", "usampler2DMSArray"];

/// Built-in functions naga's GLSL front end lacks.
const UNMODELLED_FUNCTIONS: &[&str] = &["modf", "frexp", "ldexp", "matrixCompMult"];

/// Built-in variables of the compatibility profile naga does not have.
const UNMODELLED_BUILTINS: &[&str] = &[
    "gl_ModelViewMatrix",
    "gl_ProjectionMatrix",
    "gl_ModelViewProjectionMatrix",
    "gl_TextureMatrix",
    "gl_NormalMatrix",
    "gl_Vertex",
    "gl_Normal",
    "gl_Color",
    "gl_SecondaryColor",
    "gl_MultiTexCoord0",
    "gl_MultiTexCoord1",
    "gl_TexCoord",
    "gl_FrontColor",
    "gl_BackColor",
    "gl_FogCoord",
    "gl_FogFragCoord",
    "gl_FrontSecondaryColor",
    "gl_BackSecondaryColor",
    "gl_ClipVertex",
    "gl_LightSource",
    "gl_FrontMaterial",
    "gl_BackMaterial",
    "gl_Fog",
    "gl_ClipPlane",
    "gl_PrimitiveID",
    "gl_PointCoord",
    "gl_LightModel",
];

// Lookups by word run once per identifier of every save: hash them.
static SAMPLER_TYPES: LazyLock<FastHashMap<&str, (&str, &str)>> =
    LazyLock::new(|| SAMPLERS.iter().map(|&(a, b, c)| (a, (b, c))).collect());
static UNMODELLED_SAMPLER_SET: LazyLock<FastHashSet<&str>> =
    LazyLock::new(|| UNMODELLED_SAMPLERS.iter().copied().collect());
static TEXTURE_RENAME_MAP: LazyLock<FastHashMap<&str, (&str, bool)>> = LazyLock::new(|| {
    TEXTURE_RENAMES
        .iter()
        .map(|&(a, b, c)| (a, (b, c)))
        .collect()
});
static RESERVED_MAP: LazyLock<FastHashMap<&str, u32>> =
    LazyLock::new(|| RESERVED_IN_450.iter().copied().collect());

pub fn is_sampler_type(name: &str) -> bool {
    // Every sampler type starts with s, i or u and is at least 9 bytes long.
    name.len() >= 9
        && matches!(name.as_bytes()[0], b's' | b'i' | b'u')
        && (SAMPLER_TYPES.contains_key(name) || UNMODELLED_SAMPLER_SET.contains(name))
}

/// The texture and sampler types a combined sampler type splits into.
fn sampler_split(name: &str) -> Option<(&'static str, &'static str)> {
    SAMPLER_TYPES.get(name).copied()
}

fn is_integer_type(t: &str) -> bool {
    matches!(
        t,
        "int" | "uint" | "ivec2" | "ivec3" | "ivec4" | "uvec2" | "uvec3" | "uvec4"
    )
}

/// Matrix types and their column vector type and column count.
fn matrix_columns(t: &str) -> Option<(&'static str, u32)> {
    Some(match t {
        "mat2" | "mat2x2" => ("vec2", 2),
        "mat3" | "mat3x3" => ("vec3", 3),
        "mat4" | "mat4x4" => ("vec4", 4),
        "mat2x3" => ("vec3", 2),
        "mat2x4" => ("vec4", 2),
        "mat3x2" => ("vec2", 3),
        "mat3x4" => ("vec4", 3),
        "mat4x2" => ("vec2", 4),
        "mat4x3" => ("vec3", 4),
        _ => return None,
    })
}

/// Types a std140 uniform block cannot hold in naga's model.
fn needs_private_global(t: &str) -> bool {
    matches!(
        t,
        "bool" | "bvec2" | "bvec3" | "bvec4" | "mat2" | "mat2x2" | "mat3x2" | "mat4x2"
    )
}

/// Element types whose arrays std140 strides at 16 bytes, wider than the
/// same array elsewhere: in a block, `uniform float w[3]` would be another
/// type than a local `float[3]`, and copying it whole (`float k[3] = w;`,
/// a `float[3]` argument) would fail naga's validation of valid GLSL.
fn strided_wider_in_blocks(element: &str) -> bool {
    matches!(
        element,
        "float" | "int" | "uint" | "vec2" | "ivec2" | "uvec2"
    )
}

const STORAGE_QUALIFIERS: &[&str] = &[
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
    "precise",
    "buffer",
    "shared",
    "patch",
    "sample",
];

/// Runs the bridge over expanded source: tokens, the preprocessor and the
/// syntax tree made here (validation makes them once and shares them:
/// [`bridge_tokens`]).
pub fn bridge(src: &str, stage: Stage) -> Bridged {
    let tokens = token::tokenize(src);
    let predefined = predefined_macros(find_version(src, &tokens));
    let pp = preprocess::preprocess_or_verbatim(src, &tokens, &predefined);
    bridge_tokens(src, &tokens, stage, &syntax::parse_recovering(&pp))
}

/// [`bridge`] for source already tokenized and parsed (`parsed` over the
/// preprocessed tokens, or [`preprocess::verbatim`] ones where the
/// preprocessor gave up): validation shares both with the checker and the lint.
pub fn bridge_tokens(src: &str, tokens: &[Token], stage: Stage, parsed: &Parsed) -> Bridged {
    let mut b = Bridge::new(src, tokens, stage, parsed);
    b.run();
    b.finish(Vec::new())
}

/// [`bridge_tokens`] with `extra` edits made beside the bridge's own (the
/// checker's typed rewrites); `None` when one of them would collide with
/// an edit of the bridge's.
pub fn bridge_tokens_with(
    src: &str,
    tokens: &[Token],
    stage: Stage,
    parsed: &Parsed,
    extra: Vec<Edit>,
) -> Option<Bridged> {
    let mut b = Bridge::new(src, tokens, stage, parsed);
    b.run();
    let collides = |e: &Edit, o: &Edit| {
        let inside = |x: usize, r: &Edit| r.start < x && x < r.end;
        (e.start < o.end && o.start < e.end)
            || (e.start == e.end && inside(e.start, o))
            || (o.start == o.end && inside(o.start, e))
    };
    if extra.iter().any(|e| b.edits.iter().any(|o| collides(e, o))) {
        return None;
    }
    Some(b.finish(extra))
}

/// The user's `#version` (the first one), read from the tokens.
pub fn find_version(src: &str, tokens: &[Token]) -> Option<Version> {
    (0..tokens.len()).find_map(|i| {
        let (words, _) = directive_at(src, tokens, i)?;
        let text = |n: usize| words.get(n).map(|&w| tokens[w].text(src));
        (text(0) == Some("version")).then(|| Version {
            number: text(1).and_then(|n| n.parse::<u32>().ok()).unwrap_or(0),
            compatibility: text(2) == Some("compatibility"),
            line: tokens[i].line,
        })
    })
}

/// The words of the directive whose `#` is token `i` (no trivia), and the
/// index one past its last token; `None` when `i` is no directive's `#`.
fn directive_at(src: &str, tokens: &[Token], i: usize) -> Option<(Vec<usize>, usize)> {
    let t = tokens[i];
    if !(t.directive && t.kind == Kind::Punct && t.text(src) == "#") {
        return None;
    }
    let (mut words, end) = token::directive_tokens(tokens, i);
    words.remove(0);
    Some((words, end))
}

/// The macros GL predefines for the user's version. naga's preprocessor
/// does not define `__VERSION__`; the user's value is what counts.
pub fn predefined_macros(version: Option<Version>) -> Vec<(String, String)> {
    let number = version.map_or(110, |v| v.number);
    let compatibility = version.is_some_and(|v| v.compatibility);
    let mut defines = vec![("__VERSION__".to_string(), number.to_string())];
    if number >= 150 && !compatibility {
        defines.push(("GL_core_profile".into(), "1".into()));
    }
    if compatibility {
        defines.push(("GL_compatibility_profile".into(), "1".into()));
    }
    if number >= 130 {
        defines.push(("GL_FRAGMENT_PRECISION_HIGH".into(), "1".into()));
    }
    defines
}

impl Bridge<'_> {
    fn finish(self, extra: Vec<Edit>) -> Bridged {
        let mut edits = self.edits;
        edits.extend(extra);
        edits.extend(comment_deletions(self.src, self.toks));
        let (text, columns) = edit::apply(self.src, edits);
        // Longest first: `_sl_s_x_y` must not be rewritten through `_sl_s_x`.
        let mut renames: Vec<(String, String)> = self.renames.into_iter().collect();
        renames.sort_by(|a, b| b.0.len().cmp(&a.0.len()).then_with(|| a.0.cmp(&b.0)));
        Bridged {
            text,
            columns,
            version: self.version,
            unsupported: self.unsupported,
            stand_ins: self.stand_ins,
            uniforms: self.uniforms,
            defines: self.defines,
            extensions: self.extensions,
            renames,
        }
    }
}

/// The user's comments, deleted from what naga reads: naga's preprocessor
/// reads every character through four iterator layers, and comments are
/// half of a documented shader's text (46 % of `pbr.frag` with its
/// includes). Deleted line by line, never a newline, so lines stay and
/// the column map keeps every column after a deletion; a comment between
/// tokens on one line becomes one space, so tokens never join. Left as
/// written: a comment with a backslash (a line splice continues it) and a
/// multi-line one in a directive (the directive would end at its newline).
fn comment_deletions<'s>(src: &'s str, toks: &'s [Token]) -> impl Iterator<Item = Edit> + 's {
    toks.iter()
        .filter(|t| matches!(t.kind, Kind::LineComment | Kind::BlockComment))
        .filter(|t| {
            let text = t.text(src);
            let spliced = text.contains('\\');
            let ends_directive = t.directive && text.contains('\n');
            !spliced && !ends_directive
        })
        .flat_map(move |t| {
            let mut from = t.start;
            std::iter::from_fn(move || {
                if from >= t.end {
                    return None;
                }
                let to = src[from..t.end].find('\n').map_or(t.end, |i| from + i);
                let start = from;
                from = to + 1;
                // The rest of the line is the comment's own, or nothing.
                let ends_line =
                    to < t.end || matches!(src.as_bytes().get(to), None | Some(b'\n' | b'\r'));
                Some(Edit {
                    start,
                    end: to,
                    text: if ends_line { String::new() } else { " ".into() },
                    early: false,
                })
            })
        })
        .filter(|e| e.start < e.end)
}

/// A stage input/output block, flattened into located globals.
#[derive(Debug, Clone)]
struct IoBlock {
    instance: String,
    arrayed: bool,
    /// Member name → flat global name.
    members: HashMap<String, String>,
    /// Byte offset after the block's `;`: uses come later.
    after: usize,
}

/// A sampler-typed name in scope: a uniform or a function parameter.
#[derive(Debug, Clone)]
struct SamplerVar {
    combined: String,
    sampler_name: String,
    integer: bool,
}

struct Bridge<'a> {
    src: &'a str,
    toks: &'a [Token],
    /// Indices into `toks` of code tokens (not trivia, not preprocessor lines).
    code: Vec<usize>,
    /// The text of each code token (read per token by every pass).
    texts: Vec<&'a str>,
    /// Matching brackets of `code`.
    brackets: token::Brackets,
    stage: Stage,
    edits: Vec<Edit>,
    version: Option<Version>,
    unsupported: Vec<Unsupported>,
    stand_ins: Vec<Unsupported>,
    uniforms: Vec<UniformDecl>,
    defines: Vec<(String, String)>,
    renames: HashMap<String, String>,
    extensions: Vec<String>,
    next_binding: u32,
    global_samplers: HashMap<String, SamplerVar>,
    /// Struct name → its body's code range.
    structs: HashMap<String, (usize, usize)>,
    /// Struct name → its sampler members (member name, combined type), split out.
    struct_samplers: HashMap<String, Vec<(String, String)>>,
    /// `gl_ClipDistance` became a sized private array (see [`Self::clip_distance`]).
    clip_distance_sized: bool,
    /// Sampler array uniform → (combined type, length), split per element.
    sampler_arrays: HashMap<String, (String, u32)>,
    /// Uniform of a struct with samplers → (struct name, array length if an array).
    sampler_struct_uniforms: HashMap<String, (String, Option<u32>)>,
    /// Instance name of a stage in/out block → member name → flat global, and
    /// whether the instance is an array.
    io_blocks: Vec<IoBlock>,
    /// User function name → which parameter positions are samplers.
    sampler_params: HashMap<String, Vec<usize>>,
    /// Stores to make before main returns (matrix outputs), and loads at its start.
    main_prologue: Vec<String>,
    main_epilogue: Vec<String>,
    /// Private declarations to put at global scope (gl_FragColor and friends).
    globals_needed: Vec<String>,
    /// Vertex-shader lookups made explicit-LOD: callee position → new name.
    lod_calls: HashMap<usize, &'static str>,
    /// The code range of a blanked `out gl_PerVertex { … };`.
    per_vertex: Option<(usize, usize)>,
    /// The top-level items, from the syntax tree.
    items: Vec<Item>,
    /// Every declaration of the tree (global, struct or block member,
    /// local), by the code position of its first token.
    decls: HashMap<usize, Decl>,
    /// Array sizes the tree's constant expressions give, by the code
    /// position of the `[`.
    sizes: HashMap<usize, u32>,
    /// The code position of every name the tree read as declared (global,
    /// member, local, `for` initialiser).
    declarators: HashSet<usize>,
}

impl<'a> Bridge<'a> {
    fn new(src: &'a str, toks: &'a [Token], stage: Stage, parsed: &Parsed) -> Self {
        let code: Vec<usize> = toks
            .iter()
            .enumerate()
            .filter(|(_, t)| !t.is_trivia() && !t.directive)
            .map(|(i, _)| i)
            .collect();
        let texts: Vec<&str> = code.iter().map(|&i| toks[i].text(src)).collect();
        let brackets = token::Brackets::new(texts.iter().copied());
        let mut b = Bridge {
            texts,
            src,
            toks,
            code,
            brackets,
            stage,
            edits: Vec::new(),
            version: None,
            unsupported: Vec::new(),
            stand_ins: Vec::new(),
            uniforms: Vec::new(),
            defines: Vec::new(),
            renames: HashMap::default(),
            extensions: Vec::new(),
            next_binding: 0,
            global_samplers: HashMap::default(),
            structs: HashMap::default(),
            struct_samplers: HashMap::default(),
            sampler_struct_uniforms: HashMap::default(),
            sampler_arrays: HashMap::default(),
            clip_distance_sized: false,
            io_blocks: Vec::new(),
            sampler_params: HashMap::default(),
            main_prologue: Vec::new(),
            main_epilogue: Vec::new(),
            globals_needed: Vec::new(),
            lod_calls: HashMap::default(),
            per_vertex: None,
            items: Vec::new(),
            decls: HashMap::default(),
            sizes: HashMap::default(),
            declarators: HashSet::default(),
        };
        b.read_tree(parsed);
        b
    }

    // ---- the syntax tree, read once ----

    /// Maps the tree onto the code stream: the top-level items, every
    /// declaration (with its array sizes folded) and the structs.
    fn read_tree(&mut self, parsed: &Parsed) {
        let reader = TreeReader {
            pp: parsed.tokens,
            code_of: self.code_positions(parsed.tokens),
        };
        let mut found = Found::default();
        for item in &parsed.unit.items {
            if let Some(it) = self.item_of(&reader, item) {
                found.items.push(it);
            }
            match item {
                External::Declaration(d) => self.register(&reader, d, &mut found),
                External::Block(b) => {
                    for m in &b.members {
                        self.register(&reader, m, &mut found);
                    }
                    if let Some(instance) = &b.instance {
                        self.register_sizes(&reader, &instance.array, &mut found);
                    }
                }
                External::Function(f) => {
                    for s in f.body.iter().flatten() {
                        self.register_statement(&reader, s, &mut found);
                    }
                }
                External::Other(_) | External::Broken(_) => {}
            }
        }
        // naga reads no unnamed struct: it gets a name, and messages say "struct".
        for (keyword, name) in &found.unnamed_structs {
            self.insert(self.end(*keyword), format!(" {name}"));
            self.renames.insert(name.clone(), "struct".into());
        }
        for &(lo, hi, value) in &found.written_sizes {
            self.replace_range_keep_lines(lo, hi, value.to_string());
        }
        self.items = found.items;
        self.decls = found.decls;
        self.sizes = found.sizes;
        self.structs = found.structs;
        self.declarators = found.declarators;
    }

    /// The code position of each preprocessed token the user wrote, and of
    /// each that a macro use expanded to alone (`uniform COLOR tint;`: the
    /// bridge edits the use); `None` for the tokens of longer expansions.
    fn code_positions(&self, pp: &[PpToken]) -> Vec<Option<usize>> {
        let mut expanded_at: HashMap<usize, u32> = HashMap::default();
        for t in pp.iter().filter(|t| t.from_macro) {
            *expanded_at.entry(t.offset).or_default() += 1;
        }
        // Both streams run in source order: one walk, not a search per token.
        let mut k = 0;
        pp.iter()
            .map(|t| {
                if t.from_macro && expanded_at.get(&t.offset) != Some(&1) {
                    return None;
                }
                let start = |k: usize| self.code.get(k).map(|&i| self.toks[i].start);
                while start(k).is_some_and(|s| s < t.offset) {
                    k += 1;
                }
                (start(k) == Some(t.offset)).then_some(k)
            })
            .collect()
    }

    fn item_of(&self, r: &TreeReader, item: &External) -> Option<Item> {
        match item {
            External::Declaration(d) => {
                let from = r.at(d.span.lo)?;
                if let TypeKind::Struct(def) = &d.ty.kind {
                    let open = def.name.map_or(def.span.lo + 1, |(_, at)| at + 1);
                    return Some(Item::Block {
                        from,
                        open: r.at(open)?,
                        close: r.at(def.span.hi - 1)?,
                    });
                }
                Some(Item::Declaration {
                    from,
                    to: r.at(d.span.hi - 1)?,
                })
            }
            External::Block(b) => {
                let close = b.instance.as_ref().map_or(b.span.hi - 2, |i| i.at - 1);
                Some(Item::Block {
                    from: r.at(b.span.lo)?,
                    open: r.at(b.name.1 + 1)?,
                    close: r.at(close)?,
                })
            }
            External::Function(f) => {
                let from = r.at(f.span.lo)?;
                let last = r.at(f.span.hi - 1)?;
                if f.body.is_none() {
                    return Some(Item::Declaration { from, to: last });
                }
                let open_paren = r.at(f.at + 1)?;
                let close_paren = self.matching(open_paren)?;
                (self.t(close_paren + 1) == "{").then_some(Item::Function {
                    open_paren,
                    close_paren,
                    body: (close_paren + 1, last),
                })
            }
            External::Other(span) => Some(Item::Declaration {
                from: r.at(span.lo)?,
                to: r.at(span.hi - 1)?,
            }),
            External::Broken(span) => self.broken_item(r.at(span.lo)?, r.at(span.hi - 1)?),
        }
    }

    /// What tokens the parser could not read are, by their brackets alone:
    /// a function (`) {`), a struct or block, or a declaration. The bridge
    /// still rewrites what it can in them, so that naga's first error is
    /// the user's mistake and not a construct the bridge left alone.
    fn broken_item(&self, from: usize, last: usize) -> Option<Item> {
        let mut depth = 0i32;
        for k in from..=last {
            match self.t(k) {
                "(" | "[" => depth += 1,
                ")" | "]" => depth -= 1,
                "{" if depth <= 0 => {
                    let close = self.matching(k).unwrap_or(last);
                    let open_paren = (from..k).find(|&q| self.t(q) == "(").unwrap_or(from);
                    let function = k > from
                        && self.t(k - 1) == ")"
                        && (open_paren == 0 || self.t(open_paren - 1) != "layout");
                    return Some(if function {
                        Item::Function {
                            open_paren,
                            close_paren: k - 1,
                            body: (k, close),
                        }
                    } else {
                        Item::Block {
                            from,
                            open: k,
                            close,
                        }
                    });
                }
                _ => {}
            }
        }
        Some(Item::Declaration { from, to: last })
    }

    fn register(&self, r: &TreeReader, d: &syntax::Declaration, found: &mut Found) {
        if let TypeKind::Struct(def) = &d.ty.kind {
            let open = def.name.map_or(def.span.lo + 1, |(_, at)| at + 1);
            if let (Some(keyword), Some(open), Some(close)) =
                (r.at(def.span.lo), r.at(open), r.at(def.span.hi - 1))
            {
                let name = struct_name(def.name.map(|n| n.0), keyword);
                if def.name.is_none() {
                    found.unnamed_structs.push((keyword, name.clone()));
                }
                found.structs.entry(name).or_insert((open + 1, close));
            }
            for m in &def.members {
                self.register(r, m, found);
            }
        }
        self.register_sizes(r, &d.ty.array, found);
        for x in &d.declarators {
            self.register_sizes(r, &x.array, found);
            if let Some(k) = r.at(x.at) {
                found.declarators.insert(k);
            }
            if let Some(init) = &x.init {
                self.register_expr(r, init, found);
            }
        }
        self.register_lengths(d, found);
        let integer_type = matches!(d.ty.kind, TypeKind::Named("int" | "uint"));
        if d.qualifiers.has("const") && integer_type && d.ty.array.is_empty() {
            for x in d.declarators.iter().filter(|x| x.array.is_empty()) {
                let value = x.init.as_ref().and_then(|e| self.integer(e, found));
                if let Some(v) = value {
                    found.consts.insert(x.name.to_string(), v);
                }
            }
        }
        if let Some(decl) = r.decl(d) {
            found.decls.insert(decl.from, decl);
        }
    }

    /// Folds array sizes. A size naga cannot fold (`int bins[colors.length()];`:
    /// naga reads no `length()` of a local there; `float a[N]` of a local
    /// `const int N`, which naga's front end does not find) is written as its
    /// value: every size that is not a literal, which is the same for naga.
    fn register_sizes(&self, r: &TreeReader, arrays: &[syntax::ArraySize], found: &mut Found) {
        for a in arrays {
            let Some(size) = &a.size else {
                continue;
            };
            let value = self.integer(size, found);
            if let (Some(open), Some(v)) = (r.at(a.span.lo), value)
                && let Ok(v) = u32::try_from(v)
            {
                found.sizes.insert(open, v);
                let literal = matches!(size.kind, ExprKind::Int(_) | ExprKind::Uint(_));
                if !literal
                    && let (Some(lo), Some(hi)) = (r.at(size.span.lo), r.at(size.span.hi - 1))
                {
                    found.written_sizes.push((lo, hi, v));
                }
            }
        }
    }

    /// Records the declared length of each array a declaration names, for `length()`.
    fn register_lengths(&self, d: &syntax::Declaration, found: &mut Found) {
        for x in &d.declarators {
            let size = match (x.array.as_slice(), d.ty.array.as_slice()) {
                ([a], []) | ([], [a]) => a.size.as_ref(),
                _ => None,
            };
            if let Some(n) = size.and_then(|e| self.integer(e, found)) {
                found.lengths.insert(x.name.to_string(), n);
            }
        }
    }

    fn register_statement(&self, r: &TreeReader, s: &Stmt, found: &mut Found) {
        match s {
            Stmt::Declaration(d) => self.register(r, d, found),
            Stmt::Expr(e) | Stmt::Return(Some(e), _) => self.register_expr(r, e, found),
            Stmt::Block(body) | Stmt::Switch { body, .. } => {
                for s in body {
                    self.register_statement(r, s, found);
                }
            }
            Stmt::If {
                cond,
                then,
                otherwise,
            } => {
                self.register_expr(r, cond, found);
                self.register_statement(r, then, found);
                if let Some(o) = otherwise {
                    self.register_statement(r, o, found);
                }
            }
            Stmt::For {
                init,
                cond,
                step,
                body,
            } => {
                if let Some(i) = init {
                    self.register_statement(r, i, found);
                }
                for e in cond.iter().chain(step) {
                    self.register_expr(r, e, found);
                }
                self.register_statement(r, body, found);
            }
            Stmt::While { cond, body } | Stmt::DoWhile { body, cond } => {
                self.register_expr(r, cond, found);
                self.register_statement(r, body, found)
            }
            _ => {}
        }
    }

    /// The sizes of array constructors (`vec2[N](…)`) inside an expression.
    fn register_expr(&self, r: &TreeReader, e: &syntax::Expr, found: &mut Found) {
        use syntax::ExprKind as K;
        match &e.kind {
            K::Call { callee, args } => {
                if let syntax::Callee::Array(spec) = callee {
                    self.register_sizes(r, &spec.array, found);
                }
                for a in args {
                    self.register_expr(r, a, found);
                }
            }
            K::Unary(_, a) | K::Length(a) | K::Field(a, ..) => self.register_expr(r, a, found),
            K::Binary(_, a, b) | K::Assign(_, a, b) | K::Index(a, b) | K::Comma(a, b) => {
                self.register_expr(r, a, found);
                self.register_expr(r, b, found);
            }
            K::Ternary(a, b, c) => {
                for x in [a, b, c] {
                    self.register_expr(r, x, found);
                }
            }
            K::List(items) => {
                for x in items {
                    self.register_expr(r, x, found);
                }
            }
            K::Ident(_) | K::Int(_) | K::Uint(_) | K::Float(_) | K::Bool(_) => {}
        }
    }

    /// An integer constant of the tree: a `const int` seen so far, a GL
    /// limit, or (for tokens the preprocessor did not expand) a `#define`.
    fn integer(&self, e: &syntax::Expr, found: &Found) -> Option<u64> {
        let lookup = |named: constant::Named| match named {
            constant::Named::Constant(name) => found
                .consts
                .get(name)
                .copied()
                .or_else(|| {
                    GL_MAX_CONSTANTS
                        .iter()
                        .find(|(n, _)| *n == name)
                        .map(|(_, v)| u64::from(*v))
                })
                .or_else(|| self.constant_word(name).map(u64::from)),
            constant::Named::LengthOf(name) => found.lengths.get(name).copied(),
        };
        constant::integer(e, &lookup)
    }

    // ---- token helpers over the code stream ----

    fn t(&self, k: usize) -> &'a str {
        self.texts.get(k).copied().unwrap_or("")
    }

    /// The code token at `k`, clamped to the last one: malformed input can
    /// send a scan one past the end, and that must never panic.
    fn tok(&self, k: usize) -> Token {
        let i = self.code.get(k).or(self.code.last()).copied();
        i.and_then(|i| self.toks.get(i)).copied().unwrap_or(Token {
            kind: Kind::Space,
            start: 0,
            end: 0,
            line: 1,
            column: 1,
            directive: false,
        })
    }

    fn kind(&self, k: usize) -> Option<Kind> {
        self.code.get(k).map(|&i| self.toks[i].kind)
    }

    fn start(&self, k: usize) -> usize {
        self.tok(k).start
    }

    fn end(&self, k: usize) -> usize {
        self.tok(k).end
    }

    /// The code position of the bracket matching the opener at `k`.
    fn matching(&self, k: usize) -> Option<usize> {
        self.brackets.closing(k)
    }

    fn insert(&mut self, offset: usize, text: impl Into<String>) {
        self.edits.push(Edit {
            start: offset,
            end: offset,
            text: text.into(),
            early: false,
        });
    }

    fn replace(&mut self, start: usize, end: usize, text: impl Into<String>) {
        self.edits.push(Edit {
            start,
            end,
            text: text.into(),
            early: false,
        });
    }

    /// Replaces code tokens `from..=to` with `text` on the first line, and
    /// blanks the rest of the range line by line (keeping the newlines).
    fn replace_range_keep_lines(&mut self, from: usize, to: usize, text: String) {
        self.replace_keep_lines(self.start(from), self.end(to), text);
    }

    /// Byte-range form of [`Self::replace_range_keep_lines`].
    fn replace_keep_lines(&mut self, start: usize, end: usize, text: String) {
        let region = &self.src[start..end];
        match region.find('\n') {
            None => self.replace(start, end, text),
            Some(first_nl) => {
                // A backslash continuation before the newline goes too.
                let head_end = if region[..first_nl].ends_with('\\') {
                    first_nl - 1
                } else {
                    first_nl
                };
                self.replace(start, start + head_end, text);
                let mut offset = start + first_nl + 1;
                for piece in region[first_nl + 1..].split('\n') {
                    if !piece.is_empty() {
                        self.replace(offset, offset + piece.len(), "");
                    }
                    offset += piece.len() + 1;
                }
            }
        }
    }

    /// See [`Bridged::stand_ins`].
    fn stand_in(&mut self, k: usize, construct: impl Into<String>) {
        let t = self.tok(k);
        self.stand_ins.push(Unsupported {
            construct: construct.into(),
            line: t.line,
            column: t.column,
        });
    }

    fn unsupported(&mut self, k: usize, construct: impl Into<String>) {
        let t = self.tok(k);
        let construct = construct.into();
        if !self.unsupported.iter().any(|u| u.construct == construct) {
            self.unsupported.push(Unsupported {
                construct,
                line: t.line,
                column: t.column,
            });
        }
    }

    fn user_version(&self) -> u32 {
        self.version.map_or(110, |v| v.number)
    }

    // ---- the passes ----

    fn run(&mut self) {
        self.directives();
        self.find_structs();
        if self.stage == Stage::Geometry {
            self.unsupported.push(Unsupported {
                construct: "a geometry shader (naga's GLSL front end has no geometry stage)".into(),
                line: self.version.map_or(1, |v| v.line),
                column: 1,
            });
        }
        self.collect_functions();
        self.qualifiers();
        self.globals();
        self.io_block_uses();
        self.clip_distance();
        self.declarator_lists();
        self.macro_sampler_uses();
        self.shadowed_struct_names();
        self.expressions();
        self.reserved_words();
        self.place_globals();
        self.entry_point();
    }

    /// naga needs an entry point; GLSL compiles a shader without `main` (only
    /// linking needs one), so give naga an empty one on the last line.
    fn entry_point(&mut self) {
        let has_main = (1..self.code.len()).any(|k| {
            self.t(k) == "main" && self.t(k + 1) == "(" && self.kind(k - 1) == Some(Kind::Ident)
        });
        // naga also insists that a vertex shader writes gl_Position; GLSL does not.
        // Not counting a blanked `gl_PerVertex` redeclaration's member.
        let declared = self.per_vertex.unwrap_or((1, 0));
        let writes_position = (0..self.code.len())
            .any(|k| self.t(k) == "gl_Position" && !(declared.0..=declared.1).contains(&k));
        let position = if self.stage == Stage::Vertex && !writes_position {
            " gl_Position = vec4(0.0);"
        } else {
            ""
        };
        if !has_main {
            if let Some(&last) = self.code.last() {
                self.insert(self.toks[last].end, format!(" void main() {{{position} }}"));
            }
        } else if !position.is_empty() {
            let main = (1..self.code.len()).find(|&k| {
                self.t(k) == "main" && self.t(k + 1) == "(" && self.kind(k - 1) == Some(Kind::Ident)
            });
            if let Some(brace) = main.and_then(|m| (m..self.code.len()).find(|&q| self.t(q) == "{"))
            {
                self.insert(self.end(brace), position);
            }
        }
    }

    /// Qualifiers naga's parser rejects where GLSL allows them: precision
    /// qualifiers on declarations and parameters, `const in` parameters, and
    /// `precision` statements for types naga does not know.
    fn qualifiers(&mut self) {
        let mut k = 0;
        while k < self.code.len() {
            match self.t(k) {
                "precision" => {
                    let semi = (k..self.code.len())
                        .find(|&q| self.t(q) == ";")
                        .unwrap_or(k);
                    if (k..semi).any(|q| is_sampler_type(self.t(q))) {
                        self.replace(self.start(k), self.end(semi), "");
                    }
                    k = semi + 1;
                    continue;
                }
                "highp" | "mediump" | "lowp" => {
                    self.replace(self.start(k), self.end(k), "");
                }
                // naga takes `invariant` only for `invariant gl_Position;`.
                "invariant" if STORAGE_QUALIFIERS.contains(&self.t(k + 1)) => {
                    self.replace(self.start(k), self.end(k), "");
                }
                "const" if self.t(k + 1) == "in" => {
                    self.replace(self.start(k + 1), self.end(k + 1), "");
                }
                // 420pack's order of the same parameter qualifiers.
                "in" if self.t(k + 1) == "const" => {
                    self.replace(self.start(k), self.end(k), "");
                }
                _ => {}
            }
            k += 1;
        }
    }

    /// `#version`, `__VERSION__`, and the profile macros.
    fn directives(&mut self) {
        let mut i = 0;
        while i < self.toks.len() {
            // Most tokens are no directive's `#`: passed over here, inline.
            let is_hash = self.toks[i].directive && self.toks[i].kind == Kind::Punct;
            let Some((words, j)) = is_hash
                .then(|| directive_at(self.src, self.toks, i))
                .flatten()
            else {
                i += 1;
                continue;
            };
            let t = self.toks[i];
            let name = words.first().map(|&w| self.toks[w].text(self.src));
            if name == Some("version") && self.version.is_none() {
                self.version =
                    find_version(self.src, &self.toks[i..j]).map(|v| Version { line: t.line, ..v });
                let last = *words.last().unwrap_or(&i);
                self.replace_keep_lines(t.start, self.toks[last].end, "#version 450 core".into());
            } else if name == Some("extension") {
                let word = |n: usize| words.get(n).map(|&w| self.toks[w].text(self.src));
                if let (Some(ext), Some(":"), Some(behavior)) = (word(1), word(2), word(3))
                    && ext != "all"
                    && behavior != "disable"
                    && !self.extensions.iter().any(|e| e == ext)
                {
                    self.extensions.push(ext.to_string());
                }
                // naga knows few extensions; the driver judges them.
                let last = *words.last().unwrap_or(&i);
                self.replace_keep_lines(t.start, self.toks[last].end, String::new());
            } else if name == Some("line") {
                // A #line would renumber naga's lines away from the user's.
                let last = *words.last().unwrap_or(&i);
                self.replace_keep_lines(t.start, self.toks[last].end, String::new());
            }
            for &w in &words {
                if self.toks[w].text(self.src) == "##" {
                    self.unsupported.push(Unsupported {
                        construct: "token pasting (`##`) in a macro (naga's preprocessor lacks it)"
                            .into(),
                        line: self.toks[w].line,
                        column: self.toks[w].column,
                    });
                }
            }
            i = j;
        }
        self.defines = predefined_macros(self.version);
    }

    /// Finds user functions and which of their parameters are samplers.
    fn collect_functions(&mut self) {
        let mut depth = 0i32;
        for k in 0..self.code.len() {
            match self.t(k) {
                "{" => depth += 1,
                "}" => depth -= 1,
                "(" if depth == 0 && k > 0 && self.kind(k - 1) == Some(Kind::Ident) => {
                    let name = self.t(k - 1).to_string();
                    let Some(close) = self.matching(k) else {
                        continue;
                    };
                    let params = self.split_params(k + 1, close);
                    let positions: Vec<usize> = params
                        .iter()
                        .enumerate()
                        .filter(|(_, p)| p.iter().any(|&q| is_sampler_type(self.t(q))))
                        .map(|(i, _)| i)
                        .collect();
                    if !positions.is_empty() {
                        self.sampler_params.insert(name, positions);
                    }
                }
                _ => {}
            }
        }
    }

    /// Splits `from..to` (exclusive) at top-level commas.
    fn split_params(&self, from: usize, to: usize) -> Vec<Vec<usize>> {
        token::split_commas(|k| self.t(k), from, to)
            .into_iter()
            .map(|(a, b)| (a..b).collect())
            .collect()
    }

    /// Walks the top-level items: declarations, blocks and functions.
    fn globals(&mut self) {
        // Explicit locations first, so automatic ones skip them.
        let mut used_in: HashSet<u32> = HashSet::default();
        let mut used_out: HashSet<u32> = HashSet::default();
        let items = self.top_level_items();
        for item in &items {
            if let Item::Declaration { from, to } = *item
                && let Some((dir, loc)) = self.explicit_location(from, to)
            {
                let set = if dir == "in" {
                    &mut used_in
                } else {
                    &mut used_out
                };
                // Arrays and matrices take one location per element and column.
                let count = self
                    .parse_declaration(from, to)
                    .map_or(1, |d| self.location_count(&d));
                set.extend(loc..loc + count);
            }
        }
        // Stage in/out blocks next: their locations come from the block's
        // name, so they agree between the stages whatever else is declared.
        for item in &items {
            if let Item::Block { from, open, close } = *item
                && let Some(dir) = self.io_block_direction(from, open)
            {
                let used = if dir == "in" {
                    &mut used_in
                } else {
                    &mut used_out
                };
                self.io_block(from, open, close, dir, used);
            }
        }
        if self.stage == Stage::Fragment {
            self.blend_indices(&items);
        }
        let mut next_in = 0u32;
        let mut next_out = 0u32;
        for item in items {
            match item {
                Item::Declaration { from, to } => {
                    self.declaration(from, to, &mut next_in, &mut next_out, &used_in, &used_out)
                }
                Item::Block { from, open, close } => self.block(from, open, close),
                Item::Function {
                    open_paren,
                    close_paren,
                    body,
                } => self.function(open_paren, close_paren, body),
            }
        }
    }

    fn top_level_items(&self) -> Vec<Item> {
        self.items.clone()
    }

    /// `layout(location = 0, index = 0) out vec4 c;` alone is plain output 0
    /// in GL; naga reads `index` as a dual-source blend and then wants both
    /// halves. The qualifier goes unless its location has index 0 and index 1.
    fn blend_indices(&mut self, items: &[Item]) {
        // (location, index, `layout`'s `(` and `)`, the `index` token).
        let mut outs = Vec::new();
        for item in items {
            let Item::Declaration { from, to } = *item else {
                continue;
            };
            let Some((open, close)) = self
                .parse_declaration(from, to)
                .and_then(|d| d.layout)
                .map(|(l, c)| (l + 1, c))
            else {
                continue;
            };
            let location = match self.explicit_location(from, to) {
                Some(("out", n)) => Some(n),
                Some(_) => continue,
                None if (from..to).any(|k| self.t(k) == "out") => None,
                None => continue,
            };
            let index = (open + 1..close).find(|&k| self.t(k) == "index" && self.t(k + 1) == "=");
            let value = index.map(|k| {
                matches!(self.t(k + 3), "," | ")")
                    .then(|| self.constant_word(self.t(k + 2)))
                    .flatten()
            });
            outs.push((location, value, open, close, index));
        }
        let dual: HashSet<u32> = outs
            .iter()
            .filter(|o| o.1 == Some(Some(1)))
            .filter_map(|o| o.0)
            .filter(|&l| {
                outs.iter()
                    .any(|o| o.0 == Some(l) && matches!(o.1, None | Some(Some(0))))
            })
            .collect();
        for (location, value, open, close, index) in outs {
            let (Some(k), Some(Some(_))) = (index, value) else {
                continue;
            };
            if location.is_some_and(|l| dual.contains(&l)) {
                continue;
            }
            if self.split_params(open + 1, close).len() == 1 {
                // `layout(index = 0)`: nothing else, so no layout at all.
                self.replace_range_keep_lines(open - 1, close, String::new());
            } else if self.t(k - 1) == "," {
                self.replace_range_keep_lines(k - 1, k + 2, String::new());
            } else {
                self.replace_range_keep_lines(k, k + 3, String::new());
            }
        }
    }

    /// The `layout(location = N)` of an in/out declaration, if any.
    fn explicit_location(&self, from: usize, to: usize) -> Option<(&'static str, u32)> {
        let dir = (from..to).find_map(|k| match self.t(k) {
            "in" | "attribute" => Some("in"),
            "out" => Some("out"),
            "varying" => Some(if self.stage == Stage::Vertex {
                "out"
            } else {
                "in"
            }),
            _ => None,
        })?;
        let loc = (from..to).find(|&k| self.t(k) == "location")?;
        if self.t(loc + 1) != "=" || !matches!(self.t(loc + 3), "," | ")") {
            return None;
        }
        // A literal, or a constant (`#define FRAG_COLOR 0`).
        let n = self.constant_word(self.t(loc + 2))?;
        Some((dir, n))
    }

    /// The tree's declaration that runs from code position `from` to its
    /// `;` at `to`, split into qualifiers, type and declarators; `None` for
    /// a prototype, a precision statement, a struct definition, tokens the
    /// parser could not read, or one whose tokens a macro made.
    fn parse_declaration(&self, from: usize, to: usize) -> Option<Decl> {
        self.decls.get(&from).filter(|d| d.to == to).cloned()
    }

    /// How many locations an array declarator takes (1 when not an array or not a literal).
    fn array_len(&self, range: Option<(usize, usize)>) -> u32 {
        match range {
            Some((open, _)) => self.declared_size(open).unwrap_or(1),
            _ => 1,
        }
    }

    /// Locations a whole in/out declaration takes.
    fn location_count(&self, d: &Decl) -> u32 {
        let columns = matrix_columns(d.ty_name.as_str()).map_or(1, |m| m.1);
        d.declarators
            .iter()
            .map(|x| self.array_len(x.array.or(d.type_array)) * columns)
            .sum::<u32>()
            .max(1)
    }

    fn has_qual(&self, d: &Decl, q: &str) -> bool {
        d.quals.iter().any(|&k| self.t(k) == q)
    }

    fn array_text(&self, range: Option<(usize, usize)>) -> Option<String> {
        range.map(|(o, c)| (o + 1..c).map(|k| self.t(k)).collect::<Vec<_>>().join(""))
    }

    fn declaration(
        &mut self,
        from: usize,
        to: usize,
        next_in: &mut u32,
        next_out: &mut u32,
        used_in: &HashSet<u32>,
        used_out: &HashSet<u32>,
    ) {
        // A `;` alone at global scope (`void main() { … };`): GLSL 4.60
        // allows it and Mesa accepts it at any version; naga's parser does not.
        if from == to && self.t(from) == ";" {
            self.replace(self.start(from), self.end(from), "");
            return;
        }
        // `layout(std140) uniform;` sets a default for later blocks. naga
        // gives every block std140 and ignores matrix order, so it gets none.
        if self.t(from) == "layout"
            && self.t(from + 1) == "("
            && self.matching(from + 1).is_some_and(|c| c + 2 == to)
            && self.t(to - 1) == "uniform"
        {
            self.replace_range_keep_lines(from, to, String::new());
            return;
        }
        let Some(d) = self.parse_declaration(from, to) else {
            // Prototypes (`float f(float, int);`), precision statements and
            // `invariant gl_Position;` land here.
            self.prototype(from, to);
            return;
        };
        if d.declarators.is_empty() {
            return;
        }
        let first_name = self.t(d.declarators[0].name);
        if first_name.starts_with("gl_") {
            // A redeclared built-in (gl_FragCoord's layout, gl_ClipDistance's size).
            if first_name == "gl_FragCoord" || first_name == "gl_FragDepth" {
                self.replace_range_keep_lines(from, to, String::new());
            }
            return;
        }
        if self.has_qual(&d, "uniform") {
            self.uniform(&d);
        } else if d
            .quals
            .iter()
            .any(|&k| matches!(self.t(k), "in" | "out" | "attribute" | "varying"))
        {
            self.varying(&d, next_in, next_out, used_in, used_out);
        }
    }

    fn uniform(&mut self, d: &Decl) {
        let ty = d.ty_name.clone();
        let uniform_tok = *d.quals.iter().find(|&&k| self.t(k) == "uniform").unwrap();
        // A loose uniform has no layout in GL; one that a std140 layout
        // would make another type than its GLSL type is a private global
        // (all of a declaration's names: they share its text).
        let arrayed = d.type_array.is_some() || d.declarators.iter().any(|x| x.array.is_some());
        let private = needs_private_global(&ty)
            || self.struct_body(&ty).is_some()
            || (arrayed && strided_wider_in_blocks(&ty));
        for dec in &d.declarators {
            let t = self.tok(dec.name);
            let carrier = if is_sampler_type(&ty) {
                UniformCarrier::Sampler
            } else if private {
                UniformCarrier::Private
            } else {
                UniformCarrier::Block
            };
            self.uniforms.push(UniformDecl {
                name: self.t(dec.name).to_string(),
                glsl_type: ty.clone(),
                array: self.array_text(dec.array.or(d.type_array)),
                line: t.line,
                column: t.column,
                carrier,
            });
        }
        if UNMODELLED_SAMPLER_SET.contains(ty.as_str()) {
            self.unsupported(d.ty, format!("`{ty}` (naga has no such texture type)"));
            return;
        }
        if let Some((texture, sampler)) = sampler_split(&ty) {
            // Combined sampler → a texture and a sampler per name, all on this line.
            let mut text = String::new();
            for dec in &d.declarators {
                let name = self.t(dec.name).to_string();
                // An array of a known size: a pair per element (`_sl_t_1`), as
                // naga's GLSL front end has no binding arrays; uses must index
                // it with constants (the GLSL 3.30 rule).
                if let Some((o, _)) = dec.array.or(d.type_array) {
                    let Some(len) = self.declared_size(o) else {
                        self.unsupported(d.ty, "an array of samplers whose size is not a literal");
                        continue;
                    };
                    for e in 0..len {
                        let (element, sampler_name) = sampler_element_names(&name, e);
                        text.push_str(&format!(
                            "layout(binding={}) uniform {texture} {element}; layout(binding={}) uniform {sampler} {sampler_name}; ",
                            self.next_binding,
                            self.next_binding + 1
                        ));
                        self.next_binding += 2;
                        self.renames.insert(element, format!("{name}[{e}]"));
                        self.renames.insert(sampler_name, format!("{name}[{e}]"));
                    }
                    self.sampler_arrays.insert(name, (ty.clone(), len));
                    continue;
                }
                let array = match dec.array.or(d.type_array) {
                    Some((o, c)) => (o..=c).map(|k| self.t(k)).collect::<String>(),
                    None => String::new(),
                };
                let sampler_name = format!("{PREFIX}s_{name}");
                let spelled = self.spelling(&name);
                text.push_str(&format!(
                    "layout(binding={}) uniform {texture} {spelled}{array}; layout(binding={}) uniform {sampler} {sampler_name};",
                    self.next_binding,
                    self.next_binding + 1
                ));
                self.next_binding += 2;
                self.renames.insert(sampler_name.clone(), name.clone());
                self.global_samplers.insert(
                    name,
                    SamplerVar {
                        combined: ty.clone(),
                        sampler_name,
                        integer: ty.starts_with('i') || ty.starts_with('u'),
                    },
                );
            }
            let (from, to) = (d.layout.map_or(d.from, |l| l.0.min(d.from)), d.to);
            self.replace_range_keep_lines(from, to, text.trim_end().to_string());
            return;
        }
        if let Some(layout) = d.layout {
            // `layout(location=…)` on a loose uniform is 4.30; naga needs none.
            self.replace_range_keep_lines(layout.0, layout.1, String::new());
        }
        // A loose struct uniform has no layout in GL; any std140 layout naga
        // gave it could reject a valid shader, so it is a private global.
        if private {
            self.replace(self.start(uniform_tok), self.end(uniform_tok), "");
            if let Some(members) = self.struct_samplers.get(&ty).cloned() {
                self.struct_sampler_globals(d, &ty, &members);
            }
            return;
        }
        // One block per declaration, in place: `layout(binding=N) uniform _sl_u_x { vec3 x; };`.
        let first = self.t(d.declarators[0].name).to_string();
        let block = format!("{PREFIX}u_{first}");
        self.renames
            .insert(block.clone(), format!("uniform {first}"));
        let binding = self.next_binding;
        self.next_binding += 1;
        self.replace(
            self.start(uniform_tok),
            self.end(uniform_tok),
            format!("layout(binding={binding}) uniform {block} {{"),
        );
        for dec in &d.declarators {
            if let Some((s, e)) = dec.init {
                // Blocks cannot hold initialisers; reflection keeps the value as a default.
                self.replace_range_keep_lines(s, e, String::new());
            }
        }
        self.insert(self.end(d.to), " };");
    }

    /// The texture and sampler globals for the sampler members of a struct
    /// uniform (`material.diffuse` → `_sl_material_diffuse` + `_sl_s_material_diffuse`),
    /// one pair per array element, after the declaration on its line.
    fn struct_sampler_globals(&mut self, d: &Decl, ty: &str, members: &[(String, String)]) {
        let mut text = String::new();
        for dec in &d.declarators {
            let name = self.t(dec.name).to_string();
            let len = match dec.array.or(d.type_array) {
                None => None,
                Some((open, _)) => match self.declared_size(open) {
                    Some(n) => Some(n),
                    None => {
                        self.unsupported(
                            dec.name,
                            "an array of structs holding samplers whose size is not a literal",
                        );
                        continue;
                    }
                },
            };
            self.sampler_struct_uniforms
                .insert(name.clone(), (ty.to_string(), len));
            let at = self.tok(dec.name);
            for element in 0..len.unwrap_or(1) {
                let element = len.map(|_| element);
                for (member, combined) in members {
                    let (texture_ty, sampler_ty) = sampler_split(combined).unwrap_or_default();
                    let (texture, sampler) = struct_sampler_names(&name, element, member);
                    let user = match element {
                        Some(e) => format!("{name}[{e}].{member}"),
                        None => format!("{name}.{member}"),
                    };
                    text.push_str(&format!(
                        " layout(binding={}) uniform {texture_ty} {texture}; layout(binding={}) uniform {sampler_ty} {sampler};",
                        self.next_binding,
                        self.next_binding + 1
                    ));
                    self.next_binding += 2;
                    self.renames.insert(texture, user.clone());
                    self.renames.insert(sampler, user.clone());
                    self.uniforms.push(UniformDecl {
                        name: user,
                        glsl_type: combined.clone(),
                        array: None,
                        line: at.line,
                        column: at.column,
                        carrier: UniformCarrier::Sampler,
                    });
                }
            }
        }
        self.insert(self.end(d.to), text);
    }

    /// The size of a declared array whose `[` is at code position `open`,
    /// folded from the tree's constant expression.
    fn declared_size(&self, open: usize) -> Option<u32> {
        self.sizes.get(&open).copied()
    }

    /// The value of a constant integer between code positions `from..to`:
    /// a literal, or a name given by `const int N = literal;` or `#define N literal`.
    fn constant_value(&self, from: usize, to: usize) -> Option<u32> {
        if to != from + 1 {
            return None;
        }
        self.constant_word(self.t(from))
    }

    /// [`Self::constant_value`] of one word.
    fn constant_word(&self, word: &str) -> Option<u32> {
        if let Some(n) = parse_int(word) {
            return Some(n);
        }
        if !word.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
            return None;
        }
        let code = (0..self.code.len().saturating_sub(4)).find_map(|k| {
            (self.t(k) == "const"
                && matches!(self.t(k + 1), "int" | "uint")
                && self.t(k + 2) == word
                && self.t(k + 3) == "=")
                .then(|| parse_int(self.t(k + 4)))
                .flatten()
                .filter(|_| self.t(k + 5) == ";")
        });
        code.or_else(|| {
            let words: Vec<&Token> = self
                .toks
                .iter()
                .filter(|t| t.directive && !t.is_trivia())
                .collect();
            // `# define NAME VALUE` and nothing more on the line.
            (0..words.len().saturating_sub(3)).find_map(|i| {
                let text = |j: usize| words[i + j].text(self.src);
                let line = words[i].line;
                (text(0) == "#"
                    && text(1) == "define"
                    && text(2) == word
                    && words[i + 3].line == line
                    && words.get(i + 4).is_none_or(|n| n.line != line))
                .then(|| parse_int(text(3)))
                .flatten()
            })
        })
    }

    /// The code range inside `struct NAME { ... }`.
    fn struct_body(&self, name: &str) -> Option<(usize, usize)> {
        self.structs.get(name).copied()
    }

    /// Every `struct NAME { … }` body, found once.
    fn find_structs(&mut self) {
        // The structs themselves come from the tree (`read_tree`); their sampler members, which the bridge splits out of the struct.
        let mut names: Vec<(String, (usize, usize))> =
            self.structs.iter().map(|(n, &b)| (n.clone(), b)).collect();
        names.sort_by_key(|(_, b)| b.0);
        for (name, (open, close)) in names {
            let mut members = Vec::new();
            for (from, to) in self.statements(open, close) {
                let Some(d) = self.parse_declaration(from, to) else {
                    continue;
                };
                let ty = d.ty_name.as_str();
                if !SAMPLER_TYPES.contains_key(ty) {
                    continue;
                }
                if d.type_array.is_some() {
                    self.unsupported(d.ty, "an array of samplers inside a struct");
                }
                for dec in &d.declarators {
                    let member = self.t(dec.name);
                    match dec.array {
                        None => members.push((member.to_string(), ty.to_string())),
                        // `sampler2D maps[2];`: a member per element,
                        // `maps[0]`, `maps[1]`, as the driver names them.
                        Some((open, _)) => match self.declared_size(open) {
                            Some(n) => members
                                .extend((0..n).map(|e| (format!("{member}[{e}]"), ty.to_string()))),
                            None => self.unsupported(
                                d.ty,
                                "an array of samplers inside a struct whose size is not a constant",
                            ),
                        },
                    }
                }
            }
            if !members.is_empty() {
                self.struct_samplers.insert(name, members);
            }
        }
    }

    /// The `;`-terminated statements in `open..close` (exclusive), as `(from, semi)`.
    fn statements(&self, open: usize, close: usize) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        let mut k = open;
        while k < close {
            let semi = (k..close).find(|&q| self.t(q) == ";").unwrap_or(close);
            out.push((k, semi));
            k = semi + 1;
        }
        out
    }

    fn varying(
        &mut self,
        d: &Decl,
        next_in: &mut u32,
        next_out: &mut u32,
        used_in: &HashSet<u32>,
        used_out: &HashSet<u32>,
    ) {
        let ty = d.ty_name.clone();
        let old_qual = d
            .quals
            .iter()
            .copied()
            .find(|&k| matches!(self.t(k), "in" | "out" | "attribute" | "varying"))
            .unwrap();
        let dir = match self.t(old_qual) {
            "in" | "attribute" => "in",
            "out" => "out",
            _ => {
                if self.stage == Stage::Vertex {
                    "out"
                } else {
                    "in"
                }
            }
        };
        if self.struct_body(&ty).is_some() {
            self.unsupported(d.ty, "a struct used as a stage input or output");
            return;
        }
        // Interpolated integers must be flat in Vulkan GLSL.
        let interpolated = (self.stage == Stage::Vertex && dir == "out")
            || (self.stage == Stage::Fragment && dir == "in");
        let needs_flat = interpolated && is_integer_type(&ty) && !self.has_qual(d, "flat");
        let explicit = d
            .layout
            .is_some_and(|(o, c)| (o..c).any(|k| self.t(k) == "location"));
        let (next, used) = if dir == "in" {
            (next_in, used_in)
        } else {
            (next_out, used_out)
        };
        let mut alloc = |count: u32| -> u32 {
            // The first run of `count` free locations.
            loop {
                let start = *next;
                if (start..start + count).all(|l| !used.contains(&l)) {
                    *next = start + count;
                    return start;
                }
                *next += 1;
            }
        };
        // In the order naga reads (interpolation, then sampling), which
        // 420pack lets the user change. A flat input has no sampling to
        // choose, and naga refuses the pair.
        let flat = self.has_qual(d, "flat");
        let mut keep_quals: Vec<&str> = d
            .quals
            .iter()
            .map(|&k| self.t(k))
            .filter(|q| !matches!(*q, "in" | "out" | "attribute" | "varying" | "invariant"))
            .filter(|q| !(flat && matches!(*q, "centroid" | "sample")))
            .collect();
        keep_quals.sort_by_key(|q| !matches!(*q, "flat" | "smooth" | "noperspective"));
        let quals_text = keep_quals.join(" ");
        let is_matrix = matrix_columns(&ty);
        // Stage inputs of a vertex shader and outputs of a fragment shader are
        // not interpolated; inputs/outputs there never need `flat`.
        if let Some((column_ty, columns)) = is_matrix {
            if d.declarators.iter().any(|dec| dec.array.is_some()) || d.type_array.is_some() {
                self.unsupported(d.ty, "an array of matrices as a stage input or output");
                return;
            }
            // An explicit location is the first column's; later names follow.
            let mut explicit_next = if explicit {
                d.layout.and_then(|(o, c)| {
                    let loc = (o..c).find(|&k| self.t(k) == "location")?;
                    (self.t(loc + 1) == "=").then(|| parse_int(self.t(loc + 2)))?
                })
            } else {
                None
            };
            if explicit && explicit_next.is_none() {
                self.unsupported(
                    d.ty,
                    "a matrix stage input or output with an explicit location",
                );
                return;
            }
            let mut text = String::new();
            for dec in &d.declarators {
                let name = self.t(dec.name).to_string();
                let base = match explicit_next.as_mut() {
                    Some(next) => {
                        *next += columns;
                        *next - columns
                    }
                    None => alloc(columns),
                };
                let mut cols = Vec::new();
                for c in 0..columns {
                    let col = format!("{PREFIX}{name}_c{c}");
                    self.renames.insert(col.clone(), format!("{name}[{c}]"));
                    text.push_str(&format!(
                        "layout(location={}) {quals_text} {dir} {column_ty} {col}; ",
                        base + c
                    ));
                    cols.push(col);
                }
                let name = self.spelling(&name);
                text.push_str(&format!("{ty} {name};"));
                if dir == "in" {
                    self.main_prologue
                        .push(format!("{name} = {ty}({});", cols.join(", ")));
                } else {
                    for (c, col) in cols.iter().enumerate() {
                        self.main_epilogue.push(format!("{col} = {name}[{c}];"));
                    }
                }
            }
            self.replace_range_keep_lines(d.layout.map_or(d.from, |l| l.0), d.to, text);
            return;
        }
        let new_qual = if self.t(old_qual) != dir {
            Some(dir)
        } else {
            None
        };
        if d.declarators.len() == 1 {
            let flat = if needs_flat { "flat " } else { "" };
            // Qualifiers in an order naga does not read (420pack's), or
            // with an `invariant` or a sampling naga refuses: said again
            // in naga's order, in their place.
            let written: Vec<usize> = d
                .quals
                .iter()
                .copied()
                .filter(|&k| !matches!(self.t(k), "highp" | "mediump" | "lowp"))
                .collect();
            let canonical = format!("{quals_text} {dir}").trim().to_string();
            let as_written = written
                .iter()
                .map(|&k| match self.t(k) {
                    "attribute" | "varying" => dir,
                    q => q,
                })
                .filter(|&q| q != "invariant")
                .collect::<Vec<_>>()
                .join(" ");
            // `qualifiers` takes away an `invariant` only before in/out.
            let stray_invariant = written
                .iter()
                .any(|&k| self.t(k) == "invariant" && !STORAGE_QUALIFIERS.contains(&self.t(k + 1)));
            let reordered = as_written != canonical || stray_invariant;
            if let (true, Some(&first), Some(&last)) = (reordered, written.first(), written.last())
            {
                self.replace(self.start(first), self.end(last), canonical);
            }
            if !explicit {
                let count = self.array_len(d.declarators[0].array.or(d.type_array));
                let loc = alloc(count);
                self.insert(
                    self.start(d.layout.map_or(d.from, |l| l.0)),
                    format!("layout(location={loc}) {flat}"),
                );
            } else if needs_flat {
                self.insert(self.start(d.from), "flat ");
            }
            if let (Some(q), false) = (new_qual, reordered) {
                self.replace(self.start(old_qual), self.end(old_qual), q);
            }
            return;
        }
        // Several names in one declaration: one declaration each, each with a location.
        let type_text = match d.type_array {
            Some((o, c)) => format!("{ty}{}", (o..=c).map(|k| self.t(k)).collect::<String>()),
            None => ty.clone(),
        };
        let mut text = String::new();
        for dec in &d.declarators {
            let name = self.spelling(self.t(dec.name));
            let array = match dec.array {
                Some((o, c)) => (o..=c).map(|k| self.t(k)).collect::<String>(),
                None => String::new(),
            };
            let count = self.array_len(dec.array.or(d.type_array));
            let loc = alloc(count);
            let flat = if needs_flat { "flat " } else { "" };
            text.push_str(&format!(
                "layout(location={loc}) {flat}{quals_text} {dir} {type_text} {name}{array}; "
            ));
        }
        self.replace_range_keep_lines(d.layout.map_or(d.from, |l| l.0), d.to, text);
    }

    /// Interface blocks: uniform blocks get a binding; in/out blocks naga cannot model.
    fn block(&mut self, from: usize, open: usize, close: usize) {
        if (from..open).any(|k| self.t(k) == "struct") {
            // A struct, and maybe its variables: `uniform struct S { … } s;`.
            self.struct_definition(open, close);
            // Inputs and outputs of a struct type naga reads as they are.
            if let Some(d) = self.decls.get(&from).cloned()
                && self.has_qual(&d, "uniform")
            {
                self.uniform(&d);
            }
            return;
        }
        let kind = (from..open).map(|k| self.t(k)).find(|t| {
            matches!(
                *t,
                "uniform" | "in" | "out" | "buffer" | "varying" | "attribute"
            )
        });
        match kind {
            Some("uniform") => {
                // A `bool` member naga's validator refuses in a block, and
                // the shader is checked again with the block as plain
                // variables (`validate::run_naga`); a `matCx2` it lays out
                // otherwise even then.
                for k in open + 1..close {
                    if matrix_columns(self.t(k)).is_some_and(|(column, _)| column == "vec2") {
                        self.unsupported(k, format!("`{}` in a uniform block", self.t(k)));
                    }
                }
                let uniform_tok = (from..open).find(|&k| self.t(k) == "uniform").unwrap();
                let layout = (from..uniform_tok).find(|&k| self.t(k) == "layout");
                let binding = self.next_binding;
                self.next_binding += 1;
                match layout {
                    Some(l) if self.t(l + 1) == "(" => {
                        // naga knows std140 and std430; shared/packed are std140-compatible.
                        let lclose = self.matching(l + 1).unwrap_or(l + 1);
                        if let Some(kept) = self.layout_naga_keeps(l + 1, lclose) {
                            let text = std::iter::once(format!("binding={binding}"))
                                .chain(kept.into_iter().map(|q| match q.as_str() {
                                    "shared" | "packed" => "std140".to_string(),
                                    _ => q,
                                }))
                                .collect::<Vec<_>>()
                                .join(", ");
                            self.replace_keep_lines(self.end(l + 1), self.start(lclose), text);
                        } else {
                            for k in l + 2..lclose {
                                if matches!(self.t(k), "shared" | "packed") {
                                    self.replace(self.start(k), self.end(k), "std140");
                                }
                            }
                            self.insert(self.end(l + 1), format!("binding={binding}, "));
                        }
                    }
                    _ => self.insert(
                        self.start(uniform_tok),
                        format!("layout(binding={binding}) "),
                    ),
                }
                for (mfrom, _) in self.statements(open + 1, close) {
                    if self.t(mfrom) != "layout" {
                        continue;
                    }
                    let Some(mclose) = self.matching(mfrom + 1) else {
                        continue;
                    };
                    match self.layout_naga_keeps(mfrom + 1, mclose) {
                        Some(kept) if kept.is_empty() => {
                            self.replace_range_keep_lines(mfrom, mclose, String::new())
                        }
                        Some(kept) => self.replace_keep_lines(
                            self.end(mfrom + 1),
                            self.start(mclose),
                            kept.join(", "),
                        ),
                        None => {}
                    }
                }
                // Record members for reflection.
                let mut k = open + 1;
                while k < close {
                    let stmt_end = (k..close).find(|&q| self.t(q) == ";").unwrap_or(close);
                    if let Some(d) = self.parse_declaration(k, stmt_end) {
                        for dec in &d.declarators {
                            let t = self.tok(dec.name);
                            self.uniforms.push(UniformDecl {
                                name: self.t(dec.name).to_string(),
                                glsl_type: d.ty_name.clone(),
                                array: self.array_text(dec.array.or(d.type_array)),
                                line: t.line,
                                column: t.column,
                                carrier: UniformCarrier::BlockMember,
                            });
                        }
                    }
                    k = stmt_end + 1;
                }
            }
            Some("in" | "out") => {} // flattened in `globals`
            Some(_) => self.unsupported(open, "an interface block for stage inputs or outputs"),
            None => {}
        }
    }

    /// naga's parser rejects `row_major`/`column_major`; matrix order changes
    /// no type and naga lays blocks out itself, so they go, with any
    /// `binding`. The layout `(…)` at `open..close` without them, or `None`
    /// if it has none of them.
    fn layout_naga_keeps(&self, open: usize, close: usize) -> Option<Vec<String>> {
        let qualifiers = self.split_params(open + 1, close);
        // The user's `binding = N` (420pack) goes too: the bridge numbers
        // every resource for naga, and GL's sampler units and block binding
        // points are separate spaces, which naga's one space is not.
        let dropped = |q: &Vec<usize>| {
            (q.len() == 1 && matches!(self.t(q[0]), "row_major" | "column_major"))
                || q.first().is_some_and(|&k| self.t(k) == "binding")
        };
        if !qualifiers.iter().any(dropped) {
            return None;
        }
        Some(
            qualifiers
                .iter()
                .filter(|q| !dropped(q))
                .map(|q| q.iter().map(|&k| self.t(k)).collect::<Vec<_>>().join(" "))
                .collect(),
        )
    }

    /// `in` or `out` for a stage input/output block (not a struct, not a uniform block).
    fn io_block_direction(&self, from: usize, open: usize) -> Option<&'static str> {
        (from..open).find_map(|k| match self.t(k) {
            "in" => Some("in"),
            "out" => Some("out"),
            _ => None,
        })
    }

    /// A stage input/output block becomes one located global per member,
    /// declared on the member's line: `out VS_OUT { vec3 p; } v;` gives
    /// `layout(location=N) out vec3 _sl_VS_OUT_p;` and `v.p` becomes that name.
    /// Locations start at a base hashed from the block name, so the vertex
    /// outputs and fragment inputs of one block agree.
    fn io_block(
        &mut self,
        from: usize,
        open: usize,
        close: usize,
        dir: &str,
        used: &mut HashSet<u32>,
    ) {
        let block_name = self.t(open.saturating_sub(1)).to_string();
        let supported = matches!(
            (self.stage, dir),
            (Stage::Vertex, "out") | (Stage::Fragment, "in")
        );
        if block_name == "gl_PerVertex" && self.plain_per_vertex(from, open, close, dir) {
            // `out gl_PerVertex { vec4 gl_Position; };` names naga's own built-ins.
            let semi = close + 1;
            self.replace_range_keep_lines(from, semi, String::new());
            self.per_vertex = Some((from, semi));
            return;
        }
        if !supported || block_name.starts_with("gl_") || open == from + 1 {
            self.unsupported(open, "an interface block for stage inputs or outputs");
            return;
        }
        // The instance: `} name;` or `} name[N];`.
        let semi = (close + 1..self.code.len())
            .find(|&q| self.t(q) == ";")
            .unwrap_or(close);
        let instance = (semi > close + 1 && self.kind(close + 1) == Some(Kind::Ident))
            .then(|| self.t(close + 1).to_string());
        let mut instances = None;
        if instance.is_some() && self.t(close + 2) == "[" {
            match self.declared_size(close + 2) {
                Some(n) if n > 0 => instances = Some(n),
                _ => {
                    self.unsupported(
                        close + 2,
                        "an array of interface blocks without a literal size",
                    );
                    return;
                }
            }
        }
        // Interpolation qualifiers on the block apply to every member.
        let block_quals: Vec<&str> = (from..open - 1)
            .map(|k| self.t(k))
            .filter(|q| matches!(*q, "flat" | "smooth" | "noperspective" | "centroid"))
            .collect();
        let mut members = Vec::new();
        for (mfrom, mto) in self.statements(open + 1, close) {
            let Some(d) = self.parse_declaration(mfrom, mto) else {
                self.unsupported(
                    mfrom,
                    "an interface block member that is not a plain declaration",
                );
                return;
            };
            let ty = d.ty_name.as_str();
            if self.struct_body(ty).is_some() {
                self.unsupported(d.ty, "a struct used as a stage input or output");
                return;
            }
            let matrix = matrix_columns(ty);
            let arrayed_member =
                d.type_array.is_some() || d.declarators.iter().any(|x| x.array.is_some());
            if instances.is_some() && (arrayed_member || matrix.is_some()) {
                self.unsupported(
                    d.ty,
                    "an array of interface blocks with array or matrix members",
                );
                return;
            }
            if matrix.is_some() && arrayed_member {
                self.unsupported(d.ty, "an array of matrices as a stage input or output");
                return;
            }
            // Locations need the size: `[]` or an expression is left to the driver.
            let unsized_member = d
                .declarators
                .iter()
                .filter_map(|x| x.array)
                .chain(d.type_array)
                .any(|(open, _)| self.declared_size(open).is_none());
            if unsized_member {
                self.unsupported(
                    d.ty,
                    "an interface block member array without a literal size",
                );
                return;
            }
            members.push(d);
        }
        // Locations: one run from the hashed base.
        let total: u32 = members
            .iter()
            .map(|d| self.location_count(d) * instances.unwrap_or(1))
            .sum();
        let mut location = 32 + (fnv1a(&block_name) % 32) * 16;
        while (location..location + total).any(|l| used.contains(&l)) {
            location += 1;
        }
        used.extend(location..location + total);

        let mut flat_names = HashMap::default();
        let array_suffix = instances.map_or(String::new(), |n| format!("[{n}]"));
        for d in &members {
            let ty = d.ty_name.clone();
            let mut quals: Vec<&str> = block_quals.clone();
            quals.extend(d.quals.iter().map(|&k| self.t(k)).filter(|q| {
                !matches!(
                    *q,
                    "in" | "out"
                        | "varying"
                        | "attribute"
                        | "highp"
                        | "mediump"
                        | "lowp"
                        | "invariant"
                )
            }));
            if is_integer_type(&ty) && !quals.contains(&"flat") {
                quals.push("flat");
            }
            let quals = quals.join(" ");
            let mut text = String::new();
            for x in &d.declarators {
                let member = self.t(x.name).to_string();
                let (flat, user) = match &instance {
                    Some(inst) => (
                        format!("{PREFIX}{block_name}_{member}"),
                        format!("{inst}.{member}"),
                    ),
                    None => (self.spelling(&member), member.clone()),
                };
                if flat != user {
                    self.renames.insert(flat.clone(), user.clone());
                }
                let array = match x.array.or(d.type_array) {
                    Some((o, c)) => (o..=c).map(|k| self.t(k)).collect::<String>(),
                    None => array_suffix.clone(),
                };
                if let Some((column_ty, columns)) = matrix_columns(&ty) {
                    let mut cols = Vec::new();
                    for c in 0..columns {
                        let col = format!("{PREFIX}{}_c{c}", flat.trim_start_matches(PREFIX));
                        self.renames.insert(col.clone(), format!("{user}[{c}]"));
                        text.push_str(&format!(
                            "layout(location={}) {quals} {dir} {column_ty} {col}; ",
                            location + c
                        ));
                        cols.push(col);
                    }
                    location += columns;
                    text.push_str(&format!("{ty} {flat}; "));
                    if dir == "in" {
                        self.main_prologue
                            .push(format!("{flat} = {ty}({});", cols.join(", ")));
                    } else {
                        for (c, col) in cols.iter().enumerate() {
                            self.main_epilogue.push(format!("{col} = {flat}[{c}];"));
                        }
                    }
                } else {
                    text.push_str(&format!(
                        "layout(location={location}) {quals} {dir} {ty} {flat}{array}; "
                    ));
                    location += self.array_len(x.array.or(d.type_array)) * instances.unwrap_or(1);
                }
                flat_names.insert(member, flat);
            }
            // A leading precision qualifier is removed by `qualifiers`; start after it.
            let start = (d.from..d.to)
                .find(|&k| !matches!(self.t(k), "highp" | "mediump" | "lowp"))
                .unwrap_or(d.from);
            self.replace_range_keep_lines(start, d.to, text.trim_end().to_string());
        }
        self.replace_range_keep_lines(from, open, String::new());
        self.replace_range_keep_lines(close, semi, String::new());
        if let Some(instance) = instance {
            self.io_blocks.push(IoBlock {
                instance,
                arrayed: instances.is_some(),
                members: flat_names,
                after: self.end(semi),
            });
        }
    }

    /// A vertex shader's `out gl_PerVertex { … };` with no instance name and
    /// only `vec4 gl_Position;` and `float gl_PointSize;`, unqualified.
    fn plain_per_vertex(&self, from: usize, open: usize, close: usize, dir: &str) -> bool {
        let members = self.statements(open + 1, close);
        self.stage == Stage::Vertex
            && dir == "out"
            && open == from + 2
            && self.t(close + 1) == ";"
            && !members.is_empty()
            && members.iter().all(|&(mfrom, mto)| {
                // Each member ends in its own `;` (a missing one is the
                // user's mistake, which blanking would hide from naga).
                self.t(mto) == ";"
                    && matches!(
                        (mto - mfrom, self.t(mfrom), self.t(mfrom + 1)),
                        (2, "vec4", "gl_Position") | (2, "float", "gl_PointSize")
                    )
            })
    }

    /// Member uses of flattened blocks: `v.p` → `_sl_B_p`, `v[i].p` → `_sl_B_p[i]`,
    /// in code and in macro bodies.
    fn io_block_uses(&mut self) {
        if self.io_blocks.is_empty() {
            return;
        }
        let all: Vec<usize> = (0..self.toks.len())
            .filter(|&i| !self.toks[i].is_trivia())
            .collect();
        let text = |n: usize| all.get(n).map_or("", |&i| self.toks[i].text(self.src));
        let mut edits: Vec<(usize, usize, String)> = Vec::new();
        for n in 0..all.len() {
            let t = self.toks[all[n]];
            if t.kind != Kind::Ident || (n > 0 && text(n - 1) == ".") {
                continue;
            }
            let name = t.text(self.src);
            let Some(block) = self
                .io_blocks
                .iter()
                .find(|b| b.instance == name && t.start >= b.after)
            else {
                continue;
            };
            let mut j = n + 1;
            if block.arrayed {
                if text(j) != "[" {
                    continue;
                }
                j = token::closing_bracket(text, j, all.len()).unwrap_or(all.len()) + 1;
            }
            if text(j) != "." {
                continue;
            }
            let Some(flat) = block.members.get(text(j + 1)) else {
                continue;
            };
            let member_end = all.get(j + 1).map_or(t.end, |&i| self.toks[i].end);
            if block.arrayed {
                edits.push((t.start, t.end, flat.clone()));
                edits.push((self.toks[all[j]].start, member_end, String::new()));
            } else {
                edits.push((t.start, member_end, flat.clone()));
            }
        }
        for (start, end, text) in edits {
            self.replace_keep_lines(start, end, text);
        }
    }

    /// Sampler members leave the struct (naga cannot hold them there); its
    /// uniforms get them as separate globals (see [`Self::uniform`]).
    fn struct_definition(&mut self, open: usize, close: usize) {
        let statements = self.statements(open + 1, close);
        let mut samplers = Vec::new();
        for &(from, to) in &statements {
            let Some(d) = self.parse_declaration(from, to) else {
                continue;
            };
            let ty = d.ty_name.as_str();
            if UNMODELLED_SAMPLER_SET.contains(ty) {
                self.unsupported(d.ty, format!("`{ty}` (naga has no such texture type)"));
            } else if SAMPLER_TYPES.contains_key(ty) {
                samplers.push((from, to));
            } else if self.struct_samplers.contains_key(ty) {
                self.unsupported(d.ty, "a struct holding samplers inside another struct");
            }
        }
        for (i, &(from, to)) in samplers.iter().enumerate() {
            // GLSL has no empty structs: the last member standing is a placeholder.
            let text = if i == 0 && samplers.len() == statements.len() {
                format!("int {PREFIX}unused;")
            } else {
                String::new()
            };
            self.replace_range_keep_lines(from, to, text);
        }
    }

    /// Names unnamed parameters in a prototype and splits sampler parameters.
    fn prototype(&mut self, from: usize, to: usize) {
        let Some(open) = (from..to).find(|&k| self.t(k) == "(") else {
            return;
        };
        if open == from || self.kind(open - 1) != Some(Kind::Ident) {
            return;
        }
        let Some(close) = self.matching(open) else {
            return;
        };
        self.parameters(open, close);
    }

    /// Rewrites a parameter list: unnamed parameters get names, sampler
    /// parameters become a texture plus a sampler. Returns the sampler
    /// parameters declared (for the body's scope).
    fn parameters(&mut self, open: usize, close: usize) -> HashMap<String, SamplerVar> {
        let mut scope = HashMap::default();
        let params = self.split_params(open + 1, close);
        for (index, p) in params.iter().enumerate() {
            let words: Vec<usize> = p.clone();
            if words.is_empty() || (words.len() == 1 && self.t(words[0]) == "void") {
                continue;
            }
            // The type is the last word before the name (or the last word if unnamed).
            let Some(type_pos) = words
                .iter()
                .position(|&k| !STORAGE_QUALIFIERS.contains(&self.t(k)))
            else {
                continue;
            };
            let ty_k = words[type_pos];
            let rest = &words[type_pos + 1..];
            // `float[2]` array-typed, then maybe a name.
            let mut r = 0;
            if rest.first().is_some_and(|&k| self.t(k) == "[") {
                r = rest
                    .iter()
                    .position(|&k| self.t(k) == "]")
                    .map_or(rest.len(), |q| q + 1);
            }
            let name_k = rest
                .get(r)
                .copied()
                .filter(|&k| self.kind(k) == Some(Kind::Ident));
            let ty = self.t(ty_k).to_string();
            let name = match name_k {
                Some(k) => self.t(k).to_string(),
                None => {
                    let invented = format!("{PREFIX}p{index}");
                    let after = rest
                        .get(r.wrapping_sub(1))
                        .copied()
                        .filter(|_| r > 0)
                        .unwrap_or(ty_k);
                    self.insert(self.end(after), format!(" {invented}"));
                    invented
                }
            };
            if sampler_split(&ty).is_some() && words.iter().any(|&k| self.t(k) == "[") {
                self.unsupported(ty_k, "an array of samplers as a parameter");
            } else if let Some((texture, sampler)) = sampler_split(&ty) {
                let sampler_name = format!("{PREFIX}s_{name}");
                self.replace(self.start(ty_k), self.end(ty_k), texture);
                let after = name_k.unwrap_or(ty_k);
                self.insert(self.end(after), format!(", {sampler} {sampler_name}"));
                self.renames.insert(sampler_name.clone(), name.clone());
                scope.insert(
                    name,
                    SamplerVar {
                        combined: ty.clone(),
                        sampler_name,
                        integer: ty.starts_with('i') || ty.starts_with('u'),
                    },
                );
            } else if UNMODELLED_SAMPLER_SET.contains(ty.as_str()) {
                self.unsupported(ty_k, format!("`{ty}` (naga has no such texture type)"));
            } else if self.struct_samplers.contains_key(&ty) {
                self.unsupported(ty_k, "a struct holding samplers as a parameter");
            }
        }
        scope
    }

    fn function(&mut self, open_paren: usize, close_paren: usize, body: (usize, usize)) {
        let name = open_paren
            .checked_sub(1)
            .map_or("", |k| self.t(k))
            .to_string();
        let scope = self.parameters(open_paren, close_paren);
        // Other parameters hide a sampler uniform of their name in the body.
        let hidden: Vec<&'a str> = self
            .split_params(open_paren + 1, close_paren)
            .iter()
            .filter_map(|p| {
                let mut last = *p.last()?;
                if self.t(last) == "]" {
                    last = p
                        .iter()
                        .rev()
                        .find(|&&q| self.t(q) == "[")?
                        .checked_sub(1)?;
                }
                let name = self.t(last);
                (p.first() != Some(&last)
                    && self.kind(last) == Some(Kind::Ident)
                    && !scope.contains_key(name))
                .then_some(name)
            })
            .collect();
        self.function_body(body, &scope, &hidden, name == "main");
    }

    /// Whether the name at `k` is declared there (`vec4 Diffuse = …;`, or a
    /// later name of a list, `vec4 a, Diffuse;`); `statement` is where the
    /// statement starts and `nested` whether `k` is inside parentheses.
    /// The tree says so where it read the statement (`vec4[2] Diffuse;`
    /// too); by the tokens around it where it could not (a mistake).
    fn declares_local(&self, k: usize, statement: usize, nested: bool) -> bool {
        if self.declarators.contains(&k) {
            return true;
        }
        if !matches!(self.t(k + 1), ";" | "=" | "," | "[") {
            return false;
        }
        let not_a_type = |w: &str| {
            matches!(
                w,
                "return" | "else" | "case" | "do" | "struct" | "discard" | "break" | "continue"
            )
        };
        let prev = self.t(k.saturating_sub(1));
        if self.kind(k.saturating_sub(1)) == Some(Kind::Ident) && !not_a_type(prev) {
            return true;
        }
        prev == ","
            && !nested
            && self.kind(statement) == Some(Kind::Ident)
            && self.kind(statement + 1) == Some(Kind::Ident)
            && !not_a_type(self.t(statement))
    }

    /// The combined sampler type of the sampler expression at `j` (a
    /// uniform, parameter, array element or struct member) and its last
    /// code position.
    fn sampler_expression(
        &self,
        j: usize,
        params: &HashMap<String, SamplerVar>,
    ) -> Option<(String, usize)> {
        let name = self.t(j);
        let index_end = |at: usize| {
            if self.t(at) == "[" {
                self.matching(at)
            } else {
                Some(at - 1)
            }
        };
        if let Some(var) = params.get(name).or_else(|| self.global_samplers.get(name)) {
            return Some((var.combined.clone(), index_end(j + 1)?));
        }
        if let Some((combined, _)) = self.sampler_arrays.get(name) {
            return Some((combined.clone(), index_end(j + 1)?));
        }
        let (ty, _) = self.sampler_struct_uniforms.get(name)?;
        let dot = index_end(j + 1)? + 1;
        if self.t(dot) != "." {
            return None;
        }
        let member = self.t(dot + 1);
        let (_, combined) = self
            .struct_samplers
            .get(ty)?
            .iter()
            .find(|(m, _)| m == member)?;
        Some((combined.clone(), dot + 1))
    }

    /// In a vertex shader, `texture(s, p)` samples the base level (GLSL);
    /// naga forbids implicit LOD outside fragment shaders, so the call at `k`
    /// becomes `textureLod(s, p, 0.0)` where `s`'s type has that form.
    fn vertex_lod(&mut self, k: usize, params: &HashMap<String, SamplerVar>) {
        let Some(&(_, explicit, args)) = IMPLICIT_LOD.iter().find(|f| f.0 == self.t(k)) else {
            return;
        };
        let Some(close) = self.matching(k + 1) else {
            return;
        };
        let split = self.split_params(k + 2, close);
        let Some((combined, last)) = self.sampler_expression(k + 2, params) else {
            return;
        };
        if split.len() != args
            || split[0].last() != Some(&last)
            || !has_lod_form(&combined, explicit)
        {
            return;
        }
        let Some(&coordinate_end) = split[1].last() else {
            return;
        };
        self.insert(self.end(coordinate_end), ", 0.0");
        self.lod_calls.insert(k, explicit);
    }

    fn function_body(
        &mut self,
        (open, close): (usize, usize),
        params: &HashMap<String, SamplerVar>,
        hidden: &[&'a str],
        is_main: bool,
    ) {
        let lookup = |b: &Self, name: &str| -> Option<SamplerVar> {
            params
                .get(name)
                .or_else(|| b.global_samplers.get(name))
                .cloned()
        };
        let is_sampler_name = |b: &Self, name: &str| {
            params.contains_key(name)
                || b.global_samplers.contains_key(name)
                || b.sampler_arrays.contains_key(name)
                || b.sampler_struct_uniforms.contains_key(name)
        };
        // Call frames: (user function name or "", argument index).
        let mut frames: Vec<(&'a str, usize)> = Vec::new();
        let mut parens: Vec<usize> = Vec::new();
        let mut braces: Vec<usize> = Vec::new();
        let mut statement = open + 1;
        // Locals and parameters that hide a sampler's name: (name, scope end).
        let mut shadows: Vec<(&'a str, usize)> = hidden.iter().map(|&n| (n, close)).collect();
        let any_samplers = !params.is_empty()
            || !self.global_samplers.is_empty()
            || !self.sampler_struct_uniforms.is_empty()
            || !self.sampler_arrays.is_empty();
        let mut k = open + 1;
        while k < close {
            let t = self.t(k);
            match t {
                "(" => {
                    let callee = if k > 0 && self.kind(k - 1) == Some(Kind::Ident) {
                        self.t(k - 1)
                    } else {
                        ""
                    };
                    frames.push((callee, 0));
                    parens.push(k);
                    if self.stage == Stage::Vertex && any_samplers && !callee.is_empty() {
                        let hidden = shadows
                            .iter()
                            .any(|&(n, end)| n == self.t(k + 1) && k <= end);
                        if !hidden {
                            self.vertex_lod(k - 1, params);
                        }
                    }
                }
                ")" => {
                    frames.pop();
                    parens.pop();
                }
                "{" => braces.push(k),
                "}" => {
                    braces.pop();
                }
                "," => {
                    if let Some(f) = frames.last_mut() {
                        f.1 += 1;
                    }
                }
                "return" if is_main && !self.main_epilogue.is_empty() => {
                    let semi = (k..close).find(|&q| self.t(q) == ";").unwrap_or(k);
                    let stores = self.main_epilogue.join(" ");
                    self.insert(self.start(k), format!("{{ {stores} "));
                    self.insert(self.end(semi), " }");
                }
                _ => {}
            }
            if matches!(t, ";" | "{" | "}") {
                statement = k + 1;
            }
            if any_samplers
                && self.kind(k) == Some(Kind::Ident)
                && is_sampler_name(self, t)
                && self.t(k.saturating_sub(1)) != "."
            {
                if self.declares_local(k, statement, !frames.is_empty()) {
                    let end = match (frames.last(), parens.last(), braces.last()) {
                        // `for (int t = 0; …)`: to the end of the loop.
                        (Some(&("for", _)), Some(&p), _) => self.statement_end(p),
                        (_, _, Some(&b)) => self.matching(b),
                        _ => Some(close),
                    };
                    shadows.push((t, end.unwrap_or(close)));
                    k += 1;
                    continue;
                }
                if shadows.iter().any(|&(n, end)| n == t && k <= end) {
                    k += 1;
                    continue;
                }
            }
            let use_of = if any_samplers
                && self.kind(k) == Some(Kind::Ident)
                && self.t(k.saturating_sub(1)) != "."
            {
                lookup(self, t)
                    .map(|var| {
                        // Extent of the use: the name and an optional index.
                        let mut last = k;
                        if self.t(k + 1) == "[" {
                            last = self.matching(k + 1).unwrap_or(k);
                        }
                        (var, last, None)
                    })
                    .or_else(|| self.struct_sampler_use(k))
            } else {
                None
            };
            if let Some((var, last, texture)) = use_of {
                let pair_wanted = self.takes_pair(frames.last());
                let outer_call = frames.last().map_or("", |f| f.0);
                if var.integer
                    && outer_call.starts_with("texture")
                    && outer_call != "textureSize"
                    && !self.integer_texture_as_fetch(&frames, &parens, &var, (k, last), &texture)
                {
                    self.unsupported(k, format!("`{outer_call}()` on an integer sampler"));
                }
                let span = (self.start(k), self.end(last));
                for (from, to, text) in
                    sampler_use_edits(&var, texture.as_deref(), pair_wanted, span)
                {
                    self.replace(from, to, text);
                }
                // After the sampler's own edits, which end at the same place.
                if has_no_levels(&var.combined) {
                    self.add_missing_level(&frames, &parens, (k, last));
                }
                k = last + 1;
                continue;
            }
            k += 1;
        }
        if is_main {
            if !self.main_prologue.is_empty() {
                let loads = self.main_prologue.join(" ");
                self.insert(self.end(open), format!(" {loads}"));
            }
            if !self.main_epilogue.is_empty() {
                let stores = self.main_epilogue.join(" ");
                self.insert(self.start(close), format!("{stores} "));
            }
        }
    }

    /// Whether the innermost call frame is a user function's sampler
    /// parameter, which the bridge split into a texture and a sampler.
    fn takes_pair(&self, frame: Option<&(&str, usize)>) -> bool {
        frame.is_some_and(|(callee, arg)| {
            self.sampler_params
                .get(*callee)
                .is_some_and(|ps| ps.contains(arg))
        })
    }

    /// `texelFetch(r, p)` and `textureSize(r)` on a rectangle or buffer
    /// sampler (use at `use_at`) take level 0 in naga's 2D and 1D forms;
    /// other calls on them that differ (`texelFetchOffset`) are unsupported.
    fn add_missing_level(
        &mut self,
        frames: &[(&'a str, usize)],
        parens: &[usize],
        (k, last): (usize, usize),
    ) {
        let (Some(&(callee, 0)), Some(&open)) = (frames.last(), parens.last()) else {
            return;
        };
        let Some(close) = self.matching(open) else {
            return;
        };
        let args = self.split_params(open + 1, close);
        let sampler_first = args
            .first()
            .is_some_and(|a| a.first() == Some(&k) && a.last() == Some(&last));
        match (callee, args.len()) {
            ("texelFetch", 2) | ("textureSize", 1) if sampler_first => {
                self.insert(self.start(close), ", 0");
            }
            ("texelFetchOffset" | "textureQueryLod" | "textureQueryLevels", _) => {
                self.unsupported(k, format!("`{callee}()` on a rectangle or buffer sampler"));
            }
            _ => {}
        }
    }

    /// `texture(s, p)` on an integer sampler, which naga cannot sample
    /// (integer images are only loaded), becomes the texel fetch that GL's
    /// nearest filtering, the only filtering integer textures have, reads:
    /// `texelFetch(s, ivec2(p * vec2(textureSize(s, 0))), 0)`. The sampler
    /// use spans `use_at`; `false` when the call has another shape (a bias,
    /// an array or cube sampler, the sampler not first), left unsupported.
    fn integer_texture_as_fetch(
        &mut self,
        frames: &[(&'a str, usize)],
        parens: &[usize],
        var: &SamplerVar,
        (k, last): (usize, usize),
        texture: &Option<String>,
    ) -> bool {
        let (Some(&("texture", 0)), Some(&open)) = (frames.last(), parens.last()) else {
            return false;
        };
        let Some(close) = self.matching(open) else {
            return false;
        };
        let args = self.split_params(open + 1, close);
        let [sampler, coordinate] = args.as_slice() else {
            return false;
        };
        if sampler.first() != Some(&k) || sampler.last() != Some(&last) || coordinate.is_empty() {
            return false;
        }
        if self.lod_calls.contains_key(&(open - 1)) {
            return false;
        }
        let Some((int_vector, float_vector)) = (match var.combined.get(1..) {
            Some("sampler1D") => Some(("int", "float")),
            Some("sampler2D") => Some(("ivec2", "vec2")),
            Some("sampler3D") => Some(("ivec3", "vec3")),
            _ => None,
        }) else {
            return false;
        };
        let image = match texture {
            Some(t) => t.clone(),
            None if k == last => self.spelling(self.t(k)),
            None => return false,
        };
        let sampled = format!(
            "{}({image}, {})",
            naga_combined(&var.combined),
            var.sampler_name
        );
        let (from, to) = (coordinate[0], coordinate[coordinate.len() - 1]);
        self.replace(self.start(open - 1), self.end(open - 1), "texelFetch");
        self.insert(self.start(from), format!("{int_vector}(("));
        self.insert(
            self.end(to),
            format!(") * {float_vector}(textureSize({sampled}, 0))), 0"),
        );
        true
    }

    /// The last position of the statement whose header's `(` is at `open`
    /// (`for (…) body`): the body's `}` or its `;`.
    fn statement_end(&self, open: usize) -> Option<usize> {
        let close = self.matching(open)?;
        if self.t(close + 1) == "{" {
            return self.matching(close + 1);
        }
        let mut depth = 0i32;
        (close + 1..self.code.len()).find(|&q| {
            match self.t(q) {
                "(" | "{" => depth += 1,
                ")" | "}" => depth -= 1,
                _ => {}
            }
            depth <= 0 && self.t(q) == ";"
        })
    }

    /// `material.diffuse` or `lights[0].shadowMap` at `k`, where the member is
    /// a sampler split out of its struct: the sampler, the last code position
    /// of the use, and the texture global.
    fn struct_sampler_use(&mut self, k: usize) -> Option<(SamplerVar, usize, Option<String>)> {
        let name = self.t(k);
        if let Some((combined, len)) = self.sampler_arrays.get(name).cloned() {
            // `t[1]` → the pair of element 1.
            let close = (self.t(k + 1) == "[")
                .then(|| self.matching(k + 1))
                .flatten();
            let element = close.and_then(|c| self.constant_value(k + 2, c));
            let (Some(close), Some(element)) = (close, element.filter(|&e| e < len)) else {
                self.unsupported(
                    k,
                    "an array of samplers used whole or with a non-constant index",
                );
                return None;
            };
            let (texture, sampler_name) = sampler_element_names(name, element);
            let integer = combined.starts_with('i') || combined.starts_with('u');
            return Some((
                SamplerVar {
                    combined,
                    sampler_name,
                    integer,
                },
                close,
                Some(texture),
            ));
        }
        let (ty, len) = self.sampler_struct_uniforms.get(name).cloned()?;
        let mut j = k + 1;
        let mut element = None;
        if self.t(j) == "[" {
            let close = self.matching(j)?;
            element = self.constant_value(j + 1, close);
            j = close + 1;
        }
        if self.t(j) != "." {
            return None;
        }
        let mut member = self.t(j + 1).to_string();
        let mut last = j + 1;
        let members = self.struct_samplers.get(&ty)?;
        let arrayed = format!("{member}[");
        if members.iter().any(|(m, _)| m.starts_with(&arrayed)) {
            // A member array of samplers: its element, by a constant index.
            let index = (self.t(j + 2) == "[")
                .then(|| self.matching(j + 2))
                .flatten()
                .and_then(|c| Some((c, self.constant_value(j + 3, c)?)));
            let Some((close, index)) = index else {
                self.unsupported(
                    k,
                    "an array of samplers inside a struct, used whole or with a non-constant index",
                );
                return None;
            };
            member = format!("{member}[{index}]");
            last = close;
        }
        let combined = self
            .struct_samplers
            .get(&ty)?
            .iter()
            .find(|(m, _)| *m == member)?
            .1
            .clone();
        if len.is_some() && element.is_none() {
            // `lights[i].shadowMap` (GL allows it; the split globals cannot
            // be indexed): element 0's globals stand in, so naga checks the
            // types of the use. The checker typed the index.
            self.stand_in(
                k,
                "a sampler in an array of structs indexed by a non-constant",
            );
            element = Some(0);
        }
        let (texture, sampler_name) = struct_sampler_names(name, element, &member);
        let integer = combined.starts_with('i') || combined.starts_with('u');
        Some((
            SamplerVar {
                combined,
                sampler_name,
                integer,
            },
            last,
            Some(texture),
        ))
    }

    /// naga's front end declares `gl_ClipDistance` unsized, which it rejects
    /// as an output; GLSL sizes it by its redeclaration or else by the largest
    /// constant index used. naga gets a private `float _sl_ClipDistance[N]`
    /// of that size, so indexing and types are checked. Without either size
    /// (a non-constant index, no redeclaration) the driver decides.
    fn clip_distance(&mut self) {
        const NAME: &str = "gl_ClipDistance";
        let uses: Vec<usize> = (0..self.code.len())
            .filter(|&k| self.t(k) == NAME)
            .collect();
        let in_macro = self
            .toks
            .iter()
            .any(|t| t.directive && t.text(self.src) == NAME);
        if uses.is_empty() || in_macro {
            return;
        }
        let mut declared = None;
        let mut largest = None;
        let mut unknown = false;
        for &k in &uses {
            if k > 0 && self.t(k - 1) == "float" {
                // The redeclaration: `out float gl_ClipDistance[4];`.
                let start = (0..k)
                    .rev()
                    .find(|&q| matches!(self.t(q), ";" | "}" | "{"))
                    .map_or(0, |q| q + 1);
                let Some(semi) = (k..self.code.len()).find(|&q| self.t(q) == ";") else {
                    return;
                };
                let close = (self.t(k + 1) == "[")
                    .then(|| self.matching(k + 1))
                    .flatten();
                let size = close.and_then(|c| self.constant_value(k + 2, c));
                declared = Some((start, semi, size));
                continue;
            }
            let close = (self.t(k + 1) == "[")
                .then(|| self.matching(k + 1))
                .flatten();
            match close.and_then(|c| self.constant_value(k + 2, c)) {
                Some(i) => largest = largest.max(Some(i)),
                None => unknown = true,
            }
        }
        let size = match declared {
            Some((_, _, Some(n))) => n,
            None if !unknown && largest.is_some() => largest.unwrap_or(0) + 1,
            _ => return,
        };
        if size == 0 || size > 8 {
            return; // the lint reports it
        }
        let private = CLIP_DISTANCE.to_string();
        self.renames.insert(private.clone(), NAME.into());
        match declared {
            Some((start, semi, _)) => {
                self.replace_range_keep_lines(start, semi, format!("float {private}[{size}];"))
            }
            None => self.need_global(format!("float {private}[{size}];")),
        }
        for &k in &uses {
            if declared.is_none() || self.t(k - 1) != "float" {
                self.replace(self.start(k), self.end(k), private.clone());
            }
        }
        self.clip_distance_sized = true;
    }

    /// naga's parser carries one declarator's array size over to the next
    /// (`float a[3], b[3];` makes `b` a `float[3][3]`): a list with an array
    /// becomes one declaration per name, each `,` replaced by `; TYPE`.
    fn declarator_lists(&mut self) {
        let mut parens = 0i32;
        let mut k = 0;
        while k < self.code.len() {
            match self.t(k) {
                "(" => parens += 1,
                ")" => parens -= 1,
                _ => {}
            }
            let starts = k == 0 || matches!(self.t(k - 1), "{" | "}" | ";");
            if !starts || parens != 0 || self.kind(k) != Some(Kind::Ident) {
                k += 1;
                continue;
            }
            let Some(semi) = (k..self.code.len()).find(|&q| matches!(self.t(q), ";" | "{" | "}"))
            else {
                break;
            };
            if self.t(semi) != ";" {
                k += 1;
                continue;
            }
            if let Some(d) = self.parse_declaration(k, semi)
                && d.declarators.len() > 1
                && (d.type_array.is_some() || d.declarators.iter().any(|x| x.array.is_some()))
                && !d
                    .quals
                    .iter()
                    .any(|&q| matches!(self.t(q), "in" | "out" | "inout" | "attribute" | "varying"))
                && !is_sampler_type(d.ty_name.as_str())
            {
                let mut ty: Vec<&str> = d
                    .quals
                    .iter()
                    .map(|&q| self.t(q))
                    .filter(|q| !matches!(*q, "uniform" | "highp" | "mediump" | "lowp"))
                    .collect();
                ty.push(d.ty_name.as_str());
                let mut ty = ty.join(" ");
                if let Some((o, c)) = d.type_array {
                    ty.push_str(&(o..=c).map(|q| self.t(q)).collect::<String>());
                }
                for x in &d.declarators[1..] {
                    let comma = x.name - 1;
                    self.replace(self.start(comma), self.end(comma), format!("; {ty}"));
                }
            }
            k = semi + 1;
        }
    }

    /// Sampler uses in macro bodies (`#define TEX(p) texture(tex, p)`) get
    /// the rewrites code gets. An index naga cannot know before expansion
    /// (`lights[i].shadowMap` with `i` a macro parameter) takes element 0's
    /// globals: every element has the same type, which is what naga checks.
    fn macro_sampler_uses(&mut self) {
        if self.global_samplers.is_empty()
            && self.sampler_arrays.is_empty()
            && self.sampler_struct_uniforms.is_empty()
        {
            return;
        }
        let words: Vec<Token> = self
            .toks
            .iter()
            .filter(|t| t.directive && !t.is_trivia())
            .copied()
            .collect();
        let text = |i: usize| words.get(i).map_or("", |t| t.text(self.src));
        // A directive starts at a `#` first on its line, not after a `\` continuation.
        let starts_directive = |i: usize| {
            let head = &self.src[..words[i].start];
            let line_start = head.rfind('\n').map_or(0, |n| n + 1);
            head[line_start..].trim().is_empty()
                && !head[..line_start.saturating_sub(1)]
                    .trim_end_matches('\r')
                    .ends_with('\\')
        };
        let mut edits: Vec<(usize, usize, String)> = Vec::new();
        let mut i = 0;
        while i < words.len() {
            if !(text(i) == "#" && text(i + 1) == "define" && starts_directive(i)) {
                i += 1;
                continue;
            }
            let end = (i + 1..words.len())
                .find(|&j| text(j) == "#" && starts_directive(j))
                .unwrap_or(words.len());
            let mut body = i + 3;
            let mut params: Vec<&str> = Vec::new();
            if text(i + 3) == "("
                && words.get(i + 3).map(|t| t.start) == words.get(i + 2).map(|t| t.end)
            {
                while body < end && text(body) != ")" {
                    params.push(text(body));
                    body += 1;
                }
                body += 1;
            }
            let mut frames: Vec<(&str, usize)> = Vec::new();
            let mut k = body;
            while k < end {
                let t = text(k);
                match t {
                    "(" => {
                        let callee = if k > body && words[k - 1].kind == Kind::Ident {
                            text(k - 1)
                        } else {
                            ""
                        };
                        frames.push((callee, 0));
                    }
                    ")" => {
                        frames.pop();
                    }
                    "," => {
                        if let Some(f) = frames.last_mut() {
                            f.1 += 1;
                        }
                    }
                    _ => {}
                }
                if words[k].kind != Kind::Ident || text(k - 1) == "." || params.contains(&t) {
                    k += 1;
                    continue;
                }
                // `[…]` after the name, and its single constant word if any.
                let (index_end, index) = if text(k + 1) == "[" {
                    let j = token::closing_bracket(text, k + 1, end).unwrap_or(end);
                    let word = (j == k + 3).then(|| text(k + 2));
                    (Some(j), word.and_then(|w| self.constant_word(w)))
                } else {
                    (None, None)
                };
                let mut array_member_in_macro = None;
                let found = if let Some(var) = self.global_samplers.get(t) {
                    Some((var.clone(), index_end.unwrap_or(k), None))
                } else if let (Some((combined, len)), Some(close)) =
                    (self.sampler_arrays.get(t), index_end)
                {
                    if index.is_none() {
                        self.stand_ins.push(Unsupported {
                            construct: "an array of samplers indexed by a macro parameter".into(),
                            line: words[k].line,
                            column: words[k].column,
                        });
                    }
                    let element = index.filter(|e| e < len).unwrap_or(0);
                    let (texture, sampler_name) = sampler_element_names(t, element);
                    let integer = combined.starts_with('i') || combined.starts_with('u');
                    Some((
                        SamplerVar {
                            combined: combined.clone(),
                            sampler_name,
                            integer,
                        },
                        close,
                        Some(texture),
                    ))
                } else if let Some((ty, len)) = self.sampler_struct_uniforms.get(t) {
                    let dot = index_end.map_or(k + 1, |c| c + 1);
                    let member = text(dot + 1);
                    let arrayed = format!("{member}[");
                    if self.struct_samplers[ty]
                        .iter()
                        .any(|(m, _)| m.starts_with(&arrayed))
                    {
                        // A member array of samplers in a macro body: not followed here.
                        array_member_in_macro = Some((words[k].line, words[k].column));
                    }
                    let combined = self.struct_samplers[ty]
                        .iter()
                        .find(|(m, _)| m == member)
                        .map(|(_, c)| c.clone());
                    match combined {
                        Some(combined) if text(dot) == "." => {
                            if len.is_some() && index.is_none() {
                                self.stand_ins.push(Unsupported {
                                    construct: "a sampler in an array of structs indexed by a macro parameter or a non-constant".into(),
                                    line: words[k].line,
                                    column: words[k].column,
                                });
                            }
                            let element = len.map(|n| index.filter(|&e| e < n).unwrap_or(0));
                            let (texture, sampler_name) = struct_sampler_names(t, element, member);
                            let integer = combined.starts_with('i') || combined.starts_with('u');
                            Some((
                                SamplerVar {
                                    combined,
                                    sampler_name,
                                    integer,
                                },
                                dot + 1,
                                Some(texture),
                            ))
                        }
                        _ => None,
                    }
                } else {
                    None
                };
                if let Some((line, column)) = array_member_in_macro.take() {
                    self.unsupported.push(Unsupported {
                        construct: "an array of samplers inside a struct, used in a macro body"
                            .into(),
                        line,
                        column,
                    });
                }
                let Some((var, last, texture)) = found else {
                    k += 1;
                    continue;
                };
                let pair_wanted = self.takes_pair(frames.last());
                let span = (words[k].start, words[last].end);
                edits.extend(sampler_use_edits(
                    &var,
                    texture.as_deref(),
                    pair_wanted,
                    span,
                ));
                k = last + 1;
            }
            i = end;
        }
        for (start, end, text) in edits {
            if start == end {
                self.insert(start, text);
            } else {
                self.replace_keep_lines(start, end, text);
            }
        }
    }

    /// A local or parameter may take a struct's name (`float Attenuation;`
    /// after `struct Attenuation`); naga's parser reads it as the type. Such
    /// a variable and its uses in its scope become `_sl_v_NAME`.
    fn shadowed_struct_names(&mut self) {
        if self.structs.is_empty() {
            return;
        }
        let mut braces: Vec<usize> = Vec::new();
        let mut parens = 0i32;
        let mut renamed: Vec<(usize, usize)> = Vec::new();
        for k in 1..self.code.len() {
            match self.t(k) {
                "{" => braces.push(k),
                "}" => {
                    braces.pop();
                }
                "(" => parens += 1,
                ")" => parens -= 1,
                _ => {}
            }
            let name = self.t(k);
            let declares = self.structs.contains_key(name)
                && self.kind(k - 1) == Some(Kind::Ident)
                && !matches!(self.t(k - 1), "return" | "struct" | "case" | "else" | "do")
                && matches!(self.t(k + 1), ";" | "=" | "," | "[" | ")");
            if !declares || (braces.is_empty() && parens == 0) {
                continue;
            }
            // The scope: the enclosing block, or for a parameter the function body.
            let end = match braces.last() {
                Some(&open) => self.matching(open),
                None => {
                    // A prototype's parameter: to its `)`.
                    let close = (k..self.code.len()).find(|&q| self.t(q) == ")");
                    close.and_then(|c| {
                        if self.t(c + 1) == "{" {
                            self.matching(c + 1)
                        } else {
                            Some(c)
                        }
                    })
                }
            };
            let Some(end) = end else {
                continue;
            };
            renamed.push((k, end));
        }
        for (k, end) in renamed {
            let name = self.t(k);
            let new = format!("{PREFIX}v_{name}");
            self.renames.insert(new.clone(), name.to_string());
            for q in k..end {
                // Not members (`.name`), and not type uses (`name(` / `name x`), invalid here anyway.
                if self.t(q) == name
                    && self.t(q - 1) != "."
                    && self.t(q + 1) != "("
                    && self.kind(q + 1) != Some(Kind::Ident)
                {
                    self.replace(self.start(q), self.end(q), new.clone());
                }
            }
        }
    }

    /// Expression-level rewrites over every code token and macro body.
    fn expressions(&mut self) {
        let all: Vec<usize> = (0..self.toks.len())
            .filter(|&i| !self.toks[i].is_trivia())
            .collect();
        // Token index → code position, for the code tokens.
        let mut code_pos = CodePos(vec![usize::MAX; self.toks.len()]);
        for (k, &i) in self.code.iter().enumerate() {
            code_pos.0[i] = k;
        }
        for (n, &i) in all.iter().enumerate() {
            let t = self.toks[i];
            if t.kind != Kind::Ident {
                continue;
            }
            let text = t.text(self.src);
            let next = all.get(n + 1).map(|&j| self.toks[j].text(self.src));
            let lod = code_pos
                .get(&i)
                .and_then(|k| self.lod_calls.get(k))
                .copied();
            if let Some(&(modern, shadow)) = TEXTURE_RENAME_MAP.get(text) {
                let modern = lod.unwrap_or(modern);
                if next == Some("(") {
                    if shadow && !t.directive {
                        // The old shadow lookups returned vec4; texture() returns float.
                        let close = code_pos
                            .get(&all[n + 1])
                            .and_then(|&open| self.matching(open));
                        if let Some(close) = close {
                            self.replace(t.start, t.end, format!("vec4({modern}"));
                            self.insert(self.end(close), ")");
                            continue;
                        }
                    }
                    self.replace(t.start, t.end, modern);
                }
                continue;
            }
            if let Some(lod) = lod {
                self.replace(t.start, t.end, lod);
                continue;
            }
            match text {
                // naga's preprocessor has no `__FILE__` (the source string
                // number, 0 in a file of its own) and makes `__LINE__` a
                // `uint`; GLSL's are `int`s. In code, the line of the use in
                // the expanded text, as our preprocessor gives the checker
                // (the bridge keeps lines and blanks `#line`).
                "__FILE__" => {
                    self.replace(t.start, t.end, "0");
                    continue;
                }
                "__LINE__" if !t.directive => {
                    self.replace(t.start, t.end, t.line.to_string());
                    continue;
                }
                "gl_VertexID" => self.replace(t.start, t.end, "int(gl_VertexIndex)"),
                "gl_InstanceID" => self.replace(t.start, t.end, "int(gl_InstanceIndex)"),
                // naga's is a uint.
                "gl_PrimitiveID" if self.stage == Stage::Fragment => {
                    self.replace(t.start, t.end, "int(gl_PrimitiveID)");
                    continue;
                }
                "gl_FragColor" => {
                    self.replace(t.start, t.end, format!("{PREFIX}FragColor"));
                    self.renames
                        .insert(format!("{PREFIX}FragColor"), "gl_FragColor".into());
                    self.need_global(format!("vec4 {PREFIX}FragColor;"));
                }
                // naga has no depth range: a private struct of its type, so
                // that its fields read and type as GL's (their values are
                // the application's, not naga's business).
                "gl_DepthRange" => {
                    let (ty, var) = (format!("{DEPTH_RANGE}Parameters"), DEPTH_RANGE.to_string());
                    self.replace(t.start, t.end, var.clone());
                    self.renames.insert(var.clone(), "gl_DepthRange".into());
                    self.renames
                        .insert(ty.clone(), "gl_DepthRangeParameters".into());
                    self.need_global(format!(
                        "struct {ty} {{ float near; float far; float diff; }}; {ty} {var};"
                    ));
                    continue;
                }
                "gl_FragData" => {
                    self.replace(t.start, t.end, format!("{PREFIX}FragData"));
                    self.renames
                        .insert(format!("{PREFIX}FragData"), "gl_FragData".into());
                    self.need_global(format!("vec4 {PREFIX}FragData[8];"));
                }
                "gl_ClipDistance" if !t.directive && !self.clip_distance_sized => {
                    // naga's GLSL front end declares it unsized (invalid as an
                    // output) and takes a redeclaration for a user output.
                    if let Some(&k) = code_pos.get(&i) {
                        self.unsupported(k, "`gl_ClipDistance` (naga cannot size it)");
                    }
                }
                _ => {}
            }
            if let Some(&(_, value)) = GL_MAX_CONSTANTS
                .iter()
                .find(|c| text.starts_with("gl_Max") && c.0 == text)
            {
                self.replace(t.start, t.end, value.to_string());
                continue;
            }
            if !t.directive {
                if UNMODELLED_FUNCTIONS.contains(&text)
                    && next == Some("(")
                    && let Some(&k) = code_pos.get(&i)
                {
                    self.unsupported(k, format!("the built-in `{text}()`"));
                }
                // naga has gl_PointCoord for fragment shaders, the only stage with it.
                let point_coord = text == "gl_PointCoord" && self.stage == Stage::Fragment;
                if text.starts_with("gl_")
                    && UNMODELLED_BUILTINS.contains(&text)
                    && !point_coord
                    && let Some(&k) = code_pos.get(&i)
                {
                    self.unsupported(k, format!("the built-in `{text}`"));
                }
                if text.starts_with("gl_Max") {
                    continue;
                }
                // `T[](…)` and `T name[] = T[](…)`: naga needs the size.
                let Some(&k) = code_pos.get(&i) else {
                    continue;
                };
                if self.t(k + 1) == "["
                    && self.t(k + 2) == "]"
                    && self.t(k + 3) == "("
                    && let Some(close) = self.matching(k + 3)
                {
                    let count = self.split_params(k + 4, close).len();
                    self.insert(self.end(k + 1), count.to_string());
                    // A declarator `name[] = T[](…)` just before gets the same size.
                    if k >= 4
                        && self.t(k - 1) == "="
                        && self.t(k - 2) == "]"
                        && self.t(k - 3) == "["
                    {
                        self.insert(self.end(k - 3), count.to_string());
                    }
                } else if k >= 4
                    && self.t(k + 1) == "["
                    && self.t(k + 2) != "]"
                    && self.t(k - 1) == "="
                    && self.t(k - 2) == "]"
                    && self.t(k - 3) == "["
                    && let Some(close) = self.matching(k + 1)
                    && self.t(close + 1) == "("
                {
                    // `name[] = T[3](…)`: naga sizes no declarator from its initialiser.
                    let size: Vec<&str> = (k + 2..close).map(|q| self.t(q)).collect();
                    self.insert(self.end(k - 3), size.join(" "));
                }
            }
        }
    }

    /// How a user name reads in naga's input: renamed if 450 reserves it
    /// (see [`Self::reserved_words`]), for text that replaces its declaration.
    fn spelling(&self, name: &str) -> String {
        match RESERVED_MAP.get(name) {
            Some(&since) if self.user_version() < since => format!("{PREFIX}kw_{name}"),
            _ => name.to_string(),
        }
    }

    fn need_global(&mut self, decl: String) {
        if !self.globals_needed.contains(&decl) {
            self.globals_needed.push(decl);
        }
    }

    /// Renames identifiers the user may use but 450 reserves.
    fn reserved_words(&mut self) {
        let version = self.user_version();
        for i in 0..self.toks.len() {
            let t = self.toks[i];
            if t.kind != Kind::Ident {
                continue;
            }
            let text = t.text(self.src);
            let Some(&since) = RESERVED_MAP.get(text) else {
                continue;
            };
            if version >= since {
                continue;
            }
            // Texture function names followed by '(' were rewritten already.
            if TEXTURE_RENAME_MAP.contains_key(text) {
                let next = self.toks[i + 1..].iter().find(|t| !t.is_trivia());
                if next.is_some_and(|n| n.text(self.src) == "(") {
                    continue;
                }
            }
            let renamed = format!("{PREFIX}kw_{text}");
            self.renames.insert(renamed.clone(), text.to_string());
            self.replace(t.start, t.end, renamed);
        }
    }

    /// Puts the private globals the rewrites need before the first global declaration
    /// that is outside any preprocessor conditional.
    fn place_globals(&mut self) {
        if self.globals_needed.is_empty() {
            return;
        }
        let mut depth = 0i32;
        let mut target = None;
        let mut i = 0;
        while i < self.toks.len() {
            let t = self.toks[i];
            if t.directive && t.text(self.src) == "#" {
                let word = self.toks[i + 1..]
                    .iter()
                    .find(|t| !t.is_trivia())
                    .map(|t| t.text(self.src))
                    .unwrap_or("");
                match word {
                    "if" | "ifdef" | "ifndef" => depth += 1,
                    "endif" => depth -= 1,
                    _ => {}
                }
            } else if !t.directive && !t.is_trivia() && depth == 0 {
                target = Some(t.start);
                break;
            }
            i += 1;
        }
        let text = self.globals_needed.join(" ") + " ";
        match target {
            Some(offset) => self.edits.push(Edit {
                start: offset,
                end: offset,
                text,
                early: true,
            }),
            None => {
                if let Some(last) = self.code.last().copied() {
                    self.insert(self.toks[last].end, format!(" {text}"));
                }
            }
        }
    }
}

/// Token index → code position (`usize::MAX` for trivia and directives).
struct CodePos(Vec<usize>);

impl CodePos {
    fn get(&self, token: &usize) -> Option<&usize> {
        self.0.get(*token).filter(|&&k| k != usize::MAX)
    }
}

/// The syntax tree's tokens and where each is in the code stream.
struct TreeReader<'p, 't> {
    pp: &'p [PpToken<'t>],
    code_of: Vec<Option<usize>>,
}

impl TreeReader<'_, '_> {
    /// The code position of tree token `t`; `None` when a macro made it.
    fn at(&self, t: Tok) -> Option<usize> {
        self.code_of.get(t as usize).copied().flatten()
    }

    fn text(&self, t: Tok) -> &str {
        self.pp.get(t as usize).map_or("", |t| t.text.as_ref())
    }

    /// A declaration's tokens as code positions (one array size per type
    /// and declarator, as naga reads them); `None` for a struct
    /// definition, or where a macro made a token the bridge would edit.
    fn decl(&self, d: &syntax::Declaration) -> Option<Decl> {
        let (ty, ty_name) = match &d.ty.kind {
            TypeKind::Named(name) => (self.at(d.ty.span.lo)?, name.to_string()),
            TypeKind::Unknown(name, at) => (self.at(*at)?, name.to_string()),
            // `uniform struct S { … } s;`: the struct's variables.
            TypeKind::Struct(def) if !d.declarators.is_empty() => {
                let at = self.at(def.span.lo)?;
                (at, struct_name(def.name.map(|n| n.0), at))
            }
            TypeKind::Struct(_) => return None,
        };
        let last = d.span.hi.checked_sub(1)?;
        let semi = match (self.text(last), self.text(d.span.hi)) {
            (";", _) => last,
            (_, ";") => d.span.hi,
            _ => return None,
        };
        let layout = match d.qualifiers.layout_spans.last() {
            Some(l) => Some((self.at(l.lo)?, self.at(l.hi - 1)?)),
            None => None,
        };
        let quals = d
            .qualifiers
            .words
            .iter()
            .map(|&(_, at)| self.at(at))
            .collect::<Option<Vec<_>>>()?;
        let mut declarators = Vec::new();
        for (n, x) in d.declarators.iter().enumerate() {
            // The initialiser from its `=` to the token before the next
            // declarator's `,` (or the `;`).
            let init = match &x.init {
                None => None,
                Some(_) => {
                    let eq = x.array.last().map_or(x.at + 1, |a| a.span.hi);
                    let end = d.declarators.get(n + 1).map_or(semi, |next| next.at - 1);
                    Some((self.at(eq)?, self.at(end.checked_sub(1)?)?))
                }
            };
            declarators.push(Declarator {
                name: self.at(x.at)?,
                array: self.one_array(&x.array)?,
                init,
            });
        }
        Some(Decl {
            from: self.at(d.span.lo)?,
            to: self.at(semi)?,
            layout,
            quals,
            ty,
            ty_name,
            type_array: self.one_array(&d.ty.array)?,
            declarators,
        })
    }

    /// The `[`…`]` of a single array size; `None` for more than one.
    fn one_array(&self, sizes: &[syntax::ArraySize]) -> Option<Option<(usize, usize)>> {
        match sizes {
            [] => Some(None),
            [a] => Some(Some((self.at(a.span.lo)?, self.at(a.span.hi - 1)?))),
            _ => None,
        }
    }
}

/// What [`Bridge::read_tree`] gathers.
#[derive(Default)]
struct Found {
    items: Vec<Item>,
    decls: HashMap<usize, Decl>,
    sizes: HashMap<usize, u32>,
    structs: HashMap<String, (usize, usize)>,
    /// `const int`/`const uint` values so far, for later sizes.
    consts: HashMap<String, u64>,
    /// The `struct` of each unnamed struct, and the name it gets.
    unnamed_structs: Vec<(usize, String)>,
    /// Declared array lengths by name, for `length()` in later sizes.
    lengths: HashMap<String, u64>,
    /// Sizes to write as their value: code range of the expression, value.
    written_sizes: Vec<(usize, usize, u32)>,
    declarators: HashSet<usize>,
}

#[derive(Debug, Clone, Copy)]
enum Item {
    Declaration {
        from: usize,
        to: usize,
    },
    /// A struct or interface block, `from` its first token, `{` at `open`.
    Block {
        from: usize,
        open: usize,
        close: usize,
    },
    Function {
        open_paren: usize,
        close_paren: usize,
        body: (usize, usize),
    },
}

#[derive(Debug, Clone)]
struct Decl {
    from: usize,
    to: usize,
    layout: Option<(usize, usize)>,
    quals: Vec<usize>,
    /// The type's token (a struct specifier's `struct`) and its name (the
    /// bridge's for an unnamed struct).
    ty: usize,
    ty_name: String,
    type_array: Option<(usize, usize)>,
    declarators: Vec<Declarator>,
}

#[derive(Debug, Clone)]
struct Declarator {
    name: usize,
    array: Option<(usize, usize)>,
    init: Option<(usize, usize)>,
}

/// A struct's name: its own, or for an unnamed one (`uniform struct { … } m;`,
/// which naga cannot read) the bridge's, from the code position of `struct`.
fn struct_name(name: Option<&str>, at: usize) -> String {
    match name {
        Some(n) => n.to_string(),
        None => format!("{PREFIX}struct_{at}"),
    }
}

/// FNV-1a: a hash that is the same in every build, for block locations.
fn fnv1a(s: &str) -> u32 {
    s.bytes().fold(0x811c_9dc5u32, |h, b| {
        (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
    })
}

/// The texture and sampler globals of element `e` of a sampler array.
fn sampler_element_names(array: &str, e: u32) -> (String, String) {
    (
        format!("{PREFIX}{array}_{e}"),
        format!("{PREFIX}s_{array}_{e}"),
    )
}

/// How a use of a split sampler spanning the bytes `start..stop` reads in
/// naga's input, as `(start, end, text)` edits: a split struct member or
/// array element (`texture`) is replaced whole, a plain name is wrapped;
/// a user function taking the pair (`pair_wanted`) gets both, unwrapped.
fn sampler_use_edits(
    var: &SamplerVar,
    texture: Option<&str>,
    pair_wanted: bool,
    (start, stop): (usize, usize),
) -> Vec<(usize, usize, String)> {
    let combined = naga_combined(&var.combined);
    let sampler = &var.sampler_name;
    match texture {
        Some(t) if pair_wanted => vec![(start, stop, format!("{t}, {sampler}"))],
        Some(t) => vec![(start, stop, format!("{combined}({t}, {sampler})"))],
        None if pair_wanted => vec![(stop, stop, format!(", {sampler}"))],
        None => vec![
            (start, start, format!("{combined}(")),
            (stop, stop, format!(", {sampler})")),
        ],
    }
}

/// The texture and sampler globals of a struct uniform's sampler member.
fn struct_sampler_names(uniform: &str, element: Option<u32>, member: &str) -> (String, String) {
    // `maps[1]`, an element of a member array, is `maps_1`.
    let member = member.replace('[', "_").replace(']', "");
    let flat = match element {
        Some(e) => format!("{uniform}_{e}_{member}"),
        None => format!("{uniform}_{member}"),
    };
    (format!("{PREFIX}{flat}"), format!("{PREFIX}s_{flat}"))
}

/// An integer literal that fits a `u32` (sizes, locations, bindings).
fn parse_int(s: &str) -> Option<u32> {
    super::syntax::parse_int(s).and_then(|v| u32::try_from(v).ok())
}

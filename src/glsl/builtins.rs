//! The built-in functions of GLSL 1.30–3.30 with their overloads, as the
//! specification's tables write them (`genType`, `gsampler2D`, …), for the
//! typed checker.
//!
//! A function the table lists is checked against every overload; one it only
//! names ([`is_known_name`]: later versions, extensions) is accepted untyped,
//! so a valid shader is never rejected for a built-in we did not model.

use naga::FastHashMap as HashMap;
use std::sync::LazyLock;

use super::check::{Scalar, Ty};

#[derive(Debug)]
pub struct Overload {
    pub params: Vec<&'static str>,
    pub ret: &'static str,
    /// The last parameter may be left out (`bias` of `texture`).
    pub optional_last: bool,
}

#[derive(Debug)]
pub struct Builtin {
    pub overloads: Vec<Overload>,
}

/// `name: ret(params) ret(params) …`; a `?` after the last parameter makes it optional.
const TABLE: &str = "
radians degrees sin cos tan asin acos sinh cosh tanh asinh acosh atanh exp log exp2 log2 sqrt inversesqrt floor trunc round roundEven ceil fract normalize dFdx dFdy fwidth: genType(genType)
atan: genType(genType,genType) genType(genType)
pow: genType(genType,genType)
abs sign: genType(genType) genIType(genIType)
mod: genType(genType,float) genType(genType,genType)
min max: genType(genType,genType) genType(genType,float) genIType(genIType,genIType) genIType(genIType,int) genUType(genUType,genUType) genUType(genUType,uint)
clamp: genType(genType,genType,genType) genType(genType,float,float) genIType(genIType,genIType,genIType) genIType(genIType,int,int) genUType(genUType,genUType,genUType) genUType(genUType,uint,uint)
mix: genType(genType,genType,genType) genType(genType,genType,float) genType(genType,genType,genBType)
step: genType(genType,genType) genType(float,genType)
smoothstep: genType(genType,genType,genType) genType(float,float,genType)
isnan isinf: genBType(genType)
floatBitsToInt: genIType(genType)
floatBitsToUint: genUType(genType)
intBitsToFloat: genType(genIType)
uintBitsToFloat: genType(genUType)
length: float(genType)
distance dot: float(genType,genType)
cross: vec3(vec3,vec3)
faceforward: genType(genType,genType,genType)
reflect: genType(genType,genType)
refract: genType(genType,genType,float)
matrixCompMult: mat(mat,mat)
outerProduct: ?(vec,vec)
transpose: matT(mat)
determinant: float(sqmat)
inverse: mat(sqmat)
lessThan lessThanEqual greaterThan greaterThanEqual: bvec(vec,vec) bvec(ivec,ivec) bvec(uvec,uvec)
equal notEqual: bvec(vec,vec) bvec(ivec,ivec) bvec(uvec,uvec) bvec(bvec,bvec)
any all: bool(bvec)
not: bvec(bvec)
texture: gvec4(gsampler1D,float,float?) gvec4(gsampler2D,vec2,float?) gvec4(gsampler3D,vec3,float?) gvec4(gsamplerCube,vec3,float?) float(sampler1DShadow,vec3,float?) float(sampler2DShadow,vec3,float?) float(samplerCubeShadow,vec4,float?) gvec4(gsampler1DArray,vec2,float?) gvec4(gsampler2DArray,vec3,float?) float(sampler1DArrayShadow,vec3,float?) float(sampler2DArrayShadow,vec4) gvec4(gsampler2DRect,vec2) float(sampler2DRectShadow,vec3)
textureLod: gvec4(gsampler1D,float,float) gvec4(gsampler2D,vec2,float) gvec4(gsampler3D,vec3,float) gvec4(gsamplerCube,vec3,float) float(sampler1DShadow,vec3,float) float(sampler2DShadow,vec3,float) gvec4(gsampler1DArray,vec2,float) gvec4(gsampler2DArray,vec3,float) float(sampler1DArrayShadow,vec3,float)
textureProj: gvec4(gsampler1D,vec2,float?) gvec4(gsampler1D,vec4,float?) gvec4(gsampler2D,vec3,float?) gvec4(gsampler2D,vec4,float?) gvec4(gsampler3D,vec4,float?) float(sampler1DShadow,vec4,float?) float(sampler2DShadow,vec4,float?) gvec4(gsampler2DRect,vec3) gvec4(gsampler2DRect,vec4) float(sampler2DRectShadow,vec4)
texelFetch: gvec4(gsampler1D,int,int) gvec4(gsampler2D,ivec2,int) gvec4(gsampler3D,ivec3,int) gvec4(gsampler2DRect,ivec2) gvec4(gsampler1DArray,ivec2,int) gvec4(gsampler2DArray,ivec3,int) gvec4(gsamplerBuffer,int) gvec4(gsampler2DMS,ivec2,int) gvec4(gsampler2DMSArray,ivec3,int)
textureSize: int(gsampler1D,int) ivec2(gsampler2D,int) ivec3(gsampler3D,int) ivec2(gsamplerCube,int) int(sampler1DShadow,int) ivec2(sampler2DShadow,int) ivec2(samplerCubeShadow,int) ivec2(gsampler1DArray,int) ivec3(gsampler2DArray,int) ivec2(sampler1DArrayShadow,int) ivec3(sampler2DArrayShadow,int) ivec2(gsampler2DRect) ivec2(sampler2DRectShadow) int(gsamplerBuffer) ivec2(gsampler2DMS) ivec3(gsampler2DMSArray)
textureOffset: gvec4(gsampler1D,float,int,float?) gvec4(gsampler2D,vec2,ivec2,float?) gvec4(gsampler3D,vec3,ivec3,float?) gvec4(gsampler2DRect,vec2,ivec2) float(sampler2DRectShadow,vec3,ivec2) float(sampler1DShadow,vec3,int,float?) float(sampler2DShadow,vec3,ivec2,float?) gvec4(gsampler1DArray,vec2,int,float?) gvec4(gsampler2DArray,vec3,ivec2,float?) float(sampler1DArrayShadow,vec3,int,float?)
texelFetchOffset: gvec4(gsampler1D,int,int,int) gvec4(gsampler2D,ivec2,int,ivec2) gvec4(gsampler3D,ivec3,int,ivec3) gvec4(gsampler2DRect,ivec2,ivec2) gvec4(gsampler1DArray,ivec2,int,int) gvec4(gsampler2DArray,ivec3,int,ivec2)
textureLodOffset: gvec4(gsampler1D,float,float,int) gvec4(gsampler2D,vec2,float,ivec2) gvec4(gsampler3D,vec3,float,ivec3) float(sampler1DShadow,vec3,float,int) float(sampler2DShadow,vec3,float,ivec2) gvec4(gsampler1DArray,vec2,float,int) gvec4(gsampler2DArray,vec3,float,ivec2) float(sampler1DArrayShadow,vec3,float,int)
textureGrad: gvec4(gsampler1D,float,float,float) gvec4(gsampler2D,vec2,vec2,vec2) gvec4(gsampler3D,vec3,vec3,vec3) gvec4(gsamplerCube,vec3,vec3,vec3) gvec4(gsampler2DRect,vec2,vec2,vec2) float(sampler2DRectShadow,vec3,vec2,vec2) float(sampler1DShadow,vec3,float,float) float(sampler2DShadow,vec3,vec2,vec2) float(samplerCubeShadow,vec4,vec3,vec3) gvec4(gsampler1DArray,vec2,float,float) gvec4(gsampler2DArray,vec3,vec2,vec2) float(sampler1DArrayShadow,vec3,float,float) float(sampler2DArrayShadow,vec4,vec2,vec2)
textureProjLod: gvec4(gsampler1D,vec2,float) gvec4(gsampler1D,vec4,float) gvec4(gsampler2D,vec3,float) gvec4(gsampler2D,vec4,float) gvec4(gsampler3D,vec4,float) float(sampler1DShadow,vec4,float) float(sampler2DShadow,vec4,float)
texture1D: vec4(sampler1D,float,float?)
texture2D: vec4(sampler2D,vec2,float?)
texture3D: vec4(sampler3D,vec3,float?)
textureCube: vec4(samplerCube,vec3,float?)
texture2DLod: vec4(sampler2D,vec2,float)
textureCubeLod: vec4(samplerCube,vec3,float)
texture2DProj: vec4(sampler2D,vec3,float?) vec4(sampler2D,vec4,float?)
shadow2D: vec4(sampler2DShadow,vec3,float?)
shadow1D: vec4(sampler1DShadow,vec3,float?)
";

/// Built-ins of any GLSL version or common extension that the table does
/// not type: accepted as they are.
const KNOWN: &[&str] = &[
    "modf",
    "frexp",
    "ldexp",
    "fma",
    "packUnorm2x16",
    "packSnorm2x16",
    "packUnorm4x8",
    "packSnorm4x8",
    "unpackUnorm2x16",
    "unpackSnorm2x16",
    "unpackUnorm4x8",
    "unpackSnorm4x8",
    "packHalf2x16",
    "unpackHalf2x16",
    "packDouble2x32",
    "unpackDouble2x32",
    "uaddCarry",
    "usubBorrow",
    "umulExtended",
    "imulExtended",
    "bitfieldExtract",
    "bitfieldInsert",
    "bitfieldReverse",
    "bitCount",
    "findLSB",
    "findMSB",
    "textureProjOffset",
    "textureProjLodOffset",
    "textureGradOffset",
    "textureProjGrad",
    "textureProjGradOffset",
    "textureGather",
    "textureGatherOffset",
    "textureGatherOffsets",
    "textureQueryLod",
    "textureQueryLevels",
    "textureSamples",
    "texture1DLod",
    "texture1DProj",
    "texture1DProjLod",
    "texture2DProjLod",
    "texture3DLod",
    "texture3DProj",
    "texture3DProjLod",
    "shadow1DLod",
    "shadow2DLod",
    "shadow1DProj",
    "shadow2DProj",
    "shadow1DProjLod",
    "shadow2DProjLod",
    "texture2DRect",
    "texture2DRectProj",
    "shadow2DRect",
    "shadow2DRectProj",
    "texture2DGradARB",
    "texture2DLodEXT",
    "noise1",
    "noise2",
    "noise3",
    "noise4",
    "ftransform",
    "interpolateAtCentroid",
    "interpolateAtSample",
    "interpolateAtOffset",
    "EmitVertex",
    "EndPrimitive",
    "EmitStreamVertex",
    "EndStreamPrimitive",
    "barrier",
    "memoryBarrier",
    "groupMemoryBarrier",
    "imageLoad",
    "imageStore",
    "imageSize",
    "imageAtomicAdd",
    "atomicAdd",
    "atomicCounter",
    "atomicCounterIncrement",
    "atomicCounterDecrement",
    "dFdxFine",
    "dFdyFine",
    "dFdxCoarse",
    "dFdyCoarse",
    "fwidthFine",
    "fwidthCoarse",
];

static BUILTINS: LazyLock<HashMap<&'static str, Builtin>> = LazyLock::new(|| {
    let mut map = HashMap::default();
    for line in TABLE.lines().filter(|l| !l.trim().is_empty()) {
        let Some((names, sigs)) = line.split_once(':') else {
            continue;
        };
        let overloads = || {
            sigs.split_whitespace()
                .filter_map(|sig| {
                    let (ret, params) = sig.split_once('(')?;
                    let params = params.strip_suffix(')')?;
                    let optional_last = params.ends_with('?');
                    let params = params
                        .trim_end_matches('?')
                        .split(',')
                        .filter(|p| !p.is_empty())
                        .collect();
                    Some(Overload {
                        params,
                        ret,
                        optional_last,
                    })
                })
                .collect::<Vec<_>>()
        };
        for name in names.split_whitespace() {
            map.insert(
                name,
                Builtin {
                    overloads: overloads(),
                },
            );
        }
    }
    map
});

pub fn lookup(name: &str) -> Option<&'static Builtin> {
    BUILTINS.get(name)
}

/// Built-in functions of later GLSL versions (among [`KNOWN`]) that naga
/// knows, so that it would accept them in a 3.30 shader: name, the version
/// that brought them, and the extension that brings them earlier.
const LATER_FUNCTIONS: &[(&str, u32, &str)] = &[
    ("packUnorm2x16", 400, "GL_ARB_shading_language_packing"),
    ("unpackUnorm2x16", 400, "GL_ARB_shading_language_packing"),
    ("packUnorm4x8", 400, "GL_ARB_shading_language_packing"),
    ("unpackUnorm4x8", 400, "GL_ARB_shading_language_packing"),
    ("packSnorm4x8", 400, "GL_ARB_shading_language_packing"),
    ("unpackSnorm4x8", 400, "GL_ARB_shading_language_packing"),
    ("packSnorm2x16", 420, "GL_ARB_shading_language_packing"),
    ("unpackSnorm2x16", 420, "GL_ARB_shading_language_packing"),
    ("packHalf2x16", 420, "GL_ARB_shading_language_packing"),
    ("unpackHalf2x16", 420, "GL_ARB_shading_language_packing"),
    ("fma", 400, "GL_ARB_gpu_shader5"),
    ("bitfieldExtract", 400, "GL_ARB_gpu_shader5"),
    ("bitfieldInsert", 400, "GL_ARB_gpu_shader5"),
    ("bitfieldReverse", 400, "GL_ARB_gpu_shader5"),
    ("bitCount", 400, "GL_ARB_gpu_shader5"),
    ("findLSB", 400, "GL_ARB_gpu_shader5"),
    ("findMSB", 400, "GL_ARB_gpu_shader5"),
    ("uaddCarry", 400, "GL_ARB_gpu_shader5"),
    ("usubBorrow", 400, "GL_ARB_gpu_shader5"),
    ("umulExtended", 400, "GL_ARB_gpu_shader5"),
    ("imulExtended", 400, "GL_ARB_gpu_shader5"),
    ("textureGather", 400, "GL_ARB_texture_gather"),
    ("textureGatherOffset", 400, "GL_ARB_texture_gather"),
    ("textureGatherOffsets", 400, "GL_ARB_gpu_shader5"),
    ("textureQueryLod", 400, "GL_ARB_texture_query_lod"),
    ("textureQueryLevels", 430, "GL_ARB_texture_query_levels"),
    ("textureSamples", 450, "GL_ARB_shader_texture_image_samples"),
];

/// The version that brought the built-in function `name`, and the extension
/// that brings it earlier, when it is one of GLSL 4.x's that naga knows (the
/// lint reports it before then; an enabled extension we do not model leaves
/// the shader to the driver, with that error as a note).
pub fn introduced(name: &str) -> Option<(u32, &'static str)> {
    LATER_FUNCTIONS
        .iter()
        .find(|f| f.0 == name)
        .map(|&(_, since, extension)| (since, extension))
}

/// Whether `name` is a built-in function of some GLSL version or extension.
pub fn is_known_name(name: &str) -> bool {
    KNOWN.contains(&name) || BUILTINS.contains_key(name)
}

/// Every built-in name, for suggestions.
pub fn names() -> impl Iterator<Item = &'static str> {
    BUILTINS.keys().copied().chain(KNOWN.iter().copied())
}

/// The return type of the overload of `b` that takes `types`: one that
/// takes them as they are wins over one that needs int→float (`abs(int)`
/// is an int).
pub fn resolve<'t>(b: &Builtin, types: &[Ty<'t>]) -> Option<Ty<'t>> {
    [false, true].into_iter().find_map(|convert| {
        b.overloads
            .iter()
            .find_map(|o| resolve_with(o, types, convert))
    })
}

fn resolve_with<'t>(o: &Overload, types: &[Ty<'t>], convert: bool) -> Option<Ty<'t>> {
    let n = o.params.len();
    if types.len() != n && !(o.optional_last && types.len() + 1 == n) {
        return None;
    }
    let mut gen_size: Option<u8> = None;
    let mut vec: Option<u8> = None;
    let mut mat: Option<(u8, u8)> = None;
    let mut g: Option<Scalar> = None;
    let fits = |want: Scalar, have: Scalar| {
        want == have
            || convert && want == Scalar::Float && matches!(have, Scalar::Int | Scalar::Uint)
    };
    for (p, t) in o.params.iter().zip(types) {
        let gen_kind = match *p {
            "genType" => Some(Scalar::Float),
            "genIType" => Some(Scalar::Int),
            "genUType" => Some(Scalar::Uint),
            "genBType" => Some(Scalar::Bool),
            _ => None,
        };
        let vec_kind = match *p {
            "vec" => Some(Scalar::Float),
            "ivec" => Some(Scalar::Int),
            "uvec" => Some(Scalar::Uint),
            "bvec" => Some(Scalar::Bool),
            _ => None,
        };
        if let Some(want) = gen_kind {
            let (s, size) = match t {
                Ty::Scalar(s) => (*s, 1),
                Ty::Vector(s, k) => (*s, *k),
                _ => return None,
            };
            if !fits(want, s) || gen_size.is_some_and(|gsize| gsize != size) {
                return None;
            }
            gen_size = Some(size);
        } else if let Some(want) = vec_kind {
            let Ty::Vector(s, size) = t else {
                return None;
            };
            if !fits(want, *s) || vec.is_some_and(|v| v != *size) {
                return None;
            }
            vec = Some(*size);
        } else if *p == "mat" || *p == "sqmat" {
            let Ty::Matrix(c, r) = t else {
                return None;
            };
            if *p == "sqmat" && c != r || mat.is_some_and(|m| m != (*c, *r)) {
                return None;
            }
            mat = Some((*c, *r));
        } else if let Some(rest) = p.strip_prefix("gsampler") {
            let Ty::Sampler(name) = t else {
                return None;
            };
            let (prefix, kind) = match name.as_bytes().first() {
                Some(b'i') => (&name[1..], Scalar::Int),
                Some(b'u') => (&name[1..], Scalar::Uint),
                _ => (*name, Scalar::Float),
            };
            if prefix.strip_prefix("sampler") != Some(rest) {
                return None;
            }
            g = Some(kind);
        } else {
            let want = Ty::builtin(p)?;
            let ok = *t == want
                || convert
                    && match (t, &want) {
                        (Ty::Scalar(a), Ty::Scalar(b)) => fits(*b, *a),
                        (Ty::Vector(a, k), Ty::Vector(b, m)) => k == m && fits(*b, *a),
                        _ => false,
                    };
            if !ok {
                return None;
            }
        }
    }
    let sized = |s: Scalar, size: Option<u8>| match size {
        Some(1) | None => Ty::Scalar(s),
        Some(k) => Ty::Vector(s, k),
    };
    Some(match o.ret {
        "genType" => sized(Scalar::Float, gen_size),
        "genIType" => sized(Scalar::Int, gen_size),
        "genUType" => sized(Scalar::Uint, gen_size),
        "genBType" => sized(Scalar::Bool, gen_size),
        "bvec" => Ty::Vector(Scalar::Bool, vec.unwrap_or(4)),
        "mat" => mat.map_or(Ty::Unknown, |(c, r)| Ty::Matrix(c, r)),
        "matT" => mat.map_or(Ty::Unknown, |(c, r)| Ty::Matrix(r, c)),
        "gvec4" => Ty::Vector(g.unwrap_or(Scalar::Float), 4),
        "?" => Ty::Unknown,
        other => Ty::builtin(other).unwrap_or(Ty::Unknown),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn later_functions_are_known_names() {
        for (name, since, _) in LATER_FUNCTIONS {
            assert!(KNOWN.contains(name), "{name} is not in KNOWN");
            assert!(*since > 330, "{name}");
        }
    }

    fn call(name: &str, args: &[&'static str]) -> Option<String> {
        let types: Vec<Ty> = args.iter().map(|a| Ty::builtin(a).unwrap()).collect();
        resolve(lookup(name)?, &types).map(|t| t.to_string())
    }

    #[test]
    fn overloads_resolve_like_the_spec() {
        assert_eq!(call("pow", &["vec3", "vec3"]).as_deref(), Some("vec3"));
        assert_eq!(call("pow", &["float"]), None);
        assert_eq!(call("abs", &["int"]).as_deref(), Some("int"));
        assert_eq!(
            call("mix", &["vec3", "vec3", "float"]).as_deref(),
            Some("vec3")
        );
        assert_eq!(
            call("clamp", &["vec2", "float", "float"]).as_deref(),
            Some("vec2")
        );
        assert_eq!(call("dot", &["vec3", "vec2"]), None);
        assert_eq!(
            call("texture", &["sampler2D", "vec2"]).as_deref(),
            Some("vec4")
        );
        assert_eq!(
            call("texture", &["usampler2D", "vec2"]).as_deref(),
            Some("uvec4")
        );
        assert_eq!(
            call("texture", &["sampler2DShadow", "vec3"]).as_deref(),
            Some("float")
        );
        assert_eq!(call("texture", &["sampler2D", "vec3"]), None);
        assert_eq!(
            call("textureSize", &["sampler2D", "int"]).as_deref(),
            Some("ivec2")
        );
        assert_eq!(call("transpose", &["mat2x3"]).as_deref(), Some("mat3x2"));
        assert_eq!(call("max", &["float", "int"]).as_deref(), Some("float"));
        assert_eq!(
            call("lessThan", &["vec3", "vec3"]).as_deref(),
            Some("bvec3")
        );
    }
}

//! The vertex stage a geometry shader expects, for checking one on its own.
//!
//! GL links no program with a geometry stage and no vertex stage, and Mesa
//! checks much of a geometry shader only at link time, so the driver judges
//! a lone geometry shader linked behind a vertex shader made for it. That
//! vertex shader must write what the geometry shader reads: an input block
//! (`in VS_OUT { vec3 color; } gs_in[];`) with no matching output block is a
//! link error, though the shader itself is valid. So the vertex shader is
//! made from the geometry shader's own inputs: each `in` declaration and
//! block becomes an `out` one, without the per-vertex array.

use super::bridge;
use super::preprocess;
use super::syntax::{self, External, Qualifiers, Span, Tok, TypeKind};
use super::token;

/// A vertex shader that declares, as outputs, every input of the geometry
/// shader `src` (with the structs they use), and writes `gl_Position`.
pub fn feeding_vertex_shader(src: &str) -> String {
    let tokens = token::tokenize(src);
    let version = bridge::find_version(src, &tokens);
    let predefined = bridge::predefined_macros(version);
    let pp = preprocess::preprocess_or_verbatim(src, &tokens, &predefined);
    let parsed = syntax::parse_recovering(&pp);
    let mut out = match version {
        Some(v) if v.compatibility => format!("#version {} compatibility\n", v.number),
        // Geometry shaders came with 1.50; an older `#version` needs an
        // extension the vertex stage does not.
        Some(v) if v.number >= 150 => format!("#version {}\n", v.number),
        _ => "#version 150\n".to_string(),
    };
    let text = |span: Span, skip: &[Span], swap: Option<Tok>| {
        let mut words = Vec::new();
        for t in span.lo..span.hi {
            if skip.iter().any(|s| s.lo <= t && t < s.hi) {
                continue;
            }
            let word = pp[t as usize].text.as_ref();
            words.push(if Some(t) == swap { "out" } else { word });
        }
        words.join(" ")
    };
    for item in &parsed.unit.items {
        match item {
            External::Declaration(d) => {
                if let TypeKind::Struct(def) = &d.ty.kind {
                    // An input of a struct defined in place is no valid
                    // input; the definition alone is kept.
                    out.push_str(&text(def.span, &[], None));
                    out.push_str(";\n");
                    continue;
                }
                let Some(input) = input_word(&d.qualifiers) else {
                    continue;
                };
                // The per-vertex array: the declarator's first size, or the type's.
                let skip: Vec<Span> = d
                    .declarators
                    .iter()
                    .filter_map(|x| x.array.first().map(|a| a.span))
                    .chain(
                        d.declarators
                            .iter()
                            .all(|x| x.array.is_empty())
                            .then(|| d.ty.array.first().map(|a| a.span))
                            .flatten(),
                    )
                    .collect();
                out.push_str(&text(d.span, &skip, Some(input)));
                out.push('\n');
            }
            External::Block(b) => {
                let Some(input) = input_word(&b.qualifiers) else {
                    continue;
                };
                // The built-in block is the vertex stage's own already.
                if b.name.0 == "gl_PerVertex" {
                    continue;
                }
                let skip: Vec<Span> = b
                    .instance
                    .iter()
                    .filter_map(|x| x.array.first().map(|a| a.span))
                    .collect();
                out.push_str(&text(b.span, &skip, Some(input)));
                out.push('\n');
            }
            External::Function(_) | External::Other(_) | External::Broken(_) => {}
        }
    }
    out.push_str("void main() {\n    gl_Position = vec4(0.0);\n}\n");
    out
}

/// The token of the storage qualifier `in`, if the declaration has one.
fn input_word(q: &Qualifiers) -> Option<Tok> {
    q.words.iter().find(|(w, _)| *w == "in").map(|&(_, at)| at)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_become_outputs_without_the_per_vertex_array() {
        let vs = feeding_vertex_shader(
            "#version 330 core
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;
struct Light { vec3 color; float power; };
#define N 3
in VS_OUT { vec3 normal; vec2 uv; } gs_in[];
flat in int id[N];
in Light lights[];
layout(location = 4) in vec4 tint[3];
out vec3 fColor;
uniform float scale;
void main() { fColor = gs_in[0].normal * scale; EmitVertex(); }
",
        );
        assert!(vs.starts_with("#version 330\n"), "{vs}");
        assert!(
            vs.contains("struct Light { vec3 color ; float power ; };"),
            "{vs}"
        );
        assert!(
            vs.contains("out VS_OUT { vec3 normal ; vec2 uv ; } gs_in ;"),
            "{vs}"
        );
        assert!(vs.contains("flat out int id ;"), "{vs}");
        assert!(vs.contains("out Light lights ;"), "{vs}");
        assert!(
            vs.contains("layout ( location = 4 ) out vec4 tint ;"),
            "{vs}"
        );
        // Nothing of what the geometry stage writes or reads as uniforms.
        assert!(!vs.contains("fColor") && !vs.contains("scale"), "{vs}");
        assert!(!vs.contains("triangles"), "{vs}");
    }

    #[test]
    fn a_redeclared_gl_per_vertex_is_left_to_the_vertex_stage() {
        let vs = feeding_vertex_shader(
            "#version 150 compatibility
layout(points) in;
layout(points, max_vertices = 1) out;
in gl_PerVertex { vec4 gl_Position; } gl_in[];
void main() { gl_Position = gl_in[0].gl_Position; EmitVertex(); }
",
        );
        assert_eq!(
            vs,
            "#version 150 compatibility\nvoid main() {\n    gl_Position = vec4(0.0);\n}\n"
        );
    }
}

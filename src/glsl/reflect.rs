#[cfg(test)]
mod tests {
    use crate::glsl::source::{MemoryLoader, expand_text};
    use crate::glsl::validate;
    use crate::stage::Stage;
    use std::path::Path;

    #[test]
    fn experiment() {
        let text = "#version 330 core\nconst int N = 4;\n#define M 3\nstruct Light { vec3 pos; float k; };\nuniform float a, b2 = 0.5; // @range(0,1)\nuniform vec3 c;\nuniform int i;\nuniform bool flag = true;\nuniform mat4 m;\nuniform mat2 m2;\nuniform sampler2D tex;\nuniform sampler2DShadow sh;\nuniform samplerCube cube;\nuniform float w[N];\nuniform vec2 w2[M];\nuniform Light light;\nuniform Params { float x; vec4 y; } params;\nuniform Anon { float z; };\n#ifdef NOPE\nuniform float gone;\n#endif\nuniform bvec2 bv[2];\nout vec4 o;\nvoid main() { o = vec4(a); }\n";
        let e = expand_text(
            Path::new("t.frag"),
            text.to_string(),
            &mut MemoryLoader::default(),
        )
        .unwrap();
        let v = validate::validate(&e, Stage::Fragment);
        println!("{}", v.bridged.text);
        for d in &v.diagnostics {
            println!("{d}");
        }
        for u in &v.bridged.uniforms {
            println!("{u:?}");
        }
        let m = v.module.as_ref().unwrap();
        for (h, g) in m.global_variables.iter() {
            let span = m.global_variables.get_span(h);
            println!(
                "{:?} {:?} {:?} {:?} span {:?} {:?}",
                g.name,
                g.space,
                m.types[g.ty],
                g.binding,
                span,
                span.to_range().map(|r| &v.bridged.text[r])
            );
        }
        for (h, t) in m.types.iter() {
            println!("{h:?} {t:?}");
        }
    }
}

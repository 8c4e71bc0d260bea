use naga::ShaderStage;
use naga::front::glsl::{Frontend, Options};
fn main() {
    let dir = std::env::args().nth(1).unwrap();
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        let src = std::fs::read_to_string(&p).unwrap();
        let stage = if p.extension().unwrap() == "vert" {
            ShaderStage::Vertex
        } else {
            ShaderStage::Fragment
        };
        let mut fe = Frontend::default();
        let r = fe.parse(&Options::from(stage), &src);
        match r {
            Err(e) => println!(
                "{}: PARSE {:?}",
                p.display(),
                e.errors
                    .iter()
                    .map(|e| format!("{} @{:?}", e.kind, e.meta))
                    .collect::<Vec<_>>()
            ),
            Ok(m) => {
                let v = naga::valid::Validator::new(
                    naga::valid::ValidationFlags::all(),
                    naga::valid::Capabilities::all(),
                )
                .validate(&m);
                match v {
                    Ok(_) => println!("{}: OK", p.display()),
                    Err(e) => println!(
                        "{}: VALID {} spans={:?}",
                        p.display(),
                        e.as_inner(),
                        e.spans().collect::<Vec<_>>()
                    ),
                }
            }
        }
    }
}

//! Token mutations of valid shaders: the bridge never moves a line and no
//! stage panics, whatever the user saves mid-edit.

use std::path::Path;

use shadelab::diag::Origin;
use shadelab::glsl::source::{MemoryLoader, expand_text};
use shadelab::glsl::token::{Kind, tokenize};
use shadelab::glsl::{bridge, validate};
use shadelab::stage::Stage;

/// A small deterministic generator (xorshift64*), so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const SEEDS: &[(&str, Stage)] = &[
    (
        "#version 330 core\nlayout(location = 0) in vec3 position;\nin vec3 normal;\nin mat3 basis;\nuniform mat4 worldTransform;\nuniform mat4 viewProjTransform;\nout vec3 worldPos;\nout mat3 TBN;\nout int id;\nvoid main() {\n  vec4 w = worldTransform * vec4(position, 1.0);\n  worldPos = w.xyz;\n  TBN = basis;\n  id = gl_VertexID;\n  if (w.x > 1.0) return;\n  gl_Position = viewProjTransform * w;\n}\n",
        Stage::Vertex,
    ),
    (
        "#version 330 core\nuniform sampler2D albedoMap; // @color\nuniform sampler2DShadow shadowMap;\nuniform vec3 lightDir;\nuniform float roughness = 0.5;\nuniform bool useMap;\nin vec2 uv;\nin mat3 TBN;\nout vec4 fragColor;\nconst float w[] = float[](0.25, 0.5, 0.25);\nfloat shadow(sampler2DShadow s, vec3 p) { return texture(s, p); }\nvec4 albedo(sampler2D s, vec2 p);\nvoid main() {\n  vec3 n = normalize(TBN[2]);\n  float d = max(dot(n, -lightDir), 0.0) * w[1];\n  vec4 a = useMap ? albedo(albedoMap, uv) : vec4(1.0);\n  fragColor = a * d * shadow(shadowMap, vec3(uv, 0.5)) * roughness;\n}\nvec4 albedo(sampler2D s, vec2 p) { return texture2D(s, p); }\n",
        Stage::Fragment,
    ),
    (
        "#version 130\nattribute vec4 pos;\nvarying vec2 uv;\nuniform mat2 rot;\n#define SCALE(x) ((x) * 2.0)\n#ifdef GL_ES\nprecision mediump float;\n#endif\nvoid main() { uv = rot * SCALE(pos.xy); gl_Position = pos; gl_ClipDistance[0] = pos.x; }\n",
        Stage::Vertex,
    ),
    (
        "#version 130\nuniform sampler2D t;\nuniform samplerCube env;\nvarying vec2 uv;\nvoid main() { float sample = 1.0; gl_FragColor = texture2D(t, uv) * textureCube(env, vec3(uv, sample)); gl_FragColor.a = float(gl_MaxDrawBuffers); }\n",
        Stage::Fragment,
    ),
];

const POOL: &[&str] = &[
    "{",
    "}",
    "(",
    ")",
    "[",
    "]",
    ";",
    ",",
    "=",
    "+",
    ".",
    "#",
    "uniform",
    "in",
    "out",
    "sampler2D",
    "mat3",
    "vec4",
    "main",
    "return",
    "texture2D",
    "layout",
    "struct",
    "\"",
    "/*",
    "*/",
    "//",
    "\\",
    "0x",
    "1e",
    "gl_FragColor",
    "__VERSION__",
    "#version",
    "#include \"x\"",
    "\n",
    "é",
    "@",
    "[]",
];

fn mutate(src: &str, rng: &mut Rng) -> String {
    let toks = tokenize(src);
    let significant: Vec<usize> = (0..toks.len())
        .filter(|&i| toks[i].kind != Kind::Space)
        .collect();
    let mut pieces: Vec<String> = toks.iter().map(|t| t.text(src).to_string()).collect();
    for _ in 0..1 + rng.below(4) {
        let at = significant[rng.below(significant.len())];
        match rng.below(5) {
            0 => pieces[at].clear(),
            1 => pieces[at] = format!("{0}{0}", pieces[at]),
            2 => pieces[at] = POOL[rng.below(POOL.len())].to_string(),
            3 => pieces[at].insert_str(0, POOL[rng.below(POOL.len())]),
            _ => {
                let other = significant[rng.below(significant.len())];
                pieces.swap(at, other);
            }
        }
    }
    pieces.concat()
}

#[test]
fn mutations_never_panic_and_never_move_lines() {
    let mut rng = Rng(0x5EED_CAFE_F00D_u64);
    let mut checked = 0;
    for round in 0..600 {
        for (seed, stage) in SEEDS {
            let text = mutate(seed, &mut rng);
            let bridged = bridge::bridge(&text, *stage);
            assert_eq!(
                bridged.text.matches('\n').count(),
                text.matches('\n').count(),
                "round {round}: the bridge moved lines of\n{text}\n--- into ---\n{}",
                bridged.text
            );
            let expanded = expand_text(
                Path::new("m.glsl"),
                text.clone(),
                &mut MemoryLoader::default(),
            );
            if let Ok(expanded) = expanded {
                let v = validate::validate(&expanded, *stage);
                assert!(
                    !v.diagnostics.iter().any(|d| d.origin == Origin::Internal),
                    "round {round}: a judge panicked on\n{text}\n{:#?}",
                    v.diagnostics
                );
                for d in &v.diagnostics {
                    if let Some(loc) = &d.location {
                        assert!(
                            loc.line >= 1 && loc.line as usize <= text.lines().count().max(1),
                            "round {round}: diagnostic line {} outside the file:\n{text}",
                            loc.line
                        );
                    }
                }
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 600 * SEEDS.len());
}

#[test]
fn seeds_are_valid() {
    for (seed, stage) in SEEDS {
        let expanded = expand_text(
            Path::new("s.glsl"),
            seed.to_string(),
            &mut MemoryLoader::default(),
        )
        .unwrap();
        let v = validate::validate(&expanded, *stage);
        assert_ne!(
            v.verdict,
            validate::Verdict::Error,
            "{:#?}\n{}",
            v.diagnostics,
            v.bridged.text
        );
    }
}

/// Runs of one pool piece, hundreds to thousands long, spliced into the
/// seeds: the shapes of hostile input (deep nesting, long chains, runaway
/// macros) at random sizes around the limits. Every stage must end with a
/// verdict and no judge may panic.
#[test]
fn hostile_runs_end_in_a_verdict() {
    let mut rng = Rng(0xDEE9_9E57_u64);
    let runs: &[&str] = &[
        "(",
        ")",
        "{",
        "}",
        "[",
        "-",
        "+1.0",
        "f(",
        ".x",
        "if (u > 0.0) ",
        "else ",
        "#define A A A\n",
        ",",
    ];
    for round in 0..120 {
        let (seed, stage) = SEEDS[rng.below(SEEDS.len())];
        let piece = runs[rng.below(runs.len())];
        let count = 50 + rng.below(3000);
        let lines: Vec<&str> = seed.lines().collect();
        let at = 1 + rng.below(lines.len() - 1);
        let text = format!(
            "{}\n{}\n{}\n",
            lines[..at].join("\n"),
            piece.repeat(count),
            lines[at..].join("\n")
        );
        let expanded = expand_text(
            Path::new("h.glsl"),
            text.clone(),
            &mut MemoryLoader::default(),
        )
        .expect("no includes");
        let v = validate::validate(&expanded, stage);
        assert!(
            !v.diagnostics.iter().any(|d| d.origin == Origin::Internal),
            "round {round}: {piece:?} x {count}: {:#?}",
            v.diagnostics
        );
    }
}

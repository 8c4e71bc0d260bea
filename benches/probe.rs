//! One pixel probe of the PBR shader (`pbr.frag`, its includes, the 3×3
//! PCF shadow lookups and two environment lookups) on a quad, with the
//! textures a preset gives it: a 1024×512 environment with mipmaps, a
//! 2048² shadow map, a 4×4 AO map. The target is under 20 ms in release
//! (issue 11: the probe follows the mouse).
//!
//! Run: `cargo bench --bench probe`.

use std::hint::black_box;
use std::path::Path;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};

use shadelab::glsl::source::{self, FsLoader};
use shadelab::glsl::validate::{Verdict, validate};
use shadelab::probe::texture::{Compare, SamplerState, Texture, Wrap};
use shadelab::probe::{self, FragmentLane, Options, Quad, SpanMap, Uniforms, Value};
use shadelab::stage::Stage;

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders/pbr.frag");
    let expanded = source::expand(&path, &mut FsLoader).expect("pbr.frag expands");
    let validation = validate(&expanded, Stage::Fragment);
    assert_eq!(validation.verdict, Verdict::Ok);
    let module = validation.module.clone().expect("a module");
    let info = probe::analyse(&module).expect("valid");
    let spans = SpanMap::new(&validation.bridged, &expanded);

    let (w, h) = (1024u32, 512u32);
    let sky: Vec<u8> = (0..w * h)
        .flat_map(|i| {
            let (x, y) = (i % w, i / w);
            [(x % 256) as u8, (y % 256) as u8, 128, 255]
        })
        .collect();
    let env = Texture::from_rgba8(
        w,
        h,
        &sky,
        true,
        SamplerState {
            wrap_t: Wrap::ClampToEdge,
            ..SamplerState::default()
        },
    )
    .expect("env")
    .with_box_mipmaps();
    let shadow = Texture::depth(2048, 2048, &vec![0.6; 2048 * 2048], Compare::LessEqual)
        .expect("shadow map");
    let ao = Texture::from_rgba8(4, 4, &[200; 64], false, SamplerState::default())
        .expect("ao")
        .with_box_mipmaps();
    let (env, shadow, ao) = (Arc::new(env), Arc::new(shadow), Arc::new(ao));

    let uniforms = || {
        let mut u = Uniforms::new(&module, &validation.bridged.renames);
        for (name, v) in [
            ("eyePos", &[0.0, 1.0, 4.0][..]),
            ("lightDir", &[0.3, 1.0, 0.5]),
            ("lightColor", &[1.0, 1.0, 1.0]),
            ("lightIntensity", &[3.0]),
            ("albedo", &[1.0, 0.5, 0.2]),
            ("metallic", &[0.5]),
            ("roughness", &[0.4]),
            ("ao", &[1.0]),
            ("ambientLevel", &[0.03]),
            ("envIntensity", &[1.0]),
            ("shadowBiasMin", &[0.001]),
            ("shadowBiasMax", &[0.01]),
            ("shadowPcf", &[1.0]),
        ] {
            u.set_f32s(name, v).expect("a uniform of pbr.frag");
        }
        u.set_texture("envMap", env.clone()).expect("envMap");
        u.set_texture("shadowMap", shadow.clone())
            .expect("shadowMap");
        u.set_texture("aoMap", ao.clone()).expect("aoMap");
        u
    };
    let u = uniforms();

    let quad = Quad::around(100, 101, |x, y| {
        let (fx, fy) = (x as f32 * 0.01, y as f32 * 0.01);
        let n = [fx - 1.0, 0.6, 1.0 - fy];
        FragmentLane {
            varyings: [
                ("worldPos", Value::floats(&n)),
                (
                    "TBN",
                    Value::matrix(&[&[1.0, 0.0, 0.0], &[0.0, 0.0, -1.0], &n]).expect("mat3"),
                ),
                ("texCoord", Value::floats(&[fx, fy])),
                (
                    "lightSpacePos",
                    Value::floats(&[fx - 1.0, fy - 1.0, 0.2, 1.0]),
                ),
            ]
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
            ..FragmentLane::at(x, y)
        }
    });
    let options = Options {
        spans: Some(&spans),
        ..Options::default()
    };
    let once =
        probe::run_fragment(&module, &info, "main", &quad, &u, &options).expect("inputs fit");
    assert!(once.not_modelled.is_empty(), "{:#?}", once.not_modelled);
    assert!(once.color(0).is_some());

    c.bench_function("probe/pbr.frag one pixel", |b| {
        b.iter(|| {
            black_box(
                probe::run_fragment(&module, &info, "main", &quad, &u, &options)
                    .expect("inputs fit"),
            )
        })
    });
    // What a probe that follows the mouse pays: the uniform table built
    // afresh (the textures shared), then the probe.
    c.bench_function("probe/pbr.frag uniforms and probe", |b| {
        b.iter(|| {
            let u = uniforms();
            black_box(
                probe::run_fragment(&module, &info, "main", &quad, &u, &options)
                    .expect("inputs fit"),
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

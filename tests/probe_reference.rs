//! The pixel probe against the CPU reference of the lighting equations
//! (tests/support/reference.rs, written from the equations, not from the
//! GLSL): the shipped shaders interpreted on seeded random surfaces agree
//! with it in float and in 8 bits.

mod support;

use std::path::Path;

use glam::Vec3;

use shadelab::glsl::source::{self, FsLoader};
use shadelab::glsl::validate::{Verdict, validate};
use shadelab::probe::texture::{SamplerState, Texture};
use shadelab::probe::{self, FragmentLane, Options, Quad, Uniforms, Value};
use shadelab::stage::Stage;
use support::reference as r;

/// A small deterministic generator (no dependency, fixed seed).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }

    fn unit(&mut self) -> Vec3 {
        loop {
            let v = Vec3::new(
                self.next() * 2.0 - 1.0,
                self.next() * 2.0 - 1.0,
                self.next() * 2.0 - 1.0,
            );
            if (0.01..=1.0).contains(&v.length_squared()) {
                return v.normalize();
            }
        }
    }
}

struct Shader {
    module: naga::Module,
    info: naga::valid::ModuleInfo,
    renames: Vec<(String, String)>,
}

fn shader(name: &str) -> Shader {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("shaders")
        .join(name);
    let e = source::expand(&path, &mut FsLoader).expect("expands");
    let v = validate(&e, Stage::Fragment);
    assert_eq!(v.verdict, Verdict::Ok);
    let module = v.module.expect("a module");
    Shader {
        info: probe::analyse(&module).expect("valid"),
        renames: v.bridged.renames,
        module,
    }
}

/// The probe's colour for a surface point with normal `n` at `world`.
fn probe_color(s: &Shader, u: &Uniforms<'_>, world: Vec3, n: Vec3) -> Vec3 {
    // A tangent frame around n (only its third column matters here).
    let t = n.any_orthonormal_vector();
    let b = n.cross(t);
    let tbn = Value::matrix(&[&t.to_array(), &b.to_array(), &n.to_array()]).expect("mat3");
    let quad = Quad::around(0, 0, |x, y| FragmentLane {
        varyings: [
            ("worldPos", Value::floats(&world.to_array())),
            ("TBN", tbn.clone()),
            ("texCoord", Value::floats(&[0.5, 0.5])),
            // Outside the light's box: lit, as shadowFactor says.
            ("lightSpacePos", Value::floats(&[5.0, 5.0, 0.0, 1.0])),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect(),
        ..FragmentLane::at(x, y)
    });
    let result = probe::run_fragment(&s.module, &s.info, "main", &quad, u, &Options::default())
        .expect("inputs fit");
    assert!(result.not_modelled.is_empty(), "{:#?}", result.not_modelled);
    let c = result.color(0).expect("a colour");
    Vec3::new(c[0], c[1], c[2])
}

fn white() -> Texture {
    Texture::from_rgba8(1, 1, &[255, 255, 255, 255], false, SamplerState::default()).expect("1x1")
}

/// Compares in sRGB-encoded floats and in 8 bits.
fn agree(probe: Vec3, reference: Vec3, what: &str, worst: &mut f32) {
    let d = (probe - reference).abs().max_element();
    *worst = worst.max(d);
    assert!(d < 2e-4, "{what}: probe {probe} vs reference {reference}");
    let (p8, r8) = (r::to_u8(probe), r::to_u8(reference));
    for k in 0..3 {
        assert!(
            (i32::from(p8[k]) - i32::from(r8[k])).abs() <= 1,
            "{what}: {p8:?} vs {r8:?}"
        );
    }
}

#[test]
fn flat_agrees_with_the_reference() {
    let s = shader("flat.frag");
    let mut rng = Lcg(11);
    let mut worst = 0.0f32;
    for i in 0..200 {
        let (n, to_light) = (rng.unit(), rng.unit() * (0.5 + rng.next()));
        let albedo = Vec3::new(rng.next(), rng.next(), rng.next());
        let (light, intensity) = (
            Vec3::new(rng.next(), rng.next(), rng.next()),
            0.5 + rng.next() * 2.0,
        );
        let mut u = Uniforms::new(&s.module, &s.renames);
        u.set_f32s("lightDir", &to_light.to_array()).unwrap();
        u.set_f32s("lightColor", &light.to_array()).unwrap();
        u.set_f32s("lightIntensity", &[intensity]).unwrap();
        u.set_f32s("albedo", &albedo.to_array()).unwrap();
        let got = probe_color(&s, &u, Vec3::ZERO, n);
        let want = r::srgb_encode(r::flat(n, to_light, light * intensity, albedo));
        agree(got, want, &format!("flat #{i}"), &mut worst);
    }
    eprintln!("flat: worst difference {worst:e}");
}

#[test]
fn pbr_direct_light_agrees_with_the_reference() {
    let s = shader("pbr.frag");
    let mut rng = Lcg(12);
    let mut worst = 0.0f32;
    for i in 0..200 {
        let n = rng.unit();
        let (l, v) = loop {
            let (l, v) = (rng.unit(), rng.unit());
            if n.dot(l) > 0.05 && n.dot(v) > 0.05 {
                break (l, v);
            }
        };
        let world = Vec3::new(rng.next(), rng.next(), rng.next());
        let eye = world + v * (1.0 + 3.0 * rng.next());
        let albedo = Vec3::new(rng.next(), rng.next(), rng.next());
        let (metallic, roughness) = (rng.next(), 0.05 + 0.95 * rng.next());
        let (light, intensity, ambient) = (
            Vec3::new(rng.next(), rng.next(), rng.next()),
            3.0 * rng.next(),
            0.1 * rng.next(),
        );
        let mut u = Uniforms::new(&s.module, &s.renames);
        for (name, value) in [
            ("eyePos", &eye.to_array()[..]),
            ("lightDir", &l.to_array()),
            ("lightColor", &light.to_array()),
            ("lightIntensity", &[intensity]),
            ("albedo", &albedo.to_array()),
            ("metallic", &[metallic]),
            ("roughness", &[roughness]),
            ("ao", &[1.0]),
            ("ambientLevel", &[ambient]),
            ("envIntensity", &[0.0]),
            ("shadowBiasMin", &[0.001]),
            ("shadowBiasMax", &[0.01]),
            ("shadowPcf", &[1.0]),
        ] {
            u.set_f32s(name, value).unwrap_or_else(|e| panic!("{e}"));
        }
        u.set_texture("aoMap", white()).unwrap();
        u.set_texture("envMap", white()).unwrap();
        u.set_texture(
            "shadowMap",
            Texture::depth(1, 1, &[1.0], probe::texture::Compare::LessEqual).unwrap(),
        )
        .unwrap();
        let got = probe_color(&s, &u, world, n);
        let linear = albedo * ambient
            + r::cook_torrance(n, eye - world, l, albedo, metallic, roughness) * light * intensity;
        agree(
            got,
            r::srgb_encode(linear),
            &format!("pbr #{i}"),
            &mut worst,
        );
    }
    eprintln!("pbr: worst difference {worst:e}");
}

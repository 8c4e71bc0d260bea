//! The presets shipped in `presets/` load; broken presets are reported at
//! the right file, key path, line and column, in one line.

use std::path::{Path, PathBuf};

use shadelab::preset::{
    EnvironmentSource, ErrorKind, PassKind, Preset, PresetError, Shape, UniformValue,
};

/// Shaders the shipped presets use that may not be written yet. While one
/// of these is missing, a preset that lacks only files from this list still
/// passes (with a notice). Empty this list once they all exist.
const PENDING_SHADERS: &[&str] = &[
    "shadow_depth.vert",
    "shadow_depth.frag",
    "sky.vert",
    "sky.frag",
    "reflection.frag",
];

const SHIPPED: &[&str] = &[
    "flat.toml",
    "blinn_phong.toml",
    "pbr.toml",
    "shadow.toml",
    "reflection.toml",
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn presets_dir() -> PathBuf {
    root().join("presets")
}

/// Loads a shipped preset; every missing file must be a pending shader.
fn load_shipped(file: &str) -> Preset {
    let path = presets_dir().join(file);
    let preset = Preset::load_unchecked(&path).unwrap_or_else(|e| panic!("{e}"));
    let pending: Vec<PathBuf> = PENDING_SHADERS
        .iter()
        .map(|s| root().join("shaders").join(s))
        .collect();
    for err in preset.missing_files() {
        match &err.kind {
            ErrorKind::MissingFile(p) if pending.contains(p) => {
                eprintln!("notice: {err} (pending shader, allowed by PENDING_SHADERS)");
            }
            _ => panic!("{err}"),
        }
    }
    preset
}

#[test]
fn every_shipped_preset_loads() {
    let mut found: Vec<String> = std::fs::read_dir(presets_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    found.sort();
    let mut expected: Vec<String> = SHIPPED.iter().map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(
        found, expected,
        "presets/ holds exactly the shipped presets"
    );
    for file in SHIPPED {
        let p = load_shipped(file);
        assert!(!p.name.is_empty() && !p.description.is_empty(), "{file}");
        let files = p.files();
        assert_eq!(
            files[0],
            presets_dir().join(file),
            "{file}: the preset itself first"
        );
        for pass in &p.passes {
            assert!(pass.vertex.is_absolute() && pass.fragment.is_absolute());
            assert!(files.contains(&pass.vertex) && files.contains(&pass.fragment));
        }
        for o in &p.objects {
            if let Some(m) = &o.material {
                assert!(p.materials.contains_key(m), "{file}: {m}");
            }
        }
    }
}

fn kinds(p: &Preset) -> Vec<PassKind> {
    p.passes.iter().map(|p| p.kind).collect()
}

fn shader(name: &str) -> PathBuf {
    root().join("shaders").join(name)
}

#[test]
fn flat_is_one_lit_sphere() {
    let p = load_shipped("flat.toml");
    assert_eq!(kinds(&p), [PassKind::Forward]);
    assert_eq!(p.passes[0].fragment, shader("flat.frag"));
    assert_eq!(p.passes[0].vertex_path(), shader("common.vert"));
    assert_eq!(p.objects.len(), 1);
    assert!(matches!(p.objects[0].shape, Shape::Sphere { .. }));
}

#[test]
fn blinn_phong_has_a_sphere_a_cube_and_shininess() {
    let p = load_shipped("blinn_phong.toml");
    assert_eq!(p.passes[0].fragment, shader("blinn_phong.frag"));
    let shapes: Vec<&str> = p.objects.iter().map(|o| o.shape.name()).collect();
    assert_eq!(shapes, ["sphere", "cube"]);
    let shininess: Vec<f32> = p
        .objects
        .iter()
        .map(|o| p.material_of(o).shininess)
        .collect();
    assert_eq!(shininess, [128.0, 8.0]);
}

#[test]
fn pbr_is_a_seven_by_seven_metallic_roughness_grid() {
    let p = load_shipped("pbr.toml");
    // The sky behind, then the spheres.
    assert_eq!(p.passes[0].kind, shadelab::preset::PassKind::Sky);
    assert_eq!(p.passes[1].fragment, shader("pbr.frag"));
    assert_eq!(p.objects.len(), 49);
    let grid = p.grid.as_ref().unwrap();
    assert_eq!((grid.rows, grid.cols, grid.spacing), (7, 7, 2.5));
    let materials: Vec<(f32, f32)> = p
        .objects
        .iter()
        .map(|o| {
            let m = p.material_of(o);
            (m.metallic, m.roughness)
        })
        .collect();
    // Row by row from the top: metallic rises along a row (left to right),
    // roughness down the rows.
    assert_eq!(materials[0], (0.0, 0.05));
    assert_eq!(materials[6], (1.0, 0.05));
    assert_eq!(materials[42], (0.0, 1.0));
    assert_eq!(materials[48], (1.0, 1.0));
    assert!(p.objects[0].position.y > p.objects[42].position.y);
    assert!(p.objects[0].position.x < p.objects[6].position.x);
    // The base material's albedo carries over.
    assert_eq!(
        p.material_of(&p.objects[24]).albedo,
        glam::Vec3::new(0.9, 0.1, 0.05)
    );
    assert!(matches!(
        p.environment.source,
        EnvironmentSource::Procedural { .. }
    ));
}

#[test]
fn shadow_casts_onto_a_plane_from_45_degrees() {
    let p = load_shipped("shadow.toml");
    assert_eq!(kinds(&p), [PassKind::Shadow, PassKind::Forward]);
    assert!(p.has_shadows());
    assert_eq!(p.passes[0].vertex, shader("shadow_depth.vert"));
    assert_eq!(p.passes[0].fragment, shader("shadow_depth.frag"));
    let elevation = (-p.light.direction.y).asin().to_degrees();
    assert!((elevation - 45.0).abs() < 0.01, "{elevation}");
    let shapes: Vec<&str> = p.objects.iter().map(|o| o.shape.name()).collect();
    assert_eq!(shapes, ["plane", "sphere", "cube"]);
    assert_eq!(p.shadow.map_size, 2048);
    assert!(p.shadow.pcf);
}

#[test]
fn reflection_draws_the_sky_then_mirrors() {
    let p = load_shipped("reflection.toml");
    assert_eq!(kinds(&p), [PassKind::Sky, PassKind::Forward]);
    assert_eq!(p.passes[0].fragment, shader("sky.frag"));
    assert_eq!(p.passes[1].fragment, shader("reflection.frag"));
    assert!(matches!(
        p.environment.source,
        EnvironmentSource::Procedural { .. }
    ));
    let shapes: Vec<&str> = p.objects.iter().map(|o| o.shape.name()).collect();
    assert_eq!(shapes, ["sphere", "cube"]);
    assert_eq!(p.material_of(&p.objects[0]).metallic, 1.0);
    assert_eq!(p.uniforms.get("mirror"), Some(&UniformValue::Bool(false)));
}

// ---------------------------------------------------------------- errors --

/// Parses `lines` (joined with newlines) as `bad.toml` in presets/.
fn parse(lines: &[&str]) -> Result<Preset, PresetError> {
    Preset::parse(&lines.join("\n"), "presets/bad.toml", presets_dir())
}

fn error(lines: &[&str]) -> PresetError {
    match parse(lines) {
        Ok(_) => panic!("expected an error for:\n{}", lines.join("\n")),
        Err(e) => e,
    }
}

/// Asserts file, key path, line and column, and that Display is one line.
#[track_caller]
fn assert_at(e: &PresetError, key: &str, line: usize, column: usize) {
    assert_eq!(e.file, Path::new("presets/bad.toml"), "{e}");
    assert_eq!(e.key, key, "{e}");
    assert_eq!((e.line, e.column), (line, column), "{e}");
    let shown = e.to_string();
    assert!(!shown.contains('\n'), "{shown}");
    assert!(
        shown.starts_with(&format!("presets/bad.toml:{line}:{column}: {key}: ")),
        "{shown}"
    );
}

const HEAD: &[&str] = &[
    "name = \"bad\"",                     // 1
    "[[pass]]",                           // 2
    "kind = \"forward\"",                 // 3
    "fragment = \"../shaders/pbr.frag\"", // 4
];

fn with(tail: &[&'static str]) -> Vec<&'static str> {
    HEAD.iter().chain(tail).copied().collect()
}

#[test]
fn valid_head_parses() {
    let p = parse(HEAD).unwrap();
    assert_eq!(p.passes[0].vertex, shader("common.vert"));
}

#[test]
fn unknown_key_at_top_level() {
    let e = error(&["name = \"bad\"", "bogus = 1", "[[pass]]", "kind = \"sky\""]);
    assert_eq!(e.kind, ErrorKind::UnknownKey);
    assert_at(&e, "bogus", 2, 1);
    assert!(
        e.message
            .starts_with("unknown key `bogus`, expected one of"),
        "{e}"
    );
    assert!(e.message.contains("`camera`"), "{e}");

    // Dotted keys and inline tables are located the same way.
    let e = error(&[
        "name = \"bad\"",
        "camera.distnce = 5",
        "[[pass]]",
        "kind = \"sky\"",
    ]);
    assert_at(&e, "camera.distnce", 2, 8);
    let e = error(&with(&[
        "[[object]]",
        "shape = \"cube\"",
        "[[object]]",
        "shape = \"cube\"",
        "material = { name = \"x\" }",
    ]));
    assert_at(&e, "object[1].material", 9, 12);
    assert_eq!(e.message, "expected a string, found a table");

    // After a [[pass]] header, a key belongs to that pass.
    let e = error(&with(&["bogus = 1"]));
    assert_at(&e, "pass[0].bogus", 5, 1);
    assert!(e.message.contains("`kind`, `vertex`, `fragment`"), "{e}");
}

#[test]
fn unknown_key_nested() {
    let e = error(&with(&["[camera]", "distance = 5", "distnce = 6"]));
    assert_eq!(e.kind, ErrorKind::UnknownKey);
    assert_at(&e, "camera.distnce", 7, 1);
    assert!(e.message.contains("`distance`"), "{e}");

    let e = error(&with(&["[materials.gold]", "  roughnes = 0.5"]));
    assert_at(&e, "materials.gold.roughnes", 6, 3);

    let e = error(&with(&[
        "[[pass]]",
        "kind = \"sky\"",
        "fragmnt = \"x.frag\"",
    ]));
    assert_at(&e, "pass[1].fragmnt", 7, 1);

    let e = error(&with(&["[camera]", "target = { x = 1 }"]));
    assert_eq!(e.kind, ErrorKind::WrongType);
    assert_at(&e, "camera.target", 6, 10);
}

#[test]
fn wrong_type() {
    let e = error(&with(&[
        "[materials.gold]",
        "albedo = [1, 0.8, 0.3]",
        "roughness = \"high\"",
    ]));
    assert_eq!(e.kind, ErrorKind::WrongType);
    assert_at(&e, "materials.gold.roughness", 7, 13);
    assert_eq!(
        e.to_string(),
        "presets/bad.toml:7:13: materials.gold.roughness: expected a number, found a string"
    );

    let e = error(&["name = 3", "[[pass]]", "kind = \"sky\""]);
    assert_at(&e, "name", 1, 8);
    assert_eq!(e.message, "expected a string, found an integer");

    let e = error(&with(&["[shadow]", "pcf = 1"]));
    assert_at(&e, "shadow.pcf", 6, 7);
    assert_eq!(e.message, "expected a boolean, found an integer");

    let e = error(&with(&[
        "[[object]]",
        "shape = \"sphere\"",
        "segments = 2.5",
    ]));
    assert_at(&e, "object[0].segments", 7, 12);
    assert_eq!(e.message, "expected a whole number, found a float");

    let e = error(&["name = \"bad\"", "[[pass]]", "kind = 3"]);
    assert_at(&e, "pass[0].kind", 3, 8);
    assert_eq!(e.message, "expected a string, found an integer");

    let e = error(&with(&["[camera]", "target = [0, \"up\", 0]"]));
    assert_at(&e, "camera.target[1]", 6, 14);
    assert_eq!(e.message, "expected a number, found a string");
}

#[test]
fn missing_file() {
    let e = error(&[
        "name = \"bad\"",
        "[[pass]]",
        "kind = \"forward\"",
        "fragment = \"../shaders/pbr.frag\"",
        "[[pass]]",
        "kind = \"forward\"",
        "fragment = \"../shaders/nope.frag\"",
    ]);
    assert_eq!(e.kind, ErrorKind::MissingFile(shader("nope.frag")));
    assert_at(&e, "pass[1].fragment", 7, 12);
    assert_eq!(e.message, "file not found: ../shaders/nope.frag");

    let e = error(&with(&[
        "[materials.brick]",
        "normal_map = \"textures/brick_n.png\"",
    ]));
    assert_eq!(
        e.kind,
        ErrorKind::MissingFile(presets_dir().join("textures/brick_n.png"))
    );
    assert_at(&e, "materials.brick.normal_map", 6, 14);

    let e = error(&with(&[
        "[[object]]",
        "shape = \"model\"",
        "model = \"teapot.obj\"",
    ]));
    assert_at(&e, "object[0].model", 7, 9);

    let e = error(&with(&[
        "[environment]",
        "kind = \"file\"",
        "path = \"sky.hdr\"",
    ]));
    assert_at(&e, "environment.path", 7, 8);

    // A default shader that does not exist is reported at its pass.
    let text = "name = \"x\"\n\n[[pass]]\nkind = \"sky\"\n";
    let dir = tempfile::tempdir().unwrap();
    let e = Preset::parse(text, "presets/bad.toml", dir.path().join("presets")).unwrap_err();
    assert_eq!(
        e.kind,
        ErrorKind::MissingFile(dir.path().join("shaders/sky.vert"))
    );
    assert_at(&e, "pass[0].vertex", 3, 1);
    assert_eq!(e.message, "file not found: ../shaders/sky.vert");

    // Every missing file, in order, without reading any.
    let text = [
        "name = \"x\"",
        "[[pass]]",
        "kind = \"forward\"",
        "vertex = \"a.vert\"",
        "fragment = \"b.frag\"",
    ]
    .join("\n");
    let p = Preset::parse_unchecked(&text, "presets/bad.toml", dir.path()).unwrap();
    let keys: Vec<String> = p.missing_files().into_iter().map(|e| e.key).collect();
    assert_eq!(keys, ["pass[0].vertex", "pass[0].fragment"]);
    // A folder is not a file.
    std::fs::create_dir(dir.path().join("a.vert")).unwrap();
    std::fs::write(dir.path().join("b.frag"), "").unwrap();
    let errors = p.missing_files();
    assert_eq!(errors.len(), 1);
    assert_eq!(errors[0].message, "not a file: a.vert");
}

#[test]
fn unknown_material() {
    let e = error(&with(&[
        "[materials.gold]",
        "metallic = 1",
        "[[object]]",
        "shape = \"sphere\"",
        "[[object]]",
        "shape = \"cube\"",
        "material = \"gld\"",
    ]));
    assert_eq!(e.kind, ErrorKind::UnknownMaterial("gld".into()));
    assert_at(&e, "object[1].material", 11, 12);
    assert_eq!(e.message, "unknown material \"gld\", defined: \"gold\"");

    let e = error(&with(&["[grid]", "material = \"base\""]));
    assert_eq!(e.kind, ErrorKind::UnknownMaterial("base".into()));
    assert_at(&e, "grid.material", 6, 12);
}

#[test]
fn bad_enum_lists_the_valid_values() {
    let e = error(&[
        "name = \"bad\"",
        "[[pass]]",
        "kind = \"shadow\"",
        "[[pass]]",
        "kind = \"forwrd\"",
    ]);
    assert_eq!(e.kind, ErrorKind::BadValue);
    assert_at(&e, "pass[1].kind", 5, 8);
    assert_eq!(
        e.message,
        "unknown value \"forwrd\", expected one of \"shadow\", \"sky\", \"forward\""
    );

    let e = error(&with(&["[[object]]", "shape = \"torus\""]));
    assert_at(&e, "object[0].shape", 6, 9);
    assert!(
        e.message
            .contains("\"sphere\", \"plane\", \"cube\", \"model\""),
        "{e}"
    );

    let e = error(&with(&["[environment]", "kind = \"hdr\""]));
    assert_at(&e, "environment.kind", 6, 8);
    assert_eq!(
        e.message,
        "unknown value \"hdr\", expected \"procedural\" or \"file\""
    );
}

#[test]
fn vector_of_wrong_length() {
    let e = error(&with(&["[camera]", "target = [0, 1]"]));
    assert_eq!(e.kind, ErrorKind::BadLength);
    assert_at(&e, "camera.target", 6, 10);
    assert_eq!(e.message, "expected an array of 3 numbers, found 2 numbers");

    let e = error(&with(&["[light]", "color = [1, 1, 1, 1]"]));
    assert_eq!(e.kind, ErrorKind::BadLength);
    assert_at(&e, "light.color", 6, 9);
    assert_eq!(e.message, "expected an array of 3 numbers, found 4 numbers");

    let e = error(&with(&["[[object]]", "shape = \"cube\"", "scale = []"]));
    assert_at(&e, "object[0].scale", 7, 9);
    assert_eq!(
        e.message,
        "expected an array of 3 numbers, found an empty array"
    );
}

#[test]
fn integers_are_accepted_for_floats() {
    let p = parse(&with(&[
        "[camera]",
        "distance = 5",
        "fov = 60",
        "target = [0, 1, 0]",
        "[materials.m]",
        "roughness = 1",
        "shininess = 64",
        "[light]",
        "intensity = 2",
        "[uniforms]",
        "ambientLevel = 0.25",
        "steps = 8",
        "tint = [1, 0.5, 0]",
    ]))
    .unwrap();
    assert_eq!((p.camera.distance, p.camera.fov), (5.0, 60.0));
    assert_eq!(p.camera.target, glam::Vec3::new(0.0, 1.0, 0.0));
    assert_eq!(p.materials["m"].roughness, 1.0);
    assert_eq!(p.materials["m"].shininess, 64.0);
    assert_eq!(p.light.intensity, 2.0);
    assert_eq!(p.uniforms["ambientLevel"], UniformValue::Float(0.25));
    assert_eq!(p.uniforms["steps"], UniformValue::Int(8));
    assert_eq!(p.uniforms["steps"].as_f32(), Some(8.0));
    assert_eq!(
        p.uniforms["tint"],
        UniformValue::Vector(vec![1.0, 0.5, 0.0])
    );
}

#[test]
fn missing_required_keys() {
    let e = error(&[
        "name = \"bad\"",
        "[[pass]]",
        "fragment = \"../shaders/pbr.frag\"",
    ]);
    assert_eq!(e.kind, ErrorKind::MissingKey);
    assert_at(&e, "pass[0].kind", 2, 1);

    let e = error(&["name = \"bad\"", "[[pass]]", "kind = \"forward\""]);
    assert_eq!(e.kind, ErrorKind::MissingKey);
    assert_at(&e, "pass[0].fragment", 2, 1);

    let e = error(&["name = \"bad\""]);
    assert_eq!(e.kind, ErrorKind::MissingKey);
    assert_eq!(e.key, "pass");
}

#[test]
fn values_out_of_range_or_contradictory() {
    let cases: &[(&[&'static str], &str, usize, usize)] = &[
        (
            &["[materials.gold]", "roughness = 1.5"],
            "materials.gold.roughness",
            6,
            13,
        ),
        (&["[camera]", "distance = 0"], "camera.distance", 6, 12),
        (&["[camera]", "pitch = 90"], "camera.pitch", 6, 9),
        (
            &["[light]", "direction = [0, 0, 0]"],
            "light.direction",
            6,
            13,
        ),
        (
            &["[light]", "direction = [0, -1, 0]", "elevation = 30"],
            "light.elevation",
            7,
            13,
        ),
        (
            &["[[object]]", "shape = \"cube\"", "radius = 2"],
            "object[0].radius",
            7,
            10,
        ),
        (
            &["[environment]", "path = \"sky.hdr\""],
            "environment.path",
            6,
            8,
        ),
        (
            &["[shadow]", "bias_min = 0.1", "bias_max = 0.01"],
            "shadow.bias_min",
            6,
            12,
        ),
        (&["[shadow]", "map_size = 0"], "shadow.map_size", 6, 12),
        (&["[uniforms]", "\"a b\" = 1"], "uniforms.\"a b\"", 6, 9),
        (&["[camera]", "fov = nan"], "camera.fov", 6, 7),
    ];
    for (tail, key, line, column) in cases {
        let e = error(&with(tail));
        assert_eq!(e.kind, ErrorKind::BadValue, "{e}");
        assert_at(&e, key, *line, *column);
    }

    let e = error(&[
        "name = \"bad\"",
        "[[pass]]",
        "kind = \"forward\"",
        "fragment = \"../shaders/pbr.frag\"",
        "[[pass]]",
        "kind = \"shadow\"",
    ]);
    assert_at(&e, "pass[1].kind", 6, 8);
}

#[test]
fn syntax_error_has_position_but_no_key() {
    let e = error(&["name = \"bad\"", "[camera", "distance = 5"]);
    assert_eq!(e.kind, ErrorKind::Syntax);
    assert_eq!((e.key.as_str(), e.line), ("", 2));
    assert!(e.to_string().starts_with("presets/bad.toml:2:"), "{e}");
    assert!(!e.to_string().contains('\n'));
}

#[test]
fn user_data_never_panics() {
    // A grab bag of odd inputs: each must give Ok or Err, never a panic.
    let inputs = [
        "",
        "\u{feff}",
        "name = \"\"\n[[pass]]\nkind = \"sky\"",
        "name = 1979-05-27T07:32:00Z\n[[pass]]\nkind = \"sky\"",
        "name = \"x\"\npass = []",
        "name = \"x\"\npass = [1]",
        "name = \"x\"\n[[pass]]\nkind = \"sky\"\n[grid]\nrows = 100000",
        "name = \"x\"\n[[pass]]\nkind = \"sky\"\n[[object]]\nshape = \"sphere\"\nsegments = -1",
        "name = \"x\"\n[[pass]]\nkind = \"sky\"\n[[object]]\nshape = \"sphere\"\nscale = 1e400",
        "name = \"x\"\n[[pass]]\nkind = \"sky\"\n[uniforms]\nm = [1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17]",
        "name = \"x\"\n[[pass]]\nkind = \"sky\"\n[materials.\"grid[0][0]\"]\n[grid]\nrows = 1",
        "name = \"é\"\n[[pass]]\nkind = \"sky\"\nvertex = \"\"",
        "name = \"x\"\n[[pass]]\nkind = 3",
        "name = \"x\"\ncamera = 3\n[[pass]]\nkind = \"sky\"",
        "name = \"x\"\nmaterials = [1]\n[[pass]]\nkind = \"sky\"",
        "name = \"x\"\n[[pass]]\nkind = \"sky\"\n[materials]\ngold = 3",
        "name = \"x\"\n[[pass]]\nkind = \"sky\"\n[grid]\nkind = \"spheres\"",
        "name = \"x\"\n[[pass]]\nkind = \"sky\"\n[uniforms]\nv = [true]",
        "name = \"x\"\n[[pass]]\nkind = \"sky\"\n[uniforms]\nv = \"red\"",
        "name = \"x\"\n[[pass]]\nkind = \"sky\"\n[[object]]\nshape = \"model\"",
    ];
    for text in inputs {
        if let Err(e) = Preset::parse(text, "presets/bad.toml", presets_dir()) {
            assert!(!e.to_string().contains('\n'), "{e}");
            assert!(e.line >= 1, "{e}");
        }
    }
}

#[test]
fn a_folder_given_relative_to_the_current_one_is_a_preset() {
    // `cargo test` runs in the package root, where `shaders/` is.
    let preset = shadelab::preset::folder_preset(std::path::Path::new("shaders"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(preset.name, "shaders");
    for pass in &preset.passes {
        assert!(pass.vertex.is_file(), "{}", pass.vertex.display());
        assert!(pass.fragment.is_file(), "{}", pass.fragment.display());
    }
}

//! Export's proof: every shipped shader exports to every format, and each
//! output passes a judge of its own language: naga's WGSL front end and
//! validator, `spirv-val`, a real GLES 3 compile (Mesa through EGL). The
//! valid piglit cases (`SHADELAB_PIGLIT`) give the share that exports
//! cleanly to each target.

#[path = "support/gles.rs"]
mod gles;

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Once;

use shadelab::corpus;
use shadelab::export::job::{self, Item};
use shadelab::export::{self, ExportError, Exported, Format};
use shadelab::glsl::source::MemoryLoader;
use shadelab::glsl::source::expand_text;
use shadelab::glsl::validate;
use shadelab::stage::Stage;

/// Prints past libtest's capture, so skips and figures show in CI logs.
macro_rules! say {
    ($($arg:tt)*) => {{
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn disable_mesa_cache() {
    static ENV: Once = Once::new();
    ENV.call_once(|| {
        // SAFETY: runs once, before any GL or EGL call of this process.
        unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    });
}

/// Every shipped shader: the shaders folder and every preset's programs.
fn shipped() -> Vec<Item> {
    let mut paths = vec![root().join("shaders")];
    let mut presets: Vec<PathBuf> = std::fs::read_dir(root().join("presets"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    presets.sort();
    assert_eq!(presets.len(), 5, "the five presets");
    paths.extend(presets);
    let (items, _) = job::collect(&paths, None, &[]).expect("the shipped shaders collect");
    items
}

/// Every format of one shader, or the first refusal.
fn export_all(path: &Path, stage: Stage, roots: &[PathBuf]) -> Result<Vec<Exported>, ExportError> {
    let e = export::load(path, stage, roots)?;
    Format::ALL.iter().map(|&f| e.write(f)).collect()
}

fn wgsl_validates(text: &str) -> Result<(), String> {
    let module = naga::front::wgsl::parse_str(text).map_err(|e| e.emit_to_string(text))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string(text))?;
    Ok(())
}

fn spirv_val_available() -> bool {
    Command::new("spirv-val").arg("--version").output().is_ok()
}

fn spirv_validates(bytes: &[u8], scratch: &Path, name: &str) -> Result<(), String> {
    let file = scratch.join(format!("{name}.spv"));
    std::fs::write(&file, bytes).map_err(|e| e.to_string())?;
    let out = Command::new("spirv-val")
        .args(["--target-env", "vulkan1.0"])
        .arg(&file)
        .output()
        .map_err(|e| e.to_string())?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}

fn gles_compiles(gles: &gles::Gles, stage: Stage, text: &str) -> Result<(), String> {
    shadelab::gl::compile_shader(&gles.gl, stage, text)
        .map(drop)
        .map_err(|log| {
            log.iter()
                .map(|m| m.message.clone())
                .collect::<Vec<_>>()
                .join("\n")
        })
}

#[test]
fn every_shipped_shader_exports_to_every_format_and_each_output_passes_its_judge() {
    disable_mesa_cache();
    let items = shipped();
    assert!(items.len() >= 9, "{items:?}");
    let scratch = tempfile::tempdir().unwrap();
    let check_spirv = spirv_val_available();
    if !check_spirv {
        say!("SKIPPED: spirv-val is not installed (apt spirv-tools; .ci/run installs it)");
    }
    let exported = validate::with_judge_stack(|| {
        items
            .iter()
            .map(|i| {
                let out = export_all(&i.path, i.stage, &i.include_roots)
                    .unwrap_or_else(|e| panic!("{}: {e}", i.path.display()));
                (i.clone(), out)
            })
            .collect::<Vec<_>>()
    })
    .unwrap();
    let gles = gles::Gles::new().expect("a GLES 3 context (Mesa's EGL)");
    say!("GLES: {}", gles.version());
    let mut failures = Vec::new();
    for (item, outputs) in &exported {
        let name = item
            .path
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        for out in outputs {
            let verdict = match out.format {
                Format::Wgsl => wgsl_validates(out.text().unwrap()),
                Format::Spv if check_spirv => spirv_validates(&out.bytes(), scratch.path(), &name),
                Format::GlslEs => gles_compiles(&gles, item.stage, out.text().unwrap()),
                _ => Ok(()),
            };
            if let Err(e) = verdict {
                failures.push(format!("{name} as {}: {e}", out.format));
            }
            assert!(!out.bytes().is_empty());
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// The ES 3.00 programs of every preset link: the two stages' varyings meet.
#[test]
fn every_preset_program_links_in_gles_from_its_exported_stages() {
    disable_mesa_cache();
    let gles = gles::Gles::new().expect("a GLES 3 context");
    for preset in ["blinn_phong", "flat", "pbr", "reflection", "shadow"] {
        let path = root().join(format!("presets/{preset}.toml"));
        let preset = shadelab::preset::Preset::load(&path).unwrap();
        for pass in &preset.passes {
            let roots = preset.include_roots();
            let [vs, fs] =
                validate::with_judge_stack(|| export_pass(pass, &roots, Format::GlslEs)).unwrap();
            let compile = |stage, out: &Exported| {
                shadelab::gl::compile_shader(&gles.gl, stage, out.text().unwrap())
                    .unwrap_or_else(|e| panic!("{e:?}"))
            };
            let (v, f) = (compile(Stage::Vertex, &vs), compile(Stage::Fragment, &fs));
            if let Err(log) = shadelab::gl::link_program(&gles.gl, &[&v.shader, &f.shader]) {
                panic!("{}: {:?}", path.display(), log);
            }
        }
    }
}

fn exportable_text(src: &str, stage: Stage) -> Result<export::Exportable, ExportError> {
    let file = if stage == Stage::Vertex {
        "t.vert"
    } else {
        "t.frag"
    };
    let expanded = expand_text(Path::new(file), src.into(), &mut MemoryLoader::default()).unwrap();
    let v = validate::validate(&expanded, stage);
    export::exportable(&v, stage, Path::new(file))
}

#[test]
fn unchecked_and_error_shaders_are_refused_with_the_reason() {
    let error = "#version 330 core\nout vec4 c;\nvoid main() { c = vec3(1.0); }\n";
    match exportable_text(error, Stage::Fragment) {
        Err(ExportError::Rejected(why)) => assert!(why.contains("line 3"), "{why}"),
        other => panic!("{:?}", other.err()),
    }
    let unchecked = "#version 330 core\n#extension GL_ARB_gpu_shader5 : enable\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n";
    match exportable_text(unchecked, Stage::Fragment) {
        Err(e @ ExportError::Unchecked(_)) => {
            assert!(e.to_string().contains("GL_ARB_gpu_shader5"), "{e}")
        }
        other => panic!("{:?}", other.err()),
    }
    // `ok`, but checked with element 0 standing for `lights[i]`: the module
    // would read element 0 for every light, so it is not exported.
    let stand_in = "#version 330 core
struct Light { sampler2D map; };
uniform Light lights[2];
uniform int which;
out vec4 c;
void main() { c = texture(lights[which].map, vec2(0.5)); }
";
    match exportable_text(stand_in, Stage::Fragment) {
        Err(e @ ExportError::StandIn(_)) => assert!(e.to_string().contains("line 6"), "{e}"),
        other => panic!("{:?}", other.err()),
    }
}

#[test]
fn the_loose_uniforms_are_one_block_with_std140_offsets_in_the_sidecar() {
    let src = "#version 330 core
uniform vec3 tint;
uniform float gain;
uniform mat4 m;
uniform bool on;
uniform vec2 pair[2];
uniform sampler2D tex;
uniform sampler2D maps[2];
out vec4 c;
void main() {
    vec4 t = texture(tex, vec2(0.5)) + texture(maps[1], vec2(0.5));
    c = on ? m * vec4(tint * gain, 1.0) + t : vec4(pair[1], 0.0, 1.0);
}
";
    let e = validate::with_judge_stack(|| exportable_text(src, Stage::Fragment))
        .unwrap()
        .unwrap();
    let out = e.write(Format::Wgsl).unwrap();
    wgsl_validates(out.text().unwrap()).unwrap();
    let block = out
        .sidecar
        .uniforms
        .clone()
        .expect("the loose uniforms' block");
    assert_eq!((block.group, block.binding), (1, 0));
    let members: Vec<(&str, &str, u32)> = block
        .members
        .iter()
        .map(|m| (m.name.as_str(), m.glsl_type.as_str(), m.offset))
        .collect();
    assert_eq!(
        members,
        [
            ("tint", "vec3", 0),
            ("gain", "float", 12),
            ("m", "mat4", 16),
            ("on", "uint", 80),
            ("pair", "vec4[2]", 96),
        ]
    );
    assert_eq!(block.members[4].array_stride, Some(16));
    assert!(block.members[3].carried_as.is_some());
    assert!(block.members[4].carried_as.is_some());
    assert!(block.members[1].carried_as.is_none());
    assert_eq!(block.size, 128);
    let textures: Vec<(&str, &str, u32, Option<u32>)> = out
        .sidecar
        .textures
        .iter()
        .map(|t| {
            (
                t.name.as_str(),
                t.glsl_type.as_str(),
                t.binding,
                t.sampler_binding,
            )
        })
        .collect();
    // `maps[0]` is never read: dropped, as a driver drops it from the
    // active uniforms.
    assert_eq!(
        textures,
        [
            ("tex", "sampler2D", 1, Some(2)),
            ("maps[1]", "sampler2D", 3, Some(4)),
        ]
    );
    let json = out.sidecar_json();
    let back: export::sidecar::Sidecar = serde_json::from_str(&json).unwrap();
    assert_eq!(back, out.sidecar);
    // GLSL names the block and each combined sampler.
    let glsl = e.write(Format::Glsl330).unwrap();
    let block = glsl.sidecar.uniforms.clone().unwrap();
    let Some(export::sidecar::Target::Glsl { name }) = block.target else {
        panic!("no GLSL block name");
    };
    assert!(glsl.text().unwrap().contains(&name), "{name}");
}

#[test]
fn vertex_inputs_and_varyings_are_in_the_sidecar_at_their_locations() {
    let items = shipped();
    let vert = items
        .iter()
        .find(|i| i.path.ends_with("common.vert"))
        .unwrap();
    let e =
        validate::with_judge_stack(|| export::load(&vert.path, vert.stage, &vert.include_roots))
            .unwrap()
            .unwrap();
    let out = e.write(Format::Wgsl).unwrap();
    let inputs: Vec<(&str, u32)> = out
        .sidecar
        .inputs
        .iter()
        .map(|v| (v.name.as_str(), v.location))
        .collect();
    assert_eq!(
        inputs,
        [
            ("position", 0),
            ("normal", 1),
            ("tangent", 2),
            ("bitangent", 3),
            ("uv", 4)
        ]
    );
    let outputs: Vec<&str> = out
        .sidecar
        .outputs
        .iter()
        .map(|v| v.name.as_str())
        .collect();
    for name in [
        "worldPos",
        "TBN[0]",
        "TBN[1]",
        "TBN[2]",
        "texCoord",
        "lightSpacePos",
    ] {
        assert!(outputs.contains(&name), "{name} in {outputs:?}");
    }
    let block = out.sidecar.uniforms.unwrap();
    assert_eq!(block.group, 0);
}

#[test]
fn the_cli_writes_every_output_and_sidecar_and_refuses_broken_shaders() {
    let dir = tempfile::tempdir().unwrap();
    let status = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .arg("export")
        .arg("-o")
        .arg(dir.path())
        .arg(root().join("presets/flat.toml"))
        .output()
        .unwrap();
    assert!(status.status.success(), "{status:?}");
    for stage in ["vert", "frag"] {
        let name = if stage == "vert" { "common" } else { "flat" };
        for f in Format::ALL {
            let (code, sidecar) = export::file_names(name, Stage::from_short(stage).unwrap(), f);
            assert!(dir.path().join(&code).is_file(), "{code}");
            assert!(dir.path().join(&sidecar).is_file(), "{sidecar}");
        }
    }
    let broken = dir.path().join("broken.frag");
    std::fs::write(
        &broken,
        "#version 330 core\nout vec4 c;\nvoid main() { c = 1; }\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["export", "--to", "wgsl", "-o"])
        .arg(dir.path())
        .arg(&broken)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("not exported"));
    let missing = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["export", "-o"])
        .arg(dir.path())
        .arg(dir.path().join("nothing.frag"))
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(2), "{missing:?}");
}

#[test]
fn piglit_valid_cases_export_share_per_target() {
    let Some(dir) = std::env::var_os("SHADELAB_PIGLIT") else {
        say!(
            "SKIPPED: piglit export share: SHADELAB_PIGLIT is not set (.ci/run sets it to ../shared/corpus/piglit)"
        );
        return;
    };
    disable_mesa_cache();
    let dir = PathBuf::from(dir);
    let cases = corpus::read_manifest(&dir.join("manifest.tsv")).expect("the manifest reads");
    let valid: Vec<_> = cases
        .iter()
        .filter(|c| c.expect_pass && c.stage != Stage::Geometry)
        .collect();
    let scratch = tempfile::tempdir().unwrap();
    let check_spirv = spirv_val_available();
    let gles = gles::Gles::new().ok();
    let mut refused: BTreeMap<String, usize> = BTreeMap::new();
    let mut clean: BTreeMap<Format, usize> = BTreeMap::new();
    let mut proven: BTreeMap<Format, usize> = BTreeMap::new();
    // Each target on its own: one back end's refusal is not another's.
    let outputs = validate::with_judge_stack(|| {
        valid
            .iter()
            .map(|c| {
                export::load(&dir.join(&c.path), c.stage, &[])
                    .map(|e| Format::ALL.map(|f| e.write(f)).to_vec())
            })
            .collect::<Vec<_>>()
    })
    .unwrap();
    let mut failed: BTreeMap<Format, Vec<String>> = BTreeMap::new();
    for (case, result) in valid.iter().zip(outputs) {
        let outs = match result {
            Ok(outs) => outs,
            Err(e) => {
                let kind = match e {
                    ExportError::Unchecked(_) => "unchecked",
                    ExportError::Rejected(_) => "rejected by naga's path",
                    _ => {
                        say!("  {}: {e}", case.path.display());
                        "refused"
                    }
                };
                *refused.entry(kind.into()).or_default() += 1;
                continue;
            }
        };
        for (f, out) in Format::ALL.into_iter().zip(outs) {
            let out = match out {
                Ok(out) => out,
                Err(e) => {
                    failed
                        .entry(f)
                        .or_default()
                        .push(format!("{}: {e}", case.path.display()));
                    continue;
                }
            };
            *clean.entry(out.format).or_default() += 1;
            let name = case
                .path
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned();
            let ok = match out.format {
                Format::Wgsl => wgsl_validates(out.text().unwrap()).is_ok(),
                Format::Spv => {
                    check_spirv && spirv_validates(&out.bytes(), scratch.path(), &name).is_ok()
                }
                Format::GlslEs => gles
                    .as_ref()
                    .is_some_and(|g| gles_compiles(g, case.stage, out.text().unwrap()).is_ok()),
                _ => false,
            };
            if ok {
                *proven.entry(out.format).or_default() += 1;
            }
        }
    }
    let n = valid.len();
    let pct = |k: usize| 100.0 * k as f64 / n as f64;
    say!("piglit export share: {n} valid vertex and fragment cases");
    for (kind, k) in &refused {
        say!("  not exported ({kind}): {k}");
    }
    for f in Format::ALL {
        let c = clean.get(&f).copied().unwrap_or(0);
        let p = proven.get(&f).copied().unwrap_or(0);
        let judge = match f {
            Format::Wgsl => format!(", passes naga's wgsl-in {p} ({:.1}%)", pct(p)),
            Format::Spv => format!(", passes spirv-val {p} ({:.1}%)", pct(p)),
            Format::GlslEs => format!(", compiles in GLES 3 {p} ({:.1}%)", pct(p)),
            _ => String::new(),
        };
        say!("  {f}: exported {c}/{n} ({:.1}%){judge}", pct(c));
        for why in failed.get(&f).into_iter().flatten() {
            say!("    not exported: {why}");
        }
    }
    // Whatever exports must pass its judge.
    for f in [Format::Wgsl, Format::Spv, Format::GlslEs] {
        let judged = match f {
            Format::Spv => check_spirv,
            Format::GlslEs => gles.is_some(),
            _ => true,
        };
        if judged {
            assert_eq!(
                proven.get(&f),
                clean.get(&f),
                "{f}: every export passes its judge"
            );
        }
    }
}

/// The exported GLSL 330 stages of a program, linked by the GL driver,
/// and each block member's offset as the driver lays it out (std140).
fn driver_offsets(
    gl: &std::rc::Rc<glow::Context>,
    vs: &Exported,
    fs: &Exported,
) -> Vec<(String, String, u32, i32)> {
    use glow::HasContext;
    let compile = |stage, out: &Exported| {
        shadelab::gl::compile_shader(gl, stage, out.text().unwrap())
            .unwrap_or_else(|e| panic!("{e:?}\n{}", out.text().unwrap()))
    };
    let (v, f) = (compile(Stage::Vertex, vs), compile(Stage::Fragment, fs));
    let linked =
        shadelab::gl::link_program(gl, &[&v.shader, &f.shader]).unwrap_or_else(|e| panic!("{e:?}"));
    let program = linked.program.raw();
    let mut found = Vec::new();
    for out in [vs, fs] {
        let Some(block) = &out.sidecar.uniforms else {
            continue;
        };
        let Some(export::sidecar::Target::Glsl { name }) = &block.target else {
            panic!("no GLSL name for the block");
        };
        // naga: `uniform NAME { Uniforms INSTANCE; };`
        let text = out.text().unwrap();
        let decl = text
            .lines()
            .find(|l| l.contains(&format!("uniform {name} {{")))
            .expect("the block's declaration");
        let instance = decl
            .split_once('{')
            .and_then(|(_, body)| body.split(';').next())
            .and_then(|member| member.split_whitespace().last())
            .map(str::to_string)
            .expect("the block's member");
        // SAFETY: the context is current and the program linked.
        unsafe {
            let index = gl
                .get_uniform_block_index(program, name)
                .unwrap_or_else(|| panic!("block {name} is not active"));
            let size = gl.get_active_uniform_block_parameter_i32(
                program,
                index,
                glow::UNIFORM_BLOCK_DATA_SIZE,
            );
            assert!(size as u32 <= block.size, "{name}: {size} > {}", block.size);
            for m in &block.members {
                let gl_name = if m.array_stride.is_some() {
                    format!("{instance}.{}[0]", m.name)
                } else {
                    format!("{instance}.{}", m.name)
                };
                // A struct's fields, at the struct's offset plus theirs.
                let mut names = vec![(gl_name.clone(), m.name.clone(), m.offset)];
                for f in &m.fields {
                    names.push((
                        format!("{gl_name}.{}", f.name),
                        format!("{}.{}", m.name, f.name),
                        m.offset + f.offset,
                    ));
                    for g in &f.fields {
                        names.push((
                            format!("{gl_name}.{}.{}", f.name, g.name),
                            format!("{}.{}.{}", m.name, f.name, g.name),
                            m.offset + f.offset + g.offset,
                        ));
                    }
                }
                for (gl_name, ours, at) in names {
                    let Some(Some(u)) = gl
                        .get_uniform_indices(program, &[&gl_name])
                        .first()
                        .copied()
                    else {
                        continue; // not active (or a struct itself): nothing to compare
                    };
                    let offset =
                        gl.get_active_uniforms_parameter(program, &[u], glow::UNIFORM_OFFSET)[0];
                    found.push((name.clone(), ours, at, offset));
                }
            }
        }
    }
    found
}

/// The GL driver lays out every exported block as the sidecar says: the
/// offsets a user would write at are the driver's own (std140), for the
/// presets' programs and for the types the export carries differently
/// (bools, small arrays, `mat2`).
#[test]
fn the_driver_places_every_block_member_at_the_sidecars_offset() {
    disable_mesa_cache();
    let ctx =
        shadelab::platform::headless::HeadlessGl::new(shadelab::platform::headless::Profile::Core)
            .expect("a headless GL 3.3 context");
    let gl = ctx.gl();
    let mut programs: Vec<(Exported, Exported)> = Vec::new();
    for preset in ["blinn_phong", "flat", "pbr", "reflection", "shadow"] {
        let preset =
            shadelab::preset::Preset::load(root().join(format!("presets/{preset}.toml"))).unwrap();
        let roots = preset.include_roots();
        for pass in &preset.passes {
            let [vs, fs] = validate::with_judge_stack(|| {
                [
                    (&pass.vertex, Stage::Vertex),
                    (&pass.fragment, Stage::Fragment),
                ]
                .map(|(p, s)| {
                    export::load(p, s, &roots)
                        .and_then(|e| e.write(Format::Glsl330))
                        .unwrap()
                })
            })
            .unwrap();
            programs.push((vs, fs));
        }
    }
    let vert = "#version 330 core\nlayout(location = 0) in vec2 p;\nuniform float scale;\nvoid main() { gl_Position = vec4(p * scale, 0.0, 1.0); }\n";
    let frag = "#version 330 core
struct Falloff { float constant; float linear; float exponent; };
struct Spot { vec3 position; vec3 direction; float cutOff; vec3 color; Falloff falloff; };
uniform Spot spot;
uniform Spot spots[2];
uniform vec3 tint;
uniform float weights[3];
uniform mat2 rot;
uniform bool on;
uniform bvec2 flags;
uniform vec2 offsets[2];
uniform float gain;
out vec4 c;
void main() {
    vec2 r = rot * offsets[1];
    float w = weights[0] + weights[2];
    vec3 s = spot.color * spot.falloff.linear + spots[1].direction * spots[1].falloff.exponent;
    c = (on && flags.y) ? vec4(tint * w * gain + s, r.x) : vec4(r, spot.cutOff, 1.0);
}
";
    let [vs, fs] = validate::with_judge_stack(|| {
        [(vert, Stage::Vertex), (frag, Stage::Fragment)].map(|(src, s)| {
            let e = exportable_text(src, s).unwrap();
            // The struct copies are valid WGSL too.
            wgsl_validates(e.write(Format::Wgsl).unwrap().text().unwrap()).unwrap();
            e.write(Format::Glsl330).unwrap()
        })
    })
    .unwrap();
    programs.push((vs, fs));
    let mut compared = 0;
    let mut wrong = Vec::new();
    for (vs, fs) in &programs {
        for (block, member, ours, driver) in driver_offsets(gl, vs, fs) {
            compared += 1;
            if ours as i32 != driver {
                wrong.push(format!("{block}.{member}: sidecar {ours}, driver {driver}"));
            }
        }
    }
    say!("block members compared with the driver's offsets: {compared}");
    assert!(compared >= 40, "{compared}");
    let struct_fields = programs.last().is_some_and(|(_, fs)| {
        fs.sidecar.uniforms.as_ref().is_some_and(|b| {
            b.members
                .iter()
                .any(|m| m.name == "spot" && !m.fields.is_empty())
        })
    });
    assert!(struct_fields, "the struct's fields are in the sidecar");
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The strongest proof: the five presets drawn by the renderer with the
/// exported GLSL 330 programs in place of the originals, the renderer
/// feeding each exported block (per its sidecar) from the values it gives
/// the loose uniforms, match the originals within 1/255 per channel.
/// The two stages of a preset's pass, exported to `format`.
fn export_pass(pass: &shadelab::preset::Pass, roots: &[PathBuf], format: Format) -> [Exported; 2] {
    [
        (&pass.vertex, Stage::Vertex),
        (&pass.fragment, Stage::Fragment),
    ]
    .map(|(p, s)| {
        export::load(p, s, roots)
            .and_then(|e| e.write(format))
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
    })
}

/// A preset drawn twice, 320×180, top row first: with its own programs and
/// with programs linked from its exported GLSL 330 stages, fed through the
/// loose uniforms' blocks per the sidecars; `overrides` set by name in both.
fn draw_original_and_exported(
    gl: &std::rc::Rc<glow::Context>,
    preset: &shadelab::preset::Preset,
    overrides: &[(&str, Vec<f32>)],
) -> (Vec<u8>, Vec<u8>) {
    use shadelab::gl::{Framebuffer, TextureFormat};
    use shadelab::glsl::source::{FsLoader, Rooted};
    use shadelab::render::Renderer;
    use shadelab::render::program::{self, Prepared};
    let name = &preset.name;
    let (width, height) = (320, 180);
    let roots = preset.include_roots();
    let stages: Vec<(Prepared, Exported, Exported)> = validate::with_judge_stack(|| {
        preset
            .passes
            .iter()
            .map(|pass| {
                let mut loader = Rooted {
                    loader: &mut FsLoader,
                    roots: &roots,
                };
                let prepared = program::prepare(&pass.vertex, &pass.fragment, &mut loader)
                    .unwrap_or_else(|e| panic!("{e}"));
                let [vs, fs] = export_pass(pass, &roots, Format::Glsl330);
                (prepared, vs, fs)
            })
            .collect()
    })
    .unwrap();
    let draw = |renderer: &mut Renderer| {
        renderer.clock = Some((0.0, 0));
        for (uniform, values) in overrides {
            renderer.set_override(uniform, Some(values.clone()));
        }
        let target = Framebuffer::color_depth(gl, width, height, TextureFormat::Rgba8).unwrap();
        renderer.render(Some(&target), width, height);
        target.read_rgba8_top_down()
    };
    let mut original = Renderer::new(gl, preset, Default::default(), &mut FsLoader).unwrap();
    let before = draw(&mut original);
    let programs = stages
        .iter()
        .map(|(prepared, vs, fs)| {
            program::link_exported(gl, prepared, vs, fs).unwrap_or_else(|e| panic!("{e:?}"))
        })
        .collect::<Vec<_>>();
    // The values really go through the blocks: every program has one,
    // and the engine's semantic values are block members there.
    for p in &programs {
        assert!(!p.blocks.is_empty(), "{name}: no block to feed");
        assert!(
            p.table
                .semantic
                .iter()
                .any(|(_, slot, _)| matches!(slot, shadelab::render::semantic::Slot::Block(_))),
            "{name}: no semantic value in a block"
        );
    }
    let mut exported = Renderer::pane(&original, preset, programs, None).unwrap();
    let after = draw(&mut exported);
    (before, after)
}

/// Asserts two pictures equal within 1/255 and the first one not empty.
fn assert_same_picture(name: &str, before: &[u8], after: &[u8]) {
    let worst = before
        .iter()
        .zip(after)
        .map(|(a, b)| a.abs_diff(*b))
        .max()
        .unwrap_or(0);
    let differing = before
        .iter()
        .zip(after)
        .filter(|(a, b)| a.abs_diff(**b) > 1)
        .count();
    let lit = before.chunks(4).filter(|p| p[..3] != before[..3]).count();
    say!(
        "{name}: exported GLSL 330 vs original: worst channel difference {worst}/255, {differing} channels past 1/255, {lit} pixels differ from the corner"
    );
    assert!(lit > 100, "{name}: the picture is empty");
    assert!(
        worst <= 1,
        "{name}: {differing} channels differ by more than 1/255 (worst {worst})"
    );
}

fn headless_core() -> shadelab::platform::headless::HeadlessGl {
    shadelab::platform::headless::HeadlessGl::new(shadelab::platform::headless::Profile::Core)
        .expect("a headless GL 3.3 context")
}

#[test]
fn the_presets_render_the_same_from_their_exported_glsl_330_programs() {
    disable_mesa_cache();
    let ctx = headless_core();
    for name in ["blinn_phong", "flat", "pbr", "reflection", "shadow"] {
        let preset =
            shadelab::preset::Preset::load(root().join(format!("presets/{name}.toml"))).unwrap();
        let (before, after) = draw_original_and_exported(ctx.gl(), &preset, &[]);
        assert_same_picture(name, &before, &after);
    }
}

/// Struct uniforms (`uniform Light key;`, `uniform Light fill[2];`) travel
/// in the exported block as std140 structs; the renderer feeds each field
/// under GL's name (`key.color`, `fill[1].direction`), so values set by
/// name light the exported picture as they light the original.
#[test]
fn struct_uniforms_render_the_same_from_the_exported_block() {
    disable_mesa_cache();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("lights.frag"),
        "#version 330 core
in vec3 worldPos;
in mat3 TBN;
in vec2 texCoord;
struct Light {
    vec3 color;
    float intensity;
    vec3 direction;
};
uniform Light key;
uniform Light fill[2];
out vec4 fragColor;
vec3 lambert(Light l, vec3 n)
{
    return l.color * l.intensity * max(dot(normalize(l.direction), n), 0.0);
}
void main()
{
    vec3 n = normalize(TBN[2]);
    vec3 c = lambert(key, n);
    for (int i = 0; i < 2; i++)
        c += lambert(fill[i], n);
    fragColor = vec4(c, 1.0);
}
",
    )
    .unwrap();
    let common = root().join("shaders/common.vert");
    std::fs::write(
        dir.path().join("lights.toml"),
        format!(
            "name = \"Struct lights\"\n[[pass]]\nkind = \"forward\"\nvertex = {:?}\nfragment = \"lights.frag\"\n[camera]\ntarget = [0, 0, 0]\ndistance = 4\n[[object]]\nshape = \"sphere\"\nradius = 1\n",
            common.display().to_string()
        ),
    )
    .unwrap();
    let preset = shadelab::preset::Preset::load(dir.path().join("lights.toml")).unwrap();
    let ctx = headless_core();
    let overrides = [
        ("key.color", vec![1.0, 0.6, 0.3]),
        ("key.intensity", vec![0.8]),
        ("key.direction", vec![0.3, 1.0, 0.5]),
        ("fill[0].color", vec![0.1, 0.3, 0.9]),
        ("fill[0].intensity", vec![0.5]),
        ("fill[0].direction", vec![-1.0, 0.2, 0.3]),
        ("fill[1].color", vec![0.2, 0.9, 0.2]),
        ("fill[1].intensity", vec![0.4]),
        ("fill[1].direction", vec![0.0, -1.0, 1.0]),
    ];
    let (before, after) = draw_original_and_exported(ctx.gl(), &preset, &overrides);
    // The values set by name light the original: the sphere's centre is
    // lit by the key light (red above its blue), not black.
    let centre = 4 * (90 * 320 + 160);
    assert!(
        before[centre] > 60 && before[centre] > before[centre + 2],
        "{:?}",
        &before[centre..centre + 4]
    );
    assert_same_picture("struct lights", &before, &after);
}

/// `check --portable`: the shipped shaders are portable to WebGPU, WebGL 2
/// and Vulkan 1.0; `double` is beyond every baseline, at the user's line;
/// a back end's refusal names its target alone.
#[test]
fn portable_warnings_name_the_target_and_the_shipped_shaders_have_none() {
    use shadelab::check::Checker;
    use shadelab::diag::Origin;
    let portable = |checker: &mut Checker, path: &Path, stage| {
        let r = checker.check_file(path, stage, false);
        assert_eq!(r.verdict, validate::Verdict::Ok, "{}", path.display());
        r.diagnostics
            .into_iter()
            .filter(|d| d.origin == Origin::Portable)
            .collect::<Vec<_>>()
    };
    let dir = tempfile::tempdir().unwrap();
    let double = dir.path().join("double.frag");
    std::fs::write(
        &double,
        "#version 400 core\nuniform double d;\nout vec4 c;\nvoid main() { c = vec4(float(d)); }\n",
    )
    .unwrap();
    let fallthrough = dir.path().join("fall.frag");
    std::fs::write(
        &fallthrough,
        "#version 330 core\nout vec4 c;\nuniform int k;\nvoid main() {\n    switch (k) { case 0: c = vec4(1.0); case 1: c += vec4(0.5); break; default: c = vec4(0.0); }\n}\n",
    )
    .unwrap();
    let items = shipped();
    validate::with_judge_stack(|| {
        let mut checker = Checker::new(false).portable(true);
        for i in &items {
            let mut checker = Checker::new(false)
                .portable(true)
                .with_include_roots(i.include_roots.clone());
            let found = portable(&mut checker, &i.path, i.stage);
            assert!(found.is_empty(), "{}: {found:#?}", i.path.display());
        }
        let d = portable(&mut checker, &double, Stage::Fragment);
        let baseline = d
            .iter()
            .find(|d| d.message.contains("beyond the baseline"))
            .unwrap_or_else(|| panic!("{d:#?}"));
        assert_eq!(baseline.line(), Some(2), "{baseline:?}");
        assert!(baseline.message.starts_with("WebGPU, WebGL 2, Vulkan 1.0:"));
        assert!(
            baseline.message.contains("`double`"),
            "{}",
            baseline.message
        );
        assert!(!baseline.message.contains("naga::"), "{}", baseline.message);
        let f = portable(&mut checker, &fallthrough, Stage::Fragment);
        assert_eq!(f.len(), 1, "{f:#?}");
        assert!(f[0].message.starts_with("WebGPU:"), "{}", f[0].message);
        // Clip distances are exported as the built-in, beyond every
        // baseline: named in GLSL's words at the user's first write.
        let clip = root().join("tests/shaders/tutorial/27_clip_plane.vert");
        let c = portable(&mut checker, &clip, Stage::Vertex);
        let baseline = c
            .iter()
            .find(|d| d.message.contains("beyond the baseline"))
            .unwrap_or_else(|| panic!("{c:#?}"));
        assert!(
            baseline.message.contains("`gl_ClipDistance`"),
            "{}",
            baseline.message
        );
        assert_eq!(baseline.line(), Some(17), "{baseline:?}");
    })
    .unwrap();
}

/// The tutorial-style shaders (structs of lights, deferred lighting,
/// particles, …): whatever exports passes its judge.
#[test]
fn every_tutorial_shader_export_passes_its_judge() {
    disable_mesa_cache();
    let (items, _) = job::collect(&[root().join("tests/shaders/tutorial")], None, &[]).unwrap();
    assert!(items.len() >= 20, "{}", items.len());
    let scratch = tempfile::tempdir().unwrap();
    let check_spirv = spirv_val_available();
    // A shader checked with a stand-in element is refused (its module would
    // not mean the source); any other refusal is a failure.
    let mut stand_ins = 0;
    let outputs = validate::with_judge_stack(|| {
        items
            .iter()
            .map(|i| match export::load(&i.path, i.stage, &i.include_roots) {
                Ok(e) => [Format::Wgsl, Format::Spv, Format::GlslEs]
                    .map(|f| e.write(f))
                    .to_vec(),
                Err(ExportError::StandIn(_)) => {
                    stand_ins += 1;
                    Vec::new()
                }
                // naga has no geometry stage: refused, as `export` says.
                Err(ExportError::Geometry) if i.stage == Stage::Geometry => Vec::new(),
                Err(e) => panic!("{}: {e}", i.path.display()),
            })
            .collect::<Vec<_>>()
    })
    .unwrap();
    assert!(
        stand_ins * 4 < items.len(),
        "{stand_ins} of {}",
        items.len()
    );
    let gles = gles::Gles::new().expect("a GLES 3 context");
    let mut failures = Vec::new();
    let mut judged = 0;
    for (item, outs) in items.iter().zip(outputs) {
        let name = item
            .path
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        for out in outs.into_iter().flatten() {
            let verdict = match out.format {
                Format::Wgsl => wgsl_validates(out.text().unwrap()),
                Format::Spv if check_spirv => spirv_validates(&out.bytes(), scratch.path(), &name),
                Format::GlslEs => gles_compiles(&gles, item.stage, out.text().unwrap()),
                _ => Ok(()),
            };
            judged += 1;
            if let Err(e) = verdict {
                failures.push(format!("{name} as {}: {e}", out.format));
            }
        }
    }
    say!(
        "tutorial shaders: {judged} exports judged, {stand_ins} not exported (a stand-in element)"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// What a target's back end refuses is placed where the shader first uses
/// it, from the typed refusal (a missing GLSL ES feature, a built-in ES
/// lacks), not at the top of the file.
#[test]
fn a_back_ends_refusal_is_at_the_users_line() {
    // (source, stage, the warning's words, its line)
    let es = "WebGL 2: naga's glsl-es back end";
    let (v, f) = (Stage::Vertex, Stage::Fragment);
    for (src, stage, words, line) in [
        (
            "#version 330 core\nnoperspective in vec2 uv;\nout vec4 c;\nvoid main()\n{\n    c = vec4(uv, 0.0, 1.0);\n}\n",
            f,
            es,
            2,
        ),
        (
            "#version 330 core\nout vec4 c;\nvoid main()\n{\n    float odd = float(gl_PrimitiveID % 2);\n    c = vec4(odd);\n}\n",
            f,
            es,
            5,
        ),
        // WGSL's refusal of a fall-through case, found in the IR, at the `switch`.
        (
            "#version 330 core\nuniform int mode;\nout vec4 c;\nvoid main()\n{\n    c = vec4(0.0);\n    switch (mode) {\n    case 0:\n        c.r = 1.0;\n    case 1:\n        c.g = 1.0;\n        break;\n    default:\n        break;\n    }\n}\n",
            f,
            "fall-through",
            7,
        ),
        // WGSL's refusal of `gl_PointSize`, at the shader's write of it.
        (
            "#version 330 core\nin vec3 p;\nvoid main()\n{\n    gl_Position = vec4(p, 1.0);\n    gl_PointSize = 4.0;\n}\n",
            v,
            "gl_PointSize",
            6,
        ),
    ] {
        let file = if stage == v { "t.vert" } else { "t.frag" };
        let expanded =
            expand_text(Path::new(file), src.into(), &mut MemoryLoader::default()).unwrap();
        let warnings = validate::with_judge_stack(|| {
            let judged = validate::validate(&expanded, stage);
            export::portable::warnings(&judged, &expanded, stage)
        })
        .unwrap();
        let found = warnings
            .iter()
            .find(|d| d.message.contains(words))
            .unwrap_or_else(|| panic!("{warnings:#?}"));
        assert_eq!(found.line(), Some(line), "{found:?}");
    }
}

/// `gl_ClipDistance` is a private array in naga's module (the bridge's
/// rule); the export makes it the clip-distance built-in again. Proof by
/// rendering: with GL_CLIP_DISTANCE0 and 1 enabled, the exported GLSL 330
/// program clips exactly the pixels the original does, and it does clip:
/// the pixels where either plane is negative keep the clear colour.
#[test]
fn exported_clip_distances_clip_the_pixels_the_original_clips() {
    use glow::HasContext;
    use shadelab::gl::{Framebuffer, TextureFormat, compile_shader, link_program};
    use shadelab::platform::headless::{HeadlessGl, Profile};
    disable_mesa_cache();
    let vertex = "#version 330 core
layout(location = 0) in vec2 position;
uniform vec4 plane;
out vec2 uv;
out float gl_ClipDistance[2];
void main() {
    uv = position * 0.5 + 0.5;
    gl_Position = vec4(position, 0.0, 1.0);
    gl_ClipDistance[0] = dot(vec4(position, 0.0, 1.0), plane);
    gl_ClipDistance[1] = position.y + 0.5;
}
";
    let fragment = "#version 330 core
in vec2 uv;
uniform vec3 tint;
out vec4 colour;
void main() { colour = vec4(uv * tint.xy, tint.z, 1.0); }
";
    let export = |src: &str, stage: Stage| {
        validate::with_judge_stack(|| {
            exportable_text(src, stage)
                .and_then(|e| e.write(Format::Glsl330))
                .unwrap_or_else(|e| panic!("{e}"))
        })
        .unwrap()
    };
    let (vs, fs) = (
        export(vertex, Stage::Vertex),
        export(fragment, Stage::Fragment),
    );
    assert!(
        !vs.sidecar
            .notes
            .iter()
            .any(|n| n.contains("gl_ClipDistance")),
        "{:?}",
        vs.sidecar.notes
    );
    let Ok(ctx) = HeadlessGl::new(Profile::Core) else {
        say!("SKIPPED: clip distances in the export: no headless GL");
        return;
    };
    let gl = ctx.gl();
    let program = |v: &str, f: &str| {
        let v = compile_shader(gl, Stage::Vertex, v).expect("the vertex stage compiles");
        let f = compile_shader(gl, Stage::Fragment, f).expect("the fragment stage compiles");
        link_program(gl, &[&v.shader, &f.shader])
            .expect("the program links")
            .program
    };
    let (plane, tint) = ([1.0f32, 0.0, 0.0, 0.25], [1.0f32, 0.5, 0.25]);
    let original = program(vertex, fragment);
    let exported = program(vs.text().unwrap(), fs.text().unwrap());
    let (width, height) = (64u32, 64u32);
    // SAFETY: plain GL calls on the current context, on objects made here.
    let draw = |p: &shadelab::gl::Program, blocks: &[(&Exported, &[f32])]| unsafe {
        let target = Framebuffer::color_depth(gl, width, height, TextureFormat::Rgba8).unwrap();
        gl.bind_framebuffer(glow::FRAMEBUFFER, Some(target.raw()));
        gl.viewport(0, 0, width as i32, height as i32);
        gl.clear_color(0.0, 0.0, 0.0, 1.0);
        gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
        gl.enable(glow::CLIP_DISTANCE0);
        gl.enable(glow::CLIP_DISTANCE0 + 1);
        gl.use_program(Some(p.raw()));
        let mut buffers = Vec::new();
        if blocks.is_empty() {
            let at = |n: &str| gl.get_uniform_location(p.raw(), n);
            gl.uniform_4_f32_slice(at("plane").as_ref(), &plane);
            gl.uniform_3_f32_slice(at("tint").as_ref(), &tint);
        }
        for (point, (out, values)) in blocks.iter().enumerate() {
            let block = out.sidecar.uniforms.as_ref().expect("a uniforms block");
            let Some(shadelab::export::sidecar::Target::Glsl { name }) = &block.target else {
                panic!("no GLSL block name: {block:?}");
            };
            let index = gl
                .get_uniform_block_index(p.raw(), name)
                .expect("the block is in the program");
            let mut bytes = vec![0u8; block.size as usize];
            let offset = block.members[0].offset as usize;
            for (k, v) in values.iter().enumerate() {
                bytes[offset + 4 * k..offset + 4 * k + 4].copy_from_slice(&v.to_le_bytes());
            }
            let buffer = gl.create_buffer().unwrap();
            gl.bind_buffer(glow::UNIFORM_BUFFER, Some(buffer));
            gl.buffer_data_u8_slice(glow::UNIFORM_BUFFER, &bytes, glow::STATIC_DRAW);
            gl.uniform_block_binding(p.raw(), index, point as u32);
            gl.bind_buffer_base(glow::UNIFORM_BUFFER, point as u32, Some(buffer));
            buffers.push(buffer);
        }
        let quad: [f32; 12] = [
            -1.0, -1.0, 1.0, -1.0, 1.0, 1.0, -1.0, -1.0, 1.0, 1.0, -1.0, 1.0,
        ];
        let vao = gl.create_vertex_array().unwrap();
        let vbo = gl.create_buffer().unwrap();
        gl.bind_vertex_array(Some(vao));
        gl.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
        let bytes: Vec<u8> = quad.iter().flat_map(|v| v.to_le_bytes()).collect();
        gl.buffer_data_u8_slice(glow::ARRAY_BUFFER, &bytes, glow::STATIC_DRAW);
        gl.enable_vertex_attrib_array(0);
        gl.vertex_attrib_pointer_f32(0, 2, glow::FLOAT, false, 8, 0);
        gl.draw_arrays(glow::TRIANGLES, 0, 6);
        let pixels = target.read_rgba8();
        gl.delete_vertex_array(vao);
        gl.delete_buffer(vbo);
        for b in buffers {
            gl.delete_buffer(b);
        }
        gl.disable(glow::CLIP_DISTANCE0);
        gl.disable(glow::CLIP_DISTANCE0 + 1);
        pixels
    };
    let before = draw(&original, &[]);
    let after = draw(&exported, &[(&vs, &plane), (&fs, &tint)]);
    // Pixel centres in normalised device coordinates: a plane is negative
    // left of x = -0.25 or below y = -0.5, where nothing may be drawn.
    let mut clipped = 0;
    let mut drawn = 0;
    for y in 0..height {
        for x in 0..width {
            let i = 4 * (y * width + x) as usize;
            let ndc = |c: u32, n: u32| (c as f32 + 0.5) / n as f32 * 2.0 - 1.0;
            let (px, py) = (ndc(x, width), ndc(y, height));
            let inside = px + 0.25 > 0.0 && py + 0.5 > 0.0;
            let a = &before[i..i + 4];
            let b = &after[i..i + 4];
            assert!(
                a.iter().zip(b).all(|(p, q)| p.abs_diff(*q) <= 1),
                "pixel ({x}, {y}): original {a:?}, exported {b:?}"
            );
            if inside {
                assert_ne!(&a[..3], &[0, 0, 0], "pixel ({x}, {y}) should be drawn");
                drawn += 1;
            } else {
                assert_eq!(&a[..3], &[0, 0, 0], "pixel ({x}, {y}) should be clipped");
                clipped += 1;
            }
        }
    }
    say!("clip distances: {drawn} pixels drawn, {clipped} clipped, original and export alike");
}

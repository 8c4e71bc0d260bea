//! The full check of each shipped shader (include expansion + preprocessor,
//! syntax tree and typed checker + bridge + lint + naga parse + validate),
//! side by side with a Mesa compile of the same
//! expanded source in a headless context and, when installed, one
//! `glslangValidator` process per check. Last, an interleaved table: the
//! check and Mesa's compile of each shader one after the other in every
//! round (`SHADELAB_BENCH_NO_INTERLEAVED=1` leaves it out).
//!
//! Run: `cargo bench --bench check`. Figures go to docs/BENCHMARKS.md.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;

use criterion::{Criterion, criterion_group};

use shadelab::glsl::source::{self, FsLoader};
use shadelab::glsl::validate;
use shadelab::platform::headless::{self, HeadlessGl};
use shadelab::stage::Stage;

/// The allocator the `shadelab` command runs with (src/main.rs), so that the
/// check is measured as a user's `check` and workbench run it.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn shipped_shaders() -> Vec<(PathBuf, Stage)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut files: Vec<(PathBuf, Stage)> = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok().map(|e| e.path()))
                .filter_map(|p| Stage::from_path(&p).map(|s| (p, s)))
                .collect()
        })
        .unwrap_or_default();
    files.sort_by(|a, b| a.0.cmp(&b.0));
    files
}

fn has_glslang() -> bool {
    Command::new("glslangValidator")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

fn bench(c: &mut Criterion) {
    // SAFETY: set before any GL context exists.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let gl = HeadlessGl::new(headless::Profile::Core).ok();
    let glslang = has_glslang();
    let tmp = std::env::temp_dir().join(format!("shadelab-bench-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&tmp);
    for (path, stage) in shipped_shaders() {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let expanded = match source::expand(&path, &mut FsLoader) {
            Ok(e) => e,
            Err(_) => continue,
        };
        let mut group = c.benchmark_group(name.clone());
        group.bench_function("full check (tree+checker+bridge+lint+naga)", |b| {
            b.iter(|| black_box(validate::validate(black_box(&expanded), stage).verdict))
        });
        let tokens = shadelab::glsl::token::tokenize(&expanded.text);
        let bridged = shadelab::glsl::bridge::bridge(&expanded.text, stage);
        group.bench_function("preprocess+tree+checker alone", |b| {
            b.iter(|| {
                let pp = shadelab::glsl::preprocess::preprocess(
                    black_box(&expanded.text),
                    &tokens,
                    &bridged.defines,
                )
                .ok();
                let parsed = pp.as_deref().map(shadelab::glsl::syntax::parse_recovering);
                black_box(
                    shadelab::glsl::check::diagnostics(&expanded, parsed.as_ref(), &bridged, stage)
                        .errors
                        .len(),
                )
            })
        });
        group.bench_function("bridge+parse+validate (no lint)", |b| {
            b.iter(|| {
                let bridged = shadelab::glsl::bridge::bridge(black_box(&expanded.text), stage);
                black_box(validate::run_naga(&bridged, stage).is_ok())
            })
        });
        group.bench_function("naga incl. reading + includes", |b| {
            b.iter(|| {
                let e = source::expand(black_box(&path), &mut FsLoader).unwrap();
                black_box(validate::validate(&e, stage).verdict)
            })
        });
        if let Some(gl) = &gl {
            group.bench_function("mesa compile", |b| {
                b.iter(|| {
                    black_box(shadelab::gl::compile_shader(gl.gl(), stage, &expanded.text).is_ok())
                })
            });
        }
        if glslang {
            // glslang reads GL GLSL as is; give it the expanded text (no #include).
            let file = tmp.join(&name);
            std::fs::write(&file, &expanded.text).unwrap();
            group.sample_size(20);
            group.bench_function("glslangValidator process", |b| {
                b.iter(|| black_box(Command::new("glslangValidator").arg(&file).output().is_ok()))
            });
        }
        group.finish();
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

criterion_group!(benches, bench);

/// The full check and Mesa's compile of each shipped shader, one after the
/// other in every round, timed per call: a slow spell of this shared VM
/// then slows both sides alike, where criterion's groups (seconds apart)
/// can differ by ±10 % from run to run. Prints the medians and their ratio.
fn interleaved() {
    const ROUNDS: usize = 600;
    let Ok(gl) = HeadlessGl::new(headless::Profile::Core) else {
        println!("interleaved: no GL context, skipped");
        return;
    };
    println!("interleaved, {ROUNDS} rounds: shader, full check median, Mesa compile median, ratio");
    for (path, stage) in shipped_shaders() {
        let Ok(expanded) = source::expand(&path, &mut FsLoader) else {
            continue;
        };
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let (mut ours, mut mesa) = (Vec::new(), Vec::new());
        for round in 0..ROUNDS + 20 {
            let t0 = std::time::Instant::now();
            black_box(validate::validate(black_box(&expanded), stage).verdict);
            let t1 = std::time::Instant::now();
            black_box(shadelab::gl::compile_shader(gl.gl(), stage, &expanded.text).is_ok());
            let t2 = std::time::Instant::now();
            // The first rounds warm both up.
            if round >= 20 {
                ours.push((t1 - t0).as_secs_f64() * 1e3);
                mesa.push((t2 - t1).as_secs_f64() * 1e3);
            }
        }
        let (a, b) = (median(&mut ours), median(&mut mesa));
        println!(
            "  {:<20} {a:.3} ms  {b:.3} ms  {:.3}",
            path.file_name().unwrap().to_string_lossy(),
            a / b
        );
    }
}

// On a judge stack, as `check`, `render` and the reload worker judge.
fn main() {
    validate::with_judge_stack(|| {
        benches();
        Criterion::default().configure_from_args().final_summary();
        if std::env::var_os("SHADELAB_BENCH_NO_INTERLEAVED").is_none() {
            interleaved();
        }
    })
    .expect("a judge thread");
}

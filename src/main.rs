//! The shadelab command line: a thin layer over the library.
//!
//! Built without the `workbench` feature it is `shadelab check` alone (no
//! window, no `render`); without `gl`, `check --gl` is refused.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use shadelab::check::{self, Checker, Setup};
use shadelab::config::{self, Projects};
use shadelab::corpus;
#[cfg(feature = "workbench")]
use shadelab::export;
use shadelab::glsl::validate::{self, Verdict};
#[cfg(feature = "gl")]
use shadelab::platform::driver_sandbox::{self, DriverSandbox};
use shadelab::prepend::{Define, GlslVersion, Prepend, Profile};
#[cfg(feature = "workbench")]
use shadelab::render::headless::HeadlessRenderError;
#[cfg(feature = "workbench")]
use shadelab::render::image_file::ImageTarget;
use shadelab::report::{self, Format};
use shadelab::stage::Stage;
#[cfg(feature = "workbench")]
use shadelab::ui::SplitView;

/// mimalloc, not glibc's malloc: a check makes thousands of small
/// allocations (naga's arenas, names, our tree), and glibc's malloc and
/// free took a sixth of it; with mimalloc the check of `pbr.frag` runs in
/// about 13 % fewer instructions (docs/BENCHMARKS.md). The library leaves
/// the allocator to its user.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(
    name = "shadelab",
    version,
    about = "A live workbench for OpenGL 3.3 shaders",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[cfg(feature = "workbench")]
    #[command(subcommand)]
    command: Option<Command>,
    #[cfg(not(feature = "workbench"))]
    #[command(subcommand)]
    command: Command,
    /// A preset (.toml) or a folder of .vert/.frag files; default: presets/pbr.toml.
    #[cfg(feature = "workbench")]
    path: Option<PathBuf>,
    /// Exit after this many frames.
    #[cfg(feature = "workbench")]
    #[arg(long)]
    exit_after_frames: Option<u64>,
    /// With --exit-after-frames: write the last frame to this PNG.
    #[cfg(feature = "workbench")]
    #[arg(long, requires = "exit_after_frames")]
    screenshot: Option<PathBuf>,
    /// Present as fast as possible instead of at the display's rate.
    #[cfg(feature = "workbench")]
    #[arg(long)]
    no_vsync: bool,
    /// Lighting models side by side, each the whole scene: 1 to 4 panes (the
    /// preset's own, then flat, Blinn-Phong, PBR; each pane's picker changes it).
    #[cfg(feature = "workbench")]
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=4))]
    split: u32,
    /// One view split by a draggable line: the preset's lighting model left, flat right.
    #[cfg(feature = "workbench")]
    #[arg(long, conflicts_with = "split")]
    wipe: bool,
    /// Let `#include` read from this folder too (repeatable).
    #[cfg(feature = "workbench")]
    #[arg(long = "include-root", value_name = "DIR")]
    include_roots: Vec<PathBuf>,
    /// The problems panel's "open in editor" command, e.g. 'code -g {file}:{line}:{col}'
    /// (default: $SHADELAB_EDITOR, then $VISUAL or $EDITOR).
    #[cfg(feature = "workbench")]
    #[arg(long, value_name = "TEMPLATE")]
    editor: Option<String>,
}

#[derive(Subcommand)]
enum Command {
    /// The child that compiles for the others (see platform::driver_sandbox).
    #[cfg(feature = "gl")]
    #[command(name = "__driver-worker", hide = true)]
    DriverWorker,
    /// Check shaders with naga (through the GL 3.3 bridge) and, with --gl, the driver.
    Check {
        /// Also compile with the headless GL driver (only what naga did not
        /// reject: the driver adds nothing to a rejection and may crash on it).
        #[arg(long)]
        gl: bool,
        /// With --gl, compile what naga rejected too, to compare the judges.
        #[arg(long, requires = "gl")]
        gl_all: bool,
        /// Also warn about what WebGPU, WebGL 2 (GLSL ES 3.00) and Vulkan 1.0
        /// lack, as `export` would meet it (docs/EXPORT.md).
        #[arg(long)]
        portable: bool,
        /// Output format: human, gcc, json, or for CI: github (Actions
        /// annotations), sarif (SARIF 2.1.0, code scanning), junit (JUnit XML).
        #[arg(long, default_value = "human", value_parser = clap::builder::PossibleValuesParser::new(Format::names()))]
        format: String,
        /// The stage, for files whose extension does not say it.
        #[arg(long, value_parser = ["vert", "frag", "geom"])]
        stage: Option<String>,
        /// Run a corpus manifest (path, stage, glsl_version, expect_result, check_link).
        #[arg(long, conflicts_with = "paths")]
        manifest: Option<PathBuf>,
        /// Files or folders to check.
        #[arg(required_unless_present = "manifest")]
        paths: Vec<PathBuf>,
        /// Let `#include` read from this folder too, besides the folders given
        /// and each file's own (repeatable).
        #[arg(long = "include-root", value_name = "DIR")]
        include_roots: Vec<PathBuf>,
        /// Search this folder for includes that the including file's folder
        /// lacks, in the order given (repeatable; each is an include root).
        #[arg(short = 'I', long = "include-dir", value_name = "DIR")]
        include_dirs: Vec<PathBuf>,
        /// Define a macro before the source, as `#define NAME VALUE` (VALUE
        /// defaults to 1); with -U, applied in the order given (repeatable).
        #[arg(short = 'D', long = "define", value_name = "NAME[=VALUE]", value_parser = Define::parse_set)]
        defines: Vec<Define>,
        /// Undefine a macro before the source, as `#undef NAME` (repeatable).
        #[arg(short = 'U', long = "undefine", value_name = "NAME", value_parser = Define::parse_unset)]
        undefines: Vec<Define>,
        /// The `#version` for files that have none (an engine that prepends
        /// it); a file's own `#version` wins, with a note.
        #[arg(long, value_name = "VERSION", value_parser = ["130", "140", "150", "330"])]
        glsl_version: Option<String>,
        /// The profile of --glsl-version (GLSL 1.50 and later).
        #[arg(long, requires = "glsl_version", value_parser = ["core", "compatibility"])]
        profile: Option<String>,
        /// A file an engine puts before every shader (uniforms, helpers, a
        /// `#version`); errors in it say "in the preamble".
        #[arg(long, value_name = "FILE")]
        preamble: Option<PathBuf>,
        /// Warnings about a shader are errors (exit status 1).
        #[arg(long)]
        werror: bool,
        /// Print errors only: no warnings, no notes, no per-file verdicts.
        #[arg(short, long)]
        quiet: bool,
        /// Read no shadelab.toml (by default each file's nearest one applies,
        /// under the command line's options).
        #[arg(long)]
        no_config: bool,
    },
    /// Recompute one pixel of a preset's frame on the CPU, line by line:
    /// the object and triangle there, each source line that ran with the
    /// values it assigned, and the colour beside the GPU's (docs/PROBE.md).
    #[cfg(feature = "workbench")]
    Probe {
        /// The preset (TOML).
        preset: PathBuf,
        /// The pixel, X,Y from the top left of `shadelab render`'s image.
        #[arg(long, value_parser = parse_pixel)]
        pixel: (u32, u32),
        /// Image size, WIDTHxHEIGHT (the same framing as `render --size`).
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// human or json.
        #[arg(long, default_value = "human", value_parser = ["human", "json"])]
        format: String,
        /// Set a uniform: name=1.5, name=1,0.5,0.2 or name=true. Repeatable.
        #[arg(long = "set", value_parser = parse_set)]
        set: Vec<(String, Vec<f32>)>,
    },
    /// Export checked shaders as WGSL, SPIR-V, GLSL ES 3.00, GLSL 330, MSL and
    /// HLSL, each beside a JSON binding sidecar (docs/EXPORT.md).
    #[cfg(feature = "workbench")]
    Export {
        /// The formats (repeatable or comma-separated); default: all of them.
        #[arg(long = "to", value_delimiter = ',', value_parser = ["wgsl", "spv", "glsl-es", "glsl330", "msl", "hlsl"])]
        to: Vec<String>,
        /// The folder to write into: DIR/<name>.<stage>.<ext> and
        /// DIR/<name>.<stage>.<format>.json (default: the current folder).
        #[arg(short, long, value_name = "DIR", default_value = ".")]
        output: PathBuf,
        /// The stage, for files whose extension does not say it.
        #[arg(long, value_parser = ["vert", "frag"])]
        stage: Option<String>,
        /// Shader files, folders of them, or presets (.toml: every program of every pass).
        #[arg(required = true)]
        paths: Vec<PathBuf>,
        /// Let `#include` read from this folder too (repeatable).
        #[arg(long = "include-root", value_name = "DIR")]
        include_roots: Vec<PathBuf>,
    },
    /// Render a preset headlessly to a PNG.
    #[cfg(feature = "workbench")]
    Render {
        /// The preset (TOML).
        preset: PathBuf,
        /// Output file (.png, .jpg or .jpeg; - for PNG on standard output); default: the preset's name with .png, in the current folder.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Image size, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// Set a uniform: name=1.5, name=1,0.5,0.2 or name=true. Repeatable.
        #[arg(long = "set", value_parser = parse_set)]
        set: Vec<(String, Vec<f32>)>,
        /// Let `#include` read from this folder too, besides the preset's
        /// and its shaders' (repeatable).
        #[arg(long = "include-root", value_name = "DIR")]
        include_roots: Vec<PathBuf>,
    },
}

#[cfg(feature = "workbench")]
fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}`: expected WIDTHxHEIGHT, e.g. 1280x720"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("`{w}` is not a width"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("`{h}` is not a height"))?;
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!("{w}x{h}: each side must be 1 to 16384"));
    }
    Ok((w, h))
}

#[cfg(feature = "workbench")]
fn parse_pixel(s: &str) -> Result<(u32, u32), String> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("`{s}`: expected X,Y, e.g. 640,360"))?;
    let number = |t: &str| {
        t.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{t}` is not a pixel coordinate"))
    };
    Ok((number(x)?, number(y)?))
}

#[cfg(feature = "workbench")]
fn parse_set(s: &str) -> Result<(String, Vec<f32>), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}`: expected name=value"))?;
    let name = name.trim();
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(format!("`{name}` is not a uniform name"));
    }
    let numbers = value
        .split(',')
        .map(|v| match v.trim() {
            "true" => Ok(1.0),
            "false" => Ok(0.0),
            n => match n.parse::<f32>() {
                // As in a preset: nan and inf (and what overflows to inf,
                // such as 1e39) render nothing useful.
                Ok(x) if x.is_finite() => Ok(x),
                Ok(_) => Err(format!(
                    "{name}: `{n}` is not a finite number (an f32 holds about ±3.4e38)"
                )),
                Err(_) => Err(format!("{name}: `{n}` is not a number")),
            },
        })
        .collect::<Result<Vec<f32>, String>>()?;
    Ok((name.to_string(), numbers))
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn,naga=off"))
        .init();
    let matches = Cli::command().get_matches();
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    #[cfg(not(feature = "workbench"))]
    let command = cli.command;
    #[cfg(feature = "workbench")]
    let Some(command) = cli.command else {
        install_driver_sandbox();
        return run_window(
            cli.path,
            cli.exit_after_frames,
            cli.screenshot,
            !cli.no_vsync,
            if cli.wipe {
                SplitView::Wipe
            } else {
                SplitView::panes(cli.split as usize)
            },
            cli.include_roots,
            cli.editor,
        );
    };
    match command {
        #[cfg(feature = "gl")]
        Command::DriverWorker => driver_sandbox::worker_main(),
        Command::Check {
            gl,
            gl_all,
            portable,
            format,
            stage,
            manifest,
            paths,
            include_roots,
            include_dirs,
            defines,
            undefines,
            glsl_version,
            profile,
            preamble,
            werror,
            quiet,
            no_config,
        } => {
            #[cfg(not(feature = "gl"))]
            if gl {
                eprintln!(
                    "shadelab: --gl: this shadelab was built without its `gl` feature \
                     (the GL driver); install it with the default features"
                );
                return ExitCode::from(2);
            }
            let format = Format::parse(&format).unwrap_or(Format::Human);
            let stage = stage.as_deref().and_then(Stage::from_short);
            let version = match glsl_version.map(|v| {
                let number = v.parse().unwrap_or_default();
                GlslVersion::new(number, profile.as_deref().and_then(Profile::parse))
            }) {
                Some(Err(e)) => {
                    eprintln!("shadelab: --glsl-version: {e}");
                    return ExitCode::from(2);
                }
                Some(Ok(v)) => Some(v),
                None => None,
            };
            let check_matches = matches.subcommand_matches("check");
            let setup = Setup {
                prepend: Prepend {
                    version,
                    defines: in_command_line_order(check_matches, defines, undefines),
                    preamble,
                },
                search_dirs: include_dirs,
                include_roots: Vec::new(),
                werror,
            };
            match manifest {
                Some(m) => run_manifest(&m, gl, format),
                None => run_check(
                    &paths,
                    CheckRun {
                        gl,
                        gl_all,
                        portable,
                        format,
                        stage,
                        include_roots,
                        setup,
                        quiet,
                        use_config: !no_config,
                    },
                ),
            }
        }
        #[cfg(feature = "workbench")]
        Command::Render {
            preset,
            output,
            size,
            set,
            include_roots,
        } => run_render(&preset, output, size, set, include_roots),
        #[cfg(feature = "workbench")]
        Command::Probe {
            preset,
            pixel,
            size,
            format,
            set,
        } => run_probe(&preset, pixel, size, &format, set),
        #[cfg(feature = "workbench")]
        Command::Export {
            to,
            output,
            stage,
            paths,
            include_roots,
        } => run_export(&to, &output, stage.as_deref(), &paths, &include_roots),
    }
}

#[cfg(feature = "workbench")]
fn run_export(
    to: &[String],
    out_dir: &std::path::Path,
    stage: Option<&str>,
    paths: &[PathBuf],
    include_roots: &[PathBuf],
) -> ExitCode {
    let mut formats: Vec<export::Format> =
        to.iter().filter_map(|f| export::Format::parse(f)).collect();
    if formats.is_empty() {
        formats = export::Format::ALL.to_vec();
    }
    let mut seen = Vec::new();
    formats.retain(|f| {
        let first = !seen.contains(f);
        seen.push(*f);
        first
    });
    let stage = stage.and_then(Stage::from_short);
    let items = match export::job::collect(paths, stage, include_roots) {
        Ok((items, warnings)) => {
            for w in &warnings {
                eprintln!("shadelab: warning: {w}");
            }
            items
        }
        Err(e) => {
            eprintln!("shadelab: {e}");
            return ExitCode::from(2);
        }
    };
    if items.is_empty() {
        eprintln!("shadelab: no shader files (.vert .vs .frag .fs) under the given paths");
        return ExitCode::from(2);
    }
    let outcomes = match on_judge_stack(|| export::job::run(&items, &formats, out_dir)) {
        Ok(o) => o,
        Err(code) => return code,
    };
    let mut out = std::io::stdout().lock();
    for o in &outcomes {
        for file in &o.written {
            let _ = writeln!(out, "{}", file.display());
        }
        for e in &o.errors {
            eprintln!("{}: not exported: {e}", o.path.display());
        }
    }
    if outcomes.iter().any(|o| o.errors.iter().any(|e| e.is_io())) {
        ExitCode::from(2)
    } else if outcomes.iter().any(|o| !o.errors.is_empty()) {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

#[cfg(feature = "workbench")]
fn run_window(
    path: Option<PathBuf>,
    exit_after_frames: Option<u64>,
    screenshot: Option<PathBuf>,
    vsync: bool,
    split: SplitView,
    include_roots: Vec<PathBuf>,
    editor: Option<String>,
) -> ExitCode {
    // A screenshot path that cannot be written is refused before the window opens.
    if let Some(shot) = &screenshot
        && let Err(e) = ImageTarget::parse(shot)
    {
        eprintln!("shadelab: {e}");
        return ExitCode::from(2);
    }
    let path = path.unwrap_or_else(default_preset);
    let preset = if path.is_dir() {
        shadelab::preset::folder_preset(&path)
    } else {
        shadelab::preset::Preset::load(&path)
    };
    let mut preset = match preset {
        Ok(p) => p,
        Err(e) => {
            eprintln!("shadelab: {e}");
            return ExitCode::from(2);
        }
    };
    preset.extra_include_roots = include_roots;
    let options = shadelab::platform::window::WindowOptions {
        preset,
        exit_after_frames,
        screenshot,
        vsync,
        split,
        editor,
    };
    match shadelab::platform::window::run(options) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("shadelab: {e}");
            ExitCode::from(1)
        }
    }
}

/// presets/pbr.toml in the current folder, else in the source tree.
#[cfg(feature = "workbench")]
fn default_preset() -> PathBuf {
    let here = PathBuf::from("presets/pbr.toml");
    if here.is_file() {
        here
    } else {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("presets/pbr.toml")
    }
}

/// Every program `render` and the window build, and every file `check --gl`
/// judges, is compiled in a child process first, so that a driver crash
/// never takes this one down.
#[cfg(feature = "gl")]
fn install_driver_sandbox() {
    match DriverSandbox::current_exe() {
        Ok(sandbox) => driver_sandbox::install(sandbox),
        Err(e) => eprintln!("shadelab: warning: {e}; a driver crash would end shadelab"),
    }
}

#[cfg(feature = "workbench")]
fn run_probe(
    preset_path: &std::path::Path,
    (x, y): (u32, u32),
    (width, height): (u32, u32),
    format: &str,
    set: Vec<(String, Vec<f32>)>,
) -> ExitCode {
    install_driver_sandbox();
    let preset = match shadelab::preset::Preset::load(preset_path) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("shadelab: {e}");
            return ExitCode::from(2);
        }
    };
    let probed = match on_judge_stack(|| {
        shadelab::render::headless::probe_preset(
            &preset,
            width,
            height,
            set.into_iter().collect(),
            [x, y],
        )
    }) {
        Ok(r) => r,
        Err(code) => return code,
    };
    let report = match probed {
        Ok(r) => r,
        Err(e) => {
            eprintln!("shadelab: {e}");
            for d in e.diagnostics() {
                eprintln!("{d}");
            }
            return ExitCode::from(1);
        }
    };
    if format == "json" {
        match serde_json::to_string(&report) {
            Ok(text) => println!("{text}"),
            Err(e) => {
                eprintln!("shadelab: {e}");
                return ExitCode::from(2);
            }
        }
    } else {
        print!("{}", report.human());
    }
    ExitCode::SUCCESS
}

#[cfg(feature = "workbench")]
fn run_render(
    preset_path: &std::path::Path,
    output: Option<PathBuf>,
    (width, height): (u32, u32),
    set: Vec<(String, Vec<f32>)>,
    include_roots: Vec<PathBuf>,
) -> ExitCode {
    let output = output.unwrap_or_else(|| {
        let stem = preset_path.file_stem().unwrap_or_default();
        PathBuf::from(stem).with_extension("png")
    });
    // Refused before the preset loads, so a bad `-o` never touches the path.
    let target = match ImageTarget::parse(&output).and_then(|t| t.ready().map(|()| t)) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("shadelab: {e}");
            return ExitCode::from(2);
        }
    };
    install_driver_sandbox();
    let mut preset = match shadelab::preset::Preset::load(preset_path) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("shadelab: {e}");
            return ExitCode::from(2);
        }
    };
    preset.extra_include_roots = include_roots;
    let rendered = match on_judge_stack(|| {
        shadelab::render::headless::render_to_file(
            &preset,
            width,
            height,
            set.into_iter().collect(),
            &target,
        )
    }) {
        Ok(r) => r,
        Err(code) => return code,
    };
    match rendered {
        Ok(warnings) => {
            for w in warnings {
                eprintln!("shadelab: warning: {w}");
            }
            // Standard output holds the image itself for `-o -`.
            if target != ImageTarget::Stdout {
                println!("{}", output.display());
            }
            ExitCode::SUCCESS
        }
        Err(HeadlessRenderError::Write(e)) => {
            eprintln!("shadelab: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            let diagnostics = e.diagnostics();
            if diagnostics.is_empty() {
                eprintln!("shadelab: {e}");
            } else {
                for d in diagnostics {
                    eprintln!("{d}");
                }
            }
            ExitCode::from(1)
        }
    }
}

/// Runs `work` where `check`, `render` and the reload worker judge: on a
/// judge stack (naga in place). No thread to be had is an I/O error.
fn on_judge_stack<R: Send>(work: impl FnOnce() -> R + Send) -> Result<R, ExitCode> {
    validate::with_judge_stack(work).map_err(|e| {
        eprintln!("shadelab: no thread to judge on: {e}");
        ExitCode::from(2)
    })
}

/// A checker whose driver runs in a child process, when there is a driver to run.
fn checker(gl: bool) -> Checker {
    #[cfg(feature = "gl")]
    if gl {
        install_driver_sandbox();
    }
    Checker::new(gl)
}

/// `-D` and `-U` as one list in the order the command line gave them, as
/// glslangValidator applies them (`-D A -U A` leaves A undefined).
fn in_command_line_order(
    matches: Option<&clap::ArgMatches>,
    defines: Vec<Define>,
    undefines: Vec<Define>,
) -> Vec<Define> {
    let indices = |id: &str| -> Vec<usize> {
        matches
            .and_then(|m| m.indices_of(id))
            .map(Iterator::collect)
            .unwrap_or_default()
    };
    let mut ordered: Vec<(usize, Define)> = indices("defines")
        .into_iter()
        .zip(defines)
        .chain(indices("undefines").into_iter().zip(undefines))
        .collect();
    ordered.sort_by_key(|(index, _)| *index);
    ordered.into_iter().map(|(_, d)| d).collect()
}

/// What `check` was asked to do with its files.
struct CheckRun {
    gl: bool,
    gl_all: bool,
    portable: bool,
    format: Format,
    stage: Option<Stage>,
    include_roots: Vec<PathBuf>,
    setup: Setup,
    quiet: bool,
    /// Read each file's shadelab.toml.
    use_config: bool,
}

fn run_check(paths: &[PathBuf], run: CheckRun) -> ExitCode {
    let CheckRun {
        gl,
        gl_all,
        portable,
        format,
        stage,
        mut include_roots,
        setup,
        quiet,
        use_config,
    } = run;
    let mut projects = Projects::default();
    let found = if use_config {
        config::collect_files(paths, stage, &mut projects)
    } else {
        check::collect_files(paths, stage)
            .map(|c| config::Found {
                files: c.files.into_iter().map(|(p, s)| (p, s, None)).collect(),
                warnings: c.warnings,
                ignored: 0,
            })
            .map_err(Into::into)
    };
    let (files, ignored) = match found {
        Ok(found) => {
            for w in &found.warnings {
                eprintln!("shadelab: warning: {w}");
            }
            (found.files, found.ignored)
        }
        Err(e) => {
            eprintln!("shadelab: {e}");
            return ExitCode::from(2);
        }
    };
    if files.is_empty() && ignored > 0 {
        // Everything given is ignored by its shadelab.toml: nothing to do.
        return ExitCode::SUCCESS;
    }
    if files.is_empty() {
        eprintln!(
            "shadelab: no shader files (.vert .vs .frag .fs .geom .gs) under the given paths"
        );
        return ExitCode::from(2);
    }
    // A folder given is a root for the includes of every file under it.
    include_roots.extend(paths.iter().filter(|p| p.is_dir()).cloned());
    let reports = match on_judge_stack(|| {
        let mut checker = checker(gl);
        if !gl_all {
            checker = checker.verdicts_only();
        }
        let mut checker = checker.with_include_roots(include_roots).portable(portable);
        files
            .iter()
            .map(|(path, stage, project)| {
                let setup = match project {
                    Some(p) => config::overlay(&setup, &p.setup),
                    None => setup.clone(),
                };
                checker.check_file_in(path, *stage, false, &setup)
            })
            .collect::<Vec<_>>()
    }) {
        Ok(r) => r,
        Err(code) => return code,
    };
    let mut reports = reports;
    if quiet {
        for r in &mut reports {
            r.diagnostics.retain(|d| d.is_error());
        }
    }
    let mut out = std::io::stdout().lock();
    match format {
        Format::Json => {
            let _ = writeln!(out, "{}", report::json(&reports));
        }
        Format::Gcc => {
            for r in &reports {
                let _ = write!(out, "{}", report::gcc(r));
            }
        }
        Format::Github => {
            for r in &reports {
                let _ = write!(out, "{}", report::github(r));
            }
        }
        Format::Sarif => {
            let _ = writeln!(out, "{}", report::sarif(&reports));
        }
        #[cfg(feature = "junit")]
        Format::Junit => {
            let _ = write!(out, "{}", report::junit(&reports));
        }
        Format::Human => {
            for r in &reports {
                let _ = write!(out, "{}", report::human(r));
                if !quiet {
                    let _ = writeln!(out, "{}: {}", r.path.display(), r.verdict.as_str());
                }
            }
        }
    }
    if reports.iter().any(|r| r.io_error) {
        ExitCode::from(2)
    } else if reports.iter().any(|r| r.verdict == Verdict::Error) {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

fn run_manifest(manifest: &std::path::Path, gl: bool, format: Format) -> ExitCode {
    let cases = match corpus::read_manifest(manifest) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("shadelab: {e}");
            return ExitCode::from(2);
        }
    };
    let base = manifest.parent().unwrap_or(std::path::Path::new("."));
    let r = match on_judge_stack(|| corpus::run(&cases, &mut checker(gl), base)) {
        Ok(r) => r,
        Err(code) => return code,
    };
    match format {
        Format::Json => println!("{}", r.to_json()),
        _ => {
            println!(
                "{} cases: agreement {:.1}%, pass accepted {}/{}, fail rejected {}/{}, unchecked {}, false rejects {:.1}%",
                r.cases,
                r.agreement * 100.0,
                r.pass_accepted,
                r.pass_total,
                r.fail_rejected,
                r.fail_total,
                r.unchecked,
                r.false_reject_rate() * 100.0
            );
            if gl {
                println!(
                    "first error line same as the driver's: {}/{}",
                    r.line_match.same_line, r.line_match.compared
                );
            }
            for p in &r.false_rejects {
                println!("false reject: {p}");
            }
            for p in &r.false_accepts {
                println!("false accept: {p}");
            }
        }
    }
    ExitCode::SUCCESS
}

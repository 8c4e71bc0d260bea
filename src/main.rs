//! The shadelab command line: a thin layer over the library.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use shadelab::check::{self, Checker};
use shadelab::corpus;
use shadelab::glsl::validate::Verdict;
use shadelab::report::{self, Format};
use shadelab::stage::Stage;

#[derive(Parser)]
#[command(
    name = "shadelab",
    version,
    about = "A live workbench for OpenGL 3.3 shaders"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check shaders with naga (through the GL 3.3 bridge) and, with --gl, the driver.
    Check {
        /// Also compile with the headless GL driver.
        #[arg(long)]
        gl: bool,
        /// Output format: human, gcc or json.
        #[arg(long, default_value = "human", value_parser = ["human", "gcc", "json"])]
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
    },
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn,naga=off"))
        .init();
    let cli = Cli::parse();
    match cli.command {
        Command::Check {
            gl,
            format,
            stage,
            manifest,
            paths,
        } => {
            let format = Format::parse(&format).unwrap_or(Format::Human);
            let stage = stage.as_deref().and_then(Stage::from_short);
            match manifest {
                Some(m) => run_manifest(&m, gl, format),
                None => run_check(&paths, gl, format, stage),
            }
        }
    }
}

fn run_check(paths: &[PathBuf], gl: bool, format: Format, stage: Option<Stage>) -> ExitCode {
    let files = match check::collect_files(paths, stage) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("shadelab: {e}");
            return ExitCode::from(2);
        }
    };
    if files.is_empty() {
        eprintln!(
            "shadelab: no shader files (.vert .vs .frag .fs .geom .gs) under the given paths"
        );
        return ExitCode::from(2);
    }
    let mut checker = Checker::new(gl);
    let reports: Vec<_> = files
        .iter()
        .map(|(path, stage)| checker.check_file(path, *stage, false))
        .collect();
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
        Format::Human => {
            for r in &reports {
                let _ = write!(out, "{}", report::human(r));
                let _ = writeln!(out, "{}: {}", r.path.display(), r.verdict.as_str());
            }
        }
    }
    if reports.iter().any(|r| r.verdict == Verdict::Error) {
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
    let mut checker = Checker::new(gl);
    let r = corpus::run(&cases, &mut checker, base);
    match format {
        Format::Json => println!("{}", serde_json::to_string(&r).unwrap_or_default()),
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

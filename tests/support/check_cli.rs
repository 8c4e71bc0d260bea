//! `shadelab check` run as a user runs it, for the CLI's tests.

use std::path::Path;
use std::process::Command;

/// What one run printed, and its exit status (-1: killed by a signal).
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

/// `shadelab check ARGS...` in `dir`.
pub fn check(dir: &Path, args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .arg("check")
        .args(args)
        .current_dir(dir)
        .env("MESA_SHADER_CACHE_DISABLE", "true")
        .output()
        .expect("run shadelab");
    Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

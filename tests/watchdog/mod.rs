//! Running the `shadelab` binary under a deadline, for the hostile-input
//! tests: a regression that hangs fails its test instead of stalling CI.

use std::io::Read;
use std::process::{Command, Output, Stdio};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// What one pipe may bring back; a runaway child must not fill the test's
/// memory either.
const PIPE_LIMIT: u64 = 16 << 20;

/// `shadelab` with Mesa's shader cache off, ready for arguments.
pub fn shadelab() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_shadelab"));
    c.env("MESA_SHADER_CACHE_DISABLE", "true");
    c
}

/// Runs `command` to the end, killing it and failing the test past
/// `deadline`. Both pipes are read while it runs, so a chatty child never
/// blocks on a full one.
pub fn run(mut command: Command, deadline: Duration) -> Output {
    let mut child = command
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("shadelab starts");
    let drain = |pipe: Box<dyn Read + Send>| -> JoinHandle<Vec<u8>> {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            let _ = pipe.take(PIPE_LIMIT).read_to_end(&mut bytes);
            bytes
        })
    };
    let stdout = drain(Box::new(child.stdout.take().expect("piped")));
    let stderr = drain(Box::new(child.stderr.take().expect("piped")));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if start.elapsed() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            let err = stderr.join().unwrap_or_default();
            panic!(
                "{command:?} ran past {deadline:?} (a hang); stderr so far:\n{}",
                String::from_utf8_lossy(&err)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output {
        status,
        stdout: stdout.join().expect("stdout"),
        stderr: stderr.join().expect("stderr"),
    }
}

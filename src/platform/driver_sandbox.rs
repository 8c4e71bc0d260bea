//! The GL driver's compiler, run in a child process so that its crashes are
//! not ours.
//!
//! A driver is not hardened against hostile GLSL: Mesa dies with SIGFPE
//! folding `(-2147483647 - 1) / -1`, a source naga accepts. In-process, that
//! signal ends `check --gl`, `render` and the workbench. So every source the
//! driver must judge first goes to a long-lived child (`shadelab
//! __driver-worker`, the same binary) with a headless context of its own. It
//! compiles and links there and answers with the driver's messages. When the
//! child dies, the death becomes a diagnostic on that source, and the next
//! source gets a fresh child. Only sources that a child survived reach a
//! context we cannot afford to lose (the window's, `render`'s).
//!
//! The protocol is one JSON line each way over the child's stdin and
//! stdout, answers marked with [`ANSWER_PREFIX`] so that a driver's own
//! prints on stdout cannot be mistaken for one.

use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::Duration;

use serde::{Deserialize, Serialize};

use crate::diag::Severity;
use crate::gl::{self, DriverMessage};
use crate::platform::headless::{HeadlessGl, Profile};
use crate::stage::Stage;

/// The hidden subcommand that runs [`worker_main`].
pub const WORKER_COMMAND: &str = "__driver-worker";

/// Marks the child's answers on its stdout.
const ANSWER_PREFIX: &str = "shadelab-driver-answer ";

/// How long one compile and link may take before the child is killed.
pub const DRIVER_DEADLINE: Duration = Duration::from_secs(30);

/// One program for the driver: its stages' sources, in order.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Job {
    pub compatibility: bool,
    pub stages: Vec<(Stage, String)>,
    /// Link the stages (a geometry stage is always linked, with a pass-through vertex stage).
    pub link: bool,
}

/// What the driver said about a job: messages with the index of their stage
/// (`None` for the link).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Verdict {
    pub messages: Vec<(Option<usize>, DriverMessage)>,
}

impl Verdict {
    pub fn failed(&self) -> bool {
        self.messages
            .iter()
            .any(|(_, m)| m.severity == Severity::Error)
    }

    /// The messages about one stage (and the link's, which name no stage).
    pub fn for_stage(&self, index: usize) -> Vec<DriverMessage> {
        self.messages
            .iter()
            .filter(|(s, _)| s.is_none_or(|s| s == index))
            .map(|(_, m)| m.clone())
            .collect()
    }
}

/// Why the sandbox gave no verdict.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SandboxError {
    /// The driver died on this source: the user's problem to see, not ours.
    #[error("the GL driver crashed compiling this shader ({0})")]
    Crashed(String),
    #[error("the GL driver did not finish compiling this shader in {} s", DRIVER_DEADLINE.as_secs())]
    TimedOut,
    /// No child, or no context in it: the driver cannot judge here.
    #[error("no headless GL driver: {0}")]
    Unavailable(String),
}

struct Worker {
    child: Child,
    stdin: ChildStdin,
    answers: Receiver<String>,
}

/// A long-lived child process that compiles for us.
pub struct DriverSandbox {
    program: PathBuf,
    worker: Option<Worker>,
}

impl DriverSandbox {
    /// A sandbox whose child is `program __driver-worker` (the shadelab binary).
    pub fn new(program: impl Into<PathBuf>) -> Self {
        DriverSandbox {
            program: program.into(),
            worker: None,
        }
    }

    /// A sandbox running this very executable, for the shadelab binary.
    pub fn current_exe() -> Result<Self, SandboxError> {
        std::env::current_exe().map(Self::new).map_err(|e| {
            SandboxError::Unavailable(format!("cannot find shadelab's executable: {e}"))
        })
    }

    /// Compiles (and links) a job in the child; a crash or a hang of the
    /// driver ends only the child.
    pub fn judge(&mut self, job: &Job) -> Result<Verdict, SandboxError> {
        let line = serde_json::to_string(job)
            .map_err(|e| SandboxError::Unavailable(format!("cannot encode the job: {e}")))?;
        let worker = self.worker()?;
        let sent = writeln!(worker.stdin, "{line}").and_then(|_| worker.stdin.flush());
        let answer = match sent {
            Ok(()) => worker.answers.recv_timeout(DRIVER_DEADLINE),
            Err(_) => Err(RecvTimeoutError::Disconnected),
        };
        match answer {
            Ok(text) => serde_json::from_str::<Result<Verdict, String>>(&text)
                .map_err(|e| SandboxError::Unavailable(format!("unreadable answer: {e}")))?
                .map_err(SandboxError::Unavailable),
            Err(RecvTimeoutError::Timeout) => {
                self.end_worker();
                Err(SandboxError::TimedOut)
            }
            Err(RecvTimeoutError::Disconnected) => {
                let how = self.end_worker();
                Err(SandboxError::Crashed(how))
            }
        }
    }

    fn worker(&mut self) -> Result<&mut Worker, SandboxError> {
        if let Some(w) = &mut self.worker
            && matches!(w.child.try_wait(), Ok(None))
        {
            return Ok(self.worker.as_mut().expect("just checked"));
        }
        self.end_worker();
        let mut child = Command::new(&self.program)
            .arg(WORKER_COMMAND)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| {
                SandboxError::Unavailable(format!("cannot start {}: {e}", self.program.display()))
            })?;
        let stdin = child.stdin.take().expect("piped");
        let stdout = child.stdout.take().expect("piped");
        let (send, answers) = mpsc::channel();
        // A reader thread, so that a hung driver meets a deadline.
        std::thread::Builder::new()
            .name("shadelab-driver-reader".into())
            .spawn(move || {
                for line in BufReader::new(stdout).lines() {
                    let Ok(line) = line else { break };
                    if let Some(answer) = line.strip_prefix(ANSWER_PREFIX)
                        && send.send(answer.to_string()).is_err()
                    {
                        break;
                    }
                }
            })
            .map_err(|e| SandboxError::Unavailable(format!("no reader thread: {e}")))?;
        Ok(self.worker.insert(Worker {
            child,
            stdin,
            answers,
        }))
    }

    /// Stops the child, and says how it ended.
    fn end_worker(&mut self) -> String {
        let Some(mut w) = self.worker.take() else {
            return "no worker".into();
        };
        drop(w.stdin);
        let status = match w.child.try_wait() {
            Ok(Some(s)) => Some(s),
            _ => {
                // Give a dying child a moment, then make sure it is gone.
                std::thread::sleep(Duration::from_millis(50));
                match w.child.try_wait() {
                    Ok(Some(s)) => Some(s),
                    _ => {
                        let _ = w.child.kill();
                        w.child.wait().ok()
                    }
                }
            }
        };
        status.map_or("it vanished".into(), describe_exit)
    }
}

impl Drop for DriverSandbox {
    fn drop(&mut self) {
        self.end_worker();
    }
}

fn describe_exit(status: std::process::ExitStatus) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(signal) = status.signal() {
            return signal_name(signal);
        }
    }
    match status.code() {
        Some(code) => format!("exit status {code}"),
        None => "it ended".into(),
    }
}

fn signal_name(signal: i32) -> String {
    let name = match signal {
        4 => "SIGILL",
        6 => "SIGABRT",
        7 => "SIGBUS",
        8 => "SIGFPE",
        9 => "SIGKILL",
        11 => "SIGSEGV",
        _ => return format!("signal {signal}"),
    };
    name.to_string()
}

/// Compiles and links a job with a context of this process: what the child
/// does, and what [`crate::check`] does when no child is wanted.
pub fn compile_job(gl: &std::rc::Rc<glow::Context>, job: &Job) -> Verdict {
    let mut verdict = Verdict::default();
    let mut shaders = Vec::new();
    for (index, (stage, text)) in job.stages.iter().enumerate() {
        match gl::compile_shader(gl, *stage, text) {
            Ok(compiled) => {
                let log = compiled.log.iter().cloned();
                verdict.messages.extend(log.map(|m| (Some(index), m)));
                shaders.push(compiled);
            }
            Err(messages) => {
                verdict
                    .messages
                    .extend(messages.into_iter().map(|m| (Some(index), m)));
                return verdict;
            }
        }
    }
    let geometry = job
        .stages
        .iter()
        .find(|(s, _)| *s == Stage::Geometry)
        .map(|(_, text)| text.as_str());
    if !job.link && geometry.is_none() {
        return verdict;
    }
    if let Some(text) = geometry
        && !job.stages.iter().any(|(s, _)| *s == Stage::Vertex)
    {
        // A vertex stage that writes what the geometry shader reads; if
        // that does not compile (a construct it copies wrongly), the plain
        // pass-through, which links wherever the inputs are built-ins.
        let fed = crate::glsl::geometry::feeding_vertex_shader(text);
        let helper = gl::compile_shader(gl, Stage::Vertex, &fed).or_else(|_| {
            gl::compile_shader(gl, Stage::Vertex, gl::pass_through_vertex_for_geometry())
        });
        match helper {
            Ok(helper) => shaders.push(helper),
            Err(messages) => {
                verdict
                    .messages
                    .extend(messages.into_iter().map(|m| (None, m)));
                return verdict;
            }
        }
    }
    let refs: Vec<_> = shaders.iter().map(|c| &c.shader).collect();
    let log = match gl::link_program(gl, &refs) {
        Ok(linked) => linked.log,
        Err(messages) => messages,
    };
    verdict.messages.extend(log.into_iter().map(|m| (None, m)));
    verdict
}

/// The child's loop: one job per stdin line, one answer per stdout line,
/// until stdin closes.
pub fn worker_main() -> std::process::ExitCode {
    let mut contexts: Vec<HeadlessGl> = Vec::new();
    let stdin = std::io::stdin();
    let mut stdout = std::io::stdout();
    for line in stdin.lock().lines() {
        let Ok(line) = line else { break };
        let answer: Result<Verdict, String> = serde_json::from_str::<Job>(&line)
            .map_err(|e| format!("unreadable job: {e}"))
            .and_then(|job| {
                let profile = if job.compatibility {
                    Profile::Compatibility
                } else {
                    Profile::Core
                };
                let index = match contexts.iter().position(|c| c.profile() == profile) {
                    Some(i) => i,
                    None => {
                        contexts.push(HeadlessGl::new(profile).map_err(|e| e.to_string())?);
                        contexts.len() - 1
                    }
                };
                let ctx = &contexts[index];
                ctx.make_current().map_err(|e| e.to_string())?;
                Ok(compile_job(ctx.gl(), &job))
            });
        let text =
            serde_json::to_string(&answer).unwrap_or_else(|_| "{\"Err\":\"encoding\"}".into());
        if writeln!(stdout, "{ANSWER_PREFIX}{text}")
            .and_then(|_| stdout.flush())
            .is_err()
        {
            break;
        }
    }
    std::process::ExitCode::SUCCESS
}

/// The sandbox of this process, when the binary installed one: every
/// program a preset builds is proven in it first (`render`, the workbench's
/// reload worker). Library users and tests that install none compile in
/// their own process, as before.
static GLOBAL: std::sync::Mutex<Option<DriverSandbox>> = std::sync::Mutex::new(None);

/// Makes `sandbox` the one [`prove`] uses.
pub fn install(sandbox: DriverSandbox) {
    let mut global = GLOBAL.lock().unwrap_or_else(|p| p.into_inner());
    *global = Some(sandbox);
}

/// Runs `job` in the installed sandbox: `Ok(None)` when none is installed.
pub fn prove(job: &Job) -> Result<Option<Verdict>, SandboxError> {
    let mut global = GLOBAL.lock().unwrap_or_else(|p| p.into_inner());
    match global.as_mut() {
        Some(sandbox) => sandbox.judge(job).map(Some),
        None => Ok(None),
    }
}

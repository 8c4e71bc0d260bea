//! The driver's compile and link of a reload, off the frame thread: a
//! thread of its own holds a GL context that shares objects with the frame
//! thread's ([`crate::platform::shared`]), compiles and links there, builds
//! the uniform table (locations, sampler units) and hands the program over
//! as a name, behind a fence ([`crate::gl::Fence`]). The frame thread keeps
//! drawing the running program meanwhile, and only adopts and swaps in a
//! program whose fence has signalled.
//!
//! No warm-up draw is made here: on llvmpipe a program's machine code is
//! generated per context at its first draw, so a draw in this context does
//! not spare the frame thread's context its own, and it would cost a core
//! (docs/BENCHMARKS.md, "Compiling off the frame thread").
//!
//! It also uploads the textures of a reload (a texture file saved, decoded
//! on a loader thread), handed over the same way ([`LinkerHandle::upload`]).
//!
//! One linker serves every reload pipeline of a workbench, one job at a
//! time, in the order they are sent.

use std::sync::mpsc::{self, Receiver, Sender};
use std::thread::JoinHandle;
use std::time::Instant;

use crate::diag::{Diagnostic, Origin};
use crate::gl::{Fence, GlError, SharedTexture};
use crate::platform::shared::SharedContext;
use crate::render::program::{self, DetachedProgram, Prepared, ProgramError};
use crate::scene::loader::DecodedImage;

/// Called on the linker's thread before each compile (tests hold a
/// compile in flight with it).
pub type LinkHook = Box<dyn Fn() + Send>;

/// A program linked in the linker's context, or why not.
pub struct LinkReply {
    pub outcome: Result<(DetachedProgram, Fence), ProgramError>,
    pub start: Instant,
    pub end: Instant,
}

/// A texture uploaded in the linker's context, with mipmaps.
pub struct Uploaded {
    pub texture: SharedTexture,
    pub fence: Fence,
}

enum Job {
    Link {
        prepared: Box<Prepared>,
        reply: Sender<LinkReply>,
    },
    Upload {
        image: DecodedImage,
        reply: Sender<Result<Uploaded, GlError>>,
    },
}

/// The linker's thread; dropping it stops the thread (its context goes
/// with it). Programs it linked stay valid: they belong to the share group.
pub struct Linker {
    jobs: Option<Sender<Job>>,
    thread: Option<JoinHandle<()>>,
}

/// What a reload worker holds to send jobs to the [`Linker`].
#[derive(Clone)]
pub struct LinkerHandle {
    jobs: Sender<Job>,
}

impl std::fmt::Debug for LinkerHandle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("LinkerHandle")
    }
}

impl Linker {
    /// Starts the thread and makes `shared` current there; an error if it
    /// cannot be (the caller then links on the frame thread, as before).
    pub fn new(shared: SharedContext) -> Result<Linker, String> {
        Self::with_hook(shared, Box::new(|| {}))
    }

    /// [`Linker::new`] with `hook` run before every compile.
    pub fn with_hook(shared: SharedContext, hook: LinkHook) -> Result<Linker, String> {
        let (jobs, rx) = mpsc::channel::<Job>();
        let (ready_tx, ready_rx) = mpsc::channel();
        // Reflection reads the validated module: the judges' stack size.
        let thread = crate::glsl::validate::spawn_judge_thread("shadelab-link", move || {
            let current = match shared.make_current() {
                Ok(c) => {
                    let _ = ready_tx.send(Ok(()));
                    c
                }
                Err(e) => {
                    let _ = ready_tx.send(Err(e));
                    return;
                }
            };
            serve(current.gl(), &rx, &hook);
        })
        .map_err(|e| format!("the link thread could not start: {e}"))?;
        match ready_rx.recv() {
            Ok(Ok(())) => Ok(Linker {
                jobs: Some(jobs),
                thread: Some(thread),
            }),
            Ok(Err(e)) => {
                let _ = thread.join();
                Err(e)
            }
            Err(_) => {
                let _ = thread.join();
                Err("the link thread stopped at start".to_string())
            }
        }
    }

    pub fn handle(&self) -> LinkerHandle {
        LinkerHandle {
            jobs: self.jobs.clone().expect("set until drop"),
        }
    }
}

impl Drop for Linker {
    fn drop(&mut self) {
        drop(self.jobs.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Why [`LinkerHandle::link`] has no reply.
pub enum LinkFailed {
    /// The linker had stopped: the job is given back, to link elsewhere.
    Stopped(Box<Prepared>),
    /// The linker stopped with the job.
    Lost,
}

impl LinkerHandle {
    /// Compiles and links `prepared` on the linker's thread and waits for
    /// it (the reload worker keeps the order of saves that way).
    pub fn link(&self, prepared: Prepared) -> Result<LinkReply, LinkFailed> {
        let (reply, answer) = mpsc::channel();
        let prepared = Box::new(prepared);
        if let Err(mpsc::SendError(Job::Link { prepared, .. })) =
            self.jobs.send(Job::Link { prepared, reply })
        {
            return Err(LinkFailed::Stopped(prepared));
        }
        answer.recv().map_err(|_| LinkFailed::Lost)
    }

    /// Uploads `image` as a texture (sRGB as it says, with mipmaps) on the
    /// linker's thread and waits for it; a loader thread calls this, never
    /// the frame thread. `Err(Some(image))`: the linker had stopped, upload
    /// it elsewhere; `Err(None)`: it stopped with the job.
    pub fn upload(
        &self,
        image: DecodedImage,
    ) -> Result<Result<Uploaded, GlError>, Option<Box<DecodedImage>>> {
        let (reply, answer) = mpsc::channel();
        if let Err(mpsc::SendError(Job::Upload { image, .. })) =
            self.jobs.send(Job::Upload { image, reply })
        {
            return Err(Some(Box::new(image)));
        }
        answer.recv().map_err(|_| None)
    }
}

fn serve(gl: &std::rc::Rc<glow::Context>, rx: &Receiver<Job>, hook: &LinkHook) {
    while let Ok(job) = rx.recv() {
        match job {
            Job::Link { prepared, reply } => {
                hook();
                let _ = reply.send(link(gl, *prepared));
            }
            Job::Upload { image, reply } => {
                let uploaded = crate::render::assemble::upload_image(gl, &image).and_then(|t| {
                    let fence = completed(gl)?;
                    Ok(Uploaded {
                        texture: t.into_shared(),
                        fence,
                    })
                });
                let _ = reply.send(uploaded);
            }
        }
    }
}

fn link(gl: &std::rc::Rc<glow::Context>, prepared: Prepared) -> LinkReply {
    {
        let start = Instant::now();
        let files = prepared.files();
        let linked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            program::link(gl, prepared)
        }))
        .unwrap_or_else(|_| {
            Err(ProgramError {
                diagnostics: vec![Diagnostic::error(
                    Origin::Internal,
                    "internal error: shadelab panicked linking this save; the last good program runs on (please report it)",
                )],
                files,
            })
        });
        let outcome = linked.and_then(|p| {
            // Not waited for here: llvmpipe's contexts share one
            // rasterizer, so a wait here lasts until the frame thread's
            // frame in flight is done (nearly a frame of latency); the
            // frame thread polls it instead (docs/BENCHMARKS.md).
            let fence = Fence::insert(gl).map_err(|e| ProgramError {
                diagnostics: vec![Diagnostic::error(Origin::Driver, e.to_string())],
                files: p.files.clone(),
            })?;
            Ok((p.detach(), fence))
        });
        LinkReply {
            outcome,
            start,
            end: Instant::now(),
        }
    }
}

/// A fence after everything issued so far, waited for here (for textures:
/// a loader thread waits for the reply anyway): the frame thread, told
/// afterwards, finds it signalled and never waits. (A driver that takes
/// longer leaves it pending, and the texture is refused with a row.)
fn completed(gl: &glow::Context) -> Result<Fence, GlError> {
    let fence = Fence::insert(gl)?;
    fence.wait(gl, std::time::Duration::from_secs(2));
    Ok(fence)
}

//! shadelab: a live workbench for OpenGL 3.3 shaders, and the validator it
//! is built on.
//!
//! As a dependency for shader tests, take the validator alone:
//!
//! ```toml
//! [dev-dependencies]
//! shadelab = { version = "0.1", default-features = false }
//! ```
//!
//! and check with [`Checker`]: include expansion, the GL 3.3 bridge, the
//! typed checker and lint, and naga, with each file's `shadelab.toml`
//! (docs/CONFIG.md) and the report formats of `shadelab check`.
//!
//! ```
//! use shadelab::{Checker, Options};
//!
//! let report = Checker::new(Options::new()).check(["shaders"]).unwrap();
//! assert!(report.is_ok(), "{report}");
//! for file in report.files() {
//!     println!("{}: {}", file.path.display(), file.verdict.as_str());
//! }
//! ```
//!
//! Features: `gl` adds the GL driver as a second judge
//! ([`Options::driver`], through glow and a headless EGL context);
//! `workbench` (with `gl`) the window, UI, renderer, scenes and presets;
//! `cli` the `shadelab` command. The default is all of them.
//!
//! The library holds every stage; `main.rs` is a thin CLI over it.
//! Dependencies point one way: `glsl` (no GL) and `gl` are the leaves.

mod facade;
pub use check::FileReport;
pub use diag::{Diagnostic, Location, Origin, Severity};
pub use facade::{Checker, Error, Options, Report};
pub use glsl::validate::Verdict;
pub use prepend::Profile;
pub use report::Format;
pub use stage::Stage;

#[cfg(feature = "workbench")]
pub mod app;
pub mod check;
pub mod config;
pub mod corpus;
pub mod diag;
#[cfg(feature = "workbench")]
pub mod export;
#[cfg(feature = "workbench")]
pub mod fsutil;
#[cfg(feature = "gl")]
pub mod gl;
pub mod glob;
pub mod glsl;
#[cfg(feature = "workbench")]
pub mod lab;
#[cfg(feature = "gl")]
pub mod platform;
pub mod prepend;
pub mod preset;
#[cfg(feature = "probe")]
pub mod probe;
#[cfg(feature = "workbench")]
pub mod render;
pub mod report;
#[cfg(feature = "workbench")]
pub mod scene;
pub mod stage;
#[cfg(feature = "workbench")]
pub mod ui;

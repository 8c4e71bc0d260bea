//! The application: what the workbench does, with no window. No winit and
//! no egui here: GL through the context it is given, the UI through
//! [`crate::ui::UiAction`] in and [`crate::ui::WorkbenchModel`] out, the
//! threads' results through a wake callback and [`Workbench::poll`]. The
//! window (`platform::window`) hosts it; tests drive it headlessly.
//!
//! - [`workbench`]: the [`Workbench`], its actions, reloads and model.
//! - [`jobs`]: loader threads whose results carry generations.
//! - [`problems`]: failures outside the shaders as problem rows.
//! - [`editor`]: the "open in editor" command from a template.
//! - [`files`]: the pickers' folder lists.
//! - [`capture`]: screenshot names and frame readback.

pub mod capture;
pub mod editor;
pub mod files;
pub mod jobs;
pub mod problems;
pub mod workbench;

pub use editor::{EditorCommand, EditorError, Invocation};
pub use jobs::{JobKey, Jobs, Wake};
pub use problems::{Problem, Problems};
pub use workbench::{Workbench, WorkbenchOptions};

//! Where GL contexts come from: a headless one (EGL device, surfaceless), so
//! that checking and rendering work on machines with no display at all, and
//! the workbench's window.

pub mod driver_sandbox;
pub mod headless;
#[cfg(feature = "workbench")]
pub mod shared;
#[cfg(feature = "workbench")]
pub mod window;

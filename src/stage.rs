//! The shader stages shadelab knows, shared by the GLSL pipeline and the GL layer.

use std::fmt;
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
// serde only for the driver sandbox's jobs (`gl`): the validator alone
// builds without it.
#[cfg_attr(feature = "gl", derive(serde::Serialize, serde::Deserialize))]
pub enum Stage {
    Vertex,
    Fragment,
    Geometry,
}

impl Stage {
    /// The short name used on the command line and in JSON: `vert`, `frag`, `geom`.
    pub fn short(self) -> &'static str {
        match self {
            Stage::Vertex => "vert",
            Stage::Fragment => "frag",
            Stage::Geometry => "geom",
        }
    }

    /// The stage in words: `vertex`, `fragment`, `geometry`.
    pub fn word(self) -> &'static str {
        match self {
            Stage::Vertex => "vertex",
            Stage::Fragment => "fragment",
            Stage::Geometry => "geometry",
        }
    }

    pub fn from_short(s: &str) -> Option<Stage> {
        match s {
            "vert" | "vs" | "vertex" => Some(Stage::Vertex),
            "frag" | "fs" | "fragment" => Some(Stage::Fragment),
            "geom" | "gs" | "geometry" => Some(Stage::Geometry),
            _ => None,
        }
    }

    /// The stage implied by a file's extension (`.vert/.vs`, `.frag/.fs`, `.geom/.gs`).
    pub fn from_path(path: &Path) -> Option<Stage> {
        Stage::from_short(path.extension()?.to_str()?)
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.short())
    }
}

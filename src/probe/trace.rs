//! What the probe saw at the probed pixel: each store to a named variable
//! and each named expression, in execution order, with the user's line.

use std::path::PathBuf;

use naga::{Handle, Span};

use super::value::Value;
use crate::diag::Location;
use crate::glsl::bridge::Bridged;
use crate::glsl::source::Expanded;

/// Maps naga spans (byte offsets into the bridged text) to the user's
/// file and line, as the diagnostics do: bridged line and column, the
/// bridge's column map back to the expanded text, the source map to the
/// file.
#[derive(Debug, Clone)]
pub struct SpanMap {
    line_starts: Vec<usize>,
    bridged: Bridged,
    expanded: Expanded,
}

impl SpanMap {
    pub fn new(bridged: &Bridged, expanded: &Expanded) -> SpanMap {
        let mut line_starts = vec![0];
        line_starts.extend(bridged.text.match_indices('\n').map(|(i, _)| i + 1));
        SpanMap {
            line_starts,
            bridged: bridged.clone(),
            expanded: expanded.clone(),
        }
    }

    /// The user's location of a span's start; `None` for spans naga left
    /// empty (code it made itself).
    pub fn locate(&self, span: Span) -> Option<Location> {
        let range = span.to_range()?;
        if range.is_empty() && range.start == 0 {
            return None;
        }
        let offset = range.start.min(self.bridged.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset);
        let column = (offset - self.line_starts[line - 1]) as u32 + 1;
        let column = self.bridged.columns.to_input(line as u32, column);
        self.expanded.locate(line as u32, column)
    }

    /// The user's spelling of a name the bridge made or changed.
    pub fn user_name<'a>(&'a self, name: &'a str) -> &'a str {
        self.bridged
            .renames
            .iter()
            .find(|(bridged, _)| bridged == name)
            .map_or(name, |(_, user)| user.as_str())
    }
}

/// What an entry records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EntryKind {
    /// A store to a variable (or a part of it).
    Store,
    /// A value naga keeps a name for (`named_expressions`).
    Named,
}

/// One recorded value at the probed pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceEntry {
    pub kind: EntryKind,
    /// The variable as written: `color`, `material.albedo`, `lights[2]`, `v.x`.
    pub name: String,
    /// The value stored (for a part, the part).
    pub value: Value,
    /// The GLSL spelling of its type, when it has one (`vec3`, `float`).
    pub type_name: Option<String>,
    /// The function it ran in: `None` for the entry point's wrapper.
    pub function: Option<Handle<naga::Function>>,
    /// The expression that computed the value, in that function's arena:
    /// the root of the tree a UI can render under the value.
    pub expression: Handle<naga::Expression>,
    pub span: Span,
    pub location: Option<Location>,
    /// The iteration (from 0) of each enclosing loop, outermost first,
    /// across calls.
    pub iterations: Vec<u32>,
    /// 0 in the entry point, 1 in `main`, 2 in what `main` calls, …
    pub call_depth: u32,
    /// For a store to a part (`c.x = …`), the whole variable after it.
    pub whole: Option<Value>,
}

/// Something suspicious at a line.
#[derive(Debug, Clone, PartialEq)]
pub struct Flag {
    pub what: FlagKind,
    /// What happened, in GLSL words.
    pub message: String,
    pub span: Span,
    pub location: Option<Location>,
    pub function: Option<Handle<naga::Function>>,
    pub expression: Option<Handle<naga::Expression>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlagKind {
    /// The first expression whose value is NaN while its operands were not.
    NaN,
    /// Likewise for an infinity.
    Inf,
    /// GLSL leaves the value undefined (`pow(-1.0, 2.0)`, `normalize(vec3(0))`);
    /// the probe went on with what GPUs compute.
    Undefined,
}

impl FlagKind {
    pub fn as_str(self) -> &'static str {
        match self {
            FlagKind::NaN => "NaN",
            FlagKind::Inf => "Inf",
            FlagKind::Undefined => "undefined",
        }
    }
}

/// The record of one run at the probed lane.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    pub entries: Vec<TraceEntry>,
    /// More entries were made than [`Trace::MAX_ENTRIES`]; the first ones are kept.
    pub truncated: bool,
}

impl Trace {
    /// Enough for every line of a long loop; a UI cannot show more.
    pub const MAX_ENTRIES: usize = 20_000;

    /// The lines that ran, in order, once per visit: consecutive entries
    /// on the same line and in the same iteration share a row.
    pub fn lines(&self) -> Vec<TraceLine<'_>> {
        let mut rows: Vec<TraceLine<'_>> = Vec::new();
        for e in &self.entries {
            let at = e.location.as_ref().map(|l| (l.file.clone(), l.line));
            match rows.last_mut() {
                Some(row)
                    if row.at == at
                        && row
                            .entries
                            .last()
                            .is_some_and(|p| p.iterations == e.iterations) =>
                {
                    row.entries.push(e)
                }
                _ => rows.push(TraceLine {
                    at,
                    entries: vec![e],
                }),
            }
        }
        rows
    }
}

/// One row of [`Trace::lines`].
#[derive(Debug, Clone, PartialEq)]
pub struct TraceLine<'t> {
    /// The file and line, when the entries have one.
    pub at: Option<(PathBuf, u32)>,
    pub entries: Vec<&'t TraceEntry>,
}

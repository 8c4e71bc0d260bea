//! Line-preserving text edits and the column map they leave behind.
//!
//! The bridge never adds or removes a line: every edit replaces text on one
//! line with text that has no newline. So line N of the output is line N of
//! the input, and only columns need mapping, which [`ColumnMap`] does.

/// Replace `start..end` (byte offsets in the input) with `text`.
/// An insertion has `start == end`. Insertions at the same offset keep the
/// order in which they were made.
#[derive(Debug, Clone)]
pub struct Edit {
    pub start: usize,
    pub end: usize,
    pub text: String,
    /// Goes before other insertions at the same offset (global declarations
    /// must precede a `layout(...)` inserted for the declaration they precede).
    pub early: bool,
}

/// Where a stretch of an output line came from.
#[derive(Debug, Clone, Copy)]
struct Anchor {
    /// 0-based byte column in the output line where the stretch starts.
    out: u32,
    /// 0-based byte column in the input line it maps to.
    input: u32,
    /// Copied text maps column for column; inserted text maps to its insertion point.
    copied: bool,
}

/// Per-line anchors from output columns back to input columns.
#[derive(Debug, Clone, Default)]
pub struct ColumnMap {
    /// `lines[i]` is for 1-based line `i + 1`; empty means "unchanged".
    lines: Vec<Vec<Anchor>>,
}

impl ColumnMap {
    /// Maps a 1-based output column on a 1-based line to the input column.
    pub fn to_input(&self, line: u32, column: u32) -> u32 {
        let Some(anchors) = self.lines.get(line.saturating_sub(1) as usize) else {
            return column;
        };
        if anchors.is_empty() {
            return column;
        }
        let col = column.saturating_sub(1);
        let anchor = anchors
            .iter()
            .rev()
            .find(|a| a.out <= col)
            .unwrap_or(&anchors[0]);
        let mapped = if anchor.copied {
            anchor.input + (col - anchor.out.min(col))
        } else {
            anchor.input
        };
        mapped + 1
    }
}

/// Applies non-overlapping edits; an edit overlapping an earlier one is dropped
/// (the earlier, usually a whole-declaration rewrite, wins).
///
/// An edit that would add or remove a line is dropped, so the output always
/// has the input's lines.
pub fn apply(src: &str, mut edits: Vec<Edit>) -> (String, ColumnMap) {
    // Stable: insertions at one offset keep their creation order.
    edits.sort_by_key(|e| (e.start, !e.early, e.end != e.start));
    let mut kept: Vec<Edit> = Vec::with_capacity(edits.len());
    let mut covered = 0usize;
    for e in edits {
        if e.start < covered {
            continue;
        }
        // An edit that would add or remove a line is a bridge bug; dropping it
        // keeps the user's lines (naga then judges the unbridged construct).
        if e.text.contains('\n') || src[e.start..e.end].contains('\n') {
            continue;
        }
        covered = e.end;
        kept.push(e);
    }

    let mut out =
        String::with_capacity(src.len() + kept.iter().map(|e| e.text.len()).sum::<usize>());
    let line_count = src.matches('\n').count() + 1;
    let mut map = ColumnMap {
        lines: vec![Vec::new(); line_count],
    };
    // Offsets of line starts in the input.
    let mut line_starts = vec![0usize];
    line_starts.extend(src.match_indices('\n').map(|(i, _)| i + 1));
    let line_of = |offset: usize| line_starts.partition_point(|&s| s <= offset) - 1;
    // Only lines an edit touches get anchors; the rest map as they are.
    let mut touched = vec![false; line_count];
    for e in &kept {
        touched[line_of(e.start)] = true;
    }

    let mut pos = 0usize;
    let mut out_line_start = 0usize;
    let copy = |out: &mut String,
                map: &mut ColumnMap,
                from: usize,
                to: usize,
                out_line_start: &mut usize| {
        // Copy input text, starting a fresh anchor on each line touched by edits.
        let mut seg_start = from;
        for (i, _) in src[from..to].match_indices('\n') {
            let nl = from + i;
            let line = line_of(seg_start);
            if touched[line] {
                push_copied(map, out, &line_starts, line, seg_start, *out_line_start);
            }
            out.push_str(&src[seg_start..=nl]);
            *out_line_start = out.len();
            seg_start = nl + 1;
        }
        if seg_start < to {
            let line = line_of(seg_start);
            if touched[line] {
                push_copied(map, out, &line_starts, line, seg_start, *out_line_start);
            }
            out.push_str(&src[seg_start..to]);
        }
    };
    for e in &kept {
        copy(&mut out, &mut map, pos, e.start, &mut out_line_start);
        let line = line_of(e.start);
        if !e.text.is_empty() {
            map.lines[line].push(Anchor {
                out: (out.len() - out_line_start) as u32,
                input: (e.start - line_starts[line]) as u32,
                copied: false,
            });
            out.push_str(&e.text);
        }
        pos = e.end;
    }
    copy(&mut out, &mut map, pos, src.len(), &mut out_line_start);
    (out, map)
}

fn push_copied(
    map: &mut ColumnMap,
    out: &str,
    line_starts: &[usize],
    line: usize,
    input_offset: usize,
    out_line_start: usize,
) {
    map.lines[line].push(Anchor {
        out: (out.len() - out_line_start) as u32,
        input: (input_offset - line_starts[line]) as u32,
        copied: true,
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edit(start: usize, end: usize, text: &str) -> Edit {
        Edit {
            start,
            end,
            text: text.into(),
            early: false,
        }
    }

    #[test]
    fn columns_map_back_across_edits() {
        let src = "abc def\nuniform vec3 x;\nend\n";
        // Replace "uniform" (8..15) and insert after ';' (23).
        let (out, map) = apply(
            src,
            vec![
                edit(8, 15, "layout(binding=0) uniform B {"),
                edit(23, 23, " };"),
            ],
        );
        assert_eq!(
            out,
            "abc def\nlayout(binding=0) uniform B { vec3 x; };\nend\n"
        );
        assert_eq!(out.lines().count(), src.lines().count());
        // "x" is at output column 36 (1-based) and input column 14.
        let out_col = out.lines().nth(1).unwrap().find(" x;").unwrap() as u32 + 2;
        assert_eq!(map.to_input(2, out_col), 14);
        // Inserted text maps to its insertion point.
        assert_eq!(map.to_input(2, 3), 1);
        // Untouched lines are identity.
        assert_eq!(map.to_input(1, 5), 5);
        assert_eq!(map.to_input(3, 2), 2);
    }

    #[test]
    fn overlapping_edit_is_dropped() {
        let (out, _) = apply("abcdef", vec![edit(0, 4, "X"), edit(2, 3, "Y")]);
        assert_eq!(out, "Xef");
    }
}
